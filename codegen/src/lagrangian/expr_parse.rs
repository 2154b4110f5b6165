//! Parser of expression strings such as `m2*l1*lc2*cos(q2) + I2` into the graph.
//!
//! Grammar: sums and differences of products and quotients of powers (`^` or `**` with an
//! integer exponent) of unary-signed atoms: numbers, symbols, parenthesised expressions and
//! calls `sin(x)`, `cos(x)`, `tan(x)`, `sqrt(x)`. The constant `pi` is predefined.
//!
//! The parser is recursive descent, so its recursion is bounded: parentheses, calls and
//! unary signs may nest at most [`MAX_NESTING`] deep, an expression may have at most
//! [`MAX_TOKENS`] tokens, and no factor's exponent may grow past [`MAX_EXPONENT`]. Deeper or longer input is an error at the offending token, never
//! a stack overflow. Sums and products are collected in one pass and normalised once, so
//! parsing takes time proportional to the number of terms.

use crate::expr::{Graph, Node, NodeId};
use std::collections::BTreeMap;

/// A parse error at byte range `span` of the expression string.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExprError {
    /// Byte range in the expression text.
    pub span: std::ops::Range<usize>,
    /// What is wrong.
    pub message: String,
}

/// How deep parentheses, function calls and unary signs may nest in one expression.
pub const MAX_NESTING: usize = 256;

/// The largest exponent a factor of a product may reach after simplification.
pub const MAX_EXPONENT: u32 = 256;

/// The most tokens (numbers, names, operators, parentheses) one expression may have.
pub const MAX_TOKENS: usize = 100_000;

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Num(f64),
    Ident(String),
    Op(char),
    Pow,
    LParen,
    RParen,
    End,
}

/// Refuses token lists nested deeper than [`MAX_NESTING`] parentheses or longer than
/// [`MAX_TOKENS`], before any parsing (nesting first: it is the more specific error).
fn check_size(toks: &[(Tok, std::ops::Range<usize>)]) -> Result<(), ExprError> {
    // Parentheses open, plus the run of unary signs before the current operand: never more
    // than the parser's own depth count, so this refuses nothing the parser would accept.
    let (mut depth, mut signs) = (0usize, 0usize);
    let mut prev: Option<&Tok> = None;
    for (t, span) in toks {
        match t {
            Tok::LParen => {
                depth += 1;
                signs = 0;
            }
            Tok::RParen => depth = depth.saturating_sub(1),
            Tok::Op('+' | '-')
                if matches!(prev, None | Some(Tok::Op(_) | Tok::Pow | Tok::LParen)) =>
            {
                signs += 1
            }
            _ => signs = 0,
        }
        if depth + signs > MAX_NESTING {
            return Err(ExprError {
                span: span.clone(),
                message: format!(
                    "expression nested deeper than {MAX_NESTING} levels (parentheses, calls and signs)"
                ),
            });
        }
        prev = Some(t);
    }
    // The end marker is not a token of the text.
    if toks.len() > MAX_TOKENS + 1 {
        return Err(ExprError {
            span: toks[MAX_TOKENS].1.clone(),
            message: format!("expression longer than {MAX_TOKENS} tokens"),
        });
    }
    Ok(())
}

fn lex(text: &str) -> Result<Vec<(Tok, std::ops::Range<usize>)>, ExprError> {
    let b = text.as_bytes();
    let mut i = 0;
    let mut out = Vec::new();
    while i < b.len() {
        let c = b[i];
        let start = i;
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        if c.is_ascii_digit() || c == b'.' {
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                i += 1;
            }
            if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
                let mut j = i + 1;
                if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
                    j += 1;
                }
                if j < b.len() && b[j].is_ascii_digit() {
                    i = j;
                    while i < b.len() && b[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let s = &text[start..i];
            let v: f64 = s.parse().map_err(|_| ExprError {
                span: start..i,
                message: format!("malformed number `{s}`"),
            })?;
            out.push((Tok::Num(v), start..i));
            continue;
        }
        if c.is_ascii_alphabetic() || c == b'_' {
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            out.push((Tok::Ident(text[start..i].to_string()), start..i));
            continue;
        }
        let tok = match c {
            b'+' | b'-' | b'/' => Tok::Op(c as char),
            b'*' if b.get(i + 1) == Some(&b'*') => {
                i += 1;
                Tok::Pow
            }
            b'*' => Tok::Op('*'),
            b'^' => Tok::Pow,
            b'(' => Tok::LParen,
            b')' => Tok::RParen,
            _ => {
                let ch = text[start..].chars().next().unwrap_or('?');
                return Err(ExprError {
                    span: start..start + ch.len_utf8(),
                    message: format!("unexpected character `{ch}`"),
                });
            }
        };
        i += 1;
        out.push((tok, start..i));
    }
    out.push((Tok::End, text.len()..text.len()));
    Ok(out)
}

