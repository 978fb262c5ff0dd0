//! Invariants of the forward model: energy conservation without dissipation (also with
//! inerters), static equilibrium after settling (also with the suspension extras), speed
//! tracking.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use bike_planar::forward::*;
use bike_planar::params::BikeConfig;
use bike_planar::suspension::{QuadriLinearDamper, Spring};
use core_math::ode::{Dopri5, Grid, Settings, Status};

/// Runs the undamped, slip-free model from a 3 cm drop at 8 m/s with a pitch rate on a
/// sinusoidal road for 2 s; returns (largest energy deviation, initial energy, largest
/// change of forward kinetic energy, largest tyre lift-off).
fn energy_run(bike: &bike_planar::params::Bike, cfg: ForwardConfig) -> (f64, f64, f64, f64) {
    let cfg = cfg.without_dissipation().check().unwrap();
    let road = |x: f64| (0.02 * (x * 2.0).sin(), 0.04 * (x * 2.0).cos());
    let mut model = ForwardModel::new(bike, &cfg, FnGround(road), NoRider, Coast).unwrap();
    let mut y0 = model.resting_state(8.0);
    y0[1] -= 0.03; // lift 3 cm (z down)
    y0[7] = 0.5; // pitch rate
    let e0 = model.energy(&y0);
    let ode = Dopri5::new(Settings::new(1e-10, 1e-12)).unwrap();
    let mut states = Vec::new();
    {
        let mut obs = |_t: f64, y: &[f64; N_STATE]| states.push(*y);
        let sol = ode
            .integrate(
                &mut model,
                (0.0, 2.0),
                &y0,
                Grid::Uniform {
                    start: 0.0,
                    dt: 0.01,
                },
                &mut obs,
            )
            .unwrap();
        assert_eq!(sol.status, Status::Finished);
    }
    let (mut max_dev, mut max_swing, mut max_unload) = (0.0f64, 0.0f64, 0.0f64);
    let ke0 = 0.5 * bike.mass() * 64.0;
    for y in &states {
        max_dev = max_dev.max((model.energy(y) - e0).abs());
        let c = model.contact_forces(0.0, y);
        max_unload = max_unload.max(-c.deflection[0].min(c.deflection[1]));
        max_swing = max_swing.max((0.5 * bike.mass() * y[5] * y[5] - ke0).abs());
    }
    eprintln!(
        "energy: drift {max_dev:e} J, e0 {e0} J, swing {max_swing} J, max unload {max_unload} m"
    );
    (max_dev, e0, max_swing, max_unload)
}

/// Dampers, tyre damping and slip off: the mechanical energy (kinetic incl. wheel spins,
/// gravity, springs, tyres) is conserved while both tyres unload and reload. Dopri5 at
/// rtol 1e-10: drift over 2 s bound 1e-6 of the larger of the energy and the energy
/// exchanged. Linear springs, torsional rear (Table 3.2.2).
#[test]
fn energy_is_conserved_without_dissipation() {
    let bike = BikeConfig::default().check().unwrap();
    let (dev, e0, swing, unload) = energy_run(&bike, ForwardConfig::from_bike(&bike));
    assert!(
        unload > 0.0,
        "a wheel should leave the ground at least once"
    );
    assert!(swing > 1.0, "the run exchanges energy: {swing}");
    assert!(
        dev < 1e-6 * e0.abs().max(swing),
        "drift {dev} J of {e0} J (swing {swing})"
    );
}

/// The same with progressive springs (eq. 5.2.1, exponent 3, engaging early) and the rear
/// shock through a rising-rate linkage s = 0.2 a + 0.1 a^2: conservation checks that the
/// linkage torque is the virtual-work image of the shock force (the spring energies are
/// Simpson integrals on 64 panels, error far below the bound).
#[test]
fn energy_is_conserved_with_progressive_springs_and_linkage() {
    use bike_planar::suspension::{Linkage, SpringCurve};
    use core_math::linalg::Polynomial;
    let bike = BikeConfig::default().check().unwrap();
    let progressive = |rate: f64, stroke: f64, start: f64| Spring {
        curve: SpringCurve::Progressive {
            rate,
            max_force: 1.5 * rate * stroke,
            stroke,
            progressive_start: start,
            exponent: 3.0,
        },
        gain: 1.0,
        top_out_rate: 0.0,
    };
    let mut cfg = ForwardConfig::from_bike(&bike);
    cfg.front_spring = progressive(9800.0, 0.3, 0.05);
    cfg.rear = RearSuspension::Linkage {
        linkage: Linkage::new(Polynomial::new(vec![0.0, 0.2, 0.1]).unwrap()),
        spring: progressive(120_000.0, 0.12, 0.01),
        damper: QuadriLinearDamper::linear(0.0),
    };
    let (dev, e0, swing, unload) = energy_run(&bike, cfg);
    assert!(unload > 0.0);
    assert!(swing > 1.0);
    assert!(
        dev < 1e-6 * e0.abs().max(swing),
        "drift {dev} J of {e0} J (swing {swing})"
    );
}

