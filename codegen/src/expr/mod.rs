//! Hash-consed expression graph.
//!
//! Every expression is a [`NodeId`] into a [`Graph`]. Nodes are interned, so structurally
//! equal expressions share one id, and the graph is append-only, so a node's operands always
//! have smaller ids than the node itself: ascending id order is a topological order.
//!
//! Construction normalises on the fly:
//! - sums are flat, `c + Σ aᵢ tᵢ`, with like terms collected and terms sorted by id;
//! - products are flat, `Π bᵢ^eᵢ` with integer exponents, equal bases merged; a numeric
//!   coefficient of a product lives in the enclosing sum (`3·x·y` is the sum `0 + 3·(x·y)`);
//! - constants fold, neutral and absorbing elements vanish;
//! - `sin(−x) = −sin x`, `cos(−x) = cos x`, and `a·r·sin²x + a·r·cos²x = a·r`.
//!
//! Products of sums are never expanded, which keeps models built from shared kinematic
//! sub-expressions small. All rules that search for partners are bounded by
//! [`Limits`], counted in units of work, never in time, so results are deterministic.

mod diff;
mod dump;
mod eval;
mod schedule;

pub use eval::Evaluator;
pub use schedule::{Op, Operand, Schedule};

use std::collections::{BTreeMap, HashMap};

/// Index of a node in a [`Graph`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub(crate) u32);

impl NodeId {
    /// The node's position in the graph.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Index of a variable (parameter, coordinate, velocity or other input) in a [`Graph`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VarId(pub(crate) u32);

impl VarId {
    /// The variable's position in [`Graph::vars`].
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// What a variable stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum VarKind {
    /// A named model parameter with a numeric value known at generation time.
    Parameter,
    /// Generalized coordinate qᵢ.
    Coordinate(u32),
    /// Generalized velocity q̇ᵢ.
    Velocity(u32),
    /// Any other run-time input, e.g. the vectors `v` and `a` of the fused inverse dynamics.
    Input,
}

/// A variable of the graph.
#[derive(Clone, Debug, PartialEq)]
pub struct Var {
    /// Name used in dumps and, for parameters, in generated code.
    pub name: String,
    /// What it stands for.
    pub kind: VarKind,
    /// Numeric value of a parameter (`None` for inputs).
    pub value: Option<f64>,
}

/// An `f64` that is hashed and compared by its bits (with `-0.0` normalised to `0.0`).
#[derive(Clone, Copy, Debug)]
pub struct Num(u64);

impl Num {
    fn new(x: f64) -> Num {
        Num(if x == 0.0 {
            0.0f64.to_bits()
        } else {
            x.to_bits()
        })
    }
    /// The value.
    pub fn get(self) -> f64 {
        f64::from_bits(self.0)
    }
}

impl PartialEq for Num {
    fn eq(&self, other: &Self) -> bool {
        self.0 == other.0
    }
}
impl Eq for Num {}
impl std::hash::Hash for Num {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.0.hash(state)
    }
}

/// One node of the graph. See the module documentation for the normal forms.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A numeric constant.
    Const(Num),
    /// A variable.
    Var(VarId),
    /// `constant + Σ coefficient·term`; terms are neither constants nor sums, sorted by id.
    Add(Num, Box<[(NodeId, Num)]>),
    /// `Π base^exponent`; bases are neither constants, sums of one scaled term, nor products,
    /// sorted by id; exponents are non-zero.
    Mul(Box<[(NodeId, i32)]>),
    /// Sine.
    Sin(NodeId),
    /// Cosine.
    Cos(NodeId),
    /// Square root.
    Sqrt(NodeId),
}

/// Work limits of the simplifier. Exceeding one never fails: the rule is skipped and the
/// result stays correct, only less simplified. [`Graph::limit_hits`] counts the skips.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Maximum number of nodes before construction reports [`Graph::over_budget`].
    pub max_nodes: usize,
    /// Total work units the trigonometric partner search may spend.
    pub trig_work: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_nodes: 2_000_000,
            trig_work: 20_000_000,
        }
    }
}

