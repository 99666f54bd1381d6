//! The paper's elastic-wing runs (Figs. 9-10), checked on the computed histories of the
//! shipped cases examples/cases/elastic_below.json and elastic_above.json (4 x 10 lattice per
//! semispan, one panel transit per step, flat wake of 40 rows = 10 chords, started from the static equilibrium at 2 degrees plus a
//! disturbance of the first bending mode): below the critical speed every modal coordinate
//! decays, each at its own period; above it the periods lock to one common period between the
//! uncoupled bending-1 and torsion periods and the motion grows, then levels off on a limit
//! cycle about drifted mean deflections although the structure is linear.

use std::path::Path;
use uvlm_fmu::analysis::case::{AeroelasticCase, ResolvedStructure};
use uvlm_fmu::analysis::coupled::CoupledHistory;
use uvlm_fmu::analysis::damped_sinusoids::{fit_damped_sinusoids, DampedSinusoid, PencilOptions};

/// Critical speed of the shipped elastic case (m/s), from
/// `uvlm-fmu flutter --case examples/cases/elastic_below.json` (bracket 133.98 .. 134.20 m/s,
/// 59.98 rad/s).
const CRITICAL_M_S: f64 = 134.1;

/// The shipped case `name`, its in-vacuo modal frequencies (rad/s, order of q) and its history
/// at the case's history speed over the case's duration: what `uvlm-fmu flutter --case
/// examples/cases/<name> --history-at` runs and plots.
fn run(name: &str) -> (AeroelasticCase, Vec<f64>, CoupledHistory) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/cases")
        .join(name);
    let case = AeroelasticCase::load(&path).unwrap();
    let structure = case.resolve_structure().unwrap();
    let ResolvedStructure::Modal(set) = &structure else {
        panic!("{name} is not an elastic wing");
    };
    let in_vacuo = set.modes.iter().map(|m| m.omega_rad_s).collect();
    let speed = case.history_speed_m_s.unwrap();
    let history = case.history_at(&structure, speed).unwrap();
    (case, in_vacuo, history)
}

/// The strongest oscillation of each coordinate over `from_s..to_s` (s), fitted alone.
fn per_coordinate(history: &CoupledHistory, from_s: f64, to_s: f64) -> Vec<DampedSinusoid> {
    (0..history.q.len())
        .map(|i| {
            history
                .strongest_oscillation(i, history.samples_between(from_s, to_s))
                .unwrap()
                .unwrap()
        })
        .collect()
}

#[test]
fn below_critical_every_mode_decays_at_its_own_period() {
    let (case, in_vacuo, h) = run("elastic_below.json");
    let speed = case.history_speed_m_s.unwrap();
    assert!(speed < 0.85 * CRITICAL_M_S, "{speed}");
    // After the case's skipped start (0.2 of 2 s, as the command's report): at first the
    // bending-1 disturbance drives all three coordinates; once its strongly damped motion has
    // faded each rings at its own period.
    let skip_s = case.run.fit_skip_fraction * case.run.duration_s;
    let own = per_coordinate(&h, skip_s, f64::INFINITY);
    // The aeroelastic modes at this speed: one fit of all three coordinates together.
    let window = h.samples_between(0.0, 1.0);
    let channels: Vec<&[f64]> = h.q.iter().map(|c| &c[window.clone()]).collect();
    let coupled: Vec<DampedSinusoid> =
        fit_damped_sinusoids(&channels, h.time_step_s(), &PencilOptions::default())
            .unwrap()
            .into_iter()
            .filter(DampedSinusoid::is_oscillatory)
            .collect();
    println!("below at {speed} m/s, in vacuo {in_vacuo:.2?} rad/s");
    for (i, m) in own.iter().enumerate() {
        println!(
            "  q{}: omega = {:.2} rad/s, sigma = {:.3} 1/s",
            i + 1,
            m.frequency_rad_s,
            m.growth_rate_per_s
        );
    }
    for m in &coupled {
        println!(
            "  coupled mode: omega = {:.2} rad/s, sigma = {:.3} 1/s, energy {:.3}",
            m.frequency_rad_s, m.growth_rate_per_s, m.energy_share
        );
    }
    for (i, m) in own.iter().enumerate() {
        assert!(
            m.growth_rate_per_s < -1.0,
            "q{} does not decay: {m:?}",
            i + 1
        );
        // Each coordinate moves at one of the aeroelastic modes' frequencies ...
        let nearest = coupled
            .iter()
            .map(|c| (c.frequency_rad_s / m.frequency_rad_s - 1.0).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 0.03, "q{}: {m:?} vs {coupled:?}", i + 1);
    }
    // ... bending 1 and torsion each at its own, the torsion mode softened by the aerodynamic
    // stiffness (the elastic axis lies behind the quarter chord). The bending-2 coordinate is
    // dominated by the torsion mode it is coupled to, but its own mode is among the aeroelastic
    // modes, near its in-vacuo frequency, and decays.
    assert!(own[1].frequency_rad_s > 1.5 * own[0].frequency_rad_s);
    assert!(
        (own[0].frequency_rad_s / in_vacuo[0] - 1.0).abs() < 0.1,
        "{:?}",
        own[0]
    );
    assert!(own[1].frequency_rad_s < in_vacuo[1]);
    let bending_2 = coupled
        .iter()
        .find(|c| (c.frequency_rad_s / in_vacuo[2] - 1.0).abs() < 0.1)
        .unwrap_or_else(|| panic!("no mode near bending 2 in {coupled:?}"));
    assert!(bending_2.growth_rate_per_s < -1.0, "{bending_2:?}");
}

