//! The log model: named channels with units, one sample rate, a start time and metadata.
//!
//! A [`Log`] is what every reader of this crate returns and every writer takes. Its rules,
//! checked on construction so that no consumer has to check them again:
//!
//! - at least one channel; names non-empty and unique;
//! - every channel has the same number of samples $n$; sample $i$ is at time
//!   $t_i = t_0 + i / f_s$ with the sample rate $f_s$ \[Hz\] finite and $> 0$;
//! - every sample is finite (a gap or a NaN is the reader's error to report, naming the row,
//!   or the caller's to repair before building the log).
//!
//! Channel names may carry a group: `truth/N_f` is channel `N_f` of group `truth`. The MCAP
//! writer puts each group on its own topic (`/truth`), which is how a virtual experiment keeps
//! its ground truth apart from its sensor channels in one file.
//!
//! ```
//! use telemetry::{Channel, Log};
//! let log = Log::new(
//!     1600.0,
//!     0,
//!     vec![
//!         Channel::new("fork_travel", "m", vec![0.0, 0.001, 0.002]),
//!         Channel::new("truth/N_f", "N", vec![800.0, 810.0, 820.0]),
//!     ],
//! )?;
//! assert_eq!(log.len(), 3);
//! assert_eq!(log.samples("truth/N_f")?[2], 820.0);
//! assert!((log.time_s(2) - 2.0 / 1600.0).abs() < 1e-15);
//! # Ok::<(), telemetry::Error>(())
//! ```

use std::collections::{BTreeMap, HashSet};

use crate::error::{Error, Result};

/// One named signal of a log.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Channel name, unique in its log; `group/name` puts it in a group (an MCAP topic).
    pub name: String,
    /// Unit of the samples, SI where physical (`"m"`, `"m/s^2"`, `"N"`); `""` if unknown or
    /// dimensionless, `"count"` for raw sensor counts.
    pub unit: String,
    /// The samples, one per sample period, in `unit`.
    pub samples: Vec<f64>,
}

impl Channel {
    /// A channel from its name, unit and samples.
    pub fn new(name: impl Into<String>, unit: impl Into<String>, samples: Vec<f64>) -> Self {
        Self {
            name: name.into(),
            unit: unit.into(),
            samples,
        }
    }

    /// The group part of the name (before the last `/`), `None` for an ungrouped channel.
    pub fn group(&self) -> Option<&str> {
        self.name.rsplit_once('/').map(|(g, _)| g)
    }

    /// The name without its group (after the last `/`).
    pub fn field(&self) -> &str {
        self.name.rsplit_once('/').map_or(&self.name, |(_, f)| f)
    }
}

/// A uniformly sampled log: channels, sample rate \[Hz\], start time and metadata.
#[derive(Debug, Clone, PartialEq)]
pub struct Log {
    channels: Vec<Channel>,
    sample_rate_hz: f64,
    start_time_ns: u64,
    /// Free-form key/value strings carried with the log, in key order (for example
    /// `config.toml` holding the experiment configuration as TOML text, or `source`).
    pub metadata: BTreeMap<String, String>,
}

/// Metadata key under which writers store the experiment configuration (TOML text).
pub const CONFIG_KEY: &str = "config.toml";

/// Start time of simulated logs (the `virtual-experiment` kind): 2020-01-01T00:00:00Z, the
/// year of the thesis, in ns since the Unix epoch. A fixed epoch rather than the run's
/// clock, so that a rerun writes the same bytes; rather than 0, so that Foxglove and the
/// other viewers do not show 1970 (issue 16). Logs of earlier versions start at 0.
pub const VIRTUAL_EPOCH_NS: u64 = 1_577_836_800_000_000_000;

impl Log {
    /// A log from its sample rate \[Hz\], start time [ns since the Unix epoch; 0 for simulated
    /// logs] and channels, with empty metadata. Checks the rules of the module docs.
    pub fn new(sample_rate_hz: f64, start_time_ns: u64, channels: Vec<Channel>) -> Result<Self> {
        check_rate(sample_rate_hz)?;
        let log = Self {
            channels: Vec::with_capacity(channels.len()),
            sample_rate_hz,
            start_time_ns,
            metadata: BTreeMap::new(),
        };
        if channels.is_empty() {
            return Err(Error::InvalidLog("a log needs at least one channel".into()));
        }
        let mut log = log;
        for c in channels {
            log.push_channel(c)?;
        }
        Ok(log)
    }

