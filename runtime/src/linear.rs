//! Linear parameterization (Property 14.1 of Kelly, Santibáñez & Loría): the dynamics as a
//! regressor times a parameter vector θ plus a nominal part,
//!
//!   M(q)u + C(q, w)v + g(q) = Φ(q, u, v, w) θ + κ(q, u, v, w)            (14.4)
//!
//! Generated modules implement [`LinearModel`] for the parameters their description names
//! as unknown, reduced to base (identifiable) parameters. The provided methods evaluate
//! the model at a run-time estimate θ̂ (certainty equivalence), and [`Parametric`] turns a
//! model and any θ into a plant that [`crate::forward_dynamics`] and the simulator accept.

use nalgebra::{SMatrix, SVector};

use crate::model::{Coordinate, Model};

/// One base parameter: its name (`theta<i>`), its formula in the description's
/// parameters, and its value from the description.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parameter {
    /// `theta1`, `theta2`, … in the order of θ.
    pub name: &'static str,
    /// The combination of description parameters it stands for, e.g. `lc2^2*m2 + I2`.
    pub formula: &'static str,
    /// Its value for the description's parameters.
    pub value: f64,
}

/// A model that is linear in `P` base parameters θ.
///
/// Friction is not part of Φ (14.4); it has its own regressor, and Y(q, q̇, q̈) =
/// Φ(q, q̈, q̇, q̇) + Φ_f(q̇) is the regressor of the whole inverse dynamics
/// M q̈ + C q̇ + g + f(q̇) = Y θ + κ_Y. Every function is straight-line generated code that
/// neither allocates nor panics.
pub trait LinearModel<const N: usize, const P: usize>: Model<N> {
    /// The base parameters, in the order of θ.
    const PARAMETERS: [Parameter; P];
    /// What the description treats as unknown (parameter names, or link names of a tree).
    const UNKNOWN: &'static [&'static str];

    /// Φ(q, u, v, w) of (14.4).
    fn phi(
        &self,
        q: &SVector<f64, N>,
        u: &SVector<f64, N>,
        v: &SVector<f64, N>,
        w: &SVector<f64, N>,
    ) -> SMatrix<f64, N, P>;
    /// κ(q, u, v, w) = M₀(q)u + C₀(q, w)v + g₀(q), the part that does not depend on θ.
    fn kappa(
        &self,
        q: &SVector<f64, N>,
        u: &SVector<f64, N>,
        v: &SVector<f64, N>,
        w: &SVector<f64, N>,
    ) -> SVector<f64, N>;
    /// Y(q, q̇, q̈) (14.5), friction columns included.
    fn regressor(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
    ) -> SMatrix<f64, N, P>;
    /// κ_Y(q, q̇, q̈) = κ(q, q̈, q̇, q̇) + f₀(q̇).
    fn regressor_nominal(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
    ) -> SVector<f64, N>;
    /// Φ_g(q) = Φ(q, 0, 0, 0) (15.5).
    fn gravity_regressor(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, P>;
    /// g₀(q).
    fn gravity_nominal(&self, q: &SVector<f64, N>) -> SVector<f64, N>;
    /// Φ_f(q̇): f(q̇) = Φ_f θ + f₀(q̇).
    fn friction_regressor(&self, qd: &SVector<f64, N>) -> SMatrix<f64, N, P>;
    /// f₀(q̇).
    fn friction_nominal(&self, qd: &SVector<f64, N>) -> SVector<f64, N>;

    /// θ of the description.
    fn theta(&self) -> SVector<f64, P> {
        SVector::from_fn(|i, _| Self::PARAMETERS[i].value)
    }

    /// g(q, θ) = Φ_g(q) θ + g₀(q).
    fn gravity_theta(&self, q: &SVector<f64, N>, theta: &SVector<f64, P>) -> SVector<f64, N> {
        self.gravity_regressor(q) * theta + self.gravity_nominal(q)
    }

    /// τ(q, q̇, v, a, θ) = M(q, θ)a + C(q, q̇, θ)v + g(q, θ) = Φ(q, a, v, q̇)θ + κ.
    fn tau_theta(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        v: &SVector<f64, N>,
        a: &SVector<f64, N>,
        theta: &SVector<f64, P>,
    ) -> SVector<f64, N> {
        self.phi(q, a, v, qd) * theta + self.kappa(q, a, v, qd)
    }

    /// M(q, θ), column j from Φ(q, e_j, 0, 0) (N evaluations of Φ).
    fn mass_matrix_theta(
        &self,
        q: &SVector<f64, N>,
        theta: &SVector<f64, P>,
    ) -> SMatrix<f64, N, N> {
        let zero = SVector::<f64, N>::zeros();
        let g = self.gravity_theta(q, theta);
        let mut m = SMatrix::<f64, N, N>::zeros();
        let mut e = zero;
        for j in 0..N {
            e.fill(0.0);
            e[j] = 1.0;
            let col = self.tau_theta(q, &zero, &zero, &e, theta) - g;
            m.set_column(j, &col);
        }
        m
    }

    /// C(q, w, θ), column j from Φ(q, 0, e_j, w) (N evaluations of Φ).
    fn coriolis_theta(
        &self,
        q: &SVector<f64, N>,
        w: &SVector<f64, N>,
        theta: &SVector<f64, P>,
    ) -> SMatrix<f64, N, N> {
        let zero = SVector::<f64, N>::zeros();
        let g = self.gravity_theta(q, theta);
        let mut c = SMatrix::<f64, N, N>::zeros();
        let mut e = zero;
        for j in 0..N {
            e.fill(0.0);
            e[j] = 1.0;
            let col = self.tau_theta(q, w, &e, &zero, theta) - g;
            c.set_column(j, &col);
        }
        c
    }

    /// f(q̇, θ) = Φ_f(q̇)θ + f₀(q̇).
    fn friction_theta(&self, qd: &SVector<f64, N>, theta: &SVector<f64, P>) -> SVector<f64, N> {
        self.friction_regressor(qd) * theta + self.friction_nominal(qd)
    }

    /// M(q, θ)q̈ + C(q, q̇, θ)q̇ + g(q, θ) + f(q̇, θ) = Y(q, q̇, q̈)θ + κ_Y.
    fn inverse_dynamics_theta(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
        theta: &SVector<f64, P>,
    ) -> SVector<f64, N> {
        self.regressor(q, qd, qdd) * theta + self.regressor_nominal(q, qd, qdd)
    }
}

