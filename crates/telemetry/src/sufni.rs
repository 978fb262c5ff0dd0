//! Sufni counts to travel: the AS5600 calibration methods and the leverage-ratio table.
//!
//! # Counts to sensor travel (sghctoma/sst calibration methods)
//!
//! The rotary encoder sits at a vertex of a triangle whose third side is the stroke being
//! measured; a count $c$ is the rotation $\theta = 2\pi c / 4096$ from the fully extended
//! position, where the third side has length $L_{max}$ (`max`). Both methods give the travel
//! $x = L_{max} - L(\theta)$, so $x(0) = 0$:
//!
//! - **isosceles triangle** (`as5600-isosceles-triangle`, the sensor between the unknown side
//!   and one of the two equal arms $a$): $L = 2a\cos(\beta)$ with base angle
//!   $\beta = \beta_0 + \theta$, $\beta_0 = \arccos(L_{max} / 2a)$, so
//!   $x = L_{max} - 2a\cos(\beta_0 + \theta)$; upstream evaluates counts above 1024 (a
//!   quarter turn, geometrically impossible) as 0, and so does this crate;
//! - **triangle** (`as5600-triangle`, the sensor between the known sides $a_1$, $a_2$): law
//!   of cosines with the included angle $\gamma = \gamma_0 - \theta$,
//!   $\gamma_0 = \arccos\big((a_1^2 + a_2^2 - L_{max}^2) / (2 a_1 a_2)\big)$,
//!   $x = L_{max} - \sqrt{a_1^2 + a_2^2 - 2 a_1 a_2 \cos(\gamma_0 - \theta)}$.
//!
//! Source: the method definitions `test_utils/sample_json/calibration_method/*.json` and their
//! evaluation in `gosst/internal/psst/calibration.go` of sghctoma/sst. A count just below the
//! zero position reads 4095, 4094, ... (the sensor's angle wraps); the cosine is periodic, so
//! the triangle formula gives a small negative travel there, and the clamp below makes it 0.
//!
//! # Sensor travel to wheel travel (`gosst/internal/psst/psstfile.go`, `ProcessRecording`)
//!
//! - Front: the fork travel $x_f$ along the steering axis, clamped to $[0, s_f]$ (fork stroke),
//!   projected on the vertical with the head angle $\epsilon$ from the horizontal:
//!   $w_f = x_f \sin\epsilon$, maximum $s_f \sin\epsilon$.
//! - Rear: the shock travel $x_s$, clamped to $[0, s_s]$ (shock stroke), mapped to wheel
//!   travel through the leverage ratio $R(w) = \mathrm{d}w / \mathrm{d}x_s$ given as a table
//!   of $(w_k, R_k)$. The shock travel of each row is
//!   $x_k = \int_0^{w_k} \mathrm{d}w / R(w)$ by the trapezoid rule,
//!   and $w(x_s)$ is the piecewise-linear interpolation of $(x_k, w_k)$, extended past the last
//!   row with its ratio; maximum $w(s_s)$.
//!
//! Upstream fits a cubic $w(x_s)$ to the table instead. Its current `Linkage.ProcessRawData`
//! records each row's shock travel before adding that row's increment, which pairs $w_k$ with
//! $x_{k-1}$ and gives about 1 mm of wheel travel at zero shock travel on the Sufni table; its
//! earlier `Linkage.Process` (cumulative sum of $1/R_k$, shifted by one row, so the left
//! rectangle rule with 1 mm rows) pairs them correctly, and this module agrees with that fit
//! within 0.2 mm over the whole stroke (test `agrees_with_upstream_cubic_fit`).
//!
//! All lengths here are in metres and angles in radians; [`SufniSetupConfig`] takes
//! millimetres and degrees, as Sufni's own setup pages do.
//!
//! ```
//! use telemetry::sufni::SensorCalibration;
//! let front = SensorCalibration::IsoscelesTriangle { arm_m: 0.1349375, max_m: 0.23415625 };
//! front.check()?;
//! assert_eq!(front.travel_m(0), 0.0);
//! assert!(front.travel_m(491) > 0.15);
//! # Ok::<(), telemetry::Error>(())
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::log::{Channel, Log};
use crate::sst::{FORK_COUNTS, SHOCK_COUNTS, SstRecording};

/// Log channel: fork travel along the steering axis \[m\].
pub const FORK_TRAVEL: &str = "fork_travel";
/// Log channel: front wheel travel, vertical \[m\].
pub const FRONT_WHEEL_TRAVEL: &str = "front_wheel_travel";
/// Log channel: shock (eye-to-eye) travel \[m\].
pub const SHOCK_TRAVEL: &str = "shock_travel";
/// Log channel: rear wheel travel \[m\].
pub const REAR_WHEEL_TRAVEL: &str = "rear_wheel_travel";

const TABLE_FORMAT: &str = "leverage-ratio table";

