//! An ISO 8608 class D road from Rust with `road` alone (thesis 2.2.2, App. A.2): synthesise
//! 1 km at 5 cm by inverse FFT ([`IsoRoad`]), estimate its PSD by Welch's method and fit the
//! class back (the `road` kind's numbers, without the CLI).
//!
//! `cargo run -p road --example iso_road_psd`
#![allow(clippy::unwrap_used, clippy::expect_used)] // an example: a panic is a failed run

use road::iso8608::{IsoClass, N0};
use road::spectrum::{FitOptions, WelchOptions, fit_class, welch_profile};
use road::synthesis::IsoRoad;

fn main() -> Result<(), road::Error> {
    let iso = IsoRoad::new(IsoClass::D, 1000.0, 0.05, 42, 0);
    let road = iso.synthesize()?;
    let spectrum = welch_profile(&road, &WelchOptions::for_length(road.len()))?;
    let fit = fit_class(&spectrum, &FitOptions::default())?;
    let rms = (road.z().iter().map(|z| z * z).sum::<f64>() / road.len() as f64).sqrt();
    println!(
        "class {} road: {} samples over {} m, rms {:.1} mm",
        iso.class,
        road.len(),
        iso.length,
        rms * 1e3
    );
    println!(
        "Welch: {} segments, resolution {:.4} cycles/m",
        spectrum.segments, spectrum.resolution
    );
    println!(
        "G_d(n0 = {N0} cycles/m): target {:.3e} m^3, fitted {:.3e} m^3; waviness {:.2}; class {}",
        iso.psd()?.eval(N0),
        fit.gd_n0,
        fit.waviness,
        fit.class
    );
    Ok(())
}
