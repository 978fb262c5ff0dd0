//! The three manoeuvres of the suspension optimisation (thesis 5.2.1-5.2.3) on the forward
//! model, and the design vector of 5.2.2.
//!
//! # Design vector (thesis 5.2.2, eq. 5.2.2-5.2.4, 5.2.13-5.2.15)
//!
//! $x = [k_1, k_2, c_1, \dots, c_8]$: gains on the front and rear elastic curves
//! ($f_e = k f(z)$, eq. 5.2.2) and on the eight slopes of the two quadri-linear dampers
//! ($C_i \to c_i C_{i,ref}$; continuous form of thesis-notes erratum 8), with
//! $C_{ref} = [1460, 808, 1155, 693, 6393, 2677, 8388, 3866]$ N s/m (Fig. 5.2.7). The rear
//! damper and spring act on the shock, through a linkage of constant ratio $r$
//! \[m/rad\] ($s = r\alpha_r$), so the thesis' shock coefficients keep their units.
//!
//! **Reference springs.** The thesis does not print its measured elastic curves
//! (thesis-notes, "Where the thesis is silent"). [`SuspensionSet::reference`] builds them
//! with the eq. 5.2.1 form from the Table 3.2.2 bike: a linear rate over the first 2/3 of
//! the stroke (fork: the table's 9800 N/m; shock: the table's torsional 4836 N m/rad over
//! $r^2$), then a cubic progressive end reaching $F_M = \tfrac53 k z_M$ at full stroke (the
//! ratio of the thesis' own illustration, Fig. 5.2.5: 0.5 kN against 1 kN/m x 0.3 m), with
//! fork stroke 0.30 m, shock stroke 0.13 m, $r$ = 0.25 m/rad (0.52 rad of swingarm, 0.31 m of
//! wheel travel) and a top-out spring of ten times the rate below full extension.
//!
//! **Knees.** [`SuspensionSet::with_knees`] sets them; the thesis presets and the CDF rule
//! of 5.2.2 (the 0.75 and 0.25 quantiles of each suspension's velocity in a reference run)
//! live with the optimisation, in the `suspension-design` crate, as do the bounds of
//! eq. 5.2.14-5.2.15.
//!
//! # Names
//!
//! A [`Manoeuvre`] is one scenario of 5.2.1 ready to simulate designs (set by a
//! [`ManoeuvreConfig`], the TOML table of a scenario, of a [`ManoeuvreKind`]); a design's
//! [`Outcome`] is feasible with its [`Objectives`] or infeasible with the reason. (The
//! virtual test rides of 3.2 are `experiment`'s; the forward model's per-sample ground
//! truth is `forward::Evaluation`.)
//!
//! # Scenarios (thesis 5.2.1)
//!
//! Each run first rolls `settle_time` on level ground at the initial speed (the forward
//! model's resting state is only a static estimate), then:
//!
//! - **braking**: 10 -> 4 m/s in 2 s (-3 m/s^2) on a seeded ISO 8608 class-D road
//!   (geometric-mean level, waviness 2; [`road::synthesis`]);
//! - **acceleration**: 7.2 -> 11.1 m/s in 1 s on class C. The thesis also rolls the bike up
//!   from 0.7 rad to upright during it; the in-plane model has no roll, so that part of the
//!   manoeuvre (and the load transfer it causes) is absent here;
//! - **whoops**: `whoops_count` raised-cosine whoops of wavelength 3.6 m and amplitude
//!   0.1, 0.2 or 0.3 m ([`road::features::Whoops`]), target speed 13.4 -> 10.2 -> 12.2 m/s,
//!   linear in time over the two halves; the pitch aid (1 Hz, $\zeta$ 0.5, +-5000 N m) when
//!   both tyres are off the ground, and for amplitudes of 0.3 m and above the vertical aid
//!   (1 Hz, $\zeta$ 0.3, 30 % of the rider's weight) about the chassis height of the crests.
//!   With rider B in the loop the reference design flips on ten 0.3 m whoops even with
//!   both aids (the thesis, too, optimised on 0.2 m), so [`Manoeuvre::reference`] is an
//!   error there.
//!
//! The rider is rider B (thesis eq. 4.3.11: `[0, m_r g]` at the pegs, `[-m_r \ddot x_s, 0]`
//! at the bar, zero while both wheels are off the ground) in the loop ([`RiderBLoop`], the
//! inertial term solved exactly); the speed is held by [`SpeedController`].
//!
//! # Objectives (eq. 5.2.8-5.2.9)
//!
//! Over the manoeuvre window, sampled at `sample_rate`:
//! $J_1 = \mathrm{rms4}(\ddot z_s)/\mathrm{rms4}(\ddot z_s)_{ref}$ (chassis centre-of-mass
//! vertical acceleration, unweighted) and
//! $J_2 = \mathrm{rms8}(N_f + N_r)/\mathrm{rms8}(N_f + N_r)_{ref}$ ([`metrics::objectives`]),
//! with the reference indices of the design $x = 1$ in the same scenario, so the reference
//! evaluates to exactly 1.
//!
//! **Infeasible designs.** A run is infeasible, not an error, when the bike pitches beyond
//! `max_pitch` (a flip), a suspension leaves $[-0.1 z_M, 1.2 z_M]$ (far outside its stroke),
//! or the integrator stops (step underflow, non-finite state, step cap).
//! [`Outcome::Infeasible`] says which and when.
//!
//! ```
//! use bike_planar::params::BikeConfig;
//! use bike_planar::scenario::{Manoeuvre, ManoeuvreConfig, ManoeuvreKind, SuspensionSet, REFERENCE_DESIGN};
//! let bike = BikeConfig::default().check().unwrap();
//! let cfg = ManoeuvreConfig { settle_time: 0.3, ..ManoeuvreConfig::new(ManoeuvreKind::Acceleration) };
//! let sc = Manoeuvre::new(&bike, SuspensionSet::reference(&bike), &cfg).unwrap();
//! let reference = sc.reference().unwrap();
//! let e = sc.evaluate(&REFERENCE_DESIGN, &reference).unwrap();
//! let o = e.objectives().unwrap();
//! assert_eq!((o.j1, o.j2), (1.0, 1.0));
//! ```

use core_math::ode::{Direction, Dopri5, EventSpec, Events, Grid, Settings, Status};
use core_math::rng::stream_id;
use road::features::{WhoopShape, Whoops};
use road::iso8608::IsoClass;
use road::synthesis::IsoRoad;
use road::track::{Section, Track};
use serde::{Deserialize, Serialize};

use crate::active_rider::{ActiveRiderCoupled, N_ACTIVE_COUPLED, RiderThrottle, held_at};
use crate::forward::{
    Aid, ForwardConfig, ForwardModel, Ground, N_STATE, RearSuspension, RiderBLoop, SpeedController,
};
use crate::kinematics::{AR, MU, Q, ZF, ZS};
use crate::params::Bike;
use crate::suspension::{ElementExtras, Linkage, QuadriLinearDamper, Spring, SpringCurve};
use crate::{Error, Result};

/// Number of design variables.
pub const N_VARIABLES: usize = 10;

/// A design $x = [k_1, k_2, c_1, \dots, c_8]$ (dimensionless gains).
pub type Design = [f64; N_VARIABLES];

/// The reference design: every gain 1.
pub const REFERENCE_DESIGN: Design = [1.0; N_VARIABLES];

/// Names of the design variables, in order.
pub const VARIABLE_NAMES: [&str; N_VARIABLES] =
    ["k1", "k2", "c1", "c2", "c3", "c4", "c5", "c6", "c7", "c8"];

/// Front and rear suspension: springs, dampers (front on the fork, rear on the shock) and
/// the linkage ratio.
#[derive(Debug, Clone, PartialEq)]
pub struct SuspensionSet {
    /// Fork spring (force \[N\] vs fork compression $z_f$ \[m\]).
    pub front_spring: Spring,
    /// Fork damper (force \[N\] vs $\dot z_f$ \[m/s\]).
    pub front_damper: QuadriLinearDamper,
    /// Shock spring (force \[N\] vs shock compression $s$ \[m\]).
    pub rear_spring: Spring,
    /// Shock damper (force \[N\] vs $\dot s$ \[m/s\]).
    pub rear_damper: QuadriLinearDamper,
    /// Linkage ratio $r = ds/d\alpha_r$ at full extension \[m/rad\], > 0.
    pub linkage_ratio: f64,
    /// Quadratic term $c_2$ of the linkage $s = r\alpha_r + c_2\alpha_r^2$ \[m/rad^2\] (0: the
    /// constant ratio of [`SuspensionSet::reference`]; the 450 preset's rising rate in
    /// [`SuspensionSet::mx450`]).
    pub linkage_quadratic: f64,
    /// Fork stroke $z_M$ \[m\] (bottom-out and the feasibility band).
    pub front_stroke: f64,
    /// Shock stroke $s_M$ \[m\].
    pub rear_stroke: f64,
    /// Friction, position-dependent damping and inerters of `[fork, shock]`
    /// ([`ElementExtras`], issue 19 item 5): all off in [`SuspensionSet::reference`] and
    /// [`SuspensionSet::mx450`]; handed to [`ForwardConfig::extras`] as they are.
    pub extras: [ElementExtras; 2],
}

fn progressive(rate: f64, stroke: f64) -> Spring {
    Spring {
        curve: SpringCurve::Progressive {
            rate,
            max_force: 5.0 / 3.0 * rate * stroke,
            stroke,
            progressive_start: 2.0 / 3.0 * stroke,
            exponent: 3.0,
        },
        gain: 1.0,
        top_out_rate: 10.0 * rate,
    }
}

impl SuspensionSet {
    /// The reference suspension (module docs): eq. 5.2.1 springs from the Table 3.2.2
    /// rates and the thesis' reference dampers with their printed knees.
    pub fn reference(bike: &Bike) -> Self {
        let c = bike.config();
        let r = 0.25;
        Self {
            front_spring: progressive(c.fork_stiffness, 0.30),
            front_damper: QuadriLinearDamper::thesis_front(),
            rear_spring: progressive(c.rear_torsional_stiffness / (r * r), 0.13),
            rear_damper: QuadriLinearDamper::thesis_rear(),
            linkage_ratio: r,
            linkage_quadratic: 0.0,
            front_stroke: 0.30,
            rear_stroke: 0.13,
            extras: [ElementExtras::default(); 2],
        }
    }

    /// The chapter-5 suspension on the 450 cc preset (issue 18; [`crate::presets::mx450`]):
    /// eq. 5.2.1 springs (linear over 2/3 of the stroke, cubic end to $\tfrac53 k z_M$, as
    /// [`SuspensionSet::reference`]) on the preset's rates - fork 9.8 kN/m over its 310 mm,
    /// shock 58 kN/m over the shock stroke of the preset's rising-rate linkage (leverage 3.0
    /// topped out to 2.0 bottomed, $s = c_1\alpha_r + c_2\alpha_r^2$) - and the thesis'
    /// reference dampers C_ref (Fig. 5.2.7) with their printed knees.
    pub fn mx450() -> Self {
        use crate::presets::{
            MX450_FORK_STROKE, MX450_LINK_C1, MX450_LINK_C2, MX450_SHOCK_RATE,
            MX450_SWINGARM_TRAVEL,
        };
        let a = MX450_SWINGARM_TRAVEL;
        let s_max = MX450_LINK_C1 * a + MX450_LINK_C2 * a * a;
        Self {
            front_spring: progressive(9800.0, MX450_FORK_STROKE),
            front_damper: QuadriLinearDamper::thesis_front(),
            rear_spring: progressive(MX450_SHOCK_RATE, s_max),
            rear_damper: QuadriLinearDamper::thesis_rear(),
            linkage_ratio: MX450_LINK_C1,
            linkage_quadratic: MX450_LINK_C2,
            front_stroke: MX450_FORK_STROKE,
            rear_stroke: s_max,
            extras: [ElementExtras::default(); 2],
        }
    }

    /// Shock compression $s(\alpha_r)$ \[m\] and its rate $\dot s$ \[m/s\] at swingarm angle
    /// `alpha` \[rad\] and rate `alpha_dot` \[rad/s\] (with $c_2 = 0$ exactly $r\alpha$, $r\dot\alpha$).
    #[inline]
    pub fn shock(&self, alpha: f64, alpha_dot: f64) -> (f64, f64) {
        let (r, c2) = (self.linkage_ratio, self.linkage_quadratic);
        if c2 == 0.0 {
            (r * alpha, r * alpha_dot)
        } else {
            (
                r * alpha + c2 * alpha * alpha,
                (r + 2.0 * c2 * alpha) * alpha_dot,
            )
        }
    }

    /// Knee velocities $[v_1, v_2, v_3, v_4]$ \[m/s\] (front compression, front rebound,
    /// rear compression, rear rebound).
    pub fn knees(&self) -> [f64; 4] {
        [
            self.front_damper.compression_knee,
            self.front_damper.rebound_knee,
            self.rear_damper.compression_knee,
            self.rear_damper.rebound_knee,
        ]
    }

    /// The same suspension with other knee velocities (compression knees > 0, rebound < 0).
    pub fn with_knees(&self, v: [f64; 4]) -> Result<Self> {
        let mut s = self.clone();
        s.front_damper.compression_knee = v[0];
        s.front_damper.rebound_knee = v[1];
        s.rear_damper.compression_knee = v[2];
        s.rear_damper.rebound_knee = v[3];
        s.front_damper = s.front_damper.check()?;
        s.rear_damper = s.rear_damper.check()?;
        Ok(s)
    }

    /// The suspension of design `x` (gains applied to this set, taken as the reference).
    /// Errors: a gain that is not finite and > 0.
    pub fn with_design(&self, x: &Design) -> Result<Self> {
        for (i, &g) in x.iter().enumerate() {
            if !(g.is_finite() && g > 0.0) {
                return Err(Error::Parameter {
                    name: VARIABLE_NAMES[i],
                    value: g,
                    reason: "a design gain must be finite and > 0",
                });
            }
        }
        let mut s = self.clone();
        s.front_spring.gain *= x[0];
        s.rear_spring.gain *= x[1];
        for (d, c) in [
            (&mut s.front_damper, &x[2..6]),
            (&mut s.rear_damper, &x[6..10]),
        ] {
            d.compression_low *= c[0];
            d.compression_high *= c[1];
            d.rebound_low *= c[2];
            d.rebound_high *= c[3];
        }
        Ok(s)
    }

    /// Checks every element and the strokes and ratio (finite and > 0).
    pub fn check(self) -> Result<Self> {
        if !self.linkage_quadratic.is_finite() {
            return Err(Error::Parameter {
                name: "linkage_quadratic",
                value: self.linkage_quadratic,
                reason: "must be finite",
            });
        }
        for (name, v) in [
            ("linkage_ratio", self.linkage_ratio),
            ("front_stroke", self.front_stroke),
            ("rear_stroke", self.rear_stroke),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::Parameter {
                    name,
                    value: v,
                    reason: "must be finite and > 0",
                });
            }
        }
        self.front_spring.clone().check()?;
        self.rear_spring.clone().check()?;
        self.front_damper.check()?;
        self.rear_damper.check()?;
        for e in self.extras {
            e.check()?;
        }
        Ok(self)
    }

    /// The forward-model configuration of this suspension (default tyres).
    pub fn forward_config(&self, bike: &Bike) -> Result<ForwardConfig> {
        let coefficients = if self.linkage_quadratic == 0.0 {
            vec![0.0, self.linkage_ratio]
        } else {
            vec![0.0, self.linkage_ratio, self.linkage_quadratic]
        };
        let linkage = Linkage::new(core_math::linalg::Polynomial::new(coefficients)?);
        ForwardConfig {
            front_spring: self.front_spring.clone(),
            front_damper: self.front_damper,
            rear: RearSuspension::Linkage {
                linkage,
                spring: self.rear_spring.clone(),
                damper: self.rear_damper,
            },
            extras: self.extras,
            ..ForwardConfig::from_bike(bike)
        }
        .check()
    }
}

