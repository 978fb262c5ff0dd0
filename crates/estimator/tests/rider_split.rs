//! The braking split of thesis tests 1-2 and what it depends on: the rider model and the
//! driving weight $w_d$.
//!
//! The thesis tests run with the thesis' passive point rider in the loop
//! (`bike_planar::experiment::thesis_passive_rider`, rider A coupled). Both braking forces act
//! at ground level, so the chassis equations hardly tell $B_f$ from $B_r$ (singular value
//! 0.32 of $A_t$ along the split); the split rests on the fork and swingarm equations, where an
//! error $\delta N$ of a normal force moves the braking force of that wheel by about
//! $\delta N \cot\epsilon$. A pitch-moment error of the rider model moves load between the
//! wheels and so the split. The estimator's default rider B (eq. 4.3.11) puts the rider's
//! horizontal force at the handlebar; the experiment's passive rider sits 0.74 m over the peg
//! and, braking, moves forward on the chassis by 2.5-3 cm (measured below)
//! (`docs/validation/estimator.md`, "The braking split and the rider").
//!
//! Printed (run with `--nocapture`): the single-wheel braking forces in their steady phases
//! and the normal forces, RMS error / RMS raw truth, redundant set, no noise, for
//! - rider B as the thesis gives it, rider B through the experiment rider's nominal centre of
//!   mass (`RiderBConfig::com` = the point rider's position, what a user could measure with
//!   the rider standing on the bike), and rider A of the experiment's rider parameters (the
//!   issue's "rider A on request");
//! - the contact models `z3` and `ground-line`;
//! - the driving-weight width $\ddot x_{s,sat}$ = 0.15 m/s^2 (the default) and 0.02 m/s^2
//!   (a sharp switch: at -2 m/s^2 $w_d$ = 2.5e-5 instead of 1.4e-3, so the rows $B_c w_d$ on
//!   $B_f$, $B_r$ drop from ~0.14 to ~0.0025);
//!
//! then the sensitivity of the split to the centre of mass of rider B, and the matched
//! configuration with the typical sensor noise.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use crate::common;
use bike_planar::experiment::{ExperimentResult, VirtualExperiment, thesis_passive_rider};
use bike_planar::forward::ForwardConfig;
use bike_planar::params::{Bike, BikeConfig};
use estimator::SensorId;
use estimator::pipeline::{LapEstimate, RiderModel, estimate_lap};
use estimator::preprocess::{Kinematics, Preprocessor, SensorData, SensorSet};
use estimator::solve::{ContactModel, EstimatorConfig};
use rider::RiderBConfig;

const FS: f64 = 1600.0;

/// Per test: (force index, steady phase start, end) of the single wheels.
fn phases(test: u8) -> Vec<(usize, f64, f64)> {
    if test == 1 {
        vec![(3, 1.3, 2.0), (2, 3.3, 4.0)]
    } else {
        vec![(2, 1.3, 2.0), (3, 1.3, 2.0)]
    }
}

struct Run {
    test: u8,
    r: ExperimentResult,
    kin: Kinematics,
}

fn run(bike: &Bike, test: u8, noise: bool) -> Run {
    let mut s = VirtualExperiment::thesis_test(test).unwrap();
    s.duration_s = if test == 1 { 5.0 } else { 3.0 };
    s.sensors.seed = 7;
    s.sensors.typical_noise = noise;
    let r = s.run().unwrap();
    let n = r.len();
    let pc = common::manoeuvre_preprocess(&r, SensorSet::Redundant, noise);
    let mut d = SensorData::new(FS, n);
    for (k, s) in SensorId::ALL.into_iter().enumerate() {
        d.set(s, r.measured[k].clone()).unwrap();
    }
    let kin = Preprocessor::for_rate(&pc, FS, bike)
        .unwrap()
        .run(&d)
        .unwrap();
    Run { test, r, kin }
}

