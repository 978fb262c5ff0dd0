//! Why the default `quarter-car` detachment criterion over-counts detachments on the fixture
//! lap (`fixtures/laps/lap.mcap`, rebuilt by `tests/fixtures`; rider B; the lap summary's
//! rule: a detachment is a run of at least 10 ms with $N \le 10$ N).
//!
//! The truth counts a detachment at every contact-to-air transition of the tyre (deflection
//! $\le 0$; the `virtual-experiment` kind's summary, 13 front / 19 rear on the lap). Each
//! estimated run is classified against the truth's airborne intervals:
//!
//! - **match**: the first estimated run that overlaps a truth interval;
//! - **split**: a further run on the same truth interval - the estimate rose above 10 N
//!   between the two while the wheel was in the air; the gap is described by the
//!   quarter-car force the criterion read (from the preprocessed kinematics) and the one
//!   of the exact kinematics of the forward model (eq. 3.4.1-3.4.2 on the truth's $q$,
//!   $\dot q$, $\ddot q$ and suspension forces): above $N_{min}$ with the exact kinematics
//!   too is the quarter-car model's own error in the air (it lacks the fork's transverse
//!   and the swingarm's axial forces); below it, the preprocessing's 20 Hz lowpass
//!   (ringing of the landing or take-off transient);
//! - **false**: no truth interval overlaps it; described by the truth, its 20 Hz band
//!   (what the preprocessing can recover) and the quarter-car forces, and by who pushed
//!   the estimate to zero: the criterion (largest $w \ge 1/2$) or the NNLS's
//!   non-negativity alone ($w < 1/2$ throughout);
//!
//! and each truth interval is **found** (an estimated run overlaps it) or **missed**.
//!
//! Run `cargo test -p estimator --test integration detachments:: -- --nocapture` for the tables.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use crate::fixtures;

use bike_planar::dynamics::Sample;
use estimator::pipeline::{LapEstimate, LapOptions, RiderModel};
use estimator::preprocess::PreprocessConfig;
use estimator::solve::{EstimatorConfig, Thresholds, quarter_car_normal_forces};
use fixtures::{FS, Fixture, Run, runs};
use rider::RiderForces;

/// The lap summary's rule (`LapOptions::default`): 10 N, 10 ms = 16 samples at 1600 Hz.
const THRESHOLD_N: f64 = 10.0;
const MIN_LEN: usize = 16;

/// One wheel along the lap, per sample.
struct Wheel {
    name: &'static str,
    /// True normal force \[N\] and its 20/40 Hz band.
    truth: Vec<f64>,
    band: Vec<f64>,
    /// Tyre in the air (deflection <= 0).
    airborne: Vec<bool>,
    /// Estimated normal force \[N\].
    est: Vec<f64>,
    /// Quarter-car force of the preprocessed kinematics (what the criterion reads) and of
    /// the exact kinematics \[N\].
    qc: Vec<f64>,
    qc_exact: Vec<f64>,
    /// Auxiliary weight $w_f$ or $w_r$.
    w: Vec<f64>,
}

fn wheels(run: &Run, lap: &LapEstimate) -> [Wheel; 2] {
    let exact: Vec<[f64; 2]> = run
        .result
        .truth
        .iter()
        .map(|t| {
            let s = Sample {
                q: t.q,
                qd: t.qd,
                qdd: t.qdd,
                spin_acc: t.eval.spin_acc,
                suspension: t.eval.suspension,
                rider: RiderForces::default(),
            };
            quarter_car_normal_forces(&run.bike, &s)
        })
        .collect();
    [0, 1].map(|k| Wheel {
        name: ["front", "rear"][k],
        truth: run.truth(k),
        band: run.truth_band(k),
        airborne: run
            .result
            .truth
            .iter()
            .map(|t| t.eval.contact.deflection[k] <= 0.0)
            .collect(),
        est: lap.force(k),
        qc: lap.simple.iter().map(|s| s[k]).collect(),
        qc_exact: exact.iter().map(|q| q[k]).collect(),
        w: lap
            .estimates
            .iter()
            .map(|e| [e.aux.w_f, e.aux.w_r][k])
            .collect(),
    })
}

fn min(x: &[f64]) -> f64 {
    x.iter().copied().fold(f64::INFINITY, f64::min)
}