/// The manoeuvre.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ManoeuvreKind {
    /// 10 -> 4 m/s in 2 s on class D.
    Braking,
    /// 7.2 -> 11.1 m/s in 1 s on class C (no roll: in-plane model).
    Acceleration,
    /// Whoops at 13.4 -> 10.2 -> 12.2 m/s.
    Whoops,
    /// A jump (issue 18; thesis 6.2 suggests jumps, 4.4 rides two of ~0.8 s flight): a
    /// table top or a double (`jump`) at the constant target speed `jump_speed`.
    Jump,
}

impl ManoeuvreKind {
    /// Config name.
    pub fn as_str(&self) -> &'static str {
        match self {
            ManoeuvreKind::Braking => "braking",
            ManoeuvreKind::Acceleration => "acceleration",
            ManoeuvreKind::Whoops => "whoops",
            ManoeuvreKind::Jump => "jump",
        }
    }
}

/// Settings of one scenario (a TOML table). Defaults: the thesis values of the module docs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ManoeuvreConfig {
    /// The manoeuvre.
    pub kind: ManoeuvreKind,
    /// Seed of the rough road (braking, acceleration).
    pub road_seed: u64,
    /// ISO 8608 class of the rough road (default D for braking, C for acceleration).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub road_class: Option<IsoClass>,
    /// Whoop amplitude $a$ \[m\] (thesis: 0.1, 0.2, 0.3; the thesis optimises on 0.2).
    pub whoops_amplitude: f64,
    /// Whoop wavelength \[m\] (3.6).
    pub whoops_wavelength: f64,
    /// Number of whoops (10).
    pub whoops_count: usize,
    /// Target speeds over the whoops, start, middle and end \[m/s\] (> 0), linear in time over
    /// the two halves. Default (unset): the thesis' 13.4, 10.2, 12.2 m/s (5.2.1.2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub whoops_speeds: Option<[f64; 3]>,
    /// Vertical aid on whoops (default: on for amplitudes >= 0.3 m, as the thesis).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vertical_aid: Option<bool>,
    /// Pitch aid on whoops (default on).
    pub pitch_aid: bool,
    /// Level run-in before the manoeuvre \[s\], >= 0.
    pub settle_time: f64,
    /// Output rate of the objectives \[Hz\], > 0.
    pub sample_rate: f64,
    /// Relative tolerance of the Dopri5 integration.
    pub rtol: f64,
    /// Absolute tolerance of the Dopri5 integration.
    pub atol: f64,
    /// Cap on integrator steps (a design that needs more is infeasible).
    pub max_steps: u64,
    /// Pitch magnitude beyond which the run counts as a flip \[rad\].
    pub max_pitch: f64,
    /// Speed-error gain of the speed controller \[1/s\].
    pub speed_gain: f64,
    /// Rider mass \[kg\] (rider B, and the active rider's).
    pub rider_mass: f64,
    /// The rider in the loop (issue 18): `"b"` (default, thesis eq. 4.3.11, every existing
    /// config) or `"active"` ([`rider::active`]: body with bounded peg and bar forces, pitch
    /// control with preview, throttle and brake; the aids are not applied).
    #[serde(default, skip_serializing_if = "RiderChoice::is_b")]
    pub rider: RiderChoice,
    /// The jump of `kind = "jump"`: a `type = "jump"` track section
    /// ([`road::track::SectionConfig::Jump`], a double with `gap_m` and
    /// `landing_height_m`, or a table top with `table_m`). Default [`default_jump`]: a
    /// table top, 3 m x 1 m take-off (18 degrees), 6 m table, 8 m landing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jump: Option<road::track::SectionConfig>,
    /// Target speed of `kind = "jump"` \[m/s\]. Default 11.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jump_speed: Option<f64>,
    /// Largest drive power of the engine at the rear wheel \[W\], > 0, for the active rider
    /// (`rider = "active"`): the drive torque is at most $P/\dot\theta_r$, $\dot\theta_r$ the
    /// rear wheel's spin rate relative to the swingarm
    /// ([`crate::active_rider::RiderThrottle::with_power_limit`]; a real engine cannot hold
    /// the pitch throttle's torque while the rear wheel spins up in the air). Default
    /// (unset): no power limit, the torque limit of 1500 N m alone (every existing config).
    /// Rider B's speed controller is not limited.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drive_power: Option<f64>,
    /// Settings of the active rider (`rider = "active"`); its mass is `rider_mass` and its
    /// peg and bar the bike's, whatever this table says. Default
    /// [`rider::active::ActiveRiderConfig::default`]; its key `tuning` picks the tuning of
    /// the manoeuvre ([`rider::active::RiderTuning`]: `"whoops"`, `"jump"`; the keys given
    /// override it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub active_rider: Option<rider::active::ActiveRiderConfig>,
}

/// Which rider rides a [`Manoeuvre`] (key `rider`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RiderChoice {
    /// Rider B in the loop ([`RiderBLoop`]), with the thesis' aids.
    #[default]
    B,
    /// The active rider ([`crate::active_rider::ActiveRiderCoupled`]), no aids.
    Active,
}

/// The thesis' target speeds over the whoops, start, middle, end \[m/s\] (5.2.1.2).
pub const WHOOPS_SPEEDS: [f64; 3] = [13.4, 10.2, 12.2];

/// Default target speed of the jump scenario \[m/s\].
pub const JUMP_SPEED: f64 = 11.0;
/// Level ground after the jump, inside the window \[m\].
const JUMP_RUN_OUT: f64 = 15.0;

/// The default jump of `kind = "jump"`: a table top with a 3 m x 1 m take-off ramp
/// (slope 1/3, 18.4 degrees), a 6 m table and an 8 m landing (slope -0.125). At 11 m/s
/// the flight lasts ~0.8 s (thesis 4.4's jumps: ~0.8 s; test `active_rider_lands_jumps`).
pub fn default_jump() -> road::track::SectionConfig {
    road::track::SectionConfig::Jump {
        takeoff_length_m: 3.0,
        takeoff_height_m: 1.0,
        gap_m: 0.0,
        table_m: Some(6.0),
        landing_length_m: 8.0,
        landing_height_m: 0.0,
    }
}

impl ManoeuvreConfig {
    /// Length of the configured jump \[m\] (0 when it is not a jump section).
    fn jump_length(&self) -> f64 {
        self.jump
            .clone()
            .unwrap_or_else(default_jump)
            .check()
            .map(|s| s.length())
            .unwrap_or(0.0)
    }
}

impl RiderChoice {
    /// True for the default, rider B.
    pub fn is_b(&self) -> bool {
        *self == RiderChoice::B
    }
}

impl ManoeuvreConfig {
    /// The longest `settle_time` \[s\] accepted: ten minutes of level run-in (the thesis
    /// uses 1 s; longer runs only drift the position far from the track's origin).
    pub const MAX_SETTLE_TIME: f64 = 600.0;

    /// The memory and work of one run of the scenario from the settings alone (issue 15),
    /// for a caller to compare with its limits (`core_math::budget`). The run lasts
    /// `settle_time` plus the manoeuvre (braking 2 s, acceleration 1 s, whoops
    /// `whoops_count` x `whoops_wavelength` at ~11.8 m/s); it keeps $N_{state} + 1$ values
    /// per output sample of the window and a 9-signal trace (~22 values per sample at
    /// `sample_rate`), and takes at most `max_steps` Dormand-Prince steps, about 500 per
    /// simulated second on the thesis' bike, ~2,000 operations each (calibrated: one
    /// evaluation of the 3-4 s thesis scenarios costs 1.5-3.3 ms, docs/validation.md).
    pub fn cost(&self) -> core_math::budget::Cost {
        use core_math::budget::Cost;
        let (window, window_key) = match self.kind {
            ManoeuvreKind::Braking => (2.0, "kind"),
            ManoeuvreKind::Acceleration => (1.0, "kind"),
            ManoeuvreKind::Whoops => (
                self.whoops_count as f64 * self.whoops_wavelength / 11.8 + 0.2,
                "whoops_count, whoops_wavelength",
            ),
            ManoeuvreKind::Jump => (
                (self.jump_length() + JUMP_RUN_OUT) / self.jump_speed.unwrap_or(JUMP_SPEED),
                "jump, jump_speed",
            ),
        };
        let duration = self.settle_time.max(0.0) + window;
        let samples = window * self.sample_rate;
        let steps = (duration * 500.0).min(self.max_steps as f64);
        let track = match self.kind {
            ManoeuvreKind::Whoops => self.whoops_count as f64 * self.whoops_wavelength / 0.01,
            _ => 2000.0,
        };
        Cost::new()
            .item(
                format!("sample_rate, {window_key}"),
                Cost::bytes_of_f64s(samples, (N_STATE + 1 + 9) as f64),
                Cost::ops(samples, 300.0),
            )
            .item(
                format!("{window_key}, settle_time, max_steps"),
                Cost::bytes_of_f64s(track, 2.0),
                Cost::ops(steps, 2000.0),
            )
    }

    /// The defaults for `kind`.
    pub fn new(kind: ManoeuvreKind) -> Self {
        Self {
            kind,
            ..Self::default()
        }
    }

    fn check(&self) -> Result<()> {
        let pos = |name: &'static str, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::Parameter {
                    name,
                    value: v,
                    reason: "must be finite and > 0",
                })
            }
        };
        pos("whoops_amplitude", self.whoops_amplitude)?;
        pos("whoops_wavelength", self.whoops_wavelength)?;
        pos("sample_rate", self.sample_rate)?;
        pos("max_pitch", self.max_pitch)?;
        pos("speed_gain", self.speed_gain)?;
        pos("rider_mass", self.rider_mass)?;
        if let Some(v) = self.jump_speed {
            pos("jump_speed", v)?;
        }
        if let Some(v) = self.drive_power {
            pos("drive_power", v)?;
        }
        if let Some(v) = self.whoops_speeds {
            for (name, v) in ["whoops_speeds[0]", "whoops_speeds[1]", "whoops_speeds[2]"]
                .into_iter()
                .zip(v)
            {
                pos(name, v)?;
            }
        }
        if let Some(j) = &self.jump
            && !matches!(j, road::track::SectionConfig::Jump { .. })
        {
            return Err(Error::Parameter {
                name: "jump",
                value: f64::NAN,
                reason: "must be a type = \"jump\" section",
            });
        }
        if !(self.settle_time.is_finite()
            && (0.0..=Self::MAX_SETTLE_TIME).contains(&self.settle_time))
        {
            return Err(Error::Parameter {
                name: "settle_time",
                value: self.settle_time,
                reason: "must be finite, >= 0 and <= 600 s (a run-in, issue 15)",
            });
        }
        if self.whoops_count == 0 {
            return Err(Error::Parameter {
                name: "whoops_count",
                value: 0.0,
                reason: "must be >= 1",
            });
        }
        Settings::<N_STATE> {
            max_steps: self.max_steps,
            ..Settings::new(self.rtol, self.atol)
        }
        .check()?;
        Ok(())
    }
}

impl Default for ManoeuvreConfig {
    fn default() -> Self {
        Self {
            kind: ManoeuvreKind::Whoops,
            road_seed: 1,
            road_class: None,
            whoops_amplitude: 0.2,
            whoops_wavelength: 3.6,
            whoops_count: 10,
            whoops_speeds: None,
            vertical_aid: None,
            pitch_aid: true,
            settle_time: 1.0,
            sample_rate: 500.0,
            rtol: 1e-4,
            atol: 1e-6,
            max_steps: 200_000,
            max_pitch: 1.0,
            speed_gain: 2.0,
            rider_mass: 75.0,
            rider: RiderChoice::B,
            jump: None,
            jump_speed: None,
            drive_power: None,
            active_rider: None,
        }
    }
}

/// Piecewise-linear target speed: knots $(t_i, v_i)$; constant outside.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SpeedPlan {
    t: [f64; 3],
    v: [f64; 3],
    n: usize,
}

impl SpeedPlan {
    fn eval(&self, t: f64) -> (f64, f64) {
        if t <= self.t[0] {
            return (self.v[0], 0.0);
        }
        for i in 1..self.n {
            if t <= self.t[i] {
                let a = (self.v[i] - self.v[i - 1]) / (self.t[i] - self.t[i - 1]);
                return (self.v[i - 1] + a * (t - self.t[i - 1]), a);
            }
        }
        (self.v[self.n - 1], 0.0)
    }
}

/// The road of a scenario as a [`Ground`].
/// Length of the jump section (the second) of a jump scenario's track \[m\].
fn jump_len(track: &Track) -> f64 {
    track.sections().get(1).map(|s| s.length()).unwrap_or(0.0)
}

#[derive(Debug, Clone, Copy)]
struct TrackGround<'a>(&'a Track);

impl Ground for TrackGround<'_> {
    #[inline]
    fn height(&self, x: f64) -> f64 {
        self.0.z(x)
    }
    #[inline]
    fn slope(&self, x: f64) -> f64 {
        self.0.dz_dx(x)
    }
}

/// The terminal events of a run: $g_0 = |\mu| - \mu_{max}$ (a flip) and, per suspension,
/// a quadratic positive outside $[-0.1, 1.2]$ of its stroke (front fork travel; rear shock
/// travel through the linkage).
struct Bounds {
    front_stroke: f64,
    rear_stroke: f64,
    shock: SuspensionSet,
    max_pitch: f64,
}

impl<const N: usize> core_math::ode::EventFunctions<N, 3> for Bounds {
    fn eval(&mut self, _t: f64, y: &[f64; N], g: &mut [f64; 3]) {
        let band = |v: f64, m: f64| {
            let (lo, hi) = (-0.1 * m, 1.2 * m);
            (v - lo) * (v - hi) / (m * m)
        };
        g[0] = y[MU].abs() - self.max_pitch;
        g[1] = band(y[ZF], self.front_stroke);
        g[2] = band(self.shock.shock(y[AR], 0.0).0, self.rear_stroke);
    }
}

/// Why a design is infeasible in a scenario.
#[derive(Debug, Clone, PartialEq)]
pub enum Infeasibility {
    /// The pitch exceeded `max_pitch` at time `t` \[s\].
    Flip {
        /// Time \[s\].
        t: f64,
    },
    /// A suspension left $[-0.1 z_M, 1.2 z_M]$ at time `t` \[s\].
    Stroke {
        /// `"front"` or `"rear"`.
        which: &'static str,
        /// Time \[s\].
        t: f64,
    },
    /// The integrator stopped at time `t` \[s\] with this status.
    Integration {
        /// The integrator's status.
        status: Status,
        /// Time reached \[s\].
        t: f64,
    },
}

