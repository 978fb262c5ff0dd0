//! Non-dominated sorting under constraint domination, and crowding distance.
//!
//! # Domination
//!
//! For minimisation, $a$ *dominates* $b$ when $a_m \le b_m$ for every objective and
//! $a_m < b_m$ for at least one. With constraints (Deb et al. 2002, Sec. VI), $a$
//! *constraint-dominates* $b$ when
//!
//! 1. both are feasible ($\mathrm{CV} = 0$) and $a$ dominates $b$, or
//! 2. $a$ is feasible and $b$ is not, or
//! 3. both are infeasible and $\mathrm{CV}(a) < \mathrm{CV}(b)$.
//!
//! # Ranks
//!
//! Rank 0 is the set of individuals no other constraint-dominates; rank $k$ the
//! non-dominated set once ranks $0..k$ are removed. The ranks are unique; this module
//! computes them with the *efficient non-dominated sort, sequential search* (ENS-SS: Zhang,
//! Tian, Cheng & Jin, IEEE TEC 19(2), 2015) for the feasible individuals - sort
//! lexicographically, then put each individual into the first front none of whose members
//! dominates it - which gives the same ranks as Deb's $O(MN^2)$ fast non-dominated sort
//! (Deb et al. 2002, Sec. III-A; the unit tests check the two agree) in far fewer
//! comparisons (with two objectives, a binary search over the fronts: $O(N \log N)$).
//! Infeasible individuals follow all feasible fronts, one front per distinct
//! violation in increasing order (rule 3); failed evaluations ($\mathrm{CV} = \infty$) share
//! the last front.
//!
//! # Crowding distance
//!
//! As Deb's C code (NSGA-II v1.1.6, `crowddist.c`): within one front, for each objective
//! sort the members; the two boundary members get $+\infty$; every other member $i$ adds
//! $(f_m^{(i+1)} - f_m^{(i-1)}) / (f_m^{\max} - f_m^{\min})$ (nothing when the range is 0);
//! the finite sums are divided by the number of objectives $M$. Fronts of one or two members
//! are all $+\infty$. Ties in an objective are ordered by index, so the result is
//! deterministic.
//!
//! ```
//! use optim_nsga2::sorting::{crowding_distances, non_dominated_ranks};
//! let f = [[1.0, 4.0], [2.0, 2.0], [4.0, 1.0], [3.0, 3.0]];
//! assert_eq!(non_dominated_ranks(&f, None).unwrap(), vec![0, 0, 0, 1]);
//! let d = crowding_distances(&f[..3]).unwrap();
//! assert_eq!(d[0], f64::INFINITY);
//! assert_eq!(d[1], (3.0 / 3.0 + 3.0 / 3.0) / 2.0);
//! ```

use std::cmp::Ordering;

use crate::error::{Error, Result};

/// `true` when `a` dominates `b` (minimisation): no objective worse, at least one better.
#[inline]
pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    let mut strictly = false;
    for (x, y) in a.iter().zip(b) {
        if x > y {
            return false;
        }
        if x < y {
            strictly = true;
        }
    }
    strictly
}

/// `true` when `(fa, cva)` constraint-dominates `(fb, cvb)` (module docs, rules 1-3);
/// `cva`, `cvb` are total constraint violations (0 = feasible).
#[inline]
pub fn constrained_dominates(fa: &[f64], cva: f64, fb: &[f64], cvb: f64) -> bool {
    match (cva == 0.0, cvb == 0.0) {
        (true, true) => dominates(fa, fb),
        (true, false) => true,
        (false, true) => false,
        (false, false) => cva < cvb,
    }
}

/// Lexicographic order of finite objective vectors (`-0.0 == 0.0`, as in [`dominates`]).
#[inline]
fn lex_cmp(a: &[f64], b: &[f64]) -> Ordering {
    for (x, y) in a.iter().zip(b) {
        match x.partial_cmp(y) {
            Some(Ordering::Equal) | None => {}
            Some(o) => return o,
        }
    }
    Ordering::Equal
}

/// Reusable scratch for sorting and crowding a population of flat objective rows.
#[derive(Debug, Default)]
pub(crate) struct Sorter {
    order: Vec<usize>,
    /// Members of each front; only the first `n_fronts` are in use.
    fronts: Vec<Vec<usize>>,
    n_fronts: usize,
    crowd_order: Vec<usize>,
}

