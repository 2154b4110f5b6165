//! `eldyn check citedi --controller adaptive-output-feedback [--kp …] [--kv …] [--a …]
//! [--b …] [--eps ε] [--sigma σ] [--beta β] [--t-end T]`: the sufficient conditions of
//! Moreno-Valenzuela et al. for the law (28)–(31), evaluated with eldyn's bound constants
//! of the actuator-scale model (22)–(27) and the trajectory's μ₁, μ₂ (6)–(7).
//!
//! - Proposition 1 assumes (37) λmin{F̄_v} > k_C1μ₁ and K = kI, and needs P (after (38)),
//!   Q₁ and Q₂ (after (41)) positive definite, which gives the interval (42) for ε.
//! - Proposition 2 assumes Y_d persistently exciting: ∫Y_dᵀY_d dt positive definite.
//!
//! Every constant is eldyn's: k_M, k_C1, k_C2, k_g by the formulas (22)–(25) (the same as
//! Table 4.1), k₁ = sup‖ḡ‖ (26), k₂ = sup λmax{M̄*} (27) with M̄* the symmetric part (10)
//! (an eigenvalue bound of xᵀM̄x is one of M̄*), λmin{M̄*} for P, and ‖M̄(q)‖ of (36) as
//! sup‖M̄(q)‖₂, each certified over q ∈ [−π, π]²; F̄_v is the model's viscous friction.
//! μ₁ and μ₂ are the largest ‖q̇_d‖, ‖q̈_d‖ sampled every millisecond over the run.
//! The conditions are sufficient: a failing one is a finding about the proof, not an
//! error of the run.

use crate::args::Args;
use crate::simulate::short;
use crate::CliError;
use eldyn_codegen::bounds::{compute_bounds, BoundsOptions, Value};
use eldyn_runtime::control::OutputFeedbackGains;
use eldyn_runtime::nalgebra::SMatrix;
use eldyn_runtime::trajectory::{SmoothSine, Trajectory};
use serde_json::json;

/// One condition with its numbers.
struct Verdict {
    name: &'static str,
    source: &'static str,
    inequality: &'static str,
    lhs: f64,
    relation: &'static str,
    rhs: f64,
    holds: bool,
}

fn greater(
    name: &'static str,
    source: &'static str,
    inequality: &'static str,
    lhs: f64,
    rhs: f64,
) -> Verdict {
    Verdict {
        name,
        source,
        inequality,
        lhs,
        relation: ">",
        rhs,
        holds: lhs > rhs,
    }
}

fn less(
    name: &'static str,
    source: &'static str,
    inequality: &'static str,
    lhs: f64,
    rhs: f64,
) -> Verdict {
    Verdict {
        name,
        source,
        inequality,
        lhs,
        relation: "<",
        rhs,
        holds: lhs < rhs,
    }
}

/// Eigenvalue range of the symmetric part of a 2×2 matrix.
fn sym_range(m: &SMatrix<f64, 2, 2>) -> (f64, f64) {
    let (a, b, d) = (m[(0, 0)], 0.5 * (m[(0, 1)] + m[(1, 0)]), m[(1, 1)]);
    let (mid, r) = (0.5 * (a + d), (0.25 * (a - d) * (a - d) + b * b).sqrt());
    (mid - r, mid + r)
}

