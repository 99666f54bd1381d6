//! Co-simulation: units, systems, the predictor-corrector master and SSP system files.
//!
//! - [`unit`](mod@unit): the [`CoSimUnit`] trait and [`ModelUnit`], an in-process
//!   [`crate::fmi::model::Model`] driven without FMI;
//! - [`fmu_unit`]: [`FmuUnit`], an imported FMU as a unit;
//! - [`system`]: units, connections and parameter values, checked before a run;
//! - [`cosim`]: the [`Master`] (strong coupling with Aitken or IQN-ILS, loose Jacobi or
//!   Gauss-Seidel);
//! - [`accel`]: the fixed-point accelerators;
//! - [`ssp`]: reading SSP 1.0 `.ssd` files into a [`System`].

pub mod accel;
pub mod cosim;
pub mod default_case;
pub mod fmu_unit;
pub mod session;
pub mod shipped;
pub mod ssp;
pub mod system;
pub mod unit;

pub use accel::Acceleration;
pub use cosim::{Coupling, Master, MasterError, MasterOptions, Observer, RunSummary, StepRecord};
pub use fmu_unit::FmuUnit;
pub use system::{Connection, System, SystemError, Value, VariableRef};
pub use unit::{CoSimUnit, ModelUnit, UnitError};

#[cfg(test)]
mod tests;
