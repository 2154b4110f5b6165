//! `eldyn simulate citedi --controller adaptive-output-feedback | zdqk` (Moreno-Valenzuela
//! et al. (28)–(31) and (58)–(61) with the gains (62)–(67), (44)) and `eldyn excitation`.

use std::process::{Command, Output};

fn eldyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eldyn"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .expect("eldyn runs")
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = eldyn(&[args, &["--json"][..]].concat());
    assert!(
        out.status.success(),
        "{args:?}: stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object on stdout")
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("an array: {v}"))
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

fn three_digits(got: &[f64], want: &[f64], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}");
    for (g, w) in got.iter().zip(want) {
        assert!(
            (g - w).abs() <= 5e-3 * w.abs(),
            "{what}: got {got:?}, want {want:?} to three digits"
        );
    }
}

/// The window figures of docs/seed002.md, from the defaults (the paper's gains, (57),
/// q(0) = q̇(0) = 0, θ̂(0) = 0).
#[test]
fn both_laws_give_the_documented_window_figures() {
    for (law, max, min) in [
        (
            "adaptive-output-feedback",
            [0.00707, 0.01229],
            [-0.00730, -0.01247],
        ),
        ("zdqk", [0.00890, 0.01023], [-0.00906, -0.01039]),
    ] {
        let v = json(&[
            "simulate",
            "citedi",
            "--controller",
            law,
            "--t-end",
            "60",
            "--window",
            "20,60",
        ]);
        three_digits(&numbers(&v["window"]["max"]), &max, law);
        three_digits(&numbers(&v["window"]["min"]), &min, law);
        assert_eq!(numbers(&v["window"]["rms"]).len(), 2);
        let theta = numbers(&v["theta_hat"]);
        assert_eq!(theta.len(), 8, "{law}");
        assert!(
            theta.iter().all(|x| x.is_finite() && x.abs() < 0.5),
            "{law}: {theta:?}"
        );
        // The voltages stay below 1 V on the ideal plant (docs/seed002.md: 0.79 V at most).
        let u = numbers(&v["max_torque"]);
        assert!(u.iter().all(|x| *x > 0.1 && *x < 1.0), "{law}: {u:?}");
    }
}

