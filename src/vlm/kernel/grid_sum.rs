//! The grid loop: the Biot-Savart sum of whole [`VortexGrid`]s at a point, in double or single
//! precision, node vectors shared by the edges that meet at each node.

use crate::vlm::aligned::CacheAligned;

use super::grid::{node_lead, split_f32, VortexGrid, BLOCK_EDGES};
use super::{accumulate, Isa, INV_FOUR_PI, LANES, TINY};

/// A floating-point type the grid loop runs in. `f64` is the exact path, used by default; `f32`
/// is the fast path of large free wakes ([`Precision::Single`]): twice the lanes per register and
/// cheaper divisions and square roots, at a relative error of about 1e-6 of the largest speed.
///
/// Both evaluate the same formula; the single-precision one is arranged against cancellation
/// (see [`Real::projection`]), and in both the vectors r = P - node are as accurate as `f64`
/// differences rounded once (see [`Real::node_lanes`]), so a wake far downstream of the origin
/// loses nothing to its coordinates.
pub(in crate::vlm) trait Real:
    Copy
    + Default
    + PartialOrd
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Div<Output = Self>
    + std::ops::AddAssign
{
    const ZERO: Self;
    /// Keeps 0/0 at segment ends and on collapsed segments at an exact zero.
    const TINY: Self;
    /// Whether the lane sums are carried into `f64` after every block of edges (so that no
    /// single-precision sum runs over more than [`BLOCK_EDGES`] / lanes terms).
    const FLUSH_EACH_BLOCK: bool;
    fn of(x: f64) -> Self;
    fn to_f64(self) -> f64;
    fn sqrt(self) -> Self;
    /// self * a + b: unfused for `f64` (its bits stay those of the plain products), fused for
    /// `f32` (one rounding, fewer instructions; `mul_add` is exact on every instruction set, so
    /// the bits do not depend on which one runs).
    fn mul_add(self, a: Self, b: Self) -> Self;
    /// The projection r0 . (r1/|r1| - r2/|r2|) = (|r1| + |r2|) N / (|r1| |r2| D) as (N, D),
    /// from l12 = |r1| |r2|, r12 = r1 . r2 and c2 = |r1 x r2|^2.
    fn projection(l12: Self, r12: Self, c2: Self) -> (Self, Self);
    /// The grid's edge arrays in this precision (see [`VortexGrid::double_edges`]).
    fn edges(grid: &VortexGrid) -> [&[Self]; 4];
    /// a b - c d, the component of a cross product.
    fn cross_term(a: Self, b: Self, c: Self, d: Self) -> Self;
    /// `x` (m) as (high, low) parts whose sum holds it (`f64`: the low part is zero and unused).
    fn split(x: f64) -> (Self, Self);
    /// The node coordinates x, y, z of `grid` (m), each as (high, low) parts (`f64`: the
    /// coordinates twice, the second unused).
    fn node_parts(grid: &VortexGrid) -> [[&[Self]; 2]; 3];
    /// The coordinate difference p - n (m) from their parts, as [`Real::node_lanes`] forms it.
    fn difference(p: (Self, Self), n: (Self, Self)) -> Self;
    /// |r| (m) from its components, as [`Real::node_lanes`] forms it.
    fn length(x: Self, y: Self, z: Self) -> Self;
    /// A target point (m) as [`Real::node_lanes`] takes it.
    type Target: Copy;
    fn target(p: [f64; 3]) -> Self::Target;
    /// The vectors r = P - node (m) from nodes `first..first + L` of `grid` to the target `p`,
    /// and their lengths |r|, as lanes [x, y, z, |r|].
    ///
    /// # Safety
    /// `first + L` must not exceed the grid's node arrays.
    unsafe fn node_lanes<const L: usize>(
        grid: &VortexGrid,
        first: usize,
        p: Self::Target,
    ) -> [[Self; L]; 4];
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    const TINY: Self = TINY;
    const FLUSH_EACH_BLOCK: bool = false;
    #[inline(always)]
    fn of(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        self * a + b
    }
    /// N = |r1| |r2| - r1 . r2, D = 1: the cancellation of a far point (r1 and r2 nearly parallel)
    /// costs (distance / length)^2 of 1e-16, harmless at any size of wake.
    #[inline(always)]
    fn projection(l12: Self, r12: Self, _c2: Self) -> (Self, Self) {
        (l12 - r12, 1.0)
    }
    fn edges(grid: &VortexGrid) -> [&[Self]; 4] {
        grid.double_edges()
    }
    /// Unfused, as the general kernel evaluates it (same bits).
    #[inline(always)]
    fn cross_term(a: Self, b: Self, c: Self, d: Self) -> Self {
        a.mul_add(b, 0.0 - c * d)
    }
    #[inline(always)]
    fn split(x: f64) -> (f64, f64) {
        (x, 0.0)
    }
    #[inline(always)]
    fn node_parts(grid: &VortexGrid) -> [[&[f64]; 2]; 3] {
        [&grid.x, &grid.y, &grid.z].map(|x| [&x[..], &x[..]])
    }
    #[inline(always)]
    fn difference(p: (f64, f64), n: (f64, f64)) -> f64 {
        p.0 - n.0
    }
    #[inline(always)]
    fn length(x: f64, y: f64, z: f64) -> f64 {
        (x * x + y * y + z * z).sqrt()
    }
    type Target = [f64; 3];
    #[inline(always)]
    fn target(p: [f64; 3]) -> [f64; 3] {
        p
    }
    #[inline(always)]
    unsafe fn node_lanes<const L: usize>(
        grid: &VortexGrid,
        first: usize,
        p: [f64; 3],
    ) -> [[f64; L]; 4] {
        // SAFETY: in bounds by the caller's contract.
        let nodes: [[f64; L]; 3] = unsafe {
            [
                lane(&grid.x, first),
                lane(&grid.y, first),
                lane(&grid.z, first),
            ]
        };
        let mut r = [[0.0; L]; 4];
        for l in 0..L {
            let (dx, dy, dz) = (p[0] - nodes[0][l], p[1] - nodes[1][l], p[2] - nodes[2][l]);
            r[0][l] = dx;
            r[1][l] = dy;
            r[2][l] = dz;
            r[3][l] = Self::length(dx, dy, dz);
        }
        r
    }
}

