//! The indices do not depend on the integrator's tolerance at the study's settings:
//! rtol 1e-6 (the study, and the scipy reference) against rtol 1e-9, atol 1e-11, for every
//! excitation at a low and the nominal damping ratio.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use models_3dof::study::{IndexKey, RiderVariant, StudySettings, run_one};

/// Bound: 1e-3 relative on every index. Measured (this test prints it): the weak road
/// <= 1.2e-6, the landings <= 3.4e-5 and the strong road <= 8.5e-5, the worst always a
/// peak (max|a| or max N), whose sample moves with the trajectory's O(rtol) error times the
/// sharpness of an impact or re-contact (tyre switch width y0 = 0.1 mm). The bound is ten
/// times the worst. Most indices change by ~1e-2 between neighbouring ratios of the sweep;
/// at a flat minimum (rms(N) on the weak road, 0.45 vs 0.50) the change is 1.7-1.9e-5, still
/// above the weak road's 1.2e-6.
#[test]
fn indices_converged_at_study_tolerance() {
    let base = StudySettings::default();
    let tight = StudySettings {
        rtol: 1e-9,
        atol: 1e-11,
        ..base.clone()
    };
    let (p, q) = (base.check().unwrap(), tight.check().unwrap());
    for e in 0..p.excitations.len() {
        for zeta in [0.1, 0.42] {
            let a = run_one(&p, e, RiderVariant::Elastic, zeta).unwrap().row;
            let b = run_one(&q, e, RiderVariant::Elastic, zeta).unwrap().row;
            let mut worst = (0.0f64, IndexKey::Vliet);
            for k in IndexKey::ALL {
                let (x, y) = (a.index(k), b.index(k));
                let scale = y.abs().max(1e-3); // flying time may be 0
                let rel = (x - y).abs() / scale;
                if rel > worst.0 {
                    worst = (rel, k);
                }
            }
            println!(
                "{} zeta {zeta}: worst relative difference {:.2e} ({:?})",
                a.excitation, worst.0, worst.1
            );
            assert!(worst.0 < 1e-3, "{} zeta {zeta}: {worst:?}", a.excitation);
        }
    }
}
