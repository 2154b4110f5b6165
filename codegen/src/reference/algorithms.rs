//! RNEA and CRBA (Featherstone 2008, tables 5.1 and 6.2).

use nalgebra::{DMatrix, Matrix3, Rotation3, Unit, Vector3, Vector6};

use super::spatial::{Force, Motion, Plucker, SpatialInertia};
use super::{check_len, ReferenceError};
use crate::tree::{JointKind, RigidBodyTree};

/// Per-body quantities that depend only on the model.
struct BodyModel {
    parent: Option<usize>,
    /// Joint-frame-from-parent transform `X_T`.
    x_tree: Plucker,
    kind: JointKind,
    axis: Vector3<f64>,
    inertia: SpatialInertia,
}

fn body_models(tree: &RigidBodyTree) -> Vec<BodyModel> {
    tree.bodies
        .iter()
        .map(|b| {
            let o = &b.joint.origin;
            let rot = Matrix3::from_fn(|r, c| o.rotation[r][c]);
            let inertia = SpatialInertia::from_com(
                b.inertia.mass,
                Vector3::from(b.inertia.com),
                Matrix3::from_fn(|r, c| b.inertia.inertia[r][c]),
            );
            BodyModel {
                parent: b.parent,
                x_tree: Plucker {
                    e: rot.transpose(),
                    r: Vector3::from(o.translation),
                },
                kind: b.joint.kind,
                axis: Vector3::from(b.joint.axis),
                inertia,
            }
        })
        .collect()
}

impl BodyModel {
    /// Motion subspace `S` (a single column).
    fn subspace(&self) -> Motion {
        match self.kind {
            JointKind::Prismatic => Motion {
                ang: Vector3::zeros(),
                lin: self.axis,
            },
            JointKind::Revolute | JointKind::Continuous => Motion {
                ang: self.axis,
                lin: Vector3::zeros(),
            },
        }
    }

    /// `ⁱX_λ(i) = X_J(q) X_T`.
    fn x_up(&self, q: f64) -> Plucker {
        let x_joint = match self.kind {
            JointKind::Prismatic => Plucker {
                e: Matrix3::identity(),
                r: self.axis * q,
            },
            JointKind::Revolute | JointKind::Continuous => {
                let rot = Rotation3::from_axis_angle(&Unit::new_normalize(self.axis), q);
                Plucker {
                    e: rot.into_inner().transpose(),
                    r: Vector3::zeros(),
                }
            }
        };
        x_joint.after(&self.x_tree)
    }
}

