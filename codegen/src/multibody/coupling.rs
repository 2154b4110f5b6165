//! Mimic joints: every body's joint moves with one coordinate, x_i = a_i q_k(i) + b_i.
//!
//! The passes of [`SpatialTree`] run over the bodies' joints x; the dynamics in the
//! coordinates q follows from the virtual work of the constraint, with G = ∂x/∂q (one
//! entry a_i per row): M_q = Gᵀ M_x G, C_q(q, q̇) = Gᵀ C_x(x, G q̇) G, g_q = Gᵀ g_x,
//! τ_q = Gᵀ τ_x(x, G q̇, G q̈). G is constant, so C_q is the Christoffel matrix of M_q and
//! Ṁ_q − 2C_q = Gᵀ(Ṁ_x − 2C_x)G stays skew-symmetric. Without mimic joints G = 1 and
//! every function here returns its argument.

use super::spatial::SpatialTree;
use crate::expr::{Graph, NodeId};
use crate::model::LinearForm;

impl SpatialTree {
    /// True when some body moves with another body's coordinate.
    pub(crate) fn is_coupled(&self) -> bool {
        self.coupling
            .iter()
            .enumerate()
            .any(|(i, &(k, a))| k != i || a != 1.0)
    }

    /// Number of coordinates.
    pub(crate) fn coordinates(&self) -> usize {
        self.free.len()
    }

    /// A linear form over the bodies' joints, as one over the coordinates (rows Gᵀ).
    pub(crate) fn coordinate_form(&self, g: &mut Graph, form: LinearForm) -> LinearForm {
        if !self.is_coupled() {
            return form;
        }
        let nominal = self.coordinate_forces(g, &form.nominal);
        let columns = form.coeffs.first().map_or(0, Vec::len);
        let mut coeffs = vec![Vec::with_capacity(columns); self.coordinates()];
        for s in 0..columns {
            let column: Vec<NodeId> = form.coeffs.iter().map(|row| row[s]).collect();
            for (k, c) in self.coordinate_forces(g, &column).into_iter().enumerate() {
                coeffs[k].push(c);
            }
        }
        LinearForm { nominal, coeffs }
    }

    /// The bodies' joint rates G ẋ from coordinate rates (also for accelerations and the
    /// inputs `v`, `a`).
    pub(crate) fn joint_rates(&self, g: &mut Graph, qd: &[NodeId]) -> Vec<NodeId> {
        if !self.is_coupled() {
            return qd.to_vec();
        }
        self.coupling
            .iter()
            .map(|&(k, a)| scaled(g, qd[k], a))
            .collect()
    }

    /// Gᵀ f: the generalized forces on the coordinates of forces `f` on the bodies' joints.
    pub(crate) fn coordinate_forces(&self, g: &mut Graph, f: &[NodeId]) -> Vec<NodeId> {
        if !self.is_coupled() {
            return f.to_vec();
        }
        let mut terms: Vec<Vec<(NodeId, f64)>> = vec![Vec::new(); self.coordinates()];
        for (&(k, a), &x) in self.coupling.iter().zip(f) {
            terms[k].push((x, a));
        }
        terms.iter().map(|t| g.sum_scaled(0.0, t)).collect()
    }

    /// Gᵀ A G for a row-major square matrix over the bodies' joints.
    pub(crate) fn coordinate_matrix(&self, g: &mut Graph, m: &[NodeId]) -> Vec<NodeId> {
        if !self.is_coupled() {
            return m.to_vec();
        }
        let (n, r) = (self.coupling.len(), self.coordinates());
        let mut terms: Vec<Vec<(NodeId, f64)>> = vec![Vec::new(); r * r];
        for (i, &(k, a)) in self.coupling.iter().enumerate() {
            for (j, &(l, b)) in self.coupling.iter().enumerate() {
                terms[k * r + l].push((m[i * n + j], a * b));
            }
        }
        terms.iter().map(|t| g.sum_scaled(0.0, t)).collect()
    }

    /// Gᵀ C G for a matrix given as columns over the bodies' joints; returns columns.
    pub(crate) fn coordinate_columns(
        &self,
        g: &mut Graph,
        columns: Vec<Vec<NodeId>>,
    ) -> Vec<Vec<NodeId>> {
        if !self.is_coupled() {
            return columns;
        }
        let n = self.coupling.len();
        let mut row_major = vec![g.zero(); n * n];
        for (j, col) in columns.iter().enumerate() {
            for (i, &c) in col.iter().enumerate() {
                row_major[i * n + j] = c;
            }
        }
        let reduced = self.coordinate_matrix(g, &row_major);
        let r = self.coordinates();
        (0..r)
            .map(|l| (0..r).map(|k| reduced[k * r + l]).collect())
            .collect()
    }
}

fn scaled(g: &mut Graph, x: NodeId, a: f64) -> NodeId {
    if a == 1.0 {
        x
    } else {
        g.sum_scaled(0.0, &[(x, a)])
    }
}