impl std::fmt::Display for Infeasibility {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Infeasibility::Flip { t } => write!(f, "flip (pitch beyond the limit) at t = {t:.3} s"),
            Infeasibility::Stroke { which, t } => {
                write!(
                    f,
                    "{which} suspension far outside its stroke at t = {t:.3} s"
                )
            }
            Infeasibility::Integration { status, t } => {
                write!(f, "integration stopped ({status:?}) at t = {t:.3} s")
            }
        }
    }
}

/// The signals of one completed run over the manoeuvre window, at the sample rate.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trace {
    /// Time \[s\].
    pub t: Vec<f64>,
    /// Chassis centre-of-mass vertical acceleration $\ddot z_s$ (z down) \[m/s^2\].
    pub chassis_acceleration: Vec<f64>,
    /// Front normal force $N_f$ \[N\].
    pub normal_front: Vec<f64>,
    /// Rear normal force $N_r$ \[N\].
    pub normal_rear: Vec<f64>,
    /// Fork compression velocity $\dot z_f$ \[m/s\].
    pub front_velocity: Vec<f64>,
    /// Shock compression velocity $\dot s$ \[m/s\].
    pub rear_velocity: Vec<f64>,
    /// Fork compression $z_f$ \[m\].
    pub front_travel: Vec<f64>,
    /// Shock compression $s$ \[m\].
    pub rear_travel: Vec<f64>,
    /// Forward speed $\dot x_s$ \[m/s\].
    pub speed: Vec<f64>,
}

/// The active rider's side of one output sample (zeros for rider B).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RiderSample {
    /// Body centre of mass minus its nominal posture, ground axes \[m\].
    pub posture: [f64; 2],
    /// Body velocity relative to the chassis centre of mass, ground axes \[m/s\].
    pub velocity: [f64; 2],
    /// Total force on the chassis $F = L + A$ \[N\].
    pub force: [f64; 2],
    /// Its rate $\dot F$ \[N/s\].
    pub force_rate: [f64; 2],
    /// The pitch reference $\mu^*$ \[rad\].
    pub pitch_reference: f64,
    /// The muscles' share of the limb forces, $|L|$ and $|A|$ of the split of $F$ alone
    /// \[N\] (bounded by the rider's limits).
    pub muscle_limb: [f64; 2],
    /// The passive end-stop force (body at the end of its reach) \[N\].
    pub stop: [f64; 2],
    /// Body centre of mass relative to the chassis centre of mass $r$, ground axes \[m\]
    /// (zero for rider B, whose mass moves with the chassis centre of mass).
    pub offset: [f64; 2],
}

/// The rider's side of a run, per output sample (same grid as [`Trace`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RideTrace {
    /// Chassis pitch $\mu$ \[rad\].
    pub pitch: Vec<f64>,
    /// Front and rear tyre in contact (deflection > 0).
    pub contact: Vec<[bool; 2]>,
    /// Front and rear axle chainage \[m\].
    pub axle_x: Vec<[f64; 2]>,
    /// Front (fork) and rear (shock) travel as a fraction of the stroke (the feasibility
    /// band of a run is \[-0.1, 1.2\]).
    pub stroke_used: Vec<[f64; 2]>,
    /// Peg force on the chassis $(L_x, L_z)$ \[N\].
    pub peg: Vec<[f64; 2]>,
    /// Handlebar force on the chassis $(A_x, A_z)$ \[N\].
    pub bar: Vec<[f64; 2]>,
    /// Drive, front brake and rear brake torques \[N m\].
    pub controls: Vec<[f64; 3]>,
    /// The active rider's posture, force and force rate.
    pub rider: Vec<RiderSample>,
    /// Velocity of the centre of mass of bike and rider, ground axes ($z$ down) \[m/s\]
    /// (in a flight it falls at $g$ whatever the rider does: the rider's forces are
    /// internal; [`Manoeuvre::flights`]).
    pub com_velocity: Vec<[f64; 2]>,
    /// Chassis pitch rate $\dot\mu$ \[rad/s\] (nose up positive).
    pub pitch_rate: Vec<f64>,
    /// Wheel spin rates relative to fork and swingarm, front and rear \[rad/s\].
    pub spin: Vec<[f64; 2]>,
    /// Angular momentum of bike and rider about their common centre of mass (pitch, nose
    /// up positive) \[N m s\]: the bodies' rotations (the wheels' with their spin), their
    /// centres of mass' motion about it, the rider's body as a point mass. In a flight it
    /// is constant whatever the rider does (gravity acts at the centre of mass, the
    /// rider's forces and the wheel torques are internal; [`Manoeuvre::flights`]).
    pub angular_momentum: Vec<f64>,
}

impl RideTrace {
    /// The flights: runs of samples with both tyres off the ground, as (first, last) sample
    /// indices, inclusive, in order.
    pub fn flights(&self) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        let mut start = None;
        for (k, c) in self.contact.iter().enumerate() {
            match (*c == [false, false], start) {
                (true, None) => start = Some(k),
                (false, Some(i)) => {
                    out.push((i, k - 1));
                    start = None;
                }
                _ => {}
            }
        }
        if let Some(i) = start {
            out.push((i, self.contact.len() - 1));
        }
        out
    }
}

/// A run with the rider's side ([`Manoeuvre::ride`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Ride {
    /// The run reached the end of the window.
    Completed {
        /// The objectives' trace.
        trace: Trace,
        /// The rider's side.
        ride: RideTrace,
    },
    /// The run stopped (flip, stroke, integration).
    Infeasible {
        /// Why.
        why: Infeasibility,
        /// The rider's side up to the stop (the samples of the window reached).
        ride: RideTrace,
    },
}

/// What a jump measures ([`Manoeuvre::jump_summary`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JumpSummary {
    /// Start of the flight \[s\].
    pub takeoff: f64,
    /// Duration of the longest flight \[s\].
    pub flight_time: f64,
    /// Touchdown of the front and the rear wheel after it \[s\] (`None`: not in the window).
    pub touchdown: [Option<f64>; 2],
    /// Chassis pitch at the first touchdown \[rad\].
    pub landing_pitch: f64,
    /// Slope angle of the terrain under the first wheel down \[rad\].
    pub landing_slope: f64,
    /// Slope angle of the terrain under each wheel at its touchdown \[rad\] (NaN: none).
    pub touchdown_slope: [f64; 2],
    /// Which wheel touched first.
    pub first_wheel: &'static str,
}

/// One flight of a ride, both wheels off the ground ([`Manoeuvre::flights`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Flight {
    /// Time of the last sample with a wheel on the ground before the flight \[s\].
    pub takeoff: f64,
    /// From the take-off to the first sample with a wheel down \[s\] (to the window's end
    /// if it did not land: `landed` false).
    pub duration: f64,
    /// Whether a wheel touched down inside the window.
    pub landed: bool,
    /// On whoops: the phase of the last wheel to leave at its axle's chainage (0 a trough,
    /// 0.5 a crest); NaN off whoops or outside the whoops section.
    pub takeoff_phase: f64,
    /// The last wheel to leave: 0 the front, 1 the rear (the rear when both left between
    /// the same two samples).
    pub last_wheel: usize,
    /// Upward velocity of the centre of mass of bike and rider at take-off \[m/s\].
    pub climb_rate: f64,
    /// The ballistic flight of that centre of mass back to its take-off height,
    /// $2\max(v_{up}, 0)/g$ \[s\]: the rider cannot shorten it (its forces are internal),
    /// only move the bike against the centre of mass ([`rider_flight_drop`]).
    pub ballistic_time: f64,
    /// Distance flown by the front axle in whoop wavelengths; NaN off whoops.
    pub wavelengths: f64,
}

/// The largest upward velocity \[m/s\] of the centre of mass at take-off from a crest with
/// which its ballistic flight, $2 v_{up}/g$, returns to the take-off height within one
/// wavelength $\lambda$ at forward speed $v$: $v_{up} \le g\lambda/(2v)$. A bike that leaves
/// a crest climbing faster cannot touch the next crest (issue 18; 3.6 m whoops at 13.4 m/s:
/// 1.32 m/s, at 10.2 m/s: 1.73 m/s).
pub fn crest_to_crest_climb_rate(speed: f64, wavelength: f64, gravity: f64) -> f64 {
    gravity * wavelength / (2.0 * speed)
}

/// The farthest the rider can move the bike downward against the centre of mass of bike
/// and rider during a flight \[m\]: the body's vertical travel between its end stops,
/// $2\Delta z$ ($\Delta z$ the vertical reach), shared by the masses,
/// $2\Delta z\, m_r/(m_b + m_r)$ (momentum: the rider's forces are internal, the centre
/// of mass is ballistic whatever the legs do). Default rider (0.2 m reach, 75 kg) on the
/// Table 3.2.2 bike (111 kg): 0.16 m, from full crouch to full extension.
pub fn rider_flight_drop(vertical_reach: f64, rider_mass: f64, bike_mass: f64) -> f64 {
    2.0 * vertical_reach * rider_mass / (rider_mass + bike_mass)
}

/// The largest angular momentum \[N m s\] a drive of at most `max_torque` \[N m\] and
/// `power` \[W\] can give the rear wheel in a flight of `duration` \[s\] from the spin rate
/// `spin0` \[rad/s\], and the time integral of it \[N m s^2\] (issue 18, session 12: the
/// engine's power in the air).
///
/// In the air the drive torque only spins the free wheel up, $I_w\dot\omega = T$, and its
/// reaction $-T$ turns the rest of the bike nose-up: the wheel's gain
/// $H(t) = I_w(\omega(t) - \omega_0)$ is what the throttle can give the chassis. The largest
/// torque is $T = \min(T_{max}, P/\omega)$ (`RiderThrottle::with_power_limit`), so below
/// $\omega_c = P/T_{max}$ the wheel spins up at $T_{max}$ and above it at full power,
/// $\tfrac12 I_w(\omega^2 - \omega_c^2) = P(t - t_c)$:
///
/// $$ H(t) = I_w\Big(\sqrt{\omega_c^2 + 2P(t - t_c)/I_w} - \omega_0\Big), \qquad
///    \int_0^T H\,dt = H_c(T - t_c) + I_w\Big[\frac{(\omega_c^2 + a\tau)^{3/2} - \omega_c^3}{3a/2}
///    - \omega_c\tau\Big] + \tfrac12 T_{max}t_c^2, $$
///
/// $a = 2P/I_w$, $\tau = T - t_c$, $H_c = T_{max}t_c$ (with $t_c = 0$, $\omega_c = \omega_0$
/// when $\omega_0 \ge \omega_c$). The integral bounds the pitch change the throttle can make
/// over the flight on a body of pitch inertia $I$: $\Delta\mu \le \int H\,dt / I$. Rear
/// wheel of the Table 3.2.2 bike (0.7 kg m^2) at 44.7 rad/s (13.4 m/s), 38 kW, 1500 N m, a
/// 0.65 s flight: 157 N m s and 63 N m s^2; the torque limit alone: 975 N m s and
/// 317 N m s^2 (test `wheel_momentum_bound_is_the_spin_up`). `power` infinite: the torque
/// limit alone; `power`, `max_torque` or `wheel_inertia` not > 0: (0, 0).
pub fn wheel_momentum_bound(
    power: f64,
    max_torque: f64,
    wheel_inertia: f64,
    spin0: f64,
    duration: f64,
) -> (f64, f64) {
    let (i_w, t_end) = (wheel_inertia, duration.max(0.0));
    if !(power > 0.0 && max_torque > 0.0 && i_w > 0.0) {
        // no drive (or no wheel to spin): nothing to give
        return (0.0, 0.0);
    }
    let omega_c = (power / max_torque).max(spin0);
    // the torque-limited phase up to omega_c
    let t_c = (i_w * (omega_c - spin0) / max_torque).min(t_end);
    let h_c = max_torque * t_c;
    let int_c = 0.5 * max_torque * t_c * t_c;
    let tau = t_end - t_c;
    if tau <= 0.0 || !power.is_finite() {
        let h = max_torque * t_end;
        return (h, 0.5 * max_torque * t_end * t_end);
    }
    let w_c = spin0 + h_c / i_w;
    let a = 2.0 * power / i_w;
    let w_end = (w_c * w_c + a * tau).sqrt();
    let h = i_w * (w_end - spin0);
    let int = int_c
        + h_c * tau
        + i_w * ((w_end * w_end * w_end - w_c * w_c * w_c) / (1.5 * a) - w_c * tau);
    (h, int)
}

/// How far past a whoop's crest a wheel can follow the falling side, at best (issue 18,
/// "why the wheels are off the ground"): the phase (0.5 the crest, 0.75 the steepest point
/// of the falling side, 1 the trough) at which the terrain $y = a(1 + \cos kvt)$ after the
/// crest falls away from the wheel.
///
/// The most favourable case is taken: the suspension compressed to `start` (a fraction of
/// the stroke) at the crest, the chassis above the wheel falling from rest at
/// $g + a_{extra}$ (`extra_acceleration` \[m/s^2\]: the rider pushing the bike down; the
/// tyres only push, so the bike's centre of mass can fall no faster than $g$ otherwise), a
/// massless wheel, and the suspension extending as fast as its spring can drive the rebound
/// damper: $\dot s = -D^{-1}(F_s(s))$ (element compression $s$, `ratio` = $ds/dz_{wheel}$:
/// 1 for the fork, the linkage's for the shock). The wheel stays on while its extension
/// plus the chassis' fall reaches the terrain's drop below the crest. 0.3 m x 3.6 m whoops,
/// reference suspension, full stroke, rider pushing 1500 N on the 111 kg bike: at 13.4 m/s
/// the fork leaves at 0.69 and the shock at 0.65 (docs/models/rider-controller.md).
#[allow(clippy::too_many_arguments)]
pub fn crest_follow_phase(
    speed: f64,
    amplitude: f64,
    wavelength: f64,
    spring: &Spring,
    damper: &QuadriLinearDamper,
    stroke: f64,
    ratio: f64,
    start: f64,
    gravity: f64,
    extra_acceleration: f64,
) -> f64 {
    let k = std::f64::consts::TAU / wavelength;
    // the rebound speed at which the damper balances the spring force f > 0 (the damper's
    // force is monotone in the velocity: bisection on [-100, 0] m/s)
    let rebound = |f: f64| {
        let (mut lo, mut hi) = (-100.0f64, 0.0f64);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if damper.force(mid) + f < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        -0.5 * (lo + hi)
    };
    let s0 = start * stroke;
    let (mut s, mut t) = (s0, 0.0);
    let dt = 1e-5;
    let t_end = 0.5 * wavelength / speed;
    while t < t_end {
        let extension = (s0 - s) / ratio;
        let fall = 0.5 * (gravity + extra_acceleration) * t * t;
        let drop = amplitude * (1.0 - (k * speed * t).cos());
        if extension + fall < drop {
            break;
        }
        let v = rebound(spring.force(s).max(0.0));
        s = (s - v * dt).max(0.0);
        t += dt;
    }
    0.5 + (k * speed * t.min(t_end)) / std::f64::consts::TAU
}

