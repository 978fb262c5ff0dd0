//! Quality indicators of an approximation set $A$ of a Pareto front (minimisation).
//!
//! - **Hypervolume** $\mathrm{HV}(A, r)$: the Lebesgue measure of the region dominated by
//!   $A$ and bounded by the reference point $r$; points not strictly better than $r$ in every
//!   objective add nothing. Exact, by the algorithm that fits the dimension: one objective,
//!   $r - \min A$; two, a sort and sweep, $O(n \log n)$; three, the dimension-sweep of Beume,
//!   Fonseca, López-Ibáñez, Paquete & Vahrenhold (IEEE TEC 13(5), 2009), $O(n \log n)$ with
//!   a balanced tree of the 2-D staircase; four or more, hypervolume by slicing objectives
//!   (HSO: While, Hingston, Barone & Huband, IEEE TEC 10(1), 2006) down to the 3-D sweep.
//!   The tests check all against a brute-force grid count and the jMetal known answers.
//! - **IGD** (inverted generational distance; Coello & Reyes Sierra 2004):
//!   $\frac{1}{|R|} \sum_{z \in R} \min_{a \in A} \lVert z - a \rVert$ over a reference front
//!   $R$ - pymoo's `IGD`, no normalisation.
//! - **GD** (generational distance; Van Veldhuizen & Lamont 1998, in pymoo's form with
//!   $p = 1$): $\frac{1}{|A|} \sum_{a \in A} \min_{z \in R} \lVert a - z \rVert$.
//! - **Spread** $\Delta$ (Deb et al. 2002, Sec. IV-B, eq. 1), two objectives: with $A$
//!   sorted by $f_1$, consecutive distances $d_i$, their mean $\bar d$, and the distances
//!   $d_f, d_l$ between the extreme points of $R$ and the boundary points of $A$,
//!   $\Delta = \frac{d_f + d_l + \sum_i \lvert d_i - \bar d \rvert}{d_f + d_l + (N - 1)\bar d}$;
//!   without $R$, $d_f = d_l = 0$.
//! - **Generalised spread** (Zhou, Jin, Zhang, Sendhoff & Tsang, IEEE CEC 2006), any number
//!   of objectives: with $d(X, A)$ the distance from $X$ to its nearest other point of $A$
//!   and the extremes $e_m$ of $R$ (the reference point with the largest $f_m$),
//!   $\Delta^* = \frac{\sum_m d(e_m, A) + \sum_{X \in A} \lvert d(X, A) - \bar d \rvert}
//!   {\sum_m d(e_m, A) + |A| \bar d}$.
//!
//! For both spreads, 0/0 (all points coincide, no reference) is reported as 0.
//!
//! ```
//! use optim_nsga2::indicators::hypervolume;
//! // The jMetal three-point case: 0.25.
//! let hv = hypervolume(&[[1.0, 0.0], [0.0, 1.0], [0.5, 0.5]], &[1.0, 1.0]).unwrap();
//! assert!((hv - 0.25).abs() < 1e-15);
//! ```

use std::cmp::Ordering;
use std::collections::BTreeMap;

use core_math::error::{check_finite, check_len};

use crate::error::{Error, Result};

fn invalid(msg: impl Into<String>) -> Error {
    Error::Math(core_math::Error::InvalidInput(msg.into()))
}

/// Checks that every point has `m` finite coordinates.
fn check_points<P: AsRef<[f64]>>(what: &'static str, points: &[P], m: usize) -> Result<()> {
    for p in points {
        check_len(what, m, p.as_ref().len())?;
        check_finite(what, p.as_ref())?;
    }
    Ok(())
}

#[inline]
fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// Exact hypervolume of `points` with respect to `reference` (module docs).
///
/// Errors: an empty or non-finite reference point, a point of another dimension or with a
/// non-finite coordinate. An empty set has hypervolume 0.
pub fn hypervolume<P: AsRef<[f64]>>(points: &[P], reference: &[f64]) -> Result<f64> {
    let m = reference.len();
    if m == 0 {
        return Err(invalid("hypervolume: the reference point is empty"));
    }
    check_finite("hypervolume reference point", reference)?;
    check_points("hypervolume point", points, m)?;
    let flat: Vec<f64> = points
        .iter()
        .map(AsRef::as_ref)
        .filter(|p| p.iter().zip(reference).all(|(a, r)| a < r))
        .flat_map(|p| p.iter().copied())
        .collect();
    Ok(hv_flat(&flat, m, reference, true))
}

