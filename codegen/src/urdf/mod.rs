//! URDF frontend: URDF text to a validated [`RigidBodyTree`].
//!
//! The file is parsed twice: with `roxmltree` to check it against the URDF
//! specification and to locate every element (line and column), and with
//! `urdf-rs` for the values. Everything the specification allows but eldyn
//! cannot model (floating, planar and spherical joints) is rejected with a
//! located [`FrontendError`].
//!
//! Conventions (URDF specification): a missing `<axis>` means `(1, 0, 0)`;
//! axes are normalised; a link without `<inertial>` is massless; the inertial
//! `<origin rpy>` rotates the inertia tensor into the link frame; continuous
//! joints have no limits; revolute and prismatic joints must have `<limit>`
//! and keep `lower`/`upper` as coordinate limits; a `<mimic>` joint follows
//! `multiplier · q + offset` of the joint it names; gravity is 9.81 m/s² along
//! −z of the root link frame.
//!
//! What does not enter the dynamics is not read: `<visual>`, `<collision>` and
//! `<material>` (a mesh without a file name, a texture without one or a colour with
//! three components does not stop a model from being built), a joint's
//! `<calibration>` and `<safety_controller>`, and the `<axis>`, `<limit>` and
//! `<mimic>` of a fixed joint, which the specification says fixed joints do not use.
//! Namespace prefixes used without a declaration (Gazebo's `<sensor:camera>`), which
//! the TinyXML reader of ROS accepts, are declared before parsing (see `prefixes`), and a
//! document type declaration is read past as TinyXML reads past it (see `doctype`).

mod convert;
mod doctype;
mod prefixes;
mod raw;
mod source;

use std::path::Path;

use crate::frontend_error::FrontendError;
use crate::tree::RigidBodyTree;

/// Parses URDF text. `file` is used only in error messages.
pub fn parse_urdf(text: &str, file: &str) -> Result<RigidBodyTree, FrontendError> {
    // Parsed once; again only when a namespace prefix must be declared first.
    let mut declared = prefixes::Declared::unchanged(text);
    let doc = match parse_xml(text) {
        Err(roxmltree::Error::UnknownNamespace(..)) => {
            declared = prefixes::declare_unbound(text);
            parse_xml(&declared.text)
        }
        first => first,
    }
    .map_err(|e| {
        let pos = e.pos();
        FrontendError::new(
            file,
            declared.shift.pos(pos.row, pos.col),
            "",
            "",
            format!("malformed XML: {e}"),
        )
    })?;
    let text: &str = &declared.text;
    let src = source::Source::new(file, &doc, declared.shift);
    // urdf-rs (serde-xml-rs) recurses once per element level: refuse deep documents first.
    if let Some(at) = crate::limits::xml_too_deep(text, crate::limits::MAX_XML_DEPTH) {
        let max = crate::limits::MAX_XML_DEPTH;
        return Err(src.error_at(at, format!("XML elements nested deeper than {max} levels")));
    }
    if let Some((at, name)) = doctype::first_declared_reference(text) {
        return Err(src.error_at(
            at,
            format!(
                "`&{name};` refers to an entity of the document type declaration, which URDF \
                 readers do not expand; write its value in place"
            ),
        ));
    }
    let index = raw::scan(&src)?;
    let bodies = index.links.len().max(index.joints.len());
    if bodies > crate::limits::MAX_BODIES {
        return Err(src.error(
            index.robot,
            &index.robot_element(),
            "",
            format!(
                "{bodies} links or joints, more than the limit of {}",
                crate::limits::MAX_BODIES
            ),
        ));
    }
    let robot = urdf_rs::read_from_string(&without_unused(text, &doc)).map_err(|e| {
        src.error(
            index.robot,
            &index.robot_element(),
            "",
            format!("urdf-rs could not read the file: {e}"),
        )
    })?;
    convert::to_tree(&src, &index, &robot)
}

/// `roxmltree`'s parse with a document type declaration allowed: XML 1.0 permits one, and
/// TinyXML, which ROS reads URDF with, accepts it. Entities declared in its internal
/// subset are expanded, within `roxmltree`'s limits on nested and repeated expansion.
pub(crate) fn parse_xml(text: &str) -> Result<roxmltree::Document<'_>, roxmltree::Error> {
    let options = roxmltree::ParsingOptions {
        allow_dtd: true,
        ..roxmltree::ParsingOptions::default()
    };
    roxmltree::Document::parse_with_options(text, options)
}

/// The text with every element that does not enter the dynamics blanked out (newlines
/// kept), for `urdf-rs`, which would otherwise refuse the file over a geometry, a colour
/// or a fixed joint's axis that the dynamics never uses: a link's `<visual>` and
/// `<collision>`, the robot's `<material>`, a joint's `<calibration>` and
/// `<safety_controller>`, and a fixed joint's `<axis>`, `<limit>` and `<mimic>`; and the
/// document type declaration, whose internal subset `urdf-rs` does not always read (the
/// file refers to none of its entities by then, see `doctype`).
fn without_unused(text: &str, doc: &roxmltree::Document) -> String {
    let root = doc.root_element();
    let mut ranges: Vec<std::ops::Range<usize>> = doctype::declaration(text).into_iter().collect();
    fn elements<'a, 'i>(
        node: roxmltree::Node<'a, 'i>,
    ) -> impl Iterator<Item = roxmltree::Node<'a, 'i>> {
        node.children().filter(roxmltree::Node::is_element)
    }
    for child in elements(root) {
        match child.tag_name().name() {
            "material" => ranges.push(child.range()),
            "link" => ranges.extend(
                elements(child)
                    .filter(|c| matches!(c.tag_name().name(), "visual" | "collision"))
                    .map(|c| c.range()),
            ),
            "joint" => {
                let fixed = child.attribute("type") == Some("fixed");
                ranges.extend(
                    elements(child)
                        .filter(|c| match c.tag_name().name() {
                            "calibration" | "safety_controller" => true,
                            "axis" | "limit" | "mimic" => fixed,
                            _ => false,
                        })
                        .map(|c| c.range()),
                );
            }
            _ => {}
        }
    }
    if ranges.is_empty() {
        return text.to_owned();
    }
    let mut bytes = text.as_bytes().to_vec();
    for range in ranges {
        for b in &mut bytes[range] {
            if *b != b'\n' {
                *b = b' ';
            }
        }
    }
    // Each range runs from an element's or the declaration's `<` to its closing `>`, so
    // only whole characters were replaced, by ASCII spaces.
    String::from_utf8(bytes).unwrap_or_else(|_| text.to_owned())
}

/// Reads and parses a URDF file; errors name the path as given.
pub fn load_urdf(path: impl AsRef<Path>) -> Result<RigidBodyTree, FrontendError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| FrontendError::new(&file, (1, 1), "", "", format!("cannot read file: {e}")))?;
    parse_urdf(&text, &file)
}
