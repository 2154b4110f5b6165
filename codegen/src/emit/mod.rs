//! Emission of one generated module per model: named parameter constants, coordinate
//! metadata and an implementation of `eldyn_runtime::Model` in straight-line code.

mod chain;
mod hoist;
pub mod names;
mod regressor;
mod solve;

pub use chain::MAX_CHAIN;

use crate::diag::Diagnostic;
use crate::expr::{Graph, NodeId, Op, Operand, Schedule, VarId, VarKind};
use crate::model::{CoordinateKind, Dynamics, Model};
use names::Namer;
use proc_macro2::{Group, Ident, Literal, Span, TokenStream, TokenTree};
use quote::{format_ident, quote};
use std::cell::RefCell;
use std::collections::HashMap;

/// The scheduled operation count of each generated function, by function name.
pub type Operations = Vec<(&'static str, usize)>;

/// Two measures of the cost of each generated function, in emission order.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Costs {
    /// Scheduled operations, one per `let` or module constant `K…` a function reads (the
    /// module's `OPERATIONS`).
    pub operations: Operations,
    /// Run-time arithmetic: the additions, subtractions, multiplications and divisions of
    /// the emitted code, without those the compiler folds on the named parameters alone
    /// (see [`Schedule::dynamic`]) and without the calls of `sin_cos`, `sin`, `cos` and
    /// `sqrt`. One
    /// operation may hold many of them: a sum of scaled terms is one operation, and a
    /// transform through a general rotation is a few such sums. For `solve_mass`, its
    /// single products, subtractions and divisions, as in `operations`.
    pub arithmetic: Operations,
}

/// Version of the generator, written into every `@generated` header.
pub const GENERATOR_VERSION: &str = env!("CARGO_PKG_VERSION");

/// The start of a header line of a generated module that carries a warning about its
/// description (see [`Model::massless_warning`](crate::model::Model::massless_warning)).
pub const WARNING_PREFIX: &str = "// Warning: ";

