//! `custom_wgsl`: hand-written WGSL as a node (spec section 10). Its ports are declared by the
//! node itself (`inputs`, `outputs`: names to Cg types); [`CUSTOM`] is what the catalog lists,
//! and checking a node gives it [`with_declared_ports`]. The function is carried to the backends
//! as [`CustomFn`](crate::ir::custom::CustomFn): code generation wraps, parses and validates it.

use super::{Category, Failed, NodeDef, OutputKind, SettingDef, SettingKind};
use crate::diag::{Diagnostic, codes};
use crate::format::{NodeDecl, SettingValue};
use crate::ir::Op;
use crate::ir::custom::{CustomFn, FnRef, Source};
use crate::json::escape_token;
use crate::types::Type;
use std::sync::Arc;

pub const OP: &str = "custom_wgsl";

const fn text(name: &'static str) -> SettingDef {
    SettingDef {
        name,
        kind: SettingKind::Text,
        required: false,
        default: None,
    }
}

const fn ports(name: &'static str) -> SettingDef {
    SettingDef {
        name,
        kind: SettingKind::Ports,
        required: true,
        default: None,
    }
}

pub static CUSTOM: NodeDef = NodeDef {
    op: OP,
    category: Category::Math,
    doc: "Hand-written WGSL: `inputs` and `outputs` declare the ports (names to Cg types; one \
          output), and `body` the statements of the function (its parameters are the inputs), \
          or `code` whole functions with `entry` naming the one to call. Cg type names are WGSL \
          aliases inside it (`half` is f16 or f32 as the precision mode makes it); it cannot \
          declare bindings or entry points.",
    inputs: &[],
    outputs: &[],
    settings: &[
        ports("inputs"),
        ports("outputs"),
        text("body"),
        text("code"),
        text("entry"),
    ],
    float_only: false,
    output: OutputKind::None,
    lower,
};

pub(super) const DEFS: &[&NodeDef] = &[&CUSTOM];

pub fn is_custom(def: &NodeDef) -> bool {
    def.op == OP
}

/// The node's definition with the ports it declares (inputs required, one typed output), or
/// the errors of its declaration, located at each entry.
pub fn with_declared_ports(decl: &NodeDecl) -> Result<&'static NodeDef, Vec<Diagnostic>> {
    let mut errors = Vec::new();
    let mut read = |field: &str| -> Vec<(String, Type)> {
        let Some(SettingValue::Ports(entries)) = decl.setting(field) else {
            // Missing or of the wrong shape: reported by the settings.
            return Vec::new();
        };
        let mut out = Vec::new();
        for (name, ty) in entries {
            let at = format!("{}/{field}/{}", decl.pointer(), escape_token(name));
            let err = |m: String| {
                Diagnostic::error(codes::BAD_SETTING, m)
                    .at(&at)
                    .node(&decl.id)
            };
            if !crate::ident::is_identifier(name) {
                errors.push(err(format!("`{name}` is not an identifier")).at_key());
                continue;
            }
            match Type::parse(ty) {
                Some(t) if t.is_vector_or_scalar() || matches!(t, Type::Matrix { .. }) => {
                    out.push((name.clone(), t))
                }
                _ => errors.push(err(format!("`{ty}` is not a value type")).note(
                    "ports take Cg value types: float, half3, fixed4, int2, bool, float4x4, ...",
                )),
            }
        }
        out
    };
    let inputs = read("inputs");
    let outputs = read("outputs");
    if decl.setting("outputs").is_some() && outputs.len() != 1 && errors.is_empty() {
        errors.push(
            Diagnostic::error(
                codes::BAD_SETTING,
                format!(
                    "a custom function has one output; this one declares {}",
                    outputs.len()
                ),
            )
            .at(format!("{}/outputs", decl.pointer()))
            .node(&decl.id)
            .note("split it into one node per output (each can call the same helper in `code`)"),
        );
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let inputs: Vec<(String, Type, bool)> = inputs.into_iter().map(|(n, t)| (n, t, true)).collect();
    let outputs: Vec<(String, Option<Type>)> =
        outputs.into_iter().map(|(n, t)| (n, Some(t))).collect();
    Ok(super::with_ports(&CUSTOM, &inputs, &outputs))
}

/// The definition with the ports a node's JSON declares (the editor reads nodes as JSON), or
/// `None` while its declaration has an error.
pub fn from_json(node: &serde_json::Value) -> Option<&'static NodeDef> {
    let ports = |field: &str| -> Option<Vec<(String, Type)>> {
        node.get(field)?
            .as_object()?
            .iter()
            .map(|(name, ty)| {
                let t = Type::parse(ty.as_str()?)?;
                crate::ident::is_identifier(name).then(|| (name.clone(), t))
            })
            .collect()
    };
    let inputs: Vec<(String, Type, bool)> = ports("inputs")?
        .into_iter()
        .map(|(n, t)| (n, t, true))
        .collect();
    let outputs: Vec<(String, Option<Type>)> = ports("outputs")?
        .into_iter()
        .map(|(n, t)| (n, Some(t)))
        .collect();
    Some(super::with_ports(&CUSTOM, &inputs, &outputs))
}

fn lower(ctx: &mut super::NodeCtx) -> Result<(), Failed> {
    let Some(output) = ctx.def.outputs.first() else {
        return Err(Failed); // reported with the declaration
    };
    let super::OutputType::Concrete(out_ty) = output.ty else {
        return Err(Failed);
    };
    let source = match (
        ctx.setting_str("body"),
        ctx.setting_str("code"),
        ctx.setting_str("entry"),
    ) {
        (Some(body), None, None) => Source::Body(body.to_owned()),
        (None, Some(code), Some(entry)) => Source::Code {
            code: code.to_owned(),
            entry: entry.to_owned(),
        },
        (None, Some(_), None) => {
            return Err(ctx.error(
                codes::MISSING_FIELD,
                "",
                "`code` needs `entry`: the name of the function of `code` to call",
            ));
        }
        (Some(_), Some(_), _) | (Some(_), None, Some(_)) => {
            return Err(ctx.setting_error(
                "body",
                "a custom function has either `body`, or `code` and `entry`, not both",
            ));
        }
        (None, None, _) => {
            return Err(ctx.error(
                codes::MISSING_FIELD,
                "",
                "a custom function needs `body` (its statements) or `code` and `entry`",
            ));
        }
    };
    let params: Vec<(String, Type)> = ctx
        .def
        .inputs
        .iter()
        .map(|p| match p.ty {
            super::PortType::Concrete(t) => (p.name.to_owned(), t),
            _ => (p.name.to_owned(), Type::FLOAT),
        })
        .collect();
    let args: Vec<_> = (0..params.len()).map(|i| ctx.inputs[i]).collect();
    let Some(args) = args.into_iter().collect::<Option<Vec<_>>>() else {
        return Err(Failed);
    };
    let node = ctx.b.current_node();
    let name = ctx.b.module.nodes[node as usize].clone();
    let mut f = CustomFn::new(
        name,
        ctx.decl.pointer(),
        params,
        (output.name.to_owned(), out_ty),
        source,
    );
    f.file = ctx.b.file.clone();
    let h = ctx.b.add(Op::Custom(FnRef(Arc::new(f)), args), None);
    ctx.set_output(output.name, h);
    Ok(())
}
