//! The Biot-Savart sum of a large wake in O(N log N): a cluster-particle treecode with
//! barycentric Chebyshev interpolation of the exact regularized kernel over target clusters.
//!
//! The solver sums every step's Biot-Savart velocities through [`add_lattice_velocity`]: at the
//! wake nodes (the free-wake convection), at the control points (the wake's normal wash) and at
//! the bound legs' midpoints (the loads); small problems stay on the direct kernel.
//!
//! Targets (the points where the velocity is wanted) and sources (the vortex segments) each go
//! into a binary tree of bounding boxes, split at the median of the longest side. A dual traversal
//! pairs a target cluster C with a source cluster S:
//!
//! - far (the box of C is small against its distance to every segment of S, `r_C <= theta D`):
//!   the velocity of S is a smooth function over C. It is evaluated with the direct kernel, the
//!   exact regularized segment law of [`super::kernel`], at the tensor Chebyshev points of C's box
//!   and interpolated to C's targets (barycentric Lagrange). When C has fewer targets than proxy
//!   points the targets are evaluated directly instead, which is cheaper and exact;
//! - near: the larger of the two clusters is split; two leaves are summed directly.
//!
//! Because every kernel evaluation is the direct one, the vortex core is honoured exactly; the
//! only approximation is the interpolation of a field whose nearest source lies at least
//! `r_C / theta` from the centre of the box, which converges geometrically with the order (but
//! for the core's own feature, see [`TOLERANCE_TABLE`]). The
//! order and theta come from the relative tolerance ([`TreeParameters::for_tolerance`], measured:
//! the error is max |v_tree - v_direct| / max |v_direct| over all targets).
//!
//! Deterministic: the trees are built in a fixed order (ties broken by index), every cluster's
//! proxy velocities and every target leaf are computed by one task each in a fixed summation
//! order, so the result has the same bits for the same input whatever the thread count.

use rayon::prelude::*;

use super::config::{UvlmConfig, WakeSummation};
use super::kernel::{
    add_grid_induced_velocity_in, add_induced_velocity_serial, SegmentSet, VortexGrid,
};

/// Most targets in a leaf of the target tree.
const TARGET_LEAF: usize = 32;
/// Most segments in a leaf of the source tree.
const SOURCE_LEAF: usize = 32;
/// Below this many segment-target pairs the direct sum is used: the crossover measured on
/// rolled-up wakes at the default tolerance (`uvlm-fmu bench --treecode`, docs/performance.md):
/// the direct sum is faster at 5e3 segments x 2.6e3 nodes (1.3e7 pairs), the treecode at 1e4 x
/// 5.1e3 (5.2e7).
pub const CROSSOVER_PAIRS: f64 = 3.0e7;

/// Opening angle and interpolation order of the treecode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TreeParameters {
    /// Largest ratio of a target box's half-diagonal to its centre's distance from the sources
    /// of a far interaction.
    pub theta: f64,
    /// Chebyshev points per box side.
    pub order: usize,
}

impl TreeParameters {
    /// Parameters that keep max |error| / max |v| under `tolerance` (relative), from the
    /// accuracy measured on rolled-up wakes of 1e4 and 1e5 segments ([`TOLERANCE_TABLE`]);
    /// `None` below the table's tightest tolerance, where only the direct sum is exact enough.
    pub fn for_tolerance(tolerance: f64) -> Option<Self> {
        TOLERANCE_TABLE
            .iter()
            .find(|(tightest, _)| tolerance >= *tightest)
            .map(|&(_, parameters)| parameters)
    }
}

