//! The node canvas: an egui-snarl graph that is a view of the document.
//!
//! The snarl is rebuilt from the document after every command ([`Canvas::sync`]); a document node
//! keeps its snarl node across rebuilds (so selection, collapse and measured sizes survive an
//! edit) but everything shown — ports, wires, values, badges — comes from the document and its
//! last check. The viewer never edits the snarl: `connect`, `disconnect`, the menus and the
//! inline editors produce [`Intent`]s that become document commands after the frame is drawn.

mod annotate;
pub mod annotations;
pub mod help;
mod park;
pub mod pins;
pub mod place;
pub mod search;
pub mod thumbnails;
mod title;
pub mod view;
pub mod viewer;

use crate::intent::{In, Intent, Out};
use crate::session::{Request, Session};
use eframe::egui::{self, Key, Modifiers, Pos2, Rect, Vec2, emath::TSTransform, vec2};
use egui_snarl::ui::{SnarlStyle, SnarlWidget};
use egui_snarl::{InPinId, NodeId, OutPinId, Snarl};
use std::collections::HashMap;
use view::{NodeView, Remote};

/// The snarl widget's id (its selection is read back through it).
fn snarl_id() -> egui::Id {
    egui::Id::new("matgraph canvas")
}

/// The zoom at which node text (egui's 12.5-point body font) is about 10 pixels high: the first
/// view of a graph is never below it.
pub const READABLE_ZOOM: f32 = 0.8;
/// Below this zoom text is unreadable: nodes are drawn as titled boxes with their pins and
/// wires, without widgets (viewer.rs).
pub const DETAIL_ZOOM: f32 = 0.5;
/// The farthest out Frame all (A) and the mouse wheel go.
pub const MIN_ZOOM: f32 = 0.02;
pub const MAX_ZOOM: f32 = 2.0;

/// The Space/Tab search popup: where it opened (screen and graph space).
struct Popup {
    screen: Pos2,
    graph: Pos2,
}

/// A view of the graph: graph (0, 0) at `offset` from the canvas's top-left corner, graph
/// units drawn `zoom` points wide.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct FixedView {
    pub offset: Vec2,
    pub zoom: f32,
}

impl FixedView {
    /// Unscaled, with a margin so that a node at (0, 0) has its input pins inside the canvas.
    pub const UNSCALED: FixedView = FixedView {
        offset: Vec2::splat(40.0),
        zoom: 1.0,
    };

    /// Graph to screen, for a canvas at `viewport`.
    pub fn transform(self, viewport: Rect) -> TSTransform {
        TSTransform::new(viewport.min.to_vec2() + self.offset, self.zoom)
    }
}

/// The canvas's state between frames.
pub struct Canvas {
    snarl: Snarl<NodeView>,
    /// Document node id -> snarl node.
    ids: HashMap<String, NodeId>,
    /// The document revision the view was built from.
    built: Option<(u64, u64)>,
    /// Where each node was put by the last rebuild (graph space): a node whose position differs
    /// from this when the pointer is released was dragged.
    placed: HashMap<NodeId, Pos2>,
    /// Node rectangles of the last frame (graph space).
    rects: HashMap<NodeId, Rect>,
    /// Pin rows of the last frame (graph space): (node, is input, index).
    rows: HashMap<(NodeId, bool, usize), Rect>,
    /// The transform of the last frame (graph to screen).
    transform: TSTransform,
    /// A transform to impose on the next frame (frame all / frame selected).
    impose: Option<TSTransform>,
    /// Forces the view every frame (tests: positions are predictable); `None`: the user's pan
    /// and zoom, and the whole graph framed on open.
    pub fixed_view: Option<FixedView>,
    /// The canvas's screen rectangle in the last frame.
    viewport: Rect,
    pub search: search::Search,
    popup: Option<Popup>,
    pub help_open: bool,
    refusal: Option<viewer::Refusal>,
    /// The node the diagnostics panel picked (highlighted).
    focused: Option<String>,
    /// Frame the whole graph once its nodes have been measured (on open, after Arrange).
    frame_on_open: bool,
    /// The nodes' bounding box in the last frame (graph space), to see when sizes settled.
    framed_bounds: Option<Rect>,
    /// Frames framed so far while waiting for the sizes to settle (at most 30, then it stops).
    framing_frames: u32,
    /// Each visible node's output, drawn on the window's device (none in a UI-only harness).
    pub thumbnails: thumbnails::Thumbnails,
    /// Where the nodes without a document position are shown (`place::unplaced`), and the
    /// sizes that was computed from (recomputed when the drawn sizes differ).
    auto: HashMap<String, Pos2>,
    auto_sizes: Option<matgraph_graph::edit::Sizes>,
    /// Each node's header and body sizes when last drawn in full (graph space): a node drawn
    /// without widgets (off screen, or at an unreadable zoom) takes the same room.
    parts: HashMap<NodeId, viewer::Parts>,
    /// Draw every node with its widgets at every zoom, on screen or not (the frame bench's
    /// baseline: the canvas before issue 20).
    pub full_detail: bool,
    /// The document's frames and notes (read again after every change; a drag changes this
    /// copy until it is written).
    annotations: annotations::Annotations,
    drag: Option<annotate::Drag>,
    typing: Option<annotate::Typing>,
    /// A selection made by the keyboard (Ctrl+A), which snarl cannot be told of: it stands
    /// until snarl's own selection changes (a shift-click, a box), with snarl's as it was then.
    chosen: Option<(Vec<NodeId>, Vec<NodeId>)>,
    /// How many nodes the last frame drew in full, as titled boxes, and hidden (`Detail`).
    drawn: [usize; 3],
    /// Nodes just added, to place again once drawn if they overlap (`check_placement`).
    check_placed: Option<CheckPlaced>,
    /// Where each node was when its rectangle and pin rows were recorded (park.rs moves the
    /// records with nodes moved since).
    drawn_at: HashMap<NodeId, Pos2>,
    /// The node the pointer was pressed on, kept in the snarl while the press or a menu lasts.
    press_node: Option<NodeId>,
}

