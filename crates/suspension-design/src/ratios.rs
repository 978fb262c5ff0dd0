//! The routine rule (thesis 6.2, issue 19 item 6): the optimal damping of the chapter-5
//! fronts as **damping ratios of the single-wheel station** of 5.1.2, compared with the H2
//! optimum's ratios, and a table of ratios an engineer can use, with its error over the
//! fronts.
//!
//! # The station of each end (thesis 5.1.2, App. A.3)
//!
//! Each end is a quarter car ([`models_3dof::quarter_car::QuarterCar`]): the sprung mass
//! above it with the rider rigidly on the chassis (as the thesis' numerical example of
//! 5.1.2), its unsprung mass, the tyre rate $k_t$ and the suspension at the wheel. The
//! masses are the static shares of eq. A.3.1-A.3.2, $m_c = M_c b / w$ and
//! $m_r = M_r b_r / w$ at the front (and $M (w - b)/w$ at the rear), with the chassis'
//! centre of mass $b$ and the rider's weight at the foot-peg, $b_r = b + x_{3p}$ (where
//! rider B puts it, eq. 4.3.11), $w$ the wheelbase. The element rates become wheel rates by
//! the square of the motion ratio:
//!
//! - front (eq. A.3.5-A.3.6): $k_w = K_s / \cos^2\epsilon$, $c_w = C_s / \cos^2\epsilon$
//!   ($\epsilon$ the caster, $K_s, C_s$ along the fork);
//! - rear: the shock moves $ds = r\\,d\alpha_r$ while the axle rises
//!   $dz_w = l_r \cos\alpha_{r0}\\,d\alpha_r$, so $k_w = K_{shock} u^2$, $c_w = C_{shock} u^2$
//!   with $u = r / (l_r\cos\alpha_{r0})$ (the linkage's ratio at full extension).
//!
//! The spring rate is the linear part of the eq. 5.2.1 curve times the design's spring gain.
//! A slope $C$ of the quadri-linear damper then has the damping ratio of eq. 2.2.16,
//!
//! $$ \zeta = \frac{c_w}{2\sqrt{k_w (m_c + m_r)}} , $$
//!
//! four per end (compression low and high speed, rebound low and high speed).
//!
//! # The H2 optimum's ratios
//!
//! For the station's own stiffness, the comfort optimum $c^{opt,com,2}_s$ (eq. 5.1.14) and
//! the road-holding optimum $c^{opt,rh}_s$ (eq. 5.1.16) of [`models_3dof::quarter_car`] in
//! the same ratio, $\zeta^{H2}_{com}$ and $\zeta^{H2}_{rh}$ ([`H2Ratios`]).
//!
//! # The rule and its error
//!
//! Per scenario, the rule is the front's mean ratio of each slope, rounded to 0.01, with the
//! front's mean spring gains rounded to 0.01 ([`RatioRule`]); the *general* rule is the
//! mean of the scenarios' rules (one table for every scenario). A rule gives back a design
//! by $C = 2\zeta\sqrt{k_w m_s} / u^2$ ([`RatioRule::design`]); that design is run through
//! the scenario exactly as the optimiser scores a design ([`RuleCheck`]) and its loss
//! against the front is
//!
//! - the additive epsilon $\varepsilon = \min_{f \in F} \max(J_1 - f_1, J_2 - f_2)$: the
//!   least improvement in both objectives that some front design offers over the rule's
//!   design ($\le 0$: no front design is better in both);
//! - $\Delta J_1$ at equal $J_2$ and $\Delta J_2$ at equal $J_1$, by linear interpolation
//!   along the front (`None` outside the front's range).

use bike_planar::forward::TyreConfig;
use bike_planar::params::Bike;
use bike_planar::scenario::{Design, Outcome, SuspensionSet};
use bike_planar::suspension::QuadriLinearDamper;
use models_3dof::quarter_car::{c_opt_comfort, c_opt_road_holding};
use serde::Serialize;

use crate::analysis::ScenarioAnalysis;
use crate::error::{Error, Result};

/// The slopes of a quadri-linear damper, in the order of the ratios: compression low and
/// high speed, rebound low and high speed.
pub const SLOPE_NAMES: [&str; 4] = [
    "compression_low",
    "compression_high",
    "rebound_low",
    "rebound_high",
];

