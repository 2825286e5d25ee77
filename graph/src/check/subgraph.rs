//! Subgraphs (spec section 10): a `subgraph` node's file read once per check, and its graph
//! inlined where the node is lowered, into the same builder, so that the code is what it would
//! be had its nodes been written in place (hash-consed with the rest: a subgraph used twice
//! with the same inputs costs nothing more).
//!
//! Inlining runs the same passes over the subgraph's document in a nested [`Context`], whose
//! property reads are bound to the using node's inputs. Its nodes join the module after what
//! was lowered before, named `<use>__<inner>` so that generated names trace to both. Its
//! diagnostics are located in its own file and name the using node.

use super::{Context, passes, sources};
use crate::catalog::subgraph::{GRAPH, with_ports};
use crate::catalog::{Binding, NodeDef, OutputKind};
use crate::diag::{Diagnostic, Diagnostics, OtherFile, codes};
use crate::format::{self, Document, NodeDecl, SettingValue};
use crate::ir::Handle;
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// How deep subgraphs may nest (a chain of files longer than this is refused: docs/limits.md).
pub const DEPTH: usize = 16;

/// Where a document being checked was read from, and the chain of uses that led to it.
#[derive(Clone, Debug, Default)]
pub struct Place {
    /// The documents from the material to this one: each one's name as shown (relative to the
    /// material's folder when the material's path was) and its canonical path, when it has one
    /// (a material read from standard input has none).
    chain: Vec<(String, Option<PathBuf>)>,
    /// The using node of each subgraph document in `chain`, in order.
    uses: Vec<String>,
    /// For a material without a file (an unsaved editor document): the folder its subgraph
    /// paths are relative to. `None`: the current directory.
    folder: Option<PathBuf>,
}

impl Place {
    /// A material read from `file`: its subgraph paths are relative to the file's folder.
    pub fn file(file: &Path) -> Place {
        Place {
            chain: vec![(file.display().to_string(), std::fs::canonicalize(file).ok())],
            uses: Vec::new(),
            folder: None,
        }
    }

    /// A material whose file is not known (or not saved yet) but whose folder is: its subgraph
    /// paths are relative to `folder`.
    pub fn in_folder(folder: &Path) -> Place {
        Place {
            folder: Some(folder.to_owned()),
            ..Place::default()
        }
    }

    /// The material's own file, named as the user gave it; `None` for text without a file.
    fn name(&self) -> Option<&str> {
        self.chain.last().map(|(name, _)| name.as_str())
    }

    /// The folder that this document's subgraph paths are relative to.
    fn dir(&self) -> PathBuf {
        match self.chain.last() {
            Some((name, _)) => Path::new(name)
                .parent()
                .map(Path::to_path_buf)
                .unwrap_or_default(),
            None => self.folder.clone().unwrap_or_default(),
        }
    }

    /// The prefix of this document's node names in the module (`""` for the material,
    /// `"lit__"` inside the subgraph that node `lit` uses).
    fn prefix(&self) -> String {
        self.uses.iter().map(|u| format!("{u}__")).collect()
    }

    fn is_material(&self) -> bool {
        self.uses.is_empty()
    }
}

/// A subgraph file, read and parsed.
#[derive(Debug)]
pub struct Subgraph {
    /// Its name as shown (the using file's folder joined with the path written) and its text.
    pub file: Arc<OtherFile>,
    canonical: PathBuf,
    pub doc: Document,
    /// The `subgraph` definition with this file's ports.
    pub def: &'static NodeDef,
}

