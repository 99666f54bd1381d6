//! The atmosphere: a vertical gust frozen in the air and convected with the free stream.
//!
//! Taylor's hypothesis: the air carries a vertical velocity w_g (m/s, positive up, inertial z)
//! that does not change as it drifts downstream at the free-stream speed U. The field is uniform
//! in span, so it is a function of one variable, the time `tau = t - (x - x_ref) / U` (s) at
//! which the air now at x passed the reference station `x_ref` (the root leading edge):
//!
//! ```text
//! w_g(x, t) = W(t - (x - x_ref) / U)
//! ```
//!
//! W is one of the built-in shapes, which start at a front that lies `start_m` ahead of the
//! reference station at t = 0 and is zero ahead of it, or a user time series of the velocity
//! arriving at the reference station ([`GustShape::Input`]). The solver adds w_g to the normal
//! wash of every bound control point and, for a free wake, to the velocity of every wake node;
//! [`GustField::normal_wash`] gives the former for any set of points, for a linearized lattice
//! whose gust input is that vector.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use super::VlmError;

/// Number of sinusoids that synthesize a von Karman field.
const TURBULENCE_COMPONENTS: usize = 512;
/// The synthesized wavenumbers span this many decades on each side of 1 / L.
const TURBULENCE_DECADES: f64 = 3.0;
/// The von Karman constant a = 1.339 of the spectrum's scale (so that L is the integral scale).
const VON_KARMAN_A: f64 = 1.339;

/// How the gust velocity varies along the distance behind its front.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum GustShape {
    /// w = (w_ds / 2) (1 - cos(pi d / H)) for 0 <= d <= 2H, d the distance behind the front: the
    /// discrete gust of CS-25.341 with gradient length H (the whole gust is 2H long).
    OneMinusCosine {
        /// Gradient length H (m, > 0).
        gradient_length_m: f64,
        /// Design velocity w_ds (m/s, up).
        velocity_m_s: f64,
    },
    /// w = w0 behind the front: Kuessner's sharp-edged gust.
    SharpEdged {
        /// Velocity behind the front (m/s, up).
        velocity_m_s: f64,
    },
    /// w = w0 sin(2 pi d / lambda) behind the front: Sears' sinusoidal gust.
    Sinusoidal {
        /// Wavelength lambda (m, > 0).
        wavelength_m: f64,
        /// Amplitude w0 (m/s).
        amplitude_m_s: f64,
    },
    /// Continuous turbulence with the von Karman spectrum, behind the front.
    VonKarman(Turbulence),
    /// The velocity arriving at the reference station, as a time series.
    Input(GustHistory),
}

/// A vertical gust field frozen in the air (see the module documentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GustField {
    shape: GustShape,
    /// The reference station x_ref (m, inertial): the root leading edge.
    reference_x_m: f64,
    /// Convection speed, the free stream U (m/s).
    freestream_m_s: f64,
    /// Distance of the front ahead of the reference station at t = 0 (m, >= 0).
    start_m: f64,
}

impl GustField {
    /// A gust of `shape` whose front lies `start_m` (m) ahead of the reference station
    /// `reference_x_m` (m) at t = 0, convected at `freestream_m_s` (m/s). `start_m` is not used by
    /// [`GustShape::Input`], whose series is given at the reference station.
    pub fn new(
        shape: GustShape,
        reference_x_m: f64,
        freestream_m_s: f64,
        start_m: f64,
    ) -> Result<Self, VlmError> {
        let bad = |m: String| Err(VlmError::InvalidConfig(m));
        let finite = [
            ("gust reference_x_m", reference_x_m),
            ("gust freestream_m_s", freestream_m_s),
            ("gust_start_m", start_m),
        ];
        if let Some((name, v)) = finite.iter().find(|(_, v)| !v.is_finite()) {
            return bad(format!("{name} = {v} is not finite"));
        }
        if freestream_m_s <= 0.0 {
            return bad(format!(
                "gust freestream_m_s = {freestream_m_s} must be positive"
            ));
        }
        if start_m < 0.0 {
            return bad(format!(
                "gust_start_m = {start_m} puts the gust front inside the wing: it must be >= 0 (the front ahead of the root leading edge)"
            ));
        }
        shape.validate()?;
        Ok(GustField {
            shape,
            reference_x_m,
            freestream_m_s,
            start_m,
        })
    }

