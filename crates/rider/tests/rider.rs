//! Invariants and known answers of the rider models (thesis chapter 4).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use approx::assert_relative_eq;
use core_math::ode::{Dopri5, Grid, Settings, Status};
use proptest::prelude::*;
use rider::{
    ChassisMotion, ChassisSeries, Rider, RiderA, RiderAConfig, RiderBConfig, RiderForces,
    RiderState,
};

const G: f64 = 9.81;
const M: f64 = 75.0;

fn rider_a() -> RiderA {
    RiderAConfig::default().check().unwrap()
}

/// The point rider: hip, shoulder and centre of mass at one point (the Working Model rider
/// of thesis 3.2): no hip torque.
fn point_rider(damped: bool) -> RiderA {
    let d = RiderAConfig::default();
    let (c_leg, c_arm) = if damped {
        (d.c_leg, d.c_arm)
    } else {
        (0.0, 0.0)
    };
    RiderAConfig {
        com: [-0.30, -0.70],
        hip: [-0.30, -0.70],
        shoulder: [-0.30, -0.70],
        c_leg,
        c_arm,
        ..d
    }
    .check()
    .unwrap()
}

fn undamped_rider_a() -> RiderA {
    RiderAConfig {
        c_leg: 0.0,
        c_arm: 0.0,
        ..Default::default()
    }
    .check()
    .unwrap()
}

/// Tight settings for invariant tests: the checks below compare with 1e-6-level bounds, so
/// the integrator runs two orders tighter.
fn tight() -> Settings<4> {
    Settings {
        atol: [1e-12, 1e-12, 1e-11, 1e-11],
        ..Settings::new(1e-10, 1e-12)
    }
}

// ---------------------------------------------------------------- sign convention

#[test]
fn static_equilibrium_rider_b() {
    // Crate convention (forces on the chassis, z down): at rest the total is (0, +m g).
    let b = RiderBConfig::default().check().unwrap();
    let f = b.forces(&[0.0; 4], &ChassisMotion::at_rest_level());
    assert_eq!(f.total(), (0.0, M * G));
    // App. B's f_r (forces on the rider) is the negation: the rider is held up.
    assert_eq!(f.to_app_b_fr()[1], -M * G);
}

#[test]
fn static_equilibrium_rider_a_nominal_posture() {
    // The nominal posture on a level chassis at rest: forces sum to (0, m g) and the rider
    // does not move. The free lengths come from a 3x3 static solve in `check`, the forces here
    // from the dynamic evaluation: agreement to rounding (1e-9 relative to m g) checks both.
    let a = rider_a();
    let y = a.nominal_state();
    let m = ChassisMotion::at_rest_level();
    let (fx, fz) = a.forces(&y, &m).total();
    assert!(fx.abs() < 1e-9 * M * G, "fx = {fx}");
    assert_relative_eq!(fz, M * G, max_relative = 1e-12);
    let dy = a.derivative(&y, &m);
    for d in dy {
        assert!(d.abs() < 1e-10, "{dy:?}");
    }
    // The leg carries the weight in compression, the arm hangs on the bar (tension).
    let e = a.eval(&y, &m);
    let (l0l, l0a) = a.free_lengths();
    println!(
        "nominal posture: leg {:.3} m (free {l0l:.4}), f_l {:.1} N, f_lt {:.1} N, hip torque \
         {:.1} N m; arm {:.3} m (free {l0a:.4}), f_a {:.1} N; forces {:?}",
        e.leg_length, e.f_leg, e.f_leg_perp, e.hip_torque, e.arm_length, e.f_arm, e.forces
    );
    assert!(e.f_leg > 0.0 && e.f_arm < 0.0, "{e:?}");
}

