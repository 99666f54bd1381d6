//! The coupling-facing API of the vortex-lattice solver: errors, state, consistency of loads.

use uvlm_fmu::modeset::{Mode, ModeSet, MODE_SET_FORMAT_VERSION};
use uvlm_fmu::vlm::{
    ShapeBasis, SurfaceSpec, UnsteadySolver, UvlmConfig, VlmError, WakeModel, WakeSummation,
};

fn wing(span: f64, chord: f64, m: usize, n: usize) -> UvlmConfig {
    let mut c = UvlmConfig::single_wing(SurfaceSpec::rectangular(span, chord, m, n), 20.0, 1.2);
    c.static_angle_rad = 3f64.to_radians();
    c
}

fn rigid() -> ShapeBasis {
    ShapeBasis::RigidPitchPlunge {
        elastic_axis_x_m: 0.3,
    }
}

#[test]
fn bad_input_names_the_cause() {
    let mut c = wing(2.0, 1.0, 2, 4);
    c.surfaces[0].span_m = 0.0;
    let e = UnsteadySolver::new(&c, rigid()).unwrap_err();
    assert!(
        matches!(e, VlmError::DegenerateGeometry(_)) && e.to_string().contains("span_m"),
        "{e}"
    );

    let mut c = wing(2.0, 1.0, 2, 4);
    c.surfaces[0].chordwise_panels = 0;
    assert!(UnsteadySolver::new(&c, rigid())
        .unwrap_err()
        .to_string()
        .contains("chordwise_panels"));

    let mut c = wing(2.0, 1.0, 2, 4);
    c.freestream_m_s = f64::NAN;
    assert!(UnsteadySolver::new(&c, rigid())
        .unwrap_err()
        .to_string()
        .contains("freestream_m_s"));

    // A tip chord that makes the leading and trailing edges cross.
    let mut c = wing(2.0, 1.0, 2, 4);
    c.surfaces[0].tip_chord_m = -0.5;
    assert!(matches!(
        UnsteadySolver::new(&c, rigid()),
        Err(VlmError::DegenerateGeometry(_))
    ));

    let mut s = UnsteadySolver::new(&wing(2.0, 1.0, 2, 4), rigid()).unwrap();
    let before = s.clone();
    for dt in [0.0, -1.0, f64::INFINITY] {
        let e = s.advance(dt, &[0.0, 0.0], &[0.0, 0.0]).unwrap_err();
        assert!(e.to_string().contains("dt"), "{e}");
    }
    let e = s.advance(0.01, &[0.0, f64::NAN], &[0.0, 0.0]).unwrap_err();
    assert!(e.to_string().contains("q[2]"), "{e}");
    let e = s
        .advance(0.01, &[0.0, 0.0], &[f64::INFINITY, 0.0])
        .unwrap_err();
    assert!(e.to_string().contains("qdot[1]"), "{e}");
    assert!(s
        .advance(0.01, &[0.0], &[0.0])
        .unwrap_err()
        .to_string()
        .contains("2 coordinates"));
    // A pitch that turns the wing past the vertical collapses nothing but is still finite; a
    // failed step leaves the state untouched.
    assert_eq!(s, before);
}

#[test]
fn a_clone_and_a_serialized_state_continue_bit_for_bit() {
    // Direct sums, and the treecode, whose fields of the lattice a serialized state leaves out
    // and the restored solver rebuilds.
    for summation in [WakeSummation::Auto, WakeSummation::Tree] {
        clone_and_serialized_state_continue_bit_for_bit(summation);
    }
}

fn clone_and_serialized_state_continue_bit_for_bit(summation: WakeSummation) {
    let mut c = wing(3.0, 1.0, 3, 6);
    c.wake = WakeModel::Free;
    c.wake_summation = summation;
    let mut s = UnsteadySolver::new(&c, rigid()).unwrap();
    let dt = 0.02;
    let motion = |t: f64| {
        (
            [0.01 * (3.0 * t).sin(), 0.02 * (2.0 * t).sin()],
            [0.03 * (3.0 * t).cos(), 0.04 * (2.0 * t).cos()],
        )
    };
    for k in 1..=5 {
        let (q, qd) = motion(k as f64 * dt);
        s.advance(dt, &q, &qd).unwrap();
    }
    let bytes = postcard::to_allocvec(&s).unwrap();
    let mut restored: UnsteadySolver = postcard::from_bytes(&bytes).unwrap();
    let mut cloned = s.clone();
    for k in 6..=9 {
        let (q, qd) = motion(k as f64 * dt);
        s.advance(dt, &q, &qd).unwrap();
        restored.advance(dt, &q, &qd).unwrap();
        cloned.advance(dt, &q, &qd).unwrap();
    }
    assert_eq!(s.loads(), restored.loads(), "{summation:?}");
    assert_eq!(s, restored, "{summation:?}");
    assert_eq!(s, cloned, "{summation:?}");
    assert!((s.time() - 9.0 * dt).abs() < 1e-12);
    assert!(s.loads().cl.is_finite() && s.loads().cl > 0.0);
}

