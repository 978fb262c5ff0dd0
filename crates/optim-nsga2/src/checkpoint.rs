//! Checkpoints: the complete state of a run between two generations, as JSON.
//!
//! Because every random decision draws from a stream identified by
//! `(seed, generation, index, purpose)` (see [`algorithm`](crate::algorithm)), no generator
//! state has to be saved: the seed and the generation counter are the whole "RNG state".
//! A checkpoint therefore holds the settings, the problem's shape, the counters, the stall
//! history and the population with its ranks and crowding distances (which came from the
//! survival of the previous generation and cannot be recomputed from the survivors alone).
//! [`Nsga2::resume`](crate::Nsga2::resume) continues it to the same result, bit for bit, as
//! the uninterrupted run.
//!
//! # Format (version 1)
//!
//! One JSON object (field order as below):
//!
//! | field | type | meaning |
//! | --- | --- | --- |
//! | `format` | string | always `"optim-nsga2 checkpoint"` |
//! | `version` | integer | 1 |
//! | `settings` | object | the run's [`Nsga2Settings`], as in a config |
//! | `mutation_probability` | number | the per-variable mutation probability in use ($1/n$ when not set) |
//! | `bounds` | array of `[lower, upper]` | the problem's bounds |
//! | `num_objectives`, `num_constraints` | integers | the problem's shape |
//! | `generation` | integer | the generation this population is (0 = initial) |
//! | `evaluations`, `failed_evaluations` | integers | counters so far |
//! | `stall_history` | array of numbers | the stall indicator of the last `2 window` generations (empty without a stall criterion) |
//! | `population` | array of objects | the [`Individual`]s: `x`, `objectives`, `constraints`, `violation`, `failure` (string or null), `rank`, `crowding` |
//!
//! Numbers are JSON numbers written with the shortest representation that reads back to the
//! same `f64` (and read back exactly: serde_json's `float_roundtrip`); the non-finite values
//! JSON cannot hold are the strings `"inf"`, `"-inf"` and `"nan"` (infinite crowding
//! distances, failed evaluations).
//!
//! # Writing
//!
//! The library hands a [`Checkpoint`] to a [`CheckpointSink`] after every generation and
//! touches no file itself (house rule: only `telemetry` and the CLI read and write files).
//! The shell's sink stores [`Checkpoint::to_json`] where it likes - the CLI replaces one
//! file atomically (temporary file + rename), so a killed process loses at most the
//! generation being made - and reads it back with [`Checkpoint::from_json`]. Closures
//! `FnMut(&Checkpoint) -> io::Result<()>` are sinks.
//!
//! Side outputs ([`Problem::Side`](crate::Problem::Side)) are not checkpointed, so the
//! format is unchanged by them; [`Nsga2::resume`](crate::Nsga2::resume) recomputes them for
//! the restored individuals that reach the final population.
//!
//! ```
//! use optim_nsga2::{Checkpoint, NoObserver, Nsga2, Nsga2Settings};
//! use optim_nsga2::problems::{TestProblem, TestProblemKind};
//! let problem = TestProblem::new(TestProblemKind::Zdt2);
//! let params = Nsga2Settings { population_size: 20, max_generations: Some(10), ..Default::default() }.check()?;
//! let nsga2 = Nsga2::new(params);
//! let mut saved: Vec<String> = Vec::new();
//! let mut sink = |c: &Checkpoint| -> std::io::Result<()> {
//!     saved.push(c.to_json().map_err(std::io::Error::other)?);
//!     Ok(())
//! };
//! let full = nsga2.run_with(&problem, &mut NoObserver, Some(&mut sink))?;
//! assert_eq!(saved.len(), 11); // generations 0..=10
//! // "Kill" after generation 4 and resume from its checkpoint.
//! let resumed = nsga2.resume(&problem, &Checkpoint::from_json(&saved[4])?, &mut NoObserver, None)?;
//! assert_eq!(resumed.population[0].x, full.population[0].x);
//! # Ok::<(), optim_nsga2::Error>(())
//! ```

use serde::{Deserialize, Serialize};

use crate::algorithm::Individual;
use crate::error::{Error, Result};
use crate::settings::Nsga2Settings;

/// The `format` field of every checkpoint.
pub const CHECKPOINT_FORMAT: &str = "optim-nsga2 checkpoint";
/// The format version this crate writes and reads.
pub const CHECKPOINT_VERSION: u32 = 1;

/// The state of a run after one generation (module docs for the JSON format).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    /// Always [`CHECKPOINT_FORMAT`].
    pub format: String,
    /// [`CHECKPOINT_VERSION`].
    pub version: u32,
    /// The settings of the run that wrote it.
    pub settings: Nsga2Settings,
    /// The per-variable mutation probability in use.
    #[serde(with = "real")]
    pub mutation_probability: f64,
    /// The problem's bounds.
    pub bounds: Vec<(f64, f64)>,
    /// The problem's number of objectives.
    pub num_objectives: usize,
    /// The problem's number of constraints.
    pub num_constraints: usize,
    /// Generation of `population` (0 = the initial population).
    pub generation: usize,
    /// Evaluations so far.
    pub evaluations: usize,
    /// Failed evaluations so far.
    pub failed_evaluations: usize,
    /// The stall indicator of the last generations, oldest first.
    #[serde(with = "real_vec")]
    pub stall_history: Vec<f64>,
    /// The population after survival.
    pub population: Vec<Individual>,
}

