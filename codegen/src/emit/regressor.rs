//! Emission of the linear parameterization: `impl eldyn_runtime::LinearModel<N, P>` with
//! the regressors Φ(q, u, v, w), Y(q, q̇, q̈), Φ_g(q), the friction regressor, the nominal
//! parts κ, and the base parameters θ with their formulas and values.

use super::{body, lit, Body, VarNames};
use crate::expr::{Graph, NodeId, Var, VarKind};
use crate::model::{Linear, Model};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

/// Where a variable is read from in one generated function.
#[derive(Clone, Copy)]
enum Role {
    /// Φ and κ: q, u (accelerations), v, w (the velocity of C).
    Phi,
    /// Y and its nominal part: q, q̇, q̈, sign(q̇).
    Y,
    /// Φ_g and g₀: q only.
    Gravity,
    /// Friction: q̇ and sign(q̇).
    Friction,
}

/// `(argument, index)` of a variable, or `None` for parameters (named constants).
fn read(v: &Var, role: Role) -> Option<(&'static str, usize, bool)> {
    let k_of = |prefix: &str| -> Option<usize> { v.name.strip_prefix(prefix)?.parse().ok() };
    let (arg, k, sign) = match (v.kind, role) {
        (VarKind::Coordinate(k), _) => ("q", k as usize, false),
        (VarKind::Velocity(k), Role::Phi) => ("w", k as usize, false),
        (VarKind::Velocity(k), _) => ("qd", k as usize, false),
        (VarKind::Input, Role::Phi) => {
            if let Some(k) = k_of("v") {
                ("v", k, false)
            } else {
                ("u", k_of("a")?, false)
            }
        }
        (VarKind::Input, _) => {
            if let Some(k) = k_of("qdd") {
                ("qdd", k, false)
            } else {
                ("qd", k_of("sgn")?, true)
            }
        }
        (VarKind::Parameter, _) => return None,
    };
    Some((arg, k, sign))
}

