//! Hostile descriptions — nested far deeper or grown far larger than any robot needs — are
//! refused with a diagnostic naming the file (and the line and column where a limit is
//! crossed), never with a panic or a stack overflow. The small fixtures of
//! `tests/fixtures/hostile/` cross each nesting limit just past it; the huge shapes are
//! generated here. Tests run on the test harness's 2 MiB threads, a quarter of a main
//! thread's stack, so passing shows the recursion is bounded.

use eldyn_codegen::limits::{
    MAX_ANCESTOR_PAIRS, MAX_BODIES, MAX_DOF, MAX_EXPONENT, MAX_FILE_BYTES, MAX_NESTING, MAX_TERMS,
    MAX_TOKENS, MAX_TOML_DEPTH, MAX_TREE_COORDINATES, MAX_TREE_JOINTS, MAX_XML_DEPTH,
};
use eldyn_tests::workspace;
use std::path::Path;

/// The diagnostic for `text` read as file `name`; panics if it is accepted or panics.
fn refused(name: &str, text: &str) -> String {
    let result = std::panic::catch_unwind(|| {
        eldyn_codegen::load_str(text, Path::new(name), name)
            .and_then(|mut m| eldyn_codegen::emit_module(&mut m))
    });
    match result {
        Ok(Ok(_)) => panic!("{name} was accepted"),
        Ok(Err(d)) => {
            let s = d.to_string();
            assert!(s.starts_with(name), "the diagnostic names the file: {s}");
            assert!(
                s.len() < 2000,
                "the diagnostic stays short: {} bytes",
                s.len()
            );
            s
        }
        Err(_) => panic!("{name} panicked"),
    }
}

fn expect_fixture(file: &str, location: &str, message: &str) {
    let display = format!("tests/fixtures/hostile/{file}");
    let path = workspace().join(&display);
    let e = match eldyn_codegen::load(&path, &display) {
        Ok(_) => panic!("{file} was accepted"),
        Err(d) => d.to_string(),
    };
    let first = e.lines().next().unwrap();
    let prefix = if location.is_empty() {
        format!("{display}: ")
    } else {
        format!("{display}:{location}: ")
    };
    assert!(first.starts_with(&prefix), "{file}: location in\n{e}");
    assert!(first.contains(message), "{file}: message in\n{e}");
}

#[test]
fn fixtures_just_past_each_limit_are_located() {
    let nested = format!("expression nested deeper than {MAX_NESTING} levels");
    // Column 264: `q.q = "` is 7 characters, then 256 parentheses; the 257th is refused.
    expect_fixture("deep_parens.toml", "6:264", &nested);
    // `2 + ` then 256 signs; the 257th is refused.
    expect_fixture("deep_signs.toml", "6:268", &nested);
    // <robot> and <link> are levels 1 and 2, so the 63rd <extra> is level 65.
    expect_fixture(
        "deep_elements.urdf",
        &format!("6:{}", 5 + 7 * 62),
        &format!("XML elements nested deeper than {MAX_XML_DEPTH} levels"),
    );
    expect_fixture(
        "deep_arrays.dh.toml",
        &format!("3:{}", 11 + MAX_TOML_DEPTH),
        &format!("arrays or tables nested deeper than {MAX_TOML_DEPTH} levels"),
    );
    expect_fixture(
        "too_many_coordinates.toml",
        "",
        &format!("the model has 25 coordinates, more than the limit of {MAX_DOF}"),
    );
}

/// A one-coordinate Lagrangian model with mass entry `m`.
fn lagrangian(m: &str) -> String {
    format!("[[coordinates]]\nname = \"q\"\n\n[mass]\nq.q = \"{m}\"\n")
}

/// A chain of `n` moving joints (and `extra` fixed links hanging off the base).
fn urdf_chain(n: usize, extra: usize) -> String {
    let mut s = String::from("<robot name=\"chain\">\n<link name=\"l0\"/>\n");
    for i in 1..=n {
        s += &format!(
            "<link name=\"l{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial></link>\n<joint name=\"j{i}\" type=\"continuous\"><parent link=\"l{}\"/><child link=\"l{i}\"/><origin xyz=\"0 0 0.1\"/><axis xyz=\"0 1 0\"/></joint>\n",
            i - 1
        );
    }
    for i in 0..extra {
        s += &format!("<link name=\"f{i}\"/>\n<joint name=\"fj{i}\" type=\"fixed\"><parent link=\"l0\"/><child link=\"f{i}\"/></joint>\n");
    }
    s + "</robot>\n"
}

