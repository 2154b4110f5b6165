//! `eldyn bench`: a quick in-process timing of the generated dynamics beside the numeric
//! reference (the criterion suite in `benches/` is the measurement of record).
//!
//! Every function is timed in batches of about 1 ms, and the batches of all generated and
//! reference functions are interleaved round by round, so a burst of load on a shared
//! machine hits both sides of a ratio alike; the ratio is the median of the per-round
//! ratios.

use crate::args::Args;
use crate::eval::cost_list;
use crate::CliError;
use eldyn_codegen::expr::Evaluator;
use eldyn_runtime::nalgebra::{DMatrix, DVector, SVector};
use eldyn_runtime::{forward_dynamics, Model};
use serde_json::json;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Rounds of batches per function.
const ROUNDS: usize = 31;

/// One timed function: its key and a closure making one call.
type Timed = (&'static str, Box<dyn FnMut()>);

/// A generic state with distinct entries, as in the criterion suite.
fn state(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q = (0..n).map(|i| 0.3 + 0.17 * i as f64).collect();
    let qd = (0..n).map(|i| -0.4 + 0.23 * i as f64).collect();
    let qdd = (0..n).map(|i| 0.5 - 0.11 * i as f64).collect();
    (q, qd, qdd)
}

/// The number of calls of `f` that take about 1 ms.
fn calibrate(f: &mut dyn FnMut()) -> usize {
    let mut reps = 1usize;
    loop {
        let t = Instant::now();
        for _ in 0..reps {
            f();
        }
        if t.elapsed().as_secs_f64() > 1e-3 || reps > 1 << 24 {
            return reps;
        }
        reps *= 2;
    }
}

/// Nanoseconds per call of one batch of `reps` calls.
fn batch(f: &mut dyn FnMut(), reps: usize) -> f64 {
    let t = Instant::now();
    for _ in 0..reps {
        f();
    }
    t.elapsed().as_secs_f64() * 1e9 / reps as f64
}

/// The generated functions of a typed model, each owning its inputs.
fn generated<M: Model<N> + Copy + 'static, const N: usize>(model: M) -> Vec<Timed> {
    let (q, qd, qdd) = state(N);
    let q = SVector::<f64, N>::from_column_slice(&q);
    let qd = SVector::<f64, N>::from_column_slice(&qd);
    let qdd = SVector::<f64, N>::from_column_slice(&qdd);
    let tau = model.inverse_dynamics(&q, &qd, &qdd);
    vec![
        (
            "M",
            Box::new(move || {
                black_box(model.mass_matrix(black_box(&q)));
            }),
        ),
        (
            "C",
            Box::new(move || {
                black_box(model.coriolis(black_box(&q), black_box(&qd)));
            }),
        ),
        (
            "g",
            Box::new(move || {
                black_box(model.gravity(black_box(&q)));
            }),
        ),
        (
            "tau",
            Box::new(move || {
                black_box(model.tau(
                    black_box(&q),
                    black_box(&qd),
                    black_box(&qd),
                    black_box(&qdd),
                ));
            }),
        ),
        (
            "id",
            Box::new(move || {
                black_box(model.inverse_dynamics(black_box(&q), black_box(&qd), black_box(&qdd)));
            }),
        ),
        (
            "fd",
            Box::new(move || {
                let _ = black_box(forward_dynamics(
                    &model,
                    black_box(&q),
                    black_box(&qd),
                    black_box(&tau),
                ));
            }),
        ),
    ]
}

/// q̈ = M⁻¹(τ − b) with nalgebra's dynamic Cholesky (LU when M is not symmetric).
fn solve(m: DMatrix<f64>, rhs: DVector<f64>, symmetric: bool) -> Option<DVector<f64>> {
    if symmetric {
        m.cholesky().map(|c| c.solve(&rhs))
    } else {
        m.lu().solve(&rhs)
    }
}

