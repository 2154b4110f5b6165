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
//! # Domain
//!
//! Values hold for q in the domain box reported in [`Bounds::domain`]. With
//! [`Domain::Full`] a revolute coordinate ranges over one period [−π, π]: the bounds are
//! global when the model is 2π-periodic in that coordinate (as models built from `sin` and
//! `cos` of joint angles are); for other dependencies they hold over [−π, π] only.
//! Prismatic and generic coordinates use their limits; a quantity that depends on such a
//! coordinate without limits is [`Value::Unbounded`]. A quantity that does not depend on a
//! coordinate ignores it (so an unlimited coordinate is harmless there).
//!
//! # Graph
//!
//! ∂cᵢⱼₖ/∂qₗ and ∂gᵢ/∂qⱼ need [`Graph::diff`], which appends nodes; [`compute_bounds`]
//! clones the model's graph and differentiates in the clone, so the [`Model`] and the
//! [`Dynamics`] are left untouched.

pub mod affine;
pub mod fourier;
pub mod interval;
pub mod linalg;
mod search;

pub use interval::{eval_intervals, next_down, next_up, Interval, IntervalEvaluator};

use crate::expr::{Evaluator, Graph, NodeId};
use crate::model::{CoordinateKind, Dynamics, Model};
use affine::AffineEvaluator;
use fourier::{TrigForms, TrigPoly};
use search::{maximize, Objective, SearchLimits};
use std::f64::consts::PI;

/// Which coordinate box the bounds are computed over.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Domain {
    /// Revolute coordinates over one full period [−π, π] (joint limits ignored);
    /// prismatic and generic coordinates over their limits.
    Full,
    /// Revolute coordinates over their joint limits when given ([−π, π] otherwise);
    /// prismatic and generic coordinates over their limits.
    Limits,
}

/// Options of [`compute_bounds`].
#[derive(Clone, Debug, PartialEq)]
pub struct BoundsOptions {
    /// The coordinate box.
    pub domain: Domain,
    /// ‖q̇_d‖_M, the bound of the desired velocity norm (Property 4.4).
    pub qd_max: Option<f64>,
    /// ‖q̈_d‖_M, the bound of the desired acceleration norm (Property 4.4).
    pub qdd_max: Option<f64>,
    /// Work limit: maximum number of boxes evaluated per constant (each box costs one
    /// interval evaluation and one point evaluation).
    pub max_boxes: usize,
    /// Relative gap `(certified − sampled)/certified` at which a textbook search stops.
    pub textbook_tol: f64,
    /// Relative gap at which a tight search stops.
    pub tight_tol: f64,
    /// Which constants to compute; the others are reported as not computed.
    pub method: Method,
}

/// Which of the two sets of constants [`compute_bounds`] computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Method {
    /// Both sets.
    #[default]
    Both,
    /// Only the formulas of Table 4.1.
    Textbook,
    /// Only the tight constants (and the residual constants, which need them).
    Tight,
}

impl Method {
    /// Whether the search named `name` (`"textbook.…"` or `"tight.…"`) is computed.
    fn wants(self, name: &str) -> bool {
        match self {
            Method::Both => true,
            Method::Textbook => name.starts_with("textbook."),
            Method::Tight => name.starts_with("tight."),
        }
    }
}

impl Default for BoundsOptions {
    fn default() -> Self {
        BoundsOptions {
            domain: Domain::Full,
            qd_max: None,
            qdd_max: None,
            max_boxes: 20_000,
            textbook_tol: 1e-7,
            tight_tol: 1e-3,
            method: Method::Both,
        }
    }
}

/// One bound.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A certified bound (an upper bound; a lower bound for λmin) and the best value found
    /// at evaluated points, which lies on the other side of the true value.
    Certified {
        /// The certified bound.
        certified: f64,
        /// The sampled value.
        sampled: f64,
    },
    /// No finite bound exists or could be proven; the reason says why.
    Unbounded(String),
}

impl Value {
    /// The certified bound, if any.
    pub fn certified(&self) -> Option<f64> {
        match self {
            Value::Certified { certified, .. } => Some(*certified),
            Value::Unbounded(_) => None,
        }
    }

    /// The sampled value, if any.
    pub fn sampled(&self) -> Option<f64> {
        match self {
            Value::Certified { sampled, .. } => Some(*sampled),
            Value::Unbounded(_) => None,
        }
    }

    /// Whether the value is [`Value::Unbounded`].
    pub fn is_unbounded(&self) -> bool {
        matches!(self, Value::Unbounded(_))
    }

    fn to_json(&self) -> String {
        match self {
            Value::Certified { certified, sampled } => format!(
                "{{\"certified\":{},\"sampled\":{}}}",
                json_number(*certified),
                json_number(*sampled)
            ),
            Value::Unbounded(reason) => format!("{{\"unbounded\":{}}}", json_string(reason)),
        }
    }
}

/// The constants of Table 4.1.
#[derive(Clone, Debug, PartialEq)]
pub struct TextbookBounds {
    /// β = n·max|Mᵢⱼ| (Property 4.1.2).
    pub beta: Value,
    /// k_M = n²·max|∂Mᵢⱼ/∂qₖ| (4.3).
    pub k_m: Value,
    /// k_C1 = n²·max|cᵢⱼₖ| (4.8).
    pub k_c1: Value,
    /// k_C2 = n³·max|∂cᵢⱼₖ/∂qₗ|.
    pub k_c2: Value,
    /// k_g = n·max|∂gᵢ/∂qⱼ| (4.11).
    pub k_g: Value,
}

/// The smallest constants for which the inequalities of Properties 4.1–4.3 hold, bounded
/// from the safe side (see the module documentation for the exact definitions).
#[derive(Clone, Debug, PartialEq)]
pub struct TightBounds {
    /// inf λmin(M(q)); `certified` is a lower bound, `sampled ≥ certified`.
    pub lambda_min: Value,
    /// sup λmax(M(q)).
    pub lambda_max: Value,
    /// sup of the norm of (x, z) ↦ Σₖ xₖ ∂M/∂qₖ z: ‖M(x)z − M(y)z‖ ≤ k_M‖x − y‖‖z‖.
    pub k_m: Value,
    /// sup‖M(q)‖₂: ‖M(x)y‖ ≤ k'_M‖y‖.
    pub k_m_prime: Value,
    /// sup of the norm of (x, y) ↦ C(q, x)y.
    pub k_c1: Value,
    /// sup of the norm of (d, z, w) ↦ Σₗ dₗ ∂(C(q, z)w)/∂qₗ, for inequality (4.5).
    pub k_c2: Value,
    /// sup‖∂g/∂q‖₂: ‖g(x) − g(y)‖ ≤ k_g‖x − y‖.
    pub k_g: Value,
    /// sup‖g(q)‖₂.
    pub k_prime: Value,
}

