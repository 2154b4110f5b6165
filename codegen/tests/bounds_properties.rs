//! The certified bounds of every bundled Lagrangian model are never violated at random
//! points (Properties 4.1–4.3), unlimited coordinates give `Unbounded`, and the cost of
//! `compute_bounds` is printed. Run in release:
//! `cargo test --release -p eldyn-codegen --test bounds_properties -- --nocapture`.

use eldyn_codegen::bounds::{compute_bounds, Bounds, BoundsOptions, Domain, Value};
use eldyn_codegen::expr::Evaluator;
use eldyn_codegen::{Dynamics, Model};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Deterministic splitmix64 generator.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
    fn vector(&mut self, n: usize, r: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(-r, r)).collect()
    }
}

/// Every bundled description whose M is symmetric: Properties 4.1–4.3 are stated for the
/// Lagrangian form, not for explicit-form models such as the actuator-scaled M̄ = K⁻¹M.
fn descriptions() -> Vec<PathBuf> {
    lagrangian_form(all_descriptions())
}

fn lagrangian_form(files: Vec<PathBuf>) -> Vec<PathBuf> {
    files
        .into_iter()
        .filter(|p| {
            let display = format!(
                "robots/descriptions/{}",
                p.file_name().unwrap().to_str().unwrap()
            );
            eldyn_codegen::load(p, &display)
                .expect("load")
                .symmetric_mass
        })
        .collect()
}

fn all_descriptions() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/descriptions");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("descriptions directory")
        .map(|e| e.expect("entry").path())
        .filter(|p| eldyn_codegen::DescriptionKind::of(p).is_some())
        .collect();
    files.sort();
    files
}

fn load(path: &Path) -> (Model, Dynamics) {
    let display = format!(
        "robots/descriptions/{}",
        path.file_name().unwrap().to_str().unwrap()
    );
    let mut model = eldyn_codegen::load(path, &display).expect("load");
    let dynamics = model.dynamics();
    (model, dynamics)
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn sub(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

fn mat_vec(m: &[f64], v: &[f64]) -> Vec<f64> {
    let n = v.len();
    (0..n)
        .map(|i| (0..n).map(|j| m[i * n + j] * v[j]).sum())
        .collect()
}

/// `lhs ≤ rhs` up to the rounding of the floating-point evaluation of both sides.
fn holds(lhs: f64, rhs: f64) -> bool {
    lhs <= rhs * (1.0 + 1e-9) + 1e-12
}

/// Evaluates M(q), g(q) and C(q, v) with the interpreter.
struct Eval<'a> {
    model: &'a Model,
    ev: Evaluator,
    n: usize,
}

impl Eval<'_> {
    /// (M row-major, g, C row-major) at q with velocity argument `v`.
    fn at(&mut self, q: &[f64], v: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let vars = self.model.assignment(q, v);
        let out = self.ev.eval(&self.model.graph, &vars);
        let n = self.n;
        (
            out[..n * n].to_vec(),
            out[n * n..n * n + n].to_vec(),
            out[n * n + n..].to_vec(),
        )
    }
}

/// The certified values to test: (name, value) for each of the two methods.
fn candidates<'a>(values: &[(&'a str, &'a Value)]) -> Vec<(&'a str, f64)> {
    values
        .iter()
        .filter_map(|(name, v)| v.certified().map(|c| (*name, c)))
        .collect()
}

