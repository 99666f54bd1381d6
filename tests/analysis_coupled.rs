//! The in-process coupled run: its vacuum limit, its coupling iteration, and its VTK frames.

use uvlm_fmu::analysis::case::{linear_range_end, stability_of_history};
use uvlm_fmu::analysis::coupled::{CoupledHistory, CoupledRun, CouplingOptions};
use uvlm_fmu::analysis::damped_sinusoids::{fit_damped_sinusoids, PencilOptions};
use uvlm_fmu::analysis::vtk::{solver_panels, VtkSeries};
use uvlm_fmu::structure::pitch_plunge::{PitchPlunge, PitchPlungeParameters};
use uvlm_fmu::vlm::{ShapeBasis, SurfaceSpec, UnsteadySolver, UvlmConfig, WakeModel};

/// A small rigid wing (`chordwise` x 4 panels per semispan, AR 8) on the default PitchPlunge support
/// (1 Hz plunge, 2.5 Hz pitch) made 200 times heavier and stiffer (mass ratio about 26, as a
/// real wing; the fixed-point coupling is not meant for structures lighter than the air they
/// move), with the elastic axis at 40 % chord.
fn small_run(density: f64, speed: f64, chordwise: usize) -> (CoupledRun<PitchPlunge>, f64) {
    let chord = 1.0;
    let mut aero = UvlmConfig::single_wing(
        SurfaceSpec::rectangular(4.0, chord, chordwise, 4),
        speed,
        density,
    );
    aero.wake = WakeModel::Prescribed;
    aero.max_wake_rows = Some(20);
    let q0 = [0.0, 0.02];
    let mut solver = UnsteadySolver::new(
        &aero,
        ShapeBasis::RigidPitchPlunge {
            elastic_axis_x_m: 0.4,
        },
    )
    .unwrap();
    solver.start_from_steady(&q0).unwrap();
    let structure = PitchPlunge::new(heavy_support(), [q0[0], q0[1], 0.0, 0.0], 0.0).unwrap();
    let dt = 0.5 * chord / chordwise as f64 / speed;
    (
        CoupledRun::new(solver, structure, CouplingOptions::default()).unwrap(),
        dt,
    )
}

fn heavy_support() -> PitchPlungeParameters {
    let p = PitchPlungeParameters::default();
    PitchPlungeParameters {
        mass_kg: 200.0 * p.mass_kg,
        inertia_kg_m2: 200.0 * p.inertia_kg_m2,
        k_h: 200.0 * p.k_h,
        k_alpha: 200.0 * p.k_alpha,
        ..p
    }
}

/// With (almost) no air the coupled run vibrates at the support's natural frequencies.
#[test]
fn vacuum_limit_recovers_the_structural_frequencies() {
    let (mut run, dt) = small_run(1e-9, 20.0, 2);
    let history = run.march(dt, 1000).unwrap();
    let expected = heavy_support().linearized_frequencies();
    let modes = fit_damped_sinusoids(
        &[&history.q[0], &history.q[1]],
        dt,
        &PencilOptions::default(),
    )
    .unwrap();
    for omega in expected {
        let found = modes
            .iter()
            .filter(|m| m.is_oscillatory())
            .min_by(|a, b| {
                (a.frequency_rad_s - omega)
                    .abs()
                    .total_cmp(&(b.frequency_rad_s - omega).abs())
            })
            .unwrap();
        println!(
            "structural {omega:.4} rad/s, coupled fit {:.4} rad/s",
            found.frequency_rad_s
        );
        assert!((found.frequency_rad_s / omega - 1.0).abs() < 1e-3);
        assert!(found.growth_rate_per_s.abs() < 1e-3);
    }
}

