//! The generated linear parameterization (Property 14.1) of every bundled model and of the
//! textbook's examples: the identities Yθ + κ_Y = τ and Φ(q, u, v, w)θ + κ =
//! M u + C(q, w)v + g, the symmetry Φ(q, u, v, w) = Φ(q, u, w, v), agreement with the graph
//! interpreter, evaluation at a run-time θ, and the regressors printed in the book.

use eldyn_runtime::nalgebra::{DMatrix, SMatrix, SVector};
use eldyn_runtime::{forward_dynamics, LinearModel, Model, Parametric};
use eldyn_tests::{Rng, Symbolic};

const STATES: usize = 300;

fn random<const N: usize>(rng: &mut Rng, scale: f64) -> SVector<f64, N> {
    SVector::from_fn(|_, _| rng.uniform(-scale, scale))
}

fn random_q<M: Model<N>, const N: usize>(rng: &mut Rng) -> SVector<f64, N> {
    SVector::from_fn(|i, _| match M::COORDINATES[i].limits {
        Some((lo, hi)) => rng.uniform(lo, hi),
        None => rng.uniform(-std::f64::consts::PI, std::f64::consts::PI),
    })
}

/// `|a − b| ≤ tol · scale` entry by entry, with `scale` at least 1.
fn assert_close<const R: usize, const C: usize>(
    a: &SMatrix<f64, R, C>,
    b: &SMatrix<f64, R, C>,
    scale: f64,
    tol: f64,
    what: &str,
) {
    let s = scale.max(1.0);
    for (x, y) in a.iter().zip(b.iter()) {
        assert!(
            (x - y).abs() <= tol * s,
            "{what}: {x} vs {y} (scale {s})\n{a}\n{b}"
        );
    }
}

/// Every identity of the parameterization on `STATES` random states.
fn check_identities<M: LinearModel<N, P> + Copy, const N: usize, const P: usize>(
    model: &M,
    seed: u64,
) {
    check_identities_to(model, seed, 1e-12)
}

/// [`check_identities`] with relative tolerance `tol` for the identities in θ.
fn check_identities_to<M: LinearModel<N, P> + Copy, const N: usize, const P: usize>(
    model: &M,
    seed: u64,
    tol: f64,
) {
    let name = M::NAME;
    let theta = model.theta();
    let plant = Parametric::new(*model, theta);
    let mut rng = Rng::new(seed);
    for _ in 0..STATES {
        let q = random_q::<M, N>(&mut rng);
        let (qd, qdd) = (random::<N>(&mut rng, 2.0), random::<N>(&mut rng, 2.0));
        let (u, v, w) = (
            random::<N>(&mut rng, 2.0),
            random::<N>(&mut rng, 2.0),
            random::<N>(&mut rng, 2.0),
        );
        // The scale of a product Yθ: the sum of the magnitudes of its terms.
        let scale = |y: &SMatrix<f64, N, P>, k: &SVector<f64, N>| y.abs() * theta.abs() + k.abs();
        // Yθ + κ_Y = M q̈ + C q̇ + g + f(q̇).
        let y = model.regressor(&q, &qd, &qdd);
        let ky = model.regressor_nominal(&q, &qd, &qdd);
        let tau = model.inverse_dynamics(&q, &qd, &qdd);
        let s = scale(&y, &ky).max();
        assert_close(&(y * theta + ky), &tau, s, tol, &format!("{name}: Yθ = τ"));
        // Φ(q, u, v, w)θ + κ = M u + C(q, w) v + g.
        let phi = model.phi(&q, &u, &v, &w);
        let kappa = model.kappa(&q, &u, &v, &w);
        let s = scale(&phi, &kappa).max();
        assert_close(
            &(phi * theta + kappa),
            &model.tau(&q, &w, &v, &u),
            s,
            tol,
            &format!("{name}: Φθ + κ = Mu + C(q, w)v + g"),
        );
        // Symmetry in (v, w): C is the Christoffel matrix.
        assert_close(
            &phi,
            &model.phi(&q, &u, &w, &v),
            phi.abs().max(),
            tol,
            &format!("{name}: Φ(q, u, v, w) = Φ(q, u, w, v)"),
        );
        // Y = Φ(q, q̈, q̇, q̇) + Φ_f(q̇).
        let yy = model.phi(&q, &qdd, &qd, &qd) + model.friction_regressor(&qd);
        assert_close(
            &y,
            &yy,
            y.abs().max(),
            tol,
            &format!("{name}: Y = Φ(q, q̈, q̇, q̇) + Φ_f"),
        );
        // Φ_g θ + g₀ = g, Φ_f θ + f₀ = f.
        let g = model.gravity(&q);
        let pg = model.gravity_regressor(&q);
        let s = scale(&pg, &model.gravity_nominal(&q)).max();
        assert_close(
            &model.gravity_theta(&q, &theta),
            &g,
            s,
            tol,
            &format!("{name}: g(θ)"),
        );
        assert_close(
            &model.friction_theta(&qd, &theta),
            &model.friction(&qd),
            1.0 + model.friction(&qd).abs().max(),
            tol,
            &format!("{name}: f(θ)"),
        );
        // The plant at the description's θ is the model. M(θ) and C(θ) are read off
        // Φθ − g(θ), so their rounding scales with the gravity terms too.
        let gs = (pg.abs() * theta.abs()).max();
        let m = model.mass_matrix(&q);
        assert_close(
            &plant.mass_matrix(&q),
            &m,
            m.abs().max() + gs,
            10.0 * tol,
            &format!("{name}: M(θ)"),
        );
        let c = model.coriolis(&q, &qd);
        assert_close(
            &plant.coriolis(&q, &qd),
            &c,
            c.abs().max() + m.abs().max() + gs,
            10.0 * tol,
            &format!("{name}: C(θ)"),
        );
        let t = model.tau(&q, &qd, &v, &u);
        assert_close(
            &plant.tau(&q, &qd, &v, &u),
            &t,
            t.abs().max(),
            10.0 * tol,
            &format!("{name}: τ(θ)"),
        );
        let torque = random::<N>(&mut rng, 1.0);
        if let (Ok(a), Ok(b)) = (
            forward_dynamics(model, &q, &qd, &torque),
            forward_dynamics(&plant, &q, &qd, &torque),
        ) {
            assert_close(
                &a,
                &b,
                a.abs().max(),
                1e-8,
                &format!("{name}: forward dynamics at θ"),
            );
        }
    }
}

