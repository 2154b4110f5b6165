//! The adaptive laws of Part IV on the generated Pelican with unknown {m2, I2, lc2}
//! (θ of Ex. 14.7, here in the order [m2 lc2² + I2, m2 lc2, m2]): the numbers of the
//! digest's ideal-model simulations of Ex. 15.2 and Ex. 16.3, the design conditions of
//! Ch. 15, the Lyapunov function of Ch. 16, and convergence on the pendulum of Ex. 16.1
//! and the Cartesian robot of Problem 16.4.

use eldyn_robots::pelican::Pelican;
use eldyn_runtime::control::tuning::{adaptive_gravity, ModelBounds};
use eldyn_runtime::control::{diag, AdaptiveGravity, AdaptiveSlotineLi, Controller, Measured};
use eldyn_runtime::nalgebra::{SMatrix, SVector, Vector2, Vector3};
use eldyn_runtime::trajectory::{Constant, SmoothSine};
use eldyn_runtime::{simulate_closed_loop, LinearModel, SimConfig, State};

/// Agreement to three significant digits.
fn three_digits(x: f64, expected: f64) -> bool {
    (x - expected).abs() <= 5e-3 * expected.abs()
}

fn ex15_2(eps0: f64, t_end: f64) -> (State<2>, SVector<f64, 3>) {
    use std::f64::consts::PI;
    let qd = Vector2::new(PI / 10.0, PI / 30.0);
    // Γ = diag(500, 10) on (m2, m2 lc2); the column of m2 lc2² + I2 in Φ_g is zero, so its
    // weight does not matter.
    let gamma = diag([1.0, 10.0, 500.0]);
    let mut law = AdaptiveGravity::new(
        Pelican,
        diag([30.0, 30.0]),
        diag([7.0, 3.0]),
        gamma,
        eps0,
        SVector::zeros(),
    )
    .unwrap();
    let steps = (t_end / 1e-3).round() as usize;
    let end = simulate_closed_loop(
        &Pelican,
        &mut law,
        &Constant(qd),
        &State::at_rest(Vector2::zeros()),
        &SimConfig::new(1e-3, steps),
        &mut |_| {},
    )
    .unwrap();
    let e = State {
        q: qd - end.q,
        qd: end.qd,
    };
    (e, law.state())
}

#[test]
fn example_15_2_reaches_the_digest_values() {
    let params = <Pelican as LinearModel<2, 3>>::PARAMETERS;
    assert_eq!(params[2].formula, "m2");
    assert_eq!(params[1].formula, "lc2*m2");
    let (e, theta) = ex15_2(0.12, 50.0);
    assert!(three_digits(e.q[0], 1.711e-3), "q̃₁(50) = {:e}", e.q[0]);
    assert!(three_digits(e.q[1], 3.28e-5), "q̃₂(50) = {:e}", e.q[1]);
    assert!(three_digits(theta[2], 1.95969), "θ̂(m2) = {}", theta[2]);
    assert!(three_digits(theta[1], 0.046435), "θ̂(m2 lc2) = {}", theta[1]);
    // The estimate of m2 lc2² + I2 is never excited: Φ_g has no such column.
    assert_eq!(theta[0], 0.0);
}

#[test]
fn example_15_2_with_eps0_5_converges_to_the_true_parameters() {
    let (e, theta) = ex15_2(5.0, 5.0);
    assert!(e.q.norm() < 1e-9, "q̃(5) = {:e}", e.q.norm());
    let (_, theta_long) = ex15_2(5.0, 20.0);
    assert!((theta_long[2] - 2.0458).abs() < 1e-6, "{}", theta_long[2]);
    assert!(
        (theta_long[1] - 0.04684882).abs() < 1e-8,
        "{}",
        theta_long[1]
    );
    assert!(theta[2].is_finite());
}

