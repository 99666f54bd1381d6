//! uvlm-fmu: unsteady subsonic aeroelasticity after Strganac & Mook, packaged for co-simulation.
//!
//! The library is useful without the CLI:
//!
//! - [`vlm`]: the general unsteady vortex-lattice method (bound lattice, free wake, unsteady
//!   Bernoulli loads, generalized forces for mode shapes).
//! - [`structure`]: structural models (rigid wing on an elastic support, modal cantilevered wing)
//!   and the beam free-vibration solver that writes mode-set files.
//! - [`modeset`]: the mode-set file, the single description of a modal structure.
//! - [`fmi`]: the FMI 2.0 Co-Simulation layer: the [`fmi::model::Model`] trait every shipped
//!   model implements, the generic C ABI, packaging, and the importer for anyone's FMU.
//! - [`models`]: the shipped models (UvlmAero, PitchPlunge, ModalWing) on that trait.
//! - [`master`]: the predictor-corrector co-simulation master and SSP system files.
//! - [`analysis`]: static aeroelastic solution, flutter boundary, output (plots, CSV, VTK).
//! - [`benchmark`]: speed measurements behind `uvlm-fmu bench` (kernel rate, peer cases).
//! - [`error_line`]: one readable line for an error and its causes, each said once.
//!
//! Units are SI; axes x downstream, y spanwise (root at y = 0), z up; angles in radians.

pub mod analysis;
pub mod benchmark;
pub mod error_line;
pub mod fmi;
pub mod master;
pub mod models;
pub mod modeset;
pub mod output;
pub mod structure;
pub mod vlm;
