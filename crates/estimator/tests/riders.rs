//! Rider A against rider B in the estimator (thesis 4.4): the same measured motion
//! estimated with either rider model, on the fixture laps (`tests/fixtures`, the scenarios
//! of `fixtures/laps/`: rider B in the loop of the virtual experiment, noise-free sensors,
//! redundant set). Thesis 4.4 uses three conditions: two jumps, ten whoops and a corner
//! with its braking and exit acceleration. Here: the table-top jump, the ten whoops, and
//! for the corner its in-plane content only - the braking zone (10 -> 4 m/s, into the
//! corner) and the acceleration zone (7.2 -> 11.1 m/s, out of it). **Lean is not
//! modelled**: the estimator and the forward model are in-plane (thesis 3.1), so the
//! cornering part of the thesis' third condition (the lateral load, the lean of bike and
//! rider) has no counterpart here.
//!
//! Per fixture (printed with `--nocapture`): peak, RMS and fluctuation of each rider's
//! vertical ($L_z + A_z$) and horizontal ($L_x + A_x$) force on the bike, the ratio of
//! their peaks at the impacts (landings, whoops, bumps: samples within 50 ms of a true
//! total normal force above 1.5 times the static one), the change of the estimated
//! $N_f$, $N_r$ between the riders, and each rider's error against the true normal
//! forces band-limited by the preprocessing's lowpass (the CLI's `truth_comparison`).
//! The fluctuation is the RMS of the force about its centred 0.25 s moving average: what
//! oscillates faster than 4 Hz ("more oscillatory", thesis 4.4).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use crate::fixtures;

use estimator::pipeline::{LapEstimate, RiderModel};
use estimator::solve::EstimatorConfig;
use fixtures::{Fixture, peak, peak_abs, rel_rms_error, rms};
use rider::RiderForces;

/// Rider mass of both models and of the experiment's rider B \[kg\].
const RIDER_MASS: f64 = 75.0;

fn vertical(f: &RiderForces) -> f64 {
    f.l_z + f.a_z
}

fn horizontal(f: &RiderForces) -> f64 {
    f.l_x + f.a_x
}

/// RMS of `x` about its centred moving average over `w` samples (the window shrinks at
/// the ends).
fn fluctuation(x: &[f64], w: usize) -> f64 {
    let n = x.len();
    let mut prefix = vec![0.0; n + 1];
    for i in 0..n {
        prefix[i + 1] = prefix[i] + x[i];
    }
    let h = w / 2;
    let dev: Vec<f64> = (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(h), (i + h + 1).min(n));
            x[i] - (prefix[b] - prefix[a]) / (b - a) as f64
        })
        .collect();
    rms(&dev)
}

/// The figures of one fixture.
#[derive(Debug)]
struct Comparison {
    fixture: Fixture,
    /// Rider A, rider B: peak vertical force, RMS, fluctuation \[N\].
    vert: [[f64; 3]; 2],
    /// Rider A, rider B: peak |horizontal force|, RMS, fluctuation \[N\].
    horiz: [[f64; 3]; 2],
    /// Mean vertical force of rider A, rider B \[N\].
    mean_vert: [f64; 2],
    /// Mean horizontal force of rider A, rider B \[N\].
    mean_horiz: [f64; 2],
    /// Samples in the impact windows.
    impact_samples: usize,
    /// Peak vertical and peak |horizontal| force of A over B in the impact windows.
    impact_ratio: [f64; 2],
    /// The same for the thesis' components, the peg's $L_z$ and the bar's $|A_x|$.
    impact_ratio_lz_ax: [f64; 2],
    /// N_f, N_r: peak |N_A - N_B| \[N\].
    dn_peak: [f64; 2],
    /// N_f, N_r: RMS(N_A - N_B) / RMS(N_B).
    dn_rel: [f64; 2],
    /// RMS of the change of the rider's vertical force, and of N_f + N_r \[N\].
    d_rider_vs_d_total: [f64; 2],
    /// Error against the band-limited truth, rider A: N_f, N_r; rider B: N_f, N_r.
    err: [[f64; 2]; 2],
    /// Peak N_f, N_r: rider A, rider B, truth (raw) \[N\].
    n_peak: [[f64; 3]; 2],
    /// Mean net tangential force $B_f + B_r - D_r$ (backward positive): rider A, rider B,
    /// truth \[N\].
    mean_tangential: [f64; 3],
}

