//! The bodies of the trait methods as functions of the module.
//!
//! Each generated method whose body reads `self` only to call another such method becomes a
//! module-level function of the same name, attributes and parameters less the receiver,
//! and the method, with the same documentation, a one-line call of it. The code is the
//! same; its statements sit one level of indentation less deep, which is four bytes on
//! each of a body's thousands of lines (6–7 % of a seven-joint arm's module).

use proc_macro2::{Delimiter, Group, TokenStream, TokenTree};
use quote::{format_ident, quote};
use std::collections::BTreeSet;

/// Splits the methods of an `impl` block into the methods that stay and the functions of
/// the module: `(methods, functions)`.
pub(super) fn hoist(methods: TokenStream) -> Result<(TokenStream, TokenStream), String> {
    let block: syn::ItemImpl = syn::parse2(quote!(impl Methods { #methods }))
        .map_err(|e| format!("internal error: generated methods do not parse: {e}"))?;
    // The candidates: methods of `&self` whose parameters are plain names.
    let mut movable: BTreeSet<String> = block
        .items
        .iter()
        .filter_map(|item| match item {
            syn::ImplItem::Fn(f) if params(&f.sig).is_some() => Some(f.sig.ident.to_string()),
            _ => None,
        })
        .collect();
    // Drop each whose body reads `self` other than to call a candidate, until none does.
    loop {
        let before = movable.len();
        let keep: BTreeSet<String> = block
            .items
            .iter()
            .filter_map(|item| match item {
                syn::ImplItem::Fn(f) if movable.contains(&f.sig.ident.to_string()) => {
                    let body = statements(&f.block);
                    rewrite(body, &movable).map(|_| f.sig.ident.to_string())
                }
                _ => None,
            })
            .collect();
        movable = keep;
        if movable.len() == before {
            break;
        }
    }
    let mut kept = TokenStream::new();
    let mut functions = TokenStream::new();
    for item in &block.items {
        let syn::ImplItem::Fn(f) = item else {
            kept.extend(quote!(#item));
            continue;
        };
        let name = &f.sig.ident;
        if !movable.contains(&name.to_string()) {
            kept.extend(quote!(#item));
            continue;
        }
        let (names, types) = params(&f.sig).expect("a candidate's parameters are names");
        let body = rewrite(statements(&f.block), &movable)
            .expect("a kept method's body only calls kept methods");
        let attrs = &f.attrs;
        let output = &f.sig.output;
        functions.extend(quote! {
            #(#attrs)*
            fn #name(#(#names: #types),*) #output { #body }
        });
        // The method's own parameters without the underscore of an unused one: they are
        // all passed on. Its documentation stays too, for the crate's rustdoc.
        let plain: Vec<syn::Ident> = names
            .iter()
            .map(|n| format_ident!("{}", n.to_string().trim_start_matches('_')))
            .collect();
        let docs = attrs.iter().filter(|a| a.path().is_ident("doc"));
        kept.extend(quote! {
            #(#docs)*
            #[inline]
            fn #name(&self, #(#plain: #types),*) #output { #name(#(#plain),*) }
        });
    }
    Ok((kept, functions))
}

/// The parameter names and types after a `&self` receiver, when every one is a plain name
/// and none of them, less a leading underscore, is empty.
fn params(sig: &syn::Signature) -> Option<(Vec<syn::Ident>, Vec<TokenStream>)> {
    let mut inputs = sig.inputs.iter();
    match inputs.next()? {
        syn::FnArg::Receiver(r) if r.reference.is_some() && r.mutability.is_none() => {}
        _ => return None,
    }
    if !sig.generics.params.is_empty() || sig.generics.where_clause.is_some() {
        return None;
    }
    let mut names = Vec::new();
    let mut types = Vec::new();
    for input in inputs {
        let syn::FnArg::Typed(t) = input else {
            return None;
        };
        let syn::Pat::Ident(p) = &*t.pat else {
            return None;
        };
        if p.by_ref.is_some() || p.mutability.is_some() || p.subpat.is_some() {
            return None;
        }
        if p.ident.to_string().trim_start_matches('_').is_empty() {
            return None;
        }
        names.push(p.ident.clone());
        let ty = &t.ty;
        types.push(quote!(#ty));
    }
    Some((names, types))
}

/// The tokens with every `self.name(` of a name in `movable` written `name(`; `None` when
/// `self` is read any other way, or `Self` named.
fn rewrite(tokens: TokenStream, movable: &BTreeSet<String>) -> Option<TokenStream> {
    let tts: Vec<TokenTree> = tokens.into_iter().collect();
    let mut out = TokenStream::new();
    let mut i = 0;
    while i < tts.len() {
        match &tts[i] {
            TokenTree::Ident(id) if id == "Self" => return None,
            TokenTree::Ident(id) if id == "self" => {
                let call = match (tts.get(i + 1), tts.get(i + 2), tts.get(i + 3)) {
                    (
                        Some(TokenTree::Punct(dot)),
                        Some(TokenTree::Ident(name)),
                        Some(TokenTree::Group(args)),
                    ) if dot.as_char() == '.'
                        && args.delimiter() == Delimiter::Parenthesis
                        && movable.contains(&name.to_string()) =>
                    {
                        Some((name.clone(), args.clone()))
                    }
                    _ => None,
                };
                let (name, args) = call?;
                let inner = rewrite(args.stream(), movable)?;
                out.extend([
                    TokenTree::Ident(name),
                    TokenTree::Group(Group::new(Delimiter::Parenthesis, inner)),
                ]);
                i += 4;
            }
            TokenTree::Group(g) => {
                let inner = rewrite(g.stream(), movable)?;
                let mut group = Group::new(g.delimiter(), inner);
                group.set_span(g.span());
                out.extend([TokenTree::Group(group)]);
                i += 1;
            }
            other => {
                out.extend([other.clone()]);
                i += 1;
            }
        }
    }
    Some(out)
}

/// The statements of a block, without its braces.
fn statements(block: &syn::Block) -> TokenStream {
    let stmts = &block.stmts;
    quote!(#(#stmts)*)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn split(methods: TokenStream) -> (String, String) {
        let (kept, functions) = hoist(methods).unwrap();
        (kept.to_string(), functions.to_string())
    }

    #[test]
    fn a_method_becomes_a_function_and_a_call() {
        let (kept, functions) = split(quote! {
            #[doc = " Gravity."]
            #[inline]
            fn gravity(&self, _q: &SVector<f64, N>) -> SVector<f64, N> { let t = 1.0; v(t) }
        });
        assert_eq!(
            functions,
            quote! {
                #[doc = " Gravity."]
                #[inline]
                fn gravity(_q: &SVector<f64, N>) -> SVector<f64, N> { let t = 1.0; v(t) }
            }
            .to_string()
        );
        assert_eq!(
            kept,
            quote! {
                #[doc = " Gravity."]
                #[inline]
                fn gravity(&self, q: &SVector<f64, N>) -> SVector<f64, N> { gravity(q) }
            }
            .to_string()
        );
    }

    #[test]
    fn calls_of_moved_methods_lose_their_receiver() {
        let (kept, functions) = split(quote! {
            fn friction(&self, qd: &V) -> V { *qd }
            fn bias(&self, q: &V, qd: &V) -> V { f(q) + (self.friction(qd)) }
        });
        assert!(functions.contains("(friction (qd))"), "{functions}");
        assert!(!functions.contains("self"), "{functions}");
        assert!(kept.contains("fn bias (& self , q : & V , qd : & V) -> V { bias (q , qd) }"));
    }

    #[test]
    fn a_body_that_reads_self_otherwise_stays_a_method() {
        // `other` is not a generated method; `uses` calls a method that stays.
        let (kept, functions) = split(quote! {
            fn stays(&self, q: &V) -> V { self.other(q) }
            fn uses(&self, q: &V) -> V { self.stays(q) }
            fn reads(&self) -> f64 { self.0 }
            fn names(&self) -> usize { Self::N }
            fn moves(&self, q: &V) -> V { *q }
        });
        assert!(kept.contains("fn names (& self) -> usize { Self :: N }"));
        assert!(kept.contains("fn stays (& self , q : & V) -> V { self . other (q) }"));
        assert!(kept.contains("fn uses (& self , q : & V) -> V { self . stays (q) }"));
        assert!(kept.contains("fn reads (& self) -> f64 { self . 0 }"));
        assert_eq!(
            functions,
            quote!(
                fn moves(q: &V) -> V {
                    *q
                }
            )
            .to_string()
        );
    }
}
