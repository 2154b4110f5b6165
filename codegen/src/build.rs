//! Build-script API: generate the dynamics of robot descriptions into `OUT_DIR`.
//!
//! In the style of `prost-build` and `bindgen`, a [`Builder`] collects descriptions and
//! folders of descriptions, and [`Builder::compile`] generates one module per description,
//! prints the `cargo:rerun-if-changed` lines and turns stale bound constants into
//! `cargo:warning=` lines:
//!
//! ```no_run
//! // build.rs
//! fn main() -> Result<(), eldyn_codegen::build::Error> {
//!     eldyn_codegen::Builder::new()
//!         .description("robots/arm.urdf")
//!         .compile()?;
//!     Ok(())
//! }
//! ```
//!
//! and the crate includes the module (the file stem made into an identifier):
//!
//! ```ignore
//! pub mod arm {
//!     include!(concat!(env!("OUT_DIR"), "/arm.rs"));
//! }
//! ```
//!
//! The generated code refers to `::eldyn_runtime`, so the crate depends on `eldyn-runtime`.
//! Outputs are rewritten only when their text changes, and a description whose bytes, bound
//! constants and generator are unchanged is not regenerated, so an unchanged build costs a
//! hash per file.
//!
//! **Bound constants** (`Model::BOUNDS`, see [`BoundsMode`]) come from the description's
//! `<stem>.bounds.toml` (written by `eldyn bounds <file> --write`, see
//! [`bounds_file`]) while its hash matches the description's bytes;
//! when it does not, the build warns and the model has no constants. Without a file, models
//! of at most [`BUILD_TIME_BOUNDS_MAX_DOF`] coordinates are bounded at build time (cached
//! with the output).

use crate::bounds_file::{self, Lookup};
use crate::diag::Diagnostic;
use crate::emit::names::{snake, Namer};
use crate::emit::WARNING_PREFIX;
use crate::DescriptionKind;
use std::fmt::{self, Write as _};
use std::path::{Path, PathBuf};

/// Models with at most this many coordinates and no bounds file get certified bound
/// constants computed at build time; larger ones take tens of seconds of branch-and-bound
/// and read theirs from a bounds file written once by `eldyn bounds --write`.
pub const BUILD_TIME_BOUNDS_MAX_DOF: usize = 3;

/// Where `Model::BOUNDS` of the generated models comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum BoundsMode {
    /// No constants: `BOUNDS` is `None` and no bounds file is read.
    Off,
    /// Only from a current bounds file beside the description.
    Stored,
    /// From a current bounds file; without one, computed at build time for models of at
    /// most [`BUILD_TIME_BOUNDS_MAX_DOF`] coordinates (a stale file is never replaced by a
    /// computation: it is reported, and the model has no constants).
    #[default]
    StoredOrComputed,
}

/// One generated module.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GeneratedModule {
    /// The module's identifier (from the file stem, made unique, or as given to
    /// [`Builder::module_name`]); the file is `<out dir>/<module>.rs`.
    pub module: String,
    /// The description as named in headers and diagnostics (see
    /// [`Builder::display_prefix`]).
    pub source: String,
    /// The description file on disk.
    pub path: PathBuf,
    /// The model type inside the module.
    pub type_name: String,
    /// Whether the module carries `BOUNDS`.
    pub has_bounds: bool,
    /// Whether the module implements `LinearModel` (some parameter is unknown).
    pub has_linear: bool,
}

/// What [`Builder::generate`] did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Generated {
    /// The modules generated, in input order (a folder's files sorted by name).
    pub modules: Vec<GeneratedModule>,
    /// The files whose change must rerun the build script: each folder and description as
    /// given, then the bounds files that exist.
    pub rerun_if_changed: Vec<PathBuf>,
    /// Files rewritten because their text changed (unchanged files are left alone).
    pub written: Vec<PathBuf>,
    /// Things the build should report without failing (a stale bounds file, coordinates
    /// that move no mass), one line each.
    pub warnings: Vec<String>,
}

