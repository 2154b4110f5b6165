//! Shared helpers of the integration tests: a deterministic random source, paths of the
//! bundled descriptions, and the interpreter view of a generated model.

/// Models generated from `tests/fixtures/generated/` by this crate's build script.
#[allow(missing_docs)]
pub mod generated {
    include!(concat!(env!("OUT_DIR"), "/robots.rs"));
}

/// The bundled arms generated again with their articulated-body forward dynamics
/// (`forward_dynamics_articulated`), by this crate's build script.
#[allow(missing_docs, clippy::all, unused_variables)]
pub mod articulated {
    use eldyn_runtime::nalgebra::SVector;
    use eldyn_runtime::DynamicsError;

    /// The signature of `forward_dynamics_articulated` (and of `forward_dynamics` for a
    /// model `M`): `(model, q, qd, tau) → q̈`.
    pub type ForwardDynamics<M, const N: usize> = fn(
        &M,
        &SVector<f64, N>,
        &SVector<f64, N>,
        &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, DynamicsError>;

    /// `robots/descriptions/gripper_arm.urdf`.
    pub mod gripper_arm {
        include!(concat!(env!("OUT_DIR"), "/gripper_arm_articulated.rs"));
    }
    /// `robots/descriptions/panda.urdf`.
    pub mod panda {
        include!(concat!(env!("OUT_DIR"), "/panda_articulated.rs"));
    }
    /// `robots/descriptions/puma560.dh.toml`.
    pub mod puma560 {
        include!(concat!(env!("OUT_DIR"), "/puma560_articulated.rs"));
    }
    /// `robots/descriptions/ur5.urdf`.
    pub mod ur5 {
        include!(concat!(env!("OUT_DIR"), "/ur5_articulated.rs"));
    }
}

use eldyn_codegen::expr::Evaluator;
use eldyn_codegen::{Dynamics, Model};
use std::path::PathBuf;

/// SplitMix64: a small deterministic generator, so failures reproduce.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator with the given seed.
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

/// The workspace root.
pub fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Path of a bundled description, e.g. `description("pelican.toml")`.
pub fn description(file: &str) -> PathBuf {
    workspace().join("robots/descriptions").join(file)
}

/// A description loaded into the symbolic model, with its derived dynamics.
pub struct Symbolic {
    /// The model.
    pub model: Model,
    /// Its derived quantities.
    pub dynamics: Dynamics,
}

impl Symbolic {
    /// Loads a bundled description.
    pub fn load(file: &str) -> Symbolic {
        let display = format!("robots/descriptions/{file}");
        let mut model =
            eldyn_codegen::load(&description(file), &display).unwrap_or_else(|d| panic!("{d}"));
        let dynamics = model.dynamics();
        Symbolic { model, dynamics }
    }

    /// Loads a description of `tests/fixtures/generated/`, shown as
    /// `tests/fixtures/generated/<file>` (as the build script shows it).
    pub fn load_fixture(file: &str) -> Symbolic {
        let display = format!("tests/fixtures/generated/{file}");
        let mut model = eldyn_codegen::load(&workspace().join(&display), &display)
            .unwrap_or_else(|d| panic!("{d}"));
        let dynamics = model.dynamics();
        Symbolic { model, dynamics }
    }

    /// Friction f(q̇) = viscous·q̇ + coulomb·sign(q̇) of the description, sign(0) = 0.
    pub fn friction(&self, qd: &[f64]) -> Vec<f64> {
        self.model
            .coordinates
            .iter()
            .zip(qd)
            .map(|(c, &v)| {
                let sign = if v > 0.0 {
                    1.0
                } else if v < 0.0 {
                    -1.0
                } else {
                    0.0
                };
                c.viscous * v + c.coulomb * sign
            })
            .collect()
    }

    /// Number of coordinates.
    pub fn n(&self) -> usize {
        self.model.dof()
    }

    /// Evaluates `outputs` with the interpreter at (q, q̇, v, a).
    pub fn eval(
        &self,
        outputs: &[eldyn_codegen::expr::NodeId],
        q: &[f64],
        qd: &[f64],
        v: &[f64],
        a: &[f64],
    ) -> Vec<f64> {
        let mut vars = self.model.assignment(q, qd);
        for (i, &id) in self.dynamics.v.iter().enumerate() {
            vars[id.index()] = v[i];
        }
        for (i, &id) in self.dynamics.a.iter().enumerate() {
            vars[id.index()] = a[i];
        }
        Evaluator::new(&self.model.graph, outputs).eval(&self.model.graph, &vars)
    }

