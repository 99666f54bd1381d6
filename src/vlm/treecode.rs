//! The Biot-Savart sum of a large wake in O(N log N): a Barnes-Hut treecode with Cartesian
//! multipole moments of the vortex segments.
//!
//! The solver sums every step's Biot-Savart velocities through [`add_lattice_velocity`]: at the
//! wake nodes (the free-wake convection), at the control points (the wake's normal wash) and at
//! the bound legs' midpoints (the loads); small problems stay on the direct kernel.
//!
//! Sources (the vortex segments, mirror images included) keep the structure of their sheets:
//! each [`VortexGrid`]'s edge slots are halved along the longer side (columns only at whole SIMD
//! lanes) into patches of a few dozen segments, and the grids' subtrees are joined above them,
//! in one pass in preorder without sorting. Each leaf keeps its patch as runs of consecutive
//! slots, which is what the grid kernel sums. Targets
//! go into a binary tree of boxes split at the median of the longest side, in leaves of a few
//! dozen points. For every source box the moments of its vorticity about the box centre c are
//! formed once,
//!
//! ```text
//! M_n = sum over segments of Gamma (B - A) * integral over the segment of (c - y)^n dt,
//! ```
//!
//! for every multi-index n = (nx, ny, nz) up to the order p (exactly: Gauss-Legendre along each
//! segment in the leaves, the binomial shift of the children's moments above them). Far from the
//! box, with a_n(R) the Taylor coefficients of 1/|R| at R = x - c,
//!
//! ```text
//! v(x) = 1/(4 pi) sum_n g_n(R) x M_n,   (g_n)_j = (n_j + 1) a_{n + e_j}(R),
//! ```
//!
//! the Taylor series of the segments' Biot-Savart law (without the core, which is negligible
//! there, see [`TreeParameters::core_clearance`]); the a_n come from the recurrence |n| |R|^2 a_n +
//! (2|n| - 1) sum_j R_j a_{n - e_j} + (|n| - 1) sum_j a_{n - 2e_j} = 0. Each target leaf walks the
//! source tree once: a box whose radius, plus the leaf's, is at most `theta` times the distance
//! between their centres is evaluated by its expansion at every target of the leaf (the targets
//! in SIMD lanes); other boxes are opened, and leaves that are near are summed directly, by the
//! exact regularized law of the direct sum itself: the grid kernel of [`super::kernel`] over the
//! near leaves' slot runs (sorted and joined where they meet, so that a near field along a
//! narrow sheet is one long run per grid). The error falls as theta^(p + 1); the
//! order and theta come from the relative tolerance ([`TreeParameters::for_tolerance`], measured:
//! the error is max |v_tree - v_direct| / max |v_direct| over all targets).
//!
//! Both sums run in the precision [`UvlmConfig::summation_precision`] asks: coordinates relative
//! to a box centre are formed in `f64` and then rounded, so a single-precision sum loses nothing
//! to the wake's distance from the origin.
//!
//! Deterministic: the trees are built in a fixed order (ties broken by index), every target leaf
//! is one task with a fixed summation order, so the result has the same bits for the same input
//! whatever the thread count.

use rayon::prelude::*;

use super::config::{UvlmConfig, WakeSummation};
use super::kernel::{
    add_grid_induced_velocity_in, grid_runs_velocity_at, on_widest_instruction_set, NodeVectors,
    Precision, Real, SegmentSet, SlotRun, VortexGrid, INV_FOUR_PI, LANES, SINGLE_LANES,
};

/// Most targets in a leaf of the target tree: whole lanes of both precisions.
const TARGET_LEAF: usize = 32;
/// Most edge slots in a leaf patch of the source tree (a slot holds up to two segments), unless
/// the patch is one row narrower than two lanes.
const LEAF_SLOTS: usize = 32;
/// Columns of a patch are split at multiples of this many.
const COLUMN_BAND: usize = 8;
/// A far box with fewer segments than this is summed directly (cheaper than its expansion).
const FEWEST_EXPANDED: usize = 12;
/// From this many segment-target pairs on the treecode is used whatever the sheets' shape
/// (measured at the default tolerance in single precision, `uvlm-fmu bench --treecode`,
/// docs/performance.md): on rolled-up wakes of 1e4 segments it is 3 times faster than the direct
/// sum at 5e7 pairs, while on the AR 8 peer case's wake (1.1e7 pairs at its last step, 9 core
/// clearances long with its 0.03 chord core) it was no faster.
pub const CROSSOVER_PAIRS: f64 = 3.0e7;

/// The crossover of sheets that extend over at least [`LONG_SHEETS_CLEARANCES`] core
/// clearances, most of them then far from any target: the AR 4 peer case's wake from step 113 on
/// (3.4e6 pairs, 15 clearances) ran 12 % faster with the tree. Shorter sheets stay direct below
/// [`CROSSOVER_PAIRS`], where the clearance keeps most of them near.
pub const CROSSOVER_PAIRS_LONG_SHEETS: f64 = 3.0e6;

/// Extent (diagonal of the sheets' bounding box), in core clearances
/// ([`TreeParameters::core_clearance`] core radii), from which sheets count as long.
pub const LONG_SHEETS_CLEARANCES: f64 = 12.0;

/// Fewest targets for the treecode under [`WakeSummation::Auto`]: building the source tree and
/// its moments costs about as much as summing a few hundred targets directly (the control points
/// and bound legs of a wing are summed directly).
pub const FEWEST_TREE_TARGETS: usize = 1024;

/// Opening angle and expansion order of the treecode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TreeParameters {
    /// Largest ratio of the sum of a source box's and a target leaf's radii to the distance of
    /// their centres for the box's expansion to be used.
    pub theta: f64,
    /// Highest total degree p of the multipole moments.
    pub order: usize,
    /// Smallest gap between a target leaf and a box taken by expansion, in core radii: the
    /// expansion is of the singular law, from which the regularized one differs by about
    /// (r_c / d)^2 at distance d.
    pub core_clearance: f64,
}