/// What the nested contexts of one check share with the material's.
#[derive(Debug, Default)]
pub(super) struct Nested {
    /// Each subgraph file read, by canonical path, or why it could not be.
    loaded: HashMap<PathBuf, Result<Arc<Subgraph>, ()>>,
    /// The files read, in the order first read, as shown (the layout report lists them;
    /// `compile_dir` reruns when one changes).
    pub files: Vec<PathBuf>,
    /// The module's nodes after the material's own: those of inlined subgraphs, in module order.
    pub inner: Vec<InnerNode>,
    /// How many nodes the material itself has (the module index of the first inner node).
    material_nodes: usize,
    /// Diagnostics reported from subgraph files, so that a second use does not repeat them.
    reported: HashSet<(String, String, crate::Code, String)>,
}

/// A node of an inlined subgraph, as the material sees it.
#[derive(Clone, Debug, Default)]
pub(super) struct InnerNode {
    /// The material's node whose use (perhaps through further subgraphs) put it there.
    pub used_by: usize,
    pub outputs: Vec<(&'static str, Handle)>,
}

impl Context<'_> {
    /// The declaration that diagnostics about module node `node` point at, and the node's name
    /// in the module: a node of an inlined subgraph is shown at the material's using node.
    pub(super) fn decl_at(&self, node: u32) -> (&NodeDecl, &str) {
        let node = node as usize;
        let id = self.b.module.nodes[node].as_str();
        match node.checked_sub(self.nested.material_nodes) {
            Some(k) if self.place.is_material() => {
                (self.nodes[self.nested.inner[k].used_by].decl, id)
            }
            _ => (self.nodes[node].decl, id),
        }
    }

    /// The nodes' names as the module will have them, reserving the module's place for them.
    pub(super) fn begin_module_nodes(&mut self) {
        self.node_base = self.b.module.nodes.len();
        let prefix = self.place.prefix();
        self.b
            .module
            .nodes
            .extend(self.nodes.iter().map(|n| format!("{prefix}{}", n.decl.id)));
        if self.place.is_material() {
            self.nested.material_nodes = self.nodes.len();
        } else {
            let used_by = self.used_by;
            self.nested.inner.resize(
                self.b.module.nodes.len() - self.nested.material_nodes,
                InnerNode {
                    used_by,
                    outputs: Vec::new(),
                },
            );
        }
    }
}

/// Reads the file a `subgraph` node names: its definition (with the file's ports), or the
/// error, located at the node's `graph` setting (or in the subgraph's file, for what is wrong
/// inside it).
pub(super) fn load(cx: &mut Context, decl: &NodeDecl) -> Option<Arc<Subgraph>> {
    let pointer = format!("{}/{GRAPH}", decl.pointer());
    let at = |d: Diagnostic| d.at(&pointer).node(&decl.id);
    // A missing or non-text `graph` was reported by the settings.
    let Some(SettingValue::Str(graph)) = decl.setting(GRAPH) else {
        return None;
    };
    let written = Path::new(graph);
    if written.is_absolute() || written.has_root() {
        cx.diags.push(at(Diagnostic::error(
            codes::SUBGRAPH_PATH,
            format!("subgraph path `{graph}` is absolute"),
        )
        .note(
            "write the path relative to this file, so that the material moves with its library",
        )));
        return None;
    }
    let path = cx.place.dir().join(written);
    let shown = path.display().to_string();
    let canonical = match std::fs::canonicalize(&path) {
        Ok(c) => c,
        Err(e) => {
            let mut d = Diagnostic::error(
                codes::SUBGRAPH_FILE,
                format!("cannot read subgraph `{shown}`: {e}"),
            );
            if let Some(best) = similar_file(&cx.place.dir(), written) {
                d = d.note(format!("did you mean `{best}`?"));
            }
            cx.diags.push(at(d.note(format!(
                "the path is relative to {}",
                match cx.place.name() {
                    Some(name) => format!("the folder of `{name}`"),
                    None => match &cx.place.folder {
                        Some(f) => format!("`{}`", f.display()),
                        None => "the current directory (the material has no file)".to_owned(),
                    },
                }
            ))));
            return None;
        }
    };
    let chain = &cx.place.chain;
    if let Some(first) = chain
        .iter()
        .position(|(_, c)| c.as_ref() == Some(&canonical))
    {
        let names: Vec<&str> = chain[first..].iter().map(|(n, _)| n.as_str()).collect();
        cx.diags.push(at(Diagnostic::error(
            codes::SUBGRAPH_CYCLE,
            format!(
                "a cycle of subgraph files: {} -> {shown}",
                names.join(" -> ")
            ),
        )
        .note("a subgraph cannot use itself, directly or through others")));
        return None;
    }
    if chain.len() > DEPTH {
        cx.diags.push(at(Diagnostic::error(
            codes::LIMIT,
            format!("subgraphs nest more than {DEPTH} deep here"),
        )));
        return None;
    }
    if let Some(loaded) = cx.nested.loaded.get(&canonical) {
        return loaded.clone().ok();
    }
    let result = read(&path, &shown, &canonical);
    cx.nested.files.push(path);
    let loaded = match result {
        Ok(sg) => Ok(Arc::new(sg)),
        Err(unusable) => {
            let Unusable { diags, summary } = *unusable;
            for d in diags.0 {
                report(cx, d, &shown, &decl.id);
            }
            cx.diags.push(at(summary));
            Err(())
        }
    };
    cx.nested.loaded.insert(canonical, loaded.clone());
    loaded.ok()
}

