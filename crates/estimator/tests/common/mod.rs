//! An in-test virtual experiment: the forward model of `bike-planar` driven through the
//! manoeuvres of thesis 3.2 (Table 3.2.2 bike), sampled at 1600 Hz with its exact
//! kinematics and true tyre forces, with a standing rider as a constant peg load.
#![allow(dead_code)]
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use bike_planar::dynamics::Sample;
use bike_planar::forward::*;
use bike_planar::kinematics::{Point, Q};
use bike_planar::params::{Bike, BikeConfig};
use core_math::ode::{Dopri5, Grid, Settings, Status, System};
use rider::RiderForces;

pub const FS: f64 = 1600.0;
pub const RIDER_MASS: f64 = 75.0;

/// One sample of the virtual experiment.
#[derive(Debug, Clone, Copy)]
pub struct Truth {
    pub t: f64,
    pub q: Q,
    pub qd: Q,
    pub qdd: Q,
    pub spin: [f64; 2],
    pub spin_acc: [f64; 2],
    pub suspension: [f64; 2],
    pub rider: RiderForces,
    pub contact: ContactForces,
}

impl Truth {
    pub fn sample(&self) -> Sample {
        Sample {
            q: self.q,
            qd: self.qd,
            qdd: self.qdd,
            spin_acc: self.spin_acc,
            suspension: self.suspension,
            rider: self.rider,
        }
    }

    /// The true forces in the estimator's axes and sign convention (normals along $-z_3$,
    /// tangential along $x_3$; see the module docs of `solve`): $[N_f, N_r, B_f, B_r,
    /// D_r]$, with a front tangential force that pushes forward (spin-up of the front
    /// wheel) reported as a negative $B_f$ (the estimator cannot represent it).
    pub fn projected(&self) -> [f64; 5] {
        let (s, c) = self.q[2].sin_cos();
        let [nf, nr] = self.contact.normal;
        let [ff, fr] = self.contact.longitudinal;
        let ne = |n: f64, f: f64| n * c - f * s;
        let te = |n: f64, f: f64| f * c + n * s;
        let tf = te(nf, ff);
        let tr = te(nr, fr);
        [ne(nf, ff), ne(nr, fr), -tf, (-tr).max(0.0), tr.max(0.0)]
    }
}

pub fn bike() -> Bike {
    BikeConfig::default().check().unwrap()
}

/// A manoeuvre of thesis 3.2: wheel torques as functions of time.
#[derive(Debug, Clone, Copy)]
pub enum Test {
    /// Test 1: 120 N m rear brake on [1, 2] s, then front on [3, 4] s.
    SingleWheelBraking,
    /// Test 2: 60 N m on each wheel on [1, 2] s.
    DualBraking,
    /// Test 3: 120 N m shaft drive on [1, 2] s.
    ShaftDrive,
    /// At rest, nothing applied.
    Static,
}

impl Test {
    pub fn controls(self, t: f64) -> Controls {
        let on = |a: f64, b: f64| t >= a && t < b;
        match self {
            Test::SingleWheelBraking => Controls {
                brake_rear: if on(1.0, 2.0) { 120.0 } else { 0.0 },
                brake_front: if on(3.0, 4.0) { 120.0 } else { 0.0 },
                drive: 0.0,
            },
            Test::DualBraking => Controls {
                brake_rear: if on(1.0, 2.0) { 60.0 } else { 0.0 },
                brake_front: if on(1.0, 2.0) { 60.0 } else { 0.0 },
                drive: 0.0,
            },
            Test::ShaftDrive => Controls {
                drive: if on(1.0, 2.0) { 120.0 } else { 0.0 },
                ..Controls::default()
            },
            Test::Static => Controls::default(),
        }
    }

    pub fn duration(self) -> f64 {
        match self {
            Test::SingleWheelBraking => 5.0,
            Test::DualBraking | Test::ShaftDrive => 3.0,
            Test::Static => 4.0,
        }
    }

    pub fn speed(self) -> f64 {
        match self {
            Test::Static => 0.0,
            _ => 12.0,
        }
    }

    /// Steady phases (time windows) where a tangential force is applied: (force index,
    /// start, end).
    pub fn steady(self) -> Vec<(usize, f64, f64)> {
        match self {
            Test::SingleWheelBraking => vec![(3, 1.3, 2.0), (2, 3.3, 4.0)],
            Test::DualBraking => vec![(2, 1.3, 2.0), (3, 1.3, 2.0)],
            Test::ShaftDrive => vec![(4, 1.3, 2.0)],
            Test::Static => vec![],
        }
    }
}

