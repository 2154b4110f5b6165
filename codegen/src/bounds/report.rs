//! The bounds as JSON text.

use super::constants::{Bounds, Value};

impl Bounds {
    /// The bounds as JSON text:
    /// `{"robot":…,"domain":[[lo,hi],…],"parameters":{"name":[lo,hi],…},"textbook":{"beta":…,"kM":…,"kC1":…,"kC2":…,"kg":…},
    /// "tight":{"lambda_min":…,"lambda_max":…,"kM":…,"kM_prime":…,"kC1":…,"kC2":…,"kg":…,
    /// "k_prime":…},"residual":{"s1":…,"s2":…,"kh1":…,"kh2":…}}`, each value
    /// `{"certified":x,"sampled":y}` or `{"unbounded":"reason"}`; `"residual"` is `null`
    /// without trajectory bounds, an unlimited coordinate's domain entry is `null`, and
    /// `"parameters"` is empty when the constants hold at the description's values only.
    pub fn to_json(&self) -> String {
        let domain: Vec<String> = self
            .domain
            .iter()
            .map(|d| match d {
                Some((lo, hi)) => format!("[{},{}]", json_number(*lo), json_number(*hi)),
                None => "null".to_string(),
            })
            .collect();
        let parameters: Vec<String> = self
            .parameters
            .iter()
            .map(|(name, lo, hi)| {
                format!(
                    "{}:[{},{}]",
                    json_string(name),
                    json_number(*lo),
                    json_number(*hi)
                )
            })
            .collect();
        let obj = |items: &[(&str, &Value)]| {
            let parts: Vec<String> = items
                .iter()
                .map(|(k, v)| format!("{}:{}", json_string(k), v.to_json()))
                .collect();
            format!("{{{}}}", parts.join(","))
        };
        let t = &self.textbook;
        let textbook = obj(&[
            ("beta", &t.beta),
            ("kM", &t.k_m),
            ("kC1", &t.k_c1),
            ("kC2", &t.k_c2),
            ("kg", &t.k_g),
        ]);
        let s = &self.tight;
        let tight = obj(&[
            ("lambda_min", &s.lambda_min),
            ("lambda_max", &s.lambda_max),
            ("kM", &s.k_m),
            ("kM_prime", &s.k_m_prime),
            ("kC1", &s.k_c1),
            ("kC2", &s.k_c2),
            ("kg", &s.k_g),
            ("k_prime", &s.k_prime),
        ]);
        let residual = match &self.residual {
            Some(r) => obj(&[
                ("s1", &r.s1),
                ("s2", &r.s2),
                ("kh1", &r.kh1),
                ("kh2", &r.kh2),
            ]),
            None => "null".to_string(),
        };
        format!(
            "{{\"robot\":{},\"domain\":[{}],\"parameters\":{{{}}},\"textbook\":{},\"tight\":{},\"residual\":{}}}",
            json_string(&self.robot),
            domain.join(","),
            parameters.join(","),
            textbook,
            tight,
            residual
        )
    }
}

/// A finite number in JSON (shortest round-trip form); `null` otherwise.
pub(super) fn json_number(x: f64) -> String {
    if x.is_finite() {
        format!("{x:?}")
    } else {
        "null".to_string()
    }
}

/// A JSON string literal.
pub(super) fn json_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}