/// What a ride measures (issue 18's figures), from a [`Trace`] and its [`RideTrace`]
/// ([`Manoeuvre::summarise`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RideSummary {
    /// Fraction of the window with the front, the rear, at least one and both wheels in
    /// contact.
    pub contact_fraction: [f64; 4],
    /// On whoops: fraction of the contact samples of each wheel (front, rear, both together)
    /// on the crest side of a bump, within a quarter wavelength of a crest; `None` off
    /// whoops.
    pub crest_fraction: Option<[f64; 3]>,
    /// On whoops: contact samples per eighth of the wavelength, phase 0 at a trough, 0.5 at
    /// a crest (front row, rear row).
    pub phase_histogram: Option<[[usize; 8]; 2]>,
    /// Fork and shock velocity ranges `[[min, max]; 2]` \[m/s\].
    pub suspension_velocity: [[f64; 2]; 2],
    /// Largest peg force $|L|$ and bar force $|A|$ \[N\], and the smallest $L_z$ \[N\].
    pub peak_rider_force: [f64; 3],
    /// Largest force rate $|\dot F_i|$ \[N/s\] (active rider).
    pub peak_force_rate: f64,
    /// Largest muscle limb forces $|L|$, $|A|$ \[N\] (active rider; the split of $F$).
    pub peak_muscle_force: [f64; 2],
    /// Largest end-stop force magnitude \[N\] and the fraction of the window at an end
    /// stop (active rider).
    pub end_stop: [f64; 2],
    /// Largest posture excursion $|r - r_0|$ fore-aft and vertical \[m\] (active rider).
    pub posture_range: [f64; 2],
    /// Pitch range `[min, max]` \[rad\].
    pub pitch_range: [f64; 2],
    /// Number of samples.
    pub samples: usize,
}

/// A simulation's outcome.
#[derive(Debug, Clone, PartialEq)]
pub enum Run {
    /// The run completed; the window's signals.
    Completed(Trace),
    /// The design is infeasible.
    Infeasible(Infeasibility),
}

/// The reference indices of a scenario (design $x = 1$).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReferenceIndices {
    /// rms4 of $\ddot z_s$ \[m/s^2\].
    pub rms4_acceleration: f64,
    /// rms8 of $N_f + N_r$ \[N\].
    pub rms8_normal_force: f64,
}

/// Objectives and side results of a feasible design.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Objectives {
    /// Comfort $J_1$ (eq. 5.2.8).
    pub j1: f64,
    /// Road holding $J_2$ (eq. 5.2.9).
    pub j2: f64,
    /// Bottom-outs: entries of either suspension into its last 2 % of stroke.
    pub bottom_outs: usize,
    /// Largest fork compression over the window as a fraction of the stroke.
    pub front_stroke_used: f64,
    /// Largest shock compression over the window as a fraction of the stroke.
    pub rear_stroke_used: f64,
}

/// The result of [`Manoeuvre::evaluate`].
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Feasible, with its objectives.
    Feasible(Objectives),
    /// Infeasible, with the reason.
    Infeasible(Infeasibility),
}

impl Outcome {
    /// The objectives of a feasible design.
    pub fn objectives(&self) -> Option<&Objectives> {
        match self {
            Outcome::Feasible(o) => Some(o),
            Outcome::Infeasible(_) => None,
        }
    }
}

/// One scenario of 5.2.1 (a manoeuvre on its road with its speed plan and aids), ready to
/// simulate designs (immutable: `Sync`, evaluations in parallel).
#[derive(Debug, Clone)]
pub struct Manoeuvre {
    bike: Bike,
    suspension: SuspensionSet,
    cfg: ManoeuvreConfig,
    track: Track,
    plan: SpeedPlan,
    window: (f64, f64),
    pitch_aid: Option<Aid>,
    vertical_aid: Option<Aid>,
    max_drive: f64,
    max_brake: f64,
    /// Start chainage \[m\] and geometry of the whoops section (whoops only).
    whoops: Option<(f64, Whoops)>,
}

impl Manoeuvre {
    /// The scenario `cfg` for `bike` with the reference suspension `suspension`.
    ///
    /// Errors: a setting outside its range (named), an invalid suspension.
    pub fn new(bike: &Bike, suspension: SuspensionSet, cfg: &ManoeuvreConfig) -> Result<Self> {
        cfg.check()?;
        let suspension = suspension.check()?;
        let c = bike.config();
        let wb = c.wheelbase;
        let ts = cfg.settle_time;
        let (plan, window, track, max_drive, max_brake, whoops) = match cfg.kind {
            ManoeuvreKind::Braking | ManoeuvreKind::Acceleration => {
                let braking = cfg.kind == ManoeuvreKind::Braking;
                let (v0, v1, dur) = if braking {
                    (10.0, 4.0, 2.0)
                } else {
                    (7.2, 11.1, 1.0)
                };
                let class =
                    cfg.road_class
                        .unwrap_or(if braking { IsoClass::D } else { IsoClass::C });
                // the front axle meets the rough road as the manoeuvre starts
                let lead = wb + v0 * ts;
                let length = 0.5 * (v0 + v1) * dur + wb + 10.0;
                let stream = stream_id(&[0x5ce7, cfg.kind as u64]);
                let rough = IsoRoad::new(class, length.max(100.0), 0.05, cfg.road_seed, stream)
                    .synthesize()?;
                // start the road at its own level 0 (continuous with the run-in)
                let z0 = rough.z()[0];
                let z: Vec<f64> = rough.z().iter().map(|z| z - z0).collect();
                let rough = road::profile::Profile::uniform(0.0, 0.05, z)?;
                let track = Track::new(vec![
                    Section::Flat { length: lead },
                    Section::Profile(rough),
                ])?;
                let plan = SpeedPlan {
                    t: [ts, ts + dur, ts + dur],
                    v: [v0, v1, v1],
                    n: 2,
                };
                (plan, (ts, ts + dur), track, 1500.0, 3000.0, None)
            }
            ManoeuvreKind::Whoops => {
                let w = Whoops::new(
                    cfg.whoops_count,
                    cfg.whoops_wavelength,
                    cfg.whoops_amplitude,
                    WhoopShape::Sinusoidal,
                )?;
                let [v0, v1, v2] = cfg.whoops_speeds.unwrap_or(WHOOPS_SPEEDS);
                let lead = wb + v0 * ts;
                let half = 0.5 * w.length();
                let t1 = half / (0.5 * (v0 + v1));
                let t2 = half / (0.5 * (v1 + v2));
                // the window lasts until the rear axle leaves the whoops
                let end = ts + t1 + t2 + wb / v2;
                let track = Track::new(vec![
                    Section::Flat { length: lead },
                    Section::Whoops(w),
                    Section::Flat { length: 20.0 },
                ])?;
                let plan = SpeedPlan {
                    t: [ts, ts + t1, ts + t1 + t2],
                    v: [v0, v1, v2],
                    n: 3,
                };
                (plan, (ts, end), track, 1500.0, 3000.0, Some((lead, w)))
            }
            ManoeuvreKind::Jump => {
                let v = cfg.jump_speed.unwrap_or(JUMP_SPEED);
                let jump = cfg.jump.clone().unwrap_or_else(default_jump).check()?;
                // a run-up of 1 s at speed before the ramp
                let lead = wb + v * ts + v;
                let track = Track::new(vec![
                    Section::Flat { length: lead },
                    jump,
                    Section::Flat {
                        length: JUMP_RUN_OUT + 20.0,
                    },
                ])?;
                let end = ts + (v + jump_len(&track) + JUMP_RUN_OUT) / v;
                let plan = SpeedPlan {
                    t: [ts, end, end],
                    v: [v, v, v],
                    n: 2,
                };
                (plan, (ts, end), track, 1500.0, 3000.0, None)
            }
        };
        let mut sc = Self {
            bike: bike.clone(),
            suspension,
            cfg: cfg.clone(),
            track,
            plan,
            window,
            pitch_aid: None,
            vertical_aid: None,
            max_drive,
            max_brake,
            whoops,
        };
        if cfg.kind == ManoeuvreKind::Whoops {
            let fc = sc.suspension.forward_config(bike)?;
            let model = ForwardModel::new(
                bike,
                &fc,
                TrackGround(&sc.track),
                crate::forward::NoRider,
                crate::forward::Coast,
            )?;
            let y0 = model.resting_state(sc.plan.v[0]);
            let q = Q::from_column_slice(&y0[0..5]);
            if cfg.pitch_aid {
                sc.pitch_aid = Some(Aid::thesis_pitch(bike.mass_matrix(&q)[(MU, MU)]));
            }
            let vertical = cfg
                .vertical_aid
                .unwrap_or(cfg.whoops_amplitude >= 0.3 - 1e-12);
            if vertical {
                sc.vertical_aid = Some(Aid::thesis_vertical(
                    bike.mass(),
                    cfg.rider_mass * c.gravity,
                    y0[1] - 2.0 * cfg.whoops_amplitude,
                ));
            }
        }
        Ok(sc)
    }

    /// The settings.
    pub fn config(&self) -> &ManoeuvreConfig {
        &self.cfg
    }

    /// The reference suspension.
    pub fn suspension(&self) -> &SuspensionSet {
        &self.suspension
    }

    /// The manoeuvre window $[t_0, t_1]$ \[s\] over which the objectives are computed.
    pub fn window(&self) -> (f64, f64) {
        self.window
    }

    /// The scenario with another reference suspension (e.g. other knees).
    pub fn with_suspension(&self, suspension: SuspensionSet) -> Result<Self> {
        let mut s = self.clone();
        s.suspension = suspension.check()?;
        Ok(s)
    }

    /// Simulates design `x`. Errors: a gain not finite and > 0. Numerical failures and
    /// flips are [`Run::Infeasible`].
    pub fn simulate(&self, x: &Design) -> Result<Run> {
        // the same run as `ride`, without the rider's side (issue 18, cost: the trace's
        // samples are the same evaluations, bit for bit)
        Ok(match self.run(x, false)? {
            Ride::Completed { trace, .. } => Run::Completed(trace),
            Ride::Infeasible { why, .. } => Run::Infeasible(why),
        })
    }

    /// Simulates design `x` as [`Manoeuvre::simulate`] does, with the rider's side of the
    /// run ([`RideTrace`]: pitch, wheel contacts and positions, peg and bar forces, the
    /// active rider's posture and force rates) for [`RideSummary`]. The trace of an
    /// infeasible run is kept up to its end.
    pub fn ride(&self, x: &Design) -> Result<Ride> {
        self.run(x, true)
    }

    /// The run of design `x`: with `with_ride`, the rider's side too ([`Manoeuvre::ride`]);
    /// without it, an empty [`RideTrace`] ([`Manoeuvre::simulate`]: the objectives need
    /// the [`Trace`] only). The integration and the samples' evaluations are the same
    /// either way.
    fn run(&self, x: &Design, with_ride: bool) -> Result<Ride> {
        let sus = self.suspension.with_design(x)?;
        let mut fc = sus.forward_config(&self.bike)?;
        if self.cfg.rider == RiderChoice::B {
            fc.pitch_aid = self.pitch_aid;
            fc.vertical_aid = self.vertical_aid;
        }
        let bike = &self.bike;
        let c = bike.config();
        let m_r = self.cfg.rider_mass;
        let plan = self.plan;
        let ground = TrackGround(&self.track);
        let ctl = SpeedController {
            target: move |t: f64| plan.eval(t),
            mass: bike.mass() + m_r,
            radius: c.rear_radius,
            gain: self.cfg.speed_gain,
            front_share: 0.7,
            max_drive: self.max_drive,
            max_brake: self.max_brake,
        };
        match self.cfg.rider {
            RiderChoice::B => {
                // Rider B (eq. 4.3.11) in the loop: -m_r x_dd_s solved exactly, zero when
                // both wheels are off the ground (crate::rider_loop)
                let rider = RiderBLoop::new(
                    rider::RiderBConfig {
                        mass: m_r,
                        gravity: c.gravity,
                        com: None,
                    }
                    .check()
                    .map_err(|_| Error::Parameter {
                        name: "rider_mass",
                        value: m_r,
                        reason: "must be finite and > 0",
                    })?,
                )
                .with_points(c.footpeg, c.handlebar);
                let mut model = ForwardModel::new(bike, &fc, ground, rider, ctl)?;
                let y0 = model.resting_state(plan.v[0]);
                let ode = Dopri5::new(Settings {
                    max_steps: self.cfg.max_steps,
                    ..Settings::new(self.cfg.rtol, self.cfg.atol)
                })?;
                let out = self.integrate(&sus, |span, grid, obs, events| {
                    Ok(ode.integrate_with_events(&mut model, span, &y0, grid, obs, events)?)
                })?;
                self.collect(out, &sus, with_ride, |t, y| {
                    let ev = model.evaluate(t, y);
                    (ev, RiderSample::default())
                })
            }
            RiderChoice::Active => {
                let ar = rider::active::ActiveRiderConfig {
                    mass: m_r,
                    gravity: c.gravity,
                    peg: c.footpeg,
                    bar: c.handlebar,
                    ..self.cfg.active_rider.unwrap_or_default()
                }
                .check()?;
                let throttle = RiderThrottle::new(ctl, self.max_drive, self.max_brake, 0.7)
                    .with_power_limit(self.cfg.drive_power);
                let mut model = ActiveRiderCoupled::with_throttle(bike, &fc, ground, ar, throttle)?;
                let y0 = model.resting_state(plan.v[0]);
                let ode = Dopri5::new(Settings::<N_ACTIVE_COUPLED> {
                    max_steps: self.cfg.max_steps,
                    ..Settings::new(self.cfg.rtol, self.cfg.atol)
                })?;
                // the rider's perception held per period (active_rider::ActiveRiderCoupled::
                // integrate); the samples re-evaluated with the value held when they were made
                let mut holds = Vec::new();
                let out = self.integrate(&sus, |span, grid, obs, events| {
                    let (sol, h) = model.integrate(&ode, span, &y0, grid, obs, events)?;
                    holds = h;
                    Ok(sol)
                })?;
                let nominal = ar.nominal_com();
                self.collect(out, &sus, with_ride, |t, y| {
                    model.hold_reference(held_at(&holds, t));
                    let e = model.evaluate(t, y);
                    if !with_ride {
                        return (e.bike, RiderSample::default());
                    }
                    let rs = RiderSample {
                        velocity: [y[N_STATE + 2], y[N_STATE + 3]],
                        offset: [y[N_STATE], y[N_STATE + 1]],
                        posture: [y[N_STATE] - nominal[0], y[N_STATE + 1] - nominal[1]],
                        force: [y[N_STATE + 4], y[N_STATE + 5]],
                        force_rate: [e.rider_derivative[4], e.rider_derivative[5]],
                        pitch_reference: e.pitch_reference,
                        muscle_limb: {
                            let ya: [f64; 6] = std::array::from_fn(|i| y[N_STATE + i]);
                            let sc = y[MU].sin_cos();
                            let m = ar.split(ar.muscle_force(&ya, sc), ya, sc);
                            [m.l_x.hypot(m.l_z), m.a_x.hypot(m.a_z)]
                        },
                        stop: {
                            let ya: [f64; 6] = std::array::from_fn(|i| y[N_STATE + i]);
                            ar.stop_force(&ya)
                        },
                    };
                    (e.bike, rs)
                })
            }
        }
    }

