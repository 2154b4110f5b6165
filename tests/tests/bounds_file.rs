//! Stored bound constants (`<stem>.bounds.toml`): every bundled model carries them, a
//! changed description is reported instead of silently using them, and the stored values
//! are what a fresh computation gives.

use eldyn_codegen::bounds::{compute_bounds, BoundsOptions, Value};
use eldyn_codegen::bounds_file::{self, Lookup};
use eldyn_codegen::{BoundsMode, Builder, DescriptionKind};
use eldyn_runtime::nalgebra::SVector;
use eldyn_runtime::{Bound, Model};
use eldyn_tests::{description, Rng};
use std::path::{Path, PathBuf};

fn has_bounds<M: Model<N>, const N: usize>(_: M) -> (bool, bool) {
    (M::BOUNDS.is_some(), M::SYMMETRIC_MASS)
}

/// Every bundled model whose M is symmetric has BOUNDS; Properties 4.1–4.3 are not stated
/// for the explicit-form `citedi` (M̄ = K⁻¹M), which has none.
#[test]
fn every_bundled_model_has_bounds() {
    // Descriptions dropped in beside the bundled ones get bounds only from a file of their
    // own (or at build time when small), so the bundled set is what is checked here.
    eldyn_tests::assert_lists_the_bundled_models(&eldyn_tests::BUNDLED);
    for name in eldyn_tests::BUNDLED {
        let (has, symmetric) =
            eldyn_robots::with_model!(name, has_bounds()).expect("a bundled module");
        assert_eq!(
            has, symmetric,
            "{name}: BOUNDS {has}, symmetric M {symmetric}"
        );
    }
    assert!(!eldyn_robots::with_model!("citedi", has_bounds()).unwrap().0);
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("eldyn-bounds-file-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("out")).unwrap();
    dir
}

/// Copies a bundled description and its bounds file into `dir`.
fn copy(dir: &Path, file: &str, bounds: &str) -> PathBuf {
    std::fs::copy(description(file), dir.join(file)).unwrap();
    std::fs::copy(description(bounds), dir.join(bounds)).unwrap();
    dir.join(file)
}

fn generate(dir: &Path, file: &Path) -> (eldyn_codegen::build::Generated, String) {
    let g = Builder::new()
        .description(file)
        .out_dir(dir.join("out"))
        .display_prefix("arms")
        .bounds(BoundsMode::Stored)
        .generate()
        .expect("generates");
    let module = &g.modules[0].module;
    let text = std::fs::read_to_string(dir.join("out").join(format!("{module}.rs"))).unwrap();
    (g, text)
}

#[test]
fn a_changed_description_makes_its_bounds_file_stale() {
    let dir = scratch("stale");
    let panda = copy(&dir, "panda.urdf", "panda.bounds.toml");
    // Current: the 7-joint arm gets its constants from the file, without computing them.
    let (g, text) = generate(&dir, &panda);
    assert!(g.warnings.is_empty(), "{:?}", g.warnings);
    assert!(g.modules[0].has_bounds);
    assert!(text.contains("const BOUNDS: Option<::eldyn_runtime::Bounds> = Some("));
    assert!(g.rerun_if_changed.contains(&dir.join("panda.bounds.toml")));
    // Change one inertial number: the file no longer describes this model.
    let urdf = std::fs::read_to_string(&panda).unwrap();
    let changed = urdf.replacen("<mass value=\"", "<mass value=\"1", 1);
    assert_ne!(changed, urdf);
    std::fs::write(&panda, changed).unwrap();
    let (g, text) = generate(&dir, &panda);
    assert_eq!(g.warnings.len(), 1, "{:?}", g.warnings);
    let w = &g.warnings[0];
    assert!(
        w.starts_with("arms/panda.bounds.toml is stale: it holds the bound constants of `panda.urdf` with hash fnv1a64:"),
        "{w}"
    );
    assert!(w.contains("eldyn bounds panda.urdf --write"), "{w}");
    assert!(!w.contains('\n'), "one cargo:warning line");
    assert!(!g.modules[0].has_bounds);
    assert!(
        !text.contains("const BOUNDS"),
        "BOUNDS stays the trait's None"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_stale_file_of_a_small_model_is_not_replaced_by_a_computation() {
    let dir = scratch("small");
    let file = copy(&dir, "pendulum.toml", "pendulum.bounds.toml");
    let text = std::fs::read_to_string(&file).unwrap();
    std::fs::write(&file, text.replace("mgl = 1.0", "mgl = 2.0")).unwrap();
    let g = Builder::new()
        .description(&file)
        .out_dir(dir.join("out"))
        .generate()
        .unwrap();
    assert_eq!(g.warnings.len(), 1);
    assert!(!g.modules[0].has_bounds);
    // Without the file, the build computes the constants of the changed model.
    std::fs::remove_file(dir.join("pendulum.bounds.toml")).unwrap();
    let g = Builder::new()
        .description(&file)
        .out_dir(dir.join("out"))
        .generate()
        .unwrap();
    assert!(g.warnings.is_empty());
    assert!(g.modules[0].has_bounds);
    let out = std::fs::read_to_string(dir.join("out/pendulum.rs")).unwrap();
    // k′ = sup|mgl sin q| = 2 for mgl = 2.
    assert!(out.contains("k′ ≤ 2.000000e0"), "{out}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bounds_files_are_not_descriptions() {
    assert_eq!(DescriptionKind::of(Path::new("arm.bounds.toml")), None);
    assert_eq!(DescriptionKind::of(Path::new("ARM.Bounds.TOML")), None);
    assert_eq!(
        DescriptionKind::of(Path::new("arm.toml")),
        Some(DescriptionKind::Lagrangian)
    );
    let e = eldyn_codegen::load(&description("pelican.bounds.toml"), "pelican.bounds.toml")
        .unwrap_err();
    assert!(e.message.starts_with("this is a bounds file"), "{e}");
    // Two descriptions with one stem get two bounds files, as they get two modules.
    assert_eq!(
        bounds_file::path_for(&description("pelican.toml")),
        description("pelican.bounds.toml")
    );
    assert_eq!(
        bounds_file::path_for(&description("pelican.urdf")),
        description("pelican.urdf.bounds.toml")
    );
    assert_eq!(
        bounds_file::path_for(&description("puma560.dh.toml")),
        description("puma560.bounds.toml")
    );
}

#[test]
fn a_bad_bounds_file_is_reported_with_its_key_and_line() {
    let text = std::fs::read_to_string(description("pelican.bounds.toml")).unwrap();
    let bad: String = text
        .lines()
        .map(|l| {
            if l.starts_with("kg = { certified = 23.") {
                "kg = { certified = \"x\", sampled = 23.9 }".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let e = bounds_file::parse(&bad, "d/pelican.bounds.toml").unwrap_err();
    let line = bad
        .lines()
        .position(|l| l.starts_with("kg = { certified = \"x\""))
        .unwrap()
        + 1;
    assert_eq!(e.key.as_deref(), Some("textbook.kg"), "{e}");
    assert_eq!(e.line, Some(line), "{e}");
    assert_eq!(e.column, Some(1), "{e}");
    let missing = text.replace("kC2 = { certified = 0.0201", "# kC2 = { certified = 0.0201");
    let e = bounds_file::parse(&missing, "d/pelican.bounds.toml").unwrap_err();
    assert_eq!(e.key.as_deref(), Some("tight.kC2"), "{e}");
    let unknown = text.replace("format = 1", "format = 1\nextra = 2");
    let e = bounds_file::parse(&unknown, "d/pelican.bounds.toml").unwrap_err();
    assert!(
        e.to_string()
            .starts_with("d/pelican.bounds.toml:6:1: unknown field `extra`"),
        "{e}"
    );
}

fn stored(file: &str) -> (bounds_file::StoredBounds, Vec<u8>) {
    let bytes = std::fs::read(description(file)).unwrap();
    let b = bounds_file::path_for(&description(file));
    match bounds_file::lookup(&b, "b", file, &bytes, None).unwrap() {
        Lookup::Current(s) => (*s, bytes),
        other => panic!("{file}: {other:?}"),
    }
}

#[test]
fn stored_constants_of_small_models_equal_a_fresh_computation() {
    for file in ["pendulum.toml", "pelican.toml", "pelican.urdf"] {
        let (s, bytes) = stored(file);
        assert_eq!(s.provenance.max_boxes, BoundsOptions::default().max_boxes);
        let source = String::from_utf8(bytes).unwrap();
        let mut model = eldyn_codegen::load_str(&source, &description(file), file).unwrap();
        let dynamics = model.dynamics();
        let fresh = compute_bounds(&model, &dynamics, &BoundsOptions::default());
        // Deterministic and stored exactly (shortest round-trip numbers).
        assert_eq!(s.bounds.textbook, fresh.textbook, "{file}");
        assert_eq!(s.bounds.tight, fresh.tight, "{file}");
        assert_eq!(s.bounds.domain, fresh.domain, "{file}");
        assert_eq!(s.bounds.robot, fresh.robot);
        // Rendering the file again gives the committed bytes.
        assert_eq!(
            bounds_file::render(&fresh, &s.provenance),
            std::fs::read_to_string(bounds_file::path_for(&description(file))).unwrap()
        );
    }
}

fn certified(b: &Bound) -> f64 {
    b.certified().expect("bounded")
}

/// The stored constants of a large model hold at random points of its generated code.
fn holds_at_samples<M: Model<N>, const N: usize>(model: M) {
    let b = M::BOUNDS.expect("stored bounds");
    let t = b.tight;
    let mut rng = Rng::new(11);
    let (mut lmin, mut lmax, mut kp) = (f64::INFINITY, 0.0f64, 0.0f64);
    for _ in 0..2000 {
        let q = SVector::<f64, N>::from_fn(|i, _| rng.uniform(b.domain[i].0, b.domain[i].1));
        let (bottom, top) = eldyn_runtime::linalg::symmetric_eigen_range(&model.mass_matrix(&q));
        lmin = lmin.min(bottom);
        lmax = lmax.max(top);
        kp = kp.max(model.gravity(&q).norm());
        let m = model.mass_matrix(&q);
        let beta = certified(&b.textbook.beta) / N as f64;
        assert!(
            m.iter().all(|e| e.abs() <= beta * (1.0 + 1e-9)),
            "β of {}",
            M::NAME
        );
    }
    // Every arm's λmin is certified positive, and below every sampled λmin.
    let floor = certified(&t.lambda_min);
    assert!(
        floor > 0.0 && floor <= lmin,
        "λmin of {}: {floor} {lmin}",
        M::NAME
    );
    assert!(lmax <= certified(&t.lambda_max) * (1.0 + 1e-9));
    assert!(kp <= certified(&t.k_prime) * (1.0 + 1e-9));
    // … and they are not vacuous: within a factor 2 of what the samples reach.
    assert!(certified(&t.lambda_max) < 2.0 * lmax, "{} {lmax}", M::NAME);
    assert!(certified(&t.k_prime) < 2.0 * kp, "{} {kp}", M::NAME);
}

#[test]
fn stored_constants_of_the_arms_match_their_descriptions_and_hold() {
    for file in [
        "gripper_arm.urdf",
        "puma560.dh.toml",
        "ur5.urdf",
        "panda.urdf",
        "boom_crane.toml",
    ] {
        let (s, bytes) = stored(file);
        assert_eq!(s.provenance.hash, bounds_file::description_hash(&bytes));
        assert_eq!(s.provenance.description, file);
        for v in [
            &s.bounds.tight.k_g,
            &s.bounds.tight.lambda_max,
            &s.bounds.textbook.k_g,
        ] {
            match v {
                Value::Certified { certified, sampled } => assert!(sampled <= certified),
                Value::Unbounded(r) => panic!("{file}: {r}"),
            }
        }
    }
    holds_at_samples(eldyn_robots::panda::Panda);
    holds_at_samples(eldyn_robots::ur5::Ur5);
    holds_at_samples(eldyn_robots::puma560::Puma560);
    holds_at_samples(eldyn_robots::gripper_arm::GripperArm);
}

#[test]
fn fnv1a64_is_the_reference_hash() {
    // Test vectors of the FNV specification.
    assert_eq!(bounds_file::fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(bounds_file::fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
    assert_eq!(bounds_file::fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
}
