//! `kind = "virtual-experiment"`: a virtual experiment of thesis 3.2 with
//! `bike_planar::experiment` (settings: [`VirtualExperimentConfig`], the experiment and its truth
//! channels: [`bike_planar::experiment::VirtualExperiment`], [`truth_channels`]), written as
//! an MCAP log of the virtual sensors and the ground truth (`virtual.mcap`, read back with
//! `telemetry::mcap_log`), `truth.csv` and `forces.svg` (decimated truth forces), and the
//! summary ([`ExperimentSummary`]).
//!
//! Channels of `virtual.mcap` (topic = the part of the name before the last `/`; one topic
//! per group keeps the MCAP message indexes small): `/sensors`, the thirteen sensors of
//! thesis Table 3.3.3 as measured (noise model applied), names of
//! `bike_planar::sensors::SensorId::name` (`a1_seat_z`, ...); `/ideal` (with
//! `write_ideal`), the same noise-free; `/truth`, the [`truth_channels`] of `truth`.

use bike_planar::experiment::{ExperimentSummary, VirtualExperimentConfig, truth_channels};
use bike_planar::sensors::SensorId;
use core_math::stats::round_significant;

use telemetry::{Channel, Log};

use crate::RunContext;

/// `[experiment.virtual-experiment]` settings: the library's own config type.
pub type Settings = VirtualExperimentConfig;

/// Checks every value; returns the offending key and why.
pub fn check(s: &Settings) -> Result<(), (String, String)> {
    s.check().map(|_| ()).map_err(|e| e.key_and_reason())
}

fn rounded(v: &[f64], digits: i32) -> Vec<f64> {
    v.iter().map(|v| round_significant(*v, digits)).collect()
}

/// Runs the experiment and writes its outputs.
pub fn run(
    s: &Settings,
    ctx: &RunContext<'_>,
) -> Result<serde_json::Value, crate::error::KindError> {
    let r = s.check()?.run_with(&ctx.bar("samples"))?;
    if r.is_empty() {
        return Err("the run produced no samples".into());
    }
    let digits = s.digits as i32;
    let truth = truth_channels(&r, s.truth);
    let n_truth = truth.len();
    if s.write_mcap {
        let sensors = |group: &str, values: &[Vec<f64>], digits| {
            SensorId::ALL.map(|id| {
                let v = rounded(&values[id.index()], digits);
                Channel::new(format!("{group}/{}", id.name()), id.unit(), v)
            })
        };
        let mut channels = Vec::from(sensors("sensors", &r.measured, digits));
        if s.write_ideal {
            channels.extend(sensors("ideal", &r.ideal, 7));
        }
        channels.extend(truth.into_iter().map(|c| {
            Channel::new(
                format!("truth/{}", c.name),
                c.unit,
                rounded(&c.values, digits),
            )
        }));
        // not 1970: a documented epoch (issue 16), the same on every run (reproducible files)
        let mut log = Log::new(r.rate_hz, telemetry::log::VIRTUAL_EPOCH_NS, channels)?;
        let cfg = toml::to_string(s).map_err(|e| format!("cannot serialise settings: {e}"))?;
        log.metadata.insert(telemetry::CONFIG_KEY.into(), cfg);
        log.metadata
            .insert("virtual_experiment.status".into(), r.status.as_str().into());
        let options = ctx.mcap_options(telemetry::mcap_log::McapOptions::default());
        ctx.dir.write_mcap("virtual.mcap", &log, &options)?;
    }

    // decimated truth forces: CSV and plot
    ctx.dir
        .write_artifacts(&report::experiment::artifacts(&r, s.csv_every))?;

    let summary = ExperimentSummary::new(&r, s.bike.gravity, n_truth)?;
    Ok(serde_json::to_value(summary).map_err(|e| format!("summary: {e}"))?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use bike_planar::experiment::ExperimentPreset;

    /// The kind's check gives the library's key and reason (the rules themselves are
    /// tested in `bike_planar::experiment::config`).
    #[test]
    fn check_names_the_key() {
        assert!(check(&Settings::default()).is_ok());
        let mut s = Settings {
            scenario: ExperimentPreset::Custom,
            ..Settings::default()
        };
        s.speed.front_share = 2.0;
        let (key, reason) = check(&s).unwrap_err();
        assert_eq!(key, "speed.front_share");
        assert_eq!(reason, "2 must be in [0, 1]");
        s.duration_s = 0.0;
        assert_eq!(check(&s).unwrap_err().0, "duration_s");
    }

    #[test]
    fn settings_keep_their_keys() {
        // transparent: the table of the library's type, defaults omitted options skipped
        let s: Settings =
            toml::from_str("scenario = \"custom\"\n[speed]\ngain_per_s = 3.0\n").unwrap();
        assert_eq!(s.speed.gain_per_s, 3.0);
        assert_eq!(s.speed.speeds_m_s, vec![10.0]);
        let text = toml::to_string(&Settings::default()).unwrap();
        assert!(
            text.starts_with("scenario = \"thesis-test-1\"\nduration_s = 5.0\n"),
            "{text}"
        );
        assert!(toml::from_str::<Settings>("speeed = 1").is_err());
    }

    #[test]
    fn round_sig_keeps_seven_digits() {
        assert_eq!(round_significant(1234.56789, 7), 1234.568);
        assert_eq!(round_significant(-0.000123456789, 7), -0.0001234568);
        assert_eq!(round_significant(0.0, 7), 0.0);
        assert_eq!(round_significant(123_456_789.0, 3), 123_000_000.0);
    }
}
