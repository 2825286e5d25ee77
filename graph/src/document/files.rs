//! Image files named by texture defaults (spec section 4): a `texture2d` default may be a PNG
//! path, a `texturecube` default six, relative to the material file.
//!
//! `build` and `check` do not need the pixels: [`check_texture_files`] only opens each file and
//! warns (W0301) when it cannot. The renderers decode them (`matgraph-preview`,
//! `Textures::load_defaults`), and there a file that cannot be read or decoded is an error
//! (E0301). Both are located at the property's default (`/properties/NAME/default`, or
//! `/properties/NAME/default/I` for cube face I).

use crate::diag::{Diagnostic, Diagnostics, codes};
use crate::format::{PropertyDecl, PropertyType};
use std::path::{Path, PathBuf};

/// Where a default's path points: `file` relative to `base` (the material file's directory; the
/// current directory for standard input), or `file` itself when it is absolute.
pub fn resolve(base: &Path, file: &str) -> PathBuf {
    base.join(file)
}

/// The directory that a material file's relative texture paths start from: the file's parent,
/// or the current directory (`.`) for standard input (`-`) and for a bare file name.
pub fn base_dir(material_file: &str) -> PathBuf {
    if material_file == "-" {
        return PathBuf::from(".");
    }
    match Path::new(material_file).parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// The JSON pointer of file `index` of a file default.
pub fn file_pointer(p: &PropertyDecl, index: usize) -> String {
    match p.ty {
        PropertyType::TextureCube => format!("{}/default/{index}", p.pointer()),
        _ => format!("{}/default", p.pointer()),
    }
}

/// One warning (W0301) for each file a texture default names that cannot be opened. The
/// diagnostics have pointers but no spans: `Diagnostics::locate` with the material's spans.
pub fn check_texture_files(properties: &[PropertyDecl], base: &Path) -> Diagnostics {
    let mut diags = Diagnostics::default();
    for p in properties {
        for (i, f) in p.texture_files.iter().enumerate() {
            let path = resolve(base, f);
            if let Err(e) = std::fs::File::open(&path) {
                let why = match e.kind() {
                    std::io::ErrorKind::NotFound => "no such file".to_owned(),
                    std::io::ErrorKind::PermissionDenied => "permission denied".to_owned(),
                    _ => e.to_string(),
                };
                diags.push(
                    Diagnostic::warning(
                        codes::TEXTURE_FILE,
                        format!(
                            "the default of `{}` names `{f}`, which cannot be opened ({why})",
                            p.name
                        ),
                    )
                    .at(file_pointer(p, i))
                    .note(format!(
                        "looked for `{}`; paths are relative to the material file. `render` and \
                         `test` need the image and fail without it",
                        path.display()
                    )),
                );
            }
        }
    }
    diags
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_dirs() {
        assert_eq!(base_dir("-"), PathBuf::from("."));
        assert_eq!(base_dir("mat.json"), PathBuf::from("."));
        assert_eq!(base_dir("examples/mat.json"), PathBuf::from("examples"));
        assert_eq!(
            resolve(Path::new("examples"), "textures/a.png"),
            PathBuf::from("examples/textures/a.png")
        );
    }

    #[test]
    fn missing_files_warn_at_their_default() {
        let text = r#"{ "matgraph": 1, "properties": {
            "_A": { "type": "texture2d", "default": "no_such_file.png" },
            "_C": { "type": "texturecube", "default": ["a.png", "a.png", "nope.png", "a.png", "a.png", "a.png"] },
            "_B": { "type": "texture2d", "default": "a.png" },
            "_D": { "type": "texture2d", "default": "sub/a.png" } },
          "nodes": { "out": { "op": "surface_output" } } }"#;
        let (doc, diags) = crate::format::parse(text);
        assert!(!diags.has_errors(), "{diags:?}");
        let doc = doc.expect("parses");
        // Existing files, not images: check_texture_files only opens them.
        let dir = std::env::temp_dir().join(format!("matgraph-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        std::fs::write(dir.join("a.png"), b"not decoded").expect("temp file");
        let w = check_texture_files(&doc.properties, &dir);
        let mut got: Vec<(&str, &str)> = w
            .iter()
            .map(|d| (d.code.as_str(), d.pointer.as_str()))
            .collect();
        got.sort();
        assert_eq!(
            got,
            vec![
                ("W0301", "/properties/_A/default"),
                ("W0301", "/properties/_C/default/2"),
                ("W0301", "/properties/_D/default"),
            ]
        );
        let _ = std::fs::remove_dir_all(&dir);
        assert!(w.iter().all(|d| !d.is_error()));
        assert!(w.0[0].message.contains("no_such_file.png") && w.0[0].message.contains("_A"));
    }
}
