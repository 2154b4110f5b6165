//! `eldyn simulate`: closed-loop results against the textbook digest's computed values,
//! the CSV and SVG outputs, the defaults, and error handling.

use std::path::PathBuf;
use std::process::{Command, Output};

/// q_d = (π/10, π/30) of Ex. 6.3, 7.1, 9.2 and 13.1.
const PELICAN_QD: &str = "0.3141592653589793,0.10471975511965977";

fn eldyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eldyn"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .expect("eldyn runs")
}

fn simulate(args: &[&str]) -> Output {
    eldyn(&[&["simulate"][..], args].concat())
}

/// The JSON summary of a successful run.
fn summary(args: &[&str]) -> serde_json::Value {
    let out = simulate(&[args, &["--json"][..]].concat());
    assert!(
        out.status.success(),
        "{args:?}: stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object on stdout")
}

fn numbers(v: &serde_json::Value, key: &str) -> Vec<f64> {
    v[key]
        .as_array()
        .unwrap_or_else(|| panic!("`{key}` is an array in {v}"))
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

fn assert_near(got: &[f64], want: &[f64], tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: {got:?}");
    for (g, w) in got.iter().zip(want) {
        assert!(
            (g - w).abs() <= tol,
            "{what}: got {got:?}, want {want:?} ± {tol}"
        );
    }
}

/// A fresh scratch path for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("eldyn-simulate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn pelican_pd_without_gravity_compensation_settles_at_the_ex_6_3_equilibrium() {
    // Ex. 6.3 (frictionless model): q̃* = (0.09010444, 0.00487568), unique since 30 > k_g.
    let v = summary(&[
        "pelican",
        "--controller",
        "pd",
        "--kp",
        "30",
        "--kv",
        "7,3",
        "--qd",
        PELICAN_QD,
        "--t-end",
        "20",
    ]);
    assert_near(
        &numbers(&v, "final_error"),
        &[0.09010444, 0.00487568],
        1e-5,
        "final q̃",
    );
    // From rest at q = 0 the largest error is the initial one, q̃(0) = q_d, and the largest
    // torque is τ(0) = K_p q_d.
    let qd = [std::f64::consts::PI / 10.0, std::f64::consts::PI / 30.0];
    assert_near(&numbers(&v, "max_error"), &qd, 1e-15, "max |q̃|");
    assert_near(
        &numbers(&v, "max_torque"),
        &[30.0 * qd[0], 30.0 * qd[1]],
        1e-12,
        "max |τ|",
    );
    let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
    assert_eq!(keys, ["final_error", "max_error", "max_torque"]);
}

#[test]
fn pendulum_pd_settles_at_the_ex_6_2_equilibrium() {
    // Ex. 6.1–6.2: q̃(∞) = 1.2523532 (q̃(30 s) = 1.25253 is still 2e-4 away).
    let v = summary(&[
        "pendulum",
        "--controller",
        "pd",
        "--kp",
        "0.25",
        "--kv",
        "0.5",
        "--qd",
        "1.5707963267948966",
        "--t-end",
        "60",
    ]);
    assert_near(&numbers(&v, "final_error"), &[1.2523532], 1e-5, "q̃(60 s)");
    assert_near(
        &numbers(&v, "max_error"),
        &[std::f64::consts::FRAC_PI_2],
        1e-15,
        "max |q̃|",
    );
}

#[test]
fn pendulum_pd_desired_gravity_converges_to_the_wrong_equilibrium_of_ex_8_2() {
    let v = summary(&[
        "pendulum",
        "--controller",
        "pd-desired-gravity",
        "--kp",
        "0.25",
        "--kv",
        "0.5",
        "--qd",
        "1.5707963267948966",
        "--t-end",
        "100",
    ]);
    assert_near(&numbers(&v, "final_error"), &[-4.5695228], 1e-5, "q̃(100 s)");
}

