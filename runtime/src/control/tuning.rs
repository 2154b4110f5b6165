//! Gain-tuning checks: the book's sufficient conditions, evaluated on given gains and
//! model bound constants, returned as structured verdicts with every number involved.
//!
//! Eigenvalues of gain matrices are those of their symmetric part. Non-finite gains give
//! NaN eigenvalues, and every inequality involving NaN reports `holds == false`.

use nalgebra::SMatrix;

use crate::linalg::symmetric_eigen_range;
use crate::math;

/// Model bound constants of Table 4.1 (plain numbers; generated code provides them as
/// `BOUNDS`). Only the fields a check uses need to be meaningful.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ModelBounds {
    /// λ_min{M}: lower bound of the smallest eigenvalue of M(q) over q.
    pub lambda_min_m: f64,
    /// λ_max{M}: upper bound of the largest eigenvalue of M(q) over q (the true maximum
    /// 0.3614 for the Pelican, Ex. 9.2/12.5 — not the coarser β = 0.7193).
    pub lambda_max_m: f64,
    /// k_M: ‖M(x)z − M(y)z‖ ≤ k_M ‖x − y‖ ‖z‖.
    pub k_m: f64,
    /// k'_M: ‖M(x) y‖ ≤ k'_M ‖y‖.
    pub k_prime_m: f64,
    /// k_C1: ‖C(q, x) y‖ ≤ k_C1 ‖x‖ ‖y‖.
    pub k_c1: f64,
    /// k_C2 of (4.5).
    pub k_c2: f64,
    /// k_g: ‖g(x) − g(y)‖ ≤ k_g ‖x − y‖.
    pub k_g: f64,
    /// k': ‖g(q)‖ ≤ k'.
    pub k_prime: f64,
}

/// One strict inequality `value > bound` with its verdict.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inequality {
    /// Left-hand side (typically an eigenvalue of a gain).
    pub value: f64,
    /// Right-hand side (the required bound).
    pub bound: f64,
    /// `value > bound` (false if either is NaN).
    pub holds: bool,
}

impl Inequality {
    /// The inequality `value > bound`.
    pub fn greater(value: f64, bound: f64) -> Self {
        Inequality {
            value,
            bound,
            holds: value > bound,
        }
    }

    /// `value − bound`: how much room is left (negative when violated).
    pub fn margin(&self) -> f64 {
        self.value - self.bound
    }
}

/// λ_min of the symmetric part of `m`.
pub fn lambda_min<const N: usize>(m: &SMatrix<f64, N, N>) -> f64 {
    symmetric_eigen_range(m).0
}

/// λ_max of the symmetric part of `m`.
pub fn lambda_max<const N: usize>(m: &SMatrix<f64, N, N>) -> f64 {
    symmetric_eigen_range(m).1
}

/// Verdict for PD-type regulators (PD without compensation, PD + g(q_d)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PdVerdict {
    /// λ_min{K_p} > 0.
    pub kp_positive: Inequality,
    /// λ_min{K_v} > 0.
    pub kv_positive: Inequality,
    /// λ_min{K_p} > k_g.
    pub kp_exceeds_kg: Inequality,
    /// All of the above.
    pub holds: bool,
}

fn pd_verdict<const N: usize>(
    kp: &SMatrix<f64, N, N>,
    kv: &SMatrix<f64, N, N>,
    k_g: f64,
) -> PdVerdict {
    let lkp = lambda_min(kp);
    let kp_positive = Inequality::greater(lkp, 0.0);
    let kv_positive = Inequality::greater(lambda_min(kv), 0.0);
    let kp_exceeds_kg = Inequality::greater(lkp, k_g);
    PdVerdict {
        kp_positive,
        kv_positive,
        kp_exceeds_kg,
        holds: kp_positive.holds && kv_positive.holds && kp_exceeds_kg.holds,
    }
}

/// PD without gravity compensation (§6.2): the equilibrium is unique if
/// λ_min{K_p} > k_g (solutions are bounded and q̇ → 0 for any K_p, K_v > 0).
pub fn pd_unique_equilibrium<const N: usize>(
    kp: &SMatrix<f64, N, N>,
    kv: &SMatrix<f64, N, N>,
    bounds: &ModelBounds,
) -> PdVerdict {
    pd_verdict(kp, kv, bounds.k_g)
}

