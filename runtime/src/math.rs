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
    use super::signum0;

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
