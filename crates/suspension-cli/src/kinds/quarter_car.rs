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
    let e = |e: models_3dof::Error| e.to_string();
    let (m_c, m_w, k_t) = (s.m_c, s.m_w, s.k_t);
    let c_com = qc::c_opt_comfort(m_c, m_w, k_t, s.k_s);
    let k_rh = qc::k_opt_road_holding(m_c, m_w, k_t);
    let c_rh = qc::c_opt_road_holding(m_c, m_w, k_t, s.k_s);
    let k_gen = qc::k_opt(m_c, m_w, k_t, s.q2);
    let c_gen = qc::c_opt(m_c, m_w, k_t, k_gen.max(f64::MIN_POSITIVE), s.q1, s.q2);
    let norms = s.station(s.k_s, s.c_s).h2_norms().map_err(e)?;

    // Numerical cross-checks of the closed forms on the Lyapunov objective.
    let num_com = qc::minimise_j(&s.station(s.k_s, s.c_s), 0.0, 0.0, true).map_err(e)?;
    let num_rh = qc::minimise(
        |k, c| Ok(s.station(k, c).h2_norms()?.tyre_deflection.powi(2)),
        (s.k_s, s.c_s),
        false,
    )
    .map_err(e)?;
    let num_gen = if s.q2 > 0.0 {
        Some(qc::minimise_j(&s.station(s.k_s, s.c_s), s.q1, s.q2, false).map_err(e)?)
    } else {
        None
    };

    let (lo, hi, n) = s.sweep_c_s;
    let mut c_col = Vec::with_capacity(n);
    let mut a_col = Vec::with_capacity(n);
    let mut sd_col = Vec::with_capacity(n);
    let mut td_col = Vec::with_capacity(n);
    for i in 0..n {
        let c = lo * (hi / lo).powf(i as f64 / (n - 1) as f64);
        let h = s.station(s.k_s, c).h2_norms().map_err(e)?;
        c_col.push(c);
        a_col.push(h.acceleration);
        sd_col.push(h.suspension_deflection);
        td_col.push(h.tyre_deflection);
    }
    let table = Table::new()
        .column("c_s_ns_m", c_col.clone())
        .column("h2_acceleration", a_col.clone())
        .column("h2_suspension_deflection", sd_col.clone())
        .column("h2_tyre_deflection", td_col.clone());
    ctx.dir
        .write_csv("h2_sweep.csv", &table)
        .map_err(|e| e.to_string())?;
    let norm = |v: &[f64]| {
        let m = v.iter().cloned().fold(f64::INFINITY, f64::min);
        c_col
            .iter()
            .zip(v)
            .map(|(c, x)| (*c, x / m))
            .collect::<Vec<_>>()
    };
    let at = |c: f64, f: &dyn Fn(f64) -> f64, v: &[f64]| {
        let m = v.iter().cloned().fold(f64::INFINITY, f64::min);
        (c, f(c) / m)
    };
    let acc_at = |c: f64| {
        s.station(s.k_s, c)
            .h2_norms()
            .map_or(f64::NAN, |h| h.acceleration)
    };
    let td_at = |c: f64| {
        s.station(s.k_s, c)
            .h2_norms()
            .map_or(f64::NAN, |h| h.tyre_deflection)
    };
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
        vec![at(c_com, &acc_at, &a_col)],
    ))
    .with(Series::points(
        "c_opt road holding (5.1.16)",
        vec![at(c_rh, &td_at, &td_col)],
    ));
    let svg = plot.to_svg()?;
    ctx.dir
        .write_text("h2_sweep.svg", &svg)
        .map_err(|e| e.to_string())?;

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
    Ok(json!({
        "c_opt_comfort_ns_m": json_number(c_com),
        "k_opt_road_holding_n_m": json_number(k_rh),
        "c_opt_road_holding_ns_m": json_number(c_rh),
        "k_opt_weighted_n_m": json_number(k_gen),
        "c_opt_weighted_ns_m": json_number(c_gen),
        "weights": { "q1": s.q1, "q2": s.q2 },
        "h2_norms": {
            "acceleration": json_number(norms.acceleration),
            "suspension_deflection": json_number(norms.suspension_deflection),
            "tyre_deflection": json_number(norms.tyre_deflection),
        },
        "numerical_check": {
            "c_opt_comfort_ns_m": json_number(num_com.c_s),
            "k_opt_road_holding_n_m": json_number(num_rh.k_s),
            "c_opt_road_holding_at_k_opt_ns_m": json_number(num_rh.c_s),
            "c_opt_road_holding_at_k_opt_closed_form_ns_m":
                json_number(qc::c_opt_road_holding(m_c, m_w, k_t, k_rh)),
            "weighted_k_n_m": num_gen.map(|m| json_number(m.k_s)),
            "weighted_c_ns_m": num_gen.map(|m| json_number(m.c_s)),
        },
        "coupling": {
            "dynamic_index": json_number(coupling.dynamic_index),
            "coupling_mass_kg": json_number(coupling.coupling_mass),
            "stiffness_ratio": json_number(coupling.stiffness_ratio),
            "beta_front_s": json_number(coupling.beta_front),
            "beta_rear_s": json_number(coupling.beta_rear),
        },
    }))
}
