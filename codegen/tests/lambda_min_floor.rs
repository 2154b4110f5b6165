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

/// The floor of the description at `path` is positive, below λmin of the reference M at
/// `samples` configurations and not vacuous (at least 1 % of the smallest).
fn floor_holds(path: &Path, samples: usize) {
    let file = path.file_name().unwrap().to_str().unwrap();
    let model = eldyn_codegen::load(path, file).unwrap();
    let floor = lambda_min_floor(&model).unwrap_or_else(|| panic!("{file}: no floor"));
    let sampled = sampled_lambda_min(path, samples);
    assert!(
        floor > 0.0 && floor <= sampled,
        "{file}: {floor} vs {sampled}"
    );
    assert!(floor >= 0.01 * sampled, "{file}: {floor} vs {sampled}");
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
        floor_holds(&path, 2000);
    }
    // One slider of mass 2 from the base: M = 2, and the bound is exact.
    let path = fixtures.join("slider1.urdf");
    let floor = lambda_min_floor(&eldyn_codegen::load(&path, "slider1.urdf").unwrap()).unwrap();
    assert!((2.0 * (1.0 - 1e-9)..=2.0).contains(&floor), "{floor}");
}

/// `urdf` written to a scratch file named `name`.
fn scratch(name: &str, urdf: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("eldyn-floor-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, urdf).unwrap();
    path
}

/// A link of mass `m` (0 for none) with isotropic inertia `i` and its centre at `com`.
fn link(name: &str, m: f64, i: f64, com: &str) -> String {
    format!(
        "<link name=\"{name}\"><inertial><origin xyz=\"{com}\"/><mass value=\"{m}\"/>\
         <inertia ixx=\"{i}\" iyy=\"{i}\" izz=\"{i}\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>\
         </inertial></link>"
    )
}

/// A joint of `kind` from `parent` to `child` at `xyz` about `axis`.
fn joint(kind: &str, parent: &str, child: &str, xyz: &str, axis: &str) -> String {
    format!(
        "<joint name=\"{child}_joint\" type=\"{kind}\"><parent link=\"{parent}\"/>\
         <child link=\"{child}\"/><origin xyz=\"{xyz}\" rpy=\"0.1 -0.2 0.3\"/>\
         <axis xyz=\"{axis}\"/><limit lower=\"-0.5\" upper=\"0.5\" effort=\"1\" velocity=\"1\"/>\
         </joint>"
    )
}

#[test]
fn sliders_on_turning_and_massless_links_get_a_floor_below_every_sampled_lambda_min() {
    // A mobile torso: a massless link turning on the base (its origin stays on the axis),
    // a lift sliding on it, a head turning and tilting on the lift with a slider beside.
    let torso = format!(
        "<robot name=\"torso\"><link name=\"base\"/>{}{}{}{}{}{}{}{}{}{}</robot>",
        joint("revolute", "base", "spin", "0.1 0 0", "0 0 1"),
        link("spin", 0.0, 0.0, "0 0 0"),
        joint("prismatic", "spin", "lift", "0.05 0.02 0.3", "0 0 1"),
        link("lift", 8.0, 0.3, "0.01 -0.02 0.25"),
        joint("revolute", "lift", "pan", "0 0.1 0.6", "0 0 1"),
        link("pan", 2.0, 0.01, "0.03 0.01 0.04"),
        joint("revolute", "pan", "tilt", "0.1 0 0.05", "0 1 0"),
        link("tilt", 0.9, 0.004, "0.01 0 0.01"),
        joint("prismatic", "pan", "slide", "0 0.2 0", "0.6 0 0.8"),
        link("slide", 0.5, 0.002, "0.1 0.05 0"),
    );
    // A slider carried far across its slide by a light turning body: the lever decides.
    let turret = format!(
        "<robot name=\"turret\"><link name=\"base\"/>{}{}{}{}</robot>",
        joint("continuous", "base", "turret", "0 0 0", "0 0 1"),
        link("turret", 0.2, 0.001, "0.05 0 0"),
        joint("prismatic", "turret", "arm", "0 0 0.2", "1 0 0"),
        link("arm", 1.0, 0.001, "0 1 0"),
    );
    for (name, urdf) in [("torso.urdf", torso), ("turret.urdf", turret)] {
        floor_holds(&scratch(name, &urdf), 4000);
    }
}

#[test]
fn a_slider_without_limits_leaves_lambda_min_to_the_floor() {
    // The slide has no limits: the search has nothing to bound λmin over and λmax is
    // unbounded, while the floor holds at every q.
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/unlimited/telescope.dh.toml");
    let mut model = eldyn_codegen::load(&path, "telescope.dh.toml").unwrap();
    let floor = lambda_min_floor(&model).expect("a floor");
    let dynamics = model.dynamics();
    let b = eldyn_codegen::bounds::compute_bounds(
        &model,
        &dynamics,
        &eldyn_codegen::bounds::BoundsOptions {
            max_boxes: 50,
            ..Default::default()
        },
    );
    assert!(
        b.tight.lambda_max.certified().is_none(),
        "{:?}",
        b.tight.lambda_max
    );
    let eldyn_codegen::bounds::Value::Certified { certified, sampled } = b.tight.lambda_min else {
        panic!("λmin: {:?}", b.tight.lambda_min)
    };
    assert_eq!(certified, floor);
    // Sampled at the slide's zero, and no configuration goes below the floor.
    assert!(floor <= sampled, "{floor} {sampled}");
    floor_holds(&path, 2000);
}

#[test]
fn a_hand_written_model_gets_no_floor() {
    let pelican = eldyn_codegen::load(&dir().join("pelican.toml"), "pelican.toml").unwrap();
    assert_eq!(lambda_min_floor(&pelican), None, "it is not a tree");
}
