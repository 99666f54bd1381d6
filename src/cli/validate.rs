//! `uvlm-fmu validate`: the vortex-lattice validation suite against the classical references.

use uvlm_fmu::vlm::validation::{convergence_study, run_suite, Fidelity, Metric, ValidationRow};

/// Options of the subcommand.
#[derive(clap::Args)]
pub struct Args {
    /// Print a JSON list of objects (case, reference, computed, error, tolerance, metric, pass, note).
    #[arg(long)]
    json: bool,
    /// Use the refined grids instead of the test-suite grids.
    #[arg(long)]
    refined: bool,
    /// Also print the grid and time-step convergence study of every case.
    #[arg(long)]
    convergence: bool,
}

/// Run the suite, print it, and fail when any case fails.
pub fn run(args: &Args) -> anyhow::Result<()> {
    let fidelity = if args.refined {
        Fidelity::Refined
    } else {
        Fidelity::Standard
    };
    let rows = run_suite(fidelity)?;
    let study = if args.convergence {
        Some(convergence_study()?)
    } else {
        None
    };
    if args.json {
        match &study {
            Some(s) => println!(
                "{}",
                serde_json::to_string_pretty(
                    &serde_json::json!({ "cases": rows, "convergence": s })
                )?
            ),
            None => println!("{}", serde_json::to_string_pretty(&rows)?),
        }
    } else {
        print_table(&rows);
        if let Some(s) = &study {
            println!(
                "\n{:<40} {:>8} {:>6} {:>12} {:>10} {:>6}",
                "convergence case", "grid", "dt", "value", "error", "order"
            );
            for r in s {
                let order = r.order.map_or(String::new(), |p| format!("{p:.2}"));
                println!(
                    "{:<40} {:>8} {:>6} {:>12.5} {:>+10.4} {order:>6}",
                    r.case, r.grid, r.dt, r.value, r.error
                );
            }
        }
    }
    let failed = rows.iter().filter(|r| !r.pass).count();
    if failed > 0 {
        anyhow::bail!("{failed} of {} validation cases failed", rows.len());
    }
    Ok(())
}

fn print_table(rows: &[ValidationRow]) {
    println!(
        "{:<96} {:>11} {:>11} {:>11} {:>9}  result",
        "case", "reference", "computed", "error", "tolerance"
    );
    for r in rows {
        let (error, tolerance) = match r.metric {
            Metric::Relative => (
                format!("{:+.3} %", 100.0 * r.error),
                format!("{} %", 100.0 * r.tolerance),
            ),
            Metric::Absolute => (format!("{:+.3}", r.error), format!("{:.3}", r.tolerance)),
            Metric::AtLeast => (format!("{:+.3}", r.error), ">= ref".to_string()),
        };
        let result = if r.pass { "pass" } else { "FAIL" };
        println!(
            "{:<96} {:>11.5} {:>11.5} {:>11} {:>9}  {result}",
            r.case, r.reference, r.computed, error, tolerance
        );
    }
}
