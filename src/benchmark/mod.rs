//! Speed benchmarks behind `uvlm-fmu bench`: the Biot-Savart kernel rate and the peer cases.
//!
//! - [`kernel`]: segment-point evaluations per second of [`crate::vlm::kernel`] (grid and
//!   segment-list paths), on one core and on all cores (rayon pools of 1 and of all threads),
//!   per second of wall time and per second of CPU time.
//! - [`cases`]: the peer cases (impulsively started flat rectangular wings) solved by
//!   [`crate::vlm::UnsteadySolver`], with wall time and final CL / (2 pi alpha).
//! - [`peer`]: the same cases run by PteraSoftware 5.1.0 in the same run, for speed ratios and
//!   CL differences.
//!
//! - [`wake_sum`]: the treecode against the direct sum on rolled-up wakes (accuracy per
//!   tolerance, cost growth with wake size) and on free-wake runs.
//! - [`gust_sweep`]: the gust-loads sweep of a case, in parallel against one thread.
//! - [`linear`]: the linear flutter analysis' V-g sweeps, beside a time-marching run.
//!
//! Wall times are reported, never asserted: speed is measured here, not tested.

pub mod cases;
pub mod gust_sweep;
pub mod kernel;
pub mod linear;
pub mod peer;
pub mod wake_sum;

use std::path::PathBuf;

use serde::Serialize;

use crate::vlm::config::DEFAULT_WAKE_TOLERANCE;
use crate::vlm::WakeSummation;
use cases::{PeerCase, Wake};
use kernel::KernelRate;
use peer::{PeerCommand, PeerResult};

/// One line of the benchmark report (one object of `uvlm-fmu bench --json`).
///
/// Every record has the same keys; a key that does not apply to a record is `null`.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct BenchRecord {
    /// What was measured, e.g. `"AR 4, 4 x 16"` or `"biot-savart kernel"`.
    pub case: String,
    /// Who solved it: `"uvlm-fmu"` or the peer's name and version.
    pub solver: String,
    /// Bound panels on the whole (mirrored) wing.
    pub panels: Option<usize>,
    /// Time steps solved.
    pub steps: Option<usize>,
    /// Wake model.
    pub wake: Option<Wake>,
    /// Wall time (s): the median over repetitions of the solve (cases) or of one kernel sweep.
    pub wall_s: f64,
    /// Final CL / (2 pi alpha).
    pub cl_ratio: Option<f64>,
    /// Rayon threads the kernel ran on.
    pub threads: Option<usize>,
    /// Biot-Savart segment-point evaluations per second (wall time).
    pub evaluations_per_s: Option<f64>,
    /// Biot-Savart segment-point evaluations per second of process CPU time (what the cores did
    /// while they ran the kernel, on a machine shared with other work).
    pub evaluations_per_cpu_s: Option<f64>,
    /// The peer's wall time on the same case (s).
    pub peer_wall_s: Option<f64>,
    /// Peer wall time / our wall time.
    pub speedup: Option<f64>,
    /// The peer's final CL / (2 pi alpha).
    pub peer_cl_ratio: Option<f64>,
    /// (ours - peer) / peer of CL / (2 pi alpha), in percent.
    pub cl_ratio_difference_percent: Option<f64>,
    /// Segments of the wake whose Biot-Savart sum was measured.
    pub segments: Option<usize>,
    /// Relative tolerance of the treecode.
    pub tolerance: Option<f64>,
    /// Treecode against direct sum in the same run: max velocity error / max speed (a wake), or
    /// the largest relative difference of the final CL and generalized forces (a run).
    pub relative_error: Option<f64>,
    /// Wall time of the same sum or run with the direct sum (s).
    pub direct_wall_s: Option<f64>,
    /// Fitted slope of log(wall time) against log(segments) over the cost-growth rows.
    pub log_log_slope: Option<f64>,
}

