//! The `eldyn` binary: output format, agreement with the closed forms, error handling.

use std::process::{Command, Output};

fn eldyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eldyn"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .expect("eldyn runs")
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().expect("a number")
}

#[test]
fn eval_pelican_json_matches_section_5_3_2() {
    let out = eldyn(&[
        "eval", "pelican", "--q", "0.3,-0.2", "--qd", "1,0.5", "--json",
    ]);
    let v = json(&out);
    assert_eq!(v["robot"], "pelican");
    assert_eq!(v["names"], serde_json::json!(["q1", "q2"]));
    let (l1, lc1, lc2, m1, m2, i1, i2, g) =
        (0.26, 0.0983, 0.0229, 6.5225, 2.0458, 0.1213, 0.0116, 9.81);
    let (q1, q2, qd1, qd2): (f64, f64, f64, f64) = (0.3, -0.2, 1.0, 0.5);
    let m11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * q2.cos()) + i1 + i2;
    let m12 = m2 * (lc2 * lc2 + l1 * lc2 * q2.cos()) + i2;
    let m22 = m2 * lc2 * lc2 + i2;
    let h = m2 * l1 * lc2 * q2.sin();
    let c = [[-h * qd2, -h * (qd1 + qd2)], [h * qd1, 0.0]];
    let g2 = m2 * lc2 * g * (q1 + q2).sin();
    let gv = [(m1 * lc1 + m2 * l1) * g * q1.sin() + g2, g2];
    let m = [[m11, m12], [m12, m22]];
    for i in 0..2 {
        for j in 0..2 {
            assert!((num(&v["M"][i][j]) - m[i][j]).abs() < 1e-12);
            assert!((num(&v["C"][i][j]) - c[i][j]).abs() < 1e-12);
        }
        assert!((num(&v["g"][i]) - gv[i]).abs() < 1e-12);
        // q̈ = 0: τ = C q̇ + g.
        let tau = c[i][0] * qd1 + c[i][1] * qd2 + gv[i];
        assert!((num(&v["tau"][i]) - tau).abs() < 1e-12);
    }
    // Keys in the documented order.
    let text = String::from_utf8(out.stdout).unwrap();
    let pos: Vec<usize> = [
        "\"robot\"",
        "\"names\"",
        "\"M\"",
        "\"C\"",
        "\"g\"",
        "\"tau\"",
    ]
    .iter()
    .map(|k| text.find(k).unwrap())
    .collect();
    assert!(pos.windows(2).all(|w| w[0] < w[1]), "{text}");
}

#[test]
fn eval_of_a_file_uses_the_interpreter_and_agrees() {
    let args = [
        "--q", "0.3,-0.2", "--qd", "1,0.5", "--qdd", "0.2,-1", "--json",
    ];
    let a = json(&eldyn(&[&["eval", "pelican"][..], &args].concat()));
    let b = json(&eldyn(
        &[&["eval", "robots/descriptions/pelican.toml"][..], &args].concat(),
    ));
    for key in ["M", "C", "g", "tau"] {
        let (x, y) = (a[key].to_string(), b[key].to_string());
        let xs: Vec<f64> = x
            .trim_matches(['[', ']'])
            .split([',', '[', ']'])
            .filter(|s| !s.is_empty())
            .map(|s| s.parse().unwrap())
            .collect();
        let ys: Vec<f64> = y
            .trim_matches(['[', ']'])
            .split([',', '[', ']'])
            .filter(|s| !s.is_empty())
            .map(|s| s.parse().unwrap())
            .collect();
        assert_eq!(xs.len(), ys.len());
        for (p, q) in xs.iter().zip(&ys) {
            assert!(
                (p - q).abs() <= 1e-13 * p.abs().max(1.0),
                "{key}: {p} vs {q}"
            );
        }
    }
}