/// C.2–C.4 from the book's printed constants of Ex. 15.2 (λ_Max 0.475, k_C1 0.086,
/// k_g 28.99): 0.56055, 0.12367, 1.44788. With the unrounded values of the book's own
/// formulas (k_C1 0.0862584, k_g 28.99017) C.3 is 0.123653 and C.4 1.447515.
#[test]
fn example_15_2_conditions_reproduce_the_book() {
    let mut b = ModelBounds {
        lambda_max_m: 0.475,
        k_c1: 0.086,
        k_g: 28.99,
        ..ModelBounds::default()
    };
    let v = adaptive_gravity(&diag([30.0, 30.0]), &diag([7.0, 3.0]), 0.12, 2.01, &b);
    assert!((v.eps2 - 402.0).abs() < 1e-9);
    assert!((v.c2.value - 0.56055).abs() < 5e-6, "C.2 {}", v.c2.value);
    assert!((v.c3.value - 0.12367).abs() < 5e-6, "C.3 {}", v.c3.value);
    assert!((v.c4.value - 1.44788).abs() < 5e-6, "C.4 {}", v.c4.value);
    assert!(v.holds);
    b.k_g = 28.99017;
    b.k_c1 = 0.0862584;
    let v = adaptive_gravity(&diag([30.0, 30.0]), &diag([7.0, 3.0]), 0.12, 2.01, &b);
    assert!((v.c3.value - 0.123653).abs() < 5e-7, "C.3 {}", v.c3.value);
    assert!((v.c4.value - 1.447515).abs() < 5e-7, "C.4 {}", v.c4.value);
    assert!((v.c2.value - 0.56055).abs() < 5e-6 && v.holds);
    // ε₀ = 5, the book's second experiment, violates C.2 and C.3 on purpose.
    let v = adaptive_gravity(&diag([30.0, 30.0]), &diag([7.0, 3.0]), 5.0, 2.01, &b);
    assert!(!v.c2.holds && !v.c3.holds && !v.holds);
}

#[test]
fn example_16_3_reaches_the_digest_values_and_v_never_increases() {
    let theta_true = <Pelican as LinearModel<2, 3>>::theta(&Pelican);
    // Γ = diag(1.6, 0.004, 0.004) on (m2, m2 lc2, m2 lc2² + I2).
    let mut law = AdaptiveSlotineLi::new(
        Pelican,
        diag([200.0, 150.0]),
        diag([3.0, 3.0]),
        diag([0.004, 0.004, 1.6]),
        SVector::zeros(),
    )
    .unwrap();
    let reference_law = law;
    let trajectory = SmoothSine::pelican();
    let (mut max_window, mut integral) = (Vector2::<f64>::zeros(), 0.0);
    let mut previous: Option<(f64, f64)> = None;
    let mut v_prev = f64::INFINITY;
    let mut v0 = None;
    let h = 1e-3;
    let end = simulate_closed_loop(
        &Pelican,
        &mut law,
        &trajectory,
        &State::at_rest(Vector2::zeros()),
        &SimConfig::new(h, 20_000),
        &mut |s| {
            let e = s.reference.q - s.state.q;
            if s.t >= 10.0 - 1e-9 {
                max_window = max_window.zip_map(&e, |m, x| m.max(x.abs()));
            }
            let e2 = e.norm_squared();
            if let Some((t0, f0)) = previous {
                integral += 0.5 * (s.t - t0) * (f0 + e2);
            }
            previous = Some((s.t, e2));
            let m = Measured::new(s.state.q, s.state.qd);
            let v = reference_law
                .lyapunov(s.controller_state, &theta_true, &m, s.reference)
                .unwrap();
            v0.get_or_insert(v);
            assert!(
                v <= v_prev + 1e-9 * v0.unwrap(),
                "V grew at t = {}: {v} > {v_prev}",
                s.t
            );
            v_prev = v;
        },
    )
    .unwrap();
    let theta = law.state();
    assert!(three_digits(theta[2], 2.04132), "θ̂(m2) = {}", theta[2]);
    assert!(three_digits(theta[1], 0.046661), "θ̂(m2 lc2) = {}", theta[1]);
    assert!(
        three_digits(theta[0], 0.009873),
        "θ̂(m2 lc2² + I2) = {}",
        theta[0]
    );
    let qd20 = eldyn_runtime::Trajectory::reference(&trajectory, 20.0);
    let e = qd20.q - end.q;
    assert!(three_digits(e[0].abs(), 1.11e-4), "q̃₁(20) = {:e}", e[0]);
    assert!(three_digits(e[1].abs(), 1.35e-4), "q̃₂(20) = {:e}", e[1]);
    assert!(
        three_digits(max_window[0], 3.12e-4),
        "max |q̃₁| = {:e}",
        max_window[0]
    );
    assert!(
        three_digits(max_window[1], 4.77e-4),
        "max |q̃₂| = {:e}",
        max_window[1]
    );
    // ∫₀²⁰‖q̃‖² dt below the Lyapunov bound V₀/λ_min{ΛᵀK_vΛ}.
    assert!(three_digits(integral, 1.2303e-4), "∫‖q̃‖² = {integral:e}");
    let v0 = v0.unwrap();
    assert!((v0 - 1.60233).abs() < 5e-5, "V₀ = {v0}");
    let bound = v0 / 7500.0;
    assert!(integral < bound && (bound - 2.1364e-4).abs() < 1e-8);
}

