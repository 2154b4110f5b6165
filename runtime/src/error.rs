//! The error type of the dynamics layer.

use core::fmt;

/// Why a dynamics computation could not produce a finite answer.
///
/// Every fallible function of this crate returns one of these instead of panicking or
/// handing back NaN.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DynamicsError {
    /// An input held a NaN or an infinity; `what` names the argument (`"q"`, `"qd"`, `"tau"`, …).
    NonFiniteInput {
        /// The offending argument.
        what: &'static str,
    },
    /// A computed quantity came out NaN or infinite although the inputs were finite;
    /// `what` names the quantity (`"bias"`, `"qdd"`, …).
    NonFiniteOutput {
        /// The offending quantity.
        what: &'static str,
    },
    /// A Cholesky pivot was not a finite positive number, so the matrix is not
    /// (numerically) symmetric positive definite.
    NotPositiveDefinite {
        /// Row/column of the failing pivot.
        index: usize,
        /// The pivot value `a_ii − Σ_k l_ik²` (≤ 0 or not finite).
        pivot: f64,
    },
    /// An LU pivot was zero (relative to the matrix's scale) or not finite: the matrix is
    /// singular. Reported for mass matrices that are not symmetric.
    Singular {
        /// Column of the failing pivot.
        index: usize,
        /// The largest remaining entry of that column.
        pivot: f64,
    },
    /// A slice passed to the type-erased handle had the wrong length.
    DimensionMismatch {
        /// The offending argument.
        what: &'static str,
        /// The length the model needs.
        expected: usize,
        /// The length that was passed.
        got: usize,
    },
    /// An index argument was outside `0..len`.
    IndexOutOfRange {
        /// The offending argument.
        what: &'static str,
        /// The index that was passed.
        index: usize,
        /// The number of valid indices.
        len: usize,
    },
}

impl fmt::Display for DynamicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            DynamicsError::NonFiniteInput { what } => {
                write!(f, "input `{what}` contains a NaN or infinite value")
            }
            DynamicsError::NonFiniteOutput { what } => {
                write!(f, "computed `{what}` is NaN or infinite")
            }
            DynamicsError::Singular { index, pivot } => write!(
                f,
                "the mass matrix is singular (LU pivot {index} is {pivot:e})"
            ),
            DynamicsError::NotPositiveDefinite { index, pivot } => write!(
                f,
                "matrix is not positive definite: pivot {index} is {pivot}"
            ),
            DynamicsError::DimensionMismatch {
                what,
                expected,
                got,
            } => write!(f, "`{what}` has length {got}, expected {expected}"),
            DynamicsError::IndexOutOfRange { what, index, len } => {
                write!(f, "`{what}` = {index} is out of range 0..{len}")
            }
        }
    }
}

/// `true` when every entry of the matrix or vector is finite.
pub(crate) fn all_finite<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> bool {
    m.iter().all(|x| x.is_finite())
}

/// `Ok(())` when `m` is finite, otherwise [`DynamicsError::NonFiniteInput`] naming `what`.
pub(crate) fn check_input<const R: usize, const C: usize>(
    m: &nalgebra::SMatrix<f64, R, C>,
    what: &'static str,
) -> Result<(), DynamicsError> {
    if all_finite(m) {
        Ok(())
    } else {
        Err(DynamicsError::NonFiniteInput { what })
    }
}