#[test]
fn static_equilibrium_rider_a_found_by_simulation_on_a_pitched_chassis() {
    // A chassis pitched nose-up 0.1 rad, at rest: the damped rider settles to a new posture,
    // where the forces again sum to (0, m g) on the chassis. The slowest damped mode of the
    // default rider (eigenvalues of the 4x4 Jacobian at the nominal posture: 1.33 Hz with
    // zeta = 0.098, decay rate 0.82 1/s; 5.64 Hz with zeta = 0.34) leaves e^-24.6 ~ 2e-11
    // of the transient after 30 s; 1e-6 relative leaves room for the integrator tolerance.
    let a = rider_a();
    let motion = a.chassis_motion(0.0, 0.0, 0.1, 0.0);
    let run = a
        .simulate(|_t| motion, (0.0, 30.0), &a.nominal_state(), 0.01, tight())
        .unwrap();
    assert_eq!(run.status, Status::Finished);
    let last = run.samples.last().unwrap();
    let (fx, fz) = last.forces.total();
    assert!(fx.abs() < 1e-6 * M * G, "fx = {fx}");
    assert_relative_eq!(fz, M * G, max_relative = 1e-6);
}

#[test]
fn steady_acceleration_rider_b() {
    // Thesis eq. 4.3.10-4.3.11: total horizontal force on the chassis -m a.
    let b = RiderBConfig::default().check().unwrap();
    let mut m = ChassisMotion::at_rest_level();
    m.x_dd = 3.0;
    let f = b.forces(&[0.0; 4], &m);
    assert_eq!(f.total(), (-3.0 * M, M * G));
    assert_eq!(f.a_x, -3.0 * M);
}

#[test]
fn steady_acceleration_rider_a() {
    // A chassis accelerating forward at a = 3 m/s^2 (level, no pitch rate): once the transient
    // has decayed the rider is carried along, total force on the chassis (-m a, m g).
    // Duration and tolerance as in the pitched-chassis test.
    let a = rider_a();
    let acc = 3.0;
    let motion = a.chassis_motion(acc, 0.0, 0.0, 0.0);
    let run = a
        .simulate(|_t| motion, (0.0, 30.0), &a.nominal_state(), 0.01, tight())
        .unwrap();
    assert_eq!(run.status, Status::Finished);
    let (fx, fz) = run.samples.last().unwrap().forces.total();
    assert_relative_eq!(fx, -M * acc, max_relative = 1e-6);
    assert_relative_eq!(fz, M * G, max_relative = 1e-6);
}

#[test]
fn conversions_between_conventions() {
    let f = RiderForces::from_array([1.0, 2.0, 3.0, 4.0]);
    assert_eq!(f.to_thesis_4_3(), [1.0, 2.0, 3.0, 4.0]);
    assert_eq!(f.to_app_b_fr(), [-1.0, -2.0, -3.0, -4.0]);
    assert_eq!(RiderForces::from_app_b_fr(f.to_app_b_fr()), f);
    // the peg and handlebar pairs bike-planar's A_r applies (issue 14: one RiderForces)
    assert_eq!((f.peg(), f.bar()), ([1.0, 2.0], [3.0, 4.0]));
    assert_eq!(f.as_array(), [1.0, 2.0, 3.0, 4.0]);
}

#[test]
fn pitch_moment_known_answer() {
    // 100 N down on a peg 0.2 m behind the centre of mass: tail down, nose up, +20 N m;
    // 100 N forward on a bar 0.7 m above the centre of mass: nose down, -70 N m.
    let m = ChassisMotion::from_pitch(0.0, 0.0, 0.0, 0.0, [-0.2, 0.0], [0.0, -0.7]);
    let f = RiderForces::from_array([0.0, 100.0, 100.0, 0.0]);
    assert_relative_eq!(f.pitch_moment(&m), 20.0 - 70.0, max_relative = 1e-15);
}

// ---------------------------------------------------------------- rider B airborne

#[test]
fn rider_b_zero_when_both_wheels_airborne() {
    let b = RiderBConfig::default().check().unwrap();
    let mut m = ChassisMotion::at_rest_level().with_contacts(false, false);
    m.x_dd = -4.0;
    m.z_dd = G;
    assert_eq!(b.forces(&[0.0; 4], &m), RiderForces::default());
    // One wheel down (a wheelie, a nose landing): eq. 4.3.11 holds.
    for (front, rear) in [(true, false), (false, true)] {
        let f = b.forces(&[0.0; 4], &m.with_contacts(front, rear));
        assert_eq!(f.as_array(), [0.0, M * G, 4.0 * M, 0.0]);
    }
}