/// The JSON file beside the one `written` names whose name is closest to it, written as the
/// user would write it (`lib/wrap.json` for `lib/wrapp.json`).
fn similar_file(dir: &Path, written: &Path) -> Option<String> {
    let folder = written.parent().unwrap_or(Path::new(""));
    let wanted = written.file_name()?.to_string_lossy().into_owned();
    let names: Vec<String> = std::fs::read_dir(dir.join(folder))
        .ok()?
        .filter_map(Result::ok)
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".json"))
        .collect();
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let best = crate::ident::closest(&wanted, &refs)?;
    Some(folder.join(best).to_string_lossy().replace('\\', "/"))
}

/// Why a subgraph file cannot be used: what is wrong in it (located there), and the error at the
/// using node.
struct Unusable {
    diags: Diagnostics,
    summary: Diagnostic,
}

fn read(path: &Path, shown: &str, canonical: &Path) -> Result<Subgraph, Box<Unusable>> {
    let unusable = |code, message: String| {
        Box::new(Unusable {
            diags: Diagnostics::default(),
            summary: Diagnostic::error(code, message),
        })
    };
    let bytes = std::fs::read(path).map_err(|e| {
        unusable(
            codes::SUBGRAPH_FILE,
            format!("cannot read subgraph `{shown}`: {e}"),
        )
    })?;
    if bytes.len() > crate::limits::FILE_BYTES {
        return Err(unusable(
            codes::LIMIT,
            format!(
                "subgraph `{shown}` is {} bytes; the limit is {}",
                bytes.len(),
                crate::limits::FILE_BYTES
            ),
        ));
    }
    let text = crate::decode_text(bytes).map_err(|_| {
        unusable(
            codes::SUBGRAPH_FILE,
            format!("subgraph `{shown}` is not UTF-8 text"),
        )
    })?;
    let (doc, diags) = format::parse(&text);
    let file = Arc::new(OtherFile {
        name: shown.to_owned(),
        spans: match &doc {
            Some(d) => d.spans.clone(),
            None => Arc::new(crate::json::Spans::new("")),
        },
    });
    let in_file =
        |diags: Diagnostics| Diagnostics(diags.0.into_iter().map(|d| d.in_file(&file)).collect());
    let Some(doc) = doc.filter(|_| !diags.has_errors()) else {
        let n = diags.errors().count();
        return Err(Box::new(Unusable {
            diags: in_file(diags),
            summary: Diagnostic::error(
                codes::SUBGRAPH_FILE,
                format!(
                    "subgraph `{shown}` cannot be read: it has {n} error{}",
                    if n == 1 { "" } else { "s" }
                ),
            ),
        }));
    };
    let Some(sub) = &doc.subgraph else {
        let mut u = unusable(
            codes::NOT_SUBGRAPH,
            format!("`{shown}` is not a subgraph: it has no top-level `subgraph` object"),
        );
        u.summary = u.summary.note(
            "a subgraph names its outputs, `\"subgraph\": { \"outputs\": { \"name\": \"node.port\" } }`, and its properties are its inputs",
        );
        return Err(u);
    };
    let def = ports_of(&doc, sub);
    Ok(Subgraph {
        file,
        canonical: canonical.to_owned(),
        doc,
        def,
    })
}

