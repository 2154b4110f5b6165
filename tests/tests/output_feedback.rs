//! The position-only adaptive laws on the generated CITEDI arm ((53)–(55), Table 1) of
//! Moreno-Valenzuela et al.: their controller (28)–(31) and the ZDQK controller (58)–(61),
//! with the gains (62)–(67) and (44), tracking (57) from q(0) = q̇(0) = 0, θ̂(0) = 0.

use eldyn_robots::citedi::Citedi;
use eldyn_runtime::control::output_feedback::{citedi_gamma, CITEDI_EPS};
use eldyn_runtime::control::{
    regressor_rate, AdaptiveOutputFeedback, ControlError, Controller, FilterState, Measured,
    OutputFeedbackGains, Zdqk, ZdqkGains,
};
use eldyn_runtime::nalgebra::{SMatrix, SVector, Vector2};
use eldyn_runtime::trajectory::{Jerk, SmoothSine};
use eldyn_runtime::{simulate_closed_loop, LinearModel, SimConfig, State, Trajectory};

type Theta = SVector<f64, 8>;

fn aof() -> AdaptiveOutputFeedback<Citedi, SmoothSine<2>, 2, 8> {
    AdaptiveOutputFeedback::new(
        Citedi,
        SmoothSine::seed002(),
        OutputFeedbackGains::citedi(),
        Theta::zeros(),
    )
    .unwrap()
}

fn zdqk() -> Zdqk<Citedi, SmoothSine<2>, 2, 8> {
    Zdqk::new(
        Citedi,
        SmoothSine::seed002(),
        ZdqkGains::citedi(),
        Theta::zeros(),
    )
    .unwrap()
}

/// Per-joint max and min of q̃ over t ∈ [20, 60] s, the final θ̂ and the largest |θ̂ᵢ|, |uᵢ|.
struct Run {
    max: [f64; 2],
    min: [f64; 2],
    theta: Theta,
    theta_peak: f64,
}

fn window_run<C, F>(law: &mut C, h: f64, theta_hat: F) -> Run
where
    C: Controller<2, State = FilterState<2, 8>>,
    F: Fn(&FilterState<2, 8>, f64, &Measured<2>, &eldyn_runtime::Reference<2>) -> Theta,
{
    let steps = (60.0 / h).round() as usize;
    let mut config = SimConfig::new(h, steps);
    config.measure_velocity = false;
    let mut max = [f64::NEG_INFINITY; 2];
    let mut min = [f64::INFINITY; 2];
    let mut theta = Theta::zeros();
    let mut peak: f64 = 0.0;
    simulate_closed_loop(
        &Citedi,
        law,
        &SmoothSine::seed002(),
        &State::at_rest(Vector2::zeros()),
        &config,
        &mut |s| {
            let th = theta_hat(
                s.controller_state,
                s.t,
                &Measured::position_only(s.state.q),
                s.reference,
            );
            peak = peak.max(th.amax());
            theta = th;
            if s.t >= 20.0 - 1e-9 {
                let e = s.reference.q - s.state.q;
                for i in 0..2 {
                    max[i] = max[i].max(e[i]);
                    min[i] = min[i].min(e[i]);
                }
            }
        },
    )
    .unwrap();
    Run {
        max,
        min,
        theta,
        theta_peak: peak,
    }
}

fn aof_run(h: f64) -> Run {
    let mut law = aof();
    let reader = aof();
    window_run(&mut law, h, |s, t, m, r| {
        reader.theta_hat(s, t, m, r).unwrap()
    })
}

fn zdqk_run(h: f64) -> Run {
    let mut law = zdqk();
    let reader = zdqk();
    window_run(&mut law, h, |s, t, m, r| {
        reader.theta_hat(s, t, m, r).unwrap()
    })
}

fn three_digits(a: f64, b: f64) -> bool {
    (a - b).abs() <= 5e-4 * a.abs().max(b.abs())
}

fn check_tracking(name: &str, fine: &Run, coarse: &Run) {
    for i in 0..2 {
        let peak = fine.max[i].abs().max(fine.min[i].abs());
        assert!(
            peak < 3e-2 && peak > 1e-6,
            "{name}: peak |q̃{}| on [20, 60] s = {peak:e}",
            i + 1
        );
        assert!(
            three_digits(fine.max[i], coarse.max[i]),
            "{name}: max q̃{} {} (h = 2.5e-4) vs {} (h = 1e-3)",
            i + 1,
            fine.max[i],
            coarse.max[i]
        );
        assert!(
            three_digits(fine.min[i], coarse.min[i]),
            "{name}: min q̃{} {} (h = 2.5e-4) vs {} (h = 1e-3)",
            i + 1,
            fine.min[i],
            coarse.min[i]
        );
    }
    // θ̂ stays bounded: within ten times the largest parameter of Table 1 (0.048).
    assert!(
        fine.theta_peak.is_finite() && fine.theta_peak < 0.5,
        "{name}: peak |θ̂| = {}",
        fine.theta_peak
    );
    assert!(fine.theta.iter().all(|x| x.is_finite()));
}

