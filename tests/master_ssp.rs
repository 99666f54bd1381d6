//! The master through FMI on SSP systems of foreign (C) FMUs, and `uvlm-fmu simulate` on bad input.

#[path = "fixtures/mod.rs"]
mod fixtures;

use fixtures::{exact, system_dir, FixtureOptions, CONNECTIONS};
use std::path::Path;
use std::process::Command;
use uvlm_fmu::master::session::{simulate, SimulateOptions};
use uvlm_fmu::master::{Acceleration, Coupling};
use uvlm_fmu::output::csv::read_columns;

fn run(ssd: &Path, out: &Path, h: f64, coupling: Coupling) -> f64 {
    let options = SimulateOptions {
        step_size: Some(h),
        coupling,
        acceleration: Acceleration::IqnIls,
        tolerance: 1e-12,
        out_dir: out.to_path_buf(),
        ..SimulateOptions::default()
    };
    let report = simulate(ssd, &options, &mut |_, _| {}).unwrap();
    let (header, cols) = read_columns(&report.results_csv).unwrap();
    assert_eq!(header, ["time", "a.x", "b.x"]);
    let n = cols[0].len() - 1;
    assert!((cols[0][n] - 4.0).abs() < 1e-12);
    let e = exact(4.0);
    (cols[1][n] - e[0]).abs().max((cols[2][n] - e[2]).abs())
}

