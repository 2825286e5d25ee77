//! The code panel: the generated WGSL (and the other targets on request), with the lines of the selected node highlighted.

use crate::session::Session;
use eframe::egui;

#[derive(Default)]
pub struct Code {}

impl Code {
    pub fn show(&mut self, ui: &mut egui::Ui, session: &mut Session) {
        let _ = (ui, session);
    }
}
