//! The linearized lattice and the linear flutter analysis (issue 11): its roots are the discrete
//! coupled system's eigenvalues, its loads those of small time-marching motions, its flutter
//! and divergence those of the time-marching search and of the static analysis, and it
//! converges to Theodorsen's typical section and SHARPy's Goland wing.

use nalgebra::DMatrix;
use std::path::Path;
use uvlm_fmu::analysis::case::AeroelasticCase;
use uvlm_fmu::analysis::case::ResolvedStructure;
use uvlm_fmu::analysis::flutter_search::Boundary;
use uvlm_fmu::analysis::linear_flutter::{
    linearize_case, FlutterProblem, LinearFlutterResult, StructureTime,
};
use uvlm_fmu::analysis::static_aeroelastic::divergence_dynamic_pressure;
use uvlm_fmu::vlm::linear::{LinearizedLattice, C64};
use uvlm_fmu::vlm::{ShapeBasis, Spacing, SurfaceSpec, UnsteadySolver, UvlmConfig};

fn case(name: &str) -> AeroelasticCase {
    AeroelasticCase::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples/cases")
            .join(name),
    )
    .expect("case loads")
}

fn lattice(name: &str, chordwise: usize, spanwise: usize, wake_rows: usize) -> AeroelasticCase {
    let mut c = case(name);
    c.override_lattice(Some(chordwise), Some(spanwise), Some(wake_rows));
    c
}

fn sweep(c: &AeroelasticCase, speeds: &[f64], time: StructureTime) -> LinearFlutterResult {
    let (aero, structure) = linearize_case(c).expect("linearizes");
    let problem = FlutterProblem::new(&aero, &structure, time).expect("problem");
    problem.sweep(speeds, 1e-6, |_| {}).expect("roots tracked")
}

fn speeds(from: f64, to: f64, count: usize) -> Vec<f64> {
    (0..count)
        .map(|k| from + (to - from) * k as f64 / (count - 1) as f64)
        .collect()
}

#[test]
fn tracked_roots_are_eigenvalues_of_the_discrete_coupled_state_space() {
    for (c, at) in [
        (
            lattice("typical_section.json", 4, 4, 40),
            [15.0, 20.0, 25.0],
        ),
        (lattice("goland.json", 4, 6, 30), [120.0, 160.0, 200.0]),
    ] {
        let (aero, structure) = linearize_case(&c).unwrap();
        let problem = FlutterProblem::new(&aero, &structure, StructureTime::Trapezoidal).unwrap();
        let result = problem.sweep(&at, 1e-6, |_| {}).unwrap();
        for point in &result.points {
            let eigenvalues = problem.discrete_roots(point.speed_m_s);
            for root in &point.roots {
                let s = C64::new(root.sigma_per_s, root.omega_rad_s);
                let nearest = eigenvalues
                    .iter()
                    .map(|e| (e - s).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    nearest <= 1e-6 * s.norm(),
                    "{}: root {s} at {} m/s is {nearest:e} from the nearest eigenvalue",
                    c.name,
                    point.speed_m_s
                );
            }
        }
        // The trapezoidal structure is the continuous one to second order in omega dt (its
        // frequency warping is (omega dt)^2 / 12).
        let continuous = sweep(&c, &at, StructureTime::Continuous);
        for (a, b) in continuous.points.iter().zip(&result.points) {
            let dt = aero.time_step_s(a.speed_m_s);
            for (ra, rb) in a.roots.iter().zip(&b.roots) {
                let gap = C64::new(
                    ra.sigma_per_s - rb.sigma_per_s,
                    ra.omega_rad_s - rb.omega_rad_s,
                )
                .norm();
                let warping = (ra.omega_rad_s * dt).powi(2) / 12.0;
                assert!(
                    gap < 2.0 * warping * ra.omega_rad_s,
                    "{}: {ra:?} vs {rb:?}",
                    c.name
                );
            }
        }
    }
}

