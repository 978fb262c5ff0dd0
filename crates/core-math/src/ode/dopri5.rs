//! The adaptive Dormand-Prince 5(4) integrator with dense output and events. The method, the
//! error norm, the step control and the dense output are stated in the module docs of
//! [`crate::ode`].

use super::events::{NoEvents, crossing, locate};
use super::{
    Cursor, Direction, Event, EventFunctions, EventSpec, Events, Grid, Observer, Solution, Stats,
    Status, System, all_finite, check_span,
};
use crate::error::{Error, Result, check_positive};

// Butcher tableau of Dormand & Prince (1980), Hairer I Table II.5.2; `A7j` = `b_j`.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error coefficients b_i - bhat_i.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output coefficients of DOPRI5 (Hairer I, Sec. II.6; Shampine 1986).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

// Step control of DOPRI5 (Hairer's defaults).
/// Safety factor.
const SAFETY: f64 = 0.9;
/// Smallest step ratio h_new / h.
const FAC_MIN: f64 = 0.2;
/// Largest step ratio h_new / h.
const FAC_MAX: f64 = 10.0;
/// PI (Lund) stabilisation exponent beta.
const BETA: f64 = 0.04;
/// Exponent of the current error: 1/5 - 0.75 beta.
const EXPO1: f64 = 0.2 - 0.75 * BETA;
/// Smallest relative tolerance accepted: 100 eps (as MATLAB `ode45`).
const RTOL_MIN: f64 = 100.0 * f64::EPSILON;

/// Unchecked settings of [`Dopri5`]; [`Dopri5::new`] validates them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings<const N: usize> {
    /// Relative tolerance $r$, in $[100\varepsilon, 1]$. Default $10^{-3}$ (as `ode45`).
    pub rtol: f64,
    /// Absolute tolerance $a_i$ per component [unit of $y_i$], each finite and > 0.
    /// Default $10^{-6}$ (as `ode45`).
    pub atol: [f64; N],
    /// Largest step \[s\], > 0; infinity (the default) means no bound beyond the span.
    pub h_max: f64,
    /// First step \[s\], > 0; `None` (the default) for Hairer's estimate.
    pub h_init: Option<f64>,
    /// Cap on attempted (accepted + rejected) steps, >= 1. Default $10^6$.
    pub max_steps: u64,
    /// Time tolerance of event location \[s\], > 0: the width of the final bracket (never
    /// below $4\varepsilon|t|$). Default $10^{-12}$.
    pub event_tol: f64,
}

impl<const N: usize> Default for Settings<N> {
    fn default() -> Self {
        Self {
            rtol: 1e-3,
            atol: [1e-6; N],
            h_max: f64::INFINITY,
            h_init: None,
            max_steps: 1_000_000,
            event_tol: 1e-12,
        }
    }
}

impl<const N: usize> Settings<N> {
    /// Default settings with relative tolerance `rtol` and the absolute tolerance `atol` for
    /// every component.
    pub fn new(rtol: f64, atol: f64) -> Self {
        Self {
            rtol,
            atol: [atol; N],
            ..Self::default()
        }
    }

    /// Checks every rule stated on the fields (and $N \ge 1$).
    pub fn check(&self) -> Result<()> {
        if N == 0 {
            return Err(Error::InvalidInput(
                "ode: the state must have at least one component (N >= 1)".into(),
            ));
        }
        if !(self.rtol >= RTOL_MIN && self.rtol <= 1.0) {
            return Err(Error::InvalidParameter {
                name: "rtol",
                value: self.rtol,
                reason: "must be in [100 eps, 1], 100 eps = 2.2e-14",
            });
        }
        if let Some(&a) = self.atol.iter().find(|a| !(a.is_finite() && **a > 0.0)) {
            return Err(Error::InvalidParameter {
                name: "atol",
                value: a,
                reason: "every component must be finite and > 0",
            });
        }
        if self.h_max.is_nan() || self.h_max <= 0.0 {
            return Err(Error::InvalidParameter {
                name: "h_max",
                value: self.h_max,
                reason: "must be > 0 (infinity allowed)",
            });
        }
        if let Some(h) = self.h_init {
            check_positive("h_init", h)?;
        }
        if self.max_steps == 0 {
            return Err(Error::InvalidParameter {
                name: "max_steps",
                value: 0.0,
                reason: "must be >= 1",
            });
        }
        check_positive("event_tol", self.event_tol)
    }
}

