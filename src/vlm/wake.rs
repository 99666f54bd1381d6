//! The free lattice: vortex rings shed from a surface's trailing edge.
//!
//! Row 0 of a wake sheet lies on the trailing edge (it moves with the wing); row k+1 is the row
//! shed k+1 steps ago. Shedding inserts a new trailing-edge row in front and gives the new ring
//! row the trailing-edge circulation of the last solution, which carries the Kutta condition: the
//! pressure jump at the trailing edge vanishes because the vorticity there leaves with the flow.

use super::kernel::VortexGrid;
use serde::{Deserialize, Serialize};

/// The wake of one surface: a grid of nodes with a circulation per ring.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WakeSheet {
    /// Rings across the span (the surface's spanwise panel count).
    pub spanwise: usize,
    /// Nodes (m, inertial), row-major, `rows() x (spanwise + 1)`; row 0 on the trailing edge.
    pub nodes: Vec<[f64; 3]>,
    /// Ring circulations (m^2/s), row-major, `ring_rows() x spanwise`; row 0 newest.
    pub gamma: Vec<f64>,
    /// Whether the sheet continues into its mirror image at the root (symmetry plane).
    pub root_on_symmetry_plane: bool,
}

impl WakeSheet {
    /// A wake with no rings yet: one row of nodes on the trailing edge.
    pub fn at_trailing_edge(trailing_edge: &[[f64; 3]], root_on_symmetry_plane: bool) -> Self {
        WakeSheet {
            spanwise: trailing_edge.len() - 1,
            nodes: trailing_edge.to_vec(),
            gamma: Vec::new(),
            root_on_symmetry_plane,
        }
    }

    /// Node rows.
    pub fn rows(&self) -> usize {
        self.nodes.len() / (self.spanwise + 1)
    }

    /// Ring rows.
    pub fn ring_rows(&self) -> usize {
        self.rows() - 1
    }

    /// Circulation of ring j of the newest row, 0 while the wake has no rings.
    pub fn newest_gamma(&self, j: usize) -> f64 {
        if self.gamma.is_empty() {
            0.0
        } else {
            self.gamma[j]
        }
    }

    /// Insert a new trailing-edge row of nodes in front; the ring row between it and the former
    /// row 0 (already convected away) gets the circulations `shed_gamma`.
    pub fn shed_wake_row(&mut self, trailing_edge: &[[f64; 3]], shed_gamma: &[f64]) {
        debug_assert_eq!(trailing_edge.len(), self.spanwise + 1);
        debug_assert_eq!(shed_gamma.len(), self.spanwise);
        self.nodes.splice(0..0, trailing_edge.iter().copied());
        self.gamma.splice(0..0, shed_gamma.iter().copied());
    }

    /// Drop the oldest ring rows beyond `max_ring_rows` (far-wake truncation).
    pub fn truncate(&mut self, max_ring_rows: usize) {
        if self.ring_rows() > max_ring_rows {
            self.nodes
                .truncate((max_ring_rows + 1) * (self.spanwise + 1));
            self.gamma.truncate(max_ring_rows * self.spanwise);
        }
    }

    /// This sheet's vortex rings as a grid of segments with net circulations.
    pub fn grid(&self) -> VortexGrid {
        self.rows_grid(0, self.ring_rows())
    }

    /// The sheet split after its `near_rings` newest ring rows, first part: the grid of those
    /// rows, next to the trailing edge (the whole sheet when it has no more, or `near_rings` is
    /// 0). With [`WakeSheet::far_grid`] it is [`WakeSheet::grid`]: the edge on the node row they
    /// share carries its two rings' circulations, one in each grid.
    pub fn near_grid(&self, near_rings: usize) -> VortexGrid {
        match self.split_row(near_rings) {
            Some(split) => self.rows_grid(0, split),
            None => self.grid(),
        }
    }

    /// The second part of the split of [`WakeSheet::near_grid`]: the older rows, `None` when
    /// there are none.
    pub fn far_grid(&self, near_rings: usize) -> Option<VortexGrid> {
        let split = self.split_row(near_rings)?;
        Some(self.rows_grid(split, self.ring_rows()))
    }

    /// The ring row where the sheet splits after `near_rings` rows, if it does.
    fn split_row(&self, near_rings: usize) -> Option<usize> {
        (near_rings > 0 && near_rings < self.ring_rows()).then_some(near_rings)
    }

    /// The grid of ring rows `first..end` (node rows `first..=end`).
    fn rows_grid(&self, first: usize, end: usize) -> VortexGrid {
        let cols = self.spanwise + 1;
        VortexGrid::from_rings(
            &self.nodes[first * cols..(end + 1) * cols],
            end - first + 1,
            self.spanwise,
            &self.gamma[first * self.spanwise..end * self.spanwise],
            self.root_on_symmetry_plane,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vlm::kernel::add_grid_induced_velocity;

    #[test]
    fn uniform_rings_leave_only_the_outline() {
        // 2 x 2 rings of equal circulation: interior segments cancel, 8 outline segments remain.
        let nodes: Vec<[f64; 3]> = (0..3)
            .flat_map(|i| (0..3).map(move |j| [i as f64, j as f64, 0.0]))
            .collect();
        let sheet = |root_on_symmetry_plane| WakeSheet {
            spanwise: 2,
            nodes: nodes.clone(),
            gamma: vec![1.0; 4],
            root_on_symmetry_plane,
        };
        assert_eq!(sheet(false).grid().segments().len(), 8);
        assert_eq!(
            sheet(true).grid().segments().len(),
            6,
            "root side continues into the mirror image"
        );
    }

    #[test]
    fn near_and_far_grids_induce_what_the_whole_grid_induces() {
        let nodes: Vec<[f64; 3]> = (0..6)
            .flat_map(|i| (0..4).map(move |j| [i as f64, j as f64, 0.1 * (i * j) as f64]))
            .collect();
        let sheet = WakeSheet {
            spanwise: 3,
            nodes,
            gamma: (0..15).map(|k| 1.0 + 0.3 * k as f64).collect(),
            root_on_symmetry_plane: true,
        };
        let targets = [[2.5, 1.3, 0.4], [0.2, -0.7, 0.1], [4.8, 2.9, -0.3]];
        let induced = |grids: &[VortexGrid]| {
            let mut v = vec![[0.0; 3]; targets.len()];
            add_grid_induced_velocity(grids, &targets, 0.01, &mut v);
            v
        };
        let whole = induced(&[sheet.grid()]);
        let (near, far) = (sheet.near_grid(2), sheet.far_grid(2));
        assert_eq!(
            (near.rows(), far.as_ref().map(VortexGrid::rows)),
            (3, Some(4))
        );
        let split = induced(&[near, far.expect("older rows")]);
        for (a, b) in whole.iter().zip(&split) {
            for d in 0..3 {
                assert!((a[d] - b[d]).abs() < 1e-14, "{a:?} vs {b:?}");
            }
        }
        assert_eq!(
            (sheet.near_grid(5), sheet.far_grid(5)),
            (sheet.grid(), None)
        );
    }

    #[test]
    fn shedding_and_truncation_keep_the_grid_consistent() {
        let te = [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let mut w = WakeSheet::at_trailing_edge(&te, false);
        for k in 0..4 {
            for n in &mut w.nodes {
                n[0] += 1.0;
            }
            w.shed_wake_row(&te, &[k as f64]);
        }
        assert_eq!(w.ring_rows(), 4);
        assert_eq!(w.newest_gamma(0), 3.0);
        w.truncate(2);
        assert_eq!((w.rows(), w.gamma.clone()), (3, vec![3.0, 2.0]));
    }
}
