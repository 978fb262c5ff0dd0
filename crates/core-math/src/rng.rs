//! Reproducible random streams: a counter-based generator keyed by a seed and a stream id.
//!
//! # Method
//!
//! Philox4x32-10 (Salmon, Moraes, Dror & Shaw, "Parallel random numbers: as easy as 1, 2, 3",
//! SC'11, doi:10.1145/2063384.2063405), the generator of Random123, cuRAND and NumPy's
//! `Philox`. It is a keyed bijection of a 128-bit counter: block $k$ of the stream is
//! $\mathrm{Philox}_{\text{key}}(k, \text{stream})$, with the 64-bit seed as the key, the block
//! index in counter words 0-1 and the stream id in counter words 2-3. Hence:
//!
//! - every `(seed, stream)` pair is an independent sequence of $2^{64}$ blocks of four `u32`;
//! - a value depends only on `(seed, stream, position)`, never on which thread draws it or
//!   when, so a computation that gives each task its own stream (an individual of a
//!   generation, a road realisation, a sensor's noise) is identical for any thread count;
//! - the whole state is three integers ([`StreamState`]), so checkpoints restore it exactly.
//!
//! Stream ids for nested tasks are derived with [`stream_id`], a SplitMix64-style mix of the
//! path (for example `[generation, individual]`); distinct paths collide with probability
//! about $2^{-64}$ per pair.
//!
//! The known-answer test reproduces the three Random123 `kat_vectors` of `philox4x32 10`.
//!
//! ```
//! use core_math::rng::{RandomStream, stream_id};
//! let mut a = RandomStream::new(42, stream_id(&[3, 17]));
//! let x = a.uniform();
//! let mut b = RandomStream::from_state(a.state()); // resume exactly where `a` is
//! assert_eq!(a.next_u64(), b.next_u64());
//! assert!((0.0..1.0).contains(&x));
//! ```

use serde::{Deserialize, Serialize};

const M0: u32 = 0xD251_1F53;
const M1: u32 = 0xCD9E_8D57;
const W0: u32 = 0x9E37_79B9;
const W1: u32 = 0xBB67_AE85;

/// The Philox4x32-10 bijection: 10 rounds of the counter `ctr` under `key`.
pub fn philox4x32_10(ctr: [u32; 4], key: [u32; 2]) -> [u32; 4] {
    #[inline(always)]
    fn mulhilo(a: u32, b: u32) -> (u32, u32) {
        let p = u64::from(a) * u64::from(b);
        ((p >> 32) as u32, p as u32)
    }
    let mut c = ctr;
    let mut k = key;
    for round in 0..10 {
        if round > 0 {
            k[0] = k[0].wrapping_add(W0);
            k[1] = k[1].wrapping_add(W1);
        }
        let (hi0, lo0) = mulhilo(M0, c[0]);
        let (hi1, lo1) = mulhilo(M1, c[2]);
        c = [hi1 ^ c[1] ^ k[0], lo1, hi0 ^ c[3] ^ k[1], lo0];
    }
    c
}

/// Derives a stream id from a path of integers (for example `[generation, individual]`).
///
/// Deterministic and order-sensitive; a SplitMix64 finaliser (Steele, Lea & Flood 2014) is
/// applied after folding in each element.
pub fn stream_id(path: &[u64]) -> u64 {
    let mut h: u64 = 0x6A09_E667_F3BC_C909; // sqrt(2) fractional bits: an arbitrary non-zero start
    for &p in path {
        h = splitmix64(h ^ p);
    }
    h
}

