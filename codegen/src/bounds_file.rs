//! Stored bound constants: `<stem>.bounds.toml` beside a description.
//!
//! Certifying the constants of a 6- or 7-joint arm takes tens of seconds, too long for
//! every build. `eldyn bounds <file> --write` computes them once and stores them beside the
//! description as human-readable TOML, together with a hash of the description's bytes; the
//! build-script [`Builder`](crate::build::Builder) emits them as `Model::BOUNDS` while the
//! hash matches. When the description has changed since, the file is stale: the build warns
//! and emits no constants rather than constants of another model.
//!
//! ```toml
//! # Certified bound constants of `pelican.toml` (textbook Properties 4.1–4.3).
//! format = 1
//! description = "pelican.toml"
//! hash = "fnv1a64:2f5c…"
//! robot = "pelican"
//! domain_mode = "full"
//! method = "both"
//! max_boxes = 20000
//! domain = [[-3.141592653589793, 3.141592653589793], [-3.141592653589793, 3.141592653589793]]
//!
//! [textbook]
//! beta = { certified = 0.71930…, sampled = 0.71929… }
//! # …
//!
//! [tight]
//! lambda_min = { certified = 0.0108…, sampled = 0.0109… }
//! # …
//! ```
//!
//! A coordinate without limits has the domain `[-inf, inf]`; a constant that does not exist
//! is `{ unbounded = "reason" }`. Numbers are written in Rust's shortest round-trip form, so
//! reading the file gives back exactly the computed values.

use crate::bounds::{Bounds, Domain, Method, TextbookBounds, TightBounds, Value};
use crate::diag::Diagnostic;
use serde::Deserialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// The version of the file layout written by [`render`].
pub const FORMAT: i64 = 1;

/// The suffix that replaces a description's extension: `arm.urdf` → `arm.bounds.toml`.
pub const SUFFIX: &str = ".bounds.toml";

/// FNV-1a (64-bit) of `bytes`: a stable, dependency-free content hash. It detects that a
/// description changed; it is not meant to resist deliberate collisions.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// The hash of a description as stored in a bounds file: `fnv1a64:<16 hex digits>`.
pub fn description_hash(bytes: &[u8]) -> String {
    format!("fnv1a64:{:016x}", fnv1a64(bytes))
}

/// The bounds file of the description at `path`: in the same folder, the file name up to
/// its first `.` followed by [`SUFFIX`] (`puma560.dh.toml` → `puma560.bounds.toml`). When
/// other descriptions in the folder share that stem, the first in sorted order keeps this
/// name and the others use their whole file name (`pelican.urdf` beside `pelican.toml` →
/// `pelican.urdf.bounds.toml`), as the build names their modules.
pub fn path_for(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .and_then(|f| f.to_str())
        .unwrap_or_default()
        .to_string();
    let stem = name.split('.').next().unwrap_or(&name).to_string();
    let folder = path.parent().filter(|p| !p.as_os_str().is_empty());
    let siblings = std::fs::read_dir(folder.unwrap_or(Path::new(".")))
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok())
        .filter_map(|e| e.file_name().to_str().map(str::to_string))
        .filter(|f| {
            f.split('.').next() == Some(stem.as_str())
                && crate::DescriptionKind::of(Path::new(f)).is_some()
        });
    let first = siblings.min().unwrap_or_else(|| name.clone());
    if first >= name {
        path.with_file_name(format!("{stem}{SUFFIX}"))
    } else {
        path.with_file_name(format!("{name}{SUFFIX}"))
    }
}

/// Whether `path` names a bounds file (`*.bounds.toml`, any case).
pub fn is_bounds_file(path: &Path) -> bool {
    path.file_name()
        .and_then(|f| f.to_str())
        .is_some_and(|f| f.to_ascii_lowercase().ends_with(SUFFIX))
}

/// How the stored constants were computed, recorded in the file.
#[derive(Clone, Debug, PartialEq)]
pub struct Provenance {
    /// The description's file name.
    pub description: String,
    /// [`description_hash`] of the description's bytes.
    pub hash: String,
    /// The coordinate box the constants hold on.
    pub domain_mode: Domain,
    /// Which constants were computed.
    pub method: Method,
    /// The work limit: boxes per constant.
    pub max_boxes: usize,
    /// The gravity override the model was loaded with (`None`: the description's own).
    pub gravity: Option<[f64; 3]>,
}