/// The adaptive Dormand-Prince 5(4) integrator with validated [`Settings`].
///
/// It holds only its settings: a run's state lives on the stack of
/// [`integrate`](Dopri5::integrate), so one integrator may serve many runs (and threads).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dopri5<const N: usize> {
    settings: Settings<N>,
}

impl<const N: usize> Dopri5<N> {
    /// An integrator with `settings`, or the error naming the first rule broken.
    pub fn new(settings: Settings<N>) -> Result<Self> {
        settings.check()?;
        Ok(Self { settings })
    }

    /// The settings.
    pub fn settings(&self) -> &Settings<N> {
        &self.settings
    }

    /// Integrates $\dot y = f(t, y)$ from `y0` at `t_span.0` to `t_span.1` \[s\], sending the
    /// state at the times of `grid` to `observer`.
    ///
    /// `Err` for a non-finite `y0` or span, $t_{end} < t_0$, or an invalid `grid`; otherwise
    /// a [`Solution`] whose status says how the run ended. $t_{end} = t_0$ is allowed.
    pub fn integrate<S, O>(
        &self,
        system: &mut S,
        t_span: (f64, f64),
        y0: &[f64; N],
        grid: Grid<'_>,
        observer: &mut O,
    ) -> Result<Solution<N>>
    where
        S: System<N> + ?Sized,
        O: Observer<N> + ?Sized,
    {
        self.run(system, t_span, y0, grid, observer, &mut NoEvents, &[])
    }

    /// As [`integrate`](Dopri5::integrate), and locates the sign changes of `events`,
    /// reporting each to [`Observer::event`] in time order among the samples; a terminal
    /// event ends the run with [`Status::TerminalEvent`] at the event time.
    ///
    /// A non-finite event function value ends the run with [`Status::NonFiniteEvent`] at the
    /// start of the step where it occurred.
    pub fn integrate_with_events<S, O, G, const E: usize>(
        &self,
        system: &mut S,
        t_span: (f64, f64),
        y0: &[f64; N],
        grid: Grid<'_>,
        observer: &mut O,
        events: &mut Events<G, E>,
    ) -> Result<Solution<N>>
    where
        S: System<N> + ?Sized,
        O: Observer<N> + ?Sized,
        G: EventFunctions<N, E>,
    {
        let Events { functions, specs } = events;
        self.run(system, t_span, y0, grid, observer, functions, specs)
    }

