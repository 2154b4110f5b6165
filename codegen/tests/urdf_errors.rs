//! Every URDF validation error has a failing fixture under
//! `tests/fixtures/urdf/fail/`, and its message names the file, line,
//! column, element and attribute.

use eldyn_codegen::urdf::load_urdf;

/// (fixture, expected message after the directory part of the path).
const CASES: &[(&str, &str)] = &[
    ("malformed.urdf", "malformed.urdf:5:1: malformed XML: expected 'link' tag, not 'robot'"),
    ("not_robot.urdf", "not_robot.urdf:2:1: <sdf>: the root element of a URDF file must be <robot>"),
    ("no_root.urdf", "no_root.urdf:2:1: robot \"bad\": <robot>: no root link: every link is the child of a joint (kinematic loop)"),
    ("two_roots.urdf", "two_roots.urdf:5:3: link \"stray\": <link>: several root links (\"base\", \"stray\")"),
    ("cycle.urdf", "cycle.urdf:11:3: joint \"cd\": <joint>: joint is part of a kinematic loop"),
    ("self_loop.urdf", "self_loop.urdf:11:5: joint \"spin\": <child link=\"l1\">: a joint cannot connect a link to itself"),
    ("dup_link.urdf", "dup_link.urdf:5:3: link \"l1\": <link>: duplicate link name (first defined at line 4)"),
    ("dup_joint.urdf", "dup_joint.urdf:10:3: joint \"j1\": <joint>: duplicate joint name (first defined at line 6)"),
    ("missing_parent.urdf", "missing_parent.urdf:6:5: joint \"j1\": <parent link=\"bsae\">: no link named \"bsae\""),
    ("missing_child.urdf", "missing_child.urdf:7:5: joint \"j1\": <child link=\"l_1\">: no link named \"l_1\""),
    ("two_parents.urdf", "two_parents.urdf:16:5: joint \"j3\": <child link=\"l1\">: link \"l1\" is already the child of joint \"j1\" (line 6)"),
    ("floating.urdf", "floating.urdf:5:3: joint \"free\": <joint type=\"floating\">: floating joints are not supported"),
    ("planar.urdf", "planar.urdf:5:3: joint \"free\": <joint type=\"planar\">: planar joints are not supported"),
    ("unknown_type.urdf", "unknown_type.urdf:5:3: joint \"j1\": <joint type=\"revolut\">: unknown joint type \"revolut\""),
    ("mimic_unknown.urdf", "mimic_unknown.urdf:16:5: joint \"j2\": <mimic joint=\"j9\">: no joint named \"j9\" to mimic"),
    ("mimic_self.urdf", "mimic_self.urdf:16:5: joint \"j2\": <mimic joint=\"j2\">: a joint cannot mimic itself"),
    ("mimic_cycle.urdf", "mimic_cycle.urdf:16:5: joint \"j2\": <mimic joint=\"j3\">: mimic joints form a cycle (j2 → j3 → j2)"),
    ("mimic_fixed_source.urdf", "mimic_fixed_source.urdf:15:5: joint \"j2\": <mimic joint=\"j1\">: joint \"j1\" (line 7) is fixed; a mimic joint follows a movable joint"),
    ("mimic_no_joint.urdf", "mimic_no_joint.urdf:16:5: joint \"j2\": <mimic>: missing required attribute `joint`"),
    ("mimic_limits.urdf", "mimic_limits.urdf:15:5: joint \"j2\": <mimic joint=\"j1\">: its limits [3, 4] leave joint \"j1\" no admissible position"),
    ("mimic_bad_multiplier.urdf", "mimic_bad_multiplier.urdf:16:5: joint \"j2\": <mimic multiplier=\"two\">: expected a number, found \"two\""),
    ("zero_axis.urdf", "zero_axis.urdf:9:5: joint \"elbow\": <axis xyz=\"0 0 0\">: axis must be non-zero"),
    ("short_vector.urdf", "short_vector.urdf:8:5: joint \"elbow\": <axis xyz=\"0 1\">: expected three numbers, found 2"),
    ("missing_limit.urdf", "missing_limit.urdf:5:3: joint \"elbow\": <limit>: prismatic joints require a <limit> element"),
    ("reversed_limit.urdf", "reversed_limit.urdf:8:5: joint \"elbow\": <limit lower=\"1.5\" upper=\"-1.5\">: lower limit exceeds upper limit"),
    ("bad_number.urdf", "bad_number.urdf:8:5: joint \"elbow\": <origin rpy=\"0 zero 0\">: expected a number, found \"zero\""),
    ("nan_origin.urdf", "nan_origin.urdf:8:5: joint \"elbow\": <origin xyz=\"0 NaN 0.1\">: numbers must be finite, found \"NaN\""),
    ("negative_mass.urdf", "negative_mass.urdf:7:7: link \"l1\": <mass value=\"-1.0\">: mass must be non-negative"),
    ("infinite_mass.urdf", "infinite_mass.urdf:7:7: link \"l1\": <mass value=\"inf\">: numbers must be finite, found \"inf\""),
    ("not_psd.urdf", "not_psd.urdf:8:7: link \"l1\": <inertia>: inertia tensor is not positive semidefinite"),
    ("dup_origin.urdf", "dup_origin.urdf:9:5: joint \"elbow\": <origin>: only one <origin> is allowed in <joint> (the first is at line 8)"),
    ("dup_axis.urdf", "dup_axis.urdf:10:5: joint \"elbow\": <axis>: only one <axis> is allowed in <joint> (the first is at line 8)"),
    ("dup_mass.urdf", "dup_mass.urdf:8:7: link \"l1\": <mass>: only one <mass> is allowed in <inertial> (the first is at line 6)"),
    ("dyn_bad_number.urdf", "dyn_bad_number.urdf:8:7: joint \"elbow\": <dynamics damping=\"x\">: expected a number, found \"x\""),
    ("dyn_negative.urdf", "dyn_negative.urdf:8:7: joint \"elbow\": <dynamics damping=\"-0.5\">: friction coefficients must be finite and non-negative"),
    ("version.urdf", "version.urdf:2:1: robot \"bad\": <robot version=\"2.0\">: unsupported URDF version \"2.0\" (the format has versions 1.0 and 1.1)"),
    ("missing_izz.urdf", "missing_izz.urdf:8:7: link \"l1\": <inertia>: missing required attribute `izz`"),
];

