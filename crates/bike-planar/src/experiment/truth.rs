//! The ground truth of a run as named channels with units ([`truth_channels`]) and the
//! headline numbers of a run ([`ExperimentSummary`]).

use serde::Serialize;

use super::{ExperimentResult, RunStatus, TruthSample, TruthSet};
use crate::Result;

/// One truth channel: a name, its unit and one value per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct TruthChannel {
    /// Name (`N_f`, `x_s_d`, ...).
    pub name: String,
    /// Unit (`N`, `N m`, `m/s`, ...).
    pub unit: String,
    /// One value per sample of the run.
    pub values: Vec<f64>,
}

/// The truth channels of `r` in `set`, in this order:
///
/// - always: `N_f N_r B_f B_r D_r` \[N\] (the estimator's $f_t$ on the chassis axes);
/// - `forces` and `full`: per wheel (`_f`, then `_r`) `Tx3` (signed tangential along
///   $x_3$), `Fx Fz` (ground on tyre, ground axes, z down), `N_road` and `F_long` (the forward
///   model's normal and longitudinal forces on the road axes) \[N\], `deflection` \[m\]
///   (negative: airborne), then `chain_tension` \[N\];
/// - always: `L_x L_z A_x A_z` \[N\] (rider on chassis, ground axes, z down), `S_f` \[N\]
///   (fork, along its axis) and `T_r` \[N m\] (rear, about the pivot), positive resisting
///   compression;
/// - `full`: `x_s z_s mu z_f alpha_r` \[m, rad\], their rates (`_d`) and accelerations
///   (`_dd`), the wheel spins `spin_r spin_f` \[rad/s\] and spin accelerations `spin_acc_r
///   spin_acc_f`, the controls `drive brake_front brake_rear` \[N m\], `aid_pitch` \[N m\],
///   `aid_z` \[N\], and with rider A `rider_rx rider_rz rider_vx rider_vz` \[m, m/s\].
pub fn truth_channels(r: &ExperimentResult, set: TruthSet) -> Vec<TruthChannel> {
    let col = |name: &str, unit: &str, f: &dyn Fn(&TruthSample) -> f64| TruthChannel {
        name: name.into(),
        unit: unit.into(),
        values: r.truth.iter().map(f).collect(),
    };
    let mut c = Vec::new();
    for (k, n) in ["N_f", "N_r", "B_f", "B_r", "D_r"].iter().enumerate() {
        c.push(col(n, "N", &|s| s.f_t[k]));
    }
    if set != TruthSet::Minimal {
        for (k, w) in ["f", "r"].iter().enumerate() {
            c.push(col(&format!("Tx3_{w}"), "N", &|s| s.tangential[k]));
            c.push(col(&format!("Fx_{w}"), "N", &|s| s.tyre_force[k][0]));
            c.push(col(&format!("Fz_{w}"), "N", &|s| s.tyre_force[k][1]));
            c.push(col(&format!("N_road_{w}"), "N", &|s| {
                s.eval.contact.normal[k]
            }));
            c.push(col(&format!("F_long_{w}"), "N", &|s| {
                s.eval.contact.longitudinal[k]
            }));
            c.push(col(&format!("deflection_{w}"), "m", &|s| {
                s.eval.contact.deflection[k]
            }));
        }
        c.push(col("chain_tension", "N", &|s| s.eval.chain_tension));
    }
    c.push(col("L_x", "N", &|s| s.eval.rider.l_x));
    c.push(col("L_z", "N", &|s| s.eval.rider.l_z));
    c.push(col("A_x", "N", &|s| s.eval.rider.a_x));
    c.push(col("A_z", "N", &|s| s.eval.rider.a_z));
    c.push(col("S_f", "N", &|s| s.eval.suspension[0]));
    c.push(col("T_r", "N m", &|s| s.eval.suspension[1]));
    if set != TruthSet::Full {
        return c;
    }
    let names = ["x_s", "z_s", "mu", "z_f", "alpha_r"];
    let units = ["m", "m", "rad", "m", "rad"];
    for k in 0..5 {
        let (n, u) = (names[k], units[k]);
        c.push(col(n, u, &|s| s.q[k]));
        c.push(col(&format!("{n}_d"), &format!("{u}/s"), &|s| s.qd[k]));
        c.push(col(&format!("{n}_dd"), &format!("{u}/s^2"), &|s| s.qdd[k]));
    }
    c.push(col("spin_r", "rad/s", &|s| s.spin[0]));
    c.push(col("spin_f", "rad/s", &|s| s.spin[1]));
    c.push(col("spin_acc_r", "rad/s^2", &|s| s.eval.spin_acc[0]));
    c.push(col("spin_acc_f", "rad/s^2", &|s| s.eval.spin_acc[1]));
    c.push(col("drive", "N m", &|s| s.eval.controls.drive));
    c.push(col("brake_front", "N m", &|s| s.eval.controls.brake_front));
    c.push(col("brake_rear", "N m", &|s| s.eval.controls.brake_rear));
    c.push(col("aid_pitch", "N m", &|s| s.eval.contact.aids[0]));
    c.push(col("aid_z", "N", &|s| s.eval.contact.aids[1]));
    if r.truth.first().is_some_and(|s| s.rider_state.is_some()) {
        let rider = [
            ("rider_rx", "m"),
            ("rider_rz", "m"),
            ("rider_vx", "m/s"),
            ("rider_vz", "m/s"),
        ];
        for (k, (n, u)) in rider.into_iter().enumerate() {
            c.push(col(n, u, &|s| s.rider_state.map_or(f64::NAN, |y| y[k])));
        }
    }
    c
}

