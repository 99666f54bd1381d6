//! The treecode's parts: expansions, moment shifts, trees and tolerance.

use super::boxes::*;
use super::field::*;
use super::local::*;
use super::moments::*;
use super::sources::*;
use super::*;
use crate::benchmark::wake_sum::rolled_up_wake;
use crate::vlm::kernel::{add_induced_velocity, SlotRun, INV_FOUR_PI, SINGLE_PRECISION_TOLERANCE};

/// A source tree of one box holding `segments`.
fn one_box(segments: SegmentSet) -> SourceTree {
    let ends = (0..segments.len()).flat_map(|k| {
        let (a, b) = segment_ends(&segments, k);
        [a, b]
    });
    let (lo, hi) = bounds(ends);
    let leaf = Node {
        lo,
        hi,
        begin: 0,
        end: segments.len(),
        children: None,
    };
    SourceTree {
        boxes: Boxes::of(vec![leaf]),
        segments,
        runs: Vec::new(),
        node_runs: std::iter::once(0..0).collect(),
    }
}

/// The local series about `centre` of the root box of `tree` alone.
fn series_of<R: Real, const L: usize>(
    local: &LocalTerms,
    centre: [f64; 3],
    tree: &SourceTree,
    moments: &Moments,
    scratch: &mut LocalScratch<R, L>,
) {
    local.clear_series(scratch);
    local.add_far_boxes(centre, &[0], tree, moments, scratch);
    local.finish_series(scratch);
}

#[test]
fn patches_hold_every_carrying_edge_once_inside_nested_boxes() {
    // A wide sheet (split across its columns too) and a narrow one, with the wide one's image.
    let (wide, _) = rolled_up_wake(9, 40);
    let (narrow, _) = rolled_up_wake(30, 6);
    let image = wide.mirror_image();
    let grids = [wide, narrow, image];
    let tree = SourceTree::of_grids(&grids);
    // The same segments as the grids' own list, in another order.
    let key = |s: &SegmentSet, k: usize| {
        let (a, b) = segment_ends(s, k);
        [a, b]
            .concat()
            .into_iter()
            .chain([s.gamma[k]])
            .map(f64::to_bits)
            .collect::<Vec<_>>()
    };
    let mut expected = SegmentSet::default();
    for grid in &grids {
        grid.append_segments(&mut expected);
    }
    let sorted_keys = |s: &SegmentSet| {
        let mut keys: Vec<_> = (0..s.len()).map(|k| key(s, k)).collect();
        keys.sort();
        keys
    };
    assert_eq!(sorted_keys(&tree.segments), sorted_keys(&expected));
    // Leaves tile the segments and the runs in order, each at most 2 LEAF_SLOTS segments;
    // every box holds its segments and its children's.
    let nodes = &tree.boxes.nodes;
    let (mut next, mut next_run) = (0, 0);
    for &leaf in &tree.boxes.leaves {
        assert_eq!(nodes[leaf].begin, next);
        assert_eq!(tree.node_runs[leaf].start, next_run);
        assert!(nodes[leaf].len() <= 2 * LEAF_SLOTS);
        next = nodes[leaf].end;
        next_run = tree.node_runs[leaf].end;
    }
    assert_eq!((next, next_run), (tree.segments.len(), tree.runs.len()));
    assert!(tree.boxes.leaves.len() > grids.len(), "the grids are split");
    for (id, node) in nodes.iter().enumerate() {
        for k in node.begin..node.end {
            let (a, b) = segment_ends(&tree.segments, k);
            for d in 0..3 {
                assert!(node.lo[d] <= a[d].min(b[d]) && a[d].max(b[d]) <= node.hi[d]);
            }
        }
        if let Some([first, second]) = node.children {
            assert_eq!(first, id + 1, "preorder");
            assert_eq!(nodes[first].begin, node.begin);
            assert_eq!(nodes[first].end, nodes[second].begin);
            assert_eq!(nodes[second].end, node.end);
            assert_eq!(tree.node_runs[first].end, tree.node_runs[second].start);
        }
    }
    // The runs cover every edge slot that carries circulation once, and nothing else.
    for (g, grid) in grids.iter().enumerate() {
        let mut covered = vec![0; grid.rows() * grid.cols()];
        for run in tree.runs.iter().filter(|run| run.grid == g) {
            for slot in run.slots.clone() {
                covered[slot] += 1;
            }
        }
        let mut carrying = SegmentSet::default();
        for (slot, &times) in covered.iter().enumerate() {
            let (i, j) = (slot / grid.cols(), slot % grid.cols());
            let before = carrying.len();
            grid.append_patch_segments(i..i + 1, j..j + 1, &mut carrying);
            assert!(times <= 1, "slot {slot} of grid {g} in {times} runs");
            assert!(
                times == 1 || carrying.len() == before,
                "slot {slot} left out"
            );
        }
    }
}

