//! The blackboard: the material's properties, with add, rename, retype, reorder and delete,
//! and a widget per default value (a slider for `range`, a colour picker for `color`, number
//! fields for vectors and matrices, a file path with a thumbnail for textures).
//!
//! Every change is a command of `matgraph_graph::edit` on the one session, so the blackboard
//! shares the canvas's undo. A slider drag sends one `SetPropertyDefault` per frame; the session
//! coalesces commands with the same key, and the panel seals the step when the pointer is
//! released, so a whole drag is one undo step. A value change is not a graph change: the
//! preview rewrites its uniform buffer and builds no pipeline.

use crate::session::Session;
use eframe::egui;
use matgraph_graph::PropertyType;
use matgraph_graph::edit::{Command, property_template};
use matgraph_graph::format::{CUBE_DEFAULTS, TEXTURE_DEFAULTS};
use serde_json::{Value, json};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The types the "type" menu offers, in the order the spec lists them.
pub const TYPES: &[&str] = &[
    "range",
    "color",
    "vector",
    "float",
    "float2",
    "float3",
    "float4",
    "half",
    "half2",
    "half3",
    "half4",
    "fixed",
    "fixed2",
    "fixed3",
    "fixed4",
    "float4x4",
    "texture2d",
    "texturecube",
];

/// The type menus' height: tall enough for every entry of [`TYPES`].
const TYPES_HEIGHT: f32 = 480.0;

/// The property type a `type` field names (aliases such as `sampler2D` included).
fn property_type(ty: &str) -> Option<PropertyType> {
    matgraph_graph::format::property_type_named(ty)
}

#[derive(Default)]
pub struct Blackboard {
    /// The property being renamed and the text typed so far.
    renaming: Option<(String, String)>,
    /// The texture file field being typed in: property and text so far (committed when the
    /// field loses focus).
    file_edit: Option<(String, String)>,
    /// The "add" row: name and type.
    new_name: String,
    new_type: usize,
    /// Texture thumbnails by resolved path (with the file's modification time).
    thumbnails: HashMap<PathBuf, (Option<std::time::SystemTime>, Option<egui::TextureHandle>)>,
    /// The last refusal, shown under the list.
    pub message: Option<String>,
}

