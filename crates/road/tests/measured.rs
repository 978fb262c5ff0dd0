//! Acceptance tests on measured road profiles from `../shared/data/road_profiles/` (third-party
//! data, never copied into the repository; each test is skipped, saying so, when it is absent).
//!
//! - KRC ride courses (Project Chrono, BSD-3): OpenCRG `KRBI`, 0.05 m, 100 m flat lead-in then
//!   304.8 m of course; each header's `$CT` prints the detrended course RMS in inches.
//! - Belgian block (DaimlerChrysler 2005 via OpenCRG, Apache-2.0): `KRBI`, 0.01 m grid,
//!   341 long sections; the data README gives the centre-track RMS after a linear detrend.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use road::csv_profile::parse_xz;
use road::opencrg::parse_opencrg;
use road::spectrum::{FitOptions, WelchOptions, fit_class, welch_profile};
use std::path::PathBuf;

fn data_dir() -> Option<PathBuf> {
    workspace_tests::shared_data(env!("CARGO_MANIFEST_DIR"), "road_profiles")
}

/// "Detrended RMS = 0.96944 in" in the `$CT` text, in metres.
fn header_rms(comment: &str) -> f64 {
    let line = comment
        .lines()
        .find(|l| l.starts_with("Detrended RMS"))
        .expect("KRC header prints the course RMS");
    let value = line
        .split('=')
        .nth(1)
        .unwrap()
        .trim()
        .trim_end_matches("in")
        .trim();
    value.parse::<f64>().unwrap() * 0.0254
}

/// KRC courses: the RMS of the centre line over the course (u = 100 ... 404.8 m) matches the
/// header within 2 % (the task's tolerance; the data README recomputes them within 1.2 %:
/// the header was computed from the original survey before its conversion to float32 at
/// 0.05 m). The centre line equals the CSV export to its printed precision (7 significant
/// digits: 1e-6 relative). Also prints the fitted ISO 8608 parameters of each course.
#[test]
fn krc_course_rms_and_waviness() {
    let Some(dir) = data_dir() else { return };
    for (name, nominal_mm) in [("1in", 24.62), ("2in", 44.30), ("4in", 83.83)] {
        let bytes =
            std::fs::read(dir.join(format!("krc/detrended_rms_course_{name}.crg"))).unwrap();
        let crg = parse_opencrg(&bytes).unwrap();
        assert_eq!(crg.rows(), 10_096, "{name}: 0 ... 504.75 m at 0.05 m");
        assert_eq!(crg.v(), &[-3.0, 0.0, 3.0]);
        let reference = header_rms(crg.comment());
        assert!(
            (reference * 1e3 - nominal_mm).abs() < 0.01,
            "{name}: header {reference}"
        );
        let centre = crg.profile(0.0).unwrap();
        // the three long sections are identical (data README)
        assert_eq!(crg.long_section(0), crg.long_section(1));
        assert_eq!(crg.long_section(2), crg.long_section(1));

        let csv = std::fs::read_to_string(
            dir.join(format!("krc/detrended_rms_course_{name}_centerline.csv")),
        )
        .unwrap();
        let csv = parse_xz(&csv, 0, 1).unwrap();
        assert_eq!(csv.len(), centre.len());
        for (a, b) in centre.z().iter().zip(csv.z()) {
            assert!(
                (a - b).abs() <= 1e-6 * a.abs() + 1e-9,
                "{name}: crg {a} vs csv {b}"
            );
        }

        let course = centre.slice(100.0, 404.8).unwrap();
        assert_eq!(course.len(), 6097);
        let rms = course.rms();
        let rel = rms / reference - 1.0;
        eprintln!(
            "KRC {name}: course rms {:.3} mm, header {:.3} mm ({:+.2} %)",
            rms * 1e3,
            reference * 1e3,
            rel * 100.0
        );
        assert!(rel.abs() < 0.02, "{name}: rms {rms} vs header {reference}");

        let s = welch_profile(&course, &WelchOptions::for_length(course.len())).unwrap();
        // The courses are detrended: their spectra peak near 0.15 cycles/m and fall below
        // it, so a single power law depends on the band. Reported: the ISO band (512-sample
        // segments: bins from the 4th, 0.156 cycles/m, on) and the band above the peak,
        // 0.2-2.83 cycles/m.
        for (label, n_min) in [("ISO band", 0.011), ("0.2-2.83", 0.2)] {
            for (fit_kind, bands) in [("bins", None), ("1/3 oct", Some(3))] {
                let opts = FitOptions {
                    n_min,
                    bands_per_octave: bands,
                    ..FitOptions::default()
                };
                let fit = fit_class(&s, &opts).unwrap();
                eprintln!(
                    "KRC {name} {label:>8} {fit_kind:>7}: {:3} points, G_d(n0) = {:.3e} m^3, \
                     w = {:.2}, class {}, ln-residual {:.2}",
                    fit.points, fit.gd_n0, fit.waviness, fit.class, fit.log_residual_rms
                );
                // Not ISO's default w = 2 (data README: "about 2.4-3.4"); seen here
                // 2.28-3.76 depending on the course, the band and the weighting.
                assert!(
                    (2.2..4.0).contains(&fit.waviness),
                    "{name}: w = {}",
                    fit.waviness
                );
            }
        }
    }
}

