//! The open document: its file, its command history and its last check.
//!
//! Every panel and the canvas read the document from here ([`Session::doc`]) and change it only
//! through [`Session::apply`] (a command of `matgraph_graph::edit`), so undo reaches every edit
//! and the views cannot drift apart. After each change the document is checked again and the
//! views rebuild from the result (they compare [`Session::revision`]).

use crate::intent::{In, Intent, Out};
use matgraph_graph::edit::{self, Applied, Command, Doc, EditError, InPort, OutPort};
use matgraph_graph::{Diagnostics, Material};
use std::path::{Path, PathBuf};

/// Something a view asks of the others (the diagnostics panel selects and frames a node on the
/// canvas). Drained by the canvas once per frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Request {
    /// Highlight this node (document id) on the canvas and frame it.
    FocusNode(String),
}

/// The open document and what is known about it.
pub struct Session {
    /// The file it came from or was last saved to; `None` for a new graph.
    pub path: Option<PathBuf>,
    /// The document and its undo history.
    pub edit: edit::Session,
    /// The last check of the document: diagnostics (errors and warnings, located in the
    /// canonical text) and, without errors, the material.
    pub diagnostics: Diagnostics,
    pub material: Option<Material>,
    /// The revision `diagnostics` and `material` belong to.
    checked: Option<u64>,
    /// Requests from one view to the others, for this frame.
    pub requests: Vec<Request>,
    /// One line for the status bar (the last save, a refused edit, ...).
    pub status: String,
    /// The Save As / Open path prompt, when open.
    pub prompt: Option<Prompt>,
    /// Names this session among all opened in the process: a view built for another document
    /// with the same revision number must still rebuild.
    generation: u64,
    /// Where the canvas shows the nodes that have no position in the document (it arranged
    /// them): Save writes these, so that the file has the positions the user saw.
    pub view_positions: Vec<(String, [f64; 2])>,
    /// can_connect answers for this revision (it may compile the document twice).
    connect_cache: std::cell::RefCell<(u64, Vec<ConnectAnswer>)>,
}

/// One `can_connect` answer: the wire and the verdict.
type ConnectAnswer = (Out, In, Result<(), String>);

/// A file path being typed (there is no native file dialog: it would bring a toolkit).
#[derive(Clone, Debug)]
pub struct Prompt {
    pub kind: PromptKind,
    pub text: String,
    /// The text field took the keyboard focus (once, when the prompt opened).
    pub focused: bool,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum PromptKind {
    SaveAs,
    Open,
}

impl Session {
    /// A new, unsaved graph holding a `surface_output`.
    pub fn new_graph() -> Session {
        Session::with_doc(Doc::new_material(), None)
    }

    fn with_doc(mut doc: Doc, path: Option<PathBuf>) -> Session {
        doc.set_folder(
            path.as_deref()
                .and_then(Path::parent)
                .map(Path::to_path_buf),
        );
        let mut s = Session {
            path,
            edit: edit::Session::new(doc),
            diagnostics: Diagnostics::default(),
            material: None,
            checked: None,
            requests: Vec::new(),
            status: String::new(),
            prompt: None,
            view_positions: Vec::new(),
            connect_cache: Default::default(),
            generation: {
                static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
                NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
            },
        };
        s.recheck();
        s
    }

    /// Opens a material file. A file that is not JSON opens nothing and says why (path,
    /// line:col); a document the checker rejects opens, with its diagnostics (unknown ops are
    /// placeholders).
    pub fn open(path: &Path) -> Result<Session, String> {
        let bytes =
            std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let text = matgraph_graph::decode_text(bytes)
            .map_err(|_| format!("{} is not UTF-8 text", path.display()))?;
        Session::from_text(&text, Some(path.to_path_buf()))
            .map_err(|why| format!("{}:{why}", path.display()))
    }

    /// A session on material text; the error is `line:col: message`.
    pub fn from_text(text: &str, path: Option<PathBuf>) -> Result<Session, String> {
        let doc = Doc::open(text).map_err(|e| format!("{}:{}: {}", e.line, e.col, e.message))?;
        Ok(Session::with_doc(doc, path))
    }

    pub fn doc(&self) -> &Doc {
        self.edit.doc()
    }

    /// Counts every change of the document.
    pub fn revision(&self) -> u64 {
        self.edit.revision()
    }

