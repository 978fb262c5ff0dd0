//! Time simulation of the 3-DOF model with the `core-math` Dormand-Prince 5(4) integrator
//! (the method of MATLAB `ode45`, which the thesis used; erratum 3).
//!
//! Two starts (thesis 2.2.2): static equilibrium, for road excitation; and a *landing*, from
//! zero displacements (tyre just touching the ground) with all bodies moving down at a given
//! speed, on flat ground. The output is sampled at a chosen rate from the integrator's dense
//! output; accelerations and forces are evaluated from the equations at each sample.

use core_math::ode::{Dopri5, Grid, Settings, Status};

use crate::Error;
use crate::model::{self, Forces};
use crate::params::ThreeDofParams;

/// The ground under the tyre: displacement z_g \[m\] and velocity [m/s] at time t \[s\], both
/// positive *downward* (a road height h gives z_g = -h).
pub trait Excitation {
    /// (z_g, dz_g/dt) at time `t`.
    fn ground(&self, t: f64) -> (f64, f64);
}

/// Flat, still ground.
#[derive(Debug, Clone, Copy, Default)]
pub struct FlatGround;

impl Excitation for FlatGround {
    #[inline]
    fn ground(&self, _t: f64) -> (f64, f64) {
        (0.0, 0.0)
    }
}

/// A road given as heights `h_k` \[m\] (upward positive) at spacing `dx` \[m\] from chainage 0,
/// traversed at constant `speed` [m/s]. Between samples the height is a cubic Hermite
/// interpolant with central-difference slopes (C1), so the ground velocity seen by the tyre
/// damper is continuous - a piecewise-linear road would make it jump at every sample and
/// force the step-size controller down at each jump. Beyond the ends the road is flat at the
/// end heights.
#[derive(Debug, Clone)]
pub struct SampledRoad {
    heights: Vec<f64>,
    slopes: Vec<f64>,
    dx: f64,
    speed: f64,
}

impl SampledRoad {
    /// Validates: at least 2 finite heights, `dx` and `speed` finite and > 0.
    pub fn new(heights: Vec<f64>, dx: f64, speed: f64) -> Result<Self, Error> {
        core_math::error::check_finite("road heights", &heights)?;
        if heights.len() < 2 {
            return Err(Error::Parameter {
                name: "road length",
                value: heights.len() as f64,
                reason: "needs at least 2 samples",
            });
        }
        for (name, v) in [("road spacing dx", dx), ("speed", speed)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::Parameter {
                    name,
                    value: v,
                    reason: "must be finite and > 0",
                });
            }
        }
        let n = heights.len();
        let mut slopes = vec![0.0; n];
        for i in 1..n - 1 {
            slopes[i] = (heights[i + 1] - heights[i - 1]) / (2.0 * dx);
        }
        Ok(Self {
            heights,
            slopes,
            dx,
            speed,
        })
    }

    /// Height \[m\] and slope dh/dx [-] at chainage `x` \[m\].
    #[inline]
    pub fn height(&self, x: f64) -> (f64, f64) {
        let n = self.heights.len();
        let u = x / self.dx;
        if u <= 0.0 {
            return (self.heights[0], 0.0);
        }
        if u >= (n - 1) as f64 {
            return (self.heights[n - 1], 0.0);
        }
        let i = (u as usize).min(n - 2);
        let s = u - i as f64;
        let (h0, h1) = (self.heights[i], self.heights[i + 1]);
        let (m0, m1) = (self.slopes[i] * self.dx, self.slopes[i + 1] * self.dx);
        let s2 = s * s;
        let s3 = s2 * s;
        let h = (2.0 * s3 - 3.0 * s2 + 1.0) * h0
            + (s3 - 2.0 * s2 + s) * m0
            + (-2.0 * s3 + 3.0 * s2) * h1
            + (s3 - s2) * m1;
        let dh_ds = (6.0 * s2 - 6.0 * s) * h0
            + (3.0 * s2 - 4.0 * s + 1.0) * m0
            + (-6.0 * s2 + 6.0 * s) * h1
            + (3.0 * s2 - 2.0 * s) * m1;
        (h, dh_ds / self.dx)
    }

    /// Length of the road \[m\].
    pub fn length(&self) -> f64 {
        (self.heights.len() - 1) as f64 * self.dx
    }
}

impl Excitation for SampledRoad {
    #[inline]
    fn ground(&self, t: f64) -> (f64, f64) {
        let (h, dh) = self.height(self.speed * t);
        (-h, -dh * self.speed)
    }
}

/// Initial condition of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    /// Static equilibrium on flat ground, at rest.
    Equilibrium,
    /// Zero displacements, every body moving down at `speed` [m/s] (a vertical landing).
    Landing {
        /// Landing speed [m/s], > 0.
        speed: f64,
    },
}

