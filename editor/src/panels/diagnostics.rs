//! The diagnostics panel: every error and warning of the last check; a click selects and frames the node.

use crate::session::Session;
use eframe::egui;

#[derive(Default)]
pub struct DiagnosticsPanel {}

impl DiagnosticsPanel {
    pub fn show(&mut self, ui: &mut egui::Ui, session: &mut Session) {
        let _ = (ui, session);
    }
}