impl TreeParameters {
    /// Parameters that keep max |error| / max |v| under `tolerance` (relative), from the
    /// accuracy measured on rolled-up wakes of 1e3 to 1e5 segments ([`TOLERANCE_TABLE`]);
    /// `None` below the table's tightest tolerance, where only the direct sum is exact enough.
    pub fn for_tolerance(tolerance: f64) -> Option<Self> {
        TOLERANCE_TABLE
            .iter()
            .find(|(tightest, _)| tolerance >= *tightest)
            .map(|&(_, parameters)| parameters)
    }
}

/// (tightest tolerance served, parameters), loosest first, measured on rolled-up wakes with a
/// core of 0.03 chord (`uvlm-fmu bench --treecode`, docs/performance.md) and on the same wake
/// mirrored as the solver holds it (where theta 0.4 at 1e-4 reached 1.3e-4 at the root with a
/// core four times larger; 0.35 stays under 5.5e-5). Two errors: the
/// truncation of the expansion, about theta^(p + 1) of a far box's velocity; and the core,
/// which the expansion leaves out. The segment law's core acts along each segment's whole line
/// (the velocity is scaled by d^2 / (d^2 + r_c^2) of the distance d to the line), so a box far
/// away is off by about r_c / distance of its velocity at targets near the extensions of its
/// segments: the tighter tolerances keep boxes much farther away in core radii (with the 0.03
/// chord core of the peer cases, so far that from 1e-6 on the treecode is no faster than the
/// direct sum; with the 1e-4 chord core of most case files the clearance costs nothing).
pub const TOLERANCE_TABLE: [(f64, TreeParameters); 6] = [
    (
        1e-3,
        TreeParameters {
            theta: 0.5,
            order: 3,
            core_clearance: 30.0,
        },
    ),
    (
        1e-4,
        TreeParameters {
            theta: 0.35,
            order: 3,
            core_clearance: 60.0,
        },
    ),
    (
        1e-5,
        TreeParameters {
            theta: 0.4,
            order: 5,
            core_clearance: 200.0,
        },
    ),
    (
        1e-6,
        TreeParameters {
            theta: 0.4,
            order: 6,
            core_clearance: 1000.0,
        },
    ),
    (
        1e-7,
        TreeParameters {
            theta: 0.35,
            order: 7,
            core_clearance: 1500.0,
        },
    ),
    (
        1e-8,
        TreeParameters {
            theta: 0.35,
            order: 7,
            core_clearance: 3000.0,
        },
    ),
];

/// Add to `out[i]` the velocity (m/s) induced at `points[i]` by every edge of `grids`, in
/// `precision` (the solver passes [`UvlmConfig::summation_precision`] where single precision is
/// safe), as `config` asks (its core radius, `wake_tolerance` and `wake_summation`): the treecode
/// where the tolerance allows it and, for [`WakeSummation::Auto`], the problem has at least
/// [`FEWEST_TREE_TARGETS`] targets and [`CROSSOVER_PAIRS`] segment-target pairs
/// ([`CROSSOVER_PAIRS_LONG_SHEETS`] for long sheets); else the direct kernel
/// ([`add_grid_induced_velocity_in`]).
///
/// # Panics
/// If `points` and `out` differ in length (a programming error).
pub fn add_lattice_velocity(
    config: &UvlmConfig,
    precision: Precision,
    grids: &[VortexGrid],
    points: &[[f64; 3]],
    out: &mut [[f64; 3]],
) {
    let tree = match config.wake_summation {
        WakeSummation::Direct => None,
        WakeSummation::Auto => TreeParameters::for_tolerance(config.wake_tolerance)
            .filter(|parameters| pays(grids, points.len(), config.core_radius_m, parameters)),
        WakeSummation::Tree => TreeParameters::for_tolerance(config.wake_tolerance),
    };
    match tree {
        None => add_grid_induced_velocity_in(precision, grids, points, config.core_radius_m, out),
        Some(parameters) => {
            add_tree_induced_velocity(
                precision,
                grids,
                points,
                config.core_radius_m,
                parameters,
                out,
            );
        }
    }
}

/// Whether the treecode with `parameters` pays for `targets` points against `grids` with the core
/// radius `core_radius_m` (m), by the crossovers measured.
fn pays(
    grids: &[VortexGrid],
    targets: usize,
    core_radius_m: f64,
    parameters: &TreeParameters,
) -> bool {
    let segments: usize = grids.iter().map(VortexGrid::segment_count).sum();
    let pairs = segments as f64 * targets as f64;
    if targets < FEWEST_TREE_TARGETS || pairs < CROSSOVER_PAIRS_LONG_SHEETS {
        return false;
    }
    if pairs >= CROSSOVER_PAIRS {
        return true;
    }
    let nodes = grids.iter().flat_map(|grid| {
        (0..grid.rows()).flat_map(move |i| (0..grid.cols()).map(move |j| grid.node(i, j)))
    });
    let (lo, hi) = bounds(nodes);
    let clearance_m = parameters.core_clearance * core_radius_m;
    norm(sub(hi, lo)) >= LONG_SHEETS_CLEARANCES * clearance_m
}