proptest! {
    #[test]
    fn rider_b_totals(x_dd in -30.0..30.0f64, front: bool, rear: bool) {
        let b = RiderBConfig::default().check().unwrap();
        let mut m = ChassisMotion::at_rest_level().with_contacts(front, rear);
        m.x_dd = x_dd;
        let (fx, fz) = b.forces(&[0.0; 4], &m).total();
        if front || rear {
            prop_assert_eq!((fx, fz), (-M * x_dd, M * G));
        } else {
            prop_assert_eq!((fx, fz), (0.0, 0.0));
        }
    }

    /// The hip torque keeps the torso from rotating: for any rider position and velocity and
    /// any chassis pitch and pitch rate, the moments of the forces on the rider about its
    /// centre of mass cancel (thesis eq. 4.2.17). The leg force acts at the peg as on a rigid
    /// extension (massless leg), the arm force along the arm. Bound: rounding of forces of
    /// order 1e4 N times lever arms of order 1 m.
    #[test]
    fn rider_a_moment_balance(dx in -0.1..0.1f64, dz in -0.1..0.1f64, vx in -2.0..2.0f64,
                              vz in -2.0..2.0f64, mu in -0.5..0.5f64, mud in -3.0..3.0f64) {
        let a = rider_a();
        let m = a.chassis_motion(0.0, 0.0, mu, mud);
        let y0 = a.nominal_state();
        let y = [y0[0] + dx, y0[1] + dz, vx, vz];
        let f = a.forces(&y, &m);
        let cross = |p: [f64; 2], fx: f64, fz: f64| (p[0] - y[0]) * fz - (p[1] - y[1]) * fx;
        let moment = cross(m.peg.pos, f.l_x, f.l_z) + cross(m.bar.pos, f.a_x, f.a_z);
        prop_assert!(moment.abs() < 1e-9, "moment {moment}");
    }

    /// Point velocities of `from_pitch` are the time derivative of the point positions
    /// (central difference, error O(h^2) ~ 1e-10 for h = 1e-5).
    #[test]
    fn from_pitch_velocity(mu in -1.0..1.0f64, mud in -5.0..5.0f64) {
        let (p, h) = ([-0.2, 0.14], [0.1, -0.7]);
        let m = ChassisMotion::from_pitch(0.0, 0.0, mu, mud, p, h);
        let dt = 1e-5;
        let m1 = ChassisMotion::from_pitch(0.0, 0.0, mu + mud * dt, mud, p, h);
        let m0 = ChassisMotion::from_pitch(0.0, 0.0, mu - mud * dt, mud, p, h);
        for i in 0..2 {
            let fd = (m1.peg.pos[i] - m0.peg.pos[i]) / (2.0 * dt);
            prop_assert!((fd - m.peg.vel[i]).abs() < 1e-8);
            let fd = (m1.bar.pos[i] - m0.bar.pos[i]) / (2.0 * dt);
            prop_assert!((fd - m.bar.vel[i]).abs() < 1e-8);
        }
    }
}

// ---------------------------------------------------------------- frequencies

/// Eigenvalues of a 2x2 matrix, (re, im) pairs.
fn eig2(k: [[f64; 2]; 2]) -> [(f64, f64); 2] {
    let tr = k[0][0] + k[1][1];
    let det = k[0][0] * k[1][1] - k[0][1] * k[1][0];
    let disc = tr * tr / 4.0 - det;
    if disc >= 0.0 {
        let s = disc.sqrt();
        [(tr / 2.0 - s, 0.0), (tr / 2.0 + s, 0.0)]
    } else {
        let s = (-disc).sqrt();
        [(tr / 2.0, -s), (tr / 2.0, s)]
    }
}

