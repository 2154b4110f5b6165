//! A type-erased, object-safe view of a [`Model`] over slices, for tools that choose the
//! model at run time (a CLI registry of generated robots, for instance).

use nalgebra::{SMatrix, SVector};

use crate::dynamics;
use crate::error::DynamicsError;
use crate::model::{Coordinate, Model};

/// Object-safe dynamics of a model with a run-time number of coordinates `n = dof()`.
///
/// Vectors are slices of length `n`; matrices are row-major slices of length `n²`.
/// Every method checks the slice lengths and returns [`DynamicsError::DimensionMismatch`]
/// naming the offending argument. Only [`forward_dynamics`](DynModel::forward_dynamics)
/// checks finiteness; the other methods propagate NaN and infinities into `out`.
pub trait DynModel: Sync {
    /// The model's name.
    fn name(&self) -> &'static str;
    /// Number of generalized coordinates `n`.
    fn dof(&self) -> usize;
    /// Description of coordinate `i`, or `None` when `i ≥ n`.
    fn coordinate(&self, i: usize) -> Option<Coordinate>;
    /// Whether M(q) is symmetric ([`Model::SYMMETRIC_MASS`]).
    fn symmetric_mass(&self) -> bool;
    /// Writes M(q) (row-major, `n²` entries) into `out`.
    fn mass_matrix(&self, q: &[f64], out: &mut [f64]) -> Result<(), DynamicsError>;
    /// Writes C(q, q̇) (row-major) into `out`.
    fn coriolis(&self, q: &[f64], qd: &[f64], out: &mut [f64]) -> Result<(), DynamicsError>;
    /// Writes g(q) into `out`.
    fn gravity(&self, q: &[f64], out: &mut [f64]) -> Result<(), DynamicsError>;
    /// Writes τ = M q̈ + C q̇ + g + f into `out`.
    fn inverse_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        out: &mut [f64],
    ) -> Result<(), DynamicsError>;
    /// Writes the Christoffel matrix C_k(q) (row-major) into `out`;
    /// [`DynamicsError::IndexOutOfRange`] when `k ≥ n`.
    fn christoffel(&self, q: &[f64], k: usize, out: &mut [f64]) -> Result<(), DynamicsError>;
    /// Kinetic energy ½ q̇ᵀ M(q) q̇.
    fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> Result<f64, DynamicsError>;
    /// Potential energy U(q).
    fn potential_energy(&self, q: &[f64]) -> Result<f64, DynamicsError>;
    /// Writes q̈ of the forward dynamics into `out` (errors as in [`dynamics::forward_dynamics`]).
    fn forward_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        out: &mut [f64],
    ) -> Result<(), DynamicsError>;
}

/// Wraps a statically-sized model so that it implements [`DynModel`].
///
/// A tuple struct with a public field, so it can be built in a `static`:
/// `pub static HANDLE: Erased<Pelican, 2> = Erased(Pelican);`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Erased<M, const N: usize>(pub M);

fn vector<const N: usize>(what: &'static str, s: &[f64]) -> Result<SVector<f64, N>, DynamicsError> {
    if s.len() == N {
        Ok(SVector::from_column_slice(s))
    } else {
        Err(DynamicsError::DimensionMismatch {
            what,
            expected: N,
            got: s.len(),
        })
    }
}

fn write_vector<const N: usize>(v: &SVector<f64, N>, out: &mut [f64]) -> Result<(), DynamicsError> {
    if out.len() != N {
        return Err(DynamicsError::DimensionMismatch {
            what: "out",
            expected: N,
            got: out.len(),
        });
    }
    out.copy_from_slice(v.as_slice());
    Ok(())
}

fn check_matrix_out<const N: usize>(out: &[f64]) -> Result<(), DynamicsError> {
    if out.len() == N * N {
        Ok(())
    } else {
        Err(DynamicsError::DimensionMismatch {
            what: "out",
            expected: N * N,
            got: out.len(),
        })
    }
}

fn write_matrix<const N: usize>(m: &SMatrix<f64, N, N>, out: &mut [f64]) {
    // `out.len() == N * N` was checked by the caller; chunks are the rows.
    for (i, row) in out.chunks_exact_mut(N.max(1)).enumerate().take(N) {
        for (j, o) in row.iter_mut().enumerate() {
            *o = m[(i, j)];
        }
    }
}