/// Parallel inerters at both ends (issue 19 item 5, Smith 2002): with the rising-rate
/// linkage (s'' != 0) the energy with the inerters' kinetic energy b zf'^2 / 2 +
/// b (s' ar')^2 / 2 is conserved, which checks the mass-matrix terms b_f, b_r s'^2 and the
/// velocity term b_r s' s'' ar'^2 together (a missing or wrong term drifts by the order of
/// the energy exchanged); the torsional rear (s' = 1) likewise. Same bound as above.
#[test]
fn energy_is_conserved_with_inerters() {
    use bike_planar::suspension::{ElementExtras, Linkage};
    use core_math::linalg::Polynomial;
    let bike = BikeConfig::default().check().unwrap();
    let inerters = [
        ElementExtras {
            inerter: 20.0,
            ..Default::default()
        },
        ElementExtras {
            inerter: 400.0,
            ..Default::default()
        },
    ];
    let mut torsional = ForwardConfig::from_bike(&bike);
    torsional.extras = inerters;
    let mut linkage = torsional.clone();
    linkage.rear = RearSuspension::Linkage {
        linkage: Linkage::new(Polynomial::new(vec![0.0, 0.2, 0.3]).unwrap()),
        spring: Spring::linear(120_000.0),
        damper: QuadriLinearDamper::linear(0.0),
    };
    for cfg in [torsional, linkage] {
        let (dev, e0, swing, _) = energy_run(&bike, cfg);
        assert!(swing > 1.0);
        assert!(
            dev < 1e-6 * e0.abs().max(swing),
            "drift {dev} J of {e0} J (swing {swing})"
        );
    }
}

/// Extras and equilibrium: an inerter and friction carry no force at rest, so the static
/// state (Newton on the accelerations) is the plain model's to the solver tolerance, and
/// the accelerations at a moving state with an inerter b on the fork satisfy
/// (M_r + b e e^T) qdd = r with the plain model's reduced mass matrix M_r and right-hand
/// side r: the inerter is added mass on z_f and nothing else.
#[test]
fn extras_keep_statics_and_the_inerter_is_added_mass() {
    use bike_planar::suspension::{ElementExtras, Friction};
    let bike = BikeConfig::default().check().unwrap();
    let plain = ForwardConfig::from_bike(&bike).check().unwrap();
    let mut extra = plain.clone();
    extra.extras = [
        ElementExtras {
            friction: Some(Friction {
                force: 40.0,
                velocity_scale: 0.01,
            }),
            inerter: 15.0,
            ..Default::default()
        },
        ElementExtras {
            friction: Some(Friction {
                force: 30.0,
                velocity_scale: 0.01,
            }),
            inerter: 100.0,
            ..Default::default()
        },
    ];
    let extra = extra.check().unwrap();
    let mut a = ForwardModel::new(&bike, &plain, Flat, NoRider, Coast).unwrap();
    let mut b = ForwardModel::new(&bike, &extra, Flat, NoRider, Coast).unwrap();
    let (sa, sb) = (a.static_state(0.0), b.static_state(0.0));
    assert!(sa.converged && sb.converged);
    for i in 0..N_STATE {
        assert!(
            (sa.y[i] - sb.y[i]).abs() < 1e-8,
            "{i}: {} {}",
            sa.y[i],
            sb.y[i]
        );
    }
    // inerter only on the fork, no friction: compare with the plain model
    let mut fork = plain.clone();
    fork.extras[0].inerter = 15.0;
    let mut c = ForwardModel::new(&bike, &fork, Flat, NoRider, Coast).unwrap();
    let mut y = a.resting_state(5.0);
    y[1] -= 0.02;
    y[8] = 0.7; // fork velocity
    let ec = c.evaluate(0.0, &y);
    let ea = a.evaluate(0.0, &y);
    // the same state through the reduced 5x5 system of the module docs: with
    // M_r = M - C D^-1 C^T, M_r qdd_a = r and (M_r + b e e^T) qdd_c = r, so
    // M_r (qdd_c - qdd_a) = -b zf''_c e (bound: rounding of two solves, 1e-9 of M_r qdd)
    let q = nalgebra::Vector5::from_column_slice(&y[0..5]);
    let m = bike.mass_matrix(&q);
    let cpl = bike.spin_coupling();
    let cfgb = bike.config();
    let d = nalgebra::Matrix2::new(cfgb.rear_wheel_inertia, 0.0, 0.0, cfgb.front_wheel_inertia);
    let m_r = m - cpl * d.try_inverse().unwrap() * cpl.transpose();
    let lhs = m_r * (ec.qdd - ea.qdd);
    let scale = (m_r * ea.qdd).amax().max(1.0);
    for i in 0..5 {
        let want = if i == 3 { -15.0 * ec.qdd[3] } else { 0.0 };
        assert!(
            (lhs[i] - want).abs() < 1e-9 * scale,
            "{i}: {} {want}",
            lhs[i]
        );
    }
}