#[test]
fn every_failing_fixture_reports_its_located_error() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/urdf/fail");
    let mut failures = Vec::new();
    for (file, want) in CASES {
        let path = format!("{dir}/{file}");
        match load_urdf(&path) {
            Ok(_) => failures.push(format!("{file}: parsed without error")),
            Err(e) => {
                let got = e.to_string();
                let expected = format!("{dir}/{want}");
                if !got.starts_with(&expected) {
                    failures.push(format!("{file}:\n  got  {got}\n  want {expected}…"));
                }
                assert_eq!(e.file, path);
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_fixture_in_the_directory_is_covered() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/urdf/fail");
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    let mut covered: Vec<String> = CASES.iter().map(|(f, _)| f.to_string()).collect();
    covered.sort();
    assert_eq!(files, covered);
}

#[test]
fn unreadable_file_is_an_error_not_a_panic() {
    let e = load_urdf("/nonexistent/robot.urdf").unwrap_err();
    assert!(e
        .to_string()
        .starts_with("/nonexistent/robot.urdf:1:1: cannot read file"));
}

/// Truncated and corrupted versions of a real file give errors, never panics.
#[test]
fn corrupted_files_never_panic() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../robots/descriptions/gripper_arm.urdf"
    );
    let text = std::fs::read_to_string(path).unwrap();
    assert!(eldyn_codegen::urdf::parse_urdf(&text, "g.urdf").is_ok());
    let bytes = text.as_bytes();
    for cut in (0..bytes.len()).step_by(17) {
        let _ = eldyn_codegen::urdf::parse_urdf(&text[..cut], "g.urdf");
    }
    let replacements: [&[u8]; 6] = [b"x", b"-", b"\"", b"<", b"9e999", b" "];
    for (k, at) in (0..bytes.len()).step_by(23).enumerate() {
        let mut v = bytes[..at].to_vec();
        v.extend_from_slice(replacements[k % replacements.len()]);
        v.extend_from_slice(&bytes[(at + 1).min(bytes.len())..]);
        if let Ok(s) = String::from_utf8(v) {
            if let Ok(t) = eldyn_codegen::urdf::parse_urdf(&s, "g.urdf") {
                assert!(t.validate().is_ok());
            }
        }
    }
}

