//! End to end: the virtual experiments of `bike_planar::experiment` (thesis 3.2, tests 1-4:
//! Table 3.2.2 bike, rider B in the loop, level ground, 10 m/s), their virtual sensors of
//! both sets without and with the typical sensor noise of `bike_planar::sensors`, the
//! preprocessing of thesis 3.3.1 and the estimator, against the truth $f_t$ resolved on the
//! chassis axes, with both contact models of `estimator::contact` (`z3`, the thesis' and
//! the default; `ground-line`). Prints the truth table and the split's error budget of
//! `docs/validation/estimator.md` (run with `--nocapture --test-threads=1`).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check
#![allow(clippy::needless_range_loop)]

use bike_planar::experiment::{ExperimentResult, RunStatus, VirtualExperiment};
use bike_planar::forward::ForwardConfig;
use bike_planar::params::BikeConfig;
use estimator::SensorId;
use estimator::pipeline::{RiderModel, estimate_lap};
use estimator::preprocess::{
    PreprocessConfig, Preprocessor, SensorData, SensorSet, StreamingFilter,
};
use estimator::solve::{ContactModel, EstimatorConfig};

#[path = "support/sensor_runs.rs"]
mod sensor_runs;
use sensor_runs::*;

/// Bound on a single wheel's braking force in a steady phase, asserted for the default
/// contact model (`z3`). The total tangential force is held to the 10 %; its split
/// between the wheels is poorly determined - both braking forces act at ground level, so
/// only the fork and swingarm equations tell them apart (the split direction has the
/// singular value 0.32 in $A_t$, against 1.1-2.1 for the others) - and
/// `braking_split_error_budget` shows what moves it: with exact inputs `z3`'s contact
/// lever (3-9 %), the eq. 3.3.6 weights' leftover rows on $B_f$, $B_r$ (up to 15 %), and
/// rider B against the passive rider of the experiment (up to 26 %), partly cancelling.
/// Thesis Fig. 3.2.3 reports the same weakness ("the braking distribution is estimated
/// inconsistently"). Measured here with `z3` up to 18.8 %: bound 20 %. With `ground-line`
/// (exact with exact inputs) two rows exceed it (20.7 % and 23.1 %): reported, not
/// asserted - that model is not the default (`docs/validation/estimator.md`).
const SPLIT_BOUND: f64 = 0.20;

