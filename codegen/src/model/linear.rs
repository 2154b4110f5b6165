//! Linear parameterization (textbook Property 14.1): the dynamics as a regressor times a
//! parameter vector plus a nominal part,
//!
//!   M(q)u + C(q, w)v + g(q) = Φ(q, u, v, w) θ + κ(q, u, v, w)            (14.4)
//!
//! with Y(q, q̇, q̈) = Φ(q, q̈, q̇, q̇) plus the friction columns, Φ_g(q) = Φ(q, 0, 0, 0),
//! and κ = M₀u + C₀(q, w)v + g₀ (14.9)–(14.10) holding what does not depend on the unknown
//! parameters.
//!
//! Every description kind feeds the same steps:
//!
//! 1. **Standard parameters.** A frontend writes the dynamics as linear forms in a list of
//!    standard parameters ([`StandardForms`]): for hand-written models, the distinct
//!    monomials of the unknown description parameters (`m2*lc2^2`, `I2`, …), found by
//!    expanding every expression as a polynomial in those parameters; for kinematic trees,
//!    the ten inertial parameters of every unknown body (mass, first moment, inertia about
//!    the body frame's origin) and the friction coefficients of its joint.
//! 2. **Base parameters.** The regressor of the standard parameters is evaluated at random
//!    states and stacked; columns are taken in the standard order and kept when they are
//!    not in the span of the columns kept before them (Gram–Schmidt with
//!    re-orthogonalisation). A dropped column is a combination of kept ones, found by least
//!    squares through the triangular factor of that Gram–Schmidt basis, so each base
//!    parameter is its kept standard parameter plus the dropped ones it absorbs, with
//!    numeric coefficients ([`BaseParameter`]). The order and the tolerance make the result
//!    deterministic. The states draw a tree's joint angles over a full turn and its
//!    displacements near the origin, not over their limits.
//! 3. **Regressor.** The base regressor's columns are the kept standard columns, unchanged.

use super::Model;
use crate::expr::{Evaluator, Graph, Node, NodeId, VarId, VarKind};
use std::collections::BTreeMap;

/// One standard parameter: a monomial in unknown description parameters, or one inertial
/// or friction parameter of a body.
#[derive(Clone, Debug, PartialEq)]
pub struct StandardParameter {
    /// Name, unique within the model.
    pub name: String,
    /// Its formula in the description's quantities (e.g. `lc2^2*m2`).
    pub formula: String,
    /// Its value from the description.
    pub value: f64,
}

/// A vector quantity that is linear in the standard parameters:
/// `out_k = nominal_k + Σ_s coeffs[k][s] · π_s`.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearForm {
    /// The part that does not depend on the unknown parameters, one node per output.
    pub nominal: Vec<NodeId>,
    /// Coefficients, `coeffs[k][s]` for output `k` and standard parameter `s`.
    pub coeffs: Vec<Vec<NodeId>>,
}

/// What a frontend hands the base-parameter reduction: the standard parameters and the
/// linear forms of the dynamics in them.
#[derive(Clone, Debug)]
pub struct StandardForms {
    /// Standard parameters in the order the reduction visits them.
    pub standard: Vec<StandardParameter>,
    /// τ(q, w, v, u) = M(q)u + C(q, w)v + g(q): the velocity variables play w, the inputs
    /// `v<k>` play v and `a<k>` play u.
    pub phi: LinearForm,
    /// M(q)q̈ + C(q, q̇)q̇ + g(q) + f(q̇) with q̈ the inputs `qdd<k>` and sign(q̇ₖ) the inputs
    /// `sgn<k>`.
    pub y: LinearForm,
    /// g(q).
    pub gravity: LinearForm,
    /// f(q̇) = F_v q̇ + F_c sign(q̇), sign(q̇ₖ) as the inputs `sgn<k>`.
    pub friction: LinearForm,
}

/// One base (identifiable) parameter: a kept standard parameter plus the dropped ones whose
/// columns are combinations of the kept columns.
#[derive(Clone, Debug, PartialEq)]
pub struct BaseParameter {
    /// `theta<i>`, 1-based.
    pub name: String,
    /// The combination in standard parameters (by name), e.g. `lc2^2*m2 + I2`.
    pub formula: String,
    /// Its value from the description.
    pub value: f64,
    /// Index of the kept standard parameter whose column is this parameter's column.
    pub leader: usize,
    /// `(standard index, coefficient)`: the parameter is Σ coefficient · π (leader first,
    /// with coefficient 1); the coefficients are least-squares estimates, shown rounded to 12
    /// significant digits in [`BaseParameter::formula`].
    pub combination: Vec<(usize, f64)>,
}

