//! The active rider (issue 18): rider A's body with actuated legs and arms, bounded forces
//! and force rates, a pitch controller with terrain preview, and throttle/brake as rider
//! outputs.
//!
//! Thesis 4.4 found the passive rider A unrealistic ("the missing phenomena is the active
//! action of muscles") and 5.2.1.2 names what rides whoops: the rider "shifting frontwards
//! and backwards ... and partial throttling when the rear wheel is in contact", possibly
//! "with a predictive strategy (act before an obstacle)"; 6.2 asks for "a rider controller
//! to drive the motorcycle over whoops". This module is that controller's law; crate
//! `bike-planar` (`active_rider`) couples it to the forward model.
//!
//! ## The body
//!
//! One rigid body of mass $m$ that translates and does not rotate (rider A's assumption,
//! thesis 4.2), centre of mass $G$ at $r = G - O_s$ from the chassis centre of mass (ground
//! axes, $x$ forward, $z$ down). The rider pushes the chassis with $L$ at the foot-peg $P$ and
//! $A$ at the handlebar $H$ (crate convention: forces on the chassis). Because the body does
//! not rotate, the moments of $-L$ and $-A$ about $G$ cancel, and the total
//! $F = L + A$ fixes everything the chassis feels **except** a squeeze along the peg-bar
//! line, which changes nothing on a rigid chassis. The split used takes the smallest arm
//! force, perpendicular to the peg-bar line $d = h - p$:
//!
//! $$ A = \frac{(G - P)\times F}{|d|^2}\\,\mathrm{perp}(d)\ \text{(so that } (P-G)\times L + (H-G)\times A = 0),
//!    \qquad L = F - A, $$
//!
//! with $a\times b = a_x b_z - a_z b_x$ and $\mathrm{perp}(d) = (-d_z, d_x)$. The pitch moment
//! on the chassis about its centre of mass is then $M = r_z F_x - r_x F_z$ (nose up
//! positive): pushing the bar forward ($F_x > 0$, the body moves back) pitches the nose down;
//! the weight carried behind the chassis centre of mass pitches it up.
//!
//! The body obeys $m(\ddot r + \ddot r_s) = -F + m g\hat z$: relative to the chassis
//! centre of mass, $\ddot r = g\hat z - F/m - \ddot r_s$.
//!
//! ## Actuation: bounded forces and force rates
//!
//! $F$ is a state: muscles cannot step a force. It follows its command with a first-order
//! lag $\tau$, rate-limited per component (smoothly, so that the integrator sees no kink),
//!
//! $$ \dot F_i = \dot F_{max}\tanh\big((F^*_i - F_i)/(\tau\dot F_{max})\big), $$
//!
//! and the command $F^*$ is clamped into the box $|F_x| \le F_{x,max}$,
//! $F_{z,min} \le F_z \le F_{z,max}$. $F$ therefore stays in the box (it moves toward a point
//! of a convex set) and $|\dot F_i| < \dot F_{max}$ exactly, at every instant. The muscles'
//! applied force is $F$ scaled down (a factor in (0, 1], [`ActiveRider::muscle_force`]) so
//! that neither limb force of its split exceeds the limb bound in the current posture (the
//! split is linear in $F$: the bound is exact). Beyond the posture range passive end stops
//! ([`ActiveRider::stop_force`]: the limbs at full extension, the body on the bike) add an
//! unbounded force, reported apart in every ride summary.
//!
//! **Bounds and their sources.**
//!
//! - Limb forces: thesis 4.4, "forces of more than 3000 N (1500 N on each limb) can hardly
//!   be resisted by hands or feet": $|L|, |A| \le$ 1500 N ([`ActiveRiderConfig::limb_force_max`]).
//! - The feet only push on the pegs, the arms may pull the rider down to the bar: $F_z \ge$
//!   -300 N ([`ActiveRiderConfig::force_z_min`]; project choice, below one arm's pull).
//! - The box: $F_z \le$ 1500 N (thesis 4.4), $|F_x| \le$ 700 N (project choice).
//! - Force rate: 8 kN/s per component, below the peak rate of force development of an
//!   isometric leg press (Bogdanis et al. 2022, J. Hum. Kinet. 81:135-148, and Zushi et
//!   al. 2024, PLoS One 19:e0292428, report RFD over 50 ms epochs; their abstracts print no
//!   value, the figure here is the project's conservative choice, of the order of the
//!   several kN/s such tests give, not verified here). The lag $\tau$ = 40 ms is of the
//!   order of the electromechanical delay plus the first 50 ms of force rise those studies
//!   separate ("early phase RFD (< 100 ms)").
//! - Posture range: the body stays within $\pm$0.25 m fore-aft and $\pm$0.20 m vertically
//!   of the nominal posture (a standing rider between a crouch and straight legs; project
//!   choice), held by the posture servo, beyond it the end stops (50 kN/m); measured per
//!   run.
//!
//! ## The law (phase-based with preview; why not LQR)
//!
//! The command is
//!
//! $$ F^* = m\big(g\hat z + \omega^2 (r - r^*) + 2\zeta\omega\\, v\big) + \hat x\\,\frac{M^*}{r_z}, \qquad
//!    M^* = -k_\mu(\mu - \mu^*) - c_\mu\dot\mu, $$
//!
//! a posture servo (natural frequency $\omega$, damping $\zeta$, the feed-forward $mg$
//! carrying the rider's weight) plus the fore-aft force that gives the pitch moment $M^*$
//! about the chassis centre of mass. The servo brings the body back to its posture
//! slowly (1 Hz) while the pitch term acts fast: a reaction mass with limited travel.
//!
//! Throttle and brake: the rider adds a wheel torque $T^* = k_T(\mu^* - \mu) - c_T\dot\mu$
//! to the speed controller's (positive: more drive, negative: rear brake), **in the air**
//! (the reaction of the spinning rear wheel pitches the chassis: gas lifts the nose, the
//! rear brake drops it) and, as throttle only, **with one wheel on the ground and the other
//! up** (not while braking on both wheels): the rear
//! ([`ActiveRiderConfig::throttle_on_rear_contact`], the thesis' "partial throttling when
//! the rear wheel is in contact": drive pitches the nose up through the tyre force below
//! the centre of mass) or, by default, the front (the law as tuned in session 7, see the
//! key). The speed controller is the rider's too.
//!
//! Preview (the rider sees the terrain): $\mu^*$ is the pitch of the line through the
//! terrain points the two wheels will meet, predicted by a ballistic flight of the
//! chassis from the current state ([`ActiveRider::pitch_reference`]): on whoops the line
//! from crest to crest (the bike level over the crests, as ridden), on a jump the landing
//! slope (both wheels land together). With a wheel on the ground the prediction is made a
//! preview time ahead. The rider perceives it every
//! [`ActiveRiderConfig::perception_period`] and holds it in between (sample-and-hold; the
//! coupling integrates each period as its own run).
//!
//! **Why phase-based and not LQR with preview.** The whoops of 0.3 m and the jumps are
//! ridden airborne most of the time: the dynamics switch between flight (no tyre force,
//! the rider's only levers are the body and the wheel's spin) and contact (stiff tyres,
//! suspension); a model linearised about the rolling bike has neither the flight nor the
//! landing, and an LQR designed on it commands the suspension's contact forces that do not
//! exist in the air. The law above is what riders describe (body fore and aft, gas and
//! rear brake for pitch in the air, the bike level across the crests), has six
//! interpretable gains with physical units, and costs a few flops per evaluation (issue
//! 18's 2x budget). Its preview is exact where it matters, the landing point.
//!
//! ```
//! use rider::active::ActiveRiderConfig;
//! let r = ActiveRiderConfig::default().check()?;
//! // on level ground at rest the command is the rider's weight on the pegs
//! let f = r.command(&r.nominal_state(), 0.0, 0.0, 0.0, 0.0);
//! assert!(f[0].abs() < 1e-9 && (f[1] - 75.0 * 9.81).abs() < 1e-9);
//! let lf = r.split(f, r.nominal_state(), (0.0, 1.0));
//! let (fx, fz) = lf.total();
//! assert!(fx.abs() < 1e-9 && (fz - 75.0 * 9.81).abs() < 1e-9);
//! # Ok::<(), rider::Error>(())
//! ```

