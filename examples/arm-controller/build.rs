//! Generates `OUT_DIR/arm.rs` from `arm.urdf`. The certified bound constants come from
//! `arm.bounds.toml` (written by `eldyn bounds arm.urdf --write`) while it matches.

fn main() -> Result<(), eldyn_codegen::build::Error> {
    eldyn_codegen::Builder::new()
        .description("arm.urdf")
        .compile()?;
    Ok(())
}
