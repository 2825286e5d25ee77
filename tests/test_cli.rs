//! `matgraph test MAT.json`: the "tests" section on the reference evaluator and on the GPU
//! (lavapipe here; without an adapter the GPU cases say that they skipped, and fail under
//! `MATGRAPH_REQUIRE_GPU=1`).

use matgraph_preview::gpu_test;
use std::process::{Command, Output, Stdio};

fn matgraph(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_matgraph"))
        .args(args)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

fn example(name: &str) -> String {
    format!("{}/examples/{name}.json", env!("CARGO_MANIFEST_DIR"))
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn passing_tests_run_on_both_evaluators() {
    if !gpu_test::available() {
        return;
    }
    let o = matgraph(&["test", &example("simple_surface")]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{out}{err}");
    assert_eq!(out.matches("ok    reference").count(), 3, "{out}");
    assert_eq!(out.matches("ok    gpu").count(), 3, "{out}");
    assert!(out.contains("simple_surface.json:13: ok"), "{out}");
    assert!(
        out.contains("matgraph test: 6 of 6 passed (3 tests on the reference and the gpu)"),
        "{out}"
    );
    assert!(err.contains("gpu: "), "{err}");
}

#[test]
fn node_tests_pass_on_both() {
    if !gpu_test::available() {
        return;
    }
    let o = matgraph(&["test", &example("blinn_phong_by_hand")]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{out}{err}");
    assert!(out.contains("14 of 14 passed"), "{out}");
}

#[test]
fn one_evaluator_only() {
    let o = matgraph(&["test", &example("simple_surface"), "--reference"]);
    let (out, _) = text(&o);
    assert_eq!(o.status.code(), Some(0));
    assert!(!out.contains("gpu"), "{out}");
    if !gpu_test::available() {
        return;
    }
    let o = matgraph(&["test", &example("simple_surface"), "--gpu"]);
    let (out, _) = text(&o);
    assert_eq!(o.status.code(), Some(0));
    assert!(!out.contains("reference  "), "{out}");
    assert!(out.contains("3 of 3 passed"), "{out}");
}

#[test]
fn a_wrong_expectation_fails_on_both_with_exit_1() {
    if !gpu_test::available() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let text_in = std::fs::read_to_string(example("simple_surface")).unwrap();
    let wrong = text_in.replace(
        "\"expect\": [0.5, 0.5, 0.5, 1]",
        "\"expect\": [0.5, 0.6, 0.5, 1]",
    );
    assert_ne!(wrong, text_in);
    let path = tmp.path().join("wrong.json");
    std::fs::write(&path, wrong).unwrap();
    let o = matgraph(&["test", path.to_str().unwrap()]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}{err}");
    assert!(
        out.contains("wrong.json:20: FAIL  reference  light at 60 degrees"),
        "{out}"
    );
    assert!(out.contains("wrong.json:20: FAIL  gpu"), "{out}");
    assert!(out.contains("off by 1.000e-1"), "{out}");
    assert!(out.contains("    expected [0.5, 0.6, 0.5, 1]"), "{out}");
    assert!(out.contains("4 of 6 passed"), "{out}");

    // JSON results.
    let o = matgraph(&["test", path.to_str().unwrap(), "--format", "json"]);
    assert_eq!(o.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let items = v.as_array().unwrap();
    assert_eq!(items.len(), 6);
    let failed: Vec<&serde_json::Value> = items.iter().filter(|i| i["passed"] == false).collect();
    assert_eq!(failed.len(), 2);
    assert_eq!(failed[0]["pointer"], "/tests/1");
    assert_eq!(failed[0]["line"], 20);
}

#[test]
fn material_errors_exit_1_and_io_errors_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("bad.json");
    std::fs::write(
        &bad,
        r#"{ "matgraph": 1, "nodes": { "out": { "op": "surface_output", "in": { "albedo": "nope" } } },
            "tests": [ { "expect": [0, 0, 0, 1] } ] }"#,
    )
    .unwrap();
    let o = matgraph(&["test", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o).1.contains("nope"));
    let o = matgraph(&["test", "/nonexistent/m.json"]);
    assert_eq!(o.status.code(), Some(2));
    // A test naming a dead node fails with the reason, on both.
    if !gpu_test::available() {
        return;
    }
    let dead = tmp.path().join("dead.json");
    std::fs::write(
        &dead,
        r#"{ "matgraph": 1, "nodes": { "t": { "op": "time" }, "out": { "op": "surface_output" } },
            "tests": [ { "node": "t", "expect": 0 } ] }"#,
    )
    .unwrap();
    let o = matgraph(&["test", dead.to_str().unwrap()]);
    let (out, _) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}");
    assert_eq!(out.matches("has no live output").count(), 2, "{out}");
}

#[test]
fn a_material_without_tests_says_so() {
    let o = matgraph(&["test", &example("normal_rgb")]);
    assert_eq!(o.status.code(), Some(0));
    assert!(text(&o).1.contains("has no tests"));
}

/// A NaN never lies within a tolerance: `0 / 0` at uv = (0, 0) must fail, not pass (the worst
/// error was once taken with `f64::max`, which drops NaN).
#[test]
fn a_nan_result_fails_on_both_evaluators() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("nan.json");
    std::fs::write(
        &path,
        r#"{ "matgraph": 1, "nodes": {
  "uv": { "op": "uv" },
  "q": { "op": "divide", "in": { "a": "uv.x", "b": "uv.y" } },
  "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "q" } } },
  "tests": [ { "name": "0 / 0", "node": "q", "inputs": { "uv": [0, 0] }, "expect": 0.5 },
             { "name": "1 / 2", "node": "q", "inputs": { "uv": [0.25, 0.5] }, "expect": 0.5 } ] }"#,
    )
    .unwrap();
    let file = path.to_str().unwrap();
    let o = matgraph(&["test", file, "--reference"]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}{err}");
    assert!(
        out.contains("FAIL  reference  0 / 0: component 0 is NaN"),
        "{out}"
    );
    assert!(out.contains("ok    reference  1 / 2"), "{out}");
    assert!(out.contains("1 of 2 passed"), "{out}");
    if !gpu_test::available() {
        return;
    }
    // On the GPU, 0 / 0 is whatever the driver makes of it (NaN on lavapipe): never 0.5.
    let o = matgraph(&["test", file, "--gpu"]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}{err}");
    assert!(out.contains("FAIL  gpu        0 / 0"), "{out}");
    assert!(out.contains("ok    gpu        1 / 2"), "{out}");
}

