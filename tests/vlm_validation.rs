//! The vortex-lattice validation suite (issue 2, items 1-7) on the standard grids: every case
//! compares a number computed by the solver with its published reference at the issue's
//! tolerance. `uvlm-fmu validate` prints the same rows.

use uvlm_fmu::vlm::validation::{self, Fidelity, ValidationRow};

fn check(rows: Vec<ValidationRow>) {
    for r in &rows {
        println!(
            "{} | reference {:.5} computed {:.5} error {:+.3e} tolerance {}",
            r.case, r.reference, r.computed, r.error, r.tolerance
        );
    }
    let failed: Vec<&ValidationRow> = rows.iter().filter(|r| !r.pass).collect();
    assert!(failed.is_empty(), "failed: {failed:#?}");
}

#[test]
fn steady_rectangular_lift_slopes() {
    check(validation::steady_lift_slopes(Fidelity::Standard).unwrap());
}

#[test]
fn bertin_smith_swept_wing() {
    check(vec![validation::bertin_smith_swept_wing().unwrap()]);
}

#[test]
fn elliptic_wing_span_efficiency() {
    check(vec![validation::elliptic_span_efficiency(
        Fidelity::Standard,
    )
    .unwrap()]);
}

#[test]
fn wagner_impulsive_start() {
    check(validation::wagner_impulsive_start(Fidelity::Standard).unwrap());
}

#[test]
fn theodorsen_harmonic_pitch_and_plunge() {
    check(validation::theodorsen_harmonic(Fidelity::Standard).unwrap());
}

#[test]
fn free_wake_matches_prescribed_at_small_angle() {
    check(validation::free_against_prescribed_wake(Fidelity::Standard).unwrap());
}

#[test]
fn free_wake_rolls_up_at_the_tips() {
    check(vec![
        validation::tip_wake_rollup(Fidelity::Standard).unwrap()
    ]);
}

#[test]
fn marching_without_motion_converges_to_steady() {
    check(validation::unsteady_converges_to_steady().unwrap());
}

#[test]
fn the_prescribed_wake_does_not_roll_up() {
    // The roll-up measure is not trivially satisfied: a wake convected with the free stream stays
    // flat and does not wind at all.
    let solver =
        validation::impulsive_start(10.0, uvlm_fmu::vlm::WakeModel::Prescribed, 4, 12, 48).unwrap();
    let turns = validation::tip_wake_turns(&solver);
    assert!(turns.abs() < 0.05, "{turns}");
}

#[test]
fn observed_order_of_a_second_order_sequence_is_two() {
    let value = |h: f64| 1.0 + 0.3 * h * h;
    let order = validation::observed_order(value(0.4), value(0.2), value(0.1), 2.0);
    assert!((order - 2.0).abs() < 1e-9, "{order}");
}