/// One end's single-wheel station (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Station {
    /// `front` or `rear`.
    pub end: &'static str,
    /// Chassis share $m_c$ \[kg\] (eq. A.3.2).
    pub chassis_mass_kg: f64,
    /// Rider share $m_r$ \[kg\] (eq. A.3.1, rider weight at the foot-peg).
    pub rider_mass_kg: f64,
    /// Unsprung mass $m_w$ \[kg\].
    pub unsprung_mass_kg: f64,
    /// Tyre rate $k_t$ \[N/m\].
    pub tyre_rate_n_m: f64,
    /// The reference spring's linear rate at the wheel $k_w$ \[N/m\] (gain 1).
    pub wheel_rate_n_m: f64,
    /// Element-to-wheel factor $u^2$ of rates (front $1/\cos^2\epsilon$, rear
    /// $(r / (l_r\cos\alpha_{r0}))^2$) \[-\].
    pub wheel_factor: f64,
}

impl Station {
    /// Sprung mass $m_c + m_r$ \[kg\].
    pub fn sprung_mass(&self) -> f64 {
        self.chassis_mass_kg + self.rider_mass_kg
    }

    /// Damping ratio of an element slope `c` \[N s/m\] with spring gain `k_gain` (eq. 2.2.16).
    pub fn ratio(&self, c: f64, k_gain: f64) -> f64 {
        c * self.wheel_factor / (2.0 * (k_gain * self.wheel_rate_n_m * self.sprung_mass()).sqrt())
    }

    /// The element slope \[N s/m\] of damping ratio `zeta` with spring gain `k_gain`.
    pub fn slope(&self, zeta: f64, k_gain: f64) -> f64 {
        zeta * 2.0 * (k_gain * self.wheel_rate_n_m * self.sprung_mass()).sqrt() / self.wheel_factor
    }

    /// The H2 optimum's ratios at the station's reference stiffness.
    pub fn h2(&self) -> H2Ratios {
        let (mc, mw, kt, k) = (
            self.sprung_mass(),
            self.unsprung_mass_kg,
            self.tyre_rate_n_m,
            self.wheel_rate_n_m,
        );
        let crit = 2.0 * (k * mc).sqrt();
        H2Ratios {
            comfort: c_opt_comfort(mc, mw, kt, k) / crit,
            road_holding: c_opt_road_holding(mc, mw, kt, k) / crit,
        }
    }
}

/// The H2-optimal damping ratios of a station (eq. 5.1.14 and 5.1.16 over the critical
/// damping $2\sqrt{k_w m_s}$).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct H2Ratios {
    /// $\zeta^{H2}_{com}$ (eq. 5.1.14).
    pub comfort: f64,
    /// $\zeta^{H2}_{rh}$ (eq. 5.1.16).
    pub road_holding: f64,
}

/// The front and rear stations of `bike` with the reference suspension `sus`, rider mass
/// `rider_mass` \[kg\] at the foot-peg and tyre rate `tyre_rate` \[N/m\] (module docs).
/// Errors: a non-positive mass, rate or motion ratio.
pub fn stations(
    bike: &Bike,
    sus: &SuspensionSet,
    rider_mass: f64,
    tyre_rate: f64,
) -> Result<[Station; 2]> {
    let c = bike.config();
    let w = c.wheelbase;
    let b = c.com_from_rear;
    let b_r = b + c.footpeg[0];
    let rate = |s: &bike_planar::suspension::Spring| s.force(0.01) / 0.01;
    let front_factor = 1.0 / c.caster.cos().powi(2);
    let rear_factor = (sus.linkage_ratio / (c.swingarm_length * c.swingarm_angle0.cos())).powi(2);
    let st = [
        Station {
            end: "front",
            chassis_mass_kg: c.chassis_mass * b / w,
            rider_mass_kg: rider_mass * b_r / w,
            unsprung_mass_kg: c.front_wheel_mass,
            tyre_rate_n_m: tyre_rate,
            wheel_rate_n_m: rate(&sus.front_spring) * front_factor,
            wheel_factor: front_factor,
        },
        Station {
            end: "rear",
            chassis_mass_kg: c.chassis_mass * (w - b) / w,
            rider_mass_kg: rider_mass * (w - b_r) / w,
            // the swingarm's mass (0 in Table 3.2.2) is carried half by the axle
            unsprung_mass_kg: c.rear_wheel_mass + 0.5 * c.swingarm_mass,
            tyre_rate_n_m: tyre_rate,
            wheel_rate_n_m: rate(&sus.rear_spring) * rear_factor,
            wheel_factor: rear_factor,
        },
    ];
    for s in &st {
        for (what, v) in [
            ("sprung mass", s.sprung_mass()),
            ("unsprung mass", s.unsprung_mass_kg),
            ("tyre rate", s.tyre_rate_n_m),
            ("wheel rate", s.wheel_rate_n_m),
            ("motion ratio", s.wheel_factor),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::parameter(
                    "damping_ratios",
                    format!(
                        "the {} station's {what} is {v}: must be finite and > 0",
                        s.end
                    ),
                ));
            }
        }
    }
    Ok(st)
}

