//! Growth rate and frequency of the modes in a sampled time history.
//!
//! The signal, after removing its mean, is fitted by a sum of damped sinusoids
//! `y(t) = sum_m a_m exp(sigma_m t) cos(omega_m t + phi_m)` with the matrix pencil method
//! (Hua & Sarkar, 1990): the poles `z_m = exp((sigma_m + i omega_m) dt)` are the eigenvalues of
//! the shifted pencil of the signal's Hankel matrix, reduced to its dominant singular subspace so
//! that noise does not create poles. Optionally the poles are found from the signal's first
//! differences, which have the same poles without the constant
//! ([`PencilOptions::poles_from_differences`]); the amplitudes are fitted to the signal itself.
//! Several channels (plunge and pitch, or the modal amplitudes
//! of an elastic wing) share one set of poles: their Hankel matrices are stacked, each channel
//! scaled to unit RMS so that none dominates by its units.
//!
//! [`log_decrement`] is the textbook cross-check for a signal dominated by one mode: a
//! least-squares line through the logarithm of the peak magnitudes.

use nalgebra::{Complex, DMatrix, DVector};

/// One fitted mode: `exp(sigma t) cos(omega t + phi)` with its share of the signal.
#[derive(Debug, Clone, PartialEq)]
pub struct DampedSinusoid {
    /// Growth rate sigma (1/s): negative for a decaying mode, positive for a growing one.
    pub growth_rate_per_s: f64,
    /// Angular frequency omega (rad/s), zero for a non-oscillating (real) pole.
    pub frequency_rad_s: f64,
    /// Amplitude of the mode in each channel at the start of the fitted window (channel units).
    pub amplitudes: Vec<f64>,
    /// Share of the fitted signal's energy over the window carried by this mode, summed over
    /// the unit-RMS channels (0..1).
    pub energy_share: f64,
}

impl DampedSinusoid {
    /// Damping ratio zeta = -sigma / |s| (positive when decaying).
    pub fn damping_ratio(&self) -> f64 {
        let magnitude = self.growth_rate_per_s.hypot(self.frequency_rad_s);
        if magnitude > 0.0 {
            -self.growth_rate_per_s / magnitude
        } else {
            0.0
        }
    }

    /// Whether the mode oscillates (a complex-conjugate pair of poles).
    pub fn is_oscillatory(&self) -> bool {
        self.frequency_rad_s > 0.0
    }
}

/// Settings of the matrix pencil fit.
#[derive(Debug, Clone, PartialEq)]
pub struct PencilOptions {
    /// Upper bound on the number of poles (a real pole counts one, an oscillating mode two).
    pub max_poles: usize,
    /// Singular values below this fraction of the largest are taken as noise.
    pub singular_value_tolerance: f64,
    /// The signal is decimated to at most this many samples before fitting (the fit's cost
    /// grows with the cube of it); keep at least ~8 samples per period of the fastest mode.
    pub max_samples: usize,
    /// Find the poles from the first differences `y[k + 1] - y[k]` instead of the centred signal:
    /// the same poles, each mode scaled by |z - 1|, without the constant. For stability fits of
    /// runs that settle towards a static equilibrium: in the centred signal a slow settling
    /// drift needs a real pole next to the constant's pole at z = 1, a nearly defective pair
    /// whose placement, and through it the growth rate of the oscillating modes, jumps with
    /// round-off-sized changes of the run (it moved a time-marching flutter search by 0.7 % in
    /// frequency when a sum was reordered). Differencing removes the constant exactly and
    /// shrinks the drift by sigma dt, below the noise threshold. It also weighs the modes by
    /// about omega dt, which favours the faster of two modes in one channel, so the strongest-
    /// mode fits of single channels keep the centred signal.
    pub poles_from_differences: bool,
}

impl Default for PencilOptions {
    fn default() -> Self {
        PencilOptions {
            max_poles: 12,
            singular_value_tolerance: 1e-3,
            max_samples: 400,
            poles_from_differences: false,
        }
    }
}

