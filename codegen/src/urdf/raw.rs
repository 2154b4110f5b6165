//! Specification checks on the raw XML, before `urdf-rs` sees the file.
//!
//! Checks element and attribute presence, strict number syntax, finiteness,
//! duplicate names, and unsupported joint features, all with positions.

use std::collections::BTreeMap;

use roxmltree::Node;

use super::source::{child, children_named, tag, tag_with_attr, Source};
use crate::frontend_error::FrontendError;

/// Kind of a joint as written in the file (unsupported kinds are rejected).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum RawKind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
}

/// A `<link>` element and the children needed for diagnostics.
pub(crate) struct RawLink<'a, 'i> {
    pub(crate) name: String,
    pub(crate) node: Node<'a, 'i>,
    pub(crate) mass: Option<Node<'a, 'i>>,
    pub(crate) inertia: Option<Node<'a, 'i>>,
}

/// A `<joint>` element and the children needed for diagnostics.
pub(crate) struct RawJoint<'a, 'i> {
    pub(crate) name: String,
    pub(crate) node: Node<'a, 'i>,
    pub(crate) kind: RawKind,
    pub(crate) parent: Node<'a, 'i>,
    pub(crate) parent_link: String,
    pub(crate) child: Node<'a, 'i>,
    pub(crate) child_link: String,
    pub(crate) axis: Option<Node<'a, 'i>>,
    pub(crate) dynamics: Option<Node<'a, 'i>>,
    pub(crate) mimic: Option<RawMimic<'a, 'i>>,
}

/// A `<mimic joint multiplier offset>` element: this joint's position is
/// `multiplier · q_joint + offset` (defaults 1 and 0).
pub(crate) struct RawMimic<'a, 'i> {
    pub(crate) node: Node<'a, 'i>,
    pub(crate) joint: String,
    pub(crate) multiplier: f64,
    pub(crate) offset: f64,
}

/// Everything located in the raw document, in file order.
pub(crate) struct RawIndex<'a, 'i> {
    pub(crate) robot: Node<'a, 'i>,
    pub(crate) robot_name: String,
    pub(crate) links: Vec<RawLink<'a, 'i>>,
    pub(crate) joints: Vec<RawJoint<'a, 'i>>,
}

impl RawIndex<'_, '_> {
    /// `robot "name"`, for error messages.
    pub(crate) fn robot_element(&self) -> String {
        format!("robot \"{}\"", self.robot_name)
    }
}

type Res<T> = Result<T, FrontendError>;

/// Parses one number strictly.
fn parse_number(src: &Source, node: Node, element: &str, attr: &str, token: &str) -> Res<f64> {
    let ctx = tag_with_attr(node, attr);
    let x: f64 = token.parse().map_err(|_| {
        src.error(
            node,
            element,
            &ctx,
            format!("expected a number, found \"{token}\""),
        )
    })?;
    if !x.is_finite() {
        return Err(src.error(
            node,
            element,
            &ctx,
            format!("numbers must be finite, found \"{token}\""),
        ));
    }
    Ok(x)
}

/// Checks an optional (or required) scalar attribute.
fn scalar(src: &Source, node: Node, element: &str, attr: &str, required: bool) -> Res<Option<f64>> {
    match node.attribute(attr) {
        Some(text) => parse_number(src, node, element, attr, text.trim()).map(Some),
        None if required => Err(src.error(
            node,
            element,
            &tag(node),
            format!("missing required attribute `{attr}`"),
        )),
        None => Ok(None),
    }
}

/// Checks an optional (or required) three-number attribute.
fn vec3(
    src: &Source,
    node: Node,
    element: &str,
    attr: &str,
    required: bool,
) -> Res<Option<[f64; 3]>> {
    let Some(text) = node.attribute(attr) else {
        if required {
            return Err(src.error(
                node,
                element,
                &tag(node),
                format!("missing required attribute `{attr}`"),
            ));
        }
        return Ok(None);
    };
    let tokens: Vec<&str> = text.split_whitespace().collect();
    if tokens.len() != 3 {
        return Err(src.error(
            node,
            element,
            &tag_with_attr(node, attr),
            format!("expected three numbers, found {}", tokens.len()),
        ));
    }
    let mut out = [0.0; 3];
    for (o, t) in out.iter_mut().zip(tokens) {
        *o = parse_number(src, node, element, attr, t)?;
    }
    Ok(Some(out))
}

/// Checks an `<origin>` child, if any.
fn origin(src: &Source, node: Node, element: &str) -> Res<()> {
    if let Some(o) = child(node, "origin") {
        vec3(src, o, element, "xyz", false)?;
        if o.attribute("rpy").is_some() && o.attribute("quat_xyzw").is_some() {
            return Err(src.error(
                o,
                element,
                &tag(o),
                "give either `rpy` or `quat_xyzw`, not both",
            ));
        }
        vec3(src, o, element, "rpy", false)?;
    }
    Ok(())
}