/// The residual-dynamics constants of Property 4.4 as certified values.
#[derive(Clone, Debug, PartialEq)]
pub struct ResidualBounds {
    /// s1 = k_g + k_M‖q̈_d‖ + k_C2‖q̇_d‖² (4.21).
    pub s1: Value,
    /// s2 = 2[k' + k'_M‖q̈_d‖ + k_C1‖q̇_d‖²] (4.22).
    pub s2: Value,
    /// k_h1 = k_C1‖q̇_d‖ (4.25).
    pub kh1: Value,
    /// k_h2 = s2 / tanh(s2/s1) (4.24).
    pub kh2: Value,
}

/// The residual-dynamics constants of Property 4.4 as plain numbers (see [`residual`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Residual {
    /// s1 = k_g + k_M‖q̈_d‖ + k_C2‖q̇_d‖² (4.21).
    pub s1: f64,
    /// s2 = 2[k' + k'_M‖q̈_d‖ + k_C1‖q̇_d‖²] (4.22).
    pub s2: f64,
    /// k_h1 = k_C1‖q̇_d‖ (4.25).
    pub kh1: f64,
    /// k_h2 = s2 / tanh(s2/s1) (4.24); `s1` when `s2 = 0`, `s2` when `s1 = 0`.
    pub kh2: f64,
}

/// Work spent on one constant.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchStats {
    /// The constant, e.g. `"textbook.beta"`.
    pub name: String,
    /// Boxes evaluated.
    pub boxes: usize,
    /// Whether the tolerance was met within the work limit.
    pub converged: bool,
}

/// Everything [`compute_bounds`] computes.
#[derive(Clone, Debug, PartialEq)]
pub struct Bounds {
    /// The model's name.
    pub robot: String,
    /// The coordinate box, one `(lo, hi)` per coordinate; `None` for a coordinate without
    /// limits (the bounds that depend on it are unbounded).
    pub domain: Vec<Option<(f64, f64)>>,
    /// Table 4.1.
    pub textbook: TextbookBounds,
    /// Tight constants.
    pub tight: TightBounds,
    /// Property 4.4, when [`BoundsOptions::qd_max`] or [`BoundsOptions::qdd_max`] is given.
    pub residual: Option<ResidualBounds>,
    /// Work per computed constant, in the order of the tables.
    pub stats: Vec<SearchStats>,
}

impl Bounds {
    /// The bounds as JSON text:
    /// `{"robot":…,"domain":[[lo,hi],…],"textbook":{"beta":…,"kM":…,"kC1":…,"kC2":…,"kg":…},
    /// "tight":{"lambda_min":…,"lambda_max":…,"kM":…,"kM_prime":…,"kC1":…,"kC2":…,"kg":…,
    /// "k_prime":…},"residual":{"s1":…,"s2":…,"kh1":…,"kh2":…}}`, each value
    /// `{"certified":x,"sampled":y}` or `{"unbounded":"reason"}`; `"residual"` is `null`
    /// without trajectory bounds, and an unlimited coordinate's domain entry is `null`.
    pub fn to_json(&self) -> String {
        let domain: Vec<String> = self
            .domain
            .iter()
            .map(|d| match d {
                Some((lo, hi)) => format!("[{},{}]", json_number(*lo), json_number(*hi)),
                None => "null".to_string(),
            })
            .collect();
        let obj = |items: &[(&str, &Value)]| {
            let parts: Vec<String> = items
                .iter()
                .map(|(k, v)| format!("{}:{}", json_string(k), v.to_json()))
                .collect();
            format!("{{{}}}", parts.join(","))
        };
        let t = &self.textbook;
        let textbook = obj(&[
            ("beta", &t.beta),
            ("kM", &t.k_m),
            ("kC1", &t.k_c1),
            ("kC2", &t.k_c2),
            ("kg", &t.k_g),
        ]);
        let s = &self.tight;
        let tight = obj(&[
            ("lambda_min", &s.lambda_min),
            ("lambda_max", &s.lambda_max),
            ("kM", &s.k_m),
            ("kM_prime", &s.k_m_prime),
            ("kC1", &s.k_c1),
            ("kC2", &s.k_c2),
            ("kg", &s.k_g),
            ("k_prime", &s.k_prime),
        ]);
        let residual = match &self.residual {
            Some(r) => obj(&[
                ("s1", &r.s1),
                ("s2", &r.s2),
                ("kh1", &r.kh1),
                ("kh2", &r.kh2),
            ]),
            None => "null".to_string(),
        };
        format!(
            "{{\"robot\":{},\"domain\":[{}],\"textbook\":{},\"tight\":{},\"residual\":{}}}",
            json_string(&self.robot),
            domain.join(","),
            textbook,
            tight,
            residual
        )
    }
}

/// A finite number in JSON (shortest round-trip form); `null` otherwise.
fn json_number(x: f64) -> String {
    if x.is_finite() {
        format!("{x:?}")
    } else {
        "null".to_string()
    }
}

/// A JSON string literal.
fn json_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// The residual-dynamics constants (4.21)–(4.25) from given model constants and the
/// trajectory bounds `qd_max` = ‖q̇_d‖_M and `qdd_max` = ‖q̈_d‖_M.
#[allow(clippy::too_many_arguments)]
pub fn residual(
    kg: f64,
    k_m: f64,
    k_c1: f64,
    k_c2: f64,
    k_prime: f64,
    k_m_prime: f64,
    qd_max: f64,
    qdd_max: f64,
) -> Residual {
    let s1 = kg + k_m * qdd_max + k_c2 * qd_max * qd_max;
    let s2 = 2.0 * (k_prime + k_m_prime * qdd_max + k_c1 * qd_max * qd_max);
    let kh1 = k_c1 * qd_max;
    let kh2 = if s2 == 0.0 {
        s1
    } else if s1 == 0.0 {
        s2
    } else {
        s2 / (s2 / s1).tanh()
    };
    Residual { s1, s2, kh1, kh2 }
}