impl Sorter {
    /// The fronts of the last [`Sorter::sort`], best first.
    pub(crate) fn fronts(&self) -> &[Vec<usize>] {
        &self.fronts[..self.n_fronts]
    }

    fn new_front(&mut self) -> usize {
        if self.n_fronts == self.fronts.len() {
            self.fronts.push(Vec::new());
        }
        self.n_fronts += 1;
        self.n_fronts - 1
    }

    /// Ranks individuals `0..cv.len()` with objective rows `f[i*m..(i+1)*m]` (finite for
    /// every feasible individual) and violations `cv` (>= 0, may be `inf`) into `rank`.
    pub(crate) fn sort(&mut self, f: &[f64], m: usize, cv: &[f64], rank: &mut [usize]) {
        let n = cv.len();
        for front in &mut self.fronts {
            front.clear();
        }
        self.n_fronts = 0;
        let obj = |i: usize| &f[i * m..(i + 1) * m];

        // Feasible individuals: ENS-SS.
        self.order.clear();
        self.order.extend((0..n).filter(|&i| cv[i] == 0.0));
        self.order
            .sort_unstable_by(|&a, &b| lex_cmp(obj(a), obj(b)).then(a.cmp(&b)));
        for idx in 0..self.order.len() {
            let p = self.order[idx];
            let fp = obj(p);
            let k = if m == 2 {
                // Two objectives: within a front (inserted in lexicographic order) f2 does not
                // increase, so its last member L has the smallest f2, and some member
                // dominates p iff L does (L2 < p2, or L2 == p2 and L1 < p1). A front that
                // dominates p is preceded only by fronts that do: binary search.
                self.fronts[..self.n_fronts].partition_point(|front| {
                    front.last().is_some_and(|&l| {
                        let (l1, l2) = (f[2 * l], f[2 * l + 1]);
                        l2 < fp[1] || (l2 == fp[1] && l1 < fp[0])
                    })
                })
            } else {
                // Members of a front were inserted in lexicographic order; the last ones are
                // the likeliest to dominate `p`, so search backwards (Zhang et al. 2015,
                // Sec. III-B).
                (0..self.n_fronts)
                    .find(|&k| !self.fronts[k].iter().rev().any(|&q| dominates(obj(q), fp)))
                    .unwrap_or(self.n_fronts)
            };
            if k == self.n_fronts {
                self.new_front();
            }
            self.fronts[k].push(p);
            rank[p] = k;
        }

        // Infeasible individuals: one front per distinct violation, increasing.
        self.order.clear();
        self.order.extend((0..n).filter(|&i| cv[i] != 0.0));
        self.order
            .sort_unstable_by(|&a, &b| cv[a].total_cmp(&cv[b]).then(a.cmp(&b)));
        let mut previous = None;
        for idx in 0..self.order.len() {
            let p = self.order[idx];
            if previous != Some(cv[p]) {
                self.new_front();
                previous = Some(cv[p]);
            }
            let k = self.n_fronts - 1;
            self.fronts[k].push(p);
            rank[p] = k;
        }
    }

    /// Crowding distances of front `k` of the last sort, written into `dist` (indexed like
    /// the population).
    pub(crate) fn crowd_front(&mut self, k: usize, f: &[f64], m: usize, dist: &mut [f64]) {
        let front = std::mem::take(&mut self.fronts[k]);
        crowding_into(&front, f, m, dist, &mut self.crowd_order);
        self.fronts[k] = front;
    }
}

