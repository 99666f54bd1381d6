//! The master on two coupled linear oscillators with an analytic answer.
//!
//! Mass i (m_i, spring k_i to ground) is coupled to the other by a spring kc; each oscillator is
//! a unit whose input is the other's position. The monolithic solution is exp(A t) y0.

use super::*;
use crate::fmi::import::CoSimCapabilities;
use crate::fmi::model::{
    Causality, Model, ModelError, ModelInfo, StepError, ValueReference, Variability, Variable,
    VariableType,
};
use nalgebra::{Matrix4, Vector4};
use serde::{Deserialize, Serialize};

/// A mass on a spring, pulled by a coupling spring towards the input position `u`.
/// `RAMP`: the unit interpolates its input linearly over a step (`canInterpolateInputs`).
#[derive(Clone, Serialize, Deserialize)]
pub(super) struct Oscillator<const RAMP: bool> {
    m: f64,
    k: f64,
    kc: f64,
    x0: f64,
    x: f64,
    v: f64,
    u: f64,
    du: f64,
}

const X: ValueReference = 0;
const V: ValueReference = 1;
const U: ValueReference = 2;
const M: ValueReference = 3;
const K: ValueReference = 4;
const KC: ValueReference = 5;
const X0: ValueReference = 6;

fn real(name: &str, vr: ValueReference, causality: Causality, start: Option<f64>) -> Variable {
    Variable {
        name: name.into(),
        value_reference: vr,
        description: String::new(),
        causality,
        variability: if causality == Causality::Parameter {
            Variability::Fixed
        } else {
            Variability::Continuous
        },
        kind: VariableType::Real { start, unit: None },
    }
}

impl<const RAMP: bool> Oscillator<RAMP> {
    fn acceleration(&self, x: f64, u: f64) -> f64 {
        (-self.k * x + self.kc * (u - x)) / self.m
    }
}

impl<const RAMP: bool> Model for Oscillator<RAMP> {
    fn info() -> ModelInfo {
        ModelInfo {
            model_identifier: "Oscillator",
            guid: "{test-oscillator}",
            description: "test oscillator",
            can_interpolate_inputs: RAMP,
            max_output_derivative_order: 0,
            default_experiment: (0.0, 1.0, 0.01),
            units: vec![],
            variables: vec![
                real("x", X, Causality::Output, Some(0.0)),
                real("v", V, Causality::Output, Some(0.0)),
                // No start value: must be connected.
                real("u", U, Causality::Input, None),
                real("m", M, Causality::Parameter, Some(1.0)),
                real("k", K, Causality::Parameter, Some(1.0)),
                real("kc", KC, Causality::Parameter, Some(1.0)),
                real("x0", X0, Causality::Parameter, Some(0.0)),
            ],
        }
    }

    fn instantiate(_resources: Option<&std::path::Path>) -> Result<Self, ModelError> {
        Ok(Oscillator {
            m: 1.0,
            k: 1.0,
            kc: 1.0,
            x0: 0.0,
            x: 0.0,
            v: 0.0,
            u: 0.0,
            du: 0.0,
        })
    }

    fn set_real(&mut self, vr: ValueReference, value: f64) -> Result<(), ModelError> {
        match vr {
            U => {
                self.u = value;
                self.du = 0.0;
            }
            M => self.m = value,
            K => self.k = value,
            KC => self.kc = value,
            X0 => self.x0 = value,
            _ => return Err(ModelError::new(format!("unknown vr {vr}"))),
        }
        Ok(())
    }

    fn get_real(&self, vr: ValueReference) -> Result<f64, ModelError> {
        match vr {
            X => Ok(self.x),
            V => Ok(self.v),
            U => Ok(self.u),
            _ => Err(ModelError::new(format!("unknown vr {vr}"))),
        }
    }

    fn set_real_input_derivative(
        &mut self,
        vr: ValueReference,
        order: u32,
        value: f64,
    ) -> Result<(), ModelError> {
        if RAMP && vr == U && order == 1 {
            self.du = value;
            Ok(())
        } else {
            Err(ModelError::new("no such input derivative"))
        }
    }

    fn initialize(&mut self, _start_time: f64) -> Result<(), ModelError> {
        self.x = self.x0;
        Ok(())
    }

