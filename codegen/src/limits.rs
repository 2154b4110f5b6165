//! Input limits: how large and how deeply nested a description may be.
//!
//! Every reader of the generator works within these limits, so that any input — however
//! large, deep or hostile — is either generated in bounded time and memory or refused with
//! a diagnostic naming the file (and the line and column where the limit was crossed). All
//! limits are counts (bytes, levels, coordinates, bodies, tokens, graph nodes), never
//! times, so whether a description is accepted does not depend on the machine.
//!
//! | limit | value | applies to |
//! |---|---|---|
//! | [`MAX_FILE_BYTES`] | 1 MiB | every description file |
//! | [`MAX_XML_DEPTH`] | 64 | element nesting in URDF files |
//! | [`MAX_TOML_DEPTH`] | 32 | nesting of arrays and tables in TOML files |
//! | [`MAX_DOF`] | 24 | generalized coordinates of a Lagrangian model (`[[coordinates]]`) |
//! | [`MAX_TREE_COORDINATES`] | 40 | coordinates of a URDF or DH tree (its free movable joints) |
//! | [`MAX_TREE_JOINTS`] | 64 | movable joints of a URDF or DH tree, mimic joints included |
//! | [`MAX_ANCESTOR_PAIRS`] | 300 | pairs of movable joints of a tree on one path from the base (a chain of 24) |
//! | [`MAX_BODIES`] | 512 | links of a URDF file, rows of a DH table |
//! | [`MAX_NESTING`] | 256 | parentheses, calls and unary signs in one expression |
//! | [`MAX_TOKENS`] | 100 000 | tokens of one expression |
//! | [`MAX_EXPONENT`] | 256 | exponent of a factor of a product, after simplification |
//! | [`MAX_TERMS`] | 20 000 | operands of all expressions of a Lagrangian model |
//! | [`crate::expr::Limits::max_nodes`] | 2 000 000 | nodes of the expression graph |
//!
//! Recursion is bounded by these counts: the expression parser by [`MAX_NESTING`]; urdf-rs
//! (which recurses per XML level) and the TOML parser by the depth scans run before them;
//! the bounds' nested Fourier sums by the number of coordinates, their derivative cache by
//! the derivative order (at most 2). Graph traversal, differentiation, evaluation,
//! scheduling and infix printing use explicit stacks or id order, and the emitter splits
//! long sums and products (see [`crate::emit::MAX_CHAIN`]).

use crate::diag::Diagnostic;

pub use crate::lagrangian::{MAX_EXPONENT, MAX_NESTING, MAX_TOKENS};

/// The largest description file read, in bytes (the bundled ones are below 10 KB).
pub const MAX_FILE_BYTES: usize = 1 << 20;

/// How deep XML elements may nest in a URDF file (URDF itself needs 4 levels; the rest is
/// room for vendor extensions such as `<gazebo>` blocks).
pub const MAX_XML_DEPTH: usize = 64;

/// How deep arrays and tables may nest in a TOML description (the formats need 3 levels).
pub const MAX_TOML_DEPTH: usize = 32;

/// The most generalized coordinates a Lagrangian model may have. Its derived dynamics grow
/// as a high power of n, so the limit keeps every accepted model's generation bounded.
pub const MAX_DOF: usize = 24;

/// The most coordinates (free movable joints) a URDF or DH tree may have. A humanoid has
/// about 30 (Talos and iCub 32, the full PR2 39). N² and N³ arrays of the runtime (the
/// Christoffel matrices, 512 KB at 40) stay within a thread's stack.
pub const MAX_TREE_COORDINATES: usize = 40;

/// The most movable joints, mimic joints included, a URDF or DH tree may have. A mimic
/// joint is a body of the passes though not a coordinate, so it costs code in proportion
/// (what the code grows with beyond that is bounded by [`MAX_ANCESTOR_PAIRS`]); Talos with
/// its grippers has 44 (32 coordinates), the full PR2 45 (39).
pub const MAX_TREE_JOINTS: usize = 64;

