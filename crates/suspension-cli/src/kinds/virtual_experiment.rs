//! `kind = "virtual-experiment"`: a virtual experiment of thesis 3.2 with
//! `bike_planar::experiment` - the Table 3.2.2 bike (or another) with a rider in the loop
//! (the thesis' passive point rider, rider A or rider B),
//! a torque programme (the four tests of 3.2) or speed tracking, on level ground or a track
//! of `road` sections (ISO roads, whoops, jumps, steps) - written as an MCAP log of the
//! virtual sensors and the ground truth (`virtual.mcap`, read back with
//! `telemetry::mcap_log`), `truth.csv` and `forces.svg` (decimated truth forces), and the
//! summary (status, samples, static loads, peak and mean forces, detachments).
//!
//! Channels of `virtual.mcap` (topic = the part of the name before the last `/`; one topic
//! per group keeps the MCAP message indexes small):
//!
//! - `/sensors`: the thirteen sensors of thesis Table 3.3.3 as measured (noise model
//!   applied), names of `bike_planar::sensors::SensorId::name` (`a1_seat_z`, ...);
//!   `/ideal` (with `write_ideal`): the same, noise-free;
//! - `/truth` (`truth = "minimal"`): `N_f N_r B_f B_r D_r` \[N\] (the estimator's $f_t$ on the
//!   chassis axes), `L_x L_z A_x A_z` \[N\] (rider on chassis, ground axes, z down), `S_f`
//!   \[N\] (fork, along its axis) and `T_r` \[N m\] (rear, about the pivot), positive resisting
//!   compression;
//! - `/truth` adds (`truth = "forces"`) `Tx3_f Tx3_r` (signed tangential along $x_3$),
//!   `Fx_f Fz_f Fx_r Fz_r` (ground on tyre, ground axes, z down), `N_road_f N_road_r` and
//!   `F_long_f F_long_r` (the forward model's normal and longitudinal forces on the road
//!   axes), `deflection_f deflection_r` \[m\] (negative: airborne);
//! - and (`truth = "full"`, the default) `x_s z_s mu z_f alpha_r`, their rates (`_d`) and
//!   accelerations (`_dd`), the wheel spins `spin_r spin_f` \[rad/s\] and spin accelerations
//!   `spin_acc_r spin_acc_f`, the controls `drive brake_front brake_rear` \[N m\],
//!   `aid_pitch` \[N m\], `aid_z` \[N\], `chain_tension` \[N\] (also in `forces`), and with
//!   rider A `rider_rx rider_rz rider_vx rider_vz` \[m, m/s\].

use bike_planar::experiment::{
    Control, ExperimentResult, RiderChoice, Scenario, SolverSettings, SpeedTarget, TorquePhase,
    TorqueProgramme, thesis_passive_rider,
};
use bike_planar::forward::Controls;
use bike_planar::params::BikeConfig;
use bike_planar::sensors::{SensorConfig, SensorId};
use road::features::{Jump, Ramp, Step, WhoopShape, Whoops};
use road::iso8608::{ClassBound, IsoClass, Psd};
use road::synthesis::{SynthesisSpec, synthesize_fft};
use road::track::{Section, Track};
use serde::{Deserialize, Serialize};
use serde_json::json;
use telemetry::{Channel, Log};

use super::finite_pos;
use crate::RunContext;
use crate::output::{Table, json_number};
use crate::plot::{Plot, Series};

/// Which scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ScenarioKind {
    /// Thesis 3.2 test 1: 120 N m rear braking over [1, 2] s, then front over [3, 4] s.
    #[default]
    #[serde(rename = "thesis-test-1")]
    ThesisTest1,
    /// Test 2: 60 N m on each wheel over [1, 2] s.
    #[serde(rename = "thesis-test-2")]
    ThesisTest2,
    /// Test 3: 120 N m shaft drive over [1, 2] s.
    #[serde(rename = "thesis-test-3")]
    ThesisTest3,
    /// Test 4: 119.4 N m drive through the chain (38 N m at the countershaft, 14/44).
    #[serde(rename = "thesis-test-4")]
    ThesisTest4,
    /// `control`, `programme` / `speed` and `track` as given.
    Custom,
}

