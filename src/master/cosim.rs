//! The predictor-corrector co-simulation master (DESIGN.md, "The master algorithm").
//!
//! The interface is the vector x of every connected output. Strong coupling, per communication
//! step t -> t + h:
//!
//! 1. save every unit's state;
//! 2. predict x(t + h) by polynomial extrapolation of the accepted interface values of the
//!    previous steps (order 0, 1 or 2);
//! 3. repeat a Gauss-Seidel sweep: restore the units and step them in order, each with its inputs
//!    from this sweep's outputs of the units before it and from the guess for the others; this
//!    maps the guess of the *feedback* values (outputs consumed by a unit not after their
//!    producer, e.g. the loads when the structure is listed first) to new values G(x). Stop when
//!    the scaled residual max_i |G_i - x_i| / s_i over the feedback values is at most the
//!    tolerance, where s_i is the largest |x_i| seen so far in the run (1 while x_i has always
//!    been 0); otherwise take the next guess from the accelerator ([`Acceleration`]).
//!
//! A serial sweep squares the contraction of a parallel (Jacobi) one and gives the accelerators a
//! fixed-point map with eigenvalues of one sign, which a scalar Aitken relaxation needs.
//!
//! A unit that declares `canInterpolateInputs` gets the value at t and the first derivative
//! (x(t+h) - x(t)) / h, i.e. the input ramps linearly over the step; any other unit holds the
//! mean of that ramp (DESIGN.md, "Step semantics"), over each of a few sub-steps when it can vary
//! its step size. Both keep the coupling second order in h; the sub-steps cut the error
//! constant of the held input by their number squared.
//!
//! Loose coupling steps once per communication step with the inputs held at their values at t:
//! Jacobi steps every unit with the interface at t; Gauss-Seidel steps the units in order, each
//! seeing the outputs at t + h of the units before it. Strong coupling falls back to
//! Gauss-Seidel, with a warning, when a unit cannot roll back.
//!
//! Initialization does not depend on the order of the units: each unit gets its connected inputs
//! from the outputs of the units initialized before it, and a unit whose inputs then change is
//! rolled back and initialized again until nothing changes.

use crate::fmi::import::VariableKind;
use crate::fmi::model::ValueReference;
use crate::master::accel::{Acceleration, Accelerator};
use crate::master::system::{System, SystemError, VariableRef};
use crate::master::unit::UnitError;

/// How the units are coupled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Coupling {
    /// Iterate each step to convergence by rolling the units back.
    Strong,
    /// Loose: every unit steps with the interface at t.
    Jacobi,
    /// Loose: units step in order, each with the newest outputs of the others.
    GaussSeidel,
}

/// Options of a co-simulation run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MasterOptions {
    /// Start time (s).
    pub start_time: f64,
    /// Stop time (s).
    pub stop_time: f64,
    /// Communication step size (s).
    pub step_size: f64,
    /// Coupling scheme.
    pub coupling: Coupling,
    /// Acceleration of the strong-coupling iteration.
    pub acceleration: Acceleration,
    /// Convergence tolerance on the scaled interface residual (dimensionless).
    pub tolerance: f64,
    /// Maximum evaluations of the coupled step per communication step.
    pub max_iterations: usize,
    /// First relaxation factor of Aitken and of IQN-ILS before it has columns.
    pub initial_relaxation: f64,
    /// Previous steps whose IQN-ILS columns are reused.
    pub iqn_reuse_steps: usize,
    /// Order of the interface predictor (0 constant, 1 linear, 2 quadratic extrapolation).
    pub predictor_order: usize,
    /// Sub-steps per communication step of a unit that cannot interpolate its inputs (and can
    /// vary its step size), each holding the mean of the guessed input over it.
    pub held_input_substeps: usize,
}

impl Default for MasterOptions {
    fn default() -> Self {
        MasterOptions {
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 1e-3,
            coupling: Coupling::Strong,
            acceleration: Acceleration::IqnIls,
            tolerance: 1e-8,
            max_iterations: 50,
            initial_relaxation: 0.5,
            iqn_reuse_steps: 8,
            predictor_order: 2,
            held_input_substeps: 4,
        }
    }
}

/// What happened in one communication step.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StepRecord {
    /// Time at the end of the step (s).
    pub time: f64,
    /// Evaluations of the coupled step (1 for loose coupling).
    pub iterations: usize,
    /// Scaled residual of the prediction (before any correction).
    pub initial_residual: f64,
    /// Scaled residual of the accepted iterate (0 for loose coupling: not measured).
    pub residual: f64,
}

