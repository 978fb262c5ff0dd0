//! Settings (the unchecked serde mirror of a TOML table) and the checked parameters a run
//! takes.
//!
//! ```
//! use optim_nsga2::Nsga2Settings;
//! // As a CLI would read it from an `[optimiser]` table of a TOML config.
//! let settings: Nsga2Settings = serde_json::from_str(
//!     r#"{ "population_size": 100, "max_evaluations": 25000, "seed": 3 }"#,
//! ).unwrap();
//! let params = settings.check().unwrap();
//! assert_eq!(params.settings().crossover_eta, 20.0); // default
//! assert!(serde_json::from_str::<Nsga2Settings>(r#"{ "popsize": 10 }"#).is_err());
//! ```

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// NSGA-II settings. Every field has a documented default (`#[serde(default)]`), unknown
/// fields are rejected; [`Nsga2Settings::check`] validates them into [`Nsga2Params`].
///
/// The defaults are pymoo's NSGA-II defaults at the budget of its benchmarks, except that a
/// termination criterion must be given (`max_generations` or `max_evaluations`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Nsga2Settings {
    /// Population size $N$, also the number of offspring per generation. At least 4.
    /// Default 100.
    pub population_size: usize,
    /// Seed of every random stream of the run. Default 0.
    pub seed: u64,
    /// Probability that a pair of parents is crossed by SBX, in [0, 1]. Default 0.9.
    pub crossover_probability: f64,
    /// SBX distribution index $\eta_c \ge 0$ (larger: children nearer their parents).
    /// Default 20.
    pub crossover_eta: f64,
    /// Per-variable probability of polynomial mutation, in [0, 1]; `None` means $1/n$ for
    /// $n$ variables. Default `None`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mutation_probability: Option<f64>,
    /// Polynomial-mutation distribution index $\eta_m \ge 0$. Default 20.
    pub mutation_eta: f64,
    /// Probability that a child is mutated at all, in [0, 1]; a mutated child then has
    /// each variable mutated with `mutation_probability`. Default 1 (every child, as Deb's
    /// NSGA-II code). pymoo's `PM(eta=20)` - the mutation of its `NSGA2` and `NSGA3` - has
    /// `prob=0.9` here: 10 % of its children are not mutated, so its mean per-variable
    /// rate is $0.9/n$ (the cause of the DTLZ2 gap of issue 19, `docs/validation/
    /// optimisation.md`). Written out only when not 1.
    #[serde(skip_serializing_if = "is_one")]
    pub mutation_individual_probability: f64,
    /// Stop after this generation (generation 0 is the initial population, so a run costs
    /// at most $N (G + 1)$ evaluations). Default `None`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_generations: Option<usize>,
    /// Stop when another generation would exceed this many evaluations (failed ones
    /// included); at least `population_size`. pymoo's budget of 25,000 with $N = 100$ gives
    /// 250 populations (generations 0-249). Default `None`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_evaluations: Option<usize>,
    /// Stop when the front stalls (see [`StallSettings`]). Default `None`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stall: Option<StallSettings>,
    /// Reference point of the hypervolume reported per generation (and used by a
    /// hypervolume stall criterion), one value per objective. Default `None` (no
    /// hypervolume in the log).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hypervolume_reference: Option<Vec<f64>>,
    /// Replace a child whose design equals a parent's or another child's (exactly, in
    /// `x`) by the child of a new mating before it is evaluated, as pymoo's NSGA-II does by
    /// default (`eliminate_duplicates=True`). Deb's C code keeps duplicates: set `false` to
    /// reproduce it. Duplicates waste evaluations and population slots; eliminating them
    /// improves hypervolume and IGD on the ZDT problems. Default `true`.
    pub eliminate_duplicates: bool,
    /// Evaluate the offspring of a generation in parallel on the current rayon pool (run
    /// inside `ThreadPool::install` to choose the number of threads). The result is the same
    /// bit for bit either way. Default `true`.
    pub parallel: bool,
    /// Designs placed first in the initial population (for example a reference design);
    /// each must have one value per variable, inside the bounds. At most
    /// `population_size`. Default none.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub initial_designs: Vec<Vec<f64>>,
    /// The survival scheme: `"nsga2"` (crowding distance) or `"nsga3"` (reference
    /// directions, Deb & Jain 2014: [`nsga3`](crate::nsga3)). Default `"nsga2"` (not
    /// written when it is the default, so NSGA-II configs and checkpoints read as before).
    #[serde(skip_serializing_if = "Algorithm::is_nsga2")]
    pub algorithm: Algorithm,
    /// NSGA-III's reference directions; only with `algorithm = "nsga3"`. Default `None`:
    /// one Das-Dennis layer with the most partitions that give at most `population_size`
    /// directions ([`ReferenceDirectionSettings::for_population`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_directions: Option<ReferenceDirectionSettings>,
}

