//! The `uvlm-fmu` command: a thin layer over the `uvlm_fmu` library.
//!
//! Each subcommand lives in its own module under `cli/` with an `Args` struct and a `run`
//! function. With no subcommand, the built-in default case runs (see `cli::default_case`).

mod cli;

use clap::{Parser, Subcommand};

/// Unsteady vortex-lattice aeroelasticity as FMI 2.0 co-simulation.
#[derive(Parser)]
#[command(name = "uvlm-fmu", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run the validation suite against the published references.
    Validate(cli::validate::Args),
    /// Measure solver speed (kernel rate and the peer cases).
    Bench(cli::bench::Args),
    /// Write the FMUs (UvlmAero, PitchPlunge, ModalWing) into fmu/.
    Package(cli::package::Args),
    /// Compute free-vibration modes of a cantilevered beam and write a mode-set file.
    Modes(cli::modes::Args),
    /// Simulate a coupled system described by an SSP (.ssd) file.
    Simulate(cli::simulate::Args),
    /// Static aeroelastic solution (or divergence) of an elastic wing.
    Static(cli::static_solution::Args),
    /// Flutter boundary by time-marching sweeps and bisection.
    Flutter(cli::flutter::Args),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        None => cli::default_case::run(),
        Some(Command::Validate(a)) => cli::validate::run(&a),
        Some(Command::Bench(a)) => cli::bench::run(&a),
        Some(Command::Package(a)) => cli::package::run(&a),
        Some(Command::Modes(a)) => cli::modes::run(&a),
        Some(Command::Simulate(a)) => cli::simulate::run(&a),
        Some(Command::Static(a)) => cli::static_solution::run(&a),
        Some(Command::Flutter(a)) => cli::flutter::run(&a),
    };
    if let Err(e) = result {
        // One readable line: the chain of causes, each said once, no backtrace.
        eprintln!(
            "uvlm-fmu: error: {}",
            uvlm_fmu::error_line::error_line(e.as_ref())
        );
        std::process::exit(1);
    }
}