/// The rider in the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RiderKind {
    /// Rider B (thesis 4.3) inside the forward model.
    B,
    /// Rider A (thesis 4.2) coupled with the bike, parameters `rider_a` (default: thesis 4.4).
    A,
    /// The passive point rider of the thesis' virtual experiment (3.2, Table 3.2.2 limbs).
    Passive,
    /// No rider.
    None,
}

/// How a custom scenario sets its wheel torques.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ControlKind {
    /// No torques.
    Coast,
    /// The phases of `programme`.
    Programme,
    /// Speed tracking of `speed`.
    #[default]
    Speed,
}

/// One torque phase (`[[experiment.virtual-experiment.programme]]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhaseSettings {
    /// Start of the rise \[s\].
    pub start_s: f64,
    /// Start of the fall \[s\].
    pub end_s: f64,
    /// Rear drive torque \[N m\].
    #[serde(default)]
    pub drive_nm: f64,
    /// Front brake torque \[N m\] >= 0.
    #[serde(default)]
    pub brake_front_nm: f64,
    /// Rear brake torque \[N m\] >= 0.
    #[serde(default)]
    pub brake_rear_nm: f64,
}

/// Speed tracking (`[experiment.virtual-experiment.speed]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SpeedSettings {
    /// Breakpoint times \[s\].
    pub times_s: Vec<f64>,
    /// Target speeds \[m/s\] at the breakpoints.
    pub speeds_m_s: Vec<f64>,
    /// Speed-error gain \[1/s\].
    pub gain_per_s: f64,
    /// Front share of braking torque \[0, 1\] (thesis 3.4: 70/30).
    pub front_share: f64,
    /// Largest drive torque \[N m\].
    pub max_drive_nm: f64,
    /// Largest total brake torque \[N m\].
    pub max_brake_nm: f64,
}

impl Default for SpeedSettings {
    fn default() -> Self {
        Self {
            times_s: vec![0.0],
            speeds_m_s: vec![10.0],
            gain_per_s: 2.0,
            front_share: 0.7,
            max_drive_nm: 600.0,
            max_brake_nm: 1500.0,
        }
    }
}

/// One track section (`[[experiment.virtual-experiment.track]]`, `type = ...`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum SectionSettings {
    /// Level ground.
    Flat {
        /// Length \[m\].
        length_m: f64,
    },
    /// An ISO 8608 road (thesis 2.2.2, App. A.2), synthesised by inverse FFT.
    Iso {
        /// Class A-H (geometric mean of the band).
        class: IsoClass,
        /// Length \[m\].
        length_m: f64,
        /// Sample spacing \[m\] (default 0.05).
        #[serde(default = "default_spacing")]
        spacing_m: f64,
        /// Waviness (default 2).
        #[serde(default = "default_waviness")]
        waviness: f64,
        /// Seed of the phases.
        #[serde(default)]
        seed: u64,
    },
    /// Whoops (thesis 5.2.1.2): `count` bumps of `wavelength_m`, `amplitude_m` as in
    /// `road::features` (raised cosine $a(1-\cos)$: crest $2a$).
    Whoops {
        /// Number of whoops.
        count: usize,
        /// Wavelength \[m\].
        wavelength_m: f64,
        /// Amplitude $a$ \[m\].
        amplitude_m: f64,
    },
    /// A gap jump (or a table top with `table_m`).
    Jump {
        /// Take-off ramp length \[m\].
        takeoff_length_m: f64,
        /// Take-off height \[m\].
        takeoff_height_m: f64,
        /// Gap at ground level \[m\] (gap jump).
        #[serde(default)]
        gap_m: f64,
        /// Table length at take-off height \[m\]; when set, a table top.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        table_m: Option<f64>,
        /// Landing ramp length \[m\].
        landing_length_m: f64,
        /// Landing face height \[m\] (gap jump; a table lands from its own height).
        #[serde(default)]
        landing_height_m: f64,
    },
    /// A change of level.
    Step {
        /// Height \[m\] (up positive).
        height_m: f64,
        /// Transition length \[m\].
        transition_m: f64,
    },
}