/// An intent that added nodes, and what to check once they are drawn.
struct CheckPlaced {
    /// The revision right after it: any other change and the check is dropped.
    revision: u64,
    intent: Intent,
    created: Vec<String>,
    frames: u32,
    tries: u32,
}

impl Canvas {
    pub fn new(session: &Session) -> Canvas {
        let mut c = Canvas {
            snarl: Snarl::new(),
            ids: HashMap::new(),
            built: None,
            placed: HashMap::new(),
            rects: HashMap::new(),
            rows: HashMap::new(),
            transform: TSTransform::IDENTITY,
            impose: None,
            fixed_view: None,
            viewport: Rect::NOTHING,
            search: search::Search::default(),
            popup: None,
            help_open: false,
            refusal: None,
            focused: None,
            frame_on_open: true,
            framed_bounds: None,
            framing_frames: 0,
            thumbnails: thumbnails::Thumbnails::new(None),
            auto: HashMap::new(),
            auto_sizes: None,
            parts: HashMap::new(),
            full_detail: false,
            annotations: Default::default(),
            drag: None,
            typing: None,
            chosen: None,
            drawn: [0; 3],
            check_placed: None,
            drawn_at: HashMap::new(),
            press_node: None,
        };
        c.sync(session);
        c
    }

    /// The snarl node showing document node `id`.
    pub fn node_of(&self, id: &str) -> Option<NodeId> {
        self.ids.get(id).copied()
    }

    /// The rectangle (screen space) of document node `id` in the last frame.
    pub fn screen_rect(&self, id: &str) -> Option<Rect> {
        Some(self.transform.mul_rect(self.graph_rect(id)?))
    }

    /// The rectangle (graph space) of document node `id` in the last frame.
    pub fn graph_rect(&self, id: &str) -> Option<Rect> {
        self.rects.get(&self.node_of(id)?).copied()
    }

    /// Where the pin of document node `id`'s port is on screen (last frame): inputs on the
    /// node's left edge, outputs on its right, at their row's height.
    pub fn pin_pos(&self, id: &str, input: bool, port: &str) -> Option<Pos2> {
        Some(self.transform * self.pin_graph_pos(id, input, port)?)
    }

    /// [`pin_pos`](Self::pin_pos) in graph space.
    pub fn pin_graph_pos(&self, id: &str, input: bool, port: &str) -> Option<Pos2> {
        let n = self.node_of(id)?;
        let view = self.snarl.get_node(n)?;
        let index = if input {
            view.inputs.iter().position(|i| i.name == port)?
        } else {
            view.outputs.iter().position(|o| o.name == port)?
        };
        let rect = self.rects.get(&n)?;
        let row = self.rows.get(&(n, input, index))?;
        let x = if input { rect.left() } else { rect.right() };
        Some(Pos2::new(x, row.center().y))
    }

    /// The pin (node, port, is input) within a few points of `screen`.
    fn pin_at(&self, screen: Pos2) -> Option<(String, String, bool)> {
        let reach = 10.0;
        for (&(n, input, index), row) in &self.rows {
            let (Some(rect), Some(view)) = (self.rects.get(&n), self.snarl.get_node(n)) else {
                continue;
            };
            let x = if input { rect.left() } else { rect.right() };
            let at = self.transform * Pos2::new(x, row.center().y);
            if at.distance(screen) <= reach {
                let port = if input {
                    view.inputs.get(index)?.name.clone()
                } else {
                    view.outputs.get(index)?.name.clone()
                };
                return Some((view.id.clone(), port, input));
            }
        }
        None
    }

    /// While a wire is dragged over a pin it cannot connect to, the reason follows the pointer.
    fn explain_refusal_while_dragging(&self, ctx: &egui::Context, session: &Session) {
        let (down, origin, pos) = ctx.input(|i| {
            (
                i.pointer.primary_down(),
                i.pointer.press_origin(),
                i.pointer.latest_pos(),
            )
        });
        let (true, Some(origin), Some(pos)) = (down, origin, pos) else {
            return;
        };
        if origin.distance(pos) < 6.0 {
            return;
        }
        let (Some(a), Some(b)) = (self.pin_at(origin), self.pin_at(pos)) else {
            return;
        };
        let (from, to) = match (a.2, b.2) {
            (false, true) => (
                Out {
                    node: a.0,
                    port: Some(a.1),
                    swizzle: None,
                },
                In {
                    node: b.0,
                    port: b.1,
                },
            ),
            (true, false) => (
                Out {
                    node: b.0,
                    port: Some(b.1),
                    swizzle: None,
                },
                In {
                    node: a.0,
                    port: a.1,
                },
            ),
            _ => return,
        };
        if let Err(why) = session.can_connect(&from, &to) {
            egui::Tooltip::always_open(
                ctx.clone(),
                egui::LayerId::new(egui::Order::Tooltip, egui::Id::new("refusal")),
                egui::Id::new("refusal tip"),
                egui::PopupAnchor::Pointer,
            )
            .show(|ui| {
                ui.colored_label(
                    egui::Color32::from_rgb(255, 110, 100),
                    format!("cannot connect: {why}"),
                );
            });
        }
    }

    /// The view of document node `id`.
    pub fn view(&self, id: &str) -> Option<&NodeView> {
        self.snarl.get_node(self.node_of(id)?)
    }

