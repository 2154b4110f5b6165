//! Bad descriptions give an error naming the file, the key and, for expressions, the
//! column of the bad token — never a panic.

use eldyn_tests::workspace;

fn error_of(file: &str) -> String {
    let path = workspace().join("tests/fixtures/bad").join(file);
    let display = format!("tests/fixtures/bad/{file}");
    match eldyn_codegen::load(&path, &display) {
        Ok(_) => panic!("{file} was accepted"),
        Err(d) => d.to_string(),
    }
}

fn expect(file: &str, location: &str, key: &str, message: &str) {
    let e = error_of(file);
    let first = e.lines().next().unwrap();
    assert!(
        first.starts_with(&format!("tests/fixtures/bad/{file}:{location}: ")),
        "{file}: location in\n{e}"
    );
    assert!(first.contains(&format!("`{key}`")), "{file}: key in\n{e}");
    assert!(first.contains(message), "{file}: message in\n{e}");
    assert!(e.contains('^'), "{file}: snippet with a marker in\n{e}");
}

#[test]
fn syntax_error_in_an_expression() {
    // The missing `)` is found at the end of the string (column 29 is the closing quote).
    expect("syntax_error.toml", "1:29", "potential", "expected `)`");
}

#[test]
fn unknown_symbol() {
    expect(
        "unknown_symbol.toml",
        "11:16",
        "mass.q.q",
        "unknown symbol `mass_hub`",
    );
}

#[test]
fn missing_parameter() {
    expect(
        "missing_parameter.toml",
        "2:16",
        "potential",
        "unknown symbol `g`",
    );
}

#[test]
fn nan_value() {
    expect("nan_value.toml", "4:5", "parameters.m", "must be finite");
}

/// A parameter that is neither a number nor a formula says what was found and what is
/// wanted, at the value.
#[test]
fn array_value() {
    let e = error_of("array_value.toml");
    let first = e.lines().next().unwrap();
    assert!(
        first.starts_with("tests/fixtures/bad/array_value.toml:4:5: "),
        "location in\n{e}"
    );
    assert!(
        first.contains("invalid type: sequence, expected a number or a formula in quotes"),
        "message in\n{e}"
    );
    assert!(
        e.contains("m = [1, 2]") && e.contains('^'),
        "snippet in\n{e}"
    );
}

#[test]
fn infinite_value() {
    expect(
        "infinite_value.toml",
        "5:5",
        "parameters.k",
        "must be finite",
    );
}

#[test]
fn entry_for_a_missing_coordinate() {
    expect(
        "missing_coordinate.toml",
        "15:4",
        "mass.q1.q3",
        "`q3` is not a coordinate",
    );
}

#[test]
fn duplicate_coordinate_names() {
    expect(
        "duplicate_coordinate.toml",
        "10:8",
        "coordinates[1].name",
        "duplicate coordinate name `q`",
    );
}

#[test]
fn non_integer_exponent() {
    expect(
        "bad_exponent.toml",
        "10:10",
        "mass.q.q",
        "exponent must be an integer",
    );
}

#[test]
fn mass_matrix_that_is_not_positive_definite() {
    let e = error_of("not_positive_definite.toml");
    assert!(
        e.starts_with("tests/fixtures/bad/not_positive_definite.toml: `mass`: "),
        "{e}"
    );
    assert!(e.contains("not positive definite"), "{e}");
}

/// A one-coordinate model with M(q) = `mass` and the coordinate declared by `coordinate`.
fn with_mass(coordinate: &str, mass: &str) -> String {
    format!(
        "name = \"x\"\npotential = \"0\"\n[[coordinates]]\nname = \"q\"\n{coordinate}\n\
         [mass]\nq.q = \"{mass}\"\n"
    )
}

/// M = 1 + 2 cos q is 3 at q = 0 and −1 at q = π: not a mechanical model. The check
/// samples the coordinate's range beyond the reference configuration, so the error names a
/// configuration where M is indefinite; within limits where M stays positive (cos q > −½
/// for |q| < 2π/3), the same model is accepted.
#[test]
fn mass_matrix_indefinite_away_from_the_reference_configuration() {
    let load = |coord: &str, mass: &str| {
        eldyn_codegen::lagrangian::load("x.toml", &with_mass(coord, mass)).map(|_| ())
    };
    let e = load("type = \"revolute\"", "1 + 2*cos(q)")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("x.toml: `mass`: M(q) is not positive definite at q = ["),
        "{e}"
    );
    let q: f64 = e
        .split("q = [")
        .nth(1)
        .and_then(|r| r.split(']').next())
        .and_then(|x| x.parse().ok())
        .unwrap_or_else(|| panic!("no configuration in {e}"));
    assert!(
        1.0 + 2.0 * q.cos() <= 0.0,
        "M({q}) = {} is positive: {e}",
        1.0 + 2.0 * q.cos()
    );
    // The same error on every run: the samples come from a fixed seed.
    let again = load("type = \"revolute\"", "1 + 2*cos(q)")
        .unwrap_err()
        .to_string();
    assert_eq!(e, again);
    load("type = \"revolute\"\nlimits = [-2.0, 2.0]", "1 + 2*cos(q)").unwrap();
    // Limits that reach past 2π/3 bring the indefinite configurations back.
    assert!(load("type = \"revolute\"\nlimits = [-1.0, 3.0]", "1 + 2*cos(q)").is_err());
    // A displacement without limits has no range to sample: checked at q = 0 only.
    load("type = \"prismatic\"", "1 - q^2").unwrap();
    assert!(load("type = \"prismatic\"\nlimits = [-2.0, 2.0]", "1 - q^2").is_err());
}

#[test]
fn toml_syntax_errors_are_located() {
    let e = eldyn_codegen::lagrangian::load("x.toml", "potential = \n").unwrap_err();
    assert_eq!(e.line, Some(1), "{e}");
    let e = eldyn_codegen::lagrangian::load("x.toml", "unknown_key = 1\n").unwrap_err();
    assert!(e.to_string().contains("unknown_key"), "{e}");
}
