//! `uvlm-fmu package`: write `fmu/<Model>.fmu` for every registered model (and, on request, the
//! generated modelDescription/*.xml and the variable tables of docs/fmus.md).

use std::path::PathBuf;
use uvlm_fmu::fmi::{doc_tables, package};
use uvlm_fmu::models::REGISTRY;

/// Options of the subcommand.
#[derive(clap::Args)]
pub struct Args {
    /// Folder to write the FMUs into.
    #[arg(long, default_value = "fmu")]
    pub out: PathBuf,
    /// Also write each modelDescription.xml into this folder (the checked-in copies under
    /// `modelDescription/`, which a test compares with the generator).
    #[arg(long)]
    pub write_model_descriptions: Option<PathBuf>,
    /// Also regenerate the variable tables of this markdown page in place (docs/fmus.md, which a
    /// test compares with the generator).
    #[arg(long, value_name = "PAGE")]
    pub write_variable_tables: Option<PathBuf>,
}

/// Run the subcommand.
pub fn run(args: &Args) -> anyhow::Result<()> {
    let executable = std::env::current_exe()?;
    let library = package::locate_shared_library(&executable)?;
    for path in package::write_all(REGISTRY, &library, &args.out)? {
        println!("wrote {}", path.display());
    }
    if let Some(dir) = &args.write_model_descriptions {
        for path in package::write_model_descriptions(REGISTRY, dir)? {
            println!("wrote {}", path.display());
        }
    }
    if let Some(page) = &args.write_variable_tables {
        doc_tables::write_variable_tables(REGISTRY, page)?;
        println!("wrote {}", page.display());
    }
    Ok(())
}
