//! The study's settings (`[experiment.optimise.suspension]` of a config) and their check.

use bike_planar::params::{Bike, BikeConfig};
use bike_planar::scenario::{
    Manoeuvre, ManoeuvreConfig, ManoeuvreKind, N_VARIABLES, SuspensionSet,
};
use optim_nsga2::Nsga2Settings;
use optim_nsga2::decision::{DecisionParams, DecisionSettings};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::knees::{KneeRule, Knees};
use crate::space::{DEFAULT_DAMPER_RANGE, DEFAULT_SPRING_RANGE, bounds};

/// The suspension optimisation as configured (mirrors the TOML table; [`check`](Self::check)
/// gives the [`DesignStudy`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DesignSettings {
    /// The scenarios (default: braking, acceleration, whoops 0.2 m), each one NSGA-II run.
    pub scenarios: Vec<ManoeuvreConfig>,
    /// Knee velocities (default `"reference"`; [`Knees`]).
    pub knees: Knees,
    /// Half-width $h_k$ of the spring-gain bounds (default 0.1: +-10 %, eq. 5.2.14), in
    /// $[0, 1)$.
    pub spring_range: f64,
    /// Half-width $h_c$ of the damping-gain bounds (default 0.2: +-20 %, eq. 5.2.15), in
    /// $[0, 1)$.
    pub damper_range: f64,
    /// Optional constraint: at most this many bottom-outs (entries into the last 2 % of
    /// either stroke) over the manoeuvre.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_bottom_outs: Option<usize>,
    /// Put the reference design $x = 1$ into the initial population (default false, as the
    /// thesis' random start).
    pub seed_reference: bool,
    /// The motorcycle (default: Table 3.2.2).
    pub bike: BikeConfig,
    /// A preset of bike and reference suspension instead of `bike` (issue 18): `"mx450"`,
    /// the 450 cc motocross preset (`bike_planar::presets::mx450`) with
    /// [`SuspensionSet::mx450`] (eq. 5.2.1 springs on its rates, its rising-rate linkage,
    /// the thesis' C_ref dampers). Unset (default): `bike` with
    /// [`SuspensionSet::reference`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub preset: Option<BikePreset>,
    /// How a design is picked from each front ([`crate::picks`]): ASF weights and
    /// reference point over $[J_1, J_2]$, target pseudo-weights (default: equal weights,
    /// reference the front's ideal point).
    pub picks: DecisionSettings,
    /// One more optimisation over all scenarios at once, after the per-scenario runs
    /// ([`crate::combined`], issue 19). Default `None` (none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub combined: Option<crate::combined::CombinedSettings>,
    /// Robust to the road: one more optimisation per scenario on several road seeds, and
    /// the fronts checked on fresh seeds ([`crate::robust`], issue 19). Default `None`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robust: Option<crate::robust::RobustSettings>,
    /// Report each front's damping ratios of the single-wheel station, the H2 optimum's
    /// ratios and the routine rule with its error ([`crate::ratios`], issue 19 item 6) in
    /// the summary (default false; one extra simulation per scenario and rule).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub damping_ratios: bool,
    /// The richer design space (issue 19 item 5; [`crate::space::SpaceSettings`]): friction,
    /// progressive springs, position-dependent damping, inerters; all off by default.
    #[serde(skip_serializing_if = "crate::space::SpaceSettings::is_off")]
    pub space: crate::space::SpaceSettings,
}

impl Default for DesignSettings {
    fn default() -> Self {
        Self {
            scenarios: vec![
                ManoeuvreConfig::new(ManoeuvreKind::Braking),
                ManoeuvreConfig::new(ManoeuvreKind::Acceleration),
                ManoeuvreConfig::new(ManoeuvreKind::Whoops),
            ],
            knees: Knees::default(),
            spring_range: DEFAULT_SPRING_RANGE,
            damper_range: DEFAULT_DAMPER_RANGE,
            max_bottom_outs: None,
            seed_reference: false,
            bike: BikeConfig::default(),
            preset: None,
            picks: DecisionSettings::default(),
            combined: None,
            robust: None,
            damping_ratios: false,
            space: Default::default(),
        }
    }
}

