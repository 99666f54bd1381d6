//! Local expansions: the far boxes of a target leaf translated into one Taylor series about the
//! leaf's centre z (M2L), evaluated at each of its targets (L2P).
//!
//! The singular Biot-Savart law is the curl of the vector potential
//! A(x) = 1/(4 pi) sum_n a_n(x - c) M_n of a box with moments M_n about c (a_n the Taylor
//! coefficients of 1/|R|). About z, with R0 = z - c and x = z + h,
//!
//! ```text
//! a_n(R0 + h) = sum_k C(n, k) a_{n+k}(R0) h^k,   C(n, k) = prod_j (n_j + k_j)! / (n_j! k_j!),
//! A(z + h) = 1/(4 pi) sum_k h^k B_k,              B_k = sum_n C(n, k) a_{n+k}(R0) M_n,
//! v(z + h) = 1/(4 pi) sum_m h^m V_m,              V_m = sum_j (m_j + 1) e_j x B_{m+e_j},
//! ```
//!
//! truncated at total degree |n| + |k| <= `degree`: the neglected terms are those of the double
//! series in (h, y - c), of relative size ((r_leaf + r_box) / |R0|)^(degree + 1), which the
//! opening angle bounds. Every far box of a leaf adds into the same B_k, so a far box costs one
//! translation per leaf instead of one expansion per target.

use super::moments::{binomial, multi_index, Moments, MultiIndices, NONE};
use super::sources::SourceTree;
use super::{sub, TreeParameters};
use crate::vlm::aligned::Lanes;
use crate::vlm::kernel::Real;

/// Total degree of the local series beyond the degree (order + 1) that the expansion at each
/// target reached. Measured at the 1e-4 row on the solver's own wakes (`tests/treecode.rs`):
/// with one, the errors are those of that expansion or smaller (7.6e-5 on AR 8 after 100 steps,
/// against 8.8e-5); with none, 2.6e-4.
pub(super) const EXTRA_DEGREE: usize = 1;

/// One term of the translation: B_k += coefficient a_{n+k} M_n.
#[derive(Clone, Copy, Debug)]
struct Translation {
    /// Index of n (a moment).
    moment: u32,
    /// Index of n + k (a Taylor coefficient).
    coefficient: u32,
    /// C(n, k).
    binomial: f64,
}

/// The terms of the translation and of the local series, for one order of moments.
pub(super) struct LocalTerms {
    /// Multi-indices up to the series' degree: its Taylor coefficients a_m of 1/|R|, and (those
    /// of degree below it) its velocity terms h^m.
    coefficients: MultiIndices,
    /// Moments per box.
    moment_count: usize,
    /// Terms B_k of the potential (every |k| <= degree).
    potential_count: usize,
    /// The translation's terms, grouped by k: `by_potential[k]..by_potential[k + 1]`.
    translation: Vec<Translation>,
    by_potential: Vec<usize>,
    /// Velocity terms V_m (|m| < degree).
    velocity_count: usize,
}

impl LocalTerms {
    /// The terms for moments of `parameters.order` and a series of degree `order +`
    /// [`EXTRA_DEGREE`] `+ 1` (the moments' expansion at a target reaches degree `order + 1`).
    pub(super) fn new(parameters: &TreeParameters) -> Self {
        let order = parameters.order;
        let degree = order + 1 + EXTRA_DEGREE;
        let coefficients = MultiIndices::new(degree - 1);
        let count_to = |d: usize| (d + 1) * (d + 2) * (d + 3) / 6;
        let (moment_count, potential_count) = (count_to(order), count_to(degree));
        let mut translation = Vec::new();
        let mut by_potential = vec![0];
        for k in &coefficients.exponent[..potential_count] {
            let k_degree: usize = k.iter().sum();
            // B_0 adds nothing to the velocity (the gradient of a constant).
            if k_degree == 0 {
                by_potential.push(0);
                continue;
            }
            for (moment, n) in coefficients.exponent[..moment_count].iter().enumerate() {
                if k_degree + n.iter().sum::<usize>() > degree {
                    continue;
                }
                let sum = std::array::from_fn(|j| n[j] + k[j]);
                translation.push(Translation {
                    moment: moment as u32,
                    coefficient: multi_index(sum) as u32,
                    binomial: (0..3).map(|j| binomial(n[j] + k[j], k[j])).product(),
                });
            }
            by_potential.push(translation.len());
        }
        LocalTerms {
            moment_count,
            potential_count,
            translation,
            by_potential,
            velocity_count: count_to(degree - 1),
            coefficients,
        }
    }
}