fn default_spacing() -> f64 {
    0.05
}
fn default_waviness() -> f64 {
    2.0
}

/// `[experiment.virtual-experiment]` settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Settings {
    /// `thesis-test-1` .. `thesis-test-4` or `custom`.
    pub scenario: ScenarioKind,
    /// Recorded duration \[s\].
    pub duration_s: f64,
    /// Initial speed \[m/s\].
    pub initial_speed_m_s: f64,
    /// Settling time before the run \[s\].
    pub settle_s: f64,
    /// `passive` (the thesis 3.2 point rider), `a` (rider A with `rider_a`), `b` (rider B)
    /// or `none`; unset: `passive` for the thesis tests, `b` for custom scenarios.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rider: Option<RiderKind>,
    /// Rider A's parameters for `rider = "a"` (`rider::RiderAConfig`, default thesis 4.4).
    pub rider_a: rider::RiderAConfig,
    /// Chain drive (thesis 3.2 test 4: 14/44, 520 pitch); unset: on for `thesis-test-4` only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub chain: Option<bool>,
    /// Bike parameters (default: thesis Table 3.2.2).
    pub bike: BikeConfig,
    /// Custom scenarios: `coast`, `programme` or `speed`.
    pub control: ControlKind,
    /// Custom `programme` phases.
    pub programme: Vec<PhaseSettings>,
    /// Rise/fall time of the programme phases \[s\].
    pub ramp_s: f64,
    /// Custom `speed` tracking.
    pub speed: SpeedSettings,
    /// Custom track sections, laid end to end from the rear axle's start (empty: level).
    pub track: Vec<SectionSettings>,
    /// On a track, the tyres follow their wheel's envelope over the profile (issue 5) rather
    /// than the profile under the axle.
    pub envelope: bool,
    /// Airborne pitch aid of thesis 5.2.1 (1 Hz, 0.5, +-5000 N m).
    pub pitch_aid: bool,
    /// Airborne vertical aid of thesis 5.2.1 (1 Hz, 0.3, 30 % of the rider's weight).
    pub vertical_aid: bool,
    /// Sensors: rate, seed, noise models, layout (`bike_planar::sensors::SensorConfig`).
    pub sensors: SensorConfig,
    /// Integrator relative tolerance.
    pub rtol: f64,
    /// Integrator absolute tolerance.
    pub atol: f64,
    /// Largest integrator step \[s\].
    pub h_max_s: f64,
    /// Pitch that ends the run as flipped \[rad\].
    pub flip_pitch_rad: f64,
    /// Centre-of-mass height that ends the run as crashed \[m\].
    pub min_com_height_m: f64,
    /// Write `virtual.mcap`.
    pub write_mcap: bool,
    /// Also write the ideal (noise-free) sensor values on `/ideal` in the MCAP file.
    pub write_ideal: bool,
    /// Decimation of `truth.csv` and `forces.svg` (every n-th sample), >= 1.
    pub csv_every: usize,
    /// Significant digits of the values written to `virtual.mcap`, 3..=17 (17: exact; the
    /// default 7 is a relative resolution of 1e-7, far below any sensor's, and keeps the
    /// file small; the summary and CSV are computed from the exact values).
    pub digits: u32,
    /// Which truth channels `virtual.mcap` carries: `full` (all, see the module docs),
    /// `forces` (contact, rider and suspension forces) or `minimal` (`N_f N_r B_f B_r D_r`,
    /// rider and suspension forces: the fixture laps).
    pub truth: TruthSet,
}

