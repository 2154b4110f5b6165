//! `eldyn simulate`: a bundled robot in closed loop with one of the runtime's joint-space
//! controllers, integrated by [`simulate_closed_loop`] (fixed-step RK4), with a CSV log, an
//! SVG plot of the position errors and torques, and a one-line (or JSON) summary.
//!
//! Defaults, documented in the README and in `eldyn help`:
//! - gains: the textbook's Pelican gains when the model is named `pelican` (2 DOF), otherwise
//!   a critically damped 10 rad/s loop per joint: kp = 100·mᵢᵢ, kv = 20·mᵢᵢ, ki = 10·mᵢᵢ with
//!   mᵢᵢ the diagonal of M(q(0)) (kp = 100, kv = 20 for computed torque, whose gains act on
//!   accelerations), λ = 60 and the P"D" filter a = b = 50;
//! - reference: the §5.4 trajectory for the Pelican, otherwise the constant q_d at the middle
//!   of each coordinate's limits (0 without limits);
//! - q(0): 0 for each coordinate whose limits admit it, else the middle of its limits;
//!   q̇(0) = 0;
//! - unactuated coordinates (the boom crane's swing q3) receive zero torque, whatever the law
//!   commands.

mod arc;
mod plot;
mod record;
mod seed002;

use seed002::simulate_output_feedback;

use crate::args::{parse_vector, Args};
use crate::CliError;
use eldyn_runtime::control::{
    AdaptiveGravity, AdaptiveSlotineLi, ComputedTorque, ComputedTorquePlus, ControlError,
    Feedforward, FilteredPd, GravityCompensation, ModifiedPid, PVelocityFeedback, Pd,
    PdDesiredGravity, PdFeedforward, PdGravity, PdPlus, Pid, SlotineLi,
};
use eldyn_runtime::nalgebra::{SMatrix, SVector};
use eldyn_runtime::simulate::Sample;
use eldyn_runtime::trajectory::{Constant, SmoothSine};
use eldyn_runtime::{
    simulate_closed_loop, Controller, CoordinateKind, LinearModel, Model, Reference, Sampling,
    SimConfig, State, Trajectory,
};
use record::{Progress, Recorder};
use serde_json::json;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// Options of `eldyn simulate` that take a value.
pub const OPTIONS: &[&str] = &[
    "controller",
    "kp",
    "kv",
    "ki",
    "lambda",
    "a",
    "b",
    "qd",
    "trajectory",
    "q0",
    "t-end",
    "dt",
    "sample-period",
    "torque-limit",
    "every",
    "csv",
    "plot",
    "gamma",
    "theta0",
    "eps0",
    "window",
    "unknown",
    "eps",
    "sigma",
    "kf",
    "alpha",
    "noise-seed",
    "noise-hold",
];

/// Flags of `eldyn simulate`.
pub const FLAGS: &[&str] = &["json", "no-noise", "no-disturbance"];

/// The longest run accepted, in integration steps.
const MAX_STEPS: usize = 100_000_000;

/// Without `--every`, the CSV is thinned to at most about this many rows.
const MAX_ROWS: usize = 100_000;

/// Points per plotted signal: min/max pairs over this many buckets.
const PLOT_BUCKETS: usize = 400;

/// A control law of `eldyn_runtime::control`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Law {
    PVelocity,
    Pd,
    PdGravity,
    PdDesiredGravity,
    Pid,
    ModifiedPid,
    ComputedTorque,
    ComputedTorquePlus,
    SlotineLi,
    PdPlus,
    Feedforward,
    PdFeedforward,
    FilteredGravity,
    FilteredDesiredGravity,
    AdaptiveGravity,
    AdaptiveSlotineLi,
    AdaptiveOutputFeedback,
    Zdqk,
    /// The adaptive-robust controller of Roy & Baldi with their §5 set-up.
    Arc,
}

/// The gain options of any law.
const GAIN_OPTIONS: [&str; 14] = [
    "kp", "kv", "ki", "lambda", "a", "b", "gamma", "eps0", "theta0", "eps", "sigma", "kf", "alpha",
    "unknown",
];

/// CLI name, law and the gain options it reads, in the order of `eldyn help`.
pub(crate) const LAWS: &[(&str, Law, &[&str])] = &[
    ("p-velocity", Law::PVelocity, &["kp", "kv"]),
    ("pd", Law::Pd, &["kp", "kv"]),
    ("pd-gravity", Law::PdGravity, &["kp", "kv"]),
    ("pd-desired-gravity", Law::PdDesiredGravity, &["kp", "kv"]),
    ("pid", Law::Pid, &["kp", "kv", "ki"]),
    ("pid-modified", Law::ModifiedPid, &["kp", "kv", "ki"]),
    ("computed-torque", Law::ComputedTorque, &["kp", "kv"]),
    (
        "computed-torque-plus",
        Law::ComputedTorquePlus,
        &["kp", "kv", "lambda"],
    ),
    ("slotine-li", Law::SlotineLi, &["kp", "kv"]),
    ("pd-plus", Law::PdPlus, &["kp", "kv"]),
    ("feedforward", Law::Feedforward, &[]),
    ("pd-feedforward", Law::PdFeedforward, &["kp", "kv"]),
    (
        "pd-filtered-gravity",
        Law::FilteredGravity,
        &["kp", "kv", "a", "b"],
    ),
    (
        "pd-filtered-desired-gravity",
        Law::FilteredDesiredGravity,
        &["kp", "kv", "a", "b"],
    ),
    (
        "adaptive-gravity",
        Law::AdaptiveGravity,
        &["kp", "kv", "gamma", "eps0", "theta0", "unknown"],
    ),
    (
        "adaptive-slotine-li",
        Law::AdaptiveSlotineLi,
        &["kp", "kv", "gamma", "theta0", "unknown"],
    ),
    (
        "adaptive-output-feedback",
        Law::AdaptiveOutputFeedback,
        &["kp", "kv", "a", "b", "sigma", "eps", "gamma", "theta0"],
    ),
    ("zdqk", Law::Zdqk, &["kp", "kf", "alpha", "gamma", "theta0"]),
    ("arc", Law::Arc, &[]),
];

