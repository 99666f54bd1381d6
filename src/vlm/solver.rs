//! Steady and unsteady solutions of the vortex lattice ([`UnsteadySolver`]).
//!
//! One time step (`advance`), following the paper: every wake node is displaced by its local
//! velocity times the step (eq. 2; or by the free stream for a prescribed wake), the wing is
//! placed at the end-of-step motion, a new row of wake rings is shed from the trailing edge with
//! the last trailing-edge circulations, and the bound circulations follow from the no-penetration
//! condition at the control points (eq. 1),
//!
//! ```text
//! sum_j A_ij G_j = -(U + V_wake - V_wing)_i . n_i
//! ```
//!
//! The influence matrix A is factored once for a rigid lattice (it is constant in the moving
//! frame) and refactored whenever a modal deformation changes the shape.

use super::config::{UvlmConfig, WakeModel};
use super::geometry::vec3::{add, dot, is_finite, mean4, norm, scale, sub};
use super::geometry::{ring_area_normal, BodyLattice};
use super::gust::GustField;
use super::kernel::{
    add_grid_induced_velocity, add_grid_induced_velocity_in, unit_segment_velocity, VortexGrid,
};
use super::kinematics::ShapeBasis;
use super::linalg::DenseLu;
use super::loads::{compute_loads, leg_relative_velocity, Loads, PlacedView, NEAR_WAKE_RINGS};
use super::shedding::shed_line_distance;
use super::step_fields::{CachedFields, StepFields, WakeFields};
use super::treecode::{
    add_fields_velocity, add_sources_velocity, bounds, tree_parameters_by_size, Sources,
};
use super::wake::WakeSheet;
use super::VlmError;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Rows of a steady wake at characteristic-length spacing before its far closing row.
const STEADY_NEAR_ROWS: usize = 60;
/// Length of the steady wake's closing row, in reference spans plus chords.
const STEADY_FAR_LENGTH: f64 = 50.0;
/// Iterations of the steady free-wake relaxation.
const RELAXATION_ITERATIONS: usize = 30;
/// Shortest free-stream travel over one step, in panel lengths: a shorter step would shed wake
/// rings too thin to carry a circulation meaningfully (and the shed line's offset is resolved
/// only to round-off relative to the panel).
const MIN_TRAVEL_PER_PANEL: f64 = 1e-6;
/// Longest free-stream travel over one step, in panel lengths: beyond it the shed ring and the
/// last bound ring (which the shed line closes) would reach arithmetic far from the wing.
const MAX_TRAVEL_PER_PANEL: f64 = 1e6;
/// Relaxation stops when no node moves more than this fraction of the characteristic length.
const RELAXATION_TOLERANCE: f64 = 1e-5;

/// A node grid with a circulation per ring, for drawing (VTK) or inspection.
#[derive(Debug, Clone, PartialEq)]
pub struct LatticeGrid {
    /// Surface name.
    pub surface: String,
    /// Node rows (chordwise for the wing, rows of shed nodes for the wake, row 0 at the LE / TE).
    pub rows: usize,
    /// Nodes per row (spanwise).
    pub cols: usize,
    /// Node positions (m, inertial), row-major `rows x cols`.
    pub nodes: Vec<[f64; 3]>,
    /// Ring circulations (m^2/s), row-major `(rows - 1) x (cols - 1)`.
    pub gamma: Vec<f64>,
    /// Pressure jump per ring (Pa, along the ring normal); empty for a wake.
    pub pressure_jump_pa: Vec<f64>,
}

/// The lattice placed at a motion: nodes, their velocities, ring centres, normals and areas.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct Placed {
    pub(super) nodes: Vec<[f64; 3]>,
    /// The nodes of the vortex rings: `nodes` with each surface's last row moved to the newest
    /// shed vortex line ([`super::shedding`]), which depends on the step.
    pub(super) vortex_nodes: Vec<[f64; 3]>,
    pub(super) node_velocity: Vec<[f64; 3]>,
    pub(super) control_points: Vec<[f64; 3]>,
    pub(super) normals: Vec<[f64; 3]>,
    pub(super) areas: Vec<f64>,
}

impl Placed {
    pub(super) fn view(&self) -> PlacedView<'_> {
        PlacedView {
            nodes: &self.nodes,
            node_velocity: &self.node_velocity,
            control_points: &self.control_points,
            normals: &self.normals,
            areas: &self.areas,
        }
    }
}

/// The wake of every surface convected over one step, ready for the solve part of that step.
///
/// Made by [`UnsteadySolver::convect_wake`]; a corrector iteration that rolls the solver back to
/// the start of the step can reuse it with [`UnsteadySolver::advance_convected`] and pay only for
/// the circulation solve and the loads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConvectedWake {
    from_time_s: f64,
    dt_s: f64,
    wakes: Vec<WakeSheet>,
}

/// The bound circulation one step back, kept for the second-order dGamma/dt.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct EarlierCirculation {
    gamma: Vec<f64>,
    /// Length of the step that followed it (s).
    dt_s: f64,
}

/// How the last [`UnsteadySolver::start_from_steady`] relaxed its free wake.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SteadyStart {
    /// Relaxation sweeps run (at most 30; none for a prescribed wake).
    pub sweeps: usize,
    /// Largest wake node displacement of the last sweep (m).
    pub last_move_m: f64,
    /// The displacement under which the relaxation counts as settled (m): 1e-5 of the panel
    /// length.
    pub tolerance_m: f64,
}

impl SteadyStart {
    /// Whether the last sweep moved no node more than the tolerance: the wake settled. When it
    /// did not, the run starts from the last sweep's wake, and what follows depends on it.
    pub fn settled(&self) -> bool {
        self.last_move_m < self.tolerance_m
    }