#[test]
fn linearised_stiffness_of_point_rider_is_the_textbook_closed_form() {
    // Two preloaded springs on a point mass: K = sum k e e^T + (T/l)(I - e e^T), T the
    // tension (= -f, f compressive) - the string-stiffness result (e.g. Crisfield,
    // Non-linear Finite Element Analysis, vol. 1, Sec. 3.1).
    let a = point_rider(false);
    let y = a.nominal_state();
    let m = ChassisMotion::at_rest_level();
    let e = a.eval(&y, &m);
    assert!(e.f_leg_perp.abs() < 1e-9, "no hip torque on a point rider");
    let (p, h) = a.attachment_points();
    let unit = |q: [f64; 2]| {
        let d = [q[0] - y[0], q[1] - y[1]];
        let l = d[0].hypot(d[1]);
        ([d[0] / l, d[1] / l], l)
    };
    let (w, ll) = unit(p);
    let (u, la) = unit(h);
    let d = RiderAConfig::default();
    let mut k = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            let id = if i == j { 1.0 } else { 0.0 };
            k[i][j] = d.k_leg * w[i] * w[j]
                + (-e.f_leg / ll) * (id - w[i] * w[j])
                + d.k_arm * u[i] * u[j]
                + (-e.f_arm / la) * (id - u[i] * u[j]);
        }
    }
    let kc = a.linearised_stiffness(&y, &m);
    for i in 0..2 {
        for j in 0..2 {
            assert_relative_eq!(kc[i][j], k[i][j], epsilon = 1e-9 * d.k_leg);
        }
    }
}

#[test]
fn linearised_stiffness_matches_finite_differences() {
    // The closed form against central differences of the (undamped) acceleration,
    // K = -m d(acc)/dr; step 1e-6 m gives truncation ~1e-12 k and rounding ~1e-9 k.
    for a in [undamped_rider_a(), point_rider(false)] {
        let m = ChassisMotion::at_rest_level();
        let y = a.nominal_state();
        let k = a.linearised_stiffness(&y, &m);
        let h = 1e-6;
        for j in 0..2 {
            let mut yp = y;
            let mut ym = y;
            yp[j] += h;
            ym[j] -= h;
            let ap = a.eval(&yp, &m).acc_rel;
            let am = a.eval(&ym, &m).acc_rel;
            for i in 0..2 {
                let fd = -M * (ap[i] - am[i]) / (2.0 * h);
                assert_relative_eq!(fd, k[i][j], epsilon = 1e-6 * 74_000.0);
            }
        }
    }
}

/// Frequency [rad/s] of a free response from its zero crossings (linear interpolation),
/// over whole periods.
fn measured_omega(t: &[f64], x: &[f64]) -> f64 {
    let mut crossings = Vec::new();
    for k in 1..x.len() {
        if x[k - 1] < 0.0 && x[k] >= 0.0 {
            crossings.push(t[k - 1] + (t[k] - t[k - 1]) * (-x[k - 1]) / (x[k] - x[k - 1]));
        }
    }
    let n = crossings.len();
    assert!(n >= 3, "too few crossings");
    2.0 * std::f64::consts::PI * (n - 1) as f64 / (crossings[n - 1] - crossings[0])
}

#[test]
fn free_response_frequencies_match_the_linearisation() {
    // Undamped rider on a fixed chassis, displaced by 0.1 mm along each eigenvector of K/m:
    // a single-mode oscillation at omega = sqrt(lambda/m). Amplitude 1e-4 m keeps the
    // nonlinear frequency shift ~ (1e-4/0.4)^2 ~ 1e-7; zero-crossing interpolation on a
    // 20 kHz grid over 2 s is good to ~1e-5. Bound 1e-4 relative.
    for (name, a) in [
        ("point rider", point_rider(false)),
        ("rider A", undamped_rider_a()),
    ] {
        let m = ChassisMotion::at_rest_level();
        let y0 = a.nominal_state();
        let k = a.linearised_stiffness(&y0, &m);
        let ev = eig2(k);
        for (lambda, im) in ev {
            assert!(
                im == 0.0 && lambda > 0.0,
                "{name}: eigenvalue {lambda} + {im} i"
            );
            // Eigenvector of K for lambda.
            let v = if k[0][1].abs() > 1e-9 * lambda {
                [k[0][1], lambda - k[0][0]]
            } else if k[1][0].abs() > 1e-9 * lambda {
                [lambda - k[1][1], k[1][0]]
            } else if (k[0][0] - lambda).abs() < (k[1][1] - lambda).abs() {
                [1.0, 0.0]
            } else {
                [0.0, 1.0]
            };
            let nv = v[0].hypot(v[1]);
            let v = [v[0] / nv, v[1] / nv];
            let amp = 1e-4;
            let y = [y0[0] + amp * v[0], y0[1] + amp * v[1], 0.0, 0.0];
            let run = a.simulate(|_t| m, (0.0, 2.0), &y, 5e-5, tight()).unwrap();
            let t: Vec<f64> = run.samples.iter().map(|s| s.t).collect();
            let x: Vec<f64> = run
                .samples
                .iter()
                .map(|s| (s.state[0] - y0[0]) * v[0] + (s.state[1] - y0[1]) * v[1])
                .collect();
            // Start from a maximum: shift so the first crossing is upward.
            let xs: Vec<f64> = x.iter().map(|q| -q).collect();
            let w = measured_omega(&t, &xs);
            let w_lin = (lambda / M).sqrt();
            println!(
                "{name}: linearised f = {:.4} Hz, measured f = {:.4} Hz",
                w_lin / (2.0 * std::f64::consts::PI),
                w / (2.0 * std::f64::consts::PI)
            );
            assert_relative_eq!(w, w_lin, max_relative = 1e-4);
        }
    }
}

