//! A lower bound of λmin{M} that holds at every configuration of a tree of revolute and
//! prismatic joints, from the bodies' masses, rotational inertias and joint geometry alone.
//!
//! The kinetic energy of body b is ½ m_b |v_b|² + ½ ω_bᵀ Ī_b ω_b, with v_b the velocity of
//! its centre of mass and Ī_b its inertia about it, so
//!
//! q̇ᵀ M(q) q̇ ≥ Σ_b (μ_b |ω_b|² + m_b |v_b|²),  μ_b = λmin(Ī_b).
//!
//! Each coordinate's joint bounds its rate by the motions of its body b and of the
//! parent p (zero on the base), with the joint axis z a unit vector:
//!
//! - revolute: ω_b = ω_p + z q̇, so |q̇| ≤ |ω_b| + |ω_p|;
//! - prismatic: ω_b = ω_p and v_b = v_p + ω_p × r + z q̇, with r the offset from the
//!   parent's centre of mass to the body's. The offset changes with the joint, but only
//!   along z, so zᵀ(ω_p × r) = ω_pᵀ ℓ with ℓ = r × z constant:
//!   |q̇| ≤ |v_b| + |v_p| + |ℓ| |ω_p|.
//!
//! Bodies joined by sliders share one angular velocity, so its weight is the sum of their
//! μ_b (and below a chain of sliders from the fixed base it is zero, and drops out). For a
//! parent without mass on a revolute joint from the base, the velocity of its frame origin,
//! which lies on that joint's axis and is zero, takes the place of v_p, and r starts there.
//! A joint that mimics another coordinate needs no row: the bodies it moves only add
//! kinetic energy. With B the n × 2N matrix of these coefficients on y = (|ω_b|, |v_b|)_b and
//! W the diagonal of the weights μ_b and m_b, |q̇|² ≤ |B y|² ≤ λmax(B W⁻¹ Bᵀ) yᵀ W y, hence
//!
//! λmin(M(q)) ≥ 1 / λmax(B W⁻¹ Bᵀ) for every q.
//!
//! For revolute joints alone, B is the difference matrix of the tree (row b: e_b + e_p(b),
//! which has the singular values of e_b − e_p(b)), and the bound is the exact λmin of a
//! chain of massless links with isotropic inertias on parallel axes; for sliders in series
//! from the base on parallel axes, wherever their centres of mass, it is the exact λmin of
//! that chain of masses. Otherwise the bound ignores the directions of the axes (its
//! worst case lines every one up), so it is loose, but it is positive whenever every
//! weight it needs is, where the branch-and-bound over the configurations needs M to
//! within about 10⁻³ of its scale over every box and does not certify a positive λmin on
//! arms of six or seven joints. Both are certified; the better one is reported. Every step
//! is rounded outward, and the result is lowered by a relative 10⁻¹⁰ for the rotations of
//! the generated model, which are orthonormal only to rounding (to 10⁻¹³ where entries are
//! snapped).
//!
//! Weights must be positive where they are needed: where a coordinate's body, or a
//! slider's parent, has no mass or no rotational inertia about some axis that the rules
//! above do not make up for, there is no bound from here (`None`).

use super::interval::Interval;
use super::linalg::{
    lambda_min_lower, sym_lambda_max_interval, vector_norm_lower, vector_norm_upper,
};
use crate::model::{FloorBody, Model};

/// The relative margin for rotations that are orthonormal to rounding only.
const ORTHONORMAL_MARGIN: f64 = 1e-10;

/// The bound of the module documentation, or `None` for a model that is not a tree, or
/// when a weight it needs is not positive (the bound would be 0).
pub fn lambda_min_floor(model: &Model) -> Option<f64> {
    let bodies = model.tree.as_ref()?.floor_bodies();
    floor_of(&bodies, model.dof())
}