/// Ex. 16.1 and Problem 16.4 from a wrong θ̂(0): the tracking error goes to zero.
#[test]
fn pendulum_and_cartesian_robot_converge_from_a_wrong_estimate() {
    use eldyn_tests::generated::{ex16_1_pendulum as pend, p16_4_cartesian as cart};
    let sine1 = SmoothSine {
        b: SVector::<f64, 1>::new(0.3),
        c: SVector::<f64, 1>::new(0.5),
        omega: SVector::<f64, 1>::new(2.0),
        alpha: 2.0,
    };
    let mut law = AdaptiveSlotineLi::new(
        pend::HANDLE.0,
        SMatrix::<f64, 1, 1>::new(20.0),
        SMatrix::<f64, 1, 1>::new(4.0),
        SMatrix::<f64, 1, 1>::new(2.0),
        SVector::<f64, 1>::new(3.0 * pend::J),
    )
    .unwrap();
    let mut late = 0.0f64;
    let end = simulate_closed_loop(
        &pend::HANDLE.0,
        &mut law,
        &sine1,
        &State::at_rest(SVector::<f64, 1>::zeros()),
        &SimConfig::new(1e-3, 30_000),
        &mut |s| {
            if s.t > 25.0 {
                late = late.max((s.reference.q - s.state.q).norm());
            }
        },
    )
    .unwrap();
    assert!(late < 1e-3, "pendulum: max |q̃| on [25, 30] s = {late:e}");
    assert!(end.q[0].is_finite());

    let sine2 = SmoothSine {
        b: Vector2::new(0.5, 0.5),
        c: Vector2::new(0.3, 0.3),
        omega: Vector2::new(3.0, 4.0),
        alpha: 2.0,
    };
    let theta0 = Vector3::new(0.0, 1.0, 1.0);
    let mut law = AdaptiveSlotineLi::new(
        cart::HANDLE.0,
        diag([50.0, 50.0]),
        diag([10.0, 10.0]),
        diag([100.0, 20.0, 20.0]),
        theta0,
    )
    .unwrap();
    let mut late = 0.0f64;
    simulate_closed_loop(
        &cart::HANDLE.0,
        &mut law,
        &sine2,
        &State::at_rest(Vector2::new(0.5, 0.5)),
        &SimConfig::new(1e-3, 60_000),
        &mut |s| {
            if s.t > 55.0 {
                late = late.max((s.reference.q - s.state.q).norm());
            }
        },
    )
    .unwrap();
    assert!(
        late < 1e-3,
        "Cartesian robot: max |q̃| on [55, 60] s = {late:e}"
    );
}

#[test]
fn gains_must_be_symmetric_positive_definite() {
    let bad = SMatrix::<f64, 2, 2>::new(1.0, 2.0, 0.0, 1.0);
    assert!(AdaptiveSlotineLi::new(
        Pelican,
        bad,
        diag([3.0, 3.0]),
        diag([1.0, 1.0, 1.0]),
        SVector::zeros()
    )
    .is_err());
    assert!(AdaptiveGravity::new(
        Pelican,
        diag([30.0, 30.0]),
        diag([7.0, 3.0]),
        diag([1.0, -1.0, 1.0]),
        0.1,
        SVector::zeros()
    )
    .is_err());
    assert!(AdaptiveGravity::new(
        Pelican,
        diag([30.0, 30.0]),
        diag([7.0, 3.0]),
        diag([1.0, 1.0, 1.0]),
        0.0,
        SVector::zeros()
    )
    .is_err());
}