    /// One classical Runge-Kutta step under u(t + s) = u + du s.
    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), StepError> {
        let u = |s: f64| self.u + self.du * s;
        let (x, v) = (self.x, self.v);
        let (k1x, k1v) = (v, self.acceleration(x, u(0.0)));
        let (k2x, k2v) = (
            v + 0.5 * h * k1v,
            self.acceleration(x + 0.5 * h * k1x, u(0.5 * h)),
        );
        let (k3x, k3v) = (
            v + 0.5 * h * k2v,
            self.acceleration(x + 0.5 * h * k2x, u(0.5 * h)),
        );
        let (k4x, k4v) = (v + h * k3v, self.acceleration(x + h * k3x, u(h)));
        self.x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        self.v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        self.u += self.du * h;
        Ok(())
    }
}

/// Masses, ground springs, coupling spring and initial displacement of mass 1.
const M1: f64 = 1.0;
const M2: f64 = 2.0;
const K1: f64 = 4.0;
const K2: f64 = 1.0;
const KC_TEST: f64 = 3.0;
const X10: f64 = 0.1;

fn two_oscillators<const RAMP: bool>(kc: f64) -> System {
    let mut system = System::new();
    system
        .add_unit(Box::new(
            ModelUnit::new::<Oscillator<RAMP>>("a", None).unwrap(),
        ))
        .unwrap();
    system
        .add_unit(Box::new(
            ModelUnit::new::<Oscillator<RAMP>>("b", None).unwrap(),
        ))
        .unwrap();
    let r = |s: &System, c: &str, v: &str| s.find(c, v, "test").unwrap();
    for (c, m, k) in [("a", M1, K1), ("b", M2, K2)] {
        let p = r(&system, c, "m");
        system.set_parameter(p, Value::Real(m)).unwrap();
        let p = r(&system, c, "k");
        system.set_parameter(p, Value::Real(k)).unwrap();
        let p = r(&system, c, "kc");
        system.set_parameter(p, Value::Real(kc)).unwrap();
    }
    let p = r(&system, "a", "x0");
    system.set_parameter(p, Value::Real(X10)).unwrap();
    let (ax, bx, au, bu) = (
        r(&system, "a", "x"),
        r(&system, "b", "x"),
        r(&system, "a", "u"),
        r(&system, "b", "u"),
    );
    system.connect(ax, bu).unwrap();
    system.connect(bx, au).unwrap();
    system
}

/// Exact [x1, v1, x2, v2] at time t.
fn exact(t: f64, kc: f64) -> Vector4<f64> {
    #[rustfmt::skip]
    let a = Matrix4::new(
        0.0, 1.0, 0.0, 0.0,
        -(K1 + kc) / M1, 0.0, kc / M1, 0.0,
        0.0, 0.0, 0.0, 1.0,
        kc / M2, 0.0, -(K2 + kc) / M2, 0.0,
    );
    (a * t).exp() * Vector4::new(X10, 0.0, 0.0, 0.0)
}

/// Collects every sample.
#[derive(Default)]
pub(super) struct Samples {
    pub labels: Vec<String>,
    pub rows: Vec<(f64, Vec<f64>)>,
}

impl Observer for Samples {
    fn begin(&mut self, labels: &[String]) -> std::io::Result<()> {
        self.labels = labels.to_vec();
        Ok(())
    }
    fn sample(
        &mut self,
        time: f64,
        values: &[f64],
        _step: Option<&StepRecord>,
    ) -> std::io::Result<()> {
        self.rows.push((time, values.to_vec()));
        Ok(())
    }
}

/// Run to `stop` and return the max-norm error of [x1, x2] at the end, and the summary.
fn run<const RAMP: bool>(options: MasterOptions, kc: f64) -> (f64, RunSummary) {
    let stop = options.stop_time;
    let mut master = Master::new(two_oscillators::<RAMP>(kc), options, &[]).unwrap();
    let mut samples = Samples::default();
    let summary = master.run(&mut samples).unwrap();
    let (t, last) = samples.rows.last().unwrap();
    assert!((t - stop).abs() < 1e-12);
    let e = exact(stop, kc);
    let error = (last[0] - e[0]).abs().max((last[1] - e[2]).abs());
    (error, summary)
}

