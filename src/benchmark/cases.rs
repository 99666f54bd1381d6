//! The peer cases of the issue, solved by this project's unsteady vortex lattice.
//!
//! Impulsively started flat rectangular wing, chord 1 m, free stream 10 m/s along +x, static
//! angle 5 deg, mirrored about the root (y = 0), uniform spacing, time step c / (M U) so that a
//! wake ring is the size of a bound ring, wake never truncated. The same definition is handed to
//! the PteraSoftware peer (see [`super::peer`]), whose initial vortex core (0.03 of the mean
//! chord) is used here too.

use std::fmt;
use std::time::Instant;

use anyhow::Context;
use serde::{Deserialize, Serialize};

use crate::vlm::{ShapeBasis, SurfaceSpec, UnsteadySolver, UvlmConfig, WakeModel};

/// Chord of every peer wing (m).
pub const CHORD_M: f64 = 1.0;
/// Free-stream speed (m/s).
pub const FREESTREAM_M_S: f64 = 10.0;
/// Air density (kg/m^3); it cancels in CL.
pub const DENSITY_KG_M3: f64 = 1.225;
/// Static angle of attack (deg).
pub const ALPHA_DEG: f64 = 5.0;
/// Vortex core radius as a fraction of the chord: PteraSoftware's initial core, 0.03 of the
/// standard mean chord (its cores then grow with age; ours stay fixed).
pub const CORE_RADIUS_CHORDS: f64 = 0.03;

/// Wake model of a case, spelled as in the JSON output.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Wake {
    /// Every wake node moves with the local fluid velocity.
    Free,
    /// The wake is convected with the free stream.
    Prescribed,
}

impl fmt::Display for Wake {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Wake::Free => "free",
            Wake::Prescribed => "prescribed",
        })
    }
}

impl From<Wake> for WakeModel {
    fn from(wake: Wake) -> Self {
        match wake {
            Wake::Free => WakeModel::Free,
            Wake::Prescribed => WakeModel::Prescribed,
        }
    }
}

/// One impulsively started flat rectangular wing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeerCase {
    /// Aspect ratio of the whole (mirrored) wing, span / chord.
    pub aspect_ratio: f64,
    /// Chordwise panels M.
    pub chordwise: usize,
    /// Spanwise panels N over the whole span (N / 2 per semispan; must be even).
    pub spanwise: usize,
    /// Time steps solved.
    pub steps: usize,
    /// Wake model.
    pub wake: Wake,
}

/// The four peer cases of the issue: AR 4 with 4 x 16 panels for 200 steps and AR 8 with
/// 8 x 32 panels for 100 steps, each with free and prescribed wake.
pub const PEER_CASES: [PeerCase; 4] = [
    PeerCase::new(4.0, 4, 16, 200, Wake::Free),
    PeerCase::new(4.0, 4, 16, 200, Wake::Prescribed),
    PeerCase::new(8.0, 8, 32, 100, Wake::Free),
    PeerCase::new(8.0, 8, 32, 100, Wake::Prescribed),
];

/// The result of solving one case with this project's solver.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseResult {
    /// Median wall time of the solve (s), construction of the solver included.
    pub wall_s: f64,
    /// Final CL / (2 pi alpha).
    pub cl_ratio: f64,
}

impl PeerCase {
    /// A case; see the field docs.
    pub const fn new(
        aspect_ratio: f64,
        chordwise: usize,
        spanwise: usize,
        steps: usize,
        wake: Wake,
    ) -> Self {
        PeerCase {
            aspect_ratio,
            chordwise,
            spanwise,
            steps,
            wake,
        }
    }

    /// Name shared with the peer, e.g. `"AR 4, 4 x 16"`.
    pub fn name(&self) -> String {
        format!(
            "AR {}, {} x {}",
            self.aspect_ratio, self.chordwise, self.spanwise
        )
    }

    /// Bound panels on the whole (mirrored) wing.
    pub fn panels(&self) -> usize {
        self.chordwise * self.spanwise
    }

    /// The case as the peer script's `--case` argument, `AR,M,N,STEPS,WAKE`.
    pub fn peer_argument(&self) -> String {
        format!(
            "{},{},{},{},{}",
            self.aspect_ratio, self.chordwise, self.spanwise, self.steps, self.wake
        )
    }

