//! Property test: random well-typed material documents build, their WGSL validates with naga in
//! every precision mode with and without shader-f16, and the output is byte-deterministic.
//!
//! The generator (`generator/mod.rs`, shared with `preview/tests/random_probes.rs`) keeps its own
//! model of the spec's type rules (section 2), takes each op's ports, outputs and settings from
//! `catalog::all()` (`the_generator_models_every_catalog_node` fails on a node kind it cannot
//! make), and draws every input from an earlier node, a property or a literal of a fitting type
//! (swizzling where a width has to change), so that most documents type-check and the test
//! exercises code generation rather than the checker. A document that the compiler rejects may
//! only be rejected with user-facing errors: never E0900 (internal error), never a panic.
//!
//! `PROPTEST_CASES=2000 cargo test -p matgraph-codegen --test random_graphs` runs a longer
//! search; `success_rate` prints how many generated documents build. To shrink a failing
//! document further than proptest does, save it to a file and run
//! `MATGRAPH_MINIMIZE=path cargo test -p matgraph-codegen --test random_graphs minimize -- --ignored --nocapture`.

mod generator;

use generator::{document, oracle_probes, plan};
use matgraph_codegen::{Options, Precision};
use matgraph_graph::eval::Emulation;
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, TestRunner};
use serde_json::{Value, json};
use std::collections::BTreeMap;

// ---------------------------------------------------------------------------------------------
// The property.

const ALL_OPTIONS: [Options; 6] = [
    Options {
        shader_f16: false,
        precision: Precision::Declared,
        light: matgraph_codegen::LightKind::Any,
    },
    Options {
        shader_f16: true,
        precision: Precision::Declared,
        light: matgraph_codegen::LightKind::Any,
    },
    Options {
        shader_f16: false,
        precision: Precision::AllFloat,
        light: matgraph_codegen::LightKind::Any,
    },
    Options {
        shader_f16: true,
        precision: Precision::AllFloat,
        light: matgraph_codegen::LightKind::Any,
    },
    Options {
        shader_f16: false,
        precision: Precision::Strict,
        light: matgraph_codegen::LightKind::Any,
    },
    Options {
        shader_f16: true,
        precision: Precision::Strict,
        light: matgraph_codegen::LightKind::Any,
    },
];

/// How a document fared.
#[derive(Debug, Default, Clone, PartialEq, Eq)]
struct Outcome {
    /// Modes (of six) in which it built.
    built: usize,
    /// Error codes of the rejections (user-facing ones only), per mode.
    rejected: Vec<&'static str>,
    /// Failures that match a known bug (see `KNOWN_BUGS`), per mode.
    known: Vec<&'static str>,
}

/// Bugs found by this test and not fixed yet: (text in the failure, the regression test that
/// reproduces it), e.g. `("Division by zero", "bug_int_division_by_constant_zero")`. The
/// property tolerates these so that it keeps guarding everything else; remove an entry when its
/// regression test passes. (All six found so far are fixed.)
const KNOWN_BUGS: &[(&str, &str)] = &[];

fn known_bug(err: &str) -> Option<&'static str> {
    KNOWN_BUGS
        .iter()
        .find(|(text, _)| err.contains(text))
        .map(|(_, test)| *test)
}

