//! Descriptive statistics: moments, quantiles, the empirical CDF and Pearson correlation.
//!
//! # Definitions
//!
//! **Mean and variance.** For a sample $x_1, \dots, x_n$ the mean is
//! $\bar x = \frac1n \sum_i x_i$; the *sample* variance is $s^2 = \frac{1}{n-1}\sum_i (x_i - \bar
//! x)^2$ (unbiased, numpy `ddof=1`, MATLAB `var`), the *population* variance divides by $n$
//! (numpy's default `ddof=0`). The slice functions use the corrected two-pass algorithm
//! (Chan, Golub & LeVeque, "Algorithms for computing the sample variance: analysis and
//! recommendations", *The American Statistician* 37(3), 1983, eq. 1.7):
//! $S = \sum_i (x_i - \bar x)^2 - \frac1n \left(\sum_i (x_i - \bar x)\right)^2$, whose error
//! does not grow with the size of the mean relative to the spread. [`RunningMoments`] is the
//! streaming form: Welford's update (Technometrics 4(3), 1962) and the pairwise merge of Chan,
//! Golub & LeVeque (1979).
//!
//! **Quantiles.** [`quantile`] is Hyndman & Fan's definition 7 ("Sample quantiles in
//! statistical packages", *The American Statistician* 50(4), 1996), the default of numpy
//! (`method='linear'`), R (`type = 7`) and Excel's `PERCENTILE.INC`: with the order statistics
//! $x_{(1)} \le \dots \le x_{(n)}$ and $h = (n-1)p$,
//! $$Q(p) = x_{(\lfloor h \rfloor + 1)} + (h - \lfloor h \rfloor)\\,\bigl(x_{(\lfloor h \rfloor +
//! 2)} - x_{(\lfloor h \rfloor + 1)}\bigr),$$
//! so $Q(0) = \min$, $Q(1) = \max$, and $Q$ is continuous and non-decreasing in $p$. The
//! interpolation is written as numpy's `_lerp` writes it ($a + (b-a)t$ for $t < 1/2$,
//! $b - (b-a)(1-t)$ otherwise), so results agree with numpy to the last bit in the cases
//! tested and are exact at the order statistics.
//!
//! **Empirical CDF.** [`Ecdf`] holds the sorted sample; $\hat F(x) = \\#\\{i : x_i \le x\\}/n$
//! (right-continuous, 0 below the minimum, 1 from the maximum on). [`Ecdf::quantile`] is the
//! type-7 quantile above; [`Ecdf::inverse`] is the generalised inverse
//! $\hat F^{-1}(p) = \min\\{x : \hat F(x) \ge p\\}$ (Hyndman & Fan type 1), which is what "the
//! velocity at which the cdf is $p$" means literally. Thesis 5.2.2 (eq. 5.2.5-5.2.7) places
//! the damper knee velocities at the 0.25 and 0.75 points of the suspension-velocity CDF,
//! which it estimates from a histogram; the ECDF needs no bin width and converges to the same
//! $F$. (Eq. 5.2.7 as printed, $p_i = n_{vi}/(n w_i)$, is a *density*; the probabilities summed
//! in eq. 5.2.6 are $n_{vi}/n$.) For samples of the size of the thesis' logs (tens of
//! thousands) types 1 and 7 differ by less than one sample spacing.
//!
//! **Pearson correlation.** $r_{ij} = S_{ij} / \sqrt{S_{ii} S_{jj}}$ with
//! $S_{ij} = \sum_t (x_{ti} - \bar x_i)(x_{tj} - \bar x_j)$, as numpy's `corrcoef`. A column
//! whose values are all equal has no defined correlation: its whole row and column, diagonal
//! included, are NaN, as numpy gives. Otherwise the diagonal is exactly 1, the matrix is
//! exactly symmetric and every entry is clamped to $[-1, 1]$ (numpy clips the same way).
//! Thesis 5.3 (Figs. 5.3.5-5.3.7) shows such matrices of $[x, f(x)]$ over Pareto fronts.
//!
//! # Example
//!
//! ```
//! use core_math::stats::{quantile, pearson_matrix, Ecdf};
//! let v = [1.0, 2.0, 3.0, 4.0];
//! assert_eq!(quantile(&v, 0.25)?, 1.75); // numpy.quantile([1,2,3,4], 0.25)
//! let cdf = Ecdf::new(&v)?;
//! assert_eq!(cdf.eval(2.5), 0.5);
//! let r = pearson_matrix(&[&v, &[2.0, 4.0, 6.0, 8.0]])?;
//! assert_eq!(r[0][1], 1.0);
//! # Ok::<(), core_math::Error>(())
//! ```

