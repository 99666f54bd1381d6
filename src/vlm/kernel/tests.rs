//! The kernel against the textbook law, across instruction sets, layouts and precisions.

use super::grid::*;
use super::grid_sum::*;
use super::run_sum::*;
use super::segments::*;
use super::*;

#[test]
fn infinite_line_gives_two_dimensional_vortex() {
    // A long segment along y; at distance d the speed is Gamma / (2 pi d) away from the core.
    let mut s = SegmentSet::default();
    s.push([0.0, -1e6, 0.0], [0.0, 1e6, 0.0], 2.0);
    let mut out = [[0.0; 3]];
    add_induced_velocity(&s, &[[0.0, 0.0, 0.5]], 1e-6, &mut out);
    let expected = 2.0 / (2.0 * std::f64::consts::PI * 0.5);
    assert!(
        (out[0][0].abs() - expected).abs() < 1e-9 * expected,
        "{out:?}"
    );
    assert!(
        out[0][0] > 0.0,
        "y-directed vortex induces +x above it: {out:?}"
    );
}

#[test]
fn core_regularizes_and_endpoints_give_zero() {
    let mut s = SegmentSet::default();
    s.push([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 1.0);
    s.push([1.0, 0.0, 0.0], [1.0, 0.0, 0.0], 1.0); // collapsed
    let pts = [[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [0.5, 0.0, 0.1]];
    let mut out = [[0.0; 3]; 3];
    add_segment_velocity(&s, &pts, 0.1, false, &mut out);
    assert_eq!(out[0], [0.0; 3]);
    assert_eq!(out[1], [0.0; 3]);
    assert!(out.iter().flatten().all(|v| v.is_finite()));
    // At d = r_c the regularized speed is half the singular one (along -y: x cross z).
    let singular = 1.0 / (4.0 * std::f64::consts::PI * 0.1) * 2.0 * 0.5 / (0.25f64 + 0.01).sqrt();
    assert!((out[2][1] + 0.5 * singular).abs() < 1e-12, "{out:?}");
}

#[test]
fn parallel_and_serial_agree_and_mirror_flips_sign() {
    let mut s = SegmentSet::default();
    for k in 0..7 {
        let t = k as f64;
        s.push([t, 0.3 * t, 0.1], [t + 1.0, 0.2, -0.1 * t], 0.5 + t);
    }
    let pts: Vec<[f64; 3]> = (0..33).map(|k| [0.1 * k as f64, 1.0, 0.2]).collect();
    let mut a = vec![[0.0; 3]; pts.len()];
    let mut b = vec![[0.0; 3]; pts.len()];
    add_induced_velocity(&s, &pts, 1e-3, &mut a);
    add_segment_velocity(&s, &pts, 1e-3, false, &mut b);
    assert_eq!(a, b);
    // A segment on the plane y = 0 and its image cancel.
    let mut m = SegmentSet::default();
    m.push([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 1.0);
    m.push_mirror_images();
    let mut out = [[0.0; 3]];
    add_induced_velocity(&m, &[[0.3, 0.7, 0.2]], 1e-3, &mut out);
    assert_eq!(out[0], [0.0; 3]);
}

/// The textbook form v = Gamma/(4 pi) (r1 x r2) r0.(r1/|r1| - r2/|r2|) / (|r1 x r2|^2 + r_c^2 |r0|^2),
/// written out independently of the kernel.
fn textbook_velocity(p: [f64; 3], a: [f64; 3], b: [f64; 3], rc2: f64) -> [f64; 3] {
    let r0 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let r1 = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    let r2 = [p[0] - b[0], p[1] - b[1], p[2] - b[2]];
    let c = [
        r1[1] * r2[2] - r1[2] * r2[1],
        r1[2] * r2[0] - r1[0] * r2[2],
        r1[0] * r2[1] - r1[1] * r2[0],
    ];
    let dot = |u: [f64; 3], v: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let (l1, l2) = (dot(r1, r1).sqrt(), dot(r2, r2).sqrt());
    let along = dot(r0, r1) / l1 - dot(r0, r2) / l2;
    let f = along / (4.0 * std::f64::consts::PI * (dot(c, c) + rc2 * dot(r0, r0)));
    [c[0] * f, c[1] * f, c[2] * f]
}

fn scattered_segments(n: usize) -> SegmentSet {
    let mut s = SegmentSet::default();
    for k in 0..n {
        let t = k as f64;
        s.push(
            [(0.37 * t).sin(), 0.1 * t, (0.23 * t).cos()],
            [
                (0.37 * t).sin() + 0.3,
                0.1 * t + 0.2 * (0.5 * t).cos(),
                (0.23 * t).cos() - 0.1,
            ],
            1.0 + 0.1 * (0.7 * t).sin(),
        );
    }
    s
}

#[test]
fn one_division_form_equals_the_textbook_form() {
    let s = scattered_segments(29);
    let rc2 = 1e-3 * 1e-3;
    for q in 0..40 {
        let t = q as f64;
        let p = [0.5 * (0.3 * t).cos(), 0.07 * t, 0.4 * (0.2 * t).sin()];
        let mut expected = [0.0; 3];
        for k in 0..s.len() {
            let v = textbook_velocity(
                p,
                [s.ax[k], s.ay[k], s.az[k]],
                [s.bx[k], s.by[k], s.bz[k]],
                rc2,
            );
            for d in 0..3 {
                expected[d] += s.gamma[k] * v[d];
            }
        }
        let got = velocity_at_portable(&s, p, rc2);
        assert_close(&[got], &[expected], 1e-12, &format!("point {q}"));
    }
}

#[test]
fn every_instruction_set_gives_the_same_bits() {
    let s = scattered_segments(37);
    let p = [0.21, 0.9, -0.13];
    let portable = velocity_at(&s, p, 1e-4, Isa::Portable);
    let detected = velocity_at(&s, p, 1e-4, Isa::detect());
    assert_eq!(portable, detected, "detected {:?}", Isa::detect());
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        assert_eq!(portable, velocity_at(&s, p, 1e-4, Isa::Avx2));
    }
}

/// A wavy 5 x 11-ring sheet with varying circulations, one collapsed column edge and a
/// uniform patch whose interior edges carry nothing.
fn wavy_grid(root_continues: bool) -> VortexGrid {
    let (rows, spanwise) = (6, 11);
    let mut nodes: Vec<[f64; 3]> = (0..rows)
        .flat_map(|i| {
            (0..=spanwise).map(move |j| {
                let (x, y) = (0.3 * i as f64, 0.2 * j as f64);
                [x + 0.05 * y * y, y, 0.1 * (1.7 * x).sin() * (0.9 * y).cos()]
            })
        })
        .collect();
    nodes[2 * (spanwise + 1) + 4] = nodes[3 * (spanwise + 1) + 4];
    let gamma: Vec<f64> = (0..rows - 1)
        .flat_map(|i| {
            (0..spanwise).map(move |j| {
                if j > 7 {
                    2.0
                } else {
                    1.0 + 0.3 * ((i * 7 + j * 3) % 5) as f64
                }
            })
        })
        .collect();
    VortexGrid::from_rings(&nodes, rows, spanwise, &gamma, root_continues)
}

fn grid_targets() -> Vec<[f64; 3]> {
    (0..45)
        .map(|q| {
            let t = q as f64;
            [
                1.6 * (0.37 * t).sin().abs(),
                0.05 * t - 0.2,
                0.3 * (0.5 * t).cos(),
            ]
        })
        .collect()
}

#[test]
fn grid_kernel_equals_the_segment_list_of_the_same_rings() {
    for root_continues in [false, true] {
        let grid = wavy_grid(root_continues);
        let grids = [grid.clone(), grid.mirror_image()];
        let mut list = grid.segments();
        list.push_mirror_images();
        assert!(
            list.len() < 2 * grid.segment_count(),
            "some edges carry nothing"
        );
        let points = grid_targets();
        let (mut a, mut b) = (vec![[0.0; 3]; points.len()], vec![[0.0; 3]; points.len()]);
        add_grid_induced_velocity(&grids, &points, 1e-3, &mut a);
        add_induced_velocity(&list, &points, 1e-3, &mut b);
        assert_close(&a, &b, 1e-13, &format!("root continues: {root_continues}"));
    }
}

/// The grids of the run tests: a wavy sheet, its mirror image and a wider sheet (each its own
/// row cache), with runs that start and end inside rows and lanes and cross rows, in grid and
/// slot order; the runs tile every grid.
fn grids_in_runs() -> (Vec<VortexGrid>, Vec<SlotRun>) {
    let grid = wavy_grid(true);
    let wide = far_wake(5, 0.5).0;
    let cuts = |g: &VortexGrid| {
        let slots = g.rows() * g.cols();
        [0, 5, 21, 22, 40, slots - 3, slots]
    };
    let grids = vec![grid.clone(), grid.mirror_image(), wide];
    let runs = (grids.iter().enumerate())
        .flat_map(|(g, grid)| {
            let cuts = cuts(grid);
            (0..cuts.len() - 1).map(move |c| SlotRun {
                grid: g,
                slots: cuts[c]..cuts[c + 1],
            })
        })
        .collect();
    (grids, runs)
}

/// The velocity at `points` from `runs` of `grids`, targets in lanes of `L`, on the widest
/// instruction set (`widest`) or the portable build.
fn runs_velocity<R: Real, const L: usize>(
    grids: &[VortexGrid],
    runs: &[SlotRun],
    points: &[[f64; 3]],
    widest: bool,
) -> Vec<[f64; 3]> {
    let mut scratch = RowNodeVectors::<R, L>::default();
    let mut out = Vec::new();
    for lane in points.chunks(L) {
        let targets = TargetPoints::<R, L>::of(lane);
        let v = if widest {
            on_widest_instruction_set(
                #[inline(always)]
                || runs_velocity_at_lanes(grids, runs, &targets, 1e-6, &mut scratch),
            )
        } else {
            runs_velocity_at_lanes(grids, runs, &targets, 1e-6, &mut scratch)
        };
        out.extend((0..lane.len()).map(|l| [v[0][l], v[1][l], v[2][l]]));
    }
    out
}

#[test]
fn runs_summed_with_targets_in_lanes_equal_the_grid_loop_on_every_instruction_set() {
    let (grids, runs) = grids_in_runs();
    let points = grid_targets();
    let mut whole = vec![[0.0; 3]; points.len()];
    add_grid_induced_velocity(&grids, &points, 1e-3, &mut whole);
    let double = runs_velocity::<f64, LANES>(&grids, &runs, &points, true);
    assert_close(&double, &whole, 1e-13, "double precision");
    let single = runs_velocity::<f32, SINGLE_LANES>(&grids, &runs, &points, true);
    assert_close(&single, &whole, 1e-5, "single precision");
    // The same operations in the same order on every instruction set.
    assert_eq!(
        double,
        runs_velocity::<f64, LANES>(&grids, &runs, &points, false)
    );
    assert_eq!(
        single,
        runs_velocity::<f32, SINGLE_LANES>(&grids, &runs, &points, false)
    );
}

#[test]
fn a_lane_of_one_target_repeats_it_in_every_lane() {
    let (grids, runs) = grids_in_runs();
    let p = grid_targets()[7];
    let mut scratch = RowNodeVectors::<f64, LANES>::default();
    let targets = TargetPoints::<f64, LANES>::of(&[p]);
    let v = runs_velocity_at_lanes(&grids, &runs, &targets, 1e-6, &mut scratch);
    assert!(v.iter().all(|d| d.iter().all(|&x| x == d[0])));
}

/// The grid loop in `R` with `L` lanes on `isa`, point by point.
fn grid_velocities_on<R: Real, const L: usize>(
    grids: &[VortexGrid],
    points: &[[f64; 3]],
    isa: Isa,
) -> Vec<[f64; 3]> {
    let mut scratch = NodeVectors::<R>::for_grids(grids);
    points
        .iter()
        .map(|&p| grid_velocity_at::<R, L>(grids, p, 1e-4, &mut scratch, isa))
        .collect()
}

fn assert_same_bits_on_every_instruction_set<R: Real, const L: usize>(
    grids: &[VortexGrid],
    points: &[[f64; 3]],
) {
    let portable = grid_velocities_on::<R, L>(grids, points, Isa::Portable);
    let detected = grid_velocities_on::<R, L>(grids, points, Isa::detect());
    assert_eq!(portable, detected, "detected {:?}", Isa::detect());
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        assert_eq!(
            portable,
            grid_velocities_on::<R, L>(grids, points, Isa::Avx2)
        );
    }
}

#[test]
fn grid_kernel_on_every_instruction_set_and_split_gives_the_same_bits() {
    let grids = [wavy_grid(false), wavy_grid(true).mirror_image()];
    let points = grid_targets();
    assert_same_bits_on_every_instruction_set::<f64, LANES>(&grids, &points);
    assert_same_bits_on_every_instruction_set::<f32, SINGLE_LANES>(&grids, &points);
    for precision in [Precision::Double, Precision::Single] {
        let (mut parallel, mut serial) =
            (vec![[0.0; 3]; points.len()], vec![[0.0; 3]; points.len()]);
        add_grid_induced_velocity_in(precision, &grids, &points, 1e-2, &mut parallel);
        accumulate_grids::<f64, LANES>(&grids, &points, 1e-2, &mut serial, false);
        if precision == Precision::Single {
            serial.iter_mut().for_each(|v| *v = [0.0; 3]);
            accumulate_grids::<f32, SINGLE_LANES>(&grids, &points, 1e-2, &mut serial, false);
        }
        assert_eq!(parallel, serial, "{precision:?}");
        assert!(parallel.iter().flatten().all(|v| v.is_finite()));
    }
}

/// A rolled, wavy wake of `rows` x 16 rings whose first row starts `x0` m downstream of the
/// origin, with nodes of a displaced copy as targets.
fn far_wake(rows: usize, x0: f64) -> (VortexGrid, Vec<[f64; 3]>) {
    let spanwise = 16;
    let node = |i: usize, j: usize, lift: f64| {
        let (x, y) = (x0 + 0.25 * i as f64, 0.25 * j as f64);
        let roll = 0.2 * (y / 4.0).powi(4);
        [x, y - roll, lift + 0.05 * (0.7 * x).sin() + roll]
    };
    let nodes: Vec<[f64; 3]> = (0..rows)
        .flat_map(|i| (0..=spanwise).map(move |j| node(i, j, 0.0)))
        .collect();
    let gamma: Vec<f64> = (0..rows - 1)
        .flat_map(|i| {
            (0..spanwise).map(move |j| {
                let eta = (j as f64 + 0.5) / spanwise as f64;
                (1.0 - eta * eta).sqrt() * (1.0 + 0.2 * (0.3 * i as f64).sin())
            })
        })
        .collect();
    let grid = VortexGrid::from_rings(&nodes, rows, spanwise, &gamma, true);
    let points = (0..rows)
        .step_by(3)
        .flat_map(|i| (0..=spanwise).step_by(2).map(move |j| node(i, j, 0.02)))
        .collect();
    (grid, points)
}

#[test]
fn single_precision_is_within_its_tolerance_of_double() {
    // Near the origin and 250 m downstream (a 2000-step wake): the node vectors are formed
    // in f64, so the distance from the origin costs nothing.
    for (rows, x0) in [(6, 0.0), (200, 0.0), (200, 250.0)] {
        let (grid, points) = far_wake(rows, x0);
        let grids = [grid.mirror_image(), grid];
        let (mut single, mut double) = (vec![[0.0; 3]; points.len()], vec![[0.0; 3]; points.len()]);
        add_grid_induced_velocity_in(Precision::Single, &grids, &points, 0.03, &mut single);
        add_grid_induced_velocity(&grids, &points, 0.03, &mut double);
        let largest = double.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        let error = single
            .iter()
            .flatten()
            .zip(double.iter().flatten())
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            error <= 0.1 * SINGLE_PRECISION_TOLERANCE * largest,
            "{rows} rows at x0 = {x0} m: error {error:e} of largest {largest:e}"
        );
    }
}

