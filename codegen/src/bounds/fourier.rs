//! Exact trigonometric-polynomial forms of graph outputs, for enclosures over wide boxes.
//!
//! The dynamics of a chain of revolute joints depend on each joint angle only through
//! `cos qₖ` and `sin qₖ`, and only to a low power: M(q) of a serial arm is a
//! trigonometric polynomial of degree at most 2 in every angle. Such a function is
//! `f(q) = Σ_m a_m Π_k φ_{m_k}(q_k)` with `φ₀ = 1`, `φ_{2h−1} = cos hq`, `φ_{2h} = sin hq`,
//! and its coefficients are recovered exactly from its values on a grid of `2Dₖ + 1`
//! equispaced angles per coordinate (`Dₖ` the degree in `qₖ`).
//!
//! Over a box every term is a product of functions of different coordinates, so its
//! range is the product of one-dimensional ranges, exactly; only the sum loses the
//! correlation between terms. Over a full period that gives `Σ|a_m|`, a few times the
//! supremum for a 7-joint arm, where interval arithmetic on the graph is off by more than
//! an order of magnitude, and a term costs a handful of multiplications.
//!
//! Certification: the degrees are proven by a pass over the graph ([`degrees`]: a
//! coordinate may only appear in `sin`/`cos` of an integer combination of coordinates,
//! and products add degrees), the grid values are enclosed by interval evaluation at
//! enclosures of the grid angles, and the discrete transform is done in interval
//! arithmetic, so each coefficient is an interval containing the exact one. Coefficients
//! whose magnitude is negligible are folded into one slack term per output (`|φ| ≤ 1`).

use super::interval::{Interval, IntervalEvaluator};
use crate::expr::{Graph, Node, NodeId};
use std::f64::consts::PI;

/// Degree bound per coordinate of a node, or why it is not a trigonometric polynomial.
#[derive(Clone, Debug, PartialEq)]
enum Shape {
    /// A trigonometric polynomial with these degrees (all zero: constant in the coordinates).
    Poly(Vec<u32>),
    /// `Σ cₖ qₖ + constant` with at least one `cₖ ≠ 0` (only valid inside `sin`/`cos`).
    Affine(Vec<f64>),
    /// Anything else.
    Other,
}

/// Largest harmonic accepted in a `sin`/`cos` argument.
const MAX_HARMONIC: f64 = 8.0;