    #[allow(clippy::too_many_arguments)] // private: the two public entry points forward here
    fn run<S, O, G, const E: usize>(
        &self,
        sys: &mut S,
        t_span: (f64, f64),
        y0: &[f64; N],
        grid: Grid<'_>,
        obs: &mut O,
        evf: &mut G,
        specs: &[EventSpec; E],
    ) -> Result<Solution<N>>
    where
        S: System<N> + ?Sized,
        O: Observer<N> + ?Sized,
        G: EventFunctions<N, E> + ?Sized,
    {
        check_span(t_span, y0)?;
        let (t0, t_end) = t_span;
        let mut cursor = Cursor::new(grid, t0, t_end)?;
        let set = &self.settings;
        let mut stats = Stats::default();
        let mut t = t0;
        let mut y = *y0;
        let mut k = [[0.0; N]; 7];
        let mut y1 = [0.0; N];
        let mut buf = [0.0; N];
        let end = |status, t, y, stats, h_next| {
            Ok(Solution {
                status,
                t,
                y,
                stats,
                h_next,
            })
        };

        cursor.emit(t0, obs, &mut buf, |_, out| *out = y);
        if cursor.is_steps() {
            obs.sample(t0, &y);
        }
        let h_guess = set.h_init.unwrap_or(0.0);
        sys.rhs(t, &y, &mut k[0]);
        stats.evaluations += 1;
        if !all_finite(&k[0]) {
            return end(Status::NonFiniteState, t, y, stats, h_guess);
        }
        let mut g_old = [0.0; E];
        evf.eval(t, &y, &mut g_old);
        if let Some(index) = first_non_finite(&g_old) {
            return end(Status::NonFiniteEvent { index }, t, y, stats, h_guess);
        }
        if t_end == t0 {
            return end(Status::Finished, t, y, stats, h_guess);
        }
        let span = t_end - t0;
        let mut h = match set.h_init {
            Some(h) => h,
            None => self.initial_step(sys, t0, &y, &k[0], span, &mut stats),
        }
        .min(set.h_max)
        .min(span);

        let mut facold = 1e-4_f64;
        // The previous attempt was rejected / the most recent rejection had non-finite values.
        let mut reject = false;
        let mut nonfinite_reject = false;
        loop {
            if stats.steps + stats.rejected >= set.max_steps {
                return end(Status::MaxStepsReached, t, y, stats, h);
            }
            // Hairer's rule: stretch the step to the end if it would leave less than 1 %.
            let last = t + 1.01 * h >= t_end;
            if last {
                h = t_end - t;
            } else if h <= 16.0 * f64::EPSILON * t.abs() || t + h == t {
                let status = if nonfinite_reject {
                    Status::NonFiniteState
                } else {
                    Status::StepSizeUnderflow
                };
                return end(status, t, y, stats, h);
            }
            let t1 = if last { t_end } else { t + h };
            trial_step(sys, t, h, t1, &y, &mut k, &mut y1);
            stats.evaluations += 6;
            let err = error_norm(h, &k, &y, &y1, &set.atol, set.rtol);
            if !(err.is_finite() && all_finite(&y1)) {
                stats.rejected += 1;
                reject = true;
                nonfinite_reject = true;
                h *= FAC_MIN;
                continue;
            }
            let fac11 = err.powf(EXPO1);
            if err > 1.0 {
                stats.rejected += 1;
                reject = true;
                nonfinite_reject = false;
                h /= (fac11 / SAFETY).min(1.0 / FAC_MIN);
                continue;
            }

            // Accepted.
            let fac = (fac11 / facold.powf(BETA) / SAFETY).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
            let mut h_new = h / fac;
            if reject {
                h_new = h_new.min(h);
            }
            let h_new = h_new.min(set.h_max);
            facold = err.max(1e-4);
            reject = false;
            stats.steps += 1;

            let mut dense: Option<Dense<N>> = None;
            if E > 0 {
                let mut g_new = [0.0; E];
                evf.eval(t1, &y1, &mut g_new);
                if let Some(index) = first_non_finite(&g_new) {
                    return end(Status::NonFiniteEvent { index }, t, y, stats, h);
                }
                let mut found = [(0.0_f64, 0_usize, Direction::Both); E];
                let mut n_found = 0;
                for j in 0..E {
                    let Some(dir) = crossing(specs[j].direction, g_old[j], g_new[j]) else {
                        continue;
                    };
                    let s = if dir == Direction::Rising { 1.0 } else { -1.0 };
                    let te = if g_new[j] == 0.0 {
                        t1
                    } else {
                        let dn = dense.get_or_insert_with(|| Dense::new(t, h, &y, &y1, &k));
                        let mut yt = [0.0; N];
                        let mut gt = [0.0; E];
                        let located = locate(
                            |tau| {
                                dn.eval(tau, &mut yt);
                                evf.eval(tau, &yt, &mut gt);
                                s * gt[j]
                            },
                            t,
                            s * g_old[j],
                            t1,
                            s * g_new[j],
                            set.event_tol,
                        );
                        match located {
                            Some(te) => te,
                            None => {
                                return end(Status::NonFiniteEvent { index: j }, t, y, stats, h);
                            }
                        }
                    };
                    found[n_found] = (te, j, dir);
                    n_found += 1;
                }
                // Time order, ties by index (a total order, so an unstable sort is exact).
                found[..n_found].sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                for &(te, j, direction) in &found[..n_found] {
                    let dn = dense.get_or_insert_with(|| Dense::new(t, h, &y, &y1, &k));
                    let eval = |tau: f64, out: &mut [f64; N]| {
                        if tau == t1 {
                            *out = y1;
                        } else {
                            dn.eval(tau, out);
                        }
                    };
                    cursor.emit(te, obs, &mut buf, eval);
                    let mut ye = [0.0; N];
                    eval(te, &mut ye);
                    let terminal = specs[j].terminal;
                    if terminal && cursor.is_steps() {
                        obs.sample(te, &ye);
                    }
                    obs.event(&Event {
                        index: j,
                        t: te,
                        y: ye,
                        direction,
                        terminal,
                    });
                    stats.events += 1;
                    if terminal {
                        return end(Status::TerminalEvent { index: j }, te, ye, stats, h_new);
                    }
                }
                g_old = g_new;
            }

            if cursor.peek().is_some_and(|ts| ts <= t1) {
                let dn = dense.get_or_insert_with(|| Dense::new(t, h, &y, &y1, &k));
                cursor.emit(t1, obs, &mut buf, |tau, out| {
                    if tau == t1 {
                        *out = y1;
                    } else {
                        dn.eval(tau, out);
                    }
                });
            }
            if cursor.is_steps() {
                obs.sample(t1, &y1);
            }
            t = t1;
            y = y1;
            k[0] = k[6];
            if last {
                return end(Status::Finished, t, y, stats, h_new);
            }
            h = h_new;
        }
    }

