//! The treecode ([`crate::vlm::treecode`]) against the direct kernel on rolled-up wakes: the
//! accuracy at every wake node for a range of tolerances, and the cost growth with wake size.
//!
//! The wake is a synthetic but realistic free lattice: a sheet of vortex rings behind a wing of
//! span 2 m and chord 0.25 m (aspect ratio 8) carrying an elliptic circulation that oscillates
//! with age (so that both the trailing and the shed edges carry circulation), its outer parts
//! wound into a spiral about each tip vortex more tightly the older the row, like a wake in
//! roll-up (Kaden's spiral: winding angle growing with age and with the inverse distance from the
//! vortex centre). Targets are the sheet's own nodes, as in a free-wake step; the core radius is
//! 0.03 chord.

use std::time::Instant;

use serde::Serialize;

use super::cases::{CaseResult, PeerCase, Wake};
use crate::vlm::kernel::{
    add_grid_induced_velocity, add_grid_induced_velocity_in, Precision, VortexGrid,
    SINGLE_PRECISION_TOLERANCE,
};
use crate::vlm::treecode::{add_tree_induced_velocity, TreeParameters};
use crate::vlm::{ShapeBasis, UnsteadySolver, WakeSummation};

/// Chord of the wing behind which the wake is shed (m).
const CHORD_M: f64 = 0.25;
/// Semi-span (m).
const SEMI_SPAN_M: f64 = 1.0;
/// Core radius (m): 0.03 chord.
pub const CORE_RADIUS_M: f64 = 0.03 * CHORD_M;

/// A rolled-up wake of `rows x spanwise` rings (about 2 rows x spanwise segments), with its
/// nodes as the target points.
pub fn rolled_up_wake(rows: usize, spanwise: usize) -> (VortexGrid, Vec<[f64; 3]>) {
    let dx = CHORD_M / 4.0;
    let node = |i: usize, j: usize| -> [f64; 3] {
        let x = dx * i as f64;
        let eta = -1.0 + 2.0 * j as f64 / spanwise as f64;
        let age = x / CHORD_M;
        // Outboard of |eta| = 0.6 the sheet winds about the tip vortex at |eta| = 0.8.
        let centre = 0.8 * eta.signum();
        let r = (eta - centre) * SEMI_SPAN_M;
        let blend = ((eta.abs() - 0.5) / 0.2).clamp(0.0, 1.0);
        let winding = blend * 0.15 * age / (r.abs() / SEMI_SPAN_M + 0.05);
        let (s, c) = winding.sin_cos();
        let sink = -0.02 * x;
        [
            x + 0.01 * (3.0 * eta).sin(),
            centre * SEMI_SPAN_M + r * c,
            sink + eta.signum() * r * s,
        ]
    };
    let nodes: Vec<[f64; 3]> = (0..=rows)
        .flat_map(|i| (0..=spanwise).map(move |j| node(i, j)))
        .collect();
    let gamma: Vec<f64> = (0..rows)
        .flat_map(|i| (0..spanwise).map(move |j| ring_circulation(spanwise, i, j)))
        .collect();
    let grid = VortexGrid::from_rings(&nodes, rows + 1, spanwise, &gamma, false);
    (grid, nodes)
}

/// Circulation (m^2/s) of ring (i, j) of [`rolled_up_wake`] with `spanwise` rings across:
/// elliptic across the span, oscillating with the row's age.
fn ring_circulation(spanwise: usize, i: usize, j: usize) -> f64 {
    let eta = -1.0 + (2.0 * j as f64 + 1.0) / spanwise as f64;
    let phase = 2.0 * std::f64::consts::PI * i as f64 / 40.0;
    (1.0 - eta * eta).sqrt() * (1.0 + 0.3 * phase.sin())
}

/// The semispan half (y >= 0) of [`rolled_up_wake`]`(rows, 2 semispan)` as the solver holds a
/// mirrored wing's wake: the half sheet, continued across the root, and its mirror image (two
/// grids), with the half's nodes as the target points.
pub fn mirrored_rolled_up_wake(rows: usize, semispan: usize) -> ([VortexGrid; 2], Vec<[f64; 3]>) {
    let spanwise = 2 * semispan;
    let (_, nodes) = rolled_up_wake(rows, spanwise);
    let half: Vec<[f64; 3]> = (0..=rows)
        .flat_map(|i| (semispan..=spanwise).map(move |j| i * (spanwise + 1) + j))
        .map(|k| nodes[k])
        .collect();
    let gamma: Vec<f64> = (0..rows)
        .flat_map(|i| (semispan..spanwise).map(move |j| ring_circulation(spanwise, i, j)))
        .collect();
    let grid = VortexGrid::from_rings(&half, rows + 1, semispan, &gamma, true);
    let image = grid.mirror_image();
    ([grid, image], half)
}