    /// The shape.
    pub fn shape(&self) -> &GustShape {
        &self.shape
    }

    /// Vertical gust velocity (m/s, up) at inertial position x (m) and time t (s).
    pub fn vertical_velocity(&self, x_m: f64, time_s: f64) -> f64 {
        self.at_reference(time_s - (x_m - self.reference_x_m) / self.freestream_m_s)
    }

    /// Vertical gust velocity (m/s, up) arriving at the reference station at time `tau` (s).
    pub fn at_reference(&self, tau_s: f64) -> f64 {
        let behind_front = self.freestream_m_s * tau_s - self.start_m;
        match &self.shape {
            GustShape::Input(history) => history.at(tau_s),
            _ if behind_front < 0.0 => 0.0,
            GustShape::OneMinusCosine {
                gradient_length_m,
                velocity_m_s,
            } => {
                if behind_front > 2.0 * gradient_length_m {
                    0.0
                } else {
                    0.5 * velocity_m_s * (1.0 - (PI * behind_front / gradient_length_m).cos())
                }
            }
            GustShape::SharpEdged { velocity_m_s } => *velocity_m_s,
            GustShape::Sinusoidal {
                wavelength_m,
                amplitude_m_s,
            } => amplitude_m_s * (2.0 * PI * behind_front / wavelength_m).sin(),
            GustShape::VonKarman(turbulence) => turbulence.at(behind_front),
        }
    }

    /// The normal velocity w_g e_z . n_i (m/s) the gust induces at each point `points[i]` (m,
    /// inertial) with unit normal `normals[i]` at time t (s). The no-penetration right-hand side
    /// of those points gains minus this vector: it is the gust input of a linearized lattice.
    pub fn normal_wash(&self, points: &[[f64; 3]], normals: &[[f64; 3]], time_s: f64) -> Vec<f64> {
        points
            .iter()
            .zip(normals)
            .map(|(p, n)| self.vertical_velocity(p[0], time_s) * n[2])
            .collect()
    }

    /// Record the input velocity `w_m_s` (m/s) arriving at the reference station at `time_s`
    /// (s), for [`GustShape::Input`]; an error for a built-in shape or a non-finite value.
    pub fn record_input(&mut self, time_s: f64, w_m_s: f64) -> Result<(), VlmError> {
        match &mut self.shape {
            GustShape::Input(history) => history.record(time_s, w_m_s),
            _ => Err(VlmError::InvalidInput(
                "w_gust is an input only with gust_shape = input".into(),
            )),
        }
    }
}

impl GustShape {
    fn validate(&self) -> Result<(), VlmError> {
        let values: Vec<(&str, f64, bool)> = match self {
            GustShape::OneMinusCosine {
                gradient_length_m,
                velocity_m_s,
            } => vec![
                ("gust_length_m", *gradient_length_m, true),
                ("gust_velocity_m_s", *velocity_m_s, false),
            ],
            GustShape::SharpEdged { velocity_m_s } => {
                vec![("gust_velocity_m_s", *velocity_m_s, false)]
            }
            GustShape::Sinusoidal {
                wavelength_m,
                amplitude_m_s,
            } => vec![
                ("gust_length_m", *wavelength_m, true),
                ("gust_velocity_m_s", *amplitude_m_s, false),
            ],
            GustShape::VonKarman(t) => vec![
                ("turbulence_scale_m", t.scale_m, true),
                ("gust_velocity_m_s", t.intensity_m_s, false),
            ],
            GustShape::Input(_) => Vec::new(),
        };
        for (name, v, positive) in values {
            if !v.is_finite() || (positive && v <= 0.0) {
                let need = if positive {
                    "positive and finite"
                } else {
                    "finite"
                };
                return Err(VlmError::InvalidConfig(format!(
                    "{name} = {v} must be {need}"
                )));
            }
        }
        Ok(())
    }
}

