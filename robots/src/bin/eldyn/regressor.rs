//! The `regressor` command: the base parameters of a model and Y(q, q̇, q̈) at one state.

use crate::args::Args;
use crate::{numbers, CliError};
use eldyn_codegen::expr::Evaluator;
use serde_json::json;
use std::path::{Path, PathBuf};

/// Options of `eldyn regressor`.
pub const OPTIONS: &[&str] = &["unknown", "q", "qd", "qdd", "gravity"];

/// What one evaluation gives.
struct Report {
    robot: String,
    names: Vec<String>,
    parameters: Vec<(String, String, f64)>,
    unknown: Vec<String>,
    /// Row-major n × p.
    y: Vec<f64>,
    nominal: Vec<f64>,
}

/// `eldyn regressor <robot | file> [--unknown a,b,…] [--q …] [--qd …] [--qdd …] [--json]`.
pub fn regressor(args: &Args) -> Result<(), CliError> {
    let target = args.one_positional("robot name or description file")?;
    let bundled = eldyn_robots::module_of(target);
    let r = match bundled {
        Some(module) if args.option("unknown").is_none() && args.option("gravity").is_none() => {
            generated(module, args)?
        }
        Some(module) => {
            let i = eldyn_robots::MODULE_NAMES
                .iter()
                .position(|m| *m == module)
                .ok_or_else(|| CliError(format!("unknown robot `{target}`")))?;
            let source = eldyn_robots::SOURCES[i];
            let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("..")
                .join(source);
            interpreted(&path, source, args)?
        }
        None if Path::new(target).is_file() => interpreted(Path::new(target), target, args)?,
        None => {
            return Err(CliError(format!(
                "unknown robot `{target}` (bundled: {}); give a path to use a description file",
                eldyn_robots::MODULE_NAMES.join(", ")
            )))
        }
    };
    print_report(&r, args)
}

/// q, q̇ and q̈ as given on the command line.
type StateArgs = (Vec<f64>, Vec<f64>, Vec<f64>);

fn state(args: &Args, n: usize) -> Result<StateArgs, CliError> {
    let get = |name: &str| -> Result<Vec<f64>, CliError> {
        Ok(args.vector(name, n)?.unwrap_or_else(|| vec![0.0; n]))
    };
    Ok((get("q")?, get("qd")?, get("qdd")?))
}

fn generated(module: &str, args: &Args) -> Result<Report, CliError> {
    let i = eldyn_robots::MODULE_NAMES
        .iter()
        .position(|m| *m == module)
        .ok_or_else(|| CliError(format!("unknown robot `{module}`")))?;
    let h = eldyn_robots::MODELS[i];
    let lin = eldyn_robots::LINEAR_MODELS[i].ok_or_else(|| {
        CliError(format!(
            "`{module}` has no unknown parameters; give --unknown to choose some"
        ))
    })?;
    let (n, p) = (lin.dof(), lin.parameter_count());
    let (q, qd, qdd) = state(args, n)?;
    let mut y = vec![0.0; n * p];
    let mut nominal = vec![0.0; n];
    lin.regressor(&q, &qd, &qdd, &mut y)?;
    lin.regressor_nominal(&q, &qd, &qdd, &mut nominal)?;
    Ok(Report {
        robot: h.name().to_string(),
        names: (0..n)
            .filter_map(|k| h.coordinate(k))
            .map(|c| c.name.to_string())
            .collect(),
        parameters: (0..p)
            .filter_map(|k| lin.parameter(k))
            .map(|x| (x.name.to_string(), x.formula.to_string(), x.value))
            .collect(),
        unknown: lin.unknown().iter().map(|s| s.to_string()).collect(),
        y,
        nominal,
    })
}

fn interpreted(path: &Path, display: &str, args: &Args) -> Result<Report, CliError> {
    let gravity = args.vector("gravity", 3)?.map(|g| [g[0], g[1], g[2]]);
    let mut model =
        eldyn_codegen::load_with(path, display, &eldyn_codegen::LoadOptions { gravity })?;
    if let Some(list) = args.option("unknown") {
        let names: Vec<String> = list
            .split(',')
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect();
        if names.is_empty() {
            return Err(CliError("--unknown: give at least one name".into()));
        }
        model.unknown = Some(names);
    }
    let d = model.dynamics();
    let lin = d.linear.map_err(|e| CliError(format!("{display}: {e}")))?;
    if lin.is_empty() {
        return Err(CliError(format!("{display}: no unknown parameter")));
    }
    let n = model.dof();
    let p = lin.len();
    let (q, qd, qdd) = state(args, n)?;
    let mut vars = model.assignment(&q, &qd);
    for k in 0..n {
        vars[lin.qdd[k].index()] = qdd[k];
        vars[lin.sgn[k].index()] = eldyn_runtime::math::signum0(qd[k]);
    }
    let mut outputs: Vec<_> = lin.columns(&lin.forms.y).into_iter().flatten().collect();
    outputs.extend(&lin.forms.y.nominal);
    let vals = Evaluator::new(&model.graph, &outputs).eval(&model.graph, &vars);
    Ok(Report {
        robot: model.name.clone(),
        names: model.coordinates.iter().map(|c| c.name.clone()).collect(),
        parameters: lin
            .base
            .iter()
            .map(|b| (b.name.clone(), b.formula.clone(), b.value))
            .collect(),
        unknown: lin.unknown.clone(),
        y: vals[..n * p].to_vec(),
        nominal: vals[n * p..].to_vec(),
    })
}

fn print_report(r: &Report, args: &Args) -> Result<(), CliError> {
    let n = r.names.len();
    let p = r.parameters.len();
    let tau: Vec<f64> = (0..n)
        .map(|k| {
            (0..p)
                .map(|j| r.y[k * p + j] * r.parameters[j].2)
                .sum::<f64>()
                + r.nominal[k]
        })
        .collect();
    let rows: Vec<Vec<f64>> = r.y.chunks(p.max(1)).map(<[f64]>::to_vec).collect();
    if args.flag("json") {
        let params: Vec<_> = r
            .parameters
            .iter()
            .map(|(name, formula, value)| json!({"name": name, "formula": formula, "value": value}))
            .collect();
        let out = json!({
            "robot": r.robot,
            "names": r.names,
            "parameters": params,
            "Y": rows,
            "tau": tau,
            "nominal": r.nominal,
            "unknown": r.unknown,
        });
        outln!("{}", serde_json::to_string(&out)?);
        return Ok(());
    }
    outln!(
        "robot: {}  coordinates: [{}]  unknown: [{}]",
        r.robot,
        r.names.join(", "),
        r.unknown.join(", ")
    );
    outln!("{} base parameters:", p);
    let width = r
        .parameters
        .iter()
        .map(|x| x.1.len())
        .max()
        .unwrap_or(7)
        .max(7);
    outln!("  {:<8} {:<width$} {:>16}", "name", "formula", "value");
    for (name, formula, value) in &r.parameters {
        outln!("  {name:<8} {formula:<width$} {value:>16.10e}");
    }
    outln!("Y =");
    for row in &rows {
        let cells: Vec<String> = row.iter().map(|x| format!("{x:>12.6}")).collect();
        outln!("  [{}]", cells.join(" "));
    }
    let fmt = |v: &[f64]| numbers(v).join(", ");
    outln!("nominal κ_Y = [{}]", fmt(&r.nominal));
    outln!("tau = Yθ + κ_Y = [{}]", fmt(&tau));
    Ok(())
}