impl Law {
    /// P"D": position is measured, velocity is not.
    fn position_only(self) -> bool {
        matches!(
            self,
            Law::FilteredGravity
                | Law::FilteredDesiredGravity
                | Law::AdaptiveOutputFeedback
                | Law::Zdqk
        )
    }

    /// Whether K_p and K_v act on accelerations (premultiplied by M(q)) rather than
    /// producing torques directly.
    fn acceleration_gains(self) -> bool {
        matches!(self, Law::ComputedTorque | Law::ComputedTorquePlus)
    }
}

/// The default of gain option `gain` for `law`: on the Pelican the gains of the textbook's
/// examples (Ex. 6.3, 7.1, 8.4 and 9.2 for the PD family and PID, Ex. 10.2–10.3 for computed
/// torque, Ex. 12.5 for Ch. 11–12, Ex. 13.1 for P"D"), otherwise generic gains: a critically
/// damped 10 rad/s loop (kp = 100, kv = 20, ki = 10) per unit of inertia, which
/// [`generic_scale`] multiplies by the diagonal of M(q(0)) for the torque-producing laws.
fn default_gain(law: Law, gain: &str, pelican: bool) -> &'static [f64] {
    use Law::*;
    if pelican {
        match (gain, law) {
            ("kp", ComputedTorque | ComputedTorquePlus) => return &[1500.0, 14000.0],
            ("kv", ComputedTorque | ComputedTorquePlus) => return &[77.46, 236.64],
            ("kp", SlotineLi | PdPlus | PdFeedforward | AdaptiveSlotineLi) => {
                return &[200.0, 150.0]
            }
            ("kv", SlotineLi | PdPlus | PdFeedforward | AdaptiveSlotineLi) => return &[3.0],
            ("kp", _) => return &[30.0],
            ("kv", _) => return &[7.0, 3.0],
            ("ki", _) => return &[1.5],
            ("a" | "b", _) => return &[30.0, 70.0],
            _ => {}
        }
    }
    match gain {
        "kp" => &[100.0],
        "kv" => &[20.0],
        "ki" => &[10.0],
        "lambda" => &[60.0],
        _ => &[50.0],
    }
}

/// The robot-independent settings of one run.
struct Common {
    module: &'static str,
    law: Law,
    law_name: &'static str,
    dt: f64,
    steps: usize,
    zoh: Option<usize>,
    every: usize,
    csv: Option<PathBuf>,
    plot: Option<PathBuf>,
    textbook: bool,
    /// `--trajectory seed002`, the default on `citedi`.
    seed002: bool,
    window: Option<(f64, f64)>,
}

/// What the run printed in its summary.
struct Summary {
    final_error: Vec<f64>,
    max_error: Vec<f64>,
    max_torque: Vec<f64>,
    t_final: f64,
    /// Per-coordinate max, min and RMS of q̃ over `--window FROM,TO`.
    window: Option<WindowStats>,
    /// The final estimate θ̂ of an adaptive law.
    theta_hat: Option<Vec<f64>>,
    /// The adaptive states, ranges and condition verdicts of `arc`.
    arc: Option<arc::ArcReport>,
}

/// Statistics of q̃ over a time window (the form in which Moreno-Valenzuela et al. report their results).
#[derive(Clone, Debug)]
struct WindowStats {
    from: f64,
    to: f64,
    max: Vec<f64>,
    min: Vec<f64>,
    sum_squares: Vec<f64>,
    samples: usize,
}

impl WindowStats {
    fn new(from: f64, to: f64, n: usize) -> Self {
        WindowStats {
            from,
            to,
            max: vec![f64::NEG_INFINITY; n],
            min: vec![f64::INFINITY; n],
            sum_squares: vec![0.0; n],
            samples: 0,
        }
    }

    /// Adds the sample at `t` when it lies in [from, to].
    fn add(&mut self, t: f64, e: &[f64]) {
        let tol = 1e-9 * self.to.abs().max(1.0);
        if t < self.from - tol || t > self.to + tol {
            return;
        }
        for (i, &x) in e.iter().enumerate() {
            self.max[i] = self.max[i].max(x);
            self.min[i] = self.min[i].min(x);
            self.sum_squares[i] += x * x;
        }
        self.samples += 1;
    }

    fn rms(&self) -> Vec<f64> {
        let k = self.samples.max(1) as f64;
        self.sum_squares.iter().map(|s| (s / k).sqrt()).collect()
    }
}

/// `--window FROM,TO`: 0 ≤ FROM < TO ≤ the run's end.
fn parse_window(args: &Args, t_end: f64) -> Result<Option<(f64, f64)>, CliError> {
    let Some(text) = args.option("window") else {
        return Ok(None);
    };
    let v = parse_vector(text).map_err(|e| CliError(format!("--window: {e}")))?;
    match v.as_slice() {
        [from, to] if *from >= 0.0 && from < to && *to <= t_end * (1.0 + 1e-12) => {
            Ok(Some((*from, *to)))
        }
        _ => Err(CliError(format!(
            "--window: expected FROM,TO with 0 ≤ FROM < TO ≤ --t-end ({t_end}), got `{text}`"
        ))),
    }
}

/// One number option; `default` when absent.
pub(crate) fn scalar(args: &Args, name: &str, default: f64) -> Result<f64, CliError> {
    let Some(text) = args.option(name) else {
        return Ok(default);
    };
    match parse_vector(text).map_err(|e| CliError(format!("--{name}: {e}")))?[..] {
        [x] => Ok(x),
        ref v => Err(CliError(format!(
            "--{name}: expected one number, got {}",
            v.len()
        ))),
    }
}

/// A positive finite number option.
pub(crate) fn positive(args: &Args, name: &str, default: f64) -> Result<f64, CliError> {
    let x = scalar(args, name, default)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(CliError(format!("--{name}: must be positive, got {x}")))
    }
}

