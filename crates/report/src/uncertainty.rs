//! The files of the uncertainty study of a lap estimate
//! ([`estimator::ensemble`]: the estimator under an ensemble of perturbed inputs, and the
//! Sobol indices of each lap summary number), laid out as tables and figures.

use estimator::ensemble::{EnsembleResult, LapSensitivity, NUMBER_NAMES, Spread, numbers};

use crate::plot::Bars;
use crate::{Artifacts, Plot, Table};

/// The tables and figures of the uncertainty study (`kind = "uncertainty"`, issue 20):
/// `uncertainty.csv` (nominal, mean, std and 5/50/95 % quantiles of each lap summary
/// number), `members.csv` (every member's numbers), `spread.svg` (the 5-95 % range in % of
/// the nominal value), and with the Sobol indices `sobol.csv` and `sobol.svg` (first-order
/// and total index of each factor, one panel per summary number that varies).
pub fn artifacts(ens: &EnsembleResult, sens: Option<&LapSensitivity>) -> Artifacts {
    let col = |f: fn(&Spread) -> f64| -> Vec<f64> {
        NUMBER_NAMES.iter().map(|n| f(&ens.spreads[n])).collect()
    };
    let table = Table::new()
        .text_column(
            "number",
            NUMBER_NAMES.iter().map(|n| n.to_string()).collect(),
        )
        .column("nominal", col(|s| s.nominal))
        .column("mean", col(|s| s.mean))
        .column("std", col(|s| s.std))
        .column("q05", col(|s| s.q05))
        .column("q50", col(|s| s.q50))
        .column("q95", col(|s| s.q95));
    let mut members =
        Table::new().column("member", (0..ens.members.len()).map(|m| m as f64).collect());
    for (k, name) in NUMBER_NAMES.iter().enumerate() {
        members = members.column(name, ens.members.iter().map(|m| numbers(m)[k].1).collect());
    }
    // the 5-95 % range in % of the nominal value, one bar per number (numbered as the rows
    // of uncertainty.csv)
    let range: Vec<(f64, f64)> = NUMBER_NAMES
        .iter()
        .enumerate()
        .map(|(k, n)| {
            let s = &ens.spreads[n];
            let r = if s.nominal != 0.0 {
                100.0 * (s.q95 - s.q05) / s.nominal.abs()
            } else {
                f64::NAN
            };
            ((k + 1) as f64, r)
        })
        .collect();
    let mut spread = Plot::new(
        "Ensemble spread of the lap summary",
        "summary number",
        "5-95 % range [% of nominal]",
    )
    .with_bars(Bars::new("q95 - q05", range, 0.6));
    for (k, n) in NUMBER_NAMES.iter().enumerate() {
        spread = spread.with_note(format!("{} = {n}", k + 1));
    }
    let mut out = Artifacts::new()
        .table("uncertainty.csv", table)
        .table("members.csv", members)
        .figure("spread.svg", spread);
    if let Some(sens) = sens {
        let (mut num, mut fac, mut s1, mut st) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut panels = Vec::new();
        for name in NUMBER_NAMES {
            let Some(ix) = sens.indices.get(name) else {
                continue;
            };
            for (i, f) in sens.factors.iter().enumerate() {
                num.push(name.to_string());
                fac.push(f.key().to_string());
                s1.push(ix.first_order[i]);
                st.push(ix.total[i]);
            }
            if ix.variance.is_nan() || ix.variance <= 0.0 {
                continue;
            }
            let at = |v: &[f64], dx: f64| -> Vec<(f64, f64)> {
                v.iter()
                    .enumerate()
                    .map(|(i, y)| ((i + 1) as f64 + dx, *y))
                    .collect()
            };
            let mut p = Plot::new(&format!("Sobol indices of {name}"), "factor", "index")
                .with_bars(Bars::new("first order", at(&ix.first_order, -0.2), 0.35).colored(0))
                .with_bars(Bars::new("total", at(&ix.total, 0.2), 0.35).colored(1));
            for (i, f) in sens.factors.iter().enumerate() {
                p = p.with_note(format!("{} = {}", i + 1, f.key()));
            }
            panels.push(p);
        }
        let table = Table::new()
            .text_column("number", num)
            .text_column("factor", fac)
            .column("first_order", s1)
            .column("total", st);
        out = out.table("sobol.csv", table);
        if !panels.is_empty() {
            out = out.figure(
                "sobol.svg",
                crate::Figure::Stack {
                    panels,
                    panel_height: 300,
                },
            );
        }
    }
    out
}
