//! Search the active rider's strategy for a whoops section with NSGA-II (issue 18,
//! `suspension_design::rider_search`): which
//! tuning of the law - posture target, posture servo, body and throttle pitch gains,
//! preview, envelope, leg extension in the air, which wheel enables the throttle - rides
//! ten 0.3 m whoops on the 450 preset within its engine (38 kW at the rear wheel) at a given
//! fraction of the thesis' speeds? The human limits (limb forces, force box, rates, reach)
//! are the rider's and are not searched.
//!
//! The objectives (the failure measure and the body's end-stop peak, each the worst over
//! the designs; `ROBUST=1`: the reference and the four 0.9/1.1 corners, else the reference
//! alone) are `suspension_design::rider_search`'s; per printed tuning the share of the window
//! with a wheel down and of the contacts on the crest side (reference design).
//!
//! ```sh
//! cargo run --release -p suspension-design --example tune_rider_whoops -- [scale] [pop] [gens]
//! ```
//! Defaults: scale 1.0 (the thesis' 13.4 -> 10.2 -> 12.2 m/s), population 24, 4
//! generations (seconds in a debug build); `BIKE=table` searches on the Table 3.2.2 bike
//! (its reference suspension, 75 kg) instead of the 450. `presets::mx450_whoops_rider` is
//! the best of `ROBUST=1 ... -- 1.0 64 80` on the 450 (5184 evaluations, ~100 s), rounded.
#![allow(clippy::unwrap_used, clippy::expect_used)] // examples: a panic is a failed check

use bike_planar::presets;
use bike_planar::scenario::{
    ManoeuvreConfig, ManoeuvreKind, REFERENCE_DESIGN, RiderChoice, SuspensionSet, WHOOPS_SPEEDS,
};
use optim_nsga2::{Nsga2, Nsga2Settings};
use suspension_design::rider_search::{
    RiderSearch, STRATEGY_KEYS, reference_and_corners, rider_of,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let scale = args.first().copied().unwrap_or(1.0);
    let pop = args.get(1).map_or(24, |&p| p as usize);
    let gens = args.get(2).map_or(4, |&g| g as usize);
    let designs = if std::env::var("ROBUST").is_ok_and(|v| v == "1") {
        reference_and_corners()
    } else {
        vec![REFERENCE_DESIGN]
    };
    // BIKE=table: the Table 3.2.2 bike with its reference suspension and rider A's 75 kg
    let table = std::env::var("BIKE").is_ok_and(|b| b == "table");
    let bike = if table {
        bike_planar::params::BikeConfig::default().check()?
    } else {
        presets::mx450().check()?
    };
    let (suspension, rider_mass) = if table {
        (SuspensionSet::reference(&bike), 75.0)
    } else {
        (SuspensionSet::mx450(), presets::MX450_RIDER_MASS)
    };
    let whoops = ManoeuvreConfig {
        whoops_amplitude: 0.3,
        rider: RiderChoice::Active,
        rider_mass,
        drive_power: Some(presets::MX450_DRIVE_POWER),
        whoops_speeds: Some(WHOOPS_SPEEDS.map(|v| scale * v)),
        ..ManoeuvreConfig::new(ManoeuvreKind::Whoops)
    };
    let problem = RiderSearch::new(bike, suspension, whoops, designs)?;
    let nsga2 = Nsga2::new(
        Nsga2Settings {
            population_size: pop,
            max_generations: Some(gens),
            seed: 1,
            ..Default::default()
        }
        .check()?,
    );
    let t = std::time::Instant::now();
    let result = nsga2.run(&problem)?;
    println!(
        "scale {scale}: {} evaluations in {:.1} s",
        result.evaluations,
        t.elapsed().as_secs_f64()
    );
    let mut pop: Vec<_> = result.population.iter().collect();
    pop.sort_by(|a, b| a.objectives[1].total_cmp(&b.objectives[1]));
    let ridden = pop.iter().filter(|i| i.objectives[0] < 1.0).count();
    println!("{ridden} of {} in the final population ride", pop.len());
    let show = std::env::var("SHOW")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3);
    for ind in pop.iter().filter(|i| i.objectives[0] < 1.0).take(show) {
        let m = problem.measure(&rider_of(&ind.x), &REFERENCE_DESIGN);
        println!(
            "largest |pitch| {:.3} rad, end-stop peak {:.2} kN, contact {:.3}, crest side {:.3}",
            ind.objectives[0], ind.objectives[1], m.contact, m.crest_side
        );
        let keys: Vec<String> = STRATEGY_KEYS
            .iter()
            .zip(&ind.x)
            .map(|(k, v)| format!("{}={v:.4}", k.name.split(' ').next().unwrap_or(k.name)))
            .collect();
        println!("    {}", keys.join(" "));
    }
    Ok(())
}
