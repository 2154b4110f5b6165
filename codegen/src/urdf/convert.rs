//! From checked raw elements plus `urdf-rs` values to a [`RigidBodyTree`].

use std::collections::BTreeMap;

use super::raw::{RawIndex, RawKind};
use super::source::{tag, tag_with_attr, Source};
use crate::frontend_error::FrontendError;
use crate::tree::{
    narrow_by_mimic, Inertia, JointKind, JointSpec, JointSpecKind, LinkSpec, RigidBodyTree,
    Transform, TreeBuilder, DEFAULT_GRAVITY,
};

type Res<T> = Result<T, FrontendError>;

/// The inertia of a link in its own frame, checked. A link `anchored` to the root (the root
/// itself, or fixed to it through fixed joints only) never moves on a fixed base, so its
/// inertia does not enter the dynamics and its tensor is not checked for positive
/// semidefiniteness: published files carry indefinite placeholder tensors on such links
/// (TIAGo's antennas, a humanoid's trunk fixed to its base link).
fn link_inertia(
    src: &Source,
    raw: &super::raw::RawLink,
    link: Option<&urdf_rs::Link>,
    anchored: bool,
) -> Res<Inertia> {
    let (Some(mass_node), Some(inertia_node), Some(link)) = (raw.mass, raw.inertia, link) else {
        return Ok(Inertia::zero());
    };
    let element = format!("link \"{}\"", raw.name);
    let inertial = &link.inertial;
    let m = inertial.mass.value;
    if m < 0.0 {
        return Err(src.error(
            mass_node,
            &element,
            &tag_with_attr(mass_node, "value"),
            "mass must be non-negative",
        ));
    }
    if anchored {
        return Ok(Inertia::zero());
    }
    let i = &inertial.inertia;
    let about_com =
        Inertia::from_components(m, [0.0; 3], [i.ixx, i.iyy, i.izz, i.ixy, i.ixz, i.iyz]);
    about_com
        .validate()
        .map_err(|msg| src.error(inertia_node, &element, &tag(inertia_node), msg))?;
    let pose = Transform::from_xyz_rpy(inertial.origin.xyz.0, inertial.origin.rpy.0);
    Ok(about_com.transformed(&pose))
}

/// Resolves `<mimic joint="…">` to the index of the joint followed, with located errors
/// for a joint that does not exist, is fixed, is the mimic itself, or closes a cycle of
/// mimics, and for a mimic joint whose limits leave the joint it follows no position.
fn couple_mimics(src: &Source, raw: &RawIndex, joints: &mut [JointSpec]) -> Res<()> {
    let by_name: BTreeMap<&str, usize> = raw
        .joints
        .iter()
        .enumerate()
        .map(|(k, j)| (j.name.as_str(), k))
        .collect();
    for (jk, rj) in raw.joints.iter().enumerate() {
        let Some(m) = &rj.mimic else { continue };
        let element = format!("joint \"{}\"", rj.name);
        let at = tag_with_attr(m.node, "joint");
        let Some(&target) = by_name.get(m.joint.as_str()) else {
            return Err(src.error(
                m.node,
                &element,
                &at,
                format!("no joint named \"{}\" to mimic", m.joint),
            ));
        };
        if target == jk {
            return Err(src.error(m.node, &element, &at, "a joint cannot mimic itself"));
        }
        if raw.joints[target].kind == RawKind::Fixed {
            return Err(src.error(
                m.node,
                &element,
                &at,
                format!(
                    "joint \"{}\" (line {}) is fixed; a mimic joint follows a movable joint",
                    m.joint,
                    src.pos(raw.joints[target].node).0
                ),
            ));
        }
        joints[jk].mimic = Some((target, m.multiplier, m.offset));
    }
    // A chain of mimics must end at a free joint.
    for (jk, rj) in raw.joints.iter().enumerate() {
        let mut chain = vec![jk];
        let mut at = jk;
        while let Some((next, _, _)) = joints[at].mimic {
            if chain.contains(&next) {
                let names: Vec<&str> = chain
                    .iter()
                    .chain([&next])
                    .map(|&k| raw.joints[k].name.as_str())
                    .collect();
                let node = rj.mimic.as_ref().map_or(rj.node, |m| m.node);
                return Err(src.error(
                    node,
                    &format!("joint \"{}\"", rj.name),
                    &tag_with_attr(node, "joint"),
                    format!("mimic joints form a cycle ({})", names.join(" → ")),
                ));
            }
            chain.push(next);
            at = next;
        }
    }
    // A mimic joint's limits narrow the coordinate it follows; they must leave it a position.
    let mut ranges: BTreeMap<usize, Option<(f64, f64)>> = BTreeMap::new();
    for (jk, rj) in raw.joints.iter().enumerate() {
        let (Some(m), Some(limits)) = (&rj.mimic, joints[jk].limits) else {
            continue;
        };
        if joints[jk].mimic.is_none() {
            continue;
        }
        let (mut a, mut b, mut at) = (1.0, 0.0, jk);
        while let Some((next, k, o)) = joints[at].mimic {
            (a, b) = (a * k, a * o + b);
            at = next;
        }
        let range = ranges.entry(at).or_insert(joints[at].limits);
        match narrow_by_mimic(*range, limits, a, b) {
            Some(narrowed) => *range = narrowed,
            None => {
                return Err(src.error(
                    m.node,
                    &format!("joint \"{}\"", rj.name),
                    &tag_with_attr(m.node, "joint"),
                    format!(
                        "its limits [{}, {}] leave joint \"{}\" no admissible position (with that joint's limits and those of the other joints that mimic it)",
                        limits.0, limits.1, raw.joints[at].name
                    ),
                ))
            }
        }
    }
    Ok(())
}