use crate::error::{Error, Result, check_finite, check_len};

/// Checks that `x` is non-empty and finite.
fn check_sample(what: &'static str, x: &[f64], min_len: usize) -> Result<()> {
    if x.len() < min_len {
        return Err(Error::InvalidInput(format!(
            "{what}: need at least {min_len} sample(s), got {}",
            x.len()
        )));
    }
    check_finite(what, x)
}

/// Mean and corrected sum of squared deviations of a finite, non-empty sample (corrected
/// two-pass algorithm, Chan, Golub & LeVeque 1983).
fn mean_and_ss(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m0 = x.iter().sum::<f64>() / n;
    let (mut s1, mut s2) = (0.0, 0.0);
    for &v in x {
        let d = v - m0;
        s1 += d;
        s2 += d * d;
    }
    // s1 is the rounding error of the first pass: refine the mean and correct the sum.
    let mean = m0 + s1 / n;
    let ss = (s2 - s1 * s1 / n).max(0.0);
    (mean, ss)
}

/// Arithmetic mean of `x`. Errors: empty or non-finite input.
pub fn mean(x: &[f64]) -> Result<f64> {
    check_sample("mean: sample", x, 1)?;
    Ok(mean_and_ss(x).0)
}

/// Sample (unbiased) variance, divisor $n - 1$ (numpy `var(ddof=1)`, MATLAB `var`).
/// Errors: fewer than 2 samples, non-finite input.
pub fn variance(x: &[f64]) -> Result<f64> {
    check_sample("variance: sample", x, 2)?;
    Ok(mean_and_ss(x).1 / (x.len() - 1) as f64)
}

/// Population variance, divisor $n$ (numpy's default `var`, `ddof=0`).
/// Errors: empty or non-finite input.
pub fn population_variance(x: &[f64]) -> Result<f64> {
    check_sample("population_variance: sample", x, 1)?;
    Ok(mean_and_ss(x).1 / x.len() as f64)
}

/// Sample standard deviation $\sqrt{s^2}$ with divisor $n - 1$ (see [`variance`]).
pub fn std_dev(x: &[f64]) -> Result<f64> {
    variance(x).map(f64::sqrt)
}

/// Population standard deviation, divisor $n$ (see [`population_variance`]).
pub fn population_std_dev(x: &[f64]) -> Result<f64> {
    population_variance(x).map(f64::sqrt)
}

/// Streaming mean and variance (Welford 1962), mergeable (Chan, Golub & LeVeque 1979).
///
/// ```
/// use core_math::stats::RunningMoments;
/// let mut m = RunningMoments::new();
/// for v in [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0] { m.push(v)?; }
/// assert_eq!(m.mean(), Some(5.0));
/// assert_eq!(m.population_variance(), Some(4.0));
/// # Ok::<(), core_math::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunningMoments {
    n: u64,
    mean: f64,
    m2: f64,
}

impl RunningMoments {
    /// An empty accumulator.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds one observation. Errors (leaving the accumulator unchanged): non-finite `x`.
    pub fn push(&mut self, x: f64) -> Result<()> {
        if !x.is_finite() {
            return Err(Error::NonFinite {
                what: "RunningMoments::push: observation",
                index: self.n as usize,
                value: x,
            });
        }
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
        Ok(())
    }

    /// Combines two accumulators as if all observations had been pushed into one.
    pub fn merge(&mut self, other: &RunningMoments) {
        if other.n == 0 {
            return;
        }
        if self.n == 0 {
            *self = *other;
            return;
        }
        let (na, nb) = (self.n as f64, other.n as f64);
        let n = na + nb;
        let d = other.mean - self.mean;
        self.mean += d * nb / n;
        self.m2 += other.m2 + d * d * na * nb / n;
        self.n += other.n;
    }

