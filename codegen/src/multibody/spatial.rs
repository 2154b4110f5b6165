//! Symbolic spatial algebra in body coordinates and a recursive Newton–Euler pass that
//! evaluates τ = M(q) a + C(q, q̇) v + g(q) with the Christoffel-consistent C.
//!
//! With body velocities V = J q̇, reference velocities W = J v and the constant spatial
//! inertia I of each body in its own frame, the Christoffel C is
//! C = Σ Jᵀ (I J̇ + B(V) J) with B(V) = ½[V×* I + I V× + (· ×* I V)]: B is skew-symmetric,
//! so C + Cᵀ = Ṁ, and the ½-weights make C(q, x) y = C(q, y) x — the two properties that
//! single out the Christoffel factorisation. For v = q̇ the pass is the ordinary RNEA, which
//! [`SpatialTree::rnea_ordinary`] evaluates with the cheaper velocity product V ×* I V, and
//! [`SpatialTree::coriolis_columns`] builds the whole matrix from subtree composites.

use super::frames::runtime_arithmetic;
use super::{add, cross, dot, mat_mul, mat_t_vec, mat_vec, M3, V3};
use crate::expr::{Graph, NodeId, Schedule};
use crate::tree::Mat3;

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
    /// `R = R₀ R_q` with a constant `R₀` that is not a right-angle rotation and the joint's
    /// rotation `R_q` about a coordinate axis, when the two are applied in turn rather
    /// than their product: a twist such as Rx(1.5708) between two joint axes costs four
    /// products on a vector alone, where each entry of R₀ R_q in its rows would be a
    /// product of sin q or cos q with it.
    pub factors: Option<(Mat3, M3)>,
    /// The factors of a joint rotation about a coordinate axis through an origin rotation
    /// that is not a right-angle one, applied or not: [`SpatialTree::leaner`] also builds
    /// each function with all of them applied and with none.
    pub factorable: Option<(Mat3, M3)>,
}

impl Pose {
    /// `R v`.
    pub fn rotate(&self, g: &mut Graph, v: &V3) -> V3 {
        match &self.factors {
            Some((r0, rq)) => {
                let u = mat_vec(g, rq, v);
                num_mat_vec(g, r0, &u)
            }
            None => mat_vec(g, &self.r, v),
        }
    }

    /// `Rᵀ v`.
    pub fn rotate_back(&self, g: &mut Graph, v: &V3) -> V3 {
        match &self.factors {
            Some((r0, rq)) => {
                let u = num_mat_t_vec(g, r0, v);
                mat_t_vec(g, rq, &u)
            }
            None => mat_t_vec(g, &self.r, v),
        }
    }

    /// `R Ī Rᵀ` for a symmetric `Ī` (both triangles filled).
    pub fn rotate_symmetric(&self, g: &mut Graph, ibar: &M3) -> M3 {
        match &self.factors {
            Some((r0, rq)) => {
                let j = sandwich(g, rq, ibar);
                num_sandwich(g, r0, &j)
            }
            None => sandwich(g, &self.r, ibar),
        }
    }