fn net_tangential(bf: &[f64], br: &[f64], dr: &[f64]) -> Vec<f64> {
    (0..bf.len()).map(|i| bf[i] + br[i] - dr[i]).collect()
}

fn compare(fixture: Fixture) -> Comparison {
    let run = fixture.run();
    let cfg = EstimatorConfig::default();
    let b = run.estimate(&RiderModel::default(), &cfg);
    let a = run.estimate(&RiderModel::A(Default::default()), &cfg);
    let col = |l: &LapEstimate, f: fn(&RiderForces) -> f64| l.rider.iter().map(f).collect();
    let va: Vec<f64> = col(&a, vertical);
    let vb: Vec<f64> = col(&b, vertical);
    let ha: Vec<f64> = col(&a, horizontal);
    let hb: Vec<f64> = col(&b, horizontal);
    let w = (0.25 * fixtures::FS) as usize;
    let stats = |v: &[f64], abs: bool| {
        [
            if abs { peak_abs(v) } else { peak(v) },
            rms(v),
            fluctuation(v, w),
        ]
    };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    // impact windows: the true total normal force above 1.5 times its static value,
    // widened by 50 ms either side
    let nf_t = run.truth(0);
    let nr_t = run.truth(1);
    let total_t: Vec<f64> = nf_t.iter().zip(&nr_t).map(|(f, r)| f + r).collect();
    let g = run.bike.config().gravity;
    let static_total = (run.bike.mass() + RIDER_MASS) * g;
    let half = (0.05 * fixtures::FS) as usize;
    let n = total_t.len();
    let mut impact = vec![false; n];
    for (i, &t) in total_t.iter().enumerate() {
        if t > 1.5 * static_total {
            impact[i.saturating_sub(half)..(i + half + 1).min(n)].fill(true);
        }
    }
    let in_impact = |v: &[f64], abs: bool| {
        v.iter()
            .zip(&impact)
            .filter(|(_, on)| **on)
            .map(|(x, _)| if abs { x.abs() } else { *x })
            .fold(0.0f64, f64::max)
    };
    let impact_samples = impact.iter().filter(|x| **x).count();
    let impact_ratio = [
        in_impact(&va, false) / in_impact(&vb, false),
        in_impact(&ha, true) / in_impact(&hb, true),
    ];
    let lz = |l: &LapEstimate| l.rider.iter().map(|f| f.l_z).collect::<Vec<f64>>();
    let ax = |l: &LapEstimate| l.rider.iter().map(|f| f.a_x).collect::<Vec<f64>>();
    let impact_ratio_lz_ax = [
        in_impact(&lz(&a), false) / in_impact(&lz(&b), false),
        in_impact(&ax(&a), true) / in_impact(&ax(&b), true),
    ];
    let mut dn_peak = [0.0; 2];
    let mut dn_rel = [0.0; 2];
    let mut err = [[0.0; 2]; 2];
    for k in 0..2 {
        let (fa, fb) = (a.force(k), b.force(k));
        let d: Vec<f64> = fa.iter().zip(&fb).map(|(x, y)| x - y).collect();
        dn_peak[k] = peak_abs(&d);
        dn_rel[k] = rms(&d) / rms(&fb);
        let band = run.truth_band(k);
        err[0][k] = rel_rms_error(&fa, &band);
        err[1][k] = rel_rms_error(&fb, &band);
    }
    let d_rider: Vec<f64> = va.iter().zip(&vb).map(|(x, y)| x - y).collect();
    let (ta, tb) = (a.force(0), b.force(0));
    let (ra, rb) = (a.force(1), b.force(1));
    let d_total: Vec<f64> = (0..n).map(|i| (ta[i] + ra[i]) - (tb[i] + rb[i])).collect();
    Comparison {
        fixture,
        vert: [stats(&va, false), stats(&vb, false)],
        horiz: [stats(&ha, true), stats(&hb, true)],
        mean_vert: [mean(&va), mean(&vb)],
        mean_horiz: [mean(&ha), mean(&hb)],
        impact_samples,
        impact_ratio,
        impact_ratio_lz_ax,
        dn_peak,
        dn_rel,
        d_rider_vs_d_total: [rms(&d_rider), rms(&d_total)],
        err,
        n_peak: [0, 1].map(|k| [peak(&a.force(k)), peak(&b.force(k)), peak(&run.truth(k))]),
        mean_tangential: [
            mean(&net_tangential(&a.force(2), &a.force(3), &a.force(4))),
            mean(&net_tangential(&b.force(2), &b.force(3), &b.force(4))),
            mean(&net_tangential(&run.truth(2), &run.truth(3), &run.truth(4))),
        ],
    }
}

