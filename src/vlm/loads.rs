//! Loads from the unsteady Bernoulli equation.
//!
//! The pressure jump across a ring is split, as in the unsteady Bernoulli equation, into a
//! convective part and the dGamma/dt part. The convective part is evaluated as the
//! Kutta-Joukowski force rho Gamma_net (V x l) on every bound segment with its net circulation and
//! the local relative velocity V (free stream + induced by all vorticity - wing motion) at its
//! midpoint; this is the convective Bernoulli term integrated over the panels, and it carries the
//! leading-edge suction and so the induced drag. The segment that closes the last rings, the
//! newest shed vortex, is not on the wing: it left the trailing edge with the flow and carries no
//! force. The unsteady part, rho dGamma/dt A n, acts where the panel's vorticity is lumped, on the
//! ring's leading segment (the panel's quarter line), as in the 2-D lumped-vortex method (Katz &
//! Plotkin, 13.8); at the ring centre it would shift the added-mass loads a half panel aft, which
//! costs the pitching moment about 12 % on 16 chordwise rings.

use super::config::UvlmConfig;
use super::geometry::vec3::{add, cross, dot, norm, scale, sub};
use super::geometry::BodyLattice;
use super::kernel::{Precision, VortexGrid};
use super::kinematics::ShapeBasis;
use super::treecode::{add_lattice_velocity, add_sources_velocity, Sources};
use serde::{Deserialize, Serialize};

/// Aerodynamic loads at the current time.
///
/// Coefficients use the dynamic pressure q = rho U^2 / 2 and the reference area S of surface 0
/// (mirror image included) and its mean geometric chord c. Pitching moments are positive nose up
/// (about +y). With a symmetry plane, totals are those of the whole mirrored configuration.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Loads {
    /// Lift coefficient: force along inertial z (normal to the free stream) / (q S).
    pub cl: f64,
    /// Induced-drag coefficient: force along the free stream / (q S) (near field).
    pub cdi: f64,
    /// Pitching-moment coefficient about the basis pivot (the elastic axis at the root, z = 0,
    /// as moved by the motion) / (q S c).
    pub cm: f64,
    /// Total aerodynamic force (N, inertial), whole configuration.
    pub force_n: [f64; 3],
    /// Spanwise position of each strip centre (m, body frame, undeformed), surface by surface.
    pub strip_y_m: Vec<f64>,
    /// Sectional normal-force coefficient of each strip: force along the strip's mean normal per
    /// unit span / (q c_strip).
    pub strip_cn: Vec<f64>,
    /// Sectional lift coefficient of each strip: inertial z force per unit span / (q c_strip).
    pub strip_cl: Vec<f64>,
    /// Sectional pitching-moment coefficient of each strip about the elastic axis at the strip
    /// (nose up) per unit span / (q c_strip^2).
    pub strip_cm: Vec<f64>,
    /// Generalized forces Q_i: virtual work of the aerodynamic loads per unit q_i (N for heave-like,
    /// N m for twist-like coordinates). Rigid basis: whole wing, Q_1 vertical force (N, up),
    /// Q_2 moment about the elastic axis (N m, nose up). Modal basis: the one semispan modeled.
    pub generalized_forces: Vec<f64>,
}

/// The placed bound lattice: what the loads need of the wing at this instant.
pub struct PlacedView<'a> {
    /// Ring nodes (m, inertial).
    pub nodes: &'a [[f64; 3]],
    /// Node velocities (m/s).
    pub node_velocity: &'a [[f64; 3]],
    /// Ring centres (m).
    pub control_points: &'a [[f64; 3]],
    /// Ring unit normals.
    pub normals: &'a [[f64; 3]],
    /// Ring areas (m^2).
    pub areas: &'a [f64],
}

/// One bound segment with the panel it is booked to. Its net circulation is that of the ring
/// `plus` minus that of the ring `minus` (either may be absent).
struct Leg {
    a: usize,
    b: usize,
    plus: Option<usize>,
    minus: Option<usize>,
    panel: usize,
}

impl Leg {
    /// Net circulation of the segment (m^2/s) for the ring circulations `gamma`.
    fn circulation(&self, gamma: &[f64]) -> f64 {
        let of = |ring: Option<usize>| ring.map_or(0.0, |k| gamma[k]);
        of(self.plus) - of(self.minus)
    }
}

/// Wake ring rows next to the trailing edge whose induced velocity at the legs is always summed
/// in double precision (see [`leg_relative_velocity`]): the newest row's edges end on the trailing
/// edge and the next rows lie within a few panels of it; older rows are far from every leg.
pub const NEAR_WAKE_RINGS: usize = 4;