/// PD with desired gravity compensation (§8.2–8.3): λ_min{K_p} > k_g gives a unique
/// equilibrium at the origin and global asymptotic stability.
pub fn pd_desired_gravity<const N: usize>(
    kp: &SMatrix<f64, N, N>,
    kv: &SMatrix<f64, N, N>,
    bounds: &ModelBounds,
) -> PdVerdict {
    pd_verdict(kp, kv, bounds.k_g)
}

/// Verdict of the PID tuning procedure (§9.4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidVerdict {
    /// Step 1: λ_min{K_i} > 0.
    pub ki_positive: Inequality,
    /// Step 2, (9.11): λ_min{K_p} > k_g.
    pub kp_exceeds_kg: Inequality,
    /// Step 3, (9.10): λ_min{K_v} > λ_max{K_i}/(λ_min{K_p} − k_g) · λ_max{M}²/λ_min{M}
    /// (the bound is +∞ when step 2 fails).
    pub kv_bound: Inequality,
    /// Radius (9.17) of the ball of validity,
    /// η = [λ_min{K_v}(λ_min{K_p} − k_g)/λ_max{K_i} − λ_max{M}]/k_C1 (NaN if k_C1 = 0,
    /// where the result is global).
    pub eta: f64,
    /// All three steps hold.
    pub holds: bool,
}

/// PID tuning (§9.4), local/semiglobal asymptotic stability of the set point.
pub fn pid<const N: usize>(
    kp: &SMatrix<f64, N, N>,
    kv: &SMatrix<f64, N, N>,
    ki: &SMatrix<f64, N, N>,
    bounds: &ModelBounds,
) -> PidVerdict {
    let (ki_min, ki_max) = symmetric_eigen_range(ki);
    let kp_min = lambda_min(kp);
    let kv_min = lambda_min(kv);
    let ki_positive = Inequality::greater(ki_min, 0.0);
    let kp_exceeds_kg = Inequality::greater(kp_min, bounds.k_g);
    let bound = if kp_exceeds_kg.holds {
        ki_max / (kp_min - bounds.k_g) * bounds.lambda_max_m * bounds.lambda_max_m
            / bounds.lambda_min_m
    } else {
        f64::INFINITY
    };
    let kv_bound = Inequality::greater(kv_min, bound);
    let eta = if bounds.k_c1 > 0.0 {
        (kv_min * (kp_min - bounds.k_g) / ki_max - bounds.lambda_max_m) / bounds.k_c1
    } else {
        f64::NAN
    };
    PidVerdict {
        ki_positive,
        kp_exceeds_kg,
        kv_bound,
        eta,
        holds: ki_positive.holds && kp_exceeds_kg.holds && kv_bound.holds,
    }
}

/// Norms of the desired trajectory used by the tracking checks.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrajectoryBounds {
    /// ‖q̇_d‖_M = sup_t ‖q̇_d(t)‖.
    pub qd_max: f64,
    /// ‖q̈_d‖_M = sup_t ‖q̈_d(t)‖.
    pub qdd_max: f64,
}

/// Verdict of the PD + feedforward tuning procedure (§12.2, L7259).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PdFeedforwardVerdict {
    /// s1 = k_g + k_M ‖q̈_d‖_M + k_C2 ‖q̇_d‖_M² (4.21).
    pub s1: f64,
    /// s2 = 2[k' + k'_M ‖q̈_d‖_M + k_C1 ‖q̇_d‖_M²] (4.22).
    pub s2: f64,
    /// k_h1 = k_C1 ‖q̇_d‖_M (4.25).
    pub k_h1: f64,
    /// k_h2 = s2 / tanh(s2/s1) (4.24).
    pub k_h2: f64,
    /// a = ½[λ_max{K_v} + k_C1 ‖q̇_d‖_M + k_h1].
    pub a: f64,
    /// b = λ_max{M} + √n k_C1.
    pub b: f64,
    /// (12.9): λ_min{K_p} > s1 (unique equilibrium).
    pub unique_equilibrium: Inequality,
    /// (12.11): λ_min{K_v} > k_h1 + γ b.
    pub kv_condition: Inequality,
    /// (12.12): λ_min{K_p} > (2γa + k_h2)²/(4γ[λ_min{K_v} − k_h1 − γb]) + k_h2
    /// (bound +∞ when (12.11) fails).
    pub kp_condition: Inequality,
    /// (12.13): λ_min{K_p} > γ² λ_max{M}² / λ_min{M}.
    pub kp_inertia_condition: Inequality,
    /// (12.11)–(12.13) all hold: GUAS for revolute joints with diagonal K_p.
    pub holds: bool,
}