impl BenchRecord {
    /// A record of `case` by `solver` taking `wall_s`, every other key empty.
    pub(crate) fn new(case: String, solver: &str, wall_s: f64) -> Self {
        BenchRecord {
            case,
            solver: solver.into(),
            panels: None,
            steps: None,
            wake: None,
            wall_s,
            cl_ratio: None,
            threads: None,
            evaluations_per_s: None,
            evaluations_per_cpu_s: None,
            peer_wall_s: None,
            speedup: None,
            peer_cl_ratio: None,
            cl_ratio_difference_percent: None,
            segments: None,
            tolerance: None,
            relative_error: None,
            direct_wall_s: None,
            log_log_slope: None,
        }
    }

    /// Whether the record belongs to the treecode's table (a tolerance or a wake size).
    fn is_treecode(&self) -> bool {
        self.tolerance.is_some() || self.segments.is_some()
    }
}

/// What `run` measures.
#[derive(Clone, Debug)]
pub struct BenchOptions {
    /// Repetitions per measurement; medians are reported.
    pub repeats: usize,
    /// The peer cases to solve.
    pub cases: Vec<PeerCase>,
    /// Run the PteraSoftware peer on the same cases as well.
    pub peer: Option<PeerCommand>,
    /// Measure the treecode against the direct sum as well (minutes).
    pub treecode: Option<TreecodeOptions>,
    /// A case file whose gust-loads sweep ([`gust_sweep`]) adds a row; `None` skips it.
    pub gust_case: Option<std::path::PathBuf>,
}

/// What `--treecode` adds to the benchmark.
#[derive(Clone, Debug, Default)]
pub struct TreecodeOptions {
    /// Also time the 2000-step AR 8, 8 x 32 free-wake run.
    pub long_run: bool,
    /// Write the log-log plot of the cost growth here (PNG).
    pub plot: Option<PathBuf>,
}

impl Default for BenchOptions {
    fn default() -> Self {
        BenchOptions {
            repeats: 3,
            cases: cases::PEER_CASES.to_vec(),
            peer: None,
            treecode: None,
            gust_case: None,
        }
    }
}

/// Runs the kernel rates, our peer cases, and (when asked) the peer; returns the report.
///
/// `progress` receives one line per finished measurement (for a terminal).
pub fn run(
    options: &BenchOptions,
    mut progress: impl FnMut(&str),
) -> anyhow::Result<Vec<BenchRecord>> {
    let mut records = Vec::new();
    for rate in kernel::measure_rates(options.repeats)? {
        progress(&format!(
            "kernel ({}), {} thread(s): {:.3e} evaluations/s ({:.3e} per CPU-second)",
            rate.path, rate.threads, rate.evaluations_per_s, rate.evaluations_per_cpu_s
        ));
        records.push(kernel_record(&rate));
    }
    // Every wall time of each case (s), and its final CL / (2 pi alpha).
    let mut solves: Vec<(Vec<f64>, f64)> = Vec::new();
    for case in &options.cases {
        let (runs, cl_ratio) = case.solve_times(options.repeats)?;
        progress(&format!(
            "{} ({} wake): {:.3} s, CL/(2 pi alpha) = {:.4}",
            case.name(),
            case.wake,
            median(runs.clone()),
            cl_ratio
        ));
        solves.push((runs, cl_ratio));
    }
    let peer_results = match &options.peer {
        Some(peer) => {
            progress("running the PteraSoftware peer (minutes) ...");
            let results = peer.run(&options.cases)?;
            // The machine's speed drifts over the minutes the peer takes: our cases are solved
            // again after it, so that our median spans the same period as the peer's solves.
            for (case, (runs, _)) in options.cases.iter().zip(&mut solves) {
                let (after, _) = case.solve_times(options.repeats)?;
                progress(&format!(
                    "{} ({} wake) after the peer: {:.3} s",
                    case.name(),
                    case.wake,
                    median(after.clone())
                ));
                runs.extend(after);
            }
            Some(results)
        }
        None => None,
    };
    let mut ours: Vec<BenchRecord> = options
        .cases
        .iter()
        .zip(solves)
        .map(|(case, (runs, cl_ratio))| case_record(case, "uvlm-fmu", median(runs), cl_ratio))
        .collect();
    if let Some(peer_results) = &peer_results {
        for (record, theirs) in ours.iter_mut().zip(peer_results) {
            compare(record, theirs);
        }
    }
    records.extend(ours);
    if let Some(peer_results) = peer_results {
        records.extend(
            options
                .cases
                .iter()
                .zip(&peer_results)
                .map(|(case, theirs)| {
                    case_record(case, &theirs.peer, theirs.wall_s, theirs.cl_ratio)
                }),
        );
    }
    if let Some(treecode) = &options.treecode {
        records.extend(treecode_records(options, treecode, &mut progress)?);
    }
    if let Some(path) = &options.gust_case {
        progress("gust sweep, in parallel and on one thread (minutes) ...");
        let record = gust_sweep::record(path)?;
        progress(&format!(
            "{}: {:.1} s, one thread {:.1} s",
            record.case,
            record.wall_s,
            record.peer_wall_s.unwrap_or(f64::NAN)
        ));
        records.push(record);
    }
    Ok(records)
}

