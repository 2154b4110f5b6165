//! The adaptive-robust controller of Roy & Baldi (Automatica 2020) on the generated
//! offshore boom crane of their §5, and the underactuated structure (4)–(5) it rests on.

use eldyn_robots::boom_crane::BoomCrane;
use eldyn_runtime::control::arc::{adaptive_rates, boom_crane as setup, Arc, ArcError, ArcNorms};
use eldyn_runtime::control::{ControlError, Controller, Measured, Reference};
use eldyn_runtime::nalgebra::{Matrix2, SMatrix, SVector, Vector2, Vector3};
use eldyn_runtime::simulate::Sample;
use eldyn_runtime::trajectory::Constant;
use eldyn_runtime::underactuated::{Block, Partition, UnderactuatedError};
use eldyn_runtime::{
    simulate_closed_loop, simulate_disturbed, Disturbance, DynamicsError, LinearModel, Model,
    NoDisturbance, Parametric, SimConfig, State,
};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; only counts calls on this thread.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        COUNT.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn allocations<R>(f: impl FnOnce() -> R) -> (usize, R) {
    let before = COUNT.with(|c| c.get());
    let r = std::hint::black_box(f());
    (COUNT.with(|c| c.get()) - before, r)
}

type Nominal = Parametric<BoomCrane, 2>;

/// θ at (m_p, J), ordered by the formulas of `PARAMETERS`.
fn theta(m_p: f64, j: f64) -> SVector<f64, 2> {
    let params = <BoomCrane as LinearModel<3, 2>>::PARAMETERS;
    SVector::from_fn(|i, _| match params[i].formula {
        "m_p" => m_p,
        "J" => j,
        other => panic!("unexpected base parameter {other}"),
    })
}

fn nominal() -> Nominal {
    Parametric::new(BoomCrane, theta(setup::NOMINAL_M_P, setup::NOMINAL_J))
}

fn controller() -> Arc<Nominal, 3, 2, 1> {
    Arc::boom_crane_defaults(nominal()).unwrap()
}

fn q_d() -> Vector3<f64> {
    setup::set_point(setup::P_L, setup::A_L, setup::B_L)
}

#[test]
fn parameters_and_set_point() {
    // The description's values are the paper's true ones: m_p = 0.5, J = 6.5.
    let params = <BoomCrane as LinearModel<3, 2>>::PARAMETERS;
    let mut formulas: Vec<_> = params.iter().map(|p| (p.formula, p.value)).collect();
    formulas.sort_by(|a, b| a.0.cmp(b.0));
    assert_eq!(formulas, vec![("J", 6.5), ("m_p", 0.5)]);
    // The nominal M is the printed (42) at m_p = 0.45, J = 6.
    let q = Vector3::new(0.7, 0.9, -0.2);
    let m = nominal().mass_matrix(&q);
    let (s, c) = ((q[0] - q[2]).sin(), (q[0] - q[2]).cos());
    assert!((m[(0, 0)] - (6.0 + 0.45 * 0.64)).abs() < 1e-12);
    assert!((m[(0, 1)] + 0.45 * 0.8 * c).abs() < 1e-12);
    assert!((m[(0, 2)] + 0.45 * 0.8 * 0.9 * s).abs() < 1e-12);
    assert!((m[(2, 2)] - 0.45 * 0.81).abs() < 1e-12);
    // §5's set point, exact: 60° and √0.48 − 0.2.
    let qd = q_d();
    assert!((qd[0] - std::f64::consts::FRAC_PI_3).abs() < 1e-15);
    assert!((qd[1] - (0.48f64.sqrt() - 0.2)).abs() < 1e-15);
    assert!((qd[1] - 0.492_820_323_027_550_9).abs() < 1e-15);
    assert_eq!(qd[2], 0.0);
}

#[test]
fn partition_blocks_and_schur_complement_by_hand() {
    // A model order with the unactuated coordinate first: q = (u, a1, a2).
    let p = Partition::<3, 2, 1>::from_flags(&[false, true, true]).unwrap();
    assert_eq!(p.actuated(), &[1, 2]);
    assert_eq!(p.unactuated(), &[0]);
    let m = SMatrix::<f64, 3, 3>::new(4.0, 1.0, 2.0, 1.0, 3.0, 0.5, 2.0, 0.5, 5.0);
    let b = p.blocks(&m);
    assert_eq!(b.aa, Matrix2::new(3.0, 0.5, 0.5, 5.0));
    assert_eq!(b.au, Vector2::new(1.0, 2.0));
    assert_eq!(b.uu[(0, 0)], 4.0);
    // M_s = M_aa − M_au M_uu⁻¹ M_auᵀ = [[3 − 1/4, 0.5 − 2/4], [0.5 − 2/4, 5 − 4/4]].
    let ms = b.schur().unwrap();
    let expect = Matrix2::new(2.75, 0.0, 0.0, 4.0);
    assert!((ms - expect).norm() < 1e-15, "{ms}");
    // split/join are inverse.
    let v = Vector3::new(7.0, 8.0, 9.0);
    let (va, vu) = p.split(&v);
    assert_eq!(va, Vector2::new(8.0, 9.0));
    assert_eq!(vu[0], 7.0);
    assert_eq!(p.join(&va, &vu), v);
    // Wrong counts are refused.
    assert!(matches!(
        Partition::<3, 1, 2>::from_flags(&[false, true, true]),
        Err(UnderactuatedError::CountMismatch { actuated: 2, .. })
    ));
    assert!(matches!(
        Partition::<3, 2, 1>::of::<BoomCrane>(),
        Ok(p) if p.actuated() == &[0, 1] && p.unactuated() == &[2]
    ));
}

