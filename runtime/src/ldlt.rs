//! Fixed-size LDLᵀ factorisation A = L D Lᵀ of a symmetric positive definite matrix, L unit
//! lower triangular and D diagonal: the square-root-free form of [`Cholesky`](crate::Cholesky)
//! that forward dynamics solves with, one division per pivot and no square roots on its
//! latency chain.

use nalgebra::{SMatrix, SVector};

use crate::error::DynamicsError;

/// The factors of A = L D Lᵀ: the strict lower triangle of `L` and the reciprocals of `D`.
///
/// Only the lower triangle (diagonal included) of the input matrix is read; the upper
/// triangle is assumed to mirror it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ldlt<const N: usize> {
    /// Strict lower triangle of the unit lower-triangular `L` (its diagonal and upper
    /// triangle are not used).
    l: SMatrix<f64, N, N>,
    /// 1 / d_j.
    inv_d: SVector<f64, N>,
}

impl<const N: usize> Ldlt<N> {
    /// Factorises `a`.
    ///
    /// Fails with [`DynamicsError::NotPositiveDefinite`] at the first pivot
    /// d_j = a_jj − Σ_k l_jk² d_k that is ≤ 0 or not finite, the index and value of that
    /// pivot (d_j is the square of the Cholesky pivot, so the same matrices fail at the
    /// same index). Non-finite entries of the lower triangle make a pivot non-finite.
    pub fn new(a: &SMatrix<f64, N, N>) -> Result<Self, DynamicsError> {
        let mut l = SMatrix::<f64, N, N>::zeros();
        let mut inv_d = SVector::<f64, N>::zeros();
        // w[(j, k)] = l_jk d_k for k < j, the products every later column reads.
        let mut w = SMatrix::<f64, N, N>::zeros();
        for j in 0..N {
            let mut d = a[(j, j)];
            for k in 0..j {
                d -= l[(j, k)] * w[(j, k)];
            }
            if !(d.is_finite() && d > 0.0) {
                return Err(DynamicsError::NotPositiveDefinite { index: j, pivot: d });
            }
            let inv = 1.0 / d;
            inv_d[j] = inv;
            for i in (j + 1)..N {
                let mut s = a[(i, j)];
                for k in 0..j {
                    s -= l[(i, k)] * w[(j, k)];
                }
                // s = l_ij d_j.
                w[(i, j)] = s;
                l[(i, j)] = s * inv;
            }
        }
        Ok(Ldlt { l, inv_d })
    }

    /// Solves A x = b: L y = b forward, z = D⁻¹ y, Lᵀ x = z backward.
    ///
    /// Never fails: every pivot is finite and positive. Non-finite `b` gives non-finite `x`.
    pub fn solve(&self, b: &SVector<f64, N>) -> SVector<f64, N> {
        let l = &self.l;
        let mut y = *b;
        for i in 0..N {
            let mut s = y[i];
            for k in 0..i {
                s -= l[(i, k)] * y[k];
            }
            y[i] = s;
        }
        for i in 0..N {
            y[i] *= self.inv_d[i];
        }
        for i in (0..N).rev() {
            let mut s = y[i];
            for k in (i + 1)..N {
                s -= l[(k, i)] * y[k];
            }
            y[i] = s;
        }
        y
    }

    /// The diagonal D.
    pub fn d(&self) -> SVector<f64, N> {
        self.inv_d.map(|x| 1.0 / x)
    }

    /// The unit lower-triangular factor L.
    pub fn l(&self) -> SMatrix<f64, N, N> {
        SMatrix::from_fn(|i, j| match i.cmp(&j) {
            core::cmp::Ordering::Greater => self.l[(i, j)],
            core::cmp::Ordering::Equal => 1.0,
            core::cmp::Ordering::Less => 0.0,
        })
    }
}
