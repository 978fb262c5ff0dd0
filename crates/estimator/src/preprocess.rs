//! Preprocessing of thesis 3.3.1 (Tables 3.3.3, 3.3.5, 3.3.6): from raw sensor channels to
//! the fifteen kinematic inputs of the estimator ($q$, $\dot q$, $\ddot q$ and the wheel
//! spin accelerations).
//!
//! # Sensors ([`SensorId`], Table 3.3.3)
//!
//! The sensors and their conventions are those of `bike-planar`'s virtual sensors
//! ([`bike_planar::sensors`], whose module docs hold the table): accelerometers give the
//! **specific force** $f = n\cdot(a_P - g\hat z)$ along their axis $n$ (z down; the
//! kinematic acceleration is $f + g\\,\hat z\cdot n$), at the positions of a
//! [`SensorLayout`] (seat IMU $a_1, \gamma_2, v_3$; steering head $a_4$ along $z_3$ and
//! $a_7$ along the fork axis; tail $a_5$; fork lower leg $a_8$; shock mounts $a_{10}$,
//! $a_{11}$ along the shock); $l_6 = z_f$; $l_9$ the shock travel of the strut between
//! its mounts; $v_3$ the horizontal speed of the seat point; $\omega_{12}, \omega_{13}$
//! the wheel spins relative to fork and swingarm. A user's own log is mapped onto these
//! with a channel map (CLI kind `estimate`).
//!
//! # Steps (both sets)
//!
//! 1. every sensor through the lowpass FIR (pass 20 Hz, stop 40 Hz, Kaiser design of
//!    [`core_math::signal::design`]);
//! 2. algebraic combinations (below);
//! 3. derivatives by the FIR differentiator (same band edges) applied to the lowpassed
//!    signal, integrals by the leaky integrators $H_1 = T/(1 + a z^{-1})$, $H_2 = H_1^2$,
//!    $a = -0.99$, with the sample period $T$ written in (thesis-notes erratum 7:
//!    $y\[n\] = T x\[n\] + 0.99\\,y\[n-1\]$, so a constant integrates to $100\\,T$ times itself);
//! 4. per-lap mean correction: accelerations and integrated velocities to zero mean, the
//!    minimal set's integrated displacements to their static compressions, negative
//!    displacements of the minimal set clipped to zero.
//!
//! **Batch** ([`Preprocessor::run`]): the FIRs are applied delay-compensated
//! ([`core_math::signal::Fir::filter_aligned`]): every output is aligned with the input.
//! The leaky integrators are causal by nature (their phase is the integration); they have
//! no pure delay to remove. **Streaming** ([`Streamer`]): the same chain with causal FIRs;
//! every path is delayed to the latency of the longest one, lowpass plus differentiator,
//! $D = (N_{lp} - 1)/2 + (N_d - 1)/2$ samples ([`Streamer::latency_samples`]; 314 samples,
//! 0.196 s, with the thesis filters at 1600 Hz); the per-lap means are replaced by exponentially weighted
//! running means with time constant [`PreprocessConfig::running_mean_s`].
//!
//! # Redundant set (Table 3.3.5)
//!
//! With $d = r_4 - r_5$ (head minus tail, chassis frame) and the rigid-chassis relations
//! of the sensors: $\ddot\mu = -(a_4 - a_5 + \dot\mu^2 d_z)/d_x$ (the thesis'
//! $(a_4 - a_5)/l_{st}$ with the sign of these axes and the centripetal term; $\dot\mu$
//! from one pass of the integrator), $\dot\mu = \int\ddot\mu$; $\mu = \gamma_2$;
//! $\dot x_s = v_3 - \dot\mu\\, o_z$ (the seat point's speed moved to the centre of mass,
//! $o$ the seat offset in ground axes), $\ddot x_s = \frac{d\dot x_s}{dt}$; the centre of
//! mass' $z_3$ acceleration $a_1 + g\cos\mu + p_x\ddot\mu + p_z\dot\mu^2$ ($p$ the seat
//! position) and $\ddot z_s = (a_{z3} - \ddot x_s\sin\mu)/\cos\mu$ (the thesis takes
//! $a_1$ as $\ddot z_s$), $\dot z_s = \int\ddot z_s$; $z_f = l_6$,
//! $\dot z_f = \frac{dl_6}{dt}$, $\ddot z_f = a_7 - a_8 - \dot\mu^2 (L - z_f)$ ($L$ the
//! head-to-axle length); the rear, with the inverse linkage polynomial $\alpha_r(l_9)$
//! (eq. 3.3.3, fitted to [`Sensors::shock_travel`]): $\alpha_r = \alpha_r(l_9)$,
//! $\dot\alpha_r = \alpha_r'\\,\frac{dl_9}{dt}$, $\ddot\alpha_r = \alpha_r''\dot l_9^2 +
//! \alpha_r'\ddot l_9$ (eq. 3.3.4) with $\ddot l_9 = a_{10} - a_{11} - v_\perp^2/L_s$
//! (the strut's centripetal part, from the mounts' relative velocity); wheel spin
//! accelerations $\frac{d\omega_{12}}{dt}$, $\frac{d\omega_{13}}{dt}$.
//!
//! # Minimal set (Table 3.3.6)
//!
//! $\mu$ and $\dot x_s$, $\ddot x_s$ as above; the two chassis accelerometers $a_7$ (fork
//! axis, steering head) and $a_{10}$ (shock axis at its static angle, upper mount) give two
//! linear equations in $\ddot z_s$ and $\ddot\mu$ for a rigid chassis
//! ($n\cdot a_P = n\cdot(a_c + \ddot\mu K p - \dot\mu^2 p)$), solved exactly given
//! $\ddot x_s$ and $\dot\mu$ (two passes). The thesis' $(a_7 c_\epsilon + a_{10}
//! c_\rho)/2$ and $(a_7 c_\epsilon - a_{10} c_\rho)/l_{st}$ are the special case of
//! points symmetric about the centre of mass with the tangential parts neglected.
//! $\ddot z_f = -(a_8 + g\cos(\mu + \epsilon))$ - the wheel's acceleration in place of the
//! relative one, as the thesis does - $\dot z_f = \int$, $z_f = \iint$;
//! $\ddot l_9 = -(a_{11} + g\\,\hat z\cdot e_s)$, $\dot l_9 = \int$, $l_9 = \iint$, then
//! $\alpha_r$ and its rates by eq. 3.3.3-3.3.4; wheel spin accelerations
//! $\frac{d(\dot x_s/R)}{dt}$ (pure rolling).
//!
//! $x_s$ and $z_s$ do not enter $b_1$ (translation invariance): $x_s$ is the running
//! integral of $\dot x_s$, $z_s$ is 0.
//!
//! ```
//! use bike_planar::{params::BikeConfig, kinematics::Q, sensors::{Sensors, SensorLayout}};
//! use estimator::SensorId;
//! use estimator::preprocess::{Preprocessor, PreprocessConfig, SensorData};
//! let bike = BikeConfig::default().check().unwrap();
//! // a bike at rest in its nominal attitude: the ideal readings, held for 2 s
//! let r = Sensors::new(&bike, &SensorLayout::default()).unwrap()
//!     .measure(&Q::zeros(), &Q::zeros(), &Q::zeros(), [0.0; 2]);
//! let n = 3200;
//! let mut d = SensorData::new(1600.0, n);
//! for (k, s) in SensorId::ALL.into_iter().enumerate() {
//!     d.set(s, vec![r.0[k]; n]).unwrap();
//! }
//! let p = Preprocessor::new(&PreprocessConfig::default(), &bike).unwrap();
//! let m = p.run(&d).unwrap();
//! assert!(m.motion[1600].q[3].abs() < 1e-12);            // z_f = l_6 = 0
//! assert!(m.motion[1600].qdd.iter().all(|a| a.abs() < 1e-9)); // gravity removed
//! ```

use bike_planar::kinematics::Q;
use bike_planar::params::Bike;
use bike_planar::sensors::{SensorId, SensorLayout, Sensors};
use core_math::linalg::{Polynomial, polyfit};
use core_math::signal::{
    AnalogBiquad, DifferentiatorSpec, Fir, FirStream, LeakyIntegrator, LowpassSpec, Sos, SosStream,
    design,
};
use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// The two sensor layouts of thesis 3.3.1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SensorSet {
    /// Thirteen sensors, Table 3.3.5.
    #[default]
    Redundant,
    /// Six sensors, Table 3.3.6.
    Minimal,
}

impl SensorSet {
    /// Whether `sensor` belongs to the set ([`SensorId::REDUNDANT`], [`SensorId::MINIMAL`]).
    pub fn contains(self, sensor: SensorId) -> bool {
        match self {
            SensorSet::Redundant => true,
            SensorSet::Minimal => sensor.in_minimal_set(),
        }
    }
}

/// Raw sensor channels in SI units, uniformly sampled.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorData {
    sample_rate_hz: f64,
    len: usize,
    channels: [Option<Vec<f64>>; 13],
}

impl SensorData {
    /// Empty data of `len` samples at `sample_rate_hz` \[Hz\].
    pub fn new(sample_rate_hz: f64, len: usize) -> Self {
        Self {
            sample_rate_hz,
            len,
            channels: Default::default(),
        }
    }

    /// Sets a channel (SI units, [`SensorId::unit`]); `Err` if the length differs.
    pub fn set(&mut self, sensor: SensorId, samples: Vec<f64>) -> Result<()> {
        if samples.len() != self.len {
            return Err(Error::Input(format!(
                "sensor {}: {} samples, the log has {}",
                sensor.symbol(),
                samples.len(),
                self.len
            )));
        }
        self.channels[sensor as usize] = Some(samples);
        Ok(())
    }

    /// The channel of `sensor`, if present.
    pub fn get(&self, sensor: SensorId) -> Option<&[f64]> {
        self.channels[sensor as usize].as_deref()
    }

