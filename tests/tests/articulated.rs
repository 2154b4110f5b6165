//! The generated articulated-body forward dynamics against forward dynamics through M(q)
//! and its LᵀDL solve, against the numeric reference (CRBA and RNEA, solved by nalgebra),
//! and against the interpreter of its own expression graph; its pivots against the LᵀDL
//! pivots of M(q).

use eldyn_codegen::reference::{crba, rnea};
use eldyn_codegen::tree::load_description;
use eldyn_runtime::nalgebra::{DVector, SMatrix, SVector};
use eldyn_runtime::{forward_dynamics, Ldlt, Model};
use eldyn_tests::articulated::{gripper_arm, panda, puma560, ur5, ForwardDynamics};
use eldyn_tests::generated::{
    branched_slider, hostile_names, scara, skew_tree, slider1, xarm7_friction,
};
use eldyn_tests::{workspace, Rng, Symbolic};

const STATES: usize = 200;

/// Where a model comes from: its description, shown as the build script shows it.
struct Source {
    display: &'static str,
    fixture: bool,
}

fn symbolic(src: &Source) -> Symbolic {
    let mut s = if src.fixture {
        Symbolic::load_fixture(src.display.trim_start_matches("tests/fixtures/generated/"))
    } else {
        Symbolic::load(src.display.trim_start_matches("robots/descriptions/"))
    };
    assert!(s.model.add_articulated(&mut s.dynamics), "{}", src.display);
    s
}

fn max_abs<const N: usize>(x: &SVector<f64, N>) -> f64 {
    x.iter().fold(0.0f64, |a, v| a.max(v.abs()))
}

fn check<M: Model<N>, const N: usize>(model: M, articulated: ForwardDynamics<M, N>, src: Source) {
    let sym = symbolic(&src);
    let art = sym.dynamics.articulated.clone().expect("articulated");
    let tree = load_description(workspace().join(src.display)).unwrap_or_else(|e| panic!("{e}"));
    let mut rng = Rng::new(1414);
    for round in 0..STATES {
        let what = format!("{} at round {round}", src.display);
        let (q, qd) = sym.random_state(&mut rng);
        let (q, qd) = (
            SVector::from_column_slice(&q),
            SVector::from_column_slice(&qd),
        );
        let tau = SVector::<f64, N>::from_fn(|_, _| rng.uniform(-20.0, 20.0));
        let got = articulated(&model, &q, &qd, &tau).unwrap_or_else(|e| panic!("{what}: {e:?}"));
        let want = forward_dynamics(&model, &q, &qd, &tau).unwrap();
        let scale = max_abs(&want).max(1.0);
        assert!(
            max_abs(&(got - want)) <= 1e-9 * scale,
            "{what}: articulated {got:?}, through M {want:?}"
        );

        // The equation of motion it solves: M q̈ + bias = τ.
        let (m, bias) = model.mass_and_bias(&q, &qd);
        let residual = m * got + bias - tau;
        let size = max_abs(&tau) + max_abs(&bias) + max_abs(&(m * got));
        assert!(
            max_abs(&residual) <= 1e-11 * size,
            "{what}: residual {residual:?}"
        );

        // The independent numeric reference: CRBA and RNEA, solved by LU.
        let (qs, qds) = (q.as_slice(), qd.as_slice());
        let m_ref = crba(&tree, qs).unwrap();
        let bias_ref = rnea(&tree, qs, qds, &vec![0.0; N]).unwrap();
        let friction = sym.friction(qds);
        let rhs = DVector::from_fn(N, |i, _| tau[i] - bias_ref[i] - friction[i]);
        let qdd_ref = m_ref.clone().lu().solve(&rhs).expect("M nonsingular");
        for i in 0..N {
            assert!(
                (got[i] - qdd_ref[i]).abs() <= 1e-8 * scale,
                "{what}: q̈[{i}] = {}, reference {}",
                got[i],
                qdd_ref[i]
            );
        }

        // The compiled function against the interpreter of its graph, and the pivots D_i
        // against the LᵀDL pivots of M, leaves first (the same Schur complements).
        if round % 10 == 0 {
            let u: Vec<f64> = (0..N).map(|i| tau[i] - friction[i]).collect();
            let zero = vec![0.0; N];
            let interp = sym.eval(&art.qdd, qs, qds, &zero, &u);
            for i in 0..N {
                assert!(
                    (got[i] - interp[i]).abs() <= 1e-12 * scale,
                    "{what}: q̈[{i}] = {}, interpreter {}",
                    got[i],
                    interp[i]
                );
            }
            let pivots = sym.eval(&art.pivots, qs, qds, &zero, &u);
            let r = |i: usize| N - 1 - i;
            let mr = SMatrix::<f64, N, N>::from_fn(|i, j| m[(r(i), r(j))]);
            let d = Ldlt::new(&mr).unwrap().d();
            for i in 0..N {
                let di = d[r(i)];
                assert!(
                    (pivots[i] - di).abs() <= 1e-10 * di.abs().max(m.abs().max()),
                    "{what}: pivot {i} = {}, LᵀDL {di}",
                    pivots[i]
                );
            }
        }

        // Inputs that are not finite: the errors of `forward_dynamics`.
        let k = round % N;
        for (which, bad) in [(0, f64::NAN), (1, f64::INFINITY), (2, f64::NEG_INFINITY)] {
            let mut x = [q, qd, tau];
            x[which][k] = bad;
            assert_eq!(
                articulated(&model, &x[0], &x[1], &x[2]),
                forward_dynamics(&model, &x[0], &x[1], &x[2]),
                "{what}: input {which}[{k}] = {bad}"
            );
        }
    }
}

