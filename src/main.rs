//! The `matgraph` command line (spec section 8).

use clap::{Parser, Subcommand, ValueEnum};
use matgraph_codegen::targets::{self, Stage, Target};
use matgraph_codegen::{Options, Precision};
use matgraph_graph::Diagnostics;
use std::io::{IsTerminal, Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "matgraph",
    version,
    about = "Node-graph materials: JSON in, validated WGSL out"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Copy, Clone, ValueEnum)]
enum Format {
    Human,
    Json,
}

#[derive(Copy, Clone, ValueEnum)]
enum TargetArg {
    Wgsl,
    Spirv,
    Glsl,
    Hlsl,
    Msl,
}

#[derive(Copy, Clone, ValueEnum)]
enum StageArg {
    Vertex,
    Fragment,
}

#[derive(Copy, Clone, ValueEnum)]
enum PrecisionArg {
    /// float -> f32; half and fixed -> f16 with --f16, else f32.
    Declared,
    /// Everything f32.
    AllFloat,
    /// As declared, with fixed emulated (clamped to [-2, 2], rounded to 1/256).
    Strict,
}

#[derive(clap::Args)]
struct CodegenArgs {
    /// Precision mode.
    #[arg(long, value_enum, default_value = "declared")]
    precision: PrecisionArg,
    /// The target supports shader-f16: emit `enable f16;` and f16 for half and fixed.
    #[arg(long)]
    f16: bool,
}

impl CodegenArgs {
    fn options(&self) -> Options {
        let precision = match self.precision {
            PrecisionArg::Declared => Precision::Declared,
            PrecisionArg::AllFloat => Precision::AllFloat,
            PrecisionArg::Strict => Precision::Strict,
        };
        Options {
            shader_f16: self.f16,
            precision,
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Compile a material; the output is validated by naga before it is written.
    Build {
        /// Material file, or - for standard input.
        input: String,
        /// Output file (default: standard output; - too). Replaced atomically; left untouched on errors.
        #[arg(short, long)]
        output: Option<String>,
        /// Write the uniform layout and bindings report (JSON) here.
        #[arg(long)]
        layout: Option<PathBuf>,
        #[arg(long, value_enum, default_value = "wgsl")]
        target: TargetArg,
        /// The stage to write for --target glsl (a GLSL file holds one stage).
        #[arg(long, value_enum, default_value = "fragment")]
        stage: StageArg,
        #[command(flatten)]
        codegen: CodegenArgs,
        /// Diagnostics format.
        #[arg(long, value_enum, default_value = "human")]
        format: Format,
    },
    /// Check materials and print their diagnostics.
    Check {
        /// Material files (- for standard input).
        #[arg(required = true)]
        files: Vec<String>,
        #[command(flatten)]
        codegen: CodegenArgs,
        #[arg(long, value_enum, default_value = "human")]
        format: Format,
    },
}

/// Exit status: 0 success, 1 the material has errors, 2 bad usage or I/O.
const EXIT_MATERIAL: u8 = 1;
const EXIT_IO: u8 = 2;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Build {
            input,
            output,
            layout,
            target,
            stage,
            codegen,
            format,
        } => build(
            &input,
            output.as_deref(),
            layout.as_deref(),
            target,
            stage,
            &codegen.options(),
            format,
        ),
        Command::Check {
            files,
            codegen,
            format,
        } => check(&files, &codegen.options(), format),
    }
}