/// Add to `out[i]` the velocity (m/s) induced at `points[i]` by every edge of `grids`, by the
/// treecode with `parameters` in `precision`, whatever the problem size. `core_radius_m` is the
/// vortex core radius (m).
///
/// # Panics
/// If `points` and `out` differ in length (a programming error).
pub fn add_tree_induced_velocity(
    precision: Precision,
    grids: &[VortexGrid],
    points: &[[f64; 3]],
    core_radius_m: f64,
    parameters: TreeParameters,
    out: &mut [[f64; 3]],
) {
    assert_eq!(points.len(), out.len(), "one output per target point");
    if points.is_empty() {
        return;
    }
    // The target tree is built on one thread while the other builds the sources and their
    // moments: both builds are mostly serial, and they are independent.
    let terms = MultiIndices::new(parameters.order);
    let ((sources, moments), targets) = rayon::join(
        || {
            let sources = SourceTree::of_grids(grids);
            let moments = Moments::of(&sources, &terms);
            (sources, moments)
        },
        || TargetTree::build(points.to_vec()),
    );
    if sources.segments.is_empty() {
        return;
    }
    let field = Field {
        grids,
        sources: &sources,
        terms: &terms,
        moments: &moments,
        parameters,
        core_radius_m,
    };
    match precision {
        Precision::Double => tree_sum::<f64, LANES>(&field, &targets, out),
        Precision::Single => tree_sum::<f32, SINGLE_LANES>(&field, &targets, out),
    }
}

/// The treecode's sum over the leaves of `targets` in `R` with `L` target lanes.
fn tree_sum<R: Real, const L: usize>(field: &Field, targets: &TargetTree, out: &mut [[f64; 3]]) {
    // Velocities in the target tree's order, leaf by leaf (each leaf one task).
    let mut velocity = vec![[0.0; 3]; targets.positions.len()];
    let mut pieces: Vec<(usize, &mut [[f64; 3]])> = Vec::with_capacity(targets.boxes.leaves.len());
    let mut rest: &mut [[f64; 3]] = &mut velocity;
    for &leaf in &targets.boxes.leaves {
        let n = targets.boxes.nodes[leaf].len();
        let (head, tail) = rest.split_at_mut(n);
        pieces.push((leaf, head));
        rest = tail;
    }
    pieces.par_iter_mut().for_each_init(
        || LeafScratch::<R>::for_grids(field.grids),
        |scratch, (leaf, v)| {
            on_widest_instruction_set(
                #[inline(always)]
                || field.at_leaf::<R, L>(targets, *leaf, scratch, v),
            );
        },
    );
    for (k, v) in targets.order.iter().zip(&velocity) {
        for d in 0..3 {
            out[*k][d] += v[d];
        }
    }
}

/// Ends A and B of segment `k` (m).
fn segment_ends(s: &SegmentSet, k: usize) -> ([f64; 3], [f64; 3]) {
    ([s.ax[k], s.ay[k], s.az[k]], [s.bx[k], s.by[k], s.bz[k]])
}

/// One box of a tree: the items `begin..end` of the tree's order.
#[derive(Clone, Debug)]
struct Node {
    lo: [f64; 3],
    hi: [f64; 3],
    begin: usize,
    end: usize,
    /// Children, when the node was split.
    children: Option<[usize; 2]>,
}

impl Node {
    fn len(&self) -> usize {
        self.end - self.begin
    }

    fn centre(&self) -> [f64; 3] {
        std::array::from_fn(|d| 0.5 * (self.lo[d] + self.hi[d]))
    }

