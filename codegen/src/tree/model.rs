//! The tree data model: joints, bodies and the validated tree.

use std::fmt;

use super::inertia::Inertia;
use super::transform::{Transform, Vec3};

/// Default gravity: 9.81 m/s² along −z of the base frame.
pub const DEFAULT_GRAVITY: Vec3 = [0.0, 0.0, -9.81];

/// Kind of a movable joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum JointKind {
    /// Rotation about `axis`, with position limits.
    Revolute,
    /// Rotation about `axis`, unlimited.
    Continuous,
    /// Translation along `axis`.
    Prismatic,
}

impl JointKind {
    /// True for revolute and continuous joints.
    pub fn is_rotational(self) -> bool {
        matches!(self, JointKind::Revolute | JointKind::Continuous)
    }
}

/// A movable joint connecting a body to its parent.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Joint name from the description.
    pub name: String,
    /// Joint kind.
    pub kind: JointKind,
    /// Unit axis in the joint frame.
    pub axis: Vec3,
    /// Pose of the joint frame in the parent body's frame at `q = 0`.
    /// The body frame equals the joint frame moved by the joint.
    pub origin: Transform,
    /// Coordinate limits `(lower, upper)`; `None` for continuous joints.
    pub limits: Option<(f64, f64)>,
    /// Viscous friction coefficient (URDF `<dynamics damping>`), ≥ 0.
    pub damping: f64,
    /// Coulomb friction level (URDF `<dynamics friction>`), ≥ 0.
    pub friction: f64,
}

impl Joint {
    /// The motion of the joint at coordinate `q`: the pose of the body
    /// frame in the joint frame.
    pub fn motion(&self, q: f64) -> Transform {
        match self.kind {
            JointKind::Prismatic => {
                Transform::from_translation([self.axis[0] * q, self.axis[1] * q, self.axis[2] * q])
            }
            JointKind::Revolute | JointKind::Continuous => {
                let [x, y, z] = self.axis;
                let (s, c) = q.sin_cos();
                let v = 1.0 - c;
                Transform::from_rotation([
                    [c + x * x * v, x * y * v - z * s, x * z * v + y * s],
                    [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
                    [z * x * v - y * s, z * y * v + x * s, c + z * z * v],
                ])
            }
        }
    }
}

/// A named frame rigidly attached to a body (a link merged by a fixed joint).
#[derive(Clone, Debug, PartialEq)]
pub struct FixedFrame {
    /// Link name of the merged link.
    pub name: String,
    /// Pose of that link's frame in the body frame.
    pub transform: Transform,
}

/// One movable body of the tree.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Link name of the body.
    pub name: String,
    /// Parent body index (always smaller than this body's index);
    /// `None` when attached to the fixed base.
    pub parent: Option<usize>,
    /// The joint that moves this body relative to its parent.
    pub joint: Joint,
    /// Inertia in the body frame, including links merged by fixed joints.
    pub inertia: Inertia,
    /// Links merged into this body by fixed joints, in depth-first order.
    pub frames: Vec<FixedFrame>,
}

/// A structural problem in a tree (frontends report located errors before
/// these can arise; this is the last line of defence).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TreeError {
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for TreeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for TreeError {}

fn tree_err(message: String) -> TreeError {
    TreeError { message }
}

/// A validated fixed-base kinematic tree.
///
/// Coordinate `i` is driven by `bodies[i].joint`; bodies are in depth-first
/// order from the root, children in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidBodyTree {
    /// Robot name.
    pub name: String,
    /// Movable bodies, one per coordinate.
    pub bodies: Vec<Body>,
    /// Gravity acceleration in the base frame (default [`DEFAULT_GRAVITY`]).
    pub gravity: Vec3,
}

impl RigidBodyTree {
    /// Builds a tree and checks its invariants (see [`RigidBodyTree::validate`]).
    pub fn new(name: String, bodies: Vec<Body>, gravity: Vec3) -> Result<Self, TreeError> {
        let tree = RigidBodyTree {
            name,
            bodies,
            gravity,
        };
        tree.validate()?;
        Ok(tree)
    }

    /// Number of coordinates (= number of bodies).
    pub fn dof(&self) -> usize {
        self.bodies.len()
    }

    /// Indices of the children of body `i` (or of the base for `None`), ascending.
    pub fn children(&self, i: Option<usize>) -> Vec<usize> {
        (0..self.bodies.len())
            .filter(|&k| self.bodies[k].parent == i)
            .collect()
    }

    /// Checks the invariants: parent index smaller than own index, unit
    /// finite axes, rigid finite origins, valid inertias ([`Inertia::validate`]),
    /// ordered finite limits, no limits on continuous joints, finite gravity.
    pub fn validate(&self) -> Result<(), TreeError> {
        if !self.gravity.iter().all(|g| g.is_finite()) {
            return Err(tree_err("gravity must be finite".to_owned()));
        }
        for (i, b) in self.bodies.iter().enumerate() {
            let who = format!("body {i} (\"{}\")", b.name);
            if let Some(p) = b.parent {
                if p >= i {
                    return Err(tree_err(format!(
                        "{who}: parent index {p} is not smaller than {i}"
                    )));
                }
            }
            let n = b.joint.axis.iter().map(|x| x * x).sum::<f64>().sqrt();
            if !n.is_finite() || (n - 1.0).abs() > 1e-9 {
                return Err(tree_err(format!("{who}: joint axis must be a unit vector")));
            }
            if !b.joint.origin.is_finite() || !b.joint.origin.is_rigid(1e-9) {
                return Err(tree_err(format!(
                    "{who}: joint origin must be a finite rigid transform"
                )));
            }
            match (b.joint.kind, b.joint.limits) {
                (JointKind::Continuous, Some(_)) => {
                    return Err(tree_err(format!("{who}: continuous joints have no limits")));
                }
                (_, Some((lo, hi))) if !(lo.is_finite() && hi.is_finite() && lo <= hi) => {
                    return Err(tree_err(format!(
                        "{who}: limits must be finite with lower <= upper"
                    )));
                }
                _ => {}
            }
            b.inertia
                .validate()
                .map_err(|m| tree_err(format!("{who}: {m}")))?;
        }
        Ok(())
    }
}