/// The generated Y against the interpreter of the same description's graph.
fn check_interpreter<M: LinearModel<N, P>, const N: usize, const P: usize>(
    model: &M,
    sym: &Symbolic,
    seed: u64,
) {
    let linear = sym
        .dynamics
        .linear
        .as_ref()
        .expect("linear parameterization");
    assert_eq!(linear.len(), P, "{}", M::NAME);
    for (b, p) in linear.base.iter().zip(M::PARAMETERS) {
        assert_eq!(b.name, p.name);
        assert_eq!(b.formula, p.formula);
        assert_eq!(b.value, p.value);
    }
    let columns = linear.columns(&linear.forms.y);
    let outputs: Vec<_> = columns.iter().flatten().copied().collect();
    let mut ev = eldyn_codegen::expr::Evaluator::new(&sym.model.graph, &outputs);
    let mut rng = Rng::new(seed);
    for _ in 0..STATES {
        let q = random_q::<M, N>(&mut rng);
        let (qd, qdd) = (random::<N>(&mut rng, 2.0), random::<N>(&mut rng, 2.0));
        let mut vars = sym.model.assignment(q.as_slice(), qd.as_slice());
        for k in 0..N {
            vars[linear.qdd[k].index()] = qdd[k];
            vars[linear.sgn[k].index()] = eldyn_runtime::math::signum0(qd[k]);
        }
        let vals = ev.eval(&sym.model.graph, &vars);
        let interpreted = SMatrix::<f64, N, P>::from_fn(|r, c| vals[r * P + c]);
        let y = model.regressor(&q, &qd, &qdd);
        assert_close(
            &y,
            &interpreted,
            y.abs().max(),
            1e-13,
            &format!("{}: Y vs interpreter", M::NAME),
        );
    }
}

/// Rank of the stacked Y over `samples` random states with unit columns: (rank, σ_min/σ_max).
fn stacked_rank<M: LinearModel<N, P>, const N: usize, const P: usize>(
    model: &M,
    samples: usize,
) -> (usize, f64) {
    let mut rng = Rng::new(99);
    let mut w = DMatrix::<f64>::zeros(samples * N, P);
    for s in 0..samples {
        let q = random_q::<M, N>(&mut rng);
        let (qd, qdd) = (random::<N>(&mut rng, 1.0), random::<N>(&mut rng, 1.0));
        let y = model.regressor(&q, &qd, &qdd);
        for r in 0..N {
            for c in 0..P {
                w[(s * N + r, c)] = y[(r, c)];
            }
        }
    }
    for mut c in w.column_iter_mut() {
        let n = c.norm();
        c /= n;
    }
    let sv = w.singular_values();
    let max = sv.max();
    let rank = sv.iter().filter(|&&x| x > 1e-9 * max).count();
    (rank, sv.min() / max)
}