#[test]
fn singular_blocks_are_named() {
    let p = Partition::<3, 2, 1>::from_flags(&[true, true, false]).unwrap();
    // M_uu = 0.
    let m = SMatrix::<f64, 3, 3>::new(2.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0);
    assert!(matches!(
        p.blocks(&m).schur(),
        Err(UnderactuatedError::Singular {
            block: Block::Muu,
            ..
        })
    ));
    // M_s singular: M_aa = M_au M_uu⁻¹ M_auᵀ = [[1, 1], [1, 1]].
    let m = SMatrix::<f64, 3, 3>::new(1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0);
    let ups_a = Matrix2::identity();
    let ups_u = Vector2::new(1.0, 1.0);
    assert!(matches!(
        p.blocks(&m).input_gain(&ups_a, &ups_u),
        Err(UnderactuatedError::Singular {
            block: Block::Schur,
            ..
        })
    ));
    // b of the crane at sin(q1 − q3) = −q2/P_L: q2 = 0.4, q1 − q3 = −π/6.
    let g = setup::gains();
    let q = Vector3::new(0.3 - std::f64::consts::FRAC_PI_6, 0.4, 0.3);
    assert!(((q[0] - q[2]).sin() + q[1] / setup::P_L).abs() < 1e-15);
    let true_blocks = p.blocks(&BoomCrane.mass_matrix(&q));
    assert!(matches!(
        true_blocks.input_gain(&g.upsilon_a, &g.upsilon_u),
        Err(UnderactuatedError::Singular {
            block: Block::InputGain,
            ..
        })
    ));
    // ... and b̂ there: the law reports it instead of returning a NaN or huge torque.
    let arc = controller();
    let meas = Measured::new(q, Vector3::zeros());
    let r = Reference::set_point(q_d());
    let err = arc.output(&arc.state(), 0.0, &meas, &r).unwrap_err();
    assert!(matches!(
        err,
        ControlError::Dynamics(DynamicsError::Singular { .. })
    ));
    assert!(matches!(
        arc.terms(&arc.state(), 0.0, &meas, &r),
        Err(ArcError::Structure(UnderactuatedError::Singular {
            block: Block::InputGain,
            ..
        }))
    ));
    // Near but not at the singular set the law is finite.
    let q_near = Vector3::new(q[0] + 0.05, q[1], q[2]);
    assert!(arc
        .output(
            &arc.state(),
            0.0,
            &Measured::new(q_near, Vector3::zeros()),
            &r
        )
        .is_ok());
}

#[test]
fn b_hat_closed_form_and_zero_swing_torque() {
    // b = (Υ_a − Υ_u M_uu⁻¹ M_auᵀ) M_s⁻¹ with Υ_a = 50 I, Υ_u = 50[1 1]ᵀ:
    // factor = 50 [[1 + P_L s/q2, 0], [P_L s/q2, 1]], s = sin(q1 − q3).
    let arc = controller();
    let q = Vector3::new(0.9, 0.6, 0.15);
    let qd = Vector3::new(0.3, -0.2, 0.5);
    let r = Reference::set_point(q_d());
    let t = arc
        .terms(&arc.state(), 0.0, &Measured::new(q, qd), &r)
        .unwrap();
    let k = setup::P_L * (q[0] - q[2]).sin() / q[1];
    let factor = Matrix2::new(1.0 + k, 0.0, k, 1.0) * 50.0;
    assert!((t.b_hat.factor - factor).norm() < 1e-12);
    // M̂_s by hand: M_aa − M_au M_uu⁻¹ M_auᵀ, M_au = [−m P_L q2 s; 0], M_uu = m q2².
    let (mp, j, pl) = (0.45, 6.0, 0.8);
    let s = (q[0] - q[2]).sin();
    let c = (q[0] - q[2]).cos();
    let ms = Matrix2::new(
        j + mp * pl * pl - mp * pl * pl * s * s,
        -mp * pl * c,
        -mp * pl * c,
        mp,
    );
    assert!((t.b_hat.schur - ms).norm() < 1e-12);
    assert!((t.b_hat.b * t.b_hat.b_inv - Matrix2::identity()).norm() < 1e-12);
    // τ = b̂⁻¹(−Λr − S_r − Δτ), exactly zero on the swing.
    let v = -(Matrix2::identity() * 15.0 * t.r) - t.s_r - t.delta_tau;
    assert!((t.tau_a - t.b_hat.b_inv * v).norm() < 1e-9 * t.tau_a.norm());
    assert_eq!(t.torque[2], 0.0);
    assert_eq!(t.torque[0], t.tau_a[0]);
    assert_eq!(t.torque[1], t.tau_a[1]);
}