/// Integration and output settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSettings {
    /// Duration \[s\].
    pub t_end: f64,
    /// Output sample rate \[Hz\].
    pub output_rate: f64,
    /// Relative tolerance of the integrator.
    pub rtol: f64,
    /// Absolute tolerance of the integrator [m, m/s].
    pub atol: f64,
}

impl Default for SimSettings {
    /// 5 s at 1600 Hz (the thesis' sensor rate), rtol 1e-6, atol 1e-8.
    fn default() -> Self {
        Self {
            t_end: 5.0,
            output_rate: 1600.0,
            rtol: 1e-6,
            atol: 1e-8,
        }
    }
}

/// Sampled output of a run. Displacements \[m\], velocities [m/s], accelerations [m/s^2] are
/// positive downward; forces \[N\] positive in compression. With a rigid rider the rider
/// columns repeat the chassis.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Sample times \[s\].
    pub t: Vec<f64>,
    /// Displacements of rider, chassis, wheel.
    pub z: [Vec<f64>; 3],
    /// Velocities of rider, chassis, wheel.
    pub v: [Vec<f64>; 3],
    /// Accelerations of rider, chassis, wheel.
    pub a: [Vec<f64>; 3],
    /// Rider force f_r.
    pub f_r: Vec<f64>,
    /// Suspension force f_s.
    pub f_s: Vec<f64>,
    /// Tyre force f_t.
    pub f_t: Vec<f64>,
    /// Suspension bottoming force f_s^b.
    pub f_s_bottoming: Vec<f64>,
    /// Contact switch s(z_w - z_g).
    pub contact: Vec<f64>,
    /// Ground displacement z_g.
    pub z_g: Vec<f64>,
}

impl Trace {
    fn with_capacity(n: usize) -> Self {
        let v = || Vec::with_capacity(n);
        Self {
            t: v(),
            z: [v(), v(), v()],
            v: [v(), v(), v()],
            a: [v(), v(), v()],
            f_r: v(),
            f_s: v(),
            f_t: v(),
            f_s_bottoming: v(),
            contact: v(),
            z_g: v(),
        }
    }

    fn push(&mut self, t: f64, z: [f64; 3], v: [f64; 3], a: [f64; 3], f: &Forces, z_g: f64) {
        self.t.push(t);
        for i in 0..3 {
            self.z[i].push(z[i]);
            self.v[i].push(v[i]);
            self.a[i].push(a[i]);
        }
        self.f_r.push(f.f_r);
        self.f_s.push(f.f_s);
        self.f_t.push(f.f_t);
        self.f_s_bottoming.push(f.f_s_bottoming);
        self.contact.push(f.contact);
        self.z_g.push(z_g);
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// A finished simulation: the trace, how the integration ended, its counts.
#[derive(Debug, Clone)]
pub struct Run {
    /// Sampled output.
    pub trace: Trace,
    /// Integrator status ([`Status::Finished`] unless the run could not continue).
    pub status: Status,
    /// Accepted steps, rejected steps, right-hand-side evaluations.
    pub stats: core_math::ode::Stats,
}

/// Simulates the model `p` over `settings.t_end` seconds from `start` on `excitation`.
pub fn simulate<E: Excitation>(
    p: &ThreeDofParams,
    excitation: &E,
    start: Start,
    settings: &SimSettings,
) -> Result<Run, Error> {
    for (name, v) in [
        ("t_end", settings.t_end),
        ("output_rate", settings.output_rate),
        ("rtol", settings.rtol),
        ("atol", settings.atol),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::Parameter {
                name,
                value: v,
                reason: "must be finite and > 0",
            });
        }
    }
    if let Start::Landing { speed } = start
        && !(speed.is_finite() && speed > 0.0)
    {
        return Err(Error::Parameter {
            name: "landing speed",
            value: speed,
            reason: "must be finite and > 0",
        });
    }
    if p.rigid_rider {
        let y0 = match start {
            Start::Equilibrium => model::static_equilibrium_rigid(p),
            Start::Landing { speed } => [0.0, 0.0, speed, speed],
        };
        // Rider columns repeat the chassis: state [z_c, z_w, v_c, v_w].
        integrate(settings, excitation, y0, |y, zg, vg, dy| {
            let f = model::rhs_rigid(p, y, zg, vg, dy);
            let bodies = (
                [y[0], y[0], y[1]],
                [y[2], y[2], y[3]],
                [dy[2], dy[2], dy[3]],
            );
            (f, bodies)
        })
    } else {
        let y0 = match start {
            Start::Equilibrium => model::static_equilibrium(p),
            Start::Landing { speed } => [0.0, 0.0, 0.0, speed, speed, speed],
        };
        integrate(settings, excitation, y0, |y, zg, vg, dy| {
            let f = model::rhs(p, y, zg, vg, dy);
            let bodies = (
                [y[0], y[1], y[2]],
                [y[3], y[4], y[5]],
                [dy[3], dy[4], dy[5]],
            );
            (f, bodies)
        })
    }
}