    /// One line telling the user that the wake did not settle and what that means, or `None`
    /// when it settled. The CLI prints it on stderr, UvlmAero.fmu logs it with fmi2Warning.
    pub fn unsettled_warning(&self) -> Option<String> {
        (!self.settled()).then(|| {
            format!(
                "the steady start's free wake did not settle: its last of {} relaxation sweeps \
                 still moved a node {:.3e} m (tolerance {:.1e} m); the run starts from that wake, \
                 so its history depends on it at about a percent (docs/analyses.md)",
                self.sweeps, self.last_move_m, self.tolerance_m
            )
        })
    }
}

/// The unsteady vortex-lattice solver. A clone is its complete state: lattice, wake geometry and
/// circulations, the two previous bound circulations (for dGamma/dt), the factored influence
/// matrix and the time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnsteadySolver {
    config: UvlmConfig,
    basis: ShapeBasis,
    body: BodyLattice,
    placed: Placed,
    influence: DenseLu,
    influence_q: Vec<f64>,
    /// The step's free-stream travel U dt (m) whose shed vortex line `influence` was built with;
    /// `None` for the rings' own trailing row (the steady lattice).
    influence_travel_m: Option<f64>,
    gamma: Vec<f64>,
    /// The circulation before `gamma`, when it lies on the same smooth history (not the state at
    /// rest before an impulsive start).
    earlier_gamma: Option<EarlierCirculation>,
    /// `gamma` is the state at rest before an impulsive start: no derivative may reach across it.
    at_rest: bool,
    pressure_jump: Vec<f64>,
    wakes: Vec<WakeSheet>,
    q: Vec<f64>,
    qdot: Vec<f64>,
    time_s: f64,
    loads: Loads,
    /// The gust the wing flies through ([`UnsteadySolver::set_gust`]); `None` is still air.
    gust: Option<GustField>,
    /// How the last steady start relaxed its wake; `None` before any.
    #[serde(default)]
    steady_start: Option<SteadyStart>,
    /// The treecode fields of the lattice, when the next convection sums them by the treecode.
    #[serde(skip)]
    fields: CachedFields,
}

impl UnsteadySolver {
    /// Build the lattice at q = 0 with no circulation and an empty wake (an impulsive start
    /// follows at the first [`UnsteadySolver::advance`]).
    pub fn new(config: &UvlmConfig, basis: ShapeBasis) -> Result<Self, VlmError> {
        config.validate()?;
        basis.validate()?;
        if basis.is_empty() {
            return Err(VlmError::InvalidConfig(
                "the shape basis has no coordinates".into(),
            ));
        }
        let body = BodyLattice::build(config)?;
        let n_q = basis.len();
        let zeros = vec![0.0; n_q];
        let placed = place(config, &basis, &body, &zeros, &zeros, None)?;
        let influence = factor_influence(config, &body, &placed)?;
        let wakes = body
            .surfaces
            .iter()
            .map(|l| {
                WakeSheet::at_trailing_edge(
                    &trailing_edge(&placed.vortex_nodes, l),
                    l.root_on_symmetry_plane,
                )
            })
            .collect();
        let n = body.ring_count();
        let mut solver = UnsteadySolver {
            config: config.clone(),
            basis,
            body,
            placed,
            influence,
            influence_q: zeros.clone(),
            influence_travel_m: None,
            gamma: vec![0.0; n],
            earlier_gamma: None,
            at_rest: true,
            pressure_jump: vec![0.0; n],
            wakes,
            q: zeros.clone(),
            qdot: zeros,
            time_s: 0.0,
            loads: Loads::default(),
            gust: None,
            steady_start: None,
            fields: CachedFields::default(),
        };
        solver.update_loads(&vec![0.0; n], None);
        Ok(solver)
    }

    /// Fly through `gust` from now on (`None`: still air). Its vertical velocity is added to the
    /// normal wash of the control points and, for a free wake, to the velocity of the wake nodes.
    pub fn set_gust(&mut self, gust: Option<GustField>) {
        self.gust = gust;
    }

    /// The gust, if any.
    pub fn gust(&self) -> Option<&GustField> {
        self.gust.as_ref()
    }

    /// The gust, to record input samples into ([`GustField::record_input`]).
    pub fn gust_mut(&mut self) -> Option<&mut GustField> {
        self.gust.as_mut()
    }

    /// The configuration.
    pub fn config(&self) -> &UvlmConfig {
        &self.config
    }

    /// The shape basis.
    pub fn basis(&self) -> &ShapeBasis {
        &self.basis
    }

    /// The undeformed lattice (strips, reference area and chord, characteristic length).
    pub fn body_lattice(&self) -> &BodyLattice {
        &self.body
    }

    /// Current time (s).
    pub fn time(&self) -> f64 {
        self.time_s
    }

    /// Loads at the current time.
    pub fn loads(&self) -> &Loads {
        &self.loads
    }

    /// Bound ring circulations (m^2/s), surface by surface, row-major (chordwise, spanwise).
    pub fn bound_circulation(&self) -> &[f64] {
        &self.gamma
    }

    /// Generalized coordinates and rates of the current wing position.
    pub fn motion(&self) -> (&[f64], &[f64]) {
        (&self.q, &self.qdot)
    }

    /// The bound lattice of every surface, placed, with circulation and pressure jump per ring.
    pub fn bound_lattice(&self) -> Vec<LatticeGrid> {
        self.body
            .surfaces
            .iter()
            .map(|l| {
                let nodes =
                    self.placed.nodes[l.node_offset..l.node_offset + l.node_count()].to_vec();
                let rings = l.panel_offset..l.panel_offset + l.ring_count();
                LatticeGrid {
                    surface: l.name.clone(),
                    rows: l.chordwise + 1,
                    cols: l.spanwise + 1,
                    nodes,
                    gamma: self.gamma[rings.clone()].to_vec(),
                    pressure_jump_pa: self.pressure_jump[rings].to_vec(),
                }
            })
            .collect()
    }

    /// Every vortex ring of the configuration as the next free-wake convection sums it: each
    /// surface's bound rings and wake as grids, mirror images included.
    pub fn vortex_grids(&self) -> Vec<VortexGrid> {
        self.all_grids(&self.placed, &self.gamma, &self.wakes)
    }