#[test]
fn sliding_variable_and_gain_follow_6_8_20() {
    let arc = controller();
    let state = SVector::<f64, 4>::new(1.5, 2.0, 0.25, 3.0);
    let qd_ref = q_d();
    let q = qd_ref + Vector3::new(0.01, -0.002, 0.003);
    let qdot = Vector3::new(-0.001, 0.002, 0.0005);
    let r = Reference::set_point(qd_ref);
    let t = arc.terms(&state, 0.0, &Measured::new(q, qdot), &r).unwrap();
    let e = q - qd_ref;
    // (6) with Υ = 50, Γ = 400 and [1 1]ᵀ columns for the swing.
    let r1 = 50.0 * qdot[0] + 400.0 * e[0] + 50.0 * qdot[2] + 400.0 * e[2];
    let r2 = 50.0 * qdot[1] + 400.0 * e[1] + 50.0 * qdot[2] + 400.0 * e[2];
    assert!((t.r - Vector2::new(r1, r2)).norm() < 1e-12);
    let sr = Vector2::new(400.0 * (qdot[0] + qdot[2]), 400.0 * (qdot[1] + qdot[2]));
    assert!((t.s_r - sr).norm() < 1e-12);
    let xi = (e.norm_squared() + qdot.norm_squared()).sqrt();
    let x = (e[2] * e[2] + qdot[2] * qdot[2]).sqrt();
    assert!((t.norms.xi - xi).abs() < 1e-15);
    assert!((t.norms.x - x).abs() < 1e-15);
    let rho = (1.5 + 2.0 * xi + 0.25 * xi * xi + 3.0) / 0.5;
    assert!((t.rho - rho).abs() < 1e-12);
    // ‖r‖ ≈ 4.4 ≥ ε = 1: Δτ = ρ r/‖r‖.
    assert!(t.norms.r > 1.0);
    assert!((t.delta_tau - t.r * (rho / t.r.norm())).norm() < 1e-12);
    // Inside the boundary layer: Δτ = ρ r/ε.
    let q_in = qd_ref + Vector3::new(0.0005, 0.0, 0.0);
    let t_in = arc
        .terms(&state, 0.0, &Measured::new(q_in, Vector3::zeros()), &r)
        .unwrap();
    assert!(t_in.norms.r < 1.0);
    assert!((t_in.delta_tau - t_in.r * t_in.rho).norm() < 1e-15);
}

#[test]
fn adaptive_laws_match_the_closed_form_of_21() {
    // For a constant measurement, (21a)–(21b) are linear ODEs ẏ = c − a y with constant
    // coefficients: y(t) = c/a + (y(0) − c/a) e^{−at}. RK4 on state_derivative must match.
    let arc = controller();
    let qd_ref = q_d();
    let e = Vector3::new(0.3, -0.1, 0.2);
    let ed = Vector3::new(0.1, 0.05, -0.4);
    let meas = Measured::new(qd_ref + e, ed);
    let r = Reference::set_point(qd_ref);
    let terms = arc.terms(&arc.state(), 0.0, &meas, &r).unwrap();
    let (nr, nx, nxi) = (terms.norms.r, terms.norms.x, terms.norms.xi);
    let g = setup::gains();
    let y0 = 10.0;
    let closed = |t: f64| -> [f64; 4] {
        let mut out = [0.0; 4];
        for (i, o) in out.iter_mut().enumerate().take(3) {
            let a = g.zeta[i] * g.beta * nx * nxi.powi(i as i32);
            let c = g.eta[i] * (nr + nx) * nxi.powi(i as i32);
            *o = c / a + (y0 - c / a) * (-a * t).exp();
        }
        let a = g.gamma0 + g.gamma1 * (nxi.powi(5) - nxi.powi(4)) + g.gamma2 * (nx + nxi);
        let c = g.gamma0 * (nr + nx) + g.gamma0 * g.nu;
        out[3] = c / a + (y0 - c / a) * (-a * t).exp();
        out
    };
    let h = 1e-4;
    let mut y = arc.state();
    for k in 0..20_000 {
        let t = k as f64 * h;
        let f = |y: &SVector<f64, 4>| arc.state_derivative(y, t, &meas, &r).unwrap();
        let k1 = f(&y);
        let k2 = f(&(y + k1 * (h / 2.0)));
        let k3 = f(&(y + k2 * (h / 2.0)));
        let k4 = f(&(y + k3 * h));
        y += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    }
    let expect = closed(2.0);
    for i in 0..4 {
        assert!(
            (y[i] - expect[i]).abs() < 1e-9 * expect[i].abs().max(1.0),
            "component {i}: {} vs {}",
            y[i],
            expect[i]
        );
    }
    // The values differ from the start (the laws did act).
    assert!(expect.iter().all(|v| (v - y0).abs() > 0.1));
    // The sampled form is exact for a held measurement: one step of 2 s lands on it too.
    let mut sampled = controller();
    sampled.step(0.0, &meas, &r).unwrap();
    sampled.step(2.0, &meas, &r).unwrap();
    for (s, e) in sampled.state().iter().zip(expect.iter()) {
        assert!((s - e).abs() < 1e-12 * e.abs().max(1.0));
    }
}