/// Tolerances of the accuracy rows.
const ACCURACY_TOLERANCES: [f64; 6] = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8];
/// Wake sizes (segments) of the accuracy rows.
const ACCURACY_SIZES: [usize; 3] = [1_000, 10_000, 100_000];
/// Wake sizes (segments) of the cost-growth rows.
const GROWTH_SIZES: [usize; 8] = [
    1_000, 2_000, 5_000, 10_000, 20_000, 50_000, 100_000, 200_000,
];

/// The treecode rows: accuracy, cost growth (with fitted slopes and the plot), opening
/// parameters on the free peer cases' last wakes, the 400-step free-wake run, the free peer cases
/// against the direct sum, and the 2000-step run if asked.
fn treecode_records(
    options: &BenchOptions,
    treecode: &TreecodeOptions,
    progress: &mut impl FnMut(&str),
) -> anyhow::Result<Vec<BenchRecord>> {
    let mut records = Vec::new();
    let sum_record = |case: String, row: &wake_sum::WakeSumRow| BenchRecord {
        segments: Some(row.segments),
        tolerance: Some(row.tolerance),
        relative_error: Some(row.relative_error).filter(|e| e.is_finite()),
        direct_wall_s: row.direct_s,
        speedup: row.direct_s.map(|d| d / row.tree_s),
        ..BenchRecord::new(case, "uvlm-fmu", row.tree_s)
    };
    let mut accuracy_rows = |case: String, rows: Vec<wake_sum::WakeSumRow>| {
        for row in rows {
            progress(&format!(
                "{case}: {} segments, tolerance {:e}: error {:.2e}",
                row.segments, row.tolerance, row.relative_error
            ));
            records.push(sum_record(case.clone(), &row));
        }
    };
    for size in ACCURACY_SIZES {
        let rows = wake_sum::accuracy(size, &ACCURACY_TOLERANCES);
        accuracy_rows("treecode accuracy, rolled-up wake".into(), rows);
    }
    for (case, steps) in wake_sum::SOLVER_WAKES {
        let wake = wake_sum::peer_case_wake(&case, steps)?;
        let (grids, points) = (&wake.grids, &wake.points);
        let rows = wake_sum::accuracy_of(grids, points, wake.core_radius_m, &ACCURACY_TOLERANCES);
        let label = format!("treecode accuracy, {} wake at step {steps}", case.name());
        accuracy_rows(label, rows);
    }
    let growth = wake_sum::cost_growth(
        &GROWTH_SIZES,
        DEFAULT_WAKE_TOLERANCE,
        usize::MAX,
        options.repeats,
    );
    for row in &growth {
        progress(&format!(
            "treecode cost: {} segments: tree {:.4} s, direct {:.4} s",
            row.segments,
            row.tree_s,
            row.direct_s.unwrap_or(f64::NAN)
        ));
        records.push(sum_record("treecode cost, rolled-up wake".into(), row));
    }
    let tree: Vec<(f64, f64)> = growth
        .iter()
        .map(|r| (r.segments as f64, r.tree_s))
        .collect();
    let direct: Vec<(f64, f64)> = growth
        .iter()
        .filter_map(|r| r.direct_s.map(|d| (r.segments as f64, d)))
        .collect();
    for (solver, points) in [("uvlm-fmu treecode", &tree), ("uvlm-fmu direct", &direct)] {
        records.push(BenchRecord {
            log_log_slope: Some(wake_sum::log_log_slope(points)),
            tolerance: Some(DEFAULT_WAKE_TOLERANCE),
            ..BenchRecord::new("treecode cost slope, 1e3..2e5 segments".into(), solver, 0.0)
        });
    }
    if let Some(path) = &treecode.plot {
        crate::output::plot::plot_log_log(
            path,
            "Wake velocity sum: time against wake size",
            "wake segments",
            "wall time (s)",
            &[("direct", &direct), ("treecode, tolerance 1e-4", &tree)],
        )
        .map_err(anyhow::Error::msg)?;
    }
    let free_cases = || options.cases.iter().filter(|c| c.wake == Wake::Free);
    for case in free_cases() {
        for row in wake_sum::opening_sweep(
            case.steps,
            case.spanwise / 2,
            &wake_sum::OPENING_SWEEP,
            options.repeats,
        ) {
            let p = row.parameters;
            let solver = format!(
                "theta {}, p {}, clearance {}",
                p.theta, p.order, p.core_clearance
            );
            progress(&format!(
                "treecode opening on the last wake of {}, {solver}: tree {:.4} s, direct {:.4} s, \
                 error {:.2e}",
                case.name(),
                row.tree_s,
                row.direct_s,
                row.relative_error
            ));
            records.push(BenchRecord {
                segments: Some(row.segments),
                relative_error: Some(row.relative_error),
                direct_wall_s: Some(row.direct_s),
                speedup: Some(row.direct_s / row.tree_s),
                ..BenchRecord::new(
                    format!("opening, last wake of {}", case.name()),
                    &solver,
                    row.tree_s,
                )
            });
        }
    }
    let mut runs = vec![(
        PeerCase::new(4.0, 4, 16, 400, Wake::Free),
        WakeSummation::Tree,
    )];
    runs.extend(free_cases().map(|c| (*c, WakeSummation::Auto)));
    for (case, summation) in runs {
        let c = wake_sum::compare_runs(&case, summation, DEFAULT_WAKE_TOLERANCE)?;
        progress(&format!(
            "{} ({} steps, {summation:?}): {:.3} s, direct {:.3} s, difference {:.2e}",
            case.name(),
            case.steps,
            c.tree.wall_s,
            c.direct.wall_s,
            c.relative_difference
        ));
        records.push(BenchRecord {
            tolerance: Some(c.tolerance),
            relative_error: Some(c.relative_difference),
            direct_wall_s: Some(c.direct.wall_s),
            speedup: Some(c.direct.wall_s / c.tree.wall_s),
            ..case_record(
                &case,
                &format!("uvlm-fmu ({summation:?}) vs direct"),
                c.tree.wall_s,
                c.tree.cl_ratio,
            )
        });
    }
    if treecode.long_run {
        let case = PeerCase::new(8.0, 8, 32, 2000, Wake::Free);
        let result = case.solve_once()?;
        progress(&format!(
            "{} (2000 steps): {:.1} s",
            case.name(),
            result.wall_s
        ));
        records.push(BenchRecord {
            tolerance: Some(DEFAULT_WAKE_TOLERANCE),
            ..case_record(&case, "uvlm-fmu", result.wall_s, result.cl_ratio)
        });
    }
    Ok(records)
}