// ---------------------------------------------------------------- energy

#[test]
fn energy_conserved_for_the_point_rider_without_dampers() {
    // No hip torque, no dampers, fixed chassis: conservative. Start 2 cm off equilibrium,
    // integrate 2 s; the energy drift is set by the tolerance (rtol 1e-10): bound 1e-7
    // relative to the initial elastic + kinetic energy content of ~10 J.
    let a = point_rider(false);
    let m = ChassisMotion::at_rest_level();
    let y0 = a.nominal_state();
    let y = [y0[0] + 0.02, y0[1] - 0.01, 0.3, 0.0];
    let e0 = a.energy(&y, &m);
    let e_dyn = e0 - a.energy(&y0, &m);
    assert!(e_dyn > 1.0, "the test must store energy: {e_dyn} J");
    let run = a.simulate(|_t| m, (0.0, 2.0), &y, 1e-3, tight()).unwrap();
    let worst = run
        .samples
        .iter()
        .map(|s| (a.energy(&s.state, &m) - e0).abs())
        .fold(0.0, f64::max);
    println!("point rider: stored {e_dyn:.3} J, worst energy error {worst:.3e} J");
    assert!(worst < 1e-7 * e_dyn, "energy drift {worst} J");
}

#[test]
fn energy_balance_of_rider_a_without_dampers_includes_the_hip_work() {
    // With the torso, the hip torque does work on the leg (the torso does not rotate, the leg
    // does): E(t) - E(0) = integral of T_hip * omega_leg. The hip work is integrated as a
    // fifth state. Bound as above; and the hip work must be far above that bound, showing
    // the model is not conservative.
    let a = undamped_rider_a();
    let m = ChassisMotion::at_rest_level();
    let y0 = a.nominal_state();
    let y = [y0[0] + 0.02, y0[1] - 0.01, 0.3, 0.0];
    let e0 = a.energy(&y, &m);
    let e_dyn = e0 - a.energy(&y0, &m);
    let solver = Dopri5::new(Settings::<5>::new(1e-10, 1e-12)).unwrap();
    let mut sys = |_t: f64, z: &[f64; 5], dz: &mut [f64; 5]| {
        let s: RiderState = [z[0], z[1], z[2], z[3]];
        let d = a.derivative(&s, &m);
        dz[..4].copy_from_slice(&d);
        // omega_leg computed here independently of the crate: the rate of the leg angle
        // atan2(z, x) of r_CP = peg - hip, from r_CP and its rate -v.
        let (pg, _) = a.attachment_points();
        let e = a.eval(&s, &m);
        let d = RiderAConfig::default();
        let hip = [s[0] + d.hip[0] - d.com[0], s[1] + d.hip[1] - d.com[1]];
        let r = [pg[0] - hip[0], pg[1] - hip[1]];
        let rd = [-s[2], -s[3]];
        let omega = (r[0] * rd[1] - r[1] * rd[0]) / (r[0] * r[0] + r[1] * r[1]);
        dz[4] = e.hip_torque * omega;
    };
    let mut worst: f64 = 0.0;
    let mut max_work: f64 = 0.0;
    let mut obs = |_t: f64, z: &[f64; 5]| {
        let s: RiderState = [z[0], z[1], z[2], z[3]];
        worst = worst.max((a.energy(&s, &m) - e0 - z[4]).abs());
        max_work = max_work.max(z[4].abs());
    };
    let z0 = [y[0], y[1], y[2], y[3], 0.0];
    let sol = solver
        .integrate(
            &mut sys,
            (0.0, 2.0),
            &z0,
            Grid::Uniform {
                start: 0.0,
                dt: 1e-3,
            },
            &mut obs,
        )
        .unwrap();
    assert_eq!(sol.status, Status::Finished);
    println!(
        "rider A undamped: stored {e_dyn:.3} J, max |hip work| {max_work:.3} J, \
         worst balance error {worst:.3e} J"
    );
    assert!(worst < 1e-7 * e_dyn, "energy balance error {worst} J");
    assert!(max_work > 1e-3 * e_dyn, "hip work {max_work} J");
}

