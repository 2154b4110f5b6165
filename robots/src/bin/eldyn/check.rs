//! `eldyn check <robot> --controller <law> [gains …] [--json]`: every tuning condition of
//! `eldyn_runtime::control::tuning` for the law, evaluated on the gains (parsed exactly as
//! `eldyn simulate` parses them) and the model's certified bound constants (`Model::BOUNDS`).
//!
//! Each condition is evaluated with the certified tight constants — the verdict — and,
//! where a constant has a textbook counterpart (k_M, k_C1, k_C2, k_g by the formulas of
//! Table 4.1), with those too, so the gain the tight constants save is visible. λmin{M},
//! λmax{M}, k′_M and k′ have no Table 4.1 formula; the book's examples use their true
//! values, and so does the textbook column.

use crate::args::Args;
use crate::simulate::{gains, initial_position, parse_law, short, Gains, Law};
use crate::CliError;
use eldyn_runtime::control::tuning::{
    self, FilteredPdVerdict, Inequality, ModelBounds, PdVerdict, TrajectoryBounds,
};
use eldyn_runtime::control::GravityCompensation;
use eldyn_runtime::Model;
use serde_json::{json, Map, Value};

/// Options of `eldyn check` that take a value.
pub const OPTIONS: &[&str] = &[
    "controller",
    "kp",
    "kv",
    "ki",
    "lambda",
    "a",
    "b",
    "q0",
    "gamma",
    "qd-max",
    "qdd-max",
    "param",
    "eps0",
    "eps1",
    "eps",
    "sigma",
    "beta",
    "t-end",
];

/// Flags of `eldyn check`.
pub const FLAGS: &[&str] = &["json"];

/// γ of the PD + feedforward conditions (12.11)–(12.13) unless `--gamma` is given (the
/// value of the textbook's Ex. 12.5).
pub const DEFAULT_GAMMA: f64 = 2.0;

/// ‖q̇_d‖_M and ‖q̈_d‖_M of the textbook's §5.4 trajectory as Ex. 12.5 gives them.
const TEXTBOOK_TRAJECTORY: TrajectoryBounds = TrajectoryBounds {
    qd_max: 2.33,
    qdd_max: 9.52,
};

/// The trajectory norms of a run: the book's for the §5.4 trajectory, 0 for a set point.
pub fn trajectory_norms(textbook: bool) -> TrajectoryBounds {
    if textbook {
        TEXTBOOK_TRAJECTORY
    } else {
        TrajectoryBounds::default()
    }
}

