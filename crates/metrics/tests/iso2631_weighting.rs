//! The digital ISO 2631-1 weightings against the standard's numbers in
//! `../shared/data/iso2631/iso2631_1_Wk_Wd_band_factors.csv` (ISO 2631-1 Table 3, ISO 8041-1
//! Annex B, the Annex A formula), one-third-octave bands 0.5-80 Hz, within ISO 8041-1's
//! tolerance on the frequency weighting. Skipped (with a message) if the data are absent.
//!
//! Tolerance (ISO 8041-1:2017 Tables 4 and 5, as transcribed in jmrplens/phonometry
//! `tests/reference_data/vibration.py` @ 2bcd6ea6): relative to the design goal (Annex B),
//! +12 %/-11 % for ft2 = 10^-0.2 Hz <= f <= ft3 = 10^1.8 Hz, +26 %/-21 % for
//! ft1 = 10^-0.6 Hz < f < ft2 and ft3 < f < ft4 = 10^2.2 Hz. Our own, tighter, design bound is
//! 0.2 dB from the analogue formula over each band (module docs of `metrics::weighting`:
//! the bilinear error is largest at the top band's upper edge, 89 Hz: 0.18 dB at 1000 Hz,
//! 0.07 dB at 1600 Hz; below 1000 Hz the filter runs at an internal rate >= 1000 Hz).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use std::collections::BTreeMap;
use std::f64::consts::TAU;

use metrics::weighting::{Weighting, WeightingFilter};

struct Band {
    n: i32,
    f_nominal: f64,
    f_exact: f64,
    /// Column name -> (value, half a unit of the last printed digit).
    cols: BTreeMap<String, (f64, f64)>,
}

fn half_unit(s: &str) -> f64 {
    match s.split_once('.') {
        Some((_, frac)) => 0.5 * 10f64.powi(-(frac.len() as i32)),
        None => 0.5,
    }
}

fn load() -> Option<Vec<Band>> {
    let path = workspace_tests::shared_data(
        env!("CARGO_MANIFEST_DIR"),
        "iso2631/iso2631_1_Wk_Wd_band_factors.csv",
    )?;
    let text = std::fs::read_to_string(&path).expect("readable");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let bands = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            assert_eq!(cells.len(), header.len(), "row {l}");
            let cols: BTreeMap<String, (f64, f64)> = header
                .iter()
                .zip(&cells)
                .map(|(h, c)| (h.to_string(), (c.parse().expect("number"), half_unit(c))))
                .collect();
            let n = cols["band_n"].0 as i32;
            // The file prints 10^(n/10) to 6 figures; its formula columns were computed at
            // the exact value (at 125.893 Hz instead of 125.8925 Hz, W_k differs by 1e-5).
            let f_exact = 10f64.powf(n as f64 / 10.0);
            assert!((f_exact / cols["f_exact_Hz"].0 - 1.0).abs() < 5e-6);
            Band {
                n,
                f_nominal: cols["f_nominal_Hz"].0,
                f_exact,
                cols,
            }
        })
        .collect();
    Some(bands)
}

fn col(b: &Band, name: &str) -> (f64, f64) {
    b.cols[name]
}

fn db(x: f64) -> f64 {
    20.0 * x.log10()
}

/// ISO 8041-1 Table 5 tolerance (upper, lower) as factors on the design goal at `f`.
fn iso8041_tolerance(f: f64) -> (f64, f64) {
    let (ft1, ft2, ft3, ft4) = (
        10f64.powf(-0.6),
        10f64.powf(-0.2),
        10f64.powf(1.8),
        10f64.powf(2.2),
    );
    // The band centres 10^(n/10) sit on the transition frequencies up to rounding.
    let eps = 1e-9;
    if f >= ft2 * (1.0 - eps) && f <= ft3 * (1.0 + eps) {
        (1.12, 0.89)
    } else if f > ft1 && f < ft4 {
        (1.26, 0.79)
    } else {
        (1.26, 0.0)
    }
}

fn prefix(w: Weighting) -> &'static str {
    match w {
        Weighting::Wk => "Wk",
        Weighting::Wd => "Wd",
    }
}

/// The Annex A formula, as this crate evaluates it, reproduces every printed formula value
/// of the data file to its printed precision (half a unit of the last digit), at the
/// nominal and the exact band centres, 0.1-400 Hz.
#[test]
fn analogue_formula_reproduces_the_data_file() {
    let Some(bands) = load() else { return };
    for w in [Weighting::Wk, Weighting::Wd] {
        for b in &bands {
            let (v, h) = col(b, &format!("{}_x1000_formula_at_f_nominal", prefix(w)));
            let g = 1000.0 * w.analog_gain(b.f_nominal).unwrap();
            assert!((g - v).abs() <= h * 1.0001, "{w:?} n {}: {g} vs {v}", b.n);
            let (v, h) = col(b, &format!("{}_formula_at_f_exact", prefix(w)));
            let g = w.analog_gain(b.f_exact).unwrap();
            assert!(
                (g - v).abs() <= h * 1.0001,
                "{w:?} n {} exact: {g} vs {v}",
                b.n
            );
        }
    }
}

