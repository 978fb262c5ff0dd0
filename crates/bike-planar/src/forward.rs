//! Forward model: the five coordinates plus the two wheel spins, integrated in time.
//!
//! State $y = [q, \dot q, \dot\theta_r, \dot\theta_f]$ (12 components; the spin angles
//! themselves do not enter the dynamics). With $M_{q\theta}$ the spin coupling of
//! [`Bike::spin_coupling`] and $D = \mathrm{diag}(I_1, I_4)$,
//!
//! $$ \begin{bmatrix} M & M_{q\theta} \\\\ M_{q\theta}^T & D \end{bmatrix}
//!    \begin{bmatrix} \ddot q \\\\ \ddot\theta \end{bmatrix} =
//!    \begin{bmatrix} A_w g + A_s f_s + A_r f_r + Q_{tyre} - \textstyle\sum_i m_i J_i^T \dot J_i \dot q \\\\
//!    Q_{\theta} \end{bmatrix} , $$
//!
//! solved exactly per evaluation by eliminating the spin accelerations (the block $D$ is
//! diagonal): $(M - M_{q\theta} D^{-1} M_{q\theta}^T)\\,\ddot q = r_q - M_{q\theta} D^{-1}
//! r_\theta$ by a 5x5 Cholesky factorisation, then $\ddot\theta = D^{-1}(r_\theta -
//! M_{q\theta}^T \ddot q)$. The forces:
//!
//! - suspension $f_s$: front spring curve and quadri-linear damper on $(z_f, \dot z_f)$; rear
//!   either torsional on $(\alpha_r, \dot\alpha_r)$ or through the linkage $s(\alpha_r)$
//!   ([`crate::suspension`]);
//! - rider: any [`RiderInLoop`] (forces of the rider on the chassis, see
//!   [`RiderForces`]); the rider crate plugs in here. A rider may return forces
//!   $f_r = f_0 + K\ddot q$ ([`RiderInLoop::loop_forces`], [`LoopForces`]); the model then solves
//!   $(M_7 - A_r K)\\,[\ddot q, \ddot\theta] = \dots$ by LU instead of Cholesky, which closes
//!   the algebraic loop of rider B's $-m_r\ddot x_s$ exactly ([`RiderBLoop`],
//!   [`crate::rider_loop`]);
//! - tyres: radial spring-damper that only pushes, on the road height $y(x)$ (elevation,
//!   up positive) under each axle: deflection $\delta = R + z_a + y(x_a)$,
//!   $N = \max(0, k_t\delta + c_t\dot\delta)\\, s(\delta)$ with the smooth step
//!   $s$ of [`core_math::saturation`]; the force on the axle is $-N\\,(y'(x_a), 1)$ (the
//!   gradient of $\delta$: conservative when $c_t = 0$; vertical on level ground). The wheel
//!   leaves the ground when $\delta < 0$ and lands again. $y$ is the profile under the axle,
//!   or with [`crate::envelope::Envelope`] the envelope of the wheel's circle over short
//!   bumps ([`Ground::under_wheel`]);
//! - longitudinal tyre force from the slip $\kappa = -v_s / \max(|v_a|, v_{min})$, with $v_s$
//!   the velocity of the wheel's material point $R$ below the axle along the road tangent:
//!   $F_x = \mu N \tanh(C_\kappa \kappa / \mu)$ (slope $C_\kappa N$ at small slip, friction
//!   limit $\mu N$), acting at that point;
//! - torques $Q_\theta$ ([`Controls`]): drive on the rear wheel reacting on the swingarm
//!   (the thesis' shaft drive); brakes on each wheel reacting on swingarm or fork, as
//!   $-T_b \tanh(\dot\theta / \omega_0)$ (smoothed Coulomb). With
//!   [`ForwardConfig::chain`] the drive torque goes through the chain instead: a pull along
//!   the taut run between chassis and wheel ([`crate::chain`]).
//!
//! ```
//! use bike_planar::{params::BikeConfig, forward::*};
//! let bike = BikeConfig::default().check().unwrap();
//! let cfg = ForwardConfig::from_bike(&bike).check().unwrap();
//! let mut model = ForwardModel::new(&bike, &cfg, Flat, NoRider, Coast).unwrap();
//! let y0 = model.resting_state(10.0);
//! let n = model.contact_forces(0.0, &y0).normal;
//! assert!(n[0] > 0.0 && n[1] > 0.0);
//! ```

use core_math::ode::System;
use core_math::saturation::saturation;
use nalgebra::{SMatrix, Vector2};
use serde::{Deserialize, Serialize};

use crate::chain::Chain;
use crate::kinematics::{AR, Body, MU, Point, Q, ZF};
use crate::params::Bike;
pub use crate::rider_loop::RiderBLoop;
use crate::suspension::{ElementExtras, Linkage, QuadriLinearDamper, Spring};
use crate::{Error, Result};
use rider::RiderForces;

/// Length of the forward state vector.
pub const N_STATE: usize = 12;

/// The road under the wheels: elevation $y(x)$ \[m\] (up positive) and slope.
pub trait Ground {
    /// Elevation at chainage `x` \[m\].
    fn height(&self, x: f64) -> f64;
    /// Slope $dy/dx$ at `x` \[m/m\].
    fn slope(&self, x: f64) -> f64;

    /// Elevation \[m\] and slope \[m/m\] of the surface the tyre of `wheel` (0 front,
    /// 1 rear) deflects against when its axle is at chainage `x`: by default the profile
    /// under the axle; [`crate::envelope::Envelope`] gives the envelope of the wheel's circle.
    #[inline]
    fn under_wheel(&self, wheel: usize, x: f64) -> (f64, f64) {
        let _ = wheel;
        (self.height(x), self.slope(x))
    }
}

/// Level ground at elevation 0.
#[derive(Debug, Clone, Copy, Default)]
pub struct Flat;

impl Ground for Flat {
    fn height(&self, _x: f64) -> f64 {
        0.0
    }
    fn slope(&self, _x: f64) -> f64 {
        0.0
    }
}

impl Ground for road::profile::Profile {
    fn height(&self, x: f64) -> f64 {
        self.z_at(x)
    }
    fn slope(&self, x: f64) -> f64 {
        self.dz_dx(x)
    }
}

/// A ground given by a closure `x -> (elevation [m], slope [m/m])`.
#[derive(Debug, Clone, Copy)]
pub struct FnGround<F>(pub F);

impl<F: Fn(f64) -> (f64, f64)> Ground for FnGround<F> {
    fn height(&self, x: f64) -> f64 {
        (self.0)(x).0
    }
    fn slope(&self, x: f64) -> f64 {
        (self.0)(x).1
    }
}

impl<T: Ground + ?Sized> Ground for &T {
    fn height(&self, x: f64) -> f64 {
        (**self).height(x)
    }
    fn slope(&self, x: f64) -> f64 {
        (**self).slope(x)
    }
    fn under_wheel(&self, wheel: usize, x: f64) -> (f64, f64) {
        (**self).under_wheel(wheel, x)
    }
}