/// The degree of each output in each coordinate (`coords[k]` is a graph variable index),
/// or `None` when some output is not a trigonometric polynomial in them.
pub fn degrees(graph: &Graph, outputs: &[NodeId], coords: &[usize]) -> Option<Vec<Vec<u32>>> {
    let d = coords.len();
    let reach = graph.reachable(outputs);
    let mut shape: Vec<Shape> = vec![Shape::Other; reach.len()];
    let zero = || vec![0u32; d];
    for i in 0..reach.len() {
        if !reach[i] {
            continue;
        }
        let s = match graph.node(NodeId(i as u32)) {
            Node::Const(_) => Shape::Poly(zero()),
            Node::Var(v) => match coords.iter().position(|&c| c == v.index()) {
                Some(k) => {
                    let mut c = vec![0.0; d];
                    c[k] = 1.0;
                    Shape::Affine(c)
                }
                None => Shape::Poly(zero()),
            },
            Node::Add(_, ts) => {
                let mut poly = Some(zero());
                let mut affine = Some(vec![0.0; d]);
                for &(t, k) in ts.iter() {
                    match &shape[t.index()] {
                        Shape::Poly(p) => {
                            if let Some(acc) = poly.as_mut() {
                                for (a, &b) in acc.iter_mut().zip(p) {
                                    *a = (*a).max(b);
                                }
                            }
                            if p.iter().any(|&x| x > 0) {
                                affine = None;
                            }
                        }
                        Shape::Affine(c) => {
                            poly = None;
                            if let Some(acc) = affine.as_mut() {
                                for (a, &b) in acc.iter_mut().zip(c) {
                                    *a += k.get() * b;
                                }
                            }
                        }
                        Shape::Other => {
                            poly = None;
                            affine = None;
                        }
                    }
                }
                match (poly, affine) {
                    (Some(p), _) => Shape::Poly(p),
                    (None, Some(c)) if c.iter().any(|&x| x != 0.0) => Shape::Affine(c),
                    (None, Some(_)) => Shape::Poly(zero()),
                    _ => Shape::Other,
                }
            }
            Node::Mul(fs) => {
                let mut acc = Some(zero());
                for &(b, e) in fs.iter() {
                    match (&shape[b.index()], acc.as_mut()) {
                        (Shape::Poly(p), Some(a)) if p.iter().all(|&x| x == 0) => {
                            let _ = a;
                        }
                        (Shape::Poly(p), Some(a)) if e > 0 => {
                            for (x, &y) in a.iter_mut().zip(p) {
                                *x = x.saturating_add(y.saturating_mul(e as u32));
                            }
                        }
                        _ => acc = None,
                    }
                }
                acc.map_or(Shape::Other, Shape::Poly)
            }
            Node::Sin(a) | Node::Cos(a) => match &shape[a.index()] {
                Shape::Poly(p) if p.iter().all(|&x| x == 0) => Shape::Poly(zero()),
                Shape::Affine(c) => {
                    let ok = c.iter().all(|&x| x.abs() <= MAX_HARMONIC && x == x.round());
                    if ok {
                        Shape::Poly(c.iter().map(|x| x.abs() as u32).collect())
                    } else {
                        Shape::Other
                    }
                }
                _ => Shape::Other,
            },
            Node::Sqrt(a) => match &shape[a.index()] {
                Shape::Poly(p) if p.iter().all(|&x| x == 0) => Shape::Poly(zero()),
                _ => Shape::Other,
            },
        };
        shape[i] = s;
    }
    outputs
        .iter()
        .map(|o| match &shape[o.index()] {
            Shape::Poly(p) => Some(p.clone()),
            Shape::Affine(_) | Shape::Other => None,
        })
        .collect()
}

/// Most coordinates a trigonometric form may have.
pub const MAX_DIMS: usize = 8;

/// The basis function index of each coordinate of one term.
type Code = [u8; MAX_DIMS];

/// One trigonometric polynomial: terms sorted by code, and the bound of folded
/// negligible terms.
#[derive(Clone, Debug, Default)]
pub struct TrigPoly {
    terms: Vec<(Interval, Code)>,
    slack: f64,
}

impl TrigPoly {
    /// The number of terms.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// Whether the polynomial has no terms (it is then within ±slack of zero).
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// Σ kᵢ·pᵢ, exactly on the coefficients (in interval arithmetic).
    pub fn lincomb(items: &[(f64, &TrigPoly)]) -> TrigPoly {
        let mut all: Vec<(Interval, Code)> = Vec::new();
        let mut slack = Interval::point(0.0);
        for &(k, p) in items {
            for &(a, c) in &p.terms {
                all.push((a.scale(k), c));
            }
            slack = slack + Interval::point(p.slack) * Interval::point(k.abs());
        }
        TrigPoly {
            terms: merge(all),
            slack: slack.hi,
        }
    }
}

/// The harmonic `h` of basis index `j` (`cos hq` for odd `j`, `sin hq` for even `j > 0`).
fn harmonic(j: usize) -> f64 {
    j.div_ceil(2) as f64
}

/// Sorts terms by code and adds the coefficients of equal codes.
fn merge(mut all: Vec<(Interval, Code)>) -> Vec<(Interval, Code)> {
    all.sort_by_key(|a| a.1);
    let mut out: Vec<(Interval, Code)> = Vec::with_capacity(all.len());
    for (a, c) in all {
        match out.last_mut() {
            Some((b, d)) if *d == c => *b = *b + a,
            _ => out.push((a, c)),
        }
    }
    out
}

