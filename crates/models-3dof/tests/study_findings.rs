//! The qualitative findings of thesis section 2.3 (as listed in `docs/thesis-notes.md`,
//! "Section 2.3 findings") that this model reproduces robustly - with the default
//! settings and also under the sensitivity checks of `docs/validation/index-study.md`
//! (road seeds 1, 2, 3, 2016; settling bands 0.1-10 mm). Findings the model does not
//! reproduce (comfort minima of the weak road at 0.15-0.2, rms8 of the strong impulse at
//! ~0.30, accelerations peaking at 7-10 g at the comfort optimum) are documented there, not
//! asserted. Index values are compared on the sweep's grid (step 0.05).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use std::sync::OnceLock;

use models_3dof::study::{IndexKey, RiderVariant, StudyResult, StudySettings, run_study};

const RIDERS: [RiderVariant; 2] = [RiderVariant::Elastic, RiderVariant::Rigid];

/// The full default study (4 excitations x 20 ratios x 2 riders), run once.
fn study() -> &'static StudyResult {
    static R: OnceLock<StudyResult> = OnceLock::new();
    R.get_or_init(|| run_study(&StudySettings::default().check().unwrap()).unwrap())
}

fn argmin(excitation: &str, rider: RiderVariant, key: IndexKey) -> f64 {
    study()
        .group(excitation, rider)
        .and_then(|g| g.minimum(key))
        .unwrap_or_else(|| panic!("no minimum of {key:?} for {excitation} {rider:?}"))
        .damping_ratio
}

/// Thesis 2.3.1: under continuous excitation the comfort minima (rms and rms4 of weighted
/// and unweighted acceleration) lie at low damping, below the handling minima, which are
/// "around the experimental damping ratio of 0.42". Here comfort <= 0.25, handling
/// (rms and rms4 of N) in [0.3, 0.6] (seeds 1-3 give 0.35-0.5).
#[test]
fn continuous_comfort_below_handling_near_042() {
    for ex in ["weak-continuous", "strong-continuous"] {
        for rider in RIDERS {
            let comfort = [
                IndexKey::RmsAw,
                IndexKey::Rms4Aw,
                IndexKey::RmsA,
                IndexKey::Rms4A,
            ]
            .map(|k| argmin(ex, rider, k));
            let handling = [IndexKey::RmsN, IndexKey::Rms4N].map(|k| argmin(ex, rider, k));
            for c in comfort {
                assert!(c <= 0.25, "{ex} {rider:?}: comfort minimum at {c}");
                for h in handling {
                    assert!(c < h, "{ex} {rider:?}: comfort {c} >= handling {h}");
                }
            }
            for h in handling {
                assert!((0.3..=0.6).contains(&h), "{ex} {rider:?}: handling at {h}");
            }
        }
    }
}

/// Thesis 2.3.1: with continuous excitation the rms and rms4 minima coincide (here within
/// one step of the sweep, 0.05).
#[test]
fn continuous_rms_and_rms4_agree() {
    for ex in ["weak-continuous", "strong-continuous"] {
        for rider in RIDERS {
            for (a, b) in [
                (IndexKey::RmsAw, IndexKey::Rms4Aw),
                (IndexKey::RmsA, IndexKey::Rms4A),
            ] {
                let (x, y) = (argmin(ex, rider, a), argmin(ex, rider, b));
                assert!(
                    (x - y).abs() <= 0.05 + 1e-9,
                    "{ex} {rider:?} {a:?} {x} {b:?} {y}"
                );
            }
        }
    }
}

/// Thesis 2.3.1/2.3.3: the stationary Vliet index is minimal on the boundary of the sweep
/// (the highest damping ratio), "not representative of optimal performance".
#[test]
fn vliet_stationary_minimum_on_the_boundary() {
    for ex in ["weak-continuous", "strong-continuous"] {
        for rider in RIDERS {
            assert_eq!(argmin(ex, rider, IndexKey::Vliet), 1.0, "{ex} {rider:?}");
        }
    }
}

/// Thesis 2.3.1: on the weak road the wheel never leaves the ground, so every ratio is
/// "equally optimal" for the flying time (all 20 tied at 0).
#[test]
fn weak_road_never_flies() {
    for rider in RIDERS {
        let m = study()
            .group("weak-continuous", rider)
            .unwrap()
            .minimum(IndexKey::FlytN)
            .unwrap();
        assert_eq!((m.value, m.tied), (0.0, 20), "{rider:?}");
    }
}

/// Thesis 2.3.3: under strong continuous excitation "most rms accelerations are below 2 g"
/// (here all of them, every ratio and rider; seeds 1-3 give at most 1.6 g).
#[test]
fn strong_road_rms_acceleration_below_2g() {
    for rider in RIDERS {
        for row in study().rows_of("strong-continuous", rider) {
            assert!(row.rms_a < 2.0 * 9.81, "{row:?}");
        }
    }
}

/// Thesis 2.3.2: under impulses the low-order means of the tyre force (rms, rms4) are
/// minimal at very low damping (0.05; here <= 0.10) while rms8 is minimal at a higher
/// ratio; for the weak impulse at 0.25 (thesis) - here in [0.2, 0.4].
#[test]
fn impulse_force_means_minimal_at_low_damping_rms8_higher() {
    for ex in ["weak-impulse", "strong-impulse"] {
        for rider in RIDERS {
            let rms = argmin(ex, rider, IndexKey::RmsN);
            let rms4 = argmin(ex, rider, IndexKey::Rms4N);
            let rms8 = argmin(ex, rider, IndexKey::Rms8N);
            assert!(rms <= 0.1 && rms4 <= 0.1, "{ex} {rider:?}: {rms} {rms4}");
            assert!(rms8 > rms.max(rms4), "{ex} {rider:?}: rms8 at {rms8}");
        }
    }
    for rider in RIDERS {
        let rms8 = argmin("weak-impulse", rider, IndexKey::Rms8N);
        assert!((0.2..=0.4).contains(&rms8), "{rider:?}: {rms8}");
    }
}

/// Thesis 2.3.3: under impulses the unweighted-acceleration minima lie at higher damping
/// than the weighted ones (by 0.1 in the thesis; here by 0 to 0.1 for rms4).
#[test]
fn impulse_unweighted_minimum_not_below_weighted() {
    for ex in ["weak-impulse", "strong-impulse"] {
        for rider in RIDERS {
            let w = argmin(ex, rider, IndexKey::Rms4Aw);
            let u = argmin(ex, rider, IndexKey::Rms4A);
            assert!(
                u >= w && u - w <= 0.15,
                "{ex} {rider:?}: weighted {w} unweighted {u}"
            );
        }
    }
}

/// Every landing settles within its 10 s except, possibly, the least damped (zeta 0.05 of
/// the strong impulse decays as exp(-zeta omega_n t) from ~0.25 m).
#[test]
fn landings_settle() {
    for row in &study().rows {
        assert!(row.finished, "{row:?}");
        if row.excitation.contains("impulse") && row.damping_ratio > 0.05 {
            assert!(row.settled, "{row:?}");
            assert!(row.window_end_s < 10.0);
        }
    }
}
