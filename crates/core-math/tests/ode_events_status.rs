//! Events (location, direction, terminal or not, ordering, restarts) and the statuses of runs
//! that cannot continue (non-finite values, step-size underflow, step cap), plus bad input.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use core_math::Error;
use core_math::ode::{
    Direction, Dopri5, Event, EventSpec, Events, Grid, NoOutput, Observer, Rk4, Settings, Status,
};
use std::f64::consts::PI;

const G: f64 = 9.81; // [m/s^2]

/// Falling body, state [z, v] with z up [m, m/s].
fn free_fall(_t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
    dy[0] = y[1];
    dy[1] = -G;
}

/// Records samples and events in the order they arrive.
#[derive(Default)]
struct Log {
    samples: Vec<(f64, [f64; 2])>,
    events: Vec<Event<2>>,
    order: Vec<f64>,
}

impl Observer<2> for Log {
    fn sample(&mut self, t: f64, y: &[f64; 2]) {
        self.samples.push((t, *y));
        self.order.push(t);
    }
    fn event(&mut self, event: &Event<2>) {
        self.events.push(*event);
        self.order.push(event.t);
    }
}

/// A body dropped from h0 = 10 m hits z = 0 at t* = sqrt(2 h0 / g) (free fall). The solution
/// is quadratic, which DOPRI5 and its dense output reproduce to rounding, so the located time
/// is within the event tolerance (1e-12 s) plus rounding (1e-15 relative) of t*, on the after
/// side of the root, and the state there has z within |v| * 1e-12 of zero.
#[test]
fn falling_body_terminal_event_located_to_tolerance() {
    let h0 = 10.0;
    let t_star = (2.0 * h0 / G).sqrt();
    let s = Dopri5::new(Settings::new(1e-6, 1e-9)).unwrap();
    let mut events = Events::new(
        |_t: f64, y: &[f64; 2], g: &mut [f64; 1]| g[0] = y[0],
        [EventSpec::new(Direction::Falling, true)],
    );
    let mut log = Log::default();
    let sol = s
        .integrate_with_events(
            &mut free_fall,
            (0.0, 10.0),
            &[h0, 0.0],
            Grid::Uniform {
                start: 0.0,
                dt: 0.1,
            },
            &mut log,
            &mut events,
        )
        .unwrap();
    assert_eq!(sol.status, Status::TerminalEvent { index: 0 });
    let slack = 1e-12 + 1e-15 * t_star;
    assert!(
        sol.t >= t_star - 1e-15 && sol.t - t_star <= slack,
        "t = {}, t* = {t_star}, diff {}",
        sol.t,
        sol.t - t_star
    );
    assert!(sol.y[0] <= 1e-14 && sol.y[0].abs() <= G * t_star * slack);
    assert_eq!(log.events.len(), 1);
    let e = log.events[0];
    assert_eq!(
        (e.index, e.direction, e.terminal),
        (0, Direction::Falling, true)
    );
    assert_eq!((e.t, e.y), (sol.t, sol.y));
    // Samples at 0.0, 0.1, ..., 1.4 (t* = 1.428 s), none after the event.
    assert_eq!(log.samples.len(), 15);
    assert!(log.samples.iter().all(|(t, _)| *t <= sol.t));
    assert_eq!(sol.stats.events, 1);
}