/// How an AS5600 count maps to travel of the measured stroke.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SensorCalibration {
    /// `as5600-isosceles-triangle`: two equal arms `arm_m` \[m\]; `max_m` \[m\] is the length of
    /// the third side at full extension.
    IsoscelesTriangle {
        /// Length of each of the two equal arms \[m\].
        arm_m: f64,
        /// Length of the measured side at full extension \[m\].
        max_m: f64,
    },
    /// `as5600-triangle`: the sensor between known sides `arm1_m` and `arm2_m` \[m\]; `max_m`
    /// \[m\] is the length of the third side at full extension.
    Triangle {
        /// First known side \[m\].
        arm1_m: f64,
        /// Second known side \[m\].
        arm2_m: f64,
        /// Length of the measured side at full extension \[m\].
        max_m: f64,
    },
}

fn positive(name: &'static str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name,
            value: v,
            reason: "must be finite and > 0",
        })
    }
}

impl SensorCalibration {
    /// Checks the lengths: positive, and a triangle that closes at full extension.
    pub fn check(&self) -> Result<()> {
        match *self {
            SensorCalibration::IsoscelesTriangle { arm_m, max_m } => {
                positive("arm", arm_m)?;
                positive("max", max_m)?;
                if max_m > 2.0 * arm_m {
                    return Err(Error::InvalidParameter {
                        name: "max",
                        value: max_m,
                        reason: "must be <= 2 * arm (the triangle must close)",
                    });
                }
            }
            SensorCalibration::Triangle {
                arm1_m,
                arm2_m,
                max_m,
            } => {
                positive("arm1", arm1_m)?;
                positive("arm2", arm2_m)?;
                positive("max", max_m)?;
                if max_m > arm1_m + arm2_m || max_m < (arm1_m - arm2_m).abs() {
                    return Err(Error::InvalidParameter {
                        name: "max",
                        value: max_m,
                        reason: "must lie in [|arm1 - arm2|, arm1 + arm2] (the triangle must close)",
                    });
                }
            }
        }
        Ok(())
    }

    /// Travel of the measured side for a count \[m\], before clamping (see the module docs).
    pub fn travel_m(&self, count: u16) -> f64 {
        const TO_RAD: f64 = 2.0 * std::f64::consts::PI / 4096.0;
        match *self {
            SensorCalibration::IsoscelesTriangle { arm_m, max_m } => {
                let start = (max_m / 2.0 / arm_m).acos();
                let c = if count > 1024 { 0.0 } else { f64::from(count) };
                max_m - 2.0 * arm_m * (TO_RAD * c + start).cos()
            }
            SensorCalibration::Triangle {
                arm1_m,
                arm2_m,
                max_m,
            } => {
                let sq = arm1_m * arm1_m + arm2_m * arm2_m;
                let dbl = 2.0 * arm1_m * arm2_m;
                let start = ((sq - max_m * max_m) / dbl).acos();
                let l2 = sq - dbl * (start - TO_RAD * f64::from(count)).cos();
                max_m - l2.max(0.0).sqrt()
            }
        }
    }
}

/// A leverage-ratio table: wheel travel $w_k$ \[m\] against ratio $R_k = \mathrm{d}w/\mathrm{d}x_s$,
/// with the shock travel $x_k$ \[m\] of each row integrated by the trapezoid rule.
#[derive(Debug, Clone, PartialEq)]
pub struct LeverageRatio {
    wheel_m: Vec<f64>,
    ratio: Vec<f64>,
    shock_m: Vec<f64>,
}

impl LeverageRatio {
    /// A table from wheel travels \[m\] (>= 0, strictly increasing) and ratios (finite, > 0),
    /// at least two rows. The shock travel at the first row is $w_0 / R_0$.
    pub fn new(wheel_m: Vec<f64>, ratio: Vec<f64>) -> Result<Self> {
        if wheel_m.len() != ratio.len() {
            return Err(Error::InvalidConfig(format!(
                "leverage-ratio table: {} wheel travels but {} ratios",
                wheel_m.len(),
                ratio.len()
            )));
        }
        if wheel_m.len() < 2 {
            return Err(Error::InvalidConfig(
                "leverage-ratio table: needs at least two rows".into(),
            ));
        }
        for (k, (&w, &r)) in wheel_m.iter().zip(&ratio).enumerate() {
            if !(w.is_finite() && w >= 0.0) {
                return Err(Error::InvalidConfig(format!(
                    "leverage-ratio table row {k}: wheel travel {w} must be finite and >= 0"
                )));
            }
            if !(r.is_finite() && r > 0.0) {
                return Err(Error::InvalidConfig(format!(
                    "leverage-ratio table row {k}: ratio {r} must be finite and > 0"
                )));
            }
            if k > 0 && w <= wheel_m[k - 1] {
                return Err(Error::InvalidConfig(format!(
                    "leverage-ratio table row {k}: wheel travel {w} m does not increase"
                )));
            }
        }
        let mut shock_m = Vec::with_capacity(wheel_m.len());
        shock_m.push(wheel_m[0] / ratio[0]);
        for k in 1..wheel_m.len() {
            let dw = wheel_m[k] - wheel_m[k - 1];
            shock_m.push(shock_m[k - 1] + dw * 0.5 * (1.0 / ratio[k] + 1.0 / ratio[k - 1]));
        }
        Ok(Self {
            wheel_m,
            ratio,
            shock_m,
        })
    }

