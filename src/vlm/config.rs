//! The case description: lifting surfaces, flow, wake model, core radius.

use super::kernel::{Precision, SINGLE_PRECISION_TOLERANCE};
use super::VlmError;
use serde::{Deserialize, Serialize};

/// Distribution of lattice lines along a chord or a span.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Spacing {
    /// Equal panel lengths.
    #[default]
    Uniform,
    /// Cosine clustering. Chordwise: toward the leading and trailing edges. Spanwise: toward both
    /// ends of the surface, or only toward the tip when the root lies on the symmetry plane (the
    /// mirror image then completes the full-span cosine distribution).
    Cosine,
}

/// Spanwise chord law of a surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ChordDistribution {
    /// Chord varies linearly from `root_chord_m` to `tip_chord_m` (trapezoidal planform).
    #[default]
    Linear,
    /// Chord `root_chord_m * sqrt(1 - eta^2)` with eta the spanwise fraction (elliptic planform
    /// when the root is the symmetry plane); `tip_chord_m` is not used.
    Elliptic,
}

/// How the wake moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum WakeModel {
    /// Force-free wake: every node moves with the local fluid velocity (the paper's eq. 2).
    #[default]
    Free,
    /// The wake is convected with the free stream only (flat wake behind a steady wing).
    Prescribed,
}

/// How a step's Biot-Savart sums (at wake nodes, control points, bound legs) are evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum WakeSummation {
    /// The treecode for problems above the measured crossover and tolerances it serves, the
    /// direct sum otherwise.
    #[default]
    Auto,
    /// Always the direct sum (exact, O(N^2) per step): the reference.
    Direct,
    /// The treecode whenever the tolerance allows it, whatever the size (for measurements).
    Tree,
}

/// One lifting surface (a wing or a tail), in the body frame before any motion.
///
/// The surface runs from its root section at `root_le_m` outward along +y over the projected
/// span `span_m`. Each section's chord line lies in a plane y = const. The reference line (at
/// `reference_chord_fraction` of the local chord from the leading edge) is swept back by
/// `sweep_rad` and raised by `dihedral_rad`; sections are twisted nose-up about it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SurfaceSpec {
    /// Name shown in output (e.g. `"wing"`, `"tail"`).
    pub name: String,
    /// Leading edge of the root section (m, body frame).
    pub root_le_m: [f64; 3],
    /// Projected span of this surface from root to tip (m); the semispan when mirrored.
    pub span_m: f64,
    /// Root chord (m).
    pub root_chord_m: f64,
    /// Tip chord (m), for [`ChordDistribution::Linear`].
    pub tip_chord_m: f64,
    /// Spanwise chord law.
    #[serde(default)]
    pub chord_distribution: ChordDistribution,
    /// Sweep of the reference line (rad, positive aft). With the default reference fraction 0
    /// this is the leading-edge sweep.
    #[serde(default)]
    pub sweep_rad: f64,
    /// Chord fraction of the reference line (0 = leading edge, 0.25 = quarter chord).
    #[serde(default)]
    pub reference_chord_fraction: f64,
    /// Dihedral of the reference line (rad, tip up).
    #[serde(default)]
    pub dihedral_rad: f64,
    /// Twist of the root section about the reference line (rad, nose up).
    #[serde(default)]
    pub root_twist_rad: f64,
    /// Twist of the tip section (rad, nose up); linear in between.
    #[serde(default)]
    pub tip_twist_rad: f64,
    /// NACA 4-digit designation whose first two digits give the mean line (e.g. `"2412"`);
    /// `"0000"` (or any `"00xx"`) is a flat plate. Thickness is not modeled.
    #[serde(default = "flat_plate")]
    pub naca4: String,
    /// Number of panels along the chord (>= 1).
    pub chordwise_panels: usize,
    /// Number of panels along the span (>= 1).
    pub spanwise_panels: usize,
    /// Chordwise spacing.
    #[serde(default)]
    pub chordwise_spacing: Spacing,
    /// Spanwise spacing.
    #[serde(default)]
    pub spanwise_spacing: Spacing,
    /// Whether a [`super::ShapeBasis::Modal`] basis deforms this surface (a tail usually not).
    #[serde(default = "yes")]
    pub elastic: bool,
}

fn flat_plate() -> String {
    "0000".into()
}

fn yes() -> bool {
    true
}

impl SurfaceSpec {
    /// A flat, unswept rectangular surface with its root leading edge at the origin.
    pub fn rectangular(span_m: f64, chord_m: f64, chordwise: usize, spanwise: usize) -> Self {
        SurfaceSpec {
            name: "wing".into(),
            root_le_m: [0.0; 3],
            span_m,
            root_chord_m: chord_m,
            tip_chord_m: chord_m,
            chord_distribution: ChordDistribution::Linear,
            sweep_rad: 0.0,
            reference_chord_fraction: 0.0,
            dihedral_rad: 0.0,
            root_twist_rad: 0.0,
            tip_twist_rad: 0.0,
            naca4: flat_plate(),
            chordwise_panels: chordwise,
            spanwise_panels: spanwise,
            chordwise_spacing: Spacing::Uniform,
            spanwise_spacing: Spacing::Uniform,
            elastic: true,
        }
    }

