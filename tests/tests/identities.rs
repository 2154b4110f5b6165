//! Identities every bundled model must satisfy, checked on the generated code through the
//! object-safe handles, and agreement of the generated code with the graph interpreter.

use eldyn_runtime::DynModel;
use eldyn_tests::{assert_within_largest, close, Rng, Symbolic};

const STATES: usize = 300;

/// Every bundled model with the symbolic model of its description.
fn bundled() -> Vec<(&'static dyn DynModel, Symbolic)> {
    eldyn_robots::MODELS
        .iter()
        .zip(eldyn_robots::SOURCES)
        .map(|(h, src)| {
            let file = src.trim_start_matches("robots/descriptions/");
            (*h, Symbolic::load(file))
        })
        .collect()
}

fn mat(h: &dyn DynModel, f: impl Fn(&mut [f64])) -> Vec<f64> {
    let n = h.dof();
    let mut out = vec![0.0; n * n];
    f(&mut out);
    out
}

fn matvec(m: &[f64], x: &[f64]) -> Vec<f64> {
    let n = x.len();
    (0..n)
        .map(|i| (0..n).map(|j| m[i * n + j] * x[j]).sum())
        .collect()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, x| a.max(x.abs()))
}

#[test]
fn every_description_is_bundled() {
    let dir = eldyn_tests::workspace().join("robots/descriptions");
    let mut expected = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if eldyn_codegen::DescriptionKind::of(&p).is_some() {
            expected += 1;
        }
    }
    assert_eq!(eldyn_robots::MODELS.len(), expected);
    assert!(eldyn_robots::find("pelican").is_some());
    assert!(eldyn_robots::find("no_such_robot").is_none());
}

