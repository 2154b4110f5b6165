//! `eldyn excitation <robot> [--trajectory textbook|seed002 | --qd …] [--t-end T] [--dt h]
//! [--json]`: how well a reference excites the regressor, the premise of parameter
//! convergence (persistent excitation, Proposition 2 of Moreno-Valenzuela et al.) and of
//! identification.
//!
//! It integrates W = ∫₀ᵀ Y_dᵀY_d dt with Y_d = Y(q_d, q̇_d, q̈_d) (friction columns
//! included) by the composite Simpson rule with step h, and prints the eigenvalues of W, its
//! rank and the parameter combinations the reference cannot identify: a basis of the null
//! space of W in reduced row-echelon form, so that each combination has a leading parameter
//! of coefficient 1 that appears in no other (e.g. `θ1 - θ3`: θ1 and θ3 enter Y_dθ only
//! through θ1 + θ3, so adding s to θ1 and subtracting s from θ3 changes no torque along
//! this reference).
//!
//! Rank: the number of eigenvalues above [`RELATIVE_TOLERANCE`] × the largest (0 when W = 0).

use crate::args::Args;
use crate::simulate::{positive, textbook};
use crate::CliError;
use eldyn_runtime::nalgebra::{DMatrix, SMatrix, SVector};
use eldyn_runtime::trajectory::{Constant, SmoothSine};
use eldyn_runtime::{LinearModel, Reference, Trajectory};
use serde_json::json;

/// Options of `eldyn excitation`.
pub const OPTIONS: &[&str] = &["trajectory", "qd", "t-end", "dt"];

/// An eigenvalue of W counts towards the rank when it exceeds this fraction of the largest.
/// Eigenvalues are squared singular values of the stacked regressor, so this is 1e-5
/// relative in singular value; an exactly missing direction gives about 1e-16.
pub const RELATIVE_TOLERANCE: f64 = 1e-10;

/// Coefficients of a null-space vector below this (after scaling the leading one to 1) are
/// printed as zero.
const COEFFICIENT_ZERO: f64 = 1e-8;

/// The result for one robot and reference.
pub(crate) struct Excitation {
    pub robot: String,
    pub parameters: Vec<String>,
    pub formulas: Vec<String>,
    pub trajectory: String,
    pub t_end: f64,
    /// Eigenvalues of W, descending.
    pub eigenvalues: Vec<f64>,
    pub rank: usize,
    /// Null-space basis in reduced row-echelon form, each with its display form.
    pub unidentifiable: Vec<(String, Vec<f64>)>,
}

/// `θ<i>` for the generated name `theta<i>`, else the name.
fn display_name(name: &str) -> String {
    match name.strip_prefix("theta") {
        Some(rest) if !rest.is_empty() && rest.chars().all(|c| c.is_ascii_digit()) => {
            format!("θ{rest}")
        }
        _ => name.to_string(),
    }
}

/// `θ1 - θ3`, `θ2 + 0.5 θ4`, …
fn combination(names: &[String], v: &[f64]) -> String {
    let mut s = String::new();
    for (name, &c) in names.iter().zip(v) {
        if c == 0.0 {
            continue;
        }
        let mag = c.abs();
        let coef = if (mag - 1.0).abs() < 1e-9 {
            String::new()
        } else {
            format!("{} ", crate::simulate::short(mag))
        };
        if s.is_empty() {
            if c < 0.0 {
                s.push('-');
            }
        } else {
            s.push_str(if c < 0.0 { " - " } else { " + " });
        }
        s.push_str(&coef);
        s.push_str(name);
    }
    s
}

