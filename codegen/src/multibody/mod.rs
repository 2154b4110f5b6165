//! Symbolic dynamics of a kinematic tree by recursive Newton–Euler passes over shared
//! symbolic transforms.
//!
//! Each body's pose in its parent's frame is one symbolic transform, shared by every pass.
//! Where a joint's origin turns about a coordinate axis by an angle that is not a right
//! angle (a twist written 1.5708), the origin's rotation and the joint's are applied in
//! turn rather than as their product, and each function is kept in whichever of the two
//! forms has less run-time arithmetic (`factored`, `SpatialTree::leaner`).
//! M(q) comes from composite inertias (the composite-rigid-body algorithm), C(q, q̇) in
//! O(n²) work from composite inertias and composite velocity-product terms projected on the
//! Jacobian columns, the fused τ(q, q̇, v, a) and the ordinary inverse dynamics from one
//! pass each (see [`spatial`]), U(q) = −Σᵢ mᵢ gᵀ cᵢ(q) from the bodies' centres of mass, and the
//! Christoffel symbols as cᵢⱼₖ = ∂Cₖⱼ/∂q̇ᵢ (C is linear in q̇).
//!
//! Inertial parameters (mass, centre of mass, inertia tensor entries that are not zero) are
//! named graph parameters, so they stay symbolic until emission; kinematic numbers (joint
//! origins and axes) are folded as constants, with round-off of exact rotations snapped so
//! that zero terms vanish from the graph (entries of origin rotations within 1e-10 of 0 or
//! ±1 where the result is still a rotation, of translations and axes within 1e-15).
//!
//! When a joint axis is not a coordinate axis, each function is also built in body frames
//! of the generator's choosing and the cheaper is kept (module `frames`); forward dynamics
//! by the articulated-body algorithm is built on request (module `articulated`).

mod articulated;
mod coupling;
mod frames;
mod regressor;
pub mod spatial;

pub use spatial::SpatialTree;

use crate::expr::{Graph, NodeId, VarKind};
use crate::model::{Coordinate, CoordinateKind, Model};
use crate::tree::{Mat3, RigidBodyTree, Vec3};
use spatial::{Pose, SpatialInertia};

type V3 = [NodeId; 3];
type M3 = [[NodeId; 3]; 3];

fn snap(x: f64) -> f64 {
    if x.abs() < 1e-15 {
        0.0
    } else if (x - 1.0).abs() < 1e-15 {
        1.0
    } else if (x + 1.0).abs() < 1e-15 {
        -1.0
    } else {
        x
    }
}

fn dot(g: &mut Graph, a: &V3, b: &V3) -> NodeId {
    let t: Vec<NodeId> = (0..3).map(|k| g.mul(a[k], b[k])).collect();
    g.sum(t)
}

fn cross(g: &mut Graph, a: &V3, b: &V3) -> V3 {
    let c = |g: &mut Graph, i: usize, j: usize| {
        let x = g.mul(a[i], b[j]);
        let y = g.mul(a[j], b[i]);
        g.sub(x, y)
    };
    [c(g, 1, 2), c(g, 2, 0), c(g, 0, 1)]
}

fn add(g: &mut Graph, a: &V3, b: &V3) -> V3 {
    [g.add(a[0], b[0]), g.add(a[1], b[1]), g.add(a[2], b[2])]
}

/// `R · v` for a symbolic `R` and `v`.
fn mat_vec(g: &mut Graph, r: &M3, v: &V3) -> V3 {
    let row = |g: &mut Graph, i: usize| {
        let t: Vec<NodeId> = (0..3).map(|k| g.mul(r[i][k], v[k])).collect();
        g.sum(t)
    };
    [row(g, 0), row(g, 1), row(g, 2)]
}

/// `Rᵀ · v`.
fn mat_t_vec(g: &mut Graph, r: &M3, v: &V3) -> V3 {
    let col = |g: &mut Graph, i: usize| {
        let t: Vec<NodeId> = (0..3).map(|k| g.mul(r[k][i], v[k])).collect();
        g.sum(t)
    };
    [col(g, 0), col(g, 1), col(g, 2)]
}

