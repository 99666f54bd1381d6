//! Writing `fmu/<Model>.fmu`: the zip every FMI tool opens.
//!
//! Layout of each FMU:
//!
//! - `modelDescription.xml`, generated from the model's [`ModelInfo`];
//! - `binaries/<platform>/<modelIdentifier>.<ext>`, a copy of this crate's cdylib (one binary
//!   serves every model; `fmi2Instantiate` picks the model by GUID);
//! - `resources/` (empty: the models take their inputs through parameters);
//! - `documentation/index.html`: what the model is, its variables, an fmpy example.
//!
//! Zips are written to a temporary file in the output folder and renamed into place, so a reader
//! never sees a half-written FMU.

use crate::fmi::doc_tables::{variable_columns, COLUMNS};
use crate::fmi::export::model_description::model_description;
use crate::fmi::model::{Causality, ModelInfo};
use crate::models::RegisteredModel;
use anyhow::{bail, Context};
use std::io::Write;
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;

/// The FMI platform folder under `binaries/` for this build.
pub const PLATFORM: &str = if cfg!(target_os = "macos") {
    "darwin64"
} else if cfg!(target_os = "windows") {
    "win64"
} else {
    "linux64"
};

/// File name of this crate's cdylib as cargo writes it.
pub const SHARED_LIBRARY_FILE: &str = if cfg!(target_os = "macos") {
    "libuvlm_fmu.dylib"
} else if cfg!(target_os = "windows") {
    "uvlm_fmu.dll"
} else {
    "libuvlm_fmu.so"
};

/// Extension of the binary inside the FMU.
const SHARED_LIBRARY_EXTENSION: &str = if cfg!(target_os = "macos") {
    "dylib"
} else if cfg!(target_os = "windows") {
    "dll"
} else {
    "so"
};

/// The cdylib next to `executable` (cargo puts `uvlm-fmu` and `libuvlm_fmu.so` in the same
/// target folder), or an error telling the user how to build it.
pub fn locate_shared_library(executable: &Path) -> anyhow::Result<PathBuf> {
    let dir = executable
        .parent()
        .with_context(|| format!("executable path {} has no folder", executable.display()))?;
    let library = dir.join(SHARED_LIBRARY_FILE);
    if !library.is_file() {
        bail!(
            "the FMU binary {} does not exist; build it with `cargo build --release` (it is the \
             crate's cdylib, written next to the uvlm-fmu executable)",
            library.display()
        );
    }
    Ok(library)
}

/// Write `<out_dir>/<modelIdentifier>.fmu` for `model`, with `shared_library` as its binary.
pub fn write_fmu(
    model: &RegisteredModel,
    shared_library: &Path,
    out_dir: &Path,
) -> anyhow::Result<PathBuf> {
    let info = (model.info)();
    let xml = model_description(&info).map_err(anyhow::Error::msg)?;
    let documentation = documentation_html(&info);
    let binary = std::fs::read(shared_library)
        .with_context(|| format!("cannot read the FMU binary {}", shared_library.display()))?;
    std::fs::create_dir_all(out_dir)
        .with_context(|| format!("cannot create the output folder {}", out_dir.display()))?;
    let target = out_dir.join(format!("{}.fmu", info.model_identifier));
    let temporary = tempfile::NamedTempFile::new_in(out_dir)
        .with_context(|| format!("cannot create a temporary file in {}", out_dir.display()))?;

    let mut zip = zip::ZipWriter::new(temporary);
    let deflated =
        SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let entries: [(String, &[u8]); 3] = [
        ("modelDescription.xml".into(), xml.as_bytes()),
        (
            format!(
                "binaries/{PLATFORM}/{}.{SHARED_LIBRARY_EXTENSION}",
                info.model_identifier
            ),
            &binary,
        ),
        ("documentation/index.html".into(), documentation.as_bytes()),
    ];
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), deflated)
            .and_then(|()| zip.write_all(bytes).map_err(Into::into))
            .with_context(|| format!("cannot write {name} into {}", target.display()))?;
    }
    zip.add_directory("resources/", deflated)
        .with_context(|| format!("cannot write resources/ into {}", target.display()))?;
    let temporary = zip
        .finish()
        .with_context(|| format!("cannot finish {}", target.display()))?;
    temporary
        .persist(&target)
        .with_context(|| format!("cannot move the FMU into place at {}", target.display()))?;
    Ok(target)
}

/// Write the FMU of every model in `registry` into `out_dir`; returns their paths.
pub fn write_all(
    registry: &[RegisteredModel],
    shared_library: &Path,
    out_dir: &Path,
) -> anyhow::Result<Vec<PathBuf>> {
    registry
        .iter()
        .map(|m| write_fmu(m, shared_library, out_dir))
        .collect()
}

/// Path of the checked-in modelDescription of `info` under `dir` (`modelDescription/`).
pub fn model_description_path(dir: &Path, info: &ModelInfo) -> PathBuf {
    dir.join(format!("{}.xml", info.model_identifier))
}

