//! The actuated/unactuated structure of an underactuated Euler–Lagrange system, after
//! Roy & Baldi, "Towards structure-independent stabilization for uncertain underactuated
//! Euler–Lagrange systems" (Automatica 113, 2020), §2.
//!
//! A model with `N` coordinates of which `A` are actuated (`Model::COORDINATES[i].actuated`)
//! and `U = N − A` are not is partitioned as in (3)–(4):
//!
//!   q = [q_a; q_u],   M = [M_aa  M_au; M_auᵀ  M_uu],
//!
//! with the actuated coordinates taken in model order, then the unactuated ones (the model
//! itself need not list them in that order). From the blocks follow the Schur complement of
//! (5b), M_s = M_aa − M_au M_uu⁻¹ M_auᵀ, and the input gain of the sliding variable (7),
//! b = (Υ_a − Υ_u M_uu⁻¹ M_auᵀ) M_s⁻¹.
//!
//! The paper takes M symmetric (Property 2), so the lower-left block is M_auᵀ: these
//! functions read M_au from the rows of the actuated and the columns of the unactuated
//! coordinates and never read the lower-left block.
//!
//! Every inverse is an LU solve with partial pivoting ([`Lu`]); a pivot below
//! [`SINGULAR_TOLERANCE`](crate::lu::SINGULAR_TOLERANCE) times the largest entry of the
//! block is reported as [`UnderactuatedError::Singular`] naming the block, never as NaN.
//! Fixed-size types only: nothing allocates.

use core::fmt;

use nalgebra::{SMatrix, SVector};

use crate::error::{all_finite, DynamicsError};
use crate::lu::Lu;
use crate::model::Model;

/// A block or matrix that has to be inverted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Block {
    /// M_uu, inverted in (5a) and in M_s.
    Muu,
    /// The Schur complement M_s of (5b).
    Schur,
    /// Υ_a − Υ_u M_uu⁻¹ M_auᵀ, the left factor of b in (7): b is singular exactly when it is.
    InputGain,
}

impl Block {
    /// The block's name as the paper writes it.
    pub fn name(self) -> &'static str {
        match self {
            Block::Muu => "M_uu",
            Block::Schur => "M_s = M_aa - M_au M_uu^-1 M_au^T",
            Block::InputGain => "Upsilon_a - Upsilon_u M_uu^-1 M_au^T (the factor of b in (7))",
        }
    }
}

/// Why the underactuated structure could not be built or evaluated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum UnderactuatedError {
    /// The const generic counts do not match the model: `A` must equal the number of
    /// actuated coordinates and `A + U` must equal `N`.
    CountMismatch {
        /// Actuated coordinates of the model.
        actuated: usize,
        /// Unactuated coordinates of the model.
        unactuated: usize,
        /// The `A` asked for.
        expected_actuated: usize,
        /// The `U` asked for.
        expected_unactuated: usize,
    },
    /// A block that must be inverted is singular: an LU pivot is zero or not finite, or
    /// its condition estimate exceeds [`MAX_CONDITION`].
    Singular {
        /// The block.
        block: Block,
        /// The pivot column that failed; the block's order when the condition test failed.
        index: usize,
        /// The failing pivot; the reciprocal condition estimate when the condition test
        /// failed.
        pivot: f64,
    },
    /// A NaN or infinity in an input (`what` names it).
    NonFinite {
        /// The offending input.
        what: &'static str,
    },
}

impl fmt::Display for UnderactuatedError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            UnderactuatedError::CountMismatch {
                actuated,
                unactuated,
                expected_actuated,
                expected_unactuated,
            } => write!(
                f,
                "the model has {actuated} actuated and {unactuated} unactuated coordinates, \
                 not {expected_actuated} and {expected_unactuated}"
            ),
            UnderactuatedError::Singular {
                block,
                index,
                pivot,
            } => write!(
                f,
                "{} is singular (pivot {pivot} in column {index})",
                block.name()
            ),
            UnderactuatedError::NonFinite { what } => write!(f, "`{what}` is NaN or infinite"),
        }
    }
}

impl From<UnderactuatedError> for DynamicsError {
    /// A singular block becomes [`DynamicsError::Singular`] (its block name is lost), a
    /// non-finite input [`DynamicsError::NonFiniteInput`], a count mismatch
    /// [`DynamicsError::DimensionMismatch`].
    fn from(e: UnderactuatedError) -> Self {
        match e {
            UnderactuatedError::Singular { index, pivot, .. } => {
                DynamicsError::Singular { index, pivot }
            }
            UnderactuatedError::NonFinite { what } => DynamicsError::NonFiniteInput { what },
            UnderactuatedError::CountMismatch {
                actuated,
                expected_actuated,
                ..
            } => DynamicsError::DimensionMismatch {
                what: "actuated coordinates",
                expected: actuated,
                got: expected_actuated,
            },
        }
    }
}

