//! Certified bounds of the model properties 4.1–4.4 of Kelly, Santibáñez and Loría,
//! *Control of Robot Manipulators in Joint Space* (2005), Chapter 4.
//!
//! [`compute_bounds`] computes, over a box of coordinates (the [`Domain`]):
//!
//! - the **textbook** constants of Table 4.1: β = n·max|Mᵢⱼ|, k_M = n²·max|∂Mᵢⱼ/∂qₖ|,
//!   k_C1 = n²·max|cᵢⱼₖ|, k_C2 = n³·max|∂cᵢⱼₖ/∂qₗ|, k_g = n·max|∂gᵢ/∂qⱼ|;
//! - **tight** constants, the smallest numbers for which the inequalities hold, bounded
//!   from the safe side: λmin{M} = inf λmin(M(q)), λmax{M} = sup λmax(M(q)),
//!   k'_M = sup‖M(q)‖₂, k_g = sup‖∂g/∂q‖₂, k' = sup‖g(q)‖₂, and for k_M, k_C1, k_C2 the
//!   supremum of the operator norm of the multilinear map behind the inequality:
//!   - k_M: (x, z) ↦ Σₖ xₖ ∂M/∂qₖ z, so ‖M(x)z − M(y)z‖ ≤ k_M‖x − y‖‖z‖ (4.2) by the
//!     mean value theorem along the segment from y to x;
//!   - k_C1: (x, y) ↦ C(q, x)y = Σᵢ xᵢ Γᵢ y with (Γᵢ)ₖⱼ = cᵢⱼₖ, so
//!     ‖C(q, x)y‖ ≤ k_C1‖x‖‖y‖;
//!   - k_C2: (d, z, w) ↦ Σₗ Σᵢ dₗ zᵢ ∂Γᵢ/∂qₗ w, so with
//!     C(x, z)w − C(y, v)w = [C(x, z) − C(y, z)]w + C(y, z − v)w inequality (4.5) holds;
//! - the **residual-dynamics** constants of Property 4.4 (eqs. 4.21–4.25) from the tight
//!   constants, when trajectory bounds are given.
//!
//! # How values are certified
//!
//! Every constant is a supremum of a function over a box (an infimum for λmin). It is
//! computed by deterministic best-first branch-and-bound: each box gets a certified upper
//! bound from enclosures of the quantities over the box (see below), and a sampled value
//! (the exact function value, computed in floating point, at the box midpoint; corners of
//! the root box are sampled too). A box
//! is bisected along the coordinate the function varies most along (sampled a quarter
//! width either side of the midpoint), among the sides at least a quarter as wide,
//! relative to the root, as the widest; face coordinates of the multilinear norms are
//! bisected widest first. `certified` is the largest bound left when the search stops,
//! `sampled` the best sampled value, so `sampled ≤ true value ≤ certified` (reversed for
//! λmin). The search stops when the gap is below the relative tolerance or after
//! [`BoundsOptions::max_boxes`] boxes; an unconverged search still returns a valid,
//! looser, certified value. The constants are independent searches and run in parallel.
//!
//! - Enclosures. When M is a trigonometric polynomial in its coordinates (every model of
//!   revolute joints), all inertial quantities — M, ∂M/∂q, the Christoffel symbols
//!   cᵢⱼₖ = ½(∂Mₖⱼ/∂qᵢ + ∂Mₖᵢ/∂qⱼ − ∂Mᵢⱼ/∂qₖ) and their derivatives — are enclosed through
//!   the exact Fourier coefficients of M ([`fourier`]), the derived ones by exact
//!   operations on those coefficients; likewise g and ∂g/∂q through those of g. Over a
//!   full period that is within a small factor of the true range where interval
//!   arithmetic on the expression graph is off by orders of magnitude for a 7-joint arm.
//!   Otherwise the graph is evaluated in outward-rounded interval arithmetic
//!   ([`interval`]). On boxes whose sides are all at most 1 wide, first-order affine forms
//!   of the graph ([`affine`]) are intersected in: they keep the dependence on each
//!   coordinate, so their overestimation shrinks with the square of the width.
//! - Eigenvalues of an interval matrix: with centre `Mc` and radius `R`,
//!   λmax(M) ≤ λmax(Mc) + ‖R‖₂ (Weyl), where λmax(Mc) is proven by an interval
//!   Cholesky factorisation of `μI − Mc` for `μ` slightly above the Jacobi estimate, and
//!   ‖R‖₂ ≤ min(‖R‖_F, √(‖R‖₁‖R‖∞)); symmetric for λmin.
//! - Spectral norm of an interval matrix: λmax of the Jordan–Wielandt matrix
//!   `[[0, C], [Cᵀ, 0]]` of the centre (proven as above) plus ‖R‖₂, and never above the
//!   Frobenius norm of the entry magnitudes.
//! - Norm of a multilinear map `(u₁,…,u_m) ↦ Σ_t (Π u_j[t_j]) A_t`: the unit sphere of each
//!   argument is covered by the faces `u_f = 1, u_j ∈ [−1, 1]` of the cube (sign symmetry
//!   halves the cube), with `x = u/‖u‖`; these face coordinates are extra dimensions of the
//!   branch-and-bound. Each box's bound is the smaller of `σmax(Σ_t (Π U_j[t_j]) A_t(Q)) /
//!   Π‖U_j‖_min` and √(Σ_t ‖A_t(Q)‖_F²), which converges to the exact operator norm.
//!
//! λmin{M} of a tree of revolute and prismatic joints also has a bound that holds at every
//! configuration, from the bodies' masses, rotational inertias and joint geometry alone
//! ([`floor`]); at the
//! description's parameter values the larger of it and the search's bound is reported. A
//! coordinate that moves no mass makes λmin{M} exactly 0, without a search.
//!
//! # Domain
//!
//! Values hold for q in the domain box reported in [`Bounds::domain`]. With
//! [`Domain::Full`] a revolute coordinate ranges over one period [−π, π]: the bounds are
//! global when the model is 2π-periodic in that coordinate (as models built from `sin` and
//! `cos` of joint angles are); for other dependencies they hold over [−π, π] only.
//! Prismatic and generic coordinates use their limits; a quantity that depends on such a
//! coordinate without limits is [`Value::Unbounded`], but for λmin{M} of a tree, which
//! [`floor`] bounds at every q (sampled then at the middle of the domain, 0 along a
//! coordinate without limits). A quantity that does not depend on a
//! coordinate ignores it (so an unlimited coordinate is harmless there).
//!
//! # Parameters
//!
//! By default the constants hold at the description's parameter values. With
//! [`BoundsOptions::parameters`] they hold uniformly over a box of parameter values as
//! well, the set Ω that the adaptive laws of Ch. 15 and 16 need (λ_Max{M}, k_C1 and k_g
//! for every θ ∈ Ω): each ranging parameter a quantity depends on is one more dimension
//! of its branch-and-bound, bisected like a coordinate. The trigonometric forms are then
//! not used (they are exact in the coordinates at fixed parameter values); the graph's
//! interval and affine enclosures are, which is tight for small models and looser for
//! long chains. Trees built from URDF have no named parameters.
//!
//! # Graph
//!
//! ∂cᵢⱼₖ/∂qₗ and ∂gᵢ/∂qⱼ need [`Graph::diff`](crate::expr::Graph::diff), which appends nodes; [`compute_bounds`]
//! clones the model's graph and differentiates in the clone, so the [`Model`] and the
//! [`Dynamics`] are left untouched.