#[test]
fn runs_that_meet_are_merged_in_order() {
    let run = |grid, slots| SlotRun { grid, slots };
    let mut runs = vec![
        run(1, 0..9),
        run(0, 18..27),
        run(0, 0..9),
        run(0, 9..18),
        run(1, 20..30),
    ];
    merge_runs(&mut runs);
    assert_eq!(runs, [run(0, 0..27), run(1, 0..9), run(1, 20..30)]);
}

/// `n` segments of varied length, direction and circulation inside the unit cube.
fn cluster(n: usize) -> SegmentSet {
    let mut s = SegmentSet::default();
    for k in 0..n {
        let t = k as f64;
        let a = [(0.37 * t).sin(), (0.61 * t).cos(), (0.23 * t).sin()];
        let b = [
            a[0] + 0.3 * (1.3 * t).cos(),
            a[1] + 0.2 * (0.7 * t).sin(),
            a[2] - 0.25,
        ];
        s.push(
            a.map(|x| 0.5 * x),
            b.map(|x| 0.5 * x),
            1.0 + 0.5 * (0.9 * t).cos(),
        );
    }
    s
}

#[test]
fn the_local_series_converges_geometrically_with_its_order() {
    // A box's field about a point 4 box radii away, at targets half a box radius around it (the
    // box and the ball of targets 0.375 of the distance across), against the singular direct sum.
    let segments = cluster(30);
    let tree = one_box(segments.clone());
    let centre = tree.boxes.nodes[0].centre();
    let radius = tree.boxes.nodes[0].radius();
    let at = |distance: f64, angle: f64| -> [f64; 3] {
        let direction = [angle.cos(), angle.sin(), 0.4 * (2.0 * angle).cos()];
        let length = norm(direction);
        std::array::from_fn(|d| distance * radius * direction[d] / length)
    };
    let local_centre: [f64; 3] = std::array::from_fn(|d| centre[d] + at(4.0, 0.3)[d]);
    let targets: Vec<[f64; 3]> = (0..8)
        .map(|l| {
            let h = at(0.5, 0.8 * l as f64);
            std::array::from_fn(|d| local_centre[d] + h[d])
        })
        .collect();
    let mut exact = vec![[0.0; 3]; targets.len()];
    add_induced_velocity(&segments, &targets, 0.0, &mut exact);
    let scale = exact.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut errors = Vec::new();
    for order in 1..=7 {
        let parameters = TreeParameters {
            theta: 0.5,
            order,
            core_clearance: 0.0,
        };
        let moments = Moments::of(&tree, &MultiIndices::new(order));
        let local = LocalTerms::new(&parameters);
        let mut scratch = LocalScratch::<f64, LANES>::default();
        series_of(&local, local_centre, &tree, &moments, &mut scratch);
        // The single-precision translation (of a single-precision sum) agrees within its rounding.
        let mut single = LocalScratch::<f32, SINGLE_LANES>::default();
        series_of(&local, local_centre, &tree, &moments, &mut single);
        let error = targets
            .iter()
            .zip(&exact)
            .map(|(x, exact)| {
                let v = local.velocity_at(sub(*x, local_centre), &mut scratch);
                let w = local.velocity_at(sub(*x, local_centre), &mut single);
                for d in 0..3 {
                    assert!(
                        (w[d] - v[d]).abs() <= 1e-6 * scale / INV_FOUR_PI,
                        "{w:?} against {v:?}"
                    );
                }
                (0..3)
                    .map(|d| (INV_FOUR_PI * v[d] - exact[d]).abs())
                    .fold(0.0f64, f64::max)
            })
            .fold(0.0f64, f64::max);
        errors.push(error / scale);
    }
    // Every order gains, and every two orders at least a factor 5 (0.375^-2 = 7.1 in theory;
    // measured 9 to 19): 1.2e-2 at order 1, 8.5e-6 at order 7.
    for pair in errors.windows(2) {
        assert!(pair[1] < pair[0], "{errors:?}");
    }
    for k in 0..errors.len() - 2 {
        assert!(errors[k + 2] < errors[k] / 5.0, "{errors:?}");
    }
    assert!(errors[6] < 1e-5, "{errors:?}");
}