/// Receives the recorded variables after initialization and after every step.
pub trait Observer {
    /// Called once with the labels of the recorded variables.
    fn begin(&mut self, labels: &[String]) -> std::io::Result<()>;
    /// Called at the start time (`step` is `None`) and after every accepted step.
    fn sample(
        &mut self,
        time: f64,
        values: &[f64],
        step: Option<&StepRecord>,
    ) -> std::io::Result<()>;
}

/// Why a run stopped.
#[derive(Debug, thiserror::Error)]
pub enum MasterError {
    /// The system is inconsistent.
    #[error(transparent)]
    System(#[from] SystemError),
    /// An option is out of range.
    #[error("invalid option: {0}")]
    Options(String),
    /// A unit call failed.
    #[error("at t = {time} s: {source}")]
    Unit {
        /// Simulation time of the failing step (s).
        time: f64,
        /// The unit's error.
        source: UnitError,
    },
    /// A step did not converge.
    #[error("the step from t = {time} s did not converge within {iterations} iterations (scaled interface residual {residual:.3e} > tolerance {tolerance:.1e}); try a smaller --step, --accel iqn-ils or a larger --max-iter")]
    NotConverged {
        /// Start of the step (s).
        time: f64,
        /// Iterations made.
        iterations: usize,
        /// Last residual.
        residual: f64,
        /// The tolerance.
        tolerance: f64,
    },
    /// The observer could not write the results.
    #[error("writing results: {0}")]
    Output(#[from] std::io::Error),
}

/// The summary of a run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RunSummary {
    /// The coupling actually used (after a possible fallback).
    pub coupling: Coupling,
    /// Warnings issued (fallbacks).
    pub warnings: Vec<String>,
    /// One record per step.
    pub steps: Vec<StepRecord>,
}

impl RunSummary {
    /// Mean evaluations per step.
    pub fn mean_iterations(&self) -> f64 {
        if self.steps.is_empty() {
            return 0.0;
        }
        self.steps.iter().map(|s| s.iterations as f64).sum::<f64>() / self.steps.len() as f64
    }

    /// Largest evaluations in a step.
    pub fn max_iterations(&self) -> usize {
        self.steps.iter().map(|s| s.iterations).max().unwrap_or(0)
    }

