//! Nodes that need no layout this frame are taken out of the snarl for the frame ("parked"), so
//! that they cost nothing: egui-snarl lays out and interacts with every node it holds, every
//! frame, and finds each pin's wires by scanning all wires (quadratic in the graph's size).
//!
//! A node is parked when it is out of view, or, at an unreadable zoom, when it is not under the
//! pointer, selected, or the start of a drag (a box selection, with Shift held, or an open menu
//! keeps every node in view, so snarl can select them or the menu stays). The canvas draws what
//! is in view of the parked nodes itself, as titled boxes with their pins, and every wire that
//! has a parked end, from the rectangles and pin rows recorded when the nodes were last laid out
//! (moved with the nodes since). After the frame the parked nodes go back under the same snarl
//! ids (the snarl's slab hands freed slots back last-freed first) with their wires.

use super::view::NodeView;
use super::{Canvas, DETAIL_ZOOM, pins};
use eframe::egui::{self, Color32, Pos2, Rect, Stroke, emath::TSTransform, vec2};
use egui_snarl::{InPinId, NodeId, OutPinId};
use std::collections::HashSet;

/// A node out of the snarl for one frame.
pub struct Parked {
    pub node: NodeId,
    pub pos: Pos2,
    pub open: bool,
    pub view: NodeView,
}

/// What was taken out, to put back.
#[derive(Default)]
pub struct Parking {
    pub nodes: Vec<Parked>,
    pub wires: Vec<(OutPinId, InPinId)>,
    /// The parked nodes' ids (for the wires to draw).
    pub ids: HashSet<NodeId>,
}

impl Canvas {
    /// Keeps the recorded rectangles and pin rows of nodes moved since they were laid out (by a
    /// command, a frame's drag, the arranged positions) in step with their positions.
    fn follow_moves(&mut self) {
        let moved: Vec<(NodeId, egui::Vec2, usize, usize)> = self
            .snarl
            .nodes_pos_ids()
            .filter_map(|(n, pos, v)| {
                let at = self.drawn_at.get(&n)?;
                (*at != pos).then(|| (n, pos - *at, v.inputs.len(), v.outputs.len()))
            })
            .collect();
        for (n, d, ins, outs) in moved {
            if let Some(r) = self.rects.get_mut(&n) {
                *r = r.translate(d);
            }
            for (input, count) in [(true, ins), (false, outs)] {
                for i in 0..count {
                    if let Some(r) = self.rows.get_mut(&(n, input, i)) {
                        *r = r.translate(d);
                    }
                }
            }
            if let Some(at) = self.drawn_at.get_mut(&n) {
                *at += d;
            }
        }
    }

    /// Takes the nodes that need no layout this frame out of the snarl (see the module's doc).
    pub(super) fn park(&mut self, ctx: &egui::Context, transform: TSTransform) -> Parking {
        self.follow_moves();
        if self.full_detail {
            return Parking::default();
        }
        let zoom = transform.scaling;
        let visible = transform.inverse().mul_rect(self.viewport);
        let near = visible.expand(64.0 / zoom.max(0.01));
        let (pointer, press, down, shift) = ctx.input(|i| {
            (
                i.pointer.latest_pos(),
                i.pointer.press_origin(),
                i.pointer.any_down(),
                i.modifiers.shift,
            )
        });
        let to_graph = |p: Pos2| transform.inverse() * p;
        let pointer = pointer.map(to_graph);
        // The node a press began on stays while the button is down or a menu is open (a wire
        // dragged from its pin, its context menu, the dropped-wire menu refer to it).
        let menu = egui::Popup::is_any_open(ctx);
        if let Some(p) = press.map(to_graph) {
            self.press_node = self
                .rects
                .iter()
                .find(|(_, r)| r.expand(12.0).contains(p))
                .map(|(n, _)| *n);
        } else if !down && !menu {
            self.press_node = None;
        }
        let selected: HashSet<NodeId> = egui_snarl::ui::get_selected_nodes(super::snarl_id(), ctx)
            .into_iter()
            .collect();
        let readable = zoom >= DETAIL_ZOOM;
        let keep_in_view = readable || shift || menu;
        let parked: Vec<NodeId> = self
            .snarl
            .node_ids()
            .map(|(n, _)| n)
            .filter(|n| {
                let Some(r) = self.rects.get(n) else {
                    return false;
                };
                let settled = self.parts.get(n).is_some_and(|p| p.settled);
                if !settled || selected.contains(n) || self.press_node == Some(*n) {
                    return false;
                }
                if pointer.is_some_and(|p| r.expand(12.0).contains(p)) {
                    return false;
                }
                !(keep_in_view && r.intersects(near))
            })
            .collect();
        if parked.is_empty() {
            return Parking::default();
        }
        // Wires first, so that removing a node does not scan them all.
        let wires: Vec<(OutPinId, InPinId)> = self.snarl.wires().collect();
        for (o, i) in &wires {
            self.snarl.disconnect(*o, *i);
        }
        let mut parking = Parking {
            nodes: Vec::with_capacity(parked.len()),
            wires,
            ids: parked.iter().copied().collect(),
        };
        for n in parked {
            let Some(info) = self.snarl.get_node_info(n) else {
                continue;
            };
            let (pos, open) = (info.pos, info.open);
            let view = self.snarl.remove_node(n);
            parking.nodes.push(Parked {
                node: n,
                pos,
                open,
                view,
            });
        }
        for (o, i) in &parking.wires {
            if !parking.ids.contains(&o.node) && !parking.ids.contains(&i.node) {
                self.snarl.connect(*o, *i);
            }
        }
        parking
    }