#[test]
fn adaptive_laws_for_prescribed_signals() {
    // ‖r‖, ‖x‖, ‖ξ‖ prescribed in time, integrated with adaptive_rates against an
    // independent integration of (21) as printed, written out here (RK4 at h/10).
    let g = setup::gains();
    let norms = |t: f64| ArcNorms {
        r: 2.0 + (3.0 * t).sin(),
        x: 0.5 * (1.0 + (t).cos()),
        xi: 0.6 + 0.5 * (2.0 * t).sin().abs(),
    };
    let printed = |y: [f64; 4], n: ArcNorms| -> [f64; 4] {
        let mut d = [0.0; 4];
        for i in 0..3 {
            let p = n.xi.powi(i as i32);
            d[i] = g.eta[i] * (n.r + n.x) * p - g.zeta[i] * y[i] * g.beta * n.x * p;
        }
        d[3] = -y[3]
            * (g.gamma0 + g.gamma1 * (n.xi.powi(5) - n.xi.powi(4)) + g.gamma2 * (n.x + n.xi))
            + g.gamma0 * (n.r + n.x)
            + g.gamma0 * g.nu;
        d
    };
    let rk4 = |h: f64, steps: usize, f: &dyn Fn(f64, [f64; 4]) -> [f64; 4]| {
        let mut y = [10.0; 4];
        let add = |a: [f64; 4], b: [f64; 4], s: f64| -> [f64; 4] {
            [
                a[0] + s * b[0],
                a[1] + s * b[1],
                a[2] + s * b[2],
                a[3] + s * b[3],
            ]
        };
        for k in 0..steps {
            let t = k as f64 * h;
            let k1 = f(t, y);
            let k2 = f(t + h / 2.0, add(y, k1, h / 2.0));
            let k3 = f(t + h / 2.0, add(y, k2, h / 2.0));
            let k4 = f(t + h, add(y, k3, h));
            for i in 0..4 {
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        y
    };
    let ours = rk4(1e-3, 5000, &|t, y| {
        let d = adaptive_rates(&g, &SVector::from(y), &norms(t));
        [d[0], d[1], d[2], d[3]]
    });
    let reference = rk4(1e-4, 50_000, &|t, y| printed(y, norms(t)));
    for i in 0..4 {
        assert!(
            (ours[i] - reference[i]).abs() < 1e-8 * reference[i].abs().max(1.0),
            "{i}: {} vs {}",
            ours[i],
            reference[i]
        );
    }
}

/// Largest |q̃ᵢ| on t ≥ 20 s, and the largest θ̂ᵢ, γ, ρ, |τᵢ| over the run.
#[derive(Debug, Clone, Copy)]
struct Run {
    max_error: [f64; 3],
    max_state: [f64; 4],
    min_state: [f64; 4],
    max_rho: f64,
    /// Smallest ‖r‖ over the run (the saturation of (8) switches at ‖r‖ = ε = 1).
    min_r: f64,
    max_torque: [f64; 3],
    final_q: Vector3<f64>,
}

fn run(h: f64) -> Run {
    run_with(h, &NoDisturbance)
}

/// [`run`] under the disturbance `d` (entering as d_s of (1)).
fn run_with(h: f64, d: &dyn Disturbance<3>) -> Run {
    let plant = BoomCrane;
    let mut arc = controller();
    let qd = q_d();
    let steps = (40.0 / h).round() as usize;
    let mut out = Run {
        max_error: [0.0; 3],
        max_state: [f64::MIN; 4],
        min_state: [f64::MAX; 4],
        max_rho: 0.0,
        min_r: f64::INFINITY,
        max_torque: [0.0; 3],
        final_q: Vector3::zeros(),
    };
    let probe = controller();
    let initial = State::at_rest(setup::q0());
    let end = simulate_disturbed(
        &plant,
        &mut arc,
        &Constant(qd),
        &initial,
        &SimConfig::new(h, steps),
        d,
        &mut |s: &Sample<'_, 3, SVector<f64, 4>>| {
            if s.t >= 20.0 - 1e-9 {
                for i in 0..3 {
                    out.max_error[i] =
                        out.max_error[i].max((s.reference.q[i] - s.state.q[i]).abs());
                }
            }
            for i in 0..4 {
                out.max_state[i] = out.max_state[i].max(s.controller_state[i]);
                out.min_state[i] = out.min_state[i].min(s.controller_state[i]);
            }
            for i in 0..3 {
                out.max_torque[i] = out.max_torque[i].max(s.applied[i].abs());
            }
            assert_eq!(s.applied[2], 0.0, "swing torque at t = {}", s.t);
            let m = Measured::new(s.state.q, s.state.qd);
            if let Ok(t) = probe.terms(s.controller_state, s.t, &m, s.reference) {
                out.max_rho = out.max_rho.max(t.rho);
                out.min_r = out.min_r.min(t.norms.r);
            }
        },
    )
    .unwrap();
    out.final_q = end.q;
    out
}

fn sig3(x: f64) -> String {
    format!("{:.2e}", x)
}

#[test]
fn closed_loop_on_the_boom_crane_of_section_5() {
    let fine = run(5e-5);
    let coarse = run(1e-4);
    eprintln!("h = 1e-4: {coarse:?}");
    eprintln!("h = 5e-5: {fine:?}");
    // The paper's claims after t = 20 s: |q̃1| < 5°, |q̃2| < 0.05 m, |q̃3| < 3°.
    let deg = std::f64::consts::PI / 180.0;
    for r in [&fine, &coarse] {
        assert!(r.max_error[0] < 5.0 * deg, "{:?}", r.max_error);
        assert!(r.max_error[1] < 0.05, "{:?}", r.max_error);
        assert!(r.max_error[2] < 3.0 * deg, "{:?}", r.max_error);
        // Bounded gains (21c: θ̂ᵢ ≥ 0, γ > 0) and torque.
        assert!(r.min_state.iter().all(|v| *v > 0.0), "{:?}", r.min_state);
        assert!(
            r.max_state.iter().all(|v| v.is_finite() && *v < 1e6),
            "{:?}",
            r.max_state
        );
        // Measured: max θ̂ = (367.1, 95.67, 56.29), max γ = 59.59, max ρ = 797.2,
        // max |τ| = (320.0, 20.28) N·m / N.
        assert!(r.max_rho > 700.0 && r.max_rho < 900.0, "{}", r.max_rho);
        assert!((r.max_state[0] - 367.12).abs() < 0.1, "{:?}", r.max_state);
        assert!(
            r.max_torque[0] < 330.0 && r.max_torque[1] < 21.0,
            "{:?}",
            r.max_torque
        );
    }
    // The figures themselves (rad, m, rad): 3.63°, 0.0265 m, 1.31°.
    assert!(
        (fine.max_error[0] - 0.063421).abs() < 1e-5,
        "{:?}",
        fine.max_error
    );
    assert!(
        (fine.max_error[1] - 0.026535).abs() < 1e-5,
        "{:?}",
        fine.max_error
    );
    assert!(
        (fine.max_error[2] - 0.022811).abs() < 1e-5,
        "{:?}",
        fine.max_error
    );
    // Step-size independence to three significant digits.
    for i in 0..3 {
        assert_eq!(
            sig3(fine.max_error[i]),
            sig3(coarse.max_error[i]),
            "coordinate {i}"
        );
    }
    // Why the non-smooth saturation does not show: ‖r‖ never enters the boundary layer
    // ‖r‖ < ε = 1 (smallest 3.127, at t ≈ 38.4 s), so Δτ = ρ r/‖r‖ throughout, smooth
    // where r ≠ 0; even the CLI's default step 1e-3 s gives the same maxima to 1e-7.
    assert!(fine.min_r > 3.0 && fine.min_r < 3.2, "{}", fine.min_r);
    let default_step = run(1e-3);
    for i in 0..3 {
        assert!(
            (default_step.max_error[i] - fine.max_error[i]).abs() < 1e-7,
            "{:?} vs {:?}",
            default_step.max_error,
            fine.max_error
        );
    }
}

#[test]
fn a_forty_second_run_does_not_allocate() {
    let (count, end) = allocations(|| {
        let mut arc = controller();
        simulate_closed_loop(
            &BoomCrane,
            &mut arc,
            &Constant(q_d()),
            &State::at_rest(setup::q0()),
            &SimConfig::new(1e-3, 40_000),
            &mut |_s: &Sample<'_, 3, SVector<f64, 4>>| {},
        )
    });
    assert!(end.is_ok());
    assert_eq!(count, 0);
    // The counter counts.
    assert_eq!(allocations(|| vec![0u8; 4]).0, 1);
}

#[test]
fn lyapunov_solution_and_conditions_of_section_5() {
    use eldyn_runtime::control::arc::conditions::{check, lyapunov_companion, AlongRun};
    // P of the Lyapunov equation: residual AᵀP + PA + Q = 0 for a hand-picked A.
    let (k1, k2) = (3.0, 2.5);
    let q = Matrix2::new(2.0, 0.3, 0.3, 1.0);
    let p = lyapunov_companion(k1, k2, &q);
    let a = Matrix2::new(0.0, 1.0, -k1, -k2);
    assert!((a.transpose() * p + p * a + q).norm() < 1e-14);
    // The §5 set-up, with H = [1 1] (a row; the paper prints a column).
    let arc = controller();
    let p = lyapunov_companion(12_000.0, 1500.0, &setup::q_lyapunov());
    let mut along = AlongRun::new(&p);
    simulate_closed_loop(
        &BoomCrane,
        &mut controller(),
        &Constant(q_d()),
        &State::at_rest(setup::q0()),
        &SimConfig::new(1e-3, 40_000),
        &mut |s: &Sample<'_, 3, SVector<f64, 4>>| {
            along.observe(&arc, &BoomCrane, &s.state.q).unwrap();
        },
    )
    .unwrap();
    assert_eq!(along.count, 40_001);
    let verdicts = check(&arc, &setup::h(), &setup::q_lyapunov(), setup::E1, &along);
    for v in &verdicts {
        eprintln!(
            "{:<18} {:<55} {:>12.6e} vs {:>12.6e}: {}",
            v.name, v.inequality, v.lhs, v.rhs, v.holds
        );
    }
    let get = |name: &str| *verdicts.iter().find(|v| v.name == name).unwrap();
    // K₁ = [1 1]·15·400[1 1]ᵀ = 12000, K₂ = 1500.
    assert_eq!(get("k1_positive").lhs, 12_000.0);
    assert_eq!(get("k2_positive").lhs, 1500.0);
    // A's eigenvalues (−1500 ± √(1500² − 48000))/2: the slow one ≈ −8.05.
    let slow = 0.5 * (-1500.0 + (1500.0f64 * 1500.0 - 48_000.0).sqrt());
    assert!((get("a_hurwitz").lhs - slow).abs() < 1e-9);
    assert!(get("a_hurwitz").holds && get("p_positive").holds);
    // β = 3 > 1 + 1/(1 − 0.5) = 3 fails: the paper's β sits on the boundary of (21e).
    assert_eq!(get("beta").rhs, 3.0);
    assert!(!get("beta").holds);
    assert!(get("gamma2_ge_gamma1").holds);
    // Assumption 2 holds along the run but not for all q: M_au = [−m_p P_L q2 sin(q1 − q3); 0]
    // vanishes at q1 = q3. The run's smallest value is at q(0): 0.5·0.8·0.1·sin(0.1).
    let a2 = get("assumption2");
    assert!(a2.holds);
    assert!((a2.lhs - 0.04 * 0.1f64.sin()).abs() < 1e-12, "{a2:?}");
    let singular_q = Vector3::new(0.7, 0.5, 0.7);
    assert_eq!(
        Partition::<3, 2, 1>::of::<BoomCrane>()
            .unwrap()
            .blocks(&BoomCrane.mass_matrix(&singular_q))
            .au
            .norm(),
        0.0
    );
    // ‖PBg‖ stays far below the E₁ = 1 the paper reports.
    let e1 = get("e1_bound");
    assert!(e1.holds && e1.lhs < 1e-4, "{e1:?}");
    // Assumption 3: with m̂_p/m_p = 0.9 and Ĵ/J = 0.923 the mismatch stays well below 0.5.
    let a3 = get("assumption3");
    assert!(a3.holds && a3.lhs > 0.0 && a3.lhs < 0.5, "{a3:?}");
}

