//! Contact forces of a fixture lap from Rust, with `estimator` (and `telemetry` to read the
//! log) - what `kind = "estimate"` of the CLI does, without the CLI.
//!
//! `cargo run -p estimator --example estimate_lap -- [FILE.mcap]`: default
//! `fixtures/laps/jump.mcap`, a virtual-experiment log at 1600 Hz with the thirteen sensors
//! of Table 3.3.3 and the true tyre forces. The sensors are read by their default channel
//! map ([`telemetry::ChannelMap::default_for`]), preprocessed for the redundant set
//! (thesis 3.3.1), and the five tyre forces estimated per sample (eq. 3.1.10) with rider B.
//! Prints the lap summary (rms4 of the chassis acceleration, rms8 of the normal forces,
//! detachments, flying time) and the error against the true forces.
#![allow(clippy::unwrap_used, clippy::expect_used)] // an example: a panic is a failed run

use std::path::PathBuf;

use estimator::preprocess::SensorData;
use estimator::truth::compare_with_truth;
use estimator::{
    BikeConfig, EstimatorConfig, ForwardConfig, LapOptions, PreprocessConfig, Preprocessor,
    RiderModel, SensorId, estimate_lap,
};
use telemetry::ChannelMap;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/laps/jump.mcap")
        });
    let log = telemetry::mcap_log::read_mcap_file(&path)?;
    let fs = log.sample_rate_hz();
    let cfg = PreprocessConfig::default();
    let mut data = SensorData::new(fs, log.len());
    for s in SensorId::ALL.into_iter().filter(|s| cfg.set.contains(*s)) {
        let map = ChannelMap::default_for(&log, s.name(), s.unit());
        data.set(s, map.read(&log, s.unit())?)?;
    }
    let bike = BikeConfig::virtual_experiment().check()?;
    let pre = Preprocessor::for_rate(&cfg, fs, &bike)?;
    let kin = pre.run(&data)?;
    let susp = ForwardConfig::from_bike(&bike).check()?;
    let est = EstimatorConfig::default();
    let lap = estimate_lap(&bike, &susp, &RiderModel::default(), &est, &kin)?;
    let s = lap.summary(&kin, &LapOptions::default())?;
    println!(
        "{}: {} samples at {fs} Hz ({:.2} s)",
        path.display(),
        log.len(),
        s.duration_s
    );
    println!("rms4 chassis acceleration {:.3} m/s^2", s.rms4_accel_m_s2);
    let r = s.rms8_normal_n;
    println!(
        "rms8 normal forces        front {:.0} N, rear {:.0} N",
        r.front, r.rear
    );
    let (d, f) = (s.detachments, s.flying_time_s);
    println!(
        "detachments               front {} ({:.3} s), rear {} ({:.3} s)",
        d.front, f.front, d.rear, f.rear
    );
    let truth: Vec<&[f64]> = estimator::FORCE_NAMES
        .iter()
        .filter_map(|n| {
            log.channel(&format!("truth/{n}"))
                .map(|c| c.samples.as_slice())
        })
        .collect();
    if let Ok(truth) = <[&[f64]; 5]>::try_from(truth) {
        for (name, e) in compare_with_truth(&lap, truth, pre.lowpass())? {
            println!(
                "{name}: rms error / rms truth {:.3} (band-limited truth {:.3}), peak {:.0} N",
                e.raw.rms_error_over_rms_truth,
                e.band_limited.rms_error_over_rms_truth,
                e.raw.peak_error_n
            );
        }
    }
    Ok(())
}
