//! The velocity at a target leaf: far boxes by the local series (`local.rs`), near leaves by the
//! kernel over slot runs with the leaf's targets in lanes.

use super::boxes::TargetTree;
use super::local::{LocalScratch, LocalTerms};
use super::sources::SourceTree;
use super::{norm, sub, SourceField, TreeParameters};
use crate::vlm::kernel::{
    runs_velocity_at_lanes, Real, RowNodeVectors, SlotRun, TargetPoints, INV_FOUR_PI,
};

/// A far box with fewer segments than this is summed directly (measured no slower than its
/// translation into the local series: 4, 8 and 12 alike on rolled-up wakes of 1e5 segments).
const FEWEST_EXPANDED: usize = 12;

/// Everything a target leaf reads: the source fields (each a tree with its segments and
/// moments) and the terms of the local series they share.
pub(super) struct Field<'a> {
    pub(super) parts: &'a [&'a SourceField],
    pub(super) local: &'a LocalTerms,
    pub(super) parameters: TreeParameters,
    pub(super) core_radius_m: f64,
}

/// Per-task scratch, reused from leaf to leaf.
pub(super) struct LeafScratch<R: Real, const L: usize> {
    stack: Vec<usize>,
    far: Vec<usize>,
    near: Vec<usize>,
    /// The near boxes' slot runs, sorted and merged.
    pub(super) runs: Vec<SlotRun>,
    /// The node vectors of a run to a lane of targets.
    nodes: RowNodeVectors<R, L>,
    /// One lane of the leaf's target points.
    lane: Vec<[f64; 3]>,
    /// The local series of the far boxes.
    local: LocalScratch<R, L>,
}

impl<R: Real, const L: usize> LeafScratch<R, L> {
    pub(super) fn new() -> Self {
        LeafScratch {
            stack: Vec::new(),
            far: Vec::new(),
            near: Vec::new(),
            runs: Vec::new(),
            nodes: RowNodeVectors::default(),
            lane: Vec::with_capacity(L),
            local: LocalScratch::default(),
        }
    }
}

/// `runs` in order of grid and first slot, as the near-field kernel sums them (its node vectors
/// are kept over two rows), with runs that meet joined into one.
pub(super) fn merge_runs(runs: &mut Vec<SlotRun>) {
    runs.sort_unstable_by_key(|run| (run.grid, run.slots.start));
    runs.dedup_by(|next, kept| {
        let meet = kept.grid == next.grid && kept.slots.end == next.slots.start;
        if meet {
            kept.slots.end = next.slots.end;
        }
        meet
    });
}

impl Field<'_> {
    /// Add the velocity at the targets of `leaf` (tree order) to `out`: the direct sum of each
    /// field's near source leaves, then one local series of every field's far boxes.
    #[inline(always)]
    pub(super) fn at_leaf<R: Real, const L: usize>(
        &self,
        targets: &TargetTree,
        leaf: usize,
        scratch: &mut LeafScratch<R, L>,
        out: &mut [[f64; 3]],
    ) {
        let node = &targets.boxes.nodes[leaf];
        let (centre, radius) = (node.centre(), node.radius());
        let LeafScratch {
            stack,
            far,
            near,
            runs,
            nodes,
            lane,
            local,
        } = scratch;
        let rc2 = self.core_radius_m * self.core_radius_m;
        let members = &targets.order[node.begin..node.end];
        let mut any_far = false;
        self.local.clear_series(local);
        for part in self.parts {
            let sources = &part.sources;
            interactions(
                sources,
                &self.parameters,
                self.core_radius_m,
                centre,
                radius,
                stack,
                far,
                near,
            );
            runs.clear();
            for &s in near.iter() {
                runs.extend_from_slice(sources.runs_of(s));
            }
            merge_runs(runs);
            if !runs.is_empty() {
                for (out, members) in out.chunks_mut(L).zip(members.chunks(L)) {
                    lane.clear();
                    lane.extend(members.iter().map(|&k| targets.positions[k]));
                    let points = TargetPoints::<R, L>::of(lane);
                    let v = runs_velocity_at_lanes(&part.grids, runs, &points, rc2, nodes);
                    for (l, o) in out.iter_mut().enumerate() {
                        for d in 0..3 {
                            o[d] += v[d][l];
                        }
                    }
                }
            }
            if !far.is_empty() {
                (self.local).add_far_boxes::<R, L>(centre, far, sources, &part.moments, local);
                any_far = true;
            }
        }
        if !any_far {
            return;
        }
        self.local.finish_series(local);
        for (o, &k) in out.iter_mut().zip(members) {
            let v = self
                .local
                .velocity_at(sub(targets.positions[k], centre), local);
            for d in 0..3 {
                o[d] += INV_FOUR_PI * v[d];
            }
        }
    }
}

/// The boxes of `sources` a target leaf (centre, radius in m) takes by expansion (`far`) and
/// the source leaves it sums directly (`near`), in tree order, by the opening angle and core
/// clearance (`core_radius_m`, m) of `parameters`.
#[allow(clippy::too_many_arguments)]
fn interactions(
    sources: &SourceTree,
    parameters: &TreeParameters,
    core_radius_m: f64,
    centre: [f64; 3],
    radius: f64,
    stack: &mut Vec<usize>,
    far: &mut Vec<usize>,
    near: &mut Vec<usize>,
) {
    far.clear();
    near.clear();
    stack.clear();
    if sources.boxes.nodes.is_empty() {
        return;
    }
    stack.push(0);
    let clearance = parameters.core_clearance * core_radius_m;
    while let Some(s) = stack.pop() {
        let source = &sources.boxes.nodes[s];
        let distance = norm(sub(centre, source.centre()));
        let reach = radius + source.radius();
        if reach <= parameters.theta * distance && distance - reach >= clearance {
            if source.len() >= FEWEST_EXPANDED {
                far.push(s);
            } else {
                near.push(s);
            }
            continue;
        }
        match source.children {
            None => near.push(s),
            Some([a, b]) => {
                stack.push(b);
                stack.push(a);
            }
        }
    }
}