#[test]
fn load_description_dispatches_on_extension() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/descriptions");
    let t = eldyn_codegen::tree::load_description(format!("{dir}/pelican.urdf")).unwrap();
    assert_eq!(t.dof(), 2);
    let t = eldyn_codegen::tree::load_description(format!("{dir}/puma560.dh.toml")).unwrap();
    assert_eq!(t.dof(), 6);
    let e = eldyn_codegen::tree::load_description(format!("{dir}/README.md")).unwrap_err();
    assert!(e.message.contains("unknown tree description type"));
}

/// A link fixed to the base never moves, so its inertia is not in the dynamics and an
/// indefinite placeholder tensor there is not an error (TIAGo's antenna links carry one);
/// on a link that moves, the same tensor is.
#[test]
fn an_indefinite_tensor_on_a_link_fixed_to_the_base_is_not_read() {
    // TIAGo's antenna tensor: principal moments −3.5e-8, 3.5e-8, 9.1e-8.
    let antenna = r#"<inertial><mass value="0.000001"/><inertia ixx="0.00000002371"
        ixy="0.00000006119" ixz="0.00000001179" iyy="0.00000002833" iyz="0.00000000774"
        izz="0.00000003849"/></inertial>"#;
    let arm = |antenna_link: &str, parent: &str| {
        format!(
            r#"<robot name="base_with_antenna">
  <link name="footprint"/>
  <joint name="base_joint" type="fixed"><parent link="footprint"/><child link="base"/>
    <origin xyz="0 0 0.1"/></joint>
  <link name="base"><inertial><mass value="30"/>
    <inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="antenna_joint" type="fixed"><parent link="{parent}"/><child link="antenna"/>
    <origin xyz="-0.2 0.1 0.2"/></joint>
  <link name="antenna">{antenna_link}</link>
  <joint name="torso" type="prismatic"><parent link="base"/><child link="torso"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="0.35" effort="100" velocity="0.1"/></joint>
  <link name="torso"><inertial><origin xyz="0 0 0.2"/><mass value="10"/>
    <inertia ixx="0.5" iyy="0.5" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="head" type="revolute"><parent link="torso"/><child link="head"/>
    <origin xyz="0.1 0 0.5"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="head"><inertial><origin xyz="0.05 0.01 0"/><mass value="2"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
</robot>"#
        )
    };
    let parse = |text: &str| eldyn_codegen::urdf::parse_urdf(text, "tiago_like.urdf");
    let with = parse(&arm(antenna, "base")).unwrap();
    let without = parse(&arm("", "base")).unwrap();
    let q = [0.2, 0.7];
    let m = eldyn_codegen::reference::crba(&with, &q).unwrap();
    assert_eq!(m, eldyn_codegen::reference::crba(&without, &q).unwrap());
    assert!(m[(0, 0)] > 11.9, "the torso and head move: {m}");
    // Fixed to the head, the antenna moves with it, and its tensor is refused.
    let e = parse(&arm(antenna, "head")).unwrap_err().to_string();
    assert!(
        e.starts_with("tiago_like.urdf:9:58: link \"antenna\": <inertia>: inertia tensor is not positive semidefinite (principal moments -3.5"),
        "{e}"
    );
}