fn describe(diags: &matgraph_graph::Diagnostics) -> String {
    diags
        .0
        .iter()
        .filter(|d| d.is_error())
        .map(|d| format!("{} {}", d.code, d.message))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Checks one document in every mode. `Err` names the broken invariant first (`internal error`,
/// `naga`, `nondeterministic`, ...), then the details; failures of known bugs are counted in the
/// outcome instead where `tolerate_known`.
fn check_document(text: &str, tolerate_known: bool) -> Result<Outcome, String> {
    let mut outcome = Outcome::default();
    let (material, diags) = matgraph_graph::compile(text);
    if diags.0.iter().any(|d| d.code == "E0900") {
        return Err(format!("internal error in check:\n{}", describe(&diags)));
    }
    if material.is_none() && !diags.has_errors() {
        return Err("check returned no material and no error".into());
    }
    for opts in ALL_OPTIONS {
        match check_mode(text, material.as_ref(), opts) {
            Ok(None) => outcome.built += 1,
            Ok(Some(codes)) => outcome.rejected.extend(codes),
            Err(e) => match known_bug(&e) {
                Some(bug) if tolerate_known => outcome.known.push(bug),
                _ => return Err(e),
            },
        }
    }
    Ok(outcome)
}

/// One mode: `Ok(None)` built and checked, `Ok(Some(codes))` rejected with user-facing errors.
fn check_mode(
    text: &str,
    material: Option<&matgraph_graph::Material>,
    opts: Options,
) -> Result<Option<Vec<&'static str>>, String> {
    let mode = format!("{:?} f16={}", opts.precision, opts.shader_f16);
    let (built, diags) = matgraph_codegen::build(text, &opts);
    if diags.0.iter().any(|d| d.code == "E0900") {
        return Err(format!(
            "internal error in build ({mode}):\n{}",
            describe(&diags)
        ));
    }
    let Some((m, shader)) = built else {
        if !diags.has_errors() {
            return Err(format!("build ({mode}) failed without an error"));
        }
        let mut codes: Vec<&'static str> = diags
            .0
            .iter()
            .filter(|d| d.is_error())
            .map(|d| d.code.as_str())
            .collect();
        codes.dedup();
        return Ok(Some(codes));
    };
    if diags.has_errors() {
        return Err(format!("build ({mode}) succeeded with errors"));
    }
    if let Err((msg, line)) = matgraph_codegen::validate(&shader.wgsl, opts.shader_f16) {
        return Err(format!(
            "naga rejects the WGSL ({mode}): {msg}\nline: {line:?}\n{}",
            shader.wgsl
        ));
    }
    let uses_f16 = shader.wgsl.contains("enable f16;");
    if uses_f16 != shader.interface.uses_f16 {
        return Err(format!("uses_f16 disagrees with the WGSL ({mode})"));
    }
    if uses_f16 && (!opts.shader_f16 || opts.precision == Precision::AllFloat) {
        return Err(format!("f16 used where the target has none ({mode})"));
    }
    if !uses_f16 && let Err((msg, _)) = matgraph_codegen::validate(&shader.wgsl, false) {
        return Err(format!("WGSL without f16 needs shader-f16 ({mode}): {msg}"));
    }
    // Determinism: the same text again, and the checked material through `generate`.
    let (again, _) = matgraph_codegen::build(text, &opts);
    let Some((m2, shader2)) = again else {
        return Err(format!(
            "nondeterministic: the second build failed ({mode})"
        ));
    };
    if shader2.wgsl != shader.wgsl {
        return Err(format!(
            "nondeterministic WGSL ({mode}):\n{}\n----\n{}",
            shader.wgsl, shader2.wgsl
        ));
    }
    if shader.layout_report(&m) != shader2.layout_report(&m2) {
        return Err(format!("nondeterministic layout report ({mode})"));
    }
    if let Some(mat) = material {
        match matgraph_codegen::generate(mat, &opts) {
            Ok(s) if s.wgsl == shader.wgsl => {}
            Ok(_) => return Err(format!("nondeterministic: generate differs ({mode})")),
            Err(d) => return Err(format!("generate fails ({mode}):\n{}", describe(&d))),
        }
    }
    Ok(None)
}

/// `check_document`, with panics turned into failures.
fn check_catching(text: &str, tolerate_known: bool) -> Result<Outcome, String> {
    let text = text.to_owned();
    std::panic::catch_unwind(move || check_document(&text, tolerate_known)).unwrap_or_else(|e| {
        let msg = e
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| (*s).to_owned()))
            .unwrap_or_default();
        Err(format!("panic: {msg}"))
    })
}

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200)
}

proptest! {
    #![proptest_config(Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    })]

    #[test]
    fn random_graphs_build_validate_and_are_deterministic(plan in plan()) {
        let text = document(&plan);
        if let Err(e) = check_document(&text, true) {
            prop_assert!(false, "{e}\n---- document ----\n{text}");
        }
    }
}

/// Error codes the generator may legitimately meet, with why: every other rejection is an
/// unknown error and fails `success_rate` (the generator's model of the type rules and the
/// compiler disagree, which is a bug in one of them).
const EXPECTED_REJECTIONS: &[(&str, &str)] = &[
    (
        "E0107",
        "`EXTREME` draws int literals beyond i32 (3e9), which are a user error",
    ),
    (
        "E0205",
        "`EXTREME` literals can fold to a constant beyond f32's range (1e30 * 1e20)",
    ),
    (
        "E0010",
        "`EXTREME` draws int property defaults beyond i32 (-1e30), which are a user error",
    ),
    (
        "E0206",
        "`settings` draws `\"evaluate\": \"vertex\"` on lighting nodes whatever they read, and a \
         term that reads a texture or a derivative cannot move to the vertex stage (a user error)",
    ),
];