/// Parses `text` into `graph`, resolving names through `symbols`.
pub fn parse_expr(
    text: &str,
    graph: &mut Graph,
    symbols: &BTreeMap<String, NodeId>,
) -> Result<NodeId, ExprError> {
    let toks = lex(text)?;
    check_size(&toks)?;
    let mut p = Parser {
        toks,
        pos: 0,
        depth: 0,
        graph,
        symbols,
    };
    let e = p.sum()?;
    match p.peek() {
        Tok::End => Ok(e),
        Tok::RParen => Err(p.error("unmatched `)`")),
        _ => Err(p.error("expected an operator or the end of the expression")),
    }
}

struct Parser<'a> {
    toks: Vec<(Tok, std::ops::Range<usize>)>,
    pos: usize,
    /// Current nesting of parentheses, calls and unary signs.
    depth: usize,
    graph: &'a mut Graph,
    symbols: &'a BTreeMap<String, NodeId>,
}

impl Parser<'_> {
    fn peek(&self) -> &Tok {
        &self.toks[self.pos].0
    }
    fn span(&self) -> std::ops::Range<usize> {
        self.toks[self.pos].1.clone()
    }
    fn error(&self, message: &str) -> ExprError {
        ExprError {
            span: self.span(),
            message: message.to_string(),
        }
    }
    fn bump(&mut self) -> (Tok, std::ops::Range<usize>) {
        let t = self.toks[self.pos].clone();
        if self.pos + 1 < self.toks.len() {
            self.pos += 1;
        }
        t
    }

    /// Enters one level of nesting at the current token; errors past [`MAX_NESTING`].
    fn enter(&mut self) -> Result<(), ExprError> {
        self.depth += 1;
        if self.depth > MAX_NESTING {
            return Err(self.error(&format!(
                "expression nested deeper than {MAX_NESTING} levels (parentheses, calls and signs)"
            )));
        }
        Ok(())
    }

    fn leave(&mut self) {
        self.depth -= 1;
    }

    fn sum(&mut self) -> Result<NodeId, ExprError> {
        let first = self.product()?;
        let mut terms = vec![(first, 1.0)];
        loop {
            match self.peek() {
                Tok::Op('+') => {
                    self.bump();
                    terms.push((self.product()?, 1.0));
                }
                Tok::Op('-') => {
                    self.bump();
                    terms.push((self.product()?, -1.0));
                }
                _ => break,
            }
        }
        Ok(if terms.len() == 1 {
            first
        } else {
            self.graph.sum_scaled(0.0, &terms)
        })
    }

    fn product(&mut self) -> Result<NodeId, ExprError> {
        let start = self.span().start;
        let first = self.unary()?;
        let mut factors = vec![(first, 1)];
        loop {
            match self.peek() {
                Tok::Op('*') => {
                    self.bump();
                    factors.push((self.unary()?, 1));
                }
                Tok::Op('/') => {
                    self.bump();
                    factors.push((self.unary()?, -1));
                }
                _ => break,
            }
        }
        if factors.len() == 1 {
            return Ok(first);
        }
        let span = start..self.toks[self.pos.saturating_sub(1)].1.end;
        let p = self.graph.product_of_powers(1.0, factors);
        self.check_exponents(p, span)
    }

    fn unary(&mut self) -> Result<NodeId, ExprError> {
        match self.peek() {
            Tok::Op('-') => {
                self.enter()?;
                self.bump();
                let e = self.unary()?;
                self.leave();
                Ok(self.graph.neg(e))
            }
            Tok::Op('+') => {
                self.enter()?;
                self.bump();
                let e = self.unary()?;
                self.leave();
                Ok(e)
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> Result<NodeId, ExprError> {
        let base = self.atom()?;
        if *self.peek() != Tok::Pow {
            return Ok(base);
        }
        self.bump();
        let mut sign = 1i32;
        let mut paren = false;
        if *self.peek() == Tok::LParen {
            self.bump();
            paren = true;
        }
        if *self.peek() == Tok::Op('-') {
            self.bump();
            sign = -1;
        }
        let (tok, span) = self.bump();
        let exp = match tok {
            Tok::Num(v) if v.fract() == 0.0 && v.abs() <= 64.0 => sign * v as i32,
            _ => {
                return Err(ExprError {
                    span,
                    message: "exponent must be an integer literal between -64 and 64".into(),
                })
            }
        };
        if paren {
            if *self.peek() != Tok::RParen {
                return Err(self.error("expected `)` after the exponent"));
            }
            self.bump();
        }
        let p = self.graph.powi(base, exp);
        self.check_exponents(p, span)
    }

    /// Refuses a product in which some factor's exponent exceeds [`MAX_EXPONENT`]
    /// (`((q^64)^64)^64` would otherwise emit q a quarter million times, and further
    /// powers overflow the exponent).
    fn check_exponents(
        &self,
        id: NodeId,
        span: std::ops::Range<usize>,
    ) -> Result<NodeId, ExprError> {
        let factors = match self.graph.node(id) {
            Node::Mul(fs) => Some(fs),
            Node::Add(_, ts) if ts.len() == 1 => match self.graph.node(ts[0].0) {
                Node::Mul(fs) => Some(fs),
                _ => None,
            },
            _ => None,
        };
        if factors.is_some_and(|fs| fs.iter().any(|&(_, e)| e.unsigned_abs() > MAX_EXPONENT)) {
            return Err(ExprError {
                span,
                message: format!("a power grows past the exponent limit of {MAX_EXPONENT}"),
            });
        }
        Ok(id)
    }

    fn atom(&mut self) -> Result<NodeId, ExprError> {
        // Only parentheses and calls recurse; the level is left on success (an error ends
        // the parse anyway).
        let nests = matches!(self.peek(), Tok::LParen | Tok::Ident(_));
        if nests {
            self.enter()?;
        }
        let e = self.atom_inner()?;
        if nests {
            self.leave();
        }
        Ok(e)
    }

    fn atom_inner(&mut self) -> Result<NodeId, ExprError> {
        let (tok, span) = self.bump();
        match tok {
            Tok::Num(v) => Ok(self.graph.constant(v)),
            Tok::LParen => {
                let e = self.sum()?;
                if *self.peek() != Tok::RParen {
                    return Err(self.error("expected `)`"));
                }
                self.bump();
                Ok(e)
            }
            Tok::Ident(name) => {
                if *self.peek() == Tok::LParen {
                    let f = match name.as_str() {
                        "sin" | "cos" | "tan" | "sqrt" => name,
                        _ => {
                            return Err(ExprError {
                                span,
                                message: format!(
                                    "unknown function `{name}` (known: sin, cos, tan, sqrt)"
                                ),
                            })
                        }
                    };
                    self.bump();
                    let a = self.sum()?;
                    if *self.peek() != Tok::RParen {
                        return Err(self.error("expected `)` to close the call"));
                    }
                    self.bump();
                    let g = &mut *self.graph;
                    return Ok(match f.as_str() {
                        "sin" => g.sin(a),
                        "cos" => g.cos(a),
                        "sqrt" => g.sqrt(a),
                        _ => {
                            let s = g.sin(a);
                            let c = g.cos(a);
                            g.div(s, c)
                        }
                    });
                }
                if let Some(&n) = self.symbols.get(&name) {
                    return Ok(n);
                }
                if name == "pi" {
                    return Ok(self.graph.constant(std::f64::consts::PI));
                }
                Err(ExprError {
                    span,
                    message: format!("unknown symbol `{name}`"),
                })
            }
            Tok::End => Err(ExprError {
                span,
                message: "unexpected end of expression".into(),
            }),
            _ => Err(ExprError {
                span,
                message: "expected a number, a symbol or `(`".into(),
            }),
        }
    }
}