    /// Hairer's initial step (`HINIT` of `DOPRI5`, order 5): a step whose explicit Euler
    /// error estimate is about 0.01 in the error norm; one extra evaluation.
    #[allow(clippy::needless_range_loop)] // index loops read as the formulas
    fn initial_step<S>(
        &self,
        sys: &mut S,
        t0: f64,
        y0: &[f64; N],
        f0: &[f64; N],
        span: f64,
        stats: &mut Stats,
    ) -> f64
    where
        S: System<N> + ?Sized,
    {
        let set = &self.settings;
        let mut sk = [0.0; N];
        let (mut dnf, mut dny) = (0.0, 0.0);
        for i in 0..N {
            sk[i] = set.atol[i] + set.rtol * y0[i].abs();
            dnf += (f0[i] / sk[i]).powi(2);
            dny += (y0[i] / sk[i]).powi(2);
        }
        let h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            0.01 * (dny / dnf).sqrt()
        };
        let h = h.min(set.h_max).min(span);
        let mut y1 = [0.0; N];
        for i in 0..N {
            y1[i] = y0[i] + h * f0[i];
        }
        let mut f1 = [0.0; N];
        sys.rhs(t0 + h, &y1, &mut f1);
        stats.evaluations += 1;
        let mut der2 = 0.0;
        for i in 0..N {
            der2 += ((f1[i] - f0[i]) / sk[i]).powi(2);
        }
        let der2 = der2.sqrt() / h;
        // f64::max ignores a NaN from a non-finite f1; the step itself will then shrink.
        let der12 = der2.max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(0.2)
        };
        let h = (100.0 * h).min(h1).min(set.h_max).min(span);
        if h.is_finite() && h > 0.0 {
            h
        } else {
            span.min(1e-6).min(set.h_max)
        }
    }
}

fn first_non_finite<const E: usize>(g: &[f64; E]) -> Option<usize> {
    g.iter().position(|v| !v.is_finite())
}

/// One Dormand-Prince step of size `h` from `(t, y)` to `t1` ($= t + h$, given so that the
/// last step ends exactly on $t_{end}$). On entry `k[0]` $= f(t, y)$; on exit `k` holds the
/// seven stage derivatives, `k[6]` $= f(t_1, y_1)$, and `y1` the fifth-order solution.
#[inline]
#[allow(clippy::needless_range_loop)] // index loops read as the tableau and vectorise well
fn trial_step<S, const N: usize>(
    sys: &mut S,
    t: f64,
    h: f64,
    t1: f64,
    y: &[f64; N],
    k: &mut [[f64; N]; 7],
    y1: &mut [f64; N],
) where
    S: System<N> + ?Sized,
{
    let mut yt = [0.0; N];
    for i in 0..N {
        yt[i] = y[i] + h * (A21 * k[0][i]);
    }
    sys.rhs(t + C2 * h, &yt, &mut k[1]);
    for i in 0..N {
        yt[i] = y[i] + h * (A31 * k[0][i] + A32 * k[1][i]);
    }
    sys.rhs(t + C3 * h, &yt, &mut k[2]);
    for i in 0..N {
        yt[i] = y[i] + h * (A41 * k[0][i] + A42 * k[1][i] + A43 * k[2][i]);
    }
    sys.rhs(t + C4 * h, &yt, &mut k[3]);
    for i in 0..N {
        yt[i] = y[i] + h * (A51 * k[0][i] + A52 * k[1][i] + A53 * k[2][i] + A54 * k[3][i]);
    }
    sys.rhs(t + C5 * h, &yt, &mut k[4]);
    for i in 0..N {
        yt[i] = y[i]
            + h * (A61 * k[0][i] + A62 * k[1][i] + A63 * k[2][i] + A64 * k[3][i] + A65 * k[4][i]);
    }
    sys.rhs(t1, &yt, &mut k[5]);
    for i in 0..N {
        y1[i] = y[i]
            + h * (A71 * k[0][i] + A73 * k[2][i] + A74 * k[3][i] + A75 * k[4][i] + A76 * k[5][i]);
    }
    sys.rhs(t1, y1, &mut k[6]);
}