macro_rules! bundled {
    ($($module:ident),* $(,)?) => {
        const BUNDLED: &[&str] = &[$(stringify!($module)),*];

        #[test]
        fn every_bundled_model_satisfies_the_identities() {
            $(check_identities(&eldyn_robots::$module::HANDLE.0, 1);)*
        }

        #[test]
        fn every_bundled_model_agrees_with_the_interpreter() {
            $({
                let i = eldyn_robots::MODULE_NAMES.iter().position(|m| *m == stringify!($module)).unwrap();
                let file = eldyn_robots::SOURCES[i].trim_start_matches("robots/descriptions/");
                check_interpreter(&eldyn_robots::$module::HANDLE.0, &Symbolic::load(file), 2);
            })*
        }

        #[test]
        fn every_bundled_regressor_has_full_column_rank() {
            $({
                let (rank, gap) = stacked_rank(&eldyn_robots::$module::HANDLE.0, 200);
                println!("{}: P = {}, rank {rank}, σ_min/σ_max = {gap:.3e}", stringify!($module), eldyn_robots::$module::P);
                assert_eq!(rank, eldyn_robots::$module::P, "{}", stringify!($module));
            })*
        }
    };
}

bundled!(
    boom_crane,
    citedi,
    gripper_arm,
    panda,
    pelican,
    pelican_urdf,
    pendulum,
    puma560,
    ur5
);

#[test]
fn the_list_covers_every_bundled_model() {
    eldyn_tests::assert_lists_the_bundled_models(BUNDLED);
}

#[test]
fn fixtures_satisfy_the_identities() {
    use eldyn_tests::generated as g;
    check_identities(&g::ex14_1_point_pendulum::HANDLE.0, 3);
    check_identities(&g::ex14_3_point_pelican::HANDLE.0, 4);
    check_identities(&g::ex14_4_motor_pendulum::HANDLE.0, 5);
    check_identities(&g::ex14_6_belt_arm::HANDLE.0, 6);
    check_identities(&g::p16_4_cartesian::HANDLE.0, 7);
    check_identities(&g::explicit_arm::HANDLE.0, 8);
    // Its joint origins use rpy = ±1.5708, not ±π/2: axes are parallel to within 4e-6, so
    // a few base parameters are identifiable only through residuals of about 5e-11 and
    // take large values (θ₂₁ ≈ 1.2e6); evaluating Yθ in floating point then loses about
    // three more digits than on the bundled models.
    check_identities_to(&g::xarm7_friction::HANDLE.0, 9, 1e-9);
    check_identities(&g::exotic::HANDLE.0, 10);
    check_identities(&g::scara::HANDLE.0, 11);
    check_identities(&g::branched_slider::HANDLE.0, 12);
    check_identities(&g::slider1::HANDLE.0, 13);
    check_identities(&g::chain4::HANDLE.0, 14);
    check_identities(&g::skew_tree::HANDLE.0, 15);
    // Mimic joints: Y of the free coordinates, with the mimic joints' friction folded in.
    check_identities(&g::mimic_gripper::HANDLE.0, 16);
    // Twelve joints whose base-parameter reduction an SVD least-squares solve of the stacked
    // regressor could not complete (a dependent column fit only to 2e-5).
    check_identities(&g::three_finger_hand::HANDLE.0, 17);
}