/// A bouncing ball restarted at each terminal impact with v -> -e v (e = 0.8). Closed form:
/// the first impact at t1 = sqrt(2 h0/g) with speed v1 = g t1, then flights of 2 e^k v1 / g.
/// A restart from the reported event state (on the after side, z <= 0, moving up) must not
/// find the same crossing again. Times within 1e-9 s after five impacts (each impact adds at
/// most the event tolerance 1e-12 s and its effect on the next flight).
#[test]
fn bouncing_ball_restarts_from_terminal_events() {
    let (h0, e) = (2.0, 0.8_f64);
    let t1 = (2.0 * h0 / G).sqrt();
    let v1 = G * t1;
    let mut expected = vec![t1];
    for k in 1..5 {
        let last = *expected.last().unwrap();
        expected.push(last + 2.0 * e.powi(k) * v1 / G);
    }
    let s = Dopri5::new(Settings::new(1e-8, 1e-10)).unwrap();
    let mut events = Events::new(
        |_t: f64, y: &[f64; 2], g: &mut [f64; 1]| g[0] = y[0],
        [EventSpec::new(Direction::Falling, true)],
    );
    let (mut t, mut y) = (0.0, [h0, 0.0]);
    let mut impacts = Vec::new();
    while impacts.len() < expected.len() {
        let sol = s
            .integrate_with_events(
                &mut free_fall,
                (t, 100.0),
                &y,
                Grid::None,
                &mut NoOutput,
                &mut events,
            )
            .unwrap();
        assert_eq!(sol.status, Status::TerminalEvent { index: 0 });
        impacts.push(sol.t);
        t = sol.t;
        y = [sol.y[0], -e * sol.y[1]];
    }
    for (k, (got, want)) in impacts.iter().zip(&expected).enumerate() {
        assert!((got - want).abs() < 1e-9, "impact {k}: {got} vs {want}");
    }
}

/// y = [sin t, cos t] over [0, 10 pi + 0.5]: sin changes sign at k pi, k = 1..10 (t = 0 is a
/// start at zero and does not count): 10 crossings in both directions, 5 rising (even k) and 5
/// falling (odd k), all non-terminal. Times within 1e-8 of k pi: the global error at rtol
/// 1e-10 is about 1.25e-10 per period (oscillator test), times 5 periods, divided by the slope
/// |cos(k pi)| = 1.
#[test]
fn zero_crossings_of_sine_by_direction() {
    let s = Dopri5::new(Settings::new(1e-10, 1e-12)).unwrap();
    let mut osc = |_t: f64, y: &[f64; 2], dy: &mut [f64; 2]| {
        dy[0] = y[1];
        dy[1] = -y[0];
    };
    let mut events = Events::new(
        |_t: f64, y: &[f64; 2], g: &mut [f64; 3]| *g = [y[0]; 3],
        [
            EventSpec::new(Direction::Both, false),
            EventSpec::new(Direction::Rising, false),
            EventSpec::new(Direction::Falling, false),
        ],
    );
    let mut log = Log::default();
    let t_end = 10.0 * PI + 0.5;
    let sol = s
        .integrate_with_events(
            &mut osc,
            (0.0, t_end),
            &[0.0, 1.0],
            Grid::None,
            &mut log,
            &mut events,
        )
        .unwrap();
    assert_eq!(sol.status, Status::Finished);
    assert_eq!(sol.t, t_end);
    assert_eq!(sol.stats.events, 20);
    let of = |j: usize| -> Vec<&Event<2>> { log.events.iter().filter(|e| e.index == j).collect() };
    let (both, rising, falling) = (of(0), of(1), of(2));
    assert_eq!((both.len(), rising.len(), falling.len()), (10, 5, 5));
    for (k, e) in both.iter().enumerate() {
        let want = (k + 1) as f64 * PI;
        assert!((e.t - want).abs() < 1e-8, "crossing {k}: {} vs {want}", e.t);
        let dir = if k % 2 == 0 {
            Direction::Falling
        } else {
            Direction::Rising
        };
        assert_eq!(e.direction, dir);
        assert!(!e.terminal);
    }
    assert!(rising.iter().all(|e| e.direction == Direction::Rising));
    assert!(falling.iter().all(|e| e.direction == Direction::Falling));
    // Reported in time order.
    assert!(log.order.windows(2).all(|w| w[0] <= w[1]));
}