/// Most generated documents must build, or the property tests the checker, not code generation;
/// none may break an invariant or hit a known bug, and every rejection must be an expected one.
#[test]
fn success_rate() {
    let n = cases().min(400);
    let mut runner = TestRunner::deterministic();
    let strategy = plan();
    let (mut built, mut total) = (0usize, 0usize);
    let mut codes: BTreeMap<&'static str, usize> = BTreeMap::new();
    let mut failures: Vec<String> = Vec::new();
    let mut known = 0;
    let mut unknown: Vec<String> = Vec::new();
    let (mut node_count, mut dead) = (0, 0);
    for _ in 0..n {
        let plan = strategy.new_tree(&mut runner).unwrap().current();
        let text = document(&plan);
        let doc: Value = serde_json::from_str(&text).unwrap();
        node_count += doc["nodes"].as_object().map_or(0, |m| {
            m.values()
                .filter(|n| !n["op"].as_str().unwrap_or_default().ends_with("_output"))
                .count()
        });
        let (_, diags) = matgraph_graph::compile(&text);
        dead += diags.0.iter().filter(|d| d.code == "W0001").count();
        total += 1;
        match check_catching(&text, true) {
            Ok(o) => {
                if o.built == ALL_OPTIONS.len() {
                    built += 1;
                }
                if std::env::var("MATGRAPH_SHOW_REJECTED").is_ok() && !o.rejected.is_empty() {
                    println!("rejected {:?}:\n{text}", o.rejected);
                }
                for c in o.rejected {
                    *codes.entry(c).or_default() += 1;
                    if !EXPECTED_REJECTIONS.iter().any(|(e, _)| *e == c) && unknown.len() < 3 {
                        unknown.push(format!("{c}:\n{text}"));
                    }
                }
                if !o.known.is_empty() {
                    known += 1;
                }
            }
            Err(e) => failures.push(format!("{e}\n---- document ----\n{text}")),
        }
    }
    println!(
        "{built}/{total} generated documents build in all 6 modes ({:.1}%), {known} hit a known \
         bug, {} break an invariant; mean {:.1} nodes, {:.0}% of them live; rejections \
         by code (per mode): {codes:?}",
        100.0 * built as f64 / total as f64,
        failures.len(),
        node_count as f64 / total as f64,
        100.0 - 100.0 * dead as f64 / node_count as f64
    );
    assert!(
        failures.is_empty(),
        "{} generated documents break an invariant; the first:\n{}",
        failures.len(),
        failures[0]
    );
    assert_eq!(known, 0, "documents hit a known bug (KNOWN_BUGS)");
    let unexpected: Vec<_> = codes
        .keys()
        .filter(|c| !EXPECTED_REJECTIONS.iter().any(|(e, _)| e == *c))
        .collect();
    assert!(
        unexpected.is_empty(),
        "rejections with codes the generator should never meet: {unexpected:?}; e.g.\n{}",
        unknown.join("\n----\n")
    );
    assert!(
        built * 10 >= total * 7,
        "only {built} of {total} generated documents build; rejections: {codes:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// A semantic oracle: the reference evaluator emulating each precision mode (declared, all-float,
// strict; with and without shader-f16) against the exact (f64) value of the same graph, within
// the mode's bound (`generator::expected`: each rounding point's unit, f32 2^-24, f16 2^-11,
// fixed 1/512, times the largest magnitude, plus four times what perturbing every leaf by that
// unit changes). `preview/tests/random_probes.rs` holds the generated WGSL to the same bounds on
// the GPU.

#[derive(Default, Debug)]
struct OracleTally {
    /// Points (graph x probe x mode) compared.
    checked: usize,
    skipped: BTreeMap<&'static str, usize>,
    failures: Vec<String>,
    /// The largest |mode - exact| / bound seen (how much of the bound is used), per mode.
    worst_ratio: BTreeMap<String, f64>,
}

fn mode_name((precision, f16): (Precision, bool)) -> String {
    format!("{precision:?}{}", if f16 { " f16" } else { "" })
}

/// Checks one document at every probe in `mode`, the mode's values taken from `material`
/// (the document's own, or a deliberately wrong one for the can-fail control).
fn oracle_mode(text: &str, wrong: Option<f64>, mode: (Precision, bool), tally: &mut OracleTally) {
    let (Some(material), _) = matgraph_graph::compile(text) else {
        return;
    };
    let roots = material.roots().handles();
    if roots.is_empty() {
        return;
    }
    for probe in oracle_probes() {
        let want = match generator::expected(&material, &probe, &roots, mode, false) {
            Ok(w) => w,
            Err(why) => {
                *tally.skipped.entry(why).or_default() += 1;
                continue;
            }
        };
        let (m, p) = match wrong {
            Some(k) => generator::scaled_constants(&material, &probe, k),
            None => (material.clone(), probe.clone()),
        };
        let emulation = Emulation::of(mode.0, mode.1);
        let values = matgraph_reference::probe_values(&m, &p, &[], emulation).expect("probe");
        let got: Vec<f64> = roots
            .iter()
            .flat_map(|h| values[h.index()].as_slice().to_vec())
            .collect();
        tally.checked += 1;
        let ratio = tally.worst_ratio.entry(mode_name(mode)).or_default();
        *ratio = ratio.max(want.share(&got));
        if let Some(miss) = want.first_miss(&got) {
            tally.failures.push(format!(
                "{}: {miss}; probe {probe:?}\n{text}",
                mode_name(mode)
            ));
        }
    }
}

#[test]
fn every_mode_agrees_with_the_exact_reference_within_its_bound() {
    let n = cases().min(200);
    let mut runner = TestRunner::deterministic();
    let strategy = plan();
    let mut tally = OracleTally::default();
    for _ in 0..n {
        let text = document(&strategy.new_tree(&mut runner).unwrap().current());
        for mode in generator::MODES {
            oracle_mode(&text, None, mode, &mut tally);
        }
    }
    let skipped: usize = tally.skipped.values().sum();
    println!(
        "oracle: {} points checked, {skipped} skipped {:?}, {} failures; the largest \
         difference used of its bound, per mode: {:?}",
        tally.checked,
        tally.skipped,
        tally.failures.len(),
        tally.worst_ratio
    );
    assert!(
        tally.failures.is_empty(),
        "{} points disagree with the exact value beyond their mode's bound; the first:\n{}",
        tally.failures.len(),
        tally.failures[0]
    );
    assert!(
        tally.checked >= n as usize * 4,
        "too few points checked: {tally:?}"
    );
    assert!(
        skipped <= tally.checked,
        "more points skipped than checked: {:?} for {} checked",
        tally.skipped,
        tally.checked
    );
}

/// The oracle can fail: the same graphs with every float constant 5% off fail in every mode.
#[test]
fn the_oracle_catches_a_perturbed_value_in_every_mode() {
    let mut runner = TestRunner::deterministic();
    let strategy = plan();
    let texts: Vec<String> = (0..40)
        .map(|_| document(&strategy.new_tree(&mut runner).unwrap().current()))
        .collect();
    for mode in generator::MODES {
        let mut tally = OracleTally::default();
        for text in &texts {
            oracle_mode(text, Some(0.05), mode, &mut tally);
        }
        assert!(
            tally.failures.len() * 4 >= tally.checked,
            "{}: only {} of {} points with 5% wrong constants fail",
            mode_name(mode),
            tally.failures.len(),
            tally.checked
        );
    }
}

/// Found by the oracle ("random 877": a blinn_phong specular term of 1e-10 in half, made the
/// exponent of phong's schlick pow): 1e-10 is 0 in f16, and 0^0 is 1 where the exact 0^1e-10 is
/// 0. The point is not one that f16 error bounds can describe (f16 underflows below 2^-14), so
/// the oracle skips it in the f16 modes, and only there.
#[test]
fn the_oracle_skips_values_below_f16_normal_range() {
    let doc = |h: &str| {
        format!(
            r#"{{"matgraph":1,"properties":{{"h":{{"type":"half","default":{h}}}}},"nodes":{{
            "p":{{"op":"pow","method":"schlick","in":{{"a":0,"b":"@h"}}}},
            "out":{{"op":"surface_output","lighting":"unlit","in":{{"albedo":"p"}}}}}}}}"#
        )
    };
    let f16_mode = (Precision::Declared, true);
    let mut tiny = OracleTally::default();
    oracle_mode(&doc("1e-10"), None, f16_mode, &mut tiny);
    assert!(tiny.failures.is_empty(), "{tiny:?}");
    assert_eq!(tiny.checked, 0, "{tiny:?}");
    assert_eq!(
        tiny.skipped.get("below f16 normal range"),
        Some(&2),
        "{tiny:?}"
    );
    // In f32 the same point is checked (and agrees), and so is a normal half exponent.
    let mut f32_mode = OracleTally::default();
    oracle_mode(
        &doc("1e-10"),
        None,
        (Precision::AllFloat, false),
        &mut f32_mode,
    );
    assert_eq!(f32_mode.checked, 2, "{f32_mode:?}");
    assert!(f32_mode.failures.is_empty(), "{f32_mode:?}");
    let mut normal = OracleTally::default();
    oracle_mode(&doc("0.5"), None, f16_mode, &mut normal);
    assert_eq!(normal.checked, 2, "{normal:?}");
    assert!(normal.failures.is_empty(), "{normal:?}");
}

