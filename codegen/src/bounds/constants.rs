//! The constants of Properties 4.1–4.4: Table 4.1's formulas, the tight constants and
//! the residual-dynamics constants, each a certified [`Value`].

use super::report::{json_number, json_string};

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

    /// Whether the value is [`Value::Unbounded`](super::Value::Unbounded).
    pub fn is_unbounded(&self) -> bool {
        matches!(self, Value::Unbounded(_))
    }

    pub(super) fn to_json(&self) -> String {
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

/// The residual-dynamics constants of Property 4.4 as plain numbers (see [`residual`](super::residual)).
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

/// Everything [`compute_bounds`](super::compute_bounds) computes.
#[derive(Clone, Debug, PartialEq)]
pub struct Bounds {
    /// The model's name.
    pub robot: String,
    /// The coordinate box, one `(lo, hi)` per coordinate; `None` for a coordinate without
    /// limits (the bounds that depend on it are unbounded).
    pub domain: Vec<Option<(f64, f64)>>,
    /// The parameter intervals the constants hold over, `(name, lo, hi)`, in the order
    /// given ([`BoundsOptions::parameters`](super::BoundsOptions::parameters)); empty
    /// when they hold at the description's values only.
    pub parameters: Vec<(String, f64, f64)>,
    /// Table 4.1.
    pub textbook: TextbookBounds,
    /// Tight constants.
    pub tight: TightBounds,
    /// Property 4.4, when [`BoundsOptions::qd_max`](super::BoundsOptions::qd_max) or [`BoundsOptions::qdd_max`](super::BoundsOptions::qdd_max) is given.
    pub residual: Option<ResidualBounds>,
    /// Work per computed constant, in the order of the tables.
    pub stats: Vec<SearchStats>,
}