/// A frozen field of von Karman turbulence along the distance d behind the front: a sum of
/// sinusoids with random phases from a seed, their amplitudes from the spectrum.
///
/// The one-sided spectrum of the vertical velocity over wavenumber Omega (rad/m) is
///
/// ```text
/// Phi_w(Omega) = sigma^2 (L / pi) (1 + (8/3) (a L Omega)^2) / (1 + (a L Omega)^2)^(11/6),  a = 1.339
/// ```
///
/// (MIL-F-8785C, CS-25 AMC 25.341), whose integral over 0 < Omega < inf is sigma^2. The field
/// uses `TURBULENCE_COMPONENTS` wavenumbers spaced evenly in log Omega over
/// 10^-3 .. 10^3 / L, amplitudes sqrt(2 Phi_w dOmega) scaled so that the rms is sigma exactly,
/// and phases uniform in [0, 2 pi) from SplitMix64 of the seed: the same seed gives the same
/// field bit for bit on every platform.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Turbulence {
    /// Integral scale L (m, > 0).
    pub scale_m: f64,
    /// Intensity sigma, the rms vertical velocity (m/s).
    pub intensity_m_s: f64,
    /// Seed of the phases.
    pub seed: u64,
    /// The sinusoids: (wavenumber rad/m, amplitude m/s, phase rad).
    components: Vec<(f64, f64, f64)>,
}

impl Turbulence {
    /// The field of scale `scale_m` (m), intensity `intensity_m_s` (m/s, rms) and `seed`.
    pub fn new(scale_m: f64, intensity_m_s: f64, seed: u64) -> Result<Self, VlmError> {
        let mut turbulence = Turbulence {
            scale_m,
            intensity_m_s,
            seed,
            components: Vec::new(),
        };
        GustShape::VonKarman(turbulence.clone()).validate()?;
        let n = TURBULENCE_COMPONENTS;
        let log_step = 2.0 * TURBULENCE_DECADES * std::f64::consts::LN_10 / n as f64;
        let mut rng = SplitMix64(seed);
        let raw: Vec<(f64, f64, f64)> = (0..n)
            .map(|k| {
                // Midpoints of equal log intervals; dOmega = Omega dlog(Omega).
                let log_omega_l =
                    -TURBULENCE_DECADES * std::f64::consts::LN_10 + (k as f64 + 0.5) * log_step;
                let omega = log_omega_l.exp() / scale_m;
                let power = von_karman_spectrum(omega, scale_m, 1.0) * omega * log_step;
                (omega, power, 2.0 * PI * rng.next_unit())
            })
            .collect();
        let total: f64 = raw.iter().map(|c| c.1).sum();
        turbulence.components = raw
            .into_iter()
            .map(|(omega, power, phase)| {
                (omega, intensity_m_s * (2.0 * power / total).sqrt(), phase)
            })
            .collect();
        Ok(turbulence)
    }

    /// Vertical velocity (m/s) at distance `d_m` (m) behind the front.
    pub fn at(&self, d_m: f64) -> f64 {
        self.components
            .iter()
            .map(|(omega, amplitude, phase)| amplitude * (omega * d_m + phase).cos())
            .sum()
    }
}

/// The von Karman one-sided spectrum Phi_w(Omega) (m^3/s^2 per rad/m) of the vertical velocity at
/// wavenumber `omega` (rad/m) for scale `scale_m` (m) and intensity `sigma` (m/s).
pub fn von_karman_spectrum(omega: f64, scale_m: f64, sigma: f64) -> f64 {
    let x2 = (VON_KARMAN_A * scale_m * omega).powi(2);
    sigma * sigma * scale_m / PI * (1.0 + 8.0 / 3.0 * x2) / (1.0 + x2).powf(11.0 / 6.0)
}

/// SplitMix64 (Steele, Lea & Flood 2014): a 64-bit generator whose output is fixed by its
/// definition, so a seed names the same field everywhere.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) with 53 random bits.
    fn next_unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The input gust: samples (time s, velocity m/s) of the velocity arriving at the reference
/// station, in increasing time, linear in between, the first value held before the first sample
/// and the last after the last.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct GustHistory {
    samples: Vec<(f64, f64)>,
}