/// RMS error / RMS raw truth of force `k` over the samples `a..b`.
fn err(run: &Run, est: &LapEstimate, k: usize, a: usize, b: usize) -> f64 {
    let e: Vec<f64> = (a..b)
        .map(|i| est.estimates[i].forces[k] - run.r.truth[i].f_t[k])
        .collect();
    let t: Vec<f64> = (a..b).map(|i| run.r.truth[i].f_t[k]).collect();
    common::rms(&e) / common::rms(&t)
}

/// The errors of one run: the single-wheel braking forces of `phases`, then N_f, N_r over
/// the test without 0.25 s at each end.
fn errors(bike: &Bike, run: &Run, rider: &RiderModel, cfg: &EstimatorConfig) -> Vec<f64> {
    let susp = ForwardConfig::from_bike(bike).check().unwrap();
    let est = estimate_lap(bike, &susp, rider, cfg, &run.kin).unwrap();
    let mut out: Vec<f64> = phases(run.test)
        .into_iter()
        .map(|(k, t0, t1)| err(run, &est, k, (t0 * FS) as usize, (t1 * FS) as usize))
        .collect();
    let (n, edge) = (run.r.len(), (0.25 * FS) as usize);
    out.extend([0, 1].map(|k| err(run, &est, k, edge, n - edge)));
    out
}

/// Mean position of the experiment rider's centre of mass in the chassis frame, from the
/// chassis centre of mass \[m\], over `a..b` seconds (rider A's state is the offset in ground
/// axes: rotated back by the pitch, crate docs of `rider`, "Frames").
fn com_in_chassis(run: &Run, a: f64, b: f64) -> [f64; 2] {
    let (i0, i1) = ((a * FS) as usize, (b * FS) as usize);
    let mut sum = [0.0; 2];
    for t in &run.r.truth[i0..i1] {
        let g = t
            .rider_state
            .expect("the thesis tests carry a coupled rider");
        let (s, c) = t.q[2].sin_cos();
        sum[0] += g[0] * c - g[1] * s;
        sum[1] += g[0] * s + g[1] * c;
    }
    sum.map(|s| s / (i1 - i0) as f64)
}

fn rider_b_with(g: [f64; 2]) -> RiderModel {
    RiderModel::B(RiderBConfig {
        com: Some(g),
        ..RiderBConfig::default()
    })
}

fn cfg_of(contact: ContactModel, x_s_sat: f64) -> EstimatorConfig {
    let mut c = EstimatorConfig {
        contact,
        ..EstimatorConfig::default()
    };
    c.thresholds.x_s_sat = x_s_sat;
    c
}

fn pct(v: &[f64]) -> String {
    v.iter()
        .map(|e| format!("{:.1} %", 100.0 * e))
        .collect::<Vec<_>>()
        .join(" | ")
}

