//! The Biot-Savart sum of a large wake in O(N log N): a Barnes-Hut treecode with Cartesian
//! multipole moments of the vortex segments.
//!
//! The solver sums every step's Biot-Savart velocities at the wake nodes (the free-wake
//! convection), at the control points (the wake's normal wash) and at the bound legs' midpoints
//! (the loads). When the convection takes the treecode, the step's lattice is built into
//! [`SourceField`]s once and all three sums walk them ([`add_fields_velocity`], see
//! `vlm/step_fields.rs`); otherwise each sum goes through [`add_lattice_velocity`], and small
//! problems stay on the direct kernel.
//!
//! Sources (the vortex segments, mirror images included) keep the structure of their sheets:
//! each [`VortexGrid`]'s edge slots are halved along the longer side (columns only at whole SIMD
//! lanes) into patches of a few dozen segments, and the grids' subtrees are joined above them,
//! in one pass in preorder without sorting. Each leaf keeps its patch as runs of consecutive
//! slots, which is what the near-field kernel sums. Targets go into a binary tree of boxes split
//! near the median of the longest side (after whole lanes of 16 points), in leaves of 16 or 32
//! points. For every source box the moments of its vorticity about the box centre c are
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
//! between their centres is far; other boxes are opened, and leaves that are near are summed
//! directly, by the exact regularized law of the direct sum itself, evaluated as the grid kernel
//! of [`super::kernel`] evaluates each pair, over the near leaves' slot runs (sorted and joined
//! where they meet) with the leaf's targets in the SIMD lanes: each node's vectors to a lane of
//! targets are computed once and kept over two rows, about one node per slot. The far boxes are
//! not evaluated at every target: their series are translated into one local Taylor series about
//! the leaf's centre (`local.rs`, one translation per far box and leaf, in the sum's precision),
//! which each target then evaluates. The error falls as theta^(p + 1); the order and theta come
//! from the relative tolerance and the sheets' size ([`TreeParameters::for_tolerance`], measured:
//! the error is max |v_tree - v_direct| / max |v_direct| over all targets).
//!
//! Both sums run in the precision [`UvlmConfig::summation_precision`] asks: coordinates relative
//! to a box centre are formed in `f64` and then rounded, so a single-precision sum loses nothing
//! to the wake's distance from the origin.
//!
//! Deterministic: the trees are built in a fixed order (ties broken by index), every target leaf
//! is one task with a fixed summation order, so the result has the same bits for the same input
//! whatever the thread count.
//!
//! The parts: `boxes.rs` (boxes and the target tree), `sources.rs` (the source tree over the
//! lattices' edge slots), `moments.rs` (the multipole moments and their shift), `field.rs` (the
//! walk of the source tree from each target leaf and its near runs), `local.rs` (the local series
//! of the far boxes) and this file (the tolerance table, the crossover and the entry points).

mod boxes;
mod field;
mod local;
mod moments;
mod sources;
#[cfg(test)]
mod tests;

use rayon::prelude::*;

use super::config::{UvlmConfig, WakeSummation};
use super::kernel::{
    add_grid_induced_velocity_in, on_widest_instruction_set, Precision, Real, SegmentSet,
    VortexGrid, LANES, SINGLE_LANES,
};

pub(in crate::vlm) use boxes::bounds;
use boxes::TargetTree;
use field::{Field, LeafScratch};
use local::LocalTerms;
use moments::{Moments, MultiIndices};
use sources::SourceTree;

/// From this many segment-target pairs on the treecode is used whatever the sheets' shape
/// (measured at the default tolerance in single precision, `uvlm-fmu bench --treecode`,
/// docs/performance.md): on rolled-up wakes of 1e4 segments it is 3 times faster than the direct
/// sum at 5e7 pairs.
pub const CROSSOVER_PAIRS: f64 = 3.0e7;

/// The crossover of sheets that extend over at least [`LONG_SHEETS_CLEARANCES`] core
/// clearances, enough of them then far from any target. Measured on the peer cases' own wakes
/// (`peer_case_wake`, best of 40 sums each, the direct sum in single precision): the tree matched
/// the direct sum on AR 4 after 60 to 70 steps (549 to 639 targets, 1.2e6 to 1.6e6 pairs) and on
/// AR 8 after 35 to 40 (612 to 697 targets, 1.8e6 to 2.3e6 pairs), and was faster from there on
/// (1.2 against 2.1 ms on AR 4 @ 100, 2.1 against 3.2 ms on AR 8 @ 60). With this crossover and
/// [`FEWEST_TREE_TARGETS`] the AR 4 case takes the tree from about step 78 (was 113), 9 % faster
/// (0.300-0.312 s against 0.331-0.345 s, minimums of seven solves, three alternating rounds);
/// AR 8 from about step 39 (was 60), the same within the noise. Shorter sheets stay direct
/// below [`CROSSOVER_PAIRS`], where the clearance keeps most of them near.
pub const CROSSOVER_PAIRS_LONG_SHEETS: f64 = 2.0e6;

