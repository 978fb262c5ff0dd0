//! Uncertainty of a lap estimate from Rust, with `estimator::ensemble` (and `telemetry` to
//! read the log) - what `kind = "uncertainty"` of the CLI does, without the CLI.
//!
//! `cargo run -p estimator --example lap_uncertainty -- [FILE.mcap] [SECONDS]`: default the
//! first 1.5 s of `fixtures/laps/jump.mcap` (the approach and the take-off). The lap is
//! estimated with its nominal inputs and by 16 members with a 2 kg spread of the chassis
//! mass, 1 cm of the seat IMU's position, 3 kg of the rider's mass, typical accelerometer
//! noise (0.05 m/s^2) and a 0.05 m/s^2 bias of the seat accelerometer; then the Sobol
//! indices of those five inputs from a Saltelli design of N = 8 (56 estimates). Prints each
//! summary number's mean, standard deviation and 5-95 % range, and the input with the
//! largest total index. At N = 8 the indices are rough (the estimators' standard error is
//! of order sqrt(2/N) = 0.5; an index above 1 is that error); `configs/uncertainty.toml` uses
//! N = 64.
#![allow(clippy::unwrap_used, clippy::expect_used)] // an example: a panic is a failed run

use std::path::PathBuf;

use estimator::ensemble::{
    BikeParam, EnsembleConfig, LapInputs, LayoutParam, NoiseSpreads, RiderParam, ensemble_lap,
    lap_sensitivity,
};
use estimator::preprocess::SensorData;
use estimator::{
    BikeConfig, EstimatorConfig, ForwardConfig, LapOptions, PreprocessConfig, RiderModel, SensorId,
};
use telemetry::ChannelMap;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args.next().map(PathBuf::from).unwrap_or_else(|| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/laps/jump.mcap")
    });
    let seconds: f64 = args.next().map_or(Ok(1.5), |s| s.parse())?;
    let log = telemetry::mcap_log::read_mcap_file(&path)?;
    let fs = log.sample_rate_hz();
    let n = ((seconds * fs) as usize).min(log.len());
    let pre = PreprocessConfig::default();
    let mut data = SensorData::new(fs, n);
    for s in SensorId::ALL.into_iter().filter(|s| pre.set.contains(*s)) {
        let map = ChannelMap::default_for(&log, s.name(), s.unit());
        data.set(s, map.read(&log, s.unit())?[..n].to_vec())?;
    }
    let bike = BikeConfig::virtual_experiment();
    let susp = ForwardConfig::from_bike(&bike.check()?).check()?;
    let (rider, est, opts) = (
        RiderModel::default(),
        EstimatorConfig::default(),
        LapOptions::default(),
    );
    let lap = LapInputs {
        bike: &bike,
        suspension: &susp,
        rider: &rider,
        estimator: &est,
        preprocess: &pre,
        data: &data,
        summary: &opts,
    };
    let ens = EnsembleConfig {
        members: 16,
        seed: 7,
        sobol_samples: 8,
        bike: [(BikeParam::ChassisMass, 2.0)].into_iter().collect(),
        layout: [(LayoutParam::SeatX, 0.01)].into_iter().collect(),
        rider: [(RiderParam::Mass, 3.0)].into_iter().collect(),
        noise: NoiseSpreads {
            accelerometer: 0.05,
            ..NoiseSpreads::default()
        },
        bias: [("a1_seat_z".to_string(), 0.05)].into_iter().collect(),
    };
    println!(
        "{}: first {n} samples at {fs} Hz; {} estimates",
        path.display(),
        ens.runs()
    );
    let r = ensemble_lap(&lap, &ens)?;
    println!("number                 nominal      mean       std    5 %..95 %");
    for (name, s) in &r.spreads {
        println!(
            "{name:<20} {:>10.4} {:>10.4} {:>9.4}  {:.4}..{:.4}",
            s.nominal, s.mean, s.std, s.q05, s.q95
        );
    }
    let sens = lap_sensitivity(&lap, &ens)?;
    for (name, ix) in &sens.indices {
        let top = ix
            .total
            .iter()
            .enumerate()
            .filter(|(_, v)| v.is_finite())
            .max_by(|a, b| a.1.total_cmp(b.1));
        match top {
            Some((i, v)) => println!(
                "{name:<20} moved most by {} (S_T = {v:.2}, S_1 = {:.2})",
                sens.factors[i].key(),
                ix.first_order[i]
            ),
            None => println!("{name:<20} constant over the design"),
        }
    }
    Ok(())
}
