//! Parameter presets beyond the thesis' virtual experiment: a modern 450 cc motocross bike.
//!
//! [`mx450`] is a generic current 450 cc motocross bike (the class of the KTM 450 SX-F,
//! Honda CRF450R, Yamaha YZ450F), with each value's source in its comment: a magazine or
//! manufacturer figure where the project's stored public pages give one, otherwise a
//! typical value or an estimate, marked as such with how it was obtained. The stored pages
//! searched (magazine tests and shootouts) give masses, a shock spring rate, gearing,
//! travel and linkage facts, but no complete manufacturer spec sheet; wheelbase and steering
//! angle are the commonly printed figures of the class and are flagged "not verified here".
//!
//! | quantity | value | source |
//! | --- | --- | --- |
//! | bike mass, ready to ride (fuel) | 110 kg | Cycle News 2016-12-20 p. 161: CRF450R 245 lb full fuel (111.1 kg), 234.8 lb without (106.5 kg); topspeed.com 2016 KTM 450 SX-F: 224.6 lb plus fuel (101.9 kg + ~5 kg fuel); engineerfix.com: class 240-247 lb wet |
//! | unsprung front / rear, swingarm | 12 / 14.5 / 4.5 kg | estimate: 21 in and 19 in spoked wheels with tyres, discs, fork lowers; aluminium swingarm with linkage share |
//! | wheelbase | 1.485 m | class figure (e.g. KTM 450 SX-F spec sheets 1485 mm); not verified here |
//! | caster (rake) | 0.456 rad (26.1 deg) | class figure (steering head 63.9 deg on KTM spec sheets); not verified here |
//! | wheel radii | 0.347 / 0.340 m | tyre size codes 80/100-21 and 120/80-19 (standard MX fitment): rim/2 + width x aspect |
//! | fork stroke / rear wheel travel | 0.310 / 0.310 m | "12-plus inches of travel" (MotoUSA 2010 450 MX shootout); 310 mm the usual figure |
//! | fork spring | 2 x 4.9 N/mm = 9.8 kN/m, gas/bottoming end from 2/3 of the stroke | 0.50 kg/mm per leg, a typical stock rate (estimate); end shape thesis Fig. 5.2.6 |
//! | shock spring | 58 N/mm, no preload, bump-stop end from 2/3 of the stroke (2x the linear force at full stroke) | dirtbikes.com 2018 450 MX shootout p. 3: 2018 YZ450F 58 N/mm (56 on 2017); end shape thesis Fig. 5.2.6; without preload the settled race sag is 100 mm with the 80 kg rider and the free sag 50 mm (test), the usual race-sag target, so none is added (real shocks run a few mm: the difference is within the uncertainty of the estimated linkage and mass split) |
//! | linkage | leverage 3.0 topped out to 2.0 bottomed, shock stroke 128 mm | estimate of a rising-rate link ("softer in the first third ... bottoming resistance in the final third", MXA on the CRF450 link, 144 mm link arms) |
//! | dampers | thesis Fig. 5.2.7 quadri-linear curves | thesis (the reference dampers of its motocross optimisation) |
//! | gearing | 13/51, 520 chain | the 450 SX-F's final gearing (Dirt Bike on the 2025 450 XC-F: "the final gearing remains 13-51", same as the SX-F) |
//! | inertias | see the fields | estimates: radius of gyration times mass (chassis 0.45 m; wheels 0.85 R with the tyre mass at the tread) |
//! | centre of mass, pegs, bar, swingarm | see the fields | estimates from the class' seat/peg/bar heights and typical 575-590 mm swingarms |
//! | rider | 80 kg with gear | estimate |
//!
//! The nominal configuration of the model is the fully extended bike on level ground
//! (thesis 3.1.1); the test `mx450_is_physical` checks that the preset settles with sag
//! inside the strokes and a plausible static split.
//!
//! ```
//! use bike_planar::presets;
//! let bike = presets::mx450().check().unwrap();
//! let cfg = presets::mx450_forward(&bike).check().unwrap();
//! assert!((bike.mass() - 110.0).abs() < 1e-9);
//! # let _ = cfg;
//! ```

use core_math::linalg::Polynomial;

use crate::chain::{Chain, PITCH_520};
use crate::forward::{ForwardConfig, RearSuspension};
use crate::params::{Bike, BikeConfig};
use crate::suspension::{Linkage, QuadriLinearDamper, Spring, SpringCurve};