/// Per-task scratch of the local series in the precision `R` with `L` far boxes in SIMD lanes,
/// reused from leaf to leaf.
pub(super) struct LocalScratch<R: Real, const L: usize> {
    /// a_m(R0) for one lane of far boxes, per term.
    coefficients: Vec<Lanes<R, L>>,
    /// The lane's moments, per term and axis.
    moments: Vec<[Lanes<R, L>; 3]>,
    /// B_k summed per lane, per term and axis.
    potential: Vec<[Lanes<R, L>; 3]>,
    /// B_k.
    sums: Vec<[f64; 3]>,
    /// V_m: the leaf's series.
    velocity: Vec<[f64; 3]>,
    /// h^m at one target.
    powers: Vec<f64>,
}

impl<R: Real, const L: usize> Default for LocalScratch<R, L> {
    fn default() -> Self {
        LocalScratch {
            coefficients: Vec::new(),
            moments: Vec::new(),
            potential: Vec::new(),
            sums: Vec::new(),
            velocity: Vec::new(),
            powers: Vec::new(),
        }
    }
}

impl LocalTerms {
    /// Start a leaf's local series in `scratch`: no far box yet. A leaf's series is
    /// [`LocalTerms::clear_series`], then [`LocalTerms::add_far_boxes`] for each source tree
    /// with far boxes, then [`LocalTerms::finish_series`] before [`LocalTerms::velocity_at`].
    #[inline(always)]
    pub(super) fn clear_series<R: Real, const L: usize>(&self, scratch: &mut LocalScratch<R, L>) {
        scratch.potential.clear();
        (scratch.potential).resize(self.potential_count, [Lanes::splat(R::ZERO); 3]);
        (scratch.moments).resize(self.moment_count, [Lanes::splat(R::ZERO); 3]);
    }

    /// Add to the local series about `centre` (m) in `scratch` the far boxes `far` of `sources`
    /// with `moments`: the translation in `R` with `L` far boxes in SIMD lanes (the precision of
    /// the leaf's sum; coordinates relative to the boxes' centres are formed in `f64`). Inlined
    /// into the caller's instruction set, like everything of a leaf's sum.
    #[inline(always)]
    pub(super) fn add_far_boxes<R: Real, const L: usize>(
        &self,
        centre: [f64; 3],
        far: &[usize],
        sources: &SourceTree,
        moments: &Moments,
        scratch: &mut LocalScratch<R, L>,
    ) {
        let LocalScratch {
            coefficients,
            moments: lane_moments,
            potential,
            ..
        } = scratch;
        for chunk in far.chunks(L) {
            // Lanes past the chunk's end repeat its last box with zero moments.
            let offsets: [[f64; 3]; L] = std::array::from_fn(|l| {
                let s = chunk[l.min(chunk.len() - 1)];
                sub(centre, sources.boxes.nodes[s].centre())
            });
            let r0: [[R; L]; 3] =
                std::array::from_fn(|d| std::array::from_fn(|l| R::of(offsets[l][d])));
            taylor_coefficients::<R, L>(&self.coefficients, r0, coefficients);
            for l in 0..L {
                let values = chunk.get(l).map(|&s| moments.of_node(s));
                for (n, lanes) in lane_moments.iter_mut().enumerate() {
                    let m = values.map_or([0.0; 3], |values| values[n]);
                    for d in 0..3 {
                        lanes[d].0[l] = R::of(m[d]);
                    }
                }
            }
            for (k, b) in potential.iter_mut().enumerate() {
                let mut sum = [[R::ZERO; L]; 3];
                for term in &self.translation[self.by_potential[k]..self.by_potential[k + 1]] {
                    let a = coefficients[term.coefficient as usize].0;
                    let (binomial, m) = (R::of(term.binomial), &lane_moments[term.moment as usize]);
                    for (sum, m) in sum.iter_mut().zip(m) {
                        for l in 0..L {
                            sum[l] = (binomial * a[l]).mul_add(m.0[l], sum[l]);
                        }
                    }
                }
                for (b, sum) in b.iter_mut().zip(&sum) {
                    for (b, sum) in b.0.iter_mut().zip(sum) {
                        *b += *sum;
                    }
                }
            }
        }
    }

