//! The `"tests"` section: graph unit tests, inputs at a point and the value expected there.

use super::TestDecl;
use super::walker::Walker;
use crate::diag::{Diagnostic, codes};
use crate::json::escape_token;
use serde_json::{Map, Value};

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
        if let Some(test) = parse_test(w, m, i, pointer) {
            out.push(test);
        }
    }
    out
}

/// Test `i` (at `pointer`); None when its expectation or tolerance cannot be read.
fn parse_test(
    w: &mut Walker,
    m: &Map<String, Value>,
    i: usize,
    pointer: String,
) -> Option<TestDecl> {
    w.unknown_fields(m, &pointer, TEST_FIELDS, "a test");
    let mut string = |field: &str| {
        m.get(field)
            .and_then(|v| w.string(v, &format!("{pointer}/{field}"), &format!("`{field}`")))
            .map(str::to_owned)
    };
    let name = string("name").unwrap_or_else(|| format!("test {i}"));
    let node = string("node");
    let port = string("port");
    let inputs = named(w, m, &pointer, "inputs", Some(TEST_INPUTS));
    let properties = named(w, m, &pointer, "properties", None);
    let expect = match m.get("expect") {
        Some(v) => w.numbers(v, &format!("{pointer}/expect"), "`expect`"),
        None => {
            w.error(
                codes::MISSING_FIELD,
                &pointer,
                "a test needs `expect`: the expected value",
            );
            None
        }
    }?;
    let tolerance = match m.get("tolerance") {
        None => 1e-4,
        Some(v) => {
            let tptr = format!("{pointer}/tolerance");
            let t = w.number(v, &tptr, "`tolerance`")?;
            if t < 0.0 {
                w.error(codes::BAD_NUMBER, &tptr, "a tolerance is not negative");
                return None;
            }
            t
        }
    };
    Some(TestDecl {
        name,
        pointer,
        inputs,
        properties,
        node,
        port,
        expect,
        tolerance,
    })
}

/// The numbers under `field` by name: probe inputs (`allowed`, with their component counts)
/// or property values (any name: the test runner checks them against the properties).
fn named(
    w: &mut Walker,
    m: &Map<String, Value>,
    pointer: &str,
    field: &str,
    allowed: Option<&[(&str, usize)]>,
) -> Vec<(String, Vec<f64>)> {
    let mut vals = Vec::new();
    let Some(v) = m.get(field) else { return vals };
    let fptr = format!("{pointer}/{field}");
    let Some(obj) = w.object(v, &fptr, &format!("`{field}`")) else {
        return vals;
    };
    for (k, x) in obj {
        let kptr = format!("{fptr}/{}", escape_token(k));
        let Some(allowed) = allowed else {
            if let Some(values) = w.numbers(x, &kptr, "a property value") {
                vals.push((k.clone(), values));
            }
            continue;
        };
        let Some((_, n)) = allowed.iter().find(|(n, _)| n == k) else {
            let names: Vec<&str> = allowed.iter().map(|(n, _)| *n).collect();
            w.diags.push(
                Diagnostic::error(codes::UNKNOWN_FIELD, format!("unknown test input `{k}`"))
                    .at(&kptr)
                    .at_key()
                    .note(format!("test inputs are: {}", names.join(", "))),
            );
            continue;
        };
        match w.numbers(x, &kptr, "a test input") {
            Some(values) if values.len() != *n => w.error(
                codes::WRONG_JSON_TYPE,
                &kptr,
                format!("`{k}` takes {n} numbers, found {}", values.len()),
            ),
            Some(values) => vals.push((k.clone(), values)),
            None => {}
        }
    }
    vals
}