    /// Parses a table as Sufni writes them: one `wheel_travel_mm,ratio` row per line (`,`,
    /// `;`, tab or spaces between), `#` comments, blank lines, and an optional header line
    /// (a first row that is not two numbers). Wheel travel in millimetres.
    pub fn parse(text: &str) -> Result<Self> {
        let mut wheel = Vec::new();
        let mut ratio = Vec::new();
        let mut offset = 0u64;
        let mut seen_row = false;
        for (i, raw) in text.split_inclusive('\n').enumerate() {
            let line_offset = offset;
            offset += raw.len() as u64;
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let fields: Vec<&str> = line
                .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
                .filter(|f| !f.is_empty())
                .collect();
            let err = |reason: String| Error::Table {
                file: None,
                format: TABLE_FORMAT,
                line: i as u64 + 1,
                column: None,
                offset: line_offset,
                reason,
            };
            let parsed = (fields.len() == 2)
                .then(|| (fields[0].parse::<f64>(), fields[1].parse::<f64>()))
                .and_then(|(a, b)| a.ok().zip(b.ok()));
            match parsed {
                Some((w, r)) => {
                    if !(w.is_finite() && w >= 0.0 && r.is_finite() && r > 0.0) {
                        return Err(err(format!(
                            "row ({w}, {r}): wheel travel must be >= 0 and ratio > 0"
                        )));
                    }
                    if let Some(&prev) = wheel.last()
                        && w / 1000.0 <= prev
                    {
                        return Err(err(format!(
                            "wheel travel {w} mm does not increase (previous {} mm)",
                            prev * 1e3
                        )));
                    }
                    wheel.push(w / 1000.0);
                    ratio.push(r);
                    seen_row = true;
                }
                None if !seen_row && wheel.is_empty() => {
                    // A header line; only one is allowed, before any row.
                    seen_row = true;
                }
                None => {
                    return Err(err(format!(
                        "expected two numbers (wheel travel [mm], ratio), got {line:?}"
                    )));
                }
            }
        }
        if wheel.len() < 2 {
            return Err(Error::Table {
                file: None,
                format: TABLE_FORMAT,
                line: text.lines().count() as u64,
                column: None,
                offset,
                reason: format!("needs at least two rows, found {}", wheel.len()),
            });
        }
        Self::new(wheel, ratio)
    }

    /// Reads and parses the table at `path` (see [`LeverageRatio::parse`]).
    pub fn from_path(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::parse(&text).map_err(|e| e.in_file(path))
    }

    /// Wheel travels of the rows \[m\].
    pub fn wheel_m(&self) -> &[f64] {
        &self.wheel_m
    }

    /// Leverage ratios of the rows.
    pub fn ratio(&self) -> &[f64] {
        &self.ratio
    }

    /// Shock travels of the rows \[m\] (trapezoid integral of $1/R$).
    pub fn shock_m(&self) -> &[f64] {
        &self.shock_m
    }

    /// `Err` unless the table reaches the shock stroke `stroke_m` it is used over to within
    /// 5 % (beyond its last row the wheel travel is extrapolated with the last ratio;
    /// Sufni's own table stops at 63.7 of 65 mm, 98 %).
    pub fn check_covers(&self, stroke_m: f64) -> Result<()> {
        let covered = self.shock_m.last().copied().unwrap_or(0.0);
        if covered < 0.95 * stroke_m {
            return Err(Error::InvalidConfig(format!(
                "sufni.leverage_ratio_file: the table covers shock travel up to {:.1} mm, the \
                 shock stroke is {:.1} mm (more than 5 % beyond the table; extend the table or \
                 set rear_travel = \"shock\")",
                1e3 * covered,
                1e3 * stroke_m
            )));
        }
        Ok(())
    }

    /// Wheel travel for a shock travel \[m\]: piecewise linear through the rows, extended
    /// beyond them with the first and last ratio.
    pub fn wheel_travel_m(&self, shock_m: f64) -> f64 {
        let n = self.shock_m.len();
        if shock_m <= self.shock_m[0] {
            return self.wheel_m[0] + (shock_m - self.shock_m[0]) * self.ratio[0];
        }
        if shock_m >= self.shock_m[n - 1] {
            return self.wheel_m[n - 1] + (shock_m - self.shock_m[n - 1]) * self.ratio[n - 1];
        }
        let k = self.shock_m.partition_point(|&x| x <= shock_m); // 1..n-1
        let (x0, x1) = (self.shock_m[k - 1], self.shock_m[k]);
        let (w0, w1) = (self.wheel_m[k - 1], self.wheel_m[k]);
        w0 + (shock_m - x0) / (x1 - x0) * (w1 - w0)
    }
}

