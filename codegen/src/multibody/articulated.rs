//! Forward dynamics by the articulated-body algorithm (Featherstone, *Rigid Body Dynamics
//! Algorithms*, Table 7.1), built symbolically over the shared transforms of
//! [`SpatialTree`], for comparison with M(q) by composite inertias and a straight-line
//! LᵀDL solve.

use super::spatial::{Pose, SpatialInertia, SpatialTree, Sv};
use crate::expr::{Graph, NodeId};

/// A symmetric 6 × 6 matrix on `[ω; v]` coordinates (angular first), upper triangle
/// mirrored.
type M6 = [[NodeId; 6]; 6];

fn sv6(x: &Sv) -> [NodeId; 6] {
    [x.w[0], x.w[1], x.w[2], x.l[0], x.l[1], x.l[2]]
}

fn from6(x: &[NodeId; 6]) -> Sv {
    Sv {
        w: [x[0], x[1], x[2]],
        l: [x[3], x[4], x[5]],
    }
}

/// The rigid-body inertia as a matrix: `[[Ī, h×], [−h×, m 1]]`.
fn inertia6(g: &mut Graph, inr: &SpatialInertia) -> M6 {
    let z = g.zero();
    let mut a = [[z; 6]; 6];
    if inr.zero {
        return a;
    }
    let h = inr.h;
    let nh = h.map(|x| g.neg(x));
    let hx = [[z, nh[2], h[1]], [h[2], z, nh[0]], [nh[1], h[0], z]];
    for r in 0..3 {
        for c in 0..3 {
            a[r][c] = inr.ibar[r][c];
            a[r][c + 3] = hx[r][c];
            a[c + 3][r] = hx[r][c];
        }
        a[r + 3][r + 3] = inr.m;
    }
    a
}

fn mat6_vec(g: &mut Graph, a: &M6, x: &[NodeId; 6]) -> [NodeId; 6] {
    let mut out = [g.zero(); 6];
    for (r, o) in out.iter_mut().enumerate() {
        let t: Vec<NodeId> = (0..6).map(|c| g.mul(a[r][c], x[c])).collect();
        *o = g.sum(t);
    }
    out
}

/// The motion transform of `pose` from parent to body coordinates as a matrix:
/// `[[Rᵀ, 0], [−Rᵀ p×, Rᵀ]]` (see [`Pose::motion_to_body`]).
fn motion6(g: &mut Graph, pose: &Pose) -> M6 {
    let z = g.zero();
    let mut x = [[z; 6]; 6];
    for c in 0..6 {
        let mut unit = [z; 6];
        unit[c] = g.one();
        let col = sv6(&pose.motion_to_body(g, &from6(&unit)));
        for r in 0..6 {
            x[r][c] = col[r];
        }
    }
    x
}

/// `Xᵀ A X`: an articulated inertia of a body in its parent's coordinates.
fn congruence(g: &mut Graph, a: &M6, x: &M6) -> M6 {
    let mut ax = [[g.zero(); 6]; 6];
    for r in 0..6 {
        for c in 0..6 {
            let t: Vec<NodeId> = (0..6).map(|k| g.mul(a[r][k], x[k][c])).collect();
            ax[r][c] = g.sum(t);
        }
    }
    let mut out = [[g.zero(); 6]; 6];
    for r in 0..6 {
        for c in r..6 {
            let t: Vec<NodeId> = (0..6).map(|k| g.mul(x[k][r], ax[k][c])).collect();
            out[r][c] = g.sum(t);
            out[c][r] = out[r][c];
        }
    }
    out
}

