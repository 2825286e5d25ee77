//! `matgraph test MAT.json [--gpu | --reference]`: runs a material's `"tests"` section on the
//! CPU reference evaluator and on the GPU (one-pixel renders, `Renderer::run_tests`). The
//! reference rounds as the GPU path computes (`Emulation::of(precision, f16)`): f32, and f16 for
//! half and fixed under `--f16`, so a test of half rounding passes on both.

use crate::{EXIT_MATERIAL, Format, PrecisionArg, print_diagnostics, print_stdout};
use matgraph_codegen::Options;
use matgraph_graph::eval::Emulation;
use matgraph_reference::unit::{self, Outcome};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct TestArgs {
    /// Material file, or - for standard input.
    input: String,
    /// Run on the GPU only.
    #[arg(long)]
    gpu: bool,
    /// Run on the CPU reference evaluator only.
    #[arg(long)]
    reference: bool,
    /// Precision mode of the generated code and of the reference's emulation. half and fixed
    /// compute in f32 on both evaluators unless --f16.
    #[arg(long, value_enum, default_value = "declared")]
    precision: PrecisionArg,
    /// half and fixed in f16: shader-f16 on the GPU when the adapter has it, and f16 rounding
    /// after every operation on the reference.
    #[arg(long)]
    f16: bool,
    /// Results as human-readable lines or as a JSON array.
    #[arg(long, value_enum, default_value = "human")]
    format: Format,
}

fn numbers(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x}")).collect();
    format!("[{}]", parts.join(", "))
}

pub fn run(args: &TestArgs) -> ExitCode {
    let (name, text) = match crate::read_input(&args.input) {
        Ok(x) => x,
        Err(e) => return crate::io_error(&e),
    };
    let precision = crate::precision(args.precision);
    let (reference, gpu) = match (args.reference, args.gpu) {
        (false, false) | (true, true) => (true, true),
        (r, g) => (r, g),
    };
    // Without --gpu, a machine with no adapter still runs the reference, and says so.
    let gpu_optional = !args.gpu;
    let mut options = Options {
        shader_f16: false,
        precision,
        ..Default::default()
    };
    let (result, diags) = matgraph_codegen::build_at(&text, &crate::place(&name), &options);
    print_diagnostics(&name, &text, &diags, Format::Human);
    let Some((material, shader)) = result else {
        return ExitCode::from(EXIT_MATERIAL);
    };
    // In auto precision the reference evaluates the retyped material the shader computes, and
    // a test passes within its tolerance plus the bound auto kept (where f16 is emitted).
    let computed = shader.computed(&material).clone();
    let bound = shader
        .auto_precision
        .as_ref()
        .map_or(0.0, |a| a.choice.bound);
    // The texture defaults' files, as `render` loads them; a broken one is an error (E0301).
    let mut textures = matgraph_preview::Textures::with_sky();
    let mut load = textures.load_defaults(&material, &matgraph_graph::files::base_dir(&args.input));
    if !load.is_empty() {
        load.locate(material.spans());
        print_diagnostics(&name, &text, &load, Format::Human);
        return ExitCode::from(EXIT_MATERIAL);
    }
    if material.tests().is_empty() {
        eprintln!(
            "matgraph: `{name}` has no tests (a \"tests\" section: inputs -> expected output, see the README)"
        );
        return ExitCode::SUCCESS;
    }
    let mut renderer = match open_gpu(gpu, gpu_optional) {
        Ok(r) => r,
        Err(code) => return code,
    };
    // Whether half and fixed compute in f16: asked for, and (where the GPU runs) the adapter has
    // shader-f16. The reference follows the same flag, so both evaluate at the same precision.
    let f16 = args.f16 && renderer.as_ref().is_none_or(|r| r.shader_f16());
    if args.f16 && !f16 {
        eprintln!(
            "matgraph: gpu: the adapter has no shader-f16, half and fixed compute in f32 on both evaluators"
        );
    }
    let gpu_material = if f16 && renderer.is_some() {
        options.shader_f16 = true;
        match matgraph_codegen::build_at(&text, &crate::place(&name), &options).0 {
            Some((m, _)) => m,
            None => return ExitCode::from(EXIT_MATERIAL),
        }
    } else {
        material.clone()
    };

    let mut runs: Vec<(&str, Vec<Outcome>)> = Vec::new();
    if reference {
        // The GPU's rounding: float in f32; half and fixed in f16 with --f16, else f32; strict's
        // fixed quantised to 1/256 as well.
        let emulation = Emulation::of(precision, f16);
        let per_property = textures.for_reference(&material);
        runs.push((
            "reference",
            unit::run_with(&computed, emulation, &per_property),
        ));
    }
    if let Some(r) = &mut renderer {
        runs.push(("gpu", r.run_tests_with(&gpu_material, &options, &textures)));
    }
    if f16 && bound > 0.0 {
        for (_, outcomes) in &mut runs {
            *outcomes = std::mem::take(outcomes)
                .into_iter()
                .map(|o| o.with_slack(bound))
                .collect();
        }
    }

    // Each test's line in the file, from the spans the parse kept.
    let line_of = |pointer: &str| {
        material
            .spans()
            .value(pointer)
            .map(|(s, _)| matgraph_graph::json::line_col(&text, s).0)
            .unwrap_or(0)
    };

    let total: usize = runs.iter().map(|(_, o)| o.len()).sum();
    let passed: usize = runs
        .iter()
        .map(|(_, o)| o.iter().filter(|x| x.passed()).count())
        .sum();
    match args.format {
        Format::Human => print_stdout(&human_report(&name, &material, &runs, &line_of)),
        Format::Json => print_stdout(&json_report(&name, &runs, &line_of)),
    }
    if passed == total {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_MATERIAL)
    }
}

