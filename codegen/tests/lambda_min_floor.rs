//! The configuration-independent lower bound of λmin{M} (module `bounds::floor`) on the
//! bundled arms: positive, below λmin of the independent reference CRBA at every sampled
//! configuration, and equal to the same formula evaluated from Pinocchio's inertias.

use eldyn_codegen::bounds::floor::lambda_min_floor;
use eldyn_codegen::reference::crba;
use eldyn_codegen::tree::load_description;
use std::path::Path;

fn dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/descriptions")
}

/// λmin of the reference M(q) at `samples` configurations of a fixed pseudo-random
/// sequence over [−π, π]ⁿ.
fn sampled_lambda_min(file: &str, samples: usize) -> f64 {
    let tree = load_description(dir().join(file)).unwrap();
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
        let sampled = sampled_lambda_min(file, 2000);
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
fn trees_with_prismatic_or_mimic_joints_get_no_floor() {
    let model = eldyn_codegen::load(&dir().join("gripper_arm.urdf"), "gripper_arm.urdf").unwrap();
    assert_eq!(lambda_min_floor(&model), None);
    let pelican = eldyn_codegen::load(&dir().join("pelican.toml"), "pelican.toml").unwrap();
    assert_eq!(
        lambda_min_floor(&pelican),
        None,
        "a hand-written model is not a tree"
    );
}
