//! Every generated function of every bundled model runs without touching the heap, shown
//! by a counting global allocator.

use eldyn_runtime::nalgebra::SVector;
use eldyn_runtime::{forward_dynamics, Model};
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

fn exercise<M: Model<N>, const N: usize>(model: M) -> usize {
    let q = SVector::<f64, N>::from_fn(|i, _| 0.3 + 0.1 * i as f64);
    let qd = SVector::<f64, N>::from_fn(|i, _| -0.2 + 0.15 * i as f64);
    let (count, _) = allocations(|| {
        let m = model.mass_matrix(&q);
        let c = model.coriolis(&q, &qd);
        let ck = model.christoffel(&q);
        let g = model.gravity(&q);
        let t = model.tau(&q, &qd, &qd, &qd);
        let id = model.inverse_dynamics(&q, &qd, &qd);
        let b = model.bias(&q, &qd);
        let f = model.friction(&qd);
        let e = model.kinetic_energy(&q, &qd) + model.potential_energy(&q);
        let a = forward_dynamics(&model, &q, &qd, &t);
        (m, c, ck, g, t, id, b, f, e, a.is_ok())
    });
    count
}

#[test]
fn generated_functions_do_not_allocate() {
    // The counter counts: a Vec allocates.
    assert_eq!(allocations(|| vec![1u8; 16]).0, 1);
    for module in eldyn_robots::MODULE_NAMES {
        let count = eldyn_robots::with_model!(*module, exercise()).expect("bundled");
        assert_eq!(count, 0, "{module} allocated {count} times");
    }
}

fn exercise_linear<M: eldyn_runtime::LinearModel<N, P> + Copy, const N: usize, const P: usize>(
    model: M,
) -> usize {
    let q = SVector::<f64, N>::from_fn(|i, _| 0.3 + 0.1 * i as f64);
    let qd = SVector::<f64, N>::from_fn(|i, _| -0.2 + 0.15 * i as f64);
    let (count, _) = allocations(|| {
        let theta = model.theta();
        let y = model.regressor(&q, &qd, &qd) * theta + model.regressor_nominal(&q, &qd, &qd);
        let phi = model.phi(&q, &qd, &qd, &qd) * theta + model.kappa(&q, &qd, &qd, &qd);
        let g = model.gravity_regressor(&q) * theta + model.gravity_nominal(&q);
        let f = model.friction_regressor(&qd) * theta + model.friction_nominal(&qd);
        let m = model.mass_matrix_theta(&q, &theta);
        let c = model.coriolis_theta(&q, &qd, &theta);
        let t = model.tau_theta(&q, &qd, &qd, &qd, &theta);
        let id = model.inverse_dynamics_theta(&q, &qd, &qd, &theta);
        let plant = eldyn_runtime::Parametric::new(model, theta);
        let a = forward_dynamics(&plant, &q, &qd, &t);
        (y, phi, g, f, m, c, t, id, a.is_ok())
    });
    count
}

#[test]
fn regressor_and_parametric_functions_do_not_allocate() {
    macro_rules! each {
        ($($m:ident),*) => {
            let listed = [$(stringify!($m)),*];
            eldyn_tests::assert_lists_the_bundled_models(&listed);
            $(
                let count = exercise_linear(eldyn_robots::$m::HANDLE.0);
                assert_eq!(count, 0, "{} allocated {count} times", stringify!($m));
            )*
        };
    }
    each!(
        boom_crane,
        citedi,
        gripper_arm,
        panda,
        pelican,
        pelican_urdf,
        pendulum,
        puma560,
        ur5
    );
}

