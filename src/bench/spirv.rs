//! Instruction counts of a shader stage, from the SPIR-V that naga writes for that entry point
//! alone, raw and weighted by a cost model of current GPUs (docs/performance.md).
//!
//! A single SPIR-V `Pow` hides its price: GPUs have no pow unit, they compute log2, a multiply
//! and exp2, and the transcendental unit runs at a quarter of the FMA rate on current NVIDIA,
//! AMD and Apple designs. The weights count scalar operations per component (GPUs are scalar
//! SIMT machines, so a vec3 add is three adds) in units of one FMA-rate operation.

use matgraph_codegen::Shader;
use std::collections::HashMap;

/// Counts for one stage.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct Counts {
    /// SPIR-V instructions run per invocation: the entry point's and, at each call, the
    /// callee's, less `OpFunction`, `OpFunctionParameter`, `OpFunctionEnd` and `OpLabel`
    /// (declarations, not work).
    pub instructions: u32,
    /// The weighted cost (`weight` per instruction; an f16 operation at half weight).
    pub weighted: f64,
    /// The part of `weighted` that f16 operations make (already at half weight).
    pub weighted_f16: f64,
}

/// The weight of an operation whose result is f16, against the same operation in f32: packed
/// math (two f16 lanes per 32-bit ALU lane, as on Apple, AMD RDNA and Mali GPUs and NVIDIA's
/// HFMA2) runs f16 at twice the f32 rate. An assumption of the cost model
/// (docs/performance.md): a GPU without packed f16 runs it at f32 cost.
pub const F16_WEIGHT: f64 = 0.5;

/// Counts for the vertex and fragment stage of `shader`.
pub fn stage_counts(shader: &Shader) -> Result<(Counts, Counts), String> {
    module_stage_counts(&shader.module, &shader.info)
}

/// Counts for the vertex and fragment stage of a validated module.
pub fn module_stage_counts(
    module: &naga::Module,
    info: &naga::valid::ModuleInfo,
) -> Result<(Counts, Counts), String> {
    let count = |stage, entry: &str| -> Result<Counts, String> {
        let pipeline = naga::back::spv::PipelineOptions {
            shader_stage: stage,
            entry_point: entry.into(),
        };
        let words = naga::back::spv::write_vec(
            module,
            info,
            &naga::back::spv::Options::default(),
            Some(&pipeline),
        )
        .map_err(|e| format!("naga could not write SPIR-V for `{entry}`: {e}"))?;
        Ok(count_words(&words))
    };
    Ok((
        count(naga::ShaderStage::Vertex, "vs_main")?,
        count(naga::ShaderStage::Fragment, "fs_main")?,
    ))
}

// The opcodes read (SPIR-V 1.x core and GLSL.std.450).
const OP_EXT_INST: u16 = 12;
const OP_ENTRY_POINT: u16 = 15;
const OP_FUNCTION_CALL: u16 = 57;
const OP_LOAD: u16 = 61;
const OP_TYPE_BOOL: u16 = 20;
const OP_TYPE_INT: u16 = 21;
const OP_TYPE_FLOAT: u16 = 22;
const OP_TYPE_VECTOR: u16 = 23;
const OP_TYPE_MATRIX: u16 = 24;
const OP_FUNCTION: u16 = 54;
const OP_FUNCTION_PARAMETER: u16 = 55;
const OP_FUNCTION_END: u16 = 56;
const OP_LABEL: u16 = 248;
const OP_DOT: u16 = 148;
const OP_FDIV: u16 = 136;
const OP_FMOD: u16 = 141;
const OP_FREM: u16 = 140;

/// Operations that move data or steer control and cost no ALU work once compiled (loads of
/// uniforms and varyings, composites, swizzles, calls the driver inlines, branches).
const FREE: &[u16] = &[
    59,  // OpVariable
    61,  // OpLoad
    62,  // OpStore
    65,  // OpAccessChain
    57,  // OpFunctionCall (the callee's body is counted at each call)
    79,  // OpVectorShuffle
    80,  // OpCompositeConstruct
    81,  // OpCompositeExtract
    83,  // OpCopyObject
    245, // OpPhi
    246, // OpLoopMerge
    247, // OpSelectionMerge
    249, // OpBranch
    253, // OpReturn
    254, // OpReturnValue
    1,   // OpUndef
];

/// The cost of a transcendental (exp2, log2, rsqrt, rcp, sin, cos) in FMA-rate operations.
pub const TRANSCENDENTAL: f64 = 4.0;