    /// Rebuilds the snarl from the document when it changed.
    pub fn sync(&mut self, session: &Session) {
        if self.built == Some(session.version()) {
            return;
        }
        if self.built.map(|b| b.0) != Some(session.version().0) {
            // Another document: frame it once its nodes are measured.
            self.frame_on_open = true;
        }
        self.built = Some(session.version());
        self.reread_annotations(session.doc());
        let views = view::build(
            session.doc(),
            session.material.as_ref(),
            &session.diagnostics,
        );
        // Where a node without a position goes: arranged, under the placed ones (place.rs);
        // from the drawn sizes once there are some (`settle_unplaced`).
        if views.iter().any(|v| v.pos.is_none()) {
            if self.auto_sizes.is_none()
                || views
                    .iter()
                    .any(|v| v.pos.is_none() && !self.auto.contains_key(&v.id))
            {
                self.place_unplaced(session.doc());
            }
        } else {
            self.auto.clear();
            self.auto_sizes = None;
        }
        let auto = self.auto.clone();
        // Nodes gone from the document.
        let live: std::collections::HashSet<&str> = views.iter().map(|v| v.id.as_str()).collect();
        let gone: Vec<String> = self
            .ids
            .keys()
            .filter(|id| !live.contains(id.as_str()))
            .cloned()
            .collect();
        self.thumbnails.retain(|id| live.contains(id));
        for id in gone {
            if let Some(n) = self.ids.remove(&id) {
                self.snarl.remove_node(n);
                self.placed.remove(&n);
                self.rects.remove(&n);
                self.parts.remove(&n);
                self.drawn_at.remove(&n);
            }
        }
        for v in &views {
            let pos = v
                .pos
                .map(|(x, y)| Pos2::new(x, y))
                .or_else(|| auto.get(&v.id).copied())
                .unwrap_or(Pos2::ZERO);
            match self.ids.get(&v.id) {
                Some(&n) => {
                    if let Some(info) = self.snarl.get_node_info_mut(n) {
                        info.value = v.clone();
                        // The document moved it (undo of a move, a paste): follow it.
                        if self.placed.get(&n) != Some(&pos) {
                            info.pos = pos;
                        }
                    }
                    self.placed.insert(n, pos);
                }
                None => {
                    let n = self.snarl.insert_node(pos, v.clone());
                    self.ids.insert(v.id.clone(), n);
                    self.placed.insert(n, pos);
                }
            }
        }
        // Wires: all of them again, from the inputs' sources.
        let wires: Vec<(OutPinId, InPinId)> = self.snarl.wires().collect();
        for (o, i) in wires {
            self.snarl.disconnect(o, i);
        }
        for v in &views {
            let to_node = self.ids[&v.id];
            for (input, iv) in v.inputs.iter().enumerate() {
                if let Some(Remote::Node { node, port, .. }) = &iv.remote
                    && let Some(&from_node) = self.ids.get(node)
                {
                    self.snarl.connect(
                        OutPinId {
                            node: from_node,
                            output: *port,
                        },
                        InPinId {
                            node: to_node,
                            input,
                        },
                    );
                }
            }
        }
    }

    /// The screen rectangle of the row of `port` of document node `id` (last frame).
    pub fn row_rect(&self, id: &str, input: bool, port: &str) -> Option<Rect> {
        let n = self.node_of(id)?;
        let view = self.snarl.get_node(n)?;
        let index = if input {
            view.inputs.iter().position(|i| i.name == port)?
        } else {
            view.outputs.iter().position(|o| o.name == port)?
        };
        Some(self.transform.mul_rect(*self.rows.get(&(n, input, index))?))
    }

    /// The canvas's screen rectangle in the last frame.
    pub fn viewport(&self) -> Rect {
        self.viewport
    }

    /// Collapses (`open` false) or expands a node, as its header's triangle does.
    pub fn set_open(&mut self, node: NodeId, open: bool) {
        self.snarl.open_node(node, open);
    }

    /// Where node `id`'s thumbnail was on screen in the last frame.
    pub fn thumbnail_rect(&self, id: &str) -> Option<Rect> {
        Some(self.transform.mul_rect(self.thumbnails.rect(id)?))
    }

    /// Where document node `id` is shown (graph space, the corner its `"editor"` position
    /// names).
    pub fn position(&self, id: &str) -> Option<Pos2> {
        Some(self.snarl.get_node_info(self.node_of(id)?)?.pos)
    }

    /// The zoom of the last frame (screen points per graph unit).
    pub fn zoom(&self) -> f32 {
        self.transform.scaling
    }

    /// How many nodes the last frame drew with their widgets, as titled boxes (an unreadable
    /// zoom) and not at all (out of view): `[full, summary, hidden]`.
    pub fn drawn(&self) -> [usize; 3] {
        self.drawn
    }

    /// Where graph (0, 0) is on screen.
    pub fn origin(&self) -> Pos2 {
        self.transform * Pos2::ZERO
    }

    /// A screen position in graph space (last frame's transform).
    pub fn to_graph(&self, screen: Pos2) -> Pos2 {
        self.transform.inverse() * screen
    }

    /// How many wires the canvas shows.
    pub fn wire_count(&self) -> usize {
        self.snarl.wires().count()
    }

    /// The nodes selected on the canvas (document ids).
    pub fn selected(&self, ctx: &egui::Context) -> Vec<String> {
        self.selected_nodes(ctx)
            .into_iter()
            .filter_map(|n| self.snarl.get_node(n).map(|v| v.id.clone()))
            .collect()
    }

    /// The selected snarl nodes: the keyboard's selection while it stands, else snarl's.
    fn selected_nodes(&self, ctx: &egui::Context) -> Vec<NodeId> {
        let snarl_ids = egui_snarl::ui::get_selected_nodes(snarl_id(), ctx);
        match &self.chosen {
            Some((chosen, seen)) if *seen == snarl_ids => chosen.clone(),
            _ => snarl_ids,
        }
    }

    /// Selects every node (Ctrl+A).
    pub fn select_all(&mut self, ctx: &egui::Context) {
        let all = self.snarl.node_ids().map(|(n, _)| n).collect();
        self.chosen = Some((all, egui_snarl::ui::get_selected_nodes(snarl_id(), ctx)));
    }

    /// The pointer's position in graph space (or the viewport's centre).
    fn pointer_graph(&self, ctx: &egui::Context) -> (Pos2, Pos2) {
        let screen = ctx
            .input(|i| i.pointer.latest_pos())
            .filter(|p| self.viewport.contains(*p))
            .unwrap_or(self.viewport.center());
        (screen, self.transform.inverse() * screen)
    }