impl Generated {
    /// Prints `cargo:rerun-if-changed=` for every input and `cargo:warning=` for every
    /// warning, as a build script must.
    pub fn emit_cargo_directives(&self) {
        for p in &self.rerun_if_changed {
            println!("cargo:rerun-if-changed={}", p.display());
        }
        for w in &self.warnings {
            println!("cargo:warning={w}");
        }
    }
}

/// The failure of [`Builder::compile`]: every diagnostic, rendered by `Display` (and by
/// `Debug`, so that `fn main() -> Result<(), Error>` prints them readably).
#[derive(Clone, PartialEq, Eq)]
pub struct Error {
    /// Every description that failed, with its file, key, line and column where known.
    pub diagnostics: Vec<Diagnostic>,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for d in &self.diagnostics {
            writeln!(f, "error: {d}\n")?;
        }
        write!(
            f,
            "error: {} robot description(s) could not be generated",
            self.diagnostics.len()
        )
    }
}

impl fmt::Debug for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

impl std::error::Error for Error {}

#[derive(Clone, Debug, PartialEq)]
enum Input {
    File(PathBuf),
    Folder(PathBuf),
}

/// Generates Rust modules for robot descriptions from a build script; see the
/// [module documentation](self).
///
/// ```
/// # let dir = std::env::temp_dir().join(format!("eldyn-builder-doc-{}", std::process::id()));
/// # std::fs::create_dir_all(&dir).unwrap();
/// # std::fs::write(dir.join("pendulum.toml"), "potential = \"mgl*(1 - cos(q))\"\n[parameters]\nmgl = 1.0\n[[coordinates]]\nname = \"q\"\n[mass]\nq.q = \"1\"\n").unwrap();
/// # let out = dir.join("out");
/// # std::fs::create_dir_all(&out).unwrap();
/// use eldyn_codegen::{BoundsMode, Builder};
///
/// let generated = Builder::new()
///     .description(dir.join("pendulum.toml"))
///     .out_dir(&out)
///     .bounds(BoundsMode::Off)
///     .module_name(dir.join("pendulum.toml"), "pend")
///     .generate()
///     .expect("a valid description");
/// assert_eq!(generated.modules[0].module, "pend");
/// assert_eq!(generated.modules[0].type_name, "Pendulum");
/// let text = std::fs::read_to_string(out.join("pend.rs")).unwrap();
/// assert!(text.contains("impl Model<N> for Pendulum"));
/// assert!(!text.contains("const BOUNDS"));
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
#[derive(Clone, Debug, Default)]
pub struct Builder {
    inputs: Vec<Input>,
    out_dir: Option<PathBuf>,
    gravity: Option<[f64; 3]>,
    bounds: BoundsMode,
    module_names: Vec<(PathBuf, String)>,
    display_prefix: Option<String>,
    index: Option<String>,
    articulated: bool,
    // Room for options that change how descriptions are read (say, parameters left
    // symbolic): they belong here, and into the cache key of `generate_one`.
}

impl Builder {
    /// A builder with no inputs; the output goes to `OUT_DIR`, bounds as
    /// [`BoundsMode::StoredOrComputed`], no registry file.
    pub fn new() -> Builder {
        Builder::default()
    }

    /// Adds one description file (`.toml`, `.urdf` or `.dh.toml`; relative paths are
    /// relative to the working directory, the package root in a build script).
    pub fn description(mut self, path: impl AsRef<Path>) -> Builder {
        self.inputs.push(Input::File(path.as_ref().to_path_buf()));
        self
    }

    /// Adds every description of a folder (not recursive), in sorted file-name order;
    /// other files (and `*.bounds.toml`) are skipped.
    pub fn folder(mut self, path: impl AsRef<Path>) -> Builder {
        self.inputs.push(Input::Folder(path.as_ref().to_path_buf()));
        self
    }

