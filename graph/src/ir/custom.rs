//! Custom WGSL functions (spec section 10): what a `custom_wgsl` node declares, as the IR
//! carries it to the backends. The graph crate does not read WGSL: code generation parses and
//! validates the function (and reports its errors inside the document's string), and gives the
//! CPU evaluator an interpreter of it ([`CpuEval`]) where it can, or the reason it cannot.

use crate::types::Type;
use std::sync::{Arc, OnceLock};

/// The function's source, as written.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Source {
    /// `body`: the statements of the function, which the compiler wraps.
    Body(String),
    /// `code`: whole functions (helpers too), and `entry`, the one the node calls.
    Code { code: String, entry: String },
}

impl Source {
    /// The setting holding the text (`body` or `code`): errors in it are located there.
    pub fn setting(&self) -> &'static str {
        match self {
            Source::Body(_) => "body",
            Source::Code { .. } => "code",
        }
    }

    pub fn text(&self) -> &str {
        match self {
            Source::Body(t) | Source::Code { code: t, .. } => t,
        }
    }
}

/// Evaluates a custom function on the CPU (in f64): each argument's components in, the
/// result's out; `None` where a run fails (a loop past its bound).
pub trait CpuEval: Send + Sync + std::fmt::Debug {
    fn call(&self, args: &[Vec<f64>]) -> Option<Vec<f64>>;
}

/// One custom function of a module: the node that declares it, its typed parameters and
/// result (Cg types: their WGSL types follow the precision mode), and its source.
#[derive(Debug)]
pub struct CustomFn {
    /// The node's name in the module (`Module::nodes`), which names the generated function.
    pub node: String,
    /// The node's JSON pointer in its document (`/nodes/tint`), for located errors.
    pub pointer: String,
    /// The document's file when it is a subgraph's (`None`: the material's own).
    pub file: Option<Arc<crate::diag::OtherFile>>,
    pub params: Vec<(String, Type)>,
    pub output: (String, Type),
    pub source: Source,
    /// Set once by code generation: the CPU interpreter, or why there is none.
    cpu: OnceLock<Result<Arc<dyn CpuEval>, String>>,
}

impl CustomFn {
    pub fn new(
        node: String,
        pointer: String,
        params: Vec<(String, Type)>,
        output: (String, Type),
        source: Source,
    ) -> Self {
        CustomFn {
            node,
            pointer,
            file: None,
            params,
            output,
            source,
            cpu: OnceLock::new(),
        }
    }

    /// The same function with its half and fixed ports computed as float (auto precision keeps
    /// hand-written code, which has no error bound, exact); its CPU evaluation, which runs in
    /// f64 whatever the types, carried over. `None` when it has no such port.
    pub fn widened(&self) -> Option<CustomFn> {
        let low = |t: &Type| matches!(t.elem(), Some(crate::Elem::Half | crate::Elem::Fixed));
        if !self.params.iter().any(|(_, t)| low(t)) && !low(&self.output.1) {
            return None;
        }
        let wide = |t: Type| {
            if low(&t) {
                t.with_elem(crate::Elem::Float)
            } else {
                t
            }
        };
        let f = CustomFn {
            node: self.node.clone(),
            pointer: self.pointer.clone(),
            file: self.file.clone(),
            params: self
                .params
                .iter()
                .map(|(n, t)| (n.clone(), wide(*t)))
                .collect(),
            output: (self.output.0.clone(), wide(self.output.1)),
            source: self.source.clone(),
            cpu: OnceLock::new(),
        };
        if let Some(cpu) = self.cpu.get() {
            let _ = f.cpu.set(cpu.clone());
        }
        Some(f)
    }

    /// Gives the function its CPU evaluation (or the reason it has none); the first one given
    /// stays.
    pub fn set_cpu(&self, eval: Result<Arc<dyn CpuEval>, String>) {
        let _ = self.cpu.set(eval);
    }

    /// Why the CPU evaluator cannot run this function (`None`: it can).
    pub fn cpu_blocker(&self) -> Option<String> {
        match self.cpu.get() {
            Some(Ok(_)) => None,
            Some(Err(why)) => Some(why.clone()),
            None => Some(
                "its WGSL has not been compiled for the CPU (build it with matgraph_codegen)"
                    .to_owned(),
            ),
        }
    }

    /// The value at `args`; NaN where the function cannot be evaluated (callers ask
    /// [`CustomFn::cpu_blocker`] first and report it, so no NaN is ever taken for a result).
    pub fn eval(&self, args: &[Vec<f64>]) -> Vec<f64> {
        let nan = || vec![f64::NAN; self.output.1.components()];
        match self.cpu.get() {
            Some(Ok(e)) => e.call(args).unwrap_or_else(nan),
            _ => nan(),
        }
    }
}

/// A custom function as an op's operand: equal and hashed by identity (each node declares its
/// own), so hash-consing merges two calls only when they call the same node's function with the
/// same arguments.
#[derive(Clone, Debug)]
pub struct FnRef(pub Arc<CustomFn>);

impl PartialEq for FnRef {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl Eq for FnRef {}

impl std::hash::Hash for FnRef {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        (Arc::as_ptr(&self.0) as usize).hash(state);
    }
}

impl std::ops::Deref for FnRef {
    type Target = CustomFn;
    fn deref(&self) -> &CustomFn {
        &self.0
    }
}
