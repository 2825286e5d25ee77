//! The `matgraph` command line (spec section 8).

use clap::{Parser, Subcommand, ValueEnum};
use matgraph_codegen::targets::{self, Stage, Target};
use matgraph_codegen::{LightKind, Options, Precision};
use matgraph_graph::Diagnostics;
use std::io::{IsTerminal, Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

mod batch;
mod bench;
mod test_cmd;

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
    /// f16 or f32 per value, by an error bound within the document's `tolerance` (default
    /// 1/255) of the f32 program; f16 code only with --f16.
    Auto,
}

#[derive(clap::Args)]
struct CodegenArgs {
    /// Precision mode.
    #[arg(long, value_enum, default_value = "declared")]
    precision: PrecisionArg,
    /// The target supports shader-f16: emit `enable f16;` and f16 for half and fixed.
    #[arg(long)]
    f16: bool,
    /// The scene's light: `any` reads the kind from light_pos.w at run time; `directional`
    /// promises w = 0 and a unit light_pos.xyz (normalised once by the engine), `point` w = 1,
    /// so the module leaves out what the other kind needs.
    #[arg(long, value_enum, default_value = "any")]
    light: LightArg,
}

#[derive(Copy, Clone, ValueEnum)]
enum LightArg {
    Any,
    Directional,
    Point,
}

impl LightArg {
    fn kind(self) -> LightKind {
        match self {
            LightArg::Any => LightKind::Any,
            LightArg::Directional => LightKind::Directional,
            LightArg::Point => LightKind::Point,
        }
    }
}

impl CodegenArgs {
    fn options(&self) -> Options {
        let precision = match self.precision {
            PrecisionArg::Declared => Precision::Declared,
            PrecisionArg::AllFloat => Precision::AllFloat,
            PrecisionArg::Strict => Precision::Strict,
            PrecisionArg::Auto => Precision::Auto,
        };
        Options {
            shader_f16: self.f16,
            precision,
            light: self.light.kind(),
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Compile a material, or every material of a directory; the output is validated by naga
    /// before it is written.
    ///
    /// With a directory, every *.json in it is compiled in parallel into the -o directory as
    /// <stem>.wgsl, <stem>.layout.json and <stem>.rs (typed uniforms), like the build-script API
    /// `matgraph_codegen::build::compile_dir`; --watch then rebuilds each material as it changes.
    Build {
        /// Material file, - for standard input, or a directory of materials.
        input: String,
        /// Output file (default: standard output; - too), or the output directory when the input
        /// is a directory. Replaced atomically; left untouched on errors.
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
        /// With a directory: keep running and rebuild each material when it changes, printing
        /// its diagnostics as they come.
        #[arg(long)]
        watch: bool,
        /// Print, on standard error, each `"method": "auto"` node's candidates with their cost
        /// and measured error, and the method picked.
        #[arg(long)]
        explain: bool,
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
    /// Render the preview scene headless with wgpu and write a PNG (8-bit sRGB).
    ///
    /// Texture properties without --texture take their declared default (white, black, gray,
    /// bump, or the PNG file it names, relative to the material file). Cube properties without
    /// --cube use the six files their default names, or else a generated sky (a black or white
    /// cube shows nothing useful in a preview). A default's file that cannot be loaded is an
    /// error in the material (E0301, exit status 1).
    Render(RenderArgs),
    /// Run a material's "tests" section on the CPU reference evaluator and on the GPU (a
    /// one-pixel render per test). Exit status 1 when a test fails.
    Test(test_cmd::TestArgs),
    /// Print the JSON Schema of the material format (for editors: validation and completion).
    Schema,
    /// Chart speed against accuracy (spec section 9): every lighting model, method and
    /// precision mode on the preview scenes; writes DIR/speed_accuracy.csv and
    /// DIR/speed_accuracy.png. Without a GPU adapter: instruction counts and the reference's
    /// error only.
    Bench {
        /// The output directory (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Smaller images and fewer frames (about a minute on a software adapter).
        #[arg(long)]
        quick: bool,
        /// The side of the timed frames (tests use a tiny one).
        #[arg(long, hide = true)]
        size: Option<u32>,
    },
    /// Open the visual node editor on a material (or on a new graph holding a surface_output).
    ///
    /// Needs a display and a GPU adapter; without either it exits 2 and says what to install or
    /// set. Shortcuts: F1 in the editor.
    Edit {
        /// Material file to open (created on the first save when it does not exist yet).
        file: Option<PathBuf>,
    },
}

#[derive(Copy, Clone, ValueEnum)]
enum MeshArg {
    Sphere,
    Cube,
    Plane,
}

#[derive(clap::Args)]
struct RenderArgs {
    /// Material file, or - for standard input.
    input: String,
    /// Output PNG (- for standard output). Replaced atomically; left untouched on errors.
    #[arg(short, long)]
    output: String,
    #[arg(long, value_enum, default_value = "sphere")]
    mesh: MeshArg,
    /// Image width and height in pixels.
    #[arg(long, default_value_t = 256, value_parser = clap::value_parser!(u32).range(1..=8192))]
    size: u32,
    /// A texture2d property's image: NAME=FILE.png (repeatable). Decoded as sRGB unless the
    /// property says "srgb": false (normal maps).
    #[arg(long = "texture", value_name = "NAME=FILE.png")]
    textures: Vec<String>,
    /// A texturecube property's six faces, in the order +X,-X,+Y,-Y,+Z,-Z:
    /// NAME=px.png,nx.png,py.png,ny.png,pz.png,nz.png (repeatable).
    #[arg(long = "cube", value_name = "NAME=PX,NX,PY,NY,PZ,NZ")]
    cubes: Vec<String>,
    /// Directional light: the direction towards the light (default -0.5,0.6,0.8).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true, conflicts_with = "point_light")]
    light_dir: Option<[f64; 3]>,
    /// Point light at this world position instead of the directional light.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    point_light: Option<[f64; 3]>,
    /// Light colour I_in (linear, default 1,1,1).
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3, allow_hyphen_values = true)]
    light_color: Option<[f64; 3]>,
    /// Ambient colour I_a (linear, default 0.1,0.1,0.12).
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3, allow_hyphen_values = true)]
    ambient: Option<[f64; 3]>,
    /// Camera position, looking at the origin (default 0,0,3.2).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    camera: Option<[f64; 3]>,
    /// Scene time in seconds (the `time` node).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    time: f64,
    /// Precision mode (half and fixed use f16 when the adapter has shader-f16).
    #[arg(long, value_enum, default_value = "declared")]
    precision: PrecisionArg,
    /// Diagnostics format.
    #[arg(long, value_enum, default_value = "human")]
    format: Format,
    /// Render on the CPU reference evaluator (f64, no GPU needed) instead of wgpu.
    #[arg(long)]
    reference: bool,
}

