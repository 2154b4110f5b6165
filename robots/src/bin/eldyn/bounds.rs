//! `eldyn bounds`: certified bound constants of a bundled robot or a description file;
//! `--write` stores them beside the description as `<stem>.bounds.toml`, which the build
//! emits as `Model::BOUNDS`.

use crate::args::Args;
use crate::CliError;
use eldyn_codegen::bounds::{
    compute_bounds_with_progress, BoundsOptions, Domain, Method, ParameterRange, Value,
};
use eldyn_codegen::bounds_file::{self, Provenance};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Models with more coordinates than this use [`LARGE_MODEL_BOXES`] by default.
const LARGE_DOF: usize = 3;
/// Default boxes per constant for models with more than [`LARGE_DOF`] coordinates.
const LARGE_MODEL_BOXES: usize = 1500;
/// Models with more coordinates than this use [`LARGER_MODEL_BOXES`] by default.
const LARGER_DOF: usize = 7;
/// Default boxes per constant for models with more than [`LARGER_DOF`] coordinates: a box
/// of k_C2 holds n⁴ slices, and an 8-joint arm with gripper took 247 s for 1500 boxes, 47 s
/// for 300.
const LARGER_MODEL_BOXES: usize = 300;

/// The default boxes per constant of a model with `dof` coordinates, `small` up to
/// [`LARGE_DOF`].
fn default_boxes(dof: usize, small: usize) -> usize {
    if dof > LARGER_DOF {
        LARGER_MODEL_BOXES
    } else if dof > LARGE_DOF {
        LARGE_MODEL_BOXES
    } else {
        small
    }
}

/// Options taking a value.
pub const OPTIONS: &[&str] = &[
    "method",
    "domain",
    "qd-max",
    "qdd-max",
    "max-boxes",
    "param",
];

fn number(args: &Args, name: &str) -> Result<Option<f64>, CliError> {
    match args.option(name) {
        None => Ok(None),
        Some(s) => match s.trim().parse::<f64>() {
            Ok(x) if x.is_finite() && x >= 0.0 => Ok(Some(x)),
            _ => Err(CliError(format!(
                "--{name}: expected a finite non-negative number, got `{s}`"
            ))),
        },
    }
}

/// `--param name=lo:hi,…`: the parameter box Ω the constants must hold over.
pub(crate) fn parameter_ranges(
    model: &eldyn_codegen::model::Model,
    spec: &str,
) -> Result<Vec<ParameterRange>, CliError> {
    let mut ranges: Vec<ParameterRange> = Vec::new();
    for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let bad = || {
            CliError(format!(
                "--param: expected name=lo:hi (e.g. m2=0:2.898), got `{item}`"
            ))
        };
        let (name, range) = item.split_once('=').ok_or_else(bad)?;
        let (lo, hi) = range.split_once(':').ok_or_else(bad)?;
        let lo: f64 = lo.trim().parse().map_err(|_| bad())?;
        let hi: f64 = hi.trim().parse().map_err(|_| bad())?;
        let name = name.trim();
        if ranges.iter().any(|r| r.name == name) {
            return Err(CliError(format!("--param: `{name}` is given twice")));
        }
        ranges.push(
            ParameterRange::new(model, name, lo, hi)
                .map_err(|e| CliError(format!("--param: {e}")))?,
        );
    }
    if ranges.is_empty() {
        return Err(CliError(
            "--param: expected at least one name=lo:hi".to_string(),
        ));
    }
    Ok(ranges)
}

/// The description file of a bundled robot name, or the path given.
pub(crate) fn description(target: &str) -> Result<(PathBuf, String), CliError> {
    if let Some(module) = eldyn_robots::module_of(target) {
        let i = eldyn_robots::MODULE_NAMES
            .iter()
            .position(|m| *m == module)
            .unwrap_or(0);
        let source = eldyn_robots::SOURCES[i];
        let file = source.trim_start_matches("robots/descriptions/");
        return Ok((
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("descriptions")
                .join(file),
            source.to_string(),
        ));
    }
    if Path::new(target).is_file() {
        return Ok((PathBuf::from(target), target.to_string()));
    }
    Err(CliError(format!(
        "unknown robot `{target}` (bundled: {}); give a path to bound a description file",
        eldyn_robots::MODULE_NAMES.join(", ")
    )))
}