#[test]
fn sampled_law_tracks_the_continuous_one() {
    // Zero-order hold at every step of 1e-4 s with the exact discretisation of (21): the
    // errors on [20, 40] s agree with the continuous law's to 1e-3 relative.
    use eldyn_runtime::Sampling;
    let h = 1e-4;
    let steps = 400_000;
    let mut cfg = SimConfig::new(h, steps);
    cfg.sampling = Sampling::ZeroOrderHold { steps: 1 };
    let mut arc = controller();
    let mut max_error = [0.0f64; 3];
    let (count, end) = allocations(|| {
        simulate_closed_loop(
            &BoomCrane,
            &mut arc,
            &Constant(q_d()),
            &State::at_rest(setup::q0()),
            &cfg,
            &mut |s: &Sample<'_, 3, SVector<f64, 4>>| {
                assert_eq!(s.applied[2], 0.0);
                if s.t >= 20.0 - 1e-9 {
                    for (m, (qd, q)) in max_error
                        .iter_mut()
                        .zip(s.reference.q.iter().zip(s.state.q.iter()))
                    {
                        *m = m.max((qd - q).abs());
                    }
                }
            },
        )
    });
    assert!(end.is_ok());
    assert_eq!(count, 0);
    let continuous = [0.063421, 0.026535, 0.022811];
    for (m, c) in max_error.iter().zip(continuous.iter()) {
        assert!((m - c).abs() < 1e-3 * c, "{max_error:?}");
    }
    // reset restores θ̂ᵢ(0) = γ(0) = 10 and the clock.
    assert!(arc.state().iter().any(|v| (v - 10.0).abs() > 1.0));
    arc.reset();
    assert_eq!(arc.state(), SVector::<f64, 4>::from_element(10.0));
}

