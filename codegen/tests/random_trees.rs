//! Random URDF trees, from a fixed seed, through the whole generator: every derived function
//! of the symbolic model, evaluated by the graph interpreter, against the numeric reference
//! algorithms (CRBA, RNEA) on the parsed tree.
//!
//! The trees use what a description may use and the bundled robots mostly do not: branches,
//! fixed joints with and without inertia, prismatic joints, joint origins with arbitrary and
//! with rounded right-angle `rpy` (1.5708, 3.14159265359), axes that are not unit, not along
//! a coordinate axis, or along one but for 1e-7, inertial frames rotated, and mimic joints.
//! Both the description's frames and the generator's chosen frames are exercised this way
//! (the latter whenever some axis is skewed).

mod reference_util;

use eldyn_codegen::expr::Evaluator;
use eldyn_codegen::reference::{coriolis_vector, crba, gravity_vector, rnea};
use eldyn_codegen::urdf::parse_urdf;
use reference_util::{assert_close, Rng};
use std::f64::consts::PI;
use std::fmt::Write;
use std::path::Path;

/// A number as a description writes it: two decimals.
fn short(rng: &mut Rng, lo: f64, hi: f64) -> f64 {
    (rng.range(lo, hi) * 100.0).round() / 100.0
}

/// One random tree; `rounded` is set when it holds right angles written with 11 or 12
/// digits, which the generator snaps to π/2 and π (1.5708 it keeps as written).
struct Tree {
    urdf: String,
    rounded: bool,
}

fn angle(rng: &mut Rng, rounded: &mut bool) -> String {
    match rng.below(9) {
        0..=2 => "0".into(),
        // Read as written: cos 1.5708 = −3.7e-6 is a real entry.
        3 => ["1.5708", "-1.5708"][rng.below(2)].into(),
        // Snapped to the right angle they stand for.
        4 => {
            *rounded = true;
            ["3.14159265359", "1.57079632679"][rng.below(2)].into()
        }
        5 => ["1.5707963267948966", "-3.141592653589793"][rng.below(2)].into(),
        _ => format!("{}", short(rng, -PI, PI)),
    }
}

fn axis(rng: &mut Rng) -> String {
    let unit = ["1 0 0", "0 1 0", "0 0 1", "-1 0 0", "0 -1 0", "0 0 -1"];
    match rng.below(6) {
        0..=2 => unit[rng.below(6)].into(),
        // Not unit: the URDF specification says the axis is normalised.
        3 => ["0 0 2", "0 -0.5 0", "3 0 0"][rng.below(3)].into(),
        4 => ["-1 1e-7 0", "0 1 -1e-7", "1e-7 0 1"][rng.below(3)].into(),
        _ => format!(
            "{} {} {}",
            short(rng, -1.0, 1.0),
            short(rng, -1.0, 1.0),
            short(rng, 0.1, 1.0)
        ),
    }
}

fn inertial(rng: &mut Rng, rounded: &mut bool) -> String {
    // Principal moments that satisfy the triangle inequality, small products of inertia.
    let d = [
        short(rng, 0.2, 0.4),
        short(rng, 0.2, 0.4),
        short(rng, 0.2, 0.4),
    ];
    let o = [
        short(rng, -0.03, 0.03),
        short(rng, -0.03, 0.03),
        short(rng, -0.03, 0.03),
    ];
    let (r, p, y) = (
        angle(rng, rounded),
        angle(rng, rounded),
        angle(rng, rounded),
    );
    format!(
        "<inertial><origin xyz=\"{} {} {}\" rpy=\"{r} {p} {y}\"/><mass value=\"{}\"/>\
         <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/></inertial>",
        short(rng, -0.4, 0.4),
        short(rng, -0.4, 0.4),
        short(rng, -0.4, 0.4),
        short(rng, 0.2, 4.0),
        d[0],
        o[0],
        o[1],
        d[1],
        o[2],
        d[2]
    )
}

