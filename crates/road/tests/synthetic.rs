//! Known answers on synthetic roads, over many seeds (not one lucky realisation).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use road::iso8608::{IsoClass, Psd};
use road::spectrum::{FitOptions, WelchOptions, fit_class, welch_profile};
use road::synthesis::{SynthesisSpec, synthesize_fft};

/// The task's known answer: on 2 km synthetic class-D profiles (0.05 m, ISO band, w = 2)
/// the fit recovers G_d(n0) within 10 % and w within 0.1; over 20 seeds, with every bin and
/// with 1/3-octave weighting. Prints the worst errors seen.
#[test]
fn class_d_fit_error_over_seeds() {
    let g0 = IsoClass::D.geometric_mean();
    let spec = SynthesisSpec::new(Psd::power_law(g0, 2.0).unwrap(), 2000.0, 0.05).unwrap();
    for bands in [None, Some(3)] {
        let (mut worst_g, mut worst_w) = (0.0f64, 0.0f64);
        for seed in 0..20 {
            let road = synthesize_fft(&spec, seed, 0).unwrap();
            let s = welch_profile(&road, &WelchOptions::for_length(road.len())).unwrap();
            let fit = fit_class(
                &s,
                &FitOptions {
                    bands_per_octave: bands,
                    ..FitOptions::default()
                },
            )
            .unwrap();
            let eg = fit.gd_n0 / g0 - 1.0;
            let ew = fit.waviness - 2.0;
            assert!(eg.abs() < 0.10, "seed {seed}: G_d(n0) error {eg}");
            assert!(ew.abs() < 0.10, "seed {seed}: w error {ew}");
            assert_eq!(fit.class, IsoClass::D);
            if eg.abs() > worst_g.abs() {
                worst_g = eg;
            }
            if ew.abs() > worst_w.abs() {
                worst_w = ew;
            }
        }
        eprintln!(
            "class D, 2 km, 20 seeds, bands {bands:?}: worst G_d(n0) error {:+.2} %, worst w error {:+.3}",
            worst_g * 100.0,
            worst_w
        );
    }
}