    /// Half the diagonal of the box (m).
    fn radius(&self) -> f64 {
        let h: [f64; 3] = std::array::from_fn(|d| 0.5 * (self.hi[d] - self.lo[d]));
        (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt()
    }
}

/// The boxes of a binary tree, numbered in preorder (children after their parent, the first
/// child's subtree before the second's), and its leaves in tree order (their item ranges tile
/// the tree's items).
struct Boxes {
    nodes: Vec<Node>,
    leaves: Vec<usize>,
}

impl Boxes {
    fn of(nodes: Vec<Node>) -> Self {
        let leaves = (0..nodes.len())
            .filter(|&id| nodes[id].children.is_none())
            .collect();
        Boxes { nodes, leaves }
    }
}

/// The subtree whose root boxes the subtrees `first` and `second` (in preorder, with item
/// ranges that follow each other); an empty side leaves the other as it is.
fn joined(first: Vec<Node>, second: Vec<Node>) -> Vec<Node> {
    if first.is_empty() {
        return second;
    }
    if second.is_empty() {
        return first;
    }
    let (a, b) = (&first[0], &second[0]);
    let root = Node {
        lo: std::array::from_fn(|d| a.lo[d].min(b.lo[d])),
        hi: std::array::from_fn(|d| a.hi[d].max(b.hi[d])),
        begin: a.begin,
        end: b.end,
        children: Some([1, 1 + first.len()]),
    };
    let mut nodes = Vec::with_capacity(1 + first.len() + second.len());
    nodes.push(root);
    for part in [first, second] {
        let offset = nodes.len();
        nodes.extend(part.into_iter().map(|mut node| {
            node.children = node.children.map(|c| c.map(|id| id + offset));
            node
        }));
    }
    nodes
}

/// The tree of the target points: boxes split at the median of their longest side.
struct TargetTree {
    boxes: Boxes,
    /// Index (into the caller's points) of the target at each position of the tree order.
    order: Vec<usize>,
    /// The target points (m), in the caller's order.
    positions: Vec<[f64; 3]>,
}

impl TargetTree {
    fn build(positions: Vec<[f64; 3]>) -> Self {
        let mut order: Vec<usize> = (0..positions.len()).collect();
        let nodes = target_subtree(&positions, &mut order, 0);
        TargetTree {
            boxes: Boxes::of(nodes),
            order,
            positions,
        }
    }
}

/// Targets that a subtree splits into two halves built in parallel: below, one thread builds it.
const PARALLEL_SUBTREE: usize = 8192;

/// The nodes of the target subtree over `order` (targets at positions `first..` of the tree
/// order), in preorder, with ranges in the whole tree's order. Sorts `order` in place.
fn target_subtree(positions: &[[f64; 3]], order: &mut [usize], first: usize) -> Vec<Node> {
    let n = order.len();
    if n <= TARGET_LEAF {
        let (lo, hi) = bounds(order.iter().map(|&k| positions[k]));
        return vec![Node {
            lo,
            hi,
            begin: first,
            end: first + n,
            children: None,
        }];
    }
    // Split along the longest side, at the median (ties by index). The coordinates are copied
    // out first so that the selection compares contiguous keys.
    let (lo, hi) = bounds(order.iter().map(|&k| positions[k]));
    let axis = (0..3)
        .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
        .expect("three axes");
    let mut keyed: Vec<(f64, usize)> = order.iter().map(|&k| (positions[k][axis], k)).collect();
    let mid = n / 2;
    keyed.select_nth_unstable_by(mid, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    for (o, (_, k)) in order.iter_mut().zip(keyed) {
        *o = k;
    }
    let (left, right) = order.split_at_mut(mid);
    let build = |part: &mut [usize], at: usize| target_subtree(positions, part, at);
    let (left, right) = if n >= PARALLEL_SUBTREE {
        rayon::join(|| build(left, first), || build(right, first + mid))
    } else {
        (build(left, first), build(right, first + mid))
    };
    joined(left, right)
}

/// Bounding box (lower and upper corners) of `points`.
fn bounds(points: impl Iterator<Item = [f64; 3]>) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for d in 0..3 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    (lo, hi)
}

/// The tree of the source segments: each grid split into patches of its edge slots (rows x
/// columns, halved along the longer side), the grids joined above them. The structure of the
/// sheets gives compact boxes without sorting: building it is one pass over the segments, in
/// preorder. Each leaf keeps its patch as runs of consecutive slots, for the grid kernel's direct
/// sums.
struct SourceTree {
    boxes: Boxes,
    /// The segments in tree order: box `s` holds `segments[begin..end]` (for the moments).
    segments: SegmentSet,
    /// The slot runs of the leaves, in tree order.
    runs: Vec<SlotRun>,
    /// Box `s` holds `runs[node_runs[s]]`.
    node_runs: Vec<std::ops::Range<usize>>,
}

impl SourceTree {
    fn of_grids(grids: &[VortexGrid]) -> Self {
        let total = grids.iter().map(VortexGrid::segment_count).sum();
        let mut builder = SourceBuilder {
            grids,
            nodes: Vec::new(),
            node_runs: Vec::new(),
            segments: SegmentSet::with_capacity(total),
            runs: Vec::new(),
        };
        if !grids.is_empty() {
            builder.grids(0..grids.len());
        }
        SourceTree {
            boxes: Boxes::of(builder.nodes),
            segments: builder.segments,
            runs: builder.runs,
            node_runs: builder.node_runs,
        }
    }

    /// The slot runs of box `node` (its leaves' runs, in tree order).
    fn runs_of(&self, node: usize) -> &[SlotRun] {
        &self.runs[self.node_runs[node].clone()]
    }
}

/// A source tree under construction: boxes are pushed in preorder, with their segments and slot
/// runs in tree order.
struct SourceBuilder<'a> {
    grids: &'a [VortexGrid],
    nodes: Vec<Node>,
    node_runs: Vec<std::ops::Range<usize>>,
    segments: SegmentSet,
    runs: Vec<SlotRun>,
}

impl SourceBuilder<'_> {
    /// The subtree of the grids numbered `range` (not empty), balanced over their count.
    fn grids(&mut self, range: std::ops::Range<usize>) {
        if range.len() == 1 {
            let grid = &self.grids[range.start];
            let whole = Patch {
                grid: range.start,
                rows: 0..grid.rows(),
                cols: 0..grid.cols(),
            };
            return self.patch(whole);
        }
        let mid = (range.start + range.end) / 2;
        self.parent(|b| b.grids(range.start..mid), |b| b.grids(mid..range.end));
    }

    /// The subtree of `patch`: a leaf (with no segments if it carries nothing, a point at its
    /// first node), or the parent of its halves.
    fn patch(&mut self, patch: Patch) {
        let grid = &self.grids[patch.grid];
        let (rows, cols) = (patch.rows.len(), patch.cols.len());
        if rows * cols > LEAF_SLOTS && (rows > 1 || patch.splits_columns()) {
            let (first, second) = patch.halves(grid);
            return self.parent(|b| b.patch(first), |b| b.patch(second));
        }
        let (begin, first_run) = (self.segments.len(), self.runs.len());
        let (rows, cols) = (patch.rows.clone(), patch.cols.clone());
        grid.append_patch_segments(rows.clone(), cols.clone(), &mut self.segments);
        let end = self.segments.len();
        let (lo, hi) = if begin == end {
            let corner = grid.node(rows.start, cols.start);
            (corner, corner)
        } else {
            self.runs.extend(patch.runs(grid));
            bounds((begin..end).flat_map(|k| {
                let (a, b) = segment_ends(&self.segments, k);
                [a, b]
            }))
        };
        self.nodes.push(Node {
            lo,
            hi,
            begin,
            end,
            children: None,
        });
        self.node_runs.push(first_run..self.runs.len());
    }

    /// A box over the two subtrees that `first` and `second` push after it.
    fn parent(&mut self, first: impl FnOnce(&mut Self), second: impl FnOnce(&mut Self)) {
        let id = self.nodes.len();
        self.nodes.push(Node {
            lo: [0.0; 3],
            hi: [0.0; 3],
            begin: 0,
            end: 0,
            children: None,
        });
        self.node_runs.push(0..0);
        first(self);
        let second_id = self.nodes.len();
        second(self);
        let (a, b) = (&self.nodes[id + 1], &self.nodes[second_id]);
        let node = Node {
            lo: std::array::from_fn(|d| a.lo[d].min(b.lo[d])),
            hi: std::array::from_fn(|d| a.hi[d].max(b.hi[d])),
            begin: a.begin,
            end: b.end,
            children: Some([id + 1, second_id]),
        };
        self.nodes[id] = node;
        self.node_runs[id] = self.node_runs[id + 1].start..self.node_runs[second_id].end;
    }
}