/// (tightest tolerance served, parameters), loosest first. The interpolation error falls by
/// about a factor 20 per two added orders at theta = 1/2 (max error 4.8e-5 at order 4, 2.1e-6
/// at 6, 1.6e-7 at 8). Near 1e-7 a second error dominates: the regularized kernel of a segment
/// whose extension passes through the box varies over the core radius there (the distance d to
/// the segment's line enters as d^2 / (d^2 + r_c^2)), which no smooth interpolant follows; it
/// falls with theta (1.1e-7 at theta 1/2, 4.6e-8 at 0.35, 1.5e-8 at 0.25, order 10; 2.2e-9 at
/// 0.15, order 12), so the tightest rows shrink theta. Even orders only: an odd order gains
/// little on the even one below it.
pub const TOLERANCE_TABLE: [(f64, TreeParameters); 5] = [
    (
        1e-4,
        TreeParameters {
            theta: 0.5,
            order: 4,
        },
    ),
    (
        1e-5,
        TreeParameters {
            theta: 0.5,
            order: 6,
        },
    ),
    (
        1e-6,
        TreeParameters {
            theta: 0.5,
            order: 8,
        },
    ),
    (
        1e-7,
        TreeParameters {
            theta: 0.25,
            order: 10,
        },
    ),
    (
        1e-8,
        TreeParameters {
            theta: 0.15,
            order: 12,
        },
    ),
];

/// Add to `out[i]` the velocity (m/s) induced at `points[i]` by every edge of `grids`, as
/// `config` asks (its core radius, `wake_tolerance` and `wake_summation`): the treecode where the
/// tolerance allows it and, for [`WakeSummation::Auto`], the problem has at least
/// [`CROSSOVER_PAIRS`] segment-target pairs; else the direct kernel
/// ([`add_grid_induced_velocity_in`], in [`UvlmConfig::summation_precision`]).
///
/// # Panics
/// If `points` and `out` differ in length (a programming error).
pub fn add_lattice_velocity(
    config: &UvlmConfig,
    grids: &[VortexGrid],
    points: &[[f64; 3]],
    out: &mut [[f64; 3]],
) {
    let segments: usize = grids.iter().map(VortexGrid::segment_count).sum();
    let large = (segments as f64) * (points.len() as f64) >= CROSSOVER_PAIRS;
    let tree = match config.wake_summation {
        WakeSummation::Direct => None,
        WakeSummation::Auto if !large => None,
        _ => TreeParameters::for_tolerance(config.wake_tolerance),
    };
    match tree {
        None => add_grid_induced_velocity_in(
            config.summation_precision(),
            grids,
            points,
            config.core_radius_m,
            out,
        ),
        Some(parameters) => {
            let mut sources = SegmentSet::with_capacity(segments);
            for grid in grids {
                grid.append_segments(&mut sources);
            }
            add_tree_induced_velocity(&sources, points, config.core_radius_m, parameters, out);
        }
    }
}

/// Add to `out[i]` the velocity (m/s) induced at `points[i]` by `segments`, by the treecode with
/// `parameters` whatever the problem size. `core_radius_m` is the vortex core radius (m).
///
/// # Panics
/// If `points` and `out` differ in length (a programming error).
pub fn add_tree_induced_velocity(
    segments: &SegmentSet,
    points: &[[f64; 3]],
    core_radius_m: f64,
    parameters: TreeParameters,
    out: &mut [[f64; 3]],
) {
    assert_eq!(points.len(), out.len(), "one output per target point");
    if points.is_empty() || segments.is_empty() {
        return;
    }
    let targets = Tree::build(points.to_vec(), None, TARGET_LEAF);
    let midpoints: Vec<[f64; 3]> = (0..segments.len())
        .map(|k| {
            let (a, b) = segment_ends(segments, k);
            [
                0.5 * (a[0] + b[0]),
                0.5 * (a[1] + b[1]),
                0.5 * (a[2] + b[2]),
            ]
        })
        .collect();
    let sources = Tree::build(midpoints, Some(segments), SOURCE_LEAF);
    let sorted = permuted(segments, &sources.order);
    let lists = Interactions::traverse(&targets, &sources, parameters);
    let proxies = ProxyField::evaluate(
        &targets,
        &sources,
        &sorted,
        &lists,
        parameters,
        core_radius_m,
    );

    // Velocities in the target tree's order, leaf by leaf (each leaf one task).
    let mut velocity = vec![[0.0; 3]; points.len()];
    let mut pieces: Vec<(usize, &mut [[f64; 3]])> = Vec::with_capacity(targets.leaves.len());
    let mut rest: &mut [[f64; 3]] = &mut velocity;
    for &leaf in &targets.leaves {
        let n = targets.nodes[leaf].len();
        let (head, tail) = rest.split_at_mut(n);
        pieces.push((leaf, head));
        rest = tail;
    }
    pieces
        .par_iter_mut()
        .for_each_init(LeafScratch::default, |scratch, (leaf, v)| {
            let field = Field {
                targets: &targets,
                sources: &sources,
                sorted: &sorted,
                lists: &lists,
                proxies: &proxies,
                order: parameters.order,
                core_radius_m,
            };
            field.at_leaf(*leaf, scratch, v);
        });
    for (k, v) in targets.order.iter().zip(&velocity) {
        for d in 0..3 {
            out[*k][d] += v[d];
        }
    }
}

