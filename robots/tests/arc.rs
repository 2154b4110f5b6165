//! `eldyn simulate boom_crane --controller arc`: the set-up of Roy & Baldi §5 from the
//! command line, the disturbance options, reproducibility of the noisy CSV, the summary's
//! adaptive states and condition verdicts, the plot, and the errors.

use std::path::PathBuf;
use std::process::{Command, Output};

fn eldyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eldyn"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .expect("eldyn runs")
}

/// `eldyn simulate boom_crane --controller arc <args>`.
fn arc(args: &[&str]) -> Output {
    eldyn(&[&["simulate", "boom_crane", "--controller", "arc"][..], args].concat())
}

/// The JSON summary of a successful run.
fn summary(args: &[&str]) -> serde_json::Value {
    let out = arc(&[args, &["--json"][..]].concat());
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

/// A fresh scratch path for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("eldyn-arc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

const DEG: f64 = std::f64::consts::PI / 180.0;

#[test]
fn undisturbed_run_reproduces_the_runtime_figures_and_reports_the_adaptive_states() {
    let v = summary(&["--t-end", "40", "--window", "20,40", "--no-disturbance"]);
    // The same figures as the in-process run at h = 1e-4 (tests/tests/arc.rs): the CLI's
    // defaults are §5's set-up; its default step 1e-3 s changes them by < 1e-7.
    let w = &v["window"];
    let max = numbers(&w["max"]);
    let min = numbers(&w["min"]);
    let peak: Vec<f64> = max
        .iter()
        .zip(&min)
        .map(|(a, b)| a.abs().max(b.abs()))
        .collect();
    for (p, want) in peak.iter().zip([0.063421, 0.026535, 0.022811]) {
        assert!((p - want).abs() < 2e-5, "{peak:?}");
    }
    assert!(peak[0] < 5.0 * DEG && peak[1] < 0.05 && peak[2] < 3.0 * DEG);
    // Exactly zero torque on the swing.
    assert_eq!(numbers(&v["max_torque"])[2], 0.0);
    // Final adaptive states and the ranges over the run: θ̂ᵢ, γ start at 10.
    let theta = numbers(&v["adaptive"]["theta_hat"]);
    assert_eq!(theta.len(), 3);
    let gamma = v["adaptive"]["gamma"].as_f64().unwrap();
    assert!(gamma > 1.0 && gamma.is_finite(), "{v}");
    let ranges = &v["ranges"];
    for i in 0..3 {
        let r = numbers(&ranges["theta_hat"][i]);
        assert!(r[0] <= 10.0 && r[1] >= 10.0 && r[0] > 0.0, "{r:?}");
        assert!(r[0] <= theta[i] && theta[i] <= r[1]);
    }
    // The in-process run's max θ̂₀ is 367.12.
    assert!(
        (numbers(&ranges["theta_hat"][0])[1] - 367.12).abs() < 0.2,
        "{ranges}"
    );
    let rho = numbers(&ranges["rho"]);
    assert!(rho[0] > 0.0 && rho[1] > 700.0 && rho[1] < 900.0, "{rho:?}");
    assert!(v["disturbance"].is_null());
    // The verdicts: (21e)'s β = 3 > 3 fails, the rest hold.
    let conditions = v["conditions"].as_array().unwrap();
    assert_eq!(conditions.len(), 9);
    for c in conditions {
        let holds = c["holds"].as_bool().unwrap();
        assert_eq!(holds, c["name"] != "beta", "{c}");
    }
}

#[test]
fn the_default_run_is_noisy_and_the_same_seed_gives_the_same_csv() {
    let path = |name: &str| scratch(name).to_str().unwrap().to_string();
    let (a, b, c, d, e) = (
        path("seed5-a.csv"),
        path("seed5-b.csv"),
        path("seed6.csv"),
        path("default.csv"),
        path("seed0-hold.csv"),
    );
    let run = |extra: &[&str], csv: &str| {
        let out = arc(&[&["--t-end", "3", "--dt", "1e-4", "--csv", csv][..], extra].concat());
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        std::fs::read(csv).unwrap()
    };
    let first = run(&["--noise-seed", "5"], &a);
    let second = run(&["--noise-seed", "5"], &b);
    assert_eq!(first, second, "the same seed gives a byte-identical CSV");
    let other = run(&["--noise-seed", "6"], &c);
    assert_ne!(first, other, "another seed gives another CSV");
    // The default is seed 0 with a 1 ms hold: the same as giving them.
    let default = run(&[], &d);
    let explicit = run(&["--noise-seed", "0", "--noise-hold", "0.001"], &e);
    assert_eq!(default, explicit);
    assert_ne!(default, first);
    // The CSV: the swing torque is exactly 0, d_s is the same on every coordinate and is
    // held over 10 steps of 1e-4 s (the sine changes by < 1e-6 within a hold).
    let text = String::from_utf8(first).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (tau3, d1, d2, d3) = (col("tau.q3"), col("d_s.q1"), col("d_s.q2"), col("d_s.q3"));
    assert!(header.contains(&"rho") && header.contains(&"gamma"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 30_001);
    let mut noise_changes = 0;
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r[tau3], 0.0);
        assert_eq!(r[d1], r[d2]);
        assert_eq!(r[d1], r[d3]);
        if k > 0 {
            let jump = (r[d1] - rows[k - 1][d1]).abs();
            if k % 10 == 0 {
                noise_changes += usize::from(jump > 1e-6);
            } else {
                assert!(jump < 1e-6, "row {k}: {jump}");
            }
        }
    }
    assert!(noise_changes > 2900, "{noise_changes}");
}

