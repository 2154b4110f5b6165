//! Part IV of the textbook: adaptive control on a [`LinearModel`].
//!
//! - [`AdaptiveGravity`]: PD control with adaptive desired gravity compensation (Ch. 15,
//!   Kelly 1993), (15.10)–(15.11);
//! - [`AdaptiveSlotineLi`]: PD control with adaptive compensation (Ch. 16, Slotine–Li 1987),
//!   (16.7)–(16.9).
//!
//! Both read the generated regressor and nominal part of the model for the unknown set of
//! its description; the estimate θ̂ is the controller state, integrated with the plant by
//! [`simulate_closed_loop`](crate::simulate::simulate_closed_loop) in continuous mode.
//! In sampled mode ([`Controller::step`]) θ̂ advances by the explicit rule
//! θ̂_k = θ̂_{k−1} + (t_k − t_{k−1}) θ̂̇(measured at t_k), the backward rectangle rule of
//! [`Pid`](super::Pid)'s integral, and the torque is computed from θ̂_k.

use nalgebra::{SMatrix, SVector};

use super::{
    check_gain, check_inputs, Clock, ControlError, ControlOutput, Controller, Measured, Reference,
};
use crate::error::all_finite;
use crate::linear::LinearModel;

/// Symmetric positive definite check by Cholesky; `what` names the gain in the error.
pub(super) fn check_spd<const R: usize>(
    g: &SMatrix<f64, R, R>,
    what: &'static str,
) -> Result<(), ControlError> {
    check_gain(g, what)?;
    for i in 0..R {
        for j in 0..R {
            if g[(i, j)] != g[(j, i)] {
                return Err(ControlError::InvalidGain { what });
            }
        }
    }
    crate::cholesky::Cholesky::new(g).map_err(|_| ControlError::InvalidGain { what })?;
    Ok(())
}

/// PD control with adaptive desired gravity compensation (15.10)–(15.11):
///
///   τ = K_p q̃ − K_v q̇ + Φ_g(q_d) θ̂ + g₀(q_d),
///   θ̂̇ = Γ Φ_g(q_d)ᵀ [ε₀ q̃ / (1 + ‖q̃‖) − q̇]            (15.16)
///
/// for a constant q_d (regulation), q̇ measured. K_p, K_v and Γ are symmetric positive
/// definite (not necessarily diagonal), ε₀ > 0; the conditions C.1–C.4 on them are
/// [`tuning::adaptive_gravity`](super::tuning::adaptive_gravity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveGravity<M, const N: usize, const P: usize> {
    model: M,
    kp: SMatrix<f64, N, N>,
    kv: SMatrix<f64, N, N>,
    gamma: SMatrix<f64, P, P>,
    eps0: f64,
    theta: SVector<f64, P>,
    theta0: SVector<f64, P>,
    clock: Clock,
}

impl<M: LinearModel<N, P>, const N: usize, const P: usize> AdaptiveGravity<M, N, P> {
    /// The law with θ̂(0) = `theta0`. Fails with [`ControlError::InvalidGain`] unless K_p,
    /// K_v and Γ are symmetric positive definite and ε₀ is finite and positive.
    pub fn new(
        model: M,
        kp: SMatrix<f64, N, N>,
        kv: SMatrix<f64, N, N>,
        gamma: SMatrix<f64, P, P>,
        eps0: f64,
        theta0: SVector<f64, P>,
    ) -> Result<Self, ControlError> {
        check_spd(&kp, "kp")?;
        check_spd(&kv, "kv")?;
        check_spd(&gamma, "gamma")?;
        if !(eps0.is_finite() && eps0 > 0.0) {
            return Err(ControlError::InvalidGain { what: "eps0" });
        }
        if !all_finite(&theta0) {
            return Err(ControlError::NonFiniteInput { what: "state" });
        }
        Ok(AdaptiveGravity {
            model,
            kp,
            kv,
            gamma,
            eps0,
            theta: theta0,
            theta0,
            clock: Clock::default(),
        })
    }

    /// The current estimate θ̂.
    pub fn theta(&self) -> &SVector<f64, P> {
        &self.theta
    }
}

impl<M: LinearModel<N, P>, const N: usize, const P: usize> Controller<N>
    for AdaptiveGravity<M, N, P>
{
    type State = SVector<f64, P>;

    integrated_state!(theta, theta0, check_inputs);

    fn output(
        &self,
        theta: &Self::State,
        t: f64,
        m: &Measured<N>,
        r: &Reference<N>,
    ) -> Result<ControlOutput<N>, ControlError> {
        check_inputs(t, m, r)?;
        let qd = m.velocity()?;
        let e = r.q - m.q;
        let feedback = self.kp * e - self.kv * qd;
        let feedforward =
            self.model.gravity_regressor(&r.q) * theta + self.model.gravity_nominal(&r.q);
        ControlOutput::from_terms(feedback, feedforward, SVector::zeros())
    }

    fn state_derivative(
        &self,
        _theta: &Self::State,
        t: f64,
        m: &Measured<N>,
        r: &Reference<N>,
    ) -> Result<Self::State, ControlError> {
        check_inputs(t, m, r)?;
        let qd = m.velocity()?;
        let e = r.q - m.q;
        let s = e * (self.eps0 / (1.0 + e.norm())) - qd;
        let d = self.gamma * (self.model.gravity_regressor(&r.q).transpose() * s);
        if all_finite(&d) {
            Ok(d)
        } else {
            Err(ControlError::NonFiniteOutput { what: "theta_dot" })
        }
    }
}

