//! `matgraph render`: exit codes, atomic output, PNG size. The cases that draw need a GPU adapter
//! (lavapipe: `apt-get install mesa-vulkan-drivers`); without one they say that they skipped
//! (a failure under `MATGRAPH_REQUIRE_GPU=1`).

use matgraph_preview::gpu_test;

use std::path::Path;
use std::process::Command;

fn matgraph() -> Command {
    Command::new(env!("CARGO_BIN_EXE_matgraph"))
}

fn example(name: &str) -> String {
    format!("{}/examples/{name}.json", env!("CARGO_MANIFEST_DIR"))
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&bytes[16..20]), be(&bytes[20..24]))
}

#[test]
fn renders_a_png_of_the_requested_size() {
    if !gpu_test::available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.png");
    let o = matgraph()
        .args(["render", &example("bumped_specular"), "-o"])
        .arg(&out)
        .args(["--mesh", "cube", "--size", "40", "--camera", "2,1.5,2.5"])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(png_size(&std::fs::read(&out).unwrap()), (40, 40));
}

#[test]
fn material_errors_exit_1_and_leave_the_output_alone() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.png");
    std::fs::write(&out, b"old").unwrap();
    let bad = dir.path().join("bad.json");
    std::fs::write(
        &bad,
        r#"{ "matgraph": 1, "nodes": { "out": { "op": "surface_output", "in": { "albedo": "nope" } } } }"#,
    )
    .unwrap();
    let o = matgraph()
        .arg("render")
        .arg(&bad)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("nope"));
    assert_eq!(std::fs::read(&out).unwrap(), b"old");
}

#[test]
fn usage_and_io_errors_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.png");
    let corrupt = dir.path().join("corrupt.png");
    std::fs::write(&corrupt, b"\x89PNG\r\n\x1a\nnot really").unwrap();
    let pixel = dir.path().join("pixel.png");
    image::RgbaImage::new(1, 1).save(&pixel).unwrap();
    let simple = example("simple_surface");
    let bumped = example("bumped_specular");
    let mut cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["/nonexistent/m.json".into()], "cannot read"),
        (
            vec![simple.clone(), "--light-dir".into(), "0,0,0".into()],
            "zero vector",
        ),
        (
            vec![simple.clone(), "--light-dir".into(), "1,2".into()],
            "three numbers",
        ),
        (
            vec![simple.clone(), "--size".into(), "0".into()],
            "1..=8192",
        ),
    ];
    // Texture files are read once the adapter has compiled the material.
    let texture_cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                bumped.clone(),
                "--texture".into(),
                "_MainTex=/nonexistent/t.png".into(),
            ],
            "cannot read",
        ),
        (
            vec![
                bumped.clone(),
                "--texture".into(),
                format!("_MainTex={}", corrupt.display()),
            ],
            "not a readable PNG",
        ),
        (
            vec![
                bumped.clone(),
                "--texture".into(),
                format!("_Typo={}", pixel.display()),
            ],
            "the material has no property `_Typo` (its texture properties: _MainTex, _BumpMap, _GlossMap)",
        ),
        (
            vec![
                example("cubemap_fresnel"),
                "--cube".into(),
                "_Cube=a.png,b.png".into(),
            ],
            "six files",
        ),
    ];
    if gpu_test::available() {
        cases.extend(texture_cases);
    }
    for (args, says) in cases {
        let o = matgraph()
            .arg("render")
            .args(&args)
            .arg("-o")
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!Path::new(&out).exists(), "{args:?} wrote an image");
    }
}
