//! The eframe application: the frame's layout (menu bar, panels, canvas, status bar) and the
//! window-level actions (title, Open / Save As prompts, file drop, the unsaved-changes prompt).

use crate::canvas::Canvas;
use crate::panels::Panels;
use crate::session::{Prompt, PromptKind, Session};
use eframe::egui;
use eframe::egui_wgpu::RenderState;
use std::path::PathBuf;

/// What waits for the answer to "discard unsaved changes?".
#[derive(Clone, Debug)]
enum Pending {
    Open(PathBuf),
    New,
    Quit,
}

/// The editor: one open document and its views.
pub struct EditorApp {
    pub session: Session,
    pub canvas: Canvas,
    pub panels: Panels,
    /// The window's wgpu device and egui's texture registry, when running on wgpu (the preview
    /// and the thumbnails render on it). `None` in a UI-only test harness.
    pub gpu: Option<RenderState>,
    /// The title last sent to the window (sent again only when it changes).
    title: String,
    pending: Option<Pending>,
    /// Quit was confirmed: let the next close request through.
    quitting: bool,
}

impl EditorApp {
    pub fn new(session: Session, gpu: Option<RenderState>) -> EditorApp {
        let mut canvas = Canvas::new(&session);
        canvas.thumbnails = crate::canvas::thumbnails::Thumbnails::new(gpu.as_ref());
        let panels = Panels::new(gpu.as_ref());
        EditorApp {
            session,
            canvas,
            panels,
            gpu,
            title: String::new(),
            pending: None,
            quitting: false,
        }
    }