#[test]
fn computed_torque_tracks_the_textbook_trajectory_from_rest() {
    // The Pelican defaults: the §5.4 trajectory and the Ex. 10.2 gains. q(0) = q_d(0) = 0,
    // so q̃ stays at the integrator's error (≈ 1.4e-9 with h = 1e-3).
    let v = summary(&[
        "pelican",
        "--controller",
        "computed-torque",
        "--t-end",
        "10",
    ]);
    let worst = numbers(&v, "max_error");
    assert_eq!(worst.len(), 2);
    assert!(worst.iter().all(|e| *e < 1e-6), "max |q̃| = {worst:?}");
    // The torque is that of the trajectory itself: a few N m, not zero.
    let tau = numbers(&v, "max_torque");
    assert!(tau[0] > 1.0 && tau[0] < 20.0, "max |τ| = {tau:?}");
}

#[test]
fn pelican_defaults_are_the_textbook_gains_and_trajectory() {
    let same = |short: &[&str], long: &[&str]| {
        let a = summary(short);
        let b = summary(long);
        assert_eq!(a, b, "{short:?} vs {long:?}");
    };
    same(
        &["pelican", "--controller", "computed-torque", "--t-end", "1"],
        &[
            "pelican",
            "--controller",
            "computed-torque",
            "--kp",
            "1500,14000",
            "--kv",
            "77.46,236.64",
            "--trajectory",
            "textbook",
            "--t-end",
            "1",
        ],
    );
    same(
        &["pelican", "--controller", "pd", "--t-end", "1"],
        &[
            "pelican",
            "--controller",
            "pd",
            "--kp",
            "30,30",
            "--kv",
            "7,3",
            "--t-end",
            "1",
        ],
    );
    same(
        &["pelican", "--controller", "slotine-li", "--t-end", "1"],
        &[
            "pelican",
            "--controller",
            "slotine-li",
            "--kp",
            "200,150",
            "--kv",
            "3",
            "--t-end",
            "1",
        ],
    );
    same(
        &[
            "pelican",
            "--controller",
            "computed-torque-plus",
            "--t-end",
            "1",
        ],
        &[
            "pelican",
            "--controller",
            "computed-torque-plus",
            "--kp",
            "1500,14000",
            "--kv",
            "77.46,236.64",
            "--lambda",
            "60",
            "--t-end",
            "1",
        ],
    );
}

#[test]
fn pelican_pid_matches_the_ex_9_2_simulations() {
    // Ki = 1.5 I (the default): q̃(10 s) = (0.062144, 0.003010).
    let v = summary(&[
        "pelican",
        "--controller",
        "pid",
        "--qd",
        PELICAN_QD,
        "--t-end",
        "10",
    ]);
    assert_near(
        &numbers(&v, "final_error"),
        &[0.062144, 0.003010],
        1e-6,
        "q̃(10 s)",
    );
    // Ki = diag{70, 100} (tuning violated): q̃(1 s) = (−0.0075613, −0.0001143).
    let v = summary(&[
        "pelican",
        "--controller",
        "pid",
        "--ki",
        "70,100",
        "--qd",
        PELICAN_QD,
        "--t-end",
        "1",
    ]);
    assert_near(
        &numbers(&v, "final_error"),
        &[-0.0075613, -0.0001143],
        1e-7,
        "q̃(1 s)",
    );
}

