//! The Goland wing's flutter boundary from time-marching coupled runs (issue 6): the vortex
//! lattice on the four-mode ModalWing structure of `uvlm-fmu modes`, as `uvlm-fmu flutter --case
//! examples/cases/goland.json` runs it (8 x 12 panels per semispan, cosine spanwise, one panel
//! transit per step, prescribed wake of 80 rows = 10 chords, rho = 1.02 kg/m^3), on a narrowed
//! speed bracket. Reference (validation.md): SHARPy's linearised UVLM, 166 m/s, at about
//! 70 rad/s. The lattice study (README) shows the speed rising with the chordwise rings (4, 8, 16:
//! 157.8, 165.2, and more on 16), so this 8-ring lattice is not converged; the 5 % tolerance is
//! the lattice's, not a claim about the limit.

use uvlm_fmu::analysis::case::AeroelasticCase;

#[test]
fn goland_wing_flutters_within_five_percent_of_the_three_dimensional_uvlm() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/cases/goland.json");
    let mut case = AeroelasticCase::load(&path).unwrap();
    case.speeds.from_m_s = 150.0;
    case.speeds.to_m_s = 180.0;
    case.speeds.count = 2;
    case.speed_tolerance_m_s = 2.0;
    let result = case.flutter_search().unwrap();
    let (speed, frequency_rad_s) = result
        .critical()
        .unwrap_or_else(|| panic!("no flutter boundary in the range: {:?}", result.points));
    println!("Goland flutter: {speed:.2} m/s at {frequency_rad_s:.2} rad/s (reference 166 m/s, ~70 rad/s)");
    assert!(
        (speed / 166.0 - 1.0).abs() < 0.05,
        "flutter speed {speed} m/s"
    );
    assert!(
        (frequency_rad_s / 70.0 - 1.0).abs() < 0.05,
        "flutter frequency {frequency_rad_s} rad/s"
    );
}
