//! `eldyn check`: the tuning conditions of a law on a bundled robot, with the certified
//! tight constants and the textbook's, as text and JSON.

use std::process::{Command, Output};

fn eldyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eldyn"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .expect("eldyn runs")
}

fn text(out: &Output) -> String {
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout.clone()).unwrap()
}

fn json(args: &[&str]) -> serde_json::Value {
    let mut all = args.to_vec();
    all.push("--json");
    serde_json::from_str(&text(&eldyn(&all))).expect("valid JSON")
}

fn condition<'a>(v: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    v["conditions"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap_or_else(|| panic!("no condition {name} in {v}"))
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("a number: {v}"))
}

#[test]
fn pd_on_the_pelican_uses_the_tight_kg_beside_the_textbooks() {
    let args = [
        "check",
        "pelican",
        "--controller",
        "pd",
        "--kp",
        "30",
        "--kv",
        "7,3",
    ];
    let out = text(&eldyn(&args));
    assert!(
        out.contains("[holds] kp_exceeds_kg: λmin{K_p} > k_g — unique equilibrium (§6.2)"),
        "{out}"
    );
    assert!(
        out.contains("certified tight:     30 > 11.99385  with k_g = 11.99385: holds"),
        "{out}"
    );
    assert!(
        out.contains("textbook Table 4.1:  30 > 23.9348  with k_g = 23.9348: holds"),
        "{out}"
    );
    assert!(out.contains("[holds] kv_positive: λmin{K_v} > 0"), "{out}");
    assert!(out.contains("      3 > 0\n"), "λmin of diag(7, 3): {out}");
    let v = json(&args);
    assert_eq!(v["robot"], "pelican");
    assert_eq!(v["controller"], "pd");
    assert_eq!(v["conditions"].as_array().unwrap().len(), 3);
    assert_eq!(v["holds"], true);
    let c = condition(&v, "kp_exceeds_kg");
    assert_eq!(c["inequality"], "λmin{K_p} > k_g");
    assert_eq!(num(&c["lhs"]), 30.0);
    // The certified tight k_g of the Pelican, 11.9938 ≥ the true 11.98573.
    let kg = num(&c["rhs"]);
    assert!((11.98573..11.995).contains(&kg), "{kg}");
    assert_eq!(num(&c["constants"]["k_g"]), kg);
    assert_eq!(c["source"], "tight");
    assert_eq!(c["holds"], true);
    let t = &c["textbook"];
    assert!((num(&t["rhs"]) - 23.9348).abs() < 1e-4, "{t}");
    assert_eq!(t["holds"], true);
}

#[test]
fn kp_15_passes_with_the_tight_kg_and_fails_with_the_textbooks() {
    let args = ["check", "pelican", "--controller", "pd", "--kp", "15"];
    let out = text(&eldyn(&args));
    assert!(
        out.contains("certified tight:     15 > 11.99385  with k_g = 11.99385: holds"),
        "{out}"
    );
    assert!(
        out.contains("textbook Table 4.1:  15 > 23.9348  with k_g = 23.9348: fails"),
        "{out}"
    );
    assert!(
        out.trim_end().ends_with(
            "verdict: every condition holds with the certified tight constants; with the textbook's constants kp_exceeds_kg would fail"
        ),
        "{out}"
    );
    let v = json(&args);
    let c = condition(&v, "kp_exceeds_kg");
    assert_eq!(c["holds"], true);
    assert_eq!(c["textbook"]["holds"], false);
    // Below the tight k_g it fails with both, and check still exits 0.
    let v = json(&["check", "pelican", "--controller", "pd", "--kp", "11"]);
    assert_eq!(v["holds"], false);
    assert_eq!(condition(&v, "kp_exceeds_kg")["holds"], false);
}

#[test]
fn pid_and_feedforward_reproduce_the_books_numbers() {
    // Ex. 9.2 gains: (9.10) needs λmin{K_v} > λmax{K_i}/(λmin{K_p} − k_g) · λmax²/λmin.
    let v = json(&["check", "pelican", "--controller", "pid"]);
    let c = condition(&v, "kv_bound");
    let k = &c["constants"];
    let expected =
        1.5 / (30.0 - num(&k["k_g"])) * num(&k["lambda_max_M"]).powi(2) / num(&k["lambda_min_M"]);
    assert!((num(&c["rhs"]) - expected).abs() < 1e-12);
    assert!((0.99..1.0).contains(&expected), "{expected}");
    assert_eq!(num(&c["lhs"]), 3.0);
    // Ex. 12.5: with the textbook's constants (12.12) asks λmin{K_p} > 154.5 and fails at
    // 150; the tight constants lower it to about 113.
    let v = json(&["check", "pelican", "--controller", "pd-feedforward"]);
    let c = condition(&v, "kp_condition");
    assert!((num(&c["textbook"]["rhs"]) - 154.59).abs() < 0.05, "{c}");
    assert_eq!(c["textbook"]["holds"], false);
    assert!((100.0..120.0).contains(&num(&c["rhs"])), "{c}");
    assert_eq!(c["holds"], true);
    assert_eq!(num(&c["constants"]["qd_max"]), 2.33);
    let e = condition(&v, "unique_equilibrium");
    assert!(
        (num(&e["textbook"]["rhs"]) - 25.396).abs() < 0.01,
        "s1 of Ex. 12.5: {e}"
    );
}

