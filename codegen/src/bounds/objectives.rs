//! The functions the branch-and-bound maximises: entry magnitudes, extreme eigenvalues,
//! vector norms and multilinear operator norms, each over a [`Space`] of coordinates.

use super::affine::AffineEvaluator;
use super::fourier::TrigForms;
use super::interval::{next_down, next_up, Interval, IntervalEvaluator};
use super::linalg;
use super::search::Objective;
use crate::expr::{Evaluator, Graph, NodeId};
use crate::model::{CoordinateKind, Model};
use std::f64::consts::PI;

/// Boxes whose every side is at most this wide are evaluated with affine forms
/// ([`affine`]), wider ones with plain intervals: over wide boxes the forms' remainders
/// swamp their linear parts, and they cost several interval evaluations.
pub(super) const AFFINE_MAX_WIDTH: f64 = 1.0;

/// Trigonometric forms placed in a [`Space`]: where each form coordinate is in the box.
pub(super) struct TrigBox {
    pub(super) forms: TrigForms,
    /// Box dimension of each form coordinate, or its variable index when the outputs do
    /// not depend on it (it is then held at its value).
    pub(super) place: Vec<Result<usize, usize>>,
    pub(super) scratch: Vec<Interval>,
}

impl TrigBox {
    /// `None` when a box coordinate is not a coordinate of the forms.
    pub(super) fn new(forms: &TrigForms, vars: &[usize]) -> Option<TrigBox> {
        if vars.iter().any(|v| !forms.coords().contains(v)) {
            return None;
        }
        let place = forms
            .coords()
            .iter()
            .map(|c| vars.iter().position(|v| v == c).ok_or(*c))
            .collect();
        Some(TrigBox {
            forms: forms.clone(),
            place,
            scratch: Vec::new(),
        })
    }

    pub(super) fn eval_into(
        &mut self,
        b: &[Interval],
        var_box: &[Interval],
        out: &mut Vec<Interval>,
    ) {
        self.scratch.clear();
        for p in &self.place {
            self.scratch.push(match *p {
                Ok(k) => b[k],
                Err(v) => var_box[v],
            });
        }
        self.forms.eval_into(&self.scratch, out);
    }
}

/// An objective with its root boxes, or why the constant is unbounded.
pub(super) type Prepared<'a> = Result<(Box<dyn Objective + 'a>, Vec<Vec<Interval>>), String>;

/// Shared state of one [`compute_bounds`] call.
pub(super) struct Ctx<'a> {
    pub(super) graph: &'a Graph,
    pub(super) model: &'a Model,
    pub(super) domain: Vec<Option<(f64, f64)>>,
    pub(super) var_box: Vec<Interval>,
    pub(super) var_pt: Vec<f64>,
    /// Parameters that range over an interval: `(variable index, lo, hi)`.
    pub(super) parameters: Vec<(usize, f64, f64)>,
}

/// The outputs of one constant over the coordinates they depend on.
pub(super) struct Space<'a> {
    pub(super) graph: &'a Graph,
    /// The box dimensions: the indices of the coordinates the outputs depend on
    /// (ascending), then the variable indices of the ranging parameters they depend on.
    pub(super) dims: Vec<usize>,
    /// The root box over `dims`.
    pub(super) root: Vec<Interval>,
    /// Variable index of each entry of `dims`.
    pub(super) vars: Vec<usize>,
    pub(super) var_box: Vec<Interval>,
    pub(super) var_pt: Vec<f64>,
    pub(super) ieval: IntervalEvaluator,
    pub(super) affine: AffineEvaluator,
    /// Exact trigonometric forms of the outputs, when the model's M (or g) is a
    /// trigonometric polynomial in its coordinates ([`fourier`]).
    pub(super) trig: Option<TrigBox>,
    /// Scratch for a second enclosure.
    pub(super) scratch: Vec<Interval>,
    pub(super) peval: Evaluator,
}

