//! Damaged descriptions never panic the generator: truncations, random edits, and
//! duplicated, nested and multiplied parts of every bundled description (Lagrangian, URDF
//! and DH) either load or give a diagnostic naming the file.

use eldyn_tests::{description, Rng};
use std::path::Path;

fn check(text: &str, name: &str) {
    check_with(text, name, true);
}

/// Loads `text` as file `name` (and emits the model when `emit`); a failure must be a
/// diagnostic naming the file, never a panic. Returns the diagnostic, `None` when accepted.
fn check_with(text: &str, name: &str, emit: bool) -> Option<String> {
    let path = Path::new(name);
    match std::panic::catch_unwind(|| {
        eldyn_codegen::load_str(text, path, name).map(|mut m| {
            if emit {
                eldyn_codegen::emit_module(&mut m).map(|_| ())
            } else {
                Ok(())
            }
        })
    }) {
        Ok(Ok(Ok(_))) => None,
        Ok(Ok(Err(d))) | Ok(Err(d)) => {
            let s = d.to_string();
            assert!(s.starts_with(name), "diagnostic names the file: {s}");
            Some(s)
        }
        Err(_) => panic!("panic on input:\n{text}"),
    }
}

#[test]
fn truncations_and_random_edits_never_panic() {
    let alphabet: Vec<char> = "\"'=[]{}.,()*+-/^ \n#q12eé\\u0".chars().collect();
    for file in ["pelican.toml", "boom_crane.toml", "pendulum.toml"] {
        let text = std::fs::read_to_string(description(file)).unwrap();
        let cuts: Vec<usize> = text.char_indices().map(|(i, _)| i).step_by(3).collect();
        for &i in &cuts {
            check(&text[..i], file);
        }
        let mut rng = Rng::new(17);
        let chars: Vec<char> = text.chars().collect();
        for _ in 0..400 {
            let mut edited = chars.clone();
            for _ in 0..1 + (rng.next_u64() % 4) as usize {
                let at = (rng.next_u64() as usize) % edited.len();
                let c = alphabet[(rng.next_u64() as usize) % alphabet.len()];
                match rng.next_u64() % 3 {
                    0 => edited[at] = c,
                    1 => edited.insert(at, c),
                    _ => {
                        edited.remove(at);
                    }
                }
            }
            check(&edited.iter().collect::<String>(), file);
        }
    }
    // Escapes inside an expression string shift byte offsets; the diagnostic must not slice
    // inside a character.
    check(
        "potential = \"\\u00e9\\u00e9 + é\"\n[[coordinates]]\nname = \"q\"\n[mass]\nq.q = \"1\"\n",
        "x.toml",
    );
}

/// Structural mutations of a line-oriented description: a block of lines duplicated,
/// multiplied many times, or wrapped in many levels of `open`/`close` lines.
fn structural_mutations(
    text: &str,
    rng: &mut Rng,
    count: usize,
    wrap: &dyn Fn(&str) -> (String, String),
) -> Vec<String> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for k in 0..count {
        let a = (rng.next_u64() as usize) % lines.len();
        let b = (a + 1 + (rng.next_u64() as usize) % 12).min(lines.len());
        let block = lines[a..b].join("\n");
        let (head, tail) = (lines[..a].join("\n"), lines[b..].join("\n"));
        let middle = match k % 3 {
            // Duplicated once.
            0 => format!("{block}\n{block}"),
            // Multiplied: up to 2000 copies.
            1 => vec![block.as_str(); 2 + (rng.next_u64() % 2000) as usize].join("\n"),
            // Nested up to 200 levels deep around the block.
            _ => {
                let depth = 1 + (rng.next_u64() % 200) as usize;
                let (open, close) = wrap(lines[a]);
                format!("{}{block}{}", open.repeat(depth), close.repeat(depth))
            }
        };
        out.push(format!("{head}\n{middle}\n{tail}"));
    }
    out
}