/// A bike's Sufni setup in SI units: calibrations, head angle, strokes and linkage.
#[derive(Debug, Clone, PartialEq)]
pub struct SufniSetup {
    /// Fork sensor calibration, `None` to keep only the fork counts.
    pub front: Option<SensorCalibration>,
    /// Shock sensor calibration, `None` to keep only the shock counts.
    pub rear: Option<SensorCalibration>,
    /// Head angle from the horizontal \[rad\] (63.5 deg is 1.108 rad).
    pub head_angle_rad: f64,
    /// Fork stroke along the steering axis \[m\].
    pub fork_stroke_m: f64,
    /// Shock stroke \[m\].
    pub shock_stroke_m: f64,
    /// Leverage-ratio table; without it the log has shock travel but no rear wheel travel.
    pub linkage: Option<LeverageRatio>,
}

impl SufniSetup {
    /// Checks the calibrations, the head angle (in $(0, \pi/2]$) and the strokes (> 0).
    pub fn check(&self) -> Result<()> {
        if let Some(c) = &self.front {
            c.check()?;
        }
        if let Some(c) = &self.rear {
            c.check()?;
        }
        let h = self.head_angle_rad;
        if !(h.is_finite() && h > 0.0 && h <= std::f64::consts::FRAC_PI_2) {
            return Err(Error::InvalidParameter {
                name: "head_angle",
                value: h,
                reason: "must lie in (0, 90] deg",
            });
        }
        positive("fork_stroke", self.fork_stroke_m)?;
        positive("shock_stroke", self.shock_stroke_m)?;
        Ok(())
    }

    /// The suspension travels an SST log of this setup holds, as `(name, channel, stroke
    /// [m])`: `("front", "fork_travel", fork stroke)` with a front calibration and
    /// `("rear", "shock_travel", shock stroke)` with a rear one, each when `log` has the
    /// channel (what a tuner report analyses by default).
    pub fn travel_channels(&self, log: &Log) -> Vec<(&'static str, &'static str, f64)> {
        let mut out = Vec::with_capacity(2);
        if self.front.is_some() && log.channel(FORK_TRAVEL).is_some() {
            out.push(("front", FORK_TRAVEL, self.fork_stroke_m));
        }
        if self.rear.is_some() && log.channel(SHOCK_TRAVEL).is_some() {
            out.push(("rear", SHOCK_TRAVEL, self.shock_stroke_m));
        }
        out
    }

    /// Maximum front wheel travel $s_f \sin\epsilon$ \[m\].
    pub fn max_front_wheel_travel_m(&self) -> f64 {
        self.fork_stroke_m * self.head_angle_rad.sin()
    }

    /// Maximum rear wheel travel $w(s_s)$ \[m\], `None` without a linkage.
    pub fn max_rear_wheel_travel_m(&self) -> Option<f64> {
        self.linkage
            .as_ref()
            .map(|l| l.wheel_travel_m(self.shock_stroke_m))
    }
}

/// Travel for every possible count, clamped to `[0, stroke]`.
fn lut(cal: &SensorCalibration, stroke: f64, map: impl Fn(f64) -> f64) -> Vec<f64> {
    (0..4096u16)
        .map(|c| map(cal.travel_m(c).clamp(0.0, stroke)))
        .collect()
}

fn apply(counts: &[u16], table: &[f64]) -> Vec<f64> {
    // Counts are <= 4095 by construction of `SstRecording`; `get` keeps this panic-free.
    counts
        .iter()
        .map(|&c| table.get(usize::from(c)).copied().unwrap_or(f64::NAN))
        .collect()
}

impl SstRecording {
    /// A log of counts and travels: `fork_counts` \[count\], `fork_travel` \[m\],
    /// `front_wheel_travel` \[m\], `shock_counts` \[count\], `shock_travel` \[m\],
    /// `rear_wheel_travel` \[m\], each where the sensor, its calibration (and for the rear
    /// wheel the linkage) are present. Metadata: `source`, `sst.version`,
    /// `front_wheel_travel.max_m`, `rear_wheel_travel.max_m`.
    ///
    /// Travel is computed once per possible count (4096 values) and looked up per sample.
    pub fn to_log(&self, setup: &SufniSetup) -> Result<Log> {
        self.to_log_channels(setup, |_| true)
    }

