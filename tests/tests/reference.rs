//! Generated dynamics of every bundled tree robot (URDF and DH) against the independent
//! numeric reference (Featherstone's RNEA and CRBA in `eldyn_codegen::reference`).

use eldyn_codegen::reference::{coriolis_matrix_fd, coriolis_vector, crba, gravity_vector, rnea};
use eldyn_codegen::tree::{load_description, RigidBodyTree};
use eldyn_runtime::DynModel;
use eldyn_tests::{assert_within_largest, has_snapped_rotations, tree_friction, Rng, Symbolic};

const STATES: usize = 200;

fn trees() -> Vec<(&'static dyn DynModel, RigidBodyTree, Symbolic)> {
    let mut out = Vec::new();
    for (h, src) in eldyn_robots::MODELS.iter().zip(eldyn_robots::SOURCES) {
        if !(src.ends_with(".urdf") || src.ends_with(".dh.toml")) {
            continue;
        }
        let file = src.trim_start_matches("robots/descriptions/");
        let tree =
            load_description(eldyn_tests::description(file)).unwrap_or_else(|e| panic!("{e}"));
        out.push((*h, tree, Symbolic::load(file)));
    }
    assert!(out.len() >= 5, "bundled trees: {}", out.len());
    out
}

#[test]
fn generated_dynamics_equal_the_reference_rnea_and_crba() {
    for (h, tree, sym) in trees() {
        let n = h.dof();
        // The generated code snaps origin rotations within 1e-10 of a right angle, the
        // reference reads them as written: a published arm whose right angles have 11
        // digits (MATLAB's iiwa 7) differs by up to 2e-10 of the largest entry, so such
        // trees get 1e-9, as in codegen/tests/random_trees.rs.
        let tol = if has_snapped_rotations(&tree) {
            1e-9
        } else {
            1e-10
        };
        let mut rng = Rng::new(77);
        for _ in 0..STATES {
            let (q, qd) = sym.random_state(&mut rng);
            let qdd: Vec<f64> = (0..n).map(|_| rng.uniform(-3.0, 3.0)).collect();
            let mut m = vec![0.0; n * n];
            h.mass_matrix(&q, &mut m).unwrap();
            let m_ref = crba(&tree, &q).unwrap();
            let m_ref: Vec<f64> = (0..n * n).map(|k| m_ref[(k / n, k % n)]).collect();
            assert_within_largest("M", h.name(), &m, &m_ref, tol);

            let mut c = vec![0.0; n * n];
            h.coriolis(&q, &qd, &mut c).unwrap();
            let cqd: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| c[i * n + j] * qd[j]).sum())
                .collect();
            assert_within_largest(
                "C q̇",
                h.name(),
                &cqd,
                &coriolis_vector(&tree, &q, &qd).unwrap(),
                tol,
            );

            let mut g = vec![0.0; n];
            h.gravity(&q, &mut g).unwrap();
            assert_within_largest("g", h.name(), &g, &gravity_vector(&tree, &q).unwrap(), tol);

            let mut tau = vec![0.0; n];
            h.inverse_dynamics(&q, &qd, &qdd, &mut tau).unwrap();
            // τ includes the joints' friction (URDF <dynamics damping friction>), which the
            // rigid-body reference does not model: add it to the reference.
            let mut want = rnea(&tree, &q, &qd, &qdd).unwrap();
            for (w, f) in want.iter_mut().zip(tree_friction(&tree, &qd)) {
                *w += f;
            }
            assert_within_largest("τ", h.name(), &tau, &want, tol);
        }
    }
}

#[test]
fn generated_christoffel_coriolis_equals_finite_differences_of_the_reference_mass_matrix() {
    for (h, tree, sym) in trees() {
        let n = h.dof();
        let mut rng = Rng::new(78);
        for _ in 0..STATES {
            let (q, qd) = sym.random_state(&mut rng);
            let mut c = vec![0.0; n * n];
            h.coriolis(&q, &qd, &mut c).unwrap();
            let fd = coriolis_matrix_fd(&tree, &q, &qd, 1e-5).unwrap();
            let fd: Vec<f64> = (0..n * n).map(|k| fd[(k / n, k % n)]).collect();
            assert_within_largest("C", h.name(), &c, &fd, 1e-7);
        }
    }
}

#[test]
fn urdf_dynamics_elements_become_joint_friction() {
    let tree = load_description(eldyn_tests::description("gripper_arm.urdf")).unwrap();
    assert!(
        tree.bodies.iter().any(|b| b.joint.damping > 0.0),
        "gripper_arm.urdf has a <dynamics damping>"
    );
    let sym = Symbolic::load("gripper_arm.urdf");
    for (c, b) in sym.model.coordinates.iter().zip(&tree.bodies) {
        assert_eq!(
            (c.viscous, c.coulomb),
            (b.joint.damping, b.joint.friction),
            "{}",
            c.name
        );
    }
}

#[test]
fn pelican_urdf_and_pelican_toml_give_the_same_model() {
    let toml = eldyn_robots::find("pelican").unwrap();
    let urdf = eldyn_robots::find("pelican_urdf").unwrap();
    let sym = Symbolic::load("pelican.toml");
    let mut rng = Rng::new(79);
    let mut offset: Option<f64> = None;
    for _ in 0..1000 {
        let (q, qd) = sym.random_state(&mut rng);
        let qdd = [rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)];
        let eval = |h: &dyn DynModel| {
            let (mut m, mut c, mut g, mut tau) =
                (vec![0.0; 4], vec![0.0; 4], vec![0.0; 2], vec![0.0; 2]);
            h.mass_matrix(&q, &mut m).unwrap();
            h.coriolis(&q, &qd, &mut c).unwrap();
            h.gravity(&q, &mut g).unwrap();
            h.inverse_dynamics(&q, &qd, &qdd, &mut tau).unwrap();
            let ke = h.kinetic_energy(&q, &qd).unwrap();
            let pe = h.potential_energy(&q).unwrap();
            (m, c, g, tau, ke, pe)
        };
        let (a, b) = (eval(toml), eval(urdf));
        assert_within_largest("M", "pelican", &b.0, &a.0, 1e-12);
        assert_within_largest("C", "pelican", &b.1, &a.1, 1e-12);
        assert_within_largest("g", "pelican", &b.2, &a.2, 1e-12);
        assert_within_largest("τ", "pelican", &b.3, &a.3, 1e-12);
        assert_within_largest("T", "pelican", &[b.4], &[a.4], 1e-12);
        // U may differ by a constant (where the potential is zero): the difference is fixed.
        let d = b.5 - a.5;
        let d0 = *offset.get_or_insert(d);
        assert!(
            (d - d0).abs() < 1e-12,
            "U differs by a non-constant: {d} vs {d0}"
        );
    }
}