/// The `subgraph` definition with the ports of a subgraph document: its properties are the
/// inputs, its `subgraph.outputs` the outputs.
fn ports_of(doc: &Document, sub: &format::SubgraphDecl) -> &'static NodeDef {
    let inputs: Vec<(String, crate::Type)> = doc
        .properties
        .iter()
        .map(|p| (p.name.clone(), p.value_type()))
        .collect();
    let outputs: Vec<String> = sub.outputs.iter().map(|(n, _)| n.clone()).collect();
    with_ports(&inputs, &outputs)
}

/// A diagnostic from inside subgraph `shown`, used by `node` of this document: located in the
/// subgraph's file (where it was not already, deeper down), with a note naming the use; each
/// reported once however many nodes use the file.
fn report(cx: &mut Context, d: Diagnostic, shown: &str, node: &str) {
    let user = cx.place.name().unwrap_or("the material").to_owned();
    let mut d = d;
    d.notes.push(format!(
        "in subgraph `{shown}`, used by node `{node}` of `{user}`"
    ));
    let key = (
        d.file.as_ref().map_or(String::new(), |f| f.name.clone()),
        d.pointer.clone(),
        d.code,
        d.message.clone(),
    );
    // Once in the material's diagnostics (a nested context passes every one up).
    if !cx.place.is_material() || cx.nested.reported.insert(key) {
        cx.diags.push(d);
    }
}

/// Lowers subgraph node `i` of `cx` with its converted `inputs` (per property; `None`: open):
/// the subgraph's passes in a nested context on the same builder. Its output values, or `None`
/// when it failed (reported).
pub(super) fn inline(
    cx: &mut Context,
    i: usize,
    inputs: Vec<Option<Handle>>,
    lazy: Vec<Option<Binding>>,
) -> Option<Vec<Option<Handle>>> {
    let sg = cx.nodes[i].subgraph.clone()?;
    let decl = cx.nodes[i].decl;
    let mut bindings = Vec::with_capacity(inputs.len());
    let mut failed = false;
    for (k, (p, h)) in sg.doc.properties.iter().zip(inputs).enumerate() {
        if let Some(Some(b)) = lazy.get(k) {
            bindings.push(*b);
            continue;
        }
        match h {
            Some(h) => bindings.push(Binding::Value(h)),
            None if p.value_type().is_resource() => {
                cx.diags.push(
                    Diagnostic::error(
                        codes::MISSING_INPUT,
                        format!(
                            "texture input `{}` of subgraph node `{}` is not connected",
                            p.name, decl.id
                        ),
                    )
                    .at(decl.pointer())
                    .node(&decl.id)
                    .port(&p.name)
                    .note("connect a texture property of this material: a subgraph's texture default would be a binding of its own, which a material does not get from a subgraph"),
                );
                failed = true;
            }
            None => bindings.push(Binding::Value(cx.b.lit(p.value_type(), &p.default))),
        }
    }
    if failed {
        return None;
    }
    let mut inner = Context::new(&sg.doc, &cx.settings);
    inner.b = std::mem::take(&mut cx.b);
    inner.nested = std::mem::take(&mut cx.nested);
    inner.place = cx.place.clone();
    inner
        .place
        .chain
        .push((sg.file.name.clone(), Some(sg.canonical.clone())));
    inner.place.uses.push(decl.id.clone());
    inner.used_by = if cx.place.is_material() {
        i
    } else {
        cx.used_by
    };
    inner.bindings = Some(bindings);
    let outer_file = inner.b.file.replace(sg.file.clone());
    passes(&mut inner);
    inner.b.file = outer_file;
    sources::subgraph_values(&mut inner);
    let node_outputs = inner.node_outputs();
    let first = inner.node_base - inner.nested.material_nodes;
    for (k, outputs) in node_outputs.into_iter().enumerate() {
        inner.nested.inner[first + k].outputs = outputs;
    }
    cx.b = std::mem::take(&mut inner.b);
    cx.nested = std::mem::take(&mut inner.nested);
    let errors = inner.diags.has_errors();
    for d in inner.diags.0 {
        let d = if d.file.is_none() {
            d.in_file(&sg.file)
        } else {
            d
        };
        report(cx, d, &sg.file.name, &decl.id);
    }
    // The node's own problems are the builder's, reported at it.
    cx.b.begin_node((cx.node_base + i) as u32);
    if errors {
        return None;
    }
    Some(inner.subgraph_values)
}