/// Mean of each coordinate over `from_s..to_s` (s).
fn means(history: &CoupledHistory, from_s: f64, to_s: f64) -> Vec<f64> {
    (0..history.q.len())
        .map(|i| {
            history
                .mean(i, history.samples_between(from_s, to_s))
                .unwrap()
        })
        .collect()
}

#[test]
fn above_critical_the_periods_lock_the_growth_levels_off_and_the_means_drift() {
    let (case, in_vacuo, h) = run("elastic_above.json");
    let speed = case.history_speed_m_s.unwrap();
    assert!(speed > 1.1 * CRITICAL_M_S, "{speed}");
    let growing = per_coordinate(&h, 0.3, 0.8);
    let settled = per_coordinate(&h, 1.0, 1.5);
    println!("above at {speed} m/s, in vacuo {in_vacuo:.2?} rad/s");
    for (i, (g, s)) in growing.iter().zip(&settled).enumerate() {
        println!(
            "  q{}: 0.3-0.8 s omega = {:.3} rad/s, sigma = {:.3} 1/s; 1.0-1.5 s omega = {:.3} rad/s, sigma = {:.4} 1/s",
            i + 1,
            g.frequency_rad_s,
            g.growth_rate_per_s,
            s.frequency_rad_s,
            s.growth_rate_per_s
        );
    }
    // One common period, between the uncoupled bending-1 and torsion periods, growing.
    let common = growing[1].frequency_rad_s;
    for m in &growing {
        assert!(
            (m.frequency_rad_s / common - 1.0).abs() < 0.02,
            "{growing:?}"
        );
        assert!(m.growth_rate_per_s > 1.0, "{m:?}");
    }
    assert!(common > in_vacuo[0] && common < in_vacuo[1], "{common}");
    // With the linear structure the growth levels off: late in the run the amplitude is
    // steady (a limit cycle), all coordinates at one period, a little shorter than while growing.
    for (g, s) in growing.iter().zip(&settled) {
        assert!(
            s.growth_rate_per_s.abs() < 0.1 * g.growth_rate_per_s,
            "{s:?}"
        );
        assert!(
            (s.frequency_rad_s / settled[1].frequency_rad_s - 1.0).abs() < 0.01,
            "{s:?}"
        );
        assert!((s.frequency_rad_s / common - 1.0).abs() < 0.1, "{s:?}");
    }
    // The mean deflections drift away from the static equilibrium the run started from.
    let (start, end) = (means(&h, 0.0, 0.1), means(&h, 1.0, 1.5));
    println!("  means: first 0.1 s {start:.4?}, 1.0-1.5 s {end:.4?}");
    assert!(
        end[0] < 0.7 * start[0],
        "bending 1 mean {start:?} -> {end:?}"
    );
}
