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
//! run; `ONLY_ACTIVE=1`: the active rider only).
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
            let sc = Manoeuvre::new(&bike, suspension.clone(), &cfg).unwrap();
            let t = std::time::Instant::now();
            let ride = sc.ride(&REFERENCE_DESIGN).unwrap();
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
                }
                Ride::Infeasible { why, ride } => {
                    println!("{a} m, {name}: {why} ({dt:.2?})");
                    if std::env::var("WHOOPS_DUMP").is_ok() && rider == RiderChoice::Active {
                        dump(&ride, sc.window().0, 1.0 / cfg.sample_rate);
                    }
                }
            }
        }
    }
}

/// Dumps a ride every 10 ms (debugging aid: `WHOOPS_DUMP=0.3 cargo run --example ...`).
#[allow(dead_code)]
pub fn dump(ride: &bike_planar::scenario::RideTrace, t0: f64, dt: f64) {
    for i in (0..ride.pitch.len()).step_by(5) {
        let r = ride.rider[i];
        println!(
            "t {:.3} mu {:+.3} ref {:+.3} c {:?} x {:.2?} stroke {:+.2?} F {:+.0?} post {:+.3?} \
             stop {:+.0?} ctl {:.0?}",
            t0 + i as f64 * dt,
            ride.pitch[i],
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
