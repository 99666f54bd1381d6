//! The grid kernel over runs of edge slots with the targets in lanes: the near field of a
//! treecode leaf.
//!
//! The grid loop of `grid_sum.rs` puts consecutive edge slots in its lanes, which suits whole
//! sheets. A treecode leaf's near field is dozens of short runs (a few dozen slots each), and
//! with the slots in lanes each run wastes its partial end lanes and computes the node vectors a
//! whole row ahead (about three per slot on the AR 8 wake). Here the lanes hold the leaf's
//! target points instead: each slot's two edges are evaluated against a lane of targets, and each
//! node's vectors to the lane are computed once and kept over two rows (the runs come in
//! row-major order), about one node per slot.
//! Every pair is evaluated by the same formula as in the grid loop ([`edge_kernel`], node vectors
//! by [`Real::node_lanes`]'s arithmetic), so only the order of the sum differs.

use crate::vlm::aligned::Lanes;

use super::grid::VortexGrid;
use super::grid_sum::{carry_lanes, edge_kernel, Real, SlotRun};
use super::INV_FOUR_PI;

/// Slots whose terms (two edges each) a single-precision lane adds before they are carried into
/// `f64`: as many as a lane of the grid loop adds over one of its blocks.
const CARRY_SLOTS: usize = 32;

/// A lane of target points as [`TargetPoints::vectors_from`] takes them: each coordinate as
/// (high, low) parts (`f64` keeps the low parts zero and unused).
#[derive(Clone, Copy)]
pub(in crate::vlm) struct TargetPoints<R, const L: usize> {
    high: [[R; L]; 3],
    low: [[R; L]; 3],
}

impl<R: Real, const L: usize> TargetPoints<R, L> {
    /// The lane of `points` (1 to `L` of them, m); lanes beyond them repeat the last point.
    ///
    /// # Panics
    /// If `points` is empty or longer than a lane (a programming error).
    pub(in crate::vlm) fn of(points: &[[f64; 3]]) -> Self {
        assert!(
            !points.is_empty() && points.len() <= L,
            "1 to {L} target points per lane"
        );
        let mut lane = TargetPoints {
            high: [[R::ZERO; L]; 3],
            low: [[R::ZERO; L]; 3],
        };
        for l in 0..L {
            let p = points[l.min(points.len() - 1)];
            for (d, &x) in p.iter().enumerate() {
                (lane.high[d][l], lane.low[d][l]) = R::split(x);
            }
        }
        lane
    }

    /// The vectors r = P - node (m) from the node with coordinates `node` (each as its (high,
    /// low) parts) to the lane's points, and their lengths, as lanes [x, y, z, |r|] (the
    /// arithmetic of [`Real::node_lanes`]).
    #[inline(always)]
    fn vectors_from(&self, node: [(R, R); 3]) -> [Lanes<R, L>; 4] {
        let mut r = [Lanes::splat(R::ZERO); 4];
        for (d, &node) in node.iter().enumerate() {
            for l in 0..L {
                r[d].0[l] = R::difference((self.high[d][l], self.low[d][l]), node);
            }
        }
        for l in 0..L {
            r[3].0[l] = R::length(r[0].0[l], r[1].0[l], r[2].0[l]);
        }
        r
    }
}

/// Vectors r = P - node (m) from the nodes of two rows of a grid to a lane of targets, and their
/// lengths: per-task scratch. Runs are summed in row-major order, so the nodes of row i + 1
/// that row i's edges across rows reach serve row i + 1's own edges.
pub(in crate::vlm) struct RowNodeVectors<R, const L: usize> {
    /// Node (i, j) at entry (i mod 2) cols + j: [x, y, z, |r|], each a lane over the targets.
    nodes: Vec<[Lanes<R, L>; 4]>,
    /// Per entry, i + 1 for the row i whose node it holds (0: none).
    row_of: Vec<usize>,
    /// The grid the entries belong to.
    grid: Option<usize>,
}

impl<R: Real, const L: usize> Default for RowNodeVectors<R, L> {
    fn default() -> Self {
        RowNodeVectors {
            nodes: Vec::new(),
            row_of: Vec::new(),
            grid: None,
        }
    }
}

impl<R: Real, const L: usize> RowNodeVectors<R, L> {
    /// Forget the entries held unless they are of grid `id`, with `cols` nodes per row.
    fn hold_grid(&mut self, id: usize, cols: usize) {
        if self.grid != Some(id) {
            self.grid = Some(id);
            self.nodes.resize(2 * cols, [Lanes::splat(R::ZERO); 4]);
            self.row_of.clear();
            self.row_of.resize(2 * cols, 0);
        }
    }

