//! Joint-space controllers of Kelly, Santibáñez & Loría, *Control of Robot Manipulators
//! in Joint Space* (Parts II–IV), generic over any [`Model`](crate::Model); the adaptive
//! laws of Part IV over a [`LinearModel`](crate::LinearModel).
//!
//! Sign convention: q̃ = q_d − q and q̃̇ = q̇_d − q̇.
//!
//! Every law implements [`Controller`]. Laws without internal state use
//! [`NoState`]; dynamic laws (PID, computed torque+, P"D") expose their continuous-time
//! state and its derivative so that [`simulate_closed_loop`](crate::simulate::simulate_closed_loop)
//! can integrate it with RK4 together with the plant, and they implement
//! [`Controller::step`] as an explicit discretisation for sampled use.
//!
//! Friction is not compensated by any law (the book's model is frictionless).

use core::fmt;

use nalgebra::{SMatrix, SVector};

use crate::error::{all_finite, DynamicsError};
use crate::integrate::OdeState;
pub use crate::trajectory::Reference;

/// The sampled step (backward rectangle rule), reset and state access of a law whose state
/// `self.$state` (initially `self.$initial`) is integrated: the step checks its inputs with
/// `$check`, advances the state by `(t_k − t_{k−1})·state_derivative(measured at t_k)` with
/// [`OdeState::add_scaled`](crate::integrate::OdeState::add_scaled) and returns the output
/// at the new state. The law provides `clock`, `state_derivative` and `output`.
macro_rules! integrated_state {
    ($state:ident, $initial:ident, $check:path) => {
        fn step(
            &mut self,
            t: f64,
            m: &Measured<N>,
            r: &Reference<N>,
        ) -> Result<ControlOutput<N>, ControlError> {
            $check(t, m, r)?;
            let dt = self.clock.tick(t)?;
            let d = self.state_derivative(&self.$state, t, m, r)?;
            self.$state = crate::integrate::OdeState::add_scaled(&self.$state, dt, &d);
            let s = self.$state;
            self.output(&s, t, m, r)
        }

        fn reset(&mut self) {
            self.$state = self.$initial;
            self.clock.reset();
        }

        fn state(&self) -> Self::State {
            self.$state
        }

        fn set_state(&mut self, state: Self::State) {
            self.$state = state;
        }
    };
}

pub mod adaptive;
pub mod arc;
pub mod compensation;
pub mod computed_torque;
pub mod equilibrium;
pub mod feedforward;
pub mod filtered;
pub mod output_feedback;
pub mod pd;
pub mod pid;
pub mod tuning;

pub use adaptive::{AdaptiveGravity, AdaptiveSlotineLi};
pub use compensation::{PdPlus, SlotineLi};
pub use computed_torque::{ComputedTorque, ComputedTorquePlus};
pub use feedforward::{Feedforward, PdFeedforward};
pub use filtered::{FilteredPd, GravityCompensation};
pub use output_feedback::{
    regressor_rate, AdaptiveOutputFeedback, FilterState, OutputFeedbackGains, Zdqk, ZdqkGains,
};
pub use pd::{PVelocityFeedback, Pd, PdDesiredGravity, PdGravity};
pub use pid::{ModifiedPid, Pid};

/// What the controller measures at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measured<const N: usize> {
    /// Measured position q.
    pub q: SVector<f64, N>,
    /// Measured velocity q̇, when a sensor provides it. Laws that need it return
    /// [`ControlError::MissingVelocity`] when it is `None`; P"D" never reads it.
    pub qd: Option<SVector<f64, N>>,
}

impl<const N: usize> Measured<N> {
    /// Position and velocity.
    pub fn new(q: SVector<f64, N>, qd: SVector<f64, N>) -> Self {
        Measured { q, qd: Some(qd) }
    }

    /// Position only.
    pub fn position_only(q: SVector<f64, N>) -> Self {
        Measured { q, qd: None }
    }

    /// The measured velocity, or [`ControlError::MissingVelocity`].
    pub fn velocity(&self) -> Result<SVector<f64, N>, ControlError> {
        self.qd.ok_or(ControlError::MissingVelocity)
    }
}

/// A controller's torque together with the terms it is made of, for inspection.
///
/// `torque = feedback + feedforward + compensation`, where `feedback` holds the gain
/// terms (errors times gains, possibly premultiplied by M(q)), `feedforward` the terms that
/// depend only on the reference (g(q_d), M(q_d)q̈_d + …), and `compensation` the model terms
/// evaluated at the measured state (g(q), M(q)q̈_d + C(q, q̇)q̇ + …).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlOutput<const N: usize> {
    /// The commanded torque.
    pub torque: SVector<f64, N>,
    /// Gain terms.
    pub feedback: SVector<f64, N>,
    /// Reference-only model terms.
    pub feedforward: SVector<f64, N>,
    /// Model terms at the measured state.
    pub compensation: SVector<f64, N>,
}

