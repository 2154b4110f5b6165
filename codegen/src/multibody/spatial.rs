//! Symbolic spatial algebra in body coordinates and a recursive Newton–Euler pass that
//! evaluates τ = M(q) a + C(q, q̇) v + g(q) with the Christoffel-consistent C.
//!
//! With body velocities V = J q̇, reference velocities W = J v and the constant spatial
//! inertia I of each body in its own frame, the Christoffel C is
//! C = Σ Jᵀ (I J̇ + B(V) J) with B(V) = ½[V×* I + I V× + (· ×* I V)]: B is skew-symmetric,
//! so C + Cᵀ = Ṁ, and the ½-weights make C(q, x) y = C(q, y) x — the two properties that
//! single out the Christoffel factorisation. For v = q̇ the pass is the ordinary RNEA.

use super::{add, cross, mat_t_vec, mat_vec, M3, V3};
use crate::expr::{Graph, NodeId};

/// A spatial motion or force vector: angular (or moment) part, linear (or force) part.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sv {
    pub w: V3,
    pub l: V3,
}

impl Sv {
    pub fn zero(g: &Graph) -> Sv {
        let z = g.zero();
        Sv {
            w: [z; 3],
            l: [z; 3],
        }
    }
    pub fn add(self, g: &mut Graph, o: &Sv) -> Sv {
        Sv {
            w: add(g, &self.w, &o.w),
            l: add(g, &self.l, &o.l),
        }
    }
    /// `S · x` for a joint axis: revolute `[axis·x; 0]`, prismatic `[0; axis·x]`.
    pub fn joint(g: &mut Graph, axis: &[f64; 3], prismatic: bool, x: NodeId) -> Sv {
        let z = g.zero();
        let ax = [
            g.scale(axis[0], x),
            g.scale(axis[1], x),
            g.scale(axis[2], x),
        ];
        if prismatic {
            Sv { w: [z; 3], l: ax }
        } else {
            Sv { w: ax, l: [z; 3] }
        }
    }
    /// `Sᵀ · f`.
    pub fn joint_dot(&self, g: &mut Graph, axis: &[f64; 3], prismatic: bool) -> NodeId {
        let part = if prismatic { &self.l } else { &self.w };
        g.sum_scaled(
            0.0,
            &[(part[0], axis[0]), (part[1], axis[1]), (part[2], axis[2])],
        )
    }
    /// Motion cross motion: `[ω; v] × [ω₂; v₂] = [ω×ω₂; ω×v₂ + v×ω₂]`.
    pub fn cross_motion(&self, g: &mut Graph, o: &Sv) -> Sv {
        let w = cross(g, &self.w, &o.w);
        let a = cross(g, &self.w, &o.l);
        let b = cross(g, &self.l, &o.w);
        Sv {
            w,
            l: add(g, &a, &b),
        }
    }
    /// Motion cross force: `[ω; v] ×* [n; f] = [ω×n + v×f; ω×f]`.
    pub fn cross_force(&self, g: &mut Graph, f: &Sv) -> Sv {
        let a = cross(g, &self.w, &f.w);
        let b = cross(g, &self.l, &f.l);
        let l = cross(g, &self.w, &f.l);
        Sv {
            w: add(g, &a, &b),
            l,
        }
    }
}

/// Pose of a body frame in its parent's frame: `x_parent = R x_body + p`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pose {
    pub r: M3,
    pub p: V3,
}

impl Pose {
    /// A parent-frame motion vector in body coordinates: `[Rᵀω; Rᵀ(v + ω × p)]`.
    pub fn motion_to_body(&self, g: &mut Graph, m: &Sv) -> Sv {
        let w = mat_t_vec(g, &self.r, &m.w);
        let wp = cross(g, &m.w, &self.p);
        let vp = add(g, &m.l, &wp);
        Sv {
            w,
            l: mat_t_vec(g, &self.r, &vp),
        }
    }
    /// A body-frame force in parent coordinates: `[R n + p × R f; R f]`.
    pub fn force_to_parent(&self, g: &mut Graph, f: &Sv) -> Sv {
        let rf = mat_vec(g, &self.r, &f.l);
        let rn = mat_vec(g, &self.r, &f.w);
        let pf = cross(g, &self.p, &rf);
        Sv {
            w: add(g, &rn, &pf),
            l: rf,
        }
    }
}

