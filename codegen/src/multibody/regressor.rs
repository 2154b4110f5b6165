//! Standard parameters of a kinematic tree and the dynamics as linear forms in them.
//!
//! Body j's wrench I_j A_j + B_j(V_j) W_j is linear in its ten standard parameters
//! π_j = [Ī_xx, Ī_xy, Ī_xz, Ī_yy, Ī_yz, Ī_zz, m c_x, m c_y, m c_z, m] (inertia about the
//! body frame's origin, first moment, mass, all in the body frame), so its coefficient
//! A_jc is the wrench of the unit inertia of parameter c. Joint k of an ancestor (or j
//! itself) feels S_kᵀ ᵏX_j* f_j = ξ_kjᵀ f_j with ξ_kj = ʲX_k S_k the joint axis carried into
//! body j's frame, so the regressor entry is Y_k,(j,c) = ξ_kjᵀ A_jc: one forward pass of
//! motions, one of axes, and a dot product per entry, without carrying parameter forces
//! up the tree.

use super::frames::{cheaper, runtime_arithmetic};
use super::spatial::{SpatialInertia, SpatialTree, Sv};
use crate::expr::{Graph, NodeId, VarId};
use crate::model::{
    LinearForm, Model, StandardForms, StandardParameter, TreeMechanics, TreeRequest,
};

/// Names of the ten inertial parameters of a body, in the order of the reduction.
const INERTIAL: [&str; 10] = ["xx", "xy", "xz", "yy", "yz", "zz", "mx", "my", "mz", "m"];

/// The unit spatial inertia of inertial parameter `c` (index into [`INERTIAL`]).
fn unit_inertia(g: &Graph, c: usize) -> SpatialInertia {
    let (z, one) = (g.zero(), g.one());
    let mut inr = SpatialInertia {
        m: z,
        h: [z; 3],
        ibar: [[z; 3]; 3],
        zero: false,
    };
    let sym = |inr: &mut SpatialInertia, a: usize, b: usize| {
        inr.ibar[a][b] = one;
        inr.ibar[b][a] = one;
    };
    match c {
        0 => sym(&mut inr, 0, 0),
        1 => sym(&mut inr, 0, 1),
        2 => sym(&mut inr, 0, 2),
        3 => sym(&mut inr, 1, 1),
        4 => sym(&mut inr, 1, 2),
        5 => sym(&mut inr, 2, 2),
        6..=8 => inr.h[c - 6] = one,
        _ => inr.m = one,
    }
    inr
}

fn dot(g: &mut Graph, a: &Sv, b: &Sv) -> NodeId {
    let terms: Vec<NodeId> = (0..3)
        .flat_map(|r| [(a.w[r], b.w[r]), (a.l[r], b.l[r])])
        .map(|(x, y)| g.mul(x, y))
        .collect();
    g.sum(terms)
}

impl SpatialTree {
    /// The linear form of the wrenches of the motion [`SpatialTree::kinematics`] gives
    /// for the joint rates `[q̇, v, a]` (with gravity), in the coordinates.
    fn motion_form(
        &self,
        g: &mut Graph,
        [qd, v, a]: [&[NodeId]; 3],
        unknown: &[bool],
        columns: &[(usize, usize)],
    ) -> LinearForm {
        let xi = self.carried_axes(g);
        let motion = self.kinematics(g, qd, v, a, true);
        let form = self.inertial_form(g, &xi, &motion, unknown, columns);
        self.coordinate_form(g, form)
    }

    /// ξ_kj for every k and every j in the subtree of k (`None` elsewhere).
    fn carried_axes(&self, g: &mut Graph) -> Vec<Vec<Option<Sv>>> {
        let n = self.parent.len();
        let one = g.one();
        let mut xi: Vec<Vec<Option<Sv>>> = vec![vec![None; n]; n];
        for (k, row) in xi.iter_mut().enumerate() {
            row[k] = Some(Sv::joint(g, &self.axis[k], self.prismatic[k], one));
            for j in k + 1..n {
                if let Some(p) = self.parent[j] {
                    if let Some(x) = row[p] {
                        row[j] = Some(self.pose[j].motion_to_body(g, &x));
                    }
                }
            }
        }
        xi
    }