/// Fork stroke of the 450 preset \[m\].
pub const MX450_FORK_STROKE: f64 = 0.310;
/// Rear wheel travel of the 450 preset \[m\].
pub const MX450_WHEEL_TRAVEL: f64 = 0.310;
/// Swingarm rotation at full rear travel, wheel travel / swingarm length \[rad\].
pub const MX450_SWINGARM_TRAVEL: f64 = MX450_WHEEL_TRAVEL / 0.58;
/// Rider mass with gear of the 450 preset \[kg\] (estimate).
pub const MX450_RIDER_MASS: f64 = 80.0;
/// Peak drive power at the rear wheel of the 450 preset \[W\]: 38 kW, a KTM 450 SX-F on a
/// rear-wheel dynamometer (50.79 hp at 9320 rpm, Dirt Rider's 2019 450 MX shootout). The
/// scenarios' `drive_power` (`scenario::ManoeuvreConfig::drive_power`) for the 450's
/// chapter-5 runs with the active rider (docs/models/rider-controller.md).
pub const MX450_DRIVE_POWER: f64 = 38_000.0;
/// The active rider's tuning for the 450's chapter-5 whoops within [`MX450_DRIVE_POWER`]
/// (issue 18, session 13): ten 0.3 m whoops at the thesis' speeds (13.4 -> 10.2 -> 12.2 m/s,
/// 5.2.1.2) ridden without a flip within 38 kW, with the human limits of the base law (limb
/// forces, force box, rates, reach) unchanged. Found by NSGA-II over the law's strategy keys
/// (`cargo run --release -p suspension-design --example tune_rider_whoops -- 1.0 64 80` with
/// `ROBUST=1`: the worst of the reference design and four designs at 0.9/1.1 gains, seed 1;
/// objectives the largest |pitch| and the body's end-stop peak force), then rounded to two
/// or three digits and checked again (test
/// `the_450_rides_the_chapter5_whoops_within_its_engine`): the body 0.13 m aft of the base
/// posture (0.9 m above the 450's foot-peg) at its height, a stiffer and overdamped posture
/// servo (1.25 Hz, 1.85), the body's pitch moment at 5700 N m/rad and 800 N m s/rad, a soft,
/// damping-led pitch throttle (2400 N m/rad, 2300 N m s/rad) enabled by the front's
/// contact, a short preview (0.06 s) and envelope (2.6 m), no leg extension in the air.
/// The figures: docs/models/rider-controller.md, "The 450 within its power".
pub fn mx450_whoops_rider() -> rider::active::ActiveRiderConfig {
    rider::active::ActiveRiderConfig {
        mass: MX450_RIDER_MASS,
        com: Some([-0.31, -0.70]),
        posture_frequency: 1.25,
        posture_damping: 1.85,
        pitch_stiffness: 5700.0,
        pitch_damping: 800.0,
        throttle_stiffness: 2400.0,
        throttle_damping: 2300.0,
        preview_time: 0.06,
        envelope_length: 2.6,
        flight_extension: 0.0,
        throttle_on_rear_contact: false,
        ..rider::active::RiderTuning::Base.config()
    }
}
/// Shock spring rate \[N/m\]: 58 N/mm (2018 YZ450F, module table).
pub const MX450_SHOCK_RATE: f64 = 58_000.0;
/// Linkage $s(\alpha_r) = c_1\alpha_r + c_2\alpha_r^2$: $c_1 = l_r / 3.0$ (leverage 3.0
/// topped out) \[m/rad\].
pub const MX450_LINK_C1: f64 = 0.58 / 3.0;
/// $c_2$ so that the leverage is 2.0 at full travel \[m/rad^2\].
pub const MX450_LINK_C2: f64 = (0.58 / 2.0 - 0.58 / 3.0) / (2.0 * MX450_SWINGARM_TRAVEL);