/// A view of the forward state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Coordinates $q$.
    pub q: Q,
    /// Rates $\dot q$.
    pub qd: Q,
    /// Wheel spin rates $[\dot\theta_r, \dot\theta_f]$ relative to swingarm and fork,
    /// forward rolling positive \[rad/s\].
    pub spin: [f64; 2],
}

impl State {
    /// From the state vector.
    pub fn from_array(y: &[f64; N_STATE]) -> Self {
        Self {
            q: Q::from_column_slice(&y[0..5]),
            qd: Q::from_column_slice(&y[5..10]),
            spin: [y[10], y[11]],
        }
    }

    /// To the state vector.
    pub fn to_array(&self) -> [f64; N_STATE] {
        let mut y = [0.0; N_STATE];
        y[0..5].copy_from_slice(self.q.as_slice());
        y[5..10].copy_from_slice(self.qd.as_slice());
        y[10] = self.spin[0];
        y[11] = self.spin[1];
        y
    }
}

/// The gain $K = \partial f_r / \partial \ddot q$ (4x5) of a rider whose forces depend on the
/// chassis accelerations: rows $[L_x, L_z, A_x, A_z]$, columns $q$ \[N per unit of
/// $\ddot q$: kg or kg m\].
pub type AccelerationGain = SMatrix<f64, 4, 5>;

/// What a rider gives the forward model inside the loop: $f_r = f_0 + K\ddot q$.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoopForces {
    /// The acceleration-independent part $f_0$ (rider on chassis, [`RiderForces`]).
    pub forces: RiderForces,
    /// The acceleration-proportional part $K$, or `None` when the forces do not depend on
    /// $\ddot q$ (the model then keeps its symmetric Cholesky solve).
    pub acceleration_gain: Option<AccelerationGain>,
}

/// A rider in the forward model's loop, as seen by the motorcycle: forces on the chassis at
/// foot-peg and handlebar (see [`RiderForces`] for the sign convention) from the time and
/// the bike's state, evaluated once per right-hand side.
///
/// **How it differs from [`rider::Rider`].** `rider::Rider` is a rider *model*: stateless
/// with respect to the caller (`&self`), it maps a rider state and a [`rider::ChassisMotion`]
/// (accelerations, peg and handlebar motion in ground axes) to forces and a state derivative,
/// so that any driver - the estimator's measured motion, [`rider::RiderA::simulate`], or this
/// crate's forward model - can integrate it. `RiderInLoop` is the forward model's *port*
/// (`&mut self`, from `(t, State)`): an adaptor may keep what the model needs between calls
/// (rider A's state set by [`crate::rider_loop::RiderACoupled`], a closure's captures) and
/// may return forces that depend linearly on the accelerations being solved for,
/// $f_r = f_0 + K\ddot q$ ([`RiderInLoop::loop_forces`]), which the forward model moves to
/// the left-hand side (rider B's $-m_r\ddot x_s$). [`RiderBLoop`] and
/// [`crate::rider_loop::RiderACoupled`] put the rider crate's models into this port; a closure
/// `FnMut(f64, &State) -> RiderForces` or [`NoRider`] also fit.
///
/// A rider whose forces depend on the accelerations (rider B's $-m_r\ddot x_s$, thesis
/// eq. 4.3.11) overrides [`RiderInLoop::loop_forces`] and returns the gain $K$; the forward model
/// then moves $A_r K \ddot q$ to the left-hand side and solves
/// $(M - A_r K)\\,\ddot q = \dots + A_r f_0$ exactly (LU, the matrix is not symmetric), so
/// there is no algebraic loop and no lag.
pub trait RiderInLoop {
    /// Rider forces at time `t` \[s\] and bike state `state`.
    fn forces(&mut self, t: f64, state: &State) -> RiderForces;

    /// The forces inside the forward model, with the tyre state `contact` of this evaluation
    /// (normal forces, deflections; `aids` not yet filled): $f_0$ and the gain $K$. The
    /// default is [`RiderInLoop::forces`] with no gain.
    fn loop_forces(&mut self, t: f64, state: &State, contact: &ContactForces) -> LoopForces {
        let _ = contact;
        LoopForces {
            forces: self.forces(t, state),
            acceleration_gain: None,
        }
    }
}

impl<F: FnMut(f64, &State) -> RiderForces> RiderInLoop for F {
    fn forces(&mut self, t: f64, state: &State) -> RiderForces {
        self(t, state)
    }
}

/// No rider (all rider forces zero).
#[derive(Debug, Clone, Copy, Default)]
pub struct NoRider;

impl RiderInLoop for NoRider {
    fn forces(&mut self, _t: f64, _state: &State) -> RiderForces {
        RiderForces::default()
    }
}

/// Wheel torques.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Controls {
    /// Drive torque on the rear wheel, forward positive \[N m\].
    pub drive: f64,
    /// Front brake torque magnitude, >= 0 \[N m\].
    pub brake_front: f64,
    /// Rear brake torque magnitude, >= 0 \[N m\].
    pub brake_rear: f64,
}

/// Something that sets the wheel torques.
pub trait Controller {
    /// Torques at time `t` \[s\] and state `state`.
    fn controls(&mut self, t: f64, state: &State) -> Controls;
}

/// No torques.
#[derive(Debug, Clone, Copy, Default)]
pub struct Coast;

impl Controller for Coast {
    fn controls(&mut self, _t: f64, _state: &State) -> Controls {
        Controls::default()
    }
}

/// Constant torques.
impl Controller for Controls {
    fn controls(&mut self, _t: f64, _state: &State) -> Controls {
        *self
    }
}

impl<F: FnMut(f64, &State) -> Controls> Controller for F {
    fn controls(&mut self, t: f64, state: &State) -> Controls {
        self(t, state)
    }
}

/// Speed tracking (thesis 5.2.1 scenarios): a total wheel torque
/// $u = m_e R_r (\dot v^* + k_v (v^* - \dot x_s))$, positive as rear drive, negative as
/// braking split between the wheels, each side saturated.
#[derive(Debug, Clone)]
pub struct SpeedController<V> {
    /// Target speed and acceleration $(v^*, \dot v^*)$ at time t \[m/s, m/s^2\].
    pub target: V,
    /// Effective mass $m_e$ (bike + rider) \[kg\].
    pub mass: f64,
    /// Rear wheel radius used to turn force into torque \[m\].
    pub radius: f64,
    /// Speed-error gain $k_v$ \[1/s\].
    pub gain: f64,
    /// Share of braking torque on the front wheel, in \[0, 1\].
    pub front_share: f64,
    /// Largest drive torque \[N m\].
    pub max_drive: f64,
    /// Largest total brake torque \[N m\].
    pub max_brake: f64,
}

