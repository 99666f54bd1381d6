//! FMI 2.0 Co-Simulation: the model trait, the exported C ABI, and the importer.

pub mod doc_tables;
pub mod export;
pub mod import;
pub mod model;
pub mod package;
