//! The shader-cost goal (issue 23, docs/performance.md): built for the scene's directional
//! light, the fragment stage generated for each material of `benches/` is no larger than the
//! hand-written one there, counted as a driver sees it (naga's SPIR-V after `spirv-opt -O`,
//! `spirv_opt.rs`: ALU operations, GLSL.std.450 instructions expanded) and by the bench's
//! weighted cost model (`spirv.rs`). The count of all instructions (loads, access chains and
//! swizzles included: no ALU work) is printed, not held to the goal. Needs `spirv-opt` (Debian's spirv-tools): without it the test says that
//! it skipped, and fails instead under `MATGRAPH_REQUIRE_TOOLS=1` (set by `.ci/run`).

#[path = "../src/bench/spirv.rs"]
#[allow(dead_code)]
mod spirv;
#[path = "../src/bench/spirv_opt.rs"]
#[allow(dead_code)]
mod spirv_opt;

use matgraph_codegen::{LightKind, Options, Precision};

const COMMON: &str = include_str!("../benches/common.wgsl");

/// (example, its hand-written baseline).
const PAIRS: &[(&str, &str, &str)] = &[
    (
        "simple_surface",
        include_str!("../examples/simple_surface.json"),
        include_str!("../benches/lambert.wgsl"),
    ),
    (
        "phong_by_hand",
        include_str!("../examples/phong_by_hand.json"),
        include_str!("../benches/phong.wgsl"),
    ),
    (
        "bumped_specular",
        include_str!("../examples/bumped_specular.json"),
        include_str!("../benches/normal_mapped_blinn_phong.wgsl"),
    ),
];

/// More materials with hand-written shaders (`tests/shader_cost/`), beyond the bench's three:
/// the goal there is the held-out set's, at most 1.10 in total and 1.25 for any one.
const MORE: &[(&str, &str, &str)] = &[
    (
        "blinn_phong_by_hand",
        include_str!("../examples/blinn_phong_by_hand.json"),
        include_str!("shader_cost/blinn_phong_by_hand.wgsl"),
    ),
    (
        "cubemap_fresnel",
        include_str!("../examples/cubemap_fresnel.json"),
        include_str!("shader_cost/cubemap_fresnel.wgsl"),
    ),
];

/// Whether the test can run; prints the skip line (or panics when the tool is required).
fn spirv_opt_or_skip(test: &str) -> bool {
    if spirv_opt::available() {
        return true;
    }
    let why = "`spirv-opt` is not on PATH: install spirv-tools (`apt-get install spirv-tools` \
               on Debian/Ubuntu)";
    if std::env::var_os("MATGRAPH_REQUIRE_TOOLS").is_some_and(|v| !v.is_empty() && v != "0") {
        panic!("{test}: {why}; MATGRAPH_REQUIRE_TOOLS=1 makes this a failure");
    }
    // Past libtest's capture (which takes `eprintln!`), so that the line shows on a pass.
    use std::io::Write;
    let _ = writeln!(
        std::io::stderr(),
        "skipped tool test `{test}`: {why}; set MATGRAPH_REQUIRE_TOOLS=1 to make this a failure"
    );
    false
}

struct Cost {
    opt: spirv_opt::OptCounts,
    weighted: f64,
}

fn cost(module: &naga::Module, info: &naga::valid::ModuleInfo) -> Cost {
    let opt = spirv_opt::fragment_counts(module, info).unwrap_or_else(|e| panic!("{e}"));
    let (_, fs) = spirv::module_stage_counts(module, info).unwrap_or_else(|e| panic!("{e}"));
    Cost {
        opt,
        weighted: fs.weighted,
    }
}

fn generated(text: &str, light: LightKind) -> Cost {
    let options = Options {
        precision: Precision::AllFloat,
        light,
        ..Default::default()
    };
    let (built, diags) = matgraph_codegen::build(text, &options);
    let (_, shader) = built.unwrap_or_else(|| panic!("{diags:?}"));
    cost(&shader.module, &shader.info)
}

fn hand_written(wgsl: &str) -> Cost {
    let text = format!("{COMMON}\n{wgsl}");
    let (module, info) =
        matgraph_codegen::validate(&text, false).unwrap_or_else(|e| panic!("{e:?}"));
    cost(&module, &info)
}

#[test]
fn generated_fragment_stages_are_no_larger_than_hand_written_for_a_directional_light() {
    if !spirv_opt_or_skip(
        "generated_fragment_stages_are_no_larger_than_hand_written_for_a_directional_light",
    ) {
        return;
    }
    let mut over = Vec::new();
    for (name, text, baseline) in PAIRS {
        let g = generated(text, LightKind::Directional);
        let h = hand_written(baseline);
        eprintln!(
            "{name}: after spirv-opt -O total {} / {}, alu {} / {}; weighted {} / {}",
            g.opt.total, h.opt.total, g.opt.alu, h.opt.alu, g.weighted, h.weighted
        );
        if g.opt.alu > h.opt.alu || g.weighted > h.weighted {
            over.push(*name);
        }
    }
    assert!(over.is_empty(), "larger than hand-written: {over:?}");
}

#[test]
fn every_material_with_a_hand_written_shader_is_within_the_held_out_goal() {
    if !spirv_opt_or_skip("every_material_with_a_hand_written_shader_is_within_the_held_out_goal") {
        return;
    }
    let (mut generated_total, mut hand_total) = (0, 0);
    for (name, text, baseline) in PAIRS.iter().chain(MORE) {
        let (g, h) = (
            generated(text, LightKind::Directional),
            hand_written(baseline),
        );
        eprintln!("{name}: alu {} / {}", g.opt.alu, h.opt.alu);
        assert!(
            g.opt.alu as f64 <= 1.25 * h.opt.alu as f64,
            "{name}: {} against {} hand-written",
            g.opt.alu,
            h.opt.alu
        );
        generated_total += g.opt.alu;
        hand_total += h.opt.alu;
    }
    assert!(
        generated_total as f64 <= 1.10 * hand_total as f64,
        "{generated_total} against {hand_total} hand-written in total"
    );
}

#[test]
fn a_directional_build_is_smaller_than_one_for_any_light() {
    if !spirv_opt_or_skip("a_directional_build_is_smaller_than_one_for_any_light") {
        return;
    }
    for (name, text, _) in PAIRS {
        let (d, a) = (
            generated(text, LightKind::Directional),
            generated(text, LightKind::Any),
        );
        assert!(
            d.opt.alu < a.opt.alu && d.weighted < a.weighted,
            "{name}: directional alu {} weighted {}, any alu {} weighted {}",
            d.opt.alu,
            d.weighted,
            a.opt.alu,
            a.weighted
        );
    }
}

/// The counter agrees with `shared/tools/spvcount.py` on a known shader: the Lambert baseline,
/// whose optimised fragment stage is Normalize (3), Dot, FMax, VectorTimesScalar, FAdd and an
/// Fma that spirv-opt fuses from a multiply and an add: 8 ALU operations.
#[test]
fn the_counter_counts_the_lambert_baseline_as_spvcount_does() {
    if !spirv_opt_or_skip("the_counter_counts_the_lambert_baseline_as_spvcount_does") {
        return;
    }
    let h = hand_written(PAIRS[0].2);
    assert_eq!((h.opt.total, h.opt.alu), (25, 8));
}
