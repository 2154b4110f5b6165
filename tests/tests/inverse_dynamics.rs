//! The ordinary Newton–Euler inverse dynamics and bias that tree models generate beside
//! the fused Christoffel τ: the same numbers, for every bundled model and tree fixture (and
//! M with the bias from one pass), and forward dynamics through them inverts them.

use eldyn_runtime::nalgebra::SVector;
use eldyn_runtime::{forward_dynamics, DynamicsError, Model};
use eldyn_tests::generated::{branched_slider, scara, slider1, xarm7_friction};
use eldyn_tests::{zero_rows, Rng};

fn assert_close<const N: usize>(
    what: &str,
    robot: &str,
    got: &SVector<f64, N>,
    want: &SVector<f64, N>,
    tol: f64,
) {
    let scale = want.iter().fold(1.0f64, |a, x| a.max(x.abs()));
    for i in 0..N {
        assert!(
            (got[i] - want[i]).abs() <= tol * scale,
            "{robot}: {what}[{i}] = {}, expected {} (scale {scale})",
            got[i],
            want[i]
        );
    }
}

/// Checks 100 random states; returns how many had a non-zero velocity product, so the
/// caller can see the comparison was not vacuous.
fn check<M: Model<N>, const N: usize>(model: M) -> usize {
    let mut rng = Rng::new(1414);
    let mut moving = 0;
    for _ in 0..100 {
        let q = SVector::<f64, N>::from_fn(|_, _| rng.uniform(-3.0, 3.0));
        let qd = SVector::<f64, N>::from_fn(|_, _| rng.uniform(-2.0, 2.0));
        let qdd = SVector::<f64, N>::from_fn(|_, _| rng.uniform(-2.0, 2.0));
        let id = model.inverse_dynamics(&q, &qd, &qdd);
        let fused = model.tau(&q, &qd, &qd, &qdd) + model.friction(&qd);
        assert_close("inverse dynamics vs fused τ", M::NAME, &id, &fused, 1e-11);
        let zero = SVector::<f64, N>::zeros();
        let bias = model.bias(&q, &qd);
        let want = model.coriolis(&q, &qd) * qd + model.gravity(&q) + model.friction(&qd);
        assert_close("bias vs C q̇ + g + f", M::NAME, &bias, &want, 1e-11);
        assert_close(
            "bias vs inverse dynamics at q̈ = 0",
            M::NAME,
            &bias,
            &model.inverse_dynamics(&q, &qd, &zero),
            1e-11,
        );
        // One pass for both: M bit for bit (the same expressions), the bias as above.
        let (m, bias2) = model.mass_and_bias(&q, &qd);
        assert_eq!(m, model.mass_matrix(&q), "{}: M of mass_and_bias", M::NAME);
        assert_close("bias of mass_and_bias", M::NAME, &bias2, &bias, 1e-13);
        if (bias - model.gravity(&q)).norm() > 1e-6 {
            moving += 1;
        }
        let massless = zero_rows(model.mass_matrix(&q).transpose().as_slice(), N);
        let back = match forward_dynamics(&model, &q, &qd, &id) {
            // A description dropped in with a coordinate that moves no mass: M(q) is
            // singular, and forward dynamics says so at a zero pivot of that coordinate.
            Err(DynamicsError::NotPositiveDefinite { index, pivot })
                if pivot == 0.0 && massless.contains(&index) =>
            {
                continue
            }
            r => r.expect("M(q) positive definite"),
        };
        assert!(massless.is_empty(), "{}: M singular, fd {back}", M::NAME);
        let scale = 1.0 + qdd.norm();
        assert!(
            (back - qdd).norm() <= 1e-8 * scale,
            "{}: forward dynamics gave {back}, expected {qdd}",
            M::NAME
        );
    }
    moving
}

#[test]
fn every_bundled_model_agrees_with_its_fused_form_and_forward_dynamics_inverts_it() {
    for module in eldyn_robots::MODULE_NAMES {
        let moving = eldyn_robots::with_model!(*module, check()).expect("bundled");
        // The one-coordinate pendulum has constant inertia and no velocity product.
        if *module != "pendulum" {
            assert!(
                moving > 90,
                "{module}: only {moving} states with velocity products"
            );
        }
    }
}

#[test]
fn tree_fixtures_agree_with_their_fused_form_friction_and_prismatic_joints_included() {
    assert!(check(xarm7_friction::Xarm7Friction) > 90);
    assert!(check(branched_slider::BranchedSlider) > 90);
    assert!(check(slider1::Slider1) > 90);
    assert!(check(scara::Scara) > 90);
}