/// `A · B` for symbolic `A` and `B`.
fn mat_mul(g: &mut Graph, a: &M3, b: &M3) -> M3 {
    let mut out = [[g.zero(); 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, e) in row.iter_mut().enumerate() {
            let t: Vec<NodeId> = (0..3).map(|k| g.mul(a[i][k], b[k][j])).collect();
            *e = g.sum(t);
        }
    }
    out
}

fn num_vec(g: &mut Graph, v: &Vec3) -> V3 {
    [
        g.constant(snap(v[0])),
        g.constant(snap(v[1])),
        g.constant(snap(v[2])),
    ]
}

/// Rotation by angle `q` about the unit `axis` (Rodrigues), symbolic in `sin q`, `cos q`.
fn axis_rotation(g: &mut Graph, axis: &Vec3, q: NodeId) -> M3 {
    let s = g.sin(q);
    let c = g.cos(q);
    let one = g.one();
    let v = g.sub(one, c); // 1 − cos q
    let [x, y, z] = axis.map(snap);
    let e = |g: &mut Graph, diag: f64, vv: f64, ss: f64, on_diag: bool| {
        // on_diag: c + diag·v; off: vv·v + ss·s
        if on_diag {
            g.sum_scaled(0.0, &[(c, 1.0), (v, diag)])
        } else {
            g.sum_scaled(0.0, &[(v, vv), (s, ss)])
        }
    };
    [
        [
            e(g, x * x, 0.0, 0.0, true),
            e(g, 0.0, x * y, -z, false),
            e(g, 0.0, x * z, y, false),
        ],
        [
            e(g, 0.0, y * x, z, false),
            e(g, y * y, 0.0, 0.0, true),
            e(g, 0.0, y * z, -x, false),
        ],
        [
            e(g, 0.0, z * x, -y, false),
            e(g, 0.0, z * y, x, false),
            e(g, z * z, 0.0, 0.0, true),
        ],
    ]
}

/// A joint origin's rotation with entries within 1e-10 of 0 or ±1 snapped, when the snapped
/// matrix is still a rotation (orthonormal to 1e-13); otherwise the rotation as given.
/// Descriptions write π/2 and π with a dozen digits (1.57079632679, 3.14159265359), which
/// leaves entries of 5e-12 where the intended rotation has 0; snapped, those terms vanish
/// from the graph instead of making every product with the rotation dense. The change is
/// below 1e-10 in every entry, far under the precision of the description's numbers, and the
/// orthonormality check keeps small entries that are real (products of two rounded right
/// angles, 1e-11, inside a rotation that is not a right-angle one). When that fails, the
/// entries within 1e-12 of 0 alone are snapped if the matrix stays a rotation: CAD exports
/// write a right angle as 1.5708, whose cosine of −3.7e-6 is real, beside pitches and yaws
/// of 1e-15 that are round-off; the product of two such cosines (1.4e-11, in
/// `rpy="-1.5708 -1.5708 1.5708"`) is real too and stays.
fn snap_rotation(r: &Mat3) -> Mat3 {
    // Entries near 0 and ±1 first; failing that (a rounded right angle keeps its cosine of
    // 4e-6 and its sine of 1 - 7e-12), entries near 0 alone.
    for (exact, tolerance) in [(&[0.0, 1.0, -1.0][..], 1e-10), (&[0.0][..], 1e-12)] {
        let mut out = *r;
        for row in out.iter_mut() {
            for x in row.iter_mut() {
                for &e in exact {
                    if (*x - e).abs() < tolerance {
                        *x = e;
                    }
                }
            }
        }
        if is_rotation(&out) {
            return out;
        }
    }
    *r
}

/// Orthonormal to 1e-13.
fn is_rotation(r: &Mat3) -> bool {
    (0..3).all(|i| {
        (0..3).all(|j| {
            let dot: f64 = (0..3).map(|k| r[i][k] * r[j][k]).sum();
            let want = if i == j { 1.0 } else { 0.0 };
            (dot - want).abs() <= 1e-13
        })
    })
}