#[test]
fn pelican_p_d_filtered_matches_the_ex_13_1_and_13_2_simulations() {
    // Ideal-model values of the Ch. 13 digest: q̃(2 s) and τ(0) (the largest torque).
    let run = |law: &str| {
        summary(&[
            "pelican",
            "--controller",
            law,
            "--qd",
            PELICAN_QD,
            "--t-end",
            "2",
        ])
    };
    let v = run("pd-filtered-gravity");
    let e = numbers(&v, "final_error");
    assert!(
        (e[0] / 3.681e-5 - 1.0).abs() < 1e-3,
        "Ex. 13.1 q̃(2 s) = {e:?}"
    );
    assert!(
        (e[1] / -1.19e-6 - 1.0).abs() < 1e-2,
        "Ex. 13.1 q̃(2 s) = {e:?}"
    );
    assert_near(
        &numbers(&v, "max_torque"),
        // τ(0) = K_p q_d = (3π, π), since ϑ(0) = 0 and g(0) = 0.
        &[3.0 * std::f64::consts::PI, std::f64::consts::PI],
        1e-12,
        "Ex. 13.1 τ(0)",
    );
    let v = run("pd-filtered-desired-gravity");
    let e = numbers(&v, "final_error");
    assert!(
        (e[0] / 1.101e-6 - 1.0).abs() < 1e-3,
        "Ex. 13.2 q̃(2 s) = {e:?}"
    );
    assert!(
        (e[1] / -1.46e-7 - 1.0).abs() < 1e-2,
        "Ex. 13.2 q̃(2 s) = {e:?}"
    );
    assert_near(
        &numbers(&v, "max_torque"),
        &[13.1678, 3.3285],
        1e-4,
        "Ex. 13.2 τ(0)",
    );
}

/// The rows of a CSV file after its header, parsed.
fn read_csv(path: &PathBuf) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).expect("the CSV was written");
    let mut lines = text.lines();
    let header = lines.next().expect("a header").to_string();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|x| {
                    x.parse::<f64>()
                        .unwrap_or_else(|_| panic!("`{x}` in `{l}`"))
                })
                .collect()
        })
        .collect();
    (header, rows)
}

#[test]
fn csv_has_the_documented_columns_and_one_row_per_step() {
    let csv = scratch("pd.csv");
    let csv_arg = csv.to_str().unwrap();
    let out = simulate(&[
        "pelican",
        "--controller",
        "pd",
        "--qd",
        PELICAN_QD,
        "--t-end",
        "1",
        "--csv",
        csv_arg,
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The numbers as printed (serde_json's default parser may be off by one ulp).
    let json = String::from_utf8(out.stdout).unwrap();
    let start = json.find("\"final_error\":[").expect("final_error") + 15;
    let end = start + json[start..].find(']').unwrap();
    let final_error: Vec<f64> = json[start..end]
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let (header, rows) = read_csv(&csv);
    assert_eq!(
        header,
        "t,q.q1,q.q2,qdot.q1,qdot.q2,e.q1,e.q2,tau.q1,tau.q2"
    );
    assert_eq!(rows.len(), 1001, "t = 0, 0.001, …, 1");
    let qd = [std::f64::consts::PI / 10.0, std::f64::consts::PI / 30.0];
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), 9);
        assert!(
            (r[0] - k as f64 * 1e-3).abs() < 1e-12,
            "t in row {k}: {}",
            r[0]
        );
        // e = q_d − q, and τ = K_p e − K_v q̇ for PD with a constant q_d.
        for i in 0..2 {
            assert!((r[5 + i] - (qd[i] - r[1 + i])).abs() < 1e-15, "row {k}");
            let kv = [7.0, 3.0][i];
            let tau = 30.0 * r[5 + i] - kv * r[3 + i];
            assert!((r[7 + i] - tau).abs() < 1e-12, "τ in row {k}");
        }
    }
    assert_eq!(&rows[0][1..5], &[0.0; 4], "starts at rest at q = 0");
    // The last row is the final state of the summary, to the last bit.
    let last = rows.last().unwrap();
    assert_eq!(last[0], 1.0);
    assert_eq!(last[5..7].to_vec(), final_error);
    let _ = std::fs::remove_file(&csv);
}

