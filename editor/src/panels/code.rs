//! The code panel: the generated WGSL, and on request SPIR-V (a listing of its instructions),
//! GLSL, HLSL or MSL from naga's backends (`codegen::targets`). The lines generated for the
//! selected nodes are highlighted, and clicking a line selects its node.
//!
//! Lines trace to nodes by name: every generated local is `n_<node>_<port or k>`
//! (`codegen::names::local`), possibly behind a stage prefix in a split stage (`fs_n_...`), and
//! naga's backends keep those names. A line belongs to the node whose local it declares or
//! assigns ([`line_nodes`]); node ids may hold underscores, so the longest id that fits wins.

use crate::compile::Good;
use eframe::egui;
use matgraph_codegen::targets::{self, Stage, Target};

/// What the panel can show.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum View {
    Wgsl,
    Spirv,
    GlslVertex,
    GlslFragment,
    Hlsl,
    Msl,
}

impl View {
    pub const ALL: [View; 6] = [
        View::Wgsl,
        View::Spirv,
        View::GlslVertex,
        View::GlslFragment,
        View::Hlsl,
        View::Msl,
    ];

    pub fn name(self) -> &'static str {
        match self {
            View::Wgsl => "WGSL",
            View::Spirv => "SPIR-V",
            View::GlslVertex => "GLSL (vertex)",
            View::GlslFragment => "GLSL (fragment)",
            View::Hlsl => "HLSL",
            View::Msl => "MSL",
        }
    }
}

/// The text shown for (revision, view): its lines, and each line's node.
type Shown = (u64, View, Vec<String>, Vec<Option<String>>);

pub struct Code {
    pub view: View,
    cache: Option<Shown>,
}

impl Default for Code {
    fn default() -> Self {
        Code {
            view: View::Wgsl,
            cache: None,
        }
    }
}

impl Code {
    /// The text of the current view, one entry per line, with the node of each line.
    pub fn lines(&mut self, good: &Good) -> (&[String], &[Option<String>]) {
        let fresh = self
            .cache
            .as_ref()
            .is_some_and(|(r, v, ..)| *r == good.revision && *v == self.view);
        if !fresh {
            let text = render(good, self.view);
            let lines: Vec<String> = text.lines().map(str::to_owned).collect();
            let nodes = line_nodes(&lines, &good.material.module().nodes);
            self.cache = Some((good.revision, self.view, lines, nodes));
        }
        let (.., lines, nodes) = self.cache.as_ref().expect("filled above");
        (lines, nodes)
    }

    /// The panel. Returns the node of a clicked line (to select on the canvas).
    pub fn show(
        &mut self,
        ui: &mut egui::Ui,
        good: Option<&Good>,
        selected: &[String],
    ) -> Option<String> {
        ui.horizontal(|ui| {
            ui.heading("Code");
            egui::ComboBox::from_id_salt("code view")
                .selected_text(self.view.name())
                .show_ui(ui, |ui| {
                    for v in View::ALL {
                        ui.selectable_value(&mut self.view, v, v.name());
                    }
                });
        });
        let Some(good) = good else {
            ui.label("no compiled material yet");
            return None;
        };
        let highlight = ui.visuals().selection.bg_fill;
        let (lines, nodes) = self.lines(good);
        let mut clicked = None;
        let row_height = ui.text_style_height(&egui::TextStyle::Monospace);
        // The first highlighted line is scrolled to when the selection changes.
        let first_selected = nodes
            .iter()
            .position(|n| n.as_ref().is_some_and(|n| selected.contains(n)));
        let id = ui.id().with("code scrolled to");
        let last: Option<Vec<String>> = ui.data(|d| d.get_temp(id));
        let scroll_to = (last.as_deref() != Some(selected))
            .then_some(first_selected)
            .flatten();
        ui.data_mut(|d| d.insert_temp(id, selected.to_vec()));
        let mut area = egui::ScrollArea::both()
            .id_salt("code")
            .auto_shrink([false, false]);
        if let Some(i) = scroll_to {
            area = area.vertical_scroll_offset(
                (i as f32 - 3.0).max(0.0) * (row_height + ui.spacing().item_spacing.y),
            );
        }
        area.show_rows(ui, row_height, lines.len(), |ui, range| {
            for i in range {
                let node = &nodes[i];
                let lit = node.as_ref().is_some_and(|n| selected.contains(n));
                let mut text = egui::RichText::new(&lines[i]).monospace();
                if lit {
                    text = text.background_color(highlight);
                }
                let mut label = egui::Label::new(text).extend();
                if node.is_some() {
                    label = label.sense(egui::Sense::click());
                }
                let r = ui.add(label);
                if let Some(n) = node {
                    let r =
                        r.on_hover_text(format!("generated for node `{n}`: click to select it"));
                    if r.clicked() {
                        clicked = Some(n.clone());
                    }
                }
            }
        });
        clicked
    }
}