pub mod affine;
mod constants;
mod driver;
pub mod floor;
pub mod fourier;
pub mod interval;
pub mod linalg;
mod objectives;
mod options;
mod report;
mod residual;
mod search;
mod table;
mod trig;

pub use constants::{
    Bounds, Residual, ResidualBounds, SearchStats, TextbookBounds, TightBounds, Value,
};
pub use driver::compute_bounds_with_progress;
pub use interval::{eval_intervals, next_down, next_up, Interval, IntervalEvaluator};
pub use options::{domain_box, BoundsOptions, Domain, Method, ParameterRange};
pub use residual::residual;

use crate::model::{Dynamics, Model};

/// Computes all bounds of `model` (with `dynamics` from [`Model::dynamics`]); see the
/// module documentation. Deterministic: the work is limited by box counts only
/// ([`BoundsOptions::max_boxes`] per constant). The model's graph is cloned to
/// differentiate the Christoffel symbols and g, so `model` and `dynamics` are not changed.
///
/// A model in explicit form (`Model::explicit_coriolis`) gives C, and may give a
/// non-symmetric M (the actuator-scale M̄ = K⁻¹M of Moreno-Valenzuela et al.). Its
/// constants are those of the given matrices: cᵢⱼₖ = ∂C_kj/∂q̇ᵢ, k_M of ∂M/∂q, λmin and
/// λmax of the symmetric part M* = (M + Mᵀ)/2 (their (10): xᵀMx = xᵀM*x), and
/// k'_M = sup‖M(q)‖₂ as a search of its own. The build does not emit them as
/// `Model::BOUNDS` (the runtime's tuning checks assume the textbook's symmetric M).
pub fn compute_bounds(model: &Model, dynamics: &Dynamics, options: &BoundsOptions) -> Bounds {
    compute_bounds_with_progress(model, dynamics, options, &mut |_, _| {})
}