/// How clearly the base set is separated from its dependent columns, measured on the
/// stacked regressor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Identifiability {
    /// Random states stacked.
    pub samples: usize,
    /// Rows of the stacked regressor (samples × coordinates).
    pub rows: usize,
    /// Smallest relative residual of a kept column against the columns kept before it.
    pub min_kept_residual: f64,
    /// Largest relative residual of a dropped column (below the tolerance).
    pub max_dropped_residual: f64,
    /// Smallest and largest singular value of the stacked base regressor with unit columns.
    pub singular_min: f64,
    /// Largest singular value of the stacked base regressor with unit columns.
    pub singular_max: f64,
    /// Relative residual below which a column counts as dependent.
    pub tolerance: f64,
}

/// The linear parameterization of a model in its base parameters.
#[derive(Clone, Debug)]
pub struct Linear {
    /// What was treated as unknown (parameter names, or body names for trees).
    pub unknown: Vec<String>,
    /// Standard parameters and the forms in them.
    pub forms: StandardForms,
    /// Base parameters, in order: θ.
    pub base: Vec<BaseParameter>,
    /// Separation of the base set.
    pub identifiability: Identifiability,
    /// The inputs q̈ₖ of [`StandardForms::y`].
    pub qdd: Vec<VarId>,
    /// The inputs sign(q̇ₖ) of [`StandardForms::y`] and [`StandardForms::friction`].
    pub sgn: Vec<VarId>,
}

impl Linear {
    /// Number of base parameters.
    pub fn len(&self) -> usize {
        self.base.len()
    }

    /// Whether no parameter is unknown.
    pub fn is_empty(&self) -> bool {
        self.base.is_empty()
    }

    /// The base columns of `form`, `[k][i]` for output `k` and base parameter `i`.
    pub fn columns(&self, form: &LinearForm) -> Vec<Vec<NodeId>> {
        form.coeffs
            .iter()
            .map(|row| self.base.iter().map(|b| row[b.leader]).collect())
            .collect()
    }

    /// The base parameter values θ of the description.
    pub fn theta(&self) -> Vec<f64> {
        self.base.iter().map(|b| b.value).collect()
    }
}

/// Relative residual below which a stacked column counts as a combination of earlier ones.
pub const DEPENDENCE_TOLERANCE: f64 = 1e-12;

/// Upper bound on the monomial terms the polynomial expansion may create, a work limit.
pub const MAX_EXPANSION_TERMS: usize = 2_000_000;

impl Model {
    /// The input variable `name`, declared on first use.
    pub(crate) fn input(&mut self, name: &str) -> VarId {
        let found = self
            .graph
            .vars()
            .iter()
            .position(|v| v.kind == VarKind::Input && v.name == name);
        match found {
            Some(i) => VarId(i as u32),
            None => self.graph.add_var(name, VarKind::Input, None).0,
        }
    }

    /// The linear parameterization for the unknown set `unknown` (parameter names for
    /// hand-written models, body names for trees; `None`: every parameter the dynamics is
    /// polynomial in, every body). [`Model::dynamics`] calls it with [`Model::unknown`].
    pub fn linear(
        &mut self,
        dynamics: &super::Dynamics,
        unknown: Option<&[String]>,
    ) -> Result<Linear, String> {
        let n = self.dof();
        let qdd: Vec<VarId> = (0..n).map(|k| self.input(&format!("qdd{k}"))).collect();
        let sgn: Vec<VarId> = (0..n).map(|k| self.input(&format!("sgn{k}"))).collect();
        let (names, forms) = match self.tree.clone() {
            Some(tree) => {
                let request = TreeRequest {
                    unknown: unknown.map(<[String]>::to_vec),
                    qd: self.qd.clone(),
                    v: dynamics.v.clone(),
                    a: dynamics.a.clone(),
                    qdd: qdd.clone(),
                    sgn: sgn.clone(),
                };
                tree.standard_forms(self, &request)?
            }
            None => self.polynomial_forms(dynamics, unknown, &qdd, &sgn)?,
        };
        let (base, identifiability) = reduce(self, &forms)?;
        Ok(Linear {
            unknown: names,
            forms,
            base,
            identifiability,
            qdd,
            sgn,
        })
    }

