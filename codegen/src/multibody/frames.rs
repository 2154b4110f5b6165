//! Body frames chosen so that the symbolic transforms are sparse.
//!
//! M(q), C(q, q̇), g(q) and τ are joint-space quantities: they do not depend on where a
//! body's frame sits on the body. A joint axis that is not a coordinate axis makes the
//! rotation about it dense in sin q and cos q, and every transform through it with it.
//! When some joint axis of a description is like that, every body gets a frame of its own in the way of the modified Denavit–Hartenberg convention
//! (Craig; Khalil and Kleinfinger): z along the joint axis, the origin and x on the common
//! normal to the axis of the body's first child. The transform from a body to that child
//! is then Rx(α) and a translation (a, −d sin α, d cos α), followed by the child's rotation
//! about z; the angle between the two common normals on the child's axis becomes a
//! constant offset of the child's joint angle (a prismatic child keeps it as a rotation
//! about z). Leaves take their parent's normal. Other children of a branching body keep a
//! general constant rotation.
//!
//! The inertial parameters stay those of the description's frames: each body's spatial
//! inertia (and, for the regressor, each unit inertia) is carried into the chosen frame
//! symbolically, so the named parameter constants and θ keep their meaning.

use crate::expr::{Graph, NodeId, Schedule};
use crate::tree::{mat3_mul, mat3_transpose, mat3_vec, rot_z, Mat3, RigidBodyTree, Vec3};

/// The operations of the schedule of `outputs` that read a coordinate, a velocity or an
/// input, directly or through another such operation: those left at run time once the
/// compiler has folded the ones on the named parameter constants alone (which the chosen
/// frames add, rotating each body's inertia).
pub(super) fn runtime_ops(g: &Graph, outputs: &[NodeId]) -> usize {
    let dynamic = Schedule::new(g, outputs).dynamic(g);
    dynamic.iter().filter(|d| **d).count()
}

/// The run-time arithmetic of the schedule of `outputs`, as the emitter writes it (see
/// [`Schedule::arithmetic`]).
pub(super) fn runtime_arithmetic(g: &Graph, outputs: &[NodeId]) -> usize {
    Schedule::new(g, outputs).arithmetic(g, crate::emit::MAX_CHAIN)
}

/// Of the same outputs in the chosen frames (`chosen`) and in the description's
/// (`described`), the one with fewer run-time operations (the description's on a tie).
pub(super) fn cheaper<T>(
    g: &Graph,
    chosen: T,
    described: Option<T>,
    nodes: impl Fn(&T) -> Vec<NodeId>,
) -> T {
    match described {
        Some(d) if runtime_ops(g, &nodes(&d)) <= runtime_ops(g, &nodes(&chosen)) => d,
        _ => chosen,
    }
}

/// A body's chosen frame in its description frame: `x_description = rot · x_chosen + origin`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Frame {
    /// Rotation (row-major); its columns are the chosen axes in description coordinates.
    pub rot: Mat3,
    /// Origin, on the joint axis.
    pub origin: Vec3,
}

/// A joint between chosen frames: `x_parent = rotation · R_z(q + offset) · x_body +
/// translation` (revolute), `x_parent = rotation · x_body + translation + q · rotation ẑ`
/// (prismatic); the joint axis is z.
#[derive(Clone, Copy, Debug)]
pub(super) struct FrameJoint {
    /// Constant rotation.
    pub rotation: Mat3,
    /// Constant translation.
    pub translation: Vec3,
    /// Constant offset of the joint angle (0 for prismatic joints).
    pub offset: f64,
}

/// The chosen frames and the joints between them.
#[derive(Clone, Debug)]
pub(super) struct Frames {
    /// One per body.
    pub frames: Vec<Frame>,
    /// One per body, from its parent's chosen frame (or the base frame).
    pub joints: Vec<FrameJoint>,
}

