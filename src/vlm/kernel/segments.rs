//! Independent straight vortex segments ([`SegmentSet`]) and the loop that sums them at a point.

use serde::{Deserialize, Serialize};

use super::{accumulate, Isa, INV_FOUR_PI, LANES, TINY};

/// Straight vortex segments A -> B with circulations (m^2/s), as a structure of arrays.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SegmentSet {
    /// x of the start points A (m).
    pub ax: Vec<f64>,
    /// y of A (m).
    pub ay: Vec<f64>,
    /// z of A (m).
    pub az: Vec<f64>,
    /// x of the end points B (m).
    pub bx: Vec<f64>,
    /// y of B (m).
    pub by: Vec<f64>,
    /// z of B (m).
    pub bz: Vec<f64>,
    /// Circulation, positive by the right-hand rule about A -> B (m^2/s).
    pub gamma: Vec<f64>,
}

impl SegmentSet {
    /// An empty set with room for `n` segments.
    pub fn with_capacity(n: usize) -> Self {
        let v = || Vec::with_capacity(n);
        SegmentSet {
            ax: v(),
            ay: v(),
            az: v(),
            bx: v(),
            by: v(),
            bz: v(),
            gamma: v(),
        }
    }

    /// Number of segments.
    pub fn len(&self) -> usize {
        self.gamma.len()
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.gamma.is_empty()
    }

    /// Append segment `a -> b` with circulation `gamma`.
    pub fn push(&mut self, a: [f64; 3], b: [f64; 3], gamma: f64) {
        self.ax.push(a[0]);
        self.ay.push(a[1]);
        self.az.push(a[2]);
        self.bx.push(b[0]);
        self.by.push(b[1]);
        self.bz.push(b[2]);
        self.gamma.push(gamma);
    }

    /// The mirror image in the plane y = 0 of every segment, in the same order, with the opposite
    /// circulation (see [`SegmentSet::push_mirror_images`]).
    pub fn mirror_image(&self) -> SegmentSet {
        let negated = |v: &[f64]| v.iter().map(|x| -x).collect();
        SegmentSet {
            ax: self.ax.clone(),
            ay: negated(&self.ay),
            az: self.az.clone(),
            bx: self.bx.clone(),
            by: negated(&self.by),
            bz: self.bz.clone(),
            gamma: negated(&self.gamma),
        }
    }

    /// Append the mirror image in the plane y = 0 of every segment already in the set. A
    /// reflection reverses the sense of rotation, so each image carries the opposite circulation.
    pub fn push_mirror_images(&mut self) {
        let n = self.len();
        for k in 0..n {
            let a = [self.ax[k], -self.ay[k], self.az[k]];
            let b = [self.bx[k], -self.by[k], self.bz[k]];
            self.push(a, b, -self.gamma[k]);
        }
    }
}

/// Velocity (m/s per unit circulation) induced at `p` by the segment `a -> b`; `rc2` is the
/// squared core radius (m^2).
#[inline(always)]
pub fn unit_segment_velocity(p: [f64; 3], a: [f64; 3], b: [f64; 3], rc2: f64) -> [f64; 3] {
    let k = kernel_scalar(p, a[0], a[1], a[2], b[0], b[1], b[2], rc2);
    [k[0], k[1], k[2]]
}

/// The kernel on scalars: returns (r1 x r2) times the scalar factor, for unit circulation.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn kernel_scalar(
    p: [f64; 3],
    ax: f64,
    ay: f64,
    az: f64,
    bx: f64,
    by: f64,
    bz: f64,
    rc2: f64,
) -> [f64; 3] {
    let (r1x, r1y, r1z) = (p[0] - ax, p[1] - ay, p[2] - az);
    let (r2x, r2y, r2z) = (p[0] - bx, p[1] - by, p[2] - bz);
    let (r0x, r0y, r0z) = (bx - ax, by - ay, bz - az);
    let cx = r1y * r2z - r1z * r2y;
    let cy = r1z * r2x - r1x * r2z;
    let cz = r1x * r2y - r1y * r2x;
    let c2 = cx * cx + cy * cy + cz * cz;
    let r0sq = r0x * r0x + r0y * r0y + r0z * r0z;
    // r0 . (r1/|r1| - r2/|r2|) = (|r1| + |r2|) (|r1| |r2| - r1 . r2) / (|r1| |r2|) since r0 = r1 - r2.
    let l1 = (r1x * r1x + r1y * r1y + r1z * r1z).sqrt();
    let l2 = (r2x * r2x + r2y * r2y + r2z * r2z).sqrt();
    let l12 = l1 * l2;
    let r12 = r1x * r2x + r1y * r2y + r1z * r2z;
    let f = INV_FOUR_PI * (l1 + l2) * (l12 - r12) / (l12 * (c2 + rc2 * r0sq) + TINY);
    // On a collapsed segment r1 = r2, so the cross product is an exact zero, but l12 - r12 may be a
    // rounding residue over TINY; the select keeps 0 * f from ever becoming 0 * inf.
    let f = if r0sq > 0.0 { f } else { 0.0 };
    [cx * f, cy * f, cz * f]
}

