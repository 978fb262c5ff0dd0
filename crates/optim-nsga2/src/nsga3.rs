//! NSGA-III survival: normalisation by the ideal point and the hyperplane of the extreme
//! points, association with reference directions, and niching (Deb & Jain, "An
//! evolutionary many-objective optimization algorithm using reference-point-based
//! nondominated sorting approach, Part I", IEEE TEC 18(4), 577-601, 2014), with the
//! fallbacks of pymoo 0.6.2's `NSGA3` (`pymoo/algorithms/moo/nsga3.py`).
//!
//! Selected by [`Algorithm::Nsga3`](crate::settings::Algorithm) in the settings; the rest of
//! the run - SBX and polynomial mutation, duplicate elimination, parallel evaluation,
//! checkpoints, termination - is the NSGA-II loop of [`algorithm`](crate::algorithm).
//!
//! # One generation
//!
//! 1. **Mating selection** (pymoo's `comp_by_cv_then_random`; Deb & Jain pick parents at
//!    random): binary tournaments over successive random permutations as in NSGA-II, but a
//!    pair of feasible contestants is decided by a fair coin - rank and crowding play no
//!    part; otherwise the smaller constraint violation wins (a coin on ties).
//! 2. **Variation and evaluation** as NSGA-II. pymoo's and Deb & Jain's NSGA-III use SBX
//!    with $p_c = 1$, $\eta_c = 30$ (set `crossover_probability = 1.0`,
//!    `crossover_eta = 30.0`; the crate's defaults stay NSGA-II's). pymoo's polynomial
//!    mutation `PM(eta=20)` mutates a child with probability 0.9, then each variable with
//!    $1/n$: `mutation_individual_probability = 0.9` (the crate's default 1 mutates every
//!    child, as Deb's NSGA-II code).
//! 3. **Survival** of $N$ from $R_t = P_t \cup Q_t$: the non-dominated fronts $F_1, F_2,
//!    \dots$ under constraint domination ([`sorting`](crate::sorting)) enter whole while they
//!    fit; $S_t = F_1 \cup \dots \cup F_l$ is the first union of at least $N$. When $F_l$ is
//!    an infeasible front (all feasible designs fit), it is cut in population order (its
//!    members share one violation). Otherwise:
//!
//!    - **Normalisation** ([`hyperplane_normalisation`]). Ideal point
//!      $z^*_i = \min f_i$ over the feasible members of $R_t$. Extreme point of axis $j$:
//!      the first-front member minimising the achievement scalarising function
//!      $\mathrm{ASF}_j(f) = \max_i (f_i - z^*_i)\, w_{ji}$ with $w_{jj} = 1$ and
//!      $w_{ji} = 10^6$ otherwise, where translated values below $10^{-3}$ count as 0
//!      (pymoo). The hyperplane through the $M$ extreme points $E$ (rows $e_j - z^*$)
//!      has $E\,\pi = \mathbf 1$ and intercepts $a_i = 1/\pi_i$; nadir $z^{nad} = z^* + a$,
//!      capped at the worst value of $R_t$'s feasible members. **Fallbacks** (pymoo): if
//!      $E$ is singular, $E\pi \ne \mathbf 1$ (numpy's `allclose`), or an intercept is
//!      $\le 10^{-6}$, the nadir is the worst point of the first front; then every
//!      objective whose range $z^{nad}_i - z^*_i \le 10^{-6}$ takes the worst value of the
//!      feasible members of $R_t$. Normalised objectives $\tilde f_i = (f_i - z^*_i) /
//!      (z^{nad}_i - z^*_i)$ (a zero range becomes $10^{-12}$).
//!    - **Association** ([`associate`]): each member of $S_t$ joins the reference
//!      direction $w$ of least perpendicular distance $d^\perp(\tilde f, w) =
//!      \lVert \tilde f - (\tilde f \cdot w / \lVert w \rVert^2)\, w \rVert$ (the first on
//!      ties).
//!    - **Niching** ([`niching`]): $\rho_j$ counts the members of $F_1 \dots F_{l-1}$ in
//!      niche $j$. While survivors are missing: among the niches that still have
//!      unselected members of $F_l$, take those of least $\rho_j$ in random order (at most
//!      as many as are missing); for each, when $\rho_j = 0$ the member of $F_l$ nearest
//!      to $w_j$, else a random one, survives and $\rho_j$ grows by one. This is pymoo's
//!      batch form of Deb & Jain's one-niche-at-a-time loop.
//!
//! # Deviation from pymoo: no memory between generations
//!
//! pymoo keeps the ideal point, the worst point and the extreme points of all earlier
//! generations. Here they are those of $R_t$ alone (Deb & Jain compute the extreme points
//! from $S_t$ of each generation; the ideal point is over all generations in their text).
//! The reason is the house promise that a [`Checkpoint`](crate::Checkpoint) - the
//! population and the counters - continues a run bit for bit: a memory would have to be in
//! the checkpoint format. The effect measured with pymoo itself (its `NSGA3` with the
//! memory reset every generation, 11 seeds, `docs/validation/optimisation.md`) is within its
//! seed-to-seed spread on DTLZ1 and DTLZ2.
//!
//! # Randomness
//!
//! The niching of generation $t$ draws from the stream `[t, 0, PURPOSE_NICHING]` of the
//! seed, the tournaments from the NSGA-II selection stream: the result depends on the seed
//! alone, whatever the number of threads.
//!
//! ```
//! use optim_nsga2::{Nsga2, Nsga2Settings, indicators::igd};
//! use optim_nsga2::settings::{Algorithm, ReferenceDirectionSettings};
//! use optim_nsga2::problems::{TestProblem, TestProblemKind};
//! let settings = Nsga2Settings {
//!     algorithm: Algorithm::Nsga3,
//!     reference_directions: Some(ReferenceDirectionSettings::das_dennis(6)), // 28 directions
//!     population_size: 28,
//!     crossover_probability: 1.0,
//!     crossover_eta: 30.0,
//!     max_generations: Some(150),
//!     ..Default::default()
//! };
//! let result = Nsga2::new(settings.check()?).run(&TestProblem::new(TestProblemKind::Dtlz2))?;
//! // DTLZ2's front is the unit sphere's positive octant
//! let front = result.front_objectives();
//! assert!(front.iter().all(|f| (f.iter().map(|v| v * v).sum::<f64>().sqrt() - 1.0) < 0.05));
//! # Ok::<(), optim_nsga2::Error>(())
//! ```