/// Asserted:
/// - the targets with the estimator given the experiment's rider model (rider A of
///   its parameters), the `ground-line` contact and the sharp driving switch: all four
///   single-wheel braking forces within 10 %, normal forces within 5 %;
/// - with the default switch, the same within 10 % except test 1's rear phase within 15 %
///   (the rows $B_c w_d \approx 0.14$ alone leave 11.6 % there with exact inputs: error
///   budget, column (b));
/// - the experiment's rider sits where the thesis puts it (over the peg, 0.74 m above it)
///   within 5 mm when coasting, and moves forward on the chassis by more than 2 cm in every
///   braking phase (a moment of more than 0.02 m x 736 N = 15 N m that neither eq. 4.3.11
///   nor a fixed centre of mass has).
#[test]
fn braking_split_against_the_rider_model_and_the_driving_switch() {
    let bike = BikeConfig::default().check().unwrap();
    let runs: Vec<Run> = [1u8, 2].into_iter().map(|t| run(&bike, t, false)).collect();
    let mut failures = Vec::new();

    // where the experiment's rider is: coasting and braking
    let nominal = thesis_passive_rider().com;
    let rest = com_in_chassis(&runs[0], 0.2, 0.9);
    println!("| experiment rider's centre of mass, chassis frame [m] | x | z |");
    println!("| --- | --- | --- |");
    println!(
        "| nominal (thesis 3.2 point rider) | {:.3} | {:.3} |",
        nominal[0], nominal[1]
    );
    println!("| coasting, 0.2-0.9 s | {:.3} | {:.3} |", rest[0], rest[1]);
    if (rest[0] - nominal[0]).hypot(rest[1] - nominal[1]) > 0.005 {
        failures.push(format!("coasting rider at {rest:?}, not at {nominal:?}"));
    }
    for (run, (name, a, b)) in [
        (&runs[0], ("test 1 rear braking, 1.3-2 s", 1.3, 2.0)),
        (&runs[0], ("test 1 front braking, 3.3-4 s", 3.3, 4.0)),
        (&runs[1], ("test 2 dual braking, 1.3-2 s", 1.3, 2.0)),
    ] {
        let g = com_in_chassis(run, a, b);
        println!("| {name} | {:.3} | {:.3} |", g[0], g[1]);
        if g[0] - rest[0] < 0.02 {
            failures.push(format!(
                "{name}: rider moved {:.3} m forward",
                g[0] - rest[0]
            ));
        }
    }

    println!();
    println!(
        "| contact | x_s_sat | rider | test 1 B_r 1.3-2 s | test 1 B_f 3.3-4 s | test 1 N_f | \
         test 1 N_r | test 2 B_f 1.3-2 s | test 2 B_r 1.3-2 s | test 2 N_f | test 2 N_r |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    let riders = [
        ("B (eq. 4.3.11)", RiderModel::default()),
        (
            "B through the nominal centre of mass",
            rider_b_with(nominal),
        ),
        (
            "A (the experiment's)",
            RiderModel::A(thesis_passive_rider()),
        ),
    ];
    for contact in [ContactModel::Z3, ContactModel::GroundLine] {
        for x_s_sat in [0.15, 0.02] {
            for (name, rider) in &riders {
                let cfg = cfg_of(contact, x_s_sat);
                let e: Vec<f64> = runs
                    .iter()
                    .flat_map(|r| errors(&bike, r, rider, &cfg))
                    .collect();
                println!("| {contact:?} | {x_s_sat} | {name} | {} |", pct(&e));
                if name.starts_with('A') && contact == ContactModel::GroundLine {
                    for (i, v) in e.iter().enumerate() {
                        let normal = matches!(i, 2 | 3 | 6 | 7);
                        let bound = match (normal, x_s_sat == 0.15 && i == 0) {
                            (true, _) => 0.05,
                            (false, true) => 0.15,
                            (false, false) => 0.10,
                        };
                        if *v > bound {
                            failures.push(format!(
                                "A, ground-line, {x_s_sat}: column {i} {v:.3} > {bound}"
                            ));
                        }
                    }
                }
            }
        }
    }

    // the split against rider B's centre of mass, fore and aft on the chassis
    println!();
    println!("| rider B com x [m] | z3, 0.15: test 1 B_r, B_f, test 2 B_f, B_r |");
    println!("| --- | --- |");
    for dx in [0.0, 0.01, 0.02, 0.03, 0.04] {
        let cfg = cfg_of(ContactModel::Z3, 0.15);
        let g = [nominal[0] + dx, nominal[1]];
        let rider = rider_b_with(g);
        let e: Vec<f64> = runs
            .iter()
            .flat_map(|r| errors(&bike, r, &rider, &cfg)[..2].to_vec())
            .collect();
        println!("| {:.2} | {} |", g[0], pct(&e));
    }

    // the matched configuration with the typical noise (reported, not asserted)
    let noisy: Vec<Run> = [1u8, 2].into_iter().map(|t| run(&bike, t, true)).collect();
    let cfg = cfg_of(ContactModel::GroundLine, 0.02);
    let e: Vec<f64> = noisy
        .iter()
        .flat_map(|r| errors(&bike, r, &RiderModel::A(thesis_passive_rider()), &cfg))
        .collect();
    println!();
    println!(
        "typical noise, rider A, ground-line, x_s_sat 0.02: {}",
        pct(&e)
    );
    assert!(failures.is_empty(), "{failures:#?}");
}
