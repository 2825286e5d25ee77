//! The fragment stage as a driver sees it: naga's SPIR-V of the whole module through
//! `spirv-opt -O` (Debian's spirv-tools; everything inlined into the entry point), then the
//! entry point's instructions counted. The count is the one of `shared/tools/spvcount.py`, by
//! which the shader-cost goal (docs/performance.md) is checked:
//! - `total`: every instruction in the entry function but `OpFunction`, `OpFunctionEnd`,
//!   `OpLabel`, `OpFunctionParameter`, `OpLine`, `OpNoLine` and `OpNop`;
//! - `alu`: `total` less loads, stores, access chains, composites, shuffles, copies, branches
//!   and merges; a GLSL.std.450 instruction counts as the operations a driver expands it to
//!   (`Normalize` 3, `Pow` 3, ...), a vector operation once.
//!
//! Included by `tests/shader_cost.rs` too (`#[path]`), so the goal is a test.

use std::io::Write;
use std::process::{Command, Stdio};

/// The instructions of one entry point after `spirv-opt -O`.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct OptCounts {
    pub total: u32,
    pub alu: u32,
}

/// Whether `spirv-opt` can be run here.
pub fn available() -> bool {
    Command::new("spirv-opt")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// SPIR-V words of every entry point of `module`, as naga writes them.
pub fn module_words(
    module: &naga::Module,
    info: &naga::valid::ModuleInfo,
) -> Result<Vec<u32>, String> {
    naga::back::spv::write_vec(module, info, &naga::back::spv::Options::default(), None)
        .map_err(|e| format!("naga could not write SPIR-V: {e}"))
}

/// `words` through `spirv-opt -O`.
pub fn optimize(words: &[u32]) -> Result<Vec<u32>, String> {
    let dir = std::env::temp_dir().join(format!(
        "matgraph-spirv-opt-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot make `{}`: {e}", dir.display()))?;
    let (input, output) = (dir.join("in.spv"), dir.join("out.spv"));
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    std::fs::File::create(&input)
        .and_then(|mut f| f.write_all(&bytes))
        .map_err(|e| format!("cannot write `{}`: {e}", input.display()))?;
    let run = Command::new("spirv-opt")
        .arg("-O")
        .arg(&input)
        .arg("-o")
        .arg(&output)
        .output()
        .map_err(|e| format!("cannot run spirv-opt (apt-get install spirv-tools): {e}"))?;
    let result = if run.status.success() {
        std::fs::read(&output)
            .map_err(|e| format!("cannot read `{}`: {e}", output.display()))
            .map(|b| {
                b.chunks_exact(4)
                    .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                    .collect()
            })
    } else {
        Err(format!(
            "spirv-opt -O failed: {}",
            String::from_utf8_lossy(&run.stderr).trim()
        ))
    };
    let _ = std::fs::remove_dir_all(&dir);
    result
}

const OP_NOP: u16 = 0;
const OP_UNDEF: u16 = 1;
const OP_LINE: u16 = 8;
const OP_EXT_INST: u16 = 12;
const OP_ENTRY_POINT: u16 = 15;
const OP_FUNCTION: u16 = 54;
const OP_FUNCTION_PARAMETER: u16 = 55;
const OP_FUNCTION_END: u16 = 56;
const OP_LABEL: u16 = 248;
const OP_NO_LINE: u16 = 317;

/// What moves data or steers control (spvcount.py's `free`).
const FREE: &[u16] = &[
    61,  // OpLoad
    62,  // OpStore
    65,  // OpAccessChain
    66,  // OpInBoundsAccessChain
    81,  // OpCompositeExtract
    80,  // OpCompositeConstruct
    82,  // OpCompositeInsert
    79,  // OpVectorShuffle
    83,  // OpCopyObject
    249, // OpBranch
    250, // OpBranchConditional
    247, // OpSelectionMerge
    246, // OpLoopMerge
    253, // OpReturn
    254, // OpReturnValue
    59,  // OpVariable
    245, // OpPhi
    OP_UNDEF,
];

/// GLSL.std.450 instructions by number, and the operations a driver expands each to; the
/// others count 1.
const EXPAND: &[(u32, u32)] = &[
    (69, 3), // Normalize
    (66, 2), // Length
    (67, 3), // Distance
    (71, 3), // Reflect
    (72, 8), // Refract
    (70, 3), // FaceForward
    (68, 2), // Cross
    (26, 3), // Pow
    (49, 4), // SmoothStep
    (46, 2), // FMix
    (43, 2), // FClamp
    (27, 2), // Exp
    (28, 2), // Log
];

/// The counts of entry point `entry` in SPIR-V `words` (after optimisation: a callee's body
/// is not followed).
pub fn count_entry(words: &[u32], entry: &str) -> Result<OptCounts, String> {
    let insts = instructions(words)?;
    let function = insts
        .iter()
        .find_map(|(op, operands)| {
            (*op == OP_ENTRY_POINT && operands.len() >= 3 && string_at(&operands[2..]) == entry)
                .then(|| operands[1])
        })
        .ok_or_else(|| format!("no entry point `{entry}`"))?;
    let mut counts = OptCounts::default();
    let mut inside = false;
    for (op, operands) in &insts {
        match *op {
            OP_FUNCTION if operands.get(1) == Some(&function) => inside = true,
            OP_FUNCTION_END if inside => return Ok(counts),
            _ if !inside => {}
            OP_FUNCTION | OP_LABEL | OP_FUNCTION_PARAMETER | OP_LINE | OP_NO_LINE | OP_NOP => {}
            OP_EXT_INST => {
                counts.total += 1;
                let number = operands.get(3).copied().unwrap_or(0);
                counts.alu += EXPAND
                    .iter()
                    .find(|(n, _)| *n == number)
                    .map_or(1, |(_, k)| *k);
            }
            op => {
                counts.total += 1;
                if !FREE.contains(&op) {
                    counts.alu += 1;
                }
            }
        }
    }
    Err(format!("entry point `{entry}` has no body"))
}

/// The fragment entry point `fs_main` of a validated module, after `spirv-opt -O`.
pub fn fragment_counts(
    module: &naga::Module,
    info: &naga::valid::ModuleInfo,
) -> Result<OptCounts, String> {
    let words = optimize(&module_words(module, info)?)?;
    count_entry(&words, "fs_main")
}

/// (opcode, operands) of each instruction after the five-word header.
fn instructions(words: &[u32]) -> Result<Vec<(u16, &[u32])>, String> {
    if words.len() < 5 || words[0] != 0x0723_0203 {
        return Err("not a SPIR-V module".into());
    }
    let mut out = Vec::new();
    let mut at = 5;
    while at < words.len() {
        let (count, op) = ((words[at] >> 16) as usize, (words[at] & 0xffff) as u16);
        if count == 0 || at + count > words.len() {
            return Err(format!("a malformed instruction at word {at}"));
        }
        out.push((op, &words[at + 1..at + count]));
        at += count;
    }
    Ok(out)
}

/// A SPIR-V literal string (UTF-8, nul-terminated, packed little-endian into words).
fn string_at(words: &[u32]) -> String {
    let bytes: Vec<u8> = words
        .iter()
        .flat_map(|w| w.to_le_bytes())
        .take_while(|b| *b != 0)
        .collect();
    String::from_utf8_lossy(&bytes).into_owned()
}