    /// Forms for one motion: per output k, the coefficient of every standard parameter
    /// (inertial ones only; friction is added by the caller) and the nominal part from the
    /// known bodies.
    fn inertial_form(
        &self,
        g: &mut Graph,
        xi: &[Vec<Option<Sv>>],
        motion: &[[Sv; 3]],
        unknown: &[bool],
        columns: &[(usize, usize)],
    ) -> LinearForm {
        let n = self.parent.len();
        let zero = g.zero();
        // A_jc for the unknown bodies, the actual wrench for the known ones.
        let mut unit_force: Vec<Vec<Sv>> = vec![Vec::new(); n];
        let mut known_force: Vec<Option<Sv>> = vec![None; n];
        for j in 0..n {
            if unknown[j] {
                unit_force[j] = (0..10)
                    .map(|c| SpatialTree::body_force(g, &unit_inertia(g, c), &motion[j]))
                    .collect();
            } else if !self.inertia[j].zero {
                known_force[j] = Some(SpatialTree::body_force(g, &self.inertia[j], &motion[j]));
            }
        }
        let mut coeffs = vec![vec![zero; columns.len()]; n];
        let mut nominal = vec![zero; n];
        for k in 0..n {
            for (s, &(j, c)) in columns.iter().enumerate() {
                if c >= 10 {
                    continue;
                }
                if let Some(x) = xi[k][j] {
                    coeffs[k][s] = dot(g, &x, &unit_force[j][c]);
                }
            }
            let mut terms = Vec::new();
            for j in k..n {
                if let (Some(x), Some(f)) = (xi[k][j], known_force[j]) {
                    terms.push(dot(g, &x, &f));
                }
            }
            nominal[k] = g.sum(terms);
        }
        LinearForm { nominal, coeffs }
    }
}

/// Each function is built in the body frames of the tree and, when those were chosen by
/// the generator, in the description's frames too; the one with fewer run-time operations
/// is kept (joint-space results do not depend on the frames).
impl TreeMechanics for SpatialTree {
    fn coriolis_columns(&self, g: &mut Graph, qd: &[NodeId]) -> Vec<Vec<NodeId>> {
        let xd = self.joint_rates(g, qd);
        let build = |t: &SpatialTree, g: &mut Graph| {
            let columns = SpatialTree::coriolis_columns(t, g, &xd);
            t.coordinate_columns(g, columns)
        };
        let own = self.leaner(g, build, |c| c.concat());
        let described = self
            .described
            .as_ref()
            .map(|d| d.leaner(g, build, |c| c.concat()));
        cheaper(g, own, described, |c| c.concat())
    }

    fn rnea(
        &self,
        g: &mut Graph,
        qd: &[NodeId],
        v: &[NodeId],
        a: &[NodeId],
        with_gravity: bool,
    ) -> Vec<NodeId> {
        let (qd, v, a) = (
            self.joint_rates(g, qd),
            self.joint_rates(g, v),
            self.joint_rates(g, a),
        );
        let build =
            |t: &SpatialTree, g: &mut Graph| SpatialTree::rnea(t, g, &qd, &v, &a, with_gravity);
        let own = self.leaner(g, build, |t| t.clone());
        let described = self
            .described
            .as_ref()
            .map(|d| d.leaner(g, build, |t| t.clone()));
        let tau = cheaper(g, own, described, |t| t.clone());
        self.coordinate_forces(g, &tau)
    }

    fn rnea_ordinary(
        &self,
        g: &mut Graph,
        qd: &[NodeId],
        a: &[NodeId],
        beside: &[NodeId],
    ) -> Vec<NodeId> {
        let (qd, a) = (self.joint_rates(g, qd), self.joint_rates(g, a));
        let build = |t: &SpatialTree, g: &mut Graph| SpatialTree::rnea_ordinary(t, g, &qd, &a);
        let with = |t: &Vec<NodeId>| [t.as_slice(), beside].concat();
        let own = self.leaner(g, build, with);
        let described = self.described.as_ref().map(|d| d.leaner(g, build, with));
        let tau = cheaper(g, own, described, with);
        self.coordinate_forces(g, &tau)
    }

