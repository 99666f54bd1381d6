//! `uvlm-fmu bench`: the Biot-Savart kernel rate and the peer cases, optionally beside
//! PteraSoftware, with the treecode's measurements and the gust sweep, or (`--linear`) the
//! linear flutter sweeps (see `uvlm_fmu::benchmark`).

use std::path::PathBuf;

use uvlm_fmu::benchmark::{self, peer::PeerCommand, BenchOptions, TreecodeOptions};

/// Options of the subcommand.
#[derive(clap::Args)]
pub struct Args {
    /// Print a JSON list of records instead of a table.
    #[arg(long)]
    json: bool,
    /// Also run the PteraSoftware 5.1.0 peer on the same cases and print speed ratios and
    /// CL differences (our cases are solved before and after the peer, the median over both).
    #[arg(long)]
    peer: bool,
    /// Python interpreter that can import pterasoftware (a venv made from
    /// bench/requirements.txt); default: $UVLM_FMU_PEER_PYTHON, else python3.
    #[arg(long)]
    peer_python: Option<PathBuf>,
    /// The peer script (default: bench/pterasoftware_peer.py of this repository).
    #[arg(long)]
    peer_script: Option<PathBuf>,
    /// Also measure the treecode against the direct sum: accuracy per tolerance and cost growth
    /// on rolled-up wakes, opening parameters on the free peer cases' last wakes, a 400-step
    /// free-wake run, the free peer cases (minutes).
    #[arg(long)]
    treecode: bool,
    /// With --treecode: also time the 2000-step AR 8, 8 x 32 free-wake run.
    #[arg(long, requires = "treecode")]
    long_run: bool,
    /// With --treecode: write the log-log plot of the cost growth to this PNG.
    #[arg(long, requires = "treecode")]
    plot: Option<PathBuf>,
    /// Add the gust-loads sweep of this case file (10 lengths, in parallel against one thread),
    /// e.g. examples/cases/goland.json (minutes).
    #[arg(long)]
    gust_case: Option<PathBuf>,
    /// Instead: the linear flutter analysis (V-g sweeps of the Goland wing on SHARPy's lattice
    /// and of the typical section), each beside one time-marching run of the same lattice.
    #[arg(long, conflicts_with_all = ["peer", "treecode", "gust_case"])]
    linear: bool,
    /// With --linear: skip the time-marching runs (minutes).
    #[arg(long, requires = "linear")]
    no_time_marching: bool,
    /// Repetitions of every measurement (medians are reported).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..))]
    repeats: u64,
}

/// Run the subcommand.
pub fn run(args: &Args) -> anyhow::Result<()> {
    let repeats = usize::try_from(args.repeats)?;
    if args.linear {
        let cases = benchmark::linear::linear_cases(&benchmark::linear::examples_dir())?;
        let records =
            benchmark::linear::run_linear(&cases, repeats, !args.no_time_marching, |line| {
                eprintln!("bench: {line}")
            })?;
        if args.json {
            println!("{}", serde_json::to_string_pretty(&records)?);
        } else {
            print!("{}", benchmark::linear::format_linear_table(&records));
        }
        return Ok(());
    }
    let options = BenchOptions {
        repeats,
        peer: args.peer.then(|| PeerCommand {
            python: args
                .peer_python
                .clone()
                .or_else(|| std::env::var_os("UVLM_FMU_PEER_PYTHON").map(PathBuf::from))
                .unwrap_or_else(|| PathBuf::from("python3")),
            script: args
                .peer_script
                .clone()
                .unwrap_or_else(benchmark::peer::default_script),
            repeats,
        }),
        treecode: args.treecode.then(|| TreecodeOptions {
            long_run: args.long_run,
            plot: args.plot.clone(),
        }),
        gust_case: args.gust_case.clone(),
        ..BenchOptions::default()
    };
    let records = benchmark::run(&options, |line| eprintln!("bench: {line}"))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&records)?);
    } else {
        print!("{}", benchmark::format_table(&records));
    }
    Ok(())
}
