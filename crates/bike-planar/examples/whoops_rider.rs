//! Whoops ridden by rider B (with and without the thesis' aids) and by the active rider
//! (issue 18): ten whoops of 3.6 m at 13.4 -> 10.2 -> 12.2 m/s, amplitudes 0.1, 0.2 and
//! 0.3 m, the Table 3.2.2 bike with the reference suspension; per run the outcome and the
//! ride figures of `scenario::RideSummary`. The active rider rides twice: with the base
//! tuning (`rider::active::RiderTuning::Base`, the defaults) and with the whoops tuning
//! (`RiderTuning::Whoops`, the thesis' rear-wheel throttle). `BIKE=mx450`: the 450 cc
//! preset (`presets::mx450`, `SuspensionSet::mx450`, 80 kg rider) instead.
//!
//! Run: `cargo run -p bike-planar --example whoops_rider [amplitude...]`;
//! `RIDER='{"tuning": "whoops", "envelope_length": 1.8}'` replaces the active rider's table (one active
//! run; `ONLY_ACTIVE=1`: the active rider only). Per flight longer than 0.1 s (also of a run
//! that stops) the angular momentum of bike and rider at take-off and what the rear wheel
//! took in the air against the engine's bound (`scenario::wheel_momentum_bound`, the
//! scenario's `drive_power` or 38 kW; `SCENARIO='{"drive_power": 38000}'`); `WHOOPS_DUMP=1`:
//! the active ride every 10 ms.
#![allow(clippy::unwrap_used, clippy::expect_used)] // an example: a panic is a failed run

use bike_planar::params::BikeConfig;
use bike_planar::scenario::{
    Manoeuvre, ManoeuvreConfig, ManoeuvreKind, REFERENCE_DESIGN, Ride, RiderChoice, SuspensionSet,
};
use rider::active::RiderTuning;