/// The survival scheme of a run ([`Nsga2Settings::algorithm`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Algorithm {
    /// NSGA-II (Deb et al. 2002): crowded tournaments, survival by crowding distance.
    #[default]
    Nsga2,
    /// NSGA-III (Deb & Jain 2014): random (feasibility-first) tournaments, survival by
    /// niching around reference directions ([`nsga3`](crate::nsga3)).
    Nsga3,
}

impl Algorithm {
    /// `true` for the default, NSGA-II.
    pub fn is_nsga2(&self) -> bool {
        *self == Algorithm::Nsga2
    }
}

impl std::fmt::Display for Algorithm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Algorithm::Nsga2 => "nsga2",
            Algorithm::Nsga3 => "nsga3",
        })
    }
}

/// NSGA-III's reference directions ([`refdirs`](crate::refdirs)): Das-Dennis points with
/// `partitions` divisions per objective, optionally a second, inside layer (Deb & Jain's
/// two layers for many objectives). A TOML inline table:
/// `reference_directions = { partitions = 12 }` (91 directions for 3 objectives) or
/// `{ partitions = 3, inner_partitions = 2 }` (156 for 8).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceDirectionSettings {
    /// Divisions $p \ge 1$ of each objective axis (the boundary layer):
    /// $\binom{M + p - 1}{p}$ directions for $M$ objectives.
    pub partitions: usize,
    /// Divisions of the inside layer (`None`: one layer). Default `None`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inner_partitions: Option<usize>,
    /// Shrinking $\tau \in (0, 1]$ of the inside layer towards the centroid,
    /// $w' = \tau w + (1 - \tau)/M$. Default 0.5 (Deb & Jain, pymoo).
    #[serde(default = "default_inner_scaling")]
    pub inner_scaling: f64,
}

fn default_inner_scaling() -> f64 {
    0.5
}

impl ReferenceDirectionSettings {
    /// One Das-Dennis layer of `partitions` divisions.
    pub fn das_dennis(partitions: usize) -> Self {
        Self {
            partitions,
            inner_partitions: None,
            inner_scaling: default_inner_scaling(),
        }
    }

    /// The default of a run without `reference_directions`: one layer with the largest
    /// $p \ge 1$ whose $\binom{M + p - 1}{p}$ directions do not exceed `population_size`
    /// (pymoo's `get_partition_closest_to_points`; $p = 1$ when even that exceeds it).
    pub fn for_population(objectives: usize, population_size: usize) -> Self {
        let mut p = 1;
        if objectives > 1 {
            while crate::refdirs::count(objectives, p + 1).is_some_and(|h| h <= population_size) {
                p += 1;
            }
        }
        Self::das_dennis(p)
    }

    /// The directions for `objectives` objectives ([`crate::refdirs::das_dennis`] or
    /// [`crate::refdirs::two_layer`]). Errors name the setting: too many directions, an
    /// inner scaling outside (0, 1].
    pub fn directions(&self, objectives: usize) -> Result<Vec<Vec<f64>>> {
        match self.inner_partitions {
            None => crate::refdirs::das_dennis(objectives, self.partitions),
            Some(inner) => {
                crate::refdirs::two_layer(objectives, self.partitions, inner, self.inner_scaling)
            }
        }
    }
}

