//! The model trait that every generated robot module implements.

use nalgebra::{SMatrix, SVector};

/// What a generalized coordinate measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CoordinateKind {
    /// An angle in radians (revolute or continuous joint).
    Revolute,
    /// A displacement in metres (prismatic joint).
    Prismatic,
    /// Any other coordinate (for hand-written Lagrangian models).
    Generic,
}

/// Static description of one generalized coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coordinate {
    /// The name used in the robot description (joint name for URDF/DH models).
    pub name: &'static str,
    /// What the coordinate measures.
    pub kind: CoordinateKind,
    /// Closed interval `[lower, upper]` of admissible values, when the description gives one.
    pub limits: Option<(f64, f64)>,
    /// Whether an actuator acts on this coordinate (false for underactuated degrees of freedom).
    pub actuated: bool,
}

/// Joint-space dynamics of an Euler–Lagrange system with `N` generalized coordinates:
///
/// M(q) q̈ + C(q, q̇) q̇ + g(q) + f(q̇) = τ.
///
/// `C` is built from Christoffel symbols of the first kind, so Ṁ = C + Cᵀ and
/// ½Ṁ − C is skew-symmetric. Implementations are straight-line code: they neither
/// allocate nor panic, and non-finite inputs propagate as non-finite outputs.
pub trait Model<const N: usize> {
    /// The model's name (the description file's stem).
    const NAME: &'static str;
    /// The generalized coordinates, in the order of every vector and matrix index.
    const COORDINATES: [Coordinate; N];
    /// Certified bound constants of Properties 4.1–4.3, when the generator had them (stored
    /// beside the description by `eldyn bounds --write`, or derived at build time).
    const BOUNDS: Option<crate::Bounds> = None;
    /// Whether M(q) is symmetric (true for every Lagrangian model). Explicit-form models
    /// such as the actuator-scaled M̄ = K⁻¹M of a motor-driven arm may not be; forward
    /// dynamics then solves with LU instead of Cholesky.
    const SYMMETRIC_MASS: bool = true;

