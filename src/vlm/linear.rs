//! The vortex lattice linearized about a steady reference (DESIGN.md, "The linearized lattice").
//!
//! Small motions q, qdot of the shape basis about a reference position, with the wake frozen in
//! its reference shape: the flat sheet that a wing at rest sheds in a time-marching run with steps
//! of free-stream travel U dt, one ring row per step, truncated at `max_wake_rows`. What moves is
//! circulation: wake row r carries the trailing-edge circulation of r + 1 steps ago. About that
//! reference one step of [`super::UnsteadySolver`] is linear:
//!
//! ```text
//! A0 G_n = R_q q_n + R_qd qdot_n + sum_r W_r w_n[r]                  no penetration (eq. 1)
//! w_{n+1}[0] = E G_n,   w_{n+1}[r] = w_n[r-1]                           shedding, a row a step
//! Q_n = L_G G_n + L_rate Gdot_n + sum_r L_w,r w_n[r] + L_q q_n + L_qd qdot_n        loads
//! ```
//!
//! with G the bound circulations, E the trailing-edge rings and Gdot the solver's second-order
//! backward difference. Every matrix comes from the solver's own functions (placement, influence,
//! normal wash, [`super::loads`]): exactly where those are linear (circulations, rates, the legs'
//! velocity), by central differences in q where they are not.
//!
//! In the z domain (z = exp(s dt)) the wake rows are geometric, `w[r] = z^-(r+1) E G`, so
//! (A0 - sum_r z^-(r+1) W_r E) G = R_q q + R_qd qdot. A0 is factored once; the wake term has the
//! rank of the number of trailing-edge strips, so by the Woodbury identity each evaluation of the
//! generalized forces is a few sums of small matrices and one complex solve of that size.
//!
//! Speed: with the wake geometry fixed (a fixed travel U dt per step) and the reference fixed,
//! circulations scale with U and loads with rho U^2, so one lattice built at its configuration's
//! speed serves every speed: position terms scale with (U / U_ref)^2, rate terms with U / U_ref,
//! and the step is dt = travel / U.

use super::config::UvlmConfig;
use super::geometry::BodyLattice;
use super::kernel::VortexGrid;
use super::kinematics::ShapeBasis;
use super::linalg::DenseLu;
use super::loads::{compute_loads, leg_relative_velocity, Loads};
use super::root_loads::RootLoads;
use super::solver::{
    influence_matrix, lattice_grids, no_penetration_rhs, place, trailing_edge,
    unit_ring_normal_velocity, with_mirror_images, Placed,
};
use super::treecode::Sources;
use super::wake::WakeSheet;
use super::VlmError;
use nalgebra::{Complex, DMatrix};
use rayon::prelude::*;
use std::time::Instant;

/// A complex number (nalgebra's).
pub type C64 = Complex<f64>;

/// Displacement of the lattice (as a fraction of the reference chord) of the central-difference
/// steps in q: small enough that the second-order error is 1e-10, large enough that round-off is.
const DIFFERENCE_REACH: f64 = 1e-5;

/// A reference circulation below this fraction of U times the reference chord counts as none:
/// the loads' dependence on the induced velocity and on the geometry then vanishes.
const NEGLIGIBLE_CIRCULATION: f64 = 1e-12;

/// Outputs beyond the generalized forces: the main wing's root shear (N, up) and root bending
/// moment (N m, tip up) of the semispan modeled.
pub const ROOT_LOAD_OUTPUTS: usize = 2;

/// The outputs of the linearized lattice for one set of loads: the generalized forces, then the
/// root shear and bending of surface 0's semispan ([`RootLoads`]).
fn outputs_of(config: &UvlmConfig, body: &BodyLattice, loads: &Loads) -> Vec<f64> {
    let root = RootLoads::from_loads(config, body, loads);
    let mut outputs = loads.generalized_forces.clone();
    outputs.extend([root.shear_n, root.bending_n_m]);
    outputs
}

/// A pair of Jacobian blocks: with respect to the coordinates q and to their rates qdot.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionPair {
    /// With respect to q.
    pub position: DMatrix<f64>,
    /// With respect to qdot.
    pub rate: DMatrix<f64>,
}

impl MotionPair {
    fn map(&self, f: impl Fn(&DMatrix<f64>) -> DMatrix<f64>) -> MotionPair {
        MotionPair {
            position: f(&self.position),
            rate: f(&self.rate),
        }
    }

