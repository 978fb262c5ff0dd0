//! Optimise my suspension on braking, from Rust with the crates alone: the thesis' braking
//! manoeuvre (10 -> 4 m/s in 2 s on a class-D road, rider B), the reference knees and the
//! bounds of eq. 5.2.14-5.2.15, a tiny NSGA-II budget (population 8, 3 generations) and a
//! short run-in so that it finishes in seconds in a debug build.
//!
//! ```sh
//! cargo run -p suspension-design --example optimise_braking
//! ```
#![allow(clippy::unwrap_used, clippy::expect_used)] // examples: a panic is a failed check

use bike_planar::scenario::{ManoeuvreConfig, ManoeuvreKind};
use optim_nsga2::{Nsga2, Nsga2Settings};
use suspension_design::DesignSettings;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let settings = DesignSettings {
        scenarios: vec![ManoeuvreConfig {
            settle_time: 0.3,
            sample_rate: 200.0,
            ..ManoeuvreConfig::new(ManoeuvreKind::Braking)
        }],
        ..Default::default()
    };
    let study = settings.check()?;
    let nsga2 = Nsga2::new(
        study
            .nsga2_settings(&Nsga2Settings {
                population_size: 8,
                max_generations: Some(3),
                seed: 1,
                ..Default::default()
            })
            .check()?,
    );
    let t = std::time::Instant::now();
    let braking = study.optimise(0, &nsga2)?;
    let s = &braking.summary;
    println!(
        "braking: {} evaluations ({} infeasible) in {:.1} s, {} designs on the front",
        s.evaluations,
        s.infeasible,
        t.elapsed().as_secs_f64(),
        s.front_size
    );
    println!(
        "reference: rms4 of the chassis acceleration {:.3} m/s^2, rms8 of Nf + Nr {:.0} N",
        s.reference.rms4_chassis_acceleration_m_s2, s.reference.rms8_normal_force_n
    );
    println!(
        "best comfort:      J1 = {:.4}, J2 = {:.4}",
        s.best_j1.j1, s.best_j1.j2
    );
    println!(
        "best road holding: J1 = {:.4}, J2 = {:.4}",
        s.best_j2.j1, s.best_j2.j2
    );
    for (v, g) in braking.variables.iter().zip(s.best_j1.x) {
        println!(
            "  {:3} {:34} {:8.0} {:5} x {g:.3}",
            v.name, v.meaning, v.reference_value, v.unit
        );
    }
    Ok(())
}