/// A description whose every joint is fixed has no coordinates: `eval` needs no `--q` and
/// prints empty results, and `bounds` says why there is nothing to bound, without a panic.
#[test]
fn a_description_without_coordinates_evaluates_and_bounds_cleanly() {
    let file = "tests/fixtures/generated/all_fixed.urdf";
    let v = json(&eldyn(&["eval", file, "--json"]));
    assert_eq!(v["names"], serde_json::json!([]));
    for key in ["M", "C", "g", "tau"] {
        assert_eq!(v[key], serde_json::json!([]), "{key}");
    }
    let v = json(&eldyn(&["eval", file, "--q", "", "--qd", "", "--json"]));
    assert_eq!(v["M"], serde_json::json!([]));
    let v = json(&eldyn(&["bounds", file, "--json"]));
    assert_eq!(
        v["tight"]["lambda_min"]["unbounded"],
        "the model has no coordinates"
    );
    // A robot with coordinates still needs them.
    let out = eldyn(&[
        "eval",
        "robots/descriptions/ur5.urdf",
        "--q",
        "",
        "--qd",
        "0",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("expected 6 values, got 0"));
}

/// Constants that overflow double precision (a mass of 1e300 at 1e200 m gives a moment of
/// inertia of 1e700) are an error naming the entry, not a printed `inf`: `generate`
/// refuses the same file over its base parameter.
#[test]
fn eval_refuses_results_that_overflow() {
    let dir = std::env::temp_dir().join(format!("eldyn-cli-overflow-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("overflow.urdf");
    std::fs::write(
        &file,
        r#"<robot name="o"><link name="base"/>
  <link name="l1"><inertial><origin xyz="1e200 0 0"/><mass value="1e300"/>
    <inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j" type="continuous"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/></joint>
</robot>"#,
    )
    .unwrap();
    let path = file.to_str().unwrap();
    let out = eldyn(&["eval", path, "--q", "0.1", "--qd", "0.2"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&format!(
            "{path}: M[0] is not finite (inf) at the given state"
        )),
        "{err}"
    );
    assert!(out.stdout.is_empty());
    let out = eldyn(&["generate", path]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("is not finite (inf)"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Y θ of the base parameters against the interpreter's τ, and the number of base
/// parameters, for a description at one state away from its limits.
fn y_theta_against_tau(path: &str, state: &[&str]) -> usize {
    let y = json(&eldyn(
        &[&["regressor", path][..], state, &["--json"]].concat(),
    ));
    let e = json(&eldyn(&[&["eval", path][..], state, &["--json"]].concat()));
    let (got, want) = (y["tau"].as_array().unwrap(), e["tau"].as_array().unwrap());
    let scale = want
        .iter()
        .fold(0.0f64, |a, w| a.max(w.as_f64().unwrap().abs()));
    for (g, w) in got.iter().zip(want) {
        let (g, w) = (g.as_f64().unwrap(), w.as_f64().unwrap());
        assert!(
            (g - w).abs() <= 1e-12 * scale,
            "{path}: Y θ = {got:?}, τ = {want:?}"
        );
    }
    y["parameters"].as_array().unwrap().len()
}

/// Joint ranges that would blur the base-parameter reduction if its states were drawn
/// over them. A revolute joint whose `<limit>` has zero width (lower = upper = 0, the
/// specification's defaults) keeps the three base parameters of a pendulum (I_yy, m x,
/// m z); a mobile base written as joints with limits of ±999999 (as published files write
/// "unlimited") keeps the base parameters it has with limits of ±1. Y θ = τ holds away
/// from the limits either way.
#[test]
fn joint_ranges_do_not_blur_the_base_parameters() {
    let dir = std::env::temp_dir().join(format!("eldyn-cli-ranges-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, text: &str| {
        let file = dir.join(name);
        std::fs::write(&file, text).unwrap();
        file.to_str().unwrap().to_string()
    };
    let pendulum = write(
        "zero_limit.urdf",
        r#"<robot name="z"><link name="base"/>
  <link name="l1"><inertial><origin xyz="0.1 0 0.2"/><mass value="2"/>
    <inertia ixx="0.01" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="0" effort="1" velocity="1"/></joint>
</robot>"#,
    );
    let state = ["--q", "1", "--qd", "0.5", "--qdd", "-0.3"];
    assert_eq!(y_theta_against_tau(&pendulum, &state), 3);

    let link = |name: &str, xyz: &str, m: f64| {
        format!(
            r#"<link name="{name}"><inertial><origin xyz="{xyz}"/><mass value="{m}"/>
    <inertia ixx="0.02" iyy="0.03" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>"#
        )
    };
    let joint =
        |name: &str, ty: &str, parent: &str, child: &str, xyz: &str, axis: &str, limit: &str| {
            format!(
                r#"<joint name="{name}" type="{ty}"><parent link="{parent}"/><child link="{child}"/>
    <origin xyz="{xyz}"/><axis xyz="{axis}"/><limit {limit} effort="1" velocity="1"/></joint>"#
            )
        };
    let base = |wide: &str| {
        [
            r#"<robot name="mobile"><link name="base"/>"#.to_string(),
            link("l1", "0.05 0.02 0.1", 3.0),
            link("l2", "-0.08 0 0.2", 20.0),
            link("l3", "-0.1 0 0.3", 10.0),
            link("l4", "0.01 0 0.05", 2.0),
            link("l5", "0.05 0 0.02", 1.0),
            joint("turn", "revolute", "base", "l1", "0 0 0", "0 0 1", wide),
            joint("drive", "prismatic", "l1", "l2", "0 0 0", "1 0 0", wide),
            joint(
                "lift",
                "prismatic",
                "l2",
                "l3",
                "-0.09 0 0.38",
                "0 0 1",
                r#"lower="0" upper="0.386""#,
            )
            .replace("</joint>", r#"<dynamics damping="100"/></joint>"#),
            joint(
                "pan",
                "revolute",
                "l3",
                "l4",
                "0.05 0 0.6",
                "0 0 1",
                r#"lower="-1.57" upper="1.57""#,
            ),
            joint(
                "tilt",
                "revolute",
                "l4",
                "l5",
                "0.14 0 0.06",
                "0 1 0",
                r#"lower="-0.76" upper="1.45""#,
            ),
            "</robot>".to_string(),
        ]
        .join("\n")
    };
    let unlimited = write("unlimited.urdf", &base(r#"lower="-999999" upper="999999""#));
    let limited = write("limited.urdf", &base(r#"lower="-1" upper="1""#));
    let state = [
        "--q",
        "0.3,0.2,0.1,0.5,0.2",
        "--qd",
        "0.5,-0.4,0.3,0.2,0.1",
        "--qdd",
        "-0.3,0.2,0.1,0.3,-0.2",
    ];
    assert_eq!(
        y_theta_against_tau(&unlimited, &state),
        y_theta_against_tau(&limited, &state)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn list_names_every_bundled_robot() {
    let out = eldyn(&["list"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for name in ["pelican", "pendulum", "boom_crane"] {
        assert!(text.contains(name), "{text}");
    }
}

#[test]
fn generate_prints_the_module_and_bad_files_exit_with_code_2() {
    let out = eldyn(&["generate", "robots/descriptions/pendulum.toml"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.starts_with("// @generated by eldyn-codegen"));
    assert!(text.contains("impl Model<N> for Pendulum"));
    // Both costs of every function on standard error, in the same order.
    let err = String::from_utf8(out.stderr).unwrap();
    let list = |prefix: &str| -> Vec<String> {
        let line = err
            .lines()
            .find_map(|l| l.strip_prefix(prefix))
            .unwrap_or_else(|| panic!("no `{prefix}` line in {err}"));
        line.split(", ")
            .map(|f| f.split(' ').next().unwrap().to_string())
            .collect()
    };
    let functions = list("operations: ");
    assert!(functions.contains(&"coriolis".to_string()), "{err}");
    assert_eq!(list("arithmetic: "), functions, "{err}");

    let out = eldyn(&["generate", "tests/fixtures/bad/unknown_symbol.toml"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("tests/fixtures/bad/unknown_symbol.toml:11:16"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn usage_errors_exit_with_code_2() {
    for args in [
        &["eval", "no_such_robot", "--q", "0", "--qd", "0"][..],
        &["eval", "pelican", "--q", "0.1", "--qd", "0,0"],
        &["eval", "pelican", "--q", "0,nan", "--qd", "0,0"],
        &["eval", "pelican", "--q", "0,0"],
        &["eval", "pelican", "--bogus", "1"],
        &["frobnicate"],
        &["generate", "does/not/exist.toml"],
    ] {
        let out = eldyn(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(err.starts_with("error: "), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn eval_of_a_urdf_file_reports_joint_names_in_tree_order_and_matches_the_bundled_module() {
    let args = [
        "--q",
        "0.1,-0.5,0.7,0.2,-0.3,0.4",
        "--qd",
        "0.3,0.2,-0.1,0.5,0.4,-0.6",
        "--json",
    ];
    let file = json(&eldyn(
        &[&["eval", "robots/descriptions/ur5.urdf"][..], &args].concat(),
    ));
    let bundled = json(&eldyn(&[&["eval", "ur5"][..], &args].concat()));
    assert_eq!(file["names"], bundled["names"]);
    let names: Vec<&str> = file["names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(names.len(), 6);
    assert!(names[0].contains("shoulder_pan"), "{names:?}");
    for key in ["M", "C"] {
        for i in 0..6 {
            for j in 0..6 {
                let (a, b) = (num(&file[key][i][j]), num(&bundled[key][i][j]));
                assert!(
                    (a - b).abs() < 1e-12 * a.abs().max(1.0),
                    "{key}[{i}][{j}]: {a} vs {b}"
                );
            }
        }
    }
}

#[test]
fn bench_json_has_the_documented_shape() {
    let v = json(&eldyn(&["bench", "pelican", "--json"]));
    assert_eq!(v["robot"], "pelican");
    for part in ["generated", "reference"] {
        for key in ["M", "C", "g", "tau"] {
            let t = num(&v[part][key]);
            assert!(t > 0.0 && t.is_finite(), "{part}.{key} = {t}");
        }
    }
    // Both costs of the Pelican's functions, as its module lists them.
    let i = eldyn_robots::MODULE_NAMES
        .iter()
        .position(|m| *m == "pelican")
        .unwrap();
    for (key, list) in [
        ("operations", eldyn_robots::OPERATIONS[i]),
        ("arithmetic", eldyn_robots::ARITHMETIC[i]),
    ] {
        for (f, k) in list {
            assert_eq!(num(&v[key][*f]), *k as f64, "{key}.{f}");
        }
    }
    assert_eq!(eldyn(&["bench", "nonexistent"]).status.code(), Some(2));
}

#[test]
fn bounds_json_reproduces_table_5_2_and_has_the_documented_shape() {
    let v = json(&eldyn(&[
        "bounds",
        "pelican",
        "--qd-max",
        "2.33",
        "--qdd-max",
        "9.52",
        "--json",
    ]));
    assert_eq!(v["robot"], "pelican");
    assert_eq!(v["domain"].as_array().unwrap().len(), 2);
    let c = |part: &str, key: &str| num(&v[part][key]["certified"]);
    let s = |part: &str, key: &str| num(&v[part][key]["sampled"]);
    let round4 = |x: f64| (x * 1e4).round() / 1e4;
    assert_eq!(round4(c("textbook", "beta")), 0.7193);
    assert_eq!(round4(c("textbook", "kM")), 0.0974);
    assert_eq!(round4(c("textbook", "kC1")), 0.0487);
    assert_eq!(round4(c("textbook", "kC2")), 0.0974);
    assert!((c("textbook", "kg") - 23.9348).abs() < 1e-3);
    for key in [
        "lambda_max",
        "kM",
        "kM_prime",
        "kC1",
        "kC2",
        "kg",
        "k_prime",
    ] {
        assert!(s("tight", key) <= c("tight", key), "{key}");
    }
    assert!(c("tight", "lambda_min") <= s("tight", "lambda_min"));
    for key in ["s1", "s2", "kh1", "kh2"] {
        assert!(c("residual", key) > 0.0, "{key}");
    }
    let only = json(&eldyn(&[
        "bounds", "pendulum", "--method", "tight", "--json",
    ]));
    assert!(only.get("textbook").is_none() && only.get("tight").is_some());
    // The pendulum: k_g = mgl = 1 and k' = 1 exactly (up to outward rounding).
    assert!((num(&only["tight"]["kg"]["certified"]) - 1.0).abs() < 1e-9);
    assert!((num(&only["tight"]["k_prime"]["certified"]) - 1.0).abs() < 1e-9);
    // A search stopped by the work limit is named, with what to do about it.
    let text = eldyn(&[
        "bounds",
        "pelican",
        "--method",
        "tight",
        "--max-boxes",
        "50",
    ]);
    assert!(text.status.success());
    let text = String::from_utf8(text.stdout).expect("UTF-8");
    let note = text
        .lines()
        .find(|l| l.starts_with("stopped at the work limit of 50 boxes"))
        .unwrap_or_else(|| panic!("no work-limit note in\n{text}"));
    assert!(
        note.contains("tight.kC1") && !note.contains("textbook."),
        "{note}"
    );
    assert!(text.contains("raise --max-boxes"));
    let converged = eldyn(&["bounds", "pendulum"]);
    assert!(!String::from_utf8(converged.stdout)
        .expect("UTF-8")
        .contains("work limit"));
    assert_eq!(eldyn(&["bounds", "nonexistent"]).status.code(), Some(2));
    assert_eq!(
        eldyn(&["bounds", "pelican", "--method", "loose"])
            .status
            .code(),
        Some(2)
    );
}

/// `--param` certifies the constants over a parameter box as well: the Ex. 15.2 set Ω
/// gives the book's k_C1 = n² m̄₂ l₁ l̄_c2 and k_g = n(m₁l_c1 + m̄₂l₁ + m̄₂l̄_c2)g, both larger
/// than at the nominal values; a wrong name or interval is an error naming it.
#[test]
fn bounds_over_a_parameter_box() {
    let omega = "m2=0:2.898,I2=0:0.0125,lc2=0:0.02862";
    let v = json(&eldyn(&[
        "bounds", "pelican", "--method", "textbook", "--param", omega, "--json",
    ]));
    assert_eq!(v["parameters"]["m2"], serde_json::json!([0.0, 2.898]));
    assert_eq!(v["parameters"]["lc2"], serde_json::json!([0.0, 0.02862]));
    assert!((num(&v["textbook"]["kC1"]["certified"]) - 0.0862584).abs() < 1e-7);
    assert!((num(&v["textbook"]["kg"]["certified"]) - 28.99017).abs() < 1e-5);
    let nominal = json(&eldyn(&[
        "bounds", "pelican", "--method", "textbook", "--json",
    ]));
    assert_eq!(nominal["parameters"], serde_json::json!({}));
    assert!(num(&nominal["textbook"]["kg"]["certified"]) < 28.0);
    for (param, needle) in [
        ("m9=0:1", "no parameter `m9`"),
        ("m2=3:1", "`m2`"),
        ("m2", "expected name=lo:hi"),
        ("m2=0:1,m2=0:2", "given twice"),
    ] {
        let out = eldyn(&["bounds", "pelican", "--param", param]);
        assert_eq!(out.status.code(), Some(2), "{param}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{param}: {err}");
    }
    let out = eldyn(&["bounds", "pelican", "--param", omega, "--write"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn gravity_of_a_tree_can_be_set_by_the_generator_call() {
    let base = [
        "eval",
        "robots/descriptions/pelican.urdf",
        "--q",
        "0.4,0.5",
        "--qd",
        "0,0",
        "--json",
    ];
    let default = json(&eldyn(&base));
    let doubled = json(&eldyn(&[&base[..], &["--gravity", "0,0,-19.62"]].concat()));
    let off = json(&eldyn(&[&base[..], &["--gravity", "0,0,0"]].concat()));
    for i in 0..2 {
        let g = num(&default["g"][i]);
        assert!(g.abs() > 0.1);
        assert!((num(&doubled["g"][i]) - 2.0 * g).abs() < 1e-12, "g[{i}]");
        assert!(num(&off["g"][i]).abs() < 1e-15, "g[{i}] without gravity");
    }
    let gen = eldyn(&[
        "generate",
        "robots/descriptions/pelican.urdf",
        "--gravity",
        "0,0,-1.62",
    ]);
    assert!(gen.status.success());
    assert!(String::from_utf8(gen.stdout).unwrap().contains("1.62"));
    assert_eq!(
        eldyn(&[
            "eval",
            "pelican",
            "--q",
            "0,0",
            "--qd",
            "0,0",
            "--gravity",
            "0,0,-1"
        ])
        .status
        .code(),
        Some(2)
    );
    assert_eq!(
        eldyn(&[
            "generate",
            "robots/descriptions/pelican.urdf",
            "--gravity",
            "0,nan,0"
        ])
        .status
        .code(),
        Some(2)
    );
}

/// `eldyn regressor`: the documented JSON, τ = Yθ + κ_Y equal to `eldyn eval`'s τ, the
/// generated code and the interpreter agreeing, and `--unknown` choosing the set.
#[test]
fn regressor_json_reproduces_eval_and_the_base_set() {
    let state = ["--q", "0.3,-0.2", "--qd", "1,0.5", "--qdd", "0.1,0.2"];
    let eval = json(&eldyn(
        &[&["eval", "pelican"][..], &state, &["--json"]].concat(),
    ));
    let gen = json(&eldyn(
        &[&["regressor", "pelican"][..], &state, &["--json"]].concat(),
    ));
    let keys: Vec<&str> = gen
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    assert_eq!(
        keys,
        [
            "robot",
            "names",
            "parameters",
            "Y",
            "tau",
            "nominal",
            "unknown"
        ]
    );
    assert_eq!(gen["parameters"][2]["formula"], "m2");
    assert_eq!(gen["Y"].as_array().unwrap().len(), 2);
    assert_eq!(gen["Y"][0].as_array().unwrap().len(), 3);
    for k in 0..2 {
        let (a, b) = (num(&gen["tau"][k]), num(&eval["tau"][k]));
        assert!((a - b).abs() < 1e-12 * (1.0 + b.abs()), "τ{k}: {a} vs {b}");
    }
    // The interpreter on the same description, through --unknown with the default set.
    let interp = json(&eldyn(
        &[
            &["regressor", "pelican", "--unknown", "m2,I2,lc2"][..],
            &state,
            &["--json"],
        ]
        .concat(),
    ));
    for r in 0..2 {
        for c in 0..3 {
            let (a, b) = (num(&gen["Y"][r][c]), num(&interp["Y"][r][c]));
            assert!((a - b).abs() < 1e-13 * (1.0 + b.abs()));
        }
    }
    // Every dynamic parameter unknown: the four base parameters, same τ, no nominal part.
    let all = json(&eldyn(
        &[
            &["regressor", "pelican", "--unknown", "m1,lc1,I1,m2,lc2,I2"][..],
            &state,
            &["--json"],
        ]
        .concat(),
    ));
    assert_eq!(all["parameters"].as_array().unwrap().len(), 4);
    assert_eq!(all["parameters"][2]["formula"], "lc1*m1 + 0.26*m2");
    for k in 0..2 {
        assert!((num(&all["tau"][k]) - num(&eval["tau"][k])).abs() < 1e-12);
        assert_eq!(num(&all["nominal"][k]), 0.0);
    }
    // Trees: a link name as the unknown set. With the rest of the arm known, all ten
    // inertial parameters of the last link are identifiable (as in payload
    // identification), and τ still agrees.
    let ur5_state = [
        "--q",
        "0.1,0.2,0.3,0.4,0.5,0.6",
        "--qd",
        "0.1,-0.2,0.3,-0.4,0.5,-0.6",
    ];
    let eval = json(&eldyn(
        &[&["eval", "ur5"][..], &ur5_state, &["--json"]].concat(),
    ));
    let one = json(&eldyn(
        &[
            &["regressor", "ur5", "--unknown", "wrist_3_link"][..],
            &ur5_state,
            &["--json"],
        ]
        .concat(),
    ));
    assert_eq!(one["parameters"].as_array().unwrap().len(), 10);
    assert_eq!(one["unknown"], serde_json::json!(["wrist_3_link"]));
    for k in 0..6 {
        let (a, b) = (num(&one["tau"][k]), num(&eval["tau"][k]));
        assert!((a - b).abs() < 1e-10 * (1.0 + b.abs()), "τ{k}: {a} vs {b}");
    }
}

#[test]
fn regressor_errors_are_located_and_exit_2() {
    for (args, expect) in [
        (
            &["regressor", "pelican", "--unknown", "nope"][..],
            "`nope` is not a parameter",
        ),
        (
            &["regressor", "ur5", "--unknown", "nope"][..],
            "`nope` is not a moving link",
        ),
        (
            &["regressor", "pelican", "--q", "1,2,3"][..],
            "--q: expected 2 values",
        ),
        (&["regressor", "no_such_robot"][..], "unknown robot"),
    ] {
        let out = eldyn(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(expect), "{args:?}: {err}");
        assert!(!err.contains("panicked"));
    }
}

#[test]
fn the_example_crates_arm_has_the_closed_form_inertia_and_current_bounds() {
    // examples/arm-controller/arm.urdf: shoulder and elbow about y, links of 0.4 m, the
    // upper arm (1.5 kg, I_yy 0.022) and the forearm (1 kg, I_yy 0.014) with their centres
    // of mass at 0.2 m, a 0.5 kg load (I_yy 0.0005) at the end of the forearm.
    // M depends on the elbow angle q3 = 0.8 only.
    let q3: f64 = 0.8;
    let out = eldyn(&[
        "eval",
        "examples/arm-controller/arm.urdf",
        "--q",
        "0.3,-0.5,0.8",
        "--qd",
        "0,0,0",
        "--json",
    ]);
    let v = json(&out);
    assert_eq!(
        v["names"],
        serde_json::json!(["turret", "shoulder", "elbow"])
    );
    let l1 = 0.4;
    // (I_yy, m, distance from the elbow) of the bodies after the elbow.
    let forearm = [(0.014, 1.0, 0.2), (0.0005, 0.5, 0.4)];
    let m33: f64 = forearm.iter().map(|(i, m, r)| i + m * r * r).sum();
    let m23: f64 = forearm
        .iter()
        .map(|(i, m, r)| i + m * (r * r + l1 * r * q3.cos()))
        .sum();
    let m22: f64 = 0.022
        + 1.5 * 0.2 * 0.2
        + forearm
            .iter()
            .map(|(i, m, r)| i + m * (l1 * l1 + r * r + 2.0 * l1 * r * q3.cos()))
            .sum::<f64>();
    assert!((num(&v["M"][2][2]) - m33).abs() < 1e-12, "{}", v["M"]);
    assert!((num(&v["M"][1][2]) - m23).abs() < 1e-12, "{}", v["M"]);
    assert!((num(&v["M"][1][1]) - m22).abs() < 1e-12, "{}", v["M"]);
    // The turret does not couple with the planar joints in this symmetric arm.
    assert!(num(&v["M"][0][1]).abs() < 1e-12 && num(&v["M"][0][2]).abs() < 1e-12);
    // The bounds file shipped with the example matches its description.
    let dir = std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/arm-controller"
    ));
    let bytes = std::fs::read(dir.join("arm.urdf")).unwrap();
    let stored = std::fs::read_to_string(dir.join("arm.bounds.toml")).unwrap();
    let parsed = eldyn_codegen::bounds_file::parse(&stored, "arm.bounds.toml").unwrap();
    assert_eq!(
        parsed.provenance.hash,
        eldyn_codegen::bounds_file::description_hash(&bytes)
    );
}

#[test]
fn bounds_write_stores_the_constants_beside_the_description() {
    let dir = std::env::temp_dir().join(format!("eldyn-cli-bounds-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let root = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/descriptions"));
    std::fs::copy(root.join("pendulum.toml"), dir.join("pendulum.toml")).unwrap();
    let file = dir.join("pendulum.toml");
    let out = eldyn(&["bounds", file.to_str().unwrap(), "--write"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("wrote ") && err.contains("pendulum.bounds.toml"),
        "{err}"
    );
    // The same description gives the same bytes as the committed file.
    assert_eq!(
        std::fs::read_to_string(dir.join("pendulum.bounds.toml")).unwrap(),
        std::fs::read_to_string(root.join("pendulum.bounds.toml")).unwrap()
    );
    for bad in [&["--method", "textbook"][..], &["--qd-max", "1"]] {
        let mut args = vec!["bounds", file.to_str().unwrap(), "--write"];
        args.extend_from_slice(bad);
        let out = eldyn(&args);
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
        assert!(String::from_utf8_lossy(&out.stderr).starts_with("error: --write"));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// M(q) = 1 − 1.0001 sin²⁵⁶q is positive except within about 9e-4 of q = ±π/2, where it
/// reaches −1e-4: a region narrow enough to pass between the loader's sampled
/// configurations, and not between the bounds search's. `eldyn bounds` warns that
/// Property 4.1 fails and `--write` stores nothing; over parameter ranges that let M
/// change sign (the pendulum's J from −1 to 2) the warning names the ranges.
#[test]
fn bounds_warn_when_m_is_not_positive_definite_over_the_domain() {
    let dir = std::env::temp_dir().join(format!("eldyn-cli-indefinite-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("narrow.toml");
    std::fs::write(
        &file,
        "name = \"narrow\"\npotential = \"0\"\n[[coordinates]]\nname = \"q\"\n\
         type = \"revolute\"\n[mass]\nq.q = \"1 - 1.0001*(sin(q)^64)^4\"\n",
    )
    .unwrap();
    let path = file.to_str().unwrap();
    let out = eldyn(&["bounds", path, "--json"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("M(q) is not positive definite over the domain: its smallest eigenvalue is -"),
        "{err}"
    );
    let v = json(&out);
    let lmin = num(&v["tight"]["lambda_min"]["sampled"]);
    assert!((lmin + 1e-4).abs() < 1e-9, "sampled λmin {lmin}");
    let out = eldyn(&["bounds", path, "--write"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("nothing is written"), "{err}");
    assert!(!dir.join("narrow.bounds.toml").exists());
    let _ = std::fs::remove_dir_all(&dir);

    let out = eldyn(&["bounds", "pendulum", "--param", "J=-1:2"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("not positive definite over the domain and the parameter ranges")
            && err.contains("the ranges of --param"),
        "{err}"
    );
    let out = eldyn(&["bounds", "pendulum", "--param", "J=0.5:2"]);
    assert!(out.status.success());
    assert!(!String::from_utf8_lossy(&out.stderr).contains("warning"));
    // A tree's M is positive semidefinite by construction, but not over a mass range that
    // crosses zero; over its own values the URDF Pelican warns of nothing.
    let out = eldyn(&["bounds", "pelican_urdf", "--param", "link2_mass=-3:3"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("not positive definite over the domain and the parameter ranges"),
        "{err}"
    );
    let out = eldyn(&["bounds", "pelican_urdf"]);
    assert!(out.status.success());
    assert!(!String::from_utf8_lossy(&out.stderr).contains("warning"));
}

/// Explicit-form models are bounded from the matrices they give: cᵢⱼₖ = ∂C̄_kj/∂q̇ᵢ,
/// ∂M̄/∂q, and the eigenvalues of the symmetric part M̄* of a non-symmetric M̄ (10) of
/// Moreno-Valenzuela et al. By hand for the CITEDI arm (53)–(54): β = n(θ1 + 2θ2),
/// k_M = k_C1 = n²θ5, k_C2 = n³θ5, and λmax{M̄*} is attained at q₂ = 0. `--write` is
/// refused: the runtime's BOUNDS assume a symmetric M.
#[test]
fn bounds_of_explicit_form_models() {
    let v = json(&eldyn(&[
        "bounds",
        "robots/descriptions/citedi.toml",
        "--json",
    ]));
    let (t1, t2, t3, t4, t5, t6) = (0.0480, 0.0038, 0.0033, 0.0157, 0.0227, 0.0166);
    let c = |x: &serde_json::Value| num(&x["certified"]);
    assert!((c(&v["textbook"]["beta"]) - 2.0 * (t1 + 2.0 * t2)).abs() < 1e-12);
    assert!((c(&v["textbook"]["kM"]) - 4.0 * t5).abs() < 1e-12);
    assert!((c(&v["textbook"]["kC1"]) - 4.0 * t5).abs() < 1e-12);
    assert!((c(&v["textbook"]["kC2"]) - 8.0 * t5).abs() < 1e-12);
    let (a, b, d) = (t1 + 2.0 * t2, 0.5 * (t3 + t2 + t4 + t5), t6);
    let top = 0.5 * (a + d) + (0.25 * (a - d) * (a - d) + b * b).sqrt();
    let lmax = c(&v["tight"]["lambda_max"]);
    assert!(top <= lmax && lmax < top * (1.0 + 1e-3), "{top} vs {lmax}");
    assert!(c(&v["tight"]["lambda_min"]) > 0.0);
    let out = eldyn(&["bounds", "robots/descriptions/citedi.toml", "--write"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("citedi.toml") && err.contains("explicit-form"),
        "{err}"
    );
}

#[test]
fn help_after_a_command_prints_the_usage() {
    for cmd in ["bench", "bounds", "simulate", "check"] {
        let out = eldyn(&[cmd, "--help"]);
        assert!(out.status.success(), "{cmd} --help: {out:?}");
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(text.contains("eldyn bench"), "{cmd} --help: {text}");
    }
}

/// A reader that stops early (`eldyn generate … | head`) ends the program quietly with
/// exit code 141 instead of a panic and a backtrace.
#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_eldyn"))
        .args(["generate", "robots/descriptions/panda.urdf"])
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("eldyn runs");
    // Close the read end before the ~400 KB of output fit in the pipe.
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("eldyn ends");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(141), "stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// The M block of `eldyn eval`'s text output, parsed back into numbers.
fn printed_m(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .skip_while(|l| *l != "M =")
        .skip(1)
        .take_while(|l| l.starts_with("  ["))
        .map(|l| {
            l.trim()
                .trim_start_matches('[')
                .trim_end_matches(']')
                .split_whitespace()
                .map(|c| c.parse().expect("a number"))
                .collect()
        })
        .collect()
}

/// Text output keeps the digits that matter at every scale: the bundled UR5 prints M with
/// eight decimals, the same arm scaled down a millionfold (masses and inertias, so M is a
/// millionth) in scientific notation with six significant digits instead of rows of zeros.
#[test]
fn eval_text_keeps_significant_digits_of_small_and_large_matrices() {
    let state = ["--q", "0.1,-0.5,0.7,0.2,-0.3,0.4", "--qd", "0,0,0,0,0,0"];
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let ur5 = std::fs::read_to_string(format!("{root}/robots/descriptions/ur5.urdf")).unwrap();
    // Every mass and moment of inertia a millionth: M scales by 1e-6.
    let scaled = scale_attributes(&ur5, &["value", "ixx", "ixy", "ixz", "iyy", "iyz", "izz"]);
    let dir = std::env::temp_dir().join(format!("eldyn-cli-micro-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let micro = dir.join("micro_ur5.urdf");
    std::fs::write(&micro, scaled).unwrap();
    let micro = micro.to_str().unwrap();
    for (file, fixed) in [("robots/descriptions/ur5.urdf", true), (micro, false)] {
        let exact = json(&eldyn(&[&["eval", file][..], &state, &["--json"]].concat()));
        let out = eldyn(&[&["eval", file][..], &state].concat());
        assert!(out.status.success());
        let text = String::from_utf8(out.stdout).unwrap();
        let m = printed_m(&text);
        assert_eq!(m.len(), 6, "{text}");
        let largest = (0..36)
            .map(|k| num(&exact["M"][k / 6][k % 6]).abs())
            .fold(0.0, f64::max);
        for (i, row) in m.iter().enumerate() {
            for (j, &x) in row.iter().enumerate() {
                let e = num(&exact["M"][i][j]);
                let err = (x - e).abs();
                if fixed {
                    assert!(err <= 5e-9, "{file}: M[{i}][{j}] printed {x}, is {e}");
                } else {
                    assert!(
                        err <= 5e-7 * e.abs(),
                        "{file}: M[{i}][{j}] printed {x}, is {e}"
                    );
                }
            }
        }
        // The scaled arm: a millionth of the bundled one's largest entry, and not zeros.
        if !fixed {
            assert!((1e-7..1e-5).contains(&largest), "{largest}");
            assert!(text.contains("e-6"), "{text}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `text` with every number in the named attributes multiplied by 1e-6.
fn scale_attributes(text: &str, attributes: &[&str]) -> String {
    let mut out = String::new();
    let mut rest = text;
    'scan: while !rest.is_empty() {
        for a in attributes {
            let key = format!(" {a}=\"");
            if rest.starts_with(&key) {
                let end = rest[key.len()..].find('"').unwrap() + key.len();
                let v: f64 = rest[key.len()..end].trim().parse().unwrap();
                out.push_str(&format!("{key}{:e}", v * 1e-6));
                rest = &rest[end..];
                continue 'scan;
            }
        }
        let c = rest.chars().next().unwrap();
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    out
}

#[test]
fn a_description_with_a_massless_joint_is_warned_about_and_bounded_exactly() {
    // The bundled Pelican URDF with a pan joint carrying a camera without <inertial>.
    let dir = std::env::temp_dir().join(format!("eldyn-cli-massless-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let arm = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/descriptions/pelican.urdf"
    ))
    .unwrap();
    let tip = arm.rfind("</robot>").unwrap();
    let camera = r#"  <joint name="pan" type="continuous"><parent link="link2"/><child link="camera"/>
    <origin xyz="0.1 0 0"/><axis xyz="1 0 0"/></joint>
  <link name="camera"/>
"#;
    let file = dir.join("arm.urdf");
    std::fs::write(&file, format!("{}{camera}{}", &arm[..tip], &arm[tip..])).unwrap();
    let file = file.to_str().unwrap();
    let warning = format!(
        "warning: {file}: coordinate pan moves no mass: M(q) has a zero row and column for it"
    );
    let eval = [
        "eval",
        file,
        "--q",
        "0.3,-0.2,1",
        "--qd",
        "1,0.5,2",
        "--json",
    ];
    let mut outputs = Vec::new();
    for args in [&["generate", file][..], &eval[..]] {
        let out = eldyn(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{args:?}: {stderr}");
        assert!(stderr.starts_with(&warning), "{args:?}: {stderr}");
        outputs.push(out);
    }
    let v = json(&outputs[1]);
    for k in 0..3 {
        assert_eq!(num(&v["M"][2][k]), 0.0);
        assert_eq!(num(&v["M"][k][2]), 0.0);
    }
    assert!(num(&v["M"][1][1]) > 0.01);
    let out = eldyn(&["bounds", file, "--method", "tight", "--json"]);
    let v = json(&out);
    assert_eq!(
        v["tight"]["lambda_min"]["certified"],
        serde_json::json!(0.0)
    );
    assert!(String::from_utf8_lossy(&out.stderr).starts_with(&warning));
    let out = eldyn(&["bounds", file, "--method", "tight"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("lambda_min is exactly 0: some coordinate moves no mass"),
        "{text}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bounds_of_a_slide_without_limits_certify_lambda_min_from_the_floor() {
    // The telescope's slide has no limits: λmax{M} does not exist, λmin{M} is the
    // configuration-independent bound.
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/unlimited/telescope.dh.toml");
    let path = file.to_str().unwrap();
    let v = json(&eldyn(&["bounds", path, "--max-boxes", "20", "--json"]));
    assert!(v["tight"]["lambda_max"]["unbounded"].is_string(), "{v}");
    let lambda_min = &v["tight"]["lambda_min"];
    assert!(num(&lambda_min["certified"]) > 0.0, "{v}");
    assert!(
        num(&lambda_min["sampled"]) >= num(&lambda_min["certified"]),
        "{v}"
    );
    let out = eldyn(&["bounds", path, "--max-boxes", "20"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success()
            && text.contains(
                "lambda_min is the bound from the bodies' masses and rotational inertias"
            ),
        "{text}"
    );
}

#[test]
fn bounds_says_when_lambda_min_comes_from_the_masses_and_rotational_inertias() {
    let line = "lambda_min is the bound from the bodies' masses and rotational inertias";
    let out = eldyn(&["bounds", "puma560", "--max-boxes", "10"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success() && text.contains(line), "{text}");
    let v = json(&eldyn(&[
        "bounds",
        "puma560",
        "--max-boxes",
        "10",
        "--json",
    ]));
    let lambda_min = num(&v["tight"]["lambda_min"]["certified"]);
    assert!((3e-5..3.9e-5).contains(&lambda_min), "{lambda_min}");
    // The Pelican's search converges above that bound, and says nothing.
    let out = eldyn(&["bounds", "pelican_urdf", "--method", "tight"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success() && !text.contains(line), "{text}");
}