/// Several events in one long step are reported in time order, interleaved with the samples,
/// and the terminal one ends the run; g_j = t - t_j is linear, so the times are exact to the
/// event tolerance.
#[test]
fn events_within_one_step_are_ordered_and_terminal_stops() {
    let s = Dopri5::new(Settings::new(1e-6, 1e-9)).unwrap();
    let mut still = |_t: f64, _y: &[f64; 2], dy: &mut [f64; 2]| *dy = [0.0, 0.0];
    let mut events = Events::new(
        |t: f64, _y: &[f64; 2], g: &mut [f64; 3]| *g = [t - 0.5, t - 0.3, 0.7 - t],
        [
            EventSpec::new(Direction::Rising, false),
            EventSpec::new(Direction::Both, false),
            EventSpec::new(Direction::Falling, true),
        ],
    );
    let mut log = Log::default();
    let sol = s
        .integrate_with_events(
            &mut still,
            (0.0, 1.0),
            &[1.0, 2.0],
            Grid::Uniform {
                start: 0.0,
                dt: 0.1,
            },
            &mut log,
            &mut events,
        )
        .unwrap();
    assert_eq!(sol.status, Status::TerminalEvent { index: 2 });
    let got: Vec<(usize, f64)> = log.events.iter().map(|e| (e.index, e.t)).collect();
    let want = [(1, 0.3), (0, 0.5), (2, 0.7)];
    assert_eq!(got.len(), 3);
    for ((gi, gt), (wi, wt)) in got.iter().zip(want) {
        assert_eq!(*gi, wi);
        assert!((gt - wt).abs() <= 1e-12, "{gt} vs {wt}");
    }
    assert!((sol.t - 0.7).abs() <= 1e-12);
    assert_eq!(sol.y, [1.0, 2.0]);
    assert!(log.order.windows(2).all(|w| w[0] <= w[1]));
    assert!(log.samples.iter().all(|(t, _)| *t <= sol.t));
    assert_eq!(log.samples.len(), 7); // 0.0 ..= 0.6 (0.7 as 7 * 0.1 lies after the event)
}

/// With `Grid::Steps`, a terminal event adds a final sample at the event time.
#[test]
fn steps_grid_ends_with_the_terminal_event_sample() {
    let s = Dopri5::new(Settings::new(1e-6, 1e-9)).unwrap();
    let mut events = Events::new(
        |_t: f64, y: &[f64; 2], g: &mut [f64; 1]| g[0] = y[0],
        [EventSpec::new(Direction::Falling, true)],
    );
    let mut log = Log::default();
    let sol = s
        .integrate_with_events(
            &mut free_fall,
            (0.0, 10.0),
            &[1.0, 0.0],
            Grid::Steps,
            &mut log,
            &mut events,
        )
        .unwrap();
    assert_eq!(log.samples.len() as u64, sol.stats.steps + 1);
    assert_eq!(log.samples.last().unwrap().0, sol.t);
}

#[test]
fn non_finite_event_function_is_a_status() {
    let s = Dopri5::new(Settings::new(1e-6, 1e-9)).unwrap();
    let mut events = Events::new(
        |t: f64, _y: &[f64; 2], g: &mut [f64; 2]| *g = [1.0, if t > 0.5 { f64::NAN } else { 1.0 }],
        [EventSpec::new(Direction::Both, false); 2],
    );
    let mut osc = |_t: f64, y: &[f64; 2], dy: &mut [f64; 2]| *dy = [y[1], -y[0]];
    let sol = s
        .integrate_with_events(
            &mut osc,
            (0.0, 2.0),
            &[1.0, 0.0],
            Grid::None,
            &mut NoOutput,
            &mut events,
        )
        .unwrap();
    assert_eq!(sol.status, Status::NonFiniteEvent { index: 1 });
    assert!(sol.t <= 0.5);
}

#[test]
fn non_finite_rhs_at_start_is_a_status() {
    let s = Dopri5::new(Settings::<1>::new(1e-6, 1e-9)).unwrap();
    let mut f = |_t: f64, _y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = f64::NAN;
    let sol = s
        .integrate(&mut f, (0.0, 1.0), &[1.0], Grid::None, &mut NoOutput)
        .unwrap();
    assert_eq!(sol.status, Status::NonFiniteState);
    assert_eq!((sol.t, sol.y, sol.stats.evaluations), (0.0, [1.0], 1));
}

