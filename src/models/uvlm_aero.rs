//! UvlmAero: the unsteady vortex-lattice method ([`crate::vlm`]) as a co-simulation model.
//!
//! One lifting surface (a trapezoidal wing, optionally swept, with dihedral, twist and NACA
//! 4-digit camber) modeled on one semispan with its mirror image. The wing moves by generalized
//! coordinates (the coupling contract of DESIGN.md):
//!
//! - `modeset_file` empty: the rigid plunge-pitch pair, `q[1]` = h (m, up) of the elastic axis at
//!   x = `elastic_axis_x_m`, `q[2]` = alpha (rad, nose up) added to `alpha0_deg`; `Q[1]` is the
//!   vertical force (N, up) and `Q[2]` the moment about the elastic axis (N m, nose up), whole
//!   wing;
//! - otherwise the modes of that mode-set file (heave and twist about its elastic axis); `Q[i]` is
//!   the virtual work of the loads on mode i for the one semispan modeled.
//!
//! FMI 2.0 has no arrays and the modelDescription is static, so the variable table has a fixed
//! [`MAX_COORDINATES`] = 8 slots `q[i]`, `qdot[i]`, `Q[i]`; slots beyond the basis' coordinate
//! count (`n_coordinates`) must stay 0 and output 0. Sectional cn and cm are reported at
//! [`SECTION_STATIONS`] = 10 fixed fractions eta_k = (k - 1/2)/10 of the semispan (`y_station[k]`),
//! interpolated linearly in y between strip centres and held beyond the first and last.
//!
//! Step semantics: before `fmi2DoStep(t, h)` the master sets the motion; the wing is placed at
//! the end-of-step motion q(t + h) = q + h dq/dt + h^2/2 d2q/dt^2 (the derivatives from
//! `fmi2SetRealInputDerivatives`, zero unless set after the value), the wake is shed and convected,
//! the circulation solved and the loads at t + h output.

use super::structural::real;
use crate::fmi::model::{
    abbreviate, Causality, Model, ModelError, ModelInfo, StepError, UnitDefinition, ValueReference,
    Variability, Variable, VariableType, ECHO_CHARS, OPTIONAL_INPUT,
};
use crate::modeset::ModeSet;
use crate::vlm::config::DEFAULT_WAKE_TOLERANCE;
use crate::vlm::{
    GustField, GustHistory, GustShape, RootLoads, ShapeBasis, Spacing, SurfaceSpec, Turbulence,
    UnsteadySolver, UvlmConfig, VlmError, WakeModel,
};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// GUID of UvlmAero.fmu.
pub const GUID: &str = "{6f1d2c9e-3a47-4b8e-9d51-0c2a7e5b1f01}";

/// Number of generalized-coordinate slots `q[i]`, `qdot[i]`, `Q[i]` in the variable table.
pub const MAX_COORDINATES: usize = 8;
/// Number of spanwise stations of the sectional outputs `cn[k]`, `cm[k]`.
pub const SECTION_STATIONS: usize = 10;

/// Largest lattice accepted per direction (a guard against a typo allocating gigabytes).
const MAX_PANELS: i32 = 400;

// Value references. Reals: parameters 0.., inputs 100.. and 200.., outputs 300.. to 600..,
// calculated parameters 700..; integers, strings each from 0.
const Q_VR: ValueReference = 100;
const QDOT_VR: ValueReference = 200;
const FORCE_VR: ValueReference = 300;
const CL_VR: ValueReference = 400;
const CDI_VR: ValueReference = 401;
const CM_VR: ValueReference = 402;
const W_GUST_AT_ROOT_LE_VR: ValueReference = 403;
const ROOT_SHEAR_VR: ValueReference = 404;
const ROOT_BENDING_VR: ValueReference = 405;
const W_GUST_VR: ValueReference = 250;
const CN_STATION_VR: ValueReference = 500;
const CM_STATION_VR: ValueReference = 600;
const Y_STATION_VR: ValueReference = 700;
const N_COORDINATES_VR: ValueReference = 3;

/// Value reference of integer parameter `i`: its index, skipping [`N_COORDINATES_VR`] (the
/// parameters after it were added later).
fn integer_vr(i: usize) -> ValueReference {
    let vr = i as ValueReference;
    if vr >= N_COORDINATES_VR {
        vr + 1
    } else {
        vr
    }
}

/// Index of the integer parameter with value reference `vr`.
fn integer_index(vr: ValueReference) -> Option<usize> {
    let i = match vr {
        N_COORDINATES_VR => return None,
        vr if vr > N_COORDINATES_VR => vr - 1,
        vr => vr,
    } as usize;
    (i < INTEGER_PARAMETERS.len()).then_some(i)
}

/// Real parameters in value-reference order: (name, unit, start, description).
const REAL_PARAMETERS: [(&str, Option<&str>, f64, &str); 18] = [
    ("semispan_m", Some("m"), 4.0, "projected semispan from the root (symmetry plane) to the tip (m)"),
    ("root_chord_m", Some("m"), 1.0, "root chord (m)"),
    ("tip_chord_m", Some("m"), 1.0, "tip chord (m)"),
    ("sweep_deg", None, 0.0, "leading-edge sweep (degrees, positive aft)"),
    ("dihedral_deg", None, 0.0, "dihedral (degrees, tip up)"),
    ("root_twist_deg", None, 0.0, "twist of the root section about the leading edge (degrees, nose up)"),
    ("tip_twist_deg", None, 0.0, "twist of the tip section (degrees, nose up), linear in between"),
    ("U", Some("m/s"), 10.0, "free-stream speed along +x (m/s)"),
    ("rho", Some("kg/m3"), 1.225, "air density (kg/m^3)"),
    ("alpha0_deg", None, 5.0, "static angle of attack phi of the wing (degrees, nose up); q[2] adds to it in the rigid basis"),
    ("core_radius_m", Some("m"), 1e-3, "vortex core radius regularizing the Biot-Savart kernel (m, > 0)"),
    ("elastic_axis_x_m", Some("m"), 0.25, "chordwise position of the elastic axis for the rigid basis (m, body frame, from the root leading edge); a mode set carries its own"),
    ("max_matrix_memory_GiB", None, 2.0, "largest influence matrix (8 bytes per ring pair) accepted, in GiB: a larger lattice is refused before anything is allocated"),
    ("gust_length_m", Some("m"), 10.0, "gust_shape one_minus_cosine: gradient length H (m, the whole gust is 2H long); sinusoidal: wavelength (m)"),
    ("gust_velocity_m_s", Some("m/s"), 1.0, "gust velocity (m/s, positive up): the design velocity of one_minus_cosine, the velocity behind a sharp_edged front, the amplitude of sinusoidal, the rms intensity of von_karman"),
    ("gust_start_m", Some("m"), 0.0, "distance of the gust front ahead of the root leading edge at the start time (m, >= 0); the gust is convected with U"),
    ("turbulence_scale_m", Some("m"), 762.0, "gust_shape von_karman: integral scale length L of the von Karman spectrum (m, > 0)"),
    ("wake_tolerance", None, DEFAULT_WAKE_TOLERANCE, "relative tolerance (0..0.1] of the free wake's Biot-Savart sum: large wakes go through the treecode with max velocity error / max speed under it, small ones are summed directly"),
];