/// `eldyn bounds <robot | file> …`.
pub fn bounds(args: &Args) -> Result<(), CliError> {
    let target = args.one_positional("robot name or description file")?;
    let method = args.option("method").unwrap_or("both");
    if !["textbook", "tight", "both"].contains(&method) {
        return Err(CliError(format!(
            "--method: expected textbook, tight or both, got `{method}`"
        )));
    }
    let mut options = BoundsOptions {
        domain: match args.option("domain").unwrap_or("full") {
            "full" => Domain::Full,
            "limits" => Domain::Limits,
            other => {
                return Err(CliError(format!(
                    "--domain: expected full or limits, got `{other}`"
                )))
            }
        },
        qd_max: number(args, "qd-max")?,
        qdd_max: number(args, "qdd-max")?,
        // Only the constants that will be shown are computed.
        method: match method {
            "textbook" => Method::Textbook,
            "tight" => Method::Tight,
            _ => Method::Both,
        },
        ..BoundsOptions::default()
    };
    if let Some(b) = args.option("max-boxes") {
        options.max_boxes = b.trim().parse().ok().filter(|n| *n > 0).ok_or_else(|| {
            CliError(format!(
                "--max-boxes: expected a positive whole number, got `{b}`"
            ))
        })?;
    }
    let write = args.flag("write");
    if write && method != "both" {
        return Err(CliError(
            "--write stores both sets of constants (the generated BOUNDS holds both); drop --method".into(),
        ));
    }
    if write && (options.qd_max.is_some() || options.qdd_max.is_some()) {
        return Err(CliError(
            "--write stores the constants of Properties 4.1–4.3; the residual constants of --qd-max and --qdd-max depend on a trajectory and are not stored".into(),
        ));
    }
    let (path, display) = description(target)?;
    let bytes = std::fs::read(&path)
        .map_err(|e| CliError(format!("{display}: cannot read the file: {e}")))?;
    let text = String::from_utf8(bytes)
        .map_err(|e| CliError(format!("{display}: the file is not UTF-8 text: {e}")))?;
    let mut model = eldyn_codegen::load_str(&text, &path, &display)?;
    crate::eval::warn_massless(&model, &display);
    if model.explicit_coriolis.is_some() && write {
        return Err(CliError(format!(
            "{display}: --write stores the constants the build emits as BOUNDS, which assume the textbook's symmetric M; an explicit-form model (`form = \"explicit\"`) gets none, so its constants are not stored"
        )));
    }
    let explicit = model.explicit_coriolis.is_some();
    let symmetric = model.symmetric_mass;
    if let Some(spec) = args.option("param") {
        if write {
            return Err(CliError(
                "--write stores the constants at the description's parameter values, which the build emits as BOUNDS; drop --param".into(),
            ));
        }
        options.parameters = parameter_ranges(&model, spec)?;
    }
    let dynamics = model.dynamics();
    // Larger trees get a smaller default budget so that a 7-DOF arm finishes well inside a
    // minute and an 8-DOF tree in about one; the table says which searches stopped at it.
    if args.option("max-boxes").is_none() {
        options.max_boxes = default_boxes(model.dof(), options.max_boxes);
    }
    let start = Instant::now();
    let show = std::io::stderr().is_terminal();
    let mut progress = |phase: &str, fraction: f64| {
        if show && start.elapsed().as_secs_f64() > 0.5 {
            eprint!(
                "\r\x1b[2Kbounds: {:>3.0}% {phase} ({:.1} s)",
                100.0 * fraction,
                start.elapsed().as_secs_f64()
            );
            let _ = std::io::stderr().flush();
        }
    };
    let b = compute_bounds_with_progress(&model, &dynamics, &options, &mut progress);
    // The bound from the masses and rotational inertias, to say whether λmin is that one.
    let floor = if options.parameters.is_empty() {
        eldyn_codegen::bounds::floor::lambda_min_floor(&model)
    } else {
        None
    };
    if show && start.elapsed().as_secs_f64() > 0.5 {
        eprintln!();
    }
    // A sampled λmin at or below zero is a configuration (and parameter values) where M is
    // not positive definite: Property 4.1 fails, and every constant or gain condition that
    // divides by λmin is void. The loader checks M at sampled configurations too, but a
    // narrow region can slip between its samples and not between the search's.
    if let Some(l) = eldyn_codegen::bounds::indefinite_lambda_min(&model, &b) {
        let (over, check) = if options.parameters.is_empty() {
            ("", "the description's [mass] entries and limits")
        } else {
            (" and the parameter ranges", "the ranges of --param")
        };
        eprintln!(
            "warning: {display}: M(q) is not positive definite over the domain{over}: its \
             smallest eigenvalue is {l:e} at a sampled configuration. Property 4.1 \
             (λmin{{M}} > 0) fails, so the constants and gain conditions that use λmin do not \
             apply; check {check}."
        );
        if write {
            return Err(CliError(format!(
                "{display}: --write would store a λmin of {l:e}; the build's BOUNDS must \
                 satisfy Property 4.1, so nothing is written"
            )));
        }
    }
    if write {
        let provenance = Provenance {
            description: path
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default(),
            hash: bounds_file::description_hash(text.as_bytes()),
            domain_mode: options.domain,
            method: options.method,
            max_boxes: options.max_boxes,
            gravity: None,
        };
        let target = bounds_file::path_for(&path);
        std::fs::write(&target, bounds_file::render(&b, &provenance))
            .map_err(|e| CliError(format!("cannot write {}: {e}", target.display())))?;
        eprintln!("wrote {}", target.display());
    }
    if args.flag("json") {
        let mut v: serde_json::Value = serde_json::from_str(&b.to_json())?;
        if let Some(obj) = v.as_object_mut() {
            match method {
                "textbook" => {
                    obj.remove("tight");
                }
                "tight" => {
                    obj.remove("textbook");
                }
                _ => {}
            }
        }
        outln!("{}", serde_json::to_string(&v)?);
        return Ok(());
    }
    let row = |name: &str, v: &Value| match v {
        Value::Certified { certified, sampled } => {
            // A constant that is exactly zero is certified as a tiny positive number
            // (outward rounding): no gap worth a percentage.
            let gap = if (certified - sampled).abs() > 1e-100 {
                100.0 * (certified - sampled).abs() / certified.abs()
            } else {
                0.0
            };
            outln!("  {name:<12} {certified:>14.6e} {sampled:>14.6e} {gap:>7.2}%");
        }
        Value::Unbounded(reason) => outln!("  {name:<12} unbounded: {reason}"),
    };
    let domain: Vec<String> = b
        .domain
        .iter()
        .map(|d| {
            d.map_or("(−∞, ∞)".to_string(), |(lo, hi)| {
                format!("[{lo:.4}, {hi:.4}]")
            })
        })
        .collect();
    outln!("{}: domain {}", b.robot, domain.join(" × "));
    if explicit {
        outln!(
            "  explicit form: c_ijk = ∂C_kj/∂q̇_i of the given C{}",
            if symmetric {
                ""
            } else {
                "; M is not symmetric: λmin, λmax are those of M* = (M + Mᵀ)/2, kM_prime is sup‖M‖₂"
            }
        );
    }
    if !b.parameters.is_empty() {
        let omega: Vec<String> = b
            .parameters
            .iter()
            .map(|(name, lo, hi)| format!("{name} ∈ [{lo}, {hi}]"))
            .collect();
        outln!("  for every parameter value in Ω: {}", omega.join(", "));
    }
    outln!(
        "  {:<12} {:>14} {:>14} {:>8}",
        "constant",
        "certified",
        "sampled",
        "gap"
    );
    if method != "tight" {
        outln!("textbook (Table 4.1):");
        let t = &b.textbook;
        for (n, v) in [
            ("beta", &t.beta),
            ("kM", &t.k_m),
            ("kC1", &t.k_c1),
            ("kC2", &t.k_c2),
            ("kg", &t.k_g),
        ] {
            row(n, v);
        }
    }
    if method != "textbook" {
        outln!("tight:");
        let t = &b.tight;
        for (n, v) in [
            ("lambda_min", &t.lambda_min),
            ("lambda_max", &t.lambda_max),
            ("kM", &t.k_m),
            ("kM_prime", &t.k_m_prime),
            ("kC1", &t.k_c1),
            ("kC2", &t.k_c2),
            ("kg", &t.k_g),
            ("k_prime", &t.k_prime),
        ] {
            row(n, v);
        }
    }
    if let Some(r) = &b.residual {
        outln!("residual dynamics (Property 4.4):");
        for (n, v) in [
            ("s1", &r.s1),
            ("s2", &r.s2),
            ("kh1", &r.kh1),
            ("kh2", &r.kh2),
        ] {
            row(n, v);
        }
    }
    let shown = |name: &str| match method {
        "textbook" => name.starts_with("textbook."),
        "tight" => name.starts_with("tight."),
        _ => true,
    };
    let open: Vec<&str> = b
        .stats
        .iter()
        .filter(|s| !s.converged && shown(&s.name))
        .map(|s| s.name.as_str())
        .collect();
    if !open.is_empty() {
        outln!(
            "stopped at the work limit of {} boxes before the tolerance: {}.\n\
             Their values are certified; the gap column shows how far each may still be from \
             the true constant. To narrow it, raise --max-boxes, or bound over the working \
             range (--domain limits, with that range as the joint limits).",
            options.max_boxes,
            open.join(", ")
        );
    }
    // Say where λmin comes from when it is not the search's own bound.
    if let (true, Value::Certified { certified, .. }) = (method != "textbook", &b.tight.lambda_min)
    {
        if *certified > 0.0 && floor == Some(*certified) {
            outln!(
                "lambda_min is the bound from the bodies' masses and rotational inertias, which \
                 holds at every q (1/λmax(B W⁻¹ Bᵀ), see README \"Bound constants\"); the \
                 search's own bound, where it has one, is lower."
            );
        } else if *certified == 0.0 && !model.massless_coordinates().is_empty() {
            outln!("lambda_min is exactly 0: some coordinate moves no mass (see the warning).");
        }
    }
    outln!(
        "({:.2} s; λmin is certified from below, every other value from above)",
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::default_boxes;

    #[test]
    fn the_default_budget_shrinks_with_the_coordinates() {
        let small = eldyn_codegen::bounds::BoundsOptions::default().max_boxes;
        let budgets: Vec<usize> = (1..=9).map(|n| default_boxes(n, small)).collect();
        assert_eq!(
            budgets,
            [small, small, small, 1500, 1500, 1500, 1500, 300, 300]
        );
        assert!(small > 1500, "the small models get the most work: {small}");
    }
}
