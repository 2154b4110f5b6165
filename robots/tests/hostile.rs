//! The `eldyn` binary on hostile descriptions: every subcommand that reads a file exits
//! with code 2 and a diagnostic naming the file on standard error — no panic, no stack
//! overflow (which would abort the process with a signal instead of exiting). The huge
//! inputs are written to a scratch folder by the test.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn eldyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eldyn"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .expect("eldyn runs")
}

/// Asserts that `out` is a clean refusal of `file`, whose diagnostic contains `message`.
fn assert_refused(out: &Output, file: &str, message: &str, what: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    let head: String = stderr.chars().take(600).collect();
    assert_eq!(
        out.status.code(),
        Some(2),
        "{what}: exit status, stderr:\n{head}"
    );
    assert!(
        stderr.starts_with(&format!("error: {file}")),
        "{what}: names the file:\n{head}"
    );
    assert!(stderr.contains(message), "{what}: `{message}` in\n{head}");
    for bad in ["panicked", "overflowed", "RUST_BACKTRACE"] {
        assert!(!stderr.contains(bad), "{what}: `{bad}` in\n{head}");
    }
    assert!(out.stdout.is_empty(), "{what}: nothing on standard output");
    assert!(
        stderr.len() < 4000,
        "{what}: {} bytes of diagnostics",
        stderr.len()
    );
}

fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("eldyn-cli-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Every way `eldyn` reads a description file.
fn every_reader(path: &str, message: &str) {
    assert_refused(&eldyn(&["generate", path]), path, message, "generate");
    assert_refused(
        &eldyn(&["eval", path, "--q", "0", "--qd", "0"]),
        path,
        message,
        "eval",
    );
    assert_refused(
        &eldyn(&["bounds", path, "--max-boxes", "10"]),
        path,
        message,
        "bounds",
    );
}

#[test]
fn committed_hostile_fixtures_are_refused_by_every_subcommand() {
    let cases = [
        ("deep_parens.toml", "nested deeper than 256 levels"),
        ("deep_signs.toml", "nested deeper than 256 levels"),
        (
            "deep_elements.urdf",
            "XML elements nested deeper than 64 levels",
        ),
        ("deep_arrays.dh.toml", "nested deeper than 32 levels"),
        ("too_many_coordinates.toml", "more than the limit of 24"),
    ];
    for (file, message) in cases {
        let path = format!("tests/fixtures/hostile/{file}");
        every_reader(&path, message);
    }
    // The location is part of the first line.
    let out = eldyn(&["generate", "tests/fixtures/hostile/deep_parens.toml"]);
    assert!(String::from_utf8_lossy(&out.stderr)
        .starts_with("error: tests/fixtures/hostile/deep_parens.toml:6:264: `mass.q.q`: "));
}

#[test]
fn huge_generated_inputs_are_refused_without_crashing() {
    let dir = scratch();
    let n = 100_000;
    let lagrangian = |m: &str| format!("[[coordinates]]\nname = \"q\"\n\n[mass]\nq.q = \"{m}\"\n");
    let mut chain = String::from("<robot name=\"c\"><link name=\"l0\"/>\n");
    for i in 1..=30 {
        chain += &format!("<link name=\"l{i}\"/><joint name=\"j{i}\" type=\"continuous\"><parent link=\"l{}\"/><child link=\"l{i}\"/></joint>\n", i - 1);
    }
    chain += "</robot>\n";
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "parens.toml",
            lagrangian(&format!("{}1{}", "(".repeat(n), ")".repeat(n))),
            "nested deeper than 256 levels",
        ),
        (
            "calls.toml",
            lagrangian(&format!("2 + {}q{}", "cos(".repeat(n), ")".repeat(n))),
            "nested deeper than 256 levels",
        ),
        (
            "signs.toml",
            lagrangian(&format!("2 + {}q", "-".repeat(n))),
            "nested deeper than 256 levels",
        ),
        (
            "elements.urdf",
            format!(
                "<robot name=\"r\"><link name=\"a\">{}{}</link></robot>",
                "<x>".repeat(n),
                "</x>".repeat(n)
            ),
            "XML elements nested deeper than 64 levels",
        ),
        (
            "arrays.dh.toml",
            format!(
                "convention = \"standard\"\ngravity = {}0{}\n",
                "[".repeat(n),
                "]".repeat(n)
            ),
            "nested deeper than 32 levels",
        ),
        (
            "tables.toml",
            format!("x = {}1{}\n", "{a = ".repeat(n), "}".repeat(n)),
            "nested deeper than 32 levels",
        ),
        (
            "oversized.urdf",
            format!("<robot name=\"r\"><!-- {} --></robot>", "x".repeat(2 << 20)),
            "more than the limit of 1048576 bytes",
        ),
        (
            "long.toml",
            lagrangian(&vec!["q"; 60_000].join(" + ")),
            "longer than 100000 tokens",
        ),
        (
            "chain.urdf",
            chain,
            "the tree's 30 movable joints make 465 pairs",
        ),
    ];
    for (name, text, message) in &cases {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let shown = path.display().to_string();
        every_reader(&shown, message);
    }
    let _ = std::fs::remove_dir_all(Path::new(&dir));
}