fn random_tree(rng: &mut Rng) -> Tree {
    let mut rounded = false;
    let mut urdf = String::from("<?xml version=\"1.0\"?>\n<robot name=\"random\">\n");
    urdf.push_str("  <link name=\"l0\"/>\n");
    let joints = 1 + rng.below(9);
    // Movable joints so far, by name, for mimic joints to follow.
    let mut movable: Vec<String> = Vec::new();
    for k in 1..=joints {
        let parent = if k == 1 || rng.below(3) > 0 {
            k - 1
        } else {
            rng.below(k)
        };
        let kind = match rng.below(10) {
            0..=4 => "revolute",
            5 | 6 => "continuous",
            7 => "prismatic",
            _ => "fixed",
        };
        let (r, p, y) = (
            angle(rng, &mut rounded),
            angle(rng, &mut rounded),
            angle(rng, &mut rounded),
        );
        let _ = write!(
            urdf,
            "  <joint name=\"j{k}\" type=\"{kind}\">\n    <parent link=\"l{parent}\"/>\
             <child link=\"l{k}\"/>\n    <origin xyz=\"{} {} {}\" rpy=\"{r} {p} {y}\"/>\n",
            short(rng, -0.5, 0.5),
            short(rng, -0.5, 0.5),
            short(rng, -0.5, 0.5)
        );
        if kind != "fixed" {
            let _ = writeln!(urdf, "    <axis xyz=\"{}\"/>", axis(rng));
            if kind != "continuous" {
                urdf.push_str(
                    "    <limit lower=\"-10\" upper=\"10\" effort=\"100\" velocity=\"5\"/>\n",
                );
            }
            if !movable.is_empty() && rng.below(8) == 0 {
                let target = &movable[rng.below(movable.len())];
                let _ = writeln!(
                    urdf,
                    "    <mimic joint=\"{target}\" multiplier=\"{}\" offset=\"{}\"/>",
                    short(rng, -2.0, 2.0),
                    short(rng, -0.5, 0.5)
                );
            } else {
                movable.push(format!("j{k}"));
            }
        }
        urdf.push_str("  </joint>\n");
        // A body that moves has mass; a fixed one may be a bare frame.
        if kind != "fixed" || rng.below(2) == 0 {
            let _ = writeln!(
                urdf,
                "  <link name=\"l{k}\">{}</link>",
                inertial(rng, &mut rounded)
            );
        } else {
            let _ = writeln!(urdf, "  <link name=\"l{k}\"/>");
        }
    }
    urdf.push_str("</robot>\n");
    Tree { urdf, rounded }
}