    /// Friction f(q̇) = F_v q̇ + F_c sign(q̇) as graph nodes, with sign(q̇ₖ) the variable
    /// `sgn[k]`.
    pub(crate) fn friction_nodes(&mut self, sgn: &[VarId]) -> Vec<NodeId> {
        (0..self.dof())
            .map(|k| {
                let qd = self.graph.var_node(self.qd[k]);
                let s = self.graph.var_node(sgn[k]);
                let (fv, fc) = (self.viscous[k], self.coulomb[k]);
                let a = self.graph.mul(fv, qd);
                let b = self.graph.mul(fc, s);
                self.graph.add(a, b)
            })
            .collect()
    }

    /// Standard forms of a hand-written model: every expression expanded as a polynomial
    /// in the unknown parameters.
    fn polynomial_forms(
        &mut self,
        d: &super::Dynamics,
        unknown: Option<&[String]>,
        qdd: &[VarId],
        sgn: &[VarId],
    ) -> Result<(Vec<String>, StandardForms), String> {
        let n = self.dof();
        let explicit = unknown.map(<[_]>::to_vec);
        let mut unknown_vars: Vec<VarId> = match &explicit {
            Some(names) => {
                let mut vars = Vec::new();
                for name in names {
                    let v = self
                        .params
                        .iter()
                        .copied()
                        .find(|&p| self.graph.var(p).name == *name)
                        .ok_or_else(|| format!("`{name}` is not a parameter of the model"))?;
                    if !vars.contains(&v) {
                        vars.push(v);
                    }
                }
                vars
            }
            None => self.params.clone(),
        };
        unknown_vars.sort();
        // τ(q, q̇, q̇, q̈) + f(q̇): the fused form with v = q̇ and a = q̈.
        let friction = self.friction_nodes(sgn);
        let mut y_out = Vec::with_capacity(n);
        for (k, &fk) in friction.iter().enumerate() {
            let mut terms = Vec::with_capacity(2 * n + 2);
            for (j, (&qddj, &qdj)) in qdd.iter().zip(&self.qd).enumerate() {
                let a = self.graph.var_node(qddj);
                let v = self.graph.var_node(qdj);
                terms.push(self.graph.mul(self.mass[k * n + j], a));
                terms.push(self.graph.mul(d.coriolis[k * n + j], v));
            }
            terms.push(d.gravity[k]);
            terms.push(fk);
            y_out.push(self.graph.sum(terms));
        }
        // With the default set, parameters the dynamics is not polynomial in are known.
        loop {
            let mut expander = Expander::new(&unknown_vars);
            let result = (|| {
                let phi = expander.expand_all(&mut self.graph, &d.tau)?;
                let y = expander.expand_all(&mut self.graph, &y_out)?;
                let gravity = expander.expand_all(&mut self.graph, &d.gravity)?;
                let fr = expander.expand_all(&mut self.graph, &friction)?;
                Ok::<_, NotPolynomial>((phi, y, gravity, fr))
            })();
            match result {
                Ok((phi, y, gravity, fr)) => {
                    let monomials = expander.monomials(&[&phi, &y, &gravity, &fr]);
                    let standard = monomials
                        .iter()
                        .map(|m| StandardParameter {
                            name: monomial_name(&self.graph, m),
                            formula: monomial_name(&self.graph, m),
                            value: m
                                .iter()
                                .map(|&(v, e)| {
                                    self.graph.var(v).value.unwrap_or(0.0).powi(e as i32)
                                })
                                .product(),
                        })
                        .collect();
                    let form = |g: &Graph, p: &[Poly]| to_form(g, p, &monomials);
                    let forms = StandardForms {
                        standard,
                        phi: form(&self.graph, &phi),
                        y: form(&self.graph, &y),
                        gravity: form(&self.graph, &gravity),
                        friction: form(&self.graph, &fr),
                    };
                    let names = unknown_vars
                        .iter()
                        .map(|&v| self.graph.var(v).name.clone())
                        .collect();
                    return Ok((names, forms));
                }
                Err(NotPolynomial::In(v)) if explicit.is_none() => {
                    unknown_vars.retain(|&u| u != v);
                }
                Err(NotPolynomial::In(v)) => {
                    return Err(format!(
                        "the dynamics is not linear in a function of the unknown parameters: `{}` appears inside a function or a denominator",
                        self.graph.var(v).name
                    ))
                }
                Err(NotPolynomial::TooLarge) => {
                    return Err(format!(
                        "expanding the dynamics in the unknown parameters needs more than {MAX_EXPANSION_TERMS} terms"
                    ))
                }
            }
        }
    }
}

