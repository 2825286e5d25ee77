//! The end of the README's "Build your first material": `matgraph build brick.json`, the real
//! binary, on the file the editor saved in `editor/tests/first_material.rs` (that test checks
//! the UI writes exactly `editor/tests/first_material.json`), in a folder holding its textures
//! where the walk-through's paths say: exit 0, the WGSL on standard output, nothing on
//! standard error.

use std::path::Path;
use std::process::Command;

#[test]
fn the_editor_built_material_builds_with_no_diagnostics() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().expect("a temporary directory");
    let textures = dir.path().join("examples/textures");
    std::fs::create_dir_all(&textures).expect("a folder");
    for f in ["bricks_albedo.png", "bricks_normal_rgb.png"] {
        std::fs::copy(root.join("examples/textures").join(f), textures.join(f)).expect("copied");
    }
    std::fs::copy(
        root.join("editor/tests/first_material.json"),
        dir.path().join("brick.json"),
    )
    .expect("copied");
    let out = Command::new(env!("CARGO_BIN_EXE_matgraph"))
        .args(["build", "brick.json"])
        .current_dir(dir.path())
        .output()
        .expect("the matgraph binary runs");
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(stderr.is_empty(), "diagnostics: {stderr}");
    assert!(stdout.contains("@fragment"), "{stdout}");

    // Without the textures beside it the same build warns (the check above is not vacuous).
    std::fs::remove_dir_all(dir.path().join("examples")).expect("removed");
    let out = Command::new(env!("CARGO_BIN_EXE_matgraph"))
        .args(["build", "brick.json"])
        .current_dir(dir.path())
        .output()
        .expect("the matgraph binary runs");
    assert!(String::from_utf8_lossy(&out.stderr).contains("W0301"));
}