/// Ends A and B of segment `k` (m).
fn segment_ends(s: &SegmentSet, k: usize) -> ([f64; 3], [f64; 3]) {
    ([s.ax[k], s.ay[k], s.az[k]], [s.bx[k], s.by[k], s.bz[k]])
}

/// `s` reordered so that segment i of the result is segment `order[i]` of `s`.
fn permuted(s: &SegmentSet, order: &[usize]) -> SegmentSet {
    let mut out = SegmentSet::with_capacity(order.len());
    for &k in order {
        let (a, b) = segment_ends(s, k);
        out.push(a, b, s.gamma[k]);
    }
    out
}

/// One box of a tree: the items `begin..end` of the tree's order.
#[derive(Clone, Debug)]
struct Node {
    lo: [f64; 3],
    hi: [f64; 3],
    begin: usize,
    end: usize,
    /// Children, when the node was split.
    children: Option<[usize; 2]>,
    /// Parent (`usize::MAX` at the root).
    parent: usize,
}

impl Node {
    fn len(&self) -> usize {
        self.end - self.begin
    }

    fn centre(&self) -> [f64; 3] {
        std::array::from_fn(|d| 0.5 * (self.lo[d] + self.hi[d]))
    }

    /// Half the diagonal of the box (m).
    fn radius(&self) -> f64 {
        let h: [f64; 3] = std::array::from_fn(|d| 0.5 * (self.hi[d] - self.lo[d]));
        (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt()
    }
}

/// A binary tree of bounding boxes over points (targets) or segments (sources, boxed by both
/// ends but ordered by their midpoints).
struct Tree {
    nodes: Vec<Node>,
    /// Item index (into the caller's points or segments) at each position of the tree order.
    order: Vec<usize>,
    /// Positions of the items (targets: the points; sources: midpoints), in the caller's order.
    positions: Vec<[f64; 3]>,
    /// Leaves in tree order (their ranges tile `0..order.len()`).
    leaves: Vec<usize>,
}

impl Tree {
    /// The tree of `positions`; with `segments`, boxes enclose both ends of each segment.
    fn build(positions: Vec<[f64; 3]>, segments: Option<&SegmentSet>, leaf: usize) -> Self {
        let n = positions.len();
        let mut tree = Tree {
            nodes: Vec::with_capacity(4 * n / leaf + 2),
            order: (0..n).collect(),
            positions,
            leaves: Vec::new(),
        };
        let mut stack = vec![(0, n, usize::MAX)];
        while let Some((begin, end, parent)) = stack.pop() {
            let id = tree.nodes.len();
            let (lo, hi) = tree.bounds(begin, end, segments);
            tree.nodes.push(Node {
                lo,
                hi,
                begin,
                end,
                children: None,
                parent,
            });
            if parent != usize::MAX {
                let siblings = tree.nodes[parent].children.get_or_insert([usize::MAX; 2]);
                let slot = usize::from(siblings[0] != usize::MAX);
                siblings[slot] = id;
            }
            if end - begin <= leaf {
                tree.leaves.push(id);
                continue;
            }
            // Split the positions' own extent along its longest side, at the median.
            let (plo, phi) = tree.bounds(begin, end, None);
            let axis = (0..3)
                .max_by(|&a, &b| (phi[a] - plo[a]).total_cmp(&(phi[b] - plo[b])))
                .expect("three axes");
            let mid = begin + (end - begin) / 2;
            let positions = &tree.positions;
            tree.order[begin..end].select_nth_unstable_by(mid - begin, |&i, &j| {
                positions[i][axis]
                    .total_cmp(&positions[j][axis])
                    .then(i.cmp(&j))
            });
            // Second child pushed first: children are numbered, and leaves listed, in order.
            stack.push((mid, end, id));
            stack.push((begin, mid, id));
        }
        tree
    }