use core_math::rng::RandomStream;

use crate::decision::Normalisation;

/// Translated objectives below this count as 0 in the extreme-point ASF (pymoo).
const ASF_ZERO: f64 = 1e-3;
/// Off-axis weight of the extreme-point ASF (pymoo, Deb & Jain's $10^{-6}$ inverted).
const ASF_WEIGHT: f64 = 1e6;
/// Smallest admissible intercept and objective range (pymoo).
const MIN_RANGE: f64 = 1e-6;
/// A zero range in the normalisation (pymoo).
const ZERO_RANGE: f64 = 1e-12;

/// The normalisation of one survival with the way its nadir point was found.
#[derive(Debug, Clone, PartialEq)]
pub struct Hyperplane {
    /// The ideal point $z^*$ and the nadir point $z^{nad}$ the objectives are normalised
    /// by (module docs).
    pub normalisation: Normalisation,
    /// The extreme point of each axis (one objective vector per objective).
    pub extreme_points: Vec<Vec<f64>>,
    /// `true` when the nadir point came from the hyperplane's intercepts, `false` when it
    /// fell back to the worst point of the first front.
    pub from_intercepts: bool,
}

/// The ideal point, extreme points and nadir point of a survival (module docs,
/// "Normalisation"): `feasible` are the objective vectors of the feasible members of
/// $R_t$, `first_front` those of its first front (a non-empty subset). Inputs are finite
/// (the engine passes feasible individuals only).
pub fn hyperplane_normalisation(feasible: &[&[f64]], first_front: &[&[f64]]) -> Hyperplane {
    let m = first_front.first().map_or(0, |f| f.len());
    let fold = |set: &[&[f64]], init: f64, pick: fn(f64, f64) -> f64| -> Vec<f64> {
        (0..m)
            .map(|i| set.iter().map(|f| f[i]).fold(init, pick))
            .collect()
    };
    let ideal = fold(feasible, f64::INFINITY, f64::min);
    let worst = fold(feasible, f64::NEG_INFINITY, f64::max);
    let worst_of_front = fold(first_front, f64::NEG_INFINITY, f64::max);

    let extreme_points: Vec<Vec<f64>> = (0..m)
        .map(|j| {
            let asf = |f: &[f64]| {
                (0..m)
                    .map(|i| {
                        let t = f[i] - ideal[i];
                        let t = if t < ASF_ZERO { 0.0 } else { t };
                        t * if i == j { 1.0 } else { ASF_WEIGHT }
                    })
                    .fold(f64::NEG_INFINITY, f64::max)
            };
            let mut best = 0;
            let mut best_value = f64::INFINITY;
            for (k, f) in first_front.iter().enumerate() {
                let v = asf(f);
                if v < best_value {
                    best = k;
                    best_value = v;
                }
            }
            first_front[best].to_vec()
        })
        .collect();

    let mut nadir = None;
    let e: Vec<Vec<f64>> = extreme_points
        .iter()
        .map(|p| p.iter().zip(&ideal).map(|(a, b)| a - b).collect())
        .collect();
    if let Some(plane) = solve(&e, &vec![1.0; m]) {
        let intercepts: Vec<f64> = plane.iter().map(|p| 1.0 / p).collect();
        // numpy.allclose(E @ plane, 1): |a - b| <= 1e-8 + 1e-5 |b|
        let consistent = e.iter().all(|row| {
            let a: f64 = row.iter().zip(&plane).map(|(x, y)| x * y).sum();
            (a - 1.0).abs() <= 1e-8 + 1e-5
        });
        if consistent && intercepts.iter().all(|&a| a > MIN_RANGE) {
            nadir = Some(
                (0..m)
                    .map(|i| (ideal[i] + intercepts[i]).min(worst[i]))
                    .collect::<Vec<f64>>(),
            );
        }
    }
    let from_intercepts = nadir.is_some();
    let mut nadir = nadir.unwrap_or(worst_of_front);
    for i in 0..m {
        let range = nadir[i] - ideal[i];
        // a NaN from a degenerate plane counts as too small
        if range.is_nan() || range <= MIN_RANGE {
            nadir[i] = worst[i];
        }
    }
    Hyperplane {
        normalisation: Normalisation { ideal, nadir },
        extreme_points,
        from_intercepts,
    }
}

