//! Fixed-size LU factorisation with partial pivoting, for the mass matrices of
//! explicit-form models (actuator-scaled M̄ = K⁻¹M) that are not symmetric.

use nalgebra::{SMatrix, SVector};

use crate::error::DynamicsError;
use crate::math;

/// P A = L U with unit lower-triangular L and upper-triangular U stored in one matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lu<const N: usize> {
    lu: SMatrix<f64, N, N>,
    perm: [usize; N],
}

/// Pivots below this fraction of the largest entry of the matrix count as zero.
pub const SINGULAR_TOLERANCE: f64 = 1e-14;

impl<const N: usize> Lu<N> {
    /// Factorises `a`. Fails with [`DynamicsError::Singular`] at the first pivot column
    /// whose largest remaining entry is not finite or below [`SINGULAR_TOLERANCE`] times
    /// the largest entry of `a`.
    pub fn new(a: &SMatrix<f64, N, N>) -> Result<Self, DynamicsError> {
        let mut lu = *a;
        let mut perm = [0usize; N];
        for (i, p) in perm.iter_mut().enumerate() {
            *p = i;
        }
        let scale = a.iter().fold(0.0f64, |m, x| m.max(math::abs(*x)));
        for j in 0..N {
            let mut best = j;
            for i in j + 1..N {
                if math::abs(lu[(i, j)]) > math::abs(lu[(best, j)]) {
                    best = i;
                }
            }
            let pivot = lu[(best, j)];
            if !(pivot.is_finite() && math::abs(pivot) > SINGULAR_TOLERANCE * scale) {
                return Err(DynamicsError::Singular { index: j, pivot });
            }
            if best != j {
                lu.swap_rows(best, j);
                perm.swap(best, j);
            }
            for i in j + 1..N {
                let f = lu[(i, j)] / pivot;
                lu[(i, j)] = f;
                for k in j + 1..N {
                    lu[(i, k)] -= f * lu[(j, k)];
                }
            }
        }
        Ok(Lu { lu, perm })
    }

    /// Solves A x = b.
    pub fn solve(&self, b: &SVector<f64, N>) -> SVector<f64, N> {
        let mut y = SVector::<f64, N>::zeros();
        for i in 0..N {
            let mut s = b[self.perm[i]];
            for k in 0..i {
                s -= self.lu[(i, k)] * y[k];
            }
            y[i] = s;
        }
        for i in (0..N).rev() {
            let mut s = y[i];
            for k in i + 1..N {
                s -= self.lu[(i, k)] * y[k];
            }
            y[i] = s / self.lu[(i, i)];
        }
        y
    }
}
