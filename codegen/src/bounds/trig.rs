//! Exact trigonometric forms of every searched quantity, derived from those of M and g.

use super::fourier::{TrigForms, TrigPoly};
use super::objectives::Ctx;
use super::table::Job;
use crate::expr::NodeId;
use crate::model::Dynamics;

/// Work limit (interval operations: grid evaluations plus the transform) for building the
/// trigonometric forms of M and of g ([`fourier`]); larger models use the graph.
pub(super) const TRIG_MAX_WORK: usize = 200_000_000;

/// A quantity as `Σ coefficient·∂^α X_ij` over base outputs `X_ij` (`j = n` for a
/// vector), α a list of coordinates.
pub(super) type Parts = Vec<(f64, usize, usize, Vec<usize>)>;

/// Trigonometric forms of every searched quantity, derived from those of M and g: the
/// derivatives and the Christoffel combinations are exact operations on coefficients.
pub(super) struct Derived<'a> {
    pub(super) base: &'a TrigForms,
    pub(super) n: usize,
    pub(super) q: Vec<usize>,
    pub(super) cache: std::collections::BTreeMap<(usize, usize, Vec<usize>), TrigPoly>,
}

impl Derived<'_> {
    /// ∂^α of base output `i·n + j` (`j = n` for a vector), α a list of coordinates.
    pub(super) fn get(&mut self, i: usize, j: usize, alpha: &[usize]) -> TrigPoly {
        let (i, j) = if j < self.n && j < i { (j, i) } else { (i, j) };
        let mut alpha = alpha.to_vec();
        alpha.sort_unstable();
        let key = (i, j, alpha.clone());
        if let Some(p) = self.cache.get(&key) {
            return p.clone();
        }
        let p = match alpha.split_last() {
            None => self
                .base
                .poly(if j < self.n { i * self.n + j } else { i })
                .clone(),
            Some((&l, rest)) => {
                let inner = self.get(i, j, rest);
                self.base.derivative(&inner, self.q[l])
            }
        };
        self.cache.insert(key, p.clone());
        p
    }

    /// Forms of outputs given as `key ↦ Σ coefficient·∂^α M_ij`; equal keys share a
    /// polynomial.
    pub(super) fn forms<K: Ord + Clone>(&mut self, outputs: &[(K, Parts)]) -> TrigForms {
        let mut index = std::collections::BTreeMap::new();
        let mut polys = Vec::new();
        let mut map = Vec::with_capacity(outputs.len());
        for (key, parts) in outputs {
            let at = match index.get(key) {
                Some(&at) => at,
                None => {
                    let ps: Vec<(f64, TrigPoly)> = parts
                        .iter()
                        .map(|(k, i, j, a)| (*k, self.get(*i, *j, a)))
                        .collect();
                    let refs: Vec<(f64, &TrigPoly)> = ps.iter().map(|(k, p)| (*k, p)).collect();
                    polys.push(TrigPoly::lincomb(&refs));
                    index.insert(key.clone(), polys.len() - 1);
                    polys.len() - 1
                }
            };
            map.push(at);
        }
        self.base.with_outputs(polys, map)
    }
}

/// Gives every job the trigonometric forms of its outputs when M (for the inertial
/// constants) or g (for kg, k') is a trigonometric polynomial in its coordinates. The
/// jobs are in the order of the tables (see `compute_bounds_with_progress`).
pub(super) fn attach_trigonometric_forms(ctx: &Ctx<'_>, dynamics: &Dynamics, jobs: &mut [Job]) {
    let model = ctx.model;
    let n = model.dof();
    let coords_of = |outputs: &[NodeId]| -> Vec<usize> {
        let reach = ctx.graph.reachable(outputs);
        model
            .q
            .iter()
            .filter(|&&v| {
                let node = ctx.graph.var_node(v);
                reach.get(node.index()).copied().unwrap_or(false)
            })
            .map(|v| v.index())
            .collect()
    };
    let q: Vec<usize> = model.q.iter().map(|v| v.index()).collect();
    let build = |outputs: &[NodeId]| {
        TrigForms::new(
            ctx.graph,
            outputs,
            &coords_of(outputs),
            &ctx.var_box,
            TRIG_MAX_WORK,
        )
    };
    if let Some(m) = build(&model.mass) {
        let mut d = Derived {
            base: &m,
            n,
            q: q.clone(),
            cache: Default::default(),
        };
        let chris = |i: usize, j: usize, k: usize, extra: &[usize]| -> Parts {
            let with = |c: usize| {
                let mut a = vec![c];
                a.extend_from_slice(extra);
                a
            };
            vec![
                (0.5, k, j, with(i)),
                (0.5, k, i, with(j)),
                (-0.5, i, j, with(k)),
            ]
        };
        let mut dmass = Vec::new();
        let mut christoffel = Vec::new();
        let mut dchris = Vec::new();
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    dmass.push(((i.min(j), i.max(j), k, n), vec![(1.0, i, j, vec![k])]));
                    christoffel.push(((i.min(j), i.max(j), k, n), chris(i, j, k, &[])));
                    for l in 0..n {
                        dchris.push(((i.min(j), i.max(j), k, l), chris(i, j, k, &[l])));
                    }
                }
            }
        }
        let mut dm_slices = Vec::new();
        let mut c_slices = Vec::new();
        for a in 0..n {
            for b in 0..n {
                for c in 0..n {
                    // dm_slices: (k, i, j) ↦ ∂Mᵢⱼ/∂qₖ; c_slices: (i, k, j) ↦ cᵢⱼₖ.
                    dm_slices.push(dmass[(b * n + c) * n + a].clone());
                    c_slices.push(christoffel[(a * n + c) * n + b].clone());
                }
            }
        }
        let mut dc_slices = Vec::new();
        for l in 0..n {
            for i in 0..n {
                for k in 0..n {
                    for j in 0..n {
                        dc_slices.push(dchris[((i * n + j) * n + k) * n + l].clone());
                    }
                }
            }
        }
        for job in jobs.iter_mut().filter(|j| !j.skip) {
            job.trig = match job.name {
                "textbook.beta" | "tight.lambda_max" | "tight.lambda_min" => Some(m.clone()),
                "textbook.kM" => Some(d.forms(&dmass)),
                "textbook.kC1" => Some(d.forms(&christoffel)),
                "textbook.kC2" => Some(d.forms(&dchris)),
                "tight.kM" => Some(d.forms(&dm_slices)),
                "tight.kC1" => Some(d.forms(&c_slices)),
                "tight.kC2" => Some(d.forms(&dc_slices)),
                _ => job.trig.take(),
            };
        }
    }
    if let Some(g) = build(&dynamics.gravity) {
        let mut d = Derived {
            base: &g,
            n,
            q,
            cache: Default::default(),
        };
        let mut dgrav = Vec::new();
        for i in 0..n {
            for j in 0..n {
                dgrav.push(((i, j), vec![(1.0, i, n, vec![j])]));
            }
        }
        for job in jobs.iter_mut().filter(|j| !j.skip) {
            if job.name == "textbook.kg" || job.name == "tight.kg" {
                job.trig = Some(d.forms(&dgrav));
            } else if job.name == "tight.k_prime" {
                job.trig = Some(g.clone());
            }
        }
    }
}
