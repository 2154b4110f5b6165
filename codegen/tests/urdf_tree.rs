//! URDF frontend: tree structure, ordering, fixed-joint merging and
//! inertia conventions.

use eldyn_codegen::reference::{crba, gravity_vector, rnea};
use eldyn_codegen::tree::{JointKind, RigidBodyTree};
use eldyn_codegen::urdf::{load_urdf, parse_urdf};

fn fixture(name: &str) -> RigidBodyTree {
    let path = format!("{}/tests/fixtures/urdf/{name}", env!("CARGO_MANIFEST_DIR"));
    load_urdf(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

fn assert_same_tree(a: &RigidBodyTree, b: &RigidBodyTree) {
    assert_eq!(a.dof(), b.dof());
    for (x, y) in a.bodies.iter().zip(&b.bodies) {
        assert_eq!(x.parent, y.parent);
        assert_eq!(x.joint.kind, y.joint.kind);
        for k in 0..3 {
            assert!(
                close(x.joint.axis[k], y.joint.axis[k]),
                "axis of {}",
                x.joint.name
            );
            assert!(
                close(x.joint.origin.translation[k], y.joint.origin.translation[k]),
                "origin of {}",
                x.joint.name
            );
            assert!(
                close(x.inertia.com[k], y.inertia.com[k]),
                "com of {}: {:?} vs {:?}",
                x.name,
                x.inertia.com,
                y.inertia.com
            );
            for c in 0..3 {
                assert!(close(
                    x.joint.origin.rotation[k][c],
                    y.joint.origin.rotation[k][c]
                ));
                assert!(
                    close(x.inertia.inertia[k][c], y.inertia.inertia[k][c]),
                    "inertia of {}: {:?} vs {:?}",
                    x.name,
                    x.inertia.inertia,
                    y.inertia.inertia
                );
            }
        }
        assert!(close(x.inertia.mass, y.inertia.mass));
    }
    // And the same dynamics at a few states.
    for s in 0..10 {
        let q: Vec<f64> = (0..a.dof())
            .map(|i| (0.37 * (s * 3 + i) as f64).sin() * 2.0)
            .collect();
        let qd: Vec<f64> = (0..a.dof())
            .map(|i| (0.91 * (s + 2 * i) as f64).cos())
            .collect();
        let ma = crba(a, &q).unwrap();
        let mb = crba(b, &q).unwrap();
        assert!((&ma - &mb).abs().max() < 1e-12);
        let ta = rnea(a, &q, &qd, &qd).unwrap();
        let tb = rnea(b, &q, &qd, &qd).unwrap();
        for (x, y) in ta.iter().zip(&tb) {
            assert!((x - y).abs() < 1e-12);
        }
    }
}

#[test]
fn coordinates_are_depth_first_with_children_in_file_order() {
    let t = fixture("ordering.urdf");
    let names: Vec<&str> = t.bodies.iter().map(|b| b.joint.name.as_str()).collect();
    assert_eq!(names, ["j_a", "j_a2", "j_a1", "j_b", "j_b1"]);
    let parents: Vec<Option<usize>> = t.bodies.iter().map(|b| b.parent).collect();
    assert_eq!(parents, [None, Some(0), Some(0), None, Some(3)]);
    assert_eq!(t.bodies[0].frames[0].name, "a_fixed");
}

#[test]
fn fixed_joint_merge_equals_merge_by_hand() {
    let merged = fixture("fixed_merge.urdf");
    let by_hand = fixture("fixed_merge_by_hand.urdf");
    assert_eq!(merged.dof(), 2);
    assert_same_tree(&merged, &by_hand);
    // The plate fixed to the base carries 10 kg but adds nothing.
    let g = gravity_vector(&merged, &[0.3, -0.4]).unwrap();
    let g_hand = gravity_vector(&by_hand, &[0.3, -0.4]).unwrap();
    assert!((g[1] - g_hand[1]).abs() < 1e-12 && g[1].abs() > 1e-3);
}

#[test]
fn inertial_rpy_rotates_the_tensor() {
    let rotated = fixture("inertia_rpy.urdf");
    let written = fixture("inertia_rpy_written_out.urdf");
    assert_same_tree(&rotated, &written);
}

const MINIMAL: &str = r#"<?xml version="1.0"?>
<robot name="minimal">
  <link name="base"/>
  <link name="l1"/>
  <link name="l2">
    <inertial>
      <mass value="1.5"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <joint name="no_axis" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <limit lower="-1" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="scaled_axis" type="continuous">
    <parent link="l1"/>
    <child link="l2"/>
    <axis xyz="0 3 4"/>
    <limit effort="1" velocity="1"/>
  </joint>
</robot>"#;

#[test]
fn axis_defaults_normalisation_limits_and_massless_links() {
    let t = parse_urdf(MINIMAL, "minimal.urdf").unwrap();
    assert_eq!(t.name, "minimal");
    // Missing <axis>: (1, 0, 0) per the URDF specification.
    assert_eq!(t.bodies[0].joint.axis, [1.0, 0.0, 0.0]);
    assert_eq!(t.bodies[0].joint.kind, JointKind::Revolute);
    assert_eq!(t.bodies[0].joint.limits, Some((-1.0, 2.0)));
    // Normalised axis; continuous joints have no limits even if <limit> is present.
    assert!(close(t.bodies[1].joint.axis[1], 0.6) && close(t.bodies[1].joint.axis[2], 0.8));
    assert_eq!(t.bodies[1].joint.kind, JointKind::Continuous);
    assert_eq!(t.bodies[1].joint.limits, None);
    // A link without <inertial> is massless.
    assert_eq!(t.bodies[0].inertia.mass, 0.0);
    assert_eq!(t.bodies[0].inertia.inertia, [[0.0; 3]; 3]);
    assert_eq!(t.bodies[1].inertia.mass, 1.5);
    assert_eq!(t.gravity, [0.0, 0.0, -9.81]);
}

/// An axis is a direction: written at any scale it names the same joint. Squaring the
/// components of `0 0 1e-300` underflows to zero and of `0 1e200 1e200` overflows, so the
/// frontend normalises by the largest component first; these read like `0 0 1` and
/// `0 1 1`, and `0 0 0` is still an error.
#[test]
fn axes_written_very_small_or_very_large_are_normalised() {
    let with_axis =
        |xyz: &str| MINIMAL.replace(r#"<axis xyz="0 3 4"/>"#, &format!(r#"<axis xyz="{xyz}"/>"#));
    for (xyz, unit) in [
        ("0 0 1e-300", [0.0, 0.0, 1.0]),
        ("0 0 -5e-324", [0.0, 0.0, -1.0]),
        ("0 3e-200 4e-200", [0.0, 0.6, 0.8]),
        ("0 1e200 1e200", [0.0, 0.5f64.sqrt(), 0.5f64.sqrt()]),
        ("0 0 1e308", [0.0, 0.0, 1.0]),
    ] {
        let t = parse_urdf(&with_axis(xyz), "scaled.urdf").unwrap_or_else(|e| panic!("{xyz}: {e}"));
        let axis = t.bodies[1].joint.axis;
        for k in 0..3 {
            assert!(
                close(axis[k], unit[k]),
                "{xyz}: axis {axis:?}, expected {unit:?}"
            );
        }
    }
    let err = parse_urdf(&with_axis("0 0 0"), "zero.urdf")
        .unwrap_err()
        .to_string();
    assert!(err.contains("axis must be non-zero"), "{err}");
}

#[test]
fn urdf_rs_default_axis_is_checked() {
    // What urdf-rs 0.9 itself does with a missing <axis>: the frontend does
    // not rely on it (it reads the raw file), but record the behaviour.
    let robot = urdf_rs::read_from_string(MINIMAL).unwrap();
    let j = robot.joints.iter().find(|j| j.name == "no_axis").unwrap();
    assert_eq!(j.axis.xyz.0, [1.0, 0.0, 0.0]);
}

#[test]
fn quaternion_origins_of_urdf_1_1_are_accepted() {
    let text = r#"<robot name="q" version="1.1">
  <link name="base"/>
  <link name="l1"/>
  <joint name="j" type="continuous">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 0 0" quat_xyzw="0 0 0.7071067811865476 0.7071067811865476"/>
    <axis xyz="1 0 0"/>
  </joint>
</robot>"#;
    let t = parse_urdf(text, "q.urdf").unwrap();
    let r = t.bodies[0].joint.origin.rotation;
    // 90° about z.
    assert!(close(r[0][1], -1.0) && close(r[1][0], 1.0), "{r:?}");
}

/// `<visual>`, `<collision>` and `<material>` do not enter the dynamics: published files
/// carry textures without a file name (iCub), meshes without one, three-component colours,
/// empty geometries and one-number mesh scales there, which `urdf-rs` refuses. The same
/// robot with and without them is the same tree, and the inertial data beside them is read.
#[test]
fn appearance_elements_are_not_read() {
    let appearance = r#"<visual><origin xyz="a b c"/><geometry><mesh/></geometry>
      <material name="m"><texture/></material></visual>
    <visual><geometry><mesh filename="arm.dae" scale="0.001"/></geometry></visual>
    <collision><geometry/></collision>
    <collision><geometry><capsule radius="0.1" length="0.2"/></geometry></collision>"#;
    let robot = |top: &str, inside: &str| {
        format!(
            r#"<robot name="a">
  {top}
  <link name="base">{inside}</link>
  <link name="l1">
    {inside}
    <inertial><origin xyz="0 0 0.25"/><mass value="2"/>
      <inertia ixx="0.03" iyy="0.04" izz="0.05" ixy="0" ixz="0" iyz="0"/></inertial>
    {inside}
  </link>
  <joint name="j" type="continuous">
    <parent link="base"/><child link="l1"/><axis xyz="0 1 0"/>
  </joint>
</robot>"#
        )
    };
    let plain = parse_urdf(&robot("", ""), "plain.urdf").unwrap();
    let dressed = robot(
        r#"<material name="red"><color rgba="1 0 0"/></material>"#,
        appearance,
    );
    assert!(urdf_rs::read_from_string(&dressed).is_err());
    let t = parse_urdf(&dressed, "dressed.urdf").unwrap_or_else(|e| panic!("{e}"));
    assert_same_tree(&plain, &t);
    assert_eq!(t.bodies[0].inertia.mass, 2.0);
    // M = Iyy + m·0.25² about the y axis through the joint.
    let m = crba(&t, &[0.4]).unwrap();
    assert!(close(m[(0, 0)], 0.04 + 2.0 * 0.0625), "M = {}", m[(0, 0)]);
}

/// The specification says fixed joints do not use `<axis>` or `<limit>`, and nothing in
/// the dynamics uses `<calibration>` or `<safety_controller>`: published files with a
/// misspelt axis on a fixed joint (`xzy`), a fixed joint's limit without `velocity`, or a
/// safety controller without `k_velocity` build the same tree as without them, though
/// `urdf-rs` refuses each. The revolute joint's own axis and limits are still read.
#[test]
fn what_a_joint_does_not_use_is_not_read() {
    let robot = |fixed_extra: &str, moving_extra: &str| {
        format!(
            r#"<robot name="a">
  <link name="base"/>
  <link name="plate"/>
  <link name="l1">
    <inertial><origin xyz="0 0 0.25"/><mass value="2"/>
      <inertia ixx="0.03" iyy="0.04" izz="0.05" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="top" type="fixed">
    <origin xyz="0 0 0.1"/><parent link="base"/><child link="plate"/>{fixed_extra}
  </joint>
  <joint name="j" type="revolute">
    <parent link="plate"/><child link="l1"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="2" effort="5" velocity="1"/>{moving_extra}
  </joint>
</robot>"#
        )
    };
    let plain = parse_urdf(&robot("", ""), "plain.urdf").unwrap();
    let extras = [
        (r#"<axis xzy="0 0 1"/>"#, ""),
        (r#"<axis xyz="0 0 0"/><limit lower="3" upper="-3"/>"#, ""),
        (r#"<mimic/>"#, r#"<calibration rising="x"/>"#),
        ("", r#"<safety_controller soft_lower_limit="-1"/>"#),
    ];
    for (fixed_extra, moving_extra) in extras {
        let text = robot(fixed_extra, moving_extra);
        assert!(
            urdf_rs::read_from_string(&text).is_err(),
            "{fixed_extra} {moving_extra}"
        );
        let t = parse_urdf(&text, "extra.urdf").unwrap_or_else(|e| panic!("{e}"));
        assert_same_tree(&plain, &t);
        assert_eq!(t.bodies[0].joint.axis, [0.0, 1.0, 0.0]);
    }
    // The same misspelt axis on the revolute joint is an error at its line.
    let text = robot("", "").replace(r#"<axis xyz="0 1 0"/>"#, r#"<axis xzy="0 1 0"/>"#);
    let line = text.lines().position(|l| l.contains("xzy")).unwrap() + 1;
    let e = parse_urdf(&text, "bad.urdf").unwrap_err().to_string();
    assert!(
        e.contains(&format!("bad.urdf:{line}:")) && e.contains("`xyz`"),
        "{e}"
    );
}

/// Gazebo extensions often use a namespace prefix that the file never declares
/// (`<sensor:camera>`); the TinyXML reader of ROS accepts them, and so does eldyn. An error
/// later on the root element's line (the whole file on one line) keeps its column as
/// written.
#[test]
fn undeclared_namespace_prefixes_are_accepted() {
    let body = r#"<link name="base"/><link name="l1"><inertial><mass value="2"/>
      <inertia ixx="0.03" iyy="0.04" izz="0.05" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j" type="continuous"><parent link="base"/><child link="l1"/></joint>"#;
    let plain = parse_urdf(&format!(r#"<robot name="a">{body}</robot>"#), "p.urdf").unwrap();
    let gazebo = r#"<gazebo reference="l1"><sensor:camera name="rgb"><controller:plugin
        name="c" xacro:x="1"/></sensor:camera></gazebo>"#;
    let text = format!(r#"<robot name="a">{gazebo}{body}</robot>"#);
    assert!(roxmltree::Document::parse(&text).is_err());
    let t = parse_urdf(&text, "gazebo.urdf").unwrap_or_else(|e| panic!("{e}"));
    assert_same_tree(&plain, &t);
    let one_line = r#"<robot name="a"><gazebo><s:x/></gazebo><link name="b"><inertial><mass value="-1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link></robot>"#;
    let e = parse_urdf(one_line, "line.urdf").unwrap_err().to_string();
    let col = one_line.find("<mass").unwrap() + 1;
    assert!(e.contains(&format!("line.urdf:1:{col}")), "{e}");
}

/// A document type declaration is XML 1.0 and TinyXML skips it: a file with one, with an
/// internal subset that declares entities (one with a `>` in its value) and an attribute
/// list, and a predefined entity and a character reference in a name, is read as the
/// same file without it. A reference to the declared entity is a located error naming it
/// (neither TinyXML nor `urdf-rs` expands it), and so is an entity that expands into a
/// billion characters.
#[test]
fn a_document_type_declaration_is_read_past() {
    let body = r#"<link name="base"/><link name="l&amp;1"><inertial><mass value="2"/>
      <inertia ixx="0.03" iyy="0.04" izz="0.05" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j&#49;" type="continuous"><parent link="base"/><child link="l&amp;1"/>
  <origin xyz="0 0 0.4"/></joint>"#;
    let plain = parse_urdf(&format!(r#"<robot name="a">{body}</robot>"#), "p.urdf").unwrap();
    assert_eq!(plain.bodies[0].joint.name, "j1");
    let dtd = r#"<?xml version="1.0"?>
<!DOCTYPE robot [
  <!ENTITY height "0.4">
  <!ENTITY arrow "a > b">
  <!ATTLIST robot note CDATA #IMPLIED>
]>
"#;
    let text = format!(r#"{dtd}<robot name="a">{body}</robot>"#);
    assert!(roxmltree::Document::parse(&text).is_err());
    let t = parse_urdf(&text, "dtd.urdf").unwrap_or_else(|e| panic!("{e}"));
    assert_same_tree(&plain, &t);
    let bare = format!("<!DOCTYPE robot>\n<robot name=\"a\">{body}</robot>");
    assert_same_tree(&plain, &parse_urdf(&bare, "bare.urdf").unwrap());
    let commented = text.replace("]>", "  <!-- don't expand ] anything > here -->\n]>");
    assert_ne!(commented, text);
    let t = parse_urdf(&commented, "commented.urdf").unwrap_or_else(|e| panic!("{e}"));
    assert_same_tree(&plain, &t);

    let used = text.replace(r#"xyz="0 0 0.4""#, r#"xyz="0 0 &height;""#);
    let e = parse_urdf(&used, "used.urdf").unwrap_err().to_string();
    let line = used[..used.find("&height;").unwrap()].lines().count();
    let col = used
        .lines()
        .nth(line - 1)
        .unwrap()
        .find("&height;")
        .unwrap()
        + 1;
    assert!(
        e.starts_with(&format!(
            "used.urdf:{line}:{col}: `&height;` refers to an entity"
        )),
        "{e}"
    );

    let mut laughs = String::from("<!DOCTYPE robot [\n<!ENTITY l0 \"ha\">\n");
    for k in 1..10 {
        let prev = format!("&l{};", k - 1).repeat(10);
        laughs.push_str(&format!("<!ENTITY l{k} \"{prev}\">\n"));
    }
    laughs.push_str("]>\n<robot name=\"&l9;\"><link name=\"b\"/></robot>\n");
    let e = parse_urdf(&laughs, "laughs.urdf").unwrap_err().to_string();
    assert!(e.starts_with("laughs.urdf:3:"), "{e}");
    assert!(e.contains("malformed XML"), "{e}");
}

/// An inertia whose principal moments break the triangle inequality (0.1 + 0.1 < 0.3) is
/// positive semidefinite and valid URDF: it is used as given. The joint turns about the
/// default axis x, so M = Ixx + m·0.1² whatever q.
#[test]
fn inertias_that_break_the_triangle_inequality_are_used_as_given() {
    let t = fixture("triangle.urdf");
    let b = &t.bodies[0];
    assert_eq!(
        b.inertia.inertia,
        [[0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.3]]
    );
    assert_eq!(b.joint.axis, [1.0, 0.0, 0.0]);
    for q in [0.0, 0.7, -2.0] {
        let m = crba(&t, &[q]).unwrap();
        assert!(close(m[(0, 0)], 0.1 + 1.0 * 0.1 * 0.1), "M = {}", m[(0, 0)]);
    }
}

/// A pendulum of two point masses in the x–z plane whose second joint mimics the first,
/// θ₂ = a θ₁ + b: the reduced dynamics from the kinematics directly. With φ = (1 + a) θ₁ + b
/// the second mass is at p₁ + l₂ (−sin φ, 0, −cos φ), so
/// M = m₁ l₁² + m₂ (l₁² + (1 + a)² l₂² + 2 (1 + a) l₁ l₂ cos θ₂),
/// g = 9.81 ((m₁ + m₂) l₁ sin θ₁ + m₂ l₂ (1 + a) sin φ) and C q̇ = ½ M′ θ̇₁².
#[test]
fn a_mimic_joint_moves_with_its_source_coordinate() {
    let (m1, m2, l1, l2, a, b) = (1.5, 0.7, 0.6, 0.4, -1.7, 0.3);
    let text = format!(
        r#"<robot name="coupled">
  <link name="base"/>
  <link name="one"><inertial><origin xyz="0 0 -{l1}"/><mass value="{m1}"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="two"><inertial><origin xyz="0 0 -{l2}"/><mass value="{m2}"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="first" type="continuous">
    <parent link="base"/><child link="one"/><axis xyz="0 1 0"/>
  </joint>
  <joint name="second" type="continuous">
    <parent link="one"/><child link="two"/><origin xyz="0 0 -{l1}"/><axis xyz="0 1 0"/>
    <mimic joint="first" multiplier="{a}" offset="{b}"/>
  </joint>
</robot>"#
    );
    let t = parse_urdf(&text, "coupled.urdf").unwrap();
    assert_eq!((t.bodies.len(), t.dof()), (2, 1));
    for k in 0..20 {
        let th = -3.0 + 0.31 * k as f64;
        let thd = 1.3 - 0.17 * k as f64;
        let t2 = a * th + b;
        let phi = th + t2;
        let m = m1 * l1 * l1
            + m2 * (l1 * l1 + (1.0 + a).powi(2) * l2 * l2)
            + 2.0 * m2 * (1.0 + a) * l1 * l2 * t2.cos();
        let dm = -2.0 * m2 * (1.0 + a) * l1 * l2 * a * t2.sin();
        let g = 9.81 * ((m1 + m2) * l1 * th.sin() + m2 * l2 * (1.0 + a) * phi.sin());
        let scale = m.abs() + g.abs();
        assert!((crba(&t, &[th]).unwrap()[(0, 0)] - m).abs() < 1e-12 * scale);
        assert!((gravity_vector(&t, &[th]).unwrap()[0] - g).abs() < 1e-12 * scale);
        let cqd = rnea(&t, &[th], &[thd], &[0.0]).unwrap()[0] - g;
        assert!(
            (cqd - 0.5 * dm * thd * thd).abs() < 1e-12 * scale,
            "C q̇ at {th}"
        );
        let qdd = 0.8 - 0.1 * k as f64;
        let tau = rnea(&t, &[th], &[thd], &[qdd]).unwrap()[0];
        assert!((tau - (m * qdd + 0.5 * dm * thd * thd + g)).abs() < 1e-12 * scale);
    }
}

/// A `<mimic>` on a fixed joint has no effect: the tree is the one without the element.
#[test]
fn a_mimic_element_on_a_fixed_joint_is_ignored() {
    let path = format!(
        "{}/tests/fixtures/urdf/mimic_on_fixed.urdf",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    let with = fixture("mimic_on_fixed.urdf");
    assert_eq!((with.bodies.len(), with.dof()), (2, 2));
    assert!(!with.has_mimic());
    let without = text.replace(r#"<mimic joint="j1" multiplier="-1"/>"#, "");
    assert_ne!(without, text);
    assert_same_tree(&with, &parse_urdf(&without, "plain.urdf").unwrap());
}

/// A chain whose second and third joints mimic the first: their limits narrow the first
/// joint's coordinate to the positions that keep every joint within its own `<limit>`, in
/// the tree and in the generated model's coordinates; limits that leave no position are a
/// located error.
#[test]
fn mimic_joint_limits_narrow_the_coordinate_they_follow() {
    // Each joint as its type and, for a revolute joint, its limits.
    let joint = |limits: Option<(f64, f64)>| match limits {
        Some((lo, hi)) => {
            format!(r#"type="revolute"><limit lower="{lo}" upper="{hi}" effort="1" velocity="1"/>"#)
        }
        None => r#"type="continuous">"#.to_string(),
    };
    let chain =
        |first: Option<(f64, f64)>, second: Option<(f64, f64)>, third: Option<(f64, f64)>| {
            format!(
                r#"<robot name="narrow">
  <link name="base"/>
  <link name="l1"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="l2"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="l3"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" {}
    <parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="j2" {}
    <parent link="l1"/><child link="l2"/><origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>
    <mimic joint="j1" multiplier="2" offset="0.5"/>
  </joint>
  <joint name="j3" {}
    <parent link="l2"/><child link="l3"/><origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>
    <mimic joint="j2" multiplier="-0.5"/>
  </joint>
</robot>"#,
                joint(first),
                joint(second),
                joint(third)
            )
        };
    // j2 = 2 q + 0.5 in [-1, 1]: q in [-0.75, 0.25]; j3 = -0.5 j2 = -q - 0.25 in
    // [-0.2, 2]: q in [-2.25, -0.05]; with j1's own [-1, 1]: q in [-0.75, -0.05].
    let cases = [
        (
            Some((-1.0, 1.0)),
            Some((-1.0, 1.0)),
            Some((-0.2, 2.0)),
            Some((-0.75, -0.05)),
        ),
        // A continuous first joint takes its range from the joints that mimic it.
        (None, Some((-1.0, 1.0)), None, Some((-0.75, 0.25))),
        // Without limits on the mimic joints the coordinate keeps its own.
        (Some((-1.0, 1.0)), None, None, Some((-1.0, 1.0))),
        (None, None, None, None),
    ];
    for (first, second, third, want) in cases {
        let text = chain(first, second, third);
        let tree = parse_urdf(&text, "narrow.urdf").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(tree.dof(), 1);
        let limits = tree.coordinate_limits().unwrap();
        match (limits[0], want) {
            (Some((l, h)), Some((lo, hi))) => {
                assert!(close(l, lo) && close(h, hi), "{first:?}: [{l}, {h}]")
            }
            (got, want) => assert_eq!(got, want),
        }
        let model = eldyn_codegen::multibody::tree_model(&tree, "narrow.urdf");
        assert_eq!(model.coordinates[0].limits, limits[0]);
    }
    // j3 in [1, 2] needs q in [-2.25, -1.25], outside j1's [-1, 1]: refused at j3's mimic.
    let none = chain(Some((-1.0, 1.0)), Some((-1.0, 1.0)), Some((1.0, 2.0)));
    let err = parse_urdf(&none, "none.urdf").unwrap_err().to_string();
    assert!(
        err.starts_with(
            "none.urdf:18:5: joint \"j3\": <mimic joint=\"j2\">: its limits [1, 2] leave joint \"j1\" no admissible position"
        ),
        "{err}"
    );
    // A tree changed after loading is checked again by `validate`.
    let mut tree = parse_urdf(
        &chain(Some((-1.0, 1.0)), None, Some((-2.0, 2.0))),
        "ok.urdf",
    )
    .unwrap();
    tree.bodies[2].joint.limits = Some((1.0, 2.0));
    let err = tree.validate().unwrap_err().to_string();
    assert!(
        err.contains("the limits of mimic joint \"j3\" leave the coordinate it follows no admissible position"),
        "{err}"
    );
}

/// The interval arithmetic of a mimic joint's limits at its edges: a multiplier of zero
/// (the joint stands at its offset), a negative one (the interval turns over), and one so
/// small that the interval overflows (no constraint rather than infinite limits).
#[test]
fn mimic_limits_at_the_edges_of_the_multiplier() {
    use eldyn_codegen::tree::narrow_by_mimic;
    let own = Some((-1.0, 1.0));
    assert_eq!(narrow_by_mimic(own, (0.0, 1.0), 0.0, 0.5), Some(own));
    assert_eq!(narrow_by_mimic(own, (0.0, 1.0), 0.0, 1.5), None);
    assert_eq!(
        narrow_by_mimic(own, (-0.5, 0.25), -1.0, 0.0),
        Some(Some((-0.25, 0.5)))
    );
    assert_eq!(
        narrow_by_mimic(None, (-0.5, 0.25), -1.0, 0.0),
        Some(Some((-0.25, 0.5)))
    );
    assert_eq!(narrow_by_mimic(own, (-1.0, 1.0), 1e-310, 0.0), Some(own));
    assert_eq!(narrow_by_mimic(None, (-1.0, 1.0), 1e-310, 0.0), Some(None));
    // Touching intervals leave one position.
    assert_eq!(
        narrow_by_mimic(own, (1.0, 2.0), 1.0, 0.0),
        Some(Some((1.0, 1.0)))
    );
}