#[test]
fn shifted_moments_equal_the_moments_about_the_parent() {
    let (grid, _) = rolled_up_wake(6, 8);
    let tree = SourceTree::of_grids(&[grid]);
    assert!(tree.boxes.nodes[0].children.is_some(), "the root is split");
    let terms = MultiIndices::new(5);
    let shifted = Moments::of(&tree, &terms);
    let all = 0..tree.segments.len();
    let direct = segment_moments(&terms, &tree.segments, all, tree.boxes.nodes[0].centre());
    let scale = direct.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    for (s, d) in shifted
        .of_node(0)
        .iter()
        .flatten()
        .zip(direct.iter().flatten())
    {
        assert!((s - d).abs() <= 1e-12 * scale, "{s} against {d}");
    }
}

#[test]
fn single_and_double_precision_trees_agree_within_the_single_tolerance() {
    let (grid, _) = rolled_up_wake(12, 16);
    let grids = [grid];
    let points: Vec<[f64; 3]> = (0..300)
        .map(|k| {
            let t = k as f64;
            [
                2.0 * (0.11 * t).sin(),
                2.0 * (0.07 * t).cos(),
                0.3 * (0.05 * t).sin(),
            ]
        })
        .collect();
    let parameters = TreeParameters::for_tolerance(1e-4, 0).expect("served");
    let run = |precision| {
        let mut v = vec![[0.0; 3]; points.len()];
        add_tree_induced_velocity(precision, &grids, &points, 1e-3, parameters, &mut v);
        v
    };
    let (single, double) = (run(Precision::Single), run(Precision::Double));
    let scale = double.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    for (s, d) in single.iter().flatten().zip(double.iter().flatten()) {
        assert!(
            (s - d).abs() <= 0.1 * SINGLE_PRECISION_TOLERANCE * scale,
            "{s} against {d}"
        );
    }
}

#[test]
fn the_mirrored_field_is_the_field_of_the_mirrored_grids() {
    let (grid, points) = rolled_up_wake(12, 16);
    let parameters = TreeParameters::for_tolerance(1e-4, 0).expect("served");
    let field = SourceField::new(vec![grid.clone()], parameters);
    let reflected = field.mirror_image();
    let built = SourceField::new(vec![grid.mirror_image()], parameters);
    assert_eq!(reflected.grids, built.grids);
    assert_eq!(reflected.sources.segments, built.sources.segments);
    assert_eq!(reflected.sources.runs, built.sources.runs);
    assert_eq!(reflected.sources.node_runs, built.sources.node_runs);
    assert_eq!(reflected.sources.boxes.leaves, built.sources.boxes.leaves);
    for (a, b) in (reflected.sources.boxes.nodes.iter()).zip(&built.sources.boxes.nodes) {
        assert_eq!(
            (a.lo, a.hi, a.begin, a.end, a.children),
            (b.lo, b.hi, b.begin, b.end, b.children)
        );
    }
    let nodes = built.sources.boxes.nodes.len();
    for node in 0..nodes {
        assert_eq!(
            reflected.moments.of_node(node),
            built.moments.of_node(node),
            "box {node}"
        );
    }
    // And so the same velocities, bit for bit.
    let targets = Targets::new(&points);
    let sum = |field: &SourceField| {
        let mut v = vec![[0.0; 3]; points.len()];
        add_fields_velocity(Precision::Single, &[field], &targets, 1e-3, &mut v);
        v
    };
    assert_eq!(sum(&reflected), sum(&built));
}
