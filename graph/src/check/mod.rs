//! Resolution and type checking: document -> typed IR, as passes over one `Context`.
//!
//! 1. `nodes`: each node read against the catalog (its op, fields, ports and settings).
//! 2. `sources`: each source string resolved once, into an edge of the graph (or a literal,
//!    or a property read); lowering reads these, never the string.
//! 3. `cycles`, 4. `liveness` (the output nodes, and what reaches them).
//! 5. `lower`: each live node lowered in topological order: its sources looked up, its generic
//!    ports unified, every input converted by the section 2 rules (`convert`), and its
//!    definition's `lower` called.
//! 6. `stage`: the stage rule and which properties are used.
//!
//! A node whose inputs failed is skipped without further noise, so every independent error is
//! reported once. The node catalog ([`catalog`](crate::catalog): every node kind's ports,
//! settings and `lower`) lives in this folder (`check/catalog/`), with the checking that reads it.

mod convert;
mod cycles;
mod liveness;
mod lower;
mod material;
mod nodes;
mod settings;
mod sources;
mod stage;
mod subgraph;
mod validate;

pub use material::{Material, ProbeVariant};
pub use subgraph::{Place, subgraph_ports};

use crate::catalog::NodeDef;
use crate::diag::Diagnostics;
use crate::format::{Document, NodeDecl, SettingValue};
use crate::ir::Handle;
use crate::lower::Builder;
use crate::{Roots, Settings};
use petgraph::graph::DiGraph;
use sources::Source;
use std::collections::HashMap;

/// Checks the IR invariants of `m` ([`Material::validate`]).
pub fn validate(m: &Material) -> Result<(), String> {
    m.validate()
}

/// Checks a document for any light: the material, when it has no errors, and every diagnostic.
pub fn check(doc: &Document) -> (Option<Material>, Diagnostics) {
    check_with(doc, &Settings::default())
}

/// [`check`] for the scene that `settings` describe (the light kind is lowered into the IR).
/// Subgraph paths are relative to the current directory ([`check_at`] names the file).
pub fn check_with(doc: &Document, settings: &Settings) -> (Option<Material>, Diagnostics) {
    check_at(doc, settings, &Place::default())
}

/// [`check_with`] for a document read from `place` (subgraph paths are relative to its file).
pub fn check_at(
    doc: &Document,
    settings: &Settings,
    place: &Place,
) -> (Option<Material>, Diagnostics) {
    let mut cx = Context::new(doc, settings);
    cx.place = place.clone();
    passes(&mut cx);
    sources::subgraph_values(&mut cx);
    stage::vertex_rule(&mut cx);
    stage::vertex_terms(&mut cx);
    stage::used_properties(&mut cx);
    if !cx.diags.has_errors() {
        factor_sums(&mut cx);
    }
    let material = (!cx.diags.has_errors()).then(|| material::from(&mut cx));
    if let Some(m) = &material {
        debug_assert_eq!(validate(m), Ok(()), "check made an invalid IR");
    }
    (material, cx.diags)
}

/// The passes that read one document into the builder: the material's, and each subgraph's
/// when a node uses it (`subgraph::inline`).
fn passes(cx: &mut Context) {
    nodes::read(cx);
    sources::resolve(cx);
    sources::subgraph_outputs(cx);
    cycles::report(cx);
    liveness::outputs(cx);
    liveness::mark(cx);
    lower::all(cx);
}

/// Sums of products factored over the finished IR (`ir::factor`): the module is replayed into
/// a new builder, and the roots and node outputs follow their values.
fn factor_sums(cx: &mut Context) {
    let (light, properties) = (cx.settings.light, &cx.doc.properties);
    let Some((mut b, map)) =
        crate::ir::factor::factor_sums(&cx.b.module, &cx.roots.handles(), || {
            Builder::new(light, properties)
        })
    else {
        return;
    };
    let old = std::mem::take(&mut cx.b);
    let at = |h: Handle| map[h.index()];
    b.narrowings = old.narrowings;
    b.auto_methods = old.auto_methods;
    if let Some(s) = &mut cx.roots.surface {
        s.color = at(s.color);
        s.alpha = at(s.alpha);
    }
    cx.roots.vertex_position = cx.roots.vertex_position.map(at);
    cx.roots.vertex_normal = cx.roots.vertex_normal.map(at);
    for outs in cx.values.iter_mut().flatten() {
        for h in outs.iter_mut().flatten() {
            *h = at(*h);
        }
    }
    for outs in &mut cx.nested.inner {
        for (_, h) in &mut outs.outputs {
            *h = at(*h);
        }
    }
    for h in cx.subgraph_values.iter_mut().flatten() {
        *h = at(*h);
    }
    cx.b = b;
}