/// Integer parameters in value-reference order: (name, start, description).
const INTEGER_PARAMETERS: [(&str, i32, &str); 4] = [
    (
        "chordwise_panels",
        4,
        "number of vortex-ring panels along the chord (1..400)",
    ),
    (
        "spanwise_panels",
        8,
        "number of vortex-ring panels along the semispan (1..400)",
    ),
    (
        "max_wake_rows",
        0,
        "keep at most this many wake rows (far-wake truncation); 0 keeps all",
    ),
    (
        "turbulence_seed",
        1,
        "gust_shape von_karman: seed of the random phases (>= 0); the same seed gives the same field bit for bit",
    ),
];

/// String parameters in value-reference order: (name, start, allowed words or empty, description).
const STRING_PARAMETERS: [(&str, &str, &[&str], &str); 8] = [
    ("naca4", "0000", &[], "NACA 4-digit designation whose mean line gives the camber (\"0000\" is a flat plate)"),
    ("chordwise_spacing", "uniform", &["uniform", "cosine"], "chordwise panel spacing: \"uniform\" or \"cosine\""),
    ("spanwise_spacing", "uniform", &["uniform", "cosine"], "spanwise panel spacing: \"uniform\" or \"cosine\" (clustered toward the tip)"),
    ("wake", "free", &["free", "prescribed"], "wake model: \"free\" (every node moves with the local velocity) or \"prescribed\" (convected with the free stream)"),
    ("modeset_file", "", &[], "mode-set file (JSON, from `uvlm-fmu modes`); empty means the rigid plunge-pitch pair. A relative path is looked up in the FMU's resources folder, then the working directory"),
    ("start", "impulsive", &["impulsive", "steady"], "start: \"impulsive\" (wing at rest, no wake, loads 0 at the start time) or \"steady\" (converged steady solution at the initial q)"),
    ("qdot_source", "input", &["input", "difference"], "where the rates come from: \"input\" (the qdot[i] inputs) or \"difference\" (for structures that do not output rates: the qdot[i] inputs are ignored and the rate is the second-order backward difference of the end-of-step q, first order on the first step)"),
    ("gust_shape", "none", &["none", "one_minus_cosine", "sharp_edged", "sinusoidal", "von_karman", "input"], "vertical gust frozen in the air and convected with U, uniform in span: \"none\", \"one_minus_cosine\", \"sharp_edged\", \"sinusoidal\", \"von_karman\" (continuous turbulence) or \"input\" (the w_gust input)"),
];

/// The UvlmAero co-simulation model. A clone is a complete FMU state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UvlmAero {
    reals: [f64; 18],
    integers: [i32; 4],
    strings: [String; 8],
    resources: Option<PathBuf>,
    /// Inputs q[i], qdot[i] (value at the communication point).
    q: [f64; MAX_COORDINATES],
    qdot: [f64; MAX_COORDINATES],
    /// First and second time derivatives of q[i] and qdot[i] for the next step.
    q_derivatives: [[f64; 2]; MAX_COORDINATES],
    qdot_derivatives: [[f64; 2]; MAX_COORDINATES],
    /// The wing's motion q at the current time, and at the time before with that step's size
    /// (s): the history of `qdot_source = "difference"`.
    motion: [f64; MAX_COORDINATES],
    earlier_motion: Option<([f64; MAX_COORDINATES], f64)>,
    /// Input w_gust (m/s) at the communication point and its first and second time derivatives.
    w_gust: f64,
    w_gust_derivatives: [f64; 2],
    /// The solver, present after initialization; with `gust_shape = input` its gust holds the
    /// history of w_gust, so that a saved state restores it.
    solver: Option<UnsteadySolver>,
    /// Warnings of the last call, for fmi2Warning (not part of the FMU state).
    #[serde(skip)]
    warnings: Vec<String>,
}

/// Bytes in a GiB.
const GIB: f64 = (1u64 << 30) as f64;

/// Rate at the end of a step of `h` (s) from `previous` to `end`: the backward difference of
/// second order over unequal steps when the motion `earlier` (one step of `h_earlier` s before
/// `previous`) is known, else of first order.
fn backward_difference(end: f64, previous: f64, earlier: Option<(f64, f64)>, h: f64) -> f64 {
    let last = (end - previous) / h;
    match earlier {
        Some((q, h1)) => {
            let before = (previous - q) / h1;
            last * (2.0 * h + h1) / (h + h1) - before * h / (h + h1)
        }
        None => last,
    }
}

fn slot_name(prefix: &str, i: usize) -> String {
    format!("{prefix}[{}]", i + 1)
}

/// Spanwise fraction eta_k of sectional station k (0-based).
fn station_fraction(k: usize) -> f64 {
    (k as f64 + 0.5) / SECTION_STATIONS as f64
}

impl UvlmAero {
    fn real_parameter(&self, name: &str) -> f64 {
        let i = REAL_PARAMETERS
            .iter()
            .position(|p| p.0 == name)
            .expect("declared parameter");
        self.reals[i]
    }

    fn string_parameter(&self, name: &str) -> &str {
        let i = STRING_PARAMETERS
            .iter()
            .position(|p| p.0 == name)
            .expect("declared parameter");
        &self.strings[i]
    }

    /// Check the parameters with the FMI variable names, so a message names what the user set.
    fn check_parameters(&self) -> Result<(), ModelError> {
        let positive = [
            "semispan_m",
            "root_chord_m",
            "tip_chord_m",
            "U",
            "rho",
            "core_radius_m",
        ];
        for name in positive {
            let v = self.real_parameter(name);
            if v <= 0.0 {
                return Err(ModelError::new(format!(
                    "parameter {name} = {v} must be positive"
                )));
            }
        }
        for (i, (name, ..)) in REAL_PARAMETERS.iter().enumerate() {
            if !self.reals[i].is_finite() {
                return Err(ModelError::new(format!(
                    "parameter {name} = {} must be finite",
                    self.reals[i]
                )));
            }
        }
        let tolerance = self.real_parameter("wake_tolerance");
        if !(tolerance > 0.0 && tolerance <= 0.1) {
            return Err(ModelError::new(format!(
                "parameter wake_tolerance = {tolerance} must lie in (0, 0.1]"
            )));
        }
        let (u, rho) = (self.real_parameter("U"), self.real_parameter("rho"));
        let dynamic_pressure = 0.5 * rho * u * u;
        // Loads scale with rho U^2 times areas and lengths: keep a wide margin below overflow.
        if dynamic_pressure >= 1e200 {
            return Err(ModelError::new(format!(
                "parameters U = {u} m/s and rho = {rho} kg/m3 give a dynamic pressure of {dynamic_pressure:e} Pa, beyond what the loads can represent"
            )));
        }
        for name in ["sweep_deg", "dihedral_deg", "alpha0_deg"] {
            let v = self.real_parameter(name);
            if v.abs() >= 90.0 {
                return Err(ModelError::new(format!(
                    "parameter {name} = {v} must be smaller than 90 degrees in magnitude"
                )));
            }
        }
        for (i, (name, _, _)) in INTEGER_PARAMETERS.iter().enumerate() {
            let v = self.integers[i];
            let counts = ["max_wake_rows", "turbulence_seed"].contains(name);
            let ok = if counts {
                v >= 0
            } else {
                (1..=MAX_PANELS).contains(&v)
            };
            if !ok {
                let range = if counts {
                    "0 or more".to_string()
                } else {
                    format!("1..={MAX_PANELS}")
                };
                return Err(ModelError::new(format!(
                    "parameter {name} = {v} must be {range}"
                )));
            }
        }
        self.check_memory()
    }

