//! The velocity at a target leaf: far boxes by their expansions, near leaves by the grid kernel.

use super::boxes::TargetTree;
use super::moments::{Moments, MultiIndices, NONE};
use super::sources::SourceTree;
use super::{norm, sub, TreeParameters};
use crate::vlm::kernel::{
    grid_runs_velocity_at, NodeVectors, Real, SlotRun, VortexGrid, INV_FOUR_PI,
};

/// A far box with fewer segments than this is summed directly (cheaper than its expansion).
const FEWEST_EXPANDED: usize = 12;

/// Everything a target leaf reads: the source tree with its segments, the expansion's terms and
/// moments.
pub(super) struct Field<'a> {
    pub(super) grids: &'a [VortexGrid],
    pub(super) sources: &'a SourceTree,
    pub(super) terms: &'a MultiIndices,
    pub(super) moments: &'a Moments,
    pub(super) parameters: TreeParameters,
    pub(super) core_radius_m: f64,
}

/// Per-task scratch, reused from leaf to leaf.
pub(super) struct LeafScratch<R: Real> {
    stack: Vec<usize>,
    far: Vec<usize>,
    near: Vec<usize>,
    /// The near boxes' slot runs, sorted and merged.
    pub(super) runs: Vec<SlotRun>,
    /// The grid kernel's node vectors.
    pub(super) nodes: NodeVectors<R>,
    /// Taylor coefficients a_n, one lane array per term (as flat lanes).
    coefficients: Vec<R>,
}

impl<R: Real> LeafScratch<R> {
    pub(super) fn for_grids(grids: &[VortexGrid]) -> Self {
        LeafScratch {
            stack: Vec::new(),
            far: Vec::new(),
            near: Vec::new(),
            runs: Vec::new(),
            nodes: NodeVectors::for_grids(grids),
            coefficients: Vec::new(),
        }
    }
}

/// `runs` in order of grid and first slot, with runs that meet joined into one (fewer and longer
/// runs fill more of the grid kernel's lanes).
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
    /// The velocity at the targets of `leaf` (tree order) into `out`: the direct sum of the near
    /// source leaves, then the expansions of the far boxes.
    #[inline(always)]
    pub(super) fn at_leaf<R: Real, const L: usize>(
        &self,
        targets: &TargetTree,
        leaf: usize,
        scratch: &mut LeafScratch<R>,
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
            coefficients,
        } = scratch;
        self.interactions(centre, radius, stack, far, near);

        runs.clear();
        for &s in near.iter() {
            runs.extend_from_slice(self.sources.runs_of(s));
        }
        merge_runs(runs);
        let rc2 = self.core_radius_m * self.core_radius_m;
        let members = &targets.order[node.begin..node.end];
        for (o, &k) in out.iter_mut().zip(members) {
            let p = targets.positions[k];
            *o = grid_runs_velocity_at::<R, L>(p, self.grids, runs, rc2, nodes);
        }

        for (chunk, out) in members.chunks(L).zip(out.chunks_mut(L)) {
            // The chunk's targets in lanes, padded with copies of its last one.
            let x: [[f64; 3]; L] =
                std::array::from_fn(|l| targets.positions[chunk[l.min(chunk.len() - 1)]]);
            let mut total = [[0.0f64; L]; 3];
            for &s in far.iter() {
                let c = self.sources.boxes.nodes[s].centre();
                let r = std::array::from_fn(|d| std::array::from_fn(|l| R::of(x[l][d] - c[d])));
                let v = expansion_at::<R, L>(self.terms, r, self.moments.of_node(s), coefficients);
                for d in 0..3 {
                    for l in 0..L {
                        total[d][l] += v[d][l].to_f64();
                    }
                }
            }
            for (l, o) in out.iter_mut().enumerate() {
                for d in 0..3 {
                    o[d] += INV_FOUR_PI * total[d][l];
                }
            }
        }
    }

    /// The source boxes a target leaf (centre, radius in m) takes by expansion (`far`) and the
    /// source leaves it sums directly (`near`), in tree order.
    fn interactions(
        &self,
        centre: [f64; 3],
        radius: f64,
        stack: &mut Vec<usize>,
        far: &mut Vec<usize>,
        near: &mut Vec<usize>,
    ) {
        far.clear();
        near.clear();
        stack.clear();
        stack.push(0);
        let clearance = self.parameters.core_clearance * self.core_radius_m;
        while let Some(s) = stack.pop() {
            let source = &self.sources.boxes.nodes[s];
            let distance = norm(sub(centre, source.centre()));
            let reach = radius + source.radius();
            if reach <= self.parameters.theta * distance && distance - reach >= clearance {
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
}

/// The expansion of a box with `moments` at L targets, `r` = target - box centre (m) per axis
/// and lane: sum_n g_n(r) x M_n (without 1 / (4 pi)). `a` is scratch for the coefficients.
#[inline(always)]
pub(super) fn expansion_at<R: Real, const L: usize>(
    terms: &MultiIndices,
    r: [[R; L]; 3],
    moments: &[[f64; 3]],
    a: &mut Vec<R>,
) -> [[R; L]; 3] {
    let count = terms.exponent.len();
    a.resize(count * L, R::ZERO);
    let mut inv_r2 = [R::ZERO; L];
    for l in 0..L {
        let r2 = r[2][l].mul_add(r[2][l], r[1][l].mul_add(r[1][l], r[0][l] * r[0][l]));
        inv_r2[l] = R::of(1.0) / r2;
        a[l] = inv_r2[l].sqrt();
    }
    // a_n = -((2|n| - 1) sum_j r_j a_{n - e_j} + (|n| - 1) sum_j a_{n - 2 e_j}) / (|n| r^2).
    for t in 1..count {
        let k = terms.degree[t] as f64;
        let (c1, c2) = (R::of(-(2.0 * k - 1.0) / k), R::of(-(k - 1.0) / k));
        let (done, rest) = a.split_at_mut(t * L);
        let lanes = |m: usize| -> &[R] { &done[m * L..(m + 1) * L] };
        let mut s1 = [R::ZERO; L];
        let mut s2 = [R::ZERO; L];
        for (j, r) in r.iter().enumerate() {
            let m = terms.minus_one[t][j];
            if m != NONE {
                let below = lanes(m);
                for l in 0..L {
                    s1[l] = r[l].mul_add(below[l], s1[l]);
                }
            }
            let m = terms.minus_two[t][j];
            if m != NONE {
                let below = lanes(m);
                for l in 0..L {
                    s2[l] += below[l];
                }
            }
        }
        for (l, value) in rest[..L].iter_mut().enumerate() {
            *value = c1.mul_add(s1[l], c2 * s2[l]) * inv_r2[l];
        }
    }
    let mut v = [[R::ZERO; L]; 3];
    for (t, moment) in moments.iter().enumerate() {
        let m = moment.map(R::of);
        let e = terms.exponent[t];
        let g: [&[R]; 3] = std::array::from_fn(|j| {
            let p = terms.plus_one[t][j];
            &a[p * L..(p + 1) * L]
        });
        let f: [R; 3] = std::array::from_fn(|j| R::of((e[j] + 1) as f64));
        for l in 0..L {
            let (gx, gy, gz) = (f[0] * g[0][l], f[1] * g[1][l], f[2] * g[2][l]);
            v[0][l] = gy.mul_add(m[2], v[0][l]) - gz * m[1];
            v[1][l] = gz.mul_add(m[0], v[1][l]) - gx * m[2];
            v[2][l] = gx.mul_add(m[1], v[2][l]) - gy * m[0];
        }
    }
    v
}
