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