/// The flow velocity relative to the wing (m/s, inertial) at the midpoint of every bound leg, in
/// the order the loads book them: free stream, minus the wing's motion, plus what `near` and
/// `far` induce. `near` (the bound rings and the [`NEAR_WAKE_RINGS`] newest wake rows) is summed
/// in double precision; `far` (the older wake and the mirror images, which no leg's midpoint
/// lies on) in [`UvlmConfig::summation_precision`]. The loads
/// are linear in this velocity for given circulations, which the linearized lattice uses.
pub fn leg_relative_velocity(
    config: &UvlmConfig,
    body: &BodyLattice,
    placed: &PlacedView<'_>,
    near: &[VortexGrid],
    far: Sources<'_>,
) -> Vec<[f64; 3]> {
    let legs = bound_legs(body);
    let midpoints: Vec<[f64; 3]> = legs
        .iter()
        .map(|l| scale(add(placed.nodes[l.a], placed.nodes[l.b]), 0.5))
        .collect();
    let mut velocity: Vec<[f64; 3]> = legs
        .iter()
        .map(|l| {
            let body_v = scale(
                add(placed.node_velocity[l.a], placed.node_velocity[l.b]),
                0.5,
            );
            sub([config.freestream_m_s, 0.0, 0.0], body_v)
        })
        .collect();
    // Double precision near: each leg's midpoint lies on its own segment and, at the trailing
    // edge, on the wake's first edge, where single precision's rounding of r1 x r2 (about 1e-7
    // of |r|^2) would come back multiplied by 1 / r_c^2 instead of vanishing.
    add_lattice_velocity(config, Precision::Double, near, &midpoints, &mut velocity);
    let precision = config.summation_precision();
    add_sources_velocity(config, precision, far, &midpoints, &mut velocity);
    velocity
}

/// Loads and per-ring pressure jumps (Pa, positive when the force points along the normal), from
/// the legs' relative velocity (m/s, [`leg_relative_velocity`]) and the circulations.
#[allow(clippy::too_many_arguments)]
pub fn compute_loads(
    config: &UvlmConfig,
    body: &BodyLattice,
    basis: &ShapeBasis,
    placed: &PlacedView<'_>,
    gamma: &[f64],
    gamma_rate: &[f64],
    velocity: &[[f64; 3]],
    q: &[f64],
) -> (Loads, Vec<f64>) {
    let rho = config.density_kg_m3;
    let legs = bound_legs(body);
    let midpoints: Vec<[f64; 3]> = legs
        .iter()
        .map(|l| scale(add(placed.nodes[l.a], placed.nodes[l.b]), 0.5))
        .collect();

    let n_rings = body.ring_count();
    let mut panel_force = vec![[0.0; 3]; n_rings];
    let mut panel_moment = vec![[0.0; 3]; n_rings];
    let leg_forces: Vec<[f64; 3]> = legs
        .iter()
        .zip(velocity)
        .map(|(l, v)| {
            scale(
                cross(*v, sub(placed.nodes[l.b], placed.nodes[l.a])),
                rho * l.circulation(gamma),
            )
        })
        .collect();
    for ((l, f), mid) in legs.iter().zip(&leg_forces).zip(&midpoints) {
        panel_force[l.panel] = add(panel_force[l.panel], *f);
        panel_moment[l.panel] = add(panel_moment[l.panel], cross(*mid, *f));
    }
    let unsteady_forces: Vec<[f64; 3]> = (0..n_rings)
        .map(|p| scale(placed.normals[p], rho * gamma_rate[p] * placed.areas[p]))
        .collect();
    let lumped_at = leading_segment_midpoints(body, placed.nodes);
    for (p, f) in unsteady_forces.iter().enumerate() {
        panel_force[p] = add(panel_force[p], *f);
        panel_moment[p] = add(panel_moment[p], cross(lumped_at[p], *f));
    }
    let pressure_jump: Vec<f64> = (0..n_rings)
        .map(|p| dot(panel_force[p], placed.normals[p]) / placed.areas[p])
        .collect();

    let q_dyn = config.dynamic_pressure_pa();
    let mirror = if config.symmetry { 2.0 } else { 1.0 };
    let phi = config.static_angle_rad;
    let zero_rates = vec![0.0; q.len()];
    let place_axis = |y: f64, axis_z: f64, elastic: bool| {
        basis
            .place_point(
                basis.axis_point(y, axis_z),
                axis_z,
                elastic,
                phi,
                q,
                &zero_rates,
            )
            .0
    };
    let total_force = panel_force.iter().fold([0.0; 3], |s, f| add(s, *f));
    let total_moment_origin = panel_moment.iter().fold([0.0; 3], |s, m| add(s, *m));
    let pivot = basis.pivot();
    let pivot_now = basis.place_point(pivot, 0.0, true, phi, q, &zero_rates).0;
    let total_moment = sub(total_moment_origin, cross(pivot_now, total_force));
    let s_ref = body.reference_area_m2;
    let c_ref = body.reference_chord_m;

    let mut loads = Loads {
        cl: mirror * total_force[2] / (q_dyn * s_ref),
        cdi: mirror * total_force[0] / (q_dyn * s_ref),
        cm: mirror * total_moment[1] / (q_dyn * s_ref * c_ref),
        force_n: [mirror * total_force[0], 0.0, mirror * total_force[2]],
        ..Loads::default()
    };
    if !config.symmetry {
        loads.force_n[1] = total_force[1];
    }
    for strip in &body.strips {
        let layout = &body.surfaces[strip.surface];
        let rings = (0..layout.chordwise).map(|i| layout.ring(i, strip.column));
        let (mut force, mut moment, mut normal) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        for p in rings {
            force = add(force, panel_force[p]);
            moment = add(moment, panel_moment[p]);
            normal = add(normal, scale(placed.normals[p], placed.areas[p]));
        }
        let root = layout.node(0, strip.column);
        let axis_z = 0.5 * (body.axis_z_m[root] + body.axis_z_m[root + 1]);
        let axis = place_axis(strip.y_m, axis_z, layout.elastic);
        let moment_axis = sub(moment, cross(axis, force));
        let normal = scale(normal, 1.0 / norm(normal));
        let per_span = q_dyn * strip.area_m2;
        loads.strip_y_m.push(strip.y_m);
        loads.strip_cn.push(dot(force, normal) / per_span);
        loads.strip_cl.push(force[2] / per_span);
        loads
            .strip_cm
            .push(moment_axis[1] / (per_span * strip.chord_m));
    }

    let displacements = basis.virtual_displacements(config, body, q);
    let factor = if basis.forces_include_mirror() {
        mirror
    } else {
        1.0
    };
    loads.generalized_forces = displacements
        .iter()
        .map(|d| {
            let on_legs: f64 = legs
                .iter()
                .zip(&leg_forces)
                .map(|(l, f)| dot(*f, scale(add(d[l.a], d[l.b]), 0.5)))
                .sum();
            let on_rings: f64 = body
                .surfaces
                .iter()
                .flat_map(|layout| {
                    (0..layout.chordwise)
                        .flat_map(move |i| (0..layout.spanwise).map(move |j| (layout, i, j)))
                })
                .map(|(layout, i, j)| {
                    let lumped_at = scale(add(d[layout.node(i, j)], d[layout.node(i, j + 1)]), 0.5);
                    dot(unsteady_forces[layout.ring(i, j)], lumped_at)
                })
                .sum();
            factor * (on_legs + on_rings)
        })
        .collect();
    (loads, pressure_jump)
}

