//! The sample textures in `examples/textures/` are what `examples/textures/generate.rs` makes:
//! the committed PNGs cannot drift from their generator. `MATGRAPH_BLESS=1` rewrites them.

#[path = "../examples/textures/generate.rs"]
mod generate;

use std::collections::BTreeSet;
use std::path::PathBuf;

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join("textures")
}

#[test]
fn committed_textures_are_what_the_generator_makes() {
    let images = generate::all();
    let bless = std::env::var_os("MATGRAPH_BLESS").is_some_and(|v| v == "1");
    let mut stale = Vec::new();
    for (name, img) in &images {
        let path = dir().join(name);
        if bless {
            img.save(&path)
                .unwrap_or_else(|e| panic!("write {}: {e}", path.display()));
            continue;
        }
        match image::open(&path) {
            Ok(have) => {
                let have = have.into_rgba8();
                if have.dimensions() != img.dimensions() || have.as_raw() != img.as_raw() {
                    stale.push(format!("{name} differs from the generator's image"));
                }
            }
            Err(e) => stale.push(format!("{name}: {e}")),
        }
    }
    assert!(
        stale.is_empty(),
        "{}\nregenerate: MATGRAPH_BLESS=1 cargo test -p matgraph --test textures",
        stale.join("\n")
    );
    // No stray PNGs that the generator does not make.
    let made: BTreeSet<String> = images.iter().map(|(n, _)| (*n).to_owned()).collect();
    let on_disk: BTreeSet<String> = std::fs::read_dir(dir())
        .expect("examples/textures")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".png"))
        .collect();
    assert_eq!(
        on_disk, made,
        "examples/textures/*.png and generate::all() differ"
    );
}

#[test]
fn sample_textures_stay_small() {
    let total: u64 = std::fs::read_dir(dir())
        .expect("examples/textures")
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".png"))
        .map(|e| e.metadata().map(|m| m.len()).unwrap_or(0))
        .sum();
    assert!(
        total < 512 * 1024,
        "examples/textures holds {total} bytes of PNG"
    );
}

/// The three normal-map encodings hold the same normal, and a flat texel is (0, 0, 1).
#[test]
fn normal_encodings_agree() {
    let images = generate::all();
    let get = |n: &str| {
        images
            .iter()
            .find(|(name, _)| *name == n)
            .map(|(_, i)| i.clone())
            .unwrap_or_else(|| panic!("no {n}"))
    };
    let (rgb, ag, rg) = (
        get("bricks_normal_rgb.png"),
        get("bricks_normal_ag.png"),
        get("bricks_normal_rg.png"),
    );
    let mut bumpy = 0;
    for ((a, b), c) in rgb.pixels().zip(ag.pixels()).zip(rg.pixels()) {
        assert_eq!(
            (a[0], a[1]),
            (b[3], b[1]),
            "ag holds x in alpha, y in green"
        );
        assert_eq!((a[0], a[1]), (c[0], c[1]), "rg holds x in red, y in green");
        let n = [a[0], a[1], a[2]].map(|x| x as f64 / 255.0 * 2.0 - 1.0);
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        assert!((len - 1.0).abs() < 0.02, "unit normals: {n:?}");
        assert!(n[2] > 0.0, "normals point out of the surface");
        if n[2] < 0.9 {
            bumpy += 1;
        }
    }
    // Brick edges tilt the normal: a real share of the texels is not flat.
    assert!(
        bumpy > (rgb.width() * rgb.height()) as usize / 10,
        "{bumpy} tilted texels"
    );
}