/// Spatial inertia in the body frame: mass `m`, first moment `h = m c`, rotational inertia
/// `Ī` about the frame origin.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SpatialInertia {
    pub m: NodeId,
    pub h: V3,
    pub ibar: M3,
    pub zero: bool,
}

impl SpatialInertia {
    /// `I · [ω; v] = [Ī ω + h × v; m v − h × ω]`.
    pub fn apply(&self, g: &mut Graph, x: &Sv) -> Sv {
        if self.zero {
            return Sv::zero(g);
        }
        let iw = mat_vec(g, &self.ibar, &x.w);
        let hv = cross(g, &self.h, &x.l);
        let hw = cross(g, &self.h, &x.w);
        let mv = [
            g.mul(self.m, x.l[0]),
            g.mul(self.m, x.l[1]),
            g.mul(self.m, x.l[2]),
        ];
        Sv {
            w: add(g, &iw, &hv),
            l: [
                g.sub(mv[0], hw[0]),
                g.sub(mv[1], hw[1]),
                g.sub(mv[2], hw[2]),
            ],
        }
    }
}

/// The symbolic tree the Newton–Euler passes run over.
#[derive(Clone, Debug)]
pub struct SpatialTree {
    pub(crate) parent: Vec<Option<usize>>,
    pub(crate) pose: Vec<Pose>,
    pub(crate) axis: Vec<[f64; 3]>,
    pub(crate) prismatic: Vec<bool>,
    pub(crate) inertia: Vec<SpatialInertia>,
    /// Gravity acceleration in base coordinates.
    pub(crate) gravity: [f64; 3],
    /// What the description says of each body, for its standard parameters.
    pub(crate) bodies: Vec<BodyData>,
}

/// A body's description data: names, inertia about its centre of mass and joint friction.
#[derive(Clone, Debug)]
pub(crate) struct BodyData {
    /// Link name.
    pub name: String,
    /// Names of the links merged into it by fixed joints.
    pub merged: Vec<String>,
    /// Joint name.
    pub joint: String,
    /// Mass.
    pub mass: f64,
    /// Centre of mass in the body frame.
    pub com: [f64; 3],
    /// Inertia tensor about the centre of mass, in the body frame.
    pub inertia: [[f64; 3]; 3],
    /// Viscous friction of the joint.
    pub viscous: f64,
    /// Coulomb friction of the joint.
    pub coulomb: f64,
}

impl SpatialTree {
    /// The forward pass: every body's velocity V = J q̇, reference velocity W = J v and
    /// acceleration A = J a + J̇(q̇) v (minus gravity when `with_gravity`), in body
    /// coordinates.
    pub(crate) fn kinematics(
        &self,
        g: &mut Graph,
        qd: &[NodeId],
        v: &[NodeId],
        a: &[NodeId],
        with_gravity: bool,
    ) -> Vec<[Sv; 3]> {
        let n = self.parent.len();
        let zero = Sv::zero(g);
        let base_acc = if with_gravity {
            let l = [
                g.constant(-self.gravity[0]),
                g.constant(-self.gravity[1]),
                g.constant(-self.gravity[2]),
            ];
            Sv { w: zero.w, l }
        } else {
            zero
        };
        let mut out: Vec<[Sv; 3]> = Vec::with_capacity(n);
        for i in 0..n {
            let [vp, wp, ap] = match self.parent[i] {
                Some(p) => out[p],
                None => [zero, zero, base_acc],
            };
            let pose = &self.pose[i];
            let (ax, pr) = (&self.axis[i], self.prismatic[i]);
            let sqd = Sv::joint(g, ax, pr, qd[i]);
            let sv = Sv::joint(g, ax, pr, v[i]);
            let sa = Sv::joint(g, ax, pr, a[i]);
            let vi = pose.motion_to_body(g, &vp).add(g, &sqd);
            let wi = pose.motion_to_body(g, &wp).add(g, &sv);
            let coriolis_acc = wi.cross_motion(g, &sqd);
            let ai = pose
                .motion_to_body(g, &ap)
                .add(g, &sa)
                .add(g, &coriolis_acc);
            out.push([vi, wi, ai]);
        }
        out
    }