/// The reference functions under the same keys, and what the reference is: the numeric
/// RNEA/CRBA for trees (C: the vector C q̇; fd: CRBA, RNEA bias and a dynamic Cholesky),
/// the interpreter of the expression graph otherwise.
fn reference(
    source: &str,
    n: usize,
    symmetric: bool,
) -> Result<(Vec<Timed>, &'static str), CliError> {
    let file = source.trim_start_matches("robots/descriptions/");
    let path: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("descriptions")
        .join(file);
    let (q, qd, qdd) = state(n);
    if file.ends_with(".urdf") || file.ends_with(".dh.toml") {
        use eldyn_codegen::reference::{coriolis_vector, crba, gravity_vector, rnea};
        let tree = std::sync::Arc::new(eldyn_codegen::tree::load_description(&path)?);
        let tau = rnea(&tree, &q, &qd, &qdd).map_err(|e| CliError(e.to_string()))?;
        let (t1, t2, t3, t4, t5) = (
            tree.clone(),
            tree.clone(),
            tree.clone(),
            tree.clone(),
            tree.clone(),
        );
        let (q1, q2, q3, q4, q5) = (q.clone(), q.clone(), q.clone(), q.clone(), q.clone());
        let (qd2, qd4, qd5) = (qd.clone(), qd.clone(), qd.clone());
        let qdd4 = qdd.clone();
        let zero = vec![0.0; n];
        let timed: Vec<Timed> = vec![
            (
                "M",
                Box::new(move || {
                    let _ = black_box(crba(&t1, black_box(&q1)));
                }),
            ),
            (
                "C",
                Box::new(move || {
                    let _ = black_box(coriolis_vector(&t2, black_box(&q2), black_box(&qd2)));
                }),
            ),
            (
                "g",
                Box::new(move || {
                    let _ = black_box(gravity_vector(&t3, black_box(&q3)));
                }),
            ),
            (
                "tau",
                Box::new({
                    let (t, q, qd, qdd) = (tree.clone(), q.clone(), qd.clone(), qdd.clone());
                    move || {
                        let _ = black_box(rnea(&t, black_box(&q), black_box(&qd), black_box(&qdd)));
                    }
                }),
            ),
            (
                "id",
                Box::new(move || {
                    let _ = black_box(rnea(&t4, black_box(&q4), black_box(&qd4), black_box(&qdd4)));
                }),
            ),
            (
                "fd",
                Box::new(move || {
                    let (Ok(m), Ok(b)) = (
                        crba(&t5, black_box(&q5)),
                        rnea(&t5, black_box(&q5), black_box(&qd5), &zero),
                    ) else {
                        return;
                    };
                    let rhs = DVector::from_iterator(n, tau.iter().zip(&b).map(|(t, b)| t - b));
                    black_box(solve(m, rhs, symmetric));
                }),
            ),
        ];
        Ok((timed, "rnea-crba"))
    } else {
        let mut model = eldyn_codegen::load(&path, source)?;
        let d = model.dynamics();
        let mut vars = model.assignment(&q, &qd);
        for i in 0..n {
            vars[d.v[i].index()] = qd[i];
            vars[d.a[i].index()] = qdd[i];
        }
        let graph = std::sync::Arc::new(model.graph.clone());
        let vars = std::sync::Arc::new(vars);
        let interp = |outs: &[eldyn_codegen::expr::NodeId]| -> Box<dyn FnMut()> {
            let mut ev = Evaluator::new(&graph, outs);
            let (graph, vars) = (graph.clone(), vars.clone());
            Box::new(move || {
                black_box(ev.eval(&graph, black_box(&vars)));
            })
        };
        // Forward dynamics: M and the bias τ(q, q̇, q̇, 0) from the interpreter, then solve.
        let mut fd_vars = (*vars).clone();
        for i in 0..n {
            fd_vars[d.a[i].index()] = 0.0;
        }
        let mut ev_m = Evaluator::new(&graph, &model.mass);
        let mut ev_b = Evaluator::new(&graph, &d.tau);
        let g2 = graph.clone();
        let fd: Box<dyn FnMut()> = Box::new(move || {
            let m = ev_m.eval(&g2, black_box(&fd_vars));
            let b = ev_b.eval(&g2, black_box(&fd_vars));
            let m = DMatrix::from_row_slice(n, n, &m);
            let rhs = DVector::from_iterator(n, b.iter().map(|b| -b));
            black_box(solve(m, rhs, symmetric));
        });
        let timed: Vec<Timed> = vec![
            ("M", interp(&model.mass)),
            ("C", interp(&d.coriolis)),
            ("g", interp(&d.gravity)),
            ("tau", interp(&d.tau)),
            ("id", interp(&d.tau)),
            ("fd", fd),
        ];
        Ok((timed, "interpreter"))
    }
}