/// `arms` chains of `n` continuous joints each, every chain on the base link.
fn urdf_star(arms: usize, n: usize) -> String {
    let mut s = String::from("<robot name=\"star\">\n<link name=\"base\"/>\n");
    for a in 0..arms {
        for i in 1..=n {
            let parent = if i == 1 {
                "base".to_string()
            } else {
                format!("a{a}l{}", i - 1)
            };
            s += &format!(
                "<link name=\"a{a}l{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial></link>\n<joint name=\"a{a}j{i}\" type=\"continuous\"><parent link=\"{parent}\"/><child link=\"a{a}l{i}\"/><origin xyz=\"0 0.1 0.1\"/><axis xyz=\"0 1 0\"/></joint>\n"
            );
        }
    }
    s + "</robot>\n"
}

/// [`urdf_star`] with every joint of the arms from `first_mimic` on following the first
/// joint of the first arm.
fn urdf_star_with_mimics(arms: usize, n: usize, first_mimic: usize) -> String {
    let mut s = urdf_star(arms, n);
    for a in first_mimic..arms {
        for i in 1..=n {
            let joint = format!("<child link=\"a{a}l{i}\"/>");
            s = s.replacen(&joint, &format!("{joint}<mimic joint=\"a0j1\"/>"), 1);
        }
    }
    s
}

/// A DH table of `n` revolute rows.
fn dh_rows(n: usize) -> String {
    let mut s = String::from("convention = \"standard\"\n");
    for i in 0..n {
        s += &format!("[[joint]]\nname = \"j{i}\"\ntype = \"revolute\"\na = 0.1\nalpha = 0.3\nd = 0.0\nmass = 1.0\ncom = [0.0, 0.0, 0.0]\ninertia = [0.1, 0.1, 0.1, 0.0, 0.0, 0.0]\n");
    }
    s
}

#[test]
fn deep_expressions_are_refused_at_the_nesting_limit() {
    let nested = format!("nested deeper than {MAX_NESTING} levels");
    let n = 100_000;
    let shapes = [
        format!("{}1{}", "(".repeat(n), ")".repeat(n)),
        format!("1 + {}q{}", "sin(".repeat(n), ")".repeat(n)),
        format!("2 + {}q", "-".repeat(n)),
        format!("2 + {}(q", "-(".repeat(n / 2)),
        format!("1 + q^{}2{}", "(".repeat(n), ")".repeat(n)),
    ];
    for m in &shapes {
        let e = refused("deep.toml", &lagrangian(m));
        assert!(e.contains(&nested), "{}", &e[..e.len().min(300)]);
        assert!(e.starts_with("deep.toml:5:"), "located on the line: {e}");
    }
    // Just inside the limit is accepted.
    let ok = lagrangian(&format!(
        "{}2 + q^2{}",
        "(".repeat(MAX_NESTING - 1),
        ")".repeat(MAX_NESTING - 1)
    ));
    eldyn_codegen::load_str(&ok, Path::new("ok.toml"), "ok.toml").expect("255 levels load");
}

#[test]
fn powers_of_powers_are_refused_past_the_exponent_limit() {
    let limit = format!("exponent limit of {MAX_EXPONENT}");
    for m in [
        "1 + ((q^64)^64)^64",
        "1 + q^64*q^64*q^64*q^64*q^64",
        "1 + (q*(q^16)^16)",
        "1 + ((((((((((q^2)^2)^2)^2)^2)^2)^2)^2)^2)^2)^2",
        "1 + 1/((q^-64)^64)",
    ] {
        let e = refused("powers.toml", &lagrangian(m));
        assert!(e.contains(&limit), "{m}: {e}");
        assert!(e.starts_with("powers.toml:5:"), "{m}: {e}");
    }
    // At the limit: accepted, generated, and M is 1 + x/(1 + x) with x = q^256.
    let text = lagrangian("1 + (q^16)^16/(1 + (q^16)^16)");
    let mut model = eldyn_codegen::load_str(&text, Path::new("p.toml"), "p.toml").unwrap();
    let x = 1.01f64.powi(256);
    let m = model
        .graph
        .eval(model.mass[0], &model.assignment(&[1.01], &[0.0]));
    assert!((m - (1.0 + x / (1.0 + x))).abs() < 1e-12, "{m}");
    eldyn_codegen::emit_module(&mut model).unwrap();
}