/// Crowding distance of the members `front` (module docs), into `dist[i]` for `i` in
/// `front`. `order` is scratch. A front with a non-finite objective (failed evaluations) gets
/// distance 0 throughout.
pub(crate) fn crowding_into(
    front: &[usize],
    f: &[f64],
    m: usize,
    dist: &mut [f64],
    order: &mut Vec<usize>,
) {
    let l = front.len();
    let obj = |i: usize, o: usize| f[i * m + o];
    if front
        .iter()
        .any(|&i| f[i * m..(i + 1) * m].iter().any(|v| !v.is_finite()))
    {
        for &i in front {
            dist[i] = 0.0;
        }
        return;
    }
    if l <= 2 {
        for &i in front {
            dist[i] = f64::INFINITY;
        }
        return;
    }
    for &i in front {
        dist[i] = 0.0;
    }
    order.clear();
    for o in 0..m {
        let start = order.len();
        order.extend_from_slice(front);
        order[start..].sort_unstable_by(|&a, &b| obj(a, o).total_cmp(&obj(b, o)).then(a.cmp(&b)));
        dist[order[start]] = f64::INFINITY;
        dist[order[start + l - 1]] = f64::INFINITY;
    }
    for o in 0..m {
        let s = &order[o * l..(o + 1) * l];
        let range = obj(s[l - 1], o) - obj(s[0], o);
        if range == 0.0 {
            continue;
        }
        for j in 1..l - 1 {
            let i = s[j];
            if dist[i] != f64::INFINITY {
                dist[i] += (obj(s[j + 1], o) - obj(s[j - 1], o)) / range;
            }
        }
    }
    for &i in front {
        if dist[i] != f64::INFINITY {
            dist[i] /= m as f64;
        }
    }
}

/// Flattens objective vectors after checking they share one length and are finite.
fn flatten<P: AsRef<[f64]>>(objectives: &[P]) -> Result<(Vec<f64>, usize)> {
    let m = objectives.first().map_or(0, |p| p.as_ref().len());
    let mut flat = Vec::with_capacity(m * objectives.len());
    for p in objectives {
        let p = p.as_ref();
        core_math::error::check_len("objective vector", m, p.len())?;
        core_math::error::check_finite("objectives", p)?;
        flat.extend_from_slice(p);
    }
    if m == 0 && !objectives.is_empty() {
        return Err(Error::Math(core_math::Error::InvalidInput(
            "objective vectors are empty".into(),
        )));
    }
    Ok((flat, m))
}

/// Non-dominated rank (0 = first front) of every point under constraint domination.
///
/// `violations` are the total constraint violations ($\ge 0$, `inf` allowed); `None` means
/// all feasible. Errors: vectors of different lengths, non-finite objectives, a violation
/// that is negative or NaN, `violations` of the wrong length.
pub fn non_dominated_ranks<P: AsRef<[f64]>>(
    objectives: &[P],
    violations: Option<&[f64]>,
) -> Result<Vec<usize>> {
    let (flat, m) = flatten(objectives)?;
    let n = objectives.len();
    let cv = match violations {
        Some(v) => {
            core_math::error::check_len("violations", n, v.len())?;
            if let Some(index) = v.iter().position(|c| c.is_nan() || *c < 0.0) {
                return Err(Error::Math(core_math::Error::InvalidParameter {
                    name: "violation",
                    value: v[index],
                    reason: "must be >= 0 (inf allowed)",
                }));
            }
            v.to_vec()
        }
        None => vec![0.0; n],
    };
    let mut rank = vec![0; n];
    Sorter::default().sort(&flat, m, &cv, &mut rank);
    Ok(rank)
}