/// One side of a condition evaluated with one set of constants.
pub struct Side {
    /// The required bound.
    pub rhs: f64,
    /// Whether the condition holds.
    pub holds: bool,
    /// The constants the bound is computed from, by name.
    pub constants: Vec<(&'static str, f64)>,
}

/// One condition of a law.
pub struct Condition {
    /// Short identifier, as in the runtime's verdict (`kp_exceeds_kg`).
    pub name: &'static str,
    /// What it guarantees and where the book states it.
    pub title: &'static str,
    /// The inequality, in the book's notation.
    pub inequality: &'static str,
    /// The left-hand side (from the gains).
    pub lhs: f64,
    /// With the certified tight constants: the verdict.
    pub tight: Side,
    /// With the textbook's Table 4.1 constants, when the condition uses one of them.
    pub textbook: Option<Side>,
    /// A caveat, e.g. that λmin{M} is not certified positive.
    pub note: Option<String>,
    /// `lhs < rhs` instead of `lhs > rhs`: conditions that bound a gain from above by
    /// an expression in the model constants (C.2–C.4 of Ch. 15 bound ε₀).
    pub below: bool,
}

/// What `check` found for a law on a model.
pub enum Checked {
    /// The model carries no (fully bounded) certified constants.
    NoBounds(&'static str),
    /// The runtime knows no tuning condition for the law.
    NoConditions,
    /// The law's conditions.
    Conditions {
        /// The coordinate box the constants are certified on.
        domain: Vec<(f64, f64)>,
        /// Every condition, in the order of the runtime's verdict.
        list: Vec<Condition>,
        /// The parameter box Ω the constants also hold over, `(name, lo, hi)`; empty for
        /// the description's values.
        parameters: Vec<(String, f64, f64)>,
    },
}

/// One inequality of the runtime, with the constants it read.
fn side(i: &Inequality, constants: Vec<(&'static str, f64)>) -> Side {
    Side {
        rhs: i.bound,
        holds: i.holds,
        constants,
    }
}

/// A condition that reads no model constant.
fn plain(
    name: &'static str,
    title: &'static str,
    inequality: &'static str,
    i: &Inequality,
) -> Condition {
    Condition {
        name,
        title,
        inequality,
        lhs: i.value,
        tight: side(i, Vec::new()),
        textbook: None,
        note: None,
        below: false,
    }
}

/// A condition evaluated with both sets of constants; `constants` lists the ones it reads.
fn both(
    name: &'static str,
    title: &'static str,
    inequality: &'static str,
    tight: (&Inequality, &ModelBounds),
    textbook: Option<(&Inequality, &ModelBounds)>,
    constants: &dyn Fn(&ModelBounds) -> Vec<(&'static str, f64)>,
) -> Condition {
    Condition {
        name,
        title,
        inequality,
        lhs: tight.0.value,
        tight: side(tight.0, constants(tight.1)),
        textbook: textbook.map(|(i, b)| side(i, constants(b))),
        note: None,
        below: false,
    }
}

/// Marks a condition whose bound divides by λmin{M} as not certified when λmin{M} is not
/// certified positive (the bound would otherwise be meaningless).
fn needs_lambda_min(mut c: Condition, b: &ModelBounds) -> Condition {
    if b.lambda_min_m > 0.0 {
        return c;
    }
    for s in std::iter::once(&mut c.tight).chain(c.textbook.as_mut()) {
        s.rhs = f64::INFINITY;
        s.holds = false;
    }
    c.note = Some(format!(
        "λmin{{M}} is not certified positive over the domain (certified ≥ {}), so this bound is +∞",
        short(b.lambda_min_m)
    ));
    c
}

fn pd_conditions(
    v: &PdVerdict,
    t: Option<&PdVerdict>,
    mb: &ModelBounds,
    tb: Option<&ModelBounds>,
    title: &'static str,
) -> Vec<Condition> {
    vec![
        plain(
            "kp_positive",
            "K_p positive definite",
            "λmin{K_p} > 0",
            &v.kp_positive,
        ),
        plain(
            "kv_positive",
            "K_v positive definite",
            "λmin{K_v} > 0",
            &v.kv_positive,
        ),
        both(
            "kp_exceeds_kg",
            title,
            "λmin{K_p} > k_g",
            (&v.kp_exceeds_kg, mb),
            t.zip(tb).map(|(t, b)| (&t.kp_exceeds_kg, b)),
            &|b| vec![("k_g", b.k_g)],
        ),
    ]
}

fn filtered_conditions(
    v: &FilteredPdVerdict,
    t: Option<&FilteredPdVerdict>,
    mb: &ModelBounds,
    tb: Option<&ModelBounds>,
) -> Vec<Condition> {
    // A yes/no condition: 1 when K_p and K_v are diagonal, else 0.
    let diagonal = Inequality {
        value: if v.diagonal { 1.0 } else { 0.0 },
        bound: 1.0,
        holds: v.diagonal,
    };
    let mut out = vec![
        plain(
            "diagonal",
            "the book's assumption in Ch. 13 (A, B are diagonal by construction)",
            "K_p and K_v diagonal (lhs 1 if so, else 0)",
            &diagonal,
        ),
        plain(
            "kp_positive",
            "K_p positive definite",
            "min diag(K_p) > 0",
            &v.kp_positive,
        ),
        plain(
            "kv_positive",
            "K_v positive definite",
            "min diag(K_v) > 0",
            &v.kv_positive,
        ),
        plain(
            "a_positive",
            "filter poles positive",
            "min aᵢ > 0",
            &v.a_positive,
        ),
        plain(
            "b_positive",
            "filter gains positive",
            "min bᵢ > 0",
            &v.b_positive,
        ),
    ];
    if let Some(k) = &v.kp_exceeds_kg {
        out.push(both(
            "kp_exceeds_kg",
            "global asymptotic stability with g(q_d) (§13.2)",
            "λmin{K_p} > k_g",
            (k, mb),
            t.and_then(|t| t.kp_exceeds_kg.as_ref()).zip(tb),
            &|b| vec![("k_g", b.k_g)],
        ));
    }
    out
}

/// The tuning conditions the runtime knows for `law`, on the model `M` with gains `g`.
pub fn conditions<M: Model<N>, const N: usize>(
    law: Law,
    g: &Gains<N>,
    trajectory: &TrajectoryBounds,
    gamma: f64,
) -> Checked {
    let uses_bounds = !matches!(
        law,
        Law::PdGravity
            | Law::ModifiedPid
            | Law::ComputedTorque
            | Law::ComputedTorquePlus
            | Law::SlotineLi
            | Law::PdPlus
            | Law::Feedforward
            | Law::AdaptiveSlotineLi
            | Law::AdaptiveOutputFeedback
            | Law::Zdqk
    );
    if !uses_bounds {
        return Checked::NoConditions;
    }
    if law == Law::AdaptiveGravity {
        return Checked::NoBounds("C.1–C.4 of Ch. 15 need λ_Max{M}, k_C1 and k_g uniformly over the parameter set Ω, which the stored constants (at the description's parameters) are not; give Ω with --param name=lo:hi,… (e.g. --param m2=0:2.898,I2=0:0.0125,lc2=0:0.02862 for Ex. 15.2)");
    }
    let Some(bounds) = M::BOUNDS else {
        return Checked::NoBounds("the model has no certified bound constants (Model::BOUNDS is None): run `eldyn bounds <description> --write` and rebuild");
    };
    let Some(mb) = bounds.model_bounds() else {
        return Checked::NoBounds(
            "a tight bound constant of the model is unbounded over its domain",
        );
    };
    // The textbook's Table 4.1 values where they exist; λmin, λmax, k′_M and k′ as the
    // book's examples use them (their true values).
    let t = &bounds.textbook;
    let tb = match (
        t.k_m.certified(),
        t.k_c1.certified(),
        t.k_c2.certified(),
        t.k_g.certified(),
    ) {
        (Some(k_m), Some(k_c1), Some(k_c2), Some(k_g)) => Some(ModelBounds {
            k_m,
            k_c1,
            k_c2,
            k_g,
            ..mb
        }),
        _ => None,
    };
    let list = match law {
        Law::PVelocity | Law::Pd => {
            let v = tuning::pd_unique_equilibrium(&g.kp, &g.kv, &mb);
            let vt = tb.map(|b| tuning::pd_unique_equilibrium(&g.kp, &g.kv, &b));
            pd_conditions(
                &v,
                vt.as_ref(),
                &mb,
                tb.as_ref(),
                "unique equilibrium (§6.2)",
            )
        }
        Law::PdDesiredGravity => {
            let v = tuning::pd_desired_gravity(&g.kp, &g.kv, &mb);
            let vt = tb.map(|b| tuning::pd_desired_gravity(&g.kp, &g.kv, &b));
            pd_conditions(
                &v,
                vt.as_ref(),
                &mb,
                tb.as_ref(),
                "unique equilibrium and global asymptotic stability (§8.2–8.3)",
            )
        }
        Law::Pid => {
            let v = tuning::pid(&g.kp, &g.kv, &g.ki, &mb);
            let vt = tb.map(|b| tuning::pid(&g.kp, &g.kv, &g.ki, &b));
            let (vt1, vt2) = match &vt {
                Some(x) => (Some(&x.kp_exceeds_kg), Some(&x.kv_bound)),
                None => (None, None),
            };
            let ki_max = tuning::lambda_max(&g.ki);
            vec![
                plain(
                    "ki_positive",
                    "step 1 of §9.4",
                    "λmin{K_i} > 0",
                    &v.ki_positive,
                ),
                both(
                    "kp_exceeds_kg",
                    "step 2 of §9.4, (9.11)",
                    "λmin{K_p} > k_g",
                    (&v.kp_exceeds_kg, &mb),
                    vt1.zip(tb.as_ref()),
                    &|b| vec![("k_g", b.k_g)],
                ),
                needs_lambda_min(
                    both(
                        "kv_bound",
                        "step 3 of §9.4, (9.10)",
                        "λmin{K_v} > λmax{K_i}/(λmin{K_p} − k_g) · λmax{M}²/λmin{M}",
                        (&v.kv_bound, &mb),
                        vt2.zip(tb.as_ref()),
                        &|b| {
                            vec![
                                ("k_g", b.k_g),
                                ("lambda_max_M", b.lambda_max_m),
                                ("lambda_min_M", b.lambda_min_m),
                                ("lambda_max_Ki", ki_max),
                            ]
                        },
                    ),
                    &mb,
                ),
            ]
        }
        Law::PdFeedforward => {
            let v = tuning::pd_feedforward(&g.kp, &g.kv, &mb, trajectory, gamma);
            let vt = tb.map(|b| tuning::pd_feedforward(&g.kp, &g.kv, &b, trajectory, gamma));
            let (qd, qdd) = (trajectory.qd_max, trajectory.qdd_max);
            let pick = |f: fn(&tuning::PdFeedforwardVerdict) -> &Inequality| {
                vt.as_ref().map(f).zip(tb.as_ref())
            };
            vec![
                both(
                    "unique_equilibrium",
                    "unique equilibrium (12.9)",
                    "λmin{K_p} > s1 = k_g + k_M‖q̈_d‖_M + k_C2‖q̇_d‖_M²",
                    (&v.unique_equilibrium, &mb),
                    pick(|x| &x.unique_equilibrium),
                    &|b| {
                        vec![
                            ("k_g", b.k_g),
                            ("k_M", b.k_m),
                            ("k_C2", b.k_c2),
                            ("qd_max", qd),
                            ("qdd_max", qdd),
                        ]
                    },
                ),
                both(
                    "kv_condition",
                    "(12.11)",
                    "λmin{K_v} > k_h1 + γ(λmax{M} + √n k_C1), k_h1 = k_C1‖q̇_d‖_M",
                    (&v.kv_condition, &mb),
                    pick(|x| &x.kv_condition),
                    &|b| {
                        vec![
                            ("k_C1", b.k_c1),
                            ("lambda_max_M", b.lambda_max_m),
                            ("gamma", gamma),
                            ("qd_max", qd),
                        ]
                    },
                ),
                both(
                    "kp_condition",
                    "(12.12)",
                    "λmin{K_p} > (2γa + k_h2)²/(4γ[λmin{K_v} − k_h1 − γb]) + k_h2",
                    (&v.kp_condition, &mb),
                    pick(|x| &x.kp_condition),
                    &|b| {
                        vec![
                            ("k_g", b.k_g),
                            ("k_M", b.k_m),
                            ("k_C1", b.k_c1),
                            ("k_C2", b.k_c2),
                            ("k_prime", b.k_prime),
                            ("k_prime_M", b.k_prime_m),
                            ("lambda_max_M", b.lambda_max_m),
                            ("gamma", gamma),
                            ("qd_max", qd),
                            ("qdd_max", qdd),
                        ]
                    },
                ),
                needs_lambda_min(
                    both(
                        "kp_inertia_condition",
                        "(12.13)",
                        "λmin{K_p} > γ² λmax{M}²/λmin{M}",
                        (&v.kp_inertia_condition, &mb),
                        None,
                        &|b| {
                            vec![
                                ("lambda_max_M", b.lambda_max_m),
                                ("lambda_min_M", b.lambda_min_m),
                                ("gamma", gamma),
                            ]
                        },
                    ),
                    &mb,
                ),
            ]
        }
        Law::FilteredGravity | Law::FilteredDesiredGravity => {
            let gc = if law == Law::FilteredGravity {
                GravityCompensation::Measured
            } else {
                GravityCompensation::Desired
            };
            let v = tuning::filtered_pd(&g.kp, &g.kv, &g.a, &g.b, gc, &mb);
            let vt = tb.map(|b| tuning::filtered_pd(&g.kp, &g.kv, &g.a, &g.b, gc, &b));
            filtered_conditions(&v, vt.as_ref(), &mb, tb.as_ref())
        }
        _ => return Checked::NoConditions,
    };
    Checked::Conditions {
        domain: bounds.domain.to_vec(),
        list,
        parameters: Vec::new(),
    }
}

/// Names of the conditions that fail on `side`.
fn failing<'a>(
    list: &'a [Condition],
    side: &dyn Fn(&'a Condition) -> Option<&'a Side>,
) -> Vec<&'a str> {
    list.iter()
        .filter(|c| side(c).is_some_and(|s| !s.holds))
        .map(|c| c.name)
        .collect()
}

/// The one-line summary `eldyn simulate` prints to standard error before a run.
pub fn one_line(law: &str, checked: &Checked) -> String {
    match checked {
        Checked::NoBounds(why) => format!("tuning of {law}: not checked: {why}"),
        Checked::NoConditions => {
            format!("tuning of {law}: the runtime knows no tuning condition for this law")
        }
        Checked::Conditions { list, .. } => {
            let tight = failing(list, &|c| Some(&c.tight));
            let textbook = failing(list, &|c| c.textbook.as_ref());
            let with_tight = if tight.is_empty() {
                format!("all {} conditions hold", list.len())
            } else {
                format!(
                    "{} of {} {} ({})",
                    tight.len(),
                    list.len(),
                    fail_word(tight.len()),
                    tight.join(", ")
                )
            };
            let with_textbook = if textbook.is_empty() {
                "all hold".to_string()
            } else {
                format!("{} {}", textbook.join(", "), fail_word(textbook.len()))
            };
            format!(
                "tuning of {law} (eldyn check): {with_tight} with the certified tight constants; with the textbook's: {with_textbook}"
            )
        }
    }
}

fn fail_word(n: usize) -> &'static str {
    if n == 1 {
        "fails"
    } else {
        "fail"
    }
}

fn verdict(holds: bool) -> &'static str {
    if holds {
        "holds"
    } else {
        "fails"
    }
}

fn constants_text(s: &Side) -> String {
    s.constants
        .iter()
        .map(|(k, v)| format!("{k} = {}", short(*v)))
        .collect::<Vec<_>>()
        .join(", ")
}

fn number(x: f64) -> Value {
    // JSON has no infinity: an unmet precondition's bound is reported as null.
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

fn side_json(s: &Side) -> Map<String, Value> {
    let mut m = Map::new();
    m.insert("rhs".into(), number(s.rhs));
    let constants: Map<String, Value> = s
        .constants
        .iter()
        .map(|(k, v)| (k.to_string(), number(*v)))
        .collect();
    m.insert("constants".into(), Value::Object(constants));
    m.insert("holds".into(), Value::Bool(s.holds));
    m
}

/// `eldyn check <robot> --controller <law> …`.
pub fn check(args: &Args) -> Result<(), CliError> {
    let target = args.one_positional("robot name")?;
    let module = eldyn_robots::module_of(target).ok_or_else(|| {
        CliError(format!(
            "unknown robot `{target}` (bundled: {})",
            eldyn_robots::MODULE_NAMES.join(", ")
        ))
    })?;
    let (law_name, law) = parse_law(args)?;
    if law == Law::Arc {
        return Err(CliError(
            "the conditions of Roy & Baldi for `arc` are evaluated along a run: `eldyn simulate boom_crane --controller arc` prints them".into(),
        ));
    }
    if law == Law::AdaptiveOutputFeedback {
        return crate::output_feedback_conditions::check(args, module, law_name);
    }
    for o in ["eps", "sigma", "beta", "t-end"] {
        if args.option(o).is_some() {
            return Err(CliError(format!(
                "--{o} is read only by the adaptive-output-feedback conditions (37)–(42)"
            )));
        }
    }
    if law != Law::PdFeedforward {
        for o in ["gamma", "qd-max", "qdd-max"] {
            if args.option(o).is_some() {
                return Err(CliError(format!(
                    "--{o} is read only by the pd-feedforward conditions (12.9)–(12.13)"
                )));
            }
        }
    }
    let (checked, pelican) = eldyn_robots::with_model!(module, checked_model(args, law))
        .ok_or_else(|| CliError(format!("no typed model for `{module}`")))??;
    let list = match checked {
        Checked::NoBounds(why) => return Err(CliError(format!("{module}: {why}"))),
        Checked::NoConditions => {
            if args.flag("json") {
                let out = json!({
                    "robot": module,
                    "controller": law_name,
                    "conditions": [],
                    "note": "the runtime knows no tuning condition for this law",
                });
                outln!("{}", serde_json::to_string(&out)?);
            } else {
                outln!(
                    "{module} {law_name}: the runtime knows no tuning condition for this law (eldyn_runtime::control::tuning has none): nothing to check"
                );
            }
            return Ok(());
        }
        Checked::Conditions {
            domain,
            list,
            parameters,
        } => (domain, list, parameters),
    };
    let (domain, list, parameters) = list;
    let omega: Vec<String> = parameters
        .iter()
        .map(|(name, lo, hi)| format!("{name} ∈ [{}, {}]", short(*lo), short(*hi)))
        .collect();
    if args.flag("json") {
        let conditions: Vec<Value> = list
            .iter()
            .map(|c| {
                let mut m = Map::new();
                m.insert("name".into(), json!(c.name));
                m.insert("title".into(), json!(c.title));
                m.insert("inequality".into(), json!(c.inequality));
                m.insert("lhs".into(), number(c.lhs));
                m.insert("relation".into(), json!(if c.below { "<" } else { ">" }));
                for (k, v) in side_json(&c.tight) {
                    m.insert(k, v);
                }
                m.insert("source".into(), json!("tight"));
                m.insert(
                    "textbook".into(),
                    c.textbook
                        .as_ref()
                        .map_or(Value::Null, |s| Value::Object(side_json(s))),
                );
                m.insert(
                    "note".into(),
                    c.note.as_ref().map_or(Value::Null, |n| json!(n)),
                );
                Value::Object(m)
            })
            .collect();
        let out = json!({
            "robot": module,
            "controller": law_name,
            "domain": domain.iter().map(|(lo, hi)| vec![number(*lo), number(*hi)]).collect::<Vec<_>>(),
            "parameters": parameters.iter().map(|(n, lo, hi)| (n.clone(), json!([lo, hi]))).collect::<Map<String, Value>>(),
            "conditions": conditions,
            "holds": list.iter().all(|c| c.tight.holds),
        });
        outln!("{}", serde_json::to_string(&out)?);
        return Ok(());
    }
    let domain_text: Vec<String> = domain
        .iter()
        .map(|(lo, hi)| format!("[{}, {}]", short(*lo), short(*hi)))
        .collect();
    outln!(
        "{module} {law_name}: {} tuning condition(s), with the bound constants certified over q ∈ {}{}{}",
        list.len(),
        domain_text.join(" × "),
        if omega.is_empty() {
            String::new()
        } else {
            format!(" and every parameter value in Ω: {}", omega.join(", "))
        },
        if pelican && law == Law::PdFeedforward {
            " and the §5.4 trajectory's ‖q̇_d‖_M = 2.33, ‖q̈_d‖_M = 9.52 (Ex. 12.5)"
        } else {
            ""
        }
    );
    for c in &list {
        outln!(
            "[{}] {}: {} — {}",
            verdict(c.tight.holds),
            c.name,
            c.inequality,
            c.title
        );
        if c.name == "diagonal" {
            let not = if c.tight.holds { "" } else { " not" };
            outln!("      K_p and K_v are{not} diagonal");
        } else if c.tight.constants.is_empty() {
            outln!(
                "      {} {} {}",
                short(c.lhs),
                if c.below { "<" } else { ">" },
                short(c.tight.rhs)
            );
        } else {
            outln!(
                "      certified tight:     {} {} {}  with {}: {}",
                short(c.lhs),
                if c.below { "<" } else { ">" },
                short(c.tight.rhs),
                constants_text(&c.tight),
                verdict(c.tight.holds)
            );
            if let Some(t) = &c.textbook {
                outln!(
                    "      textbook Table 4.1:  {} {} {}  with {}: {}",
                    short(c.lhs),
                    if c.below { "<" } else { ">" },
                    short(t.rhs),
                    constants_text(t),
                    verdict(t.holds)
                );
            }
        }
        if let Some(n) = &c.note {
            outln!("      note: {n}");
        }
    }
    let tight = failing(&list, &|c| Some(&c.tight));
    let textbook = failing(&list, &|c| c.textbook.as_ref());
    let line = match (tight.is_empty(), textbook.is_empty()) {
        (true, true) => "verdict: every condition holds, with the certified tight constants and with the textbook's".to_string(),
        (true, false) => format!(
            "verdict: every condition holds with the certified tight constants; with the textbook's constants {} would fail",
            textbook.join(", ")
        ),
        (false, _) => format!(
            "verdict: {} {} with the certified tight constants{}",
            tight.join(", "),
            fail_word(tight.len()),
            if textbook.is_empty() { String::new() } else { format!(" ({} with the textbook's)", textbook.join(", ")) }
        ),
    };
    outln!("{line}");
    Ok(())
}

/// The conditions of `law` on a typed model, and whether it is the Pelican.
fn checked_model<M: Model<N> + Copy, const N: usize>(
    model: M,
    args: &Args,
    law: Law,
) -> Result<(Checked, bool), CliError> {
    let pelican = crate::simulate::is_pelican::<M, N>();
    let q0 = initial_position::<M, N>(args)?;
    let g = gains(&model, args, law, &q0)?;
    let nonneg = |name: &str, default: f64| -> Result<f64, CliError> {
        let x = crate::simulate::scalar(args, name, default)?;
        if x >= 0.0 {
            Ok(x)
        } else {
            Err(CliError(format!("--{name}: must be ≥ 0, got {x}")))
        }
    };
    let norms = trajectory_norms(pelican);
    let trajectory = TrajectoryBounds {
        qd_max: nonneg("qd-max", norms.qd_max)?,
        qdd_max: nonneg("qdd-max", norms.qdd_max)?,
    };
    if law == Law::AdaptiveGravity && args.option("param").is_some() {
        return Ok((adaptive_gravity_over_omega::<M, N>(args, &g)?, pelican));
    }
    for o in ["param", "eps0", "eps1"] {
        if args.option(o).is_some() && law != Law::AdaptiveGravity {
            return Err(CliError(format!(
                "--{o} is read only by the adaptive-gravity conditions C.1–C.4 (Ch. 15)"
            )));
        }
    }
    let gamma = crate::simulate::scalar(args, "gamma", DEFAULT_GAMMA)?;
    if gamma <= 0.0 {
        return Err(CliError(format!("--gamma: must be positive, got {gamma}")));
    }
    Ok((conditions::<M, N>(law, &g, &trajectory, gamma), pelican))
}

/// C.1–C.4 and (15.12)–(15.13) of Ch. 15 with λ_Max{M}, k_C1 and k_g certified over the
/// coordinates and the parameter box Ω of `--param` (computed here from the description,
/// as `eldyn bounds --param` does). The verdict uses the tight constants; the textbook
/// column uses Table 4.1's k_C1 and k_g over Ω with the same λ_Max{M}. ε₀ is `--eps0`
/// (0.12 on the Pelican, Ex. 15.2), ε₁ is `--eps1` (2.01 on the Pelican, Ex. 15.2; else
/// the middle of the interval (15.13) allows with the tight k_g).
fn adaptive_gravity_over_omega<M: Model<N>, const N: usize>(
    args: &Args,
    g: &Gains<N>,
) -> Result<Checked, CliError> {
    use eldyn_codegen::bounds::{compute_bounds, BoundsOptions};
    let (path, display) = crate::bounds::description(M::NAME)?;
    let mut model = eldyn_codegen::load(&path, &display)?;
    let options = BoundsOptions {
        parameters: crate::bounds::parameter_ranges(&model, args.option("param").unwrap_or(""))?,
        ..BoundsOptions::default()
    };
    let dynamics = model.dynamics();
    let b = compute_bounds(&model, &dynamics, &options);
    let certified = |v: &eldyn_codegen::bounds::Value, what: &str| {
        v.certified()
            .ok_or_else(|| CliError(format!("{display}: {what} is unbounded over q × Ω: {v:?}")))
    };
    let mb = ModelBounds {
        lambda_min_m: certified(&b.tight.lambda_min, "λmin{M}")?,
        lambda_max_m: certified(&b.tight.lambda_max, "λ_Max{M}")?,
        k_c1: certified(&b.tight.k_c1, "k_C1")?,
        k_g: certified(&b.tight.k_g, "k_g")?,
        ..ModelBounds::default()
    };
    let tb = ModelBounds {
        k_c1: certified(&b.textbook.k_c1, "Table 4.1's k_C1")?,
        k_g: certified(&b.textbook.k_g, "Table 4.1's k_g")?,
        ..mb
    };
    let pelican = crate::simulate::is_pelican::<M, N>();
    let eps0 = crate::simulate::scalar(args, "eps0", if pelican { 0.12 } else { 0.1 })?;
    // 2λmin{K_p}/k_g, the upper end of (15.13), as the runtime computes it.
    let eps1_max = tuning::adaptive_gravity(&g.kp, &g.kv, eps0, 3.0, &mb)
        .eps1_upper
        .value;
    let eps1 = crate::simulate::scalar(
        args,
        "eps1",
        if pelican {
            2.01
        } else {
            0.5 * (2.0 + eps1_max)
        },
    )?;
    if !(eps0 > 0.0 && eps1 > 0.0) {
        return Err(CliError("--eps0 and --eps1 must be positive".into()));
    }
    let v = tuning::adaptive_gravity(&g.kp, &g.kv, eps0, eps1, &mb);
    let vt = tuning::adaptive_gravity(&g.kp, &g.kv, eps0, eps1, &tb);
    let kg = |b: &ModelBounds| vec![("k_g", b.k_g)];
    let lm = |b: &ModelBounds| vec![("λ_Max{M}", b.lambda_max_m)];
    let list = vec![
        both(
            "c1",
            "C.1 (Ch. 15)",
            "λmin{K_p} > k_g",
            (&v.c1, &mb),
            Some((&vt.c1, &tb)),
            &kg,
        ),
        both(
            "eps1_upper",
            "(15.13), upper side",
            "2λmin{K_p}/k_g > ε₁",
            (&v.eps1_upper, &mb),
            Some((&vt.eps1_upper, &tb)),
            &kg,
        ),
        plain("eps1_lower", "(15.13), lower side", "ε₁ > 2", &v.eps1_lower),
        upper_bound_on_eps0(
            "c2",
            "C.2 with ε₂ = 2ε₁/(ε₁ − 2) (15.12)",
            "ε₀ < √(2λmin{K_p}/(ε₂λ_Max{M}))",
            (&v.c2, &mb),
            (&vt.c2, &tb),
            &lm,
        ),
        upper_bound_on_eps0(
            "c3",
            "C.3",
            "ε₀ < 2λmin{K_v}[λmin{K_p} − k_g]/λ²_Max{K_v}",
            (&v.c3, &mb),
            (&vt.c3, &tb),
            &kg,
        ),
        upper_bound_on_eps0(
            "c4",
            "C.4",
            "ε₀ < λmin{K_v}/(2[k_C1 + 2λ_Max{M}])",
            (&v.c4, &mb),
            (&vt.c4, &tb),
            &|b: &ModelBounds| vec![("k_C1", b.k_c1), ("λ_Max{M}", b.lambda_max_m)],
        ),
    ];
    Ok(Checked::Conditions {
        domain: b
            .domain
            .iter()
            .map(|d| d.unwrap_or((f64::NEG_INFINITY, f64::INFINITY)))
            .collect(),
        list,
        parameters: b.parameters.clone(),
    })
}

/// A condition `ε₀ < X(constants)` of Ch. 15, where the runtime's inequality is
/// `X > ε₀`: shown with ε₀ on the left and each set of constants' X on the right.
fn upper_bound_on_eps0(
    name: &'static str,
    title: &'static str,
    inequality: &'static str,
    tight: (&Inequality, &ModelBounds),
    textbook: (&Inequality, &ModelBounds),
    constants: &dyn Fn(&ModelBounds) -> Vec<(&'static str, f64)>,
) -> Condition {
    let flip = |i: &Inequality, b: &ModelBounds| Side {
        rhs: i.value,
        holds: i.holds,
        constants: constants(b),
    };
    Condition {
        name,
        title,
        inequality,
        lhs: tight.0.bound,
        tight: flip(tight.0, tight.1),
        textbook: Some(flip(textbook.0, textbook.1)),
        note: None,
        below: true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bound_over_a_lambda_min_not_certified_positive_is_infinite() {
        // (9.10) divides by λmin{M}: with λmin{M} certified only ≥ −0.13 it cannot hold,
        // and its right-hand side is +∞ (null in JSON), with a note saying why.
        let i = Inequality::greater(20.0, 5.0);
        let uncertified = ModelBounds {
            lambda_min_m: -0.13,
            ..ModelBounds::default()
        };
        let c = both(
            "kv_bound",
            "",
            "",
            (&i, &uncertified),
            Some((&i, &uncertified)),
            &|_| Vec::new(),
        );
        let c = needs_lambda_min(c, &uncertified);
        for s in [&c.tight, c.textbook.as_ref().unwrap()] {
            assert_eq!(s.rhs, f64::INFINITY);
            assert!(!s.holds);
        }
        assert_eq!(side_json(&c.tight)["rhs"], Value::Null);
        let note = c.note.expect("a note");
        assert!(
            note.starts_with("λmin{M} is not certified positive"),
            "{note}"
        );
        // Certified positive, the condition is the runtime's.
        let certified = ModelBounds {
            lambda_min_m: 4e-4,
            ..ModelBounds::default()
        };
        let c = needs_lambda_min(
            both("kv_bound", "", "", (&i, &certified), None, &|_| Vec::new()),
            &certified,
        );
        assert_eq!((c.tight.rhs, c.tight.holds, c.note), (5.0, true, None));
    }
}