    /// What a view was built from: this document (among those opened) at this revision.
    pub fn version(&self) -> (u64, u64) {
        (self.generation, self.edit.revision())
    }

    /// Checks the document again when it changed since the last check.
    pub fn recheck(&mut self) {
        let rev = self.revision();
        if self.checked == Some(rev) {
            return;
        }
        let (material, diags) = self.doc().compile();
        self.material = material;
        self.diagnostics = diags;
        self.checked = Some(rev);
    }

    /// Applies a command; a refused one changes nothing and its reason goes to the status bar.
    pub fn apply(&mut self, cmd: Command) -> Result<Applied, EditError> {
        let label = cmd.label();
        let r = self.edit.apply(cmd);
        match &r {
            Ok(_) => self.status.clear(),
            Err(e) => self.status = format!("{label} refused: {e}"),
        }
        self.recheck();
        r
    }

    pub fn undo(&mut self) {
        if self.edit.undo() {
            self.status.clear();
        } else {
            self.status = "nothing to undo".to_owned();
        }
        self.recheck();
    }

    pub fn redo(&mut self) {
        if self.edit.redo() {
            self.status.clear();
        } else {
            self.status = "nothing to redo".to_owned();
        }
        self.recheck();
    }

    /// Unsaved changes.
    pub fn dirty(&self) -> bool {
        self.edit.is_dirty()
    }

    /// The window title: file name, a `*` when dirty.
    pub fn title(&self) -> String {
        let name = self
            .path
            .as_deref()
            .and_then(Path::file_name)
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "untitled".to_owned());
        let star = if self.dirty() { "*" } else { "" };
        format!("{star}{name} — matgraph")
    }

    /// Saves to `path` atomically (a crash mid-write leaves the old file whole) and makes it
    /// the document's file.
    pub fn save_to(&mut self, path: &Path) -> Result<(), String> {
        self.write_view_positions();
        let text = self.edit.save_text();
        matgraph_codegen::fs::write_atomic(path, text.as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        self.edit.mark_saved();
        self.edit.set_folder(path.parent().map(Path::to_path_buf));
        self.path = Some(path.to_path_buf());
        self.status = format!("saved {}", path.display());
        Ok(())
    }

    /// Nodes without a document position get the one the canvas shows them at (one undo step),
    /// so that the saved file opens as it was seen.
    fn write_view_positions(&mut self) {
        let moves: Vec<(String, [f64; 2])> = self
            .view_positions
            .iter()
            .filter(|(id, _)| self.doc().node(id).is_some_and(|n| n.position().is_none()))
            .map(|(id, [x, y])| (id.clone(), [x.round(), y.round()]))
            .collect();
        if moves.is_empty() {
            return;
        }
        self.edit.seal();
        let _ = self.apply(Command::MoveNodes { moves });
        self.edit.seal();
    }

    /// Ctrl+S: save to the document's file, or ask for one.
    pub fn save_or_ask(&mut self) {
        match self.path.clone() {
            Some(p) => {
                if let Err(e) = self.save_to(&p) {
                    self.status = e;
                }
            }
            None => self.save_as_dialog(),
        }
    }

    /// Ctrl+Shift+S: ask for a path.
    pub fn save_as_dialog(&mut self) {
        let text = self
            .path
            .as_deref()
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| "untitled.json".to_owned());
        self.prompt = Some(Prompt {
            kind: PromptKind::SaveAs,
            text,
            focused: false,
        });
    }

    /// Replaces the document with the file at `path` (Open, a dropped file).
    pub fn open_replacing(&mut self, path: &Path) {
        match Session::open(path) {
            Ok(s) => *self = s,
            Err(e) => self.status = e,
        }
    }

    /// Whether a wire from `from` into `to` is allowed; the reason in the compiler's words when
    /// not. Answers are kept for the revision (a check may compile the document).
    pub fn can_connect(&self, from: &Out, to: &In) -> Result<(), String> {
        let rev = self.revision();
        let mut cache = self.connect_cache.borrow_mut();
        if cache.0 != rev {
            *cache = (rev, Vec::new());
        }
        if let Some((_, _, r)) = cache.1.iter().find(|(f, t, _)| f == from && t == to) {
            return r.clone();
        }
        let r = self
            .doc()
            .can_connect(&out_port(from), &in_port(to))
            .map(|_| ());
        cache.1.push((from.clone(), to.clone(), r.clone()));
        r
    }