    /// The wake of every surface (row 0 on the trailing edge) with its ring circulations.
    pub fn wake_lattice(&self) -> Vec<LatticeGrid> {
        self.body
            .surfaces
            .iter()
            .zip(&self.wakes)
            .map(|(l, w)| LatticeGrid {
                surface: l.name.clone(),
                rows: w.rows(),
                cols: w.spanwise + 1,
                nodes: w.nodes.clone(),
                gamma: w.gamma.clone(),
                pressure_jump_pa: Vec::new(),
            })
            .collect()
    }

    /// Replace the state by the converged steady solution with the wing held at `q`: a flat wake
    /// along the free stream ([`WakeModel::Prescribed`]) or a relaxed force-free wake
    /// ([`WakeModel::Free`]), all wake rings carrying their trailing-edge circulation. The time is
    /// kept; the next step starts without an impulsive-start transient. A free wake is relaxed
    /// for at most 30 sweeps; [`UnsteadySolver::steady_start`] says whether it settled.
    pub fn start_from_steady(&mut self, q: &[f64]) -> Result<(), VlmError> {
        self.check_coordinates("q", q)?;
        let zeros = vec![0.0; q.len()];
        let placed = place(&self.config, &self.basis, &self.body, q, &zeros, None)?;
        let spacing = self.body.characteristic_length_m;
        let mut wakes = self.steady_wake(&placed, spacing);
        let mut gamma = Vec::new();
        let iterations = match self.config.wake {
            WakeModel::Prescribed => 1,
            WakeModel::Free => RELAXATION_ITERATIONS,
        };
        let mut start = SteadyStart {
            sweeps: 0,
            last_move_m: 0.0,
            tolerance_m: RELAXATION_TOLERANCE * spacing,
        };
        for _ in 0..iterations {
            gamma = self.solve_steady_circulation(&placed, &wakes)?;
            for (layout, wake) in self.body.surfaces.iter().zip(wakes.iter_mut()) {
                let te: Vec<f64> = (0..layout.spanwise)
                    .map(|j| gamma[layout.ring(layout.chordwise - 1, j)])
                    .collect();
                for row in wake.gamma.chunks_exact_mut(layout.spanwise) {
                    row.copy_from_slice(&te);
                }
            }
            if self.config.wake == WakeModel::Prescribed {
                break;
            }
            start.last_move_m = self.relax_wake(&placed, &gamma, &mut wakes)?;
            start.sweeps += 1;
            if start.settled() {
                break;
            }
        }
        if self.basis.deforms() {
            self.influence = factor_influence(&self.config, &self.body, &placed)?;
            self.influence_q = q.to_vec();
            self.influence_travel_m = None;
        }
        self.placed = placed;
        self.wakes = wakes;
        self.q = q.to_vec();
        self.qdot = zeros;
        let rate = vec![0.0; gamma.len()];
        self.gamma = gamma;
        self.earlier_gamma = None;
        self.at_rest = false;
        self.steady_start = Some(start);
        self.fields = CachedFields::default();
        self.update_loads(&rate, None);
        Ok(())
    }

    /// How the last [`UnsteadySolver::start_from_steady`] relaxed its free wake; `None` when the
    /// solver started impulsively.
    pub fn steady_start(&self) -> Option<&SteadyStart> {
        self.steady_start.as_ref()
    }

    /// One time step of `dt` (s) to the end-of-step motion `q`, `qdot`: convect and shed the wake,
    /// solve the circulation, compute the loads (the coupling contract of DESIGN.md). Equivalent
    /// to [`UnsteadySolver::convect_wake`] followed by [`UnsteadySolver::advance_convected`]. On
    /// error the state is unchanged.
    pub fn advance(&mut self, dt: f64, q: &[f64], qdot: &[f64]) -> Result<(), VlmError> {
        on_pool_thread(|| {
            let convected = self.convect_wake_on_this_thread(dt)?;
            self.advance_convected_on_this_thread(&convected, q, qdot)
        })
    }

    /// The first part of a step: every wake node displaced by its local velocity (free wake, eq. 2)
    /// or by the free stream (prescribed wake) over `dt` (s). Depends only on the current state,
    /// not on the end-of-step motion.
    pub fn convect_wake(&self, dt: f64) -> Result<ConvectedWake, VlmError> {
        on_pool_thread(|| self.convect_wake_on_this_thread(dt))
    }

