//! The `uvlm-fmu` command: a thin layer over the `uvlm_fmu` library.
//!
//! Each subcommand lives in its own module under `cli/` with an `Args` struct and a `run`
//! function. With no subcommand, the built-in default case runs (see `cli::default_case`).

mod cli;

use clap::{Parser, Subcommand};

/// Unsteady vortex-lattice aeroelasticity as FMI 2.0 co-simulation (guide: README.md and docs/).
///
/// With no subcommand, runs the default case: the rigid wing on an elastic support above its
/// flutter speed, UvlmAero.fmu and PitchPlunge.fmu strongly coupled (README.md). Each
/// subcommand's help names the page of docs/ that explains it.
#[derive(Parser)]
#[command(
    name = "uvlm-fmu",
    version,
    about,
    long_about,
    args_conflicts_with_subcommands = true
)]
struct Cli {
    /// Without a subcommand: stop time of the default case (s) [default: 4].
    #[arg(long, value_name = "T")]
    stop: Option<f64>,
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run the validation suite against the published references (docs/validation.md).
    Validate(cli::validate::Args),
    /// Measure solver speed: kernel rate and the peer cases (docs/performance.md).
    Bench(cli::bench::Args),
    /// Write the FMUs UvlmAero, PitchPlunge, ModalWing into fmu/ (docs/fmus.md).
    Package(cli::package::Args),
    /// Free-vibration modes of a cantilevered beam, written as a mode-set file (docs/fmus.md).
    Modes(cli::modes::Args),
    /// Simulate FMUs coupled in an SSP (.ssd) system with the strong-coupling master (docs/coupling.md).
    Simulate(cli::simulate::Args),
    /// Static aeroelastic solution (or divergence) of an elastic wing (docs/analyses.md).
    Static(cli::static_solution::Args),
    /// Flutter boundary by time-marching sweeps and bisection (docs/analyses.md).
    Flutter(cli::flutter::Args),
    /// Peak root loads against the 1-cosine gust length, one coupled run per length (docs/gusts.md).
    Gust(cli::gust::Args),
}

/// Let a closed stdout end the process quietly, as it ends any Unix filter: the Rust runtime
/// ignores SIGPIPE, so without this `uvlm-fmu flutter --json | head -c 100` would make the next
/// `println!` panic with "Broken pipe". With the default action the process stops at that write
/// (exit by SIGPIPE, status 141 in a shell), with nothing on stderr.
fn stop_quietly_on_closed_stdout() {
    #[cfg(unix)]
    // SAFETY: called first thing in main, before any thread starts; SIG_DFL is a valid action
    // for SIGPIPE, and the previous action returned is not needed.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() {
    stop_quietly_on_closed_stdout();
    let cli = Cli::parse();
    let result = match cli.command {
        None => cli::default_case::run(cli.stop),
        Some(Command::Validate(a)) => cli::validate::run(&a),
        Some(Command::Bench(a)) => cli::bench::run(&a),
        Some(Command::Package(a)) => cli::package::run(&a),
        Some(Command::Modes(a)) => cli::modes::run(&a),
        Some(Command::Simulate(a)) => cli::simulate::run(&a),
        Some(Command::Static(a)) => cli::static_solution::run(&a),
        Some(Command::Flutter(a)) => cli::flutter::run(&a),
        Some(Command::Gust(a)) => cli::gust::run(&a),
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