/// The bound for `bodies` with `n` coordinates.
fn floor_of(bodies: &[FloorBody], n: usize) -> Option<f64> {
    if n == 0 {
        return None;
    }
    let p = Interval::point;
    // Bodies joined by sliders turn together: the angular velocity of body b is that of
    // body spin[b], or zero (`None`) below a chain of sliders from the fixed base.
    let mut spin: Vec<Option<usize>> = Vec::with_capacity(bodies.len());
    for (b, body) in bodies.iter().enumerate() {
        let s = match (body.prismatic, body.parent) {
            (false, _) => Some(b),
            (true, Some(parent)) => *spin.get(parent)?,
            (true, None) => None,
        };
        spin.push(s);
    }
    // Column 2s is |ω| of the bodies turning with body s, column 2b + 1 is |v_b|.
    let mut rows: Vec<Vec<(usize, Interval)>> = vec![Vec::new(); n];
    let mut seen = vec![false; n];
    for (b, body) in bodies.iter().enumerate() {
        let Some(k) = body.coordinate else { continue };
        if k >= n || seen[k] {
            return None;
        }
        seen[k] = true;
        let z = body.axis.map(p);
        let norm = vector_norm_lower(&z);
        if norm.is_nan() || norm <= 0.0 {
            return None;
        }
        // 1/|z|: the rate is the component along the unit axis, divided by |z|.
        let unit = p(1.0) / p(norm);
        let row = &mut rows[k];
        if body.prismatic {
            row.push((2 * b + 1, unit));
            if let Some(parent) = body.parent {
                let pb = &bodies[parent];
                // The parent's point whose velocity enters: its centre of mass, or, for a
                // massless parent on a revolute joint from the base, its frame origin,
                // which lies on that joint's axis and does not move.
                let anchored = pb.mass == 0.0 && !pb.prismatic && pb.parent.is_none();
                let point = if anchored { [0.0; 3] } else { pb.com };
                if !anchored {
                    row.push((2 * parent + 1, unit));
                }
                if let Some(s) = spin[parent] {
                    let lever = p(lever(body, &point, &z)) / p(norm);
                    row.push((2 * s, lever * unit));
                }
            }
        } else {
            row.push((2 * b, unit));
            if let Some(s) = body.parent.and_then(|parent| spin[parent]) {
                row.push((2 * s, unit));
            }
        }
    }
    if seen.contains(&false) {
        return None;
    }
    // The inverse weight of every column a row uses.
    let mut inv_w = vec![None; 2 * bodies.len()];
    for &(c, coefficient) in rows.iter().flatten() {
        if coefficient.hi == 0.0 || inv_w[c].is_some() {
            continue;
        }
        let w = if c % 2 == 0 {
            // Σ λmin(Ī) over the bodies that turn together.
            let turning = bodies.iter().zip(&spin).filter(|(_, s)| **s == Some(c / 2));
            let mu = turning.map(|(body, _)| {
                let flat: Vec<f64> = body.inertia.iter().flatten().copied().collect();
                p(lambda_min_lower(&flat, 3))
            });
            mu.reduce(|a, b| a + b).map_or(0.0, |w| w.lo)
        } else {
            bodies[c / 2].mass
        };
        if !(w.is_finite() && w > 0.0) {
            return None;
        }
        inv_w[c] = Some(p(1.0) / p(w));
    }
    // A = B W⁻¹ Bᵀ.
    let mut a = vec![p(0.0); n * n];
    for i in 0..n {
        for j in 0..n {
            for &(c, bi) in &rows[i] {
                for &(d, bj) in &rows[j] {
                    if c == d {
                        if let Some(iw) = inv_w[c] {
                            a[i * n + j] = a[i * n + j] + bi * bj * iw;
                        }
                    }
                }
            }
        }
    }
    let lmax = sym_lambda_max_interval(&a, n);
    if !(lmax.is_finite() && lmax > 0.0) {
        return None;
    }
    let floor = (p(1.0) / p(lmax) * p(1.0 - ORTHONORMAL_MARGIN)).lo;
    (floor > 0.0).then_some(floor)
}

