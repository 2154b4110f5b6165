//! `math::sin_cos` is bit for bit `(math::sin, math::cos)`: generated code calls it where a
//! model needs both of one angle, so replacing the two calls must not change any result.

use eldyn_runtime::math::{cos, sin, sin_cos};

fn same(x: f64) -> Result<(), String> {
    let (s, c) = sin_cos(x);
    let (s0, c0) = (sin(x), cos(x));
    let eq = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
    if eq(s, s0) && eq(c, c0) {
        Ok(())
    } else {
        Err(format!(
            "x = {x:e} ({:#x}): sin_cos = ({s:e}, {c:e}), sin, cos = ({s0:e}, {c0:e})",
            x.to_bits()
        ))
    }
}

/// SplitMix64, for reproducible bit patterns.
fn next(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[test]
fn sin_cos_is_bitwise_sin_and_cos_over_every_exponent() {
    let mut state = 7u64;
    // Every binary exponent, both signs, random mantissas: small arguments (where the
    // two functions' shortcuts have different thresholds), the reduction ranges, huge ones.
    for exp in 0u64..=0x7ff {
        for _ in 0..400 {
            let bits = (next(&mut state) & 0x800f_ffff_ffff_ffff) | (exp << 52);
            same(f64::from_bits(bits)).unwrap();
        }
    }
}

#[test]
fn sin_cos_is_bitwise_sin_and_cos_at_joint_angles_and_edges() {
    let mut state = 11u64;
    for _ in 0..200_000 {
        let u = (next(&mut state) >> 11) as f64 / (1u64 << 53) as f64;
        same((u - 0.5) * 40.0).unwrap();
    }
    // Around the small-argument thresholds of sin (2⁻²⁶) and cos/sin_cos (2⁻²⁷√2), and
    // around multiples of π/4.
    for centre in [
        2f64.powi(-26),
        2f64.powi(-27) * 2f64.sqrt(),
        core::f64::consts::FRAC_PI_4,
        3.0 * core::f64::consts::FRAC_PI_4,
        core::f64::consts::PI,
    ] {
        let b = centre.to_bits();
        for d in 0..20_000u64 {
            for x in [f64::from_bits(b - d), f64::from_bits(b + d)] {
                same(x).unwrap();
                same(-x).unwrap();
            }
        }
    }
    for x in [
        0.0,
        -0.0,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        f64::MIN_POSITIVE,
        5e-324,
        f64::MAX,
    ] {
        same(x).unwrap();
    }
}