/// The expression graph.
#[derive(Clone, Debug)]
pub struct Graph {
    nodes: Vec<Node>,
    index: HashMap<Node, NodeId>,
    vars: Vec<Var>,
    var_nodes: Vec<NodeId>,
    diff_memo: HashMap<(NodeId, VarId), NodeId>,
    limits: Limits,
    trig_work: u64,
    limit_hits: u64,
}

impl Default for Graph {
    fn default() -> Self {
        Graph::new()
    }
}

impl Graph {
    /// An empty graph with default [`Limits`].
    pub fn new() -> Graph {
        Graph::with_limits(Limits::default())
    }

    /// An empty graph with the given limits.
    pub fn with_limits(limits: Limits) -> Graph {
        let mut g = Graph {
            nodes: Vec::new(),
            index: HashMap::new(),
            vars: Vec::new(),
            var_nodes: Vec::new(),
            diff_memo: HashMap::new(),
            limits,
            trig_work: 0,
            limit_hits: 0,
        };
        // Ids 0 and 1 are always the constants 0 and 1.
        g.intern(Node::Const(Num::new(0.0)));
        g.intern(Node::Const(Num::new(1.0)));
        g
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the graph holds only the two built-in constants.
    pub fn is_empty(&self) -> bool {
        self.nodes.len() <= 2
    }

    /// The node behind an id.
    pub fn node(&self, id: NodeId) -> &Node {
        &self.nodes[id.index()]
    }

    /// All variables, indexed by [`VarId::index`].
    pub fn vars(&self) -> &[Var] {
        &self.vars
    }

    /// The variable behind an id.
    pub fn var(&self, v: VarId) -> &Var {
        &self.vars[v.index()]
    }

    /// Whether the node count exceeded [`Limits::max_nodes`].
    pub fn over_budget(&self) -> bool {
        self.nodes.len() > self.limits.max_nodes
    }

    /// How many times a simplification rule was skipped because its work limit was spent.
    pub fn limit_hits(&self) -> u64 {
        self.limit_hits
    }

    fn intern(&mut self, node: Node) -> NodeId {
        if let Some(&id) = self.index.get(&node) {
            return id;
        }
        let id = NodeId(self.nodes.len() as u32);
        self.nodes.push(node.clone());
        self.index.insert(node, id);
        id
    }

    fn lookup(&self, node: &Node) -> Option<NodeId> {
        self.index.get(node).copied()
    }

    /// Declares a variable and returns it with the node that reads it.
    pub fn add_var(&mut self, name: &str, kind: VarKind, value: Option<f64>) -> (VarId, NodeId) {
        let v = VarId(self.vars.len() as u32);
        self.vars.push(Var {
            name: name.to_string(),
            kind,
            value,
        });
        let n = self.intern(Node::Var(v));
        self.var_nodes.push(n);
        (v, n)
    }

    /// The node that reads variable `v`.
    pub fn var_node(&self, v: VarId) -> NodeId {
        self.var_nodes[v.index()]
    }

    /// The constant `0`.
    pub fn zero(&self) -> NodeId {
        NodeId(0)
    }

    /// The constant `1`.
    pub fn one(&self) -> NodeId {
        NodeId(1)
    }

    /// A numeric constant.
    pub fn constant(&mut self, x: f64) -> NodeId {
        self.intern(Node::Const(Num::new(x)))
    }

    /// The value of a constant node.
    pub fn as_const(&self, id: NodeId) -> Option<f64> {
        match self.node(id) {
            Node::Const(c) => Some(c.get()),
            _ => None,
        }
    }

    /// Splits `id` into `coefficient · rest`, where `rest` is not a scaled single term.
    fn split_coeff(&self, id: NodeId) -> (f64, NodeId) {
        match self.node(id) {
            Node::Add(c, terms) if c.get() == 0.0 && terms.len() == 1 => {
                (terms[0].1.get(), terms[0].0)
            }
            _ => (1.0, id),
        }
    }

    /// `k · id`.
    pub fn scale(&mut self, k: f64, id: NodeId) -> NodeId {
        self.sum_scaled(0.0, &[(id, k)])
    }

    /// `a + b`.
    pub fn add(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.sum_scaled(0.0, &[(a, 1.0), (b, 1.0)])
    }

    /// `a − b`.
    pub fn sub(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.sum_scaled(0.0, &[(a, 1.0), (b, -1.0)])
    }

    /// `−a`.
    pub fn neg(&mut self, a: NodeId) -> NodeId {
        self.scale(-1.0, a)
    }

    /// Sum of all items.
    pub fn sum<I: IntoIterator<Item = NodeId>>(&mut self, items: I) -> NodeId {
        let v: Vec<(NodeId, f64)> = items.into_iter().map(|i| (i, 1.0)).collect();
        self.sum_scaled(0.0, &v)
    }

    /// `constant + Σ kᵢ·xᵢ`, normalised.
    pub fn sum_scaled(&mut self, constant: f64, items: &[(NodeId, f64)]) -> NodeId {
        let mut c = constant;
        let mut terms: BTreeMap<NodeId, f64> = BTreeMap::new();
        for &(id, k) in items {
            if k == 0.0 {
                continue;
            }
            match self.node(id) {
                Node::Const(v) => c += k * v.get(),
                Node::Add(c2, ts) => {
                    c += k * c2.get();
                    for &(t, kt) in ts.iter() {
                        *terms.entry(t).or_insert(0.0) += k * kt.get();
                    }
                }
                _ => *terms.entry(id).or_insert(0.0) += k,
            }
        }
        terms.retain(|_, k| *k != 0.0);
        if terms.len() >= 2 {
            self.pythagoras(&mut c, &mut terms);
        }
        if terms.is_empty() {
            return self.constant(c);
        }
        if c == 0.0 && terms.len() == 1 {
            let (&t, &k) = terms.iter().next().expect("one term");
            if k == 1.0 {
                return t;
            }
        }
        let ts: Box<[(NodeId, Num)]> = terms.into_iter().map(|(t, k)| (t, Num::new(k))).collect();
        self.intern(Node::Add(Num::new(c), ts))
    }

    /// `Σ kᵢ·xᵢ` like [`Graph::sum_scaled`], but a sum among the items stays one term
    /// instead of being merged into this one: `k₁ (a + b) + k₂ (c + d)` costs three
    /// operations on the two sums, where the merged `k₁ a + k₁ b + k₂ c + k₂ d` would cost
    /// those of both sums again. Constants and scaled single terms are still folded.
    pub fn sum_grouped(&mut self, items: &[(NodeId, f64)]) -> NodeId {
        let mut c = 0.0;
        let mut terms: BTreeMap<NodeId, f64> = BTreeMap::new();
        for &(id, k) in items {
            if k == 0.0 {
                continue;
            }
            if let Node::Const(v) = self.node(id) {
                c += k * v.get();
                continue;
            }
            let (kc, rest) = self.split_coeff(id);
            *terms.entry(rest).or_insert(0.0) += k * kc;
        }
        terms.retain(|_, k| *k != 0.0);
        if terms.len() <= 1 {
            let items: Vec<(NodeId, f64)> = terms.into_iter().collect();
            return self.sum_scaled(c, &items);
        }
        let ts: Box<[(NodeId, Num)]> = terms.into_iter().map(|(t, k)| (t, Num::new(k))).collect();
        self.intern(Node::Add(Num::new(c), ts))
    }

    /// Applies `k·r·sin²x + k·r·cos²x = k·r` inside a sum being built.
    fn pythagoras(&mut self, c: &mut f64, terms: &mut BTreeMap<NodeId, f64>) {
        let candidates: Vec<NodeId> = terms
            .keys()
            .copied()
            .filter(|&t| self.has_sin_squared(t))
            .collect();
        for t in candidates {
            let Some(&k) = terms.get(&t) else { continue };
            let Node::Mul(fs) = self.node(t).clone() else {
                continue;
            };
            for (pos, &(base, e)) in fs.iter().enumerate() {
                if e != 2 {
                    continue;
                }
                let Node::Sin(x) = *self.node(base) else {
                    continue;
                };
                let cost = fs.len() as u64 + 1;
                if self.trig_work + cost > self.limits.trig_work {
                    self.limit_hits += 1;
                    return;
                }
                self.trig_work += cost;
                let Some(cos_node) = self.lookup(&Node::Cos(x)) else {
                    continue;
                };
                // The partner: the same product with sin²x replaced by cos²x.
                let mut partner: Vec<(NodeId, i32)> = fs.to_vec();
                partner[pos] = (cos_node, 2);
                partner.sort();
                let partner_node = if partner.len() == 1 && partner[0].1 == 1 {
                    Some(partner[0].0)
                } else {
                    self.lookup(&Node::Mul(partner.into_boxed_slice()))
                };
                let Some(p) = partner_node else { continue };
                if terms.get(&p) != Some(&k) {
                    continue;
                }
                terms.remove(&t);
                terms.remove(&p);
                let rest: Vec<(NodeId, i32)> = fs
                    .iter()
                    .enumerate()
                    .filter(|&(i, _)| i != pos)
                    .map(|(_, &f)| f)
                    .collect();
                if rest.is_empty() {
                    *c += k;
                } else {
                    let r = self.product_of_powers(1.0, rest);
                    let (kr, r) = self.split_coeff(r);
                    match self.node(r) {
                        Node::Const(v) => *c += k * kr * v.get(),
                        _ => *terms.entry(r).or_insert(0.0) += k * kr,
                    }
                    terms.retain(|_, k| *k != 0.0);
                }
                break;
            }
        }
    }

    fn has_sin_squared(&self, t: NodeId) -> bool {
        match self.node(t) {
            Node::Mul(fs) => fs
                .iter()
                .any(|&(b, e)| e == 2 && matches!(self.node(b), Node::Sin(_))),
            _ => false,
        }
    }

    /// `a · b`.
    pub fn mul(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.product_of_powers(1.0, vec![(a, 1), (b, 1)])
    }

    /// Product of all items.
    pub fn product<I: IntoIterator<Item = NodeId>>(&mut self, items: I) -> NodeId {
        let v: Vec<(NodeId, i32)> = items.into_iter().map(|i| (i, 1)).collect();
        self.product_of_powers(1.0, v)
    }

    /// `a^n` for an integer `n`.
    pub fn powi(&mut self, a: NodeId, n: i32) -> NodeId {
        self.product_of_powers(1.0, vec![(a, n)])
    }

    /// `a / b`.
    pub fn div(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.product_of_powers(1.0, vec![(a, 1), (b, -1)])
    }

    /// `k · Π baseᵢ^eᵢ`, normalised.
    pub fn product_of_powers(&mut self, k: f64, items: Vec<(NodeId, i32)>) -> NodeId {
        let mut coeff = k;
        let mut factors: BTreeMap<NodeId, i64> = BTreeMap::new();
        let mut stack: Vec<(NodeId, i64)> = items.into_iter().map(|(b, e)| (b, e as i64)).collect();
        while let Some((id, e)) = stack.pop() {
            if e == 0 {
                continue;
            }
            match self.node(id) {
                Node::Const(v) => coeff *= powi_f64(v.get(), e),
                Node::Mul(fs) => {
                    for &(b, eb) in fs.iter() {
                        stack.push((b, eb as i64 * e));
                    }
                }
                _ => {
                    let (kc, rest) = self.split_coeff(id);
                    if rest != id {
                        coeff *= powi_f64(kc, e);
                        stack.push((rest, e));
                    } else {
                        *factors.entry(id).or_insert(0) += e;
                    }
                }
            }
        }
        // sqrt(u)^e = u^(e/2) · sqrt(u)^(e mod 2)
        let sqrt_bases: Vec<(NodeId, i64)> = factors
            .iter()
            .filter(|&(&b, &e)| e.abs() >= 2 && matches!(self.node(b), Node::Sqrt(_)))
            .map(|(&b, &e)| (b, e))
            .collect();
        if !sqrt_bases.is_empty() {
            let mut again: Vec<(NodeId, i32)> = Vec::new();
            for (b, e) in sqrt_bases {
                let Node::Sqrt(u) = *self.node(b) else {
                    unreachable!()
                };
                factors.remove(&b);
                again.push((u, (e / 2) as i32));
                if e % 2 != 0 {
                    again.push((b, (e % 2) as i32));
                }
            }
            again.extend(factors.iter().map(|(&b, &e)| (b, e as i32)));
            return self.product_of_powers(coeff, again);
        }
        factors.retain(|_, e| *e != 0);
        if coeff == 0.0 || factors.is_empty() {
            return self.constant(coeff);
        }
        let body = if factors.len() == 1 && *factors.values().next().expect("one") == 1 {
            *factors.keys().next().expect("one")
        } else {
            let fs: Box<[(NodeId, i32)]> =
                factors.into_iter().map(|(b, e)| (b, e as i32)).collect();
            self.intern(Node::Mul(fs))
        };
        if coeff == 1.0 {
            body
        } else {
            self.intern(Node::Add(
                Num::new(0.0),
                Box::new([(body, Num::new(coeff))]),
            ))
        }
    }

    /// `sin a`.
    pub fn sin(&mut self, a: NodeId) -> NodeId {
        if let Some(v) = self.as_const(a) {
            return self.constant(v.sin());
        }
        let (k, r) = self.split_coeff(a);
        if k < 0.0 {
            let pos = self.scale(-k, r);
            let s = self.intern(Node::Sin(pos));
            return self.neg(s);
        }
        self.intern(Node::Sin(a))
    }

    /// `cos a`.
    pub fn cos(&mut self, a: NodeId) -> NodeId {
        if let Some(v) = self.as_const(a) {
            return self.constant(v.cos());
        }
        let (k, r) = self.split_coeff(a);
        if k < 0.0 {
            let pos = self.scale(-k, r);
            return self.intern(Node::Cos(pos));
        }
        self.intern(Node::Cos(a))
    }

    /// `√a`.
    pub fn sqrt(&mut self, a: NodeId) -> NodeId {
        if let Some(v) = self.as_const(a) {
            if v >= 0.0 {
                return self.constant(v.sqrt());
            }
        }
        // sqrt(x²) is |x|, which the graph cannot express: it stays a square root.
        self.intern(Node::Sqrt(a))
    }

    /// Whether `id` depends on variable `v`.
    pub fn depends_on(&self, id: NodeId, v: VarId) -> bool {
        let target = self.var_nodes[v.index()];
        if id < target {
            return false;
        }
        let mut seen = vec![false; id.index() + 1];
        let mut stack = vec![id];
        while let Some(n) = stack.pop() {
            if n == target {
                return true;
            }
            if n < target || seen[n.index()] {
                continue;
            }
            seen[n.index()] = true;
            self.for_each_operand(n, |c| stack.push(c));
        }
        false
    }

    /// Calls `f` on every operand of `id`.
    pub fn for_each_operand(&self, id: NodeId, mut f: impl FnMut(NodeId)) {
        match self.node(id) {
            Node::Const(_) | Node::Var(_) => {}
            Node::Add(_, ts) => ts.iter().for_each(|&(t, _)| f(t)),
            Node::Mul(fs) => fs.iter().for_each(|&(b, _)| f(b)),
            Node::Sin(a) | Node::Cos(a) | Node::Sqrt(a) => f(*a),
        }
    }

    /// Marks every node reachable from `roots`; the result is indexed by node id.
    pub fn reachable(&self, roots: &[NodeId]) -> Vec<bool> {
        let max = roots.iter().map(|r| r.index() + 1).max().unwrap_or(0);
        let mut seen = vec![false; max];
        let mut stack: Vec<NodeId> = roots.to_vec();
        while let Some(n) = stack.pop() {
            if seen[n.index()] {
                continue;
            }
            seen[n.index()] = true;
            self.for_each_operand(n, |c| stack.push(c));
        }
        seen
    }
}

/// `x^e` for an integer exponent by repeated squaring (deterministic, no libm).
fn powi_f64(x: f64, e: i64) -> f64 {
    let mut base = if e < 0 { 1.0 / x } else { x };
    let mut n = e.unsigned_abs();
    let mut acc = 1.0;
    while n > 0 {
        if n & 1 == 1 {
            acc *= base;
        }
        base *= base;
        n >>= 1;
    }
    acc
}

#[cfg(test)]
mod tests;
