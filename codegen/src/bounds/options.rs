//! What [`compute_bounds`](super::compute_bounds) is asked for: the coordinate box and
//! the work limits.

use crate::expr::{VarId, VarKind};
use crate::model::{CoordinateKind, Model};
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

/// Options of [`compute_bounds`](super::compute_bounds).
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
    /// Parameter intervals: the constants then hold for every parameter value in their
    /// product (the set Ω of the adaptive laws of Ch. 15 and 16), not only for the values
    /// of the description. Empty: the description's values.
    pub parameters: Vec<ParameterRange>,
}

/// An interval of one model parameter (see [`BoundsOptions::parameters`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterRange {
    /// The parameter's name in the description.
    pub name: String,
    /// Its variable in the model's graph.
    pub var: VarId,
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl ParameterRange {
    /// The range `lo ≤ name ≤ hi` of a parameter of `model`; `Err` when `model` has no
    /// parameter of that name (the message lists those it has) or the ends are not finite
    /// with `lo ≤ hi`.
    pub fn new(model: &Model, name: &str, lo: f64, hi: f64) -> Result<ParameterRange, String> {
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(format!(
                "parameter `{name}`: the interval {lo}:{hi} must have finite ends with lo <= hi"
            ));
        }
        let names: Vec<&str> = model
            .params
            .iter()
            .map(|&v| model.graph.var(v).name.as_str())
            .collect();
        match model.params.iter().find(|&&v| {
            model.graph.var(v).name == name && model.graph.var(v).kind == VarKind::Parameter
        }) {
            Some(&var) => Ok(ParameterRange {
                name: name.to_string(),
                var,
                lo,
                hi,
            }),
            None if names.is_empty() => Err(format!(
                "`{}` has no named parameters, so `{name}` cannot be given a range",
                model.name
            )),
            None => Err(format!(
                "`{}` has no parameter `{name}` (its parameters: {})",
                model.name,
                names.join(", ")
            )),
        }
    }
}

/// Which of the two sets of constants [`compute_bounds`](super::compute_bounds) computes.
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
    pub(super) fn wants(self, name: &str) -> bool {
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
            parameters: Vec::new(),
        }
    }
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