/// Whether a revolute joint's rotation R₀ R_q (origin rotation `r0`, unit `axis`) is
/// applied as its two factors in turn (see [`Pose::factors`]). Only a joint about a
/// coordinate axis has a sparse R_q, and a signed permutation R₀ costs nothing either way;
/// otherwise it depends on R₀. A twist about one coordinate axis by an angle other than a
/// right angle (Rx(1.5708)) has four general entries, the product up to eight entries in
/// sin q and cos q, and the factors are cheaper; a general R₀ is as dense as the product,
/// and the product is cheaper once its entries are formed. The two are costed on two
/// generic vectors, each carried both ways as motions and forces are, and a generic
/// symmetric inertia, about the proportion of the passes over the tree; each function is
/// then still built with the products too and the leaner kept (`SpatialTree::leaner`).
fn factored(r0: &Mat3, axis: &Vec3) -> bool {
    factorable(r0, axis) && factors_are_cheaper(r0, axis)
}

/// A joint about a coordinate axis through an origin rotation that is not a signed
/// permutation: the rotations [`SpatialTree::leaner`] also builds factored and not.
fn factorable(r0: &Mat3, axis: &Vec3) -> bool {
    let unit = |x: f64| x == 0.0 || x == 1.0 || x == -1.0;
    axis.iter().filter(|&&x| x != 0.0).count() == 1 && !r0.iter().flatten().all(|&x| unit(x))
}

fn factors_are_cheaper(r0: &Mat3, axis: &Vec3) -> bool {
    let cost = |factors: bool| {
        let mut g = Graph::new();
        let mut var = |name: &str| g.add_var(name, VarKind::Input, None).1;
        let q = var("q");
        let u = ["ux", "uy", "uz"].map(&mut var);
        let v = ["vx", "vy", "vz"].map(&mut var);
        let i = ["xx", "xy", "xz", "yy", "yz", "zz"].map(&mut var);
        let ibar = [[i[0], i[1], i[2]], [i[1], i[3], i[4]], [i[2], i[4], i[5]]];
        let rq = axis_rotation(&mut g, axis, q);
        let pose = Pose {
            r: num_mat_mul(&mut g, r0, &rq),
            p: [g.zero(); 3],
            factors: factors.then_some((*r0, rq)),
            factorable: None,
        };
        // Entries of the product that are sums are formed once for all that use them.
        let mut out = Vec::new();
        for x in [&u, &v] {
            out.extend(pose.rotate(&mut g, x));
            out.extend(pose.rotate_back(&mut g, x));
        }
        out.extend(pose.rotate_symmetric(&mut g, &ibar).concat());
        frames::runtime_arithmetic(&g, &out)
    };
    cost(true) < cost(false)
}

/// `A · B` for numeric `A` and symbolic `B`.
fn num_mat_mul(g: &mut Graph, a: &Mat3, b: &M3) -> M3 {
    let mut out = [[g.zero(); 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, e) in row.iter_mut().enumerate() {
            let terms: Vec<(NodeId, f64)> = (0..3).map(|k| (b[k][j], snap(a[i][k]))).collect();
            *e = g.sum_scaled(0.0, &terms);
        }
    }
    out
}

/// Poses, spatial inertias and joint axes of the bodies of a tree in the description's
/// frames, or in the `chosen` ones.
struct BodyFrames {
    poses: Vec<Pose>,
    inertias: Vec<SpatialInertia>,
    axes: Vec<[f64; 3]>,
    /// For chosen frames, each body's description frame as a pose in the chosen one
    /// (r = Qᵀ, p = −Qᵀ o): a description-frame point x is at r x + p.
    changes: Vec<Pose>,
}

type Inertial = (NodeId, V3, M3, bool);

