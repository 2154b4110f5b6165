//! Adaptive tracking from position measurements only, on a [`LinearModel`] written in the
//! actuator scale of Moreno-Valenzuela et al. (M̄(q)q̈ + C̄(q, q̇)q̇ + ḡ(q) + F̄_v q̇ = u, (3)):
//!
//! - [`AdaptiveOutputFeedback`]: the controller (28), the filter (29)–(30) and the update
//!   law (31) of Moreno-Valenzuela et al.;
//! - [`Zdqk`]: the controller of Zergeroglu, Dawson, de Queiroz and Krstić as
//!   Moreno-Valenzuela et al. write it, (58)–(61).
//!
//! Neither law reads the measured velocity: [`Measured::qd`] may be `None` or hold anything
//! (it is not even checked for finiteness). Both update laws contain ∫Ẏ_dᵀq̃ dt with
//! Y_d = Y(q_d, q̇_d, q̈_d); the integral is part of the controller state and Ẏ_d is
//! [`regressor_rate`] along the reference, which therefore has to provide its third
//! derivative ([`Jerk`]). The controllers hold their own copy of the reference for that; it
//! must be the trajectory the [`Reference`]s passed to them come from.
//!
//! The estimate is an output, not a state: θ̂(t) = θ̂₀ + Γ_a[Y_dᵀq̃ ∓ I(t)] with I the
//! integral of the law, so θ̂ is read with [`AdaptiveOutputFeedback::theta_hat`] and
//! [`Zdqk::theta_hat`].

use nalgebra::{SMatrix, SVector};

use super::adaptive::check_spd;
use super::{check_inputs, Clock, ControlError, ControlOutput, Controller, Measured, Reference};
use crate::error::all_finite;
use crate::integrate::OdeState;
use crate::linear::LinearModel;
use crate::math;
use crate::trajectory::Jerk;

/// Rejects non-finite time, position and reference. The measured velocity is deliberately
/// not looked at.
fn check_position<const N: usize>(
    t: f64,
    m: &Measured<N>,
    r: &Reference<N>,
) -> Result<(), ControlError> {
    check_inputs(t, &Measured::position_only(m.q), r)
}

fn tanh<const N: usize>(v: &SVector<f64, N>) -> SVector<f64, N> {
    v.map(math::tanh)
}

/// Step of the central differences of [`regressor_rate`] along q, in coordinate units.
pub const POSITION_STEP: f64 = 1e-2;