impl<M: Model<N> + Sync, const N: usize> DynModel for Erased<M, N> {
    fn name(&self) -> &'static str {
        M::NAME
    }

    fn dof(&self) -> usize {
        N
    }

    fn coordinate(&self, i: usize) -> Option<Coordinate> {
        M::COORDINATES.get(i).copied()
    }

    fn symmetric_mass(&self) -> bool {
        M::SYMMETRIC_MASS
    }

    fn mass_matrix(&self, q: &[f64], out: &mut [f64]) -> Result<(), DynamicsError> {
        let q = vector::<N>("q", q)?;
        check_matrix_out::<N>(out)?;
        write_matrix(&self.0.mass_matrix(&q), out);
        Ok(())
    }

    fn coriolis(&self, q: &[f64], qd: &[f64], out: &mut [f64]) -> Result<(), DynamicsError> {
        let q = vector::<N>("q", q)?;
        let qd = vector::<N>("qd", qd)?;
        check_matrix_out::<N>(out)?;
        write_matrix(&self.0.coriolis(&q, &qd), out);
        Ok(())
    }

    fn gravity(&self, q: &[f64], out: &mut [f64]) -> Result<(), DynamicsError> {
        let q = vector::<N>("q", q)?;
        write_vector(&self.0.gravity(&q), out)
    }

    fn inverse_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        out: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let q = vector::<N>("q", q)?;
        let qd = vector::<N>("qd", qd)?;
        let qdd = vector::<N>("qdd", qdd)?;
        write_vector(&self.0.inverse_dynamics(&q, &qd, &qdd), out)
    }

    fn christoffel(&self, q: &[f64], k: usize, out: &mut [f64]) -> Result<(), DynamicsError> {
        let q = vector::<N>("q", q)?;
        if k >= N {
            return Err(DynamicsError::IndexOutOfRange {
                what: "k",
                index: k,
                len: N,
            });
        }
        check_matrix_out::<N>(out)?;
        let all = self.0.christoffel(&q);
        if let Some(ck) = all.get(k) {
            write_matrix(ck, out);
        }
        Ok(())
    }

    fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> Result<f64, DynamicsError> {
        let q = vector::<N>("q", q)?;
        let qd = vector::<N>("qd", qd)?;
        Ok(self.0.kinetic_energy(&q, &qd))
    }

    fn potential_energy(&self, q: &[f64]) -> Result<f64, DynamicsError> {
        let q = vector::<N>("q", q)?;
        Ok(self.0.potential_energy(&q))
    }

    fn forward_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        out: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let q = vector::<N>("q", q)?;
        let qd = vector::<N>("qd", qd)?;
        let tau = vector::<N>("tau", tau)?;
        if out.len() != N {
            return Err(DynamicsError::DimensionMismatch {
                what: "out",
                expected: N,
                got: out.len(),
            });
        }
        let qdd = dynamics::forward_dynamics(&self.0, &q, &qd, &tau)?;
        write_vector(&qdd, out)
    }
}

/// Object-safe view of a [`LinearModel`](crate::LinearModel), for tools that pick a model
/// by name at run time. Matrices are row-major `n × p` slices; lengths are checked and a
/// wrong one is a [`DynamicsError::DimensionMismatch`].
pub trait DynLinear: Sync {
    /// Number of coordinates `n`.
    fn dof(&self) -> usize;
    /// Number of base parameters `p`.
    fn parameter_count(&self) -> usize;
    /// Base parameter `i`, or `None` when `i ≥ p`.
    fn parameter(&self, i: usize) -> Option<crate::Parameter>;
    /// What the description treats as unknown.
    fn unknown(&self) -> &'static [&'static str];
    /// Writes Y(q, q̇, q̈) (row-major, `n·p` entries) into `out`.
    fn regressor(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        out: &mut [f64],
    ) -> Result<(), DynamicsError>;
    /// Writes κ_Y(q, q̇, q̈) (`n` entries) into `out`.
    fn regressor_nominal(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        out: &mut [f64],
    ) -> Result<(), DynamicsError>;
}

/// Wraps a statically-sized [`LinearModel`](crate::LinearModel) so that it implements
/// [`DynLinear`]; a tuple struct so it can be built in a constant.
#[derive(Clone, Copy, Debug, Default)]
pub struct ErasedLinear<M, const N: usize, const P: usize>(pub M);

impl<M: crate::LinearModel<N, P> + Sync, const N: usize, const P: usize> DynLinear
    for ErasedLinear<M, N, P>
{
    fn dof(&self) -> usize {
        N
    }

    fn parameter_count(&self) -> usize {
        P
    }

    fn parameter(&self, i: usize) -> Option<crate::Parameter> {
        M::PARAMETERS.get(i).copied()
    }

    fn unknown(&self) -> &'static [&'static str] {
        M::UNKNOWN
    }

    fn regressor(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        out: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let (q, qd, qdd) = (
            vector::<N>("q", q)?,
            vector::<N>("qd", qd)?,
            vector::<N>("qdd", qdd)?,
        );
        if out.len() != N * P {
            return Err(DynamicsError::DimensionMismatch {
                what: "out",
                expected: N * P,
                got: out.len(),
            });
        }
        let y = self.0.regressor(&q, &qd, &qdd);
        for (k, o) in out.iter_mut().enumerate() {
            *o = y[(k / P, k % P)];
        }
        Ok(())
    }

    fn regressor_nominal(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        out: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let (q, qd, qdd) = (
            vector::<N>("q", q)?,
            vector::<N>("qd", qd)?,
            vector::<N>("qdd", qdd)?,
        );
        write_vector(&self.0.regressor_nominal(&q, &qd, &qdd), out)
    }
}
