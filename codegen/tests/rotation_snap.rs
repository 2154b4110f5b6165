//! Joint origins that write π/2 and π with a dozen digits (as many published URDF files do)
//! generate the same sparse code as exact ones, and the dynamics still agree with the
//! numeric reference built from the unsnapped numbers.

mod reference_util;

use eldyn_codegen::expr::Schedule;
use reference_util::agrees_with_the_reference;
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
    agrees_with_the_reference(&rounded, 1e-9);
}