    /// The output folder (default: the `OUT_DIR` of the build script).
    pub fn out_dir(mut self, path: impl AsRef<Path>) -> Builder {
        self.out_dir = Some(path.as_ref().to_path_buf());
        self
    }

    /// Gravity acceleration in base coordinates for URDF and DH trees (default: the DH
    /// table's `gravity`, else 9.81 m/s² along −z). Lagrangian models ignore it. A bounds
    /// file is used only when it was computed with the same gravity.
    pub fn gravity(mut self, g: [f64; 3]) -> Builder {
        self.gravity = Some(g);
        self
    }

    /// Where the models' `BOUNDS` come from.
    pub fn bounds(mut self, mode: BoundsMode) -> Builder {
        self.bounds = mode;
        self
    }

    /// Names the module of the description at `path` (the same path as given to
    /// [`description`](Self::description), or a folder joined with the file name). It must
    /// be a snake-case Rust identifier, distinct from the other modules. Other modules are
    /// named after their file stem; a second file with the same stem after its whole file
    /// name (`pelican.urdf` beside `pelican.toml` → `pelican_urdf`).
    pub fn module_name(mut self, path: impl AsRef<Path>, name: impl Into<String>) -> Builder {
        self.module_names
            .push((path.as_ref().to_path_buf(), name.into()));
        self
    }

    /// The prefix of file names in generated headers, documentation and diagnostics, e.g.
    /// `robots/descriptions`: a description is then shown as `<prefix>/<file name>`.
    /// Without it, descriptions are shown by the path given (or folder/file name).
    pub fn display_prefix(mut self, prefix: impl Into<String>) -> Builder {
        self.display_prefix = Some(prefix.into());
        self
    }

    /// Also emits, for every tree model (URDF, DH), the inherent method
    /// `forward_dynamics_articulated(q, qd, tau)`: forward dynamics by the articulated-body
    /// algorithm in straight-line code, beside the trait's `forward_dynamics` through M(q)
    /// and its LᵀDL solve. Off by default: on the bundled arms it is slower than the solve
    /// (see `benches/README.md`) and adds about 15 % to the module.
    pub fn articulated(mut self, on: bool) -> Builder {
        self.articulated = on;
        self
    }

    /// Also writes `<out dir>/<file_name>` declaring every module
    /// (`pub mod <module> { include!(…) }`), the registry `MODELS` of `DynModel` handles,
    /// `MODULE_NAMES`, `SOURCES`, `OPERATIONS`, `ARITHMETIC` and the macro `with_model!`, for a crate that includes
    /// it at its root.
    pub fn registry(mut self, file_name: impl Into<String>) -> Builder {
        self.index = Some(file_name.into());
        self
    }

