//! Frames and sticky notes: what organises a canvas without being part of the material.
//!
//! Both live in the document's top-level `"editor"` object (SPEC section 1: layout for the
//! visual editor, which the compiler ignores), as `"frames"` and `"notes"`, lists of objects
//! with a rectangle in canvas units (`x`, `y`, `w`, `h`, whole numbers) and their text:
//!
//! ```json
//! "editor": { "frames": [{ "title": "Lighting", "color": [70, 110, 160], "x": 0, "y": 0, "w": 640, "h": 420 }],
//!             "notes": [{ "text": "Shininess comes from the blackboard", "x": 0, "y": 480, "w": 240, "h": 90 }] }
//! ```
//!
//! A frame holds the nodes whose centre is inside it (moving the frame moves them; a node
//! dragged into a frame is in it), so membership needs no list of ids that could go stale.
//! Every change is one `SetEditorData` command (with the moves of the nodes a frame carried, one
//! undo step); fields this editor does not know are kept as written.

use eframe::egui::{self, Color32, Pos2, Rect, Stroke, StrokeKind, pos2, vec2};
use serde_json::{Map, Value, json};

/// The height of a frame's title bar (where it is dragged and renamed), canvas units.
pub const TITLE_H: f32 = 30.0;
/// The corner square that resizes a frame or a note.
pub const HANDLE: f32 = 18.0;
/// Frame colours offered (and given in turn to new frames).
pub const COLOURS: &[[u8; 3]] = &[
    [70, 110, 160],
    [70, 140, 95],
    [165, 95, 70],
    [150, 125, 55],
    [120, 85, 155],
    [95, 95, 100],
];
/// A sticky note's paper and ink.
const NOTE_FILL: Color32 = Color32::from_rgb(242, 222, 120);
const NOTE_INK: Color32 = Color32::from_rgb(40, 34, 20);

#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub title: String,
    pub color: [u8; 3],
    pub rect: Rect,
    /// The entry as written (unknown fields are kept).
    json: Map<String, Value>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Note {
    pub text: String,
    pub rect: Rect,
    json: Map<String, Value>,
}

/// The frames and notes of a document.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Annotations {
    pub frames: Vec<Frame>,
    pub notes: Vec<Note>,
    /// The rest of the `"editor"` object, and entries of the lists that are not frames or
    /// notes this editor can read: kept, written back as they were.
    other: Map<String, Value>,
    bad_frames: Vec<Value>,
    bad_notes: Vec<Value>,
}

fn rect_of(m: &Map<String, Value>) -> Option<Rect> {
    let n = |k: &str| m.get(k)?.as_f64().map(|x| x as f32);
    let (x, y, w, h) = (n("x")?, n("y")?, n("w")?, n("h")?);
    (w > 0.0 && h > 0.0 && [x, y, w, h].iter().all(|v| v.is_finite()))
        .then(|| Rect::from_min_size(pos2(x, y), vec2(w, h)))
}

fn put_rect(m: &mut Map<String, Value>, r: Rect) {
    for (k, v) in [
        ("x", r.min.x),
        ("y", r.min.y),
        ("w", r.width()),
        ("h", r.height()),
    ] {
        m.insert(k.to_owned(), json!(v.round() as i64));
    }
}

impl Frame {
    pub fn new(title: &str, color: [u8; 3], rect: Rect) -> Frame {
        Frame {
            title: title.to_owned(),
            color,
            rect,
            json: Map::new(),
        }
    }

    pub fn title_bar(&self) -> Rect {
        Rect::from_min_max(
            self.rect.min,
            pos2(self.rect.max.x, self.rect.min.y + TITLE_H),
        )
    }

    /// Whether the frame holds a node drawn at `node`.
    pub fn holds(&self, node: Rect) -> bool {
        self.rect.contains(node.center())
    }

    fn read(v: &Value) -> Option<Frame> {
        let m = v.as_object()?;
        let color = match m.get("color") {
            None => COLOURS[0],
            Some(c) => {
                let c = c.as_array()?;
                let ch = |i: usize| -> Option<u8> { u8::try_from(c.get(i)?.as_u64()?).ok() };
                [ch(0)?, ch(1)?, ch(2)?]
            }
        };
        Some(Frame {
            title: m
                .get("title")
                .and_then(Value::as_str)
                .unwrap_or("")
                .to_owned(),
            color,
            rect: rect_of(m)?,
            json: m.clone(),
        })
    }

    fn write(&self) -> Value {
        let mut m = self.json.clone();
        m.insert("title".to_owned(), json!(self.title));
        m.insert("color".to_owned(), json!(self.color));
        put_rect(&mut m, self.rect);
        Value::Object(m)
    }
}

impl Note {
    pub fn new(text: &str, rect: Rect) -> Note {
        Note {
            text: text.to_owned(),
            rect,
            json: Map::new(),
        }
    }

    fn read(v: &Value) -> Option<Note> {
        let m = v.as_object()?;
        Some(Note {
            text: m
                .get("text")
                .and_then(Value::as_str)
                .unwrap_or("")
                .to_owned(),
            rect: rect_of(m)?,
            json: m.clone(),
        })
    }

    fn write(&self) -> Value {
        let mut m = self.json.clone();
        m.insert("text".to_owned(), json!(self.text));
        put_rect(&mut m, self.rect);
        Value::Object(m)
    }
}