/// Certified upper bounds of the residual constants from upper bounds of the inputs
/// (every formula is increasing in each input), rounded outward.
#[allow(clippy::too_many_arguments)]
fn residual_upper(
    kg: f64,
    k_m: f64,
    k_c1: f64,
    k_c2: f64,
    k_prime: f64,
    k_m_prime: f64,
    qd: f64,
    qdd: f64,
) -> Residual {
    let p = Interval::point;
    let qd2 = p(qd).square();
    let s1 = (p(kg) + p(k_m) * p(qdd) + p(k_c2) * qd2).hi;
    let s2 = (p(2.0) * (p(k_prime) + p(k_m_prime) * p(qdd) + p(k_c1) * qd2)).hi;
    let kh1 = (p(k_c1) * p(qd)).hi;
    let kh2 = if s2 == 0.0 {
        s1
    } else if s1 == 0.0 {
        s2
    } else {
        // s2/tanh(s2/s1) with a lower bound of tanh(s2/s1) (tanh is increasing).
        let t_lo = (p(s2) / p(s1)).lo;
        let th_lo = next_down(next_down(next_down(t_lo.tanh())));
        if th_lo > 0.0 {
            (p(s2) / p(th_lo)).hi
        } else {
            f64::INFINITY
        }
    };
    Residual { s1, s2, kh1, kh2 }
}

/// The coordinate box of `model` for `domain`: `None` for a prismatic or generic
/// coordinate without limits.
pub fn domain_box(model: &Model, domain: Domain) -> Vec<Option<(f64, f64)>> {
    model
        .coordinates
        .iter()
        .map(|c| match (c.kind, domain) {
            (CoordinateKind::Revolute, Domain::Full) => Some((-PI, PI)),
            (CoordinateKind::Revolute, Domain::Limits) => Some(c.limits.unwrap_or((-PI, PI))),
            (CoordinateKind::Prismatic | CoordinateKind::Generic, _) => c.limits,
        })
        .collect()
}

/// Boxes whose every side is at most this wide are evaluated with affine forms
/// ([`affine`]), wider ones with plain intervals: over wide boxes the forms' remainders
/// swamp their linear parts, and they cost several interval evaluations.
const AFFINE_MAX_WIDTH: f64 = 1.0;

/// Work limit (interval operations: grid evaluations plus the transform) for building the
/// trigonometric forms of M and of g ([`fourier`]); larger models use the graph.
const TRIG_MAX_WORK: usize = 200_000_000;

/// Trigonometric forms placed in a [`Space`]: where each form coordinate is in the box.
struct TrigBox {
    forms: TrigForms,
    /// Box dimension of each form coordinate, or its variable index when the outputs do
    /// not depend on it (it is then held at its value).
    place: Vec<Result<usize, usize>>,
    scratch: Vec<Interval>,
}

impl TrigBox {
    /// `None` when a box coordinate is not a coordinate of the forms.
    fn new(forms: &TrigForms, vars: &[usize]) -> Option<TrigBox> {
        if vars.iter().any(|v| !forms.coords().contains(v)) {
            return None;
        }
        let place = forms
            .coords()
            .iter()
            .map(|c| vars.iter().position(|v| v == c).ok_or(*c))
            .collect();
        Some(TrigBox {
            forms: forms.clone(),
            place,
            scratch: Vec::new(),
        })
    }

    fn eval_into(&mut self, b: &[Interval], var_box: &[Interval], out: &mut Vec<Interval>) {
        self.scratch.clear();
        for p in &self.place {
            self.scratch.push(match *p {
                Ok(k) => b[k],
                Err(v) => var_box[v],
            });
        }
        self.forms.eval_into(&self.scratch, out);
    }
}

/// A quantity as `Σ coefficient·∂^α X_ij` over base outputs `X_ij` (`j = n` for a
/// vector), α a list of coordinates.
type Parts = Vec<(f64, usize, usize, Vec<usize>)>;

/// Trigonometric forms of every searched quantity, derived from those of M and g: the
/// derivatives and the Christoffel combinations are exact operations on coefficients.
struct Derived<'a> {
    base: &'a TrigForms,
    n: usize,
    q: Vec<usize>,
    cache: std::collections::BTreeMap<(usize, usize, Vec<usize>), TrigPoly>,
}

impl Derived<'_> {
    /// ∂^α of base output `i·n + j` (`j = n` for a vector), α a list of coordinates.
    fn get(&mut self, i: usize, j: usize, alpha: &[usize]) -> TrigPoly {
        let (i, j) = if j < self.n && j < i { (j, i) } else { (i, j) };
        let mut alpha = alpha.to_vec();
        alpha.sort_unstable();
        let key = (i, j, alpha.clone());
        if let Some(p) = self.cache.get(&key) {
            return p.clone();
        }
        let p = match alpha.split_last() {
            None => self
                .base
                .poly(if j < self.n { i * self.n + j } else { i })
                .clone(),
            Some((&l, rest)) => {
                let inner = self.get(i, j, rest);
                self.base.derivative(&inner, self.q[l])
            }
        };
        self.cache.insert(key, p.clone());
        p
    }

    /// Forms of outputs given as `key ↦ Σ coefficient·∂^α M_ij`; equal keys share a
    /// polynomial.
    fn forms<K: Ord + Clone>(&mut self, outputs: &[(K, Parts)]) -> TrigForms {
        let mut index = std::collections::BTreeMap::new();
        let mut polys = Vec::new();
        let mut map = Vec::with_capacity(outputs.len());
        for (key, parts) in outputs {
            let at = match index.get(key) {
                Some(&at) => at,
                None => {
                    let ps: Vec<(f64, TrigPoly)> = parts
                        .iter()
                        .map(|(k, i, j, a)| (*k, self.get(*i, *j, a)))
                        .collect();
                    let refs: Vec<(f64, &TrigPoly)> = ps.iter().map(|(k, p)| (*k, p)).collect();
                    polys.push(TrigPoly::lincomb(&refs));
                    index.insert(key.clone(), polys.len() - 1);
                    polys.len() - 1
                }
            };
            map.push(at);
        }
        self.base.with_outputs(polys, map)
    }
}

/// An objective with its root boxes, or why the constant is unbounded.
type Prepared<'a> = Result<(Box<dyn Objective + 'a>, Vec<Vec<Interval>>), String>;

