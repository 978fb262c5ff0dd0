//! Uncertainty of a lap estimate: the estimator run on one log under an ensemble of
//! perturbed inputs (issue 20, item 4).
//!
//! # What is perturbed
//!
//! Each uncertain input (a [`Factor`]) has a stated spread, 0 (off) by default:
//!
//! - **bike parameters** ([`BikeParam`]): the masses, inertias and the chassis centre of
//!   mass of [`BikeConfig`], the parameters the inverse dynamics of eq. 3.1.2 read;
//!   $\theta = \theta_0 + \sigma z$;
//! - **sensor positions** ([`LayoutParam`]): the coordinates of the
//!   [`SensorLayout`] the preprocessing (thesis 3.3.1) resolves the accelerometers and the
//!   shock mounts with, $p = p_0 + \sigma z$ \[m\]. The sensors stay where they were when
//!   the log was recorded; what is uncertain is where the preprocessing *believes* they
//!   are;
//! - **sensor noise** ([`NoiseSpreads`]): white Gaussian noise of standard deviation
//!   $\sigma_k$ per sensor kind $k$ (accelerometer, angle, speed, travel, wheel speed)
//!   added to every sample of every channel of that kind, $y_i = x_i + \sigma_k \nu_i$;
//! - **sensor bias** ([`EnsembleConfig::bias`]): a constant per channel and member,
//!   $y_i = x_i + \sigma_c z$;
//! - **the rider model's parameters** ([`RiderParam`]): the mass of rider B, A or the
//!   static load, and rider A's leg and arm stiffness and damping (thesis 4.2-4.4).
//!
//! Noise and bias act on the raw channels ([`SensorData`]) before the preprocessing; the
//! preprocessing then runs again for that member (its filters designed once, again only
//! when the layout moved). The preprocessing resolves the sensor geometry on the nominal
//! bike: the bike parameters are those of the inverse dynamics (the measured motion does
//! not depend on the masses the estimator assumes).
//!
//! # Ensemble (Monte Carlo)
//!
//! Member $m = 0..M-1$ draws every standard normal $z$ and noise sequence $\nu$ from its
//! own Philox stream of [`core_math::rng`] keyed by the ensemble's seed: bike parameter
//! $k$ (its position in [`BikeParam::ALL`]) from `stream_id([m, k])`, layout coordinate
//! $k$ from `stream_id([LAYOUT, m, k])`, rider parameter $k$ from `stream_id([RIDER, m,
//! k])`, the bias of channel $c$ (its position in Table 3.3.3) from `stream_id([BIAS, m,
//! c])` and the noise of channel $c$ from `stream_id([NOISE, m, c])`. So a member does not
//! depend on the ensemble size, the other spreads, the order of the runs or the thread that
//! runs it: the members run in parallel on rayon's current pool (order-preserving
//! collect), and the result is the same for every thread count. Each number of the lap
//! summary (rms4 of the chassis acceleration, rms8 of the normal forces, detachments,
//! flying times) is reported with its ensemble mean, sample standard deviation and the
//! 5/50/95 % quantiles (type 7, [`core_math::stats::quantiles`]).
//!
//! With every spread 0 no input is touched (a factor with spread 0 is not drawn at all):
//! every member reuses the nominal preprocessed kinematics and reproduces the plain
//! estimate bit for bit, and so do its quantiles (test
//! `zero_spreads_reproduce_the_plain_estimate`).
//!
//! # Which input moves a number most
//!
//! [`lap_sensitivity_with`]: the Sobol first-order and total indices of every summary number
//! over the factors with a spread > 0, by the Saltelli design of
//! [`core_math::sensitivity`] (checked there against the Ishigami function's analytic
//! indices): $N (d + 2)$ lap estimates for $d$ factors and `sobol_samples` $= N$. Each
//! scalar factor is normal about its nominal value (a bias about 0) with its spread as
//! standard deviation. The noise of a sensor kind is not a scalar: its factor is a
//! realisation coordinate $u \sim U(0, 1)$ that selects the noise sequence (channel $c$
//! draws from `stream_id([NOISE_SOBOL, bits(u), c])`), so that the design's matrices
//! $A_B^{(i)}$, which copy a column, reproduce the same realisation; its index is the share
//! of the variance due to the noise of that kind (the "seed as an input" treatment of a
//! stochastic model). A factor that provably does not enter an estimate has both indices
//! exactly 0 (test `sobol_finds_the_inert_and_the_dominant_factor`).
//!
//! **Centring.** The first-order estimator $\frac1N\sum_j f(B)_j (f(A_B^{(i)})_j -
//! f(A)_j)$ is unbiased whatever constant is added to $f$, but its variance grows with
//! $f_0^2 / V$: a lap's rms8 normal force is ~6.5 kN with a standard deviation of ~0.2
//! kN over the design ($f_0^2/V pprox 1000$), and the uncentred estimate of a factor
//! explaining all of the variance came out at -2.3 with $N = 64$. The outputs are
//! therefore centred on their mean over $A$ and $B$ before the indices are formed (the
//! remedy of Sobol', Math. Comput. Simul. 55, 2001, sec. 4: subtract a constant close to
//! $f_0$); the total-index estimator and $V$ involve only differences and are unchanged.
//!
//! # Cost
//!
//! [`EnsembleConfig::cost`]: $M + 1 + N(d + 2)$ estimates of the lap, each the
//! preprocessing plus the per-sample solve (measured, `docs/validation.md`, "Uncertainty of
//! an estimate").

use std::borrow::Cow;
use std::collections::BTreeMap;

use bike_planar::forward::ForwardConfig;
use bike_planar::params::BikeConfig;
use bike_planar::sensors::{N_SENSORS, SensorId, SensorKind, SensorLayout};
use core_math::progress::{NoProgress, Progress};
use core_math::rng::{RandomStream, stream_id};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::pipeline::{LapOptions, LapSummary, RiderModel, estimate_lap};
use crate::preprocess::{Kinematics, PreprocessConfig, Preprocessor, SensorData};
use crate::solve::EstimatorConfig;
use crate::{Error, Result};

/// First element of the stream path of the layout perturbations.
pub const LAYOUT_STREAM: u64 = 0x454E_4C01;
/// First element of the stream path of the rider perturbations.
pub const RIDER_STREAM: u64 = 0x454E_5201;
/// First element of the stream path of the per-member channel biases.
pub const BIAS_STREAM: u64 = 0x454E_4201;
/// First element of the stream path of the per-member channel noise.
pub const NOISE_STREAM: u64 = 0x454E_4E01;
/// First element of the stream path of the noise realisations of the Sobol design.
pub const NOISE_SOBOL_STREAM: u64 = 0x454E_4E02;

