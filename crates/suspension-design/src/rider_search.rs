//! The active rider's strategy searched for a whoops section (issue 18, session 13).
//!
//! A suspension optimisation on whoops is only as good as the rider who rides them: with
//! the drive limited to what the engine delivers (`drive_power`), hand-tuned variants of the
//! active rider (`rider::active`) flip on the thesis' 0.3 m whoops at the thesis' speeds
//! (13.4 -> 10.2 -> 12.2 m/s, 5.2.1.2). [`RiderSearch`] is the NSGA-II problem that tunes the
//! law's **strategy** for one whoops scenario - the body's nominal position, the posture
//! servo, the body's and the throttle's pitch gains, the preview, the envelope, the leg
//! extension in the air and which wheel enables the throttle ([`STRATEGY_KEYS`]) - while the
//! **human limits** of the base law (limb forces, the fore-aft force box, the vertical force
//! range, the force rate, the reach) stay as they are: they are the rider's, not a tuning.
//!
//! Objectives (minimised), each the worst over the searched suspension designs (the
//! reference $x = 1$ and any others, e.g. the corners of the design space):
//!
//! 1. the failure measure $f = 1 + (t_1 - t)/(t_1 - t_0)$ for a ride stopped at $t$ (a flip,
//!    a stroke excursion, the integrator) in the window $[t_0, t_1]$, else the largest
//!    $|\mu|$ over the window (below the scenario's flip limit, 1 rad by default): any
//!    ridden tuning ranks before any failed one, and a failure later in the window before
//!    an earlier one;
//! 2. the peak force of the body's end stops \[kN\] (passive: the body meeting the bike at
//!    the limit of its reach, which the law does not bound; 100 for a failed ride).
//!
//! `bike_planar::presets::mx450_whoops_rider` is the rounded best of this search on the 450
//! (the example `tune_rider_whoops`; docs/models/rider-controller.md, "The 450 within its
//! power").
//!
//! ```
//! use bike_planar::presets;
//! use bike_planar::scenario::{ManoeuvreConfig, ManoeuvreKind, REFERENCE_DESIGN, RiderChoice, SuspensionSet};
//! use suspension_design::rider_search::RiderSearch;
//! let bike = presets::mx450().check().unwrap();
//! let whoops = ManoeuvreConfig {
//!     whoops_amplitude: 0.3,
//!     rider: RiderChoice::Active,
//!     rider_mass: presets::MX450_RIDER_MASS,
//!     drive_power: Some(presets::MX450_DRIVE_POWER),
//!     ..ManoeuvreConfig::new(ManoeuvreKind::Whoops)
//! };
//! let search = RiderSearch::new(bike, SuspensionSet::mx450(), whoops, vec![REFERENCE_DESIGN]).unwrap();
//! let m = search.measure(&presets::mx450_whoops_rider(), &REFERENCE_DESIGN);
//! assert!(m.failure < 1.0, "the preset rides");
//! ```

use bike_planar::params::Bike;
use bike_planar::scenario::{
    Infeasibility, Manoeuvre, ManoeuvreConfig, ManoeuvreKind, Ride, RiderChoice, SuspensionSet,
};
use optim_nsga2::{EvaluationError, Problem};
use rider::active::{ActiveRiderConfig, RiderTuning};

use crate::error::{Error, Result};

/// One searched key of the active rider: its name (with unit) and bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrategyKey {
    /// The key and its unit, as printed.
    pub name: &'static str,
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
}

const fn key(name: &'static str, lower: f64, upper: f64) -> StrategyKey {
    StrategyKey { name, lower, upper }
}

/// The searched keys, in the order of the design vector of [`RiderSearch`]. The centre of
/// mass is searched as offsets from the base rider's default nominal one, 0.9 m above its
/// default peg: $(-0.20, -0.76)$, Table 3.2.2's posture ($x$ forward, $z$ down).
pub const STRATEGY_KEYS: [StrategyKey; 12] = [
    key("com_dx [m] (+ forward)", -0.15, 0.10),
    key("com_dz [m] (+ down)", -0.10, 0.10),
    key("posture_frequency [Hz]", 0.5, 3.0),
    key("posture_damping", 0.3, 2.0),
    key("pitch_stiffness [N m/rad]", 0.0, 12000.0),
    key("pitch_damping [N m s/rad]", 0.0, 3000.0),
    key("throttle_stiffness [N m/rad]", 0.0, 15000.0),
    key("throttle_damping [N m s/rad]", 0.0, 3000.0),
    key("preview_time [s]", 0.0, 0.4),
    key("envelope_length [m]", 0.5, 4.0),
    key("flight_extension", 0.0, 1.0),
    key("throttle_on_rear_contact (> 0.5)", 0.0, 1.0),
];