/// Ẏ = dY(q(t), q̇(t), q̈(t))/dt at (q, q̇, q̈) with q⃛ = `qddd`, the rate of the regressor
/// (friction columns included) along a motion.
///
/// Y(q, q̇, q̈) = Φ(q, q̈, q̇, q̇) + Φ_f(q̇) (see [`LinearModel`]) is linear in q̈ and
/// bilinear in the two velocity slots of C(q, w)v, and the friction regressor is viscous
/// (linear) plus Coulomb (sign, of derivative zero wherever q̇ᵢ ≠ 0). So three of the four
/// terms of Ẏ = ∂Y/∂q·q̇ + ∂Y/∂q̇·q̈ + ∂Y/∂q̈·q⃛ are exact combinations of generated
/// evaluations:
///
/// - ∂Y/∂q̈·q⃛ = Φ(q, q⃛, 0, 0) − Φ(q, 0, 0, 0);
/// - the C part of ∂Y/∂q̇·q̈ = Φ(q, 0, q̈, q̇) + Φ(q, 0, q̇, q̈) − 2Φ(q, 0, 0, 0);
/// - the friction part of ∂Y/∂q̇·q̈ = L(2q̈) − L(q̈) with L(x) = ½[Φ_f(x) − Φ_f(−x)]
///   (the viscous columns times q̈: the Coulomb sign cancels).
///
/// The position term ∂Y/∂q·q̇ is the sixth-order central difference of Φ(·, q̈, q̇, q̇)
/// along q̇ with the step [`POSITION_STEP`] (0.01 rad along the largest component of q̇):
/// truncation and rounding errors are both about 1e-13 relative for trigonometric entries
/// (the test against the closed form of the CITEDI arm measures them). q̇ = 0 gives it
/// exactly 0. Nothing is allocated; non-finite inputs give non-finite entries.
pub fn regressor_rate<M: LinearModel<N, P>, const N: usize, const P: usize>(
    model: &M,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    qdd: &SVector<f64, N>,
    qddd: &SVector<f64, N>,
) -> SMatrix<f64, N, P> {
    let z = SVector::<f64, N>::zeros();
    let base = model.phi(q, &z, &z, &z);
    let accel = model.phi(q, qddd, &z, &z) - base;
    let coriolis = model.phi(q, &z, qdd, qd) + model.phi(q, &z, qd, qdd) - base * 2.0;
    let odd =
        |x: &SVector<f64, N>| (model.friction_regressor(x) - model.friction_regressor(&(-x))) * 0.5;
    let friction = odd(&(qdd * 2.0)) - odd(qdd);
    let scale = qd.amax();
    let position = if scale > 0.0 {
        let h = POSITION_STEP / scale;
        let f = |k: f64| model.phi(&(q + qd * (k * h)), qdd, qd, qd);
        ((f(1.0) - f(-1.0)) * 45.0 - (f(2.0) - f(-2.0)) * 9.0 + (f(3.0) - f(-3.0)))
            * (1.0 / (60.0 * h))
    } else {
        SMatrix::zeros()
    };
    accel + coriolis + friction + position
}

/// Controller state of both laws: the filter state and the integral of the update law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilterState<const N: usize, const P: usize> {
    /// x of the filter (29) ([`AdaptiveOutputFeedback`]) or p of (59) ([`Zdqk`]).
    pub filter: SVector<f64, N>,
    /// The integral of the update law: ∫[Ẏ_dᵀq̃ − εY_dᵀtanh(σq̃)]dt of (31), or
    /// ∫[Y_dᵀ(α₁tanh(q̃) + α₂y) − Ẏ_dᵀq̃]dt of (61).
    pub integral: SVector<f64, P>,
}

impl<const N: usize, const P: usize> OdeState for FilterState<N, P> {
    fn add_scaled(&self, h: f64, d: &Self) -> Self {
        FilterState {
            filter: self.filter + d.filter * h,
            integral: self.integral + d.integral * h,
        }
    }
    fn is_finite(&self) -> bool {
        all_finite(&self.filter) && all_finite(&self.integral)
    }
}

impl<const N: usize, const P: usize> FilterState<N, P> {
    /// Both parts zero: the state consistent with q̃(0) = 0 for both laws.
    pub fn zeros() -> Self {
        FilterState {
            filter: SVector::zeros(),
            integral: SVector::zeros(),
        }
    }
}

/// The gains of [`AdaptiveOutputFeedback`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutputFeedbackGains<const N: usize, const P: usize> {
    /// K_p of (28), symmetric positive definite.
    pub kp: SMatrix<f64, N, N>,
    /// K_v of (28), symmetric positive definite.
    pub kv: SMatrix<f64, N, N>,
    /// σ > 0 of (28) and (31).
    pub sigma: f64,
    /// A of (29), symmetric positive definite.
    pub a: SMatrix<f64, N, N>,
    /// B of (30), symmetric positive definite.
    pub b: SMatrix<f64, N, N>,
    /// Γ_a of (31), symmetric positive definite.
    pub gamma: SMatrix<f64, P, P>,
    /// ε > 0 of (31).
    pub eps: f64,
}

/// Γ_a = diag{0.1, 0.02, 0.025, 0.002, 0.03, 0.04, 0.01, 0.01} (67), used by
/// Moreno-Valenzuela et al. for both laws on the CITEDI arm.
pub fn citedi_gamma() -> SMatrix<f64, 8, 8> {
    SMatrix::from_diagonal(&SVector::<f64, 8>::from([
        0.1, 0.02, 0.025, 0.002, 0.03, 0.04, 0.01, 0.01,
    ]))
}