/// PD plus feedforward (12.9), (12.11)–(12.13) for a given γ > 0 (α1 = α3 = α4 = 1,
/// α2 = √n).
pub fn pd_feedforward<const N: usize>(
    kp: &SMatrix<f64, N, N>,
    kv: &SMatrix<f64, N, N>,
    bounds: &ModelBounds,
    trajectory: &TrajectoryBounds,
    gamma: f64,
) -> PdFeedforwardVerdict {
    let qd = trajectory.qd_max;
    let qdd = trajectory.qdd_max;
    let s1 = bounds.k_g + bounds.k_m * qdd + bounds.k_c2 * qd * qd;
    let s2 = 2.0 * (bounds.k_prime + bounds.k_prime_m * qdd + bounds.k_c1 * qd * qd);
    let k_h1 = bounds.k_c1 * qd;
    let k_h2 = s2 / math::tanh(s2 / s1);
    let (kv_min, kv_max) = symmetric_eigen_range(kv);
    let kp_min = lambda_min(kp);
    let a = 0.5 * (kv_max + bounds.k_c1 * qd + k_h1);
    let b = bounds.lambda_max_m + math::sqrt(N as f64) * bounds.k_c1;
    let unique_equilibrium = Inequality::greater(kp_min, s1);
    let kv_condition = Inequality::greater(kv_min, k_h1 + gamma * b);
    let kp_bound = if kv_condition.holds {
        let num = 2.0 * gamma * a + k_h2;
        num * num / (4.0 * gamma * (kv_min - k_h1 - gamma * b)) + k_h2
    } else {
        f64::INFINITY
    };
    let kp_condition = Inequality::greater(kp_min, kp_bound);
    let kp_inertia_condition = Inequality::greater(
        kp_min,
        gamma * gamma * bounds.lambda_max_m * bounds.lambda_max_m / bounds.lambda_min_m,
    );
    PdFeedforwardVerdict {
        s1,
        s2,
        k_h1,
        k_h2,
        a,
        b,
        unique_equilibrium,
        kv_condition,
        kp_condition,
        kp_inertia_condition,
        holds: gamma > 0.0
            && kv_condition.holds
            && kp_condition.holds
            && kp_inertia_condition.holds,
    }
}

/// Verdict for P"D" control (Ch. 13).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilteredPdVerdict {
    /// K_p, K_v, A, B are all diagonal (the book's assumption).
    pub diagonal: bool,
    /// min diag(K_p) > 0.
    pub kp_positive: Inequality,
    /// min diag(K_v) > 0.
    pub kv_positive: Inequality,
    /// min a_i > 0.
    pub a_positive: Inequality,
    /// min b_i > 0.
    pub b_positive: Inequality,
    /// λ_min{K_p} > k_g, required only with desired gravity compensation
    /// (`None` for g(q)).
    pub kp_exceeds_kg: Option<Inequality>,
    /// Global asymptotic stability is guaranteed.
    pub holds: bool,
}

fn is_diagonal<const N: usize>(m: &SMatrix<f64, N, N>) -> bool {
    (0..N).all(|i| (0..N).all(|j| i == j || m[(i, j)] == 0.0))
}

fn min_entry<const N: usize>(v: &nalgebra::SVector<f64, N>) -> f64 {
    v.iter().fold(
        f64::INFINITY,
        |m, x| if x.is_nan() { f64::NAN } else { m.min(*x) },
    )
}