impl<'a> Ctx<'a> {
    /// Prepares `outputs`; `Err` names the unlimited coordinate they depend on.
    pub(super) fn space(
        &self,
        outputs: &[NodeId],
        what: &str,
        trig: Option<&TrigForms>,
    ) -> Result<Space<'a>, String> {
        let reach = self.graph.reachable(outputs);
        let mut dims = Vec::new();
        let mut root = Vec::new();
        let mut vars = Vec::new();
        let mut var_box = self.var_box.clone();
        let mut var_pt = self.var_pt.clone();
        for (i, &qv) in self.model.q.iter().enumerate() {
            let node = self.graph.var_node(qv);
            let depends = reach.get(node.index()).copied().unwrap_or(false);
            let coord = &self.model.coordinates[i];
            match (depends, self.domain[i]) {
                (true, Some((lo, hi))) => {
                    let (lo, hi) = if coord.kind == CoordinateKind::Revolute && hi - lo >= 2.0 * PI
                    {
                        // The f64 value of π is below π: widen to cover the true period.
                        (next_down(lo), next_up(hi))
                    } else {
                        (lo, hi)
                    };
                    dims.push(i);
                    root.push(Interval::new(lo, hi));
                    vars.push(qv.index());
                }
                (true, None) => {
                    return Err(format!(
                        "{what} depends on the {} coordinate `{}`, which has no limits",
                        coord.kind.as_str(),
                        coord.name
                    ))
                }
                (false, d) => {
                    let x = d.map(|(lo, hi)| 0.5 * (lo + hi)).unwrap_or(0.0);
                    var_box[qv.index()] = Interval::point(x);
                    var_pt[qv.index()] = x;
                }
            }
        }
        for &(v, lo, hi) in &self.parameters {
            let node = self.graph.var_node(crate::expr::VarId(v as u32));
            if reach.get(node.index()).copied().unwrap_or(false) {
                dims.push(v);
                root.push(Interval::new(lo, hi));
                vars.push(v);
            }
        }
        Ok(Space {
            graph: self.graph,
            dims,
            root,
            ieval: IntervalEvaluator::new(self.graph, outputs),
            affine: AffineEvaluator::new(self.graph, outputs, &vars),
            trig: trig.and_then(|t| TrigBox::new(t, &vars)),
            scratch: Vec::new(),
            vars,
            var_box,
            var_pt,
            peval: Evaluator::new(self.graph, outputs),
        })
    }
}

impl Space<'_> {
    pub(super) fn eval_box(&mut self, b: &[Interval], out: &mut Vec<Interval>) {
        for (k, &v) in self.vars.iter().enumerate() {
            self.var_box[v] = b[k];
        }
        let narrow = b.iter().all(|x| x.hi - x.lo <= AFFINE_MAX_WIDTH);
        match (&mut self.trig, narrow) {
            (Some(t), false) => t.eval_into(b, &self.var_box, out),
            (Some(t), true) => {
                t.eval_into(b, &self.var_box, out);
                self.affine
                    .eval_into(self.graph, &self.var_box, &mut self.scratch);
                for (x, y) in out.iter_mut().zip(&self.scratch) {
                    let (lo, hi) = (x.lo.max(y.lo), x.hi.min(y.hi));
                    if lo <= hi {
                        *x = Interval { lo, hi };
                    }
                }
            }
            (None, true) => self.affine.eval_into(self.graph, &self.var_box, out),
            (None, false) => self.ieval.eval_into(self.graph, &self.var_box, out),
        }
    }

    pub(super) fn eval_point(&mut self, p: &[f64]) -> Vec<f64> {
        for (k, &v) in self.vars.iter().enumerate() {
            self.var_pt[v] = p[k];
        }
        self.peval.eval(self.graph, &self.var_pt)
    }
}

/// max over outputs of |fᵢ(q)|.
pub(super) struct EntryMax<'a> {
    pub(super) space: Space<'a>,
    pub(super) buf: Vec<Interval>,
}

impl Objective for EntryMax<'_> {
    fn upper(&mut self, b: &[Interval]) -> f64 {
        self.space.eval_box(b, &mut self.buf);
        self.buf.iter().map(|x| x.mag()).fold(0.0, f64::max)
    }
    fn sample(&mut self, p: &[f64]) -> f64 {
        let v = self.space.eval_point(p);
        if v.iter().any(|x| x.is_nan()) {
            return f64::NAN;
        }
        v.iter().map(|x| x.abs()).fold(0.0, f64::max)
    }
}

/// λmax(M(q)) (or −λmin(M(q)) when `min`).
pub(super) struct SymEig<'a> {
    pub(super) space: Space<'a>,
    pub(super) n: usize,
    pub(super) min: bool,
    pub(super) buf: Vec<Interval>,
}

impl Objective for SymEig<'_> {
    fn upper(&mut self, b: &[Interval]) -> f64 {
        self.space.eval_box(b, &mut self.buf);
        if self.min {
            -linalg::sym_lambda_min_interval(&self.buf, self.n)
        } else {
            linalg::sym_lambda_max_interval(&self.buf, self.n)
        }
    }
    fn sample(&mut self, p: &[f64]) -> f64 {
        let m = self.space.eval_point(p);
        if m.iter().any(|x| !x.is_finite()) {
            return f64::NAN;
        }
        let ev = linalg::sym_eigenvalues(&m, self.n);
        if self.min {
            -ev[0]
        } else {
            ev[self.n - 1]
        }
    }
}