    /// Number of observations.
    pub fn count(&self) -> u64 {
        self.n
    }

    /// Mean, `None` when empty.
    pub fn mean(&self) -> Option<f64> {
        (self.n > 0).then_some(self.mean)
    }

    /// Sample variance (divisor $n-1$), `None` with fewer than 2 observations.
    pub fn variance(&self) -> Option<f64> {
        (self.n > 1).then(|| self.m2.max(0.0) / (self.n - 1) as f64)
    }

    /// Population variance (divisor $n$), `None` when empty.
    pub fn population_variance(&self) -> Option<f64> {
        (self.n > 0).then(|| self.m2.max(0.0) / self.n as f64)
    }
}

/// numpy's `_lerp`: $a + (b-a)t$, written from the nearer end so that $t = 1$ gives $b$
/// exactly and the result is monotone in $t$.
#[inline]
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    let d = b - a;
    if t >= 0.5 {
        b - d * (1.0 - t)
    } else {
        a + d * t
    }
}

fn check_probability(p: f64) -> Result<()> {
    if (0.0..=1.0).contains(&p) {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: "p",
            value: p,
            reason: "probability must be in [0, 1]",
        })
    }
}

/// Position of the type-7 quantile: lower order-statistic index (0-based) and fraction.
#[inline]
fn type7_position(n: usize, p: f64) -> (usize, f64) {
    let h = (n - 1) as f64 * p;
    let lo = (h.floor() as usize).min(n - 1);
    (lo, h - lo as f64)
}

/// Type-7 quantile of an already sorted, finite, non-empty slice.
#[inline]
fn quantile_of_sorted(sorted: &[f64], p: f64) -> f64 {
    let n = sorted.len();
    let (lo, t) = type7_position(n, p);
    if lo + 1 >= n {
        return sorted[n - 1];
    }
    lerp(sorted[lo], sorted[lo + 1], t)
}

/// The type-7 quantile $Q(p)$ of a sample (Hyndman & Fan 1996 definition 7, numpy's default
/// `'linear'` method; see the module docs for the formula).
///
/// The sample need not be sorted: an already sorted slice is used in place (checked in
/// $O(n)$); otherwise a copy is partially sorted by selection, $O(n)$ on average. For several
/// probabilities of one sample use [`quantiles`] or [`Ecdf`], which sort once.
///
/// Errors: empty sample, non-finite entries, `p` outside $[0, 1]$ or NaN.
///
/// ```
/// use core_math::stats::quantile;
/// // numpy.quantile([1, 2, 3, 4], [0, 0.25, 0.5, 1]) = [1, 1.75, 2.5, 4]
/// let x = [4.0, 1.0, 3.0, 2.0];
/// assert_eq!(quantile(&x, 0.0)?, 1.0);
/// assert_eq!(quantile(&x, 0.25)?, 1.75);
/// assert_eq!(quantile(&x, 0.5)?, 2.5);
/// assert_eq!(quantile(&x, 1.0)?, 4.0);
/// # Ok::<(), core_math::Error>(())
/// ```
pub fn quantile(sorted_or_not: &[f64], p: f64) -> Result<f64> {
    check_sample("quantile: sample", sorted_or_not, 1)?;
    check_probability(p)?;
    if sorted_or_not.is_sorted() {
        return Ok(quantile_of_sorted(sorted_or_not, p));
    }
    let n = sorted_or_not.len();
    let (lo, t) = type7_position(n, p);
    let mut work = sorted_or_not.to_vec();
    let (_, &mut a, upper) = work.select_nth_unstable_by(lo, f64::total_cmp);
    if upper.is_empty() {
        return Ok(a);
    }
    // The next order statistic is the minimum of the part above the selected element.
    let b = upper.iter().copied().fold(f64::INFINITY, f64::min);
    Ok(lerp(a, b, t))
}

