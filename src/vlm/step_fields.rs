//! The treecode fields of one step's lattice, built once and shared by the step's three
//! Biot-Savart sums of a large free wake: the wake's normal wash at the control points (before
//! the solve), the older wake's velocity at the bound legs (the loads) and, at the next step,
//! the velocity at every wake node (the convection).
//!
//! Each sum takes a different part of the lattice, so the lattice is held in up to six fields,
//! each with its own source tree: the wakes' newest ring rows, their older rows, the bound
//! rings, and (for a symmetric configuration) the mirror images of the three, reflected from
//! them rather than built again. The wake fields are built when the
//! wake is shed, with the tree of the wake nodes on the other thread; the bound fields after the
//! solve, when their circulations are known. The same functions rebuild them, with the same
//! bits, when a solver restored from a serialized state has none.

use rayon::join;

use super::config::UvlmConfig;
use super::kernel::VortexGrid;
use super::loads::NEAR_WAKE_RINGS;
use super::treecode::{SourceField, Targets, TreeParameters};
use super::wake::WakeSheet;

/// The wake's fields, built when the wake is shed: what the control points sum before the solve.
pub(super) struct WakeFields {
    /// Each wake's [`NEAR_WAKE_RINGS`] newest ring rows.
    newest: SourceField,
    /// Each wake's older ring rows.
    older: SourceField,
    /// The mirror images of `newest` and `older`, when the configuration is symmetric.
    images: Option<[SourceField; 2]>,
    /// Every wake node (m), in the order of the wakes: the next convection's targets.
    wake_nodes: Targets,
}

impl WakeFields {
    /// The fields of `wakes` with `parameters`, mirrored as `config` asks. The images are
    /// reflected from the fields of the wakes, not built again.
    pub(super) fn new(
        config: &UvlmConfig,
        wakes: &[WakeSheet],
        parameters: TreeParameters,
    ) -> Self {
        let mut newest = Vec::with_capacity(wakes.len());
        let mut older = Vec::with_capacity(wakes.len());
        for wake in wakes {
            newest.push(wake.near_grid(NEAR_WAKE_RINGS));
            older.extend(wake.far_grid(NEAR_WAKE_RINGS));
        }
        let nodes: Vec<[f64; 3]> = wakes.iter().flat_map(|w| w.nodes.iter().copied()).collect();
        let with_image = |grids| {
            let field = SourceField::new(grids, parameters);
            let image = config.symmetry.then(|| field.mirror_image());
            (field, image)
        };
        let ((older, older_image), ((newest, newest_image), wake_nodes)) = join(
            || with_image(older),
            || (with_image(newest), Targets::new(&nodes)),
        );
        WakeFields {
            newest,
            older,
            images: newest_image.zip(older_image).map(|(n, o)| [n, o]),
            wake_nodes,
        }
    }

    /// The mirror images, none when the configuration is not symmetric.
    fn images(&self) -> impl Iterator<Item = &SourceField> {
        self.images.iter().flatten()
    }

    /// The whole wake, mirror images included (the control points' sum).
    pub(super) fn wake(&self) -> Vec<&SourceField> {
        [&self.newest, &self.older]
            .into_iter()
            .chain(self.images())
            .collect()
    }

    /// These fields with those of the bound rings `bound` (m, m^2/s, one grid per surface),
    /// mirrored as `config` asks.
    pub(super) fn with_bound(self, config: &UvlmConfig, bound: Vec<VortexGrid>) -> StepFields {
        let bound = SourceField::new(bound, self.newest.parameters());
        let bound_image = config.symmetry.then(|| bound.mirror_image());
        StepFields {
            wake: self,
            bound,
            bound_image,
        }
    }
}

/// The fields of the whole lattice at the end of a step.
pub(super) struct StepFields {
    wake: WakeFields,
    /// The bound rings of every surface.
    bound: SourceField,
    /// Their mirror images, when the configuration is symmetric.
    bound_image: Option<SourceField>,
}

impl StepFields {
    /// What the bound legs sum in the precision of the wake ([`super::loads::leg_relative_velocity`]'s
    /// far part): the older wake rows and every mirror image.
    pub(super) fn legs_far(&self) -> Vec<&SourceField> {
        let images = self.wake.images().chain(&self.bound_image);
        std::iter::once(&self.wake.older).chain(images).collect()
    }

    /// The whole lattice (the convection's sum).
    pub(super) fn all(&self) -> Vec<&SourceField> {
        let real = [&self.bound, &self.wake.newest, &self.wake.older];
        let images = self.bound_image.iter().chain(self.wake.images());
        real.into_iter().chain(images).collect()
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

/// How a solver's next convection sums its lattice: directly, or by the treecode with the
/// fields of the lattice. They derive from the state and are decided and built again, with the
/// same bits, when unknown, so they are not part of it: a serialized state leaves them out
/// (`serde(skip)`), and equality ignores them.
#[derive(Clone, Default)]
pub(super) enum CachedFields {
    /// Not known yet (a new, restored or steadily started solver): the convection decides.
    #[default]
    Undecided,
    /// The convection sums directly.
    Direct,
    /// The convection sums these fields.
    Tree(std::sync::Arc<StepFields>),
}

impl PartialEq for CachedFields {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for CachedFields {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CachedFields::Undecided => f.write_str("undecided"),
            CachedFields::Direct => f.write_str("direct"),
            CachedFields::Tree(fields) => fields.fmt(f),
        }
    }
}
