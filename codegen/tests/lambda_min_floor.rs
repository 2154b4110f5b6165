//! The configuration-independent lower bound of λmin{M} (module `bounds::floor`) on the
//! bundled arms and on trees with prismatic and mimic joints: positive, below λmin of the
//! independent reference CRBA at every sampled configuration, and equal to the same
//! formula evaluated from Pinocchio's inertias.

use eldyn_codegen::bounds::floor::lambda_min_floor;
use eldyn_codegen::reference::crba;
use eldyn_codegen::tree::load_description;
use std::path::Path;

fn dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/descriptions")
}

/// λmin of the reference M(q) at `samples` configurations of a fixed pseudo-random
/// sequence over [−π, π]ⁿ.
fn sampled_lambda_min(path: &Path, samples: usize) -> f64 {
    let tree = load_description(path).unwrap();
    let n = tree.dof();
    let mut x = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut lowest = f64::INFINITY;
    for _ in 0..samples {
        let q: Vec<f64> = (0..n)
            .map(|_| std::f64::consts::PI * (2.0 * next() - 1.0))
            .collect();
        let m = crba(&tree, &q).unwrap();
        lowest = lowest.min(m.symmetric_eigen().eigenvalues.min());
    }
    lowest
}

#[test]
fn the_floor_is_positive_and_below_every_sampled_lambda_min_of_the_arms() {
    for (file, share) in [
        ("panda.urdf", 0.1),
        ("ur5.urdf", 0.4),
        ("puma560.dh.toml", 0.7),
    ] {
        let model = eldyn_codegen::load(&dir().join(file), file).unwrap();
        let floor = lambda_min_floor(&model).unwrap_or_else(|| panic!("{file}: no floor"));
        let sampled = sampled_lambda_min(&dir().join(file), 2000);
        assert!(
            floor > 0.0 && floor <= sampled,
            "{file}: {floor} vs {sampled}"
        );
        // Loose where the axes are far from the worst case, but not vacuous.
        assert!(floor >= share * sampled, "{file}: {floor} vs {sampled}");
    }
}

#[test]
fn the_panda_floor_agrees_with_the_formula_on_pinocchios_inertias() {
    // 1/λmax(D diag(μ)⁻¹ Dᵀ) with μ_b the smallest eigenvalue of each body's inertia about
    // its centre of mass as Pinocchio 4.1 reads panda.urdf (numpy, outside the repository).
    let pinocchio = 5.250377245000132e-4;
    let model = eldyn_codegen::load(&dir().join("panda.urdf"), "panda.urdf").unwrap();
    let floor = lambda_min_floor(&model).unwrap();
    assert!(floor <= pinocchio * (1.0 + 1e-12), "{floor}");
    assert!((floor - pinocchio).abs() <= 1e-9 * pinocchio, "{floor}");
}

#[test]
fn trees_with_prismatic_and_mimic_joints_get_a_floor_below_every_sampled_lambda_min() {
    // The bundled arm's fingers slide; the fixtures have sliders in branches, a skewed
    // prismatic axis, mimic joints and a 7-joint arm with twisted origins. Sampled over
    // [−π, π] for sliders too: the floor holds at every q, inside the limits or not.
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/generated");
    for path in [
        dir().join("gripper_arm.urdf"),
        fixtures.join("branched_slider.urdf"),
        fixtures.join("skew_tree.urdf"),
        fixtures.join("mimic_gripper.urdf"),
        fixtures.join("three_finger_hand.urdf"),
        fixtures.join("xarm7_friction.urdf"),
    ] {
        let file = path.file_name().unwrap().to_str().unwrap();
        let model = eldyn_codegen::load(&path, file).unwrap();
        let floor = lambda_min_floor(&model).unwrap_or_else(|| panic!("{file}: no floor"));
        let sampled = sampled_lambda_min(&path, 2000);
        assert!(
            floor > 0.0 && floor <= sampled,
            "{file}: {floor} vs {sampled}"
        );
        assert!(floor >= 0.01 * sampled, "{file}: {floor} vs {sampled}");
    }
    // One slider of mass 2 from the base: M = 2, and the bound is exact.
    let path = fixtures.join("slider1.urdf");
    let floor = lambda_min_floor(&eldyn_codegen::load(&path, "slider1.urdf").unwrap()).unwrap();
    assert!((2.0 * (1.0 - 1e-9)..=2.0).contains(&floor), "{floor}");
}

#[test]
fn a_hand_written_model_gets_no_floor() {
    let pelican = eldyn_codegen::load(&dir().join("pelican.toml"), "pelican.toml").unwrap();
    assert_eq!(lambda_min_floor(&pelican), None, "it is not a tree");
}
