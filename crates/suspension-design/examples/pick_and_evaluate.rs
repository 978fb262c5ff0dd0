//! Which design do I build? A tiny braking optimisation (population 8, 3 generations,
//! short run-in: seconds in a debug build), its picks (knee, ASF with equal weights,
//! pseudo-weights) with their physical values, and the ASF pick run again in braking (its
//! front's J1, J2 exactly) and in acceleration (what the choice gives elsewhere).
//!
//! ```sh
//! cargo run -p suspension-design --example pick_and_evaluate
//! ```
#![allow(clippy::unwrap_used, clippy::expect_used)] // examples: a panic is a failed check

use bike_planar::scenario::{ManoeuvreConfig, ManoeuvreKind};
use optim_nsga2::{Nsga2, Nsga2Settings};
use suspension_design::DesignSettings;
use suspension_design::evaluate::DesignOutcome;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let quick = |kind| ManoeuvreConfig {
        settle_time: 0.3,
        sample_rate: 200.0,
        ..ManoeuvreConfig::new(kind)
    };
    let study = DesignSettings {
        scenarios: vec![
            quick(ManoeuvreKind::Braking),
            quick(ManoeuvreKind::Acceleration),
        ],
        ..Default::default()
    }
    .check()?;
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
    let braking = study.optimise(0, &nsga2)?;
    let p = &braking.summary.picks;
    println!(
        "braking front: {} designs, ideal {:?}, nadir {:?}",
        braking.front.len(),
        p.ideal,
        p.nadir
    );
    match &p.knee {
        Some(k) => println!(
            "knee: row {}, J1 {:.4}, J2 {:.4}",
            k.front_index, k.j1, k.j2
        ),
        None => println!("knee: none (no high trade-off point on this front)"),
    }
    let asf = &p.asf.design;
    println!(
        "ASF (weights {:?}): row {}, J1 {:.4}, J2 {:.4}",
        p.asf.weights, asf.front_index, asf.j1, asf.j2
    );
    println!(
        "pseudo-weights (target {:?}): row {}, its weights {:.3?}",
        p.pseudo_weights.target,
        p.pseudo_weights.design.front_index,
        p.pseudo_weights.pseudo_weights
    );
    for (name, v) in &asf.physical {
        println!("  {name:3} x {:.3} = {:8.1} {}", v.gain, v.value, v.unit);
    }
    for i in 0..study.scenarios.len() {
        let e = study.evaluate_designs(i, &[("asf".into(), asf.x.to_vec())])?;
        if let DesignOutcome::Feasible(ix) = &e.designs[1].outcome {
            println!(
                "ASF pick in {}: J1 {:.4}, J2 {:.4} (rms4 {:.3} m/s^2, rms8 {:.0} N)",
                e.scenario,
                ix.objectives.j1,
                ix.objectives.j2,
                ix.rms4_chassis_acceleration_m_s2,
                ix.rms8_normal_force_n
            );
            if i == 0 {
                assert_eq!((ix.objectives.j1, ix.objectives.j2), (asf.j1, asf.j2));
            }
        }
    }
    Ok(())
}