/// Hairer's error norm of the step (see the module docs).
#[inline]
#[allow(clippy::needless_range_loop)]
fn error_norm<const N: usize>(
    h: f64,
    k: &[[f64; N]; 7],
    y: &[f64; N],
    y1: &[f64; N],
    atol: &[f64; N],
    rtol: f64,
) -> f64 {
    let mut acc = 0.0;
    for i in 0..N {
        let e = h
            * (E1 * k[0][i]
                + E3 * k[2][i]
                + E4 * k[3][i]
                + E5 * k[4][i]
                + E6 * k[5][i]
                + E7 * k[6][i]);
        let sk = atol[i] + rtol * y[i].abs().max(y1[i].abs());
        let q = e / sk;
        acc += q * q;
    }
    (acc / N as f64).sqrt()
}

/// The dense-output polynomial of one accepted step (`CONTD5` of `DOPRI5`).
#[derive(Debug, Clone, Copy)]
struct Dense<const N: usize> {
    t: f64,
    h: f64,
    r: [[f64; N]; 5],
}

impl<const N: usize> Dense<N> {
    #[allow(clippy::needless_range_loop)]
    fn new(t: f64, h: f64, y: &[f64; N], y1: &[f64; N], k: &[[f64; N]; 7]) -> Self {
        let mut r = [[0.0; N]; 5];
        for i in 0..N {
            let ydiff = y1[i] - y[i];
            let bspl = h * k[0][i] - ydiff;
            r[0][i] = y[i];
            r[1][i] = ydiff;
            r[2][i] = bspl;
            r[3][i] = ydiff - h * k[6][i] - bspl;
            r[4][i] = h
                * (D1 * k[0][i]
                    + D3 * k[2][i]
                    + D4 * k[3][i]
                    + D5 * k[4][i]
                    + D6 * k[5][i]
                    + D7 * k[6][i]);
        }
        Self { t, h, r }
    }

