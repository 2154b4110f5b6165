//! The `list`, `generate` and `eval` commands.

use crate::args::Args;
use crate::{numbers, CliError};
use eldyn_codegen::expr::Evaluator;
use eldyn_runtime::DynModel;
use serde_json::json;
use std::path::Path;

/// `eldyn list`.
pub fn list(args: &Args) -> Result<(), CliError> {
    if !args.positional.is_empty() {
        return Err(CliError("`list` takes no arguments".into()));
    }
    let mut rows = Vec::new();
    for (i, h) in eldyn_robots::MODELS.iter().enumerate() {
        let names: Vec<&str> = (0..h.dof())
            .filter_map(|k| h.coordinate(k))
            .map(|c| c.name)
            .collect();
        rows.push((
            eldyn_robots::MODULE_NAMES[i],
            h.name(),
            h.dof(),
            names,
            eldyn_robots::SOURCES[i],
        ));
    }
    if args.flag("json") {
        let v: Vec<_> = rows
            .iter()
            .map(|(m, n, d, c, s)| json!({"module": m, "robot": n, "dof": d, "names": c, "source": s}))
            .collect();
        outln!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        for (m, _, d, c, s) in rows {
            outln!("{m:<16} {d} DOF  [{}]  ({s})", c.join(", "));
        }
    }
    Ok(())
}

/// `eldyn generate <file>`.
pub fn generate(args: &Args) -> Result<(), CliError> {
    let file = args.one_positional("description file")?;
    let mut model = eldyn_codegen::load_with(Path::new(file), file, &load_options(args)?)?;
    let (text, costs) = eldyn_codegen::emit_module_costed(&mut model)?;
    out!("{text}");
    warn_massless(&model, file);
    // The cost of each function on standard error, so the module text stays pipeable.
    eprintln!("operations: {}", cost_list(&costs.operations));
    eprintln!("arithmetic: {}", cost_list(&costs.arithmetic));
    Ok(())
}

/// The warning of a description with coordinates that move no mass, on standard error.
pub fn warn_massless(model: &eldyn_codegen::Model, display: &str) {
    if let Some(w) = model.massless_warning(display) {
        eprintln!("warning: {w}");
    }
}

/// `function count, …` of a cost table, as `generate` and `bench` print it.
pub fn cost_list(costs: &[(&str, usize)]) -> String {
    let counts: Vec<String> = costs.iter().map(|(f, k)| format!("{f} {k}")).collect();
    counts.join(", ")
}

/// `--gravity x,y,z` for URDF and DH trees.
fn load_options(args: &Args) -> Result<eldyn_codegen::LoadOptions, CliError> {
    let gravity = args.vector("gravity", 3)?.map(|g| [g[0], g[1], g[2]]);
    Ok(eldyn_codegen::LoadOptions { gravity })
}

/// Values of one evaluation, row-major matrices.
struct Evaluated {
    robot: String,
    names: Vec<String>,
    m: Vec<f64>,
    c: Vec<f64>,
    g: Vec<f64>,
    tau: Vec<f64>,
}

fn looks_like_file(target: &str) -> bool {
    target.contains('/')
        || target.contains('\\')
        || target.ends_with(".toml")
        || target.ends_with(".urdf")
        || Path::new(target).is_file()
}

