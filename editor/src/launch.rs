//! Opening the editor's window: `matgraph edit [MAT.json]`.
//!
//! A machine without a display or without any GPU adapter is an ordinary situation (a server, a
//! container, CI), so both are found before eframe starts and reported as a [`LaunchError`] that
//! says what to install or set; the CLI prints it and exits 2.

use crate::app::EditorApp;
use crate::session::Session;
use eframe::egui_wgpu::{WgpuConfiguration, WgpuSetup, WgpuSetupCreateNew};
use std::fmt;
use std::path::Path;
use std::sync::Arc;

/// Why the editor's window could not open.
#[derive(Debug)]
pub enum LaunchError {
    /// No display server to open a window on.
    NoDisplay,
    /// No GPU adapter (the message carries the install hint).
    NoAdapter(String),
    /// The file could not be opened as a material (I/O or JSON syntax, with line:col).
    Open(String),
    /// eframe or winit failed after the checks.
    Window(String),
}

impl fmt::Display for LaunchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LaunchError::NoDisplay => write!(
                f,
                "no display: `matgraph edit` opens a window, and neither DISPLAY nor \
                 WAYLAND_DISPLAY is set. Run it in a desktop session, set DISPLAY to an X server \
                 (`export DISPLAY=:0`), or run it under a virtual one: `xvfb-run matgraph edit` \
                 (`apt-get install xvfb`)"
            ),
            LaunchError::NoAdapter(hint) => write!(f, "{hint}"),
            LaunchError::Open(why) => write!(f, "{why}"),
            LaunchError::Window(why) => write!(f, "the editor's window could not open: {why}"),
        }
    }
}

impl std::error::Error for LaunchError {}

/// Whether a display server is named in the environment (Linux and the BSDs; other systems
/// always have one).
fn display_available() -> bool {
    if cfg!(any(target_os = "windows", target_os = "macos")) {
        return true;
    }
    let set = |name| std::env::var_os(name).is_some_and(|v| !v.is_empty());
    set("DISPLAY") || set("WAYLAND_DISPLAY")
}

/// Opens the editor on `path` (or a new graph holding a `surface_output`) and runs it until the
/// window closes.
pub fn run(path: Option<&Path>) -> Result<(), LaunchError> {
    // Tests of the process (SIGKILL, the next start) run the session without a window.
    if let Some(script) = std::env::var_os(crate::headless::SCRIPT_VAR) {
        let script = script.to_string_lossy();
        return crate::headless::run(path, &script, &mut std::io::stdout())
            .map_err(LaunchError::Open);
    }
    if !display_available() {
        return Err(LaunchError::NoDisplay);
    }
    // The adapter is looked for before a window exists, so that its absence is a message and
    // not an error from deep inside eframe (or a window that opens and closes).
    matgraph_preview::adapter_available().map_err(LaunchError::NoAdapter)?;
    let session = match path {
        Some(p) if p.exists() => Session::open(p).map_err(LaunchError::Open)?,
        // A file that does not exist yet is a new graph that the first save creates.
        Some(p) => {
            let mut s = Session::new_graph();
            s.path = Some(p.to_path_buf());
            s
        }
        None => Session::new_graph(),
    };
    let options = eframe::NativeOptions {
        viewport: eframe::egui::ViewportBuilder::default()
            .with_inner_size([1400.0, 900.0])
            .with_title(session.title())
            .with_drag_and_drop(true),
        wgpu_options: wgpu_configuration(),
        ..Default::default()
    };
    eframe::run_native(
        "matgraph",
        options,
        Box::new(move |cc| {
            let mut app = EditorApp::new(session, cc.wgpu_render_state.clone());
            // The window autosaves and offers recovery; test harnesses leave it off so that
            // no recovery file lands beside the examples they edit.
            app.panels.recovery.enabled = true;
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| match e {
        eframe::Error::Wgpu(e) => {
            LaunchError::NoAdapter(format!("{} ({e})", matgraph_preview::INSTALL_HINT))
        }
        e => LaunchError::Window(e.to_string()),
    })
}

/// eframe's device, opened with what the preview renderer wants of it (`shader-f16` where the
/// adapter has it), so that the preview can render on the window's own device.
fn wgpu_configuration() -> WgpuConfiguration {
    let mut setup = WgpuSetupCreateNew::without_display_handle();
    setup.device_descriptor = Arc::new(|adapter: &wgpu::Adapter| {
        let mut required_features = wgpu::Features::empty();
        if adapter.features().contains(wgpu::Features::SHADER_F16) {
            required_features |= wgpu::Features::SHADER_F16;
        }
        wgpu::DeviceDescriptor {
            label: Some("matgraph editor"),
            required_features,
            required_limits: adapter.limits(),
            ..Default::default()
        }
    });
    WgpuConfiguration {
        wgpu_setup: WgpuSetup::CreateNew(setup),
        ..Default::default()
    }
}
