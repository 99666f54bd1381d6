//! Cartesian multipole moments of the source boxes: exact in the leaves, shifted up the tree.

use rayon::prelude::*;

use super::segment_ends;
use super::sources::SourceTree;
use crate::vlm::aligned::Lanes;
use crate::vlm::kernel::{on_widest_instruction_set, SegmentSet, LANES};

/// Marks a multi-index with no neighbour in the table.
pub(super) const NONE: usize = usize::MAX;

/// The multi-indices n = (nx, ny, nz) of total degree up to `order + 1`, graded (degree 0, then
/// 1, ...), with their neighbours: the terms of degree up to `order` are the moments, the rest
/// are needed for the gradient of the expansion.
pub(super) struct MultiIndices {
    /// Moments per box: the terms of degree at most the order.
    moment_count: usize,
    pub(super) exponent: Vec<[usize; 3]>,
    pub(super) degree: Vec<usize>,
    /// Index of n - e_j (NONE where n_j = 0).
    pub(super) minus_one: Vec<[usize; 3]>,
    /// Index of n - 2 e_j (NONE where n_j < 2).
    pub(super) minus_two: Vec<[usize; 3]>,
    /// Index of n + e_j, for the moments.
    pub(super) plus_one: Vec<[usize; 3]>,
    /// For the monomials h^n of degree >= 1: (index of n - e_j, j) for the first axis j with
    /// n_j > 0.
    monomial_parent: Vec<(usize, usize)>,
    /// For the moments: (index of m, index of n - m, binomial coefficient C(n, m)) for every
    /// m <= n, the terms of the shift of moments to another centre.
    shift: Vec<Vec<(usize, usize, f64)>>,
}

impl MultiIndices {
    pub(super) fn new(order: usize) -> Self {
        let mut exponent = Vec::new();
        for degree in 0..=order + 1 {
            for nx in (0..=degree).rev() {
                for ny in (0..=degree - nx).rev() {
                    exponent.push([nx, ny, degree - nx - ny]);
                }
            }
        }
        let index = multi_index;
        let step = |n: [usize; 3], j: usize, by: usize| -> usize {
            if n[j] < by {
                return NONE;
            }
            let mut m = n;
            m[j] -= by;
            index(m)
        };
        let moment_count = (order + 1) * (order + 2) * (order + 3) / 6;
        let shift = exponent[..moment_count]
            .iter()
            .map(|&n| {
                let mut terms = Vec::new();
                for mx in 0..=n[0] {
                    for my in 0..=n[1] {
                        for mz in 0..=n[2] {
                            let m = [mx, my, mz];
                            let rest = [n[0] - mx, n[1] - my, n[2] - mz];
                            let c = (0..3).map(|d| binomial(n[d], m[d])).product();
                            terms.push((index(m), index(rest), c));
                        }
                    }
                }
                terms
            })
            .collect();
        let monomial_parent = exponent[..moment_count]
            .iter()
            .map(|&n| match (0..3).find(|&j| n[j] > 0) {
                Some(j) => (step(n, j, 1), j),
                None => (NONE, 0),
            })
            .collect();
        MultiIndices {
            moment_count,
            monomial_parent,
            degree: exponent.iter().map(|n| n.iter().sum()).collect(),
            minus_one: exponent
                .iter()
                .map(|&n| std::array::from_fn(|j| step(n, j, 1)))
                .collect(),
            minus_two: exponent
                .iter()
                .map(|&n| std::array::from_fn(|j| step(n, j, 2)))
                .collect(),
            plus_one: exponent[..moment_count]
                .iter()
                .map(|&n| {
                    std::array::from_fn(|j| {
                        let mut m = n;
                        m[j] += 1;
                        index(m)
                    })
                })
                .collect(),
            shift,
            exponent,
        }
    }

    /// The monomials h^n of the moments, into `out` (one per moment term).
    #[inline]
    pub(super) fn monomials(&self, h: [f64; 3], out: &mut [f64]) {
        out[0] = 1.0;
        for t in 1..self.moment_count {
            let (parent, j) = self.monomial_parent[t];
            out[t] = out[parent] * h[j];
        }
    }
}

/// The binomial coefficient C(n, k), k <= n.
pub(super) fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |c, i| c * (n - i) as f64 / (i + 1) as f64)
}

/// The index of the multi-index `n` in the graded order of [`MultiIndices`]: the terms of lower
/// degree, then those of its degree with a larger n_x, then with its n_x and a larger n_y.
pub(super) fn multi_index(n: [usize; 3]) -> usize {
    let degree = n[0] + n[1] + n[2];
    let below = degree * (degree + 1) * (degree + 2) / 6;
    let rest = degree - n[0];
    below + rest * (rest + 1) / 2 + (rest - n[1])
}