/// A free peer case's lattice after some steps, as the solver sums it when it convects the
/// wake: every grid (bound rings and wake of the semispan, then their mirror images), the wake's
/// nodes as the target points, and the case's core radius.
pub struct SolverWake {
    /// The bound and wake grids with their mirror images.
    pub grids: Vec<VortexGrid>,
    /// The wake's nodes (m, inertial).
    pub points: Vec<[f64; 3]>,
    /// The case's vortex core radius (m).
    pub core_radius_m: f64,
}

/// The solver's wakes on which the tolerances are checked (`uvlm-fmu bench --treecode` and
/// `tests/treecode.rs`): the free peer cases early and at the end of their runs, and AR 8 at
/// 250 steps (1.7e4 segments, over [`crate::vlm::treecode::LARGE_SHEET_SEGMENTS`]).
pub const SOLVER_WAKES: [(PeerCase, usize); 4] = [
    (PeerCase::new(8.0, 8, 32, 100, Wake::Free), 40),
    (PeerCase::new(8.0, 8, 32, 100, Wake::Free), 100),
    (PeerCase::new(4.0, 4, 16, 200, Wake::Free), 200),
    (PeerCase::new(8.0, 8, 32, 250, Wake::Free), 250),
];

/// [`SolverWake`] of `case` (free wake) after `steps` steps from its impulsive start.
pub fn peer_case_wake(case: &PeerCase, steps: usize) -> anyhow::Result<SolverWake> {
    let config = case.config()?;
    let mut solver = UnsteadySolver::new(
        &config,
        ShapeBasis::RigidPitchPlunge {
            elastic_axis_x_m: 0.0,
        },
    )?;
    let rest = [0.0; 2];
    for _ in 0..steps {
        solver.advance(case.time_step_s(), &rest, &rest)?;
    }
    let points = (solver.wake_lattice().iter())
        .flat_map(|wake| wake.nodes.iter().copied())
        .collect();
    let grids = solver.vortex_grids();
    Ok(SolverWake {
        grids,
        points,
        core_radius_m: config.core_radius_m,
    })
}

/// A rolled-up wake of about `segments` segments (128 rings across, or fewer for small wakes).
pub fn rolled_up_wake_of_size(segments: usize) -> (VortexGrid, Vec<[f64; 3]>) {
    let spanwise = if segments >= 40_000 {
        128
    } else if segments >= 4_000 {
        64
    } else {
        32
    };
    let rows = (segments / (2 * spanwise)).max(1);
    rolled_up_wake(rows, spanwise)
}

/// max |v_tree - v_direct| / max |v_direct| over the targets, and the two velocity fields.
pub fn relative_error(direct: &[[f64; 3]], tree: &[[f64; 3]]) -> f64 {
    let norm = |v: &[f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let speed = direct.iter().map(norm).fold(0.0, f64::max);
    let error = direct
        .iter()
        .zip(tree)
        .map(|(d, t)| norm(&[t[0] - d[0], t[1] - d[1], t[2] - d[2]]))
        .fold(0.0, f64::max);
    error / speed
}

/// The direct velocity (m/s) at `points` (m) with the core radius `core_radius_m` (m).
pub fn direct_velocity(
    grids: &[VortexGrid],
    points: &[[f64; 3]],
    core_radius_m: f64,
) -> Vec<[f64; 3]> {
    let mut v = vec![[0.0; 3]; points.len()];
    add_grid_induced_velocity(grids, points, core_radius_m, &mut v);
    v
}

/// The treecode velocity (m/s) at `points` (m) for `tolerance` with the core radius
/// `core_radius_m` (m), whatever the size.
///
/// # Panics
/// If the tolerance is tighter than the treecode serves (a programming error of the caller).
pub fn tree_velocity(
    grids: &[VortexGrid],
    points: &[[f64; 3]],
    core_radius_m: f64,
    tolerance: f64,
) -> Vec<[f64; 3]> {
    let segments = grids.iter().map(VortexGrid::segment_count).sum();
    let parameters =
        TreeParameters::for_tolerance(tolerance, segments).expect("a tolerance the tree serves");
    // The precision a free wake with this tolerance sums in (UvlmConfig::summation_precision).
    let precision = if tolerance >= SINGLE_PRECISION_TOLERANCE {
        Precision::Single
    } else {
        Precision::Double
    };
    let mut v = vec![[0.0; 3]; points.len()];
    add_tree_induced_velocity(precision, grids, points, core_radius_m, parameters, &mut v);
    v
}

/// One accuracy or cost measurement of the treecode against the direct kernel.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct WakeSumRow {
    /// Segments of the wake.
    pub segments: usize,
    /// Target points (its nodes).
    pub points: usize,
    /// Relative tolerance asked of the treecode.
    pub tolerance: f64,
    /// max |v_tree - v_direct| / max |v_direct|.
    pub relative_error: f64,
    /// Wall time of the direct sum (s), `None` where it was not run.
    pub direct_s: Option<f64>,
    /// Wall time of the treecode, tree building included (s).
    pub tree_s: f64,
}