    /// `position * position_scale + rate * rate_scale`, complex.
    fn combine(&self, position_scale: C64, rate_scale: C64) -> DMatrix<C64> {
        self.position.map(|x| C64::from(x) * position_scale)
            + self.rate.map(|x| C64::from(x) * rate_scale)
    }
}

/// Wall time of the parts of a build (s).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BuildTimings {
    /// Influence matrices: bound on bound, wake rows on the bound control points, and the
    /// factorization.
    pub influence_s: f64,
    /// Solves with the factored influence matrix (one per wake ring and motion column).
    pub solves_s: f64,
    /// Load Jacobians and the central differences in q.
    pub loads_s: f64,
}

/// The discrete-time state space of the linearized aerodynamics at one speed:
/// `x_{n+1} = A x_n + B u_n + B_gust w_n`, `y_n = C x_n + D u_n + D_gust w_n`, with u = [q; qdot]
/// the end-of-step motion, w the vertical gust velocity at each bound control point (m/s, up;
/// [`LinearizedLattice::control_points`]), y the generalized forces Q followed by the root shear
/// (N) and bending moment (N m), x = [wake ring circulations, row by row (m^2/s); the outputs'
/// rate-load terms of the two last steps].
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteStateSpace {
    /// State matrix.
    pub a: DMatrix<f64>,
    /// Input matrix.
    pub b: DMatrix<f64>,
    /// Output matrix.
    pub c: DMatrix<f64>,
    /// Feedthrough.
    pub d: DMatrix<f64>,
    /// Input matrix of the gust at the control points.
    pub b_gust: DMatrix<f64>,
    /// Feedthrough of the gust.
    pub d_gust: DMatrix<f64>,
    /// Time step (s).
    pub dt_s: f64,
}

/// The linearized lattice (see the module documentation), reduced to what the generalized forces
/// and the state space need.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearizedLattice {
    coordinates: usize,
    strips: usize,
    wake_rows: usize,
    reference_speed_m_s: f64,
    reference_dt_s: f64,
    bound_rings: usize,
    /// E A0^-1 W_r, strips x strips, for each wake row r.
    shed_on_trailing_edge: Vec<DMatrix<f64>>,
    /// L_G A0^-1 W_r + L_w,r, coordinates x strips.
    shed_on_loads: Vec<DMatrix<f64>>,
    /// L_rate A0^-1 W_r, coordinates x strips.
    shed_on_rate_loads: Vec<DMatrix<f64>>,
    /// E A0^-1 R: trailing-edge circulation per unit motion.
    motion_on_trailing_edge: MotionPair,
    /// L_G A0^-1 R.
    motion_on_loads: MotionPair,
    /// L_rate A0^-1 R.
    motion_on_rate_loads: MotionPair,
    /// L_q, L_qd: the loads' own dependence on the motion at fixed circulations.
    direct_loads: MotionPair,
    /// E A0^-1 N: trailing-edge circulation per unit vertical gust at each control point (N the
    /// normal wash of a unit upward velocity, -n_z).
    wash_on_trailing_edge: DMatrix<f64>,
    /// L_G A0^-1 N.
    wash_on_loads: DMatrix<f64>,
    /// L_rate A0^-1 N.
    wash_on_rate_loads: DMatrix<f64>,
    control_points: Vec<[f64; 3]>,
    timings: BuildTimings,
}

/// One trailing-edge strip: the ring that sheds into it.
struct ShedStrip {
    surface: usize,
    column: usize,
    trailing_edge_ring: usize,
}

