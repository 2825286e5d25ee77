//! The `"tests"` section: graph unit tests, inputs at a point and the value expected there.

use super::TestDecl;
use super::walker::Walker;
use crate::diag::{Diagnostic, codes};
use crate::json::escape_token;
use serde_json::Value;

/// Probe inputs a test may set, with their component counts.
pub const TEST_INPUTS: &[(&str, usize)] = &[
    ("position", 3),
    ("normal", 3),
    ("tangent", 4),
    ("view_dir", 3),
    ("light_dir", 3),
    ("light_color", 3),
    ("ambient", 3),
    ("uv", 2),
    ("uv1", 2),
    ("color", 4),
    ("time", 1),
];

const TEST_FIELDS: &[&str] = &[
    "name",
    "inputs",
    "properties",
    "node",
    "port",
    "expect",
    "tolerance",
];

pub(super) fn parse_tests(w: &mut Walker, v: &Value) -> Vec<TestDecl> {
    let Value::Array(items) = v else {
        w.error(
            codes::WRONG_JSON_TYPE,
            "/tests",
            "`tests` is an array of test objects",
        );
        return Vec::new();
    };
    let mut out = Vec::new();
    for (i, t) in items.iter().enumerate() {
        let pointer = format!("/tests/{i}");
        let Some(m) = w.object(t, &pointer, "a test") else {
            continue;
        };
        w.unknown_fields(m, &pointer, TEST_FIELDS, "a test");
        let name = m
            .get("name")
            .and_then(|v| w.string(v, &format!("{pointer}/name"), "`name`"))
            .map_or_else(|| format!("test {i}"), str::to_owned);
        let mut named = |field: &str,
                         allowed: Option<&[(&str, usize)]>|
         -> Vec<(String, Vec<f64>)> {
            let mut vals = Vec::new();
            let Some(v) = m.get(field) else { return vals };
            let fptr = format!("{pointer}/{field}");
            let Some(obj) = w.object(v, &fptr, &format!("`{field}`")) else {
                return vals;
            };
            for (k, x) in obj {
                let kptr = format!("{fptr}/{}", escape_token(k));
                if let Some(allowed) = allowed {
                    match allowed.iter().find(|(n, _)| n == k) {
                        None => {
                            let names: Vec<&str> = allowed.iter().map(|(n, _)| *n).collect();
                            w.diags.push(
                                Diagnostic::error(
                                    codes::UNKNOWN_FIELD,
                                    format!("unknown test input `{k}`"),
                                )
                                .at(&kptr)
                                .at_key()
                                .note(format!("test inputs are: {}", names.join(", "))),
                            );
                            continue;
                        }
                        Some((_, n)) => {
                            if let Some(values) = w.numbers(x, &kptr, "a test input") {
                                if values.len() != *n {
                                    w.error(
                                        codes::WRONG_JSON_TYPE,
                                        &kptr,
                                        format!("`{k}` takes {n} numbers, found {}", values.len()),
                                    );
                                } else {
                                    vals.push((k.clone(), values));
                                }
                            }
                            continue;
                        }
                    }
                }
                if let Some(values) = w.numbers(x, &kptr, "a property value") {
                    vals.push((k.clone(), values));
                }
            }
            vals
        };
        let inputs = named("inputs", Some(TEST_INPUTS));
        let properties = named("properties", None);
        let node = m
            .get("node")
            .and_then(|v| w.string(v, &format!("{pointer}/node"), "`node`"))
            .map(str::to_owned);
        let port = m
            .get("port")
            .and_then(|v| w.string(v, &format!("{pointer}/port"), "`port`"))
            .map(str::to_owned);
        let Some(expect) = (match m.get("expect") {
            Some(v) => w.numbers(v, &format!("{pointer}/expect"), "`expect`"),
            None => {
                w.error(
                    codes::MISSING_FIELD,
                    &pointer,
                    "a test needs `expect`: the expected value",
                );
                None
            }
        }) else {
            continue;
        };
        let tolerance = match m.get("tolerance") {
            None => 1e-4,
            Some(v) => match w.number(v, &format!("{pointer}/tolerance"), "`tolerance`") {
                Some(t) if t >= 0.0 => t,
                Some(_) => {
                    w.error(
                        codes::BAD_NUMBER,
                        &format!("{pointer}/tolerance"),
                        "a tolerance is not negative",
                    );
                    continue;
                }
                None => continue,
            },
        };
        out.push(TestDecl {
            name,
            pointer,
            inputs,
            properties,
            node,
            port,
            expect,
            tolerance,
        });
    }
    out
}