    /// Sample rate \[Hz\].
    pub fn sample_rate_hz(&self) -> f64 {
        self.sample_rate_hz
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Repairs non-finite samples by linear interpolation between the finite neighbours,
    /// for runs of at most `max_gap` samples; returns the number of samples repaired per
    /// sensor. `Err` naming the sensor and first sample of a longer run, of a run at either
    /// end, or of a channel without any finite sample.
    pub fn repair_gaps(&mut self, max_gap: usize) -> Result<Vec<(SensorId, usize)>> {
        let mut report = Vec::new();
        for s in SensorId::ALL {
            let Some(x) = self.channels[s as usize].as_mut() else {
                continue;
            };
            let mut repaired = 0;
            let mut i = 0;
            while i < x.len() {
                if x[i].is_finite() {
                    i += 1;
                    continue;
                }
                let start = i;
                while i < x.len() && !x[i].is_finite() {
                    i += 1;
                }
                let run = i - start;
                if start == 0 || i == x.len() || run > max_gap {
                    return Err(Error::Input(format!(
                        "sensor {}: {run} non-finite samples from sample {start} (repair allows at most {max_gap}, inside the log)",
                        s.symbol()
                    )));
                }
                let (a, b) = (x[start - 1], x[i]);
                for k in start..i {
                    let u = (k - start + 1) as f64 / (run + 1) as f64;
                    x[k] = a + u * (b - a);
                }
                repaired += run;
            }
            if repaired > 0 {
                report.push((s, repaired));
            }
        }
        Ok(report)
    }

    /// The channel of `s`, or an error naming it when it is missing.
    fn present(&self, s: SensorId) -> Result<&[f64]> {
        self.get(s).ok_or_else(|| {
            Error::Input(format!(
                "sensor {} ({}) is missing from the data",
                s.symbol(),
                s.unit()
            ))
        })
    }

    /// The channel of `s`, checked to be present and finite.
    fn need(&self, s: SensorId) -> Result<&[f64]> {
        let x = self.present(s)?;
        match core_math::error::check_finite(s.symbol(), x) {
            Err(core_math::Error::NonFinite { index, value, .. }) => Err(Error::Input(format!(
                "sensor {}: sample {index} is {value} (repair gaps first or fix the log)",
                s.symbol(),
            ))),
            _ => Ok(x),
        }
    }
}

/// Plausibility limits of the input channels (issue 15), applied by
/// [`SensorData::check_plausibility`] before preprocessing. Defaults per sensor kind
/// (SI units): accelerometers +-500 m/s^2 (~50 g, beyond any MEMS range used on a bike),
/// pitch +-pi rad, GPS speed -5..150 m/s, potentiometer travel -0.05..1 m, wheel spin
/// +-1000 rad/s (~1,200 km/h on a 0.3 m wheel).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InputChecks {
    /// Run the checks (default true).
    pub enabled: bool,
    /// Accelerometer range \[m/s^2\] (default [-500, 500]).
    pub accelerometer: (f64, f64),
    /// Pitch angle range \[rad\] (default [-pi, pi]).
    pub angle: (f64, f64),
    /// GPS speed range \[m/s\] (default [-5, 150]).
    pub speed: (f64, f64),
    /// Travel range \[m\] (default [-0.05, 1]).
    pub travel: (f64, f64),
    /// Wheel spin range \[rad/s\] (default [-1000, 1000]).
    pub wheel_speed: (f64, f64),
    /// Spike test: a sample is an outlier when it is more than `spike_mads` robust standard
    /// deviations ($1.4826\\,\mathrm{MAD}$ of the `spike_window` samples centred on it) from
    /// their median (Hampel filter; default 12).
    pub spike_mads: f64,
    /// Samples of the spike test's window (odd, >= 5; default 15).
    pub spike_window: usize,
    /// Longest run of outliers that counts as a spike (default 2 samples; longer runs are
    /// dynamics, not spikes), and longest run of non-finite samples repaired.
    pub max_spike_samples: usize,
    /// Repair spikes by linear interpolation between their neighbours (default false: they
    /// are reported only). Off by default because the test cannot tell a glitch from a
    /// real one- or two-sample impact: on the virtual fixture laps (1600 Hz, stiff tyre
    /// contact) it flags 1-7 landing and whoop transients per lap, and repairing them moved
    /// the estimated impulses by up to 0.1 % (measured, issue 15). Values beyond the
    /// physical range fail the run either way.
    pub repair_spikes: bool,
    /// A stretch at least this long of one repeated value is reported as dead (constant)
    /// or, at the channel's extreme, saturated (default 0.5 s).
    pub dead_s: f64,
}

impl Default for InputChecks {
    fn default() -> Self {
        Self {
            enabled: true,
            accelerometer: (-500.0, 500.0),
            angle: (-std::f64::consts::PI, std::f64::consts::PI),
            speed: (-5.0, 150.0),
            travel: (-0.05, 1.0),
            wheel_speed: (-1000.0, 1000.0),
            spike_mads: 12.0,
            spike_window: 15,
            max_spike_samples: 2,
            repair_spikes: false,
            dead_s: 0.5,
        }
    }
}

/// One finding of [`SensorData::check_plausibility`], for `summary.json`'s `input_checks`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InputFinding {
    /// The channel (`SensorId::name`, e.g. `a1_seat_z`).
    pub channel: &'static str,
    /// `spike` (repaired), `dead` or `saturated` (reported).
    pub finding: &'static str,
    /// First sample of the stretch (0-based).
    pub sample: usize,
    /// Its time from the log's start \[s\].
    pub time_s: f64,
    /// Samples in the stretch.
    pub samples: usize,
    /// Whether the samples were repaired (spikes: linear interpolation).
    pub repaired: bool,
}

impl InputChecks {
    pub(crate) fn range(&self, s: SensorId) -> (f64, f64) {
        use bike_planar::sensors::SensorKind as K;
        match s.kind() {
            K::Accelerometer => self.accelerometer,
            K::Angle => self.angle,
            K::Speed => self.speed,
            K::Travel => self.travel,
            K::WheelSpeed => self.wheel_speed,
        }
    }

    /// Checks the settings (`Error::Parameter` naming the key).
    pub fn check(&self) -> Result<()> {
        for (name, (a, b)) in [
            ("input_checks.accelerometer", self.accelerometer),
            ("input_checks.angle", self.angle),
            ("input_checks.speed", self.speed),
            ("input_checks.travel", self.travel),
            ("input_checks.wheel_speed", self.wheel_speed),
        ] {
            if !(a.is_finite() && b.is_finite() && a < b) {
                return Err(Error::Parameter {
                    name,
                    value: a,
                    reason: "needs finite [low, high] with low < high",
                });
            }
        }
        if !(self.spike_mads.is_finite() && self.spike_mads > 0.0) {
            return Err(Error::Parameter {
                name: "input_checks.spike_mads",
                value: self.spike_mads,
                reason: "must be finite and > 0",
            });
        }
        if self.spike_window < 5 || self.spike_window.is_multiple_of(2) || self.spike_window > 1001
        {
            return Err(Error::Parameter {
                name: "input_checks.spike_window",
                value: self.spike_window as f64,
                reason: "must be odd, in 5..=1001",
            });
        }
        if !(self.dead_s.is_finite() && self.dead_s > 0.0) {
            return Err(Error::Parameter {
                name: "input_checks.dead_s",
                value: self.dead_s,
                reason: "must be finite and > 0",
            });
        }
        Ok(())
    }
}

impl SensorData {
    /// Plausibility of every channel before estimation (issue 15), on finite data (after
    /// [`SensorData::repair_gaps`]): a value outside the sensor kind's physical range
    /// ([`InputChecks`]) is an error naming the channel, the sample and its time; isolated
    /// spikes (Hampel test: at most `max_spike_samples` consecutive samples beyond
    /// `spike_mads` robust standard deviations of their window's median) are reported and,
    /// with `repair_spikes`, repaired by linear interpolation between their neighbours; stretches of one
    /// repeated value of at least `dead_s` are reported (`saturated` when the value is
    /// the channel's maximum or minimum, `dead` otherwise), not changed. The work is
    /// $O(N w)$ for a window of $w$ samples (a sorted window kept by insertion, the MAD by
    /// a merge of its two halves: `hampel_outliers`).
    pub fn check_plausibility(&mut self, cfg: &InputChecks) -> Result<Vec<InputFinding>> {
        cfg.check()?;
        let mut findings = Vec::new();
        if !cfg.enabled {
            return Ok(findings);
        }
        let fs = self.sample_rate_hz;
        let time = |i: usize| i as f64 / fs;
        for s in SensorId::ALL {
            let Some(x) = self.channels[s as usize].as_mut() else {
                continue;
            };
            let (lo, hi) = cfg.range(s);
            if let Some(i) = x.iter().position(|v| !(lo..=hi).contains(v)) {
                return Err(Error::Input(format!(
                    "sensor {} ({}): sample {i} at t = {:.4} s is {} {}, outside its plausible \
                     range [{lo}, {hi}] (input_checks.{} to widen it)",
                    s.name(),
                    s.symbol(),
                    time(i),
                    x[i],
                    s.unit(),
                    range_key(s)
                )));
            }
            // dead or saturated stretches
            let dead = (cfg.dead_s * fs).ceil().max(2.0) as usize;
            let (min, max) = x
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            let mut i = 0;
            while i < x.len() {
                let mut j = i + 1;
                while j < x.len() && x[j] == x[i] {
                    j += 1;
                }
                if j - i >= dead {
                    let saturated = min < max && (x[i] == max || x[i] == min);
                    findings.push(InputFinding {
                        channel: s.name(),
                        finding: if saturated { "saturated" } else { "dead" },
                        sample: i,
                        time_s: time(i),
                        samples: j - i,
                        repaired: false,
                    });
                }
                i = j;
            }
            // spikes (Hampel)
            if x.len() < cfg.spike_window {
                continue;
            }
            let outlier = hampel_outliers(x, cfg.spike_window, cfg.spike_mads);
            let mut k = 0;
            while k < x.len() {
                if !outlier[k] {
                    k += 1;
                    continue;
                }
                let start = k;
                while k < x.len() && outlier[k] {
                    k += 1;
                }
                let run = k - start;
                if run <= cfg.max_spike_samples && start > 0 && k < x.len() {
                    if cfg.repair_spikes {
                        let (a, b) = (x[start - 1], x[k]);
                        for (m, v) in x[start..k].iter_mut().enumerate() {
                            let u = (m + 1) as f64 / (run + 1) as f64;
                            *v = a + u * (b - a);
                        }
                    }
                    findings.push(InputFinding {
                        channel: s.name(),
                        finding: "spike",
                        sample: start,
                        time_s: time(start),
                        samples: run,
                        repaired: cfg.repair_spikes,
                    });
                }
            }
        }
        Ok(findings)
    }
}

/// The Hampel test of [`SensorData::check_plausibility`]: `out[k]` is true when
/// $|x_k - m_k| > n_{\mathrm{MAD}} \cdot 1.4826\,\mathrm{MAD}_k > 0$, with $m_k$ and
/// $\mathrm{MAD}_k$ the median and the median absolute deviation of the `window` samples
/// centred on $k$ (the first or last `window` samples at the ends).
///
/// The window is kept sorted as it slides (one removal and one insertion by binary search
/// per sample) and the MAD is the $h$-th smallest deviation ($h$ = `window / 2`): the
/// smallest of the $h + 1$ radii $\max(m - v_a, v_{a+h} - m)$ of the runs of $h + 1$ sorted
/// values around the median $m$, $O(w)$ branch-free per sample instead of two sorts. The values selected are the same as sorting the
/// window and its deviations (every deviation is computed as $|v - m|$ as there), so the
/// result is identical. `x` is finite (checked before) and `window` odd, at most `x.len()`.
pub(crate) fn hampel_outliers(x: &[f64], window: usize, mads: f64) -> Vec<bool> {
    let n = x.len();
    let half = window / 2;
    let mut out = vec![false; n];
    if window == 0 || n < window {
        return out;
    }
    let mut win: Vec<f64> = x[..window].to_vec();
    win.sort_by(f64::total_cmp);
    let mut start = 0;
    for (k, o) in out.iter_mut().enumerate() {
        let a = k.saturating_sub(half).min(n - window);
        while start < a {
            // slide by one: drop x[start], insert x[start + window]
            slide_sorted(&mut win, x[start], x[start + window]);
            start += 1;
        }
        *o = hampel_flag(&win, x[k], mads);
    }
    out
}

/// Replaces one value equal to `old` in the sorted `win` by `new`, keeping it sorted: the
/// values between the two places move by one (one short move instead of a removal and an
/// insertion, each moving half the window). `old` must be in `win` (if it is
/// not, nothing panics, but the order is then undefined); the values are finite
/// (the range check comes first), so `<` orders them as `total_cmp` does, except that
/// -0.0 and 0.0 may swap places - the same numbers, so the same median, MAD and flags.
#[inline]
pub(crate) fn slide_sorted(win: &mut [f64], old: f64, new: f64) {
    let n = win.len();
    if n == 0 {
        return;
    }
    // r: the place of (the first copy of) `old`, the count of smaller values; c: the count
    // of values below `new` (branch-free passes over a short window: faster than a binary
    // search's dependent loads)
    let (mut r, mut c) = (0usize, 0usize);
    for v in win.iter() {
        r += usize::from(*v < old);
        c += usize::from(*v < new);
    }
    let r = r.min(n - 1);
    // p: the place of `new` once `old` has left. new > old: `old` (and every copy of it)
    // is among the c smaller values, so p = c - 1 >= r and win[r + 1..=p] moves down by
    // one; new <= old: p = c <= r and win[p..r] moves up by one
    // (clamped to the side of r it is on, so the ranges below are valid whatever the
    // caller passes)
    let right = new > old;
    let p = if right {
        c.saturating_sub(1).max(r).min(n - 1)
    } else {
        c.min(r)
    };
    // one move of the values between the two places: a short memmove (measured faster
    // than a loop, whose data-dependent exit mispredicts, and than selects over the whole
    // window)
    if right {
        win.copy_within(r + 1..p + 1, r);
    } else {
        win.copy_within(p..r, p + 1);
    }
    win[p] = new;
}