fn parse_vec3(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected three numbers separated by commas (x,y,z), got `{s}`"
        ));
    }
    let mut out = [0.0; 3];
    for (o, p) in out.iter_mut().zip(&parts) {
        let x: f64 = p.parse().map_err(|_| format!("`{p}` is not a number"))?;
        if !x.is_finite() {
            return Err(format!("`{p}` is not a finite number"));
        }
        *o = x;
    }
    Ok(out)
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
            stage: _,
            codegen,
            format,
            watch,
            explain: _,
        } if Path::new(&input).is_dir() => {
            if layout.is_some() || !matches!(target, TargetArg::Wgsl) {
                return io_error(
                    "building a directory writes WGSL and a layout report per material: --layout and --target apply to one file",
                );
            }
            batch::run(batch::BatchArgs {
                dir: Path::new(&input),
                out: output.as_deref(),
                options: codegen.options(),
                format,
                watch,
            })
        }
        Command::Build {
            input,
            output,
            layout,
            target,
            stage,
            codegen,
            format,
            watch,
            explain,
        } => {
            let options = codegen.options();
            let once = || {
                build(
                    &input,
                    output.as_deref(),
                    layout.as_deref(),
                    target,
                    stage,
                    &options,
                    format,
                    explain,
                )
            };
            if !watch {
                return once();
            }
            if input == "-" || !Path::new(&input).is_file() {
                return io_error(&format!(
                    "--watch takes a material file or a directory of materials, and `{input}` is neither"
                ));
            }
            batch::watch_file(Path::new(&input), once)
        }
        Command::Check {
            files,
            codegen,
            format,
        } => check(&files, &codegen.options(), format),
        Command::Render(args) => render(&args),
        Command::Test(args) => test_cmd::run(&args),
        Command::Bench { out, quick, size } => {
            quiet_device_select();
            match bench::run(&bench::BenchArgs {
                out: &out,
                quick,
                size,
            }) {
                Ok(_) => ExitCode::SUCCESS,
                Err(e) => io_error(&e),
            }
        }
        Command::Schema => {
            let schema = matgraph_codegen::schema::schema();
            print_stdout(&serde_json::to_string_pretty(&schema).unwrap_or_default());
            ExitCode::SUCCESS
        }
        Command::Edit { file } => edit(file.as_deref()),
    }
}