/// Type-7 quantiles of one sample at several probabilities (one sort).
/// Errors as [`quantile`], for the sample and for each probability.
pub fn quantiles(sample: &[f64], ps: &[f64]) -> Result<Vec<f64>> {
    check_sample("quantiles: sample", sample, 1)?;
    for &p in ps {
        check_probability(p)?;
    }
    let mut sorted = sample.to_vec();
    sorted.sort_unstable_by(f64::total_cmp);
    Ok(ps.iter().map(|&p| quantile_of_sorted(&sorted, p)).collect())
}

/// Type-7 quantiles of `work` at several probabilities by selection, $O(n)$ on average per
/// probability instead of a sort: the order statistics each quantile needs are selected in
/// increasing order (`select_nth_unstable_by` with `f64::total_cmp`, each in the part above
/// the previous one), so the values are those of [`quantiles`] bit for bit. `work` is
/// reordered. Errors as [`quantiles`].
///
/// ```
/// use core_math::stats::{quantiles, quantiles_in_place};
/// let x = [4.0, -1.0, 3.0, 2.0, 0.5, 7.0];
/// let mut work = x.to_vec();
/// assert_eq!(quantiles_in_place(&mut work, &[0.75, 0.25, 0.5])?, quantiles(&x, &[0.75, 0.25, 0.5])?);
/// # Ok::<(), core_math::Error>(())
/// ```
pub fn quantiles_in_place(work: &mut [f64], ps: &[f64]) -> Result<Vec<f64>> {
    check_sample("quantiles_in_place: sample", work, 1)?;
    for &p in ps {
        check_probability(p)?;
    }
    let n = work.len();
    let positions: Vec<(usize, f64)> = ps.iter().map(|&p| type7_position(n, p)).collect();
    let mut needed: Vec<usize> = positions
        .iter()
        .flat_map(|&(lo, _)| [lo, (lo + 1).min(n - 1)])
        .collect();
    needed.sort_unstable();
    needed.dedup();
    let mut from = 0;
    for &k in &needed {
        work[from..].select_nth_unstable_by(k - from, f64::total_cmp);
        from = k + 1;
    }
    Ok(positions
        .iter()
        .map(|&(lo, t)| {
            if lo + 1 >= n {
                work[n - 1]
            } else {
                lerp(work[lo], work[lo + 1], t)
            }
        })
        .collect())
}

/// The empirical cumulative distribution function of a sample (sorted once at construction).
///
/// ```
/// use core_math::stats::Ecdf;
/// let cdf = Ecdf::new(&[3.0, 1.0, 2.0, 2.0])?;
/// assert_eq!(cdf.eval(0.0), 0.0);
/// assert_eq!(cdf.eval(2.0), 0.75); // fraction of the sample <= 2
/// assert_eq!(cdf.eval(3.0), 1.0);
/// assert_eq!(cdf.inverse(0.5)?, 2.0); // smallest x with F(x) >= 0.5
/// assert_eq!(cdf.quantile(0.5)?, 2.0); // type 7, as numpy
/// # Ok::<(), core_math::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Ecdf {
    sorted: Vec<f64>,
}

impl Ecdf {
    /// Builds the ECDF of `sample` (copied and sorted, $O(n \log n)$).
    /// Errors: empty sample, non-finite entries.
    pub fn new(sample: &[f64]) -> Result<Self> {
        Self::from_vec(sample.to_vec())
    }

    /// Builds the ECDF taking ownership of the sample (sorted in place).
    /// Errors: empty sample, non-finite entries.
    pub fn from_vec(mut sample: Vec<f64>) -> Result<Self> {
        check_sample("Ecdf: sample", &sample, 1)?;
        sample.sort_unstable_by(f64::total_cmp);
        Ok(Self { sorted: sample })
    }