/// What a tree needs to build its standard forms.
#[derive(Clone, Debug)]
pub struct TreeRequest {
    /// Unknown body names; `None` for every body.
    pub unknown: Option<Vec<String>>,
    /// Velocity variables (w of Φ, q̇ of Y).
    pub qd: Vec<VarId>,
    /// Inputs v of Φ.
    pub v: Vec<VarId>,
    /// Inputs u of Φ.
    pub a: Vec<VarId>,
    /// Inputs q̈ of Y.
    pub qdd: Vec<VarId>,
    /// Inputs sign(q̇) of Y and of the friction.
    pub sgn: Vec<VarId>,
}

/// A monomial: `(parameter, exponent)` sorted by parameter; empty for the nominal part.
type Monomial = Vec<(VarId, u32)>;
/// A polynomial in the unknown parameters with coefficients as graph nodes.
type Poly = BTreeMap<Monomial, NodeId>;

enum NotPolynomial {
    In(VarId),
    TooLarge,
}

/// Expands graph nodes as polynomials in a set of unknown parameter variables, iteratively
/// in id order (operands before the nodes that use them).
struct Expander {
    unknown: Vec<VarId>,
    memo: BTreeMap<NodeId, Poly>,
    terms: usize,
}

impl Expander {
    fn new(unknown: &[VarId]) -> Expander {
        Expander {
            unknown: unknown.to_vec(),
            memo: BTreeMap::new(),
            terms: 0,
        }
    }

    fn expand_all(&mut self, g: &mut Graph, roots: &[NodeId]) -> Result<Vec<Poly>, NotPolynomial> {
        let seen = g.reachable(roots);
        for (i, &reached) in seen.iter().enumerate() {
            if !reached || self.memo.contains_key(&NodeId(i as u32)) {
                continue;
            }
            let id = NodeId(i as u32);
            let p = self.expand_node(g, id)?;
            self.terms += p.len();
            if self.terms > MAX_EXPANSION_TERMS {
                return Err(NotPolynomial::TooLarge);
            }
            self.memo.insert(id, p);
        }
        Ok(roots.iter().map(|r| self.memo[r].clone()).collect())
    }

    fn constant(id: NodeId) -> Poly {
        let mut p = Poly::new();
        p.insert(Vec::new(), id);
        p
    }

    fn is_constant(p: &Poly) -> bool {
        p.len() == 1 && p.contains_key(&Vec::new()) || p.is_empty()
    }

    /// The first unknown parameter a non-constant polynomial depends on.
    fn culprit(p: &Poly) -> VarId {
        p.keys()
            .find_map(|m| m.first().map(|&(v, _)| v))
            .expect("a non-constant polynomial has a variable")
    }