#[cfg(feature = "editor")]
fn edit(file: Option<&Path>) -> ExitCode {
    quiet_device_select();
    match matgraph_editor::run(file) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => io_error(&e.to_string()),
    }
}

/// Built with `--no-default-features` (a headless build server): the editor is not in this binary.
#[cfg(not(feature = "editor"))]
fn edit(_file: Option<&Path>) -> ExitCode {
    io_error(
        "this matgraph was built without the editor: rebuild with the default features \
         (`cargo install matgraph` or `cargo build`, without --no-default-features)",
    )
}

/// Mesa's device-select Vulkan layer prints "error: XDG_RUNTIME_DIR is invalid or not set"
/// on headless machines while it probes for a display; wgpu chooses the adapter itself.
fn quiet_device_select() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none()
        && std::env::var_os("NODEVICE_SELECT").is_none()
    {
        // SAFETY: called from the main thread before anything here has started another thread.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
}

fn read_input(input: &str) -> Result<(String, String), String> {
    if input == "-" {
        let mut text = String::new();
        std::io::stdin()
            .read_to_string(&mut text)
            .map_err(|e| format!("cannot read standard input: {e}"))?;
        Ok(("<stdin>".into(), matgraph_graph::strip_bom(text)))
    } else {
        let bytes = std::fs::read(input).map_err(|e| format!("cannot read `{input}`: {e}"))?;
        let text = matgraph_graph::decode_text(bytes).map_err(|e| {
            format!(
                "`{input}` is not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            )
        })?;
        Ok((input.to_owned(), text))
    }
}

/// Where a material named `name` by [`read_input`] was read from: its subgraph paths are
/// relative to its file (to the current directory for standard input).
fn place(name: &str) -> matgraph_graph::check::Place {
    if name == "<stdin>" {
        matgraph_graph::check::Place::default()
    } else {
        matgraph_graph::check::Place::file(Path::new(name))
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
            print_stdout(&serde_json::to_string_pretty(&v).unwrap_or_default());
        }
    }
}

/// Prints a line to standard output; a closed pipe (`| head`) is not an error worth a panic.
fn print_stdout(text: &str) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{text}");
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

// The flags of `build` for one file, as parsed; a struct would only rename them.
#[allow(clippy::too_many_arguments)]
fn build(
    input: &str,
    output: Option<&str>,
    layout: Option<&Path>,
    target: TargetArg,
    stage: StageArg,
    options: &Options,
    format: Format,
    explain: bool,
) -> ExitCode {
    let (name, text) = match read_input(input) {
        Ok(x) => x,
        Err(e) => return io_error(&e),
    };
    let (result, mut diags) = matgraph_codegen::build_at(&text, &place(&name), options);
    if let Some((material, shader)) = &result
        && explain
    {
        eprint!("{}", explain_auto(material));
        eprint!("{}", explain_precision(material, shader, options));
    }
    if let Some((material, _)) = &result {
        texture_file_warnings(&mut diags, material, input);
    }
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
        Err(targets::TargetError::Unsupported(e)) => return io_error(&e),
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
        let (result, mut diags) = matgraph_codegen::build_at(&text, &place(&name), options);
        match &result {
            None => status = status.max(EXIT_MATERIAL),
            Some((material, _)) => texture_file_warnings(&mut diags, material, file),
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
        print_stdout(
            &serde_json::to_string_pretty(&serde_json::Value::Array(all_json)).unwrap_or_default(),
        );
    }
    ExitCode::from(status)
}