/// A pair of front and rear values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrontRear<T> {
    /// Front wheel.
    pub front: T,
    /// Rear wheel.
    pub rear: T,
}

/// A first and a last value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StartEnd {
    /// At the first sample.
    pub start: f64,
    /// At the last sample.
    pub end: f64,
}

/// Smallest and largest value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MinMax {
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
}

/// Largest and mean value of a force \[N\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PeakMean {
    /// Largest value \[N\].
    pub peak: f64,
    /// Mean over the run \[N\].
    pub mean: f64,
}

/// Channel counts of the MCAP log.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChannelCounts {
    /// Sensor channels (13).
    pub sensors: usize,
    /// Truth channels ([`truth_channels`] of the chosen set).
    pub truth: usize,
}

/// The static wheel loads at the first sample \[N\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[allow(non_snake_case)]
pub struct StaticLoad {
    /// Front normal load $N_f$ \[N\].
    pub N_f: f64,
    /// Rear normal load $N_r$ \[N\].
    pub N_r: f64,
    /// $(N_f + N_r) / (m g)$: 1 in static equilibrium on level ground.
    pub sum_over_weight: f64,
}

/// Peak and mean of each component of $f_t$ \[N\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[allow(non_snake_case)]
pub struct ForceStats {
    /// Front normal force.
    pub N_f: PeakMean,
    /// Rear normal force.
    pub N_r: PeakMean,
    /// Front braking force.
    pub B_f: PeakMean,
    /// Rear braking force.
    pub B_r: PeakMean,
    /// Rear driving force.
    pub D_r: PeakMean,
}

/// Integrator counts of the recorded run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SolverCounts {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub evaluations: u64,
}