fn check_model(path: &Path, pairs: usize) {
    let (model, dynamics) = load(path);
    let n = model.dof();
    // Trees of more than three joints get a small work budget: their certified values are
    // loose (see benches/README.md), but they must still hold.
    let options = if n > 3 {
        BoundsOptions {
            max_boxes: 200,
            ..BoundsOptions::default()
        }
    } else {
        BoundsOptions::default()
    };
    let bounds: Bounds = compute_bounds(&model, &dynamics, &options);
    println!("{}", bounds.to_json());
    let tb = &bounds.textbook;
    let tt = &bounds.tight;
    // Sampled values are on the right side of the certified ones.
    for (name, v) in [
        ("textbook.beta", &tb.beta),
        ("textbook.kM", &tb.k_m),
        ("textbook.kC1", &tb.k_c1),
        ("textbook.kC2", &tb.k_c2),
        ("textbook.kg", &tb.k_g),
        ("tight.lambda_max", &tt.lambda_max),
        ("tight.kM", &tt.k_m),
        ("tight.kM_prime", &tt.k_m_prime),
        ("tight.kC1", &tt.k_c1),
        ("tight.kC2", &tt.k_c2),
        ("tight.kg", &tt.k_g),
        ("tight.k_prime", &tt.k_prime),
    ] {
        let Value::Certified { certified, sampled } = v else {
            panic!("{}: {name} unbounded: {v:?}", model.name)
        };
        assert!(sampled <= certified, "{}: {name}", model.name);
    }
    let Value::Certified {
        certified: lmin,
        sampled: lmin_s,
    } = tt.lambda_min
    else {
        panic!("lambda_min unbounded")
    };
    assert!(lmin <= lmin_s);
    if n <= 3 {
        // With the full work budget the small models are proven positive definite; the
        // loose bounds of larger trees need not be.
        assert!(lmin > 0.0, "{}: M not proven positive definite", model.name);
    }

    let kg = candidates(&[("textbook", &tb.k_g), ("tight", &tt.k_g)]);
    let km = candidates(&[("textbook", &tb.k_m), ("tight", &tt.k_m)]);
    let kc1 = candidates(&[("textbook", &tb.k_c1), ("tight", &tt.k_c1)]);
    let kc2 = candidates(&[("textbook", &tb.k_c2), ("tight", &tt.k_c2)]);
    let lmax = candidates(&[("textbook", &tb.beta), ("tight", &tt.lambda_max)]);
    let k_prime = tt.k_prime.certified().unwrap();

    let mut outputs = model.mass.clone();
    outputs.extend(&dynamics.gravity);
    outputs.extend(&dynamics.coriolis);
    let mut ev = Eval {
        model: &model,
        ev: Evaluator::new(&model.graph, &outputs),
        n,
    };
    let dom: Vec<(f64, f64)> = bounds
        .domain
        .iter()
        .map(|d| d.expect("bundled models have bounded domains"))
        .collect();
    let mut rng = Rng(0x5eed_0000 + n as u64);
    let point =
        |rng: &mut Rng| -> Vec<f64> { dom.iter().map(|&(lo, hi)| rng.uniform(lo, hi)).collect() };
    let zero = vec![0.0; n];
    for _ in 0..pairs {
        let x = point(&mut rng);
        let y = point(&mut rng);
        let z = rng.vector(n, 3.0);
        let v = rng.vector(n, 3.0);
        let w = rng.vector(n, 3.0);
        let (mx, gx, cxz) = ev.at(&x, &z);
        let (my, gy, cyv) = ev.at(&y, &v);
        let (_, _, cyz) = ev.at(&y, &z);
        let (_, _, cxv) = ev.at(&x, &v);
        let _ = ev.at(&x, &zero);
        let dxy = norm(&sub(&x, &y));
        // ‖g(x) − g(y)‖ ≤ kg‖x − y‖.
        let lhs = norm(&sub(&gx, &gy));
        for &(m, k) in &kg {
            assert!(holds(lhs, k * dxy), "{}: {m} kg at {x:?} {y:?}", model.name);
        }
        // ‖M(x)z − M(y)z‖ ≤ kM‖x − y‖‖z‖.
        let lhs = norm(&sub(&mat_vec(&mx, &z), &mat_vec(&my, &z)));
        for &(m, k) in &km {
            assert!(
                holds(lhs, k * dxy * norm(&z)),
                "{}: {m} kM at {x:?} {y:?}",
                model.name
            );
        }
        // ‖C(q, z)w‖ ≤ kC1‖z‖‖w‖ (and with v).
        for (c, a) in [(&cxz, &z), (&cyv, &v), (&cxv, &v)] {
            let lhs = norm(&mat_vec(c, &w));
            for &(m, k) in &kc1 {
                assert!(
                    holds(lhs, k * norm(a) * norm(&w)),
                    "{}: {m} kC1",
                    model.name
                );
            }
        }
        // (4.5): ‖C(x, z)w − C(y, v)w‖ ≤ kC1‖z − v‖‖w‖ + kC2‖x − y‖‖w‖‖z‖.
        let lhs = norm(&sub(&mat_vec(&cxz, &w), &mat_vec(&cyv, &w)));
        let lhs_same = norm(&sub(&mat_vec(&cxz, &w), &mat_vec(&cyz, &w)));
        let dzv = norm(&sub(&z, &v));
        for (&(m1, k1), &(m2, k2)) in kc1.iter().zip(&kc2) {
            assert_eq!(m1, m2);
            let rhs = k1 * dzv * norm(&w) + k2 * dxy * norm(&w) * norm(&z);
            assert!(holds(lhs, rhs), "{}: {m1} (4.5)", model.name);
            // With z = v only the kC2 term remains.
            let rhs = k2 * dxy * norm(&w) * norm(&z);
            assert!(holds(lhs_same, rhs), "{}: {m1} (4.5), z = v", model.name);
        }
        // λmin‖z‖² ≤ zᵀM(q)z ≤ λmax‖z‖² (and β).
        for (m, q) in [(&mx, &x), (&my, &y)] {
            let quad: f64 = z.iter().zip(mat_vec(m, &z)).map(|(a, b)| a * b).sum();
            let zz = norm(&z).powi(2);
            assert!(
                holds(lmin * zz, quad),
                "{}: lambda_min at {q:?}",
                model.name
            );
            for &(name, k) in &lmax {
                assert!(holds(quad, k * zz), "{}: {name} lambda_max", model.name);
            }
        }
        // ‖g(q)‖ ≤ k'.
        assert!(holds(norm(&gx), k_prime), "{}: k' at {x:?}", model.name);
        assert!(holds(norm(&gy), k_prime), "{}: k' at {y:?}", model.name);
    }
}