    fn gravity(&self, g: &mut Graph, from_potential: Vec<NodeId>) -> Vec<NodeId> {
        let zeros = vec![g.zero(); self.coordinates()];
        let newton_euler = TreeMechanics::rnea(self, g, &zeros, &zeros, &zeros, true);
        // Factored rotations trade operations for arithmetic; where the pass may use them,
        // the two are compared by the arithmetic they leave.
        let factorable = self.factorable()
            || self
                .described
                .as_deref()
                .is_some_and(SpatialTree::factorable);
        if !factorable {
            return cheaper(g, newton_euler, Some(from_potential), |t| t.clone());
        }
        if runtime_arithmetic(g, &from_potential) <= runtime_arithmetic(g, &newton_euler) {
            from_potential
        } else {
            newton_euler
        }
    }

    fn floor_bodies(&self) -> Vec<crate::model::FloorBody> {
        (0..self.parent.len())
            .map(|i| {
                let b = &self.bodies[i];
                let (k, _) = self.coupling[i];
                crate::model::FloorBody {
                    parent: self.parent[i],
                    coordinate: (self.free[k] == i).then_some(k),
                    prismatic: self.prismatic[i],
                    mass: b.mass,
                    com: b.com,
                    inertia: b.inertia,
                    rotation: b.origin.0,
                    translation: b.origin.1,
                    axis: b.axis,
                }
            })
            .collect()
    }

    fn articulated(
        &self,
        g: &mut Graph,
        qd: &[NodeId],
        u: &[NodeId],
    ) -> Option<(Vec<NodeId>, Vec<NodeId>)> {
        if self.is_coupled() {
            return None;
        }
        let build = |t: &SpatialTree, g: &mut Graph| SpatialTree::articulated(t, g, qd, u);
        let nodes = |(x, p): &(Vec<NodeId>, Vec<NodeId>)| [x.as_slice(), p].concat();
        let own = self.leaner(g, build, nodes);
        let described = self.described.as_ref().map(|d| d.leaner(g, build, nodes));
        Some(cheaper(g, own, described, nodes))
    }