impl<V: FnMut(f64) -> (f64, f64)> Controller for SpeedController<V> {
    fn controls(&mut self, t: f64, state: &State) -> Controls {
        let (v, a) = (self.target)(t);
        let u = self.mass * self.radius * (a + self.gain * (v - state.qd[0]));
        if u >= 0.0 {
            Controls {
                drive: u.min(self.max_drive),
                ..Controls::default()
            }
        } else {
            let b = (-u).min(self.max_brake);
            Controls {
                drive: 0.0,
                brake_front: self.front_share * b,
                brake_rear: (1.0 - self.front_share) * b,
            }
        }
    }
}

/// Tyre parameters of the forward model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TyreConfig {
    /// Radial stiffness $k_t$ \[N/m\].
    pub stiffness: f64,
    /// Radial damping $c_t$ \[N s/m\].
    pub damping: f64,
    /// Transition width $y_0$ of the contact switch $s(\delta)$ \[m\].
    pub contact_width: f64,
    /// Friction coefficient $\mu$ (0 disables longitudinal force).
    pub friction: f64,
    /// Longitudinal slip stiffness $C_\kappa$ per unit load (dimensionless).
    pub slip_stiffness: f64,
    /// Speed floor $v_{min}$ of the slip definition \[m/s\].
    pub slip_speed_floor: f64,
}

impl Default for TyreConfig {
    /// Typical motocross tyre values (the thesis gives only $k_t$; thesis-notes, "Where the
    /// thesis is silent"): $k_t$ = 150 kN/m (Table A.3.1), $c_t$ = 100 N s/m (Table
    /// A.3.1), $y_0$ = 1 mm, $\mu$ = 0.9 (loose dirt to hard pack), $C_\kappa$ = 10,
    /// $v_{min}$ = 1 m/s.
    fn default() -> Self {
        Self {
            stiffness: 150_000.0,
            damping: 100.0,
            contact_width: 1e-3,
            friction: 0.9,
            slip_stiffness: 10.0,
            slip_speed_floor: 1.0,
        }
    }
}

/// Rear suspension of the forward model.
#[derive(Debug, Clone, PartialEq)]
pub enum RearSuspension {
    /// Torque about the pivot from the swingarm angle: `spring` in N m/rad terms
    /// (torque vs angle) and `damper` on $\dot\alpha_r$.
    Torsional {
        /// Torque-angle curve.
        spring: Spring,
        /// Torque-rate curve.
        damper: QuadriLinearDamper,
    },
    /// A shock through the linkage $s(\alpha_r)$: force from `spring(s)` and
    /// `damper(s_dot)`, torque by virtual work.
    Linkage {
        /// Shock compression vs swingarm angle.
        linkage: Linkage,
        /// Shock spring (force vs shock compression).
        spring: Spring,
        /// Shock damper (force vs shock velocity).
        damper: QuadriLinearDamper,
    },
}

/// Configuration of the forward model.
#[derive(Debug, Clone, PartialEq)]
pub struct ForwardConfig {
    /// Fork spring (force vs $z_f$).
    pub front_spring: Spring,
    /// Fork damper (force vs $\dot z_f$).
    pub front_damper: QuadriLinearDamper,
    /// Rear suspension.
    pub rear: RearSuspension,
    /// Front tyre.
    pub front_tyre: TyreConfig,
    /// Rear tyre.
    pub rear_tyre: TyreConfig,
    /// Brake smoothing rate $\omega_0$ \[rad/s\].
    pub brake_smoothing: f64,
    /// Airborne pitch aid (thesis 5.2.1), acting only when both tyres are off the ground.
    pub pitch_aid: Option<Aid>,
    /// Airborne vertical aid (thesis 5.2.1), acting only when both tyres are off the ground.
    pub vertical_aid: Option<Aid>,
    /// Chain drive (thesis 3.2 test 4, [`crate::chain`]): `None` is the shaft drive (the
    /// drive torque between swingarm and rear wheel); `Some` carries the drive torque
    /// through the chain's pull between chassis and wheel.
    pub chain: Option<Chain>,
    /// Friction, position-dependent damping and inerter of `[front, rear]`
    /// ([`ElementExtras`], issue 19 item 5; all off by default; the rear's act on the
    /// shock through the linkage, or on $\alpha_r$ for the torsional rear).
    pub extras: [ElementExtras; 2],
}

impl ForwardConfig {
    /// The linear suspension of the bike's parameters (Table 3.2.2 for the preset) and
    /// default tyres.
    pub fn from_bike(bike: &Bike) -> Self {
        let c = bike.config();
        Self {
            front_spring: Spring::linear(c.fork_stiffness),
            front_damper: QuadriLinearDamper::linear(c.fork_damping),
            rear: RearSuspension::Torsional {
                spring: Spring::linear(c.rear_torsional_stiffness),
                damper: QuadriLinearDamper::linear(c.rear_torsional_damping),
            },
            front_tyre: TyreConfig::default(),
            rear_tyre: TyreConfig::default(),
            brake_smoothing: 0.5,
            pitch_aid: None,
            vertical_aid: None,
            chain: None,
            extras: [ElementExtras::default(); 2],
        }
    }

    /// The same configuration with every dissipation off - both dampers (the springs
    /// kept), tyre damping and tyre friction (no slip force) - for energy-conservation
    /// checks.
    pub fn without_dissipation(mut self) -> Self {
        self.front_damper = QuadriLinearDamper::linear(0.0);
        match &mut self.rear {
            RearSuspension::Torsional { damper, .. } | RearSuspension::Linkage { damper, .. } => {
                *damper = QuadriLinearDamper::linear(0.0)
            }
        }
        for t in [&mut self.front_tyre, &mut self.rear_tyre] {
            t.damping = 0.0;
            t.friction = 0.0;
        }
        for e in &mut self.extras {
            e.friction = None;
        }
        self
    }

    /// Validates every element (springs, dampers, tyre values >= 0 with stiffness,
    /// contact width and speed floor > 0, brake smoothing > 0).
    pub fn check(self) -> Result<Self> {
        self.front_spring.clone().check()?;
        self.front_damper.check()?;
        match &self.rear {
            RearSuspension::Torsional { spring, damper } => {
                spring.clone().check()?;
                damper.check()?;
            }
            RearSuspension::Linkage { spring, damper, .. } => {
                spring.clone().check()?;
                damper.check()?;
            }
        }
        for t in [&self.front_tyre, &self.rear_tyre] {
            for (name, v, strict) in [
                ("tyre.stiffness", t.stiffness, true),
                ("tyre.damping", t.damping, false),
                ("tyre.contact_width", t.contact_width, true),
                ("tyre.friction", t.friction, false),
                ("tyre.slip_stiffness", t.slip_stiffness, false),
                ("tyre.slip_speed_floor", t.slip_speed_floor, true),
            ] {
                if !(v.is_finite() && (v > 0.0 || (!strict && v == 0.0))) {
                    return Err(Error::Parameter {
                        name,
                        value: v,
                        reason: if strict {
                            "must be finite and > 0"
                        } else {
                            "must be finite and >= 0"
                        },
                    });
                }
            }
        }
        for aid in [&self.pitch_aid, &self.vertical_aid].into_iter().flatten() {
            aid.check()?;
        }
        if let Some(ch) = &self.chain {
            ch.check()?;
        }
        for e in self.extras {
            e.check()?;
        }
        if !(self.brake_smoothing.is_finite() && self.brake_smoothing > 0.0) {
            return Err(Error::Parameter {
                name: "brake_smoothing",
                value: self.brake_smoothing,
                reason: "must be finite and > 0",
            });
        }
        Ok(self)
    }
}