    /// [`UnsteadySolver::convect_wake`] run on the calling thread.
    fn convect_wake_on_this_thread(&self, dt: f64) -> Result<ConvectedWake, VlmError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(VlmError::InvalidInput(format!(
                "time step dt = {dt} s must be positive and finite"
            )));
        }
        let travel = self.config.freestream_m_s * dt;
        let panel = self.body.characteristic_length_m;
        if travel < MIN_TRAVEL_PER_PANEL * panel {
            return Err(VlmError::InvalidInput(format!(
                "time step dt = {dt} s moves the free stream {travel:e} m, under {MIN_TRAVEL_PER_PANEL:e} \
                 of the panel length {panel} m: the newest wake ring would degenerate"
            )));
        }
        if travel > MAX_TRAVEL_PER_PANEL * panel {
            // Not an input error: a shorter step succeeds (an FMU discards the step).
            return Err(VlmError::WakeBlowUp(format!(
                "time step dt = {dt} s moves the free stream {travel:e} m, over {MAX_TRAVEL_PER_PANEL:e} \
                 panel lengths of {panel} m: the newest wake ring would span the flow field"
            )));
        }
        let mut wakes = self.wakes.clone();
        let points: Vec<[f64; 3]> = wakes.iter().flat_map(|w| w.nodes.iter().copied()).collect();
        let mut velocity = vec![[self.config.freestream_m_s, 0.0, 0.0]; points.len()];
        if self.config.wake == WakeModel::Free {
            let precision = self.config.summation_precision();
            let rc = self.config.core_radius_m;
            let rebuilt;
            let fields = match &self.fields {
                CachedFields::Tree(fields) => Some(fields.as_ref()),
                CachedFields::Direct => None,
                CachedFields::Undecided => {
                    rebuilt = (self.wake_fields(&self.placed, &self.wakes))
                        .map(|wake| self.with_bound_fields(wake, &self.placed, &self.gamma));
                    rebuilt.as_ref()
                }
            };
            match fields {
                Some(fields) => {
                    let targets = fields.wake_nodes();
                    add_fields_velocity(precision, &fields.all(), targets, rc, &mut velocity);
                }
                None => {
                    let grids = self.all_grids(&self.placed, &self.gamma, &self.wakes);
                    add_grid_induced_velocity_in(precision, &grids, &points, rc, &mut velocity);
                }
            }
            if let Some(gust) = &self.gust {
                for (v, p) in velocity.iter_mut().zip(&points) {
                    v[2] += gust.vertical_velocity(p[0], self.time_s);
                }
            }
        }
        if let Some(k) = velocity.iter().position(|v| !is_finite(*v)) {
            return Err(VlmError::WakeBlowUp(format!(
                "non-finite induced velocity {:?} at wake node {k} at t = {} s",
                velocity[k], self.time_s
            )));
        }
        let mut k = 0;
        for wake in &mut wakes {
            for node in &mut wake.nodes {
                *node = add(*node, scale(velocity[k], dt));
                if !is_finite(*node) {
                    return Err(VlmError::WakeBlowUp(format!(
                        "wake node {k} moved to a non-finite position over dt = {dt} s"
                    )));
                }
                k += 1;
            }
        }
        Ok(ConvectedWake {
            from_time_s: self.time_s,
            dt_s: dt,
            wakes,
        })
    }

    /// The second part of a step: place the wing at `q`, `qdot` (end of step), shed a wake row,
    /// solve the circulation and compute the loads. `convected` must come from
    /// [`UnsteadySolver::convect_wake`] on this same state. On error the state is unchanged.
    pub fn advance_convected(
        &mut self,
        convected: &ConvectedWake,
        q: &[f64],
        qdot: &[f64],
    ) -> Result<(), VlmError> {
        on_pool_thread(|| self.advance_convected_on_this_thread(convected, q, qdot))
    }

    /// [`UnsteadySolver::advance_convected`] run on the calling thread.
    fn advance_convected_on_this_thread(
        &mut self,
        convected: &ConvectedWake,
        q: &[f64],
        qdot: &[f64],
    ) -> Result<(), VlmError> {
        self.check_coordinates("q", q)?;
        self.check_coordinates("qdot", qdot)?;
        if convected.from_time_s != self.time_s || convected.wakes.len() != self.wakes.len() {
            return Err(VlmError::InvalidInput(format!(
                "the convected wake was made at t = {} s, the solver is at t = {} s",
                convected.from_time_s, self.time_s
            )));
        }
        let dt = convected.dt_s;
        let travel = self.config.freestream_m_s * dt;
        let placed = place(&self.config, &self.basis, &self.body, q, qdot, Some(travel))?;
        let mut wakes = convected.wakes.clone();
        for (layout, wake) in self.body.surfaces.iter().zip(wakes.iter_mut()) {
            let shed: Vec<f64> = (0..layout.spanwise)
                .map(|j| self.gamma[layout.ring(layout.chordwise - 1, j)])
                .collect();
            wake.shed_wake_row(&trailing_edge(&placed.vortex_nodes, layout), &shed);
            if let Some(max_rows) = self.config.max_wake_rows {
                wake.truncate(max_rows);
            }
        }
        let moved = self.basis.deforms() && q != self.influence_q.as_slice();
        let influence = if moved || self.influence_travel_m != Some(travel) {
            Some(factor_influence(&self.config, &self.body, &placed)?)
        } else {
            None
        };
        let lu = influence.as_ref().unwrap_or(&self.influence);
        let wake_fields = self.wake_fields(&placed, &wakes);
        let wake_grids;
        let wake = match &wake_fields {
            Some(fields) => Sources::Fields(&fields.wake()),
            None => {
                wake_grids = self.with_mirror_images(wakes.iter().map(WakeSheet::grid).collect());
                Sources::Grids(&wake_grids)
            }
        };
        let mut gamma = self.no_penetration_rhs(&placed, wake, self.time_s + dt)?;
        lu.solve(&mut gamma);
        if let Some(k) = gamma.iter().position(|g| !g.is_finite()) {
            return Err(VlmError::WakeBlowUp(format!(
                "circulation of ring {k} is {}",
                gamma[k]
            )));
        }
        let rate = circulation_rate(&gamma, &self.gamma, self.earlier_gamma.as_ref(), dt);
        if let Some(lu) = influence {
            self.influence = lu;
            self.influence_q = q.to_vec();
            self.influence_travel_m = Some(travel);
        }
        self.placed = placed;
        self.wakes = wakes;
        let previous = std::mem::replace(&mut self.gamma, gamma);
        self.earlier_gamma = (!self.at_rest).then_some(EarlierCirculation {
            gamma: previous,
            dt_s: dt,
        });
        self.at_rest = false;
        self.q = q.to_vec();
        self.qdot = qdot.to_vec();
        self.time_s += dt;
        let fields =
            wake_fields.map(|wake| self.with_bound_fields(wake, &self.placed, &self.gamma));
        self.update_loads(&rate, fields.as_ref());
        self.fields = match fields {
            Some(fields) => CachedFields::Tree(std::sync::Arc::new(fields)),
            None => CachedFields::Direct,
        };
        Ok(())
    }

    fn check_coordinates(&self, name: &str, values: &[f64]) -> Result<(), VlmError> {
        if values.len() != self.basis.len() {
            return Err(VlmError::InvalidInput(format!(
                "{name} has {} values, the shape basis has {} coordinates",
                values.len(),
                self.basis.len()
            )));
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(VlmError::InvalidInput(format!(
                "{name}[{}] = {} is not finite",
                i + 1,
                values[i]
            )));
        }
        Ok(())
    }

    /// Right-hand side of eq. 1: minus the normal velocity of free stream plus wake (plus the
    /// gust at `time_s`, s) relative to the moving control points.
    fn no_penetration_rhs(
        &self,
        placed: &Placed,
        wake: Sources<'_>,
        time_s: f64,
    ) -> Result<Vec<f64>, VlmError> {
        let mut rhs = no_penetration_rhs(&self.config, &self.body, placed, wake);
        if let Some(gust) = &self.gust {
            let wash = gust.normal_wash(&placed.control_points, &placed.normals, time_s);
            for (r, w) in rhs.iter_mut().zip(wash) {
                *r -= w;
            }
        }
        if let Some(k) = rhs.iter().position(|v| !v.is_finite()) {
            return Err(VlmError::WakeBlowUp(format!(
                "non-finite normal velocity {} at control point {k}",
                rhs[k]
            )));
        }
        Ok(rhs)
    }

    /// Every vortex ring of the configuration (bound and wake, mirror images included) as grids.
    fn all_grids(&self, placed: &Placed, gamma: &[f64], wakes: &[WakeSheet]) -> Vec<VortexGrid> {
        lattice_grids(&self.config, &self.body, placed, gamma, wakes)
    }

    /// `grids` followed by their mirror images when the configuration is symmetric.
    fn with_mirror_images(&self, grids: Vec<VortexGrid>) -> Vec<VortexGrid> {
        with_mirror_images(&self.config, grids)
    }

    /// The treecode fields of `wakes` behind the wing at `placed`, when the convection of that
    /// lattice takes the treecode (a free wake, as [`tree_parameters_by_size`] decides on the
    /// whole lattice and the wake nodes); else `None`.
    fn wake_fields(&self, placed: &Placed, wakes: &[WakeSheet]) -> Option<WakeFields> {
        if self.config.wake != WakeModel::Free {
            return None;
        }
        // The lattice's size as its grids (bound, wake, mirror images) have it, without building
        // them: the decision depends on the geometry, not on the circulations, so it is the same
        // before and after the solve.
        let grid_segments = |nodes: usize, cols: usize| {
            let segments = VortexGrid::segment_count_of(nodes / cols, cols);
            if self.config.symmetry {
                2 * segments
            } else {
                segments
            }
        };
        let bound: usize = (self.body.surfaces.iter())
            .map(|l| grid_segments(l.node_count(), l.spanwise + 1))
            .sum();
        let wake: usize = (wakes.iter())
            .map(|w| grid_segments(w.nodes.len(), w.spanwise + 1))
            .sum();
        let nodes = || {
            placed
                .vortex_nodes
                .iter()
                .chain(wakes.iter().flat_map(|w| &w.nodes))
        };
        let extent_m = || {
            let (mut lo, mut hi) = bounds(nodes().copied());
            if self.config.symmetry {
                (lo[1], hi[1]) = (lo[1].min(-hi[1]), hi[1].max(-lo[1]));
            }
            norm(sub(hi, lo))
        };
        let targets = wakes.iter().map(|w| w.nodes.len()).sum();
        let parameters = tree_parameters_by_size(&self.config, bound + wake, targets, extent_m)?;
        Some(WakeFields::new(&self.config, wakes, parameters))
    }

    /// `wake` with the fields of the bound rings at `placed` with the circulations `gamma`.
    fn with_bound_fields(&self, wake: WakeFields, placed: &Placed, gamma: &[f64]) -> StepFields {
        let bound = (self.body.surfaces.iter())
            .map(|layout| bound_grid(layout, placed, gamma))
            .collect();
        wake.with_bound(&self.config, bound)
    }

    /// The loads of the current lattice with the circulation rate `gamma_rate` (m^2/s^2), its far
    /// part summed from `fields` when the step built them.
    fn update_loads(&mut self, gamma_rate: &[f64], fields: Option<&StepFields>) {
        let (placed, gamma, wakes) = (&self.placed, &self.gamma, &self.wakes);
        let far_grids;
        let (near, far) = match fields {
            Some(fields) => {
                let near = near_lattice_grids(&self.body, placed, gamma, wakes, NEAR_WAKE_RINGS);
                (near, Sources::Fields(&fields.legs_far()))
            }
            None => {
                let near;
                (near, far_grids) =
                    loads_lattice_grids(&self.config, &self.body, placed, gamma, wakes);
                (near, Sources::Grids(&far_grids))
            }
        };
        let view = self.placed.view();
        let leg_velocity = leg_relative_velocity(&self.config, &self.body, &view, &near, far);
        let (loads, pressure_jump) = compute_loads(
            &self.config,
            &self.body,
            &self.basis,
            &view,
            &self.gamma,
            gamma_rate,
            &leg_velocity,
            &self.q,
        );
        self.loads = loads;
        self.pressure_jump = pressure_jump;
    }

    /// A flat steady wake behind each trailing edge along the free stream: `max_wake_rows` rows
    /// at `spacing` when set, else near rows and one long closing row. A set wake longer than
    /// that untruncated one is built the same way, near rows and one closing row, to its full
    /// length: its rings all carry the trailing-edge circulation, so the merged row is the same
    /// vortex lines (exactly, on the flat wake), and a huge row count asked as "no truncation"
    /// does not cost a huge start wake. The closing row is dropped once the shed rows fill
    /// `max_wake_rows`.
    fn steady_wake(&self, placed: &Placed, spacing: f64) -> Vec<WakeSheet> {
        let span = self
            .config
            .surfaces
            .iter()
            .map(|s| s.span_m + s.root_chord_m)
            .fold(0.0, f64::max);
        let closed = |far_length: f64| {
            let mut l = vec![spacing; STEADY_NEAR_ROWS];
            l.push(far_length);
            l
        };
        let untruncated_length = STEADY_NEAR_ROWS as f64 * spacing + STEADY_FAR_LENGTH * span;
        let lengths: Vec<f64> = match self.config.max_wake_rows {
            Some(rows) if rows as f64 * spacing > untruncated_length => {
                closed((rows - STEADY_NEAR_ROWS) as f64 * spacing)
            }
            Some(rows) => vec![spacing; rows],
            None => closed(STEADY_FAR_LENGTH * span),
        };
        self.body
            .surfaces
            .iter()
            .map(|layout| {
                let te = trailing_edge(&placed.vortex_nodes, layout);
                let mut wake = WakeSheet::at_trailing_edge(&te, layout.root_on_symmetry_plane);
                let mut x = 0.0;
                for l in &lengths {
                    x += l;
                    wake.nodes.extend(te.iter().map(|n| add(*n, [x, 0.0, 0.0])));
                    wake.gamma.extend(std::iter::repeat_n(0.0, layout.spanwise));
                }
                wake
            })
            .collect()
    }

    /// Solve the steady circulation with every wake strip carrying its trailing-edge ring's value.
    fn solve_steady_circulation(
        &self,
        placed: &Placed,
        wakes: &[WakeSheet],
    ) -> Result<Vec<f64>, VlmError> {
        let n = self.body.ring_count();
        let mut matrix = influence_matrix(&self.config, &self.body, placed);
        for (layout, wake) in self.body.surfaces.iter().zip(wakes) {
            for j in 0..layout.spanwise {
                // The strip of wake rings behind column j with unit circulation.
                let unit = vec![1.0; wake.ring_rows()];
                let cols: Vec<[f64; 3]> = (0..wake.rows())
                    .flat_map(|r| {
                        [
                            wake.nodes[r * (wake.spanwise + 1) + j],
                            wake.nodes[r * (wake.spanwise + 1) + j + 1],
                        ]
                    })
                    .collect();
                let strip = self.with_mirror_images(vec![VortexGrid::from_rings(
                    &cols,
                    wake.rows(),
                    1,
                    &unit,
                    false,
                )]);
                let mut induced = vec![[0.0; 3]; placed.control_points.len()];
                add_grid_induced_velocity(
                    &strip,
                    &placed.control_points,
                    self.config.core_radius_m,
                    &mut induced,
                );
                let column = layout.ring(layout.chordwise - 1, j);
                for (row, (v, normal)) in induced.iter().zip(&placed.normals).enumerate() {
                    matrix[row * n + column] += dot(*v, *normal);
                }
            }
        }
        let lu = DenseLu::factor(n, matrix)?;
        let mut gamma = self.no_penetration_rhs(placed, Sources::Grids(&[]), self.time_s)?;
        lu.solve(&mut gamma);
        if let Some(k) = gamma.iter().position(|g| !g.is_finite()) {
            return Err(VlmError::Singular(format!(
                "steady circulation of ring {k} is {}",
                gamma[k]
            )));
        }
        Ok(gamma)
    }

    /// One relaxation sweep of a steady free wake: each row is re-marched from the trailing edge
    /// along the local velocity, keeping the row spacing. Returns the largest node displacement (m).
    fn relax_wake(
        &self,
        placed: &Placed,
        gamma: &[f64],
        wakes: &mut [WakeSheet],
    ) -> Result<f64, VlmError> {
        let grids = self.all_grids(placed, gamma, wakes);
        let points: Vec<[f64; 3]> = wakes.iter().flat_map(|w| w.nodes.iter().copied()).collect();
        let mut velocity = vec![[self.config.freestream_m_s, 0.0, 0.0]; points.len()];
        add_grid_induced_velocity(&grids, &points, self.config.core_radius_m, &mut velocity);
        if velocity.iter().any(|v| !is_finite(*v)) {
            return Err(VlmError::WakeBlowUp(
                "non-finite velocity in the steady wake relaxation".into(),
            ));
        }
        let mut moved: f64 = 0.0;
        let mut offset = 0;
        for wake in wakes.iter_mut() {
            let cols = wake.spanwise + 1;
            let old = wake.nodes.clone();
            for r in 1..wake.rows() {
                for j in 0..cols {
                    let (k0, k1) = ((r - 1) * cols + j, r * cols + j);
                    let length = norm(sub(old[k1], old[k0]));
                    let v = scale(add(velocity[offset + k0], velocity[offset + k1]), 0.5);
                    let step = scale(v, length / norm(v).max(f64::MIN_POSITIVE));
                    wake.nodes[k1] = add(wake.nodes[k0], step);
                    moved = moved.max(norm(sub(wake.nodes[k1], old[k1])));
                }
            }
            offset += old.len();
        }
        Ok(moved)
    }
}