/// PD control with adaptive compensation, Slotine–Li (16.7)–(16.9):
///
///   Λ = K_v⁻¹ K_p,  u = q̈_d + Λ q̃̇,  v = q̇_d + Λ q̃,  w = q̇,  s = q̃̇ + Λ q̃,
///   τ = K_p q̃ + K_v q̃̇ + Φ(q, u, v, w) θ̂ + κ(q, u, v, w),
///   θ̂̇ = Γ Φ(q, u, v, w)ᵀ s.
///
/// q̇ is measured; K_p, K_v, Γ symmetric positive definite and no other condition (§16.4).
/// The analysis needs C to be the Christoffel matrix, which every generated model's is.
/// The Lyapunov function (16.14) is [`AdaptiveSlotineLi::lyapunov`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveSlotineLi<M, const N: usize, const P: usize> {
    model: M,
    kp: SMatrix<f64, N, N>,
    kv: SMatrix<f64, N, N>,
    lambda: SMatrix<f64, N, N>,
    gamma: SMatrix<f64, P, P>,
    gamma_inv: SMatrix<f64, P, P>,
    theta: SVector<f64, P>,
    theta0: SVector<f64, P>,
    clock: Clock,
}

/// The reference signals of (16.2) and the sliding variable.
struct Signals<const N: usize> {
    e: SVector<f64, N>,
    ed: SVector<f64, N>,
    u: SVector<f64, N>,
    v: SVector<f64, N>,
    w: SVector<f64, N>,
    s: SVector<f64, N>,
}

impl<M: LinearModel<N, P>, const N: usize, const P: usize> AdaptiveSlotineLi<M, N, P> {
    /// The law with θ̂(0) = `theta0`. Fails with [`ControlError::InvalidGain`] unless K_p,
    /// K_v and Γ are symmetric positive definite.
    pub fn new(
        model: M,
        kp: SMatrix<f64, N, N>,
        kv: SMatrix<f64, N, N>,
        gamma: SMatrix<f64, P, P>,
        theta0: SVector<f64, P>,
    ) -> Result<Self, ControlError> {
        check_spd(&kp, "kp")?;
        check_spd(&kv, "kv")?;
        check_spd(&gamma, "gamma")?;
        if !all_finite(&theta0) {
            return Err(ControlError::NonFiniteInput { what: "state" });
        }
        let kv_inv = kv
            .try_inverse()
            .ok_or(ControlError::InvalidGain { what: "kv" })?;
        let gamma_inv = gamma
            .try_inverse()
            .ok_or(ControlError::InvalidGain { what: "gamma" })?;
        Ok(AdaptiveSlotineLi {
            model,
            kp,
            kv,
            lambda: kv_inv * kp,
            gamma,
            gamma_inv,
            theta: theta0,
            theta0,
            clock: Clock::default(),
        })
    }

    /// Λ = K_v⁻¹K_p.
    pub fn lambda(&self) -> &SMatrix<f64, N, N> {
        &self.lambda
    }

    /// The current estimate θ̂.
    pub fn theta(&self) -> &SVector<f64, P> {
        &self.theta
    }

    fn signals(&self, m: &Measured<N>, r: &Reference<N>) -> Result<Signals<N>, ControlError> {
        let qd = m.velocity()?;
        let e = r.q - m.q;
        let ed = r.qd - qd;
        let s = ed + self.lambda * e;
        Ok(Signals {
            e,
            ed,
            u: r.qdd + self.lambda * ed,
            v: r.qd + self.lambda * e,
            w: qd,
            s,
        })
    }

    /// V of (16.14), ½sᵀM(q)s + q̃ᵀK_p q̃ + ½θ̃ᵀΓ⁻¹θ̃ with θ̃ = θ̂ − θ and M at the true θ,
    /// the quantity the analysis shows non-increasing.
    pub fn lyapunov(
        &self,
        theta_hat: &SVector<f64, P>,
        theta: &SVector<f64, P>,
        m: &Measured<N>,
        r: &Reference<N>,
    ) -> Result<f64, ControlError> {
        let sg = self.signals(m, r)?;
        let mass = self.model.mass_matrix_theta(&m.q, theta);
        let tt = theta_hat - theta;
        Ok(0.5 * sg.s.dot(&(mass * sg.s))
            + sg.e.dot(&(self.kp * sg.e))
            + 0.5 * tt.dot(&(self.gamma_inv * tt)))
    }
}

impl<M: LinearModel<N, P>, const N: usize, const P: usize> Controller<N>
    for AdaptiveSlotineLi<M, N, P>
{
    type State = SVector<f64, P>;

    integrated_state!(theta, theta0, check_inputs);

    fn output(
        &self,
        theta: &Self::State,
        t: f64,
        m: &Measured<N>,
        r: &Reference<N>,
    ) -> Result<ControlOutput<N>, ControlError> {
        check_inputs(t, m, r)?;
        let sg = self.signals(m, r)?;
        let feedback = self.kp * sg.e + self.kv * sg.ed;
        let phi = self.model.phi(&m.q, &sg.u, &sg.v, &sg.w);
        let compensation = phi * theta + self.model.kappa(&m.q, &sg.u, &sg.v, &sg.w);
        ControlOutput::from_terms(feedback, SVector::zeros(), compensation)
    }

    fn state_derivative(
        &self,
        _theta: &Self::State,
        t: f64,
        m: &Measured<N>,
        r: &Reference<N>,
    ) -> Result<Self::State, ControlError> {
        check_inputs(t, m, r)?;
        let sg = self.signals(m, r)?;
        let phi = self.model.phi(&m.q, &sg.u, &sg.v, &sg.w);
        let d = self.gamma * (phi.transpose() * sg.s);
        if all_finite(&d) {
            Ok(d)
        } else {
            Err(ControlError::NonFiniteOutput { what: "theta_dot" })
        }
    }
}