/// The most pairs (i, j) of movable joints of a tree with j on the path from the base to i,
/// i itself included: what the composite passes of M and C and the regressor grow with
/// (M carries one force, C three, over each pair). 300 is a chain of 24 joints, which
/// generates in seconds into a module of a few MB (README, "Input limits"); a humanoid of 32
/// coordinates (Talos) has 156 and generates in about 2 s into 3 MB.
pub const MAX_ANCESTOR_PAIRS: usize = 300;

/// The most operands (terms of sums, factors of products, arguments of functions) that the
/// expressions of a Lagrangian model may have together, after like terms are collected.
/// The derived Christoffel symbols and their generated code grow with it; at the limit a
/// model still generates in seconds.
pub const MAX_TERMS: usize = 20_000;

/// The most bodies (URDF links, DH rows) a tree description may have, fixed ones included.
pub const MAX_BODIES: usize = 512;

/// Refuses a file larger than [`MAX_FILE_BYTES`].
pub fn check_file_size(display: &str, bytes: usize) -> Result<(), Diagnostic> {
    if bytes > MAX_FILE_BYTES {
        return Err(Diagnostic::new(
            display,
            format!(
                "the file has {bytes} bytes, more than the limit of {MAX_FILE_BYTES} bytes for a description"
            ),
        ));
    }
    Ok(())
}

/// Refuses a tree with more than [`MAX_TREE_COORDINATES`] coordinates, more than
/// [`MAX_TREE_JOINTS`] movable joints, mimic joints included (each is a body of the passes,
/// though not a coordinate), or more than [`MAX_ANCESTOR_PAIRS`] pairs of them on one path
/// from the base.
pub fn check_tree(display: &str, tree: &crate::tree::RigidBodyTree) -> Result<(), Diagnostic> {
    let (joints, dof) = (tree.bodies.len(), tree.dof());
    if dof > MAX_TREE_COORDINATES {
        return Err(Diagnostic::new(
            display,
            format!(
                "the model has {dof} coordinates, more than the limit of {MAX_TREE_COORDINATES}"
            ),
        ));
    }
    if joints > MAX_TREE_JOINTS {
        return Err(Diagnostic::new(
            display,
            format!(
                "the tree has {joints} movable joints ({dof} coordinates and {} mimic joints), more than the limit of {MAX_TREE_JOINTS}",
                joints - dof
            ),
        ));
    }
    // Parents come before their children: each body's path length from its parent's.
    let mut depth = vec![0usize; joints];
    for (i, b) in tree.bodies.iter().enumerate() {
        depth[i] = 1 + b.parent.map_or(0, |p| depth[p]);
    }
    let pairs: usize = depth.iter().sum();
    if pairs > MAX_ANCESTOR_PAIRS {
        let deepest = depth.iter().max().copied().unwrap_or(0);
        return Err(Diagnostic::new(
            display,
            format!(
                "the tree's {joints} movable joints make {pairs} pairs of a joint and a joint on its path from the base (itself included; the deepest path has {deepest} joints), more than the limit of {MAX_ANCESTOR_PAIRS}, that of a chain of 24"
            ),
        ));
    }
    Ok(())
}

/// Refuses a model with more than [`MAX_DOF`] coordinates.
pub fn check_dof(display: &str, dof: usize) -> Result<(), Diagnostic> {
    if dof > MAX_DOF {
        return Err(Diagnostic::new(
            display,
            format!("the model has {dof} coordinates, more than the limit of {MAX_DOF}"),
        ));
    }
    Ok(())
}

/// Refuses a Lagrangian model whose expressions have more than [`MAX_TERMS`] operands.
pub fn check_terms(model: &crate::Model) -> Result<(), Diagnostic> {
    let g = &model.graph;
    let mut terms = 0usize;
    for i in 0..g.len() {
        g.for_each_operand(crate::expr::NodeId(i as u32), |_| terms += 1);
    }
    if terms > MAX_TERMS {
        return Err(Diagnostic::new(
            &model.source,
            format!(
                "the expressions have {terms} terms and factors after collecting like terms, more than the limit of {MAX_TERMS}"
            ),
        ));
    }
    Ok(())
}