    /// The whole UI, for one frame. (The eframe `App` impl calls this; tests call it directly
    /// through egui_kittest.)
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        self.window_events(&ctx);
        egui::Panel::top("menu").show(ui, |ui| self.menu_bar(ui));
        egui::Panel::bottom("status").show(ui, |ui| {
            ui.horizontal(|ui| {
                let (e, w) = (
                    self.session.diagnostics.errors().count(),
                    self.session.diagnostics.warnings().count(),
                );
                ui.label(format!("{e} errors, {w} warnings"));
                ui.separator();
                ui.label(&self.session.status);
            });
        });
        self.panels.selection = self.canvas.selected(&ctx);
        self.panels.show(ui, &mut self.session, self.gpu.as_ref());
        egui::CentralPanel::default().show(ui, |ui| {
            self.canvas.show(ui, &mut self.session);
        });
        let preview = &self.panels.preview;
        self.canvas.thumbnails.update(
            &ctx,
            preview.last_good.as_ref(),
            preview.uniform_values(),
            preview.precision,
            preview.compiling(),
        );
        self.prompt(&ctx);
        self.pending_prompt(&ctx);
        self.update_title(&ctx);
    }

    fn menu_bar(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("New").clicked() {
                    self.request(Pending::New);
                    ui.close();
                }
                if ui.button("Open…  (Ctrl+O)").clicked() {
                    self.open_prompt();
                    ui.close();
                }
                if ui.button("Save  (Ctrl+S)").clicked() {
                    self.session.save_or_ask();
                    ui.close();
                }
                if ui.button("Save As…  (Ctrl+Shift+S)").clicked() {
                    self.session.save_as_dialog();
                    ui.close();
                }
            });
            ui.menu_button("Edit", |ui| {
                let undo = match self.session.edit.undo_label() {
                    Some(l) => format!("Undo {l}  (Ctrl+Z)"),
                    None => "Undo  (Ctrl+Z)".to_owned(),
                };
                if ui
                    .add_enabled(self.session.edit.can_undo(), egui::Button::new(undo))
                    .clicked()
                {
                    self.session.undo();
                    ui.close();
                }
                let redo = match self.session.edit.redo_label() {
                    Some(l) => format!("Redo {l}  (Ctrl+Shift+Z)"),
                    None => "Redo  (Ctrl+Shift+Z)".to_owned(),
                };
                if ui
                    .add_enabled(self.session.edit.can_redo(), egui::Button::new(redo))
                    .clicked()
                {
                    self.session.redo();
                    ui.close();
                }
                ui.separator();
                if ui.button("Arrange  (L)").clicked() {
                    self.canvas.arrange(&mut self.session);
                    ui.close();
                }
            });
            if ui.button("Help (F1)").clicked() {
                self.canvas.help_open = !self.canvas.help_open;
            }
        });
    }

    fn open_prompt(&mut self) {
        let dir = self
            .session
            .path
            .as_deref()
            .and_then(|p| p.parent())
            .map(|p| format!("{}/", p.display()))
            .unwrap_or_default();
        self.session.prompt = Some(Prompt {
            kind: PromptKind::Open,
            text: dir,
            focused: false,
        });
    }

    /// Runs `action` now, or after asking when there are unsaved changes.
    fn request(&mut self, action: Pending) {
        if self.session.dirty() {
            self.pending = Some(action);
        } else {
            self.run(action);
        }
    }

    fn run(&mut self, action: Pending) {
        match action {
            Pending::Open(path) => self.session.open_replacing(&path),
            Pending::New => self.session = Session::new_graph(),
            Pending::Quit => self.quitting = true,
        }
    }

    fn window_events(&mut self, ctx: &egui::Context) {
        let (dropped, close, open_key) = ctx.input_mut(|i| {
            (
                std::mem::take(&mut i.raw.dropped_files),
                i.viewport().close_requested(),
                i.consume_key(egui::Modifiers::COMMAND, egui::Key::O),
            )
        });
        if open_key {
            self.open_prompt();
        }
        if let Some(path) = dropped
            .into_iter()
            .map(|f| f.path().to_path_buf())
            .find(|p| p.extension().is_some_and(|e| e == "json"))
        {
            self.request(Pending::Open(path));
        }
        if close && !self.quitting && self.session.dirty() {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.pending = Some(Pending::Quit);
        }
        if self.quitting {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }

    /// The Save As / Open path prompt.
    fn prompt(&mut self, ctx: &egui::Context) {
        let Some(mut prompt) = self.session.prompt.take() else {
            return;
        };
        let title = match prompt.kind {
            PromptKind::SaveAs => "Save as",
            PromptKind::Open => "Open",
        };
        let mut keep = true;
        let mut go = false;
        egui::Window::new(title)
            .collapsible(false)
            .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
            .show(ctx, |ui| {
                ui.label("material file (.json):");
                let r = ui.add(egui::TextEdit::singleline(&mut prompt.text).desired_width(420.0));
                if !prompt.focused {
                    r.request_focus();
                    prompt.focused = true;
                }
                // Enter takes the path wherever the focus is: the prompt is the only thing
                // that reads Enter while it is open.
                if ui.input(|i| i.key_pressed(egui::Key::Enter)) {
                    go = true;
                }
                if ui.input(|i| i.key_pressed(egui::Key::Escape)) {
                    keep = false;
                }
                ui.horizontal(|ui| {
                    go |= ui.button(title).clicked();
                    if ui.button("Cancel").clicked() {
                        keep = false;
                    }
                });
            });
        if go {
            let path = PathBuf::from(prompt.text.trim());
            match prompt.kind {
                PromptKind::SaveAs => {
                    if let Err(e) = self.session.save_to(&path) {
                        self.session.status = e;
                    }
                }
                PromptKind::Open => self.request(Pending::Open(path)),
            }
            keep = false;
        }
        if keep {
            self.session.prompt = Some(prompt);
        }
    }

    /// "Discard unsaved changes?" before an open, a new graph or quitting.
    fn pending_prompt(&mut self, ctx: &egui::Context) {
        let Some(action) = self.pending.clone() else {
            return;
        };
        egui::Window::new("Unsaved changes")
            .collapsible(false)
            .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
            .show(ctx, |ui| {
                ui.label(format!(
                    "{} has unsaved changes.",
                    self.session.title().trim_start_matches('*')
                ));
                ui.horizontal(|ui| {
                    if ui.button("Save").clicked() {
                        self.session.save_or_ask();
                        if !self.session.dirty() {
                            self.pending = None;
                            self.run(action.clone());
                        }
                    }
                    if ui.button("Discard").clicked() {
                        self.pending = None;
                        self.run(action.clone());
                    }
                    if ui.button("Cancel").clicked() {
                        self.pending = None;
                    }
                });
            });
    }

    fn update_title(&mut self, ctx: &egui::Context) {
        let title = self.session.title();
        if title != self.title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.title = title;
        }
    }
}

impl eframe::App for EditorApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }
}