    /// The mean-line parameters (maximum camber m, its chord position p) of `naca4`.
    pub fn camber_parameters(&self) -> Result<(f64, f64), VlmError> {
        let digits: Vec<u32> = self.naca4.chars().filter_map(|c| c.to_digit(10)).collect();
        if digits.len() != 4 || self.naca4.chars().count() != 4 {
            return Err(VlmError::InvalidConfig(format!(
                "surface '{}': naca4 = '{}' is not a 4-digit NACA designation",
                self.name, self.naca4
            )));
        }
        let m = f64::from(digits[0]) / 100.0;
        let p = f64::from(digits[1]) / 10.0;
        if m > 0.0 && p == 0.0 {
            return Err(VlmError::InvalidConfig(format!(
                "surface '{}': naca4 = '{}' has camber but its position digit is 0",
                self.name, self.naca4
            )));
        }
        Ok((m, p))
    }

    fn validate(&self) -> Result<(), VlmError> {
        let name = &self.name;
        let bad = |m: String| Err(VlmError::InvalidConfig(format!("surface '{name}': {m}")));
        let degenerate = |m: String| {
            Err(VlmError::DegenerateGeometry(format!(
                "surface '{name}': {m}"
            )))
        };
        let reals = [
            ("root_le_m[0]", self.root_le_m[0]),
            ("root_le_m[1]", self.root_le_m[1]),
            ("root_le_m[2]", self.root_le_m[2]),
            ("span_m", self.span_m),
            ("root_chord_m", self.root_chord_m),
            ("tip_chord_m", self.tip_chord_m),
            ("sweep_rad", self.sweep_rad),
            ("reference_chord_fraction", self.reference_chord_fraction),
            ("dihedral_rad", self.dihedral_rad),
            ("root_twist_rad", self.root_twist_rad),
            ("tip_twist_rad", self.tip_twist_rad),
        ];
        if let Some((field, v)) = reals.iter().find(|(_, v)| !v.is_finite()) {
            return bad(format!("{field} = {v} is not finite"));
        }
        if self.span_m <= 0.0 {
            return degenerate(format!("span_m = {} must be positive", self.span_m));
        }
        if self.root_chord_m <= 0.0 {
            return degenerate(format!(
                "root_chord_m = {} must be positive",
                self.root_chord_m
            ));
        }
        if self.chord_distribution == ChordDistribution::Linear && self.tip_chord_m < 0.0 {
            return degenerate(format!(
                "tip_chord_m = {} must not be negative",
                self.tip_chord_m
            ));
        }
        if self.chordwise_panels == 0 {
            return degenerate("chordwise_panels = 0".into());
        }
        if self.spanwise_panels == 0 {
            return degenerate("spanwise_panels = 0".into());
        }
        let right_angle = std::f64::consts::FRAC_PI_2 * 0.999;
        for (field, v) in [
            ("sweep_rad", self.sweep_rad),
            ("dihedral_rad", self.dihedral_rad),
            ("root_twist_rad", self.root_twist_rad),
            ("tip_twist_rad", self.tip_twist_rad),
        ] {
            if v.abs() >= right_angle {
                return bad(format!(
                    "{field} = {v} must be smaller than pi/2 in magnitude"
                ));
            }
        }
        if !(0.0..=1.0).contains(&self.reference_chord_fraction) {
            return bad(format!(
                "reference_chord_fraction = {} must lie in [0, 1]",
                self.reference_chord_fraction
            ));
        }
        self.camber_parameters().map(|_| ())
    }
}

/// A complete vortex-lattice case: surfaces, flow, wake model, regularization.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UvlmConfig {
    /// The lifting surfaces; surface 0 is the main wing and sets the reference area and chord.
    pub surfaces: Vec<SurfaceSpec>,
    /// Whether the plane y = 0 is a plane of symmetry: the mirror image of every surface and its
    /// wake is included through Biot-Savart, and loads refer to the whole (mirrored) wing.
    pub symmetry: bool,
    /// Free-stream speed U (m/s), along +x.
    pub freestream_m_s: f64,
    /// Air density rho (kg/m^3).
    pub density_kg_m3: f64,
    /// Static angle of attack phi (rad, nose up), applied as a rotation of the wing about the
    /// basis' elastic axis; the free stream stays along +x.
    pub static_angle_rad: f64,
    /// Free or prescribed (free-stream convected) wake.
    pub wake: WakeModel,
    /// Far-wake truncation: keep at most this many rows of wake rings (None = keep all).
    pub max_wake_rows: Option<usize>,
    /// Vortex core radius (m, physical length): the Biot-Savart kernel of a segment at distance d
    /// is regularized as d / (d^2 + r_c^2) instead of 1 / d. Must be positive.
    pub core_radius_m: f64,
    /// Relative tolerance of a step's Biot-Savart sums (wake nodes, control points, bound legs),
    /// in (0, 0.1]: large ones are summed by the treecode ([`super::treecode`]) with max |error|
    /// / max |v| under it, small ones directly (exact). Case files without it get
    /// [`DEFAULT_WAKE_TOLERANCE`].
    #[serde(default = "default_wake_tolerance")]
    pub wake_tolerance: f64,
    /// Direct sum, treecode, or the faster of the two by size (the default).
    #[serde(default)]
    pub wake_summation: WakeSummation,
}