/// Ex. 14.7: unknown {m2, I2, lc2} gives θ = [m2, m2 lc2, m2 lc2² + I2] (here in the
/// order [m2 lc2² + I2, m2 lc2, m2]) and the book's Φ entry by entry, with
/// M₀ = diag(m1 lc1² + I1, 0), C₀ = 0, g₀ = [m1 lc1 g sin q1, 0].
#[test]
fn pelican_regressor_is_example_14_7() {
    use eldyn_robots::pelican as p;
    let m = p::HANDLE.0;
    let params = <p::Pelican as LinearModel<2, 3>>::PARAMETERS;
    let formulas: Vec<&str> = params.iter().map(|x| x.formula).collect();
    assert_eq!(formulas, ["lc2^2*m2 + I2", "lc2*m2", "m2"]);
    let exact = [p::M2 * p::LC2 * p::LC2 + p::I2, p::M2 * p::LC2, p::M2];
    for (x, e) in params.iter().zip(exact) {
        assert!((x.value - e).abs() < 1e-15, "{x:?}");
    }
    // The digest's exact values of Ex. 16.3.
    assert!((params[1].value - 0.04684882).abs() < 1e-12);
    assert!((params[0].value - 0.01267284).abs() < 1e-8);
    let (l1, g) = (p::L1, p::G);
    let mut rng = Rng::new(147);
    for _ in 0..300 {
        let q = random::<2>(&mut rng, 3.0);
        let (u, v, w) = (
            random::<2>(&mut rng, 2.0),
            random::<2>(&mut rng, 2.0),
            random::<2>(&mut rng, 2.0),
        );
        let phi = m.phi(&q, &u, &v, &w);
        let (s2, c2, s1, s12) = (q[1].sin(), q[1].cos(), q[0].sin(), (q[0] + q[1]).sin());
        let book = [
            [
                u[0] + u[1],
                2.0 * l1 * c2 * u[0] + l1 * c2 * u[1]
                    - l1 * s2 * w[1] * v[0]
                    - l1 * s2 * (w[0] + w[1]) * v[1]
                    + g * s12,
                l1 * l1 * u[0] + l1 * g * s1,
            ],
            [
                u[0] + u[1],
                l1 * c2 * u[0] + l1 * s2 * w[0] * v[0] + g * s12,
                0.0,
            ],
        ];
        for r in 0..2 {
            for c in 0..3 {
                assert!(
                    (phi[(r, c)] - book[r][c]).abs() < 1e-12,
                    "Φ{r}{c}: {} vs {}",
                    phi[(r, c)],
                    book[r][c]
                );
            }
        }
        let kappa = m.kappa(&q, &u, &v, &w);
        let m0 = p::M1 * p::LC1 * p::LC1 + p::I1;
        assert!((kappa[0] - (m0 * u[0] + p::M1 * p::LC1 * g * s1)).abs() < 1e-12);
        assert!(kappa[1].abs() < 1e-15);
    }
}

/// With every dynamic parameter of the Pelican unknown (lengths and g known) there are 4
/// base parameters: m1 lc1 + m2 l1, m1 lc1² + I1 + m2 l1², m2 lc2, m2 lc2² + I2.
#[test]
fn pelican_has_four_base_parameters() {
    let path = eldyn_tests::description("pelican.toml");
    let mut model = eldyn_codegen::load(&path, "pelican.toml").unwrap();
    let unknown: Vec<String> = ["m1", "lc1", "I1", "m2", "lc2", "I2"]
        .map(String::from)
        .to_vec();
    model.unknown = Some(unknown);
    let d = model.dynamics();
    let linear = d.linear.unwrap();
    let formulas: Vec<&str> = linear.base.iter().map(|b| b.formula.as_str()).collect();
    assert_eq!(
        formulas,
        [
            "lc1^2*m1 + I1 + 0.0676*m2",
            "lc2^2*m2 + I2",
            "lc1*m1 + 0.26*m2",
            "lc2*m2"
        ]
    );
    let (m1, m2, l1, lc1, lc2, i1, i2) = (6.5225, 2.0458, 0.26, 0.0983, 0.0229, 0.1213, 0.0116);
    let exact = [
        m1 * lc1 * lc1 + i1 + m2 * l1 * l1,
        m2 * lc2 * lc2 + i2,
        m1 * lc1 + m2 * l1,
        m2 * lc2,
    ];
    for (b, e) in linear.base.iter().zip(exact) {
        assert!((b.value - e).abs() < 1e-14, "{b:?}");
    }
    let id = linear.identifiability;
    assert!(
        id.min_kept_residual > 1e-3 && id.max_dropped_residual < 1e-12,
        "{id:?}"
    );
}