    fn expand_node(&mut self, g: &mut Graph, id: NodeId) -> Result<Poly, NotPolynomial> {
        let mut independent = true;
        g.for_each_operand(id, |c| independent &= Self::is_constant(&self.memo[&c]));
        if independent && !matches!(g.node(id), Node::Var(_)) {
            return Ok(Self::constant(id));
        }
        let node = g.node(id).clone();
        Ok(match node {
            Node::Const(_) => Self::constant(id),
            Node::Var(v) => {
                if self.unknown.contains(&v) {
                    let mut p = Poly::new();
                    p.insert(vec![(v, 1)], g.one());
                    p
                } else {
                    Self::constant(id)
                }
            }
            Node::Add(c, terms) => {
                let mut acc: BTreeMap<Monomial, Vec<(NodeId, f64)>> = BTreeMap::new();
                if c.get() != 0.0 {
                    let one = g.one();
                    acc.entry(Vec::new()).or_default().push((one, c.get()));
                }
                for &(t, k) in terms.iter() {
                    for (m, &coef) in &self.memo[&t] {
                        acc.entry(m.clone()).or_default().push((coef, k.get()));
                    }
                }
                let mut p = Poly::new();
                for (m, items) in acc {
                    let s = g.sum_scaled(0.0, &items);
                    if s != g.zero() {
                        p.insert(m, s);
                    }
                }
                p
            }
            Node::Mul(factors) => {
                let mut acc = Self::constant(g.one());
                let mut plain: Vec<(NodeId, i32)> = Vec::new();
                for &(b, e) in factors.iter() {
                    let pb = &self.memo[&b];
                    if Self::is_constant(pb) {
                        plain.push((b, e));
                        continue;
                    }
                    if e < 0 {
                        return Err(NotPolynomial::In(Self::culprit(pb)));
                    }
                    let pb = pb.clone();
                    for _ in 0..e {
                        acc = multiply(g, &acc, &pb);
                        if acc.len() > MAX_EXPANSION_TERMS {
                            return Err(NotPolynomial::TooLarge);
                        }
                    }
                }
                let rest = g.product_of_powers(1.0, plain);
                let mut p = Poly::new();
                for (m, c) in acc {
                    let x = g.mul(c, rest);
                    if x != g.zero() {
                        p.insert(m, x);
                    }
                }
                p
            }
            Node::Sin(a) | Node::Cos(a) | Node::Sqrt(a) => {
                let pa = &self.memo[&a];
                if !Self::is_constant(pa) {
                    return Err(NotPolynomial::In(Self::culprit(pa)));
                }
                Self::constant(id)
            }
        })
    }

    /// The monomials of the polynomials (without the nominal one), in the standard order:
    /// total degree descending, then exponents in parameter order, larger first.
    fn monomials(&self, polys: &[&Vec<Poly>]) -> Vec<Monomial> {
        let mut all: Vec<Monomial> = polys
            .iter()
            .flat_map(|ps| ps.iter())
            .flat_map(|p| p.keys().cloned())
            .filter(|m| !m.is_empty())
            .collect();
        all.sort();
        all.dedup();
        let dense = |m: &Monomial| -> Vec<u32> {
            self.unknown
                .iter()
                .map(|v| m.iter().find(|(x, _)| x == v).map_or(0, |&(_, e)| e))
                .collect()
        };
        all.sort_by(|a, b| {
            let da: u32 = a.iter().map(|x| x.1).sum();
            let db: u32 = b.iter().map(|x| x.1).sum();
            db.cmp(&da).then_with(|| dense(b).cmp(&dense(a)))
        });
        all
    }
}

fn multiply(g: &mut Graph, a: &Poly, b: &Poly) -> Poly {
    let mut acc: BTreeMap<Monomial, Vec<NodeId>> = BTreeMap::new();
    for (ma, &ca) in a {
        for (mb, &cb) in b {
            let mut m: BTreeMap<VarId, u32> = ma.iter().copied().collect();
            for &(v, e) in mb {
                *m.entry(v).or_insert(0) += e;
            }
            let prod = g.mul(ca, cb);
            acc.entry(m.into_iter().collect()).or_default().push(prod);
        }
    }
    let zero = g.zero();
    acc.into_iter()
        .map(|(m, items)| (m, g.sum(items)))
        .filter(|&(_, c)| c != zero)
        .collect()
}

fn monomial_name(g: &Graph, m: &Monomial) -> String {
    m.iter()
        .map(|&(v, e)| {
            let name = &g.var(v).name;
            if e == 1 {
                name.clone()
            } else {
                format!("{name}^{e}")
            }
        })
        .collect::<Vec<_>>()
        .join("*")
}

fn to_form(g: &Graph, polys: &[Poly], monomials: &[Monomial]) -> LinearForm {
    LinearForm {
        nominal: polys
            .iter()
            .map(|p| p.get(&Vec::new()).copied().unwrap_or(g.zero()))
            .collect(),
        coeffs: polys
            .iter()
            .map(|p| {
                monomials
                    .iter()
                    .map(|m| p.get(m).copied().unwrap_or(g.zero()))
                    .collect()
            })
            .collect(),
    }
}

/// Deterministic pseudo-random numbers (SplitMix64).
pub(crate) struct SplitMix(u64);

