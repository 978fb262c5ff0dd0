//! The files of an evaluation of chosen chapter-5 designs
//! ([`suspension_design::evaluate`]), per scenario: `indices.csv` ($J_1$, $J_2$, rms4 of the
//! chassis acceleration, rms8 of the normal forces, bottom-outs and stroke used of each
//! feasible design; infeasible designs are left out), `virtual_experiments.toml` (each
//! design as a `virtual-experiment` fragment; plain designs only, not those of the richer
//! design space), `histories.csv` / `histories.svg` (chassis
//! acceleration, normal forces, travels and velocities of every design beside the
//! reference, in mm and mm/s), `element_forces.svg` (spring and damper forces) and the dyno
//! curves `dyno_<element>.csv` / `.svg` (force against travel in mm or velocity in mm/s).

use suspension_design::evaluate::{
    DesignEvaluation, DesignOutcome, Indices, ScenarioEvaluation, virtual_experiment_fragment,
};

use crate::{Artifacts, Figure, Plot, Series, Table, envelope};

/// Column-safe form of a design name (every character but ASCII letters and digits
/// becomes `_`).
pub fn column(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

/// The files of one scenario's evaluation, `every`-th sample in `histories.csv`.
pub fn scenario_artifacts(e: &ScenarioEvaluation, every: usize) -> Artifacts {
    let mut out = Artifacts::new();
    let name = &e.scenario;
    // indices
    let feasible: Vec<(&DesignEvaluation, &suspension_design::evaluate::Indices)> = e
        .designs
        .iter()
        .filter_map(|d| match &d.outcome {
            DesignOutcome::Feasible(i) => Some((d, i)),
            DesignOutcome::Infeasible { .. } => None,
        })
        .collect();
    let col = |f: fn(&Indices) -> f64| feasible.iter().map(|(_, i)| f(i)).collect();
    out = out.table(
        "indices.csv",
        Table::new()
            .text_column(
                "design",
                feasible.iter().map(|(d, _)| column(&d.name)).collect(),
            )
            .column("J1", col(|i| i.objectives.j1))
            .column("J2", col(|i| i.objectives.j2))
            .column(
                "rms4_chassis_acceleration_m_s2",
                col(|i| i.rms4_chassis_acceleration_m_s2),
            )
            .column("rms8_normal_force_n", col(|i| i.rms8_normal_force_n))
            .column("bottom_outs", col(|i| i.objectives.bottom_outs as f64))
            .column("front_stroke_used", col(|i| i.objectives.front_stroke_used))
            .column("rear_stroke_used", col(|i| i.objectives.rear_stroke_used)),
    );
    // a virtual experiment carries gains and knees only: not the richer space's extras
    if e.plain {
        let ve: Vec<String> = e
            .designs
            .iter()
            .skip(1)
            .map(|d| virtual_experiment_fragment(&format!("{name}-{}", d.name), &d.x, &e.knees))
            .collect();
        out = out.text("virtual_experiments.toml", ve.join("\n"));
    }
    // histories
    type Signal = (
        &'static str,
        &'static str,
        f64,
        fn(&suspension_design::evaluate::Histories) -> &[f64],
    );
    let signals: [Signal; 11] = [
        (
            "zdd_s_m_s2",
            "chassis vertical acceleration [m/s^2]",
            1.0,
            |h| &h.trace.chassis_acceleration,
        ),
        ("N_f_n", "front normal force N_f [N]", 1.0, |h| {
            &h.trace.normal_front
        }),
        ("N_r_n", "rear normal force N_r [N]", 1.0, |h| {
            &h.trace.normal_rear
        }),
        ("fork_travel_mm", "fork travel [mm]", 1000.0, |h| {
            &h.trace.front_travel
        }),
        ("shock_travel_mm", "shock travel [mm]", 1000.0, |h| {
            &h.trace.rear_travel
        }),
        ("fork_velocity_mm_s", "fork velocity [mm/s]", 1000.0, |h| {
            &h.trace.front_velocity
        }),
        (
            "shock_velocity_mm_s",
            "shock velocity [mm/s]",
            1000.0,
            |h| &h.trace.rear_velocity,
        ),
        ("fork_spring_n", "fork spring force [N]", 1.0, |h| {
            &h.front_spring_force
        }),
        ("fork_damper_n", "fork damper force [N]", 1.0, |h| {
            &h.front_damper_force
        }),
        ("shock_spring_n", "shock spring force [N]", 1.0, |h| {
            &h.rear_spring_force
        }),
        ("shock_damper_n", "shock damper force [N]", 1.0, |h| {
            &h.rear_damper_force
        }),
    ];
    let runs: Vec<(&str, &suspension_design::evaluate::Histories)> = e
        .designs
        .iter()
        .filter_map(|d| d.histories.as_ref().map(|h| (d.name.as_str(), h)))
        .collect();
    if let Some((_, first)) = runs.first() {
        let t = &first.trace.t;
        let idx: Vec<usize> = (0..t.len()).step_by(every).collect();
        let mut table = Table::new().column("t_s", idx.iter().map(|&k| t[k]).collect());
        for (n, h) in &runs {
            for (col, _, scale, f) in &signals {
                let v = f(h);
                table = table.column(
                    &format!("{}.{col}", column(n)),
                    idx.iter()
                        .map(|&k| v.get(k).map_or(f64::NAN, |x| x * scale))
                        .collect(),
                );
            }
        }
        out = out.table("histories.csv", table);
        let panel = |(_, label, scale, f): &Signal| {
            let mut p = Plot::new(&format!("{name}: {label}"), "time [s]", label);
            for (n, h) in &runs {
                let pts: Vec<(f64, f64)> = h
                    .trace
                    .t
                    .iter()
                    .zip(f(h))
                    .map(|(&t, &v)| (t, v * scale))
                    .collect();
                p = p.with(Series::line(n, envelope(&pts, 2000)));
            }
            p
        };
        let main: Vec<Plot> = signals[..7].iter().map(panel).collect();
        out = out.figure(
            "histories.svg",
            Figure::Stack {
                panels: main,
                panel_height: 260,
            },
        );
        let forces: Vec<Plot> = signals[7..].iter().map(panel).collect();
        out = out.figure(
            "element_forces.svg",
            Figure::Stack {
                panels: forces,
                panel_height: 260,
            },
        );
    }
    // dyno curves
    for c in &e.dyno {
        let mut t = Table::new().column(c.x_label, c.x.clone());
        let mut plot = Plot::new(
            &format!("{name}: {} (dyno form)", c.element),
            c.x_label,
            "force [N]",
        );
        for (n, f) in &c.forces {
            plot = plot.with(Series::line(
                n,
                c.x.iter().copied().zip(f.iter().copied()).collect(),
            ));
            t = t.column(&format!("{}_n", column(n)), f.clone());
        }
        out = out
            .table(format!("dyno_{}.csv", c.element), t)
            .figure(format!("dyno_{}.svg", c.element), plot);
    }
    out
}
