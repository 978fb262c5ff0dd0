//! Invariants of the equations of motion (issue 5, "Invariants as tests"; thesis-notes
//! erratum 9): static equilibrium on level ground and steady braking, solved from eq. 3.1.2
//! for the contact and suspension forces.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use bike_planar::kinematics::{Body, MU, Point, Q};
use bike_planar::params::{Bike, BikeConfig};
use nalgebra::{DMatrix, DVector};
use rider::RiderForces;

/// Solves `cols * u = rhs` in the least-squares sense and returns u and the residual norm.
fn solve(
    cols: &[nalgebra::SVector<f64, 5>],
    rhs: nalgebra::SVector<f64, 5>,
) -> (DVector<f64>, f64) {
    let a = DMatrix::from_columns(
        &cols
            .iter()
            .map(|c| DVector::from_column_slice(c.as_slice()))
            .collect::<Vec<_>>(),
    );
    let b = DVector::from_column_slice(rhs.as_slice());
    let svd = a.clone().svd(true, true);
    let u = svd.solve(&b, 1e-12).expect("svd solve");
    let r = (&a * &u - &b).norm();
    (u, r)
}

/// Weighted mean horizontal position and height of the four bodies at q.
fn bike_com(bike: &Bike, q: &Q) -> (f64, f64, f64) {
    let (mut m, mut mx, mut mh) = (0.0, 0.0, 0.0);
    for b in Body::ALL {
        let (mass, _) = bike.body_inertia(b);
        let p = bike.body(b, q, &Q::zeros()).com.position;
        m += mass;
        mx += mass * p[0];
        mh += mass * -p[1];
    }
    (m, mx, mh)
}

fn configurations() -> Vec<Q> {
    // level chassis (mu = 0) with several suspension states; the equilibrium itself does
    // not need the contacts to touch a particular ground.
    vec![
        Q::zeros(),
        Q::new(0.0, 0.08, 0.0, 0.10, 0.09),
        Q::new(2.0, 0.15, 0.0, 0.25, 0.30),
    ]
}

/// A bike with its rider standing still (rider on chassis: peg [0, m_r g], thesis-notes
/// erratum 9): N_f + N_r = (m + m_r) g and the split follows the centre of mass. The
/// solve is exact up to rounding: relative tolerance 1e-10.
#[test]
fn static_equilibrium_on_level_ground() {
    let bike = BikeConfig::default().check().unwrap();
    let c = bike.config();
    let g = c.gravity;
    let mr = c.rider_mass;
    for q in configurations() {
        let z = Q::zeros();
        let e = bike.equations(&q, &z, [0.0; 2]);
        let rider = RiderForces {
            l_z: mr * g,
            ..Default::default()
        };
        let fr = nalgebra::Vector4::from(rider.as_array());
        // 0 = A_w g + A_s f_s + A_r f_r + A_t f_t, unknowns [N_f, N_r, S_f, T_r]
        let rhs = -(e.a_w * g + e.a_r * fr);
        let cols = [
            e.a_t.column(0).into(),
            e.a_t.column(1).into(),
            e.a_s.column(0).into(),
            e.a_s.column(1).into(),
        ];
        let (u, res) = solve(&cols, rhs);
        let w_total = (bike.mass() + mr) * g;
        assert!(res < 1e-9 * w_total, "residual {res}");
        let (nf, nr) = (u[0], u[1]);
        assert!(
            ((nf + nr) / w_total - 1.0).abs() < 1e-10,
            "N_f + N_r = {}",
            nf + nr
        );
        // moment balance about the rear contact: N_f (x_f - x_r) = sum m_i g (x_i - x_r) + m_r g (x_P - x_r)
        let xr = bike.point(Point::RearContact, &q, &z).position[0];
        let xf = bike.point(Point::FrontContact, &q, &z).position[0];
        let xp = bike.point(Point::FootPeg, &q, &z).position[0];
        let (m, mx, _) = bike_com(&bike, &q);
        let nf_expected = g * ((mx - m * xr) + mr * (xp - xr)) / (xf - xr);
        assert!(
            (nf / nf_expected - 1.0).abs() < 1e-10,
            "N_f {nf} vs {nf_expected}"
        );
        assert!(nf > 0.0 && nr > 0.0);
        // suspension forces carry the sprung load: positive (compressive)
        assert!(u[2] > 0.0 && u[3] > 0.0, "S_f {}, T_r {}", u[2], u[3]);
    }
}