/// A parsed bounds file.
#[derive(Clone, Debug, PartialEq)]
pub struct StoredBounds {
    /// How the constants were computed.
    pub provenance: Provenance,
    /// The constants (`residual` and `stats` are not stored).
    pub bounds: Bounds,
}

/// A number in TOML syntax that reads back to exactly `x`.
fn number(x: f64) -> String {
    if x.is_nan() {
        "nan".to_string()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.to_string()
    } else {
        // Rust's shortest round-trip form is valid TOML (`0.5`, `1e-5`, `1e21`).
        format!("{x:?}")
    }
}

/// A TOML basic string.
fn string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 || c == '\u{7f}' => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn value(v: &Value) -> String {
    match v {
        Value::Certified { certified, sampled } => format!(
            "{{ certified = {}, sampled = {} }}",
            number(*certified),
            number(*sampled)
        ),
        Value::Unbounded(reason) => format!("{{ unbounded = {} }}", string(reason)),
    }
}

/// The names of the textbook constants in the file (the same as `eldyn bounds --json`).
const TEXTBOOK_KEYS: [&str; 5] = ["beta", "kM", "kC1", "kC2", "kg"];
/// The names of the tight constants in the file.
const TIGHT_KEYS: [&str; 8] = [
    "lambda_min",
    "lambda_max",
    "kM",
    "kM_prime",
    "kC1",
    "kC2",
    "kg",
    "k_prime",
];

fn textbook_values(t: &TextbookBounds) -> [&Value; 5] {
    [&t.beta, &t.k_m, &t.k_c1, &t.k_c2, &t.k_g]
}

fn tight_values(t: &TightBounds) -> [&Value; 8] {
    [
        &t.lambda_min,
        &t.lambda_max,
        &t.k_m,
        &t.k_m_prime,
        &t.k_c1,
        &t.k_c2,
        &t.k_g,
        &t.k_prime,
    ]
}

fn domain_mode_name(d: Domain) -> &'static str {
    match d {
        Domain::Full => "full",
        Domain::Limits => "limits",
    }
}

fn method_name(m: Method) -> &'static str {
    match m {
        Method::Both => "both",
        Method::Textbook => "textbook",
        Method::Tight => "tight",
    }
}

/// The text of the bounds file for `bounds`, computed as `provenance` says. Deterministic:
/// the same constants give the same bytes.
pub fn render(bounds: &Bounds, provenance: &Provenance) -> String {
    let p = provenance;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Certified bound constants of the model in `{}` (textbook Properties 4.1–4.3),",
        p.description
    );
    s.push_str(
        "# each beside the best value sampled. Written by `eldyn bounds <file> --write`; the\n\
         # build emits them as `Model::BOUNDS` while `hash` matches the description's bytes.\n\
         # After changing the description, run that command again.\n",
    );
    let _ = writeln!(s, "format = {FORMAT}");
    let _ = writeln!(s, "description = {}", string(&p.description));
    let _ = writeln!(s, "hash = {}", string(&p.hash));
    let _ = writeln!(s, "robot = {}", string(&bounds.robot));
    let _ = writeln!(s, "domain_mode = \"{}\"", domain_mode_name(p.domain_mode));
    let _ = writeln!(s, "method = \"{}\"", method_name(p.method));
    let _ = writeln!(s, "max_boxes = {}", p.max_boxes);
    if let Some(g) = p.gravity {
        let _ = writeln!(
            s,
            "gravity = [{}, {}, {}]",
            number(g[0]),
            number(g[1]),
            number(g[2])
        );
    }
    let domain: Vec<String> = bounds
        .domain
        .iter()
        .map(|d| match d {
            Some((lo, hi)) => format!("[{}, {}]", number(*lo), number(*hi)),
            None => "[-inf, inf]".to_string(),
        })
        .collect();
    let _ = writeln!(s, "domain = [{}]", domain.join(", "));
    s.push_str("\n# Table 4.1 by the textbook's formulas.\n[textbook]\n");
    for (k, v) in TEXTBOOK_KEYS.iter().zip(textbook_values(&bounds.textbook)) {
        let _ = writeln!(s, "{k} = {}", value(v));
    }
    s.push_str(
        "\n# The smallest constants for which the inequalities hold (λmin from below).\n[tight]\n",
    );
    for (k, v) in TIGHT_KEYS.iter().zip(tight_values(&bounds.tight)) {
        let _ = writeln!(s, "{k} = {}", value(v));
    }
    s
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    format: Spanned<i64>,
    description: Spanned<String>,
    hash: Spanned<String>,
    robot: Spanned<String>,
    domain_mode: Spanned<String>,
    method: Spanned<String>,
    max_boxes: Spanned<i64>,
    gravity: Option<Spanned<[f64; 3]>>,
    domain: Spanned<Vec<Spanned<[f64; 2]>>>,
    textbook: Spanned<toml::Table>,
    tight: Spanned<toml::Table>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawValue {
    certified: Option<f64>,
    sampled: Option<f64>,
    unbounded: Option<String>,
}