/// The law of `--controller`, with its CLI name; a gain option the law does not read is an
/// error.
pub(crate) fn parse_law(args: &Args) -> Result<(&'static str, Law), CliError> {
    let names = || LAWS.iter().map(|l| l.0).collect::<Vec<_>>().join(", ");
    let wanted = args
        .option("controller")
        .ok_or_else(|| CliError(format!("missing --controller (one of: {})", names())))?;
    let &(law_name, law, uses) = LAWS.iter().find(|l| l.0 == wanted).ok_or_else(|| {
        CliError(format!(
            "unknown controller `{wanted}` (known: {})",
            names()
        ))
    })?;
    for g in GAIN_OPTIONS {
        if args.option(g).is_some() && !uses.contains(&g) {
            let reads = if uses.is_empty() {
                "it has no gains".to_string()
            } else {
                let list: Vec<String> = uses.iter().map(|u| format!("--{u}")).collect();
                format!("it reads {}", list.join(", "))
            };
            return Err(CliError(format!(
                "--{g} is not a gain of `{law_name}` ({reads})"
            )));
        }
    }
    Ok((law_name, law))
}

impl Common {
    fn parse(args: &Args, module: &'static str) -> Result<Common, CliError> {
        let (law_name, law) = parse_law(args)?;
        let (textbook, seed002) = match args.option("trajectory") {
            None => (false, false),
            Some("textbook") => (true, false),
            Some("seed002") => (false, true),
            Some(other) => {
                return Err(CliError(format!(
                    "unknown --trajectory `{other}` (known: textbook, seed002)"
                )))
            }
        };
        if (textbook || seed002) && args.option("qd").is_some() {
            return Err(CliError(
                "give either --qd or --trajectory, not both".into(),
            ));
        }
        let t_end = positive(args, "t-end", 10.0)?;
        let dt = positive(args, "dt", 1e-3)?;
        if dt > t_end {
            return Err(CliError(format!(
                "--dt ({dt}) must not exceed --t-end ({t_end})"
            )));
        }
        let ratio = (t_end / dt).round();
        if !(ratio >= 1.0 && ratio <= MAX_STEPS as f64) {
            return Err(CliError(format!(
                "--t-end / --dt gives {ratio} steps; between 1 and {MAX_STEPS} are allowed"
            )));
        }
        let steps = ratio as usize;
        let zoh = match args.option("sample-period") {
            None => None,
            Some(_) => {
                let period = positive(args, "sample-period", 0.0)?;
                let k = period / dt;
                let kr = k.round();
                if kr < 1.0 || (k - kr).abs() > 1e-6 * k {
                    return Err(CliError(format!(
                        "--sample-period must be a whole multiple of --dt ({dt}), got {period}"
                    )));
                }
                Some(kr as usize)
            }
        };
        let every = match args.option("every") {
            None => steps.div_ceil(MAX_ROWS).max(1),
            Some(text) => match text.trim().parse::<usize>() {
                Ok(k) if k >= 1 => k,
                _ => {
                    return Err(CliError(format!(
                        "--every: expected a whole number ≥ 1, got `{text}`"
                    )))
                }
            },
        };
        Ok(Common {
            module,
            law,
            law_name,
            dt,
            steps,
            zoh,
            every,
            csv: args.option("csv").map(PathBuf::from),
            plot: args.option("plot").map(PathBuf::from),
            textbook,
            seed002,
            window: parse_window(args, steps as f64 * dt)?,
        })
    }
}

/// `eldyn simulate <robot> --controller <law> …`.
pub fn simulate(args: &Args) -> Result<(), CliError> {
    let target = args.one_positional("robot name")?;
    let module = eldyn_robots::module_of(target).ok_or_else(|| {
        CliError(format!(
            "unknown robot `{target}` (bundled: {})",
            eldyn_robots::MODULE_NAMES.join(", ")
        ))
    })?;
    let common = Common::parse(args, module)?;
    if common.law != Law::Arc {
        arc::refuse_options(args, common.law_name)?;
    }
    let summary = if common.law == Law::Arc {
        arc::simulate(args, &common)?
    } else if matches!(common.law, Law::AdaptiveGravity | Law::AdaptiveSlotineLi) {
        eldyn_robots::with_linear_model!(module, simulate_adaptive(args, &common)).ok_or_else(
            || {
                CliError(format!(
                    "`{}` needs unknown parameters, and `{module}` has none (give `unknown = […]` in its description)",
                    common.law_name
                ))
            },
        )??
    } else if matches!(common.law, Law::AdaptiveOutputFeedback | Law::Zdqk) {
        eldyn_robots::with_linear_model!(module, simulate_output_feedback(args, &common))
        .ok_or_else(|| {
            CliError(format!(
                "`{}` needs unknown parameters, and `{module}` has none (give `unknown = […]` in its description)",
                common.law_name
            ))
        })??
    } else {
        eldyn_robots::with_model!(module, simulate_model(args, &common))
            .ok_or_else(|| CliError(format!("no typed model for `{module}`")))??
    };
    if args.flag("json") {
        let mut out = json!({
            "final_error": summary.final_error,
            "max_error": summary.max_error,
            "max_torque": summary.max_torque,
        });
        if let Some(theta) = &summary.theta_hat {
            out["theta_hat"] = json!(theta);
        }
        if let Some(w) = &summary.window {
            out["window"] =
                json!({"from": w.from, "to": w.to, "max": w.max, "min": w.min, "rms": w.rms()});
        }
        if let Some(a) = &summary.arc {
            a.add_json(&mut out);
        }
        outln!("{}", serde_json::to_string(&out)?);
    } else {
        let list = |v: &[f64]| v.iter().map(|x| short(*x)).collect::<Vec<_>>().join(", ");
        let mut line = format!(
            "{module} {}: {} steps of {} s to t = {} s; final q̃ = [{}]; max |q̃| = [{}]; max |τ| = [{}]",
            common.law_name,
            common.steps,
            common.dt,
            short(summary.t_final),
            list(&summary.final_error),
            list(&summary.max_error),
            list(&summary.max_torque),
        );
        if let Some(theta) = &summary.theta_hat {
            line.push_str(&format!("; θ̂ = [{}]", list(theta)));
        }
        if let Some(w) = &summary.window {
            line.push_str(&format!(
                "; q̃ on [{}, {}] s: max [{}], min [{}], rms [{}]",
                short(w.from),
                short(w.to),
                list(&w.max),
                list(&w.min),
                list(&w.rms())
            ));
        }
        if let Some(a) = &summary.arc {
            line.push_str(&a.text());
        }
        outln!("{line}");
    }
    Ok(())
}