/// Belgian block: binary KRBI with a phi channel whose first value is NaN (ignored by the
/// format), NaN at the edges of the grid; heading from the header's start phi 2.6528 rad to
/// about 2.3053 rad (data README); centre-track RMS after a linear detrend over the 10 m:
/// 24.5 mm (README, printed to 0.1 mm, so within 0.05 mm); equals the CSV export to its 6
/// printed decimals.
#[test]
fn belgian_block() {
    let Some(dir) = data_dir() else { return };
    let bytes = std::fs::read(dir.join("belgian_block/belgian_block.crg")).unwrap();
    let crg = parse_opencrg(&bytes).unwrap();
    assert_eq!(crg.rows(), 1001);
    assert_eq!(crg.v().len(), 341);
    assert!((crg.v()[0] + 1.7).abs() < 1e-12 && (crg.v()[340] - 1.7).abs() < 1e-12);
    assert!((crg.u_start() - 730.0).abs() < 1e-12 && (crg.u_increment() - 0.01).abs() < 1e-15);
    let phi = crg.phi().unwrap();
    assert!((phi[0] - 2.652_797_460_556_030_3).abs() < 1e-15);
    assert!((phi[1000] - 2.3053).abs() < 1e-3, "phi end {}", phi[1000]);
    assert!(phi.iter().all(|p| p.is_finite() && (2.3..2.66).contains(p)));
    assert!(crg.grid_z(0, 0).is_nan()); // edge without data
    assert!(crg.profile(-1.7).is_err());
    assert!(crg.ignored_sections().iter().any(|s| s == "ROAD_CRG_OPTS"));

    let centre = crg.profile(0.0).unwrap();
    let rms = centre.detrended().rms();
    eprintln!(
        "Belgian block centre track: detrended rms {:.3} mm (README 24.5 mm)",
        rms * 1e3
    );
    assert!((rms * 1e3 - 24.5).abs() <= 0.05, "{rms}");

    let csv = std::fs::read_to_string(dir.join("belgian_block/belgian_block_tracks.csv")).unwrap();
    for (col, v) in [(1, -0.5), (2, 0.0), (3, 0.5)] {
        let track = parse_xz(&csv, 0, col).unwrap();
        let p = crg.profile(v).unwrap();
        assert_eq!(track.len(), p.len());
        for (a, b) in p.z().iter().zip(track.z()) {
            assert!((a - b).abs() <= 1e-6, "v = {v}: crg {a} vs csv {b}");
        }
    }
}

/// The real files survive no text-mode corruption: inserting or deleting one byte of the
/// binary payload (what a LF <-> CRLF conversion does at each 0x0A / 0x0D byte) is an error
/// naming a byte offset, never a silently shifted road.
#[test]
fn corrupted_copies_are_rejected() {
    let Some(dir) = data_dir() else { return };
    for file in [
        "krc/detrended_rms_course_2in.crg",
        "belgian_block/belgian_block.crg",
    ] {
        let bytes = std::fs::read(dir.join(file)).unwrap();
        let sep = bytes.windows(5).position(|w| w == b"\n$$$$").unwrap();
        let data = sep + 1 + bytes[sep + 1..].iter().position(|&b| b == b'\n').unwrap() + 1;
        for at in [data + 7, data + (bytes.len() - data) / 2] {
            let mut ins = bytes.clone();
            ins.insert(at, b'\r');
            let mut del = bytes.clone();
            del.remove(at);
            for (what, b) in [("insert", ins), ("delete", del)] {
                let e = parse_opencrg(&b).unwrap_err().to_string();
                assert!(e.contains("byte offset"), "{file} {what} at {at}: {e}");
            }
        }
        let e = parse_opencrg(&bytes[..bytes.len() - 1000])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("truncated") && e.contains("byte offset"),
            "{file}: {e}"
        );
    }
}