/// The sampled form (θ̂ by the backward rectangle rule, torque held over each 1 ms step)
/// stays within 1 % of the continuous Ex. 16.3 run.
#[test]
fn sampled_slotine_li_follows_the_continuous_law() {
    let law = || {
        AdaptiveSlotineLi::new(
            Pelican,
            diag([200.0, 150.0]),
            diag([3.0, 3.0]),
            diag([0.004, 0.004, 1.6]),
            SVector::zeros(),
        )
        .unwrap()
    };
    let run = |sampling| {
        let mut l = law();
        let config = SimConfig {
            sampling,
            ..SimConfig::new(1e-3, 20_000)
        };
        simulate_closed_loop(
            &Pelican,
            &mut l,
            &SmoothSine::pelican(),
            &State::at_rest(Vector2::zeros()),
            &config,
            &mut |_| {},
        )
        .unwrap();
        l.state()
    };
    let continuous = run(eldyn_runtime::Sampling::Continuous);
    let sampled = run(eldyn_runtime::Sampling::ZeroOrderHold { steps: 1 });
    for i in 0..3 {
        assert!(
            (sampled[i] - continuous[i]).abs() <= 1e-2 * continuous[i].abs(),
            "θ̂{i}: sampled {} vs continuous {}",
            sampled[i],
            continuous[i]
        );
    }
}

/// The trajectory (57) of Moreno-Valenzuela et al. and its derivatives up to the third, against central
/// differences of the one below.
#[test]
fn seed002_trajectory_and_its_jerk() {
    use eldyn_runtime::Trajectory;
    let tr = SmoothSine::seed002();
    let h = 1e-5;
    for k in 0..200 {
        let t = 0.05 + 0.1 * k as f64;
        let r = tr.reference(t);
        let exact = (3.5 * t).sin() * (1.0 - (-0.05 * t * t * t).exp());
        assert!((r.q[0] - exact).abs() < 1e-15 && r.q[0] == r.q[1]);
        let (p, m) = (tr.reference(t + h), tr.reference(t - h));
        let fd = |a: f64, b: f64| (a - b) / (2.0 * h);
        assert!((fd(p.q[0], m.q[0]) - r.qd[0]).abs() < 1e-7);
        assert!((fd(p.qd[0], m.qd[0]) - r.qdd[0]).abs() < 1e-6);
        assert!(
            (fd(p.qdd[0], m.qdd[0]) - tr.jerk(t)[0]).abs() < 1e-5,
            "t = {t}"
        );
    }
    assert_eq!(tr.jerk(0.0)[0], 0.0);
}