/// Generalized forces of the time-marching solver for a small motion q(t) = amplitude * shape(t),
/// minus those of the wing held at rest (the same start), against the state space's response.
fn small_motion_mismatch(static_angle_rad: f64, amplitude: f64) -> f64 {
    let mut config = UvlmConfig::single_wing(SurfaceSpec::rectangular(4.0, 1.0, 6, 6), 20.0, 1.225);
    config.static_angle_rad = static_angle_rad;
    config.max_wake_rows = Some(36);
    let basis = ShapeBasis::RigidPitchPlunge {
        elastic_axis_x_m: 0.35,
    };
    let panel = 1.0 / 6.0;
    let dt = panel / config.freestream_m_s;
    let aero = LinearizedLattice::build(&config, &basis, &[0.0, 0.0], panel).unwrap();
    let space = aero.state_space(config.freestream_m_s);
    let omega = 12.0;
    // A smooth start: sin^2 ramp over the first 20 steps, then harmonic plunge and pitch.
    let motion = |t: f64| -> ([f64; 2], [f64; 2]) {
        let ramp_t = 20.0 * dt;
        let (r, dr) = if t < ramp_t {
            let x = std::f64::consts::FRAC_PI_2 * t / ramp_t;
            (
                x.sin().powi(2),
                2.0 * x.sin() * x.cos() * std::f64::consts::FRAC_PI_2 / ramp_t,
            )
        } else {
            (1.0, 0.0)
        };
        let (h, dh) = (0.05 * (omega * t).sin(), 0.05 * omega * (omega * t).cos());
        let (a, da) = ((omega * t + 0.7).sin(), omega * (omega * t + 0.7).cos());
        (
            [amplitude * r * h, amplitude * r * a],
            [amplitude * (dr * h + r * dh), amplitude * (dr * a + r * da)],
        )
    };
    let mut moving = UnsteadySolver::new(&config, basis.clone()).unwrap();
    moving.start_from_steady(&[0.0, 0.0]).unwrap();
    let mut resting = moving.clone();
    let n_state = space.a.nrows();
    let mut x = DMatrix::<f64>::zeros(n_state, 1);
    let (mut worst, mut peak) = (0.0f64, 0.0f64);
    for n in 1..=240 {
        let t = n as f64 * dt;
        let (q, qdot) = motion(t);
        moving.advance(dt, &q, &qdot).unwrap();
        resting.advance(dt, &[0.0, 0.0], &[0.0, 0.0]).unwrap();
        let u = DMatrix::from_column_slice(4, 1, &[q[0], q[1], qdot[0], qdot[1]]);
        let y = &space.c * &x + &space.d * &u;
        x = &space.a * &x + &space.b * &u;
        for i in 0..2 {
            let marching =
                moving.loads().generalized_forces[i] - resting.loads().generalized_forces[i];
            if n >= 2 {
                worst = worst.max((marching - y[i]).abs() / amplitude);
                peak = peak.max(y[i].abs() / amplitude);
            }
        }
    }
    worst / peak
}

#[test]
fn small_time_marching_motions_follow_the_state_space() {
    // About the wing at zero incidence the linearization is exact in the limit: the mismatch is
    // second order in the amplitude.
    let coarse = small_motion_mismatch(0.0, 1e-3);
    let fine = small_motion_mismatch(0.0, 1e-4);
    println!("mismatch at zero incidence: {coarse:e} (1e-3 rad), {fine:e} (1e-4 rad)");
    assert!(fine < 1e-4, "mismatch {fine:e} at 1e-4 rad");
    assert!(
        coarse / fine > 5.0,
        "not second order: {coarse:e} -> {fine:e}"
    );
    // At incidence the frozen wake leaves out the loaded wake's motion with the trailing edge:
    // a first-order but small difference.
    let loaded = small_motion_mismatch(4f64.to_radians(), 1e-4);
    println!("mismatch at 4 degrees: {loaded:e}");
    assert!(loaded < 0.02, "mismatch {loaded:e} at 4 degrees");
}