/// The Hampel test of `x` against its `win`dow (sorted, odd length): `|x - m| > mads *
/// 1.4826 MAD > 0` with the window's median $m$ and MAD. Shared by [`hampel_outliers`] and
/// the streaming checks ([`crate::stream::InputStream`]).
#[inline]
pub(crate) fn hampel_flag(win: &[f64], x: f64, mads: f64) -> bool {
    let half = win.len() / 2;
    let med = win[half];
    let dev = (x - med).abs();
    // An exact screen first: with s = (half - 1) / 2, every term of the minimum below is at
    // least L = min(med - win[s], win[s + 1 + half] - med) (for a <= s the lower end's
    // deviation med - win[a] >= med - win[s]; for a > s the upper end's win[a + half] - med
    // >= win[s + 1 + half] - med; float subtraction is monotone in each operand), so
    // MAD >= L, and since the products below are rounded monotonically and `mads` > 0,
    // dev <= mads (1.4826 L) implies dev <= mads (1.4826 MAD): not flagged, as the full
    // test would say. At the default 12 MADs almost every sample ends here.
    if half >= 1 && half + 1 + (half - 1) / 2 < win.len() {
        let s = (half - 1) / 2;
        let (lo, hi) = (med - win[s], win[s + 1 + half] - med);
        let bound = if lo < hi { lo } else { hi };
        if dev <= mads * (1.4826 * bound) {
            return false;
        }
    }
    // The MAD is the smallest radius holding half + 1 of the window's values around the
    // median; in the sorted window those are a contiguous run win[a..=a + half] (which
    // holds win[half]), so MAD = min over a of the larger end deviation - the same
    // floats as the (half)-th smallest |win[i] - med| (negation and subtraction exact).
    // (plain comparisons: the values are finite, so `f64::max`'s NaN handling is not
    // needed; a zero's sign can differ, which changes neither sigma > 0 nor the test)
    let mut mad = f64::INFINITY;
    for a in 0..=half.min(win.len() - 1 - half) {
        let (lo, hi) = (med - win[a], win[a + half] - med);
        let d = if hi > lo { hi } else { lo };
        if d < mad {
            mad = d;
        }
    }
    let sigma = 1.4826 * mad;
    // a flat window (sigma 0) has no spike scale: a step there is no spike
    sigma > 0.0 && dev > mads * sigma
}

pub(crate) fn range_key(s: SensorId) -> &'static str {
    use bike_planar::sensors::SensorKind as K;
    match s.kind() {
        K::Accelerometer => "accelerometer",
        K::Angle => "angle",
        K::Speed => "speed",
        K::Travel => "travel",
        K::WheelSpeed => "wheel_speed",
    }
}

/// Settings of the preprocessing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PreprocessConfig {
    /// Sensor layout.
    pub set: SensorSet,
    /// Lowpass pass edge \[Hz\] (thesis 20).
    pub pass_edge_hz: f64,
    /// Lowpass and differentiator stop edge \[Hz\] (thesis 40).
    pub stop_edge_hz: f64,
    /// Leaky-integrator coefficient $a$ (thesis -0.99).
    pub leak: f64,
    /// Per-lap mean correction of accelerations and integrated velocities (thesis: on; off
    /// for short manoeuvres that do not return to their initial state).
    pub mean_correction: bool,
    /// Include the forward acceleration $\ddot x_s$ in the mean correction (a lap starts
    /// and ends at the same speed; off for braking or driving tests).
    pub zero_mean_forward_acceleration: bool,
    /// Static compressions $[z_f, \alpha_r]$ the minimal set's integrated displacements are
    /// shifted to \[m, rad\] (thesis: the mean is the static compression).
    pub static_compression: [f64; 2],
    /// Clip negative displacements of the minimal set to zero (thesis 3.3.1).
    pub clip_negative: bool,
    /// Time constant of the streaming running means \[s\].
    pub running_mean_s: f64,
    /// Sensor positions ([`bike_planar::sensors::SensorLayout`], chassis frame from the
    /// centre of mass; the defaults of `bike-planar`'s virtual sensors).
    pub layout: SensorLayout,
    /// Extra lowpass corner for the GPS speed $v_3$ \[Hz\] (a second-order Butterworth,
    /// zero-phase in batch, causal in streaming), for loggers whose GPS updates slower than
    /// the sample rate (a 10 Hz GPS held at 1600 Hz differentiates into spikes). `None`
    /// (default, thesis): the common 20/40 Hz lowpass only.
    pub speed_lowpass_hz: Option<f64>,
    /// Degree of the fitted inverse linkage polynomial $\alpha_r(l_9)$ (eq. 3.3.3).
    pub linkage_degree: usize,
    /// Range of $\alpha_r$ over which the inverse linkage is fitted \[rad\].
    pub alpha_range: [f64; 2],
    /// Filters of the streaming mode ([`Streamer`]): a Butterworth lowpass with a central
    /// difference (default: latency 21.4 ms, the on-board use of thesis 3.4; output not
    /// equal to the batch) or the batch's linear-phase FIRs run causally (output equal to
    /// the batch shifted by 0.196 s at the thesis' edges, at a quarter of the speed).
    pub streaming_filter: StreamingFilter,
    /// Corner of the streaming Butterworth lowpass \[Hz\] (with `streaming_filter =
    /// "butterworth"`; -3 dB there).
    pub streaming_cutoff_hz: f64,
    /// Order of the streaming Butterworth lowpass (even, 2 to 8).
    pub streaming_order: usize,
    /// Plausibility of the input channels before preprocessing ([`InputChecks`],
    /// [`SensorData::check_plausibility`]; on by default).
    pub input_checks: InputChecks,
}

/// The filters of the streaming mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StreamingFilter {
    /// The batch filters (Kaiser FIR lowpass and differentiator) run causally, with delay
    /// lines aligning every path to $D_l + D_d$ samples: the stream equals the batch
    /// output shifted by that latency.
    LinearPhase,
    /// A Butterworth lowpass of order $N$ at $f_c$ (prewarped bilinear sections,
    /// $Q_k = 1/(2\cos((2k-1)\pi/(2N)))$) on every sensor and the central difference
    /// $\dot x_n \approx (x_n - x_{n-2}) f_s/2$ (delay one sample, gain
    /// $\sin(\omega T)/(\omega T)$: 0.999 at 20 Hz and 1600 Hz) for derivatives. Not
    /// linear-phase: the latency is the lowpass group delay at low frequency,
    /// $\sum_k 1/(Q_k \omega_c)$, plus one sample (21.4 ms for $N = 4$ at 20 Hz). The
    /// default: a streaming estimate is for use while riding, where a fifth of a second of
    /// delay is too long, and its 18 short recursive filters cost a fraction of the 5,500
    /// multiply-adds per sample of the FIRs.
    #[default]
    Butterworth,
}

impl Default for PreprocessConfig {
    fn default() -> Self {
        Self {
            set: SensorSet::Redundant,
            pass_edge_hz: 20.0,
            stop_edge_hz: 40.0,
            leak: LeakyIntegrator::THESIS_A,
            mean_correction: true,
            zero_mean_forward_acceleration: true,
            static_compression: [0.09, 0.09],
            clip_negative: true,
            running_mean_s: 10.0,
            layout: SensorLayout::default(),
            speed_lowpass_hz: None,
            linkage_degree: 4,
            alpha_range: [-0.05, 0.5],
            streaming_filter: StreamingFilter::Butterworth,
            streaming_cutoff_hz: 20.0,
            streaming_order: 4,
            input_checks: InputChecks::default(),
        }
    }
}

impl PreprocessConfig {
    /// How many samples of a log at `sample_rate_hz` make one sample of a stored estimate
    /// without losing what the estimate holds: $k = \max(1, \lfloor f_s / (5 f_{stop})
    /// \rfloor)$, so that the stored rate $f_s / k$ is at least five times the lowpass'
    /// stop edge `stop_edge_hz` (1600 Hz and 40 Hz: $k = 8$, 200 Hz).
    ///
    /// Why it keeps the content: every input of the per-sample solve is lowpassed with the
    /// stop edge $f_{stop}$ ([`Preprocessor::for_rate`]), so the estimated forces, algebraic
    /// in those inputs, carry their content below $f_{stop}$ too, and a rate of
    /// $5 f_{stop}$ puts the Nyquist frequency at $2.5 f_{stop}$. What a stored sample
    /// cannot show is the exact sample where a wheel detaches (the NNLS clips at 0, a corner
    /// sharper than the filters): it is within $k / f_s$ (5 ms), and the lap summary
    /// (detachments, flying time, rms) is always computed at the full rate.
    pub fn content_decimation(&self, sample_rate_hz: f64) -> usize {
        let k = (sample_rate_hz / (5.0 * self.stop_edge_hz)).floor();
        if k.is_finite() && k >= 1.0 {
            k.min(u32::MAX as f64) as usize
        } else {
            1
        }
    }

    /// Checks the settings that do not depend on the sample rate or the bike (those are
    /// checked by [`Preprocessor::for_rate`]: the cutoffs below half the sample rate, the
    /// layout on the bike). Errors: [`Error::Parameter`] naming the key.
    pub fn check(&self) -> Result<()> {
        self.input_checks.check()?;
        let bad = |name: &'static str, value: f64, reason: &'static str| {
            Err(Error::Parameter {
                name,
                value,
                reason,
            })
        };
        if !(self.pass_edge_hz.is_finite() && self.pass_edge_hz > 0.0) {
            return bad("pass_edge_hz", self.pass_edge_hz, "must be finite and > 0");
        }
        if !(self.stop_edge_hz.is_finite() && self.stop_edge_hz > self.pass_edge_hz) {
            return bad(
                "stop_edge_hz",
                self.stop_edge_hz,
                "must be finite and above pass_edge_hz",
            );
        }
        if !(self.leak.is_finite() && self.leak.abs() < 1.0) {
            return bad("leak", self.leak, "must be finite with |a| < 1");
        }
        for (name, v) in [
            ("static_compression[0]", self.static_compression[0]),
            ("static_compression[1]", self.static_compression[1]),
        ] {
            if !v.is_finite() {
                return bad(name, v, "must be finite");
            }
        }
        if !(self.running_mean_s.is_finite() && self.running_mean_s > 0.0) {
            return bad(
                "running_mean_s",
                self.running_mean_s,
                "must be finite and > 0",
            );
        }
        if let Some(fc) = self.speed_lowpass_hz
            && !(fc.is_finite() && fc > 0.0)
        {
            return bad("speed_lowpass_hz", fc, "must be finite and > 0");
        }
        if !(1..=8).contains(&self.linkage_degree) {
            return bad(
                "linkage_degree",
                self.linkage_degree as f64,
                "must be 1..=8",
            );
        }
        let [a0, a1] = self.alpha_range;
        if !(a0.is_finite() && a1.is_finite() && a0 < a1) {
            return bad("alpha_range", a1 - a0, "must be finite and increasing");
        }
        if self.streaming_filter == StreamingFilter::Butterworth {
            let n = self.streaming_order;
            if !(2..=8).contains(&n) || !n.is_multiple_of(2) {
                return bad("streaming_order", n as f64, "must be even, 2 to 8");
            }
            let fc = self.streaming_cutoff_hz;
            if !(fc.is_finite() && fc > 0.0) {
                return bad("streaming_cutoff_hz", fc, "must be finite and > 0");
            }
        }
        Ok(())
    }
}