/// Hypervolume of flat rows that all strictly dominate `r`. `sweep3` selects the 3-D sweep
/// for three objectives (the tests switch it off to cross-check it against slicing).
fn hv_flat(flat: &[f64], m: usize, r: &[f64], sweep3: bool) -> f64 {
    if flat.is_empty() {
        return 0.0;
    }
    match m {
        1 => r[0] - flat.iter().copied().fold(f64::INFINITY, f64::min),
        2 => hv2d(flat, r),
        3 if sweep3 => hv3d(flat, r),
        _ => hso(flat, m, r, sweep3),
    }
}

/// Two objectives: sort by f1 and sweep, adding the strip each new lower point uncovers.
fn hv2d(flat: &[f64], r: &[f64]) -> f64 {
    let n = flat.len() / 2;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_unstable_by(|&a, &b| {
        flat[2 * a]
            .total_cmp(&flat[2 * b])
            .then(flat[2 * a + 1].total_cmp(&flat[2 * b + 1]))
    });
    let mut best_y = r[1];
    let mut hv = 0.0;
    for i in order {
        let (x, y) = (flat[2 * i], flat[2 * i + 1]);
        if y < best_y {
            hv += (r[0] - x) * (best_y - y);
            best_y = y;
        }
    }
    hv
}

/// A totally ordered f64 key (no NaN reaches it; -0.0 is folded into +0.0).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Key(f64);
impl Eq for Key {}
impl PartialOrd for Key {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Key {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0)
    }
}
fn key(x: f64) -> Key {
    Key(x + 0.0)
}