/// ‖f(q)‖₂ of a vector.
pub(super) struct VecNorm<'a> {
    pub(super) space: Space<'a>,
    pub(super) buf: Vec<Interval>,
}

impl Objective for VecNorm<'_> {
    fn upper(&mut self, b: &[Interval]) -> f64 {
        self.space.eval_box(b, &mut self.buf);
        linalg::vector_norm_upper(&self.buf)
    }
    fn sample(&mut self, p: &[f64]) -> f64 {
        linalg::vector_norm(&self.space.eval_point(p))
    }
}

/// The operator norm of the multilinear map (x₁,…,x_m, y) ↦ Σ_t (Π_j x_j[t_j]) A_t(q) y
/// with unit vectors x_j ∈ ℝⁿ, y ∈ ℝ^cols; `A_t` are `rows×cols` matrices stored at
/// `(t·rows + r)·cols + c` with `t = Σ_j t_j n^(m−1−j)`. Box layout: the space's
/// coordinates, then `m` blocks of `n` face coordinates.
pub(super) struct Multilinear<'a> {
    pub(super) space: Space<'a>,
    pub(super) n: usize,
    pub(super) m: usize,
    pub(super) rows: usize,
    pub(super) cols: usize,
    pub(super) buf: Vec<Interval>,
}

impl Multilinear<'_> {
    pub(super) fn tuples(&self) -> usize {
        self.n.pow(self.m as u32)
    }

    /// The root boxes: one per face combination.
    pub(super) fn roots(&self) -> Vec<Vec<Interval>> {
        let mut roots = Vec::new();
        for faces in 0..self.tuples() {
            let mut b = self.space.root.clone();
            for j in 0..self.m {
                let f = (faces / self.n.pow((self.m - 1 - j) as u32)) % self.n;
                for k in 0..self.n {
                    b.push(if k == f {
                        Interval::point(1.0)
                    } else {
                        Interval::new(-1.0, 1.0)
                    });
                }
            }
            roots.push(b);
        }
        roots
    }

    pub(super) fn digit(&self, t: usize, j: usize) -> usize {
        (t / self.n.pow((self.m - 1 - j) as u32)) % self.n
    }
}

impl Objective for Multilinear<'_> {
    fn upper(&mut self, b: &[Interval]) -> f64 {
        let d = self.space.dims.len();
        let mut buf = std::mem::take(&mut self.buf);
        self.space.eval_box(&b[..d], &mut buf);
        let mags: Vec<f64> = buf.iter().map(|x| x.mag()).collect();
        let crude = linalg::norm2_upper_abs(&mags, 1, mags.len());
        let (rows, cols) = (self.rows, self.cols);
        let mut s = vec![Interval::point(0.0); rows * cols];
        for t in 0..self.tuples() {
            let mut w = Interval::point(1.0);
            for j in 0..self.m {
                w = w * b[d + j * self.n + self.digit(t, j)];
            }
            for e in 0..rows * cols {
                s[e] = s[e] + w * buf[t * rows * cols + e];
            }
        }
        self.buf = buf;
        let sigma = linalg::sigma_max_interval(&s, rows, cols);
        let mut denom = 1.0f64;
        for j in 0..self.m {
            let u = &b[d + j * self.n..d + (j + 1) * self.n];
            denom = next_down(denom * linalg::vector_norm_lower(u)).max(0.0);
        }
        let fine = if denom > 0.0 {
            (Interval::point(sigma) / Interval::point(denom)).hi
        } else {
            sigma
        };
        fine.min(crude)
    }

    fn coordinate_dims(&self) -> usize {
        self.space.dims.len()
    }

    fn sample(&mut self, p: &[f64]) -> f64 {
        let d = self.space.dims.len();
        let a = self.space.eval_point(&p[..d]);
        let (rows, cols) = (self.rows, self.cols);
        let mut xs = Vec::with_capacity(self.m);
        for j in 0..self.m {
            let u = &p[d + j * self.n..d + (j + 1) * self.n];
            let nu = linalg::vector_norm(u);
            xs.push(u.iter().map(|x| x / nu).collect::<Vec<f64>>());
        }
        let mut s = vec![0.0; rows * cols];
        for t in 0..self.tuples() {
            let mut w = 1.0;
            for (j, x) in xs.iter().enumerate() {
                w *= x[self.digit(t, j)];
            }
            for e in 0..rows * cols {
                s[e] += w * a[t * rows * cols + e];
            }
        }
        if s.iter().any(|x| !x.is_finite()) {
            return f64::NAN;
        }
        linalg::sigma_max(&s, rows, cols)
    }
}
