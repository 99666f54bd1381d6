//! Boxes of the trees, and the target tree: points split at the median of the longest side.

/// Most targets in a leaf of the target tree: whole lanes of both precisions.
const TARGET_LEAF: usize = 32;
/// Boxes are split after a multiple of this many targets (a single-precision lane), so that
/// every leaf but the last fills whole lanes of the near-field kernel.
const TARGET_LANE: usize = 16;

/// One box of a tree: the items `begin..end` of the tree's order.
#[derive(Clone, Debug)]
pub(super) struct Node {
    pub(super) lo: [f64; 3],
    pub(super) hi: [f64; 3],
    pub(super) begin: usize,
    pub(super) end: usize,
    /// Children, when the node was split.
    pub(super) children: Option<[usize; 2]>,
}

impl Node {
    #[inline]
    pub(super) fn len(&self) -> usize {
        self.end - self.begin
    }

    #[inline]
    pub(super) fn centre(&self) -> [f64; 3] {
        std::array::from_fn(|d| 0.5 * (self.lo[d] + self.hi[d]))
    }

    /// The box's mirror image in the plane y = 0, over the same items.
    pub(super) fn mirror_image(&self) -> Node {
        Node {
            lo: [self.lo[0], -self.hi[1], self.lo[2]],
            hi: [self.hi[0], -self.lo[1], self.hi[2]],
            ..self.clone()
        }
    }

    /// Half the diagonal of the box (m).
    #[inline]
    pub(super) fn radius(&self) -> f64 {
        let h: [f64; 3] = std::array::from_fn(|d| 0.5 * (self.hi[d] - self.lo[d]));
        (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt()
    }
}

/// The boxes of a binary tree, numbered in preorder (children after their parent, the first
/// child's subtree before the second's), and its leaves in tree order (their item ranges tile
/// the tree's items).
pub(super) struct Boxes {
    pub(super) nodes: Vec<Node>,
    pub(super) leaves: Vec<usize>,
}

impl Boxes {
    pub(super) fn of(nodes: Vec<Node>) -> Self {
        let leaves = (0..nodes.len())
            .filter(|&id| nodes[id].children.is_none())
            .collect();
        Boxes { nodes, leaves }
    }
}

/// The subtree whose root boxes the subtrees `first` and `second` (in preorder, with item
/// ranges that follow each other); an empty side leaves the other as it is.
pub(super) fn joined(first: Vec<Node>, second: Vec<Node>) -> Vec<Node> {
    if first.is_empty() {
        return second;
    }
    if second.is_empty() {
        return first;
    }
    let (a, b) = (&first[0], &second[0]);
    let root = Node {
        lo: std::array::from_fn(|d| a.lo[d].min(b.lo[d])),
        hi: std::array::from_fn(|d| a.hi[d].max(b.hi[d])),
        begin: a.begin,
        end: b.end,
        children: Some([1, 1 + first.len()]),
    };
    let mut nodes = Vec::with_capacity(1 + first.len() + second.len());
    nodes.push(root);
    for part in [first, second] {
        let offset = nodes.len();
        nodes.extend(part.into_iter().map(|mut node| {
            node.children = node.children.map(|c| c.map(|id| id + offset));
            node
        }));
    }
    nodes
}

/// The tree of the target points: boxes split at the median of their longest side.
pub(super) struct TargetTree {
    pub(super) boxes: Boxes,
    /// Index (into the caller's points) of the target at each position of the tree order.
    pub(super) order: Vec<usize>,
    /// The target points (m), in the caller's order.
    pub(super) positions: Vec<[f64; 3]>,
}

impl TargetTree {
    pub(super) fn build(positions: Vec<[f64; 3]>) -> Self {
        let mut order: Vec<usize> = (0..positions.len()).collect();
        let nodes = target_subtree(&positions, &mut order, 0);
        TargetTree {
            boxes: Boxes::of(nodes),
            order,
            positions,
        }
    }
}

/// Targets that a subtree splits into two halves built in parallel: below, one thread builds it.
const PARALLEL_SUBTREE: usize = 8192;

/// The nodes of the target subtree over `order` (targets at positions `first..` of the tree
/// order), in preorder, with ranges in the whole tree's order. Sorts `order` in place.
fn target_subtree(positions: &[[f64; 3]], order: &mut [usize], first: usize) -> Vec<Node> {
    let n = order.len();
    if n <= TARGET_LEAF {
        let (lo, hi) = bounds(order.iter().map(|&k| positions[k]));
        return vec![Node {
            lo,
            hi,
            begin: first,
            end: first + n,
            children: None,
        }];
    }
    // Split along the longest side, at the multiple of a lane nearest the median (ties by
    // index). The coordinates are copied out first so that the selection compares contiguous
    // keys.
    let (lo, hi) = bounds(order.iter().map(|&k| positions[k]));
    let axis = (0..3)
        .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
        .expect("three axes");
    let mut keyed: Vec<(f64, usize)> = order.iter().map(|&k| (positions[k][axis], k)).collect();
    let mid = ((n / 2 + TARGET_LANE / 2) / TARGET_LANE * TARGET_LANE).max(TARGET_LANE);
    keyed.select_nth_unstable_by(mid, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    for (o, (_, k)) in order.iter_mut().zip(keyed) {
        *o = k;
    }
    let (left, right) = order.split_at_mut(mid);
    let build = |part: &mut [usize], at: usize| target_subtree(positions, part, at);
    let (left, right) = if n >= PARALLEL_SUBTREE {
        rayon::join(|| build(left, first), || build(right, first + mid))
    } else {
        (build(left, first), build(right, first + mid))
    };
    joined(left, right)
}

/// Bounding box (lower and upper corners) of `points`.
pub(in crate::vlm) fn bounds(points: impl Iterator<Item = [f64; 3]>) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for d in 0..3 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    (lo, hi)
}