/// Γ from `--gamma` (one number times I, or one per parameter), by default the book's
/// weights of Ex. 15.2 and Ex. 16.3 on the Pelican's parameters and I elsewhere.
fn adaptation_gain<M: LinearModel<N, P>, const N: usize, const P: usize>(
    args: &Args,
    law: Law,
) -> Result<SMatrix<f64, P, P>, CliError> {
    let d: SVector<f64, P> = match args.option("gamma") {
        Some(text) => {
            let v = parse_vector(text).map_err(|e| CliError(format!("--gamma: {e}")))?;
            expand::<P>("gamma", &v)?
        }
        None if is_pelican::<M, N>() => SVector::from_fn(|i, _| {
            match (law, M::PARAMETERS[i].formula) {
                // Ex. 15.2: Γ = diag(500, 10) on (m2, m2 lc2); the third column of Φ_g is 0.
                (Law::AdaptiveGravity, "m2") => 500.0,
                (Law::AdaptiveGravity, "lc2*m2") => 10.0,
                // Ex. 16.3: Γ = diag(1.6, 0.004, 0.004).
                (Law::AdaptiveSlotineLi, "m2") => 1.6,
                (Law::AdaptiveSlotineLi, _) => 0.004,
                _ => 1.0,
            }
        }),
        None => SVector::repeat(1.0),
    };
    if !d.iter().all(|x| x.is_finite() && *x > 0.0) {
        return Err(CliError("--gamma: every weight must be positive".into()));
    }
    Ok(SMatrix::from_diagonal(&d))
}

/// `--unknown a,b,…`: the parameters the adaptive law estimates. The regressor is generated
/// code, so the set is the description's `unknown = […]`; another set is an error that says
/// how to generate it (the list is compared as a set, in any order).
fn unknown_set<M: LinearModel<N, P>, const N: usize, const P: usize>(
    args: &Args,
    c: &Common,
) -> Result<(), CliError> {
    let Some(list) = args.option("unknown") else {
        return Ok(());
    };
    let mut asked: Vec<&str> = list
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    asked.sort_unstable();
    asked.dedup();
    let mut built: Vec<&str> = M::UNKNOWN.to_vec();
    built.sort_unstable();
    if asked == built {
        return Ok(());
    }
    Err(CliError(format!(
        "--unknown {}: the regressor of `{}` was generated for unknown = [{}] (θ = [{}]); \
         for another set, write `unknown = [...]` in its description and rebuild \
         (`eldyn regressor {} --unknown {}` shows the θ that set gives)",
        asked.join(","),
        c.module,
        M::UNKNOWN.join(", "),
        M::PARAMETERS
            .iter()
            .map(|p| p.formula)
            .collect::<Vec<_>>()
            .join(", "),
        c.module,
        asked.join(","),
    )))
}

/// The adaptive laws of Part IV on a model with a linear parameterization.
fn simulate_adaptive<M: LinearModel<N, P> + Copy, const N: usize, const P: usize>(
    model: M,
    args: &Args,
    c: &Common,
) -> Result<Summary, CliError> {
    unknown_set::<M, N, P>(args, c)?;
    let (setup, all, _) = prepare(&model, args, c)?;
    let gamma = adaptation_gain::<M, N, P>(args, c.law)?;
    let theta0 = match args.option("theta0") {
        Some(text) => {
            let v = parse_vector(text).map_err(|e| CliError(format!("--theta0: {e}")))?;
            expand::<P>("theta0", &v)?
        }
        None => SVector::zeros(),
    };
    let name = c.law_name;
    let bad = |e: ControlError| {
        CliError(format!("controller `{name}`: {e} (K_p, K_v and Γ must be symmetric positive definite, ε₀ positive)"))
    };
    // θ̂ in the CSV (`theta_hat.<name>`) and as a third plot panel.
    let names: Vec<String> = M::PARAMETERS
        .iter()
        .map(|p| format!("theta_hat.{}", p.name))
        .collect();
    let theta_values = |x: &Sample<'_, N, SVector<f64, P>>, out: &mut Vec<f64>| {
        out.extend(x.controller_state.iter())
    };
    let (summary, theta) = if c.law == Law::AdaptiveGravity {
        let eps0 = positive(args, "eps0", if is_pelican::<M, N>() { 0.12 } else { 0.1 })?;
        let mut law =
            AdaptiveGravity::new(model, all.kp, all.kv, gamma, eps0, theta0).map_err(bad)?;
        let summary = run_logging(model, &mut law, &setup, &names, &theta_values)?;
        (summary, law.state())
    } else {
        let mut law = AdaptiveSlotineLi::new(model, all.kp, all.kv, gamma, theta0).map_err(bad)?;
        let summary = run_logging(model, &mut law, &setup, &names, &theta_values)?;
        (summary, law.state())
    };
    Ok(Summary {
        theta_hat: Some(theta.iter().copied().collect()),
        ..summary
    })
}

/// About seven significant digits, without exponent for moderate magnitudes.
pub(crate) fn short(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 {
        "0".into()
    } else if (1e-3..1e6).contains(&a) {
        let decimals = (6 - a.log10().floor() as i32).clamp(0, 9) as usize;
        let s = format!("{x:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{x:.6e}")
    }
}

/// The reference signal of a run.
#[derive(Clone, Copy)]
enum Desired<const N: usize> {
    Constant(Constant<N>),
    Textbook(SmoothSine<N>),
}

impl<const N: usize> Trajectory<N> for Desired<N> {
    fn reference(&self, t: f64) -> Reference<N> {
        match self {
            Desired::Constant(c) => c.reference(t),
            Desired::Textbook(s) => s.reference(t),
        }
    }
}

/// A vector option of exactly `N` finite values.
fn exact<const N: usize>(args: &Args, name: &str) -> Result<Option<SVector<f64, N>>, CliError> {
    Ok(args.vector(name, N)?.map(SVector::<f64, N>::from_iterator))
}