/// The `subgraph` definition with the ports of the file at `path` (its properties and
/// outputs), for the editor's pins; `None` while the file cannot be read or is no subgraph.
/// Cached per file: the editor asks many times a frame, so the file's modification time is
/// looked at again only after [`RECHECK`], and the file read again only when it changed.
pub fn subgraph_ports(path: &Path) -> Option<&'static NodeDef> {
    use std::sync::Mutex;
    use std::time::{Instant, SystemTime};
    type Entry = (Instant, Option<SystemTime>, Option<&'static NodeDef>);
    static CACHE: std::sync::OnceLock<Mutex<HashMap<PathBuf, Entry>>> = std::sync::OnceLock::new();
    let cache = CACHE.get_or_init(Default::default);
    let remember = |entry: Entry| {
        cache
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(path.to_owned(), entry);
    };
    let now = Instant::now();
    let seen = cache
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .get(path)
        .copied();
    if let Some((checked, _, def)) = seen
        && now.duration_since(checked) < RECHECK
    {
        return def;
    }
    let modified = std::fs::metadata(path).and_then(|m| m.modified()).ok();
    if let Some((_, when, def)) = seen
        && when == modified
    {
        remember((now, modified, def));
        return def;
    }
    let def = std::fs::read(path)
        .ok()
        .and_then(|b| crate::decode_text(b).ok())
        .and_then(|text| format::parse(&text).0)
        .and_then(|doc| Some(ports_of(&doc, doc.subgraph.as_ref()?)));
    remember((now, modified, def));
    def
}

/// How long [`subgraph_ports`] trusts what it last saw of a file.
const RECHECK: std::time::Duration = std::time::Duration::from_millis(500);

/// A subgraph has no output node: its outputs are `subgraph.outputs`. The nodes those name are
/// what must be reached (`liveness`); an output node in one is an error.
pub(super) fn outputs(cx: &mut Context) -> bool {
    if cx.doc.subgraph.is_none() {
        return false;
    }
    for n in &cx.nodes {
        if n.def.output != OutputKind::None {
            cx.diags.push(
                Diagnostic::error(
                    codes::OUTPUTS,
                    format!("a subgraph has no `{}` node", n.def.op),
                )
                .at(n.decl.pointer())
                .node(&n.decl.id)
                .note("a subgraph's outputs are its `subgraph.outputs`; the material that uses it has the output nodes"),
            );
        }
    }
    for src in &cx.subgraph_outputs {
        if let sources::Source::Node { node, .. } = src
            && !cx.outputs.contains(node)
        {
            cx.outputs.push(*node);
        }
    }
    true
}