/// Solves the small dense system $A x = b$ by Gaussian elimination with partial pivoting
/// (as LAPACK's `gesv` behind `numpy.linalg.solve`); `None` when a pivot is exactly 0 or
/// the result is not finite (numpy raises `LinAlgError` for an exactly singular matrix).
fn solve(a: &[Vec<f64>], b: &[f64]) -> Option<Vec<f64>> {
    let n = b.len();
    let mut m: Vec<Vec<f64>> = a
        .iter()
        .zip(b)
        .map(|(row, &bi)| {
            let mut r = row.clone();
            r.push(bi);
            r
        })
        .collect();
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))?;
        if m[pivot][col] == 0.0 || !m[pivot][col].is_finite() {
            return None;
        }
        m.swap(col, pivot);
        let (top, bottom) = m.split_at_mut(col + 1);
        let pivot_row = &top[col];
        for row in bottom.iter_mut() {
            let factor = row[col] / pivot_row[col];
            if factor != 0.0 {
                for (x, p) in row[col..].iter_mut().zip(&pivot_row[col..]) {
                    *x -= factor * p;
                }
            }
        }
    }
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let s: f64 = (row + 1..n).map(|k| m[row][k] * x[k]).sum();
        x[row] = (m[row][n] - s) / m[row][row];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// The niche (index of the nearest reference direction by perpendicular distance, first
/// on ties) and that distance for each point, normalised by `normalisation` (module docs,
/// "Association").
pub fn associate(
    points: &[&[f64]],
    directions: &[Vec<f64>],
    normalisation: &Normalisation,
) -> (Vec<usize>, Vec<f64>) {
    let (ideal, nadir) = (&normalisation.ideal, &normalisation.nadir);
    let denom: Vec<f64> = nadir
        .iter()
        .zip(ideal)
        .map(|(n, z)| if n - z == 0.0 { ZERO_RANGE } else { n - z })
        .collect();
    let norms2: Vec<f64> = directions
        .iter()
        .map(|w| w.iter().map(|v| v * v).sum())
        .collect();
    let mut scaled = vec![0.0; ideal.len()];
    let mut niche = Vec::with_capacity(points.len());
    let mut distance = Vec::with_capacity(points.len());
    for f in points {
        for (i, s) in scaled.iter_mut().enumerate() {
            *s = (f[i] - ideal[i]) / denom[i];
        }
        let mut best = (0, f64::INFINITY);
        for (j, (w, &n2)) in directions.iter().zip(&norms2).enumerate() {
            let t = scaled.iter().zip(w).map(|(a, b)| a * b).sum::<f64>() / n2;
            let d2: f64 = scaled
                .iter()
                .zip(w)
                .map(|(a, b)| (a - t * b) * (a - t * b))
                .sum();
            let d = d2.sqrt();
            if d < best.1 {
                best = (j, d);
            }
        }
        niche.push(best.0);
        distance.push(best.1);
    }
    (niche, distance)
}