/// An airborne aid of thesis 5.2.1: a saturated proportional-derivative action
/// $u = \mathrm{clamp}(-k (x - x^*) - c \dot x, \pm u_{max})$ on the chassis, applied only
/// while both tyres are off the ground (deflection < 0). The pitch aid acts on $\mu$ as a
/// torque about +y \[N m\] (thesis: 1 Hz, damping ratio 0.5, +-5000 N m); the vertical aid on
/// $z_s$ as a force at the chassis centre of mass, z down \[N\] (thesis: 1 Hz, 0.3, 30 % of
/// the rider's weight).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Aid {
    /// Stiffness $k$ \[N m/rad or N/m\].
    pub stiffness: f64,
    /// Damping $c$ \[N m s/rad or N s/m\].
    pub damping: f64,
    /// Saturation $u_{max}$ \[N m or N\].
    pub limit: f64,
    /// Reference $x^*$ \[rad or m\].
    pub reference: f64,
}

impl Aid {
    /// Gains from a natural frequency `f_n` \[Hz\] and damping ratio `zeta` for the inertia
    /// `inertia` \[kg m^2 or kg\]: $k = I\omega_n^2$, $c = 2\zeta I\omega_n$.
    pub fn from_frequency(inertia: f64, f_n: f64, zeta: f64, limit: f64, reference: f64) -> Self {
        let w = 2.0 * std::f64::consts::PI * f_n;
        Self {
            stiffness: inertia * w * w,
            damping: 2.0 * zeta * inertia * w,
            limit,
            reference,
        }
    }

    /// The thesis pitch aid: 1 Hz, 0.5, +-5000 N m, for the pitch inertia `inertia`
    /// \[kg m^2\] (e.g. $M_{33}$ of the bike, plus the rider's share), about pitch 0.
    pub fn thesis_pitch(inertia: f64) -> Self {
        Self::from_frequency(inertia, 1.0, 0.5, 5000.0, 0.0)
    }

    /// The thesis vertical aid: 1 Hz, 0.3, limited to 30 % of the rider's weight, for the
    /// mass `mass` \[kg\], rider weight `rider_weight` \[N\], about `reference` \[m\].
    pub fn thesis_vertical(mass: f64, rider_weight: f64, reference: f64) -> Self {
        Self::from_frequency(mass, 1.0, 0.3, 0.3 * rider_weight, reference)
    }

    /// Validates: gains and limit finite and >= 0, reference finite.
    pub fn check(&self) -> Result<()> {
        for (name, v) in [
            ("aid.stiffness", self.stiffness),
            ("aid.damping", self.damping),
            ("aid.limit", self.limit),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::Parameter {
                    name,
                    value: v,
                    reason: "must be finite and >= 0",
                });
            }
        }
        if !self.reference.is_finite() {
            return Err(Error::Parameter {
                name: "aid.reference",
                value: self.reference,
                reason: "must be finite",
            });
        }
        Ok(())
    }

    /// The action at position `x` and rate `xd`.
    pub fn action(&self, x: f64, xd: f64) -> f64 {
        (-self.stiffness * (x - self.reference) - self.damping * xd).clamp(-self.limit, self.limit)
    }
}

/// Tyre forces at one state (ground truth for virtual experiments).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactForces {
    /// Normal force magnitudes $[N_f, N_r]$ \[N\].
    pub normal: [f64; 2],
    /// Longitudinal forces along the road tangent $[F_f, F_r]$, forward positive \[N\].
    pub longitudinal: [f64; 2],
    /// Tyre deflections $[\delta_f, \delta_r]$ \[m\] (negative: airborne).
    pub deflection: [f64; 2],
    /// Airborne aids applied $[T_\mu, F_z]$ \[N m, N\] (0 unless both tyres are off).
    pub aids: [f64; 2],
}

impl ContactForces {
    /// True when tyre `k` (0 front, 1 rear) touches the ground (deflection > 0).
    pub fn touching(&self, k: usize) -> bool {
        self.deflection[k] > 0.0
    }

    /// True when neither tyre touches the ground (both deflections <= 0): the condition of
    /// the airborne aids and of rider B's zero force.
    pub fn airborne(&self) -> bool {
        !self.touching(0) && !self.touching(1)
    }
}

/// The result of [`ForwardModel::static_state`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticState {
    /// The state (static equilibrium when `converged`).
    pub y: [f64; N_STATE],
    /// Largest remaining acceleration of $(z_s, \mu, z_f, \alpha_r)$ \[m/s^2, rad/s^2\].
    pub residual: f64,
    /// Newton iterations used.
    pub iterations: usize,
    /// True when the residual is below the tolerance.
    pub converged: bool,
}

/// Everything one evaluation of the forward model computes (ground truth for virtual
/// sensors and experiments).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// Accelerations $\ddot q$.
    pub qdd: Q,
    /// Wheel spin accelerations $[\ddot\theta_r, \ddot\theta_f]$ \[rad/s^2\].
    pub spin_acc: [f64; 2],
    /// Tyre forces and aids.
    pub contact: ContactForces,
    /// Suspension forces $[S_f, T_r]$ \[N, N m\].
    pub suspension: [f64; 2],
    /// Rider forces on the chassis actually applied, $f_0 + K\ddot q$ \[N\].
    pub rider: RiderForces,
    /// Wheel torques applied by the controller.
    pub controls: Controls,
    /// Chain tension \[N\] (0 without a chain).
    pub chain_tension: f64,
}

/// The forward model as an ODE system ([`core_math::ode::System`]).
pub struct ForwardModel<'a, G, R, C> {
    bike: &'a Bike,
    cfg: &'a ForwardConfig,
    /// The road.
    pub ground: G,
    /// The rider.
    pub rider: R,
    /// The wheel-torque controller.
    pub controller: C,
}

