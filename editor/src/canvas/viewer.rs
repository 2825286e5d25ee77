//! The `SnarlViewer`: draws nodes from their [`NodeView`] and turns what the user does into
//! [`Intent`]s. It never changes the snarl: a connection the document accepts comes back as a
//! wire when the view is rebuilt after the command; one it refuses never appears.

use super::pins;
use super::search;
use super::thumbnails::{self, Thumbnails};
use super::view::{NodeView, Remote};
use crate::intent::{In, Intent, Out};
use eframe::egui::{self, Color32, RichText, Ui, emath::TSTransform};
use egui_snarl::ui::{AnyPins, PinInfo, SnarlViewer};
use egui_snarl::{InPin, NodeId, OutPin, Snarl};
use matgraph_graph::catalog::{PortDefault, SettingKind};
use matgraph_graph::edit::{Doc, Input};
use matgraph_graph::{Severity, Type};
use serde_json::Value;
use std::collections::HashMap;

/// Decides whether a wire may be made, and why not, in the compiler's words.
pub type CanConnect<'a> = dyn Fn(&Out, &In) -> Result<(), String> + 'a;

/// A refused connection, shown at its input for a while.
#[derive(Clone, Debug)]
pub struct Refusal {
    pub to: In,
    pub message: String,
    pub at: f64,
}

/// The viewer of one frame.
pub struct Viewer<'a> {
    pub doc: &'a Doc,
    pub intents: &'a mut Vec<Intent>,
    pub can_connect: &'a CanConnect<'a>,
    pub refusal: &'a mut Option<Refusal>,
    /// The transform of this frame (graph to screen), read by the canvas for popups.
    pub transform: &'a mut TSTransform,
    /// A transform to impose this frame (frame all / selected; identity in tests).
    pub impose: Option<TSTransform>,
    /// Node rectangles in graph space, for framing.
    pub rects: &'a mut HashMap<NodeId, egui::Rect>,
    /// Each pin row's rectangle (graph space): (node, is input, index).
    pub rows: &'a mut HashMap<(NodeId, bool, usize), egui::Rect>,
    /// Nodes to draw highlighted (the diagnostics panel's pick).
    pub focused: Option<&'a str>,
    pub now: f64,
    pub search: &'a mut search::Search,
    pub thumbnails: &'a mut Thumbnails,
    /// The canvas on screen; with this frame's transform, what part of the graph is in view.
    pub screen: egui::Rect,
    /// The graph-space rectangle in view this frame (set in `current_transform`).
    pub visible: egui::Rect,
    pub zoom: f32,
    /// Header and body sizes of nodes last drawn in full.
    pub parts: &'a mut HashMap<NodeId, Parts>,
    /// Every node in full, on screen or not, at every zoom (the bench's baseline).
    pub full_detail: bool,
    /// Each node's [`Detail`] this frame, decided once per node (its parts must agree).
    pub decided: HashMap<NodeId, Detail>,
    /// Frames and notes, drawn behind the nodes.
    pub annotations: &'a super::annotations::Annotations,
    /// The keyboard's selection (Ctrl+A), drawn as selected (snarl draws its own).
    pub chosen: std::collections::HashSet<NodeId>,
    /// "Add sticky note" picked in the canvas menu, there (graph space).
    pub menu_note: Option<egui::Pos2>,
    /// Nodes out of the snarl this frame (`park.rs`): drawn here as boxes at an unreadable zoom.
    pub parked: &'a [super::park::Parked],
    /// How many of them were drawn; where the wires with a parked end go (behind the nodes).
    pub parked_shown: usize,
    pub wire_slot: Option<(egui::layers::ShapeIdx, egui::LayerId, egui::Rect)>,
}

/// A reroute point (the catalog's pass-through): drawn as a small box with its two pins, no
/// title or labels.
fn is_point(view: &NodeView) -> bool {
    view.def
        .is_some_and(|d| d.op == matgraph_graph::catalog::pass_through().op)
}

/// The room a node's header and body took when last drawn with their widgets (graph space),
/// which the node keeps while it is drawn without them, so that it neither changes size nor
/// moves its pins (and wires) when it leaves the view or the zoom.
#[derive(Copy, Clone, Debug, Default)]
pub struct Parts {
    pub header: egui::Vec2,
    pub body: egui::Vec2,
    /// Drawn in full twice at the same size: snarl sizes a node from its previous frame, so
    /// its first frame's rectangle is not yet its size.
    pub settled: bool,
}

