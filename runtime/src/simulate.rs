//! Closed-loop simulation: plant forward dynamics + a [`Controller`], fixed-step RK4,
//! optional torque saturation, continuous or sampled (zero-order hold) control, an
//! optional external disturbance ([`Disturbance`]), logging through a callback. Nothing is
//! allocated.
//!
//! With a disturbance d_s(t) the plant is Roy & Baldi's (1),
//! M(q)q̈ + C(q, q̇)q̇ + g(q) + f(q̇) + d_s(t) = τ,
//! d_s acting on every coordinate, unactuated ones included (τ is the saturated control
//! torque, zero on an unactuated coordinate when its limit is 0).

use core::fmt;

use nalgebra::SVector;

use crate::control::{ControlError, ControlOutput, Controller, Measured};
use crate::error::{all_finite, DynamicsError};
use crate::integrate::{state_derivative, OdeState, State};
use crate::math;
use crate::model::Model;
use crate::noise::HeldGaussian;
use crate::trajectory::{Reference, Trajectory};

/// How the controller is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sampling {
    /// Continuous-time law: the controller output is evaluated at every RK4 stage and its
    /// state ([`Controller::State`]) is integrated by the same RK4 step as the plant.
    Continuous,
    /// Sampled law: [`Controller::step`] is called every `steps` integration steps (period
    /// `steps · h`) and its torque is held constant in between (zero-order hold).
    /// `steps = 1` samples at every step.
    ZeroOrderHold {
        /// Integration steps per sampling period (≥ 1).
        steps: usize,
    },
}

/// Settings of [`simulate_closed_loop`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig<const N: usize> {
    /// Initial time.
    pub t0: f64,
    /// RK4 step length (finite, > 0).
    pub h: f64,
    /// Number of RK4 steps.
    pub steps: usize,
    /// Controller evaluation mode.
    pub sampling: Sampling,
    /// Symmetric per-joint torque limits |τ_i| ≤ limit_i (finite, ≥ 0), if any.
    pub torque_limit: Option<SVector<f64, N>>,
    /// Whether the controller is given the measured velocity (`false`: position only,
    /// for P"D").
    pub measure_velocity: bool,
}

impl<const N: usize> SimConfig<N> {
    /// `steps` continuous-time steps of length `h` from t = 0, unsaturated, q̇ measured.
    pub fn new(h: f64, steps: usize) -> Self {
        SimConfig {
            t0: 0.0,
            h,
            steps,
            sampling: Sampling::Continuous,
            torque_limit: None,
            measure_velocity: true,
        }
    }
}

/// One logged instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<'a, const N: usize, S = crate::control::NoState> {
    /// Time.
    pub t: f64,
    /// Plant state at `t`.
    pub state: &'a State<N>,
    /// Reference at `t`.
    pub reference: &'a Reference<N>,
    /// Controller output in force at `t` (before saturation).
    pub output: &'a ControlOutput<N>,
    /// Torque applied to the plant at `t` (after saturation).
    pub applied: &'a SVector<f64, N>,
    /// Controller internal state the output was computed from.
    pub controller_state: &'a S,
    /// The disturbance d_s acting at `t` (zero without one), as in (1) of Roy & Baldi.
    pub disturbance: &'a SVector<f64, N>,
}

/// An external generalized force d_s(t) on every coordinate, entering the plant as in
/// Roy & Baldi's (1): M q̈ + C q̇ + g + f + d_s = τ (so a positive d_sᵢ opposes a positive
/// τᵢ).
///
/// The simulator calls [`Disturbance::force`] at each of the four RK4 stages of a step,
/// with the stage time `t` ∈ {t_k, t_k + h/2, t_k + h/2, t_k + h} and the step's start
/// `step_start` = t_k. A smooth disturbance reads `t`; a sampled one (noise held over an
/// interval) reads `step_start`, so that its value is the same at all four stages of a
/// step and the step integrates a constant input. Implementations must be pure functions
/// of their arguments (the same arguments give the same value), which makes runs
/// reproducible bit for bit. Closures `Fn(t, step_start) -> SVector` implement it.
pub trait Disturbance<const N: usize> {
    /// d_s at stage time `t` of the step that began at `step_start`.
    fn force(&self, t: f64, step_start: f64) -> SVector<f64, N>;
}

impl<F, const N: usize> Disturbance<N> for F
where
    F: Fn(f64, f64) -> SVector<f64, N>,
{
    fn force(&self, t: f64, step_start: f64) -> SVector<f64, N> {
        self(t, step_start)
    }
}