#[test]
fn bundled_arms() {
    check(
        panda::Panda,
        panda::Panda::forward_dynamics_articulated,
        Source {
            display: "robots/descriptions/panda.urdf",
            fixture: false,
        },
    );
    check(
        ur5::Ur5,
        ur5::Ur5::forward_dynamics_articulated,
        Source {
            display: "robots/descriptions/ur5.urdf",
            fixture: false,
        },
    );
    check(
        puma560::Puma560,
        puma560::Puma560::forward_dynamics_articulated,
        Source {
            display: "robots/descriptions/puma560.dh.toml",
            fixture: false,
        },
    );
    check(
        gripper_arm::GripperArm,
        gripper_arm::GripperArm::forward_dynamics_articulated,
        Source {
            display: "robots/descriptions/gripper_arm.urdf",
            fixture: false,
        },
    );
}

#[test]
fn fixtures_with_branches_prismatic_joints_friction_skew_frames_and_hostile_names() {
    check(
        branched_slider::BranchedSlider,
        branched_slider::BranchedSlider::forward_dynamics_articulated,
        Source {
            display: "tests/fixtures/generated/branched_slider.urdf",
            fixture: true,
        },
    );
    check(
        slider1::Slider1,
        slider1::Slider1::forward_dynamics_articulated,
        Source {
            display: "tests/fixtures/generated/slider1.urdf",
            fixture: true,
        },
    );
    check(
        xarm7_friction::Xarm7Friction,
        xarm7_friction::Xarm7Friction::forward_dynamics_articulated,
        Source {
            display: "tests/fixtures/generated/xarm7_friction.urdf",
            fixture: true,
        },
    );
    check(
        scara::Scara,
        scara::Scara::forward_dynamics_articulated,
        Source {
            display: "tests/fixtures/generated/scara.dh.toml",
            fixture: true,
        },
    );
    check(
        skew_tree::SkewTree,
        skew_tree::SkewTree::forward_dynamics_articulated,
        Source {
            display: "tests/fixtures/generated/skew_tree.urdf",
            fixture: true,
        },
    );
    check(
        hostile_names::R3DOFBot,
        hostile_names::R3DOFBot::forward_dynamics_articulated,
        Source {
            display: "tests/fixtures/generated/hostile names.urdf",
            fixture: true,
        },
    );
}
