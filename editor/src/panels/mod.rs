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
}

impl Panels {
    pub fn new(gpu: Option<&RenderState>) -> Panels {
        Panels {
            blackboard: blackboard::Blackboard::default(),
            preview: preview::Preview::new(gpu),
            code: code::Code::default(),
            diagnostics: diagnostics::DiagnosticsPanel::default(),
            recovery: recovery::Recovery::default(),
        }
    }

    /// Shows the panels around the space left for the canvas.
    pub fn show(&mut self, ui: &mut egui::Ui, session: &mut Session, gpu: Option<&RenderState>) {
        self.recovery.show(ui, session);
        egui::Panel::left("blackboard")
            .resizable(true)
            .default_size(240.0)
            .show(ui, |ui| self.blackboard.show(ui, session));
        egui::Panel::right("preview")
            .resizable(true)
            .default_size(320.0)
            .show(ui, |ui| {
                self.preview.show(ui, session, gpu);
                ui.separator();
                self.code.show(ui, session);
            });
        egui::Panel::bottom("diagnostics")
            .resizable(true)
            .default_size(120.0)
            .show(ui, |ui| self.diagnostics.show(ui, session));
    }
}
