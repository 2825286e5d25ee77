//! The visual node editor of matgraph materials (`matgraph edit`, issue 12).
//!
//! The material document is the truth; everything on screen is a view of it. The canvas
//! (`canvas/`) is an egui-snarl graph rebuilt from the document after every command, and every
//! edit it makes goes back through the document's command stack (`matgraph_graph::edit`), so
//! undo covers everything and a panel cannot drift from the canvas. The panels (`panels/`) read
//! the same [`Session`] and issue commands the same way.
//!
//! Layout: [`app`] the eframe application and the frame's layout; [`session`] the open document,
//! its file and its last check; [`canvas`] the node canvas; [`panels`] the side panels;
//! [`launch`] the window (with the reasons it may not open).

pub mod app;
pub mod canvas;
pub mod compile;
pub mod headless;
pub mod intent;
pub mod launch;
pub mod panels;
pub mod session;
pub mod subgraphs;

pub use app::EditorApp;
pub use launch::{LaunchError, run};
pub use session::Session;
