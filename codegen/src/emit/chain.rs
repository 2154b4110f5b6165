//! Long sums and products as bounded chains of statements.
//!
//! A sum of n terms written as one expression `a + b + c + …` parses into a left-nested
//! tree n levels deep, and `syn`, `prettyplease` and `rustc` all recurse over such trees:
//! a description with tens of thousands of terms in one sum would overflow their stacks.
//! So a chain longer than [`MAX_CHAIN`] operands is split into statements that shadow the
//! operation's temporary, `let t7 = a + b + …; let t7 = t7 + …;`, which evaluates exactly
//! the same floating-point operations in the same order as the single expression. Chains
//! are built by appending tokens, in time linear in their length.

use proc_macro2::{Ident, TokenStream};
use quote::quote;

/// The most operands one emitted `+`/`-` or `*` chain has before it continues in a new
/// statement.
pub const MAX_CHAIN: usize = 64;

/// One term of a sum: whether it is subtracted, and its (already scaled) tokens.
pub(crate) type Term = (bool, TokenStream);

/// The statements and the final right-hand side that compute `Σ ±termᵢ` into `temp`, left
/// to right. `terms` is not empty.
pub(crate) fn sum(temp: &Ident, terms: &[Term]) -> (TokenStream, TokenStream) {
    let mut stmts = TokenStream::new();
    let mut chunks = terms.chunks(MAX_CHAIN).peekable();
    let mut continues = false;
    while let Some(chunk) = chunks.next() {
        let mut expr = TokenStream::new();
        if continues {
            expr.extend(quote!(#temp));
        }
        for (k, (neg, x)) in chunk.iter().enumerate() {
            match (k == 0 && !continues, neg) {
                (true, false) => expr.extend(x.clone()),
                (true, true) => expr.extend(quote!(-#x)),
                (false, false) => expr.extend(quote!(+ #x)),
                (false, true) => expr.extend(quote!(- #x)),
            }
        }
        if chunks.peek().is_none() {
            return (stmts, expr);
        }
        stmts.extend(quote!(let #temp = #expr;));
        continues = true;
    }
    (stmts, quote!(0.0))
}

/// `f₁ * f₂ * …` appended to `out`, continuing `out`'s chain when `continues`.
pub(crate) fn mul_chain(out: &mut TokenStream, factors: &[TokenStream], continues: bool) {
    for (k, f) in factors.iter().enumerate() {
        if k > 0 || continues {
            out.extend(quote!(*));
        }
        out.extend(f.clone());
    }
}

/// The statements and the final right-hand side that compute `Π num / Π den` into `temp`.
///
/// Short products keep the single-expression form `n₁ * n₂ / d` or `n₁ * n₂ / (d₁ * d₂)`.
/// Longer ones multiply the numerator in chunks and then divide by the denominator chunk
/// by chunk.
pub(crate) fn product(
    temp: &Ident,
    num: &[TokenStream],
    den: &[TokenStream],
) -> (TokenStream, TokenStream) {
    if num.len() <= MAX_CHAIN && den.len() <= MAX_CHAIN {
        let mut n = TokenStream::new();
        if num.is_empty() {
            n.extend(quote!(1.0));
        } else {
            mul_chain(&mut n, num, false);
        }
        return match den.len() {
            0 => (TokenStream::new(), n),
            1 => {
                let d0 = &den[0];
                (TokenStream::new(), quote!(#n / #d0))
            }
            _ => {
                let mut d = TokenStream::new();
                mul_chain(&mut d, den, false);
                (TokenStream::new(), quote!(#n / (#d)))
            }
        };
    }
    // Every step as an expression; all but the last become statements.
    let mut steps: Vec<TokenStream> = Vec::new();
    if num.is_empty() {
        steps.push(quote!(1.0));
    }
    for (i, chunk) in num.chunks(MAX_CHAIN).enumerate() {
        let mut e = TokenStream::new();
        if i > 0 {
            e.extend(quote!(#temp));
        }
        mul_chain(&mut e, chunk, i > 0);
        steps.push(e);
    }
    for chunk in den.chunks(MAX_CHAIN) {
        let mut d = TokenStream::new();
        mul_chain(&mut d, chunk, false);
        steps.push(quote!(#temp / (#d)));
    }
    let last = steps.pop().unwrap_or_else(|| quote!(1.0));
    let mut stmts = TokenStream::new();
    for s in steps {
        stmts.extend(quote!(let #temp = #s;));
    }
    (stmts, last)
}

#[cfg(test)]
mod tests {
    use super::*;
    use quote::format_ident;

    fn terms(n: usize) -> Vec<Term> {
        (0..n)
            .map(|i| {
                let x = format_ident!("x{}", i);
                (i % 3 == 1, quote!(#x))
            })
            .collect()
    }

    #[test]
    fn short_sums_are_one_expression() {
        let t = format_ident!("t0");
        let (stmts, rhs) = sum(&t, &terms(3));
        assert!(stmts.is_empty());
        assert_eq!(rhs.to_string(), "x0 - x1 + x2");
        let (_, rhs) = sum(&t, &[(true, quote!(y))]);
        assert_eq!(rhs.to_string(), "- y");
    }

    #[test]
    fn long_sums_continue_in_shadowing_statements() {
        let t = format_ident!("t4");
        let (stmts, rhs) = sum(&t, &terms(2 * MAX_CHAIN + 1));
        let s = stmts.to_string();
        assert_eq!(s.matches("let t4 =").count(), 2, "{s}");
        assert!(s.starts_with("let t4 = x0 - x1 + x2"), "{s}");
        assert!(s.contains("let t4 = t4 - x64 + x65"), "{s}");
        assert_eq!(rhs.to_string(), "t4 + x128");
    }

    #[test]
    fn products_split_numerator_and_denominator() {
        let t = format_ident!("t1");
        let f = |n: usize, p: &str| -> Vec<TokenStream> {
            (0..n)
                .map(|i| {
                    let x = format_ident!("{}{}", p, i);
                    quote!(#x)
                })
                .collect()
        };
        let (stmts, rhs) = product(&t, &f(2, "n"), &f(2, "d"));
        assert!(stmts.is_empty());
        assert_eq!(rhs.to_string(), "n0 * n1 / (d0 * d1)");
        let (stmts, rhs) = product(&t, &f(2, "n"), &f(1, "d"));
        assert!(stmts.is_empty());
        assert_eq!(rhs.to_string(), "n0 * n1 / d0");
        let (stmts, rhs) = product(&t, &[], &f(MAX_CHAIN + 1, "d"));
        let s = stmts.to_string();
        assert!(
            s.starts_with("let t1 = 1.0 ; let t1 = t1 / (d0 * d1"),
            "{s}"
        );
        assert_eq!(rhs.to_string(), "t1 / (d64)");
        let (stmts, rhs) = product(&t, &f(MAX_CHAIN + 2, "n"), &[]);
        assert!(stmts.to_string().starts_with("let t1 = n0 * n1"));
        assert_eq!(rhs.to_string(), "t1 * n64 * n65");
    }
}
