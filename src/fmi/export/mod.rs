//! The generic FMI 2.0 Co-Simulation export layer: one C ABI for every [`Model`].
//!
//! - [`abi`]: the exported `fmi2*` functions (pointer checks, state machine, panics caught).
//! - [`instance`]: one instance: model, time, state machine, logger.
//! - [`phase`]: the FMI 2.0 Co-Simulation states and which call is allowed where.
//! - [`catalog`]: the variable table by value reference and who may set what, when.
//! - [`logger`]: messages through the environment's callback, log categories.
//! - [`fmu_state`]: saved and serialized FMU states (versioned format).
//! - [`uri`]: the `file:` URI of the resources folder.
//! - [`model_description`]: modelDescription.xml generated from [`ModelInfo`].
//!
//! [`Model`]: crate::fmi::model::Model
//! [`ModelInfo`]: crate::fmi::model::ModelInfo

pub mod abi;
pub mod catalog;
pub mod ffi;
pub mod fmu_state;
pub mod handles;
pub mod instance;
pub mod logger;
pub mod model_description;
pub mod phase;
pub mod uri;

#[cfg(test)]
pub(crate) mod tests;
