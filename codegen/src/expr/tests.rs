//! Unit tests of the normal forms, differentiation and the interpreter.

use super::*;

fn xy() -> (Graph, VarId, NodeId, VarId, NodeId) {
    let mut g = Graph::new();
    let (vx, x) = g.add_var("x", VarKind::Coordinate(0), None);
    let (vy, y) = g.add_var("y", VarKind::Coordinate(1), None);
    (g, vx, x, vy, y)
}

#[test]
fn like_terms_collect_and_cancel() {
    let (mut g, _, x, _, y) = xy();
    let xy1 = g.mul(x, y);
    let yx = g.mul(y, x);
    assert_eq!(xy1, yx, "products are canonical");
    let two = g.add(xy1, yx);
    let expect = g.scale(2.0, xy1);
    assert_eq!(two, expect);
    let zero = g.sub(two, expect);
    assert_eq!(zero, g.zero());
    let xx = g.mul(x, x);
    assert_eq!(xx, g.powi(x, 2));
    let back = g.div(xx, x);
    assert_eq!(back, x);
}

#[test]
fn constants_fold_and_neutral_elements_vanish() {
    let (mut g, _, x, _, _) = xy();
    let c2 = g.constant(2.0);
    let c3 = g.constant(3.0);
    let six = g.mul(c2, c3);
    assert_eq!(g.as_const(six), Some(6.0));
    let one = g.one();
    assert_eq!(g.mul(x, one), x);
    let zero = g.zero();
    assert_eq!(g.add(x, zero), x);
    assert_eq!(g.mul(x, zero), zero);
    let p0 = g.powi(x, 0);
    assert_eq!(p0, one);
}

#[test]
fn pythagoras_rule() {
    let (mut g, _, x, _, y) = xy();
    let s = g.sin(x);
    let c = g.cos(x);
    let s2 = g.powi(s, 2);
    let c2 = g.powi(c, 2);
    let a = g.scale(3.0, s2);
    let b = g.scale(3.0, c2);
    let sum = g.add(a, b);
    assert_eq!(g.as_const(sum), Some(3.0));
    // With a common factor y: y sin²x + y cos²x = y.
    let ys2 = g.mul(y, s2);
    let yc2 = g.mul(y, c2);
    let sum = g.add(ys2, yc2);
    assert_eq!(sum, y);
}

#[test]
fn trig_parity() {
    let (mut g, _, x, _, _) = xy();
    let mx = g.neg(x);
    let s = g.sin(mx);
    let sx = g.sin(x);
    assert_eq!(s, g.neg(sx));
    let c = g.cos(mx);
    assert_eq!(c, g.cos(x));
}

#[test]
fn derivatives_match_finite_differences() {
    let (mut g, vx, x, vy, y) = xy();
    // f = x² sin(x y) / (1 + y²) + sqrt(2 + cos x)
    let xyp = g.mul(x, y);
    let s = g.sin(xyp);
    let x2 = g.powi(x, 2);
    let num = g.mul(x2, s);
    let y2 = g.powi(y, 2);
    let one = g.one();
    let den = g.add(one, y2);
    let frac = g.div(num, den);
    let cx = g.cos(x);
    let two = g.constant(2.0);
    let inner = g.add(two, cx);
    let r = g.sqrt(inner);
    let f = g.add(frac, r);
    let dfx = g.diff(f, vx);
    let dfy = g.diff(f, vy);
    let dfxy = g.diff(dfx, vy);
    let dfyx = g.diff(dfy, vx);
    for &(a, b) in &[(0.3, -0.7), (1.1, 2.0), (-2.5, 0.4)] {
        let at = |g: &Graph, e: NodeId, a: f64, b: f64| g.eval(e, &[a, b]);
        let h = 1e-6;
        let fdx = (at(&g, f, a + h, b) - at(&g, f, a - h, b)) / (2.0 * h);
        let fdy = (at(&g, f, a, b + h) - at(&g, f, a, b - h)) / (2.0 * h);
        assert!((at(&g, dfx, a, b) - fdx).abs() < 1e-8);
        assert!((at(&g, dfy, a, b) - fdy).abs() < 1e-8);
        assert!((at(&g, dfxy, a, b) - at(&g, dfyx, a, b)).abs() < 1e-12);
    }
    let dx2 = g.diff(x2, vy);
    assert!(!g.depends_on(dx2, vy));
}

#[test]
fn schedule_shares_subexpressions() {
    let (mut g, _, x, _, y) = xy();
    let s = g.sin(x);
    let a = g.mul(s, y);
    let b = g.add(s, y);
    let sched = Schedule::new(&g, &[a, b]);
    let sins = sched.ops.iter().filter(|o| matches!(o, Op::Sin(_))).count();
    assert_eq!(sins, 1);
    let text = g.dump(&[("a".into(), a), ("b".into(), b)]);
    assert!(text.contains("t0 = sin(x)"), "{text}");
    assert_eq!(g.infix(a), "y*sin(x)");
}

