//! The closed forms printed in thesis App. B ("Equations of motion of the estimator"),
//! transcribed term by term, as a cross-check of the derivation in `dynamics`.
//! The printed model has a massless swingarm (`make_BODY(T__2, 0, 0, I__2, 0)`), so the
//! comparison uses `swingarm_mass = 0`. Printed wheel spin accelerations $\ddot\mu_1$,
//! $\ddot\mu_4$ are about +y: $\ddot\mu_1 = -\ddot\theta_r$, $\ddot\mu_4 = -\ddot\theta_f$.
//! Printed $f_r$ is the force of the chassis on the rider: printed $A_r$ = minus ours.

use nalgebra::SMatrix;

use crate::dynamics::Equations;
use crate::kinematics::{Matrix5, Q};
use crate::params::Bike;

/// App. B as printed, at $(q, \dot q)$ and spin accelerations (forward positive).
pub(crate) fn printed(bike: &Bike, q: &Q, qd: &Q, spin_acc: [f64; 2]) -> Equations {
    let c = bike.config();
    let (m1, m3, m4) = (c.rear_wheel_mass, c.chassis_mass, c.front_wheel_mass);
    let (i1, i2, i3, i4) = (
        c.rear_wheel_inertia,
        c.swingarm_inertia,
        c.chassis_inertia,
        c.front_wheel_inertia,
    );
    let (lr, a0, rr, rf, h, b, w, e) = (
        c.swingarm_length,
        c.swingarm_angle0,
        c.rear_radius,
        c.front_radius,
        c.com_height,
        c.com_from_rear,
        c.wheelbase,
        c.caster,
    );
    let (mu, zf, ar) = (q[2], q[3], q[4]);
    let (mud, zfd, ard) = (qd[2], qd[3], qd[4]);
    let mu1dd = -spin_acc[0];
    let mu4dd = -spin_acc[1];
    let s = f64::sin;
    let co = f64::cos;
    let mt = m4 + m1 + m3;

    let mut m = Matrix5::zeros();
    m[(0, 0)] = mt;
    m[(0, 2)] = ((s(mu + a0 - ar) - s(mu + a0)) * lr + co(mu) * (h - rr) + s(mu) * b) * m1
        + (-zf * co(mu + e) + co(mu) * (h - rf) + (b - w) * s(mu)) * m4;
    m[(0, 3)] = -m4 * s(mu + e);
    m[(0, 4)] = -lr * m1 * s(mu + a0 - ar);
    m[(1, 1)] = mt;
    m[(1, 2)] = ((co(mu + a0 - ar) - co(mu + a0)) * lr + (-h + rr) * s(mu) + co(mu) * b) * m1
        + (zf * s(mu + e) + (rf - h) * s(mu) + (b - w) * co(mu)) * m4;
    m[(1, 3)] = -m4 * co(mu + e);
    m[(1, 4)] = -lr * m1 * co(mu + a0 - ar);
    m[(2, 2)] = ((-2.0 * co(ar) + 2.0) * lr * lr
        + ((-2.0 * rr + 2.0 * h) * s(a0 - ar)
            + 2.0 * co(a0 - ar) * b
            + (-2.0 * h + 2.0 * rr) * s(a0)
            - 2.0 * b * co(a0))
            * lr
        + rr * rr
        - 2.0 * rr * h
        + b * b
        + h * h)
        * m1
        + (zf * zf + ((2.0 * b - 2.0 * w) * s(e) + (2.0 * rf - 2.0 * h) * co(e)) * zf + rf * rf
            - 2.0 * rf * h
            + b * b
            - 2.0 * b * w
            + h * h
            + w * w)
            * m4
        + i1
        + i2
        + i3
        + i4;
    m[(2, 3)] = ((rf - h) * s(e) + (w - b) * co(e)) * m4;
    m[(2, 4)] =
        ((co(ar) - 1.0) * lr * lr + ((-h + rr) * s(a0 - ar) - co(a0 - ar) * b) * lr) * m1 - i1 - i2;
    m[(3, 3)] = m4;
    m[(4, 4)] = lr * lr * m1 + i1 + i2;
    for i in 0..5 {
        for j in 0..i {
            m[(i, j)] = m[(j, i)];
        }
    }

    let mut mv = Q::zeros();
    mv[0] = (((co(mu + a0 - ar) - co(mu + a0)) * lr + (-h + rr) * s(mu) + co(mu) * b) * mud * mud
        - 2.0 * ard * co(mu + a0 - ar) * mud * lr
        + ard * ard * co(mu + a0 - ar) * lr)
        * m1
        + ((zf * s(mu + e) + (rf - h) * s(mu) + (b - w) * co(mu)) * mud * mud
            - 2.0 * co(mu + e) * zfd * mud)
            * m4;
    mv[1] = (((-s(mu + a0 - ar) + s(mu + a0)) * lr - s(mu) * b + (-h + rr) * co(mu)) * mud * mud
        + 2.0 * ard * s(mu + a0 - ar) * mud * lr
        - ard * ard * s(mu + a0 - ar) * lr)
        * m1
        + ((zf * co(mu + e) + s(mu) * (w - b) + (rf - h) * co(mu)) * mud * mud
            + 2.0 * s(mu + e) * zfd * mud)
            * m4;
    mv[2] = ((2.0 * s(ar) * lr * lr
        + (2.0 * s(a0 - ar) * b + (-2.0 * h + 2.0 * rr) * co(a0 - ar)) * lr)
        * ard
        * mud
        + (-s(ar) * lr * lr + (-s(a0 - ar) * b + (h - rr) * co(a0 - ar)) * lr) * ard * ard)
        * m1
        + (2.0 * zf + (2.0 * b - 2.0 * w) * s(e) + (2.0 * rf - 2.0 * h) * co(e)) * zfd * mud * m4
        + i1 * mu1dd
        + i4 * mu4dd;
    mv[3] = (-zf + (w - b) * s(e) + (h - rf) * co(e)) * mud * mud * m4;
    mv[4] = (-s(ar) * lr * lr + (-s(a0 - ar) * b + (h - rr) * co(a0 - ar)) * lr) * mud * mud * m1
        - i1 * mu1dd;

    let mut aw = Q::zeros();
    aw[1] = mt;
    aw[2] = ((co(mu + a0 - ar) - co(mu + a0)) * lr + (-h + rr) * s(mu) + co(mu) * b) * m1
        + (zf * s(mu + e) + (rf - h) * s(mu) + (b - w) * co(mu)) * m4;
    aw[3] = -m4 * co(mu + e);
    aw[4] = -lr * m1 * co(mu + a0 - ar);

    let mut a_s = SMatrix::<f64, 5, 2>::zeros();
    a_s[(3, 0)] = -1.0;
    a_s[(4, 1)] = -1.0;

    let (xp, zp) = (c.footpeg[0], c.footpeg[1]);
    let (xh, zh) = (c.handlebar[0], c.handlebar[1]);
    let mut a_r = SMatrix::<f64, 5, 4>::zeros();
    a_r[(0, 0)] = -1.0;
    a_r[(0, 2)] = -1.0;
    a_r[(1, 1)] = -1.0;
    a_r[(1, 3)] = -1.0;
    a_r[(2, 0)] = s(mu) * xp - co(mu) * zp;
    a_r[(2, 1)] = co(mu) * xp + s(mu) * zp;
    a_r[(2, 2)] = s(mu) * xh - co(mu) * zh;
    a_r[(2, 3)] = co(mu) * xh + s(mu) * zh;

    let mut a_t = SMatrix::<f64, 5, 5>::zeros();
    a_t[(0, 0)] = -s(mu);
    a_t[(0, 1)] = -s(mu);
    a_t[(0, 2)] = -co(mu);
    a_t[(0, 3)] = -co(mu);
    a_t[(0, 4)] = co(mu);
    a_t[(1, 0)] = -co(mu);
    a_t[(1, 1)] = -co(mu);
    a_t[(1, 2)] = s(mu);
    a_t[(1, 3)] = s(mu);
    a_t[(1, 4)] = -s(mu);
    a_t[(2, 0)] = -zf * s(e) - b + w;
    a_t[(2, 1)] = co(a0) * lr - lr * co(a0 - ar) - b;
    a_t[(2, 2)] = zf * co(e) - h;
    a_t[(2, 3)] = s(a0) * lr - lr * s(a0 - ar) - h;
    a_t[(2, 4)] = -s(a0) * lr + lr * s(a0 - ar) + h;
    a_t[(3, 0)] = co(e);
    a_t[(3, 2)] = s(e);
    a_t[(4, 1)] = lr * co(a0 - ar);
    a_t[(4, 3)] = lr * s(a0 - ar) + rr;
    a_t[(4, 4)] = -lr * s(a0 - ar) - rr;

    Equations {
        m,
        m_v: mv,
        a_w: aw,
        a_s,
        a_r,
        a_t,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::BikeConfig;

    /// Compare every printed entry with the derivation at a few generic states; collect
    /// the entries that differ by more than 1e-9 (both are closed forms of the same
    /// quantities: only rounding separates agreeing terms).
    fn disagreements(bike: &Bike, q: Q, qd: Q, spin: [f64; 2]) -> Vec<String> {
        let ours = bike.equations(&q, &qd, spin);
        let p = printed(bike, &q, &qd, spin);
        let mut out = Vec::new();
        // Both sides are closed forms of the same quantities evaluated in f64: agreeing
        // terms differ by rounding only (entries up to ~1e3, so 1e-9 is ~1e4 ulp).
        let tol = 1e-9;
        for i in 0..5 {
            for j in 0..5 {
                if (ours.m[(i, j)] - p.m[(i, j)]).abs() > tol {
                    out.push(format!(
                        "M[{},{}]: ours {:.6} printed {:.6}",
                        i + 1,
                        j + 1,
                        ours.m[(i, j)],
                        p.m[(i, j)]
                    ));
                }
                if (ours.a_t[(i, j)] - p.a_t[(i, j)]).abs() > tol {
                    out.push(format!(
                        "A_t[{},{}]: ours {:.6} printed {:.6}",
                        i + 1,
                        j + 1,
                        ours.a_t[(i, j)],
                        p.a_t[(i, j)]
                    ));
                }
            }
            if (ours.m_v[i] - p.m_v[i]).abs() > tol {
                out.push(format!(
                    "m_v[{}]: ours {:.6} printed {:.6}",
                    i + 1,
                    ours.m_v[i],
                    p.m_v[i]
                ));
            }
            if (ours.a_w[i] - p.a_w[i]).abs() > tol {
                out.push(format!(
                    "A_w[{}]: ours {:.6} printed {:.6}",
                    i + 1,
                    ours.a_w[i],
                    p.a_w[i]
                ));
            }
            for j in 0..4 {
                // printed f_r is chassis-on-rider: printed A_r = -ours
                if (ours.a_r[(i, j)] + p.a_r[(i, j)]).abs() > tol {
                    out.push(format!(
                        "A_r[{},{}]: ours {:.6} printed(-) {:.6}",
                        i + 1,
                        j + 1,
                        ours.a_r[(i, j)],
                        -p.a_r[(i, j)]
                    ));
                }
            }
            for j in 0..2 {
                if (ours.a_s[(i, j)] - p.a_s[(i, j)]).abs() > tol {
                    out.push(format!("A_s[{},{}]", i + 1, j + 1));
                }
            }
        }
        out
    }

    proptest::proptest! {
        /// Every printed entry of M, m_v, A_w, A_s, A_r (sign convention aside) and A_t
        /// agrees with the derivation, for the massless swingarm of the printed model.
        #[test]
        fn printed_closed_forms_agree(
            q in proptest::array::uniform5(-0.4..0.4f64),
            qd in proptest::array::uniform5(-4.0..4.0f64),
            spin in proptest::array::uniform2(-200.0..200.0f64),
        ) {
            let bike = BikeConfig::default().check().unwrap();
            let d = disagreements(&bike, Q::from(q), Q::from(qd), spin);
            proptest::prop_assert!(d.is_empty(), "{}", d.join("\n"));
        }
    }

    /// The comparison is not vacuous: a swingarm with mass (absent from the printed model)
    /// must show up in M[1,1], M[1,3], ... and the velocity terms.
    #[test]
    fn comparison_detects_a_swingarm_mass() {
        let bike = BikeConfig {
            swingarm_mass: 5.0,
            ..BikeConfig::default()
        }
        .check()
        .unwrap();
        let d = disagreements(
            &bike,
            Q::new(0.1, 0.0, 0.1, 0.05, 0.1),
            Q::new(1.0, 0.0, 1.0, 0.5, 1.0),
            [0.0; 2],
        );
        assert!(d.iter().any(|s| s.starts_with("M[1,1]")), "{d:?}");
        assert!(d.iter().any(|s| s.starts_with("m_v[")), "{d:?}");
        assert!(d.iter().any(|s| s.starts_with("A_w[2]")), "{d:?}");
        assert!(!d.iter().any(|s| s.starts_with("A_t")), "{d:?}");
    }
}