/// Which truth channels are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum TruthSet {
    /// Contact, rider, suspension, state, controls.
    #[default]
    Full,
    /// Contact, rider and suspension forces.
    Forces,
    /// The estimator's f_t, rider and suspension forces.
    Minimal,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            scenario: ScenarioKind::ThesisTest1,
            duration_s: 5.0,
            initial_speed_m_s: 10.0,
            settle_s: 1.5,
            rider: None,
            rider_a: rider::RiderAConfig::default(),
            chain: None,
            bike: BikeConfig::default(),
            control: ControlKind::Speed,
            programme: Vec::new(),
            ramp_s: 0.02,
            speed: SpeedSettings::default(),
            track: Vec::new(),
            envelope: true,
            pitch_aid: false,
            vertical_aid: false,
            sensors: SensorConfig::default(),
            rtol: SolverSettings::default().rtol,
            atol: SolverSettings::default().atol,
            h_max_s: SolverSettings::default().h_max,
            flip_pitch_rad: 1.2,
            min_com_height_m: 0.15,
            write_mcap: true,
            write_ideal: false,
            csv_every: 16,
            digits: 7,
            truth: TruthSet::Full,
        }
    }
}

fn section(s: &SectionSettings) -> Result<Section, String> {
    Ok(match s {
        SectionSettings::Flat { length_m } => Section::Flat { length: *length_m },
        SectionSettings::Iso {
            class,
            length_m,
            spacing_m,
            waviness,
            seed,
        } => {
            let psd = Psd::iso(*class, ClassBound::GeometricMean, *waviness)
                .map_err(|e| e.to_string())?;
            let spec = SynthesisSpec::new(psd, *length_m, *spacing_m).map_err(|e| e.to_string())?;
            Section::Profile(synthesize_fft(&spec, *seed, 0).map_err(|e| e.to_string())?)
        }
        SectionSettings::Whoops {
            count,
            wavelength_m,
            amplitude_m,
        } => Section::Whoops(
            Whoops::new(*count, *wavelength_m, *amplitude_m, WhoopShape::Sinusoidal)
                .map_err(|e| e.to_string())?,
        ),
        SectionSettings::Jump {
            takeoff_length_m,
            takeoff_height_m,
            gap_m,
            table_m,
            landing_length_m,
            landing_height_m,
        } => {
            let takeoff = Ramp {
                length: *takeoff_length_m,
                height: *takeoff_height_m,
            };
            Section::Jump(
                match table_m {
                    Some(t) => Jump::table(takeoff, *t, *landing_length_m),
                    None => Jump::gap(
                        takeoff,
                        *gap_m,
                        Ramp {
                            length: *landing_length_m,
                            height: *landing_height_m,
                        },
                    ),
                }
                .map_err(|e| e.to_string())?,
            )
        }
        SectionSettings::Step {
            height_m,
            transition_m,
        } => Section::Step(Step::new(*height_m, *transition_m).map_err(|e| e.to_string())?),
    })
}

