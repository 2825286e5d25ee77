//! The master preview: the material live on sphere, cube or plane, rendered by
//! `matgraph_preview::Renderer` on the window's own wgpu device.

use crate::session::Session;
use eframe::egui;
use eframe::egui_wgpu::RenderState;

pub struct Preview {}

impl Preview {
    pub fn new(gpu: Option<&RenderState>) -> Preview {
        let _ = gpu;
        Preview {}
    }

    pub fn show(&mut self, ui: &mut egui::Ui, session: &mut Session, gpu: Option<&RenderState>) {
        let _ = (ui, session, gpu);
    }
}
