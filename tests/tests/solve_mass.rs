//! The generated straight-line solve of M x = b against the runtime's factorisations: the
//! same solutions bit for bit and the same failing pivot, for every bundled model and every
//! fixture, and no fill-in where the tree branches.

use eldyn_runtime::nalgebra::{SMatrix, SVector};
use eldyn_runtime::{DynamicsError, Ldlt, Lu, Model};
use eldyn_tests::generated::{
    branched_slider, chain4, exotic, explicit_arm, hostile_names, scara, skew_tree, slider1,
    xarm7_friction,
};
use eldyn_tests::{zero_rows, Rng};

/// What the runtime gives for `m x = b`: for a symmetric M, its LDLᵀ of M with rows and
/// columns reversed (the generated solve's pivot order, last coordinate first), the failing
/// pivot's index mapped back to its coordinate; LU otherwise.
fn reference<M: Model<N>, const N: usize>(
    m: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
) -> Result<SVector<f64, N>, DynamicsError> {
    if !M::SYMMETRIC_MASS {
        return Ok(Lu::new(m)?.solve(b));
    }
    let r = |i: usize| N - 1 - i;
    let mr = SMatrix::<f64, N, N>::from_fn(|i, j| m[(r(i), r(j))]);
    let br = SVector::<f64, N>::from_fn(|i, _| b[r(i)]);
    match Ldlt::new(&mr) {
        Ok(f) => {
            let x = f.solve(&br);
            Ok(SVector::from_fn(|i, _| x[r(i)]))
        }
        Err(DynamicsError::NotPositiveDefinite { index, pivot }) => {
            Err(DynamicsError::NotPositiveDefinite {
                index: r(index),
                pivot,
            })
        }
        Err(e) => Err(e),
    }
}

fn same<const N: usize>(
    got: Result<SVector<f64, N>, DynamicsError>,
    want: Result<SVector<f64, N>, DynamicsError>,
    what: &str,
) {
    match (got, want) {
        (Ok(x), Ok(y)) => {
            for i in 0..N {
                assert!(x[i] == y[i], "{what}: x[{i}] = {:e}, LDLᵀ {:e}", x[i], y[i]);
            }
        }
        // The failing index and pivot (Debug prints a float exactly, and NaN as NaN).
        (Err(e), Err(f)) => assert_eq!(format!("{e:?}"), format!("{f:?}"), "{what}"),
        (got, want) => assert_eq!(got, want, "{what}"),
    }
}

/// 100 random states, each also with M perturbed: a negative and a NaN diagonal entry, and
/// inflated couplings.
fn check<M: Model<N>, const N: usize>(model: M) {
    let mut rng = Rng::new(2718);
    for round in 0..100 {
        let q = SVector::<f64, N>::from_fn(|_, _| rng.uniform(-3.0, 3.0));
        let b = SVector::<f64, N>::from_fn(|_, _| rng.uniform(-50.0, 50.0));
        let m = model.mass_matrix(&q);
        let what = format!("{} at round {round}", M::NAME);
        let x = model.solve_mass(&m, &b);
        // Only a coordinate that moves no mass (an exactly zero row) makes M(q) singular.
        let massless = zero_rows(m.transpose().as_slice(), N);
        assert_eq!(x.is_ok(), massless.is_empty(), "{what}: {x:?}");
        same(x, reference::<M, N>(&m, &b), &what);
        // A pivot driven negative, an entry not finite, and couplings inflated until M is
        // indefinite (kept to M's sparsity pattern, which the generated solve relies on).
        let k = ((rng.uniform(0.0, 1.0) * N as f64) as usize).min(N - 1);
        let refused = |bad: &SMatrix<f64, N, N>, how: &str| {
            let got = model.solve_mass(bad, &b);
            let err = got.is_err();
            same(got, reference::<M, N>(bad, &b), &format!("{what}, {how}"));
            err
        };
        let mut bad = m;
        bad[(k, k)] = -0.5 * bad[(k, k)].abs() - 1e-3;
        // Its pivot is at most m_kk < 0 (LU of an explicit form need not refuse it).
        let negative = refused(&bad, &format!("m[{k}][{k}] < 0"));
        assert!(
            negative || !M::SYMMETRIC_MASS,
            "{what}: negative m[{k}][{k}] accepted"
        );
        bad[(k, k)] = f64::NAN;
        assert!(
            refused(&bad, &format!("m[{k}][{k}] NaN")),
            "{what}: NaN accepted"
        );
        let inflated =
            SMatrix::<f64, N, N>::from_fn(|i, j| if i == j { m[(i, j)] } else { 4.0 * m[(i, j)] });
        refused(&inflated, "couplings × 4");
    }
}

/// Operations of a dense n × n LDLᵀ solve as the generator counts them.
fn dense(n: usize) -> usize {
    (0..n).map(|j| (n - j) * (2 * j + 1)).sum::<usize>() + n * n + n * (n - 1)
}

fn ops(list: &[(&str, usize)]) -> Option<usize> {
    list.iter()
        .find(|(f, _)| *f == "solve_mass")
        .map(|(_, k)| *k)
}

#[test]
fn every_bundled_model_solves_as_the_runtime_ldlt_does() {
    for module in eldyn_robots::MODULE_NAMES {
        eldyn_robots::with_model!(*module, check()).expect("bundled");
    }
}

#[test]
fn fixtures_solve_as_the_runtime_does_branches_and_explicit_forms_included() {
    check(branched_slider::BranchedSlider);
    check(slider1::Slider1);
    check(scara::Scara);
    check(xarm7_friction::Xarm7Friction);
    check(skew_tree::SkewTree);
    check(chain4::Chain4);
    check(exotic::Exotic);
    check(hostile_names::R3DOFBot);
    // Not symmetric: the runtime's LU, through the provided method.
    check(explicit_arm::ExplicitArm);
}

#[test]
fn the_solve_skips_the_zeros_of_branched_trees() {
    assert_eq!(dense(7), 231);
    for (i, module) in eldyn_robots::MODULE_NAMES.iter().enumerate() {
        let n = eldyn_robots::with_model!(*module, dof()).expect("bundled");
        let k = ops(eldyn_robots::OPERATIONS[i]);
        match *module {
            // Explicit-form models keep the runtime's LU and list no generated solve.
            "citedi" => assert_eq!(k, None, "{module}"),
            // Every entry of the Panda's M depends on q.
            "panda" => assert_eq!(k, Some(dense(n)), "{module}"),
            // The gripper's two fingers do not couple, and without fill-in that saves.
            "gripper_arm" => assert!(k < Some(dense(n)), "{module}: {k:?} of {}", dense(n)),
            _ => assert!(k <= Some(dense(n)), "{module}: {k:?} of {}", dense(n)),
        }
    }
    let k = ops(branched_slider::OPERATIONS).expect("symmetric");
    assert!(k < dense(branched_slider::N), "branched_slider: {k}");
    assert_eq!(ops(explicit_arm::OPERATIONS), None);
}

fn dof<M: Model<N>, const N: usize>(_: M) -> usize {
    N
}