#[test]
fn bad_inputs_and_gains_are_errors() {
    use eldyn_runtime::control::arc::ArcGains;
    let arc = controller();
    let r = Reference::set_point(q_d());
    let s = arc.state();
    let nan = Vector3::new(f64::NAN, 0.5, 0.0);
    assert_eq!(
        arc.output(&s, 0.0, &Measured::new(nan, Vector3::zeros()), &r),
        Err(ControlError::NonFiniteInput { what: "q" })
    );
    assert_eq!(
        arc.output(&s, 0.0, &Measured::position_only(setup::q0()), &r),
        Err(ControlError::MissingVelocity)
    );
    let bad_state = SVector::<f64, 4>::new(1.0, f64::INFINITY, 1.0, 2.0);
    let m = Measured::new(setup::q0(), Vector3::zeros());
    assert_eq!(
        arc.output(&bad_state, 0.0, &m, &r),
        Err(ControlError::NonFiniteInput { what: "state" })
    );
    let mut stepped = controller();
    stepped.step(1.0, &m, &r).unwrap();
    assert!(matches!(
        stepped.step(0.5, &m, &r),
        Err(ControlError::TimeWentBackwards { .. })
    ));
    // E must lie in [0, 1); (21c) needs θ̂ᵢ(0) > 0 and γ(0) > ν.
    let with = |f: &dyn Fn(&mut ArcGains<2, 1>)| {
        let mut g = setup::gains();
        f(&mut g);
        Arc::<Nominal, 3, 2, 1>::new(nominal(), g, SVector::from(setup::INITIAL_STATE))
    };
    assert_eq!(
        with(&|g| g.e = 1.0).unwrap_err(),
        ControlError::InvalidGain { what: "E" }
    );
    assert_eq!(
        with(&|g| g.epsilon = 0.0).unwrap_err(),
        ControlError::InvalidGain { what: "epsilon" }
    );
    assert!(with(&|g| g.nu = 10.0).is_err());
    assert!(with(&|g| g.nu = 9.9).is_ok());
    // Counts that do not match the crane's flags (2 actuated, 1 not).
    let g0 = setup::gains();
    let wrong = Arc::<Nominal, 3, 1, 2>::new(
        nominal(),
        ArcGains {
            upsilon_a: SMatrix::identity(),
            upsilon_u: SMatrix::from_element(1.0),
            gamma_a: SMatrix::identity(),
            gamma_u: SMatrix::from_element(1.0),
            lambda: SMatrix::identity(),
            epsilon: g0.epsilon,
            e: g0.e,
            eta: g0.eta,
            zeta: g0.zeta,
            beta: g0.beta,
            gamma0: g0.gamma0,
            gamma1: g0.gamma1,
            gamma2: g0.gamma2,
            nu: g0.nu,
        },
        SVector::from(setup::INITIAL_STATE),
    );
    assert!(matches!(
        wrong,
        Err(ControlError::Dynamics(
            DynamicsError::DimensionMismatch { .. }
        ))
    ));
}