#[test]
fn generated_code_equals_the_interpreter() {
    for (h, sym) in bundled() {
        let n = h.dof();
        let mut rng = Rng::new(10);
        for _ in 0..STATES {
            let (q, qd) = sym.random_state(&mut rng);
            let qdd: Vec<f64> = (0..n).map(|_| rng.uniform(-3.0, 3.0)).collect();
            let d = &sym.dynamics;
            let m = mat(h, |o| h.mass_matrix(&q, o).unwrap());
            let c = mat(h, |o| h.coriolis(&q, &qd, o).unwrap());
            let mut g = vec![0.0; n];
            h.gravity(&q, &mut g).unwrap();
            let mut tau = vec![0.0; n];
            h.inverse_dynamics(&q, &qd, &qdd, &mut tau).unwrap();
            let want_m = sym.eval(&sym.model.mass, &q, &qd, &qd, &qdd);
            let want_c = sym.eval(&d.coriolis, &q, &qd, &qd, &qdd);
            let want_g = sym.eval(&d.gravity, &q, &qd, &qd, &qdd);
            let want_tau = sym.eval(&d.tau, &q, &qd, &qd, &qdd);
            let energies = sym.eval(&[d.kinetic, sym.model.potential], &q, &qd, &qd, &qdd);
            // Each entry to 1e-13 of the largest entry of its matrix (or 1): a heavy arm's
            // small entries are sums of far larger terms (KUKA's KR 210 L150, whose M, C and
            // g reach 10³: an entry of 4.4 differed by 4.5e-13).
            let want_tau: Vec<f64> = sym
                .model
                .coordinates
                .iter()
                .enumerate()
                .map(|(i, c)| want_tau[i] + c.viscous * qd[i] + c.coulomb * qd[i].signum())
                .collect();
            for (what, got, want) in [
                ("M", &m, &want_m),
                ("C", &c, &want_c),
                ("g", &g, &want_g),
                ("τ", &tau, &want_tau),
            ] {
                assert_within_largest(what, h.name(), got, want, 1e-13);
            }
            assert!(close(
                h.kinetic_energy(&q, &qd).unwrap(),
                energies[0],
                1e-13
            ));
            assert!(close(h.potential_energy(&q).unwrap(), energies[1], 1e-13));
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    for (h, sym) in bundled() {
        let n = h.dof();
        let mut rng = Rng::new(11);
        for _ in 0..STATES {
            let (q, _) = sym.random_state(&mut rng);
            let mut m = mat(h, |o| h.mass_matrix(&q, o).unwrap());
            if h.symmetric_mass() {
                for i in 0..n {
                    for j in 0..n {
                        assert_eq!(m[i * n + j], m[j * n + i], "{}: M not symmetric", h.name());
                    }
                }
            } else {
                // Explicit-form models (M̄ = K⁻¹M): xᵀM̄x > 0 means the symmetric part is
                // positive definite.
                let t = m.clone();
                for i in 0..n {
                    for j in 0..n {
                        m[i * n + j] = 0.5 * (t[i * n + j] + t[j * n + i]);
                    }
                }
            }
            // A coordinate that moves no mass (a description dropped in with a massless
            // finger, say) has an exactly zero row and column; the rest is positive definite.
            let massless = sym.model.massless_coordinates();
            for &k in &massless {
                for i in 0..n {
                    assert_eq!(m[k * n + i], 0.0, "{}: row {k} of M", h.name());
                    assert_eq!(m[i * n + k], 0.0, "{}: column {k} of M", h.name());
                }
                m[k * n + k] = 1.0;
            }
            // Cholesky by hand: every pivot positive.
            let mut l = vec![0.0; n * n];
            for j in 0..n {
                let d = m[j * n + j] - (0..j).map(|k| l[j * n + k] * l[j * n + k]).sum::<f64>();
                assert!(d > 0.0, "{}: M not positive definite at {q:?}", h.name());
                l[j * n + j] = d.sqrt();
                for i in j + 1..n {
                    let s = m[i * n + j] - (0..j).map(|k| l[i * n + k] * l[j * n + k]).sum::<f64>();
                    l[i * n + j] = s / l[j * n + j];
                }
            }
        }
    }
}

#[test]
fn mdot_equals_c_plus_c_transpose() {
    // Explicit-form models give C, not derive it from a symmetric M.
    for (h, sym) in bundled().into_iter().filter(|(h, _)| h.symmetric_mass()) {
        let n = h.dof();
        let mut rng = Rng::new(12);
        for _ in 0..STATES {
            let (q, qd) = sym.random_state(&mut rng);
            let c = mat(h, |o| h.coriolis(&q, &qd, o).unwrap());
            // Ṁ from the symbolic ∂M/∂q · q̇ (interpreter).
            let dm = sym.eval(&sym.dynamics.dmass, &q, &qd, &qd, &qd);
            // Ṁ from a central difference of the generated M along q̇.
            let step = 1e-6;
            let shifted = |s: f64| {
                let qs: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + s * b).collect();
                mat(h, |o| h.mass_matrix(&qs, o).unwrap())
            };
            let (mp, mm) = (shifted(step), shifted(-step));
            let scale = 1.0 + max_abs(&c);
            for i in 0..n {
                for j in 0..n {
                    let sym_mdot: f64 = (0..n).map(|k| dm[(i * n + j) * n + k] * qd[k]).sum();
                    let fd_mdot = (mp[i * n + j] - mm[i * n + j]) / (2.0 * step);
                    let cc = c[i * n + j] + c[j * n + i];
                    assert!(
                        (sym_mdot - cc).abs() <= 1e-12 * scale,
                        "{}: Ṁ ≠ C + Cᵀ",
                        h.name()
                    );
                    assert!(
                        (fd_mdot - cc).abs() <= 1e-6 * scale,
                        "{}: FD Ṁ ≠ C + Cᵀ",
                        h.name()
                    );
                }
            }
        }
    }
}

/// g(q) = ∂U/∂q: trees may generate g by a Newton–Euler pass at rest instead of the
/// gradient of the potential energy, so the generated g is checked against the symbolic
/// gradient of U (interpreter) and a central difference of the generated U.
#[test]
fn gravity_is_the_gradient_of_the_potential_energy() {
    // Explicit-form models give g itself, with no potential energy.
    for (h, mut sym) in bundled()
        .into_iter()
        .filter(|(_, s)| s.model.explicit_gravity.is_none())
    {
        let n = h.dof();
        let potential = sym.model.potential;
        let q_vars = sym.model.q.clone();
        let gradient: Vec<_> = q_vars
            .iter()
            .map(|&qk| sym.model.graph.diff(potential, qk))
            .collect();
        let mut rng = Rng::new(16);
        for _ in 0..STATES {
            let (q, qd) = sym.random_state(&mut rng);
            let mut g = vec![0.0; n];
            h.gravity(&q, &mut g).unwrap();
            let want = sym.eval(&gradient, &q, &qd, &qd, &qd);
            let scale = 1.0 + max_abs(&want);
            let step = 1e-6;
            for k in 0..n {
                let at = |s: f64| {
                    let mut qs = q.clone();
                    qs[k] += s;
                    h.potential_energy(&qs).unwrap()
                };
                let fd = (at(step) - at(-step)) / (2.0 * step);
                assert!(
                    (g[k] - want[k]).abs() <= 1e-12 * scale,
                    "{}: g{k} = {} but ∂U/∂q{k} = {}",
                    h.name(),
                    g[k],
                    want[k]
                );
                assert!(
                    (g[k] - fd).abs() <= 1e-6 * scale,
                    "{}: g{k} = {} but the central difference of U is {fd}",
                    h.name(),
                    g[k]
                );
            }
        }
    }
}

#[test]
fn coriolis_is_bilinear_symmetric_and_vanishes_at_rest() {
    for (h, sym) in bundled() {
        let n = h.dof();
        let mut rng = Rng::new(13);
        for _ in 0..STATES {
            let (q, x) = sym.random_state(&mut rng);
            let y: Vec<f64> = (0..n).map(|_| rng.uniform(-3.0, 3.0)).collect();
            let cx = mat(h, |o| h.coriolis(&q, &x, o).unwrap());
            let cy = mat(h, |o| h.coriolis(&q, &y, o).unwrap());
            let (cxy, cyx) = (matvec(&cx, &y), matvec(&cy, &x));
            // The Christoffel matrices: [xᵀ C_k y]_k = C(q, x) y.
            let scale = 1.0 + max_abs(&cxy);
            for k in 0..n {
                let ck = mat(h, |o| h.christoffel(&q, k, o).unwrap());
                let xcky: f64 = (0..n).map(|i| x[i] * matvec(&ck, &y)[i]).sum();
                assert!(
                    (xcky - cxy[k]).abs() <= 1e-12 * scale,
                    "{}: xᵀC_k y",
                    h.name()
                );
                for i in 0..n {
                    for j in 0..n {
                        let (a, b) = (ck[i * n + j], ck[j * n + i]);
                        assert!(
                            (a - b).abs() <= 1e-12 * scale,
                            "{}: C_k symmetric: {a} vs {b}",
                            h.name()
                        );
                    }
                }
                assert!(
                    (cxy[k] - cyx[k]).abs() <= 1e-12 * scale,
                    "{}: C(q,x)y = C(q,y)x",
                    h.name()
                );
            }
            let c0 = mat(h, |o| h.coriolis(&q, &vec![0.0; n], o).unwrap());
            assert!(c0.iter().all(|v| *v == 0.0), "{}: C(q, 0) = 0", h.name());
        }
    }
}