/// An upper bound of |ℓ| = |r × z| for a prismatic body: r the offset from the parent's
/// `point` (its centre of mass or its frame origin) to the body's centre of mass at zero
/// displacement, in the joint frame, Rᵀ(t − point) + c_b with the joint frame (R, t) in
/// the parent's frame.
fn lever(body: &FloorBody, point: &[f64; 3], z: &[Interval; 3]) -> f64 {
    let p = Interval::point;
    let d: [Interval; 3] = std::array::from_fn(|a| p(body.translation[a]) - p(point[a]));
    let r: [Interval; 3] = std::array::from_fn(|a| {
        (0..3).fold(p(body.com[a]), |acc, k| acc + p(body.rotation[k][a]) * d[k])
    });
    let l = [
        r[1] * z[2] - r[2] * z[1],
        r[2] * z[0] - r[0] * z[2],
        r[0] * z[1] - r[1] * z[0],
    ];
    vector_norm_upper(&l)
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
        // Less the margin for rotations orthonormal to rounding only.
        assert!(floor >= exact * (1.0 - 1e-9), "{floor} ≪ {exact}");
    }

    #[test]
    fn no_bound_where_a_needed_weight_is_zero() {
        assert_eq!(lambda_min_floor(&chain(&[0.02, 0.0], "continuous")), None);
        assert!(lambda_min_floor(&chain(&[0.02, 0.01], "continuous")).is_some());
        // The links have no mass: nothing bounds the slider's rate.
        assert_eq!(lambda_min_floor(&chain(&[0.02, 0.01], "prismatic")), None);
    }

    /// Sliders in series along z from the base, body k with its centre of mass at
    /// (k x, y, z): M is the matrix of the masses beyond each joint whatever the centres.
    fn sliders(masses: &[f64], com: [f64; 3]) -> Model {
        let mut s = String::from("<robot name=\"s\"><link name=\"l0\"/>");
        for (k, m) in masses.iter().enumerate() {
            s += &format!(
                "<joint name=\"j{k}\" type=\"prismatic\"><parent link=\"l{k}\"/>\
                 <child link=\"l{c}\"/><origin xyz=\"0 0 0.3\"/><axis xyz=\"0 0 1\"/>\
                 <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\
                 <link name=\"l{c}\"><inertial><origin xyz=\"{x} {y} {z}\"/>\
                 <mass value=\"{m}\"/><inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" \
                 ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>",
                c = k + 1,
                x = com[0] * k as f64,
                y = com[1],
                z = com[2],
            );
        }
        s += "</robot>";
        crate::load_str(&s, std::path::Path::new("s.urdf"), "s.urdf").expect("loads")
    }

    #[test]
    fn sliders_on_one_axis_meet_the_bound() {
        // M_ik = Σ_{b ≥ max(i, k)} m_b: the inverse of B W⁻¹ Bᵀ up to signs.
        let m = [2.0, 1.5, 0.5];
        let floor = lambda_min_floor(&sliders(&m, [0.0, 0.0, 0.1])).expect("a bound");
        let mm = [4.0, 2.0, 0.5, 2.0, 2.0, 0.5, 0.5, 0.5, 0.5];
        let exact = super::super::linalg::sym_eigenvalues(&mm, 3)[0];
        assert!(floor <= exact, "{floor} > {exact}");
        assert!(floor >= exact * (1.0 - 1e-9), "{floor} ≪ {exact}");
    }

    #[test]
    fn below_sliders_from_the_base_nothing_turns_and_the_lever_drops_out() {
        // Centres of mass off the axes change nothing: no body of the chain can turn.
        let m = [2.0, 1.5, 0.5];
        let on = lambda_min_floor(&sliders(&m, [0.0, 0.0, 0.1])).unwrap();
        let off = lambda_min_floor(&sliders(&m, [0.5, 0.0, 0.1])).unwrap();
        assert_eq!(on, off);
    }

    /// A body of mass 3 turning about z from the base, and a slider of mass 1 along x on
    /// it, its centre of mass `y` off the slide.
    fn turret(y: f64) -> Model {
        let s = format!(
            "<robot name=\"t\"><link name=\"base\"/>\
             <joint name=\"turn\" type=\"continuous\"><parent link=\"base\"/>\
             <child link=\"turret\"/><axis xyz=\"0 0 1\"/></joint>\
             <link name=\"turret\"><inertial><origin xyz=\"0.1 0 0\"/><mass value=\"3\"/>\
             <inertia ixx=\"0.05\" iyy=\"0.05\" izz=\"0.05\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>\
             </inertial></link>\
             <joint name=\"slide\" type=\"prismatic\"><parent link=\"turret\"/>\
             <child link=\"arm\"/><origin xyz=\"0 0 0.2\"/><axis xyz=\"1 0 0\"/>\
             <limit lower=\"0\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\
             <link name=\"arm\"><inertial><origin xyz=\"0 {y} 0\"/><mass value=\"1\"/>\
             <inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>\
             </inertial></link></robot>"
        );
        crate::load_str(&s, std::path::Path::new("t.urdf"), "t.urdf").expect("loads")
    }

    #[test]
    fn a_slider_on_a_turning_body_pays_for_its_lever() {
        // |ℓ| = |(t − c_p + c_b) × x| grows with the offset across the slide.
        let near = lambda_min_floor(&turret(0.0)).unwrap();
        let far = lambda_min_floor(&turret(0.5)).unwrap();
        assert!(0.0 < far && far < near, "{far} {near}");
    }
}