/// A perturbable parameter of [`BikeConfig`] (its field name in configs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BikeParam {
    /// `rear_wheel_mass` \[kg\].
    RearWheelMass,
    /// `swingarm_mass` \[kg\].
    SwingarmMass,
    /// `chassis_mass` \[kg\].
    ChassisMass,
    /// `front_wheel_mass` \[kg\].
    FrontWheelMass,
    /// `rider_mass` \[kg\] (the bike model's rider mass; the rider model's is
    /// [`RiderParam::Mass`]).
    RiderMass,
    /// `rear_wheel_inertia` \[kg m^2\].
    RearWheelInertia,
    /// `swingarm_inertia` \[kg m^2\].
    SwingarmInertia,
    /// `chassis_inertia` \[kg m^2\].
    ChassisInertia,
    /// `front_wheel_inertia` \[kg m^2\].
    FrontWheelInertia,
    /// `com_height` \[m\].
    ComHeight,
    /// `com_from_rear` \[m\].
    ComFromRear,
}

impl BikeParam {
    /// Every parameter, in the order that numbers their random streams.
    pub const ALL: [BikeParam; 11] = [
        BikeParam::RearWheelMass,
        BikeParam::SwingarmMass,
        BikeParam::ChassisMass,
        BikeParam::FrontWheelMass,
        BikeParam::RiderMass,
        BikeParam::RearWheelInertia,
        BikeParam::SwingarmInertia,
        BikeParam::ChassisInertia,
        BikeParam::FrontWheelInertia,
        BikeParam::ComHeight,
        BikeParam::ComFromRear,
    ];

    /// The config key, `bike.<field>`.
    pub fn key(self) -> &'static str {
        match self {
            BikeParam::RearWheelMass => "bike.rear_wheel_mass",
            BikeParam::SwingarmMass => "bike.swingarm_mass",
            BikeParam::ChassisMass => "bike.chassis_mass",
            BikeParam::FrontWheelMass => "bike.front_wheel_mass",
            BikeParam::RiderMass => "bike.rider_mass",
            BikeParam::RearWheelInertia => "bike.rear_wheel_inertia",
            BikeParam::SwingarmInertia => "bike.swingarm_inertia",
            BikeParam::ChassisInertia => "bike.chassis_inertia",
            BikeParam::FrontWheelInertia => "bike.front_wheel_inertia",
            BikeParam::ComHeight => "bike.com_height",
            BikeParam::ComFromRear => "bike.com_from_rear",
        }
    }

    fn slot(self, c: &mut BikeConfig) -> &mut f64 {
        match self {
            BikeParam::RearWheelMass => &mut c.rear_wheel_mass,
            BikeParam::SwingarmMass => &mut c.swingarm_mass,
            BikeParam::ChassisMass => &mut c.chassis_mass,
            BikeParam::FrontWheelMass => &mut c.front_wheel_mass,
            BikeParam::RiderMass => &mut c.rider_mass,
            BikeParam::RearWheelInertia => &mut c.rear_wheel_inertia,
            BikeParam::SwingarmInertia => &mut c.swingarm_inertia,
            BikeParam::ChassisInertia => &mut c.chassis_inertia,
            BikeParam::FrontWheelInertia => &mut c.front_wheel_inertia,
            BikeParam::ComHeight => &mut c.com_height,
            BikeParam::ComFromRear => &mut c.com_from_rear,
        }
    }
}

/// A coordinate of the [`SensorLayout`] (chassis frame from the centre of mass, x forward,
/// z down, \[m\]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LayoutParam {
    /// `seat[0]`: seat IMU ($a_1$, $\gamma_2$, $v_3$), x.
    SeatX,
    /// `seat[1]`: seat IMU, z.
    SeatZ,
    /// `steering_head_from_axle`: the steering-head sensors ($a_4$, $a_7$) along the fork
    /// from the uncompressed axle.
    SteeringHeadFromAxle,
    /// `tail[0]`: tail accelerometer $a_5$, x.
    TailX,
    /// `tail[1]`: tail accelerometer, z.
    TailZ,
    /// `shock_upper[0]`: shock upper mount ($a_{10}$), x.
    ShockUpperX,
    /// `shock_upper[1]`: shock upper mount, z.
    ShockUpperZ,
    /// `shock_lower[0]`: shock lower mount ($a_{11}$), along the swingarm from the pivot.
    ShockLowerAlong,
    /// `shock_lower[1]`: shock lower mount, offset perpendicular to the swingarm.
    ShockLowerOffset,
}

impl LayoutParam {
    /// Every coordinate, in the order that numbers their random streams.
    pub const ALL: [LayoutParam; 9] = [
        LayoutParam::SeatX,
        LayoutParam::SeatZ,
        LayoutParam::SteeringHeadFromAxle,
        LayoutParam::TailX,
        LayoutParam::TailZ,
        LayoutParam::ShockUpperX,
        LayoutParam::ShockUpperZ,
        LayoutParam::ShockLowerAlong,
        LayoutParam::ShockLowerOffset,
    ];

    /// The config key, `layout.<name>`.
    pub fn key(self) -> &'static str {
        match self {
            LayoutParam::SeatX => "layout.seat_x",
            LayoutParam::SeatZ => "layout.seat_z",
            LayoutParam::SteeringHeadFromAxle => "layout.steering_head_from_axle",
            LayoutParam::TailX => "layout.tail_x",
            LayoutParam::TailZ => "layout.tail_z",
            LayoutParam::ShockUpperX => "layout.shock_upper_x",
            LayoutParam::ShockUpperZ => "layout.shock_upper_z",
            LayoutParam::ShockLowerAlong => "layout.shock_lower_along",
            LayoutParam::ShockLowerOffset => "layout.shock_lower_offset",
        }
    }

    fn slot(self, l: &mut SensorLayout) -> &mut f64 {
        match self {
            LayoutParam::SeatX => &mut l.seat[0],
            LayoutParam::SeatZ => &mut l.seat[1],
            LayoutParam::SteeringHeadFromAxle => &mut l.steering_head_from_axle,
            LayoutParam::TailX => &mut l.tail[0],
            LayoutParam::TailZ => &mut l.tail[1],
            LayoutParam::ShockUpperX => &mut l.shock_upper[0],
            LayoutParam::ShockUpperZ => &mut l.shock_upper[1],
            LayoutParam::ShockLowerAlong => &mut l.shock_lower[0],
            LayoutParam::ShockLowerOffset => &mut l.shock_lower[1],
        }
    }
}