/// Steady front braking at deceleration a, wheels rolling (spin accelerations -a/R):
/// B_f = (m + m_r) a and the front load grows by
/// (sum m_i h_i a + m_r h_H a + (I_1 + I_4) a / R) / w, heights above the front contact,
/// which for wheels without spin inertia is the textbook m a h / w (the rider's inertial force enters at the handlebar, rider B of
/// thesis 4.3). Exact up to rounding: relative tolerance 1e-9.
#[test]
fn steady_braking_transfers_load_by_m_a_h_over_w() {
    for wheel_inertia in [0.0, 1.0] {
        let cfg = BikeConfig {
            rear_wheel_inertia: 0.7 * wheel_inertia,
            front_wheel_inertia: 0.5 * wheel_inertia,
            ..BikeConfig::default()
        };
        let bike = cfg.check().unwrap();
        let c = bike.config();
        let (g, mr, a) = (c.gravity, c.rider_mass, 6.0);
        for q in configurations() {
            let z = Q::zeros();
            let solve_for = |acc: f64| {
                let qd = Q::new(10.0, 0.0, 0.0, 0.0, 0.0);
                let qdd = Q::new(-acc, 0.0, 0.0, 0.0, 0.0);
                let spin = [-acc / c.rear_radius, -acc / c.front_radius];
                let e = bike.equations(&q, &qd, spin);
                let rider = RiderForces::from_array([0.0, mr * g, mr * acc, 0.0]);
                let fr = nalgebra::Vector4::from(rider.as_array());
                let rhs = e.m * qdd + e.m_v - e.a_w * g - e.a_r * fr;
                // unknowns [N_f, N_r, B_f, S_f, T_r]
                let cols = [
                    e.a_t.column(0).into(),
                    e.a_t.column(1).into(),
                    e.a_t.column(2).into(),
                    e.a_s.column(0).into(),
                    e.a_s.column(1).into(),
                ];
                let (u, res) = solve(&cols, rhs);
                assert!(res < 1e-9 * (bike.mass() + mr) * g, "residual {res}");
                u
            };
            let u0 = solve_for(0.0);
            let u = solve_for(a);
            let m_tot = bike.mass() + mr;
            assert!((u[2] / (m_tot * a) - 1.0).abs() < 1e-10, "B_f {}", u[2]);
            assert!(((u[0] + u[1]) / (m_tot * g) - 1.0).abs() < 1e-10);
            let xr = bike.point(Point::RearContact, &q, &z).position[0];
            let xf = bike.point(Point::FrontContact, &q, &z).position[0];
            let h_bar = -bike.point(Point::Handlebar, &q, &z).position[1];
            // heights above the braking (front) contact point: with the suspension
            // compressed the two contacts need not be at one height
            let h_c = -bike.point(Point::FrontContact, &q, &z).position[1];
            let (m, _, mh) = bike_com(&bike, &q);
            let spin_i =
                c.rear_wheel_inertia / c.rear_radius + c.front_wheel_inertia / c.front_radius;
            let transfer = ((mh - m * h_c) * a + mr * (h_bar - h_c) * a + spin_i * a) / (xf - xr);
            let dnf = u[0] - u0[0];
            assert!(
                (dnf / transfer - 1.0).abs() < 1e-9,
                "I scale {wheel_inertia}, q {q:?}: dN_f {dnf} vs {transfer}"
            );
            assert!(((u0[1] - u[1]) / transfer - 1.0).abs() < 1e-9);
            assert_eq!(q[MU], 0.0);
        }
    }
}