/// The 450 cc motocross preset (module docs for the sources).
pub fn mx450() -> BikeConfig {
    BikeConfig {
        // masses: 12 + 14.5 + 4.5 + 79 = 110 kg ready to ride (module table)
        rear_wheel_mass: 14.5,
        swingarm_mass: 4.5,
        chassis_mass: 79.0,
        front_wheel_mass: 12.0,
        rider_mass: MX450_RIDER_MASS,
        // spin inertias: tyre + rim mass ~ 7.5 / 8.5 kg at 0.85 R (estimate)
        rear_wheel_inertia: 0.75,
        // swingarm: 4.5 kg, 0.58 m bar, m l^2 / 12 (estimate)
        swingarm_inertia: 0.13,
        // chassis (frame, engine, tank, bodywork): 79 kg x (0.45 m)^2 (estimate)
        chassis_inertia: 16.0,
        front_wheel_inertia: 0.65,
        wheelbase: 1.485,
        // fully extended: ~0.07 m above the sagged height of ~0.57 m (estimate)
        com_height: 0.64,
        // engine mass ahead of mid-wheelbase (estimate; the test checks the split)
        com_from_rear: 0.78,
        rear_radius: 0.340,
        front_radius: 0.347,
        swingarm_length: 0.58,
        swingarm_com: 0.25,
        // axle 0.143 m below the pivot topped out: the swingarm turns through
        // MX450_SWINGARM_TRAVEL = 0.53 rad to 17 deg above horizontal (estimate)
        swingarm_angle0: 0.25,
        caster: 0.456,
        // pegs ~0.45 m above ground topped out, just ahead of the pivot; bar ~1.12 m up,
        // 0.98 m ahead of the rear axle (estimates)
        footpeg: [-0.18, 0.19],
        handlebar: [0.20, -0.48],
        // linear fall-backs for from_bike (torsional rear: 58 N/mm x (l_r / 2.5)^2)
        fork_stiffness: 9800.0,
        fork_damping: 1460.0,
        rear_torsional_stiffness: MX450_SHOCK_RATE * (0.58 / 2.5) * (0.58 / 2.5),
        rear_torsional_damping: 6393.0 * (0.58 / 2.5) * (0.58 / 2.5),
        gravity: 9.81,
    }
}

/// The forward configuration of the 450 preset: progressive fork spring (9.8 kN/m, gas
/// end from 2/3 of the 310 mm stroke, 2x the linear force at the end), the shock (58 N/mm,
/// preload, bump-stop end) through the rising-rate linkage, the thesis' reference dampers
/// (Fig. 5.2.7), stiff top-outs (200 kN/m, estimate) and default tyres. Check it with
/// [`ForwardConfig::check`].
pub fn mx450_forward(bike: &Bike) -> ForwardConfig {
    let mut cfg = ForwardConfig::from_bike(bike);
    cfg.front_spring = Spring {
        curve: SpringCurve::Progressive {
            rate: 9800.0,
            max_force: 2.0 * 9800.0 * MX450_FORK_STROKE,
            stroke: MX450_FORK_STROKE,
            progressive_start: 2.0 * MX450_FORK_STROKE / 3.0,
            exponent: 3.0,
        },
        gain: 1.0,
        top_out_rate: 200_000.0,
    };
    cfg.front_damper = QuadriLinearDamper::thesis_front();
    let s_max = MX450_LINK_C1 * MX450_SWINGARM_TRAVEL
        + MX450_LINK_C2 * MX450_SWINGARM_TRAVEL * MX450_SWINGARM_TRAVEL;
    // the coefficients are finite constants, the only thing `Polynomial::new` rejects
    #[allow(clippy::expect_used)]
    let link = Polynomial::new(vec![0.0, MX450_LINK_C1, MX450_LINK_C2]).expect("finite constants");
    cfg.rear = RearSuspension::Linkage {
        linkage: Linkage::new(link),
        spring: Spring {
            curve: SpringCurve::Progressive {
                rate: MX450_SHOCK_RATE,
                max_force: 2.0 * MX450_SHOCK_RATE * s_max,
                stroke: s_max,
                progressive_start: 2.0 * s_max / 3.0,
                exponent: 3.0,
            },
            gain: 1.0,
            top_out_rate: 200_000.0,
        },
        damper: QuadriLinearDamper::thesis_rear(),
    };
    cfg
}