#[test]
fn adaptive_output_feedback_tracks_57_independently_of_the_step() {
    let coarse = aof_run(1e-3);
    let fine = aof_run(2.5e-4);
    check_tracking("adaptive-output-feedback", &fine, &coarse);
}

#[test]
fn zdqk_tracks_57_independently_of_the_step() {
    let coarse = zdqk_run(1e-3);
    let fine = zdqk_run(2.5e-4);
    check_tracking("zdqk", &fine, &coarse);
}

/// Ẏ of (56) in closed form, for the regressor of the CITEDI arm.
fn y56_rate(
    q: &Vector2<f64>,
    v: &Vector2<f64>,
    a: &Vector2<f64>,
    j: &Vector2<f64>,
) -> SMatrix<f64, 2, 8> {
    let (s, c) = q[1].sin_cos();
    let mut y = SMatrix::<f64, 2, 8>::zeros();
    y[(0, 0)] = j[0];
    y[(0, 1)] = -s * v[1] * (2.0 * a[0] + a[1]) + c * (2.0 * j[0] + j[1])
        - c * v[1] * v[1] * (2.0 * v[0] + v[1])
        - s * a[1] * (2.0 * v[0] + v[1])
        - s * v[1] * (2.0 * a[0] + a[1]);
    y[(0, 2)] = j[1];
    y[(1, 3)] = j[0];
    y[(1, 4)] = -s * v[1] * a[0] + c * j[0] + c * v[1] * v[0] * v[0] + 2.0 * s * v[0] * a[0];
    y[(1, 5)] = j[1];
    y[(0, 6)] = a[0];
    y[(1, 7)] = a[1];
    y
}

#[test]
fn regressor_rate_is_the_derivative_of_56() {
    let mut worst: f64 = 0.0;
    for k in 0..50 {
        let x = k as f64;
        let q = Vector2::new((0.7 * x).sin() * 2.0, (1.3 * x + 0.4).cos() * 3.0);
        let v = Vector2::new((0.9 * x).cos() * 4.0, (0.5 * x).sin() * 3.0 - 1.0);
        let a = Vector2::new((1.1 * x).sin() * 10.0, (0.3 * x).cos() * 7.0);
        let j = Vector2::new((1.7 * x).cos() * 30.0, (2.3 * x).sin() * 20.0);
        let got = regressor_rate(&Citedi, &q, &v, &a, &j);
        let want = y56_rate(&q, &v, &a, &j);
        let scale = want.amax().max(1.0);
        worst = worst.max((got - want).amax() / scale);
    }
    eprintln!("regressor_rate vs (56): largest relative deviation {worst:e}");
    assert!(worst < 1e-11, "largest relative deviation {worst:e}");
    // q̇ = 0: the position term vanishes exactly.
    let z = Vector2::zeros();
    let a = Vector2::new(0.3, -0.2);
    let j = Vector2::new(1.0, 2.0);
    let got = regressor_rate(&Citedi, &Vector2::new(0.5, 1.0), &z, &a, &j);
    assert_eq!(got, y56_rate(&Vector2::new(0.5, 1.0), &z, &a, &j));
}

/// Ẏ of a Lagrangian model with gravity (the Pelican) against a central difference of
/// Y(q_d(t), q̇_d(t), q̈_d(t)) in time along the §5.4 trajectory.
#[test]
fn regressor_rate_along_a_trajectory_of_the_pelican() {
    use eldyn_robots::pelican::Pelican;
    let s = SmoothSine::pelican();
    let y = |t: f64| {
        let r = s.reference(t);
        <Pelican as LinearModel<2, 3>>::regressor(&Pelican, &r.q, &r.qd, &r.qdd)
    };
    for k in 1..20 {
        let t = 0.37 * k as f64;
        let r = s.reference(t);
        let got = regressor_rate(&Pelican, &r.q, &r.qd, &r.qdd, &Jerk::jerk(&s, t));
        let h = 1e-3;
        let fd = (y(t - 2.0 * h) - y(t + 2.0 * h) + (y(t + h) - y(t - h)) * 8.0) / (12.0 * h);
        let dev = (got - fd).amax() / fd.amax().max(1.0);
        assert!(dev < 1e-8, "t = {t}: deviation {dev:e}");
    }
}