/// The kinematic inputs of one sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    /// $q$ \[m, m, rad, m, rad\].
    pub q: Q,
    /// $\dot q$.
    pub qd: Q,
    /// $\ddot q$.
    pub qdd: Q,
    /// Wheel spin accelerations $[\ddot\theta_r, \ddot\theta_f]$ \[rad/s^2\].
    pub spin_acc: [f64; 2],
}

/// The preprocessed log.
#[derive(Debug, Clone, PartialEq)]
pub struct Kinematics {
    /// Sample rate \[Hz\].
    pub sample_rate_hz: f64,
    /// One entry per sample.
    pub motion: Vec<Motion>,
}

/// The sensor geometry resolved on the bike (chassis frame, from the centre of mass).
#[derive(Debug, Clone)]
struct Geometry {
    sensors: Sensors,
    seat: [f64; 2],
    head: [f64; 2],
    tail: [f64; 2],
    up: [f64; 2],
    /// Steering head to uncompressed axle along the fork \[m\].
    fork_len: f64,
    /// Fork axis (head to axle), chassis frame.
    ef: [f64; 2],
    /// Shock axis (upper to lower mount), chassis frame, at the static compression.
    es0: [f64; 2],
}

impl Geometry {
    fn new(bike: &Bike, layout: &SensorLayout, static_alpha: f64) -> Result<Self> {
        let sensors = Sensors::new(bike, layout)?;
        let head = sensors.steering_head();
        let eps = bike.config().caster;
        let q0 = Q::new(0.0, 0.0, 0.0, 0.0, static_alpha);
        let z = Q::zeros();
        let up = sensors
            .chassis_point(layout.shock_upper, &q0, &z, &z)
            .position;
        let lo = sensors.shock_lower_point(&q0, &z, &z).position;
        let d = lo - up;
        let es0 = [d[0] / d.norm(), d[1] / d.norm()];
        let dx = head[0] - layout.tail[0];
        if !(dx.abs() > 1e-3) {
            return Err(Error::Parameter {
                name: "layout.tail",
                value: layout.tail[0],
                reason: "the tail accelerometer must be at least 1 mm behind the steering head",
            });
        }
        Ok(Self {
            seat: layout.seat,
            head,
            tail: layout.tail,
            up: layout.shock_upper,
            fork_len: layout.steering_head_from_axle,
            ef: [eps.sin(), eps.cos()],
            es0,
            sensors,
        })
    }

    /// Redundant set: $\ddot\mu$ from the $z_3$ pair, $a_4 - a_5 = -\ddot\mu d_x - \dot\mu^2 d_z$.
    #[inline]
    fn mudd_pair(&self, a4: f64, a5: f64, mud: f64) -> f64 {
        let d = [self.head[0] - self.tail[0], self.head[1] - self.tail[1]];
        -(a4 - a5 + mud * mud * d[1]) / d[0]
    }

    /// $\dot x_s$ from the seat point's horizontal speed: $v_3 = \dot x_s + \dot\mu\\, o_z$.
    #[inline]
    fn forward_speed(&self, v3: f64, (s, c): (f64, f64), mud: f64) -> f64 {
        let oz = -self.seat[0] * s + self.seat[1] * c;
        v3 - mud * oz
    }

    /// Redundant set: $\ddot z_s$ from the seat accelerometer.
    #[inline]
    fn zdd_seat(&self, a1: f64, g: f64, (s, c): (f64, f64), mud: f64, mudd: f64, xdd: f64) -> f64 {
        let p = self.seat;
        let acz3 = a1 + g * c + p[0] * mudd + p[1] * mud * mud;
        (acz3 - xdd * s) / c
    }

    /// Redundant set: $\ddot z_f = a_7 - a_8 - \dot\mu^2 (L - z_f)$.
    #[inline]
    fn zfdd_pair(&self, a7: f64, a8: f64, mud: f64, zf: f64) -> f64 {
        a7 - a8 - mud * mud * (self.fork_len - zf)
    }

    /// Redundant set: $\ddot l_9 = a_{10} - a_{11} - v_\perp^2 / L$ (rotating strut), at
    /// swingarm angle `ar` with rates `ard` and `mud`. The strut's length and velocity are
    /// invariant under the chassis rotation, so they are taken in the chassis frame
    /// ([`Sensors::strut_local`]) without the trigonometry of $\mu$.
    #[inline]
    fn sdd_pair(&self, a10: f64, a11: f64, ar: f64, ard: f64, mud: f64) -> f64 {
        let (d, dd) = self.sensors.strut_local(ar);
        let v = [dd[0] * ard + mud * d[1], dd[1] * ard - mud * d[0]];
        let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
        let along = (v[0] * d[0] + v[1] * d[1]) / l;
        a10 - a11 - (v[0] * v[0] + v[1] * v[1] - along * along) / l
    }

    /// Minimal set: $\ddot z_s$ and $\ddot\mu$ from the chassis accelerometers $a_7$ (fork
    /// axis at the steering head) and $a_{10}$ (shock axis at the upper mount), exact for a
    /// rigid chassis given $\ddot x_s$ and $\dot\mu$.
    #[inline]
    fn chassis_pair(
        &self,
        a7: f64,
        a10: f64,
        g: f64,
        (s, c): (f64, f64),
        mud: f64,
        xdd: f64,
    ) -> (f64, f64) {
        let row = |p: [f64; 2], e: [f64; 2], reading: f64| {
            let kin = reading + g * (-s * e[0] + c * e[1]);
            let rhs = kin - xdd * (e[0] * c + e[1] * s) + mud * mud * (p[0] * e[0] + p[1] * e[1]);
            [e[1] * c - e[0] * s, p[1] * e[0] - p[0] * e[1], rhs]
        };
        let r1 = row(self.head, self.ef, a7);
        let r2 = row(self.up, self.es0, a10);
        let det = r1[0] * r2[1] - r1[1] * r2[0];
        let zdd = (r1[2] * r2[1] - r1[1] * r2[2]) / det;
        let mudd = (r1[0] * r2[2] - r1[2] * r2[0]) / det;
        (zdd, mudd)
    }

    /// $g\\,\hat z\cdot e_s$ in ground axes at pitch $\mu$ (static shock axis).
    #[inline]
    fn gravity_along_shock(&self, g: f64, (s, c): (f64, f64)) -> f64 {
        g * (-s * self.es0[0] + c * self.es0[1])
    }
}

/// The designed filters, the resolved sensor geometry and the checked settings.
#[derive(Debug, Clone)]
pub struct Preprocessor {
    cfg: PreprocessConfig,
    lowpass: Fir,
    diff: Fir,
    integrator: Sos,
    speed_filter: Option<Sos>,
    /// The streaming Butterworth lowpass (`streaming_filter = "butterworth"`).
    streaming_lowpass: Option<Sos>,
    alpha_of_s: Polynomial,
    static_travel: f64,
    geo: Geometry,
    gravity: f64,
    caster: f64,
    radius: [f64; 2],
}

/// The Butterworth lowpass of even `order` (2 to 8) at `fc_hz` as prewarped bilinear
/// sections, $Q_k = 1/(2\cos((2k-1)\pi/(2N)))$, $k = 1..N/2$.
fn butterworth_lowpass(order: usize, fc_hz: f64, sample_rate_hz: f64) -> Result<Sos> {
    if !(2..=8).contains(&order) || !order.is_multiple_of(2) {
        return Err(Error::Parameter {
            name: "streaming_order",
            value: order as f64,
            reason: "must be even, 2 to 8",
        });
    }
    if !(fc_hz.is_finite() && fc_hz > 0.0 && fc_hz < 0.5 * sample_rate_hz) {
        return Err(Error::Parameter {
            name: "streaming_cutoff_hz",
            value: fc_hz,
            reason: "must be finite, > 0 and below half the sample rate",
        });
    }
    let sections = (1..=order / 2)
        .map(|k| {
            let q = 1.0
                / (2.0 * ((2 * k - 1) as f64 * std::f64::consts::PI / (2 * order) as f64).cos());
            AnalogBiquad::lowpass(fc_hz, q)?.bilinear(sample_rate_hz, Some(fc_hz))
        })
        .collect::<core_math::Result<Vec<_>>>()?;
    Ok(Sos::new(sections, 1.0, sample_rate_hz)?)
}

/// Group delay at zero frequency of [`butterworth_lowpass`] \[s\] (analogue prototype):
/// $\sum_k 1/(Q_k\\,\omega_c)$.
fn butterworth_delay_s(order: usize, fc_hz: f64) -> f64 {
    (1..=order / 2)
        .map(|k| 2.0 * ((2 * k - 1) as f64 * std::f64::consts::PI / (2 * order) as f64).cos())
        .sum::<f64>()
        / (std::f64::consts::TAU * fc_hz)
}

/// Fits the inverse linkage $\alpha_r(l_9)$ from the sensors' shock travel over the range.
fn inverse_linkage(sensors: &Sensors, cfg: &PreprocessConfig) -> Result<Polynomial> {
    let [a0, a1] = cfg.alpha_range;
    if !(a0.is_finite() && a1.is_finite() && a0 < a1) {
        return Err(Error::Parameter {
            name: "alpha_range",
            value: a1 - a0,
            reason: "must be finite and increasing",
        });
    }
    if !(1..=8).contains(&cfg.linkage_degree) {
        return Err(Error::Parameter {
            name: "linkage_degree",
            value: cfg.linkage_degree as f64,
            reason: "must be 1..=8",
        });
    }
    let n = 400;
    let alpha: Vec<f64> = (0..n)
        .map(|k| a0 + (a1 - a0) * k as f64 / (n - 1) as f64)
        .collect();
    let s: Vec<f64> = alpha.iter().map(|&a| sensors.shock_travel(a)).collect();
    for w in s.windows(2) {
        if !(w[1] > w[0]) {
            return Err(Error::Input(
                "layout: the shock travel must increase with alpha_r over alpha_range to be inverted"
                    .into(),
            ));
        }
    }
    Ok(polyfit(&s, &alpha, cfg.linkage_degree)?.polynomial)
}

