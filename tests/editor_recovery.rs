//! SIGKILL after an edit loses at most the autosave delay: the editor process (run windowless
//! by `MATGRAPH_EDITOR_SCRIPT`, the same session and autosave code as the window) makes an
//! edit, the test waits for the recovery file and kills it, and the next start offers the
//! recovery and restores the edit as unsaved work.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn matgraph() -> Command {
    Command::new(env!("CARGO_BIN_EXE_matgraph"))
}

#[test]
fn a_killed_editor_is_recovered_on_the_next_start() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("shiny.json");
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blinn_phong_by_hand.json");
    std::fs::copy(src, &file).unwrap();
    let recovery = dir.path().join("shiny.json.recovery");

    let mut child = matgraph()
        .args(["edit", file.to_str().unwrap()])
        .env(
            "MATGRAPH_EDITOR_SCRIPT",
            "set-property _Shininess 7\nidle 600",
        )
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("matgraph starts");
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    out.read_line(&mut line).unwrap();
    assert!(line.starts_with("edited"), "{line}");
    let edited = Instant::now();
    // The autosave writes within its delay; a loaded machine may take longer, so wait for the
    // file (the figure is printed, not asserted).
    while !recovery.exists() {
        assert!(
            edited.elapsed() < Duration::from_secs(30),
            "no recovery file"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    eprintln!("recovery file after {:?}", edited.elapsed());
    child.kill().expect("SIGKILL"); // Child::kill sends SIGKILL on Unix.
    child.wait().unwrap();
    assert!(
        std::fs::read_to_string(&file)
            .unwrap()
            .contains("\"default\": 64"),
        "the file itself was not saved"
    );

    let run = matgraph()
        .args(["edit", file.to_str().unwrap()])
        .env("MATGRAPH_EDITOR_SCRIPT", "recovery\nrestore\ndirty\nprint")
        .output()
        .expect("matgraph starts again");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let mut lines = stdout.lines();
    assert!(
        lines.next().unwrap().starts_with("recovery: offered"),
        "{stdout}"
    );
    assert_eq!(lines.next(), Some("restored"));
    assert_eq!(
        lines.next(),
        Some("dirty true"),
        "a restored document is unsaved"
    );
    let doc = lines.collect::<Vec<_>>().join("\n");
    assert!(
        doc.contains("\"_Shininess\"") && doc.contains("\"default\": 7"),
        "the edit was not recovered:\n{doc}"
    );
}

#[test]
fn saving_removes_the_recovery_file() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("m.json");
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blinn_phong_by_hand.json");
    std::fs::copy(src, &file).unwrap();
    let run = matgraph()
        .args(["edit", file.to_str().unwrap()])
        .env(
            "MATGRAPH_EDITOR_SCRIPT",
            "set-property _Shininess 9\nidle 1.5\nsave\nrecovery",
        )
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{stdout}");
    assert!(stdout.contains("autosaved revision"), "{stdout}");
    assert!(stdout.trim_end().ends_with("recovery: none"), "{stdout}");
    assert!(!dir.path().join("m.json.recovery").exists());
}