/// A rectangle of the edge slots of grid number `grid`. Its columns start on a whole lane of the
/// single-precision kernel and are split only at whole lanes, so that its rows are runs of the
/// grid kernel that fill its lanes (full-width rows are one run).
#[derive(Clone)]
struct Patch {
    grid: usize,
    rows: std::ops::Range<usize>,
    cols: std::ops::Range<usize>,
}

impl Patch {
    /// Whether the columns can be halved at a whole lane, leaving at least a lane on each side.
    fn splits_columns(&self) -> bool {
        self.cols.len() >= 2 * COLUMN_BAND
    }

    /// The patch's slots as runs: one for full-width rows, else one per row.
    fn runs(&self, grid: &VortexGrid) -> impl Iterator<Item = SlotRun> + '_ {
        let cols = grid.cols();
        let rows_per_run = if self.cols == (0..cols) {
            self.rows.len().max(1)
        } else {
            1
        };
        (self.rows.clone())
            .step_by(rows_per_run)
            .map(move |i| SlotRun {
                grid: self.grid,
                slots: i * cols + self.cols.start..(i + rows_per_run - 1) * cols + self.cols.end,
            })
    }

    /// The two halves of this patch, split across its longer side (measured through its
    /// middle, from the first slot's node to the node past the last slot).
    fn halves(&self, grid: &VortexGrid) -> (Patch, Patch) {
        let (rows, cols) = (self.rows.clone(), self.cols.clone());
        let last_row = rows.end.min(grid.rows() - 1);
        let last_col = cols.end.min(grid.cols() - 1);
        let (mid_row, mid_col) = ((rows.start + rows.end) / 2, (cols.start + cols.end) / 2);
        let along_rows = norm(sub(
            grid.node(last_row, mid_col.min(last_col)),
            grid.node(rows.start, mid_col.min(last_col)),
        ));
        let along_cols = norm(sub(
            grid.node(mid_row.min(last_row), last_col),
            grid.node(mid_row.min(last_row), cols.start),
        ));
        let split_rows = !self.splits_columns() || (rows.len() >= 2 && along_rows >= along_cols);
        let grid_index = self.grid;
        let part = |rows, cols| Patch {
            grid: grid_index,
            rows,
            cols,
        };
        if split_rows {
            (
                part(rows.start..mid_row, cols.clone()),
                part(mid_row..rows.end, cols),
            )
        } else {
            // Whole lanes on the first side, at least one lane on the second.
            let lane_col = cols.start + cols.len() / 2 / COLUMN_BAND * COLUMN_BAND;
            (
                part(rows.clone(), cols.start..lane_col),
                part(rows, lane_col..cols.end),
            )
        }
    }
}

/// Marks a multi-index with no neighbour in the table.
const NONE: usize = usize::MAX;

/// The multi-indices n = (nx, ny, nz) of total degree up to `order + 1`, graded (degree 0, then
/// 1, ...), with their neighbours: the terms of degree up to `order` are the moments, the rest
/// are needed for the gradient of the expansion.
struct MultiIndices {
    /// Moments per box: the terms of degree at most the order.
    moment_count: usize,
    exponent: Vec<[usize; 3]>,
    degree: Vec<usize>,
    /// Index of n - e_j (NONE where n_j = 0).
    minus_one: Vec<[usize; 3]>,
    /// Index of n - 2 e_j (NONE where n_j < 2).
    minus_two: Vec<[usize; 3]>,
    /// Index of n + e_j, for the moments.
    plus_one: Vec<[usize; 3]>,
    /// For the monomials h^n of degree >= 1: (index of n - e_j, j) for the first axis j with
    /// n_j > 0.
    monomial_parent: Vec<(usize, usize)>,
    /// For the moments: (index of m, index of n - m, binomial coefficient C(n, m)) for every
    /// m <= n, the terms of the shift of moments to another centre.
    shift: Vec<Vec<(usize, usize, f64)>>,
}

impl MultiIndices {
    fn new(order: usize) -> Self {
        let mut exponent = Vec::new();
        for degree in 0..=order + 1 {
            for nx in (0..=degree).rev() {
                for ny in (0..=degree - nx).rev() {
                    exponent.push([nx, ny, degree - nx - ny]);
                }
            }
        }
        let index = |n: [usize; 3]| exponent.iter().position(|&e| e == n).unwrap_or(NONE);
        let step = |n: [usize; 3], j: usize, by: usize| -> usize {
            if n[j] < by {
                return NONE;
            }
            let mut m = n;
            m[j] -= by;
            index(m)
        };
        let moment_count = (order + 1) * (order + 2) * (order + 3) / 6;
        let binomial = |n: usize, k: usize| -> f64 {
            (0..k).fold(1.0, |c, i| c * (n - i) as f64 / (i + 1) as f64)
        };
        let shift = exponent[..moment_count]
            .iter()
            .map(|&n| {
                let mut terms = Vec::new();
                for mx in 0..=n[0] {
                    for my in 0..=n[1] {
                        for mz in 0..=n[2] {
                            let m = [mx, my, mz];
                            let rest = [n[0] - mx, n[1] - my, n[2] - mz];
                            let c = (0..3).map(|d| binomial(n[d], m[d])).product();
                            terms.push((index(m), index(rest), c));
                        }
                    }
                }
                terms
            })
            .collect();
        let monomial_parent = exponent[..moment_count]
            .iter()
            .map(|&n| match (0..3).find(|&j| n[j] > 0) {
                Some(j) => (step(n, j, 1), j),
                None => (NONE, 0),
            })
            .collect();
        MultiIndices {
            moment_count,
            monomial_parent,
            degree: exponent.iter().map(|n| n.iter().sum()).collect(),
            minus_one: exponent
                .iter()
                .map(|&n| std::array::from_fn(|j| step(n, j, 1)))
                .collect(),
            minus_two: exponent
                .iter()
                .map(|&n| std::array::from_fn(|j| step(n, j, 2)))
                .collect(),
            plus_one: exponent[..moment_count]
                .iter()
                .map(|&n| {
                    std::array::from_fn(|j| {
                        let mut m = n;
                        m[j] += 1;
                        index(m)
                    })
                })
                .collect(),
            shift,
            exponent,
        }
    }

