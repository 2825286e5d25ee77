//! A node's title as the canvas writes it across a box: shared by the detailed nodes
//! (`viewer.rs`) and the titled boxes of parked ones (`park.rs`).

use super::view::NodeView;
use eframe::egui::{self, Color32};

/// A node's title written across its box, at a size readable at `zoom` (about 14 pixels on
/// screen, smaller when the box is too narrow for it). Sizes are powers of two, so that the
/// font atlas holds a few of them, not one per zoom step.
pub fn paint_title(painter: &egui::Painter, rect: egui::Rect, view: &NodeView, zoom: f32) {
    let zoom = zoom.max(0.01);
    let want = 14.0 / zoom;
    // A title may run a little past a narrow box: readable beats contained.
    let chars = view.op.chars().count().max(4) as f32;
    let fits = rect.width() * 1.3 / (0.55 * chars);
    let size = want.min(fits).clamp(8.0, 256.0);
    let size = 2f32.powf(size.log2().floor());
    if size * zoom < 5.0 {
        return;
    }
    let colour = if view.placeholder.is_some() || view.errors() > 0 {
        Color32::from_rgb(255, 110, 100)
    } else {
        painter.ctx().global_style().visuals.strong_text_color()
    };
    painter.text(
        rect.center(),
        egui::Align2::CENTER_CENTER,
        &view.op,
        egui::FontId::proportional(size),
        colour,
    );
}
