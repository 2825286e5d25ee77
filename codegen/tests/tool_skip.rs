//! What a tint test does on a machine without tint: it skips the check with one line that says
//! why (with the install hint) and passes, or fails when `MATGRAPH_REQUIRE_TOOLS=1` asks for the
//! tool. The proof runs this test binary again with a PATH that holds no tint, so it holds on any
//! machine, tint installed or not (as `preview/tests/gpu_skip.rs` does for the GPU).

#[path = "common/tint.rs"]
mod tint;

use std::process::{Command, Output};
use tint::Checked;

const VALID: &str = "@fragment fn fs_main() -> @location(0) vec4<f32> { return vec4<f32>(1.0); }\n";

/// A tint test like the others: two modules, where tint is on PATH one accepted and one rejected.
#[test]
fn checks_two_shaders() {
    let dir = tempfile::tempdir().expect("temp dir");
    let first = tint::tint(dir.path(), VALID).expect("tint accepts a one-line fragment shader");
    let second = tint::tint(dir.path(), "fn f() -> f32 { return 1u; }\n");
    match first {
        Checked::Accepted => assert!(second.is_err(), "tint accepted a u32 returned as f32"),
        Checked::Skipped => assert_eq!(second, Ok(Checked::Skipped)),
    }
}

/// Runs `checks_two_shaders` alone in a child process whose PATH is an empty folder.
fn without_tint(require: Option<&str>) -> Output {
    let empty = tempfile::tempdir().expect("temp dir");
    let exe = std::env::current_exe().expect("the test binary's path");
    let mut cmd = Command::new(exe);
    cmd.args(["--exact", "checks_two_shaders", "--test-threads", "1"])
        .env("PATH", empty.path())
        .env_remove(tint::REQUIRE_TOOLS);
    if let Some(v) = require {
        cmd.env(tint::REQUIRE_TOOLS, v);
    }
    cmd.output().expect("run the test binary")
}

#[test]
fn without_tint_a_tint_test_says_it_skipped_once_and_passes() {
    let o = without_tint(None);
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(o.status.success(), "{out}\n{err}");
    assert!(out.contains("1 passed"), "{out}");
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("skipped tint check"))
        .collect();
    // Two shaders, one line: one per skipped test.
    assert_eq!(lines.len(), 1, "one line per skipped test: {err}");
    for says in [
        "`checks_two_shaders`",
        "`tint` is not on PATH",
        "dawn.googlesource.com",
        "MATGRAPH_REQUIRE_TOOLS=1",
    ] {
        assert!(lines[0].contains(says), "{says:?} in {}", lines[0]);
    }
}

#[test]
fn without_tint_matgraph_require_tools_makes_it_fail() {
    let o = without_tint(Some("1"));
    let all = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!o.status.success(), "{all}");
    assert!(all.contains("1 failed"), "{all}");
    assert!(
        all.contains("MATGRAPH_REQUIRE_TOOLS is set, so the test `checks_two_shaders`"),
        "{all}"
    );
    assert!(!all.contains("skipped tint check"), "{all}");
    // `0` means not required.
    assert!(without_tint(Some("0")).status.success());
}
