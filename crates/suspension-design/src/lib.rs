//! # suspension-design: the suspension optimisation of thesis chapter 5 (5.2-5.3)
//!
//! The design $x = [k_1, k_2, c_1, \dots, c_8]$ scales the reference suspension of
//! [`bike_planar::scenario`]: the two spring curves and the eight slopes of the two
//! quadri-linear dampers, within $[1 - h_k, 1 + h_k]$ and $[1 - h_c, 1 + h_c]$
//! (eq. 5.2.14-5.2.15, [`space`]). Each scenario (a [`bike_planar::scenario::Manoeuvre`]:
//! braking, acceleration, whoops) is one NSGA-II run ([`optim_nsga2`]) minimising
//!
//! $$J_1 = \frac{\mathrm{rms4}(\ddot z_s)}{\mathrm{rms4}(\ddot z_s)_{ref}}, \qquad
//!   J_2 = \frac{\mathrm{rms8}(N_f + N_r)}{\mathrm{rms8}(N_f + N_r)_{ref}}$$
//!
//! (eq. 5.2.8-5.2.9, comfort and road holding against the reference design $x = 1$ in the
//! same scenario), optionally subject to a bottom-out limit ([`problem`]). The damper knees
//! are the thesis presets or the CDF rule of 5.2.2 ([`knees`]). After the runs, the front
//! statistics, importance and the transfer of each scenario's best designs to the others
//! ([`analysis`], thesis 5.3).
//!
//! The crate touches no file: the CLI maps its TOML to [`DesignSettings`], drives the runs
//! (with checkpoints through [`optim_nsga2::CheckpointSink`]) and writes the tables.
//!
//! ```no_run
//! use optim_nsga2::{Nsga2, Nsga2Settings};
//! use suspension_design::DesignSettings;
//! let study = DesignSettings::default().check()?;
//! let nsga2 = Nsga2::new(
//!     study.nsga2_settings(&Nsga2Settings { population_size: 8, max_generations: Some(2), ..Default::default() }).check()?,
//! );
//! let braking = study.optimise(0, &nsga2)?;
//! println!("best J1 {} with x = {:?}", braking.summary.best_j1.j1, braking.summary.best_j1.x);
//! # Ok::<(), suspension_design::Error>(())
//! ```

#![warn(missing_docs)]

pub mod analysis;
pub mod combined;
pub mod error;
pub mod evaluate;
pub mod knees;
pub mod picks;
pub mod problem;
pub mod ratios;
pub mod richer;
pub mod rider_search;
pub mod robust;
pub mod settings;
pub mod space;

pub use analysis::{CrossScenario, ScenarioAnalysis, analyse_scenario, cross_scenario};
pub use error::{Error, Result};
pub use knees::{KneeRule, Knees};
pub use problem::{StudyScenario, SuspensionProblem};
pub use settings::{DesignSettings, DesignStudy, scenario_name};

impl DesignStudy {
    /// Prepares scenario `index`, runs NSGA-II on it (no observer, no checkpoints) and
    /// analyses the front. The CLI does the same with checkpoints and a progress bar.
    pub fn optimise(&self, index: usize, nsga2: &optim_nsga2::Nsga2) -> Result<ScenarioAnalysis> {
        let scenario = self.prepare(index)?;
        let result = nsga2.run(&self.problem(&scenario))?;
        analyse_scenario(scenario, &result)
    }
}