impl Checkpoint {
    /// The checkpoint as compact JSON.
    ///
    /// Errors: [`Error::CheckpointFormat`] if serialisation fails (it does not for
    /// checkpoints made by this crate).
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string(self).map_err(|e| Error::CheckpointFormat(e.to_string()))
    }

    /// Parses a checkpoint. Errors: [`Error::CheckpointFormat`] naming the line and column.
    /// (Whether it fits a run is checked by [`Nsga2::resume`](crate::Nsga2::resume).)
    pub fn from_json(text: &str) -> Result<Self> {
        serde_json::from_str(text).map_err(|e| Error::CheckpointFormat(e.to_string()))
    }
}

/// Receives the checkpoint of every generation. Closures
/// `FnMut(&Checkpoint) -> std::io::Result<()>` are sinks.
pub trait CheckpointSink {
    /// Stores `checkpoint`; an error stops the run with [`Error::CheckpointWrite`].
    fn save(&mut self, checkpoint: &Checkpoint) -> std::io::Result<()>;
}

impl<F: FnMut(&Checkpoint) -> std::io::Result<()>> CheckpointSink for F {
    fn save(&mut self, checkpoint: &Checkpoint) -> std::io::Result<()> {
        self(checkpoint)
    }
}

/// An `f64` that serialises non-finite values as strings.
#[derive(Debug, Clone, Copy)]
struct Real(f64);

impl Serialize for Real {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let v = self.0;
        if v.is_finite() {
            s.serialize_f64(v)
        } else if v.is_nan() {
            s.serialize_str("nan")
        } else if v > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }
}

impl<'de> Deserialize<'de> for Real {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = Real;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a number or one of \"inf\", \"-inf\", \"nan\"")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> std::result::Result<Real, E> {
                Ok(Real(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> std::result::Result<Real, E> {
                Ok(Real(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> std::result::Result<Real, E> {
                Ok(Real(v as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> std::result::Result<Real, E> {
                match v {
                    "inf" => Ok(Real(f64::INFINITY)),
                    "-inf" => Ok(Real(f64::NEG_INFINITY)),
                    "nan" => Ok(Real(f64::NAN)),
                    _ => Err(E::invalid_value(serde::de::Unexpected::Str(v), &self)),
                }
            }
        }
        d.deserialize_any(Visitor)
    }
}

/// `#[serde(with = "real")]` for an `f64` field.
pub(crate) mod real {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub(crate) fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        super::Real(*v).serialize(s)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        super::Real::deserialize(d).map(|r| r.0)
    }
}

/// `#[serde(with = "real_vec")]` for a `Vec<f64>` field.
pub(crate) mod real_vec {
    use serde::{Deserialize, Deserializer, Serializer};

    pub(crate) fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|&x| super::Real(x)))
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        Vec::<super::Real>::deserialize(d).map(|v| v.into_iter().map(|r| r.0).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[derive(Serialize, Deserialize)]
    struct Holder {
        #[serde(with = "real_vec")]
        v: Vec<f64>,
        #[serde(with = "real")]
        s: f64,
    }

    #[test]
    fn non_finite_values_are_strings() {
        let h = Holder {
            v: vec![f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -0.0, 1.5],
            s: f64::INFINITY,
        };
        let json = serde_json::to_string(&h).unwrap();
        assert_eq!(json, r#"{"v":["inf","-inf","nan",-0.0,1.5],"s":"inf"}"#);
        let back: Holder = serde_json::from_str(&json).unwrap();
        assert_eq!(back.v[0], f64::INFINITY);
        assert_eq!(back.v[1], f64::NEG_INFINITY);
        assert!(back.v[2].is_nan());
        assert_eq!(back.v[3].to_bits(), (-0.0f64).to_bits());
        // Integers are accepted where numbers are expected; other strings are rejected.
        let h: Holder = serde_json::from_str(r#"{"v":[1,-2],"s":3}"#).unwrap();
        assert_eq!(h.v, vec![1.0, -2.0]);
        assert!(serde_json::from_str::<Holder>(r#"{"v":["infinity"],"s":0}"#).is_err());
    }

    proptest! {
        /// Every finite f64 survives the JSON round trip bit for bit (serde_json's
        /// `float_roundtrip`; without it about one value in 10^4 is off by an ulp).
        #[test]
        fn floats_round_trip_exactly(bits in prop::collection::vec(any::<u64>(), 1..64)) {
            let v: Vec<f64> = bits.iter().map(|&b| f64::from_bits(b)).filter(|x| x.is_finite()).collect();
            let h = Holder { v: v.clone(), s: v.first().copied().unwrap_or(0.0) };
            let back: Holder = serde_json::from_str(&serde_json::to_string(&h).unwrap()).unwrap();
            for (a, b) in v.iter().zip(&back.v) {
                prop_assert_eq!(a.to_bits(), b.to_bits());
            }
        }
    }
}