use crate::error::Result;
use crate::{DEFAULT_BAR, DEFAULT_PEG, RiderForces, STANDARD_GRAVITY};
use core_math::error::{check_finite, check_positive};

/// Number of states of the active rider: $[r_x, r_z, v_x, v_z, F_x, F_z]$.
pub const N_ACTIVE: usize = 6;

/// The active rider's state: centre of mass relative to the chassis centre of mass \[m\],
/// its velocity relative to it \[m/s\] (ground axes), and the total force on the chassis
/// $F = L + A$ \[N\] (ground axes, $z$ down).
pub type ActiveState = [f64; N_ACTIVE];

/// Unchecked configuration of [`ActiveRider`] (TOML table `active_rider`). Points are
/// chassis-frame $(x_3, z_3)$ \[m\] from the chassis centre of mass with the chassis level.
///
/// **Per-manoeuvre tuning.** The table's key `tuning` ([`RiderTuning`]: `"base"`, the
/// default, `"whoops"` or `"jump"`) chooses the values every key not given takes
/// ([`RiderTuning::config`]); the keys given override them. Without `tuning` the
/// defaults are [`ActiveRiderConfig::default`] (the session-9 law, bit for bit). The key
/// is read only: the configuration serialises every resolved value, not the tuning's name.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, from = "ActiveRiderTable")]
pub struct ActiveRiderConfig {
    /// Rider mass $m$ \[kg\], > 0. Default 75 (thesis 4.4).
    pub mass: f64,
    /// Gravity \[m/s^2\], > 0. Default 9.81.
    pub gravity: f64,
    /// Foot-peg P \[m\]. Default $(-0.20, 0.14)$ (thesis Table 3.2.2).
    pub peg: [f64; 2],
    /// Handlebar H \[m\]. Default $(0.10, -0.70)$ (thesis Table 3.2.2).
    pub bar: [f64; 2],
    /// Nominal centre of mass G \[m\]. Default (unset): 0.9 m above the foot-peg, $(-0.20,
    /// -0.76)$ on the default peg (a standing rider over the pegs; project choice).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub com: Option<[f64; 2]>,
    /// Largest limb force $|L|$, $|A|$ \[N\] (checked per sample). Default 1500 (thesis 4.4).
    pub limb_force_max: f64,
    /// Largest fore-aft total force $|F_x|$ \[N\], > 0. Default 700.
    pub force_x_max: f64,
    /// Smallest downward total force $F_z$ \[N\]: the feet only push, the arms may pull
    /// the rider down to the bar. Default -300.
    pub force_z_min: f64,
    /// Largest downward total force $F_z$ \[N\]. Default 1500 (thesis 4.4).
    pub force_z_max: f64,
    /// Largest force rate per component $\dot F_{max}$ \[N/s\], > 0. Default 8000.
    pub force_rate_max: f64,
    /// Force lag $\tau$ \[s\], > 0. Default 0.04.
    pub force_lag: f64,
    /// Posture range about the nominal posture, $(\Delta x, \Delta z)$ \[m\], > 0.
    /// Default $(0.25, 0.20)$.
    pub reach: [f64; 2],
    /// Stiffness of the end stops beyond the reach \[N/m\], > 0 (the limbs at full
    /// extension or the body on the bike: passive, not bounded). Default 50000.
    pub stop_stiffness: f64,
    /// Damping of the end stops \[N s/m\], >= 0. Default 2000.
    pub stop_damping: f64,
    /// Posture servo natural frequency \[Hz\], > 0. Default 1.
    pub posture_frequency: f64,
    /// Posture servo damping ratio, >= 0. Default 1.
    pub posture_damping: f64,
    /// Pitch stiffness of the body's moment $k_\mu$ \[N m/rad\], >= 0. Default 2000.
    pub pitch_stiffness: f64,
    /// Pitch damping of the body's moment $c_\mu$ \[N m s/rad\], >= 0. Default 400.
    pub pitch_damping: f64,
    /// Pitch stiffness of the wheel torque $k_T$ \[N m/rad\], >= 0. Default 10000.
    pub throttle_stiffness: f64,
    /// Pitch damping of the wheel torque $c_T$ \[N m s/rad\], >= 0. Default 1000.
    pub throttle_damping: f64,
    /// Preview time with a wheel on the ground \[s\], >= 0. Default 0.15.
    pub preview_time: f64,
    /// Perception period \[s\], >= 0: the pitch reference of the preview
    /// ([`ActiveRider::pitch_reference`]) is updated every `perception_period` and held in
    /// between (a sample-and-hold of what the rider sees; the coupled model integrates each
    /// period as its own run, so the held value's steps fall on step boundaries). 0: updated
    /// at every evaluation of the right-hand side. Default 0.02 (50 Hz).
    pub perception_period: f64,
    /// Width $W$ of the terrain's upper envelope the pitch reference follows \[m\], >= 0.
    /// Default 3.6 (a whoop's wavelength, thesis 5.2.1.2).
    pub envelope_length: f64,
    /// Which wheel's contact, with the other wheel in the air, enables the pitch throttle
    /// (the positive part of the wheel torque request $T^*$ added on the ground): `true` the
    /// rear (the thesis' "partial throttling when the rear wheel is in contact", 5.2.1.2),
    /// `false` the front. Default `false`: the law as tuned and tested in session 7, whose
    /// coupling took the bike's `[rear, front]` axle order for `[front, rear]` (issue 18,
    /// `docs/models/rider-controller.md`: with `true` the double at 9-10 m/s lands nose-up;
    /// retuning is open).
    pub throttle_on_rear_contact: bool,
    /// Leg extension in the air as a fraction of the vertical reach, in \[0, 1\]: the
    /// posture target rises by this much of `reach[1]` while both wheels are off the
    /// ground, pushing the bike down towards the terrain (and the body up). Default 0.
    pub flight_extension: f64,
}

