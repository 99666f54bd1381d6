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
//! about half a square root per segment instead of two. Both inner loops run in lanes of eight
//! independent accumulators that the compiler maps onto SIMD registers. Each loop is compiled
//! three times (portable, AVX2/FMA, AVX-512) and the widest one the CPU supports is chosen at run
//! time; all three perform the same operations in the same order (Rust does not contract to FMA
//! on its own), so the result does not depend on the choice. Target points are distributed over
//! cores with rayon, in a few large chunks per thread.

use rayon::prelude::*;

use super::aligned::CacheAligned;
use serde::{Deserialize, Serialize};

/// 1 / (4 pi)
pub(super) const INV_FOUR_PI: f64 = 0.25 * std::f64::consts::FRAC_1_PI;
/// Keeps 0/0 at segment ends and on collapsed segments at an exact zero.
const TINY: f64 = f64::MIN_POSITIVE;
/// Accumulator lanes of the inner loop.
pub(super) const LANES: usize = 8;
/// Fewest target points per rayon task: enough work to amortize scheduling.
const POINTS_PER_TASK: usize = 8;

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
fn velocity_at_portable(s: &SegmentSet, p: [f64; 3], rc2: f64) -> [f64; 3] {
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

/// Velocity at one point, on the instruction set `isa` (from [`Isa::detect`]). Every build runs
/// the same operations in the same order (Rust does not contract to FMA on its own), so the result
/// is bit-identical whichever is chosen.
#[inline]
fn velocity_at(s: &SegmentSet, p: [f64; 3], rc2: f64, isa: Isa) -> [f64; 3] {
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
fn add_segment_velocity(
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

/// Edge slots evaluated per block: the node vectors of a block stay in L1 cache. A multiple of
/// [`GRID_PAD`].
const BLOCK_EDGES: usize = 512;
/// Grids pad their edge slots and node lead to whole lanes of the widest loop (single
/// precision).
const GRID_PAD: usize = SINGLE_LANES;

/// A sheet of vortex rings stored by its nodes: a structured grid of `rows x cols` nodes whose
/// edges are straight vortex segments, each with its net circulation (the difference of the two
/// rings sharing it).
///
/// The vectors from a target point to the nodes, and their lengths, are computed once per node
/// and shared by the (up to four) edges meeting there: one square root per node instead of two
/// per segment. Edge slot k (k = i cols + j) holds the edge along the row from node k to node
/// k + 1 and the edge across rows from node k to node k + cols, so that one unbroken loop over
/// whole lanes of slots covers the grid: the slot of a row's last node holds a phantom along-row
/// edge (to the next row's first node), and the slots are padded to whole lanes. Edges that carry
/// no circulation, phantoms and padding included, are stored with zero length and so masked
/// exactly like collapsed segments; the node arrays are padded with copies of the last node.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VortexGrid {
    rows: usize,
    cols: usize,
    /// Edge slots: rows x cols rounded up to whole lanes.
    slots: usize,
    /// Node coordinates (m), row-major, padded to `slots + node_lead(cols)` entries.
    x: CacheAligned<f64>,
    y: CacheAligned<f64>,
    z: CacheAligned<f64>,
    /// Net circulation (m^2/s) of the edge k -> k + 1 per slot, zero where there is none.
    along_gamma: CacheAligned<f64>,
    /// Squared length (m^2) of the edge k -> k + 1, zero where it carries nothing.
    along_length2: CacheAligned<f64>,
    /// Net circulation (m^2/s) of the edge k -> k + cols per slot, zero where there is none.
    across_gamma: CacheAligned<f64>,
    /// Squared length (m^2) of the edge k -> k + cols, zero where it carries nothing.
    across_length2: CacheAligned<f64>,
    /// The four edge arrays above rounded to `f32`, for [`Precision::Single`].
    single: [CacheAligned<f32>; 4],
    /// The node coordinates x, y, z split for [`Precision::Single`]: each as the pair (high,
    /// low) of `f32` arrays whose sum holds the `f64` coordinate to about 1e-14 relative.
    single_nodes: [SplitCoordinates; 3],
}

/// One coordinate of every node as high and low `f32` parts: x = high + low to 48 bits.
#[derive(Debug, Clone, Default, PartialEq)]
struct SplitCoordinates {
    high: CacheAligned<f32>,
    low: CacheAligned<f32>,
}

impl SplitCoordinates {
    fn of(x: &[f64]) -> Self {
        SplitCoordinates {
            high: CacheAligned::map(x, |x| split_f32(x).0),
            low: CacheAligned::map(x, |x| split_f32(x).1),
        }
    }

    fn negated(&self) -> Self {
        let negated = |v: &[f32]| CacheAligned::map(v, |x| -x);
        SplitCoordinates {
            high: negated(&self.high),
            low: negated(&self.low),
        }
    }
}

/// `x` as (high, low) in `f32`: high is `x` rounded, low the rounded remainder.
fn split_f32(x: f64) -> (f32, f32) {
    let high = x as f32;
    (high, (x - f64::from(high)) as f32)
}

impl VortexGrid {
    /// The grid of a sheet of vortex rings.
    ///
    /// `nodes` is row-major with `rows` rows of `spanwise + 1` nodes (m); ring (i, j) has corners
    /// (i, j), (i, j+1), (i+1, j+1), (i+1, j) and circulation `gamma[i * spanwise + j]` (m^2/s),
    /// positive along (i, j) -> (i, j+1). With `root_continues`, the ring left of column 0 is
    /// the mirror image of ring (i, 0), so the root edges across rows carry nothing.
    ///
    /// # Panics
    /// If `nodes` or `gamma` do not have the sizes stated (a programming error).
    pub fn from_rings(
        nodes: &[[f64; 3]],
        rows: usize,
        spanwise: usize,
        gamma: &[f64],
        root_continues: bool,
    ) -> Self {
        let cols = spanwise + 1;
        assert!(rows >= 1 && spanwise >= 1, "a grid has nodes and columns");
        assert_eq!(nodes.len(), rows * cols, "one node per grid point");
        let ring_rows = rows - 1;
        assert_eq!(
            gamma.len(),
            ring_rows * spanwise,
            "one circulation per ring"
        );
        let g = |i: usize, j: usize| gamma[i * spanwise + j];
        let slots = (rows * cols).div_ceil(GRID_PAD) * GRID_PAD;
        let padded = slots + node_lead(cols);
        let node = |k: usize| nodes[k.min(nodes.len() - 1)];
        let mut grid = VortexGrid {
            rows,
            cols,
            slots,
            x: CacheAligned::from_fn(padded, |k| node(k)[0]),
            y: CacheAligned::from_fn(padded, |k| node(k)[1]),
            z: CacheAligned::from_fn(padded, |k| node(k)[2]),
            along_gamma: CacheAligned::zeros(slots),
            along_length2: CacheAligned::zeros(slots),
            across_gamma: CacheAligned::zeros(slots),
            across_length2: CacheAligned::zeros(slots),
            single: Default::default(),
            single_nodes: Default::default(),
        };
        for i in 0..rows {
            for j in 0..spanwise {
                let ahead = if i > 0 { g(i - 1, j) } else { 0.0 };
                let own = if i < ring_rows { g(i, j) } else { 0.0 };
                let k = i * cols + j;
                grid.along_gamma[k] = own - ahead;
                grid.along_length2[k] = carrying_length2(nodes, k, k + 1, own - ahead);
            }
        }
        for i in 0..ring_rows {
            for j in 0..cols {
                let right = if j < spanwise { g(i, j) } else { 0.0 };
                let left = match j {
                    0 if root_continues => right,
                    0 => 0.0,
                    _ => g(i, j - 1),
                };
                let k = i * cols + j;
                grid.across_gamma[k] = left - right;
                grid.across_length2[k] = carrying_length2(nodes, k, k + cols, left - right);
            }
        }
        grid.single = grid
            .double_edges()
            .map(|w| CacheAligned::map(w, |x| x as f32));
        grid.single_nodes = [&grid.x, &grid.y, &grid.z].map(|w| SplitCoordinates::of(w));
        grid
    }

    /// The edge arrays: along-row circulation and squared length, across-row circulation and
    /// squared length.
    fn double_edges(&self) -> [&[f64]; 4] {
        [
            &self.along_gamma,
            &self.along_length2,
            &self.across_gamma,
            &self.across_length2,
        ]
    }

    /// Node rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Nodes per row.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Number of segments (edges) of the grid, including those with zero circulation.
    pub fn segment_count(&self) -> usize {
        self.rows * (self.cols - 1) + (self.rows - 1) * self.cols
    }

    /// The mirror image in the plane y = 0. A reflection reverses the sense of rotation, so each
    /// image edge carries the opposite circulation.
    pub fn mirror_image(&self) -> VortexGrid {
        let negated = |v: &[f64]| CacheAligned::map(v, |g| -g);
        let negated_single = |v: &[f32]| CacheAligned::map(v, |g| -g);
        let [along_gamma, along_length2, across_gamma, across_length2] = &self.single;
        let [x, y, z] = &self.single_nodes;
        VortexGrid {
            rows: self.rows,
            cols: self.cols,
            slots: self.slots,
            x: self.x.clone(),
            y: negated(&self.y),
            z: self.z.clone(),
            along_gamma: negated(&self.along_gamma),
            along_length2: self.along_length2.clone(),
            across_gamma: negated(&self.across_gamma),
            across_length2: self.across_length2.clone(),
            single: [
                negated_single(along_gamma),
                along_length2.clone(),
                negated_single(across_gamma),
                across_length2.clone(),
            ],
            single_nodes: [x.clone(), y.negated(), z.clone()],
        }
    }

    /// Whether nodes `0..nodes` and edge slots `0..slots` exist in every array.
    fn holds(&self, nodes: usize, slots: usize) -> bool {
        [&self.x, &self.y, &self.z].iter().all(|w| w.len() >= nodes)
            && (self.single_nodes.iter()).all(|w| w.high.len() >= nodes && w.low.len() >= nodes)
            && self.double_edges().iter().all(|w| w.len() >= slots)
            && self.single.iter().all(|w| w.len() >= slots)
    }

    /// The edges with non-zero circulation as general segments (for the general kernel).
    pub fn segments(&self) -> SegmentSet {
        let mut set = SegmentSet::with_capacity(self.segment_count());
        self.append_segments(&mut set);
        set
    }

    /// Node (i, j) (m).
    pub(super) fn node(&self, i: usize, j: usize) -> [f64; 3] {
        let k = i * self.cols + j;
        [self.x[k], self.y[k], self.z[k]]
    }

    /// Append to `set` the edges of the slots (i, j) with i in `rows` and j in `cols` that carry
    /// circulation, slot by slot (the edge along the row, then the edge across rows): a patch of
    /// the sheet. Patches that tile `0..rows() x 0..cols()` hold every edge once.
    pub(super) fn append_patch_segments(
        &self,
        rows: std::ops::Range<usize>,
        cols: std::ops::Range<usize>,
        set: &mut SegmentSet,
    ) {
        for i in rows {
            for j in cols.clone() {
                let k = i * self.cols + j;
                if self.along_gamma[k] != 0.0 {
                    set.push(self.node(i, j), self.node(i, j + 1), self.along_gamma[k]);
                }
                if self.across_gamma[k] != 0.0 {
                    set.push(self.node(i, j), self.node(i + 1, j), self.across_gamma[k]);
                }
            }
        }
    }

    /// Append the edges with non-zero circulation to `set`.
    pub fn append_segments(&self, set: &mut SegmentSet) {
        let node = |k: usize| [self.x[k], self.y[k], self.z[k]];
        for (k, &g) in self.along_gamma.iter().enumerate() {
            if g != 0.0 {
                set.push(node(k), node(k + 1), g);
            }
        }
        for (k, &g) in self.across_gamma.iter().enumerate() {
            if g != 0.0 {
                set.push(node(k), node(k + self.cols), g);
            }
        }
    }
}

/// How far the node vectors run ahead of the edge slots in the fused loop: a whole row (an edge
/// across rows reaches `cols` nodes ahead) in whole lanes plus two lanes, so that every edge reads
/// node vectors stored at least a full iteration earlier (no store-forwarding stalls).
fn node_lead(cols: usize) -> usize {
    cols.div_ceil(GRID_PAD) * GRID_PAD + 2 * GRID_PAD
}

/// |node b - node a|^2 (evaluated as the general kernel evaluates |r0|^2) for an edge carrying
/// `gamma`, zero for an edge carrying nothing.
fn carrying_length2(nodes: &[[f64; 3]], a: usize, b: usize, gamma: f64) -> f64 {
    if gamma == 0.0 {
        return 0.0;
    }
    let (a, b) = (nodes[a], nodes[b]);
    let (x, y, z) = (b[0] - a[0], b[1] - a[1], b[2] - a[2]);
    x * x + y * y + z * z
}

/// A floating-point type the grid loop runs in. `f64` is the exact path, used by default; `f32`
/// is the fast path of large free wakes ([`Precision::Single`]): twice the lanes per register and
/// cheaper divisions and square roots, at a relative error of about 1e-6 of the largest speed.
///
/// Both evaluate the same formula; the single-precision one is arranged against cancellation
/// (see [`Real::projection`]), and in both the vectors r = P - node are as accurate as `f64`
/// differences rounded once (see [`Real::node_lanes`]), so a wake far downstream of the origin
/// loses nothing to its coordinates.
pub(super) trait Real:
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
            r[3][l] = (dx * dx + dy * dy + dz * dz).sqrt();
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
                *r = (p_high - high) + (p_low - low);
            }
        }
        let [x, y, z, length] = &mut r;
        for (length, ((dx, dy), dz)) in length.iter_mut().zip(x.iter().zip(&*y).zip(&*z)) {
            *length = dz.mul_add(*dz, dy.mul_add(*dy, dx * dx)).sqrt();
        }
        r
    }
}