/// A parameter of the rider model ([`RiderModel`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RiderParam {
    /// Rider mass \[kg\] (models `b`, `a`, `static`).
    Mass,
    /// Rider A's leg stiffness $k_l$ \[N/m\].
    KLeg,
    /// Rider A's leg damping $c_l$ \[N s/m\].
    CLeg,
    /// Rider A's arm stiffness $k_a$ \[N/m\].
    KArm,
    /// Rider A's arm damping $c_a$ \[N s/m\].
    CArm,
}

impl RiderParam {
    /// Every parameter, in the order that numbers their random streams.
    pub const ALL: [RiderParam; 5] = [
        RiderParam::Mass,
        RiderParam::KLeg,
        RiderParam::CLeg,
        RiderParam::KArm,
        RiderParam::CArm,
    ];

    /// The config key, `rider.<name>`.
    pub fn key(self) -> &'static str {
        match self {
            RiderParam::Mass => "rider.mass",
            RiderParam::KLeg => "rider.k_leg",
            RiderParam::CLeg => "rider.c_leg",
            RiderParam::KArm => "rider.k_arm",
            RiderParam::CArm => "rider.c_arm",
        }
    }

    /// The parameter in `r`, `None` when the model does not read it.
    fn slot(self, r: &mut RiderModel) -> Option<&mut f64> {
        match (self, r) {
            (RiderParam::Mass, RiderModel::B(c) | RiderModel::Static(c)) => Some(&mut c.mass),
            (RiderParam::Mass, RiderModel::A(c)) => Some(&mut c.mass),
            (RiderParam::KLeg, RiderModel::A(c)) => Some(&mut c.k_leg),
            (RiderParam::CLeg, RiderModel::A(c)) => Some(&mut c.c_leg),
            (RiderParam::KArm, RiderModel::A(c)) => Some(&mut c.k_arm),
            (RiderParam::CArm, RiderModel::A(c)) => Some(&mut c.c_arm),
            _ => None,
        }
    }
}

/// The sensor kinds, in the order of [`NoiseSpreads`]' fields.
const KINDS: [SensorKind; 5] = [
    SensorKind::Accelerometer,
    SensorKind::Angle,
    SensorKind::Speed,
    SensorKind::Travel,
    SensorKind::WheelSpeed,
];

/// White-noise standard deviation per sensor kind, in the kind's SI unit (default 0 each:
/// no noise). For scale, the typical data-logger channels of
/// [`bike_planar::sensors::ChannelModel::typical`] have 0.05 m/s^2, 0.002 rad, 0.05 m/s,
/// 5e-5 m and 0.05 rad/s.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NoiseSpreads {
    /// Accelerometers ($a_1, a_4, a_5, a_7, a_8, a_{10}, a_{11}$) \[m/s^2\].
    pub accelerometer: f64,
    /// Pitch angle $\gamma_2$ \[rad\].
    pub angle: f64,
    /// GPS speed $v_3$ \[m/s\].
    pub speed: f64,
    /// Potentiometers $l_6, l_9$ \[m\].
    pub travel: f64,
    /// Wheel speeds $\omega_{12}, \omega_{13}$ \[rad/s\].
    pub wheel_speed: f64,
}

impl NoiseSpreads {
    /// The standard deviation of `kind`.
    pub fn of(&self, kind: SensorKind) -> f64 {
        match kind {
            SensorKind::Accelerometer => self.accelerometer,
            SensorKind::Angle => self.angle,
            SensorKind::Speed => self.speed,
            SensorKind::Travel => self.travel,
            SensorKind::WheelSpeed => self.wheel_speed,
        }
    }

    fn key(kind: SensorKind) -> &'static str {
        match kind {
            SensorKind::Accelerometer => "noise.accelerometer",
            SensorKind::Angle => "noise.angle",
            SensorKind::Speed => "noise.speed",
            SensorKind::Travel => "noise.travel",
            SensorKind::WheelSpeed => "noise.wheel_speed",
        }
    }
}

/// The config key of the bias of channel `s`, `bias.<channel name>`.
fn bias_key(s: SensorId) -> &'static str {
    [
        "bias.a1_seat_z",
        "bias.gamma2_pitch",
        "bias.v3_gps_speed",
        "bias.a4_head_z",
        "bias.a5_tail_z",
        "bias.l6_fork_travel",
        "bias.a7_head_fork",
        "bias.a8_axle_fork",
        "bias.l9_shock_travel",
        "bias.a10_shock_upper",
        "bias.a11_shock_lower",
        "bias.w12_front_wheel",
        "bias.w13_rear_wheel",
    ][s.index()]
}

/// One uncertain input of the estimate (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Factor {
    /// A bike parameter.
    Bike(BikeParam),
    /// A sensor-position coordinate.
    Layout(LayoutParam),
    /// A rider-model parameter.
    Rider(RiderParam),
    /// The white noise of every channel of a sensor kind.
    Noise(SensorKind),
    /// The constant bias of one channel.
    Bias(SensorId),
}

impl Factor {
    /// The config key of its spread (`bike.chassis_mass`, `layout.seat_x`, `rider.mass`,
    /// `noise.accelerometer`, `bias.a1_seat_z`), relative to [`EnsembleConfig`].
    pub fn key(self) -> &'static str {
        match self {
            Factor::Bike(p) => p.key(),
            Factor::Layout(p) => p.key(),
            Factor::Rider(p) => p.key(),
            Factor::Noise(k) => NoiseSpreads::key(k),
            Factor::Bias(s) => bias_key(s),
        }
    }
}

/// The ensemble: its size, seed, the Sobol sample size and the spread (standard deviation)
/// of each uncertain input, in its unit. Every spread defaults to 0: the input is exact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnsembleConfig {
    /// Members (default 32), >= 2.
    pub members: usize,
    /// Seed of the perturbations and of the Sobol design (default 0).
    pub seed: u64,
    /// Base sample size $N$ of the Sobol indices ($N (d + 2)$ estimates for $d$ factors
    /// with a spread); 0 (default): no indices; else >= 2.
    pub sobol_samples: usize,
    /// Bike parameter -> standard deviation \[kg, kg m^2, m\].
    pub bike: BTreeMap<BikeParam, f64>,
    /// Sensor-position coordinate -> standard deviation \[m\].
    pub layout: BTreeMap<LayoutParam, f64>,
    /// Rider-model parameter -> standard deviation \[kg, N/m, N s/m\]; only parameters the
    /// chosen model reads.
    pub rider: BTreeMap<RiderParam, f64>,
    /// White noise per sensor kind.
    pub noise: NoiseSpreads,
    /// Channel name (`a1_seat_z`, ..., [`SensorId::name`]) -> standard deviation of its
    /// constant bias \[the channel's SI unit\].
    pub bias: BTreeMap<String, f64>,
}

