//! The paper's rigid-wing runs, checked on the computed histories (a small lattice, short runs):
//! below the critical speed the plunge and pitch decay, each at its own period; above it both
//! lock to one common period between the uncoupled ones, and with linear springs the growth
//! levels off only at a pitch amplitude beyond 0.8 rad; with a cubic hardening pitch spring the
//! motion settles on a limit cycle whose amplitude does not depend on the disturbance.

use uvlm_fmu::analysis::case::{AeroelasticCase, StructureSpec};
use uvlm_fmu::analysis::coupled::CoupledHistory;
use uvlm_fmu::analysis::damped_sinusoids::DampedSinusoid;

/// The shipped case examples/cases/rigid_below.json (the Hodges & Pierce section, omega_alpha
/// = 20 rad/s, chord 1 m, on a wing of aspect ratio 40 with a coarse 4 x 6 lattice per semispan (one panel transit per step)
/// and a 10-chord flat wake; its flutter speed is `CRITICAL_M_S`) with a cubic pitch spring
/// `pitch_cubic_ratio` k_alpha, the disturbance `initial_q` and the run's duration (s).
fn rigid_case(pitch_cubic_ratio: f64, initial_q: [f64; 2], duration_s: f64) -> AeroelasticCase {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/cases/rigid_below.json");
    let mut case = AeroelasticCase::load(&path).unwrap();
    let StructureSpec::TypicalSection {
        pitch_cubic_ratio: cubic,
        ..
    } = &mut case.structure
    else {
        panic!("rigid_below.json is not a typical section");
    };
    *cubic = pitch_cubic_ratio;
    case.run.initial_q = initial_q.to_vec();
    case.run.duration_s = duration_s;
    case
}

/// Flutter speed of `rigid_case` (m/s): `uvlm-fmu flutter --case examples/cases/rigid_below.json`
/// (bracket 20.81 .. 20.89 m/s, 14.40 rad/s; the fine-lattice result is in the README).
const CRITICAL_M_S: f64 = 20.86;

/// Uncoupled natural frequencies of the section (rad/s): plunge sigma omega_alpha, pitch
/// omega_alpha.
const PLUNGE_RAD_S: f64 = 8.0;
const PITCH_RAD_S: f64 = 20.0;

fn history(case: &AeroelasticCase, speed: f64) -> CoupledHistory {
    let structure = case.resolve_structure().unwrap();
    case.history_at(&structure, speed).unwrap()
}

/// The strongest oscillating mode of one channel after the first `skip_fraction` of the run.
fn strongest(history: &CoupledHistory, channel: usize, skip_fraction: f64) -> DampedSinusoid {
    history
        .strongest_oscillation(channel, history.fraction_window(skip_fraction, 1.0))
        .unwrap()
        .unwrap()
}

#[test]
fn below_critical_each_motion_decays_at_its_own_period() {
    // As the paper's Fig. 8: started by a large vertical displacement (a tenth of the chord).
    let case = rigid_case(0.0, [0.1, 0.0], 3.0);
    let h = history(&case, 0.75 * CRITICAL_M_S);
    let (plunge, pitch) = (strongest(&h, 0, 0.1), strongest(&h, 1, 0.1));
    println!("below: plunge {plunge:?}\n       pitch {pitch:?}");
    assert!(plunge.growth_rate_per_s < 0.0 && pitch.growth_rate_per_s < 0.0);
    // Each near its own uncoupled frequency, and clearly apart.
    assert!(
        (plunge.frequency_rad_s / PLUNGE_RAD_S - 1.0).abs() < 0.25,
        "{plunge:?}"
    );
    assert!(
        (pitch.frequency_rad_s / PITCH_RAD_S - 1.0).abs() < 0.25,
        "{pitch:?}"
    );
    assert!(pitch.frequency_rad_s / plunge.frequency_rad_s > 1.5);
}

#[test]
fn above_critical_the_periods_lock_to_one_between_the_uncoupled_ones() {
    let case = rigid_case(0.0, [0.1, 0.0], 2.5);
    let h = history(&case, 1.15 * CRITICAL_M_S);
    // After the transition from the disturbance, and before the amplitude grows large enough
    // for the lattice's geometric nonlinearity to bend the period (it levels off near 1.2 rad).
    let locked = |channel| {
        h.strongest_oscillation(channel, h.samples_between(0.6, 1.8))
            .unwrap()
            .unwrap()
    };
    let (plunge, pitch) = (locked(0), locked(1));
    println!("above: plunge {plunge:?}\n       pitch {pitch:?}");
    assert!(plunge.growth_rate_per_s > 0.0 && pitch.growth_rate_per_s > 0.0);
    assert!((plunge.frequency_rad_s / pitch.frequency_rad_s - 1.0).abs() < 0.01);
    assert!(plunge.frequency_rad_s > PLUNGE_RAD_S && plunge.frequency_rad_s < PITCH_RAD_S);
}

#[test]
fn above_critical_the_growth_levels_off_with_linear_springs_at_a_large_pitch() {
    let case = rigid_case(0.0, [0.1, 0.0], 6.0);
    let h = history(&case, 1.15 * CRITICAL_M_S);
    let pitch_in = |from_s: f64, to_s: f64| {
        h.strongest_oscillation(1, h.samples_between(from_s, to_s))
            .unwrap()
            .unwrap()
    };
    let (growing, settled) = (pitch_in(1.0, 2.5), pitch_in(4.5, 6.0));
    let amplitude = settled_pitch_amplitude(&h);
    println!(
        "linear springs: pitch sigma {:.3} 1/s over 1-2.5 s, {:.4} 1/s over 4.5-6 s; settled amplitude {amplitude:.3} rad",
        growing.growth_rate_per_s, settled.growth_rate_per_s
    );
    assert!(growing.growth_rate_per_s > 0.5, "{growing:?}");
    assert!(
        settled.growth_rate_per_s.abs() < 0.05 * growing.growth_rate_per_s,
        "{settled:?}"
    );
    // Only at a pitch far beyond attached flow: the lattice's geometric nonlinearity, not stall.
    assert!(amplitude > 0.8, "{amplitude}");
}

/// Pitch amplitude of the limit cycle: the mean of the last six extrema of |alpha|.
fn settled_pitch_amplitude(history: &CoupledHistory) -> f64 {
    let alpha = &history.q[1];
    let extrema: Vec<f64> = alpha
        .windows(3)
        .filter(|w| (w[1] > w[0] && w[1] >= w[2]) || (w[1] < w[0] && w[1] <= w[2]))
        .map(|w| w[1].abs())
        .collect();
    let last = &extrema[extrema.len() - 6..];
    last.iter().sum::<f64>() / last.len() as f64
}

#[test]
fn hardening_spring_settles_on_one_limit_cycle_from_two_disturbances() {
    let speed = 1.15 * CRITICAL_M_S;
    let small = history(&rigid_case(20.0, [0.0, 0.01], 12.0), speed);
    let large = history(&rigid_case(20.0, [0.0, 0.15], 12.0), speed);
    let (a_small, a_large) = (
        settled_pitch_amplitude(&small),
        settled_pitch_amplitude(&large),
    );
    println!(
        "limit-cycle pitch amplitude: {a_small:.5} rad (from 0.01), {a_large:.5} rad (from 0.15)"
    );
    // The small disturbance grew, the large one decayed, to the same cycle within 2 %.
    assert!(a_small > 0.01 * 2.0 && a_large < 0.15);
    assert!((a_small / a_large - 1.0).abs() < 0.02);
}