/// Gauss-Legendre points and weights on [0, 1] exact for polynomials of degree `degree`.
fn gauss_on_unit_interval(degree: usize) -> Vec<(f64, f64)> {
    // Points on [-1, 1] with their weights, for 1 to 6 points.
    const RULES: [&[(f64, f64)]; 6] = [
        &[(0.0, 2.0)],
        &[
            (-0.577_350_269_189_625_8, 1.0),
            (0.577_350_269_189_625_8, 1.0),
        ],
        &[
            (-0.774_596_669_241_483_4, 0.555_555_555_555_555_6),
            (0.0, 0.888_888_888_888_888_8),
            (0.774_596_669_241_483_4, 0.555_555_555_555_555_6),
        ],
        &[
            (-0.861_136_311_594_052_6, 0.347_854_845_137_453_8),
            (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
            (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
            (0.861_136_311_594_052_6, 0.347_854_845_137_453_8),
        ],
        &[
            (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
            (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
            (0.0, 0.568_888_888_888_888_9),
            (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
            (0.906_179_845_938_664, 0.236_926_885_056_189_1),
        ],
        &[
            (-0.932_469_514_203_152, 0.171_324_492_379_170_4),
            (-0.661_209_386_466_264_5, 0.360_761_573_048_138_6),
            (-0.238_619_186_083_196_9, 0.467_913_934_572_691),
            (0.238_619_186_083_196_9, 0.467_913_934_572_691),
            (0.661_209_386_466_264_5, 0.360_761_573_048_138_6),
            (0.932_469_514_203_152, 0.171_324_492_379_170_4),
        ],
    ];
    let points = (degree / 2 + 1).min(RULES.len());
    RULES[points - 1]
        .iter()
        .map(|&(x, w)| (0.5 * (1.0 + x), 0.5 * w))
        .collect()
}

/// The moments about `centre` (m) of the segments `range` of `sorted`: for each moment term n,
/// sum of Gamma (B - A) times the integral along the segment of (centre - y)^n, by Gauss-Legendre
/// (exact for these polynomials).
#[cfg(test)]
pub(super) fn segment_moments(
    terms: &MultiIndices,
    sorted: &SegmentSet,
    range: std::ops::Range<usize>,
    centre: [f64; 3],
) -> Vec<[f64; 3]> {
    let count = terms.moment_count;
    let rule = gauss_on_unit_interval(terms.degree[count - 1]);
    let mut moments = vec![[0.0; 3]; count];
    let mut power = vec![0.0; count];
    add_segment_moments(
        terms,
        &rule,
        sorted,
        range,
        centre,
        &mut power,
        &mut moments,
    );
    moments
}

/// Add to `moments` the moments of `segment_moments` (the tests' reference) with the
/// Gauss-Legendre `rule`; `power` is scratch of one entry per moment term.
#[cfg(test)]
fn add_segment_moments(
    terms: &MultiIndices,
    rule: &[(f64, f64)],
    sorted: &SegmentSet,
    range: std::ops::Range<usize>,
    centre: [f64; 3],
    power: &mut [f64],
    moments: &mut [[f64; 3]],
) {
    for k in range {
        let (a, b) = segment_ends(sorted, k);
        let element: [f64; 3] = std::array::from_fn(|d| sorted.gamma[k] * (b[d] - a[d]));
        for &(t, w) in rule {
            let h = std::array::from_fn(|d| centre[d] - (a[d] + t * (b[d] - a[d])));
            terms.monomials(h, power);
            for (m, &p) in moments.iter_mut().zip(power.iter()) {
                for d in 0..3 {
                    m[d] += w * p * element[d];
                }
            }
        }
    }
}

/// Scratch of [`add_leaf_moments`], reused from leaf to leaf.
#[derive(Default)]
struct MomentLanes {
    /// The monomials at one quadrature point of each lane's segment, per term.
    power: Vec<Lanes<f64, LANES>>,
    /// Each lane's moments, per term and axis.
    sums: Vec<[Lanes<f64, LANES>; 3]>,
}

/// Add to `moments` the moments about `centre` (m) of the segments `range` of `sorted`, as
/// [`segment_moments`] defines them, with the Gauss-Legendre `rule`: eight segments at a time in
/// SIMD lanes (inlined into the caller's instruction set), each term's monomial formed and
/// accumulated in one pass, the lanes summed at the end.
#[inline(always)]
fn add_leaf_moments(
    terms: &MultiIndices,
    rule: &[(f64, f64)],
    sorted: &SegmentSet,
    range: std::ops::Range<usize>,
    centre: [f64; 3],
    scratch: &mut MomentLanes,
    moments: &mut [[f64; 3]],
) {
    const L: usize = LANES;
    let count = terms.moment_count;
    let parents = &terms.monomial_parent[..count];
    let MomentLanes { power, sums } = scratch;
    power.clear();
    power.resize(count, Lanes::splat(1.0));
    sums.clear();
    sums.resize(count, [Lanes::splat(0.0); 3]);
    for first in range.clone().step_by(L) {
        // Lanes past the range's end carry no vorticity.
        let mut start = [[0.0; L]; 3];
        let mut span = [[0.0; L]; 3];
        let mut element = [[0.0; L]; 3];
        for (l, k) in (first..range.end.min(first + L)).enumerate() {
            let (a, b) = segment_ends(sorted, k);
            for d in 0..3 {
                start[d][l] = a[d];
                span[d][l] = b[d] - a[d];
                element[d][l] = sorted.gamma[k] * span[d][l];
            }
        }
        for &(t, w) in rule {
            let h: [[f64; L]; 3] = std::array::from_fn(|d| {
                std::array::from_fn(|l| centre[d] - (start[d][l] + t * span[d][l]))
            });
            let weighted: [[f64; L]; 3] =
                std::array::from_fn(|d| std::array::from_fn(|l| w * element[d][l]));
            for (sum, e) in sums[0].iter_mut().zip(&weighted) {
                for (sum, e) in sum.0.iter_mut().zip(e) {
                    *sum += e;
                }
            }
            for m in 1..count {
                let (parent, j) = parents[m];
                let below = power[parent].0;
                let p: [f64; L] = std::array::from_fn(|l| below[l] * h[j][l]);
                power[m] = Lanes(p);
                for (sum, e) in sums[m].iter_mut().zip(&weighted) {
                    for l in 0..L {
                        sum.0[l] += p[l] * e[l];
                    }
                }
            }
        }
    }
    for (moment, sum) in moments.iter_mut().zip(sums.iter()) {
        for (value, lanes) in moment.iter_mut().zip(sum) {
            *value += lanes.0.iter().sum::<f64>();
        }
    }
}

/// The multipole moments of every source box about its centre: `moment_count` vectors per node.
pub(super) struct Moments {
    pub(super) count: usize,
    values: Vec<[f64; 3]>,
}

impl Moments {
    pub(super) fn of(sources: &SourceTree, terms: &MultiIndices) -> Self {
        let (nodes, leaves) = (&sources.boxes.nodes, &sources.boxes.leaves);
        let count = terms.moment_count;
        let mut moments = Moments {
            count,
            values: vec![[0.0; 3]; count * nodes.len()],
        };
        // Leaves from their segments, in parallel.
        let rule = gauss_on_unit_interval(terms.degree[count - 1]);
        let mut leaf_moments = vec![[0.0; 3]; count * leaves.len()];
        leaf_moments
            .par_chunks_mut(count)
            .zip(leaves.par_iter())
            .for_each_init(MomentLanes::default, |lanes, (m, &leaf)| {
                let node = &nodes[leaf];
                let (range, centre) = (node.begin..node.end, node.centre());
                on_widest_instruction_set(
                    #[inline(always)]
                    || add_leaf_moments(terms, &rule, &sources.segments, range, centre, lanes, m),
                );
            });
        for (&leaf, m) in leaves.iter().zip(leaf_moments.chunks(count)) {
            moments.values[leaf * count..(leaf + 1) * count].copy_from_slice(m);
        }
        // Parents from their children (children are numbered after their parent).
        let mut power = vec![0.0; count];
        for id in (0..nodes.len()).rev() {
            let Some(children) = nodes[id].children else {
                continue;
            };
            let c = nodes[id].centre();
            for child in children {
                let cc = nodes[child].centre();
                terms.monomials(std::array::from_fn(|d| c[d] - cc[d]), &mut power);
                for n in 0..count {
                    let mut sum = [0.0; 3];
                    for &(m, rest, binomial) in &terms.shift[n] {
                        let from = moments.values[child * count + m];
                        for d in 0..3 {
                            sum[d] += binomial * power[rest] * from[d];
                        }
                    }
                    for (total, part) in moments.values[id * count + n].iter_mut().zip(sum) {
                        *total += part;
                    }
                }
            }
        }
        moments
    }

    /// The moments of the mirror image in the plane y = 0 of the boxes' vorticity, about the
    /// reflected centres: the image has the opposite circulation on reflected segments, and
    /// (c - y)^n changes sign with n_y, so M_n becomes -(-1)^(n_y) (M_x, -M_y, M_z). Exact.
    pub(super) fn mirror_image(&self, terms: &MultiIndices) -> Self {
        let signs: Vec<[f64; 3]> = terms.exponent[..self.count]
            .iter()
            .map(|n| {
                let s = if n[1] % 2 == 0 { -1.0 } else { 1.0 };
                [s, -s, s]
            })
            .collect();
        let values = (self.values.chunks(self.count))
            .flat_map(|node| {
                node.iter()
                    .zip(&signs)
                    .map(|(m, s)| std::array::from_fn(|d| s[d] * m[d]))
            })
            .collect();
        Moments {
            count: self.count,
            values,
        }
    }

    pub(super) fn of_node(&self, node: usize) -> &[[f64; 3]] {
        &self.values[node * self.count..(node + 1) * self.count]
    }
}