/// ε₁ = 0.01 of Section 4.2, which sets A = B = (1/ε₁)I by (44).
pub const CITEDI_EPS1: f64 = 0.01;

/// ε₂ = 0.04 of Section 4.2.
pub const CITEDI_EPS2: f64 = 0.04;

/// ε = 0.5 of the update law (31) as Section 4.2 states it ("these choices give ε = 0.5").
/// (43), ε = ε₁ + ε₂, would give 0.05 with the printed ε₁ and ε₂; the text's value is used.
pub const CITEDI_EPS: f64 = 0.5;

impl OutputFeedbackGains<2, 8> {
    /// The gains of Section 4.2 on the CITEDI arm: K_p = K_α4 = diag{7, 10} (66),
    /// K_v = diag{0.4, 0.4}, σ = 1, A = B = (1/ε₁)I = 100 I (44) with ε₁ = 0.01, Γ_a of (67)
    /// and ε = 0.5 ([`CITEDI_EPS`]).
    pub fn citedi() -> Self {
        let d = |a: f64, b: f64| SMatrix::<f64, 2, 2>::new(a, 0.0, 0.0, b);
        OutputFeedbackGains {
            kp: d(7.0, 10.0),
            kv: d(0.4, 0.4),
            sigma: 1.0,
            a: d(1.0 / CITEDI_EPS1, 1.0 / CITEDI_EPS1),
            b: d(1.0 / CITEDI_EPS1, 1.0 / CITEDI_EPS1),
            gamma: citedi_gamma(),
            eps: CITEDI_EPS,
        }
    }
}

/// θ̂, or an error value when it is not finite.
fn finite_estimate<const P: usize>(th: SVector<f64, P>) -> Result<SVector<f64, P>, ControlError> {
    if all_finite(&th) {
        Ok(th)
    } else {
        Err(ControlError::NonFiniteOutput { what: "theta_hat" })
    }
}

fn positive(x: f64, what: &'static str) -> Result<(), ControlError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(ControlError::InvalidGain { what })
    }
}

/// The adaptive output-feedback tracking controller of Moreno-Valenzuela et al.:
///
///   u = Y(q_d, q̇_d, q̈_d)θ̂ + K_v tanh(ϑ̃) + K_p tanh(σq̃)                        (28)
///   ẋ = −A tanh(ϑ̃)                                                               (29)
///   ϑ̃ = x + Bq̃                                                                   (30)
///   θ̂ = θ̂₀ + Γ_a[Y_dᵀq̃ − I],  İ = Ẏ_dᵀq̃ − εY_dᵀtanh(σq̃)                        (31)
///
/// with q̃ = q_d − q. (31) is implemented as written, the integral I being controller
/// state; its derivative along the closed loop is θ̂̇ = Γ_aY_dᵀ(q̃̇ + ε tanh(σq̃)) of (33),
/// which needs q̃̇ and is therefore not what is computed. The constant θ̂₀ and the initial
/// integral make θ̂(0) = θ̂₀ for any q̃(0) (the paper's (31) has θ̂(0) = Γ_aY_d(0)ᵀq̃(0);
/// with q̃(0) = 0 and θ̂₀ = 0, as on the CITEDI runs, both agree). For a model whose
/// description leaves some parameters known, κ_Y(q_d, q̇_d, q̈_d) is added to u (the
/// CITEDI model has none).
///
/// Sampled mode ([`Controller::step`]): the state advances by the backward rectangle rule
/// (state += Δt · derivative measured at t_k), then u is computed from it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveOutputFeedback<M, J, const N: usize, const P: usize> {
    model: M,
    trajectory: J,
    g: OutputFeedbackGains<N, P>,
    theta0: SVector<f64, P>,
    state: FilterState<N, P>,
    state0: FilterState<N, P>,
    clock: Clock,
}