    /// Refuse, before allocating, an influence matrix beyond `max_matrix_memory_GiB`.
    fn check_memory(&self) -> Result<(), ModelError> {
        let limit = self.real_parameter("max_matrix_memory_GiB");
        if limit <= 0.0 {
            return Err(ModelError::new(format!(
                "parameter max_matrix_memory_GiB = {limit} must be positive"
            )));
        }
        let rings = f64::from(self.integers[0]) * f64::from(self.integers[1]);
        let need = 8.0 * rings * rings;
        if need > limit * GIB {
            return Err(ModelError::new(format!(
                "a lattice of chordwise_panels = {} by spanwise_panels = {} ({rings} rings) needs an influence matrix of {:.2} GiB, more than max_matrix_memory_GiB = {limit}; use fewer panels or raise the limit",
                self.integers[0],
                self.integers[1],
                need / GIB
            )));
        }
        Ok(())
    }

    fn spacing(&self, name: &str) -> Spacing {
        match self.string_parameter(name) {
            "cosine" => Spacing::Cosine,
            _ => Spacing::Uniform,
        }
    }

    /// The vortex-lattice case described by the parameters.
    pub fn config(&self) -> Result<UvlmConfig, ModelError> {
        self.check_parameters()?;
        let deg = |name| self.real_parameter(name).to_radians();
        let mut surface = SurfaceSpec::rectangular(
            self.real_parameter("semispan_m"),
            self.real_parameter("root_chord_m"),
            self.integers[0] as usize,
            self.integers[1] as usize,
        );
        surface.tip_chord_m = self.real_parameter("tip_chord_m");
        surface.sweep_rad = deg("sweep_deg");
        surface.dihedral_rad = deg("dihedral_deg");
        surface.root_twist_rad = deg("root_twist_deg");
        surface.tip_twist_rad = deg("tip_twist_deg");
        surface.naca4 = self.string_parameter("naca4").to_string();
        surface.chordwise_spacing = self.spacing("chordwise_spacing");
        surface.spanwise_spacing = self.spacing("spanwise_spacing");
        let mut config = UvlmConfig::single_wing(
            surface,
            self.real_parameter("U"),
            self.real_parameter("rho"),
        );
        config.static_angle_rad = deg("alpha0_deg");
        config.core_radius_m = self.real_parameter("core_radius_m");
        config.wake_tolerance = self.real_parameter("wake_tolerance");
        config.wake = match self.string_parameter("wake") {
            "prescribed" => WakeModel::Prescribed,
            _ => WakeModel::Free,
        };
        config.max_wake_rows = match self.integers[2] {
            0 => None,
            n => Some(n as usize),
        };
        config
            .validate()
            .map_err(|e| ModelError::new(format!("the wing is not valid: {e}")))?;
        Ok(config)
    }

    /// The shape basis: the rigid pair, or the modes of `modeset_file`.
    pub fn basis(&self) -> Result<ShapeBasis, ModelError> {
        let file = self.string_parameter("modeset_file");
        if file.is_empty() {
            return Ok(ShapeBasis::RigidPitchPlunge {
                elastic_axis_x_m: self.real_parameter("elastic_axis_x_m"),
            });
        }
        let path = self.resolve(file);
        let file = abbreviate(file, ECHO_CHARS);
        let set = ModeSet::load(&path)
            .map_err(|e| ModelError::new(format!("parameter modeset_file = '{file}': {e}")))?;
        if set.len() > MAX_COORDINATES {
            return Err(ModelError::new(format!(
                "parameter modeset_file = '{file}': {} modes, but UvlmAero has {MAX_COORDINATES} coordinate slots",
                set.len()
            )));
        }
        Ok(ShapeBasis::Modal(set))
    }

    /// The gust of `gust_shape` and its parameters; `None` for still air.
    pub fn gust(&self) -> Result<Option<GustField>, ModelError> {
        let velocity = self.real_parameter("gust_velocity_m_s");
        let length = self.real_parameter("gust_length_m");
        let shape = match self.string_parameter("gust_shape") {
            "none" => return Ok(None),
            "one_minus_cosine" => GustShape::OneMinusCosine {
                gradient_length_m: length,
                velocity_m_s: velocity,
            },
            "sharp_edged" => GustShape::SharpEdged {
                velocity_m_s: velocity,
            },
            "sinusoidal" => GustShape::Sinusoidal {
                wavelength_m: length,
                amplitude_m_s: velocity,
            },
            "von_karman" => GustShape::VonKarman(
                Turbulence::new(
                    self.real_parameter("turbulence_scale_m"),
                    velocity,
                    self.integers[3] as u64,
                )
                .map_err(gust_error)?,
            ),
            _ => GustShape::Input(GustHistory::default()),
        };
        GustField::new(
            shape,
            ROOT_LEADING_EDGE_X_M,
            self.real_parameter("U"),
            self.real_parameter("gust_start_m"),
        )
        .map(Some)
        .map_err(gust_error)
    }

    /// Wing-root loads of the semispan (zero before initialization).
    fn root_loads(&self) -> RootLoads {
        self.solver.as_ref().map(RootLoads::of).unwrap_or_default()
    }

    /// A relative mode-set path: in the resources folder if it exists there, else as given.
    fn resolve(&self, file: &str) -> PathBuf {
        let given = Path::new(file);
        if given.is_relative() {
            if let Some(candidate) = self
                .resources
                .as_ref()
                .map(|r| r.join(given))
                .filter(|p| p.is_file())
            {
                return candidate;
            }
        }
        given.to_path_buf()
    }

    fn n_coordinates(&self) -> usize {
        self.solver.as_ref().map_or(0, |s| s.basis().len())
    }

    /// Sectional coefficient `values` (per strip) interpolated at station `k`.
    fn sectional(&self, k: usize, pick: fn(&crate::vlm::Loads) -> &[f64]) -> f64 {
        let Some(solver) = &self.solver else {
            return 0.0;
        };
        let loads = solver.loads();
        let (ys, values) = (&loads.strip_y_m, pick(loads));
        let y = station_fraction(k) * self.real_parameter("semispan_m");
        let n = ys.len().min(values.len());
        if n == 0 {
            return 0.0;
        }
        let j = ys[..n].partition_point(|&yj| yj <= y);
        if j == 0 {
            values[0]
        } else if j == n {
            values[n - 1]
        } else {
            let t = (y - ys[j - 1]) / (ys[j] - ys[j - 1]);
            values[j - 1] + t * (values[j] - values[j - 1])
        }
    }

    /// End-of-step value of an input slot after `h` (s) of Taylor extrapolation.
    fn extrapolate(value: f64, derivatives: [f64; 2], h: f64) -> f64 {
        value + h * derivatives[0] + 0.5 * h * h * derivatives[1]
    }

    fn slot(vr: ValueReference, base: ValueReference) -> Option<usize> {
        vr.checked_sub(base)
            .map(|i| i as usize)
            .filter(|&i| i < MAX_COORDINATES)
    }