impl Real for f32 {
    const ZERO: Self = 0.0;
    const TINY: Self = f32::MIN_POSITIVE;
    const FLUSH_EACH_BLOCK: bool = true;
    #[inline(always)]
    fn of(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        f32::mul_add(self, a, b)
    }
    /// In single precision |r1| |r2| - r1 . r2 would lose (distance / length)^2 of 6e-8, all of
    /// it for a segment a thousand lengths away. Where r1 . r2 > 0 (the point is off the segment's
    /// span) the Lagrange identity |r1|^2 |r2|^2 - (r1 . r2)^2 = |r1 x r2|^2 gives it without
    /// cancellation: N = |r1 x r2|^2, D = |r1| |r2| + r1 . r2; elsewhere the difference is benign.
    #[inline(always)]
    fn projection(l12: Self, r12: Self, c2: Self) -> (Self, Self) {
        let off_span = r12 > 0.0;
        (
            if off_span { c2 } else { l12 - r12 },
            if off_span { l12 + r12 } else { 1.0 },
        )
    }
    fn edges(grid: &VortexGrid) -> [&[Self]; 4] {
        let [a, b, c, d] = &grid.single;
        [a, b, c, d]
    }
    /// One product and one fused multiply-subtract.
    #[inline(always)]
    fn cross_term(a: Self, b: Self, c: Self, d: Self) -> Self {
        a.mul_add(b, -(c * d))
    }
    #[inline(always)]
    fn split(x: f64) -> (f32, f32) {
        split_f32(x)
    }
    #[inline(always)]
    fn node_parts(grid: &VortexGrid) -> [[&[f32]; 2]; 3] {
        let [x, y, z] = &grid.single_nodes;
        [x, y, z].map(|axis| [&axis.high[..], &axis.low[..]])
    }
    #[inline(always)]
    fn difference(p: (f32, f32), n: (f32, f32)) -> f32 {
        (p.0 - n.0) + (p.1 - n.1)
    }
    #[inline(always)]
    fn length(x: f32, y: f32, z: f32) -> f32 {
        z.mul_add(z, y.mul_add(y, x * x)).sqrt()
    }
    /// Each coordinate as (high, low), like the grid's nodes.
    type Target = [(f32, f32); 3];
    #[inline(always)]
    fn target(p: [f64; 3]) -> [(f32, f32); 3] {
        p.map(split_f32)
    }
    /// r = (P_high - node_high) + (P_low - node_low): within two roundings of the `f64`
    /// difference rounded to `f32` (so a wake far downstream loses nothing to its coordinates),
    /// at a third of the instructions of differences formed in `f64` and converted.
    #[inline(always)]
    unsafe fn node_lanes<const L: usize>(
        grid: &VortexGrid,
        first: usize,
        p: [(f32, f32); 3],
    ) -> [[f32; L]; 4] {
        let mut r = [[0.0; L]; 4];
        for (r, (axis, (p_high, p_low))) in r.iter_mut().zip(grid.single_nodes.iter().zip(p)) {
            // SAFETY: in bounds by the caller's contract.
            let (high, low): ([f32; L], [f32; L]) =
                unsafe { (lane(&axis.high, first), lane(&axis.low, first)) };
            for (r, (high, low)) in r.iter_mut().zip(high.iter().zip(&low)) {
                *r = Self::difference((p_high, p_low), (*high, *low));
            }
        }
        let [x, y, z, length] = &mut r;
        for (length, ((dx, dy), dz)) in length.iter_mut().zip(x.iter().zip(&*y).zip(&*z)) {
            *length = Self::length(*dx, *dy, *dz);
        }
        r
    }
}