fn kernel_record(rate: &KernelRate) -> BenchRecord {
    BenchRecord {
        threads: Some(rate.threads),
        evaluations_per_s: Some(rate.evaluations_per_s),
        evaluations_per_cpu_s: Some(rate.evaluations_per_cpu_s),
        ..BenchRecord::new(
            format!(
                "biot-savart kernel ({}), {} segments x {} points",
                rate.path, rate.segments, rate.points
            ),
            "uvlm-fmu",
            rate.wall_s,
        )
    }
}

fn case_record(case: &PeerCase, solver: &str, wall_s: f64, cl_ratio: f64) -> BenchRecord {
    BenchRecord {
        panels: Some(case.panels()),
        steps: Some(case.steps),
        wake: Some(case.wake),
        cl_ratio: Some(cl_ratio),
        ..BenchRecord::new(case.name(), solver, wall_s)
    }
}

/// Fills the comparison fields of our record from the peer's result on the same case.
fn compare(ours: &mut BenchRecord, theirs: &PeerResult) {
    ours.peer_wall_s = Some(theirs.wall_s);
    ours.speedup = Some(theirs.wall_s / ours.wall_s);
    ours.peer_cl_ratio = Some(theirs.cl_ratio);
    ours.cl_ratio_difference_percent = ours
        .cl_ratio
        .map(|cl_ratio| 100.0 * (cl_ratio - theirs.cl_ratio) / theirs.cl_ratio);
}