/// The material in `view`'s language.
fn render(good: &Good, view: View) -> String {
    let (target, stage) = match view {
        View::Wgsl => return good.shader.wgsl.clone(),
        View::Spirv => (Target::Spirv, Stage::Fragment),
        View::GlslVertex => (Target::Glsl, Stage::Vertex),
        View::GlslFragment => (Target::Glsl, Stage::Fragment),
        View::Hlsl => (Target::Hlsl, Stage::Fragment),
        View::Msl => (Target::Msl, Stage::Fragment),
    };
    match targets::write(&good.shader, target, stage) {
        Ok(bytes) if target == Target::Spirv => spirv_listing(&bytes),
        Ok(bytes) => String::from_utf8_lossy(&bytes).into_owned(),
        Err(e) => format!("// {} cannot be written: {e}", view.name()),
    }
}

/// For each line, the node whose local it declares or assigns.
pub fn line_nodes(lines: &[String], node_ids: &[String]) -> Vec<Option<String>> {
    let mut ids: Vec<&str> = node_ids.iter().map(String::as_str).collect();
    // Longest first: `n_a_b_out` is node `a_b` when both `a` and `a_b` exist.
    ids.sort_by_key(|id| std::cmp::Reverse(id.len()));
    lines
        .iter()
        .map(|line| {
            let lhs = line.split('=').next().filter(|_| line.contains('='))?;
            let name = lhs
                .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .filter(|w| !w.is_empty())
                .find_map(|w| {
                    ["fs_n_", "vs_n_", "n_"]
                        .iter()
                        .find_map(|p| w.strip_prefix(p))
                })?;
            ids.iter()
                .find(|id| {
                    name.strip_prefix(**id)
                        .is_some_and(|rest| rest.starts_with('_'))
                })
                .map(|id| (*id).to_owned())
        })
        .collect()
}

/// A readable listing of SPIR-V words: one instruction per line, its opcode's name and its
/// operands (ids as `%n`, literal strings decoded).
pub fn spirv_listing(bytes: &[u8]) -> String {
    let words: Vec<u32> = bytes
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    let mut out = String::new();
    if words.len() < 5 {
        return "; not a SPIR-V module".into();
    }
    out.push_str(&format!(
        "; SPIR-V {}.{}, id bound {}\n",
        (words[1] >> 16) & 0xff,
        (words[1] >> 8) & 0xff,
        words[3]
    ));
    let mut i = 5;
    while i < words.len() {
        let count = (words[i] >> 16) as usize;
        let op = words[i] & 0xffff;
        if count == 0 || i + count > words.len() {
            out.push_str("; truncated instruction\n");
            break;
        }
        let operands = &words[i + 1..i + count];
        let name = opcode_name(op);
        let text = match op {
            // Instructions with a literal string operand after their ids.
            5 | 6 | 11 | 7 | 15 | 3 => {
                let skip = match op {
                    5 | 7 | 11 => 1,
                    6 => 2,
                    15 => 2,
                    _ => 0,
                };
                let ids: Vec<String> = operands[..skip.min(operands.len())]
                    .iter()
                    .map(|w| format!("%{w}"))
                    .collect();
                let s = literal(&operands[skip.min(operands.len())..]);
                format!("{name} {} \"{s}\"", ids.join(" "))
            }
            _ => {
                let ops: Vec<String> = operands.iter().map(|w| format!("%{w}")).collect();
                format!("{name} {}", ops.join(" "))
            }
        };
        out.push_str(text.trim_end());
        out.push('\n');
        i += count;
    }
    out
}