    /// Writes the interpolated state at `tau` (within the step) into `out`.
    #[inline]
    #[allow(clippy::needless_range_loop)]
    fn eval(&self, tau: f64, out: &mut [f64; N]) {
        let th = (tau - self.t) / self.h;
        let th1 = 1.0 - th;
        let r = &self.r;
        for i in 0..N {
            out[i] = r[0][i] + th * (r[1][i] + th1 * (r[2][i] + th * (r[3][i] + th1 * r[4][i])));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const B: [f64; 7] = [A71, 0.0, A73, A74, A75, A76, 0.0];

    /// A scalar right-hand side as a trait object, for the fixed-step helpers.
    type Rhs1<'a> = &'a mut dyn FnMut(f64, &[f64; 1], &mut [f64; 1]);
    const C: [f64; 7] = [0.0, C2, C3, C4, C5, 1.0, 1.0];

    fn tableau() -> [[f64; 7]; 7] {
        let mut a = [[0.0; 7]; 7];
        a[1][0] = A21;
        a[2][..2].copy_from_slice(&[A31, A32]);
        a[3][..3].copy_from_slice(&[A41, A42, A43]);
        a[4][..4].copy_from_slice(&[A51, A52, A53, A54]);
        a[5][..5].copy_from_slice(&[A61, A62, A63, A64, A65]);
        a[6][..6].copy_from_slice(&[A71, 0.0, A73, A74, A75, A76]);
        a
    }

    /// The coefficients as typed satisfy the row-sum conditions and the Butcher order
    /// conditions up to order 5 (Hairer I, Table II.2.2) for b, and up to order 4 for the
    /// embedded bhat = b - e; to rounding (1e-14 on sums of O(10) terms of size O(10)).
    #[test]
    fn tableau_satisfies_order_conditions() {
        let a = tableau();
        for i in 0..7 {
            let s: f64 = a[i].iter().sum();
            assert!((s - C[i]).abs() < 1e-14, "row {i}");
        }
        let e = [E1, 0.0, E3, E4, E5, E6, E7];
        let bhat: Vec<f64> = (0..7).map(|i| B[i] - e[i]).collect();
        let ac: Vec<f64> = (0..7)
            .map(|i| (0..7).map(|j| a[i][j] * C[j]).sum())
            .collect();
        let ac2: Vec<f64> = (0..7)
            .map(|i| (0..7).map(|j| a[i][j] * C[j] * C[j]).sum())
            .collect();
        let aac: Vec<f64> = (0..7)
            .map(|i| (0..7).map(|j| a[i][j] * ac[j]).sum())
            .collect();
        let dot = |w: &[f64], f: &dyn Fn(usize) -> f64| (0..7).map(|i| w[i] * f(i)).sum::<f64>();
        // (weights, max order to check)
        for (w, order) in [(&B[..], 5), (&bhat[..], 4)] {
            let mut conds: Vec<(f64, f64)> = vec![
                (dot(w, &|_| 1.0), 1.0),
                (dot(w, &|i| C[i]), 0.5),
                (dot(w, &|i| C[i].powi(2)), 1.0 / 3.0),
                (dot(w, &|i| ac[i]), 1.0 / 6.0),
                (dot(w, &|i| C[i].powi(3)), 0.25),
                (dot(w, &|i| C[i] * ac[i]), 1.0 / 8.0),
                (dot(w, &|i| ac2[i]), 1.0 / 12.0),
                (dot(w, &|i| aac[i]), 1.0 / 24.0),
            ];
            if order >= 5 {
                conds.push((dot(w, &|i| C[i].powi(4)), 0.2));
                conds.push((dot(w, &|i| C[i] * C[i] * ac[i]), 0.1));
                conds.push((dot(w, &|i| ac[i] * ac[i]), 1.0 / 20.0));
                conds.push((dot(w, &|i| C[i] * ac2[i]), 1.0 / 15.0));
                conds.push((dot(w, &|i| C[i] * aac[i]), 1.0 / 30.0));
            }
            for (n, (got, want)) in conds.iter().enumerate() {
                assert!((got - want).abs() < 1e-14, "condition {n}: {got} vs {want}");
            }
        }
    }

    /// Fixed steps of the fifth-order solution on y' = -y + cos t (closed form
    /// y = (cos t + sin t)/2 + e^{-t}/2 for y(0) = 1) converge with order 5: halving h divides
    /// the global error at t = 2 by 2^5 = 32. The observed order over h = 0.2, 0.1, 0.05 must
    /// lie in [4.7, 5.3] (the asymptotic regime is reached to a few percent at these h).
    #[test]
    fn fixed_step_global_order_is_five() {
        let exact = |t: f64| 0.5 * (t.cos() + t.sin()) + 0.5 * (-t).exp();
        let mut f = |t: f64, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = -y[0] + t.cos();
        let run = |f: Rhs1<'_>, n: usize| {
            let h = 2.0 / n as f64;
            let mut y = [1.0];
            let mut k = [[0.0; 1]; 7];
            let mut y1 = [0.0];
            for s in 0..n {
                let t = s as f64 * h;
                f(t, &y, &mut k[0]);
                trial_step(f, t, h, t + h, &y, &mut k, &mut y1);
                y = y1;
            }
            (y[0] - exact(2.0)).abs()
        };
        let errs: Vec<f64> = [10, 20, 40].iter().map(|&n| run(&mut f, n)).collect();
        for w in errs.windows(2) {
            let p = (w[0] / w[1]).log2();
            assert!((4.7..=5.3).contains(&p), "order {p}, errors {errs:?}");
        }
    }

    /// The local error estimate (5th minus 4th order) of one step from the exact value
    /// scales as h^5 (the embedded method has order 4): halving h divides it by about 32,
    /// observed order in [4.7, 5.3].
    #[test]
    fn embedded_error_estimate_scales_as_h5() {
        let mut f = |t: f64, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = -y[0] + t.cos();
        let est = |f: Rhs1<'_>, h: f64| {
            let mut k = [[0.0; 1]; 7];
            let mut y1 = [0.0];
            f(0.0, &[1.0], &mut k[0]);
            trial_step(f, 0.0, h, h, &[1.0], &mut k, &mut y1);
            // rtol tiny, atol 1: the norm is |err| itself.
            error_norm(h, &k, &[1.0], &y1, &[1.0], 0.0)
        };
        let e: Vec<f64> = [0.2, 0.1, 0.05].iter().map(|&h| est(&mut f, h)).collect();
        for w in e.windows(2) {
            let p = (w[0] / w[1]).log2();
            assert!((4.7..=5.3).contains(&p), "order {p}, estimates {e:?}");
        }
    }