impl Default for EnsembleConfig {
    fn default() -> Self {
        Self {
            members: 32,
            seed: 0,
            sobol_samples: 0,
            bike: BTreeMap::new(),
            layout: BTreeMap::new(),
            rider: BTreeMap::new(),
            noise: NoiseSpreads::default(),
            bias: BTreeMap::new(),
        }
    }
}

fn check_spread(name: &'static str, s: f64) -> Result<()> {
    if s.is_finite() && s >= 0.0 {
        Ok(())
    } else {
        Err(Error::Parameter {
            name,
            value: s,
            reason: "a standard deviation must be finite and >= 0",
        })
    }
}

impl EnsembleConfig {
    /// `Err` naming the key (`members`, `sobol_samples`, `bike.chassis_mass`, ...) when
    /// invalid: fewer than 2 members, `sobol_samples` 1 (or >= 2 without any spread > 0), a
    /// spread negative or not finite, an
    /// unknown bias channel, a rider parameter the model `rider` does not read.
    pub fn check(&self, rider: &RiderModel) -> Result<()> {
        if self.members < 2 {
            return Err(Error::Parameter {
                name: "members",
                value: self.members as f64,
                reason: "an ensemble needs at least 2 members",
            });
        }
        if self.sobol_samples == 1 {
            return Err(Error::Parameter {
                name: "sobol_samples",
                value: 1.0,
                reason: "0 (no indices) or >= 2",
            });
        }
        if self.sobol_samples >= 2 && self.factors().is_empty() {
            return Err(Error::Parameter {
                name: "sobol_samples",
                value: self.sobol_samples as f64,
                reason: "the indices need at least one spread > 0",
            });
        }
        for (p, s) in &self.bike {
            check_spread(p.key(), *s)?;
        }
        for (p, s) in &self.layout {
            check_spread(p.key(), *s)?;
        }
        for (p, s) in &self.rider {
            check_spread(p.key(), *s)?;
            if *s > 0.0 && p.slot(&mut rider.clone()).is_none() {
                return Err(Error::Parameter {
                    name: p.key(),
                    value: *s,
                    reason: "the rider model chosen does not read this parameter",
                });
            }
        }
        for k in KINDS {
            check_spread(NoiseSpreads::key(k), self.noise.of(k))?;
        }
        for (name, s) in &self.bias {
            let Some(id) = SensorId::from_name(name) else {
                return Err(Error::Input(format!(
                    "bias.{name}: unknown channel (known: {})",
                    SensorId::ALL.map(|s| s.name()).join(", ")
                )));
            };
            check_spread(bias_key(id), *s)?;
        }
        Ok(())
    }

    /// The factors with a spread > 0 and their spreads, in a fixed order: bike parameters,
    /// layout coordinates, rider parameters (each in its `ALL` order), noise per kind
    /// (accelerometer, angle, speed, travel, wheel speed), bias per channel (Table 3.3.3
    /// order).
    pub fn factors(&self) -> Vec<(Factor, f64)> {
        let on = |s: Option<&f64>| s.copied().filter(|s| *s > 0.0);
        let mut f = Vec::new();
        for p in BikeParam::ALL {
            f.extend(on(self.bike.get(&p)).map(|s| (Factor::Bike(p), s)));
        }
        for p in LayoutParam::ALL {
            f.extend(on(self.layout.get(&p)).map(|s| (Factor::Layout(p), s)));
        }
        for p in RiderParam::ALL {
            f.extend(on(self.rider.get(&p)).map(|s| (Factor::Rider(p), s)));
        }
        for k in KINDS {
            f.extend(on(Some(&self.noise.of(k))).map(|s| (Factor::Noise(k), s)));
        }
        for c in SensorId::ALL {
            f.extend(on(self.bias.get(c.name())).map(|s| (Factor::Bias(c), s)));
        }
        f
    }

    /// The inputs of member `m` (0-based): the nominal ones with each spread applied
    /// (module docs for the streams).
    pub fn member(&self, lap: &LapInputs<'_>, m: usize) -> MemberInputs {
        let mut x = MemberInputs::nominal(lap);
        let m = m as u64;
        let z = |path: &[u64]| RandomStream::new(self.seed, stream_id(path)).normal();
        for (f, std) in self.factors() {
            match f {
                Factor::Bike(p) => {
                    *p.slot(&mut x.bike) += std * z(&[m, p as u64]);
                }
                Factor::Layout(p) => {
                    *p.slot(&mut x.layout) += std * z(&[LAYOUT_STREAM, m, p as u64]);
                }
                Factor::Rider(p) => {
                    if let Some(v) = p.slot(&mut x.rider) {
                        *v += std * z(&[RIDER_STREAM, m, p as u64]);
                    }
                }
                Factor::Noise(k) => {
                    for c in SensorId::ALL.into_iter().filter(|c| c.kind() == k) {
                        let id = stream_id(&[NOISE_STREAM, m, c.index() as u64]);
                        x.noise[c.index()] = Some((std, id));
                    }
                }
                Factor::Bias(c) => {
                    x.bias[c.index()] = std * z(&[BIAS_STREAM, m, c.index() as u64]);
                }
            }
        }
        x
    }

    /// The memory and work of [`ensemble_lap`] and [`lap_sensitivity`] on a lap of
    /// `samples` samples, from the settings alone (`core_math::budget`; keys relative to
    /// this table). Work: $M + 1$ (and $N (d + 2)$ for the indices) estimates of
    /// ~[`OPS_PER_SAMPLE`] operations per sample each (preprocessing and solve, measured).
    /// Memory: each of the runs in flight (one per rayon thread) holds its perturbed
    /// channels, kinematics and estimate, ~[`F64_PER_SAMPLE`] values per sample.
    pub fn cost(&self, samples: f64) -> core_math::budget::Cost {
        use core_math::budget::Cost;
        let threads = rayon::current_num_threads().max(1) as f64;
        let d = self.factors().len() as f64;
        let sobol = if self.sobol_samples >= 2 && d > 0.0 {
            self.sobol_samples as f64 * (d + 2.0)
        } else {
            0.0
        };
        let bytes = Cost::bytes_of_f64s(samples * threads.min(self.members as f64), F64_PER_SAMPLE);
        Cost::new()
            .item(
                "members",
                bytes,
                Cost::ops((self.members as f64 + 1.0) * samples, OPS_PER_SAMPLE),
            )
            .item(
                "sobol_samples",
                0,
                Cost::ops(sobol * samples, OPS_PER_SAMPLE),
            )
    }

