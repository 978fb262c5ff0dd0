//! The performance targets: a 55 s lap at 1600 Hz (88,000 samples), preprocessing
//! included, in at most 50 ms on one core; the streaming mode at least 1000x real time
//! (one second of data, 1600 samples, in at most 1 ms).
//!
//! `cargo bench -p estimator --bench estimator`
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use std::hint::black_box;

use bike_planar::experiment::VirtualExperiment;
use bike_planar::forward::ForwardConfig;
use bike_planar::params::BikeConfig;
use criterion::{Criterion, criterion_group, criterion_main};
use estimator::SensorId;
use estimator::pipeline::{OnlineEstimator, RiderModel, estimate_lap};
use estimator::preprocess::{PreprocessConfig, Preprocessor, SensorData, SensorSet};
use estimator::solve::EstimatorConfig;

/// A 55 s run of the virtual experiment (thesis test 1 - rear then front braking - then
/// coasting; Table 3.2.2 bike, rider B, 1600 Hz, typical sensor noise): 88,001 samples.
fn lap() -> SensorData {
    let mut s = VirtualExperiment::thesis_test(1).unwrap();
    s.duration_s = 55.0;
    s.sensors.typical_noise = true;
    let r = s.run().unwrap();
    let mut d = SensorData::new(1600.0, r.len());
    for (k, sensor) in SensorId::ALL.into_iter().enumerate() {
        d.set(sensor, r.measured[k].clone()).unwrap();
    }
    d
}

fn benches(c: &mut Criterion) {
    let bike = BikeConfig::default().check().unwrap();
    let susp = ForwardConfig::from_bike(&bike).check().unwrap();
    let cfg = EstimatorConfig::default();
    let data = lap();
    let mut g = c.benchmark_group("lap_55s");
    g.sample_size(10);
    for set in [SensorSet::Redundant, SensorSet::Minimal] {
        let pc = PreprocessConfig {
            set,
            ..PreprocessConfig::default()
        };
        let pre = Preprocessor::new(&pc, &bike).unwrap();
        g.bench_function(format!("{set:?}/preprocess"), |b| {
            b.iter(|| black_box(pre.run(black_box(&data)).unwrap()))
        });
        let kin = pre.run(&data).unwrap();
        g.bench_function(format!("{set:?}/estimate"), |b| {
            b.iter(|| {
                black_box(
                    estimate_lap(&bike, &susp, &RiderModel::default(), &cfg, black_box(&kin))
                        .unwrap(),
                )
            })
        });
        g.bench_function(format!("{set:?}/total"), |b| {
            b.iter(|| {
                let kin = pre.run(black_box(&data)).unwrap();
                black_box(estimate_lap(&bike, &susp, &RiderModel::default(), &cfg, &kin).unwrap())
            })
        });
    }
    // the input checks of issue 15 (range, dead stretches, Hampel spike test), batch and
    // streamed, over the 13 channels of the lap
    let checks = estimator::InputChecks::default();
    g.bench_function("input_checks/batch", |b| {
        b.iter(|| {
            let mut d = data.clone();
            black_box(d.check_plausibility(&checks).unwrap())
        })
    });
    let rows: Vec<[f64; 13]> = (0..data.len())
        .map(|i| {
            let mut r = [0.0; 13];
            for s in SensorId::ALL {
                r[s as usize] = data.get(s).unwrap()[i];
            }
            r
        })
        .collect();
    g.bench_function("input_checks/stream", |b| {
        b.iter(|| {
            let mut st =
                estimator::stream::InputStream::new(SensorSet::Redundant, &checks, 1600.0).unwrap();
            let mut out = [0.0; 13];
            let mut acc = 0.0;
            for r in &rows {
                st.push(r).unwrap();
                while st.pop(&mut out) {
                    acc += out[0];
                }
            }
            st.finish().unwrap();
            black_box(acc)
        })
    });
    g.finish();
    let pre = Preprocessor::new(&PreprocessConfig::default(), &bike).unwrap();
    let raw: Vec<[f64; 13]> = (0..1600)
        .map(|i| {
            let mut r = [0.0; 13];
            for s in SensorId::ALL {
                r[s as usize] = data.get(s).unwrap()[i];
            }
            r
        })
        .collect();
    // the per-sample solve alone, over the lap's first 1600 preprocessed samples
    let kin = pre.run(&data).unwrap();
    let model = bike_planar::forward::ForwardModel::new(
        &bike,
        &susp,
        bike_planar::forward::Flat,
        bike_planar::forward::NoRider,
        bike_planar::forward::Coast,
    )
    .unwrap();
    let samples: Vec<bike_planar::dynamics::Sample> = kin.motion[..1600]
        .iter()
        .map(|m| bike_planar::dynamics::Sample {
            q: m.q,
            qd: m.qd,
            qdd: m.qdd,
            spin_acc: m.spin_acc,
            suspension: model.suspension_forces(&m.q, &m.qd),
            rider: rider::RiderForces {
                l_z: 735.75,
                a_x: -75.0 * m.qdd[0],
                ..Default::default()
            },
        })
        .collect();
    c.bench_function("solve/1600_samples", |b| {
        let mut est = estimator::solve::Estimator::new(&bike, cfg).unwrap();
        b.iter(|| {
            for s in &samples {
                let aux = est.aux_weights(s);
                black_box(est.estimate(black_box(s), aux).unwrap());
            }
        })
    });
    // the default streaming filters (Butterworth 4th order at 20 Hz, central differences,
    // latency 21.8 ms)
    c.bench_function("streaming_butterworth/1s_1600_samples", |b| {
        let mut online =
            OnlineEstimator::new(&pre, &bike, &susp, &Default::default(), &cfg).unwrap();
        b.iter(|| {
            for r in &raw {
                black_box(online.push(black_box(r)).unwrap());
            }
        })
    });
    // the batch's linear-phase FIRs run causally (latency 196 ms, output equal to the batch)
    let pre_fir = Preprocessor::new(
        &PreprocessConfig {
            streaming_filter: estimator::preprocess::StreamingFilter::LinearPhase,
            ..PreprocessConfig::default()
        },
        &bike,
    )
    .unwrap();
    c.bench_function("streaming_linear_phase/1s_1600_samples", |b| {
        let mut online =
            OnlineEstimator::new(&pre_fir, &bike, &susp, &Default::default(), &cfg).unwrap();
        b.iter(|| {
            for r in &raw {
                black_box(online.push(black_box(r)).unwrap());
            }
        })
    });
}

criterion_group!(estimator, benches);
criterion_main!(estimator);