    /// Frames `rects` (graph space) in the viewport.
    fn frame(&mut self, rects: impl Iterator<Item = Rect>) {
        let bb = rects.fold(Rect::NOTHING, |a, r| a.union(r));
        if !bb.is_finite() || !self.viewport.is_finite() || bb.width() <= 0.0 {
            return;
        }
        let bb = bb.expand(40.0);
        let scale = self.fit_scale(bb).clamp(MIN_ZOOM, 1.5);
        let translation = self.viewport.center().to_vec2() - bb.center().to_vec2() * scale;
        self.impose = Some(TSTransform::new(translation, scale));
    }

    /// The zoom at which `bb` (graph space) just fits the viewport.
    fn fit_scale(&self, bb: Rect) -> f32 {
        (self.viewport.width() / bb.width()).min(self.viewport.height() / bb.height())
    }

    /// O: the output node at the readable zoom, at the view's right edge.
    pub fn focus_output(&mut self, doc: &matgraph_graph::edit::Doc) {
        let bb = self.rects.values().fold(Rect::NOTHING, |a, r| a.union(*r));
        if bb.is_finite() && self.viewport.is_finite() {
            self.pan_to_output(doc, bb);
        }
    }

    /// The first view of a graph (on open, after Arrange): all of it where that is readable
    /// ([`READABLE_ZOOM`] or nearer); else, at the readable zoom, the output node at the
    /// view's right edge, so that what feeds it is in view to its left.
    fn frame_first_view(&mut self, doc: &matgraph_graph::edit::Doc) {
        let bb = self.rects.values().fold(Rect::NOTHING, |a, r| a.union(*r));
        if !bb.is_finite() || !self.viewport.is_finite() || bb.width() <= 0.0 {
            return;
        }
        if self.fit_scale(bb.expand(40.0)) >= READABLE_ZOOM {
            self.frame_all();
            return;
        }
        self.pan_to_output(doc, bb);
    }

    fn pan_to_output(&mut self, doc: &matgraph_graph::edit::Doc, bb: Rect) {
        use matgraph_graph::catalog::OutputKind;
        let output = |kind: OutputKind| {
            doc.nodes()
                .find(|n| n.def().is_some_and(|d| d.output == kind))
                .and_then(|n| self.graph_rect(n.id))
        };
        let target = output(OutputKind::Surface)
            .or_else(|| output(OutputKind::Vertex))
            .unwrap_or_else(|| Rect::from_center_size(bb.right_center(), Vec2::splat(1.0)));
        let scale = READABLE_ZOOM;
        let anchor = Pos2::new(self.viewport.right() - 40.0, self.viewport.center().y);
        let point = target.right_center();
        self.impose = Some(TSTransform::new(
            anchor.to_vec2() - point.to_vec2() * scale,
            scale,
        ));
    }

    /// Positions for the nodes without one in the document (place.rs), from the sizes drawn
    /// so far.
    fn place_unplaced(&mut self, doc: &matgraph_graph::edit::Doc) {
        let sizes = self.measured_sizes();
        let placed: Vec<Rect> = doc
            .nodes()
            .filter_map(|n| {
                let [x, y] = n.position()?;
                let size = self.graph_rect(n.id).map(|r| r.size()).unwrap_or_else(|| {
                    let [w, h] = matgraph_graph::edit::estimate_size(&n);
                    vec2(w as f32, h as f32)
                });
                Some(Rect::from_min_size(Pos2::new(x as f32, y as f32), size))
            })
            .collect();
        self.auto = place::unplaced(doc, &sizes, &placed);
        self.auto_sizes = Some(sizes);
    }

    /// Once nodes without a document position have been drawn, they are arranged again from
    /// their drawn sizes (the first arrangement used estimates, which can overlap), while the
    /// user has not moved them; the session learns where they are shown, for Save.
    fn settle_unplaced(&mut self, session: &mut Session) {
        if self.auto.is_empty() {
            return;
        }
        // Only their own sizes count: a node added or grown elsewhere moves none of them.
        let measured = self.measured_sizes();
        let own = |sizes: &matgraph_graph::edit::Sizes| -> Vec<Option<[f64; 2]>> {
            self.auto.keys().map(|id| sizes.get(id).copied()).collect()
        };
        let settled = self
            .auto_sizes
            .as_ref()
            .is_some_and(|used| own(used) == own(&measured));
        if !settled {
            self.place_unplaced(session.doc());
            for (id, &pos) in &self.auto {
                let Some(&n) = self.ids.get(id) else { continue };
                let untouched = self
                    .snarl
                    .get_node_info(n)
                    .is_some_and(|info| Some(&info.pos) == self.placed.get(&n));
                if untouched && let Some(info) = self.snarl.get_node_info_mut(n) {
                    info.pos = pos;
                    self.placed.insert(n, pos);
                }
            }
        }
        session.view_positions = self
            .auto
            .iter()
            .map(|(id, p)| (id.clone(), [f64::from(p.x), f64::from(p.y)]))
            .collect();
    }

    pub fn frame_all(&mut self) {
        let rects: Vec<Rect> = self.rects.values().copied().collect();
        self.frame(rects.into_iter());
    }

    /// Each node's size (width, height, graph space) as the last frame laid it out: header,
    /// pins, settings and the thumbnail under them, as the node is drawn now (a collapsed node
    /// is its header). Nodes not drawn yet are absent (the layout estimates them).
    pub fn measured_sizes(&self) -> matgraph_graph::edit::Sizes {
        self.rects
            .iter()
            .filter_map(|(n, r)| {
                let view = self.snarl.get_node(*n)?;
                Some((
                    view.id.clone(),
                    [f64::from(r.width()), f64::from(r.height())],
                ))
            })
            .collect()
    }

