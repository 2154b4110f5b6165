//! The simulator's disturbance input and the seeded Gaussian noise: the generator against
//! published values, the noise's statistics, the zero-order hold's sample index, and a
//! held sample acting unchanged over the four RK4 stages of a step.

mod support;

use eldyn_runtime::control::Feedforward;
use eldyn_runtime::nalgebra::{SVector, Vector1};
use eldyn_runtime::noise::{standard_normal, HeldGaussian, SplitMix64};
use eldyn_runtime::simulate::{Sample, SineAndNoise};
use eldyn_runtime::trajectory::Constant;
use eldyn_runtime::{
    simulate_closed_loop, simulate_disturbed, DynamicsError, NoDisturbance, Sampling, SimConfig,
    SimulationError, State,
};
use support::Pendulum;

#[test]
fn splitmix64_matches_the_reference_sequence() {
    // The first outputs of Vigna's splitmix64.c seeded with 0.
    let mut g = SplitMix64::new(0);
    assert_eq!(g.next_u64(), 0xE220_A839_7B1D_CDAF);
    assert_eq!(g.next_u64(), 0x6E78_9E6A_A1B9_65F4);
    assert_eq!(g.next_u64(), 0x06C4_5D18_8009_454F);
    // nth is the k-th output without stepping.
    let mut g = SplitMix64::new(12345);
    for k in 0..1000 {
        assert_eq!(g.next_u64(), SplitMix64::nth(12345, k));
    }
}

#[test]
fn standard_normal_has_mean_zero_and_unit_variance() {
    let n = 200_000u64;
    let (mut s1, mut s2, mut s4) = (0.0, 0.0, 0.0);
    for k in 0..n {
        let z = standard_normal(7, k);
        assert!(z.is_finite() && z.abs() < 8.6);
        s1 += z;
        s2 += z * z;
        s4 += z * z * z * z;
    }
    let nf = n as f64;
    let mean = s1 / nf;
    let var = s2 / nf - mean * mean;
    // Five standard errors: 5/√n for the mean, 5√(2/n) for the variance.
    assert!(mean.abs() < 5.0 / nf.sqrt(), "mean {mean}");
    assert!(
        (var - 1.0).abs() < 5.0 * (2.0 / nf).sqrt(),
        "variance {var}"
    );
    // A Gaussian's fourth moment is 3 (a uniform's would be 1.8).
    assert!((s4 / nf - 3.0).abs() < 0.1, "fourth moment {}", s4 / nf);
    // Another seed gives another sequence; the same seed the same one.
    assert_ne!(standard_normal(7, 3), standard_normal(8, 3));
    assert_eq!(
        standard_normal(7, 3).to_bits(),
        standard_normal(7, 3).to_bits()
    );
    // The scaled noise has the requested variance.
    let noise = HeldGaussian::new(1, 0.002, 1e-3).unwrap();
    let v: f64 = (0..n).map(|k| noise.sample(k).powi(2)).sum::<f64>() / nf;
    assert!((v - 0.002).abs() < 5.0 * 0.002 * (2.0 / nf).sqrt(), "{v}");
}

#[test]
fn hold_index_switches_exactly_every_hold_interval() {
    // Step starts k·h as the simulator computes them, h = 1e-4 s, hold 1 ms: sample k / 10.
    // Without the rounding guard, 30·1e-4/1e-3 = 2.9999999999999996 would switch late.
    let noise = HeldGaussian::new(3, 1.0, 1e-3).unwrap();
    for k in 0..400_000u64 {
        let t = (k as f64) * 1e-4;
        assert_eq!(noise.index(t), Some(k / 10), "step {k}");
    }
    // Step 5e-5 s: twenty steps per sample.
    for k in 0..100_000u64 {
        assert_eq!(noise.index((k as f64) * 5e-5), Some(k / 20), "step {k}");
    }
    assert_eq!(noise.index(f64::NAN), None);
    assert!(noise.at(f64::INFINITY).is_nan());
    assert!(HeldGaussian::new(0, 0.002, 0.0).is_none());
    assert!(HeldGaussian::new(0, -1.0, 1e-3).is_none());
}

/// A unit mass with no gravity: q̈ = τ − d_s.
fn free_mass() -> Pendulum {
    Pendulum { j: 1.0, mgl: 0.0 }
}