fn main() {
    // BIKE=mx450: the 450 cc preset with its chapter-5 suspension and 80 kg rider
    let mx450 = std::env::var("BIKE").is_ok_and(|b| b == "mx450");
    let (bike, rider_mass) = if mx450 {
        (
            bike_planar::presets::mx450().check().expect("preset"),
            bike_planar::presets::MX450_RIDER_MASS,
        )
    } else {
        (BikeConfig::default().check().expect("preset"), 75.0)
    };
    let suspension = if mx450 {
        SuspensionSet::mx450()
    } else {
        SuspensionSet::reference(&bike)
    };
    let _ = BOUND.set((
        suspension.clone(),
        bike.config().swingarm_length,
        bike.mass(),
        bike.config().rear_wheel_inertia,
    ));
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let amplitudes = if args.is_empty() {
        vec![0.1, 0.2, 0.3]
    } else {
        args
    };
    for a in amplitudes {
        let only_active = std::env::var("ONLY_ACTIVE").is_ok();
        for (name, rider, aids, tuning) in [
            ("rider B, aids", RiderChoice::B, true, RiderTuning::Base),
            ("rider B, no aids", RiderChoice::B, false, RiderTuning::Base),
            (
                "active rider",
                RiderChoice::Active,
                false,
                RiderTuning::Base,
            ),
            (
                "active rider, whoops tuning",
                RiderChoice::Active,
                false,
                RiderTuning::Whoops,
            ),
        ] {
            if only_active && rider != RiderChoice::Active {
                continue;
            }
            // RIDER replaces the active rider's table: one active run
            if std::env::var("RIDER").is_ok() && tuning != RiderTuning::Base {
                continue;
            }
            let cfg = ManoeuvreConfig {
                whoops_amplitude: a,
                rider,
                pitch_aid: aids,
                vertical_aid: Some(aids && a >= 0.3),
                rider_mass,
                // RIDER='{"pitch_stiffness": 1000}' overrides the active rider's table
                active_rider: Some(match std::env::var("RIDER") {
                    Ok(j) => serde_json::from_str(&j).expect("RIDER: an active_rider JSON"),
                    Err(_) => tuning.config(),
                }),
                ..ManoeuvreConfig::new(ManoeuvreKind::Whoops)
            };
            // SCENARIO='{"whoops_speeds": [6.7, 5.1, 6.1]}' overrides scenario keys
            let cfg = match std::env::var("SCENARIO") {
                Ok(j) => {
                    let mut v = serde_json::to_value(&cfg).unwrap();
                    let over: serde_json::Value =
                        serde_json::from_str(&j).expect("SCENARIO: a scenario JSON");
                    for (k, x) in over.as_object().expect("SCENARIO: an object") {
                        v[k] = x.clone();
                    }
                    serde_json::from_value(v).expect("SCENARIO: scenario keys")
                }
                Err(_) => cfg,
            };
            // DESIGN='[1,1,0.8,...]': the design gains (default the reference)
            let design: [f64; 10] = std::env::var("DESIGN")
                .map(|j| serde_json::from_str(&j).expect("DESIGN: ten gains"))
                .unwrap_or(REFERENCE_DESIGN);
            let sc = Manoeuvre::new(&bike, suspension.clone(), &cfg).unwrap();
            let t = std::time::Instant::now();
            let ride = sc.ride(&design).unwrap();
            let dt = t.elapsed();
            match ride {
                Ride::Completed { trace, ride } => {
                    let s = sc.summarise(&trace, &ride);
                    println!(
                        "{a} m, {name}: completed in {dt:.2?}\n  contact f/r/any/both {:.3?}\n  \
                         crest side f/r/all {:.3?}\n  phase histogram {:?}\n  susp. velocity \
                         {:.2?} m/s\n  peak |L| |A| min Lz {:.0?} N, rate {:.0} N/s, posture \
                         {:.3?} m\n  muscle |L| |A| {:.0?} N, end stop peak {:.0} N, {:.3} of the time\n  \
                         pitch range {:.3?} rad",
                        s.contact_fraction,
                        s.crest_fraction.unwrap_or_default(),
                        s.phase_histogram.unwrap_or_default(),
                        s.suspension_velocity,
                        s.peak_rider_force,
                        s.peak_force_rate,
                        s.posture_range,
                        s.peak_muscle_force,
                        s.end_stop[0],
                        s.end_stop[1],
                        s.pitch_range
                    );
                    flights(&sc, &trace, &ride, &cfg, bike.mass());
                    if std::env::var("WHOOPS_DUMP").is_ok() && rider == RiderChoice::Active {
                        dump(&ride, sc.window().0, 1.0 / cfg.sample_rate);
                    }
                }
                Ride::Infeasible { why, ride } => {
                    println!("{a} m, {name}: {why} ({dt:.2?})");
                    if rider == RiderChoice::Active {
                        // the flights up to the stop (the sample times of the window)
                        let (t0, step) = (sc.window().0, 1.0 / cfg.sample_rate);
                        let trace = bike_planar::scenario::Trace {
                            t: (0..ride.pitch.len())
                                .map(|i| t0 + i as f64 * step)
                                .collect(),
                            ..Default::default()
                        };
                        flights(&sc, &trace, &ride, &cfg, bike.mass());
                    }
                    if std::env::var("WHOOPS_DUMP").is_ok() && rider == RiderChoice::Active {
                        dump(&ride, sc.window().0, 1.0 / cfg.sample_rate);
                    }
                }
            }
        }
    }
}

/// The suspension, swingarm length and bike mass of the bound's print.
static BOUND: std::sync::OnceLock<(SuspensionSet, f64, f64, f64)> = std::sync::OnceLock::new();

