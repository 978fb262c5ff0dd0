//! Criterion benchmarks of `core_math::ode`: the linear 3-DOF vertical chain rider - chassis -
//! wheel - ground (masses 24, 57, 12 kg; stiffness 26464, 15961, 150000 N/m; damping 483,
//! 966, 100 Ns/m; thesis Table A.3.1), released with a downward velocity of 1 m/s on all
//! bodies, over 5 s with output at 1600 Hz (8001 samples written into a preallocated buffer).
//!
//! `CARGO_TARGET_DIR=/work/main/target cargo bench -p core-math --bench ode`
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use core_math::ode::{
    Direction, Dopri5, EventSpec, Events, Grid, NoOutput, Rk4, Settings, Solution, System,
};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

/// State [z_r, z_c, z_w, v_r, v_c, v_w]: displacements from static equilibrium [m], up
/// positive, and velocities [m/s].
struct Chain3 {
    m: [f64; 3],
    k: [f64; 3],
    c: [f64; 3],
}

impl System<6> for Chain3 {
    #[inline]
    fn rhs(&mut self, _t: f64, y: &[f64; 6], dy: &mut [f64; 6]) {
        let [zr, zc, zw, vr, vc, vw] = *y;
        let f_rider = self.k[0] * (zr - zc) + self.c[0] * (vr - vc);
        let f_susp = self.k[1] * (zc - zw) + self.c[1] * (vc - vw);
        let f_tyre = self.k[2] * zw + self.c[2] * vw;
        dy[0] = vr;
        dy[1] = vc;
        dy[2] = vw;
        dy[3] = -f_rider / self.m[0];
        dy[4] = (f_rider - f_susp) / self.m[1];
        dy[5] = (f_susp - f_tyre) / self.m[2];
    }
}

const CHAIN: Chain3 = Chain3 {
    m: [24.0, 57.0, 12.0],
    k: [26464.0, 15961.0, 150000.0],
    c: [483.0, 966.0, 100.0],
};
const Y0: [f64; 6] = [0.0, 0.0, 0.0, -1.0, -1.0, -1.0];
const T_END: f64 = 5.0;
const FS: f64 = 1600.0;

fn bench_ode(c: &mut Criterion) {
    let dopri = Dopri5::new(Settings::new(1e-6, 1e-9)).unwrap();
    let grid = Grid::Uniform {
        start: 0.0,
        dt: 1.0 / FS,
    };
    let mut buf: Vec<[f64; 6]> = Vec::with_capacity((T_END * FS) as usize + 1);

    // One run outside the timing, for the counts.
    let mut sys = CHAIN;
    let sol: Solution<6> = dopri
        .integrate(&mut sys, (0.0, T_END), &Y0, grid, &mut NoOutput)
        .unwrap();
    eprintln!("dopri5 3dof 5 s rtol 1e-6: {:?}", sol.stats);

    let mut g = c.benchmark_group("dopri5");
    g.bench_function("3dof_5s_1600hz", |b| {
        b.iter(|| {
            buf.clear();
            let mut sys = CHAIN;
            let sol = dopri
                .integrate(
                    &mut sys,
                    (0.0, black_box(T_END)),
                    black_box(&Y0),
                    grid,
                    &mut |_t: f64, y: &[f64; 6]| buf.push(*y),
                )
                .unwrap();
            black_box((sol.y, buf.len()))
        })
    });
    g.bench_function("3dof_5s_final_state", |b| {
        b.iter(|| {
            let mut sys = CHAIN;
            let sol = dopri
                .integrate(
                    &mut sys,
                    (0.0, black_box(T_END)),
                    black_box(&Y0),
                    Grid::None,
                    &mut NoOutput,
                )
                .unwrap();
            black_box(sol.y)
        })
    });
    g.bench_function("3dof_5s_1600hz_tyre_event", |b| {
        // Non-terminal sign changes of the tyre deflection (wheel above its equilibrium).
        let mut events = Events::new(
            |_t: f64, y: &[f64; 6], g: &mut [f64; 1]| g[0] = y[2],
            [EventSpec::new(Direction::Both, false)],
        );
        b.iter(|| {
            buf.clear();
            let mut sys = CHAIN;
            let sol = dopri
                .integrate_with_events(
                    &mut sys,
                    (0.0, black_box(T_END)),
                    black_box(&Y0),
                    grid,
                    &mut |_t: f64, y: &[f64; 6]| buf.push(*y),
                    &mut events,
                )
                .unwrap();
            black_box((sol.y, sol.stats.events, buf.len()))
        })
    });
    g.finish();

    let rk4 = Rk4::new(1.0 / FS).unwrap();
    let mut g = c.benchmark_group("rk4");
    g.bench_function("3dof_5s_1600hz", |b| {
        b.iter(|| {
            buf.clear();
            let mut sys = CHAIN;
            let sol = rk4
                .integrate(
                    &mut sys,
                    (0.0, black_box(T_END)),
                    black_box(&Y0),
                    Grid::Steps,
                    &mut |_t: f64, y: &[f64; 6]| buf.push(*y),
                )
                .unwrap();
            black_box((sol.y, buf.len()))
        })
    });
    g.finish();
}

criterion_group!(benches, bench_ode);
criterion_main!(benches);
