//! The Biot-Savart law for straight vortex segments with a regularized core: the hot loop.
//!
//! The velocity induced at P by a segment A -> B of circulation Gamma is
//!
//! ```text
//! v = Gamma / (4 pi) * (r1 x r2) * r0 . (r1/|r1| - r2/|r2|) / (|r1 x r2|^2 + r_c^2 |r0|^2)
//! ```
//!
//! with r0 = B - A, r1 = P - A, r2 = P - B. Since |r1 x r2| = d |r0| for a point at distance d
//! from the line, the core term turns the 1/d singularity into d / (d^2 + r_c^2) (a Scully-type
//! core of radius r_c, in metres). With r0 = r1 - r2 the projection is evaluated as
//! (|r1| + |r2|) (|r1| |r2| - r1 . r2) / (|r1| |r2|): two square roots and one division per
//! segment-point evaluation. A point on a segment end makes the numerator an exact zero, and the
//! smallest positive double in the denominator keeps that quotient at zero; a collapsed segment
//! (A = B) is masked to zero by a select, not a branch.
//!
//! Two layouts feed the same formula. A [`SegmentSet`] is a general list of independent segments
//! (structure of arrays, seven contiguous arrays). A [`VortexGrid`] is a sheet of vortex rings
//! stored by its nodes, which is what every lattice of the solver is: the vectors r = P - node and
//! their lengths are computed once per node and shared by the edges meeting there, so a grid costs
//! about half a square root per segment instead of two. The loops run in lanes of eight (sixteen
//! in single precision) independent accumulators that the compiler maps onto SIMD registers.
//! Each loop is compiled three times (portable, AVX2/FMA, AVX-512) and the widest one the CPU
//! supports is chosen at run
//! time; all three perform the same operations in the same order (Rust does not contract to FMA
//! on its own), so the result does not depend on the choice. Target points are distributed over
//! cores with rayon, in a few large chunks per thread.
//!
//! The module is in five parts: `segments.rs` (the segment list [`SegmentSet`] and its loop),
//! `grid.rs` (the node-based storage of a lattice, [`VortexGrid`]), `grid_sum.rs` (the grid loop
//! in both [`Precision`]s), `run_sum.rs` (the same law over runs of a grid's slots with the target
//! points in the lanes: the treecode's near fields) and this file (the choice of instruction set
//! at run time and the distribution of target points over threads).

mod grid;
mod grid_sum;
mod run_sum;
mod segments;
#[cfg(test)]
mod tests;

pub use grid::VortexGrid;
pub use grid_sum::{
    add_grid_induced_velocity, add_grid_induced_velocity_in, Precision, SINGLE_PRECISION_TOLERANCE,
};
pub(in crate::vlm) use grid_sum::{Real, SlotRun, SINGLE_LANES};
pub(in crate::vlm) use run_sum::{runs_velocity_at_lanes, RowNodeVectors, TargetPoints};
pub use segments::{add_induced_velocity, unit_segment_velocity, SegmentSet};

use rayon::prelude::*;

/// 1 / (4 pi)
pub(super) const INV_FOUR_PI: f64 = 0.25 * std::f64::consts::FRAC_1_PI;
/// Keeps 0/0 at segment ends and on collapsed segments at an exact zero.
const TINY: f64 = f64::MIN_POSITIVE;
/// Accumulator lanes of the inner loop.
pub(super) const LANES: usize = 8;
/// Fewest target points per rayon task: enough work to amortize scheduling.
const POINTS_PER_TASK: usize = 8;

/// The widest SIMD instruction set of this CPU that the kernel has a build for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Isa {
    Portable,
    #[cfg(target_arch = "x86_64")]
    Avx2,
    #[cfg(target_arch = "x86_64")]
    Avx512,
}

impl Isa {
    fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            let avx2 =
                std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma");
            if avx2 && std::is_x86_feature_detected!("avx512f") {
                return Isa::Avx512;
            }
            if avx2 {
                return Isa::Avx2;
            }
        }
        Isa::Portable
    }
}

/// Run `work` compiled for the widest instruction set of this CPU: `work` (and what it inlines,
/// such as the `#[inline(always)]` loops of this module) is compiled three times, as the kernel's
/// own loops are. For hot loops elsewhere (the treecode's).
#[inline]
pub(super) fn on_widest_instruction_set<T>(work: impl FnOnce() -> T) -> T {
    match Isa::detect() {
        Isa::Portable => work(),
        // SAFETY: `Isa::detect` returns Avx2 only when the CPU has AVX2 and FMA.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe { run_avx2(work) },
        // SAFETY: `Isa::detect` returns Avx512 only when the CPU has AVX-512F, AVX2 and FMA.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => unsafe { run_avx512(work) },
    }
}

/// `work` compiled for AVX2 and FMA.
///
/// # Safety
/// The caller must have checked that the CPU supports AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn run_avx2<T>(work: impl FnOnce() -> T) -> T {
    work()
}

/// `work` compiled for AVX-512.
///
/// # Safety
/// The caller must have checked that the CPU supports AVX-512F, AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
unsafe fn run_avx512<T>(work: impl FnOnce() -> T) -> T {
    work()
}

/// Add `velocity(scratch, p)` to `out[i]` for every point p = `points[i]`, over all cores
/// (`parallel`, in [`points_per_task`] chunks) or on the calling thread; each task makes its own
/// scratch once.
///
/// # Panics
/// If `points` and `out` differ in length (a programming error).
fn accumulate<S>(
    points: &[[f64; 3]],
    out: &mut [[f64; 3]],
    parallel: bool,
    scratch: impl Fn() -> S + Sync,
    velocity: impl Fn(&mut S, [f64; 3]) -> [f64; 3] + Sync,
) {
    assert_eq!(points.len(), out.len(), "one output per target point");
    let run = |out: &mut [[f64; 3]], points: &[[f64; 3]]| {
        let mut s = scratch();
        for (o, &p) in out.iter_mut().zip(points) {
            let v = velocity(&mut s, p);
            o[0] += v[0];
            o[1] += v[1];
            o[2] += v[2];
        }
    };
    if parallel {
        let chunk = points_per_task(points.len());
        out.par_chunks_mut(chunk)
            .zip(points.par_chunks(chunk))
            .for_each(|(out, points)| run(out, points));
    } else {
        run(out, points);
    }
}

/// Points per rayon task: about four tasks per thread (for balance), at least
/// [`POINTS_PER_TASK`] points each (to amortize scheduling and the scratch).
fn points_per_task(points: usize) -> usize {
    points
        .div_ceil(4 * rayon::current_num_threads())
        .max(POINTS_PER_TASK)
}