impl Default for Nsga2Settings {
    fn default() -> Self {
        Self {
            population_size: 100,
            seed: 0,
            crossover_probability: 0.9,
            crossover_eta: 20.0,
            mutation_probability: None,
            mutation_eta: 20.0,
            mutation_individual_probability: 1.0,
            max_generations: None,
            max_evaluations: None,
            stall: None,
            hypervolume_reference: None,
            eliminate_duplicates: true,
            parallel: true,
            initial_designs: Vec::new(),
            algorithm: Algorithm::Nsga2,
            reference_directions: None,
        }
    }
}

/// The indicator watched by the stall criterion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StallIndicator {
    /// Spread of the feasible first front: Deb's $\Delta$ for two objectives, the
    /// generalised spread for more, both without reference extremes
    /// ([`indicators`](crate::indicators)). As `gamultiobj`.
    #[default]
    Spread,
    /// Hypervolume of the feasible first front at `hypervolume_reference`.
    Hypervolume,
}

/// Stall criterion, after MATLAB `gamultiobj`'s `MaxStallGenerations` /
/// `FunctionTolerance`: the run stops when the mean of the indicator over the last `window`
/// generations differs from its mean over the `window` generations before by less than
/// `tolerance`, relatively: $\lvert \bar I_{\text{recent}} - \bar I_{\text{previous}} \rvert /
/// \bar I_{\text{previous}} < \text{tol}$ (for the spread, also the last value must not
/// exceed the recent mean, as `gamultiobj` asks). Comparing window means rather than
/// generation-to-generation changes (`gamultiobj` takes a weighted geometric mean of those)
/// makes the test insensitive to the generation-to-generation jitter of a converged NSGA-II
/// front (about $10^{-4}$-$10^{-3}$ relative in hypervolume, a few per cent in spread),
/// which would otherwise keep any small tolerance from being met. The criterion needs
/// $2W$ generations and $I > 0$, finite, over all of them: a hypervolume of 0 (no front
/// point inside the reference box yet) or the spread of fewer than two points never counts
/// as a stall.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StallSettings {
    /// Indicator watched. Default spread.
    #[serde(default)]
    pub indicator: StallIndicator,
    /// Number of generations $W \ge 1$ of each of the two windows compared. Default 100
    /// (`gamultiobj`'s `MaxStallGenerations`).
    #[serde(default = "default_window")]
    pub window: usize,
    /// Tolerance on the mean relative change, finite and > 0. Default 1e-4 (`gamultiobj`).
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
}

fn default_window() -> usize {
    100
}
fn default_tolerance() -> f64 {
    1e-4
}

impl Default for StallSettings {
    fn default() -> Self {
        Self {
            indicator: StallIndicator::default(),
            window: default_window(),
            tolerance: default_tolerance(),
        }
    }
}

/// Validated NSGA-II parameters (made by [`Nsga2Settings::check`]). Checks that need the
/// problem (lengths of the initial designs and of the hypervolume reference, designs inside
/// the bounds) happen when a run starts.
#[derive(Debug, Clone, PartialEq)]
pub struct Nsga2Params {
    settings: Nsga2Settings,
}

impl Nsga2Params {
    /// The validated settings.
    pub fn settings(&self) -> &Nsga2Settings {
        &self.settings
    }
}

/// `true` for exactly 1 (serde: a default probability left out of the written settings).
fn is_one(p: &f64) -> bool {
    *p == 1.0
}

fn unit_interval(name: &'static str, p: f64) -> Result<()> {
    if (0.0..=1.0).contains(&p) {
        Ok(())
    } else {
        Err(Error::setting(name, p, "must be in [0, 1]"))
    }
}

fn non_negative(name: &'static str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::setting(name, v, "must be finite and >= 0"))
    }
}

impl Nsga2Settings {
    /// The largest population [`Nsga2Settings::check`] accepts.
    pub const MAX_POPULATION: usize = 10_000_000;

    /// The evaluations a run may take: `max_evaluations`, or $N (G + 1)$ for
    /// `max_generations`, whichever is smaller (saturated; `u64::MAX` without a budget).
    pub fn evaluation_budget(&self) -> u64 {
        let n = self.population_size as u64;
        let by_gen = self
            .max_generations
            .map(|g| n.saturating_mul((g as u64).saturating_add(1)));
        match (self.max_evaluations.map(|e| e as u64), by_gen) {
            (Some(e), Some(g)) => e.min(g),
            (Some(e), None) => e,
            (None, Some(g)) => g,
            (None, None) => u64::MAX,
        }
    }