    /// Arrange (L, Edit menu): the whole graph laid out left to right from the measured node
    /// sizes, one undo step, then framed once the nodes are drawn where they went.
    pub fn arrange(&mut self, session: &mut Session) {
        let sizes = self.measured_sizes();
        let before = session.revision();
        session.apply_intent(Intent::Arrange(sizes));
        if session.revision() != before {
            self.frame_on_open = true;
        }
        self.sync(session);
    }

    pub fn frame_nodes(&mut self, ids: &[String]) {
        let rects: Vec<Rect> = ids
            .iter()
            .filter_map(|id| self.rects.get(&self.node_of(id)?).copied())
            .collect();
        self.frame(rects.into_iter());
    }

    /// Shows the canvas, filling `ui`; applies what the user did to the session.
    pub fn show(&mut self, ui: &mut egui::Ui, session: &mut Session) {
        for r in std::mem::take(&mut session.requests) {
            match r {
                Request::FocusNode(id) => {
                    self.frame_nodes(std::slice::from_ref(&id));
                    self.focused = Some(id);
                }
            }
        }
        self.sync(session);
        self.viewport = ui.available_rect_before_wrap();
        let mut intents = Vec::new();
        let now = ui.input(|i| i.time);
        let impose = match self.fixed_view {
            Some(v) => Some(v.transform(self.viewport)),
            None => self.impose.take(),
        };
        let menu_note;
        // The keyboard's selection, and where its nodes are before snarl moves any of them.
        let chosen: Vec<(NodeId, Pos2)> = match &self.chosen {
            Some((nodes, seen))
                if *seen == egui_snarl::ui::get_selected_nodes(snarl_id(), ui.ctx()) =>
            {
                nodes
                    .iter()
                    .filter_map(|n| Some((*n, self.snarl.get_node_info(*n)?.pos)))
                    .collect()
            }
            _ => {
                self.chosen = None;
                Vec::new()
            }
        };
        let zoom = impose.map_or(self.transform.scaling, |t| t.scaling);
        let parking = self.park(ui.ctx(), impose.unwrap_or(self.transform));
        for (n, pos, _) in self.snarl.nodes_pos_ids() {
            self.drawn_at.insert(n, pos);
        }
        let wire_slot;
        let parked_shown;
        {
            let doc = session.doc();
            let can_connect = |from: &Out, to: &In| session.can_connect(from, to);
            let mut viewer = viewer::Viewer {
                doc,
                intents: &mut intents,
                can_connect: &can_connect,
                refusal: &mut self.refusal,
                transform: &mut self.transform,
                impose,
                rects: &mut self.rects,
                rows: &mut self.rows,
                focused: self.focused.as_deref(),
                now,
                search: &mut self.search,
                thumbnails: &mut self.thumbnails,
                screen: self.viewport,
                visible: Rect::EVERYTHING,
                zoom,
                parts: &mut self.parts,
                full_detail: self.full_detail,
                decided: HashMap::new(),
                annotations: &self.annotations,
                chosen: chosen.iter().map(|(n, _)| *n).collect(),
                menu_note: None,
                parked: &parking.nodes,
                parked_shown: 0,
                wire_slot: None,
            };
            SnarlWidget::new()
                .id(snarl_id())
                .style(style())
                .show(&mut self.snarl, &mut viewer, ui);
            menu_note = viewer.menu_note;
            wire_slot = viewer.wire_slot;
            parked_shown = viewer.parked_shown;
            self.drawn = viewer.decided.values().fold([0; 3], |mut c, d| {
                c[*d as usize] += 1;
                c
            });
        }
        self.drawn[1] += parked_shown;
        self.drawn[2] += parking.nodes.len() - parked_shown;
        if let Some((slot, layer, clip)) = wire_slot {
            let visible = self.transform.inverse().mul_rect(self.viewport);
            let wires = self.parked_wires(&parking, visible, self.transform.scaling);
            egui::Painter::new(ui.ctx().clone(), layer, clip).set(slot, egui::Shape::Vec(wires));
        }
        self.unpark(parking);
        if let Some(at) = menu_note {
            self.add_note(at);
        }
        // Framed once the nodes' sizes have settled: a node's first frame is laid out before
        // its contents are measured (framing that would cut the widest nodes off).
        let bounds = self.rects.values().fold(Rect::NOTHING, |a, r| a.union(*r));
        if self.frame_on_open && !self.rects.is_empty() && self.fixed_view.is_none() {
            self.framing_frames += 1;
            if self.framed_bounds == Some(bounds) || self.framing_frames > 30 {
                self.frame_on_open = false;
                self.framing_frames = 0;
            }
            self.frame_first_view(session.doc());
        }
        self.framed_bounds = Some(bounds);
        self.settle_unplaced(session);
        self.check_placement(session);
        self.carry_chosen(&chosen);
        self.annotations_ui(ui, &mut intents);
        self.reroute_on_double_click(ui.ctx(), &mut intents);
        self.explain_refusal_while_dragging(ui.ctx(), session);
        self.moves_on_release(ui.ctx(), &mut intents);
        self.shortcuts(ui.ctx(), session, &mut intents);
        self.popup(ui.ctx(), &mut intents);
        if self.help_open {
            help::show(ui.ctx(), &mut self.help_open);
        }
        if let Some(r) = &self.refusal
            && now - r.at < 0.05
        {
            session.status = format!("not connected: {}", r.message);
        }
        for intent in intents {
            let intent = self.in_free_space(intent);
            self.apply_placing(session, intent, 0);
        }
        self.sync(session);
    }

    /// Applies an intent; one that adds nodes is checked once they are drawn (`check_placed`).
    fn apply_placing(&mut self, session: &mut Session, intent: Intent, tries: u32) {
        let places = matches!(
            intent,
            Intent::AddNode { .. }
                | Intent::ReadProperty { .. }
                | Intent::Paste { .. }
                | Intent::Duplicate { .. }
        );
        if !places {
            session.apply_intent(intent);
            return;
        }
        let before: std::collections::HashSet<String> =
            session.doc().nodes().map(|n| n.id.to_owned()).collect();
        session.apply_intent(intent.clone());
        let created: Vec<String> = session
            .doc()
            .nodes()
            .map(|n| n.id.to_owned())
            .filter(|id| !before.contains(id))
            .collect();
        if !created.is_empty() {
            self.check_placed = Some(CheckPlaced {
                revision: session.revision(),
                intent,
                created,
                frames: 0,
                tries,
            });
        }
    }