    /// Adds a channel, checking its name, length and samples against the log.
    pub fn push_channel(&mut self, channel: Channel) -> Result<()> {
        if channel.name.is_empty() || channel.field().is_empty() {
            return Err(Error::InvalidLog(format!(
                "channel name {:?} is empty or ends with '/'",
                channel.name
            )));
        }
        if self.channels.iter().any(|c| c.name == channel.name) {
            return Err(Error::InvalidLog(format!(
                "channel name {:?} appears twice",
                channel.name
            )));
        }
        if let Some(first) = self.channels.first()
            && first.samples.len() != channel.samples.len()
        {
            return Err(Error::InvalidLog(format!(
                "channel {:?} has {} samples but channel {:?} has {}",
                channel.name,
                channel.samples.len(),
                first.name,
                first.samples.len()
            )));
        }
        if let Some(index) = channel.samples.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                value: channel.samples[index],
                channel: channel.name,
                index,
            });
        }
        self.channels.push(channel);
        Ok(())
    }

    /// The channels, in the order they were added.
    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }

    /// Consumes the log, giving its channels.
    pub fn into_channels(self) -> Vec<Channel> {
        self.channels
    }

    /// The channel called `name`, if any.
    pub fn channel(&self, name: &str) -> Option<&Channel> {
        self.channels.iter().find(|c| c.name == name)
    }

    /// The samples of channel `name`, or an error listing the channels there are.
    pub fn samples(&self, name: &str) -> Result<&[f64]> {
        self.channel(name)
            .map(|c| c.samples.as_slice())
            .ok_or_else(|| Error::MissingChannel {
                name: name.to_string(),
                available: self
                    .channels
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// Sample rate \[Hz\].
    pub fn sample_rate_hz(&self) -> f64 {
        self.sample_rate_hz
    }

    /// Start time: time of sample 0 [ns since the Unix epoch; 0 for simulated logs].
    pub fn start_time_ns(&self) -> u64 {
        self.start_time_ns
    }

    /// Number of samples per channel.
    pub fn len(&self) -> usize {
        self.channels.first().map_or(0, |c| c.samples.len())
    }

    /// Whether the channels hold no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Time of sample `i` relative to the start, $i / f_s$ \[s\].
    pub fn time_s(&self, i: usize) -> f64 {
        i as f64 / self.sample_rate_hz
    }

    /// Duration $n / f_s$ \[s\]: the number of sample periods the log covers.
    pub fn duration_s(&self) -> f64 {
        self.len() as f64 / self.sample_rate_hz
    }

    /// Time stamp of sample `i` [ns since the Unix epoch]:
    /// $t_0 + \mathrm{round}(i \cdot 10^9 / f_s)$, or `None` past `u64::MAX`.
    pub fn timestamp_ns(&self, i: usize) -> Option<u64> {
        let offset = (i as f64 * 1e9 / self.sample_rate_hz).round();
        if offset >= u64::MAX as f64 {
            return None;
        }
        self.start_time_ns.checked_add(offset as u64)
    }

    /// The groups of the log in order of first appearance; `None` is the ungrouped channels.
    pub fn groups(&self) -> Vec<Option<&str>> {
        let mut seen = HashSet::new();
        let mut out = Vec::new();
        for c in &self.channels {
            let g = c.group();
            if seen.insert(g) {
                out.push(g);
            }
        }
        out
    }
}

/// Sample rate \[Hz\] of a uniformly sampled time column, from times $t_i$ \[s\] relative to the
/// first sample (at least two, increasing).
///
/// The least-squares slope $\hat T$ of $t_i$ against $i$ (with intercept) has standard error
/// $\sigma_T = \sigma_r / \sqrt{\sum (i - \bar i)^2}$, $\sigma_r$ the residual standard
/// deviation. The rate returned is the one with the fewest significant digits (1 to 15) within
/// $\max(2\sigma_T / \hat T, 10^{-12})$ relative of $1/\hat T$: a logger's nominal rate, not
/// the estimate's rounding noise or its jitter. `None` if the slope is not positive.
pub(crate) fn nominal_rate(rel_times_s: &[f64]) -> Option<f64> {
    let n = rel_times_s.len();
    if n < 2 {
        return None;
    }
    let nf = n as f64;
    let ibar = (nf - 1.0) / 2.0;
    let tbar = rel_times_s.iter().sum::<f64>() / nf;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, t) in rel_times_s.iter().enumerate() {
        let di = i as f64 - ibar;
        sxy += di * (t - tbar);
        sxx += di * di;
    }
    let period = sxy / sxx;
    if !(period.is_finite() && period > 0.0) {
        return None;
    }
    let ss: f64 = rel_times_s
        .iter()
        .enumerate()
        .map(|(i, t)| (t - tbar - period * (i as f64 - ibar)).powi(2))
        .sum();
    let sigma = if n > 2 {
        (ss / (nf - 2.0)).sqrt() / sxx.sqrt()
    } else {
        0.0
    };
    let tol = (2.0 * sigma / period).max(1e-12);
    let estimate = 1.0 / period;
    for digits in 1..=15usize {
        let c: f64 = format!("{:.*e}", digits - 1, estimate)
            .parse()
            .unwrap_or(0.0);
        if c > 0.0 && ((c - estimate) / estimate).abs() <= tol {
            return Some(c);
        }
    }
    Some(estimate)
}

pub(crate) fn check_rate(sample_rate_hz: f64) -> Result<()> {
    if sample_rate_hz.is_finite() && sample_rate_hz > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: "sample_rate_hz",
            value: sample_rate_hz,
            reason: "must be finite and > 0",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ch(name: &str, n: usize) -> Channel {
        Channel::new(name, "m", vec![0.5; n])
    }

    #[test]
    fn rejects_bad_rates() {
        for r in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = Log::new(r, 0, vec![ch("a", 2)]).unwrap_err();
            assert!(matches!(e, Error::InvalidParameter { .. }), "{r}: {e}");
        }
    }

    #[test]
    fn rejects_no_channels() {
        assert!(matches!(
            Log::new(100.0, 0, vec![]),
            Err(Error::InvalidLog(_))
        ));
    }

    #[test]
    fn rejects_length_mismatch_naming_both_channels() {
        let e = Log::new(100.0, 0, vec![ch("a", 2), ch("b", 3)]).unwrap_err();
        let s = e.to_string();
        assert!(s.contains("\"a\"") && s.contains("\"b\""), "{s}");
    }

    #[test]
    fn rejects_duplicate_and_empty_names() {
        assert!(Log::new(100.0, 0, vec![ch("a", 2), ch("a", 2)]).is_err());
        assert!(Log::new(100.0, 0, vec![ch("", 2)]).is_err());
        assert!(Log::new(100.0, 0, vec![ch("truth/", 2)]).is_err());
    }

    #[test]
    fn rejects_nan_naming_channel_and_sample() {
        let mut c = ch("fork", 4);
        c.samples[2] = f64::NAN;
        let e = Log::new(100.0, 0, vec![c]).unwrap_err();
        assert!(matches!(e, Error::NonFinite { index: 2, .. }));
        assert!(e.to_string().contains("fork"));
    }

    #[test]
    fn missing_channel_lists_available() {
        let log = Log::new(100.0, 0, vec![ch("a", 1), ch("b", 1)]).unwrap();
        let e = log.samples("c").unwrap_err();
        assert_eq!(
            e.to_string(),
            "no channel \"c\" in the log (channels: a, b)"
        );
    }

    #[test]
    fn nominal_rate_snaps_to_the_simplest_consistent_rate() {
        // Exact grid written as i/1600: the estimate is 1600 to rounding; snapped exactly.
        let t: Vec<f64> = (0..16000).map(|i| i as f64 / 1600.0).collect();
        assert_eq!(nominal_rate(&t), Some(1600.0));
        // A rate with many digits is kept to 1e-12 relative.
        let r = 1_234.567_890_123;
        let t: Vec<f64> = (0..5000).map(|i| i as f64 / r).collect();
        let got = nominal_rate(&t).unwrap();
        assert!((got / r - 1.0).abs() < 1e-12, "{got}");
        // Alternating +-1 ms jitter on a 100 Hz grid: the estimate is off by 0.1 %, within
        // two standard errors, so 100 Hz.
        let t: Vec<f64> = (0..20)
            .map(|i| i as f64 * 0.01 + if i % 2 == 1 { 0.002 } else { 0.0 })
            .collect();
        assert_eq!(nominal_rate(&t), Some(100.0));
        assert_eq!(nominal_rate(&[0.0, 0.0]), None);
        assert_eq!(nominal_rate(&[0.0]), None);
    }

    #[test]
    fn groups_and_fields() {
        let log = Log::new(
            10.0,
            5,
            vec![
                ch("x", 1),
                ch("truth/N_f", 1),
                ch("y", 1),
                ch("truth/N_r", 1),
            ],
        )
        .unwrap();
        assert_eq!(log.groups(), vec![None, Some("truth")]);
        assert_eq!(log.channels()[1].field(), "N_f");
        assert_eq!(log.timestamp_ns(3), Some(5 + 300_000_000));
        assert_eq!(log.duration_s(), 0.1);
    }
}