/// `build --explain`: each `"method": "auto"` node's candidates, cost and measured error.
fn explain_auto(material: &matgraph_graph::Material) -> String {
    if material.auto_methods().is_empty() {
        return "explain: no node has \"method\": \"auto\"\n".into();
    }
    let mut out = String::new();
    for a in material.auto_methods() {
        let node = &material.module().nodes[a.node as usize];
        out.push_str(&format!(
            "explain: node `{node}`: method auto, tolerance {:.6} ({:.2}/255): picked `{}` (error {:.6})\n",
            a.tolerance,
            a.tolerance * 255.0,
            a.picked,
            a.error
        ));
        for c in &a.candidates {
            out.push_str(&format!(
                "  {:<10} cost {:>5.1}  max error {:.6} ({:.2}/255){}\n",
                c.method,
                c.cost,
                c.error,
                c.error * 255.0,
                if c.error <= a.tolerance {
                    ""
                } else {
                    "  over the tolerance"
                }
            ));
        }
    }
    out
}

/// `build --explain`: auto precision's choice for each float value, its range and bound.
fn explain_precision(
    material: &matgraph_graph::Material,
    shader: &matgraph_codegen::Shader,
    options: &Options,
) -> String {
    let Some(a) = &shader.auto_precision else {
        let mode = material.effective_precision(options.precision).name();
        return format!("explain: precision {mode}\n");
    };
    let c = &a.choice;
    let (half, total) = matgraph_codegen::report::half_share(&a.material);
    let share = if total > 0.0 { half / total } else { 0.0 };
    let mut out = format!(
        "explain: precision auto, tolerance {:.6} ({:.2}/255): bound {:.6} ({:.2}/255) over the outputs, {:.0}% of the weighed operations in f16{}\n",
        c.tolerance,
        c.tolerance * 255.0,
        c.bound,
        c.bound * 255.0,
        share * 100.0,
        if options.shader_f16 {
            ""
        } else {
            " (recorded only: without --f16 the code is f32)"
        }
    );
    let module = material.module();
    for v in &c.values {
        let e = module.expr(v.value);
        let name = match e.origin.port {
            Some(p) => format!("{}.{p}", module.node_id(e.origin)),
            None => format!("{} (%{})", module.node_id(e.origin), v.value.0),
        };
        out.push_str(&format!(
            "  {:<28} {:<7} {} range [{:.4}, {:.4}] bound {:.3e}{}\n",
            name,
            e.ty.to_string(),
            if v.half { "f16" } else { "f32" },
            v.lo,
            v.hi,
            v.bound,
            v.why_f32.map(|w| format!("  ({w})")).unwrap_or_default()
        ));
    }
    out
}

/// `build` and `check`: a warning (W0301) for each texture default's file that cannot be opened,
/// relative to the material file `input`'s directory.
fn texture_file_warnings(
    diags: &mut Diagnostics,
    material: &matgraph_graph::Material,
    input: &str,
) {
    let base = matgraph_graph::files::base_dir(input);
    let mut w = matgraph_graph::files::check_texture_files(material.properties(), &base);
    w.locate(material.spans());
    diags.extend(w);
}

fn precision(p: PrecisionArg) -> Precision {
    match p {
        PrecisionArg::Declared => Precision::Declared,
        PrecisionArg::AllFloat => Precision::AllFloat,
        PrecisionArg::Strict => Precision::Strict,
        PrecisionArg::Auto => Precision::Auto,
    }
}

/// Splits `NAME=VALUE`.
fn name_value<'a>(flag: &str, arg: &'a str) -> Result<(&'a str, &'a str), String> {
    match arg.split_once('=') {
        Some((n, v)) if !n.is_empty() && !v.is_empty() => Ok((n, v)),
        _ => Err(format!("{flag} expects NAME=FILE, got `{arg}`")),
    }
}