    /// Largest accepted residual.
    pub fn max_residual(&self) -> f64 {
        self.steps.iter().map(|s| s.residual).fold(0.0, f64::max)
    }
}

/// The connected inputs of one unit: value references and the interface index feeding each.
#[derive(Debug, Clone, Default)]
struct UnitInputs {
    vrs: Vec<ValueReference>,
    sources: Vec<usize>,
    interpolate: bool,
}

/// Whether a unit initialized with the connected inputs `before` would see the same `now`
/// (equal to a relative 1e-13, so that a converging initialization ends).
fn same_inputs(before: &[Option<f64>], now: &[Option<f64>]) -> bool {
    before.iter().zip(now).all(|(a, b)| match (a, b) {
        (Some(a), Some(b)) => (a - b).abs() <= 1e-13 * a.abs().max(b.abs()),
        (None, None) => true,
        _ => false,
    })
}

/// The interface outputs of one unit: value references and their interface indices.
#[derive(Debug, Clone, Default)]
struct UnitOutputs {
    vrs: Vec<ValueReference>,
    indices: Vec<usize>,
}

/// A co-simulation master over a [`System`].
pub struct Master {
    system: System,
    options: MasterOptions,
    inputs: Vec<UnitInputs>,
    outputs: Vec<UnitOutputs>,
    /// Interface indices that feed back (consumed by a unit not after their producer).
    feedback: Vec<usize>,
    recorded: Vec<VariableRef>,
    /// Accepted interface values, newest first (up to three).
    history: Vec<Vec<f64>>,
    scale: Vec<f64>,
    accelerator: Accelerator,
    coupling: Coupling,
    warnings: Vec<String>,
}

impl Master {
    /// Prepare a run of `system`, recording its connected outputs and `extra_recorded`.
    pub fn new(
        system: System,
        options: MasterOptions,
        extra_recorded: &[VariableRef],
    ) -> Result<Self, MasterError> {
        let o = &options;
        if !(o.step_size > 0.0 && o.step_size.is_finite()) {
            return Err(MasterError::Options(format!(
                "step size {} s must be positive",
                o.step_size
            )));
        }
        if o.stop_time.partial_cmp(&o.start_time) != Some(std::cmp::Ordering::Greater) {
            return Err(MasterError::Options(format!(
                "stop time {} s must be after start time {} s",
                o.stop_time, o.start_time
            )));
        }
        if o.tolerance.is_nan() || o.tolerance <= 0.0 {
            return Err(MasterError::Options(format!(
                "tolerance {} must be positive",
                o.tolerance
            )));
        }
        if o.max_iterations == 0 {
            return Err(MasterError::Options(
                "max iterations must be at least 1".into(),
            ));
        }
        if o.predictor_order > 2 {
            return Err(MasterError::Options(format!(
                "predictor order {} must be 0, 1 or 2",
                o.predictor_order
            )));
        }
        system.check_inputs()?;

        let mut sources: Vec<VariableRef> = Vec::new();
        for c in &system.connections {
            if !sources.contains(&c.from) {
                sources.push(c.from);
            }
        }
        let n_units = system.units.len();
        let mut inputs = vec![UnitInputs::default(); n_units];
        let mut outputs = vec![UnitOutputs::default(); n_units];
        for (index, s) in sources.iter().enumerate() {
            outputs[s.unit]
                .vrs
                .push(system.variable(*s).value_reference);
            outputs[s.unit].indices.push(index);
        }
        for c in &system.connections {
            let i = &mut inputs[c.to.unit];
            i.vrs.push(system.variable(c.to).value_reference);
            i.sources.push(
                sources
                    .iter()
                    .position(|s| *s == c.from)
                    .expect("source listed"),
            );
        }
        for (u, i) in inputs.iter_mut().enumerate() {
            i.interpolate = system.units[u].capabilities().can_interpolate_inputs;
        }
        // A source feeds back when a unit at or before its producer in the order consumes it:
        // only those are guessed in a Gauss-Seidel sweep, the others follow from them.
        let feedback: Vec<usize> = sources
            .iter()
            .enumerate()
            .filter(|(_, s)| {
                system
                    .connections
                    .iter()
                    .any(|c| c.from == **s && c.to.unit <= s.unit)
            })
            .map(|(i, _)| i)
            .collect();
        let mut recorded = sources.clone();
        for r in extra_recorded {
            if !recorded.contains(r) {
                recorded.push(*r);
            }
        }

        let mut coupling = options.coupling;
        let mut warnings = Vec::new();
        let unconnected = system.unconnected_inputs();
        if !unconnected.is_empty() {
            let list: Vec<String> = unconnected
                .iter()
                .map(|r| match system.variable(*r).kind {
                    VariableKind::Real { start: Some(s), .. } => {
                        format!("{} = {s}", system.label(*r))
                    }
                    _ => system.label(*r),
                })
                .collect();
            warnings.push(format!(
                "{} input(s) connected nowhere keep their start values for the whole run: {}",
                list.len(),
                list.join(", ")
            ));
        }
        if coupling == Coupling::Strong {
            if let Some(u) = system.units.iter().find(|u| !u.can_roll_back()) {
                warnings.push(format!(
                    "component \"{}\" cannot roll back (canGetAndSetFMUstate is false): falling back to loose Gauss-Seidel coupling",
                    u.name()
                ));
                coupling = Coupling::GaussSeidel;
            }
        }
        for w in &warnings {
            eprintln!("uvlm-fmu: warning: {w}");
        }
        let n = sources.len();
        Ok(Master {
            accelerator: Accelerator::new(
                options.acceleration,
                options.initial_relaxation,
                options.iqn_reuse_steps,
            ),
            system,
            options,
            inputs,
            outputs,
            feedback,
            recorded,
            history: Vec::new(),
            scale: vec![0.0; n],
            coupling,
            warnings,
        })
    }

    /// The system being run.
    pub fn system(&self) -> &System {
        &self.system
    }

    /// Labels of the recorded variables (connected outputs first).
    pub fn recorded_labels(&self) -> Vec<String> {
        self.recorded
            .iter()
            .map(|r| self.system.label(*r))
            .collect()
    }