#[test]
fn work_limits_bound_the_trig_rule_without_changing_values() {
    let limits = Limits {
        max_nodes: 50,
        trig_work: 0,
    };
    let mut g = Graph::with_limits(limits);
    let (_, x) = g.add_var("x", VarKind::Coordinate(0), None);
    let s = g.sin(x);
    let c = g.cos(x);
    let s2 = g.powi(s, 2);
    let c2 = g.powi(c, 2);
    let sum = g.add(s2, c2);
    // With no work allowed the rule is skipped, the value is still 1.
    assert_ne!(g.as_const(sum), Some(1.0));
    assert!(g.limit_hits() > 0);
    assert!((g.eval(sum, &[0.7]) - 1.0).abs() < 1e-15);
    let mut acc = x;
    for k in 0..60 {
        let ck = g.constant(k as f64 + 2.0);
        let p = g.mul(acc, ck);
        acc = g.sin(p);
    }
    assert!(g.over_budget());
}

#[test]
fn infix_writes_every_form_and_survives_deep_nesting() {
    let (mut g, _, x, _, y) = xy();
    let c = g.cos(x);
    let r = g.sqrt(y);
    let two = g.constant(2.0);
    let x2 = g.powi(x, 2);
    let p = g.product_of_powers(1.0, vec![(x, 1), (y, -2)]);
    let e = g.sum_scaled(
        -1.5,
        &[(c, -1.0), (r, 3.0), (x2, -0.5), (p, 1.0), (two, 1.0)],
    );
    let text = g.infix(e);
    for part in ["cos(x)", "3.0*sqrt(y)", "0.5*x^2", "x*y^-2", "0.5"] {
        assert!(text.contains(part), "{part} in {text}");
    }
    assert!(text.starts_with('-'), "{text}");
    // A sine nested 100 000 deep is written without recursion.
    let mut deep = x;
    for _ in 0..100_000 {
        deep = g.sin(deep);
    }
    let text = g.infix(deep);
    assert!(text == format!("{}x{}", "sin(".repeat(100_000), ")".repeat(100_000)));
}

#[test]
fn a_grouped_sum_keeps_its_sums_as_terms() {
    let (mut g, vx, x, vy, y) = xy();
    let (_, z) = g.add_var("z", VarKind::Coordinate(2), None);
    let xy1 = g.add(x, y);
    let yz = g.sub(y, z);
    let c = g.constant(0.5);
    let grouped = g.sum_grouped(&[(xy1, 3.0), (yz, -2.0), (c, 4.0)]);
    let merged = g.sum_scaled(0.0, &[(xy1, 3.0), (yz, -2.0), (c, 4.0)]);
    assert_ne!(grouped, merged);
    match g.node(grouped) {
        Node::Add(k, ts) => {
            assert_eq!(k.get(), 2.0, "the constant folds");
            let terms: Vec<(NodeId, f64)> = ts.iter().map(|&(t, k)| (t, k.get())).collect();
            assert_eq!(terms, vec![(xy1, 3.0), (yz, -2.0)]);
        }
        other => panic!("not a sum: {other:?}"),
    }
    // 3(x + y) − 2(y − z) + 2 either way.
    let mut vars = vec![0.0; 3];
    vars[vx.index()] = 0.3;
    vars[vy.index()] = -1.1;
    vars[2] = 0.7;
    assert!((g.eval(grouped, &vars) - g.eval(merged, &vars)).abs() < 1e-15);
    // A scaled single term gives its coefficient to the sum; one term alone is itself.
    let two_x = g.scale(2.0, x);
    let six_x = g.sum_grouped(&[(two_x, 3.0)]);
    assert_eq!(six_x, g.scale(6.0, x));
    assert_eq!(g.sum_grouped(&[(xy1, 1.0)]), xy1);
    assert_eq!(g.sum_grouped(&[(xy1, 1.0), (xy1, -1.0)]), g.zero());
}

#[test]
fn arithmetic_counts_what_the_emitter_writes() {
    let (mut g, _, x, _, y) = xy();
    let (_, p) = g.add_var("p", VarKind::Parameter, Some(2.0));
    // 2x + 2y + x·y² + 1: three terms (two additions), the constant (one), one product
    // for the terms of coefficient 2; x·y·y two multiplications.
    let xyy = g.product_of_powers(1.0, vec![(x, 1), (y, 2)]);
    let s = g.sum_scaled(1.0, &[(x, 2.0), (y, 2.0), (xyy, 1.0)]);
    assert_eq!(Schedule::new(&g, &[s]).arithmetic(&g, 64), 6);
    // Two groups when a group may hold one term.
    assert_eq!(Schedule::new(&g, &[s]).arithmetic(&g, 1), 7);
    // Operations on parameters alone are folded by the compiler and not counted.
    let pp = g.mul(p, p);
    let q = g.add(pp, x);
    assert_eq!(Schedule::new(&g, &[q]).arithmetic(&g, 64), 1);
    // x / y: one division.
    let d = g.div(x, y);
    assert_eq!(Schedule::new(&g, &[d]).arithmetic(&g, 64), 1);
}