    /// Every output must be finite: a load that overflowed is an error naming it, not a NaN
    /// handed to the master.
    fn check_outputs(&self) -> Result<(), String> {
        let Some(solver) = &self.solver else {
            return Ok(());
        };
        let l = solver.loads();
        let root = RootLoads::of(solver);
        let named = [
            ("CL", l.cl),
            ("CDi", l.cdi),
            ("CM", l.cm),
            ("root_shear_N", root.shear_n),
            ("root_bending_N_m", root.bending_n_m),
        ];
        let bad = named
            .iter()
            .map(|(n, v)| (n.to_string(), *v))
            .chain(
                l.generalized_forces
                    .iter()
                    .enumerate()
                    .map(|(i, v)| (slot_name("Q", i), *v)),
            )
            .chain(
                l.strip_cn
                    .iter()
                    .chain(&l.strip_cm)
                    .map(|v| ("sectional cn or cm".to_string(), *v)),
            )
            .find(|(_, v)| !v.is_finite());
        match bad {
            Some((name, v)) => Err(format!(
                "output {name} = {v} is not finite at t = {} s: the loads overflowed (check U, rho and the motion)",
                solver.time()
            )),
            None => Ok(()),
        }
    }

    /// Unused coordinate slots must hold zero: a motion the basis cannot represent is an error.
    fn check_unused_slots(&self, n: usize) -> Result<(), ModelError> {
        for i in n..MAX_COORDINATES {
            for (prefix, value, derivatives) in [
                ("q", self.q[i], self.q_derivatives[i]),
                ("qdot", self.qdot[i], self.qdot_derivatives[i]),
            ] {
                if value != 0.0 || derivatives != [0.0; 2] {
                    let what = if value != 0.0 {
                        format!("= {value}")
                    } else {
                        format!("has derivatives {derivatives:?}")
                    };
                    return Err(ModelError::new(format!(
                        "input {} {what}, not zero, but the shape basis has only {n} coordinates",
                        slot_name(prefix, i)
                    )));
                }
            }
        }
        Ok(())
    }
}

/// The root leading edge, the gust's reference station (m, body frame x).
const ROOT_LEADING_EDGE_X_M: f64 = 0.0;

fn gust_error(e: VlmError) -> ModelError {
    ModelError::new(format!("the gust is not valid: {e}"))
}

fn vlm_step_error(e: VlmError) -> StepError {
    match e {
        // The wake blew up (the solver state is unchanged): a shorter step may get through.
        VlmError::WakeBlowUp(m) => StepError::Discard(format!("vortex-lattice wake blew up: {m}")),
        other => StepError::Error(format!("vortex-lattice step failed: {other}")),
    }
}

impl Model for UvlmAero {
    fn info() -> ModelInfo {
        let mut variables = Vec::new();
        for (i, (name, unit, start, description)) in REAL_PARAMETERS.iter().enumerate() {
            variables.push(real(
                name.to_string(),
                i as ValueReference,
                description.to_string(),
                Causality::Parameter,
                Some(*start),
                *unit,
            ));
        }
        for (i, (name, start, description)) in INTEGER_PARAMETERS.iter().enumerate() {
            variables.push(Variable {
                name: name.to_string(),
                value_reference: integer_vr(i),
                description: description.to_string(),
                causality: Causality::Parameter,
                variability: Variability::Fixed,
                kind: VariableType::Integer {
                    start: Some(*start),
                },
            });
        }
        for (i, (name, start, _, description)) in STRING_PARAMETERS.iter().enumerate() {
            variables.push(Variable {
                name: name.to_string(),
                value_reference: i as ValueReference,
                description: description.to_string(),
                causality: Causality::Parameter,
                variability: Variability::Fixed,
                kind: VariableType::String { start: Some(start) },
            });
        }
        variables.push(Variable {
            name: "n_coordinates".into(),
            value_reference: N_COORDINATES_VR,
            description: format!("number of generalized coordinates of the shape basis (2 for the rigid pair, else the mode count; at most {MAX_COORDINATES})"),
            causality: Causality::CalculatedParameter,
            variability: Variability::Fixed,
            kind: VariableType::Integer { start: None },
        });
        let unused = "; 0 and unused beyond n_coordinates";
        let coordinate = |i: usize| {
            match i {
            0 => "rigid basis: plunge h of the elastic axis (m, up); modal: amplitude of mode 1".to_string(),
            1 => "rigid basis: pitch alpha about the elastic axis (rad, nose up, added to alpha0_deg); modal: amplitude of mode 2".to_string(),
            _ => format!("modal basis: amplitude of mode {}", i + 1),
        }
        };
        for i in 0..MAX_COORDINATES {
            variables.push(real(
                slot_name("q", i),
                Q_VR + i as u32,
                format!(
                    "generalized coordinate {}: {}{unused}",
                    i + 1,
                    coordinate(i)
                ),
                Causality::Input,
                Some(0.0),
                None,
            ));
        }
        for i in 0..MAX_COORDINATES {
            variables.push(real(
                slot_name("qdot", i),
                QDOT_VR + i as u32,
                format!("rate of q[{}] (per second){unused}", i + 1),
                Causality::Input,
                Some(0.0),
                None,
            ));
        }
        variables.push(real(
            "w_gust",
            W_GUST_VR,
            format!("{OPTIONAL_INPUT}, used with gust_shape input: vertical gust velocity arriving at the root leading edge (m/s, up); kept as a history in the FMU state and applied downstream with the convection delay x / U"),
            Causality::Input,
            Some(0.0),
            Some("m/s"),
        ));
        for i in 0..MAX_COORDINATES {
            let meaning = match i {
                0 => "rigid basis: vertical force on the whole wing (N, up); modal: generalized force of mode 1 on the semispan",
                1 => "rigid basis: moment about the elastic axis (N m, nose up); modal: generalized force of mode 2 on the semispan",
                _ => "modal basis: generalized force (virtual work per unit q) on the semispan",
            };
            variables.push(real(
                slot_name("Q", i),
                FORCE_VR + i as u32,
                format!("generalized aerodynamic force {}: {meaning}{unused}", i + 1),
                Causality::Output,
                None,
                None,
            ));
        }
        for (vr, name, description) in [
            (CL_VR, "CL", "lift coefficient of the whole wing: force along z / (0.5 rho U^2 S), S both semispans"),
            (CDI_VR, "CDi", "induced-drag coefficient: force along the free stream / (0.5 rho U^2 S)"),
            (CM_VR, "CM", "pitching-moment coefficient about the elastic axis at the root (nose up) / (0.5 rho U^2 S c), c the mean geometric chord"),
        ] {
            variables.push(real(name, vr, description, Causality::Output, None, None));
        }
        for (vr, name, description, unit) in [
            (W_GUST_AT_ROOT_LE_VR, "w_gust_at_root_le", "vertical gust velocity at the root leading edge (m/s, up); 0 with gust_shape none", "m/s"),
            (ROOT_SHEAR_VR, "root_shear_N", "wing-root shear force: vertical aerodynamic force of the semispan (N, up)", "N"),
            (ROOT_BENDING_VR, "root_bending_N_m", "wing-root bending moment: moment of the semispan's vertical aerodynamic force about the x axis at the root (N m, positive tip up)", "N.m"),
        ] {
            variables.push(real(name, vr, description, Causality::Output, None, Some(unit)));
        }
        for k in 0..SECTION_STATIONS {
            variables.push(real(
                slot_name("cn", k),
                CN_STATION_VR + k as u32,
                format!(
                    "sectional normal-force coefficient at y_station[{}] = {} semispan",
                    k + 1,
                    station_fraction(k)
                ),
                Causality::Output,
                None,
                None,
            ));
        }
        for k in 0..SECTION_STATIONS {
            variables.push(real(slot_name("cm", k), CM_STATION_VR + k as u32, format!("sectional pitching-moment coefficient about the elastic axis (nose up) at y_station[{}] = {} semispan", k + 1, station_fraction(k)), Causality::Output, None, None));
        }
        for k in 0..SECTION_STATIONS {
            variables.push(real(
                slot_name("y_station", k),
                Y_STATION_VR + k as u32,
                format!(
                    "spanwise position of sectional station {} (m): {} of semispan_m",
                    k + 1,
                    station_fraction(k)
                ),
                Causality::CalculatedParameter,
                None,
                Some("m"),
            ));
        }
        ModelInfo {
            model_identifier: "UvlmAero",
            guid: GUID,
            description: "Unsteady vortex-lattice aerodynamics of a wing (Strganac & Mook): generalized coordinates in, generalized aerodynamic forces and total and sectional coefficients out",
            can_interpolate_inputs: true,
            max_output_derivative_order: 2,
            default_experiment: (0.0, 1.0, 0.025),
            units: vec![
                UnitDefinition { name: "m", kg: 0, m: 1, s: 0, rad: 0 },
                UnitDefinition { name: "m/s", kg: 0, m: 1, s: -1, rad: 0 },
                UnitDefinition { name: "kg/m3", kg: 1, m: -3, s: 0, rad: 0 },
                UnitDefinition { name: "N", kg: 1, m: 1, s: -2, rad: 0 },
                UnitDefinition { name: "N.m", kg: 1, m: 2, s: -2, rad: 0 },
            ],
            variables,
        }
    }