impl Comparison {
    fn print(&self) {
        let c = self;
        eprintln!(
            "| {} | vertical A {:.0} / {:.0} / {:.0} N, B {:.0} / {:.0} / {:.0} N | horizontal A {:.0} / {:.0} / {:.0} N, B {:.0} / {:.0} / {:.0} N | means: vertical A {:.0}, B {:.0}, horizontal A {:.1}, B {:.1} N | impacts {:.3} s: A/B vertical {:.2}, horizontal {:.2}, L_z {:.2}, A_x {:.2} | N_f change peak {:.0} N, RMS {:.1} %; N_r {:.0} N, {:.1} % | RMS change rider vertical {:.0} N, N_f+N_r {:.0} N | error A N_f {:.1} %, N_r {:.1} %; B {:.1} %, {:.1} % | peak N_f A {:.0}, B {:.0}, truth {:.0}; N_r {:.0}, {:.0}, {:.0} N | mean B_f+B_r-D_r A {:.1}, B {:.1}, truth {:.1} N |",
            c.fixture.name(),
            c.vert[0][0],
            c.vert[0][1],
            c.vert[0][2],
            c.vert[1][0],
            c.vert[1][1],
            c.vert[1][2],
            c.horiz[0][0],
            c.horiz[0][1],
            c.horiz[0][2],
            c.horiz[1][0],
            c.horiz[1][1],
            c.horiz[1][2],
            c.mean_vert[0],
            c.mean_vert[1],
            c.mean_horiz[0],
            c.mean_horiz[1],
            c.impact_samples as f64 / fixtures::FS,
            c.impact_ratio[0],
            c.impact_ratio[1],
            c.impact_ratio_lz_ax[0],
            c.impact_ratio_lz_ax[1],
            c.dn_peak[0],
            100.0 * c.dn_rel[0],
            c.dn_peak[1],
            100.0 * c.dn_rel[1],
            c.d_rider_vs_d_total[0],
            c.d_rider_vs_d_total[1],
            100.0 * c.err[0][0],
            100.0 * c.err[0][1],
            100.0 * c.err[1][0],
            100.0 * c.err[1][1],
            c.n_peak[0][0],
            c.n_peak[0][1],
            c.n_peak[0][2],
            c.n_peak[1][0],
            c.n_peak[1][1],
            c.n_peak[1][2],
            c.mean_tangential[0],
            c.mean_tangential[1],
            c.mean_tangential[2],
        );
    }
}

/// Findings of thesis 4.4 asserted on every fixture:
///
/// - rider A's vertical force fluctuates (above 4 Hz) at least 3 times as much as rider B's
///   ("significantly larger and more oscillatory"; rider B's vertical force is the
///   constant weight, switched off in flight, so its fluctuation is only that switch;
///   measured 4.9-7.3x, and rider B has none on the acceleration zone); its horizontal
///   force fluctuates more than rider B's by at least 20 % (rider B's is $-m_r\ddot x_s$
///   and so carries every bump of the measured forward acceleration; measured 1.3-2.6x;
///   the thesis' "A_x oscillates seven times more" on cornering is not reached, see the
///   docs);
/// - rider A's mean vertical force is the rider's weight within 10 % (impulse and
///   momentum: rider A carries the rider, whose vertical momentum at the ends of a run is
///   small; 4 % is 30 N, a vertical velocity change of 1.5 m/s over the 4 s whoops);
/// - rider B's normal-force errors are below rider A's: the virtual experiment's rider
///   *is* rider B, so this checks that the comparison measures the rider model.
fn common_findings(c: &Comparison) {
    let name = c.fixture.name();
    assert!(
        c.vert[0][2] > 3.0 * c.vert[1][2],
        "{name}: vertical fluctuation A {} B {}",
        c.vert[0][2],
        c.vert[1][2]
    );
    assert!(
        c.horiz[0][2] > 1.2 * c.horiz[1][2],
        "{name}: horizontal fluctuation A {} B {}",
        c.horiz[0][2],
        c.horiz[1][2]
    );
    let w = RIDER_MASS * 9.81;
    assert!(
        (c.mean_vert[0] / w - 1.0).abs() < 0.10,
        "{name}: mean vertical force of rider A {}",
        c.mean_vert[0]
    );
    for k in 0..2 {
        assert!(c.err[1][k] < c.err[0][k], "{name}: errors {:?}", c.err);
    }
}

