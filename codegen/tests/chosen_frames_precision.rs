//! Body frames of the generator's choosing (built when some joint axis is not a coordinate
//! axis) on geometry where they are computed from short differences, checked against the
//! numeric reference to round-off:
//!
//! - two consecutive joint axes that are parallel but for a rounded angle (a rotation by
//!   3.1416 rather than π puts them 7e-6 rad apart): their common normal has its foot tens
//!   of kilometres away, and a body frame placed there cancelled lever arms of that size
//!   in every inertia (M₁₁ came out 3e-7 off); the frame now stays at the joint;
//! - an axis written as a coordinate axis with a small error (`-1 1e-7 0`): the part of
//!   the x axis across it was perpendicular to it only to 1e-9, and g came out 6e-9 off;
//!   every chosen x axis is now made perpendicular by two Gram–Schmidt steps.

mod reference_util;

use reference_util::agrees_with_the_reference;

const NEAR_PARALLEL: &str = r#"<?xml version="1.0"?>
<robot name="near_parallel">
  <link name="base"/>
  <joint name="j1" type="continuous">
    <parent link="base"/><child link="l1"/>
    <origin xyz="-0.149 0.486 -0.256" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="l1"><inertial><origin xyz="-0.24 -0.17 -0.43" rpy="0 0 0"/><mass value="3.5"/>
    <inertia ixx="0.24" ixy="0.02" ixz="0.03" iyy="0.31" iyz="-0.04" izz="0.41"/></inertial></link>
  <!-- Ry(3.1416) between two right angles: j2's axis is j1's turned by 7.3e-6 rad. -->
  <joint name="j2" type="continuous">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.425" rpy="-1.5708 3.1416 -1.5707963267948966"/>
    <axis xyz="1 0 0"/>
  </joint>
  <link name="l2"><inertial><origin xyz="0.16 -0.43 -0.43" rpy="0 0 0"/><mass value="1.0"/>
    <inertia ixx="0.27" ixy="0.01" ixz="-0.01" iyy="0.28" iyz="0.01" izz="0.23"/></inertial></link>
  <!-- A skewed axis, so that the generator chooses the body frames. -->
  <joint name="j3" type="continuous">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="-0.5 0 0.037" rpy="0 0 0"/>
    <axis xyz="0.48 0.6 -0.64"/>
  </joint>
  <link name="l3"><inertial><origin xyz="0 0.32 -0.1" rpy="0 0 0"/><mass value="1.5"/>
    <inertia ixx="0.47" ixy="0.03" ixz="-0.01" iyy="0.82" iyz="-0.08" izz="0.39"/></inertial></link>
</robot>
"#;

#[test]
fn nearly_parallel_axes_keep_the_digits_of_the_dynamics() {
    agrees_with_the_reference(NEAR_PARALLEL, 1e-13);
}

/// One joint whose axis is −x but for 1e-7, its body rotated and a fixed child on it.
const NEARLY_ON_X: &str = r#"<?xml version="1.0"?>
<robot name="nearly_on_x">
  <link name="base"/>
  <joint name="j" type="continuous">
    <parent link="base"/><child link="l0"/>
    <origin xyz="0.37 -0.33 0.43" rpy="1.43 -2.02 -0.37"/>
    <axis xyz="-1 1e-7 0"/>
  </joint>
  <link name="l0"><inertial><origin xyz="-0.37 0.12 -0.42" rpy="1.34 -0.09 -0.43"/>
    <mass value="3.0"/>
    <inertia ixx="0.21" ixy="-0.05" ixz="0.09" iyy="0.23" iyz="0.02" izz="0.22"/></inertial></link>
  <joint name="flange" type="fixed">
    <parent link="l0"/><child link="l1"/>
    <origin xyz="0 0.41 0.2" rpy="-2.06 2.68 -2.95"/>
  </joint>
  <link name="l1"><inertial><origin xyz="-0.45 0 -0.4" rpy="3.1416 3.1416 -1.5707963267948966"/>
    <mass value="0.4"/>
    <inertia ixx="0.08" ixy="-0.02" ixz="0.04" iyy="0.12" iyz="0.02" izz="0.14"/></inertial></link>
</robot>
"#;

#[test]
fn an_axis_nearly_on_a_coordinate_axis_keeps_the_digits_of_the_dynamics() {
    agrees_with_the_reference(NEARLY_ON_X, 1e-13);
}
