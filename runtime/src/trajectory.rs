//! Reference trajectories q_d(t), q̇_d(t), q̈_d(t), evaluated in closed form without
//! allocation.

use nalgebra::SVector;

use crate::math;

/// Desired position, velocity and acceleration at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference<const N: usize> {
    /// Desired position q_d.
    pub q: SVector<f64, N>,
    /// Desired velocity q̇_d.
    pub qd: SVector<f64, N>,
    /// Desired acceleration q̈_d.
    pub qdd: SVector<f64, N>,
}

impl<const N: usize> Reference<N> {
    /// A set point: q_d = `q`, q̇_d = q̈_d = 0.
    pub fn set_point(q: SVector<f64, N>) -> Self {
        Reference {
            q,
            qd: SVector::zeros(),
            qdd: SVector::zeros(),
        }
    }
}

/// A reference signal of time.
///
/// Implementations are total: a non-finite `t` yields non-finite entries, which the
/// controllers then reject with [`ControlError::NonFiniteInput`](crate::control::ControlError).
pub trait Trajectory<const N: usize> {
    /// The reference at time `t`.
    fn reference(&self, t: f64) -> Reference<N>;
}

/// A reference whose third derivative q⃛_d(t) is known in closed form, for laws that
/// differentiate the regressor along the reference: Ẏ(q_d, q̇_d, q̈_d) needs q⃛_d
/// (Moreno-Valenzuela et al., (31); Zergeroglu et al. as written there, (61)).
pub trait Jerk<const N: usize>: Trajectory<N> {
    /// q⃛_d(t).
    fn jerk(&self, t: f64) -> SVector<f64, N>;
}

/// The constant set point q_d.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Constant<const N: usize>(pub SVector<f64, N>);

impl<const N: usize> Trajectory<N> for Constant<N> {
    fn reference(&self, _t: f64) -> Reference<N> {
        Reference::set_point(self.0)
    }
}

impl<const N: usize> Jerk<N> for Constant<N> {
    fn jerk(&self, _t: f64) -> SVector<f64, N> {
        SVector::zeros()
    }
}

/// The smoothly started sinusoid of the textbook's §5.4, eqs. (5.7)–(5.9):
///
/// q_di(t) = [b_i + c_i sin(ω_i t)] (1 − e^{−α t³}),
///
/// with α = 2 in the book. For t ≥ 0 it starts at rest: q_d(0) = q̇_d(0) = q̈_d(0) = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothSine<const N: usize> {
    /// Offsets b_i.
    pub b: SVector<f64, N>,
    /// Amplitudes c_i.
    pub c: SVector<f64, N>,
    /// Angular frequencies ω_i.
    pub omega: SVector<f64, N>,
    /// Rate α of the start-up factor 1 − e^{−α t³}.
    pub alpha: f64,
}

impl SmoothSine<2> {
    /// The book's Pelican trajectory: b = (π/4, π/3), c = (π/9, π/6), ω = (4, 3) rad/s, α = 2.
    pub fn pelican() -> Self {
        use core::f64::consts::PI;
        SmoothSine {
            b: SVector::<f64, 2>::new(PI / 4.0, PI / 3.0),
            c: SVector::<f64, 2>::new(PI / 9.0, PI / 6.0),
            omega: SVector::<f64, 2>::new(4.0, 3.0),
            alpha: 2.0,
        }
    }
}

impl SmoothSine<2> {
    /// The trajectory (57) of Moreno-Valenzuela et al. for the CITEDI arm:
    /// q_d1 = q_d2 = sin(3.5 t)(1 − e^{−0.05 t³}) rad (b = 0, c = 1, ω = 3.5 rad/s, α = 0.05).
    pub fn seed002() -> Self {
        SmoothSine {
            b: SVector::<f64, 2>::zeros(),
            c: SVector::<f64, 2>::repeat(1.0),
            omega: SVector::<f64, 2>::repeat(3.5),
            alpha: 0.05,
        }
    }
}