/// With dampers on, the bike settles on level ground; then N_f + N_r equals the weight
/// (rider absent) to 1e-6 (residual motion after 4 s of damped settling) and the split
/// is the centre-of-mass split of the settled configuration.
#[test]
fn settles_to_static_equilibrium() {
    let bike = BikeConfig::default().check().unwrap();
    let cfg = ForwardConfig::from_bike(&bike).check().unwrap();
    let mut model = ForwardModel::new(&bike, &cfg, Flat, NoRider, Coast).unwrap();
    let y0 = model.resting_state(0.0);
    let ode = Dopri5::new(Settings::new(1e-8, 1e-10)).unwrap();
    let sol = ode
        .integrate(
            &mut model,
            (0.0, 4.0),
            &y0,
            Grid::None,
            &mut core_math::ode::NoOutput,
        )
        .unwrap();
    assert_eq!(sol.status, Status::Finished);
    let c = model.contact_forces(sol.t, &sol.y);
    let w = bike.mass() * bike.config().gravity;
    eprintln!(
        "settled: {:?} sum-1 {:e}",
        c.normal,
        (c.normal[0] + c.normal[1]) / w - 1.0
    );
    assert!(
        ((c.normal[0] + c.normal[1]) / w - 1.0).abs() < 1e-6,
        "{:?} vs {w}",
        c.normal
    );
    // split by moments about the rear axle x (forces vertical at the axles)
    let st = State::from_array(&sol.y);
    let z = bike_planar::kinematics::Q::zeros();
    let (mut m, mut mx) = (0.0, 0.0);
    for b in bike_planar::kinematics::Body::ALL {
        let (mass, _) = bike.body_inertia(b);
        m += mass;
        mx += mass * bike.body(b, &st.q, &z).com.position[0];
    }
    use bike_planar::kinematics::Point;
    let xr = bike.point(Point::RearAxle, &st.q, &z).position[0];
    let xf = bike.point(Point::FrontAxle, &st.q, &z).position[0];
    let nf = w * (mx / m - xr) / (xf - xr);
    assert!(
        (c.normal[0] / nf - 1.0).abs() < 1e-6,
        "N_f {} vs {nf}",
        c.normal[0]
    );
}

/// Speed tracking, the braking scenario of thesis 5.2.1 on level ground: 10 -> 4 m/s in
/// 2 s, 60 % front. Speed within 0.2 m/s of the target after the ramp (P control with
/// feed-forward; 0.2 m/s is 5 % of the final speed), and no wheel locks (|slip| small).
#[test]
fn speed_controller_tracks_a_braking_ramp() {
    let bike = BikeConfig::default().check().unwrap();
    let cfg = ForwardConfig::from_bike(&bike).check().unwrap();
    let target = |t: f64| {
        if t < 0.5 {
            (10.0, 0.0)
        } else if t < 2.5 {
            (10.0 - 3.0 * (t - 0.5), -3.0)
        } else {
            (4.0, 0.0)
        }
    };
    let ctl = SpeedController {
        target,
        mass: bike.mass(),
        radius: bike.config().rear_radius,
        gain: 2.0,
        front_share: 0.6,
        max_drive: 500.0,
        max_brake: 1500.0,
    };
    let mut model = ForwardModel::new(&bike, &cfg, Flat, NoRider, ctl).unwrap();
    let y0 = model.resting_state(10.0);
    let ode = Dopri5::new(Settings::new(1e-6, 1e-8)).unwrap();
    let mut samples = Vec::new();
    {
        let mut obs = |t: f64, y: &[f64; N_STATE]| samples.push((t, *y));
        let sol = ode
            .integrate(
                &mut model,
                (0.0, 4.0),
                &y0,
                Grid::Uniform {
                    start: 0.0,
                    dt: 0.05,
                },
                &mut obs,
            )
            .unwrap();
        assert_eq!(sol.status, Status::Finished);
    }
    for (t, y) in &samples {
        if *t > 3.0 && (*t - 4.0).abs() < 1e-9 {
            eprintln!("final v {}", y[5]);
        }
        if *t > 3.0 {
            assert!((y[5] - 4.0).abs() < 0.2, "t {t}: v {}", y[5]);
        }
        let v = y[5];
        let slip_r = (y[10] * bike.config().rear_radius - v) / v;
        assert!(slip_r.abs() < 0.1, "t {t}: rear slip {slip_r}");
    }
}