impl<const N: usize> ControlOutput<N> {
    /// Sums the three terms; [`ControlError::NonFiniteOutput`] if the torque is not finite.
    pub fn from_terms(
        feedback: SVector<f64, N>,
        feedforward: SVector<f64, N>,
        compensation: SVector<f64, N>,
    ) -> Result<Self, ControlError> {
        let torque = feedback + feedforward + compensation;
        if all_finite(&torque) {
            Ok(ControlOutput {
                torque,
                feedback,
                feedforward,
                compensation,
            })
        } else {
            Err(ControlError::NonFiniteOutput { what: "torque" })
        }
    }
}

/// Why a controller (or a tool built on controllers) could not produce an answer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ControlError {
    /// A NaN or infinity in an input; `what` names it (`"t"`, `"q"`, `"qd"`, `"q_d"`,
    /// `"qd_d"`, `"qdd_d"`, `"state"`).
    NonFiniteInput {
        /// The offending input.
        what: &'static str,
    },
    /// A computed quantity is not finite although the inputs were.
    NonFiniteOutput {
        /// The offending quantity.
        what: &'static str,
    },
    /// The law needs q̇ but [`Measured::qd`] is `None`.
    MissingVelocity,
    /// A gain is not finite, or not of the kind the law needs (e.g. a singular K_v).
    InvalidGain {
        /// The offending gain.
        what: &'static str,
    },
    /// [`Controller::step`] was called with a time earlier than the previous call.
    TimeWentBackwards {
        /// Time of the previous call.
        previous: f64,
        /// Time of this call.
        now: f64,
    },
    /// A Newton iteration met a singular Jacobian.
    SingularJacobian,
    /// A Newton iteration did not reach its tolerance.
    NotConverged {
        /// Iterations performed.
        iterations: usize,
        /// Final residual (max norm).
        residual: f64,
    },
    /// A controller state left the domain its law is defined on (the ZDQK filter of
    /// Zergeroglu et al. needs |yᵢ| < 1, (58)–(60) of Moreno-Valenzuela et al.).
    OutsideDomain {
        /// The offending quantity.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// An error of the dynamics layer.
    Dynamics(DynamicsError),
}

impl From<DynamicsError> for ControlError {
    fn from(e: DynamicsError) -> Self {
        ControlError::Dynamics(e)
    }
}

impl fmt::Display for ControlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ControlError::NonFiniteInput { what } => {
                write!(f, "controller input `{what}` is NaN or infinite")
            }
            ControlError::NonFiniteOutput { what } => {
                write!(f, "controller output `{what}` is NaN or infinite")
            }
            ControlError::MissingVelocity => write!(f, "the law needs a measured velocity"),
            ControlError::InvalidGain { what } => write!(f, "gain `{what}` is invalid"),
            ControlError::TimeWentBackwards { previous, now } => {
                write!(f, "time went backwards from {previous} to {now}")
            }
            ControlError::SingularJacobian => write!(f, "singular Jacobian in Newton iteration"),
            ControlError::NotConverged {
                iterations,
                residual,
            } => write!(
                f,
                "Newton iteration did not converge after {iterations} iterations (residual {residual})"
            ),
            ControlError::OutsideDomain { what, value } => {
                write!(f, "`{what}` = {value} left the domain of the law")
            }
            ControlError::Dynamics(e) => write!(f, "{e}"),
        }
    }
}

/// The (empty) state of a static law.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NoState;

impl OdeState for NoState {
    fn add_scaled(&self, _h: f64, _d: &Self) -> Self {
        NoState
    }
    fn is_finite(&self) -> bool {
        true
    }
}

/// A joint-space control law.
///
/// Two ways to run it:
/// - **sampled**: call [`step`](Controller::step) once per sampling instant; dynamic laws
///   advance their internal state by the elapsed time with the explicit discretisation
///   documented on each type (the first call after [`reset`](Controller::reset) has zero
///   elapsed time);
/// - **continuous**: [`output`](Controller::output) and
///   [`state_derivative`](Controller::state_derivative) are the law's output map and state
///   equation for a given state, side-effect free, so an ODE solver can integrate the
///   controller state with the plant; write the result back with
///   [`set_state`](Controller::set_state).
pub trait Controller<const N: usize> {
    /// Continuous-time internal state ([`NoState`] for static laws).
    type State: OdeState;