/// Trigonometric forms of a list of outputs over the same coordinates.
#[derive(Clone, Debug)]
pub struct TrigForms {
    /// Graph variable index of each coordinate.
    coords: Vec<usize>,
    /// Grid size (`2Dₖ + 1`) per coordinate: basis indices are below it.
    sizes: Vec<usize>,
    /// The distinct polynomials.
    polys: Vec<TrigPoly>,
    /// The polynomial of each output.
    map: Vec<usize>,
    /// Scratch: basis ranges per coordinate.
    table: Vec<Vec<Interval>>,
    /// Scratch: enclosures of the distinct polynomials.
    values: Vec<Interval>,
}

/// Relative size below which a coefficient is folded into the slack.
const NEGLIGIBLE: f64 = 1e-10;

impl TrigForms {
    /// Builds the forms of `outputs` in the coordinates `coords` (graph variable indices;
    /// the other variables take their values in `vars`), or `None` when an output is not a
    /// trigonometric polynomial in them, there are more than [`MAX_DIMS`] coordinates, or
    /// the grid would take more than `max_work` interval operations.
    pub fn new(
        graph: &Graph,
        outputs: &[NodeId],
        coords: &[usize],
        vars: &[Interval],
        max_work: usize,
    ) -> Option<TrigForms> {
        if coords.len() > MAX_DIMS {
            return None;
        }
        // Repeated outputs (the two halves of a symmetric matrix) are built once.
        let mut unique: Vec<NodeId> = outputs.to_vec();
        unique.sort();
        unique.dedup();
        let map: Vec<usize> = outputs
            .iter()
            .map(|o| unique.binary_search(o).expect("listed"))
            .collect();
        let (sizes, polys) = build(graph, &unique, coords, vars, max_work)?;
        Some(TrigForms::from_parts(coords.to_vec(), sizes, polys, map))
    }

    fn from_parts(
        coords: Vec<usize>,
        sizes: Vec<usize>,
        polys: Vec<TrigPoly>,
        map: Vec<usize>,
    ) -> TrigForms {
        let table = sizes
            .iter()
            .map(|&s| vec![Interval::point(0.0); s])
            .collect();
        TrigForms {
            coords,
            sizes,
            polys,
            map,
            table,
            values: Vec::new(),
        }
    }

    /// Forms of other outputs over the same coordinates: output `i` is `polys[map[i]]`.
    pub fn with_outputs(&self, polys: Vec<TrigPoly>, map: Vec<usize>) -> TrigForms {
        TrigForms::from_parts(self.coords.clone(), self.sizes.clone(), polys, map)
    }

    /// The forms of outputs `keep` (indices of this set's outputs), in that order.
    pub fn select(&self, keep: &[usize]) -> TrigForms {
        let mut polys = Vec::new();
        let mut index = std::collections::BTreeMap::new();
        let map = keep
            .iter()
            .map(|&i| {
                *index.entry(self.map[i]).or_insert_with(|| {
                    polys.push(self.polys[self.map[i]].clone());
                    polys.len() - 1
                })
            })
            .collect();
        self.with_outputs(polys, map)
    }

    /// Graph variable index of each coordinate.
    pub fn coords(&self) -> &[usize] {
        &self.coords
    }

    /// The polynomial of output `i`.
    pub fn poly(&self, i: usize) -> &TrigPoly {
        &self.polys[self.map[i]]
    }