    /// A parent-frame motion vector in body coordinates: `[Rᵀω; Rᵀ(v + ω × p)]`.
    pub fn motion_to_body(&self, g: &mut Graph, m: &Sv) -> Sv {
        let w = self.rotate_back(g, &m.w);
        let wp = cross(g, &m.w, &self.p);
        let vp = add(g, &m.l, &wp);
        Sv {
            w,
            l: self.rotate_back(g, &vp),
        }
    }
    /// A body-frame force in parent coordinates: `[R n + p × R f; R f]`.
    pub fn force_to_parent(&self, g: &mut Graph, f: &Sv) -> Sv {
        let rf = self.rotate(g, &f.l);
        let rn = self.rotate(g, &f.w);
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
    /// The sum of two inertias in the same frame.
    pub fn plus(&self, g: &mut Graph, o: &SpatialInertia) -> SpatialInertia {
        if o.zero {
            return *self;
        }
        if self.zero {
            return *o;
        }
        let mut ibar = self.ibar;
        for (a, row) in ibar.iter_mut().enumerate() {
            for (b, e) in row.iter_mut().enumerate() {
                *e = g.add(self.ibar[a][b], o.ibar[a][b]);
            }
        }
        SpatialInertia {
            m: g.add(self.m, o.m),
            h: add(g, &self.h, &o.h),
            ibar,
            zero: false,
        }
    }

    /// The same inertia in the parent frame of `pose`, ᵖX* I ᶜX_p: h′ = R h + m p,
    /// Ī′ = R Ī Rᵀ + 2(r·p) 1 − r pᵀ − p rᵀ + m(|p|² 1 − p pᵀ) with r = R h. Linear in
    /// (m, h, Ī), so it also carries the rate of an inertia (m = 0).
    pub fn in_parent(&self, g: &mut Graph, pose: &Pose) -> SpatialInertia {
        if self.zero {
            return *self;
        }
        let p = &pose.p;
        let rh = pose.rotate(g, &self.h);
        let mp = p.map(|x| g.mul(self.m, x));
        let h = add(g, &rh, &mp);
        let rir = pose.rotate_symmetric(g, &self.ibar);
        let rp = dot(g, &rh, p);
        let pp = dot(g, p, p);
        let mpp = g.mul(self.m, pp);
        let mut ibar = [[g.zero(); 3]; 3];
        for a in 0..3 {
            for b in a..3 {
                let mut terms: Vec<(NodeId, f64)> = vec![(rir[a][b], 1.0)];
                let rapb = g.mul(rh[a], p[b]);
                let parb = g.mul(p[a], rh[b]);
                let papb = g.mul(p[a], p[b]);
                let mpapb = g.mul(self.m, papb);
                terms.extend([(rapb, -1.0), (parb, -1.0), (mpapb, -1.0)]);
                if a == b {
                    terms.extend([(rp, 2.0), (mpp, 1.0)]);
                }
                ibar[a][b] = g.sum_scaled(0.0, &terms);
                ibar[b][a] = ibar[a][b];
            }
        }
        SpatialInertia {
            m: self.m,
            h,
            ibar,
            zero: false,
        }
    }

    /// The rate İ = V×* I − I V× of this inertia moving with velocity `v`, in the same
    /// form (zero mass): ḣ = ω × h + m υ, Ī̇ = ω×Ī − Ī ω× + 2(h·υ) 1 − h υᵀ − υ hᵀ.
    pub fn rate(&self, g: &mut Graph, v: &Sv) -> SpatialInertia {
        if self.zero {
            return *self;
        }
        let wh = cross(g, &v.w, &self.h);
        let mu = v.l.map(|x| g.mul(self.m, x));
        let hdot = add(g, &wh, &mu);
        // X = ω× Ī column by column; ω×Ī − Īω× = X + Xᵀ for symmetric Ī.
        let cols: Vec<V3> = (0..3)
            .map(|b| {
                let col = [self.ibar[0][b], self.ibar[1][b], self.ibar[2][b]];
                cross(g, &v.w, &col)
            })
            .collect();
        let hu = dot(g, &self.h, &v.l);
        let mut ibar = [[g.zero(); 3]; 3];
        for a in 0..3 {
            for b in a..3 {
                let hub = g.mul(self.h[a], v.l[b]);
                let uhb = g.mul(v.l[a], self.h[b]);
                let mut terms = vec![
                    (cols[b][a], 1.0),
                    (cols[a][b], 1.0),
                    (hub, -1.0),
                    (uhb, -1.0),
                ];
                if a == b {
                    terms.push((hu, 2.0));
                }
                ibar[a][b] = g.sum_scaled(0.0, &terms);
                ibar[b][a] = ibar[a][b];
            }
        }
        SpatialInertia {
            m: g.zero(),
            h: hdot,
            ibar,
            zero: false,
        }
    }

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
    /// When the body frames are not the description's (see `frames`), the same tree in
    /// the description's frames, for the regressor: there the unit inertia of each
    /// standard parameter is sparse.
    pub(crate) described: Option<Box<SpatialTree>>,
    /// For each body, the coordinate its joint moves with and the factor: x_i = a_i q_k
    /// (+ a constant folded into the poses); `(i, 1)` for every body without mimic joints.
    pub(crate) coupling: Vec<(usize, f64)>,
    /// The body of each coordinate's free joint.
    pub(crate) free: Vec<usize>,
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
    /// Viscous friction of the coordinate the joint drives, including that of the joints
    /// that mimic it (0 for a mimic joint, whose friction is its source's).
    pub viscous: f64,
    /// Coulomb friction of the coordinate, likewise.
    pub coulomb: f64,
    /// The joints that mimic this one, with their multipliers.
    pub followers: Vec<(String, f64)>,
    /// The joint frame in the parent body's frame, rotation (row-major) and origin, as the
    /// description's frames are built.
    pub origin: (Mat3, [f64; 3]),
    /// The joint axis in the joint frame, as the description's frames are built.
    pub axis: [f64; 3],
}

impl SpatialTree {
    /// Whether some joint rotation can be applied as two factors ([`Pose::factorable`]).
    pub(crate) fn factorable(&self) -> bool {
        self.pose.iter().any(|p| p.factorable.is_some())
    }

