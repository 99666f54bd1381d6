//! An aeroelastic case: the lattice, the structure, the speed range and the run settings, as a
//! JSON file (examples in `examples/cases/`), and what can be done with it: one coupled run at
//! a speed, its stability, and the flutter search over the speed range.

use crate::analysis::coupled::{
    CoupledError, CoupledHistory, CoupledRun, CoupledStructure, CouplingOptions,
};
use crate::analysis::damped_sinusoids::{
    fit_damped_sinusoids, least_damped_oscillation, FitError, PencilOptions,
};
use crate::analysis::flutter_search::{
    find_flutter_boundary, linear_speeds, FlutterResult, SearchError, SearchOptions, Stability,
};
use crate::analysis::static_aeroelastic::{static_solution, StaticError, StaticOptions};
use crate::analysis::theodorsen::TypicalSection;
use crate::modeset::ModeSet;
use crate::structure::beam::{mode_set, BeamProperties};
use crate::structure::integrate::StepLoads;
use crate::structure::modal::ModalWing;
use crate::structure::pitch_plunge::{PitchPlunge, PitchPlungeParameters};
use crate::structure::StructureError;
use crate::vlm::{ShapeBasis, UnsteadySolver, UvlmConfig, VlmError, WakeModel};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The structural model of a case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum StructureSpec {
    /// The rigid wing on an elastic support with dimensional parameters; `elastic_axis_x_m` is
    /// the pitch axis (m, body frame).
    PitchPlunge {
        /// The section's parameters (mass and stiffness of the whole wing, both halves).
        parameters: PitchPlungeParameters,
        /// Chordwise position of the elastic axis (m, body frame).
        elastic_axis_x_m: f64,
    },
    /// The rigid wing on an elastic support in the classical nondimensional parameters, scaled
    /// to the lattice's wing (surface 0): semichord b = root chord / 2, the whole span (both
    /// halves when mirrored), the case's density.
    TypicalSection {
        /// Elastic axis a (semichords aft of mid-chord).
        a: f64,
        /// Centre of gravity aft of the elastic axis (semichords).
        x_alpha: f64,
        /// Mass ratio m / (pi rho b^2) per unit span.
        mu: f64,
        /// r^2 = I_alpha / (m b^2).
        r_squared: f64,
        /// omega_h / omega_alpha.
        frequency_ratio: f64,
        /// Uncoupled pitch frequency omega_alpha (rad/s).
        omega_alpha_rad_s: f64,
        /// Cubic pitch stiffness as a multiple of the linear one (1/rad^2): k_alpha3 =
        /// this * k_alpha; positive hardens.
        #[serde(default)]
        pitch_cubic_ratio: f64,
    },
    /// An elastic wing from a mode-set file (path relative to the case file).
    ModeSet {
        /// Path of the mode-set file.
        path: PathBuf,
    },
    /// An elastic wing from beam properties, its modes computed on the fly.
    Beam {
        /// The beam.
        beam: Box<BeamProperties>,
        /// Finite-difference stations, root and tip included.
        stations: usize,
        /// Number of modes kept.
        modes: usize,
        /// Natural frequencies prescribed as multiples of the first one (the paper specifies its
        /// elastic wing by 1.0, 5.91, 4.55): the generalized stiffness of mode i is set to
        /// M_ii (ratio_i omega_1)^2, keeping the beam's shapes. Empty: the beam's own frequencies.
        #[serde(default)]
        frequency_ratios: Vec<f64>,
    },
}

/// Speeds of the sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpeedRange {
    /// Lowest speed (m/s).
    pub from_m_s: f64,
    /// Highest speed (m/s).
    pub to_m_s: f64,
    /// Number of evenly spaced speeds (>= 2).
    pub count: usize,
}

