//! What a GPU test does on a machine without any adapter: it skips with one line that says why
//! (with the install hint) and passes, or fails when `MATGRAPH_REQUIRE_GPU=1` asks for the GPU.
//! The proof runs this test binary again with the Vulkan loader pointed at no driver, so it holds
//! on any machine, lavapipe installed or not.

use matgraph_preview::gpu_test;
use std::process::{Command, Output};

/// A GPU test like the others: opens the device when there is an adapter.
#[test]
fn draws_one_pixel() {
    let Some(r) = gpu_test::renderer() else {
        return;
    };
    assert!(!r.adapter_description().is_empty());
}

/// Runs `draws_one_pixel` alone in a child process that sees no Vulkan driver.
fn without_a_driver(require_gpu: Option<&str>) -> Output {
    let exe = std::env::current_exe().expect("the test binary's path");
    let mut cmd = Command::new(exe);
    cmd.args(["--exact", "draws_one_pixel", "--test-threads", "1"])
        // The Vulkan loader's driver lists (old and new names), pointed at nothing.
        .env("VK_ICD_FILENAMES", "/nonexistent/matgraph-no-driver.json")
        .env("VK_DRIVER_FILES", "/nonexistent/matgraph-no-driver.json")
        .env("NODEVICE_SELECT", "1")
        .env_remove(gpu_test::REQUIRE_GPU);
    if let Some(v) = require_gpu {
        cmd.env(gpu_test::REQUIRE_GPU, v);
    }
    cmd.output().expect("run the test binary")
}

#[test]
fn without_an_adapter_a_gpu_test_says_it_skipped_and_passes() {
    let o = without_a_driver(None);
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(o.status.success(), "{out}\n{err}");
    assert!(out.contains("1 passed"), "{out}");
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("skipped GPU test"))
        .collect();
    assert_eq!(lines.len(), 1, "one line per skipped test: {err}");
    assert!(
        lines[0].contains("apt-get install mesa-vulkan-drivers"),
        "{}",
        lines[0]
    );
    assert!(lines[0].contains("MATGRAPH_REQUIRE_GPU=1"), "{}", lines[0]);
}

#[test]
fn without_an_adapter_matgraph_require_gpu_makes_it_fail() {
    let o = without_a_driver(Some("1"));
    let all = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!o.status.success(), "{all}");
    assert!(all.contains("1 failed"), "{all}");
    assert!(
        all.contains("MATGRAPH_REQUIRE_GPU is set, so the GPU test"),
        "{all}"
    );
    assert!(!all.contains("skipped GPU test"), "{all}");
    // `0` means not required.
    assert!(without_a_driver(Some("0")).status.success());
}