/// Trailing-edge row of nodes (the last chordwise line of rings) of one surface.
/// dGamma/dt at the end of a step of `dt` (s) from `previous`: the second-order backward
/// difference (variable step) when the circulation before that is known, else the first-order one.
/// The first-order difference is centred half a step back, and that lag shows up directly as a
/// phase error of the unsteady loads.
fn circulation_rate(
    gamma: &[f64],
    previous: &[f64],
    earlier: Option<&EarlierCirculation>,
    dt: f64,
) -> Vec<f64> {
    match earlier {
        Some(earlier) => {
            let (h1, h0) = (dt, earlier.dt_s);
            let c_now = (2.0 * h1 + h0) / (h1 * (h1 + h0));
            let c_previous = (h1 + h0) / (h1 * h0);
            let c_earlier = h1 / (h0 * (h1 + h0));
            gamma
                .iter()
                .zip(previous)
                .zip(&earlier.gamma)
                .map(|((g, g1), g0)| c_now * g - c_previous * g1 + c_earlier * g0)
                .collect()
        }
        None => gamma
            .iter()
            .zip(previous)
            .map(|(g, g1)| (g - g1) / dt)
            .collect(),
    }
}

/// Minus the normal velocity (m/s) of free stream plus what `grids` induce, relative to the moving
/// control points of `placed`: the right-hand side of eq. 1 for those grids.
pub(super) fn no_penetration_rhs(
    config: &UvlmConfig,
    body: &BodyLattice,
    placed: &Placed,
    sources: Sources<'_>,
) -> Vec<f64> {
    let mut velocity = Vec::with_capacity(placed.control_points.len());
    for layout in &body.surfaces {
        for i in 0..layout.chordwise {
            for j in 0..layout.spanwise {
                let v = |i, j| placed.node_velocity[layout.node(i, j)];
                let wing = mean4(v(i, j), v(i, j + 1), v(i + 1, j), v(i + 1, j + 1));
                velocity.push(sub([config.freestream_m_s, 0.0, 0.0], wing));
            }
        }
    }
    let precision = config.summation_precision();
    add_sources_velocity(
        config,
        precision,
        sources,
        &placed.control_points,
        &mut velocity,
    );
    velocity
        .iter()
        .zip(&placed.normals)
        .map(|(v, n)| -dot(*v, *n))
        .collect()
}

