//! The node canvas: an egui-snarl graph that is a view of the document.
//!
//! The snarl is rebuilt from the document after every command ([`Canvas::sync`]); a document node
//! keeps its snarl node across rebuilds (so selection, collapse and measured sizes survive an
//! edit) but everything shown — ports, wires, values, badges — comes from the document and its
//! last check. The viewer never edits the snarl: `connect`, `disconnect`, the menus and the
//! inline editors produce [`Intent`]s that become document commands after the frame is drawn.

pub mod help;
pub mod pins;
pub mod search;
pub mod thumbnails;
pub mod view;
pub mod viewer;

use crate::intent::{In, Intent, Out};
use crate::session::{Request, Session};
use eframe::egui::{self, Key, Modifiers, Pos2, Rect, Vec2, emath::TSTransform};
use egui_snarl::ui::{SnarlStyle, SnarlWidget};
use egui_snarl::{InPinId, NodeId, OutPinId, Snarl};
use std::collections::HashMap;
use view::{NodeView, Remote};

/// The snarl widget's id (its selection is read back through it).
fn snarl_id() -> egui::Id {
    egui::Id::new("matgraph canvas")
}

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
        let views = view::build(
            session.doc(),
            session.material.as_ref(),
            &session.diagnostics,
        );
        // Where a node without a position goes: where Arrange would put it (sizes estimated).
        let auto: HashMap<String, Pos2> = if views.iter().any(|v| v.pos.is_none()) {
            matgraph_graph::edit::arrange(session.doc(), None)
                .into_iter()
                .map(|(id, [x, y])| (id, Pos2::new(x as f32, y as f32)))
                .collect()
        } else {
            HashMap::new()
        };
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
        let snarl_ids = egui_snarl::ui::get_selected_nodes(snarl_id(), ctx);
        snarl_ids
            .into_iter()
            .filter_map(|n| self.snarl.get_node(n).map(|v| v.id.clone()))
            .collect()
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
        let scale = (self.viewport.width() / bb.width())
            .min(self.viewport.height() / bb.height())
            .clamp(0.1, 1.5);
        let translation = self.viewport.center().to_vec2() - bb.center().to_vec2() * scale;
        self.impose = Some(TSTransform::new(translation, scale));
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
            };
            SnarlWidget::new()
                .id(snarl_id())
                .style(style())
                .show(&mut self.snarl, &mut viewer, ui);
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
            self.frame_all();
        }
        self.framed_bounds = Some(bounds);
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
            session.apply_intent(intent);
        }
        self.sync(session);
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
        if !moved.is_empty() {
            intents.push(Intent::Move(moved));
        }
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
            intents.push(Intent::Duplicate(selected.clone()));
        }
        if (key(Key::Delete, Modifiers::NONE) || key(Key::Backspace, Modifiers::NONE))
            && !selected.is_empty()
        {
            intents.push(Intent::Remove(selected.clone()));
        }
        if key(Key::A, Modifiers::NONE) {
            self.frame_all();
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

fn style() -> SnarlStyle {
    let mut s = SnarlStyle::new();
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