/// In air, at a low speed, the aerodynamic damping makes the motion decay, and every step's
/// corrector converged in a few iterations. The pitch mode's reduced frequency is 1.6 here, so
/// the chord needs 4 rings: on 2 the lattice's pitch damping is too coarse to decide the sign.
#[test]
fn low_speed_motion_decays_with_few_corrector_iterations() {
    let (mut run, dt) = small_run(1.225, 5.0, 4);
    let history = run.march(dt, 600).unwrap();
    let stability = stability_of_history(&history, 0.1).unwrap();
    println!(
        "{stability:?}, iterations max {:?}",
        history.iterations.iter().max()
    );
    assert!(stability.growth_rate_per_s < 0.0);
    assert!(history.iterations[1..]
        .iter()
        .all(|&k| (1..=10).contains(&k)));
}

/// The VTK series has one frame per written step, a wake one row longer each step, and its
/// mirror image.
#[test]
fn vtk_series_of_a_run_shows_the_growing_wake() {
    let dir = tempfile::tempdir().unwrap();
    let (mut run, dt) = small_run(1.225, 10.0, 2);
    let mut series = VtkSeries::create(dir.path(), "wing").unwrap();
    let mut wake_panels = Vec::new();
    run.march_with(dt, 3, |_, state| {
        let parts = solver_panels(state.aero(), true);
        // Wing, wake, mirrored wing, mirrored wake.
        assert_eq!(parts.len(), 4);
        wake_panels.push(parts[1].quads.len());
        series
            .write_frame(state.aero().time(), &parts)
            .map(|_| ())
            .map_err(|e| uvlm_fmu::analysis::coupled::CoupledError::Output(e.to_string()))
    })
    .unwrap();
    assert_eq!(series.len(), 4);
    // The steady start has 20 rows (the truncation), so the count stays; the wing has 8 panels.
    assert!(wake_panels.iter().all(|&n| n == 20 * 4), "{wake_panels:?}");
    let pvd = std::fs::read_to_string(series.collection_path()).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 4);
    let frame = std::fs::read_to_string(dir.path().join("wing_00003.vtp")).unwrap();
    assert!(
        frame.contains("NumberOfPolys=\"176\""),
        "8 + 80 panels, mirrored"
    );
}

/// A flutter-like history that grows at sigma and then levels off on a limit cycle (envelope of
/// dA/dt = sigma A (1 - A^2 / A_s^2), a cubic saturation): the stability fit reads only the
/// small-amplitude part and reports the growth, where a fit over the whole run sees the cycle.
#[test]
fn the_stability_fit_stops_where_a_growing_motion_levels_off() {
    let (sigma, omega, dt) = (1.0, 10.0, 0.005);
    let (start, saturated) = (0.01, 1.0);
    let envelope = |t: f64| {
        let e = (2.0 * sigma * t).exp();
        start * e.sqrt() / (1.0 + (start / saturated).powi(2) * (e - 1.0)).sqrt()
    };
    let time_s: Vec<f64> = (0..3000).map(|k| k as f64 * dt).collect();
    let q = vec![
        time_s
            .iter()
            .map(|&t| envelope(t) * (omega * t).cos())
            .collect(),
        time_s
            .iter()
            .map(|&t| 0.5 * envelope(t) * (omega * t + 0.7).cos())
            .collect(),
    ];
    let history = CoupledHistory {
        time_s,
        q,
        ..CoupledHistory::default()
    };
    let end = linear_range_end(&history, 300);
    let stability = stability_of_history(&history, 0.1).unwrap();
    let channels: Vec<&[f64]> = history.q.iter().map(|c| &c[300..]).collect();
    let whole_run = fit_damped_sinusoids(&channels, dt, &PencilOptions::default()).unwrap();
    let whole_run_growth = whole_run
        .iter()
        .map(|m| m.growth_rate_per_s)
        .fold(f64::NEG_INFINITY, f64::max);
    println!(
        "fit window ends at t = {} s: {stability:?}; over the whole run: growth {whole_run_growth}",
        history.time_s[end]
    );
    assert!(end < history.time_s.len() / 2, "{end}");
    assert!(
        (stability.growth_rate_per_s / sigma - 1.0).abs() < 0.1,
        "{stability:?}"
    );
    assert!(
        (stability.frequency_rad_s / omega - 1.0).abs() < 0.01,
        "{stability:?}"
    );
    assert!(whole_run_growth < 0.5 * sigma, "{whole_run:?}");
}