impl Preprocessor {
    /// Designs the filters for data at `sample_rate_hz` \[Hz\] and resolves the sensor
    /// layout on `bike` (gravity, caster, wheel radii, linkage from the bike). Errors:
    /// invalid settings (named).
    pub fn for_rate(cfg: &PreprocessConfig, sample_rate_hz: f64, bike: &Bike) -> Result<Self> {
        let lp = LowpassSpec {
            pass_edge_hz: cfg.pass_edge_hz,
            stop_edge_hz: cfg.stop_edge_hz,
            sample_rate_hz,
            ..LowpassSpec::thesis_preprocessing()
        };
        let ds = DifferentiatorSpec {
            pass_edge_hz: cfg.pass_edge_hz,
            stop_edge_hz: cfg.stop_edge_hz,
            sample_rate_hz,
            ..DifferentiatorSpec::thesis_preprocessing()
        };
        let lowpass = design::kaiser_lowpass(&lp)?.fir;
        let diff = design::kaiser_differentiator(&ds)?.fir;
        let integrator = LeakyIntegrator::new(cfg.leak, 1.0 / sample_rate_hz)?.single();
        for (name, v) in [
            ("static_compression[0]", cfg.static_compression[0]),
            ("static_compression[1]", cfg.static_compression[1]),
        ] {
            if !v.is_finite() {
                return Err(Error::Parameter {
                    name,
                    value: v,
                    reason: "must be finite",
                });
            }
        }
        if !(cfg.running_mean_s.is_finite() && cfg.running_mean_s > 0.0) {
            return Err(Error::Parameter {
                name: "running_mean_s",
                value: cfg.running_mean_s,
                reason: "must be finite and > 0",
            });
        }
        let streaming_lowpass = match cfg.streaming_filter {
            StreamingFilter::LinearPhase => None,
            StreamingFilter::Butterworth => Some(butterworth_lowpass(
                cfg.streaming_order,
                cfg.streaming_cutoff_hz,
                sample_rate_hz,
            )?),
        };
        let speed_filter = match cfg.speed_lowpass_hz {
            Some(fc) => Some(Sos::butterworth2_lowpass(fc, sample_rate_hz)?),
            None => None,
        };
        let geo = Geometry::new(bike, &cfg.layout, cfg.static_compression[1])?;
        let alpha_of_s = inverse_linkage(&geo.sensors, cfg)?;
        let c = bike.config();
        Ok(Self {
            cfg: cfg.clone(),
            lowpass,
            diff,
            integrator,
            speed_filter,
            streaming_lowpass,
            alpha_of_s,
            static_travel: geo.sensors.shock_travel(cfg.static_compression[1]),
            geo,
            gravity: c.gravity,
            caster: c.caster,
            radius: [c.rear_radius, c.front_radius],
        })
    }

    /// As [`Preprocessor::for_rate`] at 1600 Hz (thesis App. C).
    pub fn new(cfg: &PreprocessConfig, bike: &Bike) -> Result<Self> {
        Self::for_rate(cfg, 1600.0, bike)
    }

    /// The settings.
    pub fn config(&self) -> &PreprocessConfig {
        &self.cfg
    }

    /// The lowpass FIR.
    pub fn lowpass(&self) -> &Fir {
        &self.lowpass
    }

    /// The differentiator FIR.
    pub fn differentiator(&self) -> &Fir {
        &self.diff
    }

    /// The inverse linkage $\alpha_r(l_9)$ of eq. 3.3.3.
    pub fn alpha_of_s(&self) -> &Polynomial {
        &self.alpha_of_s
    }

    fn check_data(&self, d: &SensorData) -> Result<()> {
        let fs = self.lowpass.sample_rate_hz();
        if (d.sample_rate_hz() - fs).abs() > 1e-9 * fs {
            return Err(Error::Input(format!(
                "sensor data at {} Hz, filters designed for {fs} Hz (use Preprocessor::for_rate)",
                d.sample_rate_hz()
            )));
        }
        let need = 2 * self.lowpass.len().max(self.diff.len());
        if d.len() < need {
            return Err(Error::Input(format!(
                "{} samples: the preprocessing needs at least {need} (twice the filter length)",
                d.len()
            )));
        }
        for s in SensorId::ALL {
            if self.cfg.set.contains(s) {
                d.need(s)?;
            }
        }
        Ok(())
    }

    /// Runs the batch preprocessing (module docs). Errors: a sensor of the set missing or
    /// non-finite (named), a rate other than the filters', fewer samples than twice the
    /// filter length.
    pub fn run(&self, d: &SensorData) -> Result<Kinematics> {
        self.check_data(d)?;
        // FFT convolution: the output of Fir::filter_aligned with odd padding, O(n log n)
        let lowpass = core_math::signal::FftFir::new(&self.lowpass)?;
        let diff = core_math::signal::FftFir::new(&self.diff)?;
        let lp = |s: SensorId| -> Result<Vec<f64>> { Ok(lowpass.filter_aligned(d.present(s)?)?) };
        let dt_of = |x: &[f64]| -> Result<Vec<f64>> { Ok(diff.filter_aligned(x)?) };
        let mc = self.cfg.mean_correction;
        let integ = |x: &mut Vec<f64>| -> Result<Vec<f64>> {
            if mc {
                zero_mean(x);
            }
            let mut y = self.integrator.filter(x)?;
            if mc {
                zero_mean(&mut y);
            }
            Ok(y)
        };
        let n = d.len();
        let g = self.gravity;
        let geo = &self.geo;
        let v3 = match &self.speed_filter {
            Some(f) => f.filtfilt(&lp(SensorId::V3GpsSpeed)?)?,
            None => lp(SensorId::V3GpsSpeed)?,
        };
        let mu = lp(SensorId::Gamma2Pitch)?;
        // sin and cos of the pitch, once per sample for every geometric relation below
        let sc: Vec<(f64, f64)> = mu.iter().map(|m| m.sin_cos()).collect();
        let fwd = mc && self.cfg.zero_mean_forward_acceleration;
        let (mut xdd, mut zdd, mut mudd, mud, zf, zfd, zfdd, sd, sdd, spin, alpha);
        match self.cfg.set {
            SensorSet::Redundant => {
                // Each stage in its own block, so that its temporaries (0.7 MB per channel
                // of a 55 s lap) are freed before the next stage allocates: the process
                // then touches less fresh memory (page faults were a third of the time).
                (mudd, mud) = {
                    let a4 = lp(SensorId::A4HeadZ)?;
                    let a5 = lp(SensorId::A5TailZ)?;
                    let mut m0: Vec<f64> =
                        (0..n).map(|i| geo.mudd_pair(a4[i], a5[i], 0.0)).collect();
                    let mud0 = integ(&mut m0)?;
                    drop(m0);
                    let mut mudd = (0..n)
                        .map(|i| geo.mudd_pair(a4[i], a5[i], mud0[i]))
                        .collect::<Vec<_>>();
                    drop((a4, a5, mud0));
                    let mud = integ(&mut mudd)?;
                    (mudd, mud)
                };
                xdd = {
                    let xd: Vec<f64> = (0..n)
                        .map(|i| geo.forward_speed(v3[i], sc[i], mud[i]))
                        .collect();
                    dt_of(&xd)?
                };
                if fwd {
                    zero_mean(&mut xdd);
                }
                zdd = {
                    let a1 = lp(SensorId::A1SeatZ)?;
                    (0..n)
                        .map(|i| geo.zdd_seat(a1[i], g, sc[i], mud[i], mudd[i], xdd[i]))
                        .collect::<Vec<_>>()
                };
                zf = lp(SensorId::L6ForkTravel)?;
                let mut v = dt_of(&zf)?;
                if mc {
                    zero_mean(&mut v);
                }
                zfd = v;
                let mut a = {
                    let a7 = lp(SensorId::A7HeadFork)?;
                    let a8 = lp(SensorId::A8AxleFork)?;
                    (0..n)
                        .map(|i| geo.zfdd_pair(a7[i], a8[i], mud[i], zf[i]))
                        .collect::<Vec<_>>()
                };
                if mc {
                    zero_mean(&mut a);
                }
                zfdd = a;
                (alpha, sd) = {
                    let s = lp(SensorId::L9ShockTravel)?;
                    let sd = dt_of(&s)?;
                    let alpha = s
                        .iter()
                        .map(|&x| self.alpha_of_s.eval_derivatives::<3>(x))
                        .collect::<Vec<_>>();
                    (alpha, sd)
                };
                sdd = {
                    let a10 = lp(SensorId::A10ShockUpper)?;
                    let a11 = lp(SensorId::A11ShockLower)?;
                    (0..n)
                        .map(|i| {
                            let [ar, dar, _] = alpha[i];
                            geo.sdd_pair(a10[i], a11[i], ar, dar * sd[i], mud[i])
                        })
                        .collect::<Vec<_>>()
                };
                spin = (
                    dt_of(&lp(SensorId::W13RearWheel)?)?,
                    dt_of(&lp(SensorId::W12FrontWheel)?)?,
                );
            }
            SensorSet::Minimal => {
                let a7 = lp(SensorId::A7HeadFork)?;
                let a10 = lp(SensorId::A10ShockUpper)?;
                let xdd0 = dt_of(&v3)?;
                // pass 1: pitch rate without the centripetal and speed corrections
                let mut m0: Vec<f64> = (0..n)
                    .map(|i| geo.chassis_pair(a7[i], a10[i], g, sc[i], 0.0, xdd0[i]).1)
                    .collect();
                let mud0 = integ(&mut m0)?;
                let xd: Vec<f64> = (0..n)
                    .map(|i| geo.forward_speed(v3[i], sc[i], mud0[i]))
                    .collect();
                xdd = dt_of(&xd)?;
                if fwd {
                    zero_mean(&mut xdd);
                }
                let mut zz = Vec::with_capacity(n);
                let mut mm = Vec::with_capacity(n);
                for i in 0..n {
                    let (z, m) = geo.chassis_pair(a7[i], a10[i], g, sc[i], mud0[i], xdd[i]);
                    zz.push(z);
                    mm.push(m);
                }
                zdd = zz;
                mudd = mm;
                mud = integ(&mut mudd)?;
                let a8 = lp(SensorId::A8AxleFork)?;
                let a11 = lp(SensorId::A11ShockLower)?;
                let mut a: Vec<f64> = (0..n)
                    .map(|i| -(a8[i] + g * (mu[i] + self.caster).cos()))
                    .collect();
                let mut v = integ(&mut a)?;
                let mut z = self.integrator.filter(&v)?;
                zfdd = a;
                shift_mean(&mut z, self.cfg.static_compression[0]);
                let mut b: Vec<f64> = (0..n)
                    .map(|i| -(a11[i] + geo.gravity_along_shock(g, sc[i])))
                    .collect();
                let sv = integ(&mut b)?;
                let mut sx = self.integrator.filter(&sv)?;
                shift_mean(&mut sx, self.static_travel);
                if self.cfg.clip_negative {
                    for x in z.iter_mut().chain(sx.iter_mut()) {
                        *x = x.max(0.0);
                    }
                }
                if mc {
                    zero_mean(&mut v);
                }
                zfd = v;
                zf = z;
                alpha = sx
                    .iter()
                    .map(|&x| self.alpha_of_s.eval_derivatives::<3>(x))
                    .collect::<Vec<_>>();
                sd = sv;
                sdd = b;
                spin = (
                    xdd.iter().map(|a| a / self.radius[0]).collect(),
                    xdd.iter().map(|a| a / self.radius[1]).collect(),
                );
            }
        }
        if mc {
            zero_mean(&mut zdd);
        }
        let zd = integ(&mut zdd)?;
        let (mut spin_r, mut spin_f): (Vec<f64>, Vec<f64>) = spin;
        if fwd {
            zero_mean(&mut spin_r);
            zero_mean(&mut spin_f);
        }
        let dt = 1.0 / d.sample_rate_hz();
        let mut x = 0.0;
        let mut motion = Vec::with_capacity(n);
        for i in 0..n {
            let [ar, dar, ddar] = alpha[i];
            let v = self.geo.forward_speed(v3[i], sc[i], mud[i]);
            motion.push(Motion {
                q: Q::new(x, 0.0, mu[i], zf[i], ar),
                qd: Q::new(v, zd[i], mud[i], zfd[i], dar * sd[i]),
                qdd: Q::new(
                    xdd[i],
                    zdd[i],
                    mudd[i],
                    zfdd[i],
                    ddar * sd[i] * sd[i] + dar * sdd[i],
                ),
                spin_acc: [spin_r[i], spin_f[i]],
            });
            x += v * dt;
        }
        Ok(Kinematics {
            sample_rate_hz: d.sample_rate_hz(),
            motion,
        })
    }

    /// A streaming preprocessor with the same filters (module docs).
    pub fn streamer(&self) -> Streamer {
        Streamer::new(self)
    }