    /// $\hat F(x)$: the fraction of the sample that is $\le x$, in $[0, 1]$. NaN for a NaN `x`.
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        if x.is_nan() {
            return f64::NAN;
        }
        self.sorted.partition_point(|&v| v <= x) as f64 / self.sorted.len() as f64
    }

    /// The type-7 quantile (numpy's default; see [`quantile`]). Errors: `p` outside $[0, 1]$.
    #[inline]
    pub fn quantile(&self, p: f64) -> Result<f64> {
        check_probability(p)?;
        Ok(quantile_of_sorted(&self.sorted, p))
    }

    /// The generalised inverse $\min\\{x_i : \hat F(x_i) \ge p\\}$ (Hyndman & Fan type 1);
    /// `inverse(0)` is the minimum. Errors: `p` outside $[0, 1]$.
    #[inline]
    pub fn inverse(&self, p: f64) -> Result<f64> {
        check_probability(p)?;
        let n = self.sorted.len();
        let k = ((n as f64 * p).ceil() as usize).clamp(1, n);
        Ok(self.sorted[k - 1])
    }

    /// Sample size.
    pub fn len(&self) -> usize {
        self.sorted.len()
    }

    /// Always `false`: an ECDF is never built from an empty sample.
    pub fn is_empty(&self) -> bool {
        self.sorted.is_empty()
    }

    /// The sorted sample.
    pub fn sorted(&self) -> &[f64] {
        &self.sorted
    }

    /// Smallest observation.
    pub fn min(&self) -> f64 {
        self.sorted[0]
    }

    /// Largest observation.
    pub fn max(&self) -> f64 {
        self.sorted[self.sorted.len() - 1]
    }
}

/// Pearson correlation of two samples of equal length $\ge 2$; NaN when either is constant
/// (as numpy's `corrcoef`). Errors: length mismatch, too short, non-finite entries.
pub fn pearson(x: &[f64], y: &[f64]) -> Result<f64> {
    let m = pearson_matrix(&[x, y])?;
    Ok(m[0][1])
}

/// The $k \times k$ matrix of Pearson correlations of `columns` (`columns[i]` is the sample of
/// variable $i$), as numpy's `corrcoef(columns)`.
///
/// All columns must have the same length $n \ge 2$. The result is exactly symmetric with
/// entries in $[-1, 1]$ and unit diagonal, except that a constant column (all values equal)
/// makes its whole row and column NaN, diagonal included, following numpy. Cost
/// $O(n k^2)$, one $n \times k$ work copy.
///
/// Errors: no columns; columns of different lengths ([`Error::DimensionMismatch`]); fewer
/// than 2 samples; a non-finite entry ([`Error::NonFinite`] with
/// `index = column * n + sample`).
///
/// ```
/// use core_math::stats::pearson_matrix;
/// let x = [1.0, 2.0, 3.0];
/// let r = pearson_matrix(&[&x, &[3.0, 2.0, 1.0], &[5.0, 5.0, 5.0]])?;
/// assert_eq!((r[0][0], r[0][1]), (1.0, -1.0));
/// assert!(r[2][2].is_nan() && r[0][2].is_nan());
/// # Ok::<(), core_math::Error>(())
/// ```
pub fn pearson_matrix(columns: &[&[f64]]) -> Result<Vec<Vec<f64>>> {
    let k = columns.len();
    if k == 0 {
        return Err(Error::InvalidInput(
            "pearson_matrix: no columns given".into(),
        ));
    }
    let n = columns[0].len();
    for c in columns {
        check_len("pearson_matrix: column length", n, c.len())?;
    }
    if n < 2 {
        return Err(Error::InvalidInput(format!(
            "pearson_matrix: need at least 2 samples per column, got {n}"
        )));
    }
    for (i, c) in columns.iter().enumerate() {
        if let Some(j) = c.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                what: "pearson_matrix: columns (index = column * n + sample)",
                index: i * n + j,
                value: c[j],
            });
        }
    }
    // Centred copies (two-pass mean with refinement) and their sums of squares.
    let mut centred = vec![0.0; n * k];
    let mut ss = vec![0.0; k];
    let mut constant = vec![false; k];
    for (i, c) in columns.iter().enumerate() {
        constant[i] = c.iter().all(|&v| v == c[0]);
        let (m, _) = mean_and_ss(c);
        let dst = &mut centred[i * n..(i + 1) * n];
        for (d, &v) in dst.iter_mut().zip(c.iter()) {
            *d = v - m;
        }
        ss[i] = dst.iter().map(|d| d * d).sum::<f64>();
    }
    let mut r = vec![vec![0.0; k]; k];
    for i in 0..k {
        let ci = &centred[i * n..(i + 1) * n];
        r[i][i] = if constant[i] { f64::NAN } else { 1.0 };
        for j in (i + 1)..k {
            let v = if constant[i] || constant[j] {
                f64::NAN
            } else {
                let cj = &centred[j * n..(j + 1) * n];
                let s: f64 = ci.iter().zip(cj).map(|(a, b)| a * b).sum();
                // One square root of the product rounds less than a product of roots (so
                // exact linear relations give exactly +-1); fall back when it over/underflows.
                let p = ss[i] * ss[j];
                let den = if p.is_normal() {
                    p.sqrt()
                } else {
                    ss[i].sqrt() * ss[j].sqrt()
                };
                (s / den).clamp(-1.0, 1.0)
            };
            r[i][j] = v;
            r[j][i] = v;
        }
    }
    Ok(r)
}

