//! The issue-12 scenario in process: the rigid wing with a structure that declares
//! canInterpolateInputs="false" (as most exported FMUs do) must give the result of the
//! interpolating one: the master holds the step's mean of the loads, which is second order.

use std::path::Path;
use uvlm_fmu::fmi::import::description::DefaultExperiment;
use uvlm_fmu::fmi::import::{CoSimCapabilities, ScalarVariable};
use uvlm_fmu::fmi::model::ValueReference;
use uvlm_fmu::master::{
    ssp, Acceleration, CoSimUnit, Coupling, Master, MasterOptions, ModelUnit, Observer, StepRecord,
    UnitError,
};
use uvlm_fmu::models::{pitch_plunge::PitchPlungeModel, uvlm_aero::UvlmAero};

/// A unit that declares it cannot interpolate its inputs, otherwise the wrapped one.
struct Holding {
    inner: ModelUnit,
    capabilities: CoSimCapabilities,
}

impl CoSimUnit for Holding {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn variables(&self) -> &[ScalarVariable] {
        self.inner.variables()
    }
    fn capabilities(&self) -> &CoSimCapabilities {
        &self.capabilities
    }
    fn enter_initialization(&mut self, t: f64, stop: Option<f64>) -> Result<(), UnitError> {
        self.inner.enter_initialization(t, stop)
    }
    fn exit_initialization(&mut self) -> Result<(), UnitError> {
        self.inner.exit_initialization()
    }
    fn set_reals(&mut self, vrs: &[ValueReference], v: &[f64]) -> Result<(), UnitError> {
        self.inner.set_reals(vrs, v)
    }
    fn get_reals(&mut self, vrs: &[ValueReference], v: &mut [f64]) -> Result<(), UnitError> {
        self.inner.get_reals(vrs, v)
    }
    fn set_real_input_derivatives(
        &mut self,
        _vrs: &[ValueReference],
        _v: &[f64],
    ) -> Result<(), UnitError> {
        Err(UnitError::Error(
            "this unit cannot interpolate its inputs".into(),
        ))
    }
    fn set_integers(&mut self, vrs: &[ValueReference], v: &[i32]) -> Result<(), UnitError> {
        self.inner.set_integers(vrs, v)
    }
    fn set_booleans(&mut self, vrs: &[ValueReference], v: &[bool]) -> Result<(), UnitError> {
        self.inner.set_booleans(vrs, v)
    }
    fn set_strings(&mut self, vrs: &[ValueReference], v: &[&str]) -> Result<(), UnitError> {
        self.inner.set_strings(vrs, v)
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), UnitError> {
        self.inner.do_step(t, h)
    }
    fn save_state(&mut self) -> Result<(), UnitError> {
        self.inner.save_state()
    }
    fn restore_state(&mut self) -> Result<(), UnitError> {
        self.inner.restore_state()
    }
    fn default_experiment(&self) -> DefaultExperiment {
        self.inner.default_experiment()
    }
}

/// The structure's pitch alpha(t).
#[derive(Default)]
struct Alpha {
    column: usize,
    values: Vec<f64>,
}

impl Observer for Alpha {
    fn begin(&mut self, labels: &[String]) -> std::io::Result<()> {
        self.column = labels.iter().position(|l| l == "structure.q[2]").unwrap();
        Ok(())
    }
    fn sample(&mut self, _t: f64, values: &[f64], _s: Option<&StepRecord>) -> std::io::Result<()> {
        self.values.push(values[self.column]);
        Ok(())
    }
}

/// alpha(t) over 4 s at h = 0.01 s of the example, the structure holding its inputs or not.
fn alpha(hold: bool) -> Vec<f64> {
    let ssd = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/rigid_wing_flutter.ssd");
    let mut open = |spec: &ssp::ComponentSpec| -> Result<Box<dyn CoSimUnit>, String> {
        let e = |e: UnitError| e.to_string();
        Ok(match spec.name.as_str() {
            "structure" => {
                let inner = ModelUnit::new::<PitchPlungeModel>(&spec.name, None).map_err(e)?;
                if hold {
                    let mut capabilities = inner.capabilities().clone();
                    capabilities.can_interpolate_inputs = false;
                    Box::new(Holding {
                        inner,
                        capabilities,
                    })
                } else {
                    Box::new(inner)
                }
            }
            _ => Box::new(ModelUnit::new::<UvlmAero>(&spec.name, None).map_err(e)?),
        })
    };
    let loaded = ssp::load(&ssd, &mut open).unwrap();
    let options = MasterOptions {
        stop_time: 4.0,
        step_size: 0.01,
        coupling: Coupling::Strong,
        acceleration: Acceleration::IqnIls,
        tolerance: 1e-10,
        ..MasterOptions::default()
    };
    let mut master = Master::new(loaded.system, options, &[]).unwrap();
    let mut observer = Alpha::default();
    master.run(&mut observer).unwrap();
    observer.values
}

#[test]
fn a_structure_that_holds_its_inputs_gets_the_interpolating_result() {
    let (ramped, held) = (alpha(false), alpha(true));
    let peak = ramped.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    let worst = ramped
        .iter()
        .zip(&held)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    eprintln!(
        "alpha over 4 s at h = 0.01 s: peak {peak:.4} rad, held-input structure differs by {:.3} % of the peak",
        100.0 * worst / peak
    );
    assert!(worst < 0.01 * peak, "{worst} vs peak {peak}");
}