/// The index maps of partition (4): which model coordinates are q_a and which are q_u.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Partition<const N: usize, const A: usize, const U: usize> {
    actuated: [usize; A],
    unactuated: [usize; U],
}

/// The blocks of M in partition (4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Blocks<const A: usize, const U: usize> {
    /// M_aa (A × A).
    pub aa: SMatrix<f64, A, A>,
    /// M_au (A × U), rows of the actuated and columns of the unactuated coordinates.
    pub au: SMatrix<f64, A, U>,
    /// M_uu (U × U).
    pub uu: SMatrix<f64, U, U>,
}

impl<const N: usize, const A: usize, const U: usize> Partition<N, A, U> {
    /// The partition of a model's coordinates by their `actuated` flags.
    pub fn of<M: Model<N>>() -> Result<Self, UnderactuatedError> {
        let mut flags = [false; N];
        for (f, c) in flags.iter_mut().zip(M::COORDINATES.iter()) {
            *f = c.actuated;
        }
        Self::from_flags(&flags)
    }

    /// The partition for the given actuated flags (one per coordinate); fails unless
    /// exactly `A` are set and `A + U = N`.
    pub fn from_flags(flags: &[bool; N]) -> Result<Self, UnderactuatedError> {
        let na = flags.iter().filter(|f| **f).count();
        if na != A || A + U != N {
            return Err(UnderactuatedError::CountMismatch {
                actuated: na,
                unactuated: N - na,
                expected_actuated: A,
                expected_unactuated: U,
            });
        }
        let mut actuated = [0usize; A];
        let mut unactuated = [0usize; U];
        let (mut ia, mut iu) = (0, 0);
        for (i, f) in flags.iter().enumerate() {
            // The counts were checked above, so ia < A and iu < U here.
            if *f {
                if let Some(slot) = actuated.get_mut(ia) {
                    *slot = i;
                }
                ia += 1;
            } else {
                if let Some(slot) = unactuated.get_mut(iu) {
                    *slot = i;
                }
                iu += 1;
            }
        }
        Ok(Partition {
            actuated,
            unactuated,
        })
    }

    /// Model indices of q_a, in model order.
    pub fn actuated(&self) -> &[usize; A] {
        &self.actuated
    }

    /// Model indices of q_u, in model order.
    pub fn unactuated(&self) -> &[usize; U] {
        &self.unactuated
    }

    /// (v_a, v_u) of a model-ordered vector.
    pub fn split(&self, v: &SVector<f64, N>) -> (SVector<f64, A>, SVector<f64, U>) {
        (
            SVector::from_fn(|i, _| v[self.actuated[i]]),
            SVector::from_fn(|i, _| v[self.unactuated[i]]),
        )
    }

    /// The model-ordered vector with actuated entries `a` and unactuated entries `u`.
    pub fn join(&self, a: &SVector<f64, A>, u: &SVector<f64, U>) -> SVector<f64, N> {
        let mut v = SVector::<f64, N>::zeros();
        for (k, &i) in self.actuated.iter().enumerate() {
            v[i] = a[k];
        }
        for (k, &i) in self.unactuated.iter().enumerate() {
            v[i] = u[k];
        }
        v
    }

    /// The blocks (4) of `m`.
    pub fn blocks(&self, m: &SMatrix<f64, N, N>) -> Blocks<A, U> {
        let (a, u) = (&self.actuated, &self.unactuated);
        Blocks {
            aa: SMatrix::from_fn(|i, j| m[(a[i], a[j])]),
            au: SMatrix::from_fn(|i, j| m[(a[i], u[j])]),
            uu: SMatrix::from_fn(|i, j| m[(u[i], u[j])]),
        }
    }
}

/// X = S⁻¹ B column by column with the LU of `s`, or the failing pivot of `block`.
fn solve_columns<const R: usize, const C: usize>(
    s: &SMatrix<f64, R, R>,
    b: &SMatrix<f64, R, C>,
    block: Block,
) -> Result<SMatrix<f64, R, C>, UnderactuatedError> {
    let lu = Lu::new(s).map_err(|e| singular(e, block))?;
    let mut x = SMatrix::<f64, R, C>::zeros();
    for j in 0..C {
        let col: SVector<f64, R> = b.column(j).into_owned();
        x.set_column(j, &lu.solve(&col));
    }
    if all_finite(&x) {
        Ok(x)
    } else {
        Err(UnderactuatedError::Singular {
            block,
            index: 0,
            pivot: f64::NAN,
        })
    }
}

