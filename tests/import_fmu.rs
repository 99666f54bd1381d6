//! The importer on a foreign FMU built from C, and on broken FMUs.

#[path = "fixtures/mod.rs"]
mod fixtures;

use fixtures::{build_fmu, write_zip, FixtureOptions};
use uvlm_fmu::fmi::import::{Fmu, ImportError, VariableKind};
use uvlm_fmu::fmi::model::Causality;

#[test]
fn a_foreign_fmu_loads_and_matches_the_free_oscillation() {
    let dir = tempfile::tempdir().unwrap();
    let path = build_fmu(dir.path(), "osc.fmu", FixtureOptions::default());
    let fmu = Fmu::open(&path).unwrap();
    let d = &fmu.description;
    assert_eq!(d.co_simulation.model_identifier, "COscillator");
    assert!(d.co_simulation.can_get_and_set_fmu_state && d.co_simulation.can_interpolate_inputs);
    let u = d.variable("u").unwrap();
    assert_eq!((u.causality, u.value_reference), (Causality::Input, 2));
    assert_eq!(
        d.variable("label").unwrap().kind,
        VariableKind::String {
            start: Some("none".into())
        }
    );
    assert!(fmu.resources_dir().join("readme.txt").is_file());

    // A free oscillator (kc = 0): x = x0 cos(t sqrt(k/m)).
    let mut inst = fmu.instantiate("free").unwrap();
    inst.enter_initialization_mode(0.0, Some(1.0)).unwrap();
    inst.set_real(&[3, 4, 5, 6], &[2.0, 8.0, 0.0, 0.05])
        .unwrap();
    inst.set_string(&[0], &["hello"]).unwrap();
    inst.set_real(&[2], &[0.0]).unwrap();
    inst.exit_initialization_mode().unwrap();
    let h = 1e-3;
    for n in 0..1000 {
        inst.do_step(n as f64 * h, h).unwrap();
    }
    let mut x = [0.0];
    inst.get_real(&[0], &mut x).unwrap();
    let exact = 0.05 * (1.0f64 * 2.0).cos();
    assert!((x[0] - exact).abs() < 1e-10, "x(1) = {} vs {exact}", x[0]);
    assert_eq!(inst.get_string(&[0]).unwrap(), ["hello"]);

    // Rolling back restores the state exactly.
    inst.save_state().unwrap();
    inst.do_step(1.0, h).unwrap();
    inst.restore_state().unwrap();
    let mut again = [0.0];
    inst.get_real(&[0], &mut again).unwrap();
    assert_eq!(again[0], x[0]);
}

#[test]
fn a_binary_lacking_a_function_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let options = FixtureOptions {
        omit_cancel_step: true,
        ..Default::default()
    };
    let path = build_fmu(dir.path(), "lacking.fmu", options);
    let e = Fmu::open(&path).err().unwrap();
    assert!(matches!(e, ImportError::Load(_)), "{e}");
    assert!(
        e.to_string()
            .contains("does not export the FMI 2.0 function fmi2CancelStep"),
        "{e}"
    );
}

#[test]
fn missing_and_corrupt_fmus_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nowhere.fmu");
    let e = Fmu::open(&missing).err().unwrap();
    assert!(
        e.to_string()
            .starts_with(&format!("cannot read FMU {}", missing.display())),
        "{e}"
    );

    let corrupt = dir.path().join("corrupt.fmu");
    std::fs::write(&corrupt, b"this is not a zip archive").unwrap();
    let e = Fmu::open(&corrupt).err().unwrap();
    assert!(
        e.to_string()
            .contains("corrupt.fmu is not a valid zip archive"),
        "{e}"
    );

    let no_binary = dir.path().join("nobinary.fmu");
    write_zip(
        &no_binary,
        &[(
            "modelDescription.xml",
            fixtures::model_description(FixtureOptions::default()).as_bytes(),
        )],
    );
    let e = Fmu::open(&no_binary).err().unwrap();
    assert!(
        e.to_string()
            .ends_with("has no binaries/linux64/COscillator.so"),
        "{e}"
    );

    let broken = dir.path().join("broken.fmu");
    let md = fixtures::model_description(FixtureOptions::default()).replace(
        "<Real unit=\"m/s\"/></ScalarVariable>",
        "<Real unit=\"m/s\"/></ScalarVariabl>",
    );
    write_zip(&broken, &[("modelDescription.xml", md.as_bytes())]);
    let e = Fmu::open(&broken).err().unwrap();
    assert!(
        e.to_string()
            .contains("broken.fmu!/modelDescription.xml:7: malformed XML"),
        "{e}"
    );
}

#[test]
fn an_error_status_carries_the_fmus_formatted_log_message() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&build_fmu(dir.path(), "osc.fmu", FixtureOptions::default())).unwrap();
    let mut inst = fmu.instantiate("breaking").unwrap();
    inst.enter_initialization_mode(0.0, None).unwrap();
    inst.set_real(&[2, 6, 7], &[0.0, 0.25, 0.5]).unwrap();
    inst.set_string(&[0], &["red"]).unwrap();
    inst.exit_initialization_mode().unwrap();
    inst.do_step(0.0, 0.25).unwrap();
    inst.do_step(0.25, 0.25).unwrap();
    let e = inst.do_step(0.5, 0.25).unwrap_err();
    // The message template's arguments were formatted by the logger shim.
    assert!(
        e.to_string().starts_with(
            "breaking: fmi2DoStep returned fmi2Error: spring broke at t = 0.5 s (x = "
        ),
        "{e}"
    );
    assert!(e.to_string().ends_with("m, label red)"), "{e}");
    assert!(!e.is_discard());
}