/// The headline numbers of a run (the CLI's `summary.json`), in SI units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExperimentSummary {
    /// [`RunStatus::as_str`].
    pub status: &'static str,
    /// The integrator's status when it stopped the run, else empty.
    pub status_detail: String,
    /// Time the run ended \[s\] (the event time of a flip or crash).
    pub t_end_s: f64,
    /// Time of the last sample \[s\].
    pub duration_s: f64,
    /// Number of samples.
    pub samples: usize,
    /// Sample rate \[Hz\].
    pub rate_hz: f64,
    /// Channel counts of the log.
    pub channels: ChannelCounts,
    /// Total mass of bike and rider \[kg\].
    pub total_mass_kg: f64,
    /// Static wheel loads at the first sample.
    pub static_load_n: StaticLoad,
    /// Peak and mean of $f_t$.
    pub forces_n: ForceStats,
    /// Contact-to-airborne transitions per wheel (tyre deflection <= 0,
    /// [`metrics::contact::detachments`]).
    pub detachments: FrontRear<usize>,
    /// Airborne time per wheel \[s\].
    pub flying_time_s: FrontRear<f64>,
    /// Forward speed \[m/s\].
    pub speed_m_s: StartEnd,
    /// Distance travelled \[m\].
    pub distance_m: f64,
    /// Pitch range \[rad\].
    pub pitch_rad: MinMax,
    /// Integrator counts.
    pub solver: SolverCounts,
}

impl ExperimentSummary {
    /// The summary of `r` (at least one sample) for gravity `gravity` \[m/s^2\] and a log of
    /// `truth_channels` truth channels. Errors: an empty run, non-finite tyre deflections.
    pub fn new(r: &ExperimentResult, gravity: f64, truth_channels: usize) -> Result<Self> {
        let (Some(first), Some(last), Some(&t_last)) =
            (r.truth.first(), r.truth.last(), r.t.last())
        else {
            return Err(
                core_math::Error::InvalidInput("the run produced no samples".into()).into(),
            );
        };
        let tr = &r.truth;
        let stat = |k: usize| {
            let peak = tr
                .iter()
                .map(|s| s.f_t[k])
                .fold(f64::NEG_INFINITY, f64::max);
            let mean = tr.iter().map(|s| s.f_t[k]).sum::<f64>() / tr.len() as f64;
            PeakMean { peak, mean }
        };
        let wheel = |k: usize| {
            let d: Vec<f64> = tr.iter().map(|s| s.eval.contact.deflection[k]).collect();
            // airborne while the deflection is <= 0; every transition counts
            metrics::contact::detachments(&d, r.rate_hz, 0.0, 0.0, 0.0)
        };
        let (front, rear) = (wheel(0)?, wheel(1)?);
        let (t_end_s, status_detail) = match r.status {
            RunStatus::Finished => (t_last, String::new()),
            RunStatus::Flipped { t } | RunStatus::Crashed { t } => (t, String::new()),
            RunStatus::SolverStopped { status, t } => (t, format!("{status:?}")),
        };
        let pitch = tr.iter().map(|s| s.q[crate::kinematics::MU]);
        Ok(ExperimentSummary {
            status: r.status.as_str(),
            status_detail,
            t_end_s,
            duration_s: t_last,
            samples: r.len(),
            rate_hz: r.rate_hz,
            channels: ChannelCounts {
                sensors: crate::sensors::N_SENSORS,
                truth: truth_channels,
            },
            total_mass_kg: r.total_mass,
            static_load_n: StaticLoad {
                N_f: first.f_t[0],
                N_r: first.f_t[1],
                sum_over_weight: (first.f_t[0] + first.f_t[1]) / (r.total_mass * gravity),
            },
            forces_n: ForceStats {
                N_f: stat(0),
                N_r: stat(1),
                B_f: stat(2),
                B_r: stat(3),
                D_r: stat(4),
            },
            detachments: FrontRear {
                front: front.count,
                rear: rear.count,
            },
            flying_time_s: FrontRear {
                front: front.airborne_s,
                rear: rear.airborne_s,
            },
            speed_m_s: StartEnd {
                start: first.qd[0],
                end: last.qd[0],
            },
            distance_m: last.q[0],
            pitch_rad: MinMax {
                min: pitch.clone().fold(f64::INFINITY, f64::min),
                max: pitch.fold(f64::NEG_INFINITY, f64::max),
            },
            solver: SolverCounts {
                steps: r.stats.steps,
                rejected: r.stats.rejected,
                evaluations: r.stats.evaluations,
            },
        })
    }
}