impl<M, J, const N: usize, const P: usize> AdaptiveOutputFeedback<M, J, N, P>
where
    M: LinearModel<N, P>,
    J: Jerk<N>,
{
    /// The law with θ̂(0) = `theta0` and zero filter state and integral (consistent with
    /// q̃(0) = 0; see [`start_at`](Self::start_at) otherwise). `trajectory` is the reference
    /// the law tracks (its q⃛_d is read for Ẏ_d). Fails with [`ControlError::InvalidGain`]
    /// unless K_p, K_v, A, B and Γ_a are symmetric positive definite and σ, ε positive.
    pub fn new(
        model: M,
        trajectory: J,
        gains: OutputFeedbackGains<N, P>,
        theta0: SVector<f64, P>,
    ) -> Result<Self, ControlError> {
        check_spd(&gains.kp, "kp")?;
        check_spd(&gains.kv, "kv")?;
        check_spd(&gains.a, "a")?;
        check_spd(&gains.b, "b")?;
        check_spd(&gains.gamma, "gamma")?;
        positive(gains.sigma, "sigma")?;
        positive(gains.eps, "eps")?;
        if !all_finite(&theta0) {
            return Err(ControlError::NonFiniteInput { what: "state" });
        }
        Ok(AdaptiveOutputFeedback {
            model,
            trajectory,
            g: gains,
            theta0,
            state: FilterState::zeros(),
            state0: FilterState::zeros(),
            clock: Clock::default(),
        })
    }

    /// The same law started at time `t0` from the measured position `q0`: x(0) = −Bq̃(0), so
    /// that ϑ̃(0) = 0, and I(0) = Y_d(0)ᵀq̃(0), so that θ̂(0) = θ̂₀.
    pub fn start_at(mut self, t0: f64, q0: &SVector<f64, N>) -> Result<Self, ControlError> {
        let r = self.trajectory.reference(t0);
        check_position(t0, &Measured::position_only(*q0), &r)?;
        let e = r.q - q0;
        let y = self.model.regressor(&r.q, &r.qd, &r.qdd);
        let s = FilterState {
            filter: -(self.g.b * e),
            integral: y.transpose() * e,
        };
        if !s.is_finite() {
            return Err(ControlError::NonFiniteOutput { what: "state" });
        }
        self.state = s;
        self.state0 = s;
        self.clock.reset();
        Ok(self)
    }

    /// The gains.
    pub fn gains(&self) -> &OutputFeedbackGains<N, P> {
        &self.g
    }

    /// θ̂ of (31) for the controller state `state`, the measured position and the reference.
    pub fn theta_hat(
        &self,
        state: &FilterState<N, P>,
        t: f64,
        m: &Measured<N>,
        r: &Reference<N>,
    ) -> Result<SVector<f64, P>, ControlError> {
        check_position(t, m, r)?;
        let y = self.model.regressor(&r.q, &r.qd, &r.qdd);
        self.estimate(state, &(r.q - m.q), &y)
    }

    /// θ̂ of (31) from the tracking error `e` and Y_d = `y`, already evaluated.
    fn estimate(
        &self,
        state: &FilterState<N, P>,
        e: &SVector<f64, N>,
        y: &SMatrix<f64, N, P>,
    ) -> Result<SVector<f64, P>, ControlError> {
        finite_estimate(self.theta0 + self.g.gamma * (y.transpose() * e - state.integral))
    }

    /// ϑ̃ = x + Bq̃ of (30).
    pub fn filter_output(
        &self,
        state: &FilterState<N, P>,
        m: &Measured<N>,
        r: &Reference<N>,
    ) -> SVector<f64, N> {
        state.filter + self.g.b * (r.q - m.q)
    }

    fn check_state(state: &FilterState<N, P>) -> Result<(), ControlError> {
        if state.is_finite() {
            Ok(())
        } else {
            Err(ControlError::NonFiniteInput { what: "state" })
        }
    }
}

