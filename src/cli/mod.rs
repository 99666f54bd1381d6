//! One module per subcommand; each has `Args` (clap) and `run`.

pub mod bench;
pub mod default_case;
pub mod flutter;
pub mod gust;
pub mod modes;
pub mod package;
pub mod simulate;
pub mod static_solution;
pub mod validate;

use anyhow::bail;
use uvlm_fmu::analysis::case::AeroelasticCase;

/// Lattice options shared by the commands that run a case file (`flutter`, `static`, `gust`).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct LatticeOverrides {
    /// Chordwise panels (overrides the case).
    #[arg(long)]
    pub chordwise: Option<usize>,
    /// Spanwise panels per semispan (overrides the case).
    #[arg(long)]
    pub spanwise: Option<usize>,
    /// Rows of wake rings kept behind the wing, one shed per time step (overrides the case's
    /// max_wake_rows); `none` keeps every row: an untruncated wake that grows by one row a step,
    /// started (from the steady state) as a near wake closed by one long far row.
    #[arg(long, value_name = "ROWS|none", allow_hyphen_values = true)]
    pub wake_rows: Option<String>,
}

impl LatticeOverrides {
    /// Apply the given options to `case`; an error names a bad `--wake-rows` value.
    pub fn apply(&self, case: &mut AeroelasticCase) -> anyhow::Result<()> {
        case.override_lattice(self.chordwise, self.spanwise, None);
        if let Some(text) = &self.wake_rows {
            case.aero.max_wake_rows = parse_wake_rows(text)?;
        }
        Ok(())
    }
}

/// The value of `--wake-rows`: a positive row count, or `none` (no truncation) as `None`.
fn parse_wake_rows(text: &str) -> anyhow::Result<Option<usize>> {
    let word = text.trim();
    if word.eq_ignore_ascii_case("none") {
        return Ok(None);
    }
    match word.parse::<usize>() {
        Ok(0) => bail!(
            "--wake-rows 0 leaves no wake to carry the Kutta condition; give a positive row \
             count, or `none` for an untruncated wake"
        ),
        Ok(rows) => Ok(Some(rows)),
        Err(_) => bail!(
            "--wake-rows {text:?} is neither a positive whole number of rows nor `none` \
             (untruncated)"
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::parse_wake_rows;

    #[test]
    fn wake_rows_parse_and_bad_ones_are_named() {
        assert_eq!(parse_wake_rows("40").unwrap(), Some(40));
        assert_eq!(parse_wake_rows("none").unwrap(), None);
        assert_eq!(parse_wake_rows("None").unwrap(), None);
        for bad in ["0", "-3", "forty", "", "4.5", "none40"] {
            let e = parse_wake_rows(bad).unwrap_err().to_string();
            assert!(e.starts_with("--wake-rows"), "{bad}: {e}");
            assert!(e.contains(bad), "{bad}: {e}");
        }
    }
}
