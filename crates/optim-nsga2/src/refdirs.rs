//! Reference directions on the unit simplex for NSGA-III ([`nsga3`](crate::nsga3)).
//!
//! # Das-Dennis points
//!
//! Das & Dennis, "Normal-boundary intersection: a new method for generating the Pareto
//! surface in nonlinear multicriteria optimization problems", SIAM J. Optim. 8(3), 1998;
//! as Deb & Jain (IEEE TEC 18(4), 2014, Sec. IV-B) use them: with $p$ divisions of each
//! objective axis, every point $w = (k_1, \dots, k_M)/p$ with non-negative integers
//! $\sum_j k_j = p$. There are
//!
//! $$H = \binom{M + p - 1}{p}$$
//!
//! of them (91 for $M = 3$, $p = 12$). [`das_dennis`] lists them in the order of pymoo
//! 0.6.2's `get_reference_directions("das-dennis", M, n_partitions=p)` (its recursion,
//! which is already lexicographic in $(w_1, w_2, \dots)$), each coordinate computed as
//! pymoo does ($k / p$ in `f64`), so the lists agree bit for bit (checked against pymoo's
//! list in `fixtures/nsga3/`).
//!
//! # Two layers for many objectives
//!
//! For $M \ge 6$ or so, a single layer with $p < M$ has no interior point at all. Deb &
//! Jain (Sec. V-D) use a boundary layer with $p_1$ divisions and an inside layer with
//! $p_2$ divisions shrunk towards the centroid: $w' = \tau w + (1 - \tau)/M$ with
//! $\tau = 1/2$ (pymoo's `scaling`). [`two_layer`] concatenates them, dropping an inside
//! point equal to a boundary point (the centroid, for example).
//!
//! ```
//! use optim_nsga2::refdirs::{das_dennis, count, two_layer};
//! let w = das_dennis(3, 12)?;
//! assert_eq!(w.len(), 91);
//! assert_eq!(count(3, 12), Some(91));
//! assert!(w.iter().all(|v| (v.iter().sum::<f64>() - 1.0).abs() < 1e-12));
//! // Deb & Jain's 8-objective set: p1 = 3, p2 = 2 gives 120 + 36 directions.
//! assert_eq!(two_layer(8, 3, 2, 0.5)?.len(), 156);
//! # Ok::<(), optim_nsga2::Error>(())
//! ```

use crate::error::{Error, Result};

/// The most reference directions a run accepts (the association costs
/// $2N \times H \times M$ operations per generation, and $N \ge H$ is advised).
pub const MAX_DIRECTIONS: usize = 100_000;

/// The number of Das-Dennis points $\binom{M + p - 1}{p}$, `None` on overflow.
pub fn count(objectives: usize, partitions: usize) -> Option<usize> {
    if objectives == 0 {
        return Some(0);
    }
    // C(M - 1 + p, M - 1), built incrementally (each partial product is a binomial).
    let k = objectives - 1;
    let mut c: u128 = 1;
    for i in 1..=k as u128 {
        c = c.checked_mul(partitions as u128 + i)? / i;
    }
    usize::try_from(c).ok()
}

fn check_count(objectives: usize, partitions: usize) -> Result<usize> {
    if objectives == 0 {
        return Err(Error::InvalidProblem(
            "reference directions need at least one objective".into(),
        ));
    }
    match count(objectives, partitions) {
        Some(h) if h <= MAX_DIRECTIONS => Ok(h),
        _ => Err(Error::setting(
            "reference_directions.partitions",
            partitions,
            "too many reference directions for this number of objectives (at most 100,000)",
        )),
    }
}

/// The Das-Dennis points with `partitions` divisions in `objectives` dimensions, in
/// pymoo's order (module docs). `partitions = 0` gives the centroid alone (as pymoo).
///
/// Errors: no objectives ([`Error::InvalidProblem`]), more than [`MAX_DIRECTIONS`] points
/// ([`Error::InvalidSetting`] naming `reference_directions.partitions`).
pub fn das_dennis(objectives: usize, partitions: usize) -> Result<Vec<Vec<f64>>> {
    let h = check_count(objectives, partitions)?;
    if partitions == 0 {
        return Ok(vec![vec![1.0 / objectives as f64; objectives]]);
    }
    let mut out = Vec::with_capacity(h);
    let mut k = vec![0usize; objectives];
    recurse(&mut out, &mut k, partitions, partitions, 0);
    Ok(out)
}

fn recurse(out: &mut Vec<Vec<f64>>, k: &mut [usize], p: usize, left: usize, depth: usize) {
    if depth == k.len() - 1 {
        k[depth] = left;
        out.push(k.iter().map(|&v| v as f64 / p as f64).collect());
    } else {
        for i in 0..=left {
            k[depth] = i;
            recurse(out, k, p, left - i, depth + 1);
        }
    }
}

