//! The F1 help overlay: every shortcut of the editor, from one table (the README lists the
//! same).

use eframe::egui;

/// (keys, what they do).
pub const SHORTCUTS: &[(&str, &str)] = &[
    ("Space / Tab", "search and add a node at the pointer"),
    ("right click (canvas)", "add-node menu"),
    (
        "drop a wire on empty space",
        "add a node that takes it, connected",
    ),
    (
        "drag pin to pin",
        "connect (an input takes one wire: the old one is replaced)",
    ),
    ("right click a pin", "disconnect it"),
    ("shift+click / shift+drag", "select nodes / box select"),
    ("ctrl+click", "deselect"),
    ("Ctrl+A", "select all nodes (Escape: drop that selection)"),
    ("arrows (Shift: x5)", "move the selected nodes"),
    ("Delete / Backspace", "delete the selected nodes"),
    ("Ctrl+D", "duplicate the selected nodes"),
    (
        "double-click a wire",
        "put a reroute point on it (the wire passes through; no code)",
    ),
    (
        "drop a free reroute on a wire",
        "the wire passes through it (add one with Space: reroute)",
    ),
    (
        "Ctrl+G",
        "frame the selected nodes (drag the title bar: the frame and its nodes move)",
    ),
    (
        "Ctrl+Shift+G",
        "convert the selected nodes to a subgraph (a file in lib/ beside the material; one node takes their place)",
    ),
    (
        "Ctrl+E",
        "open the selected subgraph node's file in a window of its own",
    ),
    (
        "N",
        "a sticky note at the pointer (double-click a note to edit)",
    ),
    (
        "double-click / right click a frame's title",
        "rename / colour, delete",
    ),
    (
        "Ctrl+C / Ctrl+X / Ctrl+V",
        "copy / cut / paste nodes (a JSON fragment)",
    ),
    ("Ctrl+Z", "undo"),
    ("Ctrl+Shift+Z / Ctrl+Y", "redo"),
    ("A", "view all nodes"),
    ("F", "view the selected nodes (none: all)"),
    ("O", "view the output node, readable"),
    (
        "L",
        "arrange: lay the graph out, inputs left, outputs right (one undo step)",
    ),
    ("Ctrl+S / Ctrl+Shift+S", "save / save as"),
    ("Ctrl+O", "open"),
    ("drop a .json file", "open it"),
    ("F1", "this help"),
];

pub fn show(ctx: &egui::Context, open: &mut bool) {
    egui::Window::new("Shortcuts")
        .open(open)
        .collapsible(false)
        .resizable(false)
        .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
        .show(ctx, |ui| {
            egui::Grid::new("shortcuts").striped(true).show(ui, |ui| {
                for (keys, what) in SHORTCUTS {
                    ui.label(egui::RichText::new(*keys).monospace().strong());
                    ui.label(*what);
                    ui.end_row();
                }
            });
        });
}
