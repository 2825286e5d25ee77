//! Runs tint (the WGSL compiler of Dawn and Chrome) on generated WGSL, for the tests of every
//! crate that hold output to a browser's compiler (included with `#[path]`). tint must be on
//! PATH (it is on the project's machines); a missing tint fails, never skips.

use std::path::Path;

/// Compiles `wgsl` with tint in `dir`: Err with what tint printed when it rejects the module.
pub fn tint(dir: &Path, wgsl: &str) -> Result<(), String> {
    let file = dir.join("shader.wgsl");
    std::fs::write(&file, wgsl).expect("write");
    let out = std::process::Command::new("tint")
        .args(["--format", "wgsl"])
        .arg(&file)
        .arg("-o")
        .arg(dir.join("out.wgsl"))
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run `tint` ({e}): install Dawn's tint and put it on PATH")
        });
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ))
    }
}