/// Solves $[M, C; C^T, D]\\,[\ddot q; \ddot\theta] = [r; r_\theta]$ with the gain term
/// $-A_r K$ added to $M$ when `gain` is `Some((A_r, K))`, $D = \mathrm{diag}(d)$, by
/// eliminating $\ddot\theta$ (module docs); returns $(\ddot q, \ddot\theta)$.
fn solve_spin_reduced(
    m5: &crate::kinematics::Matrix5,
    cpl: &SMatrix<f64, 5, 2>,
    d: [f64; 2],
    r: &Q,
    r_spin: [f64; 2],
    gain: Option<(&SMatrix<f64, 5, 4>, &AccelerationGain)>,
) -> (Q, [f64; 2]) {
    // M_r = M - C D^-1 C^T, r_r = r - C D^-1 r_spin; the zero entries of C (3 of 10 are
    // non-zero) are skipped, which changes no result (subtracting 0 x finite is exact)
    let d_inv = [1.0 / d[0], 1.0 / d[1]];
    let mut m_red = *m5;
    let mut r_red = *r;
    for k in 0..2 {
        for i in 0..5 {
            let ci = cpl[(i, k)] * d_inv[k];
            if ci != 0.0 {
                for j in 0..5 {
                    m_red[(i, j)] -= ci * cpl[(j, k)];
                }
                r_red[i] -= ci * r_spin[k];
            }
        }
    }
    let qdd = match gain {
        Some((a, k)) => solve_with_gain(&m_red, &r_red, a, k),
        None => match Chol5::new(&m_red) {
            Some(ch) => ch.solve(&r_red),
            // not positive definite (non-physical inertias)
            None => Q::from_element(f64::NAN),
        },
    };
    let mut th = [0.0; 2];
    for (k, t) in th.iter_mut().enumerate() {
        let mut a = r_spin[k];
        for i in 0..5 {
            a -= cpl[(i, k)] * qdd[i];
        }
        *t = a * d_inv[k];
    }
    (qdd, th)
}

/// Cholesky factor of a 5x5 symmetric positive definite matrix (unrolled, on the stack;
/// the reduced mass matrix of [`ForwardModel::evaluate`]).
struct Chol5 {
    l: [[f64; 5]; 5],
    /// Reciprocals of the diagonal of `l` (multiplications instead of divisions).
    inv: [f64; 5],
}

// triangular loops over indices read as the textbook algorithm
#[allow(clippy::needless_range_loop)]
impl Chol5 {
    /// `None` unless positive definite (a pivot <= 0 or NaN).
    #[inline]
    fn new(a: &crate::kinematics::Matrix5) -> Option<Self> {
        let mut l = [[0.0; 5]; 5];
        let mut inv = [0.0; 5];
        for j in 0..5 {
            let mut d = a[(j, j)];
            for k in 0..j {
                d -= l[j][k] * l[j][k];
            }
            if d.is_nan() || d <= 0.0 {
                return None;
            }
            let djj = d.sqrt();
            l[j][j] = djj;
            inv[j] = 1.0 / djj;
            for i in j + 1..5 {
                let mut s = a[(i, j)];
                for k in 0..j {
                    s -= l[i][k] * l[j][k];
                }
                l[i][j] = s * inv[j];
            }
        }
        Some(Self { l, inv })
    }

    /// $A^{-1} b$.
    #[inline]
    fn solve(&self, b: &Q) -> Q {
        let l = &self.l;
        let mut y = [0.0; 5];
        for i in 0..5 {
            let mut s = b[i];
            for k in 0..i {
                s -= l[i][k] * y[k];
            }
            y[i] = s * self.inv[i];
        }
        for i in (0..5).rev() {
            let mut s = y[i];
            for k in i + 1..5 {
                s -= l[k][i] * y[k];
            }
            y[i] = s * self.inv[i];
        }
        Q::from(y)
    }
}

/// Solves $(M_r - A_r K)\\,\ddot q = r$ exactly, $M_r$ the (SPD) reduced mass matrix. When
/// $K$ has a single non-zero column $j$ (rider B: $j = x_s$) the matrix is a rank-one update
/// $M_r - u e_j^T$, $u = A_r K e_j$, and the Sherman-Morrison formula
/// $\ddot q = y + z\\, y_j / (1 - z_j)$, $y = M_r^{-1} r$, $z = M_r^{-1} u$, keeps the
/// Cholesky factorisation; otherwise, or when $1 - z_j$ is not safely away from 0, LU with
/// partial pivoting. Singular systems give NaN.
fn solve_with_gain(
    m_red: &crate::kinematics::Matrix5,
    r: &Q,
    a_r: &SMatrix<f64, 5, 4>,
    k: &AccelerationGain,
) -> Q {
    // the single non-zero column of K, if there is exactly one
    let mut single = None;
    let mut count = 0;
    for j in 0..5 {
        if (0..4).any(|i| k[(i, j)] != 0.0) {
            single = Some(j);
            count += 1;
        }
    }
    if let (Some(j), 1) = (single, count)
        && let Some(ch) = Chol5::new(m_red)
    {
        let u = a_r * k.column(j);
        let y = ch.solve(r);
        let z = ch.solve(&u);
        let den = 1.0 - z[j];
        if den.abs() > 1e-8 {
            return y + z * (y[j] / den);
        }
    }
    let lhs = m_red - a_r * k;
    lhs.lu()
        .solve(r)
        .unwrap_or_else(|| Q::from_element(f64::NAN))
}

/// $A_r = [J_P^T, J_H^T]$ (5x4) at $q$: the generalised force of unit rider forces on the
/// chassis at the foot-peg and handlebar (same sums as [`Bike::rider_force`]).
pub(crate) fn rider_projection(b: &Bike, q: &Q) -> SMatrix<f64, 5, 4> {
    let c = b.config();
    let (sn, cs) = q[MU].sin_cos();
    let mut a = SMatrix::<f64, 5, 4>::zeros();
    for (col, p) in [(0, c.footpeg), (2, c.handlebar)] {
        // unit x force: local (c, s); unit z force: local (-s, c); moment p_z f_x - p_x f_z
        a[(0, col)] = 1.0;
        a[(MU, col)] = p[1] * cs - p[0] * sn;
        a[(1, col + 1)] = 1.0;
        a[(MU, col + 1)] = -p[1] * sn - p[0] * cs;
    }
    a
}

/// Potential of the tyre force $k\delta s(\delta)$ from 0 to $\delta$ (closed form).
fn tyre_potential(k: f64, a: f64, d: f64) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    let r = (d * d + a * a).sqrt();
    0.5 * k * (0.5 * d * d + 0.5 * (d * r - a * a * (d / a).asinh()))
}

