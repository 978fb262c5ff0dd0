//! Event functions, their specification, and the Illinois root finder that locates a sign
//! change on the dense output. See the module docs of [`crate::ode`].

/// The direction of a sign change of an event function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// From negative to zero or positive.
    Rising,
    /// From positive to zero or negative.
    Falling,
    /// Either (only in an [`EventSpec`]; a located [`Event`] is `Rising` or `Falling`).
    Both,
}

/// Which sign changes of one event function count, and whether one ends the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EventSpec {
    /// The sign changes that count.
    pub direction: Direction,
    /// Whether the run stops at the first such sign change.
    pub terminal: bool,
}

impl EventSpec {
    /// A specification from its two fields.
    pub const fn new(direction: Direction, terminal: bool) -> Self {
        Self {
            direction,
            terminal,
        }
    }
}

/// `E` scalar event functions $g_j(t, y)$ of a state with `N` components.
///
/// Every closure `FnMut(f64, &[f64; N], &mut [f64; E])` is an `EventFunctions<N, E>`.
pub trait EventFunctions<const N: usize, const E: usize> {
    /// Writes $g_j(t, y)$, $j = 0..E$, into `g`.
    fn eval(&mut self, t: f64, y: &[f64; N], g: &mut [f64; E]);
}

impl<F, const N: usize, const E: usize> EventFunctions<N, E> for F
where
    F: FnMut(f64, &[f64; N], &mut [f64; E]) + ?Sized,
{
    #[inline]
    fn eval(&mut self, t: f64, y: &[f64; N], g: &mut [f64; E]) {
        self(t, y, g)
    }
}

/// Event functions together with one [`EventSpec`] per function.
#[derive(Debug, Clone)]
pub struct Events<G, const E: usize> {
    /// The functions $g_j(t, y)$.
    pub functions: G,
    /// `specs[j]` applies to $g_j$.
    pub specs: [EventSpec; E],
}

impl<G, const E: usize> Events<G, E> {
    /// Bundles the functions with their specifications.
    pub fn new(functions: G, specs: [EventSpec; E]) -> Self {
        Self { functions, specs }
    }
}

/// A located event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event<const N: usize> {
    /// Index $j$ of the event function.
    pub index: usize,
    /// Time of the sign change \[s\], within the event tolerance after the root.
    pub t: f64,
    /// The state at `t` (from the dense output).
    pub y: [f64; N],
    /// The direction of the sign change (`Rising` or `Falling`).
    pub direction: Direction,
    /// Whether this event ended the run.
    pub terminal: bool,
}

/// No event functions: what [`crate::ode::Dopri5::integrate`] uses.
pub(crate) struct NoEvents;

impl<const N: usize> EventFunctions<N, 0> for NoEvents {
    #[inline]
    fn eval(&mut self, _t: f64, _y: &[f64; N], _g: &mut [f64; 0]) {}
}

/// The sign change from `ga` (start of a step) to `gb` (its end) that counts for `dir`.
#[inline]
pub(crate) fn crossing(dir: Direction, ga: f64, gb: f64) -> Option<Direction> {
    let rising = ga < 0.0 && gb >= 0.0;
    let falling = ga > 0.0 && gb <= 0.0;
    match dir {
        Direction::Rising if rising => Some(Direction::Rising),
        Direction::Falling if falling => Some(Direction::Falling),
        Direction::Both if rising => Some(Direction::Rising),
        Direction::Both if falling => Some(Direction::Falling),
        _ => None,
    }
}

/// Iteration cap of [`locate`]; Illinois converges superlinearly (order about 1.44), so a
/// bracket of a step shrinks below any sensible tolerance in far fewer iterations.
const MAX_ITER: usize = 100;

/// Locates the sign change of `h` in $[a, b]$ with `ha < 0 <= hb` by the Illinois method, to
/// a bracket of width `<= tol` (or `4 eps |b|`, whichever is larger).
///
/// Returns the end of the final bracket on the non-negative side, or `None` if `h` gave a
/// non-finite value. At most [`MAX_ITER`] evaluations.
pub(crate) fn locate(
    mut h: impl FnMut(f64) -> f64,
    mut a: f64,
    mut ha: f64,
    mut b: f64,
    mut hb: f64,
    tol: f64,
) -> Option<f64> {
    debug_assert!(ha < 0.0 && hb >= 0.0 && a <= b);
    // +1: b was replaced in the last iteration; -1: a was.
    let mut last = 0i8;
    for _ in 0..MAX_ITER {
        if hb == 0.0 || b - a <= tol.max(4.0 * f64::EPSILON * b.abs()) {
            break;
        }
        let mut c = b - hb * (b - a) / (hb - ha);
        if !(c > a && c < b) {
            // The secant fell onto an end by rounding: bisect.
            c = 0.5 * (a + b);
            if !(c > a && c < b) {
                break; // adjacent floating-point numbers
            }
        }
        let hc = h(c);
        if !hc.is_finite() {
            return None;
        }
        if hc >= 0.0 {
            b = c;
            hb = hc;
            if last == 1 {
                ha *= 0.5; // a retained twice: the Illinois modification
            }
            last = 1;
        } else {
            a = c;
            ha = hc;
            if last == -1 {
                hb *= 0.5;
            }
            last = -1;
        }
    }
    Some(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_respects_direction_and_zero_ends() {
        use Direction::*;
        assert_eq!(crossing(Rising, -1.0, 1.0), Some(Rising));
        assert_eq!(crossing(Rising, -1.0, 0.0), Some(Rising));
        assert_eq!(crossing(Rising, 1.0, -1.0), None);
        assert_eq!(crossing(Falling, 1.0, -1.0), Some(Falling));
        assert_eq!(crossing(Falling, -1.0, 1.0), None);
        assert_eq!(crossing(Both, 1.0, 0.0), Some(Falling));
        assert_eq!(crossing(Both, -2.0, 3.0), Some(Rising));
        // Leaving zero is not a crossing (it was counted when zero was reached).
        assert_eq!(crossing(Both, 0.0, 1.0), None);
        assert_eq!(crossing(Both, 0.0, -1.0), None);
        assert_eq!(crossing(Both, f64::NAN, 1.0), None);
    }

    #[test]
    fn illinois_locates_roots_to_tolerance() {
        // cos has its root at pi/2; x^3 - 2 at 2^(1/3) (flat-ish on one side, where plain
        // regula falsi stalls); the tolerance is the requested bracket width.
        let tol = 1e-13;
        let r = locate(|t: f64| -t.cos(), 0.0, -1.0, 3.0, -3f64.cos(), tol).unwrap();
        // `r` is on the after side: at or beyond the root, up to rounding of h(r).
        let d = r - std::f64::consts::FRAC_PI_2;
        assert!((-1e-15..=tol).contains(&d), "{d}");
        let mut n = 0;
        let r = locate(
            |t: f64| {
                n += 1;
                t * t * t - 2.0
            },
            0.0,
            -2.0,
            10.0,
            998.0,
            tol,
        )
        .unwrap();
        let root = 2f64.cbrt();
        assert!((-1e-15..=tol).contains(&(r - root)), "{r}");
        assert!(n < 60, "{n} evaluations");
    }

    #[test]
    fn illinois_reports_non_finite() {
        assert!(locate(|_| f64::NAN, 0.0, -1.0, 1.0, 1.0, 1e-12).is_none());
    }
}