/// The generated Y(q, q̇, q̈) through its object-safe handle, and the numeric regressor:
/// the reference RNEA once per standard parameter for trees, the interpreter of Y's
/// columns otherwise.
fn regressor(
    lin: &'static dyn eldyn_runtime::DynLinear,
    source: &str,
) -> Result<(Timed, Timed), CliError> {
    let (n, p) = (lin.dof(), lin.parameter_count());
    let (q, qd, qdd) = state(n);
    let mut out = vec![0.0; n * p];
    let (q1, qd1, qdd1) = (q.clone(), qd.clone(), qdd.clone());
    let generated: Box<dyn FnMut()> = Box::new(move || {
        let _ = lin.regressor(black_box(&q1), black_box(&qd1), black_box(&qdd1), &mut out);
        black_box(&out);
    });
    let file = source.trim_start_matches("robots/descriptions/");
    let path: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("descriptions")
        .join(file);
    let reference: Box<dyn FnMut()> = if file.ends_with(".urdf") || file.ends_with(".dh.toml") {
        let tree = eldyn_codegen::tree::load_description(&path)?;
        Box::new(move || {
            let _ = black_box(eldyn_codegen::reference::regressor(
                &tree,
                black_box(&q),
                black_box(&qd),
                black_box(&qdd),
            ));
        })
    } else {
        let mut model = eldyn_codegen::load(&path, source)?;
        let d = model.dynamics();
        let lin = d.linear.map_err(CliError)?;
        let mut vars = model.assignment(&q, &qd);
        for k in 0..n {
            vars[lin.qdd[k].index()] = qdd[k];
            vars[lin.sgn[k].index()] = eldyn_runtime::math::signum0(qd[k]);
        }
        let outs: Vec<_> = lin.columns(&lin.forms.y).into_iter().flatten().collect();
        let mut ev = Evaluator::new(&model.graph, &outs);
        let graph = model.graph.clone();
        Box::new(move || {
            black_box(ev.eval(&graph, black_box(&vars)));
        })
    };
    Ok((("regressor", generated), ("regressor", reference)))
}

/// Five-number summary of `samples`: min, lower quartile, median, upper quartile, max.
fn summary(samples: &mut [f64]) -> [f64; 5] {
    samples.sort_by(f64::total_cmp);
    let at = |p: f64| {
        let x = p * (samples.len() - 1) as f64;
        let (lo, hi) = (x.floor() as usize, x.ceil() as usize);
        samples[lo] + (samples[hi] - samples[lo]) * (x - lo as f64)
    };
    [at(0.0), at(0.25), at(0.5), at(0.75), at(1.0)]
}

/// Per-function batch times (ns per call) of `ROUNDS` interleaved rounds: in every round
/// each generated function and then its reference runs one batch.
fn measure(gen: &mut [Timed], reference: &mut [Timed]) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let reps_g: Vec<usize> = gen.iter_mut().map(|(_, f)| calibrate(f)).collect();
    let reps_r: Vec<usize> = reference.iter_mut().map(|(_, f)| calibrate(f)).collect();
    let mut sg = vec![Vec::with_capacity(ROUNDS); gen.len()];
    let mut sr = vec![Vec::with_capacity(ROUNDS); reference.len()];
    for _ in 0..ROUNDS {
        for k in 0..gen.len() {
            sg[k].push(batch(&mut gen[k].1, reps_g[k]));
            sr[k].push(batch(&mut reference[k].1, reps_r[k]));
        }
    }
    (sg, sr)
}