#[test]
fn split_step_equals_advance() {
    let c = wing(3.0, 1.0, 3, 5);
    let mut a = UnsteadySolver::new(&c, rigid()).unwrap();
    a.start_from_steady(&[0.0, 0.01]).unwrap();
    let mut b = a.clone();
    a.advance(0.01, &[0.001, 0.012], &[0.1, 0.2]).unwrap();
    let convected = b.convect_wake(0.01).unwrap();
    // A corrector iteration: try one motion, roll back, solve again with the same convection.
    let start = b.clone();
    b.advance_convected(&convected, &[0.0, 0.0], &[0.0, 0.0])
        .unwrap();
    let mut b = start;
    b.advance_convected(&convected, &[0.001, 0.012], &[0.1, 0.2])
        .unwrap();
    assert_eq!(a, b);
}

#[test]
fn rigid_generalized_forces_are_whole_wing_lift_and_moment() {
    let c = wing(2.5, 0.8, 4, 8);
    let mut s = UnsteadySolver::new(&c, rigid()).unwrap();
    s.start_from_steady(&[0.0, 0.0]).unwrap();
    let l = s.loads();
    let qs = c.dynamic_pressure_pa() * s.body_lattice().reference_area_m2;
    let lift = l.cl * qs;
    assert!(
        (l.generalized_forces[0] - lift).abs() < 1e-9 * lift.abs(),
        "{l:?}"
    );
    let moment = l.cm * qs * s.body_lattice().reference_chord_m;
    assert!(
        (l.generalized_forces[1] - moment).abs() < 1e-9 * lift.abs(),
        "{l:?}"
    );
    // Elastic axis behind the quarter chord: lift ahead of it pitches the nose up.
    assert!(moment > 0.0);
}

/// A mode set describing rigid heave and rigid pitch about x = 0.3 m.
fn rigid_modes(span: f64) -> ModeSet {
    let mode = |name: &str, heave: f64, twist: f64| Mode {
        name: name.into(),
        omega_rad_s: 1.0,
        heave: vec![heave; 2],
        twist: vec![twist; 2],
    };
    ModeSet {
        version: MODE_SET_FORMAT_VERSION,
        stations_m: vec![0.0, span],
        elastic_axis_x_m: vec![0.3; 2],
        modes: vec![mode("heave", 1.0, 0.0), mode("pitch", 0.0, 1.0)],
        mass: vec![vec![1.0, 0.0], vec![0.0, 1.0]],
        stiffness: vec![vec![1.0, 0.0], vec![0.0, 1.0]],
        damping: vec![vec![0.0; 2]; 2],
        gravity_load: vec![0.0; 2],
    }
}

#[test]
fn modal_basis_with_rigid_modes_matches_the_rigid_basis() {
    // With no static angle, body z is vertical, so modal heave and twist equal plunge and pitch.
    let mut c = wing(2.0, 1.0, 3, 6);
    c.static_angle_rad = 0.0;
    let mut a = UnsteadySolver::new(&c, rigid()).unwrap();
    let mut b = UnsteadySolver::new(&c, ShapeBasis::Modal(rigid_modes(2.0))).unwrap();
    a.start_from_steady(&[0.0, 0.02]).unwrap();
    b.start_from_steady(&[0.0, 0.02]).unwrap();
    for k in 1..=6 {
        let t = 0.02 * k as f64;
        let q = [0.01 * t, 0.02 + 0.1 * t];
        let qd = [0.01, 0.1];
        a.advance(0.02, &q, &qd).unwrap();
        b.advance(0.02, &q, &qd).unwrap();
    }
    let (la, lb) = (a.loads(), b.loads());
    assert!(
        (la.cl - lb.cl).abs() < 1e-10 * la.cl.abs(),
        "{} {}",
        la.cl,
        lb.cl
    );
    assert!((la.cm - lb.cm).abs() < 1e-9, "{} {}", la.cm, lb.cm);
    // Rigid Q refers to the whole wing, modal Q to the one semispan modeled.
    for (qa, qb) in la.generalized_forces.iter().zip(&lb.generalized_forces) {
        assert!((qa - 2.0 * qb).abs() < 1e-9 * qa.abs(), "{qa} {qb}");
    }
}

