//! The blackboard: the material's properties (add, rename, retype, reorder, delete) and their default values.

use crate::session::Session;
use eframe::egui;

#[derive(Default)]
pub struct Blackboard {}

impl Blackboard {
    pub fn show(&mut self, ui: &mut egui::Ui, session: &mut Session) {
        let _ = (ui, session);
    }
}