/// The arithmetic of a Biot-Savart sum: [`Precision::Double`] everywhere by default;
/// [`Precision::Single`] for the large sums of a free wake whose `wake_tolerance` allows it
/// (see [`crate::vlm::treecode::add_lattice_velocity`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    /// `f64` throughout.
    Double,
    /// Node vectors from split `f32` coordinates (as accurate as `f64` differences), the segment
    /// law in `f32` with twice the lanes, the sums carried into `f64` every block: relative error
    /// about 1e-6 of the largest speed.
    Single,
}

/// Tightest `wake_tolerance` that [`Precision::Single`] serves: its velocity error is about 1e-6
/// of the largest speed (measured by the tests on wakes of 1e3 to 1e4 segments).
pub const SINGLE_PRECISION_TOLERANCE: f64 = 1e-5;

/// Lanes of the single-precision grid loop (one AVX-512 register of `f32`).
pub(in crate::vlm) const SINGLE_LANES: usize = 16;

/// Vectors r = P - node (m) and their lengths |r| for one block of grid nodes: per-task scratch.
pub(in crate::vlm) struct NodeVectors<R: Real> {
    x: CacheAligned<R>,
    y: CacheAligned<R>,
    z: CacheAligned<R>,
    length: CacheAligned<R>,
}

impl<R: Real> NodeVectors<R> {
    /// Scratch large enough for a block of any of `grids`.
    pub(in crate::vlm) fn for_grids(grids: &[VortexGrid]) -> Self {
        let lead = grids.iter().map(|g| node_lead(g.cols)).max().unwrap_or(0);
        let n = BLOCK_EDGES + lead;
        NodeVectors {
            x: CacheAligned::zeros(n),
            y: CacheAligned::zeros(n),
            z: CacheAligned::zeros(n),
            length: CacheAligned::zeros(n),
        }
    }

    /// Store at entries `at..at + L` the vectors from nodes `first..first + L` of `grid` to `p`
    /// and their lengths ([`Real::node_lanes`]).
    ///
    /// # Safety
    /// `first + L` must not exceed the grid's node arrays, nor `at + L` this scratch.
    #[inline(always)]
    unsafe fn fill_lanes<const L: usize>(
        &mut self,
        grid: &VortexGrid,
        first: usize,
        at: usize,
        p: R::Target,
    ) {
        // SAFETY: in bounds by the caller's contract.
        unsafe {
            let [x, y, z, length] = R::node_lanes::<L>(grid, first, p);
            store_lane(&mut self.x, at, x);
            store_lane(&mut self.y, at, y);
            store_lane(&mut self.z, at, z);
            store_lane(&mut self.length, at, length);
        }
    }