/// The strict mode's clamp is no rounding: a fixed value outside [-2, 2] is skipped there, not
/// held to fixed's steps; in the other modes it is checked.
#[test]
fn the_oracle_skips_fixed_values_the_strict_mode_clamps() {
    let doc = r#"{"matgraph":1,"properties":{"k":{"type":"fixed","default":1.5}},"nodes":{
        "m":{"op":"multiply","in":{"a":"@k","b":3}},
        "out":{"op":"surface_output","lighting":"unlit","in":{"albedo":"m"}}}}"#;
    let mut strict = OracleTally::default();
    oracle_mode(doc, None, (Precision::Strict, true), &mut strict);
    assert_eq!(strict.checked, 0, "{strict:?}");
    assert_eq!(strict.skipped.get("fixed outside [-2, 2]"), Some(&2));
    let mut declared = OracleTally::default();
    oracle_mode(doc, None, (Precision::Declared, true), &mut declared);
    assert_eq!(declared.checked, 2, "{declared:?}");
    assert!(declared.failures.is_empty(), "{declared:?}");
}

// ---------------------------------------------------------------------------------------------
// The generator's model of the catalog is the catalog (`generator::model_gaps`).

/// Every node of `catalog::all()` is either made from its definition or has a rule in the
/// generator's `SPECIAL` table, and every exception the generator lists names a catalog op: a
/// new node kind that the generator cannot make fails here instead of going untested.
#[test]
fn the_generator_models_every_catalog_node() {
    let gaps = generator::model_gaps();
    assert!(
        gaps.is_empty(),
        "the generator's model misses:\n{}",
        gaps.join("\n")
    );
}

