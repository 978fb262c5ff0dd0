//! `kind = "quarter-car"`: the single-wheel-station H2 optimum of thesis 5.1.2 (closed
//! forms of Limebeer & Massaro, eq. 5.1.10-5.1.19, cross-checked by a numerical
//! minimisation of the Lyapunov-based objective, eq. 5.1.8-5.1.9) and the in-plane coupling
//! indices of 5.1.3.

use models_3dof::quarter_car::{self as qc, QuarterCar};
use serde::{Deserialize, Serialize};
use serde_json::json;

use super::finite_pos;
use crate::RunContext;
use crate::output::{Table, json_number};
use crate::plot::{Plot, Series};

/// `[experiment.quarter-car]` settings. Defaults: the thesis' example (Table A.3.1 with the
/// rider rigidly on the chassis, eq. 5.1.20-5.1.22) and the coupling example of 5.1.3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Settings {
    /// Sprung mass m_c \[kg\].
    pub m_c: f64,
    /// Unsprung mass m_w \[kg\].
    pub m_w: f64,
    /// Tyre stiffness k_t [N/m].
    pub k_t: f64,
    /// Suspension stiffness k_s of the configured suspension [N/m].
    pub k_s: f64,
    /// Suspension damping c_s of the configured suspension [Ns/m].
    pub c_s: f64,
    /// Weight q1 of the suspension deflection in J (eq. 5.1.9) [1/s^4].
    pub q1: f64,
    /// Weight q2 of the tyre deflection in J (eq. 5.1.9) [1/s^4].
    pub q2: f64,
    /// Damping sweep for the table and plot: lowest, highest c_s [Ns/m] and number of points.
    pub sweep_c_s: (f64, f64, usize),
    /// Coupling example (5.1.3): chassis mass \[kg\].
    pub coupling_mass_kg: f64,
    /// Coupling example: pitch inertia [kg m^2].
    pub coupling_inertia_kg_m2: f64,
    /// Coupling example: distance of the centre of mass from the front end a \[m\].
    pub coupling_a_m: f64,
    /// Coupling example: distance from the rear end b \[m\].
    pub coupling_b_m: f64,
    /// Front and rear suspension stiffness [N/m] for the stiffness ratio and betas.
    pub coupling_k_front_rear: (f64, f64),
    /// Front and rear suspension damping [Ns/m] for the betas.
    pub coupling_c_front_rear: (f64, f64),
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            m_c: 81.0,
            m_w: 12.0,
            k_t: 150_000.0,
            k_s: 15_961.0,
            c_s: 966.0,
            q1: 0.0,
            q2: 1e6,
            sweep_c_s: (100.0, 3000.0, 59),
            coupling_mass_kg: 240.0,
            coupling_inertia_kg_m2: 50.0,
            coupling_a_m: 0.8,
            coupling_b_m: 0.9,
            coupling_k_front_rear: (15_961.0, 30_000.0),
            coupling_c_front_rear: (966.0, 2_000.0),
        }
    }
}

impl Settings {
    /// Checks every value; returns the offending key and why.
    pub fn check(&self) -> Result<(), (String, String)> {
        let pos = [
            ("m_c", self.m_c),
            ("m_w", self.m_w),
            ("k_t", self.k_t),
            ("k_s", self.k_s),
            ("c_s", self.c_s),
            ("coupling_mass_kg", self.coupling_mass_kg),
            ("coupling_inertia_kg_m2", self.coupling_inertia_kg_m2),
            ("coupling_a_m", self.coupling_a_m),
            ("coupling_b_m", self.coupling_b_m),
        ];
        for (k, v) in pos {
            finite_pos(k, v)?;
        }
        for (k, v) in [("q1", self.q1), ("q2", self.q2)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err((k.into(), format!("{v} must be finite and >= 0")));
            }
        }
        let (lo, hi, n) = self.sweep_c_s;
        if !(lo.is_finite() && lo > 0.0 && hi.is_finite() && hi > lo && n >= 2) {
            return Err((
                "sweep_c_s".into(),
                format!("[{lo}, {hi}, {n}] must be [low > 0, high > low, points >= 2]"),
            ));
        }
        for (k, (a, b)) in [
            ("coupling_k_front_rear", self.coupling_k_front_rear),
            ("coupling_c_front_rear", self.coupling_c_front_rear),
        ] {
            if !(a.is_finite() && a > 0.0 && b.is_finite() && b > 0.0) {
                return Err((k.into(), format!("[{a}, {b}] must both be finite and > 0")));
            }
        }
        Ok(())
    }

    fn station(&self, k_s: f64, c_s: f64) -> QuarterCar {
        QuarterCar {
            m_c: self.m_c,
            m_w: self.m_w,
            k_t: self.k_t,
            k_s,
            c_s,
        }
    }
}

