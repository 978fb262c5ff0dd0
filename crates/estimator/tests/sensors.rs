//! End to end: the virtual experiments of `bike_planar::experiment` (thesis 3.2, tests 1-4:
//! Table 3.2.2 bike, rider B in the loop, level ground, 10 m/s), their virtual sensors of
//! both sets without and with the typical sensor noise of `bike_planar::sensors`, the
//! preprocessing of thesis 3.3.1 and the estimator, against the truth $f_t$ resolved on the
//! chassis axes. Prints the truth table of `docs/validation/estimator.md` (run with
//! `--nocapture`).

#![allow(clippy::needless_range_loop)]

use bike_planar::experiment::{ExperimentResult, RunStatus, Scenario};
use bike_planar::forward::ForwardConfig;
use bike_planar::params::BikeConfig;
use estimator::pipeline::{RiderModel, estimate_lap};
use estimator::preprocess::{PreprocessConfig, Preprocessor, Sensor, SensorData, SensorSet};
use estimator::solve::EstimatorConfig;

const FS: f64 = 1600.0;

/// Bound on a single wheel's braking force in a steady phase. The total tangential force is
/// held to the 10 %; its split between the wheels is poorly determined - both
/// braking forces act at ground level, so only the fork and swingarm equations tell them
/// apart, and the contact-point difference of the two models ($R\sin\mu\,N$, ~30 N m
/// while braking) moves tens of newtons between the wheels. With *exact* kinematics and
/// forces (tests/truth.rs) the front braking force of test 1 is 390 N against 450 N; thesis
/// Fig. 3.2.3 reports the same weakness ("the braking distribution is estimated
/// inconsistently"). Measured here up to 15 %: bound 20 %.
const SPLIT_BOUND: f64 = 0.20;

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

fn experiment(test: u8, noise: bool) -> ExperimentResult {
    let mut s = Scenario::thesis_test(test).unwrap();
    s.duration_s = if test == 1 { 5.0 } else { 3.0 };
    s.sensors.typical_noise = noise;
    s.sensors.seed = 7;
    let r = s.run().unwrap();
    assert_eq!(r.status, RunStatus::Finished);
    r
}

/// Forces estimated from the measured channels of `r` with the sensor set `set`.
fn estimate(r: &ExperimentResult, set: SensorSet, noise: bool) -> Vec<[f64; 5]> {
    let n = r.len();
    let pc = PreprocessConfig {
        set,
        // a manoeuvre, not a lap: it does not return to its initial speed, so the forward
        // acceleration keeps its mean; everything else returns to its initial state
        mean_correction: true,
        zero_mean_forward_acceleration: false,
        // the typical GPS updates at 10 Hz (held): smooth it below its update rate
        speed_lowpass_hz: noise.then_some(2.0),
        static_compression: [
            r.truth.iter().map(|t| t.q[3]).sum::<f64>() / n as f64,
            r.truth.iter().map(|t| t.q[4]).sum::<f64>() / n as f64,
        ],
        ..PreprocessConfig::default()
    };
    lap_of(r, &pc).estimates.iter().map(|e| e.forces).collect()
}

/// The estimator's lap (rider B, default settings, Table 3.2.2 bike) on the measured
/// channels of `r` preprocessed with `pc`.
fn lap_of(r: &ExperimentResult, pc: &PreprocessConfig) -> estimator::pipeline::LapEstimate {
    let bike = BikeConfig::default().check().unwrap();
    let mut d = SensorData::new(FS, r.len());
    for (k, s) in Sensor::ALL.into_iter().enumerate() {
        d.set(s, r.measured[k].clone()).unwrap();
    }
    let pre = Preprocessor::for_rate(pc, FS, &bike).unwrap();
    let kin = pre.run(&d).unwrap();
    let susp = ForwardConfig::from_bike(&bike).check().unwrap();
    estimate_lap(
        &bike,
        &susp,
        &RiderModel::default(),
        &EstimatorConfig::default(),
        &kin,
    )
    .unwrap()
}

