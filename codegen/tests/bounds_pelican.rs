//! Bounds of the Pelican arm against the textbook (Table 5.2, Ex. 9.2, Ex. 12.5) and
//! against independently computed exact values. Run in release:
//! `cargo test --release -p eldyn-codegen --test bounds_pelican`.

use eldyn_codegen::bounds::{compute_bounds, residual, Bounds, BoundsOptions, Value};
use std::path::Path;

fn pelican_bounds(options: &BoundsOptions) -> Bounds {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/descriptions/pelican.toml");
    let mut model = eldyn_codegen::load(&path, "robots/descriptions/pelican.toml").expect("load");
    let dynamics = model.dynamics();
    compute_bounds(&model, &dynamics, options)
}

fn certified(v: &Value) -> (f64, f64) {
    match v {
        Value::Certified { certified, sampled } => (*certified, *sampled),
        Value::Unbounded(r) => panic!("unexpected unbounded value: {r}"),
    }
}

/// `certified` is an upper bound of `truth` within `rel` (relative), and `sampled` lies
/// between `truth`·(1 − rel) and `certified`.
fn check_upper(name: &str, v: &Value, truth: f64, rel: f64) {
    let (c, s) = certified(v);
    println!("{name}: certified {c:.9} sampled {s:.9} truth {truth:.9}");
    // The reference values are rounded to 7 significant digits.
    assert!(
        c >= truth * (1.0 - 2e-6),
        "{name}: certified {c} below truth {truth}"
    );
    assert!(
        c <= truth * (1.0 + rel),
        "{name}: certified {c} too far above {truth}"
    );
    assert!(s <= c, "{name}: sampled {s} above certified {c}");
    assert!(
        s >= truth * (1.0 - rel),
        "{name}: sampled {s} too far below {truth}"
    );
}

#[test]
fn pelican_textbook_table_5_2() {
    let b = pelican_bounds(&BoundsOptions::default());
    let t = &b.textbook;
    // True maxima (digest, COMPUTED): within 1e-4 relative above.
    check_upper("beta", &t.beta, 0.7193130, 1e-4);
    check_upper("kM", &t.k_m, 0.0974455, 1e-4);
    check_upper("kC1", &t.k_c1, 0.0487228, 1e-4);
    check_upper("kC2", &t.k_c2, 0.0974455, 1e-4);
    check_upper("kg", &t.k_g, 23.93480, 1e-4);
    // Rounded as printed in Table 5.2 (four decimals).
    let round4 = |x: f64| (x * 1e4).round() / 1e4;
    assert_eq!(round4(t.beta.certified().unwrap()), 0.7193);
    assert_eq!(round4(t.k_m.certified().unwrap()), 0.0974);
    assert_eq!(round4(t.k_c1.certified().unwrap()), 0.0487);
    assert_eq!(round4(t.k_c2.certified().unwrap()), 0.0974);
    // The book prints k_g = 23.94 for n(m1 lc1 + m2 l1 + m2 lc2)g = 23.9348, i.e. rounded
    // up; the certified value agrees to the printed precision.
    let kg = t.k_g.certified().unwrap();
    assert!((kg - 23.94).abs() < 0.01 && kg <= 23.94, "kg {kg}");
}

#[test]
fn pelican_tight() {
    let b = pelican_bounds(&BoundsOptions::default());
    let t = &b.tight;
    check_upper("lambda_max", &t.lambda_max, 0.3614277, 0.01);
    check_upper("kM_prime", &t.k_m_prime, 0.3614277, 0.01);
    check_upper("kg", &t.k_g, 11.98573, 0.01);
    check_upper("k_prime", &t.k_prime, 11.97622, 0.01);
    check_upper("kM", &t.k_m, 0.0294068, 0.01);
    check_upper("kC1", &t.k_c1, 0.0200310, 0.01);
    // λmin is certified from below.
    let (c, s) = certified(&t.lambda_min);
    println!("lambda_min: certified {c:.9} sampled {s:.9}");
    assert!((0.0109017 * 0.99..=0.0109017 * (1.0 + 1e-6)).contains(&c));
    assert!(s >= c && s <= 0.0109017 * 1.01);
    // kC2 has no published tight value: it is certified and no larger than the
    // textbook one.
    let (c2, s2) = certified(&t.k_c2);
    println!("kC2 tight: certified {c2:.9} sampled {s2:.9}");
    assert!(s2 <= c2 && c2 <= b.textbook.k_c2.certified().unwrap());
    // Every search but the 4-dimensional tight kC2 converges within the default work.
    for st in &b.stats {
        println!(
            "{}: {} boxes, converged {}",
            st.name, st.boxes, st.converged
        );
        assert!(
            st.converged || st.name == "tight.kC2",
            "{} did not converge",
            st.name
        );
    }
}

#[test]
fn residual_example_12_5() {
    let close = |x: f64, y: f64| (x - y).abs() <= 5e-4 * y.abs();
    // The book's inputs of Ex. 12.5.
    let r = residual(23.94, 0.0974, 0.0487, 0.0974, 7.664, 0.3614, 2.33, 9.52);
    println!("{r:?}");
    assert!(close(r.s1, 25.396), "s1 {}", r.s1);
    assert!(close(r.s2, 22.738), "s2 {}", r.s2);
    assert!(close(r.kh1, 0.11347), "kh1 {}", r.kh1);
    assert!(close(r.kh2, 31.845), "kh2 {}", r.kh2);
    // With the true max ‖g‖ (errata).
    let r = residual(23.94, 0.0974, 0.0487, 0.0974, 11.976, 0.3614, 2.33, 9.52);
    assert!(close(r.s2, 31.362), "s2 {}", r.s2);
    assert!(close(r.kh2, 37.159), "kh2 {}", r.kh2);
    // Constant reference: s1 = kg, s2 = 2k', kh1 = 0.
    let r = residual(23.94, 0.0974, 0.0487, 0.0974, 11.976, 0.3614, 0.0, 0.0);
    assert_eq!((r.s1, r.s2, r.kh1), (23.94, 2.0 * 11.976, 0.0));
    assert!(r.kh2 >= r.s1);
}

