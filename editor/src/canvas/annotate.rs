//! The canvas side of frames and sticky notes (`annotations.rs` is their data): dragging a
//! frame by its title bar (with the nodes it holds), resizing from the corner, renaming
//! (double-click the title), recolouring and deleting (right-click), notes moved, resized and
//! edited the same way; Frame selection (Ctrl+G) and a new note at the pointer (N).
//!
//! What is shown is `Canvas::annotations`, read from the document whenever it changes; a drag
//! changes that copy (and the carried nodes' snarl positions) live and writes it back as one
//! command when the pointer is released. The widgets are in the snarl's own layer, in graph
//! space, registered after the nodes so that a title bar or a note takes the pointer from the
//! canvas's pan.

use super::annotations::{self, Annotations, Frame, Note};
use super::{Canvas, Intent, snarl_id};
use eframe::egui::{self, Pos2, Rect, Sense, UiBuilder};
use egui_snarl::NodeId;

/// What the pointer holds.
#[derive(Clone, Debug)]
pub(super) enum Grab {
    /// A frame by its title bar, with the nodes it held when grabbed (and where they were).
    Frame {
        index: usize,
        carried: Vec<(NodeId, Pos2)>,
    },
    FrameCorner(usize),
    Note(usize),
    NoteCorner(usize),
}

#[derive(Clone, Debug)]
pub(super) struct Drag {
    grab: Grab,
    /// The pointer where the drag began (graph space) and the grabbed rectangle then.
    origin: Pos2,
    start: Rect,
}

/// A title or a note's text being typed.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Editing {
    FrameTitle(usize),
    NoteText(usize),
}

#[derive(Clone, Debug)]
pub(super) struct Typing {
    what: Editing,
    buffer: String,
    focused: bool,
    /// A frame or note made just now: it is written with its first text, so that making and
    /// naming it is one undo step (until then it lives only on the canvas).
    new: Option<New>,
}

#[derive(Clone, Debug)]
pub(super) enum New {
    Frame(Frame),
    Note(Note),
}

impl Canvas {
    /// The frames and notes of this document, to draw and edit.
    pub fn annotations(&self) -> &Annotations {
        &self.annotations
    }

    /// The pointer in graph space (global input through the last frame's transform).
    fn pointer_in_graph(&self, ctx: &egui::Context) -> Option<Pos2> {
        ctx.input(|i| i.pointer.latest_pos())
            .map(|p| self.transform.inverse() * p)
    }

    /// Starts typing a frame's title or a note's text (after Frame selection, a new note, or a
    /// double-click).
    pub(super) fn start_typing(&mut self, what: Editing) {
        self.start_typing_over(what, false);
    }

    /// `fresh`: a new frame or note, typed from empty (a frame's default title shows as the
    /// hint and stays if nothing is typed).
    fn start_typing_over(&mut self, what: Editing, fresh: bool) {
        let new = match (&what, fresh) {
            (Editing::FrameTitle(i), true) => {
                self.annotations.frames.get(*i).cloned().map(New::Frame)
            }
            (Editing::NoteText(i), true) => self.annotations.notes.get(*i).cloned().map(New::Note),
            _ => None,
        };
        let buffer = match &what {
            Editing::FrameTitle(i) => self.annotations.frames.get(*i).map(|f| f.title.clone()),
            Editing::NoteText(i) => self.annotations.notes.get(*i).map(|n| n.text.clone()),
        };
        if let Some(buffer) = buffer {
            self.typing = Some(Typing {
                what,
                buffer: if fresh { String::new() } else { buffer },
                focused: false,
                new,
            });
        }
    }