impl<'a, G: Ground, R: RiderInLoop, C: Controller> ForwardModel<'a, G, R, C> {
    /// A model of `bike` with the forward configuration `cfg` (checked), on `ground`.
    ///
    /// Errors: a wheel spin inertia of zero (the spin equations would be singular).
    pub fn new(
        bike: &'a Bike,
        cfg: &'a ForwardConfig,
        ground: G,
        rider: R,
        controller: C,
    ) -> Result<Self> {
        for (name, v) in [
            ("rear_wheel_inertia", bike.config().rear_wheel_inertia),
            ("front_wheel_inertia", bike.config().front_wheel_inertia),
        ] {
            if v <= 0.0 {
                return Err(Error::Parameter {
                    name,
                    value: v,
                    reason: "the forward model needs a spin inertia > 0",
                });
            }
        }
        Ok(Self {
            bike,
            cfg,
            ground,
            rider,
            controller,
        })
    }

    /// The bike's parameters.
    pub fn bike_config(&self) -> &crate::params::BikeConfig {
        self.bike.config()
    }

    /// Suspension forces $[S_f, T_r]$ at $(q, \dot q)$ \[N, N m\]: springs, dampers and
    /// the extras' friction and position dependence (not the inerters' $b\ddot z$, which
    /// are part of the mass matrix).
    pub fn suspension_forces(&self, q: &Q, qd: &Q) -> [f64; 2] {
        let c = self.cfg;
        let [ef, er] = &c.extras;
        let sf = c.front_spring.force(q[ZF])
            + ef.damping_force(c.front_damper.force(qd[ZF]), q[ZF], qd[ZF]);
        let tr = match &c.rear {
            RearSuspension::Torsional { spring, damper } => {
                spring.force(q[AR]) + er.damping_force(damper.force(qd[AR]), q[AR], qd[AR])
            }
            RearSuspension::Linkage {
                linkage,
                spring,
                damper,
            } => linkage.torque(q[AR], qd[AR], |s, sd| {
                spring.force(s) + er.damping_force(damper.force(sd), s, sd)
            }),
        };
        [sf, tr]
    }

    /// The rear inerter's shock geometry $[s', s'']$ at $\alpha_r$ (torsional rear: $[1, 0]$).
    fn rear_inerter_ratio(&self, alpha_r: f64) -> [f64; 2] {
        match &self.cfg.rear {
            RearSuspension::Torsional { .. } => [1.0, 0.0],
            RearSuspension::Linkage { linkage, .. } => {
                let [_, ds, dds] = linkage.shock(alpha_r);
                [ds, dds]
            }
        }
    }

    /// A state at forward speed `v` \[m/s\] with the wheels rolling and the suspension at
    /// a rough static estimate (the linear sag under the bike's own weight); integrate a
    /// second or so with damping to settle it exactly.
    pub fn resting_state(&self, v: f64) -> [f64; N_STATE] {
        let b = self.bike;
        let c = b.config();
        let g = c.gravity;
        let w = b.mass() * g;
        let nf = w * c.com_from_rear / c.wheelbase;
        let nr = w - nf;
        let kf = (self.cfg.front_spring.force(0.01) / 0.01).max(1.0);
        let zf = nf * c.caster.cos() / kf;
        let kr = match &self.cfg.rear {
            RearSuspension::Torsional { spring, .. } => (spring.force(0.01) / 0.01).max(1.0),
            RearSuspension::Linkage {
                linkage, spring, ..
            } => {
                let [_, ds, _] = linkage.shock(0.0);
                ((spring.force(0.01) / 0.01) * ds * ds).max(1.0)
            }
        };
        let ar = nr * c.swingarm_length * (c.swingarm_angle0).cos() / kr;
        let mut q = Q::new(0.0, 0.0, 0.0, zf, ar);
        // lower the chassis so that both tyres carry roughly their static load
        let z = Q::zeros();
        let za_f = b.point(Point::FrontAxle, &q, &z).position[1];
        let za_r = b.point(Point::RearAxle, &q, &z).position[1];
        let df = nf / self.cfg.front_tyre.stiffness - (c.front_radius + za_f);
        let dr = nr / self.cfg.rear_tyre.stiffness - (c.rear_radius + za_r);
        q[1] = 0.5 * (df + dr);
        q[MU] = (dr - df) / c.wheelbase;
        let st = State {
            q,
            qd: Q::new(v, 0.0, 0.0, 0.0, 0.0),
            spin: [v / c.rear_radius, v / c.front_radius],
        };
        st.to_array()
    }

    /// The static equilibrium at forward speed `v` \[m/s\] with the wheels rolling, found by
    /// Newton's method from [`Self::resting_state`]: the unknowns $(z_s, \mu, z_f, \alpha_r)$
    /// are adjusted until their accelerations vanish (the forces of this model, its rider
    /// and its controller at $t = 0$, on its ground at $x_s = 0$), with a finite-difference
    /// Jacobian (steps 1e-7) and step halving. A numerical outcome, not an error: see
    /// [`StaticState::converged`] (tolerance: largest of the four accelerations below
    /// `1e-9` m/s^2 or rad/s^2, at most 50 iterations).
    pub fn static_state(&mut self, v: f64) -> StaticState {
        const IDX: [usize; 4] = [1, MU, ZF, AR];
        let mut y = self.resting_state(v);
        let residual = |m: &mut Self, y: &[f64; N_STATE]| {
            let e = m.evaluate(0.0, y);
            nalgebra::Vector4::new(e.qdd[1], e.qdd[MU], e.qdd[ZF], e.qdd[AR])
        };
        let mut r = residual(self, &y);
        let mut iterations = 0;
        while iterations < 50 && r.amax() > 1e-9 {
            iterations += 1;
            let mut jac = nalgebra::Matrix4::<f64>::zeros();
            for (col, &i) in IDX.iter().enumerate() {
                let h = 1e-7;
                let mut yp = y;
                yp[i] += h;
                let mut ym = y;
                ym[i] -= h;
                let d = (residual(self, &yp) - residual(self, &ym)) / (2.0 * h);
                jac.set_column(col, &d);
            }
            let Some(step) = jac.lu().solve(&r) else {
                break;
            };
            let mut lambda = 1.0;
            let mut accepted = false;
            for _ in 0..20 {
                let mut yt = y;
                for (col, &i) in IDX.iter().enumerate() {
                    yt[i] -= lambda * step[col];
                }
                let rt = residual(self, &yt);
                if rt.amax().is_finite() && rt.amax() < r.amax() {
                    y = yt;
                    r = rt;
                    accepted = true;
                    break;
                }
                lambda *= 0.5;
            }
            if !accepted {
                break;
            }
        }
        StaticState {
            y,
            residual: r.amax(),
            iterations,
            converged: r.amax() <= 1e-9,
        }
    }