/// Displacements, velocities and accelerations of rider, chassis and wheel.
type Bodies = ([f64; 3], [f64; 3], [f64; 3]);

/// Integrates a model variant with `N` states whose right-hand side `rhs(y, z_g, v_g, dy)`
/// also returns the forces and the three bodies' motion, sampling the trace on the
/// output grid.
fn integrate<E: Excitation, const N: usize>(
    settings: &SimSettings,
    excitation: &E,
    y0: [f64; N],
    rhs: impl Fn(&[f64; N], f64, f64, &mut [f64; N]) -> (Forces, Bodies),
) -> Result<Run, Error> {
    let n_out = (settings.t_end * settings.output_rate).floor() as usize + 1;
    let mut trace = Trace::with_capacity(n_out);
    let grid = Grid::Uniform {
        start: 0.0,
        dt: 1.0 / settings.output_rate,
    };
    // The output rate bounds the step: no excitation feature shorter than a sample is lost.
    let solver = Dopri5::new(Settings {
        h_max: 1.0 / settings.output_rate,
        ..Settings::new(settings.rtol, settings.atol)
    })?;
    let mut sys = |t: f64, y: &[f64; N], dy: &mut [f64; N]| {
        let (zg, vg) = excitation.ground(t);
        rhs(y, zg, vg, dy);
    };
    let mut obs = |t: f64, y: &[f64; N]| {
        let (zg, vg) = excitation.ground(t);
        let mut dy = [0.0; N];
        let (f, (z, v, a)) = rhs(y, zg, vg, &mut dy);
        trace.push(t, z, v, a, &f, zg);
    };
    let sol = solver.integrate(&mut sys, (0.0, settings.t_end), &y0, grid, &mut obs)?;
    Ok(Run {
        trace,
        status: sol.status,
        stats: sol.stats,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ThreeDofConfig;

    fn table_a31() -> ThreeDofParams {
        ThreeDofConfig::default().check().unwrap()
    }

    /// Static equilibrium stays put: 1 s on flat ground moves no body by more than 1e-9 m.
    #[test]
    fn equilibrium_is_steady() {
        let p = table_a31();
        let s = SimSettings {
            t_end: 1.0,
            ..Default::default()
        };
        let run = simulate(&p, &FlatGround, Start::Equilibrium, &s).unwrap();
        assert_eq!(run.status, Status::Finished);
        assert_eq!(run.trace.len(), 1601);
        let y = model::static_equilibrium(&p);
        for (i, (zs, y_eq)) in run.trace.z.iter().zip(&y[..3]).enumerate() {
            let drift = zs.iter().map(|z| (z - y_eq).abs()).fold(0.0, f64::max);
            assert!(drift < 1e-9, "body {i} drifts {drift}");
        }
    }

    /// Energy (kinetic + elastic + gravity) is conserved with all dampers off while no
    /// element leaves its working range: an oscillation about equilibrium after a 1 cm/s
    /// kick, with a sharp switch (y0 = 1e-9 m) so that the saturation tails store no
    /// measurable energy (n k x (y0/x)^2/4 ~ 1e-10 N). With rtol 1e-11 the local error per
    /// step is ~1e-11 of the state; over the ~1e3 steps of 2 s the energy error is bounded
    /// by ~1e-8 of the largest energy term (gravity potential, ~55 J).
    #[test]
    fn energy_conserved_without_damping() {
        let cfg = ThreeDofConfig {
            c_r: 0.0,
            c_s: 0.0,
            c_t: 0.0,
            // a sharp switch makes the tails negligible (1e-16 relative) so the linear
            // energy is the whole energy.
            y0: 1e-9,
            ..Default::default()
        };
        let p = cfg.check().unwrap();
        let mut y = model::static_equilibrium(&p);
        y[3] = 0.01;
        y[5] = -0.01;
        let solver = Dopri5::new(Settings::new(1e-11, 1e-14)).unwrap();
        let e0 = model::linear_energy(&p, &y, 0.0);
        let mut worst: f64 = 0.0;
        let mut obs = |_t: f64, yy: &[f64; 6]| {
            worst = worst.max((model::linear_energy(&p, yy, 0.0) - e0).abs());
        };
        let mut sys = |_t: f64, yy: &[f64; 6], dy: &mut [f64; 6]| {
            model::rhs(&p, yy, 0.0, 0.0, dy);
        };
        let sol = solver
            .integrate(
                &mut sys,
                (0.0, 2.0),
                &y,
                Grid::Uniform {
                    start: 0.0,
                    dt: 1e-3,
                },
                &mut obs,
            )
            .unwrap();
        assert_eq!(sol.status, Status::Finished);
        let scale = p.g * (p.m_r * y[0] + p.m_c * y[1] + p.m_w * y[2]);
        assert!(
            worst < 1e-8 * scale,
            "energy drift {worst} J vs scale {scale} J"
        );
        // and the drift is small against the oscillation's own energy (the 1.8 mJ kick)
        assert!(worst < 1e-3 * 0.5 * (p.m_r + p.m_w) * 1e-4, "{worst}");
    }

    /// An 8 m/s landing bottoms the suspension and the bottoming force appears; a 1 m/s
    /// landing does not. (With Table A.3.1 the thesis' strong impulse, 4 m/s, compresses
    /// the suspension to 0.20 m of its 0.30 m: the kinetic energy 0.5 93 4^2 = 744 J is
    /// about the spring's 718 J at full stroke, and the damper takes a large share; 6 m/s
    /// reaches 0.285 m. At 8 m/s, 2976 J, the stroke is exceeded.)
    #[test]
    fn hard_landing_bottoms_weak_does_not() {
        let p = table_a31();
        let s = SimSettings {
            t_end: 2.0,
            ..Default::default()
        };
        let strong = simulate(&p, &FlatGround, Start::Landing { speed: 8.0 }, &s).unwrap();
        let max_fb = strong
            .trace
            .f_s_bottoming
            .iter()
            .cloned()
            .fold(0.0, f64::max);
        let max_x = strong.trace.z[1]
            .iter()
            .zip(&strong.trace.z[2])
            .map(|(c, w)| c - w)
            .fold(f64::MIN, f64::max);
        assert!(max_x > p.z_sm, "max suspension compression {max_x}");
        assert!(max_fb > 1000.0, "bottoming force {max_fb} N");
        let weak = simulate(&p, &FlatGround, Start::Landing { speed: 1.0 }, &s).unwrap();
        let max_fb_weak = weak.trace.f_s_bottoming.iter().cloned().fold(0.0, f64::max);
        assert!(
            max_fb_weak < 1.0,
            "weak landing bottoming force {max_fb_weak}"
        );
    }

    /// A strong impulse detaches the tyre: after a 4 m/s landing the rebound lifts the
    /// wheel, so the contact switch drops to ~0 and the tyre force vanishes for a while.
    #[test]
    fn strong_landing_detaches_the_tyre() {
        let p = ThreeDofConfig {
            damping_ratio: Some(0.05),
            ..Default::default()
        }
        .check()
        .unwrap();
        let s = SimSettings {
            t_end: 3.0,
            ..Default::default()
        };
        let run = simulate(&p, &FlatGround, Start::Landing { speed: 4.0 }, &s).unwrap();
        let airborne = run.trace.contact.iter().filter(|&&c| c < 0.01).count();
        let flying_time = airborne as f64 / s.output_rate;
        assert!(flying_time > 0.0, "no detachment");
        // while airborne the tyre force is below 1 % of the static load
        let load = (p.m_r + p.m_c + p.m_w) * p.g;
        for (c, f) in run.trace.contact.iter().zip(&run.trace.f_t) {
            if *c < 1e-3 {
                assert!(f.abs() < 0.01 * load);
            }
        }
    }

    #[test]
    fn rigid_rider_variant_runs_and_carries_rider_load() {
        let p = ThreeDofConfig {
            rigid_rider: true,
            ..Default::default()
        }
        .check()
        .unwrap();
        let s = SimSettings {
            t_end: 0.5,
            ..Default::default()
        };
        let run = simulate(&p, &FlatGround, Start::Equilibrium, &s).unwrap();
        assert_eq!(run.status, Status::Finished);
        for f in &run.trace.f_r {
            assert!((f - p.m_r * p.g).abs() < 1e-6);
        }
    }

    #[test]
    fn sampled_road_is_c1_and_interpolates() {
        let h: Vec<f64> = (0..100).map(|i| (i as f64 * 0.1).sin() * 0.01).collect();
        let r = SampledRoad::new(h.clone(), 0.05, 10.0).unwrap();
        for (i, hi) in h.iter().enumerate().skip(1).take(97) {
            let (hh, _) = r.height(i as f64 * 0.05);
            assert!((hh - hi).abs() < 1e-15);
            // slope continuous across the knot
            let (_, s_left) = r.height(i as f64 * 0.05 - 1e-9);
            let (_, s_right) = r.height(i as f64 * 0.05 + 1e-9);
            assert!((s_left - s_right).abs() < 1e-6);
        }
        assert!(SampledRoad::new(vec![0.0], 0.05, 1.0).is_err());
        assert!(SampledRoad::new(vec![0.0, f64::NAN], 0.05, 1.0).is_err());
        assert!(SampledRoad::new(vec![0.0, 0.0], 0.05, 0.0).is_err());
    }
}
