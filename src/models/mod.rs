//! The shipped models and the registry that maps a GUID to a model.
//!
//! Every model implements [`Model`]; the FMI export layer and `uvlm-fmu package` only ever see the
//! object-safe [`DynModel`] and the [`REGISTRY`]. Adding a model to every shipped FMU is one line
//! in [`REGISTRY`].

pub mod modal_wing;
pub mod pitch_plunge;
pub mod structural;
pub mod uvlm_aero;

use crate::fmi::model::{Model, ModelError, ModelInfo, StepError, ValueReference};
use std::any::Any;
use std::path::Path;

/// Every model shipped as an FMU, in the order `uvlm-fmu package` writes them.
pub static REGISTRY: &[RegisteredModel] = &[
    RegisteredModel::of::<uvlm_aero::UvlmAero>(),
    RegisteredModel::of::<pitch_plunge::PitchPlungeModel>(),
    RegisteredModel::of::<modal_wing::ModalWingModel>(),
];

/// Creates a boxed model instance given the FMU's resources folder (when known).
pub type InstantiateFn = fn(Option<&Path>) -> Result<Box<dyn DynModel>, ModelError>;

/// A model type in the registry: its static description and how to make an instance.
#[derive(Clone, Copy)]
pub struct RegisteredModel {
    /// The model's static description ([`Model::info`]).
    pub info: fn() -> ModelInfo,
    /// Create an instance with every variable at its start value ([`Model::instantiate`]).
    pub instantiate: InstantiateFn,
}

impl RegisteredModel {
    /// The registry entry of model type `M`.
    pub const fn of<M: Model>() -> Self {
        RegisteredModel {
            info: M::info,
            instantiate: instantiate_boxed::<M>,
        }
    }
}

fn instantiate_boxed<M: Model>(resources: Option<&Path>) -> Result<Box<dyn DynModel>, ModelError> {
    Ok(Box::new(M::instantiate(resources)?))
}

/// The registered model with this GUID, searched in `registry`.
pub fn find_by_guid<'a>(
    registry: &'a [RegisteredModel],
    guid: &str,
) -> Option<&'a RegisteredModel> {
    registry.iter().find(|m| (m.info)().guid == guid)
}

/// [`Model`] behind a pointer: what the FMI layer drives without knowing the model type.
///
/// Implemented for every `M: Model`; the state methods (clone, serialize) keep the concrete type
/// so that an FMU state restores bit for bit.
pub trait DynModel: Send + Any {
    /// See [`Model::set_real`].
    fn set_real(&mut self, vr: ValueReference, value: f64) -> Result<(), ModelError>;
    /// See [`Model::get_real`].
    fn get_real(&self, vr: ValueReference) -> Result<f64, ModelError>;
    /// See [`Model::set_integer`].
    fn set_integer(&mut self, vr: ValueReference, value: i32) -> Result<(), ModelError>;
    /// See [`Model::get_integer`].
    fn get_integer(&self, vr: ValueReference) -> Result<i32, ModelError>;
    /// See [`Model::set_boolean`].
    fn set_boolean(&mut self, vr: ValueReference, value: bool) -> Result<(), ModelError>;
    /// See [`Model::get_boolean`].
    fn get_boolean(&self, vr: ValueReference) -> Result<bool, ModelError>;
    /// See [`Model::set_string`].
    fn set_string(&mut self, vr: ValueReference, value: &str) -> Result<(), ModelError>;
    /// See [`Model::get_string`].
    fn get_string(&self, vr: ValueReference) -> Result<String, ModelError>;
    /// See [`Model::set_real_input_derivative`].
    fn set_real_input_derivative(
        &mut self,
        vr: ValueReference,
        order: u32,
        value: f64,
    ) -> Result<(), ModelError>;
    /// See [`Model::initialize`].
    fn initialize(&mut self, start_time: f64) -> Result<(), ModelError>;
    /// See [`Model::do_step`].
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), StepError>;
    /// See [`Model::take_warnings`].
    fn take_warnings(&mut self) -> Vec<String>;

    /// A complete copy of the state (an FMU state).
    fn clone_box(&self) -> Box<dyn DynModel>;
    /// The state as postcard bytes (the payload of a serialized FMU state).
    fn to_bytes(&self) -> Result<Vec<u8>, ModelError>;
    /// A model of the same type restored from [`DynModel::to_bytes`] output.
    fn restore_same_type(&self, bytes: &[u8]) -> Result<Box<dyn DynModel>, ModelError>;
}

impl<M: Model> DynModel for M {
    fn set_real(&mut self, vr: ValueReference, value: f64) -> Result<(), ModelError> {
        Model::set_real(self, vr, value)
    }
    fn get_real(&self, vr: ValueReference) -> Result<f64, ModelError> {
        Model::get_real(self, vr)
    }
    fn set_integer(&mut self, vr: ValueReference, value: i32) -> Result<(), ModelError> {
        Model::set_integer(self, vr, value)
    }
    fn get_integer(&self, vr: ValueReference) -> Result<i32, ModelError> {
        Model::get_integer(self, vr)
    }
    fn set_boolean(&mut self, vr: ValueReference, value: bool) -> Result<(), ModelError> {
        Model::set_boolean(self, vr, value)
    }
    fn get_boolean(&self, vr: ValueReference) -> Result<bool, ModelError> {
        Model::get_boolean(self, vr)
    }
    fn set_string(&mut self, vr: ValueReference, value: &str) -> Result<(), ModelError> {
        Model::set_string(self, vr, value)
    }
    fn get_string(&self, vr: ValueReference) -> Result<String, ModelError> {
        Model::get_string(self, vr)
    }
    fn set_real_input_derivative(
        &mut self,
        vr: ValueReference,
        order: u32,
        value: f64,
    ) -> Result<(), ModelError> {
        Model::set_real_input_derivative(self, vr, order, value)
    }
    fn initialize(&mut self, start_time: f64) -> Result<(), ModelError> {
        Model::initialize(self, start_time)
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), StepError> {
        Model::do_step(self, t, h)
    }
    fn take_warnings(&mut self) -> Vec<String> {
        Model::take_warnings(self)
    }
    fn clone_box(&self) -> Box<dyn DynModel> {
        Box::new(self.clone())
    }
    fn to_bytes(&self) -> Result<Vec<u8>, ModelError> {
        postcard::to_stdvec(self)
            .map_err(|e| ModelError::new(format!("cannot serialize the model state: {e}")))
    }
    fn restore_same_type(&self, bytes: &[u8]) -> Result<Box<dyn DynModel>, ModelError> {
        let (model, rest): (M, _) = postcard::take_from_bytes(bytes)
            .map_err(|e| ModelError::new(format!("model state payload is malformed: {e}")))?;
        if !rest.is_empty() {
            return Err(ModelError::new(format!(
                "model state payload has {} unexpected trailing bytes",
                rest.len()
            )));
        }
        Ok(Box::new(model))
    }
}