impl SplitMix {
    pub(crate) fn new(seed: u64) -> SplitMix {
        SplitMix(seed)
    }
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub(crate) fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

/// A random assignment of every coordinate, velocity and input (in [−1, 1]).
///
/// The dynamics of a tree is trigonometric in its joint angles and polynomial in its
/// displacements, so a relation between columns that holds over any interval holds for
/// every value, and the interval is chosen for a clear separation, not from the limits: a
/// joint angle is drawn over a full turn (a range of zero width, `<limit lower="0"
/// upper="0">`, would make columns that differ elsewhere look equal), a displacement over
/// its limits within a window of 2 m nearest the origin (limits of ±999999, as published
/// files write for "unlimited", would let q² terms swamp the others). Other coordinates are
/// drawn over their limits (a hand-written model may be undefined outside them), a range of
/// zero width widened by 1 either side, or over [−π, π].
pub(crate) fn random_assignment(model: &Model, rng: &mut SplitMix) -> Vec<f64> {
    use super::CoordinateKind;
    let mut vars = model.graph.default_assignment();
    let turn = (-std::f64::consts::PI, std::f64::consts::PI);
    let tree = model.tree.is_some();
    for (i, v) in model.graph.vars().iter().enumerate() {
        vars[i] = match v.kind {
            VarKind::Parameter => vars[i],
            VarKind::Coordinate(k) => {
                let c = &model.coordinates[k as usize];
                let (lo, hi) = match (c.kind, c.limits) {
                    (CoordinateKind::Revolute, _) if tree => turn,
                    (CoordinateKind::Prismatic, Some((lo, hi))) if tree && hi - lo > 2.0 => {
                        let centre = 0.0f64.clamp(lo + 1.0, hi - 1.0);
                        (centre - 1.0, centre + 1.0)
                    }
                    (_, Some((lo, hi))) if hi > lo => (lo, hi),
                    (_, Some((lo, hi))) => (lo - 1.0, hi + 1.0),
                    (_, None) => turn,
                };
                rng.uniform(lo, hi)
            }
            VarKind::Velocity(_) | VarKind::Input => rng.uniform(-1.0, 1.0),
        };
    }
    vars
}

/// Samples stacked for the base-parameter reduction (at least; more for wide regressors).
pub const REDUCTION_SAMPLES: usize = 200;

/// The base-parameter reduction of [`StandardForms`] (see the module documentation).
fn reduce(
    model: &Model,
    forms: &StandardForms,
) -> Result<(Vec<BaseParameter>, Identifiability), String> {
    let n = model.dof();
    let p = forms.standard.len();
    let samples = REDUCTION_SAMPLES.max(3 * p / n.max(1) + 1);
    let rows = samples * n;
    // Φ and the friction columns together hold every column of the full regressor.
    let mut outputs = Vec::with_capacity(2 * n * p);
    for k in 0..n {
        outputs.extend(&forms.phi.coeffs[k]);
        outputs.extend(&forms.friction.coeffs[k]);
    }
    let mut ev = Evaluator::new(&model.graph, &outputs);
    let mut w = nalgebra::DMatrix::<f64>::zeros(rows, p);
    let mut rng = SplitMix::new(0x005e_ed0f_e1d7);
    for s in 0..samples {
        let vars = random_assignment(model, &mut rng);
        let vals = ev.eval(&model.graph, &vars);
        for k in 0..n {
            for j in 0..p {
                let x = vals[k * 2 * p + j] + vals[k * 2 * p + p + j];
                if !x.is_finite() {
                    return Err(format!(
                        "the regressor is not finite at a sampled state (column `{}`)",
                        forms.standard[j].name
                    ));
                }
                w[(s * n + k, j)] = x;
            }
        }
    }
    let norms: Vec<f64> = (0..p).map(|j| w.column(j).norm()).collect();
    let scale = norms.iter().copied().fold(0.0, f64::max);
    let mut basis: Vec<nalgebra::DVector<f64>> = Vec::new();
    let mut kept = Vec::new();
    let mut dropped = Vec::new();
    let (mut min_kept, mut max_dropped) = (f64::INFINITY, 0.0f64);
    for (j, &norm) in norms.iter().enumerate() {
        if norm <= 1e-14 * scale.max(1e-300) {
            dropped.push(j);
            continue;
        }
        let mut r = w.column(j) / norm;
        for _ in 0..2 {
            for b in &basis {
                let c = b.dot(&r);
                r -= b * c;
            }
        }
        let res = r.norm();
        if res > DEPENDENCE_TOLERANCE {
            min_kept = min_kept.min(res);
            basis.push(r / res);
            kept.push(j);
        } else {
            max_dropped = max_dropped.max(res);
            dropped.push(j);
        }
    }
    // Dropped columns as combinations of kept ones (least squares on unit columns).
    let unit = |j: usize| w.column(j) / norms[j];
    let mut wk = nalgebra::DMatrix::<f64>::zeros(rows, kept.len());
    for (c, &j) in kept.iter().enumerate() {
        wk.set_column(c, &unit(j));
    }
    let mut combination: Vec<Vec<(usize, f64)>> = kept.iter().map(|&j| vec![(j, 1.0)]).collect();
    if kept.is_empty() {
        // No parameter moves the dynamics: nothing to identify.
        return Ok((
            Vec::new(),
            Identifiability {
                samples,
                rows,
                min_kept_residual: f64::INFINITY,
                max_dropped_residual: max_dropped,
                singular_min: 0.0,
                singular_max: 0.0,
                tolerance: DEPENDENCE_TOLERANCE,
            },
        ));
    }
    // The Gram–Schmidt basis Q factors the kept columns, W_k = Q R with R = Qᵀ W_k upper
    // triangular (kept column c lies in the span of the first c + 1 basis vectors), so a
    // dropped column u is W_k x with R x = Qᵀ u. Solving through this factor, whose diagonal
    // is the kept residuals (all above the tolerance), is accurate to round-off; an SVD of
    // the tall stacked W_k is not always (on a 30-coordinate hand, nalgebra's reconstructs
    // W_k only to 5e-9).
    let q = nalgebra::DMatrix::from_columns(&basis);
    let r = q.tr_mul(&wk).upper_triangle();
    let singular = r.singular_values();
    let singular_max = singular.iter().copied().fold(0.0, f64::max);
    let singular_min = singular.iter().copied().fold(f64::INFINITY, f64::min);
    for &j in &dropped {
        if norms[j] <= 1e-14 * scale.max(1e-300) {
            continue;
        }
        let x = r
            .solve_upper_triangular(&q.tr_mul(&unit(j)))
            .ok_or_else(|| "base-parameter reduction failed: singular factor".to_string())?;
        let fit = (&wk * &x - unit(j)).norm();
        if fit > 1e3 * DEPENDENCE_TOLERANCE {
            return Err(format!(
                "base-parameter reduction: column `{}` is neither independent nor a combination of the others (residual {fit:e})",
                forms.standard[j].name
            ));
        }
        for (c, &i) in kept.iter().enumerate() {
            let k = x[c] * norms[j] / norms[i];
            if x[c].abs() > 1e-10 {
                combination[c].push((j, k));
            }
        }
    }
    let base = kept
        .iter()
        .enumerate()
        .map(|(c, &lead)| {
            let comb = &combination[c];
            let value = comb.iter().map(|&(s, k)| k * forms.standard[s].value).sum();
            BaseParameter {
                name: format!("theta{}", c + 1),
                formula: combination_formula(&forms.standard, comb),
                value,
                leader: lead,
                combination: comb.clone(),
            }
        })
        .collect();
    Ok((
        base,
        Identifiability {
            samples,
            rows,
            min_kept_residual: min_kept,
            max_dropped_residual: max_dropped,
            singular_min,
            singular_max,
            tolerance: DEPENDENCE_TOLERANCE,
        },
    ))
}

/// `x` rounded to 12 significant digits for display, so that coefficients that are exact
/// in the description (l1² = 0.0676) read as such; values use the unrounded coefficients.
fn round_sig(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    format!("{x:.11e}").parse().unwrap_or(x)
}

fn combination_formula(standard: &[StandardParameter], comb: &[(usize, f64)]) -> String {
    let mut s = String::new();
    for (i, &(j, k)) in comb.iter().enumerate() {
        let term = standard[j].name.clone();
        let (sign, mag) = if k < 0.0 { ("-", -k) } else { ("+", k) };
        let mag = round_sig(mag);
        let body = if mag == 1.0 {
            term
        } else {
            format!("{mag}*{term}")
        };
        if i == 0 {
            s = if sign == "-" {
                format!("-{body}")
            } else {
                body
            };
        } else {
            s.push_str(&format!(" {sign} {body}"));
        }
    }
    s
}