/// Median wall time (s) of `repeats` runs of `f`, with its last result.
fn timed<T>(repeats: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut times = Vec::with_capacity(repeats);
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let start = Instant::now();
        last = Some(f());
        times.push(start.elapsed().as_secs_f64());
    }
    (super::median(times), last.expect("at least one run"))
}

/// The accuracy rows: every tolerance on a wake of about `segments` segments.
pub fn accuracy(segments: usize, tolerances: &[f64]) -> Vec<WakeSumRow> {
    let (grid, points) = rolled_up_wake_of_size(segments);
    accuracy_of(&[grid], &points, CORE_RADIUS_M, tolerances)
}

/// The accuracy rows of every tolerance on `grids` at `points` with the core radius
/// `core_radius_m` (m).
pub fn accuracy_of(
    grids: &[VortexGrid],
    points: &[[f64; 3]],
    core_radius_m: f64,
    tolerances: &[f64],
) -> Vec<WakeSumRow> {
    let segments = grids.iter().map(|g| g.segments().len()).sum();
    let (direct_s, direct) = timed(1, || direct_velocity(grids, points, core_radius_m));
    tolerances
        .iter()
        .map(|&tolerance| {
            let (tree_s, tree) =
                timed(1, || tree_velocity(grids, points, core_radius_m, tolerance));
            WakeSumRow {
                segments,
                points: points.len(),
                tolerance,
                relative_error: relative_error(&direct, &tree),
                direct_s: Some(direct_s),
                tree_s,
            }
        })
        .collect()
}

/// The cost rows: direct and treecode time at `tolerance` for each wake size; the direct sum is
/// skipped above `direct_limit` segments (its cost is then extrapolated by the reader, not here).
pub fn cost_growth(
    sizes: &[usize],
    tolerance: f64,
    direct_limit: usize,
    repeats: usize,
) -> Vec<WakeSumRow> {
    sizes
        .iter()
        .map(|&size| {
            let (grid, points) = rolled_up_wake_of_size(size);
            let segments = grid.segments().len();
            let grids = [grid];
            let (tree_s, tree) = timed(repeats, || {
                tree_velocity(&grids, &points, CORE_RADIUS_M, tolerance)
            });
            let (direct_s, error) = if segments <= direct_limit {
                let (t, direct) =
                    timed(repeats, || direct_velocity(&grids, &points, CORE_RADIUS_M));
                (Some(t), relative_error(&direct, &tree))
            } else {
                (None, f64::NAN)
            };
            WakeSumRow {
                segments,
                points: points.len(),
                tolerance,
                relative_error: error,
                direct_s,
                tree_s,
            }
        })
        .collect()
}

/// Opening parameters timed on the peer cases' last wakes ([`opening_sweep`]): the default
/// tolerance's row of [`crate::vlm::treecode::TOLERANCE_TABLE`], then with no core clearance at
/// all (what the tree could give if its far field kept the core) at wider angles and higher orders.
pub const OPENING_SWEEP: [TreeParameters; 4] = [
    TreeParameters {
        theta: 0.3,
        order: 3,
        core_clearance: 60.0,
    },
    TreeParameters {
        theta: 0.3,
        order: 3,
        core_clearance: 0.0,
    },
    TreeParameters {
        theta: 0.5,
        order: 3,
        core_clearance: 0.0,
    },
    TreeParameters {
        theta: 0.5,
        order: 4,
        core_clearance: 0.0,
    },
];

