//! Derived quantities: ∂M/∂q, Christoffel symbols, C(q, q̇), g(q), fused inverse dynamics.

use super::Model;
use crate::expr::{NodeId, VarId};

/// Everything generated code needs, derived from M(q) and U(q) of a [`Model`].
#[derive(Clone, Debug)]
pub struct Dynamics {
    /// Number of coordinates.
    pub n: usize,
    /// ∂Mᵢⱼ/∂qₖ at index `(i·n + j)·n + k`.
    pub dmass: Vec<NodeId>,
    /// Christoffel symbols of the first kind
    /// cᵢⱼₖ = ½(∂Mₖⱼ/∂qᵢ + ∂Mₖᵢ/∂qⱼ − ∂Mᵢⱼ/∂qₖ) at index `(i·n + j)·n + k`.
    pub christoffel: Vec<NodeId>,
    /// C(q, q̇) row-major: Cₖⱼ = Σᵢ cᵢⱼₖ q̇ᵢ.
    pub coriolis: Vec<NodeId>,
    /// g(q) = ∂U/∂q.
    pub gravity: Vec<NodeId>,
    /// Whether `gravity` is the Newton–Euler pass of a tree at rest (fewer operations than
    /// the gradient of U there) rather than the gradient of U.
    pub gravity_by_newton_euler: bool,
    /// Input vector `v` of the fused inverse dynamics.
    pub v: Vec<VarId>,
    /// Input vector `a` of the fused inverse dynamics.
    pub a: Vec<VarId>,
    /// τ(q, q̇, v, a) = M(q) a + C(q, q̇) v + g(q).
    pub tau: Vec<NodeId>,
    /// For tree models, the ordinary Newton–Euler inverse dynamics
    /// M(q) a + C(q, q̇) q̇ + g(q) (the fused τ with v = q̇, in fewer operations).
    pub inverse: Option<Vec<NodeId>>,
    /// For tree models, the bias C(q, q̇) q̇ + g(q) of forward dynamics: the ordinary
    /// Newton–Euler pass at a = 0.
    pub bias: Option<Vec<NodeId>>,
    /// For tree models on request ([`Model::add_articulated`]), forward dynamics by the
    /// articulated-body algorithm.
    pub articulated: Option<Articulated>,
    /// Kinetic energy ½ q̇ᵀ M(q) q̇.
    pub kinetic: NodeId,
    /// The linear parameterization in the base parameters of [`Model::unknown`], or why
    /// there is none.
    pub linear: Result<super::Linear, String>,
}

/// q̈ of M(q) q̈ + C(q, q̇) q̇ + g(q) = u by the articulated-body algorithm, `u` the input
/// vector `a` of [`Dynamics::a`] (the applied torque less friction).
#[derive(Clone, Debug)]
pub struct Articulated {
    /// q̈, one entry per coordinate.
    pub qdd: Vec<NodeId>,
    /// The articulated pivot D_i = S_iᵀ I^A_i S_i of each coordinate: all are positive
    /// exactly when M(q) is positive definite.
    pub pivots: Vec<NodeId>,
}

impl Dynamics {
    /// cᵢⱼₖ.
    pub fn c(&self, i: usize, j: usize, k: usize) -> NodeId {
        self.christoffel[(i * self.n + j) * self.n + k]
    }

    /// ∂Mᵢⱼ/∂qₖ.
    pub fn dm(&self, i: usize, j: usize, k: usize) -> NodeId {
        self.dmass[(i * self.n + j) * self.n + k]
    }
}

