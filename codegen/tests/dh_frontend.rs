//! DH frontend: conventions agree, errors are located.

mod reference_util;

use eldyn_codegen::dh::load_dh;
use eldyn_codegen::dh::parse_dh;
use eldyn_codegen::reference::{crba, gravity_vector, rnea};
use eldyn_codegen::tree::JointKind;
use reference_util::{fixture, max_diff, random_q, Rng};

#[test]
fn standard_and_modified_versions_give_the_same_dynamics() {
    let s = load_dh(fixture("dh/arm3_standard.dh.toml")).unwrap();
    let m = load_dh(fixture("dh/arm3_modified.dh.toml")).unwrap();
    assert_eq!(s.name, "arm3_standard");
    assert_eq!(s.bodies[2].joint.kind, JointKind::Prismatic);
    let mut rng = Rng::new(7);
    for _ in 0..100 {
        let q = random_q(&s, &mut rng);
        let qd = rng.vec(3, -2.0, 2.0);
        let qdd = rng.vec(3, -2.0, 2.0);
        let ms = crba(&s, &q).unwrap();
        let mm = crba(&m, &q).unwrap();
        assert!(
            (&ms - &mm).abs().max() < 1e-12,
            "M differs at {q:?}:\n{ms}\n{mm}"
        );
        let ts = rnea(&s, &q, &qd, &qdd).unwrap();
        let tm = rnea(&m, &q, &qd, &qdd).unwrap();
        assert!(max_diff(&ts, &tm) < 1e-12);
        // Gravity is not trivially zero: joint 2 moves against it.
        assert!(gravity_vector(&s, &q).unwrap()[1].abs() > 0.0);
    }
}

#[test]
fn dh_keys_and_defaults() {
    let t = parse_dh(
        "convention = \"modified\"\ngravity = [0.0, -9.81, 0.0]\n[[joint]]\nname = \"a\"\ntype = \"revolute\"\na = 0.5\nalpha = 0.0\nd = 0.0\nmass = 1.0\ncom = [0.0, 0.0, 0.0]\ninertia = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n",
        "dir/one.dh.toml",
    )
    .unwrap();
    assert_eq!(t.name, "one");
    assert_eq!(t.gravity, [0.0, -9.81, 0.0]);
    assert_eq!(t.bodies[0].joint.axis, [0.0, 0.0, 1.0]);
    assert_eq!(t.bodies[0].joint.limits, None);
    assert_eq!(t.bodies[0].joint.origin.translation, [0.5, 0.0, 0.0]);
}

fn base_row(extra: &str) -> String {
    format!(
        "convention = \"standard\"\n\n[[joint]]\nname = \"elbow\"\ntype = \"revolute\"\na = 0.1\nalpha = 0.0\nd = 0.0\nmass = 1.0\ncom = [0.0, 0.0, 0.0]\n{extra}"
    )
}

/// Principal moments that break the triangle inequality (1 + 1 < 3) are positive
/// semidefinite: accepted and used as given.
#[test]
fn inertias_that_break_the_triangle_inequality_are_accepted() {
    let t = parse_dh(
        &base_row("inertia = [1.0, 1.0, 3.0, 0.0, 0.0, 0.0]\n"),
        "arm.dh.toml",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let elbow = t.bodies.iter().find(|b| b.joint.name == "elbow").unwrap();
    let moments = elbow.inertia.principal_moments();
    for (got, want) in moments.iter().zip([1.0, 1.0, 3.0]) {
        assert!((got - want).abs() < 1e-12, "{moments:?}");
    }
}

fn err_of(text: &str) -> String {
    match parse_dh(text, "arm.dh.toml") {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn dh_errors_name_file_key_and_line() {
    let cases: Vec<(String, &str)> = vec![
        (
            base_row("inertia = [-1.0, 1.0, 1.0, 0.0, 0.0, 0.0]\n"),
            "arm.dh.toml:11:11: joint \"elbow\": inertia: inertia tensor is not positive semidefinite",
        ),
        (
            base_row("inertia = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\nlimits = [1.0, -1.0]\n"),
            "arm.dh.toml:12:10: joint \"elbow\": limits: lower limit exceeds upper limit",
        ),
        (
            base_row("inertia = [0.0, 0.0, 0.0, 0.0, 0.0, nan]\n"),
            "arm.dh.toml:11:11: joint \"elbow\": inertia: numbers must be finite",
        ),
        (
            base_row("inertia = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n").replace("mass = 1.0", "mass = -2.0"),
            "arm.dh.toml:9:8: joint \"elbow\": mass: mass must be non-negative",
        ),
        (
            base_row("inertia = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n").replace("\"revolute\"", "\"spherical\""),
            "arm.dh.toml:5:8: joint \"elbow\": type: unknown joint type \"spherical\"",
        ),
        (
            base_row("inertia = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n").replace("\"standard\"", "\"craig\""),
            "arm.dh.toml:1:14: convention: unknown convention \"craig\"",
        ),
        (
            base_row("inertia = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n[[joint]]\nname = \"elbow\"\ntype = \"revolute\"\na = 0.0\nalpha = 0.0\nd = 0.0\nmass = 0.0\ncom = [0.0, 0.0, 0.0]\ninertia = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n"),
            "arm.dh.toml:13:8: joint \"elbow\": name: duplicate joint name (first defined at line 4)",
        ),
        (
            base_row(""),
            "arm.dh.toml:3:1: missing field `inertia`",
        ),
        (
            base_row("inertia = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\nmas = 3.0\n"),
            "arm.dh.toml:12:1: unknown field `mas`",
        ),
    ];
    for (text, want) in cases {
        let got = err_of(&text);
        println!("{got}");
        assert!(got.starts_with(want), "got  {got}\nwant {want}…");
    }
}

/// Truncated and corrupted DH tables give errors, never panics.
#[test]
fn corrupted_dh_files_never_panic() {
    let text = std::fs::read_to_string(reference_util::desc("puma560.dh.toml")).unwrap();
    for cut in (0..text.len()).step_by(7) {
        if text.is_char_boundary(cut) {
            let _ = parse_dh(&text[..cut], "p.dh.toml");
        }
    }
    for (k, (at, _)) in text.char_indices().step_by(11).enumerate() {
        let rep = ["x", "-", "\"", "[", "nan", "1e999"][k % 6];
        let mut s = text[..at].to_owned();
        s.push_str(rep);
        s.push_str(&text[at..].chars().skip(1).collect::<String>());
        if let Ok(t) = parse_dh(&s, "p.dh.toml") {
            assert!(t.validate().is_ok());
        }
    }
}