/// The treecode with explicit parameters against the direct sum in single precision (the
/// solver's for free wakes) on one mirrored wake.
#[derive(Clone, Debug, PartialEq)]
pub struct OpeningRow {
    /// Opening angle, order and core clearance of the tree.
    pub parameters: TreeParameters,
    /// Segments of the wake, mirror image included.
    pub segments: usize,
    /// max |v_tree - v_exact| / max |v_exact|, against the double-precision direct sum.
    pub relative_error: f64,
    /// Median wall time of the single-precision direct sum (s).
    pub direct_s: f64,
    /// Median wall time of the treecode, trees and moments included (s).
    pub tree_s: f64,
}

/// Each of `parameters` on [`mirrored_rolled_up_wake`]`(rows, semispan)`, the wake of a free
/// peer case's last step in nodes and segments: median of `repeats` timings each. For its span
/// the synthetic sheet is twice as long as the AR 8 case's wake (which favours the tree) and
/// half as long as the AR 4 case's.
pub fn opening_sweep(
    rows: usize,
    semispan: usize,
    parameters: &[TreeParameters],
    repeats: usize,
) -> Vec<OpeningRow> {
    let (grids, points) = mirrored_rolled_up_wake(rows, semispan);
    let segments = grids.iter().map(VortexGrid::segment_count).sum();
    let exact = direct_velocity(&grids, &points, CORE_RADIUS_M);
    let single_sum = |tree: Option<TreeParameters>| {
        let mut v = vec![[0.0; 3]; points.len()];
        match tree {
            None => add_grid_induced_velocity_in(
                Precision::Single,
                &grids,
                &points,
                CORE_RADIUS_M,
                &mut v,
            ),
            Some(p) => add_tree_induced_velocity(
                Precision::Single,
                &grids,
                &points,
                CORE_RADIUS_M,
                p,
                &mut v,
            ),
        }
        v
    };
    let (direct_s, _) = timed(repeats, || single_sum(None));
    parameters
        .iter()
        .map(|&p| {
            let (tree_s, tree) = timed(repeats, || single_sum(Some(p)));
            OpeningRow {
                parameters: p,
                segments,
                relative_error: relative_error(&exact, &tree),
                direct_s,
                tree_s,
            }
        })
        .collect()
}

/// Slope of the least-squares line through (ln x, ln y).
pub fn log_log_slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = points.iter().map(|(x, y)| (x.ln(), y.ln())).unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

/// A free-wake run solved with the direct sum and with the treecode, in the same process.
#[derive(Clone, Debug, PartialEq)]
pub struct RunComparison {
    /// The run with the direct sum: wall time (s) and final CL / (2 pi alpha).
    pub direct: CaseResult,
    /// The run with the treecode at `tolerance`.
    pub tree: CaseResult,
    /// The tolerance of the tree run.
    pub tolerance: f64,
    /// Largest relative difference, tree against direct, of the final CL and of the final
    /// generalized forces (each against the largest of them).
    pub relative_difference: f64,
}

/// Solve `case` with the direct sum and with `summation` at `tolerance`; compare final loads.
pub fn compare_runs(
    case: &PeerCase,
    summation: WakeSummation,
    tolerance: f64,
) -> anyhow::Result<RunComparison> {
    let run = |summation| {
        let mut config = case.config()?;
        config.wake_summation = summation;
        config.wake_tolerance = tolerance;
        case.solve_config(&config)
    };
    let (direct, q_direct) = run(WakeSummation::Direct)?;
    let (tree, q_tree) = run(summation)?;
    let scale = q_direct.iter().fold(0.0f64, |m, q| m.max(q.abs()));
    let forces = q_tree
        .iter()
        .zip(&q_direct)
        .map(|(t, d)| (t - d).abs() / scale)
        .fold(0.0f64, f64::max);
    let cl = (tree.cl_ratio - direct.cl_ratio).abs() / direct.cl_ratio.abs();
    Ok(RunComparison {
        direct,
        tree,
        tolerance,
        relative_difference: cl.max(forces),
    })
}
