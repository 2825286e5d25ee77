//! The command line (spec section 8): exit status, rustc-style and JSON diagnostics, atomic
//! output files, standard input.

use std::io::Write;
use std::path::Path;
use std::process::{Command, Output, Stdio};

const GOOD: &str = r#"{
  "matgraph": 1,
  "name": "Flat red",
  "properties": {
    "_Color": { "type": "color", "default": [1, 0, 0, 1] }
  },
  "nodes": {
    "out": { "op": "surface_output", "lighting": "lambert", "in": { "albedo": "@_Color.rgb" } }
  }
}
"#;

/// A type mismatch at line 5, column 56 (`"uv"`).
const BAD: &str = r#"{
  "matgraph": 1,
  "nodes": {
    "uv":  { "op": "uv" },
    "out": { "op": "surface_output", "in": { "albedo": "uv" } }
  }
}
"#;
const BAD_LINE: &str = r#"    "out": { "op": "surface_output", "in": { "albedo": "uv" } }"#;

/// Compiles with a truncation warning at line 4, column 56.
const WARNS: &str = r#"{
  "matgraph": 1,
  "nodes": {
    "out": { "op": "surface_output", "in": { "albedo": "c" } },
    "c":   { "op": "vertex_color" }
  }
}
"#;

fn matgraph(dir: &Path, args: &[&str]) -> Output {
    run(dir, args, None)
}

fn run(dir: &Path, args: &[&str], stdin: Option<&str>) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_matgraph"));
    cmd.args(args)
        .current_dir(dir)
        .stdin(if stdin.is_some() {
            Stdio::piped()
        } else {
            Stdio::null()
        })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let mut child = cmd.spawn().expect("run matgraph");
    if let Some(input) = stdin {
        child
            .stdin
            .take()
            .unwrap()
            .write_all(input.as_bytes())
            .expect("write stdin");
    }
    child.wait_with_output().expect("wait for matgraph")
}

fn code(out: &Output) -> i32 {
    out.status.code().expect("matgraph was killed by a signal")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn show(out: &Output) -> String {
    format!(
        "exit {:?}\n--- stdout\n{}\n--- stderr\n{}",
        out.status.code(),
        stdout(out),
        stderr(out)
    )
}

fn dir_with(files: &[(&str, &str)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("tempdir");
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).expect("write fixture");
    }
    dir
}

/// The names in `dir`, sorted (to see stray temporary files).
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn broken_file_exits_1_with_rustc_style_diagnostics() {
    let dir = dir_with(&[("bad.json", BAD)]);
    for args in [&["check", "bad.json"][..], &["build", "bad.json"][..]] {
        let out = matgraph(dir.path(), args);
        assert_eq!(code(&out), 1, "{args:?}: {}", show(&out));
        let err = stderr(&out);
        assert!(err.contains("error[E0201]"), "{args:?}: {}", show(&out));
        assert!(err.contains("bad.json:5:56"), "{args:?}: {}", show(&out));
        assert!(
            err.contains(BAD_LINE),
            "{args:?}: source line missing: {}",
            show(&out)
        );
        assert!(err.contains("/nodes/out/in/albedo"), "{}", show(&out));
        assert!(
            !err.contains('\u{1b}'),
            "no colours when stderr is not a terminal: {}",
            show(&out)
        );
        if args[0] == "build" {
            assert!(
                stdout(&out).is_empty(),
                "no shader on failure: {}",
                show(&out)
            );
        }
    }
}

