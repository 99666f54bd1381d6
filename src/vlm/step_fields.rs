//! The treecode fields of one step's lattice, built once and shared by the step's three
//! Biot-Savart sums of a large free wake: the wake's normal wash at the control points (before
//! the solve), the older wake's velocity at the bound legs (the loads) and, at the next step,
//! the velocity at every wake node (the convection).
//!
//! Each sum takes a different part of the lattice, so the lattice is held in four fields, each
//! with its own source tree: the wakes' newest ring rows, the older rows with every wake's
//! mirror image, the bound rings, and their mirror images. The wake fields are built when the
//! wake is shed, with the tree of the wake nodes on the other thread; the bound fields after the
//! solve, when their circulations are known. The same functions rebuild them, with the same
//! bits, when a solver restored from a serialized state has none.

use rayon::join;

use super::config::UvlmConfig;
use super::kernel::VortexGrid;
use super::loads::NEAR_WAKE_RINGS;
use super::solver::mirror_images;
use super::treecode::{SourceField, Targets, TreeParameters};
use super::wake::WakeSheet;

/// The wake's fields, built when the wake is shed: what the control points sum before the solve.
pub(super) struct WakeFields {
    /// Each wake's [`NEAR_WAKE_RINGS`] newest ring rows.
    newest: SourceField,
    /// Each wake's older ring rows, then the mirror images of every wake (when symmetric).
    older_and_images: SourceField,
    /// Every wake node (m), in the order of the wakes: the next convection's targets.
    wake_nodes: Targets,
}

impl WakeFields {
    /// The fields of `wakes` with `parameters`, mirrored as `config` asks.
    pub(super) fn new(
        config: &UvlmConfig,
        wakes: &[WakeSheet],
        parameters: TreeParameters,
    ) -> Self {
        let mut newest = Vec::with_capacity(wakes.len());
        let mut older = Vec::with_capacity(wakes.len());
        for wake in wakes {
            let (near, far) = wake.near_and_far_grids(NEAR_WAKE_RINGS);
            newest.push(near);
            older.extend(far);
        }
        let mut images = mirror_images(config, &newest);
        images.extend(mirror_images(config, &older));
        older.extend(images);
        let nodes: Vec<[f64; 3]> = wakes.iter().flat_map(|w| w.nodes.iter().copied()).collect();
        let (older_and_images, (newest, wake_nodes)) = join(
            || SourceField::new(older, parameters),
            || {
                let newest = SourceField::new(newest, parameters);
                (newest, Targets::new(&nodes))
            },
        );
        WakeFields {
            newest,
            older_and_images,
            wake_nodes,
        }
    }

    /// The whole wake, mirror images included (the control points' sum).
    pub(super) fn wake(&self) -> [&SourceField; 2] {
        [&self.newest, &self.older_and_images]
    }

    /// These fields with those of the bound rings `bound` (m, m^2/s, one grid per surface),
    /// mirrored as `config` asks.
    pub(super) fn with_bound(self, config: &UvlmConfig, bound: Vec<VortexGrid>) -> StepFields {
        let parameters = self.newest.parameters();
        let images = mirror_images(config, &bound);
        StepFields {
            wake: self,
            bound: SourceField::new(bound, parameters),
            bound_images: SourceField::new(images, parameters),
        }
    }
}

/// The fields of the whole lattice at the end of a step.
pub(super) struct StepFields {
    wake: WakeFields,
    /// The bound rings of every surface.
    bound: SourceField,
    /// Their mirror images (none when not symmetric).
    bound_images: SourceField,
}

impl StepFields {
    /// What the bound legs sum in the precision of the wake ([`super::loads::leg_relative_velocity`]'s
    /// far part): the older wake rows and every mirror image.
    pub(super) fn legs_far(&self) -> [&SourceField; 2] {
        [&self.wake.older_and_images, &self.bound_images]
    }

    /// The whole lattice (the convection's sum).
    pub(super) fn all(&self) -> [&SourceField; 4] {
        [
            &self.bound,
            &self.wake.newest,
            &self.wake.older_and_images,
            &self.bound_images,
        ]
    }

    /// Every wake node, the convection's targets.
    pub(super) fn wake_nodes(&self) -> &Targets {
        &self.wake.wake_nodes
    }
}

impl std::fmt::Debug for StepFields {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StepFields")
            .field("fields", &self.all())
            .field("wake_nodes", &self.wake.wake_nodes)
            .finish()
    }
}

/// The fields of a solver's current lattice, when its next convection sums them by the treecode.
/// They derive from the state and are rebuilt with the same bits when absent, so they are not
/// part of it: a serialized state leaves them out (`serde(skip)`), and equality ignores them.
#[derive(Clone, Default)]
pub(super) struct CachedFields(pub(super) Option<std::sync::Arc<StepFields>>);

impl PartialEq for CachedFields {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for CachedFields {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.0 {
            Some(fields) => fields.fmt(f),
            None => f.write_str("none"),
        }
    }
}
