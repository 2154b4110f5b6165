//! The search driver: runs the searches of [`table`](super::table) in parallel and
//! assembles the constants from their results.

use super::constants::*;
use super::interval::Interval;
use super::objectives::*;
use super::options::*;
use super::residual::residual_bounds;
use super::search::{maximize, Objective};
use super::table::*;
use super::trig::attach_trigonometric_forms;
use crate::model::{Dynamics, Model};

/// `(certified, sampled)` or why the constant is unbounded, and the work spent.
pub(super) type JobResult = (Result<(f64, f64), String>, SearchStats);

impl Ctx<'_> {
    /// Runs one search: `(certified, sampled)` or why the constant is unbounded.
    pub(super) fn run(&self, job: &Job, n: usize) -> JobResult {
        let pruned;
        let job = match job.kind {
            Kind::EntryMax => match self.prune_entries(job) {
                Some(p) => {
                    pruned = p;
                    &pruned
                }
                None => job,
            },
            _ => job,
        };
        let prepared: Prepared<'_> =
            self.space(&job.outputs, job.what, job.trig.as_ref())
                .map(|space| {
                    let root = vec![space.root.clone()];
                    match job.kind {
                        Kind::EntryMax => {
                            let o: Box<dyn Objective> = Box::new(EntryMax {
                                space,
                                buf: Vec::new(),
                            });
                            (o, root)
                        }
                        Kind::SymEig { min } => {
                            let o: Box<dyn Objective> = Box::new(SymEig {
                                space,
                                n,
                                min,
                                buf: Vec::new(),
                            });
                            (o, root)
                        }
                        Kind::VecNorm => {
                            let o: Box<dyn Objective> = Box::new(VecNorm {
                                space,
                                buf: Vec::new(),
                            });
                            (o, root)
                        }
                        Kind::Multilinear { m } => {
                            let ml = Multilinear {
                                space,
                                n,
                                m,
                                rows: n,
                                cols: n,
                                buf: Vec::new(),
                            };
                            let roots = ml.roots();
                            let o: Box<dyn Objective> = Box::new(ml);
                            (o, roots)
                        }
                    }
                });
        let (mut obj, roots) = match prepared {
            Ok(p) => p,
            Err(e) => {
                let stats = SearchStats {
                    name: job.name.to_string(),
                    boxes: 0,
                    converged: true,
                };
                return (Err(e), stats);
            }
        };
        let out = maximize(obj.as_mut(), roots, job.limits);
        let stats = SearchStats {
            name: job.name.to_string(),
            boxes: out.boxes,
            converged: out.converged,
        };
        if !out.upper.is_finite() {
            let e = format!(
                "{}: the interval bound is not finite over the domain (an expression may be unbounded or divide by zero there)",
                job.name
            );
            return (Err(e), stats);
        }
        (Ok((out.upper, out.sampled)), stats)
    }
}

impl Ctx<'_> {
    /// For a max over entries: the job without the entries that cannot attain it, those
    /// whose enclosure over the whole domain stays below the largest magnitude found at
    /// sample points. `None` when nothing can be dropped.
    pub(super) fn prune_entries(&self, job: &Job) -> Option<Job> {
        let mut space = self.space(&job.outputs, job.what, job.trig.as_ref()).ok()?;
        let root = space.root.clone();
        let mut enclosures = Vec::new();
        space.eval_box(&root, &mut enclosures);
        // Deterministic sample points: the midpoint, then a Weyl sequence over the box.
        let mut best = 0.0f64;
        let steps: Vec<f64> = (0..root.len())
            .map(|k| ((k + 2) as f64).sqrt().fract())
            .collect();
        for i in 0..PRUNE_SAMPLES {
            let p: Vec<f64> = root
                .iter()
                .zip(&steps)
                .map(|(x, &a)| x.lo + (x.hi - x.lo) * (0.5 + a * i as f64).fract())
                .collect();
            for v in space.eval_point(&p) {
                if v.is_finite() {
                    best = best.max(v.abs());
                }
            }
        }
        let keep: Vec<usize> = (0..job.outputs.len())
            .filter(|&i| {
                // The samples are rounded: drop only entries clearly below them.
                let m = enclosures[i].mag();
                m.is_nan() || m >= best * (1.0 - 1e-9)
            })
            .collect();
        if keep.len() == job.outputs.len() || keep.is_empty() {
            return None;
        }
        Some(Job {
            name: job.name,
            kind: job.kind,
            outputs: keep.iter().map(|&i| job.outputs[i]).collect(),
            what: job.what,
            limits: job.limits,
            trig: job.trig.as_ref().map(|t| t.select(&keep)),
            skip: false,
        })
    }
}

