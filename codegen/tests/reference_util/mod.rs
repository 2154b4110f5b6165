//! Helpers shared by the integration tests that check models against the reference.
#![allow(dead_code)]

use eldyn_codegen::dh::load_dh;
use eldyn_codegen::expr::Evaluator;
use eldyn_codegen::reference::{coriolis_vector, crba, gravity_vector};
use eldyn_codegen::tree::RigidBodyTree;
use eldyn_codegen::urdf::{load_urdf, parse_urdf};
use std::path::Path;

/// Deterministic splitmix64 generator (no external crates).
pub struct Rng(u64);

impl Rng {
    /// Seeded generator.
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in 0..n.
    pub fn below(&mut self, n: usize) -> usize {
        ((self.unit() * n as f64) as usize).min(n - 1)
    }

    /// A vector of `n` values uniform in [lo, hi).
    pub fn vec(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.range(lo, hi)).collect()
    }
}

/// Path of a bundled description.
pub fn desc(name: &str) -> String {
    format!(
        "{}/../robots/descriptions/{name}",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// Path of a test fixture.
pub fn fixture(rel: &str) -> String {
    format!("{}/tests/fixtures/{rel}", env!("CARGO_MANIFEST_DIR"))
}

/// Every bundled robot, parsed.
pub fn bundled() -> Vec<RigidBodyTree> {
    let mut out = Vec::new();
    for f in ["pelican.urdf", "ur5.urdf", "panda.urdf", "gripper_arm.urdf"] {
        out.push(load_urdf(desc(f)).unwrap_or_else(|e| panic!("{e}")));
    }
    out.push(load_dh(desc("puma560.dh.toml")).unwrap_or_else(|e| panic!("{e}")));
    out
}

/// A random configuration: within limits where given, else in [-π, π].
pub fn random_q(tree: &RigidBodyTree, rng: &mut Rng) -> Vec<f64> {
    tree.bodies
        .iter()
        .map(|b| match b.joint.limits {
            Some((lo, hi)) if hi > lo => rng.range(lo, hi),
            _ => rng.range(-std::f64::consts::PI, std::f64::consts::PI),
        })
        .collect()
}

/// Max-abs difference of two slices.
pub fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Each entry of `got` within `tolerance` × the largest entry of `want` (or 1) of `want`;
/// `context` (the description, say) ends the message of a failure.
pub fn assert_close(what: &str, got: &[f64], want: &[f64], tolerance: f64, context: &str) {
    assert_eq!(got.len(), want.len(), "{what}");
    let scale = want.iter().fold(1.0f64, |a, x| a.max(x.abs()));
    for (i, (a, b)) in got.iter().zip(want).enumerate() {
        assert!(
            (a - b).abs() <= tolerance * scale,
            "{what}[{i}] = {a}, reference {b} (difference {:e}){context}",
            a - b
        );
    }
}

/// M, C q̇ and g of the model of the URDF text `urdf`, by the graph interpreter, against
/// the reference CRBA and RNEA on the parsed tree at 20 states, to `tolerance` relative.
pub fn agrees_with_the_reference(urdf: &str, tolerance: f64) {
    let mut model = eldyn_codegen::load_str(urdf, Path::new("t.urdf"), "t.urdf").unwrap();
    let dynamics = model.dynamics();
    let tree = parse_urdf(urdf, "t.urdf").unwrap();
    let n = tree.dof();
    let mut em = Evaluator::new(&model.graph, &model.mass);
    let mut ec = Evaluator::new(&model.graph, &dynamics.coriolis);
    let mut eg = Evaluator::new(&model.graph, &dynamics.gravity);
    let mut vars = model.graph.default_assignment();
    for s in 0..20 {
        let q: Vec<f64> = (0..n)
            .map(|i| (0.7 * (s * n + i) as f64).sin() * 2.5)
            .collect();
        let qd: Vec<f64> = (0..n).map(|i| (1.3 * (s * n + i) as f64).cos()).collect();
        for i in 0..n {
            vars[model.q[i].index()] = q[i];
            vars[model.qd[i].index()] = qd[i];
        }
        let m = em.eval(&model.graph, &vars);
        let mr = crba(&tree, &q).unwrap();
        let mr: Vec<f64> = (0..n * n).map(|k| mr[(k / n, k % n)]).collect();
        assert_close("M", &m, &mr, tolerance, "");
        let c = ec.eval(&model.graph, &vars);
        let cq: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| c[i * n + j] * qd[j]).sum())
            .collect();
        let cr = coriolis_vector(&tree, &q, &qd).unwrap();
        assert_close("C q̇", &cq, &cr, tolerance, "");
        let g = eg.eval(&model.graph, &vars);
        let gr = gravity_vector(&tree, &q).unwrap();
        assert_close("g", &g, &gr, tolerance, "");
    }
}
