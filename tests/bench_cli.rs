//! `matgraph bench --quick` on a tiny image: both files are written, the CSV has every column
//! the issue names and a row per lighting model, method and precision mode, and the exact
//! float rows agree with the f64 reference. Needs a GPU adapter (lavapipe); without one it says
//! that it skipped (a failure under `MATGRAPH_REQUIRE_GPU=1`). Speed is not checked here.

use matgraph_preview::gpu_test;
use std::process::Command;

const COLUMNS: &[&str] = &[
    "material",
    "lighting",
    "method",
    "evaluate",
    "precision",
    "adapter",
    "frame_ms",
    "instructions_fs",
    "instructions_vs",
    "weighted_cost_fs",
    "max_abs_err",
    "mean_abs_err",
    "psnr_db",
    "share_over_1_255",
];

#[test]
fn quick_bench_writes_the_csv_and_the_chart() {
    if !gpu_test::available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_matgraph"))
        .args(["bench", "--quick", "--size", "16", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let png = std::fs::read(dir.path().join("speed_accuracy.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");

    let csv = std::fs::read_to_string(dir.path().join("speed_accuracy.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for c in COLUMNS {
        assert!(
            header.contains(c),
            "the CSV lacks the column `{c}`: {header:?}"
        );
    }
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    // The adapter's name is quoted (it holds commas): split outside quotes.
    let rows: Vec<Vec<String>> = lines.map(split_csv).collect();
    assert!(rows.iter().all(|r| r.len() == header.len()));
    for lighting in [
        "lambert",
        "phong",
        "blinn_phong",
        "normal_mapped_blinn_phong",
    ] {
        assert!(
            rows.iter().any(|r| r[col("lighting")] == lighting),
            "no row for {lighting}"
        );
    }
    for method in ["exact", "schlick", "hand-written"] {
        assert!(
            rows.iter().any(|r| r[col("method")] == method),
            "no {method} row"
        );
    }
    for precision in ["declared", "all-float", "strict"] {
        assert!(rows.iter().any(|r| r[col("precision")] == precision));
    }
    for r in &rows {
        assert!(!r[col("adapter")].is_empty());
        assert!(r[col("frame_ms")].parse::<f64>().unwrap() > 0.0);
        assert!(r[col("instructions_fs")].parse::<u32>().unwrap() > 0);
        // Exact methods in f32 are within one 8-bit step of the f64 reference; with textures,
        // within the preview's stated agreement (8-bit texel filtering differs: max 8/255).
        // (Per fragment: a term evaluated per vertex is wrong inside a triangle by design.)
        if r[col("method")] == "exact"
            && r[col("evaluate")] == "fragment"
            && r[col("precision")] == "all-float"
        {
            let max: f64 = r[col("max_abs_err")].parse().unwrap();
            let bound = if r[col("material")] == "bumped_specular" {
                8.0
            } else {
                1.0
            };
            assert!(max <= bound / 255.0, "{r:?}");
        }
    }
    // Schlick's pow is measurably less accurate than the exact one on Phong.
    let mean_of = |method: &str| {
        rows.iter()
            .filter(|r| r[col("lighting")] == "phong" && r[col("method")] == method)
            .map(|r| r[col("mean_abs_err")].parse::<f64>().unwrap())
            .fold(0.0, f64::max)
    };
    assert!(mean_of("schlick") > 2.0 * mean_of("exact"));
}

fn split_csv(line: &str) -> Vec<String> {
    let (mut out, mut field, mut quoted) = (Vec::new(), String::new(), false);
    for ch in line.chars() {
        match ch {
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut field)),
            c => field.push(c),
        }
    }
    out.push(field);
    out
}