/// The documents `success_rate` checks use every node of the catalog and every word of every
/// choice setting, read from the documents themselves.
#[test]
fn the_documents_use_every_catalog_node_and_choice() {
    let mut runner = TestRunner::deterministic();
    let strategy = plan();
    let mut seen: std::collections::BTreeSet<(String, String, String)> = Default::default();
    for _ in 0..cases().min(400) {
        let text = document(&strategy.new_tree(&mut runner).unwrap().current());
        let doc: Value = serde_json::from_str(&text).unwrap();
        for node in doc["nodes"].as_object().unwrap().values() {
            let op = node["op"].as_str().unwrap().to_owned();
            seen.insert((op.clone(), String::new(), String::new()));
            for (key, value) in node.as_object().unwrap() {
                if let Some(word) = value.as_str() {
                    seen.insert((op.clone(), key.clone(), word.to_owned()));
                }
            }
        }
    }
    let mut missing = Vec::new();
    for def in matgraph_graph::catalog::all()
        .iter()
        .filter(|d| generator::generated(d))
    {
        if generator::NOT_DRAWN.iter().any(|(op, _)| *op == def.op) {
            continue;
        }
        if !seen.contains(&(def.op.to_owned(), String::new(), String::new())) {
            missing.push(def.op.to_owned());
        }
        for s in def.settings {
            if let matgraph_graph::catalog::SettingKind::Choice(words) = s.kind {
                for w in words {
                    if !seen.contains(&(def.op.to_owned(), s.name.to_owned(), (*w).to_owned())) {
                        missing.push(format!("{}.{} = {w}", def.op, s.name));
                    }
                }
            }
        }
    }
    assert!(missing.is_empty(), "never generated: {missing:?}");
}