    /// New nodes were placed from estimated sizes; once drawn (two frames: the first lays a
    /// node out before it is measured) a node that turns out larger and overlaps another is
    /// placed again from its drawn size: its step is undone and made again there, so it is
    /// still one undo step. Left alone once anything else has changed the document.
    fn check_placement(&mut self, session: &mut Session) {
        let Some(mut check) = self.check_placed.take() else {
            return;
        };
        if session.revision() != check.revision || check.tries >= 2 {
            return;
        }
        check.frames += 1;
        if check.frames < 2 {
            self.check_placed = Some(check);
            return;
        }
        let created: Vec<Rect> = check
            .created
            .iter()
            .filter_map(|id| self.graph_rect(id))
            .collect();
        let others: Vec<Rect> = self
            .rects
            .iter()
            .filter(|(n, _)| {
                self.snarl
                    .get_node(**n)
                    .is_some_and(|v| !check.created.contains(&v.id))
            })
            .map(|(_, r)| *r)
            .collect();
        let overlapping = created
            .iter()
            .any(|c| others.iter().any(|o| o.intersects(*c)));
        if !overlapping {
            return;
        }
        let bb = created.iter().fold(Rect::NOTHING, |a, r| a.union(*r));
        let spot = place::free_spot(bb, &others);
        let d = spot - bb.min;
        let shifted = match check.intent {
            Intent::AddNode { op, pos, from, to } => Intent::AddNode {
                op,
                pos: (pos.0 + d.x, pos.1 + d.y),
                from,
                to,
            },
            Intent::ReadProperty { to, name, at } => Intent::ReadProperty {
                to,
                name,
                at: at.map(|(x, y)| (x + d.x, y + d.y)),
            },
            Intent::Paste { text, pos } => Intent::Paste {
                text,
                pos: (pos.0 + d.x, pos.1 + d.y),
            },
            Intent::Duplicate { ids, offset } => Intent::Duplicate {
                ids,
                offset: (offset.0 + d.x, offset.1 + d.y),
            },
            _ => return,
        };
        session.undo();
        self.apply_placing(session, shifted, check.tries + 1);
        self.sync(session);
    }

    /// What an intent adds, moved into free space near where it was asked for (place.rs): a
    /// node near the pointer or beside the pin it connects to, a `property` node left of the
    /// input it feeds, a paste or a duplicate near its origin; never on another node.
    fn in_free_space(&self, intent: Intent) -> Intent {
        let taken: Vec<Rect> = self.rects.values().copied().collect();
        let spot = |min: Pos2, size: Vec2| place::free_spot(Rect::from_min_size(min, size), &taken);
        match intent {
            Intent::AddNode { op, pos, from, to } => {
                let size = place::estimated_size(&op);
                let at = Pos2::new(pos.0, pos.1);
                // A dropped wire's end: the new node's pins face it (inputs on its left, its
                // output on its right); the header above the end.
                let min = match (&from, &to) {
                    (None, Some(_)) => at - vec2(size.x, 24.0),
                    (Some(_), _) => at - vec2(0.0, 24.0),
                    (None, None) => at,
                };
                let p = spot(min, size);
                Intent::AddNode {
                    op,
                    pos: (p.x, p.y),
                    from,
                    to,
                }
            }
            Intent::ReadProperty { to, name, at: None } => {
                let at = self.pin_graph_pos(&to.node, true, &to.port).map(|pin| {
                    let size = place::estimated_size("property");
                    let p = spot(
                        pin - vec2(size.x + matgraph_graph::edit::GAP_X as f32, 24.0),
                        size,
                    );
                    (p.x, p.y)
                });
                Intent::ReadProperty { to, name, at }
            }
            Intent::Duplicate { ids, offset } => {
                let bb = ids
                    .iter()
                    .filter_map(|id| self.graph_rect(id))
                    .fold(Rect::NOTHING, |a, r| a.union(r));
                let offset = if bb.is_finite() {
                    let p = spot(bb.min + vec2(offset.0, offset.1), bb.size());
                    (p.x - bb.min.x, p.y - bb.min.y)
                } else {
                    offset
                };
                Intent::Duplicate { ids, offset }
            }
            Intent::Paste { text, pos } => {
                let size = matgraph_graph::edit::parse_fragment(&text)
                    .ok()
                    .map(|f| fragment_size(&f))
                    .unwrap_or(Vec2::ZERO);
                let p = spot(Pos2::new(pos.0, pos.1), size);
                Intent::Paste {
                    text,
                    pos: (p.x, p.y),
                }
            }
            other => other,
        }
    }

    /// Snarl drags one node of a selection it does not know (the keyboard's): the others of
    /// it follow by the same amount.
    fn carry_chosen(&mut self, before: &[(NodeId, Pos2)]) {
        let moved = before.iter().find_map(|(n, at)| {
            let now = self.snarl.get_node_info(*n)?.pos;
            (now != *at).then_some(now - *at)
        });
        let Some(delta) = moved else {
            return;
        };
        for (n, at) in before {
            if let Some(info) = self.snarl.get_node_info_mut(*n)
                && info.pos == *at
            {
                info.pos = *at + delta;
            }
        }
    }