/// Refuses a second `<tag>` child of `node` for each of `tags`, at the second's position:
/// the specification gives each one element, and which of two to read would be a guess.
fn at_most_one(src: &Source, node: Node, element: &str, tags: &[&'static str]) -> Res<()> {
    for &t in tags {
        let mut found = children_named(node, t);
        if let (Some(first), Some(second)) = (found.next(), found.next()) {
            return Err(src.error(
                second,
                element,
                &format!("<{t}>"),
                format!(
                    "only one <{t}> is allowed in <{}> (the first is at line {})",
                    node.tag_name().name(),
                    src.pos(first).0
                ),
            ));
        }
    }
    Ok(())
}

/// A required non-empty `name` attribute.
fn name_of(src: &Source, node: Node, what: &str) -> Res<String> {
    match node.attribute("name") {
        Some(n) if !n.trim().is_empty() => Ok(n.to_owned()),
        _ => Err(src.error(node, what, &tag(node), "missing required attribute `name`")),
    }
}

fn scan_link<'a, 'i>(src: &Source, node: Node<'a, 'i>, name: String) -> Res<RawLink<'a, 'i>> {
    let element = format!("link \"{name}\"");
    let mut mass = None;
    let mut inertia = None;
    at_most_one(src, node, &element, &["inertial"])?;
    if let Some(inertial) = child(node, "inertial") {
        at_most_one(src, inertial, &element, &["origin", "mass", "inertia"])?;
        origin(src, inertial, &element)?;
        let m = child(inertial, "mass").ok_or_else(|| {
            src.error(
                inertial,
                &element,
                "<inertial>",
                "missing required child element <mass>",
            )
        })?;
        scalar(src, m, &element, "value", true)?;
        let i = child(inertial, "inertia").ok_or_else(|| {
            src.error(
                inertial,
                &element,
                "<inertial>",
                "missing required child element <inertia>",
            )
        })?;
        for attr in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"] {
            scalar(src, i, &element, attr, true)?;
        }
        mass = Some(m);
        inertia = Some(i);
    }
    Ok(RawLink {
        name,
        node,
        mass,
        inertia,
    })
}

fn link_ref<'a, 'i>(
    src: &Source,
    joint: Node<'a, 'i>,
    element: &str,
    which: &'static str,
) -> Res<(Node<'a, 'i>, String)> {
    let n = child(joint, which).ok_or_else(|| {
        src.error(
            joint,
            element,
            "<joint>",
            format!("missing required child element <{which}>"),
        )
    })?;
    match n.attribute("link") {
        Some(l) if !l.trim().is_empty() => Ok((n, l.to_owned())),
        _ => Err(src.error(n, element, &tag(n), "missing required attribute `link`")),
    }
}

