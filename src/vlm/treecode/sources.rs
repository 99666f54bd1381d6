//! The source tree: each lattice's edge slots halved into patches, the patches' segments and slot runs.

use super::boxes::{bounds, Boxes, Node};
use super::{norm, segment_ends, sub};
use crate::vlm::kernel::{SegmentSet, SlotRun, VortexGrid};

/// Most edge slots in a leaf patch of the source tree (a slot holds up to two segments), unless
/// the patch is one row narrower than two [`COLUMN_BAND`]s.
pub(super) const LEAF_SLOTS: usize = 32;
/// Columns of a patch are split at multiples of this many. The near field's kernel puts targets,
/// not slots, in its lanes, so a run needs no alignment; a narrow band lets the strip behind a
/// wing of few columns (9 and 17 node columns on the peer cases' semispans) halve across the span
/// into boxes about as wide as long. Bands of 8 (the lanes of the former slot-lane near field)
/// kept them full-width: the AR 8 case's last wake summed in 4.1-5.3 ms, against 3.3-3.4 ms with
/// bands of 2 and 3.5-3.6 ms with 4 (errors at 1e-4: 7.7e-5 and 8.3e-5).
const COLUMN_BAND: usize = 2;

/// The tree of the source segments: each grid split into patches of its edge slots (rows x
/// columns, halved along the longer side), the grids joined above them. The structure of the
/// sheets gives compact boxes without sorting: building it is one pass over the segments, in
/// preorder. Each leaf keeps its patch as runs of consecutive slots, for the near-field kernel's
/// direct sums.
pub(super) struct SourceTree {
    pub(super) boxes: Boxes,
    /// The segments in tree order: box `s` holds `segments[begin..end]` (for the moments).
    pub(super) segments: SegmentSet,
    /// The slot runs of the leaves, in tree order.
    pub(super) runs: Vec<SlotRun>,
    /// Box `s` holds `runs[node_runs[s]]`.
    pub(super) node_runs: Vec<std::ops::Range<usize>>,
}

impl SourceTree {
    pub(super) fn of_grids(grids: &[VortexGrid]) -> Self {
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

    /// The tree of the mirror images (in the plane y = 0, [`VortexGrid::mirror_image`]) of the
    /// grids this tree was built of: the same boxes reflected, over the reflected segments. It
    /// is the tree [`SourceTree::of_grids`] builds of the images (their patches halve alike,
    /// and their bounds are the reflected bounds), at the cost of a copy.
    pub(super) fn mirror_image(&self) -> Self {
        let nodes = self.boxes.nodes.iter().map(Node::mirror_image).collect();
        SourceTree {
            boxes: Boxes::of(nodes),
            segments: self.segments.mirror_image(),
            runs: self.runs.clone(),
            node_runs: self.node_runs.clone(),
        }
    }

    /// The slot runs of box `node` (its leaves' runs, in tree order).
    #[inline]
    pub(super) fn runs_of(&self, node: usize) -> &[SlotRun] {
        &self.runs[self.node_runs[node].clone()]
    }
}

/// A source tree under construction: boxes are pushed in preorder, with their segments and slot
/// runs in tree order.
struct SourceBuilder<'a> {
    pub(super) grids: &'a [VortexGrid],
    pub(super) nodes: Vec<Node>,
    pub(super) node_runs: Vec<std::ops::Range<usize>>,
    pub(super) segments: SegmentSet,
    pub(super) runs: Vec<SlotRun>,
}

impl SourceBuilder<'_> {
    /// The subtree of the grids numbered `range` (not empty), balanced over their count.
    pub(super) fn grids(&mut self, range: std::ops::Range<usize>) {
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
    pub(super) fn patch(&mut self, patch: Patch) {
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
    pub(super) fn parent(&mut self, first: impl FnOnce(&mut Self), second: impl FnOnce(&mut Self)) {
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

/// A rectangle of the edge slots of grid number `grid`. Its columns start on a multiple of
/// [`COLUMN_BAND`] and are split only there (full-width rows are one run).
#[derive(Clone)]
struct Patch {
    pub(super) grid: usize,
    pub(super) rows: std::ops::Range<usize>,
    pub(super) cols: std::ops::Range<usize>,
}

impl Patch {
    /// Whether the columns can be halved at a band, leaving at least a band on each side.
    fn splits_columns(&self) -> bool {
        self.cols.len() >= 2 * COLUMN_BAND
    }

    /// The patch's slots as runs: one for full-width rows, else one per row.
    pub(super) fn runs(&self, grid: &VortexGrid) -> impl Iterator<Item = SlotRun> + '_ {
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
    pub(super) fn halves(&self, grid: &VortexGrid) -> (Patch, Patch) {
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
            // Whole bands on the first side, at least one band on the second.
            let band_col = cols.start + cols.len() / 2 / COLUMN_BAND * COLUMN_BAND;
            (
                part(rows.clone(), cols.start..band_col),
                part(rows, band_col..cols.end),
            )
        }
    }
}