    /// Estimates of the lap the ensemble and the indices run: $M + 1 + N (d + 2)$.
    pub fn runs(&self) -> usize {
        let d = self.factors().len();
        let sobol = if self.sobol_samples >= 2 && d > 0 {
            self.sobol_samples.saturating_mul(d + 2)
        } else {
            0
        };
        self.members.saturating_add(1).saturating_add(sobol)
    }
}

/// Operations per sample of one estimate of the lap, preprocessing included, for the cost
/// estimate: 1.4 us of CPU per sample measured in release (`configs/uncertainty.toml`:
/// 353 estimates of the 4801-sample fixture jump, every one preprocessed again, 2.3 s of
/// user time; redundant set, rider B, 1600 Hz), rounded up to 2 us at the budget's 1e9
/// operations per second.
pub const OPS_PER_SAMPLE: f64 = 2_000.0;

/// Values held per sample by one run in flight (13 channels, 17 kinematic values, the
/// estimate's forces, residuals, weights, simple methods, rider and suspension forces,
/// and the preprocessing's temporaries), for the memory estimate.
pub const F64_PER_SAMPLE: f64 = 120.0;

/// The plain estimate of one lap: everything [`Preprocessor::run`] and [`estimate_lap`]
/// read, at its nominal values.
#[derive(Debug, Clone, Copy)]
pub struct LapInputs<'a> {
    /// The bike (inverse dynamics and, nominal, the preprocessing's geometry).
    pub bike: &'a BikeConfig,
    /// The suspension laws.
    pub suspension: &'a ForwardConfig,
    /// The rider model.
    pub rider: &'a RiderModel,
    /// The per-sample problem.
    pub estimator: &'a EstimatorConfig,
    /// The preprocessing (its `layout` the nominal sensor positions).
    pub preprocess: &'a PreprocessConfig,
    /// The raw channels in SI units (after any gap repair and plausibility checks).
    pub data: &'a SensorData,
    /// The lap summary's settings.
    pub summary: &'a LapOptions,
}

/// The inputs of one estimate of the ensemble or of the Sobol design.
#[derive(Debug, Clone, PartialEq)]
pub struct MemberInputs {
    /// The bike.
    pub bike: BikeConfig,
    /// The sensor positions the preprocessing assumes.
    pub layout: SensorLayout,
    /// The rider model.
    pub rider: RiderModel,
    /// Constant bias added to each channel (Table 3.3.3 order) \[channel unit\].
    pub bias: [f64; N_SENSORS],
    /// White noise added to each channel: (standard deviation, Philox stream id under the
    /// ensemble's seed); `None`: none.
    pub noise: [Option<(f64, u64)>; N_SENSORS],
}

impl MemberInputs {
    /// The nominal inputs of `lap`.
    pub fn nominal(lap: &LapInputs<'_>) -> Self {
        Self {
            bike: lap.bike.clone(),
            layout: lap.preprocess.layout.clone(),
            rider: lap.rider.clone(),
            bias: [0.0; N_SENSORS],
            noise: [None; N_SENSORS],
        }
    }

    /// True when the raw channels are perturbed (a bias or noise).
    fn touches_data(&self) -> bool {
        self.bias.iter().any(|b| *b != 0.0) || self.noise.iter().any(Option::is_some)
    }
}

/// The nominal preprocessing of a lap, made once and shared by the runs.
struct Prepared<'a> {
    lap: LapInputs<'a>,
    seed: u64,
    pre: Preprocessor,
    kin: Kinematics,
}

impl<'a> Prepared<'a> {
    fn new(lap: LapInputs<'a>, seed: u64) -> Result<Self> {
        let bike = lap.bike.check()?;
        let pre = Preprocessor::for_rate(lap.preprocess, lap.data.sample_rate_hz(), &bike)?;
        let kin = pre.run(lap.data)?;
        Ok(Self {
            lap,
            seed,
            pre,
            kin,
        })
    }

    /// The perturbed raw channels of `x`.
    fn data(&self, x: &MemberInputs) -> Result<SensorData> {
        let d = self.lap.data;
        let mut out = d.clone();
        for c in SensorId::ALL {
            let (bias, noise) = (x.bias[c.index()], x.noise[c.index()]);
            if bias == 0.0 && noise.is_none() {
                continue;
            }
            let Some(v) = d.get(c) else {
                if bias != 0.0 {
                    return Err(Error::Input(format!(
                        "{}: the channel is not in the data (sensor set)",
                        bias_key(c)
                    )));
                }
                // noise of a kind on a channel the set does not use: nothing to perturb
                continue;
            };
            let mut v = v.to_vec();
            if bias != 0.0 {
                v.iter_mut().for_each(|y| *y += bias);
            }
            if let Some((std, id)) = noise {
                let mut r = RandomStream::new(self.seed, id);
                v.iter_mut().for_each(|y| *y += std * r.normal());
            }
            out.set(c, v)?;
        }
        Ok(out)
    }

    /// The lap summary with the inputs `x`.
    fn run(&self, x: &MemberInputs) -> Result<LapSummary> {
        let lap = &self.lap;
        let bike = x.bike.check()?;
        let moved = x.layout != lap.preprocess.layout;
        let kin = if !moved && !x.touches_data() {
            Cow::Borrowed(&self.kin)
        } else {
            let pre = if moved {
                let cfg = PreprocessConfig {
                    layout: x.layout.clone(),
                    ..lap.preprocess.clone()
                };
                Cow::Owned(Preprocessor::for_rate(
                    &cfg,
                    lap.data.sample_rate_hz(),
                    &lap.bike.check()?,
                )?)
            } else {
                Cow::Borrowed(&self.pre)
            };
            let data = if x.touches_data() {
                Cow::Owned(self.data(x)?)
            } else {
                Cow::Borrowed(lap.data)
            };
            Cow::Owned(pre.run(&data)?)
        };
        estimate_lap(&bike, lap.suspension, &x.rider, lap.estimator, &kin)?
            .summary(&kin, lap.summary)
    }