/// Table 3 (3 significant figures) equals the formula at the nominal centres to one unit of
/// its last printed digit (the table is not exactly the rounded formula: W_k at 1.25 Hz is
/// printed 484 where the formula gives 484.55), except W_d at 10 Hz, printed 212 where the formula and Annex B give 201.7: a misprint of
/// the standard (data README), which the filter must not follow.
#[test]
fn table3_agrees_except_the_wd_10hz_misprint() {
    let Some(bands) = load() else { return };
    for w in [Weighting::Wk, Weighting::Wd] {
        for b in &bands {
            let (t3, half) = col(b, &format!("{}_x1000_ISO2631-1_Table3", prefix(w)));
            let g = 1000.0 * w.analog_gain(b.f_nominal).unwrap();
            let rel = (t3 - g).abs() / g;
            if w == Weighting::Wd && b.n == 10 {
                assert!(rel > 0.04, "the W_d 10 Hz misprint: {t3} vs {g}");
                let annex_b = col(b, "Wd_ISO8041-1_AnnexB_at_f_exact").0;
                assert!((annex_b - 0.2017).abs() < 1e-12);
                let digital = WeightingFilter::new(w, 1600.0).unwrap().gain(10.0).unwrap();
                assert!((digital - 0.2017).abs() < 1e-3, "{digital}");
            } else {
                assert!(
                    (t3 - g).abs() <= 2.0 * half * 1.0001,
                    "{w:?} n {}: Table 3 {t3}, formula {g}",
                    b.n
                );
            }
        }
    }
}

/// The digital filters at 1000 and 1600 Hz (direct bilinear) and at 200-800 Hz (internal
/// rate), band by band from 0.5 to 80 Hz: the worst deviation over each band (11 points from
/// the lower to the upper band edge, 10^((n -/+ 0.5)/10) Hz) from the analogue formula, and
/// the deviation at the exact centre from ISO 8041-1 Annex B and at the nominal centre from
/// ISO 2631-1 Table 3. Printed (run with --nocapture), checked against ISO 8041-1's tolerance
/// and against this crate's 0.2 dB design bound.
#[test]
fn digital_gain_per_band_within_iso8041_tolerance() {
    let Some(bands) = load() else { return };
    let bands: Vec<&Band> = bands.iter().filter(|b| (-3..=19).contains(&b.n)).collect();
    assert_eq!(bands.len(), 23, "0.5 Hz (n = -3) to 80 Hz (n = 19)");
    for fs in [1000.0, 1600.0, 200.0, 250.0, 300.0, 400.0, 500.0, 800.0] {
        for w in [Weighting::Wk, Weighting::Wd] {
            let filt = WeightingFilter::new(w, fs).unwrap();
            println!(
                "{w:?} at fs = {fs} Hz (internal factor {}): band, worst dev from formula over the band [dB], dev from Annex B at exact centre [dB], dev from Table 3 at nominal [dB], ISO 8041 tolerance [dB]",
                filt.internal_factor()
            );
            let mut overall: f64 = 0.0;
            for b in &bands {
                let mut worst: f64 = 0.0;
                for k in 0..=10 {
                    let f = 10f64.powf((b.n as f64 - 0.5 + k as f64 / 10.0) / 10.0);
                    let d = db(filt.gain(f).unwrap() / w.analog_gain(f).unwrap());
                    if d.abs() > worst.abs() {
                        worst = d;
                    }
                }
                overall = if worst.abs() > overall.abs() {
                    worst
                } else {
                    overall
                };
                let goal = col(b, &format!("{}_ISO8041-1_AnnexB_at_f_exact", prefix(w))).0;
                let g = filt.gain(b.f_exact).unwrap();
                let (up, lo) = iso8041_tolerance(b.f_exact);
                assert!(
                    g <= up * goal && g >= lo * goal,
                    "{w:?} fs {fs} n {}: {g} outside [{}, {}]",
                    b.n,
                    lo * goal,
                    up * goal
                );
                let t3 = col(b, &format!("{}_x1000_ISO2631-1_Table3", prefix(w))).0 / 1000.0;
                let g_nom = filt.gain(b.f_nominal).unwrap();
                println!(
                    "  n {:>3} {:>6} Hz: {:+.4}  {:+.4}  {:+.4}  [{:+.2}, {:+.2}]",
                    b.n,
                    b.f_nominal,
                    worst,
                    db(g / goal),
                    db(g_nom / t3),
                    db(up),
                    db(lo)
                );
                assert!(worst.abs() <= 0.2, "{w:?} fs {fs} n {}: {worst} dB", b.n);
            }
            println!("  worst over 0.5-80 Hz: {overall:+.4} dB");
        }
    }
}

