//! matgraph code generation: checked [`Material`] -> a naga module built from the IR and
//! validated, the WGSL text written from it by naga, naga's other targets from the same module,
//! and the uniform layout report.
//!
//! [`build`] is the whole pipeline from text; [`generate`] starts from a checked material. Every
//! module is validated by naga before it is returned: a material that type-checked but fails
//! validation is a matgraph bug, reported as error E0900 naming the node behind the failing line.

pub mod build;
pub mod custom;
pub mod custom_eval;
pub mod fs;
pub mod layout;
pub mod naga_module;
pub mod names;
pub mod plan;
pub mod report;
pub mod rust;
pub mod scalar;
pub mod schema;
pub mod targets;
pub mod wgsl;

pub use matgraph_graph::LightKind;
use matgraph_graph::Material;
use matgraph_graph::diag::{Diagnostic, Diagnostics, codes};
pub use matgraph_graph::eval::Precision;
pub use plan::{Interface, VertexTerm};

/// Code generation settings.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Default)]
pub struct Options {
    /// The target has `shader-f16`: half (and fixed) become f16 with `enable f16;`.
    pub shader_f16: bool,
    pub precision: Precision,
    /// The scene's light kind (spec section 6). Read where material text is compiled
    /// ([`build`], the folder builds of [`build::compile_dir_with`]); [`generate`] takes a
    /// material already compiled for its light (`Material::settings`).
    pub light: LightKind,
}

/// A validated shader module.
#[derive(Clone)]
pub struct Shader {
    pub wgsl: String,
    pub module: naga::Module,
    pub info: naga::valid::ModuleInfo,
    pub layout: layout::Layout,
    pub interface: Interface,
    /// In auto precision: the choice and the material's retyped form that the module was
    /// built from (what the reference evaluates to emulate this shader).
    pub auto_precision: Option<AutoPrecision>,
}

/// What auto precision chose for a shader.
#[derive(Clone, Debug)]
pub struct AutoPrecision {
    pub choice: matgraph_graph::precision::Choice,
    /// The material with each value in its chosen precision (`Material::with_auto_precision`).
    pub material: Material,
}

impl Shader {
    /// The JSON layout report (spec section 8, `--layout`).
    pub fn layout_report(&self, material: &Material) -> serde_json::Value {
        report::layout_report(
            material,
            &self.layout,
            &self.interface,
            self.auto_precision.as_ref(),
        )
    }

    /// The material this shader computes: `material` itself, or in auto precision its
    /// retyped form (for the reference's emulation of the shader).
    pub fn computed<'m>(&'m self, material: &'m Material) -> &'m Material {
        self.auto_precision
            .as_ref()
            .map_or(material, |a| &a.material)
    }
}

/// Emits and validates WGSL for a checked material.
pub fn generate(material: &Material, options: &Options) -> Result<Shader, Diagnostics> {
    generate_split_at(material, options, naga_module::SPLIT_LOCALS)
}

/// [`generate`], splitting each stage with more than `locals` locals into part functions (see
/// `naga_module`); `usize::MAX` never splits. For tests and benchmarks of the split.
pub fn generate_split_at(
    material: &Material,
    options: &Options,
    locals: usize,
) -> Result<Shader, Diagnostics> {
    names::check(material)?;
    // The declared mode defers to the document's `"precision"`.
    let options = &Options {
        precision: material.effective_precision(options.precision),
        ..*options
    };
    // The strict mode's fixed quantisation is IR, as the reference evaluates it; auto
    // precision's choice is the material's retyped form.
    let derived;
    let mut auto_choice = None;
    let material = match options.precision {
        Precision::Strict => {
            derived = material.with_fixed_quantized();
            &derived
        }
        Precision::Auto => {
            let (m, choice) = material.with_auto_precision(None);
            auto_choice = Some(choice);
            derived = m;
            &derived
        }
        _ => material,
    };
    // What the module declares, worked out once; the module is built from it and the IR.
    let mut plan = plan::plan(material, options);
    // Custom functions: each parsed and validated on its own, its errors located in the
    // document; the CPU evaluator gets an interpreter of each (or the reason it cannot). One
    // that computes in f16 makes the module enable it.
    plan.customs = custom::compile_all(material, plan.use_f16)?;
    for (f, compiled) in &plan.customs {
        plan.interface.uses_f16 |= custom::uses_f16(compiled);
        f.set_cpu(custom_eval::interpreter(compiled));
    }
    let module = naga_module::build(material, options, &plan, locals).map_err(|e| {
        let node = &material.module().nodes[e.node as usize];
        let mut d = Diagnostics::default();
        d.push(
            Diagnostic::error(codes::NOT_FINITE, format!("node `{node}`: {}", e.message))
                .node(node)
                .at(format!("/nodes/{node}")),
        );
        d
    })?;
    let info = validate_module(&module, options.shader_f16).map_err(|e| {
        let node = e
            .spans()
            .find_map(|(span, _)| naga_module::node_of_span(*span, material.module()))
            .map(|n| material.module().nodes[n as usize].clone());
        // The chain of causes (the spans are IR indices, not text positions).
        let mut msg = e.as_inner().to_string();
        let mut cause = std::error::Error::source(e.as_inner());
        while let Some(c) = cause {
            msg.push_str(&format!(": {c}"));
            cause = c.source();
        }
        internal_error(&msg, node)
    })?;
    // The text is written from the validated module: what is shipped is what was validated.
    let wgsl = wgsl::write(material, &plan.layout, &module, &info)
        .map_err(|e| internal_error(&format!("naga's WGSL writer: {e}"), None))?;
    Ok(Shader {
        wgsl,
        module,
        info,
        layout: plan.layout,
        interface: plan.interface,
        auto_precision: auto_choice.map(|choice| AutoPrecision {
            choice,
            material: material.clone(),
        }),
    })
}