/// The flights of a ride against the bounds (issue 18: why the wheels are off the ground):
/// per flight the take-off time and phase (0 trough, 0.5 crest), the centre of mass'
/// climb rate, the flight and its ballistic time; the bounds `crest_to_crest_climb_rate`
/// at the window's extreme speeds and `rider_flight_drop`. `FLIGHTS=1`: every flight.
fn flights(
    sc: &Manoeuvre,
    trace: &bike_planar::scenario::Trace,
    ride: &bike_planar::scenario::RideTrace,
    cfg: &ManoeuvreConfig,
    bike_mass: f64,
) {
    use bike_planar::scenario::{crest_follow_phase, crest_to_crest_climb_rate, rider_flight_drop};
    let f = sc.flights(trace, ride);
    let window = trace.t.last().copied().unwrap_or(0.0) - trace.t.first().copied().unwrap_or(0.0);
    let air: f64 = f.iter().map(|x| x.duration).sum();
    let long: Vec<_> = f.iter().filter(|x| x.wavelengths > 1.0).collect();
    let air_long: f64 = long.iter().map(|x| x.duration).sum();
    let v = cfg
        .whoops_speeds
        .unwrap_or(bike_planar::scenario::WHOOPS_SPEEDS);
    let (vmax, vmin) = (v[0].max(v[2]).max(v[1]), v[0].min(v[1]).min(v[2]));
    let g = 9.81;
    let reach = cfg.active_rider.map(|r| r.reach[1]).unwrap_or(0.2);
    let mut climbs: Vec<f64> = long.iter().map(|x| x.climb_rate).collect();
    climbs.sort_by(f64::total_cmp);
    println!(
        "  flights {}: {:.3} of the window in the air, {:.3} in {} flights longer than a \
         wavelength (climb rate at take-off, median {:.2} m/s, range {:.2?})\n  bound: climb \
         <= g lambda / 2v = {:.2} .. {:.2} m/s to touch the next crest; rider's drop in a \
         flight <= {:.3} m",
        f.len(),
        air / window,
        air_long / window,
        long.len(),
        climbs.get(climbs.len() / 2).copied().unwrap_or(f64::NAN),
        [
            climbs.first().copied().unwrap_or(f64::NAN),
            climbs.last().copied().unwrap_or(f64::NAN)
        ],
        crest_to_crest_climb_rate(vmax, cfg.whoops_wavelength, g),
        crest_to_crest_climb_rate(vmin, cfg.whoops_wavelength, g),
        rider_flight_drop(reach, cfg.rider_mass, bike_mass),
    );
    // the skimming regime: the window after the first flight longer than a wavelength
    if let Some(x) = long.first() {
        let end = x.takeoff + x.duration;
        let (mut n, mut any, mut fr) = (0usize, 0usize, [0usize; 2]);
        for (t, c) in trace.t.iter().zip(&ride.contact) {
            if *t >= end {
                n += 1;
                any += (c[0] || c[1]) as usize;
                fr[0] += c[0] as usize;
                fr[1] += c[1] as usize;
            }
        }
        let nf = n.max(1) as f64;
        println!(
            "  after the first long flight (from {end:.3} s, {:.2} of the window): contact \
             any {:.3}, front {:.3}, rear {:.3}",
            n as f64 * (trace.t[1] - trace.t[0]) / window,
            any as f64 / nf,
            fr[0] as f64 / nf,
            fr[1] as f64 / nf
        );
    }
    // the best case of following the falling side past a crest (scenario::crest_follow_phase)
    if let Some(b) = BOUND.get() {
        let (sus, l_r, m_b, _) = b;
        let push = 1500.0 / m_b;
        let mut line = String::new();
        for speed in [vmax, vmin] {
            let f = crest_follow_phase(
                speed,
                cfg.whoops_amplitude,
                cfg.whoops_wavelength,
                &sus.front_spring,
                &sus.front_damper,
                sus.front_stroke,
                1.0,
                1.0,
                g,
                push,
            );
            let r = crest_follow_phase(
                speed,
                cfg.whoops_amplitude,
                cfg.whoops_wavelength,
                &sus.rear_spring,
                &sus.rear_damper,
                sus.rear_stroke,
                sus.linkage_ratio / l_r,
                1.0,
                g,
                push,
            );
            line += &format!(" {speed} m/s: front {f:.3}, rear {r:.3};");
        }
        println!("  best case, a wheel leaves the falling side at phase{line}");
    }
    // the wheel in the air (session 12): per flight longer than 0.1 s the angular momentum
    // of bike and rider about their centre of mass (constant in the air), the rear wheel's
    // spin-up and the momentum the drive gave the chassis (the time integral of the drive
    // torque less the rear brake's) against the engine's bound
    // (scenario::wheel_momentum_bound; the scenario's drive_power, else 38 kW for reference)
    let i_w = BOUND.get().map(|b| b.3).unwrap_or(0.7);
    let power = cfg.drive_power.unwrap_or(38_000.0);
    for x in f.iter().filter(|x| x.duration > 0.1) {
        let i0 = trace.t.partition_point(|&t| t < x.takeoff);
        let i1 = trace
            .t
            .partition_point(|&t| t < x.takeoff + x.duration)
            .min(ride.spin.len() - 1);
        let (w0, w1) = (ride.spin[i0][1], ride.spin[i1][1]);
        // what the drive gave the chassis: the integral of the drive less the rear brake
        let step = trace.t.get(1).map_or(0.002, |t1| t1 - trace.t[0]);
        let torque = |k: usize| ride.controls[k][0] - ride.controls[k][2];
        let took: f64 = (i0..i1)
            .map(|k| 0.5 * step * (torque(k) + torque(k + 1)))
            .sum();
        let (h, int) =
            bike_planar::scenario::wheel_momentum_bound(power, 1500.0, i_w, w0, x.duration);
        let peak = ride.pitch[i0..=i1]
            .iter()
            .fold(0.0f64, |m, &p| if p.abs() > m.abs() { p } else { m });
        println!(
            "  flight at {:.3} s, {:.3} s: L {:+.1} N m s, pitch {:+.3} rad at {:+.2} -> {:+.2} \
             rad/s, extreme {:+.3}; body fore-aft {:+.3} -> {:+.3} m; rear spin {:.0} -> {:.0} \
             rad/s, the drive gave {:+.1} N m s; bound at {:.0} kW: {:.1} N m s, {:.1} N m s^2",
            x.takeoff,
            x.duration,
            ride.angular_momentum[i0],
            ride.pitch[i0],
            ride.pitch_rate[i0],
            ride.pitch_rate[i1],
            peak,
            ride.rider[i0].posture[0],
            ride.rider[i1].posture[0],
            w0,
            w1,
            took,
            power / 1000.0,
            h,
            int
        );
    }
    if std::env::var("FLIGHTS").is_ok() {
        for x in &f {
            println!(
                "    t {:.3} phase {:.2} wheel {} climb {:+.2} m/s flight {:.3} s (ballistic \
                 {:.3}) {:.2} wavelengths",
                x.takeoff,
                x.takeoff_phase,
                ["front", "rear"][x.last_wheel],
                x.climb_rate,
                x.duration,
                x.ballistic_time,
                x.wavelengths
            );
        }
    }
}

/// Dumps a ride every 10 ms (debugging aid: `WHOOPS_DUMP=0.3 cargo run --example ...`).
#[allow(dead_code)]
pub fn dump(ride: &bike_planar::scenario::RideTrace, t0: f64, dt: f64) {
    for i in (0..ride.pitch.len()).step_by(5) {
        let r = ride.rider[i];
        println!(
            "t {:.3} mu {:+.3} mud {:+.2} L {:+.1} spin {:.0?} ref {:+.3} c {:?} x {:.2?} \
             stroke {:+.2?} F {:+.0?} post {:+.3?} stop {:+.0?} ctl {:.0?}",
            t0 + i as f64 * dt,
            ride.pitch[i],
            ride.pitch_rate[i],
            ride.angular_momentum[i],
            ride.spin[i],
            r.pitch_reference,
            ride.contact[i],
            ride.axle_x[i],
            ride.stroke_used[i],
            r.force,
            r.posture,
            r.stop,
            ride.controls[i]
        );
    }
}