    /// Integrates over the scenario with the terminal events of a flip and of a suspension
    /// far outside its stroke ([`Bounds`]): `run` integrates the model over the span it is
    /// given, sending the window's grid to the observer; the samples and how the
    /// integration ended.
    #[allow(clippy::type_complexity)]
    fn integrate<const N: usize>(
        &self,
        sus: &SuspensionSet,
        run: impl FnOnce(
            (f64, f64),
            Grid<'_>,
            &mut dyn FnMut(f64, &[f64; N]),
            &mut Events<Bounds, 3>,
        ) -> Result<core_math::ode::Solution<N>>,
    ) -> Result<(Vec<(f64, [f64; N])>, Option<Infeasibility>)> {
        let mut events = Events::new(
            Bounds {
                front_stroke: sus.front_stroke,
                rear_stroke: sus.rear_stroke,
                shock: sus.clone(),
                max_pitch: self.cfg.max_pitch,
            },
            [EventSpec::new(Direction::Rising, true); 3],
        );
        let (t0, t1) = self.window;
        let dt = 1.0 / self.cfg.sample_rate;
        let mut states: Vec<(f64, [f64; N])> = Vec::with_capacity(((t1 - t0) / dt) as usize + 2);
        let mut obs = |t: f64, y: &[f64; N]| states.push((t, *y));
        let sol = run(
            (0.0, t1),
            Grid::Uniform { start: t0, dt },
            &mut obs,
            &mut events,
        )?;
        let why = match sol.status {
            Status::Finished => None,
            Status::TerminalEvent { index } => Some(match index {
                0 => Infeasibility::Flip { t: sol.t },
                1 => Infeasibility::Stroke {
                    which: "front",
                    t: sol.t,
                },
                _ => Infeasibility::Stroke {
                    which: "rear",
                    t: sol.t,
                },
            }),
            status => Some(Infeasibility::Integration { status, t: sol.t }),
        };
        Ok((states, why))
    }

    /// The traces of the samples `out.0` (each evaluated by `eval`), completed or infeasible
    /// as `out.1` says.
    fn collect<const N: usize>(
        &self,
        out: (Vec<(f64, [f64; N])>, Option<Infeasibility>),
        sus: &SuspensionSet,
        with_ride: bool,
        mut eval: impl FnMut(f64, &[f64; N]) -> (crate::forward::Evaluation, RiderSample),
    ) -> Result<Ride> {
        let (states, why) = out;
        let n = states.len();
        let mut tr = Trace {
            t: Vec::with_capacity(n),
            chassis_acceleration: Vec::with_capacity(n),
            normal_front: Vec::with_capacity(n),
            normal_rear: Vec::with_capacity(n),
            front_velocity: Vec::with_capacity(n),
            rear_velocity: Vec::with_capacity(n),
            front_travel: Vec::with_capacity(n),
            rear_travel: Vec::with_capacity(n),
            speed: Vec::with_capacity(n),
        };
        let mut ride = RideTrace::default();
        let mut why = why;
        for (t, y) in &states {
            let (ev, rs) = eval(*t, y);
            let cf = ev.contact;
            if why.is_none() && !ev.qdd.iter().all(|v| v.is_finite()) {
                why = Some(Infeasibility::Integration {
                    status: Status::NonFiniteState,
                    t: *t,
                });
            }
            tr.t.push(*t);
            tr.chassis_acceleration.push(ev.qdd[ZS]);
            tr.normal_front.push(cf.normal[0]);
            tr.normal_rear.push(cf.normal[1]);
            tr.front_velocity.push(y[5 + ZF]);
            let (s_travel, s_rate) = sus.shock(y[AR], y[5 + AR]);
            tr.rear_velocity.push(s_rate);
            tr.front_travel.push(y[ZF]);
            tr.rear_travel.push(s_travel);
            tr.speed.push(y[5]);
            if !with_ride {
                continue;
            }
            let q = Q::from_column_slice(&y[0..5]);
            // Bike::axles is [rear, front]; the trace is [front, rear] as the contacts
            let [rear_axle, front_axle] = self.bike.axles(&q, &Q::zeros());
            ride.pitch.push(y[MU]);
            ride.contact.push([cf.touching(0), cf.touching(1)]);
            ride.axle_x
                .push([front_axle.position[0], rear_axle.position[0]]);
            ride.stroke_used
                .push([y[ZF] / sus.front_stroke, s_travel / sus.rear_stroke]);
            ride.peg.push(ev.rider.peg());
            ride.bar.push(ev.rider.bar());
            ride.controls.push([
                ev.controls.drive,
                ev.controls.brake_front,
                ev.controls.brake_rear,
            ]);
            // the centre of mass of bike and rider (the rider's body at the chassis centre
            // of mass plus its relative velocity; rider B's mass moves with the chassis)
            let qd = Q::from_column_slice(&y[5..10]);
            let mut p = [
                self.cfg.rider_mass * (y[5] + rs.velocity[0]),
                self.cfg.rider_mass * (y[6] + rs.velocity[1]),
            ];
            for body in crate::kinematics::Body::ALL {
                let (mass, _) = self.bike.body_inertia(body);
                let v = self.bike.body(body, &q, &qd).com.jacobian * qd;
                p[0] += mass * v[0];
                p[1] += mass * v[1];
            }
            let m_total = self.bike.mass() + self.cfg.rider_mass;
            let v_com = [p[0] / m_total, p[1] / m_total];
            ride.com_velocity.push(v_com);
            ride.pitch_rate.push(y[5 + MU]);
            ride.spin.push([y[11], y[10]]);
            ride.angular_momentum
                .push(self.angular_momentum(&q, &qd, [y[10], y[11]], &rs, v_com));
            ride.rider.push(rs);
        }
        Ok(match why {
            None => Ride::Completed { trace: tr, ride },
            Some(why) => Ride::Infeasible { why, ride },
        })
    }

    /// The angular momentum of bike and rider about their common centre of mass (pitch,
    /// nose up positive, \[N m s\]; [`RideTrace::angular_momentum`]) at coordinates `q`,
    /// rates `qd`, wheel spins `spin` $[\dot\theta_r, \dot\theta_f]$ relative to swingarm
    /// and fork, the rider's sample `rs` (its body a point mass at the chassis centre of
    /// mass plus [`RiderSample::offset`]) and the common centre of mass' velocity `v_com`:
    ///
    /// $$ L_G = \sum_b \big(I_b \omega_b + m_b\,(r_b - r_G)\times(v_b - v_G)\big)
    ///        + m_r (r_r - r_G)\times(v_r - v_G) - I_1\dot\theta_r - I_4\dot\theta_f, $$
    ///
    /// $a\times b = a_z b_x - a_x b_z$ (ground axes, $z$ down: about $+y$, nose up), the
    /// wheels' absolute rate their carrier's minus the spin (a wheel rolling forward turns
    /// nose-down).
    fn angular_momentum(
        &self,
        q: &Q,
        qd: &Q,
        spin: [f64; 2],
        rs: &RiderSample,
        v_com: [f64; 2],
    ) -> f64 {
        use crate::kinematics::Body;
        let c = self.bike.config();
        let m_r = self.cfg.rider_mass;
        let mut parts = Vec::with_capacity(5);
        let mut rot = 0.0;
        let mut chassis = [0.0; 4];
        for body in Body::ALL {
            let (mass, inertia) = self.bike.body_inertia(body);
            let k = self.bike.body(body, q, qd);
            let v = k.com.jacobian * qd;
            rot += inertia * k.angular_jacobian.dot(qd);
            let pv = [k.com.position[0], k.com.position[1], v[0], v[1]];
            if body == Body::Chassis {
                chassis = pv;
            }
            parts.push((mass, pv));
        }
        parts.push((
            m_r,
            [
                chassis[0] + rs.offset[0],
                chassis[1] + rs.offset[1],
                chassis[2] + rs.velocity[0],
                chassis[3] + rs.velocity[1],
            ],
        ));
        let m_total: f64 = parts.iter().map(|p| p.0).sum();
        let g = parts.iter().fold([0.0; 2], |a, (m, pv)| {
            [a[0] + m * pv[0] / m_total, a[1] + m * pv[1] / m_total]
        });
        let orbital: f64 = parts
            .iter()
            .map(|(m, pv)| {
                let (rx, rz) = (pv[0] - g[0], pv[1] - g[1]);
                let (vx, vz) = (pv[2] - v_com[0], pv[3] - v_com[1]);
                m * (rz * vx - rx * vz)
            })
            .sum();
        rot + orbital - c.rear_wheel_inertia * spin[0] - c.front_wheel_inertia * spin[1]
    }

    /// The figures of a ride (issue 18): contact time per wheel, where along the bump the
    /// contacts happen, suspension velocity ranges, peak rider forces and force rates,
    /// posture and pitch ranges. Only the samples with the wheel inside the whoops count
    /// towards the phase figures.
    pub fn summarise(&self, trace: &Trace, ride: &RideTrace) -> RideSummary {
        let n = ride.pitch.len().min(trace.t.len());
        let nf = n.max(1) as f64;
        let mut contact = [0usize; 4];
        let mut hist = [[0usize; 8]; 2];
        let mut crest = [0usize; 2];
        let mut inside = [0usize; 2];
        let range = |v: &[f64]| {
            v.iter().fold([f64::INFINITY, f64::NEG_INFINITY], |a, &x| {
                [a[0].min(x), a[1].max(x)]
            })
        };
        let mut peak = [0.0f64, 0.0, f64::INFINITY];
        let (mut rate, mut posture) = (0.0f64, [0.0f64; 2]);
        let (mut muscle, mut stop, mut at_stop) = ([0.0f64; 2], 0.0f64, 0usize);
        for i in 0..n {
            let [f, r] = ride.contact[i];
            contact[0] += f as usize;
            contact[1] += r as usize;
            contact[2] += (f || r) as usize;
            contact[3] += (f && r) as usize;
            if let Some((start, w)) = &self.whoops {
                for (k, touching) in [f, r].into_iter().enumerate() {
                    let s = ride.axle_x[i][k] - start;
                    if touching && s > 0.0 && s < w.length() {
                        let phase = (s / w.wavelength()).fract();
                        hist[k][((phase * 8.0) as usize).min(7)] += 1;
                        inside[k] += 1;
                        crest[k] += ((phase - 0.5).abs() <= 0.25) as usize;
                    }
                }
            }
            let (l, a) = (ride.peg[i], ride.bar[i]);
            peak[0] = peak[0].max(l[0].hypot(l[1]));
            peak[1] = peak[1].max(a[0].hypot(a[1]));
            peak[2] = peak[2].min(l[1]);
            let rs = ride.rider[i];
            rate = rate.max(rs.force_rate[0].abs()).max(rs.force_rate[1].abs());
            posture[0] = posture[0].max(rs.posture[0].abs());
            posture[1] = posture[1].max(rs.posture[1].abs());
            muscle[0] = muscle[0].max(rs.muscle_limb[0]);
            muscle[1] = muscle[1].max(rs.muscle_limb[1]);
            let sf = rs.stop[0].hypot(rs.stop[1]);
            stop = stop.max(sf);
            at_stop += (sf > 0.0) as usize;
        }
        let frac = |a: usize, b: usize| if b == 0 { 0.0 } else { a as f64 / b as f64 };
        let whoops = self.whoops.is_some();
        RideSummary {
            contact_fraction: contact.map(|c| c as f64 / nf),
            crest_fraction: whoops.then(|| {
                [
                    frac(crest[0], inside[0]),
                    frac(crest[1], inside[1]),
                    frac(crest[0] + crest[1], inside[0] + inside[1]),
                ]
            }),
            phase_histogram: whoops.then_some(hist),
            suspension_velocity: [
                range(&trace.front_velocity[..n]),
                range(&trace.rear_velocity[..n]),
            ],
            peak_rider_force: peak,
            peak_force_rate: rate,
            peak_muscle_force: muscle,
            end_stop: [stop, at_stop as f64 / nf],
            posture_range: posture,
            pitch_range: range(&ride.pitch[..n]),
            samples: n,
        }
    }

    /// The figures of a jump (issue 18) from a ride's samples: the longest flight (both
    /// wheels off the ground), the touchdown of each wheel after it, the pitch at the first
    /// touchdown and the slope of the terrain there. `None` without a flight.
    pub fn jump_summary(&self, trace: &Trace, ride: &RideTrace) -> Option<JumpSummary> {
        let n = ride.contact.len().min(trace.t.len());
        let (mut best, mut start) = ((0usize, 0usize), None);
        for i in 0..n {
            let off = !ride.contact[i][0] && !ride.contact[i][1];
            match (off, start) {
                (true, None) => start = Some(i),
                (false, Some(s)) => {
                    if i - s > best.1 - best.0 {
                        best = (s, i);
                    }
                    start = None;
                }
                _ => {}
            }
        }
        let (s, e) = best;
        if e <= s {
            return None;
        }
        let touch_i = |k: usize| (e..n).find(|&i| ride.contact[i][k]);
        let touch = |k: usize| touch_i(k).map(|i| trace.t[i]);
        let slope_at = |k: usize| {
            touch_i(k)
                .map(|i| self.track.dz_dx(ride.axle_x[i][k]).atan())
                .unwrap_or(f64::NAN)
        };
        let first = if ride.contact[e][0] { 0 } else { 1 };
        let slope = self.track.dz_dx(ride.axle_x[e][first]);
        Some(JumpSummary {
            takeoff: trace.t[s],
            flight_time: trace.t[e] - trace.t[s],
            touchdown: [touch(0), touch(1)],
            landing_pitch: ride.pitch[e],
            landing_slope: slope.atan(),
            touchdown_slope: [slope_at(0), slope_at(1)],
            first_wheel: if first == 0 { "front" } else { "rear" },
        })
    }

    /// The flights of a ride (issue 18, "why the wheels are off the ground"): every stretch
    /// of samples with both wheels off the ground, with the upward velocity of the centre
    /// of mass of bike and rider at take-off ([`RideTrace::com_velocity`]) and, on whoops,
    /// where along the bump the last wheel left. A flight not landed inside the window has
    /// the duration up to the window's end.
    pub fn flights(&self, trace: &Trace, ride: &RideTrace) -> Vec<Flight> {
        let n = ride
            .contact
            .len()
            .min(trace.t.len())
            .min(ride.com_velocity.len());
        let g = self.bike.config().gravity;
        let mut out = Vec::new();
        let mut i = 1;
        while i < n {
            let [f0, r0] = ride.contact[i - 1];
            let off = |k: usize| !ride.contact[k][0] && !ride.contact[k][1];
            if (f0 || r0) && off(i) {
                let s = i - 1;
                let mut e = i;
                while e < n && off(e) {
                    e += 1;
                }
                let last = if r0 { 1 } else { 0 };
                let (phase, wavelengths) = match &self.whoops {
                    Some((start, w)) => {
                        let x = ride.axle_x[s][last] - start;
                        let phase = if x > 0.0 && x < w.length() {
                            (x / w.wavelength()).fract()
                        } else {
                            f64::NAN
                        };
                        let end = e.min(n - 1);
                        (
                            phase,
                            (ride.axle_x[end][0] - ride.axle_x[s][0]) / w.wavelength(),
                        )
                    }
                    None => (f64::NAN, f64::NAN),
                };
                let climb = -ride.com_velocity[s][1];
                out.push(Flight {
                    takeoff: trace.t[s],
                    duration: trace.t[e.min(n - 1)] - trace.t[s],
                    landed: e < n,
                    takeoff_phase: phase,
                    last_wheel: last,
                    climb_rate: climb,
                    ballistic_time: 2.0 * climb.max(0.0) / g,
                    wavelengths,
                });
                i = e;
            }
            i += 1;
        }
        out
    }