/// The generator keeps the values of `FRAGMENT_ONLY` ops away from the vertex output; exactly
/// those ops are the ones the compiler rejects there (each op fed straight into the vertex
/// output, for a few sets of choices).
#[test]
fn fragment_only_ops_are_the_ones_the_vertex_stage_rejects() {
    let mut mismatches = Vec::new();
    for def in matgraph_graph::catalog::all() {
        if def.output != matgraph_graph::catalog::OutputKind::None || !generator::generated(def) {
            continue;
        }
        let expected = generator::FRAGMENT_ONLY.contains(&def.op);
        let mut made = 0;
        for salt in 0..4 {
            let Some(doc) = generator::vertex_stage_document(def.op, salt) else {
                continue;
            };
            made += 1;
            let (_, diags) = matgraph_graph::compile(&doc);
            if diags.has_errors() != expected {
                mismatches.push(format!(
                    "`{}` (fragment only: {expected}):\n{doc}\n{}",
                    def.op,
                    describe(&diags)
                ));
            }
        }
        assert!(made > 0, "the generator made no `{}` node", def.op);
    }
    assert!(mismatches.is_empty(), "{}", mismatches.join("\n----\n"));
}

// ---------------------------------------------------------------------------------------------
// Minimizing a failing document by hand.

/// What a failure is, without its details: the broken invariant (the first line, without the
/// mode) and naga's or the compiler's own explanation (the last `= ...` note, or the first
/// error line), so that minimizing keeps to one bug.
fn signature(err: &str) -> String {
    let first = err.lines().next().unwrap_or_default();
    let kind = first.split(['(', ':']).next().unwrap_or_default().trim();
    let detail = err
        .lines()
        .rfind(|l| l.trim_start().starts_with("= ") && !l.contains("is invalid"))
        .or_else(|| err.lines().nth(1))
        .unwrap_or_default()
        .trim();
    // Names and numbers vary between instances of one bug.
    let detail: String = detail
        .split(['`', '[', ']'])
        .step_by(2)
        .collect::<Vec<_>>()
        .join("_");
    format!("{kind}: {detail}")
}

/// The first failure of a document: an unknown bug if there is one, else a known one; and
/// whether known bugs were tolerated to find it.
fn first_failure(text: &str) -> Option<(String, bool)> {
    match check_catching(text, true) {
        Err(e) => Some((e, true)),
        Ok(_) => check_catching(text, false).err().map(|e| (e, false)),
    }
}

