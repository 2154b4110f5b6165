//! The build-script driver: sorted scan, write-only-when-changed, distinct module names,
//! every bad description reported.

use eldyn_codegen::cargo::generate_dir;
use eldyn_tests::description;
use std::path::PathBuf;

fn scratch(name: &str) -> (PathBuf, PathBuf) {
    let base = std::env::temp_dir().join(format!("eldyn-build-dir-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let (dir, out) = (base.join("descriptions"), base.join("out"));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::create_dir_all(&out).unwrap();
    (dir, out)
}

#[test]
fn generates_sorted_modules_and_rewrites_only_changes() {
    let (dir, out) = scratch("ok");
    std::fs::copy(description("pendulum.toml"), dir.join("z-pendulum.toml")).unwrap();
    std::fs::copy(description("pendulum.toml"), dir.join("z_pendulum.toml")).unwrap();
    std::fs::copy(description("pelican.toml"), dir.join("arm.toml")).unwrap();
    std::fs::write(dir.join("notes.md"), "not a description").unwrap();
    let first = generate_dir(&dir, &out, "descriptions").unwrap();
    let names: Vec<&str> = first.modules.iter().map(|m| m.module.as_str()).collect();
    assert_eq!(names, ["arm", "z_pendulum", "z_pendulum_toml"]);
    assert_eq!(first.written.len(), 4, "three modules and the index");
    assert_eq!(first.rerun_if_changed[0], dir);
    assert!(
        first.rerun_if_changed.iter().all(|p| !p.starts_with(&out)),
        "nothing in OUT_DIR is an input"
    );
    let index = std::fs::read_to_string(out.join("robots.rs")).unwrap();
    assert!(index.contains("pub mod z_pendulum_toml {"));
    assert!(index.contains("&arm::HANDLE, &z_pendulum::HANDLE, &z_pendulum_toml::HANDLE"));

    let again = generate_dir(&dir, &out, "descriptions").unwrap();
    assert!(
        again.written.is_empty(),
        "unchanged descriptions rewrite nothing: {:?}",
        again.written
    );

    // A new file is a new module; nothing else is rewritten but the index.
    std::fs::copy(description("boom_crane.toml"), dir.join("crane.toml")).unwrap();
    let third = generate_dir(&dir, &out, "descriptions").unwrap();
    let written: Vec<String> = third
        .written
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(written, ["crane.rs", "robots.rs"]);
}

#[test]
fn every_bad_description_is_reported() {
    let (dir, out) = scratch("bad");
    let bad = eldyn_tests::workspace().join("tests/fixtures/bad");
    std::fs::copy(bad.join("unknown_symbol.toml"), dir.join("a.toml")).unwrap();
    std::fs::copy(description("pendulum.toml"), dir.join("b.toml")).unwrap();
    std::fs::copy(bad.join("nan_value.toml"), dir.join("c.toml")).unwrap();
    let errors = generate_dir(&dir, &out, "descriptions").unwrap_err();
    let text: Vec<String> = errors.iter().map(|e| e.to_string()).collect();
    assert_eq!(text.len(), 2, "{text:?}");
    assert!(
        text[0].starts_with("descriptions/a.toml:11:16: `mass.q.q`: unknown symbol"),
        "{}",
        text[0]
    );
    assert!(
        text[1].starts_with("descriptions/c.toml:4:5: `parameters.m`"),
        "{}",
        text[1]
    );
    assert!(!out.join("robots.rs").exists(), "no index after a failure");
}

#[test]
fn a_coordinate_that_moves_no_mass_is_a_warning_of_every_build() {
    let (dir, out) = scratch("massless");
    // The bundled two-link arm with a massless camera on a pan joint at the tip.
    let arm = std::fs::read_to_string(description("pelican.urdf")).unwrap();
    let tip = arm.rfind("</robot>").unwrap();
    let child = arm
        .match_indices("<child link=\"")
        .last()
        .map(|(i, m)| {
            let rest = &arm[i + m.len()..];
            rest[..rest.find('"').unwrap()].to_string()
        })
        .unwrap();
    let camera = format!(
        r#"  <joint name="pan" type="continuous"><parent link="{child}"/><child link="camera"/>
    <origin xyz="0.1 0 0"/><axis xyz="1 0 0"/></joint>
  <link name="camera"/>
"#
    );
    std::fs::write(
        dir.join("arm.urdf"),
        format!("{}{camera}{}", &arm[..tip], &arm[tip..]),
    )
    .unwrap();
    std::fs::copy(description("pendulum.toml"), dir.join("pendulum.toml")).unwrap();
    let expected = "descriptions/arm.urdf: coordinate pan moves no mass: M(q) has a zero row \
                    and column for it at every q";
    let first = generate_dir(&dir, &out, "descriptions").unwrap();
    assert_eq!(first.warnings.len(), 1, "{:?}", first.warnings);
    assert!(
        first.warnings[0].starts_with(expected),
        "{}",
        first.warnings[0]
    );
    let module = std::fs::read_to_string(out.join("arm.rs")).unwrap();
    let header: Vec<&str> = module.lines().take_while(|l| !l.is_empty()).collect();
    assert!(
        header
            .iter()
            .any(|l| l.starts_with(&format!("// Warning: {expected}"))),
        "{header:?}"
    );
    // A build that reuses the module reports it again.
    let again = generate_dir(&dir, &out, "descriptions").unwrap();
    assert!(again.written.is_empty(), "{:?}", again.written);
    assert_eq!(again.warnings, first.warnings);
}

/// The one diagnostic of a build of `dir` that must fail, after which no index is written.
fn the_one_error(dir: &std::path::Path, out: &std::path::Path) -> String {
    let errors = generate_dir(dir, out, "descriptions").unwrap_err();
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(!out.join("robots.rs").exists(), "no index after a failure");
    errors[0].to_string()
}

/// M(q) = 1 − 1.0001 sin²⁵⁶q is negative only within about 9e-4 of q = ±π/2, between the
/// configurations the loader samples; the bounds the build computes sample it there, and
/// the build fails with a located diagnostic instead of emitting a λmin below zero.
#[test]
fn a_mass_matrix_indefinite_in_a_narrow_region_fails_the_build() {
    let (dir, out) = scratch("indefinite");
    std::fs::write(
        dir.join("narrow.toml"),
        "name = \"narrow\"\npotential = \"0\"\n[[coordinates]]\nname = \"q\"\n\
         type = \"revolute\"\n[mass]\nq.q = \"1 - 1.0001*(sin(q)^64)^4\"\n",
    )
    .unwrap();
    let e = the_one_error(&dir, &out);
    assert!(
        e.starts_with(
            "descriptions/narrow.toml: `mass`: M(q) is not positive definite over the domain"
        ),
        "{e}"
    );
}

/// A stored `.bounds.toml` whose λmin is not positive (edited by hand, or written before
/// `eldyn bounds --write` refused such values) is not emitted as BOUNDS: the build fails on
/// the stored file's key.
#[test]
fn a_stored_lambda_min_that_is_not_positive_fails_the_build() {
    let (dir, out) = scratch("stored-indefinite");
    std::fs::copy(description("pendulum.toml"), dir.join("pendulum.toml")).unwrap();
    let stored = std::fs::read_to_string(description("pendulum.bounds.toml")).unwrap();
    let line = "lambda_min = { certified = 0.9999999999999999, sampled = 1.0 }";
    assert!(
        stored.contains(line),
        "the committed file changed: {stored}"
    );
    std::fs::write(
        dir.join("pendulum.bounds.toml"),
        stored.replace(line, "lambda_min = { certified = -1.5, sampled = -1.0 }"),
    )
    .unwrap();
    let e = the_one_error(&dir, &out);
    assert!(
        e.starts_with(
            "descriptions/pendulum.bounds.toml: `tight.lambda_min`: λmin{M} is stored as -1e0"
        ),
        "{e}"
    );
    // The committed file itself builds.
    std::fs::write(dir.join("pendulum.bounds.toml"), &stored).unwrap();
    generate_dir(&dir, &out, "descriptions").unwrap();
}