fn observed_order(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

/// Final-time errors of the two-oscillator system built with `options` at h = 0.02, 0.01, 0.005.
fn errors(options: FixtureOptions, coupling: Coupling) -> Vec<f64> {
    let (dir, ssd) = system_dir(options, "", CONNECTIONS);
    let out = dir.path().join("out");
    [0.02, 0.01, 0.005]
        .iter()
        .map(|&h| run(&ssd, &out, h, coupling))
        .collect()
}

#[test]
fn strong_coupling_through_fmi_is_second_order_and_loose_first_order() {
    let strong = errors(FixtureOptions::default(), Coupling::Strong);
    let loose = errors(FixtureOptions::default(), Coupling::Jacobi);
    eprintln!(
        "strong errors {strong:?} orders {:?}",
        observed_order(&strong)
    );
    eprintln!(
        "jacobi errors {loose:?} orders {:?}",
        observed_order(&loose)
    );
    for p in observed_order(&strong) {
        assert!((p - 2.0).abs() < 0.15, "strong order {p}");
    }
    for p in observed_order(&loose) {
        assert!((p - 1.0).abs() < 0.2, "loose order {p}");
    }
}

/// A C FMU with canInterpolateInputs="false" holds the step's mean input: second order too.
#[test]
fn strong_coupling_of_fmus_that_hold_their_inputs_is_second_order() {
    let held = errors(
        FixtureOptions {
            cannot_interpolate: true,
            ..Default::default()
        },
        Coupling::Strong,
    );
    eprintln!(
        "held-input errors {held:?} orders {:?}",
        observed_order(&held)
    );
    for p in observed_order(&held) {
        assert!((p - 2.0).abs() < 0.15, "held-input order {p}");
    }
}

fn uvlm_fmu(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_uvlm-fmu"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Every data row of a CSV has as many fields as the header.
fn assert_complete_rows(path: &Path) -> Vec<Vec<f64>> {
    let (header, cols) = read_columns(path).unwrap();
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.ends_with('\n'));
    for line in text.lines() {
        assert_eq!(line.split(',').count(), header.len(), "{line}");
    }
    cols
}

#[test]
fn simulate_writes_results_steps_and_summary() {
    let (dir, ssd) = system_dir(FixtureOptions::default(), "", CONNECTIONS);
    let out = dir.path().join("res");
    let (ok, stdout, stderr) = uvlm_fmu(&[
        "simulate",
        ssd.to_str().unwrap(),
        "--step",
        "0.01",
        "--stop",
        "1",
        "--accel",
        "aitken",
        "--record",
        "a.v",
        "--plot",
        "a.x",
        "--plot",
        "b.x",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("100 steps of 0.01 s"), "{stdout}");
    let cols = assert_complete_rows(&out.join("results.csv"));
    assert_eq!(cols.len(), 4);
    assert_eq!(cols[0].len(), 101);
    let steps = assert_complete_rows(&out.join("steps.csv"));
    assert!(steps[1].iter().all(|&k| k >= 1.0));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["steps"], 100);
    assert!(summary["error"].is_null());
    assert!(std::fs::metadata(out.join("plot.png")).unwrap().len() > 1000);
}

#[test]
fn an_fmu_error_mid_run_keeps_results_and_exits_non_zero() {
    let fail = r#"<ssv:Parameter name="fail_at"><ssv:Real value="0.5"/></ssv:Parameter>"#;
    let (dir, ssd) = system_dir(FixtureOptions::default(), fail, CONNECTIONS);
    let out = dir.path().join("res");
    let (ok, _, stderr) = uvlm_fmu(&[
        "simulate",
        ssd.to_str().unwrap(),
        "--step",
        "0.1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok);
    let last = stderr.lines().last().unwrap();
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(last.starts_with("uvlm-fmu: error: at t = 0.5 s: a: fmi2DoStep returned fmi2Error: spring broke at t = 0.5 s"), "{stderr}");
    let cols = assert_complete_rows(&out.join("results.csv"));
    assert_eq!(cols[0].len(), 6, "t = 0 and five steps up to 0.5 s");
    assert!((cols[0][5] - 0.5).abs() < 1e-12);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary["error"].as_str().unwrap().contains("spring broke"));
    assert_eq!(summary["steps"], 5);
}

#[test]
fn an_fmu_discard_mid_run_is_a_clear_error() {
    let discard = r#"<ssv:Parameter name="discard_at"><ssv:Real value="0.3"/></ssv:Parameter>"#;
    let (dir, ssd) = system_dir(FixtureOptions::default(), discard, CONNECTIONS);
    let out = dir.path().join("res");
    let (ok, _, stderr) = uvlm_fmu(&[
        "simulate",
        ssd.to_str().unwrap(),
        "--step",
        "0.1",
        "--coupling",
        "jacobi",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        stderr.contains("fmi2DoStep returned fmi2Discard: step of 0.1 s too large at t = 0.3 s"),
        "{stderr}"
    );
    assert_eq!(assert_complete_rows(&out.join("results.csv"))[0].len(), 4);
}

#[test]
fn a_step_that_does_not_converge_is_a_clear_error() {
    let (dir, ssd) = system_dir(FixtureOptions::default(), "", CONNECTIONS);
    let out = dir.path().join("res");
    let (ok, _, stderr) = uvlm_fmu(&[
        "simulate",
        ssd.to_str().unwrap(),
        "--step",
        "0.1",
        "--accel",
        "none",
        "--tol",
        "1e-15",
        "--max-iter",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        stderr.contains("the step from t = 0 s did not converge within 3 iterations"),
        "{stderr}"
    );
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert_eq!(assert_complete_rows(&out.join("results.csv"))[0].len(), 1);
}

#[test]
fn an_fmu_that_cannot_roll_back_runs_loosely_with_a_warning() {
    let (dir, ssd) = system_dir(
        FixtureOptions {
            cannot_roll_back: true,
            ..Default::default()
        },
        "",
        CONNECTIONS,
    );
    let out = dir.path().join("res");
    let (ok, _, stderr) = uvlm_fmu(&[
        "simulate",
        ssd.to_str().unwrap(),
        "--step",
        "0.1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    assert!(
        stderr.contains("warning: component \"a\" cannot roll back"),
        "{stderr}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["coupling_used"], "gauss-seidel");
}

fn simulate_error(extra_a: &str, connections: &str) -> String {
    let (dir, ssd) = system_dir(FixtureOptions::default(), extra_a, connections);
    let out = dir.path().join("res");
    let (ok, _, stderr) = uvlm_fmu(&[
        "simulate",
        ssd.to_str().unwrap(),
        "--step",
        "0.1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(!out.join("results.csv").exists(), "checked before the run");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    stderr
}

#[test]
fn inconsistent_systems_are_errors_before_the_run() {
    let e = simulate_error(
        "",
        r#"<ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u"/>"#,
    );
    assert!(
        e.contains("connection a.y -> b.u: component \"a\" has no variable \"y\""),
        "{e}"
    );
    assert_eq!(
        e.matches("connection a.y -> b.u").count(),
        1,
        "said once: {e}"
    );

    let e = simulate_error(
        "",
        r#"<ssd:Connection startElement="a" startConnector="x" endElement="b" endConnector="u"/>"#,
    );
    assert!(
        e.contains("input a.u is not connected and has no start value"),
        "{e}"
    );

    let e = simulate_error(
        "",
        r#"<ssd:Connection startElement="a" startConnector="x" endElement="b" endConnector="label"/>"#,
    );
    assert!(e.contains("b.label is not an input"), "{e}");

    let e = simulate_error(
        "",
        r#"<ssd:Connection startElement="a" startConnector="x" endElement="c" endConnector="u"/>"#,
    );
    assert!(e.contains("no component named \"c\""), "{e}");

    let e = simulate_error(
        r#"<ssv:Parameter name="k"><ssv:String value="stiff"/></ssv:Parameter>"#,
        CONNECTIONS,
    );
    assert!(
        e.contains(
            "parameter value for a.k: type mismatch, the variable is Real but the value is String"
        ),
        "{e}"
    );

    let e = simulate_error(
        r#"<ssv:Parameter name="k"><ssv:Real value="four"/></ssv:Parameter>"#,
        CONNECTIONS,
    );
    assert!(
        e.contains("parameter \"k\" of component \"a\": Real value \"four\" is not a number"),
        "{e}"
    );
}

#[test]
fn a_connector_type_disagreeing_with_the_fmu_is_an_error() {
    let (dir, ssd) = system_dir(FixtureOptions::default(), "", CONNECTIONS);
    let text = std::fs::read_to_string(&ssd).unwrap().replacen(
        r#"<ssd:Connector name="x" kind="output"><ssc:Real/></ssd:Connector>"#,
        r#"<ssd:Connector name="x" kind="output"><ssc:Integer/></ssd:Connector>"#,
        1,
    );
    std::fs::write(&ssd, text).unwrap();
    let (ok, _, stderr) = uvlm_fmu(&[
        "simulate",
        ssd.to_str().unwrap(),
        "--step",
        "0.1",
        "--out",
        dir.path().join("o").to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        stderr.contains(
            "connector \"x\" of component \"a\": declared Integer but the FMU's variable is Real"
        ),
        "{stderr}"
    );
}

#[test]
fn a_missing_or_corrupt_fmu_in_a_system_is_a_clear_error() {
    let (dir, ssd) = system_dir(FixtureOptions::default(), "", CONNECTIONS);
    let fmu = dir.path().join("osc.fmu");
    std::fs::write(&fmu, b"PK\x03\x04 truncated").unwrap();
    let (ok, _, stderr) = uvlm_fmu(&[
        "simulate",
        ssd.to_str().unwrap(),
        "--step",
        "0.1",
        "--out",
        dir.path().join("o").to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        stderr.contains("component \"a\": FMU")
            && stderr.contains("osc.fmu is not a valid zip archive"),
        "{stderr}"
    );
    std::fs::remove_file(&fmu).unwrap();
    let (ok, _, stderr) = uvlm_fmu(&[
        "simulate",
        ssd.to_str().unwrap(),
        "--step",
        "0.1",
        "--out",
        dir.path().join("o").to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        stderr.contains("component \"a\": cannot read FMU") && stderr.contains("No such file"),
        "{stderr}"
    );
}