fn scan_joint<'a, 'i>(src: &Source, node: Node<'a, 'i>, name: String) -> Res<RawJoint<'a, 'i>> {
    let element = format!("joint \"{name}\"");
    let ty = node.attribute("type").ok_or_else(|| {
        src.error(
            node,
            &element,
            "<joint>",
            "missing required attribute `type`",
        )
    })?;
    let ctx = tag_with_attr(node, "type");
    let kind = match ty {
        "revolute" => RawKind::Revolute,
        "continuous" => RawKind::Continuous,
        "prismatic" => RawKind::Prismatic,
        "fixed" => RawKind::Fixed,
        "floating" | "planar" | "spherical" => {
            return Err(src.error(
                node,
                &element,
                &ctx,
                format!("{ty} joints are not supported (eldyn models fixed-base trees of revolute, continuous and prismatic joints)"),
            ))
        }
        other => {
            return Err(src.error(
                node,
                &element,
                &ctx,
                format!("unknown joint type \"{other}\" (expected revolute, continuous, prismatic or fixed)"),
            ))
        }
    };
    // A fixed joint has no position to couple and no axis or limits to use: the
    // specification says fixed joints do not use them, so they are not read (files that
    // turned a gripper's joints into fixed ones keep their <mimic>).
    let fixed = kind == RawKind::Fixed;
    at_most_one(
        src,
        node,
        &element,
        &["origin", "parent", "child", "dynamics"],
    )?;
    if !fixed {
        at_most_one(src, node, &element, &["axis", "limit", "mimic"])?;
    }
    let mimic = match child(node, "mimic").filter(|_| !fixed) {
        Some(m) => {
            let joint = match m.attribute("joint") {
                Some(j) if !j.trim().is_empty() => j.to_owned(),
                _ => {
                    return Err(src.error(
                        m,
                        &element,
                        "<mimic>",
                        "missing required attribute `joint`",
                    ))
                }
            };
            let multiplier = scalar(src, m, &element, "multiplier", false)?.unwrap_or(1.0);
            let offset = scalar(src, m, &element, "offset", false)?.unwrap_or(0.0);
            Some(RawMimic {
                node: m,
                joint,
                multiplier,
                offset,
            })
        }
        None => None,
    };
    let (parent, parent_link) = link_ref(src, node, &element, "parent")?;
    let (child_node, child_link) = link_ref(src, node, &element, "child")?;
    origin(src, node, &element)?;
    let axis = child(node, "axis").filter(|_| !fixed);
    if let Some(a) = axis {
        let xyz = vec3(src, a, &element, "xyz", true)?.unwrap_or([1.0, 0.0, 0.0]);
        if xyz.iter().all(|&x| x == 0.0) {
            return Err(src.error(
                a,
                &element,
                &tag_with_attr(a, "xyz"),
                "axis must be non-zero",
            ));
        }
    }
    let dynamics = child(node, "dynamics");
    if let Some(d) = dynamics {
        scalar(src, d, &element, "damping", false)?;
        scalar(src, d, &element, "friction", false)?;
    }
    let limit = child(node, "limit").filter(|_| !fixed);
    match (kind, limit) {
        (RawKind::Revolute | RawKind::Prismatic, None) => {
            return Err(src.error(
                node,
                &element,
                "<limit>",
                format!("{ty} joints require a <limit> element (URDF specification)"),
            ))
        }
        (_, Some(l)) => {
            let lower = scalar(src, l, &element, "lower", false)?.unwrap_or(0.0);
            let upper = scalar(src, l, &element, "upper", false)?.unwrap_or(0.0);
            scalar(src, l, &element, "effort", kind != RawKind::Continuous)?;
            scalar(src, l, &element, "velocity", true)?;
            if kind != RawKind::Continuous && lower > upper {
                return Err(src.error(
                    l,
                    &element,
                    &format!(
                        "<limit lower=\"{}\" upper=\"{}\">",
                        l.attribute("lower").unwrap_or("0"),
                        l.attribute("upper").unwrap_or("0")
                    ),
                    "lower limit exceeds upper limit",
                ));
            }
        }
        _ => {}
    }
    Ok(RawJoint {
        name,
        node,
        kind,
        parent,
        parent_link,
        child: child_node,
        child_link,
        axis,
        dynamics,
        mimic,
    })
}

/// Scans the document: root element, names, numbers, unsupported features.
pub(crate) fn scan<'a, 'i>(src: &Source<'a, 'i>) -> Res<RawIndex<'a, 'i>> {
    let robot = src.doc.root_element();
    if robot.tag_name().name() != "robot" {
        return Err(src.error(
            robot,
            "",
            &tag(robot),
            "the root element of a URDF file must be <robot>",
        ));
    }
    let robot_name = name_of(src, robot, "robot")?;
    if let Some(v) = robot.attribute("version") {
        // The format's versions are `major.minor`: 1.0, and 1.1 with quaternion origins.
        let parts: Option<(u32, u32)> = v
            .split_once('.')
            .and_then(|(a, b)| Some((a.parse().ok()?, b.parse().ok()?)));
        if !matches!(parts, Some((1, 0 | 1))) {
            return Err(src.error(
                robot,
                &format!("robot \"{robot_name}\""),
                &tag_with_attr(robot, "version"),
                format!("unsupported URDF version \"{v}\" (the format has versions 1.0 and 1.1)"),
            ));
        }
    }
    let mut links = Vec::new();
    let mut joints = Vec::new();
    let mut link_lines: BTreeMap<String, u32> = BTreeMap::new();
    let mut joint_lines: BTreeMap<String, u32> = BTreeMap::new();
    for node in robot.children().filter(|c| c.is_element()) {
        match node.tag_name().name() {
            "link" => {
                let name = name_of(src, node, "link")?;
                if let Some(line) = link_lines.get(&name) {
                    return Err(src.error(
                        node,
                        &format!("link \"{name}\""),
                        "<link>",
                        format!("duplicate link name (first defined at line {line})"),
                    ));
                }
                link_lines.insert(name.clone(), src.pos(node).0);
                links.push(scan_link(src, node, name)?);
            }
            "joint" => {
                let name = name_of(src, node, "joint")?;
                if let Some(line) = joint_lines.get(&name) {
                    return Err(src.error(
                        node,
                        &format!("joint \"{name}\""),
                        "<joint>",
                        format!("duplicate joint name (first defined at line {line})"),
                    ));
                }
                joint_lines.insert(name.clone(), src.pos(node).0);
                joints.push(scan_joint(src, node, name)?);
            }
            _ => {}
        }
    }
    if links.is_empty() {
        return Err(src.error(
            robot,
            &format!("robot \"{robot_name}\""),
            "<robot>",
            "the robot has no links",
        ));
    }
    Ok(RawIndex {
        robot,
        robot_name,
        links,
        joints,
    })
}
