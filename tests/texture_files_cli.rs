//! Texture defaults that name image files (spec section 4): `check` and `build` warn (W0301)
//! when a file cannot be opened and the layout report carries the paths; `render` (here the CPU
//! reference, which needs no GPU) and `test` load them, relative to the material file, and a
//! file that cannot be loaded is an error in the material (E0301, exit status 1).

use std::io::Write;
use std::path::Path;
use std::process::{Command, Output, Stdio};

fn matgraph() -> Command {
    Command::new(env!("CARGO_BIN_EXE_matgraph"))
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A solid-colour PNG.
fn solid_png(path: &Path, rgba: [u8; 4]) {
    image::RgbaImage::from_pixel(4, 4, image::Rgba(rgba))
        .save(path)
        .expect("write PNG");
}

/// An unlit material showing `_MainTex` with the given default, with one test expecting
/// `expect` as its colour.
fn material(default: &str, expect: [f64; 4]) -> String {
    format!(
        r#"{{
  "matgraph": 1,
  "properties": {{
    "_MainTex": {{ "type": "texture2d", "default": {default} }}
  }},
  "nodes": {{
    "tex": {{ "op": "texture_sample", "in": {{ "texture": "@_MainTex" }} }},
    "out": {{ "op": "surface_output", "lighting": "unlit", "in": {{ "albedo": "tex.rgb" }} }}
  }},
  "tests": [ {{ "name": "the texture's colour", "inputs": {{ "uv": [0.5, 0.5] }},
               "expect": {expect:?}, "tolerance": 0.002 }} ]
}}
"#
    )
}

/// The centre pixel of a PNG file.
fn centre(path: &Path) -> [u8; 4] {
    let img = image::open(path).expect("PNG").into_rgba8();
    img.get_pixel(img.width() / 2, img.height() / 2).0
}

