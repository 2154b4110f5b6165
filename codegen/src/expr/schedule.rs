//! Linearisation of a set of outputs into a static single-assignment schedule.
//!
//! Hash-consing already shares every common sub-expression, so elimination of common
//! sub-expressions here is a matter of giving each shared node one temporary. The order is
//! ascending node id restricted to the nodes the outputs need: deterministic, and
//! topological because operands are older than the nodes that use them.

use super::{Graph, Node, NodeId, VarId, VarKind};

/// A value an operation reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Operand {
    /// A numeric literal.
    Const(f64),
    /// A variable of the graph.
    Var(VarId),
    /// The result of operation `i` of the schedule.
    Temp(usize),
}

/// One operation of a [`Schedule`]; its result is the next temporary.
#[derive(Clone, Debug, PartialEq)]
pub enum Op {
    /// `constant + Σ coefficient·operand`.
    Sum {
        /// The constant term.
        constant: f64,
        /// Operands with their coefficients.
        terms: Vec<(Operand, f64)>,
    },
    /// `Π num^e / Π den^e` with positive exponents.
    Product {
        /// Numerator factors and exponents.
        num: Vec<(Operand, u32)>,
        /// Denominator factors and exponents.
        den: Vec<(Operand, u32)>,
    },
    /// Sine.
    Sin(Operand),
    /// Cosine.
    Cos(Operand),
    /// Square root.
    Sqrt(Operand),
}

/// Straight-line code for a list of outputs.
#[derive(Clone, Debug, PartialEq)]
pub struct Schedule {
    /// Operations in execution order; operation `i` defines temporary `i`.
    pub ops: Vec<Op>,
    /// Where each requested output is found.
    pub outputs: Vec<Operand>,
    /// The graph node each operation computes.
    pub nodes: Vec<NodeId>,
}

impl Schedule {
    /// Builds the schedule of `outputs`.
    pub fn new(graph: &Graph, outputs: &[NodeId]) -> Schedule {
        let seen = graph.reachable(outputs);
        let mut slot: Vec<Option<Operand>> = vec![None; seen.len()];
        let mut ops = Vec::new();
        let mut nodes = Vec::new();
        for i in 0..seen.len() {
            if !seen[i] {
                continue;
            }
            let n = NodeId(i as u32);
            let get = |id: NodeId| slot[id.index()].expect("operand scheduled before use");
            let op = match graph.node(n) {
                Node::Const(c) => {
                    slot[i] = Some(Operand::Const(c.get()));
                    continue;
                }
                Node::Var(v) => {
                    slot[i] = Some(Operand::Var(*v));
                    continue;
                }
                Node::Add(c, ts) => Op::Sum {
                    constant: c.get(),
                    terms: ts.iter().map(|&(t, k)| (get(t), k.get())).collect(),
                },
                Node::Mul(fs) => {
                    let mut num = Vec::new();
                    let mut den = Vec::new();
                    for &(b, e) in fs.iter() {
                        if e > 0 {
                            num.push((get(b), e as u32));
                        } else {
                            den.push((get(b), e.unsigned_abs()));
                        }
                    }
                    Op::Product { num, den }
                }
                Node::Sin(a) => Op::Sin(get(*a)),
                Node::Cos(a) => Op::Cos(get(*a)),
                Node::Sqrt(a) => Op::Sqrt(get(*a)),
            };
            slot[i] = Some(Operand::Temp(ops.len()));
            ops.push(op);
            nodes.push(n);
        }
        let outputs = outputs
            .iter()
            .map(|o| slot[o.index()].expect("output scheduled"))
            .collect();
        Schedule {
            ops,
            outputs,
            nodes,
        }
    }

    /// Which operations are left at run time: those that read a variable other than a
    /// parameter, directly or through another such operation. Emitted parameters are
    /// constants, so the compiler folds the operations on parameters and constants alone.
    pub fn dynamic(&self, graph: &Graph) -> Vec<bool> {
        let mut dynamic = vec![false; self.ops.len()];
        for (i, op) in self.ops.iter().enumerate() {
            let reads = |o: &Operand| match o {
                Operand::Var(v) => graph.var(*v).kind != VarKind::Parameter,
                Operand::Temp(t) => dynamic[*t],
                Operand::Const(_) => false,
            };
            dynamic[i] = match op {
                Op::Sum { terms, .. } => terms.iter().any(|(o, _)| reads(o)),
                Op::Product { num, den } => num.iter().chain(den).any(|(o, _)| reads(o)),
                Op::Sin(o) | Op::Cos(o) | Op::Sqrt(o) => reads(o),
            };
        }
        dynamic
    }

    /// The additions, subtractions, multiplications and divisions left at run time, as
    /// the emitter writes them: in a sum, one addition fewer than its terms, one for a
    /// constant, and one product for each group of terms whose coefficient has the same
    /// magnitude other than 1 (`k * (a + b − c)`, at most `max_group` terms to a group);
    /// in a product, one multiplication fewer than its factors and one division.
    pub fn arithmetic(&self, graph: &Graph, max_group: usize) -> usize {
        let dynamic = self.dynamic(graph);
        let mut total = 0;
        for (op, &d) in self.ops.iter().zip(&dynamic) {
            if !d {
                continue;
            }
            total += match op {
                Op::Sum { constant, terms } => {
                    let mut sizes: Vec<(u64, usize)> = Vec::new();
                    for (_, k) in terms {
                        let mag = k.abs();
                        if mag == 1.0 {
                            continue;
                        }
                        match sizes.iter_mut().find(|(m, _)| *m == mag.to_bits()) {
                            Some((_, n)) => *n += 1,
                            None => sizes.push((mag.to_bits(), 1)),
                        }
                    }
                    let scaled: usize = sizes.iter().map(|(_, n)| n.div_ceil(max_group)).sum();
                    terms.len().saturating_sub(1) + usize::from(*constant != 0.0) + scaled
                }
                Op::Product { num, den } => {
                    let n: usize = num.iter().map(|(_, e)| *e as usize).sum();
                    let m: usize = den.iter().map(|(_, e)| *e as usize).sum();
                    n.saturating_sub(1) + m.saturating_sub(1) + usize::from(m > 0)
                }
                Op::Sin(_) | Op::Cos(_) | Op::Sqrt(_) => 0,
            };
        }
        total
    }

    /// How many times each temporary is read (by operations and outputs).
    pub fn use_counts(&self) -> Vec<usize> {
        let mut uses = vec![0usize; self.ops.len()];
        let mut count = |o: &Operand| {
            if let Operand::Temp(t) = o {
                uses[*t] += 1;
            }
        };
        for op in &self.ops {
            match op {
                Op::Sum { terms, .. } => terms.iter().for_each(|(o, _)| count(o)),
                Op::Product { num, den } => {
                    num.iter().chain(den.iter()).for_each(|(o, _)| count(o))
                }
                Op::Sin(o) | Op::Cos(o) | Op::Sqrt(o) => count(o),
            }
        }
        self.outputs.iter().for_each(&mut count);
        uses
    }
}