    /// ∂p/∂q for the coordinate with graph variable index `var` (zero when `var` is not
    /// one of the coordinates). Folded terms keep a bound: |d/dq φ| ≤ the degree.
    pub fn derivative(&self, p: &TrigPoly, var: usize) -> TrigPoly {
        let Some(k) = self.coords.iter().position(|&c| c == var) else {
            return TrigPoly::default();
        };
        let degree = ((self.sizes[k] - 1) / 2) as f64;
        let mut all = Vec::with_capacity(p.terms.len());
        for &(a, mut c) in &p.terms {
            let j = c[k];
            if j == 0 {
                continue;
            }
            let h = harmonic(j as usize);
            if j % 2 == 1 {
                // cos hq → −h sin hq
                c[k] = j + 1;
                all.push((a.scale(-h), c));
            } else {
                // sin hq → h cos hq
                c[k] = j - 1;
                all.push((a.scale(h), c));
            }
        }
        TrigPoly {
            terms: merge(all),
            slack: (Interval::point(p.slack) * Interval::point(degree)).hi,
        }
    }

    /// Enclosures of the outputs over the box `b` (one interval per coordinate), by
    /// nested (Horner-like) evaluation: terms sharing the basis functions of the leading
    /// coordinates are summed before being multiplied by them, which is never wider than
    /// summing the products and costs about one multiplication per term; a pair
    /// `a·cos hq + b·sin hq` is also bounded by `√(a² + b²)`.
    pub fn eval_into(&mut self, b: &[Interval], out: &mut Vec<Interval>) {
        for (k, &n) in self.sizes.iter().enumerate() {
            for j in 0..n {
                self.table[k][j] = if j == 0 {
                    Interval::point(1.0)
                } else {
                    let th = b[k].scale(harmonic(j));
                    if j % 2 == 1 {
                        th.cos()
                    } else {
                        th.sin()
                    }
                };
            }
        }
        self.values.clear();
        for p in &self.polys {
            let body = nested(&p.terms, 0, &self.table);
            self.values.push(body + Interval::new(-p.slack, p.slack));
        }
        out.clear();
        out.extend(self.map.iter().map(|&i| self.values[i]));
    }
}