/// Structural checks (links exist, one parent per link, one root, no loops)
/// and conversion.
pub(crate) fn to_tree(src: &Source, raw: &RawIndex, robot: &urdf_rs::Robot) -> Res<RigidBodyTree> {
    let rs_links: BTreeMap<&str, &urdf_rs::Link> =
        robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    let rs_joints: BTreeMap<&str, &urdf_rs::Joint> =
        robot.joints.iter().map(|j| (j.name.as_str(), j)).collect();
    let index: BTreeMap<&str, usize> = raw
        .links
        .iter()
        .enumerate()
        .map(|(k, l)| (l.name.as_str(), k))
        .collect();

    let mut parent_of: Vec<Option<usize>> = vec![None; raw.links.len()];
    let mut joints = Vec::with_capacity(raw.joints.len());
    for (jk, rj) in raw.joints.iter().enumerate() {
        let element = format!("joint \"{}\"", rj.name);
        let parent = *index.get(rj.parent_link.as_str()).ok_or_else(|| {
            src.error(
                rj.parent,
                &element,
                &tag_with_attr(rj.parent, "link"),
                format!("no link named \"{}\"", rj.parent_link),
            )
        })?;
        let child = *index.get(rj.child_link.as_str()).ok_or_else(|| {
            src.error(
                rj.child,
                &element,
                &tag_with_attr(rj.child, "link"),
                format!("no link named \"{}\"", rj.child_link),
            )
        })?;
        if parent == child {
            return Err(src.error(
                rj.child,
                &element,
                &tag_with_attr(rj.child, "link"),
                "a joint cannot connect a link to itself (kinematic loop)",
            ));
        }
        if let Some(prev) = parent_of[child] {
            return Err(src.error(
                rj.child,
                &element,
                &tag_with_attr(rj.child, "link"),
                format!(
                    "link \"{}\" is already the child of joint \"{}\" (line {}); a link has at most one parent joint",
                    rj.child_link,
                    raw.joints[prev].name,
                    src.pos(raw.joints[prev].node).0
                ),
            ));
        }
        parent_of[child] = Some(jk);
        let rs = rs_joints.get(rj.name.as_str()).ok_or_else(|| {
            src.error(
                rj.node,
                &element,
                "<joint>",
                "urdf-rs did not report this joint",
            )
        })?;
        let kind = match rj.kind {
            RawKind::Fixed => JointSpecKind::Fixed,
            RawKind::Revolute => JointSpecKind::Movable(JointKind::Revolute),
            RawKind::Continuous => JointSpecKind::Movable(JointKind::Continuous),
            RawKind::Prismatic => JointSpecKind::Movable(JointKind::Prismatic),
        };
        // The URDF specification defaults a missing <axis> to (1, 0, 0);
        // decide from the raw file rather than from urdf-rs's default.
        let axis = if rj.axis.is_some() {
            rs.axis.xyz.0
        } else {
            [1.0, 0.0, 0.0]
        };
        let axis = if kind == JointSpecKind::Fixed {
            Some([1.0, 0.0, 0.0])
        } else {
            unit(axis)
        };
        let Some(axis) = axis else {
            let node = rj.axis.unwrap_or(rj.node);
            return Err(src.error(
                node,
                &element,
                &tag_with_attr(node, "xyz"),
                "axis must be non-zero",
            ));
        };
        let limits = match rj.kind {
            RawKind::Revolute | RawKind::Prismatic => Some((rs.limit.lower, rs.limit.upper)),
            RawKind::Continuous | RawKind::Fixed => None,
        };
        // <dynamics damping friction>: viscous and Coulomb friction of the coordinate.
        let (damping, friction) = rs
            .dynamics
            .as_ref()
            .map_or((0.0, 0.0), |d| (d.damping, d.friction));
        for (what, value) in [("damping", damping), ("friction", friction)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(src.error(
                    rj.dynamics.unwrap_or(rj.node),
                    &element,
                    &format!("<dynamics {what}=\"{value}\">"),
                    "friction coefficients must be finite and non-negative",
                ));
            }
        }
        joints.push(JointSpec {
            name: rj.name.clone(),
            kind,
            parent,
            child,
            origin: Transform::from_xyz_rpy(rs.origin.xyz.0, rs.origin.rpy.0),
            axis,
            limits,
            damping,
            friction,
            mimic: None,
        });
    }
    couple_mimics(src, raw, &mut joints)?;

    let robot_element = raw.robot_element();
    let roots: Vec<usize> = (0..raw.links.len())
        .filter(|&l| parent_of[l].is_none())
        .collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            return Err(src.error(
                raw.robot,
                &robot_element,
                "<robot>",
                "no root link: every link is the child of a joint (kinematic loop)",
            ))
        }
        [first, second, ..] => {
            let names: Vec<String> = roots
                .iter()
                .map(|&r| format!("\"{}\"", raw.links[r].name))
                .collect();
            return Err(src.error(
                raw.links[*second].node,
                &format!("link \"{}\"", raw.links[*second].name),
                "<link>",
                format!(
                    "several root links ({}): link \"{}\" (line {}) and this one are never the child of a joint; a URDF tree has exactly one root",
                    names.join(", "),
                    raw.links[*first].name,
                    src.pos(raw.links[*first].node).0
                ),
            ));
        }
    };

    // Reachability from the root: links left over form loops. On the way, the links
    // anchored to the root: the root, and those fixed to it through fixed joints only.
    let mut reached = vec![false; raw.links.len()];
    let mut anchored = vec![false; raw.links.len()];
    reached[root] = true;
    anchored[root] = true;
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        for j in joints.iter().filter(|j| j.parent == l) {
            if !reached[j.child] {
                reached[j.child] = true;
                anchored[j.child] = anchored[l] && j.kind == JointSpecKind::Fixed;
                stack.push(j.child);
            }
        }
    }
    if let Some(jk) = (0..joints.len()).find(|&jk| !reached[joints[jk].child]) {
        let rj = &raw.joints[jk];
        return Err(src.error(
            rj.node,
            &format!("joint \"{}\"", rj.name),
            "<joint>",
            format!(
                "joint is part of a kinematic loop (link \"{}\" cannot be reached from the root link \"{}\")",
                rj.child_link, raw.links[root].name
            ),
        ));
    }

    let mut links = Vec::with_capacity(raw.links.len());
    for (k, l) in raw.links.iter().enumerate() {
        let rs = rs_links.get(l.name.as_str()).copied();
        links.push(LinkSpec {
            name: l.name.clone(),
            inertia: link_inertia(src, l, rs, anchored[k])?,
        });
    }

    let builder = TreeBuilder {
        name: raw.robot_name.clone(),
        gravity: DEFAULT_GRAVITY,
        links,
        joints,
    };
    builder
        .build()
        .map_err(|e| src.error(raw.robot, &robot_element, "<robot>", e.message))
}

/// `v / |v|`, or `None` for the zero vector. An axis written very small (`0 0 1e-300`) or
/// very large (`0 0 1e200`) is first divided by its largest component, so that it is
/// normalised like `0 0 1` instead of its squares underflowing to zero or overflowing;
/// any other axis is divided by its norm directly, as every URDF reader does.
fn unit(v: [f64; 3]) -> Option<[f64; 3]> {
    let scale = v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    if !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    let s = if (1e-150..=1e150).contains(&scale) {
        v
    } else {
        v.map(|x| x / scale)
    };
    let norm = s.iter().map(|x| x * x).sum::<f64>().sqrt();
    Some(s.map(|x| x / norm))
}