/// Every vortex ring of the configuration as grids: each surface's bound rings (on the vortex
/// nodes of `placed`, circulations `gamma`) and its wake, mirror images included.
pub(super) fn lattice_grids(
    config: &UvlmConfig,
    body: &BodyLattice,
    placed: &Placed,
    gamma: &[f64],
    wakes: &[WakeSheet],
) -> Vec<VortexGrid> {
    let all = near_lattice_grids(body, placed, gamma, wakes, usize::MAX);
    with_mirror_images(config, all)
}

/// The lattice as the loads sum it ([`leg_relative_velocity`]): near, the bound rings with each
/// wake's [`NEAR_WAKE_RINGS`] newest ring rows; far, the older wake rows and every mirror image.
/// The images lie across the symmetry plane, and the only image edges that reach the legs (at
/// the root) carry no circulation, so no leg's midpoint lies on an image segment: they need no
/// double precision.
fn loads_lattice_grids(
    config: &UvlmConfig,
    body: &BodyLattice,
    placed: &Placed,
    gamma: &[f64],
    wakes: &[WakeSheet],
) -> (Vec<VortexGrid>, Vec<VortexGrid>) {
    let (near, mut far) = split_lattice_grids(body, placed, gamma, wakes, NEAR_WAKE_RINGS);
    let mut images = mirror_images(config, &near);
    images.extend(mirror_images(config, &far));
    far.extend(images);
    (near, far)
}

