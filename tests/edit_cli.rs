//! `matgraph edit` on machines where the editor cannot open: no display, no GPU adapter. Both
//! are ordinary (a server, a container, CI): exit status 2 and a message that says what to
//! install or set, never a panic.

#![cfg(feature = "editor")]

use std::process::{Command, Output};

fn edit(envs: &[(&str, &str)], removed: &[&str]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_matgraph"));
    cmd.arg("edit").arg("examples/bumped_specular.json");
    cmd.current_dir(env!("CARGO_MANIFEST_DIR"));
    for name in removed {
        cmd.env_remove(name);
    }
    for (k, v) in envs {
        cmd.env(k, v);
    }
    cmd.output().expect("the matgraph binary runs")
}

fn assert_refused(out: &Output, words: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "stderr: {stderr}");
    for w in words {
        assert!(stderr.contains(w), "`{w}` missing from: {stderr}");
    }
}

#[test]
fn without_a_display_edit_says_what_to_set() {
    let out = edit(&[], &["DISPLAY", "WAYLAND_DISPLAY"]);
    assert_refused(&out, &["no display", "DISPLAY", "xvfb-run"]);
}

#[test]
fn without_a_gpu_adapter_edit_says_what_to_install() {
    // A display is named (it is never reached: the adapter is looked for first), and the
    // Vulkan loader is pointed at no driver.
    let out = edit(
        &[
            ("DISPLAY", ":99"),
            ("VK_ICD_FILENAMES", "/nonexistent.json"),
            ("VK_DRIVER_FILES", "/nonexistent.json"),
            ("WGPU_BACKEND", "vulkan"),
        ],
        &[],
    );
    assert_refused(&out, &["no GPU adapter", "mesa-vulkan-drivers"]);
}

#[test]
fn a_file_that_is_not_json_opens_nothing_and_says_where() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let path = dir.path().join("broken.json");
    std::fs::write(&path, "{\n  \"matgraph\": 1,\n  \"nodes\": {\n").expect("written");
    let out = Command::new(env!("CARGO_BIN_EXE_matgraph"))
        .arg("edit")
        .arg(&path)
        .env("DISPLAY", ":99")
        .output()
        .expect("the matgraph binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    // Without an adapter the adapter message comes first; with one, the file's.
    if stderr.contains("no GPU adapter") {
        return;
    }
    assert_refused(&out, &["broken.json", "4:"]);
}