    /// The document's frames and notes, read again after it changed; a frame or note being made
    /// (not written yet) stays, at the end of its list.
    pub(super) fn reread_annotations(&mut self, doc: &matgraph_graph::edit::Doc) {
        self.annotations = Annotations::read(doc.top_field("editor"));
        let Some(typing) = &mut self.typing else {
            return;
        };
        match &typing.new {
            Some(New::Frame(f)) => {
                self.annotations.frames.push(f.clone());
                typing.what = Editing::FrameTitle(self.annotations.frames.len() - 1);
            }
            Some(New::Note(n)) => {
                self.annotations.notes.push(n.clone());
                typing.what = Editing::NoteText(self.annotations.notes.len() - 1);
            }
            None => {}
        }
    }

    /// The annotations written back as a command (with the moves of carried nodes).
    fn write_annotations(&self, moves: Vec<(String, (f32, f32))>) -> Intent {
        Intent::Annotate {
            editor: self.annotations.write(),
            moves,
        }
    }

    /// Frame selection: a frame around the selected nodes, its title ready to type.
    pub(super) fn frame_selection(&mut self, selected: &[String]) {
        let bb = selected
            .iter()
            .filter_map(|id| self.graph_rect(id))
            .fold(Rect::NOTHING, |a, r| a.union(r));
        if !bb.is_finite() {
            return;
        }
        let colour =
            annotations::COLOURS[self.annotations.frames.len() % annotations::COLOURS.len()];
        self.annotations
            .frames
            .push(Frame::new("Frame", colour, annotations::frame_around(bb)));
        self.start_typing_over(Editing::FrameTitle(self.annotations.frames.len() - 1), true);
    }

    /// A new sticky note at `at` (graph space), its text ready to type.
    pub(super) fn add_note(&mut self, at: Pos2) {
        self.annotations
            .notes
            .push(Note::new("", annotations::note_at(at)));
        self.start_typing_over(Editing::NoteText(self.annotations.notes.len() - 1), true);
    }

    /// Title bars, notes and corners: their drags, clicks, menus and text fields.
    pub(super) fn annotations_ui(&mut self, ui: &mut egui::Ui, intents: &mut Vec<Intent>) {
        if self.annotations.frames.is_empty() && self.annotations.notes.is_empty() {
            self.drag = None;
            self.typing = None;
            return;
        }
        let layer = egui::LayerId::new(ui.layer_id().order, snarl_id());
        let visible = self.transform.inverse().mul_rect(self.viewport);
        let mut overlay = ui.new_child(
            UiBuilder::new()
                .layer_id(layer)
                .max_rect(Rect::EVERYTHING)
                .sense(Sense::hover()),
        );
        overlay.set_clip_rect(visible);
        let ctx = ui.ctx().clone();
        self.drag_annotation(&ctx, intents);
        self.type_annotation(&mut overlay, intents);
        let typing = self.typing.as_ref().map(|t| t.what.clone());
        for i in 0..self.annotations.frames.len() {
            let f = &self.annotations.frames[i];
            if !f.rect.intersects(visible) {
                continue;
            }
            let (bar, rect) = (f.title_bar(), f.rect);
            if typing != Some(Editing::FrameTitle(i)) {
                let r = overlay.interact(
                    bar,
                    egui::Id::new(("frame bar", i)),
                    Sense::click_and_drag(),
                );
                if r.drag_started() {
                    self.grab(
                        &ctx,
                        Grab::Frame {
                            index: i,
                            carried: self.carried(i),
                        },
                        rect,
                    );
                }
                if r.double_clicked() {
                    self.start_typing(Editing::FrameTitle(i));
                }
                r.on_hover_cursor(egui::CursorIcon::Grab)
                    .context_menu(|ui| self.frame_menu(ui, i, intents));
            }
            let c = overlay.interact(
                annotations::handle(rect),
                egui::Id::new(("frame corner", i)),
                Sense::drag(),
            );
            if c.drag_started() {
                self.grab(&ctx, Grab::FrameCorner(i), rect);
            }
            c.on_hover_cursor(egui::CursorIcon::ResizeNwSe);
        }
        for i in 0..self.annotations.notes.len() {
            let rect = self.annotations.notes[i].rect;
            if !rect.intersects(visible) || typing == Some(Editing::NoteText(i)) {
                continue;
            }
            let r = overlay.interact(rect, egui::Id::new(("note", i)), Sense::click_and_drag());
            if r.drag_started() {
                self.grab(&ctx, Grab::Note(i), rect);
            }
            if r.double_clicked() {
                self.start_typing(Editing::NoteText(i));
            }
            r.context_menu(|ui| {
                if ui.button("Edit note").clicked() {
                    self.start_typing(Editing::NoteText(i));
                    ui.close();
                }
                if ui.button("Delete note").clicked() {
                    self.annotations.notes.remove(i);
                    intents.push(self.write_annotations(Vec::new()));
                    ui.close();
                }
            });
            let c = overlay.interact(
                annotations::handle(rect),
                egui::Id::new(("note corner", i)),
                Sense::drag(),
            );
            if c.drag_started() {
                self.grab(&ctx, Grab::NoteCorner(i), rect);
            }
            c.on_hover_cursor(egui::CursorIcon::ResizeNwSe);
            if self.annotations.notes.len() <= i {
                break;
            }
        }
    }

