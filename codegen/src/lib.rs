//! # eldyn-codegen
//!
//! Build-time half of eldyn: robot descriptions become a symbolic model over a
//! hash-consed expression graph, and the model becomes straight-line Rust.
#![warn(missing_docs)]

// Symbolic engine, model layer and emission.
pub mod diag;
pub mod expr;
pub mod lagrangian;
pub mod model;

pub mod build;
pub mod cargo;
pub mod emit;
pub mod limits;
pub mod multibody;

// Tree frontends and numeric reference.
pub mod dh;
pub mod frontend_error;
pub mod reference;
pub mod tree;
pub mod urdf;

pub use build::{BoundsMode, Builder};
pub use diag::Diagnostic;
pub use emit::{emit_module, emit_module_costed, Costs};
pub use model::{Articulated, Coordinate, CoordinateKind, Dynamics, Model};

use std::path::Path;

/// The kinds of description the generator reads, chosen by file name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DescriptionKind {
    /// `*.toml` (but not `*.dh.toml` or `*.bounds.toml`): a hand-written Lagrangian model.
    Lagrangian,
    /// `*.urdf`: a URDF kinematic tree.
    Urdf,
    /// `*.dh.toml`: a Denavit–Hartenberg table.
    Dh,
}

impl DescriptionKind {
    /// The kind of the file at `path`, or `None` when the generator does not read it as a
    /// description (`*.bounds.toml` holds stored bound constants, see [`bounds_file`]).
    pub fn of(path: &Path) -> Option<DescriptionKind> {
        let name = path.file_name()?.to_str()?.to_ascii_lowercase();
        if name.ends_with(bounds_file::SUFFIX) {
            None
        } else if name.ends_with(".dh.toml") {
            Some(DescriptionKind::Dh)
        } else if name.ends_with(".toml") {
            Some(DescriptionKind::Lagrangian)
        } else if name.ends_with(".urdf") {
            Some(DescriptionKind::Urdf)
        } else {
            None
        }
    }
}

/// Reads the description at `path`; `display` is the path shown in diagnostics and in the
/// generated header (e.g. relative to the workspace).
pub fn load(path: &Path, display: &str) -> Result<Model, Diagnostic> {
    let source = read_description(path, display)?;
    load_str(&source, path, display)
}

/// The text of a description file, refused without reading when it is larger than
/// [`limits::MAX_FILE_BYTES`].
pub fn read_description(path: &Path, display: &str) -> Result<String, Diagnostic> {
    use std::io::Read as _;
    let file = std::fs::File::open(path)
        .map_err(|e| Diagnostic::new(display, format!("cannot read the file: {e}")))?;
    // Read one byte past the limit, so that an oversized file is refused without being
    // read whole (its reported length may be wrong for special files).
    let mut bytes = Vec::new();
    file.take(limits::MAX_FILE_BYTES as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Diagnostic::new(display, format!("cannot read the file: {e}")))?;
    if bytes.len() > limits::MAX_FILE_BYTES {
        let len = std::fs::metadata(path).map_or(bytes.len(), |m| m.len() as usize);
        limits::check_file_size(display, len.max(bytes.len()))?;
    }
    String::from_utf8(bytes)
        .map_err(|e| Diagnostic::new(display, format!("the file is not UTF-8 text: {e}")))
}

/// Options of the generator call that override what a description says.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoadOptions {
    /// Gravity acceleration in base coordinates for URDF and DH trees (default: the DH
    /// table's `gravity`, else 9.81 m/s² along −z). Lagrangian models carry gravity in
    /// their potential and ignore this.
    pub gravity: Option<[f64; 3]>,
}

/// Like [`load`] with options.
pub fn load_with(path: &Path, display: &str, options: &LoadOptions) -> Result<Model, Diagnostic> {
    let source = read_description(path, display)?;
    load_str_with(&source, path, display, options)
}

/// Like [`load`] for a description already read into `source`.
pub fn load_str(source: &str, path: &Path, display: &str) -> Result<Model, Diagnostic> {
    load_str_with(source, path, display, &LoadOptions::default())
}

/// Like [`load_str`] with options.
pub fn load_str_with(
    source: &str,
    path: &Path,
    display: &str,
    options: &LoadOptions,
) -> Result<Model, Diagnostic> {
    limits::check_file_size(display, source.len())?;
    if matches!(
        DescriptionKind::of(path),
        Some(DescriptionKind::Lagrangian | DescriptionKind::Dh)
    ) {
        limits::check_toml_depth(display, source)?;
    }
    let tree =
        match DescriptionKind::of(path) {
            Some(DescriptionKind::Lagrangian) => {
                let model = lagrangian::load(display, source)?;
                limits::check_terms(&model)?;
                return Ok(model);
            }
            Some(DescriptionKind::Urdf) => urdf::parse_urdf(source, display),
            Some(DescriptionKind::Dh) => dh::parse_dh(source, display),
            None if bounds_file::is_bounds_file(path) => return Err(Diagnostic::new(
                display,
                "this is a bounds file (stored bound constants), not a description: give the description it belongs to",
            )),
            None => return Err(Diagnostic::new(
                display,
                "unknown description type: expected `.toml` (Lagrangian), `.urdf` or `.dh.toml`",
            )),
        };
    let mut tree = tree.map_err(|e| frontend_diagnostic(&e, source))?;
    if let Some(g) = options.gravity {
        if !g.iter().all(|x| x.is_finite()) {
            return Err(Diagnostic::new(
                display,
                format!("gravity must be finite, got {g:?}"),
            ));
        }
        tree.gravity = g;
    }
    limits::check_tree(display, &tree)?;
    Ok(multibody::tree_model(&tree, display))
}

/// A tree frontend's error as a [`Diagnostic`] with a snippet of the offending line.
fn frontend_diagnostic(e: &frontend_error::FrontendError, source: &str) -> Diagnostic {
    let key = [e.element.as_str(), e.context.as_str()]
        .iter()
        .filter(|s| !s.is_empty())
        .copied()
        .collect::<Vec<_>>()
        .join(": ");
    let mut d = Diagnostic::new(&e.file, e.message.clone());
    if !key.is_empty() {
        d = d.with_key(key);
    }
    // Byte offset of (line, column); columns count characters.
    let offset = source
        .split_inclusive('\n')
        .take(e.line.saturating_sub(1) as usize)
        .map(str::len)
        .sum::<usize>();
    let line_text = &source[offset.min(source.len())..];
    let col = line_text
        .char_indices()
        .nth(e.column.saturating_sub(1) as usize)
        .map_or(
            line_text
                .len()
                .min(line_text.find('\n').unwrap_or(line_text.len())),
            |(i, _)| i,
        );
    if e.line >= 1 && offset <= source.len() {
        d = d.at(source, offset + col..offset + col + 1);
    }
    d
}

/// Reads a description and returns the text of its generated module.
pub fn generate(path: &Path, display: &str) -> Result<String, Diagnostic> {
    let mut model = load(path, display)?;
    emit_module(&mut model)
}
pub mod bounds;
pub mod bounds_file;
