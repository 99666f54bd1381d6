//! The rigid wing (UvlmAero.fmu + PitchPlunge.fmu, `examples/rigid_wing_flutter.ssd`) coupled by
//! the master: FMI against in-process, accelerations, convergence with the step size.

#[path = "fixtures/mod.rs"]
mod fixtures;

use fixtures::{example_system, max_difference, simulate_columns};
use uvlm_fmu::master::session::{Backend, SimulateOptions};
use uvlm_fmu::master::{Acceleration, Coupling};

const EXAMPLE: &str = "rigid_wing_flutter.ssd";

fn options(h: f64, stop: f64, coupling: Coupling, acceleration: Acceleration) -> SimulateOptions {
    SimulateOptions {
        step_size: Some(h),
        stop_time: Some(stop),
        coupling,
        acceleration,
        tolerance: 1e-10,
        record: vec!["aero.CL".into()],
        ..SimulateOptions::default()
    }
}

#[test]
fn strong_coupling_through_the_fmus_equals_the_models_in_process() {
    let (dir, ssd) = example_system(EXAMPLE, &[]);
    let o = options(0.01, 0.6, Coupling::Strong, Acceleration::IqnIls);
    let (hf, fmu, rf) = simulate_columns(&ssd, &dir.path().join("fmu_run"), o.clone());
    let o_in = SimulateOptions {
        backend: Backend::InProcess,
        ..o
    };
    let (hi, inp, ri) = simulate_columns(&ssd, &dir.path().join("in_run"), o_in);
    assert_eq!(hf, hi);
    let worst = max_difference(&fmu, &inp);
    eprintln!(
        "rigid wing, 60 steps, {} columns: max |FMU - in-process| = {worst:e}; iterations/step {:.2} (FMU) and {:.2} (in-process)",
        fmu.len(),
        rf.summary.mean_iterations(),
        ri.summary.mean_iterations()
    );
    assert!(worst <= 1e-9, "{worst}");
    assert_eq!(rf.summary.steps, ri.summary.steps);
    let alpha = &fmu[hf.iter().position(|h| h == "structure.q[2]").unwrap()];
    assert!(alpha.iter().any(|a| a.abs() > 5e-3), "the wing moves");
}

#[test]
fn accelerated_iterations_take_fewer_steps_than_plain_fixed_point() {
    let (dir, ssd) = example_system(EXAMPLE, &[]);
    let mut means = Vec::new();
    let mut results = Vec::new();
    for acc in [
        Acceleration::None,
        Acceleration::Aitken,
        Acceleration::IqnIls,
    ] {
        let (_, cols, report) = simulate_columns(
            &ssd,
            &dir.path().join(format!("{acc:?}")),
            options(0.01, 1.0, Coupling::Strong, acc),
        );
        let s = &report.summary;
        eprintln!(
            "{acc:?}: mean iterations per step {:.2}, max {}",
            s.mean_iterations(),
            s.max_iterations()
        );
        means.push(s.mean_iterations());
        results.push(cols);
    }
    assert!(
        means[1] < means[0],
        "Aitken {} vs plain {}",
        means[1],
        means[0]
    );
    assert!(
        means[2] < means[1],
        "IQN-ILS {} vs Aitken {}",
        means[2],
        means[1]
    );
    // All converge to the same coupled solution (tolerance 1e-10 on the scaled residual).
    for other in &results[1..] {
        let d = max_difference(&results[0][1..3], &other[1..3]);
        assert!(d < 1e-7, "{d}");
    }
}

type Columns = (Vec<String>, Vec<Vec<f64>>);

/// Largest |alpha| difference between two runs over the times they share.
fn alpha_difference(a: &Columns, b: &Columns) -> f64 {
    let column = |c: &Columns| c.0.iter().position(|h| h == "structure.q[2]").unwrap();
    let (t, x) = (&a.1[0], &a.1[column(a)]);
    let (tb, xb) = (&b.1[0], &b.1[column(b)]);
    let mut worst = 0.0f64;
    for (ti, xi) in t.iter().zip(x) {
        if let Some(j) = tb.iter().position(|s| (s - ti).abs() < 1e-9) {
            worst = worst.max((xi - xb[j]).abs());
        }
    }
    worst
}