/// The scene for the command-line options (defaults: `Scene::default()`).
fn render_scene(args: &RenderArgs) -> Result<matgraph_reference::scene::Scene, String> {
    use matgraph_reference::scene::{Light, Scene, normalize};
    let mut scene = Scene::default();
    if let Some(d) = args.light_dir {
        if d == [0.0; 3] {
            return Err("--light-dir must not be the zero vector".into());
        }
        scene.light = Light::Directional {
            towards: normalize(d),
        };
    }
    if let Some(p) = args.point_light {
        scene.light = Light::Point { position: p };
    }
    if let Some(c) = args.light_color {
        scene.light_color = c;
    }
    if let Some(a) = args.ambient {
        scene.ambient = a;
    }
    if let Some(e) = args.camera {
        if e == scene.target {
            return Err("--camera must not be at the origin (the camera looks at it)".into());
        }
        // look_at with up = +y degenerates when looking straight up or down.
        let d = matgraph_reference::scene::normalize(e);
        if d[0].abs() < 1e-9 && d[2].abs() < 1e-9 {
            return Err("--camera must not be straight above or below the origin".into());
        }
        scene.eye = e;
    }
    scene.time = args.time;
    Ok(scene)
}

/// The --texture and --cube files, then the files the texture defaults name (relative to the
/// material file) for properties without a flag, each decoded by its property's `srgb` flag. A
/// flag's file that cannot be loaded is an I/O error (exit 2); a default's is an error in the
/// material (E0301 at the property's default, exit 1), printed here.
fn render_textures(
    args: &RenderArgs,
    material: &matgraph_graph::Material,
    name: &str,
    text: &str,
) -> Result<matgraph_preview::Textures, ExitCode> {
    let mut textures = flag_textures(args, material).map_err(|e| io_error(&e))?;
    let mut diags = textures.load_defaults(material, &matgraph_graph::files::base_dir(&args.input));
    if !diags.is_empty() {
        diags.locate(material.spans());
        print_diagnostics(name, text, &diags, args.format);
        return Err(ExitCode::from(EXIT_MATERIAL));
    }
    Ok(textures)
}

/// Reads the --texture and --cube files, decoded by each property's `srgb` flag.
fn flag_textures(
    args: &RenderArgs,
    material: &matgraph_graph::Material,
) -> Result<matgraph_preview::Textures, String> {
    let mut textures = matgraph_preview::Textures::with_sky();
    let srgb_of = |name: &str| {
        material
            .properties()
            .iter()
            .find(|p| p.name == name)
            .map(|p| p.srgb)
            .unwrap_or(true)
    };
    for arg in &args.textures {
        let (name, file) = name_value("--texture", arg)?;
        if textures.images.contains_key(name) {
            return Err(format!("--texture gives `{name}` twice"));
        }
        let t = matgraph_preview::load_png(Path::new(file), srgb_of(name))
            .map_err(|e| e.to_string())?;
        textures.images.insert(name.to_owned(), t);
    }
    for arg in &args.cubes {
        let (name, files) = name_value("--cube", arg)?;
        if textures.cubes.contains_key(name) {
            return Err(format!("--cube gives `{name}` twice"));
        }
        let files: Vec<&str> = files.split(',').collect();
        if files.len() != 6 {
            return Err(format!(
                "--cube {name}= needs six files separated by commas (+X,-X,+Y,-Y,+Z,-Z), got {}",
                files.len()
            ));
        }
        let c = matgraph_preview::load_cube(&files, srgb_of(name)).map_err(|e| e.to_string())?;
        textures.cubes.insert(name.to_owned(), c);
    }
    textures.check(material).map_err(|e| e.to_string())?;
    Ok(textures)
}