impl Annotations {
    /// Reads the document's `"editor"` object (absent or not an object: none).
    pub fn read(editor: Option<&Value>) -> Annotations {
        let mut a = Annotations::default();
        let Some(m) = editor.and_then(Value::as_object) else {
            return a;
        };
        for (k, v) in m {
            match (k.as_str(), v) {
                ("frames", Value::Array(items)) => {
                    for item in items {
                        match Frame::read(item) {
                            Some(f) => a.frames.push(f),
                            None => a.bad_frames.push(item.clone()),
                        }
                    }
                }
                ("notes", Value::Array(items)) => {
                    for item in items {
                        match Note::read(item) {
                            Some(n) => a.notes.push(n),
                            None => a.bad_notes.push(item.clone()),
                        }
                    }
                }
                _ => {
                    a.other.insert(k.clone(), v.clone());
                }
            }
        }
        a
    }

    /// The `"editor"` object to write (`None` when it would be empty).
    pub fn write(&self) -> Option<Value> {
        let mut m = self.other.clone();
        let frames: Vec<Value> = self
            .frames
            .iter()
            .map(Frame::write)
            .chain(self.bad_frames.iter().cloned())
            .collect();
        let notes: Vec<Value> = self
            .notes
            .iter()
            .map(Note::write)
            .chain(self.bad_notes.iter().cloned())
            .collect();
        if !frames.is_empty() {
            m.insert("frames".to_owned(), Value::Array(frames));
        }
        if !notes.is_empty() {
            m.insert("notes".to_owned(), Value::Array(notes));
        }
        (!m.is_empty()).then_some(Value::Object(m))
    }

    /// Paints the frames, then the notes, behind the nodes (graph space).
    pub fn paint(&self, painter: &egui::Painter, visible: Rect) {
        for f in self.frames.iter().filter(|f| f.rect.intersects(visible)) {
            let [r, g, b] = f.color;
            let solid = Color32::from_rgb(r, g, b);
            painter.rect(
                f.rect,
                6.0,
                Color32::from_rgba_unmultiplied(r, g, b, 48),
                Stroke::new(1.5, solid),
                StrokeKind::Inside,
            );
            painter.rect_filled(
                f.title_bar(),
                egui::CornerRadius {
                    nw: 6,
                    ne: 6,
                    sw: 0,
                    se: 0,
                },
                Color32::from_rgba_unmultiplied(r, g, b, 200),
            );
            painter.text(
                f.title_bar().left_center() + vec2(10.0, 0.0),
                egui::Align2::LEFT_CENTER,
                &f.title,
                egui::FontId::proportional(18.0),
                Color32::WHITE,
            );
            corner_mark(
                painter,
                f.rect,
                Color32::from_rgba_unmultiplied(255, 255, 255, 140),
            );
        }
        for n in self.notes.iter().filter(|n| n.rect.intersects(visible)) {
            painter.rect(
                n.rect,
                3.0,
                NOTE_FILL,
                Stroke::new(1.0, Color32::from_rgb(190, 165, 60)),
                StrokeKind::Inside,
            );
            let inner = n.rect.shrink(8.0);
            let galley = painter.layout(
                n.text.clone(),
                egui::FontId::proportional(15.0),
                NOTE_INK,
                inner.width(),
            );
            painter
                .with_clip_rect(inner.intersect(painter.clip_rect()))
                .galley(inner.min, galley, NOTE_INK);
            corner_mark(painter, n.rect, Color32::from_rgb(170, 145, 50));
        }
    }
}

/// Two short diagonal strokes in the bottom-right corner: the resize handle.
fn corner_mark(painter: &egui::Painter, r: Rect, colour: Color32) {
    let c = r.max - vec2(4.0, 4.0);
    for k in [6.0, 11.0] {
        painter.line_segment(
            [c - vec2(k, 0.0), c - vec2(0.0, k)],
            Stroke::new(1.5, colour),
        );
    }
}

/// The resize handle of a frame or note at `r`.
pub fn handle(r: Rect) -> Rect {
    Rect::from_min_max(r.max - vec2(HANDLE, HANDLE), r.max)
}

/// The frame drawn around `nodes` (graph space) for "Frame selection": a margin, and the title
/// bar above them.
pub fn frame_around(nodes: Rect) -> Rect {
    Rect::from_min_max(
        nodes.min - vec2(24.0, 24.0 + TITLE_H),
        nodes.max + vec2(24.0, 24.0),
    )
}

/// The smallest a frame or note may be resized to.
pub fn min_size() -> egui::Vec2 {
    vec2(120.0, TITLE_H + 40.0)
}

/// Where a new note is put when asked for at `at`.
pub fn note_at(at: Pos2) -> Rect {
    Rect::from_min_size(at, vec2(240.0, 110.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn what_is_read_is_written_back_with_unknown_fields_kept() {
        let v = json!({
            "frames": [
                { "title": "Lighting", "color": [1, 2, 3], "x": 0, "y": -10, "w": 300, "h": 200, "locked": true },
                "not a frame"
            ],
            "notes": [{ "text": "hi", "x": 5, "y": 6, "w": 100, "h": 50 }],
            "zoom": 0.5
        });
        let a = Annotations::read(Some(&v));
        assert_eq!(a.frames.len(), 1);
        assert_eq!(a.frames[0].title, "Lighting");
        assert_eq!(a.notes[0].text, "hi");
        let back = a.write().expect("not empty");
        assert_eq!(back["frames"][0]["locked"], json!(true));
        assert_eq!(back["frames"][1], json!("not a frame"));
        assert_eq!(back["zoom"], json!(0.5));
        assert_eq!(Annotations::read(Some(&back)), a);
    }

    #[test]
    fn nothing_is_no_editor_object() {
        assert_eq!(Annotations::read(None).write(), None);
    }
}