/// Reduced row-echelon form of the rows of `b` (k × p, independent rows), in place.
fn rref(b: &mut DMatrix<f64>) {
    let (k, p) = b.shape();
    let mut row = 0;
    for col in 0..p {
        if row == k {
            break;
        }
        let (pivot, best) = (row..k)
            .map(|r| (r, b[(r, col)].abs()))
            .fold((row, -1.0), |acc, x| if x.1 > acc.1 { x } else { acc });
        if best < 1e-9 {
            continue;
        }
        b.swap_rows(row, pivot);
        let d = b[(row, col)];
        for j in 0..p {
            b[(row, j)] /= d;
        }
        for r in 0..k {
            if r != row {
                let f = b[(r, col)];
                if f != 0.0 {
                    for j in 0..p {
                        let x = b[(row, j)];
                        b[(r, j)] -= f * x;
                    }
                }
            }
        }
        row += 1;
    }
}

/// W = ∫₀ᵀ Y_dᵀY_d dt by composite Simpson with `steps` (even) intervals.
fn gramian<M: LinearModel<N, P>, T: Trajectory<N>, const N: usize, const P: usize>(
    model: &M,
    trajectory: &T,
    t_end: f64,
    steps: usize,
) -> SMatrix<f64, P, P> {
    let h = t_end / steps as f64;
    let mut w = SMatrix::<f64, P, P>::zeros();
    for k in 0..=steps {
        let t = k as f64 * h;
        let r: Reference<N> = trajectory.reference(t);
        let y = model.regressor(&r.q, &r.qd, &r.qdd);
        let weight = if k == 0 || k == steps {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        };
        w += y.transpose() * y * (weight * h / 3.0);
    }
    w
}

/// The excitation of `model` along `trajectory` over [0, `t_end`] with step about `dt`.
pub(crate) fn excitation_of<
    M: LinearModel<N, P>,
    T: Trajectory<N>,
    const N: usize,
    const P: usize,
>(
    model: &M,
    trajectory: &T,
    label: &str,
    t_end: f64,
    dt: f64,
) -> Excitation {
    let mut steps = ((t_end / dt).round() as usize).max(2);
    steps += steps % 2;
    let w = gramian(model, trajectory, t_end, steps);
    let dw = DMatrix::from_fn(P, P, |i, j| 0.5 * (w[(i, j)] + w[(j, i)]));
    let eig = dw.symmetric_eigen();
    let mut order: Vec<usize> = (0..P).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let eigenvalues: Vec<f64> = order.iter().map(|&i| eig.eigenvalues[i]).collect();
    let top = eigenvalues.first().copied().unwrap_or(0.0).max(0.0);
    let rank = if top > 0.0 {
        eigenvalues
            .iter()
            .filter(|&&l| l > RELATIVE_TOLERANCE * top)
            .count()
    } else {
        0
    };
    let null: Vec<usize> = order[rank..].to_vec();
    let mut basis = DMatrix::from_fn(null.len(), P, |r, j| eig.eigenvectors[(j, null[r])]);
    rref(&mut basis);
    let names: Vec<String> = M::PARAMETERS.iter().map(|p| display_name(p.name)).collect();
    let unidentifiable = (0..null.len())
        .map(|r| {
            let v: Vec<f64> = (0..P)
                .map(|j| {
                    let x = basis[(r, j)];
                    if x.abs() < COEFFICIENT_ZERO {
                        0.0
                    } else {
                        x
                    }
                })
                .collect();
            (combination(&names, &v), v)
        })
        .collect();
    Excitation {
        robot: M::NAME.to_string(),
        parameters: names,
        formulas: M::PARAMETERS
            .iter()
            .map(|p| p.formula.to_string())
            .collect(),
        trajectory: label.to_string(),
        t_end,
        eigenvalues,
        rank,
        unidentifiable,
    }
}