/// Thesis 4.4 at landings: rider A's forces several times rider B's (4-6x, above
/// 3000 N). Rider B's vertical force is the constant weight 736 N (zero in flight);
/// rider A's peak at the landing must exceed 3 times that (the thesis' "about 4 times"
/// with a margin for landings other than its two jumps; measured 3048 N, 4.1x) and its
/// peak anywhere twice rider B's. The landing peaks of the estimated normal forces agree
/// within 10 % between the riders ("in jumps, normal forces ... are similarly estimated
/// with both riders"; measured 3.6 % front, 5.8 % rear), and the RMS change of $N_f +
/// N_r$ is below that of the rider's vertical force (the least-squares compensation:
/// measured 580 N against 699 N).
#[test]
fn jump() {
    let c = compare(Fixture::Jump);
    c.print();
    common_findings(&c);
    assert!(c.impact_ratio[0] > 3.0, "{:?}", c.impact_ratio);
    assert!(c.vert[0][0] > 2.0 * c.vert[1][0], "{:?}", c.vert);
    for k in 0..2 {
        let [a, b, _] = c.n_peak[k];
        assert!((a / b - 1.0).abs() < 0.10, "peak N {k}: A {a} B {b}");
    }
    vertical_sum_compensated(&c);
}

/// Whoops: every crest an impact. Rider A's vertical peak at the impacts at least 3
/// times rider B's (as at landings; measured 8.5x, 6287 N); the RMS change of $N_f + N_r$ below that of the
/// rider's vertical force (measured 777 N against 2336 N: the strongest compensation of
/// the four). Not asserted, reported: the front normal force's peak moves by 50 % (rider
/// A adds peaks, as thesis 4.4 saw on its whoops), its RMS by 56 %.
#[test]
fn whoops() {
    let c = compare(Fixture::Whoops);
    c.print();
    common_findings(&c);
    assert!(c.impact_ratio[0] > 3.0, "{:?}", c.impact_ratio);
    vertical_sum_compensated(&c);
}

/// The overdetermined system absorbs part of the rider-force change in the vertical sum:
/// the RMS change of $N_f + N_r$ between the riders is below that of the rider's vertical
/// force (thesis 4.4's compensation).
fn vertical_sum_compensated(c: &Comparison) {
    assert!(
        c.d_rider_vs_d_total[1] < c.d_rider_vs_d_total[0],
        "{}: {:?}",
        c.fixture.name(),
        c.d_rider_vs_d_total
    );
}

/// The in-plane part of a corner (lean not modelled, module docs). Thesis 4.4: "in
/// cornering, braking and driving forces, as well as load transfers due to these forces,
/// are in good agreement with both rider models". Asserted: the mean net tangential force
/// $B_f + B_r - D_r$ agrees within 15 % between the riders (it is fixed by the bike's
/// and rider's momentum change, which both riders share up to rider A's own horizontal
/// velocity at the ends; measured 9.2 % braking, 2.2 % accelerating).
fn corner_findings(c: &Comparison) {
    let [a, b, _] = c.mean_tangential;
    assert!(
        (a / b - 1.0).abs() < 0.15,
        "{}: mean B_f + B_r - D_r A {a} B {b}",
        c.fixture.name()
    );
}

/// Braking into a corner (10 -> 4 m/s on class D): common and corner findings, and the
/// compensation of the vertical sum (measured RMS change of $N_f + N_r$ 338 N against
/// 495 N of the rider's vertical force).
#[test]
fn braking_zone() {
    let c = compare(Fixture::Braking);
    c.print();
    common_findings(&c);
    corner_findings(&c);
    vertical_sum_compensated(&c);
}

/// Driving out of a corner (7.2 -> 11.1 m/s on class C): common and corner findings. Not
/// asserted: here the RMS change of $N_f + N_r$ equals that of the rider's vertical force
/// (175 N against 173 N) - no compensation of the vertical sum.
#[test]
fn acceleration_zone() {
    let c = compare(Fixture::Acceleration);
    c.print();
    common_findings(&c);
    corner_findings(&c);
}