/// Least-squares amplitude of a sinusoid of frequency `f` in `y` (sampled at `fs`, first
/// sample at index `i0`): fit a sin + b cos, exact for a pure tone at that frequency.
fn amplitude(y: &[f64], i0: usize, f: f64, fs: f64) -> f64 {
    let (mut ss, mut cc, mut sc, mut sy, mut cy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (k, &v) in y.iter().enumerate() {
        let t = TAU * f * (i0 + k) as f64 / fs;
        let (s, c) = t.sin_cos();
        ss += s * s;
        cc += c * c;
        sc += s * c;
        sy += s * v;
        cy += c * v;
    }
    let det = ss * cc - sc * sc;
    let a = (sy * cc - cy * sc) / det;
    let b = (cy * ss - sy * sc) / det;
    a.hypot(b)
}

/// The thesis' own check (eq. A.4.7, Fig. A.4.3): filter unit sines at the nominal band
/// frequencies and read the amplitude of the steady-state output. It must equal the digital
/// gain (the transient has decayed: 12 s of settling is more than 20 time constants of the
/// slowest pole pair, 1/(zeta w1) = 0.56 s; 1e-4 relative), and lie within ISO 8041-1's
/// tolerance of Table 3. Below 1000 Hz the band-limited interpolation lets images of the
/// tone at fs - f (and beyond) leak at most -60 dB (the interpolator's stopband) and alias
/// back onto f after decimation, so the amplitude may differ from the gain by up to
/// 1e-3 |W(fs - f)| / |W(f)| more. This exercises the streaming/interpolation machinery, not
/// just the transfer function.
#[test]
fn filtered_sines_have_the_tabulated_amplitude() {
    let Some(bands) = load() else { return };
    for fs in [1600.0, 1000.0, 200.0] {
        for w in [Weighting::Wk, Weighting::Wd] {
            let filt = WeightingFilter::new(w, fs).unwrap();
            for b in bands.iter().filter(|b| (-3..=19).contains(&b.n)) {
                let f = b.f_nominal;
                let settle = (12.0 * fs) as usize;
                let measure = ((8.0 / f).max(2.0) * fs) as usize;
                let x: Vec<f64> = (0..settle + measure)
                    .map(|i| (TAU * f * i as f64 / fs).sin())
                    .collect();
                let y = filt.filter(&x).unwrap();
                let amp = amplitude(&y[settle..], settle, f, fs);
                let g = filt.gain(f).unwrap();
                let alias = if filt.internal_factor() > 1 {
                    1e-3 * w.analog_gain(fs - f).unwrap() / w.analog_gain(f).unwrap()
                } else {
                    0.0
                };
                assert!(
                    (amp / g - 1.0).abs() < 1e-4 + alias,
                    "{w:?} fs {fs} {f} Hz: {amp} vs {g}"
                );
                let t3 = col(b, &format!("{}_x1000_ISO2631-1_Table3", prefix(w))).0 / 1000.0;
                if !(w == Weighting::Wd && b.n == 10) {
                    let (up, lo) = iso8041_tolerance(b.f_exact);
                    assert!(amp <= up * t3 && amp >= lo * t3, "{w:?} fs {fs} {f} Hz");
                }
            }
        }
    }
}

/// Two traps of published W_k lists: the thesis' Table A.4.2 prints 0.613 at 2.5 Hz where
/// ISO 2631-1 prints 0.631 (erratum 5), and a list shifted by three bands puts 1 Hz's 0.482
/// at 0.5 Hz. The filter gives ISO's values (0.631 at 2.5 Hz, 0.418 at 0.5 Hz).
#[test]
fn known_misprints_are_not_followed() {
    let Some(bands) = load() else { return };
    let wk = WeightingFilter::new(Weighting::Wk, 1600.0).unwrap();
    let at = |n: i32| bands.iter().find(|b| b.n == n).unwrap();
    let t3 = |n: i32| col(at(n), "Wk_x1000_ISO2631-1_Table3").0 / 1000.0;
    assert_eq!(t3(4), 0.631);
    let g25 = wk.gain(2.5).unwrap();
    assert!((g25 - 0.631).abs() < 1e-3, "{g25}");
    assert!(
        db(0.613 / g25).abs() > 0.2,
        "the thesis' 0.613 is off by 0.25 dB"
    );
    assert_eq!((t3(-3), t3(0)), (0.418, 0.482));
    let g05 = wk.gain(0.5).unwrap();
    assert!((g05 - 0.418).abs() < 1e-3, "{g05}");
    assert!((wk.gain(1.0).unwrap() - 0.482).abs() < 1e-3);
}