    fn standard_forms(
        &self,
        model: &mut Model,
        request: &TreeRequest,
    ) -> Result<(Vec<String>, StandardForms), String> {
        if let Some(described) = &self.described {
            return described.standard_forms(model, request);
        }
        let n = self.parent.len();
        let mut unknown = vec![request.unknown.is_none(); n];
        if let Some(names) = &request.unknown {
            for name in names {
                let found = self
                    .bodies
                    .iter()
                    .position(|b| b.name == *name || b.merged.contains(name));
                match found {
                    Some(j) => unknown[j] = true,
                    None => {
                        return Err(format!(
                            "`{name}` is not a moving link of the tree (links: {})",
                            self.bodies
                                .iter()
                                .map(|b| b.name.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ))
                    }
                }
            }
        }
        // Standard parameters: (body, index) with 10 = viscous, 11 = Coulomb friction.
        let mut columns = Vec::new();
        let mut standard = Vec::new();
        for (j, b) in self.bodies.iter().enumerate() {
            if !unknown[j] {
                continue;
            }
            let (m, c, ic) = (b.mass, b.com, b.inertia);
            let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
            let ibar = |a: usize, d: usize| {
                let shift = if a == d {
                    cc - c[a] * c[d]
                } else {
                    -c[a] * c[d]
                };
                ic[a][d] + m * shift
            };
            let l = &b.name;
            let axes = ["x", "y", "z"];
            let ixx = |a: usize, d: usize| {
                let (p, r) = (axes[a], axes[d]);
                if a == d {
                    let (o1, o2) = (axes[(a + 1) % 3], axes[(a + 2) % 3]);
                    format!("{l}.i{p}{p} + {l}.mass*({l}.com_{o1}^2 + {l}.com_{o2}^2)")
                } else {
                    format!("{l}.i{p}{r} - {l}.mass*{l}.com_{p}*{l}.com_{r}")
                }
            };
            let entries: [(String, f64); 10] = [
                (ixx(0, 0), ibar(0, 0)),
                (ixx(0, 1), ibar(0, 1)),
                (ixx(0, 2), ibar(0, 2)),
                (ixx(1, 1), ibar(1, 1)),
                (ixx(1, 2), ibar(1, 2)),
                (ixx(2, 2), ibar(2, 2)),
                (format!("{l}.mass*{l}.com_x"), m * c[0]),
                (format!("{l}.mass*{l}.com_y"), m * c[1]),
                (format!("{l}.mass*{l}.com_z"), m * c[2]),
                (format!("{l}.mass"), m),
            ];
            for (c, (formula, value)) in entries.into_iter().enumerate() {
                columns.push((j, c));
                standard.push(StandardParameter {
                    name: format!("{l}_{}", INERTIAL[c]),
                    formula,
                    value,
                });
            }
            for (c, value, what) in [(10, b.viscous, "fv"), (11, b.coulomb, "fc")] {
                if value != 0.0 {
                    columns.push((j, c));
                    let joint = &b.joint;
                    let field = if c == 10 { "damping" } else { "friction" };
                    // A mimic joint's friction acts on this coordinate (see `coupling`).
                    let mut formula = format!("{joint}.{field}");
                    for (f, a) in &b.followers {
                        let k = if c == 10 { a * a } else { a.abs() };
                        formula.push_str(&format!(" + {k}*{f}.{field}"));
                    }
                    standard.push(StandardParameter {
                        name: format!("{joint}_{what}"),
                        formula,
                        value,
                    });
                }
            }
        }
        let (viscous, coulomb) = (model.viscous.clone(), model.coulomb.clone());
        let g = &mut model.graph;
        let nodes = |g: &Graph, vars: &[VarId]| -> Vec<NodeId> {
            vars.iter().map(|&v| g.var_node(v)).collect()
        };
        let (qd, v, a) = (
            nodes(g, &request.qd),
            nodes(g, &request.v),
            nodes(g, &request.a),
        );
        let (qdd, sgn) = (nodes(g, &request.qdd), nodes(g, &request.sgn));
        let (xd, xv, xa, xdd) = (
            self.joint_rates(g, &qd),
            self.joint_rates(g, &v),
            self.joint_rates(g, &a),
            self.joint_rates(g, &qdd),
        );
        let zeros = vec![g.zero(); n];
        let all = |f: &LinearForm| -> Vec<NodeId> {
            f.nominal
                .iter()
                .chain(f.coeffs.iter().flatten())
                .copied()
                .collect()
        };
        let (u, c) = (&unknown, &columns);
        let phi = self.leaner(g, |t, g| t.motion_form(g, [&xd, &xv, &xa], u, c), all);
        let mut y = self.leaner(g, |t, g| t.motion_form(g, [&xd, &xd, &xdd], u, c), all);
        let gravity = self.leaner(g, |t, g| t.motion_form(g, [&zeros; 3], u, c), all);
        // Friction: the coefficient of coordinate k's own parameters is q̇_k or sign(q̇_k);
        // the friction of coordinates whose body is known is nominal.
        let r = self.coordinates();
        let mut friction = LinearForm {
            nominal: vec![g.zero(); r],
            coeffs: vec![vec![g.zero(); columns.len()]; r],
        };
        for (s, &(j, c)) in columns.iter().enumerate() {
            if c >= 10 {
                let k = self.coupling[j].0;
                friction.coeffs[k][s] = if c == 10 { qd[k] } else { sgn[k] };
            }
        }
        for (j, &(k, _)) in self.coupling.iter().enumerate() {
            if !unknown[j] && self.free[k] == j {
                let fv = g.mul(viscous[k], qd[k]);
                let fc = g.mul(coulomb[k], sgn[k]);
                friction.nominal[k] = g.add(fv, fc);
            }
        }
        for k in 0..r {
            y.nominal[k] = g.add(y.nominal[k], friction.nominal[k]);
            for s in 0..columns.len() {
                y.coeffs[k][s] = g.add(y.coeffs[k][s], friction.coeffs[k][s]);
            }
        }
        let names = self
            .bodies
            .iter()
            .zip(&unknown)
            .filter(|(_, &u)| u)
            .map(|(b, _)| b.name.clone())
            .collect();
        Ok((
            names,
            StandardForms {
                standard,
                phi,
                y,
                gravity,
                friction,
            },
        ))
    }
}