/// Shared state of one [`compute_bounds`] call.
struct Ctx<'a> {
    graph: &'a Graph,
    model: &'a Model,
    domain: Vec<Option<(f64, f64)>>,
    var_box: Vec<Interval>,
    var_pt: Vec<f64>,
}

/// The outputs of one constant over the coordinates they depend on.
struct Space<'a> {
    graph: &'a Graph,
    /// Coordinate indices the outputs depend on (the box dimensions, ascending).
    dims: Vec<usize>,
    /// The root box over `dims`.
    root: Vec<Interval>,
    /// Variable index of each entry of `dims`.
    vars: Vec<usize>,
    var_box: Vec<Interval>,
    var_pt: Vec<f64>,
    ieval: IntervalEvaluator,
    affine: AffineEvaluator,
    /// Exact trigonometric forms of the outputs, when the model's M (or g) is a
    /// trigonometric polynomial in its coordinates ([`fourier`]).
    trig: Option<TrigBox>,
    /// Scratch for a second enclosure.
    scratch: Vec<Interval>,
    peval: Evaluator,
}

impl<'a> Ctx<'a> {
    /// Prepares `outputs`; `Err` names the unlimited coordinate they depend on.
    fn space(
        &self,
        outputs: &[NodeId],
        what: &str,
        trig: Option<&TrigForms>,
    ) -> Result<Space<'a>, String> {
        let reach = self.graph.reachable(outputs);
        let mut dims = Vec::new();
        let mut root = Vec::new();
        let mut vars = Vec::new();
        let mut var_box = self.var_box.clone();
        let mut var_pt = self.var_pt.clone();
        for (i, &qv) in self.model.q.iter().enumerate() {
            let node = self.graph.var_node(qv);
            let depends = reach.get(node.index()).copied().unwrap_or(false);
            let coord = &self.model.coordinates[i];
            match (depends, self.domain[i]) {
                (true, Some((lo, hi))) => {
                    let (lo, hi) = if coord.kind == CoordinateKind::Revolute && hi - lo >= 2.0 * PI
                    {
                        // The f64 value of π is below π: widen to cover the true period.
                        (next_down(lo), next_up(hi))
                    } else {
                        (lo, hi)
                    };
                    dims.push(i);
                    root.push(Interval::new(lo, hi));
                    vars.push(qv.index());
                }
                (true, None) => {
                    return Err(format!(
                        "{what} depends on the {} coordinate `{}`, which has no limits",
                        coord.kind.as_str(),
                        coord.name
                    ))
                }
                (false, d) => {
                    let x = d.map(|(lo, hi)| 0.5 * (lo + hi)).unwrap_or(0.0);
                    var_box[qv.index()] = Interval::point(x);
                    var_pt[qv.index()] = x;
                }
            }
        }
        Ok(Space {
            graph: self.graph,
            dims,
            root,
            ieval: IntervalEvaluator::new(self.graph, outputs),
            affine: AffineEvaluator::new(self.graph, outputs, &vars),
            trig: trig.and_then(|t| TrigBox::new(t, &vars)),
            scratch: Vec::new(),
            vars,
            var_box,
            var_pt,
            peval: Evaluator::new(self.graph, outputs),
        })
    }
}

impl Space<'_> {
    fn eval_box(&mut self, b: &[Interval], out: &mut Vec<Interval>) {
        for (k, &v) in self.vars.iter().enumerate() {
            self.var_box[v] = b[k];
        }
        let narrow = b.iter().all(|x| x.hi - x.lo <= AFFINE_MAX_WIDTH);
        match (&mut self.trig, narrow) {
            (Some(t), false) => t.eval_into(b, &self.var_box, out),
            (Some(t), true) => {
                t.eval_into(b, &self.var_box, out);
                self.affine
                    .eval_into(self.graph, &self.var_box, &mut self.scratch);
                for (x, y) in out.iter_mut().zip(&self.scratch) {
                    let (lo, hi) = (x.lo.max(y.lo), x.hi.min(y.hi));
                    if lo <= hi {
                        *x = Interval { lo, hi };
                    }
                }
            }
            (None, true) => self.affine.eval_into(self.graph, &self.var_box, out),
            (None, false) => self.ieval.eval_into(self.graph, &self.var_box, out),
        }
    }

    fn eval_point(&mut self, p: &[f64]) -> Vec<f64> {
        for (k, &v) in self.vars.iter().enumerate() {
            self.var_pt[v] = p[k];
        }
        self.peval.eval(self.graph, &self.var_pt)
    }
}

/// max over outputs of |fᵢ(q)|.
struct EntryMax<'a> {
    space: Space<'a>,
    buf: Vec<Interval>,
}

impl Objective for EntryMax<'_> {
    fn upper(&mut self, b: &[Interval]) -> f64 {
        self.space.eval_box(b, &mut self.buf);
        self.buf.iter().map(|x| x.mag()).fold(0.0, f64::max)
    }
    fn sample(&mut self, p: &[f64]) -> f64 {
        let v = self.space.eval_point(p);
        if v.iter().any(|x| x.is_nan()) {
            return f64::NAN;
        }
        v.iter().map(|x| x.abs()).fold(0.0, f64::max)
    }
}

/// λmax(M(q)) (or −λmin(M(q)) when `min`).
struct SymEig<'a> {
    space: Space<'a>,
    n: usize,
    min: bool,
    buf: Vec<Interval>,
}

impl Objective for SymEig<'_> {
    fn upper(&mut self, b: &[Interval]) -> f64 {
        self.space.eval_box(b, &mut self.buf);
        if self.min {
            -linalg::sym_lambda_min_interval(&self.buf, self.n)
        } else {
            linalg::sym_lambda_max_interval(&self.buf, self.n)
        }
    }
    fn sample(&mut self, p: &[f64]) -> f64 {
        let m = self.space.eval_point(p);
        if m.iter().any(|x| !x.is_finite()) {
            return f64::NAN;
        }
        let ev = linalg::sym_eigenvalues(&m, self.n);
        if self.min {
            -ev[0]
        } else {
            ev[self.n - 1]
        }
    }
}

/// ‖f(q)‖₂ of a vector.
struct VecNorm<'a> {
    space: Space<'a>,
    buf: Vec<Interval>,
}

impl Objective for VecNorm<'_> {
    fn upper(&mut self, b: &[Interval]) -> f64 {
        self.space.eval_box(b, &mut self.buf);
        linalg::vector_norm_upper(&self.buf)
    }
    fn sample(&mut self, p: &[f64]) -> f64 {
        linalg::vector_norm(&self.space.eval_point(p))
    }
}