    /// The wrench a body of inertia `inr` needs for the motion `[V, W, A]` of
    /// [`SpatialTree::kinematics`]: I A + B(V) W with the Christoffel-consistent B.
    pub(crate) fn body_force(g: &mut Graph, inr: &SpatialInertia, motion: &[Sv; 3]) -> Sv {
        let [vi, wi, ai] = motion;
        if inr.zero {
            return Sv::zero(g);
        }
        let ia = inr.apply(g, ai);
        let iw = inr.apply(g, wi);
        let iv = inr.apply(g, vi);
        let vxw = vi.cross_motion(g, wi);
        let t1 = vi.cross_force(g, &iw);
        let t2 = inr.apply(g, &vxw);
        let t3 = wi.cross_force(g, &iv);
        let sum = t1.add(g, &t2).add(g, &t3);
        let half = Sv {
            w: sum.w.map(|x| g.scale(0.5, x)),
            l: sum.l.map(|x| g.scale(0.5, x)),
        };
        ia.add(g, &half)
    }

    /// τ = M(q) a + C(q, q̇) v (+ g(q) when `with_gravity`), all arguments graph nodes
    /// (constants allowed: zero and unit vectors make the pass sparse).
    pub fn rnea(
        &self,
        g: &mut Graph,
        qd: &[NodeId],
        v: &[NodeId],
        a: &[NodeId],
        with_gravity: bool,
    ) -> Vec<NodeId> {
        let n = self.parent.len();
        let motion = self.kinematics(g, qd, v, a, with_gravity);
        let mut force: Vec<Sv> = (0..n)
            .map(|i| Self::body_force(g, &self.inertia[i], &motion[i]))
            .collect();
        let mut tau = vec![g.zero(); n];
        for i in (0..n).rev() {
            tau[i] = force[i].joint_dot(g, &self.axis[i], self.prismatic[i]);
            if let Some(p) = self.parent[i] {
                let fp = self.pose[i].force_to_parent(g, &force[i]);
                force[p] = force[p].add(g, &fp);
            }
        }
        tau
    }