#[test]
fn check_format_json_prints_an_array() {
    let dir = dir_with(&[("bad.json", BAD)]);
    let out = matgraph(dir.path(), &["check", "--format", "json", "bad.json"]);
    assert_eq!(code(&out), 1, "{}", show(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("stdout is not JSON ({e}): {}", show(&out)));
    let items = v.as_array().expect("a JSON array");
    assert_eq!(items.len(), 1, "{}", show(&out));
    let d = &items[0];
    assert_eq!(d["code"], "E0201");
    assert_eq!(d["severity"], "error");
    assert_eq!(d["pointer"], "/nodes/out/in/albedo");
    assert_eq!(d["line"], 5);
    assert_eq!(d["column"], 56);
    assert_eq!(d["node"], "out");
    assert_eq!(d["port"], "albedo");
    assert_eq!(d["file"], "bad.json");
    assert!(d["message"].as_str().is_some_and(|m| !m.is_empty()));
}

/// A minified file (one 100 KB line) with 2,000 dead nodes: `check` quotes ten windows of the
/// line and counts the rest in one line; `--format json` lists all 2,000.
#[test]
fn check_of_a_minified_file_with_2000_dead_nodes_prints_a_few_kilobytes() {
    let bad = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad/minified_dead_nodes.json");
    let text = std::fs::read_to_string(&bad).expect("tests/bad/minified_dead_nodes.json");
    let dir = dir_with(&[("min.json", &text)]);
    let out = matgraph(dir.path(), &["check", "min.json"]);
    assert_eq!(code(&out), 0, "{}", show(&out));
    let err = stderr(&out);
    assert!(err.len() < 10_000, "{} bytes of diagnostics", err.len());
    assert_eq!(err.matches("warning[W0001]").count(), 11, "{err}");
    assert!(
        err.contains("warning[W0001]: ... and 1,990 more nodes do not reach an output"),
        "{err}"
    );
    let out = matgraph(dir.path(), &["check", "--format", "json", "min.json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v.as_array().map(Vec::len), Some(2_000), "{}", stderr(&out));
}

#[test]
fn check_format_json_of_a_clean_file_is_an_empty_array() {
    let dir = dir_with(&[("good.json", GOOD)]);
    let out = matgraph(dir.path(), &["check", "--format", "json", "good.json"]);
    assert_eq!(code(&out), 0, "{}", show(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v, serde_json::json!([]));
}

#[test]
fn check_several_files_reports_each() {
    let dir = dir_with(&[
        ("good.json", GOOD),
        ("bad.json", BAD),
        ("warns.json", WARNS),
    ]);
    let out = matgraph(
        dir.path(),
        &[
            "check",
            "--format",
            "json",
            "good.json",
            "bad.json",
            "warns.json",
        ],
    );
    assert_eq!(code(&out), 1, "{}", show(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let got: Vec<(String, String)> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|d| {
            (
                d["file"].as_str().unwrap().to_owned(),
                d["code"].as_str().unwrap().to_owned(),
            )
        })
        .collect();
    assert_eq!(
        got,
        vec![
            ("bad.json".to_owned(), "E0201".to_owned()),
            ("warns.json".to_owned(), "W0003".to_owned())
        ]
    );
}

#[test]
fn build_format_json_with_an_output_file() {
    let dir = dir_with(&[("bad.json", BAD)]);
    let out = matgraph(
        dir.path(),
        &["build", "--format", "json", "bad.json", "-o", "out.wgsl"],
    );
    assert_eq!(code(&out), 1, "{}", show(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v[0]["code"], "E0201");
    assert_eq!(v[0]["line"], 5);
    assert_eq!(v[0]["column"], 56);
    assert!(!dir.path().join("out.wgsl").exists());
}

#[test]
fn warnings_do_not_fail_the_build() {
    let dir = dir_with(&[("warns.json", WARNS)]);
    let out = matgraph(dir.path(), &["build", "warns.json", "-o", "out.wgsl"]);
    assert_eq!(code(&out), 0, "{}", show(&out));
    let err = stderr(&out);
    assert!(err.contains("warning[W0003]"), "{}", show(&out));
    assert!(err.contains("warns.json:4:56"), "{}", show(&out));
    assert!(dir.path().join("out.wgsl").exists());
}

#[test]
fn missing_input_file_exits_2() {
    let dir = dir_with(&[]);
    for args in [
        &["check", "no_such_file.json"][..],
        &["build", "no_such_file.json"][..],
        &["build", "no_such_file.json", "-o", "out.wgsl"][..],
    ] {
        let out = matgraph(dir.path(), args);
        assert_eq!(code(&out), 2, "{args:?}: {}", show(&out));
        assert!(
            stderr(&out).contains("no_such_file.json"),
            "{args:?}: the message names the file: {}",
            show(&out)
        );
    }
    assert!(listing(dir.path()).is_empty());
}

#[test]
fn missing_file_among_others_exits_2() {
    let dir = dir_with(&[("bad.json", BAD)]);
    let out = matgraph(dir.path(), &["check", "bad.json", "no_such_file.json"]);
    assert_eq!(code(&out), 2, "{}", show(&out));
    assert!(stderr(&out).contains("error[E0201]"), "{}", show(&out));
}

#[test]
fn bad_usage_exits_2() {
    let dir = dir_with(&[("good.json", GOOD)]);
    for args in [
        &[][..],
        &["frobnicate"][..],
        &["check"][..],
        &["build"][..],
        &["build", "good.json", "--no-such-flag"][..],
        &["build", "good.json", "--target", "dxil"][..],
        &["check", "--format", "xml", "good.json"][..],
    ] {
        let out = matgraph(dir.path(), args);
        assert_eq!(code(&out), 2, "{args:?}: {}", show(&out));
        assert!(!stderr(&out).is_empty(), "{args:?}: says why");
    }
}

#[test]
fn help_exits_0() {
    let dir = dir_with(&[]);
    let out = matgraph(dir.path(), &["--help"]);
    assert_eq!(code(&out), 0, "{}", show(&out));
    assert!(stdout(&out).contains("build"), "{}", show(&out));
}

#[test]
fn failed_build_leaves_existing_outputs_untouched() {
    let dir = dir_with(&[("bad.json", BAD)]);
    let old_wgsl: &[u8] = b"// the previous shader\n\xff\x00 not even text\n";
    let old_layout: &[u8] = b"{\"previous\": true}\n";
    std::fs::write(dir.path().join("out.wgsl"), old_wgsl).unwrap();
    std::fs::write(dir.path().join("layout.json"), old_layout).unwrap();
    let before = listing(dir.path());
    let out = matgraph(
        dir.path(),
        &[
            "build",
            "bad.json",
            "-o",
            "out.wgsl",
            "--layout",
            "layout.json",
        ],
    );
    assert_eq!(code(&out), 1, "{}", show(&out));
    assert_eq!(
        std::fs::read(dir.path().join("out.wgsl")).unwrap(),
        old_wgsl
    );
    assert_eq!(
        std::fs::read(dir.path().join("layout.json")).unwrap(),
        old_layout
    );
    assert_eq!(listing(dir.path()), before, "no stray temporary files");
}

#[test]
fn successful_build_writes_the_shader_and_the_layout() {
    let dir = dir_with(&[("good.json", GOOD)]);
    std::fs::write(dir.path().join("out.wgsl"), "// stale\n").unwrap();
    let out = matgraph(
        dir.path(),
        &[
            "build",
            "good.json",
            "-o",
            "out.wgsl",
            "--layout",
            "layout.json",
        ],
    );
    assert_eq!(code(&out), 0, "{}", show(&out));
    assert!(
        stdout(&out).is_empty(),
        "the shader went to the file: {}",
        show(&out)
    );
    let wgsl = std::fs::read_to_string(dir.path().join("out.wgsl")).unwrap();
    assert!(wgsl.contains("fn vs_main"), "{wgsl}");
    assert!(wgsl.contains("fn fs_main"), "{wgsl}");
    assert!(!wgsl.contains("// stale"));
    let layout: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("layout.json")).unwrap())
            .expect("the layout is JSON");
    assert!(layout.is_object(), "{layout}");
    assert!(
        layout.to_string().contains("_Color"),
        "the layout names the property: {layout}"
    );
    assert_eq!(
        listing(dir.path()),
        vec!["good.json", "layout.json", "out.wgsl"],
        "no stray temporary files"
    );
}

#[test]
fn build_without_output_prints_the_shader() {
    let dir = dir_with(&[("good.json", GOOD)]);
    let out = matgraph(dir.path(), &["build", "good.json"]);
    assert_eq!(code(&out), 0, "{}", show(&out));
    assert!(stdout(&out).contains("fn fs_main"), "{}", show(&out));
}

#[test]
fn reads_standard_input() {
    let dir = dir_with(&[]);
    let out = run(dir.path(), &["build", "-"], Some(GOOD));
    assert_eq!(code(&out), 0, "{}", show(&out));
    assert!(stdout(&out).contains("fn fs_main"), "{}", show(&out));

    let out = run(dir.path(), &["build", "-", "-o", "-"], Some(GOOD));
    assert_eq!(code(&out), 0, "{}", show(&out));
    assert!(stdout(&out).contains("fn vs_main"), "{}", show(&out));

    let out = run(dir.path(), &["check", "-"], Some(BAD));
    assert_eq!(code(&out), 1, "{}", show(&out));
    let err = stderr(&out);
    assert!(err.contains("error[E0201]"), "{}", show(&out));
    assert!(err.contains(":5:56"), "{}", show(&out));
    assert!(err.contains(BAD_LINE), "{}", show(&out));

    let out = run(dir.path(), &["check", "-"], Some(GOOD));
    assert_eq!(code(&out), 0, "{}", show(&out));
    assert!(listing(dir.path()).is_empty());
}

#[test]
fn a_json_syntax_error_points_into_the_file() {
    let text =
        "{\n  \"matgraph\": 1,\n  \"nodes\": {\n    \"out\": { \"op\": \"surface_output\" ]\n}\n";
    let dir = dir_with(&[("syntax.json", text)]);
    let out = matgraph(dir.path(), &["check", "syntax.json"]);
    assert_eq!(code(&out), 1, "{}", show(&out));
    let err = stderr(&out);
    assert!(err.contains("error[E0001]"), "{}", show(&out));
    assert!(err.contains("syntax.json:4:"), "{}", show(&out));
}

#[test]
fn non_utf8_input_is_refused_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("latin1.json"), b"{\"name\": \"caf\xe9\"}").unwrap();
    let out = matgraph(dir.path(), &["check", "latin1.json"]);
    assert_ne!(code(&out), 0, "{}", show(&out));
    assert!(stderr(&out).contains("UTF-8"), "{}", show(&out));
}

#[test]
fn unwritable_output_exits_2() {
    let dir = dir_with(&[("good.json", GOOD)]);
    let out = matgraph(
        dir.path(),
        &["build", "good.json", "-o", "no_such_dir/out.wgsl"],
    );
    assert_eq!(code(&out), 2, "{}", show(&out));
    assert!(stderr(&out).contains("no_such_dir"), "{}", show(&out));
    assert_eq!(listing(dir.path()), vec!["good.json"]);
}

#[test]
fn a_byte_order_mark_is_skipped() {
    let with_bom = format!("\u{feff}{WARNS}");
    let dir = dir_with(&[("bom.json", with_bom.as_str())]);
    let out = matgraph(dir.path(), &["build", "bom.json", "-o", "out.wgsl"]);
    assert_eq!(code(&out), 0, "{}", show(&out));
    // Positions are those an editor shows: the mark takes no column.
    assert!(stderr(&out).contains("bom.json:4:56"), "{}", show(&out));
    assert!(dir.path().join("out.wgsl").exists());
}

/// README command 1: the showcase example prints its WGSL and nothing on standard error (its
/// float `_Shininess` range narrows silently into the half port `specular`, as in Cg), and the
/// layout report lists that narrowing point.
#[test]
fn the_readme_example_builds_silently_and_reports_its_narrowing() {
    let example = format!(
        "{}/examples/bumped_specular.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let dir = dir_with(&[]);
    let out = matgraph(dir.path(), &["build", &example]);
    assert_eq!(code(&out), 0, "{}", show(&out));
    assert_eq!(stderr(&out), "", "{}", show(&out));
    assert!(stdout(&out).contains("fn fs_main"), "{}", show(&out));

    let out = matgraph(
        dir.path(),
        &["build", &example, "-o", "b.wgsl", "--layout", "b.json"],
    );
    assert_eq!(code(&out), 0, "{}", show(&out));
    let layout: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("b.json")).unwrap()).unwrap();
    let points = layout["narrowing"].as_array().expect("a narrowing list");
    assert!(
        points.iter().any(|p| p["node"] == "out"
            && p["port"] == "specular"
            && p["from"] == "float"
            && p["to"] == "half"),
        "{points:?}"
    );
}
