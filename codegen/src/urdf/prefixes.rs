//! Namespace prefixes that a file uses without declaring them.
//!
//! ROS tools read URDF with TinyXML, which does not resolve namespaces, and many published
//! files keep Gazebo extensions such as `<sensor:camera>` whose prefix is never declared.
//! Such a file is well-formed XML 1.0 but not namespace-well-formed, and `roxmltree`
//! refuses it. Each prefix it reports as unknown is declared on the root element (with a
//! placeholder namespace name) and the text is parsed again. The declarations go on the
//! root element's line without a newline, and [`Declared::pos`] maps positions back to the
//! file as written.

use std::borrow::Cow;

/// At most this many undeclared prefixes are declared; a file with more keeps its error.
const MAX_PREFIXES: usize = 32;

/// The text to parse and where declarations were inserted into it.
pub(crate) struct Declared<'t> {
    /// The file's text, with declarations inserted if any were needed.
    pub(crate) text: Cow<'t, str>,
    /// Where the declarations went.
    pub(crate) shift: Shift,
}

/// Row and column (1-based, in characters) of inserted declarations, and how many
/// characters were inserted; `None` when nothing was.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Shift(Option<(u32, u32, u32)>);

impl Shift {
    /// A (row, column) of the parsed text as the (row, column) of the file as written.
    pub(crate) fn pos(self, row: u32, col: u32) -> (u32, u32) {
        match self.0 {
            Some((r, c, n)) if row == r && col > c => (row, col - n),
            _ => (row, col),
        }
    }
}

impl<'t> Declared<'t> {
    /// The file's text as it is.
    pub(crate) fn unchanged(text: &'t str) -> Self {
        Declared {
            text: Cow::Borrowed(text),
            shift: Shift::default(),
        }
    }
}

/// The text with every undeclared prefix declared on the root element, for a text that
/// `roxmltree` refused over one. The text is returned unchanged when it needs no
/// declaration, or when declaring does not make it parse (its own error is then the one
/// to report).
pub(crate) fn declare_unbound(text: &str) -> Declared<'_> {
    let unchanged = Declared::unchanged(text);
    let mut declarations = String::new();
    let mut declared: Vec<String> = Vec::new();
    let mut at = None;
    loop {
        let candidate = match at {
            Some(at) => insert(text, at, &declarations),
            None => Cow::Borrowed(text),
        };
        match super::parse_xml(&candidate) {
            Ok(_) if at.is_none() => return unchanged,
            Ok(_) => break,
            Err(roxmltree::Error::UnknownNamespace(prefix, _))
                if declared.len() < MAX_PREFIXES && !declared.contains(&prefix) =>
            {
                if at.is_none() {
                    at = root_name_end(text);
                    if at.is_none() {
                        return unchanged;
                    }
                }
                declarations.push_str(&format!(
                    " xmlns:{prefix}=\"urn:eldyn:undeclared-prefix:{prefix}\""
                ));
                declared.push(prefix);
            }
            Err(_) => return unchanged,
        }
    }
    let at = at.unwrap_or(0);
    let before = &text[..at];
    let row = before.matches('\n').count() as u32 + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let col = text[line_start..at].chars().count() as u32 + 1;
    Declared {
        text: insert(text, at, &declarations),
        shift: Shift(Some((row, col, declarations.chars().count() as u32))),
    }
}

fn insert<'t>(text: &'t str, at: usize, what: &str) -> Cow<'t, str> {
    let mut out = String::with_capacity(text.len() + what.len());
    out.push_str(&text[..at]);
    out.push_str(what);
    out.push_str(&text[at..]);
    Cow::Owned(out)
}

/// The byte offset just after the root element's name: past the XML declaration,
/// processing instructions, comments and a document type declaration.
fn root_name_end(text: &str) -> Option<usize> {
    let mut i = 0;
    while let Some(lt) = text[i..].find('<') {
        i += lt;
        let rest = &text[i..];
        if rest.starts_with("<?") {
            i += rest.find("?>")? + 2;
        } else if rest.starts_with("<!--") {
            i += rest.find("-->")? + 3;
        } else if rest.starts_with("<!") {
            // A document type declaration, with an internal subset in brackets if any.
            let close = rest.find('>')?;
            i += match rest[..close].find('[') {
                Some(open) => {
                    let subset_end = open + rest[open..].find(']')?;
                    subset_end + rest[subset_end..].find('>')? + 1
                }
                None => close + 1,
            };
        } else {
            let name = rest[1..].find(|c: char| c.is_whitespace() || c == '/' || c == '>')?;
            return Some(i + 1 + name);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_with_every_prefix_declared_is_unchanged() {
        let text = "<robot name=\"r\" xmlns:x=\"u\"><x:a/></robot>";
        assert!(matches!(declare_unbound(text).text, Cow::Borrowed(_)));
    }

    #[test]
    fn undeclared_prefixes_are_declared_after_the_root_name() {
        let text = "<?xml version=\"1.0\"?>\n<!-- c <x> -->\n<robot name=\"r\"><g><s:cam/><t:x s:a=\"1\"/></g></robot>";
        let d = declare_unbound(text);
        let doc = roxmltree::Document::parse(&d.text).expect("declared text parses");
        assert_eq!(doc.root_element().attribute("name"), Some("r"));
        assert!(d
            .text
            .starts_with("<?xml version=\"1.0\"?>\n<!-- c <x> -->\n<robot xmlns:s="));
        // `name` is at column 8 of line 3 as written.
        let name = doc.root_element().attribute_node("name").unwrap();
        let p = doc.text_pos_at(name.range().start);
        assert_eq!(d.shift.pos(p.row, p.col), (3, 8));
        // The root's own `<` is before the insertion and keeps its column.
        let p = doc.text_pos_at(doc.root_element().range().start);
        assert_eq!(d.shift.pos(p.row, p.col), (3, 1));
    }

    #[test]
    fn a_file_broken_otherwise_keeps_its_own_error() {
        let text = "<robot name=\"r\"><s:cam></robot>";
        let d = declare_unbound(text);
        assert!(matches!(d.text, Cow::Borrowed(_)));
    }

    #[test]
    fn a_document_type_declaration_is_skipped() {
        for text in [
            "<!DOCTYPE r [ <!ENTITY a \"b>\"> ]>\n<robot/>",
            "<!DOCTYPE robot>\n<robot>",
        ] {
            assert_eq!(root_name_end(text), Some(text.find("<robot").unwrap() + 6));
        }
    }
}