/// One second at 10 m/s on an ISO 8608 class-C road synthesised by `road` (the road crate's
/// `Profile` is a `Ground`): the run finishes, and the mean normal force over the run equals
/// the weight up to the change of vertical momentum (|dp_z| / T, a few N) and sampling:
/// tolerance 3 % of the weight.
#[test]
fn class_c_road_mean_load_is_the_weight() {
    use road::iso8608::IsoClass;
    use road::synthesis::IsoRoad;
    let bike = BikeConfig::default().check().unwrap();
    let cfg = ForwardConfig::from_bike(&bike).check().unwrap();
    let mut profile = IsoRoad::new(IsoClass::C, 40.0, 0.02, 11, 0)
        .synthesize()
        .unwrap();
    // start the road under the rear wheel at x = -5 m so both wheels stay on it
    profile = road::profile::Profile::uniform(-5.0, 0.02, profile.z().to_vec()).unwrap();
    let mut model = ForwardModel::new(&bike, &cfg, profile, NoRider, Coast).unwrap();
    let y0 = model.resting_state(10.0);
    let ode = Dopri5::new(Settings::new(1e-6, 1e-8)).unwrap();
    let mut ys = Vec::new();
    {
        let mut obs = |_t: f64, y: &[f64; N_STATE]| ys.push(*y);
        let sol = ode
            .integrate(
                &mut model,
                (0.0, 1.0),
                &y0,
                Grid::Uniform {
                    start: 0.0,
                    dt: 1.0 / 1600.0,
                },
                &mut obs,
            )
            .unwrap();
        assert_eq!(sol.status, Status::Finished);
    }
    let mean: f64 = ys
        .iter()
        .map(|y| {
            let c = model.contact_forces(0.0, y);
            c.normal[0] + c.normal[1]
        })
        .sum::<f64>()
        / ys.len() as f64;
    let w = bike.mass() * bike.config().gravity;
    assert!(
        (mean / w - 1.0).abs() < 0.03,
        "mean load {mean} vs weight {w}"
    );
}

/// The rider sign convention in the forward model (thesis-notes erratum 9): a rider that
/// only stands on the pegs pushes the chassis with L_z = +m_r g; after settling the tyres
/// carry bike and rider, N_f + N_r = (m + m_r) g (bound 1e-6 as above), and the rear takes
/// more than without the rider (the pegs are behind the chassis centre of mass).
#[test]
fn standing_rider_load_reaches_the_ground() {
    let bike = BikeConfig::default().check().unwrap();
    let cfg = ForwardConfig::from_bike(&bike).check().unwrap();
    let (mr, g) = (bike.config().rider_mass, bike.config().gravity);
    let rider = move |_t: f64, _s: &State| rider::RiderForces {
        l_z: mr * g,
        ..Default::default()
    };
    let ode = Dopri5::new(Settings::new(1e-8, 1e-10)).unwrap();
    let settle = |normal: &mut [f64; 2], with_rider: bool| {
        let sol;
        let c = if with_rider {
            let mut model = ForwardModel::new(&bike, &cfg, Flat, rider, Coast).unwrap();
            let y0 = model.resting_state(0.0);
            sol = ode
                .integrate(
                    &mut model,
                    (0.0, 5.0),
                    &y0,
                    Grid::None,
                    &mut core_math::ode::NoOutput,
                )
                .unwrap();
            model.contact_forces(sol.t, &sol.y)
        } else {
            let mut model = ForwardModel::new(&bike, &cfg, Flat, NoRider, Coast).unwrap();
            let y0 = model.resting_state(0.0);
            sol = ode
                .integrate(
                    &mut model,
                    (0.0, 5.0),
                    &y0,
                    Grid::None,
                    &mut core_math::ode::NoOutput,
                )
                .unwrap();
            model.contact_forces(sol.t, &sol.y)
        };
        assert_eq!(sol.status, Status::Finished);
        *normal = c.normal;
    };
    let (mut with, mut without) = ([0.0; 2], [0.0; 2]);
    settle(&mut with, true);
    settle(&mut without, false);
    let w = (bike.mass() + mr) * g;
    assert!(
        ((with[0] + with[1]) / w - 1.0).abs() < 1e-6,
        "{with:?} vs {w}"
    );
    assert!(
        with[1] - without[1] > with[0] - without[0],
        "{with:?} {without:?}"
    );
}