/// Truncations and random character edits of `text`.
fn damaged(text: &str, rng: &mut Rng, step: usize, edits: usize, alphabet: &[char]) -> Vec<String> {
    let mut out: Vec<String> = text
        .char_indices()
        .map(|(i, _)| i)
        .step_by(step)
        .map(|i| text[..i].to_string())
        .collect();
    let chars: Vec<char> = text.chars().collect();
    for _ in 0..edits {
        let mut edited = chars.clone();
        for _ in 0..1 + (rng.next_u64() % 4) as usize {
            let at = (rng.next_u64() as usize) % edited.len();
            let c = alphabet[(rng.next_u64() as usize) % alphabet.len()];
            match rng.next_u64() % 3 {
                0 => edited[at] = c,
                1 => edited.insert(at, c),
                _ => {
                    edited.remove(at);
                }
            }
        }
        out.push(edited.into_iter().collect());
    }
    out
}

#[test]
fn damaged_urdf_files_never_panic() {
    let alphabet: Vec<char> = "<>/=\"' \n!-?[]&;#x0123456789.e-éü".chars().collect();
    // An element wrapped in copies of its own tag, or in unknown elements.
    let wrap = |line: &str| -> (String, String) {
        let tag: String = line
            .trim_start()
            .trim_start_matches('<')
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        if tag.is_empty() {
            ("<extra>".into(), "</extra>".into())
        } else {
            (format!("<{tag}>"), format!("</{tag}>"))
        }
    };
    for file in ["pelican.urdf", "gripper_arm.urdf", "ur5.urdf", "panda.urdf"] {
        let text = std::fs::read_to_string(description(file)).unwrap();
        // Emitting every accepted variant of the 7-joint arms would dominate the run time;
        // their loading is what the mutations reach.
        let emit = file == "pelican.urdf";
        let mut rng = Rng::new(23);
        let mut results = Vec::new();
        for t in damaged(&text, &mut rng, 7, 150, &alphabet) {
            results.push(check_with(&t, file, emit));
        }
        for t in structural_mutations(&text, &mut rng, 60, &wrap) {
            results.push(check_with(&t, file, emit));
        }
        // The mutations reach past the XML parser: some variants load, some are refused
        // by the specification checks, and some by the nesting limit.
        let refused = |needle: &str| results.iter().flatten().any(|e| e.contains(needle));
        assert!(
            results.iter().any(Option::is_none),
            "{file}: no variant loads"
        );
        assert!(refused("malformed XML"), "{file}");
        assert!(refused("nested deeper than"), "{file}");
        assert!(
            results
                .iter()
                .flatten()
                .any(|e| !e.contains("malformed XML")),
            "{file}: every refusal is an XML syntax error"
        );
    }
}

#[test]
fn damaged_dh_tables_never_panic() {
    let alphabet: Vec<char> = "\"'=[]{}.,#\n 0123456789e-+_aj".chars().collect();
    let wrap = |line: &str| -> (String, String) {
        if line.starts_with("[[") {
            ("[[joint]]\nname = \"x\"\n".into(), String::new())
        } else {
            ("x = [".into(), "]\n".into())
        }
    };
    let file = "puma560.dh.toml";
    let text = std::fs::read_to_string(description(file)).unwrap();
    let mut rng = Rng::new(29);
    let mut results = Vec::new();
    for t in damaged(&text, &mut rng, 3, 300, &alphabet) {
        results.push(check_with(&t, file, false));
    }
    for t in structural_mutations(&text, &mut rng, 60, &wrap) {
        results.push(check_with(&t, file, false));
    }
    let refused = |needle: &str| results.iter().flatten().any(|e| e.contains(needle));
    assert!(results.iter().any(Option::is_none), "no variant loads");
    assert!(
        refused("nested deeper than"),
        "a wrapped variant crosses the TOML limit"
    );
    assert!(
        refused("duplicate"),
        "a duplicated joint is refused as a duplicate"
    );
    // Values nested in brackets far past the TOML limit.
    for depth in [10, 33, 1000, 100_000] {
        let nested = text.replacen("com = [", &format!("com = {}", "[".repeat(depth)), 1);
        check_with(&nested, file, false);
    }
}

#[test]
fn structurally_damaged_lagrangian_files_never_panic() {
    let wrap = |_: &str| -> (String, String) { ("x = [".into(), "]\n".into()) };
    for file in ["pelican.toml", "boom_crane.toml", "pendulum.toml"] {
        let text = std::fs::read_to_string(description(file)).unwrap();
        let mut rng = Rng::new(31);
        for t in structural_mutations(&text, &mut rng, 90, &wrap) {
            check(&t, file);
        }
    }
}