#[test]
fn the_coupled_result_converges_with_the_step_and_loose_coupling_lags() {
    // Keep the whole wake so that the wake length does not change with the step.
    let (dir, ssd) = example_system(
        EXAMPLE,
        &[(
            r#"name="max_wake_rows"><ssv:Integer value="107"/>"#,
            r#"name="max_wake_rows"><ssv:Integer value="0"/>"#,
        )],
    );
    let stop = 0.6;
    let run = |h: f64, coupling: Coupling| -> Columns {
        let tag = format!("{coupling:?}{h}");
        let (header, cols, _) = simulate_columns(
            &ssd,
            &dir.path().join(tag),
            options(h, stop, coupling, Acceleration::IqnIls),
        );
        (header, cols)
    };
    let reference = run(0.00125, Coupling::Strong);
    let steps = [0.01, 0.005, 0.0025];
    let strong: Vec<Columns> = steps.iter().map(|&h| run(h, Coupling::Strong)).collect();
    let loose: Vec<Columns> = steps.iter().map(|&h| run(h, Coupling::Jacobi)).collect();
    // The error of strong coupling against the finest step: coupling and aerodynamics together.
    let error: Vec<f64> = strong
        .iter()
        .map(|s| alpha_difference(s, &reference))
        .collect();
    // Loose against strong at the same step: the aerodynamics are discretized alike, so the
    // difference is the lag of loose coupling.
    let mut lag: Vec<f64> = strong
        .iter()
        .zip(&loose)
        .map(|(s, l)| alpha_difference(l, s))
        .collect();
    lag.push(alpha_difference(
        &run(0.00125, Coupling::Jacobi),
        &reference,
    ));
    let order = |e: &[f64]| -> Vec<f64> { e.windows(2).map(|w| (w[0] / w[1]).log2()).collect() };
    let sci = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.3e}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    eprintln!("steps {steps:?} s, alpha (rad) to t = {stop} s");
    eprintln!(
        "strong vs h = 0.00125 s: {} observed orders {:.2?}",
        sci(&error),
        order(&error)
    );
    eprintln!(
        "jacobi vs strong, same h (also at 0.00125 s): {} observed orders {:.2?}",
        sci(&lag),
        order(&lag)
    );
    for p in order(&error) {
        assert!(p > 1.5, "strong coupling converges at second order: {p}");
    }
    // The loose lag is first order: every pair of steps (measured 0.91, 0.96, 0.98 on the
    // converged loads of issue 10; with the old loads second-order terms dominated the larger
    // steps).
    let lag_orders = order(&lag);
    assert!(
        lag_orders.iter().all(|p| (0.7..1.4).contains(p)),
        "the loose lag is first order: {lag_orders:?}"
    );
}

const QDOT_CONNECTIONS: &str = r#"
      <ssd:Connection startElement="structure" startConnector="qdot[1]" endElement="aero" endConnector="qdot[1]"/>
      <ssd:Connection startElement="structure" startConnector="qdot[2]" endElement="aero" endConnector="qdot[2]"/>"#;

