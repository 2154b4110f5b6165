//! Build-script support kept for existing callers: [`generate_dir`] is
//! [`Builder`] with one folder and the `robots.rs` registry.

use crate::build::Builder;
use crate::diag::Diagnostic;
use std::path::Path;

pub use crate::build::{GeneratedModule, BUILD_TIME_BOUNDS_MAX_DOF};

/// What [`generate_dir`] did (the [`Generated`](crate::build::Generated) of the builder).
pub type DirOutput = crate::build::Generated;

/// Writes `text` to `path` unless the file already holds exactly that text, so that an
/// unchanged description never triggers recompilation. Returns whether it wrote.
pub fn write_if_changed(path: &Path, text: &str) -> std::io::Result<bool> {
    if std::fs::read_to_string(path).ok().as_deref() == Some(text) {
        return Ok(false);
    }
    std::fs::write(path, text)?;
    Ok(true)
}

/// Generates every description in `dir` (sorted by file name) into `out/<module>.rs`, plus
/// `out/robots.rs` declaring the modules and the registry `MODELS`. `display_prefix` is
/// prepended to file names in headers and diagnostics (e.g. `robots/descriptions`).
///
/// All descriptions are tried; every failure is returned. Bound constants as
/// [`BoundsMode::StoredOrComputed`](crate::build::BoundsMode::StoredOrComputed).
pub fn generate_dir(
    dir: &Path,
    out: &Path,
    display_prefix: &str,
) -> Result<DirOutput, Vec<Diagnostic>> {
    Builder::new()
        .folder(dir)
        .out_dir(out)
        .display_prefix(display_prefix)
        .registry("robots.rs")
        .generate()
}