impl Settings {
    /// The library scenario, or the offending key and why.
    pub fn scenario(&self) -> Result<Scenario, (String, String)> {
        let base = match self.scenario {
            ScenarioKind::ThesisTest1 => Scenario::thesis_test(1),
            ScenarioKind::ThesisTest2 => Scenario::thesis_test(2),
            ScenarioKind::ThesisTest3 => Scenario::thesis_test(3),
            ScenarioKind::ThesisTest4 => Scenario::thesis_test(4),
            ScenarioKind::Custom => Ok(Scenario::default()),
        }
        .map_err(|e| ("scenario".to_string(), e.to_string()))?;
        let custom = self.scenario == ScenarioKind::Custom;
        if !custom && (!self.programme.is_empty() || !self.track.is_empty()) {
            return Err((
                "scenario".into(),
                "`programme` and `track` apply to scenario = \"custom\" only".into(),
            ));
        }
        let control = if custom {
            match self.control {
                ControlKind::Coast => Control::Coast,
                ControlKind::Programme => {
                    if self.programme.is_empty() {
                        return Err((
                            "programme".into(),
                            "control = \"programme\" needs at least one phase".into(),
                        ));
                    }
                    Control::Programme(TorqueProgramme {
                        phases: self
                            .programme
                            .iter()
                            .map(|p| TorquePhase {
                                start_s: p.start_s,
                                end_s: p.end_s,
                                torques: Controls {
                                    drive: p.drive_nm,
                                    brake_front: p.brake_front_nm,
                                    brake_rear: p.brake_rear_nm,
                                },
                            })
                            .collect(),
                        ramp_s: self.ramp_s,
                    })
                }
                ControlKind::Speed => Control::Speed(SpeedTarget {
                    times_s: self.speed.times_s.clone(),
                    speeds: self.speed.speeds_m_s.clone(),
                    gain: self.speed.gain_per_s,
                    front_share: self.speed.front_share,
                    max_drive: self.speed.max_drive_nm,
                    max_brake: self.speed.max_brake_nm,
                }),
            }
        } else {
            base.control.clone()
        };
        let track = if self.track.is_empty() {
            None
        } else {
            let mut sections = Vec::with_capacity(self.track.len());
            for (i, s) in self.track.iter().enumerate() {
                sections.push(section(s).map_err(|m| (format!("track[{i}]"), m))?);
            }
            Some(Track::new(sections).map_err(|e| ("track".to_string(), e.to_string()))?)
        };
        Ok(Scenario {
            bike: self.bike.clone(),
            pitch_aid: self.pitch_aid,
            vertical_aid: self.vertical_aid,
            rider: match self.rider {
                None => base.rider,
                Some(RiderKind::B) => RiderChoice::B,
                Some(RiderKind::A) => RiderChoice::A(self.rider_a),
                Some(RiderKind::Passive) => RiderChoice::A(thesis_passive_rider()),
                Some(RiderKind::None) => RiderChoice::None,
            },
            chain: self.chain.unwrap_or(base.chain),
            track,
            envelope: self.envelope,
            control,
            initial_speed: self.initial_speed_m_s,
            duration_s: self.duration_s,
            settle_s: self.settle_s,
            sensors: self.sensors.clone(),
            solver: SolverSettings {
                rtol: self.rtol,
                atol: self.atol,
                h_max: self.h_max_s,
                ..SolverSettings::default()
            },
            flip_pitch_rad: self.flip_pitch_rad,
            min_com_height_m: self.min_com_height_m,
            ..base
        })
    }

    /// Checks every value; returns the offending key and why.
    pub fn check(&self) -> Result<(), (String, String)> {
        finite_pos("duration_s", self.duration_s)?;
        if !(self.initial_speed_m_s.is_finite() && self.initial_speed_m_s >= 0.0) {
            return Err((
                "initial_speed_m_s".into(),
                format!("{} must be finite and >= 0", self.initial_speed_m_s),
            ));
        }
        if !(self.settle_s.is_finite() && self.settle_s >= 0.0) {
            return Err((
                "settle_s".into(),
                format!("{} must be finite and >= 0", self.settle_s),
            ));
        }
        finite_pos("rtol", self.rtol)?;
        if self.rtol > 0.1 {
            return Err(("rtol".into(), format!("{} must be <= 0.1", self.rtol)));
        }
        finite_pos("atol", self.atol)?;
        finite_pos("h_max_s", self.h_max_s)?;
        finite_pos("flip_pitch_rad", self.flip_pitch_rad)?;
        if !(3..=17).contains(&self.digits) {
            return Err((
                "digits".into(),
                format!("{} must be in 3..=17", self.digits),
            ));
        }
        if self.csv_every == 0 {
            return Err(("csv_every".into(), "must be >= 1".into()));
        }
        self.bike
            .check()
            .map_err(|e| ("bike".to_string(), e.to_string()))?;
        self.sensors
            .check()
            .map_err(|e| ("sensors".to_string(), e.to_string()))?;
        if let Some(d) = self
            .sensors
            .channels
            .values()
            .find_map(|m| m.update_rate_hz.filter(|u| *u > self.sensors.rate_hz))
        {
            return Err((
                "sensors.channels".into(),
                format!("update rate {d} above rate_hz"),
            ));
        }
        if self.rider == Some(RiderKind::A) {
            self.rider_a
                .check()
                .map_err(|e| ("rider_a".to_string(), e.to_string()))?;
        }
        let s = self.scenario()?;
        // the library's own rules (programme, speed target, limits), without running
        // (the track is already built by `scenario`; level ground keeps the probe cheap)
        let mut probe = s;
        probe.duration_s = 0.0;
        probe.settle_s = 0.0;
        probe.track = None;
        if let Err(e) = probe.run() {
            let msg = e.to_string();
            let key = if msg.contains("speed.") {
                "speed"
            } else if msg.contains("programme.") {
                "programme"
            } else {
                ""
            };
            return Err((key.into(), msg));
        }
        Ok(())
    }
}