/// Three objectives: sweep in f3, keeping the 2-D staircase of the points seen so far
/// (sorted by f1, f2 decreasing) and its dominated area; each slab between consecutive f3
/// values adds area x thickness (Beume et al. 2009).
fn hv3d(flat: &[f64], r: &[f64]) -> f64 {
    let n = flat.len() / 3;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_unstable_by(|&a, &b| flat[3 * a + 2].total_cmp(&flat[3 * b + 2]));
    let mut stair: BTreeMap<Key, f64> = BTreeMap::new();
    let mut dominated_by_p: Vec<Key> = Vec::new();
    let (mut area, mut volume) = (0.0, 0.0);
    let mut z_prev = flat[3 * order[0] + 2];
    for &i in &order {
        let (px, py, pz) = (flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
        volume += area * (pz - z_prev);
        z_prev = pz;
        // Staircase height at px (the lowest f2 among points with f1 <= px).
        let height_at = stair
            .range(..=key(px))
            .next_back()
            .map_or(r[1], |(_, &y)| y);
        if height_at <= py {
            continue; // weakly dominated in (f1, f2): no new area
        }
        // New area: integral over [px, r1] of max(0, H(x) - py), H the staircase height.
        let mut h = stair.range(..key(px)).next_back().map_or(r[1], |(_, &y)| y);
        let mut x_cur = px;
        let mut gain = 0.0;
        let mut cut = false;
        dominated_by_p.clear();
        for (k, &y) in stair.range(key(px)..) {
            gain += (k.0 - x_cur) * (h - py);
            x_cur = k.0;
            h = y;
            if y < py {
                cut = true;
                break;
            }
            dominated_by_p.push(*k);
        }
        if !cut {
            gain += (r[0] - x_cur) * (h - py);
        }
        for k in &dominated_by_p {
            stair.remove(k);
        }
        stair.insert(key(px), py);
        area += gain;
    }
    volume + area * (r[2] - z_prev)
}

/// Hypervolume by slicing objectives: sort by the last objective; between consecutive values
/// the slab is the (m-1)-dimensional hypervolume of the points seen so far times its
/// thickness.
fn hso(flat: &[f64], m: usize, r: &[f64], sweep3: bool) -> f64 {
    let n = flat.len() / m;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_unstable_by(|&a, &b| flat[m * a + m - 1].total_cmp(&flat[m * b + m - 1]));
    let mut projected: Vec<f64> = Vec::with_capacity(n * (m - 1));
    let mut volume = 0.0;
    for (j, &i) in order.iter().enumerate() {
        projected.extend_from_slice(&flat[m * i..m * i + m - 1]);
        let z_next = order.get(j + 1).map_or(r[m - 1], |&k| flat[m * k + m - 1]);
        let thickness = z_next - flat[m * i + m - 1];
        if thickness > 0.0 {
            volume += hv_flat(&projected, m - 1, &r[..m - 1], sweep3) * thickness;
        }
    }
    volume
}

/// Checks an approximation set and a reference front of one common dimension.
fn check_pair<P: AsRef<[f64]>, Q: AsRef<[f64]>>(
    what: &'static str,
    approximation: &[P],
    reference_front: &[Q],
) -> Result<usize> {
    let Some(first) = approximation.first() else {
        return Err(invalid(format!("{what}: the approximation set is empty")));
    };
    if reference_front.is_empty() {
        return Err(invalid(format!("{what}: the reference front is empty")));
    }
    let m = first.as_ref().len();
    check_points("approximation point", approximation, m)?;
    check_points("reference front point", reference_front, m)?;
    Ok(m)
}

fn mean_min_distance<P: AsRef<[f64]>, Q: AsRef<[f64]>>(from: &[P], to: &[Q]) -> f64 {
    let total: f64 = from
        .iter()
        .map(|a| {
            to.iter()
                .map(|z| distance(a.as_ref(), z.as_ref()))
                .fold(f64::INFINITY, f64::min)
        })
        .sum();
    total / from.len() as f64
}

/// Inverted generational distance of `approximation` to `reference_front` (module docs).
///
/// Errors: an empty set, points of different dimensions, non-finite coordinates.
pub fn igd<P: AsRef<[f64]>, Q: AsRef<[f64]>>(
    approximation: &[P],
    reference_front: &[Q],
) -> Result<f64> {
    check_pair("igd", approximation, reference_front)?;
    Ok(mean_min_distance(reference_front, approximation))
}

/// Generational distance of `approximation` to `reference_front` (module docs).
///
/// Errors: as [`igd`].
pub fn gd<P: AsRef<[f64]>, Q: AsRef<[f64]>>(
    approximation: &[P],
    reference_front: &[Q],
) -> Result<f64> {
    check_pair("gd", approximation, reference_front)?;
    Ok(mean_min_distance(approximation, reference_front))
}

fn ratio_or_zero(num: f64, den: f64) -> f64 {
    if den == 0.0 { 0.0 } else { num / den }
}

/// Deb's spread $\Delta$ of a two-objective set (module docs); the extremes of
/// `reference_front`, when given, are its points of smallest and largest $f_1$.
///
/// Errors: fewer than two points, not two objectives, non-finite coordinates.
pub fn spread<P: AsRef<[f64]>, Q: AsRef<[f64]>>(
    front: &[P],
    reference_front: Option<&[Q]>,
) -> Result<f64> {
    if front.len() < 2 {
        return Err(invalid("spread: needs at least two points"));
    }
    check_points("spread point", front, 2)?;
    let by_f1 = |a: &&[f64], b: &&[f64]| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1]));
    let mut pts: Vec<&[f64]> = front.iter().map(AsRef::as_ref).collect();
    pts.sort_unstable_by(by_f1);
    let (d_f, d_l) = match reference_front {
        Some(rf) => {
            if rf.is_empty() {
                return Err(invalid("spread: the reference front is empty"));
            }
            check_points("reference front point", rf, 2)?;
            let mut refs: Vec<&[f64]> = rf.iter().map(AsRef::as_ref).collect();
            refs.sort_unstable_by(by_f1);
            (
                distance(refs[0], pts[0]),
                distance(refs[refs.len() - 1], pts[pts.len() - 1]),
            )
        }
        None => (0.0, 0.0),
    };
    let d: Vec<f64> = pts.windows(2).map(|w| distance(w[0], w[1])).collect();
    let mean = d.iter().sum::<f64>() / d.len() as f64;
    let dev: f64 = d.iter().map(|di| (di - mean).abs()).sum();
    Ok(ratio_or_zero(
        d_f + d_l + dev,
        d_f + d_l + d.len() as f64 * mean,
    ))
}