#[test]
fn linear_and_time_marching_searches_agree_on_the_same_lattice() {
    for (mut c, range, tolerance) in [
        (
            lattice("typical_section.json", 4, 6, 40),
            (18.0, 26.0),
            0.005,
        ),
        (lattice("goland.json", 4, 6, 30), (140.0, 180.0), 0.02),
    ] {
        c.speeds.from_m_s = range.0;
        c.speeds.to_m_s = range.1;
        c.speed_tolerance_m_s = tolerance;
        let marching = c.flutter_search().unwrap();
        let Boundary::Found {
            speed,
            frequency_rad_s,
            ..
        } = marching.boundary
        else {
            panic!("{}: no time-marching boundary", c.name)
        };
        let linear = sweep(&c, &speeds(range.0, range.1, 9), StructureTime::Continuous);
        let f = linear.flutter().expect("a crossing");
        println!(
            "{}: time marching {speed:.4} m/s {frequency_rad_s:.4} rad/s, linear {:.4} m/s {:.4} rad/s",
            c.name, f.speed_m_s, f.frequency_rad_s
        );
        assert!((f.speed_m_s / speed - 1.0).abs() < 0.005, "{}", c.name);
        assert!(
            (f.frequency_rad_s / frequency_rad_s - 1.0).abs() < 0.005,
            "{}",
            c.name
        );
    }
}

#[test]
fn the_fitted_growth_rate_and_frequency_are_smooth_in_the_speed() {
    // Three runs of the time-marching search's lattice next to its boundary (20.797 m/s); the
    // middle speed is one the search evaluates. Before the fit read first differences, the
    // middle run's slow settling drift shifted its fitted growth rate by 5e-3 1/s and its
    // frequency by 0.067 rad/s off the line through its neighbours, and a reordered sum moved
    // the search's boundary by 0.7 % in frequency.
    let c = lattice("typical_section.json", 4, 6, 40);
    let structure = c.resolve_structure().expect("structure");
    let at = |speed: f64| {
        let history = c.history_at(&structure, speed).expect("run");
        c.stability_of(&history, speed).expect("fit")
    };
    let (low, middle, high) = (20.71604938271605, 20.765432098765434, 20.78189300411523);
    let (a, m, b) = (at(low), at(middle), at(high));
    let w = (middle - low) / (high - low);
    let line = |x: f64, y: f64| x + w * (y - x);
    let growth = line(a.growth_rate_per_s, b.growth_rate_per_s);
    let frequency = line(a.frequency_rad_s, b.frequency_rad_s);
    println!("{a:?} {m:?} {b:?}: line {growth} {frequency}");
    assert!(
        (m.growth_rate_per_s - growth).abs() < 5e-4,
        "{m:?} against {growth}"
    );
    assert!(
        (m.frequency_rad_s - frequency).abs() < 5e-3,
        "{m:?} against {frequency}"
    );
}

#[test]
fn typical_section_converges_to_theodorsen() {
    // Wake of 40 chords: the truncated wake's own error is then under 0.1 % (20 chords: 0.2 %).
    let (index, ratio) = (2.184, 0.649);
    let mut rows = Vec::new();
    for chordwise in [8, 16, 32] {
        let c = lattice("typical_section.json", chordwise, 12, 40 * chordwise);
        let result = sweep(&c, &speeds(18.0, 26.0, 5), StructureTime::Continuous);
        let f = result.flutter().expect("flutter");
        rows.push((f.speed_m_s / 10.0, f.frequency_rad_s / 20.0));
        println!(
            "{chordwise} rings: {:.4} {:.4}",
            rows.last().unwrap().0,
            rows.last().unwrap().1
        );
    }
    // Monotone approach from one side, each refinement closer.
    for w in rows.windows(2) {
        assert!((w[1].0 - index).abs() < (w[0].0 - index).abs(), "{rows:?}");
        assert!((w[1].1 - ratio).abs() < (w[0].1 - ratio).abs(), "{rows:?}");
    }
    let (finest_index, finest_ratio) = rows[2];
    assert!((finest_index / index - 1.0).abs() < 0.01, "{rows:?}");
    assert!((finest_ratio / ratio - 1.0).abs() < 0.01, "{rows:?}");
    assert!((rows[1].0 / index - 1.0).abs() < 0.01, "{rows:?}");
}