    /// `build` on this tree as built (each joint rotation that can be factored applied as
    /// its factors where that is the cheaper on a generic vector and inertia, see
    /// [`Pose::factors`]), and also with every one of them factored and with none: the
    /// result whose schedule has less run-time arithmetic, on a tie none before as built
    /// before all. Which is leaner depends on the function (what it carries through the
    /// rotations, what the entries of a product share with the rest of it), so a rotation
    /// that is dense as a product may still pay as factors in one function and not another.
    pub(crate) fn leaner<T>(
        &self,
        g: &mut Graph,
        build: impl Fn(&SpatialTree, &mut Graph) -> T,
        nodes: impl Fn(&T) -> Vec<NodeId>,
    ) -> T {
        // Every factorable rotation applied (`all`) or none.
        let variant = |all: bool| {
            let mut t = self.clone();
            t.described = None;
            for p in &mut t.pose {
                p.factors = if all { p.factorable } else { None };
            }
            t
        };
        if !self.factorable() {
            return build(self, g);
        }
        let applied = self.pose.iter().any(|p| p.factors.is_some());
        let withheld = self
            .pose
            .iter()
            .any(|p| p.factorable.is_some() && p.factors.is_none());
        let mut candidates = Vec::new();
        if applied {
            candidates.push(build(&variant(false), g));
        }
        candidates.push(build(self, g));
        if withheld {
            candidates.push(build(&variant(true), g));
        }
        let costs: Vec<usize> = candidates
            .iter()
            .map(|c| runtime_arithmetic(g, &nodes(c)))
            .collect();
        let best = (0..candidates.len())
            .min_by_key(|&k| costs[k])
            .expect("one candidate");
        candidates.swap_remove(best)
    }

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
        self.joint_forces(g, &mut force)
    }

    /// The backward pass of Newton–Euler: from the net body forces, leaves first, each
    /// body's force projected on its joint axis and carried to its parent.
    fn joint_forces(&self, g: &mut Graph, force: &mut [Sv]) -> Vec<NodeId> {
        let mut tau = vec![g.zero(); force.len()];
        for i in (0..force.len()).rev() {
            tau[i] = force[i].joint_dot(g, &self.axis[i], self.prismatic[i]);
            if let Some(p) = self.parent[i] {
                let fp = self.pose[i].force_to_parent(g, &force[i]);
                force[p] = force[p].add(g, &fp);
            }
        }
        tau
    }