fn max(x: &[f64]) -> f64 {
    x.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

fn ms(n: usize) -> f64 {
    1000.0 * n as f64 / FS
}

fn overlaps(a: (usize, usize), b: (usize, usize)) -> bool {
    a.0 < b.1 && b.0 < a.1
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Match,
    Split,
    False,
}

/// The classification of one wheel's estimated runs and truth intervals.
#[derive(Debug, Default)]
struct Classification {
    matches: usize,
    /// Split gaps from the lowpass (exact quarter-car force below N_min throughout the gap)
    /// and from the quarter-car model (above it somewhere).
    splits_filter: usize,
    splits_model: usize,
    /// False runs: near-detachment (truth at most 50 N), loaded; pushed to zero by the
    /// criterion or by the NNLS alone.
    false_near: usize,
    false_loaded: usize,
    false_by_criterion: usize,
    false_by_nnls: usize,
    /// False runs where the truth's 20 Hz band is itself at most the threshold.
    false_band_detached: usize,
    missed: Vec<(usize, usize)>,
    found: usize,
    /// Every split gap had the criterion let go (w < 1/2 somewhere in it).
    splits_released: bool,
    /// Lowpass splits: distances of the gap's near and far ends from the nearer edge of
    /// its truth interval (the take-off or the landing) \[samples\].
    lowpass_gap_edge: Vec<(usize, usize)>,
    /// Shortest truth interval found \[samples\].
    shortest_found: usize,
}

fn classify(w: &Wheel, n_min: f64, print: bool) -> Classification {
    let est_runs = runs(&w.est, THRESHOLD_N, MIN_LEN);
    let air: Vec<f64> = w
        .airborne
        .iter()
        .map(|a| if *a { 0.0 } else { 1.0 })
        .collect();
    let truth_runs = runs(&air, 0.5, 1);
    let mut c = Classification {
        splits_released: true,
        shortest_found: usize::MAX,
        ..Classification::default()
    };
    let mut last_truth: Option<usize> = None;
    let mut prev_end = 0;
    if print {
        eprintln!(
            "\n{} wheel: estimated runs (truth, band, quarter-car forces: min over the run [N])\n\n| run [s] | length [ms] | kind | truth min | band min | qc min | exact qc min | max w | gap before [ms]: est max, qc max, exact qc max, min w |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
            w.name
        );
    }
    for &(a, b) in &est_runs {
        let hit = truth_runs.iter().position(|&t| overlaps((a, b), t));
        let kind = match hit {
            None => Kind::False,
            Some(j) if last_truth == Some(j) => Kind::Split,
            Some(_) => Kind::Match,
        };
        let mut gap = String::new();
        match kind {
            Kind::Match => c.matches += 1,
            Kind::Split => {
                let g = prev_end..a;
                let exact_max = max(&w.qc_exact[g.clone()]);
                if exact_max < n_min {
                    c.splits_filter += 1;
                    let (ta, tb) = truth_runs[hit.expect("a split has its interval")];
                    // the gap is [prev_end, a)
                    c.lowpass_gap_edge.push(if tb - a < prev_end - ta {
                        (tb - a, tb - prev_end)
                    } else {
                        (prev_end - ta, a - ta)
                    });
                } else {
                    c.splits_model += 1;
                }
                c.splits_released &= min(&w.w[g.clone()]) < 0.5;
                gap = format!(
                    "{:.1}: {:.0}, {:.0}, {:.0}, {:.3} ({})",
                    ms(a - prev_end),
                    max(&w.est[g.clone()]),
                    max(&w.qc[g.clone()]),
                    exact_max,
                    min(&w.w[g]),
                    if exact_max < n_min {
                        "lowpass"
                    } else {
                        "quarter-car model"
                    }
                );
            }
            Kind::False => {
                if min(&w.truth[a..b]) <= 50.0 {
                    c.false_near += 1;
                } else {
                    c.false_loaded += 1;
                }
                if min(&w.band[a..b]) <= THRESHOLD_N {
                    c.false_band_detached += 1;
                }
                if max(&w.w[a..b]) >= 0.5 {
                    c.false_by_criterion += 1;
                } else {
                    c.false_by_nnls += 1;
                }
            }
        }
        if print {
            eprintln!(
                "| {:.4}-{:.4} | {:.1} | {:?} | {:.1} | {:.1} | {:.1} | {:.1} | {:.3} | {} |",
                a as f64 / FS,
                b as f64 / FS,
                ms(b - a),
                kind,
                min(&w.truth[a..b]),
                min(&w.band[a..b]),
                min(&w.qc[a..b]),
                min(&w.qc_exact[a..b]),
                max(&w.w[a..b]),
                gap
            );
        }
        if hit.is_some() {
            last_truth = hit;
        }
        prev_end = b;
    }
    if print {
        eprintln!(
            "\n{} wheel: truth airborne intervals\n\n| interval [s] | length [ms] | estimated runs | est min [N] | longest est run <= 10 N [ms] | qc min | max w |\n| --- | --- | --- | --- | --- | --- | --- |",
            w.name
        );
    }
    for &(a, b) in &truth_runs {
        let hits = est_runs.iter().filter(|&&r| overlaps(r, (a, b))).count();
        if hits == 0 {
            c.missed.push((a, b));
        } else {
            c.found += 1;
            c.shortest_found = c.shortest_found.min(b - a);
        }
        let longest = runs(&w.est[a..b], THRESHOLD_N, 1)
            .iter()
            .map(|r| r.1 - r.0)
            .max()
            .unwrap_or(0);
        if print {
            eprintln!(
                "| {:.4}-{:.4} | {:.1} | {} | {:.1} | {:.1} | {:.1} | {:.3} |",
                a as f64 / FS,
                b as f64 / FS,
                ms(b - a),
                hits,
                min(&w.est[a..b]),
                ms(longest),
                min(&w.qc[a..b]),
                max(&w.w[a..b])
            );
        }
    }
    c
}

/// The truth's detachments counted with a minimum contact: airborne intervals separated by
/// a contact shorter than `min_gap` samples are one.
fn truth_count(airborne: &[bool], min_gap: usize) -> usize {
    let air: Vec<f64> = airborne
        .iter()
        .map(|a| if *a { 0.0 } else { 1.0 })
        .collect();
    metrics::contact::count_detachments(&air, 0.5, 1, min_gap)
}

/// The classification of every estimated detachment and every truth detachment on the
/// lap (tables printed; the numbers quoted are the lap's). Asserted (here and on the
/// other four laps, `other_fixtures_classified`):
///
/// - the estimated runs are the lap summary's detachments (the same rule: the counts are
///   `LapSummary::detachments`), and each is a match, a split or false; each truth
///   interval is found or missed;
/// - every truth detachment of at least 10 ms (the summary's own minimum) is found: the
///   criterion misses none that the counting rule could count (measured: the only miss is
///   a 2.5 ms front detachment, whose estimate touches zero for 2.5 ms);
/// - in every split gap the criterion released the wheel ($w < 1/2$: the quarter-car force
///   of the preprocessed kinematics above $N_{min}$ while the tyre is in the air), so the
///   splits are the criterion's, not the NNLS's;
/// - every split whose exact-kinematics quarter-car force stays below $N_{min}$ (a
///   lowpass split) lies in the ringing of the lowpass after the take-off or before the
///   landing: after the first zero crossing of its impulse response (16.9 ms from the
///   nearer edge of the truth interval) and before the third (50.6 ms), one sample of
///   slack either way for the threshold crossings on the sample grid. Measured on the
///   lap: 23.8-33.1 ms before landings, 17.5-26.3 ms after take-offs, all inside the
///   lobe between the first and second zero crossings (16.9-33.8 ms); on the whoops one
///   rear gap ends at 36.3 ms, past the second;
/// - on the lap (not the other four), every false detachment lies on a lightly loaded
///   wheel: the truth below 250 N somewhere in the run (under 30 % of a static wheel load
///   of ~900 N; measured at most 220 N). It does not hold everywhere: on the acceleration
///   zone a rear run at 1.52 s has the truth at 282 N and the quarter-car force at -101 N
///   (-98 N with the exact kinematics: the quarter-car model's own error, 380 N).
#[test]
fn lap_detachments_classified() {
    check_classification(Fixture::Lap, true, Some(250.0));
}

/// The same classification and assertions on the other four fixture laps (summary lines
/// printed, not the tables).
#[test]
fn other_fixtures_classified() {
    for f in [
        Fixture::Jump,
        Fixture::Whoops,
        Fixture::Braking,
        Fixture::Acceleration,
    ] {
        check_classification(f, false, None);
    }
}

/// `false_truth_below`: every false run must have the truth below this somewhere \[N\]
/// (the lap's finding; `None`: not asserted).
fn check_classification(fixture: Fixture, tables: bool, false_truth_below: Option<f64>) {
    let run = fixture.run();
    let lap = run.estimate(&RiderModel::default(), &EstimatorConfig::default());
    let s = lap.summary(&run.kin, &LapOptions::default()).unwrap();
    let n_min = Thresholds::default().n_min;
    // zero crossings of the lowpass impulse response from its centre [samples]: the step
    // response of a landing or take-off rings with its lobes between them
    let h = run.pre.lowpass().taps();
    let mid = run.pre.lowpass().delay_samples().expect("linear phase");
    let zeros: Vec<usize> = (mid + 1..h.len())
        .filter(|&j| h[j].signum() != h[j - 1].signum())
        .map(|j| j - mid)
        .collect();
    eprintln!(
        "lowpass ({} taps): zero crossings at {:?} ms from its centre",
        h.len(),
        zeros.iter().take(4).map(|&z| ms(z)).collect::<Vec<_>>()
    );
    let mut total = [0; 2];
    for (k, w) in wheels(&run, &lap).iter().enumerate() {
        let c = classify(w, n_min, tables);
        let est = runs(&w.est, THRESHOLD_N, MIN_LEN);
        let truth = truth_count(&w.airborne, 0);
        let splits = c.splits_filter + c.splits_model;
        let falses = c.false_near + c.false_loaded;
        eprintln!(
            "\n{} {}: {} estimated = {} matches + {} splits ({} lowpass, {} quarter-car model) + {} false ({} near-detachments <= 50 N, {} loaded; {} by the criterion, {} by the NNLS alone; {} with the truth's 20 Hz band <= 10 N); truth {} = {} found + {} missed {:?} [samples]",
            fixture.name(),
            w.name,
            est.len(),
            c.matches,
            splits,
            c.splits_filter,
            c.splits_model,
            falses,
            c.false_near,
            c.false_loaded,
            c.false_by_criterion,
            c.false_by_nnls,
            c.false_band_detached,
            truth,
            c.found,
            c.missed.len(),
            c.missed
        );
        eprintln!(
            "{}: lowpass split gaps at {:?} ms from the take-off or landing",
            w.name,
            c.lowpass_gap_edge
                .iter()
                .map(|&(a, b)| (ms(a), ms(b)))
                .collect::<Vec<_>>()
        );
        for &(near, far) in &c.lowpass_gap_edge {
            assert!(
                near + 1 >= zeros[0] && far <= zeros[2] + 1,
                "{}: gap {near}..{far} samples from the edge, zeros {zeros:?}",
                w.name
            );
        }
        total[k] = est.len();
        assert_eq!(est.len(), c.matches + splits + falses);
        assert_eq!(truth, c.found + c.missed.len());
        assert_eq!(c.false_by_criterion + c.false_by_nnls, falses);
        for &(a, b) in &c.missed {
            assert!(b - a < MIN_LEN, "{}: missed {a}..{b}", w.name);
        }
        assert!(c.splits_released, "{}", w.name);
        for (a, b) in est {
            // no truth interval overlaps it: not one airborne sample in the run
            if let Some(bound) = false_truth_below
                && !w.airborne[a..b].iter().any(|x| *x)
            {
                assert!(
                    min(&w.truth[a..b]) < bound,
                    "{}: false run {a}..{b}: truth min {}, band min {}, qc min {}, exact qc min {}, max w {}",
                    w.name,
                    min(&w.truth[a..b]),
                    min(&w.band[a..b]),
                    min(&w.qc[a..b]),
                    min(&w.qc_exact[a..b]),
                    max(&w.w[a..b])
                );
            }
        }
    }
    assert_eq!(total, [s.detachments.front, s.detachments.rear]);
}

/// `LapOptions::min_contact_s` on the five fixture laps: counts with every contact
/// separating (the default) and with a minimum contact of 25 ms, half a period at the
/// preprocessing's 20 Hz pass edge (a shorter contact is not resolved by the band the
/// estimate lives in), against the truth counted both ways. The option changes only the
/// count (the forces and so the normal-force errors, printed, are the default's).
/// Asserted: on the lap the count error falls on both wheels, and summed over the five
/// laps and both wheels it falls, against the truth counted either way.
#[test]
fn min_contact_option_on_the_fixtures() {
    let g = 0.025;
    let gap = (g * FS).round() as usize;
    let mut err = [[0usize; 2]; 2]; // [default, option] x [truth as is, truth merged]
    eprintln!(
        "\n| lap | N_f / N_r error | detachments front / rear, default | with min_contact_s = {g} | truth | truth, same minimum contact | true forces, the summary's rule |\n| --- | --- | --- | --- | --- | --- | --- |"
    );
    for f in Fixture::ALL {
        let run = f.run();
        let lap = run.estimate(&RiderModel::default(), &EstimatorConfig::default());
        let count = |min_contact_s: f64| {
            let s = lap
                .summary(
                    &run.kin,
                    &LapOptions {
                        min_contact_s,
                        ..LapOptions::default()
                    },
                )
                .unwrap();
            [s.detachments.front, s.detachments.rear]
        };
        let (d, o) = (count(0.0), count(g));
        let ws = wheels(&run, &lap);
        let t = [0, 1].map(|k| truth_count(&ws[k].airborne, 0));
        let tm = [0, 1].map(|k| truth_count(&ws[k].airborne, gap));
        let tf = [0, 1].map(|k| runs(&ws[k].truth, THRESHOLD_N, MIN_LEN).len());
        let e = [0, 1].map(|k| 100.0 * fixtures::rel_rms_error(&ws[k].est, &ws[k].band));
        eprintln!(
            "| {} | {:.1} / {:.1} % | {} / {} | {} / {} | {} / {} | {} / {} | {} / {} |",
            f.name(),
            e[0],
            e[1],
            d[0],
            d[1],
            o[0],
            o[1],
            t[0],
            t[1],
            tm[0],
            tm[1],
            tf[0],
            tf[1]
        );
        for k in 0..2 {
            err[0][0] += d[k].abs_diff(t[k]);
            err[1][0] += o[k].abs_diff(t[k]);
            err[0][1] += d[k].abs_diff(tm[k]);
            err[1][1] += o[k].abs_diff(tm[k]);
            if f == Fixture::Lap {
                assert!(o[k].abs_diff(t[k]) < d[k].abs_diff(t[k]), "lap wheel {k}");
            }
        }
    }
    eprintln!(
        "summed count error: default {} (truth merged: {}), min_contact_s = {g}: {} ({})",
        err[0][0], err[0][1], err[1][0], err[1][1]
    );
    assert!(err[1][0] < err[0][0] && err[1][1] < err[0][1], "{err:?}");
}

/// The fixture laps rebuilt by `tests/fixtures` are the committed files: the lap summary of
/// the rebuilt run (every setting the default, as the golden test runs the `estimate`
/// kind: rider B, the default preprocessing) equals the summary
/// the CLI wrote from the MCAP file, `fixtures/laps/golden/<lap>.json`, in every number
/// (1e-6 relative plus 1e-6 absolute, the golden test's own tolerance). A change to
/// `configs/virtual-fixtures.toml` that is not made in `tests/fixtures` too fails here.
#[test]
fn rebuilt_fixtures_are_the_committed_files() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/laps/golden");
    let mut moved = Vec::new();
    for f in Fixture::ALL {
        let run = f.run_with(&PreprocessConfig::default());
        let lap = run.estimate(&RiderModel::default(), &EstimatorConfig::default());
        let ours =
            serde_json::to_value(lap.summary(&run.kin, &LapOptions::default()).unwrap()).unwrap();
        let text = std::fs::read_to_string(dir.join(format!("{}.json", f.name()))).unwrap();
        let golden: serde_json::Value = serde_json::from_str(&text).unwrap();
        compare(f.name(), &ours, &golden["summary"], &mut moved);
    }
    assert!(moved.is_empty(), "{moved:#?}");
}

/// Every number of `ours` against the same key of `golden` (keys only in `golden`, such
/// as the CLI's `truth_comparison`, are not the library's summary).
fn compare(at: &str, ours: &serde_json::Value, golden: &serde_json::Value, out: &mut Vec<String>) {
    use serde_json::Value;
    match (ours, golden) {
        (Value::Object(o), Value::Object(g)) => {
            for (k, v) in o {
                match g.get(k) {
                    Some(gv) => compare(&format!("{at}.{k}"), v, gv, out),
                    None => out.push(format!("{at}.{k}: not in the golden")),
                }
            }
        }
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            if (a - b).abs() > 1e-6 * b.abs() + 1e-6 {
                out.push(format!("{at}: rebuilt {a}, file {b}"));
            }
        }
        (a, b) if a != b => out.push(format!("{at}: rebuilt {a}, file {b}")),
        _ => {}
    }
}