    /// Time step c / (M U) (s).
    pub fn time_step_s(&self) -> f64 {
        CHORD_M / (self.chordwise as f64 * FREESTREAM_M_S)
    }

    /// The vortex-lattice description of the case (semispan with the mirror image).
    pub fn config(&self) -> anyhow::Result<UvlmConfig> {
        anyhow::ensure!(
            self.spanwise >= 2 && self.spanwise.is_multiple_of(2),
            "peer case {}: spanwise panels N = {} must be even and positive (the wing is mirrored)",
            self.name(),
            self.spanwise
        );
        let semispan_m = 0.5 * self.aspect_ratio * CHORD_M;
        let surface =
            SurfaceSpec::rectangular(semispan_m, CHORD_M, self.chordwise, self.spanwise / 2);
        let mut config = UvlmConfig::single_wing(surface, FREESTREAM_M_S, DENSITY_KG_M3);
        config.static_angle_rad = ALPHA_DEG.to_radians();
        config.wake = self.wake.into();
        config.max_wake_rows = None;
        config.core_radius_m = CORE_RADIUS_CHORDS * CHORD_M;
        config.validate()?;
        Ok(config)
    }

    /// Solves the case once from the impulsive start; returns the wall time (s) and the final
    /// CL / (2 pi alpha).
    pub fn solve_once(&self) -> anyhow::Result<CaseResult> {
        self.solve_config(&self.config()?).map(|(result, _)| result)
    }

    /// Solves the case once with `config` (the case's own, perhaps with another wake
    /// summation); returns the wall time and final CL / (2 pi alpha), and the final generalized
    /// forces of the rigid pair (N, N m).
    pub fn solve_config(&self, config: &UvlmConfig) -> anyhow::Result<(CaseResult, Vec<f64>)> {
        let dt = self.time_step_s();
        let rest = [0.0; 2];
        let start = Instant::now();
        let mut solver = UnsteadySolver::new(
            config,
            ShapeBasis::RigidPitchPlunge {
                elastic_axis_x_m: 0.0,
            },
        )
        .with_context(|| format!("peer case {}", self.name()))?;
        for step in 0..self.steps {
            solver
                .advance(dt, &rest, &rest)
                .with_context(|| format!("peer case {}, step {step}", self.name()))?;
        }
        let wall_s = start.elapsed().as_secs_f64();
        let loads = solver.loads();
        let result = CaseResult {
            wall_s,
            cl_ratio: loads.cl / (2.0 * std::f64::consts::PI * ALPHA_DEG.to_radians()),
        };
        Ok((result, loads.generalized_forces.clone()))
    }

    /// Solves the case `repeats` times (at least once); returns every wall time (s) and the
    /// final CL / (2 pi alpha) (identical in every repetition).
    pub fn solve_times(&self, repeats: usize) -> anyhow::Result<(Vec<f64>, f64)> {
        let runs = (0..repeats.max(1))
            .map(|_| self.solve_once())
            .collect::<anyhow::Result<Vec<_>>>()?;
        let cl_ratio = runs[0].cl_ratio;
        Ok((runs.iter().map(|r| r.wall_s).collect(), cl_ratio))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn case_names_and_arguments_match_the_peer_script() {
        let case = PEER_CASES[2];
        assert_eq!(case.name(), "AR 8, 8 x 32");
        assert_eq!(case.peer_argument(), "8,8,32,100,free");
        assert_eq!(case.panels(), 256);
        assert_eq!(case.time_step_s(), 0.0125);
    }

    #[test]
    fn config_is_the_mirrored_semispan() {
        let config = PEER_CASES[0].config().expect("valid case");
        assert!(config.symmetry);
        assert_eq!(config.surfaces[0].span_m, 2.0);
        assert_eq!(config.surfaces[0].spanwise_panels, 8);
        assert_eq!(config.surfaces[0].chordwise_panels, 4);
        assert_eq!(config.wake, WakeModel::Free);
        assert_eq!(config.max_wake_rows, None);
        assert!((config.static_angle_rad - 5f64.to_radians()).abs() < 1e-15);
    }

    #[test]
    fn odd_spanwise_count_is_rejected_by_name() {
        let err = PeerCase::new(4.0, 4, 15, 10, Wake::Free)
            .config()
            .expect_err("odd N");
        assert!(err.to_string().contains("N = 15"), "{err}");
    }
}
