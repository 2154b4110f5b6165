//! First-order affine enclosures of the expression graph over a box.
//!
//! Interval arithmetic forgets that two quantities depend on the same coordinate, so a
//! chain of rotations evaluated over a box grows its enclosure with every link. An
//! affine form keeps that dependency to first order: a value is
//! `x₀ + Σₖ xₖ εₖ + e·δ` with one noise symbol `εₖ ∈ [−1, 1]` per box dimension
//! (`qₖ = midₖ + radₖ εₖ`) and a non-negative error `e` that collects everything
//! nonlinear and every rounding error (`δ ∈ [−1, 1]`, different for every node). Linear
//! operations are exact on the coefficients, a product adds the bound of its quadratic
//! part to the error, and `sin`, `cos`, `√` and negative powers are replaced by their
//! tangent at the centre with a Lagrange remainder bounded by interval arithmetic.
//!
//! Each node also carries an ordinary interval, computed from its children's intervals
//! and intersected with the range of its affine form; nonlinear functions use it, a form
//! wider than its interval is replaced by the interval, and the outputs are the
//! intersections. The enclosures are therefore never wider than those of
//! [`super::IntervalEvaluator`] and shrink quadratically, not linearly, with the box.
//!
//! Rounding: Rust has no directed rounding, so every coefficient is computed in
//! round-to-nearest and its error bounded by `(m + 2)·ε·Σ|terms|` (ε the machine
//! epsilon, `m` the number of terms summed), added to the error; sums of error terms
//! are enlarged by the factor `1 + 10⁻¹²` and a tiny absolute amount that covers
//! underflow. Function values at the centre come from the outward-rounded
//! [`Interval`] operations.

use super::interval::{next_down, next_up, Interval};
use crate::expr::{Graph, Node, NodeId};

/// Relative rounding error of one floating-point operation, with margin.
const EPS: f64 = f64::EPSILON;
/// Absolute slack added to every error term: covers underflow of products.
const TINY: f64 = 1e-300;
/// A form this many times wider than its interval is replaced by the interval.
const REPLACE: f64 = 2.0;

/// Encloses `s`, a sum of non-negative terms computed in round-to-nearest.
fn grow(s: f64) -> f64 {
    next_up(s * (1.0 + 1e-12) + TINY)
}

/// Evaluates fixed outputs of a graph over boxes with affine forms; see the module
/// documentation.
#[derive(Clone, Debug)]
pub struct AffineEvaluator {
    order: Vec<NodeId>,
    outputs: Vec<NodeId>,
    /// Graph variable index of each noise symbol.
    noise: Vec<usize>,
    /// Position of each node in `order` (`u32::MAX` when not evaluated).
    slot: Vec<u32>,
    centre: Vec<f64>,
    coef: Vec<f64>,
    err: Vec<f64>,
    range: Vec<Interval>,
    /// Work forms, reused so that an evaluation does not allocate.
    work: [Form; 4],
}

/// An affine form `centre + Σ coef[k]·εₖ + err·δ`.
#[derive(Clone, Debug, Default)]
struct Form {
    /// The centre.
    centre: f64,
    /// One coefficient per noise symbol.
    coef: Vec<f64>,
    /// The non-negative error.
    err: f64,
}

impl Form {
    /// The constant `x` over `d` noise symbols.
    fn constant(x: f64, d: usize) -> Form {
        Form {
            centre: x,
            coef: vec![0.0; d],
            err: 0.0,
        }
    }

    fn set_constant(&mut self, x: f64) {
        self.centre = x;
        self.coef.iter_mut().for_each(|c| *c = 0.0);
        self.err = 0.0;
    }

    /// Sets the form to `mid + rad·εₖ` of an interval: the coordinate with noise
    /// symbol `k`.
    fn set_noise(&mut self, x: Interval, k: usize) {
        self.set_interval(x);
        if self.err.is_finite() {
            self.coef[k] = self.err;
            self.err = 0.0;
        }
    }

    /// Sets the form to `mid + rad·δ` of an interval (infinite error when unbounded).
    fn set_interval(&mut self, x: Interval) {
        self.coef.iter_mut().for_each(|c| *c = 0.0);
        if !x.is_bounded() {
            self.centre = 0.0;
            self.err = f64::INFINITY;
            return;
        }
        let m = x.mid();
        self.centre = m;
        self.err = next_up(x.hi - m).max(next_up(m - x.lo)).max(0.0);
    }

    /// Σ|coefficients| + error, rounded up.
    fn radius(&self) -> f64 {
        let s: f64 = self.coef.iter().map(|c| c.abs()).sum::<f64>() + self.err;
        grow(s)
    }