/// Damping ratios of the eight slopes of a design: `[front, rear]`, each in the order of
/// [`SLOPE_NAMES`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DampingRatios {
    /// Fork slopes' ratios.
    pub front: [f64; 4],
    /// Shock slopes' ratios.
    pub rear: [f64; 4],
}

fn slopes(d: &QuadriLinearDamper) -> [f64; 4] {
    [
        d.compression_low,
        d.compression_high,
        d.rebound_low,
        d.rebound_high,
    ]
}

/// The damping ratios of design `x` on the reference suspension `reference` (its knees are
/// irrelevant: the ratios are of the slopes).
pub fn damping_ratios(st: &[Station; 2], reference: &SuspensionSet, x: &Design) -> DampingRatios {
    let (cf, cr) = (
        slopes(&reference.front_damper),
        slopes(&reference.rear_damper),
    );
    DampingRatios {
        front: std::array::from_fn(|i| st[0].ratio(x[2 + i] * cf[i], x[0])),
        rear: std::array::from_fn(|i| st[1].ratio(x[6 + i] * cr[i], x[1])),
    }
}

/// A table of damping ratios and spring gains (the rule).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RatioRule {
    /// Spring gains $[k_1, k_2]$ on the reference springs.
    pub spring_gains: [f64; 2],
    /// The ratios of each slope.
    pub ratios: DampingRatios,
}

fn round2(v: f64) -> f64 {
    (v * 100.0).round() / 100.0
}

impl RatioRule {
    /// The design of this rule on the reference suspension `reference` with stations `st`.
    pub fn design(&self, st: &[Station; 2], reference: &SuspensionSet) -> Design {
        let (cf, cr) = (
            slopes(&reference.front_damper),
            slopes(&reference.rear_damper),
        );
        let mut x = [1.0; bike_planar::scenario::N_VARIABLES];
        x[0] = self.spring_gains[0];
        x[1] = self.spring_gains[1];
        for i in 0..4 {
            x[2 + i] = st[0].slope(self.ratios.front[i], x[0]) / cf[i];
            x[6 + i] = st[1].slope(self.ratios.rear[i], x[1]) / cr[i];
        }
        x
    }

    /// The rule rounded to two decimals (ratios and gains).
    pub fn rounded(&self) -> Self {
        Self {
            spring_gains: self.spring_gains.map(round2),
            ratios: DampingRatios {
                front: self.ratios.front.map(round2),
                rear: self.ratios.rear.map(round2),
            },
        }
    }

    /// The element-wise mean of several rules (`None` when there are none).
    pub fn mean(rules: &[&RatioRule]) -> Option<Self> {
        if rules.is_empty() {
            return None;
        }
        let n = rules.len() as f64;
        let avg = |f: &dyn Fn(&RatioRule) -> f64| rules.iter().map(|r| f(r)).sum::<f64>() / n;
        Some(Self {
            spring_gains: std::array::from_fn(|i| avg(&|r| r.spring_gains[i])),
            ratios: DampingRatios {
                front: std::array::from_fn(|i| avg(&|r| r.ratios.front[i])),
                rear: std::array::from_fn(|i| avg(&|r| r.ratios.rear[i])),
            },
        })
    }
}

/// A rule's design run through a scenario and compared with its front.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RuleCheck {
    /// The design's gains.
    pub x: Design,
    /// Its $J_1$ (NaN when infeasible).
    pub j1: f64,
    /// Its $J_2$ (NaN when infeasible).
    pub j2: f64,
    /// Why it is infeasible, if it is.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub infeasible: Option<String>,
    /// Additive epsilon against the front (module docs; NaN when infeasible).
    pub epsilon: f64,
    /// $J_1 - J_1^{front}(J_2)$ at the design's $J_2$ (None outside the front's $J_2$ range).
    pub j1_loss_at_equal_j2: Option<f64>,
    /// $J_2 - J_2^{front}(J_1)$ at the design's $J_1$ (None outside the front's $J_1$ range).
    pub j2_loss_at_equal_j1: Option<f64>,
}