    /// Bounding box of items `begin..end`: of their positions, or of the segments' ends.
    fn bounds(
        &self,
        begin: usize,
        end: usize,
        segments: Option<&SegmentSet>,
    ) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        let mut take = |p: [f64; 3]| {
            for d in 0..3 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        };
        for &k in &self.order[begin..end] {
            match segments {
                Some(s) => {
                    let (a, b) = segment_ends(s, k);
                    take(a);
                    take(b);
                }
                None => take(self.positions[k]),
            }
        }
        (lo, hi)
    }

    /// The nodes from the root down to `leaf`, into `chain`.
    fn chain_to(&self, leaf: usize, chain: &mut Vec<usize>) {
        chain.clear();
        let mut node = leaf;
        while node != usize::MAX {
            chain.push(node);
            node = self.nodes[node].parent;
        }
        chain.reverse();
    }
}

/// The interaction lists of the dual traversal, per target node.
struct Interactions {
    /// Source nodes interpolated over the target node's box.
    far: Vec<Vec<usize>>,
    /// Source nodes summed directly at each of the target node's targets.
    near: Vec<Vec<usize>>,
}

impl Interactions {
    fn traverse(targets: &Tree, sources: &Tree, parameters: TreeParameters) -> Self {
        let n = targets.nodes.len();
        let mut lists = Interactions {
            far: vec![Vec::new(); n],
            near: vec![Vec::new(); n],
        };
        let mut stack = vec![(0usize, 0usize)];
        while let Some((c, s)) = stack.pop() {
            let (tc, ts) = (&targets.nodes[c], &sources.nodes[s]);
            let distance = norm(sub(tc.centre(), ts.centre())) - ts.radius();
            if tc.radius() <= parameters.theta * distance {
                if tc.len() > proxy_count(tc, parameters.order) {
                    lists.far[c].push(s);
                } else {
                    lists.near[c].push(s);
                }
                continue;
            }
            // Split the larger cluster (the one that is not a leaf); pushed in reverse so that
            // the pairs are visited in tree order.
            let split_target = match (tc.children, ts.children) {
                (None, None) => {
                    lists.near[c].push(s);
                    continue;
                }
                (Some(_), None) => true,
                (None, Some(_)) => false,
                (Some(_), Some(_)) => tc.radius() >= ts.radius(),
            };
            if split_target {
                let [a, b] = tc.children.expect("split node");
                stack.push((b, s));
                stack.push((a, s));
            } else {
                let [a, b] = ts.children.expect("split node");
                stack.push((c, b));
                stack.push((c, a));
            }
        }
        lists
    }
}

/// Chebyshev points per side of `node`'s box: one on a side of zero width (a flat sheet).
fn points_per_side(node: &Node, order: usize) -> [usize; 3] {
    std::array::from_fn(|d| if node.hi[d] > node.lo[d] { order } else { 1 })
}

fn proxy_count(node: &Node, order: usize) -> usize {
    points_per_side(node, order).iter().product()
}

/// Chebyshev points of the second kind on [lo, hi] (the midpoint for one point).
fn chebyshev_points(lo: f64, hi: f64, n: usize, out: &mut Vec<f64>) {
    out.clear();
    if n == 1 {
        out.push(0.5 * (lo + hi));
        return;
    }
    let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
    for k in 0..n {
        let angle = std::f64::consts::PI * k as f64 / (n - 1) as f64;
        out.push(mid + half * angle.cos());
    }
}

