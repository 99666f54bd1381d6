//! The treecode against the direct Biot-Savart sum: velocity at every node of rolled-up wakes
//! within the tolerance, bit-identical results, the tolerance's range, and a free-wake run's
//! loads within ten times the tolerance of the direct run.

use uvlm_fmu::analysis::case::AeroelasticCase;
use uvlm_fmu::benchmark::cases::{PeerCase, Wake};
use uvlm_fmu::benchmark::wake_sum::{
    direct_velocity, mirrored_rolled_up_wake, opening_sweep, peer_case_wake, relative_error,
    rolled_up_wake_of_size, tree_velocity, CORE_RADIUS_M, OPENING_SWEEP, SOLVER_WAKES,
};
use uvlm_fmu::vlm::kernel::VortexGrid;
use uvlm_fmu::vlm::{ShapeBasis, Spacing, UnsteadySolver, UvlmConfig, WakeModel, WakeSummation};

const TOLERANCES: [f64; 6] = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8];

fn assert_within_tolerances(segments: usize) -> Vec<f64> {
    let (grid, points) = rolled_up_wake_of_size(segments);
    assert_grids_within_tolerances(std::slice::from_ref(&grid), &points, CORE_RADIUS_M)
}

fn assert_grids_within_tolerances(
    grids: &[VortexGrid],
    points: &[[f64; 3]],
    core_radius_m: f64,
) -> Vec<f64> {
    let direct = direct_velocity(grids, points, core_radius_m);
    let segments: usize = grids.iter().map(|g| g.segments().len()).sum();
    TOLERANCES
        .iter()
        .map(|&tolerance| {
            let tree = tree_velocity(grids, points, core_radius_m, tolerance);
            let error = relative_error(&direct, &tree);
            assert!(
                error <= tolerance,
                "{segments} segments, tolerance {tolerance:e}: max error / max speed = {error:e}",
            );
            error
        })
        .collect()
}

#[test]
fn velocity_at_every_node_of_a_thousand_segment_wake_is_within_tolerance() {
    assert_within_tolerances(1_000);
}

#[test]
fn velocity_at_every_node_of_a_ten_thousand_segment_wake_is_within_tolerance() {
    let errors = assert_within_tolerances(10_000);
    // The loosest tolerance really approximates (not a direct sum in disguise), and a tighter
    // tolerance never does worse by more than round-off.
    assert!(errors[0] > 1e-6, "{errors:?}");
    assert!(errors[0] > errors[2] && errors[2] > errors[4], "{errors:?}");
}

#[test]
fn velocity_at_every_node_of_a_mirrored_wake_is_within_tolerance() {
    // As the solver holds a mirrored wing's wake: the half sheet and its image, which meet at the
    // root (the peer cases' AR 4 wake at its last step: 200 rows, 8 rings per semispan).
    let (grids, points) = mirrored_rolled_up_wake(200, 8);
    let errors = assert_grids_within_tolerances(&grids, &points, CORE_RADIUS_M);
    assert!(errors[0] > 1e-6, "the tree approximates: {errors:?}");
}

#[test]
fn velocity_at_every_node_of_the_solvers_own_free_wakes_is_within_tolerance() {
    // The peer cases' wakes as the solver convects them (bound rings, starting vortex, mirror
    // images), early and at the end of their runs: harder than the synthetic sheets, on which
    // an earlier tolerance table reached 1.8e-4 at 1e-4 here.
    for (case, steps) in SOLVER_WAKES {
        let wake = peer_case_wake(&case, steps).expect("the case runs");
        let errors = assert_grids_within_tolerances(&wake.grids, &wake.points, wake.core_radius_m);
        assert!(
            errors[0] > 1e-5,
            "{} at step {steps}: the tree approximates: {errors:?}",
            case.name()
        );
    }
}

