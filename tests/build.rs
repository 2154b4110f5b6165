//! Generates the models of `fixtures/generated/` (descriptions that exist to test the
//! generator, not to be bundled) into `OUT_DIR`, so that the tests compile them, with the
//! articulated-body forward dynamics of the tree models; and the bundled arms again with
//! it, as `<stem>_articulated`.

fn main() {
    let fixtures = eldyn_codegen::Builder::new()
        .folder("fixtures/generated")
        .display_prefix("tests/fixtures/generated")
        .registry("robots.rs")
        .articulated(true)
        .compile();
    if let Err(e) = fixtures {
        eprintln!("{e}");
        std::process::exit(1);
    }
    let mut arms = eldyn_codegen::Builder::new()
        .display_prefix("robots/descriptions")
        .bounds(eldyn_codegen::BoundsMode::Off)
        .articulated(true);
    for file in [
        "gripper_arm.urdf",
        "panda.urdf",
        "puma560.dh.toml",
        "ur5.urdf",
    ] {
        let path = format!("../robots/descriptions/{file}");
        let stem = file.split('.').next().unwrap_or(file);
        arms = arms
            .description(&path)
            .module_name(&path, format!("{stem}_articulated"));
    }
    if let Err(e) = arms.compile() {
        eprintln!("{e}");
        std::process::exit(1);
    }
}