/// 20 s of each adaptive law of Part IV in closed loop on the generated Pelican.
#[test]
fn adaptive_laws_run_without_allocating() {
    use eldyn_runtime::control::{diag, AdaptiveGravity, AdaptiveSlotineLi};
    use eldyn_runtime::nalgebra::Vector2;
    use eldyn_runtime::trajectory::{Constant, SmoothSine};
    use eldyn_runtime::{simulate_closed_loop, SimConfig, State};
    let pelican = eldyn_robots::pelican::Pelican;
    let mut slotine = AdaptiveSlotineLi::new(
        pelican,
        diag([200.0, 150.0]),
        diag([3.0, 3.0]),
        diag([0.004, 0.004, 1.6]),
        SVector::zeros(),
    )
    .unwrap();
    let mut gravity = AdaptiveGravity::new(
        pelican,
        diag([30.0, 30.0]),
        diag([7.0, 3.0]),
        diag([1.0, 10.0, 500.0]),
        0.12,
        SVector::zeros(),
    )
    .unwrap();
    let start = State::at_rest(Vector2::zeros());
    let config = SimConfig::new(1e-3, 20_000);
    let (count, ok) = allocations(|| {
        let a = simulate_closed_loop(
            &pelican,
            &mut slotine,
            &SmoothSine::pelican(),
            &start,
            &config,
            &mut |_| {},
        );
        let b = simulate_closed_loop(
            &pelican,
            &mut gravity,
            &Constant(Vector2::new(0.3, 0.1)),
            &start,
            &config,
            &mut |_| {},
        );
        a.is_ok() && b.is_ok()
    });
    assert!(ok);
    assert_eq!(count, 0, "the adaptive runs allocated {count} times");
}

/// 60 s of each position-only adaptive law (Moreno-Valenzuela et al. (28)–(31) and ZDQK
/// (58)–(61)) on the generated CITEDI arm tracking (57), continuous and sampled.
#[test]
fn output_feedback_laws_run_without_allocating() {
    use eldyn_runtime::control::{
        AdaptiveOutputFeedback, Controller, Measured, OutputFeedbackGains, Zdqk, ZdqkGains,
    };
    use eldyn_runtime::nalgebra::Vector2;
    use eldyn_runtime::trajectory::SmoothSine;
    use eldyn_runtime::{simulate_closed_loop, SimConfig, State, Trajectory};
    let arm = eldyn_robots::citedi::Citedi;
    let traj = SmoothSine::seed002();
    let mut aof =
        AdaptiveOutputFeedback::new(arm, traj, OutputFeedbackGains::citedi(), SVector::zeros())
            .unwrap();
    let mut zdqk = Zdqk::new(arm, traj, ZdqkGains::citedi(), SVector::zeros()).unwrap();
    let start = State::at_rest(Vector2::zeros());
    let mut config = SimConfig::new(1e-3, 60_000);
    config.measure_velocity = false;
    let (count, ok) = allocations(|| {
        let mut theta = 0.0;
        let a = simulate_closed_loop(&arm, &mut aof, &traj, &start, &config, &mut |s| {
            let m = Measured::position_only(s.state.q);
            theta += aof_reader(s.controller_state, s.t, &m, s.reference);
        });
        let b = simulate_closed_loop(&arm, &mut zdqk, &traj, &start, &config, &mut |_| {});
        // Sampled at 1 kHz for 1 s.
        zdqk.reset();
        let mut ok = true;
        for k in 0..1000 {
            let t = k as f64 * 1e-3;
            ok &= zdqk
                .step(
                    t,
                    &Measured::position_only(traj.reference(t).q),
                    &traj.reference(t),
                )
                .is_ok();
        }
        a.is_ok() && b.is_ok() && ok && theta.is_finite()
    });
    assert!(ok);
    assert_eq!(count, 0, "the output-feedback runs allocated {count} times");
}

/// θ̂ of (31) summed, read at each logged sample as a user would.
fn aof_reader(
    s: &eldyn_runtime::control::FilterState<2, 8>,
    t: f64,
    m: &eldyn_runtime::control::Measured<2>,
    r: &eldyn_runtime::Reference<2>,
) -> f64 {
    use eldyn_runtime::control::{AdaptiveOutputFeedback, OutputFeedbackGains};
    let law = AdaptiveOutputFeedback::new(
        eldyn_robots::citedi::Citedi,
        eldyn_runtime::trajectory::SmoothSine::seed002(),
        OutputFeedbackGains::citedi(),
        SVector::zeros(),
    )
    .unwrap();
    law.theta_hat(s, t, m, r).unwrap().sum()
}