/// The §5 disturbance: d_n from `seed` held over 1 ms, or the sine alone.
fn paper_disturbance(seed: Option<u64>) -> impl Disturbance<3> {
    setup::disturbance(seed.map(|s| (s, 1e-3))).unwrap()
}

#[test]
fn noisy_runs_at_several_seeds_stay_within_the_claims_of_section_5() {
    // d_s = (0.1 sin(0.01t) + d_n)[1 1 1]ᵀ, d_n of variance 0.002 held over 1 ms, at the
    // default step 1e-4 s; and the sine alone.
    let deg = std::f64::consts::PI / 180.0;
    let quiet = run(1e-4);
    let mut runs = vec![(
        "sine only".to_string(),
        run_with(1e-4, &paper_disturbance(None)),
    )];
    for seed in 0..4u64 {
        let r = run_with(1e-4, &paper_disturbance(Some(seed)));
        runs.push((format!("seed {seed}"), r));
    }
    let mut seen: Vec<[f64; 3]> = Vec::new();
    for (name, r) in &runs {
        eprintln!("{name}: {r:?}");
        assert!(r.max_error[0] < 5.0 * deg, "{name}: {:?}", r.max_error);
        assert!(r.max_error[1] < 0.05, "{name}: {:?}", r.max_error);
        assert!(r.max_error[2] < 3.0 * deg, "{name}: {:?}", r.max_error);
        assert!(r.min_state.iter().all(|v| *v > 0.0), "{:?}", r.min_state);
        assert!(r.max_state.iter().all(|v| *v < 1e4), "{:?}", r.max_state);
        assert!(r.max_rho < 2000.0 && r.max_torque[0] < 1000.0, "{r:?}");
        seen.push(r.max_error);
    }
    // The noise is indexed by hold interval, so a coarser step sees the same samples:
    // seed 0 at 1e-3 s gives the maxima of 1e-4 s to four significant digits.
    let coarse = run_with(1e-3, &paper_disturbance(Some(0)));
    for i in 0..3 {
        let fine = runs[1].1.max_error[i];
        assert!(
            (coarse.max_error[i] - fine).abs() < 1e-4 * fine,
            "{:?} vs {:?}",
            coarse.max_error,
            runs[1].1.max_error
        );
    }
    // The disturbance acts: every run differs from the undisturbed one, the seeds from
    // each other.
    for (i, a) in seen.iter().enumerate() {
        assert_ne!(*a, quiet.max_error, "{i}");
        for b in &seen[i + 1..] {
            assert_ne!(a, b);
        }
    }
}

#[test]
fn a_noisy_forty_second_run_does_not_allocate_and_repeats_bit_for_bit() {
    let go = || {
        let mut arc = controller();
        let d = paper_disturbance(Some(11));
        let (count, end) = allocations(|| {
            simulate_disturbed(
                &BoomCrane,
                &mut arc,
                &Constant(q_d()),
                &State::at_rest(setup::q0()),
                &SimConfig::new(1e-3, 40_000),
                &d,
                &mut |s: &Sample<'_, 3, SVector<f64, 4>>| {
                    assert_eq!(s.applied[2], 0.0);
                },
            )
        });
        assert_eq!(count, 0);
        (end.unwrap(), arc.state())
    };
    let (a, sa) = go();
    let (b, sb) = go();
    for i in 0..3 {
        assert_eq!(a.q[i].to_bits(), b.q[i].to_bits());
        assert_eq!(a.qd[i].to_bits(), b.qd[i].to_bits());
    }
    for i in 0..4 {
        assert_eq!(sa[i].to_bits(), sb[i].to_bits());
    }
}