    /// The memory and work of a run from the settings alone (issue 15), for a problem of
    /// `variables`, `objectives` and `constraints` whose evaluation costs `evaluation_ops`
    /// operations. Memory: four pools of $2N$ individuals of $n + m + c + 8$ values each
    /// (pool, spare and the sorting's copies). Work per evaluation: the problem's plus ~30
    /// operations per variable (SBX and polynomial mutation); per generation the
    /// non-dominated sort and crowding ($O(m N^2)$ comparisons at worst, ENS-SS) and, when
    /// `hypervolume_reference` is set and the objectives are at most
    /// [`crate::MAX_LOG_HYPERVOLUME_OBJECTIVES`], the hypervolume of the front ($O(N \log
    /// N)$ for 2-3 objectives, HSO for 4); NSGA-III adds the association of $2N$
    /// individuals with $H$ directions, $O(N H m)$.
    pub fn cost(
        &self,
        variables: usize,
        objectives: usize,
        constraints: usize,
        evaluation_ops: f64,
    ) -> core_math::budget::Cost {
        use core_math::budget::{Cost, saturate};
        let n = self.population_size as f64;
        let (v, m) = (variables as f64, objectives as f64);
        let per = v + m + constraints as f64 + 8.0;
        let evaluations = self.evaluation_budget() as f64;
        let generations = evaluations / n.max(1.0);
        let mut per_generation = m * n * n;
        if self.hypervolume_reference.is_some()
            && objectives <= crate::MAX_LOG_HYPERVOLUME_OBJECTIVES
        {
            per_generation += if objectives <= 3 {
                20.0 * n * n.max(2.0).log2()
            } else {
                n * n * n
            };
        }
        if self.algorithm == Algorithm::Nsga3 {
            // association of 2N individuals with H directions, ~6 operations per objective
            let h = self
                .reference_directions
                .unwrap_or_else(|| {
                    ReferenceDirectionSettings::for_population(objectives, n as usize)
                })
                .directions(objectives)
                .map_or(n, |d| d.len() as f64);
            per_generation += 12.0 * n * h * m;
        }
        let budget_key = match (self.max_evaluations, self.max_generations) {
            (Some(_), None) => "max_evaluations",
            (None, Some(_)) => "max_generations",
            _ => "max_evaluations, max_generations",
        };
        Cost::new()
            .item(
                "population_size",
                Cost::bytes_of_f64s(8.0 * n, per),
                saturate(generations * per_generation),
            )
            .item(
                format!("population_size, {budget_key}"),
                0,
                saturate(evaluations * (evaluation_ops + 30.0 * v)),
            )
    }