/// Settings of each coupled run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSpec {
    /// Simulated time per run (s).
    pub duration_s: f64,
    /// Time step as a multiple of the time the free stream takes to cross one chordwise panel
    /// (the paper's nondimensional step of 1 makes wake panels the size of bound panels).
    #[serde(default = "one")]
    pub time_step_factor: f64,
    /// Initial disturbance added to the static equilibrium: coordinates.
    pub initial_q: Vec<f64>,
    /// Initial disturbance: rates (per s); zeros when empty.
    #[serde(default)]
    pub initial_qdot: Vec<f64>,
    /// Fraction of each history skipped before fitting (start-up transient).
    #[serde(default = "default_skip")]
    pub fit_skip_fraction: f64,
    /// Start from the static aeroelastic equilibrium (elastic wings; an error where there is
    /// none, above the divergence speed); otherwise from q = 0.
    #[serde(default)]
    pub start_from_static_equilibrium: bool,
}

fn one() -> f64 {
    1.0
}

fn default_skip() -> f64 {
    0.2
}

/// A complete case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AeroelasticCase {
    /// Human name.
    pub name: String,
    /// The lattice and flow; `freestream_m_s` is replaced by each run's speed.
    pub aero: UvlmConfig,
    /// The structure.
    pub structure: StructureSpec,
    /// Speeds of the flutter sweep.
    pub speeds: SpeedRange,
    /// Bisection tolerance on the critical speed (m/s).
    pub speed_tolerance_m_s: f64,
    /// Run settings.
    pub run: RunSpec,
    /// Speed of the case's single time-history run (m/s): what `uvlm-fmu flutter --history-at`
    /// uses when no speed is given on the command line (e.g. below or above the critical
    /// speed, as the paper's Figs. 7-10). Absent: the history speed must be given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub history_speed_m_s: Option<f64>,
}

