//! The mode-set file: the single description of a modal structure (DESIGN.md, coupling contract).
//!
//! Written by `uvlm-fmu modes`; UvlmAero reads its shapes, ModalWing its matrices. A deflection of
//! the wing is `w(y) = sum_i q_i heave_i(y)` (m, up) and `theta(y) = sum_i q_i twist_i(y)` (rad,
//! nose up, a rotation about the elastic axis), with the q_i the generalized coordinates.
//! Between stations the shapes are interpolated linearly.

use serde::{Deserialize, Serialize};
use std::path::Path;

/// The format version this release writes and reads.
pub const MODE_SET_FORMAT_VERSION: u32 = 1;

/// One free-vibration mode sampled at the stations of its [`ModeSet`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mode {
    /// Human name, e.g. `"bending 1"`, `"torsion 1"`.
    pub name: String,
    /// Natural frequency in vacuo (rad/s).
    pub omega_rad_s: f64,
    /// Heave of the elastic axis per unit q at each station (m, z up).
    pub heave: Vec<f64>,
    /// Twist about the elastic axis per unit q at each station (rad, nose up).
    pub twist: Vec<f64>,
}

/// A modal structure: shapes at spanwise stations and generalized matrices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeSet {
    /// Format version, [`MODE_SET_FORMAT_VERSION`].
    pub version: u32,
    /// Spanwise stations y (m), strictly increasing, from the root (y = 0) to the tip.
    pub stations_m: Vec<f64>,
    /// Chordwise position x of the elastic axis at each station (m, body frame, x downstream).
    pub elastic_axis_x_m: Vec<f64>,
    /// The modes, in the order of the generalized coordinates q_1, q_2, ...
    pub modes: Vec<Mode>,
    /// Generalized mass matrix, row-major, n x n (kg or kg m^2 per unit q^2).
    pub mass: Vec<Vec<f64>>,
    /// Generalized stiffness matrix, row-major, n x n.
    pub stiffness: Vec<Vec<f64>>,
    /// Generalized damping matrix, row-major, n x n (zero when none is given).
    pub damping: Vec<Vec<f64>>,
    /// Generalized gravity load S_i (eq. 9), the virtual work of the weight on mode i.
    pub gravity_load: Vec<f64>,
}

/// What is wrong with a mode-set file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModeSetError {
    /// The file could not be read.
    #[error("cannot read mode-set file {path}: {reason}")]
    Read {
        /// Path as given.
        path: String,
        /// The operating system's reason.
        reason: String,
    },
    /// The file is not valid JSON of the expected shape.
    #[error("mode-set file {path} is malformed: {reason}")]
    Malformed {
        /// Path as given.
        path: String,
        /// The parser's reason, with line and column.
        reason: String,
    },
    /// The content is inconsistent (sizes, ordering, non-finite numbers).
    #[error("mode-set file is inconsistent: {0}")]
    Inconsistent(String),
}

/// Largest mode-set file read (bytes): far more than any real mode set, far less than memory.
pub const MAX_MODE_SET_BYTES: u64 = 64 << 20;

/// The text of `path`, which must be a regular file (not a FIFO or a device, which could block
/// or never end) of at most `limit` bytes; the error is the reason.
pub fn read_regular_file(path: &Path, limit: u64) -> Result<String, String> {
    use std::io::Read;
    use std::os::unix::fs::OpenOptionsExt;
    // Non-blocking, so that opening a FIFO does not wait for a writer; checked after opening,
    // so that the file read is the one checked.
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(|e| e.to_string())?;
    let meta = file.metadata().map_err(|e| e.to_string())?;
    if !meta.is_file() {
        return Err(format!(
            "not a regular file (a {})",
            if meta.is_dir() {
                "directory"
            } else {
                "FIFO, socket or device"
            }
        ));
    }
    if meta.len() > limit {
        return Err(format!(
            "{} bytes, more than the limit of {limit} bytes",
            meta.len()
        ));
    }
    let mut text = String::new();
    file.take(limit + 1)
        .read_to_string(&mut text)
        .map_err(|e| e.to_string())?;
    if text.len() as u64 > limit {
        return Err(format!("more than the limit of {limit} bytes"));
    }
    Ok(text)
}

impl ModeSet {
    /// Number of modes (generalized coordinates).
    pub fn len(&self) -> usize {
        self.modes.len()
    }

    /// Whether the set has no modes.
    pub fn is_empty(&self) -> bool {
        self.modes.is_empty()
    }

    /// Read and validate a mode-set file.
    pub fn load(path: &Path) -> Result<ModeSet, ModeSetError> {
        let shown = crate::fmi::model::abbreviate(&path.display().to_string(), 200).into_owned();
        let text =
            read_regular_file(path, MAX_MODE_SET_BYTES).map_err(|reason| ModeSetError::Read {
                path: shown.clone(),
                reason,
            })?;
        let set: ModeSet = serde_json::from_str(&text).map_err(|e| ModeSetError::Malformed {
            path: shown,
            reason: e.to_string(),
        })?;
        set.validate()?;
        Ok(set)
    }

