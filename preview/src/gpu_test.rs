//! GPU tests on a machine without an adapter.
//!
//! `cargo test` must pass on a bare machine, so a GPU test that finds no adapter skips, and says
//! so: one line on standard error naming the test and the install hint. It writes to the process's
//! standard error directly, past libtest's output capture, so the line shows even though the test
//! passes. With `MATGRAPH_REQUIRE_GPU=1` (CI sets it after installing lavapipe) a missing adapter
//! fails the test instead: a machine that should run every GPU test never skips one silently.

use std::io::Write;

use crate::{PreviewError, Renderer};

/// The variable that turns a skip into a failure.
pub const REQUIRE_GPU: &str = "MATGRAPH_REQUIRE_GPU";

/// Whether `MATGRAPH_REQUIRE_GPU` is set to something other than empty or `0`.
pub fn required() -> bool {
    std::env::var_os(REQUIRE_GPU).is_some_and(|v| !v.is_empty() && v != "0")
}

/// A renderer for a GPU test, or `None` after [`skip`] said why (use
/// `let Some(r) = gpu_test::renderer() else { return };`).
pub fn renderer() -> Option<Renderer> {
    match Renderer::new() {
        Ok(r) => Some(r),
        Err(e @ PreviewError::NoAdapter(_)) => {
            skip(&e.to_string());
            None
        }
        // An adapter that would not open a device is a broken driver, not a bare machine.
        Err(e) => panic!("the GPU test could not open a device: {e}"),
    }
}

/// Whether the machine has an adapter, for tests that run the `matgraph` binary on the GPU;
/// false after [`skip`] said why. The adapter is looked for once per test process (opening a
/// device per test only to drop it is slow); each test that skips still says so.
pub fn available() -> bool {
    static NO_ADAPTER: std::sync::OnceLock<Option<String>> = std::sync::OnceLock::new();
    let why = NO_ADAPTER.get_or_init(|| match Renderer::new() {
        Ok(_) => None,
        Err(e @ PreviewError::NoAdapter(_)) => Some(e.to_string()),
        Err(e) => panic!("the GPU test could not open a device: {e}"),
    });
    match why {
        None => true,
        Some(why) => {
            skip(why);
            false
        }
    }
}

/// Reports that the current test did not run on the GPU, or fails it under `MATGRAPH_REQUIRE_GPU`.
pub fn skip(why: &str) {
    let test = std::thread::current()
        .name()
        .unwrap_or("a GPU test")
        .to_owned();
    if required() {
        panic!("{why} ({REQUIRE_GPU} is set, so the GPU test `{test}` may not be skipped)");
    }
    // Not `eprintln!`: libtest captures that and shows it only for failing tests.
    let _ = writeln!(
        std::io::stderr(),
        "skipped GPU test `{test}`: {why}; set {REQUIRE_GPU}=1 to make this a failure"
    );
}