/// Singular values (descending) of the stacked standard regressor of a description, with
/// unit columns: 200 random states through the interpreter, independently of the reduction.
fn standard_singular_values(sym: &Symbolic) -> Vec<f64> {
    let linear = sym.dynamics.linear.as_ref().unwrap();
    let (n, p, samples) = (sym.n(), linear.forms.standard.len(), 200);
    let outputs: Vec<_> = linear.forms.y.coeffs.iter().flatten().copied().collect();
    let mut ev = eldyn_codegen::expr::Evaluator::new(&sym.model.graph, &outputs);
    let mut rng = Rng::new(43);
    let mut w = DMatrix::<f64>::zeros(samples * n, p);
    for s in 0..samples {
        let (q, qd) = sym.random_state(&mut rng);
        let mut vars = sym.model.assignment(&q, &qd);
        for k in 0..n {
            vars[linear.qdd[k].index()] = rng.uniform(-1.0, 1.0);
            vars[linear.sgn[k].index()] = eldyn_runtime::math::signum0(qd[k]);
        }
        let vals = ev.eval(&sym.model.graph, &vars);
        for r in 0..n {
            for c in 0..p {
                w[(s * n + r, c)] = vals[r * p + c];
            }
        }
    }
    // A column of round-off (KUKA's KR 16 has the first moment of its second link along
    // that joint's axis, which moves nothing: its column is 6e-15 against 166) is a zero
    // column, not a unit one of noise.
    let largest = w.column_iter().map(|c| c.norm()).fold(0.0, f64::max);
    for mut c in w.column_iter_mut() {
        let norm = c.norm();
        if norm > 1e-12 * largest {
            c /= norm;
        } else {
            c.fill(0.0);
        }
    }
    let mut sv: Vec<f64> = w.singular_values().iter().copied().collect();
    sv.sort_by(|a, b| b.total_cmp(a));
    sv
}

/// Gaz et al. (2019) identify 43 inertial base parameters of the Panda; the rank of the
/// stacked standard regressor (70 columns) is 43 too, with a clear gap.
#[test]
fn panda_has_43_base_parameters() {
    assert_eq!(eldyn_robots::panda::P, 43);
    let sym = Symbolic::load("panda.urdf");
    assert_eq!(
        sym.dynamics.linear.as_ref().unwrap().forms.standard.len(),
        70
    );
    let sv = standard_singular_values(&sym);
    assert!(sv[42] > 1e-6 * sv[0], "σ43 = {:e}", sv[42]);
    assert!(sv[43] < 1e-12 * sv[0], "σ44 = {:e}", sv[43]);
}

/// For every bundled model, the base set loses nothing: the rank of the stacked standard
/// regressor equals the number of generated columns, and the singular values show a gap.
#[test]
fn base_sets_have_the_rank_of_the_standard_regressor() {
    for (module, src) in eldyn_robots::MODULE_NAMES.iter().zip(eldyn_robots::SOURCES) {
        let sym = Symbolic::load(src.trim_start_matches("robots/descriptions/"));
        let p = sym.dynamics.linear.as_ref().unwrap().len();
        let sv = standard_singular_values(&sym);
        let rank = sv.iter().filter(|&&x| x > 1e-9 * sv[0]).count();
        let next = sv.get(p).copied().unwrap_or(0.0);
        println!(
            "{module}: {} standard, P = {p}, σ_P/σ_1 = {:.3e}, σ_P+1/σ_1 = {:.3e}",
            sv.len(),
            sv[p - 1] / sv[0],
            next / sv[0]
        );
        assert_eq!(rank, p, "{module}");
        assert!(
            next < 1e-11 * sv[0] && sv[p - 1] > 1e-7 * sv[0],
            "{module}: no gap"
        );
    }
}

/// Ex. 14.1: θ = [m l², m g l], Φ = [q̈, sin q] (up to the order of the columns).
#[test]
fn point_pendulum_is_example_14_1() {
    use eldyn_tests::generated::ex14_1_point_pendulum as p;
    let m = p::HANDLE.0;
    let params = <p::Ex141PointPendulum as LinearModel<1, 2>>::PARAMETERS;
    // θ = [m g l, m l²]: the book's parameters, in the other order.
    let formulas: Vec<&str> = params.iter().map(|x| x.formula).collect();
    assert_eq!(formulas, ["g*l*m", "l^2*m"]);
    assert!((params[1].value - p::M * p::L * p::L).abs() < 1e-15);
    assert!((params[0].value - p::M * p::G * p::L).abs() < 1e-15);
    let mut rng = Rng::new(141);
    for _ in 0..100 {
        let (q, qd, qdd) = (
            random::<1>(&mut rng, 3.0),
            random::<1>(&mut rng, 2.0),
            random::<1>(&mut rng, 2.0),
        );
        let y = m.regressor(&q, &qd, &qdd);
        assert!((y[(0, 1)] - qdd[0]).abs() < 1e-15 && (y[(0, 0)] - q[0].sin()).abs() < 1e-15);
    }
}