/// A per-coordinate option given as one value (for every coordinate) or `N` values;
/// `default` (of length 1 or `N`) when absent.
fn per_coordinate<const N: usize>(
    args: &Args,
    name: &str,
    default: &[f64],
) -> Result<SVector<f64, N>, CliError> {
    match args.option(name) {
        Some(text) => expand(
            name,
            &parse_vector(text).map_err(|e| CliError(format!("--{name}: {e}")))?,
        ),
        None => expand(name, default),
    }
}

/// One value repeated for every coordinate, or `N` values.
fn expand<const N: usize>(name: &str, values: &[f64]) -> Result<SVector<f64, N>, CliError> {
    match values.len() {
        1 => Ok(SVector::repeat(values[0])),
        k if k == N => Ok(SVector::from_column_slice(values)),
        k => Err(CliError(format!(
            "--{name}: expected 1 or {N} values, got {k}"
        ))),
    }
}

/// A gain matrix: one number times the identity, or a diagonal; when absent, the default of
/// [`default_gain`] times `scale` entrywise.
fn gain<const N: usize>(
    args: &Args,
    name: &str,
    law: Law,
    pelican: bool,
    scale: &SVector<f64, N>,
) -> Result<SMatrix<f64, N, N>, CliError> {
    let base = expand::<N>(name, default_gain(law, name, pelican))?;
    let d = per_coordinate::<N>(args, name, base.component_mul(scale).as_slice())?;
    Ok(SMatrix::from_diagonal(&d))
}

/// The factor of the default K_p, K_v, K_i: 1 for the Pelican's textbook gains and for the
/// laws whose gains act on accelerations; otherwise the diagonal of M(q(0)), so that joint i
/// of any robot gets the same closed-loop bandwidth (and RK4 with the default step stays
/// stable on light wrist joints).
fn generic_scale<M: Model<N>, const N: usize>(
    model: &M,
    q0: &SVector<f64, N>,
    law: Law,
    pelican: bool,
) -> SVector<f64, N> {
    if pelican || law.acceleration_gains() {
        SVector::repeat(1.0)
    } else {
        model.mass_matrix(q0).diagonal()
    }
}

/// The §5.4 trajectory of the textbook for a 2-DOF model.
pub(crate) fn textbook<const N: usize>(
    module: &str,
    seed002: bool,
) -> Result<SmoothSine<N>, CliError> {
    if N != 2 {
        let which = if seed002 {
            "seed002 is the 2-DOF trajectory (57) of Moreno-Valenzuela et al."
        } else {
            "textbook is the 2-DOF trajectory of the textbook's §5.4"
        };
        return Err(CliError(format!(
            "--trajectory {which}; `{module}` has {N} coordinates (give --qd)"
        )));
    }
    let p = if seed002 {
        SmoothSine::seed002()
    } else {
        SmoothSine::pelican()
    };
    let copy = |v: &SVector<f64, 2>| SVector::<f64, N>::from_iterator(v.iter().copied());
    Ok(SmoothSine {
        b: copy(&p.b),
        c: copy(&p.c),
        omega: copy(&p.omega),
        alpha: p.alpha,
    })
}

/// The gains of a law on a typed model: as given, else the defaults of [`default_gain`].
pub(crate) struct Gains<const N: usize> {
    pub kp: SMatrix<f64, N, N>,
    pub kv: SMatrix<f64, N, N>,
    pub ki: SMatrix<f64, N, N>,
    pub lambda: f64,
    pub a: SVector<f64, N>,
    pub b: SVector<f64, N>,
}

/// Whether the model is the textbook's Pelican, whose defaults are the book's gains.
pub(crate) fn is_pelican<M: Model<N>, const N: usize>() -> bool {
    M::NAME == "pelican" && N == 2
}

/// `--q0`, else 0 for each coordinate whose limits admit it and the middle of its limits
/// otherwise.
pub(crate) fn initial_position<M: Model<N>, const N: usize>(
    args: &Args,
) -> Result<SVector<f64, N>, CliError> {
    let coords = M::COORDINATES;
    let middle = |i: usize| coords[i].limits.map_or(0.0, |(lo, hi)| 0.5 * (lo + hi));
    Ok(match exact::<N>(args, "q0")? {
        Some(q0) => q0,
        None => SVector::from_fn(|i, _| match coords[i].limits {
            Some((lo, hi)) if !(lo <= 0.0 && 0.0 <= hi) => middle(i),
            _ => 0.0,
        }),
    })
}

/// The gains of `law` on `model` started at `q0`.
pub(crate) fn gains<M: Model<N>, const N: usize>(
    model: &M,
    args: &Args,
    law: Law,
    q0: &SVector<f64, N>,
) -> Result<Gains<N>, CliError> {
    let pelican = is_pelican::<M, N>();
    let scale = generic_scale(model, q0, law, pelican);
    Ok(Gains {
        kp: gain::<N>(args, "kp", law, pelican, &scale)?,
        kv: gain::<N>(args, "kv", law, pelican, &scale)?,
        ki: gain::<N>(args, "ki", law, pelican, &scale)?,
        lambda: scalar(args, "lambda", default_gain(law, "lambda", pelican)[0])?,
        a: per_coordinate::<N>(args, "a", default_gain(law, "a", pelican))?,
        b: per_coordinate::<N>(args, "b", default_gain(law, "b", pelican))?,
    })
}

/// The plant, reference and settings of a run on a typed model.
struct Setup<'a, const N: usize> {
    common: &'a Common,
    names: Vec<String>,
    trajectory: Desired<N>,
    initial: State<N>,
    config: SimConfig<N>,
    units: (&'static str, &'static str),
    /// The one-line verdict of the law's tuning conditions, printed before the run.
    tuning: String,
}

