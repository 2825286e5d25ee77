//! `matgraph bench --quick` on tiny images, read back from its CSV: every column that
//! docs/performance.md lists (and no other), one row per variant and scene with every model
//! present, and the `on_front` column (the chart's Pareto front) consistent with the rows' costs
//! and errors. Twice: on the GPU (lavapipe; without an adapter it says that it skipped, a
//! failure under `MATGRAPH_REQUIRE_GPU=1`), where the exact float rows agree with the f64
//! reference; and with the Vulkan driver hidden, the bench's no-GPU mode, which always runs:
//! errors from the reference evaluator, no frame times. Speed is not checked here.

use matgraph_preview::gpu_test;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::process::{Command, Output};

/// The models (lighting, material) the docs name, and those with a hand-written baseline.
const MODELS: &[(&str, &str)] = &[
    ("lambert", "simple_surface"),
    ("phong", "phong_by_hand"),
    ("blinn_phong", "blinn_phong_by_hand"),
    ("normal_mapped_blinn_phong", "bumped_specular"),
];
const WITH_BASELINE: &[&str] = &["simple_surface", "phong_by_hand", "bumped_specular"];
const SCENES: &[&str] = &["sphere", "plane-grazing"];
const PRECISIONS: &[&str] = &["declared", "all-float", "strict"];

/// Runs the bench into `dir`; `driver` false hides every Vulkan driver from it.
fn bench(dir: &Path, driver: bool) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_matgraph"));
    cmd.args(["bench", "--quick", "--size", "16", "--out"])
        .arg(dir);
    if !driver {
        // The Vulkan loader's driver lists (old and new names), pointed at nothing.
        cmd.env("VK_ICD_FILENAMES", "/nonexistent/matgraph-no-driver.json")
            .env("VK_DRIVER_FILES", "/nonexistent/matgraph-no-driver.json")
            .env("NODEVICE_SELECT", "1");
    }
    let o = cmd.output().expect("run matgraph bench");
    assert_eq!(
        o.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// The CSV, its fields by column name.
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Csv {
    fn read(dir: &Path) -> Csv {
        let text = std::fs::read_to_string(dir.join("speed_accuracy.csv")).expect("the CSV");
        let mut lines = text.lines();
        let header = split_csv(lines.next().expect("a header"));
        let rows: Vec<Vec<String>> = lines.map(split_csv).collect();
        for r in &rows {
            assert_eq!(r.len(), header.len(), "{r:?}");
        }
        Csv { header, rows }
    }

    fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column `{name}`"))
    }

    fn get<'r>(&self, row: &'r [String], name: &str) -> &'r str {
        &row[self.col(name)]
    }

    fn num(&self, row: &[String], name: &str) -> f64 {
        let v = self.get(row, name);
        v.parse()
            .unwrap_or_else(|_| panic!("`{name}` is not a number: `{v}` in {row:?}"))
    }
}

/// The columns docs/performance.md's "The CSV" section lists: the backticked names before the
/// colon of each of its bullets.
fn documented_columns() -> Vec<String> {
    let doc =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/performance.md"))
            .expect("docs/performance.md");
    let section = doc
        .split("\n## The CSV\n")
        .nth(1)
        .expect("docs/performance.md has a section `## The CSV`");
    let section = section.split("\n## ").next().unwrap_or(section);
    let mut out = Vec::new();
    for line in section.lines().filter(|l| l.starts_with("- ")) {
        let names = line.split(": ").next().unwrap_or(line);
        out.extend(names.split('`').skip(1).step_by(2).map(str::to_owned));
    }
    assert!(out.len() > 10, "the section lists the columns: {out:?}");
    out
}