impl Model {
    /// Derives C, g and τ from M and U. Declares the inputs `v` and `a` on first call.
    pub fn dynamics(&mut self) -> Dynamics {
        let n = self.dof();
        let (mut v, mut a) = (Vec::new(), Vec::new());
        for i in 0..n {
            v.push(self.input(&format!("v{i}")));
            a.push(self.input(&format!("a{i}")));
        }
        let g = &mut self.graph;
        let mut dmass = Vec::with_capacity(n * n * n);
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let m = self.mass[i * n + j];
                    dmass.push(g.diff(m, self.q[k]));
                }
            }
        }
        let qd_nodes: Vec<NodeId> = self.qd.iter().map(|&v| g.var_node(v)).collect();
        let tree = self.tree.clone();
        let (christoffel, coriolis) = match (&tree, &self.explicit_coriolis) {
            (_, Some(given)) => {
                // C is given and linear in q̇: c_ijk = ∂C_kj/∂q̇_i.
                let mut christoffel = Vec::with_capacity(n * n * n);
                for i in 0..n {
                    for j in 0..n {
                        for k in 0..n {
                            christoffel.push(g.diff(given[k * n + j], self.qd[i]));
                        }
                    }
                }
                (christoffel, given.clone())
            }
            (None, None) => {
                let dm = |i: usize, j: usize, k: usize| dmass[(i * n + j) * n + k];
                let mut christoffel = Vec::with_capacity(n * n * n);
                for i in 0..n {
                    for j in 0..n {
                        for k in 0..n {
                            let c = g.sum_scaled(
                                0.0,
                                &[(dm(k, j, i), 0.5), (dm(k, i, j), 0.5), (dm(i, j, k), -0.5)],
                            );
                            christoffel.push(c);
                        }
                    }
                }
                let c = |i: usize, j: usize, k: usize| christoffel[(i * n + j) * n + k];
                let mut coriolis = Vec::with_capacity(n * n);
                for k in 0..n {
                    for j in 0..n {
                        let terms: Vec<NodeId> =
                            (0..n).map(|i| g.mul(c(i, j, k), qd_nodes[i])).collect();
                        coriolis.push(g.sum(terms));
                    }
                }
                (christoffel, coriolis)
            }
            (Some(tree), None) => {
                // The columns of C(q, q̇) from composite inertias and velocity products.
                let mut coriolis = vec![g.zero(); n * n];
                for (j, col) in tree.coriolis_columns(g, &qd_nodes).into_iter().enumerate() {
                    for (k, c) in col.into_iter().enumerate() {
                        coriolis[k * n + j] = c;
                    }
                }
                // C is linear in q̇: c_ijk = ∂C_kj/∂q̇_i.
                let mut christoffel = Vec::with_capacity(n * n * n);
                for i in 0..n {
                    for j in 0..n {
                        for k in 0..n {
                            christoffel.push(g.diff(coriolis[k * n + j], self.qd[i]));
                        }
                    }
                }
                (christoffel, coriolis)
            }
        };
        let (gravity, gravity_by_newton_euler) = match &self.explicit_gravity {
            Some(given) => (given.clone(), false),
            None => {
                let gradient: Vec<NodeId> = self
                    .q
                    .iter()
                    .map(|&qk| g.diff(self.potential, qk))
                    .collect();
                match &tree {
                    Some(tree) => {
                        let chosen = tree.gravity(g, gradient.clone());
                        let by_tree = chosen != gradient;
                        (chosen, by_tree)
                    }
                    None => (gradient, false),
                }
            }
        };
        let tau = match &tree {
            Some(tree) if self.explicit_coriolis.is_none() => {
                let vn: Vec<NodeId> = v.iter().map(|&x| g.var_node(x)).collect();
                let an: Vec<NodeId> = a.iter().map(|&x| g.var_node(x)).collect();
                tree.rnea(g, &qd_nodes, &vn, &an, true)
            }
            _ => {
                let mut tau = Vec::with_capacity(n);
                for k in 0..n {
                    let mut terms = Vec::with_capacity(2 * n + 1);
                    for j in 0..n {
                        let aj = g.var_node(a[j]);
                        let vj = g.var_node(v[j]);
                        terms.push(g.mul(self.mass[k * n + j], aj));
                        terms.push(g.mul(coriolis[k * n + j], vj));
                    }
                    terms.push(gravity[k]);
                    tau.push(g.sum(terms));
                }
                tau
            }
        };
        let (inverse, bias) = match &tree {
            Some(tree) if self.explicit_coriolis.is_none() => {
                let an: Vec<NodeId> = a.iter().map(|&x| g.var_node(x)).collect();
                let zeros = vec![g.zero(); n];
                (
                    Some(tree.rnea_ordinary(g, &qd_nodes, &an, &[])),
                    Some(tree.rnea_ordinary(g, &qd_nodes, &zeros, &self.mass)),
                )
            }
            _ => (None, None),
        };
        let mut ke_terms = Vec::with_capacity(n * n);
        for i in 0..n {
            for j in 0..n {
                // ½ Σᵢⱼ Mᵢⱼ q̇ᵢ q̇ⱼ: each off-diagonal pair once when M is symmetric.
                let w = if i == j || !self.symmetric_mass {
                    0.5
                } else {
                    1.0
                };
                if j < i && self.symmetric_mass {
                    continue;
                }
                let p = g.product([self.mass[i * n + j], qd_nodes[i], qd_nodes[j]]);
                ke_terms.push((p, w));
            }
        }
        let kinetic = g.sum_scaled(0.0, &ke_terms);
        let mut d = Dynamics {
            n,
            dmass,
            christoffel,
            coriolis,
            gravity,
            gravity_by_newton_euler,
            v,
            a,
            tau,
            inverse,
            bias,
            articulated: None,
            kinetic,
            linear: Err(String::new()),
        };
        let unknown = self.unknown.clone();
        d.linear = self.linear(&d, unknown.as_deref());
        d
    }

    /// Adds to `d` (from [`Model::dynamics`] of this model) the forward dynamics by the
    /// articulated-body algorithm, for tree models whose C is the tree's own and that have
    /// no mimic joints (others are left without). Returns whether it was added.
    pub fn add_articulated(&mut self, d: &mut Dynamics) -> bool {
        let Some(tree) = self.tree.clone() else {
            return false;
        };
        if self.explicit_coriolis.is_some() {
            return false;
        }
        let g = &mut self.graph;
        let qd: Vec<NodeId> = self.qd.iter().map(|&v| g.var_node(v)).collect();
        let u: Vec<NodeId> = d.a.iter().map(|&v| g.var_node(v)).collect();
        let Some((qdd, pivots)) = tree.articulated(g, &qd, &u) else {
            return false;
        };
        d.articulated = Some(Articulated { qdd, pivots });
        true
    }
}