// ---------------------------------------------------------------- landing (thesis 4.4)

/// A jump: 0.2 s at rest, a take-off pulse (half-sine chassis acceleration, 0.15 s) to
/// 3.9 m/s upward, 0.8 s of flight (thesis 4.4: ~0.8 s flying time; z_dd = g), landing at
/// 3.9 m/s downward, a landing pulse (half-sine, 0.15 s) to rest, with a horizontal
/// deceleration of 0.3 times the vertical one during the landing (tyre friction); then rest.
fn jump_motion(a: &RiderA, t: f64) -> ChassisMotion {
    use std::f64::consts::PI;
    let v = G * 0.8 / 2.0; // g * t_flight / 2 = 3.92 m/s
    let tp = 0.15;
    let (t1, t2) = (0.2, 0.2 + tp);
    let (t3, t4) = (t2 + 0.8, t2 + 0.8 + tp);
    let pulse = |t0: f64| PI * v / (2.0 * tp) * (PI * (t - t0) / tp).sin();
    let (x_dd, z_dd, contact) = if t < t1 {
        (0.0, 0.0, true)
    } else if t < t2 {
        (0.0, -pulse(t1), true)
    } else if t < t3 {
        (0.0, G, false)
    } else if t < t4 {
        (-0.3 * pulse(t3), -pulse(t3), true)
    } else {
        (0.0, 0.0, true)
    };
    let mut m = a.chassis_motion(x_dd, z_dd, 0.0, 0.0);
    m.front_contact = contact;
    m.rear_contact = contact;
    m
}

#[test]
fn rider_a_landing_forces_are_several_times_rider_b() {
    // Thesis 4.4 (Fig. 4.4.1): at landings rider A's L_z and A_x are ~4 and ~6 times rider
    // B's, above 3000 N. The thesis' chassis motion is not available; this synthetic jump is
    // a stand-in (see `jump_motion`). Assert the thesis' order: rider A's peak L_z above
    // 3000 N and at least 3 times rider B's peak (the figures are reported by the test).
    let a = rider_a();
    let b = RiderBConfig::default().check().unwrap();
    let run = a
        .simulate(
            |t| jump_motion(&a, t),
            (0.0, 2.0),
            &a.nominal_state(),
            1.0 / 1600.0,
            RiderA::default_settings(),
        )
        .unwrap();
    assert_eq!(run.status, Status::Finished);
    let landing = |t: f64| (1.15..1.6).contains(&t);
    let peak = |f: &dyn Fn(&RiderForces) -> f64, rb: bool| {
        run.samples
            .iter()
            .filter(|s| landing(s.t))
            .map(|s| {
                if rb {
                    f(&b.forces(&[0.0; 4], &jump_motion(&a, s.t)))
                } else {
                    f(&s.forces)
                }
            })
            .fold(0.0, |acc: f64, x| acc.max(x.abs()))
    };
    let lz_a = peak(&|f| f.l_z, false);
    let lz_b = peak(&|f| f.l_z, true);
    let ax_a = peak(&|f| f.a_x, false);
    let ax_b = peak(&|f| f.a_x, true);
    let tot_a = peak(&|f| f.total().1, false);
    println!(
        "landing: L_z peak A {lz_a:.0} N, B {lz_b:.0} N (x{:.1}); A_x peak A {ax_a:.0} N, \
         B {ax_b:.0} N (x{:.1}); vertical total A {tot_a:.0} N",
        lz_a / lz_b,
        ax_a / ax_b
    );
    assert!(lz_a > 3000.0, "rider A L_z peak {lz_a} N");
    assert!(lz_a > 3.0 * lz_b, "ratio {}", lz_a / lz_b);
}

