//! A small command-line parser: positional arguments, `--key value` options and flags.

use crate::CliError;
use std::collections::BTreeMap;

/// Parsed arguments of one command.
pub struct Args {
    /// Positional arguments in order.
    pub positional: Vec<String>,
    options: BTreeMap<String, String>,
    flags: Vec<String>,
}

impl Args {
    /// Parses `argv`, accepting the given option names (with a value) and flags.
    pub fn parse(argv: &[String], options: &[&str], flags: &[&str]) -> Result<Args, CliError> {
        let mut out = Args {
            positional: Vec::new(),
            options: BTreeMap::new(),
            flags: Vec::new(),
        };
        let mut i = 0;
        while i < argv.len() {
            let a = &argv[i];
            if let Some(name) = a.strip_prefix("--") {
                let (name, inline) = match name.split_once('=') {
                    Some((n, v)) => (n, Some(v.to_string())),
                    None => (name, None),
                };
                if options.contains(&name) {
                    let value = match inline {
                        Some(v) => v,
                        None => {
                            i += 1;
                            argv.get(i)
                                .cloned()
                                .ok_or_else(|| CliError(format!("option --{name} needs a value")))?
                        }
                    };
                    if out.options.insert(name.to_string(), value).is_some() {
                        return Err(CliError(format!("option --{name} given twice")));
                    }
                } else if flags.contains(&name) && inline.is_none() {
                    out.flags.push(name.to_string());
                } else {
                    return Err(CliError(format!("unknown option --{name}")));
                }
            } else {
                out.positional.push(a.clone());
            }
            i += 1;
        }
        Ok(out)
    }

    /// The value of option `name`, if given.
    pub fn option(&self, name: &str) -> Option<&str> {
        self.options.get(name).map(String::as_str)
    }

    /// Whether flag `name` was given.
    pub fn flag(&self, name: &str) -> bool {
        self.flags.iter().any(|f| f == name)
    }

    /// The single positional argument, named `what` in the error.
    pub fn one_positional(&self, what: &str) -> Result<&str, CliError> {
        match self.positional.as_slice() {
            [one] => Ok(one),
            [] => Err(CliError(format!("missing {what}"))),
            _ => Err(CliError(format!(
                "expected one {what}, got {}",
                self.positional.len()
            ))),
        }
    }

    /// A comma-separated vector option of length `n`; `None` when absent.
    pub fn vector(&self, name: &str, n: usize) -> Result<Option<Vec<f64>>, CliError> {
        let Some(text) = self.option(name) else {
            return Ok(None);
        };
        let v = parse_vector(text).map_err(|e| CliError(format!("--{name}: {e}")))?;
        if v.len() != n {
            return Err(CliError(format!(
                "--{name}: expected {n} values, got {}",
                v.len()
            )));
        }
        Ok(Some(v))
    }
}

/// Parses `a,b,c` into finite numbers; empty text is the empty vector (a model without
/// coordinates).
pub fn parse_vector(text: &str) -> Result<Vec<f64>, String> {
    if text.trim().is_empty() {
        return Ok(Vec::new());
    }
    text.split(',')
        .map(|s| {
            let s = s.trim();
            let x: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
            if x.is_finite() {
                Ok(x)
            } else {
                Err(format!("`{s}` is not finite"))
            }
        })
        .collect()
}