/// Picks `remaining` members of the last front $F_l$ (module docs, "Niching"):
/// `niche_count` holds $\rho_j$ of the fronts before it (updated here), `niche` and
/// `distance` the association of each member of $F_l$. Returns positions in $F_l$, in the
/// order chosen. `remaining` must not exceed the number of members.
pub fn niching(
    remaining: usize,
    niche_count: &mut [usize],
    niche: &[usize],
    distance: &[f64],
    rng: &mut RandomStream,
) -> Vec<usize> {
    let remaining = remaining.min(niche.len());
    let mut survivors = Vec::with_capacity(remaining);
    let mut taken = vec![false; niche.len()];
    let mut open: Vec<usize> = Vec::new();
    let mut members: Vec<usize> = Vec::new();
    while survivors.len() < remaining {
        let missing = remaining - survivors.len();
        // niches with unselected members, ascending (numpy.unique)
        open.clear();
        open.extend(
            niche
                .iter()
                .zip(&taken)
                .filter(|(_, t)| !**t)
                .map(|(n, _)| *n),
        );
        open.sort_unstable();
        open.dedup();
        let least = open.iter().map(|&j| niche_count[j]).min().unwrap_or(0);
        open.retain(|&j| niche_count[j] == least);
        rng.shuffle(&mut open);
        open.truncate(missing);
        for &j in &open {
            members.clear();
            members.extend((0..niche.len()).filter(|&k| niche[k] == j && !taken[k]));
            rng.shuffle(&mut members);
            let pick = if niche_count[j] == 0 {
                let mut best = members[0];
                for &k in &members[1..] {
                    if distance[k] < distance[best] {
                        best = k;
                    }
                }
                best
            } else {
                members[0]
            };
            taken[pick] = true;
            survivors.push(pick);
            niche_count[j] += 1;
        }
    }
    survivors
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refs(v: &[Vec<f64>]) -> Vec<&[f64]> {
        v.iter().map(|p| p.as_slice()).collect()
    }

    #[test]
    fn intercepts_of_a_simplex_front() {
        // points on f1 + f2 + f3 = 2 (ideal 0): the hyperplane's intercepts are 2 each
        let front = vec![
            vec![2.0, 0.0, 0.0],
            vec![0.0, 2.0, 0.0],
            vec![0.0, 0.0, 2.0],
            vec![1.0, 1.0, 0.0],
            vec![0.5, 0.5, 1.0],
        ];
        let mut all = front.clone();
        all.push(vec![3.0, 3.0, 3.0]); // dominated, worse everywhere
        let h = hyperplane_normalisation(&refs(&all), &refs(&front));
        assert!(h.from_intercepts);
        assert_eq!(h.normalisation.ideal, [0.0; 3]);
        for v in &h.normalisation.nadir {
            assert!((v - 2.0).abs() < 1e-12, "{v}");
        }
        assert_eq!(h.extreme_points[0], [2.0, 0.0, 0.0]);
        assert_eq!(h.extreme_points[2], [0.0, 0.0, 2.0]);
    }

    #[test]
    fn intercepts_are_capped_at_the_worst_point() {
        // extreme points A = (1, 0, 0.5), B = (0, 1, 0), C = (0, 0, 1): the plane through
        // them has pi = (1/2, 1, 1), an intercept 2 on f1 beyond the worst value 1
        let front = vec![
            vec![1.0, 0.0, 0.5],
            vec![0.0, 1.0, 0.0],
            vec![0.0, 0.0, 1.0],
        ];
        let h = hyperplane_normalisation(&refs(&front), &refs(&front));
        assert!(h.from_intercepts);
        assert_eq!(h.extreme_points, front);
        assert_eq!(h.normalisation.nadir, [1.0, 1.0, 1.0]);
    }

    #[test]
    fn degenerate_plane_falls_back_to_the_worst_of_the_front() {
        // one point is the extreme point of every axis: E = 0 is singular
        let front = vec![vec![1.0, 1.0, 1.0]];
        let all = vec![vec![1.0, 1.0, 1.0], vec![2.0, 3.0, 4.0]];
        let h = hyperplane_normalisation(&refs(&all), &refs(&front));
        assert!(!h.from_intercepts);
        // worst of front (1,1,1) minus ideal (1,1,1) is 0 <= 1e-6: worst of R_t
        assert_eq!(h.normalisation.nadir, [2.0, 3.0, 4.0]);
    }

    #[test]
    fn negative_intercepts_fall_back() {
        // extreme points (1,0,0), (0,1,0), (0.9,0.9,0.1): 0.9 + 0.9 + 0.1 pi_3 = 1 gives
        // pi_3 = -8, a negative intercept (pymoo's `intercepts <= 1e-6`): worst of front
        let front = vec![
            vec![1.0, 0.0, 0.0],
            vec![0.0, 1.0, 0.0],
            vec![0.9, 0.9, 0.1],
        ];
        let h = hyperplane_normalisation(&refs(&front), &refs(&front));
        assert_eq!(h.extreme_points, front);
        assert!(!h.from_intercepts);
        assert_eq!(h.normalisation.nadir, [1.0, 1.0, 0.1]);
    }

    #[test]
    fn solve_with_pivoting() {
        let a = vec![vec![0.0, 2.0], vec![3.0, 1.0]];
        let x = solve(&a, &[4.0, 5.0]).unwrap();
        assert_eq!(x, [1.0, 2.0]);
        assert!(solve(&[vec![1.0, 2.0], vec![2.0, 4.0]], &[1.0, 1.0]).is_none());
    }

    #[test]
    fn association_by_perpendicular_distance() {
        let dirs = crate::refdirs::das_dennis(2, 2).unwrap(); // (0,1), (1/2,1/2), (1,0)
        let n = Normalisation {
            ideal: vec![0.0, 0.0],
            nadir: vec![2.0, 2.0],
        };
        let pts = [vec![0.2, 1.8], vec![1.0, 1.1], vec![2.0, 0.0]];
        let (niche, dist) = associate(&refs(&pts), &dirs, &n);
        assert_eq!(niche, [0, 1, 2]);
        // (0.1, 0.9) to the f2 axis: 0.1
        assert!((dist[0] - 0.1).abs() < 1e-12);
        // (0.5, 0.55) to the diagonal: 0.05 / sqrt 2
        assert!((dist[1] - 0.05 / 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(dist[2], 0.0);
    }

    #[test]
    fn niching_fills_empty_niches_with_their_nearest_first() {
        // niche 0 already has 2 members, niches 1 and 2 none; the last front has two
        // members in niche 0 and two in niche 1 (one nearer), one in niche 2
        let mut count = vec![2, 0, 0];
        let niche = [0, 1, 1, 2, 0];
        let dist = [0.1, 0.5, 0.2, 0.3, 0.0];
        for seed in 0..20 {
            let mut c = count.clone();
            let picks = niching(2, &mut c, &niche, &dist, &mut RandomStream::new(seed, 0));
            let mut sorted = picks.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, [2, 3], "seed {seed}");
            assert_eq!(c, [2, 1, 1]);
        }
        // three picks: the empty niches first (members 2, 3), then niche 1 (count 1 < 2)
        let picks = niching(3, &mut count, &niche, &dist, &mut RandomStream::new(1, 0));
        assert_eq!(picks.len(), 3);
        assert!(picks.contains(&2) && picks.contains(&3) && picks.contains(&1));
        assert_eq!(count, [2, 2, 1]);
    }

    #[test]
    fn niching_returns_distinct_members() {
        let niche = [0, 0, 0, 1, 1, 2];
        let dist = [0.0; 6];
        let mut count = vec![0; 3];
        let picks = niching(6, &mut count, &niche, &dist, &mut RandomStream::new(3, 4));
        let mut s = picks.clone();
        s.sort_unstable();
        assert_eq!(s, [0, 1, 2, 3, 4, 5]);
        assert_eq!(count, [3, 2, 1]);
    }
}