/// Greedy reduction of a failing document: drops nodes (and the inputs that read them), inputs,
/// settings and properties while the same invariant stays broken.
fn minimize(text: &str) -> String {
    let Some((e, tolerate)) = first_failure(text) else {
        return text.to_owned();
    };
    let sig = signature(&e);
    let fails = |v: &Value| {
        let t = serde_json::to_string_pretty(v).unwrap();
        matches!(check_catching(&t, tolerate), Err(e) if signature(&e) == sig)
    };
    let mut doc: Value = serde_json::from_str(text).unwrap();
    loop {
        let mut changed = false;
        let ids: Vec<String> = doc["nodes"].as_object().unwrap().keys().cloned().collect();
        for id in &ids {
            let mut cand = doc.clone();
            let nodes = cand["nodes"].as_object_mut().unwrap();
            if nodes.shift_remove(id).is_none() {
                continue;
            }
            for n in nodes.values_mut() {
                if let Some(ins) = n.get_mut("in").and_then(Value::as_object_mut) {
                    ins.retain(|_, s| {
                        !s.as_str()
                            .is_some_and(|s| s == id || s.starts_with(&format!("{id}.")))
                    });
                }
            }
            if fails(&cand) {
                doc = cand;
                changed = true;
            }
        }
        let ids: Vec<String> = doc["nodes"].as_object().unwrap().keys().cloned().collect();
        for id in &ids {
            let keys: Vec<String> = doc["nodes"][id]
                .as_object()
                .unwrap()
                .keys()
                .filter(|k| *k != "op")
                .cloned()
                .collect();
            for k in keys {
                if k == "in" {
                    let ports: Vec<String> = doc["nodes"][id]["in"]
                        .as_object()
                        .map(|m| m.keys().cloned().collect())
                        .unwrap_or_default();
                    for port in ports {
                        let mut cand = doc.clone();
                        cand["nodes"][id]["in"]
                            .as_object_mut()
                            .unwrap()
                            .shift_remove(&port);
                        if fails(&cand) {
                            doc = cand;
                            changed = true;
                            continue;
                        }
                        // Or read the source without its swizzle.
                        if let Some(s) = doc["nodes"][id]["in"][&port].as_str()
                            && let Some((base, _)) = s.rsplit_once('.')
                        {
                            let mut cand = doc.clone();
                            cand["nodes"][id]["in"][&port] = json!(base);
                            if fails(&cand) {
                                doc = cand;
                                changed = true;
                            }
                        }
                    }
                }
                let mut cand = doc.clone();
                cand["nodes"][id].as_object_mut().unwrap().shift_remove(&k);
                if fails(&cand) {
                    doc = cand;
                    changed = true;
                }
            }
        }
        for key in ["name", "editor", "properties"] {
            let mut cand = doc.clone();
            if cand.as_object_mut().unwrap().shift_remove(key).is_some() && fails(&cand) {
                doc = cand;
                changed = true;
            }
        }
        let props: Vec<String> = doc
            .get("properties")
            .and_then(Value::as_object)
            .map(|m| m.keys().cloned().collect())
            .unwrap_or_default();
        for prop in props {
            let mut cand = doc.clone();
            cand["properties"]
                .as_object_mut()
                .unwrap()
                .shift_remove(&prop);
            if fails(&cand) {
                doc = cand;
                changed = true;
            }
            for field in ["default", "srgb", "hdr"] {
                let mut cand = doc.clone();
                if let Some(m) = cand["properties"][&prop].as_object_mut()
                    && m.shift_remove(field).is_some()
                    && fails(&cand)
                {
                    doc = cand;
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    serde_json::to_string(&doc).unwrap()
}

/// Runs many documents and writes one failing document per distinct failure to
/// `$MATGRAPH_HUNT` (a folder), minimized; `MATGRAPH_SEED` (0-255) picks another sequence.
#[test]
#[ignore = "a tool: MATGRAPH_HUNT=folder PROPTEST_CASES=n ... hunt -- --ignored --nocapture"]
fn hunt() {
    let Ok(dir) = std::env::var("MATGRAPH_HUNT") else {
        return;
    };
    std::fs::create_dir_all(&dir).unwrap();
    let seed: u8 = std::env::var("MATGRAPH_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let rng = proptest::test_runner::TestRng::from_seed(
        proptest::test_runner::RngAlgorithm::ChaCha,
        &[seed; 32],
    );
    let mut runner = TestRunner::new_with_rng(Config::default(), rng);
    let strategy = plan();
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    for _ in 0..cases() {
        let plan = strategy.new_tree(&mut runner).unwrap().current();
        let text = document(&plan);
        if let Err(e) = check_catching(&text, true) {
            let sig = signature(&e);
            let count = seen.entry(sig.clone()).or_default();
            *count += 1;
            if *count == 1 {
                let small = minimize(&text);
                let k = seen.len();
                std::fs::write(format!("{dir}/bug{k}.json"), &small).unwrap();
                let err = first_failure(&small).unwrap_or_default().0;
                std::fs::write(format!("{dir}/bug{k}.txt"), format!("{sig}\n{err}")).unwrap();
                println!("bug{k}: {sig}\n{small}\n");
            }
        }
    }
    println!("{seen:#?}");
}

#[test]
#[ignore = "a tool: MATGRAPH_MINIMIZE=failing.json ... minimize -- --ignored --nocapture"]
fn minimize_document() {
    let Ok(path) = std::env::var("MATGRAPH_MINIMIZE") else {
        return;
    };
    let text = std::fs::read_to_string(path).unwrap();
    let small = minimize(&text);
    println!("{small}");
    println!("{:?}", first_failure(&small).map(|f| f.0));
}

// ---------------------------------------------------------------------------------------------
// Regressions: minimal documents for the bugs this test found (all fixed in e90a97c). Each must
// build, validate and be deterministic in all six modes, or, where the fix is a diagnostic, be
// rejected in all six modes with exactly that code.

fn assert_sound(doc: &str) {
    match check_catching(doc, false) {
        Err(e) => panic!("{e}"),
        Ok(o) => assert_eq!(
            o.built,
            ALL_OPTIONS.len(),
            "the document must build in every mode; rejected with {:?}",
            o.rejected
        ),
    }
}

fn assert_rejected(doc: &str, code: &str) {
    match check_catching(doc, false) {
        Err(e) => panic!("{e}"),
        Ok(o) => assert_eq!(
            o.rejected,
            vec![code; ALL_OPTIONS.len()],
            "the document must be rejected with {code} (only) in every mode; built in {}",
            o.built
        ),
    }
}

/// WGSL's dpdx/dpdy/fwidth take f32 only; a half input with shader-f16 emits `dpdx(<f16>)`.
#[test]
fn bug_derivative_of_half_with_shader_f16() {
    assert_sound(
        r#"{"matgraph":1,"properties":{"h":{"type":"half"}},"nodes":{
            "d":{"op":"ddx","in":{"in":"@h"}},
            "out":{"op":"surface_output","in":{"alpha":"d"}}}}"#,
    );
}

/// pow(10, 50) folds to 1e50 in f64, which is finite, but is `inff` as an f32 literal: now a
/// constant beyond f32's range is E0205.
#[test]
fn bug_constant_beyond_f32_range_emits_inff() {
    assert_rejected(
        r#"{"matgraph":1,"nodes":{
            "p":{"op":"pow","in":{"a":10,"b":50}},
            "out":{"op":"surface_output","in":{"albedo":"p"}}}}"#,
        "E0205",
    );
    // Just inside f32's range, the constant builds (and naga accepts its literal).
    assert_sound(
        r#"{"matgraph":1,"nodes":{
            "p":{"op":"pow","in":{"a":10,"b":38}},
            "out":{"op":"surface_output","in":{"albedo":"p"}}}}"#,
    );
}