/// On a machine without any adapter (the Vulkan loader pointed at no driver), plain `matgraph
/// test` runs the reference and says that the GPU was skipped; `--gpu` is an I/O error (exit 2).
#[test]
fn without_an_adapter_the_reference_still_runs() {
    let run = |extra: &[&str]| {
        let mut args = vec!["test".to_owned(), example("simple_surface")];
        args.extend(extra.iter().map(|s| s.to_string()));
        Command::new(env!("CARGO_BIN_EXE_matgraph"))
            .args(&args)
            .env("VK_ICD_FILENAMES", "/nonexistent/matgraph-no-driver.json")
            .env("VK_DRIVER_FILES", "/nonexistent/matgraph-no-driver.json")
            .stdin(Stdio::null())
            .output()
            .unwrap()
    };
    let o = run(&[]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{out}{err}");
    assert!(err.contains("gpu: skipped"), "{err}");
    assert!(err.contains("mesa-vulkan-drivers"), "{err}");
    assert!(
        out.contains("3 of 3 passed (3 tests on the reference)"),
        "{out}"
    );
    let o = run(&["--gpu"]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{out}{err}");
    assert!(err.contains("the GPU tests need an adapter"), "{err}");
}

/// Half rounding is testable: under `--f16` the reference rounds half to f16 after each operation
/// as shader-f16 code does, so 1/3 becomes the nearest f16, 1365 / 4096 = 0.333251953125, and 2049
/// (between f16's neighbours 2048 and 2050, a tie) becomes 2048. Without `--f16` half computes in
/// f32 on both evaluators and the same tests fail. Strict fixed quantises to 1/256: 85 / 256.
#[test]
fn half_rounding_follows_the_precision_flags_on_both_evaluators() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("half.json");
    std::fs::write(
        &path,
        r#"{ "matgraph": 1, "nodes": {
  "uv": { "op": "uv" },
  "h": { "op": "cast", "to": "half", "in": { "in": "uv.x" } },
  "big": { "op": "cast", "to": "half", "in": { "in": "uv.y" } },
  "f": { "op": "cast", "to": "fixed", "in": { "in": "uv.x" } },
  "out": { "op": "surface_output", "lighting": "unlit",
           "in": { "albedo": "h", "emission": "big", "alpha": "f" } } },
  "tests": [
    { "name": "1/3 in half", "node": "h", "inputs": { "uv": [0.3333333333, 0] },
      "expect": 0.333251953125, "tolerance": 1e-7 },
    { "name": "2049 in half", "node": "big", "inputs": { "uv": [0, 2049] },
      "expect": 2048, "tolerance": 0 } ] }"#,
    )
    .unwrap();
    let file = path.to_str().unwrap();
    let o = matgraph(&["test", file, "--reference", "--f16"]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{out}{err}");
    assert!(out.contains("2 of 2 passed"), "{out}");
    // Without emulation of f16 the reference computes half in f32: 1/3 stays 0.33333334.
    let o = matgraph(&["test", file, "--reference"]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}{err}");
    assert!(
        out.contains("FAIL  reference  1/3 in half: off by 8.1"),
        "{out}"
    );
    assert!(out.contains("    got      [2049]"), "{out}");
    assert!(out.contains("0 of 2 passed"), "{out}");
    // all-float ignores --f16 on both sides.
    let o = matgraph(&[
        "test",
        file,
        "--reference",
        "--f16",
        "--precision",
        "all-float",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o).0);

    // Strict: fixed is 1/3 quantised to 85 / 256, with and without f16.
    let strict = tmp.path().join("strict.json");
    let t = std::fs::read_to_string(&path).unwrap();
    let (head, _) = t.split_once("\"tests\"").unwrap();
    std::fs::write(
        &strict,
        format!(
            r#"{head} "tests": [ {{ "name": "1/3 in fixed", "node": "f",
                "inputs": {{ "uv": [0.3333333333, 0] }}, "expect": 0.33203125, "tolerance": 1e-7 }} ] }}"#
        ),
    )
    .unwrap();
    let strict = strict.to_str().unwrap();
    for extra in [&[][..], &["--f16"][..]] {
        let mut args = vec!["test", strict, "--reference", "--precision", "strict"];
        args.extend_from_slice(extra);
        let o = matgraph(&args);
        assert_eq!(o.status.code(), Some(0), "{extra:?}: {}", text(&o).0);
    }
    let o = matgraph(&["test", strict, "--reference", "--f16"]);
    assert_eq!(o.status.code(), Some(1), "declared: {}", text(&o).0);

    if !gpu_test::available() {
        return;
    }
    // Both evaluators, same flags, same results (lavapipe has shader-f16; an adapter without it
    // computes half in f32 on both, and says so).
    let o = matgraph(&["test", file, "--f16"]);
    let (out, err) = text(&o);
    if err.contains("no shader-f16") {
        assert_eq!(o.status.code(), Some(1), "{out}{err}");
        return;
    }
    assert_eq!(o.status.code(), Some(0), "{out}{err}");
    assert!(out.contains("ok    gpu        1/3 in half"), "{out}");
    assert!(out.contains("ok    gpu        2049 in half"), "{out}");
    assert!(out.contains("4 of 4 passed"), "{out}");
    let o = matgraph(&["test", file]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}{err}");
    assert!(out.contains("FAIL  gpu        1/3 in half"), "{out}");
    assert!(out.contains("0 of 4 passed"), "{out}");
    let o = matgraph(&["test", strict, "--precision", "strict", "--f16"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o).0);
}