    /// Generates every module; all descriptions are tried and every failure is returned.
    pub fn generate(&self) -> Result<Generated, Vec<Diagnostic>> {
        let out = match &self.out_dir {
            Some(o) => o.clone(),
            None => match std::env::var_os("OUT_DIR") {
                Some(o) => PathBuf::from(o),
                None => {
                    return Err(vec![Diagnostic::new(
                        "OUT_DIR",
                        "not set: run from a build script, or give Builder::out_dir",
                    )])
                }
            },
        };
        if let Some(g) = self.gravity {
            if !g.iter().all(|x| x.is_finite()) {
                return Err(vec![Diagnostic::new(
                    "Builder::gravity",
                    format!("gravity must be finite, got {g:?}"),
                )]);
            }
        }
        let mut result = Generated::default();
        let mut errors = Vec::new();
        // (path, display)
        let mut files: Vec<(PathBuf, String)> = Vec::new();
        for input in &self.inputs {
            match input {
                Input::Folder(dir) => {
                    result.rerun_if_changed.push(dir.clone());
                    let read = match std::fs::read_dir(dir) {
                        Ok(r) => r,
                        Err(e) => {
                            errors.push(Diagnostic::new(
                                &shown(dir),
                                format!("cannot read the folder: {e}"),
                            ));
                            continue;
                        }
                    };
                    let mut found: Vec<PathBuf> = read
                        .filter_map(|e| e.ok())
                        .map(|e| e.path())
                        .filter(|p| p.is_file() && DescriptionKind::of(p).is_some())
                        .collect();
                    found.sort();
                    let base = self.display_prefix.clone().unwrap_or_else(|| shown(dir));
                    for p in found {
                        let display = format!("{base}/{}", file_name(&p));
                        files.push((p, display));
                    }
                }
                Input::File(p) => {
                    result.rerun_if_changed.push(p.clone());
                    let display = match &self.display_prefix {
                        Some(prefix) => format!("{prefix}/{}", file_name(p)),
                        None => shown(p),
                    };
                    if DescriptionKind::of(p).is_none() {
                        errors.push(Diagnostic::new(
                            &display,
                            "unknown description type: expected `.toml` (Lagrangian), `.urdf` or `.dh.toml`",
                        ));
                        continue;
                    }
                    files.push((p.clone(), display));
                }
            }
        }
        // A file given twice (directly and through its folder) is generated once.
        let mut seen = std::collections::BTreeSet::new();
        files.retain(|(p, _)| seen.insert(p.clone()));

        let mut namer = Namer::new(&[
            "find",
            "MODELS",
            "LINEAR_MODELS",
            "MODULE_NAMES",
            "SOURCES",
            "OPERATIONS",
            "ARITHMETIC",
        ]);
        // The names given that are valid; a description whose name is rejected is still
        // generated (under its automatic name) so that its own errors are reported too.
        let mut named: Vec<(&Path, &str)> = Vec::new();
        for (path, name) in &self.module_names {
            let shown_path = shown(path);
            if !files.iter().any(|(p, _)| p == path) {
                errors.push(Diagnostic::new(
                    &shown_path,
                    format!("module_name `{name}` names a description that is not an input"),
                ));
            } else if snake(name) != *name || name.is_empty() {
                errors.push(Diagnostic::new(
                    &shown_path,
                    format!(
                        "module_name `{name}` is not a snake-case Rust identifier (try `{}`)",
                        snake(name)
                    ),
                ));
            } else if namer.is_taken(name) {
                errors.push(Diagnostic::new(
                    &shown_path,
                    format!("module_name `{name}` is reserved or given twice"),
                ));
            } else {
                namer.unique(name.clone());
                named.push((path, name));
            }
        }
        let io_error = |path: &Path, e: std::io::Error| {
            Diagnostic::new(&path.display().to_string(), format!("cannot write: {e}"))
        };
        for (path, display) in files {
            let module = match named.iter().find(|(p, _)| *p == path) {
                Some((_, name)) => name.to_string(),
                None => {
                    let file = file_name(&path);
                    // The stem names the module; a second file with the same stem (say
                    // `arm.toml` and `arm.urdf`) is named after its whole file name.
                    let stem = file.split('.').next().unwrap_or(&file);
                    if namer.is_taken(&snake(stem)) {
                        namer.unique(snake(&file))
                    } else {
                        namer.unique(snake(stem))
                    }
                }
            };
            match self.generate_one(&path, &display, &out, &module, &mut result) {
                Ok((text, type_name)) => {
                    let target = out.join(format!("{module}.rs"));
                    match crate::cargo::write_if_changed(&target, &text) {
                        Ok(true) => result.written.push(target),
                        Ok(false) => {}
                        Err(e) => errors.push(io_error(&target, e)),
                    }
                    result.modules.push(GeneratedModule {
                        module,
                        source: display,
                        path,
                        type_name,
                        has_bounds: text.contains("const BOUNDS: Option"),
                        has_linear: text.contains("impl ::eldyn_runtime::LinearModel<N, P>"),
                    });
                }
                Err(d) => errors.push(d),
            }
        }
        if !errors.is_empty() {
            return Err(errors);
        }
        if let Some(name) = &self.index {
            let index_path = out.join(name);
            match crate::cargo::write_if_changed(&index_path, &index(&result.modules)) {
                Ok(true) => result.written.push(index_path),
                Ok(false) => {}
                Err(e) => return Err(vec![io_error(&index_path, e)]),
            }
        }
        Ok(result)
    }