/// Generalised spread $\Delta^*$ for any number of objectives (module docs).
///
/// Errors: fewer than two points, points of different dimensions, non-finite coordinates.
pub fn generalized_spread<P: AsRef<[f64]>, Q: AsRef<[f64]>>(
    front: &[P],
    reference_front: Option<&[Q]>,
) -> Result<f64> {
    if front.len() < 2 {
        return Err(invalid("generalized spread: needs at least two points"));
    }
    let m = front[0].as_ref().len();
    check_points("spread point", front, m)?;
    let nearest_other = |x: &[f64], skip: Option<usize>| {
        front
            .iter()
            .enumerate()
            .filter(|(j, _)| Some(*j) != skip)
            .map(|(_, y)| distance(x, y.as_ref()))
            .fold(f64::INFINITY, f64::min)
    };
    let extremes: f64 = match reference_front {
        Some(rf) => {
            if rf.is_empty() {
                return Err(invalid("generalized spread: the reference front is empty"));
            }
            check_points("reference front point", rf, m)?;
            (0..m)
                .map(|o| {
                    let e = rf
                        .iter()
                        .map(AsRef::as_ref)
                        .reduce(|a, b| if b[o] > a[o] { b } else { a })
                        .unwrap_or(&[]);
                    nearest_other(e, None)
                })
                .sum()
        }
        None => 0.0,
    };
    let d: Vec<f64> = front
        .iter()
        .enumerate()
        .map(|(i, x)| nearest_other(x.as_ref(), Some(i)))
        .collect();
    let mean = d.iter().sum::<f64>() / d.len() as f64;
    let dev: f64 = d.iter().map(|di| (di - mean).abs()).sum();
    Ok(ratio_or_zero(
        extremes + dev,
        extremes + d.len() as f64 * mean,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Brute force: count the cells of the grid spanned by all coordinates that some point
    /// dominates. Exact for any dimension, exponential: small sets only.
    fn hv_grid(points: &[Vec<f64>], r: &[f64]) -> f64 {
        let m = r.len();
        let axes: Vec<Vec<f64>> = (0..m)
            .map(|o| {
                let mut a: Vec<f64> = points.iter().map(|p| p[o].min(r[o])).collect();
                a.push(r[o]);
                a.sort_by(f64::total_cmp);
                a.dedup();
                a
            })
            .collect();
        let mut idx = vec![0usize; m];
        let mut total = 0.0;
        loop {
            if (0..m).all(|o| idx[o] + 1 < axes[o].len()) {
                let lower: Vec<f64> = (0..m).map(|o| axes[o][idx[o]]).collect();
                if points
                    .iter()
                    .any(|p| p.iter().zip(&lower).all(|(a, l)| a <= l))
                {
                    total += (0..m)
                        .map(|o| axes[o][idx[o] + 1] - axes[o][idx[o]])
                        .product::<f64>();
                }
            }
            // Next grid index (odometer).
            let mut o = 0;
            loop {
                if o == m {
                    return total;
                }
                idx[o] += 1;
                if idx[o] < axes[o].len() {
                    break;
                }
                idx[o] = 0;
                o += 1;
            }
        }
    }

    /// jMetal `PISAHypervolumeTest`: the three-point case (0.25) and the 11 points on
    /// f2 = 1 - sqrt(f1) (0.610509 within 1e-4 in jMetal; our value is exact for the printed
    /// six-digit coordinates, so the same bound is the honest one).
    #[test]
    fn jmetal_known_answers() {
        let hv = hypervolume(&[[1.0, 0.0], [0.0, 1.0], [0.5, 0.5]], &[1.0, 1.0]).unwrap();
        assert_eq!(hv, 0.25);
        let pts = [
            [1.0, 0.0],
            [0.0, 1.0],
            [0.1, 0.683772],
            [0.2, 0.552786],
            [0.3, 0.452277],
            [0.4, 0.367544],
            [0.5, 0.292893],
            [0.6, 0.225403],
            [0.7, 0.16334],
            [0.8, 0.105573],
            [0.9, 0.0513167],
        ];
        let hv = hypervolume(&pts, &[1.0, 1.0]).unwrap();
        assert!((hv - 0.610509).abs() < 1e-4, "{hv}");
    }

    #[test]
    fn simple_closed_forms() {
        // One point: the box volume.
        assert_eq!(
            hypervolume(&[[0.5, 0.5, 0.5]], &[1.0, 1.0, 1.0]).unwrap(),
            0.125
        );
        assert_eq!(
            hypervolume(&[[0.5, 0.5, 0.5, 0.5]], &[1.0; 4]).unwrap(),
            0.0625
        );
        assert_eq!(hypervolume(&[[0.25], [0.5]], &[1.0]).unwrap(), 0.75);
        // Points on or beyond the reference add nothing; the empty set is 0.
        assert_eq!(
            hypervolume(&[[1.0, 0.0], [2.0, -1.0]], &[1.0, 1.0]).unwrap(),
            0.0
        );
        let none: [[f64; 3]; 0] = [];
        assert_eq!(hypervolume(&none, &[1.0; 3]).unwrap(), 0.0);
        // (0, 0.5, 0.5) and (0.5, 0, 0.5): boxes of 0.25 each, intersection
        // [0.5, 1]^3 = 0.125, union 0.375 (all dyadic: exact).
        let hv = hypervolume(&[[0.0, 0.5, 0.5], [0.5, 0.0, 0.5]], &[1.0; 3]).unwrap();
        assert_eq!(hv, 0.375);
    }

    #[test]
    fn hypervolume_rejects_bad_input() {
        assert!(hypervolume(&[[0.0, 0.0]], &[]).is_err());
        assert!(hypervolume(&[[0.0, 0.0]], &[1.0, f64::NAN]).is_err());
        assert!(hypervolume(&[vec![0.0, 0.0, 0.0]], &[1.0, 1.0]).is_err());
        assert!(hypervolume(&[[0.0, f64::NAN]], &[1.0, 1.0]).is_err());
    }

    #[test]
    fn distances_known_answers() {
        // IGD of A = {(0,1), (1,0)} to R = {(0,1), (0.5,0.5), (1,0)}: (0 + sqrt(0.5) + 0)/3.
        let a = [[0.0, 1.0], [1.0, 0.0]];
        let r = [[0.0, 1.0], [0.5, 0.5], [1.0, 0.0]];
        assert_eq!(igd(&a, &r).unwrap(), 0.5f64.sqrt() / 3.0);
        assert_eq!(gd(&a, &r).unwrap(), 0.0);
        // GD of one point at distance 0.1 above the front.
        assert!((gd(&[[0.5, 0.6]], &r).unwrap() - 0.1).abs() < 1e-15);
        let empty: [[f64; 2]; 0] = [];
        assert!(igd(&empty, &r).is_err());
        assert!(gd(&a, &empty).is_err());
        assert!(igd(&[vec![0.0]], &r).is_err());
    }

    #[test]
    fn spread_known_answers() {
        // Evenly spaced points reaching both extremes: Delta = 0 (Deb et al. 2002, Sec. IV-B).
        let front: Vec<[f64; 2]> = (0..=4)
            .map(|i| [i as f64 / 4.0, 1.0 - i as f64 / 4.0])
            .collect();
        assert!(spread(&front, Some(&front)).unwrap() < 1e-15);
        assert!(generalized_spread(&front, Some(&front)).unwrap() < 1e-15);
        // Two distances 1 and 3 (points 0, 1, 4 on a line), no extremes:
        // mean 2, deviations 1 + 1 = 2, Delta = 2 / (2 * 2) = 0.5.
        let pts = [[0.0, 4.0], [1.0, 3.0], [4.0, 0.0]];
        let s2 = 2f64.sqrt();
        // A few roundings of sqrt(2) multiples: 4 ulp.
        approx::assert_relative_eq!(
            spread(&pts, None::<&[[f64; 2]]>).unwrap(),
            0.5,
            max_relative = 4.0 * f64::EPSILON
        );
        // A set far from the reference extremes: d_f = d_l = 1 for the two end points of the
        // segment shifted by one along f1... (0,1)->(1,1) and (1,0)->(2,0): equal distances,
        // d_f = d_l = 1, d = sqrt 2, Delta = 2 / (2 + sqrt 2).
        let a = [[1.0, 1.0], [2.0, 0.0]];
        let r = [[0.0, 1.0], [1.0, 0.0]];
        approx::assert_relative_eq!(
            spread(&a, Some(&r)).unwrap(),
            2.0 / (2.0 + s2),
            max_relative = 4.0 * f64::EPSILON
        );
        assert!(spread(&[[0.0, 0.0]], None::<&[[f64; 2]]>).is_err());
        assert!(spread(&[[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]], None::<&[[f64; 3]]>).is_err());
        // Coincident points: 0/0, reported as 0.
        assert_eq!(
            spread(&[[1.0, 1.0], [1.0, 1.0]], None::<&[[f64; 2]]>).unwrap(),
            0.0
        );
    }

    /// The 3-D sweep against slicing (an independent algorithm: 2-D sweeps per slab) on
    /// every 10th point of the jMetal DTLZ1/DTLZ2 3-D fronts (about 1,000 points; skipped
    /// when `../shared/data` is absent). Both are exact; they sum in different orders, so
    /// they agree to rounding: 1e-12 relative.
    #[test]
    fn sweep_matches_slicing_on_dtlz_fronts() {
        let Some(dir) =
            workspace_tests::shared_data(env!("CARGO_MANIFEST_DIR"), "nsga2/reference_fronts")
        else {
            return;
        };
        for (file, r) in [("DTLZ1.3D.csv", [1.0; 3]), ("DTLZ2.3D.csv", [1.1; 3])] {
            let text = std::fs::read_to_string(dir.join(file)).unwrap();
            let pts = crate::problems::parse_front_csv(&text).unwrap();
            let flat: Vec<f64> = pts.iter().step_by(10).flatten().copied().collect();
            let sweep = hv3d(&flat, &r);
            let sliced = hso(&flat, 3, &r, false);
            assert!(
                (sweep - sliced).abs() < 1e-12 * sliced,
                "{file}: {sweep} vs {sliced}"
            );
        }
    }

    fn point_sets(m: usize, max_n: usize) -> impl Strategy<Value = Vec<Vec<f64>>> {
        // Coordinates on a coarse grid in [0, 1): ties and duplicates are common.
        prop::collection::vec(
            prop::collection::vec((0u32..8).prop_map(|k| f64::from(k) / 8.0), m),
            0..max_n,
        )
    }

    proptest! {
        /// 2-D sweep, 3-D sweep, slicing (HSO) and the brute-force grid agree. The grid sums
        /// the cell volumes in another order; all terms are dyadic (multiples of 1/8 up to
        /// 1.1 - x), so the sums agree to a few ulp: 1e-12 absolute.
        #[test]
        fn hypervolume_algorithms_agree(
            p2 in point_sets(2, 12), p3 in point_sets(3, 9), p4 in point_sets(4, 6),
        ) {
            for (pts, m) in [(p2, 2usize), (p3, 3), (p4, 4)] {
                let r = vec![1.1; m];
                let hv = hypervolume(&pts, &r).unwrap();
                let grid = hv_grid(&pts, &r);
                prop_assert!((hv - grid).abs() < 1e-12, "m = {}: {} vs grid {}", m, hv, grid);
                let flat: Vec<f64> = pts.iter()
                    .filter(|p| p.iter().all(|v| *v < 1.1))
                    .flat_map(|p| p.iter().copied()).collect();
                let sliced = hv_flat(&flat, m, &r, false);
                prop_assert!((hv - sliced).abs() < 1e-12, "m = {}: {} vs slicing {}", m, hv, sliced);
            }
        }

        /// Monotone: adding a point never lowers the hypervolume; a dominated point adds
        /// nothing.
        #[test]
        fn hypervolume_monotone(pts in point_sets(3, 15), extra in prop::collection::vec(0.0f64..1.0, 3)) {
            let r = [1.0; 3];
            let hv = hypervolume(&pts, &r).unwrap();
            let mut more = pts.clone();
            more.push(extra.clone());
            prop_assert!(hypervolume(&more, &r).unwrap() >= hv - 1e-12);
            if let Some(p) = pts.first() {
                let dominated: Vec<f64> = p.iter().map(|v| (v + 0.01).min(1.0)).collect();
                let mut with_dominated = pts.clone();
                with_dominated.push(dominated);
                prop_assert!((hypervolume(&with_dominated, &r).unwrap() - hv).abs() < 1e-12);
            }
        }
    }
}