/// Ex. 15.2 requires λ_Max{M}, k_C1 and k_g to hold for every θ in Ω, the box of the
/// book's parameter bounds m̄₂ = 2.898, Ī₂ = 0.0125, l̄_c2 = 0.02862. eldyn certifies them
/// over the coordinates and Ω together: Table 4.1's formulas reproduce the book's k_C1 and
/// k_g exactly, the tight λ_Max is within 1e-4 of the true maximum 0.4413473 (the
/// book's row sum 0.475 is above it), and the tight constants make every condition C.1–C.4 at least as
/// permissive as the book's printed constants.
#[test]
fn example_15_2_conditions_from_constants_certified_over_omega() {
    use eldyn_codegen::bounds::{compute_bounds, BoundsOptions, ParameterRange};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../robots/descriptions/pelican.toml");
    let mut model = eldyn_codegen::load(&path, "pelican.toml").expect("pelican loads");
    let omega = [("m2", 2.898), ("I2", 0.0125), ("lc2", 0.02862)];
    let parameters = omega
        .iter()
        .map(|&(name, hi)| ParameterRange::new(&model, name, 0.0, hi).expect("a parameter"))
        .collect();
    let dynamics = model.dynamics();
    let b = compute_bounds(
        &model,
        &dynamics,
        &BoundsOptions {
            parameters,
            ..BoundsOptions::default()
        },
    );
    let c = |v: &eldyn_codegen::bounds::Value| v.certified().expect("bounded");
    // Table 4.1 over Ω: k_C1 = n² m̄₂ l₁ l̄_c2 and k_g = n (m₁l_c1 + m̄₂l₁ + m̄₂l̄_c2) g.
    assert!((c(&b.textbook.k_c1) - 0.0862584).abs() < 1e-7);
    assert!((c(&b.textbook.k_g) - 28.99017).abs() < 1e-5);
    // The largest eigenvalue of M over q and Ω, at q₂ = 0 and the upper bounds.
    let lmax = c(&b.tight.lambda_max);
    assert!((0.4413473..0.4415).contains(&lmax), "λ_Max {lmax}");
    // Independent check of soundness: M of Section 5.3.2 at random (q, θ) in the box.
    let mut rng = eldyn_tests::Rng::new(152);
    let (l1, lc1, m1, i1) = (0.26, 0.0983, 6.5225, 0.1213);
    for _ in 0..2000 {
        let (m2, i2, lc2) = (
            rng.uniform(0.0, 2.898),
            rng.uniform(0.0, 0.0125),
            rng.uniform(0.0, 0.02862),
        );
        let (q1, q2) = (rng.uniform(-3.2, 3.2), rng.uniform(-3.2, 3.2));
        let c2 = q2.cos();
        let m11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2;
        let m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        let m22 = m2 * lc2 * lc2 + i2;
        let (tr, det) = (m11 + m22, m11 * m22 - m12 * m12);
        let top = 0.5 * tr + (0.25 * tr * tr - det).max(0.0).sqrt();
        assert!(top <= lmax, "λmax {top} above the certified {lmax}");
        // ‖C(q, x)y‖ ≤ k_C1‖x‖‖y‖ with C of Section 5.3.2, h = m₂l₁l_c2 sin q₂.
        let h = m2 * l1 * lc2 * q2.sin();
        let (x, y) = (
            [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)],
            [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)],
        );
        let cxy = [-h * x[1] * y[0] - h * (x[0] + x[1]) * y[1], h * x[0] * y[0]];
        let norm = |v: [f64; 2]| v[0].hypot(v[1]);
        assert!(norm(cxy) <= c(&b.tight.k_c1) * norm(x) * norm(y));
        // ‖∂g/∂q‖₂ ≤ k_g, the Jacobian of g of Section 5.3.2.
        let (a, bb) = ((m1 * lc1 + m2 * l1) * 9.81, m2 * lc2 * 9.81);
        let c12 = (q1 + q2).cos();
        let j = [a * q1.cos() + bb * c12, bb * c12, bb * c12, bb * c12];
        let fro2 = j.iter().map(|v| v * v).sum::<f64>();
        let det = j[0] * j[3] - j[1] * j[2];
        let sigma = (0.5 * (fro2 + (fro2 * fro2 - 4.0 * det * det).max(0.0).sqrt())).sqrt();
        assert!(sigma <= c(&b.tight.k_g), "‖∂g/∂q‖ {sigma}");
    }
    let book = ModelBounds {
        lambda_max_m: 0.475,
        k_c1: 0.0862584,
        k_g: 28.99017,
        ..ModelBounds::default()
    };
    let certified = ModelBounds {
        lambda_max_m: lmax,
        k_c1: c(&b.tight.k_c1),
        k_g: c(&b.tight.k_g),
        ..ModelBounds::default()
    };
    assert!(certified.k_g < 0.6 * book.k_g && certified.k_c1 < book.k_c1);
    let (kp, kv) = (diag([30.0, 30.0]), diag([7.0, 3.0]));
    let theirs = adaptive_gravity(&kp, &kv, 0.12, 2.01, &book);
    let ours = adaptive_gravity(&kp, &kv, 0.12, 2.01, &certified);
    assert!(theirs.holds && ours.holds);
    for (name, a, b) in [
        (
            "C.1 margin",
            ours.c1.value - ours.c1.bound,
            theirs.c1.value - theirs.c1.bound,
        ),
        ("(15.13)", ours.eps1_upper.value, theirs.eps1_upper.value),
        ("C.2", ours.c2.value, theirs.c2.value),
        ("C.3", ours.c3.value, theirs.c3.value),
        ("C.4", ours.c4.value, theirs.c4.value),
    ] {
        assert!(
            a >= b,
            "{name}: eldyn's {a} is less permissive than the book's {b}"
        );
    }
}
