//! The H2-optimal suspension of a single wheel station (thesis 5.1.2) from Rust, with
//! `models-3dof` alone.
//!
//! `cargo run -p models-3dof --example h2_optimum`: the thesis' example station
//! ($m_c = 81$ kg, $m_w = 12$ kg, $k_t = 150$ kN/m, $k_s = 15961$ N/m, $c_s = 966$ Ns/m;
//! eq. 5.1.20-5.1.22) and the weights $q_1 = 0$, $q_2 = 10^6$ of $J$ (eq. 5.1.9). Prints
//! the closed-form optima of eq. 5.1.10-5.1.19 beside the numerical minima of the Lyapunov
//! objective, and the H2 norms over a short damping sweep.
#![allow(clippy::unwrap_used, clippy::expect_used)] // an example: a panic is a failed run

use models_3dof::quarter_car::{QuarterCar, h2_optimum, h2_sweep};

fn main() -> Result<(), models_3dof::Error> {
    let station = QuarterCar {
        m_c: 81.0,
        m_w: 12.0,
        k_t: 150_000.0,
        k_s: 15_961.0,
        c_s: 966.0,
    };
    let o = h2_optimum(&station, 0.0, 1e6)?;
    let n = o.numerical_check;
    println!("                      closed form   numerical");
    println!(
        "c_opt comfort         {:>8.1} Ns/m  {:>8.1} Ns/m (thesis 397)",
        o.c_opt_comfort_ns_m, n.c_opt_comfort_ns_m
    );
    println!(
        "k_opt road holding    {:>8.0} N/m   {:>8.0} N/m  (thesis 16857)",
        o.k_opt_road_holding_n_m, n.k_opt_road_holding_n_m
    );
    println!(
        "c_opt road holding    {:>8.1} Ns/m  {:>8.1} Ns/m (at k_opt; thesis 1091)",
        n.c_opt_road_holding_at_k_opt_closed_form_ns_m, n.c_opt_road_holding_at_k_opt_ns_m
    );
    println!(
        "weighted J optimum    k {:.0} N/m, c {:.1} Ns/m (numerical: {:?}, {:?})",
        o.k_opt_weighted_n_m, o.c_opt_weighted_ns_m, n.weighted_k_n_m, n.weighted_c_ns_m
    );
    println!("\nc_s [Ns/m]  ||H_A||  ||H_SD||  ||H_TD||");
    for (c, h) in h2_sweep(&station, 200.0, 3200.0, 5)? {
        println!(
            "{c:>9.0}  {:>7.3}  {:>8.5}  {:>8.5}",
            h.acceleration, h.suspension_deflection, h.tyre_deflection
        );
    }
    Ok(())
}