    /// The series' terms from the far boxes added since [`LocalTerms::clear_series`]: the lanes
    /// summed in `f64`, for [`LocalTerms::velocity_at`].
    #[inline(always)]
    pub(super) fn finish_series<R: Real, const L: usize>(&self, scratch: &mut LocalScratch<R, L>) {
        let LocalScratch {
            potential,
            sums,
            velocity,
            ..
        } = scratch;
        // B summed over the lanes, then V_m = sum_j (m_j + 1) e_j x B_{m + e_j}.
        sums.clear();
        sums.extend(potential.iter().map(|b| -> [f64; 3] {
            std::array::from_fn(|d| b[d].0.iter().map(|b| b.to_f64()).sum())
        }));
        velocity.clear();
        velocity.extend((0..self.velocity_count).map(|m| {
            let e = self.coefficients.exponent[m];
            let [bx, by, bz] = self.coefficients.plus_one[m].map(|k| sums[k]);
            let f = |j: usize| (e[j] + 1) as f64;
            // e_x x B = (0, -B_z, B_y), e_y x B = (B_z, 0, -B_x), e_z x B = (-B_y, B_x, 0).
            [
                f(1) * by[2] - f(2) * bz[1],
                f(2) * bz[0] - f(0) * bx[2],
                f(0) * bx[1] - f(1) * by[0],
            ]
        }));
    }

    /// The series of the last [`LocalTerms::finish_series`] at `h` = target - centre (m): the far
    /// boxes' velocity there, without 1 / (4 pi).
    #[inline(always)]
    pub(super) fn velocity_at<R: Real, const L: usize>(
        &self,
        h: [f64; 3],
        scratch: &mut LocalScratch<R, L>,
    ) -> [f64; 3] {
        let LocalScratch {
            velocity, powers, ..
        } = scratch;
        powers.resize(self.velocity_count, 0.0);
        self.coefficients.monomials(h, powers);
        let mut v = [0.0; 3];
        for (p, term) in powers.iter().zip(velocity.iter()) {
            for d in 0..3 {
                v[d] = p.mul_add(term[d], v[d]);
            }
        }
        v
    }
}

/// The Taylor coefficients a_n of 1/|R| at L points `r` (m, per axis and lane), for every term
/// of `terms`, into `a` (one lane per term): a_0 = 1/|R| and the recurrence
/// a_n = -((2|n| - 1) sum_j R_j a_{n - e_j} + (|n| - 1) sum_j a_{n - 2 e_j}) / (|n| |R|^2).
#[inline(always)]
pub(super) fn taylor_coefficients<R: Real, const L: usize>(
    terms: &MultiIndices,
    r: [[R; L]; 3],
    a: &mut Vec<Lanes<R, L>>,
) {
    let count = terms.exponent.len();
    a.resize(count, Lanes::splat(R::ZERO));
    let mut inv_r2 = [R::ZERO; L];
    for l in 0..L {
        let r2 = r[2][l].mul_add(r[2][l], r[1][l].mul_add(r[1][l], r[0][l] * r[0][l]));
        inv_r2[l] = R::of(1.0) / r2;
        a[0].0[l] = inv_r2[l].sqrt();
    }
    for t in 1..count {
        let k = terms.degree[t] as f64;
        let (c1, c2) = (R::of(-(2.0 * k - 1.0) / k), R::of(-(k - 1.0) / k));
        let (done, rest) = a.split_at_mut(t);
        let lanes = |m: usize| -> &[R; L] { &done[m].0 };
        let mut s1 = [R::ZERO; L];
        let mut s2 = [R::ZERO; L];
        for (j, r) in r.iter().enumerate() {
            let m = terms.minus_one[t][j];
            if m != NONE {
                let below = lanes(m);
                for l in 0..L {
                    s1[l] = r[l].mul_add(below[l], s1[l]);
                }
            }
            let m = terms.minus_two[t][j];
            if m != NONE {
                let below = lanes(m);
                for l in 0..L {
                    s2[l] += below[l];
                }
            }
        }
        for (l, value) in rest[0].0.iter_mut().enumerate() {
            *value = c1.mul_add(s1[l], c2 * s2[l]) * inv_r2[l];
        }
    }
}