/// P"D" with g(q) (13.2): GAS for any diagonal positive definite K_p, K_v, A, B; with
/// g(q_d) (13.16) also λ_min{K_p} > k_g.
pub fn filtered_pd<const N: usize>(
    kp: &SMatrix<f64, N, N>,
    kv: &SMatrix<f64, N, N>,
    a: &nalgebra::SVector<f64, N>,
    b: &nalgebra::SVector<f64, N>,
    gravity: super::GravityCompensation,
    bounds: &ModelBounds,
) -> FilteredPdVerdict {
    let diagonal = is_diagonal(kp) && is_diagonal(kv);
    let kp_min = lambda_min(kp);
    let kp_positive = Inequality::greater(kp_min, 0.0);
    let kv_positive = Inequality::greater(lambda_min(kv), 0.0);
    let a_positive = Inequality::greater(min_entry(a), 0.0);
    let b_positive = Inequality::greater(min_entry(b), 0.0);
    let kp_exceeds_kg = match gravity {
        super::GravityCompensation::Measured => None,
        super::GravityCompensation::Desired => Some(Inequality::greater(kp_min, bounds.k_g)),
    };
    let holds = diagonal
        && kp_positive.holds
        && kv_positive.holds
        && a_positive.holds
        && b_positive.holds
        && kp_exceeds_kg.map_or(true, |c| c.holds);
    FilteredPdVerdict {
        diagonal,
        kp_positive,
        kv_positive,
        a_positive,
        b_positive,
        kp_exceeds_kg,
        holds,
    }
}

/// Verdict of the Ch. 15 design conditions for PD with adaptive desired gravity
/// compensation ([`AdaptiveGravity`](super::AdaptiveGravity)), with the auxiliary constants
/// ε₂ = 2ε₁/(ε₁ − 2) (15.12) and 2λ_min{K_p}/k_g > ε₁ > 2 (15.13). The constants
/// λ_Max{M}, k_C1 and k_g must hold uniformly over the parameter set Ω (§15.1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveGravityVerdict {
    /// C.1: λ_min{K_p} > k_g.
    pub c1: Inequality,
    /// (15.13), upper side: 2λ_min{K_p}/k_g > ε₁.
    pub eps1_upper: Inequality,
    /// (15.13), lower side: ε₁ > 2.
    pub eps1_lower: Inequality,
    /// ε₂ of (15.12).
    pub eps2: f64,
    /// C.2: √(2λ_min{K_p}/(ε₂ λ_Max{M})) > ε₀.
    pub c2: Inequality,
    /// C.3: 2λ_min{K_v}[λ_min{K_p} − k_g]/λ²_Max{K_v} > ε₀.
    pub c3: Inequality,
    /// C.4: λ_min{K_v}/(2[k_C1 + 2λ_Max{M}]) > ε₀.
    pub c4: Inequality,
    /// Every condition holds.
    pub holds: bool,
}

/// The Ch. 15 conditions C.1–C.4 and (15.12)–(15.13) for gains `kp`, `kv`, the adaptation
/// weight `eps0` and the auxiliary `eps1`, with λ_Max{M} = `b.lambda_max_m`, k_C1 = `b.k_c1`
/// and k_g = `b.k_g`. Ex. 15.2 (K_p = 30 I, K_v = diag(7, 3), ε₁ = 2.01, λ_Max 0.475, k_C1
/// 0.0862584, k_g 28.99017) gives C.2 0.56055, C.3 0.12367, C.4 1.44788.
pub fn adaptive_gravity<const N: usize>(
    kp: &SMatrix<f64, N, N>,
    kv: &SMatrix<f64, N, N>,
    eps0: f64,
    eps1: f64,
    b: &ModelBounds,
) -> AdaptiveGravityVerdict {
    let (kp_min, _) = symmetric_eigen_range(kp);
    let (kv_min, kv_max) = symmetric_eigen_range(kv);
    let eps2 = 2.0 * eps1 / (eps1 - 2.0);
    let c1 = Inequality::greater(kp_min, b.k_g);
    let eps1_upper = Inequality::greater(2.0 * kp_min / b.k_g, eps1);
    let eps1_lower = Inequality::greater(eps1, 2.0);
    let c2 = Inequality::greater(math::sqrt(2.0 * kp_min / (eps2 * b.lambda_max_m)), eps0);
    let c3 = Inequality::greater(2.0 * kv_min * (kp_min - b.k_g) / (kv_max * kv_max), eps0);
    let c4 = Inequality::greater(kv_min / (2.0 * (b.k_c1 + 2.0 * b.lambda_max_m)), eps0);
    let holds = [c1, eps1_upper, eps1_lower, c2, c3, c4]
        .iter()
        .all(|i| i.holds);
    AdaptiveGravityVerdict {
        c1,
        eps1_upper,
        eps1_lower,
        eps2,
        c2,
        c3,
        c4,
        holds,
    }
}