/// The grid sizes and the polynomials of `outputs` (distinct), from interval values on
/// the grid and an interval discrete Fourier transform.
fn build(
    graph: &Graph,
    outputs: &[NodeId],
    coords: &[usize],
    vars: &[Interval],
    max_work: usize,
) -> Option<(Vec<usize>, Vec<TrigPoly>)> {
    let degs = degrees(graph, outputs, coords)?;
    let d = coords.len();
    let sizes: Vec<usize> = (0..d)
        .map(|k| 2 * degs.iter().map(|g| g[k]).max().unwrap_or(0) as usize + 1)
        .collect();
    if sizes.iter().any(|&s| s > 2 * MAX_HARMONIC as usize + 1) {
        return None;
    }
    let ne = outputs.len();
    let mut points = 1usize;
    for &s in &sizes {
        points = points.checked_mul(s)?;
    }
    let per_point = graph.reachable(outputs).iter().filter(|&&r| r).count();
    let transform: usize = sizes
        .iter()
        .sum::<usize>()
        .checked_mul(points)?
        .checked_mul(ne)?;
    if points.checked_mul(per_point)?.checked_add(transform)? > max_work {
        return None;
    }
    // Grid values, enclosed: the angle 2πp/N is enclosed by an interval.
    let two_pi = Interval::new(
        super::interval::next_down(2.0 * PI),
        super::interval::next_up(2.0 * PI) + 1e-15,
    );
    let angle =
        |p: usize, n: usize| (two_pi * Interval::point(p as f64)) / Interval::point(n as f64);
    let mut ieval = IntervalEvaluator::new(graph, outputs);
    let mut box_ = vars.to_vec();
    let mut data = vec![Interval::point(0.0); points * ne];
    let mut out = Vec::new();
    for idx in 0..points {
        let mut r = idx;
        for k in (0..d).rev() {
            let p = r % sizes[k];
            r /= sizes[k];
            box_[coords[k]] = angle(p, sizes[k]);
        }
        ieval.eval_into(graph, &box_, &mut out);
        data[idx * ne..(idx + 1) * ne].copy_from_slice(&out);
    }
    // Real discrete Fourier transform along each coordinate (the last coordinate is the
    // least significant digit of the grid index), in interval arithmetic.
    let mut stride = 1usize;
    let mut next = data.clone();
    for k in (0..d).rev() {
        let n = sizes[k];
        let inv = Interval::point(1.0) / Interval::point(n as f64);
        let weights: Vec<Vec<Interval>> = (0..n)
            .map(|j| {
                (0..n)
                    .map(|p| {
                        if j == 0 {
                            inv
                        } else {
                            let th = angle(p, n).scale(harmonic(j));
                            let f = if j % 2 == 1 { th.cos() } else { th.sin() };
                            f * inv.scale(2.0)
                        }
                    })
                    .collect()
            })
            .collect();
        for idx in 0..points {
            let j = (idx / stride) % n;
            let base = idx - j * stride;
            for e in 0..ne {
                let mut acc = Interval::point(0.0);
                for (p, w) in weights[j].iter().enumerate() {
                    acc = acc + *w * data[(base + p * stride) * ne + e];
                }
                next[idx * ne + e] = acc;
            }
        }
        std::mem::swap(&mut data, &mut next);
        stride *= n;
    }
    // Terms: the basis index of coordinate k is digit k of the grid index.
    let mut polys = Vec::with_capacity(ne);
    for e in 0..ne {
        let scale = (0..points)
            .map(|i| data[i * ne + e].mag())
            .fold(0.0f64, f64::max);
        let mut folded = Interval::point(0.0);
        let mut terms = Vec::new();
        for idx in 0..points {
            let a = data[idx * ne + e];
            if !a.is_bounded() {
                return None;
            }
            if a.mag() <= NEGLIGIBLE * scale {
                folded = folded + Interval::point(a.mag());
                continue;
            }
            let mut code = [0u8; MAX_DIMS];
            let mut r = idx;
            for k in (0..d).rev() {
                code[k] = (r % sizes[k]) as u8;
                r /= sizes[k];
            }
            terms.push((a, code));
        }
        polys.push(TrigPoly {
            terms,
            slack: folded.hi,
        });
    }
    Some((sizes, polys))
}

