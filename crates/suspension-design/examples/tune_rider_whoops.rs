//! Search the active rider's strategy for a whoops section with NSGA-II (issue 18): which
//! tuning of the law - posture target, posture servo, body and throttle pitch gains,
//! preview, envelope, leg extension in the air, which wheel enables the throttle - rides
//! ten 0.3 m whoops on the 450 preset within its engine (38 kW at the rear wheel) at a given
//! fraction of the thesis' speeds? The human limits (limb forces, force box, rates, reach)
//! are the rider's and are not searched.
//!
//! Objectives (minimised), each the worst over the reference design and, with `ROBUST=1`, the
//! four designs with every spring and damper gain at 0.9 / 1.1 and front/rear crossed: (1)
//! the ride's failure measure - 1 + the unridden fraction of the window for a flip or a
//! stroke excursion, else the largest |pitch| over the window (< 1 rad, the flip limit);
//! (2) the peak force of the body's end stops \[kN\] (passive, not bounded by the law: the
//! body meeting the bike at the limit of its reach; a failed ride counts 100 kN). The share
//! of the window with a wheel on the ground (reference design) is printed.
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
    Infeasibility, Manoeuvre, ManoeuvreConfig, ManoeuvreKind, REFERENCE_DESIGN, Ride, RiderChoice,
    SuspensionSet, WHOOPS_SPEEDS,
};
use optim_nsga2::{EvaluationError, Nsga2, Nsga2Settings, Problem};
use rider::active::{ActiveRiderConfig, RiderTuning};

/// The searched keys: (name, lower, upper).
const VARS: [(&str, f64, f64); 12] = [
    ("com_dx [m] (+ forward)", -0.15, 0.10),
    ("com_dz [m] (+ down)", -0.10, 0.10),
    ("posture_frequency [Hz]", 0.5, 3.0),
    ("posture_damping", 0.3, 2.0),
    ("pitch_stiffness [N m/rad]", 0.0, 12000.0),
    ("pitch_damping [N m s/rad]", 0.0, 3000.0),
    ("throttle_stiffness [N m/rad]", 0.0, 15000.0),
    ("throttle_damping [N m s/rad]", 0.0, 3000.0),
    ("preview_time [s]", 0.0, 0.4),
    ("envelope_length [m]", 0.5, 4.0),
    ("flight_extension", 0.0, 1.0),
    ("throttle_on_rear_contact (> 0.5)", 0.0, 1.0),
];

/// The rider of the searched keys `x`. The centre of mass is searched as offsets from the
/// base rider's default nominal one, 0.9 m above its default peg: (-0.20, -0.76), Table
/// 3.2.2's posture (on the 450, whose peg is at (-0.18, 0.19), the base stands at
/// (-0.18, -0.71)).
fn rider_of(x: &[f64]) -> ActiveRiderConfig {
    let base = RiderTuning::Base.config();
    let com = [base.peg[0] + x[0], base.peg[1] - 0.9 + x[1]];
    ActiveRiderConfig {
        com: Some(com),
        posture_frequency: x[2],
        posture_damping: x[3],
        pitch_stiffness: x[4],
        pitch_damping: x[5],
        throttle_stiffness: x[6],
        throttle_damping: x[7],
        preview_time: x[8],
        envelope_length: x[9],
        flight_extension: x[10],
        throttle_on_rear_contact: x[11] > 0.5,
        ..base
    }
}

struct Search {
    bike: bike_planar::params::Bike,
    suspension: SuspensionSet,
    rider_mass: f64,
    scale: f64,
    designs: Vec<[f64; 10]>,
}

impl Search {
    /// (failure measure, end-stop peak [kN], contact share of the window)
    fn ride(&self, x: &[f64], design: &[f64; 10]) -> (f64, f64, f64) {
        let cfg = ManoeuvreConfig {
            whoops_amplitude: 0.3,
            rider: RiderChoice::Active,
            rider_mass: self.rider_mass,
            active_rider: Some(rider_of(x)),
            drive_power: Some(presets::MX450_DRIVE_POWER),
            whoops_speeds: Some(WHOOPS_SPEEDS.map(|v| self.scale * v)),
            ..ManoeuvreConfig::new(ManoeuvreKind::Whoops)
        };
        let Ok(sc) = Manoeuvre::new(&self.bike, self.suspension.clone(), &cfg) else {
            return (2.0, 100.0, 0.0);
        };
        let (t0, t1) = sc.window();
        let unridden = |t: f64| 1.0 + ((t1 - t) / (t1 - t0)).clamp(0.0, 1.0);
        match sc.ride(design) {
            Ok(Ride::Completed { trace, ride }) => {
                let s = sc.summarise(&trace, &ride);
                let pitch = s.pitch_range[0].abs().max(s.pitch_range[1].abs());
                (pitch, s.end_stop[0] / 1000.0, s.contact_fraction[2])
            }
            Ok(Ride::Infeasible { why, .. }) => match why {
                Infeasibility::Flip { t }
                | Infeasibility::Stroke { t, .. }
                | Infeasibility::Integration { t, .. } => (unridden(t), 100.0, 0.0),
            },
            Err(_) => (2.0, 100.0, 0.0),
        }
    }
}

impl Problem for Search {
    type Side = ();
    fn bounds(&self) -> Vec<(f64, f64)> {
        VARS.iter().map(|&(_, lo, hi)| (lo, hi)).collect()
    }
    fn num_objectives(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[f64], f: &mut [f64], _g: &mut [f64]) -> Result<(), EvaluationError> {
        let (mut fail, mut stop) = (0.0f64, 0.0f64);
        for d in &self.designs {
            let (a, b, _) = self.ride(x, d);
            fail = fail.max(a);
            stop = stop.max(b);
            if a >= 1.0 {
                break; // one failure is enough to rank it
            }
        }
        f[0] = fail;
        f[1] = stop;
        Ok(())
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let scale = args.first().copied().unwrap_or(1.0);
    let pop = args.get(1).map_or(24, |&p| p as usize);
    let gens = args.get(2).map_or(4, |&g| g as usize);
    let mut designs = vec![REFERENCE_DESIGN];
    if std::env::var("ROBUST").is_ok_and(|v| v == "1") {
        for (front, rear) in [(0.9, 0.9), (1.1, 1.1), (0.9, 1.1), (1.1, 0.9)] {
            // [k1, k2, c1..c4 (front), c5..c8 (rear)]
            designs.push([
                front, rear, front, front, front, front, rear, rear, rear, rear,
            ]);
        }
    }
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
    let problem = Search {
        suspension,
        rider_mass,
        bike,
        scale,
        designs,
    };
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
        let (_, _, contact) = problem.ride(&ind.x, &REFERENCE_DESIGN);
        println!(
            "largest |pitch| {:.3} rad, end-stop peak {:.2} kN, contact {contact:.3}",
            ind.objectives[0], ind.objectives[1]
        );
        let json: Vec<String> = VARS
            .iter()
            .zip(&ind.x)
            .map(|((n, _, _), v)| format!("{}={v:.4}", n.split(' ').next().unwrap_or(n)))
            .collect();
        println!("    {}", json.join(" "));
    }
    Ok(())
}