/// The operator norm of the multilinear map (x₁,…,x_m, y) ↦ Σ_t (Π_j x_j[t_j]) A_t(q) y
/// with unit vectors x_j ∈ ℝⁿ, y ∈ ℝ^cols; `A_t` are `rows×cols` matrices stored at
/// `(t·rows + r)·cols + c` with `t = Σ_j t_j n^(m−1−j)`. Box layout: the space's
/// coordinates, then `m` blocks of `n` face coordinates.
struct Multilinear<'a> {
    space: Space<'a>,
    n: usize,
    m: usize,
    rows: usize,
    cols: usize,
    buf: Vec<Interval>,
}

impl Multilinear<'_> {
    fn tuples(&self) -> usize {
        self.n.pow(self.m as u32)
    }

    /// The root boxes: one per face combination.
    fn roots(&self) -> Vec<Vec<Interval>> {
        let mut roots = Vec::new();
        for faces in 0..self.tuples() {
            let mut b = self.space.root.clone();
            for j in 0..self.m {
                let f = (faces / self.n.pow((self.m - 1 - j) as u32)) % self.n;
                for k in 0..self.n {
                    b.push(if k == f {
                        Interval::point(1.0)
                    } else {
                        Interval::new(-1.0, 1.0)
                    });
                }
            }
            roots.push(b);
        }
        roots
    }

    fn digit(&self, t: usize, j: usize) -> usize {
        (t / self.n.pow((self.m - 1 - j) as u32)) % self.n
    }
}

impl Objective for Multilinear<'_> {
    fn upper(&mut self, b: &[Interval]) -> f64 {
        let d = self.space.dims.len();
        let mut buf = std::mem::take(&mut self.buf);
        self.space.eval_box(&b[..d], &mut buf);
        let mags: Vec<f64> = buf.iter().map(|x| x.mag()).collect();
        let crude = linalg::norm2_upper_abs(&mags, 1, mags.len());
        let (rows, cols) = (self.rows, self.cols);
        let mut s = vec![Interval::point(0.0); rows * cols];
        for t in 0..self.tuples() {
            let mut w = Interval::point(1.0);
            for j in 0..self.m {
                w = w * b[d + j * self.n + self.digit(t, j)];
            }
            for e in 0..rows * cols {
                s[e] = s[e] + w * buf[t * rows * cols + e];
            }
        }
        self.buf = buf;
        let sigma = linalg::sigma_max_interval(&s, rows, cols);
        let mut denom = 1.0f64;
        for j in 0..self.m {
            let u = &b[d + j * self.n..d + (j + 1) * self.n];
            denom = next_down(denom * linalg::vector_norm_lower(u)).max(0.0);
        }
        let fine = if denom > 0.0 {
            (Interval::point(sigma) / Interval::point(denom)).hi
        } else {
            sigma
        };
        fine.min(crude)
    }

    fn coordinate_dims(&self) -> usize {
        self.space.dims.len()
    }

    fn sample(&mut self, p: &[f64]) -> f64 {
        let d = self.space.dims.len();
        let a = self.space.eval_point(&p[..d]);
        let (rows, cols) = (self.rows, self.cols);
        let mut xs = Vec::with_capacity(self.m);
        for j in 0..self.m {
            let u = &p[d + j * self.n..d + (j + 1) * self.n];
            let nu = linalg::vector_norm(u);
            xs.push(u.iter().map(|x| x / nu).collect::<Vec<f64>>());
        }
        let mut s = vec![0.0; rows * cols];
        for t in 0..self.tuples() {
            let mut w = 1.0;
            for (j, x) in xs.iter().enumerate() {
                w *= x[self.digit(t, j)];
            }
            for e in 0..rows * cols {
                s[e] += w * a[t * rows * cols + e];
            }
        }
        if s.iter().any(|x| !x.is_finite()) {
            return f64::NAN;
        }
        linalg::sigma_max(&s, rows, cols)
    }
}

/// Computes all bounds of `model` (with `dynamics` from [`Model::dynamics`]); see the
/// module documentation. Deterministic: the work is limited by box counts only
/// ([`BoundsOptions::max_boxes`] per constant). The model's graph is cloned to
/// differentiate the Christoffel symbols and g, so `model` and `dynamics` are not changed.
///
/// The enclosures of C and its derivatives assume the Christoffel form, C derived from a
/// symmetric M; models in explicit form (`Model::explicit_coriolis`) give C and are not
/// bounded by the build or by `eldyn bounds`.
pub fn compute_bounds(model: &Model, dynamics: &Dynamics, options: &BoundsOptions) -> Bounds {
    compute_bounds_with_progress(model, dynamics, options, &mut |_, _| {})
}

/// What one constant maximises.
#[derive(Clone, Copy, Debug)]
enum Kind {
    /// max |fᵢ(q)| over the outputs.
    EntryMax,
    /// sup λmax(M(q)) (`min = false`) or sup −λmin(M(q)).
    SymEig { min: bool },
    /// sup ‖f(q)‖₂.
    VecNorm,
    /// The norm of a multilinear map with `m` vector arguments besides `y`.
    Multilinear { m: usize },
}

/// `(certified, sampled)` or why the constant is unbounded, and the work spent.
type JobResult = (Result<(f64, f64), String>, SearchStats);

/// One constant's search.
struct Job {
    name: &'static str,
    kind: Kind,
    outputs: Vec<NodeId>,
    what: &'static str,
    limits: SearchLimits,
    /// Trigonometric forms of the outputs, when available.
    trig: Option<TrigForms>,
    /// Not computed ([`BoundsOptions::method`]).
    skip: bool,
}