/// The right-hand side is NaN beyond t = 0.5: the run closes in on 0.5 by rejecting steps
/// and ends with NonFiniteState there (within 1e-9 s), having output only samples it reached.
#[test]
fn non_finite_rhs_later_stops_where_it_starts() {
    let s = Dopri5::new(Settings::<1>::new(1e-6, 1e-9)).unwrap();
    let mut f = |t: f64, _y: &[f64; 1], dy: &mut [f64; 1]| {
        dy[0] = if t <= 0.5 { 1.0 } else { f64::NAN };
    };
    let mut samples = Vec::new();
    let sol = s
        .integrate(
            &mut f,
            (0.0, 1.0),
            &[0.0],
            Grid::Uniform {
                start: 0.0,
                dt: 0.1,
            },
            &mut |t: f64, y: &[f64; 1]| samples.push((t, y[0])),
        )
        .unwrap();
    assert_eq!(sol.status, Status::NonFiniteState);
    assert!(sol.t <= 0.5 && sol.t > 0.5 - 1e-9, "t = {}", sol.t);
    assert!((sol.y[0] - sol.t).abs() < 1e-12);
    assert!(samples.iter().all(|(t, _)| *t <= sol.t));
    assert!(samples.len() >= 5);
    assert!(sol.stats.steps + sol.stats.rejected < 10_000);
}

/// y' = y^2, y(0) = 1 has y = 1/(1 - t), which blows up at t = 1: the step size shrinks with
/// the distance to the singularity until it underflows, close to t = 1 (within 1e-6). Along
/// the exact solution t + 1/y = 1 is conserved (d(1/y)/dt = -1); the computed blow-up time
/// t + 1/y must be within 10 rtol = 1e-9 of 1 (the global error in 1/y; 1.7e-11 is observed).
/// (A relative comparison of y itself is meaningless this close to the pole: an error e in
/// the blow-up time makes it e/(1 - t).)
#[test]
fn blow_up_in_finite_time_ends_with_step_size_underflow() {
    let s = Dopri5::new(Settings::<1>::new(1e-10, 1e-10)).unwrap();
    let mut f = |_t: f64, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = y[0] * y[0];
    let sol = s
        .integrate(&mut f, (0.0, 2.0), &[1.0], Grid::None, &mut NoOutput)
        .unwrap();
    assert_eq!(sol.status, Status::StepSizeUnderflow);
    assert!(sol.t < 1.0 && sol.t > 1.0 - 1e-6, "t = {}", sol.t);
    let blow_up = sol.t + 1.0 / sol.y[0];
    assert!((blow_up - 1.0).abs() < 1e-9, "blow-up time {blow_up}");
    assert!(sol.stats.steps + sol.stats.rejected < 100_000);
}

#[test]
fn step_cap_is_a_status() {
    let s = Dopri5::new(Settings {
        max_steps: 50,
        ..Settings::new(1e-10, 1e-12)
    })
    .unwrap();
    let mut osc = |_t: f64, y: &[f64; 2], dy: &mut [f64; 2]| *dy = [y[1], -y[0]];
    let mut last_sample = 0.0;
    let sol = s
        .integrate(
            &mut osc,
            (0.0, 100.0),
            &[1.0, 0.0],
            Grid::Uniform {
                start: 0.0,
                dt: 0.01,
            },
            &mut |t: f64, _: &[f64; 2]| last_sample = t,
        )
        .unwrap();
    assert_eq!(sol.status, Status::MaxStepsReached);
    assert_eq!(sol.stats.steps + sol.stats.rejected, 50);
    assert!(sol.t > 0.0 && sol.t < 100.0);
    assert!(last_sample <= sol.t && sol.t - last_sample < 0.01);
    // The state at the time reached is on the cosine (to the tolerance, 1e-9 here).
    assert!((sol.y[0] - sol.t.cos()).abs() < 1e-9);
}

#[test]
fn empty_span_finishes_at_once_with_the_initial_sample() {
    let s = Dopri5::new(Settings::<1>::new(1e-6, 1e-9)).unwrap();
    let mut f = |_t: f64, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = -y[0];
    let mut n = 0;
    let sol = s
        .integrate(
            &mut f,
            (1.0, 1.0),
            &[3.0],
            Grid::Uniform {
                start: 0.0,
                dt: 0.5,
            },
            &mut |_t: f64, _y: &[f64; 1]| n += 1,
        )
        .unwrap();
    assert_eq!(
        (sol.status, sol.t, sol.y, n),
        (Status::Finished, 1.0, [3.0], 1)
    );
}

