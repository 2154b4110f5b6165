//! The conditions of Roy & Baldi's analysis (§3–§4) for a law with one unactuated
//! coordinate (U = 1, as the boom crane of §5), evaluated with numbers.
//!
//! - (16): K₁ = HΛΓ_u > 0 and K₂ = HΛΥ_u > 0 (scalars for U = 1, H a 1 × A row);
//! - (18): A = [0 1; −K₁ −K₂] Hurwitz (largest real part of its eigenvalues < 0);
//! - after (19): P > 0 solving AᵀP + PA = −Q (solved in closed form for 2 × 2);
//! - Assumption 2: M_au(q) full rank, i.e. ‖M_au(q)‖ > 0 for U = 1, on the states seen;
//! - Assumption 3 (9): ‖b b̂⁻¹ − I‖ ≤ E < 1 on the states seen (b from the plant's M,
//!   b̂ from the law's nominal M̂; spectral norm by power iteration);
//! - after (21e): ‖PBg‖ ≤ E₁ on the states seen, g = M_uu⁻¹M_auᵀM_s⁻¹b̂⁻¹ of (15), B = [0 1]ᵀ
//!   (PBg is rank one, so ‖PBg‖ = ‖PB‖‖g‖);
//! - (21e): γ₂ ≥ γ₁ and β > 1 + E₁/(1 − E).
//!
//! Assumptions 2–3 and the E₁ bound are statements for all q; [`AlongRun`] evaluates them
//! on the configurations it is shown (e.g. every logged state of a simulation), which can
//! refute them but not prove them.

use nalgebra::{Matrix2, SMatrix, SVector, Vector2};

use super::Arc;
use crate::math;
use crate::model::Model;
use crate::underactuated::UnderactuatedError;

/// One condition with its two sides.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Verdict {
    /// Short identifier.
    pub name: &'static str,
    /// The inequality checked, `lhs ⋚ rhs`, with the paper's equation.
    pub inequality: &'static str,
    /// Its left-hand side.
    pub lhs: f64,
    /// Its right-hand side.
    pub rhs: f64,
    /// Whether it holds.
    pub holds: bool,
}

/// The solution P of AᵀP + PA = −Q for A = [0 1; −k₁ −k₂] and symmetric Q.
pub fn lyapunov_companion(k1: f64, k2: f64, q: &Matrix2<f64>) -> Matrix2<f64> {
    // Entries (1,1), (1,2), (2,2) of AᵀP + PA + Q = 0:
    // −2k₁p₁₂ + q₁₁ = 0, p₁₁ − k₂p₁₂ − k₁p₂₂ + q₁₂ = 0, 2(p₁₂ − k₂p₂₂) + q₂₂ = 0.
    let p12 = q[(0, 0)] / (2.0 * k1);
    let p22 = (p12 + 0.5 * q[(1, 1)]) / k2;
    let p11 = -q[(0, 1)] + k2 * p12 + k1 * p22;
    Matrix2::new(p11, p12, p12, p22)
}

/// Extremes of Assumptions 2–3 and of ‖PBg‖ over the configurations observed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlongRun {
    /// PB, B = [0 1]ᵀ.
    pub pb: Vector2<f64>,
    /// Smallest ‖M_au(q)‖ seen (Assumption 2).
    pub min_m_au: f64,
    /// Largest ‖b b̂⁻¹ − I‖ seen (Assumption 3).
    pub max_b_mismatch: f64,
    /// Largest ‖PBg‖ seen.
    pub max_pbg: f64,
    /// Configurations observed.
    pub count: usize,
}

/// Spectral norm of a square matrix by 100 power iterations on XᵀX (from below).
fn spectral_norm<const A: usize>(x: &SMatrix<f64, A, A>) -> f64 {
    let xtx = x.transpose() * x;
    let mut v = SVector::<f64, A>::from_element(1.0);
    let mut lambda = 0.0;
    for k in 0..100 {
        // A start vector orthogonal to the top singular vector is perturbed once.
        if k == 50 && A > 1 {
            v[0] += 0.5;
        }
        let w = xtx * v;
        let n = w.norm();
        if !(n.is_finite() && n > 0.0) {
            return if n == 0.0 { 0.0 } else { f64::NAN };
        }
        lambda = n / v.norm();
        v = w / n;
    }
    math::sqrt(lambda)
}

impl AlongRun {
    /// A tracker for the law whose analysis uses `p` (the solution of the Lyapunov
    /// equation after (19)).
    pub fn new(p: &Matrix2<f64>) -> Self {
        AlongRun {
            pb: p * Vector2::new(0.0, 1.0),
            min_m_au: f64::INFINITY,
            max_b_mismatch: 0.0,
            max_pbg: 0.0,
            count: 0,
        }
    }

