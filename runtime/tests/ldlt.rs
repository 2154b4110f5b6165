//! LDLᵀ factorisation against hand-computed factors, against the Cholesky factor
//! (L_chol = L √D), and on the error paths.

use eldyn_runtime::nalgebra::{Matrix2, Matrix3, SMatrix, SVector, Vector3};
use eldyn_runtime::{Cholesky, DynamicsError, Ldlt};

#[test]
fn factors_of_classic_3x3_are_exact() {
    // A = L Lᵀ with L = [[2,0,0],[6,1,0],[-8,5,3]], so A = L̃ D L̃ᵀ with D = (4, 1, 9) and
    // L̃ = [[1,0,0],[3,1,0],[-4,5,1]] (all exact in binary).
    let a = Matrix3::new(4.0, 12.0, -16.0, 12.0, 37.0, -43.0, -16.0, -43.0, 98.0);
    let f = Ldlt::new(&a).expect("SPD");
    assert_eq!(f.d(), Vector3::new(4.0, 1.0, 9.0));
    assert_eq!(
        f.l(),
        Matrix3::new(1.0, 0.0, 0.0, 3.0, 1.0, 0.0, -4.0, 5.0, 1.0)
    );
    let x = Vector3::new(1.0, -2.0, 0.5);
    let y = f.solve(&(a * x));
    assert!((y - x).norm() < 1e-12, "{y}");
}

#[test]
fn agrees_with_cholesky_on_random_spd_matrices() {
    let mut state = 3u64;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    for _ in 0..200 {
        let b = SMatrix::<f64, 7, 7>::from_fn(|_, _| next());
        let a = b * b.transpose() + SMatrix::<f64, 7, 7>::identity() * 0.1;
        let rhs = SVector::<f64, 7>::from_fn(|_, _| next());
        let f = Ldlt::new(&a).unwrap();
        let c = Cholesky::new(&a).unwrap();
        let l = f.l() * SMatrix::<f64, 7, 7>::from_diagonal(&f.d().map(f64::sqrt));
        assert!(
            (l - c.l()).norm() <= 1e-12 * c.l().norm(),
            "{l} vs {}",
            c.l()
        );
        let (x, xc) = (f.solve(&rhs), c.solve(&rhs));
        assert!((x - xc).norm() <= 1e-10 * (1.0 + xc.norm()), "{x} vs {xc}");
        assert!((a * x - rhs).norm() <= 1e-10 * (1.0 + rhs.norm()));
    }
}

#[test]
fn upper_triangle_is_ignored() {
    let f = Ldlt::new(&Matrix2::new(4.0, 999.0, 2.0, 5.0)).unwrap();
    assert_eq!(f.d(), SVector::<f64, 2>::new(4.0, 4.0));
    assert_eq!(f.l(), Matrix2::new(1.0, 0.0, 0.5, 1.0));
}

#[test]
fn failing_pivots_are_reported_like_cholesky_squared() {
    // [[1,2],[2,1]]: second pivot 1 − 4 = −3, as for Cholesky.
    let err = Ldlt::new(&Matrix2::new(1.0, 2.0, 2.0, 1.0)).unwrap_err();
    assert_eq!(
        err,
        DynamicsError::NotPositiveDefinite {
            index: 1,
            pivot: -3.0
        }
    );
    let err = Ldlt::new(&Matrix2::<f64>::zeros()).unwrap_err();
    assert!(matches!(err, DynamicsError::NotPositiveDefinite { index: 0, pivot } if pivot == 0.0));
    let err = Ldlt::new(&Matrix2::new(1.0, 1.0, 1.0, 1.0)).unwrap_err();
    assert!(matches!(err, DynamicsError::NotPositiveDefinite { index: 1, pivot } if pivot == 0.0));
}

#[test]
fn non_finite_entries_are_errors_not_panics() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for (i, j) in [(0, 0), (1, 0), (1, 1), (2, 1), (2, 2)] {
            let mut a = Matrix3::new(4.0, 12.0, -16.0, 12.0, 37.0, -43.0, -16.0, -43.0, 98.0);
            a[(i, j)] = bad;
            match Ldlt::new(&a) {
                Err(DynamicsError::NotPositiveDefinite { index, .. }) => {
                    assert_eq!(index, i, "{bad} at ({i}, {j})")
                }
                other => panic!("{bad} at ({i}, {j}): {other:?}"),
            }
        }
    }
    // A finite factorisation with a non-finite right-hand side gives non-finite x.
    let f = Ldlt::new(&Matrix2::new(2.0, 0.0, 0.0, 3.0)).unwrap();
    assert!(f.solve(&SVector::<f64, 2>::new(f64::NAN, 1.0))[0].is_nan());
}