/// `let` bindings of the inputs a body reads under `role`, and the arguments it uses.
fn bindings(
    graph: &Graph,
    names: &VarNames,
    b: &Body,
    role: Role,
) -> (TokenStream, Vec<&'static str>) {
    let mut lets = TokenStream::new();
    let mut args = Vec::new();
    for (i, v) in graph.vars().iter().enumerate() {
        if !b.uses[i] {
            continue;
        }
        let Some((arg, k, sign)) = read(v, role) else {
            continue;
        };
        let local = &names.tokens[i];
        let arg_id = Ident::new(arg, Span::call_site());
        let idx = Literal::usize_unsuffixed(k);
        if sign {
            lets.extend(quote!(let #local = signum0(#arg_id[#idx]);));
        } else {
            lets.extend(quote!(let #local = #arg_id[#idx];));
        }
        if !args.contains(&arg) {
            args.push(arg);
        }
    }
    (lets, args)
}

fn arg(used: &[&str], name: &str) -> Ident {
    super::arg_name(used, name)
}

/// An N×P matrix from row-major entries.
fn matrix_np(entries: &[TokenStream], n: usize, p: usize) -> TokenStream {
    let cols: Vec<TokenStream> = (0..p)
        .map(|c| {
            let col: Vec<&TokenStream> = (0..n).map(|r| &entries[r * p + c]).collect();
            quote!([#(#col),*])
        })
        .collect();
    quote!(SMatrix::from_array_storage(ArrayStorage([#(#cols),*])))
}

/// What the emitted functions need from the module emitter.
pub(super) struct Emitted {
    /// Module-level items (the constant `P`).
    pub items: TokenStream,
    /// The `impl LinearModel<N, P>` block.
    pub imp: TokenStream,
    /// Whether `signum0` is called.
    pub uses_sign: bool,
    /// Operation counts, for the documentation.
    pub bodies: Vec<Body>,
    /// The name of each function of `bodies`, in the same order.
    pub names: Vec<&'static str>,
}

/// The regressor items of `model`.
pub(super) fn emit(
    model: &Model,
    linear: &Linear,
    names: &VarNames,
    type_name: &Ident,
) -> Result<Emitted, String> {
    let n = model.dof();
    let p = linear.len();
    let graph = &model.graph;
    let src = &model.source;
    let mut fns = TokenStream::new();
    let mut bodies = Vec::new();
    let mut fn_names = Vec::new();
    let mut uses_sign = false;
    let forms = &linear.forms;
    let flat = |rows: &[Vec<NodeId>]| -> Vec<NodeId> { rows.iter().flatten().copied().collect() };

    // (function, doc, form rows or nominal, role, signature kind)
    struct Item<'a> {
        name: &'static str,
        doc: String,
        outputs: Vec<NodeId>,
        matrix: bool,
        role: Role,
        _src: &'a str,
    }
    let items = [
        Item {
            name: "phi",
            doc: format!(" Φ(q, u, v, w) of (14.4): M(q)u + C(q, w)v + g(q) = Φθ + κ, for the unknown parameters of `{src}`"),
            outputs: flat(&linear.columns(&forms.phi)),
            matrix: true,
            role: Role::Phi,
            _src: src,
        },
        Item {
            name: "kappa",
            doc: " κ(q, u, v, w) = M₀(q)u + C₀(q, w)v + g₀(q) of (14.9): what does not depend on θ".into(),
            outputs: forms.phi.nominal.clone(),
            matrix: false,
            role: Role::Phi,
            _src: src,
        },
        Item {
            name: "regressor",
            doc: " Y(q, q̇, q̈) of (14.5) with the friction columns: M q̈ + C(q, q̇)q̇ + g + f(q̇) = Yθ + κ_Y".into(),
            outputs: flat(&linear.columns(&forms.y)),
            matrix: true,
            role: Role::Y,
            _src: src,
        },
        Item {
            name: "regressor_nominal",
            doc: " κ_Y(q, q̇, q̈) = κ(q, q̈, q̇, q̇) + f₀(q̇): the part of the inverse dynamics that does not depend on θ".into(),
            outputs: forms.y.nominal.clone(),
            matrix: false,
            role: Role::Y,
            _src: src,
        },
        Item {
            name: "gravity_regressor",
            doc: " Φ_g(q) = Φ(q, 0, 0, 0) of (15.5): g(q) = Φ_g θ + g₀".into(),
            outputs: flat(&linear.columns(&forms.gravity)),
            matrix: true,
            role: Role::Gravity,
            _src: src,
        },
        Item {
            name: "gravity_nominal",
            doc: " g₀(q): the part of g(q) that does not depend on θ".into(),
            outputs: forms.gravity.nominal.clone(),
            matrix: false,
            role: Role::Gravity,
            _src: src,
        },
        Item {
            name: "friction_regressor",
            doc: " Φ_f(q̇): f(q̇) = Φ_f θ + f₀, the friction columns of Y".into(),
            outputs: flat(&linear.columns(&forms.friction)),
            matrix: true,
            role: Role::Friction,
            _src: src,
        },
        Item {
            name: "friction_nominal",
            doc: " f₀(q̇): the friction that does not depend on θ".into(),
            outputs: forms.friction.nominal.clone(),
            matrix: false,
            role: Role::Friction,
            _src: src,
        },
    ];
    for item in items {
        let b = body(graph, names, &item.outputs, item.name)?;
        let (lets, used) = bindings(graph, names, &b, item.role);
        uses_sign |= lets.to_string().contains("signum0");
        let stmts = &b.stmts;
        let out = if item.matrix {
            matrix_np(&b.outputs, n, p)
        } else {
            super::vector(&b.outputs)
        };
        let ret = if item.matrix {
            quote!(SMatrix<f64, N, P>)
        } else {
            quote!(SVector<f64, N>)
        };
        let doc = format!("{}; {} operations.", item.doc, b.ops);
        let fname = Ident::new(item.name, Span::call_site());
        let sig = match item.role {
            Role::Phi => {
                let (q, u, v, w) = (
                    arg(&used, "q"),
                    arg(&used, "u"),
                    arg(&used, "v"),
                    arg(&used, "w"),
                );
                quote!(#q: &SVector<f64, N>, #u: &SVector<f64, N>, #v: &SVector<f64, N>, #w: &SVector<f64, N>)
            }
            Role::Y => {
                let (q, qd, qdd) = (arg(&used, "q"), arg(&used, "qd"), arg(&used, "qdd"));
                quote!(#q: &SVector<f64, N>, #qd: &SVector<f64, N>, #qdd: &SVector<f64, N>)
            }
            Role::Gravity => {
                let q = arg(&used, "q");
                quote!(#q: &SVector<f64, N>)
            }
            Role::Friction => {
                let qd = arg(&used, "qd");
                quote!(#qd: &SVector<f64, N>)
            }
        };
        fns.extend(quote! {
            #[doc = #doc]
            #[inline]
            fn #fname(&self, #sig) -> #ret { #lets #stmts #out }
        });
        bodies.push(b);
        fn_names.push(item.name);
    }

    let mut params = Vec::new();
    for b in &linear.base {
        let (name, formula) = (&b.name, &b.formula);
        let value = lit(b.value, &format!("the value of base parameter `{name}`"))?;
        params.push(
            quote!(::eldyn_runtime::Parameter { name: #name, formula: #formula, value: #value }),
        );
    }
    let unknown: Vec<&String> = linear.unknown.iter().collect();
    let p_lit = Literal::usize_unsuffixed(p);
    let id = &linear.identifiability;
    let p_doc = format!(
        " Number of base parameters θ: the standard parameters of {} reduced to a set whose regressor has full column rank over {} random states (kept columns' smallest relative residual {:.3e}, dropped columns' largest {:.3e}, tolerance {:.0e}).",
        if linear.unknown.is_empty() {
            "no unknown parameter".to_string()
        } else {
            format!("`{}`", linear.unknown.join("`, `"))
        },
        id.samples,
        id.min_kept_residual,
        id.max_dropped_residual,
        id.tolerance
    );
    let mut table = vec![
        String::new(),
        " | θ | formula | value |".to_string(),
        " |---|---|---|".to_string(),
    ];
    for b in &linear.base {
        table.push(format!(
            " | `{}` | `{}` | {:e} |",
            b.name, b.formula, b.value
        ));
    }
    let table = table.iter().map(|l| quote!(#[doc = #l]));
    let items = quote! {
        #[doc = #p_doc]
        #(#table)*
        pub const P: usize = #p_lit;
        /// Object-safe handle of the linear parameterization, for tools that pick a model at run time.
        pub const LINEAR: Option<&'static dyn ::eldyn_runtime::DynLinear> = Some(&::eldyn_runtime::ErasedLinear::<#type_name, N, P>(#type_name));
    };
    let (fns, functions) = super::hoist::hoist(fns)?;
    let imp = quote! {
        impl ::eldyn_runtime::LinearModel<N, P> for #type_name {
            const PARAMETERS: [::eldyn_runtime::Parameter; P] = [#(#params),*];
            const UNKNOWN: &'static [&'static str] = &[#(#unknown),*];
            #fns
        }

        #functions
    };
    Ok(Emitted {
        items,
        imp,
        uses_sign,
        bodies,
        names: fn_names,
    })
}
