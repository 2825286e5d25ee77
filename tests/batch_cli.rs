//! `matgraph build DIR -o OUTDIR` (a folder compiled in parallel) and `--watch` (rebuilds as
//! files change, diagnostics as they come).

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

const RED: &str = r#"{ "matgraph": 1, "properties": { "_C": { "type": "color", "default": [1, 0, 0, 1] } },
  "nodes": { "out": { "op": "surface_output", "lighting": "lambert", "in": { "albedo": "@_C.rgb" } } } }"#;
const BLUE: &str = r#"{ "matgraph": 1, "properties": { "_C": { "type": "color", "default": [0, 0, 1, 1] } },
  "nodes": { "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "@_C.rgb" } } } }"#;
const BROKEN: &str = "{ \"matgraph\": 1,\n  \"nodes\": { \"out\": { \"op\": \"surface_output\", \"in\": { \"albedo\": \"nope\" } } } }\n";

fn matgraph(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_matgraph"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn a_directory_builds_every_material() {
    let tmp = tempfile::tempdir().unwrap();
    let src = tmp.path().join("materials");
    std::fs::create_dir(&src).unwrap();
    std::fs::write(src.join("red.json"), RED).unwrap();
    std::fs::write(src.join("blue.json"), BLUE).unwrap();
    std::fs::write(src.join("notes.txt"), "not a material").unwrap();
    let o = matgraph(&["build", "materials", "-o", "out"], tmp.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = tmp.path().join("out");
    for stem in ["red", "blue"] {
        let wgsl = std::fs::read_to_string(out.join(format!("{stem}.wgsl"))).unwrap();
        assert!(wgsl.contains("fn fs_main"));
        let layout: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(format!("{stem}.layout.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(layout["uniform"]["size"], 16);
        let rust = std::fs::read_to_string(out.join(format!("{stem}.rs"))).unwrap();
        assert!(rust.contains("pub struct MaterialUniforms"));
    }
    assert!(
        stderr(&o).contains("built 2 of 2 materials"),
        "{}",
        stderr(&o)
    );
    // The same outputs as one-file builds.
    let single = matgraph(&["build", "materials/red.json"], tmp.path());
    assert_eq!(
        String::from_utf8_lossy(&single.stdout),
        std::fs::read_to_string(out.join("red.wgsl")).unwrap()
    );
}

#[test]
fn a_broken_material_fails_the_batch_and_names_its_file() {
    let tmp = tempfile::tempdir().unwrap();
    let src = tmp.path().join("m");
    std::fs::create_dir(&src).unwrap();
    std::fs::write(src.join("red.json"), RED).unwrap();
    std::fs::write(src.join("broken.json"), BROKEN).unwrap();
    let o = matgraph(&["build", "m", "-o", "out"], tmp.path());
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("m/broken.json:2:"), "{err}");
    assert!(err.contains("nope"), "{err}");
    assert!(err.contains("built 1 of 2 materials"), "{err}");
    assert!(tmp.path().join("out/red.wgsl").exists());
    assert!(!tmp.path().join("out/broken.wgsl").exists());

    // JSON diagnostics: one array per file, on standard output.
    let o = matgraph(&["build", "m", "-o", "out", "--format", "json"], tmp.path());
    assert_eq!(o.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let arrays: Vec<serde_json::Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(arrays.iter().any(
        |a| a[0]["code"].as_str().is_some_and(|c| c.starts_with('E'))
            && a[0]["file"].as_str().unwrap().ends_with("broken.json")
    ));
}

#[test]
fn batch_usage_errors_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::create_dir(tmp.path().join("m")).unwrap();
    std::fs::write(tmp.path().join("m/red.json"), RED).unwrap();
    for args in [
        vec!["build", "m"],
        vec!["build", "m", "-o", "out", "--layout", "l.json"],
        vec!["build", "m", "-o", "out", "--target", "spirv"],
        vec!["build", "m", "-o", "m"],
        vec!["build", "missing", "-o", "out", "--watch"],
        vec!["build", "-", "-o", "x.wgsl", "--watch"],
    ] {
        let o = matgraph(&args, tmp.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
}

/// Kills the watcher when the test ends, however it ends.
struct Watcher {
    child: Child,
    stderr: Arc<Mutex<String>>,
}

impl Drop for Watcher {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Watcher {
    fn start(dir: &Path, args: &[&str]) -> Watcher {
        let mut child = Command::new(env!("CARGO_BIN_EXE_matgraph"))
            .args(args)
            .current_dir(dir)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let stderr = Arc::new(Mutex::new(String::new()));
        let mut pipe = child.stderr.take().unwrap();
        let sink = stderr.clone();
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n) = pipe.read(&mut buf) {
                if n == 0 {
                    break;
                }
                sink.lock()
                    .unwrap()
                    .push_str(&String::from_utf8_lossy(&buf[..n]));
            }
        });
        Watcher { child, stderr }
    }

    fn stderr(&self) -> String {
        self.stderr.lock().unwrap().clone()
    }

    /// Waits (at most 30 s) until `done` holds.
    fn wait_for(&self, what: &str, mut done: impl FnMut(&str) -> bool) {
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(30) {
            if done(&self.stderr()) {
                return;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        panic!(
            "timed out waiting for {what}; the watcher said:\n{}",
            self.stderr()
        );
    }
}

#[test]
fn watch_rebuilds_on_change_and_reports_errors_as_they_come() {
    let tmp = tempfile::tempdir().unwrap();
    let src = tmp.path().join("m");
    std::fs::create_dir(&src).unwrap();
    std::fs::write(src.join("a.json"), RED).unwrap();
    let out = tmp.path().join("out");
    let w = Watcher::start(tmp.path(), &["build", "m", "-o", "out", "--watch"]);
    w.wait_for("the first build and the watch", |e| e.contains("watching"));
    let wgsl = || std::fs::read_to_string(out.join("a.wgsl")).unwrap_or_default();
    let first = wgsl();
    assert!(first.contains("fn fs_main"), "{}", w.stderr());

    // A change rebuilds the file.
    std::fs::write(src.join("a.json"), BLUE).unwrap();
    w.wait_for("the rebuild", |_| wgsl() != first);
    assert!(!wgsl().contains("scene.light_pos"), "unlit now");
    let rebuilt = wgsl();

    // A broken save prints the diagnostics and keeps the last good output.
    std::fs::write(src.join("a.json"), BROKEN).unwrap();
    // (A save may be seen half-written first; only the broken text mentions `nope`.)
    w.wait_for("the diagnostics", |e| {
        e.contains("nope") && e.contains("failed to build")
    });
    let e = w.stderr();
    assert!(e.contains("a.json:2:"), "{e}");
    assert_eq!(wgsl(), rebuilt);

    // A new file is built too.
    std::fs::write(src.join("b.json"), RED).unwrap();
    w.wait_for("the new file", |_| out.join("b.wgsl").exists());
}

#[test]
fn watch_of_one_file_rebuilds_it_on_each_save() {
    let tmp = tempfile::tempdir().unwrap();
    let src = tmp.path().join("m");
    std::fs::create_dir(&src).unwrap();
    std::fs::write(src.join("a.json"), RED).unwrap();
    std::fs::write(src.join("other.json"), RED).unwrap();
    let w = Watcher::start(
        tmp.path(),
        &[
            "build",
            "m/a.json",
            "-o",
            "a.wgsl",
            "--layout",
            "a.layout.json",
            "--watch",
        ],
    );
    w.wait_for("the first build and the watch", |e| e.contains("watching"));
    let wgsl = || std::fs::read_to_string(tmp.path().join("a.wgsl")).unwrap_or_default();
    let first = wgsl();
    assert!(first.contains("fn fs_main"), "{}", w.stderr());
    assert!(tmp.path().join("a.layout.json").exists());

    // Another file in the folder changing rebuilds nothing.
    std::fs::write(src.join("other.json"), BLUE).unwrap();
    std::thread::sleep(Duration::from_millis(500));
    assert!(!w.stderr().contains("rebuilt"), "{}", w.stderr());

    std::fs::write(src.join("a.json"), BLUE).unwrap();
    w.wait_for("the rebuild", |e| e.contains("rebuilt") && wgsl() != first);
    assert!(!wgsl().contains("scene.light_pos"), "unlit now");
    let rebuilt = wgsl();

    std::fs::write(src.join("a.json"), BROKEN).unwrap();
    w.wait_for("the diagnostics", |e| {
        e.contains("nope") && e.contains("failed to build")
    });
    assert_eq!(wgsl(), rebuilt, "a broken save keeps the last good output");
}

/// A subgraph that a material uses, in another folder: saving it rebuilds the material, in
/// both forms of `--watch`.
#[test]
fn watch_rebuilds_the_users_of_a_subgraph_that_changes() {
    const SUB_RED: &str = r#"{ "matgraph": 1, "nodes": { "c": { "op": "constant", "value": [1, 0, 0] } },
      "subgraph": { "outputs": { "out": "c" } } }"#;
    const SUB_GREEN: &str = r#"{ "matgraph": 1, "nodes": { "c": { "op": "constant", "value": [0, 1, 0] } },
      "subgraph": { "outputs": { "out": "c" } } }"#;
    const USER: &str = r#"{ "matgraph": 1, "nodes": {
      "s": { "op": "subgraph", "graph": "../lib/colour.json" },
      "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "s.out" } } } }"#;
    for dir_form in [false, true] {
        let tmp = tempfile::tempdir().unwrap();
        let (src, lib) = (tmp.path().join("m"), tmp.path().join("lib"));
        std::fs::create_dir(&src).unwrap();
        std::fs::create_dir(&lib).unwrap();
        std::fs::write(lib.join("colour.json"), SUB_RED).unwrap();
        std::fs::write(src.join("a.json"), USER).unwrap();
        let (args, out): (&[&str], PathBuf) = if dir_form {
            (
                &["build", "m", "-o", "out", "--watch"],
                tmp.path().join("out/a.wgsl"),
            )
        } else {
            (
                &["build", "m/a.json", "-o", "a.wgsl", "--watch"],
                tmp.path().join("a.wgsl"),
            )
        };
        let w = Watcher::start(tmp.path(), args);
        w.wait_for("the first build and the watch", |e| e.contains("watching"));
        let wgsl = || std::fs::read_to_string(&out).unwrap_or_default();
        let first = wgsl();
        assert!(first.contains("fn fs_main"), "{}", w.stderr());
        std::fs::write(lib.join("colour.json"), SUB_GREEN).unwrap();
        w.wait_for("the rebuild after the subgraph's save", |_| {
            !wgsl().is_empty() && wgsl() != first
        });
        // An error saved in the subgraph is shown in its file.
        std::fs::write(
            lib.join("colour.json"),
            SUB_GREEN.replace("constant", "konstant"),
        )
        .unwrap();
        w.wait_for("the subgraph's diagnostics", |e| {
            e.contains("colour.json:1:") && e.contains("failed to build")
        });
    }
}