/// Shrinks directions towards the centroid: $w' = s w + (1 - s)/M$ (pymoo's
/// `scale_reference_directions`).
pub fn scale(directions: &mut [Vec<f64>], scaling: f64) {
    for w in directions {
        let m = w.len() as f64;
        w.iter_mut()
            .for_each(|v| *v = *v * scaling + (1.0 - scaling) / m);
    }
}

/// Deb & Jain's two layers: the Das-Dennis points of `outer` partitions, then those of
/// `inner` partitions scaled by `inner_scaling` towards the centroid, without the inside
/// points that equal a boundary point to $10^{-12}$ (module docs).
///
/// Errors: those of [`das_dennis`] for either layer (or for both together), and
/// `inner_scaling` outside $(0, 1]$.
pub fn two_layer(
    objectives: usize,
    outer: usize,
    inner: usize,
    inner_scaling: f64,
) -> Result<Vec<Vec<f64>>> {
    if !(inner_scaling > 0.0 && inner_scaling <= 1.0) {
        return Err(Error::setting(
            "reference_directions.inner_scaling",
            inner_scaling,
            "must be in (0, 1]",
        ));
    }
    let mut all = das_dennis(objectives, outer)?;
    let mut inside = das_dennis(objectives, inner)?;
    scale(&mut inside, inner_scaling);
    if all.len() + inside.len() > MAX_DIRECTIONS {
        return Err(Error::setting(
            "reference_directions.inner_partitions",
            inner,
            "too many reference directions for this number of objectives (at most 100,000)",
        ));
    }
    let outer_len = all.len();
    for w in inside {
        let duplicate = all[..outer_len]
            .iter()
            .any(|o| o.iter().zip(&w).all(|(a, b)| (a - b).abs() <= 1e-12));
        if !duplicate {
            all.push(w);
        }
    }
    Ok(all)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_are_binomials() {
        // Deb & Jain 2014, Table I: M = 3, 5, 8, 10, 15 with their p.
        assert_eq!(count(3, 12), Some(91));
        assert_eq!(count(5, 6), Some(210));
        assert_eq!(count(8, 3), Some(120));
        assert_eq!(count(8, 2), Some(36));
        assert_eq!(count(10, 3), Some(220));
        assert_eq!(count(15, 2), Some(120));
        assert_eq!(count(2, 99), Some(100));
        assert_eq!(count(4, 0), Some(1));
        assert_eq!(count(200, 200), None);
    }

    #[test]
    fn das_dennis_points_are_on_the_grid_and_unique() {
        for (m, p) in [(2, 5), (3, 12), (5, 4)] {
            let w = das_dennis(m, p).unwrap();
            assert_eq!(Some(w.len()), count(m, p));
            for v in &w {
                let k: Vec<f64> = v.iter().map(|x| x * p as f64).collect();
                assert!(k.iter().all(|x| (x - x.round()).abs() < 1e-9 && *x >= 0.0));
                assert_eq!(k.iter().map(|x| x.round() as usize).sum::<usize>(), p);
            }
            // lexicographic order (pymoo's), hence unique
            assert!(w.windows(2).all(|p| p[0] < p[1]));
        }
        assert_eq!(
            das_dennis(2, 2).unwrap(),
            [[0.0, 1.0], [0.5, 0.5], [1.0, 0.0]]
        );
        assert_eq!(das_dennis(3, 0).unwrap(), [[1.0 / 3.0; 3]]);
    }

    #[test]
    fn two_layers_shrink_the_inside_and_drop_duplicates() {
        let w = two_layer(8, 3, 2, 0.5).unwrap();
        assert_eq!(w.len(), 120 + 36);
        // an inside point: (1/2, 1/2, 0, ...) scaled by 1/2 towards 1/8
        assert!(w[120..].iter().all(|v| v.iter().all(|&x| x >= 0.5 / 8.0)));
        assert!(
            w.iter()
                .all(|v| (v.iter().sum::<f64>() - 1.0).abs() < 1e-12)
        );
        // p = 3 in 3-D holds the centroid; the scaled p = 0 layer is that centroid again
        assert_eq!(two_layer(3, 3, 0, 0.5).unwrap().len(), 10);
        assert!(two_layer(3, 3, 1, 0.0).is_err());
        assert!(two_layer(3, 3, 1, 1.5).is_err());
    }

    /// `fixtures/nsga3/pymoo_nsga3.json` holds pymoo 0.6.2's
    /// `get_reference_directions("das-dennis", 3, n_partitions=12)`: the same list, in the
    /// same order, bit for bit.
    #[test]
    fn das_dennis_is_pymoos_list() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/nsga3/pymoo_nsga3.json");
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let p = v["partitions"].as_u64().unwrap() as usize;
        let theirs: Vec<Vec<f64>> = v["reference_directions"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| {
                w.as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect()
            })
            .collect();
        assert_eq!(das_dennis(3, p).unwrap(), theirs);
    }

    #[test]
    fn too_many_directions_name_the_setting() {
        let e = das_dennis(10, 40).unwrap_err();
        assert!(
            e.to_string().contains("reference_directions.partitions"),
            "{e}"
        );
        assert!(das_dennis(0, 3).is_err());
    }
}