/// Ex. 14.3: θ = [m1, m2] and the book's four entries of Y.
#[test]
fn point_pelican_is_example_14_3() {
    use eldyn_tests::generated::ex14_3_point_pelican as p;
    let m = p::HANDLE.0;
    let formulas: Vec<&str> = <p::Ex143PointPelican as LinearModel<2, 2>>::PARAMETERS
        .iter()
        .map(|x| x.formula)
        .collect();
    assert_eq!(formulas, ["m1", "m2"]);
    let g = p::G;
    let mut rng = Rng::new(143);
    for _ in 0..300 {
        let (q, qd, qdd) = (
            random::<2>(&mut rng, 3.0),
            random::<2>(&mut rng, 2.0),
            random::<2>(&mut rng, 2.0),
        );
        let y = m.regressor(&q, &qd, &qdd);
        let (s1, c2, s2, s12) = (q[0].sin(), q[1].cos(), q[1].sin(), (q[0] + q[1]).sin());
        let book = [
            [
                qdd[0] + g * s1,
                2.0 * qdd[0] + qdd[1] + c2 * (2.0 * qdd[0] + qdd[1])
                    - s2 * qd[1] * qd[1]
                    - 2.0 * s2 * qd[0] * qd[1]
                    + g * s12
                    + g * s1,
            ],
            [
                0.0,
                c2 * qdd[0] + qdd[0] + qdd[1] + s2 * qd[0] * qd[0] + g * s12,
            ],
        ];
        for r in 0..2 {
            for c in 0..2 {
                assert!((y[(r, c)] - book[r][c]).abs() < 1e-12, "Y{r}{c}");
            }
        }
    }
}

/// Ex. 14.6: θ = [θ1, θ2, θ3, θ4] and the book's Φ(q, u, v, w) entry by entry.
#[test]
fn belt_arm_is_example_14_6() {
    use eldyn_tests::generated::ex14_6_belt_arm as p;
    let m = p::HANDLE.0;
    let formulas: Vec<&str> = <p::Ex146BeltArm as LinearModel<2, 4>>::PARAMETERS
        .iter()
        .map(|x| x.formula)
        .collect();
    assert_eq!(formulas, ["theta1", "theta2", "theta3", "theta4"]);
    let mut rng = Rng::new(146);
    for _ in 0..300 {
        let q = random::<2>(&mut rng, 3.0);
        let (u, v, w) = (
            random::<2>(&mut rng, 2.0),
            random::<2>(&mut rng, 2.0),
            random::<2>(&mut rng, 2.0),
        );
        let phi = m.phi(&q, &u, &v, &w);
        let (c21, s21) = ((q[1] - q[0]).cos(), (q[1] - q[0]).sin());
        let book = [
            [
                u[0],
                0.0,
                c21 * u[1] - s21 * w[1] * v[1],
                s21 * u[1] + c21 * w[1] * v[1],
            ],
            [
                0.0,
                u[1],
                c21 * u[0] + s21 * w[0] * v[0],
                s21 * u[0] - c21 * w[0] * v[0],
            ],
        ];
        for r in 0..2 {
            for c in 0..4 {
                assert!(
                    (phi[(r, c)] - book[r][c]).abs() < 1e-12,
                    "Φ{r}{c}: {} vs {}",
                    phi[(r, c)],
                    book[r][c]
                );
            }
        }
    }
}

/// Ex. 14.4: the motor-driven pendulum in actuator scale, Ω = [q̈, q̇, sin q] and θ mixing
/// motor and load constants.
#[test]
fn motor_pendulum_is_example_14_4() {
    use eldyn_tests::generated::ex14_4_motor_pendulum as p;
    let m = p::HANDLE.0;
    let params = <p::Ex144MotorPendulum as LinearModel<1, 3>>::PARAMETERS;
    let k = p::R * p::RA / p::KA;
    let exact = [
        k * (p::JM + p::JL / (p::R * p::R)),
        k * (p::FM + p::KA * p::KB / p::RA + p::FL / (p::R * p::R)),
        k * p::KL / (p::R * p::R),
    ];
    for (x, e) in params.iter().zip(exact) {
        assert!((x.value - e).abs() < 1e-12 * e.abs(), "{x:?} vs {e}");
    }
    let mut rng = Rng::new(144);
    for _ in 0..100 {
        let (q, qd, qdd) = (
            random::<1>(&mut rng, 3.0),
            random::<1>(&mut rng, 2.0),
            random::<1>(&mut rng, 2.0),
        );
        let y = m.regressor(&q, &qd, &qdd);
        assert!((y[(0, 0)] - qdd[0]).abs() < 1e-15);
        assert!((y[(0, 1)] - qd[0]).abs() < 1e-15);
        assert!((y[(0, 2)] - q[0].sin()).abs() < 1e-15);
    }
}