/// GLSL.std.450 instruction `op` on `n` components (`arg_n`: components of its first argument).
fn ext_weight(op: u32, n: f64, arg_n: f64) -> f64 {
    let t = TRANSCENDENTAL;
    match op {
        26 => n * (2.0 * t + 1.0),   // Pow = log2, mul, exp2
        29 | 30 | 32 => n * t,       // Exp2, Log2, InverseSqrt
        27 | 28 => n * (t + 1.0),    // Exp, Log: a scale and the base-2 op
        31 => n * (t + 1.0),         // Sqrt = x * rsqrt(x)
        13 | 14 => n * (t + 1.0),    // Sin, Cos: range reduction and the op
        15 => n * (2.0 * t + 1.0),   // Tan = sin / cos
        69 => 2.0 * arg_n + t,       // Normalize: dot, rsqrt, scale
        66 => arg_n + t + 1.0,       // Length: dot, sqrt
        67 => 2.0 * arg_n + t + 1.0, // Distance: subtract, dot, sqrt
        71 => 3.0 * arg_n,           // Reflect: dot, scale, subtract
        68 => 6.0,                   // Cross
        43..=46 => 2.0 * n,          // Clamp (min, max), Mix (sub, fma)
        49 => 6.0 * n,               // SmoothStep
        _ => n,
    }
}

