//! Certified bounds of a 7-joint arm (the Panda) over the full torus, at a small work
//! limit: every value is on the safe side of its sampled one, and the gaps are those the
//! trigonometric enclosures reach (the graph's interval enclosures left β at 576 against
//! 22 sampled, the tight k_C1 at 2711 against 2.2, k_C2 at 14434 against 4.3).

use eldyn_codegen::bounds::{compute_bounds, BoundsOptions, Value};
use std::path::Path;

fn pair(v: &Value) -> (f64, f64) {
    match v {
        Value::Certified { certified, sampled } => (*certified, *sampled),
        Value::Unbounded(e) => panic!("unbounded: {e}"),
    }
}

#[test]
fn panda_bounds_with_400_boxes() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/descriptions/panda.urdf");
    let mut model = eldyn_codegen::load(&path, "robots/descriptions/panda.urdf").expect("load");
    let dynamics = model.dynamics();
    let options = BoundsOptions {
        max_boxes: 400,
        ..BoundsOptions::default()
    };
    let b = compute_bounds(&model, &dynamics, &options);
    let t = &b.textbook;
    let u = &b.tight;
    // (name, value, largest accepted relative gap); measured: textbook 10–24 %,
    // λmax 44 %, k_g 26 %, k′ 17 %, k_M 65 %, k_C1 78 %, k_C2 77 %.
    for (name, v, gap) in [
        ("beta", &t.beta, 0.30),
        ("textbook kM", &t.k_m, 0.30),
        ("textbook kC1", &t.k_c1, 0.30),
        ("textbook kC2", &t.k_c2, 0.30),
        ("textbook kg", &t.k_g, 0.15),
        ("lambda_max", &u.lambda_max, 0.50),
        ("kM_prime", &u.k_m_prime, 0.50),
        ("tight kg", &u.k_g, 0.35),
        ("k_prime", &u.k_prime, 0.25),
        ("tight kM", &u.k_m, 0.75),
        ("tight kC1", &u.k_c1, 0.85),
        ("tight kC2", &u.k_c2, 0.85),
    ] {
        let (c, s) = pair(v);
        println!("{name}: certified {c:.6} sampled {s:.6}");
        assert!(s > 0.0 && s <= c, "{name}: sampled {s} above certified {c}");
        assert!(
            (c - s) / c <= gap,
            "{name}: gap {:.1} %",
            100.0 * (c - s) / c
        );
    }
    // λmin: sampled positive; the certified lower bound is still below it (and, at this
    // work limit, below zero: the entries are not yet known to the 10⁻³ it needs).
    let (c, s) = pair(&u.lambda_min);
    assert!(s > 0.0 && c <= s);
}