    /// The ordinary recursive Newton–Euler pass τ = M(q) a + C(q, q̇) q̇ + g(q): with the
    /// reference velocity equal to the velocity, the Christoffel velocity product
    /// B(V) V reduces to V ×* I V, two inertia products per body.
    pub fn rnea_ordinary(&self, g: &mut Graph, qd: &[NodeId], a: &[NodeId]) -> Vec<NodeId> {
        let n = self.parent.len();
        let motion = self.kinematics(g, qd, qd, a, true);
        let mut force: Vec<Sv> = (0..n)
            .map(|i| {
                let inr = &self.inertia[i];
                if inr.zero {
                    return Sv::zero(g);
                }
                let [vi, _, ai] = &motion[i];
                let ia = inr.apply(g, ai);
                let iv = inr.apply(g, vi);
                let vxiv = vi.cross_force(g, &iv);
                ia.add(g, &vxiv)
            })
            .collect();
        self.joint_forces(g, &mut force)
    }

    /// M(q) by the composite-rigid-body algorithm: with Iᶜ_j the inertia of the subtree of
    /// body j in its own frame, M_jj = S_jᵀ Iᶜ_j S_j, and M_ij = S_iᵀ F for every ancestor i
    /// of j, with the force F = Iᶜ_j S_j carried to body i's frame. Entries of coordinates
    /// on different branches are zero. Returns the entries row-major.
    pub fn mass_matrix(&self, g: &mut Graph) -> Vec<NodeId> {
        let n = self.parent.len();
        let one = g.one();
        let mut comp: Vec<SpatialInertia> = self.inertia.clone();
        for i in (0..n).rev() {
            if let Some(p) = self.parent[i] {
                let ip = comp[i].in_parent(g, &self.pose[i]);
                comp[p] = comp[p].plus(g, &ip);
            }
        }
        let mut m = vec![g.zero(); n * n];
        for j in 0..n {
            let s = Sv::joint(g, &self.axis[j], self.prismatic[j], one);
            let mut f = comp[j].apply(g, &s);
            m[j * n + j] = f.joint_dot(g, &self.axis[j], self.prismatic[j]);
            let mut i = j;
            while let Some(p) = self.parent[i] {
                f = self.pose[i].force_to_parent(g, &f);
                i = p;
                let e = f.joint_dot(g, &self.axis[i], self.prismatic[i]);
                m[i * n + j] = e;
                m[j * n + i] = e;
            }
        }
        m
    }