impl<const N: usize> SmoothSine<N> {
    /// The third derivative q⃛_d(t), for laws that differentiate the regressor along the
    /// reference (Ẏ(q_d, q̇_d, q̈_d) needs it).
    pub fn jerk(&self, t: f64) -> SVector<f64, N> {
        let a = self.alpha;
        let e = math::exp(-a * t * t * t);
        let f = 1.0 - e;
        let f1 = 3.0 * a * t * t * e;
        let f2 = (6.0 * a * t - 9.0 * a * a * t * t * t * t) * e;
        let t3 = t * t * t;
        let f3 = (6.0 * a - 54.0 * a * a * t3 + 27.0 * a * a * a * t3 * t3) * e;
        SVector::from_fn(|i, _| {
            let (b, c, w) = (self.b[i], self.c[i], self.omega[i]);
            let (sn, cs) = (math::sin(w * t), math::cos(w * t));
            let s0 = b + c * sn;
            let s1 = c * w * cs;
            let s2 = -c * w * w * sn;
            let s3 = -c * w * w * w * cs;
            s3 * f + 3.0 * s2 * f1 + 3.0 * s1 * f2 + s0 * f3
        })
    }
}

impl<const N: usize> Trajectory<N> for SmoothSine<N> {
    fn reference(&self, t: f64) -> Reference<N> {
        let e = math::exp(-self.alpha * t * t * t);
        let f = 1.0 - e;
        let f1 = 3.0 * self.alpha * t * t * e;
        let f2 = (6.0 * self.alpha * t - 9.0 * self.alpha * self.alpha * t * t * t * t) * e;
        let mut r = Reference::set_point(SVector::zeros());
        for i in 0..N {
            let (b, c, w) = (self.b[i], self.c[i], self.omega[i]);
            let (sn, cs) = (math::sin(w * t), math::cos(w * t));
            let s0 = b + c * sn;
            let s1 = c * w * cs;
            let s2 = -c * w * w * sn;
            r.q[i] = s0 * f;
            r.qd[i] = s1 * f + s0 * f1;
            r.qdd[i] = s2 * f + 2.0 * s1 * f1 + s0 * f2;
        }
        r
    }
}

impl<const N: usize> Jerk<N> for SmoothSine<N> {
    fn jerk(&self, t: f64) -> SVector<f64, N> {
        SmoothSine::jerk(self, t)
    }
}

/// Rest-to-rest quintic from `start` (at `t0`) to `goal` (at `t0 + duration`), with zero
/// velocity and acceleration at both ends; constant before `t0` and after the end.
///
/// q_d = start + (goal − start)(10σ³ − 15σ⁴ + 6σ⁵), σ = (t − t0)/duration clamped to [0, 1].
/// A non-positive `duration` jumps to `goal` at `t0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quintic<const N: usize> {
    /// Position before the motion.
    pub start: SVector<f64, N>,
    /// Position after the motion.
    pub goal: SVector<f64, N>,
    /// Start time.
    pub t0: f64,
    /// Duration of the motion.
    pub duration: f64,
}

impl<const N: usize> Trajectory<N> for Quintic<N> {
    fn reference(&self, t: f64) -> Reference<N> {
        let d = self.goal - self.start;
        if self.duration.is_nan() || self.duration <= 0.0 {
            let q = if t < self.t0 { self.start } else { self.goal };
            return Reference::set_point(q);
        }
        let s = (t - self.t0) / self.duration;
        if s.is_nan() {
            return Reference {
                q: SVector::repeat(f64::NAN),
                qd: SVector::repeat(f64::NAN),
                qdd: SVector::repeat(f64::NAN),
            };
        }
        let s = s.clamp(0.0, 1.0);
        let (s2, s3) = (s * s, s * s * s);
        let p = s3 * (10.0 - 15.0 * s + 6.0 * s2);
        let v = 30.0 * s2 * (1.0 - 2.0 * s + s2) / self.duration;
        let a = 60.0 * s * (1.0 - 3.0 * s + 2.0 * s2) / (self.duration * self.duration);
        Reference {
            q: self.start + d * p,
            qd: d * v,
            qdd: d * a,
        }
    }
}