/// Crowding distance of every point, all points taken as one front (module docs).
///
/// Errors: vectors of different lengths or non-finite objectives.
pub fn crowding_distances<P: AsRef<[f64]>>(objectives: &[P]) -> Result<Vec<f64>> {
    let (flat, m) = flatten(objectives)?;
    let front: Vec<usize> = (0..objectives.len()).collect();
    let mut dist = vec![0.0; objectives.len()];
    crowding_into(&front, &flat, m, &mut dist, &mut Vec::new());
    Ok(dist)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Deb's fast non-dominated sort (Deb et al. 2002, Sec. III-A), literally: the reference
    /// the ENS-SS implementation must agree with.
    fn deb_fast_non_dominated_sort(f: &[Vec<f64>], cv: &[f64]) -> Vec<usize> {
        let n = f.len();
        let mut s: Vec<Vec<usize>> = vec![Vec::new(); n];
        let mut count = vec![0usize; n];
        let mut rank = vec![0usize; n];
        let mut current = Vec::new();
        for p in 0..n {
            for q in 0..n {
                if constrained_dominates(&f[p], cv[p], &f[q], cv[q]) {
                    s[p].push(q);
                } else if constrained_dominates(&f[q], cv[q], &f[p], cv[p]) {
                    count[p] += 1;
                }
            }
            if count[p] == 0 {
                current.push(p);
            }
        }
        let mut k = 0;
        while !current.is_empty() {
            let mut next = Vec::new();
            for &p in &current {
                rank[p] = k;
                for &q in &s[p] {
                    count[q] -= 1;
                    if count[q] == 0 {
                        next.push(q);
                    }
                }
            }
            current = next;
            k += 1;
        }
        rank
    }

    #[test]
    fn domination_basics() {
        assert!(dominates(&[1.0, 2.0], &[1.0, 3.0]));
        assert!(
            !dominates(&[1.0, 2.0], &[1.0, 2.0]),
            "equal points do not dominate"
        );
        assert!(!dominates(&[0.0, 3.0], &[1.0, 2.0]));
        assert!(!dominates(&[-0.0], &[0.0]));
        // Constraint domination, rules 1-3.
        assert!(
            constrained_dominates(&[9.0], 0.0, &[1.0], 0.1),
            "feasible beats infeasible"
        );
        assert!(!constrained_dominates(&[1.0], 0.1, &[9.0], 0.0));
        assert!(
            constrained_dominates(&[9.0], 0.1, &[1.0], 0.2),
            "smaller violation wins"
        );
        assert!(
            !constrained_dominates(&[1.0], 0.2, &[1.0], 0.2),
            "equal violation: neither"
        );
        assert!(!constrained_dominates(
            &[1.0],
            f64::INFINITY,
            &[1.0],
            f64::INFINITY
        ));
        assert!(constrained_dominates(&[1.0], 5.0, &[1.0], f64::INFINITY));
    }

    /// Hand-checked example (worked on paper, minimisation of two objectives):
    ///
    /// ```text
    ///  i  f1  f2  cv   dominated by           rank
    ///  0   1   5   0   -                       0
    ///  1   2   3   0   -                       0
    ///  2   4   1   0   -                       0
    ///  3   3   4   0   1                       1
    ///  4   4   4   0   1, 3                    2
    ///  5   2   3   0   - (duplicate of 1)      0
    ///  6   5   5   0   0-5                     3
    ///  7   0   0   2   all feasible            4
    ///  8   0   0   1   all feasible            4 (violation 1 < 2, so 7 is rank 5)
    ///  9   0   0  inf  everything              6
    /// ```
    /// so 7 has rank 5. Crowding of front 0 = {0, 1, 2, 5}: f1 sorted 0(1), 1(2), 5(2), 2(4),
    /// range 3; f2 sorted 2(1), 1(3), 5(3), 0(5), range 4. Boundaries 0 and 2 are infinite.
    /// Member 1 (f1 neighbours 0 and 5: (2 - 1)/3; f2 neighbours 2 and 5: (3 - 1)/4) gets
    /// (1/3 + 1/2)/2 = 5/12; member 5 (f1: (4 - 2)/3; f2: (5 - 3)/4) gets (2/3 + 1/2)/2 = 7/12.
    #[test]
    fn hand_checked_ranks_and_crowding() {
        let f = [
            [1.0, 5.0],
            [2.0, 3.0],
            [4.0, 1.0],
            [3.0, 4.0],
            [4.0, 4.0],
            [2.0, 3.0],
            [5.0, 5.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
        ];
        let cv = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0, 1.0, f64::INFINITY];
        let ranks = non_dominated_ranks(&f, Some(&cv)).unwrap();
        assert_eq!(ranks, vec![0, 0, 0, 1, 2, 0, 3, 5, 4, 6]);
        let front = [f[0], f[1], f[2], f[5]];
        let d = crowding_distances(&front).unwrap();
        assert_eq!(d[0], f64::INFINITY);
        assert_eq!(d[2], f64::INFINITY);
        // Exact up to the rounding of two divisions and one sum: 4 ulp.
        approx::assert_relative_eq!(d[1], 5.0 / 12.0, max_relative = 4.0 * f64::EPSILON);
        approx::assert_relative_eq!(d[3], 7.0 / 12.0, max_relative = 4.0 * f64::EPSILON);
    }

    #[test]
    fn small_fronts_are_infinite_and_flat_objectives_add_nothing() {
        assert_eq!(
            crowding_distances(&[[1.0, 2.0]]).unwrap(),
            vec![f64::INFINITY]
        );
        assert_eq!(
            crowding_distances(&[[1.0, 2.0], [2.0, 1.0]]).unwrap(),
            vec![f64::INFINITY; 2]
        );
        // Second objective constant: only f1 contributes to the middle point, whose
        // neighbours span the whole range: (4 - 1)/(4 - 1), divided by M = 2.
        let d = crowding_distances(&[[1.0, 7.0], [2.0, 7.0], [4.0, 7.0]]).unwrap();
        assert_eq!(d[1], 0.5);
        let empty: [[f64; 2]; 0] = [];
        assert!(crowding_distances(&empty).unwrap().is_empty());
    }

    #[test]
    fn bad_inputs_are_errors() {
        assert!(non_dominated_ranks(&[vec![1.0], vec![1.0, 2.0]], None).is_err());
        assert!(non_dominated_ranks(&[[f64::NAN, 1.0]], None).is_err());
        assert!(non_dominated_ranks(&[[1.0, 1.0]], Some(&[-1.0])).is_err());
        assert!(non_dominated_ranks(&[[1.0, 1.0]], Some(&[f64::NAN])).is_err());
        assert!(non_dominated_ranks(&[[1.0, 1.0]], Some(&[0.0, 0.0])).is_err());
        assert!(crowding_distances(&[[1.0, f64::INFINITY]]).is_err());
    }

    fn points() -> impl Strategy<Value = (Vec<Vec<f64>>, Vec<f64>)> {
        (1usize..4, 1usize..40).prop_flat_map(|(m, n)| {
            (
                // Small integer grid: many ties and duplicates, the hard cases.
                prop::collection::vec(prop::collection::vec((0i32..6).prop_map(f64::from), m), n),
                prop::collection::vec(
                    prop_oneof![
                        4 => Just(0.0),
                        1 => (1i32..3).prop_map(f64::from),
                        1 => Just(f64::INFINITY)
                    ],
                    n,
                ),
            )
        })
    }

    proptest! {
        /// The ranks equal Deb's fast non-dominated sort, and obey the definition: no two
        /// points of one rank dominate each other, and every point of rank k > 0 is
        /// constraint-dominated by some point of rank k - 1.
        #[test]
        fn ranks_match_deb_and_definition((f, cv) in points()) {
            let ranks = non_dominated_ranks(&f, Some(&cv)).unwrap();
            prop_assert_eq!(&ranks, &deb_fast_non_dominated_sort(&f, &cv));
            for p in 0..f.len() {
                for q in 0..f.len() {
                    if ranks[p] == ranks[q] {
                        prop_assert!(!constrained_dominates(&f[p], cv[p], &f[q], cv[q]));
                    }
                }
                if ranks[p] > 0 {
                    prop_assert!((0..f.len()).any(|q| ranks[q] + 1 == ranks[p]
                        && constrained_dominates(&f[q], cv[q], &f[p], cv[p])));
                }
            }
        }

        /// Crowding: the extreme points of each objective are infinite, the others lie in
        /// [0, 1] (each objective adds at most 1, the sum is divided by M), and the result
        /// does not depend on the order the points are given in.
        #[test]
        fn crowding_properties(
            f in (1usize..4).prop_flat_map(|m| prop::collection::vec(
                prop::collection::vec(-10.0f64..10.0, m), 3..30)),
            seed in any::<u64>(),
        ) {
            let d = crowding_distances(&f).unwrap();
            let m = f[0].len();
            for o in 0..m {
                let lo = f.iter().map(|p| p[o]).fold(f64::INFINITY, f64::min);
                let hi = f.iter().map(|p| p[o]).fold(f64::NEG_INFINITY, f64::max);
                prop_assert!(f.iter().zip(&d).any(|(p, &di)| p[o] == lo && di == f64::INFINITY));
                prop_assert!(f.iter().zip(&d).any(|(p, &di)| p[o] == hi && di == f64::INFINITY));
            }
            for &di in &d {
                prop_assert!(di == f64::INFINITY || (0.0..=1.0 + 1e-12).contains(&di));
            }
            // Permutation invariance (continuous values: ties have probability ~0).
            let mut perm: Vec<usize> = (0..f.len()).collect();
            core_math::rng::RandomStream::new(seed, 0).shuffle(&mut perm);
            let g: Vec<Vec<f64>> = perm.iter().map(|&i| f[i].clone()).collect();
            let dg = crowding_distances(&g).unwrap();
            for (k, &i) in perm.iter().enumerate() {
                prop_assert_eq!(dg[k].to_bits(), d[i].to_bits());
            }
        }
    }
}