/// (RMS error / RMS truth, peak error \[N\]) of force `k` over samples a..b against the
/// truth `truth[i][k]`.
/// `k` = 5 is the total tangential force $B_f + B_r + D_r$.
fn err(est: &[[f64; 5]], truth: &[[f64; 5]], k: usize, a: usize, b: usize) -> (f64, f64) {
    let get = |f: &[f64; 5]| if k == 5 { f[2] + f[3] + f[4] } else { f[k] };
    let e: Vec<f64> = (a..b).map(|i| get(&est[i]) - get(&truth[i])).collect();
    let t: Vec<f64> = (a..b).map(|i| get(&truth[i])).collect();
    (
        rms(&e) / rms(&t).max(1e-9),
        e.iter().fold(0.0f64, |m, v| m.max(v.abs())),
    )
}

/// The truth band-limited by the preprocessing's own lowpass (20/40 Hz, delay-aligned):
/// what a 20 Hz preprocessing can recover at best. The forward model's tyre forces carry
/// content above the band (wheel hop at 15-18 Hz excited through the transition band, the
/// tyres' slip dynamics with a corner near 30 Hz) that the thesis' preprocessing removes by
/// design.
fn band_limited(r: &ExperimentResult) -> Vec<[f64; 5]> {
    let lp = core_math::signal::design::kaiser_lowpass(
        &core_math::signal::LowpassSpec::thesis_preprocessing(),
    )
    .unwrap()
    .fir;
    let cols: Vec<Vec<f64>> = (0..5)
        .map(|k| {
            let x: Vec<f64> = r.truth.iter().map(|t| t.f_t[k]).collect();
            lp.filter_aligned(&x, core_math::signal::Padding::Odd)
                .unwrap()
        })
        .collect();
    (0..r.len())
        .map(|i| [cols[0][i], cols[1][i], cols[2][i], cols[3][i], cols[4][i]])
        .collect()
}

/// Steady phases (force index, start, end) of thesis test `n`: the torque is on from 1 s
/// (3 s) with 20 ms ramps; the first 0.3 s of each phase (pitch transient) are left out.
fn steady(n: u8) -> Vec<(usize, f64, f64)> {
    match n {
        1 => vec![(3, 1.3, 2.0), (2, 3.3, 4.0)],
        2 => vec![(2, 1.3, 2.0), (3, 1.3, 2.0)],
        _ => vec![(4, 1.3, 2.0)],
    }
}

