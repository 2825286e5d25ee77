//! Every example material: its WGSL matches the reviewed snapshot (tests/snapshots/), validates
//! with naga in every precision mode, converts to SPIR-V, and is accepted by tint, the WGSL
//! compiler of Dawn and Chrome. Set MATGRAPH_BLESS=1 to rewrite the snapshots, then review the
//! diff.

use matgraph_codegen::targets::{self, Stage, Target};
use matgraph_codegen::{Options, Precision};
use std::path::{Path, PathBuf};

#[path = "../codegen/tests/common/tint.rs"]
mod tint;
use tint::tint;

fn examples() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("examples/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    assert!(
        files.len() >= 10,
        "expected at least 10 example materials, found {}",
        files.len()
    );
    files
}

fn build(path: &Path, options: &Options) -> matgraph_codegen::Shader {
    let text = std::fs::read_to_string(path).expect("example is readable");
    let place = matgraph_graph::check::Place::file(path);
    let (result, diags) = matgraph_codegen::build_at(&text, &place, options);
    let name = path.display().to_string();
    assert!(!diags.has_errors(), "{}", diags.render(&name, &text));
    result.expect("no errors, so a shader").1
}

#[test]
fn wgsl_matches_snapshots() {
    let bless = std::env::var_os("MATGRAPH_BLESS").is_some_and(|v| v == "1");
    let snapshots = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots");
    let mut stale = Vec::new();
    let examples = examples();
    // A snapshot whose example is gone (renamed, removed) is stale too.
    let mut orphans: Vec<String> = std::fs::read_dir(&snapshots)
        .expect("tests/snapshots/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "wgsl"))
        .filter(|snap| !examples.iter().any(|e| e.file_stem() == snap.file_stem()))
        .map(|p| p.display().to_string())
        .collect();
    orphans.sort();
    if bless {
        for o in &orphans {
            std::fs::remove_file(o).expect("orphaned snapshot is removable");
        }
    } else {
        assert!(
            orphans.is_empty(),
            "snapshots without an example (remove them, or MATGRAPH_BLESS=1): {orphans:#?}"
        );
    }
    for path in examples {
        let shader = build(&path, &Options::default());
        let snap = snapshots
            .join(path.file_stem().unwrap())
            .with_extension("wgsl");
        if bless {
            std::fs::write(&snap, &shader.wgsl).expect("snapshot is writable");
        } else if std::fs::read_to_string(&snap).ok().as_deref() != Some(shader.wgsl.as_str()) {
            stale.push(snap.display().to_string());
        }
        // Determinism: a second build is byte-identical.
        assert_eq!(
            build(&path, &Options::default()).wgsl,
            shader.wgsl,
            "{}",
            path.display()
        );
    }
    assert!(
        stale.is_empty(),
        "WGSL differs from these snapshots (review, then MATGRAPH_BLESS=1 cargo test --test examples): {stale:#?}"
    );
}

#[test]
fn every_mode_validates_and_converts() {
    let modes = [
        Precision::Declared,
        Precision::AllFloat,
        Precision::Strict,
        Precision::Auto,
    ];
    for path in examples() {
        for precision in modes {
            for shader_f16 in [false, true] {
                let shader = build(
                    &path,
                    &Options {
                        shader_f16,
                        precision,
                        ..Default::default()
                    },
                );
                let spirv =
                    targets::write(&shader, Target::Spirv, Stage::Fragment).expect("SPIR-V");
                assert_eq!(&spirv[..4], &0x0723_0203u32.to_le_bytes(), "SPIR-V magic");
                if !shader_f16 {
                    for target in [Target::Hlsl, Target::Msl] {
                        targets::write(&shader, target, Stage::Fragment)
                            .unwrap_or_else(|e| panic!("{}: {target:?}: {e}", path.display()));
                    }
                    for stage in [Stage::Vertex, Stage::Fragment] {
                        targets::write(&shader, Target::Glsl, stage)
                            .unwrap_or_else(|e| panic!("{}: GLSL: {e}", path.display()));
                    }
                }
            }
        }
    }
}

/// Auto precision: the layout report lists each float value's choice and bound, within the
/// tolerance; with `--f16` the chosen values are f16 in the module, without it the choice is
/// recorded and the code is f32 (no `enable f16;`).
#[test]
fn auto_precision_is_reported_and_needs_f16_to_emit_it() {
    let mut some_f16 = false;
    for path in examples() {
        let options = |shader_f16| Options {
            shader_f16,
            precision: Precision::Auto,
            ..Default::default()
        };
        let text = std::fs::read_to_string(&path).expect("example is readable");
        let place = matgraph_graph::check::Place::file(&path);
        let (result, _) = matgraph_codegen::build_at(&text, &place, &options(false));
        let (material, recorded) = result.expect("builds in auto");
        let report = recorded.layout_report(&material)["precision"].clone();
        assert_eq!(report["mode"], "auto", "{}", path.display());
        let bound = report["bound"].as_f64().expect("a finite bound");
        assert!(
            bound <= report["tolerance"].as_f64().unwrap(),
            "{}",
            path.display()
        );
        let values = report["values"].as_array().expect("values");
        assert!(!values.is_empty(), "{}", path.display());
        let chosen = values.iter().any(|v| v["precision"] == "f16");
        assert!(!recorded.wgsl.contains("enable f16"), "{}", path.display());
        let emitted = build(&path, &options(true));
        // (A custom function's half inputs are float in auto precision: hand-written code has
        // no error bound, so it stays exact.)
        assert_eq!(emitted.wgsl.contains("f16"), chosen, "{}", path.display());
        some_f16 |= chosen;
    }
    assert!(some_f16, "no example computes anything in f16");
}

#[test]
fn tint_accepts_every_example() {
    let dir = tempfile::tempdir().expect("temp dir");
    for path in examples() {
        for options in [
            Options::default(),
            Options {
                shader_f16: true,
                precision: Precision::Strict,
                ..Default::default()
            },
        ] {
            let shader = build(&path, &options);
            if let Err(e) = tint(dir.path(), &shader.wgsl) {
                panic!("tint rejects {} ({options:?}):\n{e}", path.display());
            }
        }
    }
}

/// Every example with its stages split into functions of two locals (the split that big
/// materials get, `wgsl::split`): naga validates it (`generate` does) and tint accepts it.
#[test]
fn split_stages_validate_and_tint_accepts_them() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut split = 0;
    for path in examples() {
        let text = std::fs::read_to_string(&path).expect("example is readable");
        let place = matgraph_graph::check::Place::file(&path);
        let (material, diags) =
            matgraph_graph::compile_at(&text, &place, &matgraph_graph::Settings::default());
        let name = path.display().to_string();
        let material = material.unwrap_or_else(|| panic!("{}", diags.render(&name, &text)));
        for options in [
            Options::default(),
            Options {
                shader_f16: true,
                precision: Precision::Strict,
                ..Default::default()
            },
        ] {
            let shader = matgraph_codegen::generate_split_at(&material, &options, 2)
                .unwrap_or_else(|d| panic!("{name} ({options:?}): {}", d.render(&name, &text)));
            // naga's namer writes a name that ends in a digit with a `_` after it.
            if shader.wgsl.contains("fn fs_part_1_(") {
                split += 1;
            }
            if let Err(e) = tint(dir.path(), &shader.wgsl) {
                panic!(
                    "tint rejects split {name} ({options:?}):\n{e}\n{}",
                    shader.wgsl
                );
            }
        }
    }
    assert!(split >= 20, "only {split} example builds were split");
}