impl LinearizedLattice {
    /// Linearize the lattice of `config` (at its speed and density) moved by `basis` about the
    /// position `reference_q`, for time steps of free-stream travel `travel_m` (U dt, m). The
    /// wake is frozen flat along the free stream whatever `config.wake` says, and must be finite
    /// (`max_wake_rows`).
    pub fn build(
        config: &UvlmConfig,
        basis: &ShapeBasis,
        reference_q: &[f64],
        travel_m: f64,
    ) -> Result<LinearizedLattice, VlmError> {
        config.validate()?;
        basis.validate()?;
        // Central differences in q need the exact sums (a treecode's or single precision's error
        // is not differentiable).
        let config = &config.with_exact_sums();
        let wake_rows = config.max_wake_rows.filter(|&r| r > 0).ok_or_else(|| {
            VlmError::InvalidConfig(
                "the linearized lattice needs a finite wake: set max_wake_rows (e.g. 10 chords \
                 of rows)"
                    .into(),
            )
        })?;
        let nq = basis.len();
        if reference_q.len() != nq || reference_q.iter().any(|v| !v.is_finite()) {
            return Err(VlmError::InvalidInput(format!(
                "reference q = {reference_q:?} must have {nq} finite values"
            )));
        }
        if !(travel_m.is_finite() && travel_m > 0.0) {
            return Err(VlmError::InvalidInput(format!(
                "the step's free-stream travel {travel_m} m must be positive"
            )));
        }
        let body = BodyLattice::build(config)?;
        let zeros = vec![0.0; nq];
        let placed = place(config, basis, &body, reference_q, &zeros, Some(travel_m))?;
        let nb = body.ring_count();

        let clock = Instant::now();
        let influence = DenseLu::factor(nb, influence_matrix(config, &body, &placed))?;
        let strips: Vec<ShedStrip> = body
            .surfaces
            .iter()
            .enumerate()
            .flat_map(|(surface, layout)| {
                (0..layout.spanwise).map(move |column| ShedStrip {
                    surface,
                    column,
                    trailing_edge_ring: layout.ring(layout.chordwise - 1, column),
                })
            })
            .collect();
        let ns = strips.len();
        let wake_nodes: Vec<Vec<[f64; 3]>> = body
            .surfaces
            .iter()
            .map(|layout| {
                let shed_line = trailing_edge(&placed.vortex_nodes, layout);
                (0..=wake_rows)
                    .flat_map(|r| {
                        let x = r as f64 * travel_m;
                        shed_line.iter().map(move |p| [p[0] + x, p[1], p[2]])
                    })
                    .collect()
            })
            .collect();
        let wake_ring = |row: usize, strip: &ShedStrip| {
            let cols = body.surfaces[strip.surface].spanwise + 1;
            let node = |r: usize, j: usize| wake_nodes[strip.surface][r * cols + j];
            let j = strip.column;
            [
                node(row, j),
                node(row, j + 1),
                node(row + 1, j + 1),
                node(row + 1, j),
            ]
        };
        // W: minus the normal velocity at the control points per unit wake-ring circulation,
        // columns ordered row by row, strip by strip.
        let wake_columns: Vec<Vec<f64>> = (0..wake_rows * ns)
            .into_par_iter()
            .map(|col| {
                let corners = wake_ring(col / ns, &strips[col % ns]);
                (0..nb)
                    .map(|i| {
                        -unit_ring_normal_velocity(
                            config,
                            placed.control_points[i],
                            placed.normals[i],
                            &corners,
                        )
                    })
                    .collect()
            })
            .collect();
        let influence_s = clock.elapsed().as_secs_f64();

        let clock = Instant::now();
        let shed_columns: Vec<Vec<f64>> = wake_columns
            .into_par_iter()
            .map(|mut column| {
                influence.solve(&mut column);
                column
            })
            .collect();
        let on_trailing_edge = |column: &[f64]| -> Vec<f64> {
            strips
                .iter()
                .map(|s| column[s.trailing_edge_ring])
                .collect()
        };
        let shed_on_trailing_edge: Vec<DMatrix<f64>> = (0..wake_rows)
            .map(|r| {
                DMatrix::from_fn(ns, ns, |k, l| {
                    shed_columns[r * ns + l][strips[k].trailing_edge_ring]
                })
            })
            .collect();
        // The steady reference: every wake row carries the trailing-edge circulation c, so
        // G0 = x0 + sum_r P_r c with (I - sum_r E P_r) c = E x0.
        let mut x0 = no_penetration_rhs(config, &body, &placed, Sources::Grids(&[]));
        influence.solve(&mut x0);
        let capacitance = shed_on_trailing_edge
            .iter()
            .fold(DMatrix::identity(ns, ns), |m, ep| m - ep);
        let shed_reference = capacitance
            .lu()
            .solve(&nalgebra::DVector::from_vec(on_trailing_edge(&x0)))
            .ok_or_else(|| {
                VlmError::Singular("the steady wake's trailing-edge system is singular".into())
            })?;
        let mut gamma0 = x0;
        for (col, p) in shed_columns.iter().enumerate() {
            let c = shed_reference[col % ns];
            for (g, v) in gamma0.iter_mut().zip(p) {
                *g += c * v;
            }
        }
        let solves_s = clock.elapsed().as_secs_f64();

        let clock = Instant::now();
        let wakes: Vec<WakeSheet> = body
            .surfaces
            .iter()
            .enumerate()
            .map(|(s, layout)| {
                let row: Vec<f64> = strips
                    .iter()
                    .zip(shed_reference.iter())
                    .filter(|(strip, _)| strip.surface == s)
                    .map(|(_, c)| *c)
                    .collect();
                WakeSheet {
                    spanwise: layout.spanwise,
                    nodes: wake_nodes[s].clone(),
                    gamma: row.repeat(wake_rows),
                    root_on_symmetry_plane: layout.root_on_symmetry_plane,
                }
            })
            .collect();
        let reference = Reference {
            config,
            body: &body,
            basis,
            q: reference_q,
            placed: &placed,
            gamma: &gamma0,
        };
        let jacobians = LoadJacobians::new(reference, &wakes, travel_m)?;
        let wake_loads =
            jacobians.wake_ring_loads(&strips, wake_rows, |row, strip| wake_ring(row, strip));
        let motion_columns = jacobians.motion_on_circulation.map(|m| {
            let mut solved = m.clone();
            for mut column in solved.column_iter_mut() {
                let mut values: Vec<f64> = column.iter().copied().collect();
                influence.solve(&mut values);
                column.copy_from_slice(&values);
            }
            solved
        });
        let n_out = nq + ROOT_LOAD_OUTPUTS;
        let loads_of = |loads: &DMatrix<f64>, column: &[f64]| -> Vec<f64> {
            (0..n_out)
                .map(|i| (0..nb).map(|k| loads[(i, k)] * column[k]).sum())
                .collect()
        };
        let strips_block = |r: usize, loads: &DMatrix<f64>| {
            let columns: Vec<Vec<f64>> = (0..ns)
                .map(|l| loads_of(loads, &shed_columns[r * ns + l]))
                .collect();
            DMatrix::from_fn(n_out, ns, |i, l| columns[l][i])
        };
        let shed_on_loads: Vec<DMatrix<f64>> = (0..wake_rows)
            .map(|r| strips_block(r, &jacobians.circulation) + &wake_loads[r])
            .collect();
        let shed_on_rate_loads: Vec<DMatrix<f64>> = (0..wake_rows)
            .map(|r| strips_block(r, &jacobians.circulation_rate))
            .collect();
        let te_rows: Vec<usize> = strips.iter().map(|s| s.trailing_edge_ring).collect();
        // A0^-1 N: the circulation per unit upward gust at each control point.
        let wash: Vec<Vec<f64>> = (0..nb)
            .into_par_iter()
            .map(|k| {
                let mut column = vec![0.0; nb];
                column[k] = -placed.normals[k][2];
                influence.solve(&mut column);
                column
            })
            .collect();
        let wash_columns = DMatrix::from_fn(nb, nb, |i, k| wash[k][i]);
        let linearized = LinearizedLattice {
            coordinates: nq,
            strips: ns,
            wake_rows,
            reference_speed_m_s: config.freestream_m_s,
            reference_dt_s: travel_m / config.freestream_m_s,
            bound_rings: nb,
            shed_on_trailing_edge,
            shed_on_loads,
            shed_on_rate_loads,
            motion_on_trailing_edge: motion_columns.map(|m| m.select_rows(&te_rows)),
            motion_on_loads: motion_columns.map(|m| &jacobians.circulation * m),
            motion_on_rate_loads: motion_columns.map(|m| &jacobians.circulation_rate * m),
            direct_loads: jacobians.direct,
            wash_on_trailing_edge: wash_columns.select_rows(&te_rows),
            wash_on_loads: &jacobians.circulation * &wash_columns,
            wash_on_rate_loads: &jacobians.circulation_rate * &wash_columns,
            control_points: placed.control_points.clone(),
            timings: BuildTimings {
                influence_s,
                solves_s,
                loads_s: clock.elapsed().as_secs_f64(),
            },
        };
        Ok(linearized)
    }