/// Requested times are output exactly (the times themselves, in order), the steps grid once
/// per step plus t0.
#[test]
fn requested_times_and_steps_grid() {
    let s = Dopri5::new(Settings::new(1e-8, 1e-10)).unwrap();
    let mut osc = |_t: f64, y: &[f64; 2], dy: &mut [f64; 2]| *dy = [y[1], -y[0]];
    let times = [0.0, 0.123, 0.123, 1.0, 2.5, 3.0];
    let mut got = Vec::new();
    s.integrate(
        &mut osc,
        (0.0, 3.0),
        &[1.0, 0.0],
        Grid::Times(&times),
        &mut |t: f64, y: &[f64; 2]| got.push((t, y[0])),
    )
    .unwrap();
    assert_eq!(got.iter().map(|p| p.0).collect::<Vec<_>>(), times);
    assert!(got.iter().all(|(t, x)| (x - t.cos()).abs() < 1e-8));
    let mut n = 0u64;
    let sol = s
        .integrate(
            &mut osc,
            (0.0, 3.0),
            &[1.0, 0.0],
            Grid::Steps,
            &mut |_t: f64, _y: &[f64; 2]| n += 1,
        )
        .unwrap();
    assert_eq!(n, sol.stats.steps + 1);
}

#[test]
fn bad_input_is_an_error_naming_it() {
    let s = Dopri5::new(Settings::<2>::new(1e-6, 1e-9)).unwrap();
    let mut osc = |_t: f64, y: &[f64; 2], dy: &mut [f64; 2]| *dy = [y[1], -y[0]];
    let e = s
        .integrate(
            &mut osc,
            (0.0, 1.0),
            &[f64::NAN, 0.0],
            Grid::None,
            &mut NoOutput,
        )
        .unwrap_err();
    assert!(matches!(e, Error::NonFinite { index: 0, .. }), "{e}");
    let e = s
        .integrate(&mut osc, (1.0, 0.0), &[1.0, 0.0], Grid::None, &mut NoOutput)
        .unwrap_err();
    assert!(e.to_string().contains("t_end"), "{e}");
    let e = s
        .integrate(
            &mut osc,
            (0.0, 1.0),
            &[1.0, 0.0],
            Grid::Times(&[0.5, 2.0]),
            &mut NoOutput,
        )
        .unwrap_err();
    assert!(e.to_string().contains("outside"), "{e}");
    let e = s
        .integrate(
            &mut osc,
            (0.0, 1.0),
            &[1.0, 0.0],
            Grid::Uniform {
                start: 0.0,
                dt: -1.0,
            },
            &mut NoOutput,
        )
        .unwrap_err();
    assert!(e.to_string().contains("dt"), "{e}");
    let rk = Rk4::new(0.1).unwrap();
    assert!(
        rk.integrate(
            &mut osc,
            (0.0, 1.0),
            &[1.0, f64::INFINITY],
            Grid::None,
            &mut NoOutput
        )
        .is_err()
    );
}

#[test]
fn rk4_statuses() {
    let mut f = |t: f64, y: &[f64; 1], dy: &mut [f64; 1]| {
        dy[0] = if t < 0.55 { -y[0] } else { f64::NAN };
    };
    let rk = Rk4::new(0.1).unwrap();
    let sol = rk
        .integrate(&mut f, (0.0, 1.0), &[1.0], Grid::None, &mut NoOutput)
        .unwrap();
    assert_eq!(sol.status, Status::NonFiniteState);
    assert!((sol.t - 0.5).abs() < 1e-12, "{}", sol.t);
    let mut g = |_t: f64, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = -y[0];
    let capped = rk.with_max_steps(3).unwrap();
    let sol = capped
        .integrate(&mut g, (0.0, 1.0), &[1.0], Grid::None, &mut NoOutput)
        .unwrap();
    assert_eq!(sol.status, Status::MaxStepsReached);
    assert_eq!(sol.stats.steps, 3);
    assert!((sol.t - 0.3).abs() < 1e-15);
    // A step below the resolution of t cannot advance.
    let tiny = Rk4::new(1e-10).unwrap();
    let sol = tiny
        .integrate(
            &mut g,
            (1e10, 1e10 + 1.0),
            &[1.0],
            Grid::None,
            &mut NoOutput,
        )
        .unwrap();
    assert_eq!(sol.status, Status::StepSizeUnderflow);
    assert_eq!(sol.t, 1e10);
}