/// The rider of the searched keys `x` (length 12, [`STRATEGY_KEYS`]'s order): the base
/// tuning with those keys set; the human limits are the base's.
pub fn rider_of(x: &[f64]) -> ActiveRiderConfig {
    let base = RiderTuning::Base.config();
    let v = |i: usize| x.get(i).copied().unwrap_or(f64::NAN);
    ActiveRiderConfig {
        com: Some([base.peg[0] + v(0), base.peg[1] - 0.9 + v(1)]),
        posture_frequency: v(2),
        posture_damping: v(3),
        pitch_stiffness: v(4),
        pitch_damping: v(5),
        throttle_stiffness: v(6),
        throttle_damping: v(7),
        preview_time: v(8),
        envelope_length: v(9),
        flight_extension: v(10),
        throttle_on_rear_contact: v(11) > 0.5,
        ..base
    }
}

/// What one ride of a tuning gives (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RideMeasures {
    /// The failure measure: the largest |pitch| \[rad\] of a completed ride, else 1 + the
    /// unridden share of the window.
    pub failure: f64,
    /// Peak force of the body's end stops \[kN\]; 100 for a failed ride.
    pub end_stop_kn: f64,
    /// Share of the window with a wheel on the ground; 0 for a failed ride.
    pub contact: f64,
    /// Share of the contacts on the crest side of a bump; 0 for a failed ride.
    pub crest_side: f64,
}

impl RideMeasures {
    const FAILED: RideMeasures = RideMeasures {
        failure: 2.0,
        end_stop_kn: 100.0,
        contact: 0.0,
        crest_side: 0.0,
    };
}

/// The NSGA-II problem of the module docs: a whoops scenario with the active rider, the
/// bike and its reference suspension, and the designs each tuning must ride.
#[derive(Debug, Clone)]
pub struct RiderSearch {
    bike: Bike,
    suspension: SuspensionSet,
    scenario: ManoeuvreConfig,
    designs: Vec<[f64; 10]>,
}

impl RiderSearch {
    /// The search on `scenario` (a whoops manoeuvre with `rider = Active`; its
    /// `active_rider` is replaced by each tuning) over `designs` (at least one).
    pub fn new(
        bike: Bike,
        suspension: SuspensionSet,
        scenario: ManoeuvreConfig,
        designs: Vec<[f64; 10]>,
    ) -> Result<Self> {
        let bad = |key: &str, message: &str| Error::Parameter {
            key: key.into(),
            message: message.into(),
        };
        if scenario.kind != ManoeuvreKind::Whoops || scenario.rider != RiderChoice::Active {
            return Err(bad(
                "scenario",
                "the rider search needs a whoops scenario with rider = \"active\"",
            ));
        }
        if designs.is_empty() {
            return Err(bad("designs", "at least one design to ride"));
        }
        // the scenario itself must be valid (checked with the base rider)
        Manoeuvre::new(&bike, suspension.clone(), &scenario)?;
        Ok(Self {
            bike,
            suspension,
            scenario,
            designs,
        })
    }

    /// The designs each tuning must ride.
    pub fn designs(&self) -> &[[f64; 10]] {
        &self.designs
    }

    /// One ride of `rider` on `design` (module docs). Never panics: an invalid tuning or
    /// a failed simulation is a failed ride.
    pub fn measure(&self, rider: &ActiveRiderConfig, design: &[f64; 10]) -> RideMeasures {
        let cfg = ManoeuvreConfig {
            active_rider: Some(*rider),
            ..self.scenario.clone()
        };
        let Ok(sc) = Manoeuvre::new(&self.bike, self.suspension.clone(), &cfg) else {
            return RideMeasures::FAILED;
        };
        let (t0, t1) = sc.window();
        match sc.ride(design) {
            Ok(Ride::Completed { trace, ride }) => {
                let s = sc.summarise(&trace, &ride);
                RideMeasures {
                    failure: s.pitch_range[0].abs().max(s.pitch_range[1].abs()),
                    end_stop_kn: s.end_stop[0] / 1000.0,
                    contact: s.contact_fraction[2],
                    crest_side: s.crest_fraction.map_or(0.0, |c| c[2]),
                }
            }
            Ok(Ride::Infeasible { why, .. }) => {
                let t = match why {
                    Infeasibility::Flip { t }
                    | Infeasibility::Stroke { t, .. }
                    | Infeasibility::Integration { t, .. } => t,
                };
                RideMeasures {
                    failure: 1.0 + ((t1 - t) / (t1 - t0)).clamp(0.0, 1.0),
                    ..RideMeasures::FAILED
                }
            }
            Err(_) => RideMeasures::FAILED,
        }
    }
}

impl Problem for RiderSearch {
    type Side = ();

