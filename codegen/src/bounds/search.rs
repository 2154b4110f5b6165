//! Deterministic best-first branch-and-bound maximisation over boxes.
//!
//! An [`Objective`] gives a certified upper bound of a function over a box and the
//! function's value at a point. The search keeps all boxes in a priority queue ordered by
//! upper bound (ties by creation order), always bisects the box with the largest bound
//! (along the side chosen by `split_dimension`), and stops when the largest bound is
//! within tolerance of the best value seen, when no box can be split, or when the box
//! budget is spent. The certified result is then the largest bound left in the queue,
//! which is at least the supremum over the union of the root boxes. The sampled result is
//! the best value at an evaluated point (root corners, box midpoints, the probes of the
//! side choice and, when the search did not converge, a short compass search from the
//! best point), a lower bound of the supremum.

use super::interval::Interval;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// A function to maximise over boxes.
pub(crate) trait Objective {
    /// A certified upper bound of the function over `b` (may be `+∞`).
    fn upper(&mut self, b: &[Interval]) -> f64;
    /// The function's value at the point `p` (NaN when undefined there).
    fn sample(&mut self, p: &[f64]) -> f64;
    /// How many leading box dimensions are coordinates, split where the function varies
    /// most; the others (e.g. the faces of a unit sphere) are split widest first.
    fn coordinate_dims(&self) -> usize {
        usize::MAX
    }
}

/// Work and tolerance of one search.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SearchLimits {
    /// Maximum number of boxes whose bound is evaluated.
    pub max_boxes: usize,
    /// Stop when `upper − sampled ≤ rel_tol·|upper| + abs_tol`.
    pub rel_tol: f64,
    /// See `rel_tol`.
    pub abs_tol: f64,
}

/// Result of one search.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SearchOutcome {
    /// Certified upper bound of the supremum.
    pub upper: f64,
    /// Best value at an evaluated point (`−∞` if none was defined).
    pub sampled: f64,
    /// Number of boxes evaluated.
    pub boxes: usize,
    /// Whether the tolerance was met (otherwise the budget ran out or boxes got too small).
    pub converged: bool,
}

struct Entry {
    upper: f64,
    seq: u64,
    root: usize,
    bx: Vec<Interval>,
}

impl PartialEq for Entry {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        self.upper
            .total_cmp(&other.upper)
            .then_with(|| other.seq.cmp(&self.seq))
    }
}

fn midpoint(b: &[Interval]) -> Vec<f64> {
    b.iter().map(|x| x.mid()).collect()
}

/// The best sampled point so far.
struct Best {
    value: f64,
    point: Vec<f64>,
    root: usize,
}

impl Best {
    fn offer(&mut self, obj: &mut dyn Objective, p: Vec<f64>, root: usize) {
        let v = obj.sample(&p);
        if v > self.value {
            self.value = v;
            self.point = p;
            self.root = root;
        }
    }
}

/// Maximises `obj` over the union of `roots` (boxes of equal dimension).
pub(crate) fn maximize(
    obj: &mut dyn Objective,
    roots: Vec<Vec<Interval>>,
    limits: SearchLimits,
) -> SearchOutcome {
    let mut best = Best {
        value: f64::NEG_INFINITY,
        point: Vec::new(),
        root: 0,
    };
    let mut heap = BinaryHeap::new();
    let mut seq = 0u64;
    let mut boxes = 0usize;
    // Corners of small root boxes are cheap extra samples.
    for (ri, r) in roots.iter().enumerate() {
        let wide: Vec<usize> = (0..r.len()).filter(|&d| r[d].lo < r[d].hi).collect();
        if wide.len() <= 8 {
            for mask in 0..(1u32 << wide.len()) {
                let mut p = midpoint(r);
                for (bit, &d) in wide.iter().enumerate() {
                    p[d] = if mask & (1 << bit) != 0 {
                        r[d].hi
                    } else {
                        r[d].lo
                    };
                }
                best.offer(obj, p, ri);
            }
        }
    }
    let eval = |obj: &mut dyn Objective,
                bx: &[Interval],
                root: usize,
                best: &mut Best,
                boxes: &mut usize|
     -> f64 {
        let u = obj.upper(bx);
        best.offer(obj, midpoint(bx), root);
        *boxes += 1;
        if u.is_nan() {
            f64::INFINITY
        } else {
            u
        }
    };
    let push = |bx: Vec<Interval>,
                root: usize,
                upper: f64,
                heap: &mut BinaryHeap<Entry>,
                seq: &mut u64| {
        heap.push(Entry {
            upper,
            seq: *seq,
            root,
            bx,
        });
        *seq += 1;
    };
    for (ri, r) in roots.iter().enumerate() {
        let u = eval(obj, r, ri, &mut best, &mut boxes);
        push(r.clone(), ri, u, &mut heap, &mut seq);
    }
    let (upper, converged) = loop {
        let Some(top) = heap.pop() else {
            break (f64::NEG_INFINITY, true);
        };
        let gap_ok = top.upper.is_finite()
            && best.value.is_finite()
            && top.upper - best.value <= limits.rel_tol * top.upper.abs() + limits.abs_tol;
        if gap_ok {
            break (top.upper, true);
        }
        if boxes + 2 > limits.max_boxes {
            break (top.upper, false);
        }
        let halves = |d: usize| {
            let m = top.bx[d].mid();
            let mut left = top.bx.clone();
            left[d] = Interval::new(top.bx[d].lo, m);
            let mut right = top.bx.clone();
            right[d] = Interval::new(m, top.bx[d].hi);
            (left, right)
        };
        let splittable: Vec<usize> = (0..top.bx.len())
            .filter(|&d| {
                let x = top.bx[d];
                let m = x.mid();
                x.lo < m && m < x.hi
            })
            .collect();
        if splittable.is_empty() {
            break (top.upper, false);
        }
        let d = split_dimension(
            obj,
            &top.bx,
            &roots[top.root],
            &splittable,
            top.root,
            &mut best,
        );
        let (left, right) = halves(d);
        let ul = eval(obj, &left, top.root, &mut best, &mut boxes);
        let ur = eval(obj, &right, top.root, &mut best, &mut boxes);
        push(left, top.root, ul, &mut heap, &mut seq);
        push(right, top.root, ur, &mut heap, &mut seq);
    };
    if !converged && !best.point.is_empty() {
        refine(
            obj,
            &roots[best.root],
            &mut best,
            limits.max_boxes / 10 + 100,
        );
    }
    SearchOutcome {
        upper,
        sampled: best.value,
        boxes,
        converged,
    }
}