impl Default for ActiveRiderConfig {
    fn default() -> Self {
        Self {
            mass: 75.0,
            gravity: STANDARD_GRAVITY,
            peg: DEFAULT_PEG,
            bar: DEFAULT_BAR,
            com: None,
            limb_force_max: 1500.0,
            force_x_max: 700.0,
            force_z_min: -300.0,
            force_z_max: 1500.0,
            force_rate_max: 8000.0,
            force_lag: 0.04,
            reach: [0.25, 0.20],
            stop_stiffness: 50_000.0,
            stop_damping: 2000.0,
            posture_frequency: 1.0,
            posture_damping: 1.0,
            pitch_stiffness: 2000.0,
            pitch_damping: 400.0,
            throttle_stiffness: 10_000.0,
            throttle_damping: 1000.0,
            preview_time: 0.15,
            perception_period: 0.02,
            envelope_length: 3.6,
            throttle_on_rear_contact: false,
            flight_extension: 0.0,
        }
    }
}

/// A named tuning of the active rider for one kind of manoeuvre (key `active_rider.tuning`;
/// `docs/models/rider-controller.md`, "Tuning per manoeuvre"): real riders ride whoops and
/// jumps differently, so a scenario picks the tuning of its manoeuvre and may override any
/// key of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RiderTuning {
    /// [`ActiveRiderConfig::default`]: the session-9 law (throttle enabled by the front
    /// wheel's contact), as every existing configuration rides.
    #[default]
    Base,
    /// Whoops with the thesis' rear-wheel throttle (5.2.1.2): see [`RiderTuning::config`].
    Whoops,
    /// Jumps with the thesis' rear-wheel throttle: see [`RiderTuning::config`].
    Jump,
}