#[test]
fn deep_documents_are_refused_before_their_parsers_recurse() {
    let n = 100_000;
    let urdf = format!(
        "<robot name=\"r\">\n<link name=\"a\">{}{}</link>\n</robot>\n",
        "<x>".repeat(n),
        "</x>".repeat(n)
    );
    let e = refused("deep.urdf", &urdf);
    assert!(
        e.starts_with(&format!("deep.urdf:2:{}: ", 16 + 3 * (MAX_XML_DEPTH - 2))),
        "{e}"
    );
    assert!(e.contains(&format!("nested deeper than {MAX_XML_DEPTH} levels")));
    // Unclosed nesting is malformed XML, reported by the XML parser first.
    let e = refused(
        "open.urdf",
        &format!("<robot name=\"r\">{}", "<x>".repeat(n)),
    );
    assert!(e.contains("malformed XML"), "{e}");
    let toml_deep = format!("x = {}1{}\n", "[".repeat(n), "]".repeat(n));
    let tables = format!("x = {}1{}\n", "{a = ".repeat(n), "}".repeat(n));
    // The refused bracket: `x = ` then one character per array level, five (`{a = `) per
    // table level.
    for (name, text, column) in [
        ("deep.toml", &toml_deep, 5 + MAX_TOML_DEPTH),
        ("deep.dh.toml", &toml_deep, 5 + MAX_TOML_DEPTH),
        ("tables.toml", &tables, 5 + 5 * MAX_TOML_DEPTH),
        ("tables.dh.toml", &tables, 5 + 5 * MAX_TOML_DEPTH),
    ] {
        let e = refused(name, text);
        assert!(e.starts_with(&format!("{name}:1:{column}: ")), "{e}");
        assert!(e.contains(&format!("nested deeper than {MAX_TOML_DEPTH} levels")));
    }
}