/// A float literal token; fails for non-finite values.
fn lit(x: f64, what: &str) -> Result<TokenStream, String> {
    if !x.is_finite() {
        return Err(format!("{what} is not finite ({x})"));
    }
    let l = Literal::f64_unsuffixed(x.abs());
    Ok(if x < 0.0 || (x == 0.0 && x.is_sign_negative()) {
        quote!((-#l))
    } else {
        quote!(#l)
    })
}

/// How variables are spelled in generated code.
struct VarNames {
    tokens: Vec<TokenStream>,
    /// Operations on the parameters alone, written once for the module.
    shared: RefCell<Shared>,
}

/// Module-level constants computed from the parameter constants and literals alone.
///
/// Every function reads what it shares with the others from here, so the text of a
/// module holds each such operation once; the compiler evaluates them either way (IEEE
/// arithmetic in a `const` rounds exactly as at run time).
struct Shared {
    /// The prefix of their names, chosen to differ from every parameter constant.
    prefix: String,
    /// The constant of each node written so far.
    index: HashMap<NodeId, Ident>,
    /// Their definitions, in the order first needed: each after those it reads; then the
    /// named literals.
    defs: Vec<TokenStream>,
    /// How many of `defs` are named literals.
    literals: usize,
}

impl Shared {
    fn new(param_idents: &[(VarId, Ident)]) -> Shared {
        // `K0`, `K1`, …, with more `K`s while a parameter is spelled that way.
        let mut prefix = String::from("K");
        while param_idents.iter().any(|(_, id)| {
            let s = id.to_string();
            s.len() > prefix.len()
                && s.starts_with(&prefix)
                && s[prefix.len()..].bytes().all(|b| b.is_ascii_digit())
        }) {
            prefix.push('K');
        }
        Shared {
            prefix,
            index: HashMap::new(),
            defs: Vec::new(),
            literals: 0,
        }
    }

    /// The constant holding `node`, defined by `rhs` when it is new.
    fn constant(&mut self, node: NodeId, rhs: TokenStream) -> Ident {
        if let Some(id) = self.index.get(&node) {
            return id.clone();
        }
        let id = format_ident!("{}{}", self.prefix, self.defs.len());
        self.defs.push(quote!(const #id: f64 = #rhs;));
        self.index.insert(node, id.clone());
        id
    }

    /// Names the long literals that recur in `streams` (at least [`RECURRING_USES`]
    /// times, each at least [`RECURRING_DIGITS`] characters: the entries of a rotation
    /// by an angle that is not a right angle, and their products), as constants after
    /// the operations, and spells them so in `streams` and in the operations.
    fn name_recurring(&mut self, streams: &mut [&mut TokenStream]) {
        fn count(
            ts: &TokenStream,
            seen: &mut Vec<(String, Literal, usize)>,
            at: &mut HashMap<String, usize>,
        ) {
            for t in ts.clone() {
                match t {
                    TokenTree::Group(g) => count(&g.stream(), seen, at),
                    TokenTree::Literal(l) => {
                        let s = l.to_string();
                        let numeric = s.starts_with(|c: char| c.is_ascii_digit());
                        if numeric && s.len() >= RECURRING_DIGITS && s.contains('.') {
                            let k = *at.entry(s.clone()).or_insert_with(|| {
                                seen.push((s, l, 0));
                                seen.len() - 1
                            });
                            seen[k].2 += 1;
                        }
                    }
                    _ => {}
                }
            }
        }
        fn spell(ts: TokenStream, named: &HashMap<String, Ident>) -> TokenStream {
            ts.into_iter()
                .map(|t| match t {
                    TokenTree::Group(g) => {
                        let mut h = Group::new(g.delimiter(), spell(g.stream(), named));
                        h.set_span(g.span());
                        TokenTree::Group(h)
                    }
                    TokenTree::Literal(l) => match named.get(&l.to_string()) {
                        Some(id) => TokenTree::Ident(id.clone()),
                        None => TokenTree::Literal(l),
                    },
                    t => t,
                })
                .collect()
        }
        let (mut seen, mut at) = (Vec::new(), HashMap::new());
        for ts in streams.iter() {
            count(ts, &mut seen, &mut at);
        }
        for d in &self.defs {
            count(d, &mut seen, &mut at);
        }
        let mut named = HashMap::new();
        let mut defs = Vec::new();
        for (s, l, uses) in seen {
            if uses < RECURRING_USES {
                continue;
            }
            let id = format_ident!("{}{}", self.prefix, self.defs.len() + defs.len());
            defs.push(quote!(const #id: f64 = #l;));
            named.insert(s, id);
        }
        if named.is_empty() {
            return;
        }
        for ts in streams.iter_mut() {
            **ts = spell(std::mem::take(*ts), &named);
        }
        for d in &mut self.defs {
            *d = spell(std::mem::take(d), &named);
        }
        self.literals = defs.len();
        self.defs.extend(defs);
    }

    /// The definitions, the first documented for the group.
    fn items(&self) -> TokenStream {
        let Some((first, rest)) = self.defs.split_first() else {
            return TokenStream::new();
        };
        let last = self.defs.len() - 1;
        let p = &self.prefix;
        let ops = self.defs.len() - self.literals;
        let what = match (ops, self.literals) {
            (0, _) => "literals that recur in the functions below".to_string(),
            (_, 0) => "operations on the parameter constants alone, shared by the functions \
                       below and evaluated by the compiler"
                .to_string(),
            _ => format!(
                "operations on the parameter constants alone, shared by the functions \
                 below and evaluated by the compiler; from `{p}{ops}`, literals that recur in \
                 them"
            ),
        };
        // Doc lines of at most about 90 characters, as the rest of the module's docs.
        let mut lines: Vec<String> = vec![String::new()];
        for word in format!("`{p}0` to `{p}{last}`: {what}.").split(' ') {
            let line = lines.last_mut().expect("one line at least");
            if line.len() + word.len() > 88 && !line.is_empty() {
                lines.push(format!(" {word}"));
            } else {
                line.push(' ');
                line.push_str(word);
            }
        }
        quote!(#(#[doc = #lines])* #first #(#rest)*)
    }
}

/// A literal written at least this many times in a module is named (see
/// [`Shared::name_recurring`]).
const RECURRING_USES: usize = 64;
/// Only literals spelled with at least this many characters are named.
const RECURRING_DIGITS: usize = 18;

impl VarNames {
    fn new(
        graph: &Graph,
        param_idents: &[(VarId, Ident)],
        coordinate_names: &[String],
    ) -> VarNames {
        // Locals are named after the coordinates where possible (`q2`, `q2_dot`); temporaries
        // are `t<k>`, the fused inputs `v<k>`/`a<k>` and the kinetic energy's matrix `m`, so
        // those spellings are avoided, and so are the functions the bodies call, which a
        // local of the same name would hide: the math functions and the module's own
        // `friction` and `mass_matrix`.
        let mut namer = Namer::new(&[
            "q",
            "qd",
            "qdd",
            "u",
            "v",
            "w",
            "a",
            "m",
            "self",
            "Self",
            "sin",
            "cos",
            "sqrt",
            "sin_cos",
            "signum0",
            "mul_add",
            "friction",
            "mass_matrix",
        ]);
        let clash = |s: &str| {
            ["t", "v", "a", "qdd", "sgn"].iter().any(|p| {
                s.len() > p.len()
                    && s.starts_with(p)
                    && s[p.len()..].bytes().all(|b| b.is_ascii_digit())
            })
        };
        let mut coord_locals = Vec::new();
        let mut vel_locals = Vec::new();
        for c in coordinate_names {
            let mut base = names::snake(c);
            if clash(&base) {
                base.push('_');
            }
            coord_locals.push(namer.unique(base.clone()));
            vel_locals.push(namer.unique(format!("{}_dot", base.trim_end_matches('_'))));
        }
        let mut tokens: Vec<TokenStream> = Vec::with_capacity(graph.vars().len());
        for (i, v) in graph.vars().iter().enumerate() {
            let t = match v.kind {
                VarKind::Parameter => {
                    let id = &param_idents
                        .iter()
                        .find(|(p, _)| p.index() == i)
                        .expect("every parameter has a constant")
                        .1;
                    quote!(#id)
                }
                VarKind::Coordinate(k) => {
                    let id = format_ident!("{}", coord_locals[k as usize]);
                    quote!(#id)
                }
                VarKind::Velocity(k) => {
                    let id = format_ident!("{}", vel_locals[k as usize]);
                    quote!(#id)
                }
                VarKind::Input => {
                    let id = format_ident!("{}", v.name);
                    quote!(#id)
                }
            };
            tokens.push(t);
        }
        VarNames {
            tokens,
            shared: RefCell::new(Shared::new(param_idents)),
        }
    }
}

/// Which functions of `eldyn_runtime::math` the emitted functions call.
#[derive(Clone, Copy, Debug, Default)]
struct MathUses {
    sin: bool,
    cos: bool,
    sqrt: bool,
    signum0: bool,
    mul_add: bool,
    sin_cos: bool,
}

impl MathUses {
    /// Adds the functions `other` calls.
    fn include(&mut self, other: MathUses) {
        self.sin |= other.sin;
        self.cos |= other.cos;
        self.sqrt |= other.sqrt;
        self.signum0 |= other.signum0;
        self.mul_add |= other.mul_add;
        self.sin_cos |= other.sin_cos;
    }

    /// The module's `use` of them, in this order; nothing when none is called.
    fn import(&self) -> TokenStream {
        let all = [
            (self.sin, quote!(sin)),
            (self.cos, quote!(cos)),
            (self.sqrt, quote!(sqrt)),
            (self.signum0, quote!(signum0)),
            (self.mul_add, quote!(mul_add)),
            (self.sin_cos, quote!(sin_cos)),
        ];
        let used: Vec<&TokenStream> = all.iter().filter(|(u, _)| *u).map(|(_, f)| f).collect();
        if used.is_empty() {
            TokenStream::new()
        } else {
            quote!(use ::eldyn_runtime::math::{#(#used),*};)
        }
    }
}

/// The body of a function computing `outputs`: local bindings of the inputs it reads,
/// one `let` per scheduled operation, and the output operands as tokens.
struct Body {
    stmts: TokenStream,
    outputs: Vec<TokenStream>,
    uses: Vec<bool>,
    math: MathUses,
    ops: usize,
    arithmetic: usize,
}

/// The widest nest of `mul_add` calls written as one expression, in characters of its
/// token text (which spaces every token, so it is wider than the formatted line).
const FUSED_WIDTH: usize = 76;

/// The width of `ts` as token text.
fn spelled_width(ts: &TokenStream) -> usize {
    ts.to_string().len()
}

/// Whether scheduled operation `op`, read `uses` times, is a product that a sum reading it
/// takes in as `mul_add(a, b, …)`: left at run time, read once, with two factors or more
/// (short enough for one expression) and no denominator.
fn fusable(op: &Op, uses: usize, dynamic: bool) -> bool {
    match op {
        Op::Product { num, den } if dynamic && uses == 1 && den.is_empty() => {
            let factors: usize = num.iter().map(|(_, e)| *e as usize).sum();
            (2..=chain::MAX_CHAIN).contains(&factors)
        }
        _ => false,
    }
}

fn body(graph: &Graph, names: &VarNames, outputs: &[NodeId], what: &str) -> Result<Body, String> {
    let sched = Schedule::new(graph, outputs);
    let mut uses = vec![false; graph.vars().len()];
    let mut math = MathUses::default();
    // The module constant of each operation on the parameters alone that is written
    // there: every such one but a `sin`, `cos` or `sqrt` (not `const`), one whose
    // emission takes more than one statement, and those that read either.
    let dynamic = sched.dynamic(graph);
    // How each temporary is spelled: a module constant, or a local numbered in the order
    // written (`t0`, `t1`, …).
    let spelled: RefCell<Vec<Option<TokenStream>>> = RefCell::new(vec![None; sched.ops.len()]);
    let mut shared = vec![false; sched.ops.len()];
    let mut locals = 0usize;
    let next_local = |locals: &mut usize| {
        *locals += 1;
        format_ident!("t{}", *locals - 1)
    };
    let operand = |o: &Operand, uses: &mut Vec<bool>| -> Result<TokenStream, String> {
        Ok(match o {
            Operand::Const(c) => lit(*c, &format!("a constant in {what}"))?,
            Operand::Var(v) => {
                uses[v.index()] = true;
                names.tokens[v.index()].clone()
            }
            Operand::Temp(t) => spelled.borrow()[*t]
                .clone()
                .expect("operand spelled before use"),
        })
    };
    let reads_local = |op: &Op, shared: &[bool]| {
        let local = |o: &Operand| matches!(o, Operand::Temp(t) if !shared[*t]);
        match op {
            Op::Sum { terms, .. } => terms.iter().any(|(o, _)| local(o)),
            Op::Product { num, den } => num.iter().chain(den).any(|(o, _)| local(o)),
            Op::Sin(_) | Op::Cos(_) | Op::Sqrt(_) => true,
        }
    };
    // A sine and a cosine of the same operand are one `sin_cos` call (one argument
    // reduction), emitted where the first of the two is scheduled.
    let mut partner: Vec<Option<usize>> = vec![None; sched.ops.len()];
    {
        let mut sines = Vec::new();
        let mut cosines = Vec::new();
        for (i, op) in sched.ops.iter().enumerate() {
            match op {
                Op::Sin(o) => sines.push((i, *o)),
                Op::Cos(o) => cosines.push((i, *o)),
                _ => {}
            }
        }
        for &(i, a) in &sines {
            if let Some(&(j, _)) = cosines.iter().find(|(_, b)| *b == a) {
                partner[i] = Some(j);
                partner[j] = Some(i);
            }
        }
    }
    // Products read once, by a sum of at most `MAX_CHAIN` terms (one that is not split into
    // chains) left at run time, are fused into it: `a * b + c` is written `mul_add(a, b,
    // c)` (see `eldyn_runtime::math::mul_add`); so are the sum's constant multiples.
    // `fused[t]` says that product `t` is not written as a statement of its own; its
    // factors are `factors_of[t]`, spelled when it is reached in the schedule.
    let use_counts = sched.use_counts();
    let mut fused = vec![false; sched.ops.len()];
    for op in &sched.ops {
        match op {
            Op::Sum { terms, .. } if terms.len() <= chain::MAX_CHAIN => {
                for (o, coef) in terms {
                    if let (Operand::Temp(t), 1.0) = (o, coef.abs()) {
                        if fusable(&sched.ops[*t], use_counts[*t], dynamic[*t]) {
                            fused[*t] = true;
                        }
                    }
                }
            }
            _ => {}
        }
    }
    let mut factors_of: Vec<Option<(TokenStream, TokenStream)>> = vec![None; sched.ops.len()];
    // The factors of a product, each repeated as often as its exponent says.
    let factors =
        |fs: &[(Operand, u32)], uses: &mut Vec<bool>| -> Result<Vec<TokenStream>, String> {
            let mut v = Vec::new();
            for (o, e) in fs {
                let x = operand(o, uses)?;
                for _ in 0..*e {
                    v.push(x.clone());
                }
            }
            Ok(v)
        };
    let mut stmts = TokenStream::new();
    let mut tail = None;
    // Additions, subtractions, multiplications and divisions as emitted, in the operations
    // left at run time.
    let arithmetic = sched.arithmetic(graph, chain::MAX_CHAIN);
    for (i, op) in sched.ops.iter().enumerate() {
        if let (Some(j), Op::Sin(o) | Op::Cos(o)) = (partner[i], op) {
            if j < i {
                // Defined with its partner.
                if i + 1 == sched.ops.len() && sched.outputs == [Operand::Temp(i)] {
                    let t = spelled.borrow()[i].clone();
                    tail = Some(quote!(#t));
                    break;
                }
                continue;
            }
            math.sin_cos = true;
            let x = operand(o, &mut uses)?;
            let (t, u) = (next_local(&mut locals), next_local(&mut locals));
            spelled.borrow_mut()[i] = Some(quote!(#t));
            spelled.borrow_mut()[j] = Some(quote!(#u));
            let pair = if matches!(op, Op::Sin(_)) {
                quote!((#t, #u))
            } else {
                quote!((#u, #t))
            };
            stmts.extend(quote!(let #pair = sin_cos(#x);));
            continue;
        }
        if fused[i] {
            let Op::Product { num, .. } = op else {
                unreachable!("only products are fused")
            };
            let mut fs = factors(num, &mut uses)?;
            let last = fs.pop().expect("a fused product has two factors or more");
            // `a₁ * a₂ * …` binds tighter than the argument list and its negation, `-a₁ *
            // a₂`, is exact: it needs no parentheses.
            let mut first = TokenStream::new();
            chain::mul_chain(&mut first, &fs, false);
            factors_of[i] = Some((first, last));
            continue;
        }
        // The local this operation is written to, unless it goes to the module.
        let t = format_ident!("t{}", locals);
        let (prefix, rhs) = match op {
            Op::Sum { constant, terms } => {
                // Fused terms ± a·b, added last, in order: whether subtracted, a, b, and
                // whether b is a sum.
                let mut fma: Vec<(bool, TokenStream, TokenStream, bool)> = Vec::new();
                // A sum longer than a chain is written as chains (see `chain`), unfused.
                let runtime =
                    (dynamic[i] || reads_local(op, &shared)) && terms.len() <= chain::MAX_CHAIN;
                let mut parts: Vec<chain::Term> = Vec::with_capacity(terms.len() + 1);
                // Terms sharing a coefficient magnitude other than 1 are multiplied once,
                // k * (a + b − c), where the first of them stands: the same sum with fewer
                // products, its additions regrouped (so it may round differently).
                let mut groups: Vec<Vec<usize>> = Vec::new();
                let mut open: std::collections::HashMap<u64, usize> =
                    std::collections::HashMap::new();
                for (t, (_, coef)) in terms.iter().enumerate() {
                    let mag = coef.abs();
                    match open.get(&mag.to_bits()) {
                        Some(&g) if mag != 1.0 && groups[g].len() < chain::MAX_CHAIN => {
                            groups[g].push(t)
                        }
                        _ => {
                            open.insert(mag.to_bits(), groups.len());
                            groups.push(vec![t]);
                        }
                    }
                }
                for group in &groups {
                    let (o, coef) = &terms[group[0]];
                    let mag = coef.abs();
                    if let (Operand::Temp(u), [_]) = (o, &group[..]) {
                        if fused[*u] {
                            let (a, b) = factors_of[*u]
                                .take()
                                .expect("fused product spelled before its sum");
                            fma.push((*coef < 0.0, a, b, false));
                            continue;
                        }
                    }
                    let x = if let [_] = group[..] {
                        operand(o, &mut uses)?
                    } else {
                        let mut inner: Vec<chain::Term> = Vec::with_capacity(group.len());
                        for &u in group {
                            let (ou, cu) = &terms[u];
                            // Signs relative to the first term of the group.
                            inner.push(((*cu < 0.0) != (*coef < 0.0), operand(ou, &mut uses)?));
                        }
                        let (_, e) = chain::sum(&t, &inner);
                        e
                    };
                    let grouped = group.len() > 1;
                    let scaled = if mag == 1.0 {
                        x
                    } else {
                        let l = lit(mag, &format!("a coefficient in {what}"))?;
                        // Only a term that is itself left at run time: a multiple of a
                        // constant is folded by the compiler.
                        let varies = group.iter().any(|&u| match terms[u].0 {
                            Operand::Var(v) => graph.var(v).kind != VarKind::Parameter,
                            Operand::Temp(u) => !shared[u],
                            Operand::Const(_) => false,
                        });
                        if runtime && varies {
                            fma.push((*coef < 0.0, l, x, grouped));
                            continue;
                        }
                        let x = if grouped { quote!((#x)) } else { x };
                        quote!(#l * #x)
                    };
                    parts.push((*coef < 0.0, scaled));
                }
                if *constant != 0.0 {
                    let l = lit(constant.abs(), &format!("a constant in {what}"))?;
                    parts.push((*constant < 0.0, l));
                }
                let mut fma = fma.into_iter();
                if parts.is_empty() {
                    // The first product starts the sum.
                    let (neg, a, b, sum) = fma.next().expect("a sum has a term");
                    let b = if sum { quote!((#b)) } else { b };
                    parts.push((neg, quote!(#a * #b)));
                }
                let (mut prefix, mut acc) = chain::sum(&t, &parts);
                for (k, (neg, a, b, _)) in fma.enumerate() {
                    math.mul_add = true;
                    let a = if neg { quote!(-#a) } else { a };
                    let nested = quote!(mul_add(#a, #b, #acc));
                    // Nested while the statement fits on a line; then the sum so far (a
                    // step at least, so that no statement is left on constants alone) is
                    // a statement of its own that the next step shadows, so that the text
                    // stays flat (the same operations in the same order).
                    if k > 0 && spelled_width(&nested) > FUSED_WIDTH {
                        prefix.extend(quote!(let #t = #acc;));
                        acc = quote!(mul_add(#a, #b, #t));
                    } else {
                        acc = nested;
                    }
                }
                (prefix, acc)
            }
            Op::Product { num, den } => {
                let n = factors(num, &mut uses)?;
                let d = factors(den, &mut uses)?;
                chain::product(&t, &n, &d)
            }
            Op::Sin(o) => {
                math.sin = true;
                let x = operand(o, &mut uses)?;
                (TokenStream::new(), quote!(sin(#x)))
            }
            Op::Cos(o) => {
                math.cos = true;
                let x = operand(o, &mut uses)?;
                (TokenStream::new(), quote!(cos(#x)))
            }
            Op::Sqrt(o) => {
                math.sqrt = true;
                let x = operand(o, &mut uses)?;
                (TokenStream::new(), quote!(sqrt(#x)))
            }
        };
        if !dynamic[i] && !reads_local(op, &shared) && prefix.is_empty() {
            let id = names.shared.borrow_mut().constant(sched.nodes[i], rhs);
            spelled.borrow_mut()[i] = Some(quote!(#id));
            shared[i] = true;
            continue;
        }
        let t = next_local(&mut locals);
        spelled.borrow_mut()[i] = Some(quote!(#t));
        stmts.extend(prefix);
        // A single output computed by the last operation is returned directly.
        if i + 1 == sched.ops.len() && sched.outputs == [Operand::Temp(i)] {
            tail = Some(rhs);
            break;
        }
        stmts.extend(quote!(let #t = #rhs;));
    }
    if let Some(rhs) = tail {
        return Ok(Body {
            stmts,
            outputs: vec![rhs],
            uses,
            math,
            ops: sched.ops.len(),
            arithmetic,
        });
    }
    let outs = sched
        .outputs
        .iter()
        .map(|o| operand(o, &mut uses))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Body {
        stmts,
        outputs: outs,
        uses,
        math,
        ops: sched.ops.len(),
        arithmetic,
    })
}

/// The body of `kinetic_energy`: ½ q̇ᵀ M q̇ on the matrix `m` that `mass_matrix` returns,
/// each off-diagonal pair once where M is symmetric and the entries that are zero left out
/// (the form the energy is defined by, see `Dynamics::kinetic`), costed as the form alone
/// (one product per term and one sum; its arithmetic as the emitter writes it). The caller
/// binds `m` where the form reads it.
fn kinetic_form(graph: &Graph, model: &Model, names: &VarNames) -> Body {
    let n = model.dof();
    let mut velocity = vec![None; n];
    for (i, v) in graph.vars().iter().enumerate() {
        if let VarKind::Velocity(k) = v.kind {
            velocity[k as usize] = Some(i);
        }
    }
    let mut uses = vec![false; graph.vars().len()];
    let (mut half, mut whole) = (Vec::new(), Vec::new());
    for i in 0..n {
        for j in 0..n {
            if model.symmetric_mass && j > i {
                continue;
            }
            if graph.as_const(model.mass[i * n + j]) == Some(0.0) {
                continue;
            }
            let (Some(vi), Some(vj)) = (velocity[i], velocity[j]) else {
                continue;
            };
            uses[vi] = true;
            uses[vj] = true;
            let (il, jl) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(j));
            let (xi, xj) = (&names.tokens[vi], &names.tokens[vj]);
            let term = (false, quote!(m[(#il, #jl)] * #xi * #xj));
            if i == j || !model.symmetric_mass {
                half.push(term);
            } else {
                whole.push(term);
            }
        }
    }
    let terms = half.len() + whole.len();
    let t = format_ident!("t0");
    let mut parts = Vec::new();
    // ½ times each group of at most MAX_CHAIN of the halved terms, as the emitter writes a
    // sum of scaled terms.
    for group in half.chunks(chain::MAX_CHAIN) {
        let (_, e) = chain::sum(&t, group);
        parts.push((false, quote!(0.5 * (#e))));
    }
    parts.extend(whole);
    let (stmts, rhs) = if terms == 0 {
        (TokenStream::new(), quote!(0.0))
    } else {
        chain::sum(&t, &parts)
    };
    let groups = half.len().div_ceil(chain::MAX_CHAIN);
    Body {
        stmts,
        outputs: vec![rhs],
        uses,
        math: MathUses::default(),
        ops: if terms == 0 { 0 } else { terms + 1 },
        arithmetic: if terms == 0 {
            0
        } else {
            3 * terms - 1 + groups
        },
    }
}

/// Which function arguments a body reads, and the `let` bindings that unpack them.
fn bindings(graph: &Graph, names: &VarNames, b: &Body) -> (TokenStream, Vec<&'static str>) {
    let mut lets = TokenStream::new();
    let mut args = Vec::new();
    for (i, v) in graph.vars().iter().enumerate() {
        if !b.uses[i] {
            continue;
        }
        let Some((arg, k)) = argument_of(v) else {
            continue;
        };
        let local = &names.tokens[i];
        let arg_id = Ident::new(arg, Span::call_site());
        let idx = Literal::usize_unsuffixed(k);
        lets.extend(quote!(let #local = #arg_id[#idx];));
        if !args.contains(&arg) {
            args.push(arg);
        }
    }
    (lets, args)
}

fn arg_name(used: &[&str], name: &str) -> Ident {
    if used.contains(&name) {
        Ident::new(name, Span::call_site())
    } else {
        format_ident!("_{}", name)
    }
}

/// The function argument and index a variable is read from: `q[k]`, `qd[k]`, and for the
/// fused inverse dynamics `v[k]`, `a[k]` (inputs named `v<k>`, `a<k>`); parameters are
/// constants and read from no argument.
fn argument_of(v: &crate::expr::Var) -> Option<(&'static str, usize)> {
    match v.kind {
        VarKind::Coordinate(k) => Some(("q", k as usize)),
        VarKind::Velocity(k) => Some(("qd", k as usize)),
        VarKind::Input => {
            let (a, k) = v.name.split_at(1);
            let k: usize = k.parse().ok()?;
            match a {
                "v" => Some(("v", k)),
                "a" => Some(("a", k)),
                _ => None,
            }
        }
        VarKind::Parameter => None,
    }
}

fn matrix(entries: &[TokenStream], n: usize) -> TokenStream {
    // ArrayStorage is column-major: the inner arrays are columns.
    let cols: Vec<TokenStream> = (0..n)
        .map(|c| {
            let col: Vec<&TokenStream> = (0..n).map(|r| &entries[r * n + c]).collect();
            quote!([#(#col),*])
        })
        .collect();
    quote!(SMatrix::from_array_storage(ArrayStorage([#(#cols),*])))
}

fn vector(entries: &[TokenStream]) -> TokenStream {
    quote!(SVector::from_array_storage(ArrayStorage([[#(#entries),*]])))
}

/// The text of the generated module for `model`, formatted, with its `@generated` header.
///
/// Fails with a diagnostic naming the description when a number is not finite.
pub fn emit_module(model: &mut Model) -> Result<String, Diagnostic> {
    emit_module_with_bounds(model, None)
}

/// Like [`emit_module`], with certified bound constants emitted as `Model::BOUNDS`.
pub fn emit_module_with_bounds(
    model: &mut Model,
    bounds: Option<&crate::bounds::Bounds>,
) -> Result<String, Diagnostic> {
    let dynamics = model.dynamics();
    emit_prepared(model, &dynamics, bounds)
}

/// Like [`emit_module`], also returning the scheduled operation count and the run-time
/// arithmetic of every generated function (the module's `OPERATIONS` and `ARITHMETIC`), in
/// emission order.
pub fn emit_module_costed(model: &mut Model) -> Result<(String, Costs), Diagnostic> {
    let dynamics = model.dynamics();
    emit_counted(model, &dynamics, None)
}

/// Emission from dynamics already derived (so bounds can be computed from the same ones).
pub fn emit_prepared(
    model: &Model,
    dynamics: &Dynamics,
    bounds: Option<&crate::bounds::Bounds>,
) -> Result<String, Diagnostic> {
    emit_counted(model, dynamics, bounds).map(|(text, _)| text)
}

fn emit_counted(
    model: &Model,
    dynamics: &Dynamics,
    bounds: Option<&crate::bounds::Bounds>,
) -> Result<(String, Costs), Diagnostic> {
    if model.graph.over_budget() {
        return Err(Diagnostic::new(
            &model.source,
            format!(
                "the expression graph grew past its work limit ({} nodes)",
                model.graph.len()
            ),
        ));
    }
    emit_with(model, dynamics, bounds).map_err(|m| Diagnostic::new(&model.source, m))
}

fn emit_with(
    model: &Model,
    d: &Dynamics,
    bounds: Option<&crate::bounds::Bounds>,
) -> Result<(String, Costs), String> {
    let n = model.dof();
    let graph = &model.graph;
    let type_name = format_ident!("{}", names::camel(&model.name));
    let mut namer = Namer::new(&[
        "N",
        "P",
        "LINEAR",
        "NAMES",
        "HANDLE",
        "FRICTION_VISCOUS",
        "FRICTION_COULOMB",
        "DESCRIPTION",
        "OPERATIONS",
        "ARITHMETIC",
    ]);

    // Parameters as named constants.
    let mut param_idents = Vec::new();
    let mut consts = TokenStream::new();
    for &p in &model.params {
        let var = graph.var(p);
        let ident = format_ident!("{}", namer.unique(names::screaming(&var.name)));
        let value = var
            .value
            .ok_or_else(|| format!("parameter `{}` has no value", var.name))?;
        lit(value, &format!("parameter `{}`", var.name))?;
        let l = Literal::f64_unsuffixed(value);
        let doc = format!(" Parameter `{}` of the description.", var.name);
        consts.extend(quote!(#[doc = #doc] pub const #ident: f64 = #l;));
        param_idents.push((p, ident));
    }
    let coordinate_names: Vec<String> = model.coordinates.iter().map(|c| c.name.clone()).collect();
    let names = VarNames::new(graph, &param_idents, &coordinate_names);

    // Coordinates.
    let mut coord_items = Vec::new();
    let mut coord_names = Vec::new();
    for c in &model.coordinates {
        let name = &c.name;
        let kind = match c.kind {
            CoordinateKind::Revolute => quote!(CoordinateKind::Revolute),
            CoordinateKind::Prismatic => quote!(CoordinateKind::Prismatic),
            CoordinateKind::Generic => quote!(CoordinateKind::Generic),
        };
        let limits = match c.limits {
            Some((lo, hi)) => {
                let lo = lit(lo, &format!("the lower limit of `{name}`"))?;
                let hi = lit(hi, &format!("the upper limit of `{name}`"))?;
                quote!(Some((#lo, #hi)))
            }
            None => quote!(None),
        };
        let actuated = c.actuated;
        coord_items.push(
            quote!(Coordinate { name: #name, kind: #kind, limits: #limits, actuated: #actuated }),
        );
        coord_names.push(quote!(#name));
    }

    let mut fns = TokenStream::new();
    let mut math = MathUses::default();
    let mut ops: Operations = Vec::new();
    let mut arithmetic: Operations = Vec::new();
    let solve = model.symmetric_mass.then(|| {
        let nz = solve::pattern(n, |i, j| graph.as_const(model.mass[i * n + j]) != Some(0.0));
        solve::emit(n, &nz)
    });
    let mut track = |name: &'static str, b: &Body| {
        math.include(b.math);
        ops.push((name, b.ops));
        arithmetic.push((name, b.arithmetic));
    };
    let src = &model.source;

    // M(q)
    let mass_cost;
    {
        let b = body(graph, &names, &model.mass, "M(q)")?;
        track("mass_matrix", &b);
        mass_cost = (b.ops, b.arithmetic);
        let (lets, args) = bindings(graph, &names, &b);
        let q = arg_name(&args, "q");
        let stmts = &b.stmts;
        let m = matrix(&b.outputs, n);
        let doc = format!(" M(q) from `[mass]` of `{src}`; {} operations.", b.ops);
        fns.extend(quote! {
            #[doc = #doc]
            #[inline]
            fn mass_matrix(&self, #q: &SVector<f64, N>) -> SMatrix<f64, N, N> { #lets #stmts #m }
        });
    }
    // C_k(q), for models whose Christoffel symbols come from differentiating M; tree models
    // use the trait's provided method, N evaluations of the Coriolis matrix.
    if model.tree.is_none() || model.explicit_coriolis.is_some() {
        let mut outs = Vec::with_capacity(n * n * n);
        for k in 0..n {
            for i in 0..n {
                for j in 0..n {
                    outs.push(d.c(j, i, k));
                }
            }
        }
        let b = body(graph, &names, &outs, "the Christoffel symbols")?;
        track("christoffel", &b);
        let (lets, args) = bindings(graph, &names, &b);
        let q = arg_name(&args, "q");
        let stmts = &b.stmts;
        let mats: Vec<TokenStream> = (0..n)
            .map(|k| matrix(&b.outputs[k * n * n..(k + 1) * n * n], n))
            .collect();
        let doc = format!(" Christoffel matrices (C_k)_ij = c_jik = ½(∂M_kj/∂q_i + ∂M_ki/∂q_j − ∂M_ij/∂q_k), derived from M(q) of `{src}`; {} operations.", b.ops);
        fns.extend(quote! {
            #[doc = #doc]
            #[inline]
            fn christoffel(&self, #q: &SVector<f64, N>) -> [SMatrix<f64, N, N>; N] { #lets #stmts [#(#mats),*] }
        });
    }
    // C(q, q̇)
    {
        let b = body(graph, &names, &d.coriolis, "C(q, q̇)")?;
        track("coriolis", &b);
        let (lets, args) = bindings(graph, &names, &b);
        let q = arg_name(&args, "q");
        let qd = arg_name(&args, "qd");
        let stmts = &b.stmts;
        let m = matrix(&b.outputs, n);
        let doc = format!(" C(q, q̇), C_kj = Σ_i c_ijk q̇_i, from the Christoffel symbols of M(q) of `{src}`; {} operations.", b.ops);
        fns.extend(quote! {
            #[doc = #doc]
            #[inline]
            fn coriolis(&self, #q: &SVector<f64, N>, #qd: &SVector<f64, N>) -> SMatrix<f64, N, N> { #lets #stmts #m }
        });
    }
    // g(q)
    {
        let b = body(graph, &names, &d.gravity, "g(q)")?;
        track("gravity", &b);
        let (lets, args) = bindings(graph, &names, &b);
        let q = arg_name(&args, "q");
        let stmts = &b.stmts;
        let v = vector(&b.outputs);
        let from = if d.gravity_by_newton_euler {
            "by the Newton–Euler pass at rest"
        } else {
            "from `potential`"
        };
        let doc = format!(" g(q) = ∂U/∂q {from} of `{src}`; {} operations.", b.ops);
        fns.extend(quote! {
            #[doc = #doc]
            #[inline]
            fn gravity(&self, #q: &SVector<f64, N>) -> SVector<f64, N> { #lets #stmts #v }
        });
    }
    // τ(q, q̇, v, a)
    {
        let b = body(graph, &names, &d.tau, "τ(q, q̇, v, a)")?;
        track("tau", &b);
        let (lets, args) = bindings(graph, &names, &b);
        let q = arg_name(&args, "q");
        let qd = arg_name(&args, "qd");
        let v = arg_name(&args, "v");
        let a = arg_name(&args, "a");
        let stmts = &b.stmts;
        let out = vector(&b.outputs);
        let doc = format!(
            " τ = M(q) a + C(q, q̇) v + g(q) in one pass; {} operations.",
            b.ops
        );
        fns.extend(quote! {
            #[doc = #doc]
            #[inline]
            fn tau(&self, #q: &SVector<f64, N>, #qd: &SVector<f64, N>, #v: &SVector<f64, N>, #a: &SVector<f64, N>) -> SVector<f64, N> { #lets #stmts #out }
        });
    }
    // The ordinary Newton–Euler inverse dynamics of tree models.
    let any_friction = model
        .coordinates
        .iter()
        .any(|c| c.viscous != 0.0 || c.coulomb != 0.0);
    let plus_friction = if any_friction {
        quote!(+ self.friction(qd))
    } else {
        TokenStream::new()
    };
    // q̇ is read by the friction term even where the body does not read it.
    let qd_arg = |args: &[&str]| {
        if any_friction {
            quote!(qd)
        } else {
            let id = arg_name(args, "qd");
            quote!(#id)
        }
    };
    if let Some(inverse) = &d.inverse {
        let b = body(graph, &names, inverse, "the inverse dynamics")?;
        track("inverse_dynamics", &b);
        let (lets, args) = bindings(graph, &names, &b);
        let q = arg_name(&args, "q");
        let qd = qd_arg(&args);
        let a = arg_name(&args, "a");
        let stmts = &b.stmts;
        let out = vector(&b.outputs);
        let doc = format!(
            " τ = M(q) q̈ + C(q, q̇) q̇ + g(q) + f(q̇) by the ordinary Newton–Euler pass (velocity product V ×* I V); {} operations.",
            b.ops
        );
        fns.extend(quote! {
            #[doc = #doc]
            #[inline]
            fn inverse_dynamics(&self, #q: &SVector<f64, N>, #qd: &SVector<f64, N>, #a: &SVector<f64, N>) -> SVector<f64, N> { #lets #stmts #out #plus_friction }
        });
    }
    // M(q) and the bias of forward dynamics from one schedule, sharing the kinematics.
    if let Some(bias) = &d.bias {
        let mut outputs = model.mass.clone();
        outputs.extend_from_slice(bias);
        let b = body(graph, &names, &outputs, "M(q) and the bias")?;
        track("mass_and_bias", &b);
        let (lets, args) = bindings(graph, &names, &b);
        let q = arg_name(&args, "q");
        let qd = qd_arg(&args);
        let stmts = &b.stmts;
        let m = matrix(&b.outputs[..n * n], n);
        let v = vector(&b.outputs[n * n..]);
        let doc = format!(
            " M(q) and the bias C(q, q̇) q̇ + g(q) + f(q̇) of forward dynamics in one pass (the ordinary Newton–Euler pass at q̈ = 0); {} operations.",
            b.ops
        );
        // Not inlined: forward dynamics measured slower with this much straight-line code
        // inlined into it.
        fns.extend(quote! {
            #[doc = #doc]
            #[inline(never)]
            fn mass_and_bias(&self, #q: &SVector<f64, N>, #qd: &SVector<f64, N>) -> (SMatrix<f64, N, N>, SVector<f64, N>) { #lets #stmts (#m, #v #plus_friction) }
        });
    }
    // The LDLᵀ solve of forward dynamics, straight-line and skipping the structural zeros
    // of M; explicit-form models with a non-symmetric M keep the runtime's LU.
    if let Some(s) = &solve {
        fns.extend(s.tokens.clone());
    }
    // Forward dynamics by the articulated-body algorithm, when asked for.
    let articulated_impl = match &d.articulated {
        Some(art) => {
            let mut outputs = art.qdd.clone();
            outputs.extend_from_slice(&art.pivots);
            let b = body(
                graph,
                &names,
                &outputs,
                "the articulated-body forward dynamics",
            )?;
            track("forward_dynamics_articulated", &b);
            let (lets, args) = bindings(graph, &names, &b);
            let u = arg_name(&args, "a");
            let stmts = &b.stmts;
            // Leaves first, the order of the solve's pivots; a pivot that is a positive
            // constant needs no check.
            let mut checks = TokenStream::new();
            for i in (0..n).rev() {
                if graph
                    .as_const(art.pivots[i])
                    .is_some_and(|c| c.is_finite() && c > 0.0)
                {
                    continue;
                }
                let (idx, out) = (Literal::usize_unsuffixed(i), &b.outputs[n + i]);
                checks.extend(quote! {
                    let pivot = #out;
                    if !(pivot.is_finite() && pivot > 0.0) {
                        return Err(DynamicsError::NotPositiveDefinite { index: #idx, pivot });
                    }
                });
            }
            let out = vector(&b.outputs[..n]);
            let friction = if any_friction {
                quote!(let #u = &(tau - self.friction(qd));)
            } else {
                quote!(let #u = tau;)
            };
            let doc = format!(
                " q̈ of M(q) q̈ + C(q, q̇) q̇ + g(q) + f(q̇) = τ by the articulated-body algorithm (Featherstone, *Rigid Body Dynamics Algorithms*, Table 7.1) in straight-line code; {} operations. The same results and errors as `eldyn_runtime::forward_dynamics`, up to rounding; a pivot that fails is the articulated inertia S_iᵀ I^A_i S_i of coordinate `index`.",
                b.ops
            );
            quote! {
                impl #type_name {
                    #[doc = #doc]
                    #[inline(never)]
                    pub fn forward_dynamics_articulated(
                        &self,
                        q: &SVector<f64, N>,
                        qd: &SVector<f64, N>,
                        tau: &SVector<f64, N>,
                    ) -> Result<SVector<f64, N>, ::eldyn_runtime::DynamicsError> {
                        use ::eldyn_runtime::DynamicsError;
                        for (x, what) in [(q, "q"), (qd, "qd"), (tau, "tau")] {
                            if !x.iter().all(|e| e.is_finite()) {
                                return Err(DynamicsError::NonFiniteInput { what });
                            }
                        }
                        #friction
                        #lets
                        #stmts
                        #checks
                        let qdd: SVector<f64, N> = #out;
                        if qdd.iter().all(|e| e.is_finite()) {
                            Ok(qdd)
                        } else {
                            Err(DynamicsError::NonFiniteOutput { what: "qdd" })
                        }
                    }
                }
            }
        }
        None => TokenStream::new(),
    };
    // Friction.
    {
        let mut entries = Vec::new();
        let mut any = false;
        for (i, c) in model.coordinates.iter().enumerate() {
            let idx = Literal::usize_unsuffixed(i);
            let mut e = TokenStream::new();
            if c.viscous != 0.0 {
                let k = lit(c.viscous, "a viscous friction coefficient")?;
                e = quote!(#k * qd[#idx]);
            }
            if c.coulomb != 0.0 {
                let k = lit(c.coulomb, "a Coulomb friction level")?;
                e = if e.is_empty() {
                    quote!(#k * signum0(qd[#idx]))
                } else {
                    quote!(#e + #k * signum0(qd[#idx]))
                };
            }
            if e.is_empty() {
                e = quote!(0.0);
            } else {
                any = true;
            }
            entries.push(e);
        }
        let qd = if any { quote!(qd) } else { quote!(_qd) };
        let out = vector(&entries);
        let signum = if model.coordinates.iter().any(|c| c.coulomb != 0.0) {
            quote!(
                use ::eldyn_runtime::math::signum0;
            )
        } else {
            TokenStream::new()
        };
        fns.extend(quote! {
            /// Viscous plus Coulomb friction of the description.
            #[inline]
            fn friction(&self, #qd: &SVector<f64, N>) -> SVector<f64, N> { #signum #out }
        });
    }
    // Energies.
    {
        let mut b = kinetic_form(graph, model, &names);
        let (lets, args) = bindings(graph, &names, &b);
        // M's operations are the function's too.
        let (q, qd, m) = if args.is_empty() {
            (
                format_ident!("_q"),
                format_ident!("_qd"),
                TokenStream::new(),
            )
        } else {
            b.ops += mass_cost.0;
            b.arithmetic += mass_cost.1;
            let m = quote!(let m = self.mass_matrix(q););
            (format_ident!("q"), format_ident!("qd"), m)
        };
        track("kinetic_energy", &b);
        let stmts = &b.stmts;
        let out = &b.outputs[0];
        fns.extend(quote! {
            /// Kinetic energy ½ q̇ᵀ M(q) q̇, from `mass_matrix`.
            #[inline]
            fn kinetic_energy(&self, #q: &SVector<f64, N>, #qd: &SVector<f64, N>) -> f64 { #m #lets #stmts #out }
        });
        let b = body(graph, &names, &[model.potential], "the potential energy")?;
        track("potential_energy", &b);
        let (lets, args) = bindings(graph, &names, &b);
        let q = arg_name(&args, "q");
        let stmts = &b.stmts;
        let out = &b.outputs[0];
        let doc = format!(" Potential energy U(q) from `potential` of `{src}`.");
        fns.extend(quote! {
            #[doc = #doc]
            #[inline]
            fn potential_energy(&self, #q: &SVector<f64, N>) -> f64 { #lets #stmts #out }
        });
    }

    // The linear parameterization, when some parameter is unknown.
    let linear = d
        .linear
        .as_ref()
        .map_err(|e| format!("linear parameterization: {e}"))?;
    let (regressor_items, regressor_impl) = if linear.is_empty() {
        let none = quote! {
            /// This model has no unknown parameters, so no linear parameterization.
            pub const LINEAR: Option<&'static dyn ::eldyn_runtime::DynLinear> = None;
        };
        (none, TokenStream::new())
    } else {
        let r = regressor::emit(model, linear, &names, &type_name)?;
        for (b, name) in r.bodies.iter().zip(&r.names) {
            track(name, b);
        }
        math.signum0 |= r.uses_sign;
        (r.items, r.imp)
    };

    if let Some(s) = &solve {
        let at = ops
            .iter()
            .position(|(f, _)| *f == "mass_and_bias")
            .map_or(ops.len(), |p| p + 1);
        ops.insert(at, ("solve_mass", s.ops));
        arithmetic.insert(at, ("solve_mass", s.ops));
    }

    let math_use = math.import();
    let bounds_item = match bounds {
        Some(b) => bounds_tokens(b)?,
        None => TokenStream::new(),
    };
    let symmetric_item = if model.symmetric_mass {
        TokenStream::new()
    } else {
        quote!(
            /// M(q) of this explicit-form model is not symmetric: forward dynamics solves with LU.
            const SYMMETRIC_MASS: bool = false;
        )
    };
    let mut articulated_impl = articulated_impl;
    let mut regressor_impl = regressor_impl;
    names.shared.borrow_mut().name_recurring(&mut [
        &mut fns,
        &mut regressor_impl,
        &mut articulated_impl,
    ]);
    let shared_items = names.shared.borrow().items();
    let n_lit = Literal::usize_unsuffixed(n);
    let items = |list: &Operations| -> Vec<TokenStream> {
        list.iter()
            .map(|(name, k)| {
                let k = Literal::usize_unsuffixed(*k);
                quote!((#name, #k))
            })
            .collect()
    };
    let (op_items, arithmetic_items) = (items(&ops), items(&arithmetic));
    let model_name = &model.name;
    let type_doc = format!(
        " The `{}` model{}.",
        model.name,
        model
            .description
            .as_ref()
            .map(|d| format!(": {d}"))
            .unwrap_or_default()
    );
    let description = model.description.clone().unwrap_or_default();
    // A model without coordinates names no coordinate kind.
    let kind_use = (n > 0).then(|| quote!(CoordinateKind,));
    // Each method's body moves to a function of the module that the method calls.
    let (fns, functions) = hoist::hoist(fns)?;
    let tokens = quote! {
        use ::eldyn_runtime::nalgebra::{ArrayStorage, SMatrix, SVector};
        use ::eldyn_runtime::{Coordinate, #kind_use Erased, Model};
        #math_use

        /// Number of generalized coordinates.
        pub const N: usize = #n_lit;
        /// Names of the generalized coordinates, in index order.
        pub const NAMES: [&str; N] = [#(#coord_names),*];
        /// One-line description from the description file.
        pub const DESCRIPTION: &str = #description;
        /// Scheduled operations (sums, products, sin, cos, sqrt) of each generated function,
        /// a measure of its cost that does not depend on the machine, with the module
        /// constants it reads and, for `kinetic_energy`, those of `mass_matrix` (for
        /// `solve_mass`, its single products, subtractions and divisions).
        pub const OPERATIONS: &[(&str, usize)] = &[#(#op_items),*];
        /// Run-time arithmetic of each generated function, in the order of `OPERATIONS`:
        /// its additions, subtractions, multiplications and divisions, less those the
        /// compiler folds on the parameter constants, without the calls of `sin_cos`,
        /// `sin`, `cos` and `sqrt`.
        /// One operation can hold many (a sum of scaled terms), so this is the measure that
        /// follows the time through general rotations.
        pub const ARITHMETIC: &[(&str, usize)] = &[#(#arithmetic_items),*];
        #consts
        #shared_items

        #[doc = #type_doc]
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        pub struct #type_name;

        /// Object-safe handle for tools that choose a model at run time.
        pub static HANDLE: Erased<#type_name, N> = Erased(#type_name);

        impl Model<N> for #type_name {
            const NAME: &'static str = #model_name;
            const COORDINATES: [Coordinate; N] = [#(#coord_items),*];
            #bounds_item
            #symmetric_item
            #fns
        }

        #functions
        #regressor_items
        #regressor_impl
        #articulated_impl
    };
    let file: syn::File = syn::parse2(tokens.clone())
        .map_err(|e| format!("internal error: generated code does not parse: {e}\n{tokens}"))?;
    let body = prettyplease::unparse(&file);
    // What the build reports about the description, kept in the header so that a build
    // that reuses this output reports it again.
    let warnings: String = model
        .massless_warning(&model.source)
        .map(|w| format!("{WARNING_PREFIX}{w}\n"))
        .unwrap_or_default();
    let text = format!(
        "// @generated by eldyn-codegen {GENERATOR_VERSION} from {src}\n// Do not edit: change the description and rebuild.\n{warnings}\n{body}"
    );
    Ok((
        text,
        Costs {
            operations: ops,
            arithmetic,
        },
    ))
}

fn bound_tokens(v: &crate::bounds::Value, what: &str) -> Result<TokenStream, String> {
    Ok(match v {
        crate::bounds::Value::Certified { certified, sampled } => {
            let c = lit(*certified, what)?;
            let s = lit(*sampled, what)?;
            quote!(::eldyn_runtime::Bound::Certified { certified: #c, sampled: #s })
        }
        crate::bounds::Value::Unbounded(reason) => {
            quote!(::eldyn_runtime::Bound::Unbounded(#reason))
        }
    })
}

fn describe(v: &crate::bounds::Value) -> String {
    match v {
        crate::bounds::Value::Certified { certified, sampled } => {
            format!("{certified:.6e} (sampled {sampled:.6e})")
        }
        crate::bounds::Value::Unbounded(r) => format!("unbounded: {r}"),
    }
}

/// `const BOUNDS` with a doc comment stating the domain and what each constant guarantees.
fn bounds_tokens(b: &crate::bounds::Bounds) -> Result<TokenStream, String> {
    let mut domain = Vec::new();
    let mut domain_text = Vec::new();
    for d in &b.domain {
        match d {
            Some((lo, hi)) => {
                let (l, h) = (lit(*lo, "a domain bound")?, lit(*hi, "a domain bound")?);
                domain.push(quote!((#l, #h)));
                domain_text.push(format!("[{lo:.6}, {hi:.6}]"));
            }
            None => {
                domain.push(quote!((f64::NEG_INFINITY, f64::INFINITY)));
                domain_text.push("(−∞, ∞)".to_string());
            }
        }
    }
    let (t, x) = (&b.textbook, &b.tight);
    let lines = [
        format!(
            " Certified over the domain q ∈ {}:",
            domain_text.join(" × ")
        ),
        String::new(),
        format!(
            " - λmin{{M}} ≥ {} : λmin‖x‖² ≤ xᵀM(q)x",
            describe(&x.lambda_min)
        ),
        format!(
            " - λmax{{M}} ≤ {} : xᵀM(q)x ≤ λmax‖x‖²",
            describe(&x.lambda_max)
        ),
        format!(
            " - k_M ≤ {} : ‖M(x)z − M(y)z‖ ≤ k_M‖x − y‖‖z‖",
            describe(&x.k_m)
        ),
        format!(" - k′_M ≤ {} : ‖M(q)y‖ ≤ k′_M‖y‖", describe(&x.k_m_prime)),
        format!(" - k_C1 ≤ {} : ‖C(q, x)y‖ ≤ k_C1‖x‖‖y‖", describe(&x.k_c1)),
        format!(
            " - k_C2 ≤ {} : ‖C(x, z)w − C(y, v)w‖ ≤ k_C1‖z − v‖‖w‖ + k_C2‖x − y‖‖w‖‖z‖",
            describe(&x.k_c2)
        ),
        format!(" - k_g ≤ {} : ‖g(x) − g(y)‖ ≤ k_g‖x − y‖", describe(&x.k_g)),
        format!(" - k′ ≤ {} : ‖g(q)‖ ≤ k′", describe(&x.k_prime)),
        String::new(),
        format!(
            " Textbook Table 4.1 formulas: β = {}, k_M = {}, k_C1 = {}, k_C2 = {}, k_g = {}.",
            describe(&t.beta),
            describe(&t.k_m),
            describe(&t.k_c1),
            describe(&t.k_c2),
            describe(&t.k_g)
        ),
    ];
    let docs = lines.iter().map(|l| quote!(#[doc = #l]));
    let tb =
        [&t.beta, &t.k_m, &t.k_c1, &t.k_c2, &t.k_g].map(|v| bound_tokens(v, "a textbook bound"));
    let [beta, tkm, tkc1, tkc2, tkg] = tb;
    let (beta, tkm, tkc1, tkc2, tkg) = (beta?, tkm?, tkc1?, tkc2?, tkg?);
    let lmin = bound_tokens(&x.lambda_min, "λmin")?;
    let lmax = bound_tokens(&x.lambda_max, "λmax")?;
    let km = bound_tokens(&x.k_m, "k_M")?;
    let kmp = bound_tokens(&x.k_m_prime, "k′_M")?;
    let kc1 = bound_tokens(&x.k_c1, "k_C1")?;
    let kc2 = bound_tokens(&x.k_c2, "k_C2")?;
    let kg = bound_tokens(&x.k_g, "k_g")?;
    let kp = bound_tokens(&x.k_prime, "k′")?;
    Ok(quote! {
        #(#docs)*
        const BOUNDS: Option<::eldyn_runtime::Bounds> = Some(::eldyn_runtime::Bounds {
            domain: &[#(#domain),*],
            textbook: ::eldyn_runtime::bounds::TextbookBounds { beta: #beta, k_m: #tkm, k_c1: #tkc1, k_c2: #tkc2, k_g: #tkg },
            tight: ::eldyn_runtime::bounds::TightBounds {
                lambda_min: #lmin, lambda_max: #lmax, k_m: #km, k_m_prime: #kmp,
                k_c1: #kc1, k_c2: #kc2, k_g: #kg, k_prime: #kp,
            },
        });
    })
}