/// How much of a node is drawn this frame.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
#[repr(usize)]
pub enum Detail {
    /// Every widget.
    Full,
    /// In view at a zoom where text is unreadable: a titled box with its pins (and wires).
    Summary,
    /// Out of view: only the room it takes (its pins still anchor the wires that reach the
    /// view).
    Hidden,
}

fn out_of(snarl: &Snarl<NodeView>, pin: &OutPin) -> Option<Out> {
    let n = snarl.get_node(pin.id.node)?;
    let name = n.outputs.get(pin.id.output)?.name.clone();
    Some(Out {
        node: n.id.clone(),
        // The first output is the node's default: `albedo`, not `albedo.rgba`, as people
        // write it.
        port: (pin.id.output > 0).then_some(name),
        swizzle: None,
    })
}

fn in_of(snarl: &Snarl<NodeView>, pin: &InPin) -> Option<In> {
    let n = snarl.get_node(pin.id.node)?;
    Some(In {
        node: n.id.clone(),
        port: n.inputs.get(pin.id.input)?.name.clone(),
    })
}

/// A literal's components.
fn literal_values(input: Option<&Input>, default: Option<PortDefault>) -> Option<Vec<f64>> {
    match input {
        Some(Input::Literal(Value::Number(x))) => x.as_f64().map(|x| vec![x]),
        Some(Input::Literal(Value::Array(v))) => v.iter().map(Value::as_f64).collect(),
        Some(Input::Literal(Value::Bool(b))) => Some(vec![if *b { 1.0 } else { 0.0 }]),
        Some(_) => None,
        None => match default {
            Some(PortDefault::Value(v)) => Some(v.to_vec()),
            _ => None,
        },
    }
}

fn severity_badge(ui: &mut Ui, problems: &[(Severity, String)]) {
    let errors = problems
        .iter()
        .filter(|(s, _)| *s == Severity::Error)
        .count();
    let warnings = problems.len() - errors;
    let text = problems
        .iter()
        .map(|(s, m)| {
            let tag = if *s == Severity::Error {
                "error"
            } else {
                "warning"
            };
            format!("{tag}: {m}")
        })
        .collect::<Vec<_>>()
        .join("\n");
    if errors > 0 {
        ui.label(RichText::new(format!("⛔{errors}")).color(Color32::from_rgb(255, 90, 80)))
            .on_hover_text(&text);
    } else if warnings > 0 {
        ui.label(RichText::new(format!("⚠{warnings}")).color(Color32::from_rgb(250, 200, 60)))
            .on_hover_text(&text);
    }
}