    /// [`generate`](Self::generate) for a build script: prints `cargo:rerun-if-changed`
    /// for every input (before generating, so that a failed build reruns when a
    /// description is fixed) and for the bounds files, `cargo:warning=` for every warning,
    /// and returns the failures as an [`Error`] that renders them.
    pub fn compile(&self) -> Result<Generated, Error> {
        for input in &self.inputs {
            let (Input::File(p) | Input::Folder(p)) = input;
            println!("cargo:rerun-if-changed={}", p.display());
        }
        match self.generate() {
            Ok(g) => {
                for p in g.rerun_if_changed.iter().skip(self.inputs.len()) {
                    println!("cargo:rerun-if-changed={}", p.display());
                }
                for w in &g.warnings {
                    println!("cargo:warning={w}");
                }
                Ok(g)
            }
            Err(diagnostics) => Err(Error { diagnostics }),
        }
    }

    /// The generated text of one description and its model type name. When
    /// `out/<module>.rs` already holds the output for the same inputs (same input hash), it
    /// is reused: unchanged descriptions never recompute their bounds.
    fn generate_one(
        &self,
        path: &Path,
        display: &str,
        out: &Path,
        module: &str,
        result: &mut Generated,
    ) -> Result<(String, String), Diagnostic> {
        let bytes = std::fs::read(path)
            .map_err(|e| Diagnostic::new(display, format!("cannot read the file: {e}")))?;
        let source = String::from_utf8(bytes)
            .map_err(|e| Diagnostic::new(display, format!("the file is not UTF-8 text: {e}")))?;
        let bounds_path = bounds_file::path_for(path);
        let bounds_display = match display.rsplit_once('/') {
            Some((dir, _)) => format!("{dir}/{}", file_name(&bounds_path)),
            None => file_name(&bounds_path),
        };
        let stored = match self.bounds {
            BoundsMode::Off => Lookup::Missing,
            _ => bounds_file::lookup(
                &bounds_path,
                &bounds_display,
                &file_name(path),
                source.as_bytes(),
                self.gravity,
            )?,
        };
        if bounds_path.is_file() && self.bounds != BoundsMode::Off {
            result.rerun_if_changed.push(bounds_path.clone());
        }
        // What the output depends on: the stored constants, or that there are none.
        let stored_text = match &stored {
            Lookup::Current(s) => {
                format!("current\0{}", bounds_file::render(&s.bounds, &s.provenance))
            }
            Lookup::Stale(w) => {
                result.warnings.push(w.clone());
                "stale".to_string()
            }
            Lookup::Missing => "missing".to_string(),
        };
        let mode = match self.bounds {
            BoundsMode::Off => "off",
            BoundsMode::Stored => "stored",
            BoundsMode::StoredOrComputed => "stored-or-computed",
        };
        let key = format!(
            "{mode}\0{:?}\0{}\0{stored_text}",
            self.gravity, self.articulated
        );
        let hash_line = format!("// input-hash: {:016x}", input_hash(display, &source, &key));
        if let Ok(previous) = std::fs::read_to_string(out.join(format!("{module}.rs"))) {
            if previous.lines().nth(1) == Some(hash_line.as_str()) {
                let type_name = previous
                    .lines()
                    .find_map(|l| {
                        l.strip_prefix("pub struct ")
                            .and_then(|r| r.strip_suffix(';'))
                    })
                    .map(str::to_string);
                if let Some(type_name) = type_name {
                    result.warnings.extend(header_warnings(&previous));
                    return Ok((previous, type_name));
                }
            }
        }
        let options = crate::LoadOptions {
            gravity: self.gravity,
        };
        let mut model = crate::load_str_with(&source, path, display, &options)?;
        let type_name = crate::emit::names::camel(&model.name);
        let mut dynamics = model.dynamics();
        if self.articulated {
            model.add_articulated(&mut dynamics);
        }
        let bounds = match stored {
            Lookup::Current(s) => {
                if s.bounds.domain.len() != model.dof() {
                    return Err(Diagnostic::new(
                        &bounds_display,
                        format!(
                            "the domain has {} coordinates but `{display}` has {}",
                            s.bounds.domain.len(),
                            model.dof()
                        ),
                    )
                    .with_key("domain"));
                }
                if let Some(l) = crate::bounds::indefinite_lambda_min(&model, &s.bounds) {
                    return Err(Diagnostic::new(
                        &bounds_display,
                        format!(
                            "λmin{{M}} is stored as {l:e}: M(q) is not positive definite over \
                             the domain (Property 4.1 fails); correct `{display}` and run \
                             `eldyn bounds --write` again"
                        ),
                    )
                    .with_key("tight.lambda_min"));
                }
                Some(s.bounds)
            }
            Lookup::Missing
                // The enclosures derive C from a symmetric M (the Christoffel form);
                // explicit-form models, which give C, get no build-time constants.
                if self.bounds == BoundsMode::StoredOrComputed
                    && model.dof() <= BUILD_TIME_BOUNDS_MAX_DOF
                    && model.explicit_coriolis.is_none() =>
            {
                let b = crate::bounds::compute_bounds(
                    &model,
                    &dynamics,
                    &crate::bounds::BoundsOptions::default(),
                );
                // The search sampled a configuration where M is not positive definite,
                // in a region the loader's samples missed.
                if let Some(l) = crate::bounds::indefinite_lambda_min(&model, &b) {
                    return Err(Diagnostic::new(
                        display,
                        format!(
                            "M(q) is not positive definite over the domain: its smallest \
                             eigenvalue is {l:e} at a configuration the bounds search \
                             sampled (Property 4.1 fails)"
                        ),
                    )
                    .with_key("mass"));
                }
                Some(b)
            }
            _ => None,
        };
        let text = crate::emit::emit_prepared(&model, &dynamics, bounds.as_ref())?;
        let text = match text.split_once('\n') {
            Some((first, rest)) => format!("{first}\n{hash_line}\n{rest}"),
            None => text,
        };
        result.warnings.extend(header_warnings(&text));
        Ok((text, type_name))
    }
}