#[test]
fn the_opening_sweep_times_each_parameter_set_against_the_exact_sum() {
    let rows = opening_sweep(60, 8, &OPENING_SWEEP, 1);
    let (grids, _) = mirrored_rolled_up_wake(60, 8);
    let segments: usize = grids.iter().map(VortexGrid::segment_count).sum();
    assert_eq!(rows.len(), OPENING_SWEEP.len());
    for (row, parameters) in rows.iter().zip(OPENING_SWEEP) {
        assert_eq!(row.parameters, parameters);
        assert_eq!(row.segments, segments);
        assert!(row.tree_s > 0.0 && row.direct_s > 0.0, "{row:?}");
        assert!(row.relative_error > 0.0, "{row:?}");
    }
    // The first row is the default tolerance's and keeps it; the widest opening with no
    // clearance approximates an order of magnitude more coarsely.
    assert!(rows[0].relative_error <= 1e-4, "{:?}", rows[0]);
    assert!(
        rows[2].relative_error > 4.0 * rows[0].relative_error,
        "{rows:?}"
    );
}

#[test]
fn same_input_gives_the_same_bits_on_one_thread_and_on_all() {
    let (grid, points) = rolled_up_wake_of_size(10_000);
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool")
            .install(|| tree_velocity(std::slice::from_ref(&grid), &points, CORE_RADIUS_M, 1e-4))
    };
    let once = run(2);
    let bits = |v: &[[f64; 3]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&once), bits(&run(2)));
    assert_eq!(bits(&once), bits(&run(1)));
}

fn peer_config(summation: WakeSummation, tolerance: f64) -> UvlmConfig {
    let mut config = PeerCase::new(4.0, 4, 16, 120, Wake::Free)
        .config()
        .expect("valid case");
    config.wake_summation = summation;
    config.wake_tolerance = tolerance;
    config
}

#[test]
fn tolerance_outside_its_range_is_an_error_naming_it() {
    for bad in [0.0, -1e-3, 0.2, f64::NAN] {
        let config = peer_config(WakeSummation::Auto, bad);
        let err = config.validate().expect_err("out of range");
        assert!(err.to_string().contains("wake_tolerance"), "{err}");
    }
    peer_config(WakeSummation::Auto, 0.1)
        .validate()
        .expect("0.1 is allowed");
}

#[test]
fn case_files_without_the_tolerance_get_the_default() {
    let mut value = serde_json::to_value(peer_config(WakeSummation::Auto, 1e-4)).expect("json");
    let object = value.as_object_mut().expect("object");
    object.remove("wake_tolerance");
    object.remove("wake_summation");
    let config: UvlmConfig = serde_json::from_value(value).expect("old case file loads");
    assert_eq!(
        config.wake_tolerance,
        uvlm_fmu::vlm::config::DEFAULT_WAKE_TOLERANCE
    );
    assert_eq!(config.wake_summation, WakeSummation::Auto);
}

/// Final CL and generalized forces of the AR 4, 4 x 16 free-wake case after 120 steps, its wake
/// summed as `summation` asks, plus a pitch-plunge oscillation so that every load moves.
fn free_wake_loads(summation: WakeSummation, tolerance: f64) -> (f64, Vec<f64>) {
    free_wake_loads_of(&peer_config(summation, tolerance), 120)
}

/// [`free_wake_loads`] for any configuration of the AR 4 wing and number of steps.
fn free_wake_loads_of(config: &UvlmConfig, steps: usize) -> (f64, Vec<f64>) {
    let case = PeerCase::new(4.0, 4, 16, steps, Wake::Free);
    let mut solver = UnsteadySolver::new(
        config,
        ShapeBasis::RigidPitchPlunge {
            elastic_axis_x_m: 0.25,
        },
    )
    .expect("solver");
    let dt = case.time_step_s();
    for step in 1..=case.steps {
        let t = step as f64 * dt;
        let w = 2.0 * std::f64::consts::PI * 0.5;
        let q = [0.02 * (w * t).sin(), 0.02 * (w * t).cos()];
        let qdot = [0.02 * w * (w * t).cos(), -0.02 * w * (w * t).sin()];
        solver.advance(dt, &q, &qdot).expect("step");
    }
    let loads = solver.loads();
    (loads.cl, loads.generalized_forces.clone())
}

