//! Every node kind with every setting value reaches valid WGSL: the oracle's case table
//! (`reference/tests/oracle/cases.rs`, which a completeness check keeps covering every
//! `catalog::all()` node and setting value) compiled in all six precision modes, each module
//! validated by naga, once more with every stage split into parts of one local (`wgsl::split`),
//! and the declared-mode module given to tint. No GPU needed: the values themselves are held
//! to the formulas by `reference/tests/oracle.rs` (reference) and `preview/tests/oracle_gpu.rs`.

#[path = "../../reference/tests/oracle/cases.rs"]
mod cases;
#[path = "common/tint.rs"]
mod tint;

use matgraph_codegen::{Options, Precision, generate, generate_split_at};

#[test]
fn every_case_of_the_oracle_emits_valid_wgsl_in_every_mode() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut problems = Vec::new();
    let cases = cases::cases();
    assert!(cases.len() >= 100, "only {} cases", cases.len());
    for c in &cases {
        let text = c.document();
        let (m, d) = matgraph_graph::compile(&text);
        let Some(m) = m else {
            problems.push(format!(
                "{}: does not compile: {}",
                c.name,
                d.render("case", &text)
            ));
            continue;
        };
        for precision in [Precision::Declared, Precision::AllFloat, Precision::Strict] {
            for shader_f16 in [false, true] {
                let options = Options {
                    shader_f16,
                    precision,
                    ..Default::default()
                };
                for split in [false, true] {
                    let r = if split {
                        generate_split_at(&m, &options, 1)
                    } else {
                        generate(&m, &options)
                    };
                    if let Err(d) = r {
                        problems.push(format!(
                            "{} ({options:?}, split {split}): {}",
                            c.name,
                            d.render("case", &text)
                        ));
                    }
                }
            }
        }
        let Ok(shader) = generate(&m, &Options::default()) else {
            continue;
        };
        if let Err(e) = tint::tint(dir.path(), &shader.wgsl) {
            problems.push(format!("{}: tint rejects it: {e}", c.name));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