#[test]
fn laws_without_conditions_say_so_and_bad_input_exits_2() {
    let out = text(&eldyn(&[
        "check",
        "pelican",
        "--controller",
        "computed-torque",
    ]));
    assert!(
        out.contains("the runtime knows no tuning condition for this law"),
        "{out}"
    );
    let v = json(&["check", "pelican", "--controller", "slotine-li"]);
    assert_eq!(v["conditions"], serde_json::json!([]));
    // P"D" with g(q_d) adds λmin{K_p} > k_g to the positivity conditions.
    let v = json(&[
        "check",
        "pelican",
        "--controller",
        "pd-filtered-desired-gravity",
    ]);
    let names: Vec<&str> = v["conditions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "diagonal",
            "kp_positive",
            "kv_positive",
            "a_positive",
            "b_positive",
            "kp_exceeds_kg"
        ]
    );
    for bad in [
        &["check", "nosuch", "--controller", "pd"][..],
        &["check", "pelican", "--controller", "nosuch"],
        &["check", "pelican"],
        &["check", "pelican", "--controller", "pd", "--ki", "1"],
        &["check", "pelican", "--controller", "pd", "--kp", "1,2,3"],
        &["check", "pelican", "--controller", "pd", "--gamma", "1"],
        &[
            "check",
            "pelican",
            "--controller",
            "pd-feedforward",
            "--gamma",
            "-1",
        ],
        &["check", "pelican", "--controller", "pd", "--kp", "nan"],
    ] {
        let out = eldyn(bad);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad:?}: {err}");
        assert!(err.starts_with("error: "), "{bad:?}: {err}");
        assert!(out.stdout.is_empty(), "{bad:?}");
    }
}

#[test]
fn the_arms_lambda_min_is_certified_positive_so_pids_kv_bound_is_finite() {
    // The gripper arm's sliding fingers are covered by the configuration-independent
    // bound (branch-and-bound does not certify λmin{M} > 0 over its five coordinates):
    // (9.10) is finite, it is the formula of its constants, and these gains meet it.
    let args = [
        "--controller",
        "pid",
        "--kp",
        "100",
        "--kv",
        "20",
        "--ki",
        "1",
    ];
    let v = json(&[&["check", "gripper_arm"][..], &args].concat());
    let c = condition(&v, "kv_bound");
    let k = &c["constants"];
    let lambda_min = num(&k["lambda_min_M"]);
    assert!(lambda_min > 4e-4, "{c}");
    let expected = 1.0 / (100.0 - num(&k["k_g"])) * num(&k["lambda_max_M"]).powi(2) / lambda_min;
    assert!((num(&c["rhs"]) - expected).abs() <= 1e-12 * expected, "{c}");
    assert_eq!(c["holds"], true, "{c}");
    assert!(c.get("note").is_none_or(|n| n.is_null()), "{c}");
    // The PUMA 560's λmin{M} is certified positive (from its rotational inertias), so (9.10)
    // is a finite bound, and these gains fail it.
    let v = json(&[&["check", "puma560"][..], &args].concat());
    let c = condition(&v, "kv_bound");
    let k = &c["constants"];
    let lambda_min = num(&k["lambda_min_M"]);
    assert!(lambda_min > 3e-5, "{c}");
    let expected = 1.0 / (100.0 - num(&k["k_g"])) * num(&k["lambda_max_M"]).powi(2) / lambda_min;
    assert!((num(&c["rhs"]) - expected).abs() <= 1e-12 * expected, "{c}");
    assert_eq!(c["holds"], false);
    assert!(c.get("note").is_none_or(|n| n.is_null()), "{c}");
    // 100 > the tight k_g of the Puma (48.6) but not the textbook's (275).
    let k = condition(&v, "kp_exceeds_kg");
    assert_eq!(k["holds"], true);
    assert_eq!(k["textbook"]["holds"], false);
}