#[test]
fn eps_and_the_filter_gains_are_options_and_foreign_gains_are_refused() {
    let base = [
        "simulate",
        "citedi",
        "--controller",
        "adaptive-output-feedback",
        "--t-end",
        "10",
    ];
    let a = json(&base);
    let b = json(&[&base[..], &["--eps", "0.05"]].concat());
    assert_ne!(
        a["theta_hat"], b["theta_hat"],
        "--eps changes the update law"
    );
    let out = eldyn(&["simulate", "citedi", "--controller", "zdqk", "--eps", "0.5"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--eps is not a gain of `zdqk`"));
    // RK4 with a step too long for K_f = 50 leaves |yᵢ| < 1: a reported error, not a NaN.
    let out = eldyn(&[
        "simulate",
        "citedi",
        "--controller",
        "zdqk",
        "--kf",
        "50",
        "--dt",
        "0.02",
        "--t-end",
        "5",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("`y` =") && err.contains("left the domain") && !err.contains("NaN"),
        "{err}"
    );
}

#[test]
fn csv_and_plot_carry_theta_hat() {
    let dir = std::env::temp_dir().join(format!("eldyn-seed002-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for law in ["adaptive-output-feedback", "zdqk"] {
        let csv = dir.join(format!("{law}.csv"));
        let svg = dir.join(format!("{law}.svg"));
        let out = eldyn(&[
            "simulate",
            "citedi",
            "--controller",
            law,
            "--t-end",
            "2",
            "--csv",
            csv.to_str().unwrap(),
            "--plot",
            svg.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = std::fs::read_to_string(&csv).unwrap();
        let header = text.lines().next().unwrap();
        for i in 1..=8 {
            assert!(header.contains(&format!("theta_hat.theta{i}")), "{header}");
        }
        // θ̂(0) = 0 (first row), and θ̂ moves.
        let rows: Vec<Vec<f64>> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        let col = header
            .split(',')
            .position(|h| h == "theta_hat.theta1")
            .unwrap();
        assert_eq!(rows[0][col], 0.0);
        assert!(rows.last().unwrap()[col] != 0.0);
        let plot = std::fs::read_to_string(&svg).unwrap();
        assert!(plot.contains("parameter estimate θ̂") && plot.contains("[V]"));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn combinations(v: &serde_json::Value) -> Vec<String> {
    v["unidentifiable"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["combination"].as_str().unwrap().to_string())
        .collect()
}

/// (57) moves both joints identically, so Y₁₁ = Y₁₃ and Y₂₄ = Y₂₆ along it: θ1 and θ3
/// (θ4 and θ6) enter only through their sum.
#[test]
fn excitation_of_57_on_the_citedi_arm() {
    let v = json(&["excitation", "citedi", "--t-end", "60"]);
    assert_eq!(v["robot"], "citedi");
    assert_eq!(v["rank"], 6);
    assert_eq!(combinations(&v), ["θ1 - θ3", "θ4 - θ6"]);
    let ev = numbers(&v["eigenvalues"]);
    assert_eq!(ev.len(), 8);
    assert!(ev.windows(2).all(|w| w[0] >= w[1]), "descending: {ev:?}");
    assert!(ev[5] > 1.0 && ev[6].abs() < 1e-9 * ev[0], "{ev:?}");
    assert_eq!(v["parameters"][0], "θ1");
    assert_eq!(v["parameters"].as_array().unwrap().len(), 8);
}

/// A set point excites only gravity: on the Pelican (unknown {m2, I2, lc2}, base
/// parameters m2·lc2² + I2, m2·lc2, m2) the inertia combination θ1 is invisible; on the
/// horizontal CITEDI arm nothing is.
#[test]
fn excitation_of_a_set_point_names_the_missing_combinations() {
    let v = json(&["excitation", "pelican", "--qd", "0.3,0.2", "--t-end", "5"]);
    assert_eq!(v["rank"], 2);
    assert_eq!(combinations(&v), ["θ1"]);
    assert_eq!(v["formulas"][0], "lc2^2*m2 + I2");
    let v = json(&["excitation", "citedi", "--qd", "0.3,0.2", "--t-end", "5"]);
    assert_eq!(v["rank"], 0);
    assert_eq!(combinations(&v).len(), 8);
    // The §5.4 trajectory excites all three Pelican parameters.
    let v = json(&["excitation", "pelican", "--trajectory", "textbook"]);
    assert_eq!(v["rank"], 3);
    assert!(combinations(&v).is_empty());
    let out = eldyn(&["excitation", "nosuchrobot"]);
    assert_eq!(out.status.code(), Some(2));
}

/// Sampled at the paper's 1 kHz (zero-order hold, backward rectangle rule for the states),
/// both laws stay within 6 % of their continuous window figures.
#[test]
fn sampling_at_1_khz_changes_the_window_figures_little() {
    for law in ["adaptive-output-feedback", "zdqk"] {
        let args = [
            "simulate",
            "citedi",
            "--controller",
            law,
            "--t-end",
            "60",
            "--window",
            "20,60",
        ];
        let c = json(&args);
        let s = json(&[&args[..], &["--sample-period", "0.001"]].concat());
        for key in ["max", "min"] {
            let (a, b) = (numbers(&c["window"][key]), numbers(&s["window"][key]));
            for (x, y) in a.iter().zip(&b) {
                assert!(x != y, "{law}: sampling changes something");
                assert!(
                    (x - y).abs() < 0.06 * x.abs(),
                    "{law} {key}: {a:?} vs {b:?}"
                );
            }
        }
    }
}