#[test]
fn csv_every_k_keeps_every_kth_sample_and_the_last() {
    let csv = scratch("every.csv");
    let csv_arg = csv.to_str().unwrap();
    summary(&[
        "pendulum",
        "--controller",
        "pd-gravity",
        "--qd",
        "1",
        "--t-end",
        "1",
        "--every",
        "7",
        "--csv",
        csv_arg,
    ]);
    let (header, rows) = read_csv(&csv);
    assert_eq!(header, "t,q.q,qdot.q,e.q,tau.q");
    // Steps 0, 7, …, 994 (143 rows) and the final step 1000.
    assert_eq!(rows.len(), 144);
    assert!((rows[1][0] - 0.007).abs() < 1e-12);
    assert_eq!(rows.last().unwrap()[0], 1.0);
    let _ = std::fs::remove_file(&csv);
}

#[test]
fn plot_is_an_svg_file() {
    let svg = scratch("plot.svg");
    let out = simulate(&[
        "pelican",
        "--controller",
        "pd-gravity",
        "--t-end",
        "2",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&svg).expect("the SVG was written");
    assert!(
        text.starts_with("<svg") || text.starts_with("<?xml"),
        "{}",
        &text[..80]
    );
    assert!(text.trim_end().ends_with("</svg>"));
    // Two panels with one line per coordinate each, and the coordinate names in legends.
    assert!(text.matches("<polyline").count() >= 4);
    assert!(text.contains("q1") && text.contains("q2"));
    let _ = std::fs::remove_file(&svg);
}

#[test]
fn text_summary_is_one_line_on_stdout_and_the_tuning_verdict_on_stderr() {
    let out = simulate(&["pelican", "--controller", "pd", "--t-end", "0.5"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().count(), 1, "{text}");
    for word in ["final q̃", "max |q̃|", "max |τ|", "500 steps"] {
        assert!(text.contains(word), "{text}");
    }
    // Not a terminal: no progress bar, only the one-line verdict of `eldyn check`.
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(
        err,
        "tuning of pd (eldyn check): all 3 conditions hold with the certified tight constants; with the textbook's: all hold\n"
    );
    let out = simulate(&[
        "pelican",
        "--controller",
        "pd",
        "--kp",
        "15",
        "--t-end",
        "0.01",
    ]);
    assert_eq!(
        String::from_utf8(out.stderr).unwrap(),
        "tuning of pd (eldyn check): all 3 conditions hold with the certified tight constants; with the textbook's: kp_exceeds_kg fails\n"
    );
    let out = simulate(&[
        "pelican",
        "--controller",
        "computed-torque",
        "--t-end",
        "0.01",
    ]);
    assert_eq!(
        String::from_utf8(out.stderr).unwrap(),
        "tuning of computed-torque: the runtime knows no tuning condition for this law\n"
    );
}

#[test]
fn every_controller_runs_on_the_pelican() {
    for law in [
        "p-velocity",
        "pd",
        "pd-gravity",
        "pd-desired-gravity",
        "pid",
        "pid-modified",
        "computed-torque",
        "computed-torque-plus",
        "slotine-li",
        "pd-plus",
        "feedforward",
        "pd-feedforward",
        "pd-filtered-gravity",
        "pd-filtered-desired-gravity",
    ] {
        let v = summary(&["pelican", "--controller", law, "--t-end", "1"]);
        for key in ["final_error", "max_error", "max_torque"] {
            let x = numbers(&v, key);
            assert_eq!(x.len(), 2, "{law}: {v}");
            assert!(x.iter().all(|x| x.is_finite()), "{law}: {v}");
        }
        // Sampled (zero-order hold) control works for every law too.
        summary(&[
            "pelican",
            "--controller",
            law,
            "--t-end",
            "0.2",
            "--sample-period",
            "0.005",
        ]);
    }
}

#[test]
fn seven_dof_panda_with_gravity_compensation() {
    // Default q_d: the middle of the joint limits; q(0) = 0 where the limits allow it.
    let v = summary(&["panda", "--controller", "pd-gravity", "--t-end", "1"]);
    let e = numbers(&v, "final_error");
    let worst = numbers(&v, "max_error");
    assert_eq!(e.len(), 7);
    // Joint 6 starts 1.8675 rad (the middle of [−0.0175, 3.7525]) from its goal and closes
    // most of the gap in a second at the default 10 rad/s bandwidth.
    assert!((worst[5] - 1.8675).abs() < 1e-12, "{worst:?}");
    assert!(e[5].abs() < 0.01 * worst[5], "{e:?}");
}

#[test]
fn unactuated_coordinates_get_no_torque() {
    // Boom crane: the swing q3 is not actuated; it moves only through the coupling.
    let v = summary(&[
        "boom_crane",
        "--controller",
        "pd-gravity",
        "--qd",
        "0.3,1,0",
        "--t-end",
        "2",
    ]);
    let tau = numbers(&v, "max_torque");
    assert_eq!(tau[2], 0.0, "{tau:?}");
    assert!(tau[0] > 1.0 && tau[1] > 0.1, "{tau:?}");
    assert!(numbers(&v, "max_error")[2] > 1e-4, "{v}");
}

#[test]
fn torque_limit_saturates_the_applied_torque() {
    let v = summary(&[
        "pelican",
        "--controller",
        "pd-gravity",
        "--torque-limit",
        "2,0.1",
        "--t-end",
        "1",
    ]);
    assert_eq!(numbers(&v, "max_torque"), [2.0, 0.1]);
}

#[test]
fn bad_input_exits_2_with_an_error_line() {
    let cases: &[&[&str]] = &[
        &["nosuchrobot", "--controller", "pd"],
        &["pelican", "--controller", "nosuchlaw"],
        &["pelican"],
        &["pelican", "--controller", "pd", "--kp", "1,2,3"],
        &["pelican", "--controller", "pd", "--kv", "x"],
        &["pelican", "--controller", "pd", "--qd", "1"],
        &["pelican", "--controller", "pd", "--qd", "1,nan"],
        &["pelican", "--controller", "pd", "--q0", "1,2,3"],
        &["pelican", "--controller", "pd", "--kp", "inf"],
        &["pelican", "--controller", "pd", "--t-end", "-1"],
        &["pelican", "--controller", "pd", "--dt", "0"],
        &["pelican", "--controller", "pd", "--ki", "1"],
        &["pelican", "--controller", "pd", "--trajectory", "circle"],
        &[
            "pelican",
            "--controller",
            "pd",
            "--qd",
            "0,0",
            "--trajectory",
            "textbook",
        ],
        &["pelican", "--controller", "pd", "--sample-period", "0.0015"],
        &["pelican", "--controller", "pd", "--every", "0"],
        &["pelican", "--controller", "pd", "--torque-limit", "-1"],
        &["pelican", "--controller", "slotine-li", "--kv", "-1"],
        &[
            "pelican",
            "--controller",
            "computed-torque-plus",
            "--lambda",
            "0",
        ],
        &[
            "pelican",
            "--controller",
            "pd-filtered-gravity",
            "--a",
            "0,1",
        ],
        &["panda", "--controller", "pd", "--trajectory", "textbook"],
        // M(q) is singular at rope length q2 = 0.
        &["boom_crane", "--controller", "pd", "--q0", "0,0,0"],
        // A non-finite torque.
        &[
            "pelican",
            "--controller",
            "pd",
            "--kp",
            "1e308",
            "--qd",
            "1e300,0",
        ],
        &[
            "pelican",
            "--controller",
            "pd",
            "--csv",
            "/nonexistent-dir/x.csv",
        ],
        &[
            "pelican",
            "--controller",
            "pd",
            "--plot",
            "/nonexistent-dir/x.svg",
        ],
    ];
    for args in cases {
        let out = simulate(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        // A run that fails once started has printed the law's tuning verdict first.
        let error = match err.split_once('\n') {
            Some((first, rest)) if first.starts_with("tuning of ") => rest,
            _ => &err,
        };
        assert!(error.starts_with("error: "), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(out.stdout.is_empty(), "{args:?}");
    }
    let out = simulate(&["pelican", "--controller", "nosuchlaw"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("computed-torque-plus"),
        "lists the laws: {err}"
    );
    let out = simulate(&["boom_crane", "--controller", "pd", "--q0", "0,0,0"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("simulation failed"), "{err}");
    // A singular mass matrix at the start is not a divergence, and the rope of length 0
    // makes M singular there only: the swing moves the payload elsewhere.
    assert!(!err.contains("diverged"), "{err}");
    assert!(
        err.contains(
            "M(q) has a zero pivot at coordinate q3 at the start: the model is singular at \
             that configuration (--q0), not elsewhere"
        ),
        "{err}"
    );
    assert!(!err.contains("moves no mass"), "{err}");
}

#[test]
fn a_loop_that_diverges_says_what_to_change() {
    // kp = 1e9 on the unit pendulum: ω = 3.2e4 rad/s, beyond the stability limit of RK4
    // (ω dt < 2.8) at dt = 0.01 s, within it at dt = 1e-5 s.
    let stiff = [
        "pendulum",
        "--controller",
        "pd",
        "--kp",
        "1e9",
        "--kv",
        "0",
        "--q0",
        "0.5",
    ];
    let out = simulate(&[&stiff[..], &["--dt", "0.01", "--t-end", "5"]].concat());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("is NaN or infinite"), "{err}");
    assert!(
        err.contains("the closed loop diverged: the fixed-step integrator at --dt 0.01 s"),
        "{err}"
    );
    assert!(out.stdout.is_empty());
    // The advice holds: the same loop with a step inside the limit stays bounded.
    let ok = summary(&[&stiff[..], &["--dt", "1e-5", "--t-end", "0.01"]].concat());
    let max = numbers(&ok, "max_error");
    assert!(max[0] <= 0.5 + 1e-9, "{max:?}");
}

#[test]
fn generic_defaults_scale_with_the_inertia_and_start_inside_the_limits() {
    // The pendulum has M = 1, so the generic defaults are kp = 100, kv = 20 exactly.
    let a = summary(&[
        "pendulum",
        "--controller",
        "pd-gravity",
        "--qd",
        "1",
        "--t-end",
        "1",
    ]);
    let b = summary(&[
        "pendulum",
        "--controller",
        "pd-gravity",
        "--qd",
        "1",
        "--kp",
        "100",
        "--kv",
        "20",
        "--t-end",
        "1",
    ]);
    assert_eq!(a, b);
    // The boom crane's rope length q2 ∈ [0.1, 2] starts (and by default stays) at 1.05 m.
    let csv = scratch("crane.csv");
    summary(&[
        "boom_crane",
        "--controller",
        "pd-gravity",
        "--t-end",
        "0.01",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let (header, rows) = read_csv(&csv);
    assert_eq!(
        header,
        "t,q.q1,q.q2,q.q3,qdot.q1,qdot.q2,qdot.q3,e.q1,e.q2,e.q3,tau.q1,tau.q2,tau.q3"
    );
    assert_eq!(&rows[0][1..4], &[0.0, 1.05, 0.0]);
    assert_eq!(&rows[0][7..10], &[0.0, 0.0, 0.0]);
    let _ = std::fs::remove_file(&csv);
}

#[test]
fn sampled_pid_approaches_the_continuous_law() {
    let run = |extra: &[&str]| {
        let base = [
            "pelican",
            "--controller",
            "pid",
            "--qd",
            PELICAN_QD,
            "--t-end",
            "10",
        ];
        numbers(&summary(&[&base[..], extra].concat()), "final_error")
    };
    let continuous = run(&[]);
    let sampled = run(&["--sample-period", "0.002"]);
    assert_near(&continuous, &[0.062144, 0.003010], 1e-6, "continuous");
    assert_near(&sampled, &continuous, 1e-3, "sampled every 2 ms");
    assert_ne!(sampled, continuous, "the zero-order hold is really used");
}

/// Agreement to three significant digits.
fn three_digits(x: f64, expected: f64) -> bool {
    (x - expected).abs() <= 5e-3 * expected.abs()
}

/// `eldyn simulate pelican --controller adaptive-slotine-li --t-end 20 --window 10,20 --json`
/// prints the Ex. 16.3 figures of the digest's ideal-model simulation with the book's
/// default gains; θ̂ is in the order of `eldyn regressor pelican`.
#[test]
fn adaptive_slotine_li_reproduces_example_16_3() {
    let v = summary(&[
        "pelican",
        "--controller",
        "adaptive-slotine-li",
        "--t-end",
        "20",
        "--window",
        "10,20",
    ]);
    let theta = numbers(&v, "theta_hat");
    assert_eq!(theta.len(), 3);
    // [m2 lc2² + I2, m2 lc2, m2]
    for (x, e) in theta.iter().zip([0.009873, 0.046661, 2.04132]) {
        assert!(three_digits(*x, e), "θ̂ {theta:?}");
    }
    let fin = numbers(&v, "final_error");
    assert!(
        three_digits(fin[0].abs(), 1.11e-4) && three_digits(fin[1].abs(), 1.35e-4),
        "{fin:?}"
    );
    let w = &v["window"];
    assert_eq!(w["from"], 10.0);
    assert_eq!(w["to"], 20.0);
    let max = numbers(w, "max");
    let min = numbers(w, "min");
    let rms = numbers(w, "rms");
    let peak: Vec<f64> = max
        .iter()
        .zip(&min)
        .map(|(a, b)| a.abs().max(b.abs()))
        .collect();
    assert!(
        three_digits(peak[0], 3.12e-4) && three_digits(peak[1], 4.77e-4),
        "{peak:?}"
    );
    for i in 0..2 {
        assert!(min[i] < 0.0 && max[i] > 0.0 && rms[i] > 0.0 && rms[i] < peak[i]);
    }
}

/// Ex. 15.2 with the book's defaults (q_d = (π/10, π/30), ε₀ = 0.12).
#[test]
fn adaptive_gravity_reproduces_example_15_2() {
    let v = summary(&[
        "pelican",
        "--controller",
        "adaptive-gravity",
        "--t-end",
        "50",
    ]);
    let theta = numbers(&v, "theta_hat");
    assert!(
        three_digits(theta[2], 1.95969) && three_digits(theta[1], 0.046435),
        "{theta:?}"
    );
    let fin = numbers(&v, "final_error");
    assert!(
        three_digits(fin[0], 1.711e-3) && three_digits(fin[1], 3.28e-5),
        "{fin:?}"
    );
    assert!(v.get("window").is_none());
}

/// `--window` works for every law, and bad values are refused.
#[test]
fn window_statistics_for_any_law_and_errors() {
    let v = summary(&[
        "pelican",
        "--controller",
        "pd-gravity",
        "--t-end",
        "2",
        "--window",
        "1,2",
    ]);
    let max = numbers(&v["window"], "max");
    let all = numbers(&v, "max_error");
    assert!(max[0] <= all[0] + 1e-15 && max[0] > 0.0);
    assert!(v.get("theta_hat").is_none());
    for (args, expect) in [
        (
            &["pelican", "--controller", "pd", "--window", "3,1"][..],
            "--window",
        ),
        (
            &[
                "pelican",
                "--controller",
                "pd",
                "--t-end",
                "1",
                "--window",
                "0,2",
            ][..],
            "--window",
        ),
        (
            &["pelican", "--controller", "pd", "--gamma", "1"][..],
            "--gamma is not a gain of `pd`",
        ),
        (
            &[
                "pelican",
                "--controller",
                "adaptive-slotine-li",
                "--gamma",
                "1,2",
            ][..],
            "--gamma: expected 1 or 3 values",
        ),
        (
            &[
                "pelican",
                "--controller",
                "adaptive-slotine-li",
                "--gamma",
                "-1",
            ][..],
            "positive",
        ),
    ] {
        let out = simulate(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(expect), "{args:?}: {err}");
    }
}

/// The adaptive laws log θ̂: `theta_hat.<name>` CSV columns whose last row is the summary's
/// θ̂, and a third plot panel.
#[test]
fn adaptive_runs_log_theta_hat_to_csv_and_plot() {
    let dir = std::env::temp_dir().join(format!("eldyn-adaptive-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (csv, svg) = (dir.join("run.csv"), dir.join("run.svg"));
    let v = summary(&[
        "pelican",
        "--controller",
        "adaptive-slotine-li",
        "--t-end",
        "2",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(
        &header[header.len() - 3..],
        ["theta_hat.theta1", "theta_hat.theta2", "theta_hat.theta3"]
    );
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let theta = numbers(&v, "theta_hat");
    for (a, b) in last[last.len() - 3..].iter().zip(&theta) {
        assert!((a - b).abs() <= 1e-12 * b.abs(), "{a} vs {b}");
    }
    assert!(std::fs::read_to_string(&svg)
        .unwrap()
        .contains("parameter estimate θ̂"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `citedi` tracks the trajectory (57) of Moreno-Valenzuela et al. by default, and `--trajectory seed002` selects
/// it anywhere: q_d = q + q̃ read back from the CSV is sin(3.5t)(1 − e^(−0.05t³)).
#[test]
fn seed002_trajectory_is_the_citedi_default() {
    let dir = std::env::temp_dir().join(format!("eldyn-seed002-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (robot, extra) in [
        ("citedi", &[][..]),
        ("pelican", &["--trajectory", "seed002"][..]),
    ] {
        let csv = dir.join(format!("{robot}.csv"));
        let out = simulate(
            &[
                &[
                    robot,
                    "--controller",
                    "pd",
                    "--t-end",
                    "3",
                    "--csv",
                    csv.to_str().unwrap(),
                ][..],
                extra,
            ]
            .concat(),
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = std::fs::read_to_string(&csv).unwrap();
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
        let (q1, e1, q2, e2) = (col("q.q1"), col("e.q1"), col("q.q2"), col("e.q2"));
        for line in text.lines().skip(1).step_by(250) {
            let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            let t = v[0];
            let qd = (3.5 * t).sin() * (1.0 - (-0.05 * t * t * t).exp());
            assert!((v[q1] + v[e1] - qd).abs() < 1e-12, "{robot} t = {t}");
            assert!((v[q2] + v[e2] - qd).abs() < 1e-12, "{robot} t = {t}");
        }
    }
    let out = simulate(&["ur5", "--controller", "pd", "--trajectory", "seed002"]);
    assert_eq!(out.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--unknown` names the estimated set; the generated regressor fixes it, so the
/// description's set (in any order) runs and another set is refused with a way out.
#[test]
fn unknown_set_of_an_adaptive_run_is_the_descriptions() {
    let run = |unknown: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_eldyn"))
            .args([
                "simulate",
                "pelican",
                "--controller",
                "adaptive-slotine-li",
                "--t-end",
                "0.5",
                "--unknown",
                unknown,
                "--json",
            ])
            .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
            .output()
            .expect("eldyn runs")
    };
    let ok = run("lc2,m2,I2");
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&ok.stdout).unwrap();
    assert_eq!(v["theta_hat"].as_array().map(Vec::len), Some(3));
    let other = run("m2");
    assert_eq!(other.status.code(), Some(2));
    let err = String::from_utf8_lossy(&other.stderr);
    assert!(
        err.contains("unknown = [") && err.contains("eldyn regressor pelican --unknown m2"),
        "{err}"
    );
}