/// The bound rings with each wake's `near_rings` newest ring rows, and the older wake rows,
/// without mirror images. With more `near_rings` than any wake has, the second part is empty.
fn split_lattice_grids(
    body: &BodyLattice,
    placed: &Placed,
    gamma: &[f64],
    wakes: &[WakeSheet],
    near_rings: usize,
) -> (Vec<VortexGrid>, Vec<VortexGrid>) {
    let near = near_lattice_grids(body, placed, gamma, wakes, near_rings);
    let far = wakes
        .iter()
        .filter_map(|w| w.far_grid(near_rings))
        .collect();
    (near, far)
}

/// The first part of [`split_lattice_grids`]: the bound rings with each wake's `near_rings`
/// newest ring rows.
fn near_lattice_grids(
    body: &BodyLattice,
    placed: &Placed,
    gamma: &[f64],
    wakes: &[WakeSheet],
    near_rings: usize,
) -> Vec<VortexGrid> {
    let mut near = Vec::with_capacity(2 * wakes.len());
    for (layout, wake) in body.surfaces.iter().zip(wakes) {
        near.push(bound_grid(layout, placed, gamma));
        near.push(wake.near_grid(near_rings));
    }
    near
}

/// The bound rings of one surface as a grid, on the vortex nodes of `placed` with the ring
/// circulations `gamma` (m^2/s, every surface's).
fn bound_grid(
    layout: &super::geometry::SurfaceLayout,
    placed: &Placed,
    gamma: &[f64],
) -> VortexGrid {
    let nodes = &placed.vortex_nodes[layout.node_offset..layout.node_offset + layout.node_count()];
    let rings = &gamma[layout.panel_offset..layout.panel_offset + layout.ring_count()];
    VortexGrid::from_rings(
        nodes,
        layout.chordwise + 1,
        layout.spanwise,
        rings,
        layout.root_on_symmetry_plane,
    )
}

/// `grids` followed by their mirror images when the configuration is symmetric.
pub(super) fn with_mirror_images(
    config: &UvlmConfig,
    mut grids: Vec<VortexGrid>,
) -> Vec<VortexGrid> {
    let images = mirror_images(config, &grids);
    grids.extend(images);
    grids
}

/// The mirror images of `grids` when the configuration is symmetric, else none.
fn mirror_images(config: &UvlmConfig, grids: &[VortexGrid]) -> Vec<VortexGrid> {
    if config.symmetry {
        grids.iter().map(VortexGrid::mirror_image).collect()
    } else {
        Vec::new()
    }
}

/// Normal velocity at `point` (along `normal`) induced by the closed ring `corners` of unit
/// circulation and, for a symmetric configuration, by its mirror image.
pub(super) fn unit_ring_normal_velocity(
    config: &UvlmConfig,
    point: [f64; 3],
    normal: [f64; 3],
    corners: &[[f64; 3]; 4],
) -> f64 {
    let rc2 = config.core_radius_m * config.core_radius_m;
    let mirror = |p: [f64; 3]| [p[0], -p[1], p[2]];
    let mut v = [0.0; 3];
    for k in 0..4 {
        let (a, b) = (corners[k], corners[(k + 1) % 4]);
        v = add(v, unit_segment_velocity(point, a, b, rc2));
        if config.symmetry {
            v = sub(v, unit_segment_velocity(point, mirror(a), mirror(b), rc2));
        }
    }
    dot(v, normal)
}

pub(super) fn trailing_edge(
    nodes: &[[f64; 3]],
    layout: &super::geometry::SurfaceLayout,
) -> Vec<[f64; 3]> {
    (0..=layout.spanwise)
        .map(|j| nodes[layout.node(layout.chordwise, j)])
        .collect()
}