/// The run's set-up for `model` with every default resolved, and the gains.
fn prepare<'c, M: Model<N> + Copy, const N: usize>(
    model: &M,
    args: &Args,
    c: &'c Common,
) -> Result<(Setup<'c, N>, Gains<N>, SVector<f64, N>), CliError> {
    let coords = M::COORDINATES;
    let pelican = is_pelican::<M, N>();
    let middle = |i: usize| coords[i].limits.map_or(0.0, |(lo, hi)| 0.5 * (lo + hi));
    let trajectory = match exact::<N>(args, "qd")? {
        Some(qd) => Desired::Constant(Constant(qd)),
        // Ex. 15.2: the regulation problem q_d = (π/10, π/30).
        None if pelican && c.law == Law::AdaptiveGravity && !c.textbook => {
            use std::f64::consts::PI;
            Desired::Constant(Constant(SVector::from_fn(|i, _| {
                if i == 0 {
                    PI / 10.0
                } else {
                    PI / 30.0
                }
            })))
        }
        None if c.seed002 || (c.module == "citedi" && !c.textbook) => {
            Desired::Textbook(textbook::<N>(c.module, true)?)
        }
        None if c.textbook || pelican => Desired::Textbook(textbook::<N>(c.module, false)?),
        None => Desired::Constant(Constant(SVector::from_fn(|i, _| middle(i)))),
    };
    let q0 = initial_position::<M, N>(args)?;
    // Unactuated coordinates get zero torque through a zero saturation limit; the others
    // are unlimited (f64::MAX) unless --torque-limit is given.
    let mut limit = match args.option("torque-limit") {
        Some(_) => {
            let l = per_coordinate::<N>(args, "torque-limit", &[])?;
            if l.iter().any(|x| *x < 0.0) {
                return Err(CliError("--torque-limit: limits must be ≥ 0".into()));
            }
            l
        }
        None => SVector::repeat(f64::MAX),
    };
    for (i, co) in coords.iter().enumerate() {
        if !co.actuated {
            limit[i] = 0.0;
        }
    }
    let torque_limit = limit.iter().any(|x| *x < f64::MAX).then_some(limit);
    let config = SimConfig {
        t0: 0.0,
        h: c.dt,
        steps: c.steps,
        sampling: match c.zoh {
            None => Sampling::Continuous,
            Some(steps) => Sampling::ZeroOrderHold { steps },
        },
        torque_limit,
        measure_velocity: !c.law.position_only(),
    };
    let kinds = |k: CoordinateKind| coords.iter().all(|co| co.kind == k);
    let units = if kinds(CoordinateKind::Revolute) {
        ("rad", "N m")
    } else if kinds(CoordinateKind::Prismatic) {
        ("m", "N")
    } else {
        ("", "")
    };
    let setup = Setup {
        common: c,
        names: coords.iter().map(|co| co.name.to_string()).collect(),
        trajectory,
        initial: State::at_rest(q0),
        config,
        units,
        tuning: String::new(),
    };
    let all = gains(model, args, c.law, &q0)?;
    // The verdicts of the law's tuning conditions, printed once the run is set up.
    // The §5.4 trajectory's norms; the trajectory (57) of Moreno-Valenzuela et al. is not the book's.
    let book_trajectory = matches!(setup.trajectory, Desired::Textbook(_))
        && !(c.seed002 || (c.module == "citedi" && !c.textbook));
    let norms = crate::check::trajectory_norms(book_trajectory);
    let checked =
        crate::check::conditions::<M, N>(c.law, &all, &norms, crate::check::DEFAULT_GAMMA);
    let setup = Setup {
        tuning: crate::check::one_line(c.law_name, &checked),
        ..setup
    };
    Ok((setup, all, q0))
}

/// Resolves the defaults for `model`, builds the controller and runs it.
fn simulate_model<M: Model<N> + Copy, const N: usize>(
    model: M,
    args: &Args,
    c: &Common,
) -> Result<Summary, CliError> {
    let (setup, all, q0) = prepare(&model, args, c)?;
    let Gains {
        kp,
        kv,
        ki,
        lambda,
        a,
        b,
    } = all;
    let name = c.law_name;
    let bad = |e: ControlError| {
        let hint = match e {
            ControlError::InvalidGain { what: "kv" } if c.law == Law::SlotineLi => {
                " (K_v must be symmetric positive definite)"
            }
            ControlError::InvalidGain {
                what: "lambda" | "a" | "b",
            } => " (it must be positive)",
            _ => "",
        };
        CliError(format!("controller `{name}`: {e}{hint}"))
    };
    let filtered = |g| {
        FilteredPd::new(model, kp, kv, a, b, g)
            .and_then(|f| f.start_at(&q0))
            .map_err(bad)
    };
    match c.law {
        Law::PVelocity => run(
            model,
            &mut PVelocityFeedback::new(kp, kv).map_err(bad)?,
            &setup,
        ),
        Law::Pd => run(model, &mut Pd::new(kp, kv).map_err(bad)?, &setup),
        Law::PdGravity => run(
            model,
            &mut PdGravity::new(model, kp, kv).map_err(bad)?,
            &setup,
        ),
        Law::PdDesiredGravity => run(
            model,
            &mut PdDesiredGravity::new(model, kp, kv).map_err(bad)?,
            &setup,
        ),
        Law::Pid => run(model, &mut Pid::new(kp, kv, ki).map_err(bad)?, &setup),
        Law::ModifiedPid => run(
            model,
            &mut ModifiedPid::new(kp, kv, ki).map_err(bad)?,
            &setup,
        ),
        Law::ComputedTorque => run(
            model,
            &mut ComputedTorque::new(model, kp, kv).map_err(bad)?,
            &setup,
        ),
        Law::ComputedTorquePlus => run(
            model,
            &mut ComputedTorquePlus::new(model, kp, kv, lambda).map_err(bad)?,
            &setup,
        ),
        Law::SlotineLi => run(
            model,
            &mut SlotineLi::new(model, kp, kv).map_err(bad)?,
            &setup,
        ),
        Law::PdPlus => run(model, &mut PdPlus::new(model, kp, kv).map_err(bad)?, &setup),
        Law::Feedforward => run(model, &mut Feedforward::new(model), &setup),
        Law::PdFeedforward => run(
            model,
            &mut PdFeedforward::new(model, kp, kv).map_err(bad)?,
            &setup,
        ),
        Law::FilteredGravity => run(model, &mut filtered(GravityCompensation::Measured)?, &setup),
        Law::FilteredDesiredGravity => {
            run(model, &mut filtered(GravityCompensation::Desired)?, &setup)
        }
        Law::AdaptiveGravity | Law::AdaptiveSlotineLi | Law::AdaptiveOutputFeedback | Law::Zdqk => {
            Err(CliError(format!(
                "`{name}` needs a model with a linear parameterization"
            )))
        }
        // Dispatched to `arc::simulate` before the typed model is chosen.
        Law::Arc => Err(CliError(
            "`arc` runs with the set-up of Roy & Baldi §5".into(),
        )),
    }
}

