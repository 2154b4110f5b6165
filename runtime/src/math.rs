//! Elementary functions for `no_std` targets, over `libm`.
//!
//! Generated code calls these instead of the inherent `f64` methods, which need `std`.

/// Sine.
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// Cosine.
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// Sine and cosine with one argument reduction: bit for bit `(sin(x), cos(x))`, at about
/// the cost of one of them.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// `a·b + c`, the step of the sums that generated code writes as fused multiply-adds.
///
/// With the `std` feature on a target whose instruction set has a fused multiply-add
/// (x86-64 with `fma`, as the workspace's `x86-64-v3` build; AArch64), this is
/// `f64::mul_add`: one instruction, rounded once. Otherwise it is `a * b + c`, rounded
/// twice, in the same order. The two differ by the rounding of the product, at most half a
/// unit in the last place of a·b (relatively more of the result where c cancels a·b);
/// neither is the other's reference. (`core` offers no fused multiply-add, and the
/// intrinsics of `core::arch` need `unsafe`; `libm::fma` chooses its instruction at run
/// time, through a function pointer.)
#[inline(always)]
pub fn mul_add(a: f64, b: f64, c: f64) -> f64 {
    #[cfg(all(feature = "std", any(target_feature = "fma", target_arch = "aarch64")))]
    {
        f64::mul_add(a, b, c)
    }
    #[cfg(not(all(feature = "std", any(target_feature = "fma", target_arch = "aarch64"))))]
    {
        a * b + c
    }
}

/// Square root (NaN for negative input).
#[inline]
pub fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}

/// Natural exponential eˣ.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// Hyperbolic tangent.
#[inline]
pub fn tanh(x: f64) -> f64 {
    libm::tanh(x)
}

/// Absolute value.
#[inline]
pub fn abs(x: f64) -> f64 {
    libm::fabs(x)
}

/// Sign of `x` with sign(0) = 0: `1.0` for positive `x`, `-1.0` for negative `x`, `0.0`
/// for `0.0` and `-0.0`, and NaN for NaN.
///
/// This is the sign of Coulomb friction, f = f_c·sign(q̇): a joint at rest feels none.
/// (`f64::signum` is not suitable: it gives ±1 at ±0 and needs `std`.)
#[inline]
pub fn signum0(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else if x.is_nan() {
        x
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::{mul_add, signum0};

    #[test]
    fn mul_add_rounds_once_where_the_target_fuses() {
        // (1 + 2⁻³⁰)(1 − 2⁻³⁰) = 1 − 2⁻⁶⁰ exactly, which rounds to 1: minus 1, that is 0
        // rounded twice and −2⁻⁶⁰ rounded once.
        let e = 1.0 / 1_073_741_824.0;
        let r = mul_add(1.0 + e, 1.0 - e, -1.0);
        if cfg!(all(
            feature = "std",
            any(target_feature = "fma", target_arch = "aarch64")
        )) {
            assert_eq!(r, -(e * e));
        } else {
            assert_eq!(r, 0.0);
        }
        assert_eq!(mul_add(3.0, -2.0, 0.5), -5.5);
        assert!(mul_add(f64::NAN, 1.0, 1.0).is_nan());
        assert!(mul_add(f64::INFINITY, 0.0, 1.0).is_nan());
    }

    #[test]
    fn signum0_is_the_sign_with_zero_at_zero() {
        assert_eq!(signum0(2.5), 1.0);
        assert_eq!(signum0(f64::MIN_POSITIVE), 1.0);
        assert_eq!(signum0(f64::INFINITY), 1.0);
        assert_eq!(signum0(-1e-300), -1.0);
        assert_eq!(signum0(f64::NEG_INFINITY), -1.0);
        assert_eq!(signum0(0.0).to_bits(), 0.0f64.to_bits());
        assert_eq!(signum0(-0.0).to_bits(), 0.0f64.to_bits());
        assert!(signum0(f64::NAN).is_nan());
    }
}