    /// Evaluates the three quantities at `q` with the plant's true model `plant` and the
    /// law's nominal model.
    pub fn observe<Nom: Model<N>, Plant: Model<N>, const N: usize, const A: usize>(
        &mut self,
        arc: &Arc<Nom, N, A, 1>,
        plant: &Plant,
        q: &SVector<f64, N>,
    ) -> Result<(), UnderactuatedError> {
        let g = arc.gains();
        let p = arc.partition();
        let true_blocks = p.blocks(&plant.mass_matrix(q));
        let b = true_blocks.input_gain(&g.upsilon_a, &g.upsilon_u)?;
        let b_hat = p
            .blocks(&arc.nominal().mass_matrix(q))
            .input_gain(&g.upsilon_a, &g.upsilon_u)?;
        let mismatch = spectral_norm(&(b.b * b_hat.b_inv - SMatrix::<f64, A, A>::identity()));
        let coupling = true_blocks.coupling()?;
        let ms_inv = crate::underactuated::inverse(&b.schur, crate::underactuated::Block::Schur)?;
        let gv = coupling * ms_inv * b_hat.b_inv;
        self.min_m_au = self.min_m_au.min(true_blocks.au.norm());
        self.max_b_mismatch = self.max_b_mismatch.max(mismatch);
        self.max_pbg = self.max_pbg.max(self.pb.norm() * gv.norm());
        self.count += 1;
        Ok(())
    }
}

/// The nine verdicts for the law `arc` with the row `h` of (16), Q of the Lyapunov
/// equation, the constant `e1` of (21e) and the extremes `along` observed on a run.
pub fn check<Nom: Model<N>, const N: usize, const A: usize>(
    arc: &Arc<Nom, N, A, 1>,
    h: &SMatrix<f64, 1, A>,
    q: &Matrix2<f64>,
    e1: f64,
    along: &AlongRun,
) -> [Verdict; 9] {
    let g = arc.gains();
    let k1 = (h * g.lambda * g.gamma_u)[(0, 0)];
    let k2 = (h * g.lambda * g.upsilon_u)[(0, 0)];
    // Eigenvalues of A: (−k₂ ± √(k₂² − 4k₁))/2.
    let disc = k2 * k2 - 4.0 * k1;
    let max_re = if disc >= 0.0 {
        0.5 * (-k2 + math::sqrt(disc))
    } else {
        -0.5 * k2
    };
    let p = lyapunov_companion(k1, k2, q);
    let (tr, det) = (p.trace(), p.determinant());
    let lmin_p = 0.5 * (tr - math::sqrt((tr * tr - 4.0 * det).max(0.0)));
    let beta_rhs = 1.0 + e1 / (1.0 - g.e);
    let v = |name, inequality, lhs: f64, rhs: f64, holds: bool| Verdict {
        name,
        inequality,
        lhs,
        rhs,
        holds: holds && lhs.is_finite() && rhs.is_finite(),
    };
    [
        v(
            "k1_positive",
            "K1 = H Lambda Gamma_u > 0 (16)",
            k1,
            0.0,
            k1 > 0.0,
        ),
        v(
            "k2_positive",
            "K2 = H Lambda Upsilon_u > 0 (16)",
            k2,
            0.0,
            k2 > 0.0,
        ),
        v(
            "a_hurwitz",
            "max Re eig(A) < 0 (18)",
            max_re,
            0.0,
            max_re < 0.0,
        ),
        v(
            "p_positive",
            "lambda_min(P) > 0, A^T P + P A = -Q (after (19))",
            lmin_p,
            0.0,
            lmin_p > 0.0,
        ),
        v(
            "assumption2",
            "min ||M_au(q)|| > 0 on the run (Assumption 2)",
            along.min_m_au,
            0.0,
            along.count > 0 && along.min_m_au > 0.0,
        ),
        v(
            "assumption3",
            "max ||b b_hat^-1 - I|| <= E < 1 on the run (9)",
            along.max_b_mismatch,
            g.e,
            along.count > 0 && along.max_b_mismatch <= g.e && g.e < 1.0,
        ),
        v(
            "e1_bound",
            "max ||P B g|| <= E1 on the run (after (21e))",
            along.max_pbg,
            e1,
            along.count > 0 && along.max_pbg <= e1,
        ),
        v(
            "beta",
            "beta > 1 + E1/(1 - E) (21e)",
            g.beta,
            beta_rhs,
            g.beta > beta_rhs,
        ),
        v(
            "gamma2_ge_gamma1",
            "gamma2 >= gamma1 (21e)",
            g.gamma2,
            g.gamma1,
            g.gamma2 >= g.gamma1,
        ),
    ]
}