    /// Whether entries `0..n` exist in every array.
    fn holds(&self, n: usize) -> bool {
        [&self.x, &self.y, &self.z, &self.length]
            .iter()
            .all(|w| w.len() >= n)
    }
}

/// The lane of `w` starting at `from`.
///
/// # Safety
/// `from + L <= w.len()`.
#[inline(always)]
pub(in crate::vlm) unsafe fn lane<T: Copy, const L: usize>(w: &[T], from: usize) -> [T; L] {
    debug_assert!(from + L <= w.len());
    // SAFETY: in bounds by the caller's contract; [T; L] is aligned as T.
    unsafe { w.as_ptr().add(from).cast::<[T; L]>().read() }
}

/// Store `lanes` into `w` from `at` on.
///
/// # Safety
/// `at + L <= w.len()`.
#[inline(always)]
unsafe fn store_lane<T: Copy, const L: usize>(w: &mut [T], at: usize, lanes: [T; L]) {
    debug_assert!(at + L <= w.len());
    // SAFETY: in bounds by the caller's contract; [T; L] is aligned as T.
    unsafe { w.as_mut_ptr().add(at).cast::<[T; L]>().write(lanes) }
}

/// The kernel on one segment from the node vectors r1 = P - A, r2 = P - B and their lengths:
/// r1 x r2 and the scalar factor times Gamma (without the 1 / (4 pi)) whose product is the velocity.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(in crate::vlm) fn edge_kernel<R: Real>(
    r1: [R; 3],
    l1: R,
    r2: [R; 3],
    l2: R,
    length2: R,
    gamma: R,
    rc2: R,
) -> ([R; 3], R) {
    let cx = R::cross_term(r1[1], r2[2], r1[2], r2[1]);
    let cy = R::cross_term(r1[2], r2[0], r1[0], r2[2]);
    let cz = R::cross_term(r1[0], r2[1], r1[1], r2[0]);
    let c2 = cz.mul_add(cz, cy.mul_add(cy, cx * cx));
    let l12 = l1 * l2;
    let r12 = r1[2].mul_add(r2[2], r1[1].mul_add(r2[1], r1[0] * r2[0]));
    let (numerator, denominator) = R::projection(l12, r12, c2);
    let f = (l1 + l2) * numerator / (l12 * denominator).mul_add(rc2.mul_add(length2, c2), R::TINY);
    let f = if length2 > R::ZERO {
        f * gamma
    } else {
        R::ZERO
    };
    ([cx, cy, cz], f)
}

/// Add to `acc` one lane of edges, from node-vector entries `at..at + L` to the entries
/// `offset` further on, with circulations and squared lengths `gamma[k..]`, `length2[k..]`.
///
/// # Safety
/// `at + offset + L` must not exceed the scratch, nor `k + L` `gamma` and `length2`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
unsafe fn accumulate_lane<R: Real, const L: usize>(
    v: &NodeVectors<R>,
    at: usize,
    offset: usize,
    gamma: &[R],
    length2: &[R],
    k: usize,
    rc2: R,
    acc: &mut [[R; L]; 3],
) {
    let b = at + offset;
    // SAFETY: in bounds by the caller's contract.
    let (ax, ay, az, al): ([R; L], [R; L], [R; L], [R; L]) = unsafe {
        (
            lane(&v.x, at),
            lane(&v.y, at),
            lane(&v.z, at),
            lane(&v.length, at),
        )
    };
    // SAFETY: as above.
    let (bx, by, bz, bl): ([R; L], [R; L], [R; L], [R; L]) = unsafe {
        (
            lane(&v.x, b),
            lane(&v.y, b),
            lane(&v.z, b),
            lane(&v.length, b),
        )
    };
    // SAFETY: as above.
    let (g, s): ([R; L], [R; L]) = unsafe { (lane(gamma, k), lane(length2, k)) };
    for l in 0..L {
        let (c, f) = edge_kernel(
            [ax[l], ay[l], az[l]],
            al[l],
            [bx[l], by[l], bz[l]],
            bl[l],
            s[l],
            g[l],
            rc2,
        );
        for d in 0..3 {
            acc[d][l] = c[d].mul_add(f, acc[d][l]);
        }
    }
}