/// Standing rider on the pegs: a constant peg load $m_r g$ (the estimator is given the same
/// forces in the exact-kinematics tests).
pub fn rider_load(bike: &Bike) -> RiderForces {
    RiderForces {
        l_z: RIDER_MASS * bike.config().gravity,
        ..RiderForces::default()
    }
}

/// Runs a test on level ground: settles 1 s first (the resting state is approximate),
/// then the manoeuvre clock starts. Dopri5 rtol 1e-9, atol 1e-11; samples at 1600 Hz.
pub fn run(bike: &Bike, test: Test) -> Vec<Truth> {
    let cfg = ForwardConfig::from_bike(bike).check().unwrap();
    let load = rider_load(bike);
    let settle = 1.0;
    let rider = move |_t: f64, _s: &State| load;
    let ctl = move |t: f64, _s: &State| test.controls(t - settle);
    let mut model = ForwardModel::new(bike, &cfg, Flat, rider, ctl).unwrap();
    // start from the resting state with the rider's weight: integrate a settling second
    let y0 = model.resting_state(test.speed());
    let ode = Dopri5::new(Settings::new(1e-9, 1e-11)).unwrap();
    let mut states = Vec::new();
    {
        let mut obs = |t: f64, y: &[f64; N_STATE]| {
            if t >= settle - 1e-12 {
                states.push((t - settle, *y));
            }
        };
        let sol = ode
            .integrate(
                &mut model,
                (0.0, settle + test.duration()),
                &y0,
                Grid::Uniform {
                    start: 0.0,
                    dt: 1.0 / FS,
                },
                &mut obs,
            )
            .unwrap();
        assert_eq!(sol.status, Status::Finished);
    }
    states
        .into_iter()
        .map(|(t, y)| {
            let mut dy = [0.0; N_STATE];
            model.rhs(t + settle, &y, &mut dy);
            let st = State::from_array(&y);
            Truth {
                t,
                q: st.q,
                qd: st.qd,
                qdd: Q::from_column_slice(&dy[5..10]),
                spin: st.spin,
                spin_acc: [dy[10], dy[11]],
                suspension: model.suspension_forces(&st.q, &st.qd),
                rider: load,
                contact: model.contact_forces(t + settle, &y),
            }
        })
        .collect()
}

/// The generalised tyre force of the forward model's own definitions (normal at the axle,
/// vertical on level ground; longitudinal at the material point R below the axle):
/// $\sum_k J_{a,k}^T (F_k, -N_k) + j_{\omega,k} R F_k$.
pub fn generalised_tyre_force(bike: &Bike, tr: &Truth) -> Q {
    let c = bike.config();
    let z = Q::zeros();
    let mut out = Q::zeros();
    for (k, pt, jw, r) in [
        (
            0,
            Point::FrontAxle,
            Q::new(0.0, 0.0, 1.0, 0.0, 0.0),
            c.front_radius,
        ),
        (
            1,
            Point::RearAxle,
            Q::new(0.0, 0.0, 1.0, 0.0, -1.0),
            c.rear_radius,
        ),
    ] {
        let j = bike.point(pt, &tr.q, &z).jacobian;
        let f = nalgebra::Vector2::new(tr.contact.longitudinal[k], -tr.contact.normal[k]);
        out += j.transpose() * f + jw * (r * tr.contact.longitudinal[k]);
    }
    out
}

/// RMS of a slice.
pub fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

/// The preprocessing of a thesis-test manoeuvre (tests `sensors` and `rider_split`): sensor
/// set `set`; a manoeuvre, not a lap, does not return to its initial speed, so the forward
/// acceleration keeps its mean while everything else is mean-corrected; with the typical
/// `noise` the 10 Hz GPS speed (held) is smoothed below its update rate (2 Hz); the minimal
/// set's static compressions from the run's mean.
pub fn manoeuvre_preprocess(
    r: &bike_planar::experiment::ExperimentResult,
    set: estimator::preprocess::SensorSet,
    noise: bool,
) -> estimator::preprocess::PreprocessConfig {
    let n = r.len();
    estimator::preprocess::PreprocessConfig {
        set,
        mean_correction: true,
        zero_mean_forward_acceleration: false,
        speed_lowpass_hz: noise.then_some(2.0),
        static_compression: [
            r.truth.iter().map(|t| t.q[3]).sum::<f64>() / n as f64,
            r.truth.iter().map(|t| t.q[4]).sum::<f64>() / n as f64,
        ],
        ..Default::default()
    }
}