    /// A double-click on a wire puts a reroute point there (one undo step).
    fn reroute_on_double_click(&self, ctx: &egui::Context, intents: &mut Vec<Intent>) {
        // A double click (or a third click right after it: egui counts clicks within 0.6 s).
        let primary = egui::PointerButton::Primary;
        if !ctx.input(|i| {
            i.pointer.button_double_clicked(primary) || i.pointer.button_triple_clicked(primary)
        }) {
            return;
        }
        let Some(screen) = ctx.input(|i| i.pointer.interact_pos()) else {
            return;
        };
        if !self.viewport.contains(screen) || self.popup.is_some() {
            return;
        }
        let at = self.to_graph(screen);
        if self.rects.values().any(|r| r.contains(at)) {
            return;
        }
        let reach = 8.0 / self.transform.scaling.max(0.01);
        let Some(to) = self.wire_at(at, reach) else {
            return;
        };
        // Centred on the click (a point is about this size as drawn).
        let min = at - vec2(20.0, 18.0);
        intents.push(Intent::Reroute {
            to,
            at: (min.x, min.y),
        });
    }

    /// The input whose wire passes within `reach` of `at` (graph space), the nearest.
    pub fn wire_at(&self, at: Pos2, reach: f32) -> Option<In> {
        let mut best: Option<(f32, In)> = None;
        for (o, i) in self.snarl.wires() {
            let (Some(from_rect), Some(to_rect)) =
                (self.rects.get(&o.node), self.rects.get(&i.node))
            else {
                continue;
            };
            let (Some(out_row), Some(in_row)) = (
                self.rows.get(&(o.node, false, o.output)),
                self.rows.get(&(i.node, true, i.input)),
            ) else {
                continue;
            };
            let from = Pos2::new(from_rect.right(), out_row.center().y);
            let to = Pos2::new(to_rect.left(), in_row.center().y);
            let d = wire_distance(from, to, at);
            if d <= reach && best.as_ref().is_none_or(|(b, _)| d < *b) {
                let Some(view) = self.snarl.get_node(i.node) else {
                    continue;
                };
                let Some(port) = view.inputs.get(i.input) else {
                    continue;
                };
                best = Some((
                    d,
                    In {
                        node: view.id.clone(),
                        port: port.name.clone(),
                    },
                ));
            }
        }
        best.map(|(_, i)| i)
    }

    /// A node drag is one move command, recorded when the pointer is released.
    fn moves_on_release(&mut self, ctx: &egui::Context, intents: &mut Vec<Intent>) {
        if !ctx.input(|i| i.pointer.any_released()) {
            return;
        }
        let moved: Vec<(String, (f32, f32))> = self
            .snarl
            .nodes_pos_ids()
            .filter(|(n, pos, _)| {
                self.placed
                    .get(n)
                    .is_some_and(|p| (*p - *pos).length() > 0.5)
            })
            .map(|(_, pos, v)| (v.id.clone(), (pos.x.round(), pos.y.round())))
            .collect();
        if let [(id, at)] = moved.as_slice()
            && let Some(to) = self.free_point_on_wire(id, *at)
        {
            intents.push(Intent::DropOnWire {
                point: id.clone(),
                to,
                at: *at,
            });
            return;
        }
        if !moved.is_empty() {
            intents.push(Intent::Move(moved));
        }
    }

    /// A reroute point with no wire in or out, dropped at `at` with its centre on a wire: the
    /// wire into which input it was dropped on.
    fn free_point_on_wire(&self, id: &str, at: (f32, f32)) -> Option<In> {
        let n = self.node_of(id)?;
        let view = self.snarl.get_node(n)?;
        let point = matgraph_graph::catalog::pass_through();
        if view.def.is_none_or(|d| d.op != point.op)
            || view.inputs.iter().any(|i| i.input.is_some())
        {
            return None;
        }
        if self.snarl.wires().any(|(o, i)| o.node == n || i.node == n) {
            return None;
        }
        let size = self.rects.get(&n)?.size();
        let centre = Pos2::new(at.0, at.1) + size * 0.5;
        self.wire_at(centre, 12.0 / self.transform.scaling.max(0.01))
    }