fn body_frames(
    g: &mut Graph,
    tree: &RigidBodyTree,
    q: &[NodeId],
    inertial: &[Inertial],
    chosen: Option<&frames::Frames>,
) -> BodyFrames {
    let n = tree.bodies.len();
    let mut poses = Vec::with_capacity(n);
    let mut inertias = Vec::with_capacity(n);
    let mut changes: Vec<Pose> = Vec::new();
    for (i, body) in tree.bodies.iter().enumerate() {
        let origin = &body.joint.origin;
        let (rotation, translation, axis, angle) = match chosen {
            Some(f) => {
                let j = &f.joints[i];
                let angle = if j.offset == 0.0 {
                    q[i]
                } else {
                    g.sum_scaled(j.offset, &[(q[i], 1.0)])
                };
                (
                    snap_rotation(&j.rotation),
                    j.translation,
                    [0.0, 0.0, 1.0],
                    angle,
                )
            }
            None => (
                snap_rotation(&origin.rotation),
                origin.translation,
                body.joint.axis.map(snap),
                q[i],
            ),
        };
        let t0 = num_vec(g, &translation);
        let pose = if body.joint.kind.is_rotational() {
            let rq = axis_rotation(g, &axis, angle);
            let cheaper = factored(&rotation, &axis);
            Pose {
                r: num_mat_mul(g, &rotation, &rq),
                p: t0,
                factors: cheaper.then_some((rotation, rq)),
                factorable: factorable(&rotation, &axis).then_some((rotation, rq)),
            }
        } else {
            let a = num_vec(g, &axis);
            let r0 = {
                let id = [
                    [g.one(), g.zero(), g.zero()],
                    [g.zero(), g.one(), g.zero()],
                    [g.zero(), g.zero(), g.one()],
                ];
                num_mat_mul(g, &rotation, &id)
            };
            let ra = mat_vec(g, &r0, &a);
            let d = [g.mul(ra[0], q[i]), g.mul(ra[1], q[i]), g.mul(ra[2], q[i])];
            Pose {
                r: r0,
                p: add(g, &t0, &d),
                factors: None,
                factorable: None,
            }
        };
        poses.push(pose);
        let (m, c, ic, massless) = inertial[i];
        // The description frame in the chosen one: x_chosen = Qᵀ (x_description − o).
        if let Some(f) = chosen {
            let fr = &f.frames[i];
            let qt: Mat3 = std::array::from_fn(|a| std::array::from_fn(|b| snap(fr.rot[b][a])));
            let r = qt.map(|row| row.map(|x| g.constant(x)));
            let o = num_vec(g, &fr.origin);
            let qo = mat_vec(g, &r, &o);
            let p = qo.map(|x| g.neg(x));
            changes.push(Pose {
                r,
                p,
                factors: None,
                factorable: None,
            });
        }
        // h = m c, Ī = I_c + m(|c|² 1 − c cᵀ)
        let h = [g.mul(m, c[0]), g.mul(m, c[1]), g.mul(m, c[2])];
        let cc = dot(g, &c, &c);
        let mut ibar = ic;
        for a in 0..3 {
            for b in 0..3 {
                let cab = g.mul(c[a], c[b]);
                let shift = if a == b { g.sub(cc, cab) } else { g.neg(cab) };
                let ms = g.mul(m, shift);
                ibar[a][b] = g.add(ic[a][b], ms);
            }
        }
        let inr = SpatialInertia {
            m,
            h,
            ibar,
            zero: massless,
        };
        inertias.push(match changes.get(i) {
            Some(change) => inr.in_parent(g, change),
            None => inr,
        });
    }

    let axes = tree
        .bodies
        .iter()
        .map(|b| match chosen {
            Some(_) => [0.0, 0.0, 1.0],
            None => b.joint.axis.map(snap),
        })
        .collect();
    BodyFrames {
        poses,
        inertias,
        axes,
        changes,
    }
}

