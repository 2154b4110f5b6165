//! The `BOUNDS` constants emitted into generated modules: the Pelican's reproduce Table 5.2
//! and the tight values, hold at sampled points, and feed the tuning checks.

use eldyn_robots::boom_crane::BoomCrane;
use eldyn_robots::pelican::Pelican;
use eldyn_runtime::control::{diag, tuning};
use eldyn_runtime::{Bound, Bounds, Model};
use eldyn_tests::Rng;

fn pelican_bounds() -> Bounds {
    <Pelican as Model<2>>::BOUNDS.expect("small models carry build-time bounds")
}

fn certified(b: &Bound) -> f64 {
    b.certified().expect("bounded")
}

fn rounded(x: f64, digits: i32) -> f64 {
    let s = 10f64.powi(digits);
    (x * s).round() / s
}

#[test]
fn pelican_textbook_constants_round_to_table_5_2() {
    let t = pelican_bounds().textbook;
    assert_eq!(rounded(certified(&t.beta), 4), 0.7193);
    assert_eq!(rounded(certified(&t.k_m), 4), 0.0974);
    assert_eq!(rounded(certified(&t.k_c1), 4), 0.0487);
    assert_eq!(rounded(certified(&t.k_c2), 4), 0.0974);
    // The book prints 23.94 for 23.9348 (rounded up).
    assert!((certified(&t.k_g) - 23.94).abs() < 0.01);
}

#[test]
fn pelican_tight_constants_are_within_one_percent_of_the_true_ones() {
    let t = pelican_bounds().tight;
    let above = |b: &Bound, truth: f64| {
        let c = certified(b);
        assert!(c >= truth && c <= 1.01 * truth, "{c} vs {truth}");
    };
    above(&t.lambda_max, 0.3614277);
    above(&t.k_g, 11.98573);
    above(&t.k_prime, 11.97622);
    above(&t.k_m, 0.0294068);
    above(&t.k_c1, 0.0200310);
    let lmin = certified(&t.lambda_min);
    assert!((0.99 * 0.0109017..=0.0109017).contains(&lmin), "{lmin}");
    assert_eq!(pelican_bounds().domain.len(), 2);
}

#[test]
fn emitted_bounds_hold_on_the_generated_code() {
    let b = <BoomCrane as Model<3>>::BOUNDS.expect("bounds");
    let t = b.tight;
    let mut rng = Rng::new(3);
    for _ in 0..10_000 {
        let q = eldyn_runtime::nalgebra::Vector3::from_fn(|i, _| {
            rng.uniform(b.domain[i].0, b.domain[i].1)
        });
        let x = eldyn_runtime::nalgebra::Vector3::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        let m = BoomCrane.mass_matrix(&q);
        let quad = x.dot(&(m * x));
        assert!(quad >= certified(&t.lambda_min) * x.norm_squared() * (1.0 - 1e-9));
        assert!(quad <= certified(&t.lambda_max) * x.norm_squared() * (1.0 + 1e-9));
        assert!(BoomCrane.gravity(&q).norm() <= certified(&t.k_prime) * (1.0 + 1e-9));
        let c = BoomCrane.coriolis(&q, &x);
        let y = eldyn_runtime::nalgebra::Vector3::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        assert!((c * y).norm() <= certified(&t.k_c1) * x.norm() * y.norm() * (1.0 + 1e-9));
    }
    assert!(matches!(b.domain[1], (lo, hi) if lo == 0.1 && hi == 2.0));
}

#[test]
fn tuning_checks_take_the_generated_bounds() {
    let mb = pelican_bounds()
        .model_bounds()
        .expect("all tight constants bounded");
    // Ex. 6.3: λmin{Kp} = 30 exceeds k_g: unique equilibrium, with the tight k_g ≈ 11.99
    // as with the textbook's 23.94.
    let v = tuning::pd_unique_equilibrium(&diag([30.0, 30.0]), &diag([7.0, 3.0]), &mb);
    assert!(v.holds);
    assert!(
        (v.kp_exceeds_kg.bound - 11.99385).abs() < 1e-3,
        "{}",
        v.kp_exceeds_kg.bound
    );
    // Kp = 15·I passes with the tight constant although it fails the textbook's 23.94.
    assert!(tuning::pd_unique_equilibrium(&diag([15.0, 15.0]), &diag([7.0, 3.0]), &mb).holds);
    let mut textbook = mb;
    textbook.k_g = certified(&pelican_bounds().textbook.k_g);
    assert!(
        !tuning::pd_unique_equilibrium(&diag([15.0, 15.0]), &diag([7.0, 3.0]), &textbook).holds
    );
    // … and 11·I with the tight bound is the edge: 11 < 11.99 fails.
    assert!(!tuning::pd_unique_equilibrium(&diag([11.0, 11.0]), &diag([7.0, 3.0]), &mb).holds);
    // Large models carry the constants stored beside their descriptions.
    let panda = <eldyn_robots::panda::Panda as Model<7>>::BOUNDS.expect("stored bounds");
    assert_eq!(panda.domain.len(), 7);
    assert!(certified(&panda.tight.k_g) > 0.0);
}
