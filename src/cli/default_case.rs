//! The built-in default case run by `cargo run --release` with no arguments: the rigid wing
//! (UvlmAero + PitchPlunge) above its flutter speed, strongly coupled (see
//! `uvlm_fmu::master::default_case`).

use std::io::Write;
use std::path::Path;
use uvlm_fmu::master::default_case;

/// Where the default case writes everything, relative to the working directory.
const OUT_DIR: &str = "out/rigid_wing_flutter";

/// Run the default case, to `stop` (s) when given instead of the system's stop time.
pub fn run(stop: Option<f64>) -> anyhow::Result<()> {
    let out = Path::new(OUT_DIR);
    let (ssd, mut options) = default_case::prepare(out)?;
    options.stop_time = stop;
    let mut stdout = std::io::stdout();
    let _ = writeln!(
        stdout,
        "Rigid wing on an elastic support above its flutter speed: {} (FMUs in {})",
        ssd.display(),
        out.join("fmu").display()
    );
    let report = super::simulate::simulate_with_progress(&ssd, &options)?;
    let _ = writeln!(stdout, "{}", report.describe());
    Ok(())
}