/// The arithmetic of a Biot-Savart sum: [`Precision::Double`] everywhere by default;
/// [`Precision::Single`] for the large sums of a free wake whose `wake_tolerance` allows it
/// (see [`super::treecode::add_lattice_velocity`]).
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
pub(super) const SINGLE_LANES: usize = 16;

/// Vectors r = P - node (m) and their lengths |r| for one block of grid nodes: per-task scratch.
pub(super) struct NodeVectors<R: Real> {
    x: CacheAligned<R>,
    y: CacheAligned<R>,
    z: CacheAligned<R>,
    length: CacheAligned<R>,
}

impl<R: Real> NodeVectors<R> {
    /// Scratch large enough for a block of any of `grids`.
    pub(super) fn for_grids(grids: &[VortexGrid]) -> Self {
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
pub(super) unsafe fn lane<T: Copy, const L: usize>(w: &[T], from: usize) -> [T; L] {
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
pub(super) fn edge_kernel<R: Real>(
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
/// With `MASKED`, only the slots of the lane inside `run` count (a run's partial end lanes).
///
/// # Safety
/// `at + offset + L` must not exceed the scratch, nor `k + L` `gamma` and `length2`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
unsafe fn accumulate_lane<R: Real, const L: usize, const MASKED: bool>(
    v: &NodeVectors<R>,
    at: usize,
    offset: usize,
    gamma: &[R],
    length2: &[R],
    k: usize,
    run: &std::ops::Range<usize>,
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
        let f = if !MASKED || run.contains(&(k + l)) {
            f
        } else {
            R::ZERO
        };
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
unsafe fn accumulate_slots<R: Real, const L: usize, const MASKED: bool>(
    v: &NodeVectors<R>,
    grid: &VortexGrid,
    at: usize,
    across: usize,
    k: usize,
    run: &std::ops::Range<usize>,
    rc2: R,
    acc: &mut [[R; L]; 3],
) {
    let [along_gamma, along_length2, across_gamma, across_length2] = R::edges(grid);
    // SAFETY: by the caller's contract.
    unsafe {
        accumulate_lane::<R, L, MASKED>(v, at, 1, along_gamma, along_length2, k, run, rc2, acc);
        let (g, s) = (across_gamma, across_length2);
        accumulate_lane::<R, L, MASKED>(v, at, across, g, s, k, run, rc2, acc);
    }
}

/// Consecutive edge slots `slots` of the grid numbered `grid` (in the slice of grids summed):
/// a part of a sheet summed directly (a whole grid, or a near field of the treecode). A run need
/// not start or end on a whole lane.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct SlotRun {
    pub(super) grid: usize,
    pub(super) slots: std::ops::Range<usize>,
}

/// One run per grid, over all its edge slots.
fn whole_grids(grids: &[VortexGrid]) -> Vec<SlotRun> {
    (grids.iter().enumerate())
        .map(|(grid, g)| SlotRun {
            grid,
            slots: 0..g.slots,
        })
        .collect()
}

/// Velocity at one point from the edges of `runs` of `grids`, in `R` with `L` lanes (the loop
/// the compiler vectorizes). Nodes are visited in blocks of [`BLOCK_EDGES`] slots from the
/// run's first whole lane: each node's vector is computed [`node_lead`] slots ahead of the edges
/// that use it, in the same pass. With `PARTIAL_LANES` the slots of a partial first or last lane
/// outside the run are masked; without, the runs must be whole lanes (whole grids).
#[inline(always)]
pub(super) fn grid_velocity_at_portable<R: Real, const L: usize, const PARTIAL_LANES: bool>(
    grids: &[VortexGrid],
    runs: &[SlotRun],
    p: [f64; 3],
    rc2: f64,
    v: &mut NodeVectors<R>,
) -> [f64; 3] {
    let (rc2, target) = (R::of(rc2), R::target(p));
    let mut acc = [[R::ZERO; L]; 3];
    let mut total = [[0.0f64; L]; 3];
    for run in runs {
        let grid = &grids[run.grid];
        let lead = node_lead(grid.cols);
        let slots = &run.slots;
        assert!(
            PARTIAL_LANES || (slots.start.is_multiple_of(L) && slots.end.is_multiple_of(L)),
            "a run of whole lanes"
        );
        let (mut first, end) = (slots.start / L * L, slots.end.div_ceil(L) * L);
        if PARTIAL_LANES && end - first + L < lead {
            let velocity = short_run_lanes::<R, L>(v, grid, first..end, slots, target, rc2);
            for d in 0..3 {
                for l in 0..L {
                    acc[d][l] += velocity[d][l];
                }
            }
            if R::FLUSH_EACH_BLOCK {
                carry_lanes(&mut acc, &mut total);
            }
            continue;
        }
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
                let partial = PARTIAL_LANES && (k < slots.start || k + L > slots.end);
                // SAFETY: k + lead + L <= first + lead + n, lead + at + L <= lead + n,
                // at + cols + L <= n + lead and k + L <= first + n (asserted).
                unsafe {
                    v.fill_lanes::<L>(grid, k + lead, lead + at, target);
                    let c = grid.cols;
                    if partial {
                        accumulate_slots::<R, L, true>(v, grid, at, c, k, slots, rc2, &mut acc);
                    } else {
                        accumulate_slots::<R, L, false>(v, grid, at, c, k, slots, rc2, &mut acc);
                    }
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

/// The lane sums (without 1 / (4 pi)) of the edge slots `lanes` (whole lanes) of `grid` within
/// `run`, for a run shorter than the grid's node lead: the vectors to the run's own nodes (one
/// lane further, for the last edge along the row) and to the nodes one row on, instead of every
/// node up to a row ahead (a short run of a wide sheet, as the treecode's near fields have).
#[inline(always)]
fn short_run_lanes<R: Real, const L: usize>(
    v: &mut NodeVectors<R>,
    grid: &VortexGrid,
    lanes: std::ops::Range<usize>,
    run: &std::ops::Range<usize>,
    target: R::Target,
    rc2: R,
) -> [[R; L]; 3] {
    let (first, n) = (lanes.start, lanes.len());
    // Scratch entries 0..across hold nodes first.., entries across.. the nodes a row on.
    let across = n + L;
    assert!(
        grid.holds(first + grid.cols + n, first + n)
            && grid.holds(first + across, first + n)
            && v.holds(across + n)
            && n.is_multiple_of(L),
        "short run within its arrays"
    );
    let mut acc = [[R::ZERO; L]; 3];
    // SAFETY: every node index is below first + max(across, cols + n), every scratch entry below
    // across + n, every slot below first + n (asserted).
    unsafe {
        for at in (0..across).step_by(L) {
            v.fill_lanes::<L>(grid, first + at, at, target);
        }
        for at in (0..n).step_by(L) {
            v.fill_lanes::<L>(grid, first + grid.cols + at, across + at, target);
        }
        for at in (0..n).step_by(L) {
            let k = first + at;
            if k < run.start || k + L > run.end {
                accumulate_slots::<R, L, true>(v, grid, at, across, k, run, rc2, &mut acc);
            } else {
                accumulate_slots::<R, L, false>(v, grid, at, across, k, run, rc2, &mut acc);
            }
        }
    }
    acc
}

/// Add the lane sums `acc` into `total` and clear them. For `f64` without per-block carries this
/// happens once, onto zeros, so the sum is exactly the lanes'.
#[inline(always)]
fn carry_lanes<R: Real, const L: usize>(acc: &mut [[R; L]; 3], total: &mut [[f64; L]; 3]) {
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
        unsafe fn $name<R: Real, const L: usize, const PARTIAL_LANES: bool>(
            v: &mut NodeVectors<R>,
            grids: &[VortexGrid],
            runs: &[SlotRun],
            p: [f64; 3],
            rc2: f64,
        ) -> [f64; 3] {
            grid_velocity_at_portable::<R, L, PARTIAL_LANES>(grids, runs, p, rc2, v)
        }
    };
}
grid_loop_for!(grid_velocity_at_avx2, "avx2,fma");
grid_loop_for!(grid_velocity_at_avx512, "avx512f,avx2,fma");

/// Velocity (m/s) at `p` (m) from the edges of `runs` of `grids`, with the squared core radius
/// `rc2` (m^2), on the widest instruction set (bit-identical on all): the treecode's near field.
/// The node vectors go to the scratch `v`.
pub(super) fn grid_runs_velocity_at<R: Real, const L: usize>(
    p: [f64; 3],
    grids: &[VortexGrid],
    runs: &[SlotRun],
    rc2: f64,
    v: &mut NodeVectors<R>,
) -> [f64; 3] {
    grid_velocity_at::<R, L, true>(grids, runs, p, rc2, v, Isa::detect())
}

/// Velocity at one point from `runs` of `grids`, on the instruction set `isa` (bit-identical on
/// all).
#[inline]
fn grid_velocity_at<R: Real, const L: usize, const PARTIAL_LANES: bool>(
    grids: &[VortexGrid],
    runs: &[SlotRun],
    p: [f64; 3],
    rc2: f64,
    v: &mut NodeVectors<R>,
    isa: Isa,
) -> [f64; 3] {
    match isa {
        Isa::Portable => grid_velocity_at_portable::<R, L, PARTIAL_LANES>(grids, runs, p, rc2, v),
        // SAFETY: `Isa::detect` returns Avx2 only when the CPU has AVX2 and FMA.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe {
            grid_velocity_at_avx2::<R, L, PARTIAL_LANES>(v, grids, runs, p, rc2)
        },
        // SAFETY: `Isa::detect` returns Avx512 only when the CPU has AVX-512F, AVX2 and FMA.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => unsafe {
            grid_velocity_at_avx512::<R, L, PARTIAL_LANES>(v, grids, runs, p, rc2)
        },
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
fn accumulate_grids<R: Real, const L: usize>(
    grids: &[VortexGrid],
    points: &[[f64; 3]],
    core_radius_m: f64,
    out: &mut [[f64; 3]],
    parallel: bool,
) {
    let (rc2, isa) = (core_radius_m * core_radius_m, Isa::detect());
    let runs = whole_grids(grids);
    accumulate(
        points,
        out,
        parallel,
        || NodeVectors::<R>::for_grids(grids),
        |scratch, p| grid_velocity_at::<R, L, false>(grids, &runs, p, rc2, scratch, isa),
    );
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn infinite_line_gives_two_dimensional_vortex() {
        // A long segment along y; at distance d the speed is Gamma / (2 pi d) away from the core.
        let mut s = SegmentSet::default();
        s.push([0.0, -1e6, 0.0], [0.0, 1e6, 0.0], 2.0);
        let mut out = [[0.0; 3]];
        add_induced_velocity(&s, &[[0.0, 0.0, 0.5]], 1e-6, &mut out);
        let expected = 2.0 / (2.0 * std::f64::consts::PI * 0.5);
        assert!(
            (out[0][0].abs() - expected).abs() < 1e-9 * expected,
            "{out:?}"
        );
        assert!(
            out[0][0] > 0.0,
            "y-directed vortex induces +x above it: {out:?}"
        );
    }

    #[test]
    fn core_regularizes_and_endpoints_give_zero() {
        let mut s = SegmentSet::default();
        s.push([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 1.0);
        s.push([1.0, 0.0, 0.0], [1.0, 0.0, 0.0], 1.0); // collapsed
        let pts = [[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [0.5, 0.0, 0.1]];
        let mut out = [[0.0; 3]; 3];
        add_segment_velocity(&s, &pts, 0.1, false, &mut out);
        assert_eq!(out[0], [0.0; 3]);
        assert_eq!(out[1], [0.0; 3]);
        assert!(out.iter().flatten().all(|v| v.is_finite()));
        // At d = r_c the regularized speed is half the singular one (along -y: x cross z).
        let singular =
            1.0 / (4.0 * std::f64::consts::PI * 0.1) * 2.0 * 0.5 / (0.25f64 + 0.01).sqrt();
        assert!((out[2][1] + 0.5 * singular).abs() < 1e-12, "{out:?}");
    }

    #[test]
    fn parallel_and_serial_agree_and_mirror_flips_sign() {
        let mut s = SegmentSet::default();
        for k in 0..7 {
            let t = k as f64;
            s.push([t, 0.3 * t, 0.1], [t + 1.0, 0.2, -0.1 * t], 0.5 + t);
        }
        let pts: Vec<[f64; 3]> = (0..33).map(|k| [0.1 * k as f64, 1.0, 0.2]).collect();
        let mut a = vec![[0.0; 3]; pts.len()];
        let mut b = vec![[0.0; 3]; pts.len()];
        add_induced_velocity(&s, &pts, 1e-3, &mut a);
        add_segment_velocity(&s, &pts, 1e-3, false, &mut b);
        assert_eq!(a, b);
        // A segment on the plane y = 0 and its image cancel.
        let mut m = SegmentSet::default();
        m.push([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 1.0);
        m.push_mirror_images();
        let mut out = [[0.0; 3]];
        add_induced_velocity(&m, &[[0.3, 0.7, 0.2]], 1e-3, &mut out);
        assert_eq!(out[0], [0.0; 3]);
    }

    /// The textbook form v = Gamma/(4 pi) (r1 x r2) r0.(r1/|r1| - r2/|r2|) / (|r1 x r2|^2 + r_c^2 |r0|^2),
    /// written out independently of the kernel.
    fn textbook_velocity(p: [f64; 3], a: [f64; 3], b: [f64; 3], rc2: f64) -> [f64; 3] {
        let r0 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let r1 = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
        let r2 = [p[0] - b[0], p[1] - b[1], p[2] - b[2]];
        let c = [
            r1[1] * r2[2] - r1[2] * r2[1],
            r1[2] * r2[0] - r1[0] * r2[2],
            r1[0] * r2[1] - r1[1] * r2[0],
        ];
        let dot = |u: [f64; 3], v: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
        let (l1, l2) = (dot(r1, r1).sqrt(), dot(r2, r2).sqrt());
        let along = dot(r0, r1) / l1 - dot(r0, r2) / l2;
        let f = along / (4.0 * std::f64::consts::PI * (dot(c, c) + rc2 * dot(r0, r0)));
        [c[0] * f, c[1] * f, c[2] * f]
    }

    fn scattered_segments(n: usize) -> SegmentSet {
        let mut s = SegmentSet::default();
        for k in 0..n {
            let t = k as f64;
            s.push(
                [(0.37 * t).sin(), 0.1 * t, (0.23 * t).cos()],
                [
                    (0.37 * t).sin() + 0.3,
                    0.1 * t + 0.2 * (0.5 * t).cos(),
                    (0.23 * t).cos() - 0.1,
                ],
                1.0 + 0.1 * (0.7 * t).sin(),
            );
        }
        s
    }

    #[test]
    fn one_division_form_equals_the_textbook_form() {
        let s = scattered_segments(29);
        let rc2 = 1e-3 * 1e-3;
        for q in 0..40 {
            let t = q as f64;
            let p = [0.5 * (0.3 * t).cos(), 0.07 * t, 0.4 * (0.2 * t).sin()];
            let mut expected = [0.0; 3];
            for k in 0..s.len() {
                let v = textbook_velocity(
                    p,
                    [s.ax[k], s.ay[k], s.az[k]],
                    [s.bx[k], s.by[k], s.bz[k]],
                    rc2,
                );
                for d in 0..3 {
                    expected[d] += s.gamma[k] * v[d];
                }
            }
            let got = velocity_at_portable(&s, p, rc2);
            assert_close(&[got], &[expected], 1e-12, &format!("point {q}"));
        }
    }

    #[test]
    fn every_instruction_set_gives_the_same_bits() {
        let s = scattered_segments(37);
        let p = [0.21, 0.9, -0.13];
        let portable = velocity_at(&s, p, 1e-4, Isa::Portable);
        let detected = velocity_at(&s, p, 1e-4, Isa::detect());
        assert_eq!(portable, detected, "detected {:?}", Isa::detect());
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            assert_eq!(portable, velocity_at(&s, p, 1e-4, Isa::Avx2));
        }
    }

    /// A wavy 5 x 11-ring sheet with varying circulations, one collapsed column edge and a
    /// uniform patch whose interior edges carry nothing.
    fn wavy_grid(root_continues: bool) -> VortexGrid {
        let (rows, spanwise) = (6, 11);
        let mut nodes: Vec<[f64; 3]> = (0..rows)
            .flat_map(|i| {
                (0..=spanwise).map(move |j| {
                    let (x, y) = (0.3 * i as f64, 0.2 * j as f64);
                    [x + 0.05 * y * y, y, 0.1 * (1.7 * x).sin() * (0.9 * y).cos()]
                })
            })
            .collect();
        nodes[2 * (spanwise + 1) + 4] = nodes[3 * (spanwise + 1) + 4];
        let gamma: Vec<f64> = (0..rows - 1)
            .flat_map(|i| {
                (0..spanwise).map(move |j| {
                    if j > 7 {
                        2.0
                    } else {
                        1.0 + 0.3 * ((i * 7 + j * 3) % 5) as f64
                    }
                })
            })
            .collect();
        VortexGrid::from_rings(&nodes, rows, spanwise, &gamma, root_continues)
    }

    fn grid_targets() -> Vec<[f64; 3]> {
        (0..45)
            .map(|q| {
                let t = q as f64;
                [
                    1.6 * (0.37 * t).sin().abs(),
                    0.05 * t - 0.2,
                    0.3 * (0.5 * t).cos(),
                ]
            })
            .collect()
    }

    #[test]
    fn grid_kernel_equals_the_segment_list_of_the_same_rings() {
        for root_continues in [false, true] {
            let grid = wavy_grid(root_continues);
            let grids = [grid.clone(), grid.mirror_image()];
            let mut list = grid.segments();
            list.push_mirror_images();
            assert!(
                list.len() < 2 * grid.segment_count(),
                "some edges carry nothing"
            );
            let points = grid_targets();
            let (mut a, mut b) = (vec![[0.0; 3]; points.len()], vec![[0.0; 3]; points.len()]);
            add_grid_induced_velocity(&grids, &points, 1e-3, &mut a);
            add_induced_velocity(&list, &points, 1e-3, &mut b);
            assert_close(&a, &b, 1e-13, &format!("root continues: {root_continues}"));
        }
    }

    #[test]
    fn runs_that_tile_the_grids_sum_to_the_whole() {
        // Runs that start and end inside lanes, in both precisions: each slot counts once.
        let grid = wavy_grid(true);
        let grids = [grid.clone(), grid.mirror_image()];
        let slots = grid.rows() * grid.cols();
        let cuts = [0, 5, 21, 22, 40, slots];
        let runs: Vec<SlotRun> = (0..2)
            .flat_map(|g| {
                cuts.windows(2).map(move |c| SlotRun {
                    grid: g,
                    slots: c[0]..c[1],
                })
            })
            .collect();
        let points = grid_targets();
        let mut whole = vec![[0.0; 3]; points.len()];
        add_grid_induced_velocity(&grids, &points, 1e-3, &mut whole);
        let by_runs = |single: bool| -> Vec<[f64; 3]> {
            points
                .iter()
                .map(|&p| {
                    (runs.iter()).fold([0.0; 3], |sum, run| {
                        let run = std::slice::from_ref(run);
                        let v = if single {
                            let mut scratch = NodeVectors::<f32>::for_grids(&grids);
                            let sum = grid_runs_velocity_at::<f32, SINGLE_LANES>;
                            sum(p, &grids, run, 1e-6, &mut scratch)
                        } else {
                            let mut scratch = NodeVectors::<f64>::for_grids(&grids);
                            grid_runs_velocity_at::<f64, LANES>(p, &grids, run, 1e-6, &mut scratch)
                        };
                        std::array::from_fn(|d| sum[d] + v[d])
                    })
                })
                .collect()
        };
        assert_close(&by_runs(false), &whole, 1e-13, "double precision");
        assert_close(&by_runs(true), &whole, 1e-5, "single precision");
    }

    /// The grid loop in `R` with `L` lanes on `isa`, point by point.
    fn grid_velocities_on<R: Real, const L: usize>(
        grids: &[VortexGrid],
        points: &[[f64; 3]],
        isa: Isa,
    ) -> Vec<[f64; 3]> {
        let mut scratch = NodeVectors::<R>::for_grids(grids);
        let runs = whole_grids(grids);
        points
            .iter()
            .map(|&p| grid_velocity_at::<R, L, false>(grids, &runs, p, 1e-4, &mut scratch, isa))
            .collect()
    }

    fn assert_same_bits_on_every_instruction_set<R: Real, const L: usize>(
        grids: &[VortexGrid],
        points: &[[f64; 3]],
    ) {
        let portable = grid_velocities_on::<R, L>(grids, points, Isa::Portable);
        let detected = grid_velocities_on::<R, L>(grids, points, Isa::detect());
        assert_eq!(portable, detected, "detected {:?}", Isa::detect());
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            assert_eq!(
                portable,
                grid_velocities_on::<R, L>(grids, points, Isa::Avx2)
            );
        }
    }

    #[test]
    fn grid_kernel_on_every_instruction_set_and_split_gives_the_same_bits() {
        let grids = [wavy_grid(false), wavy_grid(true).mirror_image()];
        let points = grid_targets();
        assert_same_bits_on_every_instruction_set::<f64, LANES>(&grids, &points);
        assert_same_bits_on_every_instruction_set::<f32, SINGLE_LANES>(&grids, &points);
        for precision in [Precision::Double, Precision::Single] {
            let (mut parallel, mut serial) =
                (vec![[0.0; 3]; points.len()], vec![[0.0; 3]; points.len()]);
            add_grid_induced_velocity_in(precision, &grids, &points, 1e-2, &mut parallel);
            accumulate_grids::<f64, LANES>(&grids, &points, 1e-2, &mut serial, false);
            if precision == Precision::Single {
                serial.iter_mut().for_each(|v| *v = [0.0; 3]);
                accumulate_grids::<f32, SINGLE_LANES>(&grids, &points, 1e-2, &mut serial, false);
            }
            assert_eq!(parallel, serial, "{precision:?}");
            assert!(parallel.iter().flatten().all(|v| v.is_finite()));
        }
    }

    /// A rolled, wavy wake of `rows` x 16 rings whose first row starts `x0` m downstream of the
    /// origin, with nodes of a displaced copy as targets.
    fn far_wake(rows: usize, x0: f64) -> (VortexGrid, Vec<[f64; 3]>) {
        let spanwise = 16;
        let node = |i: usize, j: usize, lift: f64| {
            let (x, y) = (x0 + 0.25 * i as f64, 0.25 * j as f64);
            let roll = 0.2 * (y / 4.0).powi(4);
            [x, y - roll, lift + 0.05 * (0.7 * x).sin() + roll]
        };
        let nodes: Vec<[f64; 3]> = (0..rows)
            .flat_map(|i| (0..=spanwise).map(move |j| node(i, j, 0.0)))
            .collect();
        let gamma: Vec<f64> = (0..rows - 1)
            .flat_map(|i| {
                (0..spanwise).map(move |j| {
                    let eta = (j as f64 + 0.5) / spanwise as f64;
                    (1.0 - eta * eta).sqrt() * (1.0 + 0.2 * (0.3 * i as f64).sin())
                })
            })
            .collect();
        let grid = VortexGrid::from_rings(&nodes, rows, spanwise, &gamma, true);
        let points = (0..rows)
            .step_by(3)
            .flat_map(|i| (0..=spanwise).step_by(2).map(move |j| node(i, j, 0.02)))
            .collect();
        (grid, points)
    }

    #[test]
    fn single_precision_is_within_its_tolerance_of_double() {
        // Near the origin and 250 m downstream (a 2000-step wake): the node vectors are formed
        // in f64, so the distance from the origin costs nothing.
        for (rows, x0) in [(6, 0.0), (200, 0.0), (200, 250.0)] {
            let (grid, points) = far_wake(rows, x0);
            let grids = [grid.mirror_image(), grid];
            let (mut single, mut double) =
                (vec![[0.0; 3]; points.len()], vec![[0.0; 3]; points.len()]);
            add_grid_induced_velocity_in(Precision::Single, &grids, &points, 0.03, &mut single);
            add_grid_induced_velocity(&grids, &points, 0.03, &mut double);
            let largest = double.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            let error = single
                .iter()
                .flatten()
                .zip(double.iter().flatten())
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(
                error <= 0.1 * SINGLE_PRECISION_TOLERANCE * largest,
                "{rows} rows at x0 = {x0} m: error {error:e} of largest {largest:e}"
            );
        }
    }

    #[test]
    fn single_precision_keeps_a_far_segment_without_cancellation() {
        // A segment 0.1 m long seen from 10 to 1000 lengths off its end and off its side. The
        // cross product of the two nearly parallel node vectors keeps a relative error of
        // f32::EPSILON times distance / length (harmless: the absolute error falls as 1 /
        // distance); the projection |r1| |r2| - r1 . r2 on its own would lose f32::EPSILON times
        // (distance / length)^2, everything beyond ~300 lengths.
        let (a, b) = ([0.0, 0.0, 0.0], [0.0, 0.1, 0.0]);
        let rc2 = 1e-6;
        for distance in [1.0, 10.0, 100.0] {
            for p in [
                [0.3 * distance, distance, 0.5 * distance],
                [0.02, 0.05, distance],
            ] {
                let r1: [f64; 3] = std::array::from_fn(|d| p[d] - a[d]);
                let r2: [f64; 3] = std::array::from_fn(|d| p[d] - b[d]);
                let length = |r: [f64; 3]| (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
                let (c, f) = edge_kernel(r1, length(r1), r2, length(r2), 0.01, 1.0, rc2);
                let exact: [f64; 3] = std::array::from_fn(|d| c[d] * f);
                let single = |r: [f64; 3]| r.map(|x| x as f32);
                let (c, f) = edge_kernel(
                    single(r1),
                    length(r1) as f32,
                    single(r2),
                    length(r2) as f32,
                    0.01,
                    1.0,
                    rc2 as f32,
                );
                let size = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let bound = 8.0 * f64::from(f32::EPSILON) * length(p) / 0.1;
                for d in 0..3 {
                    let got = f64::from(c[d] * f);
                    assert!(
                        (got - exact[d]).abs() <= bound * size,
                        "at {p:?}, component {d}: {got:e} against {:e}",
                        exact[d]
                    );
                }
            }
        }
    }

    #[test]
    fn grid_arrays_start_on_cache_lines_through_clones_and_mirrors() {
        use crate::vlm::aligned::CACHE_LINE;
        let grid = wavy_grid(false);
        for g in [grid.clone(), grid.mirror_image(), grid] {
            let starts = [&g.x, &g.y, &g.z, &g.along_gamma, &g.across_length2]
                .map(|w| w.as_ptr() as usize)
                .into_iter()
                .chain(g.single.iter().map(|w| w.as_ptr() as usize))
                .chain(g.single_nodes.iter().map(|w| w.low.as_ptr() as usize));
            for start in starts {
                assert_eq!(start % CACHE_LINE, 0, "array at {start:#x}");
            }
        }
    }

    #[test]
    fn grid_of_one_node_row_and_tall_grid_blocks() {
        // A wake with no rings yet (one node row) induces nothing; a grid taller than one block
        // (narrow rows) matches its segment list.
        let row = VortexGrid::from_rings(&[[0.0; 3], [0.0, 1.0, 0.0]], 1, 1, &[], false);
        let mut out = [[0.0; 3]];
        add_grid_induced_velocity(&[row], &[[0.5, 0.5, 0.5]], 1e-3, &mut out);
        assert_eq!(out, [[0.0; 3]]);
        let rows = 3 * BLOCK_EDGES / 2 + 5;
        let nodes: Vec<[f64; 3]> = (0..rows)
            .flat_map(|i| (0..2).map(move |j| [0.1 * i as f64, j as f64, 0.01 * (i * i) as f64]))
            .collect();
        let gamma: Vec<f64> = (0..rows - 1).map(|i| (0.01 * i as f64).cos()).collect();
        let tall = VortexGrid::from_rings(&nodes, rows, 1, &gamma, false);
        let p = [[3.0, 0.4, 0.2]];
        let (mut a, mut b) = ([[0.0; 3]], [[0.0; 3]]);
        add_grid_induced_velocity(std::slice::from_ref(&tall), &p, 1e-3, &mut a);
        add_induced_velocity(&tall.segments(), &p, 1e-3, &mut b);
        assert_close(&a, &b, 1e-13, "tall grid");
    }

    /// Every component of `got` within `relative` times the largest component of `expected`.
    fn assert_close(got: &[[f64; 3]], expected: &[[f64; 3]], relative: f64, what: &str) {
        let scale = expected
            .iter()
            .flatten()
            .map(|v| v.abs())
            .fold(0.0, f64::max);
        for (q, (u, w)) in got.iter().zip(expected).enumerate() {
            for d in 0..3 {
                assert!(
                    (u[d] - w[d]).abs() <= relative * scale,
                    "{what}, point {q}: {u:?} vs {w:?}"
                );
            }
        }
    }

    #[test]
    fn collapsed_segment_far_away_contributes_exactly_zero() {
        let mut s = SegmentSet::default();
        s.push([1.0, 2.0, 3.0], [1.0, 2.0, 3.0], 5.0);
        // At the first point |r1| |r2| - r1 . r2 rounds to about 4e3, which over TINY overflows.
        let pts = [
            [0.5426723331180123, -12277.352146640354, -2245303.449924603],
            [1.5, 2.5, 3.5],
        ];
        let mut out = [[0.0; 3]; 2];
        add_induced_velocity(&s, &pts, 1e-2, &mut out);
        assert_eq!(out, [[0.0; 3]; 2]);
    }
}