/// The warnings a generated module carries in its header (lines before the first blank
/// one), the same whether the module was just generated or is reused.
fn header_warnings(text: &str) -> impl Iterator<Item = String> + '_ {
    text.lines()
        .take_while(|l| !l.is_empty())
        .filter_map(|l| l.strip_prefix(WARNING_PREFIX).map(str::to_string))
}

/// A path as shown to people: `/` separated.
fn shown(p: &Path) -> String {
    p.display().to_string().replace('\\', "/")
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .and_then(|f| f.to_str())
        .unwrap_or_default()
        .to_string()
}

/// FNV-1a hash of everything the generated text depends on: the generator's sources, the
/// display path, the description and the options (`key`).
fn input_hash(display: &str, source: &str, key: &str) -> u64 {
    // The generator's own sources, fingerprinted by its build script.
    let bytes: Vec<u8> = env!("ELDYN_CODEGEN_FINGERPRINT")
        .bytes()
        .chain([0])
        .chain(display.bytes())
        .chain([0])
        .chain(source.bytes())
        .chain([0])
        .chain(key.bytes())
        .collect();
    bounds_file::fnv1a64(&bytes)
}

/// The text of the registry file: one `pub mod` per generated module and the registry.
fn index(modules: &[GeneratedModule]) -> String {
    let mut s =
        String::from("// @generated by eldyn-codegen: one module per robot description.\n\n");
    for m in modules {
        let _ = writeln!(
            s,
            "#[doc = \"Generated from `{}`; see [`{}::DESCRIPTION`].\"]\n#[allow(clippy::all, unused_variables)]\npub mod {} {{\n    include!(concat!(env!(\"OUT_DIR\"), \"/{}.rs\"));\n}}\n",
            m.source, m.module, m.module, m.module
        );
    }
    let list = |f: &dyn Fn(&GeneratedModule) -> String| {
        modules.iter().map(f).collect::<Vec<_>>().join(", ")
    };
    let _ = writeln!(
        s,
        "/// Every bundled model, in file-name order.\npub static MODELS: &[&dyn ::eldyn_runtime::DynModel] = &[{}];",
        list(&|m| format!("&{}::HANDLE", m.module))
    );
    let _ = writeln!(
        s,
        "/// The linear parameterization of every bundled model (`None` without unknown parameters), in the order of [`MODELS`].\npub static LINEAR_MODELS: &[Option<&dyn ::eldyn_runtime::DynLinear>] = &[{}];",
        list(&|m| format!("{}::LINEAR", m.module))
    );
    let _ = writeln!(
        s,
        "/// Scheduled operations of each generated function of every bundled model, in the order of [`MODELS`].\npub static OPERATIONS: &[&[(&str, usize)]] = &[{}];",
        list(&|m| format!("{}::OPERATIONS", m.module))
    );
    let _ = writeln!(
        s,
        "/// Run-time arithmetic of each generated function of every bundled model, in the order of [`OPERATIONS`].\npub static ARITHMETIC: &[&[(&str, usize)]] = &[{}];",
        list(&|m| format!("{}::ARITHMETIC", m.module))
    );
    let _ = writeln!(s, "/// Module names of [`MODELS`], in the same order.\npub static MODULE_NAMES: &[&str] = &[{}];", list(&|m| format!("{:?}", m.module)));
    let _ = writeln!(
        s,
        "/// Description files of [`MODELS`], relative to the workspace, in the same order.\npub static SOURCES: &[&str] = &[{}];",
        list(&|m| format!("{:?}", m.source))
    );
    // A macro that calls a generic function with the typed model of a module name, for
    // tools that pick a robot at run time but need `Model<N>` with its constant N.
    let arms: String = modules
        .iter()
        .map(|m| format!("            {:?} => ::core::option::Option::Some($f($crate::{}::{} $(, $arg)*)),\n", m.module, m.module, m.type_name))
        .collect();
    let _ = writeln!(
        s,
        "/// `with_model!(name, f(args…))` calls `f(model, args…)` with the typed model of the\n\
         /// bundled module `name` and returns `Some(result)`, or `None` for an unknown name.\n\
         #[macro_export]\nmacro_rules! with_model {{\n    ($name:expr, $f:ident($($arg:expr),* $(,)?)) => {{\n        match $name {{\n{arms}            _ => ::core::option::Option::None,\n        }}\n    }};\n}}"
    );
    // The same for the modules with a linear parameterization, with N and P explicit.
    let linear_arms: String = modules
        .iter()
        .filter(|m| m.has_linear)
        .map(|m| format!("            {:?} => ::core::option::Option::Some($f::<$crate::{}::{}, {{ $crate::{}::N }}, {{ $crate::{}::P }}>($crate::{}::{} $(, $arg)*)),\n", m.module, m.module, m.type_name, m.module, m.module, m.module, m.type_name))
        .collect();
    let _ = writeln!(
        s,
        "/// `with_linear_model!(name, f(args…))` calls `f::<M, N, P>(model, args…)` with the\n\
         /// typed model of the bundled module `name` when it implements `LinearModel<N, P>`,\n\
         /// and returns `Some(result)`; `None` for an unknown name or a model without one.\n\
         #[macro_export]\nmacro_rules! with_linear_model {{\n    ($name:expr, $f:ident($($arg:expr),* $(,)?)) => {{\n        match $name {{\n{linear_arms}            _ => ::core::option::Option::None,\n        }}\n    }};\n}}"
    );
    s
}
