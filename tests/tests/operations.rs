//! Scheduled operation counts of the bundled arms, pinned within ±5 %: the cost of the
//! generated code measured without timing anything, so a regression of the emitter (or of
//! the Newton–Euler and composite formulations behind it) fails here on any machine.
//! After an intended change, update the numbers (`eldyn generate <file>` prints them).
//! The pins also fix which of its two projections the Coriolis matrix takes: forces carried
//! up on the Panda (1397 operations against 1494 the other way), Jacobian columns carried
//! down on the UR5 (780 against 836) and the PUMA 560 (762 against 831), so the identity and
//! reference tests run both. Likewise g: the Newton–Euler pass at rest on the Panda (160
//! operations against 209 for the gradient of U), the gradient on the UR5 and the PUMA 560.

use eldyn_tests::BUNDLED;

/// (function, operations) of the Panda, the UR5 and the PUMA 560.
const PINNED: [(&str, &[(&str, usize)]); 3] = [
    (
        "panda",
        &[
            ("mass_matrix", 449),
            ("coriolis", 1397),
            ("gravity", 160),
            ("tau", 1315),
            ("mass_and_bias", 1090),
            ("solve_mass", 231),
            ("inverse_dynamics", 753),
            ("kinetic_energy", 478),
            ("potential_energy", 67),
            ("phi", 1411),
            ("regressor", 1174),
            ("gravity_regressor", 202),
        ],
    ),
    (
        "ur5",
        &[
            ("mass_matrix", 228),
            ("coriolis", 780),
            ("gravity", 66),
            ("tau", 866),
            ("mass_and_bias", 652),
            ("solve_mass", 142),
            ("inverse_dynamics", 488),
            ("kinetic_energy", 248),
            ("potential_energy", 39),
            ("phi", 853),
            ("regressor", 666),
            ("gravity_regressor", 74),
        ],
    ),
    (
        "puma560",
        &[
            ("mass_matrix", 218),
            ("coriolis", 762),
            ("gravity", 49),
            ("tau", 818),
            ("mass_and_bias", 623),
            ("solve_mass", 142),
            ("inverse_dynamics", 455),
            ("kinetic_energy", 236),
            ("potential_energy", 32),
            ("phi", 942),
            ("regressor", 752),
            ("gravity_regressor", 101),
        ],
    ),
];

fn operations(module: &str) -> &'static [(&'static str, usize)] {
    let i = eldyn_robots::MODULE_NAMES
        .iter()
        .position(|m| *m == module)
        .unwrap_or_else(|| panic!("`{module}` is bundled"));
    eldyn_robots::OPERATIONS[i]
}

fn count(module: &str, function: &str) -> usize {
    operations(module)
        .iter()
        .find(|(f, _)| *f == function)
        .unwrap_or_else(|| panic!("{module} has no `{function}`"))
        .1
}