/// The 450 preset's chain: 13/51 on a 520 chain (module table), countershaft 70 mm ahead
/// of and 20 mm below the swingarm pivot (estimate of the class' layout).
pub fn mx450_chain(bike: &Bike) -> Chain {
    let p = bike.pivot();
    Chain::from_teeth([p[0] + 0.07, p[1] + 0.02], 13, 51, PITCH_520)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::forward::*;
    use crate::kinematics::{AR, Point, Q, ZF};
    use core_math::ode::{Dopri5, Grid, NoOutput, Settings, Status};

    /// The linkage gives the stated leverage (l_r / s') at both ends and a shock stroke of
    /// 120-135 mm (the class' shocks); the spring tables are the curve (at the knots).
    #[test]
    fn linkage_and_springs_are_as_documented() {
        let bike = mx450().check().unwrap();
        let cfg = mx450_forward(&bike).check().unwrap();
        let RearSuspension::Linkage {
            linkage, spring, ..
        } = &cfg.rear
        else {
            panic!("linkage rear expected")
        };
        let lr = bike.config().swingarm_length;
        assert!((lr / linkage.shock(0.0)[1] - 3.0).abs() < 1e-12);
        assert!((lr / linkage.shock(MX450_SWINGARM_TRAVEL)[1] - 2.0).abs() < 1e-12);
        let s_max = linkage.shock(MX450_SWINGARM_TRAVEL)[0];
        assert!((0.120..0.135).contains(&s_max), "{s_max}");
        // linear (58 N/mm) over the first 2/3, twice the linear force at full stroke
        assert!((spring.force(0.05) - 58_000.0 * 0.05).abs() < 1e-9);
        assert!((spring.force(s_max) - 2.0 * 58_000.0 * s_max).abs() < 1e-6);
    }

    /// The preset is physical: bike + 80 kg rider B settled on level ground (4 s, damped)
    /// carries (m + m_r) g (1e-6); the race sag is inside the travel and in the 85-125 mm
    /// band around the usual 100-105 mm target; the fork sags 15-40 % of its stroke; the
    /// rear carries 50-65 %
    /// with the rider (motocross bikes with a standing rider over the pegs); the bike alone
    /// sags less (free sag > 0, < race sag).
    #[test]
    fn mx450_is_physical() {
        let bike = mx450().check().unwrap();
        let cfg = mx450_forward(&bike).check().unwrap();
        let rider = rider::RiderBConfig {
            mass: MX450_RIDER_MASS,
            gravity: 9.81,
            com: None,
        }
        .check()
        .unwrap();
        let ode = Dopri5::new(Settings::new(1e-8, 1e-10)).unwrap();
        let z = Q::zeros();
        let wheel_travel = |q: &Q| {
            // rear axle rise relative to the chassis, along the chassis z axis
            let top = bike.point(Point::RearAxle, &Q::zeros(), &z).position[1];
            let mut q0 = *q;
            q0[0] = 0.0;
            q0[1] = 0.0;
            q0[2] = 0.0;
            top - bike.point(Point::RearAxle, &q0, &z).position[1]
        };
        let mut m = ForwardModel::new(&bike, &cfg, Flat, RiderBLoop::new(rider), Coast).unwrap();
        let y0 = m.resting_state(0.0);
        let sol = m_integrate(&ode, &mut m, &y0);
        let e = m.evaluate(sol.0, &sol.1);
        let n = e.contact.normal;
        let w = (bike.mass() + MX450_RIDER_MASS) * 9.81;
        let q = State::from_array(&sol.1).q;
        let race_sag = wheel_travel(&q);
        let fork_sag = q[ZF] / MX450_FORK_STROKE;
        let rear_share = n[1] / (n[0] + n[1]);
        let mut free = ForwardModel::new(&bike, &cfg, Flat, NoRider, Coast).unwrap();
        let yf = free.resting_state(0.0);
        let solf = m_integrate(&ode, &mut free, &yf);
        let free_sag = wheel_travel(&State::from_array(&solf.1).q);
        eprintln!(
            "mx450: N {n:?} rear share {rear_share:.3} race sag {race_sag:.4} m (alpha_r {:.3}) \
             fork sag {fork_sag:.3} free sag {free_sag:.4} m",
            q[AR]
        );
        assert!(((n[0] + n[1]) / w - 1.0).abs() < 1e-6);
        assert!((0.085..0.125).contains(&race_sag), "race sag {race_sag}");
        assert!(race_sag < MX450_WHEEL_TRAVEL);
        assert!((0.15..0.40).contains(&fork_sag), "fork sag {fork_sag}");
        assert!(
            (0.50..0.65).contains(&rear_share),
            "rear share {rear_share}"
        );
        assert!(free_sag > 0.0 && free_sag < race_sag, "free sag {free_sag}");
    }

    fn m_integrate<R: RiderInLoop>(
        ode: &Dopri5<N_STATE>,
        m: &mut ForwardModel<'_, Flat, R, Coast>,
        y0: &[f64; N_STATE],
    ) -> (f64, [f64; N_STATE]) {
        let sol = ode
            .integrate(m, (0.0, 4.0), y0, Grid::None, &mut NoOutput)
            .unwrap();
        assert_eq!(sol.status, Status::Finished);
        (sol.t, sol.y)
    }

    /// 13/51 gearing: ratio 3.923.
    #[test]
    fn chain_gearing() {
        let bike = mx450().check().unwrap();
        let ch = mx450_chain(&bike);
        ch.check().unwrap();
        assert!((ch.ratio() - 51.0 / 13.0).abs() < 1e-12);
    }
}
