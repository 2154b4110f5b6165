//! Readable text forms of expressions: infix for single expressions, an SSA listing for
//! schedules.

use super::{Graph, Node, NodeId, Op, Operand, Schedule};
use std::fmt::Write;

/// Pending output of [`Graph::infix`]: literal text, or a node in a precedence context.
enum Infix {
    Text(String),
    Node(NodeId, u8),
}

impl Graph {
    /// Infix text of an expression, e.g. `m2*l1*lc2*cos(q2) + I2`.
    ///
    /// Shared sub-expressions are written out each time; use [`Graph::dump`] for large ones.
    /// The text is produced with an explicit work stack, so deep expressions cannot
    /// overflow the call stack.
    pub fn infix(&self, e: NodeId) -> String {
        let mut out = String::new();
        // `prec`: 0 = sum context, 1 = product factor, 2 = power base.
        let mut work = vec![Infix::Node(e, 0)];
        while let Some(item) = work.pop() {
            match item {
                Infix::Text(t) => out.push_str(&t),
                Infix::Node(e, prec) => self.infix_step(e, prec, &mut out, &mut work),
            }
        }
        out
    }

    /// Writes what of `e` precedes its first operand and pushes the rest (in reverse).
    fn infix_step(&self, e: NodeId, prec: u8, out: &mut String, work: &mut Vec<Infix>) {
        let mut items: Vec<Infix> = Vec::new();
        match self.node(e) {
            Node::Const(c) => {
                let v = c.get();
                if v < 0.0 && prec > 0 {
                    let _ = write!(out, "({v:?})");
                } else {
                    let _ = write!(out, "{v:?}");
                }
            }
            Node::Var(v) => out.push_str(&self.var(*v).name),
            Node::Add(c, ts) => {
                let paren = prec > 0;
                if paren {
                    out.push('(');
                }
                for (i, &(t, k)) in ts.iter().enumerate() {
                    let k = k.get();
                    let lead = if i == 0 {
                        if k == -1.0 {
                            "-".to_string()
                        } else if k != 1.0 {
                            format!("{k:?}*")
                        } else {
                            String::new()
                        }
                    } else if k == 1.0 {
                        " + ".to_string()
                    } else if k == -1.0 {
                        " - ".to_string()
                    } else if k < 0.0 {
                        format!(" - {:?}*", -k)
                    } else {
                        format!(" + {k:?}*")
                    };
                    items.push(Infix::Text(lead));
                    items.push(Infix::Node(t, 1));
                }
                let c = c.get();
                if c > 0.0 {
                    items.push(Infix::Text(format!(" + {c:?}")));
                } else if c < 0.0 {
                    items.push(Infix::Text(format!(" - {:?}", -c)));
                }
                if paren {
                    items.push(Infix::Text(")".into()));
                }
            }
            Node::Mul(fs) => {
                if prec > 1 {
                    out.push('(');
                }
                for (i, &(b, p)) in fs.iter().enumerate() {
                    if i > 0 {
                        items.push(Infix::Text("*".into()));
                    }
                    if p == 1 {
                        items.push(Infix::Node(b, 1));
                    } else {
                        items.push(Infix::Node(b, 2));
                        items.push(Infix::Text(format!("^{p}")));
                    }
                }
                if prec > 1 {
                    items.push(Infix::Text(")".into()));
                }
            }
            Node::Sin(a) | Node::Cos(a) | Node::Sqrt(a) => {
                let f = match self.node(e) {
                    Node::Sin(_) => "sin(",
                    Node::Cos(_) => "cos(",
                    _ => "sqrt(",
                };
                out.push_str(f);
                items.push(Infix::Node(*a, 0));
                items.push(Infix::Text(")".into()));
            }
        }
        work.extend(items.into_iter().rev());
    }

    /// SSA listing of the schedule of `outputs`, one line per temporary, then the outputs
    /// under the given labels.
    pub fn dump(&self, outputs: &[(String, NodeId)]) -> String {
        let ids: Vec<NodeId> = outputs.iter().map(|(_, n)| *n).collect();
        let s = Schedule::new(self, &ids);
        let mut out = String::new();
        let name = |o: &Operand| match o {
            Operand::Const(c) => format!("{c:?}"),
            Operand::Var(v) => self.var(*v).name.clone(),
            Operand::Temp(t) => format!("t{t}"),
        };
        for (i, op) in s.ops.iter().enumerate() {
            let rhs = match op {
                Op::Sum { constant, terms } => {
                    let mut parts: Vec<String> = terms
                        .iter()
                        .map(|(o, k)| {
                            if *k == 1.0 {
                                name(o)
                            } else {
                                format!("{k:?}*{}", name(o))
                            }
                        })
                        .collect();
                    if *constant != 0.0 {
                        parts.push(format!("{constant:?}"));
                    }
                    parts.join(" + ")
                }
                Op::Product { num, den } => {
                    let f = |v: &[(Operand, u32)]| {
                        v.iter()
                            .map(|(o, e)| {
                                if *e == 1 {
                                    name(o)
                                } else {
                                    format!("{}^{e}", name(o))
                                }
                            })
                            .collect::<Vec<_>>()
                            .join("*")
                    };
                    if den.is_empty() {
                        f(num)
                    } else if num.is_empty() {
                        format!("1/({})", f(den))
                    } else {
                        format!("{}/({})", f(num), f(den))
                    }
                }
                Op::Sin(o) => format!("sin({})", name(o)),
                Op::Cos(o) => format!("cos({})", name(o)),
                Op::Sqrt(o) => format!("sqrt({})", name(o)),
            };
            let _ = writeln!(out, "t{i} = {rhs}");
        }
        for ((label, _), o) in outputs.iter().zip(&s.outputs) {
            let _ = writeln!(out, "{label} = {}", name(o));
        }
        out
    }
}