    /// [`SstRecording::to_log`] with only the channels `keep` accepts (by name; the
    /// metadata is the same): a one-hour 1 kHz log's six channels are 173 MB, and the
    /// telemetry kind analyses two of them (issue 21, "Speed").
    pub fn to_log_channels(&self, setup: &SufniSetup, keep: impl Fn(&str) -> bool) -> Result<Log> {
        setup.check()?;
        let mut channels = Vec::with_capacity(6);
        let mut metadata = BTreeMap::from([
            ("source".to_string(), "sufni-sst".to_string()),
            ("sst.version".to_string(), "3".to_string()),
        ]);
        let as_f64 = |c: &[u16]| c.iter().map(|&v| f64::from(v)).collect::<Vec<f64>>();
        let mut push = |name: &str, unit: &str, samples: &dyn Fn() -> Vec<f64>| {
            if keep(name) {
                channels.push(Channel::new(name, unit, samples()));
            }
        };
        if let Some(counts) = self.fork() {
            push(FORK_COUNTS, "count", &|| as_f64(counts));
            if let Some(cal) = &setup.front {
                let sin_head = setup.head_angle_rad.sin();
                let stroke = lut(cal, setup.fork_stroke_m, |x| x);
                let wheel: Vec<f64> = stroke.iter().map(|x| x * sin_head).collect();
                push(FORK_TRAVEL, "m", &|| apply(counts, &stroke));
                push(FRONT_WHEEL_TRAVEL, "m", &|| apply(counts, &wheel));
                metadata.insert(
                    format!("{FRONT_WHEEL_TRAVEL}.max_m"),
                    format!("{:?}", setup.max_front_wheel_travel_m()),
                );
            }
        }
        if let Some(counts) = self.shock() {
            push(SHOCK_COUNTS, "count", &|| as_f64(counts));
            if let Some(cal) = &setup.rear {
                let stroke = lut(cal, setup.shock_stroke_m, |x| x);
                push(SHOCK_TRAVEL, "m", &|| apply(counts, &stroke));
                if let (Some(linkage), Some(max)) =
                    (&setup.linkage, setup.max_rear_wheel_travel_m())
                {
                    let wheel: Vec<f64> = stroke
                        .iter()
                        .map(|&x| linkage.wheel_travel_m(x).clamp(0.0, max))
                        .collect();
                    push(REAR_WHEEL_TRAVEL, "m", &|| apply(counts, &wheel));
                    metadata.insert(format!("{REAR_WHEEL_TRAVEL}.max_m"), format!("{max:?}"));
                }
            }
        }
        let mut log = Log::new(
            f64::from(self.sample_rate_hz()),
            self.start_time_ns(),
            channels,
        )?;
        log.metadata = metadata;
        Ok(log)
    }
}

/// Calibration method of a sensor, as in a config file (lengths in millimetres).
///
/// ```toml
/// method = "as5600-isosceles-triangle"
/// arm_mm = 134.9375
/// max_mm = 234.15625
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", deny_unknown_fields)]
pub enum CalibrationConfig {
    /// See [`SensorCalibration::IsoscelesTriangle`].
    #[serde(rename = "as5600-isosceles-triangle")]
    IsoscelesTriangle {
        /// Arm length \[mm\].
        arm_mm: f64,
        /// Measured side at full extension \[mm\].
        max_mm: f64,
    },
    /// See [`SensorCalibration::Triangle`].
    #[serde(rename = "as5600-triangle")]
    Triangle {
        /// First known side \[mm\].
        arm1_mm: f64,
        /// Second known side \[mm\].
        arm2_mm: f64,
        /// Measured side at full extension \[mm\].
        max_mm: f64,
    },
}

impl CalibrationConfig {
    /// The calibration in metres, checked.
    pub fn check(&self) -> Result<SensorCalibration> {
        let c = match *self {
            CalibrationConfig::IsoscelesTriangle { arm_mm, max_mm } => {
                SensorCalibration::IsoscelesTriangle {
                    arm_m: arm_mm / 1000.0,
                    max_m: max_mm / 1000.0,
                }
            }
            CalibrationConfig::Triangle {
                arm1_mm,
                arm2_mm,
                max_mm,
            } => SensorCalibration::Triangle {
                arm1_m: arm1_mm / 1000.0,
                arm2_m: arm2_mm / 1000.0,
                max_m: max_mm / 1000.0,
            },
        };
        c.check()?;
        Ok(c)
    }
}

/// A Sufni setup as written in a config file: millimetres and degrees, as Sufni's setup
/// pages give them; [`SufniSetupConfig::check`] turns it into a [`SufniSetup`].
///
/// ```toml
/// head_angle_deg = 63.5
/// fork_stroke_mm = 180.0
/// shock_stroke_mm = 65.0
/// leverage_ratio_file = "linkage.txt"   # relative to the config's directory
/// front = { method = "as5600-isosceles-triangle", arm_mm = 134.9375, max_mm = 234.15625 }
/// rear = { method = "as5600-triangle", arm1_mm = 98.9, arm2_mm = 202.8, max_mm = 230.0 }
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SufniSetupConfig {
    /// Fork sensor calibration (default: none, counts only).
    #[serde(default)]
    pub front: Option<CalibrationConfig>,
    /// Shock sensor calibration (default: none, counts only).
    #[serde(default)]
    pub rear: Option<CalibrationConfig>,
    /// Head angle from the horizontal \[deg\].
    pub head_angle_deg: f64,
    /// Fork stroke \[mm\].
    pub fork_stroke_mm: f64,
    /// Shock stroke \[mm\].
    pub shock_stroke_mm: f64,
    /// Leverage-ratio table file (see [`LeverageRatio::parse`]), relative paths from the
    /// config's directory (default: none, no rear wheel travel).
    #[serde(default)]
    pub leverage_ratio_file: Option<PathBuf>,
}