/// Add to `acc` the two edges of the lane of slots `k..k + L` of `grid`, whose node vectors are
/// at scratch entries `at..` and, for the nodes a row on, `at + across..` ([`accumulate_lane`]).
///
/// # Safety
/// As [`accumulate_lane`] with offsets 1 and `across`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
unsafe fn accumulate_slots<R: Real, const L: usize>(
    v: &NodeVectors<R>,
    grid: &VortexGrid,
    at: usize,
    across: usize,
    k: usize,
    rc2: R,
    acc: &mut [[R; L]; 3],
) {
    let [along_gamma, along_length2, across_gamma, across_length2] = R::edges(grid);
    // SAFETY: by the caller's contract.
    unsafe {
        accumulate_lane::<R, L>(v, at, 1, along_gamma, along_length2, k, rc2, acc);
        let (g, s) = (across_gamma, across_length2);
        accumulate_lane::<R, L>(v, at, across, g, s, k, rc2, acc);
    }
}

/// Consecutive edge slots `slots` of the grid numbered `grid` (in the slice of grids summed):
/// a part of a sheet summed directly, as the treecode's near fields are (`run_sum.rs`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub(in crate::vlm) struct SlotRun {
    pub(in crate::vlm) grid: usize,
    pub(in crate::vlm) slots: std::ops::Range<usize>,
}

/// Velocity at one point from the edges of `grids`, in `R` with `L` lanes (the loop the
/// compiler vectorizes). Nodes are visited in blocks of [`BLOCK_EDGES`] slots: each node's
/// vector is computed [`node_lead`] slots ahead of the edges that use it, in the same pass.
#[inline(always)]
pub(in crate::vlm) fn grid_velocity_at_portable<R: Real, const L: usize>(
    grids: &[VortexGrid],
    p: [f64; 3],
    rc2: f64,
    v: &mut NodeVectors<R>,
) -> [f64; 3] {
    let (rc2, target) = (R::of(rc2), R::target(p));
    let mut acc = [[R::ZERO; L]; 3];
    let mut total = [[0.0f64; L]; 3];
    for grid in grids {
        let lead = node_lead(grid.cols);
        let (mut first, end) = (0, grid.slots);
        while first < end {
            let n = (end - first).min(BLOCK_EDGES);
            // The bounds of every access of this block, checked once: nodes up to
            // first + lead + n, scratch up to lead + n (an edge reaches at most cols <= lead
            // entries ahead), edge slots up to first + n; n and lead are whole lanes.
            assert!(
                grid.holds(first + lead + n, first + n)
                    && v.holds(lead + n)
                    && grid.cols <= lead
                    && n.is_multiple_of(L)
                    && lead.is_multiple_of(L),
                "grid block within its arrays"
            );
            for at in (0..lead).step_by(L) {
                // SAFETY: first + at + L <= first + lead and at + L <= lead (asserted).
                unsafe { v.fill_lanes::<L>(grid, first + at, at, target) };
            }
            for at in (0..n).step_by(L) {
                let k = first + at;
                // SAFETY: k + lead + L <= first + lead + n, lead + at + L <= lead + n,
                // at + cols + L <= n + lead and k + L <= first + n (asserted).
                unsafe {
                    v.fill_lanes::<L>(grid, k + lead, lead + at, target);
                    accumulate_slots::<R, L>(v, grid, at, grid.cols, k, rc2, &mut acc);
                }
            }
            if R::FLUSH_EACH_BLOCK {
                carry_lanes(&mut acc, &mut total);
            }
            first += n;
        }
    }
    carry_lanes(&mut acc, &mut total);
    let sum = |lanes: &[f64; L]| INV_FOUR_PI * lanes.iter().sum::<f64>();
    [sum(&total[0]), sum(&total[1]), sum(&total[2])]
}