impl Ctx<'_> {
    /// Runs one search: `(certified, sampled)` or why the constant is unbounded.
    fn run(&self, job: &Job, n: usize) -> JobResult {
        let pruned;
        let job = match job.kind {
            Kind::EntryMax => match self.prune_entries(job) {
                Some(p) => {
                    pruned = p;
                    &pruned
                }
                None => job,
            },
            _ => job,
        };
        let prepared: Prepared<'_> =
            self.space(&job.outputs, job.what, job.trig.as_ref())
                .map(|space| {
                    let root = vec![space.root.clone()];
                    match job.kind {
                        Kind::EntryMax => {
                            let o: Box<dyn Objective> = Box::new(EntryMax {
                                space,
                                buf: Vec::new(),
                            });
                            (o, root)
                        }
                        Kind::SymEig { min } => {
                            let o: Box<dyn Objective> = Box::new(SymEig {
                                space,
                                n,
                                min,
                                buf: Vec::new(),
                            });
                            (o, root)
                        }
                        Kind::VecNorm => {
                            let o: Box<dyn Objective> = Box::new(VecNorm {
                                space,
                                buf: Vec::new(),
                            });
                            (o, root)
                        }
                        Kind::Multilinear { m } => {
                            let ml = Multilinear {
                                space,
                                n,
                                m,
                                rows: n,
                                cols: n,
                                buf: Vec::new(),
                            };
                            let roots = ml.roots();
                            let o: Box<dyn Objective> = Box::new(ml);
                            (o, roots)
                        }
                    }
                });
        let (mut obj, roots) = match prepared {
            Ok(p) => p,
            Err(e) => {
                let stats = SearchStats {
                    name: job.name.to_string(),
                    boxes: 0,
                    converged: true,
                };
                return (Err(e), stats);
            }
        };
        let out = maximize(obj.as_mut(), roots, job.limits);
        let stats = SearchStats {
            name: job.name.to_string(),
            boxes: out.boxes,
            converged: out.converged,
        };
        if !out.upper.is_finite() {
            let e = format!(
                "{}: the interval bound is not finite over the domain (an expression may be unbounded or divide by zero there)",
                job.name
            );
            return (Err(e), stats);
        }
        (Ok((out.upper, out.sampled)), stats)
    }
}

impl Ctx<'_> {
    /// For a max over entries: the job without the entries that cannot attain it, those
    /// whose enclosure over the whole domain stays below the largest magnitude found at
    /// sample points. `None` when nothing can be dropped.
    fn prune_entries(&self, job: &Job) -> Option<Job> {
        let mut space = self.space(&job.outputs, job.what, job.trig.as_ref()).ok()?;
        let root = space.root.clone();
        let mut enclosures = Vec::new();
        space.eval_box(&root, &mut enclosures);
        // Deterministic sample points: the midpoint, then a Weyl sequence over the box.
        let mut best = 0.0f64;
        let steps: Vec<f64> = (0..root.len())
            .map(|k| ((k + 2) as f64).sqrt().fract())
            .collect();
        for i in 0..PRUNE_SAMPLES {
            let p: Vec<f64> = root
                .iter()
                .zip(&steps)
                .map(|(x, &a)| x.lo + (x.hi - x.lo) * (0.5 + a * i as f64).fract())
                .collect();
            for v in space.eval_point(&p) {
                if v.is_finite() {
                    best = best.max(v.abs());
                }
            }
        }
        let keep: Vec<usize> = (0..job.outputs.len())
            .filter(|&i| {
                // The samples are rounded: drop only entries clearly below them.
                let m = enclosures[i].mag();
                m.is_nan() || m >= best * (1.0 - 1e-9)
            })
            .collect();
        if keep.len() == job.outputs.len() || keep.is_empty() {
            return None;
        }
        Some(Job {
            name: job.name,
            kind: job.kind,
            outputs: keep.iter().map(|&i| job.outputs[i]).collect(),
            what: job.what,
            limits: job.limits,
            trig: job.trig.as_ref().map(|t| t.select(&keep)),
            skip: false,
        })
    }
}

/// Sample points used to prune the entries of a max over entries.
const PRUNE_SAMPLES: usize = 64;

/// Like [`compute_bounds`], calling `progress(phase, fraction)` each time a constant is
/// done (`phase` names it, e.g. `"tight.kC1"`; `fraction` in (0, 1] is the share of
/// constants done) and once with `("done", 1.0)` at the end. The constants are computed
/// on up to [`std::thread::available_parallelism`] threads; each search is independent
/// and deterministic, so the results do not depend on the number of threads, only the
/// order of the progress calls does.
pub fn compute_bounds_with_progress(
    model: &Model,
    dynamics: &Dynamics,
    options: &BoundsOptions,
    progress: &mut dyn FnMut(&str, f64),
) -> Bounds {
    let n = model.dof();
    let (graph, dchris, dgrav) = derivative_graph(model, dynamics);
    let var_pt = graph.default_assignment();
    let ctx = Ctx {
        graph: &graph,
        model,
        domain: domain_box(model, options.domain),
        var_box: var_pt.iter().map(|&x| Interval::point(x)).collect(),
        var_pt,
    };
    let mut jobs = jobs(model, dynamics, &dchris, &dgrav, options);
    attach_trigonometric_forms(&ctx, dynamics, &mut jobs);
    // The Christoffel derivatives are the most work: start them first.
    let mut start_order: Vec<usize> = (0..jobs.len()).filter(|&i| !jobs[i].skip).collect();
    start_order.sort_by_key(|&i| std::cmp::Reverse(jobs[i].outputs.len()));
    let total = start_order.len() as f64;
    let threads = std::thread::available_parallelism()
        .map_or(1, |t| t.get())
        .min(start_order.len())
        .max(1);
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut results: Vec<Option<JobResult>> = (0..jobs.len()).map(|_| None).collect();
    std::thread::scope(|scope| {
        let (tx, rx) = std::sync::mpsc::channel();
        for _ in 0..threads {
            let tx = tx.clone();
            let (ctx, jobs, next, start_order) = (&ctx, &jobs, &next, &start_order);
            scope.spawn(move || loop {
                let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(&i) = start_order.get(k) else {
                    break;
                };
                if tx.send((i, ctx.run(&jobs[i], n))).is_err() {
                    break;
                }
            });
        }
        drop(tx);
        let mut done = 0.0;
        for (i, r) in rx {
            done += 1.0;
            progress(jobs[i].name, done / total);
            results[i] = Some(r);
        }
    });
    let mut stats = Vec::with_capacity(jobs.len());
    let mut values = Vec::with_capacity(jobs.len());
    for (job, r) in jobs.iter().zip(results) {
        match r {
            Some((v, s)) => {
                values.push(v);
                stats.push(s);
            }
            None => values.push(Err(format!(
                "not computed (only the {} constants were asked for)",
                if job.name.starts_with("tight.") {
                    "textbook"
                } else {
                    "tight"
                }
            ))),
        }
    }
    let nf = n as f64;
    let scaled = |r: &Result<(f64, f64), String>, k: f64| match r {
        Ok((c, s)) if k == 1.0 => Value::Certified {
            certified: *c,
            sampled: *s,
        },
        Ok((c, s)) => Value::Certified {
            certified: (Interval::point(*c) * Interval::point(k)).hi,
            sampled: s * k,
        },
        Err(e) => Value::Unbounded(e.clone()),
    };
    let textbook = TextbookBounds {
        beta: scaled(&values[0], nf),
        k_m: scaled(&values[1], nf * nf),
        k_c1: scaled(&values[2], nf * nf),
        k_c2: scaled(&values[3], nf * nf * nf),
        k_g: scaled(&values[4], nf),
    };
    let lambda_max = scaled(&values[5], 1.0);
    let lambda_min = match &values[6] {
        Ok((c, s)) => Value::Certified {
            certified: -c,
            sampled: -s,
        },
        Err(e) => Value::Unbounded(e.clone()),
    };
    let k_m_prime = match (&lambda_max, &lambda_min) {
        (
            Value::Certified {
                certified: c1,
                sampled: s1,
            },
            Value::Certified {
                certified: c2,
                sampled: s2,
            },
        ) => Value::Certified {
            certified: c1.max(-c2),
            sampled: s1.max(-s2),
        },
        (Value::Unbounded(e), _) | (_, Value::Unbounded(e)) => Value::Unbounded(e.clone()),
    };
    let tight = TightBounds {
        lambda_min,
        lambda_max,
        k_m: scaled(&values[9], 1.0),
        k_m_prime,
        k_c1: scaled(&values[10], 1.0),
        k_c2: scaled(&values[11], 1.0),
        k_g: scaled(&values[7], 1.0),
        k_prime: scaled(&values[8], 1.0),
    };
    let residual = if options.qd_max.is_some() || options.qdd_max.is_some() {
        Some(residual_bounds(
            &tight,
            options.qd_max.unwrap_or(0.0),
            options.qdd_max.unwrap_or(0.0),
        ))
    } else {
        None
    };
    progress("done", 1.0);
    Bounds {
        robot: model.name.clone(),
        domain: ctx.domain.clone(),
        textbook,
        tight,
        residual,
        stats,
    }
}

