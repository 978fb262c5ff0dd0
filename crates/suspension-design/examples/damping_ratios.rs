//! The routine rule (thesis 6.2, issue 19 item 6): a tiny braking optimisation (population
//! 8, 3 generations, short run-in: seconds in a debug build), its front's damping as damping
//! ratios of the single-wheel station (5.1.2) beside the H2 optimum's, and the rule (the
//! front's mean ratios) run through the scenario with its loss against the front.
//!
//! ```sh
//! cargo run -p suspension-design --example damping_ratios
//! ```
#![allow(clippy::unwrap_used, clippy::expect_used)] // examples: a panic is a failed check

use bike_planar::scenario::{ManoeuvreConfig, ManoeuvreKind};
use optim_nsga2::{Nsga2, Nsga2Settings};
use suspension_design::DesignSettings;
use suspension_design::ratios::{SLOPE_NAMES, ratio_study};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let study = DesignSettings {
        scenarios: vec![ManoeuvreConfig {
            settle_time: 0.3,
            sample_rate: 200.0,
            ..ManoeuvreConfig::new(ManoeuvreKind::Braking)
        }],
        damping_ratios: true,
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
    let r = ratio_study(std::slice::from_ref(&braking), &study.bike)?;
    let s = &r.scenarios[0];
    for (k, st) in s.stations.iter().enumerate() {
        println!(
            "{} station: sprung {:.1} kg, unsprung {:.1} kg, wheel rate {:.0} N/m; H2 ratios: comfort {:.3}, road holding {:.3}",
            st.end,
            st.sprung_mass(),
            st.unsprung_mass_kg,
            st.wheel_rate_n_m,
            s.h2[k].comfort,
            s.h2[k].road_holding
        );
    }
    println!("slope               reference  front mean  (min-max)        rule");
    for (end, refr, mean, lo, hi, rule) in [
        (
            "fork",
            s.reference.front,
            s.front.mean.front,
            s.front.min.front,
            s.front.max.front,
            s.rule.ratios.front,
        ),
        (
            "shock",
            s.reference.rear,
            s.front.mean.rear,
            s.front.min.rear,
            s.front.max.rear,
            s.rule.ratios.rear,
        ),
    ] {
        for i in 0..4 {
            println!(
                "{end:5} {:16} {:6.3}     {:6.3}    ({:.3}-{:.3})   {:.2}",
                SLOPE_NAMES[i], refr[i], mean[i], lo[i], hi[i], rule[i]
            );
        }
    }
    let c = &s.rule_check;
    println!(
        "rule (spring gains {:?}) in braking: J1 {:.4}, J2 {:.4}, epsilon against the front {:+.4}",
        s.rule.spring_gains, c.j1, c.j2, c.epsilon
    );
    assert!(
        c.j1.is_finite() && c.j2.is_finite(),
        "the rule's design runs"
    );
    Ok(())
}