/// Builds the symbolic model of a kinematic tree. `source` is the description path used
/// for provenance.
pub fn tree_model(tree: &RigidBodyTree, source: &str) -> Model {
    let mut graph = Graph::new();
    // Inertial parameters, body by body: mass, centre of mass, inertia about the COM.
    let mut inertial = Vec::with_capacity(tree.bodies.len());
    for body in &tree.bodies {
        let inr = &body.inertia;
        let p = |g: &mut Graph, suffix: &str, value: f64| {
            if value == 0.0 {
                g.zero()
            } else {
                g.add_var(
                    &format!("{}_{suffix}", body.name),
                    VarKind::Parameter,
                    Some(value),
                )
                .1
            }
        };
        let mass = p(&mut graph, "mass", inr.mass);
        let com = [
            p(&mut graph, "com_x", inr.com[0]),
            p(&mut graph, "com_y", inr.com[1]),
            p(&mut graph, "com_z", inr.com[2]),
        ];
        let t = &inr.inertia;
        let ixx = p(&mut graph, "ixx", t[0][0]);
        let iyy = p(&mut graph, "iyy", t[1][1]);
        let izz = p(&mut graph, "izz", t[2][2]);
        let ixy = p(&mut graph, "ixy", 0.5 * (t[0][1] + t[1][0]));
        let ixz = p(&mut graph, "ixz", 0.5 * (t[0][2] + t[2][0]));
        let iyz = p(&mut graph, "iyz", 0.5 * (t[1][2] + t[2][1]));
        let massless = inr.mass == 0.0 && t.iter().flatten().all(|x| *x == 0.0);
        inertial.push((
            mass,
            com,
            [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]],
            massless,
        ));
    }

    // One coordinate per free joint; a mimic joint's friction acts on its source's
    // coordinate: with x = a q + b, the virtual work a·(d ẋ + f sign ẋ) is
    // a² d q̇ + |a| f sign q̇.
    let coupling = tree.coupling();
    // Validated trees have admissible limits (`RigidBodyTree::validate`).
    let limits = tree.coordinate_limits().unwrap_or_else(|_| {
        let free = tree.free_bodies();
        free.iter().map(|&i| tree.bodies[i].joint.limits).collect()
    });
    let mut coordinates: Vec<Coordinate> = Vec::with_capacity(tree.dof());
    for (b, limits) in tree
        .free_bodies()
        .into_iter()
        .map(|i| &tree.bodies[i])
        .zip(limits)
    {
        let kind = if b.joint.kind.is_rotational() {
            CoordinateKind::Revolute
        } else {
            CoordinateKind::Prismatic
        };
        let mut c = Coordinate::new(&b.joint.name, kind);
        // A mimic joint's limits narrow its coordinate's (x = a q + b within them).
        c.limits = limits;
        c.viscous = b.joint.damping;
        c.coulomb = b.joint.friction;
        coordinates.push(c);
    }
    let mut followers: Vec<Vec<(String, f64)>> = vec![Vec::new(); coordinates.len()];
    for (b, &(k, a, _)) in tree.bodies.iter().zip(&coupling) {
        if b.joint.mimic.is_some() {
            coordinates[k].viscous += a * a * b.joint.damping;
            coordinates[k].coulomb += a.abs() * b.joint.friction;
            followers[k].push((b.joint.name.clone(), a));
        }
    }
    let mut model = Model::new(&tree.name, source, graph, coordinates);
    let g = &mut model.graph;
    let n = tree.bodies.len();
    // Every body's joint position: its coordinate, or a q_k + b for a mimic joint.
    let q: Vec<NodeId> = coupling
        .iter()
        .map(|&(k, a, b)| {
            let qk = g.var_node(model.q[k]);
            if (a, b) == (1.0, 0.0) {
                qk
            } else {
                g.sum_scaled(b, &[(qk, a)])
            }
        })
        .collect();

    // Pose of every body in its parent's frame, and spatial inertias in body frames: the
    // description's frames, and also frames chosen for sparse transforms when a joint axis
    // is not a coordinate axis (see `frames`). The regressor keeps the description's
    // frames, where the unit inertia of each standard parameter is sparse.
    let chosen = frames::choose(tree, |a| a.map(snap));
    let built = body_frames(g, tree, &q, &inertial, chosen.as_ref());
    let described = chosen
        .is_some()
        .then(|| body_frames(g, tree, &q, &inertial, None));
    let poses = built.poses.clone();

    // World poses for the potential energy U = −Σ m gᵀ c.
    let gravity = num_vec(g, &tree.gravity);
    let mut world: Vec<(M3, V3)> = Vec::with_capacity(n);
    let mut potential_terms = Vec::new();
    for (i, body) in tree.bodies.iter().enumerate() {
        let pose = poses[i];
        let (r, p) = match body.parent {
            Some(par) => {
                let (rp, pp) = world[par];
                let r = mat_mul(g, &rp, &pose.r);
                let rpp = mat_vec(g, &rp, &pose.p);
                (r, add(g, &pp, &rpp))
            }
            None => (pose.r, pose.p),
        };
        world.push((r, p));
        let (m, c, _, massless) = inertial[i];
        if massless || m == g.zero() {
            continue;
        }
        let c = match built.changes.get(i) {
            Some(change) => {
                let rc = mat_vec(g, &change.r, &c);
                add(g, &rc, &change.p)
            }
            None => c,
        };
        let rc = mat_vec(g, &r, &c);
        let com = add(g, &p, &rc);
        let gc = dot(g, &gravity, &com);
        let u = g.mul(m, gc);
        potential_terms.push(g.neg(u));
    }
    model.potential = g.sum(potential_terms);

    let prismatic: Vec<bool> = tree
        .bodies
        .iter()
        .map(|b| !b.joint.kind.is_rotational())
        .collect();
    let bodies: Vec<spatial::BodyData> = tree
        .bodies
        .iter()
        .zip(&coupling)
        .map(|(b, &(k, _, _))| {
            let free = b.joint.mimic.is_none();
            spatial::BodyData {
                name: b.name.clone(),
                merged: b.frames.iter().map(|f| f.name.clone()).collect(),
                joint: b.joint.name.clone(),
                mass: b.inertia.mass,
                com: b.inertia.com,
                inertia: b.inertia.inertia,
                viscous: if free {
                    model.coordinates[k].viscous
                } else {
                    0.0
                },
                coulomb: if free {
                    model.coordinates[k].coulomb
                } else {
                    0.0
                },
                followers: if free {
                    followers[k].clone()
                } else {
                    Vec::new()
                },
                origin: (
                    snap_rotation(&b.joint.origin.rotation),
                    b.joint.origin.translation,
                ),
                axis: b.joint.axis.map(snap),
            }
        })
        .collect();
    let parent: Vec<Option<usize>> = tree.bodies.iter().map(|b| b.parent).collect();
    let free = tree.free_bodies();
    let tree_of = |b: BodyFrames, described: Option<Box<SpatialTree>>| SpatialTree {
        parent: parent.clone(),
        pose: b.poses,
        axis: b.axes,
        prismatic: prismatic.clone(),
        inertia: b.inertias,
        gravity: tree.gravity,
        bodies: bodies.clone(),
        described,
        coupling: coupling.iter().map(|&(k, a, _)| (k, a)).collect(),
        free: free.clone(),
    };
    let described = described.map(|d| Box::new(tree_of(d, None)));
    let spatial = tree_of(built, described);
    // M by composite inertias, in whichever frames need fewer operations.
    let build = |t: &SpatialTree, g: &mut Graph| t.mass_matrix(g);
    let own = spatial.leaner(g, build, |m| m.clone());
    let described = spatial
        .described
        .as_ref()
        .map(|d| d.leaner(g, build, |m| m.clone()));
    let mass = frames::cheaper(g, own, described, |m| m.clone());
    let mass = spatial.coordinate_matrix(g, &mass);
    let n = tree.dof();
    for b in 0..n {
        for a in 0..=b {
            model.set_mass(a, b, mass[a * n + b]);
        }
    }
    model.tree = Some(std::sync::Arc::new(spatial));
    model
}