fn literal(words: &[u32]) -> String {
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    let end = bytes.iter().position(|b| *b == 0).unwrap_or(bytes.len());
    String::from_utf8_lossy(&bytes[..end]).into_owned()
}

fn opcode_name(op: u32) -> String {
    let name = match op {
        3 => "OpSource",
        5 => "OpName",
        6 => "OpMemberName",
        7 => "OpString",
        11 => "OpExtInstImport",
        12 => "OpExtInst",
        14 => "OpMemoryModel",
        15 => "OpEntryPoint",
        16 => "OpExecutionMode",
        17 => "OpCapability",
        19 => "OpTypeVoid",
        20 => "OpTypeBool",
        21 => "OpTypeInt",
        22 => "OpTypeFloat",
        23 => "OpTypeVector",
        24 => "OpTypeMatrix",
        25 => "OpTypeImage",
        26 => "OpTypeSampler",
        27 => "OpTypeSampledImage",
        28 => "OpTypeArray",
        30 => "OpTypeStruct",
        32 => "OpTypePointer",
        33 => "OpTypeFunction",
        41 => "OpConstantTrue",
        42 => "OpConstantFalse",
        43 => "OpConstant",
        44 => "OpConstantComposite",
        54 => "OpFunction",
        55 => "OpFunctionParameter",
        56 => "OpFunctionEnd",
        57 => "OpFunctionCall",
        59 => "OpVariable",
        61 => "OpLoad",
        62 => "OpStore",
        65 => "OpAccessChain",
        71 => "OpDecorate",
        72 => "OpMemberDecorate",
        79 => "OpVectorShuffle",
        80 => "OpCompositeConstruct",
        81 => "OpCompositeExtract",
        84 => "OpTranspose",
        86 => "OpSampledImage",
        87 => "OpImageSampleImplicitLod",
        88 => "OpImageSampleExplicitLod",
        109 => "OpConvertFToU",
        110 => "OpConvertFToS",
        111 => "OpConvertSToF",
        112 => "OpConvertUToF",
        115 => "OpFConvert",
        124 => "OpBitcast",
        127 => "OpFNegate",
        129 => "OpFAdd",
        131 => "OpFSub",
        133 => "OpFMul",
        136 => "OpFDiv",
        141 => "OpFMod",
        142 => "OpVectorTimesScalar",
        143 => "OpMatrixTimesScalar",
        144 => "OpVectorTimesMatrix",
        145 => "OpMatrixTimesVector",
        146 => "OpMatrixTimesMatrix",
        148 => "OpDot",
        164 => "OpLogicalEqual",
        166 => "OpLogicalOr",
        167 => "OpLogicalAnd",
        168 => "OpLogicalNot",
        169 => "OpSelect",
        180 => "OpFOrdEqual",
        182 => "OpFOrdNotEqual",
        184 => "OpFOrdLessThan",
        186 => "OpFOrdGreaterThan",
        188 => "OpFOrdLessThanEqual",
        190 => "OpFOrdGreaterThanEqual",
        207 => "OpDPdx",
        208 => "OpDPdy",
        209 => "OpFwidth",
        245 => "OpPhi",
        246 => "OpLoopMerge",
        247 => "OpSelectionMerge",
        248 => "OpLabel",
        249 => "OpBranch",
        250 => "OpBranchConditional",
        252 => "OpKill",
        253 => "OpReturn",
        254 => "OpReturnValue",
        _ => return format!("Op{op}"),
    };
    name.to_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_belongs_to_the_longest_node_id_its_local_names() {
        let ids = vec!["a".to_owned(), "a_b".to_owned(), "tint".to_owned()];
        let lines: Vec<String> = [
            "    let n_a_b_out = 1.0;",
            "    let n_a_2 = n_a_b_out * 2.0;",
            "    fs_n_tint_out = vec3(1.0);",
            "    vec3 n_tint_out = vec3(0.0);",
            "    return n_tint_out;",
        ]
        .map(str::to_owned)
        .to_vec();
        let got = line_nodes(&lines, &ids);
        assert_eq!(
            got,
            vec![
                Some("a_b".into()),
                Some("a".into()),
                Some("tint".into()),
                Some("tint".into()),
                None
            ]
        );
    }
}
