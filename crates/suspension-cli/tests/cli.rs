//! End-to-end tests of the `suspension` binary: configs in, files out, errors located.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_suspension"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("suspension-cli-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// `suspension run --out OUT CFG` (with `--fresh` if asked), which must succeed; returns
/// its stderr (the progress log).
fn run(cfg: &Path, out: &Path, fresh: bool) -> String {
    let mut c = bin();
    c.arg("run").arg("--out").arg(out).arg(cfg);
    if fresh {
        c.arg("--fresh");
    }
    let o = c.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `suspension validate CFG`, which must fail with exit code 2 (bad configuration); returns
/// its stderr (the error report).
fn invalid(cfg: &Path) -> String {
    let out = bin().arg("validate").arg(cfg).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn read_json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

#[test]
fn unknown_key_names_file_line_and_key() {
    let d = scratch("unknown-key");
    let cfg = write(
        &d,
        "bad.toml",
        "[[experiment]]\nname = \"a\"\nkind = \"road\"\n\n[experiment.road]\nclass = \"D\"\nlenght_m = 100.0\n",
    );
    let err = invalid(&cfg);
    assert!(err.contains("bad.toml:7:1"), "{err}");
    assert!(err.contains("experiment.road.lenght_m"), "{err}");
    assert!(err.contains("unknown field"), "{err}");
}

#[test]
fn non_physical_value_and_duplicate_name_are_both_reported() {
    let d = scratch("semantic");
    let cfg = write(
        &d,
        "bad.toml",
        "[[experiment]]\nname = \"a\"\nkind = \"road\"\n[experiment.road]\nspacing_m = -0.05\n\n\
         [[experiment]]\nname = \"a\"\nkind = \"quarter-car\"\n[experiment.road]\n",
    );
    let err = invalid(&cfg);
    assert!(
        err.contains("bad.toml:5: experiment `a`, key `road.spacing_m`"),
        "{err}"
    );
    assert!(err.contains("duplicate name"), "{err}");
    assert!(
        err.contains("[experiment.road] given, but kind = \"quarter-car\""),
        "{err}"
    );
}

#[test]
fn malformed_toml_and_missing_file_are_errors() {
    let d = scratch("malformed");
    let cfg = write(
        &d,
        "bad.toml",
        "[[experiment]]\nname = \"a\nkind = \"road\"\n",
    );
    let out = bin()
        .arg("validate")
        .arg(&cfg)
        .arg(d.join("missing.toml"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.toml:2:"), "{err}");
    assert!(err.contains("missing.toml: cannot read"), "{err}");
    assert!(err.contains("2 errors found"), "{err}");
}

/// The same config twice gives the same summary.json, whatever --jobs.
#[test]
fn reruns_are_deterministic_across_thread_counts() {
    let d = scratch("determinism");
    let cfg = write(
        &d,
        "c.toml",
        "[[experiment]]\nname = \"road\"\nkind = \"road\"\n[experiment.road]\nlength_m = 500.0\n\n\
         [[experiment]]\nname = \"opt\"\nkind = \"optimise\"\n[experiment.optimise]\nproblem = \"zdt2\"\n\
         reference_front_dir = \"nowhere\"\n[experiment.optimise.nsga2]\npopulation_size = 20\nmax_generations = 15\n",
    );
    let mut summaries = Vec::new();
    for jobs in ["1", "2"] {
        let out_dir = d.join(format!("out{jobs}"));
        let out = bin()
            .args(["run", "--fresh", "--jobs", jobs, "--out"])
            .arg(&out_dir)
            .arg(&cfg)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        summaries.push((
            std::fs::read_to_string(out_dir.join("road/summary.json")).unwrap(),
            std::fs::read_to_string(out_dir.join("opt/summary.json")).unwrap(),
        ));
        for f in [
            "road/psd.svg",
            "road/psd.csv",
            "road/config.resolved.toml",
            "opt/front.csv",
            "opt/checkpoint.json",
        ] {
            assert!(out_dir.join(f).is_file(), "{f} missing");
        }
    }
    assert_eq!(summaries[0], summaries[1]);
    let road = read_json(&d.join("out1/road/summary.json"));
    assert_eq!(road["iso_class"], "D");
    assert!(road["igd"].is_null());
}

/// A run interrupted after generation 6 and resumed gives the uninterrupted result.
#[test]
fn optimise_resumes_to_the_uninterrupted_result() {
    let d = scratch("resume");
    let body = |gens: usize| {
        format!(
            "[[experiment]]\nname = \"opt\"\nkind = \"optimise\"\n[experiment.optimise]\nproblem = \"zdt1\"\n\
             reference_front_dir = \"nowhere\"\n[experiment.optimise.nsga2]\npopulation_size = 24\nseed = 7\nmax_generations = {gens}\n"
        )
    };
    let full = write(&d, "full.toml", &body(20));
    let short = write(&d, "short.toml", &body(6));
    run(&full, &d.join("a"), true);
    run(&short, &d.join("b"), true);
    let log = run(&full, &d.join("b"), false);
    assert!(
        log.contains("resumed from the checkpoint of generation 6"),
        "{log}"
    );
    for f in ["opt/summary.json", "opt/front.csv", "opt/population.csv"] {
        assert_eq!(
            std::fs::read_to_string(d.join("a").join(f)).unwrap(),
            std::fs::read_to_string(d.join("b").join(f)).unwrap(),
            "{f} differs after resume"
        );
    }
}

#[test]
fn quickstart_is_valid() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    // every config shipped in configs/ must validate on its own, and all of them together
    // (`suspension validate configs/*.toml`: experiment names are unique across configs/,
    // issue 15)
    let mut files: Vec<PathBuf> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 10, "configs/ has {} configs", files.len());
    // the Sufni config reads ../shared/data (validate checks that input files exist)
    if workspace_tests::shared_data(env!("CARGO_MANIFEST_DIR"), "sufni_sst").is_none() {
        files.retain(|f| !f.ends_with("sufni-sst.toml"));
    }
    let all = bin().arg("validate").args(&files).output().unwrap();
    assert!(
        all.status.success(),
        "{}",
        String::from_utf8_lossy(&all.stderr)
    );
    for f in files {
        let out = bin().arg("validate").arg(&f).output().unwrap();
        assert!(
            out.status.success(),
            "{}: {}",
            f.display(),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

/// `suspension validate configs/*.toml | head -1`: standard output is a pipe whose reader
/// has gone. The listing ends quietly with success, where `println!` panicked (exit 101,
/// "failed printing to stdout"). The read end is closed before the child starts, so its
/// first write fails for sure.
#[test]
fn validate_into_a_closed_pipe_ends_quietly() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = bin()
        .arg("validate")
        .arg(root.join("quickstart.toml"))
        .stdout(writer)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{:?}: {stderr}", out.status);
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// A CSV log of a sinusoidal travel x = 0.05 + 0.04 sin(2 pi t) at 1000 Hz: the velocity
/// v = 0.04 (2 pi) cos(2 pi t) has quantiles F(v) = 1 - acos(v / V)/pi, so the knee
/// velocities (0.25 and 0.75 quantiles, thesis 5.2.2) are -+ V/sqrt(2) = -+0.17772 m/s.
/// Tolerance 0.5 %: the differentiator's passband error is 7.6e-4 and the sample
/// quantile of 10 full periods is exact to ~1e-3.
#[test]
fn telemetry_kind_on_a_csv_log_gives_the_closed_form_knees() {
    let d = scratch("telemetry-csv");
    let mut csv = String::from("time [s],front [m]\n");
    for i in 0..10_000 {
        let t = i as f64 / 1000.0;
        csv.push_str(&format!(
            "{t},{}\n",
            0.05 + 0.04 * (std::f64::consts::TAU * t).sin()
        ));
    }
    write(&d, "log.csv", &csv);
    let cfg = write(
        &d,
        "t.toml",
        "[[experiment]]\nname = \"t\"\nkind = \"telemetry\"\n[experiment.telemetry]\nformat = \"csv\"\n\
         file = \"log.csv\"\nsuspensions = [{ name = \"front\", travel_channel = \"front\", stroke_m = 0.1 }]\n\
         [experiment.telemetry.csv]\ntime_column = \"time [s]\"\n\
         channels = [{ name = \"front\", column = \"front [m]\", unit = \"m\", scale = 1.0 }]\n",
    );
    let out = bin()
        .arg("run")
        .arg("--out")
        .arg(d.join("out"))
        .arg(&cfg)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = read_json(&d.join("out/t/summary.json"));
    assert_eq!(s["records"], 10_000);
    assert_eq!(s["sample_rate_hz"], 1000.0);
    let knees = &s["suspensions"]["front"]["knee_velocities_m_s"];
    let v = 0.04 * std::f64::consts::TAU / 2f64.sqrt();
    let (r, c) = (knees[0].as_f64().unwrap(), knees[1].as_f64().unwrap());
    assert!(
        (r + v).abs() < 5e-3 * v && (c - v).abs() < 5e-3 * v,
        "{knees} vs {v}"
    );
    assert_eq!(s["suspensions"]["front"]["bottom_outs"], 0);
}

/// Issue 21 through the CLI on a CSV sine log: `range_s`, `files` with `comparison.csv`,
/// `kind = "convert"`, and the bad inputs of the issue with clear errors (a range beyond the
/// log, a missing end, travel beyond the stroke; with the shared data, a leverage table
/// short of the shock stroke).
#[test]
fn telemetry_range_files_convert_and_bad_input() {
    let d = scratch("telemetry-issue21");
    let mut csv = String::from("time [s],front [m]\n");
    for i in 0..10_000 {
        let t = i as f64 / 1000.0;
        csv.push_str(&format!(
            "{t},{}\n",
            0.05 - 0.04 * (std::f64::consts::TAU * t).cos()
        ));
    }
    write(&d, "log.csv", &csv);
    write(&d, "log2.csv", &csv);
    let csv_table = "[experiment.telemetry.csv]\ntime_column = \"time [s]\"\n\
         channels = [{ name = \"front\", column = \"front [m]\", unit = \"m\", scale = 1.0 }]\n";
    let cfg = |name: &str, body: &str| {
        write(
            &d,
            &format!("{name}.toml"),
            &format!(
                "[[experiment]]\nname = \"{name}\"\nkind = \"telemetry\"\n[experiment.telemetry]\n\
                 format = \"csv\"\n{body}\n{csv_table}"
            ),
        )
    };
    let sus = |ch: &str, stroke: f64| {
        format!(
            "suspensions = [{{ name = \"front\", travel_channel = \"{ch}\", stroke_m = {stroke} }}]"
        )
    };
    let fails = |path: &Path| {
        let out = bin()
            .arg("run")
            .arg("--out")
            .arg(d.join("out"))
            .arg(path)
            .output()
            .unwrap();
        assert!(!out.status.success());
        String::from_utf8_lossy(&out.stderr).to_string()
    };
    // range_s: the analysed span and the strokes inside it (2..8 s of a 1 Hz sine: 6 + 6).
    let c = cfg(
        "range",
        &format!(
            "file = \"log.csv\"\n{}\nrange_s = [2.0, 8.0]",
            sus("front", 0.1)
        ),
    );
    run(&c, &d.join("out"), true);
    let s = read_json(&d.join("out/range/summary.json"));
    assert_eq!(s["analysed_s"], serde_json::json!([2.0, 8.0]));
    let st = &s["suspensions"]["front"]["strokes"];
    assert_eq!(
        (st["compressions"].as_u64(), st["rebounds"].as_u64()),
        (Some(6), Some(6)),
        "{st}"
    );
    // The spectrum's peak at the sine's 1 Hz, to one bin (Welch of the riding span).
    let sp = &s["suspensions"]["front"]["spectrum"];
    let (peak, res) = (
        sp["peak_hz"].as_f64().unwrap(),
        sp["resolution_hz"].as_f64().unwrap(),
    );
    assert!((peak - 1.0).abs() <= res, "{sp}");
    // the full-rate series as Parquet by default (issue 21 item 4; pyarrow reads the
    // writer's files in telemetry's tests), CSV with `timeseries_format = "csv"` below
    let pq = std::fs::read(d.join("out/range/timeseries.parquet")).unwrap();
    assert!(pq.starts_with(b"PAR1") && pq.ends_with(b"PAR1"));
    assert!(!d.join("out/range/timeseries.csv").exists());
    assert!(d.join("out/range/telemetry.mcap").is_file());
    // telemetry.mcap at the content rate by default (issue 21, "Speed"): every 5th sample
    // of the 1 kHz log (5 x the 40 Hz stop edge), the travel as single precision floats;
    // `mcap_rate_hz = "full"` every sample, as timeseries.csv has them.
    assert_eq!(s["mcap_rate_hz"], 200.0);
    let travel = |i: usize| {
        let t = i as f64 / 1000.0;
        f64::from((0.05 - 0.04 * (std::f64::consts::TAU * t).cos()) as f32)
    };
    let m = telemetry::mcap_log::read_mcap_file(&d.join("out/range/telemetry.mcap")).unwrap();
    assert_eq!((m.sample_rate_hz(), m.len()), (200.0, 1200));
    let x = m.samples("suspension/front_travel").unwrap();
    assert!((0..1200).all(|j| x[j] == travel(2000 + 5 * j)));
    let c = cfg(
        "full",
        &format!(
            "file = \"log.csv\"\n{}\nrange_s = [2.0, 8.0]\nmcap_rate_hz = \"full\"\ntimeseries_format = \"csv\"",
            sus("front", 0.1)
        ),
    );
    run(&c, &d.join("out"), true);
    let full = telemetry::mcap_log::read_mcap_file(&d.join("out/full/telemetry.mcap")).unwrap();
    assert_eq!((full.sample_rate_hz(), full.len()), (1000.0, 6000));
    assert_eq!(full.start_time_ns(), m.start_time_ns());
    let x = full.samples("suspension/front_travel").unwrap();
    assert!((0..6000).all(|j| x[j] == travel(2000 + j)));
    let rows = std::fs::read_to_string(d.join("out/full/timeseries.csv")).unwrap();
    assert_eq!(rows.lines().count(), 6001);
    assert!(rows.starts_with("time_s,front_travel_mm,front_velocity_m_s,idle,airtime\n2.000,"));
    let c = cfg(
        "r300",
        &format!(
            "file = \"log.csv\"\n{}\nmcap_rate_hz = 300",
            sus("front", 0.1)
        ),
    );
    let err = fails(&c);
    assert!(
        err.contains("mcap_rate_hz") && err.contains("does not divide"),
        "{err}"
    );
    // files: one sub-folder per label and the comparison.
    let c = cfg(
        "two",
        &format!(
            "files = [{{ file = \"log.csv\", label = \"before\" }}, {{ file = \"log2.csv\", label = \"after\" }}]\n{}",
            sus("front", 0.1)
        ),
    );
    run(&c, &d.join("out"), true);
    let cmp = std::fs::read_to_string(d.join("out/two/comparison.csv")).unwrap();
    assert!(
        cmp.starts_with("statistic,before,after,change,change_pct"),
        "{cmp}"
    );
    assert!(cmp.contains("suspensions.front.dynamic_sag_pct,"), "{cmp}");
    assert!(d.join("out/two/after/travel_histogram.svg").is_file());
    assert!(d.join("out/two/comparison_balance.svg").is_file());
    assert!(d.join("out/two/comparison_travel_histogram.svg").is_file());
    // Bad input.
    let e = fails(&cfg(
        "beyond",
        &format!(
            "file = \"log.csv\"\n{}\nrange_s = [2.0, 20.0]",
            sus("front", 0.1)
        ),
    ));
    assert!(
        e.contains("range_s = [2, 20]") && e.contains("lasts 10"),
        "{e}"
    );
    let e = fails(&cfg(
        "missing",
        &format!("file = \"log.csv\"\n{}", sus("rear", 0.1)),
    ));
    assert!(
        e.contains("suspension `front`") && e.contains("rear"),
        "{e}"
    );
    let e = fails(&cfg(
        "over",
        &format!("file = \"log.csv\"\n{}", sus("front", 0.08)),
    ));
    assert!(e.contains("outside [0, 0.08] m"), "{e}");
    // convert: the CSV as MCAP, read back with telemetry's reader.
    let conv = write(
        &d,
        "conv.toml",
        &format!(
            "[[experiment]]\nname = \"conv\"\nkind = \"convert\"\n[experiment.convert]\nformat = \"csv\"\n\
             file = \"log.csv\"\n{}",
            csv_table.replace("telemetry", "convert")
        ),
    );
    run(&conv, &d.join("out"), true);
    let log = telemetry::mcap_log::read_mcap_file(&d.join("out/conv/log.mcap")).unwrap();
    assert_eq!(log.len(), 10_000);
    assert_eq!(log.channels()[0].unit, "m");
    // A leverage table short of the shock stroke (the shared Sufni setup with an 80 mm shock).
    if let Some(data) = workspace_tests::shared_data(env!("CARGO_MANIFEST_DIR"), "sufni_sst") {
        let c = write(
            &d,
            "lev.toml",
            &format!(
                "[[experiment]]\nname = \"lev\"\nkind = \"telemetry\"\n[experiment.telemetry]\n\
                 file = \"{0}/00647.SST\"\n[experiment.telemetry.sufni]\nhead_angle_deg = 63.5\n\
                 fork_stroke_mm = 180.0\nshock_stroke_mm = 80.0\nleverage_ratio_file = \"{0}/linkage_dashboard.txt\"\n\
                 front = {{ method = \"as5600-isosceles-triangle\", arm_mm = 134.9375, max_mm = 234.15625 }}\n\
                 rear = {{ method = \"as5600-triangle\", arm1_mm = 98.9, arm2_mm = 202.8, max_mm = 230.0 }}\n",
                data.display()
            ),
        );
        let e = fails(&c);
        assert!(
            e.contains("covers shock travel up to") && e.contains("80.0 mm"),
            "{e}"
        );
    }
}

/// The real Sufni recordings (skipped when ../shared/data is absent): record counts and
/// durations of `../shared/data/README.md`.
#[test]
fn telemetry_kind_on_the_real_sst_files() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    if workspace_tests::shared_data(env!("CARGO_MANIFEST_DIR"), "sufni_sst/00642.SST").is_none() {
        return;
    }
    let d = scratch("sst");
    let out = bin()
        .arg("run")
        .arg("--out")
        .arg(&d)
        .arg(root.join("configs/sufni-sst.toml"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for (f, records) in [
        ("00642", 103318),
        ("00643", 103886),
        ("00647", 54035),
        ("00648", 53066),
        ("00649", 76399),
    ] {
        let s = read_json(&d.join(format!("sst-{f}/summary.json")));
        assert_eq!(s["records"], records, "{f}");
        assert_eq!(
            s["duration_s"].as_f64().unwrap(),
            records as f64 / 1000.0,
            "{f}"
        );
        for sus in ["front", "rear"] {
            let k = &s["suspensions"][sus]["knee_velocities_m_s"];
            assert!(
                k[0].as_f64().unwrap() < 0.0 && k[1].as_f64().unwrap() > 0.0,
                "{f} {sus} {k}"
            );
        }
    }
}

/// A CSV log of the minimal sensor set (thesis Table 3.3.6) for a bike at rest, level,
/// with one column in degrees; `extra` replaces the channel map.
fn estimate_setup(name: &str, channels: &str) -> (PathBuf, PathBuf) {
    let d = scratch(name);
    let g = 9.81f64;
    let eps = 0.40f64;
    let mut csv = String::from(
        "time [s],pitch [deg],speed [m/s],a7 [m/s^2],a8 [m/s^2],a10 [m/s^2],a11 [m/s^2]\n",
    );
    for i in 0..3200 {
        let t = i as f64 / 1600.0;
        csv.push_str(&format!(
            "{t},0,0,{},{},{},{}\n",
            -g * eps.cos(),
            -g * eps.cos(),
            -g * 0.35f64.cos(),
            -g * 0.35f64.cos()
        ));
    }
    write(&d, "log.csv", &csv);
    let cfg = write(
        &d,
        "e.toml",
        &format!(
            "[[experiment]]\nname = \"e\"\nkind = \"estimate\"\n[experiment.estimate]\nformat = \"csv\"\n\
             file = \"log.csv\"\nexpected_rate_hz = 1600.0\n[experiment.estimate.preprocess]\nset = \"minimal\"\n\
             static_compression = [0.09, 0.09]\n[experiment.estimate.csv]\ntime_column = \"time [s]\"\n{channels}",
        ),
    );
    (d, cfg)
}

const ESTIMATE_CSV_CHANNELS: &str = "channels = [\
    { name = \"pitch\", column = \"pitch [deg]\", unit = \"deg\" },\
    { name = \"speed\", column = \"speed [m/s]\", unit = \"m/s\" },\
    { name = \"a7_head_fork\", column = \"a7 [m/s^2]\", unit = \"m/s^2\" },\
    { name = \"a8_axle_fork\", column = \"a8 [m/s^2]\", unit = \"m/s^2\" },\
    { name = \"a10_shock_upper\", column = \"a10 [m/s^2]\", unit = \"m/s^2\" },\
    { name = \"a11_shock_lower\", column = \"a11 [m/s^2]\", unit = \"m/s^2\" }]\n";

/// `kind = "estimate"` on a CSV log of a bike at rest: every output is written and the
/// summary carries the issue's keys; at rest nothing detaches and the total normal force
/// is constant, so its rms8 equals the sum of the (constant) wheel loads.
#[test]
fn estimate_kind_on_a_csv_log() {
    let (d, cfg) = estimate_setup(
        "estimate-csv",
        &format!(
            "{ESTIMATE_CSV_CHANNELS}[experiment.estimate.channels]\ngamma2 = {{ channel = \"pitch\", unit = \"deg\" }}\n\
             v3 = {{ channel = \"speed\", unit = \"m/s\" }}\n"
        ),
    );
    let out = bin()
        .arg("run")
        .arg("--out")
        .arg(d.join("out"))
        .arg(&cfg)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = read_json(&d.join("out/e/summary.json"));
    for key in [
        "rms4_accel_m_s2",
        "rms8_normal_n",
        "detachments",
        "flying_time_s",
    ] {
        assert!(!s[key].is_null(), "{key} missing: {s}");
    }
    assert_eq!(s["detachments"]["front"], 0);
    assert_eq!(s["flying_time_s"]["rear"], 0.0);
    let (f, r, t) = (
        s["rms8_normal_n"]["front"].as_f64().unwrap(),
        s["rms8_normal_n"]["rear"].as_f64().unwrap(),
        s["rms8_normal_n"]["total"].as_f64().unwrap(),
    );
    assert!((f + r - t).abs() < 1e-6 * t && t > 500.0, "{f} {r} {t}");
    for file in ["estimate.mcap", "estimate.csv", "forces.svg"] {
        assert!(d.join("out/e").join(file).exists(), "{file}");
    }
}

/// Bad input: a sensor of the set without a channel, and a unit that does not match the
/// log's, are errors naming the sensor, the channel and the units.
#[test]
fn estimate_kind_reports_missing_channels_and_wrong_units() {
    let (d, cfg) = estimate_setup("estimate-missing", ESTIMATE_CSV_CHANNELS);
    let out = bin()
        .arg("run")
        .arg("--out")
        .arg(d.join("out"))
        .arg(&cfg)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("sensor gamma2") && err.contains("not in the log"),
        "{err}"
    );
    let (d, cfg) = estimate_setup(
        "estimate-unit",
        &format!(
            "{ESTIMATE_CSV_CHANNELS}[experiment.estimate.channels]\ngamma2 = {{ channel = \"pitch\", unit = \"rad\" }}\n\
             v3 = {{ channel = \"speed\", unit = \"m/s\" }}\n"
        ),
    );
    let out = bin()
        .arg("run")
        .arg("--out")
        .arg(d.join("out"))
        .arg(&cfg)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("logged in `deg`") && err.contains("says `rad`"),
        "{err}"
    );
}

/// `[experiment.estimate.estimator] contact` reaches the estimator: the braking-zone fixture
/// estimated with `z3` (the default, thesis 3.1.1) and with `ground-line` gives the same
/// summary for `z3` as without the key and another one for `ground-line` (the contact point
/// moves the split of the braking force and the normal forces); an unknown model is an error
/// naming the key, its line and both variants.
#[test]
fn estimate_contact_model_is_read_and_checked() {
    let d = scratch("estimate-contact");
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/laps/braking.mcap");
    let cfg = |name: &str, contact: Option<&str>| {
        let key = contact
            .map(|c| format!("[experiment.estimate.estimator]\ncontact = \"{c}\"\n"))
            .unwrap_or_default();
        write(
            &d,
            &format!("{name}.toml"),
            &format!(
                "[[experiment]]\nname = \"{name}\"\nkind = \"estimate\"\n[experiment.estimate]\n\
                 file = {:?}\n{key}",
                file.display().to_string()
            ),
        )
    };
    let mut rms8 = Vec::new();
    for (name, contact) in [
        ("default", None),
        ("z3", Some("z3")),
        ("ground-line", Some("ground-line")),
    ] {
        run(&cfg(name, contact), &d.join("out"), false);
        let s = read_json(&d.join(format!("out/{name}/summary.json")));
        rms8.push(s["rms8_normal_n"]["front"].as_f64().unwrap());
    }
    assert_eq!(rms8[0], rms8[1], "{rms8:?}");
    assert!((rms8[2] - rms8[0]).abs() > 1e-3 * rms8[0], "{rms8:?}");
    let bad = cfg("bad", Some("vertical"));
    let err = invalid(&bad);
    assert!(
        err.contains("bad.toml:7") && err.contains("experiment.estimate.estimator.contact"),
        "{err}"
    );
    assert!(
        err.contains("unknown variant `vertical`, expected `z3` or `ground-line`"),
        "{err}"
    );
}

/// `mcap_encoding` and `mcap_precision` of the estimate (issue 16): protobuf at single
/// precision by default, JSON or double on request; all read back to the same forces within
/// the f32 bound, and config.resolved.toml names the keys only when they are not the default.
#[test]
fn estimate_mcap_encoding_and_precision() {
    let d = scratch("estimate-mcap-encoding");
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/laps/jump.mcap");
    let cfg = |name: &str, keys: &str| {
        write(
            &d,
            &format!("{name}.toml"),
            &format!(
                "[[experiment]]\nname = \"{name}\"\nkind = \"estimate\"\n[experiment.estimate]\n\
                 file = {:?}\n{keys}",
                file.display().to_string()
            ),
        )
    };
    let mut logs = Vec::new();
    for (name, keys, encoding) in [
        ("default", "", "protobuf"),
        ("json", "mcap_encoding = \"json\"\n", "json"),
        ("double", "mcap_precision = \"double\"\n", "protobuf"),
    ] {
        run(&cfg(name, keys), &d.join("out"), false);
        let path = d.join(format!("out/{name}/estimate.mcap"));
        let bytes = std::fs::read(&path).unwrap();
        // the schema and channel records name the encoding (`protobuf` or `jsonschema`)
        let has = |word: &[u8]| bytes.windows(word.len()).any(|w| w == word);
        assert_eq!(has(b"protobuf"), encoding == "protobuf", "{name}");
        assert_eq!(has(b"jsonschema"), encoding == "json", "{name}");
        let resolved =
            std::fs::read_to_string(d.join(format!("out/{name}/config.resolved.toml"))).unwrap();
        assert_eq!(
            resolved.contains("mcap_"),
            !keys.is_empty(),
            "{name}: {resolved}"
        );
        logs.push(telemetry::mcap_log::read_mcap_file(&path).unwrap());
    }
    let exact = logs[2].samples("estimate/N_f").unwrap();
    for log in &logs[..2] {
        for (x, y) in log.samples("estimate/N_f").unwrap().iter().zip(exact) {
            assert!((x - y).abs() <= y.abs() * 2f64.powi(-23), "{x} {y}");
        }
    }
    let err = invalid(&cfg("bad", "mcap_encoding = \"cbor\"\n"));
    assert!(err.contains("experiment.estimate.mcap_encoding"), "{err}");

    // `mcap_rate_hz`: `auto` (the default above) keeps every 8th sample of the 1600 Hz log
    // (5 x the 40 Hz stop edge: 200 Hz), `full` every sample, 400 every 4th; each stored
    // sample is the full-rate one, and a rate that does not divide the log's is refused
    let mut by_rate = Vec::new();
    for (name, keys) in [
        (
            "full",
            "mcap_rate_hz = \"full\"\nmcap_precision = \"double\"\n",
        ),
        ("r400", "mcap_rate_hz = 400\nmcap_precision = \"double\"\n"),
    ] {
        run(&cfg(name, keys), &d.join("out"), false);
        let path = d.join(format!("out/{name}/estimate.mcap"));
        by_rate.push(telemetry::mcap_log::read_mcap_file(&path).unwrap());
    }
    let full = by_rate[0].samples("estimate/N_f").unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/full/summary.json")).unwrap())
            .unwrap();
    assert_eq!(full.len() as u64, summary["records"].as_u64().unwrap());
    assert_eq!(by_rate[0].sample_rate_hz(), 1600.0);
    assert_eq!(logs[2].sample_rate_hz(), 200.0);
    assert_eq!(by_rate[1].sample_rate_hz(), 400.0);
    assert_eq!(summary["mcap_rate_hz"], 1600.0);
    for (log, k) in [(&logs[2], 8), (&by_rate[1], 4)] {
        let x = log.samples("estimate/N_f").unwrap();
        assert_eq!(x.len(), full.len().div_ceil(k));
        assert!(x.iter().zip(full.iter().step_by(k)).all(|(a, b)| a == b));
        assert_eq!(log.start_time_ns(), by_rate[0].start_time_ns());
    }
    let o = bin()
        .arg("run")
        .arg("--out")
        .arg(d.join("out"))
        .arg(cfg("r300", "mcap_rate_hz = 300\n"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("mcap_rate_hz") && err.contains("does not divide"),
        "{err}"
    );
    let err = invalid(&cfg("neg", "mcap_rate_hz = -5\n"));
    assert!(err.contains("estimate.mcap_rate_hz"), "{err}");
}

#[test]
fn virtual_experiment_writes_an_mcap_that_reads_back_with_sensors_and_truth() {
    // a short thesis test 1 (rear braking from t = 1 s) with typical sensor noise: the MCAP
    // file reads back with telemetry's reader, the truth carries the rider's and bike's weight
    // at the start, the summary names the status, and a rerun gives identical bytes
    let d = scratch("virtual");
    let cfg = write(
        &d,
        "v.toml",
        "[[experiment]]\nname = \"v\"\nkind = \"virtual-experiment\"\n\
         [experiment.virtual-experiment]\nscenario = \"thesis-test-1\"\nduration_s = 1.5\n\
         settle_s = 1.0\n[experiment.virtual-experiment.sensors]\ntypical_noise = true\nseed = 3\n",
    );
    let out1 = d.join("out1");
    let out2 = d.join("out2");
    for o in [&out1, &out2] {
        let r = bin()
            .arg("run")
            .arg(&cfg)
            .arg("--out")
            .arg(o)
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
    let mcap = out1.join("v/virtual.mcap");
    assert_eq!(
        std::fs::read(&mcap).unwrap(),
        std::fs::read(out2.join("v/virtual.mcap")).unwrap()
    );
    let log = telemetry::mcap_log::read_mcap_file(&mcap).unwrap();
    assert_eq!(log.sample_rate_hz(), 1600.0);
    assert_eq!(log.len(), 2401); // 1.5 s at 1600 Hz, both ends
    let n_f = log.samples("truth/N_f").unwrap();
    let n_r = log.samples("truth/N_r").unwrap();
    // Table 3.2.2: (111 + 75) kg * 9.81, settled for 1 s (bound 1 %)
    let w = 186.0 * 9.81;
    assert!(
        ((n_f[0] + n_r[0]) / w - 1.0).abs() < 0.01,
        "{}",
        n_f[0] + n_r[0]
    );
    // the z_3 accelerometers read about -g (specific force) with 0.05 m/s^2 noise
    let a1 = log.samples("sensors/a1_seat_z").unwrap();
    let mean = a1[..1000].iter().sum::<f64>() / 1000.0;
    assert!((mean + 9.81).abs() < 0.05, "{mean}");
    // GPS at 10 Hz: held for 160 samples
    let v3 = log.samples("sensors/v3_gps_speed").unwrap();
    assert_eq!(v3[0], v3[159]);
    assert!(log.samples("truth/B_r").unwrap()[2200] > 300.0);
    let s = read_json(&out1.join("v/summary.json"));
    assert_eq!(s["status"], "finished");
    assert_eq!(s["samples"], 2401);
    assert!(out1.join("v/truth.csv").exists() && out1.join("v/forces.svg").exists());
}

#[test]
fn virtual_experiment_settings_errors_name_the_key() {
    let d = scratch("virtual-bad");
    let cfg = write(
        &d,
        "bad.toml",
        "[[experiment]]\nname = \"v\"\nkind = \"virtual-experiment\"\n\
         [experiment.virtual-experiment]\nscenario = \"custom\"\ncontrol = \"speed\"\n\
         [experiment.virtual-experiment.speed]\nfront_share = 1.5\n",
    );
    let err = invalid(&cfg);
    assert!(err.contains("virtual-experiment.speed"), "{err}");
    assert!(err.contains("front_share"), "{err}");
}

#[test]
fn fixture_laps_read_back_with_their_channels() {
    // fixtures/laps/*.mcap (issue 6): every file opens with telemetry's reader at 1600 Hz and
    // carries the 13 sensors and the minimal truth documented in fixtures/laps/README.md
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/laps");
    for (name, seconds) in [
        ("jump", 3.0),
        ("whoops", 4.0),
        ("braking", 3.5),
        ("acceleration", 3.0),
        ("lap", 10.0),
    ] {
        let log = telemetry::mcap_log::read_mcap_file(&dir.join(format!("{name}.mcap"))).unwrap();
        assert_eq!(log.sample_rate_hz(), 1600.0, "{name}");
        assert_eq!(log.len(), (seconds * 1600.0) as usize + 1, "{name}");
        for ch in [
            "sensors/a1_seat_z",
            "sensors/gamma2_pitch",
            "sensors/v3_gps_speed",
            "sensors/a4_head_z",
            "sensors/a5_tail_z",
            "sensors/l6_fork_travel",
            "sensors/a7_head_fork",
            "sensors/a8_axle_fork",
            "sensors/l9_shock_travel",
            "sensors/a10_shock_upper",
            "sensors/a11_shock_lower",
            "sensors/w12_front_wheel",
            "sensors/w13_rear_wheel",
            "truth/N_f",
            "truth/N_r",
            "truth/B_f",
            "truth/B_r",
            "truth/D_r",
            "truth/L_x",
            "truth/L_z",
            "truth/A_x",
            "truth/A_z",
            "truth/S_f",
            "truth/T_r",
        ] {
            assert!(log.channel(ch).is_some(), "{name}: {ch}");
        }
        assert_eq!(log.channels().len(), 24, "{name}");
    }
}

/// Flattens the numbers of a JSON value into `prefix.key` paths.
fn flatten_numbers(v: &serde_json::Value, prefix: &str, out: &mut Vec<(String, f64)>) {
    match v {
        serde_json::Value::Number(n) => out.push((prefix.to_string(), n.as_f64().unwrap())),
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten_numbers(x, &p, out);
            }
        }
        _ => {}
    }
}

/// The fixture laps of `fixtures/laps/` through `kind = "estimate"` (redundant set,
/// defaults, forces decimated to 10 Hz), against the goldens in `fixtures/laps/golden/`:
/// every number of the lap summary and every sample of the decimated force traces. The
/// estimator is deterministic (no threads, no randomness), so the tolerance only covers
/// floating-point differences between platforms and compilers (fused multiply-add,
/// libm): 1e-6 relative plus 1e-6 N (or s, m/s^2) absolute. A failure lists every number
/// that moved, golden against now. Re-mint after an intended change with
/// `ESTIMATE_GOLDEN_MINT=1 cargo test -p suspension-cli --test cli fixture_laps_match_their_goldens`
/// and review the diff of `fixtures/laps/golden/`.
#[test]
fn fixture_laps_match_their_goldens() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/laps");
    let mint = std::env::var_os("ESTIMATE_GOLDEN_MINT").is_some();
    let d = scratch("estimate-golden");
    let mut failures = Vec::new();
    for lap in ["jump", "whoops", "braking", "acceleration", "lap"] {
        let file = root.join(format!("{lap}.mcap"));
        assert!(file.exists(), "fixture {} missing", file.display());
        let cfg = write(
            &d,
            &format!("{lap}.toml"),
            &format!(
                "[[experiment]]\nname = \"{lap}\"\nkind = \"estimate\"\n[experiment.estimate]\n\
                 file = {:?}\ndecimate = 160\n",
                file.display().to_string()
            ),
        );
        let out = bin()
            .arg("run")
            .arg("--out")
            .arg(d.join("out"))
            .arg(&cfg)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{lap}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut summary = read_json(&d.join(format!("out/{lap}/summary.json")));
        summary.as_object_mut().unwrap().remove("file");
        let csv = std::fs::read_to_string(d.join(format!("out/{lap}/estimate.csv"))).unwrap();
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        let mut trace = serde_json::Map::new();
        for (j, h) in header.iter().enumerate() {
            if *h == "time_s" || h.ends_with("_N") && !h.starts_with("simple_") {
                trace.insert(h.to_string(), rows.iter().map(|r| r[j]).collect());
            }
        }
        let now = serde_json::json!({ "summary": summary, "trace": trace });
        let golden_path = root.join(format!("golden/{lap}.json"));
        if mint {
            std::fs::create_dir_all(root.join("golden")).unwrap();
            std::fs::write(
                &golden_path,
                serde_json::to_string_pretty(&now).unwrap() + "\n",
            )
            .unwrap();
            continue;
        }
        let golden: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&golden_path).unwrap_or_else(|e| {
                panic!(
                    "{}: {e} (mint with ESTIMATE_GOLDEN_MINT=1)",
                    golden_path.display()
                )
            }))
            .unwrap();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        flatten_numbers(&golden["summary"], "summary", &mut a);
        flatten_numbers(&now["summary"], "summary", &mut b);
        for (k, v) in golden["trace"].as_object().unwrap() {
            for (i, x) in v.as_array().unwrap().iter().enumerate() {
                a.push((format!("trace.{k}[{i}]"), x.as_f64().unwrap()));
            }
        }
        for (k, v) in now["trace"].as_object().unwrap() {
            for (i, x) in v.as_array().unwrap().iter().enumerate() {
                b.push((format!("trace.{k}[{i}]"), x.as_f64().unwrap()));
            }
        }
        let bm: std::collections::BTreeMap<_, _> = b.into_iter().collect();
        for (k, g) in &a {
            match bm.get(k) {
                None => failures.push(format!("{lap}: {k}: golden {g}, now missing")),
                Some(n) if (n - g).abs() > 1e-6 + 1e-6 * g.abs() => failures.push(format!(
                    "{lap}: {k}: golden {g}, now {n} (diff {:+e})",
                    n - g
                )),
                _ => {}
            }
        }
        if a.len() != bm.len() {
            failures.push(format!(
                "{lap}: {} numbers in the golden, {} now",
                a.len(),
                bm.len()
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} numbers moved beyond 1e-6 (re-mint with ESTIMATE_GOLDEN_MINT=1 if intended):\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// A tiny suspension optimisation (thesis chapter 5): braking and short 0.3 m whoops, with
/// a wide design space on the whoops so that some designs flip or leave the stroke.
fn suspension_config(gens: usize) -> String {
    format!(
        "[[experiment]]\nname = \"sus\"\nkind = \"optimise\"\n[experiment.optimise]\nproblem = \"suspension\"\n\
         [experiment.optimise.nsga2]\npopulation_size = 8\nseed = 3\nmax_generations = {gens}\n\
         [experiment.optimise.suspension]\nspring_range = 0.6\ndamper_range = 0.6\n\
         [[experiment.optimise.suspension.scenarios]]\nkind = \"braking\"\nsettle_time = 0.3\n\
         [[experiment.optimise.suspension.scenarios]]\nkind = \"whoops\"\nwhoops_amplitude = 0.3\nwhoops_count = 3\nsettle_time = 0.3\n"
    )
}

fn front_points(p: &Path) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(p).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let (i1, i2) = (
        head.iter().position(|h| *h == "J1").unwrap(),
        head.iter().position(|h| *h == "J2").unwrap(),
    );
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (v[i1], v[i2])
        })
        .collect()
}

/// Same seed, same fronts with 1 and 2 threads; the outputs of the issue exist; every front
/// is non-dominated; the summary carries the keys of the issue and counts the infeasible
/// designs of the wide design space.
#[test]
fn suspension_optimisation_is_reproducible_and_complete() {
    let d = scratch("suspension");
    let cfg = write(&d, "s.toml", &suspension_config(3));
    let mut outs = Vec::new();
    for jobs in ["1", "2"] {
        let out_dir = d.join(format!("out{jobs}"));
        let out = bin()
            .args(["run", "--fresh", "--jobs", jobs, "--out"])
            .arg(&out_dir)
            .arg(&cfg)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        outs.push(out_dir);
    }
    for f in [
        "sus/summary.json",
        "sus/braking/front.csv",
        "sus/whoops-0.3/front.csv",
        "sus/whoops-0.3/population.csv",
    ] {
        assert_eq!(
            std::fs::read_to_string(outs[0].join(f)).unwrap(),
            std::fs::read_to_string(outs[1].join(f)).unwrap(),
            "{f} depends on the thread count"
        );
    }
    let o = &outs[0];
    for f in [
        "sus/fronts.svg",
        "sus/cross_correlations.csv",
        "sus/cross_evaluation.csv",
        "sus/braking/front.svg",
        "sus/braking/correlation.csv",
        "sus/braking/correlation.svg",
        "sus/braking/gains.csv",
        "sus/braking/spring_front.svg",
        "sus/braking/spring_rear.csv",
        "sus/braking/damper_front.csv",
        "sus/braking/damper_rear.svg",
        "sus/braking/checkpoint.json",
        "sus/braking/summary.json",
    ] {
        assert!(o.join(f).is_file(), "{f} missing");
    }
    let s = read_json(&o.join("sus/summary.json"));
    for sc in ["braking", "whoops-0.3"] {
        let v = &s["scenarios"][sc];
        for k in [
            "best_j1",
            "best_j2",
            "front_size",
            "gain_mean",
            "gain_std",
            "correlations",
            "evaluations",
            "infeasible",
        ] {
            assert!(!v[k].is_null(), "{sc}: {k} missing");
        }
        assert_eq!(v["evaluations"], 8 * 4, "{sc}");
        let front = front_points(&o.join(format!("sus/{sc}/front.csv")));
        assert_eq!(front.len() as u64, v["front_size"].as_u64().unwrap());
        for (i, a) in front.iter().enumerate() {
            for (j, b) in front.iter().enumerate() {
                let dominates = b.0 <= a.0 && b.1 <= a.1 && (b.0 < a.0 || b.1 < a.1);
                assert!(!(i != j && dominates), "{sc}: {b:?} dominates {a:?}");
            }
        }
    }
    // springs at 40 % and dampers at 40 % of the reference on 0.3 m whoops: some flip or
    // leave the stroke; they are reported, not fatal
    assert!(
        s["scenarios"]["whoops-0.3"]["infeasible"].as_u64().unwrap() > 0,
        "{}",
        s["scenarios"]["whoops-0.3"]
    );
}

/// An interrupted suspension optimisation resumes to the uninterrupted result.
#[test]
fn suspension_optimisation_resumes_to_the_uninterrupted_result() {
    let d = scratch("suspension-resume");
    let full = write(&d, "full.toml", &suspension_config(4));
    let short = write(&d, "short.toml", &suspension_config(2));
    run(&full, &d.join("a"), true);
    run(&short, &d.join("b"), true);
    let log = run(&full, &d.join("b"), false);
    assert!(
        log.contains("resumed from the checkpoint of generation 2"),
        "{log}"
    );
    for f in [
        "sus/summary.json",
        "sus/braking/front.csv",
        "sus/whoops-0.3/population.csv",
    ] {
        assert_eq!(
            std::fs::read_to_string(d.join("a").join(f)).unwrap(),
            std::fs::read_to_string(d.join("b").join(f)).unwrap(),
            "{f} differs after resume"
        );
    }
}

/// Checks that `svg` is one well-formed `<svg>` element: every start tag is closed in order
/// (self-closing tags count as closed), no text outside the root, and returns the names of
/// all elements in document order (for counting series).
fn svg_elements(svg: &str) -> Vec<String> {
    let body = svg.trim();
    assert!(
        body.starts_with("<svg") && body.ends_with("</svg>"),
        "not an SVG document"
    );
    let (mut stack, mut names) = (Vec::<String>::new(), Vec::new());
    let mut rest = body;
    while let Some(open) = rest.find('<') {
        if stack.is_empty() && !names.is_empty() {
            panic!(
                "content after the root element: {:?}",
                &rest[..rest.len().min(80)]
            );
        }
        let close = rest[open..].find('>').expect("unterminated tag") + open;
        let tag = &rest[open + 1..close];
        if let Some(name) = tag.strip_prefix('/') {
            let top = stack.pop().expect("closing tag without an open one");
            assert_eq!(top, name.trim(), "mismatched closing tag");
        } else if !tag.starts_with('?') && !tag.starts_with('!') {
            let name: String = tag
                .chars()
                .take_while(|c| !c.is_whitespace() && *c != '/')
                .collect();
            assert!(!name.is_empty(), "empty tag name in <{tag}>");
            names.push(name.clone());
            if !tag.ends_with('/') {
                stack.push(name);
            }
        }
        rest = &rest[close + 1..];
    }
    assert!(stack.is_empty(), "unclosed elements: {stack:?}");
    names
}

/// `kind = "estimate"` writes `residuals.svg` on every run (here a short CSV log without
/// any truth): a well-formed SVG with the five dynamic-equation residuals of thesis
/// Figs. 3.2.3-3.2.4 as five polylines of distinct colours, the rotational ones
/// labelled with the normalising lengths of Table 3.2.2 (wheelbase 1.35 m, swingarm
/// 0.59 m); no `truth.svg` without truth channels.
#[test]
fn estimate_kind_writes_the_residual_plot() {
    let (d, cfg) = estimate_setup(
        "estimate-residuals",
        &format!(
            "{ESTIMATE_CSV_CHANNELS}[experiment.estimate.channels]\ngamma2 = {{ channel = \"pitch\", unit = \"deg\" }}\n\
             v3 = {{ channel = \"speed\", unit = \"m/s\" }}\n"
        ),
    );
    run(&cfg, &d.join("out"), true);
    let svg = std::fs::read_to_string(d.join("out/e/residuals.svg")).unwrap();
    let names = svg_elements(&svg);
    assert!(names.iter().filter(|n| *n == "polyline").count() >= 10);
    // the data series are the 2 px polylines of more than two points (axes and ticks are
    // 1 px, the legend's samples two-point strokes): five, in five colours, each with the
    // log decimated for plotting (3200 samples to at most 1200 points, at least a few
    // hundred)
    let series: Vec<&str> = svg
        .split("<polyline")
        .skip(1)
        .filter(|t| t.contains("stroke-width=\"2\""))
        .filter(|t| {
            let pts = t
                .split("points=\"")
                .nth(1)
                .and_then(|p| p.split('"').next());
            pts.is_some_and(|p| p.split_whitespace().count() > 2)
        })
        .collect();
    assert_eq!(series.len(), 5, "{} data series", series.len());
    let mut colours: Vec<&str> = series
        .iter()
        .map(|t| {
            t.split("stroke=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap()
        })
        .collect();
    colours.sort();
    colours.dedup();
    assert_eq!(colours.len(), 5, "{colours:?}");
    for t in &series {
        let points = t
            .split("points=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap();
        let n = points.split_whitespace().count();
        assert!((300..=1200).contains(&n), "{n} points");
    }
    // the legend: the text elements' contents
    let texts: Vec<&str> = svg
        .split("<text")
        .skip(1)
        .map(|t| {
            t.split_once('>')
                .unwrap()
                .1
                .split("</text>")
                .next()
                .unwrap()
                .trim()
        })
        .collect();
    for label in [
        "x_s",
        "z_s",
        "mu/w (w = 1.35 m)",
        "z_f",
        "alpha_r/l_r (l_r = 0.59 m)",
    ] {
        assert!(texts.contains(&label), "{label} missing from {texts:?}");
    }
    assert!(svg.contains("residual [N]") && svg.contains("B(A f_t - b)"));
    assert!(!d.join("out/e/truth.svg").exists());
}

/// `report.html` of every experiment and the run's `index.html`, opened in headless
/// The `data-*` attribute `key` of the `<body>` tag of a dumped DOM.
fn body_attr(dom: &str, key: &str) -> Option<String> {
    let body = &dom[dom.find("<body")?..];
    let body = &body[..body.find('>')?];
    let at = body.find(&format!("data-{key}=\""))? + key.len() + 7;
    Some(body[at..].split('"').next()?.to_string())
}

/// Issue 17, the report in a real browser: the built-in quickstart (every kind it has:
/// road, quarter car, index study, NSGA-II on ZDT1, the chapter-5 optimisation, a virtual
/// experiment, an estimate) writes `index.html` linking each `report.html`; headless
/// Chromium opens each with `#selftest` and the page's own test hook reports: no script
/// error, every chart drawn by uPlot with as many series as its data (and pixels on its
/// canvas), a mouse move over each chart updates its legend values, and on each Pareto
/// front a hover shows the design's values, a click draws its curves, a brush on a
/// parallel axis filters the designs. With the shared data (CI has it) the telemetry kind's
/// page of a Sufni recording is checked the same way. A screenshot of each page goes to
/// `target/tmp/report-screenshots/` (CI keeps them).
#[test]
fn report_html_draws_every_chart_in_chromium() {
    let Some(chromium) = workspace_tests::chromium() else {
        return;
    };
    let dir = scratch("report-html");
    let out = dir.join("out");
    let o = bin().arg("run").arg("--out").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let shots = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("report-screenshots");
    std::fs::create_dir_all(&shots).unwrap();
    let names = [
        "zdt1",
        "quarter-car",
        "index-study",
        "road-class-d",
        "suspension-optimisation",
        "quickstart-virtual-test1",
        "quickstart-estimate-lap",
    ];
    let mut pages: Vec<(PathBuf, &str)> = names.iter().map(|n| (out.clone(), *n)).collect();
    // the telemetry kind on a real Sufni recording (the shared data; CI has it)
    if workspace_tests::shared_data(env!("CARGO_MANIFEST_DIR"), "sufni_sst").is_some() {
        let cfg = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/sufni-sst.toml");
        run(&cfg, &dir.join("telemetry"), true);
        pages.push((dir.join("telemetry"), "sst-00642"));
    }
    let browser = |args: &[&str], page: &str| {
        Command::new(&chromium)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--hide-scrollbars",
                "--virtual-time-budget=8000",
                "--window-size=1200,1600",
            ])
            .args(args)
            .arg(page)
            .output()
            .unwrap()
    };
    for (root, name) in pages {
        let index = std::fs::read_to_string(root.join("index.html")).unwrap();
        assert!(
            index.contains(&format!("href=\"{name}/report.html\"")),
            "{index}"
        );
        let page = root.join(name).join("report.html");
        let html = std::fs::read_to_string(&page).unwrap();
        for load in ["src=\"http", "href=\"http", "url(http"] {
            assert!(!html.contains(load), "{name}: loads {load}");
        }
        let charts = html.matches("<div class=\"chart\" data-chart=").count();
        let fronts = html.matches("<div class=\"front\" data-front=").count();
        assert!(charts > 0, "{name}: no chart");
        let url = format!("file://{}#selftest", page.display());
        let dom = browser(&["--dump-dom"], &url);
        let dom = String::from_utf8_lossy(&dom.stdout);
        let attr = |k: &str| body_attr(&dom, k).unwrap_or_else(|| panic!("{name}: no data-{k}"));
        assert_eq!(
            attr("selftest"),
            "done",
            "{name}: the self-test did not finish"
        );
        assert_eq!(attr("errors"), "0", "{name}: charts failed");
        assert_eq!(attr("charts"), charts.to_string(), "{name}: charts drawn");
        assert_eq!(attr("series-mismatch"), "0", "{name}: series counts");
        assert_eq!(attr("blank"), "0", "{name}: blank canvases");
        assert_eq!(attr("hovered"), charts.to_string(), "{name}: hover");
        assert_eq!(attr("fronts"), fronts.to_string(), "{name}: fronts");
        for k in ["front-hover", "front-click", "brushed"] {
            assert_eq!(attr(k), fronts.to_string(), "{name}: {k}");
        }
        assert_eq!(attr("front-blank"), "0", "{name}: blank front canvases");
        eprintln!(
            "{name}: {charts} charts, {fronts} fronts, loaded in {} ms (script {} ms), {} bytes",
            attr("page-ms"),
            attr("load-ms"),
            html.len()
        );
        let shot = shots.join(format!("{name}.png"));
        let arg = format!("--screenshot={}", shot.display());
        browser(&[arg.as_str()], &format!("file://{}", page.display()));
        assert!(shot.is_file(), "{name}: no screenshot");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 17: `--no-report` writes no page but `report-data.json`; `suspension report DIR`
/// then draws every page and the index from the files alone, with the same charts as a
/// run would; a folder without `report-data.json` (an older run) gets a page of its SVG
/// files; a folder with no experiment is an error.
#[test]
fn report_command_draws_pages_from_the_files() {
    let dir = scratch("report-command");
    let cfg = write(
        &dir,
        "r.toml",
        "[[experiment]]\nname = \"road\"\nkind = \"road\"\n[experiment.road]\nlength_m = 300.0\n\n\
         [[experiment]]\nname = \"zdt1\"\nkind = \"optimise\"\n[experiment.optimise]\nproblem = \"zdt1\"\n\
         [experiment.optimise.nsga2]\npopulation_size = 20\nmax_generations = 5\n",
    );
    let (out, quiet) = (dir.join("out"), dir.join("quiet"));
    run(&cfg, &out, true);
    let o = bin()
        .args(["run", "--fresh", "--no-report", "--out"])
        .arg(&quiet)
        .arg(&cfg)
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(!quiet.join("index.html").exists() && !quiet.join("zdt1/report.html").exists());
    assert!(quiet.join("zdt1/report-data.json").is_file());
    let o = bin().arg("report").arg(&quiet).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for name in ["road", "zdt1"] {
        let a = std::fs::read_to_string(out.join(name).join("report.html")).unwrap();
        let b = std::fs::read_to_string(quiet.join(name).join("report.html")).unwrap();
        let count = |t: &str| {
            (
                t.matches("data-chart=").count(),
                t.matches("data-front=").count(),
            )
        };
        assert_eq!(count(&a), count(&b), "{name}: the same charts on demand");
        assert!(
            b.contains("<td>config file sha256</td>")
                && b.contains("<td>resolved config sha256</td>")
                && b.contains("<td>commit</td>")
        );
    }
    let index = std::fs::read_to_string(quiet.join("index.html")).unwrap();
    assert!(
        index.contains("href=\"zdt1/report.html\"") && index.contains("href=\"road/report.html\"")
    );
    // an experiment folder on its own; without report-data.json its SVGs are shown
    std::fs::remove_file(quiet.join("road/report-data.json")).unwrap();
    let o = bin()
        .arg("report")
        .arg(quiet.join("road"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let page = std::fs::read_to_string(quiet.join("road/report.html")).unwrap();
    assert!(page.contains("<img src=\"psd.svg\"") && page.contains("report-data.json missing"));
    // a folder with no experiment is an error, not an empty index
    let o = bin()
        .arg("report")
        .arg(dir.join("nothing"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The text nodes of an SVG document.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| Some(t.split('>').nth(1)?.split('<').next()?.trim().to_string()))
        .collect()
}

/// Issue 17, the static figures of the built-in quickstart (every kind it has): no numeric
/// tick label longer than 9 characters (`9.999999999999999e-16` was one), no label twice
/// on one axis pair of a single plot, every index of the study in its figure's legend
/// (`flyt_n` was left out), the front's mean named as such (`front mean` read as the fork),
/// and each legend entry once per series.
#[test]
fn quickstart_figures_have_no_known_defects() {
    let dir = scratch("figures");
    let out = dir.join("out");
    let o = bin()
        .args(["run", "--no-report", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut svgs = Vec::new();
    let mut stack = vec![out.clone()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "svg") {
                svgs.push(p);
            }
        }
    }
    assert!(svgs.len() > 50, "{} figures", svgs.len());
    for p in &svgs {
        let svg = std::fs::read_to_string(p).unwrap();
        let texts = svg_texts(&svg);
        for t in texts.iter().filter(|t| t.parse::<f64>().is_ok()) {
            assert!(t.len() <= 9, "{}: tick label {t:?}", p.display());
        }
        assert!(
            !texts
                .iter()
                .any(|t| t.contains("front mean") && !t.contains("Pareto-front mean")),
            "{}: `front mean`",
            p.display()
        );
    }
    for p in svgs.iter().filter(|p| {
        p.file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with("indices_"))
    }) {
        let texts = svg_texts(&std::fs::read_to_string(p).unwrap());
        for key in [
            "vliet", "rms_aw", "rms4_aw", "rms_a", "rms4_a", "rms_n", "rms4_n", "rms8_n", "flyt_n",
        ] {
            let n = texts
                .iter()
                .filter(|t| t.split(' ').next() == Some(key))
                .count();
            assert_eq!(n, 1, "{}: legend entries of {key}: {n}", p.display());
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 15 item 5, the TOML experiment loader fuzzed through the binary: mutations of
/// every shipped config (numbers replaced by NaN, inf, -1, 1e308, 2^64-1; lines deleted and
/// duplicated; bytes flipped) given to `suspension validate` exit 0 or 2 with an error,
/// never a panic (exit 101) or a signal. `FUZZ_SECONDS` sets the budget (default 2 s).
#[test]
fn fuzz_config_loader_through_validate() {
    let dir = scratch("fuzz-toml");
    let configs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    let mut seeds: Vec<String> = std::fs::read_dir(&configs)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    seeds.sort();
    let secs: f64 = std::env::var("FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2.0);
    let started = std::time::Instant::now();
    let mut state = 0x7011u64;
    let mut next = move |n: usize| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 33) as usize) % n.max(1)
    };
    let extremes = [
        "nan",
        "inf",
        "-1",
        "1e308",
        "18446744073709551615",
        "0",
        "\"x\"",
        "[]",
    ];
    let mut runs = 0;
    while runs < seeds.len() || started.elapsed().as_secs_f64() < secs {
        let base = &seeds[runs % seeds.len()];
        let mut lines: Vec<String> = base.lines().map(String::from).collect();
        for _ in 0..1 + next(3) {
            let i = next(lines.len());
            match next(4) {
                0 => {
                    // a number (after `=`) replaced by an extreme
                    if let Some((k, _)) = lines[i].split_once('=') {
                        lines[i] = format!("{k}= {}", extremes[next(extremes.len())]);
                    }
                }
                1 => {
                    lines.remove(i);
                }
                2 => {
                    let l = lines[i].clone();
                    lines.insert(i, l);
                }
                _ => {
                    let mut b = lines[i].clone().into_bytes();
                    if !b.is_empty() {
                        let j = next(b.len());
                        b[j] = [b'[', b']', b'=', b'"', b'#', b'.'][next(6)];
                    }
                    lines[i] = String::from_utf8_lossy(&b).into_owned();
                }
            }
            if lines.is_empty() {
                break;
            }
        }
        let cfg = write(&dir, "f.toml", &lines.join("\n"));
        let o = bin().arg("validate").arg(&cfg).output().unwrap();
        let code = o.status.code();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            matches!(code, Some(0) | Some(2)) && !err.contains("panicked"),
            "case {runs}: exit {code:?}\n{err}\nconfig:\n{}",
            lines.join("\n")
        );
        runs += 1;
    }
    eprintln!(
        "fuzz toml: {runs} configs validated in {:.1} s, no panic",
        started.elapsed().as_secs_f64()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 15 item 6: `config.resolved.toml` reruns from anywhere - its relative input
/// paths are re-based on the output folder - and the rerun gives the same estimate.
#[test]
fn resolved_config_reruns_from_anywhere() {
    let d = scratch("rerun");
    std::fs::create_dir_all(d.join("data")).unwrap();
    std::fs::create_dir_all(d.join("cfg")).unwrap();
    let lap = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/laps/lap.mcap");
    std::fs::copy(&lap, d.join("data/lap.mcap")).unwrap();
    let cfg = write(
        &d.join("cfg"),
        "e.toml",
        &one("lap", "estimate", "file = \"../data/lap.mcap\""),
    );
    run(&cfg, &d.join("out"), true);
    let resolved = d.join("out/lap/config.resolved.toml");
    let text = std::fs::read_to_string(&resolved).unwrap();
    assert!(text.contains("file = \"../../data/lap.mcap\""), "{text}");
    let o = bin()
        .current_dir("/")
        .args(["run", "--fresh", "--out"])
        .arg(d.join("again"))
        .arg(&resolved)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let a = std::fs::read(d.join("out/lap/estimate.csv")).unwrap();
    let b = std::fs::read(d.join("again/lap/estimate.csv")).unwrap();
    assert!(a == b, "the rerun's estimate differs");
    let _ = std::fs::remove_dir_all(&d);
}

/// One `[[experiment]]` of `kind` with the settings section `body` (TOML lines of
/// `[experiment.<kind>]`; `[[...]]` sub-tables may follow).
fn one(name: &str, kind: &str, body: &str) -> String {
    format!("[[experiment]]\nname = \"{name}\"\nkind = \"{kind}\"\n[experiment.{kind}]\n{body}\n")
}

/// Issue 15: every panic, unbounded allocation and time bomb reproduced from a config alone
/// is refused by `validate` (exit 2, no panic) with the key the user wrote and the
/// estimate - before anything is allocated or run.
#[test]
fn hostile_configs_are_refused_before_anything_runs() {
    let d = scratch("hostile");
    let whoops = |line: &str| {
        format!(
            "problem = \"suspension\"\nnsga2 = {{ max_evaluations = 200 }}\n\
             [[experiment.optimise.suspension.scenarios]]\nkind = \"whoops\"\n{line}"
        )
    };
    let cases: Vec<(&str, &str, String, &str, &str)> = vec![
        // panics (capacity overflow)
        (
            "qc-sweep",
            "quarter-car",
            "sweep_c_s = [100.0, 3000.0, 18446744073709551615]".into(),
            "quarter-car.sweep_c_s",
            "memory",
        ),
        (
            "opt-vars",
            "optimise",
            "variables = 18446744073709551615\nnsga2 = { max_generations = 1 }".into(),
            "optimise.variables",
            "at most 1000000",
        ),
        (
            "opt-pop",
            "optimise",
            "nsga2 = { population_size = 18446744073709551615, max_generations = 1 }".into(),
            "optimise.nsga2.population_size",
            "memory",
        ),
        // unbounded allocations
        (
            "road-long",
            "road",
            "length_m = 2e7".into(),
            "road.length_m",
            "memory",
        ),
        (
            "ve-long",
            "virtual-experiment",
            "duration_s = 3600.0".into(),
            "virtual-experiment.duration_s",
            "memory",
        ),
        (
            "ve-rate",
            "virtual-experiment",
            "sensors.rate_hz = 1e6".into(),
            "virtual-experiment.sensors.rate_hz",
            "memory",
        ),
        (
            "is-rate",
            "index-study",
            "output_rate_hz = 1e9".into(),
            "index-study.output_rate_hz",
            "memory",
        ),
        (
            "is-impulse",
            "index-study",
            "impulse.duration_s = 1e9".into(),
            "index-study.impulse.duration_s",
            "memory",
        ),
        (
            "opt-pop9",
            "optimise",
            "nsga2 = { population_size = 1000000000, max_generations = 1 }".into(),
            "optimise.nsga2.population_size",
            "memory",
        ),
        (
            "sc-rate",
            "optimise",
            whoops("sample_rate = 1e9"),
            "optimise.suspension",
            "memory",
        ),
        (
            "sc-whoops",
            "optimise",
            whoops("whoops_count = 1000000000"),
            "optimise.suspension",
            "memory",
        ),
        // time bombs
        (
            "road-sines",
            "road",
            "length_m = 200000.0\nmethod = \"sines\"".into(),
            "road.method",
            "operations",
        ),
        (
            "ve-settle",
            "virtual-experiment",
            "settle_s = 1e9".into(),
            "virtual-experiment.settle_s",
            "",
        ),
        (
            "ve-hmax",
            "virtual-experiment",
            "h_max_s = 1e-12".into(),
            "virtual-experiment.h_max_s",
            "",
        ),
        (
            "is-rate6",
            "index-study",
            "output_rate_hz = 1e6".into(),
            "index-study.output_rate_hz",
            "",
        ),
        (
            "is-cont",
            "index-study",
            "continuous.duration_s = 3600.0".into(),
            "index-study.continuous.duration_s",
            "",
        ),
        (
            "is-kt",
            "index-study",
            "model.k_t = 1e300".into(),
            "index-study.model.k_t",
            "operations",
        ),
        (
            "sc-settle",
            "optimise",
            "problem = \"suspension\"\nnsga2 = { max_evaluations = 200 }\n\
             [[experiment.optimise.suspension.scenarios]]\nkind = \"braking\"\nsettle_time = 1e9"
                .to_string(),
            "optimise.suspension",
            "settle_time",
        ),
        // issue 19's robust runs are counted: 2,000 road seeds per evaluation
        (
            "sc-robust",
            "optimise",
            format!(
                "problem = \"suspension\"\nnsga2 = {{ max_evaluations = 400 }}\n\
                 [experiment.optimise.suspension.robust]\nseeds = [{}]",
                (0..2000)
                    .map(|s| s.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            "optimise.suspension.robust.seeds",
            "operations",
        ),
    ];
    for (name, kind, body, key, what) in &cases {
        let cfg = write(&d, &format!("{name}.toml"), &one(name, kind, body));
        let err = invalid(&cfg);
        assert!(!err.contains("panicked"), "{name}: {err}");
        assert!(err.contains(&format!("key `{key}")), "{name}: {err}");
        assert!(err.contains(what), "{name}: {err}");
    }
    // `run` refuses the same way, before creating anything
    let (name, kind, body, _, _) = &cases[3];
    let cfg = write(&d, "run.toml", &one(name, kind, body));
    let out = d.join("out");
    let o = bin()
        .arg("run")
        .arg("--out")
        .arg(&out)
        .arg(&cfg)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(!out.join(name).exists());
    // ... and runs it when the user raises the limit (validate only: 18 GiB is not run here)
    let o = bin()
        .args(["validate", "--max-memory", "32GiB"])
        .arg(&cfg)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let raised = one(name, kind, body).replace(
        "kind = \"road\"\n",
        "kind = \"road\"\nmax_memory_gib = 32.0\n",
    );
    let cfg = write(&d, "raised.toml", &raised);
    let o = bin().arg("validate").arg(&cfg).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Issue 15: DTLZ2 with 12 objectives runs in seconds: the generation log and the summary
/// leave the exact hypervolume out beyond 4 objectives (documented), instead of an
/// exponential computation per generation.
#[test]
fn many_objectives_leave_the_hypervolume_out() {
    let d = scratch("dtlz12");
    let cfg = write(
        &d,
        "c.toml",
        &one(
            "dtlz12",
            "optimise",
            "problem = \"dtlz2\"\nobjectives = 12\nreference_front_dir = \"nowhere\"\n\
             nsga2 = { population_size = 40, max_generations = 5 }",
        ),
    );
    let out = d.join("out");
    run(&cfg, &out, true);
    let s = read_json(&out.join("dtlz12/summary.json"));
    assert!(s["hypervolume"].is_null(), "{s}");
    let log = std::fs::read_to_string(out.join("dtlz12/generations.csv")).unwrap();
    assert_eq!(log.lines().count(), 7);
    assert!(log.lines().skip(1).all(|l| l.ends_with(",NaN")), "{log}");
}

/// Issue 15: `--jobs` beyond 4 per core is capped with a note (10,000 threads and
/// `--jobs 18446744073709551615` hung).
#[test]
fn jobs_are_capped_with_a_message() {
    let d = scratch("jobs");
    let cfg = write(
        &d,
        "c.toml",
        &one("qc", "quarter-car", "sweep_c_s = [100.0, 3000.0, 5]"),
    );
    let o = bin()
        .args(["run", "--jobs", "18446744073709551615", "--out"])
        .arg(d.join("out"))
        .arg(&cfg)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("capped at"), "{err}");
}

/// Issue 15: `validate` is linear in the number of experiments (it located every key by
/// re-scanning the file: 16,000 experiments took 49 s). 16,000 here, checked for the
/// result only (no timing assertion): quadratic would make this test take a minute.
#[test]
fn validate_many_experiments() {
    let d = scratch("many");
    let mut text = String::new();
    for i in 0..16_000 {
        text.push_str(&format!(
            "[[experiment]]\nname = \"q{i}\"\nkind = \"quarter-car\"\n[experiment.quarter-car]\nm_c = 81.0\n\n"
        ));
    }
    text.push_str("[[experiment]]\nname = \"last\"\nkind = \"quarter-car\"\n[experiment.quarter-car]\nm_c = -1.0\n");
    let cfg = write(&d, "many.toml", &text);
    let err = invalid(&cfg);
    assert!(
        err.contains(&format!(
            "many.toml:{}: experiment `last`, key `quarter-car.m_c`",
            16_000 * 6 + 5
        )),
        "{err}"
    );
}

/// The generation of the checkpoint file at `p`, if it holds one.
fn checkpoint_generation(p: &Path) -> Option<u64> {
    let t = std::fs::read_to_string(p).ok()?;
    serde_json::from_str::<serde_json::Value>(&t).ok()?["nsga2"]["generation"].as_u64()
}

/// A long ZDT1 run (tiny population, many generations: a few seconds in debug).
fn long_zdt1(d: &Path) -> PathBuf {
    write(
        d,
        "z.toml",
        &one(
            "z",
            "optimise",
            "problem = \"zdt1\"\nreference_front_dir = \"nowhere\"\n\
             nsga2 = { population_size = 8, max_generations = 20000, seed = 5 }",
        ),
    )
}

/// Starts `suspension run --fresh --out OUT CFG EXTRA..` with checkpoints every 50 ms and
/// waits until the checkpoint of its experiment `z` is past generation 0.
#[cfg(unix)]
fn start_and_wait_for_a_checkpoint(cfg: &Path, out: &Path, extra: &[&str]) -> std::process::Child {
    let mut child = bin()
        .env("SUSPENSION_CHECKPOINT_INTERVAL_S", "0.05")
        .args(["run", "--fresh", "--out"])
        .arg(out)
        .arg(cfg)
        .args(extra)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let cp = out.join("z/checkpoint.json");
    while checkpoint_generation(&cp).is_none_or(|g| g == 0) {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run finished before it could be interrupted"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child
}

/// Sends `kill -SIGNAL` to the child and waits for it: its output and its stderr as text.
#[cfg(unix)]
fn signal_and_wait(child: std::process::Child, signal: &str) -> (std::process::Output, String) {
    let status = Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(status.success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    (o, err)
}

/// Issues 15 and 16: a run killed (`kill -9`) or stopped (SIGTERM) in the middle resumes
/// to the uninterrupted run's files byte for byte - `generations.csv` and
/// `generations.json` included (they lacked every generation before the interruption).
/// SIGTERM saves the checkpoint and exits with an error saying so.
#[cfg(unix)]
#[test]
fn an_interrupted_optimisation_resumes_to_the_same_files() {
    let d = scratch("kill");
    let cfg = long_zdt1(&d);
    let full = d.join("full");
    run(&cfg, &full, true);
    for signal in ["KILL", "TERM"] {
        let out = d.join(format!("stopped-{signal}"));
        let child = start_and_wait_for_a_checkpoint(&cfg, &out, &[]);
        let (o, err) = signal_and_wait(child, signal);
        assert!(!o.status.success(), "{signal}: {err}");
        if signal == "TERM" {
            assert!(
                err.contains("interrupted: stopped after generation"),
                "{err}"
            );
        }
        let g = checkpoint_generation(&out.join("z/checkpoint.json")).unwrap();
        assert!(
            g > 0 && g < 20_000,
            "{signal}: checkpoint of generation {g}"
        );
        let resumed = run(&cfg, &out, false);
        assert!(
            resumed.contains("resumed from the checkpoint of generation"),
            "{resumed}"
        );
        for f in [
            "generations.csv",
            "generations.json",
            "front.csv",
            "population.csv",
            "summary.json",
        ] {
            let a = std::fs::read(full.join("z").join(f)).unwrap();
            let b = std::fs::read(out.join("z").join(f)).unwrap();
            assert!(a == b, "{signal}: {f} differs after the resume");
        }
        // no temporary file or lock is left behind
        let names: Vec<String> = std::fs::read_dir(out.join("z"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(!names.iter().any(|n| n.starts_with('.')), "{names:?}");
    }
}

/// Issue 20 (found by the Slurm test): after SIGTERM (scancel, a Slurm time limit) the
/// process starts no further experiment and exits 143; a shard's manifest stays `running`
/// (it was marked `finished` with the rest run, or failed, after the signal), so collect
/// names the shard and what to resubmit.
#[cfg(unix)]
#[test]
fn a_stopped_shard_starts_nothing_more_and_stays_running() {
    let d = scratch("stop-shard");
    let z = std::fs::read_to_string(long_zdt1(&d)).unwrap();
    let cfg = write(
        &d,
        "two.toml",
        &format!("{z}\n[[experiment]]\nname = \"after\"\nkind = \"quarter-car\"\n"),
    );
    let out = d.join("out");
    let child = start_and_wait_for_a_checkpoint(&cfg, &out, &["--shard", "1/1"]);
    let (o, err) = signal_and_wait(child, "TERM");
    assert_eq!(o.status.code(), Some(143), "{err}");
    assert!(
        err.contains("interrupted: 1 experiment not started"),
        "{err}"
    );
    assert!(!out.join("after").exists(), "{err}");
    let manifest = std::fs::read_to_string(out.join("shard-1-of-1.json")).unwrap();
    assert!(manifest.contains("\"status\": \"running\""), "{manifest}");
    let c = bin()
        .arg("collect")
        .arg(&out)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let cerr = String::from_utf8_lossy(&c.stderr);
    assert!(!c.status.success(), "{cerr}");
    assert!(
        cerr.contains("shard 1/1") && cerr.contains("did not finish"),
        "{cerr}"
    );
    assert!(cerr.contains("without results: z, after"), "{cerr}");
}

/// Issue 15: a second run into the folder of a running one fails at once, naming the
/// holder, and leaves the first run's files alone.
#[cfg(unix)]
#[test]
fn a_concurrent_second_run_is_refused() {
    let d = scratch("concurrent");
    let cfg = long_zdt1(&d);
    let out = d.join("out");
    let mut first = start_and_wait_for_a_checkpoint(&cfg, &out, &[]);
    let o = bin()
        .arg("run")
        .arg("--out")
        .arg(&out)
        .arg(&cfg)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("another run is writing into this folder (pid"),
        "{err}"
    );
    first.kill().unwrap();
    first.wait().unwrap();
}

/// Issue 15: the checkpoint of another run is refused with the differing key (zdt1 then
/// zdt2 under one name resumed the ZDT1 front as ZDT2's); extending the budget is not.
#[test]
fn a_checkpoint_of_another_run_is_refused() {
    let d = scratch("fingerprint");
    let cfg = |problem: &str, gens: usize| {
        one(
            "fp",
            "optimise",
            &format!(
                "problem = \"{problem}\"\nreference_front_dir = \"nowhere\"\n\
                 nsga2 = {{ population_size = 8, max_generations = {gens} }}"
            ),
        )
    };
    let out = d.join("out");
    run(&write(&d, "a.toml", &cfg("zdt1", 5)), &out, true);
    let o = bin()
        .arg("run")
        .arg("--out")
        .arg(&out)
        .arg(write(&d, "b.toml", &cfg("zdt2", 5)))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("`experiment.optimise.problem` differs"),
        "{err}"
    );
    // a longer budget extends the same run
    let log = run(&write(&d, "c.toml", &cfg("zdt1", 9)), &out, false);
    assert!(
        log.contains("resumed from the checkpoint of generation 5"),
        "{log}"
    );
    let csv = std::fs::read_to_string(out.join("fp/generations.csv")).unwrap();
    assert_eq!(csv.lines().count(), 11);
}

/// Issue 15: a parse error is printed once (the parser's rendering repeated the message).
#[test]
fn a_parse_error_is_printed_once() {
    let d = scratch("once");
    let cfg = write(
        &d,
        "bad.toml",
        "[[experiment]]\nname = \"a\"\nkind = \"road\"\n[experiment.road]\nlenght_m = 100.0\n",
    );
    let err = invalid(&cfg);
    assert_eq!(err.matches("unknown field").count(), 1, "{err}");
    assert!(err.contains("lenght_m = 100.0"), "{err}");
}

/// Issue 15: one implausible sample (1e300 in a sensor channel) fails the estimate with
/// the channel, sample and time, instead of nulls in the summary; a dead (constant) channel
/// is reported in `summary.json`'s `input_checks`.
#[test]
fn estimate_input_checks_name_the_channel_sample_and_time() {
    let channels = format!(
        "{ESTIMATE_CSV_CHANNELS}[experiment.estimate.channels]\ngamma2 = {{ channel = \"pitch\", unit = \"deg\" }}\n\
         v3 = {{ channel = \"speed\", unit = \"m/s\" }}\n"
    );
    let (d, cfg) = estimate_setup("estimate-checks", &channels);
    let out = d.join("out");
    run(&cfg, &out, true);
    let s = read_json(&out.join("e/summary.json"));
    let checks = s["input_checks"].as_array().unwrap();
    assert!(
        checks
            .iter()
            .any(|c| c["channel"] == "a8_axle_fork" && c["finding"] == "dead"),
        "{s}"
    );
    // row 1000 of the log (line 1002) gets a8 = 1e300
    let log = std::fs::read_to_string(d.join("log.csv")).unwrap();
    let bad: Vec<String> = log
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 1001 {
                let mut f: Vec<&str> = l.split(',').collect();
                f[4] = "1e300";
                f.join(",")
            } else {
                l.to_string()
            }
        })
        .collect();
    std::fs::write(d.join("log.csv"), bad.join("\n") + "\n").unwrap();
    let o = bin()
        .arg("run")
        .arg("--out")
        .arg(&out)
        .arg(&cfg)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("a8_axle_fork") && err.contains("sample 1000") && err.contains("t = 0.6250 s"),
        "{err}"
    );
}

/// Issue 15: `validate` checks that input files exist (it passed configs naming missing
/// ones), except files made by an experiment of the same batch (its output folder).
#[test]
fn validate_checks_that_input_files_exist() {
    let d = scratch("inputs");
    let cfg = write(
        &d,
        "c.toml",
        &one("r", "road", "source = \"csv\"\nfile = \"nope.csv\""),
    );
    let err = invalid(&cfg);
    assert!(err.contains("key `road.file`"), "{err}");
    assert!(err.contains("nope.csv does not exist"), "{err}");
    let made = format!(
        "{}{}",
        one("v", "virtual-experiment", "duration_s = 1.0"),
        one("e", "estimate", "file = \"out/v/virtual.mcap\"")
    );
    let cfg = write(&d, "made.toml", &made);
    let o = bin().arg("validate").arg(&cfg).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Issue 15: an error in an array-of-tables entry (`scenarios[1]`) is located at its
/// table, not at line 1.
#[test]
fn errors_in_nested_tables_give_their_line() {
    let d = scratch("nested");
    let cfg = write(
        &d,
        "n.toml",
        &one(
            "n",
            "optimise",
            "problem = \"suspension\"\nnsga2 = { max_evaluations = 200 }\n\
             [[experiment.optimise.suspension.scenarios]]\nkind = \"braking\"\n\
             [[experiment.optimise.suspension.scenarios]]\nkind = \"whoops\"\nsample_rate = 0.0",
        ),
    );
    let err = invalid(&cfg);
    assert!(
        err.contains("n.toml:9: experiment `n`, key `optimise.suspension.scenarios[1]`"),
        "{err}"
    );
}

// ---- issue 20: sweeps, shards, collect, slurm scripts ----

/// A quarter-car grid of 4 x 10 = 40 points and a 3-seed ZDT1 sweep: 43 fast experiments.
const SWEEP_STUDY: &str = "\
[[experiment]]
name = \"qc\"
kind = \"quarter-car\"
[experiment.sweep]
grid = { m_c = [80.0, 90.0, 100.0, 110.0], c_s = [500, 600, 700, 800, 900, 1000, 1100, 1200, 1300, 1400] }

[[experiment]]
name = \"zdt\"
kind = \"optimise\"
[experiment.optimise]
problem = \"zdt1\"
[experiment.optimise.nsga2]
population_size = 8
max_generations = 3
[experiment.sweep]
seeds = [1, 2, 3]
";

fn run_shard(cfg: &Path, out: &Path, shard: &str) {
    let o = bin()
        .args([
            "run",
            "--no-report",
            "--jobs",
            "1",
            "--shard",
            shard,
            "--out",
        ])
        .arg(out)
        .arg(cfg)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn collect(dirs: &[&Path], out: &Path) -> std::process::Output {
    bin()
        .arg("collect")
        .args(dirs)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

#[test]
fn sweep_validate_prints_count_and_estimate() {
    let d = scratch("sweep-validate");
    let cfg = write(&d, "s.toml", SWEEP_STUDY);
    let o = bin().arg("validate").arg(&cfg).output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        text.contains("qc (quarter-car)") && text.contains("sweep of 40 experiments"),
        "{text}"
    );
    assert!(text.contains("sweep of 3 experiments"), "{text}");
    assert!(
        text.contains("43 experiments") && text.contains("operations in all"),
        "{text}"
    );
}

#[test]
fn sweep_errors_name_the_sweep_key() {
    let d = scratch("sweep-errors");
    let cfg = write(
        &d,
        "bad.toml",
        "[[experiment]]\nname = \"qc\"\nkind = \"quarter-car\"\n[experiment.sweep]\ngrid = { m_cc = [1.0] }\n",
    );
    let err = invalid(&cfg);
    assert!(
        err.contains("bad.toml:5") && err.contains("sweep.grid.m_cc"),
        "{err}"
    );
    assert!(err.contains("unknown field `m_cc`"), "{err}");
    // a value the kind's check() refuses: the swept key and the point are named
    let cfg = write(
        &d,
        "range.toml",
        "[[experiment]]\nname = \"qc\"\nkind = \"quarter-car\"\n[experiment.sweep]\ngrid = { m_w = [20.0, -1.0] }\n",
    );
    let err = invalid(&cfg);
    assert!(
        err.contains("experiment `qc/m_w=-1`") && err.contains("swept key `m_w` = -1.0"),
        "{err}"
    );
    assert!(err.contains("1 error found"), "{err}");
}

/// study.csv is the same bytes for 1, 4 and 37 shards, collected in any order and from
/// separate folders; a missing shard is reported with the names it should have held.
#[test]
fn collect_is_independent_of_shard_count_and_order() {
    let d = scratch("shards");
    let cfg = write(&d, "s.toml", SWEEP_STUDY);
    let one = d.join("one");
    run_shard(&cfg, &one, "1/1");
    let o = collect(&[&one], &one);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let reference = std::fs::read(one.join("study.csv")).unwrap();
    let text = String::from_utf8_lossy(&reference);
    assert_eq!(text.lines().count(), 1 + 43);
    assert!(
        text.starts_with("name,c_s,m_c,nsga2.seed,"),
        "{}",
        &text[..80]
    );
    assert!(text.contains("\n\"qc/c_s=500,m_c=80\",500,80,,"), "{text}");
    assert!(one.join("qc/c_s=500,m_c=80/summary.json").is_file());

    // 4 shards into one folder
    let four = d.join("four");
    for k in [3, 1, 4, 2] {
        run_shard(&cfg, &four, &format!("{k}/4"));
    }
    let o = collect(&[&four], &four);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read(four.join("study.csv")).unwrap(), reference);

    // 37 shards, each in its own folder, collected in reverse order into a new folder
    let dirs: Vec<PathBuf> = (1..=37).map(|k| d.join(format!("s37-{k}"))).collect();
    for (k, dir) in dirs.iter().enumerate() {
        run_shard(&cfg, dir, &format!("{}/37", k + 1));
    }
    let study = d.join("study37");
    let mut rev: Vec<&Path> = dirs.iter().map(PathBuf::as_path).collect();
    rev.reverse();
    let o = collect(&rev, &study);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read(study.join("study.csv")).unwrap(), reference);
    assert!(study.join("zdt/seed=2/summary.json").is_file());

    // shard 5 of 37 left out: reported with its experiments (0-based 4 and 41:
    // `qc/c_s=600,m_c=80` and `zdt/seed=2`), nothing written
    let without: Vec<&Path> = rev
        .iter()
        .copied()
        .filter(|p| !p.ends_with("s37-5"))
        .collect();
    let partial = d.join("partial");
    let o = collect(&without, &partial);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("shard 5/37 is missing"), "{err}");
    assert!(
        err.contains("2 experiments: qc/c_s=600,m_c=80, zdt/seed=2"),
        "{err}"
    );
    assert!(!partial.join("study.csv").exists());

    // shards of another study are refused
    let other = write(
        &d,
        "o.toml",
        &SWEEP_STUDY.replace("seeds = [1, 2, 3]", "seeds = [1, 2, 4]"),
    );
    let mixed = d.join("mixed");
    run_shard(&cfg, &mixed, "1/2");
    run_shard(&other, &mixed, "2/2");
    let o = collect(&[&mixed], &mixed);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("is not of study"));
}

#[test]
fn slurm_writes_an_array_script_per_shard() {
    let d = scratch("slurm-script");
    let cfg = write(&d, "s.toml", SWEEP_STUDY);
    let out = d.join("study");
    let o = bin()
        .args([
            "slurm",
            "--shards",
            "5",
            "--cpus-per-task",
            "2",
            "--partition",
            "short",
            "--out",
        ])
        .arg(&out)
        .arg(&cfg)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = std::fs::read_to_string(out.join("slurm/shards.sbatch")).unwrap();
    assert!(
        s.contains("#SBATCH --array=1-5\n") && s.contains("#SBATCH --cpus-per-task=2\n"),
        "{s}"
    );
    assert!(
        s.contains("--shard \"${SLURM_ARRAY_TASK_ID}/5\" --jobs \"${SLURM_CPUS_PER_TASK:-1}\""),
        "{s}"
    );
    let c = std::fs::read_to_string(out.join("slurm/collect.sbatch")).unwrap();
    assert!(
        c.contains(" collect ") && c.contains("#SBATCH --partition=short"),
        "{c}"
    );
    // a resubmission list outside 1..=N is refused
    let o = bin()
        .args(["slurm", "--shards", "5", "--array", "7", "--out"])
        .arg(&out)
        .arg(&cfg)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn sweep_folder_name_cannot_be_reused() {
    let d = scratch("sweep-name-clash");
    let cfg = write(
        &d,
        "c.toml",
        "[[experiment]]\nname = \"qc\"\nkind = \"quarter-car\"\n[experiment.sweep]\ngrid = { m_c = [80.0, 90.0] }\n\n[[experiment]]\nname = \"qc\"\nkind = \"quarter-car\"\n",
    );
    let err = invalid(&cfg);
    assert!(
        err.contains("c.toml:8") && err.contains("the sweep at"),
        "{err}"
    );
}

/// Issue 15, item 5's property: random configs built from the documented keys, with values
/// drawn across and beyond their documented ranges (negative, zero, tiny, huge, NaN-free
/// TOML numbers), either run within the budget given on the command line or fail with an
/// error naming a key (a backticked dotted key in the message) - never a panic (exit 101),
/// a signal, or a run past the limits. Kinds: road, quarter-car and optimise on test
/// problems (cheap enough for tens of cases in the debug binary). `PROPTEST_CASES` sets
/// the number of configs (default 24); the generator is a fixed-seed xorshift, so a failure
/// reproduces, and the failing config is printed.
#[test]
fn random_documented_configs_run_within_the_budget_or_name_a_key() {
    let d = scratch("random-configs");
    let cases: usize = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(24);
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    // a number across and beyond a documented range [lo, hi]
    let value = |lo: f64, hi: f64, next: &mut dyn FnMut() -> u64| -> String {
        let u = (next() >> 11) as f64 / (1u64 << 53) as f64;
        let x = match next() % 8 {
            0 => -u * hi.abs().max(1.0),
            1 => 0.0,
            2 => hi * (1.0 + 1e3 * u),
            3 => lo * 1e-6,
            _ => lo + u * (hi - lo),
        };
        format!("{x:?}")
    };
    let int = |lo: u64, hi: u64, next: &mut dyn FnMut() -> u64| -> String {
        match next() % 6 {
            0 => "0".into(),
            1 => (hi * 1000 + next() % 1000).to_string(),
            _ => (lo + next() % (hi - lo + 1)).to_string(),
        }
    };
    let (mut ran, mut refused) = (0, 0);
    for case in 0..cases {
        let name = format!("c{case}");
        let body = match next() % 3 {
            0 => format!(
                "kind = \"road\"\n[experiment.road]\nclass = \"{}\"\nlength_m = {}\nspacing_m = {}\n\
                 waviness = {}\nseed = {}\nmethod = \"{}\"\n",
                ["A", "C", "E", "H"][(next() % 4) as usize],
                value(10.0, 5000.0, &mut next),
                value(0.01, 0.5, &mut next),
                value(1.5, 3.0, &mut next),
                next() % 100,
                if next() % 4 == 0 { "sines" } else { "fft" },
            ),
            1 => format!(
                "kind = \"quarter-car\"\n[experiment.quarter-car]\nm_c = {}\nm_w = {}\nk_t = {}\n\
                 k_s = {}\nc_s = {}\nsweep_c_s = [{}, {}, {}]\n",
                value(50.0, 150.0, &mut next),
                value(5.0, 30.0, &mut next),
                value(5e4, 3e5, &mut next),
                value(5e3, 5e4, &mut next),
                value(100.0, 5000.0, &mut next),
                value(10.0, 500.0, &mut next),
                value(1000.0, 5000.0, &mut next),
                int(2, 60, &mut next),
            ),
            _ => format!(
                "kind = \"optimise\"\n[experiment.optimise]\nproblem = \"{}\"\n\
                 [experiment.optimise.nsga2]\npopulation_size = {}\nmax_generations = {}\n\
                 seed = {}\ncrossover_eta = {}\n",
                ["zdt1", "zdt2", "dtlz2", "srn", "bnh"][(next() % 5) as usize],
                int(4, 40, &mut next),
                int(1, 10, &mut next),
                next() % 10,
                value(2.0, 30.0, &mut next),
            ),
        };
        let text = format!("[[experiment]]\nname = \"{name}\"\n{body}");
        let cfg = write(&d, &format!("{name}.toml"), &text);
        let out = bin()
            .arg("run")
            .arg("--out")
            .arg(d.join("out"))
            .arg("--max-work")
            .arg("2e8")
            .arg("--max-memory")
            .arg("512MiB")
            .arg(&cfg)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        match out.status.code() {
            Some(0) => {
                ran += 1;
                assert!(
                    d.join(format!("out/{name}/summary.json")).is_file(),
                    "case {case}: exit 0 without a summary\n{text}"
                );
            }
            Some(1 | 2) => {
                refused += 1;
                assert!(
                    err.contains('`') && err.contains("error"),
                    "case {case}: an error that names no key:\n{err}\n{text}"
                );
            }
            other => panic!("case {case}: exit {other:?} (a panic or a signal)\n{err}\n{text}"),
        }
    }
    eprintln!("{cases} random configs: {ran} ran, {refused} refused naming a key");
    // the generator reaches both sides of the documented ranges
    assert!(
        cases < 12 || (ran > 0 && refused > 0),
        "{ran} ran, {refused} refused"
    );
}

/// `kind = "uncertainty"` (issue 20, item 4) on the fixture jump: the same summary, tables
/// and indices on 1 and 2 threads; each number's nominal value is the `estimate` kind's
/// summary of the same lap exactly; every output is written; and a bad spread or a rider
/// parameter the rider model does not read is a configuration error naming its key.
#[test]
fn uncertainty_kind_is_deterministic_and_its_nominal_is_the_estimate() {
    let d = scratch("uncertainty");
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/laps/jump.mcap");
    let file = format!("{:?}", file.display().to_string());
    let cfg = write(
        &d,
        "u.toml",
        &format!(
            "[[experiment]]\nname = \"e\"\nkind = \"estimate\"\n[experiment.estimate]\nfile = {file}\n\n\
             [[experiment]]\nname = \"u\"\nkind = \"uncertainty\"\n\
             [experiment.uncertainty.estimate]\nfile = {file}\n\
             [experiment.uncertainty.ensemble]\nmembers = 4\nseed = 5\nsobol_samples = 2\n\
             [experiment.uncertainty.ensemble.bike]\nchassis_mass = 2.0\n\
             [experiment.uncertainty.ensemble.layout]\nseat_x = 0.01\n\
             [experiment.uncertainty.ensemble.rider]\nmass = 3.0\n\
             [experiment.uncertainty.ensemble.noise]\naccelerometer = 0.05\n\
             [experiment.uncertainty.ensemble.bias]\na1_seat_z = 0.05\n"
        ),
    );
    let files = [
        "u/summary.json",
        "u/uncertainty.csv",
        "u/members.csv",
        "u/sobol.csv",
    ];
    let mut outs = Vec::new();
    for jobs in ["1", "2"] {
        let out_dir = d.join(format!("out{jobs}"));
        let o = bin()
            .args(["run", "--fresh", "--jobs", jobs, "--out"])
            .arg(&out_dir)
            .arg(&cfg)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        outs.push(
            files
                .map(|f| std::fs::read_to_string(out_dir.join(f)).unwrap())
                .to_vec(),
        );
        for f in ["u/spread.svg", "u/sobol.svg"] {
            assert!(out_dir.join(f).is_file(), "{f} missing");
        }
    }
    assert_eq!(outs[0], outs[1]);
    let u = read_json(&d.join("out1/u/summary.json"));
    let e = read_json(&d.join("out1/e/summary.json"));
    assert_eq!(u["estimates"], 4 + 1 + 2 * (5 + 2));
    assert_eq!(u["sobol"]["evaluations"], 2 * (5 + 2));
    assert_eq!(u["factors"].as_array().unwrap().len(), 5);
    for (name, pointer) in [
        ("rms4_accel_m_s2", "/rms4_accel_m_s2"),
        ("rms8_normal_n.front", "/rms8_normal_n/front"),
        ("rms8_normal_n.total", "/rms8_normal_n/total"),
        ("detachments.rear", "/detachments/rear"),
        ("flying_time_s.both", "/flying_time_s/both"),
    ] {
        let nominal = u["numbers"][name]["nominal"].as_f64().unwrap();
        assert_eq!(
            nominal,
            e.pointer(pointer).unwrap().as_f64().unwrap(),
            "{name}"
        );
    }
    let std = u["numbers"]["rms8_normal_n.total"]["std"].as_f64().unwrap();
    assert!(std > 0.0, "{u}");
    // errors name the key
    for (bad, key) in [
        (
            "[experiment.uncertainty.ensemble.bike]\ncom_height = -0.1\n",
            "uncertainty.ensemble.bike.com_height",
        ),
        (
            "[experiment.uncertainty.ensemble.rider]\nk_leg = 100.0\n",
            "uncertainty.ensemble.rider.k_leg",
        ),
        (
            "[experiment.uncertainty.ensemble]\nmembers = 1\n",
            "uncertainty.ensemble.members",
        ),
    ] {
        let cfg = write(
            &d,
            "bad.toml",
            &format!(
                "[[experiment]]\nname = \"u\"\nkind = \"uncertainty\"\n\
                 [experiment.uncertainty.estimate]\nfile = {file}\n{bad}"
            ),
        );
        let err = invalid(&cfg);
        assert!(err.contains(key), "{key}: {err}");
    }
}

/// Provenance (issue 15): `summary.json` names the tool, the commit, the resolved config's
/// hash and every input file with its SHA-256; every MCAP carries the same in a metadata
/// record; a rerun into the folder names what changed; a checkpoint is refused when an
/// input file changed.
#[test]
fn provenance_in_summary_and_mcap_and_compared_by_reruns() {
    use sha2::{Digest, Sha256};
    let (d, cfg) = estimate_setup(
        "provenance",
        &format!(
            "{ESTIMATE_CSV_CHANNELS}[experiment.estimate.channels]\ngamma2 = {{ channel = \"pitch\", unit = \"deg\" }}\n\
             v3 = {{ channel = \"speed\", unit = \"m/s\" }}\n"
        ),
    );
    let hex = |b: &[u8]| -> String {
        Sha256::digest(b)
            .iter()
            .map(|x| format!("{x:02x}"))
            .collect()
    };
    let out = d.join("out");
    let first = run(&cfg, &out, true);
    assert!(!first.contains("replacing the outputs"), "{first}");
    let s = read_json(&out.join("e/summary.json"));
    let p = &s["provenance"];
    assert_eq!(p["tool"], concat!("suspension ", env!("CARGO_PKG_VERSION")));
    assert!(!p["commit"].as_str().unwrap().is_empty(), "{p}");
    let config = p["config_sha256"].as_str().unwrap();
    assert!(
        config.len() == 64 && config.bytes().all(|b| b.is_ascii_hexdigit()),
        "{p}"
    );
    let log = std::fs::read(d.join("log.csv")).unwrap();
    assert_eq!(p["inputs"].as_array().unwrap().len(), 1, "{p}");
    assert_eq!(p["inputs"][0]["path"], "log.csv");
    assert_eq!(p["inputs"][0]["bytes"], log.len());
    assert_eq!(p["inputs"][0]["sha256"], hex(&log).as_str());
    // The MCAP's provenance record is outside the chunks (uncompressed): its values are in
    // the file's bytes (the record's layout is checked in telemetry's own test).
    let mcap = std::fs::read(out.join("e/estimate.mcap")).unwrap();
    let has = |needle: &str| mcap.windows(needle.len()).any(|w| w == needle.as_bytes());
    assert!(has("provenance") && has(config) && has(&hex(&log)) && has("input.0.path"));
    // the same run again: nothing to say; then an edited log is named
    let again = run(&cfg, &out, true);
    assert!(!again.contains("replacing the outputs"), "{again}");
    let text = String::from_utf8(log)
        .unwrap()
        .replacen(",0,0,", ",0.0,0,", 1);
    std::fs::write(d.join("log.csv"), text).unwrap();
    let changed = run(&cfg, &out, true);
    assert!(
        changed.contains("replacing the outputs of an earlier run (changed: input log.csv)"),
        "{changed}"
    );
    // The reference front is read after the search, for the IGD only: editing it does not
    // stop a resume (the checkpoint's fingerprint holds the inputs read before the search -
    // none for every shipped kind), but the rerun says that the input changed.
    write(&d, "front.csv", "0,1\n1,0\n");
    let opt = |gens: usize| {
        one(
            "fp",
            "optimise",
            &format!(
                "problem = \"zdt1\"\nreference_front = \"front.csv\"\n\
                 nsga2 = {{ population_size = 8, max_generations = {gens} }}"
            ),
        )
    };
    run(&write(&d, "o5.toml", &opt(5)), &out, true);
    write(&d, "front.csv", "0,1\n0.5,0.5\n1,0\n");
    let log = run(&write(&d, "o9.toml", &opt(9)), &out, false);
    assert!(
        log.contains("resumed from the checkpoint of generation 5"),
        "{log}"
    );
    assert!(
        log.contains("(changed: the resolved config, input front.csv)"),
        "{log}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// An error on one element of an array value names the array's line, not the experiment's
/// first line (issue 15: "line 1 for nested tables").
#[test]
fn an_array_element_error_names_the_arrays_line() {
    let d = scratch("element-line");
    let cfg = write(
        &d,
        "o.toml",
        "[[experiment]]\nname = \"a\"\nkind = \"optimise\"\n[experiment.optimise]\nproblem = \"suspension\"\n\
         [experiment.optimise.nsga2]\npopulation_size = 8\nmax_generations = 1\n\
         [experiment.optimise.suspension.space]\ninerter_max_kg = [10.0, -1.0]\n",
    );
    let err = invalid(&cfg);
    assert!(
        err.contains(
            "o.toml:10: experiment `a`, key `optimise.suspension.space.inerter_max_kg[1]`"
        ),
        "{err}"
    );
}

/// `mode = "stream"` of the estimate (issue 16: constant memory): on the lap fixture,
/// with the mean corrections off in both modes (the stream's running means are not the
/// batch's per-lap means; `docs/validation/estimator.md`), the stream writes the batch's
/// files and summary keys (and `mode`), its rms8 of the normal forces within 1 % of the
/// batch's (measured 0.5 %: the first and last samples, held by the stream, reflected by
/// the batch), the same detachment counts within one, and a `truth_comparison`. The CSV
/// log of a bike at rest streams too (read whole: CSV has no stream reader), its total
/// normal force within 1 % of the batch's (see there). Rider A is refused naming `mode`; the key is left
/// out of `config.resolved.toml` at its default.
#[test]
fn estimate_stream_mode_gives_the_batch_files() {
    let d = scratch("estimate-stream");
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/laps/lap.mcap");
    let cfg = |name: &str, keys: &str| {
        write(
            &d,
            &format!("{name}.toml"),
            &format!(
                "[[experiment]]\nname = \"{name}\"\nkind = \"estimate\"\n[experiment.estimate]\n\
                 file = {:?}\n{keys}[experiment.estimate.preprocess]\nmean_correction = false\n",
                file.display().to_string()
            ),
        )
    };
    run(&cfg("batch", ""), &d.join("out"), false);
    run(&cfg("stream", "mode = \"stream\"\n"), &d.join("out"), false);
    let (b, s) = (
        read_json(&d.join("out/batch/summary.json")),
        read_json(&d.join("out/stream/summary.json")),
    );
    let keys = |v: &serde_json::Value| -> Vec<String> {
        let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
        k.retain(|k| k != "mode" && k != "name");
        k.sort();
        k
    };
    assert_eq!(keys(&b), keys(&s));
    assert_eq!(s["mode"], "stream");
    assert_eq!(s["records"], b["records"]);
    for end in ["front", "rear"] {
        let (x, y) = (
            s["rms8_normal_n"][end].as_f64().unwrap(),
            b["rms8_normal_n"][end].as_f64().unwrap(),
        );
        assert!((x - y).abs() < 0.01 * y, "{end}: stream {x}, batch {y}");
        let (x, y) = (
            s["detachments"][end].as_i64().unwrap(),
            b["detachments"][end].as_i64().unwrap(),
        );
        assert!((x - y).abs() <= 1, "{end}: detachments {x} vs {y}");
    }
    assert!(s["truth_comparison"]["N_f"]["raw"]["rms_error_over_rms_truth"].is_number());
    // the latency of what ran: the block FIRs' (the direct linear-phase streamer's 0.196 s
    // plus the hops of the lowpass and differentiator blocks, 1758 + 1710 samples at
    // 1600 Hz: 2.36 s); the online streamer's stays beside it, and the batch has none
    let lat = s["preprocessing"]["stream_latency_s"].as_f64().unwrap();
    assert!((lat - 2.36375).abs() < 1e-9, "stream latency {lat} s");
    assert_eq!(
        s["preprocessing"]["streaming_latency_s"],
        b["preprocessing"]["streaming_latency_s"]
    );
    assert!(b["preprocessing"].get("stream_latency_s").is_none());
    let files = |dir: &str| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d.join("out").join(dir))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(files("batch"), files("stream"));
    let log = telemetry::mcap_log::read_mcap_file(&d.join("out/stream/estimate.mcap")).unwrap();
    assert_eq!(log.sample_rate_hz(), 200.0);
    assert_eq!(log.channels().len(), 26);
    let resolved = std::fs::read_to_string(d.join("out/batch/config.resolved.toml")).unwrap();
    assert!(!resolved.contains("\nmode = "), "{resolved}");
    let resolved = std::fs::read_to_string(d.join("out/stream/config.resolved.toml")).unwrap();
    assert!(resolved.contains("mode = \"stream\""), "{resolved}");
    // mode = "auto" (the default, as `batch` above: no `mode` key in its summary) streams
    // when the batch's peak (500 B per sample) would exceed the experiment's memory limit:
    // then its summary is the stream's, key for key and value for value
    assert!(b.get("mode").is_none(), "the default ran the batch");
    let records = b["records"].as_u64().unwrap();
    let gib = (records * 250) as f64 / (1u64 << 30) as f64;
    let auto = write(
        &d,
        "auto.toml",
        &format!(
            "[[experiment]]\nname = \"auto\"\nkind = \"estimate\"\nmax_memory_gib = {gib:e}\n\
             [experiment.estimate]\nfile = {:?}\n[experiment.estimate.preprocess]\n\
             mean_correction = false\n",
            file.display().to_string()
        ),
    );
    let note = run(&auto, &d.join("out"), false);
    assert!(
        note.contains("estimated as a stream (mode = \"auto\""),
        "{note}"
    );
    let mut a = read_json(&d.join("out/auto/summary.json"));
    let mut s2 = s.clone();
    for v in [&mut a, &mut s2] {
        let o = v.as_object_mut().unwrap();
        o.remove("name");
        o.remove("provenance");
    }
    assert_eq!(a, s2);
    // rider A needs the whole lap
    let err = invalid(&cfg("a", "mode = \"stream\"\nrider = { model = \"a\" }\n"));
    assert!(
        err.contains("a.toml:6") && err.contains("estimate.mode") && err.contains("rider A"),
        "{err}"
    );
    // a CSV log streams (read whole)
    let (d, cfg) = estimate_setup(
        "estimate-stream-csv",
        &format!(
            "{ESTIMATE_CSV_CHANNELS}[experiment.estimate.channels]\ngamma2 = {{ channel = \"pitch\", unit = \"deg\" }}\n\
             v3 = {{ channel = \"speed\", unit = \"m/s\" }}\n"
        ),
    );
    let text = std::fs::read_to_string(&cfg).unwrap().replace(
        "format = \"csv\"\n",
        "format = \"csv\"\nmode = \"stream\"\n",
    );
    let scfg = write(&d, "s.toml", &text.replace("name = \"e\"", "name = \"s\""));
    run(&cfg, &d.join("out"), false);
    run(&scfg, &d.join("out"), false);
    let (b, s) = (
        read_json(&d.join("out/e/summary.json")),
        read_json(&d.join("out/s/summary.json")),
    );
    let (x, y) = (
        s["rms8_normal_n"]["total"].as_f64().unwrap(),
        b["rms8_normal_n"]["total"].as_f64().unwrap(),
    );
    // the log's constant offsets (a7, a8 against the bike's caster) are learnt by the
    // stream's running means over their 10 s time constant, by the batch at once: on this
    // 2 s log 0.7 % apart (measured)
    assert!((x - y).abs() < 0.01 * y, "at rest: stream {x}, batch {y}");
}