/// `eldyn check citedi --controller adaptive-output-feedback [--eps ε] [--sigma σ]
/// [--beta β] [--t-end T] [--json]`.
pub fn check(args: &Args, module: &str, law_name: &str) -> Result<(), CliError> {
    if module != "citedi" {
        return Err(CliError(format!(
            "{module}: the conditions of Moreno-Valenzuela et al. are evaluated for the CITEDI arm (`citedi`), whose gains Section 4.2 gives"
        )));
    }
    for o in [
        "gamma", "ki", "lambda", "q0", "qd-max", "qdd-max", "param", "eps0", "eps1",
    ] {
        if args.option(o).is_some() {
            return Err(CliError(format!(
                "--{o} does not enter the conditions (37)–(42) of {law_name}"
            )));
        }
    }
    let number = |name: &str, default: f64| crate::simulate::scalar(args, name, default);
    let mut g = OutputFeedbackGains::citedi();
    for (name, m) in [
        ("kp", &mut g.kp),
        ("kv", &mut g.kv),
        ("a", &mut g.a),
        ("b", &mut g.b),
    ] {
        if let Some(text) = args.option(name) {
            let v: Vec<f64> = text
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| {
                    CliError(format!(
                        "--{name}: expected one number or two, got `{text}`"
                    ))
                })?;
            let d = match v[..] {
                [x] => [x, x],
                [x, y] => [x, y],
                _ => {
                    return Err(CliError(format!(
                        "--{name}: expected one number or two, got `{text}`"
                    )))
                }
            };
            if !d.iter().all(|x| x.is_finite() && *x > 0.0) {
                return Err(CliError(format!("--{name}: every entry must be positive")));
            }
            *m = SMatrix::<f64, 2, 2>::new(d[0], 0.0, 0.0, d[1]);
        }
    }
    g.eps = number("eps", g.eps)?;
    g.sigma = number("sigma", g.sigma)?;
    let beta = number("beta", 0.5)?;
    let t_end = number("t-end", 60.0)?;
    if !(g.eps > 0.0 && g.sigma > 0.0 && beta > 0.0 && beta < 1.0 && t_end > 0.0) {
        return Err(CliError(
            "--eps, --sigma and --t-end must be positive, --beta in (0, 1)".into(),
        ));
    }
    let (path, display) = crate::bounds::description(module)?;
    let mut model = eldyn_codegen::load(&path, &display)?;
    let dynamics = model.dynamics();
    let b = compute_bounds(&model, &dynamics, &BoundsOptions::default());
    let c = |v: &Value, what: &str| {
        v.certified()
            .ok_or_else(|| CliError(format!("{display}: {what} is unbounded: {v:?}")))
    };
    let n = model.dof() as f64;
    let (k_m, k_c1, k_c2, k_g) = (
        c(&b.textbook.k_m, "k_M (22)")?,
        c(&b.textbook.k_c1, "k_C1 (23)")?,
        c(&b.textbook.k_c2, "k_C2 (24)")?,
        c(&b.textbook.k_g, "k_g (25)")?,
    );
    let k1 = c(&b.tight.k_prime, "k₁ (26)")?;
    let k2 = c(&b.tight.lambda_max, "k₂ (27)")?;
    let lmin_m = c(&b.tight.lambda_min, "λmin{M̄*}")?;
    let norm_m = c(&b.tight.k_m_prime, "sup‖M̄‖")?;
    // F̄_v and M̄(0) at the description's parameter values.
    let defaults = model.graph.default_assignment();
    let fv: Vec<f64> = model
        .viscous
        .iter()
        .map(|&v| model.graph.eval(v, &defaults))
        .collect();
    let fv_min = fv.iter().copied().fold(f64::INFINITY, f64::min);
    let fv_max = fv.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let m0: Vec<f64> = model
        .mass
        .iter()
        .map(|&v| model.graph.eval(v, &defaults))
        .collect();
    let asymmetry = (m0[1] - m0[2]).abs();
    // μ₁, μ₂ of (6)–(7) along the trajectory (57).
    let trajectory = SmoothSine::<2>::seed002();
    let (mut mu1, mut mu2) = (0.0f64, 0.0f64);
    let steps = (t_end * 1000.0).round() as usize;
    for k in 0..=steps {
        let r = trajectory.reference(t_end * k as f64 / steps as f64);
        mu1 = mu1.max(r.qd.norm());
        mu2 = mu2.max(r.qdd.norm());
    }
    let (kp_min, _) = sym_range(&g.kp);
    let (_, kv_max) = sym_range(&g.kv);
    let binv =
        g.b.try_inverse()
            .ok_or_else(|| CliError("B is singular".into()))?;
    let (kba_min, _) = sym_range(&(g.kv * binv * g.a));
    // (20), (21), (34)–(36).
    let delta = k_g + k_m * mu2 + k_c2 * mu1 * mu1;
    let alpha = 2.0 * (k1 + k2 * mu2 + k_c1 * mu1 * mu1) / delta;
    let gamma1 = delta * alpha / (alpha * g.sigma).tanh();
    let gamma2 = 2.0 * k_c1 * mu1 + fv_max;
    let gamma3 = k_c1 * n.sqrt() + g.sigma * norm_m;
    let margin = kp_min - gamma1;
    let eps_p = (kp_min * lmin_m / g.sigma).sqrt() / k2;
    let eps_q1_lo = gamma1 * gamma1 / ((1.0 - beta) * margin * fv_min);
    let eps_q1_hi = margin * (beta * fv_min - k_c1 * mu1) / (margin * gamma3 + gamma2 * gamma2);
    let eps_q2 = 2.0 * margin * kba_min / (kv_max * kv_max);
    let eps_max = eps_p.min(eps_q1_hi).min(eps_q2);
    // Proposition 2's premise, as `eldyn excitation` computes it.
    let e = crate::excitation::excitation_of(
        &eldyn_robots::citedi::Citedi,
        &trajectory,
        "seed002",
        t_end,
        1e-3,
    );
    let p = e.parameters.len();
    let list = vec![
        greater(
            "friction",
            "(37)",
            "λmin{F̄_v} > k_C1 μ₁",
            fv_min,
            k_c1 * mu1,
        ),
        Verdict {
            name: "identical_drives",
            source: "K = kI (Proposition 1)",
            inequality: "M̄ symmetric: |M̄₁₂ − M̄₂₁| at q = 0 is 0",
            lhs: asymmetry,
            relation: "=",
            rhs: 0.0,
            holds: asymmetry == 0.0,
        },
        less(
            "p",
            "P > 0 (after (38))",
            "ε < √(σ⁻¹λmin{K_p}λmin{M̄*})/λmax{M̄*}",
            g.eps,
            eps_p,
        ),
        greater(
            "kp_exceeds_gamma1",
            "Q₁ (after (41))",
            "λmin{K_p} > γ₁",
            kp_min,
            gamma1,
        ),
        greater(
            "q1_lower",
            "Q₁ (after (41))",
            "ε > γ₁²/([1 − β][λmin{K_p} − γ₁]λmin{F̄_v})",
            g.eps,
            eps_q1_lo,
        ),
        less(
            "q1_upper",
            "Q₁ (after (41))",
            "ε < [λmin{K_p} − γ₁][βλmin{F̄_v} − k_C1μ₁]/([λmin{K_p} − γ₁]γ₃ + γ₂²)",
            g.eps,
            eps_q1_hi,
        ),
        less(
            "q2",
            "Q₂ (after (41))",
            "ε < 2[λmin{K_p} − γ₁]λmin{K_vB⁻¹A}/λmax{K_v}²",
            g.eps,
            eps_q2,
        ),
        greater(
            "interval",
            "(42)",
            "ε_max > ε_min (a valid ε exists)",
            eps_max,
            eps_q1_lo.max(0.0),
        ),
        Verdict {
            name: "excitation",
            source: "Proposition 2",
            inequality: "rank ∫Y_dᵀY_d dt = r (Y_d persistently exciting)",
            lhs: e.rank as f64,
            relation: "=",
            rhs: p as f64,
            holds: e.rank == p,
        },
    ];
    // Q₁'s split and the bounds after (41) are derived for λmin{K_p} > γ₁; below it they
    // are not conditions at all.
    let mut list = list;
    if margin <= 0.0 {
        for v in list.iter_mut() {
            if matches!(v.name, "q1_lower" | "q1_upper" | "q2" | "interval") {
                v.holds = false;
            }
        }
    }
    let constants = json!({
        "k_M": k_m, "k_C1": k_c1, "k_C2": k_c2, "k_g": k_g, "k1": k1, "k2": k2,
        "lambda_min_M_sym": lmin_m, "norm_M": norm_m, "Fv": fv, "mu1": mu1, "mu2": mu2,
        "delta": delta, "alpha": alpha, "gamma1": gamma1, "gamma2": gamma2, "gamma3": gamma3,
        "eps": g.eps, "sigma": g.sigma, "beta": beta, "t_end": t_end,
        "eps_min": eps_q1_lo, "eps_max": eps_max, "rank": e.rank,
        "unidentifiable": e.unidentifiable.iter().map(|(s, _)| s.clone()).collect::<Vec<_>>(),
    });
    if args.flag("json") {
        let conditions: Vec<serde_json::Value> = list
            .iter()
            .map(|v| {
                json!({"name": v.name, "source": v.source, "inequality": v.inequality,
                "lhs": v.lhs, "relation": v.relation, "rhs": v.rhs, "holds": v.holds})
            })
            .collect();
        let out = json!({"robot": module, "controller": law_name, "constants": constants,
            "conditions": conditions, "holds": list.iter().all(|v| v.holds)});
        outln!("{}", serde_json::to_string(&out)?);
        return Ok(());
    }
    outln!(
        "{module} {law_name}: the sufficient conditions of Moreno-Valenzuela et al., with ε = {}, σ = {}, β = {} and the trajectory (57) over [0, {}] s",
        short(g.eps), short(g.sigma), short(beta), short(t_end)
    );
    outln!(
        "  constants (22)–(27) over q ∈ [−π, π]²: k_M = {}, k_C1 = {}, k_C2 = {}, k_g = {}, k₁ = {}, k₂ = λmax{{M̄*}} = {}; λmin{{M̄*}} = {}, ‖M̄‖ ≤ {}; F̄_v = diag({})",
        short(k_m), short(k_c1), short(k_c2), short(k_g), short(k1), short(k2), short(lmin_m), short(norm_m),
        fv.iter().map(|x| short(*x)).collect::<Vec<_>>().join(", ")
    );
    outln!(
        "  trajectory (6)–(7): μ₁ = {}, μ₂ = {}; (20) δ = {}, (21) α = {}, (34) γ₁ = {}, (35) γ₂ = {}, (36) γ₃ = {}",
        short(mu1), short(mu2), short(delta), short(alpha), short(gamma1), short(gamma2), short(gamma3)
    );
    for v in &list {
        outln!(
            "[{}] {} {}: {}\n      {} {} {}",
            if v.holds { "holds" } else { "fails" },
            v.source,
            v.name,
            v.inequality,
            short(v.lhs),
            v.relation,
            short(v.rhs)
        );
    }
    if !e.unidentifiable.is_empty() {
        outln!(
            "  not excited by (57): {}",
            e.unidentifiable
                .iter()
                .map(|(s, _)| s.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let failing: Vec<&str> = list.iter().filter(|v| !v.holds).map(|v| v.name).collect();
    if failing.is_empty() {
        outln!("verdict: every condition holds");
    } else {
        outln!(
            "verdict: {} fail; the conditions are sufficient, so this says the proofs do not cover this set-up, not that the law fails",
            failing.join(", ")
        );
    }
    Ok(())
}