    /// The monomials h^n of the moments, into `out` (one per moment term).
    fn monomials(&self, h: [f64; 3], out: &mut [f64]) {
        out[0] = 1.0;
        for t in 1..self.moment_count {
            let (parent, j) = self.monomial_parent[t];
            out[t] = out[parent] * h[j];
        }
    }
}

/// Gauss-Legendre points and weights on [0, 1] exact for polynomials of degree `degree`.
fn gauss_on_unit_interval(degree: usize) -> Vec<(f64, f64)> {
    // Points on [-1, 1] with their weights, for 1 to 6 points.
    const RULES: [&[(f64, f64)]; 6] = [
        &[(0.0, 2.0)],
        &[
            (-0.577_350_269_189_625_8, 1.0),
            (0.577_350_269_189_625_8, 1.0),
        ],
        &[
            (-0.774_596_669_241_483_4, 0.555_555_555_555_555_6),
            (0.0, 0.888_888_888_888_888_8),
            (0.774_596_669_241_483_4, 0.555_555_555_555_555_6),
        ],
        &[
            (-0.861_136_311_594_052_6, 0.347_854_845_137_453_8),
            (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
            (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
            (0.861_136_311_594_052_6, 0.347_854_845_137_453_8),
        ],
        &[
            (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
            (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
            (0.0, 0.568_888_888_888_888_9),
            (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
            (0.906_179_845_938_664, 0.236_926_885_056_189_1),
        ],
        &[
            (-0.932_469_514_203_152, 0.171_324_492_379_170_4),
            (-0.661_209_386_466_264_5, 0.360_761_573_048_138_6),
            (-0.238_619_186_083_196_9, 0.467_913_934_572_691),
            (0.238_619_186_083_196_9, 0.467_913_934_572_691),
            (0.661_209_386_466_264_5, 0.360_761_573_048_138_6),
            (0.932_469_514_203_152, 0.171_324_492_379_170_4),
        ],
    ];
    let points = (degree / 2 + 1).min(RULES.len());
    RULES[points - 1]
        .iter()
        .map(|&(x, w)| (0.5 * (1.0 + x), 0.5 * w))
        .collect()
}

/// The moments about `centre` (m) of the segments `range` of `sorted`: for each moment term n,
/// sum of Gamma (B - A) times the integral along the segment of (centre - y)^n, by Gauss-Legendre
/// (exact for these polynomials).
#[cfg(test)]
fn segment_moments(
    terms: &MultiIndices,
    sorted: &SegmentSet,
    range: std::ops::Range<usize>,
    centre: [f64; 3],
) -> Vec<[f64; 3]> {
    let count = terms.moment_count;
    let rule = gauss_on_unit_interval(terms.degree[count - 1]);
    let mut moments = vec![[0.0; 3]; count];
    let mut power = vec![0.0; count];
    add_segment_moments(
        terms,
        &rule,
        sorted,
        range,
        centre,
        &mut power,
        &mut moments,
    );
    moments
}

/// Add to `moments` the moments of [`segment_moments`] with the Gauss-Legendre `rule`;
/// `power` is scratch of one entry per moment term.
fn add_segment_moments(
    terms: &MultiIndices,
    rule: &[(f64, f64)],
    sorted: &SegmentSet,
    range: std::ops::Range<usize>,
    centre: [f64; 3],
    power: &mut [f64],
    moments: &mut [[f64; 3]],
) {
    for k in range {
        let (a, b) = segment_ends(sorted, k);
        let element: [f64; 3] = std::array::from_fn(|d| sorted.gamma[k] * (b[d] - a[d]));
        for &(t, w) in rule {
            let h = std::array::from_fn(|d| centre[d] - (a[d] + t * (b[d] - a[d])));
            terms.monomials(h, power);
            for (m, &p) in moments.iter_mut().zip(power.iter()) {
                for d in 0..3 {
                    m[d] += w * p * element[d];
                }
            }
        }
    }
}

/// The multipole moments of every source box about its centre: `moment_count` vectors per node.
struct Moments {
    count: usize,
    values: Vec<[f64; 3]>,
}

impl Moments {
    fn of(sources: &SourceTree, terms: &MultiIndices) -> Self {
        let (nodes, leaves) = (&sources.boxes.nodes, &sources.boxes.leaves);
        let count = terms.moment_count;
        let mut moments = Moments {
            count,
            values: vec![[0.0; 3]; count * nodes.len()],
        };
        // Leaves from their segments, in parallel.
        let rule = gauss_on_unit_interval(terms.degree[count - 1]);
        let mut leaf_moments = vec![[0.0; 3]; count * leaves.len()];
        leaf_moments
            .par_chunks_mut(count)
            .zip(leaves.par_iter())
            .for_each_init(
                || vec![0.0; count],
                |power, (m, &leaf)| {
                    let node = &nodes[leaf];
                    let (range, centre) = (node.begin..node.end, node.centre());
                    add_segment_moments(terms, &rule, &sources.segments, range, centre, power, m);
                },
            );
        for (&leaf, m) in leaves.iter().zip(leaf_moments.chunks(count)) {
            moments.values[leaf * count..(leaf + 1) * count].copy_from_slice(m);
        }
        // Parents from their children (children are numbered after their parent).
        let mut power = vec![0.0; count];
        for id in (0..nodes.len()).rev() {
            let Some(children) = nodes[id].children else {
                continue;
            };
            let c = nodes[id].centre();
            for child in children {
                let cc = nodes[child].centre();
                terms.monomials(std::array::from_fn(|d| c[d] - cc[d]), &mut power);
                for n in 0..count {
                    let mut sum = [0.0; 3];
                    for &(m, rest, binomial) in &terms.shift[n] {
                        let from = moments.values[child * count + m];
                        for d in 0..3 {
                            sum[d] += binomial * power[rest] * from[d];
                        }
                    }
                    for (total, part) in moments.values[id * count + n].iter_mut().zip(sum) {
                        *total += part;
                    }
                }
            }
        }
        moments
    }

    fn of_node(&self, node: usize) -> &[[f64; 3]] {
        &self.values[node * self.count..(node + 1) * self.count]
    }
}

/// Everything a target leaf reads: the source tree with its segments, the expansion's terms and
/// moments.
struct Field<'a> {
    grids: &'a [VortexGrid],
    sources: &'a SourceTree,
    terms: &'a MultiIndices,
    moments: &'a Moments,
    parameters: TreeParameters,
    core_radius_m: f64,
}

/// Per-task scratch, reused from leaf to leaf.
struct LeafScratch<R: Real> {
    stack: Vec<usize>,
    far: Vec<usize>,
    near: Vec<usize>,
    /// The near boxes' slot runs, sorted and merged.
    runs: Vec<SlotRun>,
    /// The grid kernel's node vectors.
    nodes: NodeVectors<R>,
    /// Taylor coefficients a_n, one lane array per term (as flat lanes).
    coefficients: Vec<R>,
}

impl<R: Real> LeafScratch<R> {
    fn for_grids(grids: &[VortexGrid]) -> Self {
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
fn merge_runs(runs: &mut Vec<SlotRun>) {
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
    fn at_leaf<R: Real, const L: usize>(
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
fn expansion_at<R: Real, const L: usize>(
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

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::benchmark::wake_sum::rolled_up_wake;
    use crate::vlm::kernel::{add_induced_velocity, SINGLE_PRECISION_TOLERANCE};

    /// A source tree of one box holding `segments`.
    fn one_box(segments: SegmentSet) -> SourceTree {
        let ends = (0..segments.len()).flat_map(|k| {
            let (a, b) = segment_ends(&segments, k);
            [a, b]
        });
        let (lo, hi) = bounds(ends);
        let leaf = Node {
            lo,
            hi,
            begin: 0,
            end: segments.len(),
            children: None,
        };
        SourceTree {
            boxes: Boxes::of(vec![leaf]),
            segments,
            runs: Vec::new(),
            node_runs: std::iter::once(0..0).collect(),
        }
    }

    #[test]
    fn patches_hold_every_carrying_edge_once_inside_nested_boxes() {
        // A wide sheet (split across its columns too) and a narrow one, with the wide one's image.
        let (wide, _) = rolled_up_wake(9, 40);
        let (narrow, _) = rolled_up_wake(30, 6);
        let image = wide.mirror_image();
        let grids = [wide, narrow, image];
        let tree = SourceTree::of_grids(&grids);
        // The same segments as the grids' own list, in another order.
        let key = |s: &SegmentSet, k: usize| {
            let (a, b) = segment_ends(s, k);
            [a, b]
                .concat()
                .into_iter()
                .chain([s.gamma[k]])
                .map(f64::to_bits)
                .collect::<Vec<_>>()
        };
        let mut expected = SegmentSet::default();
        for grid in &grids {
            grid.append_segments(&mut expected);
        }
        let sorted_keys = |s: &SegmentSet| {
            let mut keys: Vec<_> = (0..s.len()).map(|k| key(s, k)).collect();
            keys.sort();
            keys
        };
        assert_eq!(sorted_keys(&tree.segments), sorted_keys(&expected));
        // Leaves tile the segments and the runs in order, each at most 2 LEAF_SLOTS segments;
        // every box holds its segments and its children's.
        let nodes = &tree.boxes.nodes;
        let (mut next, mut next_run) = (0, 0);
        for &leaf in &tree.boxes.leaves {
            assert_eq!(nodes[leaf].begin, next);
            assert_eq!(tree.node_runs[leaf].start, next_run);
            assert!(nodes[leaf].len() <= 2 * LEAF_SLOTS);
            next = nodes[leaf].end;
            next_run = tree.node_runs[leaf].end;
        }
        assert_eq!((next, next_run), (tree.segments.len(), tree.runs.len()));
        assert!(tree.boxes.leaves.len() > grids.len(), "the grids are split");
        for (id, node) in nodes.iter().enumerate() {
            for k in node.begin..node.end {
                let (a, b) = segment_ends(&tree.segments, k);
                for d in 0..3 {
                    assert!(node.lo[d] <= a[d].min(b[d]) && a[d].max(b[d]) <= node.hi[d]);
                }
            }
            if let Some([first, second]) = node.children {
                assert_eq!(first, id + 1, "preorder");
                assert_eq!(nodes[first].begin, node.begin);
                assert_eq!(nodes[first].end, nodes[second].begin);
                assert_eq!(nodes[second].end, node.end);
                assert_eq!(tree.node_runs[first].end, tree.node_runs[second].start);
            }
        }
        // The runs cover every edge slot that carries circulation once, and nothing else.
        for (g, grid) in grids.iter().enumerate() {
            let mut covered = vec![0; grid.rows() * grid.cols()];
            for run in tree.runs.iter().filter(|run| run.grid == g) {
                for slot in run.slots.clone() {
                    covered[slot] += 1;
                }
            }
            let mut carrying = SegmentSet::default();
            for (slot, &times) in covered.iter().enumerate() {
                let (i, j) = (slot / grid.cols(), slot % grid.cols());
                let before = carrying.len();
                grid.append_patch_segments(i..i + 1, j..j + 1, &mut carrying);
                assert!(times <= 1, "slot {slot} of grid {g} in {times} runs");
                assert!(
                    times == 1 || carrying.len() == before,
                    "slot {slot} left out"
                );
            }
        }
    }

    #[test]
    fn runs_that_meet_are_merged_in_order() {
        let run = |grid, slots| SlotRun { grid, slots };
        let mut runs = vec![
            run(1, 0..9),
            run(0, 18..27),
            run(0, 0..9),
            run(0, 9..18),
            run(1, 20..30),
        ];
        merge_runs(&mut runs);
        assert_eq!(runs, [run(0, 0..27), run(1, 0..9), run(1, 20..30)]);
    }

    /// `n` segments of varied length, direction and circulation inside the unit cube.
    fn cluster(n: usize) -> SegmentSet {
        let mut s = SegmentSet::default();
        for k in 0..n {
            let t = k as f64;
            let a = [(0.37 * t).sin(), (0.61 * t).cos(), (0.23 * t).sin()];
            let b = [
                a[0] + 0.3 * (1.3 * t).cos(),
                a[1] + 0.2 * (0.7 * t).sin(),
                a[2] - 0.25,
            ];
            s.push(
                a.map(|x| 0.5 * x),
                b.map(|x| 0.5 * x),
                1.0 + 0.5 * (0.9 * t).cos(),
            );
        }
        s
    }

    #[test]
    fn the_expansion_converges_geometrically_with_its_order() {
        // Targets 4 box radii away in eight directions, against the singular direct sum.
        let segments = cluster(30);
        let tree = one_box(segments.clone());
        let centre = tree.boxes.nodes[0].centre();
        let radius = tree.boxes.nodes[0].radius();
        let targets: Vec<[f64; 3]> = (0..LANES)
            .map(|l| {
                let angle = 0.8 * l as f64;
                let direction = [angle.cos(), angle.sin(), 0.4 * (2.0 * angle).cos()];
                let length = norm(direction);
                std::array::from_fn(|d| centre[d] + 4.0 * radius * direction[d] / length)
            })
            .collect();
        let mut exact = vec![[0.0; 3]; LANES];
        add_induced_velocity(&segments, &targets, 0.0, &mut exact);
        let scale = exact.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut errors = Vec::new();
        for order in 1..=7 {
            let terms = MultiIndices::new(order);
            let moments = Moments::of(&tree, &terms);
            let r = std::array::from_fn(|d| std::array::from_fn(|l| targets[l][d] - centre[d]));
            let v = expansion_at::<f64, LANES>(&terms, r, moments.of_node(0), &mut Vec::new());
            let error = (0..LANES)
                .flat_map(|l| (0..3).map(move |d| (l, d)))
                .map(|(l, d)| (INV_FOUR_PI * v[d][l] - exact[l][d]).abs())
                .fold(0.0f64, f64::max);
            errors.push(error / scale);
        }
        // theta = 1/4: each order gains at least a factor 2.5 (about 4 in theory).
        for pair in errors.windows(2) {
            assert!(pair[1] < pair[0] / 2.5, "{errors:?}");
        }
        assert!(errors[6] < 1e-5, "{errors:?}");
    }

    #[test]
    fn shifted_moments_equal_the_moments_about_the_parent() {
        let (grid, _) = rolled_up_wake(6, 8);
        let tree = SourceTree::of_grids(&[grid]);
        assert!(tree.boxes.nodes[0].children.is_some(), "the root is split");
        let terms = MultiIndices::new(5);
        let shifted = Moments::of(&tree, &terms);
        let all = 0..tree.segments.len();
        let direct = segment_moments(&terms, &tree.segments, all, tree.boxes.nodes[0].centre());
        let scale = direct.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        for (s, d) in shifted
            .of_node(0)
            .iter()
            .flatten()
            .zip(direct.iter().flatten())
        {
            assert!((s - d).abs() <= 1e-12 * scale, "{s} against {d}");
        }
    }

    #[test]
    fn single_and_double_precision_trees_agree_within_the_single_tolerance() {
        let (grid, _) = rolled_up_wake(12, 16);
        let grids = [grid];
        let points: Vec<[f64; 3]> = (0..300)
            .map(|k| {
                let t = k as f64;
                [
                    2.0 * (0.11 * t).sin(),
                    2.0 * (0.07 * t).cos(),
                    0.3 * (0.05 * t).sin(),
                ]
            })
            .collect();
        let parameters = TreeParameters::for_tolerance(1e-4).expect("served");
        let run = |precision| {
            let mut v = vec![[0.0; 3]; points.len()];
            add_tree_induced_velocity(precision, &grids, &points, 1e-3, parameters, &mut v);
            v
        };
        let (single, double) = (run(Precision::Single), run(Precision::Double));
        let scale = double.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        for (s, d) in single.iter().flatten().zip(double.iter().flatten()) {
            assert!(
                (s - d).abs() <= 0.1 * SINGLE_PRECISION_TOLERANCE * scale,
                "{s} against {d}"
            );
        }
    }
}