impl<M, J, const N: usize, const P: usize> Controller<N> for AdaptiveOutputFeedback<M, J, N, P>
where
    M: LinearModel<N, P>,
    J: Jerk<N>,
{
    type State = FilterState<N, P>;

    integrated_state!(state, state0, check_position);

    fn output(
        &self,
        state: &Self::State,
        t: f64,
        m: &Measured<N>,
        r: &Reference<N>,
    ) -> Result<ControlOutput<N>, ControlError> {
        check_position(t, m, r)?;
        Self::check_state(state)?;
        let e = r.q - m.q;
        let yd = self.model.regressor(&r.q, &r.qd, &r.qdd);
        let theta = self.estimate(state, &e, &yd)?;
        let vt = self.filter_output(state, m, r);
        // (28)
        let feedback = self.g.kv * tanh(&vt) + self.g.kp * tanh(&(e * self.g.sigma));
        let feedforward = yd * theta + self.model.regressor_nominal(&r.q, &r.qd, &r.qdd);
        ControlOutput::from_terms(feedback, feedforward, SVector::zeros())
    }

    fn state_derivative(
        &self,
        state: &Self::State,
        t: f64,
        m: &Measured<N>,
        r: &Reference<N>,
    ) -> Result<Self::State, ControlError> {
        check_position(t, m, r)?;
        Self::check_state(state)?;
        let e = r.q - m.q;
        let vt = self.filter_output(state, m, r);
        let y = self.model.regressor(&r.q, &r.qd, &r.qdd);
        let jerk = self.trajectory.jerk(t);
        let ydot = regressor_rate(&self.model, &r.q, &r.qd, &r.qdd, &jerk);
        let d = FilterState {
            // (29)
            filter: -(self.g.a * tanh(&vt)),
            // the integrand of (31)
            integral: ydot.transpose() * e - y.transpose() * tanh(&(e * self.g.sigma)) * self.g.eps,
        };
        if d.is_finite() {
            Ok(d)
        } else {
            Err(ControlError::NonFiniteOutput { what: "state_dot" })
        }
    }
}

/// The gains of [`Zdqk`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZdqkGains<const N: usize, const P: usize> {
    /// The diagonal of K_f of (58)–(60), positive.
    pub kf: SVector<f64, N>,
    /// α₁, α₂, α₃ of (59) and (61), positive.
    pub alpha: [f64; 3],
    /// The diagonal of K_α4 of (58)–(59), positive.
    pub ka4: SVector<f64, N>,
    /// Γ_a of (61), symmetric positive definite.
    pub gamma: SMatrix<f64, P, P>,
}

impl ZdqkGains<2, 8> {
    /// The gains of Section 4.1 on the CITEDI arm: K_f = diag{2, 2} (62),
    /// α₁ = α₂ = α₃ = 1 (63)–(65), K_α4 = diag{7, 10} (66) and Γ_a of (67).
    pub fn citedi() -> Self {
        ZdqkGains {
            kf: SVector::<f64, 2>::new(2.0, 2.0),
            alpha: [1.0, 1.0, 1.0],
            ka4: SVector::<f64, 2>::new(7.0, 10.0),
            gamma: citedi_gamma(),
        }
    }
}

