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
    /// For a joint that mimics another (URDF `<mimic>`): its coordinate is not free but
    /// `multiplier · q_source + offset`.
    pub mimic: Option<Mimic>,
}

/// The coupling of a mimic joint to the joint it follows (URDF `<mimic>`):
/// q = `multiplier` · q_`source` + `offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mimic {
    /// Index of the body whose joint is followed; that joint is itself free.
    pub source: usize,
    /// Factor on the followed coordinate.
    pub multiplier: f64,
    /// Constant added (rad or m).
    pub offset: f64,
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

/// The interval `range` of a coordinate q (`None`: unlimited) narrowed so that a joint at
/// `a · q + b` stays within `limits`; `None` when no q is left.
pub fn narrow_by_mimic(
    range: Option<(f64, f64)>,
    limits: (f64, f64),
    a: f64,
    b: f64,
) -> Option<Option<(f64, f64)>> {
    let (lo, hi) = limits;
    if a == 0.0 {
        // The joint stands still at b.
        return (lo <= b && b <= hi).then_some(range);
    }
    let (x, y) = ((lo - b) / a, (hi - b) / a);
    if !(x.is_finite() && y.is_finite()) {
        // A multiplier so small that the interval overflows: no constraint within range.
        return Some(range);
    }
    let (x, y) = (x.min(y), x.max(y));
    let (l, h) = range.map_or((x, y), |(l, h)| (l.max(x), h.min(y)));
    (l <= h).then_some(Some((l, h)))
}

fn tree_err(message: String) -> TreeError {
    TreeError { message }
}

/// A validated fixed-base kinematic tree.
///
/// Bodies are in depth-first order from the root, children in file order. Every body whose
/// joint is free drives one coordinate, in body order; a body whose joint mimics another
/// ([`Joint::mimic`]) moves with the coordinate of the joint it follows.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidBodyTree {
    /// Robot name.
    pub name: String,
    /// Movable bodies, one per movable joint.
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

    /// Number of coordinates: bodies whose joint is free (not a mimic).
    pub fn dof(&self) -> usize {
        self.free_bodies().len()
    }

    /// The body of each coordinate: the bodies whose joint is free, in body order.
    pub fn free_bodies(&self) -> Vec<usize> {
        (0..self.bodies.len())
            .filter(|&i| self.bodies[i].joint.mimic.is_none())
            .collect()
    }

    /// The admissible interval of each coordinate, in coordinate order: its free joint's
    /// limits, narrowed by those of every joint that mimics it (a · q + b within the mimic
    /// joint's limits); `None` where no joint limits it. `Err(i)` names the first mimic
    /// body whose limits leave its coordinate no position.
    pub fn coordinate_limits(&self) -> Result<Vec<Option<(f64, f64)>>, usize> {
        let mut out: Vec<Option<(f64, f64)>> = self
            .free_bodies()
            .into_iter()
            .map(|i| self.bodies[i].joint.limits)
            .collect();
        for (i, (body, (k, a, b))) in self.bodies.iter().zip(self.coupling()).enumerate() {
            if body.joint.mimic.is_none() {
                continue;
            }
            if let Some(limits) = body.joint.limits {
                out[k] = narrow_by_mimic(out[k], limits, a, b).ok_or(i)?;
            }
        }
        Ok(out)
    }

    /// True when some joint mimics another.
    pub fn has_mimic(&self) -> bool {
        self.bodies.iter().any(|b| b.joint.mimic.is_some())
    }

    /// For every body, the coordinate that moves it and how: `(k, a, b)` with the body's
    /// joint at `a · q_k + b` (`(k, 1, 0)` for a free joint).
    pub fn coupling(&self) -> Vec<(usize, f64, f64)> {
        // The coordinate of a free body is its rank among the free bodies.
        let free = self.free_bodies();
        let coordinate = |i: usize| free.partition_point(|&b| b < i);
        self.bodies
            .iter()
            .enumerate()
            .map(|(i, b)| match b.joint.mimic {
                Some(m) => (coordinate(m.source), m.multiplier, m.offset),
                None => (coordinate(i), 1.0, 0.0),
            })
            .collect()
    }

    /// The joint positions of all bodies from the coordinates `q` (length [`dof`](Self::dof)).
    pub fn joint_positions(&self, q: &[f64]) -> Vec<f64> {
        self.coupling()
            .iter()
            .map(|&(k, a, b)| a * q[k] + b)
            .collect()
    }

    /// The joint rates (or accelerations) of all bodies from those of the coordinates.
    pub fn joint_rates(&self, qd: &[f64]) -> Vec<f64> {
        self.coupling().iter().map(|&(k, a, _)| a * qd[k]).collect()
    }

    /// Generalized forces on the coordinates from forces on every body's joint: the
    /// transpose of [`joint_rates`](Self::joint_rates) (virtual work).
    pub fn coordinate_forces(&self, tau: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.dof()];
        for (&(k, a, _), t) in self.coupling().iter().zip(tau) {
            out[k] += a * t;
        }
        out
    }

    /// Indices of the children of body `i` (or of the base for `None`), ascending.
    pub fn children(&self, i: Option<usize>) -> Vec<usize> {
        (0..self.bodies.len())
            .filter(|&k| self.bodies[k].parent == i)
            .collect()
    }

    /// Checks the invariants: parent index smaller than own index, unit
    /// finite axes, rigid finite origins, valid inertias ([`Inertia::validate`]),
    /// ordered finite limits, no limits on continuous joints, finite gravity, and mimic
    /// joints that follow another body's free joint with a finite multiplier and offset.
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
            if let Some(m) = b.joint.mimic {
                if m.source >= self.bodies.len() || m.source == i {
                    return Err(tree_err(format!(
                        "{who}: mimic source {} is not another body",
                        m.source
                    )));
                }
                if self.bodies[m.source].joint.mimic.is_some() {
                    return Err(tree_err(format!(
                        "{who}: mimic source {} is itself a mimic joint",
                        m.source
                    )));
                }
                if !(m.multiplier.is_finite() && m.offset.is_finite()) {
                    return Err(tree_err(format!(
                        "{who}: mimic multiplier and offset must be finite"
                    )));
                }
            }
            b.inertia
                .validate()
                .map_err(|m| tree_err(format!("{who}: {m}")))?;
        }
        if let Err(i) = self.coordinate_limits() {
            let b = &self.bodies[i];
            return Err(tree_err(format!(
                "body {i} (\"{}\"): the limits of mimic joint \"{}\" leave the coordinate it follows no admissible position",
                b.name, b.joint.name
            )));
        }
        Ok(())
    }
}