#[test]
fn bundled_models_never_violate_bounds() {
    let files = descriptions();
    let names: Vec<String> = files
        .iter()
        .map(|p| p.file_name().unwrap().to_str().unwrap().to_string())
        .collect();
    println!("models: {names:?}");
    for required in [
        "boom_crane.toml",
        "pelican.toml",
        "pendulum.toml",
        "panda.urdf",
        "ur5.urdf",
        "puma560.dh.toml",
    ] {
        assert!(names.iter().any(|n| n == required), "{required} missing");
    }
    for path in &files {
        check_model(path, 10_000);
    }
}

#[test]
fn boom_crane_uses_the_prismatic_limits() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/descriptions/boom_crane.toml");
    let (model, dynamics) = load(&path);
    let b = compute_bounds(&model, &dynamics, &BoundsOptions::default());
    assert_eq!(b.domain[1], Some((0.1, 2.0)));
    // λmax ≥ M₁₁ = J + m_p P_L² = 6.82, and finite thanks to q₂ ≤ 2.
    let lmax = b.tight.lambda_max.certified().unwrap();
    assert!(lmax >= 6.82 && lmax.is_finite());
    // max|∂Mᵢⱼ/∂qₖ| = |∂M₃₃/∂q₂| = 2 m_p q₂ = 2 at q₂ = 2, so textbook kM = 9·2.
    let km = b.textbook.k_m.certified().unwrap();
    assert!((18.0..18.0 * (1.0 + 1e-4)).contains(&km), "kM {km}");
    // Over a shorter rope range the constants shrink.
    let mut shorter = model.clone();
    shorter.coordinates[1].limits = Some((0.1, 1.0));
    let b2 = compute_bounds(&shorter, &dynamics, &BoundsOptions::default());
    let km2 = b2.textbook.k_m.certified().unwrap();
    assert!((9.0..9.0 * (1.0 + 1e-4)).contains(&km2), "kM {km2}");
}

const SLIDER: &str = r#"
name = "slider"
potential = "mgl*(1 - cos(y))"

[parameters]
m = 1.0
J = 0.5
mgl = 2.0

[[coordinates]]
name = "x"
type = "prismatic"

[[coordinates]]
name = "y"
type = "revolute"

[mass]
x.x = "m + x^2"
y.y = "J"
"#;