#[test]
fn single_precision_keeps_a_far_segment_without_cancellation() {
    // A segment 0.1 m long seen from 10 to 1000 lengths off its end and off its side. The
    // cross product of the two nearly parallel node vectors keeps a relative error of
    // f32::EPSILON times distance / length (harmless: the absolute error falls as 1 /
    // distance); the projection |r1| |r2| - r1 . r2 on its own would lose f32::EPSILON times
    // (distance / length)^2, everything beyond ~300 lengths.
    let (a, b) = ([0.0, 0.0, 0.0], [0.0, 0.1, 0.0]);
    let rc2 = 1e-6;
    for distance in [1.0, 10.0, 100.0] {
        for p in [
            [0.3 * distance, distance, 0.5 * distance],
            [0.02, 0.05, distance],
        ] {
            let r1: [f64; 3] = std::array::from_fn(|d| p[d] - a[d]);
            let r2: [f64; 3] = std::array::from_fn(|d| p[d] - b[d]);
            let length = |r: [f64; 3]| (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
            let (c, f) = edge_kernel(r1, length(r1), r2, length(r2), 0.01, 1.0, rc2);
            let exact: [f64; 3] = std::array::from_fn(|d| c[d] * f);
            let single = |r: [f64; 3]| r.map(|x| x as f32);
            let (c, f) = edge_kernel(
                single(r1),
                length(r1) as f32,
                single(r2),
                length(r2) as f32,
                0.01,
                1.0,
                rc2 as f32,
            );
            let size = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let bound = 8.0 * f64::from(f32::EPSILON) * length(p) / 0.1;
            for d in 0..3 {
                let got = f64::from(c[d] * f);
                assert!(
                    (got - exact[d]).abs() <= bound * size,
                    "at {p:?}, component {d}: {got:e} against {:e}",
                    exact[d]
                );
            }
        }
    }
}

#[test]
fn grid_arrays_start_on_cache_lines_through_clones_and_mirrors() {
    use crate::vlm::aligned::CACHE_LINE;
    let grid = wavy_grid(false);
    for g in [grid.clone(), grid.mirror_image(), grid] {
        let starts = [&g.x, &g.y, &g.z, &g.along_gamma, &g.across_length2]
            .map(|w| w.as_ptr() as usize)
            .into_iter()
            .chain(g.single.iter().map(|w| w.as_ptr() as usize))
            .chain(g.single_nodes.iter().map(|w| w.low.as_ptr() as usize));
        for start in starts {
            assert_eq!(start % CACHE_LINE, 0, "array at {start:#x}");
        }
    }
}

#[test]
fn grid_of_one_node_row_and_tall_grid_blocks() {
    // A wake with no rings yet (one node row) induces nothing; a grid taller than one block
    // (narrow rows) matches its segment list.
    let row = VortexGrid::from_rings(&[[0.0; 3], [0.0, 1.0, 0.0]], 1, 1, &[], false);
    let mut out = [[0.0; 3]];
    add_grid_induced_velocity(&[row], &[[0.5, 0.5, 0.5]], 1e-3, &mut out);
    assert_eq!(out, [[0.0; 3]]);
    let rows = 3 * BLOCK_EDGES / 2 + 5;
    let nodes: Vec<[f64; 3]> = (0..rows)
        .flat_map(|i| (0..2).map(move |j| [0.1 * i as f64, j as f64, 0.01 * (i * i) as f64]))
        .collect();
    let gamma: Vec<f64> = (0..rows - 1).map(|i| (0.01 * i as f64).cos()).collect();
    let tall = VortexGrid::from_rings(&nodes, rows, 1, &gamma, false);
    let p = [[3.0, 0.4, 0.2]];
    let (mut a, mut b) = ([[0.0; 3]], [[0.0; 3]]);
    add_grid_induced_velocity(std::slice::from_ref(&tall), &p, 1e-3, &mut a);
    add_induced_velocity(&tall.segments(), &p, 1e-3, &mut b);
    assert_close(&a, &b, 1e-13, "tall grid");
}

/// Every component of `got` within `relative` times the largest component of `expected`.
fn assert_close(got: &[[f64; 3]], expected: &[[f64; 3]], relative: f64, what: &str) {
    let scale = expected
        .iter()
        .flatten()
        .map(|v| v.abs())
        .fold(0.0, f64::max);
    for (q, (u, w)) in got.iter().zip(expected).enumerate() {
        for d in 0..3 {
            assert!(
                (u[d] - w[d]).abs() <= relative * scale,
                "{what}, point {q}: {u:?} vs {w:?}"
            );
        }
    }
}

#[test]
fn collapsed_segment_far_away_contributes_exactly_zero() {
    let mut s = SegmentSet::default();
    s.push([1.0, 2.0, 3.0], [1.0, 2.0, 3.0], 5.0);
    // At the first point |r1| |r2| - r1 . r2 rounds to about 4e3, which over TINY overflows.
    let pts = [
        [0.5426723331180123, -12277.352146640354, -2245303.449924603],
        [1.5, 2.5, 3.5],
    ];
    let mut out = [[0.0; 3]; 2];
    add_induced_velocity(&s, &pts, 1e-2, &mut out);
    assert_eq!(out, [[0.0; 3]; 2]);
}
