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