/// Work per invocation of the entry point: each function's own instructions, plus its callees'
/// at every call (WGSL has no recursion and naga emits no loops for this code), so a helper
/// such as the guarded normalize counts as often as it runs.
fn count_words(words: &[u32]) -> Counts {
    let mut components: HashMap<u32, f64> = HashMap::new();
    // Types whose scalars are 16-bit floats.
    let mut half_types: std::collections::HashSet<u32> = std::collections::HashSet::new();
    let mut type_of: HashMap<u32, u32> = HashMap::new();
    // Per function id: its own counts and the functions it calls (once per call).
    let mut functions: HashMap<u32, (Counts, Vec<u32>)> = HashMap::new();
    let mut entry = None;
    let mut current: Option<u32> = None;
    let mut at = 5; // the header
    while at < words.len() {
        let len = (words[at] >> 16) as usize;
        let op = (words[at] & 0xffff) as u16;
        if len == 0 || at + len > words.len() {
            break;
        }
        let w = &words[at..at + len];
        at += len;
        match op {
            OP_ENTRY_POINT if len >= 3 => entry = Some(w[2]),
            OP_TYPE_BOOL | OP_TYPE_INT | OP_TYPE_FLOAT => {
                components.insert(w[1], 1.0);
                if op == OP_TYPE_FLOAT && w.get(2) == Some(&16) {
                    half_types.insert(w[1]);
                }
            }
            OP_TYPE_VECTOR | OP_TYPE_MATRIX => {
                let inner = components.get(&w[2]).copied().unwrap_or(1.0);
                components.insert(w[1], inner * w[3] as f64);
                if half_types.contains(&w[2]) {
                    half_types.insert(w[1]);
                }
            }
            OP_FUNCTION if len >= 3 => {
                current = Some(w[2]);
                functions.entry(w[2]).or_default();
            }
            OP_FUNCTION_END => current = None,
            _ => {}
        }
        let Some(f) = current else { continue };
        if matches!(op, OP_FUNCTION | OP_FUNCTION_PARAMETER | OP_LABEL) {
            if op == OP_FUNCTION_PARAMETER && len >= 3 {
                type_of.insert(w[2], w[1]);
            }
            continue;
        }
        let (counts, calls) = functions.entry(f).or_default();
        counts.instructions += 1;
        if op == OP_FUNCTION_CALL && len >= 4 {
            calls.push(w[3]);
        }
        if FREE.contains(&op) || len < 3 {
            if matches!(op, OP_LOAD | OP_FUNCTION_CALL) && len >= 3 {
                type_of.insert(w[2], w[1]);
            }
            continue;
        }
        // Every instruction left has a result type (w[1]) and a result id (w[2]).
        type_of.insert(w[2], w[1]);
        let n = components.get(&w[1]).copied().unwrap_or(1.0);
        let arg_n = |k: usize| {
            w.get(k)
                .and_then(|id| type_of.get(id))
                .and_then(|t| components.get(t))
                .copied()
                .unwrap_or(n)
        };
        let weight = match op {
            OP_EXT_INST if len >= 5 => ext_weight(w[4], n, arg_n(5)),
            OP_DOT => arg_n(3),
            OP_FDIV => n * (TRANSCENDENTAL + 1.0), // rcp and mul
            OP_FMOD | OP_FREM => n * (TRANSCENDENTAL + 3.0),
            _ => n,
        };
        if half_types.contains(&w[1]) {
            counts.weighted += F16_WEIGHT * weight;
            counts.weighted_f16 += F16_WEIGHT * weight;
        } else {
            counts.weighted += weight;
        }
    }
    // Totals by an explicit stack (call depth is small, but no recursion on input shape).
    let mut total = Counts::default();
    let mut stack: Vec<u32> = entry.into_iter().collect();
    let mut steps = 0usize;
    while let Some(f) = stack.pop() {
        steps += 1;
        if steps > 1_000_000 {
            break; // a call cycle, which valid SPIR-V for WGSL cannot have
        }
        if let Some((c, calls)) = functions.get(&f) {
            total.instructions += c.instructions;
            total.weighted += c.weighted;
            total.weighted_f16 += c.weighted_f16;
            stack.extend(calls.iter().copied());
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    fn counts(text: &str) -> (Counts, Counts) {
        let (module, info) = matgraph_codegen::validate(text, true).expect("valid WGSL");
        module_stage_counts(&module, &info).expect("SPIR-V")
    }

    const STAGE: &str = "@vertex fn vs_main(@location(0) p: vec4<f32>) -> @builtin(position) vec4<f32> { return p; }\n";

    /// A pow costs log2 + mul + exp2, the Schlick rational a division and three ALU ops: the
    /// weights see what the raw count cannot.
    #[test]
    fn pow_weighs_more_than_one_instruction() {
        let pow = counts(&format!(
            "{STAGE}@fragment fn fs_main(@location(0) x: f32) -> @location(0) vec4<f32> {{ return vec4<f32>(pow(x, 32.0)); }}"
        ))
        .1;
        let add = counts(&format!(
            "{STAGE}@fragment fn fs_main(@location(0) x: f32) -> @location(0) vec4<f32> {{ return vec4<f32>(x + 32.0); }}"
        ))
        .1;
        assert_eq!(pow.instructions, add.instructions);
        assert_eq!(pow.weighted - add.weighted, 2.0 * TRANSCENDENTAL);
    }

    #[test]
    fn vector_operations_count_per_component() {
        let v3 = counts(&format!(
            "{STAGE}@fragment fn fs_main(@location(0) x: vec3<f32>) -> @location(0) vec4<f32> {{ return vec4<f32>(x * x, 1.0); }}"
        ))
        .1;
        let v1 = counts(&format!(
            "{STAGE}@fragment fn fs_main(@location(0) x: f32) -> @location(0) vec4<f32> {{ return vec4<f32>(x * x); }}"
        ))
        .1;
        assert_eq!(v3.weighted - v1.weighted, 2.0);
    }

    /// The normal-mapped Blinn-Phong in auto precision with f16 runs a measurable share of its
    /// fragment stage's weighted cost in f16 (conversions included, at their result's weight).
    #[test]
    fn auto_precision_runs_part_of_the_seed_material_in_f16() {
        let text = include_str!("../../examples/bumped_specular.json");
        let options = matgraph_codegen::Options {
            shader_f16: true,
            precision: matgraph_codegen::Precision::Auto,
            ..Default::default()
        };
        let (result, diags) = matgraph_codegen::build(text, &options);
        let (_, shader) = result.unwrap_or_else(|| panic!("{diags:?}"));
        let (_, fs) = stage_counts(&shader).expect("counts");
        let share = fs.weighted_f16 / fs.weighted;
        let (declared, _) = matgraph_codegen::build(text, &Default::default());
        let (_, f32s) = stage_counts(&declared.expect("builds").1).expect("counts");
        eprintln!(
            "bumped_specular, auto + f16: {fs:?}, {:.1}% in f16; declared: {f32s:?}",
            100.0 * share
        );
        assert!(share >= 0.02, "{fs:?}");
    }

    /// An f16 operation weighs half an f32 one (packed math), and is counted as f16.
    #[test]
    fn f16_operations_weigh_half() {
        let (_, f32s) = counts(&format!(
            "{STAGE}@fragment fn fs_main(@location(0) x: vec4<f32>) -> @location(0) vec4<f32> {{ return x * x * x; }}"
        ));
        let (_, f16s) = counts(&format!(
            "enable f16;\n{STAGE}@fragment fn fs_main(@location(0) x: vec4<f32>) -> @location(0) vec4<f32> {{ let h = vec4<f16>(x); return vec4<f32>(h * h * h); }}"
        ));
        // Two vec4 products: 8 in f32; in f16 4, plus the narrowing conversion (an f16 result,
        // 2) and the widening one (an f32 result, 4).
        assert_eq!((f32s.weighted, f32s.weighted_f16), (8.0, 0.0));
        assert_eq!((f16s.weighted, f16s.weighted_f16), (10.0, 6.0));
    }
}