fn read_input(input: &str) -> Result<(String, String), String> {
    if input == "-" {
        let mut text = String::new();
        std::io::stdin()
            .read_to_string(&mut text)
            .map_err(|e| format!("cannot read standard input: {e}"))?;
        Ok(("<stdin>".into(), text))
    } else {
        let bytes = std::fs::read(input).map_err(|e| format!("cannot read `{input}`: {e}"))?;
        let text = String::from_utf8(bytes).map_err(|e| {
            format!(
                "`{input}` is not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            )
        })?;
        Ok((input.to_owned(), text))
    }
}

fn io_error(message: &str) -> ExitCode {
    eprintln!("error: {message}");
    ExitCode::from(EXIT_IO)
}

fn print_diagnostics(name: &str, text: &str, diags: &Diagnostics, format: Format) {
    match format {
        Format::Human => {
            if !diags.is_empty() {
                eprint!(
                    "{}",
                    diags.render_with(name, text, std::io::stderr().is_terminal())
                );
            }
        }
        Format::Json => {
            let v = diags.to_json(name, text);
            println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
        }
    }
}

fn write_output(path: Option<&str>, bytes: &[u8]) -> Result<(), String> {
    match path {
        None | Some("-") => std::io::stdout()
            .write_all(bytes)
            .map_err(|e| format!("cannot write standard output: {e}")),
        Some(p) => matgraph_codegen::fs::write_atomic(Path::new(p), bytes)
            .map_err(|e| format!("cannot write `{p}`: {e}")),
    }
}

fn build(
    input: &str,
    output: Option<&str>,
    layout: Option<&Path>,
    target: TargetArg,
    stage: StageArg,
    options: &Options,
    format: Format,
) -> ExitCode {
    let (name, text) = match read_input(input) {
        Ok(x) => x,
        Err(e) => return io_error(&e),
    };
    let (result, diags) = matgraph_codegen::build(&text, options);
    // With JSON diagnostics on stdout, the shader must go to a file.
    print_diagnostics(&name, &text, &diags, format);
    let Some((material, shader)) = result else {
        return ExitCode::from(EXIT_MATERIAL);
    };
    let target = match target {
        TargetArg::Wgsl => Target::Wgsl,
        TargetArg::Spirv => Target::Spirv,
        TargetArg::Glsl => Target::Glsl,
        TargetArg::Hlsl => Target::Hlsl,
        TargetArg::Msl => Target::Msl,
    };
    let stage = match stage {
        StageArg::Vertex => Stage::Vertex,
        StageArg::Fragment => Stage::Fragment,
    };
    let bytes = match targets::write(&shader, target, stage) {
        Ok(b) => b,
        Err(e) => {
            eprintln!(
                "error[E0900]: internal compiler error: naga could not write {target:?}: {e}"
            );
            return ExitCode::from(EXIT_MATERIAL);
        }
    };
    if matches!(format, Format::Json) && matches!(output, None | Some("-")) {
        return io_error(
            "with --format json the diagnostics use standard output: give the shader a file with -o",
        );
    }
    if let Some(layout) = layout {
        let report = serde_json::to_string_pretty(&shader.layout_report(&material))
            .unwrap_or_default()
            + "\n";
        if let Err(e) = matgraph_codegen::fs::write_atomic(layout, report.as_bytes()) {
            return io_error(&format!("cannot write `{}`: {e}", layout.display()));
        }
    }
    if let Err(e) = write_output(output, &bytes) {
        return io_error(&e);
    }
    ExitCode::SUCCESS
}

fn check(files: &[String], options: &Options, format: Format) -> ExitCode {
    let mut status = 0u8;
    let mut all_json = Vec::new();
    for file in files {
        let (name, text) = match read_input(file) {
            Ok(x) => x,
            Err(e) => {
                eprintln!("error: {e}");
                status = status.max(EXIT_IO);
                continue;
            }
        };
        let (result, diags) = matgraph_codegen::build(&text, options);
        if result.is_none() {
            status = status.max(EXIT_MATERIAL);
        }
        match format {
            Format::Human => print_diagnostics(&name, &text, &diags, format),
            Format::Json => {
                if let serde_json::Value::Array(items) = diags.to_json(&name, &text) {
                    all_json.extend(items);
                }
            }
        }
    }
    if matches!(format, Format::Json) {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::Value::Array(all_json)).unwrap_or_default()
        );
    }
    ExitCode::from(status)
}