#[test]
fn the_laws_20_21_through_the_controller_for_a_prescribed_motion() {
    // A prescribed e(t), ė(t) (not a closed loop) fed to the controller as measurements:
    // its state derivative, integrated by RK4, against (21) written out here from norms
    // computed by hand from (6), ξ and x, integrated independently at a tenth of the step;
    // and ρ of (20) from the integrated state at the end.
    let arc = controller();
    let qd_ref = q_d();
    let r_ref = Reference::set_point(qd_ref);
    let e = |t: f64| {
        Vector3::new(
            0.3 * (-t).exp(),
            0.05 * (2.0 * t).sin(),
            0.1 * (3.0 * t).cos(),
        )
    };
    let ed = |t: f64| {
        Vector3::new(
            -0.3 * (-t).exp(),
            0.1 * (2.0 * t).cos(),
            -0.3 * (3.0 * t).sin(),
        )
    };
    let g = setup::gains();
    let by_hand = |t: f64, y: [f64; 4]| -> [f64; 4] {
        let (e, ed) = (e(t), ed(t));
        let r1 = 50.0 * ed[0] + 400.0 * e[0] + 50.0 * ed[2] + 400.0 * e[2];
        let r2 = 50.0 * ed[1] + 400.0 * e[1] + 50.0 * ed[2] + 400.0 * e[2];
        let nr = (r1 * r1 + r2 * r2).sqrt();
        let nx = (e[2] * e[2] + ed[2] * ed[2]).sqrt();
        let nxi = (e.norm_squared() + ed.norm_squared()).sqrt();
        let mut d = [0.0; 4];
        for i in 0..3 {
            let p = nxi.powi(i as i32);
            d[i] = g.eta[i] * (nr + nx) * p - g.zeta[i] * y[i] * g.beta * nx * p;
        }
        d[3] = -y[3] * (2.0 + (nxi.powi(5) - nxi.powi(4)) + (nx + nxi)) + 2.0 * (nr + nx) + 2.0;
        d
    };
    let ours = |t: f64, y: [f64; 4]| -> [f64; 4] {
        let m = Measured::new(qd_ref + e(t), ed(t));
        let d = arc
            .state_derivative(&SVector::from(y), t, &m, &r_ref)
            .unwrap();
        [d[0], d[1], d[2], d[3]]
    };
    let rk4 = |h: f64, steps: usize, f: &dyn Fn(f64, [f64; 4]) -> [f64; 4]| {
        let mut y = [10.0; 4];
        let add = |a: [f64; 4], b: [f64; 4], s: f64| {
            [
                a[0] + s * b[0],
                a[1] + s * b[1],
                a[2] + s * b[2],
                a[3] + s * b[3],
            ]
        };
        for k in 0..steps {
            let t = k as f64 * h;
            let k1 = f(t, y);
            let k2 = f(t + h / 2.0, add(y, k1, h / 2.0));
            let k3 = f(t + h / 2.0, add(y, k2, h / 2.0));
            let k4 = f(t + h, add(y, k3, h));
            for i in 0..4 {
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        y
    };
    let a = rk4(1e-3, 3000, &ours);
    let b = rk4(1e-4, 30_000, &by_hand);
    for i in 0..4 {
        assert!(
            (a[i] - b[i]).abs() < 1e-8 * b[i].abs().max(1.0),
            "{i}: {} vs {}",
            a[i],
            b[i]
        );
        assert!((a[i] - 10.0).abs() > 0.1, "{i}: the law did not act");
    }
    // ρ = (θ̂₀ + θ̂₁‖ξ‖ + θ̂₂‖ξ‖² + γ)/(1 − E) (20) at t = 3 s.
    let t = 3.0;
    let m = Measured::new(qd_ref + e(t), ed(t));
    let terms = arc.terms(&SVector::from(a), t, &m, &r_ref).unwrap();
    let nxi = (e(t).norm_squared() + ed(t).norm_squared()).sqrt();
    let rho = (a[0] + a[1] * nxi + a[2] * nxi * nxi + a[3]) / (1.0 - 0.5);
    assert!(
        (terms.rho - rho).abs() < 1e-12 * rho,
        "{} vs {rho}",
        terms.rho
    );
}

#[test]
fn assumption_3_on_the_visited_box_and_beyond() {
    // Assumption 3 is a statement for all q. On a 41³ grid over the box the §5 run visits
    // (q1 ∈ [0.2, 1.18], q2 ∈ [0.09, 0.69], q3 ∈ [−0.17, 0.24]; the rope dips below the
    // description's 0.1 m limit during the transient) it holds with the run's margin; on
    // q1 ∈ [0, π/2], q2 ∈ [0.1, 2], q3 ∈ [−π/4, π/4] it fails, near the set
    // sin(q1 − q3) = −q2/P_L where b and b̂ are singular (the grid misses the set itself).
    use eldyn_runtime::control::arc::conditions::{lyapunov_companion, AlongRun};
    let arc = controller();
    let p = lyapunov_companion(12_000.0, 1500.0, &setup::q_lyapunov());
    let over = |lo: [f64; 3], hi: [f64; 3]| {
        let mut along = AlongRun::new(&p);
        let n = 41;
        let mut singular = 0;
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let at =
                        |d: usize, m: usize| lo[d] + (hi[d] - lo[d]) * m as f64 / (n - 1) as f64;
                    let q = Vector3::new(at(0, i), at(1, j), at(2, k));
                    if along.observe(&arc, &BoomCrane, &q).is_err() {
                        singular += 1;
                    }
                }
            }
        }
        (along, singular)
    };
    let (visited, singular) = over([0.2, 0.09, -0.17], [1.18, 0.69, 0.24]);
    eprintln!(
        "visited box: max ||b b̂⁻¹ − I|| = {}, min ||M_au|| = {}",
        visited.max_b_mismatch, visited.min_m_au
    );
    assert_eq!(singular, 0);
    assert!(
        visited.max_b_mismatch > 0.1 && visited.max_b_mismatch < 0.11,
        "{visited:?}"
    );
    let quarter = std::f64::consts::FRAC_PI_4;
    let (wide, singular) = over(
        [0.0, 0.1, -quarter],
        [std::f64::consts::FRAC_PI_2, 2.0, quarter],
    );
    eprintln!(
        "wide box: max ||b b̂⁻¹ − I|| = {}, min ||M_au|| = {}, singular points {singular}",
        wide.max_b_mismatch, wide.min_m_au
    );
    assert!(wide.max_b_mismatch > setup::gains().e, "{wide:?}");
    // M_au vanishes on the grid points with q1 = q3 (Assumption 2).
    assert_eq!(wide.min_m_au, 0.0);
    // Approaching sin(q1 − q3) = −q2/P_L (q2 = 0.5) the mismatch grows like 1/distance:
    // no E < 1 bounds it on a region that reaches the singular set.
    let near = |eps: f64| {
        let mut along = AlongRun::new(&p);
        let d = (-0.5 / setup::P_L * (1.0 - eps)).asin();
        along
            .observe(&arc, &BoomCrane, &Vector3::new(0.3 + d, 0.5, 0.3))
            .unwrap();
        along.max_b_mismatch
    };
    let (a, b, c) = (near(1e-1), near(1e-2), near(1e-3));
    eprintln!("near the singular set: {a} {b} {c}");
    assert!(a < 0.5 && b > 0.5 && c > 5.0 && c / b > 9.0, "{a} {b} {c}");
}
