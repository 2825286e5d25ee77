//! `matgraph build --explain` and the layout report of a `"method": "auto"` node.

use std::io::Write;
use std::process::{Command, Stdio};

const MATERIAL: &str = r#"{
  "matgraph": 1,
  "properties": { "_Shininess": { "type": "range", "min": 8, "max": 128, "default": 32 } },
  "nodes": {
    "spec": { "op": "phong", "method": "auto", "in": { "shininess": "@_Shininess" } },
    "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "spec" } }
  }
}"#;

#[test]
fn explain_prints_the_candidates_and_the_layout_names_the_pick() {
    let dir = tempfile::tempdir().unwrap();
    let layout = dir.path().join("layout.json");
    let mut child = Command::new(env!("CARGO_BIN_EXE_matgraph"))
        .args(["build", "-", "--explain", "-o"])
        .arg(dir.path().join("out.wgsl"))
        .arg("--layout")
        .arg(&layout)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(MATERIAL.as_bytes())
        .unwrap();
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    assert!(stderr.contains("node `spec`: method auto"), "{stderr}");
    assert!(stderr.contains("picked `exact`"), "{stderr}");
    assert!(stderr.contains("schlick"), "{stderr}");
    assert!(stderr.contains("over the tolerance"), "{stderr}");

    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&layout).unwrap()).unwrap();
    let auto = &report["auto_methods"][0];
    assert_eq!(auto["node"], "spec");
    assert_eq!(auto["picked"], "exact");
    assert_eq!(auto["error"], 0.0);
    // Every concrete pow method of the catalog is a candidate: exact, schlick, exp2.
    assert_eq!(auto["candidates"].as_array().unwrap().len(), 3);
}

/// `--precision auto --explain`: the choice of every float value, with its range and bound, on
/// standard error and in the layout report; the seed's material has some of them in f16, which
/// the code carries with `--f16` only.
#[test]
fn explain_lists_auto_precisions_choices_and_bounds() {
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/bumped_specular.json");
    let dir = tempfile::tempdir().unwrap();
    let build = |f16: bool| {
        let layout = dir.path().join(format!("layout{f16}.json"));
        let wgsl = dir.path().join(format!("out{f16}.wgsl"));
        let mut args = vec!["build", example, "--precision", "auto", "--explain"];
        if f16 {
            args.push("--f16");
        }
        let o = Command::new(env!("CARGO_BIN_EXE_matgraph"))
            .args(&args)
            .arg("-o")
            .arg(&wgsl)
            .arg("--layout")
            .arg(&layout)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(0), "{stderr}");
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&layout).unwrap()).unwrap();
        (stderr, report, std::fs::read_to_string(&wgsl).unwrap())
    };
    let (stderr, report, wgsl) = build(false);
    assert!(
        stderr.contains("explain: precision auto, tolerance 0.003922"),
        "{stderr}"
    );
    assert!(stderr.contains("recorded only"), "{stderr}");
    assert!(stderr.contains(" f16 range ["), "{stderr}");
    assert!(stderr.contains("(no bound through its users)"), "{stderr}");
    assert!(!wgsl.contains("f16"), "no f16 without --f16");
    let p = &report["precision"];
    assert_eq!(p["mode"], "auto");
    assert!(p["bound"].as_f64().unwrap() <= p["tolerance"].as_f64().unwrap());
    let values = p["values"].as_array().unwrap();
    assert!(
        values
            .iter()
            .any(|v| v["precision"] == "f16" && v["bound"].as_f64().unwrap() > 0.0)
    );
    assert!(
        values
            .iter()
            .any(|v| v["precision"] == "f32" && v["why_f32"] == "texture coordinate")
    );

    let (stderr, _, wgsl) = build(true);
    assert!(!stderr.contains("recorded only"), "{stderr}");
    assert!(
        wgsl.starts_with("enable f16;") || wgsl.contains("\nenable f16;"),
        "{wgsl}"
    );
}