/// No disturbance: d_s = 0.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NoDisturbance;

impl<const N: usize> Disturbance<N> for NoDisturbance {
    fn force(&self, _t: f64, _step_start: f64) -> SVector<f64, N> {
        SVector::zeros()
    }
}

/// d_s(t) = (a sin(ωt) + d_n(t)) · direction, d_n zero-mean Gaussian noise held over
/// intervals ([`HeldGaussian`]) and read at the step's start, the sine at the stage time.
///
/// Roy & Baldi's §5 disturbance of the boom crane is a = 0.1, ω = 0.01 rad/s, d_n of
/// variance 0.002 and direction [1 1 1]ᵀ (the same scalar on every coordinate).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SineAndNoise<const N: usize> {
    /// Amplitude a of the sine.
    pub amplitude: f64,
    /// Angular frequency ω of the sine [rad/s].
    pub omega: f64,
    /// The held noise d_n, if any.
    pub noise: Option<HeldGaussian>,
    /// The direction the scalar acts along.
    pub direction: SVector<f64, N>,
}

impl<const N: usize> SineAndNoise<N> {
    /// The scalar a sin(ωt) + d_n(step_start).
    pub fn scalar(&self, t: f64, step_start: f64) -> f64 {
        let noise = self.noise.map_or(0.0, |n| n.at(step_start));
        self.amplitude * math::sin(self.omega * t) + noise
    }
}

impl<const N: usize> Disturbance<N> for SineAndNoise<N> {
    fn force(&self, t: f64, step_start: f64) -> SVector<f64, N> {
        self.direction * self.scalar(t, step_start)
    }
}

/// Why a closed-loop simulation stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SimulationError {
    /// The configuration is unusable (`what` names the field).
    InvalidConfig {
        /// The offending field.
        what: &'static str,
    },
    /// The plant failed at time `t`.
    Dynamics {
        /// Time of the failing step.
        t: f64,
        /// The error.
        error: DynamicsError,
    },
    /// The controller failed at time `t`.
    Control {
        /// Time of the failing step.
        t: f64,
        /// The error.
        error: ControlError,
    },
}

impl fmt::Display for SimulationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimulationError::InvalidConfig { what } => {
                write!(f, "invalid simulation setting `{what}`")
            }
            SimulationError::Dynamics { t, error } => write!(f, "plant failed at t = {t}: {error}"),
            SimulationError::Control { t, error } => {
                write!(f, "controller failed at t = {t}: {error}")
            }
        }
    }
}

fn saturate<const N: usize>(
    tau: &SVector<f64, N>,
    limit: &Option<SVector<f64, N>>,
) -> SVector<f64, N> {
    match limit {
        None => *tau,
        Some(l) => tau.zip_map(l, |t, l| t.clamp(-l, l)),
    }
}

fn measure<const N: usize>(s: &State<N>, with_velocity: bool) -> Measured<N> {
    if with_velocity {
        Measured::new(s.q, s.qd)
    } else {
        Measured::position_only(s.q)
    }
}