/// Extent (diagonal of the sheets' bounding box), in core clearances
/// ([`TreeParameters::core_clearance`] core radii), from which sheets count as long: the AR 8
/// peer case's mirrored wake, 8 m across, is at 5 clearances from step 25 on, before it has
/// [`FEWEST_TREE_TARGETS`] nodes.
pub const LONG_SHEETS_CLEARANCES: f64 = 5.0;

/// Fewest targets for the treecode under [`WakeSummation::Auto`]: building the source tree and
/// its moments costs about as much as summing a few hundred targets directly (0.4 to 0.6 ms on
/// the peer cases' last wakes). A wing's few hundred control points and bound legs take the
/// treecode only through the fields the convection's decision built (`vlm/step_fields.rs`).
pub const FEWEST_TREE_TARGETS: usize = 640;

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
    /// Parameters that keep max |error| / max |v| under `tolerance` (relative) on sheets of
    /// `segments` segments, from the accuracy measured on rolled-up wakes of 1e3 to 1e5 segments
    /// and on the solver's own free wakes ([`TOLERANCE_TABLE`]); `None` below the table's
    /// tightest tolerance, where only the direct sum is exact enough.
    pub fn for_tolerance(tolerance: f64, segments: usize) -> Option<Self> {
        let row = TOLERANCE_TABLE
            .iter()
            .find(|row| tolerance >= row.tightest)?;
        Some(if segments >= LARGE_SHEET_SEGMENTS {
            row.large
        } else {
            row.small
        })
    }
}

/// Sheets of at least this many segments (mirror images included) take a row's `large`
/// parameters: from about 1e4 segments on, the near field saved by a higher order at a wider
/// angle outweighs its dearer moments (measured at 1e-4 on rolled-up wakes, theta 0.35 with
/// p = 4 against theta 0.3 with p = 3: 0.011 s against 0.011 s at 5e3 segments, 0.054 s against
/// 0.064 s at 2e4 and 0.75 s against 1.0 s at 2e5).
pub const LARGE_SHEET_SEGMENTS: usize = 10_000;

/// One row of [`TOLERANCE_TABLE`]: the parameters that serve tolerances from `tightest` up to
/// the looser row's, on sheets under [`LARGE_SHEET_SEGMENTS`] segments (`small`) and from it on
/// (`large`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToleranceRow {
    /// Tightest relative tolerance the row serves.
    pub tightest: f64,
    /// Parameters for smaller sheets.
    pub small: TreeParameters,
    /// Parameters for larger sheets.
    pub large: TreeParameters,
}

/// A row with the same parameters at every size.
const fn row(tightest: f64, theta: f64, order: usize, core_clearance: f64) -> ToleranceRow {
    let parameters = TreeParameters {
        theta,
        order,
        core_clearance,
    };
    ToleranceRow {
        tightest,
        small: parameters,
        large: parameters,
    }
}

/// The treecode's parameters by tolerance (loosest first) and sheet size, measured on rolled-up wakes with a
/// core of 0.03 chord (`uvlm-fmu bench --treecode`, docs/performance.md), on the same wake
/// mirrored as the solver holds it, and on the solver's own free wakes of the peer cases
/// ([`crate::benchmark::wake_sum::peer_case_wake`]). The solver's wakes are the hardest: their
/// starting vortex and bound lattice are far more concentrated than the synthetic sheets, and
/// the parameters fitted to the synthetic sheets alone gave 1.6e-3, 1.8e-4 and 1.3e-5 there at
/// the tolerances 1e-3, 1e-4 and 1e-5. Two errors: the
/// truncation of the expansion, about theta^(p + 1) of a far box's velocity; and the core,
/// which the expansion leaves out. The segment law's core acts along each segment's whole line
/// (the velocity is scaled by d^2 / (d^2 + r_c^2) of the distance d to the line), so a box far
/// away is off by about r_c / distance of its velocity at targets near the extensions of its
/// segments: the tighter tolerances keep boxes much farther away in core radii (with the 0.03
/// chord core of the peer cases, so far that from 1e-6 on the treecode is no faster than the
/// direct sum; with the 1e-4 chord core of most case files the clearance costs nothing).
pub const TOLERANCE_TABLE: [ToleranceRow; 6] = [
    row(1e-3, 0.45, 4, 30.0),
    ToleranceRow {
        large: TreeParameters {
            theta: 0.35,
            order: 4,
            core_clearance: 60.0,
        },
        ..row(1e-4, 0.3, 3, 60.0)
    },
    row(1e-5, 0.35, 5, 200.0),
    row(1e-6, 0.4, 6, 1000.0),
    row(1e-7, 0.35, 7, 1500.0),
    row(1e-8, 0.35, 7, 3000.0),
];