#[test]
fn free_wake_loads_of_the_tree_are_within_ten_tolerances_of_the_direct_run() {
    let tolerance = 1e-4;
    let (cl_direct, q_direct) = free_wake_loads(WakeSummation::Direct, tolerance);
    let (cl_tree, q_tree) = free_wake_loads(WakeSummation::Tree, tolerance);
    let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= 10.0 * tolerance * scale;
    assert!(
        close(cl_tree, cl_direct, cl_direct.abs()),
        "CL {cl_tree} vs {cl_direct}"
    );
    let scale = q_direct.iter().fold(0.0f64, |m, q| m.max(q.abs()));
    for (i, (t, d)) in q_tree.iter().zip(&q_direct).enumerate() {
        assert!(close(*t, *d, scale), "Q{} {t} vs {d}", i + 1);
    }
    assert_ne!(cl_tree, cl_direct, "the tree must have run");
}

#[test]
fn the_elastic_wing_in_a_free_wake_sums_in_single_precision_and_keeps_its_history() {
    // The paper's elastic wing above its critical speed (core 1e-4 chord, cosine spacing, a
    // deforming wing, strong coupling), free wake, 24 steps: the wake nodes and control points
    // sum in single precision (Auto), the bound legs in double; the modal coordinates stay within
    // 1e-5 of the exact sums' and every corrector iteration converges. With the legs in single
    // precision, the rounding of r1 x r2 at each leg's own segment comes back multiplied by
    // 1 / r_c^2 and the first step's iteration does not converge.
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/cases/elastic_above.json");
    let history = |summation| {
        let mut case = AeroelasticCase::load(&path).expect("shipped case");
        case.aero.wake = WakeModel::Free;
        case.aero.wake_summation = summation;
        case.run.duration_s = 24.0 / 640.0;
        let structure = case.resolve_structure().expect("structure");
        let speed = case.history_speed_m_s.expect("history speed");
        case.history_at(&structure, speed)
            .expect("the coupled run converges")
    };
    let (exact, fast) = (history(WakeSummation::Direct), history(WakeSummation::Auto));
    for (e, f) in exact.q.iter().zip(&fast.q) {
        let scale = e.iter().fold(0.0f64, |m, q| m.max(q.abs()));
        for (a, b) in e.iter().zip(f) {
            assert!((a - b).abs() <= 1e-5 * scale, "q {b} against {a}");
        }
    }
    assert_ne!(exact.q, fast.q, "single precision must have run");
}

#[test]
fn single_precision_sums_keep_the_loads_of_a_wing_with_a_tiny_core() {
    // The case files' core is 1e-4 chord, where rounding errors near a segment are amplified
    // most: the wake nodes and control points sum in single precision (Auto at the default
    // tolerance), the bound legs (on their own segments) in double; the loads stay within 1e-5
    // (legs in single precision miss it).
    let loads = |summation| {
        let mut config = peer_config(summation, 1e-4);
        config.core_radius_m = 1e-4;
        config.surfaces[0].spanwise_spacing = Spacing::Cosine;
        free_wake_loads_of(&config, 40)
    };
    let (cl_exact, q_exact) = loads(WakeSummation::Direct);
    let (cl_fast, q_fast) = loads(WakeSummation::Auto);
    assert!(
        (cl_fast - cl_exact).abs() <= 1e-5 * cl_exact.abs(),
        "CL {cl_fast} vs {cl_exact}"
    );
    let scale = q_exact.iter().fold(0.0f64, |m, q| m.max(q.abs()));
    for (i, (f, e)) in q_fast.iter().zip(&q_exact).enumerate() {
        assert!((f - e).abs() <= 1e-5 * scale, "Q{} {f} vs {e}", i + 1);
    }
    assert_ne!(cl_fast, cl_exact, "single precision must have run");
}
