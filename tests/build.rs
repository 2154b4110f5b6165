//! Generates the models of `fixtures/generated/` (descriptions that exist to test the
//! generator, not to be bundled) into `OUT_DIR`, so that the tests compile them.

fn main() {
    let built = eldyn_codegen::Builder::new()
        .folder("fixtures/generated")
        .display_prefix("tests/fixtures/generated")
        .registry("robots.rs")
        .compile();
    if let Err(e) = built {
        eprintln!("{e}");
        std::process::exit(1);
    }
}
