//! The Lagrangian description format: coordinates, parameters, the upper triangle of
//! M(q) and the potential U(q) as expression strings, in TOML.
//!
//! ```toml
//! name = "pendulum"                 # optional, defaults to the file stem
//! description = "ideal pendulum"    # optional
//! potential = "mgl*(1 - cos(q))"    # U(q)
//!
//! [parameters]
//! J = 1.0
//! mgl = 1.0
//!
//! [[coordinates]]
//! name = "q"
//! type = "revolute"                 # revolute (default) | prismatic | generic
//! limits = [-3.2, 3.2]              # optional
//! actuated = true                   # optional, default true
//! viscous = 0.0                     # optional friction coefficients
//! coulomb = 0.0
//!
//! [mass]                            # upper (or lower) triangle; missing entries are 0
//! q.q = "J"
//! ```

mod expr_parse;

pub use expr_parse::{parse_expr, ExprError, MAX_EXPONENT, MAX_NESTING, MAX_TOKENS};

use crate::diag::Diagnostic;
use crate::expr::{Graph, NodeId, VarKind};
use crate::model::{Coordinate, CoordinateKind, Model};
use serde::Deserialize;
use std::collections::BTreeMap;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSpec {
    name: Option<Spanned<String>>,
    description: Option<String>,
    potential: Option<Spanned<String>>,
    form: Option<Spanned<String>>,
    unknown: Option<Spanned<Vec<Spanned<String>>>>,
    #[serde(default)]
    parameters: BTreeMap<Spanned<String>, Spanned<ParamValue>>,
    #[serde(default)]
    coordinates: Vec<CoordSpec>,
    #[serde(default)]
    mass: BTreeMap<Spanned<String>, BTreeMap<Spanned<String>, Spanned<String>>>,
    #[serde(default)]
    coriolis: BTreeMap<Spanned<String>, BTreeMap<Spanned<String>, Spanned<String>>>,
    #[serde(default)]
    gravity: BTreeMap<Spanned<String>, Spanned<String>>,
}

/// A parameter's value: a number, or an expression in other parameters.
enum ParamValue {
    Number(f64),
    Formula(String),
}

