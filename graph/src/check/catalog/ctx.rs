//! [`NodeCtx`]: what a node's `lower` function sees: its converted inputs, its checked
//! settings, the properties and the IR builder.

use super::{Failed, NodeDef};
use crate::diag::{Code, Diagnostic, codes};
use crate::format::{NodeDecl, PropertyDecl, SettingValue, SourceDecl};
use crate::ir::Handle;
use crate::lower::Builder;
use crate::types::Type;

/// What a property of a subgraph being inlined stands for: a value the using node computed, or
/// a property of the material read where the subgraph first reads it (a plain `@name` of the
/// port's type), so that the module reads it where the nodes written in place would.
#[derive(Copy, Clone, Debug)]
pub enum Binding {
    Value(Handle),
    /// The material's property (its index and type).
    Read(u32, Type),
}

impl Binding {
    /// The value: a read of the property is made (once: the builder shares it) on first use.
    pub fn get(self, b: &mut Builder) -> Handle {
        match self {
            Binding::Value(h) => h,
            Binding::Read(i, ty) => b.add(crate::ir::Op::Property(i), Some(ty)),
        }
    }
}

/// What a node's `lower` sees: its coerced inputs, settings, and the builder.
pub struct NodeCtx<'a> {
    pub def: &'static NodeDef,
    pub decl: &'a NodeDecl,
    /// The node's settings, checked against `def.settings` (a type setting parsed to its type,
    /// a literal setting read as a literal); the ones written with a bad value are left out
    /// (and reported).
    pub settings: &'a [(&'static str, SettingValue)],
    pub b: &'a mut Builder,
    /// Per `def.inputs`, after conversion; `None` for an open optional input.
    pub inputs: Vec<Option<Handle>>,
    /// The unified generic type, when the node has generic ports.
    pub generic: Option<Type>,
    /// Per `def.outputs`.
    pub outputs: Vec<Option<Handle>>,
    pub diags: &'a mut Vec<Diagnostic>,
    pub properties: &'a [PropertyDecl],
    /// In a subgraph being inlined: the values its properties are bound to (the using node's
    /// inputs); a property is then read through [`NodeCtx::property`].
    pub bindings: Option<&'a [Binding]>,
    /// Set by output nodes.
    pub roots: &'a mut crate::Roots,
}

impl NodeCtx<'_> {
    fn setting(&self, name: &str) -> Option<&SettingValue> {
        self.settings
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, v)| v)
    }

    /// The value at input `name`. Panics only on a catalog bug (a name that is not a port).
    pub fn input(&self, name: &str) -> Handle {
        self.input_opt(name)
            .unwrap_or_else(|| panic!("`{}` lowers `{name}` without a value", self.def.op))
    }

    pub fn input_opt(&self, name: &str) -> Option<Handle> {
        let i = self.def.inputs.iter().position(|p| p.name == name)?;
        self.inputs[i]
    }

    pub fn is_connected(&self, name: &str) -> bool {
        self.decl.inputs.iter().any(|(p, _)| p == name)
    }

    pub fn setting_str(&self, name: &str) -> Option<&str> {
        match self.setting(name) {
            Some(SettingValue::Str(s)) => Some(s),
            _ => self.def.setting(name).and_then(|s| s.default),
        }
    }

    pub fn setting_number(&self, name: &str) -> Option<f64> {
        match self.setting(name) {
            Some(SettingValue::Number(x)) => Some(*x),
            _ => self
                .def
                .setting(name)
                .and_then(|s| s.default)
                .and_then(|d| d.parse().ok()),
        }
    }

    pub fn setting_type(&self, name: &str) -> Option<Type> {
        match self.setting(name) {
            Some(SettingValue::Type(t)) => Some(*t),
            _ => None,
        }
    }

    pub fn setting_literal(&self, name: &str) -> Option<&SourceDecl> {
        match self.setting(name) {
            Some(SettingValue::Literal(l)) => Some(l),
            _ => None,
        }
    }

    pub fn set_output(&mut self, name: &'static str, h: Handle) {
        let i = self
            .def
            .outputs
            .iter()
            .position(|p| p.name == name)
            .expect("catalog bug: unknown output");
        self.b.name_output(h, name);
        self.outputs[i] = Some(h);
    }

    /// The value of property `index`: its binding inside a subgraph, else a read of it.
    pub fn property(&mut self, index: usize) -> Handle {
        match self.bindings {
            Some(bound) => bound[index].get(self.b),
            None => {
                let ty = self.properties[index].value_type();
                self.b.add(crate::ir::Op::Property(index as u32), Some(ty))
            }
        }
    }

    /// Sets the single output `out`.
    pub fn out(&mut self, h: Handle) -> Result<(), Failed> {
        self.set_output("out", h);
        Ok(())
    }

    /// Reports an error on this node (at `pointer_suffix` below the node, e.g. `/mask`).
    pub fn error(
        &mut self,
        code: Code,
        pointer_suffix: &str,
        message: impl Into<String>,
    ) -> Failed {
        self.diags.push(
            Diagnostic::error(code, message)
                .at(format!("{}{pointer_suffix}", self.decl.pointer()))
                .node(&self.decl.id),
        );
        Failed
    }

    pub fn setting_error(&mut self, setting: &str, message: impl Into<String>) -> Failed {
        self.error(codes::BAD_SETTING, &format!("/{setting}"), message)
    }
}
