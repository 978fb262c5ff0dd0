//! rms4 and VDV of my accelerometer signal, with `metrics` alone.
//!
//! `cargo run -p metrics --example rms4_vdv -- [FILE [RATE_HZ]]`: FILE holds one vertical
//! acceleration sample \[m/s^2\] per line (a header line or blank lines are skipped), at
//! RATE_HZ (default 1600 Hz). Without FILE, a signal is built: 10 s of a seat bouncing at
//! 2 Hz (1 m/s^2) with a 0.1 s landing shock of 15 m/s^2 every 2.5 s.
//!
//! Prints the rms, rms4 and rms8 (thesis eq. 2.1.12-2.1.13), the vibration dose value
//! $VDV = (\Delta t \sum a_i^4)^{1/4}$ (eq. 2.1.5), the crest factor, and the rms of the ISO
//! 2631-1 $W_k$-weighted signal (App. A.4). `metrics` reads no files: the file is read
//! here with `std::fs`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // an example: a panic is a failed run

use metrics::means::{rms, rms4, rms8};
use metrics::vibration::{crest_factor, vdv};
use metrics::weighting::{Weighting, weight};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let fs: f64 = match args.get(1) {
        Some(r) => r.parse()?,
        None => 1600.0,
    };
    let a: Vec<f64> = match args.first() {
        Some(path) => std::fs::read_to_string(path)?
            .lines()
            .filter_map(|l| l.trim().parse::<f64>().ok())
            .collect(),
        None => (0..(10.0 * fs) as usize)
            .map(|i| {
                let t = i as f64 / fs;
                let shock = if t % 2.5 < 0.1 {
                    15.0 * (std::f64::consts::PI * (t % 2.5) / 0.1).sin()
                } else {
                    0.0
                };
                (std::f64::consts::TAU * 2.0 * t).sin() + shock
            })
            .collect(),
    };
    println!(
        "{} samples at {fs} Hz ({:.2} s)",
        a.len(),
        a.len() as f64 / fs
    );
    println!("rms           {:.4} m/s^2", rms(&a)?);
    println!("rms4          {:.4} m/s^2", rms4(&a)?);
    println!("rms8          {:.4} m/s^2", rms8(&a)?);
    println!("VDV           {:.4} m/s^1.75", vdv(&a, fs)?);
    println!("crest factor  {:.3}", crest_factor(&a)?);
    let wk = weight(&a, Weighting::Wk, fs)?;
    println!("Wk-weighted rms {:.4} m/s^2 (ISO 2631-1)", rms(&wk)?);
    Ok(())
}