/// Opens `path` for writing, naming it in the error.
fn create(path: &Path) -> Result<BufWriter<File>, CliError> {
    File::create(path)
        .map(BufWriter::new)
        .map_err(|e| CliError(format!("cannot write {}: {e}", path.display())))
}

/// Runs the closed loop, logging every sample.
fn run<M: Model<N>, C: Controller<N>, const N: usize>(
    plant: M,
    controller: &mut C,
    s: &Setup<'_, N>,
) -> Result<Summary, CliError> {
    run_logging(
        plant,
        controller,
        s,
        &[],
        &|_: &Sample<'_, N, C::State>, _: &mut Vec<f64>| {},
    )
}

/// Reads extra logged signals off one sample.
type Extra<'a, const N: usize, S> = dyn Fn(&Sample<'_, N, S>, &mut Vec<f64>) + 'a;

/// [`run`], logging `extra_names` signals read off each sample (the controller state, or
/// the estimate computed from it) by `extra` too (the CSV columns after τ, and a third plot
/// panel).
/// The CSV and plot recorder of a run and its `--window` statistics. The CSV and the plot
/// file are created before the run, so that a long run does not fail at its end because a
/// file cannot be written.
fn recorder(
    c: &Common,
    names: &[String],
    extra_names: &[String],
) -> Result<(Recorder, Option<WindowStats>), CliError> {
    let csv = c.csv.as_deref().map(create).transpose()?;
    if let Some(path) = &c.plot {
        create(path)?;
    }
    let rec = Recorder::new(
        names,
        extra_names,
        c.steps,
        c.every,
        csv,
        c.plot.is_some().then_some(PLOT_BUCKETS),
        Progress::new(c.steps, c.steps as f64 * c.dt),
    )
    .map_err(|e| CliError(format!("cannot write the CSV: {e}")))?;
    let window = c
        .window
        .map(|(from, to)| WindowStats::new(from, to, names.len()));
    Ok((rec, window))
}

/// How a run failed after it started, when the failure says the state may have grown
/// without bound: a value that is not finite (at t = 0 it comes from the inputs
/// themselves), or an M(q) that was positive definite at the start and is not any more
/// (rounding at a state grown large, or a configuration where the model is singular).
enum Failure {
    /// A state, torque or output that is not finite.
    NotFinite,
    /// M(q) not positive definite, or singular.
    Mass,
}

fn failure(e: &eldyn_runtime::SimulationError) -> Option<Failure> {
    use eldyn_runtime::{DynamicsError as D, SimulationError as S};
    let dynamics = |d: &D| match d {
        D::NonFiniteInput { .. } | D::NonFiniteOutput { .. } => Some(Failure::NotFinite),
        D::NotPositiveDefinite { .. } | D::Singular { .. } => Some(Failure::Mass),
        _ => None,
    };
    match e {
        S::Dynamics { t, error } if *t > 0.0 => dynamics(error),
        S::Control { t, error } if *t > 0.0 => match error {
            ControlError::NonFiniteInput { .. } | ControlError::NonFiniteOutput { .. } => {
                Some(Failure::NotFinite)
            }
            ControlError::Dynamics(d) => dynamics(d),
            _ => None,
        },
        _ => None,
    }
}

/// The coordinate of a zero pivot of M(q) at the start of a run: a coordinate that moves
/// no mass, which makes M(q) singular at every q (the build warns about such descriptions).
fn zero_pivot_at_start(e: &eldyn_runtime::SimulationError) -> Option<usize> {
    use eldyn_runtime::{DynamicsError as D, SimulationError as S};
    let d = match e {
        S::Dynamics { t, error } if *t == 0.0 => error,
        S::Control {
            t,
            error: ControlError::Dynamics(error),
        } if *t == 0.0 => error,
        _ => return None,
    };
    match *d {
        D::NotPositiveDefinite { index, pivot: 0.0 } => Some(index),
        _ => None,
    }
}

/// Whether M(q)'s diagonal entry k is zero at three configurations spread over the
/// coordinates' limits (or about 0 where there are none): a coordinate that moves no mass,
/// rather than a configuration where the model is singular.
fn moves_no_mass(h: &dyn eldyn_runtime::DynModel, k: usize) -> bool {
    let n = h.dof();
    let mut m = vec![0.0; n * n];
    [0.3, 1.1, -0.9].iter().all(|&start| {
        let q: Vec<f64> = (0..n)
            .map(|i| {
                let x = start + 0.37 * i as f64;
                match h.coordinate(i).and_then(|c| c.limits) {
                    Some((lo, hi)) => lo + (hi - lo) * (0.5 + 0.4 * x.sin()),
                    None => x,
                }
            })
            .collect();
        h.mass_matrix(&q, &mut m).is_ok() && m[k * n + k] == 0.0
    })
}