#[test]
fn a_held_sample_acts_unchanged_over_the_rk4_stages_of_a_step() {
    // Feedforward on a constant reference of the free mass commands τ = 0, so each step of
    // RK4 under the held d_n is exact: q̇_{k+1} = q̇_k − h d_n(k). Had the last stage read
    // the next sample, the step would change q̇ by −h(5d_k + d_{k+1})/6 instead.
    let h = 1e-4;
    let noise = HeldGaussian::new(42, 0.002, 1e-3).unwrap();
    let d = SineAndNoise {
        amplitude: 0.0,
        omega: 0.0,
        noise: Some(noise),
        direction: Vector1::new(1.0),
    };
    for sampling in [Sampling::Continuous, Sampling::ZeroOrderHold { steps: 3 }] {
        let mut cfg = SimConfig::new(h, 1000);
        cfg.sampling = sampling;
        let mut log: Vec<(f64, f64, f64)> = Vec::new();
        simulate_disturbed(
            &free_mass(),
            &mut Feedforward::new(free_mass()),
            &Constant(Vector1::new(0.0)),
            &State::at_rest(Vector1::new(0.0)),
            &cfg,
            &d,
            &mut |s: &Sample<'_, 1>| log.push((s.t, s.state.qd[0], s.disturbance[0])),
        )
        .unwrap();
        assert_eq!(log.len(), 1001);
        for (k, w) in log.windows(2).enumerate() {
            let (_, v0, d0) = w[0];
            let (_, v1, _) = w[1];
            assert_eq!(
                d0.to_bits(),
                noise.sample(k as u64 / 10).to_bits(),
                "step {k}"
            );
            assert!(
                (v1 - v0 + h * d0).abs() < 1e-17,
                "step {k}: {v0} → {v1}, d {d0}"
            );
        }
        // The samples did change (every 10 steps).
        assert_ne!(log[9].2, log[10].2);
        assert_eq!(log[10].2, log[19].2);
    }
}

#[test]
fn a_smooth_disturbance_is_read_at_the_stage_times() {
    // d_s = a sin(ωt) on the free mass from rest: q̇(t) = −∫ d_s = −(a/ω)(1 − cos ωt), which
    // RK4 with stage-time evaluation integrates to O(h⁴); a disturbance held at the step
    // start would be off by O(h).
    let (a, w) = (0.1, 2.0);
    let d = SineAndNoise {
        amplitude: a,
        omega: w,
        noise: None,
        direction: Vector1::new(1.0),
    };
    let h = 1e-2;
    let end = simulate_disturbed(
        &free_mass(),
        &mut Feedforward::new(free_mass()),
        &Constant(Vector1::new(0.0)),
        &State::at_rest(Vector1::new(0.0)),
        &SimConfig::new(h, 300),
        &d,
        &mut |_s: &Sample<'_, 1>| {},
    )
    .unwrap();
    let t: f64 = 3.0;
    let qd = -(a / w) * (1.0 - (w * t).cos());
    let q = -(a / w) * (t - (w * t).sin() / w);
    assert!((end.qd[0] - qd).abs() < 1e-8, "{} vs {qd}", end.qd[0]);
    assert!((end.q[0] - q).abs() < 1e-8, "{} vs {q}", end.q[0]);
}

#[test]
fn no_disturbance_is_the_undisturbed_simulator_and_nan_is_an_error() {
    let p = Pendulum { j: 1.0, mgl: 1.0 };
    let start = State::at_rest(Vector1::new(0.5));
    let cfg = SimConfig::new(1e-3, 2000);
    let a = simulate_closed_loop(
        &p,
        &mut Feedforward::new(p),
        &Constant(Vector1::new(0.0)),
        &start,
        &cfg,
        &mut |_s: &Sample<'_, 1>| {},
    )
    .unwrap();
    let b = simulate_disturbed(
        &p,
        &mut Feedforward::new(p),
        &Constant(Vector1::new(0.0)),
        &start,
        &cfg,
        &NoDisturbance,
        &mut |_s: &Sample<'_, 1>| {},
    )
    .unwrap();
    assert_eq!(a, b);
    // A closure is a disturbance; one that turns NaN at t ≥ 1 s stops the run there.
    let bad = |t: f64, _tk: f64| -> SVector<f64, 1> {
        Vector1::new(if t >= 1.0 { f64::NAN } else { 0.0 })
    };
    let err = simulate_disturbed(
        &p,
        &mut Feedforward::new(p),
        &Constant(Vector1::new(0.0)),
        &start,
        &cfg,
        &bad,
        &mut |_s: &Sample<'_, 1>| {},
    )
    .unwrap_err();
    match err {
        SimulationError::Dynamics {
            t,
            error: DynamicsError::NonFiniteInput { what },
        } => {
            assert_eq!(what, "disturbance");
            assert!((t - 1.0).abs() < 1e-9, "{t}");
        }
        other => panic!("{other:?}"),
    }
}