#[test]
fn noise_options_change_the_run_and_the_summary_says_which_ran() {
    let v = summary(&["--t-end", "2", "--noise-seed", "3", "--noise-hold", "0.002"]);
    let d = &v["disturbance"];
    assert_eq!(d["noise"]["seed"], 3);
    assert_eq!(d["noise"]["hold"], 0.002);
    assert_eq!(d["noise"]["variance"], 0.002);
    assert_eq!(d["amplitude"], 0.1);
    assert_eq!(d["omega"], 0.01);
    // A Gaussian of σ = 0.0447 over 1000 samples exceeds 2.5σ somewhere.
    assert!(d["max_abs"].as_f64().unwrap() > 0.11, "{d}");
    let sine = summary(&["--t-end", "2", "--no-noise"]);
    assert!(sine["disturbance"]["noise"].is_null());
    // max |0.1 sin(0.01t)| on [0, 2] s.
    let m = sine["disturbance"]["max_abs"].as_f64().unwrap();
    assert!((m - 0.1 * (0.02f64).sin()).abs() < 1e-12, "{m}");
    let quiet = summary(&["--t-end", "2", "--no-disturbance"]);
    assert_ne!(sine["final_error"], quiet["final_error"]);
    assert_ne!(sine["final_error"], v["final_error"]);
}

#[test]
fn plot_has_the_panels_of_figs_2_and_3() {
    let svg = scratch("arc.svg");
    let out = arc(&["--t-end", "1", "--plot", svg.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg"));
    for title in [
        "q1, q3 [deg]",
        "q2 [m]",
        "|q̃| [deg]",
        "|q̃| [m]",
        "adaptive gains θ̂ᵢ (21a) and γ (21b)",
        "overall gain ρ (20)",
        "control input τ (8)",
    ] {
        assert!(text.contains(title), "{title}");
    }
    // The verdicts go to standard error.
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("[FAILS] beta"), "{err}");
    assert!(err.contains("[holds] assumption3"), "{err}");
}

#[test]
fn arc_errors_exit_2() {
    let cases: &[&[&str]] = &[
        &["simulate", "pelican", "--controller", "arc"],
        &[
            "simulate",
            "boom_crane",
            "--controller",
            "pd",
            "--noise-seed",
            "1",
        ],
        &["simulate", "boom_crane", "--controller", "pd", "--no-noise"],
        &[
            "simulate",
            "boom_crane",
            "--controller",
            "arc",
            "--noise-seed",
            "-1",
        ],
        &[
            "simulate",
            "boom_crane",
            "--controller",
            "arc",
            "--noise-hold",
            "0",
        ],
        &[
            "simulate",
            "boom_crane",
            "--controller",
            "arc",
            "--no-noise",
            "--noise-seed",
            "2",
        ],
        &[
            "simulate",
            "boom_crane",
            "--controller",
            "arc",
            "--no-noise",
            "--no-disturbance",
        ],
        &["simulate", "boom_crane", "--controller", "arc", "--kp", "1"],
        &[
            "simulate",
            "boom_crane",
            "--controller",
            "arc",
            "--torque-limit",
            "1",
        ],
        &["check", "boom_crane", "--controller", "arc"],
    ];
    for args in cases {
        let out = eldyn(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("error: "), "{args:?}: {err}");
    }
}
