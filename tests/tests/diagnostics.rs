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

#[test]
fn toml_syntax_errors_are_located() {
    let e = eldyn_codegen::lagrangian::load("x.toml", "potential = \n").unwrap_err();
    assert_eq!(e.line, Some(1), "{e}");
    let e = eldyn_codegen::lagrangian::load("x.toml", "unknown_key = 1\n").unwrap_err();
    assert!(e.to_string().contains("unknown_key"), "{e}");
}
