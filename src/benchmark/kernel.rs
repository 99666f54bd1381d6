//! Rate of the Biot-Savart kernel in segment-point evaluations per second, on one core and on
//! all cores, for both of its paths: the node-sharing grid kernel
//! ([`crate::vlm::kernel::add_grid_induced_velocity`], what the solver uses for every lattice) and
//! the general segment-list kernel ([`crate::vlm::kernel::add_induced_velocity`]).
//!
//! The workload is what a free-wake step asks of the kernel: the distinct segments (net
//! circulations) of a sheet of 64 x 32 vortex rings, rolled and wavy, evaluated at the nodes of
//! a second, displaced sheet. Both paths get the same segments and points. Each measurement runs
//! in its own rayon pool (1 thread, then every thread of the machine) and repeats whole sweeps
//! for at least `MIN_SAMPLE_S` per sample. Besides wall time, the process CPU time of every
//! sample is recorded: on a machine shared with other work, evaluations per CPU-second show
//! what the cores did while they ran this benchmark.

use std::fmt;
use std::time::Instant;

use serde::Serialize;

use crate::vlm::kernel::{
    add_grid_induced_velocity, add_grid_induced_velocity_in, add_induced_velocity, Precision,
    VortexGrid,
};

/// Rows of vortex rings in the benchmark sheet.
const SHEET_ROWS: usize = 64;
/// Columns of vortex rings in the benchmark sheet.
const SHEET_COLUMNS: usize = 32;
/// Rows of target points: nodes of a displaced copy of the sheet.
const POINT_ROWS: usize = 64;
/// Columns of target points.
const POINT_COLUMNS: usize = 32;
/// Core radius of the benchmark (m).
const CORE_RADIUS_M: f64 = 0.03;
/// Shortest timing sample (s): long enough that timer and pool start-up do not matter.
const MIN_SAMPLE_S: f64 = 0.25;

/// Which implementation of the kernel is measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum KernelPath {
    /// Node-sharing grid kernel: one square root per node, shared by the segments meeting there.
    Grid,
    /// The grid kernel in single precision ([`Precision::Single`], the fast path of large free
    /// wakes).
    GridSingle,
    /// General list of independent segments: two square roots per segment.
    SegmentList,
}

impl fmt::Display for KernelPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            KernelPath::Grid => "grid",
            KernelPath::GridSingle => "grid, single precision",
            KernelPath::SegmentList => "segment list",
        })
    }
}

/// A measured kernel rate.
#[derive(Clone, Debug, PartialEq)]
pub struct KernelRate {
    /// The implementation measured.
    pub path: KernelPath,
    /// Rayon threads used.
    pub threads: usize,
    /// Segments evaluated at every point.
    pub segments: usize,
    /// Target points.
    pub points: usize,
    /// Median wall time of one sweep (all segments at all points) (s).
    pub wall_s: f64,
    /// Segment-point evaluations per second of wall time (median over samples).
    pub evaluations_per_s: f64,
    /// Segment-point evaluations per second of process CPU time (median over samples).
    pub evaluations_per_cpu_s: f64,
}

/// A wavy sheet node (m): row `i`, column `j`, lifted by `dz`.
fn sheet_node(i: usize, j: usize, dz: f64) -> [f64; 3] {
    let x = 0.25 * i as f64;
    let y = 0.125 * j as f64;
    [x, y, dz + 0.05 * (0.7 * x).sin() * (1.3 * y).cos()]
}

/// A sheet of `rows x columns` vortex rings whose circulations vary in both directions, so that
/// every segment carries a net circulation.
pub fn ring_sheet(rows: usize, columns: usize) -> VortexGrid {
    let nodes: Vec<[f64; 3]> = (0..=rows)
        .flat_map(|i| (0..=columns).map(move |j| sheet_node(i, j, 0.0)))
        .collect();
    let gamma: Vec<f64> = (0..rows)
        .flat_map(|i| (0..columns).map(move |j| 1.0 + 0.01 * (i + 2 * j) as f64))
        .collect();
    VortexGrid::from_rings(&nodes, rows + 1, columns, &gamma, false)
}

/// Target points: the nodes of the sheet, displaced so that none lies on a segment.
fn target_points() -> Vec<[f64; 3]> {
    (0..POINT_ROWS)
        .flat_map(|i| (0..POINT_COLUMNS).map(move |j| sheet_node(i, j, 0.1)))
        .map(|[x, y, z]| [x + 0.1, y + 0.05, z])
        .collect()
}

/// CPU time of the whole process (s): every thread, this benchmark's pool included.
fn process_cpu_s() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid timespec for the call to write into.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) };
    if rc != 0 {
        return f64::NAN;
    }
    t.tv_sec as f64 + 1e-9 * t.tv_nsec as f64
}

/// Measures the rate of `path` on `threads` rayon threads, median of `samples` samples.
pub fn measure_rate(
    path: KernelPath,
    threads: usize,
    samples: usize,
) -> anyhow::Result<KernelRate> {
    let grid = [ring_sheet(SHEET_ROWS, SHEET_COLUMNS)];
    let list = grid[0].segments();
    anyhow::ensure!(
        list.len() == grid[0].segment_count(),
        "every benchmark segment must carry circulation"
    );
    let points = target_points();
    let mut out = vec![[0.0; 3]; points.len()];
    let sweep = |out: &mut [[f64; 3]]| match path {
        KernelPath::Grid => add_grid_induced_velocity(&grid, &points, CORE_RADIUS_M, out),
        KernelPath::GridSingle => {
            add_grid_induced_velocity_in(Precision::Single, &grid, &points, CORE_RADIUS_M, out)
        }
        KernelPath::SegmentList => add_induced_velocity(&list, &points, CORE_RADIUS_M, out),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let evaluations = (list.len() * points.len()) as f64;
    let mut wall_rates = Vec::with_capacity(samples);
    let mut cpu_rates = Vec::with_capacity(samples);
    pool.install(|| {
        // Warm-up sweep: pages, caches, and the pool's threads.
        sweep(&mut out);
        for _ in 0..samples.max(1) {
            let start = Instant::now();
            let cpu_start = process_cpu_s();
            let mut sweeps = 0usize;
            while start.elapsed().as_secs_f64() < MIN_SAMPLE_S {
                out.iter_mut().for_each(|v| *v = [0.0; 3]);
                sweep(&mut out);
                sweeps += 1;
            }
            let work = evaluations * sweeps as f64;
            wall_rates.push(work / start.elapsed().as_secs_f64());
            cpu_rates.push(work / (process_cpu_s() - cpu_start));
        }
    });
    anyhow::ensure!(
        out.iter().flatten().all(|v| v.is_finite()),
        "the kernel benchmark produced a non-finite velocity"
    );
    let evaluations_per_s = super::median(wall_rates);
    Ok(KernelRate {
        path,
        threads,
        segments: list.len(),
        points: points.len(),
        wall_s: evaluations / evaluations_per_s,
        evaluations_per_s,
        evaluations_per_cpu_s: super::median(cpu_rates),
    })
}

/// The rates of both paths on one thread and on every thread of the machine (one entry per path
/// if that is one).
pub fn measure_rates(samples: usize) -> anyhow::Result<Vec<KernelRate>> {
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut threads = vec![1];
    if all > 1 {
        threads.push(all);
    }
    let mut rates = Vec::new();
    for path in [
        KernelPath::Grid,
        KernelPath::GridSingle,
        KernelPath::SegmentList,
    ] {
        for &t in &threads {
            rates.push(measure_rate(path, t, samples)?);
        }
    }
    Ok(rates)
}