fn dot(a: &Vec3, b: &Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn scale(k: f64, a: &Vec3) -> Vec3 {
    [k * a[0], k * a[1], k * a[2]]
}

fn sub(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn add(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn unit(a: &Vec3) -> Option<Vec3> {
    let n = dot(a, a).sqrt();
    (n > 1e-9).then(|| scale(1.0 / n, a))
}

/// A unit vector perpendicular to the unit `z`: `v`'s part perpendicular to it when that is
/// not negligible, else the coordinate axis least aligned with `z`'s.
fn perpendicular(z: &Vec3, v: &Vec3) -> Vec3 {
    let along = |v: &Vec3| sub(v, &scale(dot(v, z), z));
    if let Some(u) = unit(&along(v)) {
        return u;
    }
    let k = (0..3)
        .min_by(|&a, &b| z[a].abs().total_cmp(&z[b].abs()))
        .unwrap_or(0);
    let mut e = [0.0; 3];
    e[k] = 1.0;
    unit(&along(&e)).unwrap_or([1.0, 0.0, 0.0])
}

/// `x` made perpendicular to the unit `z` and unit, by up to two Gram–Schmidt steps: an `x`
/// that came from a short difference (the normal of two nearly parallel axes, the part of
/// a vector across an axis it nearly lies on) is perpendicular only to round-off divided
/// by its length, and a frame built on it would be a rotation only to that accuracy (1e-9
/// on an axis written as `-1 1e-7 0`, and g 6e-9 off with it). An `x` already
/// perpendicular and unit to 1e-15 is kept as it is, so that its zero entries stay zero.
fn orthogonal_unit(z: &Vec3, x: &Vec3) -> Vec3 {
    let mut x = *x;
    for _ in 0..2 {
        let along = dot(&x, z);
        if along.abs() > 1e-15 {
            x = sub(&x, &scale(along, z));
        }
        let norm = dot(&x, &x).sqrt();
        if (norm - 1.0).abs() > 1e-15 {
            x = scale(1.0 / norm, &x);
        }
    }
    x
}

/// The common normal from the line through the origin along the unit `z` to the line
/// through `p` along `d`: its direction (unit, perpendicular to `z`, pointing towards the
/// second line where they do not meet) and its foot `s z` on the first line.
///
/// Where the foot lies more than ten times the distance to `p` away, the origin stays at
/// the joint (`s = 0`) with the same direction: the foot of two nearly parallel axes (a
/// rotation by 3.1416 rather than π makes them 7e-6 rad apart) lies kilometres away, and a
/// frame there would cancel lever arms of that size in every inertia, multiplying the
/// round-off in M by about (s / |p|)².
fn common_normal(z: &Vec3, p: &Vec3, d: &Vec3) -> (Vec3, f64) {
    let w = cross(z, d);
    match unit(&w) {
        Some(x) => {
            let zd = dot(z, d);
            let s = (dot(p, z) - dot(p, d) * zd) / (1.0 - zd * zd);
            let s = if s.abs() <= 10.0 * dot(p, p).sqrt() {
                s
            } else {
                0.0
            };
            let x = if dot(&sub(p, &scale(s, z)), &x) < 0.0 {
                scale(-1.0, &x)
            } else {
                x
            };
            (x, s)
        }
        // Parallel axes: the normal through the origin.
        None => (perpendicular(z, p), 0.0),
    }
}

/// The chosen frames of `tree`, or `None` when every joint axis is a coordinate axis
/// (`snap_axis` as the symbolic model applies it).
///
/// Origin rotations of no right angle alone do not call for other frames: on a Panda with
/// every origin rotation turned by (0.3, 0.2, 0) rad the chosen frames save run-time
/// operations but measured no faster (see `benches/README.md`), while tilted joint axes
/// make the rotations about them dense and the chosen frames pay there.
pub(super) fn choose(tree: &RigidBodyTree, snap_axis: impl Fn(&Vec3) -> Vec3) -> Option<Frames> {
    let aligned = tree.bodies.iter().all(|b| {
        let a = snap_axis(&b.joint.axis);
        a.iter().filter(|x| **x != 0.0).count() == 1
    });
    if aligned {
        return None;
    }
    let n = tree.bodies.len();
    let mut first_child: Vec<Option<usize>> = vec![None; n];
    for (i, b) in tree.bodies.iter().enumerate().rev() {
        if let Some(p) = b.parent {
            first_child[p] = Some(i);
        }
    }
    let mut frames: Vec<Frame> = Vec::with_capacity(n);
    for (i, body) in tree.bodies.iter().enumerate() {
        let z = unit(&body.joint.axis).unwrap_or([0.0, 0.0, 1.0]);
        let (x, s) = if let Some(c) = first_child[i] {
            let child = &tree.bodies[c].joint;
            let d = mat3_vec(&child.origin.rotation, &child.axis);
            common_normal(&z, &child.origin.translation, &d)
        } else if let Some(p) = body.parent {
            // A leaf: its parent's normal and origin, in this body's frame at q = 0.
            let fp = &frames[p];
            let rt = mat3_transpose(&body.joint.origin.rotation);
            let xp = [fp.rot[0][0], fp.rot[1][0], fp.rot[2][0]];
            let op = mat3_vec(&rt, &sub(&fp.origin, &body.joint.origin.translation));
            (perpendicular(&z, &mat3_vec(&rt, &xp)), dot(&z, &op))
        } else {
            (perpendicular(&z, &[1.0, 0.0, 0.0]), 0.0)
        };
        let x = orthogonal_unit(&z, &x);
        let y = cross(&z, &x);
        frames.push(Frame {
            rot: [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]],
            origin: scale(s, &z),
        });
    }
    let identity = Frame {
        rot: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        origin: [0.0; 3],
    };
    let joints = tree
        .bodies
        .iter()
        .enumerate()
        .map(|(c, body)| {
            let fp = body.parent.map_or(identity, |p| frames[p]);
            let fc = frames[c];
            let origin = &body.joint.origin;
            let qpt = mat3_transpose(&fp.rot);
            let mut rotation = mat3_mul(&qpt, &mat3_mul(&origin.rotation, &fc.rot));
            let at = add(&mat3_vec(&origin.rotation, &fc.origin), &origin.translation);
            let translation = mat3_vec(&qpt, &sub(&at, &fp.origin));
            // Rx(α) Rz(θ₀): the angle θ₀ moves into the joint angle, unless it is a right
            // angle (the rotation is sparse then as it is).
            let mut offset = 0.0;
            if body.joint.kind.is_rotational() && rotation[0][2].abs() < 1e-12 {
                let theta = (-rotation[0][1]).atan2(rotation[0][0]);
                let quarter = theta / std::f64::consts::FRAC_PI_2;
                if (quarter - quarter.round()).abs() > 1e-12 {
                    rotation = mat3_mul(&rotation, &rot_z(-theta));
                    offset = theta;
                }
            }
            FrameJoint {
                rotation,
                translation,
                offset,
            }
        })
        .collect();
    Some(Frames { frames, joints })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tree::load_description;

    fn skew_tree() -> RigidBodyTree {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../tests/fixtures/generated/skew_tree.urdf"
        );
        load_description(path).unwrap()
    }

    /// The chosen frames are rotations with z on the joint axis and the origin on it, and
    /// a revolute joint to a first child is Rx(α) with the translation (a, −d sin α,
    /// d cos α). (A prismatic one keeps Rx(α) Rz(θ₀): its θ₀ cannot move into the joint.)
    #[test]
    fn first_children_are_in_modified_dh_form() {
        let tree = skew_tree();
        let f = choose(&tree, |a| *a).expect("skew frames are chosen");
        for (i, (body, fr)) in tree.bodies.iter().zip(&f.frames).enumerate() {
            let r = &fr.rot;
            let rtr = mat3_mul(&mat3_transpose(r), r);
            for (a, row) in rtr.iter().enumerate() {
                for (b, x) in row.iter().enumerate() {
                    let want = if a == b { 1.0 } else { 0.0 };
                    assert!((x - want).abs() < 1e-12, "body {i}: QᵀQ[{a}][{b}] = {x}");
                }
            }
            let z = unit(&body.joint.axis).unwrap();
            let col_z = [r[0][2], r[1][2], r[2][2]];
            assert!(dot(&z, &col_z) > 1.0 - 1e-12, "body {i}: z off the axis");
            assert!(cross(&z, &fr.origin).iter().all(|x| x.abs() < 1e-12));
        }
        let mut first = vec![true; tree.bodies.len()];
        for (c, body) in tree.bodies.iter().enumerate() {
            let Some(p) = body.parent else { continue };
            let j = &f.joints[c];
            if std::mem::replace(&mut first[p], false) && body.joint.kind.is_rotational() {
                let r = &j.rotation;
                let (ca, sa) = (r[1][1], r[2][1]);
                let want = [[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]];
                for a in 0..3 {
                    for b in 0..3 {
                        assert!((r[a][b] - want[a][b]).abs() < 1e-12, "joint {c}: {r:?}");
                    }
                }
                let t = &j.translation;
                let d = t[2] * ca - t[1] * sa;
                assert!((t[1] + d * sa).abs() < 1e-12 && (t[2] - d * ca).abs() < 1e-12);
            }
        }
        // The two children of the upper arm: the second keeps a general rotation.
        assert!(f.joints.iter().any(|j| j.rotation[0][0] < 1.0 - 1e-6));
        // Some joint angle carries an offset.
        assert!(f.joints.iter().any(|j| j.offset != 0.0));
    }

    #[test]
    fn aligned_descriptions_keep_their_frames() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../robots/descriptions/panda.urdf"
        );
        let mut tree = load_description(path).unwrap();
        assert!(choose(&tree, |a| *a).is_none());
        // Origin rotations of no right angle keep them too; a tilted axis does not.
        for b in &mut tree.bodies {
            b.joint.origin.rotation = mat3_mul(
                &b.joint.origin.rotation,
                &[[1.0, 0.0, 0.0], [0.0, 0.6, -0.8], [0.0, 0.8, 0.6]],
            );
        }
        assert!(choose(&tree, |a| *a).is_none());
        tree.bodies[3].joint.axis = [0.6, 0.0, 0.8];
        assert!(choose(&tree, |a| *a).is_some());
        assert!(choose(&skew_tree(), |a| *a).is_some());
    }
}
