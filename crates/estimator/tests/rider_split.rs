//! The braking split of thesis tests 1-2 with the estimator's rider model matched to the
//! experiment's rider. The thesis tests run with the thesis' passive point rider in the
//! loop (`bike_planar::experiment::thesis_passive_rider`, rider A coupled); the estimator's
//! default rider B puts the rider's load on peg and bar differently, a pitch moment that
//! moves 10-26 % of a single wheel's braking force between the wheels
//! (`docs/validation/estimator.md`, error budget, column (c)). With rider A of the same
//! parameters (the "rider A on request") that error goes, and what remains is the
//! pull of the eq. 3.3.6 weights (column (b)) and the preprocessing. Redundant set, no
//! noise, errors against the raw truth (RMS error / RMS truth) in the steady phases;
//! normal forces over the test without 0.25 s at each end. Prints the table (run with
//! `--nocapture`).

use bike_planar::experiment::{Scenario, thesis_passive_rider};
use bike_planar::forward::ForwardConfig;
use bike_planar::params::BikeConfig;
use estimator::pipeline::{RiderModel, estimate_lap};
use estimator::preprocess::{PreprocessConfig, Preprocessor, Sensor, SensorData};
use estimator::solve::{ContactModel, EstimatorConfig};

const FS: f64 = 1600.0;

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

/// Per test: (force index, steady phase start, end) of the single wheels.
fn phases(test: u8) -> Vec<(usize, f64, f64)> {
    if test == 1 {
        vec![(3, 1.3, 2.0), (2, 3.3, 4.0)]
    } else {
        vec![(2, 1.3, 2.0), (3, 1.3, 2.0)]
    }
}

/// With rider A matched to the experiment's rider and the `ground-line` contact: the
/// normal forces within the 5 %, three of the four single-wheel braking forces
/// within the 10 %, and the rear phase of test 1 - where the weights of eq. 3.3.6
/// alone, with exact kinematics, leave 12.3 % (error budget, column (b)) - within 15 %.
/// Rider B is printed beside it for comparison (18.8 / 3.7 / 11.1 / 18.0 % with `z3`).
#[test]
fn rider_a_removes_the_rider_model_error_of_the_braking_split() {
    let bike = BikeConfig::default().check().unwrap();
    let susp = ForwardConfig::from_bike(&bike).check().unwrap();
    println!("| test | contact | rider | single-wheel braking (steady phase) | N_f | N_r |");
    println!("| --- | --- | --- | --- | --- | --- |");
    let mut failures = Vec::new();
    for test in [1u8, 2] {
        let mut s = Scenario::thesis_test(test).unwrap();
        s.duration_s = if test == 1 { 5.0 } else { 3.0 };
        s.sensors.seed = 7;
        let r = s.run().unwrap();
        let n = r.len();
        let pc = PreprocessConfig {
            mean_correction: true,
            zero_mean_forward_acceleration: false,
            static_compression: [
                r.truth.iter().map(|t| t.q[3]).sum::<f64>() / n as f64,
                r.truth.iter().map(|t| t.q[4]).sum::<f64>() / n as f64,
            ],
            ..PreprocessConfig::default()
        };
        let mut d = SensorData::new(FS, n);
        for (k, s) in Sensor::ALL.into_iter().enumerate() {
            d.set(s, r.measured[k].clone()).unwrap();
        }
        let kin = Preprocessor::for_rate(&pc, FS, &bike)
            .unwrap()
            .run(&d)
            .unwrap();
        let raw: Vec<[f64; 5]> = r.truth.iter().map(|t| t.f_t).collect();
        let err = |est: &estimator::pipeline::LapEstimate, k: usize, a: usize, b: usize| {
            let e: Vec<f64> = (a..b)
                .map(|i| est.estimates[i].forces[k] - raw[i][k])
                .collect();
            let t: Vec<f64> = (a..b).map(|i| raw[i][k]).collect();
            rms(&e) / rms(&t)
        };
        for contact in [ContactModel::Z3, ContactModel::GroundLine] {
            for (name, rider) in [
                ("B", RiderModel::default()),
                ("A", RiderModel::A(thesis_passive_rider())),
            ] {
                let cfg = EstimatorConfig {
                    contact,
                    ..EstimatorConfig::default()
                };
                let est = estimate_lap(&bike, &susp, &rider, &cfg, &kin).unwrap();
                let mut cells = Vec::new();
                for (k, t0, t1) in phases(test) {
                    let e = err(&est, k, (t0 * FS) as usize, (t1 * FS) as usize);
                    cells.push(format!("{} {:.1} %", ["", "", "B_f", "B_r"][k], 100.0 * e));
                    let bound = if test == 1 && k == 3 { 0.15 } else { 0.10 };
                    if name == "A" && contact == ContactModel::GroundLine && e > bound {
                        failures.push(format!("test {test} force {k}: {e:.3} > {bound}"));
                    }
                }
                let edge = (0.25 * FS) as usize;
                let normal = [0, 1].map(|k| err(&est, k, edge, n - edge));
                for (k, e) in normal.iter().enumerate() {
                    if name == "A" && contact == ContactModel::GroundLine && *e > 0.05 {
                        failures.push(format!("test {test} normal {k}: {e:.3} > 0.05"));
                    }
                }
                println!(
                    "| {test} | {contact:?} | {name} | {} | {:.1} % | {:.1} % |",
                    cells.join(", "),
                    100.0 * normal[0],
                    100.0 * normal[1]
                );
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