/// Add to `out[i]` the velocity (m/s) induced at `points[i]` by every edge of `grids`, in
/// `precision` (the solver passes [`UvlmConfig::summation_precision`] where single precision is
/// safe), as `config` asks (its core radius, `wake_tolerance` and `wake_summation`): the treecode
/// when [`tree_parameters_by_size`] gives it parameters, else the direct kernel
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
    match tree_parameters(config, grids, points.len()) {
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

/// Vortex lattices as a sum takes them: grids, summed as [`add_lattice_velocity`] chooses, or
/// treecode fields already built ([`add_fields_velocity`]).
#[derive(Clone, Copy, Debug)]
pub enum Sources<'a> {
    /// Grids (m, m^2/s), the method chosen by the problem's size.
    Grids(&'a [VortexGrid]),
    /// Treecode fields built with one set of parameters.
    Fields(&'a [&'a SourceField]),
}

/// Add to `out[i]` the velocity (m/s) induced at `points[i]` (m) by `sources` in `precision`,
/// with the core radius of `config`.
///
/// # Panics
/// If `points` and `out` differ in length (a programming error).
pub fn add_sources_velocity(
    config: &UvlmConfig,
    precision: Precision,
    sources: Sources<'_>,
    points: &[[f64; 3]],
    out: &mut [[f64; 3]],
) {
    match sources {
        Sources::Grids(grids) => add_lattice_velocity(config, precision, grids, points, out),
        Sources::Fields(fields) => {
            let targets = Targets::new(points);
            add_fields_velocity(precision, fields, &targets, config.core_radius_m, out);
        }
    }
}

/// The treecode's parameters for summing `grids` at `targets` points as `config` asks, or `None`
/// for the direct sum ([`tree_parameters_by_size`] with the grids' segments and extent).
fn tree_parameters(
    config: &UvlmConfig,
    grids: &[VortexGrid],
    targets: usize,
) -> Option<TreeParameters> {
    let segments = grids.iter().map(VortexGrid::segment_count).sum();
    let extent_m = || {
        let nodes = grids.iter().flat_map(|grid| {
            (0..grid.rows()).flat_map(move |i| (0..grid.cols()).map(move |j| grid.node(i, j)))
        });
        let (lo, hi) = bounds(nodes);
        norm(sub(hi, lo))
    };
    tree_parameters_by_size(config, segments, targets, extent_m)
}

/// The treecode's parameters for summing `segments` segments at `targets` points as `config`
/// asks, or `None` for the direct sum: none for [`WakeSummation::Direct`] or a tolerance the
/// treecode does not serve; for [`WakeSummation::Auto`] only when the problem has at least
/// [`FEWEST_TREE_TARGETS`] targets and [`CROSSOVER_PAIRS`] segment-target pairs
/// ([`CROSSOVER_PAIRS_LONG_SHEETS`] for sheets whose nodes' bounding box has a diagonal,
/// `extent_m()` in m, of [`LONG_SHEETS_CLEARANCES`] core clearances).
pub fn tree_parameters_by_size(
    config: &UvlmConfig,
    segments: usize,
    targets: usize,
    extent_m: impl FnOnce() -> f64,
) -> Option<TreeParameters> {
    let parameters = TreeParameters::for_tolerance(config.wake_tolerance, segments);
    match config.wake_summation {
        WakeSummation::Direct => None,
        WakeSummation::Auto => {
            parameters.filter(|p| pays(segments, targets, config.core_radius_m, p, extent_m))
        }
        WakeSummation::Tree => parameters,
    }
}

/// Whether the treecode with `parameters` pays for `targets` points against `segments` segments
/// of extent `extent_m()` (m) with the core radius `core_radius_m` (m), by the crossovers
/// measured.
fn pays(
    segments: usize,
    targets: usize,
    core_radius_m: f64,
    parameters: &TreeParameters,
    extent_m: impl FnOnce() -> f64,
) -> bool {
    let pairs = segments as f64 * targets as f64;
    if targets < FEWEST_TREE_TARGETS || pairs < CROSSOVER_PAIRS_LONG_SHEETS {
        return false;
    }
    if pairs >= CROSSOVER_PAIRS {
        return true;
    }
    let clearance_m = parameters.core_clearance * core_radius_m;
    extent_m() >= LONG_SHEETS_CLEARANCES * clearance_m
}

/// Vortex sheets made ready for the treecode: their source tree and its multipole moments,
/// built once and summed at any number of target sets ([`add_fields_velocity`]). The solver
/// builds a step's sheets once and sums them at the control points, the bound legs and the next
/// step's wake nodes.
pub struct SourceField {
    grids: Vec<VortexGrid>,
    sources: SourceTree,
    moments: Moments,
    parameters: TreeParameters,
}