    /// Validates the settings. Each rule names the setting it concerns:
    ///
    /// - `4 <= population_size <= 10^7` ([`Nsga2Settings::MAX_POPULATION`]);
    /// - probabilities in [0, 1], distribution indices finite and >= 0;
    /// - `max_generations` or `max_evaluations` given; `max_evaluations >= population_size`;
    /// - stall: `window >= 1`, `tolerance` finite and > 0, a hypervolume criterion needs
    ///   `hypervolume_reference`;
    /// - `hypervolume_reference` non-empty and finite;
    /// - at most `population_size` initial designs, all values finite.
    pub fn check(&self) -> Result<Nsga2Params> {
        let s = self;
        if s.population_size < 4 {
            return Err(Error::setting(
                "population_size",
                s.population_size,
                "must be >= 4",
            ));
        }
        if s.population_size > Self::MAX_POPULATION {
            return Err(Error::setting(
                "population_size",
                s.population_size,
                "must be <= 10,000,000 (issue 15: larger is no NSGA-II run a machine holds)",
            ));
        }
        unit_interval("crossover_probability", s.crossover_probability)?;
        non_negative("crossover_eta", s.crossover_eta)?;
        if let Some(p) = s.mutation_probability {
            unit_interval("mutation_probability", p)?;
        }
        non_negative("mutation_eta", s.mutation_eta)?;
        unit_interval(
            "mutation_individual_probability",
            s.mutation_individual_probability,
        )?;
        if s.max_generations.is_none() && s.max_evaluations.is_none() {
            return Err(Error::setting(
                "max_generations",
                s.max_generations,
                "give max_generations or max_evaluations (a run needs a budget)",
            ));
        }
        if let Some(e) = s.max_evaluations
            && e < s.population_size
        {
            return Err(Error::setting(
                "max_evaluations",
                e,
                "must be >= population_size (the initial population)",
            ));
        }
        if let Some(st) = &s.stall {
            if st.window == 0 {
                return Err(Error::setting("stall.window", st.window, "must be >= 1"));
            }
            if !(st.tolerance.is_finite() && st.tolerance > 0.0) {
                return Err(Error::setting(
                    "stall.tolerance",
                    st.tolerance,
                    "must be finite and > 0",
                ));
            }
            if st.indicator == StallIndicator::Hypervolume && s.hypervolume_reference.is_none() {
                return Err(Error::setting(
                    "stall.indicator",
                    st.indicator,
                    "a hypervolume stall criterion needs hypervolume_reference",
                ));
            }
        }
        if let Some(r) = &s.hypervolume_reference
            && (r.is_empty() || r.iter().any(|v| !v.is_finite()))
        {
            return Err(Error::setting(
                "hypervolume_reference",
                r,
                "must be non-empty and finite",
            ));
        }
        if s.initial_designs.len() > s.population_size {
            return Err(Error::setting(
                "initial_designs",
                s.initial_designs.len(),
                "at most population_size designs",
            ));
        }
        for (index, d) in s.initial_designs.iter().enumerate() {
            if let Some(j) = d.iter().position(|v| !v.is_finite()) {
                return Err(Error::InvalidInitialDesign {
                    index,
                    reason: format!("value {j} is {}", d[j]),
                });
            }
        }
        if let Some(r) = &s.reference_directions {
            if s.algorithm != Algorithm::Nsga3 {
                return Err(Error::setting(
                    "reference_directions",
                    r,
                    "only NSGA-III uses reference directions: set algorithm = \"nsga3\"",
                ));
            }
            if r.partitions == 0 {
                return Err(Error::setting(
                    "reference_directions.partitions",
                    r.partitions,
                    "must be >= 1",
                ));
            }
            if !(r.inner_scaling > 0.0 && r.inner_scaling <= 1.0) {
                return Err(Error::setting(
                    "reference_directions.inner_scaling",
                    r.inner_scaling,
                    "must be in (0, 1]",
                ));
            }
        }
        Ok(Nsga2Params {
            settings: s.clone(),
        })
    }
}