    /// Inertia matrix M(q), symmetric positive definite (positive definite symmetric part
    /// when [`Model::SYMMETRIC_MASS`] is false).
    fn mass_matrix(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N>;

    /// The `N` matrices C_k(q) of Property 4.2.4, with `(C_k)_ij = c_jik`, so that
    /// the k-th entry of C(q, x) y equals xᵀ C_k(q) y. Each C_k is symmetric.
    ///
    /// The provided implementation reads them off `N` evaluations of the Coriolis matrix,
    /// `(C_k)_ij = [C(q, e_i) e_j]_k`; generated models override it with straight-line code
    /// where that is smaller.
    fn christoffel(&self, q: &SVector<f64, N>) -> [SMatrix<f64, N, N>; N] {
        let mut out = [SMatrix::<f64, N, N>::zeros(); N];
        let mut e = SVector::<f64, N>::zeros();
        for i in 0..N {
            e.fill(0.0);
            e[i] = 1.0;
            let c = self.coriolis(q, &e);
            // Indices are below N by construction of the loops.
            for (k, ck) in out.iter_mut().enumerate() {
                for j in 0..N {
                    ck[(i, j)] = c[(k, j)];
                }
            }
        }
        out
    }

    /// Coriolis and centripetal matrix C(q, q̇), `C_kj = Σ_i c_ijk q̇_i`.
    fn coriolis(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, N, N>;

    /// Gravity vector g(q) = ∂U/∂q.
    fn gravity(&self, q: &SVector<f64, N>) -> SVector<f64, N>;

    /// The fused form τ(q, q̇, v, a) = M(q) a + C(q, q̇) v + g(q), without friction.
    ///
    /// Computed-torque, PD+ and Slotine–Li controllers evaluate this every step, so it is
    /// generated as one function that never forms the matrices.
    fn tau(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        v: &SVector<f64, N>,
        a: &SVector<f64, N>,
    ) -> SVector<f64, N>;

    /// Friction torque f(q̇) (viscous plus Coulomb), zero when the description has none.
    fn friction(&self, qd: &SVector<f64, N>) -> SVector<f64, N>;

    /// Inverse dynamics τ = M(q) q̈ + C(q, q̇) q̇ + g(q) + f(q̇).
    fn inverse_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.tau(q, qd, qd, qdd) + self.friction(qd)
    }

    /// The bias of forward dynamics, C(q, q̇) q̇ + g(q) + f(q̇): the inverse dynamics at
    /// q̈ = 0 (for generated tree models, their ordinary Newton–Euler pass).
    fn bias(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        self.inverse_dynamics(q, qd, &SVector::zeros())
    }

    /// M(q) and the bias [`Model::bias`] together, as forward dynamics needs them (generated
    /// tree models evaluate both in one pass that shares the kinematics).
    fn mass_and_bias(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        (self.mass_matrix(q), self.bias(q, qd))
    }

    /// Solves M x = b for x, `m` being this model's M(q) at some q.
    ///
    /// The provided implementation factorises `m` with [`Ldlt`](crate::Ldlt), or with
    /// [`Lu`](crate::Lu) when [`Model::SYMMETRIC_MASS`] is false. Generated models with a
    /// symmetric M override it with straight-line code for M = Lᵀ D L, pivots from the last
    /// coordinate to the first (the leaves of a tree first, Featherstone's LTDL), which
    /// skips the entries of M and L that are zero for every q (branches of a tree do not
    /// couple). Its results are those of [`Ldlt`](crate::Ldlt) on M with rows and columns
    /// reversed, bit for bit; a matrix with another sparsity pattern than M(q) is not solved
    /// correctly.
    ///
    /// Errors: [`DynamicsError::NotPositiveDefinite`](crate::DynamicsError) with the
    /// coordinate and value of the first pivot (in elimination order) that is ≤ 0 or not
    /// finite; [`DynamicsError::Singular`](crate::DynamicsError) from LU.
    fn solve_mass(
        &self,
        m: &SMatrix<f64, N, N>,
        b: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, crate::DynamicsError> {
        if Self::SYMMETRIC_MASS {
            Ok(crate::Ldlt::new(m)?.solve(b))
        } else {
            Ok(crate::Lu::new(m)?.solve(b))
        }
    }

    /// Kinetic energy ½ q̇ᵀ M(q) q̇.
    fn kinetic_energy(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> f64;

    /// Potential energy U(q).
    fn potential_energy(&self, q: &SVector<f64, N>) -> f64;
}

/// A shared reference to a model is a model, so controllers and simulators that own their
/// model can also be handed `&model`.
impl<M: Model<N> + ?Sized, const N: usize> Model<N> for &M {
    const NAME: &'static str = M::NAME;
    const COORDINATES: [Coordinate; N] = M::COORDINATES;
    const BOUNDS: Option<crate::Bounds> = M::BOUNDS;
    const SYMMETRIC_MASS: bool = M::SYMMETRIC_MASS;

    fn mass_matrix(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        (**self).mass_matrix(q)
    }
    fn christoffel(&self, q: &SVector<f64, N>) -> [SMatrix<f64, N, N>; N] {
        (**self).christoffel(q)
    }
    fn coriolis(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        (**self).coriolis(q, qd)
    }
    fn gravity(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        (**self).gravity(q)
    }
    fn tau(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        v: &SVector<f64, N>,
        a: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        (**self).tau(q, qd, v, a)
    }
    fn friction(&self, qd: &SVector<f64, N>) -> SVector<f64, N> {
        (**self).friction(qd)
    }
    fn inverse_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        (**self).inverse_dynamics(q, qd, qdd)
    }
    fn bias(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        (**self).bias(q, qd)
    }
    fn mass_and_bias(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        (**self).mass_and_bias(q, qd)
    }
    fn solve_mass(
        &self,
        m: &SMatrix<f64, N, N>,
        b: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, crate::DynamicsError> {
        (**self).solve_mass(m, b)
    }
    fn kinetic_energy(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> f64 {
        (**self).kinetic_energy(q, qd)
    }
    fn potential_energy(&self, q: &SVector<f64, N>) -> f64 {
        (**self).potential_energy(q)
    }
}