    /// The nodes frame `index` holds now, with their positions.
    fn carried(&self, index: usize) -> Vec<(NodeId, Pos2)> {
        let Some(f) = self.annotations.frames.get(index) else {
            return Vec::new();
        };
        self.rects
            .iter()
            .filter(|(_, r)| f.holds(**r))
            .filter_map(|(n, _)| Some((*n, self.snarl.get_node_info(*n)?.pos)))
            .collect()
    }

    /// Holds `grab` from where the press began (egui reports a drag once the pointer has moved
    /// a few points: measured from then, the first few points would be lost).
    fn grab(&mut self, ctx: &egui::Context, grab: Grab, start: Rect) {
        let origin = ctx
            .input(|i| i.pointer.press_origin())
            .map(|p| self.transform.inverse() * p)
            .or_else(|| self.pointer_in_graph(ctx));
        if let Some(origin) = origin {
            self.drag = Some(Drag {
                grab,
                origin,
                start,
            });
        }
    }

    /// The drag in progress: the grabbed rectangle (and a frame's nodes) follow the pointer;
    /// on release it is written (one step).
    fn drag_annotation(&mut self, ctx: &egui::Context, intents: &mut Vec<Intent>) {
        let Some(drag) = self.drag.clone() else {
            return;
        };
        let Some(p) = self.pointer_in_graph(ctx) else {
            return;
        };
        let delta = p - drag.origin;
        let min = annotations::min_size();
        let resized = Rect::from_min_size(drag.start.min, (drag.start.size() + delta).max(min));
        match &drag.grab {
            Grab::Frame { index, carried } => {
                if let Some(f) = self.annotations.frames.get_mut(*index) {
                    f.rect = drag.start.translate(delta);
                }
                for (n, at) in carried {
                    if let Some(info) = self.snarl.get_node_info_mut(*n) {
                        info.pos = *at + delta;
                    }
                }
            }
            Grab::FrameCorner(i) => {
                if let Some(f) = self.annotations.frames.get_mut(*i) {
                    f.rect = resized;
                }
            }
            Grab::Note(i) => {
                if let Some(n) = self.annotations.notes.get_mut(*i) {
                    n.rect = drag.start.translate(delta);
                }
            }
            Grab::NoteCorner(i) => {
                if let Some(n) = self.annotations.notes.get_mut(*i) {
                    n.rect = resized;
                }
            }
        }
        if ctx.input(|i| i.pointer.primary_down()) {
            return;
        }
        self.drag = None;
        if delta.length() < 0.5 {
            return;
        }
        let mut moves = Vec::new();
        if let Grab::Frame { carried, .. } = &drag.grab {
            for (n, at) in carried {
                let to = (*at + delta).round();
                if let Some(v) = self.snarl.get_node(*n) {
                    moves.push((v.id.clone(), (to.x, to.y)));
                }
                // The frame's command moves them: not a node drag of their own.
                self.placed.insert(*n, to);
                if let Some(info) = self.snarl.get_node_info_mut(*n) {
                    info.pos = to;
                }
            }
        }
        intents.push(self.write_annotations(moves));
    }