/// The model's graph extended with ∂cᵢⱼₖ/∂qₗ (at ((i·n + j)·n + k)·n + l) and ∂gᵢ/∂qⱼ
/// (at i·n + j).
fn derivative_graph(model: &Model, dynamics: &Dynamics) -> (Graph, Vec<NodeId>, Vec<NodeId>) {
    let n = model.dof();
    let mut graph = model.graph.clone();
    let mut dchris = Vec::with_capacity(n * n * n * n);
    for &c in &dynamics.christoffel {
        for l in 0..n {
            dchris.push(graph.diff(c, model.q[l]));
        }
    }
    let mut dgrav = Vec::with_capacity(n * n);
    for i in 0..n {
        for j in 0..n {
            dgrav.push(graph.diff(dynamics.gravity[i], model.q[j]));
        }
    }
    (graph, dchris, dgrav)
}

/// The twelve searches, in the order of the tables (`stats` keeps it).
fn jobs(
    model: &Model,
    dynamics: &Dynamics,
    dchris: &[NodeId],
    dgrav: &[NodeId],
    options: &BoundsOptions,
) -> Vec<Job> {
    let n = model.dof();
    let textbook = SearchLimits {
        max_boxes: options.max_boxes,
        rel_tol: options.textbook_tol,
        abs_tol: 1e-12,
    };
    let tight = SearchLimits {
        max_boxes: options.max_boxes,
        rel_tol: options.tight_tol,
        abs_tol: 1e-12,
    };
    // Slices k of ∂M/∂qₖ: (i, j) ↦ ∂Mᵢⱼ/∂qₖ.
    let mut dm_slices = Vec::with_capacity(n * n * n);
    for k in 0..n {
        for i in 0..n {
            for j in 0..n {
                dm_slices.push(dynamics.dm(i, j, k));
            }
        }
    }
    // Slices i of Γᵢ: (k, j) ↦ cᵢⱼₖ.
    let mut c_slices = Vec::with_capacity(n * n * n);
    for i in 0..n {
        for k in 0..n {
            for j in 0..n {
                c_slices.push(dynamics.c(i, j, k));
            }
        }
    }
    // Slices (l, i) of ∂Γᵢ/∂qₗ: (k, j) ↦ ∂cᵢⱼₖ/∂qₗ.
    let mut dc_slices = Vec::with_capacity(n * n * n * n);
    for l in 0..n {
        for i in 0..n {
            for k in 0..n {
                for j in 0..n {
                    dc_slices.push(dchris[((i * n + j) * n + k) * n + l]);
                }
            }
        }
    }
    const CHRISTOFFEL: &str = "c_ijk (Christoffel symbols)";
    let job = |name, kind, outputs: &[NodeId], what, limits| Job {
        name,
        kind,
        outputs: outputs.to_vec(),
        what,
        limits,
        trig: None,
        skip: !options.method.wants(name),
    };
    // In the order of the tables; `stats` keeps it.
    vec![
        job("textbook.beta", Kind::EntryMax, &model.mass, "M", textbook),
        job(
            "textbook.kM",
            Kind::EntryMax,
            &dynamics.dmass,
            "∂M/∂q",
            textbook,
        ),
        job(
            "textbook.kC1",
            Kind::EntryMax,
            &dynamics.christoffel,
            CHRISTOFFEL,
            textbook,
        ),
        job("textbook.kC2", Kind::EntryMax, dchris, "∂c/∂q", textbook),
        job("textbook.kg", Kind::EntryMax, dgrav, "∂g/∂q", textbook),
        job(
            "tight.lambda_max",
            Kind::SymEig { min: false },
            &model.mass,
            "M",
            tight,
        ),
        job(
            "tight.lambda_min",
            Kind::SymEig { min: true },
            &model.mass,
            "M",
            tight,
        ),
        job(
            "tight.kg",
            Kind::Multilinear { m: 0 },
            dgrav,
            "∂g/∂q",
            tight,
        ),
        job(
            "tight.k_prime",
            Kind::VecNorm,
            &dynamics.gravity,
            "g",
            tight,
        ),
        job(
            "tight.kM",
            Kind::Multilinear { m: 1 },
            &dm_slices,
            "∂M/∂q",
            tight,
        ),
        job(
            "tight.kC1",
            Kind::Multilinear { m: 1 },
            &c_slices,
            CHRISTOFFEL,
            tight,
        ),
        job(
            "tight.kC2",
            Kind::Multilinear { m: 2 },
            &dc_slices,
            "∂c/∂q",
            tight,
        ),
    ]
}