fn truth_channels(r: &ExperimentResult, digits: i32, set: TruthSet) -> Vec<Channel> {
    let tr = &r.truth;
    let col = |name: &str, unit: &str, f: &dyn Fn(&bike_planar::experiment::TruthSample) -> f64| {
        Channel::new(
            format!("truth/{name}"),
            unit,
            tr.iter()
                .map(|s| core_math::stats::round_significant(f(s), digits))
                .collect(),
        )
    };
    let mut c = Vec::new();
    let ft = ["N_f", "N_r", "B_f", "B_r", "D_r"];
    for (k, n) in ft.iter().enumerate() {
        c.push(col(n, "N", &|s| s.f_t[k]));
    }
    for (k, w) in ["f", "r"].iter().enumerate() {
        if set == TruthSet::Minimal {
            break;
        }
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
    if set != TruthSet::Minimal {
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
    if tr.first().is_some_and(|s| s.rider_state.is_some()) {
        for (k, (n, u)) in [
            ("rider_rx", "m"),
            ("rider_rz", "m"),
            ("rider_vx", "m/s"),
            ("rider_vz", "m/s"),
        ]
        .into_iter()
        .enumerate()
        {
            c.push(col(n, u, &|s| s.rider_state.map_or(f64::NAN, |y| y[k])));
        }
    }
    c
}

/// Contact-to-airborne transitions of a wheel (deflection > 0 then <= 0) and airborne time.
fn detachments(r: &ExperimentResult, k: usize) -> (usize, f64) {
    let mut count = 0;
    let mut airborne = 0usize;
    let mut prev = true;
    for s in &r.truth {
        let on = s.eval.contact.deflection[k] > 0.0;
        if prev && !on {
            count += 1;
        }
        if !on {
            airborne += 1;
        }
        prev = on;
    }
    (count, airborne as f64 / r.rate_hz)
}

/// Runs the experiment and writes its outputs.
pub fn run(
    s: &Settings,
    ctx: &RunContext<'_>,
) -> Result<serde_json::Value, crate::error::KindError> {
    s.check().map_err(|(k, m)| format!("{k}: {m}"))?;
    let scenario = s.scenario().map_err(|(k, m)| format!("{k}: {m}"))?;
    let r = scenario.run().map_err(|e| e.to_string())?;
    if r.is_empty() {
        return Err("the run produced no samples".into());
    }

    // MCAP: sensors, (ideal), truth
    let digits = s.digits as i32;
    let truth = truth_channels(&r, digits, s.truth);
    let n_truth = truth.len();
    if s.write_mcap {
        let mut channels = Vec::new();
        for id in SensorId::ALL {
            channels.push(Channel::new(
                format!("sensors/{}", id.name()),
                id.unit(),
                r.measured[id.index()]
                    .iter()
                    .map(|v| core_math::stats::round_significant(*v, digits))
                    .collect(),
            ));
        }
        if s.write_ideal {
            for id in SensorId::ALL {
                channels.push(Channel::new(
                    format!("ideal/{}", id.name()),
                    id.unit(),
                    r.ideal[id.index()]
                        .iter()
                        .map(|v| core_math::stats::round_significant(*v, 7))
                        .collect(),
                ));
            }
        }
        channels.extend(truth);
        let mut log = Log::new(r.rate_hz, 0, channels).map_err(|e| e.to_string())?;
        let cfg = toml::to_string(s).map_err(|e| format!("cannot serialise settings: {e}"))?;
        log.metadata.insert(telemetry::CONFIG_KEY.into(), cfg);
        log.metadata
            .insert("virtual_experiment.status".into(), r.status.as_str().into());
        let path = ctx.dir.file("virtual.mcap");
        std::fs::create_dir_all(ctx.dir.path())
            .map_err(|e| format!("cannot create {}: {e}", ctx.dir.path().display()))?;
        telemetry::mcap_log::write_mcap_file(
            &log,
            &path,
            &telemetry::mcap_log::McapOptions::default(),
        )
        .map_err(|e| e.to_string())?;
    }

    // decimated truth forces: CSV and plot
    let idx: Vec<usize> = (0..r.len()).step_by(s.csv_every).collect();
    let pick = |f: &dyn Fn(usize) -> f64| idx.iter().map(|&i| f(i)).collect::<Vec<f64>>();
    let tr = &r.truth;
    let names = ["N_f", "N_r", "B_f", "B_r", "D_r"];
    let mut table = Table::new().column("t_s", pick(&|i| r.t[i]));
    for (k, n) in names.iter().enumerate() {
        table = table.column(&format!("{n}_n"), pick(&|i| tr[i].f_t[k]));
    }
    table = table
        .column("L_x_n", pick(&|i| tr[i].eval.rider.l_x))
        .column("L_z_n", pick(&|i| tr[i].eval.rider.l_z))
        .column("A_x_n", pick(&|i| tr[i].eval.rider.a_x))
        .column("A_z_n", pick(&|i| tr[i].eval.rider.a_z))
        .column("S_f_n", pick(&|i| tr[i].eval.suspension[0]))
        .column("T_r_nm", pick(&|i| tr[i].eval.suspension[1]))
        .column("x_s_m", pick(&|i| tr[i].q[0]))
        .column("v_m_s", pick(&|i| tr[i].qd[0]))
        .column("mu_rad", pick(&|i| tr[i].q[2]));
    ctx.dir
        .write_csv("truth.csv", &table)
        .map_err(|e| e.to_string())?;
    let mut plot = Plot::new(
        &format!(
            "virtual experiment ({}): true tyre forces",
            r.status.as_str()
        ),
        "time [s]",
        "force [N]",
    );
    for (k, n) in names.iter().enumerate() {
        plot = plot.with(Series::line(
            n,
            idx.iter().map(|&i| (r.t[i], tr[i].f_t[k])).collect(),
        ));
    }
    ctx.dir
        .write_text("forces.svg", &plot.to_svg()?)
        .map_err(|e| e.to_string())?;

    // summary
    let stat = |k: usize| {
        let v: Vec<f64> = tr.iter().map(|s| s.f_t[k]).collect();
        let peak = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        json!({"peak": json_number(peak), "mean": json_number(mean)})
    };
    let mut forces = serde_json::Map::new();
    for (k, n) in names.iter().enumerate() {
        forces.insert((*n).into(), stat(k));
    }
    let (det_f, fly_f) = detachments(&r, 0);
    let (det_r, fly_r) = detachments(&r, 1);
    let first = &tr[0];
    let last = tr.last().expect("non-empty");
    let (t_stop, status_detail) = match r.status {
        bike_planar::experiment::RunStatus::Finished => (r.t[r.len() - 1], String::new()),
        bike_planar::experiment::RunStatus::Flipped { t }
        | bike_planar::experiment::RunStatus::Crashed { t } => (t, String::new()),
        bike_planar::experiment::RunStatus::SolverStopped { status, t } => {
            (t, format!("{status:?}"))
        }
    };
    let g = s.bike.gravity;
    Ok(json!({
        "status": r.status.as_str(),
        "status_detail": status_detail,
        "t_end_s": json_number(t_stop),
        "duration_s": json_number(r.t[r.len() - 1]),
        "samples": r.len(),
        "rate_hz": json_number(r.rate_hz),
        "channels": {
            "sensors": SensorId::ALL.len(),
            "truth": n_truth,
        },
        "total_mass_kg": json_number(r.total_mass),
        "static_load_n": {
            "N_f": json_number(first.f_t[0]),
            "N_r": json_number(first.f_t[1]),
            "sum_over_weight": json_number((first.f_t[0] + first.f_t[1]) / (r.total_mass * g)),
        },
        "forces_n": forces,
        "detachments": {"front": det_f, "rear": det_r},
        "flying_time_s": {"front": json_number(fly_f), "rear": json_number(fly_r)},
        "speed_m_s": {"start": json_number(first.qd[0]), "end": json_number(last.qd[0])},
        "distance_m": json_number(last.q[0]),
        "pitch_rad": {
            "min": json_number(tr.iter().map(|s| s.q[2]).fold(f64::INFINITY, f64::min)),
            "max": json_number(tr.iter().map(|s| s.q[2]).fold(f64::NEG_INFINITY, f64::max)),
        },
        "solver": {"steps": r.stats.steps, "rejected": r.stats.rejected, "evaluations": r.stats.evaluations},
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_rule_rejects() {
        type Edit = fn(&mut Settings);
        let cases: [(&str, Edit); 10] = [
            ("rider_a", |s| {
                s.rider = Some(RiderKind::A);
                s.rider_a.k_leg = -1.0;
            }),
            ("duration_s", |s| s.duration_s = 0.0),
            ("initial_speed_m_s", |s| s.initial_speed_m_s = -1.0),
            ("settle_s", |s| s.settle_s = f64::NAN),
            ("rtol", |s| s.rtol = 0.5),
            ("csv_every", |s| s.csv_every = 0),
            ("bike", |s| s.bike.wheelbase = -1.0),
            ("sensors", |s| s.sensors.rate_hz = 0.0),
            ("scenario", |s| {
                s.track = vec![SectionSettings::Flat { length_m: 1.0 }]
            }),
            ("speed", |s| {
                s.scenario = ScenarioKind::Custom;
                s.speed.front_share = 2.0;
            }),
        ];
        for (key, edit) in cases {
            let mut s = Settings::default();
            edit(&mut s);
            match s.check() {
                Err((k, _)) => assert_eq!(k, key),
                Ok(()) => panic!("{key}: accepted"),
            }
        }
        assert!(Settings::default().check().is_ok());
        let bad_track = Settings {
            scenario: ScenarioKind::Custom,
            track: vec![SectionSettings::Whoops {
                count: 3,
                wavelength_m: -1.0,
                amplitude_m: 0.1,
            }],
            ..Settings::default()
        };
        assert_eq!(bad_track.check().unwrap_err().0, "track[0]");
    }

    #[test]
    fn round_sig_keeps_seven_digits() {
        assert_eq!(core_math::stats::round_significant(1234.56789, 7), 1234.568);
        assert_eq!(
            core_math::stats::round_significant(-0.000123456789, 7),
            -0.0001234568
        );
        assert_eq!(core_math::stats::round_significant(0.0, 7), 0.0);
        assert_eq!(
            core_math::stats::round_significant(123_456_789.0, 3),
            123_000_000.0
        );
    }
}