impl Viewer<'_> {
    /// How node `node` is drawn this frame: from last frame's rectangle against this frame's
    /// view (a margin for nodes being dragged in); a node never drawn is drawn in full, so that
    /// it is measured.
    pub fn detail(&mut self, node: NodeId) -> Detail {
        if let Some(d) = self.decided.get(&node) {
            return *d;
        }
        let d = self.decide(node);
        self.decided.insert(node, d);
        d
    }

    fn decide(&self, node: NodeId) -> Detail {
        if self.full_detail {
            return Detail::Full;
        }
        let (Some(rect), Some(true)) = (
            self.rects.get(&node),
            self.parts.get(&node).map(|p| p.settled),
        ) else {
            return Detail::Full;
        };
        let margin = 64.0 / self.zoom.max(0.01);
        if !rect.intersects(self.visible.expand(margin)) {
            Detail::Hidden
        } else if self.zoom < super::DETAIL_ZOOM {
            Detail::Summary
        } else {
            Detail::Full
        }
    }

    /// The node's thumbnail, dimmed while stale, or its place while none is drawn yet; a node
    /// shown on screen is queued for drawing.
    fn thumbnail(&mut self, ui: &mut Ui, id: &str) {
        if !self.thumbnails.has_slot(id) {
            return;
        }
        let size = egui::Vec2::splat(thumbnails::SIZE as f32);
        let rect = match self.thumbnails.shown(id) {
            Some(shown) => {
                let tint = if shown.stale {
                    thumbnails::STALE_TINT
                } else {
                    Color32::WHITE
                };
                let image = egui::Image::new((shown.texture, size))
                    .tint(tint)
                    .alt_text(format!("thumbnail of {id}"));
                ui.add(image).rect
            }
            None => ui.allocate_exact_size(size, egui::Sense::hover()).0,
        };
        if ui.is_rect_visible(rect) {
            self.thumbnails.mark_visible(id, rect);
        }
    }

    /// The mark of an implicit conversion at input `index`, with the swizzles that make a
    /// truncation explicit (the compiler warns about an implicit one).
    fn conversion_mark(
        &mut self,
        ui: &mut Ui,
        view: &NodeView,
        index: usize,
        (node, port): (&String, usize),
        from: Type,
        to: Type,
    ) {
        use matgraph_graph::types::{Conversion, conversion};
        let c = conversion(from, to);
        let (Some(fw), Some(tw)) = (from.width(), to.width()) else {
            return;
        };
        match c {
            Conversion::Truncation | Conversion::NarrowingTruncation => {
                let name = &view.inputs[index].name;
                let masks: Vec<String> = ["rgba", "xyzw"]
                    .iter()
                    .map(|m| m[..usize::from(tw)].to_owned())
                    .chain(
                        (tw == 1)
                            .then(|| {
                                ["g", "b", "a"]
                                    .iter()
                                    .take(usize::from(fw) - 1)
                                    .map(|m| (*m).to_owned())
                            })
                            .into_iter()
                            .flatten(),
                    )
                    .collect();
                let port_name = self
                    .doc
                    .node(node)
                    .and_then(|n| n.def())
                    .and_then(|d| d.outputs.get(port))
                    .filter(|_| port > 0)
                    .map(|o| o.name.to_owned());
                ui.menu_button(
                    RichText::new("✂").color(Color32::from_rgb(250, 200, 60)),
                    |ui| {
                        ui.label(format!("{from} is truncated to {to}: pick the components"));
                        for m in masks {
                            if ui.button(format!(".{m}")).clicked() {
                                self.intents.push(Intent::Connect {
                                    from: Out {
                                        node: node.clone(),
                                        port: port_name.clone(),
                                        swizzle: Some(m),
                                    },
                                    to: In {
                                        node: view.id.clone(),
                                        port: name.clone(),
                                    },
                                });
                                ui.close();
                            }
                        }
                    },
                )
                .response
                .on_hover_text(format!(
                    "{from} truncated to {to} (implicit: the compiler warns)"
                ));
            }
            _ if fw == 1 && tw > 1 => {
                ui.label(RichText::new("⇉").weak())
                    .on_hover_text(format!("{from} broadcast to {to}"));
            }
            _ => {}
        }
    }

    /// The inline editor of an unconnected input: a literal's components (drag values, a colour
    /// button for the catalog's colour ports) and a menu to read a property instead.
    fn inline_editor(&mut self, ui: &mut Ui, view: &NodeView, index: usize) {
        let input = &view.inputs[index];
        let to = In {
            node: view.id.clone(),
            port: input.name.clone(),
        };
        if let Some(mut values) = literal_values(input.input.as_ref(), input.default) {
            let mut changed = false;
            let colour = values.len() >= 3
                && values.len() <= 4
                && view
                    .def
                    .and_then(|d| d.input(&input.name))
                    .is_some_and(|p| p.colour)
                && input
                    .ty
                    .is_none_or(|t| t.elem().is_some_and(|e| e.is_float()));
            if colour {
                let mut rgba = [0f32; 4];
                for (i, v) in values.iter().enumerate().take(4) {
                    rgba[i] = *v as f32;
                }
                if values.len() == 3 {
                    rgba[3] = 1.0;
                    let mut rgb = [rgba[0], rgba[1], rgba[2]];
                    if ui.color_edit_button_rgb(&mut rgb).changed() {
                        values = rgb.iter().map(|&x| f64::from(x)).collect();
                        changed = true;
                    }
                } else if ui.color_edit_button_rgba_unmultiplied(&mut rgba).changed() {
                    values = rgba.iter().map(|&x| f64::from(x)).collect();
                    changed = true;
                }
            }
            let mut ended = false;
            for v in values.iter_mut() {
                let r = ui.add(
                    egui::DragValue::new(v)
                        .speed(0.01)
                        .max_decimals(3)
                        .min_decimals(1),
                );
                changed |= r.changed();
                ended |= r.drag_stopped() || r.lost_focus();
            }
            if changed {
                let value = if values.len() == 1 {
                    serde_json::json!(values[0])
                } else {
                    serde_json::json!(values)
                };
                self.intents.push(Intent::SetInput {
                    to: to.clone(),
                    value,
                });
            }
            if ended {
                self.intents.push(Intent::EndEdit);
            }
        }
        // Properties that this input can read (through a `property` node).
        let names: Vec<String> = self.doc.properties().map(|(n, _)| n.to_owned()).collect();
        if !names.is_empty() {
            ui.menu_button("@", |ui| {
                for name in names {
                    if ui.button(format!("@{name}")).clicked() {
                        self.intents.push(Intent::ReadProperty {
                            to: to.clone(),
                            name,
                            at: None,
                        });
                        ui.close();
                    }
                }
            })
            .response
            .on_hover_text("read a material property");
        }
    }

    fn settings(&mut self, ui: &mut Ui, view: &NodeView) {
        let Some(def) = view.def else {
            let why = view.placeholder.clone().unwrap_or_default();
            ui.label(RichText::new(why).color(Color32::from_rgb(255, 90, 80)));
            return;
        };
        let properties: Vec<String> = self.doc.properties().map(|(n, _)| n.to_owned()).collect();
        for s in def.settings {
            let current = view.setting(s.name).cloned();
            ui.horizontal(|ui| {
                ui.label(s.name);
                let push = |intents: &mut Vec<Intent>, value: Option<Value>| {
                    intents.push(Intent::SetSetting {
                        node: view.id.clone(),
                        name: s.name.to_owned(),
                        value,
                    });
                };
                match s.kind {
                    SettingKind::Choice(words) => {
                        let text = match &current {
                            Some(Value::String(w)) => w.clone(),
                            _ => s.default.unwrap_or("").to_owned(),
                        };
                        egui::ComboBox::from_id_salt((&view.id, s.name))
                            .selected_text(&text)
                            .show_ui(ui, |ui| {
                                for w in words {
                                    if ui.selectable_label(text == *w, *w).clicked() && text != *w {
                                        push(self.intents, Some(Value::from(*w)));
                                    }
                                }
                            });
                    }
                    SettingKind::Number { min, max } => {
                        let mut x = match &current {
                            Some(v) => v.as_f64().unwrap_or(min),
                            _ => s.default.and_then(|d| d.parse().ok()).unwrap_or(min),
                        };
                        let r = ui.add(egui::DragValue::new(&mut x).range(min..=max).speed(0.01));
                        if r.changed() {
                            push(self.intents, Some(serde_json::json!(x)));
                        }
                        if r.drag_stopped() || r.lost_focus() {
                            self.intents.push(Intent::EndEdit);
                        }
                    }
                    SettingKind::Type => {
                        let text = match &current {
                            Some(Value::String(t)) => t.clone(),
                            _ => "(auto)".to_owned(),
                        };
                        egui::ComboBox::from_id_salt((&view.id, s.name))
                            .selected_text(&text)
                            .show_ui(ui, |ui| {
                                if !s.required
                                    && ui.selectable_label(current.is_none(), "(auto)").clicked()
                                {
                                    push(self.intents, None);
                                }
                                for t in type_names() {
                                    if ui.selectable_label(text == t, &t).clicked() {
                                        push(self.intents, Some(Value::from(t)));
                                    }
                                }
                            });
                    }
                    // A custom function's `inputs`/`outputs` are edited as their JSON object.
                    SettingKind::Literal
                    | SettingKind::Text
                    | SettingKind::PropertyName
                    | SettingKind::Ports => {
                        let text = match &current {
                            Some(Value::String(w)) => w.clone(),
                            Some(v) => v.to_string(),
                            None => String::new(),
                        };
                        let id = ui.id().with((&view.id, s.name, "edit"));
                        // The text being typed lives in egui's memory until it is committed
                        // (Enter or focus lost), so that a half-typed value is not a command.
                        let mut buffer = ui
                            .data_mut(|d| d.get_temp::<String>(id))
                            .unwrap_or_else(|| text.clone());
                        let r = ui.add(egui::TextEdit::singleline(&mut buffer).desired_width(80.0));
                        if r.changed() {
                            ui.data_mut(|d| d.insert_temp(id, buffer.clone()));
                        }
                        if r.lost_focus() {
                            ui.data_mut(|d| d.remove::<String>(id));
                            if buffer != text {
                                let value = if matches!(
                                    s.kind,
                                    SettingKind::Literal | SettingKind::Ports
                                ) {
                                    serde_json::from_str::<Value>(buffer.trim()).ok()
                                } else {
                                    Some(Value::from(buffer))
                                };
                                if value.is_some() {
                                    push(self.intents, value);
                                }
                            }
                        }
                        // A setting that names a property (`property`'s `name`): offer the
                        // blackboard's names.
                        if matches!(s.kind, SettingKind::PropertyName) && !properties.is_empty() {
                            ui.menu_button("▾", |ui| {
                                for p in &properties {
                                    if ui.button(p).clicked() {
                                        push(self.intents, Some(Value::from(p.clone())));
                                        ui.close();
                                    }
                                }
                            });
                        }
                    }
                }
            });
        }
    }
}