/// The name of a scenario (its output folder): its kind, with the amplitude for whoops.
pub fn scenario_name(c: &ManoeuvreConfig) -> String {
    match c.kind {
        ManoeuvreKind::Whoops => format!("whoops-{}", c.whoops_amplitude),
        k => k.as_str().to_string(),
    }
}

/// A preset of bike and reference suspension (key `preset`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BikePreset {
    /// The 450 cc motocross bike of `bike_planar::presets` with [`SuspensionSet::mx450`].
    Mx450,
}

/// A checked study: what [`DesignStudy::prepare`] and the problem need.
#[derive(Debug, Clone)]
pub struct DesignStudy {
    /// The motorcycle.
    pub bike: Bike,
    /// The reference suspension ($x = 1$) the design gains scale.
    pub suspension: SuspensionSet,
    /// Where the knees come from.
    pub knees: KneeRule,
    /// The bounds of the ten gains (eq. 5.2.14-5.2.15).
    pub bounds: Vec<(f64, f64)>,
    /// The bottom-out constraint, if any.
    pub max_bottom_outs: Option<usize>,
    /// Seed the reference design into the initial population.
    pub seed_reference: bool,
    /// `(name, settings)` of each scenario, in order, names unique.
    pub scenarios: Vec<(String, ManoeuvreConfig)>,
    /// The pick rules on the $[J_1, J_2]$ fronts.
    pub picks: DecisionParams,
    /// The all-scenarios optimisation, if asked for.
    pub combined: Option<crate::combined::CombinedParams>,
    /// The robust study, if asked for (checked).
    pub robust: Option<crate::robust::RobustSettings>,
    /// Report the damping ratios and the routine rule ([`crate::ratios`]).
    pub damping_ratios: bool,
    /// The richer design space ([`crate::richer`]; off: the plain ten gains).
    pub space: crate::space::SpaceOptions,
}