/// E0900: the generated module does not validate (a matgraph bug), naming the node behind the
/// failing expression where known.
fn internal_error(msg: &str, node: Option<String>) -> Diagnostics {
    let mut d = Diagnostic::error(
        codes::INTERNAL,
        format!("internal compiler error: the generated WGSL does not validate: {msg}"),
    )
    .note("this is a matgraph bug, not a problem with the material; please report it with the material file");
    if let Some(node) = node {
        d = d.node(&node).at(format!("/nodes/{node}"));
        d.message
            .push_str(&format!(" (generated for node `{node}`)"));
    }
    let mut ds = Diagnostics::default();
    ds.push(d);
    ds
}

/// Validates a module built from the IR.
pub fn validate_module(
    module: &naga::Module,
    shader_f16: bool,
) -> Result<naga::valid::ModuleInfo, Box<naga::WithSpan<naga::valid::ValidationError>>> {
    let mut caps = naga::valid::Capabilities::default();
    if shader_f16 {
        caps |= naga::valid::Capabilities::SHADER_FLOAT16;
    }
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps)
        .validate(module)
        .map_err(Box::new)
}

/// Parses and validates WGSL text with naga (what `generate` did before it built the module
/// from the IR; the tests and the benchmark still use it on the text). On failure: the message
/// and the offending source line.
pub fn validate(
    wgsl: &str,
    shader_f16: bool,
) -> Result<(naga::Module, naga::valid::ModuleInfo), (String, Option<String>)> {
    let module = naga::front::wgsl::parse_str(wgsl).map_err(|e| {
        let line = e
            .location(wgsl)
            .and_then(|l| wgsl.lines().nth(l.line_number as usize - 1))
            .map(str::to_owned);
        (e.emit_to_string(wgsl), line)
    })?;
    let mut caps = naga::valid::Capabilities::default();
    if shader_f16 {
        caps |= naga::valid::Capabilities::SHADER_FLOAT16;
    }
    let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps)
        .validate(&module)
        .map_err(|e| {
            let line = e
                .spans()
                .next()
                .map(|(span, _)| span.location(wgsl))
                .and_then(|l| wgsl.lines().nth(l.line_number as usize - 1))
                .map(str::to_owned);
            (e.emit_to_string(wgsl), line)
        })?;
    Ok((module, info))
}

/// The whole pipeline from material text: parse, check, emit, validate. Diagnostics (warnings
/// included) come back either way.
/// Subgraph paths are relative to the current directory: [`build_at`] names the file.
pub fn build(text: &str, options: &Options) -> (Option<(Material, Shader)>, Diagnostics) {
    build_at(text, &matgraph_graph::check::Place::default(), options)
}

/// [`build`] for text read from `place` (`Place::file(path)`): subgraph paths are relative to
/// that file's folder.
pub fn build_at(
    text: &str,
    place: &matgraph_graph::check::Place,
    options: &Options,
) -> (Option<(Material, Shader)>, Diagnostics) {
    let settings = matgraph_graph::Settings {
        light: options.light,
    };
    let (material, mut diags) = matgraph_graph::compile_at(text, place, &settings);
    let Some(material) = material else {
        return (None, diags);
    };
    match generate(&material, options) {
        Ok(shader) => (Some((material, shader)), diags),
        Err(errs) => {
            let mut errs = errs;
            errs.locate(material.spans());
            diags.extend(errs);
            (None, diags)
        }
    }
}