    /// A streaming preprocessor with the batch's linear-phase FIRs whatever
    /// `streaming_filter` says (the lap stream's: a log processed offline has no use for
    /// the Butterworth filters' short latency, and the FIRs give the batch's output).
    pub fn linear_phase_streamer(&self) -> Streamer {
        let mut p = self.clone();
        p.streaming_lowpass = None;
        p.cfg.streaming_filter = StreamingFilter::LinearPhase;
        Streamer::new(&p)
    }

    /// [`Preprocessor::linear_phase_streamer`] with the FIRs in block FFT form
    /// ([`core_math::signal::FftFirStream`]): the same motion to rounding (the FFT's,
    /// ~1e-15 relative), [`Streamer::latency_samples`] later by the two FIR stages' block
    /// hops (1758 + 1710 samples at the thesis' filters and 1600 Hz: 2.2 s), at about 7
    /// instead of 300 multiply-adds per filter and sample. For logs processed offline (the
    /// lap stream), where a latency of seconds costs nothing. Test
    /// `block_streamer_is_the_linear_phase_streamer_delayed`.
    pub fn block_streamer(&self) -> Result<Streamer> {
        let mut p = self.clone();
        p.streaming_lowpass = None;
        p.cfg.streaming_filter = StreamingFilter::LinearPhase;
        let lp = core_math::signal::FftFirStream::new(&p.lowpass)?;
        let d = core_math::signal::FftFirStream::new(&p.diff)?;
        let mut s = Streamer::new(&p);
        s.block_delay = lp.hop() + d.hop();
        s.stage_hops = [lp.hop(), lp.hop() + d.hop()];
        s.lp = (0..13).map(|_| LowpassStream::Block(lp.clone())).collect();
        s.d = (0..5).map(|_| DiffStream::Block(d.clone())).collect();
        let dd = p.diff.delay_samples().unwrap_or(0) + d.hop();
        s.delay = (0..16)
            .map(|k| Delay::filled(dd, if k == 15 { 1.0 } else { 0.0 }))
            .collect();
        Ok(s)
    }
}

fn zero_mean(x: &mut [f64]) {
    shift_mean(x, 0.0);
}

fn shift_mean(x: &mut [f64], target: f64) {
    if x.is_empty() {
        return;
    }
    let m = x.iter().sum::<f64>() / x.len() as f64;
    for v in x.iter_mut() {
        *v += target - m;
    }
}

/// A streaming lowpass: the batch FIR or the Butterworth cascade.
#[derive(Debug, Clone)]
enum LowpassStream {
    Fir(FirStream),
    /// The FIR in block FFT form (its hop later).
    Block(core_math::signal::FftFirStream),
    Sos(SosStream),
}

impl LowpassStream {
    #[inline]
    fn process(&mut self, x: f64) -> Result<f64> {
        Ok(match self {
            LowpassStream::Fir(f) => f.process(x)?,
            LowpassStream::Block(f) => f.process(x)?,
            LowpassStream::Sos(s) => s.process(x)?,
        })
    }
}

/// A streaming differentiator: the batch FIR or the central difference
/// $(x_n - x_{n-2}) f_s / 2$ (delay one sample; primed with the first input).
#[derive(Debug, Clone)]
enum DiffStream {
    Fir(FirStream),
    /// The FIR in block FFT form (its hop later).
    Block(core_math::signal::FftFirStream),
    Central {
        half_rate: f64,
        prev: [f64; 2],
        started: bool,
    },
}

impl DiffStream {
    #[inline]
    fn process(&mut self, x: f64) -> Result<f64> {
        Ok(match self {
            DiffStream::Fir(f) => f.process(x)?,
            DiffStream::Block(f) => f.process(x)?,
            DiffStream::Central {
                half_rate,
                prev,
                started,
            } => {
                if !*started {
                    *prev = [x, x];
                    *started = true;
                }
                let y = (x - prev[1]) * *half_rate;
                *prev = [x, prev[0]];
                y
            }
        })
    }
}

/// A delay line of fixed length.
#[derive(Debug, Clone)]
struct Delay {
    buf: Vec<f64>,
    pos: usize,
}

impl Delay {
    /// A line whose first `n` outputs are `v`.
    fn filled(n: usize, v: f64) -> Self {
        Self {
            buf: vec![v; n],
            pos: 0,
        }
    }
    #[inline]
    fn push(&mut self, x: f64) -> f64 {
        if self.buf.is_empty() {
            return x;
        }
        let y = self.buf[self.pos];
        self.buf[self.pos] = x;
        // a compare, not `%`: an integer division per push costs more than the rest
        self.pos += 1;
        if self.pos == self.buf.len() {
            self.pos = 0;
        }
        y
    }
}

/// Exponentially weighted running mean removal.
#[derive(Debug, Clone, Copy)]
struct RunningMean {
    k: f64,
    m: f64,
    started: bool,
}

impl RunningMean {
    fn new(tau_samples: f64) -> Self {
        Self {
            k: 1.0 / tau_samples.max(1.0),
            m: 0.0,
            started: false,
        }
    }
    /// Updates with `x` and returns the mean.
    #[inline]
    fn update(&mut self, x: f64) -> f64 {
        if !self.started {
            self.m = x;
            self.started = true;
        } else {
            self.m += self.k * (x - self.m);
        }
        self.m
    }
}

/// The streaming form of [`Preprocessor::run`]: causal lowpass on every sensor (delay
/// $D_l$), a first stage at that delay (pitch acceleration and rate, the forward speed
/// corrected to the centre of mass), differentiators (delay $D_d$) and delay lines that
/// bring every path to $D_l + D_d$, the leaky integrators, and running means for the
/// per-lap corrections. One call of [`Streamer::push`] takes one sample of every sensor of
/// the set and returns the motion of the sample [`Streamer::latency_samples`] earlier.
/// Allocation-free per sample. In the minimal set the first stage neglects $\ddot x_s$ in
/// the pitch solve (it is only used to correct the GPS speed to the centre of mass).
#[derive(Debug, Clone)]
pub struct Streamer {
    pre: Preprocessor,
    lp: Vec<LowpassStream>,
    /// Differentiators: 0 forward speed, 1 fork travel, 2 shock travel, 3 front spin,
    /// 4 rear spin.
    d: Vec<DiffStream>,
    /// Delay lines of the lowpassed sensors and of the first-stage pitch rate.
    delay: Vec<Delay>,
    /// Integrators: 0 first-stage pitch rate, 1 pitch rate, 2 vertical rate, 3 fork rate,
    /// 4 fork travel, 5 shock rate, 6 shock travel.
    int: Vec<SosStream>,
    means: Vec<RunningMean>,
    speed: Option<SosStream>,
    x: f64,
    count: usize,
    /// The block FIRs' hops added to the latency \[samples\] (0 for direct FIRs).
    block_delay: usize,
    /// Per stage (A: means 0-1, B: means 2-15), the pushes after which a requested
    /// restart of its means takes effect (the block hops before the stage: 0 for direct
    /// FIRs), and the pushes left of a pending restart.
    stage_hops: [usize; 2],
    restart_in: [Option<usize>; 2],
}

impl Streamer {
    fn new(p: &Preprocessor) -> Self {
        let fs = p.lowpass.sample_rate_hz();
        let tau = p.cfg.running_mean_s * fs;
        let (lp, d, dd): (Vec<_>, Vec<_>, usize) = match &p.streaming_lowpass {
            None => (
                (0..13)
                    .map(|_| LowpassStream::Fir(p.lowpass.stream()))
                    .collect(),
                (0..5).map(|_| DiffStream::Fir(p.diff.stream())).collect(),
                p.diff.delay_samples().unwrap_or(0),
            ),
            Some(sos) => (
                (0..13).map(|_| LowpassStream::Sos(sos.stream())).collect(),
                (0..5)
                    .map(|_| DiffStream::Central {
                        half_rate: 0.5 * fs,
                        prev: [0.0; 2],
                        started: false,
                    })
                    .collect(),
                1,
            ),
        };
        Self {
            pre: p.clone(),
            lp,
            d,
            // the 13 channels, the stage-A pitch rate, and sin / cos of the pitch (the
            // latter two start at those of the zero pitch the first line gives out)
            delay: (0..16)
                .map(|k| Delay::filled(dd, if k == 15 { 1.0 } else { 0.0 }))
                .collect(),
            int: (0..7).map(|_| p.integrator.stream()).collect(),
            means: (0..16).map(|_| RunningMean::new(tau)).collect(),
            speed: p.speed_filter.as_ref().map(|f| f.stream()),
            x: 0.0,
            count: 0,
            block_delay: 0,
            stage_hops: [0, 0],
            restart_in: [None, None],
        }
    }

    /// Latency of every output \[samples\]: lowpass delay plus differentiator delay (for
    /// the Butterworth filters, the lowpass group delay at low frequency rounded to a
    /// sample, plus one).
    pub fn latency_samples(&self) -> usize {
        (self.latency_s() * self.pre.lowpass.sample_rate_hz()).round() as usize
    }

    /// Latency \[s\] (for the Butterworth filters: the group delay at low frequency,
    /// which is frequency-dependent, plus one sample).
    pub fn latency_s(&self) -> f64 {
        let fs = self.pre.lowpass.sample_rate_hz();
        match self.pre.cfg.streaming_filter {
            StreamingFilter::LinearPhase => {
                (self.pre.lowpass.delay_samples().unwrap_or(0)
                    + self.pre.diff.delay_samples().unwrap_or(0)
                    + self.block_delay) as f64
                    / fs
            }
            StreamingFilter::Butterworth => {
                butterworth_delay_s(
                    self.pre.cfg.streaming_order,
                    self.pre.cfg.streaming_cutoff_hz,
                ) + 1.0 / fs
            }
        }
    }

    /// Restarts every running mean at 0 (instead of at its next value), after a warm-up:
    /// the lap stream holds the first sample before the log's start so that the filters
    /// settle, and neither their start-up transient nor the first sample (often mid-manoeuvre)
    /// should stay in the means for their time constant. 0 is the value the per-lap means
    /// of the batch remove on a lap without sensor bias: the mean of an acceleration or a
    /// velocity over a lap that ends as it starts (measured on the 55 s lap: the normal
    /// forces' errors against the truth 2.1 % and 2.4 % against the batch's 1.8 % and 2.3 %;
    /// started at the first sample: 44 % and 12 %; as the mean of the samples so far: 9.8 %
    /// and 4.6 %; `docs/validation/estimator.md`). The price: a constant sensor bias is
    /// learnt over the time constant `running_mean_s` rather than at once.
    ///
    /// The restart takes effect at the next push for direct FIRs; for the block streamer
    /// ([`Preprocessor::block_streamer`]) each stage's means restart when that stage
    /// reaches the samples the direct streamer's would (its block hops later), so the two
    /// give the same motion.
    pub fn restart_means(&mut self) {
        self.restart_in = [Some(self.stage_hops[0]), Some(self.stage_hops[1])];
    }

    /// Applies the pending restarts that are due (`restart_means`).
    fn due_restarts(&mut self) {
        for (stage, range) in [(0usize, 0..2usize), (1, 2..16)] {
            match self.restart_in[stage] {
                Some(0) => {
                    let tau = self.pre.cfg.running_mean_s * self.pre.lowpass.sample_rate_hz();
                    self.means[range].iter_mut().for_each(|m| {
                        *m = RunningMean::new(tau);
                        m.started = true;
                    });
                    self.restart_in[stage] = None;
                }
                Some(k) => self.restart_in[stage] = Some(k - 1),
                None => {}
            }
        }
    }

    /// Samples pushed so far; the first [`Streamer::latency_samples`] outputs (and a few
    /// time constants of the running means) are start-up transients.
    pub fn count(&self) -> usize {
        self.count
    }

