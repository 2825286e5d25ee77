//! The diagnostics panel: every error and warning of the document, in the compiler's words;
//! clicking one asks the canvas to select and frame its node.
//!
//! It lists the check's diagnostics (current for every revision, the check runs on each edit)
//! and the last compile's own (code generation, texture files), which the check cannot see.

use eframe::egui;
use matgraph_graph::diag::{Diagnostic, Diagnostics, Severity};

#[derive(Default)]
pub struct DiagnosticsPanel {}

/// The diagnostics to list: `check`'s, then those of `compile` that `check` does not have.
pub fn merged<'a>(check: &'a Diagnostics, compile: &'a Diagnostics) -> Vec<&'a Diagnostic> {
    let mut all: Vec<&Diagnostic> = check.iter().collect();
    for d in compile.iter() {
        if !all
            .iter()
            .any(|c| c.code == d.code && c.message == d.message && c.node == d.node)
        {
            all.push(d);
        }
    }
    all
}

impl DiagnosticsPanel {
    /// The panel; returns the node of a clicked diagnostic.
    pub fn show(&mut self, ui: &mut egui::Ui, diagnostics: &[&Diagnostic]) -> Option<String> {
        let errors = diagnostics
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .count();
        let warnings = diagnostics.len() - errors;
        ui.horizontal(|ui| {
            ui.heading("Diagnostics");
            ui.label(format!("{errors} errors, {warnings} warnings"));
        });
        let mut clicked = None;
        egui::ScrollArea::vertical()
            .id_salt("diagnostics")
            .auto_shrink([false, true])
            .show(ui, |ui| {
                if diagnostics.is_empty() {
                    ui.label("no problems");
                }
                for (i, d) in diagnostics.iter().enumerate() {
                    let (icon, colour) = match d.severity {
                        Severity::Error => ("⛔", ui.visuals().error_fg_color),
                        Severity::Warning => ("⚠", ui.visuals().warn_fg_color),
                    };
                    let mut line = format!("{icon} {} ", d.code);
                    if let Some(n) = &d.node {
                        line.push_str(&format!("[{n}"));
                        if let Some(p) = &d.port {
                            line.push_str(&format!(".{p}"));
                        }
                        line.push_str("] ");
                    }
                    line.push_str(&d.message);
                    let r = ui.push_id(i, |ui| {
                        ui.add(
                            egui::Label::new(egui::RichText::new(line).color(colour))
                                .sense(egui::Sense::click()),
                        )
                    });
                    let mut r = r.inner;
                    let mut hover: Vec<String> = d.notes.clone();
                    if !d.pointer.is_empty() {
                        hover.push(format!("at {}", d.pointer));
                    }
                    if d.node.is_some() {
                        hover.push("click to select and frame the node".into());
                    }
                    if !hover.is_empty() {
                        r = r.on_hover_text(hover.join("\n"));
                    }
                    if r.clicked()
                        && let Some(n) = &d.node
                    {
                        clicked = Some(n.clone());
                    }
                }
            });
        clicked
    }
}
