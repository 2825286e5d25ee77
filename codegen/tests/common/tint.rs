//! Runs tint (the WGSL compiler of Dawn and Chrome) on generated WGSL, for the tests of every
//! crate that hold output to a browser's compiler (included with `#[path]`).
//!
//! `cargo test` must pass on a machine without tint, so where `tint` is not on PATH [`tint`]
//! checks nothing and says so: one line on standard error per test, naming the test and how to
//! install tint. It writes to the process's standard error directly, past libtest's capture, so
//! the line shows although the test passes. With `MATGRAPH_REQUIRE_TOOLS=1` (`.ci/run` sets it)
//! a missing tint fails the test instead: CI never skips the check silently.
//! `codegen/tests/tool_skip.rs` proves both by running a test again with tint off PATH.

// Each test binary that includes this file uses a different part of it.
#![allow(dead_code)]

use std::cell::Cell;
use std::io::Write;
use std::path::Path;

/// The variable that turns a missing tool into a failure.
pub const REQUIRE_TOOLS: &str = "MATGRAPH_REQUIRE_TOOLS";

/// How to get tint: Dawn ships no binary packages, so it is built from source.
pub const INSTALL_TINT: &str = "build it from Dawn: `git clone https://dawn.googlesource.com/dawn && cd dawn && cmake -S . -B out -DCMAKE_BUILD_TYPE=Release -DDAWN_FETCH_DEPENDENCIES=ON -DTINT_BUILD_CMD_TOOLS=ON && cmake --build out --target tint`, then put `out/tint` on PATH";

/// What [`tint`] did with a module it did not reject.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Checked {
    /// tint compiled it.
    Accepted,
    /// tint is not on PATH: nothing was checked (and the test said so).
    Skipped,
}

/// Whether `MATGRAPH_REQUIRE_TOOLS` is set to something other than empty or `0`.
pub fn required() -> bool {
    std::env::var_os(REQUIRE_TOOLS).is_some_and(|v| !v.is_empty() && v != "0")
}

/// Compiles `wgsl` with tint in `dir`: Err with what tint printed when it rejects the module;
/// `Ok(Checked::Skipped)` when tint is not on PATH (after [`skip`] said so).
pub fn tint(dir: &Path, wgsl: &str) -> Result<Checked, String> {
    let file = dir.join("shader.wgsl");
    std::fs::write(&file, wgsl).expect("write");
    let out = match std::process::Command::new("tint")
        .args(["--format", "wgsl"])
        .arg(&file)
        .arg("-o")
        .arg(dir.join("out.wgsl"))
        .output()
    {
        Ok(out) => out,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            skip("`tint` is not on PATH");
            return Ok(Checked::Skipped);
        }
        // Found but not runnable (permissions, a broken binary): a broken machine, not a bare one.
        Err(e) => panic!("cannot run `tint`: {e}"),
    };
    if out.status.success() {
        Ok(Checked::Accepted)
    } else {
        Err(format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ))
    }
}

thread_local! {
    /// Whether this test (libtest runs each on its own thread) has said that it skipped tint:
    /// a test that checks a hundred shaders says it once.
    static SAID: Cell<bool> = const { Cell::new(false) };
}

/// Reports that the current test did not run tint, or fails it under `MATGRAPH_REQUIRE_TOOLS`.
pub fn skip(why: &str) {
    let test = std::thread::current()
        .name()
        .unwrap_or("a tint test")
        .to_owned();
    if required() {
        panic!(
            "{why} ({INSTALL_TINT}); {REQUIRE_TOOLS} is set, so the test `{test}` may not skip tint"
        );
    }
    if SAID.replace(true) {
        return;
    }
    // Not `eprintln!`: libtest captures that and shows it only for failing tests.
    let _ = writeln!(
        std::io::stderr(),
        "skipped tint check in test `{test}`: {why}; {INSTALL_TINT}; set {REQUIRE_TOOLS}=1 to make this a failure"
    );
}