/// The adaptive output-feedback controller of Zergeroglu et al. ("ZDQK") as
/// Moreno-Valenzuela et al. write it in their notation, (58)–(61):
///
///   u = Y_dθ̂ − K_f col{yᵢ/(1 − yᵢ²)²} + K_α4 tanh(q̃)                             (58)
///   ṗᵢ = −[1 − yᵢ²][α₃yᵢ − α₂α₄ᵢ tanh(q̃ᵢ)] − k_fᵢ[α₁tanh(q̃ᵢ) + α₂yᵢ]              (59)
///   yᵢ = pᵢ − k_fᵢq̃ᵢ                                                             (60)
///   θ̂ = θ̂₀ + Γ_a[Y_dᵀq̃ + I],  İ = Y_dᵀ[α₁tanh(q̃) + α₂y] − Ẏ_dᵀq̃                (61)
///
/// (61) is printed with θ̂̇ on its left-hand side; like (31), and like the law of
/// Zergeroglu et al., it is read as θ̂ = …, whose derivative along the loop is
/// θ̂̇ = Γ_aY_dᵀ[q̃̇ + α₁tanh(q̃) + α₂y] (the filtered error of their analysis). "p(0) =
/// kq̃(0)" is read as p(0) = K_f q̃(0), i.e. y(0) = 0. The law is defined for |yᵢ| < 1 only:
/// a state outside that domain gives [`ControlError::OutsideDomain`] naming `y`, never a
/// NaN. As for [`AdaptiveOutputFeedback`], θ̂(0) = θ̂₀, κ_Y(q_d, q̇_d, q̈_d) is added for a
/// model with known parameters, and sampled mode uses the backward rectangle rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Zdqk<M, J, const N: usize, const P: usize> {
    model: M,
    trajectory: J,
    g: ZdqkGains<N, P>,
    theta0: SVector<f64, P>,
    state: FilterState<N, P>,
    state0: FilterState<N, P>,
    clock: Clock,
}

impl<M, J, const N: usize, const P: usize> Zdqk<M, J, N, P>
where
    M: LinearModel<N, P>,
    J: Jerk<N>,
{
    /// The law with θ̂(0) = `theta0` and p(0) = 0, I(0) = 0 (consistent with q̃(0) = 0; see
    /// [`start_at`](Self::start_at) otherwise). Fails with [`ControlError::InvalidGain`]
    /// unless every k_fᵢ, αⱼ, α₄ᵢ is finite and positive and Γ_a symmetric positive definite.
    pub fn new(
        model: M,
        trajectory: J,
        gains: ZdqkGains<N, P>,
        theta0: SVector<f64, P>,
    ) -> Result<Self, ControlError> {
        for &k in gains.kf.iter() {
            positive(k, "kf")?;
        }
        for &k in gains.ka4.iter() {
            positive(k, "ka4")?;
        }
        for &a in gains.alpha.iter() {
            positive(a, "alpha")?;
        }
        check_spd(&gains.gamma, "gamma")?;
        if !all_finite(&theta0) {
            return Err(ControlError::NonFiniteInput { what: "state" });
        }
        Ok(Zdqk {
            model,
            trajectory,
            g: gains,
            theta0,
            state: FilterState::zeros(),
            state0: FilterState::zeros(),
            clock: Clock::default(),
        })
    }

    /// The same law started at time `t0` from the measured position `q0`: p(0) = K_f q̃(0),
    /// so that y(0) = 0, and I(0) = −Y_d(0)ᵀq̃(0), so that θ̂(0) = θ̂₀.
    pub fn start_at(mut self, t0: f64, q0: &SVector<f64, N>) -> Result<Self, ControlError> {
        let r = self.trajectory.reference(t0);
        check_position(t0, &Measured::position_only(*q0), &r)?;
        let e = r.q - q0;
        let y = self.model.regressor(&r.q, &r.qd, &r.qdd);
        let s = FilterState {
            filter: self.g.kf.component_mul(&e),
            integral: -(y.transpose() * e),
        };
        if !s.is_finite() {
            return Err(ControlError::NonFiniteOutput { what: "state" });
        }
        self.state = s;
        self.state0 = s;
        self.clock.reset();
        Ok(self)
    }

    /// The gains.
    pub fn gains(&self) -> &ZdqkGains<N, P> {
        &self.g
    }

    /// y = p − K_f q̃ of (60), or [`ControlError::OutsideDomain`] when some |yᵢ| ≥ 1.
    pub fn filter_output(
        &self,
        state: &FilterState<N, P>,
        m: &Measured<N>,
        r: &Reference<N>,
    ) -> Result<SVector<f64, N>, ControlError> {
        if !state.is_finite() {
            return Err(ControlError::NonFiniteInput { what: "state" });
        }
        let y = state.filter - self.g.kf.component_mul(&(r.q - m.q));
        for &v in y.iter() {
            if v.is_nan() || math::abs(v) >= 1.0 {
                return Err(ControlError::OutsideDomain {
                    what: "y",
                    value: v,
                });
            }
        }
        Ok(y)
    }

    /// θ̂ of (61) for the controller state `state`, the measured position and the reference.
    pub fn theta_hat(
        &self,
        state: &FilterState<N, P>,
        t: f64,
        m: &Measured<N>,
        r: &Reference<N>,
    ) -> Result<SVector<f64, P>, ControlError> {
        check_position(t, m, r)?;
        let y = self.model.regressor(&r.q, &r.qd, &r.qdd);
        self.estimate(state, &(r.q - m.q), &y)
    }

    /// θ̂ of (61) from the tracking error `e` and Y_d = `y`, already evaluated.
    fn estimate(
        &self,
        state: &FilterState<N, P>,
        e: &SVector<f64, N>,
        y: &SMatrix<f64, N, P>,
    ) -> Result<SVector<f64, P>, ControlError> {
        finite_estimate(self.theta0 + self.g.gamma * (y.transpose() * e + state.integral))
    }
}

