//! URDF frontend: URDF text to a validated [`RigidBodyTree`].
//!
//! The file is parsed twice: with `roxmltree` to check it against the URDF
//! specification and to locate every element (line and column), and with
//! `urdf-rs` for the values. Everything the specification allows but eldyn
//! cannot model (floating, planar and mimic joints) is rejected with a
//! located [`FrontendError`].
//!
//! Conventions (URDF specification): a missing `<axis>` means `(1, 0, 0)`;
//! axes are normalised; a link without `<inertial>` is massless; the inertial
//! `<origin rpy>` rotates the inertia tensor into the link frame; continuous
//! joints have no limits; revolute and prismatic joints must have `<limit>`
//! and keep `lower`/`upper` as coordinate limits; gravity is 9.81 m/s² along
//! −z of the root link frame.
//!
//! `<visual>`, `<collision>` and `<material>` do not enter the dynamics and are
//! not read: a mesh without a file name, a texture without one or a colour with
//! three components there does not stop a model from being built.

mod convert;
mod raw;
mod source;

use std::path::Path;

use crate::frontend_error::FrontendError;
use crate::tree::RigidBodyTree;

/// Parses URDF text. `file` is used only in error messages.
pub fn parse_urdf(text: &str, file: &str) -> Result<RigidBodyTree, FrontendError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        let pos = e.pos();
        FrontendError::new(
            file,
            (pos.row, pos.col),
            "",
            "",
            format!("malformed XML: {e}"),
        )
    })?;
    // urdf-rs (serde-xml-rs) recurses once per element level: refuse deep documents first.
    if let Some(at) = crate::limits::xml_too_deep(text, crate::limits::MAX_XML_DEPTH) {
        let pos = doc.text_pos_at(at);
        return Err(FrontendError::new(
            file,
            (pos.row, pos.col),
            "",
            "",
            format!(
                "XML elements nested deeper than {} levels",
                crate::limits::MAX_XML_DEPTH
            ),
        ));
    }
    let src = source::Source::new(file, &doc);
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
    let robot = urdf_rs::read_from_string(&without_appearance(text, &doc)).map_err(|e| {
        src.error(
            index.robot,
            &index.robot_element(),
            "",
            format!("urdf-rs could not read the file: {e}"),
        )
    })?;
    convert::to_tree(&src, &index, &robot)
}

/// The text with every `<visual>` and `<collision>` of a link and every `<material>` of the
/// robot blanked out (newlines kept), for `urdf-rs`, which would otherwise refuse the file
/// over a geometry or colour the dynamics never uses.
fn without_appearance(text: &str, doc: &roxmltree::Document) -> String {
    let root = doc.root_element();
    let mut ranges = Vec::new();
    for child in root.children().filter(roxmltree::Node::is_element) {
        match child.tag_name().name() {
            "material" => ranges.push(child.range()),
            "link" => ranges.extend(
                child
                    .children()
                    .filter(|c| matches!(c.tag_name().name(), "visual" | "collision"))
                    .map(|c| c.range()),
            ),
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
    // Each range runs from an element's `<` to its closing `>`, so only whole characters
    // were replaced, by ASCII spaces.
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
