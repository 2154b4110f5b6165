//! Builds a [`RigidBodyTree`] from links and joints, merging fixed joints.

use super::inertia::Inertia;
use super::model::{Body, FixedFrame, Joint, JointKind, Mimic, RigidBodyTree, TreeError};
use super::transform::{Transform, Vec3};

/// A link as described in a file.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkSpec {
    /// Link name.
    pub name: String,
    /// Inertia in the link frame.
    pub inertia: Inertia,
}

/// Kind of a described joint, including fixed ones.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointSpecKind {
    /// A rigid connection; merged away by [`TreeBuilder::build`].
    Fixed,
    /// A movable joint.
    Movable(JointKind),
}

/// A joint as described in a file.
#[derive(Clone, Debug, PartialEq)]
pub struct JointSpec {
    /// Joint name.
    pub name: String,
    /// Joint kind.
    pub kind: JointSpecKind,
    /// Index of the parent link in [`TreeBuilder::links`].
    pub parent: usize,
    /// Index of the child link in [`TreeBuilder::links`].
    pub child: usize,
    /// Pose of the joint (= child link) frame in the parent link frame at `q = 0`.
    pub origin: Transform,
    /// Unit axis in the joint frame (ignored for fixed joints).
    pub axis: Vec3,
    /// Coordinate limits (must be `None` for continuous and fixed joints).
    pub limits: Option<(f64, f64)>,
    /// Viscous friction coefficient, ≥ 0.
    pub damping: f64,
    /// Coulomb friction level, ≥ 0.
    pub friction: f64,
    /// `(j, multiplier, offset)` when this joint mimics joint `j` of
    /// [`TreeBuilder::joints`]: its position is `multiplier · q_j + offset`.
    pub mimic: Option<(usize, f64, f64)>,
}

/// Links and joints in file order, to be turned into a [`RigidBodyTree`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TreeBuilder {
    /// Robot name.
    pub name: String,
    /// Gravity in the root link frame.
    pub gravity: Vec3,
    /// Links in file order.
    pub links: Vec<LinkSpec>,
    /// Joints in file order.
    pub joints: Vec<JointSpec>,
}

/// Where a link ends up: on the fixed base or rigidly on a body.
#[derive(Clone, Copy)]
struct Attach {
    body: Option<usize>,
    /// Pose of the link frame in the body (or base) frame.
    pose: Transform,
}

fn err(message: String) -> TreeError {
    TreeError { message }
}