/// Parses a bounds file; `display` names it in diagnostics, which carry the key, line and
/// column of what is wrong.
pub fn parse(source: &str, display: &str) -> Result<StoredBounds, Diagnostic> {
    let raw: RawFile = toml::from_str(source).map_err(|e| {
        let d = Diagnostic::new(display, e.message().to_string());
        match e.span() {
            Some(span) => d.at(source, span),
            None => d,
        }
    })?;
    let err = |span: std::ops::Range<usize>, key: &str, msg: String| {
        Diagnostic::new(display, msg).with_key(key).at(source, span)
    };
    if *raw.format.get_ref() != FORMAT {
        return Err(err(
            raw.format.span(),
            "format",
            format!(
                "unknown bounds file format {} (this generator reads format {FORMAT}); rewrite it with `eldyn bounds <file> --write`",
                raw.format.get_ref()
            ),
        ));
    }
    let domain_mode = match raw.domain_mode.get_ref().as_str() {
        "full" => Domain::Full,
        "limits" => Domain::Limits,
        other => {
            return Err(err(
                raw.domain_mode.span(),
                "domain_mode",
                format!("expected \"full\" or \"limits\", got \"{other}\""),
            ))
        }
    };
    let method = match raw.method.get_ref().as_str() {
        "both" => Method::Both,
        "textbook" => Method::Textbook,
        "tight" => Method::Tight,
        other => {
            return Err(err(
                raw.method.span(),
                "method",
                format!("expected \"both\", \"textbook\" or \"tight\", got \"{other}\""),
            ))
        }
    };
    let max_boxes = usize::try_from(*raw.max_boxes.get_ref())
        .ok()
        .filter(|n| *n > 0)
        .ok_or_else(|| {
            err(
                raw.max_boxes.span(),
                "max_boxes",
                "must be a positive whole number".into(),
            )
        })?;
    if let Some(g) = &raw.gravity {
        if !g.get_ref().iter().all(|x| x.is_finite()) {
            return Err(err(g.span(), "gravity", "gravity must be finite".into()));
        }
    }
    let mut domain = Vec::new();
    for (i, d) in raw.domain.get_ref().iter().enumerate() {
        let [lo, hi] = *d.get_ref();
        let key = format!("domain[{i}]");
        if lo == f64::NEG_INFINITY && hi == f64::INFINITY {
            domain.push(None);
        } else if lo.is_finite() && hi.is_finite() && lo <= hi {
            domain.push(Some((lo, hi)));
        } else {
            return Err(err(
                d.span(),
                &key,
                format!("expected [lo, hi] with finite lo ≤ hi, or [-inf, inf]; got [{lo}, {hi}]"),
            ));
        }
    }
    let read = |table: &Spanned<toml::Table>, section: &str, keys: &[&str]| {
        let mut out = Vec::new();
        for k in keys {
            let key = format!("{section}.{k}");
            let Some(v) = table.get_ref().get(*k) else {
                return Err(err(table.span(), &key, format!("missing constant `{k}`")));
            };
            // The table lost the spans of its values; locate the key's line instead.
            let at = key_span(source, section, k).unwrap_or(table.span());
            let raw: RawValue = v
                .clone()
                .try_into()
                .map_err(|e: toml::de::Error| err(at.clone(), &key, e.message().to_string()))?;
            out.push(match raw {
                RawValue {
                    certified: Some(c),
                    sampled: Some(s),
                    unbounded: None,
                } if c.is_finite() && s.is_finite() => Value::Certified {
                    certified: c,
                    sampled: s,
                },
                RawValue {
                    certified: None,
                    sampled: None,
                    unbounded: Some(r),
                } => Value::Unbounded(r),
                _ => {
                    return Err(err(
                        at,
                        &key,
                        "expected { certified = x, sampled = y } with finite numbers, or { unbounded = \"reason\" }".into(),
                    ))
                }
            });
        }
        for k in table.get_ref().keys() {
            if !keys.contains(&k.as_str()) {
                let at = key_span(source, section, k).unwrap_or(table.span());
                return Err(err(
                    at,
                    &format!("{section}.{k}"),
                    format!("unknown constant (known: {})", keys.join(", ")),
                ));
            }
        }
        Ok(out)
    };
    let t = read(&raw.textbook, "textbook", &TEXTBOOK_KEYS)?;
    let x = read(&raw.tight, "tight", &TIGHT_KEYS)?;
    let mut t = t.into_iter();
    let mut x = x.into_iter();
    let next =
        |it: &mut std::vec::IntoIter<Value>| it.next().unwrap_or(Value::Unbounded(String::new()));
    let textbook = TextbookBounds {
        beta: next(&mut t),
        k_m: next(&mut t),
        k_c1: next(&mut t),
        k_c2: next(&mut t),
        k_g: next(&mut t),
    };
    let tight = TightBounds {
        lambda_min: next(&mut x),
        lambda_max: next(&mut x),
        k_m: next(&mut x),
        k_m_prime: next(&mut x),
        k_c1: next(&mut x),
        k_c2: next(&mut x),
        k_g: next(&mut x),
        k_prime: next(&mut x),
    };
    Ok(StoredBounds {
        provenance: Provenance {
            description: raw.description.into_inner(),
            hash: raw.hash.into_inner(),
            domain_mode,
            method,
            max_boxes,
            gravity: raw.gravity.map(Spanned::into_inner),
        },
        bounds: Bounds {
            robot: raw.robot.into_inner(),
            domain,
            parameters: Vec::new(),
            textbook,
            tight,
            residual: None,
            stats: Vec::new(),
        },
    })
}