    /// The entries of nodes (i, j) for j in `cols` of `grid` (those of row i from
    /// (i mod 2) cols on), their vectors to `targets` computed where not yet held.
    #[inline(always)]
    fn hold_nodes(
        &mut self,
        grid: &VortexGrid,
        targets: &TargetPoints<R, L>,
        i: usize,
        cols: std::ops::Range<usize>,
    ) {
        let row = (i & 1) * grid.cols;
        let nodes = i * grid.cols + cols.start..i * grid.cols + cols.end;
        let [[xh, xl], [yh, yl], [zh, zl]] =
            R::node_parts(grid).map(|parts| parts.map(|p| &p[nodes.clone()]));
        let entries = row + cols.start..row + cols.end;
        for (m, (held, vectors)) in (self.row_of[entries.clone()].iter_mut())
            .zip(&mut self.nodes[entries])
            .enumerate()
        {
            if *held != i + 1 {
                *held = i + 1;
                *vectors = targets.vectors_from([(xh[m], xl[m]), (yh[m], yl[m]), (zh[m], zl[m])]);
            }
        }
    }
}

/// Velocity (m/s) at each target of `targets` from the edges of `runs` of `grids` (in order of
/// grid and slot, as the treecode merges them), with the squared core radius `rc2` (m^2); node
/// vectors go to the scratch `v`. Lanes beyond the targets' count hold the velocity at the
/// repeated last point. Edges that carry nothing (stored with zero length) are skipped: the
/// grid loop's masked terms are exact zeros.
#[inline(always)]
pub(in crate::vlm) fn runs_velocity_at_lanes<R: Real, const L: usize>(
    grids: &[VortexGrid],
    runs: &[SlotRun],
    targets: &TargetPoints<R, L>,
    rc2: f64,
    v: &mut RowNodeVectors<R, L>,
) -> [[f64; L]; 3] {
    let rc2 = R::of(rc2);
    let mut total = [[0.0f64; L]; 3];
    let mut acc = [[R::ZERO; L]; 3];
    v.grid = None;
    for run in runs {
        let grid = &grids[run.grid];
        let cols = grid.cols;
        v.hold_grid(run.grid, cols);
        let edges = R::edges(grid);
        let mut k = run.slots.start;
        while k < run.slots.end {
            // The run's slots on row i: columns j0..j1.
            let (i, j0) = (k / cols, k % cols);
            let j1 = cols.min(j0 + (run.slots.end - k));
            // A carrying edge along the row ends on it (a row's last slot holds a phantom that
            // carries nothing); one across rows ends on the next row, which exists where the
            // edge carries.
            v.hold_nodes(grid, targets, i, j0..j1.min(cols - 1) + 1);
            if i + 1 < grid.rows {
                v.hold_nodes(grid, targets, i + 1, j0..j1);
            }
            let (row, next) = ((i & 1) * cols, ((i + 1) & 1) * cols);
            let [along_gamma, along_length2, across_gamma, across_length2] = edges;
            for j in (j0..j1).step_by(CARRY_SLOTS) {
                for m in j..(j + CARRY_SLOTS).min(j1) {
                    let slot = k + (m - j0);
                    let a = &v.nodes[row + m];
                    if along_length2[slot] != R::ZERO {
                        let b = &v.nodes[row + m + 1];
                        let (gamma, length2) = (along_gamma[slot], along_length2[slot]);
                        add_edge(&mut acc, a, b, gamma, length2, rc2);
                    }
                    if across_length2[slot] != R::ZERO {
                        let b = &v.nodes[next + m];
                        let (gamma, length2) = (across_gamma[slot], across_length2[slot]);
                        add_edge(&mut acc, a, b, gamma, length2, rc2);
                    }
                }
                if R::FLUSH_EACH_BLOCK {
                    carry_lanes(&mut acc, &mut total);
                }
            }
            k += j1 - j0;
        }
    }
    carry_lanes(&mut acc, &mut total);
    total.map(|lanes| lanes.map(|x| INV_FOUR_PI * x))
}

/// Add to `acc` the velocity (without 1 / (4 pi)) of the edge from node vectors `a` to `b` with
/// circulation `gamma` and squared length `length2`, lane by lane.
#[inline(always)]
fn add_edge<R: Real, const L: usize>(
    acc: &mut [[R; L]; 3],
    a: &[Lanes<R, L>; 4],
    b: &[Lanes<R, L>; 4],
    gamma: R,
    length2: R,
    rc2: R,
) {
    let [ax, ay, az, al] = a.map(|lanes| lanes.0);
    let [bx, by, bz, bl] = b.map(|lanes| lanes.0);
    let [sum_x, sum_y, sum_z] = acc;
    for l in 0..L {
        let a = [ax[l], ay[l], az[l]];
        let b = [bx[l], by[l], bz[l]];
        let (c, f) = edge_kernel(a, al[l], b, bl[l], length2, gamma, rc2);
        sum_x[l] = c[0].mul_add(f, sum_x[l]);
        sum_y[l] = c[1].mul_add(f, sum_y[l]);
        sum_z[l] = c[2].mul_add(f, sum_z[l]);
    }
}