#[test]
fn residual_from_compute_bounds_and_json() {
    let options = BoundsOptions {
        qd_max: Some(2.33),
        qdd_max: Some(9.52),
        ..BoundsOptions::default()
    };
    let b = pelican_bounds(&options);
    let r = b.residual.as_ref().expect("residual computed");
    let t = &b.tight;
    let c = |v: &Value| v.certified().unwrap();
    let expect = residual(
        c(&t.k_g),
        c(&t.k_m),
        c(&t.k_c1),
        c(&t.k_c2),
        c(&t.k_prime),
        c(&t.k_m_prime),
        2.33,
        9.52,
    );
    for (name, v, e) in [
        ("s1", &r.s1, expect.s1),
        ("s2", &r.s2, expect.s2),
        ("kh1", &r.kh1, expect.kh1),
        ("kh2", &r.kh2, expect.kh2),
    ] {
        let (cv, sv) = certified(v);
        println!("{name}: certified {cv} sampled {sv}");
        assert!(cv >= e && cv <= e * (1.0 + 1e-12), "{name}");
        assert!(sv <= cv, "{name}");
    }
    let json = b.to_json();
    println!("{json}");
    assert!(json.starts_with("{\"robot\":\"pelican\",\"domain\":[[-3.14159"));
    for key in [
        "\"textbook\":{\"beta\":{\"certified\":",
        "\"kC2\":",
        "\"tight\":{\"lambda_min\":{\"certified\":",
        "\"kM_prime\":",
        "\"k_prime\":",
        "\"residual\":{\"s1\":{\"certified\":",
        "\"kh2\":",
    ] {
        assert!(json.contains(key), "missing {key}");
    }
    let plain = pelican_bounds(&BoundsOptions::default());
    assert!(plain.residual.is_none());
    assert!(plain.to_json().ends_with("\"residual\":null}"));
    // Deterministic.
    assert_eq!(
        plain.to_json(),
        pelican_bounds(&BoundsOptions::default()).to_json()
    );
}

#[test]
fn progress_reports_every_phase() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/descriptions/pelican.toml");
    let mut model = eldyn_codegen::load(&path, "robots/descriptions/pelican.toml").expect("load");
    let dynamics = model.dynamics();
    let mut seen: Vec<(String, f64)> = Vec::new();
    let b = eldyn_codegen::bounds::compute_bounds_with_progress(
        &model,
        &dynamics,
        &BoundsOptions::default(),
        &mut |phase, fraction| seen.push((phase.to_string(), fraction)),
    );
    let phases: Vec<&str> = seen.iter().map(|(p, _)| p.as_str()).collect();
    println!("{phases:?}");
    assert_eq!(phases.len(), 13);
    assert_eq!(*phases.last().unwrap(), "done");
    // Constants finish in any order (they run in parallel), each reported once, with
    // the share done rising to 1.
    assert!(seen[..12].windows(2).all(|w| w[0].1 < w[1].1));
    assert_eq!(seen[11].1, 1.0);
    // The stats name the same phases, in the order of the tables.
    let names: Vec<&str> = b.stats.iter().map(|s| s.name.as_str()).collect();
    let mut sorted = phases[..12].to_vec();
    sorted.sort_unstable();
    let mut expected = names.clone();
    expected.sort_unstable();
    assert_eq!(sorted, expected);
    assert_eq!(
        names,
        [
            "textbook.beta",
            "textbook.kM",
            "textbook.kC1",
            "textbook.kC2",
            "textbook.kg",
            "tight.lambda_max",
            "tight.lambda_min",
            "tight.kg",
            "tight.k_prime",
            "tight.kM",
            "tight.kC1",
            "tight.kC2",
        ]
    );
}

#[test]
fn one_method_computes_only_its_constants() {
    use eldyn_codegen::bounds::Method;
    let both = pelican_bounds(&BoundsOptions::default());
    let textbook = pelican_bounds(&BoundsOptions {
        method: Method::Textbook,
        ..BoundsOptions::default()
    });
    assert_eq!(textbook.textbook, both.textbook);
    assert!(matches!(&textbook.tight.k_g, Value::Unbounded(r) if r.starts_with("not computed")));
    assert!(textbook
        .stats
        .iter()
        .all(|s| s.name.starts_with("textbook.")));
    assert_eq!(textbook.stats.len(), 5);
    let tight = pelican_bounds(&BoundsOptions {
        method: Method::Tight,
        qd_max: Some(2.33),
        qdd_max: Some(9.52),
        ..BoundsOptions::default()
    });
    assert_eq!(tight.tight, both.tight);
    assert!(matches!(&tight.textbook.beta, Value::Unbounded(r) if r.starts_with("not computed")));
    assert_eq!(tight.stats.len(), 7);
    // The residual constants need only the tight ones.
    assert!(tight.residual.as_ref().unwrap().s1.certified().is_some());
}