    /// Pushes one sample: `raw[s as usize]` is the reading of sensor `s` in SI units
    /// (entries of sensors outside the set are ignored). Returns the motion of the sample
    /// [`Streamer::latency_samples`] earlier. Errors: a non-finite reading of the set
    /// (named).
    pub fn push(&mut self, raw: &[f64; 13]) -> Result<Motion> {
        let set = self.pre.cfg.set;
        for s in SensorId::ALL {
            if set.contains(s) && !raw[s as usize].is_finite() {
                return Err(Error::Input(format!(
                    "streaming sample {}: sensor {} is {}",
                    self.count,
                    s.symbol(),
                    raw[s as usize]
                )));
            }
        }
        let mut f = [0.0; 13];
        for s in SensorId::ALL {
            if set.contains(s) {
                f[s as usize] = self.lp[s as usize].process(raw[s as usize])?;
            }
        }
        if let Some(sp) = self.speed.as_mut() {
            f[SensorId::V3GpsSpeed as usize] = sp.process(f[SensorId::V3GpsSpeed as usize])?;
        }
        self.due_restarts();
        let g = self.pre.gravity;
        let mc = self.pre.cfg.mean_correction;
        let fwd = mc && self.pre.cfg.zero_mean_forward_acceleration;
        let geo = &self.pre.geo;
        let means = &mut self.means;
        let mut centre = |k: usize, x: f64, on: bool| {
            if on { x - means[k].update(x) } else { x }
        };
        // stage A (delay D_l): pitch rate for the speed correction
        let mu_a = f[SensorId::Gamma2Pitch as usize];
        let sc_a = mu_a.sin_cos();
        let mudd_a = match set {
            SensorSet::Redundant => geo.mudd_pair(
                f[SensorId::A4HeadZ as usize],
                f[SensorId::A5TailZ as usize],
                0.0,
            ),
            SensorSet::Minimal => {
                geo.chassis_pair(
                    f[SensorId::A7HeadFork as usize],
                    f[SensorId::A10ShockUpper as usize],
                    g,
                    sc_a,
                    0.0,
                    0.0,
                )
                .1
            }
        };
        let c0 = centre(0, mudd_a, mc);
        let mud_a = centre(1, self.int[0].process(c0)?, mc);
        let xd_a = geo.forward_speed(f[SensorId::V3GpsSpeed as usize], sc_a, mud_a);
        // stage B (delay D_l + D_d)
        let xdd = centre(2, self.d[0].process(xd_a)?, fwd);
        let mut y = [0.0; 13];
        for k in 0..13 {
            y[k] = self.delay[k].push(f[k]);
        }
        let mud_prev = self.delay[13].push(mud_a);
        let mu = y[SensorId::Gamma2Pitch as usize];
        // sin / cos of the delayed pitch: the stage-A values, delayed with it
        let sc_mu = (self.delay[14].push(sc_a.0), self.delay[15].push(sc_a.1));
        let (zdd, mudd, zf, zfd, zfdd, sd, sdd, spin, alpha3);
        match set {
            SensorSet::Redundant => {
                mudd = centre(
                    3,
                    geo.mudd_pair(
                        y[SensorId::A4HeadZ as usize],
                        y[SensorId::A5TailZ as usize],
                        mud_prev,
                    ),
                    mc,
                );
                let a1 = y[SensorId::A1SeatZ as usize];
                zdd = centre(4, geo.zdd_seat(a1, g, sc_mu, mud_prev, mudd, xdd), mc);
                zf = y[SensorId::L6ForkTravel as usize];
                zfd = centre(
                    5,
                    self.d[1].process(f[SensorId::L6ForkTravel as usize])?,
                    mc,
                );
                zfdd = centre(
                    6,
                    geo.zfdd_pair(
                        y[SensorId::A7HeadFork as usize],
                        y[SensorId::A8AxleFork as usize],
                        mud_prev,
                        zf,
                    ),
                    mc,
                );
                let s = y[SensorId::L9ShockTravel as usize];
                sd = self.d[2].process(f[SensorId::L9ShockTravel as usize])?;
                alpha3 = self.pre.alpha_of_s.eval_derivatives::<3>(s);
                let [ar, dar, _] = alpha3;
                sdd = geo.sdd_pair(
                    y[SensorId::A10ShockUpper as usize],
                    y[SensorId::A11ShockLower as usize],
                    ar,
                    dar * sd,
                    mud_prev,
                );
                spin = [
                    centre(
                        7,
                        self.d[4].process(f[SensorId::W13RearWheel as usize])?,
                        fwd,
                    ),
                    centre(
                        8,
                        self.d[3].process(f[SensorId::W12FrontWheel as usize])?,
                        fwd,
                    ),
                ];
            }
            SensorSet::Minimal => {
                let (z, m) = geo.chassis_pair(
                    y[SensorId::A7HeadFork as usize],
                    y[SensorId::A10ShockUpper as usize],
                    g,
                    sc_mu,
                    mud_prev,
                    xdd,
                );
                zdd = centre(4, z, mc);
                mudd = centre(3, m, mc);
                zfdd = centre(
                    6,
                    -(y[SensorId::A8AxleFork as usize] + g * (mu + self.pre.caster).cos()),
                    mc,
                );
                sdd = centre(
                    9,
                    -(y[SensorId::A11ShockLower as usize] + geo.gravity_along_shock(g, sc_mu)),
                    mc,
                );
                let v = self.int[3].process(zfdd)?;
                zfd = centre(5, v, mc);
                let zr = self.int[4].process(zfd)?;
                let v = self.int[5].process(sdd)?;
                sd = centre(10, v, mc);
                let sr = self.int[6].process(sd)?;
                let mut zc = centre(11, zr, true) + self.pre.cfg.static_compression[0];
                let mut sc = centre(12, sr, true) + self.pre.static_travel;
                if self.pre.cfg.clip_negative {
                    zc = zc.max(0.0);
                    sc = sc.max(0.0);
                }
                zf = zc;
                alpha3 = self.pre.alpha_of_s.eval_derivatives::<3>(sc);
                spin = [xdd / self.pre.radius[0], xdd / self.pre.radius[1]];
            }
        }
        let zd = centre(13, self.int[2].process(zdd)?, mc);
        let mud = centre(14, self.int[1].process(mudd)?, mc);
        let [ar, dar, ddar] = alpha3;
        let v = geo.forward_speed(y[SensorId::V3GpsSpeed as usize], sc_mu, mud);
        let m = Motion {
            q: Q::new(self.x, 0.0, mu, zf, ar),
            qd: Q::new(v, zd, mud, zfd, dar * sd),
            qdd: Q::new(xdd, zdd, mudd, zfdd, ddar * sd * sd + dar * sdd),
            spin_acc: spin,
        };
        self.x += v / self.pre.lowpass.sample_rate_hz();
        self.count += 1;
        Ok(m)
    }
}

#[cfg(test)]
mod tests {

    /// The block-FFT streamer is the direct linear-phase streamer delayed by the two
    /// block hops, for both sensor sets (mean correction off; the restart of the means
    /// after a warm-up as the lap stream does it): every coordinate of the motion within
    /// 1e-12 of its largest magnitude over the run (FFT rounding ~1e-15 relative, times the
    /// leaky integrators' gain 1/(1 - 0.99) = 100; measured at most 1.3e-13). One
    /// exception, the minimal set's integrated travels $z_f$, $\alpha_r$ (bound 1e-7,
    /// measured 2.9e-9): their static-compression means are always on, and they keep, for
    /// their 10 s time constant, the difference of the integrators' start-up (the block
    /// streamer's first outputs are those of an at-rest history `hop` pushes long, during
    /// which the chassis solve's gravity terms already feed the pitch integrator); through
    /// the linkage the travel's error reaches the shock's rate and acceleration (bound
    /// 1e-10 for the minimal set's other coordinates, measured 7e-12).
    #[test]
    fn block_streamer_is_the_linear_phase_streamer_delayed() {
        let bike = bike_planar::params::BikeConfig::default().check().unwrap();
        for set in [SensorSet::Redundant, SensorSet::Minimal] {
            let cfg = PreprocessConfig {
                set,
                mean_correction: false,
                ..PreprocessConfig::default()
            };
            let pre = Preprocessor::new(&cfg, &bike).unwrap();
            let mut direct = pre.linear_phase_streamer();
            let mut block = pre.block_streamer().unwrap();
            let extra = block.latency_samples() - direct.latency_samples();
            assert!(extra > 3000 && extra < 4000, "{extra}");
            let raw = |i: usize| -> [f64; 13] {
                let t = i as f64 / 1600.0;
                std::array::from_fn(|k| {
                    let f = 0.7 + 0.9 * k as f64;
                    0.1 * k as f64 + 0.3 * (f * t).sin() + 0.02 * (31.0 * t + k as f64).cos()
                })
            };
            let n = 3 * extra + 5000;
            let warm = 2000;
            let run = |s: &mut Streamer| -> Vec<Motion> {
                let mut out = Vec::with_capacity(n + extra);
                for i in 0..n + extra {
                    if i == warm {
                        s.restart_means();
                    }
                    out.push(s.push(&raw(i.min(n - 1))).unwrap());
                }
                out
            };
            let want = run(&mut direct);
            // the block streamer's means restart `extra` pushes later on the same input
            let mut got = Vec::with_capacity(n + extra);
            for i in 0..n + extra {
                if i == warm {
                    block.restart_means();
                }
                got.push(block.push(&raw(i.min(n - 1))).unwrap());
            }
            let fields = |m: &Motion| -> Vec<f64> {
                let mut v: Vec<f64> =
                    m.q.iter()
                        .chain(m.qd.iter())
                        .chain(m.qdd.iter())
                        .copied()
                        .collect();
                v.extend(m.spin_acc);
                v
            };
            let mut scale = [0.0f64; 17];
            let mut err = [0.0f64; 17];
            // from 3000 samples after the restart: the leaky integrators' states at the
            // restart differ (their inputs before it did) and fade as 0.99^n (1e-13)
            for i in warm + 3000..n {
                let (a, b) = (fields(&want[i]), fields(&got[i + extra]));
                for k in 0..17 {
                    scale[k] = scale[k].max(a[k].abs());
                    err[k] = err[k].max((a[k] - b[k]).abs());
                }
            }
            for k in 0..17 {
                let bound = match (set, k) {
                    (SensorSet::Minimal, 3 | 4) => 1e-7,
                    (SensorSet::Minimal, _) => 1e-10,
                    _ => 1e-12,
                };
                assert!(
                    err[k] <= bound * scale[k],
                    "{set:?} field {k}: {} of {}",
                    err[k],
                    scale[k]
                );
            }
        }
    }

    /// One slide of the sorted window against sorting the window with `old` replaced by
    /// `new`: windows of 1 to 17 values with many ties, `new` below, equal to and above
    /// `old`, at every place of `old`: the same values in the same order, bit for bit.
    #[test]
    fn slide_sorted_equals_resorting() {
        let mut rng = core_math::rng::RandomStream::new(11, 0);
        for n in 1..=17usize {
            for trial in 0..400 {
                // values on a coarse grid: ties are common
                let mut win: Vec<f64> = (0..n)
                    .map(|_| (rng.uniform() * 6.0).floor() - 2.0)
                    .collect();
                win.sort_by(f64::total_cmp);
                let old = win[trial % n];
                let new = (rng.uniform() * 6.0).floor() - 2.0 + [0.0, 0.5][trial % 2];
                let mut want = win.clone();
                let at = want.iter().position(|v| *v == old).unwrap();
                want[at] = new;
                want.sort_by(f64::total_cmp);
                slide_sorted(&mut win, old, new);
                assert_eq!(win, want, "n {n}, old {old}, new {new}");
            }
        }
    }