/// Linear interpolation of `y` at `x0` along points sorted by `x` (None outside).
fn interpolate(pts: &[(f64, f64)], x0: f64) -> Option<f64> {
    let lo = pts.first()?;
    let hi = pts.last()?;
    if !(x0 >= lo.0 && x0 <= hi.0) {
        return None;
    }
    for w in pts.windows(2) {
        let ((xa, ya), (xb, yb)) = (w[0], w[1]);
        if x0 >= xa && x0 <= xb {
            return Some(if xb > xa {
                ya + (yb - ya) * (x0 - xa) / (xb - xa)
            } else {
                ya.min(yb)
            });
        }
    }
    Some(lo.1)
}

/// Runs design `x` in the scenario of `a` and compares it with `a`'s front (module docs).
/// Errors: a gain not finite and > 0, a lower layer's error.
pub fn check_design(a: &ScenarioAnalysis, x: Design) -> Result<RuleCheck> {
    let sc = &a.scenario;
    let (j1, j2, infeasible) = match sc.manoeuvre.evaluate(&x, &sc.reference)? {
        Outcome::Feasible(o) => (o.j1, o.j2, None),
        Outcome::Infeasible(i) => (f64::NAN, f64::NAN, Some(i.to_string())),
    };
    let front: Vec<(f64, f64)> = a
        .front
        .iter()
        .filter_map(|i| Some((*i.objectives.first()?, *i.objectives.get(1)?)))
        .collect();
    let epsilon = front
        .iter()
        .map(|&(f1, f2)| (j1 - f1).max(j2 - f2))
        .fold(f64::INFINITY, f64::min);
    let mut by_j2: Vec<(f64, f64)> = front.iter().map(|&(a, b)| (b, a)).collect();
    by_j2.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut by_j1 = front.clone();
    by_j1.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(RuleCheck {
        x,
        j1,
        j2,
        infeasible,
        epsilon: if j1.is_finite() { epsilon } else { f64::NAN },
        j1_loss_at_equal_j2: interpolate(&by_j2, j2).map(|f| j1 - f),
        j2_loss_at_equal_j1: interpolate(&by_j1, j1).map(|f| j2 - f),
    })
}

/// Statistics of the ratios over a front.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RatioSpread {
    /// Mean over the front.
    pub mean: DampingRatios,
    /// Least value over the front.
    pub min: DampingRatios,
    /// Largest value over the front.
    pub max: DampingRatios,
}

/// One scenario's ratios, H2 comparison and rule.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScenarioRatios {
    /// The scenario's name.
    pub scenario: String,
    /// `[front, rear]` stations.
    pub stations: [Station; 2],
    /// `[front, rear]` H2 ratios at the reference stiffness.
    pub h2: [H2Ratios; 2],
    /// The reference design's ratios ($x = 1$).
    pub reference: DampingRatios,
    /// Over the front.
    pub front: RatioSpread,
    /// The best-$J_1$ design's ratios.
    pub best_j1: DampingRatios,
    /// The best-$J_2$ design's ratios.
    pub best_j2: DampingRatios,
    /// The front's mean ratios over the H2 comfort ratio, `[front, rear]` per slope.
    pub mean_over_h2_comfort: DampingRatios,
    /// The front's mean ratios over the H2 road-holding ratio.
    pub mean_over_h2_road_holding: DampingRatios,
    /// This scenario's rule (front means, rounded to 0.01).
    pub rule: RatioRule,
    /// Its design through the scenario.
    pub rule_check: RuleCheck,
    /// The general rule's design through this scenario (filled by [`ratio_study`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub general_rule_check: Option<RuleCheck>,
}