/// The side to bisect. The widest side relative to the root box when that is not a
/// coordinate ([`Objective::coordinate_dims`]); otherwise, among the coordinate sides at
/// least a quarter as wide (relatively) as the widest, the one along which the function
/// varies most between the box's midpoint and the points a quarter width away on either
/// side (these points are offered as samples too), falling back to the widest side when
/// none varies. Only the choice of side depends on it, never a certified value.
fn split_dimension(
    obj: &mut dyn Objective,
    bx: &[Interval],
    root: &[Interval],
    splittable: &[usize],
    root_index: usize,
    best: &mut Best,
) -> usize {
    let mid = midpoint(bx);
    let f0 = obj.sample(&mid);
    let relative = |d: usize| (bx[d].hi - bx[d].lo) / (root[d].hi - root[d].lo);
    let widest_side = *splittable
        .iter()
        .max_by(|&&a, &&b| relative(a).total_cmp(&relative(b)).then(b.cmp(&a)))
        .expect("a side");
    let coords = obj.coordinate_dims();
    if widest_side >= coords {
        return widest_side;
    }
    let widest = relative(widest_side);
    let mut choice: Option<(f64, f64, usize)> = None;
    if f0.is_finite() {
        // Sides much narrower than the widest are left alone, so no side is starved.
        for &d in splittable
            .iter()
            .filter(|&&d| d < coords && relative(d) >= 0.25 * widest)
        {
            let q = 0.25 * (bx[d].hi - bx[d].lo);
            let mut spread = 0.0f64;
            for dir in [-1.0, 1.0] {
                let mut p = mid.clone();
                p[d] = (p[d] + dir * q).clamp(bx[d].lo, bx[d].hi);
                let v = obj.sample(&p);
                spread = if v.is_finite() {
                    spread.max((v - f0).abs())
                } else {
                    f64::INFINITY
                };
                if v > best.value {
                    best.value = v;
                    best.point = p;
                    best.root = root_index;
                }
            }
            let key = (spread, relative(d), d);
            let better = match choice {
                None => true,
                Some((s, r, _)) => spread > s || (spread == s && key.1 > r),
            };
            if better {
                choice = Some(key);
            }
        }
    }
    match choice {
        Some((s, _, d)) if s > 0.0 => d,
        _ => widest_side,
    }
}

/// Improves the sampled value by a deterministic compass search from the best point,
/// inside its root box, with at most `budget` point evaluations.
fn refine(obj: &mut dyn Objective, root: &[Interval], best: &mut Best, budget: usize) {
    let mut step: Vec<f64> = root.iter().map(|x| 0.125 * (x.hi - x.lo)).collect();
    let mut used = 0usize;
    while used < budget {
        let mut improved = false;
        for d in 0..root.len() {
            if step[d] <= 0.0 {
                continue;
            }
            for dir in [1.0, -1.0] {
                let mut p = best.point.clone();
                p[d] = (p[d] + dir * step[d]).clamp(root[d].lo, root[d].hi);
                if p[d] == best.point[d] {
                    continue;
                }
                let before = best.value;
                best.offer(obj, p, best.root);
                used += 1;
                if best.value > before {
                    improved = true;
                    break;
                }
            }
        }
        if !improved {
            let mut any = false;
            for (s, x) in step.iter_mut().zip(root) {
                *s *= 0.5;
                if *s > 1e-12 * (1.0 + x.lo.abs().max(x.hi.abs())) {
                    any = true;
                }
            }
            if !any {
                break;
            }
        }
    }
}