/// `eldyn bench <robot> [--json]`.
pub fn bench(args: &Args) -> Result<(), CliError> {
    let target = args.one_positional("robot name")?;
    let module = eldyn_robots::module_of(target).ok_or_else(|| {
        CliError(format!(
            "unknown robot `{target}` (bundled: {})",
            eldyn_robots::MODULE_NAMES.join(", ")
        ))
    })?;
    let index = eldyn_robots::MODULE_NAMES
        .iter()
        .position(|m| *m == module)
        .unwrap_or(0);
    let handle = eldyn_robots::MODELS[index];
    let mut gen = eldyn_robots::with_model!(module, generated())
        .ok_or_else(|| CliError(format!("no typed model for `{module}`")))?;
    let (mut reference, kind) = reference(
        eldyn_robots::SOURCES[index],
        handle.dof(),
        handle.symmetric_mass(),
    )?;
    if let Some(lin) = eldyn_robots::LINEAR_MODELS[index] {
        let (g, r) = regressor(lin, eldyn_robots::SOURCES[index])?;
        gen.push(g);
        reference.push(r);
    }
    let keys: Vec<&str> = gen.iter().map(|(k, _)| *k).collect();
    let (mut sg, mut sr) = measure(&mut gen, &mut reference);
    let ratios: Vec<[f64; 5]> = sg
        .iter()
        .zip(&sr)
        .map(|(g, r)| {
            let mut x: Vec<f64> = r.iter().zip(g).map(|(r, g)| r / g).collect();
            summary(&mut x)
        })
        .collect();
    let gs: Vec<[f64; 5]> = sg.iter_mut().map(|s| summary(s)).collect();
    let rs: Vec<[f64; 5]> = sr.iter_mut().map(|s| summary(s)).collect();
    let operations = eldyn_robots::OPERATIONS[index];
    let arithmetic = eldyn_robots::ARITHMETIC[index];
    if args.flag("json") {
        let medians = |v: &[[f64; 5]]| {
            let mut m = serde_json::Map::new();
            for (k, x) in keys.iter().zip(v) {
                m.insert(k.to_string(), json!(x[2]));
            }
            serde_json::Value::Object(m)
        };
        let spreads = |v: &[[f64; 5]]| {
            let mut m = serde_json::Map::new();
            for (k, x) in keys.iter().zip(v) {
                m.insert(
                    k.to_string(),
                    json!({"min": x[0], "q1": x[1], "median": x[2], "q3": x[3], "max": x[4]}),
                );
            }
            serde_json::Value::Object(m)
        };
        let table = |list: &[(&str, usize)]| {
            let mut m = serde_json::Map::new();
            for (f, k) in list {
                m.insert(f.to_string(), json!(k));
            }
            serde_json::Value::Object(m)
        };
        let out = json!({
            "robot": handle.name(),
            "generated": medians(&gs),
            "reference": medians(&rs),
            "ratio": medians(&ratios),
            "spread": {"generated": spreads(&gs), "reference": spreads(&rs), "ratio": spreads(&ratios)},
            "reference_kind": kind,
            "rounds": ROUNDS,
            "operations": table(operations),
            "arithmetic": table(arithmetic),
        });
        outln!("{}", serde_json::to_string(&out)?);
    } else {
        outln!(
            "{} ({} DOF), ns per call over {ROUNDS} interleaved rounds; reference: {kind} (C: the vector C q̇ for rnea-crba)",
            handle.name(),
            handle.dof()
        );
        outln!(
            "{:>9} {:>10} {:>19} {:>10} {:>19} {:>8}",
            "",
            "generated",
            "(min – max)",
            "reference",
            "(min – max)",
            "ratio"
        );
        for (i, k) in keys.iter().enumerate() {
            let (g, r) = (gs[i], rs[i]);
            outln!(
                "{k:>9} {:>10.1} {:>19} {:>10.1} {:>19} {:>7.1}x",
                g[2],
                format!("({:.1} – {:.1})", g[0], g[4]),
                r[2],
                format!("({:.1} – {:.1})", r[0], r[4]),
                ratios[i][2]
            );
        }
        outln!("operations: {}", cost_list(operations));
        outln!("arithmetic: {}", cost_list(arithmetic));
    }
    Ok(())
}
