//! Thesis 3.2 test 1 from Rust with the crates alone (no CLI): the Table 3.2.2 bike with the
//! thesis' passive point rider at 10 m/s, 120 N m braking on the rear wheel over [1, 2] s,
//! then on the front over [3, 4] s (`configs/virtual-test1.toml` without the files). Prints
//! the static wheel loads and the peak tyre forces of $f_t$.
//!
//! `cargo run -p bike-planar --example virtual_test1`
#![allow(clippy::unwrap_used, clippy::expect_used)] // an example: a panic is a failed run

use bike_planar::experiment::{
    ExperimentSummary, TruthSet, VirtualExperiment, VirtualExperimentConfig, truth_channels,
};

fn main() -> Result<(), bike_planar::Error> {
    // the config's defaults are test 1; `check` gives the runnable experiment
    let experiment: VirtualExperiment = VirtualExperimentConfig::default().check()?;
    let r = experiment.run()?;
    let truth = truth_channels(&r, TruthSet::Minimal);
    let s = ExperimentSummary::new(&r, experiment.bike.gravity, truth.len())?;
    println!(
        "thesis 3.2 test 1: {} after {:.2} s, {} samples at {} Hz",
        s.status, s.t_end_s, s.samples, s.rate_hz
    );
    println!(
        "static loads: N_f = {:.1} N, N_r = {:.1} N (sum / weight {:.4}, {:.0} kg)",
        s.static_load_n.N_f, s.static_load_n.N_r, s.static_load_n.sum_over_weight, s.total_mass_kg
    );
    let f = &s.forces_n;
    for (name, p) in [
        ("N_f", f.N_f),
        ("N_r", f.N_r),
        ("B_f", f.B_f),
        ("B_r", f.B_r),
        ("D_r", f.D_r),
    ] {
        let c = truth
            .iter()
            .find(|c| c.name == name)
            .expect("an f_t channel");
        let i = c.values.iter().position(|v| *v == p.peak).unwrap_or(0);
        println!("peak {name} = {:7.1} N at t = {:.2} s", p.peak, r.t[i]);
    }
    println!(
        "speed {:.2} -> {:.2} m/s over {:.1} m",
        s.speed_m_s.start, s.speed_m_s.end, s.distance_m
    );
    Ok(())
}