    fn shortcuts(&mut self, ctx: &egui::Context, session: &mut Session, intents: &mut Vec<Intent>) {
        // Clipboard events arrive even while a text field has focus; only the canvas's own
        // (nothing focused) are ours.
        let typing = ctx.egui_wants_keyboard_input();
        let events = ctx.input(|i| i.events.clone());
        let selected = self.selected(ctx);
        for e in &events {
            match e {
                egui::Event::Copy | egui::Event::Cut if !typing && !selected.is_empty() => {
                    if let Some(text) = session.copy_fragment(&selected) {
                        ctx.copy_text(text);
                        if matches!(e, egui::Event::Cut) {
                            intents.push(Intent::Remove(selected.clone()));
                        }
                    }
                }
                egui::Event::Paste(text) if !typing => {
                    let (_, graph) = self.pointer_graph(ctx);
                    intents.push(Intent::Paste {
                        text: text.clone(),
                        pos: (graph.x, graph.y),
                    });
                }
                _ => {}
            }
        }
        if typing {
            return;
        }
        let key = |k: Key, m: Modifiers| ctx.input_mut(|i| i.consume_key(m, k));
        if key(Key::Z, Modifiers::COMMAND | Modifiers::SHIFT) || key(Key::Y, Modifiers::COMMAND) {
            session.redo();
        } else if key(Key::Z, Modifiers::COMMAND) {
            session.undo();
        }
        if key(Key::S, Modifiers::COMMAND | Modifiers::SHIFT) {
            session.save_as_dialog();
        } else if key(Key::S, Modifiers::COMMAND) {
            session.save_or_ask();
        }
        if key(Key::D, Modifiers::COMMAND) && !selected.is_empty() {
            intents.push(Intent::Duplicate {
                ids: selected.clone(),
                offset: (40.0, 40.0),
            });
        }
        if (key(Key::Delete, Modifiers::NONE) || key(Key::Backspace, Modifiers::NONE))
            && !selected.is_empty()
        {
            intents.push(Intent::Remove(selected.clone()));
        }
        if key(Key::A, Modifiers::COMMAND) {
            self.select_all(ctx);
        }
        if key(Key::A, Modifiers::NONE) {
            self.frame_all();
        }
        // Before Ctrl+G, which would take it too.
        if key(Key::G, Modifiers::COMMAND | Modifiers::SHIFT) && !selected.is_empty() {
            let _ = session.convert_to_subgraph(&selected);
        }
        if key(Key::G, Modifiers::COMMAND) && !selected.is_empty() {
            self.frame_selection(&selected);
        }
        if key(Key::E, Modifiers::COMMAND)
            && let [one] = selected.as_slice()
        {
            session.open_subgraph_window(one);
        }
        if key(Key::N, Modifiers::NONE) {
            let (_, graph) = self.pointer_graph(ctx);
            self.add_note(graph);
        }
        if key(Key::O, Modifiers::NONE) {
            self.focus_output(session.doc());
        }
        if ctx.input(|i| i.key_pressed(Key::Escape)) {
            self.chosen = None;
        }
        // Arrows move the selection (Shift: farther); held or repeated, one undo step.
        let step = if ctx.input(|i| i.modifiers.shift) {
            50.0
        } else {
            10.0
        };
        let mut nudge = Vec2::ZERO;
        for (k, d) in [
            (Key::ArrowLeft, vec2(-1.0, 0.0)),
            (Key::ArrowRight, vec2(1.0, 0.0)),
            (Key::ArrowUp, vec2(0.0, -1.0)),
            (Key::ArrowDown, vec2(0.0, 1.0)),
        ] {
            if key(k, Modifiers::NONE) || key(k, Modifiers::SHIFT) {
                nudge += d * step;
            }
        }
        if nudge != Vec2::ZERO && !selected.is_empty() {
            let moves = selected
                .iter()
                .filter_map(|id| {
                    let n = self.node_of(id)?;
                    let p = self.snarl.get_node_info(n)?.pos + nudge;
                    Some((id.clone(), (p.x, p.y)))
                })
                .collect();
            intents.push(Intent::Nudge(moves));
        }
        if key(Key::F, Modifiers::NONE) {
            if selected.is_empty() {
                self.frame_all();
            } else {
                self.frame_nodes(&selected);
            }
        }
        if key(Key::L, Modifiers::NONE) {
            self.arrange(session);
        }
        if key(Key::F1, Modifiers::NONE) {
            self.help_open = !self.help_open;
        }
        if self.popup.is_none()
            && (key(Key::Space, Modifiers::NONE) || key(Key::Tab, Modifiers::NONE))
        {
            let (screen, graph) = self.pointer_graph(ctx);
            self.search.reset();
            self.popup = Some(Popup { screen, graph });
        }
    }

    /// The Space/Tab search popup at the pointer.
    fn popup(&mut self, ctx: &egui::Context, intents: &mut Vec<Intent>) {
        let Some(popup) = &self.popup else {
            return;
        };
        let (screen, graph) = (popup.screen, popup.graph);
        let mut close = ctx.input(|i| i.key_pressed(Key::Escape));
        let area = egui::Area::new(egui::Id::new("node search popup"))
            .order(egui::Order::Foreground)
            .fixed_pos(screen)
            .show(ctx, |ui| {
                egui::Frame::popup(ui.style()).show(ui, |ui| {
                    ui.label("Add node");
                    if let Some(op) = self.search.show(ui, None) {
                        intents.push(Intent::AddNode {
                            op,
                            pos: (graph.x, graph.y),
                            from: None,
                            to: None,
                        });
                        close = true;
                    }
                })
            });
        // A click elsewhere closes it.
        if ctx.input(|i| i.pointer.any_pressed())
            && ctx
                .input(|i| i.pointer.interact_pos())
                .is_some_and(|p| !area.response.rect.contains(p))
        {
            close = true;
        }
        if close {
            self.popup = None;
        }
    }
}

/// How far `at` is from the wire drawn from `from` (an output pin) to `to` (an input pin):
/// snarl's default wire leaves and enters its pins horizontally over a short stub, then runs
/// nearly straight between the stubs' ends (a degree-5 Bezier whose middle control points
/// lie on that line), so the distance to that polyline is within a few units of the curve's.
fn wire_distance(from: Pos2, to: Pos2, at: Pos2) -> f32 {
    let stub = 32.0f32.min((to - from).length() / 6.0);
    let points = [from, from + vec2(stub, 0.0), to - vec2(stub, 0.0), to];
    points
        .windows(2)
        .map(|w| segment_distance(w[0], w[1], at))
        .fold(f32::INFINITY, f32::min)
}

fn segment_distance(a: Pos2, b: Pos2, p: Pos2) -> f32 {
    let ab = b - a;
    let t = if ab.length_sq() > 0.0 {
        ((p - a).dot(ab) / ab.length_sq()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t).distance(p)
}

/// The extent of a fragment's nodes as they will be pasted (their positions, estimated sizes).
fn fragment_size(f: &matgraph_graph::edit::Fragment) -> Vec2 {
    let bb = f
        .nodes
        .iter()
        .filter_map(|(id, json)| {
            let e = json.get("editor")?;
            let (x, y) = (e.get("x")?.as_f64()?, e.get("y")?.as_f64()?);
            let [w, h] = matgraph_graph::edit::estimate_size(&matgraph_graph::edit::NodeView {
                id,
                json,
                folder: None,
            });
            Some(Rect::from_min_size(
                Pos2::new(x as f32, y as f32),
                vec2(w as f32, h as f32),
            ))
        })
        .fold(Rect::NOTHING, |a, r| a.union(r));
    if bb.is_finite() {
        bb.size()
    } else {
        Vec2::ZERO
    }
}

fn style() -> SnarlStyle {
    let mut s = SnarlStyle::new();
    s.min_scale = Some(MIN_ZOOM);
    s.max_scale = Some(MAX_ZOOM);
    s.collapsible = Some(true);
    // Pins on the frame's edge: where `pin_pos` says they are.
    s.pin_placement = Some(egui_snarl::ui::PinPlacement::Edge);
    s.centering = Some(false);
    s.bg_pattern = Some(egui_snarl::ui::BackgroundPattern::grid(
        Vec2::splat(40.0),
        0.0,
    ));
    s
}