/// The truth table: thesis tests 1-4, redundant and minimal sets, without and with noise,
/// both contact models side by side. Asserted for both models: the targets on the
/// noise-free redundant set (normal forces within 5 % RMS error over the test, the total
/// braking or driving force within 10 % in its steady phase; the single wheels within
/// [`SPLIT_BOUND`] for `z3`, see there), against the truth band-limited to the
/// preprocessing's 20/40 Hz lowpass ([`band_limited`]); the errors against the raw truth
/// are printed beside them. The noise-free minimal set's normal forces are held to 10 %;
/// its braking split and the noisy runs are reported only: the minimal set's leaky double
/// integrals lose the quasi-static suspension compression of a braking phase (thesis
/// 3.3.1, Fig. 3.3.7), and the typical sensor noise and biases of `bike_planar::sensors`
/// (differentiated GPS speed through $m\ddot x_s$, integrated accelerometer bias) reach
/// every force.
#[test]
fn truth_table_through_sensors() {
    println!(
        "| test | set | noise | force | z3: RMS err / RMS truth (20 Hz band) | z3: peak err [N] | ground-line: RMS err / RMS truth (20 Hz band) | ground-line: peak err [N] | z3: RMS err / RMS truth (raw) | ground-line: RMS err / RMS truth (raw) |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    let edge = (0.25 * FS) as usize; // filter edge transients at both ends
    let mut failures = Vec::new();
    for test in 1..=4u8 {
        for noise in [false, true] {
            let r = experiment(test, noise);
            let raw: Vec<[f64; 5]> = r.truth.iter().map(|t| t.f_t).collect();
            let bl = band_limited(&r);
            for set in [SensorSet::Redundant, SensorSet::Minimal] {
                let est = CONTACTS.map(|c| estimate(&r, set, noise, c));
                let n = raw.len();
                let mut windows: Vec<(usize, String, usize, usize, f64)> = (0..2)
                    .map(|k| (k, ["N_f", "N_r"][k].to_string(), edge, n - edge, 0.05))
                    .collect();
                for (k, t0, t1) in steady(test) {
                    let name = ["N_f", "N_r", "B_f", "B_r", "D_r"][k];
                    let (a, b) = ((t0 * FS) as usize, (t1 * FS) as usize);
                    windows.push((k, format!("{name} {t0}-{t1} s"), a, b, SPLIT_BOUND));
                    // (SPLIT_BOUND only for z3, see its docs)
                    if !windows.iter().any(|w| w.0 == 5 && w.2 == a) {
                        windows.push((5, format!("B_f+B_r+D_r {t0}-{t1} s"), a, b, 0.10));
                    }
                }
                for (k, name, a, b, bound) in windows {
                    let band = [0, 1].map(|m| err(&est[m], &bl, k, a, b));
                    let unfiltered = [0, 1].map(|m| err(&est[m], &raw, k, a, b).0);
                    println!(
                        "| {test} | {set:?} | {} | {name} | {:.1} % | {:.0} | {:.1} % | {:.0} | {:.1} % | {:.1} % |",
                        if noise { "typical" } else { "none" },
                        100.0 * band[0].0,
                        band[0].1,
                        100.0 * band[1].0,
                        band[1].1,
                        100.0 * unfiltered[0],
                        100.0 * unfiltered[1],
                    );
                    for (m, contact) in CONTACTS.iter().enumerate() {
                        let rel = band[m].0;
                        let split = (2..5).contains(&k);
                        let bound = if set == SensorSet::Redundant && !noise {
                            if split && *contact != ContactModel::Z3 {
                                continue;
                            }
                            bound
                        } else if !noise && !name.contains(' ') {
                            0.10
                        } else {
                            continue;
                        };
                        if rel.is_nan() || rel >= bound {
                            failures.push(format!(
                                "{contact:?} test {test} {set:?} {name}: {rel:.4} >= {bound}"
                            ));
                        }
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Where the error of the braking split comes from, thesis tests 1 and 2 (passive rider in
/// the loop), noise-free, both contact models: RMS error over RMS truth (raw truth) of the
/// normal forces over the test and of each wheel's braking force in its steady phase,
/// adding one difference at a time:
///
/// - (a) exact kinematics (the forward model's $q, \dot q, \ddot q$, spin accelerations),
///   the true suspension and rider forces, the exact auxiliary weights of braking with both
///   wheels down ($w = 0$: only $D_r = 0$ active);
/// - (b) as (a) with the weights of eq. 3.3.6 (at $\ddot x_s \approx -2$ m/s^2,
///   $w_d \approx 0.0015$: rows $B_c W_{33} \approx B_c W_{44} \approx 0.15$ on $B_f$, $B_r$);
/// - (c) as (b) with rider B (`RiderModel::default`) instead of the true rider forces;
/// - (d) through the sensors and the preprocessing (the truth table);
/// - (e) as (d) on the same test with rider B in the loop of the experiment instead of the
///   passive rider (the estimator's own rider model; the thesis tests ran so before the
///   passive rider was coupled).
///
/// Asserted: (a) with `ground-line` recovers the braking forces to 1 % and the normal forces
/// to 0.5 % (what is left is the tyre-deflection tilt of the axle line, below 1 N per
/// force in `tests/truth.rs`, and the 20 ms torque ramps' transients inside the window);
/// every other entry is reported (`docs/validation/estimator.md`).
#[test]
fn braking_split_error_budget() {
    use estimator::preprocess::{Kinematics, Motion};
    use estimator::solve::{AuxWeights, Estimator};
    let bike = BikeConfig::default().check().unwrap();
    let susp = ForwardConfig::from_bike(&bike).check().unwrap();
    let braking = AuxWeights {
        w_f: 0.0,
        w_r: 0.0,
        w_d: 0.0,
    };
    println!(
        "| test | force | contact | (a) exact | (b) + eq. 3.3.6 weights | (c) + rider B | (d) + sensors | (e) rider B in the loop, sensors |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- |");
    let edge = (0.25 * FS) as usize;
    for test in [1u8, 2] {
        let r = experiment(test, false);
        let n = r.len();
        let raw: Vec<[f64; 5]> = r.truth.iter().map(|t| t.f_t).collect();
        let rb = {
            let mut s = VirtualExperiment::thesis_test(test).unwrap();
            s.duration_s = if test == 1 { 5.0 } else { 3.0 };
            s.rider = bike_planar::experiment::RiderChoice::B;
            let rb = s.run().unwrap();
            assert_eq!(rb.status, RunStatus::Finished);
            rb
        };
        let rb_raw: Vec<[f64; 5]> = rb.truth.iter().map(|t| t.f_t).collect();
        let kin = Kinematics {
            sample_rate_hz: FS,
            motion: r
                .truth
                .iter()
                .map(|t| Motion {
                    q: t.q,
                    qd: t.qd,
                    qdd: t.qdd,
                    spin_acc: t.eval.spin_acc,
                })
                .collect(),
        };
        let samples = exact_samples(&r);
        let mut windows: Vec<(usize, String, usize, usize)> = (0..2)
            .map(|k| (k, ["N_f", "N_r"][k].to_string(), edge, n - edge))
            .collect();
        for (k, t0, t1) in steady(test) {
            let name = ["N_f", "N_r", "B_f", "B_r", "D_r"][k];
            windows.push((
                k,
                format!("{name} {t0}-{t1} s"),
                (t0 * FS) as usize,
                (t1 * FS) as usize,
            ));
        }
        for contact in CONTACTS {
            let cfg = EstimatorConfig {
                contact,
                ..EstimatorConfig::default()
            };
            let mut est = Estimator::new(&bike, cfg).unwrap();
            let a: Vec<[f64; 5]> = samples
                .iter()
                .map(|s| est.estimate(s, braking).unwrap().forces)
                .collect();
            est.reset();
            let b: Vec<[f64; 5]> = samples
                .iter()
                .map(|s| est.estimate(s, est.aux_weights(s)).unwrap().forces)
                .collect();
            let c: Vec<[f64; 5]> = estimate_lap(&bike, &susp, &RiderModel::default(), &cfg, &kin)
                .unwrap()
                .estimates
                .iter()
                .map(|e| e.forces)
                .collect();
            let d = estimate(&r, SensorSet::Redundant, false, contact);
            let f = estimate(&rb, SensorSet::Redundant, false, contact);
            for (k, name, i0, i1) in &windows {
                let e = [&a, &b, &c, &d].map(|x| err(x, &raw, *k, *i0, *i1).0);
                let e5 = err(&f, &rb_raw, *k, *i0, *i1).0;
                println!(
                    "| {test} | {name} | {} | {:.1} % | {:.1} % | {:.1} % | {:.1} % | {:.1} % |",
                    if contact == ContactModel::Z3 {
                        "z3"
                    } else {
                        "ground-line"
                    },
                    100.0 * e[0],
                    100.0 * e[1],
                    100.0 * e[2],
                    100.0 * e[3],
                    100.0 * e5
                );
                if contact == ContactModel::GroundLine {
                    let bound = if *k < 2 { 0.005 } else { 0.01 };
                    assert!(e[0] < bound, "test {test} {name}: {}", e[0]);
                }
            }
        }
    }
}

/// The streaming mode (one sample in, one estimate out) against the batch run on thesis
/// test 1, redundant set, no noise, mean correction off: after the stated latency
/// (lowpass + differentiator delay: 314 samples, 0.196 s at 1600 Hz) the streamed forces
/// equal the batch forces to 1e-4 RMS of the normal forces over the interior (measured
/// 2e-7 and 5e-7). They differ only where the batch pass can look ahead: the batch
/// computes the pitch rate of the centripetal and GPS-lever corrections in a second pass,
/// the stream in its first stage.
#[test]
fn streaming_matches_batch_after_its_latency() {
    let bike = BikeConfig::default().check().unwrap();
    let r = experiment(1, false);
    let n = r.len();
    let (pre, online, streamed) = stream(&bike, &r, StreamingFilter::LinearPhase);
    let mut d = SensorData::new(FS, n);
    for (k, s) in SensorId::ALL.into_iter().enumerate() {
        d.set(s, r.measured[k].clone()).unwrap();
    }
    let kin = pre.run(&d).unwrap();
    let susp = ForwardConfig::from_bike(&bike).check().unwrap();
    let batch = estimate_lap(
        &bike,
        &susp,
        &RiderModel::default(),
        &EstimatorConfig::default(),
        &kin,
    )
    .unwrap();
    let lat = pre.streamer().latency_samples();
    assert!((online - lat as f64 / FS).abs() < 1e-12);
    eprintln!("latency {lat} samples = {online} s");
    let (a, b) = (lat + (0.5 * FS) as usize, n - (0.25 * FS) as usize);
    for k in 0..2 {
        let e: Vec<f64> = (a..b)
            .map(|i| streamed[i][k] - batch.estimates[i - lat].forces[k])
            .collect();
        let t: Vec<f64> = (a..b).map(|i| batch.estimates[i - lat].forces[k]).collect();
        let rel = rms(&e) / rms(&t);
        eprintln!("force {k}: stream vs batch rms rel {rel:e}");
        assert!(rel < 1e-4, "{k}: {rel}");
    }
}

/// The streaming estimator (rider B, default settings, mean correction off) with the
/// streaming filters `filter` on the measured channels of `r`, one sample at a time: the
/// preprocessor, the stated latency \[s\] and the forces of every push.
fn stream(
    bike: &bike_planar::params::Bike,
    r: &ExperimentResult,
    filter: StreamingFilter,
) -> (Preprocessor, f64, Vec<[f64; 5]>) {
    use estimator::pipeline::OnlineEstimator;
    let pc = PreprocessConfig {
        mean_correction: false,
        zero_mean_forward_acceleration: false,
        streaming_filter: filter,
        ..PreprocessConfig::default()
    };
    let pre = Preprocessor::for_rate(&pc, FS, bike).unwrap();
    let susp = ForwardConfig::from_bike(bike).check().unwrap();
    let cfg = EstimatorConfig::default();
    let mut online = OnlineEstimator::new(&pre, bike, &susp, &Default::default(), &cfg).unwrap();
    let streamed = (0..r.len())
        .map(|i| {
            let raw: [f64; 13] = std::array::from_fn(|k| r.measured[k][i]);
            online.push(&raw).unwrap().1.forces
        })
        .collect();
    (pre, online.latency_s(), streamed)
}

/// The low-latency streaming filters (`streaming_filter = "butterworth"`: 4th-order
/// Butterworth at 20 Hz, central differences; latency 21.4 ms instead of 196 ms) on thesis
/// test 1, redundant set, no noise, mean correction off: the streamed normal forces,
/// shifted back by the stated latency, meet the 5 % RMS target against the truth
/// band-limited to 20/40 Hz, over the same interior as the batch comparison above. The
/// Butterworth filter is not linear-phase (its delay grows towards the corner), so it is
/// held to the target, not to the batch's numbers.
#[test]
fn butterworth_streaming_meets_the_normal_force_target_with_a_tenth_of_the_latency() {
    let bike = BikeConfig::default().check().unwrap();
    let r = experiment(1, false);
    let n = r.len();
    let (pre, latency_s, streamed) = stream(&bike, &r, StreamingFilter::Butterworth);
    let lat = pre.streamer().latency_samples();
    // analogue group delay at DC: (2 cos(pi/8) + 2 cos(3 pi/8)) / (2 pi 20) = 20.8 ms, + 1 sample
    let want = (2.0 * (std::f64::consts::PI / 8.0).cos()
        + 2.0 * (3.0 * std::f64::consts::PI / 8.0).cos())
        / (std::f64::consts::TAU * 20.0)
        + 1.0 / FS;
    assert!((latency_s - want).abs() < 1e-12);
    assert_eq!(lat, (want * FS).round() as usize);
    let shifted: Vec<[f64; 5]> = (lat..n).map(|i| streamed[i]).collect();
    let truth = band_limited(&r);
    let (a, b) = ((0.5 * FS) as usize, n - lat - (0.25 * FS) as usize);
    for k in 0..2 {
        let (rel, peak) = err(&shifted, &truth, k, a, b);
        eprintln!(
            "butterworth stream, force {k}: rms rel {rel:.4}, peak {peak:.1} N, latency {lat}"
        );
        assert!(rel < 0.05, "{k}: {rel}");
    }
}

/// Thesis 3.2, Fig. 3.2.4: the estimator has no chain term, so under chain drive (test 4)
/// the chain pull appears in the residuals $r = B(A f_t - b)$ of the dynamic equations,
/// while under shaft drive (test 3, the estimator's own transmission model) they stay near
/// zero. Mean residuals over the steady drive phase [1.3, 2.0] s, redundant set, no noise:
/// the swingarm (alpha_r) and pitch (mu) residuals of test 4 must exceed those of test 3
/// several times over (asserted 3x; the chain tension is about 1 kN at 0.3 m of lever).
#[test]
fn chain_pull_shows_in_the_residuals_of_test_4_not_test_3() {
    let mut means = Vec::new();
    for test in [3u8, 4] {
        let r = experiment(test, false);
        let pc = PreprocessConfig {
            mean_correction: true,
            zero_mean_forward_acceleration: false,
            ..PreprocessConfig::default()
        };
        let lap = lap_of(&r, &pc, &EstimatorConfig::default());
        let (a, b) = ((1.3 * FS) as usize, (2.0 * FS) as usize);
        let mut m = [0.0; 5];
        for e in &lap.estimates[a..b] {
            for k in 0..5 {
                m[k] += e.residual[k] / (b - a) as f64;
            }
        }
        eprintln!("test {test}: mean dynamic residuals [x, z, mu, z_f, alpha_r] = {m:.2?}");
        means.push(m);
    }
    for k in [2, 4] {
        assert!(
            means[1][k].abs() > 3.0 * means[0][k].abs(),
            "equation {k}: test 4 {} vs test 3 {}",
            means[1][k],
            means[0][k]
        );
    }
}

/// The lap as a stream (`estimator::stream::LapStream`, issue 16) on thesis test 1 (the
/// redundant set, no noise, 10 m/s):
///
/// - with the linear-phase streaming filters and no mean correction, its estimates are
///   the batch's, aligned to the input time: 1e-4 RMS of the normal forces over the
///   interior, the bound of `streaming_matches_batch_after_its_latency` (the same
///   difference: the stream's first-stage pitch rate);
/// - its summary is its accumulators over every sample: with every estimate stored, the
///   batch formulas of `LapEstimate::summary` on the stored forces give the same rms8
///   (1e-12 relative: `PowerMean`'s bound), detachments and flying times (exact: counts)
///   and impulses (1e-9 N s: sums in another order);
/// - with the default Butterworth streaming filters (mean corrections off in both: see
///   there), the summary beside the batch's: the normal forces' rms8 within 0.1 %
///   (measured 0.006 %, 0.002 %, 0.001 %) and the braking impulses within 1 % (measured
///   0.1 %, 0.2 %): the IIR and the FIR lowpass pass the same band.
#[test]
fn the_lap_as_a_stream() {
    use estimator::pipeline::LapOptions;
    use estimator::stream::{LapStream, StreamSettings};
    let bike = BikeConfig::virtual_experiment().check().unwrap();
    let r = experiment(1, false);
    let n = r.len();
    let susp = ForwardConfig::from_bike(&bike).check().unwrap();
    let cfg = EstimatorConfig::default();
    let run = |pc: &PreprocessConfig, every: usize| {
        let pre = Preprocessor::for_rate(pc, FS, &bike).unwrap();
        let mut d = SensorData::new(FS, n);
        for (k, s) in SensorId::ALL.into_iter().enumerate() {
            d.set(s, r.measured[k].clone()).unwrap();
        }
        let kin = pre.run(&d).unwrap();
        let batch = estimate_lap(&bike, &susp, &RiderModel::default(), &cfg, &kin).unwrap();
        let bs = batch.summary(&kin, &LapOptions::default()).unwrap();
        let settings = StreamSettings {
            store_every: every,
            ..StreamSettings::default()
        };
        let mut st =
            LapStream::new(&pre, &bike, &susp, &RiderModel::default(), &cfg, &settings).unwrap();
        for i in 0..n {
            let raw: [f64; 13] = std::array::from_fn(|k| r.measured[k][i]);
            st.push(&raw, None).unwrap();
        }
        (batch, bs, st.finish().unwrap())
    };
    // 1. linear phase, no means: the batch's estimates
    let pc = PreprocessConfig {
        mean_correction: false,
        zero_mean_forward_acceleration: false,
        streaming_filter: StreamingFilter::LinearPhase,
        ..PreprocessConfig::default()
    };
    let (batch, _, s) = run(&pc, 4);
    assert_eq!(s.samples, n);
    assert_eq!(s.stored.estimates.len(), n.div_ceil(4));
    let (a, b) = (
        s.latency_samples + (0.5 * FS) as usize,
        n - (0.25 * FS) as usize,
    );
    for k in 0..2 {
        let idx: Vec<usize> = (a..b).filter(|i| i % 4 == 0).collect();
        let e: Vec<f64> = idx
            .iter()
            .map(|&i| s.stored.estimates[i / 4].forces[k] - batch.estimates[i].forces[k])
            .collect();
        let t: Vec<f64> = idx.iter().map(|&i| batch.estimates[i].forces[k]).collect();
        let rel = rms(&e) / rms(&t);
        eprintln!("force {k}: lap stream vs batch, rms rel {rel:e}");
        assert!(rel < 1e-4, "{k}: {rel}");
    }
    // 2. the accumulators against the batch formulas on the stream's own forces
    let (_, _, s) = run(&PreprocessConfig::default(), 1);
    let f = |k: usize| -> Vec<f64> { s.stored.estimates.iter().map(|e| e.forces[k]).collect() };
    let (nf, nr) = (f(0), f(1));
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    assert!(
        rel(
            s.summary.rms8_normal_n.front,
            metrics::means::rms8(&nf).unwrap()
        ) < 1e-12
    );
    assert!(
        rel(
            s.summary.rms8_normal_n.rear,
            metrics::means::rms8(&nr).unwrap()
        ) < 1e-12
    );
    let o = LapOptions::default();
    let det = |x: &[f64]| {
        metrics::contact::detachments(x, FS, o.detachment_threshold_n, o.min_detachment_s, 0.0)
            .unwrap()
    };
    assert_eq!(s.summary.detachments.front, det(&nf).count);
    assert_eq!(s.summary.flying_time_s.rear, det(&nr).airborne_s);
    let bf: f64 = f(2).iter().sum::<f64>() / FS;
    assert!((s.summary.braking_impulse_n_s.front - bf).abs() < 1e-9);
    // 3. the default (Butterworth) streaming filters beside the batch, both without the
    // mean corrections: test 1 is a braking manoeuvre, not a lap, and the per-lap and
    // running means of its forward acceleration differ by construction
    let pc = PreprocessConfig {
        mean_correction: false,
        zero_mean_forward_acceleration: false,
        ..PreprocessConfig::default()
    };
    let (_, bs, s) = run(&pc, 16);
    eprintln!("batch  {bs:?}\nstream {:?}", s.summary);
    for (x, y, what) in [
        (
            s.summary.rms8_normal_n.front,
            bs.rms8_normal_n.front,
            "rms8 N_f",
        ),
        (
            s.summary.rms8_normal_n.rear,
            bs.rms8_normal_n.rear,
            "rms8 N_r",
        ),
        (
            s.summary.rms8_normal_n.total,
            bs.rms8_normal_n.total,
            "rms8 N_f + N_r",
        ),
    ] {
        eprintln!(
            "{what}: stream {x:.3} N, batch {y:.3} N, {:+.3} %",
            100.0 * (x - y) / y
        );
        assert!(rel(x, y) < 1e-3, "{what}: {x} vs {y}");
    }
    for (x, y) in [
        (
            s.summary.braking_impulse_n_s.front,
            bs.braking_impulse_n_s.front,
        ),
        (
            s.summary.braking_impulse_n_s.rear,
            bs.braking_impulse_n_s.rear,
        ),
    ] {
        assert!(rel(x, y) < 0.01, "braking impulse {x} vs {y}");
    }
}