/// Why a fit cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// No channel was given, or the channels differ in length.
    #[error("time history is malformed: {0}")]
    Malformed(String),
    /// Too few samples for the requested number of poles.
    #[error("time history has {samples} samples, too few to fit (need at least {needed})")]
    TooShort {
        /// Samples available (after decimation).
        samples: usize,
        /// Samples needed.
        needed: usize,
    },
    /// A sample is NaN or infinite.
    #[error("channel {channel} sample {index} is not finite ({value})")]
    NonFinite {
        /// Channel index (0-based).
        channel: usize,
        /// Sample index (0-based).
        index: usize,
        /// The value.
        value: f64,
    },
    /// The sampling interval is not a positive finite number.
    #[error("sampling interval dt = {0} s must be positive and finite")]
    BadInterval(f64),
    /// Every channel is constant: there is no motion to fit.
    #[error("every channel is constant after removing its mean; there is no motion to fit")]
    NoMotion,
}

/// Fit damped sinusoids to uniformly sampled channels (interval `dt_s`, s) that share their
/// poles. Returns the modes sorted by decreasing energy share; each conjugate pair appears once
/// with a positive frequency.
pub fn fit_damped_sinusoids(
    channels: &[&[f64]],
    dt_s: f64,
    options: &PencilOptions,
) -> Result<Vec<DampedSinusoid>, FitError> {
    let PreparedChannels {
        samples,
        scales,
        dt_s: dt,
    } = prepare_channels(channels, dt_s, options.max_samples)?;
    let n = samples[0].len();
    let needed = 2 * options.max_poles.max(1) + 2 + usize::from(options.poles_from_differences);
    if n < needed {
        return Err(FitError::TooShort { samples: n, needed });
    }
    let poles = if options.poles_from_differences {
        let differences: Vec<Vec<f64>> = samples.iter().map(|c| first_differences(c)).collect();
        pencil_poles(&differences, options)
    } else {
        pencil_poles(&samples, options)
    };
    // The differences do not see the constant: it is fitted with the modes, not listed.
    let modes = modal_amplitudes(
        &samples,
        &scales,
        &poles,
        options.poles_from_differences,
        dt,
    );
    Ok(modes)
}

/// The mode that decides stability: the least damped oscillating mode among those carrying at
/// least `min_energy_share` of the signal (so that a weak noise pole cannot decide).
pub fn least_damped_oscillation(
    modes: &[DampedSinusoid],
    min_energy_share: f64,
) -> Option<&DampedSinusoid> {
    modes
        .iter()
        .filter(|m| m.is_oscillatory() && m.energy_share >= min_energy_share)
        .max_by(|a, b| a.growth_rate_per_s.total_cmp(&b.growth_rate_per_s))
}

/// Channels ready for the pencil: centred, unit RMS, decimated.
struct PreparedChannels {
    samples: Vec<Vec<f64>>,
    /// RMS of each channel in its own units (0 for a constant channel).
    scales: Vec<f64>,
    /// Sampling interval after decimation (s).
    dt_s: f64,
}

/// Check the channels, decimate them so that at most `max_samples` remain, remove each one's
/// mean and scale it to unit RMS (a constant channel becomes zeros with scale 0). Returns the
/// prepared channels, their RMS scales (channel units) and their sampling interval (s).
fn prepare_channels(
    channels: &[&[f64]],
    dt_s: f64,
    max_samples: usize,
) -> Result<PreparedChannels, FitError> {
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(FitError::BadInterval(dt_s));
    }
    let Some(first) = channels.first() else {
        return Err(FitError::Malformed("no channel given".into()));
    };
    if let Some(c) = channels.iter().position(|c| c.len() != first.len()) {
        return Err(FitError::Malformed(format!(
            "channel {c} has {} samples, channel 0 has {}",
            channels[c].len(),
            first.len()
        )));
    }
    for (c, channel) in channels.iter().enumerate() {
        if let Some(i) = channel.iter().position(|v| !v.is_finite()) {
            return Err(FitError::NonFinite {
                channel: c,
                index: i,
                value: channel[i],
            });
        }
    }
    let stride = first.len().div_ceil(max_samples.max(8));
    let mut prepared = Vec::with_capacity(channels.len());
    let mut scales = Vec::with_capacity(channels.len());
    for channel in channels {
        let decimated: Vec<f64> = channel.iter().step_by(stride).copied().collect();
        let mean = decimated.iter().sum::<f64>() / decimated.len() as f64;
        let centred: Vec<f64> = decimated.iter().map(|v| v - mean).collect();
        let rms = (centred.iter().map(|v| v * v).sum::<f64>() / centred.len() as f64).sqrt();
        // A channel that does not move (beyond round-off of its mean) carries no information
        // about the poles: zero rows.
        let moving = rms > 0.0 && rms > 1e-12 * mean.abs();
        let scale = if moving { rms } else { 0.0 };
        prepared.push(
            centred
                .iter()
                .map(|v| if moving { v / rms } else { 0.0 })
                .collect(),
        );
        scales.push(scale);
    }
    if scales.iter().all(|&s| s == 0.0) {
        return Err(FitError::NoMotion);
    }
    Ok(PreparedChannels {
        samples: prepared,
        scales,
        dt_s: dt_s * stride as f64,
    })
}

