//! Whether a wire may be drawn, and why not, in the compiler's own words.
//!
//! The editor asks before it connects (to refuse a dropped wire and say why on hover), so the
//! answer must be the one the compiler would give. It is found in two passes:
//! 1. statically, from the catalog: both nodes and ports exist, the wire closes no cycle, the
//!    swizzle fits, and the source's type converts into the port by [`conversion`] (section 2).
//!    The source's type is the catalog's for a concrete output; for a generic or computed output
//!    it is read from the current document's checked [`Material`](crate::Material), so it is
//!    unknown (and not refused here) when the document does not compile or the node is dead.
//! 2. exactly, when the first pass passes: the document with the wire is compiled and any
//!    error at the target port is the answer. This settles generic ports (a `T` input takes the
//!    node's unified type). A dead target node is not lowered by the compiler, so for a wire
//!    into a node that reaches no output only the first pass applies: approximate, never wrong
//!    about what it refuses.
//!
//! Cost: up to two compiles of the document; the editor should ask once per (wire, revision),
//! not every frame.

use super::Doc;
use super::command::unknown_input;
use super::doc::{InPort, Input, OutPort};
use crate::catalog::{self, InputDef, NodeDef, OutputType, PortType};
use crate::diag::Severity;
use crate::source::parse_swizzle;
use crate::types::{Conversion, Type, conversion};
use serde_json::Value;

/// What a wire the editor may draw carries.
#[derive(Clone, Debug, PartialEq)]
pub struct WireCheck {
    /// The type the wire carries (after its swizzle), when known.
    pub carries: Option<Type>,
    /// The input port's type, when it is concrete.
    pub port: Option<Type>,
    /// How the value converts into the port, when both are known: the editor marks implicit
    /// broadcasts and truncations on the wire.
    pub conversion: Option<Conversion>,
    /// Warnings the compiler gives for this wire (a truncation), to show on hover.
    pub warnings: Vec<String>,
}

impl Doc {
    /// Whether `from -> to` may be connected: `Ok` with what the wire carries, or the reason it
    /// may not, as the compiler words it.
    pub fn can_connect(&self, from: &OutPort, to: &InPort) -> Result<WireCheck, String> {
        let port_ty = self.check_ports(from, to)?;
        if self.reaches(&to.node, &from.node) {
            return Err(self.cycle_message(from, to));
        }
        let source = from.source();
        let carries = self.source_type(from)?;
        let mut check = WireCheck {
            carries,
            port: match port_ty {
                PortType::Concrete(t) => Some(t),
                _ => None,
            },
            conversion: None,
            warnings: Vec::new(),
        };
        if let Some(t) = carries {
            match port_ty {
                PortType::Concrete(p) => {
                    let conv = conversion(t, p);
                    if conv == Conversion::Error {
                        return Err(mismatch(&source, t, p, &to.port, &to.node));
                    }
                    check.conversion = Some(conv);
                }
                PortType::Generic | PortType::Generic3 if !t.is_numeric_vector() => {
                    return Err(format!(
                        "input `{}` takes a numeric scalar or vector, found {t}",
                        to.port
                    ));
                }
                PortType::Any if t.is_resource() => {
                    return Err(format!("`{}` takes a value, not a {t}", to.port));
                }
                _ => {}
            }
        }
        // The exact pass: compile the document with the wire.
        let mut trial = self.clone();
        if let Some(Value::Object(node)) = trial.nodes.get_mut(&to.node) {
            let ins = node
                .entry("in")
                .or_insert_with(|| Value::Object(Default::default()));
            if let Value::Object(ins) = ins {
                ins.insert(to.port.clone(), Value::String(source.clone()));
            }
        }
        let (_, diags) = trial.compile();
        for d in &diags.0 {
            if d.node.as_deref() != Some(&to.node) || d.port.as_deref() != Some(&to.port) {
                continue;
            }
            match d.severity {
                Severity::Error => return Err(d.message.clone()),
                _ => check.warnings.push(d.message.clone()),
            }
        }
        Ok(check)
    }