    /// Runs every input set on rayon's current pool, in order; the first error in input
    /// order (so the same whatever the thread count), named by `what` and its index.
    fn run_all(
        &self,
        inputs: &[MemberInputs],
        what: &str,
        progress: &dyn Progress,
    ) -> Result<Vec<LapSummary>> {
        let out: Vec<Result<LapSummary>> = inputs
            .par_iter()
            .map(|x| {
                let r = self.run(x);
                progress.advance(1);
                r
            })
            .collect();
        out.into_iter()
            .enumerate()
            .map(|(i, r)| r.map_err(|e| Error::Input(format!("{what} {i}: {e}"))))
            .collect()
    }
}

/// The ensemble statistics of one summary number.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// The plain (unperturbed) estimate.
    pub nominal: f64,
    /// Ensemble mean.
    pub mean: f64,
    /// Sample standard deviation.
    pub std: f64,
    /// 5 % quantile.
    pub q05: f64,
    /// Median.
    pub q50: f64,
    /// 95 % quantile.
    pub q95: f64,
}

/// The result of [`ensemble_lap`].
#[derive(Debug, Clone, PartialEq)]
pub struct EnsembleResult {
    /// The plain estimate's summary.
    pub nominal: LapSummary,
    /// Each member's summary.
    pub members: Vec<LapSummary>,
    /// Per summary number (`rms4_accel_m_s2`, `rms8_normal_n.front`, ...): its spread.
    pub spreads: BTreeMap<&'static str, Spread>,
}

/// The names of the summary numbers the ensemble reports, in [`numbers`]' order.
pub const NUMBER_NAMES: [&str; 9] = [
    "rms4_accel_m_s2",
    "rms8_normal_n.front",
    "rms8_normal_n.rear",
    "rms8_normal_n.total",
    "detachments.front",
    "detachments.rear",
    "flying_time_s.front",
    "flying_time_s.rear",
    "flying_time_s.both",
];