/// y[k + 1] - y[k]: a sum of a_m z_m^k becomes the sum of a_m (z_m - 1) z_m^k, the same poles
/// without the constant (see [`PencilOptions::poles_from_differences`]).
fn first_differences(y: &[f64]) -> Vec<f64> {
    y.windows(2).map(|w| w[1] - w[0]).collect()
}

/// The signal poles z_m (discrete time) by the matrix pencil on the stacked Hankel matrices.
fn pencil_poles(samples: &[Vec<f64>], options: &PencilOptions) -> Vec<Complex<f64>> {
    let n = samples[0].len();
    // A pencil parameter between N/3 and N/2 minimizes the variance of the poles in noise.
    let pencil = (n / 2)
        .max(options.max_poles + 1)
        .min(n - options.max_poles - 1);
    let rows_per_channel = n - pencil;
    let hankel = DMatrix::from_fn(rows_per_channel * samples.len(), pencil + 1, |r, c| {
        samples[r / rows_per_channel][r % rows_per_channel + c]
    });
    let svd = hankel.svd(false, true);
    let v_t = svd.v_t.expect("right singular vectors were requested");
    let largest = svd.singular_values.max();
    let order = svd
        .singular_values
        .iter()
        .filter(|&&s| s > options.singular_value_tolerance * largest)
        .count()
        .clamp(1, options.max_poles);
    // Rows of v_t are right singular vectors; the shift pencil acts along the columns.
    let basis = v_t.rows(0, order).transpose();
    let unshifted = basis.rows(0, pencil);
    let shifted = basis.rows(1, pencil);
    let reduced = unshifted
        .pseudo_inverse(1e-12)
        .expect("pseudo-inverse with a non-negative tolerance")
        * shifted;
    reduced.complex_eigenvalues().iter().copied().collect()
}

/// Least-squares amplitudes of the poles (and, `with_constant`, of a constant that is not
/// listed) in each channel; conjugate pairs merged into one mode.
fn modal_amplitudes(
    samples: &[Vec<f64>],
    scales: &[f64],
    poles: &[Complex<f64>],
    with_constant: bool,
    dt: f64,
) -> Vec<DampedSinusoid> {
    let n = samples[0].len();
    let columns = poles.len() + usize::from(with_constant);
    let pole = |m: usize| poles.get(m).copied().unwrap_or(Complex::new(1.0, 0.0));
    let vandermonde = DMatrix::from_fn(n, columns, |k, m| pole(m).powu(k as u32));
    let svd = vandermonde.clone().svd(true, true);
    let mut coefficients = Vec::with_capacity(samples.len());
    for channel in samples {
        let rhs = DVector::from_iterator(n, channel.iter().map(|&v| Complex::new(v, 0.0)));
        let solution = svd
            .solve(&rhs, 1e-12)
            .expect("SVD solve with both factors computed");
        coefficients.push(solution);
    }
    let total_energy: f64 = samples.iter().flatten().map(|v| v * v).sum();
    let mut modes = Vec::new();
    for (m, z) in poles.iter().enumerate() {
        // Keep one pole of each conjugate pair (the upper half plane) and the real poles.
        if z.im < 0.0 {
            continue;
        }
        let s = z.ln() / dt;
        let pair = if z.im > 0.0 { 2.0 } else { 1.0 };
        let column = vandermonde.column(m);
        let mut energy = 0.0;
        let mut amplitudes = Vec::with_capacity(samples.len());
        for (c, coeff) in coefficients.iter().enumerate() {
            let a = coeff[m];
            energy += column.iter().map(|v| (a * v).re.powi(2)).sum::<f64>() * pair * pair;
            amplitudes.push(pair * a.norm() * scales[c]);
        }
        modes.push(DampedSinusoid {
            growth_rate_per_s: s.re,
            frequency_rad_s: s.im.max(0.0),
            amplitudes,
            energy_share: if total_energy > 0.0 {
                energy / total_energy
            } else {
                0.0
            },
        });
    }
    modes.sort_by(|a, b| b.energy_share.total_cmp(&a.energy_share));
    modes
}