/// The velocity of each target node's far sources at the node's proxy points.
struct ProxyField {
    /// Start of each target node's proxy values in `values` (`usize::MAX` without far sources).
    offset: Vec<usize>,
    values: Vec<[f64; 3]>,
}

impl ProxyField {
    fn evaluate(
        targets: &Tree,
        sources: &Tree,
        sorted: &SegmentSet,
        lists: &Interactions,
        parameters: TreeParameters,
        core_radius_m: f64,
    ) -> Self {
        let with_far: Vec<usize> = (0..targets.nodes.len())
            .filter(|&c| !lists.far[c].is_empty())
            .collect();
        let per_node: Vec<Vec<[f64; 3]>> = with_far
            .par_iter()
            .map_init(
                || {
                    (
                        SegmentSet::default(),
                        Vec::new(),
                        [Vec::new(), Vec::new(), Vec::new()],
                    )
                },
                |(far, points, axes), &c| {
                    let node = &targets.nodes[c];
                    gather(sources, sorted, &lists.far[c], far);
                    proxy_points(node, parameters.order, axes, points);
                    let mut v = vec![[0.0; 3]; points.len()];
                    add_induced_velocity_serial(far, points, core_radius_m, &mut v);
                    v
                },
            )
            .collect();
        let mut field = ProxyField {
            offset: vec![usize::MAX; targets.nodes.len()],
            values: Vec::with_capacity(per_node.iter().map(Vec::len).sum()),
        };
        for (&c, v) in with_far.iter().zip(per_node) {
            field.offset[c] = field.values.len();
            field.values.extend(v);
        }
        field
    }
}

/// The segments of source nodes `nodes`, in list order, into `out` (cleared first).
fn gather(sources: &Tree, sorted: &SegmentSet, nodes: &[usize], out: &mut SegmentSet) {
    out.ax.clear();
    out.ay.clear();
    out.az.clear();
    out.bx.clear();
    out.by.clear();
    out.bz.clear();
    out.gamma.clear();
    for &s in nodes {
        let r = sources.nodes[s].begin..sources.nodes[s].end;
        out.ax.extend_from_slice(&sorted.ax[r.clone()]);
        out.ay.extend_from_slice(&sorted.ay[r.clone()]);
        out.az.extend_from_slice(&sorted.az[r.clone()]);
        out.bx.extend_from_slice(&sorted.bx[r.clone()]);
        out.by.extend_from_slice(&sorted.by[r.clone()]);
        out.bz.extend_from_slice(&sorted.bz[r.clone()]);
        out.gamma.extend_from_slice(&sorted.gamma[r]);
    }
}

/// The tensor Chebyshev points of `node`'s box, x fastest, into `points`.
fn proxy_points(node: &Node, order: usize, axes: &mut [Vec<f64>; 3], points: &mut Vec<[f64; 3]>) {
    let n = points_per_side(node, order);
    for d in 0..3 {
        chebyshev_points(node.lo[d], node.hi[d], n[d], &mut axes[d]);
    }
    points.clear();
    for &z in &axes[2] {
        for &y in &axes[1] {
            for &x in &axes[0] {
                points.push([x, y, z]);
            }
        }
    }
}

/// Barycentric Lagrange weights at `x` of the Chebyshev points of the second kind on
/// [lo, hi], given as `unit` (cos(k pi / (n - 1)) for n > 1), into `out`. They sum to one; an
/// exact hit of a point gives that point weight one.
fn lagrange_weights(lo: f64, hi: f64, unit: &[f64], x: f64, out: &mut Vec<f64>) {
    out.clear();
    let n = unit.len();
    if n == 1 {
        out.push(1.0);
        return;
    }
    let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
    let mut total = 0.0;
    for (k, &u) in unit.iter().enumerate() {
        let xk = mid + half * u;
        if xk == x {
            out.clear();
            out.extend((0..n).map(|j| if j == k { 1.0 } else { 0.0 }));
            return;
        }
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        let end = if k == 0 || k == n - 1 { 0.5 } else { 1.0 };
        let w = sign * end / (x - xk);
        out.push(w);
        total += w;
    }
    for w in out.iter_mut() {
        *w /= total;
    }
}