impl RiderTuning {
    /// The configuration of this tuning. Every tuning keeps the force bounds, the force
    /// rate, the lag, the reach and the end stops of the base (the human limits are the
    /// rider's, not the manoeuvre's); they differ in the strategy:
    ///
    /// - `Base`: [`ActiveRiderConfig::default`].
    /// - `Whoops`: `throttle_on_rear_contact` (the thesis' rule), `envelope_length` 1.2 m
    ///   (a third of a whoop: the reference follows the next crest, not the highest point
    ///   of the next wavelength), `flight_extension` 0.6 (legs extended in the air, the
    ///   bike pushed down towards the next crest). On the Table 3.2.2 bike's ten 0.3 m
    ///   whoops 82 % of the contacts are on the crest side (base: 69 %).
    /// - `Jump`: `throttle_on_rear_contact`, `preview_time` 0.3 s (on the take-off the
    ///   rider looks at the landing, 2.7-3.9 m ahead at 9-13 m/s: with the base's 0.15 s
    ///   the preview at the lip of a short double sees the landing's face and the
    ///   rear-wheel throttle wheelies the bike off the lip, landing 0.39 rad nose-up).
    ///
    /// The figures and the ranges over which each choice holds are in
    /// `docs/models/rider-controller.md` ("Tuning per manoeuvre").
    pub fn config(self) -> ActiveRiderConfig {
        let base = ActiveRiderConfig::default();
        match self {
            RiderTuning::Base => base,
            RiderTuning::Whoops => ActiveRiderConfig {
                throttle_on_rear_contact: true,
                envelope_length: 1.2,
                flight_extension: 0.6,
                ..base
            },
            RiderTuning::Jump => ActiveRiderConfig {
                throttle_on_rear_contact: true,
                preview_time: 0.3,
                ..base
            },
        }
    }
}

/// The TOML form of [`ActiveRiderConfig`]: the tuning, then every key optional over it.
macro_rules! active_rider_table {
    ($($field:ident: $ty:ty),* $(,)?) => {
        #[derive(Debug, Clone, Default, serde::Deserialize)]
        #[serde(deny_unknown_fields, default)]
        struct ActiveRiderTable {
            tuning: RiderTuning,
            com: Option<[f64; 2]>,
            $($field: Option<$ty>,)*
        }

        impl From<ActiveRiderTable> for ActiveRiderConfig {
            fn from(t: ActiveRiderTable) -> Self {
                let mut c = t.tuning.config();
                if t.com.is_some() {
                    c.com = t.com;
                }
                $(if let Some(v) = t.$field {
                    c.$field = v;
                })*
                c
            }
        }
    };
}

active_rider_table!(
    mass: f64,
    gravity: f64,
    peg: [f64; 2],
    bar: [f64; 2],
    limb_force_max: f64,
    force_x_max: f64,
    force_z_min: f64,
    force_z_max: f64,
    force_rate_max: f64,
    force_lag: f64,
    reach: [f64; 2],
    stop_stiffness: f64,
    stop_damping: f64,
    posture_frequency: f64,
    posture_damping: f64,
    pitch_stiffness: f64,
    pitch_damping: f64,
    throttle_stiffness: f64,
    throttle_damping: f64,
    preview_time: f64,
    perception_period: f64,
    envelope_length: f64,
    throttle_on_rear_contact: bool,
    flight_extension: f64,
);

fn nonneg(name: &'static str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(core_math::Error::InvalidParameter {
            name,
            value: v,
            reason: "must be finite and >= 0",
        }
        .into())
    }
}

impl ActiveRiderConfig {
    /// The checked rider; `Err` names the first bad key (`active_rider.<key>`).
    pub fn check(&self) -> Result<ActiveRider> {
        check_positive("active_rider.mass", self.mass)?;
        check_positive("active_rider.gravity", self.gravity)?;
        check_finite("active_rider.peg", &self.peg)?;
        check_finite("active_rider.bar", &self.bar)?;
        let com = self.com.unwrap_or([self.peg[0], self.peg[1] - 0.9]);
        check_finite("active_rider.com", &com)?;
        check_positive("active_rider.limb_force_max", self.limb_force_max)?;
        check_positive("active_rider.force_x_max", self.force_x_max)?;
        check_finite("active_rider.force_z_min", &[self.force_z_min])?;
        check_positive("active_rider.stop_stiffness", self.stop_stiffness)?;
        nonneg("active_rider.stop_damping", self.stop_damping)?;
        let w = self.mass * self.gravity;
        if !(self.force_z_max.is_finite() && self.force_z_max >= w && self.force_z_min <= w) {
            return Err(core_math::Error::InvalidParameter {
                name: "active_rider.force_z_max",
                value: self.force_z_max,
                reason: "the range [force_z_min, force_z_max] must contain the rider's weight",
            }
            .into());
        }
        check_positive("active_rider.force_rate_max", self.force_rate_max)?;
        check_positive("active_rider.force_lag", self.force_lag)?;
        check_positive("active_rider.reach[0]", self.reach[0])?;
        check_positive("active_rider.reach[1]", self.reach[1])?;
        check_positive("active_rider.posture_frequency", self.posture_frequency)?;
        nonneg("active_rider.posture_damping", self.posture_damping)?;
        nonneg("active_rider.pitch_stiffness", self.pitch_stiffness)?;
        nonneg("active_rider.pitch_damping", self.pitch_damping)?;
        nonneg("active_rider.throttle_stiffness", self.throttle_stiffness)?;
        nonneg("active_rider.throttle_damping", self.throttle_damping)?;
        nonneg("active_rider.preview_time", self.preview_time)?;
        nonneg("active_rider.perception_period", self.perception_period)?;
        nonneg("active_rider.envelope_length", self.envelope_length)?;
        if !(self.flight_extension.is_finite() && (0.0..=1.0).contains(&self.flight_extension)) {
            return Err(core_math::Error::InvalidParameter {
                name: "active_rider.flight_extension",
                value: self.flight_extension,
                reason: "must be in [0, 1]",
            }
            .into());
        }
        let d = [self.bar[0] - self.peg[0], self.bar[1] - self.peg[1]];
        if d[0].hypot(d[1]) < 1e-3 {
            return Err(core_math::Error::InvalidParameter {
                name: "active_rider.bar",
                value: d[0].hypot(d[1]),
                reason: "the handlebar must be >= 1 mm from the foot-peg",
            }
            .into());
        }
        // the fore-aft force needs a lever r_z < 0 (module docs)
        if com[1] >= -0.1 {
            return Err(core_math::Error::InvalidParameter {
                name: "active_rider.com[1]",
                value: com[1],
                reason: "the rider's centre of mass must be >= 0.1 m above the chassis centre \
                         of mass (z_3 < -0.1): a standing rider",
            }
            .into());
        }
        Ok(ActiveRider {
            cfg: ActiveRiderConfig {
                com: Some(com),
                ..*self
            },
            com,
        })
    }
}