/// Growth rate and frequency of a single-mode signal from its peaks.
#[derive(Debug, Clone, PartialEq)]
pub struct PeakFit {
    /// Growth rate sigma (1/s) from the least-squares slope of ln|peak| against time.
    pub growth_rate_per_s: f64,
    /// Angular frequency (rad/s) from the mean spacing of successive extrema (half periods).
    pub frequency_rad_s: f64,
    /// Number of extrema used.
    pub extrema: usize,
}

/// Logarithmic decrement of the extrema of `signal` (sampled every `dt_s`, s) about its mean.
/// Extrema are located to sub-sample accuracy by a parabola through three samples. Returns
/// `None` with fewer than four extrema.
pub fn log_decrement(signal: &[f64], dt_s: f64) -> Option<PeakFit> {
    if signal.len() < 3 || dt_s.is_nan() || dt_s <= 0.0 {
        return None;
    }
    let mean = signal.iter().sum::<f64>() / signal.len() as f64;
    let mut times = Vec::new();
    let mut log_magnitudes = Vec::new();
    for (i, w) in signal.windows(3).enumerate() {
        let (a, b, c) = (w[0] - mean, w[1] - mean, w[2] - mean);
        let is_max = b > a && b >= c && b > 0.0;
        let is_min = b < a && b <= c && b < 0.0;
        if !(is_max || is_min) {
            continue;
        }
        let curvature = a - 2.0 * b + c;
        let offset = if curvature != 0.0 {
            0.5 * (a - c) / curvature
        } else {
            0.0
        };
        let peak = b - 0.25 * (a - c) * offset;
        times.push((i as f64 + 1.0 + offset) * dt_s);
        log_magnitudes.push(peak.abs().ln());
    }
    if times.len() < 4 {
        return None;
    }
    let count = times.len() as f64;
    let t_mean = times.iter().sum::<f64>() / count;
    let l_mean = log_magnitudes.iter().sum::<f64>() / count;
    let covariance: f64 = times
        .iter()
        .zip(&log_magnitudes)
        .map(|(t, l)| (t - t_mean) * (l - l_mean))
        .sum();
    let variance: f64 = times.iter().map(|t| (t - t_mean).powi(2)).sum();
    let half_period = (times[times.len() - 1] - times[0]) / (count - 1.0);
    Some(PeakFit {
        growth_rate_per_s: covariance / variance,
        frequency_rad_s: std::f64::consts::PI / half_period,
        extrema: times.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poles_from_differences_recover_the_modes_and_list_no_constant() {
        let dt = 0.01;
        let signal: Vec<f64> = (0..300)
            .map(|i| {
                let t = i as f64 * dt;
                0.7 + 0.2 * (-0.4 * t).exp() * (11.0 * t + 0.5).cos()
                    + 0.05 * (0.3 * t).exp() * (23.0 * t).cos()
                    + 0.1 * (-2.0 * t).exp()
            })
            .collect();
        let options = PencilOptions {
            poles_from_differences: true,
            ..PencilOptions::default()
        };
        let modes = fit_damped_sinusoids(&[&signal], dt, &options).unwrap();
        assert_eq!(modes.len(), 3, "{modes:?}");
        for (sigma, omega, amplitude) in [(-0.4, 11.0, 0.2), (0.3, 23.0, 0.05), (-2.0, 0.0, 0.1)] {
            let m = modes
                .iter()
                .find(|m| (m.frequency_rad_s - omega).abs() < 1e-6)
                .unwrap_or_else(|| panic!("no mode at {omega} rad/s: {modes:?}"));
            assert!((m.growth_rate_per_s - sigma).abs() < 1e-6, "{m:?}");
            assert!((m.amplitudes[0] / amplitude - 1.0).abs() < 1e-6, "{m:?}");
        }
    }

    #[test]
    fn rejects_bad_input_naming_it() {
        let e = fit_damped_sinusoids(&[&[1.0, f64::NAN, 2.0]], 0.1, &PencilOptions::default())
            .unwrap_err();
        assert!(e.to_string().contains("sample 1"), "{e}");
        let e = fit_damped_sinusoids(&[&[1.0; 100]], 0.1, &PencilOptions::default()).unwrap_err();
        assert_eq!(e, FitError::NoMotion);
        let e = fit_damped_sinusoids(&[&[1.0, 2.0]], -1.0, &PencilOptions::default()).unwrap_err();
        assert_eq!(e, FitError::BadInterval(-1.0));
    }
}