    /// The sorted-window Hampel test against the definition (sort the window and its
    /// deviations per sample), on data with ties, steps, spikes and flat stretches, for
    /// several windows: identical outputs, bit for bit.
    #[test]
    fn hampel_outliers_match_the_sorting_definition() {
        let naive = |x: &[f64], w: usize, mads: f64| -> Vec<bool> {
            let half = w / 2;
            (0..x.len())
                .map(|k| {
                    let a = k.saturating_sub(half).min(x.len() - w);
                    let mut win = x[a..a + w].to_vec();
                    win.sort_by(f64::total_cmp);
                    let med = win[half];
                    let mut dev: Vec<f64> = win.iter().map(|v| (v - med).abs()).collect();
                    dev.sort_by(f64::total_cmp);
                    let sigma = 1.4826 * dev[half];
                    sigma > 0.0 && (x[k] - med).abs() > mads * sigma
                })
                .collect()
        };
        let mut rng = core_math::rng::RandomStream::new(7, 0);
        let mut x: Vec<f64> = (0..3000)
            .map(|i| (i as f64 * 0.01).sin() + 0.05 * rng.normal())
            .collect();
        for v in x.iter_mut().skip(500).take(200) {
            *v = 1.0; // flat stretch (ties, sigma 0)
        }
        for (i, v) in x.iter_mut().enumerate().skip(900).take(300) {
            *v = ((i / 7) % 3) as f64; // quantised steps: many ties
        }
        for i in [50, 51, 1500, 2222, 2999] {
            x[i] += 40.0; // spikes
        }
        x[1800] = -0.0;
        x[1801] = 0.0;
        for w in [5, 7, 15, 31] {
            for mads in [3.0, 12.0] {
                let want = naive(&x, w, mads);
                assert!(want.iter().any(|&o| o), "window {w}: the data has spikes");
                assert_eq!(
                    hampel_outliers(&x, w, mads),
                    want,
                    "window {w}, {mads} MADs"
                );
            }
        }
    }
    use super::*;

    /// Issue 15: plausibility of the inputs. Noise passes untouched; an isolated spike is
    /// repaired and reported; a dead stretch is reported; a value beyond the physical
    /// range fails naming channel, sample and time.
    #[test]
    fn plausibility_checks_repair_spikes_and_name_implausible_samples() {
        let n = 3200;
        let fs = 1600.0;
        // a smooth signal with deterministic pseudo-noise of 0.05 m/s^2
        let noise = |i: usize| ((i as f64 * 12.9898).sin() * 43758.5453).fract() * 0.1 - 0.05;
        let clean: Vec<f64> = (0..n)
            .map(|i| -9.81 + 2.0 * (i as f64 / fs * 6.0).sin() + noise(i))
            .collect();
        let cfg = InputChecks {
            repair_spikes: true,
            ..InputChecks::default()
        };
        let mut d = SensorData::new(fs, n);
        d.set(SensorId::A1SeatZ, clean.clone()).unwrap();
        assert!(d.check_plausibility(&cfg).unwrap().is_empty());
        assert_eq!(d.get(SensorId::A1SeatZ).unwrap(), &clean[..]);
        // a spike of 300 m/s^2 at sample 1000: repaired to its neighbours' line
        let mut spiky = clean.clone();
        spiky[1000] = 300.0;
        d.set(SensorId::A1SeatZ, spiky).unwrap();
        let f = d.check_plausibility(&cfg).unwrap();
        assert_eq!(f.len(), 1, "{f:?}");
        assert_eq!(
            (f[0].channel, f[0].finding, f[0].sample),
            ("a1_seat_z", "spike", 1000)
        );
        assert!(f[0].repaired);
        let x = d.get(SensorId::A1SeatZ).unwrap();
        assert_eq!(x[1000], 0.5 * (clean[999] + clean[1001]));
        // by default reported, not changed
        let mut spiky = clean.clone();
        spiky[1000] = 300.0;
        d.set(SensorId::A1SeatZ, spiky.clone()).unwrap();
        let f = d.check_plausibility(&InputChecks::default()).unwrap();
        assert!(f.len() == 1 && !f[0].repaired, "{f:?}");
        assert_eq!(d.get(SensorId::A1SeatZ).unwrap(), &spiky[..]);
        d.set(SensorId::A1SeatZ, clean.clone()).unwrap();
        // a dead channel: reported, unchanged
        d.set(SensorId::L6ForkTravel, vec![0.1; n]).unwrap();
        let f = d.check_plausibility(&cfg).unwrap();
        assert!(
            f.iter()
                .any(|f| f.channel == "l6_fork_travel" && f.finding == "dead" && f.samples == n),
            "{f:?}"
        );
        // 1e300 (or 1e6) in a1: an error naming channel, sample and time
        for v in [1e300, 1e6] {
            let mut bad = clean.clone();
            bad[2400] = v;
            d.set(SensorId::A1SeatZ, bad).unwrap();
            let e = d.check_plausibility(&cfg).unwrap_err().to_string();
            assert!(e.contains("a1_seat_z") && e.contains("sample 2400"), "{e}");
            assert!(e.contains("t = 1.5000 s"), "{e}");
        }
        let mut off = cfg;
        off.enabled = false;
        assert!(d.check_plausibility(&off).unwrap().is_empty());
        off.spike_window = 4;
        assert!(off.check().is_err());
    }

    /// The strut term of $\ddot l_9$ taken in the chassis frame equals the one from the
    /// mounts' ground-frame positions and velocities (`Sensors::chassis_point`,
    /// `shock_lower_point`) at any pitch: the strut's length and velocity are invariant
    /// under the chassis rotation. Bound: 1e-12 of the term's scale (rounding).
    #[test]
    fn strut_term_is_invariant_under_the_chassis_rotation() {
        let bike = bike_planar::params::BikeConfig::default().check().unwrap();
        let pre = Preprocessor::new(&PreprocessConfig::default(), &bike).unwrap();
        let geo = &pre.geo;
        let z = Q::zeros();
        for k in 0..50 {
            let t = k as f64 * 0.37;
            let q = Q::new(
                0.3 * t,
                0.1 * t.sin(),
                0.4 * (1.3 * t).sin(),
                0.1,
                0.2 * t.cos(),
            );
            let qd = Q::new(
                10.0,
                0.5 * t.cos(),
                2.0 * (0.7 * t).cos(),
                1.5,
                -3.0 * t.sin(),
            );
            let up = geo.sensors.chassis_point(geo.up, &q, &qd, &z);
            let lo = geo.sensors.shock_lower_point(&q, &qd, &z);
            let d = lo.position - up.position;
            let v = lo.velocity - up.velocity;
            let l = d.norm();
            let along = v.dot(&d) / l;
            let want = 1.0 - 2.0 - (v.norm_squared() - along * along) / l;
            let got = geo.sdd_pair(1.0, 2.0, q[4], qd[4], qd[2]);
            assert!(
                (got - want).abs() < 1e-12 * (1.0 + want.abs()),
                "{k}: {got} {want}"
            );
        }
    }

    /// Gaps up to the bound are interpolated linearly (a straight line is restored
    /// exactly) and reported; a longer gap, one at an end, and a missing or wrong-length
    /// channel are errors naming the sensor.
    #[test]
    fn gap_repair_is_bounded_and_reported() {
        let mut d = SensorData::new(100.0, 10);
        let mut x: Vec<f64> = (0..10).map(|i| i as f64).collect();
        x[3] = f64::NAN;
        x[4] = f64::NAN;
        d.set(SensorId::V3GpsSpeed, x).unwrap();
        assert!(
            d.need(SensorId::V3GpsSpeed)
                .unwrap_err()
                .to_string()
                .contains("sample 3")
        );
        let rep = d.repair_gaps(2).unwrap();
        assert_eq!(rep, vec![(SensorId::V3GpsSpeed, 2)]);
        let y = d.get(SensorId::V3GpsSpeed).unwrap();
        assert!((y[3] - 3.0).abs() < 1e-12 && (y[4] - 4.0).abs() < 1e-12);
        let mut x: Vec<f64> = (0..10).map(|i| i as f64).collect();
        x[3..6].fill(f64::NAN);
        d.set(SensorId::A1SeatZ, x).unwrap();
        let e = d.clone().repair_gaps(2).unwrap_err().to_string();
        assert!(e.contains("a1") && e.contains("3 non-finite"), "{e}");
        let mut x = vec![1.0; 10];
        x[0] = f64::INFINITY;
        d.set(SensorId::A1SeatZ, x).unwrap();
        assert!(d.repair_gaps(5).is_err());
        assert!(
            d.set(SensorId::A4HeadZ, vec![0.0; 3])
                .unwrap_err()
                .to_string()
                .contains("a4")
        );
        assert!(
            d.need(SensorId::L9ShockTravel)
                .unwrap_err()
                .to_string()
                .contains("missing")
        );
    }

    /// The key of the first rule `cfg` breaks.
    fn broken(cfg: PreprocessConfig) -> &'static str {
        cfg.check().unwrap_err().key().unwrap()
    }

    #[test]
    fn check_accepts_the_defaults() {
        PreprocessConfig::default().check().unwrap();
    }

    #[test]
    fn check_rules_one_per_key() {
        let d = PreprocessConfig::default;
        assert_eq!(
            broken(PreprocessConfig {
                pass_edge_hz: 0.0,
                ..d()
            }),
            "pass_edge_hz"
        );
        assert_eq!(
            broken(PreprocessConfig {
                stop_edge_hz: 10.0,
                ..d()
            }),
            "stop_edge_hz"
        );
        assert_eq!(broken(PreprocessConfig { leak: -1.0, ..d() }), "leak");
        assert_eq!(
            broken(PreprocessConfig {
                static_compression: [f64::NAN, 0.0],
                ..d()
            }),
            "static_compression[0]"
        );
        assert_eq!(
            broken(PreprocessConfig {
                static_compression: [0.0, f64::INFINITY],
                ..d()
            }),
            "static_compression[1]"
        );
        assert_eq!(
            broken(PreprocessConfig {
                running_mean_s: 0.0,
                ..d()
            }),
            "running_mean_s"
        );
        assert_eq!(
            broken(PreprocessConfig {
                speed_lowpass_hz: Some(-1.0),
                ..d()
            }),
            "speed_lowpass_hz"
        );
        assert_eq!(
            broken(PreprocessConfig {
                linkage_degree: 0,
                ..d()
            }),
            "linkage_degree"
        );
        assert_eq!(
            broken(PreprocessConfig {
                alpha_range: [0.5, 0.1],
                ..d()
            }),
            "alpha_range"
        );
        assert_eq!(
            broken(PreprocessConfig {
                streaming_order: 3,
                ..d()
            }),
            "streaming_order"
        );
        assert_eq!(
            broken(PreprocessConfig {
                streaming_cutoff_hz: 0.0,
                ..d()
            }),
            "streaming_cutoff_hz"
        );
        // the streaming Butterworth settings are not read by the linear-phase streamer
        PreprocessConfig {
            streaming_filter: StreamingFilter::LinearPhase,
            streaming_order: 3,
            ..d()
        }
        .check()
        .unwrap();
    }

    #[test]
    fn sensor_symbols_round_trip_and_the_minimal_set_has_six() {
        for s in SensorId::ALL {
            assert_eq!(SensorId::from_symbol(s.symbol()), Some(s));
        }
        assert_eq!(SensorId::A1SeatZ.symbol(), "a1");
        assert_eq!(SensorId::W13RearWheel.name(), "w13_rear_wheel");
        assert_eq!(
            SensorId::ALL
                .iter()
                .filter(|s| SensorSet::Minimal.contains(**s))
                .count(),
            6
        );
    }
}