/// The checked active rider (build with [`ActiveRiderConfig::check`]; module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActiveRider {
    cfg: ActiveRiderConfig,
    /// The nominal centre of mass, resolved \[m\].
    com: [f64; 2],
}

#[inline]
fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// Rotates chassis-frame coordinates by the pitch: ground-axes offset (crate docs).
#[inline]
fn rotate(p: [f64; 2], (s, c): (f64, f64)) -> [f64; 2] {
    [p[0] * c + p[1] * s, -p[0] * s + p[1] * c]
}

impl ActiveRider {
    /// The configuration.
    pub fn config(&self) -> &ActiveRiderConfig {
        &self.cfg
    }

    /// Rider mass \[kg\].
    pub fn mass(&self) -> f64 {
        self.cfg.mass
    }

    /// Peg and handlebar, chassis frame \[m\].
    pub fn attachment_points(&self) -> ([f64; 2], [f64; 2]) {
        (self.cfg.peg, self.cfg.bar)
    }

    /// The nominal posture at rest on a level chassis, carrying its weight:
    /// $[G, 0, 0, 0, m g]$.
    pub fn nominal_state(&self) -> ActiveState {
        let c = &self.cfg;
        [self.com[0], self.com[1], 0.0, 0.0, 0.0, c.mass * c.gravity]
    }

    /// The nominal centre of mass relative to the chassis centre of mass in ground axes
    /// \[m\]: the posture target of the servo. It does not rotate with the chassis (the
    /// rider stands upright whatever the pitch, as rider A's torso keeps its angle to the
    /// ground, thesis 4.2).
    pub fn nominal_com(&self) -> [f64; 2] {
        self.com
    }

    /// The commanded total force $F^*$ on the chassis \[N\] (module docs), clamped into the
    /// box, for the rider `state`, chassis pitch `mu` \[rad\] and pitch rate `mu_dot`
    /// \[rad/s\], the pitch reference `mu_ref` \[rad\], and how airborne the bike is, `air` in
    /// \[0, 1\] (the posture target is the legs extended by `air` x `flight_extension` of the
    /// reach).
    pub fn command(
        &self,
        state: &ActiveState,
        mu: f64,
        mu_dot: f64,
        mu_ref: f64,
        air: f64,
    ) -> [f64; 2] {
        let c = &self.cfg;
        let m = c.mass;
        let w = std::f64::consts::TAU * c.posture_frequency;
        let (k, d) = (w * w, 2.0 * c.posture_damping * w);
        let mut nominal = self.nominal_com();
        // legs extended in the air: the bike is pushed down towards the crests
        nominal[1] -= air * c.flight_extension * c.reach[1];
        let mut f = [0.0; 2];
        for i in 0..2 {
            let e = state[i] - nominal[i];
            f[i] = m * (k * e + d * state[2 + i]);
        }
        f[1] += m * c.gravity;
        let moment = -c.pitch_stiffness * (mu - mu_ref) - c.pitch_damping * mu_dot;
        // M = r_z F_x - r_x F_z: the fore-aft force that adds M (r_z < 0 by check, the
        // lever bounded away from zero by the reach)
        let rz = state[1].min(-0.05);
        f[0] += moment / rz;
        [
            f[0].clamp(-c.force_x_max, c.force_x_max),
            f[1].clamp(c.force_z_min, c.force_z_max),
        ]
    }

    /// The rider's wheel torque request \[N m\] (positive: drive, negative: rear brake) for
    /// the pitch `mu`, rate `mu_dot` and reference `mu_ref` (module docs). The caller adds
    /// it in the air, and only its positive part (throttle) with the rear wheel on the
    /// ground (thesis 5.2.1.2: "partial throttling when the rear wheel is in contact").
    pub fn wheel_torque(&self, mu: f64, mu_dot: f64, mu_ref: f64) -> f64 {
        self.cfg.throttle_stiffness * (mu_ref - mu) - self.cfg.throttle_damping * mu_dot
    }

    /// The passive end-stop force on the chassis \[N\] (ground axes): per axis, beyond the
    /// reach from the nominal posture, $k_s(|e| - \Delta) \mathrm{sign}(e) + c_s v$ with $e$ the
    /// excursion and $v$ the relative velocity (the damping ramped in over the first 10 mm);
    /// zero inside the reach.
    pub fn stop_force(&self, state: &ActiveState) -> [f64; 2] {
        let c = &self.cfg;
        let nominal = self.nominal_com();
        let mut f = [0.0; 2];
        for i in 0..2 {
            let e = state[i] - nominal[i];
            let over = e.abs() - c.reach[i];
            if over > 0.0 {
                // the damping grows in over the first centimetre (no jump of the force)
                let ramp = (over / 0.01).min(1.0);
                f[i] = c.stop_stiffness * over * e.signum() + ramp * c.stop_damping * state[2 + i];
            }
        }
        f
    }