impl Blackboard {
    /// The panel over `session` (texture paths are relative to its file's folder).
    pub fn show(&mut self, ui: &mut egui::Ui, session: &mut Session) {
        let file = session.path.clone();
        let file = file.as_deref();
        ui.heading("Properties");
        let props: Vec<(String, Value)> = session
            .doc()
            .properties()
            .map(|(n, d)| (n.to_owned(), d.clone()))
            .collect();
        let count = props.len();
        let mut commands = Vec::new();
        egui::ScrollArea::vertical()
            .id_salt("blackboard")
            .max_height(ui.available_height() - 60.0)
            .show(ui, |ui| {
                for (index, (name, decl)) in props.iter().enumerate() {
                    ui.push_id(name, |ui| {
                        self.property_row(ui, index, count, name, decl, file, &mut commands);
                    });
                    ui.separator();
                }
            });
        self.add_row(ui, session, &mut commands);
        if let Some(m) = &self.message {
            ui.colored_label(ui.visuals().warn_fg_color, m);
        }
        for cmd in commands {
            match session.apply(cmd) {
                Ok(_) => self.message = None,
                Err(e) => self.message = Some(e.to_string()),
            }
        }
        // A drag or a click on a widget is one undo step however many frames it took.
        if ui.input(|i| i.pointer.any_released()) {
            session.edit.seal();
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn property_row(
        &mut self,
        ui: &mut egui::Ui,
        index: usize,
        count: usize,
        name: &str,
        decl: &Value,
        file: Option<&Path>,
        commands: &mut Vec<Command>,
    ) {
        let ty = decl
            .get("type")
            .and_then(Value::as_str)
            .unwrap_or("?")
            .to_owned();
        self.header_row(ui, index, count, name, &ty, commands);
        self.default_editor(ui, name, &ty, decl, file, commands);
    }

    /// The name (double-click to rename), the type menu, move up and down, delete.
    fn header_row(
        &mut self,
        ui: &mut egui::Ui,
        index: usize,
        count: usize,
        name: &str,
        ty: &str,
        commands: &mut Vec<Command>,
    ) {
        ui.horizontal(|ui| {
            match &mut self.renaming {
                Some((from, text)) if from == name => {
                    let r = ui.add(egui::TextEdit::singleline(text).desired_width(110.0));
                    if r.lost_focus() {
                        if ui.input(|i| i.key_pressed(egui::Key::Enter)) && text != from {
                            commands.push(Command::RenameProperty {
                                from: from.clone(),
                                to: text.clone(),
                            });
                        }
                        self.renaming = None;
                    } else {
                        r.request_focus();
                    }
                }
                _ => {
                    if ui
                        .add(
                            egui::Label::new(egui::RichText::new(name).strong())
                                .sense(egui::Sense::click()),
                        )
                        .on_hover_text("double-click to rename")
                        .double_clicked()
                    {
                        self.renaming = Some((name.to_owned(), name.to_owned()));
                    }
                }
            }
            let mut chosen = ty.to_owned();
            egui::ComboBox::from_id_salt("type")
                .selected_text(&chosen)
                .width(90.0)
                // All the types at once, no scrolling.
                .height(TYPES_HEIGHT)
                .show_ui(ui, |ui| {
                    for t in TYPES {
                        ui.selectable_value(&mut chosen, (*t).to_owned(), *t);
                    }
                });
            if chosen != ty {
                commands.push(Command::RetypeProperty {
                    name: name.to_owned(),
                    ty: chosen,
                });
            }
            if ui
                .add_enabled(index > 0, egui::Button::new("⬆"))
                .on_hover_text("move up")
                .clicked()
            {
                commands.push(Command::MoveProperty {
                    name: name.to_owned(),
                    index: index - 1,
                });
            }
            if ui
                .add_enabled(index + 1 < count, egui::Button::new("⬇"))
                .on_hover_text("move down")
                .clicked()
            {
                commands.push(Command::MoveProperty {
                    name: name.to_owned(),
                    index: index + 1,
                });
            }
            if ui
                .button("🗑")
                .on_hover_text("delete (inputs reading it are emptied)")
                .clicked()
            {
                commands.push(Command::RemoveProperty {
                    name: name.to_owned(),
                });
            }
        });
    }

    /// The default value's widget, by the property's type: a slider for `range`, a colour
    /// picker for `color`, a texture row for textures, number fields otherwise.
    fn default_editor(
        &mut self,
        ui: &mut egui::Ui,
        name: &str,
        ty: &str,
        decl: &Value,
        file: Option<&Path>,
        commands: &mut Vec<Command>,
    ) {
        let default = decl.get("default").cloned().unwrap_or(Value::Null);
        let set = |value: Value| Command::SetPropertyDefault {
            name: name.to_owned(),
            value,
        };
        match ty {
            "range" => {
                let min = decl.get("min").and_then(Value::as_f64).unwrap_or(0.0);
                let max = decl.get("max").and_then(Value::as_f64).unwrap_or(1.0);
                let mut v = default.as_f64().unwrap_or(min);
                // The slider is labelled with the property's name (what a screen reader and the tests
                // find it by).
                let r = ui.add(egui::Slider::new(&mut v, min..=max).text(name));
                if r.changed() {
                    commands.push(set(json!(v)));
                }
            }
            "color" => {
                let mut c = [1.0f32; 4];
                if let Some(a) = default.as_array() {
                    for (slot, x) in c.iter_mut().zip(a) {
                        *slot = x.as_f64().unwrap_or(1.0) as f32;
                    }
                }
                ui.horizontal(|ui| {
                    if ui.color_edit_button_rgba_unmultiplied(&mut c).changed() {
                        commands.push(set(json!(c.map(|x| round(x as f64)))));
                    }
                    ui.label("default");
                });
            }
            _ if property_type(ty).is_some_and(|t| t.is_texture()) => {
                self.texture_row(ui, name, ty, &default, file, &set, commands);
                if property_type(ty) == Some(PropertyType::Texture2d) {
                    // Colour textures decode from sRGB; data (normal maps, masks) must not.
                    let implied = default.as_str() != Some("bump");
                    let mut srgb = decl.get("srgb").and_then(Value::as_bool).unwrap_or(implied);
                    if ui
                        .checkbox(&mut srgb, "sRGB")
                        .on_hover_text("untick for data: normal maps, masks, gloss")
                        .changed()
                    {
                        commands.push(Command::SetPropertyField {
                            name: name.to_owned(),
                            field: "srgb".into(),
                            // The implied value is not written.
                            value: (srgb != implied).then_some(Value::Bool(srgb)),
                        });
                    }
                }
            }
            _ => {
                let mut v = Vec::new();
                let nested = default
                    .as_array()
                    .is_some_and(|a| a.iter().any(Value::is_array));
                collect(&default, &mut v);
                let mut changed = false;
                ui.horizontal_wrapped(|ui| {
                    for x in &mut v {
                        changed |= ui.add(egui::DragValue::new(x).speed(0.01)).changed();
                    }
                });
                if changed {
                    let value = if default.is_number() {
                        json!(v[0])
                    } else if nested {
                        let side = (v.len() as f64).sqrt() as usize;
                        json!(
                            v.chunks(side.max(1))
                                .map(|r| r.to_vec())
                                .collect::<Vec<_>>()
                        )
                    } else {
                        json!(v)
                    };
                    commands.push(set(value));
                }
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn texture_row(
        &mut self,
        ui: &mut egui::Ui,
        name: &str,
        ty: &str,
        default: &Value,
        file: Option<&Path>,
        set: &dyn Fn(Value) -> Command,
        commands: &mut Vec<Command>,
    ) {
        let cube = property_type(ty) == Some(PropertyType::TextureCube);
        let names = if cube {
            CUBE_DEFAULTS
        } else {
            TEXTURE_DEFAULTS
        };
        let current = default.as_str().unwrap_or("").to_owned();
        ui.horizontal(|ui| {
            // The text typed so far lives here between frames, not in the document.
            let mut text = match &self.file_edit {
                Some((n, t)) if n == name => t.clone(),
                _ => current.clone(),
            };
            let r = ui.add(
                egui::TextEdit::singleline(&mut text)
                    .hint_text("built-in name or PNG path")
                    .desired_width(130.0),
            );
            if r.lost_focus() {
                if text != current && !text.is_empty() {
                    commands.push(set(json!(text)));
                }
                self.file_edit = None;
            } else if r.has_focus() {
                self.file_edit = Some((name.to_owned(), text));
            }
            egui::ComboBox::from_id_salt("builtin")
                .selected_text("…")
                .width(30.0)
                .show_ui(ui, |ui| {
                    for n in names {
                        if ui.selectable_label(current == *n, *n).clicked() && current != *n {
                            commands.push(set(json!(n)));
                        }
                    }
                });
        });
        if !cube && !names.contains(&current.as_str()) && !current.is_empty() {
            let base = file
                .map(|p| matgraph_graph::files::base_dir(&p.to_string_lossy()))
                .unwrap_or_else(|| PathBuf::from("."));
            let path = base.join(&current);
            match self.thumbnail(ui.ctx(), &path) {
                Some(t) => {
                    ui.add(
                        egui::Image::new((t.id(), egui::vec2(48.0, 48.0)))
                            .alt_text("texture thumbnail"),
                    );
                }
                None => {
                    ui.colored_label(
                        ui.visuals().warn_fg_color,
                        format!("cannot load {}", path.display()),
                    );
                }
            }
        }
    }

    /// The thumbnail of an image file, reloaded when the file changes.
    fn thumbnail(&mut self, ctx: &egui::Context, path: &Path) -> Option<egui::TextureHandle> {
        let modified = std::fs::metadata(path).and_then(|m| m.modified()).ok();
        if let Some((m, t)) = self.thumbnails.get(path)
            && *m == modified
        {
            return t.clone();
        }
        let t = matgraph_preview::load_png(path, true)
            .ok()
            .and_then(|data| {
                let texels: Vec<u8> = data.levels.first()?.iter().flatten().copied().collect();
                let image = egui::ColorImage::from_rgba_unmultiplied(
                    [data.width as usize, data.height as usize],
                    &texels,
                );
                Some(ctx.load_texture(
                    path.display().to_string(),
                    image,
                    egui::TextureOptions::LINEAR,
                ))
            });
        self.thumbnails
            .insert(path.to_path_buf(), (modified, t.clone()));
        t
    }

    fn add_row(&mut self, ui: &mut egui::Ui, session: &Session, commands: &mut Vec<Command>) {
        ui.horizontal(|ui| {
            ui.add(
                egui::TextEdit::singleline(&mut self.new_name)
                    .hint_text("new property")
                    .desired_width(110.0),
            );
            egui::ComboBox::from_id_salt("new type")
                .selected_text(TYPES[self.new_type])
                .width(90.0)
                // All the types at once, no scrolling.
                .height(TYPES_HEIGHT)
                .show_ui(ui, |ui| {
                    for (i, t) in TYPES.iter().enumerate() {
                        ui.selectable_value(&mut self.new_type, i, *t);
                    }
                });
            if ui.button("add").clicked() {
                let name = if self.new_name.trim().is_empty() {
                    fresh_name(session)
                } else {
                    self.new_name.trim().to_owned()
                };
                match property_template(TYPES[self.new_type]) {
                    Some(decl) => {
                        commands.push(Command::AddProperty {
                            name,
                            decl,
                            index: None,
                        });
                        self.new_name.clear();
                        self.message = None;
                    }
                    None => {
                        self.message = Some(format!("no template for {}", TYPES[self.new_type]))
                    }
                }
            }
        });
    }
}

/// `_Prop1`, `_Prop2`, ...: the first name not taken.
fn fresh_name(session: &Session) -> String {
    (1..)
        .map(|i| format!("_Prop{i}"))
        .find(|n| session.doc().property(n).is_none())
        .unwrap_or_else(|| "_Prop".into())
}

fn collect(v: &Value, out: &mut Vec<f64>) {
    match v {
        Value::Number(n) => out.push(n.as_f64().unwrap_or(0.0)),
        Value::Array(a) => a.iter().for_each(|x| collect(x, out)),
        _ => {}
    }
}

/// Colour components to 1/10000: a picker's f32 noise would otherwise reach the file.
fn round(x: f64) -> f64 {
    (x * 10000.0).round() / 10000.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The menu is a choice among the format's property types (which the format defines, with
    /// their aliases): each entry is one, with a template to add it from.
    #[test]
    fn the_type_menu_offers_only_the_formats_property_types() {
        for t in TYPES {
            assert!(property_type(t).is_some(), "`{t}` is not a property type");
            assert!(property_template(t).is_some(), "`{t}` has no template");
        }
    }
}