fn render(args: &RenderArgs) -> ExitCode {
    use matgraph_reference::scene::MeshKind;
    let (name, text) = match read_input(&args.input) {
        Ok(x) => x,
        Err(e) => return io_error(&e),
    };
    if matches!(args.format, Format::Json) && args.output == "-" {
        return io_error(
            "with --format json the diagnostics use standard output: give the image a file with -o",
        );
    }
    let scene = match render_scene(args) {
        Ok(s) => s,
        Err(e) => return io_error(&e),
    };
    let precision = precision(args.precision);
    // Mesa's device-select Vulkan layer prints "error: XDG_RUNTIME_DIR is invalid or not set"
    // on headless machines while it probes for a display; wgpu chooses the adapter itself.
    if std::env::var_os("XDG_RUNTIME_DIR").is_none()
        && std::env::var_os("NODEVICE_SELECT").is_none()
    {
        // SAFETY: the main thread, before anything here has started another thread.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }

    let mesh = match args.mesh {
        MeshArg::Sphere => MeshKind::Sphere,
        MeshArg::Cube => MeshKind::Cube,
        MeshArg::Plane => MeshKind::Plane,
    };
    let mut scene = scene;
    scene.model = matgraph_reference::scene::Scene::model_for(mesh);
    if args.reference {
        return render_reference(args, &name, &text, &scene, mesh, precision);
    }

    let mut renderer = match matgraph_preview::Renderer::new() {
        Ok(r) => r,
        Err(e) => {
            // Still report the material's own errors: they need no GPU.
            let options = Options {
                shader_f16: false,
                precision,
                ..Default::default()
            };
            let (result, diags) = matgraph_codegen::build_at(&text, &place(&name), &options);
            print_diagnostics(&name, &text, &diags, args.format);
            if result.is_none() {
                return ExitCode::from(EXIT_MATERIAL);
            }
            return io_error(&e.to_string());
        }
    };
    // Built for the light the scene has (a directional light costs nothing per pixel).
    let options = Options {
        shader_f16: renderer.shader_f16(),
        precision,
        light: scene.light_kind(),
    };
    let (result, diags) = matgraph_codegen::build_at(&text, &place(&name), &options);
    print_diagnostics(&name, &text, &diags, args.format);
    let Some((material, shader)) = result else {
        return ExitCode::from(EXIT_MATERIAL);
    };
    let textures = match render_textures(args, &material, &name, &text) {
        Ok(t) => t,
        Err(code) => return code,
    };
    if let Err(e) = renderer.set_material(&material, &shader, &textures) {
        eprintln!("error: {e}");
        return ExitCode::from(match e {
            matgraph_preview::PreviewError::Gpu(_) => EXIT_MATERIAL,
            _ => EXIT_IO,
        });
    }
    renderer.set_mesh(mesh);
    renderer.set_scene(&scene);
    let image = match renderer.render(args.size, args.size) {
        Ok(i) => i,
        Err(e) => return io_error(&e.to_string()),
    };
    write_png(&args.output, &image)
}

/// `render --reference`: the same scene drawn by the CPU reference evaluator in f64.
fn render_reference(
    args: &RenderArgs,
    name: &str,
    text: &str,
    scene: &matgraph_reference::scene::Scene,
    mesh: matgraph_reference::scene::MeshKind,
    precision: Precision,
) -> ExitCode {
    use matgraph_reference::{self as reference, Setup};
    let options = Options {
        shader_f16: false,
        precision,
        light: scene.light_kind(),
    };
    let (result, diags) = matgraph_codegen::build_at(text, &place(name), &options);
    print_diagnostics(name, text, &diags, args.format);
    let Some((material, _)) = result else {
        return ExitCode::from(EXIT_MATERIAL);
    };
    // A custom function the CPU evaluator cannot run: say so, never draw a wrong image.
    if let Some(why) = material.cpu_blocker(&material.roots().handles()) {
        eprintln!("error: `render --reference` cannot draw `{name}`: {why}");
        return ExitCode::from(EXIT_MATERIAL);
    }
    let textures = match render_textures(args, &material, name, text) {
        Ok(t) => t,
        Err(code) => return code,
    };
    // The same texel data the GPU would upload; cubes without a file get the sky, as there.
    let per_property = textures.for_reference(&material);
    let m = mesh.mesh();
    let setup = Setup {
        scene,
        mesh: &m,
        width: args.size,
        height: args.size,
        values: &[],
        textures: &per_property,
        emulation: matgraph_graph::eval::Emulation::EXACT,
    };
    let image = reference::render(&material, &setup);
    let Some(image) = image::RgbaImage::from_raw(args.size, args.size, image.to_srgb8()) else {
        return io_error("internal error: reference image has the wrong size");
    };
    write_png(&args.output, &image)
}

fn write_png(output: &str, image: &image::RgbaImage) -> ExitCode {
    let png = match matgraph_preview::encode_png(image) {
        Ok(p) => p,
        Err(e) => return io_error(&e.to_string()),
    };
    if let Err(e) = write_output(Some(output), &png) {
        return io_error(&e);
    }
    ExitCode::SUCCESS
}