    /// Number of generalized coordinates.
    pub fn coordinates(&self) -> usize {
        self.coordinates
    }

    /// Bound rings, trailing-edge strips and wake rows of the lattice.
    pub fn sizes(&self) -> (usize, usize, usize) {
        (self.bound_rings, self.strips, self.wake_rows)
    }

    /// The speed the lattice was built at (m/s).
    pub fn reference_speed_m_s(&self) -> f64 {
        self.reference_speed_m_s
    }

    /// The time step at `speed_m_s` (s): the build's free-stream travel per step over the speed.
    pub fn time_step_s(&self, speed_m_s: f64) -> f64 {
        self.reference_dt_s * self.reference_speed_m_s / speed_m_s
    }

    /// Wall time of the build's parts.
    pub fn timings(&self) -> BuildTimings {
        self.timings
    }

    /// Number of outputs: the generalized forces, then [`ROOT_LOAD_OUTPUTS`] root loads.
    pub fn outputs(&self) -> usize {
        self.coordinates + ROOT_LOAD_OUTPUTS
    }

    /// The bound control points of the reference placement (m, inertial), ring by ring: where
    /// the gust input of [`DiscreteStateSpace::b_gust`] is sampled.
    pub fn control_points(&self) -> &[[f64; 3]] {
        &self.control_points
    }