/// What the passes share: the document, what each pass found, and the diagnostics.
struct Context<'d> {
    doc: &'d Document,
    diags: Diagnostics,
    /// The nodes whose op the catalog knows, in document order; indices below are into this.
    nodes: Vec<Node<'d>>,
    /// Node id -> index.
    index: HashMap<&'d str, usize>,
    /// Property name -> index into `doc.properties`.
    props: HashMap<&'d str, usize>,
    /// Reading the nodes against the catalog found errors: warnings that assume every node
    /// was read (dead nodes) would be guesses.
    unread: bool,
    /// Node -> node edges, one per source that names a node.
    graph: DiGraph<usize, ()>,
    on_cycle: Vec<bool>,
    /// The output nodes (one of each kind at most).
    outputs: Vec<usize>,
    /// Reaches an output.
    live: Vec<bool>,
    b: Builder,
    settings: Settings,
    roots: Roots,
    /// Per node, its output values once lowered (`None`: not lowered, or failed).
    values: Vec<Option<Vec<Option<Handle>>>>,
    /// Per property: read by a live expression.
    used_properties: Vec<bool>,
    /// Where the document is: its file, and the chain of subgraph uses that led to it.
    place: Place,
    /// When this document is a subgraph being inlined: per property, the value the using node
    /// gives it (its input, or the property's default). `None`: properties are read as such.
    bindings: Option<Vec<crate::catalog::Binding>>,
    /// A subgraph's outputs (`doc.subgraph`), resolved; then, once lowered, their values.
    subgraph_outputs: Vec<Source<'d>>,
    subgraph_values: Vec<Option<Handle>>,
    /// The module index of this document's first node (0 for the material; a subgraph's
    /// nodes come after everything lowered before it).
    node_base: usize,
    /// In a subgraph's context: the material's node whose use led here.
    used_by: usize,
    /// What nested documents share with the material: the files read, and the nodes of
    /// inlined subgraphs (handed to each nested context and back).
    nested: subgraph::Nested,
}

/// A node whose op is known.
struct Node<'d> {
    decl: &'d NodeDecl,
    def: &'static NodeDef,
    /// Its settings, checked against `def.settings`.
    settings: Vec<(&'static str, SettingValue)>,
    /// Per `def.inputs`, what the port is connected to (resolved once, by `sources`).
    inputs: Vec<Source<'d>>,
    /// A `subgraph` node's file, read and parsed (`def` then has its ports).
    subgraph: Option<std::sync::Arc<subgraph::Subgraph>>,
}

impl Context<'_> {
    /// Property `index` of the document being checked: its binding in a subgraph being
    /// inlined, else a read of the material's property (lowering and the subgraph outputs).
    /// Per node of this document, its output ports and their values (empty for one not lowered).
    fn node_outputs(&self) -> Vec<Vec<(&'static str, Handle)>> {
        self.values
            .iter()
            .zip(&self.nodes)
            .map(|(outs, n)| {
                outs.iter()
                    .flatten()
                    .zip(n.def.outputs)
                    .filter_map(|(h, def)| h.map(|h| (def.name, h)))
                    .collect()
            })
            .collect()
    }

    fn property(&mut self, index: usize) -> Handle {
        read_property(self.doc, self.bindings.as_deref(), &mut self.b, index)
    }
}

/// A property read: the bound value where `bindings` are given, else `Op::Property`.
fn read_property(
    doc: &Document,
    bindings: Option<&[crate::catalog::Binding]>,
    b: &mut Builder,
    index: usize,
) -> Handle {
    match bindings {
        Some(bound) => bound[index].get(b),
        None => {
            let ty = doc.properties[index].value_type();
            b.add(crate::ir::Op::Property(index as u32), Some(ty))
        }
    }
}

impl<'d> Context<'d> {
    fn new(doc: &'d Document, settings: &Settings) -> Self {
        Context {
            doc,
            diags: Diagnostics::default(),
            nodes: Vec::new(),
            index: HashMap::new(),
            props: doc
                .properties
                .iter()
                .enumerate()
                .map(|(i, p)| (p.name.as_str(), i))
                .collect(),
            unread: false,
            graph: DiGraph::default(),
            on_cycle: Vec::new(),
            outputs: Vec::new(),
            live: Vec::new(),
            b: Builder::new(settings.light, &doc.properties),
            settings: *settings,
            roots: Roots::default(),
            values: Vec::new(),
            used_properties: vec![false; doc.properties.len()],
            place: Place::default(),
            bindings: None,
            subgraph_outputs: Vec::new(),
            subgraph_values: Vec::new(),
            node_base: 0,
            used_by: 0,
            nested: subgraph::Nested::default(),
        }
    }
}
