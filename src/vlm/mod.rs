//! The general unsteady vortex-lattice method (Strganac & Mook, section "Unsteady Vortex-lattice
//! Method"; Konstadinopoulos et al.).
//!
//! Lifting surfaces are lattices of closed vortex rings of constant circulation (the bound
//! lattice); the Kutta condition is imposed by shedding the trailing-edge vorticity into a wake of
//! vortex rings (the free lattice) whose nodes move with the local fluid velocity (eq. 2) or with
//! the free stream. Loads come from the unsteady Bernoulli equation, including the dGamma/dt term.
//!
//! Frames and units: SI throughout. The solver works in an inertial frame whose free stream is
//! `U x`, x downstream, y spanwise (root at y = 0), z up. The static angle of attack is applied as
//! a nose-up rotation of the wing (not of the free stream), so lift is the z component and
//! induced drag the x component of the aerodynamic force.
//!
//! Module map:
//! - [`config`]: the case description ([`UvlmConfig`], [`SurfaceSpec`]).
//! - [`geometry`]: planform, camber, spacing, and the bound vortex-ring lattice built from them.
//! - [`kernel`]: the Biot-Savart law for straight segments with a regularized core (the hot loop).
//! - [`kinematics`]: how generalized coordinates move the lattice ([`ShapeBasis`]).
//! - [`gust`]: the atmosphere: a vertical gust frozen in the air ([`gust::GustField`]).
//! - [`wake`]: the free lattice: shedding, convection, truncation.
//! - [`shedding`]: where the newest shed vortex line lies for a given step.
//! - [`loads`]: pressure jumps, sectional and total coefficients, generalized forces.
//! - [`root_loads`]: wing-root shear and bending moment.
//! - [`solver`]: steady and unsteady solutions ([`UnsteadySolver`]).
//! - [`treecode`]: the same sum for large wakes in O(N log N), to a relative tolerance.
//! - [`trefftz`]: induced drag in the Trefftz plane, for steady validation.
//! - [`nondim`]: the paper's nondimensionalization.
//! - [`validation`]: the validation suite against the classical references.

mod aligned;
pub mod config;
pub mod geometry;
pub mod gust;
pub mod kernel;
pub mod kinematics;
mod linalg;
pub mod linear;
pub mod loads;
pub mod nondim;
pub mod root_loads;
pub mod shedding;
pub mod solver;
mod step_fields;
pub mod treecode;
pub mod trefftz;
pub mod validation;

pub mod wake;

pub use config::{ChordDistribution, Spacing, SurfaceSpec, UvlmConfig, WakeModel, WakeSummation};
pub use gust::{GustField, GustHistory, GustShape, Turbulence};
pub use kinematics::ShapeBasis;
pub use loads::Loads;
pub use nondim::Nondimensionalization;
pub use root_loads::RootLoads;
pub use solver::{LatticeGrid, SteadyStart, UnsteadySolver};

/// Why the vortex-lattice solver refused a case or a step.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VlmError {
    /// A configuration value is out of range or not finite; names the field and the value.
    #[error("invalid configuration: {0}")]
    InvalidConfig(String),
    /// The lattice is degenerate: zero chord or span, zero panels, crossed or collapsed panels.
    #[error("degenerate geometry: {0}")]
    DegenerateGeometry(String),
    /// An input to a step (q, qdot, dt) is not finite or out of range.
    #[error("invalid input: {0}")]
    InvalidInput(String),
    /// The wake blew up: an induced velocity or a node position became non-finite.
    #[error("wake blew up: {0}")]
    WakeBlowUp(String),
    /// The influence matrix is singular (the lattice cannot carry independent circulations).
    #[error("singular influence matrix: {0}")]
    Singular(String),
}
