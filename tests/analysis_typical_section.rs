//! The Hodges & Pierce typical section (issue 6) as a rigid wing of aspect ratio 200 on the
//! pitch-plunge structure, from examples/cases/typical_section.json, against Theodorsen's exact
//! two-dimensional flutter point (validation.md): U_F / (b omega_alpha) = 2.184,
//! omega_F / omega_alpha = 0.649.
//!
//! The case file's lattice (16 x 12 per semispan, one panel transit per step, a 10-chord wake)
//! gives 2.1854 (+0.06 %) and 0.6644 (+2.4 %) in a full search (README). To fit the CI budget this
//! test runs the same case on 8 chordwise rings, which the study puts at 2.1661 (-0.8 %) and
//! 0.6782 (+4.5 %): the speed converges from below and the frequency from above as the chord is
//! refined (8, 16, 32 rings), so the tolerances here (2 % and 5 %) are those of the coarser
//! lattice, not of the method. The sweep is narrowed to two speeds, -6 % and +5 % about the
//! reference, and narrowed once (two more runs): the growth rate is nearly linear in the speed
//! across such a bracket.

use uvlm_fmu::analysis::case::{AeroelasticCase, SpeedRange};

/// Theodorsen's flutter speed index U_F / (b omega_alpha) (Hodges & Pierce).
const SPEED_INDEX: f64 = 2.184;
/// Theodorsen's flutter frequency ratio omega_F / omega_alpha (Hodges & Pierce).
const FREQUENCY_RATIO: f64 = 0.649;

#[test]
fn typical_section_on_eight_rings_flutters_near_theodorsen() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/cases/typical_section.json");
    let mut case = AeroelasticCase::load(&path).unwrap();
    let surface = &mut case.aero.surfaces[0];
    surface.chordwise_panels = 8;
    case.aero.max_wake_rows = Some(80);
    let (_, b, omega_alpha) = case.typical_section().unwrap();
    let reference_speed = SPEED_INDEX * b * omega_alpha;
    case.speeds = SpeedRange {
        from_m_s: 0.94 * reference_speed,
        to_m_s: 1.05 * reference_speed,
        count: 2,
    };
    case.speed_tolerance_m_s = 0.04 * reference_speed;
    let result = case.flutter_search().unwrap();
    let (speed, frequency_rad_s) = result
        .critical()
        .unwrap_or_else(|| panic!("no flutter boundary in the bracket: {:?}", result.points));
    let (index, ratio) = (speed / (b * omega_alpha), frequency_rad_s / omega_alpha);
    println!(
        "typical section: U_F / (b omega_alpha) = {index:.4} (Theodorsen {SPEED_INDEX}, {:+.2} %), \
         omega_F / omega_alpha = {ratio:.4} (Theodorsen {FREQUENCY_RATIO}, {:+.2} %), {} runs",
        100.0 * (index / SPEED_INDEX - 1.0),
        100.0 * (ratio / FREQUENCY_RATIO - 1.0),
        result.points.len()
    );
    assert!(
        (index / SPEED_INDEX - 1.0).abs() < 0.02,
        "speed index {index}"
    );
    assert!(
        (ratio / FREQUENCY_RATIO - 1.0).abs() < 0.05,
        "frequency ratio {ratio}"
    );
}
