//! Forward dynamics q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q) − f(q̇)).

use nalgebra::SVector;

use crate::error::{all_finite, check_input, DynamicsError};
use crate::model::Model;

/// Joint accelerations of `model` at state (`q`, `qd`) under torque `tau`.
///
/// M(q) and the bias C(q, q̇) q̇ + g(q) + f(q̇) are one call of [`Model::mass_and_bias`], and
/// [`Model::solve_mass`] solves M(q) q̈ = τ − bias: by LDLᵀ ([`crate::Ldlt`]), or by LU
/// ([`crate::Lu`]) for models whose M is not symmetric ([`Model::SYMMETRIC_MASS`]).
///
/// Errors: [`DynamicsError::NonFiniteInput`] naming `"q"`, `"qd"` or `"tau"`;
/// [`DynamicsError::NotPositiveDefinite`] when M(q) is not positive definite;
/// [`DynamicsError::Singular`] when a non-symmetric M(q) is singular;
/// [`DynamicsError::NonFiniteOutput`] naming `"bias"` or `"qdd"` when the model overflows.
pub fn forward_dynamics<M: Model<N>, const N: usize>(
    model: &M,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    tau: &SVector<f64, N>,
) -> Result<SVector<f64, N>, DynamicsError> {
    check_input(q, "q")?;
    check_input(qd, "qd")?;
    check_input(tau, "tau")?;
    let (m, bias) = model.mass_and_bias(q, qd);
    if !all_finite(&bias) {
        return Err(DynamicsError::NonFiniteOutput { what: "bias" });
    }
    let qdd = model.solve_mass(&m, &(tau - bias))?;
    if all_finite(&qdd) {
        Ok(qdd)
    } else {
        Err(DynamicsError::NonFiniteOutput { what: "qdd" })
    }
}