    /// Initialize, then step from the start to the stop time, reporting to `observer`.
    ///
    /// On an error, everything reported to the observer so far stays valid.
    pub fn run(&mut self, observer: &mut dyn Observer) -> Result<RunSummary, MasterError> {
        let mut summary = RunSummary {
            coupling: self.coupling,
            warnings: self.warnings.clone(),
            steps: Vec::new(),
        };
        self.run_into(observer, &mut summary).map(|()| summary)
    }

    /// As [`Master::run`], filling `summary` as it goes so that it is complete up to an error.
    pub fn run_into(
        &mut self,
        observer: &mut dyn Observer,
        summary: &mut RunSummary,
    ) -> Result<(), MasterError> {
        summary.coupling = self.coupling;
        let o = self.options.clone();
        observer.begin(&self.recorded_labels())?;
        let initialized = self.initialize();
        summary.warnings = self.warnings.clone();
        initialized?;
        let mut values = vec![0.0; self.recorded.len()];
        self.read_recorded(&mut values, o.start_time)?;
        observer.sample(o.start_time, &values, None)?;
        let n_steps = ((o.stop_time - o.start_time) / o.step_size - 1e-9)
            .ceil()
            .max(1.0) as usize;
        for k in 0..n_steps {
            let t = o.start_time + k as f64 * o.step_size;
            // The last step ends exactly at the stop time.
            let h = (o.stop_time - t).min(o.step_size);
            let record = match self.coupling {
                Coupling::Strong => self.strong_step(t, h)?,
                Coupling::Jacobi => self.loose_step(t, h, false)?,
                Coupling::GaussSeidel => self.loose_step(t, h, true)?,
            };
            self.read_recorded(&mut values, t + h)?;
            observer.sample(t + h, &values, Some(&record))?;
            summary.steps.push(record);
        }
        Ok(())
    }

    fn unit_error(time: f64) -> impl Fn(UnitError) -> MasterError {
        move |source| MasterError::Unit { time, source }
    }

    /// Initialize the units so that the result does not depend on their order: each unit is
    /// initialized with the connected outputs available so far, in passes over the units; a unit
    /// whose connected inputs changed since it was initialized is rolled back to its state
    /// before initialization and initialized again, until a pass changes nothing. A structure
    /// listed after the aerodynamics thus still gives them its initial motion.
    fn initialize(&mut self) -> Result<(), MasterError> {
        let (start, stop) = (self.options.start_time, self.options.stop_time);
        let err = Self::unit_error(start);
        // Why the units cannot be initialized again, if they cannot.
        let mut once = self
            .system
            .units
            .iter()
            .find(|u| !u.can_roll_back())
            .map(|u| format!("component \"{}\" cannot roll back", u.name()));
        for unit in self.system.units.iter_mut() {
            if once.is_some() {
                break;
            }
            if let Err(e) = unit.save_state() {
                once = Some(format!(
                    "component \"{}\" cannot save its state before initialization ({e})",
                    unit.name()
                ));
            }
        }
        let rollback = once.is_none();
        for u in 0..self.system.units.len() {
            let unit = &mut self.system.units[u];
            unit.enter_initialization(start, Some(stop)).map_err(&err)?;
            self.system.apply_parameters(u)?;
        }
        let n = self.scale.len();
        let mut x: Vec<Option<f64>> = vec![None; n];
        // The connected inputs each unit was initialized with (None: its start value).
        let mut initialized_with: Vec<Option<Vec<Option<f64>>>> =
            vec![None; self.system.units.len()];
        let passes = if rollback {
            2 * self.system.units.len() + 1
        } else {
            1
        };
        let mut settled = false;
        for _ in 0..passes {
            settled = true;
            for (u, fed) in initialized_with.iter_mut().enumerate() {
                let given: Vec<Option<f64>> =
                    self.inputs[u].sources.iter().map(|&s| x[s]).collect();
                if let Some(before) = fed.as_ref() {
                    if same_inputs(before, &given) {
                        continue;
                    }
                    let unit = &mut self.system.units[u];
                    unit.restore_state().map_err(&err)?;
                    unit.enter_initialization(start, Some(stop)).map_err(&err)?;
                    self.system.apply_parameters(u)?;
                }
                settled = false;
                let (vrs, vals): (Vec<_>, Vec<_>) = self.inputs[u]
                    .vrs
                    .iter()
                    .zip(&given)
                    .filter_map(|(vr, v)| v.map(|v| (*vr, v)))
                    .unzip();
                let unit = &mut self.system.units[u];
                unit.set_reals(&vrs, &vals).map_err(&err)?;
                unit.exit_initialization().map_err(&err)?;
                let outputs = &self.outputs[u];
                let mut out = vec![0.0; outputs.vrs.len()];
                unit.get_reals(&outputs.vrs, &mut out).map_err(&err)?;
                for (i, v) in outputs.indices.iter().zip(out) {
                    x[*i] = Some(v);
                }
                *fed = Some(given);
            }
            if settled {
                break;
            }
        }
        if !settled {
            let w = match &once {
                None => format!("the initialization did not settle in {passes} passes over the components: the initial values depend on the order of the components"),
                Some(why) => format!("{why}, so the components are initialized once in their listed order, each with the outputs of those before it"),
            };
            eprintln!("uvlm-fmu: warning: {w}");
            self.warnings.push(w);
        }
        // Every output is read when its unit initializes.
        let x: Vec<f64> = x.into_iter().map(|v| v.unwrap_or(0.0)).collect();
        for (s, v) in self.scale.iter_mut().zip(&x) {
            *s = v.abs();
        }
        self.history = vec![x];
        Ok(())
    }

