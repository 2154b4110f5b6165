//! Joint origins that write π/2 and π with a dozen digits (as many published URDF files do)
//! generate the same sparse code as exact ones, and the dynamics still agree with the
//! numeric reference built from the unsnapped numbers.

use eldyn_codegen::expr::{Evaluator, Schedule};
use eldyn_codegen::reference::{coriolis_vector, crba};
use eldyn_codegen::urdf::parse_urdf;
use std::path::Path;

fn arm(half_pi: &str, pi: &str) -> String {
    let link = |name: &str, m: f64, c: &str| {
        format!(
            r#"<link name="{name}"><inertial><origin xyz="{c}" rpy="0 0 0"/><mass value="{m}"/>
            <inertia ixx="0.05" ixy="0.001" ixz="0" iyy="0.04" iyz="0.002" izz="0.03"/></inertial></link>"#
        )
    };
    let joint = |i: usize, rpy: &str, xyz: &str| {
        format!(
            r#"<joint name="j{i}" type="revolute"><parent link="l{}"/><child link="l{i}"/>
            <origin rpy="{rpy}" xyz="{xyz}"/><axis xyz="0 0 1"/>
            <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>"#,
            i - 1
        )
    };
    [
        r#"<?xml version="1.0"?><robot name="arm">"#.to_string(),
        link("l0", 1.0, "0 0 0"),
        link("l1", 3.0, "0 -0.03 0.12"),
        joint(1, "0 0 0", "0 0 0.1575"),
        link("l2", 2.5, "0.0003 0.059 0.042"),
        joint(2, &format!("{half_pi} 0 {pi}"), "0 0 0.2025"),
        link("l3", 2.0, "0 0.03 0.13"),
        joint(3, &format!("{half_pi} 0 {pi}"), "0 0.2045 0"),
        link("l4", 1.5, "0 0.067 0.034"),
        joint(4, &format!("-{half_pi} {pi} 0"), "0 0 0.2155"),
        "</robot>".to_string(),
    ]
    .join("\n")
}

#[test]
fn rounded_right_angles_give_the_exact_angles_code_and_the_reference_dynamics() {
    let rounded = arm("1.57079632679", "3.14159265359");
    let exact = arm("1.5707963267948966", "3.141592653589793");
    let path = Path::new("arm.urdf");
    let mut a = eldyn_codegen::load_str(&rounded, path, "arm.urdf").unwrap();
    let mut b = eldyn_codegen::load_str(&exact, path, "arm.urdf").unwrap();
    let (da, db) = (a.dynamics(), b.dynamics());
    let ops = |g, outputs: &[_]| Schedule::new(g, outputs).ops.len();
    assert_eq!(ops(&a.graph, &a.mass), ops(&b.graph, &b.mass), "M");
    assert_eq!(
        ops(&a.graph, &da.coriolis),
        ops(&b.graph, &db.coriolis),
        "C"
    );
    // Against the reference on the rounded numbers themselves.
    let tree = parse_urdf(&rounded, "arm.urdf").unwrap();
    let n = tree.dof();
    let mut em = Evaluator::new(&a.graph, &a.mass);
    let mut ec = Evaluator::new(&a.graph, &da.coriolis);
    let mut vars = a.graph.default_assignment();
    for s in 0..20 {
        let q: Vec<f64> = (0..n)
            .map(|i| (0.7 * (s * n + i) as f64).sin() * 2.5)
            .collect();
        let qd: Vec<f64> = (0..n).map(|i| (1.3 * (s * n + i) as f64).cos()).collect();
        for i in 0..n {
            vars[a.q[i].index()] = q[i];
            vars[a.qd[i].index()] = qd[i];
        }
        let m = em.eval(&a.graph, &vars);
        let c = ec.eval(&a.graph, &vars);
        let mr = crba(&tree, &q).unwrap();
        let cr = coriolis_vector(&tree, &q, &qd).unwrap();
        for i in 0..n {
            for j in 0..n {
                assert!((m[i * n + j] - mr[(i, j)]).abs() < 1e-9, "M[{i}][{j}]");
            }
            let cq: f64 = (0..n).map(|j| c[i * n + j] * qd[j]).sum();
            assert!((cq - cr[i]).abs() < 1e-9, "(C q̇)[{i}]: {cq} vs {}", cr[i]);
        }
    }
}
