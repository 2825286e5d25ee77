//! Other shading languages through naga's backends (`--target`).

use crate::Shader;
use naga::back;

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Target {
    Wgsl,
    Spirv,
    Glsl,
    Hlsl,
    Msl,
}

impl Target {
    pub const NAMES: &'static [&'static str] = &["wgsl", "spirv", "glsl", "hlsl", "msl"];

    pub fn parse(s: &str) -> Option<Target> {
        Some(match s {
            "wgsl" => Target::Wgsl,
            "spirv" => Target::Spirv,
            "glsl" => Target::Glsl,
            "hlsl" => Target::Hlsl,
            "msl" => Target::Msl,
            _ => return None,
        })
    }
}

/// GLSL holds one stage per file.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Stage {
    Vertex,
    Fragment,
}

/// Why a target could not be written.
#[derive(Clone, Debug, PartialEq)]
pub enum TargetError {
    /// The target cannot express this shader as built (a usage problem, not a bug).
    Unsupported(String),
    /// naga's backend failed on a validated module: a matgraph or naga bug.
    Backend(String),
}

impl std::fmt::Display for TargetError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TargetError::Unsupported(m) | TargetError::Backend(m) => f.write_str(m),
        }
    }
}

/// The shader in `target`'s form: text, or SPIR-V words as little-endian bytes.
pub fn write(shader: &Shader, target: Target, glsl_stage: Stage) -> Result<Vec<u8>, TargetError> {
    if target == Target::Glsl && shader.interface.uses_f16 {
        return Err(TargetError::Unsupported(
            "naga's GLSL backend has no 16-bit floats: build the GLSL without --f16 (half and fixed then become float)".into(),
        ));
    }
    write_backend(shader, target, glsl_stage).map_err(TargetError::Backend)
}

fn write_backend(shader: &Shader, target: Target, glsl_stage: Stage) -> Result<Vec<u8>, String> {
    let (m, info) = (&shader.module, &shader.info);
    match target {
        Target::Wgsl => Ok(shader.wgsl.clone().into_bytes()),
        Target::Spirv => {
            let words = back::spv::write_vec(m, info, &back::spv::Options::default(), None)
                .map_err(|e| e.to_string())?;
            Ok(words.iter().flat_map(|w| w.to_le_bytes()).collect())
        }
        Target::Glsl => {
            let options = back::glsl::Options {
                version: back::glsl::Version::new_gles(310),
                ..Default::default()
            };
            let (stage, entry) = match glsl_stage {
                Stage::Vertex => (naga::ShaderStage::Vertex, "vs_main"),
                Stage::Fragment => (naga::ShaderStage::Fragment, "fs_main"),
            };
            let pipeline = back::glsl::PipelineOptions {
                shader_stage: stage,
                entry_point: entry.into(),
                multiview: None,
            };
            let mut out = String::new();
            let mut w = back::glsl::Writer::new(
                &mut out,
                m,
                info,
                &options,
                &pipeline,
                naga::proc::BoundsCheckPolicies::default(),
            )
            .map_err(|e| e.to_string())?;
            w.write().map_err(|e| e.to_string())?;
            Ok(out.into_bytes())
        }
        Target::Hlsl => {
            let options = back::hlsl::Options::default();
            let pipeline = back::hlsl::PipelineOptions::default();
            let mut out = String::new();
            let mut w = back::hlsl::Writer::new(&mut out, &options, &pipeline);
            w.write(m, info, None).map_err(|e| e.to_string())?;
            Ok(out.into_bytes())
        }
        Target::Msl => {
            let options = back::msl::Options::default();
            let pipeline = back::msl::PipelineOptions::default();
            let (out, _) =
                back::msl::write_string(m, info, &options, &pipeline).map_err(|e| e.to_string())?;
            Ok(out.into_bytes())
        }
    }
}
