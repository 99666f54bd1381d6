//! Hostile calls through the C ABI of the shipped binary, each in its own process (a C host,
//! `tests/fixtures/abi_driver.c`), so that a crash fails its test instead of the suite.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Compile the C driver into `dir`.
fn driver(dir: &Path) -> PathBuf {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/abi_driver.c");
    let exe = dir.join("abi_driver");
    let status = Command::new("cc")
        .args(["-O1", "-g", "-pthread", "-o"])
        .arg(&exe)
        .arg(&source)
        .arg("-ldl")
        .status()
        .expect("a C compiler (cc) on PATH");
    assert!(status.success(), "compiling {}", source.display());
    exe
}

/// Run the driver in `mode`; the child must exit 0 and print "ok".
fn hostile(mode: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let exe = driver(dir.path());
    let library =
        uvlm_fmu::fmi::package::locate_shared_library(Path::new(env!("CARGO_BIN_EXE_uvlm-fmu")))
            .unwrap();
    let out = Command::new(&exe)
        .arg(&library)
        .arg(uvlm_fmu::models::uvlm_aero::GUID)
        .args(mode)
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    assert!(
        out.status.success() && stdout.starts_with("ok"),
        "{mode:?}: {} (a signal means a crash)\nstdout: {stdout}\nstderr: {stderr}",
        out.status
    );
    eprintln!("{mode:?}: {}", stdout.trim());
    stderr
}

#[test]
fn a_freed_instance_is_an_error_not_a_use_after_free() {
    let stderr = hostile(&["freed-instance"]);
    assert!(
        stderr.contains("fmi2DoStep: the fmi2Component is not a live instance"),
        "{stderr}"
    );
}

#[test]
fn an_unmapped_instance_pointer_is_an_error_not_a_segfault() {
    hostile(&["bogus-instance"]);
}

#[test]
fn a_freed_fmu_state_is_an_error() {
    let stderr = hostile(&["freed-state"]);
    assert!(
        stderr.contains("does not point to a live FMU state"),
        "{stderr}"
    );
}

#[test]
fn an_unmapped_fmu_state_pointer_is_an_error() {
    hostile(&["bogus-state"]);
}

#[test]
fn freeing_an_instance_while_another_thread_steps_it_is_safe() {
    hostile(&["free-during-step"]);
}

#[test]
fn a_speed_of_1e308_is_an_error_not_nan() {
    let stderr = hostile(&["huge-speed"]);
    assert!(stderr.contains("dynamic pressure"), "{stderr}");
}

#[test]
fn damaged_serialized_states_are_all_refused() {
    hostile(&["flipped-state", "400"]);
}

#[test]
fn fifty_life_cycles_succeed() {
    hostile(&["lifecycles", "50"]);
}
