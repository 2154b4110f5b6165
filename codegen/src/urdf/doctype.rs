//! The document type declaration, and references to the entities it declares.
//!
//! A URDF file may carry a `<!DOCTYPE …>`: XML 1.0 allows it, and TinyXML, which ROS reads
//! URDF with, skips it. TinyXML does not expand the entities its internal subset declares,
//! though, so `&name;` reaches the URDF reader unexpanded; `urdf-rs` neither expands them
//! nor reads every internal subset. eldyn reads such a file as ROS does: the declaration
//! is blanked out of the text `urdf-rs` reads, and the first reference to a declared
//! entity is the error, where the reader behind it would only report a number it could
//! not read. The five predefined entities and character references are XML itself and
//! are read everywhere.

use std::ops::Range;

use crate::limits::xml_skip_markup;

/// What a scan of the text found first.
enum Found<'t> {
    /// The document type declaration (from `<!` to its closing `>`).
    Doctype(Range<usize>),
    /// A reference `&name;` to an entity other than the predefined ones, at this offset.
    Reference(usize, &'t str),
}

/// Scans `text` for declarations and entity references outside comments, CDATA sections
/// and processing instructions; `want` picks what to stop at. A reference inside a
/// declaration is part of an entity's value, not of the document.
fn scan<'t>(text: &'t str, want: impl Fn(&Found<'t>) -> bool) -> Option<Found<'t>> {
    const PREDEFINED: [&str; 5] = ["lt", "gt", "amp", "apos", "quot"];
    let b = text.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if let Some(end) = xml_skip_markup(b, i) {
            let found = Found::Doctype(i..end);
            if b[i..].starts_with(b"<!DOCTYPE") && want(&found) {
                return Some(found);
            }
            i = end;
        } else if b[i] == b'&' && b.get(i + 1) != Some(&b'#') {
            let end = b[i..]
                .iter()
                .position(|&c| c == b';')
                .map_or(b.len(), |p| i + p);
            let name = text.get(i + 1..end).unwrap_or("");
            let found = Found::Reference(i, name);
            if !PREDEFINED.contains(&name) && want(&found) {
                return Some(found);
            }
            i = end;
        } else {
            i += 1;
        }
    }
    None
}

/// The byte range of the document type declaration, from `<!DOCTYPE` to its `>`.
pub(super) fn declaration(text: &str) -> Option<Range<usize>> {
    match scan(text, |f| matches!(f, Found::Doctype(_))) {
        Some(Found::Doctype(r)) => Some(r),
        _ => None,
    }
}

/// Byte offset and name of the first reference `&name;` in `text` to an entity other than
/// the five predefined ones, outside comments, CDATA sections, processing instructions
/// and declarations. Character references `&#…;` are not entity references.
pub(super) fn first_declared_reference(text: &str) -> Option<(usize, &str)> {
    match scan(text, |f| matches!(f, Found::Reference(..))) {
        Some(Found::Reference(at, name)) => Some((at, name)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::{declaration, first_declared_reference};

    #[test]
    fn predefined_and_character_references_are_not_reported() {
        let text = "<robot name=\"a&amp;b &lt;&gt;&apos;&quot; &#38; &#x26;\"/>";
        assert_eq!(first_declared_reference(text), None);
        assert_eq!(declaration(text), None);
    }

    #[test]
    fn a_declared_entity_is_reported_where_it_is_used() {
        let dtd = "<!DOCTYPE robot [ <!ENTITY l \"&amp;0.4\"> <!ENTITY m '>]&l;'> ]>";
        let text = format!(
            "<?xml version=\"1.0\"?><!-- <!DOCTYPE x> -->{dtd}\n\
             <!-- &l; --><robot><![CDATA[&l;]]><?pi &l;?><link name=\"&l;\"/></robot>"
        );
        let at = text.rfind("&l;").unwrap();
        assert_eq!(first_declared_reference(&text), Some((at, "l")));
        let start = text.find("<!DOCTYPE robot").unwrap();
        assert_eq!(declaration(&text), Some(start..start + dtd.len()));
    }

    /// A comment or processing instruction inside the internal subset may hold a lone quote,
    /// `]` or `>`; the declaration still ends at its own `]>`.
    #[test]
    fn comments_inside_the_internal_subset_are_skipped_whole() {
        let dtd = "<!DOCTYPE robot [ <!-- don't ] > --> <?pi it's ]> ?> <!ENTITY l \"0.4\"> ]>";
        let text = format!("{dtd}\n<robot><link name=\"&l;\"/></robot>");
        assert_eq!(declaration(&text), Some(0..dtd.len()));
        let at = text.find("&l;").unwrap();
        assert_eq!(first_declared_reference(&text), Some((at, "l")));
        let deep = format!("{dtd}<a><b><c/></b></a>");
        assert_eq!(
            crate::limits::xml_too_deep(&deep, 1),
            Some(deep.find("<b>").unwrap())
        );
    }
}