/// C.1–C.4 of Ch. 15 over Ex. 15.2's parameter box Ω: the textbook column reproduces the
/// book's numbers from Table 4.1's constants over Ω (C.3 0.12365 from k_g = 28.99017,
/// C.4 from k_C1 = 0.0862584), the tight column is more permissive, ε₀ = 0.12 passes and
/// the book's second experiment, ε₀ = 5, fails C.2–C.4 as the book says it does.
#[test]
fn adaptive_gravity_over_the_parameter_box_of_example_15_2() {
    let omega = "m2=0:2.898,I2=0:0.0125,lc2=0:0.02862";
    let args = [
        "check",
        "pelican",
        "--controller",
        "adaptive-gravity",
        "--param",
        omega,
    ];
    let v = json(&args);
    assert_eq!(v["holds"], true);
    assert_eq!(v["parameters"]["m2"], serde_json::json!([0.0, 2.898]));
    let c1 = condition(&v, "c1");
    assert!((c1["textbook"]["rhs"].as_f64().unwrap() - 28.99017).abs() < 1e-5);
    assert!(c1["rhs"].as_f64().unwrap() < 15.0);
    let c3 = condition(&v, "c3");
    assert_eq!(c3["relation"], "<");
    assert_eq!(c3["lhs"], 0.12);
    assert!((c3["textbook"]["rhs"].as_f64().unwrap() - 0.123653).abs() < 1e-6);
    assert!(c3["rhs"].as_f64().unwrap() > 1.8);
    let c2 = condition(&v, "c2");
    // λ_Max over Ω is 0.44135, below the book's 0.475: C.2 is above its 0.56055.
    assert!(c2["rhs"].as_f64().unwrap() > 0.56055);
    let mut five = args.to_vec();
    five.extend(["--eps0", "5"]);
    let v = json(&five);
    assert_eq!(v["holds"], false);
    for c in ["c2", "c3", "c4"] {
        assert_eq!(condition(&v, c)["holds"], false, "{c}");
    }
    let without = eldyn(&["check", "pelican", "--controller", "adaptive-gravity"]);
    assert_eq!(without.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&without.stderr).contains("--param"));
    let misplaced = eldyn(&["check", "pelican", "--controller", "pd", "--param", omega]);
    assert_eq!(misplaced.status.code(), Some(2));
}

/// The conditions of Moreno-Valenzuela et al. on the CITEDI arm, from eldyn's constants of
/// M̄, C̄ and F̄_v of (53)–(55) with Table 1's θ and the trajectory (57). Checked by hand:
/// μ₁ = 3.5√2 (‖q̇_d‖ of sin 3.5t on both joints), k_C1 = n²·θ5 by (23), γ₂ of (35) and
/// (37) λmin{F̄_v} = θ8 against k_C1μ₁. The verdicts are findings: (37) fails (the arm's
/// friction is far below k_C1μ₁), M̄ is not symmetric (K ≠ kI), with K_p = diag(7, 10)
/// λmin{K_p} is below γ₁, and (57) excites rank 6 of 8.
#[test]
fn output_feedback_conditions_on_the_citedi_arm() {
    let v = json(&[
        "check",
        "citedi",
        "--controller",
        "adaptive-output-feedback",
    ]);
    let k = &v["constants"];
    let (theta5, theta7, theta8) = (0.0227, 0.0141, 0.0139);
    let mu1 = num(&k["mu1"]);
    assert!((mu1 - 3.5 * 2f64.sqrt()).abs() < 1e-4, "μ₁ {mu1}");
    assert!((num(&k["k_C1"]) - 4.0 * theta5).abs() < 1e-12);
    let gamma2 = 2.0 * num(&k["k_C1"]) * mu1 + theta7;
    assert!((num(&k["gamma2"]) - gamma2).abs() < 1e-12);
    let friction = condition(&v, "friction");
    assert_eq!(friction["lhs"], theta8);
    assert!((num(&friction["rhs"]) - 4.0 * theta5 * mu1).abs() < 1e-12);
    assert_eq!(friction["holds"], false);
    assert_eq!(condition(&v, "identical_drives")["holds"], false);
    assert_eq!(condition(&v, "p")["holds"], true);
    assert_eq!(condition(&v, "kp_exceeds_gamma1")["holds"], false);
    assert_eq!(condition(&v, "excitation")["lhs"], 6.0);
    assert_eq!(v["holds"], false);
    // A larger K_p clears λmin{K_p} > γ₁ and Q₂; nothing else changes.
    let v = json(&[
        "check",
        "citedi",
        "--controller",
        "adaptive-output-feedback",
        "--kp",
        "20",
    ]);
    assert_eq!(condition(&v, "kp_exceeds_gamma1")["holds"], true);
    assert_eq!(condition(&v, "q2")["holds"], true);
    assert_eq!(condition(&v, "friction")["holds"], false);
    let bad = eldyn(&[
        "check",
        "citedi",
        "--controller",
        "adaptive-output-feedback",
        "--gamma",
        "2",
    ]);
    assert_eq!(bad.status.code(), Some(2));
}