/// Σ over `terms` (sorted by code, all sharing the codes of coordinates before `level`)
/// of the coefficient times the basis functions of coordinates `level..`.
fn nested(terms: &[(Interval, Code)], level: usize, table: &[Vec<Interval>]) -> Interval {
    if level == table.len() {
        return terms
            .iter()
            .fold(Interval::point(0.0), |acc, (a, _)| acc + *a);
    }
    // Inner sums per basis function of this coordinate.
    let n = table[level].len();
    let mut inner = [Interval::point(0.0); 2 * MAX_HARMONIC as usize + 1];
    let mut start = 0;
    while start < terms.len() {
        let c = terms[start].1[level];
        let mut end = start + 1;
        while end < terms.len() && terms[end].1[level] == c {
            end += 1;
        }
        inner[c as usize] = nested(&terms[start..end], level + 1, table);
        start = end;
    }
    let mut acc = inner[0];
    for h in 0..(n - 1) / 2 {
        let (fc, fs) = (inner[2 * h + 1], inner[2 * h + 2]);
        let (c, s) = (table[level][2 * h + 1], table[level][2 * h + 2]);
        // |a·cos θ + b·sin θ| ≤ √(a² + b²) for every θ: keeps the pair's correlation.
        let plain = fc * c + fs * s;
        let r = (Interval::point(fc.mag()).square() + Interval::point(fs.mag()).square())
            .sqrt()
            .hi;
        let lo = plain.lo.max(-r);
        let hi = plain.hi.min(r);
        acc = acc + if lo <= hi { Interval { lo, hi } } else { plain };
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::{Evaluator, VarKind};

    fn one_point_two() -> TrigPoly {
        TrigPoly {
            terms: vec![(Interval::point(1.2), [0; MAX_DIMS])],
            slack: 0.0,
        }
    }

    #[test]
    fn degrees_and_exact_coefficients_of_a_planar_arm() {
        // M₁₁ of a two-link planar arm, a + b·cos q₂, and a non-trigonometric q₁·cos q₂.
        let mut g = Graph::new();
        let (v1, q1) = g.add_var("q1", VarKind::Coordinate(0), None);
        let (v2, q2) = g.add_var("q2", VarKind::Coordinate(1), None);
        let c2 = g.cos(q2);
        let s12 = {
            let s = g.add(q1, q2);
            let s2 = g.scale(2.0, s);
            g.sin(s2)
        };
        let b = g.scale(0.3, c2);
        let a = g.constant(1.2);
        let m11 = g.add(a, b);
        let prod = g.mul(m11, s12);
        let bad = g.mul(q1, c2);
        let coords = [v1.index(), v2.index()];
        assert_eq!(
            degrees(&g, &[m11, prod], &coords),
            Some(vec![vec![0, 1], vec![2, 3]])
        );
        assert_eq!(degrees(&g, &[bad], &coords), None);
        let vars = vec![Interval::point(0.0); g.vars().len()];
        let mut f = TrigForms::new(&g, &[m11, prod], &coords, &vars, 1 << 20).expect("trig");
        // m11 = 1.2 + 0.3 cos q₂: two terms with these coefficients.
        let t = &f.poly(0).terms;
        assert_eq!(t.len(), 2);
        assert!(t[0].0.contains(1.2) && t[0].0.width() < 1e-13);
        assert!(t[1].0.contains(0.3) && t[1].0.width() < 1e-13);
        // ∂m11/∂q₂ = −0.3 sin q₂, ∂m11/∂q₁ = 0.
        let d2 = f.derivative(f.poly(0), v2.index());
        assert_eq!(d2.len(), 1);
        assert!(d2.terms[0].0.contains(-0.3) && d2.terms[0].1[1] == 2);
        assert!(f.derivative(f.poly(0), v1.index()).is_empty());
        // 2·m11 − 2.4 = 0.6 cos q₂ (the constant term cancels to a tiny interval).
        let lin = TrigPoly::lincomb(&[(2.0, f.poly(0)), (-2.0, &one_point_two())]);
        assert_eq!(lin.len(), 2);
        assert!(lin.terms[0].0.contains(0.0) && lin.terms[0].0.width() < 1e-13);
        assert!(lin.terms[1].0.contains(0.6));
        // Full period: m11 ∈ [0.9, 1.5] exactly (one term per coordinate).
        let full = [Interval::new(-PI, PI), Interval::new(-PI, PI)];
        let mut out = Vec::new();
        f.eval_into(&full, &mut out);
        assert!(out[0].lo <= 0.9 && out[0].lo > 0.9 - 1e-12);
        assert!(out[0].hi >= 1.5 && out[0].hi < 1.5 + 1e-12);
        // Random boxes: the enclosures hold the values.
        let mut pe = Evaluator::new(&g, &[m11, prod]);
        let mut p = vec![0.0; g.vars().len()];
        for i in 0..200 {
            let lo1 = -3.0 + 0.029 * i as f64;
            let lo2 = 2.5 - 0.027 * i as f64;
            let w = 0.01 + 0.01 * (i % 50) as f64;
            let bx = [Interval::new(lo1, lo1 + w), Interval::new(lo2, lo2 + w)];
            f.eval_into(&bx, &mut out);
            for s in 0..5 {
                p[v1.index()] = lo1 + w * s as f64 / 4.0;
                p[v2.index()] = lo2 + w * (4 - s) as f64 / 4.0;
                let v = pe.eval(&g, &p);
                assert!(out[0].contains(v[0]) && out[1].contains(v[1]));
            }
        }
    }
}