    fn read_recorded(&mut self, values: &mut [f64], time: f64) -> Result<(), MasterError> {
        let err = Self::unit_error(time);
        for (r, v) in self.recorded.iter().zip(values.iter_mut()) {
            let vr = self.system.variable(*r).value_reference;
            let mut out = [0.0];
            self.system.units[r.unit]
                .get_reals(&[vr], &mut out)
                .map_err(&err)?;
            *v = out[0];
        }
        Ok(())
    }

    /// Polynomial extrapolation of the interface to the end of the step.
    fn predict(&self) -> Vec<f64> {
        let h = &self.history;
        let order = self.options.predictor_order.min(h.len() - 1);
        (0..h[0].len())
            .map(|i| match order {
                0 => h[0][i],
                1 => 2.0 * h[0][i] - h[1][i],
                _ => 3.0 * h[0][i] - 3.0 * h[1][i] + h[2][i],
            })
            .collect()
    }

    fn accept(&mut self, x: Vec<f64>) {
        for (s, v) in self.scale.iter_mut().zip(&x) {
            *s = s.max(v.abs());
        }
        self.history.insert(0, x);
        self.history.truncate(3);
    }

    /// Step unit `u` from `t` by `h` (strong coupling) with its connected inputs following the
    /// guess from `x_start` to `x_end`: a unit that interpolates gets the ramp (value and
    /// derivative); one that holds its inputs is stepped in [`MasterOptions::held_input_substeps`]
    /// sub-steps (one if it cannot vary its step size), each holding the ramp's mean over it, i.e.
    /// the trapezoidal average, so that the held input gives the right impulse to second order.
    fn step_coupled(
        &mut self,
        u: usize,
        t: f64,
        h: f64,
        x_start: &[f64],
        x_end: &[f64],
    ) -> Result<(), UnitError> {
        let inputs = &self.inputs[u];
        let unit = &mut self.system.units[u];
        let along = |theta: f64| -> Vec<f64> {
            inputs
                .sources
                .iter()
                .map(|&s| x_start[s] + theta * (x_end[s] - x_start[s]))
                .collect()
        };
        if inputs.vrs.is_empty() || inputs.interpolate {
            if !inputs.vrs.is_empty() {
                unit.set_reals(&inputs.vrs, &along(0.0))?;
                let slope: Vec<f64> = inputs
                    .sources
                    .iter()
                    .map(|&s| (x_end[s] - x_start[s]) / h)
                    .collect();
                unit.set_real_input_derivatives(&inputs.vrs, &slope)?;
            }
            return unit.do_step(t, h);
        }
        let k = if unit
            .capabilities()
            .can_handle_variable_communication_step_size
        {
            self.options.held_input_substeps.max(1)
        } else {
            1
        };
        for j in 0..k {
            let (a, b) = (j as f64 / k as f64, (j + 1) as f64 / k as f64);
            unit.set_reals(&inputs.vrs, &along(0.5 * (a + b)))?;
            unit.do_step(t + a * h, (b - a) * h)?;
        }
        Ok(())
    }