impl TryFrom<Nsga2Settings> for Nsga2Params {
    type Error = Error;
    fn try_from(settings: Nsga2Settings) -> Result<Self> {
        settings.check()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok() -> Nsga2Settings {
        Nsga2Settings {
            max_evaluations: Some(1000),
            ..Default::default()
        }
    }

    fn fails(s: Nsga2Settings, name: &str) {
        match s.check() {
            Err(e @ Error::InvalidSetting { .. }) | Err(e @ Error::InvalidInitialDesign { .. }) => {
                assert!(e.is_parameter_error());
                assert!(e.to_string().contains(name), "{e} should name {name}");
            }
            other => panic!("expected an error naming {name}, got {other:?}"),
        }
    }

    #[test]
    fn defaults_with_a_budget_are_valid() {
        assert!(ok().check().is_ok());
        let p: Nsga2Params = ok().try_into().unwrap();
        assert_eq!(p.settings().population_size, 100);
    }

    #[test]
    fn population_size_at_least_4() {
        fails(
            Nsga2Settings {
                population_size: 3,
                ..ok()
            },
            "population_size",
        );
    }

    #[test]
    fn crossover_probability_in_unit_interval() {
        fails(
            Nsga2Settings {
                crossover_probability: 1.5,
                ..ok()
            },
            "crossover_probability",
        );
        fails(
            Nsga2Settings {
                crossover_probability: f64::NAN,
                ..ok()
            },
            "crossover_probability",
        );
    }

    #[test]
    fn crossover_eta_non_negative() {
        fails(
            Nsga2Settings {
                crossover_eta: -1.0,
                ..ok()
            },
            "crossover_eta",
        );
    }

    #[test]
    fn mutation_probability_in_unit_interval() {
        fails(
            Nsga2Settings {
                mutation_probability: Some(-0.1),
                ..ok()
            },
            "mutation_probability",
        );
        fails(
            Nsga2Settings {
                mutation_individual_probability: 1.5,
                ..ok()
            },
            "mutation_individual_probability",
        );
        fails(
            Nsga2Settings {
                mutation_individual_probability: f64::NAN,
                ..ok()
            },
            "mutation_individual_probability",
        );
        // the default 1 is left out of the written settings (configs' resolved files keep
        // their bytes); another value is written and read back
        let text = serde_json::to_string(&Nsga2Settings::default()).unwrap();
        assert!(!text.contains("mutation_individual_probability"), "{text}");
        let pymoo = Nsga2Settings {
            mutation_individual_probability: 0.9,
            ..Default::default()
        };
        let back: Nsga2Settings =
            serde_json::from_str(&serde_json::to_string(&pymoo).unwrap()).unwrap();
        assert_eq!(back, pymoo);
    }

    #[test]
    fn mutation_eta_finite() {
        fails(
            Nsga2Settings {
                mutation_eta: f64::INFINITY,
                ..ok()
            },
            "mutation_eta",
        );
    }

    #[test]
    fn a_budget_is_required() {
        fails(Nsga2Settings::default(), "max_generations");
        assert!(
            Nsga2Settings {
                max_generations: Some(0),
                ..Default::default()
            }
            .check()
            .is_ok()
        );
    }

    #[test]
    fn max_evaluations_cover_the_initial_population() {
        fails(
            Nsga2Settings {
                max_evaluations: Some(99),
                ..ok()
            },
            "max_evaluations",
        );
    }

    #[test]
    fn stall_window_and_tolerance() {
        let st = StallSettings::default();
        fails(
            Nsga2Settings {
                stall: Some(StallSettings { window: 0, ..st }),
                ..ok()
            },
            "stall.window",
        );
        fails(
            Nsga2Settings {
                stall: Some(StallSettings {
                    tolerance: 0.0,
                    ..st
                }),
                ..ok()
            },
            "stall.tolerance",
        );
    }

    #[test]
    fn hypervolume_stall_needs_reference() {
        let st = StallSettings {
            indicator: StallIndicator::Hypervolume,
            ..Default::default()
        };
        fails(
            Nsga2Settings {
                stall: Some(st),
                ..ok()
            },
            "stall.indicator",
        );
        let with_ref = Nsga2Settings {
            stall: Some(st),
            hypervolume_reference: Some(vec![1.1, 1.1]),
            ..ok()
        };
        assert!(with_ref.check().is_ok());
    }

    #[test]
    fn hypervolume_reference_finite() {
        fails(
            Nsga2Settings {
                hypervolume_reference: Some(vec![1.0, f64::NAN]),
                ..ok()
            },
            "hypervolume_reference",
        );
        fails(
            Nsga2Settings {
                hypervolume_reference: Some(vec![]),
                ..ok()
            },
            "hypervolume_reference",
        );
    }

    #[test]
    fn initial_designs_count_and_values() {
        fails(
            Nsga2Settings {
                population_size: 4,
                initial_designs: vec![vec![0.0]; 5],
                ..ok()
            },
            "initial_designs",
        );
        fails(
            Nsga2Settings {
                initial_designs: vec![vec![0.0, f64::NAN]],
                ..ok()
            },
            "initial design 0",
        );
    }

    #[test]
    fn serde_defaults_and_unknown_fields() {
        let s: Nsga2Settings =
            serde_json::from_str(r#"{ "max_generations": 10, "stall": { "window": 5 } }"#).unwrap();
        assert_eq!(s.population_size, 100);
        assert_eq!(s.stall.unwrap().tolerance, 1e-4);
        assert_eq!(s.stall.unwrap().indicator, StallIndicator::Spread);
        assert!(serde_json::from_str::<Nsga2Settings>(r#"{ "stall": { "windw": 5 } }"#).is_err());
        assert!(serde_json::from_str::<Nsga2Settings>(r#"{ "seeds": 5 }"#).is_err());
        let back: Nsga2Settings =
            serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
        assert_eq!(back, s);
    }
}
