//! Autosave to a recovery file and the offer to restore it on open.

use crate::session::Session;
use eframe::egui;

#[derive(Default)]
pub struct Recovery {}

impl Recovery {
    pub fn show(&mut self, ui: &mut egui::Ui, session: &mut Session) {
        let _ = (ui, session);
    }
}