#[test]
fn lattice_views_cover_wing_and_wake() {
    let c = wing(2.0, 1.0, 3, 4);
    let mut s = UnsteadySolver::new(&c, rigid()).unwrap();
    for _ in 0..3 {
        s.advance(0.05, &[0.0, 0.0], &[0.0, 0.0]).unwrap();
    }
    let bound = &s.bound_lattice()[0];
    assert_eq!((bound.rows, bound.cols, bound.gamma.len()), (4, 5, 12));
    assert!(bound.pressure_jump_pa.iter().all(|p| p.is_finite()));
    let wake = &s.wake_lattice()[0];
    assert_eq!((wake.rows, wake.gamma.len()), (4, 12));
    // The prescribed wake leaves with the free stream: the row shed two steps ago lies 2 U dt
    // behind the newest shed line (row 3 is the trailing row of the start, not a shed line).
    let dx = wake.nodes[2 * 5][0] - wake.nodes[0][0];
    assert!((dx - 2.0 * 20.0 * 0.05).abs() < 1e-9, "{dx}");
}

#[test]
fn a_step_too_short_for_the_wake_is_an_error_naming_it() {
    let mut s = UnsteadySolver::new(&wing(2.0, 1.0, 2, 3), rigid()).unwrap();
    let e = s.advance(1e-12, &[0.0, 0.0], &[0.0, 0.0]).unwrap_err();
    assert!(
        matches!(e, VlmError::InvalidInput(_)) && e.to_string().contains("dt = 0.000000000001 s"),
        "{e}"
    );
    assert_eq!(s.time(), 0.0, "the state is unchanged");
}

#[test]
fn a_wake_that_blows_up_is_an_error_not_nan() {
    let mut s = UnsteadySolver::new(&wing(2.0, 1.0, 2, 3), rigid()).unwrap();
    let mut failure = None;
    for _ in 0..6 {
        match s.advance(1e300, &[0.0, 0.0], &[0.0, 0.0]) {
            Ok(()) => assert!(s.loads().cl.is_finite(), "{:?}", s.loads()),
            Err(e) => {
                failure = Some(e);
                break;
            }
        }
    }
    let e = failure.expect("an absurd step must fail");
    assert!(matches!(e, VlmError::WakeBlowUp(_)), "{e}");
    assert!(e.to_string().contains("wake"), "{e}");
    assert!(s.loads().cl.is_finite() && s.loads().generalized_forces.iter().all(|q| q.is_finite()));
    // A motion that overflows the arithmetic is refused as well.
    let e = s.advance(0.01, &[1e308, 0.0], &[1e308, 0.0]);
    assert!(e.is_err());
}

#[test]
fn relaxed_steady_start_continues_without_transient() {
    let mut surface = SurfaceSpec::rectangular(2.0, 1.0, 4, 12);
    surface.spanwise_spacing = uvlm_fmu::vlm::Spacing::Cosine;
    let mut c = UvlmConfig::single_wing(surface, 10.0, 1.2);
    c.static_angle_rad = 5f64.to_radians();
    c.core_radius_m = 0.025;
    let mut flat = UnsteadySolver::new(&c, rigid()).unwrap();
    flat.start_from_steady(&[0.0, 0.0]).unwrap();
    c.wake = WakeModel::Free;
    let mut relaxed = UnsteadySolver::new(&c, rigid()).unwrap();
    relaxed.start_from_steady(&[0.0, 0.0]).unwrap();
    let cl = relaxed.loads().cl;
    assert!(
        (cl / flat.loads().cl - 1.0).abs() < 0.01,
        "{cl} {}",
        flat.loads().cl
    );
    // The relaxed wake left the plane of the flat one near the tip (roll-up begins).
    let (w, f) = (&relaxed.wake_lattice()[0], &flat.wake_lattice()[0]);
    let near = 13 * 10;
    let moved = w.nodes[..near]
        .iter()
        .zip(&f.nodes[..near])
        .map(|(a, b)| (a[2] - b[2]).abs())
        .fold(0.0, f64::max);
    assert!(moved > 0.01, "{moved}");
    for _ in 0..8 {
        relaxed.advance(0.025, &[0.0, 0.0], &[0.0, 0.0]).unwrap();
    }
    assert!(
        (relaxed.loads().cl / cl - 1.0).abs() < 1e-3,
        "{} {cl}",
        relaxed.loads().cl
    );
}