/// Place the lattice at a motion and derive ring centres, normals and areas; reject a motion that
/// collapses or inverts a ring. `travel_m` is the free stream's travel over the step (U dt, m),
/// which sets the shed vortex line that closes the last rings; `None` keeps the rings' own
/// trailing row (a quarter panel behind the trailing edge), as for a steady solution.
pub(super) fn place(
    config: &UvlmConfig,
    basis: &ShapeBasis,
    body: &BodyLattice,
    q: &[f64],
    qdot: &[f64],
    travel_m: Option<f64>,
) -> Result<Placed, VlmError> {
    let (nodes, node_velocity) = basis.place_lattice(config, body, q, qdot);
    if let Some(k) = nodes
        .iter()
        .zip(&node_velocity)
        .position(|(p, v)| !(is_finite(*p) && is_finite(*v)))
    {
        return Err(VlmError::InvalidInput(format!(
            "the motion q = {q:?}, qdot = {qdot:?} puts lattice node {k} at a non-finite \
             position or velocity"
        )));
    }
    let n = body.ring_count();
    let mut placed = Placed {
        vortex_nodes: nodes.clone(),
        nodes,
        node_velocity,
        control_points: Vec::with_capacity(n),
        normals: Vec::with_capacity(n),
        areas: Vec::with_capacity(n),
    };
    for layout in &body.surfaces {
        for i in 0..layout.chordwise {
            for j in 0..layout.spanwise {
                let (area, normal) = ring_area_normal(&placed.nodes, layout, i, j);
                if !(area > 0.0 && is_finite(normal)) {
                    return Err(VlmError::DegenerateGeometry(format!(
                        "surface '{}': the motion collapses ring ({i}, {j})",
                        layout.name
                    )));
                }
                let node = |i, j| placed.nodes[layout.node(i, j)];
                placed.control_points.push(mean4(
                    node(i, j),
                    node(i, j + 1),
                    node(i + 1, j),
                    node(i + 1, j + 1),
                ));
                placed.normals.push(normal);
                placed.areas.push(area);
            }
        }
    }
    if let Some(travel) = travel_m {
        // The shed-line distance is a root search; trailing edges mostly repeat one panel
        // length, so each run of equal lengths solves it once.
        let mut last_solved: Option<(f64, f64)> = None;
        for layout in &body.surfaces {
            let m = layout.chordwise;
            for j in 0..=layout.spanwise {
                // The last ring runs from the last panel's quarter line (a) to its own trailing
                // row (b), a panel length apart; its control point is the midpoint.
                let (a, b) = (
                    placed.nodes[layout.node(m - 1, j)],
                    placed.nodes[layout.node(m, j)],
                );
                let along = sub(b, a);
                let panel = norm(along);
                let behind_control_point = match last_solved {
                    Some((length, distance)) if length == panel => distance,
                    _ => {
                        let distance = shed_line_distance(panel, travel);
                        last_solved = Some((panel, distance));
                        distance
                    }
                };
                placed.vortex_nodes[layout.node(m, j)] = add(
                    scale(add(a, b), 0.5),
                    scale(along, behind_control_point / panel),
                );
            }
        }
    }
    Ok(placed)
}

/// Run `work` on a thread of rayon's pool: the calling thread's own pool if it is one of its
/// workers (then inline), else the global pool, the caller waiting. A step runs several parallel
/// sums; forked from a worker, each wakes at most the other workers, where from an outside thread
/// each would also hand off to the pool and back (5 to 10 % of the peer cases' time on two cores).
fn on_pool_thread<T: Send>(work: impl FnOnce() -> T + Send) -> T {
    rayon::scope(|_| work())
}

/// The influence matrix A (row-major): normal velocity at control point i induced by ring j of
/// unit circulation and by its mirror image.
pub(super) fn influence_matrix(
    config: &UvlmConfig,
    body: &BodyLattice,
    placed: &Placed,
) -> Vec<f64> {
    let n = body.ring_count();
    let mut rings: Vec<[[f64; 3]; 4]> = Vec::with_capacity(n);
    for layout in &body.surfaces {
        for i in 0..layout.chordwise {
            for j in 0..layout.spanwise {
                let node = |i, j| placed.vortex_nodes[layout.node(i, j)];
                rings.push([
                    node(i, j),
                    node(i, j + 1),
                    node(i + 1, j + 1),
                    node(i + 1, j),
                ]);
            }
        }
    }
    let mut matrix = vec![0.0; n * n];
    matrix
        .par_chunks_exact_mut(n)
        .enumerate()
        .for_each(|(i, row)| {
            let (cp, normal) = (placed.control_points[i], placed.normals[i]);
            for (value, ring) in row.iter_mut().zip(&rings) {
                *value = unit_ring_normal_velocity(config, cp, normal, ring);
            }
        });
    matrix
}

fn factor_influence(
    config: &UvlmConfig,
    body: &BodyLattice,
    placed: &Placed,
) -> Result<DenseLu, VlmError> {
    DenseLu::factor(body.ring_count(), influence_matrix(config, body, placed))
}

#[cfg(test)]
mod tests {
    use super::{circulation_rate, EarlierCirculation};

    #[test]
    fn second_order_rate_is_exact_for_a_quadratic_history_with_unequal_steps() {
        let gamma = |t: f64| 1.0 + 3.0 * t - 2.0 * t * t;
        let (t0, t1, t2) = (0.0, 0.3, 0.4);
        let earlier = EarlierCirculation {
            gamma: vec![gamma(t0)],
            dt_s: t1 - t0,
        };
        let rate = circulation_rate(&[gamma(t2)], &[gamma(t1)], Some(&earlier), t2 - t1);
        assert!((rate[0] - (3.0 - 4.0 * t2)).abs() < 1e-12, "{}", rate[0]);
        let first_order = circulation_rate(&[gamma(t2)], &[gamma(t1)], None, t2 - t1);
        assert!((first_order[0] - (gamma(t2) - gamma(t1)) / 0.1).abs() < 1e-12);
    }
}