    /// Every quantity of one evaluation at time `t` and state `y`: accelerations, tyre and
    /// suspension forces, the rider forces actually applied (including the
    /// acceleration-proportional part) and the controls.
    pub fn evaluate(&mut self, t: f64, y: &[f64; N_STATE]) -> Evaluation {
        let b = self.bike;
        let c = b.config();
        let st = State::from_array(y);
        let (q, qd) = (st.q, st.qd);
        let it = b.inertia_terms(&q, &qd);
        let (mut m5, coriolis, a_w) = (it.m, it.coriolis, it.a_w);
        let fs = self.suspension_forces(&q, &qd);
        let ctl = self.controller.controls(t, &st);
        // A_s f_s = [0, 0, 0, -S_f, -T_r]
        let mut rhs = a_w * c.gravity - coriolis;
        rhs[ZF] -= fs[0];
        rhs[AR] -= fs[1];
        // parallel inerters (crate::suspension): T = b_f zf'^2 / 2 + b_r (s' ar')^2 / 2
        let [b_f, b_r] = [self.cfg.extras[0].inerter, self.cfg.extras[1].inerter];
        if b_f != 0.0 {
            m5[(ZF, ZF)] += b_f;
        }
        if b_r != 0.0 {
            let [ds, dds] = self.rear_inerter_ratio(q[AR]);
            m5[(AR, AR)] += b_r * ds * ds;
            rhs[AR] -= b_r * ds * dds * qd[AR] * qd[AR];
        }
        // smoothed Coulomb brakes (the tanh only when a brake acts)
        let brake = |t_b: f64, spin: f64| {
            if t_b == 0.0 {
                0.0
            } else {
                -t_b * (spin / self.cfg.brake_smoothing).tanh()
            }
        };
        let mut rhs_spin = [
            brake(ctl.brake_rear, st.spin[0]),
            brake(ctl.brake_front, st.spin[1]),
        ];
        let mut chain_tension = 0.0;
        match &self.cfg.chain {
            None => rhs_spin[0] += ctl.drive,
            Some(ch) => {
                let p = ch.pull(b, &q, &it.rear_axle, ctl.drive);
                rhs += p.q;
                rhs_spin[0] += p.spin;
                chain_tension = p.tension;
            }
        }
        let mut contact = ContactForces::default();
        for (k, (ax, body, tyre, radius)) in [
            (
                &it.front_axle,
                Body::FrontWheel,
                &self.cfg.front_tyre,
                c.front_radius,
            ),
            (
                &it.rear_axle,
                Body::RearWheel,
                &self.cfg.rear_tyre,
                c.rear_radius,
            ),
        ]
        .into_iter()
        .enumerate()
        {
            let va = ax.jacobian * qd;
            let x = ax.position[0];
            let (y_road, slope) = self.ground.under_wheel(k, x);
            let delta = radius + ax.position[1] + y_road;
            let delta_d = va[1] + slope * va[0];
            let n = (tyre.stiffness * delta + tyre.damping * delta_d).max(0.0)
                * saturation(delta, tyre.contact_width);
            let fn_axle = Vector2::new(-n * slope, -n);
            rhs += ax.jacobian.transpose() * fn_axle;
            // longitudinal force at the material point R below the axle
            let jw = match body {
                Body::RearWheel => Q::new(0.0, 0.0, 1.0, 0.0, -1.0),
                _ => Q::new(0.0, 0.0, 1.0, 0.0, 0.0),
            };
            let omega = jw.dot(&qd) - st.spin[1 - k]; // absolute rate about +y
            let vc = Vector2::new(va[0] + omega * radius, va[1]);
            let norm = (1.0 + slope * slope).sqrt();
            let tang = Vector2::new(1.0 / norm, -slope / norm);
            let vs = vc.dot(&tang);
            let vref = va.dot(&tang).abs().max(tyre.slip_speed_floor);
            let fx = if tyre.friction > 0.0 && n > 0.0 {
                let kappa = -vs / vref;
                tyre.friction * n * (tyre.slip_stiffness * kappa / tyre.friction).tanh()
            } else {
                0.0
            };
            let ft = tang * fx;
            rhs += ax.jacobian.transpose() * ft + jw * (radius * ft[0]);
            rhs_spin[1 - k] -= radius * ft[0];
            contact.normal[k] = n;
            contact.longitudinal[k] = fx;
            contact.deflection[k] = delta;
        }
        // the rider, with the contact state of this evaluation
        let lf = self.rider.loop_forces(t, &st, &contact);
        // A_r once when the gain needs it too (one sin/cos of mu less)
        let a_r = lf.acceleration_gain.map(|_| rider_projection(b, &q));
        match &a_r {
            Some(a) => rhs += a * nalgebra::Vector4::from(lf.forces.as_array()),
            None if lf.forces != RiderForces::default() => rhs += b.rider_force(&q, &lf.forces),
            None => {}
        }
        if contact.airborne() {
            if let Some(a) = &self.cfg.pitch_aid {
                contact.aids[0] = a.action(q[MU], qd[MU]);
                rhs[MU] += contact.aids[0];
            }
            if let Some(a) = &self.cfg.vertical_aid {
                contact.aids[1] = a.action(q[1], qd[1]);
                rhs[1] += contact.aids[1];
            }
        }
        // The 7x7 system [M, C; C^T, D] [qdd; thdd] = [rhs; rhs_spin] with the diagonal
        // spin block D = diag(I_1, I_4), solved exactly by eliminating the spins (Schur
        // complement, SPD when M_7 is): (M - C D^-1 C^T) qdd = rhs - C D^-1 rhs_spin, then
        // thdd = D^-1 (rhs_spin - C^T qdd).
        let gain = match (&lf.acceleration_gain, &a_r) {
            (Some(k), Some(a)) => Some((a, k)),
            _ => None,
        };
        let (qdd, sol) = solve_spin_reduced(
            &m5,
            &b.spin_coupling(),
            [c.rear_wheel_inertia, c.front_wheel_inertia],
            &rhs,
            rhs_spin,
            gain,
        );
        let rider = match &lf.acceleration_gain {
            None => lf.forces,
            Some(k) => {
                let f = nalgebra::Vector4::from(lf.forces.as_array()) + k * qdd;
                RiderForces::from_array([f[0], f[1], f[2], f[3]])
            }
        };
        Evaluation {
            qdd,
            spin_acc: sol,
            contact,
            suspension: fs,
            rider,
            controls: ctl,
            chain_tension,
        }
    }

    /// Tyre forces at time `t` and state `y`.
    pub fn contact_forces(&mut self, t: f64, y: &[f64; N_STATE]) -> ContactForces {
        self.evaluate(t, y).contact
    }

