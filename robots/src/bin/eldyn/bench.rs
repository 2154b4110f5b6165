//! `eldyn bench`: a quick in-process timing of the generated dynamics beside the numeric
//! reference (the criterion suite in `benches/` is the measurement of record).

use crate::args::Args;
use crate::CliError;
use eldyn_codegen::expr::Evaluator;
use eldyn_runtime::nalgebra::SVector;
use eldyn_runtime::Model;
use serde_json::json;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Median nanoseconds per call of `f`, over 31 batches sized to about 2 ms each.
fn time_ns(mut f: impl FnMut()) -> f64 {
    let mut reps = 1usize;
    loop {
        let t = Instant::now();
        for _ in 0..reps {
            f();
        }
        if t.elapsed().as_secs_f64() > 2e-3 || reps > 1 << 24 {
            break;
        }
        reps *= 2;
    }
    let mut samples: Vec<f64> = (0..31)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..reps {
                f();
            }
            t.elapsed().as_secs_f64() * 1e9 / reps as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

/// A generic state with distinct entries, as in the criterion suite.
fn state(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q = (0..n).map(|i| 0.3 + 0.17 * i as f64).collect();
    let qd = (0..n).map(|i| -0.4 + 0.23 * i as f64).collect();
    let qdd = (0..n).map(|i| 0.5 - 0.11 * i as f64).collect();
    (q, qd, qdd)
}

fn generated<M: Model<N>, const N: usize>(model: M) -> [f64; 4] {
    let (q, qd, qdd) = state(N);
    let q = SVector::<f64, N>::from_column_slice(&q);
    let qd = SVector::<f64, N>::from_column_slice(&qd);
    let qdd = SVector::<f64, N>::from_column_slice(&qdd);
    [
        time_ns(|| {
            black_box(model.mass_matrix(black_box(&q)));
        }),
        time_ns(|| {
            black_box(model.coriolis(black_box(&q), black_box(&qd)));
        }),
        time_ns(|| {
            black_box(model.gravity(black_box(&q)));
        }),
        time_ns(|| {
            black_box(model.tau(
                black_box(&q),
                black_box(&qd),
                black_box(&qd),
                black_box(&qdd),
            ));
        }),
    ]
}

/// The reference timings and what the reference is.
fn reference(source: &str, n: usize) -> Result<([f64; 4], &'static str), CliError> {
    let file = source.trim_start_matches("robots/descriptions/");
    let path: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("descriptions")
        .join(file);
    let (q, qd, qdd) = state(n);
    if file.ends_with(".urdf") || file.ends_with(".dh.toml") {
        use eldyn_codegen::reference::{coriolis_vector, crba, gravity_vector, rnea};
        let tree = eldyn_codegen::tree::load_description(&path)?;
        let t = [
            time_ns(|| {
                let _ = black_box(crba(&tree, black_box(&q)));
            }),
            time_ns(|| {
                let _ = black_box(coriolis_vector(&tree, black_box(&q), black_box(&qd)));
            }),
            time_ns(|| {
                let _ = black_box(gravity_vector(&tree, black_box(&q)));
            }),
            time_ns(|| {
                let _ = black_box(rnea(&tree, black_box(&q), black_box(&qd), black_box(&qdd)));
            }),
        ];
        Ok((t, "rnea-crba"))
    } else {
        let mut model = eldyn_codegen::load(&path, source)?;
        let d = model.dynamics();
        let mut vars = model.assignment(&q, &qd);
        for i in 0..n {
            vars[d.v[i].index()] = qd[i];
            vars[d.a[i].index()] = qdd[i];
        }
        let graph = &model.graph;
        let mut t = [0.0; 4];
        for (slot, outs) in t
            .iter_mut()
            .zip([&model.mass, &d.coriolis, &d.gravity, &d.tau])
        {
            let mut ev = Evaluator::new(graph, outs);
            *slot = time_ns(|| {
                black_box(ev.eval(graph, black_box(&vars)));
            });
        }
        Ok((t, "interpreter"))
    }
}

/// The generated Y(q, q̇, q̈) through its object-safe handle, and the numeric regressor:
/// the reference RNEA once per standard parameter for trees, the interpreter of Y's
/// columns otherwise.
fn regressor(
    lin: &'static dyn eldyn_runtime::DynLinear,
    source: &str,
) -> Result<(f64, f64), CliError> {
    let (n, p) = (lin.dof(), lin.parameter_count());
    let (q, qd, qdd) = state(n);
    let mut out = vec![0.0; n * p];
    let generated = time_ns(|| {
        let _ = lin.regressor(black_box(&q), black_box(&qd), black_box(&qdd), &mut out);
        black_box(&out);
    });
    let file = source.trim_start_matches("robots/descriptions/");
    let path: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("descriptions")
        .join(file);
    let reference = if file.ends_with(".urdf") || file.ends_with(".dh.toml") {
        let tree = eldyn_codegen::tree::load_description(&path)?;
        time_ns(|| {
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
        time_ns(|| {
            black_box(ev.eval(&model.graph, black_box(&vars)));
        })
    };
    Ok((generated, reference))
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
    let gen = eldyn_robots::with_model!(module, generated())
        .ok_or_else(|| CliError(format!("no typed model for `{module}`")))?;
    let (reference, kind) = reference(eldyn_robots::SOURCES[index], handle.dof())?;
    let mut keys = vec!["M", "C", "g", "tau"];
    let (mut gen, mut reference) = (gen.to_vec(), reference.to_vec());
    if let Some(lin) = eldyn_robots::LINEAR_MODELS[index] {
        let (g, r) = regressor(lin, eldyn_robots::SOURCES[index])?;
        keys.push("regressor");
        gen.push(g);
        reference.push(r);
    }
    if args.flag("json") {
        let obj = |v: &[f64]| {
            let mut m = serde_json::Map::new();
            for (k, x) in keys.iter().zip(v) {
                m.insert(k.to_string(), json!(x));
            }
            serde_json::Value::Object(m)
        };
        let out = json!({
            "robot": handle.name(),
            "generated": obj(&gen),
            "reference": obj(&reference),
            "reference_kind": kind,
        });
        println!("{}", serde_json::to_string(&out)?);
    } else {
        println!(
            "{} ({} DOF), median ns per call; reference: {kind} (C: the vector C q̇ for rnea-crba)",
            handle.name(),
            handle.dof()
        );
        println!(
            "{:>9} {:>12} {:>12} {:>8}",
            "", "generated", "reference", "ratio"
        );
        for (i, k) in keys.iter().enumerate() {
            println!(
                "{k:>9} {:>12.1} {:>12.1} {:>7.1}x",
                gen[i],
                reference[i],
                reference[i] / gen[i]
            );
        }
    }
    Ok(())
}