    fn instantiate(resources: Option<&Path>) -> Result<Self, ModelError> {
        Ok(UvlmAero {
            reals: REAL_PARAMETERS.map(|p| p.2),
            integers: INTEGER_PARAMETERS.map(|p| p.1),
            strings: STRING_PARAMETERS.map(|p| p.1.to_string()),
            resources: resources.map(Path::to_path_buf),
            q: [0.0; MAX_COORDINATES],
            qdot: [0.0; MAX_COORDINATES],
            q_derivatives: [[0.0; 2]; MAX_COORDINATES],
            qdot_derivatives: [[0.0; 2]; MAX_COORDINATES],
            motion: [0.0; MAX_COORDINATES],
            earlier_motion: None,
            w_gust: 0.0,
            w_gust_derivatives: [0.0; 2],
            solver: None,
            warnings: Vec::new(),
        })
    }

    fn set_real(&mut self, vr: ValueReference, value: f64) -> Result<(), ModelError> {
        if let Some(i) = Self::slot(vr, Q_VR) {
            self.q[i] = value;
            self.q_derivatives[i] = [0.0; 2];
        } else if let Some(i) = Self::slot(vr, QDOT_VR) {
            self.qdot[i] = value;
            self.qdot_derivatives[i] = [0.0; 2];
        } else if vr == W_GUST_VR {
            if !value.is_finite() {
                return Err(ModelError::new(format!(
                    "input w_gust = {value} m/s is not finite"
                )));
            }
            self.w_gust = value;
            self.w_gust_derivatives = [0.0; 2];
        } else if let Some(slot) = self.reals.get_mut(vr as usize) {
            *slot = value;
        } else {
            return Err(ModelError::new(format!(
                "real value reference {vr} cannot be set"
            )));
        }
        Ok(())
    }

    fn get_real(&self, vr: ValueReference) -> Result<f64, ModelError> {
        let loads = self.solver.as_ref().map(|s| s.loads());
        let force = |i: usize| {
            loads
                .and_then(|l| l.generalized_forces.get(i).copied())
                .unwrap_or(0.0)
        };
        let value = if let Some(i) = Self::slot(vr, Q_VR) {
            self.q[i]
        } else if let Some(i) = Self::slot(vr, QDOT_VR) {
            self.qdot[i]
        } else if let Some(i) = Self::slot(vr, FORCE_VR) {
            force(i)
        } else if (CN_STATION_VR..CN_STATION_VR + SECTION_STATIONS as u32).contains(&vr) {
            self.sectional((vr - CN_STATION_VR) as usize, |l| &l.strip_cn)
        } else if (CM_STATION_VR..CM_STATION_VR + SECTION_STATIONS as u32).contains(&vr) {
            self.sectional((vr - CM_STATION_VR) as usize, |l| &l.strip_cm)
        } else if (Y_STATION_VR..Y_STATION_VR + SECTION_STATIONS as u32).contains(&vr) {
            station_fraction((vr - Y_STATION_VR) as usize) * self.real_parameter("semispan_m")
        } else {
            match vr {
                CL_VR => loads.map_or(0.0, |l| l.cl),
                CDI_VR => loads.map_or(0.0, |l| l.cdi),
                CM_VR => loads.map_or(0.0, |l| l.cm),
                W_GUST_VR => self.w_gust,
                W_GUST_AT_ROOT_LE_VR => self.solver.as_ref().map_or(0.0, |s| {
                    s.gust().map_or(0.0, |g| {
                        g.vertical_velocity(ROOT_LEADING_EDGE_X_M, s.time())
                    })
                }),
                ROOT_SHEAR_VR => self.root_loads().shear_n,
                ROOT_BENDING_VR => self.root_loads().bending_n_m,
                _ => *self
                    .reals
                    .get(vr as usize)
                    .ok_or_else(|| ModelError::new(format!("unknown real value reference {vr}")))?,
            }
        };
        Ok(value)
    }

    fn set_integer(&mut self, vr: ValueReference, value: i32) -> Result<(), ModelError> {
        let slot = integer_index(vr)
            .map(|i| &mut self.integers[i])
            .ok_or_else(|| {
                ModelError::new(format!("integer value reference {vr} cannot be set"))
            })?;
        *slot = value;
        Ok(())
    }

    fn get_integer(&self, vr: ValueReference) -> Result<i32, ModelError> {
        if vr == N_COORDINATES_VR {
            return Ok(self.n_coordinates() as i32);
        }
        integer_index(vr)
            .map(|i| self.integers[i])
            .ok_or_else(|| ModelError::new(format!("unknown integer value reference {vr}")))
    }

    fn set_string(&mut self, vr: ValueReference, value: &str) -> Result<(), ModelError> {
        let (name, _, allowed, _) = STRING_PARAMETERS
            .get(vr as usize)
            .ok_or_else(|| ModelError::new(format!("unknown string value reference {vr}")))?;
        if !allowed.is_empty() && !allowed.contains(&value) {
            return Err(ModelError::new(format!(
                "parameter {name} = '{}' is not one of: {}",
                abbreviate(value, ECHO_CHARS),
                allowed.join(", ")
            )));
        }
        self.strings[vr as usize] = value.to_string();
        Ok(())
    }

