//! Seeded, reproducible pseudo-random numbers for simulated disturbances, without `std`,
//! allocation or platform mathematics.
//!
//! - [`SplitMix64`]: Steele, Lea and Flood's SplitMix64 generator (the seeding generator of
//!   the xoshiro family). Its k-th output is a pure function of (seed, k)
//!   ([`SplitMix64::nth`]), so a sample can be drawn by index, independently of how often
//!   or in which order other samples were drawn.
//! - [`standard_normal`]: the k-th standard Gaussian of a seed, by the Box–Muller transform
//!   of two SplitMix64 outputs (cosine branch only, so that sample k uses outputs 2k and
//!   2k + 1 and nothing else).
//! - [`HeldGaussian`]: zero-mean Gaussian noise of a given variance, zero-order held over
//!   intervals of length H: its value at time t is sample ⌊(t − t₀)/H⌋ (see
//!   [`HeldGaussian::index`] for the rounding guard).
//!
//! Every operation is IEEE-754 arithmetic or a function of `libm` (a Rust port of musl's
//! libm, the same code on every target), so the numbers are identical bit for bit on every
//! machine and in every build.

use crate::math;

/// The golden-ratio increment of SplitMix64, ⌊2⁶⁴/φ⌋ (odd).
const GOLDEN: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64's output function: a bijective mixer of 64-bit words.
const fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The SplitMix64 pseudo-random generator (64-bit state, period 2⁶⁴).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator seeded with `seed`.
    pub const fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }

    /// The next 64-bit output (the first call returns [`SplitMix64::nth`]`(seed, 0)`).
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GOLDEN);
        mix(self.state)
    }

    /// The `k`-th output (from 0) of the generator seeded with `seed`, without stepping
    /// through the first k: mix(seed + (k + 1)·φ64).
    pub const fn nth(seed: u64, k: u64) -> u64 {
        mix(seed.wrapping_add(k.wrapping_add(1).wrapping_mul(GOLDEN)))
    }
}

/// 2⁻⁵³.
const TWO_POW_M53: f64 = 1.0 / 9_007_199_254_740_992.0;

/// A uniform number in (0, 1] from the top 53 bits of `x` (never 0, so its logarithm is
/// finite).
fn open_zero_unit(x: u64) -> f64 {
    ((x >> 11) + 1) as f64 * TWO_POW_M53
}

/// A uniform number in [0, 1) from the top 53 bits of `x`.
fn unit(x: u64) -> f64 {
    (x >> 11) as f64 * TWO_POW_M53
}

/// The `k`-th standard Gaussian (mean 0, variance 1) of `seed`: Box–Muller,
/// z = √(−2 ln u₁) cos(2π u₂) with u₁ ∈ (0, 1], u₂ ∈ [0, 1) from SplitMix64 outputs 2k and
/// 2k + 1. Always finite (|z| ≤ √(−2 ln 2⁻⁵³) ≈ 8.57).
pub fn standard_normal(seed: u64, k: u64) -> f64 {
    let u1 = open_zero_unit(SplitMix64::nth(seed, k.wrapping_mul(2)));
    let u2 = unit(SplitMix64::nth(seed, k.wrapping_mul(2).wrapping_add(1)));
    math::sqrt(-2.0 * libm::log(u1)) * math::cos(2.0 * core::f64::consts::PI * u2)
}

/// Zero-mean Gaussian noise of variance `variance`, held constant over each interval
/// [t₀ + kH, t₀ + (k + 1)H) of length `hold` = H, sample k being
/// √variance · [`standard_normal`]`(seed, k)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeldGaussian {
    /// Seed of the sequence.
    pub seed: u64,
    /// Variance σ² (finite, ≥ 0).
    pub variance: f64,
    /// Hold interval H (finite, > 0).
    pub hold: f64,
    /// Start t₀ of sample 0.
    pub t0: f64,
}

/// The default hold interval, 1 ms.
pub const DEFAULT_HOLD: f64 = 1e-3;

impl HeldGaussian {
    /// Noise of `variance` held over `hold` from t₀ = 0; `None` unless the variance is
    /// finite and ≥ 0 and the hold finite and > 0.
    pub fn new(seed: u64, variance: f64, hold: f64) -> Option<Self> {
        (variance.is_finite() && variance >= 0.0 && hold.is_finite() && hold > 0.0).then_some(
            HeldGaussian {
                seed,
                variance,
                hold,
                t0: 0.0,
            },
        )
    }

    /// The sample index of time `t`: ⌊x + 10⁻⁹(1 + |x|)⌋ with x = (t − t₀)/H, as a
    /// two's-complement `u64` (times before t₀ give wrapped negative indices); `None` for a
    /// non-finite `t`.
    ///
    /// The guard 10⁻⁹(1 + |x|) makes a time that is a whole number of hold intervals up
    /// to rounding (such as the start of step 30 of 10⁻⁴ s with H = 10⁻³ s, where
    /// 30·10⁻⁴/10⁻³ evaluates to 2.9999999999999996) start the new sample, instead of
    /// switching one step late at some boundaries and on time at others.
    pub fn index(&self, t: f64) -> Option<u64> {
        let x = (t - self.t0) / self.hold;
        if !x.is_finite() || math::abs(x) > 9.0e18 {
            return None;
        }
        Some(libm::floor(x + 1e-9 * (1.0 + math::abs(x))) as i64 as u64)
    }

    /// Sample `k`.
    pub fn sample(&self, k: u64) -> f64 {
        math::sqrt(self.variance) * standard_normal(self.seed, k)
    }

    /// The held value at time `t` (NaN for a non-finite `t`).
    pub fn at(&self, t: f64) -> f64 {
        match self.index(t) {
            Some(k) => self.sample(k),
            None => f64::NAN,
        }
    }
}