/// Runs the experiment, writes the sweep table and plot, returns the summary.
pub fn run(
    s: &Settings,
    ctx: &RunContext<'_>,
) -> Result<serde_json::Value, crate::error::KindError> {
    let station = s.station(s.k_s, s.c_s);
    let opt = qc::h2_optimum(&station, s.q1, s.q2)?;
    let (lo, hi, n) = s.sweep_c_s;
    let sweep = qc::h2_sweep(&station, lo, hi, n)?;
    let col = |f: &dyn Fn(&qc::H2Norms) -> f64| sweep.iter().map(|(_, h)| f(h)).collect();
    let c_col: Vec<f64> = sweep.iter().map(|(c, _)| *c).collect();
    let a_col: Vec<f64> = col(&|h| h.acceleration);
    let sd_col: Vec<f64> = col(&|h| h.suspension_deflection);
    let td_col: Vec<f64> = col(&|h| h.tyre_deflection);
    let table = Table::new()
        .column("c_s_ns_m", c_col.clone())
        .column("h2_acceleration", a_col.clone())
        .column("h2_suspension_deflection", sd_col.clone())
        .column("h2_tyre_deflection", td_col.clone());
    ctx.dir.write_csv("h2_sweep.csv", &table)?;
    let min = |v: &[f64]| v.iter().cloned().fold(f64::INFINITY, f64::min);
    let norm = |v: &[f64]| {
        let m = min(v);
        c_col
            .iter()
            .zip(v)
            .map(|(c, x)| (*c, x / m))
            .collect::<Vec<_>>()
    };
    // the closed-form optimum on its curve, over the sweep's minimum
    let at = |c: f64, f: fn(qc::H2Norms) -> f64, v: &[f64]| {
        let h = s.station(s.k_s, c).h2_norms().map_or(f64::NAN, f);
        (c, h / min(v))
    };
    let (c_com, c_rh) = (opt.c_opt_comfort_ns_m, opt.c_opt_road_holding_ns_m);
    let plot = Plot::new(
        &format!(
            "Single-wheel station, k_s = {} N/m: H2 norms / their minimum",
            s.k_s
        ),
        "suspension damping c_s [Ns/m]",
        "norm / minimum over the sweep [-]",
    )
    .log_log()
    .with(Series::line("acceleration", norm(&a_col)))
    .with(Series::line("suspension deflection", norm(&sd_col)))
    .with(Series::line("tyre deflection", norm(&td_col)))
    .with(Series::points(
        "c_opt comfort (5.1.14)",
        vec![at(c_com, |h| h.acceleration, &a_col)],
    ))
    .with(Series::points(
        "c_opt road holding (5.1.16)",
        vec![at(c_rh, |h| h.tyre_deflection, &td_col)],
    ));
    ctx.dir.write_text("h2_sweep.svg", &plot.to_svg()?)?;

    let (kf, kr) = s.coupling_k_front_rear;
    let (cf, cr) = s.coupling_c_front_rear;
    let coupling = qc::coupling_indices(
        s.coupling_mass_kg,
        s.coupling_inertia_kg_m2,
        s.coupling_a_m,
        s.coupling_b_m,
        (kf, cf),
        (kr, cr),
    );
    let mut summary = json!(opt);
    summary["weights"] = json!({ "q1": s.q1, "q2": s.q2 });
    summary["coupling"] = json!({
        "dynamic_index": json_number(coupling.dynamic_index),
        "coupling_mass_kg": json_number(coupling.coupling_mass),
        "stiffness_ratio": json_number(coupling.stiffness_ratio),
        "beta_front_s": json_number(coupling.beta_front),
        "beta_rear_s": json_number(coupling.beta_rear),
    });
    Ok(summary)
}