/// The byte range of the line `key = …` inside `[section]`, for diagnostics.
fn key_span(source: &str, section: &str, key: &str) -> Option<std::ops::Range<usize>> {
    let mut offset = 0;
    let mut inside = false;
    for line in source.split_inclusive('\n') {
        let t = line.trim();
        if t.starts_with('[') {
            inside = t.trim_start_matches('[').trim_end_matches(']').trim() == section;
        } else if inside {
            if let Some(rest) = t.strip_prefix(key) {
                if rest.trim_start().starts_with('=') {
                    let start = offset + (line.len() - line.trim_start().len());
                    return Some(start..start + key.len());
                }
            }
        }
        offset += line.len();
    }
    None
}

/// What the stored constants of one description are good for.
#[derive(Clone, Debug, PartialEq)]
pub enum Lookup {
    /// No bounds file beside the description.
    Missing,
    /// The file matches the description (and the gravity it was loaded with).
    Current(Box<StoredBounds>),
    /// The file was computed for other bytes or another gravity; the message says which
    /// file and what to run.
    Stale(String),
}

/// Reads the bounds file at `path` (see [`path_for`]) of the description named
/// `description_name` (its file name) whose bytes are `description`, and checks it against
/// them. `display` names the bounds file in messages; `gravity` is the override the model
/// is loaded with.
pub fn lookup(
    path: &Path,
    display: &str,
    description_name: &str,
    description: &[u8],
    gravity: Option<[f64; 3]>,
) -> Result<Lookup, Diagnostic> {
    let text = match std::fs::read(path) {
        Ok(bytes) => String::from_utf8(bytes)
            .map_err(|e| Diagnostic::new(display, format!("the file is not UTF-8 text: {e}")))?,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Lookup::Missing),
        Err(e) => {
            return Err(Diagnostic::new(
                display,
                format!("cannot read the file: {e}"),
            ))
        }
    };
    let stored = parse(&text, display)?;
    let hash = description_hash(description);
    let p = &stored.provenance;
    let own = description_name;
    if p.description != own {
        return Ok(Lookup::Stale(format!(
            "{display} holds the bound constants of `{}`, not of `{own}`; BOUNDS is None until `eldyn bounds {own} --write` is run",
            p.description
        )));
    }
    if p.hash != hash {
        return Ok(Lookup::Stale(format!(
            "{display} is stale: it holds the bound constants of `{}` with hash {}, but the description now hashes to {hash}; BOUNDS is None until `eldyn bounds {} --write` is run again",
            p.description, p.hash, p.description
        )));
    }
    if p.gravity != gravity {
        let show = |g: Option<[f64; 3]>| {
            g.map_or("the description's own".to_string(), |g| format!("{g:?}"))
        };
        return Ok(Lookup::Stale(format!(
            "{display} was computed with gravity {}, but the model is generated with gravity {}; BOUNDS is None",
            show(p.gravity),
            show(gravity)
        )));
    }
    Ok(Lookup::Current(Box::new(stored)))
}
