// Empty: the build-dependencies only unify features (see Cargo.toml). Rerun for nothing else,
// so that editing units.py beside it recompiles nothing.
fn main() {
    println!("cargo:rerun-if-changed=build.rs");
}
