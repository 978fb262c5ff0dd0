//! Rider A (thesis 4.2, App. D) over a chassis bump, from Rust with the `rider` crate alone.
//!
//! The chassis, level and at constant speed, is lifted by a one-cosine bump of height
//! $h = 0.10$ m lasting $T = 0.25$ s (about a 2.5 m long bump at 36 km/h):
//! $z_s(t) = -\tfrac h2 (1 - \cos(2\pi (t - t_0)/T))$ for $t_0 \le t \le t_0 + T$ ($z$ down, so
//! the chassis goes up), with the pitch following $\mu(t) = \mu_0 \sin(2\pi (t - t_0)/T)$,
//! $\mu_0 = 0.05$ rad. Rider A starts in its nominal posture, rides 0.3 s on the level chassis,
//! goes over the bump and settles for 1 s. The example prints the peak foot-peg and
//! handlebar forces (the forces of the rider on the chassis, ground axes) against rider B
//! (thesis 4.3), whose vertical force stays the weight $m_r g$.
//!
//! Run: `cargo run -p rider --example rider_a_bump`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // examples: a panic is a failed run

use std::f64::consts::PI;

use rider::{ChassisMotion, Rider, RiderA, RiderAConfig, RiderBConfig};

const H: f64 = 0.10; // bump height [m]
const T: f64 = 0.25; // bump duration [s]
const T0: f64 = 0.3; // bump start [s]
const MU0: f64 = 0.05; // pitch amplitude [rad]

/// The chassis motion at time `t` \[s\]: the bump's vertical acceleration and the pitch.
fn motion(a: &RiderA, t: f64) -> ChassisMotion {
    let w = 2.0 * PI / T;
    let (z_dd, mu, mu_dot) = if (T0..=T0 + T).contains(&t) {
        let p = w * (t - T0);
        (-0.5 * H * w * w * p.cos(), MU0 * p.sin(), MU0 * w * p.cos())
    } else {
        (0.0, 0.0, 0.0)
    };
    a.chassis_motion(0.0, z_dd, mu, mu_dot)
}

fn main() -> Result<(), rider::Error> {
    let a = RiderAConfig::default().check()?;
    let b = RiderBConfig::default().check()?;
    let weight = a.mass() * a.gravity();
    let run = a.simulate(
        |t| motion(&a, t),
        (0.0, T0 + T + 1.0),
        &a.nominal_state(),
        1e-3,
        RiderA::default_settings(),
    )?;
    println!(
        "rider A over a {H} m, {T} s bump: {} samples, status {:?}, {} steps",
        run.samples.len(),
        run.status,
        run.stats.steps
    );
    let peak = |f: &dyn Fn(&rider::RiderForces) -> f64| {
        run.samples
            .iter()
            .map(|s| f(&s.forces))
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let norm = |v: [f64; 2]| v[0].hypot(v[1]);
    let peg = peak(&|f| norm(f.peg()));
    let bar = peak(&|f| norm(f.bar()));
    let l_z = peak(&|f| f.l_z);
    let total_z = peak(&|f| f.total().1);
    let min_total_z = -peak(&|f| -f.total().1);
    println!("  weight m_r g                   {weight:8.1} N");
    println!(
        "  peak |peg force| (legs)        {peg:8.1} N  ({:.2} m_r g)",
        peg / weight
    );
    println!(
        "  peak |bar force| (arms)        {bar:8.1} N  ({:.2} m_r g)",
        bar / weight
    );
    println!("  peak L_z                       {l_z:8.1} N");
    println!("  vertical total L_z + A_z       {min_total_z:8.1} .. {total_z:.1} N");
    // rider B over the same motion: eq. 4.3.11, [0, m_r g, -m_r x_dd, 0] (x_dd = 0 here)
    let fb = (0..=1550)
        .map(|k| b.forces(&[0.0; 4], &motion(&a, k as f64 * 1e-3)).total().1)
        .fold(f64::NEG_INFINITY, f64::max);
    println!("  rider B, peak vertical total   {fb:8.1} N (the weight: no dynamics)");
    Ok(())
}