    fn bounds(&self) -> Vec<(f64, f64)> {
        STRATEGY_KEYS.iter().map(|k| (k.lower, k.upper)).collect()
    }

    fn num_objectives(&self) -> usize {
        2
    }

    fn evaluate(
        &self,
        x: &[f64],
        objectives: &mut [f64],
        _constraints: &mut [f64],
    ) -> std::result::Result<(), EvaluationError> {
        let rider = rider_of(x);
        let (mut failure, mut stop) = (0.0f64, 0.0f64);
        for d in &self.designs {
            let m = self.measure(&rider, d);
            failure = failure.max(m.failure);
            stop = stop.max(m.end_stop_kn);
            if m.failure >= 1.0 {
                break; // one failed design is enough to rank the tuning
            }
        }
        objectives[0] = failure;
        objectives[1] = stop;
        Ok(())
    }
}

/// The reference design and the four corners the session-13 search rode: every spring and
/// damper gain at 0.9 or 1.1, front and rear together or crossed.
pub fn reference_and_corners() -> Vec<[f64; 10]> {
    let mut v = vec![bike_planar::scenario::REFERENCE_DESIGN];
    for (f, r) in [(0.9, 0.9), (1.1, 1.1), (0.9, 1.1), (1.1, 0.9)] {
        // [k1, k2, c1..c4 (front), c5..c8 (rear)]
        v.push([f, r, f, f, f, f, r, r, r, r]);
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use bike_planar::presets;

    fn whoops_450() -> RiderSearch {
        let bike = presets::mx450().check().unwrap();
        let whoops = ManoeuvreConfig {
            whoops_amplitude: 0.3,
            rider: RiderChoice::Active,
            rider_mass: presets::MX450_RIDER_MASS,
            drive_power: Some(presets::MX450_DRIVE_POWER),
            ..ManoeuvreConfig::new(ManoeuvreKind::Whoops)
        };
        RiderSearch::new(
            bike,
            SuspensionSet::mx450(),
            whoops,
            reference_and_corners(),
        )
        .unwrap()
    }

    /// The preset is a point of the search space (its keys inside the bounds, `rider_of`
    /// of its coordinates gives it back) and scores as a ride on all five designs; the
    /// base rider fails (a flip within the window): the ranking separates them.
    #[test]
    fn the_preset_rides_and_the_base_fails() {
        let s = whoops_450();
        let p = presets::mx450_whoops_rider();
        let base = RiderTuning::Base.config();
        let com = p.com.unwrap();
        let x = [
            com[0] - base.peg[0],
            com[1] - (base.peg[1] - 0.9),
            p.posture_frequency,
            p.posture_damping,
            p.pitch_stiffness,
            p.pitch_damping,
            p.throttle_stiffness,
            p.throttle_damping,
            p.preview_time,
            p.envelope_length,
            p.flight_extension,
            0.0,
        ];
        for (k, v) in STRATEGY_KEYS.iter().zip(x) {
            assert!(k.lower <= v && v <= k.upper, "{}: {v}", k.name);
        }
        let r = rider_of(&x);
        assert!(
            r.com
                .unwrap()
                .iter()
                .zip(com)
                .all(|(a, b)| (a - b).abs() < 1e-12)
        );
        assert_eq!(
            ActiveRiderConfig {
                com: p.com,
                mass: p.mass,
                ..r
            },
            p
        );
        let mut f = [f64::NAN; 2];
        s.evaluate(&x, &mut f, &mut []).unwrap();
        assert!(f[0] < 1.0 && f[1] < 100.0, "{f:?}");
        // the base tuning flips on the reference design: a failure inside the window
        let m = s.measure(&base, &bike_planar::scenario::REFERENCE_DESIGN);
        assert!(
            m.failure > 1.0 && m.failure <= 2.0 && m.end_stop_kn == 100.0,
            "{m:?}"
        );
    }

    /// Settings that cannot be searched are refused with the key.
    #[test]
    fn a_scenario_without_whoops_or_active_rider_is_refused() {
        let bike = presets::mx450().check().unwrap();
        let braking = ManoeuvreConfig {
            rider: RiderChoice::Active,
            ..ManoeuvreConfig::new(ManoeuvreKind::Braking)
        };
        let e = RiderSearch::new(
            bike.clone(),
            SuspensionSet::mx450(),
            braking,
            vec![[1.0; 10]],
        );
        assert!(e.unwrap_err().to_string().starts_with("scenario:"));
        let whoops = ManoeuvreConfig {
            rider: RiderChoice::Active,
            ..ManoeuvreConfig::new(ManoeuvreKind::Whoops)
        };
        let e = RiderSearch::new(bike, SuspensionSet::mx450(), whoops, vec![]);
        assert!(e.unwrap_err().to_string().starts_with("designs:"));
    }
}