#[test]
fn check_warns_at_the_default_and_still_succeeds() {
    let dir = tempfile::tempdir().unwrap();
    let mat = dir.path().join("mat.json");
    std::fs::write(&mat, material(r#""tex/missing.png""#, [1.0; 4])).unwrap();
    let o = matgraph().arg("check").arg(&mat).output().unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("warning[W0301]"), "{err}");
    assert!(
        err.contains("tex/missing.png") && err.contains("_MainTex"),
        "{err}"
    );
    assert!(
        err.contains("mat.json:4:"),
        "located on the property's line: {err}"
    );

    // JSON: the pointer of the default.
    let o = matgraph()
        .arg("check")
        .arg(&mat)
        .args(["--format", "json"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let d = &v[0];
    assert_eq!(d["code"], "W0301", "{v}");
    assert_eq!(d["pointer"], "/properties/_MainTex/default", "{v}");
    assert_eq!(d["severity"], "warning", "{v}");

    // The file present (not even a PNG: check does not decode): no warning.
    std::fs::create_dir(dir.path().join("tex")).unwrap();
    std::fs::write(dir.path().join("tex/missing.png"), b"not a png").unwrap();
    let o = matgraph().arg("check").arg(&mat).output().unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert!(!stderr(&o).contains("W0301"), "{}", stderr(&o));
}

#[test]
fn the_layout_report_carries_the_paths() {
    let dir = tempfile::tempdir().unwrap();
    let mat = dir.path().join("mat.json");
    let faces = ["px", "nx", "py", "ny", "pz", "nz"].map(|f| format!("\"sky/{f}.png\""));
    let text = format!(
        r#"{{ "matgraph": 1,
  "properties": {{
    "_MainTex": {{ "type": "texture2d", "default": "a/b.png" }},
    "_Cube": {{ "type": "texturecube", "default": [{}] }},
    "_Bump": {{ "type": "texture2d", "default": "bump" }}
  }},
  "nodes": {{
    "tex": {{ "op": "texture_sample", "in": {{ "texture": "@_MainTex" }} }},
    "bump": {{ "op": "texture_sample", "in": {{ "texture": "@_Bump" }} }},
    "env": {{ "op": "cube_sample", "in": {{ "texture": "@_Cube", "dir": "bump.xyz" }} }},
    "sum": {{ "op": "add", "in": {{ "a": "tex.rgb", "b": "env.rgb" }} }},
    "out": {{ "op": "surface_output", "lighting": "unlit", "in": {{ "albedo": "sum" }} }}
  }} }}"#,
        faces.join(", ")
    );
    std::fs::write(&mat, text).unwrap();
    let layout = dir.path().join("layout.json");
    let o = matgraph()
        .arg("build")
        .arg(&mat)
        .arg("-o")
        .arg(dir.path().join("out.wgsl"))
        .arg("--layout")
        .arg(&layout)
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    // Seven missing files: seven warnings, each at its own pointer.
    assert_eq!(err.matches("warning[W0301]").count(), 7, "{err}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&layout).unwrap()).unwrap();
    let tex = |name: &str| {
        v["textures"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["property"] == name)
            .unwrap_or_else(|| panic!("no {name} in {v}"))
            .clone()
    };
    assert_eq!(tex("_MainTex")["default"], "a/b.png");
    assert_eq!(
        tex("_Cube")["default"],
        serde_json::json!([
            "sky/px.png",
            "sky/nx.png",
            "sky/py.png",
            "sky/ny.png",
            "sky/pz.png",
            "sky/nz.png"
        ])
    );
    assert_eq!(tex("_Bump")["default"], "bump");
}

#[test]
fn render_loads_the_default_relative_to_the_material_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("mats/tex")).unwrap();
    solid_png(&dir.path().join("mats/tex/red.png"), [255, 0, 0, 255]);
    let mat = dir.path().join("mats/mat.json");
    std::fs::write(&mat, material(r#""tex/red.png""#, [1.0, 0.0, 0.0, 1.0])).unwrap();
    let out = dir.path().join("out.png");
    // Run from another directory: the path is relative to the material, not to the cwd.
    let o = matgraph()
        .current_dir(std::env::temp_dir())
        .arg("render")
        .arg(&mat)
        .arg("-o")
        .arg(&out)
        .args(["--reference", "--size", "16"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(centre(&out), [255, 0, 0, 255]);

    // --texture overrides the default.
    solid_png(&dir.path().join("green.png"), [0, 255, 0, 255]);
    let o = matgraph()
        .arg("render")
        .arg(&mat)
        .arg("-o")
        .arg(&out)
        .args(["--reference", "--size", "16", "--texture"])
        .arg(format!(
            "_MainTex={}",
            dir.path().join("green.png").display()
        ))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(centre(&out), [0, 255, 0, 255]);
}

#[test]
fn render_from_stdin_resolves_against_the_current_directory() {
    let dir = tempfile::tempdir().unwrap();
    solid_png(&dir.path().join("blue.png"), [0, 0, 255, 255]);
    let out = dir.path().join("out.png");
    let mut child = matgraph()
        .current_dir(dir.path())
        .args([
            "render",
            "-",
            "-o",
            "out.png",
            "--reference",
            "--size",
            "16",
        ])
        .stdin(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(material(r#""blue.png""#, [0.0, 0.0, 1.0, 1.0]).as_bytes())
        .unwrap();
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(centre(&out), [0, 0, 255, 255]);
}

#[test]
fn a_default_that_cannot_be_loaded_is_a_located_error() {
    let dir = tempfile::tempdir().unwrap();
    let mat = dir.path().join("mat.json");
    let out = dir.path().join("out.png");
    std::fs::write(&out, b"old").unwrap();
    for (file, contents, says) in [
        ("missing.png", None, "cannot read"),
        ("broken.png", Some(&b"not a png"[..]), "not a readable PNG"),
    ] {
        if let Some(c) = contents {
            std::fs::write(dir.path().join(file), c).unwrap();
        }
        std::fs::write(&mat, material(&format!("\"{file}\""), [1.0; 4])).unwrap();
        let o = matgraph()
            .arg("render")
            .arg(&mat)
            .arg("-o")
            .arg(&out)
            .args(["--reference", "--size", "16"])
            .output()
            .unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{file}: {err}");
        assert!(err.contains("error[E0301]"), "{err}");
        assert!(
            err.contains("_MainTex") && err.contains(file) && err.contains(says),
            "{err}"
        );
        assert!(err.contains("mat.json:4:"), "{err}");
        assert_eq!(std::fs::read(&out).unwrap(), b"old", "output left alone");

        // `test` needs the pixels too.
        let o = matgraph()
            .arg("test")
            .arg(&mat)
            .arg("--reference")
            .output()
            .unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.contains("error[E0301]") && err.contains(file), "{err}");
    }
}

#[test]
fn test_runs_on_the_default_texture() {
    let dir = tempfile::tempdir().unwrap();
    solid_png(&dir.path().join("red.png"), [255, 0, 0, 255]);
    let mat = dir.path().join("mat.json");
    // Expects red: passes only when the file is loaded (the fallback is white).
    std::fs::write(&mat, material(r#""red.png""#, [1.0, 0.0, 0.0, 1.0])).unwrap();
    let o = matgraph()
        .arg("test")
        .arg(&mat)
        .arg("--reference")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{text}{}", stderr(&o));
    assert!(text.contains("1 of 1 passed"), "{text}");
    // And white does not pass as red.
    std::fs::write(&mat, material(r#""white""#, [1.0, 0.0, 0.0, 1.0])).unwrap();
    let o = matgraph()
        .arg("test")
        .arg(&mat)
        .arg("--reference")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
}