impl DesignSettings {
    /// The memory and work of the study from the settings alone (issue 15): one NSGA-II
    /// run of `nsga2` per scenario ([`Nsga2Settings::cost`] of the ten gains and the extra
    /// variables of `space`, two objectives and the bottom-out constraint), an evaluation
    /// being one run of the scenario ([`ManoeuvreConfig::cost`]), whose memory is held once
    /// per worker thread; then, when asked for,
    ///
    /// - the **combined** run (`combined`): one run of the `combined.nsga2` table (else
    ///   `nsga2`, NSGA-III for per-scenario objectives) with $2S$ or 2 objectives, an
    ///   evaluation being one run of every scenario;
    /// - the **robust** runs (`robust`): per scenario one run of `nsga2` whose evaluation
    ///   is one run on each of the `robust.seeds` roads (the seeds' roads held at once),
    ///   the reference run of each seed and fresh seed, and with `robust.fresh_seeds` both
    ///   fronts (at most a population each) run on every fresh seed.
    ///
    /// So the work is scenarios x seeds x evaluations; a scenario whose road does not
    /// depend on the seed (the whoops, the jump) has no robust run (its single-seed run is
    /// reused, [`DesignStudy::robust_repeats_single_seed`]) and its fronts are checked on
    /// one fresh realisation. Keys are `scenarios[i].<key>`,
    /// `nsga2.<key>`, `combined...` and `robust.<key>` (as in the CLI's tables), the key
    /// that scales an item first.
    pub fn cost(&self, nsga2: &Nsga2Settings) -> core_math::budget::Cost {
        use core_math::budget::{Cost, saturate};
        let threads =
            2.0f64.max(std::thread::available_parallelism().map_or(1, |n| n.get()) as f64);
        let constraints = usize::from(self.max_bottom_outs.is_some());
        // the richer space has its own run (extra variables; no combined or robust runs)
        let space_on = !self.space.is_off();
        let variables = N_VARIABLES + self.space.extra_variables();
        let mut cost = Cost::new();
        let mut all_scenarios_ops = 0.0;
        for (i, sc) in self.scenarios.iter().enumerate() {
            let run = sc.cost();
            let eval_ops = run.work() as f64;
            all_scenarios_ops += eval_ops;
            let mut per_thread = run.prefixed(&format!("scenarios[{i}]"));
            for item in &mut per_thread.items {
                item.bytes = saturate(item.bytes as f64 * threads);
                item.work = 0;
            }
            cost = cost.plus(per_thread).plus(
                nsga2
                    .cost(variables, 2, constraints, eval_ops)
                    .prefixed("nsga2"),
            );
            if let Some(r) = self.robust.as_ref().filter(|_| !space_on) {
                // a road that does not depend on the seed is one realisation
                // (`robust::RobustScenario`), and its robust run is the single-seed run,
                // reused (`DesignStudy::robust_repeats_single_seed`): no optimisation,
                // one front checked on the fresh seeds
                let reused = !crate::robust::road_depends_on_seed(sc.kind);
                let distinct = |n: usize| if reused { n.min(1) } else { n };
                let seeds = if reused { 0.0 } else { r.seeds.len() as f64 };
                let fresh = distinct(r.fresh_seeds.len()) as f64;
                // each seed's reference run; its road (the track item) held for the
                // whole run, its trace (the samples item) per worker thread as above
                let mut roads = sc.cost().prefixed(&format!("scenarios[{i}]"));
                for (k, item) in roads.items.iter_mut().enumerate() {
                    let held = if k == 0 { 0.0 } else { seeds + fresh };
                    item.bytes = saturate(item.bytes as f64 * held);
                    item.work = saturate(item.work as f64 * (seeds + fresh));
                }
                let mut runs = nsga2.clone();
                runs.hypervolume_reference = Some(vec![1.1, 1.1]);
                let mut check = Cost::new();
                if fresh > 0.0 {
                    // the single-seed and the robust front, each at most a population
                    let designs = 2.0 * nsga2.population_size as f64;
                    check = check.item(
                        "nsga2.population_size",
                        0,
                        saturate(designs * fresh * eval_ops),
                    );
                }
                let mut robust = roads.plus(check);
                if !reused {
                    robust = robust.plus(
                        runs.cost(N_VARIABLES, 2, constraints, seeds * eval_ops)
                            .prefixed("nsga2"),
                    );
                }
                cost = cost.plus(led_by(robust, "robust.seeds, robust.fresh_seeds"));
            }
        }
        if space_on && self.scenarios.len() > 1 {
            // every whole front (at most a population) run in every other scenario
            let s = self.scenarios.len() as f64;
            cost = cost.item(
                "space, nsga2.population_size",
                0,
                saturate((s - 1.0) * nsga2.population_size as f64 * all_scenarios_ops),
            );
        }
        if let Some(c) = self.combined.as_ref().filter(|_| !space_on) {
            let s = self.scenarios.len();
            let m = match c.objectives {
                crate::combined::CombinedObjectives::PerScenario => 2 * s,
                crate::combined::CombinedObjectives::Weighted => 2,
            };
            let (mut runs, prefix) = match &c.nsga2 {
                Some(own) => (own.clone(), "combined.nsga2"),
                None => {
                    let mut b = nsga2.clone();
                    if b.algorithm == optim_nsga2::Algorithm::Nsga2
                        && c.objectives == crate::combined::CombinedObjectives::PerScenario
                    {
                        b.algorithm = optim_nsga2::Algorithm::Nsga3;
                    }
                    (b, "nsga2")
                }
            };
            runs.hypervolume_reference =
                (m <= optim_nsga2::MAX_LOG_HYPERVOLUME_OBJECTIVES).then(|| vec![1.1; m]);
            let run = runs
                .cost(N_VARIABLES, m, constraints, all_scenarios_ops)
                .prefixed(prefix);
            cost = cost.plus(if c.nsga2.is_some() {
                run
            } else {
                led_by(run, "combined")
            });
        }
        cost
    }