#[inline]
fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The complete, serialisable state of a [`RandomStream`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct StreamState {
    /// The seed (the Philox key).
    pub seed: u64,
    /// The stream id (counter words 2-3).
    pub stream: u64,
    /// Number of 32-bit words already drawn from this stream.
    pub position: u64,
}

/// A seeded, counter-based stream of random numbers. See the module docs.
#[derive(Debug, Clone)]
pub struct RandomStream {
    key: [u32; 2],
    seed: u64,
    stream: u64,
    /// Index of the next 128-bit block to generate.
    block: u64,
    buf: [u32; 4],
    /// Next unread word of `buf` (4 = empty).
    idx: usize,
}

impl RandomStream {
    /// The stream `stream` of seed `seed`, at its start.
    pub fn new(seed: u64, stream: u64) -> Self {
        Self {
            key: [seed as u32, (seed >> 32) as u32],
            seed,
            stream,
            block: 0,
            buf: [0; 4],
            idx: 4,
        }
    }

    /// A stream positioned as recorded by [`RandomStream::state`].
    pub fn from_state(state: StreamState) -> Self {
        let mut s = Self::new(state.seed, state.stream);
        s.block = state.position / 4;
        let offset = (state.position % 4) as usize;
        if offset > 0 {
            s.refill();
            s.idx = offset;
        }
        s
    }

    /// The current state: seed, stream and words drawn so far.
    pub fn state(&self) -> StreamState {
        // `block` is the index of the next block to generate; `idx` words of the previous
        // block have been used (4 when no block is buffered).
        let position = if self.idx == 4 {
            self.block * 4
        } else {
            (self.block - 1) * 4 + self.idx as u64
        };
        StreamState {
            seed: self.seed,
            stream: self.stream,
            position,
        }
    }

    /// An independent child stream of the same seed, with id `stream_id(&[self.stream, child])`.
    pub fn child(&self, child: u64) -> Self {
        Self::new(self.seed, stream_id(&[self.stream, child]))
    }

    #[inline]
    fn refill(&mut self) {
        let ctr = [
            self.block as u32,
            (self.block >> 32) as u32,
            self.stream as u32,
            (self.stream >> 32) as u32,
        ];
        self.buf = philox4x32_10(ctr, self.key);
        self.block = self.block.wrapping_add(1);
        self.idx = 0;
    }

    /// The next 32 random bits.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        if self.idx == 4 {
            self.refill();
        }
        let v = self.buf[self.idx];
        self.idx += 1;
        v
    }

    /// The next 64 random bits (two words, low word first).
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let lo = u64::from(self.next_u32());
        let hi = u64::from(self.next_u32());
        (hi << 32) | lo
    }

    /// A uniform double in $[0, 1)$ with 53 random bits.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform double in $[lo, hi)$ (or `lo` when `hi == lo`). Callers pass `lo <= hi`.
    #[inline]
    pub fn uniform_range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// A uniform integer in $[0, n)$, without modulo bias (Lemire 2019). Returns 0 for `n == 0`.
    #[inline]
    pub fn index(&mut self, n: usize) -> usize {
        if n <= 1 {
            return 0;
        }
        let n = n as u64;
        let threshold = n.wrapping_neg() % n;
        loop {
            let m = u128::from(self.next_u64()) * u128::from(n);
            if (m as u64) >= threshold {
                return (m >> 64) as usize;
            }
        }
    }

    /// `true` with probability `p` (clamped to [0, 1]).
    #[inline]
    pub fn bernoulli(&mut self, p: f64) -> bool {
        self.uniform() < p
    }

    /// A standard normal deviate, by the Box-Muller transform of two uniforms (no cached
    /// second value, so the state stays three integers).
    #[inline]
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]: ln is finite
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// A normal deviate with mean `mean` and standard deviation `std`.
    #[inline]
    pub fn gaussian(&mut self, mean: f64, std: f64) -> f64 {
        mean + std * self.normal()
    }

    /// Shuffles `items` in place (Fisher-Yates).
    pub fn shuffle<T>(&mut self, items: &mut [T]) {
        for i in (1..items.len()).rev() {
            let j = self.index(i + 1);
            items.swap(i, j);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Random123 `kat_vectors`, lines `philox4x32 10 ...` (counter, key, expected output).
    #[test]
    fn random123_known_answers() {
        let cases: [([u32; 4], [u32; 2], [u32; 4]); 3] = [
            (
                [0; 4],
                [0; 2],
                [0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8],
            ),
            (
                [u32::MAX; 4],
                [u32::MAX; 2],
                [0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd],
            ),
            (
                [0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344],
                [0xa4093822, 0x299f31d0],
                [0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1],
            ),
        ];
        for (ctr, key, out) in cases {
            assert_eq!(philox4x32_10(ctr, key), out);
        }
    }

    #[test]
    fn stream_zero_of_seed_zero_is_philox_of_block_counter() {
        let mut s = RandomStream::new(0, 0);
        let first: Vec<u32> = (0..4).map(|_| s.next_u32()).collect();
        assert_eq!(first, [0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8]);
    }

    #[test]
    fn streams_and_seeds_differ() {
        let a: Vec<u64> = {
            let mut s = RandomStream::new(1, 0);
            (0..8).map(|_| s.next_u64()).collect()
        };
        let b: Vec<u64> = {
            let mut s = RandomStream::new(1, 1);
            (0..8).map(|_| s.next_u64()).collect()
        };
        let c: Vec<u64> = {
            let mut s = RandomStream::new(2, 0);
            (0..8).map(|_| s.next_u64()).collect()
        };
        assert_ne!(a, b);
        assert_ne!(a, c);
        assert_ne!(stream_id(&[1, 2]), stream_id(&[2, 1]));
    }

    /// Moments of 200k uniforms and normals. The tolerances are 5 standard errors:
    /// se(mean U) = sqrt(1/12/n) = 6.5e-4, se(var N) = sqrt(2/n) = 3.2e-3.
    #[test]
    fn distribution_moments() {
        let n = 200_000;
        let mut s = RandomStream::new(7, 3);
        let u: Vec<f64> = (0..n).map(|_| s.uniform()).collect();
        let mean = u.iter().sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 5.0 * 6.5e-4, "{mean}");
        assert!(u.iter().all(|x| (0.0..1.0).contains(x)));
        let z: Vec<f64> = (0..n).map(|_| s.normal()).collect();
        let zm = z.iter().sum::<f64>() / n as f64;
        let zv = z.iter().map(|x| (x - zm).powi(2)).sum::<f64>() / n as f64;
        assert!(zm.abs() < 5.0 * (1.0 / n as f64).sqrt(), "{zm}");
        assert!((zv - 1.0).abs() < 5.0 * 3.2e-3, "{zv}");
    }

    /// Chi-square of `index(10)` over 100k draws: 9 degrees of freedom, p = 0.001 critical
    /// value 27.88.
    #[test]
    fn index_is_uniform() {
        let mut s = RandomStream::new(11, 0);
        let mut counts = [0usize; 10];
        let n = 100_000;
        for _ in 0..n {
            counts[s.index(10)] += 1;
        }
        let e = n as f64 / 10.0;
        let chi2: f64 = counts.iter().map(|&c| (c as f64 - e).powi(2) / e).sum();
        assert!(chi2 < 27.88, "chi2 = {chi2}, counts {counts:?}");
        assert_eq!(s.index(0), 0);
        assert_eq!(s.index(1), 0);
    }

    #[test]
    fn shuffle_is_a_permutation() {
        let mut s = RandomStream::new(5, 5);
        let mut v: Vec<usize> = (0..50).collect();
        s.shuffle(&mut v);
        let mut sorted = v.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..50).collect::<Vec<_>>());
        assert_ne!(v, sorted);
    }

    proptest! {
        /// Restoring a state at any position continues the identical sequence.
        #[test]
        fn state_round_trip(seed in any::<u64>(), stream in any::<u64>(), skip in 0usize..37) {
            let mut a = RandomStream::new(seed, stream);
            for _ in 0..skip { a.next_u32(); }
            let st = a.state();
            prop_assert_eq!(st.position, skip as u64);
            let json = serde_json::to_string(&st).unwrap();
            let mut b = RandomStream::from_state(serde_json::from_str(&json).unwrap());
            for _ in 0..9 { prop_assert_eq!(a.next_u32(), b.next_u32()); }
        }
    }
}