impl SufniSetupConfig {
    /// Converts to SI, reads the leverage-ratio table (relative to `base_dir`) and checks.
    pub fn check(&self, base_dir: &Path) -> Result<SufniSetup> {
        let linkage = match &self.leverage_ratio_file {
            Some(p) => Some(LeverageRatio::from_path(&base_dir.join(p))?),
            None => None,
        };
        let setup = SufniSetup {
            front: self.front.as_ref().map(|c| c.check()).transpose()?,
            rear: self.rear.as_ref().map(|c| c.check()).transpose()?,
            head_angle_rad: self.head_angle_deg.to_radians(),
            fork_stroke_m: self.fork_stroke_mm / 1000.0,
            shock_stroke_m: self.shock_stroke_mm / 1000.0,
            linkage,
        };
        setup.check()?;
        Ok(setup)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const ISO: SensorCalibration = SensorCalibration::IsoscelesTriangle {
        arm_m: 0.1349375,
        max_m: 0.23415625,
    };
    const TRI: SensorCalibration = SensorCalibration::Triangle {
        arm1_m: 0.0989,
        arm2_m: 0.2028,
        max_m: 0.230,
    };

    fn theta(c: u16) -> f64 {
        2.0 * std::f64::consts::PI * f64::from(c) / 4096.0
    }

    /// Isosceles triangle built from coordinates: the sensor at the origin, the base along
    /// +x, an arm of length a at base angle beta; the apex is (a cos beta, a sin beta) and the
    /// base's other end is where the second arm (also a) meets the x axis: x = 2 a cos beta.
    fn iso_by_coordinates(a: f64, max: f64, th: f64) -> f64 {
        let beta0 = (max / (2.0 * a)).acos();
        let beta = beta0 + th;
        let apex = (a * beta.cos(), a * beta.sin());
        // Other base end: on the x axis at distance a from the apex (the far root).
        let end_x = apex.0 + (a * a - apex.1 * apex.1).sqrt();
        max - end_x
    }

    /// Triangle from coordinates: sensor at the origin, arm1 along +x, arm2 at the included
    /// angle gamma; the measured side is the distance between the arm ends.
    fn tri_by_coordinates(a1: f64, a2: f64, max: f64, th: f64) -> f64 {
        let gamma0 = ((a1 * a1 + a2 * a2 - max * max) / (2.0 * a1 * a2)).acos();
        let g = gamma0 - th;
        let p1 = (a1, 0.0);
        let p2 = (a2 * g.cos(), a2 * g.sin());
        max - ((p1.0 - p2.0).powi(2) + (p1.1 - p2.1).powi(2)).sqrt()
    }

    #[test]
    fn both_methods_read_zero_at_count_zero() {
        // x(0) = L_max - L_max; rounding of acos/cos leaves at most a few ulps of 0.23 m.
        assert!(ISO.travel_m(0).abs() < 1e-15);
        assert!(TRI.travel_m(0).abs() < 1e-15);
    }

    #[test]
    fn formulas_match_coordinate_geometry() {
        // Independent construction of the same triangles, for base angles below 90 deg (counts
        // up to 680; beyond, the isosceles formula leaves the geometry); agreement to 1e-12 m (the
        // coordinate form loses a few digits in the sqrt of a difference).
        for c in [1u16, 10, 100, 362, 491, 600, 680] {
            let (a, m) = (0.1349375, 0.23415625);
            assert!((ISO.travel_m(c) - iso_by_coordinates(a, m, theta(c))).abs() < 1e-12);
            let t = tri_by_coordinates(0.0989, 0.2028, 0.230, theta(c));
            assert!((TRI.travel_m(c) - t).abs() < 1e-12, "{c}");
        }
    }

    #[test]
    fn known_values_on_the_clash_setup() {
        // Hand evaluation of the upstream expressions (Python, math module) with the
        // notes.txt inputs in mm: isosceles(491) = 155.10805417704 mm,
        // triangle(362) = 52.57698711762 mm. Tolerance 1e-9 mm: double rounding only.
        assert!((ISO.travel_m(491) * 1e3 - 155.1080541770424).abs() < 1e-9);
        assert!((TRI.travel_m(362) * 1e3 - 52.57698711762009).abs() < 1e-9);
    }

    #[test]
    fn isosceles_counts_past_a_quarter_turn_read_zero_as_upstream() {
        assert_eq!(ISO.travel_m(1025), ISO.travel_m(0));
        assert_eq!(ISO.travel_m(4095), ISO.travel_m(0));
        assert!(ISO.travel_m(1024) > 0.0);
    }

    #[test]
    fn triangle_wraps_below_zero_to_small_negative_travel() {
        // 4095 is one count below the zero position: travel = -(travel at +1 count) to first
        // order; the two differ by the curvature term only (< 1e-6 m here).
        let below = TRI.travel_m(4095);
        let above = TRI.travel_m(1);
        assert!(below < 0.0 && above > 0.0);
        assert!((below + above).abs() < 1e-6);
    }

    #[test]
    fn calibration_checks() {
        let bad = [
            SensorCalibration::IsoscelesTriangle {
                arm_m: 0.1,
                max_m: 0.21,
            },
            SensorCalibration::IsoscelesTriangle {
                arm_m: -0.1,
                max_m: 0.1,
            },
            SensorCalibration::Triangle {
                arm1_m: 0.1,
                arm2_m: 0.2,
                max_m: 0.31,
            },
            SensorCalibration::Triangle {
                arm1_m: 0.1,
                arm2_m: 0.3,
                max_m: 0.15,
            },
            SensorCalibration::Triangle {
                arm1_m: f64::NAN,
                arm2_m: 0.3,
                max_m: 0.15,
            },
        ];
        for c in bad {
            assert!(c.check().is_err(), "{c:?}");
        }
        ISO.check().unwrap();
        TRI.check().unwrap();
    }

    fn table() -> LeverageRatio {
        // A linear ratio R(w) = 3 - w/100 (w in mm) on 0..100 mm.
        let w: Vec<f64> = (0..=100).map(|k| f64::from(k) * 1e-3).collect();
        let r: Vec<f64> = (0..=100).map(|k| 3.0 - f64::from(k) / 100.0).collect();
        LeverageRatio::new(w, r).unwrap()
    }

    #[test]
    fn shock_travel_integrates_the_inverse_ratio() {
        // For R(w) = 3 - 10 w (w in m), x(w) = -0.1 ln(1 - w/0.3) exactly. The trapezoid
        // rule with rows h = 1 mm apart overestimates the integral of the convex f = 1/R by
        // (h^2/12) (f'(w) - f'(0)) to leading order, f' = 10/(3 - 10 w)^2: 1.16e-7 m at the
        // last row. Bound: that leading term plus 5 %, and the error must be >= 0.
        let t = table();
        for (k, &w) in t.wheel_m().iter().enumerate() {
            let exact = -0.1 * (1.0 - w / 0.3).ln();
            let fp = |w: f64| 10.0 / (3.0 - 10.0 * w).powi(2);
            let lead = 1e-6 / 12.0 * (fp(w) - fp(0.0));
            let err = t.shock_m()[k] - exact;
            assert!(
                err >= -1e-16 && err <= 1.05 * lead + 1e-16,
                "{k}: {err} vs {lead}"
            );
        }
    }

    #[test]
    fn wheel_travel_inverts_the_table_and_extends_it() {
        let t = table();
        for (k, &x) in t.shock_m().iter().enumerate() {
            assert!((t.wheel_travel_m(x) - t.wheel_m()[k]).abs() < 1e-15);
        }
        let last = *t.shock_m().last().unwrap();
        assert!((t.wheel_travel_m(last + 0.001) - (0.1 + 0.001 * 2.0)).abs() < 1e-15);
        assert!((t.wheel_travel_m(-0.001) + 0.003).abs() < 1e-15);
    }

    proptest! {
        #[test]
        fn wheel_travel_is_monotone(a in -0.01f64..0.08, b in -0.01f64..0.08) {
            let t = table();
            let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
            prop_assert!(t.wheel_travel_m(lo) <= t.wheel_travel_m(hi));
        }

        #[test]
        fn travel_lies_in_the_stroke_after_clamping(c in 0u16..4096) {
            for cal in [ISO, TRI] {
                let x = cal.travel_m(c);
                prop_assert!(x.is_finite());
                let y = x.clamp(0.0, 0.065);
                prop_assert!((0.0..=0.065).contains(&y));
            }
        }
    }

    #[test]
    fn parse_accepts_sufni_layouts() {
        let a = LeverageRatio::parse("# comment\n0,3.18\n1,3.173\n2,3.165\n").unwrap();
        let b = LeverageRatio::parse("Wheel_T;Leverage_R\n0;3.18\n1;3.173\r\n2;3.165").unwrap();
        assert_eq!(a, b);
        assert_eq!(a.wheel_m(), &[0.0, 0.001, 0.002]);
    }

    #[test]
    fn parse_errors_name_the_line() {
        let e = LeverageRatio::parse("0,3.1\n1,x\n").unwrap_err();
        assert!(
            matches!(
                e,
                Error::Table {
                    line: 2,
                    offset: 6,
                    ..
                }
            ),
            "{e}"
        );
        let e = LeverageRatio::parse("0,3.1\n1,3.0\n1,2.9\n").unwrap_err();
        assert!(matches!(e, Error::Table { line: 3, .. }), "{e}");
        let e = LeverageRatio::parse("0,3.1\n1,-2\n").unwrap_err();
        assert!(matches!(e, Error::Table { line: 2, .. }), "{e}");
        let e = LeverageRatio::parse("w,r\n0,3\n").unwrap_err();
        assert!(e.to_string().contains("at least two rows"), "{e}");
        assert!(LeverageRatio::parse("h1\nh2\n0,3\n1,3\n").is_err());
    }

    #[test]
    fn setup_config_from_toml_and_its_checks() {
        let text = r#"
            head_angle_deg = 63.5
            fork_stroke_mm = 180.0
            shock_stroke_mm = 65.0
            front = { method = "as5600-isosceles-triangle", arm_mm = 134.9375, max_mm = 234.15625 }
            rear = { method = "as5600-triangle", arm1_mm = 98.9, arm2_mm = 202.8, max_mm = 230.0 }
        "#;
        let cfg: SufniSetupConfig = toml::from_str(text).unwrap();
        let setup = cfg.check(Path::new(".")).unwrap();
        assert_eq!(setup.front, Some(ISO));
        assert!((setup.max_front_wheel_travel_m() - 0.16108818508836453).abs() < 1e-15);
        assert!(setup.max_rear_wheel_travel_m().is_none());

        let unknown = format!("{text}\nbogus = 1\n");
        assert!(toml::from_str::<SufniSetupConfig>(&unknown).is_err());
        let bad_method = text.replace("as5600-triangle", "as5600-square");
        assert!(toml::from_str::<SufniSetupConfig>(&bad_method).is_err());
        let bad_key = text.replace("arm1_mm", "arm_one_mm");
        assert!(toml::from_str::<SufniSetupConfig>(&bad_key).is_err());

        let mut c = cfg.clone();
        c.head_angle_deg = 95.0;
        assert!(c.check(Path::new(".")).is_err());
        let mut c = cfg.clone();
        c.shock_stroke_mm = 0.0;
        assert!(c.check(Path::new(".")).is_err());
        let mut c = cfg;
        c.leverage_ratio_file = Some("no-such-table.txt".into());
        assert!(matches!(c.check(Path::new(".")), Err(Error::Io { .. })));
    }

    #[test]
    fn to_log_applies_clamps_and_channel_order() {
        let setup = SufniSetup {
            front: Some(ISO),
            rear: Some(TRI),
            head_angle_rad: 63.5f64.to_radians(),
            fork_stroke_m: 0.180,
            shock_stroke_m: 0.065,
            linkage: Some(table()),
        };
        let rec =
            SstRecording::from_counts(1000, 0, Some(vec![0, 491, 1024]), Some(vec![4095, 362, 0]))
                .unwrap();
        let log = rec.to_log(&setup).unwrap();
        let names: Vec<&str> = log.channels().iter().map(|c| c.name.as_str()).collect();
        assert_eq!(
            names,
            [
                FORK_COUNTS,
                FORK_TRAVEL,
                FRONT_WHEEL_TRAVEL,
                SHOCK_COUNTS,
                SHOCK_TRAVEL,
                REAR_WHEEL_TRAVEL
            ]
        );
        let fork = log.samples(FORK_TRAVEL).unwrap();
        assert_eq!(fork[1], ISO.travel_m(491));
        // count 1024 is a quarter turn: far past the 180 mm stroke, clamped to it.
        assert_eq!(fork[2], 0.180);
        let front = log.samples(FRONT_WHEEL_TRAVEL).unwrap();
        assert_eq!(front[1], fork[1] * 63.5f64.to_radians().sin());
        let shock = log.samples(SHOCK_TRAVEL).unwrap();
        assert_eq!(shock[0], 0.0); // 4095: just below zero, clamped
        let rear = log.samples(REAR_WHEEL_TRAVEL).unwrap();
        assert_eq!(rear[1], table().wheel_travel_m(shock[1]));
        assert!(log.metadata.contains_key("rear_wheel_travel.max_m"));
        // only the channels asked for, the same samples and metadata
        let two = rec
            .to_log_channels(&setup, |n| n == FORK_TRAVEL || n == REAR_WHEEL_TRAVEL)
            .unwrap();
        let names: Vec<&str> = two.channels().iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, [FORK_TRAVEL, REAR_WHEEL_TRAVEL]);
        assert_eq!(two.samples(FORK_TRAVEL).unwrap(), fork);
        assert_eq!(two.samples(REAR_WHEEL_TRAVEL).unwrap(), rear);
        assert_eq!(two.metadata, log.metadata);
        assert_eq!(
            (two.sample_rate_hz(), two.start_time_ns(), two.len()),
            (log.sample_rate_hz(), log.start_time_ns(), log.len())
        );
    }
}