/// By hand rather than `#[serde(untagged)]`, whose error for anything else ("data did not
/// match any variant of untagged enum") names neither what was found nor what is wanted.
impl<'de> Deserialize<'de> for ParamValue {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = ParamValue;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number or a formula in quotes")
            }
            fn visit_f64<E: serde::de::Error>(self, x: f64) -> Result<ParamValue, E> {
                Ok(ParamValue::Number(x))
            }
            fn visit_i64<E: serde::de::Error>(self, x: i64) -> Result<ParamValue, E> {
                Ok(ParamValue::Number(x as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, x: u64) -> Result<ParamValue, E> {
                Ok(ParamValue::Number(x as f64))
            }
            fn visit_str<E: serde::de::Error>(self, x: &str) -> Result<ParamValue, E> {
                Ok(ParamValue::Formula(x.to_owned()))
            }
        }
        d.deserialize_any(Visitor)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CoordSpec {
    name: Spanned<String>,
    #[serde(rename = "type")]
    kind: Option<Spanned<String>>,
    limits: Option<Spanned<Vec<f64>>>,
    actuated: Option<bool>,
    viscous: Option<Spanned<ParamValue>>,
    coulomb: Option<Spanned<ParamValue>>,
}

const RESERVED: [&str; 5] = ["sin", "cos", "tan", "sqrt", "pi"];

/// Whether `name` is a valid symbol in expressions.
fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Reads a Lagrangian description. `file` is the path shown in diagnostics and in the
/// generated header; `source` is the file's text.
pub fn load(file: &str, source: &str) -> Result<Model, Diagnostic> {
    let spec: FileSpec = toml::from_str(source).map_err(|e| {
        let d = Diagnostic::new(file, e.message().trim().to_string());
        match e.span() {
            Some(span) => d.at(source, span),
            None => d,
        }
    })?;
    let err = |span: std::ops::Range<usize>, key: &str, msg: String| {
        Diagnostic::new(file, msg).with_key(key).at(source, span)
    };

    let name = match &spec.name {
        Some(n) => {
            if n.get_ref().trim().is_empty() {
                return Err(err(n.span(), "name", "name must not be empty".into()));
            }
            n.get_ref().clone()
        }
        None => file_stem(file),
    };

    let mut graph = Graph::new();
    let mut symbols: BTreeMap<String, NodeId> = BTreeMap::new();
    for pname in spec.parameters.keys() {
        let key = format!("parameters.{}", pname.get_ref());
        let n = pname.get_ref();
        if !is_identifier(n) || RESERVED.contains(&n.as_str()) {
            return Err(err(
                pname.span(),
                &key,
                format!("`{n}` cannot be a parameter name (use letters, digits and `_`, not a function name or `pi`)"),
            ));
        }
    }
    let values = parameter_values(file, source, &spec.parameters)?;
    for pname in spec.parameters.keys() {
        let n = pname.get_ref();
        let (_, node) = graph.add_var(n, VarKind::Parameter, Some(values[n]));
        symbols.insert(n.clone(), node);
    }

    if spec.coordinates.is_empty() {
        return Err(Diagnostic::new(
            file,
            "no `[[coordinates]]` given: a model needs at least one",
        )
        .with_key("coordinates"));
    }
    crate::limits::check_dof(file, spec.coordinates.len())
        .map_err(|d| d.with_key("coordinates"))?;
    let mut coords = Vec::new();
    let mut coord_index: BTreeMap<String, usize> = BTreeMap::new();
    for (i, c) in spec.coordinates.iter().enumerate() {
        let key = format!("coordinates[{i}]");
        let n = c.name.get_ref();
        if !is_identifier(n) || RESERVED.contains(&n.as_str()) {
            return Err(err(
                c.name.span(),
                &format!("{key}.name"),
                format!("`{n}` cannot be a coordinate name (use letters, digits and `_`)"),
            ));
        }
        if coord_index.contains_key(n) {
            return Err(err(
                c.name.span(),
                &format!("{key}.name"),
                format!("duplicate coordinate name `{n}`"),
            ));
        }
        if symbols.contains_key(n) {
            return Err(err(
                c.name.span(),
                &format!("{key}.name"),
                format!("coordinate `{n}` has the name of a parameter"),
            ));
        }
        let kind = match c.kind.as_ref().map(|k| (k.get_ref().as_str(), k.span())) {
            None | Some(("revolute", _)) => CoordinateKind::Revolute,
            Some(("prismatic", _)) => CoordinateKind::Prismatic,
            Some(("generic", _)) => CoordinateKind::Generic,
            Some((other, span)) => {
                return Err(err(
                    span,
                    &format!("{key}.type"),
                    format!(
                    "unknown coordinate type `{other}` (expected revolute, prismatic or generic)"
                ),
                ))
            }
        };
        let mut coord = Coordinate::new(n, kind);
        if let Some(l) = &c.limits {
            let v = l.get_ref();
            let ok = v.len() == 2 && v.iter().all(|x| x.is_finite()) && v[0] < v[1];
            if !ok {
                return Err(err(
                    l.span(),
                    &format!("{key}.limits"),
                    "limits must be two finite numbers [lower, upper] with lower < upper".into(),
                ));
            }
            coord.limits = Some((v[0], v[1]));
        }
        coord.actuated = c.actuated.unwrap_or(true);
        for (field, value) in [("viscous", &c.viscous), ("coulomb", &c.coulomb)] {
            if let Some(v) = value {
                let x = match v.get_ref() {
                    ParamValue::Number(x) => *x,
                    ParamValue::Formula(text) => {
                        let base = v.span().start + string_prefix_len(&source[v.span()]);
                        eval_formula(text, &values).map_err(|e| {
                            err(
                                base + e.span.start..base + e.span.end,
                                &format!("{key}.{field}"),
                                e.message,
                            )
                        })?
                    }
                };
                if !(x.is_finite() && x >= 0.0) {
                    return Err(err(
                        v.span(),
                        &format!("{key}.{field}"),
                        format!("friction coefficient must be finite and non-negative, got {x}"),
                    ));
                }
                if field == "viscous" {
                    coord.viscous = x;
                } else {
                    coord.coulomb = x;
                }
            }
        }
        coord_index.insert(n.clone(), i);
        coords.push(coord);
    }

    let mut model = Model::new(&name, file, graph, coords);
    model.description = spec.description.clone();
    for (i, &v) in model.q.iter().enumerate() {
        symbols.insert(model.coordinates[i].name.clone(), model.graph.var_node(v));
    }

    let parse =
        |model: &mut Model, text: &Spanned<String>, key: &str| -> Result<NodeId, Diagnostic> {
            parse_expr(text.get_ref(), &mut model.graph, &symbols).map_err(|e| {
                let base = text.span().start + string_prefix_len(&source[text.span()]);
                err(base + e.span.start..base + e.span.end, key, e.message)
            })
        };

    let explicit = match spec.form.as_ref().map(|f| (f.get_ref().as_str(), f.span())) {
        None | Some(("lagrangian", _)) => false,
        Some(("explicit", _)) => true,
        Some((other, span)) => {
            return Err(err(
                span,
                "form",
                format!("unknown form `{other}` (expected lagrangian or explicit)"),
            ))
        }
    };
    let n = model.dof();
    let mut given = vec![false; n * n];
    for (row, cols) in &spec.mass {
        let Some(&i) = coord_index.get(row.get_ref()) else {
            return Err(err(
                row.span(),
                &format!("mass.{}", row.get_ref()),
                format!("`{}` is not a coordinate", row.get_ref()),
            ));
        };
        for (col, text) in cols {
            let key = format!("mass.{}.{}", row.get_ref(), col.get_ref());
            let Some(&j) = coord_index.get(col.get_ref()) else {
                return Err(err(
                    col.span(),
                    &key,
                    format!("`{}` is not a coordinate", col.get_ref()),
                ));
            };
            if given[i * n + j] || (!explicit && given[j * n + i]) {
                return Err(err(
                    col.span(),
                    &key,
                    if explicit {
                        "entry given twice".into()
                    } else {
                        "entry given twice (M is symmetric: give one of M_ij, M_ji)".into()
                    },
                ));
            }
            given[i * n + j] = true;
            let e = parse(&mut model, text, &key)?;
            if explicit {
                model.set_mass_entry(i, j, e);
            } else {
                model.set_mass(i, j, e);
            }
        }
    }
    for i in 0..n {
        if !given[i * n + i] {
            let c = &model.coordinates[i].name;
            return Err(Diagnostic::new(
                file,
                format!("diagonal entry `mass.{c}.{c}` is missing: M(q) must be positive definite"),
            )
            .with_key(format!("mass.{c}.{c}")));
        }
    }
    if let Some(u) = &spec.potential {
        model.potential = parse(&mut model, u, "potential")?;
    }
    if explicit {
        model.symmetric_mass =
            (0..n).all(|i| (0..n).all(|j| model.mass[i * n + j] == model.mass[j * n + i]));
    }
    if !explicit {
        if let Some((key, _)) = spec.coriolis.iter().next() {
            return Err(err(
                key.span(),
                &format!("coriolis.{}", key.get_ref()),
                "`[coriolis]` is only read with `form = \"explicit\"`: a Lagrangian model derives C(q, q̇) from M(q)".into(),
            ));
        }
        if let Some((key, _)) = spec.gravity.iter().next() {
            return Err(err(
                key.span(),
                &format!("gravity.{}", key.get_ref()),
                "`[gravity]` is only read with `form = \"explicit\"`: a Lagrangian model derives g(q) from `potential`".into(),
            ));
        }
    } else {
        explicit_parts(&mut model, &spec, &coord_index, &symbols, file, source)?;
    }
    // Friction coefficients as expressions, so that the regressor sees their parameters.
    for (i, c) in spec.coordinates.iter().enumerate() {
        for (field, value) in [("viscous", &c.viscous), ("coulomb", &c.coulomb)] {
            if let Some(v) = value {
                if let ParamValue::Formula(text) = v.get_ref() {
                    let spanned = Spanned::new(v.span(), text.clone());
                    let params: BTreeMap<String, NodeId> = symbols
                        .iter()
                        .filter(|(k, _)| !coord_index.contains_key(*k))
                        .map(|(k, v)| (k.clone(), *v))
                        .collect();
                    let node = parse_expr(text, &mut model.graph, &params).map_err(|e| {
                        let base =
                            spanned.span().start + string_prefix_len(&source[spanned.span()]);
                        err(
                            base + e.span.start..base + e.span.end,
                            &format!("coordinates[{i}].{field}"),
                            e.message,
                        )
                    })?;
                    if field == "viscous" {
                        model.viscous[i] = node;
                    } else {
                        model.coulomb[i] = node;
                    }
                }
            }
        }
    }
    if let Some(list) = &spec.unknown {
        let mut names = Vec::new();
        for name in list.get_ref() {
            if !spec
                .parameters
                .keys()
                .any(|k| k.get_ref() == name.get_ref())
            {
                return Err(err(
                    name.span(),
                    "unknown",
                    format!("`{}` is not a parameter", name.get_ref()),
                ));
            }
            names.push(name.get_ref().clone());
        }
        model.unknown = Some(names);
    }
    check_positive_definite(&model).map_err(|m| Diagnostic::new(file, m).with_key("mass"))?;
    Ok(model)
}

/// `[coriolis]` and `[gravity]` of an explicit-form model.
fn explicit_parts(
    model: &mut Model,
    spec: &FileSpec,
    coord_index: &BTreeMap<String, usize>,
    symbols: &BTreeMap<String, NodeId>,
    file: &str,
    source: &str,
) -> Result<(), Diagnostic> {
    let n = model.dof();
    let err = |span: std::ops::Range<usize>, key: &str, msg: String| {
        Diagnostic::new(file, msg).with_key(key).at(source, span)
    };
    // C may read the velocities, named `<coordinate>_dot`.
    let mut with_velocities = symbols.clone();
    for (i, c) in model.coordinates.iter().enumerate() {
        let name = format!("{}_dot", c.name);
        if with_velocities.contains_key(&name) {
            return Err(Diagnostic::new(
                file,
                format!(
                    "`{name}` names a parameter and the velocity of `{}`",
                    c.name
                ),
            )
            .with_key("coriolis"));
        }
        with_velocities.insert(name, model.graph.var_node(model.qd[i]));
    }
    let lookup = |key: &Spanned<String>, what: &str| {
        coord_index.get(key.get_ref()).copied().ok_or_else(|| {
            err(
                key.span(),
                &format!("{what}.{}", key.get_ref()),
                format!("`{}` is not a coordinate", key.get_ref()),
            )
        })
    };
    let parse = |model: &mut Model,
                 text: &Spanned<String>,
                 key: &str,
                 syms: &BTreeMap<String, NodeId>|
     -> Result<NodeId, Diagnostic> {
        parse_expr(text.get_ref(), &mut model.graph, syms).map_err(|e| {
            let base = text.span().start + string_prefix_len(&source[text.span()]);
            err(base + e.span.start..base + e.span.end, key, e.message)
        })
    };
    let mut coriolis = vec![model.graph.zero(); n * n];
    for (row, cols) in &spec.coriolis {
        let i = lookup(row, "coriolis")?;
        for (col, text) in cols {
            let j = lookup(col, "coriolis")?;
            let key = format!("coriolis.{}.{}", row.get_ref(), col.get_ref());
            let e = parse(model, text, &key, &with_velocities)?;
            // C(q, q̇) must be linear in q̇.
            for &v in &model.qd.clone() {
                let d = model.graph.diff(e, v);
                for &w in &model.qd.clone() {
                    if model.graph.diff(d, w) != model.graph.zero() {
                        return Err(err(
                            text.span(),
                            &key,
                            "C(q, q̇) must be linear in the velocities".into(),
                        ));
                    }
                }
            }
            coriolis[i * n + j] = e;
        }
    }
    model.explicit_coriolis = Some(coriolis);
    if !spec.gravity.is_empty() {
        let mut gravity = vec![model.graph.zero(); n];
        for (row, text) in &spec.gravity {
            let i = lookup(row, "gravity")?;
            let key = format!("gravity.{}", row.get_ref());
            gravity[i] = parse(model, text, &key, symbols)?;
        }
        model.explicit_gravity = Some(gravity);
    }
    Ok(())
}

/// The values of every parameter: numbers as given, formulas evaluated in dependency
/// order (a formula may use any other parameter; cycles are an error).
fn parameter_values(
    file: &str,
    source: &str,
    params: &BTreeMap<Spanned<String>, Spanned<ParamValue>>,
) -> Result<BTreeMap<String, f64>, Diagnostic> {
    let mut values: BTreeMap<String, f64> = BTreeMap::new();
    let err = |span: std::ops::Range<usize>, key: &str, msg: String| {
        Diagnostic::new(file, msg).with_key(key).at(source, span)
    };
    for (name, value) in params {
        if let ParamValue::Number(v) = value.get_ref() {
            if !v.is_finite() {
                return Err(err(
                    value.span(),
                    &format!("parameters.{}", name.get_ref()),
                    format!("parameter value must be finite, got {v}"),
                ));
            }
            values.insert(name.get_ref().clone(), *v);
        }
    }
    let all: Vec<&str> = params.keys().map(|k| k.get_ref().as_str()).collect();
    // Each round resolves at least one formula, so at most as many rounds as formulas.
    loop {
        let mut progress = false;
        let mut pending = None;
        for (name, value) in params {
            let ParamValue::Formula(text) = value.get_ref() else {
                continue;
            };
            if values.contains_key(name.get_ref()) {
                continue;
            }
            let key = format!("parameters.{}", name.get_ref());
            let base = value.span().start + string_prefix_len(&source[value.span()]);
            match eval_formula(text, &values) {
                Ok(x) if x.is_finite() => {
                    values.insert(name.get_ref().clone(), x);
                    progress = true;
                }
                Ok(x) => {
                    return Err(err(
                        value.span(),
                        &key,
                        format!("parameter value must be finite, got {x}"),
                    ))
                }
                Err(e) => {
                    let known = e.message.starts_with("unknown symbol")
                        && all.iter().any(|p| e.message.contains(&format!("`{p}`")));
                    if !known {
                        return Err(err(base + e.span.start..base + e.span.end, &key, e.message));
                    }
                    pending.get_or_insert((name.span(), key));
                }
            }
        }
        match pending {
            None => return Ok(values),
            Some((span, key)) if !progress => {
                return Err(err(
                    span,
                    &key,
                    "parameter formulas refer to each other in a cycle".into(),
                ))
            }
            Some(_) => {}
        }
    }
}

/// Evaluates a formula over numeric parameter values.
fn eval_formula(text: &str, values: &BTreeMap<String, f64>) -> Result<f64, ExprError> {
    let mut g = Graph::new();
    let mut symbols = BTreeMap::new();
    for (name, &v) in values {
        symbols.insert(name.clone(), g.constant(v));
    }
    let e = parse_expr(text, &mut g, &symbols)?;
    Ok(g.eval(e, &[]))
}

/// Length of the opening quote(s) of a TOML string token.
fn string_prefix_len(token: &str) -> usize {
    if token.starts_with("\"\"\"") || token.starts_with("'''") {
        3 + usize::from(token[3..].starts_with('\n'))
    } else {
        1
    }
}

/// The file name without directories and extensions.
pub(crate) fn file_stem(file: &str) -> String {
    let base = file.rsplit(['/', '\\']).next().unwrap_or(file);
    base.split('.').next().unwrap_or(base).to_string()
}

/// Configurations sampled beside the reference one when M is checked.
const DEFINITENESS_SAMPLES: usize = 256;

/// Rejects models whose M is not positive definite at the reference configuration (q = 0,
/// or the middle of the limits) or at any of [`DEFINITENESS_SAMPLES`] configurations drawn
/// from the coordinates' range: the limits where given, a full turn [−π, π] for an angle
/// without limits; a displacement or generic coordinate without limits stays at its
/// reference value (no range can be assumed for it). The draws come from a fixed seed, so
/// the check and its message are the same on every run.
fn check_positive_definite(model: &Model) -> Result<(), String> {
    let reference: Vec<f64> = model
        .coordinates
        .iter()
        .map(|c| match c.limits {
            Some((lo, hi)) if !(lo..=hi).contains(&0.0) => 0.5 * (lo + hi),
            _ => 0.0,
        })
        .collect();
    let ranges: Vec<Option<(f64, f64)>> = model
        .coordinates
        .iter()
        .map(|c| match (c.limits, c.kind) {
            (Some((lo, hi)), _) => Some((lo, hi)),
            (None, CoordinateKind::Revolute) => {
                Some((-core::f64::consts::PI, core::f64::consts::PI))
            }
            (None, _) => None,
        })
        .collect();
    let mut ev = crate::expr::Evaluator::new(&model.graph, &model.mass);
    definite_at(model, &mut ev, &reference)?;
    if ranges.iter().all(Option::is_none) {
        return Ok(());
    }
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..DEFINITENESS_SAMPLES {
        let q: Vec<f64> = ranges
            .iter()
            .zip(&reference)
            .map(|(r, &q0)| r.map_or(q0, |(lo, hi)| lo + (hi - lo) * uniform()))
            .collect();
        definite_at(model, &mut ev, &q)?;
    }
    Ok(())
}

/// Whether the symmetric part of M(q) is finite and positive definite at `q` (Cholesky).
fn definite_at(model: &Model, ev: &mut crate::expr::Evaluator, q: &[f64]) -> Result<(), String> {
    let n = model.dof();
    let vars = model.assignment(q, &vec![0.0; n]);
    let m = ev.eval(&model.graph, &vars);
    // The symmetric part: xᵀMx > 0 for all x ≠ 0 whether or not M is symmetric.
    let m: Vec<f64> = (0..n * n)
        .map(|k| 0.5 * (m[k] + m[(k % n) * n + k / n]))
        .collect();
    if let Some(bad) = m.iter().position(|x| !x.is_finite()) {
        return Err(format!("M(q) is not finite at q = {q:?} (entry {bad})"));
    }
    let mut l = vec![0.0; n * n];
    for j in 0..n {
        let mut d = m[j * n + j];
        for k in 0..j {
            d -= l[j * n + k] * l[j * n + k];
        }
        if d <= 0.0 {
            return Err(format!(
                "M(q) is not positive definite at q = {q:?} (pivot {j} is {d:e})"
            ));
        }
        let d = d.sqrt();
        l[j * n + j] = d;
        for i in j + 1..n {
            let mut s = m[i * n + j];
            for k in 0..j {
                s -= l[i * n + k] * l[j * n + k];
            }
            l[i * n + j] = s / d;
        }
    }
    Ok(())
}