#[test]
fn operation_counts_of_the_bundled_arms_stay_within_five_percent() {
    let mut failures = Vec::new();
    for (module, pinned) in PINNED {
        for &(function, want) in pinned {
            let got = count(module, function);
            let (lo, hi) = (want as f64 * 0.95, want as f64 * 1.05);
            if !(lo..=hi).contains(&(got as f64)) {
                failures.push(format!(
                    "{module}::{function}: {got} operations, pinned {want}"
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_coriolis_matrix_costs_at_most_2_1_inverse_dynamics_and_inverse_dynamics_less_than_tau() {
    // C by composite quantities against the ordinary Newton–Euler pass (Pinocchio's
    // computeCoriolisMatrix costs about 2.1 of its rnea on the Panda).
    for module in ["panda", "ur5", "puma560", "gripper_arm"] {
        let (id, c) = (count(module, "inverse_dynamics"), count(module, "coriolis"));
        assert!(
            c as f64 <= 2.1 * id as f64,
            "{module}: C {c} operations, inverse dynamics {id}"
        );
    }
    for module in ["panda", "ur5", "puma560", "gripper_arm", "pelican_urdf"] {
        let (id, tau) = (count(module, "inverse_dynamics"), count(module, "tau"));
        assert!(id < tau, "{module}: inverse dynamics {id}, τ {tau}");
        // One pass for M and the bias costs less than the two functions apart.
        let (m, mb) = (count(module, "mass_matrix"), count(module, "mass_and_bias"));
        assert!(
            mb < m + id,
            "{module}: M and bias {mb}, M {m} + inverse dynamics {id}"
        );
    }
}

#[test]
fn every_module_lists_the_functions_it_defines() {
    eldyn_tests::assert_lists_the_bundled_models(&BUNDLED);
    for (i, module) in eldyn_robots::MODULE_NAMES.iter().enumerate() {
        let ops = eldyn_robots::OPERATIONS[i];
        let names: Vec<&str> = ops.iter().map(|(f, _)| *f).collect();
        for f in [
            "mass_matrix",
            "coriolis",
            "gravity",
            "tau",
            "kinetic_energy",
        ] {
            assert!(names.contains(&f), "{module}: {names:?}");
        }
        // Trees have the ordinary Newton–Euler inverse dynamics; Lagrangian models the
        // Christoffel matrices from M.
        let tree = eldyn_robots::SOURCES[i].ends_with(".urdf")
            || eldyn_robots::SOURCES[i].ends_with(".dh.toml");
        assert_eq!(names.contains(&"inverse_dynamics"), tree, "{module}");
        assert_eq!(names.contains(&"christoffel"), !tree, "{module}");
        // The bundled models are small; a description dropped into robots/descriptions may
        // be a humanoid of thousands of operations per function, which is not an error.
        if BUNDLED.contains(module) {
            assert!(ops.iter().all(|(_, k)| *k < 5000), "{module}: {ops:?}");
        }
    }
}

/// The additions, subtractions, multiplications and divisions in the statements of the
/// emitted function `name` that the compiler cannot fold: counted in the text, apart from
/// the emitter's own count. A statement folds when every name it reads is a constant
/// (upper case) or a temporary that folds; binary operators stand between spaces, a unary
/// minus does not, and `mul_add(a, b, c)` is two. Joint friction, added to the inverse
/// dynamics as `friction(qd)`, is a function of its own and counted in neither;
/// `mass_matrix`, which `kinetic_energy` calls for the matrix of its quadratic form, is
/// counted with it.
fn arithmetic_in_text(text: &str, name: &str) -> usize {
    let start = text
        .find(&format!("\nfn {name}("))
        .unwrap_or_else(|| panic!("no `fn {name}`"));
    let rest = &text[start..];
    let open = rest.find('{').expect("a body");
    let end = rest.find("\n}\n").expect("the end of the body");
    let body = rest[open + 1..end]
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    let body = body.replace(" + friction(qd)", "");
    let mut folded = std::collections::BTreeSet::new();
    let mut count = 0;
    if body.contains("= mass_matrix(q);") {
        count += arithmetic_in_text(text, "mass_matrix");
    }
    for stmt in body.split(';') {
        let stmt = stmt.trim();
        let (lhs, rhs) = match stmt.strip_prefix("let ").and_then(|s| s.split_once(" = ")) {
            Some((lhs, rhs)) => (Some(lhs), rhs),
            None => (None, stmt),
        };
        let names: Vec<&str> = rhs
            .split(|c: char| !(c.is_alphanumeric() || c == '_'))
            .filter(|w| w.starts_with(|c: char| c.is_alphabetic() || c == '_'))
            .collect();
        let folds = !rhs.contains('[')
            && names
                .iter()
                .all(|w| w.chars().all(|c| !c.is_lowercase()) || folded.contains(*w));
        if folds {
            if let Some(lhs) = lhs {
                folded.insert(lhs.to_string());
            }
            continue;
        }
        // A fused multiply-add is a multiplication and an addition.
        count += [" + ", " - ", " * ", " / "]
            .iter()
            .map(|op| rhs.matches(op).count())
            .sum::<usize>()
            + 2 * rhs.matches("mul_add(").count();
    }
    count
}

#[test]
fn the_arithmetic_of_each_function_is_what_its_emitted_text_holds() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    for (file, bundled) in [
        ("robots/descriptions/panda.urdf", Some("panda")),
        ("robots/descriptions/ur5.urdf", Some("ur5")),
        ("robots/descriptions/gripper_arm.urdf", Some("gripper_arm")),
        ("robots/descriptions/puma560.dh.toml", Some("puma560")),
        ("robots/descriptions/pelican.toml", Some("pelican")),
        ("tests/fixtures/generated/exotic.toml", None),
        ("tests/fixtures/generated/skew_tree.urdf", None),
        ("tests/fixtures/generated/branched_slider.urdf", None),
        ("tests/fixtures/generated/xarm7_friction.urdf", None),
    ] {
        let path = std::path::Path::new(root).join(file);
        let mut model = eldyn_codegen::load(&path, file).unwrap_or_else(|e| panic!("{e}"));
        let (text, costs) = eldyn_codegen::emit_module_costed(&mut model).unwrap();
        assert_eq!(costs.operations.len(), costs.arithmetic.len(), "{file}");
        if let Some(module) = bundled {
            // The bundled module's constants are these counts.
            let i = eldyn_robots::MODULE_NAMES
                .iter()
                .position(|m| *m == module)
                .unwrap();
            assert_eq!(eldyn_robots::OPERATIONS[i], &costs.operations[..], "{file}");
            assert_eq!(eldyn_robots::ARITHMETIC[i], &costs.arithmetic[..], "{file}");
        }
        for (&(f, ops), &(g, arithmetic)) in costs.operations.iter().zip(&costs.arithmetic) {
            assert_eq!(f, g, "{file}");
            if f == "solve_mass" {
                // Counted as single operations in both.
                assert_eq!(arithmetic, ops, "{file}");
                continue;
            }
            assert_eq!(
                arithmetic,
                arithmetic_in_text(&text, f),
                "{file}: arithmetic of `{f}`"
            );
        }
    }
}