    /// The reference indices: the design $x = 1$ simulated in this scenario. Errors: the
    /// reference itself infeasible here (no normalisation is possible).
    pub fn reference(&self) -> Result<ReferenceIndices> {
        match self.simulate(&REFERENCE_DESIGN)? {
            Run::Completed(tr) => Ok(ReferenceIndices {
                rms4_acceleration: metrics::means::rms4(&tr.chassis_acceleration)?,
                rms8_normal_force: metrics::objectives::j2_reference(
                    &tr.normal_front,
                    &tr.normal_rear,
                )?,
            }),
            Run::Infeasible(_) => Err(Error::Parameter {
                name: "scenario",
                value: f64::NAN,
                reason: "the reference design is infeasible in this scenario",
            }),
        }
    }

    /// Objectives of design `x` against `reference` (eq. 5.2.8-5.2.9).
    pub fn evaluate(&self, x: &Design, reference: &ReferenceIndices) -> Result<Outcome> {
        match self.simulate(x)? {
            Run::Infeasible(i) => Ok(Outcome::Infeasible(i)),
            Run::Completed(tr) => Ok(Outcome::Feasible(self.objectives(&tr, reference)?)),
        }
    }

    /// Objectives of a completed trace against `reference`.
    pub fn objectives(&self, tr: &Trace, reference: &ReferenceIndices) -> Result<Objectives> {
        let j1 = metrics::objectives::j1(&tr.chassis_acceleration, reference.rms4_acceleration)?;
        let j2 = metrics::objectives::j2(
            &tr.normal_front,
            &tr.normal_rear,
            reference.rms8_normal_force,
        )?;
        let (zm, sm) = (self.suspension.front_stroke, self.suspension.rear_stroke);
        // an entry into the last 2 % of the stroke, no hysteresis (metrics::tuning's rule)
        let bottom = |v: &[f64], m: f64| -> Result<usize> {
            let params = metrics::tuning::BottomOutParams::new(0.98 * m, 0.0)?;
            let b = metrics::tuning::bottom_outs(v, &params)?;
            Ok(b.events as usize)
        };
        let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Ok(Objectives {
            j1,
            j2,
            bottom_outs: bottom(&tr.front_travel, zm)? + bottom(&tr.rear_travel, sm)?,
            front_stroke_used: max(&tr.front_travel) / zm,
            rear_stroke_used: max(&tr.rear_travel) / sm,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::BikeConfig;

    fn quick(kind: ManoeuvreKind) -> ManoeuvreConfig {
        ManoeuvreConfig {
            settle_time: 0.5,
            whoops_count: 3,
            ..ManoeuvreConfig::new(kind)
        }
    }

    /// The design gains scale exactly the slopes and spring gains they name.
    #[test]
    fn design_maps_onto_the_curves() {
        let bike = BikeConfig::default().check().unwrap();
        let s = SuspensionSet::reference(&bike);
        let mut x = REFERENCE_DESIGN;
        x[0] = 1.1;
        x[3] = 0.8; // c2: front compression high
        x[8] = 1.2; // c7: rear rebound low
        let d = s.with_design(&x).unwrap();
        assert_eq!(d.front_spring.force(0.1), 1.1 * s.front_spring.force(0.1));
        assert_eq!(d.rear_spring.force(0.05), s.rear_spring.force(0.05));
        assert_eq!(d.front_damper.compression_high, 0.8 * 808.0);
        assert_eq!(d.rear_damper.rebound_low, 1.2 * 8388.0);
        assert_eq!(d.front_damper.compression_low, 1460.0);
        x[4] = f64::NAN;
        assert!(matches!(
            s.with_design(&x),
            Err(Error::Parameter { name: "c3", .. })
        ));
        // eq. 5.2.1 reference: linear up to 2/3 of the stroke, F_M = 5/3 k z_M at z_M
        let k = bike.config().fork_stiffness;
        assert!((s.front_spring.force(0.2) - k * 0.2).abs() < 1e-9);
        assert!((s.front_spring.force(0.3) - 5.0 / 3.0 * k * 0.3).abs() < 1e-9);
    }

    #[test]
    fn speed_plan_is_piecewise_linear() {
        let p = SpeedPlan {
            t: [1.0, 3.0, 3.0],
            v: [10.0, 4.0, 4.0],
            n: 2,
        };
        assert_eq!(p.eval(0.5), (10.0, 0.0));
        assert_eq!(p.eval(2.0), (7.0, -3.0));
        assert_eq!(p.eval(4.0), (4.0, 0.0));
    }

    /// The reference design evaluates to J1 = J2 = 1 exactly (same run, same numbers), and
    /// the run tracks the braking target (10 -> 4 m/s) within 0.5 m/s at the end.
    #[test]
    fn reference_is_one_and_braking_tracks_the_speed() {
        let bike = BikeConfig::default().check().unwrap();
        let sc = Manoeuvre::new(
            &bike,
            SuspensionSet::reference(&bike),
            &quick(ManoeuvreKind::Braking),
        )
        .unwrap();
        let r = sc.reference().unwrap();
        let o = *sc
            .evaluate(&REFERENCE_DESIGN, &r)
            .unwrap()
            .objectives()
            .unwrap();
        assert_eq!((o.j1, o.j2), (1.0, 1.0));
        let Run::Completed(tr) = sc.simulate(&REFERENCE_DESIGN).unwrap() else {
            panic!("reference infeasible")
        };
        let v_end = *tr.speed.last().unwrap();
        assert!((v_end - 4.0).abs() < 0.5, "final speed {v_end}");
        // the normal forces carry bike + rider on average within 15 % (the braking and
        // the road's vertical motion change the mean only a little over 2 s)
        let w = (bike.mass() + 75.0) * 9.81;
        let mean: f64 = tr
            .normal_front
            .iter()
            .zip(&tr.normal_rear)
            .map(|(a, b)| a + b)
            .sum::<f64>()
            / tr.t.len() as f64;
        assert!((mean / w - 1.0).abs() < 0.15, "mean load {mean} vs {w}");
        // braking moves load to the front
        let nf: f64 = tr.normal_front.iter().sum::<f64>() / tr.t.len() as f64;
        assert!(nf > 0.5 * w, "front load {nf}");
    }

    /// A design far outside the bounds (springs at 5 %) bottoms the suspension out of its
    /// band: infeasible, reported, no panic. Whoops at 0.3 m.
    #[test]
    fn absurd_design_is_infeasible_not_a_panic() {
        let bike = BikeConfig::default().check().unwrap();
        let sc = Manoeuvre::new(
            &bike,
            SuspensionSet::reference(&bike),
            &ManoeuvreConfig {
                whoops_amplitude: 0.3,
                ..quick(ManoeuvreKind::Whoops)
            },
        )
        .unwrap();
        let mut x = [0.05; N_VARIABLES];
        x[0] = 0.02;
        x[1] = 0.02;
        let r = ReferenceIndices {
            rms4_acceleration: 1.0,
            rms8_normal_force: 1.0,
        };
        match sc.evaluate(&x, &r).unwrap() {
            Outcome::Infeasible(i) => eprintln!("infeasible as expected: {i}"),
            Outcome::Feasible(o) => panic!("feasible: {o:?}"),
        }
    }

    #[test]
    fn bad_settings_are_named() {
        let bike = BikeConfig::default().check().unwrap();
        let cfg = ManoeuvreConfig {
            sample_rate: 0.0,
            ..ManoeuvreConfig::default()
        };
        assert!(matches!(
            Manoeuvre::new(&bike, SuspensionSet::reference(&bike), &cfg),
            Err(Error::Parameter {
                name: "sample_rate",
                ..
            })
        ));
    }

    /// Quartile knees of the reference run (the CDF rule of `metrics::tuning`): compression
    /// knees > 0, rebound knees < 0, and by construction a quarter of the samples above
    /// each compression knee (type-7 quantile, within one sample); the manoeuvre with them
    /// has a feasible reference.
    #[test]
    fn quartile_knees_split_the_velocities_in_quarters() {
        let bike = BikeConfig::default().check().unwrap();
        let sc = Manoeuvre::new(
            &bike,
            SuspensionSet::reference(&bike),
            &quick(ManoeuvreKind::Acceleration),
        )
        .unwrap();
        let Run::Completed(tr) = sc.simulate(&REFERENCE_DESIGN).unwrap() else {
            panic!("reference infeasible")
        };
        let (f, r) = (
            metrics::tuning::knee_velocities(&tr.front_velocity).unwrap(),
            metrics::tuning::knee_velocities(&tr.rear_velocity).unwrap(),
        );
        let k = [f.compression, f.rebound, r.compression, r.rebound];
        assert!(
            k[0] > 0.0 && k[1] < 0.0 && k[2] > 0.0 && k[3] < 0.0,
            "{k:?}"
        );
        let n = tr.front_velocity.len() as f64;
        let above = tr.front_velocity.iter().filter(|&&v| v > k[0]).count() as f64;
        assert!((above - 0.25 * n).abs() <= 1.0 + 0.25, "{above} of {n}");
        let s2 = sc.suspension().with_knees(k).unwrap();
        assert_eq!(s2.knees(), k);
        assert!(sc.with_suspension(s2).unwrap().reference().is_ok());
    }

    fn whoops(a: f64, rider: RiderChoice) -> ManoeuvreConfig {
        ManoeuvreConfig {
            whoops_amplitude: a,
            rider,
            ..ManoeuvreConfig::new(ManoeuvreKind::Whoops)
        }
    }

    /// Issue 18: the passive rider B flips on ten 0.3 m x 3.6 m whoops at the thesis' speed
    /// profile even with both aids (the regression the active rider answers), so the
    /// scenario has no reference there.
    #[test]
    fn rider_b_flips_on_ten_0_3_m_whoops() {
        let bike = BikeConfig::default().check().unwrap();
        let sc = Manoeuvre::new(
            &bike,
            SuspensionSet::reference(&bike),
            &whoops(0.3, RiderChoice::B),
        )
        .unwrap();
        match sc.ride(&REFERENCE_DESIGN).unwrap() {
            Ride::Infeasible {
                why: Infeasibility::Flip { t },
                ..
            } => eprintln!("rider B flips at {t} s"),
            other => panic!("rider B should flip: {:?}", std::mem::discriminant(&other)),
        }
        assert!(sc.reference().is_err());
    }

    /// Issue 18, the chapter-5 bike within its engine (session 13): the 450 preset with
    /// `drive_power` = 38 kW and its whoops rider (`presets::mx450_whoops_rider`, found by
    /// the NSGA-II search of suspension-design's `tune_rider_whoops` example) rides ten 0.1,
    /// 0.2 and 0.3 m whoops at the thesis' speeds, and the 0.3 m whoops also on the four
    /// designs the search checked (every gain at 0.9/1.1, front and rear crossed). The
    /// session-10 rider of the config (whoops tuning, k_T 5000, c_T 800) flips there within
    /// 38 kW and rides only at 0.85 of the speeds - kept as a regression of that finding
    /// (docs/models/rider-controller.md, "The 450 within its power").
    #[test]
    fn the_450_rides_the_chapter5_whoops_within_its_engine() {
        use crate::presets::{MX450_DRIVE_POWER, MX450_RIDER_MASS, mx450_whoops_rider};
        let bike = crate::presets::mx450().check().unwrap();
        let run = |a: f64, scale: f64, r: rider::active::ActiveRiderConfig, x: &[f64; 10]| {
            let cfg = ManoeuvreConfig {
                active_rider: Some(r),
                drive_power: Some(MX450_DRIVE_POWER),
                whoops_speeds: Some(WHOOPS_SPEEDS.map(|v| scale * v)),
                rider_mass: MX450_RIDER_MASS,
                ..whoops(a, RiderChoice::Active)
            };
            let sc = Manoeuvre::new(&bike, SuspensionSet::mx450(), &cfg).unwrap();
            match sc.ride(x).unwrap() {
                Ride::Completed { trace, ride } => Ok(sc.summarise(&trace, &ride)),
                Ride::Infeasible { why, .. } => Err(why),
            }
        };
        for a in [0.1, 0.2, 0.3] {
            let s = run(a, 1.0, mx450_whoops_rider(), &REFERENCE_DESIGN)
                .unwrap_or_else(|why| panic!("{a} m: {why}"));
            eprintln!(
                "450, {a} m, thesis' speeds, 38 kW: contact {:?}, crest side {:?}, end stops {:?}",
                s.contact_fraction, s.crest_fraction, s.end_stop
            );
        }
        for (f, r) in [(0.9, 0.9), (1.1, 1.1), (0.9, 1.1), (1.1, 0.9)] {
            let x = [f, r, f, f, f, f, r, r, r, r];
            if let Err(why) = run(0.3, 1.0, mx450_whoops_rider(), &x) {
                panic!("0.3 m, design {x:?}: {why}");
            }
        }
        let session10 = rider::active::ActiveRiderConfig {
            throttle_stiffness: 5000.0,
            throttle_damping: 800.0,
            ..rider::active::RiderTuning::Whoops.config()
        };
        match run(0.3, 1.0, session10, &REFERENCE_DESIGN) {
            Err(Infeasibility::Flip { t }) => eprintln!("session-10 rider, 38 kW: flip at {t} s"),
            other => panic!("the session-10 rider within 38 kW: {other:?}"),
        }
        if let Err(why) = run(0.3, 0.85, session10, &REFERENCE_DESIGN) {
            panic!("the session-10 rider at 0.85x within 38 kW: {why}");
        }
    }

    /// Issue 18, session 12: within the engine's power (`drive_power` 38 kW) the whoops
    /// tuning flips on ten 0.3 m whoops (Table 3.2.2 bike), and it is not for want of
    /// throttle: in every stretch of airborne samples the drive gives the chassis (the time
    /// integral of the drive torque less the rear brake's) no more than the power allows
    /// (`wheel_momentum_bound` from the stretch's first spin over its length: the power limit
    /// is respected; 0.5 % + 0.1 N m s for the trapezoid on the 2 ms samples and for the
    /// spin relative to the swingarm, which the limit uses, moving with the chassis' pitch
    /// rate as well), and in the first flight longer than 0.1 s it gives at least 95 % of it
    /// (the law uses all the power there is). Without the limit the same rider rides, the
    /// drive giving more than 1.5x the bound in that flight (docs/models/rider-controller.md,
    /// "Within the engine's power?"). At 0.7x the thesis' speeds both tunings ride the 0.3 m
    /// whoops within 38 kW on both bikes.
    #[test]
    fn power_limited_rider_flips_at_the_wheel_bound() {
        let bike = BikeConfig::default().check().unwrap();
        let i_w = bike.config().rear_wheel_inertia;
        let power = 38_000.0;
        // the airborne stretches (first, last sample index) and the wheel's gain in each
        let stretches = RideTrace::flights;
        for limit in [Some(power), None] {
            let cfg = ManoeuvreConfig {
                active_rider: Some(rider::active::RiderTuning::Whoops.config()),
                drive_power: limit,
                ..whoops(0.3, RiderChoice::Active)
            };
            let sc = Manoeuvre::new(&bike, SuspensionSet::reference(&bike), &cfg).unwrap();
            let dt = 1.0 / cfg.sample_rate;
            let ride = match (sc.ride(&REFERENCE_DESIGN).unwrap(), limit) {
                (
                    Ride::Infeasible {
                        why: Infeasibility::Flip { t },
                        ride,
                    },
                    Some(_),
                ) => {
                    eprintln!("38 kW: flip at {t} s");
                    ride
                }
                (Ride::Completed { ride, .. }, None) => ride,
                (other, _) => panic!("{limit:?}: {:?}", std::mem::discriminant(&other)),
            };
            let mut first = None;
            for (i, j) in stretches(&ride) {
                let tau = (j - i) as f64 * dt;
                let w0 = ride.spin[i][1];
                // what the drive gave the chassis, the time integral of the drive torque less
                // the rear brake's (trapezoid on the 2 ms samples)
                let torque = |k: usize| ride.controls[k][0] - ride.controls[k][2];
                let took: f64 = (i..j).map(|k| 0.5 * dt * (torque(k) + torque(k + 1))).sum();
                let (bound, _) = wheel_momentum_bound(power, 1500.0, i_w, w0, tau);
                if limit.is_some() {
                    assert!(
                        took <= bound * 1.005 + 0.1,
                        "sample {i}: the wheel took {took} N m s, the bound is {bound}"
                    );
                }
                if first.is_none() && tau > 0.1 {
                    first = Some((took, bound));
                }
            }
            let (took, bound) = first.unwrap();
            eprintln!("{limit:?}: first flight, the wheel took {took} of a bound {bound} N m s");
            match limit {
                Some(_) => assert!(took >= 0.95 * bound, "{took} {bound}"),
                None => assert!(took > 1.5 * bound, "{took} {bound}"),
            }
        }
        // within the same 38 kW both tunings ride the 0.3 m whoops on both bikes at 0.7x the
        // thesis' speeds (9.38 -> 7.14 -> 8.54 m/s; at 0.75-0.9x some flip: model page)
        let mx450 = crate::presets::mx450().check().unwrap();
        for (name, b, sus, m_r) in [
            ("Table 3.2.2", &bike, SuspensionSet::reference(&bike), 75.0),
            (
                "450",
                &mx450,
                SuspensionSet::mx450(),
                crate::presets::MX450_RIDER_MASS,
            ),
        ] {
            for tuning in [
                rider::active::RiderTuning::Base,
                rider::active::RiderTuning::Whoops,
            ] {
                let cfg = ManoeuvreConfig {
                    active_rider: Some(tuning.config()),
                    drive_power: Some(power),
                    whoops_speeds: Some(WHOOPS_SPEEDS.map(|v| 0.7 * v)),
                    rider_mass: m_r,
                    ..whoops(0.3, RiderChoice::Active)
                };
                let sc = Manoeuvre::new(b, sus.clone(), &cfg).unwrap();
                match sc.ride(&REFERENCE_DESIGN).unwrap() {
                    Ride::Completed { trace, ride } => {
                        let s = sc.summarise(&trace, &ride);
                        eprintln!("{name} {tuning:?} 0.7x, 38 kW: {:?}", s.contact_fraction);
                    }
                    Ride::Infeasible { why, .. } => {
                        panic!("{name} {tuning:?} at 0.7x the speeds within 38 kW: {why}")
                    }
                }
            }
        }
    }

    /// Issue 18: the active rider rides the thesis' three whoops (ten of 3.6 m, 0.1, 0.2 and
    /// 0.3 m, 13.4 -> 10.2 -> 12.2 m/s) without a flip or a stroke excursion, with no aid, and
    /// its muscles respect their bounds at every sample: |F_x| <= force_x_max, F_z in
    /// [force_z_min, force_z_max], |dF/dt| <= force_rate_max (exact by construction, bound
    /// with 1e-9 relative for rounding), and the limb forces of the muscles' split
    /// |L|, |A| <= 1500 N (thesis 4.4; exact scaling, 1e-9). On 0.1 m at least one wheel is
    /// in contact >= 60 % of the window (issue target; measured 0.67). The other figures
    /// (docs/models/rider-controller.md) are printed. The base tuning (the defaults).
    #[test]
    fn active_rider_rides_the_thesis_whoops() {
        rides_the_thesis_whoops(rider::active::RiderTuning::Base);
    }

    /// The whoops tuning (the thesis' rear-wheel throttle, `RiderTuning::Whoops`) rides the
    /// same three whoops within the same bounds (the base's: the tunings share them, test
    /// `rider::active::tests::tuning_is_the_base_of_the_table`), and on 0.3 m at least 80 %
    /// of the contacts are on the crest side of the bump (issue 18's target; measured 0.82).
    #[test]
    fn whoops_tuning_rides_the_crests() {
        rides_the_thesis_whoops(rider::active::RiderTuning::Whoops);
    }

    fn rides_the_thesis_whoops(tuning: rider::active::RiderTuning) {
        let bike = BikeConfig::default().check().unwrap();
        let c = rider::active::ActiveRiderConfig::default();
        for a in [0.1, 0.2, 0.3] {
            let sc = Manoeuvre::new(
                &bike,
                SuspensionSet::reference(&bike),
                &ManoeuvreConfig {
                    active_rider: Some(tuning.config()),
                    ..whoops(a, RiderChoice::Active)
                },
            )
            .unwrap();
            let Ride::Completed { trace, ride } = sc.ride(&REFERENCE_DESIGN).unwrap() else {
                panic!("{a} m: the active rider ({tuning:?}) does not complete the whoops")
            };
            let tol = 1.0 + 1e-9;
            for rs in &ride.rider {
                assert!(rs.force[0].abs() <= c.force_x_max * tol, "{rs:?}");
                assert!(rs.force[1] <= c.force_z_max * tol, "{rs:?}");
                assert!(
                    rs.force[1] >= c.force_z_min - 1e-9 * c.force_z_max,
                    "{rs:?}"
                );
                for r in rs.force_rate {
                    assert!(r.abs() <= c.force_rate_max * tol, "{rs:?}");
                }
                for l in rs.muscle_limb {
                    assert!(l <= c.limb_force_max * tol, "{rs:?}");
                }
            }
            let s = sc.summarise(&trace, &ride);
            eprintln!("{tuning:?} {a} m: {s:?}");
            assert_eq!(s.samples, trace.t.len());
            if a == 0.1 {
                assert!(s.contact_fraction[2] >= 0.6, "{:?}", s.contact_fraction);
            }
            if a == 0.3 && tuning == rider::active::RiderTuning::Whoops {
                let cf = s.crest_fraction.unwrap();
                assert!(cf[2] >= 0.8, "crest side {cf:?}");
            }
            // the objectives' run (no rider's side) is the same run, bit for bit
            let Run::Completed(objective_trace) = sc.simulate(&REFERENCE_DESIGN).unwrap() else {
                panic!("{a} m: simulate is not ride")
            };
            assert!(
                objective_trace == trace,
                "{a} m: simulate's trace is not ride's"
            );
            // in a flight the centre of mass of bike and rider falls at g whatever the rider
            // does (its forces are internal): over every stretch of airborne samples the
            // upward velocity drops by g dt, within 0.05 m/s (the momentum is a nonlinear
            // function of the states, integrated at rtol 1e-4 on speeds of ~10 m/s over
            // tens of steps; a rider force of 1500 N acting externally for 0.1 s would be
            // 0.8 m/s)
            let g = bike.config().gravity;
            let mut flown = 0;
            let mut worst_l: f64 = 0.0;
            for (i, j) in ride.flights() {
                let dv = ride.com_velocity[j][1] - ride.com_velocity[i][1];
                let dt = trace.t[j] - trace.t[i];
                assert!(
                    (dv - g * dt).abs() < 0.05,
                    "{a} m, t {}: {dv} vs {}",
                    trace.t[i],
                    g * dt
                );
                // and its angular momentum about the centre of mass is constant: the
                // rider's forces and the wheel torques are internal (session 12). Within
                // 0.2 N m s of ~100-300 (rtol 1e-4 on it is 0.01-0.03 per step, the worst
                // measured 0.03; the pitch throttle's 1500 N m counted as external for a
                // single 2 ms sample would be 3)
                let l0 = ride.angular_momentum[i];
                for l in &ride.angular_momentum[i..=j] {
                    worst_l = worst_l.max((l - l0).abs());
                }
                flown += (j > i) as usize;
            }
            eprintln!("{tuning:?} {a} m: angular momentum in flight within {worst_l} N m s");
            assert!(
                worst_l < 0.2,
                "{a} m: angular momentum in flight moved {worst_l} N m s"
            );
            assert!(flown > 0 && sc.flights(&trace, &ride).len() >= flown);
            // the reference exists now: J1 = J2 = 1 for x = 1
            let r = sc.reference().unwrap();
            let o = *sc
                .evaluate(&REFERENCE_DESIGN, &r)
                .unwrap()
                .objectives()
                .unwrap();
            assert_eq!((o.j1, o.j2), (1.0, 1.0));
        }
    }

    /// The ride trace's axle chainages are [front, rear] as its contacts (Bike::axles is
    /// [rear, front]): the front axle ahead of the rear by about the wheelbase over the
    /// braking run - between 0.8 and 1.05 of it (the fork's travel along its rake and the
    /// pitch shorten the horizontal distance; the swapped order would give minus it).
    #[test]
    fn ride_trace_axles_are_front_then_rear() {
        let bike = BikeConfig::default().check().unwrap();
        let sc = Manoeuvre::new(
            &bike,
            SuspensionSet::reference(&bike),
            &ManoeuvreConfig::new(ManoeuvreKind::Braking),
        )
        .unwrap();
        let Ride::Completed { ride, .. } = sc.ride(&REFERENCE_DESIGN).unwrap() else {
            panic!("braking infeasible")
        };
        let wb = bike.config().wheelbase;
        for (i, x) in ride.axle_x.iter().enumerate() {
            let d = x[0] - x[1];
            assert!(d > 0.8 * wb && d < 1.05 * wb, "{i}: {x:?} (wheelbase {wb})");
        }
    }

    /// The summary counts what it says on a hand-made ride: one whoop of 3.6 m from x = 10,
    /// the front in contact at the crest (phase 0.5) and the rear at a trough (phase 0).
    #[test]
    fn summary_counts_contacts_by_phase() {
        let bike = BikeConfig::default().check().unwrap();
        let sc = Manoeuvre::new(
            &bike,
            SuspensionSet::reference(&bike),
            &whoops(0.2, RiderChoice::B),
        )
        .unwrap();
        let (start, w) = sc.whoops.unwrap();
        let crest = start + 0.5 * w.wavelength();
        let trough = start + w.wavelength();
        let n = 4;
        let trace = Trace {
            t: vec![0.0; n],
            front_velocity: vec![1.0, -2.0, 0.5, 0.0],
            rear_velocity: vec![0.0; n],
            ..Trace::default()
        };
        let ride = RideTrace {
            pitch: vec![0.1, -0.2, 0.0, 0.0],
            contact: vec![[true, true], [true, false], [false, false], [false, true]],
            axle_x: vec![[crest, trough]; n],
            stroke_used: vec![[0.5; 2]; n],
            peg: vec![[0.0, 700.0]; n],
            bar: vec![[300.0, 400.0]; n],
            controls: vec![[0.0; 3]; n],
            rider: vec![RiderSample::default(); n],
            com_velocity: vec![[0.0; 2]; n],
            ..RideTrace::default()
        };
        let s = sc.summarise(&trace, &ride);
        assert_eq!(ride.flights(), [(2, 2)]);
        let flights = |c: &[[bool; 2]]| {
            RideTrace {
                contact: c.to_vec(),
                ..RideTrace::default()
            }
            .flights()
        };
        let (f, t) = (false, true);
        assert_eq!(
            flights(&[[f, f], [t, f], [f, f], [f, f], [t, t], [f, f]]),
            [(0, 0), (2, 3), (5, 5)]
        );
        assert!(flights(&[]).is_empty());
        assert_eq!(s.contact_fraction, [0.5, 0.5, 0.75, 0.25]);
        let cf = s.crest_fraction.unwrap();
        assert_eq!(cf, [1.0, 0.0, 0.5]);
        let h = s.phase_histogram.unwrap();
        assert_eq!(h[0][4], 2);
        assert_eq!(h[1][0], 2);
        assert_eq!(s.suspension_velocity[0], [-2.0, 1.0]);
        assert_eq!(s.pitch_range, [-0.2, 0.1]);
        assert_eq!(s.peak_rider_force, [700.0, 500.0, 700.0]);
    }

    /// The flights of a hand-made ride: the rear leaves at a crest (phase 0.5) climbing at
    /// 2 m/s and the front axle flies 1.5 wavelengths in 0.4 s; a second flight runs to the
    /// window's end. The bounds: 3.6 m whoops at 13.4 m/s, $g\lambda/2v$ = 1.318 m/s; the
    /// default rider (0.2 m reach, 75 kg) on the 111 kg Table 3.2.2 bike moves it 0.161 m.
    /// The power-limited spin-up against a direct integration of
    /// $I_w\dot\omega = \min(T_{max}, P/\omega)$ (RK4, 2e5 steps: error far below the
    /// 1e-6 relative asserted), from below and above $\omega_c = P/T_{max}$, and the limits:
    /// no power limit (the torque alone, exact) and a flight of zero length.
    #[test]
    fn wheel_momentum_bound_is_the_spin_up() {
        let direct = |p: f64, t_max: f64, i_w: f64, w0: f64, t_end: f64| {
            let f = |w: f64| t_max.min(p / w) / i_w;
            let n = 200_000;
            let dt = t_end / n as f64;
            let (mut w, mut int) = (w0, 0.0);
            for _ in 0..n {
                let h0 = i_w * (w - w0);
                let k1 = f(w);
                let k2 = f(w + 0.5 * dt * k1);
                let k3 = f(w + 0.5 * dt * k2);
                let k4 = f(w + dt * k3);
                w += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
                int += 0.5 * dt * (h0 + i_w * (w - w0));
            }
            (i_w * (w - w0), int)
        };
        for (p, t_max, i_w, w0, t_end) in [
            (38_000.0, 1500.0, 0.7, 44.7, 0.65),
            (38_000.0, 1500.0, 0.7, 10.0, 0.65),
            (38_000.0, 1500.0, 0.7, 10.0, 0.005),
            (20_000.0, 900.0, 1.1, 72.0, 0.3),
        ] {
            let (h, int) = wheel_momentum_bound(p, t_max, i_w, w0, t_end);
            let (hd, intd) = direct(p, t_max, i_w, w0, t_end);
            eprintln!("P {p} w0 {w0} T {t_end}: H {h} ({hd}), int {int} ({intd})");
            assert!((h / hd - 1.0).abs() < 1e-6, "{h} {hd}");
            // the trapezoid on the integral: 1e-6 is far above its error at 2e5 steps
            assert!((int / intd - 1.0).abs() < 1e-6, "{int} {intd}");
        }
        assert_eq!(
            wheel_momentum_bound(f64::INFINITY, 1500.0, 0.7, 44.7, 0.65),
            (1500.0 * 0.65, 0.5 * 1500.0 * 0.65 * 0.65)
        );
        assert_eq!(
            wheel_momentum_bound(38_000.0, 1500.0, 0.7, 44.7, 0.0),
            (0.0, 0.0)
        );
        assert_eq!(
            wheel_momentum_bound(0.0, 1500.0, 0.7, 44.7, 0.65),
            (0.0, 0.0)
        );
    }

    #[test]
    fn flights_are_found_with_their_take_off() {
        let bike = BikeConfig::default().check().unwrap();
        let sc = Manoeuvre::new(
            &bike,
            SuspensionSet::reference(&bike),
            &whoops(0.2, RiderChoice::B),
        )
        .unwrap();
        let (start, w) = sc.whoops.unwrap();
        let l = w.wavelength();
        let x0 = start + 2.5 * l;
        let trace = Trace {
            t: vec![0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6],
            ..Trace::default()
        };
        let front = |x: f64| [x + 1.3, x];
        let ride = RideTrace {
            contact: vec![
                [false, true],
                [false, false],
                [false, false],
                [false, false],
                [true, false],
                [false, false],
                [false, false],
            ],
            axle_x: vec![
                front(x0),
                front(x0 + 0.4 * l),
                front(x0 + 0.8 * l),
                front(x0 + 1.2 * l),
                front(x0 + 1.5 * l),
                front(x0 + 1.8 * l),
                front(x0 + 2.0 * l),
            ],
            com_velocity: vec![
                [13.0, -2.0],
                [13.0, -1.0],
                [13.0, 0.0],
                [13.0, 1.0],
                [13.0, 1.5],
                [13.0, 0.5],
                [13.0, 1.5],
            ],
            ..RideTrace::default()
        };
        let f = sc.flights(&trace, &ride);
        assert_eq!(f.len(), 2, "{f:?}");
        assert_eq!((f[0].takeoff, f[0].duration, f[0].landed), (0.0, 0.4, true));
        assert!((f[0].takeoff_phase - 0.5).abs() < 1e-9 && f[0].last_wheel == 1);
        assert_eq!(f[0].climb_rate, 2.0);
        assert!((f[0].ballistic_time - 4.0 / bike.config().gravity).abs() < 1e-12);
        assert!((f[0].wavelengths - 1.5).abs() < 1e-9);
        assert_eq!(
            (f[1].takeoff, f[1].landed, f[1].last_wheel),
            (0.4, false, 0)
        );
        assert!((f[1].duration - 0.2).abs() < 1e-12 && f[1].climb_rate == -1.5);
        assert_eq!(f[1].ballistic_time, 0.0);
        assert!((crest_to_crest_climb_rate(13.4, 3.6, 9.81) - 1.3178).abs() < 1e-4);
        // the follow bound: a damper too stiff to extend leaves at the crest (the terrain's
        // curvature, a k^2 v^2 = 164 m/s^2, beats g); with no damping to speak of the wheel
        // drops at once and the limit is the stroke: a (1 - cos) = z_M + g t^2 / 2, solved
        // here by bisection, to 1e-4 of a phase (the bound's step is 1e-5 s, 5e-5 of a
        // phase at 13.4 m/s)
        let sus = SuspensionSet::reference(&bike);
        let stiff = QuadriLinearDamper::linear(1e9);
        let p = crest_follow_phase(
            13.4,
            0.3,
            3.6,
            &sus.front_spring,
            &stiff,
            0.3,
            1.0,
            1.0,
            9.81,
            0.0,
        );
        assert!((p - 0.5).abs() < 1e-3, "{p}");
        let free = QuadriLinearDamper::linear(1e-3);
        let p = crest_follow_phase(
            13.4,
            0.3,
            3.6,
            &sus.front_spring,
            &free,
            0.3,
            1.0,
            1.0,
            9.81,
            0.0,
        );
        let k = std::f64::consts::TAU / 3.6;
        let gap = |t: f64| 0.3 * (1.0 - (k * 13.4 * t).cos()) - 0.3 - 0.5 * 9.81 * t * t;
        let (mut lo, mut hi) = (0.0, 0.5 * 3.6 / 13.4);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if gap(mid) < 0.0 { lo = mid } else { hi = mid }
        }
        let expect = 0.5 + k * 13.4 * lo / std::f64::consts::TAU;
        assert!((p - expect).abs() < 1e-4, "{p} vs {expect}");
        // the reference dampers: between the two, the fork past 0.6 at 13.4 m/s
        let p = crest_follow_phase(
            13.4,
            0.3,
            3.6,
            &sus.front_spring,
            &sus.front_damper,
            0.3,
            1.0,
            1.0,
            9.81,
            1500.0 / 111.0,
        );
        assert!(p > 0.6 && p < 0.75, "{p}");
        assert!((rider_flight_drop(0.2, 75.0, 111.0) - 0.16129).abs() < 1e-5);
        assert_eq!(bike.mass(), 111.0);
    }

    /// Issue 18, jumps: the active rider rides the default table top and a double (3 m x
    /// 1 m take-off, 4 m gap, 8 m landing from 1 m) at take-off speeds 9-13 m/s without a
    /// flip; where it lands on the landing slope (both wheels touch down where the slope is
    /// below -0.1, i.e. not casing the table or the gap) its pitch at the first touchdown
    /// is within 0.1 rad (6 degrees) of the slope and the two wheels touch within 60 ms of
    /// each other. The bounds are stated from the measurement, not a target: worst 0.080
    /// rad and 38 ms, both at the shortest flight that lands on the slope (the double at
    /// 9 m/s: 0.6 s to rotate the bike from the take-off's +0.33 rad); the longer flights
    /// land within 0.03 rad. The flights last 0.4-1.2 s over the speed range; at the
    /// default 11 m/s the table top's lasts 0.7-0.9 s (thesis 4.4: ~0.8 s). Rider B flips
    /// on the table top at 12 m/s (comparison).
    #[test]
    fn active_rider_lands_jumps() {
        lands_jumps(rider::active::RiderTuning::Base);
    }

    /// The jump tuning (the thesis' rear-wheel throttle, `RiderTuning::Jump`) passes the
    /// same jump test unchanged (the same speeds, jumps and bounds; measured worst 0.052
    /// rad and 22 ms). The base law with the rear-wheel throttle alone lands the double at
    /// 9 m/s 0.51 rad off its slope (docs/models/rider-controller.md).
    #[test]
    fn jump_tuning_lands_jumps() {
        lands_jumps(rider::active::RiderTuning::Jump);
    }

    fn lands_jumps(tuning: rider::active::RiderTuning) {
        let bike = BikeConfig::default().check().unwrap();
        let double = road::track::SectionConfig::Jump {
            takeoff_length_m: 3.0,
            takeoff_height_m: 1.0,
            gap_m: 4.0,
            table_m: None,
            landing_length_m: 8.0,
            landing_height_m: 1.0,
        };
        let mut on_slope = 0;
        let mut worst = [0.0f64; 2];
        for jump in [default_jump(), double] {
            for v in [9.0, 10.0, 11.0, 12.0, 13.0] {
                let cfg = ManoeuvreConfig {
                    jump: Some(jump.clone()),
                    jump_speed: Some(v),
                    rider: RiderChoice::Active,
                    active_rider: Some(tuning.config()),
                    ..ManoeuvreConfig::new(ManoeuvreKind::Jump)
                };
                let sc = Manoeuvre::new(&bike, SuspensionSet::reference(&bike), &cfg).unwrap();
                let Ride::Completed { trace, ride } = sc.ride(&REFERENCE_DESIGN).unwrap() else {
                    panic!("{v} m/s: the active rider does not land {jump:?}")
                };
                let j = sc.jump_summary(&trace, &ride).unwrap();
                eprintln!("{tuning:?} {v} m/s: {j:?}");
                assert!((0.4..1.2).contains(&j.flight_time), "{j:?}");
                if v == 11.0
                    && matches!(
                        jump,
                        road::track::SectionConfig::Jump {
                            table_m: Some(_),
                            ..
                        }
                    )
                {
                    assert!((0.7..0.9).contains(&j.flight_time), "{j:?}");
                }
                if j.touchdown_slope.iter().all(|&s| s < -0.1) {
                    on_slope += 1;
                    let [Some(f), Some(r)] = j.touchdown else {
                        panic!("{j:?}")
                    };
                    worst[0] = worst[0].max((j.landing_pitch - j.landing_slope).abs());
                    worst[1] = worst[1].max((f - r).abs());
                }
            }
        }
        eprintln!(
            "{tuning:?}: worst landing: pitch {} rad, wheels {} s apart",
            worst[0], worst[1]
        );
        assert!(worst[0] < 0.1 && worst[1] < 0.06, "{worst:?}");
        assert!(on_slope >= 4, "landings on the slope: {on_slope}");
        let cfg = ManoeuvreConfig {
            jump_speed: Some(12.0),
            ..ManoeuvreConfig::new(ManoeuvreKind::Jump)
        };
        let sc = Manoeuvre::new(&bike, SuspensionSet::reference(&bike), &cfg).unwrap();
        assert!(matches!(
            sc.ride(&REFERENCE_DESIGN).unwrap(),
            Ride::Infeasible {
                why: Infeasibility::Flip { .. },
                ..
            }
        ));
    }

    #[test]
    fn jump_settings_are_checked() {
        let bike = BikeConfig::default().check().unwrap();
        let bad = ManoeuvreConfig {
            jump: Some(road::track::SectionConfig::Flat { length_m: 3.0 }),
            ..ManoeuvreConfig::new(ManoeuvreKind::Jump)
        };
        assert!(matches!(
            Manoeuvre::new(&bike, SuspensionSet::reference(&bike), &bad),
            Err(Error::Parameter { name: "jump", .. })
        ));
        let bad = ManoeuvreConfig {
            jump_speed: Some(-1.0),
            ..ManoeuvreConfig::new(ManoeuvreKind::Jump)
        };
        assert!(matches!(
            Manoeuvre::new(&bike, SuspensionSet::reference(&bike), &bad),
            Err(Error::Parameter {
                name: "jump_speed",
                ..
            })
        ));
        // the keys parse from TOML-like JSON and unknown keys are refused
        let c: ManoeuvreConfig = serde_json::from_str(
            r#"{"kind": "jump", "rider": "active", "jump_speed": 12.0,
                "jump": {"type": "jump", "takeoff_length_m": 3.0, "takeoff_height_m": 1.0,
                         "table_m": 6.0, "landing_length_m": 5.0},
                "active_rider": {"pitch_stiffness": 1500.0}}"#,
        )
        .unwrap();
        assert_eq!(c.rider, RiderChoice::Active);
        assert!(
            serde_json::from_str::<ManoeuvreConfig>(r#"{"active_rider": {"pitch": 1.0}}"#).is_err()
        );
        // the defaults serialise without the new keys (existing outputs unchanged)
        let j = serde_json::to_string(&ManoeuvreConfig::default()).unwrap();
        assert!(!j.contains("rider\"") && !j.contains("jump") && !j.contains("active_rider"));
    }

    /// The active rider also rides the braking and acceleration scenarios (the chapter-5
    /// set of `configs/optimise-full-active.toml`): feasible references, the speed tracked
    /// as with rider B (braking ends within 0.5 m/s of 4 m/s).
    #[test]
    fn active_rider_brakes_and_accelerates() {
        let bike = BikeConfig::default().check().unwrap();
        for kind in [ManoeuvreKind::Braking, ManoeuvreKind::Acceleration] {
            let cfg = ManoeuvreConfig {
                rider: RiderChoice::Active,
                ..ManoeuvreConfig::new(kind)
            };
            let sc = Manoeuvre::new(&bike, SuspensionSet::reference(&bike), &cfg).unwrap();
            let Ride::Completed { trace, ride } = sc.ride(&REFERENCE_DESIGN).unwrap() else {
                panic!("{kind:?}: infeasible with the active rider")
            };
            let s = sc.summarise(&trace, &ride);
            eprintln!("{kind:?}: {s:?}");
            assert!(s.crest_fraction.is_none());
            if kind == ManoeuvreKind::Braking {
                let v_end = *trace.speed.last().unwrap();
                assert!((v_end - 4.0).abs() < 0.5, "final speed {v_end}");
            }
        }
    }

    /// Issue 18, the chapter-5 bike: the 450 preset with [`SuspensionSet::mx450`] (its
    /// spring rates, rising-rate linkage and C_ref): the linkage is the preset's (shock
    /// 128 mm over 0.53 rad, leverage 3.0 to 2.0), and with the active rider (80 kg) the
    /// reference is feasible in braking, acceleration, ten 0.1 m whoops and the default
    /// table top. With the base tuning on 0.2 and 0.3 m whoops it is not (the rear tops out
    /// through its band in the air under the full pitch throttle, docs/models/
    /// rider-controller.md, "The 450 on 0.3 m whoops"); the rider of
    /// `configs/optimise-full-active-450.toml` (the whoops tuning with a 5000 N m/rad,
    /// 800 N m s/rad pitch throttle) rides ten 0.3 m whoops to a feasible reference, and the
    /// jump tuning the table top: asserted here, the ride figures printed.
    #[test]
    fn mx450_suspension_rides_the_chapter_5_scenarios() {
        let bike = crate::presets::mx450().check().unwrap();
        let sus = SuspensionSet::mx450();
        let (s_max, _) = sus.shock(crate::presets::MX450_SWINGARM_TRAVEL, 0.0);
        assert!((s_max - 0.128).abs() < 0.005, "shock stroke {s_max}");
        assert!((sus.rear_stroke - s_max).abs() < 1e-12);
        // leverage 3.0 topped out, 2.0 bottomed: ds/dalpha = l_r / leverage
        let (_, rate0) = sus.shock(0.0, 1.0);
        let (_, rate1) = sus.shock(crate::presets::MX450_SWINGARM_TRAVEL, 1.0);
        assert!((0.58 / rate0 - 3.0).abs() < 1e-9 && (0.58 / rate1 - 2.0).abs() < 1e-9);
        use rider::active::RiderTuning;
        let config_450_whoops = rider::active::ActiveRiderConfig {
            throttle_stiffness: 5000.0,
            throttle_damping: 800.0,
            ..RiderTuning::Whoops.config()
        };
        for (kind, a, active) in [
            (ManoeuvreKind::Braking, 0.2, None),
            (ManoeuvreKind::Acceleration, 0.2, None),
            (ManoeuvreKind::Whoops, 0.1, None),
            (ManoeuvreKind::Jump, 0.2, None),
            (ManoeuvreKind::Whoops, 0.3, Some(config_450_whoops)),
            (ManoeuvreKind::Jump, 0.2, Some(RiderTuning::Jump.config())),
        ] {
            let cfg = ManoeuvreConfig {
                whoops_amplitude: a,
                rider: RiderChoice::Active,
                rider_mass: crate::presets::MX450_RIDER_MASS,
                active_rider: active,
                ..ManoeuvreConfig::new(kind)
            };
            let sc = Manoeuvre::new(&bike, sus.clone(), &cfg).unwrap();
            match sc.ride(&REFERENCE_DESIGN).unwrap() {
                Ride::Completed { trace, ride } => {
                    let s = sc.summarise(&trace, &ride);
                    eprintln!("mx450 {kind:?} {a}: {s:?}");
                    if kind == ManoeuvreKind::Jump {
                        eprintln!("  {:?}", sc.jump_summary(&trace, &ride));
                    }
                    let o = sc.objectives(&trace, &sc.reference().unwrap()).unwrap();
                    assert!(o.front_stroke_used < 1.2 && o.rear_stroke_used < 1.2);
                }
                Ride::Infeasible { why, .. } => panic!("mx450 {kind:?} {a}: {why}"),
            }
        }
    }
}