#[test]
fn unlimited_prismatic_coordinate_is_unbounded() {
    let mut model =
        eldyn_codegen::load_str(SLIDER, Path::new("slider.toml"), "slider.toml").expect("load");
    let dynamics = model.dynamics();
    let options = BoundsOptions {
        qd_max: Some(1.0),
        qdd_max: Some(1.0),
        ..BoundsOptions::default()
    };
    let b = compute_bounds(&model, &dynamics, &options);
    assert_eq!(b.domain[0], None);
    for (name, v) in [
        ("beta", &b.textbook.beta),
        ("textbook kM", &b.textbook.k_m),
        ("textbook kC1", &b.textbook.k_c1),
        ("lambda_max", &b.tight.lambda_max),
        ("lambda_min", &b.tight.lambda_min),
        ("kM_prime", &b.tight.k_m_prime),
        ("tight kM", &b.tight.k_m),
        ("tight kC1", &b.tight.k_c1),
    ] {
        match v {
            Value::Unbounded(reason) => {
                println!("{name}: {reason}");
                assert!(reason.contains("`x`"), "{name}: {reason}");
            }
            other => panic!("{name} should be unbounded, got {other:?}"),
        }
    }
    // g = (0, mgl sin y) does not depend on x: certified.
    let kp = b.tight.k_prime.certified().expect("k' certified");
    assert!((2.0..2.0 * (1.0 + 1e-3)).contains(&kp), "k' {kp}");
    let kg = b.tight.k_g.certified().expect("kg certified");
    assert!((2.0..2.0 * (1.0 + 1e-3)).contains(&kg), "kg {kg}");
    // ∂c_xxx/∂x = 1 does not depend on x either: textbook kC2 = n³·1.
    let kc2 = b.textbook.k_c2.certified().expect("kC2 certified");
    assert!((8.0..8.0 * (1.0 + 1e-6)).contains(&kc2), "kC2 {kc2}");
    // The residual needs kM and kC1.
    let r = b.residual.as_ref().expect("residual requested");
    assert!(r.s1.is_unbounded() && r.kh2.is_unbounded());
    let json = b.to_json();
    println!("{json}");
    assert!(json.contains("\"domain\":[null,[-3.14"));
    assert!(json.contains("{\"unbounded\":\"M depends on the prismatic coordinate `x`"));
    // With limits the same model is bounded.
    let mut limited = model.clone();
    limited.coordinates[0].limits = Some((-1.0, 2.0));
    let b = compute_bounds(&limited, &dynamics, &BoundsOptions::default());
    let beta = b.textbook.beta.certified().expect("beta");
    assert!((10.0..10.0 * (1.0 + 1e-6)).contains(&beta), "beta {beta}");
    let lmin = b.tight.lambda_min.certified().expect("lambda_min");
    assert!(lmin <= 0.5 && lmin > 0.499, "lambda_min {lmin}");
    // Revolute joint limits are used with Domain::Limits only.
    limited.coordinates[1].limits = Some((-0.5, 0.5));
    let full = compute_bounds(&limited, &dynamics, &BoundsOptions::default());
    let lim = compute_bounds(
        &limited,
        &dynamics,
        &BoundsOptions {
            domain: Domain::Limits,
            ..BoundsOptions::default()
        },
    );
    assert_eq!(lim.domain[1], Some((-0.5, 0.5)));
    let kp_full = full.tight.k_prime.certified().unwrap();
    let kp_lim = lim.tight.k_prime.certified().unwrap();
    assert!(kp_lim < 2.0 * 0.5f64.sin() * 1.001 && kp_lim >= 2.0 * 0.5f64.sin());
    assert!(kp_full >= 2.0);
}

#[test]
fn timings() {
    for name in ["pelican.toml", "pendulum.toml", "boom_crane.toml"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../robots/descriptions")
            .join(name);
        let (model, dynamics) = load(&path);
        let start = Instant::now();
        let b = compute_bounds(&model, &dynamics, &BoundsOptions::default());
        let elapsed = start.elapsed();
        let boxes: usize = b.stats.iter().map(|s| s.boxes).sum();
        println!("TIMING {name}: {elapsed:?}, {boxes} boxes");
        for s in &b.stats {
            println!("  {}: {} boxes, converged {}", s.name, s.boxes, s.converged);
        }
    }
}

/// How the boom crane's unconverged constants improve with more work (prints only; run
/// with `--ignored`).
#[test]
#[ignore]
fn boom_crane_work_sweep() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/descriptions/boom_crane.toml");
    let (model, dynamics) = load(&path);
    for max_boxes in [20_000, 100_000, 400_000] {
        let start = Instant::now();
        let b = compute_bounds(
            &model,
            &dynamics,
            &BoundsOptions {
                max_boxes,
                ..BoundsOptions::default()
            },
        );
        println!("max_boxes {max_boxes}: {:?}", start.elapsed());
        let t = &b.tight;
        for (name, v) in [
            ("lambda_min", &t.lambda_min),
            ("kM", &t.k_m),
            ("kC1", &t.k_c1),
            ("kC2", &t.k_c2),
            ("textbook kC2", &b.textbook.k_c2),
        ] {
            println!("  {name}: {v:?}");
        }
    }
}