    /// The generalized aerodynamic forces per unit amplitude of a motion q(t) = q_hat z^n at
    /// `speed_m_s`, whose rates are qdot = `rate_per_q` q (s for a continuous exponential
    /// motion exp(s t) with z = exp(s dt)): column j is Q (N or N m) for q_hat = e_j.
    pub fn generalized_forces(
        &self,
        z: C64,
        speed_m_s: f64,
        rate_per_q: C64,
    ) -> Result<DMatrix<C64>, VlmError> {
        Ok(self
            .transfer(z, speed_m_s, rate_per_q)?
            .rows(0, self.coordinates)
            .into_owned())
    }

    /// Every output (generalized forces, root shear and bending) per unit amplitude of the
    /// motion of [`LinearizedLattice::generalized_forces`].
    pub fn transfer(
        &self,
        z: C64,
        speed_m_s: f64,
        rate_per_q: C64,
    ) -> Result<DMatrix<C64>, VlmError> {
        let ns = self.strips;
        let scale = C64::from(speed_m_s / self.reference_speed_m_s);
        let dt = self.time_step_s(speed_m_s);
        let z_inv = z.inv();
        if !(z_inv.re.is_finite() && z_inv.im.is_finite()) {
            return Err(VlmError::InvalidInput(format!(
                "z = {z} has no finite inverse"
            )));
        }
        let complex = |m: &DMatrix<f64>| m.map(C64::from);
        let mut on_te = DMatrix::<C64>::zeros(ns, ns);
        let mut on_loads = DMatrix::<C64>::zeros(self.outputs(), ns);
        let mut on_rate_loads = DMatrix::<C64>::zeros(self.outputs(), ns);
        let mut power = z_inv;
        for r in 0..self.wake_rows {
            on_te += complex(&self.shed_on_trailing_edge[r]) * power;
            on_loads += complex(&self.shed_on_loads[r]) * power;
            on_rate_loads += complex(&self.shed_on_rate_loads[r]) * power;
            power *= z_inv;
        }
        let motion = self.motion_on_trailing_edge.combine(scale, rate_per_q);
        let shed = (DMatrix::<C64>::identity(ns, ns) - on_te)
            .lu()
            .solve(&motion)
            .ok_or_else(|| {
                VlmError::Singular(format!(
                    "the wake's trailing-edge system is singular at z = {z}"
                ))
            })?;
        let circulation_loads = self.motion_on_loads.combine(scale, rate_per_q) + on_loads * &shed;
        let rate_loads =
            self.motion_on_rate_loads.combine(scale, rate_per_q) + on_rate_loads * &shed;
        let rate = (C64::from(3.0) - z_inv * 4.0 + z_inv * z_inv) / (2.0 * dt);
        Ok(circulation_loads * scale
            + rate_loads * rate
            + self.direct_loads.combine(scale * scale, scale * rate_per_q))
    }