/// One past the first occurrence of `pat` in `b` at or after `from`, or the end of `b`.
fn after(b: &[u8], from: usize, pat: &[u8]) -> usize {
    b.get(from..)
        .and_then(|rest| rest.windows(pat.len()).position(|w| w == pat))
        .map_or(b.len(), |p| from + p + pat.len())
}

/// Where the comment, CDATA section, processing instruction or declaration (`<!…>`) that
/// starts at `b[i]` ends: one past its closing `>`, or the end of the text. `None` when
/// none starts there. A declaration's internal subset in brackets may hold `>`, its quoted
/// literals `[`, `]` and `>`, and its comments and processing instructions any of these
/// and quotes too (`<!-- don't -->`), so those are skipped whole.
pub(crate) fn xml_skip_markup(b: &[u8], i: usize) -> Option<usize> {
    let rest = b.get(i..)?;
    if rest.starts_with(b"<!--") {
        Some(after(b, i + 4, b"-->"))
    } else if rest.starts_with(b"<![CDATA[") {
        Some(after(b, i + 9, b"]]>"))
    } else if rest.starts_with(b"<?") {
        Some(after(b, i + 2, b"?>"))
    } else if rest.starts_with(b"<!") {
        let mut j = i + 2;
        let (mut bracket, mut quote) = (0usize, None);
        while j < b.len() {
            let inner = bracket > 0 && quote.is_none() && b[j] == b'<';
            if inner && (b[j..].starts_with(b"<!--") || b[j..].starts_with(b"<?")) {
                j = xml_skip_markup(b, j).unwrap_or(b.len());
                continue;
            }
            match (quote, b[j]) {
                (Some(q), c) if c == q => quote = None,
                (Some(_), _) => {}
                (None, b'"' | b'\'') => quote = Some(b[j]),
                (None, b'[') => bracket += 1,
                (None, b']') => bracket = bracket.saturating_sub(1),
                (None, b'>') if bracket == 0 => break,
                _ => {}
            }
            j += 1;
        }
        Some((j + 1).min(b.len()))
    } else {
        None
    }
}

/// Byte offset of the first place where XML elements in `text` nest deeper than `max`, in
/// one linear pass without recursion.
///
/// The scan knows comments, CDATA sections, processing instructions, declarations and
/// quoted attribute values, so markup-like text inside them is not counted. It only needs
/// to be conservative for well-formed documents; malformed ones are rejected by the XML
/// parser that runs first.
pub fn xml_too_deep(text: &str, max: usize) -> Option<usize> {
    let b = text.as_bytes();
    let mut depth = 0usize;
    let mut i = 0;
    while i < b.len() {
        if b[i] != b'<' {
            i += 1;
            continue;
        }
        let start = i;
        if let Some(end) = xml_skip_markup(b, i) {
            i = end;
        } else if b[i..].starts_with(b"</") {
            depth = depth.saturating_sub(1);
            i = after(b, i + 2, b">");
        } else {
            // A start tag: skip to its end, across quoted attribute values.
            let mut j = i + 1;
            let mut quote = None;
            while j < b.len() {
                match (quote, b[j]) {
                    (None, b'"' | b'\'') => quote = Some(b[j]),
                    (Some(q), c) if c == q => quote = None,
                    (None, b'>') => break,
                    _ => {}
                }
                j += 1;
            }
            let self_closing = j > i + 1 && b[j - 1] == b'/';
            if !self_closing {
                depth += 1;
                if depth > max {
                    return Some(start);
                }
            }
            i = j + 1;
        }
    }
    None
}