/// θ̂ from (31) (resp. (61)) as implemented, against θ̂(0) plus the integral of the
/// differentiated form Γ_aY_dᵀ(q̃̇ + ε tanh(σq̃)) (resp. Γ_aY_dᵀ(q̃̇ + α₁tanh(q̃) + α₂y)),
/// evaluated with the plant's velocity and integrated by the trapezoid rule over a 10 s run.
fn compare_with_differentiated<C, F, D>(law: &mut C, theta_hat: F, rate: D) -> f64
where
    C: Controller<2, State = FilterState<2, 8>>,
    F: Fn(&FilterState<2, 8>, f64, &Measured<2>, &eldyn_runtime::Reference<2>) -> Theta,
    D: Fn(&FilterState<2, 8>, &State<2>, &eldyn_runtime::Reference<2>) -> Theta,
{
    let h = 2.5e-4;
    let mut config = SimConfig::new(h, (10.0 / h) as usize);
    config.measure_velocity = false;
    let mut integral = Theta::zeros();
    let mut previous: Option<Theta> = None;
    let mut worst: f64 = 0.0;
    let mut peak: f64 = 0.0;
    simulate_closed_loop(
        &Citedi,
        law,
        &SmoothSine::seed002(),
        &State::at_rest(Vector2::zeros()),
        &config,
        &mut |s| {
            let d = rate(s.controller_state, s.state, s.reference);
            if let Some(p) = previous {
                integral += (p + d) * (0.5 * h);
            }
            previous = Some(d);
            let th = theta_hat(
                s.controller_state,
                s.t,
                &Measured::position_only(s.state.q),
                s.reference,
            );
            peak = peak.max(th.amax());
            worst = worst.max((th - integral).amax());
        },
    )
    .unwrap();
    assert!(peak > 1e-3, "θ̂ barely moved: {peak:e}");
    worst / peak
}

#[test]
fn update_law_31_agrees_with_its_differentiated_form() {
    let mut law = aof();
    let reader = aof();
    let gamma = citedi_gamma();
    let dev = compare_with_differentiated(
        &mut law,
        |s, t, m, r| reader.theta_hat(s, t, m, r).unwrap(),
        |_, x, r| {
            let e = r.q - x.q;
            let ed = r.qd - x.qd;
            let y = Citedi.regressor(&r.q, &r.qd, &r.qdd);
            gamma * (y.transpose() * (ed + e.map(f64::tanh) * CITEDI_EPS))
        },
    );
    eprintln!("implemented vs differentiated update law: relative deviation {dev:e}");
    assert!(dev < 1e-6, "relative deviation {dev:e}");
}

#[test]
fn update_law_61_agrees_with_its_differentiated_form() {
    let mut law = zdqk();
    let reader = zdqk();
    let gamma = citedi_gamma();
    let dev = compare_with_differentiated(
        &mut law,
        |s, t, m, r| reader.theta_hat(s, t, m, r).unwrap(),
        |s, x, r| {
            let e = r.q - x.q;
            let ed = r.qd - x.qd;
            let yv = reader
                .filter_output(s, &Measured::position_only(x.q), r)
                .unwrap();
            let y = Citedi.regressor(&r.q, &r.qd, &r.qdd);
            // α₁ = α₂ = 1 (63)–(64)
            gamma * (y.transpose() * (ed + e.map(f64::tanh) + yv))
        },
    );
    eprintln!("implemented vs differentiated update law: relative deviation {dev:e}");
    assert!(dev < 1e-6, "relative deviation {dev:e}");
}

/// Output and state derivative at a few states with q̇ absent, NaN, infinite or garbage:
/// bit-identical, and a sampled run is bit-identical too.
fn velocity_is_never_read<C: Controller<2, State = FilterState<2, 8>> + Clone>(law: C) {
    let s = SmoothSine::seed002();
    let corrupt = [
        None,
        Some(Vector2::new(f64::NAN, f64::NAN)),
        Some(Vector2::new(f64::INFINITY, -1e300)),
        Some(Vector2::new(123.0, -4.5)),
    ];
    for k in 0..10 {
        let t = 1.3 * k as f64;
        let r = s.reference(t);
        let q = r.q + Vector2::new(0.01 * (k as f64).sin(), -0.004 * k as f64 * 0.1);
        let state = FilterState {
            filter: Vector2::new(0.001 * k as f64, -0.0005 * k as f64),
            integral: Theta::from_fn(|i, _| 1e-3 * (i as f64 - 3.0) * (k as f64)),
        };
        let base = law
            .output(&state, t, &Measured::position_only(q), &r)
            .unwrap();
        let dbase = law
            .state_derivative(&state, t, &Measured::position_only(q), &r)
            .unwrap();
        for qd in corrupt {
            let m = Measured { q, qd };
            assert_eq!(law.output(&state, t, &m, &r).unwrap(), base);
            assert_eq!(law.state_derivative(&state, t, &m, &r).unwrap(), dbase);
        }
    }
    // Sampled mode, 2 s at 1 kHz, with the true velocity versus NaN.
    let run = |nan: bool| {
        let mut l = law.clone();
        let mut x = State::at_rest(Vector2::<f64>::zeros());
        let mut us = Vec::new();
        for k in 0..2000 {
            let t = k as f64 * 1e-3;
            let m = Measured {
                q: x.q,
                qd: Some(if nan { Vector2::repeat(f64::NAN) } else { x.qd }),
            };
            let u = l.step(t, &m, &s.reference(t)).unwrap().torque;
            us.push(u);
            x = eldyn_runtime::rk4_step(&Citedi, t, &x, 1e-3, &mut |_, _| u).unwrap();
        }
        us
    };
    assert_eq!(run(false), run(true));
}