/// What both modes write: the documented columns, one row per variant and scene, every model,
/// and a Pareto front that agrees with the rows.
fn check_csv(csv: &Csv) {
    let documented = documented_columns();
    let header: BTreeSet<&str> = csv.header.iter().map(String::as_str).collect();
    let listed: BTreeSet<&str> = documented.iter().map(String::as_str).collect();
    assert_eq!(
        header, listed,
        "the CSV's columns against docs/performance.md's list"
    );
    assert_eq!(
        header.len(),
        csv.header.len(),
        "a column twice: {:?}",
        csv.header
    );

    // One row per variant and scene; each variant in both scenes.
    let variant = |r: &[String]| {
        [
            "material",
            "lighting",
            "method",
            "evaluate",
            "precision",
            "f16",
        ]
        .map(|c| csv.get(r, c).to_owned())
    };
    let mut scenes_of: BTreeMap<[String; 6], Vec<&str>> = BTreeMap::new();
    for r in &csv.rows {
        scenes_of
            .entry(variant(r))
            .or_default()
            .push(csv.get(r, "scene"));
    }
    for (v, scenes) in &scenes_of {
        assert_eq!(scenes, SCENES, "the rows of variant {v:?}");
    }
    // Every model, under its lighting name, in every precision mode; a hand-written row where
    // there is a baseline.
    for (lighting, material) in MODELS {
        let of_model: Vec<&[String; 6]> = scenes_of.keys().filter(|v| v[0] == *material).collect();
        assert!(!of_model.is_empty(), "no row for {material}");
        assert!(of_model.iter().all(|v| v[1] == *lighting), "{of_model:?}");
        for p in PRECISIONS {
            assert!(
                of_model
                    .iter()
                    .any(|v| v[2] == "exact" && v[3] == "fragment" && v[4] == *p),
                "{material}: no exact {p} row"
            );
        }
        let hand = of_model.iter().filter(|v| v[2] == "hand-written").count();
        assert_eq!(
            hand,
            usize::from(WITH_BASELINE.contains(material)),
            "{material}"
        );
    }
    assert_eq!(
        scenes_of
            .keys()
            .map(|v| v[0].as_str())
            .collect::<BTreeSet<_>>()
            .len(),
        MODELS.len()
    );
    check_front(csv);
}

/// A point of the chart: the mean over its scenes of the weighted fragment cost and of the mean
/// absolute error in 1/255 steps (floored at 0.01, as the chart draws it).
struct Point {
    name: String,
    lighting: String,
    cost: f64,
    error: f64,
    on_front: bool,
}

/// `on_front` against the definition: a point on the front is beaten in error by no point at
/// most as costly; a point off it is matched or beaten by one. Within the CSV's rounding.
fn check_front(csv: &Csv) {
    let mut groups: BTreeMap<String, Vec<&Vec<String>>> = BTreeMap::new();
    for r in &csv.rows {
        let key = ["lighting", "method", "evaluate", "precision", "f16"]
            .map(|c| csv.get(r, c))
            .join(" ");
        groups.entry(key).or_default().push(r);
    }
    let points: Vec<Point> = groups
        .into_iter()
        .map(|(name, rows)| {
            let n = rows.len() as f64;
            let flags: BTreeSet<&str> = rows.iter().map(|r| csv.get(r, "on_front")).collect();
            assert!(
                flags.len() == 1 && (flags.contains("true") || flags.contains("false")),
                "{name}: `on_front` is {flags:?} over its scenes"
            );
            Point {
                lighting: csv.get(rows[0], "lighting").to_owned(),
                cost: rows
                    .iter()
                    .map(|r| csv.num(r, "weighted_cost_fs"))
                    .sum::<f64>()
                    / n,
                error: (rows.iter().map(|r| csv.num(r, "mean_abs_err")).sum::<f64>() / n * 255.0)
                    .max(0.01),
                on_front: flags.contains("true"),
                name,
            }
        })
        .collect();
    // The error column has six decimals: 255e-6 steps, so allow a little more than that.
    let slack = |e: f64| e * 1e-3 + 1e-3;
    for (lighting, _) in MODELS {
        let panel: Vec<&Point> = points.iter().filter(|p| p.lighting == *lighting).collect();
        assert!(
            panel.iter().any(|p| p.on_front),
            "{lighting}: an empty front"
        );
        for p in &panel {
            let cheaper = || {
                panel
                    .iter()
                    .filter(|q| q.name != p.name && q.cost <= p.cost)
            };
            if p.on_front {
                let beaten = cheaper().find(|q| q.error < p.error - slack(p.error));
                assert!(
                    beaten.is_none(),
                    "{} (cost {}, error {}) is on the front, but {} (cost {}, error {}) beats it",
                    p.name,
                    p.cost,
                    p.error,
                    beaten.map_or("", |q| &q.name),
                    beaten.map_or(0.0, |q| q.cost),
                    beaten.map_or(0.0, |q| q.error)
                );
            } else {
                assert!(
                    cheaper().any(|q| q.error <= p.error + slack(p.error)),
                    "{} (cost {}, error {}) is off the front, but no point at most as costly is \
                     as accurate",
                    p.name,
                    p.cost,
                    p.error
                );
            }
        }
    }
}