    /// Step unit `u` from `t` by `h` (loose coupling) with its connected inputs held at `x`.
    fn step_held(&mut self, u: usize, t: f64, h: f64, x: &[f64]) -> Result<(), UnitError> {
        let inputs = &self.inputs[u];
        let unit = &mut self.system.units[u];
        if !inputs.vrs.is_empty() {
            let held: Vec<f64> = inputs.sources.iter().map(|&s| x[s]).collect();
            unit.set_reals(&inputs.vrs, &held)?;
        }
        unit.do_step(t, h)
    }

    fn read_outputs(&mut self, u: usize, x: &mut [f64]) -> Result<(), UnitError> {
        let outputs = &self.outputs[u];
        let mut out = vec![0.0; outputs.vrs.len()];
        self.system.units[u].get_reals(&outputs.vrs, &mut out)?;
        for (i, v) in outputs.indices.iter().zip(out) {
            x[*i] = v;
        }
        Ok(())
    }

    fn strong_step(&mut self, t: f64, h: f64) -> Result<StepRecord, MasterError> {
        let err = Self::unit_error(t);
        for unit in self.system.units.iter_mut() {
            unit.save_state().map_err(&err)?;
        }
        let x_start = self.history[0].clone();
        let mut x = self.predict();
        let feedback = self.feedback.clone();
        let scale: Vec<f64> = feedback
            .iter()
            .map(|&i| {
                if self.scale[i] > 0.0 {
                    self.scale[i]
                } else {
                    1.0
                }
            })
            .collect();
        self.accelerator.begin_step();
        let mut initial_residual = f64::NAN;
        let mut residual = f64::INFINITY;
        for k in 0..self.options.max_iterations {
            // One Gauss-Seidel sweep: each unit sees this sweep's outputs of the units before it
            // and the guess for the others.
            let mut g = x.clone();
            for u in 0..self.system.units.len() {
                if k > 0 {
                    self.system.units[u].restore_state().map_err(&err)?;
                }
                self.step_coupled(u, t, h, &x_start, &g).map_err(&err)?;
                self.read_outputs(u, &mut g).map_err(&err)?;
            }
            if let Some(bad) = g.iter().position(|v| !v.is_finite()) {
                return Err(MasterError::Unit {
                    time: t,
                    source: UnitError::Error(format!(
                        "output {} is {} after the step",
                        self.interface_label(bad),
                        g[bad]
                    )),
                });
            }
            let xs: Vec<f64> = feedback
                .iter()
                .zip(&scale)
                .map(|(&i, s)| x[i] / s)
                .collect();
            let gs: Vec<f64> = feedback
                .iter()
                .zip(&scale)
                .map(|(&i, s)| g[i] / s)
                .collect();
            residual = xs
                .iter()
                .zip(&gs)
                .map(|(x, g)| (g - x).abs())
                .fold(0.0, f64::max);
            if k == 0 {
                initial_residual = residual;
            }
            if residual <= self.options.tolerance {
                self.accept(g);
                return Ok(StepRecord {
                    time: t + h,
                    iterations: k + 1,
                    initial_residual,
                    residual,
                });
            }
            let mut next = vec![0.0; xs.len()];
            self.accelerator.next(&xs, &gs, &mut next);
            x = g;
            for ((&i, n), s) in feedback.iter().zip(&next).zip(&scale) {
                x[i] = n * s;
            }
        }
        Err(MasterError::NotConverged {
            time: t,
            iterations: self.options.max_iterations,
            residual,
            tolerance: self.options.tolerance,
        })
    }

    fn loose_step(
        &mut self,
        t: f64,
        h: f64,
        gauss_seidel: bool,
    ) -> Result<StepRecord, MasterError> {
        let err = Self::unit_error(t);
        let x_start = self.history[0].clone();
        let mut x = x_start.clone();
        for u in 0..self.system.units.len() {
            let source = if gauss_seidel {
                x.clone()
            } else {
                x_start.clone()
            };
            self.step_held(u, t, h, &source).map_err(&err)?;
            self.read_outputs(u, &mut x).map_err(&err)?;
        }
        if let Some(bad) = x.iter().position(|v| !v.is_finite()) {
            return Err(MasterError::Unit {
                time: t,
                source: UnitError::Error(format!(
                    "output {} is {} after the step",
                    self.interface_label(bad),
                    x[bad]
                )),
            });
        }
        self.accept(x);
        Ok(StepRecord {
            time: t + h,
            iterations: 1,
            initial_residual: 0.0,
            residual: 0.0,
        })
    }

    fn interface_label(&self, index: usize) -> String {
        let r = self.recorded[index];
        self.system.label(r)
    }
}