/// Add the lane sums `acc` into `total` and clear them. For `f64` without per-block carries this
/// happens once, onto zeros, so the sum is exactly the lanes'.
#[inline(always)]
pub(super) fn carry_lanes<R: Real, const L: usize>(
    acc: &mut [[R; L]; 3],
    total: &mut [[f64; L]; 3],
) {
    for (a, t) in acc.iter_mut().zip(total.iter_mut()) {
        for (a, t) in a.iter_mut().zip(t.iter_mut()) {
            *t += a.to_f64();
            *a = R::ZERO;
        }
    }
}

/// The grid loop compiled for the target features `$features` (which the caller must have
/// checked the CPU has), as the function `$name`.
macro_rules! grid_loop_for {
    ($name:ident, $features:literal) => {
        /// The grid loop compiled for the target features of its name.
        ///
        /// # Safety
        /// The caller must have checked that the CPU has these features.
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $features)]
        unsafe fn $name<R: Real, const L: usize>(
            v: &mut NodeVectors<R>,
            grids: &[VortexGrid],
            p: [f64; 3],
            rc2: f64,
        ) -> [f64; 3] {
            grid_velocity_at_portable::<R, L>(grids, p, rc2, v)
        }
    };
}
grid_loop_for!(grid_velocity_at_avx2, "avx2,fma");
grid_loop_for!(grid_velocity_at_avx512, "avx512f,avx2,fma");

/// Velocity at one point from the edges of `grids`, on the instruction set `isa`
/// (bit-identical on all).
#[inline]
pub(super) fn grid_velocity_at<R: Real, const L: usize>(
    grids: &[VortexGrid],
    p: [f64; 3],
    rc2: f64,
    v: &mut NodeVectors<R>,
    isa: Isa,
) -> [f64; 3] {
    match isa {
        Isa::Portable => grid_velocity_at_portable::<R, L>(grids, p, rc2, v),
        // SAFETY: `Isa::detect` returns Avx2 only when the CPU has AVX2 and FMA.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe { grid_velocity_at_avx2::<R, L>(v, grids, p, rc2) },
        // SAFETY: `Isa::detect` returns Avx512 only when the CPU has AVX-512F, AVX2 and FMA.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => unsafe { grid_velocity_at_avx512::<R, L>(v, grids, p, rc2) },
    }
}

/// Add to `out[i]` the velocity (m/s) induced at `points[i]` by every edge of `grids`, using all
/// cores, in double precision. `core_radius_m` is the vortex core radius r_c (m).
///
/// # Panics
/// If `points` and `out` differ in length (a programming error).
pub fn add_grid_induced_velocity(
    grids: &[VortexGrid],
    points: &[[f64; 3]],
    core_radius_m: f64,
    out: &mut [[f64; 3]],
) {
    add_grid_induced_velocity_in(Precision::Double, grids, points, core_radius_m, out);
}

/// [`add_grid_induced_velocity`] in the arithmetic `precision`.
///
/// # Panics
/// If `points` and `out` differ in length (a programming error).
pub fn add_grid_induced_velocity_in(
    precision: Precision,
    grids: &[VortexGrid],
    points: &[[f64; 3]],
    core_radius_m: f64,
    out: &mut [[f64; 3]],
) {
    match precision {
        Precision::Double => {
            accumulate_grids::<f64, LANES>(grids, points, core_radius_m, out, true);
        }
        Precision::Single => {
            accumulate_grids::<f32, SINGLE_LANES>(grids, points, core_radius_m, out, true);
        }
    }
}

/// The grid kernel over `points`, on all cores (`parallel`) or on the calling thread.
pub(super) fn accumulate_grids<R: Real, const L: usize>(
    grids: &[VortexGrid],
    points: &[[f64; 3]],
    core_radius_m: f64,
    out: &mut [[f64; 3]],
    parallel: bool,
) {
    let (rc2, isa) = (core_radius_m * core_radius_m, Isa::detect());
    accumulate(
        points,
        out,
        parallel,
        || NodeVectors::<R>::for_grids(grids),
        |scratch, p| grid_velocity_at::<R, L>(grids, p, rc2, scratch, isa),
    );
}