/// The ratios of one scenario's front (module docs). `rider_mass` \[kg\] and the tyre rate
/// come from the scenario's settings and the forward model's default tyre. Errors: an
/// empty front, invalid stations, a lower layer's error.
pub fn scenario_ratios(a: &ScenarioAnalysis, bike: &Bike) -> Result<ScenarioRatios> {
    if a.front.is_empty() {
        return Err(Error::EmptyFront);
    }
    let reference = a.scenario.manoeuvre.suspension();
    let st = stations(
        bike,
        reference,
        a.scenario.config.rider_mass,
        TyreConfig::default().stiffness,
    )?;
    let designs: Vec<Design> = a
        .front
        .iter()
        .filter_map(|i| {
            i.x.get(..bike_planar::scenario::N_VARIABLES)?
                .try_into()
                .ok()
        })
        .collect();
    let ratios: Vec<DampingRatios> = designs
        .iter()
        .map(|x| damping_ratios(&st, reference, x))
        .collect();
    let n = ratios.len() as f64;
    let fold = |f: fn(f64, f64) -> f64, init: f64, mean: bool| {
        let mut acc = DampingRatios {
            front: [init; 4],
            rear: [init; 4],
        };
        for r in &ratios {
            for i in 0..4 {
                acc.front[i] = f(acc.front[i], r.front[i]);
                acc.rear[i] = f(acc.rear[i], r.rear[i]);
            }
        }
        if mean {
            acc.front = acc.front.map(|v| v / n);
            acc.rear = acc.rear.map(|v| v / n);
        }
        acc
    };
    let mean = fold(|a, b| a + b, 0.0, true);
    let spread = RatioSpread {
        mean,
        min: fold(f64::min, f64::INFINITY, false),
        max: fold(f64::max, f64::NEG_INFINITY, false),
    };
    let h2 = [st[0].h2(), st[1].h2()];
    let over = |f: fn(&H2Ratios) -> f64| DampingRatios {
        front: mean.front.map(|v| v / f(&h2[0])),
        rear: mean.rear.map(|v| v / f(&h2[1])),
    };
    let k_mean = |j: usize| designs.iter().map(|x| x[j]).sum::<f64>() / n;
    let rule = RatioRule {
        spring_gains: [k_mean(0), k_mean(1)],
        ratios: mean,
    }
    .rounded();
    let rule_check = check_design(a, rule.design(&st, reference))?;
    Ok(ScenarioRatios {
        scenario: a.scenario.name.clone(),
        stations: st,
        h2,
        reference: damping_ratios(&st, reference, &bike_planar::scenario::REFERENCE_DESIGN),
        best_j1: damping_ratios(&st, reference, &a.summary.best_j1.x),
        best_j2: damping_ratios(&st, reference, &a.summary.best_j2.x),
        front: spread,
        mean_over_h2_comfort: over(|h| h.comfort),
        mean_over_h2_road_holding: over(|h| h.road_holding),
        rule,
        rule_check,
        general_rule_check: None,
    })
}

/// The ratio study over every scenario of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RatioStudy {
    /// Per scenario, in the run's order.
    pub scenarios: Vec<ScenarioRatios>,
    /// One table for every scenario: the mean of the scenarios' rules, rounded to 0.01
    /// (checked in each scenario: [`ScenarioRatios::general_rule_check`]).
    pub general_rule: RatioRule,
}