/// The aero FMU's rates left unconnected keep their start value 0: the run warns listing them;
/// with `qdot_source = "difference"` UvlmAero derives them from q and recovers the result.
#[test]
fn unconnected_rates_are_a_warning_and_the_difference_of_q_replaces_them() {
    let stop = 0.6;
    let run = |replacements: &[(&str, &str)], tag: &str| {
        let (dir, ssd) = example_system(EXAMPLE, replacements);
        let (header, cols, report) = simulate_columns(
            &ssd,
            &dir.path().join(tag),
            options(0.01, stop, Coupling::Strong, Acceleration::IqnIls),
        );
        ((header, cols), report.summary.warnings)
    };
    let (reference, warnings) = run(&[], "reference");
    assert!(warnings.is_empty(), "{warnings:?}");
    let (unconnected, warnings) = run(&[(QDOT_CONNECTIONS, "")], "unconnected");
    assert_eq!(
        warnings,
        ["2 input(s) connected nowhere keep their start values for the whole run: aero.qdot[1] = 0, aero.qdot[2] = 0"]
    );
    let difference = r#"<ssv:Parameter name="qdot_source"><ssv:String value="difference"/></ssv:Parameter>
                  <ssv:Parameter name="wake">"#;
    let (derived, _) = run(
        &[
            (QDOT_CONNECTIONS, ""),
            (r#"<ssv:Parameter name="wake">"#, difference),
        ],
        "derived",
    );
    let alpha = &reference.1[reference
        .0
        .iter()
        .position(|h| h == "structure.q[2]")
        .unwrap()];
    let peak = alpha.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    let (lost, recovered) = (
        alpha_difference(&unconnected, &reference) / peak,
        alpha_difference(&derived, &reference) / peak,
    );
    eprintln!(
        "alpha to {stop} s, relative to its peak {peak:.3e} rad: rates unconnected {lost:.3e}, derived from q {recovered:.3e}"
    );
    assert!(lost > 0.1, "{lost}");
    assert!(recovered < 0.02, "{recovered}");
}

/// Listing the aerodynamics before the structure gives the same run: the initialization
/// re-initializes the aerodynamics once the structure's initial motion is known.
#[test]
fn the_order_of_the_components_does_not_change_the_answer() {
    let (dir, ssd) = example_system(EXAMPLE, &[]);
    let text = std::fs::read_to_string(&ssd).unwrap();
    let structure = text.find(r#"<ssd:Component name="structure""#).unwrap();
    let aero = text.find(r#"<ssd:Component name="aero""#).unwrap();
    let end = text.find("</ssd:Elements>").unwrap();
    let reordered = [
        &text[..structure],
        &text[aero..end],
        &text[structure..aero],
        &text[end..],
    ]
    .concat();
    let aero_first = ssd.with_file_name("aero_first.ssd");
    std::fs::write(&aero_first, reordered).unwrap();
    let o = options(0.01, 1.0, Coupling::Strong, Acceleration::IqnIls);
    let (h1, listed, r1) = simulate_columns(&ssd, &dir.path().join("listed"), o.clone());
    let (h2, swapped, r2) = simulate_columns(&aero_first, &dir.path().join("swapped"), o);
    assert_eq!(h1, h2);
    // Each column's largest difference relative to its peak: the converged coupled solutions
    // differ only within the iteration tolerance (1e-10 of the scale of each interface value).
    let worst = listed
        .iter()
        .zip(&swapped)
        .map(|(a, b)| {
            let peak = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            max_difference(std::slice::from_ref(a), std::slice::from_ref(b))
                / peak.max(f64::MIN_POSITIVE)
        })
        .fold(0.0, f64::max);
    let q2 = h1.iter().position(|h| h == "aero.Q[2]").unwrap();
    eprintln!(
        "structure first vs aero first, {} columns to 1 s: max difference relative to each column's peak {worst:e}; initial aero.Q[2] {} and {} N m",
        h1.len(),
        listed[q2][0],
        swapped[q2][0]
    );
    assert!(
        listed[q2][0].abs() > 0.1,
        "the initial loads see alpha_start"
    );
    assert_eq!(listed[q2][0], swapped[q2][0]);
    assert!(worst <= 1e-9, "{worst}");
    assert!(r1.summary.warnings.is_empty() && r2.summary.warnings.is_empty());
}

/// `aero.CL`, declared as a connector but connected nowhere, is recorded without `--record`;
/// a failing FMU call names the instance and the function once.
#[test]
fn declared_outputs_are_recorded_and_errors_say_each_thing_once() {
    let (dir, ssd) = example_system(EXAMPLE, &[]);
    let o = SimulateOptions {
        record: Vec::new(),
        ..options(0.01, 0.03, Coupling::Strong, Acceleration::IqnIls)
    };
    let (header, cols, _) = simulate_columns(&ssd, &dir.path().join("run"), o.clone());
    let cl = header.iter().position(|h| h == "aero.CL").expect("aero.CL");
    assert!(cols[cl].iter().all(|c| c.abs() > 0.0), "{:?}", cols[cl]);

    let (dir, ssd) = example_system(
        EXAMPLE,
        &[(
            r#"name="U"><ssv:Real value="28"/>"#,
            r#"name="U"><ssv:Real value="-3"/>"#,
        )],
    );
    let o = SimulateOptions {
        out_dir: dir.path().join("bad"),
        ..o
    };
    let e = uvlm_fmu::master::session::simulate(&ssd, &o, &mut |_, _| {})
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("aero: fmi2ExitInitializationMode returned fmi2Error: parameter U = -3 must be positive"),
        "{e}"
    );
    for word in ["aero:", "fmi2ExitInitializationMode", "U = -3"] {
        assert_eq!(e.matches(word).count(), 1, "{word} in {e}");
    }
}