/// Byte offset of the first place where arrays and inline tables in TOML `text` nest deeper
/// than `max` levels (`[[[…` or `{a = {b = …`), in one linear pass without recursion.
///
/// Brackets inside strings and comments are skipped. Table headers (`[a.b]`, `[[a]]`) are
/// not nesting: a line starting with `[` outside any value is a header.
pub fn toml_too_deep(text: &str, max: usize) -> Option<usize> {
    let b = text.as_bytes();
    let mut depth = 0usize;
    let mut i = 0;
    let mut line_start = true;
    while i < b.len() {
        let c = b[i];
        match c {
            b'\n' => {
                line_start = true;
                i += 1;
                continue;
            }
            b' ' | b'\t' | b'\r' => {
                i += 1;
                continue;
            }
            b'#' => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'"' | b'\'' => {
                let triple = b[i..].starts_with(if c == b'"' { b"\"\"\"" } else { b"'''" });
                if triple {
                    let pat: &[u8] = if c == b'"' { b"\"\"\"" } else { b"'''" };
                    let mut j = i + 3;
                    while j < b.len() && !b[j..].starts_with(pat) {
                        j += if c == b'"' && b[j] == b'\\' { 2 } else { 1 };
                    }
                    i = j + 3;
                } else {
                    let mut j = i + 1;
                    while j < b.len() && b[j] != c && b[j] != b'\n' {
                        j += if c == b'"' && b[j] == b'\\' { 2 } else { 1 };
                    }
                    i = j + 1;
                }
                line_start = false;
                continue;
            }
            b'[' if line_start && depth == 0 => {
                // A table header: skip to the end of the line.
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'[' | b'{' => {
                depth += 1;
                if depth > max {
                    return Some(i);
                }
            }
            b']' | b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
        line_start = false;
        i += 1;
    }
    None
}

/// Refuses TOML text nested deeper than [`MAX_TOML_DEPTH`], located at the offending
/// bracket.
pub fn check_toml_depth(display: &str, text: &str) -> Result<(), Diagnostic> {
    match toml_too_deep(text, MAX_TOML_DEPTH) {
        Some(at) => Err(Diagnostic::new(
            display,
            format!("arrays or tables nested deeper than {MAX_TOML_DEPTH} levels"),
        )
        .at(text, at..at + 1)),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xml_depth_counts_open_elements_only() {
        let doc = "<?xml version=\"1.0\"?><!-- <a><b><c> --><r a=\"<x>\"><l/><l><i><![CDATA[<z><z>]]></i></l></r>";
        assert_eq!(xml_too_deep(doc, 3), None);
        assert_eq!(xml_too_deep(doc, 2), Some(doc.find("<i>").unwrap()));
        let deep = format!("<r>{}{}</r>", "<a>".repeat(70), "</a>".repeat(70));
        assert_eq!(xml_too_deep(&deep, MAX_XML_DEPTH), Some(3 + 3 * 63));
        let flat = format!("<r>{}</r>", "<a></a>".repeat(1000));
        assert_eq!(xml_too_deep(&flat, 2), None);
    }

    #[test]
    fn toml_depth_ignores_headers_strings_and_comments() {
        let ok = "[mass]\nq.q = \"[[[[\"  # [[[[[\n[[coordinates]]\nlimits = [[1, 2], [3]]\nx = '''\n[[[[\n'''\n";
        assert_eq!(toml_too_deep(ok, 2), None);
        assert_eq!(toml_too_deep(ok, 1), Some(ok.find("[[1").unwrap() + 1));
        let deep = format!("a = {}1{}", "[".repeat(40), "]".repeat(40));
        assert_eq!(
            toml_too_deep(&deep, MAX_TOML_DEPTH),
            Some(4 + MAX_TOML_DEPTH)
        );
        let tables = format!("a = {}1{}", "{b = ".repeat(40), "}".repeat(40));
        assert!(toml_too_deep(&tables, MAX_TOML_DEPTH).is_some());
    }
}
