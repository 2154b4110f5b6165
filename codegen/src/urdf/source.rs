//! Locating elements of the raw XML for diagnostics.

use roxmltree::{Document, Node};

use super::prefixes::Shift;
use crate::frontend_error::FrontendError;

/// The parsed raw document plus the file name, for located errors.
pub(crate) struct Source<'a, 'input> {
    pub(crate) file: &'a str,
    pub(crate) doc: &'a Document<'input>,
    /// Declarations inserted into the text before parsing, to map positions back.
    shift: Shift,
}

impl<'a, 'input> Source<'a, 'input> {
    /// Wraps a document parsed from the file's text with `shift` inserted.
    pub(crate) fn new(file: &'a str, doc: &'a Document<'input>, shift: Shift) -> Self {
        Source { file, doc, shift }
    }

    /// Line and column, in the file as written, of byte `at` of the parsed text.
    pub(crate) fn pos_at(&self, at: usize) -> (u32, u32) {
        let p = self.doc.text_pos_at(at);
        self.shift.pos(p.row, p.col)
    }

    /// Line and column of the start of `node`.
    pub(crate) fn pos(&self, node: Node<'_, '_>) -> (u32, u32) {
        self.pos_at(node.range().start)
    }

    /// An error located at byte `at` of the parsed text, outside any one element.
    pub(crate) fn error_at(&self, at: usize, message: impl Into<String>) -> FrontendError {
        FrontendError::new(self.file, self.pos_at(at), "", "", message)
    }

    /// An error located at `node`.
    pub(crate) fn error(
        &self,
        node: Node<'_, '_>,
        element: &str,
        context: &str,
        message: impl Into<String>,
    ) -> FrontendError {
        FrontendError::new(self.file, self.pos(node), element, context, message)
    }
}

/// `<tag attr="value">` for an element's attribute, for error context.
pub(crate) fn tag_with_attr(node: Node<'_, '_>, attr: &str) -> String {
    match node.attribute(attr) {
        Some(v) => format!("<{} {}=\"{}\">", node.tag_name().name(), attr, v),
        None => format!("<{}>", node.tag_name().name()),
    }
}

/// `<tag>` for an element, for error context.
pub(crate) fn tag(node: Node<'_, '_>) -> String {
    format!("<{}>", node.tag_name().name())
}

/// Element children of `node` with the given tag name, in document order.
pub(crate) fn children_named<'a, 'i>(
    node: Node<'a, 'i>,
    name: &'static str,
) -> impl Iterator<Item = Node<'a, 'i>> {
    node.children()
        .filter(move |c| c.is_element() && c.tag_name().name() == name)
}

/// The first element child with the given tag name.
pub(crate) fn child<'a, 'i>(node: Node<'a, 'i>, name: &'static str) -> Option<Node<'a, 'i>> {
    children_named(node, name).next()
}