impl SourceField {
    /// The source tree of `grids` (m, m^2/s) with the moments of `parameters`.
    pub fn new(grids: Vec<VortexGrid>, parameters: TreeParameters) -> Self {
        let sources = SourceTree::of_grids(&grids);
        let moments = Moments::of(&sources, &MultiIndices::new(parameters.order));
        SourceField {
            grids,
            sources,
            moments,
            parameters,
        }
    }

    /// The field of the mirror images of this field's grids in the plane y = 0
    /// ([`VortexGrid::mirror_image`]): what [`SourceField::new`] builds of them, reflected from
    /// this one's tree and moments instead of built again.
    pub fn mirror_image(&self) -> Self {
        let terms = MultiIndices::new(self.parameters.order);
        SourceField {
            grids: self.grids.iter().map(VortexGrid::mirror_image).collect(),
            sources: self.sources.mirror_image(),
            moments: self.moments.mirror_image(&terms),
            parameters: self.parameters,
        }
    }

    /// The parameters the field was built with.
    pub fn parameters(&self) -> TreeParameters {
        self.parameters
    }
}

impl std::fmt::Debug for SourceField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SourceField")
            .field("grids", &self.grids.len())
            .field("segments", &self.sources.segments.len())
            .field("parameters", &self.parameters)
            .finish()
    }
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
    let (field, targets) = rayon::join(
        || SourceField::new(grids.to_vec(), parameters),
        || TargetTree::build(points.to_vec()),
    );
    fields_sum(precision, &[&field], &targets, core_radius_m, out);
}

/// Target points (m) sorted into the treecode's tree once, to be summed at by
/// [`add_fields_velocity`] (the solver sorts a step's wake nodes while it builds the step's
/// source fields).
pub struct Targets(TargetTree);

impl Targets {
    /// The tree of `points` (m).
    pub fn new(points: &[[f64; 3]]) -> Self {
        Targets(TargetTree::build(points.to_vec()))
    }

    /// Number of target points.
    pub fn len(&self) -> usize {
        self.0.positions.len()
    }

    /// Whether there are no target points.
    pub fn is_empty(&self) -> bool {
        self.0.positions.is_empty()
    }
}

impl std::fmt::Debug for Targets {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Targets")
            .field("points", &self.len())
            .finish()
    }
}

/// Add to `out[i]` the velocity (m/s) induced at target `i` of `targets` by every field of
/// `fields`, by the treecode in `precision`. `core_radius_m` is the vortex core radius (m).
///
/// # Panics
/// If `targets` and `out` differ in length, or the fields were built with different parameters
/// (programming errors).
pub fn add_fields_velocity(
    precision: Precision,
    fields: &[&SourceField],
    targets: &Targets,
    core_radius_m: f64,
    out: &mut [[f64; 3]],
) {
    assert_eq!(targets.len(), out.len(), "one output per target point");
    if targets.is_empty() || fields.is_empty() {
        return;
    }
    fields_sum(precision, fields, &targets.0, core_radius_m, out);
}

/// The treecode's sum of `fields` (not empty, one set of parameters) at `targets`, added to
/// `out` in the order the targets were given.
fn fields_sum(
    precision: Precision,
    fields: &[&SourceField],
    targets: &TargetTree,
    core_radius_m: f64,
    out: &mut [[f64; 3]],
) {
    let parameters = fields[0].parameters;
    assert!(
        fields.iter().all(|f| f.parameters == parameters),
        "the fields of one sum share their parameters"
    );
    if fields.iter().all(|f| f.sources.segments.is_empty()) {
        return;
    }
    let local = LocalTerms::new(&parameters);
    let field = Field {
        parts: fields,
        local: &local,
        parameters,
        core_radius_m,
    };
    match precision {
        Precision::Double => tree_sum::<f64, LANES>(&field, targets, out),
        Precision::Single => tree_sum::<f32, SINGLE_LANES>(&field, targets, out),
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
    pieces
        .par_iter_mut()
        .for_each_init(LeafScratch::<R, L>::new, |scratch, (leaf, v)| {
            on_widest_instruction_set(
                #[inline(always)]
                || field.at_leaf::<R, L>(targets, *leaf, scratch, v),
            );
        });
    for (k, v) in targets.order.iter().zip(&velocity) {
        for d in 0..3 {
            out[*k][d] += v[d];
        }
    }
}

/// Ends A and B of segment `k` (m).
#[inline]
pub(super) fn segment_ends(s: &SegmentSet, k: usize) -> ([f64; 3], [f64; 3]) {
    ([s.ax[k], s.ay[k], s.az[k]], [s.bx[k], s.by[k], s.bz[k]])
}

#[inline]
pub(super) fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

#[inline]
pub(super) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
