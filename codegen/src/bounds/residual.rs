//! The residual-dynamics constants of Property 4.4, eqs. (4.21)–(4.25).

use super::constants::{Residual, ResidualBounds, TightBounds, Value};
use super::interval::{next_down, Interval};

/// The residual-dynamics constants (4.21)–(4.25) from given model constants and the
/// trajectory bounds `qd_max` = ‖q̇_d‖_M and `qdd_max` = ‖q̈_d‖_M.
#[allow(clippy::too_many_arguments)]
pub fn residual(
    kg: f64,
    k_m: f64,
    k_c1: f64,
    k_c2: f64,
    k_prime: f64,
    k_m_prime: f64,
    qd_max: f64,
    qdd_max: f64,
) -> Residual {
    let s1 = kg + k_m * qdd_max + k_c2 * qd_max * qd_max;
    let s2 = 2.0 * (k_prime + k_m_prime * qdd_max + k_c1 * qd_max * qd_max);
    let kh1 = k_c1 * qd_max;
    let kh2 = if s2 == 0.0 {
        s1
    } else if s1 == 0.0 {
        s2
    } else {
        s2 / (s2 / s1).tanh()
    };
    Residual { s1, s2, kh1, kh2 }
}

/// Certified upper bounds of the residual constants from upper bounds of the inputs
/// (every formula is increasing in each input), rounded outward.
#[allow(clippy::too_many_arguments)]
pub(super) fn residual_upper(
    kg: f64,
    k_m: f64,
    k_c1: f64,
    k_c2: f64,
    k_prime: f64,
    k_m_prime: f64,
    qd: f64,
    qdd: f64,
) -> Residual {
    let p = Interval::point;
    let qd2 = p(qd).square();
    let s1 = (p(kg) + p(k_m) * p(qdd) + p(k_c2) * qd2).hi;
    let s2 = (p(2.0) * (p(k_prime) + p(k_m_prime) * p(qdd) + p(k_c1) * qd2)).hi;
    let kh1 = (p(k_c1) * p(qd)).hi;
    let kh2 = if s2 == 0.0 {
        s1
    } else if s1 == 0.0 {
        s2
    } else {
        // s2/tanh(s2/s1) with a lower bound of tanh(s2/s1) (tanh is increasing).
        let t_lo = (p(s2) / p(s1)).lo;
        let th_lo = next_down(next_down(next_down(t_lo.tanh())));
        if th_lo > 0.0 {
            (p(s2) / p(th_lo)).hi
        } else {
            f64::INFINITY
        }
    };
    Residual { s1, s2, kh1, kh2 }
}

/// Property 4.4 from the tight constants.
pub(super) fn residual_bounds(t: &TightBounds, qd: f64, qdd: f64) -> ResidualBounds {
    let inputs = [&t.k_g, &t.k_m, &t.k_c1, &t.k_c2, &t.k_prime, &t.k_m_prime];
    if let Some(Value::Unbounded(e)) = inputs.iter().find(|v| v.is_unbounded()) {
        let reason = format!("needs a bounded constant: {e}");
        let u = || Value::Unbounded(reason.clone());
        return ResidualBounds {
            s1: u(),
            s2: u(),
            kh1: u(),
            kh2: u(),
        };
    }
    let c: Vec<f64> = inputs
        .iter()
        .map(|v| v.certified().unwrap_or(0.0))
        .collect();
    let s: Vec<f64> = inputs.iter().map(|v| v.sampled().unwrap_or(0.0)).collect();
    let rc = residual_upper(c[0], c[1], c[2], c[3], c[4], c[5], qd, qdd);
    let rs = residual(s[0], s[1], s[2], s[3], s[4], s[5], qd, qdd);
    let v = |certified: f64, sampled: f64| {
        if certified.is_finite() {
            Value::Certified { certified, sampled }
        } else {
            Value::Unbounded("the residual constant overflowed".to_string())
        }
    };
    ResidualBounds {
        s1: v(rc.s1, rs.s1),
        s2: v(rc.s2, rs.s2),
        kh1: v(rc.kh1, rs.kh1),
        kh2: v(rc.kh2, rs.kh2),
    }
}