/// The reference of a run: `--qd` (a constant set point), `--trajectory textbook|seed002`,
/// else as `eldyn simulate` chooses it (seed002 on `citedi`, the §5.4 trajectory on the
/// Pelican, the middle of the limits otherwise).
fn run<M: LinearModel<N, P> + Copy, const N: usize, const P: usize>(
    model: M,
    args: &Args,
    module: &str,
) -> Result<Excitation, CliError> {
    let t_end = positive(args, "t-end", 10.0)?;
    let dt = positive(args, "dt", 1e-3)?;
    if dt > t_end || t_end / dt > 1e8 {
        return Err(CliError(format!(
            "--t-end / --dt must give between 1 and 1e8 steps (got {t_end} / {dt})"
        )));
    }
    let which = args.option("trajectory");
    if which.is_some() && args.option("qd").is_some() {
        return Err(CliError(
            "give either --qd or --trajectory, not both".into(),
        ));
    }
    if let Some(v) = args.vector("qd", N)? {
        let c = Constant(SVector::<f64, N>::from_vec(v));
        return Ok(excitation_of(&model, &c, "constant --qd", t_end, dt));
    }
    let seed002 = match which {
        Some("seed002") => true,
        Some("textbook") => false,
        Some(other) => {
            return Err(CliError(format!(
                "unknown --trajectory `{other}` (known: textbook, seed002)"
            )))
        }
        None if module == "citedi" => true,
        None if module == "pelican" => false,
        None => {
            let c = Constant(SVector::<f64, N>::from_fn(|i, _| {
                M::COORDINATES[i]
                    .limits
                    .map_or(0.0, |(lo, hi)| 0.5 * (lo + hi))
            }));
            return Ok(excitation_of(
                &model,
                &c,
                "constant (middle of the limits)",
                t_end,
                dt,
            ));
        }
    };
    let s: SmoothSine<N> = textbook::<N>(module, seed002)?;
    let label = if seed002 {
        "seed002 (57)"
    } else {
        "textbook §5.4"
    };
    Ok(excitation_of(&model, &s, label, t_end, dt))
}

/// `eldyn excitation <robot> …`.
pub fn excitation(args: &Args) -> Result<(), CliError> {
    let target = args.one_positional("robot name")?;
    let module = eldyn_robots::module_of(target).ok_or_else(|| {
        CliError(format!(
            "unknown robot `{target}` (bundled: {})",
            eldyn_robots::MODULE_NAMES.join(", ")
        ))
    })?;
    let e = eldyn_robots::with_linear_model!(module, run(args, module)).ok_or_else(|| {
        CliError(format!(
            "`{module}` has no regressor (give `unknown = […]` in its description)"
        ))
    })??;
    if args.flag("json") {
        let un: Vec<_> = e
            .unidentifiable
            .iter()
            .map(|(c, v)| json!({"combination": c, "vector": v}))
            .collect();
        let out = json!({
            "robot": e.robot,
            "trajectory": e.trajectory,
            "t_end": e.t_end,
            "parameters": e.parameters,
            "formulas": e.formulas,
            "eigenvalues": e.eigenvalues,
            "rank": e.rank,
            "relative_tolerance": RELATIVE_TOLERANCE,
            "unidentifiable": un,
        });
        outln!("{}", serde_json::to_string(&out)?);
    } else {
        outln!(
            "{}: ∫₀^{} Y_dᵀY_d dt along {} ({} parameters)",
            e.robot,
            crate::simulate::short(e.t_end),
            e.trajectory,
            e.parameters.len()
        );
        for (n, f) in e.parameters.iter().zip(&e.formulas) {
            outln!("  {n} = {f}");
        }
        let ev: Vec<String> = e.eigenvalues.iter().map(|x| format!("{x:.6e}")).collect();
        outln!("eigenvalues: {}", ev.join(", "));
        outln!(
            "rank {} of {} (eigenvalues above {:e} × the largest)",
            e.rank,
            e.parameters.len(),
            RELATIVE_TOLERANCE
        );
        if e.unidentifiable.is_empty() {
            outln!("every parameter is identifiable along this reference");
        } else {
            outln!("not identifiable along this reference:");
            for (c, _) in &e.unidentifiable {
                outln!("  {c}");
            }
        }
    }
    Ok(())
}