/// Per-task scratch of the interpolation: the unit Chebyshev points of the order and the weights
/// on each axis.
#[derive(Default)]
struct Interpolator {
    order: usize,
    unit: Vec<f64>,
    single: Vec<f64>,
    weights: [Vec<f64>; 3],
}

impl Interpolator {
    /// Use `order` points per side (the unit points are computed once per order).
    fn set_order(&mut self, order: usize) {
        if self.order != order {
            self.order = order;
            chebyshev_points(-1.0, 1.0, order, &mut self.unit);
            self.single = vec![0.0];
        }
    }

    /// The proxy field of `node` (values x fastest) interpolated at `p`.
    fn at(&mut self, node: &Node, values: &[[f64; 3]], p: [f64; 3]) -> [f64; 3] {
        let n = points_per_side(node, self.order);
        for d in 0..3 {
            let unit = if n[d] == 1 { &self.single } else { &self.unit };
            lagrange_weights(node.lo[d], node.hi[d], unit, p[d], &mut self.weights[d]);
        }
        let mut v = [0.0; 3];
        let mut k = 0;
        for &wz in &self.weights[2] {
            for &wy in &self.weights[1] {
                let wzy = wz * wy;
                for &wx in &self.weights[0] {
                    let w = wzy * wx;
                    let f = values[k];
                    v[0] += w * f[0];
                    v[1] += w * f[1];
                    v[2] += w * f[2];
                    k += 1;
                }
            }
        }
        v
    }
}

/// Everything the last pass reads: both trees, the sorted segments, the interaction lists and
/// the proxy field.
struct Field<'a> {
    targets: &'a Tree,
    sources: &'a Tree,
    sorted: &'a SegmentSet,
    lists: &'a Interactions,
    proxies: &'a ProxyField,
    order: usize,
    core_radius_m: f64,
}

/// Per-task scratch of the last pass, reused from leaf to leaf.
#[derive(Default)]
struct LeafScratch {
    chain: Vec<usize>,
    near_nodes: Vec<usize>,
    near: SegmentSet,
    points: Vec<[f64; 3]>,
    interpolator: Interpolator,
}

impl Field<'_> {
    /// The velocity at the targets of `leaf` (tree order) into `out`: the direct sum of the near
    /// sources of every node from the root down to the leaf, plus the interpolated far field of
    /// each of them.
    fn at_leaf(&self, leaf: usize, scratch: &mut LeafScratch, out: &mut [[f64; 3]]) {
        let LeafScratch {
            chain,
            near_nodes,
            near,
            points,
            interpolator,
        } = scratch;
        self.targets.chain_to(leaf, chain);
        near_nodes.clear();
        near_nodes.extend(
            chain
                .iter()
                .flat_map(|&c| self.lists.near[c].iter().copied()),
        );
        gather(self.sources, self.sorted, near_nodes, near);
        let leaf_node = &self.targets.nodes[leaf];
        points.clear();
        points.extend(
            self.targets.order[leaf_node.begin..leaf_node.end]
                .iter()
                .map(|&k| self.targets.positions[k]),
        );
        add_induced_velocity_serial(near, points, self.core_radius_m, out);
        interpolator.set_order(self.order);
        for &c in chain.iter() {
            let offset = self.proxies.offset[c];
            if offset == usize::MAX {
                continue;
            }
            let node = &self.targets.nodes[c];
            let values = &self.proxies.values[offset..offset + proxy_count(node, self.order)];
            for (o, &p) in out.iter_mut().zip(points.iter()) {
                let v = interpolator.at(node, values, p);
                o[0] += v[0];
                o[1] += v[1];
                o[2] += v[2];
            }
        }
    }
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
