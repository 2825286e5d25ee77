//! What the fuzz targets check, shared by both of them (and usable from a debugger or a test):
//!
//! - the compiler never panics, on any text (libFuzzer reports a panic as a crash);
//! - whatever compiles validates: its IR passes the IR validator (`check::validate`: arguments
//!   before users, stored types equal `infer`'s), so do its probe variants, a returned shader
//!   has no errors beside it and its WGSL passes naga again (`matgraph_codegen::validate`), and
//!   its `tests` run on the reference evaluator;
//! - no internal compiler error (E0900: a material that type-checked but whose WGSL naga
//!   rejected) is ever reported;
//! - a material that does not compile says why (at least one error);
//! - every diagnostic is located: a span inside the text on character boundaries (or none only for
//!   the whole-file size limit), and rendering it rustc-style and as JSON works.
//!
//! The structure-aware generator is in [`structured`].

pub mod structured;

use matgraph_codegen::{Options, Precision, build, validate};
use matgraph_graph::check::{self, ProbeVariant};
use matgraph_graph::diag::codes;
use matgraph_graph::eval::Emulation;
use matgraph_graph::{Diagnostics, Material};

/// The option sets each compiling material is built with. Parsing and checking do not depend
/// on them, so an input that fails with the first is not built again.
pub const OPTIONS: [Options; 3] = [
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
        shader_f16: true,
        precision: Precision::Strict,
        light: matgraph_codegen::LightKind::Any,
    },
];

/// Runs `text` through the whole compiler with every option set and checks the properties in
/// the module documentation. Returns the code of the first error when it did not build.
pub fn check_text(text: &str) -> Result<(), &'static str> {
    for (i, options) in OPTIONS.iter().enumerate() {
        let (built, diags) = build(text, options);
        check_diagnostics(text, &diags, i == 0);
        match built {
            Some((material, shader)) => {
                assert!(
                    !diags.has_errors(),
                    "a shader came back beside errors: {:?}",
                    diags.errors().next()
                );
                if i == 0 {
                    check_ir(&material);
                }
                // `build` validated it; once more from the text, as a consumer would.
                if i == 0
                    && let Err((message, line)) = validate(&shader.wgsl, options.shader_f16)
                {
                    panic!(
                        "a returned shader does not validate ({options:?}): {message}\nline: {line:?}\n{}",
                        shader.wgsl
                    );
                }
                // The material's own tests, on the reference evaluator.
                let emulation = Emulation::of(options.precision, options.shader_f16);
                let _ = matgraph_reference::unit::run(&material, emulation);
            }
            None => {
                assert!(
                    diags.has_errors(),
                    "no shader and no error ({options:?}): {:?}",
                    diags.0
                );
                if i == 0 {
                    return Err(diags.errors().next().map_or("", |d| d.code.as_str()));
                }
            }
        }
    }
    Ok(())
}

/// The IR validator on the material and on its probe variants (the surface, and every node
/// output), which must all be what `check` guarantees.
pub fn check_ir(material: &Material) {
    if let Err(e) = check::validate(material) {
        panic!("check made an invalid IR: {e}");
    }
    let values = material
        .outputs()
        .iter()
        .flatten()
        .map(|(_, h)| ProbeVariant::Value(*h));
    for what in std::iter::once(ProbeVariant::Surface).chain(values) {
        let Ok(n) = material.probe_width(what) else {
            continue; // a texture: not probed
        };
        for first in (0..n).step_by(4) {
            if let Err(e) = material.probe_variant(what, first) {
                panic!("an invalid probe variant of {what:?} at {first}: {e}");
            }
        }
    }
}

/// The diagnostics' own properties; `render` also renders them both ways.
pub fn check_diagnostics(text: &str, diags: &Diagnostics, render: bool) {
    for d in diags.iter() {
        assert!(
            d.code != codes::INTERNAL,
            "internal compiler error for a material that type-checked: {}\n{}",
            d.message,
            d.notes.join("\n")
        );
        assert!(!d.message.is_empty(), "{} has no message", d.code);
        match d.span {
            Some((s, e)) => {
                assert!(
                    s <= e && e <= text.len(),
                    "{} span {s}..{e} outside the text ({} bytes)",
                    d.code,
                    text.len()
                );
                assert!(
                    text.is_char_boundary(s) && text.is_char_boundary(e),
                    "{} span {s}..{e} splits a character",
                    d.code
                );
            }
            None => assert!(
                d.code == codes::LIMIT && d.pointer.is_empty(),
                "{} at `{}` has no location: {}",
                d.code,
                d.pointer,
                d.message
            ),
        }
    }
    if render && !diags.is_empty() {
        let rendered = diags.render("fuzz.json", text);
        assert!(!rendered.is_empty());
        let json = diags.to_json("fuzz.json", text);
        assert_eq!(json.as_array().map(Vec::len), Some(diags.len()));
    }
}

/// How many generated documents build, printed now and then when `MATGRAPH_FUZZ_STATS` is set
/// (to see that the structured generator stays mostly valid).
pub mod stats {
    use std::collections::BTreeMap;
    use std::sync::Mutex;

    /// Runs, builds, and the first error's code of each document that did not build.
    static STATS: Mutex<(u64, u64, BTreeMap<&'static str, u64>)> =
        Mutex::new((0, 0, BTreeMap::new()));

    pub fn record(result: Result<(), &'static str>) {
        let Ok(mut s) = STATS.lock() else { return };
        s.0 += 1;
        match result {
            Ok(()) => s.1 += 1,
            Err(code) => *s.2.entry(code).or_insert(0) += 1,
        }
        if s.0.is_power_of_two() && std::env::var_os("MATGRAPH_FUZZ_STATS").is_some() {
            eprintln!(
                "matgraph-fuzz: {} of {} documents built ({:.1}%); first errors: {:?}",
                s.1,
                s.0,
                100.0 * s.1 as f64 / s.0 as f64,
                s.2
            );
        }
    }
}