    /// Sampled-time evaluation at time `t`: advances the internal state to `t`, then returns
    /// the output.
    fn step(
        &mut self,
        t: f64,
        measured: &Measured<N>,
        reference: &Reference<N>,
    ) -> Result<ControlOutput<N>, ControlError>;

    /// Restores the initial internal state and forgets the previous sampling instant.
    fn reset(&mut self);

    /// The current internal state.
    fn state(&self) -> Self::State;

    /// Overwrites the internal state.
    fn set_state(&mut self, state: Self::State);

    /// The output of the continuous-time law with internal state `state`.
    fn output(
        &self,
        state: &Self::State,
        t: f64,
        measured: &Measured<N>,
        reference: &Reference<N>,
    ) -> Result<ControlOutput<N>, ControlError>;

    /// The time derivative of the internal state of the continuous-time law.
    fn state_derivative(
        &self,
        state: &Self::State,
        t: f64,
        measured: &Measured<N>,
        reference: &Reference<N>,
    ) -> Result<Self::State, ControlError>;
}

/// Rejects non-finite time, measurements and references.
pub(crate) fn check_inputs<const N: usize>(
    t: f64,
    m: &Measured<N>,
    r: &Reference<N>,
) -> Result<(), ControlError> {
    let bad = |what| Err(ControlError::NonFiniteInput { what });
    if !t.is_finite() {
        return bad("t");
    }
    if !all_finite(&m.q) {
        return bad("q");
    }
    if let Some(qd) = &m.qd {
        if !all_finite(qd) {
            return bad("qd");
        }
    }
    if !all_finite(&r.q) {
        return bad("q_d");
    }
    if !all_finite(&r.qd) {
        return bad("qd_d");
    }
    if !all_finite(&r.qdd) {
        return bad("qdd_d");
    }
    Ok(())
}

/// [`ControlError::InvalidGain`] unless every entry of `g` is finite.
pub(crate) fn check_gain<const R: usize, const C: usize>(
    g: &SMatrix<f64, R, C>,
    what: &'static str,
) -> Result<(), ControlError> {
    if all_finite(g) {
        Ok(())
    } else {
        Err(ControlError::InvalidGain { what })
    }
}

/// Tracks the previous sampling instant of a discretised law.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Clock {
    last: Option<f64>,
}

impl Clock {
    /// Elapsed time since the previous call (0 on the first), then remembers `t`.
    pub(crate) fn tick(&mut self, t: f64) -> Result<f64, ControlError> {
        let dt = match self.last {
            Some(prev) if t < prev => {
                return Err(ControlError::TimeWentBackwards {
                    previous: prev,
                    now: t,
                })
            }
            Some(prev) => t - prev,
            None => 0.0,
        };
        self.last = Some(t);
        Ok(dt)
    }

    pub(crate) fn reset(&mut self) {
        self.last = None;
    }
}

/// Diagonal gain matrix from its diagonal.
pub fn diag<const N: usize>(d: [f64; N]) -> SMatrix<f64, N, N> {
    SMatrix::from_diagonal(&SVector::from(d))
}

/// Implements [`Controller`] with [`NoState`] for a type with an inherent
/// `fn law(&self, t, &Measured<N>, &Reference<N>) -> Result<ControlOutput<N>, ControlError>`.
macro_rules! static_controller {
    ($ty:ident $(< $($gen:ident : $bound:path),* >)?) => {
        impl<$($($gen: $bound,)*)? const N: usize> $crate::control::Controller<N>
            for $ty<$($($gen,)*)? N>
        {
            type State = $crate::control::NoState;

            fn step(
                &mut self,
                t: f64,
                measured: &$crate::control::Measured<N>,
                reference: &$crate::control::Reference<N>,
            ) -> Result<$crate::control::ControlOutput<N>, $crate::control::ControlError> {
                self.law(t, measured, reference)
            }

            fn reset(&mut self) {}

            fn state(&self) -> Self::State {
                $crate::control::NoState
            }

            fn set_state(&mut self, _state: Self::State) {}

            fn output(
                &self,
                _state: &Self::State,
                t: f64,
                measured: &$crate::control::Measured<N>,
                reference: &$crate::control::Reference<N>,
            ) -> Result<$crate::control::ControlOutput<N>, $crate::control::ControlError> {
                self.law(t, measured, reference)
            }

            fn state_derivative(
                &self,
                _state: &Self::State,
                _t: f64,
                _measured: &$crate::control::Measured<N>,
                _reference: &$crate::control::Reference<N>,
            ) -> Result<Self::State, $crate::control::ControlError> {
                Ok($crate::control::NoState)
            }
        }
    };
}
pub(crate) use static_controller;