/// `v` rounded to `digits` significant decimal digits (for compact, compressible logs: the
/// `virtual-experiment` kind writes its channels so). Divides or multiplies by an exact power
/// of ten, so the result is the double nearest the shortest decimal for `digits` <= 15.
/// Zero, non-finite values and `digits >= 17` (every double already has at most 17) are
/// returned as they are.
pub fn round_significant(v: f64, digits: i32) -> f64 {
    if v == 0.0 || !v.is_finite() || digits >= 17 {
        return v;
    }
    let e = v.abs().log10().floor() as i32;
    let k = digits - 1 - e;
    if k >= 0 {
        let scale = 10f64.powi(k);
        (v * scale).round() / scale
    } else {
        let scale = 10f64.powi(-k);
        (v / scale).round() * scale
    }
}

#[cfg(test)]
mod tests {
    // Known answers: the shortest decimals, as printed.
    #[test]
    fn round_significant_known_answers() {
        assert_eq!(round_significant(123.456789, 6), 123.457);
        assert_eq!(round_significant(-0.000123456789, 3), -0.000123);
        assert_eq!(round_significant(987654321.0, 2), 990000000.0);
        assert_eq!(round_significant(0.0, 3), 0.0);
        assert!(round_significant(f64::NAN, 3).is_nan());
        assert_eq!(round_significant(1.0 / 3.0, 17), 1.0 / 3.0);
        assert_eq!(format!("{}", round_significant(9.81234, 3)), "9.81");
    }

    use super::*;

    /// Selection gives the sorted route's quantiles bit for bit: samples with repeats,
    /// signed zeros, one element, and the probabilities 0 and 1.
    #[test]
    fn quantiles_in_place_equal_the_sorted_ones() {
        let mut state: u64 = 0x2545_f491_4f6c_dd1d;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let ps = [0.75, 0.25, 0.5, 0.0, 1.0, 0.999, 0.1];
        for len in [1usize, 2, 3, 10, 101, 1000] {
            let x: Vec<f64> = (0..len)
                .map(|_| match next() % 5 {
                    0 => 0.0,
                    1 => -0.0,
                    2 => 0.25,
                    _ => (next() >> 11) as f64 / (1u64 << 53) as f64 - 0.5,
                })
                .collect();
            let want = quantiles(&x, &ps).unwrap();
            let mut work = x.clone();
            let got = quantiles_in_place(&mut work, &ps).unwrap();
            let bits = |v: &[f64]| v.iter().map(|q| q.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&got), bits(&want), "len {len}");
        }
        assert!(quantiles_in_place(&mut [], &[0.5]).is_err());
        assert!(quantiles_in_place(&mut [1.0], &[1.5]).is_err());
    }

    #[test]
    fn lerp_is_exact_at_ends() {
        assert_eq!(lerp(0.1, 0.7, 0.0), 0.1);
        assert_eq!(lerp(0.1, 0.7, 1.0), 0.7);
    }

    #[test]
    fn corrected_two_pass_beats_naive_on_offset_data() {
        // Var of {1e9 + 4, 1e9 + 7, 1e9 + 13, 1e9 + 16} is 30 (sample), as for {4, 7, 13, 16}
        // (Chan, Golub & LeVeque's classical example, shifted).
        let x = [1e9 + 4.0, 1e9 + 7.0, 1e9 + 13.0, 1e9 + 16.0];
        assert_eq!(mean_and_ss(&x).1 / 3.0, 30.0);
    }
}