    fn is_finite(&self) -> bool {
        self.centre.is_finite() && self.err.is_finite() && self.coef.iter().all(|c| c.is_finite())
    }

    /// An enclosure of the form's values.
    fn range(&self) -> Interval {
        if !self.is_finite() {
            return Interval::ENTIRE;
        }
        let r = self.radius();
        Interval::new(next_down(self.centre - r), next_up(self.centre + r))
    }

    /// Adds `k·x` to the form; returns the magnitude of the products and partial sums
    /// it rounded, for [`Form::close_sum`].
    fn add_scaled(&mut self, k: f64, x: &Form) -> f64 {
        self.centre += k * x.centre;
        let mut abs = (k * x.centre).abs() + self.centre.abs();
        for (c, &xc) in self.coef.iter_mut().zip(&x.coef) {
            let v = k * xc;
            *c += v;
            abs += v.abs() + c.abs();
        }
        self.err += k.abs() * x.err;
        abs
    }

    /// Widens the error by the rounding of sums whose terms added up to `abs` in
    /// magnitude over `m` additions.
    fn close_sum(&mut self, abs: f64, m: usize) {
        self.err = grow(self.err + 2.0 * (m as f64 + 2.0) * EPS * (abs + self.centre.abs()));
    }

    /// `out = self·o`.
    fn mul_into(&self, o: &Form, out: &mut Form) {
        let rx: f64 = self.coef.iter().map(|c| c.abs()).sum::<f64>() + self.err;
        let ry: f64 = o.coef.iter().map(|c| c.abs()).sum::<f64>() + o.err;
        let (x0, y0) = (self.centre, o.centre);
        let mut diag = 0.0;
        let mut diag_abs = 0.0;
        let mut lin_abs = 0.0;
        for ((z, &a), &b) in out.coef.iter_mut().zip(&self.coef).zip(&o.coef) {
            let (p, q) = (x0 * b, y0 * a);
            *z = p + q;
            lin_abs += p.abs() + q.abs();
            diag += a * b;
            diag_abs += (a * b).abs();
        }
        // (Σaₖεₖ + eₓδ)(Σbₖεₖ + e_yδ'): the diagonal Σaₖbₖεₖ² lies in ½Σaₖbₖ ± ½Σ|aₖbₖ|,
        // the rest is bounded by rx·ry − Σ|aₖbₖ|.
        let quad = rx * ry;
        let off = (quad - diag_abs).max(0.0);
        let cross = x0.abs() * o.err + y0.abs() * self.err;
        let d = self.coef.len() as f64;
        let rounding = (d + 4.0) * EPS * ((x0 * y0).abs() + diag_abs + lin_abs + quad + cross);
        out.centre = x0 * y0 + 0.5 * diag;
        out.err = grow(cross + 0.5 * diag_abs + off + rounding);
    }

    /// `out = f(self)` from enclosures of `f(x₀)`, `f'(x₀)` and `f''` over the form's
    /// range (the tangent at the centre with its Lagrange remainder).
    fn tangent_into(&self, f0: Interval, f1: Interval, f2: Interval, out: &mut Form) {
        if !(f0.is_bounded() && f1.is_bounded() && f2.is_bounded()) {
            out.set_interval(Interval::ENTIRE);
            return;
        }
        let r = self.radius();
        let s = f1.mid();
        let e1 = next_up(f1.hi - s).max(next_up(s - f1.lo)).max(0.0);
        let c0 = f0.mid();
        let e0 = next_up(f0.hi - c0).max(next_up(c0 - f0.lo)).max(0.0);
        let mut lin_abs = 0.0;
        for (z, &x) in out.coef.iter_mut().zip(&self.coef) {
            *z = s * x;
            lin_abs += z.abs();
        }
        out.centre = c0;
        out.err =
            grow(e0 + e1 * r + s.abs() * self.err + 0.5 * f2.mag() * r * r + 2.0 * EPS * lin_abs);
    }

    /// `out = selfᵉ` for a form whose values lie in `r`; `tmp` is scratch.
    fn powi_into(&self, r: Interval, e: i32, out: &mut Form, tmp: &mut Form) {
        match e {
            1 => out.clone_from(self),
            e if e >= 2 => {
                self.mul_into(self, out);
                for _ in 2..e {
                    out.mul_into(self, tmp);
                    std::mem::swap(out, tmp);
                }
            }
            e => {
                let span = self.range();
                if span.contains_zero() || !span.is_bounded() {
                    out.set_interval(r.powi(e));
                    return;
                }
                let c = Interval::point(self.centre);
                let f0 = c.powi(e);
                let f1 = c.powi(e - 1).scale(e as f64);
                let f2 = span.powi(e - 2).scale((e as f64) * (e as f64 - 1.0));
                self.tangent_into(f0, f1, f2, out);
            }
        }
    }
}