impl TreeBuilder {
    /// Builds the tree: finds the unique root link, walks it depth-first
    /// (children in joint file order), creates one body per movable joint and
    /// merges links attached by fixed joints into the body they hang from
    /// (links fixed to the base are dropped: they do not move).
    pub fn build(&self) -> Result<RigidBodyTree, TreeError> {
        let n = self.links.len();
        if n == 0 {
            return Err(err("the robot has no links".to_owned()));
        }
        let mut parent_joint: Vec<Option<usize>> = vec![None; n];
        let mut child_joints: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (j, joint) in self.joints.iter().enumerate() {
            if joint.parent >= n || joint.child >= n {
                return Err(err(format!(
                    "joint \"{}\" names a link index out of range",
                    joint.name
                )));
            }
            if let Some(prev) = parent_joint[joint.child] {
                return Err(err(format!(
                    "link \"{}\" is the child of both joint \"{}\" and joint \"{}\"",
                    self.links[joint.child].name, self.joints[prev].name, joint.name
                )));
            }
            parent_joint[joint.child] = Some(j);
            child_joints[joint.parent].push(j);
        }
        let roots: Vec<usize> = (0..n).filter(|&l| parent_joint[l].is_none()).collect();
        let root = match roots.as_slice() {
            [r] => *r,
            [] => {
                return Err(err(
                    "no root link: every link is the child of a joint".to_owned()
                ))
            }
            _ => {
                let names: Vec<String> = roots
                    .iter()
                    .map(|&r| format!("\"{}\"", self.links[r].name))
                    .collect();
                return Err(err(format!("several root links: {}", names.join(", "))));
            }
        };

        let mut bodies: Vec<Body> = Vec::new();
        let mut body_of: Vec<Option<usize>> = vec![None; self.joints.len()];
        let mut visited = vec![false; n];
        visited[root] = true;
        let mut stack: Vec<(usize, Attach)> = Vec::new();
        let base = Attach {
            body: None,
            pose: Transform::IDENTITY,
        };
        for &j in child_joints[root].iter().rev() {
            stack.push((j, base));
        }
        while let Some((j, at)) = stack.pop() {
            let joint = &self.joints[j];
            let child = joint.child;
            if visited[child] {
                return Err(err(format!(
                    "joint \"{}\" closes a kinematic loop",
                    joint.name
                )));
            }
            visited[child] = true;
            let link = &self.links[child];
            let child_at = match joint.kind {
                JointSpecKind::Fixed => {
                    let pose = at.pose.compose(&joint.origin);
                    if let Some(b) = at.body {
                        let body = &mut bodies[b];
                        body.inertia = body.inertia.combined(&link.inertia.transformed(&pose));
                        body.frames.push(FixedFrame {
                            name: link.name.clone(),
                            transform: pose,
                        });
                    }
                    Attach {
                        body: at.body,
                        pose,
                    }
                }
                JointSpecKind::Movable(kind) => {
                    let index = bodies.len();
                    body_of[j] = Some(index);
                    bodies.push(Body {
                        name: link.name.clone(),
                        parent: at.body,
                        joint: Joint {
                            name: joint.name.clone(),
                            kind,
                            axis: joint.axis,
                            origin: at.pose.compose(&joint.origin),
                            limits: joint.limits,
                            damping: joint.damping,
                            friction: joint.friction,
                            mimic: None,
                        },
                        inertia: link.inertia,
                        frames: Vec::new(),
                    });
                    Attach {
                        body: Some(index),
                        pose: Transform::IDENTITY,
                    }
                }
            };
            for &cj in child_joints[child].iter().rev() {
                stack.push((cj, child_at));
            }
        }
        if let Some(l) = (0..n).find(|&l| !visited[l]) {
            return Err(err(format!(
                "link \"{}\" is not connected to the root link \"{}\" (kinematic loop)",
                self.links[l].name, self.links[root].name
            )));
        }
        self.resolve_mimics(&mut bodies, &body_of)?;
        RigidBodyTree::new(self.name.clone(), bodies, self.gravity)
    }

    /// Couples every mimic joint to the free joint at the end of its chain of mimics,
    /// composing multipliers and offsets (q = a·p + b with p = c·r + d is a·c·r + a·d + b).
    fn resolve_mimics(
        &self,
        bodies: &mut [Body],
        body_of: &[Option<usize>],
    ) -> Result<(), TreeError> {
        for (j, joint) in self.joints.iter().enumerate() {
            let Some(body) = body_of[j] else {
                if joint.mimic.is_some() {
                    return Err(err(format!(
                        "joint \"{}\" is fixed and cannot mimic another joint",
                        joint.name
                    )));
                }
                continue;
            };
            let Some(first) = joint.mimic else { continue };
            let (mut source, mut a, mut b) = first;
            let mut seen = vec![j];
            while let Some((next, c, d)) = self.joints.get(source).and_then(|s| s.mimic) {
                if seen.contains(&source) {
                    return Err(err(format!(
                        "joint \"{}\" is in a cycle of mimic joints",
                        joint.name
                    )));
                }
                seen.push(source);
                b += a * d;
                a *= c;
                source = next;
            }
            let Some(target) = body_of.get(source).copied().flatten() else {
                return Err(err(format!(
                    "joint \"{}\" mimics a joint that is missing or fixed",
                    joint.name
                )));
            };
            if target == body {
                return Err(err(format!(
                    "joint \"{}\" is in a cycle of mimic joints",
                    joint.name
                )));
            }
            bodies[body].joint.mimic = Some(Mimic {
                source: target,
                multiplier: a,
                offset: b,
            });
        }
        Ok(())
    }
}