/// The smallest eigenvalue of M the search sampled, when it shows that M(q) is not
/// positive definite somewhere in the domain (Property 4.1 fails); `None` otherwise.
///
/// For a model written as a Lagrangian, any sampled λmin ≤ 0 is such a configuration (the
/// loader rejects the same at the configurations it samples). The M of a tree is positive
/// semidefinite by construction, so there only a value below round-off counts
/// (−1e-12 of λmax): a tree whose M is singular at some configuration, or which has a
/// coordinate that moves no mass (λmin exactly 0, with a warning of its own), is not
/// indefinite. Over parameter ranges (`--param`) that let a mass change sign, it is.
pub fn indefinite_lambda_min(model: &Model, bounds: &Bounds) -> Option<f64> {
    let l = bounds.tight.lambda_min.sampled()?;
    let indefinite = if model.tree.is_some() {
        let scale = bounds.tight.lambda_max.sampled().map_or(1.0, f64::abs);
        l < -1e-12 * scale
    } else {
        l <= 0.0
    };
    indefinite.then_some(l)
}

#[cfg(test)]
mod tests {
    use super::objectives::Ctx;
    use super::table::{derivative_graph, jobs};
    use super::trig::attach_trigonometric_forms;
    use super::*;
    use crate::expr::Evaluator;
    use crate::model::CoordinateKind;

    /// The trigonometric forms attached to every search contain, at random points, the
    /// values of the graph outputs the search is about: the derived Christoffel symbols
    /// and derivatives agree with the model's own, entry by entry and in each layout.
    #[test]
    fn derived_trigonometric_forms_match_the_graph() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/descriptions");
        for file in [
            "pelican.toml",
            "gripper_arm.urdf",
            "boom_crane.toml",
            "puma560.dh.toml",
        ] {
            let mut model = crate::load(&dir.join(file), file).expect("load");
            let dynamics = model.dynamics();
            let (graph, derivatives) = derivative_graph(&model, &dynamics);
            let var_pt = graph.default_assignment();
            let ctx = Ctx {
                graph: &graph,
                model: &model,
                domain: domain_box(&model, Domain::Full),
                var_box: var_pt.iter().map(|&x| Interval::point(x)).collect(),
                var_pt: var_pt.clone(),
                parameters: Vec::new(),
            };
            let mut jobs = jobs(&model, &dynamics, &derivatives, &BoundsOptions::default());
            attach_trigonometric_forms(&ctx, &dynamics, &mut jobs);
            let mut state = 0x5eed_u64;
            let mut uniform = || {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((state >> 11) as f64 / (1u64 << 53) as f64) * 6.0 - 3.0
            };
            let revolute = model
                .coordinates
                .iter()
                .all(|c| c.kind == CoordinateKind::Revolute);
            for job in jobs.iter().filter(|j| !j.skip) {
                let Some(mut forms) = job.trig.clone() else {
                    // A prismatic joint makes M polynomial, not trigonometric, in it.
                    assert!(!revolute, "{file}: {} has no trigonometric forms", job.name);
                    continue;
                };
                let mut pe = Evaluator::new(&graph, &job.outputs);
                let mut out = Vec::new();
                for _ in 0..10 {
                    let mut p = var_pt.clone();
                    let mut b = Vec::new();
                    for &c in forms.coords() {
                        p[c] = uniform();
                        b.push(Interval::point(p[c]));
                    }
                    forms.eval_into(&b, &mut out);
                    let exact = pe.eval(&graph, &p);
                    for (k, (e, x)) in out.iter().zip(&exact).enumerate() {
                        let tol = 1e-9 * (1.0 + x.abs());
                        assert!(
                            e.lo - tol <= *x && *x <= e.hi + tol && e.hi - e.lo < 1e-6,
                            "{file} {} output {k}: {x} vs {e:?}",
                            job.name
                        );
                    }
                }
            }
        }
    }
}