/// Every function of the model of `tree` against the reference at a few random states.
fn check(tree: &Tree, rng: &mut Rng) -> usize {
    let urdf = tree.urdf.as_str();
    let context = format!(" for\n{urdf}");
    let parsed = parse_urdf(urdf, "random.urdf").unwrap_or_else(|e| panic!("{e}\n{urdf}"));
    let n = parsed.dof();
    if n == 0 {
        return 0;
    }
    let mut model = eldyn_codegen::load_str(urdf, Path::new("random.urdf"), "random.urdf")
        .unwrap_or_else(|e| panic!("{e}\n{urdf}"));
    let mut d = model.dynamics();
    let articulated = model.add_articulated(&mut d);
    assert_eq!(articulated, !parsed.has_mimic(), "{urdf}");
    let graph = &model.graph;
    let inverse = d
        .inverse
        .as_ref()
        .expect("a tree model has inverse dynamics");
    let bias = d.bias.as_ref().expect("a tree model has a bias");
    let mut eval_m = Evaluator::new(graph, &model.mass);
    let mut eval_c = Evaluator::new(graph, &d.coriolis);
    let mut eval_g = Evaluator::new(graph, &d.gravity);
    let mut eval_tau = Evaluator::new(graph, &d.tau);
    let mut eval_inverse = Evaluator::new(graph, inverse);
    let mut eval_bias = Evaluator::new(graph, bias);
    let mut eval_fd = d
        .articulated
        .as_ref()
        .map(|a| Evaluator::new(graph, &a.qdd));
    // Angles written to a few digits are snapped to the right angle they stand for; the
    // reference keeps the written ones, which moves the results by up to ~1e-10.
    let tolerance = if tree.rounded { 1e-9 } else { 1e-11 };
    let mut vars = graph.default_assignment();
    for _ in 0..3 {
        let q: Vec<f64> = (0..n).map(|_| rng.range(-3.0, 3.0)).collect();
        let qd: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
        let v: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
        let a: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
        for i in 0..n {
            vars[model.q[i].index()] = q[i];
            vars[model.qd[i].index()] = qd[i];
            vars[d.v[i].index()] = v[i];
            vars[d.a[i].index()] = a[i];
        }
        let mr = crba(&parsed, &q).unwrap();
        let m_ref: Vec<f64> = (0..n * n).map(|k| mr[(k / n, k % n)]).collect();
        assert_close("M", &eval_m.eval(graph, &vars), &m_ref, tolerance, &context);

        let c = eval_c.eval(graph, &vars);
        let c_qd: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| c[i * n + j] * qd[j]).sum())
            .collect();
        let c_ref = coriolis_vector(&parsed, &q, &qd).unwrap();
        assert_close("C q̇", &c_qd, &c_ref, tolerance, &context);

        let g_ref = gravity_vector(&parsed, &q).unwrap();
        assert_close("g", &eval_g.eval(graph, &vars), &g_ref, tolerance, &context);

        // τ(q, q̇, v, a) = M a + C(q, q̇) v + g: the reference M and g, the generated C.
        let tau_ref: Vec<f64> = (0..n)
            .map(|i| {
                let ma: f64 = (0..n).map(|j| m_ref[i * n + j] * a[j]).sum();
                let cv: f64 = (0..n).map(|j| c[i * n + j] * v[j]).sum();
                ma + cv + g_ref[i]
            })
            .collect();
        assert_close(
            "τ",
            &eval_tau.eval(graph, &vars),
            &tau_ref,
            tolerance,
            &context,
        );

        let id_ref = rnea(&parsed, &q, &qd, &a).unwrap();
        assert_close(
            "inverse dynamics",
            &eval_inverse.eval(graph, &vars),
            &id_ref,
            tolerance,
            &context,
        );
        let bias_ref: Vec<f64> = (0..n).map(|i| c_ref[i] + g_ref[i]).collect();
        assert_close(
            "bias",
            &eval_bias.eval(graph, &vars),
            &bias_ref,
            tolerance,
            &context,
        );

        if let Some(fd) = eval_fd.as_mut() {
            // M q̈ of the articulated-body q̈ gives back the torque less the bias.
            let qdd = fd.eval(graph, &vars);
            let m_qdd: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| m_ref[i * n + j] * qdd[j]).sum())
                .collect();
            let u_less_bias: Vec<f64> = (0..n).map(|i| a[i] - bias_ref[i]).collect();
            assert_close("M q̈", &m_qdd, &u_less_bias, 1e3 * tolerance, &context);
        }
    }
    n
}

#[test]
fn random_trees_agree_with_the_reference_algorithms() {
    let mut rng = Rng::new(0x5eed_7ee5);
    let mut coordinates = 0;
    let mut with_mimic = 0;
    for _ in 0..120 {
        let tree = random_tree(&mut rng);
        with_mimic += usize::from(tree.urdf.contains("<mimic"));
        coordinates += check(&tree, &mut rng);
    }
    // The seed gives trees of every size, some with mimic joints.
    assert!(coordinates > 300, "{coordinates} coordinates in all");
    assert!(with_mimic > 10, "{with_mimic} trees with mimic joints");
}