/// The end of a run: a failed run removes the plot placeholder [`recorder`] created and
/// reports the error (and whether the CSV holds the samples up to then); a failed CSV
/// write is an error naming the file.
fn finish<T>(
    c: &Common,
    result: Result<T, eldyn_runtime::SimulationError>,
    written: std::io::Result<()>,
) -> Result<(), CliError> {
    if let Err(e) = result {
        if let Some(path) = &c.plot {
            let _ = std::fs::remove_file(path);
        }
        let kept = match (&c.csv, &written) {
            (Some(p), Ok(())) => format!(" ({} holds the samples up to then)", p.display()),
            _ => String::new(),
        };
        let advice = format!(
            "the fixed-step integrator at --dt {} s may be too coarse for the gains and the \
             smallest inertias of the model, or the gains unstable (a smaller --dt, or \
             smaller gains, may keep the loop bounded)",
            short(c.dt)
        );
        let hint = match failure(&e) {
            Some(Failure::NotFinite) => format!("; the closed loop diverged: {advice}"),
            Some(Failure::Mass) => format!(
                "; M(q) was positive definite at the start, so the run reached a configuration \
                 where the model is singular or, more likely, diverged until M lost its \
                 precision: {advice}"
            ),
            None => match (zero_pivot_at_start(&e), eldyn_robots::find(c.module)) {
                (Some(k), Some(h)) => {
                    let name = h
                        .coordinate(k)
                        .map_or_else(|| format!("{k}"), |c| c.name.to_string());
                    if moves_no_mass(h, k) {
                        format!(
                            "; M(q) has a zero pivot at coordinate {name} at the start, and its \
                             row of M(q) is zero elsewhere too: a coordinate that moves no mass \
                             makes M(q) singular at every q, and no law can be simulated on it \
                             (the build warned; give the links its joint moves an <inertial>)"
                        )
                    } else {
                        format!(
                            "; M(q) has a zero pivot at coordinate {name} at the start: the \
                             model is singular at that configuration (--q0), not elsewhere"
                        )
                    }
                }
                _ => String::new(),
            },
        };
        return Err(CliError(format!("simulation failed: {e}{hint}{kept}")));
    }
    written.map_err(|e| {
        CliError(format!(
            "cannot write {}: {e}",
            c.csv
                .as_deref()
                .map(|p| p.display().to_string())
                .unwrap_or_default()
        ))
    })
}

fn run_logging<M: Model<N>, C: Controller<N>, const N: usize>(
    plant: M,
    controller: &mut C,
    s: &Setup<'_, N>,
    extra_names: &[String],
    extra: &Extra<'_, N, C::State>,
) -> Result<Summary, CliError> {
    let c = s.common;
    let (mut rec, mut window) = recorder(c, &s.names, extra_names)?;
    // Standard error, so that the summary on standard output stays one line.
    eprintln!("{}", s.tuning);
    let t_final = c.steps as f64 * c.dt;
    let mut values: Vec<f64> = Vec::with_capacity(extra_names.len());
    let result = simulate_closed_loop(
        &plant,
        controller,
        &s.trajectory,
        &s.initial,
        &s.config,
        &mut |x| {
            let e = x.reference.q - x.state.q;
            if let Some(w) = &mut window {
                w.add(x.t, e.as_slice());
            }
            values.clear();
            extra(x, &mut values);
            rec.record(
                x.t,
                x.state.q.as_slice(),
                x.state.qd.as_slice(),
                e.as_slice(),
                x.applied.as_slice(),
                &values,
            );
        },
    );
    finish(c, result, rec.finish())?;
    if let Some(path) = &c.plot {
        let (eu, tu) = s.units;
        let unit = |u: &str| {
            if u.is_empty() {
                String::new()
            } else {
                format!(" [{u}]")
            }
        };
        let (errors, torques) = rec.plot_series();
        let mut panels = vec![
            plot::Panel {
                title: format!("position error q̃ = q_d − q{}", unit(eu)),
                series: errors,
                names: &s.names,
            },
            plot::Panel {
                title: format!("applied torque τ{}", unit(tu)),
                series: torques,
                names: &s.names,
            },
        ];
        if !extra_names.is_empty() {
            panels.push(plot::Panel {
                title: "parameter estimate θ̂".to_string(),
                series: rec.extra_series(),
                names: extra_names,
            });
        }
        plot::write_svg(
            path,
            &format!("{} — {}", c.module, c.law_name),
            t_final,
            &panels,
        )
        .map_err(|e| CliError(format!("cannot write {}: {e}", path.display())))?;
    }
    Ok(Summary {
        final_error: rec.final_error.clone(),
        max_error: rec.max_error.clone(),
        max_torque: rec.max_torque.clone(),
        t_final,
        window,
        theta_hat: None,
        arc: None,
    })
}

#[cfg(test)]
mod tests {
    use super::{failure, zero_pivot_at_start, Failure};
    use eldyn_runtime::{ControlError, DynamicsError, SimulationError};

    #[test]
    fn failures_after_the_start_are_told_apart_from_bad_inputs() {
        let pd = DynamicsError::NotPositiveDefinite {
            index: 2,
            pivot: 0.0,
        };
        let out = ControlError::NonFiniteOutput { what: "torque" };
        let kind = |e: SimulationError| match failure(&e) {
            Some(Failure::NotFinite) => "not finite",
            Some(Failure::Mass) => "mass",
            None => "none",
        };
        let plant = |t, error| SimulationError::Dynamics { t, error };
        let law = |t, error| SimulationError::Control { t, error };
        assert_eq!(kind(plant(0.5, pd)), "mass");
        assert_eq!(kind(plant(0.0, pd)), "none");
        assert_eq!(kind(law(0.5, out)), "not finite");
        assert_eq!(kind(law(0.0, out)), "none");
        assert_eq!(kind(law(0.5, ControlError::Dynamics(pd))), "mass");
        let input = DynamicsError::NonFiniteInput { what: "q" };
        assert_eq!(kind(plant(0.5, input)), "not finite");
        let gain = ControlError::InvalidGain { what: "kv" };
        assert_eq!(kind(law(0.5, gain)), "none");
        assert_eq!(kind(SimulationError::InvalidConfig { what: "dt" }), "none");
    }

    #[test]
    fn only_an_exactly_zero_pivot_at_the_start_names_a_massless_coordinate() {
        let pivot = |pivot| DynamicsError::NotPositiveDefinite { index: 2, pivot };
        let plant = |t, error| SimulationError::Dynamics { t, error };
        let law = |t, error| SimulationError::Control {
            t,
            error: ControlError::Dynamics(error),
        };
        assert_eq!(zero_pivot_at_start(&plant(0.0, pivot(0.0))), Some(2));
        assert_eq!(zero_pivot_at_start(&law(0.0, pivot(0.0))), Some(2));
        assert_eq!(zero_pivot_at_start(&plant(0.0, pivot(-1e-9))), None);
        assert_eq!(zero_pivot_at_start(&plant(0.5, pivot(0.0))), None);
        let lu = DynamicsError::Singular {
            index: 2,
            pivot: 0.0,
        };
        assert_eq!(zero_pivot_at_start(&plant(0.0, lu)), None);
    }
}