#[test]
fn neither_law_reads_the_velocity() {
    velocity_is_never_read(aof());
    velocity_is_never_read(zdqk());
}

#[test]
fn zdqk_reports_leaving_the_filter_domain() {
    let law = zdqk();
    let s = SmoothSine::seed002();
    let r = s.reference(1.0);
    let m = Measured::position_only(r.q);
    // q̃ = 0, so y = p: |p₂| = 1 is on the boundary of |yᵢ| < 1.
    let state = FilterState {
        filter: Vector2::new(0.2, 1.0),
        integral: Theta::zeros(),
    };
    match law.output(&state, 1.0, &m, &r) {
        Err(ControlError::OutsideDomain { what: "y", value }) => assert_eq!(value, 1.0),
        other => panic!("expected OutsideDomain, got {other:?}"),
    }
    assert!(matches!(
        law.state_derivative(&state, 1.0, &m, &r),
        Err(ControlError::OutsideDomain { what: "y", .. })
    ));
    // y through K_f q̃: p = 0, q̃₁ = −0.6 gives y₁ = 1.2.
    let far = Measured::position_only(r.q + Vector2::new(0.6, 0.0));
    assert!(matches!(
        law.output(&FilterState::zeros(), 1.0, &far, &r),
        Err(ControlError::OutsideDomain { what: "y", .. })
    ));
    // Inside the domain the barrier term is finite and grows as |y| → 1.
    let near = |p: f64| {
        let st = FilterState {
            filter: Vector2::new(0.0, p),
            integral: Theta::zeros(),
        };
        law.output(&st, 1.0, &m, &r).unwrap().feedback[1]
    };
    assert!(near(-0.999) > near(-0.9) && near(-0.9) > 0.0);
    let nan = FilterState {
        filter: Vector2::new(f64::NAN, 0.0),
        integral: Theta::zeros(),
    };
    assert!(law.output(&nan, 1.0, &m, &r).is_err());
}

#[test]
fn gains_are_validated_and_start_at_sets_consistent_filter_states() {
    let mut g = OutputFeedbackGains::citedi();
    g.eps = 0.0;
    assert!(matches!(
        AdaptiveOutputFeedback::new(Citedi, SmoothSine::seed002(), g, Theta::zeros()),
        Err(ControlError::InvalidGain { what: "eps" })
    ));
    let mut z = ZdqkGains::citedi();
    z.kf[0] = -1.0;
    assert!(matches!(
        Zdqk::new(Citedi, SmoothSine::seed002(), z, Theta::zeros()),
        Err(ControlError::InvalidGain { what: "kf" })
    ));
    // From q(0) ≠ q_d(0): ϑ̃(0) = 0, y(0) = 0 and θ̂(0) = θ̂₀.
    let theta0 = Theta::from_fn(|i, _| 0.01 * i as f64);
    let q0 = Vector2::new(0.1, -0.2);
    let t0 = 2.0;
    let r = SmoothSine::seed002().reference(t0);
    let m = Measured::position_only(q0);
    let a = AdaptiveOutputFeedback::new(
        Citedi,
        SmoothSine::seed002(),
        OutputFeedbackGains::citedi(),
        theta0,
    )
    .unwrap()
    .start_at(t0, &q0)
    .unwrap();
    let st = a.state();
    assert!(a.filter_output(&st, &m, &r).amax() < 1e-12);
    assert!((a.theta_hat(&st, t0, &m, &r).unwrap() - theta0).amax() < 1e-15);
    let z = Zdqk::new(Citedi, SmoothSine::seed002(), ZdqkGains::citedi(), theta0)
        .unwrap()
        .start_at(t0, &q0)
        .unwrap();
    let st = z.state();
    assert!(z.filter_output(&st, &m, &r).unwrap().amax() < 1e-12);
    assert!((z.theta_hat(&st, t0, &m, &r).unwrap() - theta0).amax() < 1e-15);
}

#[test]
fn readme_lists_both_laws_in_the_controller_table() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    for law in ["adaptive-output-feedback", "zdqk"] {
        let row = format!("| `{law}` |");
        assert!(
            readme.lines().any(|l| l.starts_with(&row)),
            "README has no controller-table row for `{law}`"
        );
    }
}