    /// The title or note text field, while one is being typed; committed when it loses the
    /// keyboard (Enter for a title), dropped with Escape. An emptied note is deleted.
    fn type_annotation(&mut self, overlay: &mut egui::Ui, intents: &mut Vec<Intent>) {
        let Some(mut typing) = self.typing.take() else {
            return;
        };
        let rect = match &typing.what {
            Editing::FrameTitle(i) => self
                .annotations
                .frames
                .get(*i)
                .map(|f| f.title_bar().shrink(3.0)),
            Editing::NoteText(i) => self.annotations.notes.get(*i).map(|n| n.rect.shrink(4.0)),
        };
        let Some(rect) = rect else {
            return;
        };
        let mut child = overlay.new_child(UiBuilder::new().max_rect(rect));
        let edit = match typing.what {
            Editing::FrameTitle(_) => egui::TextEdit::singleline(&mut typing.buffer)
                .font(egui::FontId::proportional(18.0))
                .hint_text("Frame"),
            Editing::NoteText(_) => egui::TextEdit::multiline(&mut typing.buffer)
                .font(egui::FontId::proportional(15.0))
                .hint_text("note")
                .desired_rows(3),
        };
        let r = child.add_sized(rect.size(), edit);
        if !typing.focused {
            r.request_focus();
            typing.focused = true;
        }
        let cancelled = child.input(|i| i.key_pressed(egui::Key::Escape));
        if !cancelled && !r.lost_focus() {
            self.typing = Some(typing);
            return;
        }
        let text = typing.buffer.trim_end().to_owned();
        let new = typing.new.is_some();
        let changed = match typing.what {
            Editing::FrameTitle(i) => match self.annotations.frames.get_mut(i) {
                // Escape keeps a new frame with its default title.
                Some(f) if !cancelled && !text.is_empty() && f.title != text => {
                    f.title = text;
                    true
                }
                Some(_) => new,
                None => false,
            },
            Editing::NoteText(i) => {
                let note = self.annotations.notes.get(i).map(|n| n.text.clone());
                match note {
                    // An emptied note is deleted; a new one dropped with Escape never existed.
                    Some(_) if text.is_empty() || (cancelled && new) => {
                        self.annotations.notes.remove(i);
                        !new
                    }
                    Some(old) if !cancelled && old != text => {
                        self.annotations.notes[i].text = text;
                        true
                    }
                    _ => false,
                }
            }
        };
        if changed {
            intents.push(self.write_annotations(Vec::new()));
        }
    }

    /// A frame's right-click menu: rename, colour, delete.
    fn frame_menu(&mut self, ui: &mut egui::Ui, i: usize, intents: &mut Vec<Intent>) {
        if ui.button("Rename").clicked() {
            self.start_typing(Editing::FrameTitle(i));
            ui.close();
        }
        ui.horizontal(|ui| {
            for (k, [r, g, b]) in annotations::COLOURS.iter().enumerate() {
                let swatch = egui::Button::new("  ").fill(egui::Color32::from_rgb(*r, *g, *b));
                if ui
                    .add(swatch)
                    .on_hover_text(format!("colour {}", k + 1))
                    .clicked()
                {
                    if let Some(f) = self.annotations.frames.get_mut(i) {
                        f.color = [*r, *g, *b];
                    }
                    intents.push(self.write_annotations(Vec::new()));
                    ui.close();
                }
            }
        });
        if ui.button("Delete frame (keeps its nodes)").clicked() {
            self.annotations.frames.remove(i);
            intents.push(self.write_annotations(Vec::new()));
            ui.close();
        }
    }
}