    /// The columns of C(q, q̇): column j is the pass with reference velocity e_j and no
    /// acceleration or gravity. The body velocities V and the velocity-product operators
    /// B(V) (explicit 6×6 matrices) are built once and shared by all columns.
    pub fn coriolis_columns(&self, g: &mut Graph, qd: &[NodeId]) -> Vec<Vec<NodeId>> {
        let n = self.parent.len();
        let zero = Sv::zero(g);
        // Body velocities and B(V) as 6×6 matrices (columns = images of unit vectors).
        let mut vel: Vec<Sv> = Vec::with_capacity(n);
        let mut bmat: Vec<Option<[Sv; 6]>> = Vec::with_capacity(n);
        for (i, &qdi) in qd.iter().enumerate().take(n) {
            let vp = self.parent[i].map_or(zero, |p| vel[p]);
            let sqd = Sv::joint(g, &self.axis[i], self.prismatic[i], qdi);
            let vi = self.pose[i].motion_to_body(g, &vp).add(g, &sqd);
            vel.push(vi);
            let inr = self.inertia[i];
            if inr.zero {
                bmat.push(None);
                continue;
            }
            let iv = inr.apply(g, &vi);
            let mut cols = [zero; 6];
            for (k, col) in cols.iter_mut().enumerate() {
                let mut e = zero;
                let one = g.one();
                if k < 3 {
                    e.w[k] = one;
                } else {
                    e.l[k - 3] = one;
                }
                let ie = inr.apply(g, &e);
                let vxe = vi.cross_motion(g, &e);
                let t1 = vi.cross_force(g, &ie);
                let t2 = inr.apply(g, &vxe);
                let t3 = e.cross_force(g, &iv);
                let sum = t1.add(g, &t2).add(g, &t3);
                *col = Sv {
                    w: sum.w.map(|x| g.scale(0.5, x)),
                    l: sum.l.map(|x| g.scale(0.5, x)),
                };
            }
            bmat.push(Some(cols));
        }
        let apply_b = |g: &mut Graph, b: &[Sv; 6], w: &Sv| -> Sv {
            let x = [w.w[0], w.w[1], w.w[2], w.l[0], w.l[1], w.l[2]];
            let mut out = [g.zero(); 6];
            for (r, o) in out.iter_mut().enumerate() {
                let terms: Vec<NodeId> = (0..6)
                    .map(|k| {
                        let e = if r < 3 { b[k].w[r] } else { b[k].l[r - 3] };
                        g.mul(e, x[k])
                    })
                    .collect();
                *o = g.sum(terms);
            }
            Sv {
                w: [out[0], out[1], out[2]],
                l: [out[3], out[4], out[5]],
            }
        };
        // Forward passes: in pass j only the subtree of j moves with reference velocity e_j;
        // its reference velocity in body b is s_bj, column j of b's body Jacobian.
        let mut jac: Vec<Vec<Option<Sv>>> = Vec::with_capacity(n);
        let mut forces: Vec<Vec<Sv>> = Vec::with_capacity(n);
        for j in 0..n {
            let mut rvel: Vec<Option<Sv>> = vec![None; n];
            let mut acc: Vec<Option<Sv>> = vec![None; n];
            let mut force: Vec<Sv> = vec![zero; n];
            for i in j..n {
                let (wp, ap) = if i == j {
                    (zero, zero)
                } else {
                    match self.parent[i] {
                        Some(p) if rvel[p].is_some() => {
                            (rvel[p].unwrap_or(zero), acc[p].unwrap_or(zero))
                        }
                        _ => continue,
                    }
                };
                let one = g.one();
                let (ax, pr) = (&self.axis[i], self.prismatic[i]);
                let wi = if i == j {
                    Sv::joint(g, ax, pr, one)
                } else {
                    self.pose[i].motion_to_body(g, &wp)
                };
                let sqd = Sv::joint(g, ax, pr, qd[i]);
                let cor = wi.cross_motion(g, &sqd);
                let ai = if i == j {
                    cor
                } else {
                    self.pose[i].motion_to_body(g, &ap).add(g, &cor)
                };
                if let Some(b) = &bmat[i] {
                    let ia = self.inertia[i].apply(g, &ai);
                    let bw = apply_b(g, b, &wi);
                    force[i] = ia.add(g, &bw);
                }
                rvel[i] = Some(wi);
                acc[i] = Some(ai);
            }
            jac.push(rvel);
            forces.push(force);
        }
        // Backward: accumulate each pass's forces within the subtree of j only. For k in the
        // subtree, C_kj = S_kᵀ f_k; for an ancestor k of j, the force at k is the force at j
        // carried up, and S_kᵀ (ᵏX_j* f_j) = s_jkᵀ f_j with s_jk = ʲX_k S_k from pass k.
        let mut columns = Vec::with_capacity(n);
        for j in 0..n {
            let force = &mut forces[j];
            let mut col = vec![g.zero(); n];
            for i in (j..n).rev() {
                if jac[j][i].is_none() {
                    continue;
                }
                col[i] = force[i].joint_dot(g, &self.axis[i], self.prismatic[i]);
                if i != j {
                    if let Some(p) = self.parent[i] {
                        let fp = self.pose[i].force_to_parent(g, &force[i]);
                        force[p] = force[p].add(g, &fp);
                    }
                }
            }
            let fj = force[j];
            let mut k = self.parent[j];
            while let Some(a) = k {
                let s = jac[a][j].unwrap_or(zero);
                let terms: Vec<NodeId> = (0..3)
                    .flat_map(|r| [(s.w[r], fj.w[r]), (s.l[r], fj.l[r])])
                    .map(|(x, y)| g.mul(x, y))
                    .collect();
                col[a] = g.sum(terms);
                k = self.parent[a];
            }
            columns.push(col);
        }
        columns
    }
}