/// The ratios of every scenario's front and the general rule (module docs). Errors: no
/// scenarios, those of [`scenario_ratios`].
pub fn ratio_study(analyses: &[ScenarioAnalysis], bike: &Bike) -> Result<RatioStudy> {
    let mut scenarios = analyses
        .iter()
        .map(|a| scenario_ratios(a, bike))
        .collect::<Result<Vec<_>>>()?;
    let rules: Vec<&RatioRule> = scenarios.iter().map(|s| &s.rule).collect();
    let general_rule = RatioRule::mean(&rules)
        .ok_or_else(|| Error::parameter("scenarios", "no scenario to derive a rule from"))?
        .rounded();
    for (s, a) in scenarios.iter_mut().zip(analyses) {
        let x = general_rule.design(&s.stations, a.scenario.manoeuvre.suspension());
        s.general_rule_check = Some(check_design(a, x)?);
    }
    Ok(RatioStudy {
        scenarios,
        general_rule,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use bike_planar::params::BikeConfig;
    use bike_planar::scenario::{N_VARIABLES, REFERENCE_DESIGN};

    fn table_3_2_2() -> (Bike, SuspensionSet) {
        let bike = BikeConfig::default().check().unwrap();
        let s = SuspensionSet::reference(&bike);
        (bike, s)
    }

    /// Thesis 2.2.16 and App. A.3: k_s = 15961 N/m, c_s = 966 N s/m on m_c + m_r = 81 kg
    /// give the printed damping ratio 0.42; eq. 5.1.20 and 5.1.22 in the same ratio.
    #[test]
    fn thesis_station_ratio_and_h2_known_answers() {
        let st = Station {
            end: "front",
            chassis_mass_kg: 57.0,
            rider_mass_kg: 24.0,
            unsprung_mass_kg: 12.0,
            tyre_rate_n_m: 150_000.0,
            wheel_rate_n_m: 15_961.0,
            wheel_factor: 1.0,
        };
        assert_eq!((st.ratio(966.0, 1.0) * 100.0).round(), 42.0);
        let h2 = st.h2();
        let crit = 2.0 * (15_961.0f64 * 81.0).sqrt();
        // eq. 5.1.20: 397 N s/m; eq. 5.1.22: 1091 N s/m (the closed form gives it at k_s =
        // 15961 N/m too, models-3dof's test); printed to 1 N s/m
        assert!((h2.comfort * crit - 397.0).abs() < 0.5, "{h2:?}");
        assert!((h2.road_holding * crit - 1091.0).abs() < 0.5, "{h2:?}");
        // slope() inverts ratio()
        let c = st.slope(0.3, 1.1);
        assert!((st.ratio(c, 1.1) - 0.3).abs() < 1e-14);
    }

    /// The Table 3.2.2 stations: eq. A.3.1-A.3.2 masses, A.3.5 fork rate, the rear's
    /// motion ratio; the masses add up to the sprung total.
    #[test]
    fn table_3_2_2_stations() {
        let (bike, sus) = table_3_2_2();
        let st = stations(&bike, &sus, 75.0, 150_000.0).unwrap();
        let c = bike.config();
        assert!((st[0].chassis_mass_kg + st[1].chassis_mass_kg - c.chassis_mass).abs() < 1e-12);
        assert!((st[0].rider_mass_kg + st[1].rider_mass_kg - 75.0).abs() < 1e-12);
        // front: 81 * 0.77 / 1.35 = 46.2 kg, rider 75 * 0.57 / 1.35 = 31.67 kg
        assert!((st[0].chassis_mass_kg - 46.2).abs() < 1e-9);
        assert!((st[0].rider_mass_kg - 75.0 * 0.57 / 1.35).abs() < 1e-9);
        // 9800 N/m / cos^2(0.4)
        assert!((st[0].wheel_rate_n_m - 9800.0 / 0.4f64.cos().powi(2)).abs() < 1e-6);
        // rear: 4836 / r^2 shock rate times (r / (l_r cos a0))^2 = 4836 / (l_r cos a0)^2
        let kr = 4836.0 / (0.59 * 0.25f64.cos()).powi(2);
        assert!((st[1].wheel_rate_n_m - kr).abs() < 1e-6 * kr);
        let r = damping_ratios(&st, &sus, &REFERENCE_DESIGN);
        // fork low-speed compression 1460 N s/m at the wheel over its critical damping
        let zeta = 1460.0
            / 0.4f64.cos().powi(2)
            / (2.0 * (st[0].wheel_rate_n_m * st[0].sprung_mass()).sqrt());
        assert!((r.front[0] - zeta).abs() < 1e-12);
        let bad = stations(&bike, &sus, -200.0, 150_000.0);
        assert!(bad.is_err());
    }

    /// A rule built from a design's own ratios gives that design back (to rounding).
    #[test]
    fn rule_design_round_trips() {
        let (bike, sus) = table_3_2_2();
        let st = stations(&bike, &sus, 75.0, 150_000.0).unwrap();
        let x: Design = [1.05, 0.93, 0.8, 0.9, 1.0, 1.1, 1.2, 0.85, 0.95, 1.15];
        let rule = RatioRule {
            spring_gains: [x[0], x[1]],
            ratios: damping_ratios(&st, &sus, &x),
        };
        let y = rule.design(&st, &sus);
        for i in 0..N_VARIABLES {
            assert!((x[i] - y[i]).abs() < 1e-12, "{i}: {} {}", x[i], y[i]);
        }
        let m = RatioRule::mean(&[&rule, &rule]).unwrap();
        assert_eq!(m.spring_gains, rule.spring_gains);
        assert!(RatioRule::mean(&[]).is_none());
        assert_eq!(rule.rounded().spring_gains, [1.05, 0.93]);
    }

    #[test]
    fn interpolation_along_the_front() {
        let pts = [(0.0, 1.0), (1.0, 3.0), (2.0, 3.0)];
        assert_eq!(interpolate(&pts, 0.5), Some(2.0));
        assert_eq!(interpolate(&pts, 2.0), Some(3.0));
        assert_eq!(interpolate(&pts, -0.1), None);
        assert_eq!(interpolate(&pts, f64::NAN), None);
        assert_eq!(interpolate(&[], 0.0), None);
    }
}