/// A [`LinearModel`] evaluated at a given θ: a plant "Y(q, q̇, q̈)θ + κ_Y = τ" for any θ,
/// usable wherever a [`Model`] is (forward dynamics, RK4, closed-loop simulation).
///
/// Its potential energy is not defined by the regressor and is NaN; its kinetic energy is
/// ½ q̇ᵀ M(q, θ) q̇. It carries no bound constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parametric<M, const P: usize> {
    /// The model whose regressor is used.
    pub model: M,
    /// The parameter vector.
    pub theta: SVector<f64, P>,
}

impl<M, const P: usize> Parametric<M, P> {
    /// `model` at parameters `theta`.
    pub fn new(model: M, theta: SVector<f64, P>) -> Self {
        Parametric { model, theta }
    }
}

impl<M: LinearModel<N, P>, const N: usize, const P: usize> Model<N> for Parametric<M, P> {
    const NAME: &'static str = M::NAME;
    const COORDINATES: [Coordinate; N] = M::COORDINATES;
    const SYMMETRIC_MASS: bool = M::SYMMETRIC_MASS;

    fn mass_matrix(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.model.mass_matrix_theta(q, &self.theta)
    }
    fn coriolis(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.model.coriolis_theta(q, qd, &self.theta)
    }
    fn gravity(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        self.model.gravity_theta(q, &self.theta)
    }
    fn tau(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        v: &SVector<f64, N>,
        a: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.model.tau_theta(q, qd, v, a, &self.theta)
    }
    fn friction(&self, qd: &SVector<f64, N>) -> SVector<f64, N> {
        self.model.friction_theta(qd, &self.theta)
    }
    fn kinetic_energy(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> f64 {
        0.5 * qd.dot(&(self.mass_matrix(q) * qd))
    }
    fn potential_energy(&self, _q: &SVector<f64, N>) -> f64 {
        f64::NAN
    }
}
