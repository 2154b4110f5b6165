//! A lower bound of λmin{M} that holds at every configuration of a tree of revolute joints,
//! from the bodies' rotational inertias alone.
//!
//! The kinetic energy of body b is ½ m_b |v_b|² + ½ ω_bᵀ Ī_b ω_b, with Ī_b its inertia
//! about its centre of mass, so q̇ᵀ M(q) q̇ ≥ Σ_b μ_b |ω_b|² with μ_b = λmin(Ī_b). A revolute
//! joint adds a unit axis to its parent's angular velocity, ω_b = ω_p(b) + z_b q̇_b, so
//! |q̇|² = Σ_b |ω_b − ω_p(b)|² = |(D ⊗ 1₃) ω|², D the n×n difference matrix of the tree
//! (row b: e_b − e_p(b)). With y_b = √μ_b ω_b, |q̇|² ≤ λmax(D μ⁻¹ Dᵀ) Σ_b μ_b |ω_b|², hence
//!
//! λmin(M(q)) ≥ 1 / λmax(D diag(μ)⁻¹ Dᵀ) for every q.
//!
//! The bound ignores the directions of the axes (its worst case lines every axis up), so it
//! is loose, but it is positive whenever every body has rotational inertia, where the
//! branch-and-bound over the configurations needs M to within about 10⁻³ of its scale over
//! every box and does not certify a positive λmin on arms of six or seven joints. Both are
//! certified; the better one is reported. Every step is rounded outward.

use super::interval::Interval;
use super::linalg::{lambda_min_lower, sym_lambda_max_interval};
use crate::model::Model;

/// The bound of the module documentation, or `None` for a model that is not a tree of
/// revolute joints without mimic joints, or when some body has no rotational inertia
/// about some axis (the bound would be 0).
pub fn lambda_min_floor(model: &Model) -> Option<f64> {
    let bodies = model.tree.as_ref()?.rotational_inertias()?;
    let n = bodies.len();
    if n == 0 || n != model.dof() {
        return None;
    }
    let mut inv_mu = Vec::with_capacity(n);
    for (_, inertia) in &bodies {
        let flat: Vec<f64> = inertia.iter().flatten().copied().collect();
        let mu = lambda_min_lower(&flat, 3);
        if !(mu.is_finite() && mu > 0.0) {
            return None;
        }
        inv_mu.push(Interval::point(1.0) / Interval::point(mu));
    }
    // A = D diag(1/μ) Dᵀ: A_ij = Σ_k D_ik D_jk / μ_k, where row i of D is e_i − e_p(i).
    let row = |i: usize| -> Vec<(usize, f64)> {
        let mut r = vec![(i, 1.0)];
        if let Some(p) = bodies[i].0 {
            r.push((p, -1.0));
        }
        r
    };
    let mut a = vec![Interval::point(0.0); n * n];
    for i in 0..n {
        for j in 0..n {
            for &(k, di) in &row(i) {
                for &(l, dj) in &row(j) {
                    if k == l {
                        a[i * n + j] = a[i * n + j] + inv_mu[k] * Interval::point(di * dj);
                    }
                }
            }
        }
    }
    let lmax = sym_lambda_max_interval(&a, n);
    if !(lmax.is_finite() && lmax > 0.0) {
        return None;
    }
    let floor = (Interval::point(1.0) / Interval::point(lmax)).lo;
    (floor > 0.0).then_some(floor)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chain of links without mass and with isotropic inertia `inertias[k]`, on
    /// parallel axes; the first joint of kind `first` (`continuous` or `prismatic`).
    fn chain(inertias: &[f64], first: &str) -> Model {
        let mut s = String::from("<robot name=\"chain\"><link name=\"l0\"/>");
        for (k, i) in inertias.iter().enumerate() {
            let (kind, limit) = match k {
                0 if first == "prismatic" => (
                    first,
                    "<limit lower=\"0\" upper=\"1\" effort=\"1\" velocity=\"1\"/>",
                ),
                _ => ("continuous", ""),
            };
            s += &format!(
                "<joint name=\"j{k}\" type=\"{kind}\"><parent link=\"l{k}\"/>\
                 <child link=\"l{c}\"/><origin xyz=\"0 0 0.2\"/><axis xyz=\"0 0 1\"/>{limit}\
                 </joint><link name=\"l{c}\"><inertial><mass value=\"0\"/><inertia \
                 ixx=\"{i}\" iyy=\"{i}\" izz=\"{i}\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>\
                 </inertial></link>",
                c = k + 1
            );
        }
        s += "</robot>";
        crate::load_str(&s, std::path::Path::new("c.urdf"), "c.urdf").expect("loads")
    }

    #[test]
    fn a_chain_of_parallel_axes_meets_the_bound() {
        // Massless links with isotropic inertia J on parallel axes: M = J LᵀL with L the
        // lower triangle of ones, and D = L⁻¹, so M = (D μ⁻¹ Dᵀ)⁻¹ — the worst case the
        // bound allows for, and λmin(M) equals the bound.
        let j = 0.02;
        let model = chain(&[j, j, j], "continuous");
        let floor = lambda_min_floor(&model).expect("a bound");
        // M = J Lᵀ L with L lower triangular of ones: M_ik = J (3 − max(i, k)).
        let m = [3.0 * j, 2.0 * j, j, 2.0 * j, 2.0 * j, j, j, j, j];
        let exact = super::super::linalg::sym_eigenvalues(&m, 3)[0];
        assert!(floor <= exact, "{floor} > {exact}");
        assert!(floor >= exact * (1.0 - 1e-12), "{floor} ≪ {exact}");
    }

    #[test]
    fn no_bound_without_rotational_inertia_or_for_prismatic_joints() {
        assert_eq!(lambda_min_floor(&chain(&[0.02, 0.0], "continuous")), None);
        assert!(lambda_min_floor(&chain(&[0.02, 0.01], "continuous")).is_some());
        assert_eq!(lambda_min_floor(&chain(&[0.02, 0.01], "prismatic")), None);
    }
}
