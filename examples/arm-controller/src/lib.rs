//! # arm-controller
//!
//! A crate of its own using eldyn the way a user's crate would: its build script
//! generates the dynamics of `arm.urdf` with `eldyn_codegen::Builder`, this library
//! includes the generated module and wraps PD control with gravity compensation
//! (textbook eq. 7.1) into a controller step for the firmware loop. `no_std`, no heap:
//! it builds for `thumbv7em-none-eabihf`.
//!
#![no_std]
#![forbid(unsafe_code)]

/// The generated dynamics of `arm.urdf`: the parameters as constants, [`arm::NAMES`] and
/// the model type [`arm::Arm`] implementing [`eldyn_runtime::Model`].
#[allow(clippy::all, unused_variables, missing_docs)]
pub mod arm {
    include!(concat!(env!("OUT_DIR"), "/arm.rs"));
}

pub use arm::Arm;
use eldyn_runtime::control::{diag, ControlError, Measured, PdGravity};
use eldyn_runtime::nalgebra::SVector;
use eldyn_runtime::{Controller, Reference};

/// Number of joints of the arm.
pub const N: usize = arm::N;

/// PD control with gravity compensation, τ = K_p q̃ + K_v q̃̇ + g(q), on the generated model.
pub struct ArmController {
    law: PdGravity<Arm, N>,
}

impl ArmController {
    /// The controller with diagonal gains `kp`, `kv` (one entry per joint, finite).
    pub fn new(kp: [f64; N], kv: [f64; N]) -> Result<ArmController, ControlError> {
        Ok(ArmController {
            law: PdGravity::new(Arm, diag(kp), diag(kv))?,
        })
    }

    /// The law itself, for `eldyn_runtime::simulate_closed_loop`.
    pub fn law(&mut self) -> &mut PdGravity<Arm, N> {
        &mut self.law
    }

    /// One control step: the joint torques for measured position `q` and velocity `qd`
    /// and the set point `q_goal`.
    pub fn step(
        &mut self,
        t: f64,
        q: [f64; N],
        qd: [f64; N],
        q_goal: [f64; N],
    ) -> Result<[f64; N], ControlError> {
        let measured = Measured::new(SVector::from(q), SVector::from(qd));
        let reference = Reference::set_point(SVector::from(q_goal));
        let out = self.law.step(t, &measured, &reference)?;
        Ok(out.torque.into())
    }
}
