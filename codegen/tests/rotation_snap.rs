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

/// A seven-joint arm whose consecutive joint axes are twisted about x alone, as Kinova's
/// Gen3 description writes them: every joint origin `rpy="±1.5708 0 0"` (and `3.1416`
/// for the first), which is read as written.
fn twisted_arm(half_pi: &str, pi: &str) -> String {
    let mut parts = vec![r#"<?xml version="1.0"?><robot name="twisted">"#.to_string()];
    let masses = [1.7, 1.4, 1.2, 1.2, 0.9, 0.7, 0.4, 0.5];
    for (i, m) in masses.iter().enumerate() {
        let c = format!(
            "{} {} {}",
            0.001 * i as f64,
            -0.01 - 0.002 * i as f64,
            -0.06
        );
        parts.push(format!(
            r#"<link name="l{i}"><inertial><origin xyz="{c}" rpy="0 0 0"/><mass value="{m}"/>
            <inertia ixx="0.011" ixy="-0.0001" ixz="0.00002" iyy="0.001" iyz="-0.0007" izz="0.011"/></inertial></link>"#
        ));
        if i == 0 {
            continue;
        }
        let (rpy, xyz) = match i {
            1 => (format!("{pi} 0 0"), "0 0 0.156"),
            2 | 4 | 6 => (format!("{half_pi} 0 0"), "0 0.0054 -0.128"),
            _ => (format!("-{half_pi} 0 0"), "0 -0.21 -0.0064"),
        };
        parts.push(format!(
            r#"<joint name="j{i}" type="revolute"><parent link="l{}"/><child link="l{i}"/>
            <origin rpy="{rpy}" xyz="{xyz}"/><axis xyz="0 0 1"/>
            <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>"#,
            i - 1
        ));
    }
    parts.push("</robot>".to_string());
    parts.join("\n")
}

/// Run-time arithmetic of M, C, the fused τ and the ordinary inverse dynamics.
fn arithmetic(urdf: &str) -> [usize; 4] {
    let mut model = eldyn_codegen::load_str(urdf, Path::new("arm.urdf"), "arm.urdf").unwrap();
    let d = model.dynamics();
    let count = |outputs: &[_]| Schedule::new(&model.graph, outputs).arithmetic(&model.graph, 64);
    [
        count(&model.mass),
        count(&d.coriolis),
        count(&d.tau),
        count(d.inverse.as_ref().unwrap()),
    ]
}

/// Twists of 1.5708 rad are general angles, so each costs products that a right angle does
/// not. Applied as Rx(α) and then the joint's rotation, rather than as their product, the
/// twists of this arm add 40 % to M, 34 % to C, 9 % to the fused τ and 14 % to the inverse
/// dynamics (1088, 3897, 2861 and 1576 against 778, 2911, 2634 and 1383 with exact angles);
/// multiplied out they added 61 %, 49 %, 17 % and 26 % (1251, 4324, 3090, 1742). The
/// bounds sit between the two. The dynamics agree with the reference on the numbers as
/// written.
#[test]
fn twists_of_a_rounded_right_angle_cost_a_fraction_more_than_exact_ones() {
    let rounded = twisted_arm("1.5708", "3.1416");
    let exact = twisted_arm("1.5707963267948966", "3.141592653589793");
    let (a, b) = (arithmetic(&rounded), arithmetic(&exact));
    let most = [("M", 1.5), ("C", 1.41), ("τ", 1.13), ("id", 1.2)];
    for (k, (what, most)) in most.iter().enumerate() {
        let ratio = a[k] as f64 / b[k] as f64;
        assert!(
            ratio > 1.0 && ratio < *most,
            "{what}: {} against {}",
            a[k],
            b[k]
        );
    }
    agrees_with_the_reference(&rounded, 1e-9);
}

/// The module of that arm as written (its twists general angles, the shape of Kinova's
/// Gen3) stays inside the 500 KB budget of a seven-joint module: the operations on
/// parameters alone are written once for the module, and the recurring entries of Rx(α)
/// are named (578 KB before either, as the Gen3's own module).
#[test]
fn a_twisted_seven_joint_module_is_under_500_kb() {
    let rounded = twisted_arm("1.5708", "3.1416");
    let module = || {
        let mut model =
            eldyn_codegen::load_str(&rounded, Path::new("arm.urdf"), "arm.urdf").unwrap();
        eldyn_codegen::emit_module(&mut model).unwrap()
    };
    let text = module();
    assert_eq!(text, module(), "two runs differ");
    assert!(text.len() < 500_000, "{} bytes", text.len());
    // The named entries of Rx(1.5708): sin α (as the rotation reads it) and cos α.
    for entry in ["0.9999999999932537;", "0.000003673205103346574;"] {
        assert!(
            text.lines()
                .any(|l| l.starts_with("const K") && l.ends_with(entry)),
            "{entry} is not named"
        );
    }
    eprintln!("{} bytes", text.len());
}