    /// The discrete-time state space of the aerodynamics at `speed_m_s` (see
    /// [`DiscreteStateSpace`]); its transfer function C (zI - A)^-1 B + D is what
    /// [`LinearizedLattice::transfer`] evaluates in closed form.
    pub fn state_space(&self, speed_m_s: f64) -> DiscreteStateSpace {
        let (nq, ns, rows, no) = (
            self.coordinates,
            self.strips,
            self.wake_rows,
            self.outputs(),
        );
        let nw = rows * ns;
        let n = nw + 2 * no;
        let (g1, g2) = (nw, nw + no);
        let scale = speed_m_s / self.reference_speed_m_s;
        let dt = self.time_step_s(speed_m_s);
        let (c0, c1, c2) = (1.5 / dt, 2.0 / dt, 0.5 / dt);
        let mut a = DMatrix::zeros(n, n);
        let mut c = DMatrix::zeros(no, n);
        for r in 0..rows {
            let cols = r * ns;
            a.view_mut((0, cols), (ns, ns))
                .copy_from(&self.shed_on_trailing_edge[r]);
            a.view_mut((g1, cols), (no, ns))
                .copy_from(&self.shed_on_rate_loads[r]);
            c.view_mut((0, cols), (no, ns))
                .copy_from(&(&self.shed_on_loads[r] * scale + &self.shed_on_rate_loads[r] * c0));
            if r + 1 < rows {
                a.view_mut(((r + 1) * ns, cols), (ns, ns))
                    .fill_with_identity();
            }
        }
        a.view_mut((g2, g1), (no, no)).fill_with_identity();
        c.view_mut((0, g1), (no, no))
            .copy_from(&(DMatrix::identity(no, no) * -c1));
        c.view_mut((0, g2), (no, no))
            .copy_from(&(DMatrix::identity(no, no) * c2));
        // An input that makes circulation: its trailing-edge part enters the newest wake row,
        // its rate loads the rate history, and its loads the output directly.
        let input = |te: &DMatrix<f64>, loads: &DMatrix<f64>, rate_loads: &DMatrix<f64>| {
            let columns = te.ncols();
            let mut b = DMatrix::zeros(n, columns);
            b.view_mut((0, 0), (ns, columns)).copy_from(te);
            b.view_mut((g1, 0), (no, columns)).copy_from(rate_loads);
            (b, loads * scale + rate_loads * c0)
        };
        let (b_q, d_q) = input(
            &(&self.motion_on_trailing_edge.position * scale),
            &(&self.motion_on_loads.position * scale),
            &(&self.motion_on_rate_loads.position * scale),
        );
        let (b_qdot, d_qdot) = input(
            &self.motion_on_trailing_edge.rate,
            &self.motion_on_loads.rate,
            &self.motion_on_rate_loads.rate,
        );
        let (b_gust, d_gust) = input(
            &self.wash_on_trailing_edge,
            &self.wash_on_loads,
            &self.wash_on_rate_loads,
        );
        let mut b = DMatrix::zeros(n, 2 * nq);
        b.view_mut((0, 0), (n, nq)).copy_from(&b_q);
        b.view_mut((0, nq), (n, nq)).copy_from(&b_qdot);
        let mut d = DMatrix::zeros(no, 2 * nq);
        d.view_mut((0, 0), (no, nq))
            .copy_from(&(d_q + &self.direct_loads.position * (scale * scale)));
        d.view_mut((0, nq), (no, nq))
            .copy_from(&(d_qdot + &self.direct_loads.rate * scale));
        DiscreteStateSpace {
            a,
            b,
            c,
            d,
            b_gust,
            d_gust,
            dt_s: dt,
        }
    }
}

/// The steady state the lattice is linearized about: the wing placed at `q` at rest, carrying the
/// bound circulations `gamma`.
#[derive(Clone, Copy)]
struct Reference<'a> {
    config: &'a UvlmConfig,
    body: &'a BodyLattice,
    basis: &'a ShapeBasis,
    q: &'a [f64],
    placed: &'a Placed,
    gamma: &'a [f64],
}

/// The loads' Jacobians about the reference, and the no-penetration condition's dependence on the
/// motion (the right-hand sides whose solves give the circulation per unit motion).
struct LoadJacobians<'a> {
    reference: Reference<'a>,
    /// Whether the reference carries circulation (else the induced-velocity and geometric terms of
    /// the loads vanish identically).
    loaded: bool,
    /// L_G: generalized forces per unit bound circulation, coordinates x rings.
    circulation: DMatrix<f64>,
    /// L_rate: per unit dGamma/dt.
    circulation_rate: DMatrix<f64>,
    /// R_q, R_qd: the no-penetration right-hand side per unit motion, rings x coordinates.
    motion_on_circulation: MotionPair,
    /// L_q, L_qd.
    direct: MotionPair,
}