/// Problem 16.4: the book's θ = [m1 + m2, (m1 + m2)g, m2] with Φ = [[u1, 1, 0], [0, 0, u2]]
/// spans the same parameterization as the generated one (a constant change of basis), which
/// has the constant weight column.
#[test]
fn cartesian_robot_is_problem_16_4() {
    use eldyn_tests::generated::p16_4_cartesian as p;
    let m = p::HANDLE.0;
    let formulas: Vec<&str> = <p::P164Cartesian as LinearModel<2, 3>>::PARAMETERS
        .iter()
        .map(|x| x.formula)
        .collect();
    assert_eq!(formulas, ["g*m1 + g*m2", "m1", "m2"]);
    let mut rng = Rng::new(164);
    for _ in 0..100 {
        let q = SVector::<f64, 2>::new(rng.uniform(0.0, 1.0), rng.uniform(0.0, 1.0));
        let (u, v, w) = (
            random::<2>(&mut rng, 2.0),
            random::<2>(&mut rng, 2.0),
            random::<2>(&mut rng, 2.0),
        );
        let phi = m.phi(&q, &u, &v, &w);
        // Generated columns: [1, 0], [u1, 0], [u1, u2]; the book's are their images under
        // Φ_book = Φ T with T mapping (θ_book) ↦ θ: columns [u1, 0] = col 2, [1, 0] = col 1,
        // [0, u2] = col 3 − col 2.
        let book = SMatrix::<f64, 2, 3>::new(u[0], 1.0, 0.0, 0.0, 0.0, u[1]);
        let t = SMatrix::<f64, 3, 3>::new(0.0, 1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 1.0);
        assert_close(&(phi * t), &book, 1.0, 1e-14, "Problem 16.4");
        assert_eq!(phi[(0, 0)], 1.0);
    }
}

/// The CITEDI arm of Moreno-Valenzuela et al.: Yθ = M̄q̈ + C̄q̇ + F̄_v q̇ of (53)–(55) with Table 1's θ and the columns
/// of (56) in the paper's order.
#[test]
fn citedi_regressor_is_the_papers() {
    use eldyn_robots::citedi as c;
    let m = c::HANDLE.0;
    let params = <c::Citedi as LinearModel<2, 8>>::PARAMETERS;
    let names: Vec<&str> = params.iter().map(|x| x.formula).collect();
    assert_eq!(
        names,
        ["theta1", "theta2", "theta3", "theta4", "theta5", "theta6", "theta7", "theta8"]
    );
    let th = [
        0.0480, 0.0038, 0.0033, 0.0157, 0.0227, 0.0166, 0.0141, 0.0139,
    ];
    for (p, t) in params.iter().zip(th) {
        assert_eq!(p.value, t);
    }
    const { assert!(!<c::Citedi as Model<2>>::SYMMETRIC_MASS) };
    let mut rng = Rng::new(2);
    for _ in 0..300 {
        let (q, qd, qdd) = (
            random::<2>(&mut rng, 3.0),
            random::<2>(&mut rng, 2.0),
            random::<2>(&mut rng, 2.0),
        );
        let (c2, s2) = (q[1].cos(), q[1].sin());
        let mbar = SMatrix::<f64, 2, 2>::new(
            th[0] + 2.0 * th[1] * c2,
            th[2] + th[1] * c2,
            th[3] + th[4] * c2,
            th[5],
        );
        let cbar = SMatrix::<f64, 2, 2>::new(
            -th[1] * s2 * qd[1],
            -th[1] * s2 * (qd[0] + qd[1]),
            th[4] * s2 * qd[0],
            0.0,
        );
        let u = mbar * qdd + cbar * qd + SVector::<f64, 2>::new(th[6] * qd[0], th[7] * qd[1]);
        let y = m.regressor(&q, &qd, &qdd);
        let theta = SVector::<f64, 8>::from_row_slice(&th);
        assert_close(&(y * theta), &u, 1.0, 1e-14, "citedi Yθ");
        // (56), entry by entry.
        let paper = SMatrix::<f64, 2, 8>::from_row_slice(&[
            qdd[0],
            c2 * (2.0 * qdd[0] + qdd[1]) - s2 * qd[1] * (2.0 * qd[0] + qd[1]),
            qdd[1],
            0.0,
            0.0,
            0.0,
            qd[0],
            0.0,
            0.0,
            0.0,
            0.0,
            qdd[0],
            c2 * qdd[0] + s2 * qd[0] * qd[0],
            qdd[1],
            0.0,
            qd[1],
        ]);
        assert_close(&y, &paper, 1.0, 1e-14, "citedi (56)");
        assert_eq!(
            m.regressor_nominal(&q, &qd, &qdd),
            SVector::<f64, 2>::zeros()
        );
    }
}