fn check_png(dir: &Path) {
    let png = std::fs::read(dir.join("speed_accuracy.png")).expect("the chart");
    let image = image::load_from_memory(&png).expect("the chart is an image");
    // Two rows of panels (mean and largest error), each with its numbered list.
    assert_eq!((image.width(), image.height()), (2800, 1560));
}

#[test]
fn quick_bench_writes_the_csv_and_the_chart() {
    if !gpu_test::available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    bench(dir.path(), true);
    check_png(dir.path());
    let csv = Csv::read(dir.path());
    check_csv(&csv);
    for r in &csv.rows {
        // An f16 row on an adapter that computes half in f32 (lavapipe) takes its error from
        // the reference emulating f16; every other row from the GPU.
        let f16 = csv.get(r, "f16") == "true";
        match csv.get(r, "error_source") {
            "gpu" => {}
            "reference-f16" => assert!(f16, "{r:?}"),
            other => panic!("error_source {other}: {r:?}"),
        }
        assert!(!csv.get(r, "adapter").is_empty());
        assert!(csv.num(r, "frame_ms") > 0.0);
        assert!(csv.num(r, "instructions_fs") > 0.0);
        // Exact methods in f32 are within one 8-bit step of the f64 reference; with textures,
        // within the preview's stated agreement (8-bit texel filtering differs: max 8/255).
        // (Per fragment: a term evaluated per vertex is wrong inside a triangle by design.)
        if csv.get(r, "method") == "exact"
            && csv.get(r, "evaluate") == "fragment"
            && csv.get(r, "precision") == "all-float"
        {
            let bound = if csv.get(r, "material") == "bumped_specular" {
                8.0
            } else {
                1.0
            };
            assert!(csv.num(r, "max_abs_err") <= bound / 255.0, "{r:?}");
        }
    }
    schlick_is_less_accurate_on_phong(&csv);
}

#[test]
fn without_a_gpu_the_bench_measures_on_the_reference_without_frame_times() {
    let dir = tempfile::tempdir().unwrap();
    let o = bench(dir.path(), false);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no GPU"),
        "the bench says it has no GPU: {err}"
    );
    check_png(dir.path());
    let csv = Csv::read(dir.path());
    check_csv(&csv);
    for r in &csv.rows {
        assert_eq!(csv.get(r, "error_source"), "reference", "{r:?}");
        assert_eq!(
            csv.get(r, "frame_ms"),
            "",
            "a frame time without a GPU: {r:?}"
        );
        assert_eq!(csv.get(r, "clock"), "none");
        assert_eq!(csv.get(r, "adapter"), "none");
        assert!(csv.num(r, "instructions_fs") > 0.0);
        assert!(csv.num(r, "pixels") > 0.0);
        // The reference with exact methods in f32 (all-float emulated) is the f64 reference
        // rounded to f32: far under one 8-bit step.
        if csv.get(r, "method") == "exact"
            && csv.get(r, "evaluate") == "fragment"
            && csv.get(r, "precision") == "all-float"
        {
            assert!(csv.num(r, "max_abs_err") < 0.1 / 255.0, "{r:?}");
        }
    }
    // Without an adapter to ask, the f16 rows are there too.
    assert!(csv.rows.iter().any(|r| csv.get(r, "f16") == "true"));
    schlick_is_less_accurate_on_phong(&csv);
}

/// Schlick's pow is measurably less accurate than the exact one on Phong.
fn schlick_is_less_accurate_on_phong(csv: &Csv) {
    let mean_of = |method: &str| {
        csv.rows
            .iter()
            .filter(|r| csv.get(r, "lighting") == "phong" && csv.get(r, "method") == method)
            .map(|r| csv.num(r, "mean_abs_err"))
            .fold(0.0, f64::max)
    };
    assert!(mean_of("schlick") > 2.0 * mean_of("exact"));
}

/// One CSV line's fields (the adapter's name is quoted: it holds commas).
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