#[test]
fn goland_on_sharpys_lattice_flutters_within_one_percent_of_166() {
    // SHARPy's lattice: 16 x 16 per semispan, uniform, wake of 10 chords.
    let mut c = lattice("goland.json", 16, 16, 160);
    c.aero.surfaces[0].spanwise_spacing = Spacing::Uniform;
    let result = sweep(&c, &speeds(100.0, 200.0, 21), StructureTime::Continuous);
    let f = result.flutter().expect("flutter");
    assert!((f.speed_m_s / 166.0 - 1.0).abs() < 0.01, "{f:?}");
    assert!((f.frequency_rad_s / 70.0 - 1.0).abs() < 0.03, "{f:?}");
    assert_eq!(f.mode, 2, "the torsion-like mode flutters: {f:?}");
}

#[test]
fn linear_divergence_equals_the_static_analysis() {
    let c = case("goland.json");
    let (aero, structure) = linearize_case(&c).unwrap();
    let problem = FlutterProblem::new(&aero, &structure, StructureTime::Continuous).unwrap();
    let linear = problem.divergence_speed().unwrap().expect("diverges");
    let ResolvedStructure::Modal(set) = c.resolve_structure().unwrap() else {
        panic!("Goland is modal")
    };
    let q_d = divergence_dynamic_pressure(&c.aero, &set)
        .unwrap()
        .expect("diverges");
    let by_static = (2.0 * q_d / c.aero.density_kg_m3).sqrt();
    assert!(
        (linear / by_static - 1.0).abs() < 0.01,
        "{linear} vs {by_static}"
    );
}

#[test]
fn a_lattice_without_a_finite_wake_is_refused() {
    let mut c = case("goland.json");
    c.aero.max_wake_rows = None;
    let e = linearize_case(&c).expect_err("refused").to_string();
    assert!(e.contains("max_wake_rows"), "{e}");
}

const EXE: &str = env!("CARGO_BIN_EXE_uvlm-fmu");