/// A plant defined by Yθ = u for any θ is simulated through LU, and a singular M̄(q, θ) is
/// a clear error, not a NaN.
#[test]
fn citedi_plant_for_any_theta() {
    use eldyn_robots::citedi as c;
    let m = c::HANDLE.0;
    let q = SVector::<f64, 2>::new(0.3, -0.7);
    let qd = SVector::<f64, 2>::new(0.5, 1.0);
    let torque = SVector::<f64, 2>::new(0.2, -0.1);
    let theta =
        SVector::<f64, 8>::from_row_slice(&[0.05, 0.004, 0.003, 0.016, 0.02, 0.017, 0.014, 0.014]);
    let plant = Parametric::new(m, theta);
    let qdd = forward_dynamics(&plant, &q, &qd, &torque).unwrap();
    // The acceleration reproduces the torque through the regressor.
    let back = m.regressor(&q, &qd, &qdd) * theta;
    assert_close(&back, &torque, 1.0, 1e-13, "Y(q, q̇, q̈)θ = u");
    // θ1 = θ2 = θ3 = 0 and θ4..: M̄ = [[0, 0], [·, ·]] is singular.
    let singular =
        SVector::<f64, 8>::from_row_slice(&[0.0, 0.0, 0.0, 0.016, 0.02, 0.017, 0.014, 0.014]);
    let err = forward_dynamics(&Parametric::new(m, singular), &q, &qd, &torque).unwrap_err();
    assert!(
        matches!(err, eldyn_runtime::DynamicsError::Singular { .. }),
        "{err:?}"
    );
}

/// The tree regressors against an independent numeric one: the reference RNEA run once
/// per standard parameter with every other body massless. Every standard column (from the
/// interpreter) and every generated base column (its leader's column) agree to 1e-10.
#[test]
fn tree_regressors_agree_with_the_reference_rnea() {
    const SUFFIX: [&str; 10] = ["xx", "xy", "xz", "yy", "yz", "zz", "mx", "my", "mz", "m"];
    for file in [
        "pelican.urdf",
        "puma560.dh.toml",
        "ur5.urdf",
        "panda.urdf",
        "gripper_arm.urdf",
    ] {
        let tree = eldyn_codegen::tree::load_description(eldyn_tests::description(file)).unwrap();
        let sym = Symbolic::load(file);
        let linear = sym.dynamics.linear.as_ref().unwrap();
        let n = sym.n();
        // Standard parameter s is column 10 j + c of the reference (friction has none).
        let column: Vec<Option<usize>> = linear
            .forms
            .standard
            .iter()
            .map(|p| {
                tree.bodies.iter().enumerate().find_map(|(j, b)| {
                    let rest = p.name.strip_prefix(&b.name)?.strip_prefix('_')?;
                    SUFFIX.iter().position(|s| *s == rest).map(|c| 10 * j + c)
                })
            })
            .collect();
        assert_eq!(column.iter().flatten().count(), 10 * n, "{file}");
        let outputs: Vec<_> = linear.forms.y.coeffs.iter().flatten().copied().collect();
        let mut ev = eldyn_codegen::expr::Evaluator::new(&sym.model.graph, &outputs);
        let p = linear.forms.standard.len();
        let mut rng = Rng::new(7);
        for _ in 0..30 {
            let (q, qd) = sym.random_state(&mut rng);
            let qdd: Vec<f64> = (0..n).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let reference = eldyn_codegen::reference::regressor(&tree, &q, &qd, &qdd).unwrap();
            let mut vars = sym.model.assignment(&q, &qd);
            for k in 0..n {
                vars[linear.qdd[k].index()] = qdd[k];
                vars[linear.sgn[k].index()] = 0.0;
            }
            let vals = ev.eval(&sym.model.graph, &vars);
            let scale = 1.0 + reference.abs().max();
            for (s, col) in column.iter().enumerate() {
                let Some(col) = *col else { continue };
                for k in 0..n {
                    let (a, b) = (vals[k * p + s], reference[(k, col)]);
                    assert!(
                        (a - b).abs() <= 1e-10 * scale,
                        "{file}: Y[{k}][{}] {a} vs {b}",
                        linear.forms.standard[s].name
                    );
                }
            }
        }
    }
}