    /// Mechanical energy (kinetic + gravity + springs + tyres) \[J\], for conservation
    /// checks; the rear linkage spring energy is integrated along the shock stroke; the
    /// inerters' $\tfrac12 b \dot z^2$ count as kinetic energy.
    pub fn energy(&self, y: &[f64; N_STATE]) -> f64 {
        let b = self.bike;
        let c = b.config();
        let st = State::from_array(y);
        let m = b.mass_matrix(&st.q);
        let cpl = b.spin_coupling();
        let sp = Vector2::from(st.spin);
        let [b_f, b_r] = [self.cfg.extras[0].inerter, self.cfg.extras[1].inerter];
        let s_dot = self.rear_inerter_ratio(st.q[AR])[0] * st.qd[AR];
        let kinetic = 0.5 * st.qd.dot(&(m * st.qd))
            + st.qd.dot(&(cpl * sp))
            + 0.5 * (c.rear_wheel_inertia * sp[0] * sp[0] + c.front_wheel_inertia * sp[1] * sp[1])
            + 0.5 * (b_f * st.qd[ZF] * st.qd[ZF] + b_r * s_dot * s_dot);
        let z = Q::zeros();
        let mut v = 0.0;
        for body in Body::ALL {
            let (mass, _) = b.body_inertia(body);
            v -= mass * c.gravity * b.body(body, &st.q, &z).com.position[1];
        }
        v += self.cfg.front_spring.energy(st.q[ZF]);
        v += match &self.cfg.rear {
            RearSuspension::Torsional { spring, .. } => spring.energy(st.q[AR]),
            RearSuspension::Linkage {
                linkage, spring, ..
            } => spring.energy(linkage.shock(st.q[AR])[0]) - spring.energy(linkage.shock(0.0)[0]),
        };
        for (k, (pt, tyre, radius)) in [
            (Point::FrontAxle, &self.cfg.front_tyre, c.front_radius),
            (Point::RearAxle, &self.cfg.rear_tyre, c.rear_radius),
        ]
        .into_iter()
        .enumerate()
        {
            let p = b.point(pt, &st.q, &z).position;
            let delta = radius + p[1] + self.ground.under_wheel(k, p[0]).0;
            v += tyre_potential(tyre.stiffness, tyre.contact_width, delta);
        }
        kinetic + v
    }
}

impl<G: Ground, R: RiderInLoop, C: Controller> System<N_STATE> for ForwardModel<'_, G, R, C> {
    fn rhs(&mut self, t: f64, y: &[f64; N_STATE], dydt: &mut [f64; N_STATE]) {
        let e = self.evaluate(t, y);
        dydt[0..5].copy_from_slice(&y[5..10]);
        dydt[5..10].copy_from_slice(e.qdd.as_slice());
        dydt[10] = e.spin_acc[0];
        dydt[11] = e.spin_acc[1];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The spin-eliminated solve equals the full 7x7 system solved by nalgebra (Cholesky
    /// without gain, LU with rider B's gain) at random states and right-hand sides
    /// (proptest; both backward stable, condition ~1e3: 1e-10 relative).
    #[test]
    fn spin_reduced_solve_equals_the_7x7_system() {
        use proptest::prelude::*;
        let bike = crate::params::BikeConfig::default().check().unwrap();
        let c = bike.config();
        let mut runner = proptest::test_runner::TestRunner::deterministic();
        runner
            .run(
                &(
                    proptest::array::uniform5(-0.3..0.3f64),
                    proptest::array::uniform5(-2000.0..2000.0f64),
                    proptest::array::uniform2(-300.0..300.0f64),
                    proptest::bool::ANY,
                ),
                |(q, r, rs, with_gain)| {
                    let q = Q::from(q);
                    let r = Q::from(r);
                    let m5 = bike.mass_matrix(&q);
                    let cpl = bike.spin_coupling();
                    let a_r = rider_projection(&bike, &q);
                    let mut k = AccelerationGain::zeros();
                    k[(2, 0)] = -75.0;
                    let gain = with_gain.then_some((&a_r, &k));
                    let (qdd, th) = solve_spin_reduced(
                        &m5,
                        &cpl,
                        [c.rear_wheel_inertia, c.front_wheel_inertia],
                        &r,
                        rs,
                        gain,
                    );
                    let mut m7 = SMatrix::<f64, 7, 7>::zeros();
                    m7.fixed_view_mut::<5, 5>(0, 0).copy_from(&m5);
                    if with_gain {
                        let ark = a_r * k;
                        let mut top = m7.fixed_view_mut::<5, 5>(0, 0);
                        top -= ark;
                    }
                    m7.fixed_view_mut::<5, 2>(0, 5).copy_from(&cpl);
                    m7.fixed_view_mut::<2, 5>(5, 0).copy_from(&cpl.transpose());
                    m7[(5, 5)] = c.rear_wheel_inertia;
                    m7[(6, 6)] = c.front_wheel_inertia;
                    let mut r7 = nalgebra::SVector::<f64, 7>::zeros();
                    r7.fixed_rows_mut::<5>(0).copy_from(&r);
                    r7[5] = rs[0];
                    r7[6] = rs[1];
                    let x = if with_gain {
                        m7.lu().solve(&r7).unwrap()
                    } else {
                        m7.cholesky().unwrap().solve(&r7)
                    };
                    let scale = 1.0 + x.amax();
                    for i in 0..5 {
                        prop_assert!(
                            (qdd[i] - x[i]).abs() < 1e-10 * scale,
                            "{}: {} vs {}",
                            i,
                            qdd[i],
                            x[i]
                        );
                    }
                    prop_assert!((th[0] - x[5]).abs() < 1e-10 * scale);
                    prop_assert!((th[1] - x[6]).abs() < 1e-10 * scale);
                    Ok(())
                },
            )
            .unwrap();
    }

    #[test]
    fn tyre_potential_is_the_integral_of_the_force() {
        let (k, a) = (150_000.0, 1e-3);
        for d in [1e-4, 1e-3, 5e-3, 2e-2] {
            let h = 1e-7;
            let fd = (tyre_potential(k, a, d + h) - tyre_potential(k, a, d - h)) / (2.0 * h);
            let f = k * d * saturation(d, a);
            assert!((fd - f).abs() < 1e-4 * (1.0 + f), "{d}: {fd} vs {f}");
        }
    }

    #[test]
    fn config_rules_reject() {
        let bike = crate::params::BikeConfig::default().check().unwrap();
        let base = ForwardConfig::from_bike(&bike);
        let mut c = base.clone();
        c.front_tyre.stiffness = 0.0;
        assert!(matches!(
            c.check(),
            Err(Error::Parameter {
                name: "tyre.stiffness",
                ..
            })
        ));
        let mut c = base.clone();
        c.rear_tyre.friction = -0.1;
        assert!(matches!(
            c.check(),
            Err(Error::Parameter {
                name: "tyre.friction",
                ..
            })
        ));
        let mut c = base.clone();
        c.brake_smoothing = 0.0;
        assert!(matches!(
            c.check(),
            Err(Error::Parameter {
                name: "brake_smoothing",
                ..
            })
        ));
        assert!(base.clone().check().is_ok());
        let no_spin = crate::params::BikeConfig {
            front_wheel_inertia: 0.0,
            ..crate::params::BikeConfig::default()
        }
        .check()
        .unwrap();
        assert!(matches!(
            ForwardModel::new(&no_spin, &base, Flat, NoRider, Coast),
            Err(Error::Parameter {
                name: "front_wheel_inertia",
                ..
            })
        ));
    }
}