/// Why a case failed.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// The file could not be read or parsed, or a value is unusable.
    #[error("case {0}")]
    Input(String),
    /// The lattice could not be built.
    #[error("vortex lattice: {0}")]
    Aero(#[from] VlmError),
    /// The structure could not be built.
    #[error("structure: {0}")]
    Structure(#[from] StructureError),
    /// A coupled run failed.
    #[error("coupled run at {speed_m_s} m/s: {source}")]
    Run {
        /// The run's speed (m/s).
        speed_m_s: f64,
        /// Why.
        source: CoupledError,
    },
    /// The time history could not be fitted.
    #[error("fit of the run at {speed_m_s} m/s: {source}")]
    Fit {
        /// The run's speed (m/s).
        speed_m_s: f64,
        /// Why.
        source: FitError,
    },
    /// The static solution failed.
    #[error("static solution: {0}")]
    Static(#[from] StaticError),
}

/// The structure of a case, built.
#[derive(Debug, Clone)]
pub enum CaseStructure {
    /// Rigid wing on an elastic support.
    PitchPlunge(PitchPlunge),
    /// Elastic wing in its modes.
    Modal(ModalWing),
}

impl CoupledStructure for CaseStructure {
    fn q(&self) -> Vec<f64> {
        match self {
            CaseStructure::PitchPlunge(s) => s.q(),
            CaseStructure::Modal(s) => CoupledStructure::q(s),
        }
    }
    fn qdot(&self) -> Vec<f64> {
        match self {
            CaseStructure::PitchPlunge(s) => s.qdot(),
            CaseStructure::Modal(s) => CoupledStructure::qdot(s),
        }
    }
    fn advance(&mut self, dt: f64, loads: &StepLoads) -> Result<(), StructureError> {
        match self {
            CaseStructure::PitchPlunge(s) => CoupledStructure::advance(s, dt, loads),
            CaseStructure::Modal(s) => CoupledStructure::advance(s, dt, loads),
        }
    }
}

/// The structural model resolved: parameters or mode set, and the basis that moves the lattice.
#[derive(Debug, Clone)]
pub enum ResolvedStructure {
    /// Rigid wing: parameters and pitch axis (m).
    PitchPlunge(PitchPlungeParameters, f64),
    /// Elastic wing: its mode set.
    Modal(ModeSet),
}

impl ResolvedStructure {
    /// Names of the generalized coordinates with units: `h (m)`, `alpha (rad)` for the rigid
    /// wing; for an elastic one the mode names, with the unit of q when the mode is normalized
    /// to a peak heave of 1 m (`q1 bending 1 (m, peak heave)`) or a peak twist of 1 rad.
    pub fn coordinate_names(&self) -> Vec<String> {
        let peak = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        match self {
            ResolvedStructure::PitchPlunge(..) => vec!["h (m)".into(), "alpha (rad)".into()],
            ResolvedStructure::Modal(set) => set
                .modes
                .iter()
                .enumerate()
                .map(|(i, m)| {
                    let unit = if (peak(&m.heave) - 1.0).abs() < 1e-6 {
                        " (m, peak heave)"
                    } else if (peak(&m.twist) - 1.0).abs() < 1e-6 {
                        " (rad, peak twist)"
                    } else {
                        ""
                    };
                    format!("q{} {}{unit}", i + 1, m.name)
                })
                .collect(),
        }
    }
}

impl AeroelasticCase {
    /// Read a case file and resolve paths in it relative to the file's folder.
    pub fn load(path: &Path) -> Result<Self, CaseError> {
        let shown = path.display();
        let text = std::fs::read_to_string(path)
            .map_err(|e| CaseError::Input(format!("file {shown}: cannot read: {e}")))?;
        let mut case: AeroelasticCase = serde_json::from_str(&text)
            .map_err(|e| CaseError::Input(format!("file {shown}: {e}")))?;
        if let StructureSpec::ModeSet { path: set } = &mut case.structure {
            if set.is_relative() {
                *set = path.parent().unwrap_or(Path::new(".")).join(&*set);
            }
        }
        case.validate()?;
        Ok(case)
    }

    /// Check the numbers that the solver and structure do not check themselves.
    pub fn validate(&self) -> Result<(), CaseError> {
        let bad = |m: String| Err(CaseError::Input(format!("'{}': {m}", self.name)));
        let SpeedRange {
            from_m_s,
            to_m_s,
            count,
        } = self.speeds;
        if !(from_m_s.is_finite() && from_m_s > 0.0 && to_m_s.is_finite() && to_m_s > from_m_s) {
            return bad(format!(
                "speeds from_m_s = {from_m_s}, to_m_s = {to_m_s} must be positive and increasing"
            ));
        }
        if count < 2 {
            return bad(format!("speeds.count = {count} must be at least 2"));
        }
        if !(self.speed_tolerance_m_s.is_finite() && self.speed_tolerance_m_s > 0.0) {
            return bad(format!(
                "speed_tolerance_m_s = {} must be positive",
                self.speed_tolerance_m_s
            ));
        }
        let run = &self.run;
        if !(run.duration_s.is_finite() && run.duration_s > 0.0) {
            return bad(format!(
                "run.duration_s = {} must be positive",
                run.duration_s
            ));
        }
        if !(run.time_step_factor.is_finite() && run.time_step_factor > 0.0) {
            return bad(format!(
                "run.time_step_factor = {} must be positive",
                run.time_step_factor
            ));
        }
        if !(0.0..0.9).contains(&run.fit_skip_fraction) {
            return bad(format!(
                "run.fit_skip_fraction = {} must lie in [0, 0.9)",
                run.fit_skip_fraction
            ));
        }
        if let Some(v) = run
            .initial_q
            .iter()
            .chain(&run.initial_qdot)
            .find(|v| !v.is_finite())
        {
            return bad(format!("run.initial_q/initial_qdot contains {v}"));
        }
        if let Some(u) = self
            .history_speed_m_s
            .filter(|u| !(u.is_finite() && *u > 0.0))
        {
            return bad(format!("history_speed_m_s = {u} must be positive"));
        }
        if self.aero.surfaces.is_empty() {
            return bad("aero.surfaces is empty".into());
        }
        Ok(())
    }

    /// The structural parameters or mode set of the case.
    pub fn resolve_structure(&self) -> Result<ResolvedStructure, CaseError> {
        Ok(match &self.structure {
            StructureSpec::PitchPlunge {
                parameters,
                elastic_axis_x_m,
            } => ResolvedStructure::PitchPlunge(parameters.clone(), *elastic_axis_x_m),
            StructureSpec::TypicalSection {
                a,
                x_alpha,
                mu,
                r_squared,
                frequency_ratio,
                omega_alpha_rad_s,
                pitch_cubic_ratio,
            } => {
                let wing = &self.aero.surfaces[0];
                let b = 0.5 * wing.root_chord_m;
                let span = if self.aero.symmetry { 2.0 } else { 1.0 } * wing.span_m;
                let mass = mu * std::f64::consts::PI * self.aero.density_kg_m3 * b * b * span;
                let inertia = r_squared * mass * b * b;
                let k_alpha = inertia * omega_alpha_rad_s.powi(2);
                let parameters = PitchPlungeParameters {
                    mass_kg: mass,
                    inertia_kg_m2: inertia,
                    cg_offset_m: x_alpha * b,
                    k_h: mass * (frequency_ratio * omega_alpha_rad_s).powi(2),
                    k_alpha,
                    c_h: 0.0,
                    c_alpha: 0.0,
                    k_h3: 0.0,
                    k_alpha3: pitch_cubic_ratio * k_alpha,
                    freeplay_rad: 0.0,
                    phi_rad: self.aero.static_angle_rad,
                };
                ResolvedStructure::PitchPlunge(parameters, wing.root_le_m[0] + (1.0 + a) * b)
            }
            StructureSpec::ModeSet { path } => ResolvedStructure::Modal(
                ModeSet::load(path).map_err(|e| CaseError::Structure(e.into()))?,
            ),
            StructureSpec::Beam {
                beam,
                stations,
                modes,
                frequency_ratios,
            } => {
                let mut set = mode_set(beam, *stations, *modes)?;
                if !frequency_ratios.is_empty() {
                    impose_frequency_ratios(&mut set, frequency_ratios)
                        .map_err(|m| CaseError::Input(format!("'{}': {m}", self.name)))?;
                }
                ResolvedStructure::Modal(set)
            }
        })
    }

    /// The typical section the case describes, when it is one (for the Theodorsen reference).
    pub fn typical_section(&self) -> Option<(TypicalSection, f64, f64)> {
        match self.structure {
            StructureSpec::TypicalSection {
                a,
                x_alpha,
                mu,
                r_squared,
                frequency_ratio,
                omega_alpha_rad_s,
                ..
            } => Some((
                TypicalSection {
                    a,
                    x_alpha,
                    mu,
                    r_squared,
                    frequency_ratio,
                },
                0.5 * self.aero.surfaces[0].root_chord_m,
                omega_alpha_rad_s,
            )),
            _ => None,
        }
    }

    /// Replace the wing's (surface 0) panel counts and the wake length where given: the knobs of
    /// a lattice convergence study.
    pub fn override_lattice(
        &mut self,
        chordwise: Option<usize>,
        spanwise: Option<usize>,
        wake_rows: Option<usize>,
    ) {
        let wing = &mut self.aero.surfaces[0];
        wing.chordwise_panels = chordwise.unwrap_or(wing.chordwise_panels);
        wing.spanwise_panels = spanwise.unwrap_or(wing.spanwise_panels);
        if wake_rows.is_some() {
            self.aero.max_wake_rows = wake_rows;
        }
    }

    /// The lattice's configuration at `speed_m_s`.
    pub fn aero_at(&self, speed_m_s: f64) -> UvlmConfig {
        UvlmConfig {
            freestream_m_s: speed_m_s,
            ..self.aero.clone()
        }
    }

    /// A coupled system at `speed_m_s`, at its initial state (static equilibrium, when asked,
    /// plus the disturbance), with the wake in its steady state for that position. Returns the
    /// run and its time step (s).
    pub fn coupled_run(
        &self,
        structure: &ResolvedStructure,
        speed_m_s: f64,
    ) -> Result<(CoupledRun<CaseStructure>, f64), CaseError> {
        let config = self.aero_at(speed_m_s);
        let (basis, n) = match structure {
            ResolvedStructure::PitchPlunge(_, axis) => (
                ShapeBasis::RigidPitchPlunge {
                    elastic_axis_x_m: *axis,
                },
                2,
            ),
            ResolvedStructure::Modal(set) => (ShapeBasis::Modal(set.clone()), set.len()),
        };
        let run = &self.run;
        let disturbance = |v: &[f64], name: &str| -> Result<Vec<f64>, CaseError> {
            match v.len() {
                0 => Ok(vec![0.0; n]),
                len if len == n => Ok(v.to_vec()),
                len => Err(CaseError::Input(format!(
                    "'{}': run.{name} has {len} values for {n} coordinates",
                    self.name
                ))),
            }
        };
        let mut q = disturbance(&run.initial_q, "initial_q")?;
        let qdot = disturbance(&run.initial_qdot, "initial_qdot")?;
        if let (true, ResolvedStructure::Modal(set)) =
            (run.start_from_static_equilibrium, structure)
        {
            // The load-shape iteration on a flat wake: a free wake's steady relaxation is an
            // iteration of its own that does not settle to the static tolerance; the shapes
            // differ only by the small effect of the steady roll-up on the loads.
            let flat = UvlmConfig {
                wake: WakeModel::Prescribed,
                ..config.clone()
            };
            let equilibrium = static_solution(&flat, set, &StaticOptions::default())?;
            let q_static = equilibrium.converged_q().ok_or_else(|| {
                CaseError::Input(format!(
                    "'{}': no static equilibrium at {speed_m_s} m/s to start from (the \
                     load-shape iteration did not converge: above the divergence speed?)",
                    self.name
                ))
            })?;
            for (qi, qs) in q.iter_mut().zip(q_static) {
                *qi += qs;
            }
        }
        let mut aero = UnsteadySolver::new(&config, basis)?;
        aero.start_from_steady(&q)?;
        let built = match structure {
            ResolvedStructure::PitchPlunge(parameters, _) => CaseStructure::PitchPlunge(
                PitchPlunge::new(parameters.clone(), [q[0], q[1], qdot[0], qdot[1]], 0.0)?,
            ),
            ResolvedStructure::Modal(set) => {
                let mut wing = ModalWing::new(set)?;
                wing.set_state(&q, &qdot, 0.0)?;
                CaseStructure::Modal(wing)
            }
        };
        let dt = run.time_step_factor * aero.body_lattice().characteristic_length_m / speed_m_s;
        let coupled = CoupledRun::new(aero, built, CouplingOptions::default())
            .map_err(|source| CaseError::Run { speed_m_s, source })?;
        Ok((coupled, dt))
    }

    /// Number of steps of a run at `dt` (s).
    pub fn steps(&self, dt: f64) -> usize {
        (self.run.duration_s / dt).ceil() as usize
    }

    /// One coupled run at `speed_m_s` over the case's duration.
    pub fn history_at(
        &self,
        structure: &ResolvedStructure,
        speed_m_s: f64,
    ) -> Result<CoupledHistory, CaseError> {
        let (mut run, dt) = self.coupled_run(structure, speed_m_s)?;
        run.march(dt, self.steps(dt))
            .map_err(|source| CaseError::Run { speed_m_s, source })
    }

    /// Growth rate and frequency of the least damped mode of a history of this case.
    pub fn stability_of(
        &self,
        history: &CoupledHistory,
        speed_m_s: f64,
    ) -> Result<Stability, CaseError> {
        stability_of_history(history, self.run.fit_skip_fraction)
            .map_err(|source| CaseError::Fit { speed_m_s, source })
    }

    /// The flutter search over the case's speed range, runs in parallel.
    pub fn flutter_search(&self) -> Result<FlutterResult, CaseError> {
        self.flutter_search_with_progress(&|_| {})
    }

    /// [`AeroelasticCase::flutter_search`], telling `progress` the number of runs done after
    /// each one.
    pub fn flutter_search_with_progress(
        &self,
        progress: &(dyn Fn(usize) + Sync),
    ) -> Result<FlutterResult, CaseError> {
        let structure = self.resolve_structure()?;
        let done = std::sync::atomic::AtomicUsize::new(0);
        let options = SearchOptions {
            speeds: linear_speeds(self.speeds.from_m_s, self.speeds.to_m_s, self.speeds.count),
            speed_tolerance: self.speed_tolerance_m_s,
            max_rounds: 40,
        };
        find_flutter_boundary(&options, |speed| {
            let history = self.history_at(&structure, speed)?;
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
            self.stability_of(&history, speed)
        })
        .map_err(|e| match e {
            SearchError::Run { source, .. } => source,
            other => CaseError::Input(other.to_string()),
        })
    }
}

/// Rescale the generalized stiffness of `set` so that mode i vibrates at `ratios[i]` times the
/// first mode's frequency (diagonal stiffness; the modes keep their shapes and masses).
fn impose_frequency_ratios(set: &mut ModeSet, ratios: &[f64]) -> Result<(), String> {
    if ratios.len() != set.len() {
        return Err(format!(
            "frequency_ratios has {} values for {} modes",
            ratios.len(),
            set.len()
        ));
    }
    if let Some(r) = ratios.iter().find(|r| !(r.is_finite() && **r > 0.0)) {
        return Err(format!("frequency ratio {r} must be positive"));
    }
    let omega_1 = set.modes[0].omega_rad_s;
    for (i, ratio) in ratios.iter().enumerate() {
        let omega = ratio * omega_1;
        let beam_omega = set.modes[i].omega_rad_s;
        for j in 0..set.len() {
            set.stiffness[i][j] = if i == j {
                set.mass[i][i] * omega * omega
            } else {
                0.0
            };
        }
        set.modes[i].omega_rad_s = omega;
        // Modal damping keeps its ratio: c_ii = 2 zeta omega m_ii scales with omega.
        set.damping[i][i] *= omega / beam_omega;
    }
    Ok(())
}

/// How far the motion may grow, as a multiple of its largest excursion over the skipped opening
/// of a run, before the fit stops reading it: beyond that a growing run soon reaches amplitudes
/// where the lattice's geometric nonlinearity levels the growth off (a limit cycle far beyond
/// attached flow), and a fit over the levelled part would report a near-zero growth rate.
pub const LINEAR_RANGE_GROWTH: f64 = 5.0;

/// Growth rate and frequency of the least damped oscillating mode of the generalized
/// coordinates of `history`, skipping the first `skip_fraction` of it and stopping where the
/// motion leaves the small-amplitude range ([`linear_range_end`]).
pub fn stability_of_history(
    history: &CoupledHistory,
    skip_fraction: f64,
) -> Result<Stability, FitError> {
    let skip = (history.time_s.len() as f64 * skip_fraction) as usize;
    let end = linear_range_end(history, skip);
    let channels: Vec<&[f64]> = history.q.iter().map(|c| &c[skip..end]).collect();
    let options = PencilOptions {
        poles_from_differences: true,
        ..PencilOptions::default()
    };
    let modes = fit_damped_sinusoids(&channels, history.time_step_s(), &options)?;
    let mode = least_damped_oscillation(&modes, 0.02)
        .ok_or_else(|| FitError::Malformed("no oscillating mode in the history".into()))?;
    Ok(Stability {
        growth_rate_per_s: mode.growth_rate_per_s,
        frequency_rad_s: mode.frequency_rad_s,
    })
}

/// End (exclusive sample index) of the part of `history` a stability fit may read: the first
/// sample after `skip` at which some coordinate has moved from its initial value by more than
/// [`LINEAR_RANGE_GROWTH`] times its largest such excursion over the first `skip` samples, or
/// the whole history. The window is never cut shorter than the opening itself.
pub fn linear_range_end(history: &CoupledHistory, skip: usize) -> usize {
    let len = history.time_s.len();
    let earliest = (2 * skip).min(len);
    let limits: Vec<(f64, f64)> = history
        .q
        .iter()
        .map(|c| {
            let start = c.first().copied().unwrap_or(0.0);
            let opening = c[..skip.min(c.len())]
                .iter()
                .fold(0.0f64, |m, v| m.max((v - start).abs()));
            (start, LINEAR_RANGE_GROWTH * opening)
        })
        .collect();
    (earliest..len)
        .find(|&k| {
            history
                .q
                .iter()
                .zip(&limits)
                .any(|(c, &(start, limit))| limit > 0.0 && (c[k] - start).abs() > limit)
        })
        .unwrap_or(len)
}