fn flutter_cli(case: &Path, extra: &[&str], out: &Path) -> std::process::Output {
    std::process::Command::new(EXE)
        .arg("flutter")
        .arg("--case")
        .arg(case)
        .args([
            "--chordwise",
            "4",
            "--spanwise",
            "4",
            "--wake-rows",
            "40",
            "--out",
        ])
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

fn examples_case(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/cases")
        .join(name)
}

#[test]
fn the_cli_writes_the_vg_table_plot_state_space_and_json() {
    let dir = tempfile::tempdir().unwrap();
    let npz = dir.path().join("space.npz");
    let done = flutter_cli(
        &examples_case("typical_section.json"),
        &["--json", "--write-state-space", npz.to_str().unwrap()],
        dir.path(),
    );
    assert!(
        done.status.success(),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&done.stdout).unwrap();
    assert_eq!(json["method"], "linear");
    assert_eq!(json["boundary"], "found");
    let speed = json["critical_speed_m_s"].as_f64().unwrap();
    let bracket = json["bracket_m_s"].as_array().unwrap();
    assert!(bracket[0].as_f64().unwrap() <= speed && speed <= bracket[1].as_f64().unwrap());
    assert_eq!(json["points"].as_array().unwrap().len(), 50);
    let table = std::fs::read_to_string(dir.path().join("flutter_vg.csv")).unwrap();
    assert_eq!(
        table.lines().next(),
        Some("speed_m_s,mode,sigma_1_s,omega_rad_s,g")
    );
    assert_eq!(table.lines().count(), 1 + 50 * 2);
    assert!(
        std::fs::metadata(dir.path().join("flutter_vg.png"))
            .unwrap()
            .len()
            > 1000
    );
    let archive = zip::ZipArchive::new(std::fs::File::open(&npz).unwrap()).unwrap();
    let mut names: Vec<&str> = archive.file_names().collect();
    names.sort_unstable();
    assert_eq!(
        names,
        [
            "A.npy",
            "B.npy",
            "B_gust.npy",
            "C.npy",
            "C_structure.npy",
            "D.npy",
            "D_gust.npy",
            "K.npy",
            "M.npy",
            "control_points.npy",
            "coupled_A.npy",
            "dt.npy",
            "speed.npy"
        ]
    );
}

#[test]
fn bad_input_gives_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let error_of = |done: std::process::Output| {
        assert!(!done.status.success());
        let stderr = String::from_utf8_lossy(&done.stderr).trim().to_string();
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        stderr
    };
    // A pitch spring with freeplay has no linear part.
    let mut value: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(examples_case("typical_section.json")).unwrap(),
    )
    .unwrap();
    value["structure"] = serde_json::json!({
        "kind": "pitch_plunge",
        "elastic_axis_x_m": 0.4,
        "parameters": {
            "mass_kg": 7700.0, "inertia_kg_m2": 462.0, "cg_offset_m": 0.05, "k_h": 197000.0,
            "k_alpha": 185000.0, "c_h": 0.0, "c_alpha": 0.0, "k_h3": 0.0, "k_alpha3": 0.0,
            "freeplay_rad": 0.01, "phi_rad": 0.0
        }
    });
    let freeplay = dir.path().join("freeplay.json");
    std::fs::write(&freeplay, value.to_string()).unwrap();
    let e = error_of(flutter_cli(&freeplay, &["--method", "linear"], dir.path()));
    assert!(e.contains("freeplay") && e.contains("time-marching"), "{e}");
    // An overdamped plunge has no oscillating root to track.
    value["structure"]["parameters"]["freeplay_rad"] = serde_json::json!(0.0);
    value["structure"]["parameters"]["c_h"] = serde_json::json!(1e7);
    let overdamped = dir.path().join("overdamped.json");
    std::fs::write(&overdamped, value.to_string()).unwrap();
    let e = error_of(flutter_cli(&overdamped, &[], dir.path()));
    assert!(e.contains("1 of 2 in-vacuo modes oscillate"), "{e}");
    // An empty or non-positive speed range.
    let e = error_of(flutter_cli(
        &examples_case("typical_section.json"),
        &["--from", "30", "--to", "20"],
        dir.path(),
    ));
    assert!(
        e.contains("from_m_s = 30") && e.contains("increasing"),
        "{e}"
    );
    let e = error_of(flutter_cli(
        &examples_case("typical_section.json"),
        &["--from=-5"],
        dir.path(),
    ));
    assert!(e.contains("from_m_s = -5"), "{e}");
}

#[test]
fn a_small_gust_on_the_goland_wing_peaks_as_in_time_marching() {
    use uvlm_fmu::analysis::gust_loads::gust_response;
    use uvlm_fmu::analysis::linear_gust::linear_gust_response_of_case;
    let c = lattice("goland.json", 4, 6, 30);
    let structure = c.resolve_structure().unwrap();
    let (speed, h, w) = (140.0, 10.0, 0.5);
    let marching = gust_response(&c, &structure, speed, h, w).unwrap().peaks();
    let linear = linear_gust_response_of_case(&c, speed, h, w).unwrap();
    let peak = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let (bending, shear) = (peak(&linear.root_bending_n_m), peak(&linear.root_shear_n));
    println!(
        "peak root bending: time marching {:.2} N m, linear {bending:.2} N m; shear {:.2} N, {shear:.2} N",
        marching.largest_bending_n_m(),
        marching.shear_n.0.abs().max(marching.shear_n.1.abs())
    );
    assert!((bending / marching.largest_bending_n_m() - 1.0).abs() < 0.02);
}