    /// The continuous extension matches y and y1 at the step ends exactly, has the slope
    /// k1 at theta = 0, and is of order 4: its local error at theta = 1/2 of one step from
    /// the exact value scales as h^5 (observed order in [4.6, 5.4] for h = 0.1 ... 0.025;
    /// at h = 0.4 the error is not yet asymptotic, the ratio there is 18 rather than 32).
    #[test]
    fn dense_output_order_and_end_conditions() {
        let exact = |t: f64| 0.5 * (t.cos() + t.sin()) + 0.5 * (-t).exp();
        let mut f = |t: f64, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = -y[0] + t.cos();
        let mut errs = Vec::new();
        for h in [0.1, 0.05, 0.025] {
            let mut k = [[0.0; 1]; 7];
            let mut y1 = [0.0];
            f(0.0, &[1.0], &mut k[0]);
            trial_step(&mut f, 0.0, h, h, &[1.0], &mut k, &mut y1);
            let d = Dense::new(0.0, h, &[1.0], &y1, &k);
            let mut out = [0.0];
            d.eval(0.0, &mut out);
            assert_eq!(out[0], 1.0);
            d.eval(h, &mut out);
            assert!((out[0] - y1[0]).abs() <= 4.0 * f64::EPSILON);
            // Slope at 0 by a centred difference of the polynomial: k1 = f(0, 1) = 0.
            let eps = 1e-6 * h;
            let (mut a, mut b) = ([0.0], [0.0]);
            d.eval(eps, &mut a);
            d.eval(-eps, &mut b);
            assert!(((a[0] - b[0]) / (2.0 * eps) - k[0][0]).abs() < 1e-8);
            d.eval(0.5 * h, &mut out);
            errs.push((out[0] - exact(0.5 * h)).abs());
        }
        for w in errs.windows(2) {
            let p = (w[0] / w[1]).log2();
            assert!((4.6..=5.4).contains(&p), "order {p}, errors {errs:?}");
        }
    }

    #[test]
    fn settings_validation_rules() {
        let ok = Settings::<2>::new(1e-6, 1e-9);
        assert!(Dopri5::new(ok).is_ok());
        assert!(Dopri5::new(Settings::<2>::default()).is_ok());
        let bad = |s: Settings<2>| Dopri5::new(s).is_err();
        assert!(bad(Settings { rtol: 0.0, ..ok }));
        assert!(bad(Settings { rtol: -1e-6, ..ok }));
        assert!(bad(Settings {
            rtol: f64::NAN,
            ..ok
        }));
        assert!(bad(Settings { rtol: 1e-16, ..ok }));
        assert!(bad(Settings { rtol: 2.0, ..ok }));
        assert!(bad(Settings {
            atol: [1e-9, 0.0],
            ..ok
        }));
        assert!(bad(Settings {
            atol: [f64::NAN, 1e-9],
            ..ok
        }));
        assert!(bad(Settings {
            atol: [1e-9, f64::INFINITY],
            ..ok
        }));
        assert!(bad(Settings { h_max: 0.0, ..ok }));
        assert!(bad(Settings {
            h_max: f64::NAN,
            ..ok
        }));
        assert!(!bad(Settings {
            h_max: f64::INFINITY,
            ..ok
        }));
        assert!(bad(Settings {
            h_init: Some(0.0),
            ..ok
        }));
        assert!(bad(Settings {
            h_init: Some(f64::INFINITY),
            ..ok
        }));
        assert!(bad(Settings { max_steps: 0, ..ok }));
        assert!(bad(Settings {
            event_tol: 0.0,
            ..ok
        }));
        assert!(Dopri5::new(Settings::<0>::default()).is_err());
        let e = Dopri5::new(Settings { rtol: 0.0, ..ok }).unwrap_err();
        assert!(e.to_string().contains("rtol"), "{e}");
    }
}