impl AffineEvaluator {
    /// Prepares evaluation of `outputs` with one noise symbol per entry of `noise` (a
    /// graph variable index).
    pub fn new(graph: &Graph, outputs: &[NodeId], noise: &[usize]) -> AffineEvaluator {
        let seen = graph.reachable(outputs);
        let order: Vec<NodeId> = (0..seen.len())
            .filter(|&i| seen[i])
            .map(|i| NodeId(i as u32))
            .collect();
        let mut slot = vec![u32::MAX; seen.len()];
        for (p, n) in order.iter().enumerate() {
            slot[n.index()] = p as u32;
        }
        let d = noise.len();
        let len = order.len();
        let f = Form::constant(0.0, d);
        AffineEvaluator {
            order,
            outputs: outputs.to_vec(),
            noise: noise.to_vec(),
            slot,
            centre: vec![0.0; len],
            coef: vec![0.0; len * d],
            err: vec![0.0; len],
            range: vec![Interval::point(0.0); len],
            work: [f.clone(), f.clone(), f.clone(), f],
        }
    }

    fn load(&self, n: NodeId, into: &mut Form) {
        let d = self.noise.len();
        let p = self.slot[n.index()] as usize;
        into.centre = self.centre[p];
        into.err = self.err[p];
        into.coef.copy_from_slice(&self.coef[p * d..(p + 1) * d]);
    }

    fn range_of(&self, n: NodeId) -> Interval {
        self.range[self.slot[n.index()] as usize]
    }

    /// Enclosures of the outputs when variable `i` ranges over `vars[i]`; the noise
    /// variables' intervals must be bounded.
    pub fn eval_into(&mut self, graph: &Graph, vars: &[Interval], out: &mut Vec<Interval>) {
        let [mut a, mut b, mut c, mut t] = std::mem::take(&mut self.work);
        for p in 0..self.order.len() {
            let n = self.order[p];
            let ia = match graph.node(n) {
                Node::Const(k) => {
                    a.set_constant(k.get());
                    Interval::point(k.get())
                }
                Node::Var(v) => {
                    let x = vars[v.index()];
                    match self.noise.iter().position(|&k| k == v.index()) {
                        Some(k) => a.set_noise(x, k),
                        None => a.set_interval(x),
                    }
                    x
                }
                Node::Add(k0, ts) => {
                    a.set_constant(k0.get());
                    let mut abs = 0.0;
                    let mut ia = Interval::point(k0.get());
                    for &(term, k) in ts.iter() {
                        self.load(term, &mut b);
                        abs += a.add_scaled(k.get(), &b);
                        ia = ia + self.range_of(term).scale(k.get());
                    }
                    a.close_sum(abs, ts.len());
                    ia
                }
                Node::Mul(fs) => {
                    let mut ia = Interval::point(1.0);
                    for (i, &(base, e)) in fs.iter().enumerate() {
                        self.load(base, &mut b);
                        let rb = self.range_of(base);
                        ia = ia * rb.powi(e);
                        b.powi_into(rb, e, &mut c, &mut t);
                        if i == 0 {
                            std::mem::swap(&mut a, &mut c);
                        } else {
                            a.mul_into(&c, &mut t);
                            std::mem::swap(&mut a, &mut t);
                        }
                    }
                    ia
                }
                Node::Sin(x) | Node::Cos(x) | Node::Sqrt(x) => {
                    self.load(*x, &mut b);
                    let rx = self.range_of(*x);
                    let centre = Interval::point(b.centre);
                    let span = b.range();
                    match graph.node(n) {
                        Node::Sin(_) => {
                            b.tangent_into(centre.sin(), centre.cos(), -span.sin(), &mut a);
                            rx.sin()
                        }
                        Node::Cos(_) => {
                            b.tangent_into(centre.cos(), -centre.sin(), -span.cos(), &mut a);
                            rx.cos()
                        }
                        _ => {
                            if span.lo > 0.0 {
                                let r0 = centre.sqrt();
                                let f1 = r0.scale(2.0).recip();
                                let f2 = (span.sqrt() * span).scale(-4.0).recip();
                                b.tangent_into(r0, f1, f2, &mut a);
                            } else {
                                a.set_interval(Interval::ENTIRE);
                            }
                            rx.sqrt()
                        }
                    }
                }
            };
            self.store(p, &mut a, ia);
        }
        self.work = [a, b, c, t];
        out.clear();
        for &o in &self.outputs {
            out.push(self.range[self.slot[o.index()] as usize]);
        }
    }