/// Inverse dynamics `τ = M(q) q̈ + C(q, q̇) q̇ + g(q)` by the RNEA.
pub fn rnea(
    tree: &RigidBodyTree,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<Vec<f64>, ReferenceError> {
    check_len(tree, "q", q)?;
    check_len(tree, "qd", qd)?;
    check_len(tree, "qdd", qdd)?;
    let models = body_models(tree);
    if !tree.has_mimic() {
        return Ok(rnea_with(&models, tree.gravity, q, qd, qdd));
    }
    // Over the bodies' joints, then onto the coordinates (mimic joints: τ_q = Gᵀ τ_x).
    let tau = rnea_with(
        &models,
        tree.gravity,
        &tree.joint_positions(q),
        &tree.joint_rates(qd),
        &tree.joint_rates(qdd),
    );
    Ok(tree.coordinate_forces(&tau))
}

/// The RNEA over given body models.
fn rnea_with(
    models: &[BodyModel],
    gravity: [f64; 3],
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Vec<f64> {
    let n = models.len();
    let g = Vector3::from(gravity);
    // The base accelerates upwards at −g instead of applying gravity to every body.
    let a_base = Motion {
        ang: Vector3::zeros(),
        lin: -g,
    };
    let mut x_up = Vec::with_capacity(n);
    let mut v: Vec<Motion> = Vec::with_capacity(n);
    let mut a: Vec<Motion> = Vec::with_capacity(n);
    let mut f: Vec<Force> = Vec::with_capacity(n);
    for (i, m) in models.iter().enumerate() {
        let x = m.x_up(q[i]);
        let s = m.subspace();
        let vj = s.scale(qd[i]);
        let (vp, ap) = match m.parent {
            Some(p) => (v[p], a[p]),
            None => (Motion::zero(), a_base),
        };
        let vi = x.apply_motion(&vp).add(&vj);
        let ai = x
            .apply_motion(&ap)
            .add(&s.scale(qdd[i]))
            .add(&vi.cross_motion(&vj));
        let iv = m.inertia.mul_motion(&vi);
        let fi = m.inertia.mul_motion(&ai).add(&vi.cross_force(&iv));
        x_up.push(x);
        v.push(vi);
        a.push(ai);
        f.push(fi);
    }
    let mut tau = vec![0.0; n];
    for i in (0..n).rev() {
        tau[i] = models[i].subspace().dot(&f[i]);
        if let Some(p) = models[i].parent {
            let back = x_up[i].transpose_apply_force(&f[i]);
            f[p] = f[p].add(&back);
        }
    }
    tau
}

/// The standard regressor by the RNEA applied once per standard parameter: column
/// `10 j + c` is the inverse dynamics with every body massless except body `j`, which has
/// the unit inertia of parameter `c` in the order [Ī_xx, Ī_xy, Ī_xz, Ī_yy, Ī_yz, Ī_zz,
/// m c_x, m c_y, m c_z, m] (inertia about the body frame's origin). No friction columns.
pub fn regressor(
    tree: &RigidBodyTree,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<DMatrix<f64>, ReferenceError> {
    check_len(tree, "q", q)?;
    check_len(tree, "qd", qd)?;
    check_len(tree, "qdd", qdd)?;
    let mut models = body_models(tree);
    let n = models.len();
    let zero = SpatialInertia {
        mass: 0.0,
        h: Vector3::zeros(),
        ibar: Matrix3::zeros(),
    };
    let (q, qd, qdd) = (
        &tree.joint_positions(q),
        &tree.joint_rates(qd),
        &tree.joint_rates(qdd),
    );
    let mut y = DMatrix::zeros(tree.dof(), 10 * n);
    for j in 0..n {
        for c in 0..10 {
            for (i, m) in models.iter_mut().enumerate() {
                m.inertia = if i == j { unit_inertia(c) } else { zero };
            }
            let col = rnea_with(&models, tree.gravity, q, qd, qdd);
            for (k, x) in tree.coordinate_forces(&col).into_iter().enumerate() {
                y[(k, 10 * j + c)] = x;
            }
        }
    }
    Ok(y)
}

/// The spatial inertia whose standard parameter `c` is 1 and the others 0.
fn unit_inertia(c: usize) -> SpatialInertia {
    let mut s = SpatialInertia {
        mass: 0.0,
        h: Vector3::zeros(),
        ibar: Matrix3::zeros(),
    };
    let pairs = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];
    match c {
        0..=5 => {
            let (a, b) = pairs[c];
            s.ibar[(a, b)] = 1.0;
            s.ibar[(b, a)] = 1.0;
        }
        6..=8 => s.h[c - 6] = 1.0,
        _ => s.mass = 1.0,
    }
    s
}

/// Gravity torques `g(q) = RNEA(q, 0, 0)`.
pub fn gravity_vector(tree: &RigidBodyTree, q: &[f64]) -> Result<Vec<f64>, ReferenceError> {
    let zero = vec![0.0; tree.dof()];
    rnea(tree, q, &zero, &zero)
}

/// Velocity-product torques `C(q, q̇) q̇ = RNEA(q, q̇, 0) − g(q)`.
pub fn coriolis_vector(
    tree: &RigidBodyTree,
    q: &[f64],
    qd: &[f64],
) -> Result<Vec<f64>, ReferenceError> {
    let zero = vec![0.0; tree.dof()];
    let with_velocity = rnea(tree, q, qd, &zero)?;
    let g = gravity_vector(tree, q)?;
    Ok(with_velocity.iter().zip(&g).map(|(a, b)| a - b).collect())
}

/// Joint-space inertia matrix `M(q)` by the CRBA (with mimic joints, Gᵀ M_x G).
pub fn crba(tree: &RigidBodyTree, q: &[f64]) -> Result<DMatrix<f64>, ReferenceError> {
    check_len(tree, "q", q)?;
    let coupled = tree.has_mimic();
    let joints;
    let q = if coupled {
        joints = tree.joint_positions(q);
        &joints
    } else {
        q
    };
    let models = body_models(tree);
    let n = models.len();
    let x_up: Vec<Plucker> = models
        .iter()
        .enumerate()
        .map(|(i, m)| m.x_up(q[i]))
        .collect();
    let xm: Vec<_> = x_up.iter().map(Plucker::to_matrix).collect();
    let mut composite: Vec<_> = models.iter().map(|m| m.inertia.to_matrix()).collect();
    for i in (0..n).rev() {
        if let Some(p) = models[i].parent {
            let add = xm[i].transpose() * composite[i] * xm[i];
            composite[p] += add;
        }
    }
    let mut mass = DMatrix::zeros(n, n);
    for i in 0..n {
        let s: Vector6<f64> = models[i].subspace().to_vector();
        let mut force = composite[i] * s;
        mass[(i, i)] = s.dot(&force);
        let mut j = i;
        while let Some(p) = models[j].parent {
            force = xm[j].transpose() * force;
            j = p;
            let sj = models[j].subspace().to_vector();
            let value = sj.dot(&force);
            mass[(i, j)] = value;
            mass[(j, i)] = value;
        }
    }
    if !coupled {
        return Ok(mass);
    }
    let coupling = tree.coupling();
    let mut reduced = DMatrix::zeros(tree.dof(), tree.dof());
    for (i, &(k, a, _)) in coupling.iter().enumerate() {
        for (j, &(l, b, _)) in coupling.iter().enumerate() {
            reduced[(k, l)] += a * b * mass[(i, j)];
        }
    }
    Ok(reduced)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tree::{Body, Inertia, Joint, Transform};

    fn pendulum(axis: [f64; 3]) -> RigidBodyTree {
        RigidBodyTree::new(
            "p".into(),
            vec![Body {
                name: "l".into(),
                parent: None,
                joint: Joint {
                    name: "j".into(),
                    kind: JointKind::Continuous,
                    axis,
                    origin: Transform::IDENTITY,
                    limits: None,
                    damping: 0.0,
                    friction: 0.0,
                    mimic: None,
                },
                inertia: Inertia::from_components(2.0, [0.0, 0.0, -0.5], [0.0; 6]),
                frames: vec![],
            }],
            [0.0, 0.0, -9.81],
        )
        .unwrap()
    }

    #[test]
    fn point_pendulum() {
        let t = pendulum([1.0, 0.0, 0.0]);
        let q = [0.4];
        let m = crba(&t, &q).unwrap();
        assert!((m[(0, 0)] - 2.0 * 0.25).abs() < 1e-12);
        let g = gravity_vector(&t, &q).unwrap();
        assert!((g[0] - 2.0 * 9.81 * 0.5 * 0.4f64.sin()).abs() < 1e-12);
    }

    #[test]
    fn wrong_length_is_an_error() {
        let t = pendulum([1.0, 0.0, 0.0]);
        assert!(crba(&t, &[0.0, 1.0]).is_err());
        assert!(rnea(&t, &[0.0], &[], &[0.0]).is_err());
    }
}
