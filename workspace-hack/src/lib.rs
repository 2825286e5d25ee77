//! No code: the dependencies in `Cargo.toml` unify features across the workspace, so that wgpu,
//! naga and egui are compiled once per profile whichever packages a command builds.