/// Midpoint of every ring's leading segment (m), ring by ring: where the panel's vorticity is
/// lumped.
fn leading_segment_midpoints(body: &BodyLattice, nodes: &[[f64; 3]]) -> Vec<[f64; 3]> {
    body.surfaces
        .iter()
        .flat_map(|layout| {
            (0..layout.chordwise).flat_map(move |i| {
                (0..layout.spanwise).map(move |j| {
                    scale(
                        add(nodes[layout.node(i, j)], nodes[layout.node(i, j + 1)]),
                        0.5,
                    )
                })
            })
        })
        .collect()
}

/// Every bound segment on the wing once, with the rings whose circulations it carries, booked to
/// one panel: each ring's leading and root-side segments, plus the tip-side segment of tip rings.
/// The segments closing the trailing-edge rings (bound ring minus newest wake ring) are the newest
/// shed vortex and carry no force.
fn bound_legs(body: &BodyLattice) -> Vec<Leg> {
    let mut legs = Vec::with_capacity(2 * body.ring_count() + body.surfaces.len() * 16);
    for layout in &body.surfaces {
        let (m, n) = (layout.chordwise, layout.spanwise);
        for i in 0..m {
            for j in 0..n {
                let p = layout.ring(i, j);
                legs.push(Leg {
                    a: layout.node(i, j),
                    b: layout.node(i, j + 1),
                    plus: Some(p),
                    minus: (i > 0).then(|| layout.ring(i - 1, j)),
                    panel: p,
                });
                let left = match j {
                    0 if layout.root_on_symmetry_plane => Some(p),
                    0 => None,
                    _ => Some(layout.ring(i, j - 1)),
                };
                legs.push(Leg {
                    a: layout.node(i, j),
                    b: layout.node(i + 1, j),
                    plus: left,
                    minus: Some(p),
                    panel: p,
                });
                if j + 1 == n {
                    legs.push(Leg {
                        a: layout.node(i, n),
                        b: layout.node(i + 1, n),
                        plus: Some(p),
                        minus: None,
                        panel: p,
                    });
                }
            }
        }
    }
    legs
}