/// Write `<dir>/<modelIdentifier>.xml` for every model (the checked-in copies under
/// `modelDescription/`, compared with the generator by a test).
pub fn write_model_descriptions(
    registry: &[RegisteredModel],
    dir: &Path,
) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    registry
        .iter()
        .map(|m| {
            let info = (m.info)();
            let path = model_description_path(dir, &info);
            let xml = model_description(&info).map_err(anyhow::Error::msg)?;
            std::fs::write(&path, xml)
                .with_context(|| format!("cannot write {}", path.display()))?;
            Ok(path)
        })
        .collect()
}

fn escape_html(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The FMU's `documentation/index.html`: what it is, a table of its variables, an fmpy example.
pub fn documentation_html(info: &ModelInfo) -> String {
    let rows: String = info
        .variables
        .iter()
        .map(|v| {
            let cells: String = variable_columns(v)
                .iter()
                .enumerate()
                .map(|(i, c)| {
                    let c = escape_html(c);
                    if i == 0 {
                        format!("<td><code>{c}</code></td>")
                    } else {
                        format!("<td>{c}</td>")
                    }
                })
                .collect();
            format!("<tr>{cells}</tr>\n")
        })
        .collect();
    let header: String = COLUMNS.iter().map(|c| format!("<th>{c}</th>")).collect();
    let outputs: Vec<String> = info
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .take(3)
        .map(|v| format!("'{}'", v.name))
        .collect();
    let (start, stop, step) = info.default_experiment;
    let id = info.model_identifier;
    format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head><meta charset="utf-8"><title>{id}</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:2px 6px;text-align:left;vertical-align:top}}</style>
</head>
<body>
<h1>{id}</h1>
<p>{description}</p>
<p>FMI 2.0 Co-Simulation FMU written by uvlm-fmu {version}. GUID <code>{guid}</code>.
Units are SI; axes x downstream, y spanwise (root at y = 0), z up; angles in radians unless a
name ends in <code>_deg</code>. Inputs set before <code>fmi2DoStep(t, h)</code> are held over the step
{interpolation}; outputs refer to the end of the step. The FMU state can be saved, restored and
serialized (<code>canGetAndSetFMUstate</code>, <code>canSerializeFMUstate</code>), which is how a
master iterates a step. Default experiment: {start} s to {stop} s, step {step} s.</p>
<h2>Variables</h2>
<table>
<tr>{header}</tr>
{rows}</table>
<h2>Using it from fmpy</h2>
<pre>
from fmpy import simulate_fmu
result = simulate_fmu('{id}.fmu', stop_time={stop}, output_interval={step},
                      output=[{outputs}])
print(result[-1])
</pre>
</body>
</html>
"#,
        description = escape_html(info.description),
        version = env!("CARGO_PKG_VERSION"),
        guid = escape_html(info.guid),
        interpolation = if info.can_interpolate_inputs {
            "(or extrapolated with derivatives set by <code>fmi2SetRealInputDerivatives</code>)"
        } else {
            "(canInterpolateInputs is false)"
        },
        outputs = outputs.join(", "),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::REGISTRY;

    /// The checked-in `modelDescription/*.xml` must equal the generator's output: the table in
    /// the model's code is the single source of truth, and this test makes drift impossible.
    #[test]
    fn checked_in_model_descriptions_match_the_generator() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription");
        for model in REGISTRY {
            let info = (model.info)();
            let path = model_description_path(&dir, &info);
            let generated = model_description(&info).unwrap();
            let checked_in = std::fs::read_to_string(&path).unwrap_or_default();
            assert!(
                checked_in == generated,
                "{} differs from the generator's output; regenerate it with \
                 `cargo run --release -- package --out fmu --write-model-descriptions modelDescription`",
                path.display()
            );
        }
    }

    #[test]
    fn writes_a_complete_fmu_atomically() {
        let dir = tempfile::tempdir().unwrap();
        let binary = dir.path().join("libfake.so");
        std::fs::write(&binary, b"\x7fELF fake").unwrap();
        let registered = crate::fmi::export::tests::test_model();
        let path = write_fmu(&registered, &binary, &dir.path().join("fmu")).unwrap();
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&path).unwrap()).unwrap();
        let mut names: Vec<_> = zip.file_names().map(str::to_owned).collect();
        names.sort();
        let id = (registered.info)().model_identifier;
        assert_eq!(
            names,
            [
                format!("binaries/{PLATFORM}/{id}.{SHARED_LIBRARY_EXTENSION}"),
                "documentation/index.html".into(),
                "modelDescription.xml".into(),
                "resources/".into(),
            ]
        );
        let mut xml = String::new();
        std::io::Read::read_to_string(&mut zip.by_name("modelDescription.xml").unwrap(), &mut xml)
            .unwrap();
        assert_eq!(xml, model_description(&(registered.info)()).unwrap());
        // Only the finished FMU is left in the folder, no temporary file.
        assert_eq!(
            std::fs::read_dir(dir.path().join("fmu")).unwrap().count(),
            1
        );
    }

    #[test]
    fn missing_shared_library_tells_how_to_build_it() {
        let dir = tempfile::tempdir().unwrap();
        let e = locate_shared_library(&dir.path().join("uvlm-fmu")).unwrap_err();
        assert!(e.to_string().contains("cargo build --release"), "{e}");
    }
}