/// The summary numbers the ensemble reports, named as [`NUMBER_NAMES`].
pub fn numbers(s: &LapSummary) -> [(&'static str, f64); 9] {
    let v = [
        s.rms4_accel_m_s2,
        s.rms8_normal_n.front,
        s.rms8_normal_n.rear,
        s.rms8_normal_n.total,
        s.detachments.front as f64,
        s.detachments.rear as f64,
        s.flying_time_s.front,
        s.flying_time_s.rear,
        s.flying_time_s.both,
    ];
    std::array::from_fn(|k| (NUMBER_NAMES[k], v[k]))
}

/// [`ensemble_lap_with`] without progress reports.
pub fn ensemble_lap(lap: &LapInputs<'_>, ens: &EnsembleConfig) -> Result<EnsembleResult> {
    ensemble_lap_with(lap, ens, &NoProgress)
}

/// Estimates the lap with its nominal inputs and with every member of `ens` (module docs),
/// the members in parallel on rayon's current pool; reports `members + 1` estimates to
/// `progress`. Errors: invalid settings (named), a member whose perturbed inputs are
/// invalid (named with its index), and the errors of the preprocessing and
/// [`estimate_lap`].
pub fn ensemble_lap_with(
    lap: &LapInputs<'_>,
    ens: &EnsembleConfig,
    progress: &dyn Progress,
) -> Result<EnsembleResult> {
    ens.check(lap.rider)?;
    progress.start(ens.members as u64 + 1);
    let prepared = Prepared::new(*lap, ens.seed)?;
    let nominal = prepared.run(&MemberInputs::nominal(lap))?;
    progress.advance(1);
    let inputs: Vec<MemberInputs> = (0..ens.members).map(|m| ens.member(lap, m)).collect();
    let members = prepared.run_all(&inputs, "ensemble member", progress)?;
    let mut spreads = BTreeMap::new();
    for (k, (name, v0)) in numbers(&nominal).into_iter().enumerate() {
        let xs: Vec<f64> = members.iter().map(|s| numbers(s)[k].1).collect();
        let q = core_math::stats::quantiles(&xs, &[0.05, 0.5, 0.95])?;
        spreads.insert(
            name,
            Spread {
                nominal: v0,
                mean: core_math::stats::mean(&xs)?,
                std: core_math::stats::std_dev(&xs)?,
                q05: q[0],
                q50: q[1],
                q95: q[2],
            },
        );
    }
    Ok(EnsembleResult {
        nominal,
        members,
        spreads,
    })
}

/// Sobol indices of each summary number with respect to each factor with a spread.
#[derive(Debug, Clone, PartialEq)]
pub struct LapSensitivity {
    /// The factors with a spread > 0, in [`EnsembleConfig::factors`] order (the columns).
    pub factors: Vec<Factor>,
    /// Base sample size $N$.
    pub samples: usize,
    /// Per summary number: the Sobol indices (first-order and total per factor).
    pub indices: BTreeMap<&'static str, core_math::sensitivity::SobolIndices>,
}

/// [`lap_sensitivity_with`] without progress reports.
pub fn lap_sensitivity(lap: &LapInputs<'_>, ens: &EnsembleConfig) -> Result<LapSensitivity> {
    lap_sensitivity_with(lap, ens, &NoProgress)
}

/// Which input moves each summary number most: the Sobol first-order and total indices
/// (module docs; [`core_math::sensitivity`], a Saltelli design of `ens.sobol_samples`
/// base samples from `ens.seed`: $N (d + 2)$ lap estimates for $d$ factors with a
/// positive spread), run in parallel on rayon's current pool; reports the estimates to
/// `progress`. A number that does not vary over the design (a detachment count) has NaN indices.
/// Errors: invalid settings, `sobol_samples` 0 or no factor with a spread, a design point
/// whose inputs are invalid (named with its index).
pub fn lap_sensitivity_with(
    lap: &LapInputs<'_>,
    ens: &EnsembleConfig,
    progress: &dyn Progress,
) -> Result<LapSensitivity> {
    ens.check(lap.rider)?;
    let factors = ens.factors();
    let nominal = MemberInputs::nominal(lap);
    let mut probe = nominal.clone();
    let marginals: Vec<core_math::sampling::Marginal> = factors
        .iter()
        .map(|&(f, std)| {
            use core_math::sampling::Marginal::{Normal, Uniform};
            let mean = match f {
                Factor::Bike(p) => *p.slot(&mut probe.bike),
                Factor::Layout(p) => *p.slot(&mut probe.layout),
                Factor::Rider(p) => p.slot(&mut probe.rider).map_or(0.0, |v| *v),
                Factor::Bias(_) => 0.0,
                Factor::Noise(_) => {
                    return Uniform {
                        low: 0.0,
                        high: 1.0,
                    };
                }
            };
            Normal { mean, std }
        })
        .collect();
    let design = core_math::sensitivity::saltelli_design(&marginals, ens.sobol_samples, ens.seed)?;
    progress.start(design.points.len() as u64);
    let inputs: Vec<MemberInputs> = design
        .points
        .iter()
        .map(|x| {
            let mut m = nominal.clone();
            for (&(f, std), &v) in factors.iter().zip(x) {
                match f {
                    Factor::Bike(p) => *p.slot(&mut m.bike) = v,
                    Factor::Layout(p) => *p.slot(&mut m.layout) = v,
                    Factor::Rider(p) => {
                        if let Some(s) = p.slot(&mut m.rider) {
                            *s = v;
                        }
                    }
                    Factor::Bias(c) => m.bias[c.index()] = v,
                    Factor::Noise(k) => {
                        for c in SensorId::ALL.into_iter().filter(|c| c.kind() == k) {
                            let id =
                                stream_id(&[NOISE_SOBOL_STREAM, v.to_bits(), c.index() as u64]);
                            m.noise[c.index()] = Some((std, id));
                        }
                    }
                }
            }
            m
        })
        .collect();
    let prepared = Prepared::new(*lap, ens.seed)?;
    let outputs = prepared.run_all(&inputs, "sensitivity run", progress)?;
    let mut indices = BTreeMap::new();
    let n = ens.sobol_samples;
    for (k, name) in NUMBER_NAMES.into_iter().enumerate() {
        let mut y: Vec<f64> = outputs.iter().map(|o| numbers(o)[k].1).collect();
        // centred on the mean of the runs of A and B (module docs, "centring")
        let c = y[..2 * n].iter().sum::<f64>() / (2 * n) as f64;
        y.iter_mut().for_each(|v| *v -= c);
        let mut ix = design.indices(&y)?;
        ix.mean += c;
        indices.insert(name, ix);
    }
    Ok(LapSensitivity {
        factors: factors.into_iter().map(|(f, _)| f).collect(),
        samples: ens.sobol_samples,
        indices,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preprocess::SensorSet;

    /// The first second of the fixture jump (1600 samples of the thirteen sensors at 1600
    /// Hz: the approach and the take-off ramp, `fixtures/laps/README.md`).
    fn jump_data(set: SensorSet) -> SensorData {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/laps/jump.mcap");
        let log = telemetry::mcap_log::read_mcap_file(&path).unwrap();
        let n = 1600;
        let mut d = SensorData::new(log.sample_rate_hz(), n);
        for s in SensorId::ALL.into_iter().filter(|s| set.contains(*s)) {
            let map = telemetry::ChannelMap::default_for(&log, s.name(), s.unit());
            let x = map.read(&log, s.unit()).unwrap();
            d.set(s, x[..n].to_vec()).unwrap();
        }
        d
    }

    struct Setup {
        bike: BikeConfig,
        susp: ForwardConfig,
        rider: RiderModel,
        est: EstimatorConfig,
        pre: PreprocessConfig,
        data: SensorData,
        opts: LapOptions,
    }

    impl Setup {
        fn new(set: SensorSet) -> Self {
            let bike = BikeConfig::virtual_experiment();
            let susp = ForwardConfig::from_bike(&bike.check().unwrap())
                .check()
                .unwrap();
            Self {
                bike,
                susp,
                rider: RiderModel::default(),
                est: EstimatorConfig::default(),
                pre: PreprocessConfig {
                    set,
                    ..PreprocessConfig::default()
                },
                data: jump_data(set),
                opts: LapOptions::default(),
            }
        }

        fn lap(&self) -> LapInputs<'_> {
            LapInputs {
                bike: &self.bike,
                suspension: &self.susp,
                rider: &self.rider,
                estimator: &self.est,
                preprocess: &self.pre,
                data: &self.data,
                summary: &self.opts,
            }
        }

        /// The plain estimate, as the CLI kind `estimate` makes it.
        fn plain(&self) -> LapSummary {
            let bike = self.bike.check().unwrap();
            let pre = Preprocessor::for_rate(&self.pre, self.data.sample_rate_hz(), &bike).unwrap();
            let kin = pre.run(&self.data).unwrap();
            estimate_lap(&bike, &self.susp, &self.rider, &self.est, &kin)
                .unwrap()
                .summary(&kin, &self.opts)
                .unwrap()
        }
    }

    /// Every spread given explicitly as 0 (bike, layout, rider, noise, bias): every member's
    /// summary equals the plain estimate's exactly, and so do the quantiles and the median.
    #[test]
    fn zero_spreads_reproduce_the_plain_estimate() {
        let s = Setup::new(SensorSet::Redundant);
        let plain = s.plain();
        let ens = EnsembleConfig {
            members: 3,
            seed: 9,
            bike: BikeParam::ALL.iter().map(|&p| (p, 0.0)).collect(),
            layout: LayoutParam::ALL.iter().map(|&p| (p, 0.0)).collect(),
            rider: [(RiderParam::Mass, 0.0)].into_iter().collect(),
            bias: SensorId::ALL
                .iter()
                .map(|c| (c.name().into(), 0.0))
                .collect(),
            ..EnsembleConfig::default()
        };
        assert!(ens.factors().is_empty());
        let r = ensemble_lap(&s.lap(), &ens).unwrap();
        assert_eq!(r.nominal, plain);
        assert!(r.members.iter().all(|m| *m == plain));
        for s in r.spreads.values() {
            assert_eq!((s.q05, s.q50, s.q95), (s.nominal, s.nominal, s.nominal));
            assert_eq!(s.std, 0.0);
        }
    }

    /// Spreads on every group move the summary; a member depends only on its index and the
    /// seed (not on the ensemble size or on the other spreads), and the result is the same
    /// on 1 and 2 threads. Noise and bias act per channel: member 0's perturbed a1 channel
    /// differs from the raw one by the bias plus the noise of a1's own stream.
    #[test]
    fn spreads_move_the_summary_reproducibly() {
        let s = Setup::new(SensorSet::Redundant);
        let mut ens = EnsembleConfig {
            members: 4,
            seed: 1,
            bike: [(BikeParam::ChassisMass, 5.0)].into_iter().collect(),
            layout: [(LayoutParam::SeatX, 0.01)].into_iter().collect(),
            rider: [(RiderParam::Mass, 5.0)].into_iter().collect(),
            noise: NoiseSpreads {
                accelerometer: 0.05,
                ..NoiseSpreads::default()
            },
            bias: [("a1_seat_z".to_string(), 0.05)].into_iter().collect(),
            ..EnsembleConfig::default()
        };
        let lap = s.lap();
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let a = one.install(|| ensemble_lap(&lap, &ens)).unwrap();
        let a2 = two.install(|| ensemble_lap(&lap, &ens)).unwrap();
        assert_eq!(a, a2);
        let total = a.spreads["rms8_normal_n.total"];
        assert!(total.std > 0.0 && total.q05 < total.q95, "{total:?}");
        // member m does not depend on the ensemble size
        ens.members = 2;
        let b = two.install(|| ensemble_lap(&lap, &ens)).unwrap();
        assert_eq!(a.members[..2], b.members[..]);
        // nor on the other spreads: the chassis mass of member 2 is the same without them
        let m2 = ens.member(&lap, 2);
        let only = EnsembleConfig {
            seed: ens.seed,
            bike: ens.bike.clone(),
            ..EnsembleConfig::default()
        };
        assert_eq!(m2.bike, only.member(&lap, 2).bike);
        assert_ne!(m2.bike.chassis_mass, s.bike.chassis_mass);
        assert_eq!(m2.bike.com_height, s.bike.com_height);
        assert_ne!(m2.layout.seat[0], s.pre.layout.seat[0]);
        assert_eq!(m2.layout.seat[1], s.pre.layout.seat[1]);
        assert_ne!(m2.rider.mass(), s.rider.mass());
        // noise on every accelerometer, none elsewhere; bias on a1 only
        let acc = |c: &SensorId| c.kind() == SensorKind::Accelerometer;
        assert!(
            SensorId::ALL
                .iter()
                .all(|c| m2.noise[c.index()].is_some() == acc(c))
        );
        assert!(
            SensorId::ALL
                .iter()
                .all(|c| (m2.bias[c.index()] != 0.0) == (*c == SensorId::A1SeatZ))
        );
        let prepared = Prepared::new(lap, ens.seed).unwrap();
        let d = prepared.data(&m2).unwrap();
        let (raw, got) = (
            s.data.get(SensorId::A1SeatZ).unwrap(),
            d.get(SensorId::A1SeatZ).unwrap(),
        );
        let (std, id) = m2.noise[0].unwrap();
        let mut r = RandomStream::new(ens.seed, id);
        for (x, y) in raw.iter().zip(got) {
            assert_eq!(*y, x + m2.bias[0] + std * r.normal());
        }
        assert_eq!(
            d.get(SensorId::V3GpsSpeed),
            s.data.get(SensorId::V3GpsSpeed)
        );
        // invalid settings are named
        ens.members = 1;
        assert_eq!(ens.check(&s.rider).unwrap_err().key(), Some("members"));
        ens.members = 4;
        ens.bike.insert(BikeParam::ComHeight, -1.0);
        assert_eq!(
            ens.check(&s.rider).unwrap_err().key(),
            Some("bike.com_height")
        );
        ens.bike.remove(&BikeParam::ComHeight);
        ens.rider.insert(RiderParam::KLeg, 100.0);
        assert_eq!(ens.check(&s.rider).unwrap_err().key(), Some("rider.k_leg"));
        ens.rider.remove(&RiderParam::KLeg);
        ens.bias.insert("a99".into(), 1.0);
        assert!(
            ens.check(&s.rider)
                .unwrap_err()
                .to_string()
                .contains("bias.a99")
        );
    }

    /// The config keys of [`Factor::key`] are the serde names (and the channel names).
    #[test]
    fn factor_keys_are_the_config_keys() {
        let name = |v: serde_json::Value| v.as_str().unwrap().to_string();
        for p in BikeParam::ALL {
            assert_eq!(
                p.key(),
                format!("bike.{}", name(serde_json::to_value(p).unwrap()))
            );
        }
        for p in LayoutParam::ALL {
            assert_eq!(
                p.key(),
                format!("layout.{}", name(serde_json::to_value(p).unwrap()))
            );
        }
        for p in RiderParam::ALL {
            assert_eq!(
                p.key(),
                format!("rider.{}", name(serde_json::to_value(p).unwrap()))
            );
        }
        for c in SensorId::ALL {
            assert_eq!(bias_key(c), format!("bias.{}", c.name()));
        }
        let noise = serde_json::to_value(NoiseSpreads::default()).unwrap();
        for k in KINDS {
            let field = NoiseSpreads::key(k).trim_start_matches("noise.");
            assert!(noise.get(field).is_some(), "{field}");
        }
    }

    /// Sanity of the estimate-side Sobol indices (issue 20, item 4): with the minimal
    /// sensor set the tail accelerometer a5 is not read (Table 3.3.6), so its position
    /// provably does nothing - every run of the design with only the tail moved gives the
    /// same summary bit for bit, and both of its indices are exactly 0 - while a 10 kg
    /// spread of the chassis mass against 1 g of the rider model's mass dominates rms8 of
    /// the total normal force. The chassis mass then explains all of the variance (true
    /// S_T = 1; the 1 g factor's share is of order (1e-3/10)^2 = 1e-8): at N = 64 the
    /// Jansen estimate's relative standard error is about sqrt(2/N) = 0.18, so its
    /// estimate must exceed 0.5 (2.8 standard errors below 1), and the ranking must be
    /// clear by orders of magnitude (more than 1000 times the rider mass' index).
    #[test]
    fn sobol_finds_the_inert_and_the_dominant_factor() {
        let s = Setup::new(SensorSet::Minimal);
        let ens = EnsembleConfig {
            members: 2,
            seed: 3,
            sobol_samples: 64,
            bike: [(BikeParam::ChassisMass, 10.0)].into_iter().collect(),
            layout: [(LayoutParam::TailZ, 0.05)].into_iter().collect(),
            rider: [(RiderParam::Mass, 0.001)].into_iter().collect(),
            ..EnsembleConfig::default()
        };
        let sens = lap_sensitivity(&s.lap(), &ens).unwrap();
        assert_eq!(
            sens.factors,
            [
                Factor::Bike(BikeParam::ChassisMass),
                Factor::Layout(LayoutParam::TailZ),
                Factor::Rider(RiderParam::Mass)
            ]
        );
        let t = &sens.indices["rms8_normal_n.total"];
        assert_eq!(t.evaluations, 64 * 5);
        assert!(t.total[0] > 0.5 && t.total[0] > 1e3 * t.total[2], "{t:?}");
        assert!(t.first_order[0] > 1e3 * t.first_order[2].abs(), "{t:?}");
        for k in NUMBER_NAMES {
            let i = &sens.indices[k];
            if i.variance > 0.0 {
                assert_eq!((i.first_order[1], i.total[1]), (0.0, 0.0), "{k}: {i:?}");
            }
        }
        assert_eq!(ens.runs(), 2 + 1 + 64 * 5);
    }
}
