//! The side panels around the canvas: the blackboard (properties), the master preview, the
//! generated code, the diagnostics, and the recovery prompt. Each reads the [`Session`] and
//! changes the document only through its commands.

pub mod blackboard;
pub mod code;
pub mod diagnostics;
pub mod preview;
pub mod recovery;

use crate::session::Session;
use eframe::egui;
use eframe::egui_wgpu::RenderState;

/// Every panel's state.
pub struct Panels {
    pub blackboard: blackboard::Blackboard,
    pub preview: preview::Preview,
    pub code: code::Code,
    pub diagnostics: diagnostics::DiagnosticsPanel,
    pub recovery: recovery::Recovery,
    /// The canvas's selected nodes (document ids), set by the app before each frame: the code
    /// panel highlights their lines.
    pub selection: Vec<String>,
}

impl Panels {
    pub fn new(gpu: Option<&RenderState>) -> Panels {
        Panels {
            blackboard: blackboard::Blackboard::default(),
            preview: preview::Preview::new(gpu),
            code: code::Code::default(),
            diagnostics: diagnostics::DiagnosticsPanel::default(),
            recovery: recovery::Recovery::default(),
            selection: Vec::new(),
        }
    }

    /// Shows the panels around the space left for the canvas.
    pub fn show(&mut self, ui: &mut egui::Ui, session: &mut Session, gpu: Option<&RenderState>) {
        self.recovery.show(ui, session);
        egui::Panel::left("blackboard")
            .resizable(true)
            .default_size(260.0)
            .show(ui, |ui| self.blackboard.show(ui, session));
        let mut focus = None;
        egui::Panel::right("preview")
            .resizable(true)
            .default_size(340.0)
            .show(ui, |ui| {
                self.preview.show(ui, session, gpu);
                ui.separator();
                focus = self
                    .code
                    .show(ui, self.preview.last_good.as_ref(), &self.selection);
            });
        egui::Panel::bottom("diagnostics")
            .resizable(true)
            .default_size(120.0)
            .show(ui, |ui| {
                let list =
                    diagnostics::merged(&session.diagnostics, &self.preview.last_diagnostics);
                if let Some(n) = self.diagnostics.show(ui, &list) {
                    focus = Some(n);
                }
            });
        if let Some(n) = focus {
            session.requests.push(crate::session::Request::FocusNode(n));
        }
    }
}