fn singular(e: DynamicsError, block: Block) -> UnderactuatedError {
    match e {
        DynamicsError::Singular { index, pivot } => UnderactuatedError::Singular {
            block,
            index,
            pivot,
        },
        _ => UnderactuatedError::NonFinite { what: block.name() },
    }
}

/// Largest condition number (max-norm estimate ‖S‖_max ‖S⁻¹‖_max · R) that [`inverse`]
/// accepts: beyond it the inverse amplifies rounding errors of the entries of S (about
/// 1e-16 relative) past 1e-6, and the block counts as singular.
pub const MAX_CONDITION: f64 = 1e10;

/// The inverse of a square matrix, or [`UnderactuatedError::Singular`] naming `block`
/// when an LU pivot vanishes or the condition estimate exceeds [`MAX_CONDITION`].
///
/// A matrix that is singular in exact arithmetic usually comes out with a pivot of the
/// order of its rounding error (1e-14 of its scale after the cancellations in M_s or
/// Υ_a − Υ_u M_uu⁻¹ M_auᵀ), just above the pivot tolerance of [`Lu`]; the condition
/// test catches it.
pub fn inverse<const R: usize>(
    s: &SMatrix<f64, R, R>,
    block: Block,
) -> Result<SMatrix<f64, R, R>, UnderactuatedError> {
    let inv = solve_columns(s, &SMatrix::<f64, R, R>::identity(), block)?;
    let max = |m: &SMatrix<f64, R, R>| m.iter().fold(0.0f64, |a, x| a.max(crate::math::abs(*x)));
    let condition = max(s) * max(&inv) * R as f64;
    if condition.is_finite() && condition <= MAX_CONDITION {
        Ok(inv)
    } else {
        Err(UnderactuatedError::Singular {
            block,
            index: R,
            pivot: 1.0 / condition,
        })
    }
}

impl<const A: usize, const U: usize> Blocks<A, U> {
    /// M_uu⁻¹ M_auᵀ (U × A), the coupling of (5a); [`Block::Muu`] when M_uu is singular.
    pub fn coupling(&self) -> Result<SMatrix<f64, U, A>, UnderactuatedError> {
        if !(all_finite(&self.aa) && all_finite(&self.au) && all_finite(&self.uu)) {
            return Err(UnderactuatedError::NonFinite { what: "M" });
        }
        Ok(inverse(&self.uu, Block::Muu)? * self.au.transpose())
    }

    /// The Schur complement M_s = M_aa − M_au M_uu⁻¹ M_auᵀ of (5b).
    pub fn schur(&self) -> Result<SMatrix<f64, A, A>, UnderactuatedError> {
        Ok(self.aa - self.au * self.coupling()?)
    }

    /// The input gain b = (Υ_a − Υ_u M_uu⁻¹ M_auᵀ) M_s⁻¹ of (7), and its inverse
    /// b⁻¹ = M_s (Υ_a − Υ_u M_uu⁻¹ M_auᵀ)⁻¹. Fails with the block that is singular:
    /// M_uu, M_s, or the factor Υ_a − Υ_u M_uu⁻¹ M_auᵀ ([`Block::InputGain`]).
    pub fn input_gain(
        &self,
        upsilon_a: &SMatrix<f64, A, A>,
        upsilon_u: &SMatrix<f64, A, U>,
    ) -> Result<InputGain<A>, UnderactuatedError> {
        if !(all_finite(upsilon_a) && all_finite(upsilon_u)) {
            return Err(UnderactuatedError::NonFinite { what: "Upsilon" });
        }
        let coupling = self.coupling()?;
        let ms = self.aa - self.au * coupling;
        let ms_inv = inverse(&ms, Block::Schur)?;
        let w = upsilon_a - upsilon_u * coupling;
        let w_inv = inverse(&w, Block::InputGain)?;
        Ok(InputGain {
            schur: ms,
            factor: w,
            b: w * ms_inv,
            b_inv: ms * w_inv,
        })
    }
}

/// The input gain of the sliding variable (7) at one configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputGain<const A: usize> {
    /// M_s of (5b).
    pub schur: SMatrix<f64, A, A>,
    /// Υ_a − Υ_u M_uu⁻¹ M_auᵀ.
    pub factor: SMatrix<f64, A, A>,
    /// b = (Υ_a − Υ_u M_uu⁻¹ M_auᵀ) M_s⁻¹.
    pub b: SMatrix<f64, A, A>,
    /// b⁻¹ = M_s (Υ_a − Υ_u M_uu⁻¹ M_auᵀ)⁻¹.
    pub b_inv: SMatrix<f64, A, A>,
}