    /// The columns of C(q, q̇) by composite quantities, in O(n²) work.
    ///
    /// With s_ia = ⁱX_a S_a (column a of body i's Jacobian, in body i's frame) and
    /// ψ̇_a = V_a × S_a carried the same way (ψ̇_ia), the Christoffel C of
    /// the fused pass is, for a an ancestor of i or i itself,
    ///
    /// C_ai = s_iaᵀ (Iᶜ_i ψ̇_i + Bᶜ_i S_i),  C_ia = (Iᶜ_i S_i)ᵀ ψ̇_ia + (Bᶜ_iᵀ S_i)ᵀ s_ia,
    ///
    /// and zero for coordinates on different branches. Iᶜ_i is the composite inertia of the
    /// subtree of i and Bᶜ_i = Σ ⁱX_b* B′_b ᵇX_i with B′(V) = ½[V×* I − I V× + (· ×* I V)]
    /// (the body-frame B of the fused pass less I V×, which moves J̇ from the
    /// body's frame to a fixed one). B′ = ½[İ + (· ×* h)] with İ = V×* I − I V× the rate
    /// of the inertia and h = I V the momentum, so the composite is carried as two
    /// quantities that transform like an inertia and a force: Bᶜ S = ½[Dᶜ S + S ×* Hᶜ] and
    /// Bᶜᵀ S = ½[Dᶜ S − S ×* Hᶜ], Dᶜ and Hᶜ the subtree sums of İ and h.
    ///
    /// Each product s_iaᵀ f with a force f of body i can be formed in body i's frame, with the
    /// Jacobian columns carried down, or in body a's frame, with the three forces carried up
    /// (as in Echeandia and Wensing's algorithm), where s_a and ψ̇_a are sparse. Both are
    /// built and the one with fewer operations is kept: which wins depends on the frames of
    /// the description.
    pub fn coriolis_columns(&self, g: &mut Graph, qd: &[NodeId]) -> Vec<Vec<NodeId>> {
        let n = self.parent.len();
        let zero = Sv::zero(g);
        let one = g.one();
        // Forward: velocities, each body's own axis S_i and its rate ψ̇_i = V_i × S_i, and
        // the per-body terms of the composites.
        let mut vel: Vec<Sv> = Vec::with_capacity(n);
        let mut axis: Vec<(Sv, Sv)> = Vec::with_capacity(n);
        let mut comp_i: Vec<SpatialInertia> = Vec::with_capacity(n);
        let mut comp_d: Vec<SpatialInertia> = Vec::with_capacity(n);
        let mut comp_h: Vec<Sv> = Vec::with_capacity(n);
        for (i, &qdi) in qd.iter().enumerate().take(n) {
            let pose = &self.pose[i];
            let vp = self.parent[i].map_or(zero, |p| vel[p]);
            let s = Sv::joint(g, &self.axis[i], self.prismatic[i], one);
            let sqd = Sv::joint(g, &self.axis[i], self.prismatic[i], qdi);
            let vi = pose.motion_to_body(g, &vp).add(g, &sqd);
            axis.push((s, vi.cross_motion(g, &s)));
            let inr = self.inertia[i];
            comp_i.push(inr);
            comp_d.push(inr.rate(g, &vi));
            comp_h.push(inr.apply(g, &vi));
            vel.push(vi);
        }
        // Backward: the composites, leaves first, and the three forces of each body, each
        // force also carried up to every ancestor a and projected there on S_a and ψ̇_a.
        let mut up = vec![vec![g.zero(); n]; n];
        let mut forces: Vec<[Sv; 3]> = vec![[zero; 3]; n];
        for i in (0..n).rev() {
            let (ic, dc, hc, (s, psi)) = (comp_i[i], comp_d[i], comp_h[i], axis[i]);
            let ds = dc.apply(g, &s);
            let sh = s.cross_force(g, &hc);
            let ipsi = ic.apply(g, &psi);
            let f2 = ic.apply(g, &s);
            let half = |g: &mut Graph, a: &Sv, b: &Sv, sign: f64| Sv {
                w: [0, 1, 2].map(|k| g.sum_scaled(0.0, &[(a.w[k], 0.5), (b.w[k], 0.5 * sign)])),
                l: [0, 1, 2].map(|k| g.sum_scaled(0.0, &[(a.l[k], 0.5), (b.l[k], 0.5 * sign)])),
            };
            let bs = half(g, &ds, &sh, 1.0);
            let f1 = ipsi.add(g, &bs);
            let f3 = half(g, &ds, &sh, -1.0);
            forces[i] = [f1, f2, f3];
            up[i][i] = f1.joint_dot(g, &self.axis[i], self.prismatic[i]);
            let [mut f1, mut f2, mut f3] = [f1, f2, f3];
            let mut k = i;
            while let Some(a) = self.parent[k] {
                let pose = &self.pose[k];
                f1 = pose.force_to_parent(g, &f1);
                f2 = pose.force_to_parent(g, &f2);
                f3 = pose.force_to_parent(g, &f3);
                let (ax, pr) = (self.axis[a], self.prismatic[a]);
                up[a][i] = f1.joint_dot(g, &ax, pr);
                let x = dot6(g, &axis[a].1, &f2);
                let y = f3.joint_dot(g, &ax, pr);
                up[i][a] = g.add(x, y);
                k = a;
            }
            if let Some(p) = self.parent[i] {
                let pose = &self.pose[i];
                let ip = ic.in_parent(g, pose);
                let dp = dc.in_parent(g, pose);
                let hp = pose.force_to_parent(g, &hc);
                comp_i[p] = comp_i[p].plus(g, &ip);
                comp_d[p] = comp_d[p].plus(g, &dp);
                comp_h[p] = comp_h[p].add(g, &hp);
            }
        }
        // The same projections the other way round: the Jacobian columns s_ia and ψ̇_ia of
        // every ancestor a carried down into body i and dotted with body i's forces there.
        let mut down = vec![vec![g.zero(); n]; n];
        let mut jac: Vec<Vec<(usize, Sv, Sv)>> = Vec::with_capacity(n);
        for i in 0..n {
            let pose = &self.pose[i];
            let [f1, f2, f3] = forces[i];
            let mut cols = Vec::new();
            if let Some(p) = self.parent[i] {
                for &(a, sa, pa) in &jac[p] {
                    let s_ia = pose.motion_to_body(g, &sa);
                    let p_ia = pose.motion_to_body(g, &pa);
                    down[a][i] = dot6(g, &s_ia, &f1);
                    let x = dot6(g, &p_ia, &f2);
                    let y = dot6(g, &s_ia, &f3);
                    down[i][a] = g.add(x, y);
                    cols.push((a, s_ia, p_ia));
                }
            }
            down[i][i] = up[i][i];
            cols.push((i, axis[i].0, axis[i].1));
            jac.push(cols);
        }
        // Which is cheaper depends on the frames: forces carried up are projected on the
        // ancestor's axis alone, Jacobian columns carried down are sparse where axes are
        // parallel. Keep the one with fewer operations (the other is never scheduled).
        let cost = |g: &Graph, c: &[Vec<NodeId>]| Schedule::new(g, &c.concat()).ops.len();
        let c = if cost(g, &up) <= cost(g, &down) {
            up
        } else {
            down
        };
        // Columns: c[row][column] above; return column-major.
        (0..n).map(|j| (0..n).map(|k| c[k][j]).collect()).collect()
    }
}