    /// Puts the parked nodes back under their ids, and every wire.
    pub(super) fn unpark(&mut self, parking: Parking) {
        if parking.nodes.is_empty() {
            return;
        }
        for p in parking.nodes.into_iter().rev() {
            let n = if p.open {
                self.snarl.insert_node(p.pos, p.view)
            } else {
                self.snarl.insert_node_collapsed(p.pos, p.view)
            };
            if n != p.node {
                // Not expected (the slab reuses the last freed slot first); keep the maps true.
                self.renumber(p.node, n);
            }
        }
        for (o, i) in parking.wires {
            self.snarl.connect(o, i);
        }
    }

    /// A node came back under another id: every map keyed by snarl id follows.
    fn renumber(&mut self, old: NodeId, new: NodeId) {
        for id in self.ids.values_mut() {
            if *id == old {
                *id = new;
            }
        }
        if let Some(v) = self.placed.remove(&old) {
            self.placed.insert(new, v);
        }
        if let Some(v) = self.rects.remove(&old) {
            self.rects.insert(new, v);
        }
        if let Some(v) = self.parts.remove(&old) {
            self.parts.insert(new, v);
        }
        if let Some(v) = self.drawn_at.remove(&old) {
            self.drawn_at.insert(new, v);
        }
        let rows: Vec<_> = self.rows.keys().filter(|k| k.0 == old).copied().collect();
        for k in rows {
            if let Some(r) = self.rows.remove(&k) {
                self.rows.insert((new, k.1, k.2), r);
            }
        }
    }

    /// Where a pin is (graph space), from the recorded rectangle and row.
    fn recorded_pin(&self, node: NodeId, input: bool, index: usize) -> Option<Pos2> {
        let r = self.rects.get(&node)?;
        let row = self.rows.get(&(node, input, index))?;
        Some(Pos2::new(
            if input { r.left() } else { r.right() },
            row.center().y,
        ))
    }

    /// The wires with a parked end that pass through the view, as snarl draws wires (a curve
    /// leaving and entering its pins horizontally), coloured by their source.
    pub(super) fn parked_wires(
        &self,
        parking: &Parking,
        visible: Rect,
        zoom: f32,
    ) -> Vec<egui::Shape> {
        let width = (self.wire_width()).max(1.0 / zoom.max(0.01));
        let colour_of = |o: &OutPinId| -> Color32 {
            let view = self.snarl.get_node(o.node).or_else(|| {
                parking
                    .nodes
                    .iter()
                    .find(|p| p.node == o.node)
                    .map(|p| &p.view)
            });
            pins::color(
                view.and_then(|v| v.outputs.get(o.output))
                    .and_then(|out| out.ty),
            )
        };
        let mut shapes = Vec::new();
        for (o, i) in &parking.wires {
            if !parking.ids.contains(&o.node) && !parking.ids.contains(&i.node) {
                continue;
            }
            let (Some(a), Some(b)) = (
                self.recorded_pin(o.node, false, o.output),
                self.recorded_pin(i.node, true, i.input),
            ) else {
                continue;
            };
            let stub = (a.distance(b) / 3.0).clamp(10.0, 120.0);
            let bounds = Rect::from_two_pos(a, b).expand(stub);
            if !bounds.intersects(visible) {
                continue;
            }
            // Far out a wire is a few pixels long: a straight line looks the same.
            if zoom < 0.1 {
                shapes.push(egui::Shape::line_segment(
                    [a, b],
                    Stroke::new(width, colour_of(o)),
                ));
                continue;
            }
            shapes.push(egui::Shape::CubicBezier(
                egui::epaint::CubicBezierShape::from_points_stroke(
                    [a, a + vec2(stub, 0.0), b - vec2(stub, 0.0), b],
                    false,
                    Color32::TRANSPARENT,
                    Stroke::new(width, colour_of(o)),
                ),
            ));
        }
        shapes
    }

    /// snarl's default wire width (a tenth of its pin size, which is 0.6 of egui's interact
    /// height).
    fn wire_width(&self) -> f32 {
        18.0 * 0.6 * 0.1
    }
}

/// The parked nodes in view as titled boxes with their pins (an unreadable zoom).
pub fn paint_boxes(
    painter: &egui::Painter,
    parked: &[Parked],
    rects: &std::collections::HashMap<NodeId, Rect>,
    rows: &std::collections::HashMap<(NodeId, bool, usize), Rect>,
    visible: Rect,
    zoom: f32,
) -> usize {
    let style = painter.ctx().global_style();
    let visuals = &style.visuals;
    let (fill, stroke) = (visuals.window_fill, visuals.window_stroke);
    let mut shown = 0;
    for p in parked {
        let Some(r) = rects.get(&p.node).filter(|r| r.intersects(visible)) else {
            continue;
        };
        shown += 1;
        painter.rect(*r, 6.0, fill, stroke, egui::StrokeKind::Inside);
        // A box a few pixels wide shows no title nor pins: too small to read or to aim at.
        if r.width() * zoom < 16.0 {
            continue;
        }
        super::title::paint_title(painter, *r, &p.view, zoom);
        let radius = 5.0f32.max(2.0 / zoom.max(0.01)).min(r.height() / 4.0);
        for (i, input) in p.view.inputs.iter().enumerate() {
            if let Some(row) = rows.get(&(p.node, true, i)) {
                painter.circle_filled(
                    Pos2::new(r.left(), row.center().y),
                    radius,
                    pins::color(input.ty.or(input.arriving)),
                );
            }
        }
        for (i, output) in p.view.outputs.iter().enumerate() {
            if let Some(row) = rows.get(&(p.node, false, i)) {
                painter.circle_filled(
                    Pos2::new(r.right(), row.center().y),
                    radius,
                    pins::color(output.ty),
                );
            }
        }
    }
    shown
}