/// A steady start asked for more wake rows than the untruncated start wake spans (60 near rows
/// plus a closing row of 50 spans and chords: 360 rows of 0.5 m here) builds the near rows and
/// one closing row to the asked length, not every row: the same flat vortex lines, so the same
/// loads, and a huge count no longer means a huge start wake.
#[test]
fn a_huge_wake_row_count_starts_from_a_closed_near_wake() {
    let start = |rows: Option<usize>| {
        let mut c = wing(2.0, 1.0, 2, 4);
        c.max_wake_rows = rows;
        let mut s = UnsteadySolver::new(&c, rigid()).unwrap();
        s.start_from_steady(&[0.0, 0.0]).unwrap();
        s
    };
    let ring_rows = |s: &UnsteadySolver| s.wake_lattice()[0].rows - 1;
    let every_row = start(Some(360));
    let closed = start(Some(361));
    let huge = start(Some(100_000_000));
    let untruncated = start(None);
    assert_eq!(ring_rows(&every_row), 360);
    assert_eq!(ring_rows(&closed), 61);
    assert_eq!(ring_rows(&huge), 61);
    assert_eq!(ring_rows(&untruncated), 61);
    // The closed wake reaches as far as the rows would have: 361 x 0.5 m behind the trailing
    // edge.
    let length = |s: &UnsteadySolver| {
        let nodes = &s.wake_lattice()[0].nodes;
        nodes.last().unwrap()[0] - nodes[0][0]
    };
    assert!(
        (length(&closed) - 180.5).abs() < 1e-9,
        "{}",
        length(&closed)
    );
    assert!(
        (length(&every_row) - 180.0).abs() < 1e-9,
        "{}",
        length(&every_row)
    );
    // One row more of wake 180 m behind the wing moves the lift by ~1e-6; a wake cut at the
    // 61 rows (30 m) would move it by ~1e-3.
    let near = |a: &UnsteadySolver, b: &UnsteadySolver, tol: f64| {
        let (x, y) = (a.loads().cl, b.loads().cl);
        assert!((x / y - 1.0).abs() < tol, "{x} {y}");
    };
    near(&closed, &every_row, 1e-5);
    near(&untruncated, &every_row, 1e-5);
    near(&huge, &every_row, 1e-4);
    // The marching goes on from it as from every row: a pitch step, then two more steps.
    let (mut a, mut b) = (every_row, closed);
    for s in [&mut a, &mut b] {
        s.advance(0.025, &[0.0, 0.01], &[0.0, 0.4]).unwrap();
        s.advance(0.025, &[0.0, 0.01], &[0.0, 0.0]).unwrap();
        s.advance(0.025, &[0.0, 0.01], &[0.0, 0.0]).unwrap();
    }
    assert_eq!((ring_rows(&a), ring_rows(&b)), (360, 64));
    near(&a, &b, 1e-5);
}

#[test]
fn a_wing_and_a_tail_interact_through_the_wake() {
    let mut tail = SurfaceSpec::rectangular(1.0, 0.5, 2, 4);
    tail.name = "tail".into();
    tail.root_le_m = [4.0, 0.0, 0.0];
    let mut both = wing(2.0, 1.0, 3, 6);
    both.surfaces.push(tail.clone());
    let mut alone = wing(2.0, 1.0, 3, 6);
    alone.surfaces = vec![SurfaceSpec {
        root_le_m: [0.0; 3],
        ..tail
    }];
    let mut s = UnsteadySolver::new(&both, rigid()).unwrap();
    let mut t = UnsteadySolver::new(&alone, rigid()).unwrap();
    s.start_from_steady(&[0.0, 0.0]).unwrap();
    t.start_from_steady(&[0.0, 0.0]).unwrap();
    assert_eq!(s.bound_lattice().len(), 2);
    assert_eq!(s.loads().strip_cl.len(), 6 + 4);
    // The wing's downwash lowers the tail's sectional lift below that of the isolated tail.
    let tail_cl = s.loads().strip_cl[6];
    let isolated = t.loads().strip_cl[0];
    assert!(tail_cl < 0.9 * isolated, "{tail_cl} {isolated}");
    s.advance(0.01, &[0.0, 0.0], &[0.0, 0.0]).unwrap();
    assert_eq!(s.wake_lattice()[1].surface, "tail");
}