    /// Write the set as pretty JSON, atomically (a temporary file renamed into place).
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(std::io::Error::other)?;
        let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
        let mut tmp = tempfile::NamedTempFile::new_in(dir.unwrap_or(Path::new(".")))?;
        std::io::Write::write_all(&mut tmp, text.as_bytes())?;
        tmp.persist(path).map_err(|e| e.error)?;
        Ok(())
    }

    /// Check sizes, ordering and finiteness; the error names the first problem found.
    pub fn validate(&self) -> Result<(), ModeSetError> {
        let bad = |m: String| Err(ModeSetError::Inconsistent(m));
        if self.version != MODE_SET_FORMAT_VERSION {
            return bad(format!(
                "version {} is not supported (this release reads version {MODE_SET_FORMAT_VERSION})",
                self.version
            ));
        }
        let ns = self.stations_m.len();
        if ns < 2 {
            return bad(format!("needs at least 2 stations, has {ns}"));
        }
        if self.stations_m.windows(2).any(|w| w[1] <= w[0]) {
            return bad("stations_m must be strictly increasing".into());
        }
        if self.elastic_axis_x_m.len() != ns {
            return bad(format!(
                "elastic_axis_x_m has {} values for {ns} stations",
                self.elastic_axis_x_m.len()
            ));
        }
        let n = self.modes.len();
        if n == 0 {
            return bad("has no modes".into());
        }
        for (i, mode) in self.modes.iter().enumerate() {
            if mode.heave.len() != ns || mode.twist.len() != ns {
                return bad(format!(
                    "mode {} ({}) has {} heave and {} twist values for {ns} stations",
                    i + 1,
                    mode.name,
                    mode.heave.len(),
                    mode.twist.len()
                ));
            }
        }
        for (name, matrix) in [
            ("mass", &self.mass),
            ("stiffness", &self.stiffness),
            ("damping", &self.damping),
        ] {
            if matrix.len() != n || matrix.iter().any(|row| row.len() != n) {
                return bad(format!("{name} matrix is not {n} x {n}"));
            }
        }
        if self.gravity_load.len() != n {
            return bad(format!(
                "gravity_load has {} values for {n} modes",
                self.gravity_load.len()
            ));
        }
        let all_numbers = self
            .stations_m
            .iter()
            .chain(&self.elastic_axis_x_m)
            .chain(
                self.modes
                    .iter()
                    .flat_map(|m| m.heave.iter().chain(&m.twist)),
            )
            .chain(self.mass.iter().flatten())
            .chain(self.stiffness.iter().flatten())
            .chain(self.damping.iter().flatten())
            .chain(&self.gravity_load);
        if let Some(x) = all_numbers.into_iter().find(|x| !x.is_finite()) {
            return bad(format!("contains a non-finite number ({x})"));
        }
        Ok(())
    }

    /// Heave (m) and twist (rad) of mode `i` at spanwise position `y` (m), interpolated linearly
    /// and held constant beyond the first and last stations.
    pub fn shape_at(&self, i: usize, y: f64) -> (f64, f64) {
        let s = &self.stations_m;
        let mode = &self.modes[i];
        let k = s.partition_point(|&sy| sy <= y).clamp(1, s.len() - 1);
        let t = ((y - s[k - 1]) / (s[k] - s[k - 1])).clamp(0.0, 1.0);
        let lerp = |v: &[f64]| v[k - 1] + t * (v[k] - v[k - 1]);
        (lerp(&mode.heave), lerp(&mode.twist))
    }

    /// Elastic-axis x (m) at spanwise position `y` (m), interpolated like [`ModeSet::shape_at`].
    pub fn elastic_axis_at(&self, y: f64) -> f64 {
        let s = &self.stations_m;
        let k = s.partition_point(|&sy| sy <= y).clamp(1, s.len() - 1);
        let t = ((y - s[k - 1]) / (s[k] - s[k - 1])).clamp(0.0, 1.0);
        let v = &self.elastic_axis_x_m;
        v[k - 1] + t * (v[k] - v[k - 1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_station_set() -> ModeSet {
        ModeSet {
            version: MODE_SET_FORMAT_VERSION,
            stations_m: vec![0.0, 2.0],
            elastic_axis_x_m: vec![0.5, 0.25],
            modes: vec![Mode {
                name: "bending 1".into(),
                omega_rad_s: 10.0,
                heave: vec![0.0, 1.0],
                twist: vec![0.0, 0.1],
            }],
            mass: vec![vec![1.0]],
            stiffness: vec![vec![100.0]],
            damping: vec![vec![0.0]],
            gravity_load: vec![-9.81],
        }
    }

    #[test]
    fn interpolates_between_and_holds_beyond_stations() {
        let set = two_station_set();
        assert_eq!(set.shape_at(0, 1.0), (0.5, 0.05));
        assert_eq!(set.shape_at(0, 3.0), (1.0, 0.1));
        assert_eq!(set.elastic_axis_at(1.0), 0.375);
    }

    #[test]
    fn rejects_inconsistent_sizes_naming_the_field() {
        let mut set = two_station_set();
        set.gravity_load.push(0.0);
        let e = set.validate().unwrap_err().to_string();
        assert!(e.contains("gravity_load"), "{e}");
        let mut set = two_station_set();
        set.modes[0].twist.pop();
        assert!(set.validate().unwrap_err().to_string().contains("twist"));
    }

    #[test]
    fn round_trips_through_a_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("modes.json");
        let set = two_station_set();
        set.save(&path).unwrap();
        assert_eq!(ModeSet::load(&path).unwrap(), set);
    }
}
