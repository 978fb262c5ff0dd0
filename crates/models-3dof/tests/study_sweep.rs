//! The index study's sweep: deterministic for any thread count, finite indices, the
//! settings round-trip through TOML with documented defaults.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use models_3dof::study::{IndexKey, RatioSweep, RiderVariant, StudySettings, run_study};

/// A small study: all four excitations (shortened runs), three ratios, both riders.
fn small() -> StudySettings {
    StudySettings {
        damping_ratios: RatioSweep {
            start: 0.1,
            stop: 0.9,
            step: 0.4,
        },
        continuous: models_3dof::study::ContinuousWindow {
            duration_s: 1.5,
            discard_s: 0.5,
        },
        impulse: models_3dof::study::ImpulseWindow {
            duration_s: 4.0,
            settle_band_m: 1e-3,
        },
        ..Default::default()
    }
}

/// The same table, bit for bit, on 1 and 3 threads (rayon's order-preserving collect;
/// every run is independent of scheduling).
#[test]
fn same_table_for_any_thread_count() {
    let params = small().check().unwrap();
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let one = pool(1).install(|| run_study(&params)).unwrap();
    let three = pool(3).install(|| run_study(&params)).unwrap();
    assert_eq!(one.rows.len(), 4 * 2 * 3);
    // bitwise: compare the f64 bit patterns of every index
    for (a, b) in one.rows.iter().zip(&three.rows) {
        for k in IndexKey::ALL {
            assert_eq!(a.index(k).to_bits(), b.index(k).to_bits(), "{k:?} {a:?}");
        }
    }
    assert_eq!(one, three);
}

/// Every index is finite and positive (flying time non-negative), the generalised means
/// are ordered rms < rms4 < rms8 < max for the varying tyre force (thesis 2.3.2, [67]),
/// each group reports the nine minima, and traces exist at the minimising ratios.
#[test]
fn small_sweep_gives_finite_ordered_indices() {
    let r = run_study(&small().check().unwrap()).unwrap();
    for row in &r.rows {
        assert!(row.finished, "{row:?}");
        for k in IndexKey::ALL {
            let v = row.index(k);
            assert!(v.is_finite(), "{k:?} = {v} in {row:?}");
            if k == IndexKey::FlytN {
                assert!(v >= 0.0);
            } else {
                assert!(v > 0.0, "{k:?} = {v}");
            }
        }
        assert!(row.rms_n < row.rms4_n && row.rms4_n < row.rms8_n && row.rms8_n < row.max_n);
        assert!(row.rms_a < row.rms4_a && row.rms4_a < row.max_a);
        assert!(row.rms_aw < row.rms4_aw);
    }
    assert_eq!(r.minima.len(), 8);
    for g in &r.minima {
        assert_eq!(g.minima.len(), 9);
        for m in &g.minima {
            let t = r
                .traces
                .iter()
                .find(|t| {
                    t.excitation == g.excitation
                        && t.rider == g.rider
                        && t.damping_ratio == m.damping_ratio
                })
                .expect("trace at minimum");
            assert!(t.minimises.contains(&m.key));
            assert_eq!(t.signals.t.len(), t.signals.n.len());
        }
    }
    // roads: the window starts after the discarded part; landings start at 0
    let road = r
        .rows_of("weak-continuous", RiderVariant::Elastic)
        .next()
        .unwrap();
    assert!((road.window_start_s - 0.5).abs() < 1e-12);
    let landing = r
        .rows_of("weak-impulse", RiderVariant::Rigid)
        .next()
        .unwrap();
    assert_eq!(landing.window_start_s, 0.0);
}

/// The defaults are the documented ones and the settings round-trip through TOML; an
/// unknown key is rejected.
#[test]
fn settings_round_trip_and_reject_unknown_keys() {
    let s = StudySettings::default();
    assert_eq!(s.damping_ratios.values().unwrap().len(), 20);
    assert_eq!(s.excitations.len(), 4);
    assert_eq!(s.output_rate_hz, 1600.0);
    assert_eq!(
        (s.continuous.duration_s, s.continuous.discard_s),
        (5.0, 1.0)
    );
    assert_eq!(
        (s.impulse.duration_s, s.impulse.settle_band_m),
        (10.0, 1e-3)
    );
    let text = toml::to_string(&s).unwrap();
    let back: StudySettings = toml::from_str(&text).unwrap();
    assert_eq!(back, s);
    let empty: StudySettings = toml::from_str("").unwrap();
    assert_eq!(empty, s);
    assert!(toml::from_str::<StudySettings>("rtoll = 1e-6").is_err());
    let custom: StudySettings = toml::from_str(
        r#"
        riders = ["rigid"]
        [damping_ratios]
        step = 0.1
        [[excitations]]
        name = "jump"
        kind = "landing"
        speed_m_s = 2.5
        "#,
    )
    .unwrap();
    assert_eq!(custom.riders, vec![RiderVariant::Rigid]);
    assert_eq!(custom.damping_ratios.values().unwrap().len(), 10);
    assert!(custom.check().is_ok());
    assert!(
        toml::from_str::<StudySettings>(
            "[[excitations]]\nname = \"x\"\nkind = \"landing\"\nspeed_m_s = 1.0\nspeed = 2.0\n"
        )
        .is_err()
    );
}