/// Gives every job the trigonometric forms of its outputs when M (for the inertial
/// constants) or g (for kg, k') is a trigonometric polynomial in its coordinates. The
/// jobs are in the order of the tables (see `compute_bounds_with_progress`).
fn attach_trigonometric_forms(ctx: &Ctx<'_>, dynamics: &Dynamics, jobs: &mut [Job]) {
    let model = ctx.model;
    let n = model.dof();
    let coords_of = |outputs: &[NodeId]| -> Vec<usize> {
        let reach = ctx.graph.reachable(outputs);
        model
            .q
            .iter()
            .filter(|&&v| {
                let node = ctx.graph.var_node(v);
                reach.get(node.index()).copied().unwrap_or(false)
            })
            .map(|v| v.index())
            .collect()
    };
    let q: Vec<usize> = model.q.iter().map(|v| v.index()).collect();
    let build = |outputs: &[NodeId]| {
        TrigForms::new(
            ctx.graph,
            outputs,
            &coords_of(outputs),
            &ctx.var_box,
            TRIG_MAX_WORK,
        )
    };
    if let Some(m) = build(&model.mass) {
        let mut d = Derived {
            base: &m,
            n,
            q: q.clone(),
            cache: Default::default(),
        };
        let chris = |i: usize, j: usize, k: usize, extra: &[usize]| -> Parts {
            let with = |c: usize| {
                let mut a = vec![c];
                a.extend_from_slice(extra);
                a
            };
            vec![
                (0.5, k, j, with(i)),
                (0.5, k, i, with(j)),
                (-0.5, i, j, with(k)),
            ]
        };
        let mut dmass = Vec::new();
        let mut christoffel = Vec::new();
        let mut dchris = Vec::new();
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    dmass.push(((i.min(j), i.max(j), k, n), vec![(1.0, i, j, vec![k])]));
                    christoffel.push(((i.min(j), i.max(j), k, n), chris(i, j, k, &[])));
                    for l in 0..n {
                        dchris.push(((i.min(j), i.max(j), k, l), chris(i, j, k, &[l])));
                    }
                }
            }
        }
        let mut dm_slices = Vec::new();
        let mut c_slices = Vec::new();
        for a in 0..n {
            for b in 0..n {
                for c in 0..n {
                    // dm_slices: (k, i, j) ↦ ∂Mᵢⱼ/∂qₖ; c_slices: (i, k, j) ↦ cᵢⱼₖ.
                    dm_slices.push(dmass[(b * n + c) * n + a].clone());
                    c_slices.push(christoffel[(a * n + c) * n + b].clone());
                }
            }
        }
        let mut dc_slices = Vec::new();
        for l in 0..n {
            for i in 0..n {
                for k in 0..n {
                    for j in 0..n {
                        dc_slices.push(dchris[((i * n + j) * n + k) * n + l].clone());
                    }
                }
            }
        }
        for job in jobs.iter_mut().filter(|j| !j.skip) {
            job.trig = match job.name {
                "textbook.beta" | "tight.lambda_max" | "tight.lambda_min" => Some(m.clone()),
                "textbook.kM" => Some(d.forms(&dmass)),
                "textbook.kC1" => Some(d.forms(&christoffel)),
                "textbook.kC2" => Some(d.forms(&dchris)),
                "tight.kM" => Some(d.forms(&dm_slices)),
                "tight.kC1" => Some(d.forms(&c_slices)),
                "tight.kC2" => Some(d.forms(&dc_slices)),
                _ => job.trig.take(),
            };
        }
    }
    if let Some(g) = build(&dynamics.gravity) {
        let mut d = Derived {
            base: &g,
            n,
            q,
            cache: Default::default(),
        };
        let mut dgrav = Vec::new();
        for i in 0..n {
            for j in 0..n {
                dgrav.push(((i, j), vec![(1.0, i, n, vec![j])]));
            }
        }
        for job in jobs.iter_mut().filter(|j| !j.skip) {
            if job.name == "textbook.kg" || job.name == "tight.kg" {
                job.trig = Some(d.forms(&dgrav));
            } else if job.name == "tight.k_prime" {
                job.trig = Some(g.clone());
            }
        }
    }
}

/// Property 4.4 from the tight constants.
fn residual_bounds(t: &TightBounds, qd: f64, qdd: f64) -> ResidualBounds {
    let inputs = [&t.k_g, &t.k_m, &t.k_c1, &t.k_c2, &t.k_prime, &t.k_m_prime];
    if let Some(Value::Unbounded(e)) = inputs.iter().find(|v| v.is_unbounded()) {
        let reason = format!("needs a bounded constant: {e}");
        let u = || Value::Unbounded(reason.clone());
        return ResidualBounds {
            s1: u(),
            s2: u(),
            kh1: u(),
            kh2: u(),
        };
    }
    let c: Vec<f64> = inputs
        .iter()
        .map(|v| v.certified().unwrap_or(0.0))
        .collect();
    let s: Vec<f64> = inputs.iter().map(|v| v.sampled().unwrap_or(0.0)).collect();
    let rc = residual_upper(c[0], c[1], c[2], c[3], c[4], c[5], qd, qdd);
    let rs = residual(s[0], s[1], s[2], s[3], s[4], s[5], qd, qdd);
    let v = |certified: f64, sampled: f64| {
        if certified.is_finite() {
            Value::Certified { certified, sampled }
        } else {
            Value::Unbounded("the residual constant overflowed".to_string())
        }
    };
    ResidualBounds {
        s1: v(rc.s1, rs.s1),
        s2: v(rc.s2, rs.s2),
        kh1: v(rc.kh1, rs.kh1),
        kh2: v(rc.kh2, rs.kh2),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
            let (graph, dchris, dgrav) = derivative_graph(&model, &dynamics);
            let var_pt = graph.default_assignment();
            let ctx = Ctx {
                graph: &graph,
                model: &model,
                domain: domain_box(&model, Domain::Full),
                var_box: var_pt.iter().map(|&x| Interval::point(x)).collect(),
                var_pt: var_pt.clone(),
            };
            let mut jobs = jobs(
                &model,
                &dynamics,
                &dchris,
                &dgrav,
                &BoundsOptions::default(),
            );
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
            for job in &jobs {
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