impl<M, J, const N: usize, const P: usize> Controller<N> for Zdqk<M, J, N, P>
where
    M: LinearModel<N, P>,
    J: Jerk<N>,
{
    type State = FilterState<N, P>;

    integrated_state!(state, state0, check_position);

    fn output(
        &self,
        state: &Self::State,
        t: f64,
        m: &Measured<N>,
        r: &Reference<N>,
    ) -> Result<ControlOutput<N>, ControlError> {
        check_position(t, m, r)?;
        let e = r.q - m.q;
        let y = self.filter_output(state, m, r)?;
        let yd = self.model.regressor(&r.q, &r.qd, &r.qdd);
        let theta = self.estimate(state, &e, &yd)?;
        // (58)
        let barrier = y.map(|v| {
            let d = 1.0 - v * v;
            v / (d * d)
        });
        let feedback = self.g.ka4.component_mul(&tanh(&e)) - self.g.kf.component_mul(&barrier);
        let feedforward = yd * theta + self.model.regressor_nominal(&r.q, &r.qd, &r.qdd);
        ControlOutput::from_terms(feedback, feedforward, SVector::zeros())
    }

    fn state_derivative(
        &self,
        state: &Self::State,
        t: f64,
        m: &Measured<N>,
        r: &Reference<N>,
    ) -> Result<Self::State, ControlError> {
        check_position(t, m, r)?;
        let e = r.q - m.q;
        let y = self.filter_output(state, m, r)?;
        let [a1, a2, a3] = self.g.alpha;
        let te = tanh(&e);
        // (59)
        let pdot = SVector::<f64, N>::from_fn(|i, _| {
            -(1.0 - y[i] * y[i]) * (a3 * y[i] - a2 * self.g.ka4[i] * te[i])
                - self.g.kf[i] * (a1 * te[i] + a2 * y[i])
        });
        let yd = self.model.regressor(&r.q, &r.qd, &r.qdd);
        let jerk = self.trajectory.jerk(t);
        let ydot = regressor_rate(&self.model, &r.q, &r.qd, &r.qdd, &jerk);
        let d = FilterState {
            filter: pdot,
            // the integrand of (61)
            integral: yd.transpose() * (te * a1 + y * a2) - ydot.transpose() * e,
        };
        if d.is_finite() {
            Ok(d)
        } else {
            Err(ControlError::NonFiniteOutput { what: "state_dot" })
        }
    }
}