/// Default relative tolerance of the free wake's Biot-Savart sum: its velocity error (1e-4 of the
/// largest induced speed) is far below the lattice's discretization error.
pub const DEFAULT_WAKE_TOLERANCE: f64 = 1e-4;

fn default_wake_tolerance() -> f64 {
    DEFAULT_WAKE_TOLERANCE
}

impl UvlmConfig {
    /// The arithmetic of the step's Biot-Savart sums at the wake nodes, the control points and,
    /// from the older wake, the bound legs (the bound rings and the newest wake rows are always
    /// summed at the legs in double precision, see [`super::loads::leg_relative_velocity`]):
    /// single precision for a free wake whose
    /// `wake_tolerance` is at least [`SINGLE_PRECISION_TOLERANCE`] (unless `wake_summation` is
    /// [`WakeSummation::Direct`], the exact reference), double precision otherwise. A prescribed
    /// wake's sums grow only linearly with the steps and stay exact.
    pub fn summation_precision(&self) -> Precision {
        let fast = self.wake == WakeModel::Free
            && self.wake_summation != WakeSummation::Direct
            && self.wake_tolerance >= SINGLE_PRECISION_TOLERANCE;
        if fast {
            Precision::Single
        } else {
            Precision::Double
        }
    }

    /// This configuration with every Biot-Savart sum exact ([`WakeSummation::Direct`], double
    /// precision): for derivatives by differences, which an approximate sum would spoil.
    pub fn with_exact_sums(&self) -> UvlmConfig {
        UvlmConfig {
            wake_summation: WakeSummation::Direct,
            ..self.clone()
        }
    }

    /// A mirrored single wing with a prescribed wake, no static angle, and a core radius of
    /// 1e-4 of its root chord.
    pub fn single_wing(surface: SurfaceSpec, freestream_m_s: f64, density_kg_m3: f64) -> Self {
        let core_radius_m = 1e-4 * surface.root_chord_m;
        UvlmConfig {
            surfaces: vec![surface],
            symmetry: true,
            freestream_m_s,
            density_kg_m3,
            static_angle_rad: 0.0,
            wake: WakeModel::Prescribed,
            max_wake_rows: None,
            core_radius_m,
            wake_tolerance: DEFAULT_WAKE_TOLERANCE,
            wake_summation: WakeSummation::Auto,
        }
    }

    /// Check every field; the error names the first offending field and its value.
    pub fn validate(&self) -> Result<(), VlmError> {
        let bad = |m: String| Err(VlmError::InvalidConfig(m));
        if self.surfaces.is_empty() {
            return Err(VlmError::DegenerateGeometry(
                "the case has no surfaces".into(),
            ));
        }
        for s in &self.surfaces {
            s.validate()?;
            if self.symmetry && s.root_le_m[1] < 0.0 {
                return bad(format!(
                    "surface '{}': root_le_m[1] = {} lies on the mirror side of the symmetry plane",
                    s.name, s.root_le_m[1]
                ));
            }
        }
        for (field, v) in [
            ("freestream_m_s", self.freestream_m_s),
            ("density_kg_m3", self.density_kg_m3),
            ("static_angle_rad", self.static_angle_rad),
            ("core_radius_m", self.core_radius_m),
        ] {
            if !v.is_finite() {
                return bad(format!("{field} = {v} is not finite"));
            }
        }
        if self.freestream_m_s <= 0.0 {
            return bad(format!(
                "freestream_m_s = {} must be positive",
                self.freestream_m_s
            ));
        }
        if self.density_kg_m3 <= 0.0 {
            return bad(format!(
                "density_kg_m3 = {} must be positive",
                self.density_kg_m3
            ));
        }
        if self.core_radius_m <= 0.0 {
            return bad(format!(
                "core_radius_m = {} must be positive",
                self.core_radius_m
            ));
        }
        if self.static_angle_rad.abs() >= std::f64::consts::FRAC_PI_2 {
            return bad(format!(
                "static_angle_rad = {} must be smaller than pi/2 in magnitude",
                self.static_angle_rad
            ));
        }
        if !(self.wake_tolerance > 0.0 && self.wake_tolerance <= 0.1) {
            return bad(format!(
                "wake_tolerance = {} must lie in (0, 0.1]",
                self.wake_tolerance
            ));
        }
        if self.max_wake_rows == Some(0) {
            return bad("max_wake_rows = 0 leaves no wake to carry the Kutta condition".into());
        }
        Ok(())
    }

    /// Dynamic pressure 0.5 rho U^2 (Pa).
    pub fn dynamic_pressure_pa(&self) -> f64 {
        0.5 * self.density_kg_m3 * self.freestream_m_s * self.freestream_m_s
    }
}