impl GustHistory {
    /// The samples (time s, velocity m/s).
    pub fn samples(&self) -> &[(f64, f64)] {
        &self.samples
    }

    /// Record `w_m_s` at `time_s`: samples at or after that time are replaced (a step redone
    /// after a rollback rewrites its own future).
    pub fn record(&mut self, time_s: f64, w_m_s: f64) -> Result<(), VlmError> {
        if !w_m_s.is_finite() {
            return Err(VlmError::InvalidInput(format!(
                "w_gust = {w_m_s} m/s at t = {time_s} s is not finite"
            )));
        }
        if !time_s.is_finite() {
            return Err(VlmError::InvalidInput(format!(
                "w_gust recorded at t = {time_s} s, not a finite time"
            )));
        }
        let keep = self.samples.partition_point(|(t, _)| *t < time_s);
        self.samples.truncate(keep);
        self.samples.push((time_s, w_m_s));
        Ok(())
    }

    /// Velocity (m/s) at time `tau_s` (s); 0 before anything was recorded.
    pub fn at(&self, tau_s: f64) -> f64 {
        let s = &self.samples;
        let j = s.partition_point(|(t, _)| *t <= tau_s);
        match (j, s.len()) {
            (_, 0) => 0.0,
            (0, _) => s[0].1,
            (j, n) if j == n => s[n - 1].1,
            (j, _) => {
                let ((t0, w0), (t1, w1)) = (s[j - 1], s[j]);
                w0 + (w1 - w0) * (tau_s - t0) / (t1 - t0)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(shape: GustShape) -> GustField {
        GustField::new(shape, 2.0, 10.0, 5.0).unwrap()
    }

    #[test]
    fn one_minus_cosine_starts_at_its_front_and_peaks_after_one_gradient_length() {
        let g = field(GustShape::OneMinusCosine {
            gradient_length_m: 8.0,
            velocity_m_s: 3.0,
        });
        // The front reaches x = 2 m at t = 0.5 s and x = 12 m at t = 1.5 s.
        assert_eq!(g.vertical_velocity(2.0, 0.49), 0.0);
        assert!((g.vertical_velocity(12.0, 1.5 + 0.8) - 3.0).abs() < 1e-12);
        assert!((g.vertical_velocity(12.0, 1.5 + 0.4) - 1.5).abs() < 1e-12);
        assert_eq!(g.vertical_velocity(12.0, 1.5 + 1.61), 0.0);
    }

    #[test]
    fn sharp_edged_and_sinusoidal_shapes() {
        let s = field(GustShape::SharpEdged { velocity_m_s: 2.0 });
        assert_eq!(s.at_reference(0.4999), 0.0);
        assert_eq!(s.at_reference(0.5), 2.0);
        let w = field(GustShape::Sinusoidal {
            wavelength_m: 4.0,
            amplitude_m_s: 1.5,
        });
        // A quarter wavelength behind the front: the crest.
        assert!((w.at_reference(0.6) - 1.5).abs() < 1e-12);
    }

    #[test]
    fn input_history_interpolates_and_rewrites_its_future() {
        let mut g =
            GustField::new(GustShape::Input(GustHistory::default()), 0.0, 2.0, 0.0).unwrap();
        assert_eq!(g.vertical_velocity(1.0, 3.0), 0.0);
        g.record_input(0.0, 1.0).unwrap();
        g.record_input(1.0, 3.0).unwrap();
        g.record_input(2.0, 0.0).unwrap();
        // x = 1 m is half a second downstream of the reference station.
        assert!((g.vertical_velocity(1.0, 1.0) - 2.0).abs() < 1e-15);
        assert_eq!(g.vertical_velocity(0.0, -1.0), 1.0);
        assert_eq!(g.vertical_velocity(0.0, 9.0), 0.0);
        g.record_input(1.0, 5.0).unwrap();
        assert_eq!(g.vertical_velocity(0.0, 2.0), 5.0);
        let e = g.record_input(3.0, f64::NAN).unwrap_err().to_string();
        assert!(e.contains("w_gust = NaN"), "{e}");
    }

    #[test]
    fn bad_parameters_name_the_variable_and_value() {
        let e = GustField::new(
            GustShape::OneMinusCosine {
                gradient_length_m: -1.0,
                velocity_m_s: 1.0,
            },
            0.0,
            1.0,
            0.0,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("gust_length_m = -1"), "{e}");
        let e = GustField::new(GustShape::SharpEdged { velocity_m_s: 1.0 }, 0.0, 1.0, -0.5)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("gust_start_m = -0.5") && e.contains("inside the wing"),
            "{e}"
        );
        let e = Turbulence::new(0.0, 1.0, 1).unwrap_err().to_string();
        assert!(e.contains("turbulence_scale_m = 0"), "{e}");
    }

    #[test]
    fn von_karman_spectrum_integrates_to_the_variance() {
        // Trapezoid in log Omega over 12 decades.
        let (l, sigma) = (100.0, 2.0);
        let n = 24_000;
        let (lo, hi) = ((1e-6f64 / l).ln(), (1e6f64 / l).ln());
        let h = (hi - lo) / n as f64;
        let integral: f64 = (0..=n)
            .map(|k| {
                let omega = (lo + k as f64 * h).exp();
                let weight = if k == 0 || k == n { 0.5 } else { 1.0 };
                weight * von_karman_spectrum(omega, l, sigma) * omega * h
            })
            .sum();
        assert!(
            (integral / (sigma * sigma) - 1.0).abs() < 1e-3,
            "{integral}"
        );
    }

    #[test]
    fn turbulence_is_reproducible_has_its_intensity_and_its_integral_scale() {
        let (l, sigma) = (50.0, 1.5);
        let a = Turbulence::new(l, sigma, 7).unwrap();
        let b = Turbulence::new(l, sigma, 7).unwrap();
        let c = Turbulence::new(l, sigma, 8).unwrap();
        let at = |t: &Turbulence, d: f64| t.at(d).to_bits();
        assert!((0..100).all(|k| at(&a, k as f64 * 3.7) == at(&b, k as f64 * 3.7)));
        assert!((0..100).any(|k| at(&a, k as f64 * 3.7) != at(&c, k as f64 * 3.7)));
        // The amplitudes carry sigma^2 exactly.
        let variance: f64 = a.components.iter().map(|c| 0.5 * c.1 * c.1).sum();
        assert!((variance / (sigma * sigma) - 1.0).abs() < 1e-12);
        // Sample statistics over a record of 4000 scale lengths, averaged over 8 seeds: the mean
        // square within 5 % of sigma^2 and the autocorrelation at lag L within 0.05 of the
        // spectrum's own, its cosine transform by quadrature.
        let dx = l / 20.0;
        let n = 80_000;
        let (mut square, mut lagged) = (0.0, 0.0);
        for seed in 0..8 {
            let t = Turbulence::new(l, sigma, seed).unwrap();
            let w: Vec<f64> = (0..n + 20).map(|k| t.at(k as f64 * dx)).collect();
            square += w[..n].iter().map(|v| v * v).sum::<f64>() / n as f64;
            lagged += w[..n].iter().zip(&w[20..]).map(|(a, b)| a * b).sum::<f64>() / n as f64;
        }
        let (square, lagged) = (square / 8.0, lagged / 8.0);
        assert!((square / (sigma * sigma) - 1.0).abs() < 0.05, "{square}");
        let expected = autocorrelation_by_quadrature(l, l);
        assert!(
            (lagged / square - expected).abs() < 0.05,
            "{} vs {expected}",
            lagged / square
        );
    }

    /// R(r) / sigma^2 = int_0^inf Phi_w(Omega) cos(Omega r) dOmega / sigma^2, by the midpoint
    /// rule over a fine uniform grid (the integrand decays as Omega^-5/3, oscillating).
    fn autocorrelation_by_quadrature(r: f64, l: f64) -> f64 {
        let h = 1e-3 / l;
        (0..2_000_000)
            .map(|k| {
                let omega = (k as f64 + 0.5) * h;
                von_karman_spectrum(omega, l, 1.0) * (omega * r).cos() * h
            })
            .sum()
    }
}