/// The truth table: thesis tests 1-4, redundant and minimal sets, without and with noise.
/// Asserted: the targets on the noise-free redundant set (normal forces within 5 %
/// RMS error over the test, the total braking or driving force within 10 % in its steady
/// phase; the single wheels within [`SPLIT_BOUND`]), against the truth band-limited to the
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
        "| test | set | noise | force | RMS err / RMS truth (20 Hz band) | peak err [N] | RMS err / RMS truth (raw) | peak err raw [N] |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- |");
    let edge = (0.25 * FS) as usize; // filter edge transients at both ends
    for test in 1..=4u8 {
        for noise in [false, true] {
            let r = experiment(test, noise);
            for set in [SensorSet::Redundant, SensorSet::Minimal] {
                let est = estimate(&r, set, noise);
                let n = est.len();
                let raw: Vec<[f64; 5]> = r.truth.iter().map(|t| t.f_t).collect();
                let bl = band_limited(&r);
                let mut rows = Vec::new();
                let mut windows: Vec<(usize, String, usize, usize, f64)> = (0..2)
                    .map(|k| (k, ["N_f", "N_r"][k].to_string(), edge, n - edge, 0.05))
                    .collect();
                for (k, t0, t1) in steady(test) {
                    let name = ["N_f", "N_r", "B_f", "B_r", "D_r"][k];
                    let (a, b) = ((t0 * FS) as usize, (t1 * FS) as usize);
                    windows.push((k, format!("{name} {t0}-{t1} s"), a, b, SPLIT_BOUND));
                    if !windows.iter().any(|w| w.0 == 5 && w.2 == a) {
                        windows.push((5, format!("B_f+B_r+D_r {t0}-{t1} s"), a, b, 0.10));
                    }
                }
                for (k, name, a, b, bound) in windows {
                    let (rel_raw, peak_raw) = err(&est, &raw, k, a, b);
                    let (rel, peak) = err(&est, &bl, k, a, b);
                    rows.push((name, rel, peak, rel_raw, peak_raw, bound));
                }
                for (name, rel, peak, rel_raw, peak_raw, bound) in rows {
                    println!(
                        "| {test} | {set:?} | {} | {name} | {:.1} % | {peak:.0} | {:.1} % | {peak_raw:.0} |",
                        if noise { "typical" } else { "none" },
                        100.0 * rel,
                        100.0 * rel_raw
                    );
                    if set == SensorSet::Redundant && !noise {
                        assert!(rel < bound, "test {test} {name}: {rel}");
                    } else if !noise && !name.contains(' ') {
                        assert!(rel < 0.10, "test {test} {set:?} {name}: {rel}");
                    }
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
    use estimator::pipeline::OnlineEstimator;
    let bike = BikeConfig::default().check().unwrap();
    let r = experiment(1, false);
    let n = r.len();
    let pc = PreprocessConfig {
        mean_correction: false,
        zero_mean_forward_acceleration: false,
        streaming_filter: estimator::preprocess::StreamingFilter::LinearPhase,
        ..PreprocessConfig::default()
    };
    let pre = Preprocessor::for_rate(&pc, FS, &bike).unwrap();
    let mut d = SensorData::new(FS, n);
    for (k, s) in Sensor::ALL.into_iter().enumerate() {
        d.set(s, r.measured[k].clone()).unwrap();
    }
    let kin = pre.run(&d).unwrap();
    let susp = ForwardConfig::from_bike(&bike).check().unwrap();
    let cfg = EstimatorConfig::default();
    let batch = estimate_lap(&bike, &susp, &RiderModel::default(), &cfg, &kin).unwrap();
    let mut online = OnlineEstimator::new(&pre, &bike, &susp, &Default::default(), &cfg).unwrap();
    let lat = pre.streamer().latency_samples();
    assert!((online.latency_s() - lat as f64 / FS).abs() < 1e-12);
    eprintln!("latency {lat} samples = {} s", online.latency_s());
    let mut streamed = Vec::with_capacity(n);
    for i in 0..n {
        let mut raw = [0.0; 13];
        for k in 0..13 {
            raw[k] = r.measured[k][i];
        }
        streamed.push(online.push(&raw).unwrap().1.forces);
    }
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

/// The low-latency streaming filters (`streaming_filter = "butterworth"`: 4th-order
/// Butterworth at 20 Hz, central differences; latency 21.8 ms instead of 196 ms) on thesis
/// test 1, redundant set, no noise, mean correction off: the streamed normal forces,
/// shifted back by the stated latency, meet the 5 % RMS target against the truth
/// band-limited to 20/40 Hz, over the same interior as the batch comparison above. The
/// Butterworth filter is not linear-phase (its delay grows towards the corner), so it is
/// held to the target, not to the batch's numbers.
#[test]
fn butterworth_streaming_meets_the_normal_force_target_with_a_tenth_of_the_latency() {
    use estimator::pipeline::OnlineEstimator;
    use estimator::preprocess::StreamingFilter;
    let bike = BikeConfig::default().check().unwrap();
    let r = experiment(1, false);
    let n = r.len();
    let pc = PreprocessConfig {
        mean_correction: false,
        zero_mean_forward_acceleration: false,
        streaming_filter: StreamingFilter::Butterworth,
        ..PreprocessConfig::default()
    };
    let pre = Preprocessor::for_rate(&pc, FS, &bike).unwrap();
    let susp = ForwardConfig::from_bike(&bike).check().unwrap();
    let cfg = EstimatorConfig::default();
    let mut online = OnlineEstimator::new(&pre, &bike, &susp, &Default::default(), &cfg).unwrap();
    let lat = pre.streamer().latency_samples();
    // analogue group delay at DC: (2 cos(pi/8) + 2 cos(3 pi/8)) / (2 pi 20) = 20.8 ms, + 1 sample
    let want = (2.0 * (std::f64::consts::PI / 8.0).cos()
        + 2.0 * (3.0 * std::f64::consts::PI / 8.0).cos())
        / (std::f64::consts::TAU * 20.0)
        + 1.0 / FS;
    assert!((online.latency_s() - want).abs() < 1e-12);
    assert_eq!(lat, (want * FS).round() as usize);
    let mut streamed = Vec::with_capacity(n);
    for i in 0..n {
        let mut raw = [0.0; 13];
        for k in 0..13 {
            raw[k] = r.measured[k][i];
        }
        streamed.push(online.push(&raw).unwrap().1.forces);
    }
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
        let lap = lap_of(&r, &pc);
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