// The rounded values of π and π/2 are the point: they are what descriptions write.
#[cfg(test)]
#[allow(clippy::approx_constant)]
mod tests {
    use super::snap_rotation;
    use crate::tree::{rpy_to_matrix, Mat3};

    fn entries(r: &Mat3) -> Vec<f64> {
        r.iter().flatten().copied().collect()
    }

    /// π/2 and π written with a dozen digits become exact right angles: every entry is 0
    /// or ±1 and moved by less than 1e-10.
    #[test]
    fn rounded_right_angles_of_a_dozen_digits_are_snapped() {
        for rpy in [
            [1.57079632679, 0.0, 0.0],
            [-1.57079632679, 3.14159265359, 0.0],
            [3.14159265359, 1.57079632679, 0.0],
            [1.5707963267948966, 2.1343e-17, -1.1102e-16],
        ] {
            let r = rpy_to_matrix(rpy);
            let s = snap_rotation(&r);
            for (a, b) in entries(&s).iter().zip(entries(&r)) {
                assert!(*a == 0.0 || a.abs() == 1.0, "{rpy:?}: {a}");
                assert!((a - b).abs() < 1e-10, "{rpy:?}: {a} from {b}");
            }
        }
    }

    /// A right angle rounded to four decimals with round-off in the other two angles (Kinova
    /// Gen3's `rpy="1.5708 9.2076E-28 -8.2157E-15"`): the round-off entries become 0, the
    /// rounded angle's sine and cosine stay as written, and the result is still a rotation.
    #[test]
    fn round_off_beside_a_rounded_right_angle_is_dropped() {
        for rpy in [
            [1.5708, 9.2076e-28, -8.2157e-15],
            [-1.5708, -5.5511e-17, 9.6396e-17],
            [3.1416, 2.7629e-18, -4.9305e-36],
        ] {
            let r = rpy_to_matrix(rpy);
            let s = snap_rotation(&r);
            let exact = rpy_to_matrix([rpy[0], 0.0, 0.0]);
            for (i, (a, b)) in entries(&s).iter().zip(entries(&r)).enumerate() {
                if b.abs() < 1e-12 {
                    assert_eq!(*a, 0.0, "{rpy:?}: entry {i} {b}");
                } else {
                    assert_eq!(*a, b, "{rpy:?}: entry {i}");
                }
                assert!((a - entries(&exact)[i]).abs() < 1e-14, "{rpy:?}: entry {i}");
            }
            assert!(super::is_rotation(&s), "{rpy:?}");
            assert_ne!(s, r, "{rpy:?}: nothing was dropped");
        }
    }