/// Sample points used to prune the entries of a max over entries.
pub(super) const PRUNE_SAMPLES: usize = 64;

/// Like [`compute_bounds`](super::compute_bounds), calling `progress(phase, fraction)` each time a constant is
/// done (`phase` names it, e.g. `"tight.kC1"`; `fraction` in (0, 1] is the share of
/// constants done) and once with `("done", 1.0)` at the end. The constants are computed
/// on up to [`std::thread::available_parallelism`] threads; each search is independent
/// and deterministic, so the results do not depend on the number of threads, only the
/// order of the progress calls does.
pub fn compute_bounds_with_progress(
    model: &Model,
    dynamics: &Dynamics,
    options: &BoundsOptions,
    progress: &mut dyn FnMut(&str, f64),
) -> Bounds {
    let n = model.dof();
    let (graph, derivatives) = derivative_graph(model, dynamics);
    let var_pt = graph.default_assignment();
    let ctx = Ctx {
        graph: &graph,
        model,
        domain: domain_box(model, options.domain),
        var_box: var_pt.iter().map(|&x| Interval::point(x)).collect(),
        var_pt,
        parameters: options
            .parameters
            .iter()
            .map(|p| (p.var.index(), p.lo, p.hi))
            .collect(),
    };
    let mut jobs = jobs(model, dynamics, &derivatives, options);
    // A coordinate that moves no mass zeroes a row and column of the positive
    // semidefinite M(q) of a tree: λmin{M} = 0 exactly, at every q and for every value of
    // the parameters (a massless body has none). No search needed, and none could certify
    // it from below better than with round-off of either sign.
    let massless = !model.massless_coordinates().is_empty();
    const LAMBDA_MIN: usize = 6;
    debug_assert_eq!(jobs[LAMBDA_MIN].name, "tight.lambda_min");
    let lambda_min_exact = massless && !jobs[LAMBDA_MIN].skip;
    if lambda_min_exact {
        jobs[LAMBDA_MIN].skip = true;
    }
    // The trigonometric forms are exact in the coordinates at fixed parameter values;
    // over parameter intervals the graph's enclosures (bisected along the parameters too)
    // are used instead.
    // They also assume the Christoffel form of a symmetric M.
    if options.parameters.is_empty() && model.symmetric_mass && model.explicit_coriolis.is_none() {
        attach_trigonometric_forms(&ctx, dynamics, &mut jobs);
    }
    // The Christoffel derivatives are the most work: start them first.
    // A model without coordinates (every joint fixed) has nothing to bound.
    let mut start_order: Vec<usize> = (0..jobs.len())
        .filter(|&i| n > 0 && !jobs[i].skip)
        .collect();
    start_order.sort_by_key(|&i| std::cmp::Reverse(jobs[i].outputs.len()));
    let total = start_order.len() as f64;
    let threads = std::thread::available_parallelism()
        .map_or(1, |t| t.get())
        .min(start_order.len())
        .max(1);
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut results: Vec<Option<JobResult>> = (0..jobs.len()).map(|_| None).collect();
    std::thread::scope(|scope| {
        let (tx, rx) = std::sync::mpsc::channel();
        for _ in 0..threads {
            let tx = tx.clone();
            let (ctx, jobs, next, start_order) = (&ctx, &jobs, &next, &start_order);
            scope.spawn(move || loop {
                let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(&i) = start_order.get(k) else {
                    break;
                };
                if tx.send((i, ctx.run(&jobs[i], n))).is_err() {
                    break;
                }
            });
        }
        drop(tx);
        let mut done = 0.0;
        for (i, r) in rx {
            done += 1.0;
            progress(jobs[i].name, done / total);
            results[i] = Some(r);
        }
    });
    let mut stats = Vec::with_capacity(jobs.len());
    let mut values = Vec::with_capacity(jobs.len());
    for (k, (job, r)) in jobs.iter().zip(results).enumerate() {
        match r {
            Some((v, s)) => {
                values.push(v);
                stats.push(s);
            }
            None if k == LAMBDA_MIN && lambda_min_exact => {
                values.push(Ok((0.0, 0.0)));
                stats.push(SearchStats {
                    name: job.name.to_string(),
                    boxes: 0,
                    converged: true,
                });
            }
            None if n == 0 => values.push(Err("the model has no coordinates".into())),
            None => values.push(Err(format!(
                "not computed (only the {} constants were asked for)",
                if job.name.starts_with("tight.") {
                    "textbook"
                } else {
                    "tight"
                }
            ))),
        }
    }
    let nf = n as f64;
    let scaled = |r: &Result<(f64, f64), String>, k: f64| match r {
        Ok((c, s)) if k == 1.0 => Value::Certified {
            certified: *c,
            sampled: *s,
        },
        Ok((c, s)) => Value::Certified {
            certified: (Interval::point(*c) * Interval::point(k)).hi,
            sampled: s * k,
        },
        Err(e) => Value::Unbounded(e.clone()),
    };
    let textbook = TextbookBounds {
        beta: scaled(&values[0], nf),
        k_m: scaled(&values[1], nf * nf),
        k_c1: scaled(&values[2], nf * nf),
        k_c2: scaled(&values[3], nf * nf * nf),
        k_g: scaled(&values[4], nf),
    };
    let lambda_max = scaled(&values[5], 1.0);
    // The search's bound, or the configuration-independent one of a tree when that is
    // larger (at the description's values only: over a parameter box Ω the masses and
    // rotational inertias are not fixed).
    let floor = if options.parameters.is_empty() && !lambda_min_exact {
        super::floor::lambda_min_floor(model)
    } else {
        None
    };
    let lambda_min = match (&values[6], floor) {
        // 0 - c rather than -c: an exact zero is +0, not -0.
        (Ok((c, s)), _) => Value::Certified {
            certified: floor.map_or(0.0 - c, |f| f.max(0.0 - c)),
            sampled: 0.0 - s,
        },
        // The search needs every coordinate M depends on to be bounded; the floor holds
        // at every q, and λmin of M at one point of the domain is the value attained.
        (Err(_), Some(f)) => Value::Certified {
            certified: f,
            sampled: lambda_min_at_a_point(&ctx),
        },
        (Err(e), None) => Value::Unbounded(e.clone()),
    };
    let k_m_prime = match (&lambda_max, &lambda_min) {
        // A non-symmetric M: sup‖M(q)‖₂ is its own search.
        _ if !model.symmetric_mass => scaled(&values[12], 1.0),
        (
            Value::Certified {
                certified: c1,
                sampled: s1,
            },
            Value::Certified {
                certified: c2,
                sampled: s2,
            },
        ) => Value::Certified {
            certified: c1.max(-c2),
            sampled: s1.max(-s2),
        },
        (Value::Unbounded(e), _) | (_, Value::Unbounded(e)) => Value::Unbounded(e.clone()),
    };
    let tight = TightBounds {
        lambda_min,
        lambda_max,
        k_m: scaled(&values[9], 1.0),
        k_m_prime,
        k_c1: scaled(&values[10], 1.0),
        k_c2: scaled(&values[11], 1.0),
        k_g: scaled(&values[7], 1.0),
        k_prime: scaled(&values[8], 1.0),
    };
    let residual = if options.qd_max.is_some() || options.qdd_max.is_some() {
        Some(residual_bounds(
            &tight,
            options.qd_max.unwrap_or(0.0),
            options.qdd_max.unwrap_or(0.0),
        ))
    } else {
        None
    };
    progress("done", 1.0);
    Bounds {
        robot: model.name.clone(),
        domain: ctx.domain.clone(),
        parameters: options
            .parameters
            .iter()
            .map(|p| (p.name.clone(), p.lo, p.hi))
            .collect(),
        textbook,
        tight,
        residual,
        stats,
    }
}

/// λmin of M at the middle of the domain box, 0 along a coordinate without limits.
fn lambda_min_at_a_point(ctx: &Ctx) -> f64 {
    let model = ctx.model;
    let n = model.dof();
    let mut vars = ctx.var_pt.clone();
    for (k, d) in ctx.domain.iter().enumerate() {
        vars[model.q[k].index()] = d.map_or(0.0, |(lo, hi)| 0.5 * (lo + hi));
    }
    let m = crate::expr::Evaluator::new(ctx.graph, &model.mass).eval(ctx.graph, &vars);
    super::linalg::sym_eigenvalues(&m, n)
        .into_iter()
        .fold(f64::INFINITY, f64::min)
}