/// `eldyn eval <robot | file> --q … --qd … [--qdd …] [--json]`.
pub fn eval(args: &Args) -> Result<(), CliError> {
    let target = args.one_positional("robot name or description file")?;
    let r = if args.option("gravity").is_some() {
        if !looks_like_file(target) {
            return Err(CliError("--gravity applies to description files; bundled robots are generated with their own gravity".into()));
        }
        eval_interpreted(target, args)?
    } else if let Some(h) = eldyn_robots::find(target) {
        eval_generated(h, args)?
    } else if looks_like_file(target) {
        eval_interpreted(target, args)?
    } else {
        let known: Vec<&str> = eldyn_robots::MODULE_NAMES.to_vec();
        return Err(CliError(format!(
            "unknown robot `{target}` (bundled: {}); give a path to evaluate a description file",
            known.join(", ")
        )));
    };
    let n = r.names.len();
    // An overflow (a mass of 1e300 at 1e200 m) gives ∞ or NaN from finite input; the
    // generator refuses such a description, and eval does not print the numbers either.
    for (what, v) in [("M", &r.m), ("C", &r.c), ("g", &r.g), ("tau", &r.tau)] {
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            let at = if v.len() == n * n && n > 1 {
                format!("({}, {})", k / n, k % n)
            } else {
                k.to_string()
            };
            return Err(CliError(format!(
                "{target}: {what}[{at}] is not finite ({}) at the given state: the description's numbers overflow double precision",
                v[k]
            )));
        }
    }
    let rows = |v: &[f64]| -> Vec<Vec<f64>> { v.chunks(n.max(1)).map(|c| c.to_vec()).collect() };
    if args.flag("json") {
        let out = json!({"robot": r.robot, "names": r.names, "M": rows(&r.m), "C": rows(&r.c), "g": r.g, "tau": r.tau});
        outln!("{}", serde_json::to_string(&out)?);
    } else {
        outln!("robot: {}  coordinates: [{}]", r.robot, r.names.join(", "));
        let mat = |label: &str, v: &[f64]| {
            outln!("{label} =");
            let cells = numbers(v);
            for row in cells.chunks(n.max(1)) {
                let row: Vec<String> = row.iter().map(|c| format!("{c:>14}")).collect();
                outln!("  [{}]", row.join(" "));
            }
        };
        mat("M", &r.m);
        mat("C", &r.c);
        let vec = |label: &str, v: &[f64]| {
            let cells = numbers(v);
            outln!("{label} = [{}]", cells.join(", "));
        };
        vec("g", &r.g);
        vec("tau", &r.tau);
    }
    Ok(())
}

/// q, q̇ and q̈ as given on the command line.
type StateArgs = (Vec<f64>, Vec<f64>, Vec<f64>);

/// A model without coordinates (every joint fixed) needs neither `--q` nor `--qd`.
fn state(args: &Args, n: usize) -> Result<StateArgs, CliError> {
    let given = |name: &str| -> Result<Vec<f64>, CliError> {
        match args.vector(name, n)? {
            Some(v) => Ok(v),
            None if n == 0 => Ok(Vec::new()),
            None => Err(CliError(format!(
                "missing --{name} ({n} comma-separated values)"
            ))),
        }
    };
    let q = given("q")?;
    let qd = given("qd")?;
    let qdd = args.vector("qdd", n)?.unwrap_or_else(|| vec![0.0; n]);
    Ok((q, qd, qdd))
}

fn eval_generated(h: &'static dyn DynModel, args: &Args) -> Result<Evaluated, CliError> {
    let n = h.dof();
    let (q, qd, qdd) = state(args, n)?;
    let mut m = vec![0.0; n * n];
    let mut c = vec![0.0; n * n];
    let mut g = vec![0.0; n];
    let mut tau = vec![0.0; n];
    h.mass_matrix(&q, &mut m)?;
    h.coriolis(&q, &qd, &mut c)?;
    h.gravity(&q, &mut g)?;
    h.inverse_dynamics(&q, &qd, &qdd, &mut tau)?;
    let names = (0..n)
        .filter_map(|k| h.coordinate(k))
        .map(|c| c.name.to_string())
        .collect();
    Ok(Evaluated {
        robot: h.name().to_string(),
        names,
        m,
        c,
        g,
        tau,
    })
}

fn eval_interpreted(file: &str, args: &Args) -> Result<Evaluated, CliError> {
    let mut model = eldyn_codegen::load_with(Path::new(file), file, &load_options(args)?)?;
    warn_massless(&model, file);
    let d = model.dynamics();
    let n = model.dof();
    let (q, qd, qdd) = state(args, n)?;
    let mut vars = model.assignment(&q, &qd);
    for i in 0..n {
        vars[d.v[i].index()] = qd[i];
        vars[d.a[i].index()] = qdd[i];
    }
    let graph = &model.graph;
    let run = |outs: &[eldyn_codegen::expr::NodeId]| Evaluator::new(graph, outs).eval(graph, &vars);
    let mut tau = run(&d.tau);
    for (i, c) in model.coordinates.iter().enumerate() {
        let s = if qd[i] > 0.0 {
            1.0
        } else if qd[i] < 0.0 {
            -1.0
        } else {
            0.0
        };
        tau[i] += c.viscous * qd[i] + c.coulomb * s;
    }
    Ok(Evaluated {
        robot: model.name.clone(),
        names: model.coordinates.iter().map(|c| c.name.clone()).collect(),
        m: run(&model.mass),
        c: run(&d.coriolis),
        g: run(&d.gravity),
        tau,
    })
}