/// Strict mode wraps fixed values in `mg_fixed_*`, built with clamp/round and a splat
/// constructor, which do not exist for matrices (and the helper's name is the scalar one's).
#[test]
fn bug_strict_fixed_matrix_helper() {
    assert_sound(
        r#"{"matgraph":1,"properties":{"m":{"type":"float4x4"}},"nodes":{
            "c":{"op":"cast","to":"fixed4x4","in":{"in":"@m"}},
            "out":{"op":"surface_output","in":{"alpha":"c._m00"}}}}"#,
    );
}

/// An int divided by a constant 0: naga rejects `x / 0i` (and vectors with a zero component).
#[test]
fn bug_int_division_by_constant_zero() {
    assert_sound(
        r#"{"matgraph":1,"properties":{"i":{"type":"int"}},"nodes":{
            "d":{"op":"divide","in":{"a":"@i","b":0}},
            "out":{"op":"surface_output","in":{"alpha":"d"}}}}"#,
    );
}

/// An int literal (or folded int constant) outside i32 is emitted as it is (`3000000000i`): now
/// E0107.
#[test]
fn bug_int_literal_beyond_i32() {
    assert_rejected(
        r#"{"matgraph":1,"properties":{"i":{"type":"int"}},"nodes":{
            "n":{"op":"add","in":{"a":3000000000,"b":"@i"}},
            "out":{"op":"surface_output","in":{"alpha":"n"}}}}"#,
        "E0107",
    );
    // i32::MAX itself builds.
    assert_sound(
        r#"{"matgraph":1,"properties":{"i":{"type":"int"}},"nodes":{
            "n":{"op":"add","in":{"a":2147483647,"b":"@i"}},
            "out":{"op":"surface_output","in":{"alpha":"n"}}}}"#,
    );
}

/// i32::MIN is in range but `-2147483648i` is negation of an out-of-range literal in WGSL.
#[test]
fn bug_int_min_literal() {
    assert_sound(
        r#"{"matgraph":1,"properties":{"i":{"type":"int"}},"nodes":{
            "n":{"op":"add","in":{"a":-2147483648,"b":"@i"}},
            "out":{"op":"surface_output","in":{"alpha":"n"}}}}"#,
    );
}