/// Simulates `plant` under `controller` tracking `trajectory` from `initial`.
///
/// `log` is called `steps + 1` times: at the start of every step with the output in force
/// there, and once at the final time (continuous mode: the output at the final state;
/// sampled mode: the last held output). Returns the final plant state; the controller keeps
/// its final internal state (read it with [`Controller::state`]). The controller is not
/// reset first: call [`Controller::reset`] before reusing a sampled dynamic controller
/// from an earlier time, or its `step` reports [`ControlError::TimeWentBackwards`].
pub fn simulate_closed_loop<M, C, T, L, const N: usize>(
    plant: &M,
    controller: &mut C,
    trajectory: &T,
    initial: &State<N>,
    config: &SimConfig<N>,
    log: &mut L,
) -> Result<State<N>, SimulationError>
where
    M: Model<N>,
    C: Controller<N>,
    T: Trajectory<N>,
    L: FnMut(&Sample<'_, N, C::State>),
{
    simulate_disturbed(
        plant,
        controller,
        trajectory,
        initial,
        config,
        &NoDisturbance,
        log,
    )
}

/// [`simulate_closed_loop`] with the external disturbance `disturbance` acting on the
/// plant as in Roy & Baldi's (1) (see [`Disturbance`] for when it is evaluated). A
/// non-finite disturbance stops the run with [`SimulationError::Dynamics`] naming
/// `"disturbance"`.
pub fn simulate_disturbed<M, C, T, D, L, const N: usize>(
    plant: &M,
    controller: &mut C,
    trajectory: &T,
    initial: &State<N>,
    config: &SimConfig<N>,
    disturbance: &D,
    log: &mut L,
) -> Result<State<N>, SimulationError>
where
    M: Model<N>,
    C: Controller<N>,
    T: Trajectory<N>,
    D: Disturbance<N> + ?Sized,
    L: FnMut(&Sample<'_, N, C::State>),
{
    if !(config.h.is_finite() && config.h > 0.0) {
        return Err(SimulationError::InvalidConfig { what: "h" });
    }
    if !config.t0.is_finite() {
        return Err(SimulationError::InvalidConfig { what: "t0" });
    }
    if let Some(l) = &config.torque_limit {
        if !(all_finite(l) && l.iter().all(|x| *x >= 0.0)) {
            return Err(SimulationError::InvalidConfig {
                what: "torque_limit",
            });
        }
    }
    if !initial.is_finite() {
        return Err(SimulationError::Dynamics {
            t: config.t0,
            error: DynamicsError::NonFiniteInput { what: "state" },
        });
    }
    match config.sampling {
        Sampling::Continuous => run_continuous(
            plant,
            controller,
            trajectory,
            initial,
            config,
            disturbance,
            log,
        ),
        Sampling::ZeroOrderHold { steps } if steps >= 1 => run_sampled(
            plant,
            controller,
            trajectory,
            initial,
            config,
            steps,
            disturbance,
            log,
        ),
        Sampling::ZeroOrderHold { .. } => Err(SimulationError::InvalidConfig { what: "sampling" }),
    }
}

/// Closed-loop derivative, controller output, applied torque and disturbance at one RK4
/// stage.
type FieldValue<const N: usize, S> = (
    (State<N>, S),
    ControlOutput<N>,
    SVector<f64, N>,
    SVector<f64, N>,
);

/// d_s at stage time `t` of the step from `step_start`, checked finite.
fn disturbance_at<D: Disturbance<N> + ?Sized, const N: usize>(
    d: &D,
    t: f64,
    step_start: f64,
) -> Result<SVector<f64, N>, SimulationError> {
    let v = d.force(t, step_start);
    if all_finite(&v) {
        Ok(v)
    } else {
        Err(SimulationError::Dynamics {
            t,
            error: DynamicsError::NonFiniteInput {
                what: "disturbance",
            },
        })
    }
}

/// (q̇, q̈) of the plant under `applied` and the disturbance `ds`: M q̈ = τ − d_s − C q̇ − g − f.
fn plant_derivative<M: Model<N>, const N: usize>(
    plant: &M,
    t: f64,
    state: &State<N>,
    applied: &SVector<f64, N>,
    ds: &SVector<f64, N>,
) -> Result<State<N>, SimulationError> {
    state_derivative(plant, state, &(applied - ds))
        .map_err(|error| SimulationError::Dynamics { t, error })
}

#[allow(clippy::too_many_arguments)]
fn run_continuous<M, C, T, D, L, const N: usize>(
    plant: &M,
    controller: &mut C,
    trajectory: &T,
    initial: &State<N>,
    config: &SimConfig<N>,
    disturbance: &D,
    log: &mut L,
) -> Result<State<N>, SimulationError>
where
    M: Model<N>,
    C: Controller<N>,
    T: Trajectory<N>,
    D: Disturbance<N> + ?Sized,
    L: FnMut(&Sample<'_, N, C::State>),
{
    let ctl: &C = controller;
    // Closed-loop vector field on (plant state, controller state) at stage time t of the
    // step from t_k; also returns the output, applied torque and disturbance for logging.
    let field = |t: f64,
                 t_k: f64,
                 x: &(State<N>, C::State)|
     -> Result<FieldValue<N, C::State>, SimulationError> {
        let meas = measure(&x.0, config.measure_velocity);
        let r = trajectory.reference(t);
        let ctrl_err = |error| SimulationError::Control { t, error };
        let out = ctl.output(&x.1, t, &meas, &r).map_err(ctrl_err)?;
        let applied = saturate(&out.torque, &config.torque_limit);
        let ds = disturbance_at(disturbance, t, t_k)?;
        let dp = plant_derivative(plant, t, &x.0, &applied, &ds)?;
        let dc = ctl.state_derivative(&x.1, t, &meas, &r).map_err(ctrl_err)?;
        Ok(((dp, dc), out, applied, ds))
    };
    let h = config.h;
    let mut x = (*initial, ctl.state());
    for k in 0..config.steps {
        let t = config.t0 + (k as f64) * h;
        let (k1, out, applied, ds) = field(t, t, &x)?;
        let r = trajectory.reference(t);
        log(&Sample {
            t,
            state: &x.0,
            reference: &r,
            output: &out,
            applied: &applied,
            controller_state: &x.1,
            disturbance: &ds,
        });
        let (k2, _, _, _) = field(t + 0.5 * h, t, &x.add_scaled(0.5 * h, &k1))?;
        let (k3, _, _, _) = field(t + 0.5 * h, t, &x.add_scaled(0.5 * h, &k2))?;
        let (k4, _, _, _) = field(t + h, t, &x.add_scaled(h, &k3))?;
        x = x.rk4_combine(h, &k1, &k2, &k3, &k4);
        if !x.is_finite() {
            return Err(SimulationError::Dynamics {
                t: t + h,
                error: DynamicsError::NonFiniteOutput { what: "state" },
            });
        }
    }
    let t = config.t0 + (config.steps as f64) * h;
    // The final instant starts the (not taken) next step.
    let (_, out, applied, ds) = field(t, t, &x)?;
    let r = trajectory.reference(t);
    log(&Sample {
        t,
        state: &x.0,
        reference: &r,
        output: &out,
        applied: &applied,
        controller_state: &x.1,
        disturbance: &ds,
    });
    controller.set_state(x.1);
    Ok(x.0)
}

#[allow(clippy::too_many_arguments)]
fn run_sampled<M, C, T, D, L, const N: usize>(
    plant: &M,
    controller: &mut C,
    trajectory: &T,
    initial: &State<N>,
    config: &SimConfig<N>,
    period: usize,
    disturbance: &D,
    log: &mut L,
) -> Result<State<N>, SimulationError>
where
    M: Model<N>,
    C: Controller<N>,
    T: Trajectory<N>,
    D: Disturbance<N> + ?Sized,
    L: FnMut(&Sample<'_, N, C::State>),
{
    let h = config.h;
    let mut state = *initial;
    let mut held: Option<(ControlOutput<N>, SVector<f64, N>)> = None;
    for k in 0..config.steps {
        let t = config.t0 + (k as f64) * h;
        let r = trajectory.reference(t);
        let (out, applied) = match held {
            Some(v) if k % period != 0 => v,
            _ => {
                let meas = measure(&state, config.measure_velocity);
                let out = controller
                    .step(t, &meas, &r)
                    .map_err(|error| SimulationError::Control { t, error })?;
                let v = (out, saturate(&out.torque, &config.torque_limit));
                held = Some(v);
                v
            }
        };
        let ds = disturbance_at(disturbance, t, t)?;
        let xc = controller.state();
        log(&Sample {
            t,
            state: &state,
            reference: &r,
            output: &out,
            applied: &applied,
            controller_state: &xc,
            disturbance: &ds,
        });
        // RK4 with the held torque; the disturbance at each stage.
        let half = 0.5 * h;
        let f = |ts: f64, s: &State<N>| -> Result<State<N>, SimulationError> {
            let d = disturbance_at(disturbance, ts, t)?;
            plant_derivative(plant, ts, s, &applied, &d)
        };
        let k1 = plant_derivative(plant, t, &state, &applied, &ds)?;
        let k2 = f(t + half, &state.add_scaled(half, &k1))?;
        let k3 = f(t + half, &state.add_scaled(half, &k2))?;
        let k4 = f(t + h, &state.add_scaled(h, &k3))?;
        state = state.rk4_combine(h, &k1, &k2, &k3, &k4);
        if !state.is_finite() {
            return Err(SimulationError::Dynamics {
                t,
                error: DynamicsError::NonFiniteOutput { what: "state" },
            });
        }
    }
    let t = config.t0 + (config.steps as f64) * h;
    if let Some((out, applied)) = held {
        let r = trajectory.reference(t);
        let xc = controller.state();
        let ds = disturbance_at(disturbance, t, t)?;
        log(&Sample {
            t,
            state: &state,
            reference: &r,
            output: &out,
            applied: &applied,
            controller_state: &xc,
            disturbance: &ds,
        });
    }
    Ok(state)
}