/// Median of a non-empty list (the mean of the middle two for an even count).
pub fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if !n.is_multiple_of(2) {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

/// The report as a plain-text table.
pub fn format_table(records: &[BenchRecord]) -> String {
    let mut out = String::new();
    for r in records.iter().filter(|r| r.threads.is_some()) {
        out += &format!(
            "{:<60} {:>2} thread(s) {:>10.3e} evaluations/s {:>10.3e} per CPU-s\n",
            r.case,
            r.threads.unwrap_or(0),
            r.evaluations_per_s.unwrap_or(f64::NAN),
            r.evaluations_per_cpu_s.unwrap_or(f64::NAN)
        );
    }
    out += &format!(
        "\n{:<14} {:<22} {:>6} {:>5} {:<10} {:>9} {:>9} {:>9} {:>9} {:>8}\n",
        "case",
        "solver",
        "panels",
        "steps",
        "wake",
        "wall_s",
        "cl_ratio",
        "peer_s",
        "speedup",
        "dCL %"
    );
    let dash = |v: Option<f64>, precision: usize| {
        v.map_or_else(|| "-".to_string(), |v| format!("{v:.precision$}"))
    };
    for r in records
        .iter()
        .filter(|r| r.threads.is_none() && !r.is_treecode())
    {
        out += &format!(
            "{:<14} {:<22} {:>6} {:>5} {:<10} {:>9.3} {:>9} {:>9} {:>9} {:>8}\n",
            r.case,
            r.solver,
            r.panels.unwrap_or(0),
            r.steps.unwrap_or(0),
            r.wake.map_or_else(String::new, |w| w.to_string()),
            r.wall_s,
            dash(r.cl_ratio, 4),
            dash(r.peer_wall_s, 2),
            dash(r.speedup, 1),
            dash(r.cl_ratio_difference_percent, 2),
        );
    }
    let treecode: Vec<&BenchRecord> = records.iter().filter(|r| r.is_treecode()).collect();
    if !treecode.is_empty() {
        out += &format!(
            "\n{:<40} {:<30} {:>8} {:>5} {:>9} {:>9} {:>9} {:>9} {:>8} {:>6}\n",
            "treecode",
            "solver",
            "segments",
            "steps",
            "tolerance",
            "error",
            "wall_s",
            "direct_s",
            "speedup",
            "slope"
        );
        for r in treecode {
            out += &format!(
                "{:<40} {:<30} {:>8} {:>5} {:>9} {:>9} {:>9.4} {:>9} {:>8} {:>6}\n",
                r.case,
                r.solver,
                r.segments.map_or_else(|| "-".into(), |s| s.to_string()),
                r.steps.map_or_else(|| "-".into(), |s| s.to_string()),
                r.tolerance
                    .map_or_else(|| "-".into(), |t| format!("{t:.0e}")),
                r.relative_error
                    .map_or_else(|| "-".into(), |e| format!("{e:.2e}")),
                r.wall_s,
                dash(r.direct_wall_s, 4),
                dash(r.speedup, 1),
                dash(r.log_log_slope, 2),
            );
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), 2.5);
    }

    #[test]
    fn comparison_fills_ratios() {
        let case = cases::PEER_CASES[1];
        let mut ours = case_record(&case, "uvlm-fmu", 0.5, 0.612);
        let theirs = PeerResult {
            case: case.name(),
            panels: case.panels(),
            steps: case.steps,
            wake: case.wake,
            wall_s: 5.0,
            cl_ratio: 0.6,
            peer: "pterasoftware 5.1.0".into(),
        };
        compare(&mut ours, &theirs);
        assert_eq!(ours.speedup, Some(10.0));
        let difference = ours.cl_ratio_difference_percent.expect("filled");
        assert!((difference - 2.0).abs() < 1e-12, "{difference}");
    }
}