#[test]
fn oversized_descriptions_are_refused_with_the_limit() {
    // A file over the size limit, whatever it holds.
    let big = format!("# {}\n{}", "x".repeat(MAX_FILE_BYTES), lagrangian("1"));
    let e = refused("big.toml", &big);
    assert!(
        e.contains(&format!("more than the limit of {MAX_FILE_BYTES} bytes")),
        "{e}"
    );
    // Also when read from disk, without reading it whole.
    let dir = std::env::temp_dir().join(format!("eldyn-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("big.urdf");
    std::fs::write(
        &path,
        format!(
            "<robot name=\"r\"><!-- {} --></robot>",
            "x".repeat(3 * MAX_FILE_BYTES)
        ),
    )
    .unwrap();
    let e = eldyn_codegen::load(&path, "big.urdf")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("big.urdf: "), "{e}");
    assert!(
        e.contains(&format!("{} bytes", 3 * MAX_FILE_BYTES + 33)),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);

    // One expression of more tokens than the limit.
    let long = lagrangian(&vec!["q"; MAX_TOKENS / 2 + 1].join("+"));
    let e = refused("long.toml", &long);
    assert!(
        e.contains(&format!("longer than {MAX_TOKENS} tokens")),
        "{}",
        &e[..300]
    );
    // Many distinct terms (like terms collected first: `q + q + …` would be one term),
    // with M = 8000 + Σ cos(kq) ≥ 1 positive at every q.
    let terms: Vec<String> = (1..8000).map(|k| format!("cos({k}*q)")).collect();
    let e = refused(
        "terms.toml",
        &lagrangian(&format!("8000 + {}", terms.join(" + "))),
    );
    assert!(
        e.contains(&format!("more than the limit of {MAX_TERMS}")),
        "{e}"
    );
    assert!(e.starts_with("terms.toml: "), "{e}");
    // Too many coordinates or bodies, in every format. A tree is bounded by its pairs of
    // joints on one path from the base (a chain of 25 has 325) ...
    let e = refused("chain.urdf", &urdf_chain(25, 0));
    assert!(
        e.contains(&format!(
            "the tree's 25 movable joints make 325 pairs of a joint and a joint on its path from the base (itself included; the deepest path has 25 joints), more than the limit of {MAX_ANCESTOR_PAIRS}"
        )),
        "{e}"
    );
    // ... by its coordinates: six arms of seven ...
    let e = refused("star.urdf", &urdf_star(6, 7));
    assert!(
        e.contains(&format!(
            "the model has 42 coordinates, more than the limit of {MAX_TREE_COORDINATES}"
        )),
        "{e}"
    );
    // ... and by its movable joints, mimic joints included: they are bodies of the passes,
    // though not coordinates. Thirteen arms of five, each joint of the last five arms
    // following the first joint: 40 coordinates, 65 joints and 195 pairs.
    let mimics = urdf_star_with_mimics(13, 5, 8);
    let e = refused("mimics.urdf", &mimics);
    assert!(
        e.contains(&format!(
            "the tree has 65 movable joints (40 coordinates and 25 mimic joints), more than the limit of {MAX_TREE_JOINTS}"
        )),
        "{e}"
    );
    // One mimic joint fewer is within the limits.
    let mimics = urdf_star_with_mimics(13, 5, 8);
    let within = mimics[..mimics.find("<link name=\"a12l5\"").unwrap()].to_string() + "</robot>\n";
    let model = eldyn_codegen::load_str(&within, Path::new("m.urdf"), "m.urdf").unwrap();
    assert_eq!((model.dof(), MAX_TREE_JOINTS), (40, 64));
    let e = refused("links.urdf", &urdf_chain(2, MAX_BODIES));
    assert!(e.starts_with("links.urdf:1:1: "), "{e}");
    assert!(e.contains("robot \"chain\""), "{e}");
    assert!(
        e.contains(&format!("more than the limit of {MAX_BODIES}")),
        "{e}"
    );
    let e = refused("rows.dh.toml", &dh_rows(25));
    assert!(
        e.contains(&format!("325 pairs of a joint and a joint on its path from the base (itself included; the deepest path has 25 joints), more than the limit of {MAX_ANCESTOR_PAIRS}")),
        "{e}"
    );
    let e = refused("rows.dh.toml", &dh_rows(MAX_BODIES + 1));
    assert!(
        e.contains(&format!(
            "{} joints, more than the limit of {MAX_BODIES}",
            MAX_BODIES + 1
        )),
        "{e}"
    );
    let mut coords = String::new();
    for i in 0..=MAX_DOF {
        coords += &format!("[[coordinates]]\nname = \"q{i}\"\n");
    }
    let e = refused("coords.toml", &coords);
    assert!(
        e.contains(&format!("more than the limit of {MAX_DOF}")),
        "{e}"
    );
}

#[test]
fn large_descriptions_within_the_limits_generate() {
    // Thousands of distinct terms in one sum: generated, with the sum split into
    // statements, and the generated module parses (emission checks that).
    let terms: Vec<String> = (1..3000).map(|k| format!("{k}e-6*cos({k}*q)")).collect();
    let text = format!("potential = \"{}\"\n{}", terms.join(" + "), lagrangian("1"));
    let mut model = eldyn_codegen::load_str(&text, Path::new("wide.toml"), "wide.toml").unwrap();
    let module = eldyn_codegen::emit_module(&mut model).unwrap();
    let chained = module
        .lines()
        .filter(|l| l.trim_start().starts_with("let t") && l.contains(" = t") && l.contains(" + "))
        .count();
    assert!(
        chained >= 3000 / eldyn_codegen::emit::MAX_CHAIN - 1,
        "{chained} continued sums"
    );
    // The same terms with one coefficient: multiplied once per group of at most MAX_CHAIN
    // terms, so no parenthesised group is deeper than a chain.
    let terms: Vec<String> = (1..3000).map(|k| format!("0.001*cos({k}*q)")).collect();
    let text = format!("potential = \"{}\"\n{}", terms.join(" + "), lagrangian("1"));
    let mut model = eldyn_codegen::load_str(&text, Path::new("same.toml"), "same.toml").unwrap();
    let module = eldyn_codegen::emit_module(&mut model).unwrap();
    let energy = &module[module.find("fn potential_energy").unwrap()..];
    let energy = energy.split_whitespace().collect::<Vec<_>>().join(" ");
    let groups = energy.matches("0.001 * (").count();
    assert!(
        groups >= 2999 / eldyn_codegen::emit::MAX_CHAIN,
        "{groups} groups"
    );
    // The largest chain and tree the limits allow: a chain of 24 with 300 pairs, and
    // forty coordinates in five arms of eight (180 pairs), as a humanoid's limbs.
    let model = eldyn_codegen::load_str(
        &urdf_chain(24, MAX_BODIES - 24 - 1),
        Path::new("c.urdf"),
        "c.urdf",
    )
    .unwrap();
    assert_eq!(model.dof(), 24);
    let mut model =
        eldyn_codegen::load_str(&urdf_star(5, 8), Path::new("s.urdf"), "s.urdf").unwrap();
    assert_eq!(model.dof(), MAX_TREE_COORDINATES);
    eldyn_codegen::emit_module(&mut model).unwrap();
}