/// Airborne aids (thesis 5.2.1): zero while a tyre touches, the saturated PD law when both
/// are off the ground; in a 2 m drop with 0.2 rad initial pitch the pitch aid brings the
/// pitch down faster than free flight (where pitch is nearly constant).
#[test]
fn airborne_aids_act_only_in_flight() {
    let bike = BikeConfig::default().check().unwrap();
    let i_pitch = bike.mass_matrix(&bike_planar::kinematics::Q::zeros())[(2, 2)];
    let mut cfg = ForwardConfig::from_bike(&bike);
    cfg.pitch_aid = Some(Aid::thesis_pitch(i_pitch));
    cfg.vertical_aid = Some(Aid::thesis_vertical(bike.mass(), 75.0 * 9.81, 0.0));
    let cfg = cfg.check().unwrap();
    let mut model = ForwardModel::new(&bike, &cfg, Flat, NoRider, Coast).unwrap();
    let ground = model.resting_state(0.0);
    assert_eq!(model.contact_forces(0.0, &ground).aids, [0.0, 0.0]);
    let mut fly = ground;
    fly[1] -= 2.0;
    fly[2] = 0.2;
    let c = model.contact_forces(0.0, &fly);
    let pitch = cfg.pitch_aid.unwrap();
    let vert = cfg.vertical_aid.unwrap();
    assert_eq!(c.aids[0], pitch.action(0.2, 0.0));
    assert_eq!(
        c.aids[1],
        (-vert.stiffness * fly[1]).clamp(-vert.limit, vert.limit)
    );
    assert_eq!(c.aids[1], 0.3 * (75.0 * 9.81)); // saturated: 2 m up needs a large push down
    // 1 rad and 20 rad/s (k ~ 1.6e3 N m/rad, c ~ 250 N m s/rad) saturate at 5000 N m
    let mut big = fly;
    big[2] = 1.0;
    big[7] = 20.0;
    assert_eq!(model.contact_forces(0.0, &big).aids[0], -5000.0);
    // integrate 0.4 s of flight (fall of ~0.8 m, no landing) with and without the aid
    let ode = Dopri5::new(Settings::new(1e-8, 1e-10)).unwrap();
    let sol = ode
        .integrate(
            &mut model,
            (0.0, 0.4),
            &fly,
            Grid::None,
            &mut core_math::ode::NoOutput,
        )
        .unwrap();
    let free_cfg = ForwardConfig::from_bike(&bike).check().unwrap();
    let mut free = ForwardModel::new(&bike, &free_cfg, Flat, NoRider, Coast).unwrap();
    let sol_free = ode
        .integrate(
            &mut free,
            (0.0, 0.4),
            &fly,
            Grid::None,
            &mut core_math::ode::NoOutput,
        )
        .unwrap();
    assert!(
        sol.y[2].abs() < 0.5 * sol_free.y[2].abs(),
        "aided {} free {}",
        sol.y[2],
        sol_free.y[2]
    );
}

/// Aid validation rules.
#[test]
fn aid_rules_reject() {
    let a = Aid::thesis_pitch(30.0);
    assert!(Aid { limit: -1.0, ..a }.check().is_err());
    assert!(
        Aid {
            damping: f64::NAN,
            ..a
        }
        .check()
        .is_err()
    );
    assert!(
        Aid {
            reference: f64::INFINITY,
            ..a
        }
        .check()
        .is_err()
    );
    assert!(a.check().is_ok());
    // 1 Hz: k = I (2 pi)^2
    assert!((a.stiffness - 30.0 * (2.0 * std::f64::consts::PI).powi(2)).abs() < 1e-9);
}