fn options(h: f64, coupling: Coupling, acceleration: Acceleration) -> MasterOptions {
    MasterOptions {
        stop_time: 4.0,
        step_size: h,
        coupling,
        acceleration,
        tolerance: 1e-12,
        max_iterations: 100,
        ..MasterOptions::default()
    }
}

fn sci(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| format!("{v:.3e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn observed_order(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

#[test]
fn strong_coupling_with_ramped_inputs_converges_at_second_order() {
    let errors: Vec<f64> = [0.04, 0.02, 0.01]
        .iter()
        .map(|&h| run::<true>(options(h, Coupling::Strong, Acceleration::IqnIls), KC_TEST).0)
        .collect();
    let orders = observed_order(&errors);
    eprintln!(
        "strong, ramped inputs: errors {}, orders {orders:.3?}",
        sci(&errors)
    );
    for p in orders {
        assert!((p - 2.0).abs() < 0.15, "order {p}");
    }
}

#[test]
fn loose_coupling_shows_first_order_lag() {
    for coupling in [Coupling::Jacobi, Coupling::GaussSeidel] {
        let errors: Vec<f64> = [0.01, 0.005, 0.0025]
            .iter()
            .map(|&h| run::<true>(options(h, coupling, Acceleration::None), KC_TEST).0)
            .collect();
        let orders = observed_order(&errors);
        eprintln!("{coupling:?}: errors {}, orders {orders:.3?}", sci(&errors));
        for p in orders {
            assert!((p - 1.0).abs() < 0.15, "{coupling:?} order {p}");
        }
        let strong = run::<true>(
            options(0.01, Coupling::Strong, Acceleration::IqnIls),
            KC_TEST,
        )
        .0;
        assert!(
            errors[0] > 10.0 * strong,
            "loose {} vs strong {strong}",
            errors[0]
        );
    }
}

/// A unit that cannot interpolate holds the step's mean of its input, over the whole step or
/// over sub-steps: still second order.
#[test]
fn strong_coupling_with_held_inputs_is_second_order() {
    for substeps in [1, 4] {
        let errors: Vec<f64> = [0.04, 0.02, 0.01]
            .iter()
            .map(|&h| {
                let o = MasterOptions {
                    held_input_substeps: substeps,
                    ..options(h, Coupling::Strong, Acceleration::IqnIls)
                };
                run::<false>(o, KC_TEST).0
            })
            .collect();
        let orders = observed_order(&errors);
        eprintln!(
            "strong, held inputs, {substeps} sub-steps: errors {}, orders {orders:.3?}",
            sci(&errors)
        );
        for p in orders {
            assert!((p - 2.0).abs() < 0.15, "{substeps} sub-steps: order {p}");
        }
    }
}

#[test]
fn accelerations_take_fewer_iterations_and_agree() {
    // A stiff coupling spring: plain fixed-point iteration contracts slowly.
    let kc = 300.0;
    let mut results = Vec::new();
    for acc in [
        Acceleration::None,
        Acceleration::Aitken,
        Acceleration::IqnIls,
    ] {
        let (error, summary) = run::<true>(options(0.01, Coupling::Strong, acc), kc);
        eprintln!(
            "{acc:?}: mean iterations {:.2}, error {error:.3e}",
            summary.mean_iterations()
        );
        results.push((summary.mean_iterations(), error));
    }
    assert!(
        results[1].0 < results[0].0 && results[2].0 < results[0].0,
        "{results:?}"
    );
    for (_, e) in &results[1..] {
        assert!((e - results[0].1).abs() < 1e-9, "{results:?}");
    }
}

#[test]
fn a_step_that_does_not_converge_is_an_error_after_complete_samples() {
    let mut o = options(0.01, Coupling::Strong, Acceleration::None);
    o.max_iterations = 2;
    o.tolerance = 1e-15;
    let mut master = Master::new(two_oscillators::<true>(KC_TEST), o, &[]).unwrap();
    let mut samples = Samples::default();
    let e = master.run(&mut samples).unwrap_err();
    assert!(
        matches!(e, MasterError::NotConverged { iterations: 2, .. }),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("did not converge within 2 iterations"),
        "{e}"
    );
    // Only the initial sample: every row written is a whole one.
    assert!(samples.rows.iter().all(|(_, v)| v.len() == 2));
}

/// A unit that declares it cannot roll back.
struct NoRollback(ModelUnit, CoSimCapabilities);

impl CoSimUnit for NoRollback {
    fn name(&self) -> &str {
        self.0.name()
    }
    fn variables(&self) -> &[crate::fmi::import::ScalarVariable] {
        self.0.variables()
    }
    fn capabilities(&self) -> &CoSimCapabilities {
        &self.1
    }
    fn enter_initialization(&mut self, t: f64, s: Option<f64>) -> Result<(), UnitError> {
        self.0.enter_initialization(t, s)
    }
    fn exit_initialization(&mut self) -> Result<(), UnitError> {
        self.0.exit_initialization()
    }
    fn set_reals(&mut self, r: &[ValueReference], v: &[f64]) -> Result<(), UnitError> {
        self.0.set_reals(r, v)
    }
    fn get_reals(&mut self, r: &[ValueReference], v: &mut [f64]) -> Result<(), UnitError> {
        self.0.get_reals(r, v)
    }
    fn set_real_input_derivatives(
        &mut self,
        r: &[ValueReference],
        v: &[f64],
    ) -> Result<(), UnitError> {
        self.0.set_real_input_derivatives(r, v)
    }
    fn set_integers(&mut self, r: &[ValueReference], v: &[i32]) -> Result<(), UnitError> {
        self.0.set_integers(r, v)
    }
    fn set_booleans(&mut self, r: &[ValueReference], v: &[bool]) -> Result<(), UnitError> {
        self.0.set_booleans(r, v)
    }
    fn set_strings(&mut self, r: &[ValueReference], v: &[&str]) -> Result<(), UnitError> {
        self.0.set_strings(r, v)
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), UnitError> {
        self.0.do_step(t, h)
    }
    fn save_state(&mut self) -> Result<(), UnitError> {
        Err(UnitError::Error("cannot save".into()))
    }
    fn restore_state(&mut self) -> Result<(), UnitError> {
        Err(UnitError::Error("cannot restore".into()))
    }
}

#[test]
fn a_unit_that_cannot_roll_back_falls_back_to_gauss_seidel_with_a_warning() {
    let mut system = two_oscillators::<true>(KC_TEST);
    let inner = ModelUnit::new::<Oscillator<true>>("b", None).unwrap();
    let caps = CoSimCapabilities {
        can_get_and_set_fmu_state: false,
        ..inner.capabilities().clone()
    };
    system.units[1] = Box::new(NoRollback(inner, caps));
    let mut master = Master::new(
        system,
        options(0.01, Coupling::Strong, Acceleration::IqnIls),
        &[],
    )
    .unwrap();
    let summary = master.run(&mut Samples::default()).unwrap();
    assert_eq!(summary.coupling, Coupling::GaussSeidel);
    assert!(
        summary.warnings[0].contains("\"b\" cannot roll back"),
        "{:?}",
        summary.warnings
    );
    assert!(
        summary.warnings[1].contains(
            "component \"b\" cannot roll back, so the components are initialized once in their listed order"
        ),
        "{:?}",
        summary.warnings
    );
}

#[test]
fn an_unconnected_input_without_start_value_is_an_error_before_the_run() {
    let mut system = two_oscillators::<true>(KC_TEST);
    system.connections.pop();
    let e = Master::new(system, MasterOptions::default(), &[])
        .err()
        .unwrap();
    assert_eq!(
        e.to_string(),
        "input a.u is not connected and has no start value"
    );
}

#[test]
fn connections_check_causality_and_type() {
    let mut system = two_oscillators::<true>(KC_TEST);
    let (ax, bx, am) = (
        system.find("a", "x", "t").unwrap(),
        system.find("b", "x", "t").unwrap(),
        system.find("a", "m", "t").unwrap(),
    );
    let e = system.connect(ax, bx).unwrap_err();
    assert!(e.to_string().contains("b.x is not an input"), "{e}");
    let e = system.connect(am, bx).unwrap_err();
    assert!(e.to_string().contains("a.m is not an output"), "{e}");
    let e = system
        .find("a", "nope", "connection a.nope -> b.u")
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "connection a.nope -> b.u: component \"a\" has no variable \"nope\""
    );
    let e = system
        .set_parameter(am, Value::String("heavy".into()))
        .unwrap_err();
    assert!(e.to_string().contains("type mismatch"), "{e}");
}