#[test]
fn series_driven_run_matches_closure_driven_run() {
    // The same jump sampled at 1600 Hz and read back by linear interpolation. The chassis
    // acceleration steps by g at take-off and landing (flight starts and ends with z_dd = g);
    // interpolation smears each step over one sample, an error in relative velocity of up to
    // g dt / 2 = 3.1e-3 m/s, which the dampers turn into (c_l + c_a) g dt / 2 = 5.7 N. The
    // smooth parts add ~1e-3 N. Bound: that damper estimate.
    let a = rider_a();
    let dt = 1.0 / 1600.0;
    let samples: Vec<ChassisMotion> = (0..=3200).map(|k| jump_motion(&a, k as f64 * dt)).collect();
    let series = ChassisSeries::new(0.0, dt, samples).unwrap();
    let s = RiderA::default_settings();
    let r1 = a
        .simulate(
            |t| jump_motion(&a, t),
            (0.0, 2.0),
            &a.nominal_state(),
            dt,
            s,
        )
        .unwrap();
    let r2 = a
        .simulate(|t| series.at(t), (0.0, 2.0), &a.nominal_state(), dt, s)
        .unwrap();
    assert_eq!(r1.samples.len(), r2.samples.len());
    let worst = r1
        .samples
        .iter()
        .zip(&r2.samples)
        .map(|(p, q)| {
            p.forces
                .as_array()
                .iter()
                .zip(q.forces.as_array())
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    let bound = (1350.0 + 515.0) * G * dt / 2.0;
    println!("series vs closure: worst force difference {worst:.2} N (bound {bound:.2} N)");
    assert!(worst < bound, "worst force difference {worst} N");
}

#[test]
fn simulate_rejects_bad_input() {
    let a = rider_a();
    let m = ChassisMotion::at_rest_level();
    let y = a.nominal_state();
    assert!(a.simulate(|_t| m, (0.0, 1.0), &y, 0.0, tight()).is_err());
    assert!(
        a.simulate(
            |_t| m,
            (0.0, 1.0),
            &[f64::NAN, 0.0, 0.0, 0.0],
            0.01,
            tight()
        )
        .is_err()
    );
    assert!(a.simulate(|_t| m, (1.0, 0.0), &y, 0.01, tight()).is_err());
    assert!(
        a.simulate(|_t| m, (0.0, 1.0), &y, 0.01, Settings::new(-1.0, 1e-9))
            .is_err()
    );
}

#[test]
fn rider_a_degenerate_geometry_gives_non_finite_status_not_a_panic() {
    // Put the peg exactly on the hip (dyadic coordinates, so the leg vector is exactly zero):
    // the leg direction is 0/0, the forces are non-finite, and the integrator reports a
    // status instead of panicking.
    let a = RiderAConfig {
        com: [-0.375, -0.75],
        hip: [-0.5, -0.625],
        shoulder: [-0.125, -1.0],
        ..Default::default()
    }
    .check()
    .unwrap();
    let y = a.nominal_state();
    let mut m = ChassisMotion::at_rest_level();
    m.peg.pos = [-0.5, -0.625];
    let f = a.forces(&y, &m);
    assert!(!f.l_x.is_finite() && !f.l_z.is_finite(), "{f:?}");
    let run = a.simulate(|_t| m, (0.0, 0.1), &y, 0.01, tight()).unwrap();
    assert_eq!(run.status, Status::NonFiniteState);
    // A non-finite chassis input likewise.
    let mut bad = ChassisMotion::at_rest_level();
    bad.z_dd = f64::NAN;
    assert!(bad.check().is_err());
    let run = a.simulate(|_t| bad, (0.0, 0.1), &y, 0.01, tight()).unwrap();
    assert_eq!(run.status, Status::NonFiniteState);
}