    /// Stores a node's form and interval: the interval is intersected with the form's
    /// range, and a form much wider than the interval (or not finite) is replaced by it.
    fn store(&mut self, p: usize, form: &mut Form, ia: Interval) {
        let d = self.noise.len();
        let ar = form.range();
        let lo = ia.lo.max(ar.lo);
        let hi = ia.hi.min(ar.hi);
        let range = if lo <= hi { Interval { lo, hi } } else { ia };
        if !form.is_finite() || (range.is_bounded() && ar.width() > REPLACE * ia.width()) {
            form.set_interval(range);
        }
        self.centre[p] = form.centre;
        self.err[p] = form.err;
        self.coef[p * d..(p + 1) * d].copy_from_slice(&form.coef);
        self.range[p] = range;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::{Evaluator, Graph, VarKind};

    /// A splitmix64 generator for deterministic test points.
    fn uniform(state: &mut u64) -> f64 {
        *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn encloses_and_beats_intervals_on_a_rotation_chain() {
        // Entries of R(a)·R(b)·R(c) (planar rotations), and x·(1 − x) with a square root.
        let mut g = Graph::new();
        let (a, na) = g.add_var("a", VarKind::Coordinate(0), None);
        let (b, nb) = g.add_var("b", VarKind::Coordinate(1), None);
        let (c, nc) = g.add_var("c", VarKind::Coordinate(2), None);
        let rot = |g: &mut Graph, t: NodeId| {
            let (c, s) = (g.cos(t), g.sin(t));
            let ms = g.neg(s);
            [c, ms, s, c]
        };
        let mul2 = |g: &mut Graph, x: [NodeId; 4], y: [NodeId; 4]| {
            let mut r = [x[0]; 4];
            for i in 0..2 {
                for j in 0..2 {
                    let p = g.mul(x[2 * i], y[j]);
                    let q = g.mul(x[2 * i + 1], y[2 + j]);
                    r[2 * i + j] = g.add(p, q);
                }
            }
            r
        };
        let (ra, rb, rc) = (rot(&mut g, na), rot(&mut g, nb), rot(&mut g, nc));
        let ab = mul2(&mut g, ra, rb);
        let abc = mul2(&mut g, ab, rc);
        let one = g.constant(1.0);
        let omx = g.sub(one, na);
        let prod = g.mul(na, omx);
        let sq = g.mul(nb, nb);
        let half = g.constant(0.5);
        let shifted = g.add(sq, half);
        let root = g.sqrt(shifted);
        let inv = g.powi(shifted, -1);
        let outputs = [abc[0], abc[1], abc[2], abc[3], prod, root, inv];
        let noise = [a.index(), b.index(), c.index()];
        let mut af = AffineEvaluator::new(&g, &outputs, &noise);
        let mut ia = super::super::IntervalEvaluator::new(&g, &outputs);
        let mut pe = Evaluator::new(&g, &outputs);
        let mut state = 7u64;
        let mut narrower = 0;
        let mut out = Vec::new();
        for trial in 0..400 {
            let w = if trial % 2 == 0 {
                0.01 + 0.09 * uniform(&mut state)
            } else {
                2.0 * uniform(&mut state)
            };
            let mut bx = Vec::new();
            for _ in 0..3 {
                let lo = -3.0 + 6.0 * uniform(&mut state);
                bx.push(Interval::new(lo, lo + w));
            }
            af.eval_into(&g, &bx, &mut out);
            let iv = ia.eval(&g, &bx);
            for (x, y) in out.iter().zip(&iv) {
                assert!(x.lo >= y.lo && x.hi <= y.hi, "never wider than intervals");
            }
            if out[0].width() < 0.5 * iv[0].width() {
                narrower += 1;
            }
            for _ in 0..20 {
                let p: Vec<f64> = bx
                    .iter()
                    .map(|x| x.lo + (x.hi - x.lo) * uniform(&mut state))
                    .collect();
                let v = pe.eval(&g, &p);
                for (k, (&v, e)) in v.iter().zip(&out).enumerate() {
                    assert!(e.contains(v), "trial {trial} output {k}: {v} not in {e:?}");
                }
            }
        }
        assert!(
            narrower > 40,
            "affine forms are narrower on {narrower} boxes"
        );
    }
}