    /// Angles further than 1e-10 from a right angle are read as written, as every other
    /// reader of the file reads them: 3.141592654 (4.1e-10 from π), 1.5708 (3.7e-6 from
    /// π/2), 3.14159, a roll of 1e-9 inside a pitch, and a general rotation.
    #[test]
    fn other_angles_are_kept_as_written() {
        for rpy in [
            [3.141592654, 0.0, 0.0],
            [1.5708, 0.0, 0.0],
            [0.0, 3.14159, 0.0],
            [1e-9, 0.3, 0.0],
            [0.3, 0.2, 0.1],
        ] {
            let r = rpy_to_matrix(rpy);
            assert_eq!(snap_rotation(&r), r, "{rpy:?}");
        }
    }

    /// A twist about x by 1.5708 rad is applied before the joint's rotation; a right-angle
    /// origin, a general rotation and a joint axis off the coordinate axes keep the
    /// product.
    #[test]
    fn only_a_twist_about_a_coordinate_axis_is_factored() {
        let z = [0.0, 0.0, 1.0];
        for rpy in [
            [1.5708, 0.0, 0.0],
            [-1.5708, 0.0, 0.0],
            [3.1416, 0.0, 0.0],
            [0.0, 0.3, 0.0],
        ] {
            assert!(super::factored(&rpy_to_matrix(rpy), &z), "{rpy:?}");
        }
        assert!(super::factored(
            &rpy_to_matrix([0.0, 0.0, 0.2]),
            &[-1.0, 0.0, 0.0]
        ));
        // About the joint's own axis, the product is one rotation by q − 0.2.
        assert!(!super::factored(
            &rpy_to_matrix([0.2, 0.0, 0.0]),
            &[-1.0, 0.0, 0.0]
        ));
        let right = snap_rotation(&rpy_to_matrix([1.57079632679, 0.0, 3.14159265359]));
        assert!(!super::factored(&right, &z));
        assert!(!super::factored(&rpy_to_matrix([0.0; 3]), &z));
        assert!(!super::factored(&rpy_to_matrix([0.3, 0.2, 0.1]), &z));
        assert!(!super::factored(
            &rpy_to_matrix([1.5708, 0.0, 0.0]),
            &[0.6, 0.8, 0.0]
        ));
    }

    /// Three right angles rounded to four decimals: the entries of 1.35e-11, products of
    /// two cosines of 3.7e-6, are real and stay; only the round-off of 2.5e-17 goes.
    #[test]
    fn products_of_rounded_right_angles_are_kept() {
        let r = rpy_to_matrix([-1.5708, -1.5708, 1.5708]);
        let s = snap_rotation(&r);
        let mut kept = 0;
        for (a, b) in entries(&s).iter().zip(entries(&r)) {
            if b.abs() < 1e-12 {
                assert_eq!(*a, 0.0, "{b}");
            } else {
                assert_eq!(*a, b);
                kept += usize::from(b.abs() < 1e-10);
            }
        }
        assert_eq!(kept, 2, "{s:?}");
    }
}