/// A pin's shape: a square for a resource (a texture), a circle for a value.
fn pin_shape(ty: Option<Type>) -> PinInfo {
    if ty.is_some_and(Type::is_resource) {
        PinInfo::square()
    } else {
        PinInfo::circle()
    }
}

/// Every value type name, for the `type` settings.
fn type_names() -> Vec<String> {
    let mut v = Vec::new();
    for e in ["float", "half", "fixed", "int", "bool"] {
        v.push(e.to_owned());
        for w in 2..=4 {
            v.push(format!("{e}{w}"));
        }
    }
    for e in ["float", "half", "fixed"] {
        for r in 2..=4 {
            v.push(format!("{e}{r}x{r}"));
        }
    }
    v
}

impl SnarlViewer<NodeView> for Viewer<'_> {
    fn title(&mut self, node: &NodeView) -> String {
        node.op.clone()
    }

    fn show_header(
        &mut self,
        node: NodeId,
        _inputs: &[InPin],
        _outputs: &[OutPin],
        ui: &mut Ui,
        snarl: &mut Snarl<NodeView>,
    ) {
        if self.detail(node) != Detail::Full {
            let size = self.parts.get(&node).map_or(egui::Vec2::ZERO, |p| p.header);
            ui.allocate_space(size);
            return;
        }
        let view = &snarl[node];
        if is_point(view) {
            let r = ui.allocate_space(egui::vec2(4.0, 4.0)).1;
            self.parts.entry(node).or_default().header = r.size();
            return;
        }
        let r = ui.horizontal(|ui| {
            let title = RichText::new(&view.op).strong();
            let title = if view.placeholder.is_some() {
                title.color(Color32::from_rgb(255, 90, 80))
            } else {
                title
            };
            let r = ui.label(title);
            if let Some(def) = view.def {
                r.on_hover_text(def.doc);
            }
            ui.label(RichText::new(&view.id).weak().small());
            let problems: Vec<_> = view.all_problems().cloned().collect();
            severity_badge(ui, &problems);
        });
        self.parts.entry(node).or_default().header = r.response.rect.size();
    }

    fn inputs(&mut self, node: &NodeView) -> usize {
        node.inputs.len()
    }

    fn outputs(&mut self, node: &NodeView) -> usize {
        node.outputs.len()
    }

    fn show_input(
        &mut self,
        pin: &InPin,
        ui: &mut Ui,
        snarl: &mut Snarl<NodeView>,
    ) -> impl egui_snarl::ui::SnarlPin + 'static {
        let index = pin.id.input;
        if self.detail(pin.id.node) != Detail::Full {
            let key = (pin.id.node, true, index);
            let size = self.rows.get(&key).map_or(egui::Vec2::ZERO, |r| r.size());
            let rect = ui.allocate_space(size).1;
            self.rows.insert(key, rect);
            let input = snarl[pin.id.node].inputs.get(index);
            let ty = input.and_then(|i| i.ty.or(i.arriving));
            let arriving = input.and_then(|i| i.arriving).or(ty);
            return pin_shape(ty)
                .with_fill(pins::color(ty))
                .with_wire_color(pins::color(arriving));
        }
        let view = snarl[pin.id.node].clone();
        let Some(input) = view.inputs.get(index) else {
            return PinInfo::circle();
        };
        let shown_ty = input.ty.or(input.arriving);
        let refused = self
            .refusal
            .as_ref()
            .filter(|r| r.to.node == view.id && r.to.port == input.name && self.now - r.at < 6.0)
            .map(|r| r.message.clone());
        if is_point(&view) {
            let rect = ui.allocate_space(egui::vec2(8.0, 16.0)).1;
            self.rows.insert((pin.id.node, true, index), rect);
            return pin_shape(shown_ty)
                .with_fill(pins::color(shown_ty))
                .with_wire_color(pins::color(input.arriving.or(shown_ty)));
        }
        let row = ui.horizontal(|ui| {
            let name = ui.label(&input.name);
            ui.label(RichText::new(pins::label(input.ty)).small().weak());
            match &input.remote {
                Some(Remote::Node {
                    swizzle: Some(s), ..
                }) => {
                    ui.label(RichText::new(format!(".{s}")).monospace().small());
                }
                Some(Remote::Property { name, swizzle }) => {
                    let text = match swizzle {
                        Some(s) => format!("@{name}.{s}"),
                        None => format!("@{name}"),
                    };
                    ui.label(
                        RichText::new(text)
                            .monospace()
                            .color(pins::color(input.arriving)),
                    );
                    if ui.small_button("×").on_hover_text("disconnect").clicked() {
                        self.intents.push(Intent::Disconnect {
                            to: In {
                                node: view.id.clone(),
                                port: input.name.clone(),
                            },
                        });
                    }
                }
                Some(Remote::Node { .. }) => {}
                None => self.inline_editor(ui, &view, index),
            }
            // An implicit conversion on the wire (a wider vector truncated, a scalar
            // broadcast) is marked; a truncation offers the explicit swizzle instead.
            if let (
                Some(Remote::Node {
                    node,
                    port,
                    swizzle: None,
                }),
                Some(from),
                Some(to),
            ) = (&input.remote, input.arriving, input.ty)
            {
                self.conversion_mark(ui, &view, index, (node, *port), from, to);
            }
            if !input.problems.is_empty() {
                severity_badge(ui, &input.problems);
            }
            if let Some(message) = &refused {
                ui.label(RichText::new("✖").color(Color32::from_rgb(255, 90, 80)))
                    .on_hover_text(message);
                name.on_hover_text(message);
            }
        });
        self.rows
            .insert((pin.id.node, true, index), row.response.rect);
        let colour = pins::color(shown_ty);
        let info = pin_shape(input.ty)
            .with_fill(colour)
            .with_wire_color(pins::color(input.arriving.or(shown_ty)));
        if refused.is_some() {
            info.with_stroke(egui::Stroke::new(2.0, Color32::from_rgb(255, 90, 80)))
        } else {
            info
        }
    }

    fn show_output(
        &mut self,
        pin: &OutPin,
        ui: &mut Ui,
        snarl: &mut Snarl<NodeView>,
    ) -> impl egui_snarl::ui::SnarlPin + 'static {
        let view = &snarl[pin.id.node];
        let Some(output) = view.outputs.get(pin.id.output) else {
            return PinInfo::circle();
        };
        if self.detail(pin.id.node) != Detail::Full {
            let key = (pin.id.node, false, pin.id.output);
            let size = self.rows.get(&key).map_or(egui::Vec2::ZERO, |r| r.size());
            let rect = ui.allocate_space(size).1;
            self.rows.insert(key, rect);
            let colour = pins::color(output.ty);
            return pin_shape(output.ty)
                .with_fill(colour)
                .with_wire_color(colour);
        }
        let point = is_point(view);
        let row = ui.horizontal(|ui| {
            if point {
                ui.allocate_space(egui::vec2(8.0, 16.0));
                return;
            }
            ui.label(RichText::new(pins::label(output.ty)).small().weak());
            ui.label(&output.name);
        });
        self.rows
            .insert((pin.id.node, false, pin.id.output), row.response.rect);
        let colour = pins::color(output.ty);
        pin_shape(output.ty)
            .with_fill(colour)
            .with_wire_color(colour)
    }

    fn has_body(&mut self, node: &NodeView) -> bool {
        node.def.is_none_or(|d| !d.settings.is_empty())
    }

    fn show_body(
        &mut self,
        node: NodeId,
        _inputs: &[InPin],
        _outputs: &[OutPin],
        ui: &mut Ui,
        snarl: &mut Snarl<NodeView>,
    ) {
        if self.detail(node) != Detail::Full {
            let size = self.parts.get(&node).map_or(egui::Vec2::ZERO, |p| p.body);
            ui.allocate_space(size);
            return;
        }
        let view = snarl[node].clone();
        let r = ui.vertical(|ui| self.settings(ui, &view));
        self.parts.entry(node).or_default().body = r.response.rect.size();
    }

    /// The thumbnail goes under the pins, as Shader Graph has it, so that it makes nodes taller
    /// and not wider.
    fn has_footer(&mut self, node: &NodeView) -> bool {
        !is_point(node) && self.thumbnails.has_slot(&node.id)
    }

    fn show_footer(
        &mut self,
        node: NodeId,
        _inputs: &[InPin],
        _outputs: &[OutPin],
        ui: &mut Ui,
        snarl: &mut Snarl<NodeView>,
    ) {
        // Snarl lays a collapsed node's payload out too (clipped, for the animation): a
        // collapsed node's thumbnail is not visible, and not drawn.
        if self.detail(node) != Detail::Full {
            let size = egui::Vec2::splat(thumbnails::SIZE as f32);
            ui.allocate_space(size);
            return;
        }
        if snarl.get_node_info(node).is_some_and(|n| n.open) {
            let id = snarl[node].id.clone();
            self.thumbnail(ui, &id);
        }
    }

    fn node_frame(
        &mut self,
        default: egui::Frame,
        node: NodeId,
        _inputs: &[InPin],
        _outputs: &[OutPin],
        snarl: &Snarl<NodeView>,
    ) -> egui::Frame {
        let view = &snarl[node];
        let default = if is_point(view) {
            default.inner_margin(egui::Margin::same(2))
        } else {
            default
        };
        if self.chosen.contains(&node) {
            default.stroke(egui::Stroke::new(2.0, Color32::from_rgb(255, 200, 90)))
        } else if self.focused == Some(view.id.as_str()) {
            default.stroke(egui::Stroke::new(2.5, Color32::from_rgb(120, 200, 255)))
        } else if view.errors() > 0 || view.def.is_none() {
            default.stroke(egui::Stroke::new(1.5, Color32::from_rgb(220, 70, 60)))
        } else {
            default
        }
    }

    fn final_node_rect(
        &mut self,
        node: NodeId,
        rect: egui::Rect,
        ui: &mut Ui,
        snarl: &mut Snarl<NodeView>,
    ) {
        let before = self.rects.insert(node, rect);
        let detail = self.detail(node);
        if detail == Detail::Full
            && let Some(parts) = self.parts.get_mut(&node)
        {
            parts.settled = before.is_some_and(|b| b.size() == rect.size());
        }
        if detail == Detail::Summary {
            super::title::paint_title(ui.painter(), rect, &snarl[node], self.zoom);
        }
    }

    fn has_node_menu(&mut self, _node: &NodeView) -> bool {
        true
    }

    fn show_node_menu(
        &mut self,
        node: NodeId,
        _inputs: &[InPin],
        _outputs: &[OutPin],
        ui: &mut Ui,
        snarl: &mut Snarl<NodeView>,
    ) {
        let id = snarl[node].id.clone();
        if ui.button("Duplicate (Ctrl+D)").clicked() {
            self.intents.push(Intent::Duplicate {
                ids: vec![id.clone()],
                offset: (40.0, 40.0),
            });
            ui.close();
        }
        if ui.button("Delete (Del)").clicked() {
            self.intents.push(Intent::Remove(vec![id]));
            ui.close();
        }
        let open = snarl.get_node_info(node).is_some_and(|n| n.open);
        if ui
            .button(if open { "Collapse" } else { "Expand" })
            .clicked()
        {
            snarl.open_node(node, !open);
            ui.close();
        }
    }

    fn has_graph_menu(&mut self, _pos: egui::Pos2, _snarl: &mut Snarl<NodeView>) -> bool {
        true
    }

    fn show_graph_menu(&mut self, pos: egui::Pos2, ui: &mut Ui, _snarl: &mut Snarl<NodeView>) {
        if ui.button("Add sticky note  (N)").clicked() {
            self.menu_note = Some(pos);
            ui.close();
        }
        ui.separator();
        ui.label("Add node");
        if let Some(op) = self.search.show(ui, None) {
            self.intents.push(Intent::AddNode {
                op,
                pos: (pos.x, pos.y),
                from: None,
                to: None,
            });
            ui.close();
        }
    }

    fn has_dropped_wire_menu(&mut self, _src: AnyPins, _snarl: &mut Snarl<NodeView>) -> bool {
        true
    }

    fn show_dropped_wire_menu(
        &mut self,
        pos: egui::Pos2,
        ui: &mut Ui,
        src: AnyPins,
        snarl: &mut Snarl<NodeView>,
    ) {
        let (from, to) = match src {
            AnyPins::Out(pins) => (
                pins.first().and_then(|p| out_of(snarl, &snarl.out_pin(*p))),
                None,
            ),
            AnyPins::In(pins) => (
                None,
                pins.first().and_then(|p| in_of(snarl, &snarl.in_pin(*p))),
            ),
        };
        let filter = match src {
            AnyPins::Out(pins) => search::WireFilter::FromOutput(
                pins.first()
                    .and_then(|p| snarl.get_node(p.node)?.outputs.get(p.output)?.ty),
            ),
            AnyPins::In(pins) => search::WireFilter::IntoInput(pins.first().and_then(|p| {
                let input = snarl.get_node(p.node)?.inputs.get(p.input)?;
                input.ty
            })),
        };
        ui.label("Add a connected node");
        if let Some(op) = self.search.show(ui, Some(filter)) {
            self.intents.push(Intent::AddNode {
                op,
                pos: (pos.x, pos.y),
                from,
                to,
            });
            ui.close();
        }
    }

    fn connect(&mut self, from: &OutPin, to: &InPin, snarl: &mut Snarl<NodeView>) {
        let (Some(from), Some(to)) = (out_of(snarl, from), in_of(snarl, to)) else {
            return;
        };
        match (self.can_connect)(&from, &to) {
            Ok(()) => self.intents.push(Intent::Connect { from, to }),
            Err(message) => {
                *self.refusal = Some(Refusal {
                    to,
                    message,
                    at: self.now,
                })
            }
        }
    }

    fn disconnect(&mut self, _from: &OutPin, to: &InPin, snarl: &mut Snarl<NodeView>) {
        if let Some(to) = in_of(snarl, to) {
            self.intents.push(Intent::Disconnect { to });
        }
    }

    fn drop_inputs(&mut self, pin: &InPin, snarl: &mut Snarl<NodeView>) {
        if let Some(to) = in_of(snarl, pin) {
            self.intents.push(Intent::Disconnect { to });
        }
    }

    fn drop_outputs(&mut self, pin: &OutPin, snarl: &mut Snarl<NodeView>) {
        for remote in &pin.remotes {
            if let Some(to) = in_of(snarl, &snarl.in_pin(*remote)) {
                self.intents.push(Intent::Disconnect { to });
            }
        }
    }

    fn draw_background(
        &mut self,
        background: Option<&egui_snarl::ui::BackgroundPattern>,
        viewport: &egui::Rect,
        snarl_style: &egui_snarl::ui::SnarlStyle,
        style: &egui::Style,
        painter: &egui::Painter,
        _snarl: &Snarl<NodeView>,
    ) {
        if let Some(background) = background {
            background.draw(viewport, snarl_style, style, painter);
        }
        self.annotations.paint(painter, *viewport);
        self.wire_slot = Some((
            painter.add(egui::Shape::Noop),
            painter.layer_id(),
            painter.clip_rect(),
        ));
        if self.zoom < super::DETAIL_ZOOM {
            self.parked_shown = super::park::paint_boxes(
                painter,
                self.parked,
                self.rects,
                self.rows,
                *viewport,
                self.zoom,
            );
        }
    }

    fn current_transform(&mut self, to_global: &mut TSTransform, _snarl: &mut Snarl<NodeView>) {
        if let Some(t) = self.impose {
            *to_global = t;
        }
        *self.transform = *to_global;
        self.visible = to_global.inverse().mul_rect(self.screen);
        self.zoom = to_global.scaling;
    }
}