    /// Checks every value. Errors: [`Error::Parameter`] with the key inside this table
    /// (`scenarios`, `bike`, `spring_range`, `damper_range`, `knees`, `scenarios[i]`,
    /// `picks.asf_weights`, `picks.asf_reference`, `picks.pseudo_weights`).
    pub fn check(&self) -> Result<DesignStudy> {
        if self.scenarios.is_empty() {
            return Err(Error::parameter("scenarios", "give at least one"));
        }
        let (bike, suspension) = match self.preset {
            None => {
                let bike = self.bike.check().map_err(|e| Error::parameter("bike", e))?;
                let s = SuspensionSet::reference(&bike);
                (bike, s)
            }
            Some(BikePreset::Mx450) => (
                bike_planar::presets::mx450()
                    .check()
                    .map_err(|e| Error::parameter("preset", e))?,
                SuspensionSet::mx450(),
            ),
        };
        for (key, h) in [
            ("spring_range", self.spring_range),
            ("damper_range", self.damper_range),
        ] {
            if !(h.is_finite() && (0.0..1.0).contains(&h)) {
                return Err(Error::parameter(key, format!("{h} must be in [0, 1)")));
            }
        }
        let knees = self.knees.check()?;
        let picks = check_picks(&self.picks)?;
        let mut scenarios: Vec<(String, ManoeuvreConfig)> = Vec::new();
        for (i, c) in self.scenarios.iter().enumerate() {
            Manoeuvre::new(&bike, suspension.clone(), c)
                .map_err(|e| Error::parameter(format!("scenarios[{i}]"), e))?;
            let n = scenario_name(c);
            if scenarios.iter().any(|(m, _)| *m == n) {
                return Err(Error::parameter(
                    format!("scenarios[{i}]"),
                    format!("scenario `{n}` given twice"),
                ));
            }
            scenarios.push((n, c.clone()));
        }
        Ok(DesignStudy {
            bike,
            suspension,
            knees,
            bounds: bounds(self.spring_range, self.damper_range),
            max_bottom_outs: self.max_bottom_outs,
            seed_reference: self.seed_reference,
            combined: self
                .combined
                .as_ref()
                .map(|c| c.check(scenarios.len()))
                .transpose()?,
            robust: match &self.robust {
                Some(r) => {
                    r.check()?;
                    Some(r.clone())
                }
                None => None,
            },
            scenarios,
            picks,
            damping_ratios: self.damping_ratios,
            space: self.space.check()?,
        })
    }
}

/// `cost` with `keys` put first in every item's keys (the key that scales it, which the
/// CLI names when a limit is exceeded).
fn led_by(mut cost: core_math::budget::Cost, keys: &str) -> core_math::budget::Cost {
    for item in &mut cost.items {
        item.keys = format!("{keys}, {}", item.keys);
    }
    cost
}

/// The pick rules, for the two objectives $[J_1, J_2]$; the key is `picks.<name>`.
fn check_picks(p: &DecisionSettings) -> Result<DecisionParams> {
    let params = p.check().map_err(|e| match e {
        optim_nsga2::Error::InvalidSetting {
            name,
            value,
            reason,
        } => Error::parameter(format!("picks.{name}"), format!("{value}: {reason}")),
        e => Error::parameter("picks", e),
    })?;
    if params.num_objectives() != 2 {
        return Err(Error::parameter(
            "picks.asf_weights",
            format!(
                "{:?}: needs two weights, for J1 and J2",
                params.asf_weights()
            ),
        ));
    }
    Ok(params)
}