/// Velocity induced at one point by all segments of the set (m/s).
#[inline(always)]
pub(super) fn velocity_at_portable(s: &SegmentSet, p: [f64; 3], rc2: f64) -> [f64; 3] {
    let n = s.len();
    let full = n - n % LANES;
    let mut acc = [[0.0f64; LANES]; 3];
    let mut k = 0;
    while k < full {
        let lanes = |v: &[f64]| -> [f64; LANES] { v[k..k + LANES].try_into().expect("full lane") };
        let (ax, ay, az) = (lanes(&s.ax), lanes(&s.ay), lanes(&s.az));
        let (bx, by, bz, g) = (lanes(&s.bx), lanes(&s.by), lanes(&s.bz), lanes(&s.gamma));
        for l in 0..LANES {
            let v = kernel_scalar(p, ax[l], ay[l], az[l], bx[l], by[l], bz[l], rc2);
            acc[0][l] += v[0] * g[l];
            acc[1][l] += v[1] * g[l];
            acc[2][l] += v[2] * g[l];
        }
        k += LANES;
    }
    let mut out = [
        acc[0].iter().sum(),
        acc[1].iter().sum(),
        acc[2].iter().sum(),
    ];
    for i in full..n {
        let v = kernel_scalar(p, s.ax[i], s.ay[i], s.az[i], s.bx[i], s.by[i], s.bz[i], rc2);
        out[0] += v[0] * s.gamma[i];
        out[1] += v[1] * s.gamma[i];
        out[2] += v[2] * s.gamma[i];
    }
    out
}

/// The same loop compiled for AVX2 and FMA.
///
/// # Safety
/// The caller must have checked that the CPU supports AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn velocity_at_avx2(s: &SegmentSet, p: [f64; 3], rc2: f64) -> [f64; 3] {
    velocity_at_portable(s, p, rc2)
}

/// The same loop compiled for AVX-512 (eight lanes in one register).
///
/// # Safety
/// The caller must have checked that the CPU supports AVX-512F, AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
unsafe fn velocity_at_avx512(s: &SegmentSet, p: [f64; 3], rc2: f64) -> [f64; 3] {
    velocity_at_portable(s, p, rc2)
}

/// Velocity at one point, on the instruction set `isa` (from [`Isa::detect`]). Every build runs
/// the same operations in the same order (Rust does not contract to FMA on its own), so the result
/// is bit-identical whichever is chosen.
#[inline]
pub(super) fn velocity_at(s: &SegmentSet, p: [f64; 3], rc2: f64, isa: Isa) -> [f64; 3] {
    match isa {
        Isa::Portable => velocity_at_portable(s, p, rc2),
        // SAFETY: `Isa::detect` returns Avx2 only when the CPU has AVX2 and FMA.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe { velocity_at_avx2(s, p, rc2) },
        // SAFETY: `Isa::detect` returns Avx512 only when the CPU has AVX-512F, AVX2 and FMA.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => unsafe { velocity_at_avx512(s, p, rc2) },
    }
}

/// Add to `out[i]` the velocity (m/s) induced at `points[i]` by every segment, using all cores.
/// `core_radius_m` is the vortex core radius r_c (m).
///
/// # Panics
/// If `points` and `out` differ in length (a programming error).
pub fn add_induced_velocity(
    segments: &SegmentSet,
    points: &[[f64; 3]],
    core_radius_m: f64,
    out: &mut [[f64; 3]],
) {
    add_segment_velocity(segments, points, core_radius_m, true, out);
}

/// [`add_induced_velocity`] on all cores (`parallel`) or on the calling thread only.
pub(super) fn add_segment_velocity(
    segments: &SegmentSet,
    points: &[[f64; 3]],
    core_radius_m: f64,
    parallel: bool,
    out: &mut [[f64; 3]],
) {
    let (rc2, isa) = (core_radius_m * core_radius_m, Isa::detect());
    accumulate(
        points,
        out,
        parallel,
        || (),
        |_, p| velocity_at(segments, p, rc2, isa),
    );
}