    /// A random state within the coordinate limits (revolute coordinates in [−π, π] when
    /// unlimited, others in [−2, 2]) and velocities in [−3, 3].
    pub fn random_state(&self, rng: &mut Rng) -> (Vec<f64>, Vec<f64>) {
        let q = self
            .model
            .coordinates
            .iter()
            .map(|c| match c.limits {
                Some((lo, hi)) => rng.uniform(lo, hi),
                None => rng.uniform(-std::f64::consts::PI, std::f64::consts::PI),
            })
            .collect();
        let qd = (0..self.n()).map(|_| rng.uniform(-3.0, 3.0)).collect();
        (q, qd)
    }
}

/// The models shipped in `robots/descriptions`. Tests that name modules one by one cover
/// these; a description dropped in beside them is a module too (in
/// `eldyn_robots::MODULE_NAMES`), covered by the tests that iterate over every module.
pub const BUNDLED: [&str; 9] = [
    "boom_crane",
    "citedi",
    "gripper_arm",
    "panda",
    "pelican",
    "pelican_urdf",
    "pendulum",
    "puma560",
    "ur5",
];

/// Asserts that a test's list of modules is the shipped set, and that every shipped model
/// is a module.
pub fn assert_lists_the_bundled_models(listed: &[&str]) {
    let mut listed = listed.to_vec();
    listed.sort_unstable();
    assert_eq!(listed, BUNDLED, "list every bundled model");
    for name in BUNDLED {
        assert!(
            eldyn_robots::MODULE_NAMES.contains(&name),
            "{name} is bundled"
        );
    }
}

/// Whether any joint origin of `tree` has a rotation entry within 1e-10 of 0 or ±1 without
/// being exactly that: the generated code snaps such entries (a right angle written with a
/// dozen digits), the numeric reference reads them as written.
pub fn has_snapped_rotations(tree: &eldyn_codegen::tree::RigidBodyTree) -> bool {
    tree.bodies.iter().any(|b| {
        b.joint.origin.rotation.iter().flatten().any(|&x| {
            [0.0f64, 1.0, -1.0]
                .iter()
                .any(|&e| x != e && (x - e).abs() <= 1e-10)
        })
    })
}

/// Asserts `|got_i − want_i| ≤ tol · max(1, max_j |want_j|)` for every entry: relative to
/// the largest entry, so that a small entry that is a sum of far larger terms is held to
/// the precision of those terms.
pub fn assert_within_largest(what: &str, robot: &str, got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len());
    let scale = want.iter().fold(1.0f64, |a, x| a.max(x.abs()));
    for (i, (a, b)) in got.iter().zip(want).enumerate() {
        assert!(
            (a - b).abs() <= tol * scale,
            "{robot}: {what}[{i}] = {a}, reference {b} (scale {scale})"
        );
    }
}

/// `|a − b| ≤ tol · max(1, |a|, |b|)`: relative for large values, absolute near zero.
pub fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * 1f64.max(a.abs()).max(b.abs())
}

/// Friction of the reference tree's joints on the coordinates: damping·ẋ + friction·sign(ẋ)
/// at every joint (sign(0) = 0), with ẋ the joint's rate (a mimic joint's is a·q̇ of the
/// coordinate it follows), brought onto the coordinates by virtual work.
pub fn tree_friction(tree: &eldyn_codegen::tree::RigidBodyTree, qd: &[f64]) -> Vec<f64> {
    let per_joint: Vec<f64> = tree
        .bodies
        .iter()
        .zip(tree.joint_rates(qd))
        .map(|(b, v)| {
            let sign = if v == 0.0 { 0.0 } else { v.signum() };
            b.joint.damping * v + b.joint.friction * sign
        })
        .collect();
    tree.coordinate_forces(&per_joint)
}

/// The coordinates whose row of `m` (n×n, row-major) is exactly zero: those that move no
/// mass (see `Model::massless_coordinates`), for which forward dynamics and `solve_mass`
/// must fail with a zero pivot rather than return numbers. Empty for the bundled models.
pub fn zero_rows(m: &[f64], n: usize) -> Vec<usize> {
    (0..n)
        .filter(|&k| m[k * n..(k + 1) * n].iter().all(|&x| x == 0.0))
        .collect()
}