    /// Both ends exist and are known nodes with these ports; the input port's type.
    pub(crate) fn check_ports(&self, from: &OutPort, to: &InPort) -> Result<PortType, String> {
        let def_of = |id: &str| {
            let n = self.node(id).ok_or_else(|| format!("no node `{id}`"))?;
            n.def().ok_or_else(|| {
                n.problem()
                    .unwrap_or_else(|| format!("node `{id}` is a placeholder"))
            })
        };
        let to_def = def_of(&to.node)?;
        let Some(input) = to_def.input(&to.port) else {
            return Err(unknown_input(to_def, &to.port));
        };
        let from_def = def_of(&from.node)?;
        if from_def.outputs.is_empty() {
            return Err(format!(
                "`{}` is a `{}` node, which has no outputs",
                from.node, from_def.op
            ));
        }
        if let Some(p) = &from.port
            && from_def.output_port(p).is_none()
        {
            let names: Vec<&str> = from_def.outputs.iter().map(|o| o.name).collect();
            return Err(format!(
                "`{}` has no output `{p}`; its outputs are: {}",
                from.node,
                names.join(", ")
            ));
        }
        Ok(input.ty)
    }

    /// The type a source carries after its swizzle, when it can be known without compiling a
    /// wire: the catalog's for concrete outputs, else the checked material's.
    fn source_type(&self, from: &OutPort) -> Result<Option<Type>, String> {
        let Some(def) = self.node(&from.node).and_then(|n| n.def()) else {
            return Ok(None);
        };
        // `node.x`: a port when the node has an output `x` (as the compiler reads it).
        let (port, swizzle) = match (&from.port, &from.swizzle) {
            (None, Some(s)) if def.output_port(s).is_some() => (Some(s.as_str()), None),
            (p, s) => (p.as_deref(), s.as_deref()),
        };
        let out = match port {
            Some(p) => def.output_port(p),
            None => def.outputs.first(),
        };
        let ty = match out.map(|o| o.ty) {
            Some(OutputType::Concrete(t)) => Some(t),
            _ => self
                .compile()
                .0
                .and_then(|m| m.output_type(&from.node, port)),
        };
        match (ty, swizzle) {
            (Some(t), Some(mask)) => {
                let idx = parse_swizzle(mask, t)
                    .map_err(|e| format!("bad swizzle in `{}`: {e}", from.source()))?;
                let elem = t.elem().unwrap_or(crate::types::Elem::Float);
                Ok(Some(Type::vector(elem, idx.len() as u8)))
            }
            (t, _) => Ok(t),
        }
    }

    /// The compiler's cycle message for the loop the wire would close: every node on a path
    /// from `to` down to `from`, in document order.
    fn cycle_message(&self, from: &OutPort, to: &InPort) -> String {
        let mut members: Vec<(usize, &str)> = self
            .nodes
            .keys()
            .enumerate()
            .filter(|(_, id)| {
                id.as_str() == from.node
                    || id.as_str() == to.node
                    || (self.reaches(&to.node, id) && self.reaches(id, &from.node))
            })
            .map(|(i, id)| (i, id.as_str()))
            .collect();
        members.sort_unstable();
        let names: Vec<String> = members.iter().map(|(_, n)| format!("`{n}`")).collect();
        format!("the graph has a cycle through {}", names.join(", "))
    }

    /// The wire at input `to`, if it holds one.
    pub fn wire_at(&self, to: &InPort) -> Option<OutPort> {
        match self.input(to)? {
            Input::Wire(w) => Some(w),
            _ => None,
        }
    }
}

fn mismatch(source: &str, from: Type, to: Type, port: &str, node: &str) -> String {
    // The same words as the checker's `convert_to_port`.
    let hint = match (from, to) {
        (Type::Vector { width: fw, .. }, Type::Vector { width: tw, .. }) if fw < tw && fw > 1 => {
            " (a narrower vector never widens implicitly: use `append` or `combine`)"
        }
        _ if from.is_resource() || to.is_resource() => " (textures go only into texture ports)",
        _ => "",
    };
    format!("`{source}` is {from}, but input `{port}` of `{node}` takes {to}{hint}")
}

/// The catalog's input ports that a value of type `ty` may be wired into, in catalog order: the
/// add-node menu of a wire dropped on empty space. Concrete ports by the section 2 conversion,
/// generic ports for numeric scalars and vectors, `Any` ports for any value but a resource.
/// Static, like the first pass of [`Doc::can_connect`]: a generic node's other inputs may
/// still make the wire a truncation.
pub fn ports_accepting(ty: Type) -> Vec<(&'static NodeDef, &'static InputDef)> {
    catalog::all()
        .iter()
        .flat_map(|def| def.inputs.iter().map(move |p| (*def, p)))
        .filter(|(_, p)| match p.ty {
            PortType::Concrete(t) => conversion(ty, t) != Conversion::Error,
            PortType::Generic | PortType::Generic3 => ty.is_numeric_vector(),
            PortType::Any => !ty.is_resource(),
        })
        .collect()
}
