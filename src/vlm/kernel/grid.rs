//! A lattice of vortex rings stored by its nodes ([`VortexGrid`]), as the grid loop reads it.

use crate::vlm::aligned::CacheAligned;

use super::grid_sum::SINGLE_LANES;
use super::SegmentSet;

/// Edge slots evaluated per block: the node vectors of a block stay in L1 cache. A multiple of
/// [`GRID_PAD`].
pub(super) const BLOCK_EDGES: usize = 512;
/// Grids pad their edge slots and node lead to whole lanes of the widest loop (single
/// precision).
pub(super) const GRID_PAD: usize = SINGLE_LANES;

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
    pub(super) rows: usize,
    pub(super) cols: usize,
    /// Edge slots: rows x cols rounded up to whole lanes.
    pub(super) slots: usize,
    /// Node coordinates (m), row-major, padded to `slots + node_lead(cols)` entries.
    pub(super) x: CacheAligned<f64>,
    pub(super) y: CacheAligned<f64>,
    pub(super) z: CacheAligned<f64>,
    /// Net circulation (m^2/s) of the edge k -> k + 1 per slot, zero where there is none.
    pub(super) along_gamma: CacheAligned<f64>,
    /// Squared length (m^2) of the edge k -> k + 1, zero where it carries nothing.
    pub(super) along_length2: CacheAligned<f64>,
    /// Net circulation (m^2/s) of the edge k -> k + cols per slot, zero where there is none.
    pub(super) across_gamma: CacheAligned<f64>,
    /// Squared length (m^2) of the edge k -> k + cols, zero where it carries nothing.
    pub(super) across_length2: CacheAligned<f64>,
    /// The four edge arrays above rounded to `f32`, for [`super::Precision::Single`].
    pub(super) single: [CacheAligned<f32>; 4],
    /// The node coordinates x, y, z split for [`super::Precision::Single`]: each as the pair (high,
    /// low) of `f32` arrays whose sum holds the `f64` coordinate to about 1e-14 relative.
    pub(super) single_nodes: [SplitCoordinates; 3],
}

/// One coordinate of every node as high and low `f32` parts: x = high + low to 48 bits.
#[derive(Debug, Clone, Default, PartialEq)]
pub(super) struct SplitCoordinates {
    pub(super) high: CacheAligned<f32>,
    pub(super) low: CacheAligned<f32>,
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
#[inline]
pub(super) fn split_f32(x: f64) -> (f32, f32) {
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
    #[inline]
    pub(super) fn double_edges(&self) -> [&[f64]; 4] {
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
        Self::segment_count_of(self.rows, self.cols)
    }

    /// Edges of a grid of `rows x cols` nodes (both at least 1).
    pub fn segment_count_of(rows: usize, cols: usize) -> usize {
        rows * (cols - 1) + (rows - 1) * cols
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
    #[inline]
    pub(super) fn holds(&self, nodes: usize, slots: usize) -> bool {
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
    pub(in crate::vlm) fn node(&self, i: usize, j: usize) -> [f64; 3] {
        let k = i * self.cols + j;
        [self.x[k], self.y[k], self.z[k]]
    }

    /// Append to `set` the edges of the slots (i, j) with i in `rows` and j in `cols` that carry
    /// circulation, slot by slot (the edge along the row, then the edge across rows): a patch of
    /// the sheet. Patches that tile `0..rows() x 0..cols()` hold every edge once.
    pub(in crate::vlm) fn append_patch_segments(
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
#[inline]
pub(super) fn node_lead(cols: usize) -> usize {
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
