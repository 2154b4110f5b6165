//! Independent f64 numeric reference dynamics for a [`RigidBodyTree`].
//!
//! Written from Featherstone, *Rigid Body Dynamics Algorithms* (2008):
//! the recursive Newton–Euler algorithm (RNEA, Table 5.1) for inverse
//! dynamics and the composite-rigid-body algorithm (CRBA, Table 6.2) for the
//! joint-space inertia matrix, over this module's own spatial-algebra types.
//! It shares nothing with the symbolic path except the parsed tree, so the two
//! can check each other.
//!
//! Conventions: `τ = M(q) q̈ + C(q, q̇) q̇ + g(q)`, gravity from
//! [`RigidBodyTree::gravity`] in the base frame.

mod algorithms;
mod coriolis;
pub mod spatial;

use crate::tree::RigidBodyTree;

pub use algorithms::{coriolis_vector, crba, gravity_vector, regressor, rnea};
pub use coriolis::{coriolis_matrix_fd, mass_matrix_partials_fd};

/// Errors of the reference algorithms (only argument shapes can be wrong).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ReferenceError {
    /// An argument has the wrong length.
    DimensionMismatch {
        /// Which argument (`"q"`, `"qd"`, `"qdd"`).
        argument: &'static str,
        /// Number of coordinates of the tree.
        expected: usize,
        /// Length given.
        got: usize,
    },
}

impl std::fmt::Display for ReferenceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReferenceError::DimensionMismatch {
                argument,
                expected,
                got,
            } => write!(f, "`{argument}` has length {got}, expected {expected}"),
        }
    }
}

impl std::error::Error for ReferenceError {}

pub(crate) fn check_len(
    tree: &RigidBodyTree,
    argument: &'static str,
    v: &[f64],
) -> Result<(), ReferenceError> {
    if v.len() == tree.dof() {
        Ok(())
    } else {
        Err(ReferenceError::DimensionMismatch {
            argument,
            expected: tree.dof(),
            got: v.len(),
        })
    }
}