    /// The clipboard text of `nodes` (a JSON fragment).
    pub fn copy_fragment(&self, nodes: &[String]) -> Option<String> {
        (!nodes.is_empty()).then(|| self.doc().copy_fragment(nodes))
    }

    /// Applies one canvas intent as document commands (one undo step).
    pub fn apply_intent(&mut self, intent: Intent) {
        match intent {
            Intent::AddNode { op, pos, from, to } => self.add_node(op, pos, from, to),
            Intent::Connect { from, to } => {
                let _ = self.apply(Command::Connect {
                    from: out_port(&from),
                    to: in_port(&to),
                });
            }
            Intent::Disconnect { to } => {
                let _ = self.apply(Command::Disconnect { to: in_port(&to) });
            }
            Intent::SetInput { to, value } => {
                let _ = self.apply(Command::SetLiteral {
                    to: in_port(&to),
                    value,
                });
            }
            Intent::ReadProperty { to, name, at } => self.read_property(&to, &name, at),
            Intent::SetSetting { node, name, value } => {
                let _ = self.apply(Command::SetSetting { node, name, value });
            }
            Intent::Move(moves) => {
                let moves = whole(moves);
                // A drag is one step of its own: it neither merges into the previous move of
                // the same nodes nor takes the next one.
                self.edit.seal();
                let _ = self.apply(Command::MoveNodes { moves });
                self.edit.seal();
            }
            Intent::Arrange(sizes) => {
                self.edit.seal();
                let _ = self.apply(Command::Arrange { sizes: Some(sizes) });
                self.edit.seal();
            }
            Intent::Remove(ids) => {
                let _ = self.apply(Command::RemoveNodes { ids });
            }
            Intent::Duplicate { ids, offset } => {
                let _ = self.apply(Command::Duplicate {
                    ids,
                    offset: [f64::from(offset.0).round(), f64::from(offset.1).round()],
                });
            }
            Intent::Paste { text, pos } => self.paste(&text, pos),
            Intent::Nudge(moves) => {
                // Not sealed: the next nudge of the same nodes joins this step.
                let _ = self.apply(Command::MoveNodes {
                    moves: whole(moves),
                });
            }
            Intent::Reroute { to, at } => self.reroute(&to, at),
            Intent::DropOnWire { point, to, at } => {
                let before = self.revision();
                self.edit.seal();
                self.edit.begin_group();
                let r = self
                    .edit
                    .apply(Command::RemoveNodes { ids: vec![point] })
                    .and_then(|_| {
                        self.edit.apply(Command::Reroute {
                            to: in_port(&to),
                            at: Some([f64::from(at.0).round(), f64::from(at.1).round()]),
                        })
                    });
                self.edit.end_group();
                self.edit.seal();
                if let Err(e) = r {
                    if self.revision() != before {
                        self.edit.undo();
                    }
                    self.status = format!("cannot reroute this wire: {e}");
                }
                self.recheck();
            }
            Intent::Annotate { editor, moves } => {
                self.edit.seal();
                self.edit.begin_group();
                let r = self.edit.apply(Command::SetEditorData { value: editor });
                if r.is_ok() && !moves.is_empty() {
                    let _ = self.edit.apply(Command::MoveNodes {
                        moves: whole(moves),
                    });
                }
                self.edit.end_group();
                self.edit.seal();
                if let Err(e) = r {
                    self.status = format!("frames and notes: {e}");
                }
                self.recheck();
            }
            Intent::EndEdit => self.edit.seal(),
        }
    }

    /// A `property` node reading `name`, at `at` (else left of `to`'s node) and wired into
    /// `to` (one step).
    fn read_property(&mut self, to: &In, name: &str, at: Option<(f32, f32)>) {
        let at = match at {
            Some((x, y)) => Some([f64::from(x).round(), f64::from(y).round()]),
            None => self
                .doc()
                .node(&to.node)
                .and_then(|n| n.position())
                .map(|[x, y]| [(x - 220.0).round(), y.round()]),
        };
        let before = self.revision();
        self.edit.begin_group();
        let r = (|| -> Result<(), EditError> {
            // The catalog's property reader (`property`) and its setting that names the property.
            let (reader, setting) = matgraph_graph::catalog::property_reader()
                .ok_or_else(|| EditError("the catalog has no node that reads a property".into()))?;
            let applied = self.edit.apply(Command::AddNode {
                op: reader.op.to_owned(),
                at,
            })?;
            let id = applied.created.first().cloned().unwrap_or_default();
            self.edit.apply(Command::SetSetting {
                node: id.clone(),
                name: setting.name.to_owned(),
                value: Some(serde_json::Value::from(name)),
            })?;
            self.edit.apply(Command::Connect {
                from: OutPort::node(id),
                to: in_port(to),
            })?;
            Ok(())
        })();
        self.edit.end_group();
        if let Err(e) = r {
            // Roll the half-made step back: nothing of a refused edit stays.
            if self.revision() != before {
                self.edit.undo();
            }
            self.status = format!("cannot read @{name} here: {e}");
        }
        self.recheck();
    }

