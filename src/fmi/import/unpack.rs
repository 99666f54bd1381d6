//! Unpacking an FMU archive safely: every entry inside the folder, no symbolic links, the total
//! extracted size limited; the folder under one parent that each run cleans of the folders of
//! runs that ended without removing theirs (aborted or killed).

use std::io::Read;
use std::path::{Path, PathBuf};

/// Default limit of the bytes an FMU may extract to (4 GiB); overridden by the environment
/// variable [`MAX_EXTRACT_ENV`].
pub const DEFAULT_MAX_EXTRACTED_BYTES: u64 = 4 << 30;
/// Environment variable overriding [`DEFAULT_MAX_EXTRACTED_BYTES`] (bytes).
pub const MAX_EXTRACT_ENV: &str = "UVLM_FMU_MAX_EXTRACT_BYTES";

/// The extraction limit in effect: [`MAX_EXTRACT_ENV`] if set to a number, else the default.
pub fn max_extracted_bytes() -> Result<u64, String> {
    match std::env::var(MAX_EXTRACT_ENV) {
        Ok(v) => v
            .trim()
            .parse()
            .map_err(|_| format!("{MAX_EXTRACT_ENV}=\"{v}\" is not a number of bytes")),
        Err(_) => Ok(DEFAULT_MAX_EXTRACTED_BYTES),
    }
}

/// The parent of every unpacked FMU of this user.
fn parent() -> PathBuf {
    // SAFETY: getuid has no preconditions.
    let uid = unsafe { libc::getuid() };
    std::env::temp_dir().join(format!("uvlm-fmu-import-{uid}"))
}

/// Whether process `pid` is alive.
fn alive(pid: i32) -> bool {
    // SAFETY: signal 0 only checks that the process exists.
    unsafe { libc::kill(pid, 0) == 0 || *libc::__errno_location() == libc::EPERM }
}

/// Remove the folders left by processes that no longer run (names start with "<pid>-").
fn clean_stale(parent: &Path) {
    let Ok(entries) = std::fs::read_dir(parent) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let pid = name
            .to_str()
            .and_then(|n| n.split('-').next())
            .and_then(|p| p.parse::<i32>().ok());
        if pid.is_some_and(|p| p > 0 && !alive(p)) {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}

/// A new folder for this process's FMU, after cleaning the stale ones.
pub fn new_folder() -> std::io::Result<tempfile::TempDir> {
    let parent = parent();
    std::fs::create_dir_all(&parent)?;
    clean_stale(&parent);
    tempfile::Builder::new()
        .prefix(&format!("{}-", std::process::id()))
        .tempdir_in(parent)
}

/// Extract every entry of `archive` into `into`, writing at most `limit` bytes in all; the
/// error names the entry at fault.
pub fn extract<R: Read + std::io::Seek>(
    archive: &mut zip::ZipArchive<R>,
    into: &Path,
    limit: u64,
) -> Result<(), String> {
    let mut written = 0u64;
    for i in 0..archive.len() {
        let mut entry = archive.by_index(i).map_err(|e| e.to_string())?;
        let name = crate::fmi::model::abbreviate(entry.name(), 200).into_owned();
        let relative = entry
            .enclosed_name()
            .ok_or_else(|| format!("entry \"{name}\" points outside the FMU"))?;
        if entry.is_symlink() {
            return Err(format!(
                "entry \"{name}\" is a symbolic link; an FMU must hold its files"
            ));
        }
        let target = into.join(relative);
        if entry.is_dir() {
            std::fs::create_dir_all(&target).map_err(|e| format!("{name}: {e}"))?;
            continue;
        }
        if let Some(dir) = target.parent() {
            std::fs::create_dir_all(dir).map_err(|e| format!("{name}: {e}"))?;
        }
        let mut file = std::fs::File::create(&target).map_err(|e| format!("{name}: {e}"))?;
        // Count what is really written, not what the header claims.
        let room = limit - written;
        let copied = std::io::copy(&mut (&mut entry).take(room + 1), &mut file)
            .map_err(|e| format!("{name}: {e}"))?;
        if copied > room {
            return Err(format!(
                "entry \"{name}\" takes the extracted size beyond the limit of {limit} bytes (set {MAX_EXTRACT_ENV} to raise it)"
            ));
        }
        written += copied;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn archive(entries: &[(&str, &[u8])], symlink: Option<(&str, &str)>) -> Vec<u8> {
        let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated);
        for (name, bytes) in entries {
            zip.start_file(*name, options).unwrap();
            zip.write_all(bytes).unwrap();
        }
        if let Some((name, target)) = symlink {
            zip.add_symlink(name, target, options).unwrap();
        }
        zip.finish().unwrap().into_inner()
    }

    fn extract_bytes(bytes: Vec<u8>, limit: u64) -> (tempfile::TempDir, Result<(), String>) {
        let dir = tempfile::tempdir().unwrap();
        let mut zip = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
        let outcome = extract(&mut zip, dir.path(), limit);
        (dir, outcome)
    }

    #[test]
    fn a_zip_bomb_is_refused_at_the_limit() {
        let bomb = vec![0u8; 8 << 20];
        let (dir, outcome) =
            extract_bytes(archive(&[("a.txt", b"ok"), ("big", &bomb)], None), 1 << 20);
        let e = outcome.unwrap_err();
        assert!(
            e.contains("entry \"big\" takes the extracted size beyond the limit of 1048576 bytes"),
            "{e}"
        );
        let written = std::fs::metadata(dir.path().join("big")).unwrap().len();
        assert!(written <= (1 << 20) + 1, "{written} bytes written");
        let (_, outcome) = extract_bytes(archive(&[("big", &bomb)], None), 8 << 20);
        outcome.unwrap();
    }

    #[test]
    fn symbolic_links_and_escaping_paths_are_refused() {
        let (_, outcome) = extract_bytes(
            archive(&[], Some(("binaries/linux64/X.so", "/usr/lib/libc.so.6"))),
            1 << 20,
        );
        assert!(outcome.unwrap_err().contains("is a symbolic link"));
        let (_, outcome) = extract_bytes(archive(&[("../escape.txt", b"x")], None), 1 << 20);
        assert!(outcome.unwrap_err().contains("points outside the FMU"));
    }

    #[test]
    fn folders_of_dead_processes_are_cleaned() {
        let parent = tempfile::tempdir().unwrap();
        // No process has this pid (above the kernel's maximum of 2^22).
        let stale = parent.path().join("4999999-abc");
        let live = parent.path().join(format!("{}-def", std::process::id()));
        for d in [&stale, &live] {
            std::fs::create_dir_all(d.join("binaries")).unwrap();
        }
        clean_stale(parent.path());
        assert!(!stale.exists());
        assert!(live.exists());
    }
}