impl<'a> LoadJacobians<'a> {
    fn new(reference: Reference<'a>, wakes: &[WakeSheet], travel_m: f64) -> Result<Self, VlmError> {
        let Reference {
            config,
            body,
            basis,
            q: reference_q,
            placed,
            gamma: gamma0,
        } = reference;
        let nb = body.ring_count();
        let nq = basis.len();
        let n_out = nq + ROOT_LOAD_OUTPUTS;
        let threshold = NEGLIGIBLE_CIRCULATION * config.freestream_m_s * body.reference_chord_m;
        let loaded = gamma0.iter().any(|g| g.abs() > threshold);
        let reference_grids = lattice_grids(config, body, placed, gamma0, wakes);
        let velocity0 = leg_relative_velocity(
            config,
            body,
            &placed.view(),
            &reference_grids,
            Sources::Grids(&[]),
        );
        let zeros = vec![0.0; nb];
        let forces = |gamma: &[f64], rate: &[f64], velocity: &[[f64; 3]]| -> Vec<f64> {
            let view = placed.view();
            let loads = compute_loads(
                config,
                body,
                basis,
                &view,
                gamma,
                rate,
                velocity,
                reference_q,
            );
            outputs_of(config, body, &loads.0)
        };
        let unit_columns = |f: &(dyn Fn(&[f64]) -> Vec<f64> + Sync)| -> DMatrix<f64> {
            let columns: Vec<Vec<f64>> = (0..nb)
                .into_par_iter()
                .map(|k| {
                    let mut unit = vec![0.0; nb];
                    unit[k] = 1.0;
                    f(&unit)
                })
                .collect();
            DMatrix::from_fn(n_out, nb, |i, k| columns[k][i])
        };
        let mut circulation = unit_columns(&|unit| forces(unit, &zeros, &velocity0));
        let circulation_rate = unit_columns(&|unit| forces(&zeros, unit, &velocity0));
        let mut jacobians = LoadJacobians {
            reference,
            loaded,
            circulation: DMatrix::zeros(n_out, nb),
            circulation_rate,
            motion_on_circulation: MotionPair {
                position: DMatrix::zeros(nb, nq),
                rate: DMatrix::zeros(nb, nq),
            },
            direct: MotionPair {
                position: DMatrix::zeros(n_out, nq),
                rate: DMatrix::zeros(n_out, nq),
            },
        };
        if loaded {
            // The legs' velocity induced by each bound ring, weighted by the reference's leg
            // circulations.
            let layouts = &body.surfaces;
            let rings: Vec<[[f64; 3]; 4]> = layouts
                .iter()
                .flat_map(|l| {
                    (0..l.chordwise).flat_map(move |i| {
                        (0..l.spanwise).map(move |j| {
                            let node = |i, j| placed.vortex_nodes[l.node(i, j)];
                            [
                                node(i, j),
                                node(i, j + 1),
                                node(i + 1, j + 1),
                                node(i + 1, j),
                            ]
                        })
                    })
                })
                .collect();
            circulation += jacobians.induced_loads(&rings);
        }
        jacobians.circulation = circulation;
        jacobians.motion_on_circulation =
            jacobians.motion_derivatives(wakes, travel_m, |_, placed, grids| {
                no_penetration_rhs(config, body, placed, Sources::Grids(grids))
            })?;
        if loaded {
            jacobians.direct =
                jacobians.motion_derivatives(wakes, travel_m, |q, placed, grids| {
                    let velocity = leg_relative_velocity(
                        config,
                        body,
                        &placed.view(),
                        grids,
                        Sources::Grids(&[]),
                    );
                    let view = placed.view();
                    let loads =
                        compute_loads(config, body, basis, &view, gamma0, &zeros, &velocity, q);
                    outputs_of(config, body, &loads.0)
                })?;
        }
        Ok(jacobians)
    }