    /// A reroute point on the wire into `to` (one step, sealed).
    fn reroute(&mut self, to: &In, at: (f32, f32)) {
        self.edit.seal();
        let r = self.apply(Command::Reroute {
            to: in_port(to),
            at: Some([f64::from(at.0).round(), f64::from(at.1).round()]),
        });
        self.edit.seal();
        if let Err(e) = r {
            self.status = format!("cannot reroute this wire: {e}");
        }
    }

    /// Pastes a fragment so that its top-left node lands at `pos`.
    fn paste(&mut self, text: &str, pos: (f32, f32)) {
        let offset = match edit::parse_fragment(text) {
            Ok(f) => {
                let corner = f
                    .nodes
                    .values()
                    .filter_map(|n| {
                        let e = n.get("editor")?;
                        Some((e.get("x")?.as_f64()?, e.get("y")?.as_f64()?))
                    })
                    .fold(None, |acc: Option<(f64, f64)>, (x, y)| {
                        Some(acc.map_or((x, y), |(ax, ay)| (ax.min(x), ay.min(y))))
                    });
                match corner {
                    Some((x, y)) => [f64::from(pos.0) - x, f64::from(pos.1) - y],
                    None => [40.0, 40.0],
                }
            }
            Err(e) => {
                self.status = format!("paste: {e}");
                return;
            }
        };
        let _ = self.apply(Command::Paste {
            text: text.to_owned(),
            offset,
        });
    }

    /// A node, then the wire of the dropped-wire menu into or out of it (one undo step).
    fn add_node(&mut self, op: String, pos: (f32, f32), from: Option<Out>, to: Option<In>) {
        let Some(def) = matgraph_graph::catalog::lookup(&op) else {
            return;
        };
        self.edit.begin_group();
        let added = self.edit.apply(Command::AddNode {
            op,
            at: Some([f64::from(pos.0).round(), f64::from(pos.1).round()]),
        });
        match added {
            Ok(applied) => {
                if let Some(id) = applied.created.first() {
                    self.connect_new(def, id, from, to);
                }
                self.status.clear();
            }
            Err(e) => self.status = format!("add node refused: {e}"),
        }
        self.edit.end_group();
        self.recheck();
    }

    /// Wires a new node `id` to the dropped wire's end: the first of its ports that the
    /// document accepts.
    fn connect_new(
        &mut self,
        def: &'static matgraph_graph::catalog::NodeDef,
        id: &str,
        from: Option<Out>,
        to: Option<In>,
    ) {
        if let Some(from) = from {
            for input in def.inputs {
                let cmd = Command::Connect {
                    from: out_port(&from),
                    to: InPort::new(id, input.name),
                };
                if self.edit.apply(cmd).is_ok() {
                    return;
                }
            }
        }
        if let Some(to) = to {
            for output in def.outputs {
                let cmd = Command::Connect {
                    from: OutPort::port(id, output.name),
                    to: in_port(&to),
                };
                if self.edit.apply(cmd).is_ok() {
                    return;
                }
            }
        }
    }
}

/// Canvas positions as the document writes them: whole numbers.
fn whole(moves: Vec<(String, (f32, f32))>) -> Vec<(String, [f64; 2])> {
    moves
        .into_iter()
        .map(|(id, (x, y))| (id, [f64::from(x.round()), f64::from(y.round())]))
        .collect()
}

fn out_port(o: &Out) -> OutPort {
    let port = o.port.clone();
    let mut p = match port {
        Some(port) => OutPort::port(o.node.clone(), port),
        None => OutPort::node(o.node.clone()),
    };
    if let Some(s) = &o.swizzle {
        p = p.with_swizzle(s.clone());
    }
    p
}

fn in_port(i: &In) -> InPort {
    InPort::new(i.node.clone(), i.port.clone())
}