impl SpatialTree {
    /// q̈ of M(q) q̈ + C(q, q̇) q̇ + g(q) = τ by the three passes of the articulated-body
    /// algorithm; also returns each body's articulated pivot D_i = S_iᵀ I^A_i S_i.
    pub fn articulated(
        &self,
        g: &mut Graph,
        qd: &[NodeId],
        tau: &[NodeId],
    ) -> (Vec<NodeId>, Vec<NodeId>) {
        let n = self.parent.len();
        let zero = Sv::zero(g);
        let one = g.one();
        // Pass 1: velocities, velocity-product accelerations c_i and bias forces p_i.
        let mut vel: Vec<Sv> = Vec::with_capacity(n);
        let mut cacc: Vec<Sv> = Vec::with_capacity(n);
        let mut art: Vec<M6> = Vec::with_capacity(n);
        let mut bias: Vec<Sv> = Vec::with_capacity(n);
        let mut xs: Vec<M6> = Vec::with_capacity(n);
        for (i, &qdi) in qd.iter().enumerate().take(n) {
            let pose = &self.pose[i];
            let vp = self.parent[i].map_or(zero, |p| vel[p]);
            let sqd = Sv::joint(g, &self.axis[i], self.prismatic[i], qdi);
            let vi = pose.motion_to_body(g, &vp).add(g, &sqd);
            cacc.push(vi.cross_motion(g, &sqd));
            let inr = &self.inertia[i];
            let iv = inr.apply(g, &vi);
            bias.push(vi.cross_force(g, &iv));
            art.push(inertia6(g, inr));
            xs.push(motion6(g, pose));
            vel.push(vi);
        }
        // Pass 2: articulated inertias and bias forces, leaves first.
        let mut u_vec: Vec<[NodeId; 6]> = vec![[g.zero(); 6]; n];
        let mut u_tau = vec![g.zero(); n];
        let mut inv = vec![g.zero(); n];
        let mut pivots = vec![g.zero(); n];
        for i in (0..n).rev() {
            let s = sv6(&Sv::joint(g, &self.axis[i], self.prismatic[i], one));
            let a = art[i];
            let u = mat6_vec(g, &a, &s);
            let d = {
                let t: Vec<NodeId> = (0..6).map(|k| g.mul(s[k], u[k])).collect();
                g.sum(t)
            };
            let sp = bias[i].joint_dot(g, &self.axis[i], self.prismatic[i]);
            let ui = g.sub(tau[i], sp);
            let dinv = g.div(one, d);
            u_vec[i] = u;
            u_tau[i] = ui;
            inv[i] = dinv;
            pivots[i] = d;
            if let Some(p) = self.parent[i] {
                let ud = u.map(|x| g.mul(x, dinv));
                let mut ia = a;
                for r in 0..6 {
                    for c in r..6 {
                        let uu = g.mul(u[r], ud[c]);
                        ia[r][c] = g.sub(a[r][c], uu);
                        ia[c][r] = ia[r][c];
                    }
                }
                let iac = mat6_vec(g, &ia, &sv6(&cacc[i]));
                let mut pa = [g.zero(); 6];
                let pb = sv6(&bias[i]);
                for k in 0..6 {
                    let du = g.mul(ud[k], ui);
                    pa[k] = g.sum([pb[k], iac[k], du]);
                }
                let ip = congruence(g, &ia, &xs[i]);
                for r in 0..6 {
                    for c in r..6 {
                        art[p][r][c] = g.add(art[p][r][c], ip[r][c]);
                        art[p][c][r] = art[p][r][c];
                    }
                }
                let fp = self.pose[i].force_to_parent(g, &from6(&pa));
                bias[p] = bias[p].add(g, &fp);
            }
        }
        // Pass 3: accelerations, root first.
        let base = Sv {
            w: zero.w,
            l: [
                g.constant(-self.gravity[0]),
                g.constant(-self.gravity[1]),
                g.constant(-self.gravity[2]),
            ],
        };
        let mut acc: Vec<Sv> = Vec::with_capacity(n);
        let mut qdd = vec![g.zero(); n];
        for i in 0..n {
            let ap = self.parent[i].map_or(base, |p| acc[p]);
            let a1 = self.pose[i].motion_to_body(g, &ap).add(g, &cacc[i]);
            let ua = {
                let a6 = sv6(&a1);
                let t: Vec<NodeId> = (0..6).map(|k| g.mul(u_vec[i][k], a6[k])).collect();
                g.sum(t)
            };
            let num = g.sub(u_tau[i], ua);
            qdd[i] = g.mul(num, inv[i]);
            let sq = Sv::joint(g, &self.axis[i], self.prismatic[i], qdd[i]);
            acc.push(a1.add(g, &sq));
        }
        (qdd, pivots)
    }
}