    /// Generalized forces per unit circulation of each ring in `rings` through the velocity it
    /// induces at the legs of the reference's circulation (coordinates x rings).
    fn induced_loads(&self, rings: &[[[f64; 3]; 4]]) -> DMatrix<f64> {
        let Reference {
            config,
            body,
            basis,
            q,
            placed,
            gamma,
        } = self.reference;
        let view = placed.view();
        let free = leg_relative_velocity(config, body, &view, &[], Sources::Grids(&[]));
        let zeros = vec![0.0; gamma.len()];
        let columns: Vec<Vec<f64>> = rings
            .par_iter()
            .map(|corners| {
                let nodes = [corners[0], corners[1], corners[3], corners[2]];
                let grid = VortexGrid::from_rings(&nodes, 2, 1, &[1.0], false);
                let grids = with_mirror_images(config, vec![grid]);
                let induced: Vec<[f64; 3]> =
                    leg_relative_velocity(config, body, &view, &grids, Sources::Grids(&[]))
                        .iter()
                        .zip(&free)
                        .map(|(v, f)| [v[0] - f[0], v[1] - f[1], v[2] - f[2]])
                        .collect();
                let loads = compute_loads(config, body, basis, &view, gamma, &zeros, &induced, q);
                outputs_of(config, body, &loads.0)
            })
            .collect();
        DMatrix::from_fn(columns[0].len(), rings.len(), |i, k| columns[k][i])
    }

    /// L_w,r for each wake row: generalized forces per unit circulation of the row's rings
    /// (coordinates x strips); zero for a reference without circulation.
    fn wake_ring_loads(
        &self,
        strips: &[ShedStrip],
        rows: usize,
        ring: impl Fn(usize, &ShedStrip) -> [[f64; 3]; 4],
    ) -> Vec<DMatrix<f64>> {
        let n_out = self.reference.basis.len() + ROOT_LOAD_OUTPUTS;
        (0..rows)
            .map(|r| {
                if self.loaded {
                    let rings: Vec<[[f64; 3]; 4]> = strips.iter().map(|s| ring(r, s)).collect();
                    self.induced_loads(&rings)
                } else {
                    DMatrix::zeros(n_out, strips.len())
                }
            })
            .collect()
    }

    /// Derivatives of `f(q, placed, grids)` with respect to q (central differences) and qdot (exact:
    /// the placement is linear in the rates), the lattice placed at the reference plus the
    /// perturbation and the grids those of the reference circulations, the wake frozen.
    fn motion_derivatives(
        &self,
        wakes: &[WakeSheet],
        travel_m: f64,
        f: impl Fn(&[f64], &Placed, &[VortexGrid]) -> Vec<f64>,
    ) -> Result<MotionPair, VlmError> {
        let Reference {
            config,
            body,
            basis,
            q: reference_q,
            gamma: gamma0,
            ..
        } = self.reference;
        let nq = basis.len();
        let chord = body.reference_chord_m;
        let displacements = basis.virtual_displacements(config, body, reference_q);
        let evaluate = |q: &[f64], qdot: &[f64]| -> Result<Vec<f64>, VlmError> {
            let placed = place(config, basis, body, q, qdot, Some(travel_m))?;
            let grids = lattice_grids(config, body, &placed, gamma0, wakes);
            Ok(f(q, &placed, &grids))
        };
        let zeros = vec![0.0; nq];
        let at_rest = evaluate(reference_q, &zeros)?;
        let mut columns_q = Vec::with_capacity(nq);
        let mut columns_qdot = Vec::with_capacity(nq);
        for j in 0..nq {
            let reach = displacements[j]
                .iter()
                .map(|d| d.iter().fold(0.0f64, |m, x| m.max(x.abs())))
                .fold(0.0f64, f64::max)
                / chord;
            let step = DIFFERENCE_REACH / reach.max(f64::MIN_POSITIVE);
            let mut plus = reference_q.to_vec();
            let mut minus = plus.clone();
            plus[j] += step;
            minus[j] -= step;
            let (up, down) = (evaluate(&plus, &zeros)?, evaluate(&minus, &zeros)?);
            columns_q.push(
                up.iter()
                    .zip(&down)
                    .map(|(u, d)| (u - d) / (2.0 * step))
                    .collect::<Vec<f64>>(),
            );
            let mut unit = zeros.clone();
            unit[j] = 1.0;
            let moving = evaluate(reference_q, &unit)?;
            columns_qdot.push(
                moving
                    .iter()
                    .zip(&at_rest)
                    .map(|(m, r)| m - r)
                    .collect::<Vec<f64>>(),
            );
        }
        let rows = at_rest.len();
        let matrix = |columns: &[Vec<f64>]| DMatrix::from_fn(rows, nq, |i, j| columns[j][i]);
        Ok(MotionPair {
            position: matrix(&columns_q),
            rate: matrix(&columns_qdot),
        })
    }
}
