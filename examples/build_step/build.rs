//! Compiles `materials/*.json` into `$OUT_DIR` (WGSL, layout report, typed uniforms), failing
//! the build with matgraph's diagnostics when a material is broken.

fn main() -> Result<(), matgraph_codegen::build::BuildError> {
    matgraph_codegen::build::compile_dir("materials")?;

    // For this crate's tests only: every material in the repository's examples/, so that the
    // generated uniform structs can be checked against matgraph's packing for all of them.
    let examples = std::path::Path::new("../../examples");
    let out = std::path::PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR"));
    let summary = matgraph_codegen::build::compile_dir_to(examples, out.join("examples"))?;
    for path in &summary.rerun_if_changed {
        println!("cargo:rerun-if-changed={}", path.display());
    }
    Ok(())
}
