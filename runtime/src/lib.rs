//! # eldyn-runtime
//!
//! The `no_std`, allocation-free half of eldyn. Generated robot modules implement
//! [`Model`]; this crate turns such a model into motion:
//!
//! - forward dynamics through a fixed-size LDLᵀ factorisation ([`forward_dynamics`],
//!   [`Model::solve_mass`], by default [`Ldlt`], in generated models straight-line code;
//!   [`Cholesky`] for other symmetric positive definite matrices);
//! - fixed-step RK4 integration of the open-loop plant ([`integrate`]: [`rk4_step`],
//!   [`integrate::simulate`]);
//! - an object-safe handle ([`DynModel`], [`Erased`]) for tools that pick a model by name
//!   at run time;
//! - the joint-space controllers of Kelly, Santibáñez & Loría, Parts II–III and Ch. 13
//!   ([`control`]), with gain-tuning checks ([`control::tuning`]) and an equilibrium solver
//!   ([`control::equilibrium`]);
//! - the actuated/unactuated partition of underactuated models ([`underactuated`]) and the
//!   adaptive-robust controller of Roy & Baldi ([`control::arc`]);
//! - the position-only adaptive laws of Moreno-Valenzuela et al. (28)–(31) and of
//!   Zergeroglu et al. as they write it, (58)–(61) ([`control::output_feedback`]);
//! - reference trajectories ([`trajectory`]) and closed-loop simulation with sampling,
//!   zero-order hold and saturation ([`simulate_closed_loop`]).
//!
//! The crate is `no_std` without features. Its one feature, `std`, links the standard
//! library for `f64::mul_add` alone: the fused multiply-add of [`math::mul_add`], which
//! generated code calls, on targets whose instruction set has one.
//!
//! ```
//! use eldyn_runtime::control::Pd;
//! use eldyn_runtime::nalgebra::{Matrix1, Vector1};
//! use eldyn_runtime::trajectory::Constant;
//! use eldyn_runtime::{math, simulate_closed_loop, Coordinate, CoordinateKind, Model, SimConfig, State};
//!
//! /// J q̈ + mgl sin q = τ with J = mgl = 1.
//! struct Pendulum;
//!
//! impl Model<1> for Pendulum {
//!     const NAME: &'static str = "pendulum";
//!     const COORDINATES: [Coordinate; 1] = [Coordinate {
//!         name: "hinge",
//!         kind: CoordinateKind::Revolute,
//!         limits: None,
//!         actuated: true,
//!     }];
//!     fn mass_matrix(&self, _q: &Vector1<f64>) -> Matrix1<f64> { Matrix1::new(1.0) }
//!     fn christoffel(&self, _q: &Vector1<f64>) -> [Matrix1<f64>; 1] { [Matrix1::zeros()] }
//!     fn coriolis(&self, _q: &Vector1<f64>, _qd: &Vector1<f64>) -> Matrix1<f64> { Matrix1::zeros() }
//!     fn gravity(&self, q: &Vector1<f64>) -> Vector1<f64> { Vector1::new(math::sin(q[0])) }
//!     fn tau(&self, q: &Vector1<f64>, _qd: &Vector1<f64>, _v: &Vector1<f64>, a: &Vector1<f64>) -> Vector1<f64> {
//!         a + self.gravity(q)
//!     }
//!     fn friction(&self, _qd: &Vector1<f64>) -> Vector1<f64> { Vector1::zeros() }
//!     fn kinetic_energy(&self, _q: &Vector1<f64>, qd: &Vector1<f64>) -> f64 { 0.5 * qd[0] * qd[0] }
//!     fn potential_energy(&self, q: &Vector1<f64>) -> f64 { 1.0 - math::cos(q[0]) }
//! }
//!
//! // Ex. 6.2: PD without gravity compensation settles at q̃ = 1.2523532, not at 0.
//! let mut pd = Pd::new(Matrix1::new(0.25), Matrix1::new(0.5)).unwrap();
//! let qd = Vector1::new(core::f64::consts::FRAC_PI_2);
//! let end = simulate_closed_loop(
//!     &Pendulum,
//!     &mut pd,
//!     &Constant(qd),
//!     &State::at_rest(Vector1::zeros()),
//!     &SimConfig::new(1e-2, 20_000),
//!     &mut |_sample| {},
//! )
//! .unwrap();
//! assert!((qd[0] - end.q[0] - 1.2523532).abs() < 1e-6);
//! ```
//!
//! Nothing here allocates or panics on the control path: every fallible operation returns
//! a [`DynamicsError`], a [`ControlError`] or a [`SimulationError`].
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

#[cfg(feature = "std")]
extern crate std;

pub mod bounds;
pub mod cholesky;
pub mod control;
pub mod dynamics;
pub mod erased;
pub mod error;
pub mod integrate;
pub mod ldlt;
pub mod linalg;
pub mod linear;
pub mod lu;
pub mod math;
pub mod model;
pub mod noise;
pub mod simulate;
pub mod trajectory;
pub mod underactuated;

pub use bounds::{Bound, Bounds};
pub use cholesky::Cholesky;
pub use control::{ControlError, ControlOutput, Controller, Measured};
pub use dynamics::forward_dynamics;
pub use erased::{DynLinear, DynModel, Erased, ErasedLinear};
pub use error::DynamicsError;
pub use integrate::{rk4_step, OdeState, State};
pub use ldlt::Ldlt;
pub use linear::{LinearModel, Parameter, Parametric};
pub use lu::Lu;
pub use model::{Coordinate, CoordinateKind, Model};
pub use simulate::{
    simulate_closed_loop, simulate_disturbed, Disturbance, NoDisturbance, Sampling, SimConfig,
    SimulationError,
};
pub use trajectory::{Reference, Trajectory};

/// Re-export of the linear-algebra crate the generated code writes into.
pub use nalgebra;