    /// The muscles' force on the chassis \[N\]: the force state $F$, scaled down (a factor
    /// in (0, 1]) so that neither limb of its split exceeds `limb_force_max` in this posture
    /// at the pitch sine and cosine `sc` (the split is linear in $F$, so the bound is exact).
    pub fn muscle_force(&self, state: &ActiveState, sc: (f64, f64)) -> [f64; 2] {
        let f = [state[4], state[5]];
        let lf = self.split(f, *state, sc);
        // squared magnitudes: the square root only when the bound is exceeded
        let worst2 = (lf.l_x * lf.l_x + lf.l_z * lf.l_z).max(lf.a_x * lf.a_x + lf.a_z * lf.a_z);
        let max = self.cfg.limb_force_max;
        if worst2 > max * max {
            let k = max / worst2.sqrt();
            [f[0] * k, f[1] * k]
        } else {
            f
        }
    }

    /// The force on the chassis \[N\]: the muscles' ([`ActiveRider::muscle_force`]) plus the
    /// end stops ([`ActiveRider::stop_force`]), at the pitch sine and cosine `sc`.
    pub fn applied_force(&self, state: &ActiveState, sc: (f64, f64)) -> [f64; 2] {
        let m = self.muscle_force(state, sc);
        let s = self.stop_force(state);
        [m[0] + s[0], m[1] + s[1]]
    }

    /// The state derivative for the command `command` (from [`ActiveRider::command`]), the
    /// chassis centre-of-mass acceleration `chassis_acc` $(\ddot x_s, \ddot z_s)$ \[m/s^2\]
    /// and the pitch sine and cosine `sc` (the body receives minus
    /// [`ActiveRider::applied_force`]).
    pub fn derivative(
        &self,
        state: &ActiveState,
        command: [f64; 2],
        chassis_acc: [f64; 2],
        sc: (f64, f64),
    ) -> ActiveState {
        self.derivative_with(state, command, chassis_acc, self.applied_force(state, sc))
    }

    /// [`ActiveRider::derivative`] with the applied force `applied` =
    /// [`ActiveRider::applied_force`] of `state` already computed \[N\].
    pub fn derivative_with(
        &self,
        state: &ActiveState,
        command: [f64; 2],
        chassis_acc: [f64; 2],
        applied: [f64; 2],
    ) -> ActiveState {
        let c = &self.cfg;
        let inv_m = 1.0 / c.mass;
        let f = applied;
        // a smooth rate limit: R tanh((F* - F) / (tau R)), |dF/dt| < R, slope 1/tau at 0
        let r = c.force_rate_max;
        let rate = |target: f64, f: f64| r * ((target - f) / (c.force_lag * r)).tanh();
        [
            state[2],
            state[3],
            -f[0] * inv_m - chassis_acc[0],
            -f[1] * inv_m + c.gravity - chassis_acc[1],
            rate(command[0], state[4]),
            rate(command[1], state[5]),
        ]
    }

    /// The peg and bar forces on the chassis for the total force `f` = $(F_x, F_z)$ \[N\] of
    /// `state`'s posture at pitch sine and cosine `sc` = $(\sin\mu, \cos\mu)$
    /// (module docs: no moment about the rider's centre of mass, the smallest arm force).
    pub fn split(&self, f: [f64; 2], state: ActiveState, sc: (f64, f64)) -> RiderForces {
        let p = rotate(self.cfg.peg, sc);
        let h = rotate(self.cfg.bar, sc);
        let g = [state[0], state[1]];
        let d = [h[0] - p[0], h[1] - p[1]];
        let gp = [g[0] - p[0], g[1] - p[1]];
        let s = cross(gp, f) / (d[0] * d[0] + d[1] * d[1]);
        let a = [-d[1] * s, d[0] * s];
        RiderForces {
            l_x: f[0] - a[0],
            l_z: f[1] - a[1],
            a_x: a[0],
            a_z: a[1],
        }
    }