impl DesignStudy {
    /// The problem over all prepared `scenarios` at once ([`crate::combined`]); `None`
    /// when the study has no `combined` table.
    pub fn combined_problem<'a>(
        &self,
        scenarios: &'a [crate::problem::StudyScenario],
    ) -> Option<crate::combined::CombinedProblem<'a>> {
        self.combined
            .clone()
            .map(|params| crate::combined::CombinedProblem {
                scenarios,
                bounds: self.bounds.clone(),
                max_bottom_outs: self.max_bottom_outs,
                params,
            })
    }

    /// The settings of the combined run: the `combined.nsga2` table if given, else `base`
    /// (the scenarios' table) with NSGA-III for per-scenario objectives when `base` leaves
    /// the algorithm at its default; the hypervolume reference 1.1 per objective when at
    /// most [`optim_nsga2::MAX_LOG_HYPERVOLUME_OBJECTIVES`] (none beyond), and the seeded
    /// reference design as for the scenarios. `None` without a `combined` table.
    pub fn combined_nsga2_settings(&self, base: &Nsga2Settings) -> Option<Nsga2Settings> {
        let c = self.combined.as_ref()?;
        let mut s = match c.nsga2() {
            Some(own) => self.nsga2_settings(own),
            None => {
                let mut s = self.nsga2_settings(base);
                if s.algorithm == optim_nsga2::Algorithm::Nsga2 {
                    s.algorithm = c.default_algorithm();
                }
                s
            }
        };
        let m = c.num_objectives(self.scenarios.len());
        s.hypervolume_reference =
            (m <= optim_nsga2::MAX_LOG_HYPERVOLUME_OBJECTIVES).then(|| vec![1.1; m]);
        Some(s)
    }

    /// The NSGA-II settings of every scenario's run: `base` with the hypervolume reference
    /// $[1.1, 1.1]$ (the objectives are 1 at the reference design) and, with
    /// `seed_reference`, the design $x = 1$ among the initial designs.
    pub fn nsga2_settings(&self, base: &Nsga2Settings) -> Nsga2Settings {
        let mut s = base.clone();
        s.hypervolume_reference = Some(vec![1.1, 1.1]);
        if self.seed_reference {
            s.initial_designs.push(vec![1.0; N_VARIABLES]);
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The chapter-5 config on the 450 rides its whoops with the rider the Rust API names
    /// (`bike_planar::presets::mx450_whoops_rider`, tested there) within the 450's power:
    /// the TOML's inline table and the preset are the same rider, key for key (issue 18,
    /// session 13). The scenario sets the rider's mass, peg and bar from the bike.
    #[test]
    fn the_450_config_rides_the_presets_whoops_rider() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../configs/optimise-full-active-450.toml"
        );
        let text = std::fs::read_to_string(path).unwrap();
        let doc: toml::Value = toml::from_str(&text).unwrap();
        let table = doc["experiment"][0]["optimise"]["suspension"].clone();
        let settings: DesignSettings = table.try_into().unwrap();
        let whoops: Vec<_> = settings
            .scenarios
            .iter()
            .filter(|s| s.kind == bike_planar::scenario::ManoeuvreKind::Whoops)
            .collect();
        assert_eq!(whoops.len(), 1);
        let w = whoops[0];
        assert_eq!(w.drive_power, Some(bike_planar::presets::MX450_DRIVE_POWER));
        assert_eq!(w.whoops_speeds, None, "the thesis' speeds");
        let r = w.active_rider.unwrap();
        let p = bike_planar::presets::mx450_whoops_rider();
        assert_eq!(
            rider::active::ActiveRiderConfig { mass: p.mass, ..r },
            p,
            "the config's whoops rider is presets::mx450_whoops_rider"
        );
        for s in &settings.scenarios {
            assert_eq!(
                s.drive_power,
                Some(bike_planar::presets::MX450_DRIVE_POWER),
                "{:?}",
                s.kind
            );
        }
    }

    fn key(s: &DesignSettings) -> String {
        match s.check().unwrap_err() {
            Error::Parameter { key, .. } => key,
            e => panic!("{e}"),
        }
    }

    /// Issue 15 for the issue-19 runs: the combined and the robust runs are counted
    /// (scenarios x seeds x evaluations), and a robust study too large for the default
    /// limits is refused naming `robust.seeds`.
    #[test]
    fn combined_and_robust_runs_are_counted() {
        use core_math::budget::Limits;
        let nsga2 = Nsga2Settings {
            population_size: 20,
            max_generations: Some(9),
            ..Default::default()
        };
        let plain = DesignSettings::default();
        let base = plain.cost(&nsga2).work();
        // per scenario: 200 evaluations of one manoeuvre run each
        let one_run: u64 = plain.scenarios.iter().map(|c| c.cost().work()).sum();
        assert!(base >= 200 * one_run, "{base} vs {one_run}");
        let robust = |seeds: u64, fresh: u64| DesignSettings {
            robust: Some(crate::robust::RobustSettings {
                seeds: (0..seeds).collect(),
                statistic: Default::default(),
                fresh_seeds: (1000..1000 + fresh).collect(),
            }),
            ..Default::default()
        };
        // five seeds: five runs per evaluation on top of the single-seed runs for the
        // seeded roads (braking, acceleration), none for the whoops (the same road on
        // every seed, robust::road_depends_on_seed: its robust run is the single-seed
        // run, reused, DesignStudy::robust_repeats_single_seed)
        let seeded: u64 = plain
            .scenarios
            .iter()
            .filter(|c| crate::robust::road_depends_on_seed(c.kind))
            .map(|c| c.cost().work())
            .sum();
        let whoops = one_run - seeded;
        assert!(seeded > 0 && whoops > 0);
        let per_eval = 5 * seeded;
        let five = robust(5, 0).cost(&nsga2).work();
        assert!(five >= base + 200 * per_eval, "{five} vs {base}");
        assert!(
            five < base + 200 * (per_eval + whoops),
            "the whoops' robust run is not run"
        );
        let fresh = robust(5, 5).cost(&nsga2).work();
        // both fronts (at most 20 designs each) on 5 fresh seeds, the whoops' on its one
        // realisation
        assert!(
            fresh >= five + 2 * 20 * (per_eval + whoops),
            "{fresh} vs {five}"
        );
        assert!(fresh < five + 2 * 20 * (per_eval + whoops) + 10 * one_run);
        let combined = DesignSettings {
            combined: Some(crate::combined::CombinedSettings::default()),
            ..Default::default()
        };
        // one more run of 200 evaluations of all three scenarios
        assert!(combined.cost(&nsga2).work() >= base + 200 * one_run);
        let huge = robust(2_000, 0);
        assert!(huge.check().is_ok(), "valid, only too large");
        let e = huge.cost(&nsga2).check(&Limits::default()).unwrap_err();
        assert!(e.keys.starts_with("robust.seeds"), "{}", e.keys);
        assert!(e.to_string().contains("operations"), "{e}");
        assert!(robust(5, 5).cost(&nsga2).check(&Limits::default()).is_ok());
        // the richer space runs neither (its own run, with its extra variables)
        let space = DesignSettings {
            space: crate::space::SpaceSettings {
                inerter_max_kg: Some([10.0, 10.0]),
                ..Default::default()
            },
            ..robust(2_000, 0)
        };
        assert!(space.cost(&nsga2).check(&Limits::default()).is_ok());
    }

    #[test]
    fn settings_rules() {
        let mut s = DesignSettings::default();
        let study = s.check().unwrap();
        assert_eq!(study.scenarios[2].0, "whoops-0.2");
        assert_eq!(study.bounds[0], (0.9, 1.1));
        s.knees = Knees::Values([0.1, 0.1, 0.1, -0.1]);
        assert_eq!(key(&s), "knees");
        s.knees = Knees::Named("cdf".into());
        s.damper_range = 1.5;
        assert_eq!(key(&s), "damper_range");
        s.damper_range = 0.2;
        s.scenarios
            .push(ManoeuvreConfig::new(ManoeuvreKind::Braking));
        assert_eq!(key(&s), "scenarios[3]");
        assert!(s.check().unwrap_err().to_string().contains("given twice"));
        s.scenarios.clear();
        assert_eq!(key(&s), "scenarios");
        let mut s = DesignSettings::default();
        s.scenarios[0].sample_rate = 0.0;
        assert_eq!(key(&s), "scenarios[0]");
        let seeded = DesignSettings {
            seed_reference: true,
            ..Default::default()
        };
        let n = seeded
            .check()
            .unwrap()
            .nsga2_settings(&Nsga2Settings::default());
        assert_eq!(n.initial_designs, vec![vec![1.0; N_VARIABLES]]);
        assert_eq!(n.hypervolume_reference, Some(vec![1.1, 1.1]));
        let mut s = DesignSettings::default();
        s.picks.asf_weights = vec![1.0, -1.0];
        assert_eq!(key(&s), "picks.asf_weights");
        s.picks.asf_weights = vec![1.0, 1.0, 1.0];
        s.picks.pseudo_weights = vec![1.0, 1.0, 1.0];
        assert_eq!(key(&s), "picks.asf_weights");
        assert!(s.check().unwrap_err().to_string().contains("J1 and J2"));
        s.picks = DecisionSettings {
            asf_reference: Some(vec![0.9]),
            ..Default::default()
        };
        assert_eq!(key(&s), "picks.asf_reference");
    }
}