/// The GPU renderer when the GPU side runs; with `optional`, a machine without an adapter runs
/// the reference only (and says so). The exit code of a missing adapter otherwise.
fn open_gpu(gpu: bool, optional: bool) -> Result<Option<matgraph_preview::Renderer>, ExitCode> {
    if !gpu {
        return Ok(None);
    }
    crate::quiet_device_select();
    match matgraph_preview::Renderer::new() {
        Ok(r) => {
            eprintln!("matgraph: gpu: {}", r.adapter_description());
            Ok(Some(r))
        }
        Err(e @ matgraph_preview::PreviewError::NoAdapter(_)) if optional => {
            eprintln!(
                "matgraph: gpu: skipped, only the reference runs: {e} (--gpu makes this an error)"
            );
            Ok(None)
        }
        Err(e) => Err(crate::io_error(&format!(
            "the GPU tests need an adapter: {e} (or run only the reference: --reference)"
        ))),
    }
}

/// One line per test and evaluator (`file:line: ok|FAIL evaluator name`, with the expected
/// and actual values of a failure), then the count.
fn human_report(
    name: &str,
    material: &matgraph_graph::Material,
    runs: &[(&str, Vec<Outcome>)],
    line_of: &dyn Fn(&str) -> usize,
) -> String {
    let total: usize = runs.iter().map(|(_, o)| o.len()).sum();
    let passed: usize = runs
        .iter()
        .map(|(_, o)| o.iter().filter(|x| x.passed()).count())
        .sum();
    let mut out = String::new();
    for i in 0..material.tests().len() {
        for (side, outcomes) in runs {
            let o = &outcomes[i];
            let at = format!("{name}:{}", line_of(&o.pointer));
            match &o.failure {
                None => out.push_str(&format!("{at}: ok    {side:<9}  {}\n", o.name)),
                Some(f) => {
                    out.push_str(&format!("{at}: FAIL  {side:<9}  {}: {f}\n", o.name));
                    out.push_str(&format!("    expected {}\n", numbers(&o.expected)));
                    if let Some(a) = &o.actual {
                        out.push_str(&format!("    got      {}\n", numbers(a)));
                    }
                }
            }
        }
    }
    let sides: Vec<&str> = runs.iter().map(|(s, _)| *s).collect();
    out.push_str(&format!(
        "matgraph test: {passed} of {total} passed ({} test{} on the {})",
        material.tests().len(),
        if material.tests().len() == 1 { "" } else { "s" },
        sides.join(" and the ")
    ));
    out
}

/// Every outcome as a JSON object, in one pretty-printed array.
fn json_report(
    name: &str,
    runs: &[(&str, Vec<Outcome>)],
    line_of: &dyn Fn(&str) -> usize,
) -> String {
    let items: Vec<serde_json::Value> = runs
        .iter()
        .flat_map(|(side, outcomes)| {
            outcomes.iter().map(move |o| {
                serde_json::json!({
                    "file": name,
                    "name": o.name,
                    "pointer": o.pointer,
                    "line": line_of(&o.pointer),
                    "evaluator": side,
                    "passed": o.passed(),
                    "expected": o.expected,
                    "actual": o.actual,
                    "tolerance": o.tolerance,
                    "failure": o.failure,
                })
            })
        })
        .collect();
    serde_json::to_string_pretty(&items).unwrap_or_default()
}