    /// The pitch reference $\mu^*$ \[rad\] by ballistic preview (module docs). `axles` are
    /// the front and rear axle positions $(x, z)$ \[m\] (ground axes, $z$ down, road elevation
    /// $y$ up), `axle_vel` their velocities \[m/s\], `radii` the wheel radii \[m\], `ground`
    /// the road elevation $y(x)$ \[m\], and `on_ground` whether a wheel touches.
    ///
    /// The flight of each axle is predicted (constant velocity forward, free fall down,
    /// steps of 25 ms up to 1.5 s, the crossing interpolated) to the first touch of the
    /// terrain, and the prediction is taken at that time but at least `preview_time` ahead
    /// (with a wheel down: `preview_time`), so the reference is continuous through take-off
    /// and landing. `on_ground` is not needed for that (kept for the caller's clarity). $\mu^*$ is the pitch of the line through the two predicted axle chainages on
    /// the terrain's forward upper envelope $\hat y(x) = \max_{0 \le s \le W} y(x + s)$ (seven
    /// samples, $W$ = `envelope_length`): the line the tyres can touch, the crests of
    /// whoops, a ramp's or landing's own slope (forward only, so that a landing beyond a
    /// table's knuckle is seen as the landing's slope, not the table's).
    pub fn pitch_reference<F: Fn(f64) -> f64>(
        &self,
        axles: [[f64; 2]; 2],
        axle_vel: [[f64; 2]; 2],
        radii: [f64; 2],
        ground: F,
        on_ground: bool,
    ) -> f64 {
        let g = self.cfg.gravity;
        // lowest clearance of the two wheels at time t: (-z_axle(t)) - radius - y(x(t))
        let clearance = |t: f64| {
            let mut c = f64::INFINITY;
            for k in 0..2 {
                let x = axles[k][0] + axle_vel[k][0] * t;
                let z = axles[k][1] + axle_vel[k][1] * t + 0.5 * g * t * t;
                c = c.min(-z - radii[k] - ground(x));
            }
            c
        };
        let _ = on_ground;
        // the first touch of the predicted flight (0 when a wheel is already down), at
        // least the preview time ahead: continuous through take-off and landing
        let (mut t, mut c0) = (0.0, clearance(0.0));
        let dt = 0.025;
        let t_flight = if c0 <= 0.0 {
            0.0
        } else {
            loop {
                let t1 = t + dt;
                let c1 = clearance(t1);
                if c1 <= 0.0 {
                    // linear interpolation of the crossing (c0 > 0 >= c1)
                    break t + dt * c0 / (c0 - c1);
                }
                if t1 >= 1.5 {
                    break t1;
                }
                (t, c0) = (t1, c1);
            }
        };
        let t_hit = t_flight.max(self.cfg.preview_time);
        let xf = axles[0][0] + axle_vel[0][0] * t_hit;
        let xr = axles[1][0] + axle_vel[1][0] * t_hit;
        let dx = xf - xr;
        if dx.is_nan() || dx.abs() < 1e-3 {
            return 0.0;
        }
        let w = self.cfg.envelope_length;
        let envelope = |x: f64| {
            (0..=6)
                .map(|j| ground(x + f64::from(j) * w / 6.0))
                .fold(f64::NEG_INFINITY, f64::max)
        };
        ((envelope(xf) - envelope(xr)) / dx).atan()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Level chassis at rest in the nominal posture: the command carries exactly the
    /// rider's weight, the split gives peg + bar = (0, m g), no moment about G, and the
    /// derivative is zero (static equilibrium). Rounding only: 1e-9.
    #[test]
    fn flat_rest_holds_the_nominal_posture() {
        let r = ActiveRiderConfig::default().check().unwrap();
        let y = r.nominal_state();
        let f = r.command(&y, 0.0, 0.0, 0.0, 0.0);
        let w = 75.0 * 9.81;
        assert!(f[0].abs() < 1e-9 && (f[1] - w).abs() < 1e-9, "{f:?}");
        let lf = r.split(f, y, (0.0, 1.0));
        let (fx, fz) = lf.total();
        assert!(fx.abs() < 1e-9 && (fz - w).abs() < 1e-9);
        // the com above the peg: the legs carry everything, the arms nothing
        assert!(lf.a_x.abs() < 1e-9 && lf.a_z.abs() < 1e-9, "{lf:?}");
        let dy = r.derivative(&y, f, [0.0, 0.0], (0.0, 1.0));
        assert!(dy.iter().all(|v| v.abs() < 1e-9), "{dy:?}");
    }

    /// The split puts no moment about the rider's centre of mass, whatever the force,
    /// posture and pitch (the body does not rotate), and sums to the total. 1e-9 relative.
    #[test]
    fn split_has_no_moment_about_the_rider() {
        let r = ActiveRiderConfig::default().check().unwrap();
        for (f, g, mu) in [
            ([300.0, 900.0], [-0.3, -0.7], 0.2),
            ([-600.0, 200.0], [0.0, -0.9], -0.4),
            ([0.0, 1500.0], [-0.45, -0.6], 0.0),
        ] {
            let y = [g[0], g[1], 0.0, 0.0, f[0], f[1]];
            let (s, c) = f64::sin_cos(mu);
            let lf = r.split(f, y, (s, c));
            let p = rotate(r.cfg.peg, (s, c));
            let h = rotate(r.cfg.bar, (s, c));
            let m = cross([p[0] - g[0], p[1] - g[1]], lf.peg())
                + cross([h[0] - g[0], h[1] - g[1]], lf.bar());
            assert!(m.abs() < 1e-9 * 1500.0, "moment {m}");
            let (fx, fz) = lf.total();
            assert!((fx - f[0]).abs() < 1e-9 && (fz - f[1]).abs() < 1e-9);
        }
    }

    /// The command stays in the box and the force rate is bounded whatever the state
    /// (a wild posture, pitch and rate).
    #[test]
    fn command_and_rate_are_bounded() {
        let r = ActiveRiderConfig::default().check().unwrap();
        let c = *r.config();
        for y in [
            [1.0, 1.0, 5.0, -5.0, 0.0, 0.0],
            [-1.0, -2.0, -5.0, 5.0, 700.0, 1500.0],
            [0.0, -0.76, 0.0, 0.0, -700.0, 0.0],
        ] {
            for (mu, md) in [(0.8, 3.0), (-0.8, -3.0), (0.0, 0.0)] {
                let f = r.command(&y, mu, md, 0.0, if md > 0.0 { 1.0 } else { 0.0 });
                assert!(f[0].abs() <= c.force_x_max);
                assert!(f[1] >= c.force_z_min && f[1] <= c.force_z_max);
                let dy = r.derivative(&y, f, [3.0, -9.0], (0.1f64.sin(), 0.1f64.cos()));
                assert!(dy[4].abs() <= c.force_rate_max && dy[5].abs() <= c.force_rate_max);
            }
        }
    }

    /// Ballistic preview on a known terrain: a bike flying level 1 m above a downhill of
    /// slope -0.3 lands on it: the reference is atan(-0.3) (the line between two points of
    /// the same straight slope, exact up to rounding).
    #[test]
    fn preview_finds_the_landing_slope() {
        let r = ActiveRiderConfig::default().check().unwrap();
        let slope = -0.3;
        let ground = |x: f64| slope * x;
        let axles = [[1.4, -1.5], [0.0, -1.5]];
        let v = [[10.0, 0.0], [10.0, 0.0]];
        let mu = r.pitch_reference(axles, v, [0.33, 0.33], ground, false);
        assert!((mu - slope.atan()).abs() < 1e-12, "{mu}");
        // on flat ground: zero
        let mu0 = r.pitch_reference(axles, v, [0.33, 0.33], |_| 0.0, true);
        assert_eq!(mu0, 0.0);
    }

    #[test]
    fn bad_keys_are_named() {
        let bad = [
            (
                ActiveRiderConfig {
                    mass: 0.0,
                    ..Default::default()
                },
                "active_rider.mass",
            ),
            (
                ActiveRiderConfig {
                    force_z_max: 500.0,
                    ..Default::default()
                },
                "active_rider.force_z_max",
            ),
            (
                ActiveRiderConfig {
                    force_rate_max: -1.0,
                    ..Default::default()
                },
                "active_rider.force_rate_max",
            ),
            (
                ActiveRiderConfig {
                    com: Some([-0.2, 0.0]),
                    ..Default::default()
                },
                "active_rider.com[1]",
            ),
            (
                ActiveRiderConfig {
                    pitch_damping: f64::NAN,
                    ..Default::default()
                },
                "active_rider.pitch_damping",
            ),
        ];
        for (cfg, key) in bad {
            match cfg.check() {
                Err(crate::Error::Core(core_math::Error::InvalidParameter { name, .. })) => {
                    assert_eq!(name, key)
                }
                other => panic!("{key}: {other:?}"),
            }
        }
        let e = toml_like_unknown();
        assert!(e.is_err());
    }

    /// The table form: no key gives the defaults bit for bit; `tuning` sets the base of the
    /// keys not given and the keys given override it; a serialised configuration (every key,
    /// no tuning) reads back equal, so no key of the struct is missing from the table.
    #[test]
    fn tuning_is_the_base_of_the_table() {
        let d: ActiveRiderConfig = serde_json::from_str("{}").unwrap();
        assert_eq!(d, ActiveRiderConfig::default());
        let b: ActiveRiderConfig = serde_json::from_str(r#"{"tuning": "base"}"#).unwrap();
        assert_eq!(b, RiderTuning::Base.config());
        for t in [RiderTuning::Whoops, RiderTuning::Jump] {
            let name = serde_json::to_string(&t).unwrap();
            let c: ActiveRiderConfig = serde_json::from_str(&format!(
                r#"{{"tuning": {name}, "pitch_stiffness": 1234.0}}"#
            ))
            .unwrap();
            assert_eq!(
                c,
                ActiveRiderConfig {
                    pitch_stiffness: 1234.0,
                    ..t.config()
                }
            );
            assert!(c.throttle_on_rear_contact);
            // the human limits are the base's whatever the tuning
            let b = ActiveRiderConfig::default();
            assert_eq!(
                (
                    c.limb_force_max,
                    c.force_x_max,
                    c.force_z_min,
                    c.force_z_max
                ),
                (
                    b.limb_force_max,
                    b.force_x_max,
                    b.force_z_min,
                    b.force_z_max
                )
            );
            assert_eq!(
                (c.force_rate_max, c.force_lag, c.reach),
                (b.force_rate_max, b.force_lag, b.reach)
            );
            assert_eq!(
                (c.stop_stiffness, c.stop_damping),
                (b.stop_stiffness, b.stop_damping)
            );
        }
        let odd = ActiveRiderConfig {
            mass: 81.0,
            gravity: 9.8,
            peg: [-0.1, 0.2],
            bar: [0.2, -0.6],
            com: Some([-0.3, -0.7]),
            limb_force_max: 1400.0,
            force_x_max: 600.0,
            force_z_min: -200.0,
            force_z_max: 1400.0,
            force_rate_max: 7000.0,
            force_lag: 0.05,
            reach: [0.2, 0.15],
            stop_stiffness: 40_000.0,
            stop_damping: 1500.0,
            posture_frequency: 1.5,
            posture_damping: 0.9,
            pitch_stiffness: 2500.0,
            pitch_damping: 450.0,
            throttle_stiffness: 9000.0,
            throttle_damping: 900.0,
            preview_time: 0.2,
            perception_period: 0.01,
            envelope_length: 2.0,
            throttle_on_rear_contact: true,
            flight_extension: 0.3,
        };
        let j = serde_json::to_string(&odd).unwrap();
        let back: ActiveRiderConfig = serde_json::from_str(&j).unwrap();
        assert_eq!(back, odd);
        assert!(serde_json::from_str::<ActiveRiderConfig>(r#"{"tuning": "sand"}"#).is_err());
    }

    fn toml_like_unknown() -> std::result::Result<ActiveRiderConfig, serde_json::Error> {
        serde_json::from_str(r#"{"mass": 70.0, "masss": 1.0}"#)
    }
}