    fn get_string(&self, vr: ValueReference) -> Result<String, ModelError> {
        self.strings
            .get(vr as usize)
            .cloned()
            .ok_or_else(|| ModelError::new(format!("unknown string value reference {vr}")))
    }

    fn set_real_input_derivative(
        &mut self,
        vr: ValueReference,
        order: u32,
        value: f64,
    ) -> Result<(), ModelError> {
        let k = order as usize - 1;
        if let Some(i) = Self::slot(vr, Q_VR) {
            self.q_derivatives[i][k] = value;
        } else if let Some(i) = Self::slot(vr, QDOT_VR) {
            self.qdot_derivatives[i][k] = value;
        } else if vr == W_GUST_VR {
            if !value.is_finite() {
                return Err(ModelError::new(format!(
                    "derivative {order} of input w_gust = {value} is not finite"
                )));
            }
            self.w_gust_derivatives[k] = value;
        } else {
            return Err(ModelError::new(format!(
                "value reference {vr} is not an input"
            )));
        }
        Ok(())
    }

    fn initialize(&mut self, start_time: f64) -> Result<(), ModelError> {
        let config = self.config()?;
        let basis = self.basis()?;
        let mut gust = self.gust()?;
        if let Some(g) = gust
            .as_mut()
            .filter(|g| matches!(g.shape(), GustShape::Input(_)))
        {
            g.record_input(start_time, self.w_gust)
                .map_err(gust_error)?;
        }
        let n = basis.len();
        let mut solver = UnsteadySolver::new(&config, basis)
            .map_err(|e| ModelError::new(format!("the vortex-lattice case is not valid: {e}")))?;
        self.check_unused_slots(n)?;
        solver.set_gust(gust);
        if self.string_parameter("start") == "steady" {
            solver.start_from_steady(&self.q[..n]).map_err(|e| {
                ModelError::new(format!("start = 'steady': the steady solution failed: {e}"))
            })?;
            let unsettled = solver.steady_start().and_then(|s| s.unsettled_warning());
            self.warnings
                .extend(unsettled.map(|w| format!("start = 'steady': {w}")));
        }
        self.motion = self.q;
        self.earlier_motion = None;
        self.solver = Some(solver);
        self.check_outputs().map_err(ModelError::new)
    }

    fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.warnings)
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), StepError> {
        let n = self.n_coordinates();
        self.check_unused_slots(n)?;
        let q: Vec<f64> = (0..n)
            .map(|i| Self::extrapolate(self.q[i], self.q_derivatives[i], h))
            .collect();
        let qdot: Vec<f64> = if self.string_parameter("qdot_source") == "difference" {
            (0..n)
                .map(|i| {
                    let earlier = self.earlier_motion.map(|(e, h1)| (e[i], h1));
                    backward_difference(q[i], self.motion[i], earlier, h)
                })
                .collect()
        } else {
            (0..n)
                .map(|i| Self::extrapolate(self.qdot[i], self.qdot_derivatives[i], h))
                .collect()
        };
        if let Some(i) = q.iter().chain(&qdot).position(|x| !x.is_finite()) {
            return Err(StepError::Error(format!(
                "the extrapolated end-of-step motion is not finite (entry {i})"
            )));
        }
        let solver = self
            .solver
            .as_mut()
            .ok_or_else(|| StepError::Error("the model is not initialized".into()))?;
        // A failed step leaves these samples; the retry rewrites them (they are at or after t).
        if let Some(gust) = solver
            .gust_mut()
            .filter(|g| matches!(g.shape(), GustShape::Input(_)))
        {
            // The input holds w_gust(t) and its derivatives; the wing needs the velocity that
            // arrives at the root leading edge until the end of the step.
            let end = Self::extrapolate(self.w_gust, self.w_gust_derivatives, h);
            let input_error = |e: VlmError| StepError::Error(format!("input {e}"));
            gust.record_input(t, self.w_gust).map_err(input_error)?;
            gust.record_input(t + h, end).map_err(input_error)?;
        }
        solver.advance(h, &q, &qdot).map_err(vlm_step_error)?;
        self.earlier_motion = Some((self.motion, h));
        self.motion[..n].copy_from_slice(&q);
        self.check_outputs().map_err(StepError::Error)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn initialized(setup: impl FnOnce(&mut UvlmAero)) -> Result<UvlmAero, ModelError> {
        let mut model = UvlmAero::instantiate(None).unwrap();
        model.set_string(3, "prescribed").unwrap();
        setup(&mut model);
        model.initialize(0.0)?;
        Ok(model)
    }

    fn parameter(name: &str) -> ValueReference {
        UvlmAero::info()
            .variables
            .iter()
            .find(|v| v.name == name && v.causality == Causality::Parameter)
            .expect("declared")
            .value_reference
    }

    #[test]
    fn bad_gusts_are_errors_naming_the_variable_and_value() {
        let shape = parameter("gust_shape");
        let cases: [(&str, &str, f64, &str); 3] = [
            (
                "one_minus_cosine",
                "gust_length_m",
                0.0,
                "gust_length_m = 0",
            ),
            (
                "von_karman",
                "turbulence_scale_m",
                -3.0,
                "turbulence_scale_m = -3",
            ),
            ("sharp_edged", "gust_start_m", -1.0, "gust_start_m = -1"),
        ];
        for (kind, name, value, expect) in cases {
            let e = initialized(|m| {
                m.set_string(shape, kind).unwrap();
                m.set_real(parameter(name), value).unwrap();
            })
            .unwrap_err();
            assert!(e.0.contains(expect), "{kind}: {}", e.0);
        }
        let mut m = UvlmAero::instantiate(None).unwrap();
        let e = m.set_string(shape, "gale").unwrap_err();
        assert!(e.0.contains("gust_shape = 'gale'"), "{}", e.0);
        let e = m.set_real(W_GUST_VR, f64::NAN).unwrap_err();
        assert!(e.0.contains("w_gust = NaN"), "{}", e.0);
        let e = initialized(|m| {
            m.set_integer(parameter("turbulence_seed"), -1).unwrap();
        })
        .unwrap_err();
        assert!(e.0.contains("turbulence_seed = -1"), "{}", e.0);
    }

    #[test]
    fn the_fmu_path_equals_the_solver_step_for_step() {
        let mut model = initialized(|_| {}).unwrap();
        let mut solver =
            UnsteadySolver::new(&model.config().unwrap(), model.basis().unwrap()).unwrap();
        for n in 1..=5 {
            let alpha = 0.01 * n as f64;
            model.set_real(Q_VR + 1, alpha).unwrap();
            model.set_real(QDOT_VR + 1, 0.4).unwrap();
            model.do_step(0.025 * (n - 1) as f64, 0.025).unwrap();
            solver.advance(0.025, &[0.0, alpha], &[0.0, 0.4]).unwrap();
            assert_eq!(model.get_real(CL_VR).unwrap(), solver.loads().cl);
            assert_eq!(
                model.get_real(FORCE_VR + 1).unwrap(),
                solver.loads().generalized_forces[1]
            );
        }
        assert!(model.get_real(CL_VR).unwrap() > 0.0);
    }

    #[test]
    fn input_derivatives_place_the_wing_at_the_extrapolated_motion() {
        let mut held = initialized(|_| {}).unwrap();
        let mut extrapolated = held.clone();
        held.set_real(Q_VR + 1, 0.03).unwrap();
        held.do_step(0.0, 0.025).unwrap();
        extrapolated.set_real(Q_VR + 1, 0.01).unwrap();
        extrapolated
            .set_real_input_derivative(Q_VR + 1, 1, 0.4)
            .unwrap();
        extrapolated
            .set_real_input_derivative(Q_VR + 1, 2, 32.0)
            .unwrap();
        extrapolated.do_step(0.0, 0.025).unwrap();
        // 0.01 + 0.025 * 0.4 + 0.5 * 0.025^2 * 32 = 0.03.
        let (a, b) = (
            held.get_real(CL_VR).unwrap(),
            extrapolated.get_real(CL_VR).unwrap(),
        );
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }

    #[test]
    fn sectional_stations_interpolate_the_strips() {
        let mut model = initialized(|_| {}).unwrap();
        model.do_step(0.0, 0.025).unwrap();
        let loads = model.solver.as_ref().unwrap().loads().clone();
        // 8 uniform strips on a 4 m semispan: centres at 0.25, 0.75, ...; station 1 (y = 0.2 m)
        // is held at the first strip, station 2 (y = 0.6 m) lies 70 % of the way to the second.
        assert_eq!(model.get_real(CN_STATION_VR).unwrap(), loads.strip_cn[0]);
        let expected = loads.strip_cn[0] + 0.7 * (loads.strip_cn[1] - loads.strip_cn[0]);
        assert!((model.get_real(CN_STATION_VR + 1).unwrap() - expected).abs() < 1e-12);
        assert_eq!(model.get_real(Y_STATION_VR + 9).unwrap(), 3.8);
    }

    #[test]
    fn bad_parameters_and_inputs_are_named() {
        type Setup = Box<dyn Fn(&mut UvlmAero)>;
        let tolerance_vr = REAL_PARAMETERS
            .iter()
            .position(|p| p.0 == "wake_tolerance")
            .expect("declared") as u32;
        let cases: [(Setup, &str); 7] = [
            (
                Box::new(move |m| m.set_real(tolerance_vr, 0.5).unwrap()),
                "parameter wake_tolerance = 0.5 must lie in (0, 0.1]",
            ),
            (
                Box::new(move |m| m.set_real(tolerance_vr, 0.0).unwrap()),
                "parameter wake_tolerance = 0 must lie in (0, 0.1]",
            ),
            (
                Box::new(|m| m.set_real(7, -3.0).unwrap()),
                "parameter U = -3 must be positive",
            ),
            (
                Box::new(|m| m.set_integer(0, 0).unwrap()),
                "parameter chordwise_panels = 0 must be 1..=400",
            ),
            (
                Box::new(|m| m.set_string(4, "/nonexistent/modes.json").unwrap()),
                "modeset_file = '/nonexistent/modes.json': cannot read",
            ),
            (
                Box::new(|m| m.set_real(Q_VR + 4, 0.1).unwrap()),
                "input q[5] = 0.1",
            ),
            (
                Box::new(|m| m.set_real(9, 95.0).unwrap()),
                "alpha0_deg = 95 must be smaller than 90",
            ),
        ];
        for (setup, needle) in cases {
            let e = initialized(setup).unwrap_err().0;
            assert!(e.contains(needle), "'{e}' lacks '{needle}'");
        }
        let mut model = UvlmAero::instantiate(None).unwrap();
        let e = model.set_string(3, "rolled").unwrap_err().0;
        assert!(
            e.contains("wake = 'rolled' is not one of: free, prescribed"),
            "{e}"
        );
    }

    #[test]
    fn a_malformed_mode_set_file_is_rejected_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("modes.json");
        std::fs::write(&path, "{ \"version\": 1, \"stations_m\": [0.0, ").unwrap();
        let file = path.display().to_string();
        let e = initialized(|m| m.set_string(4, &file).unwrap())
            .unwrap_err()
            .0;
        assert!(
            e.contains(&format!("modeset_file = '{file}'")) && e.contains("malformed"),
            "{e}"
        );
    }

    /// A mode set of uniform heave (mode 1) and uniform twist about x = 0.25 m (mode 2) moves the
    /// level wing exactly like the rigid plunge-pitch pair, so the modal path must give the same
    /// lift and half the rigid generalized forces (modal ones refer to the one semispan modeled).
    #[test]
    fn a_rigid_like_mode_set_reproduces_the_rigid_basis() {
        use crate::modeset::{Mode, ModeSet, MODE_SET_FORMAT_VERSION};
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("rigid_modes.json");
        let mode = |name: &str, heave: f64, twist: f64| Mode {
            name: name.into(),
            omega_rad_s: 10.0,
            heave: vec![heave; 3],
            twist: vec![twist; 3],
        };
        ModeSet {
            version: MODE_SET_FORMAT_VERSION,
            stations_m: vec![0.0, 2.0, 4.0],
            elastic_axis_x_m: vec![0.25; 3],
            modes: vec![mode("heave", 1.0, 0.0), mode("twist", 0.0, 1.0)],
            mass: vec![vec![1.0, 0.0], vec![0.0, 1.0]],
            stiffness: vec![vec![1.0, 0.0], vec![0.0, 1.0]],
            damping: vec![vec![0.0; 2]; 2],
            gravity_load: vec![0.0; 2],
        }
        .save(&path)
        .unwrap();
        let file = path.display().to_string();
        // No static angle: the modal basis heaves along the body z axis before the static
        // rotation, the rigid one along the inertial z axis, which differ for alpha0_deg != 0.
        let level = |m: &mut UvlmAero| m.set_real(9, 0.0).unwrap();
        let mut rigid = initialized(level).unwrap();
        let mut modal = initialized(|m| {
            level(m);
            m.set_string(4, &file).unwrap()
        })
        .unwrap();
        assert_eq!(modal.get_integer(N_COORDINATES_VR).unwrap(), 2);
        for n in 0..4 {
            let (h, alpha) = (0.01 * n as f64, 0.005 * n as f64);
            for model in [&mut rigid, &mut modal] {
                model.set_real(Q_VR, h).unwrap();
                model.set_real(Q_VR + 1, alpha).unwrap();
                model.set_real(QDOT_VR, 0.4).unwrap();
                model.set_real(QDOT_VR + 1, 0.2).unwrap();
                model.do_step(0.025 * n as f64, 0.025).unwrap();
            }
            let (cl_r, cl_m) = (
                rigid.get_real(CL_VR).unwrap(),
                modal.get_real(CL_VR).unwrap(),
            );
            assert!(
                (cl_r - cl_m).abs() < 1e-9 * cl_r.abs().max(1.0),
                "CL {cl_r} vs {cl_m}"
            );
            for i in 0..2 {
                let q_r = rigid.get_real(FORCE_VR + i).unwrap();
                let q_m = modal.get_real(FORCE_VR + i).unwrap();
                assert!(
                    (q_r - 2.0 * q_m).abs() < 1e-9 * q_r.abs().max(1.0),
                    "Q[{}] {q_r} vs 2 x {q_m}",
                    i + 1
                );
            }
        }
    }

    #[test]
    fn an_unsettled_steady_free_wake_is_a_warning_and_a_settled_one_is_not() {
        let steady_free_wake = |core_radius_m: f64, spanwise: i32| {
            let mut model = UvlmAero::instantiate(None).unwrap();
            model.set_string(5, "steady").unwrap();
            model
                .set_real(parameter("core_radius_m"), core_radius_m)
                .unwrap();
            model
                .set_integer(parameter("spanwise_panels"), spanwise)
                .unwrap();
            model.initialize(0.0).unwrap();
            let start = *model.solver.as_ref().unwrap().steady_start().unwrap();
            (start, model.take_warnings(), model.take_warnings())
        };
        // The default 4 x 8 lattice with its 1e-3 chord core settles in 16 sweeps.
        let (start, warnings, _) = steady_free_wake(1e-3, 8);
        assert!(
            start.settled() && warnings.is_empty(),
            "{start:?} {warnings:?}"
        );
        // 16 spanwise panels and the paper's 1e-4 chord core: the last sweep still moves nodes.
        let (start, warnings, again) = steady_free_wake(1e-4, 16);
        assert!(!start.settled(), "{start:?}");
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert!(
            warnings[0]
                .starts_with("start = 'steady': the steady start's free wake did not settle"),
            "{}",
            warnings[0]
        );
        assert!(again.is_empty(), "a warning is taken once");
    }

    #[test]
    fn a_steady_start_holds_the_converged_loads() {
        let mut model = initialized(|m| m.set_string(5, "steady").unwrap()).unwrap();
        let cl_start = model.get_real(CL_VR).unwrap();
        // 5 degrees on an aspect-ratio-8 wing: CL of about 2 pi AR / (AR + 2) alpha = 0.44.
        assert!((0.3..0.5).contains(&cl_start), "CL = {cl_start}");
        for n in 0..5 {
            model.do_step(0.025 * n as f64, 0.025).unwrap();
        }
        let cl = model.get_real(CL_VR).unwrap();
        assert!(
            (cl - cl_start).abs() < 1e-3 * cl_start,
            "CL drifted from {cl_start} to {cl}"
        );
    }

    #[test]
    fn the_backward_difference_is_exact_for_a_quadratic_over_unequal_steps() {
        let q = |t: f64| 0.3 - 2.0 * t + 5.0 * t * t;
        let (t0, t1, t2) = (0.0, 0.02, 0.05);
        let rate = backward_difference(q(t2), q(t1), Some((q(t0), t1 - t0)), t2 - t1);
        assert!((rate - (-2.0 + 10.0 * t2)).abs() < 1e-12, "{rate}");
    }

    /// Pitch alpha(t) = A sin(w t): with `qdot_source = "difference"` the rate inputs (here
    /// garbage) are ignored and the lift follows the run given the exact rates, to second order
    /// (at the end; the first step's difference is of first order).
    #[test]
    fn rates_from_the_difference_of_q_match_the_exact_rates() {
        let (a, w) = (0.02, 8.0);
        let run = |h: f64, difference: bool| -> f64 {
            let mut model = initialized(|m| {
                if difference {
                    m.set_string(6, "difference").unwrap();
                }
            })
            .unwrap();
            let mut last = 0.0;
            let mut exact = model.clone();
            exact.set_string(6, "input").unwrap();
            let steps = (0.4 / h).round() as usize;
            for n in 0..steps {
                let t = (n + 1) as f64 * h;
                let rate = a * w * (w * t).cos();
                let ignored = if difference { 1e3 } else { rate };
                for (m, rate) in [(&mut model, ignored), (&mut exact, rate)] {
                    m.set_real(Q_VR + 1, a * (w * t).sin()).unwrap();
                    m.set_real(QDOT_VR + 1, rate).unwrap();
                    m.do_step(n as f64 * h, h).unwrap();
                }
                let (x, y) = (
                    model.get_real(CL_VR).unwrap(),
                    exact.get_real(CL_VR).unwrap(),
                );
                last = (x - y).abs();
            }
            last
        };
        assert_eq!(run(0.02, false), 0.0, "identical models agree");
        let (coarse, fine) = (run(0.02, true), run(0.01, true));
        eprintln!(
            "|CL difference - CL exact rate| at 0.4 s: {coarse:.3e} (h = 0.02), {fine:.3e} (h = 0.01)"
        );
        assert!(coarse < 1e-3, "{coarse}");
        assert!(fine < coarse / 3.0, "{fine} vs {coarse}");
    }

    #[test]
    fn a_lattice_beyond_the_memory_limit_is_refused_before_allocating() {
        let e = initialized(|m| {
            m.set_integer(0, 400).unwrap();
            m.set_integer(1, 400).unwrap();
        })
        .unwrap_err()
        .0;
        assert!(
            e.contains("(160000 rings) needs an influence matrix of 190.73 GiB, more than max_matrix_memory_GiB = 2"),
            "{e}"
        );
        let mut model = UvlmAero::instantiate(None).unwrap();
        model.set_integer(0, 200).unwrap();
        model.set_integer(1, 200).unwrap();
        assert!(model.check_parameters().is_err());
        model.set_real(12, 16.0).unwrap();
        model.check_parameters().unwrap();
    }

    #[test]
    fn a_speed_that_overflows_the_loads_is_an_error_not_nan() {
        let e = initialized(|m| m.set_real(7, 1e308).unwrap())
            .unwrap_err()
            .0;
        assert!(
            e.contains("U = 100000000") && e.contains("dynamic pressure of inf Pa"),
            "{e}"
        );
        let e = initialized(|m| m.set_real(7, f64::INFINITY).unwrap())
            .unwrap_err()
            .0;
        assert!(e.contains("parameter U = inf must be finite"), "{e}");
    }

    #[test]
    fn a_mode_set_that_is_not_a_regular_file_or_too_large_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("modes.fifo");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: a valid NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let big = dir.path().join("big.json");
        let file = std::fs::File::create(&big).unwrap();
        file.set_len(crate::modeset::MAX_MODE_SET_BYTES + 1)
            .unwrap();
        for (path, needle) in [
            (
                fifo.to_str().unwrap(),
                "not a regular file (a FIFO, socket or device)",
            ),
            ("/dev/zero", "not a regular file"),
            (
                dir.path().to_str().unwrap(),
                "not a regular file (a directory)",
            ),
            (big.to_str().unwrap(), "67108865 bytes, more than the limit"),
        ] {
            let e = initialized(|m| m.set_string(4, path).unwrap())
                .unwrap_err()
                .0;
            assert!(e.contains(needle), "{path}: {e}");
        }
    }

    #[test]
    fn a_huge_string_value_is_cut_in_messages() {
        let huge = "x".repeat(1 << 20);
        let mut model = UvlmAero::instantiate(None).unwrap();
        let e = model.set_string(3, &huge).unwrap_err().0;
        assert!(e.len() < 400, "{} bytes", e.len());
        assert!(e.contains("... (1048576 bytes in all)"), "{e}");
        let e = initialized(|m| m.set_string(4, &huge).unwrap())
            .unwrap_err()
            .0;
        assert!(e.len() < 1000, "{} bytes", e.len());
    }

    #[test]
    fn the_variable_table_is_a_valid_model_description() {
        crate::fmi::export::model_description::check_model_info(&UvlmAero::info()).unwrap();
    }
}