/// `xᵀ f` for a motion and a force.
fn dot6(g: &mut Graph, x: &Sv, f: &Sv) -> NodeId {
    let terms: Vec<NodeId> = (0..3)
        .flat_map(|r| [(x.w[r], f.w[r]), (x.l[r], f.l[r])])
        .map(|(a, b)| g.mul(a, b))
        .collect();
    g.sum(terms)
}

/// `R Ī Rᵀ` for a symbolic rotation `R` and a symmetric `Ī`, as `(R Ī) Rᵀ`.
fn sandwich(g: &mut Graph, r: &M3, ibar: &M3) -> M3 {
    let ri = mat_mul(g, r, ibar);
    let mut out = [[g.zero(); 3]; 3];
    for a in 0..3 {
        for b in a..3 {
            let t: Vec<NodeId> = (0..3).map(|k| g.mul(ri[a][k], r[b][k])).collect();
            out[a][b] = g.sum(t);
            out[b][a] = out[a][b];
        }
    }
    out
}

/// `R v` for a numeric `R`.
fn num_mat_vec(g: &mut Graph, r: &Mat3, v: &V3) -> V3 {
    [0, 1, 2].map(|a| {
        let t: Vec<(NodeId, f64)> = (0..3).map(|k| (v[k], r[a][k])).collect();
        g.sum_grouped(&t)
    })
}

/// `Rᵀ v` for a numeric `R`.
fn num_mat_t_vec(g: &mut Graph, r: &Mat3, v: &V3) -> V3 {
    [0, 1, 2].map(|a| {
        let t: Vec<(NodeId, f64)> = (0..3).map(|k| (v[k], r[k][a])).collect();
        g.sum_grouped(&t)
    })
}

/// `R J Rᵀ` for a numeric `R` and a symmetric `J`: each entry one sum of the six distinct
/// entries of `J` with constant coefficients.
fn num_sandwich(g: &mut Graph, r: &Mat3, j: &M3) -> M3 {
    let mut out = [[g.zero(); 3]; 3];
    for a in 0..3 {
        for b in a..3 {
            let mut t: Vec<(NodeId, f64)> = Vec::with_capacity(6);
            for k in 0..3 {
                for l in k..3 {
                    let w = if k == l {
                        r[a][k] * r[b][k]
                    } else {
                        r[a][k] * r[b][l] + r[a][l] * r[b][k]
                    };
                    t.push((j[k][l], w));
                }
            }
            out[a][b] = g.sum_grouped(&t);
            out[b][a] = out[a][b];
        }
    }
    out
}
