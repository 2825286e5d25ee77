//! The editor in an egui_kittest harness: the whole window, with the canvas's view fixed (unscaled
//! unless a test picks another), so that a click lands where a widget's rectangle says.

#![allow(dead_code)]

use egui_kittest::Harness;
use matgraph_editor::canvas::FixedView;
use matgraph_editor::{EditorApp, Session};
use std::path::{Path, PathBuf};

pub fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name)
}

pub fn harness(session: Session) -> Harness<'static, EditorApp> {
    harness_at(session, FixedView::UNSCALED)
}

/// The editor with the canvas held at `view`.
pub fn harness_at(session: Session, view: FixedView) -> Harness<'static, EditorApp> {
    let mut app = EditorApp::new(session, None);
    app.canvas.fixed_view = Some(view);
    let mut h = Harness::builder()
        .with_size([1600.0, 1000.0])
        .build_ui_state(|ui, app: &mut EditorApp| app.show(ui), app);
    h.run_steps(3);
    h
}

pub fn open(name: &str) -> Harness<'static, EditorApp> {
    harness(Session::open(&example(name)).expect("the example opens"))
}

/// Drags the pointer from `a` to `b` with the primary button, in steps, then releases it.
pub fn drag(h: &mut Harness<'static, EditorApp>, a: egui::Pos2, b: egui::Pos2) {
    h.hover_at(a);
    h.step();
    h.drag_at(a);
    h.step();
    for t in [0.25f32, 0.5, 0.75, 1.0] {
        h.hover_at(a + (b - a) * t);
        h.step();
    }
    // Released where it is, the pointer still over the pin (kittest's `drop_at` also takes the
    // pointer away, and a pin under no pointer is not hovered).
    h.event(egui::Event::PointerButton {
        pos: b,
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: egui::Modifiers::NONE,
    });
    h.step();
    h.run_steps(2);
}

/// A click at `pos` with `modifiers` held.
pub fn click_at(h: &mut Harness<'static, EditorApp>, pos: egui::Pos2, modifiers: egui::Modifiers) {
    h.hover_at(pos);
    h.step();
    h.event(egui::Event::ModifiersChanged(modifiers));
    for pressed in [true, false] {
        h.event(egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers,
        });
    }
    h.event(egui::Event::ModifiersChanged(egui::Modifiers::NONE));
    h.run_steps(2);
}

/// A point inside the header of document node `id` (where a click selects it).
pub fn header_of(h: &Harness<'static, EditorApp>, id: &str) -> egui::Pos2 {
    let r = h
        .state()
        .canvas
        .screen_rect(id)
        .unwrap_or_else(|| panic!("node `{id}` is on the canvas"));
    r.left_top() + egui::vec2(r.width() * 0.5, 8.0)
}

pub fn pin(h: &Harness<'static, EditorApp>, id: &str, input: bool, port: &str) -> egui::Pos2 {
    h.state()
        .canvas
        .pin_pos(id, input, port)
        .unwrap_or_else(|| panic!("pin {id}.{port} is on the canvas"))
}

/// The canonical text of the open document.
pub fn text(h: &Harness<'static, EditorApp>) -> String {
    h.state().session.doc().to_text()
}

/// Opens the search popup at `at` with Space, types `query` and takes the first result.
pub fn add_with_search(h: &mut Harness<'static, EditorApp>, at: egui::Pos2, query: &str) {
    h.hover_at(at);
    h.step();
    h.key_press(egui::Key::Space);
    h.run_steps(2);
    h.event(egui::Event::Text(query.to_owned()));
    h.run_steps(2);
    h.key_press(egui::Key::Enter);
    h.run_steps(3);
}

/// The editor on the harness's wgpu device (the preview and the thumbnails render on the device
/// egui renders with, as in the window), or `None` (with the reason on standard error) when this
/// machine has no adapter and MATGRAPH_REQUIRE_GPU is not set.
pub fn gpu_harness(session: Session) -> Option<Harness<'static, EditorApp>> {
    if !matgraph_preview::gpu_test::available() {
        return None;
    }
    let gpu = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        Default::default(),
    );
    let mut app = EditorApp::new(session, Some(gpu.clone()));
    app.canvas.fixed_view = Some(FixedView::UNSCALED);
    let h = Harness::builder()
        .with_size([1600.0, 1000.0])
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(gpu))
        .build_ui_state(|ui, app: &mut EditorApp| app.show(ui), app);
    Some(h)
}

/// Steps until the preview has no compile in flight and has drawn a result.
pub fn settle(h: &mut Harness<'static, EditorApp>) {
    let start = std::time::Instant::now();
    loop {
        h.step();
        let p = &h.state().panels.preview;
        if !p.compiling() && p.pipelines_built() > 0 && p.image_rect.is_some() {
            break;
        }
        assert!(
            start.elapsed() < std::time::Duration::from_secs(120),
            "the compile never finished: {}",
            p.status
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    h.run_steps(2);
}

/// The master preview's pixels as they are on screen (RGBA, row by row).
pub fn preview_pixels(h: &mut Harness<'static, EditorApp>) -> Vec<u8> {
    let rect = h
        .state()
        .panels
        .preview
        .image_rect
        .expect("the preview is shown");
    let image = h.render().expect("the harness renders");
    let ppp = h.ctx.pixels_per_point();
    let (x0, y0) = ((rect.min.x * ppp) as u32, (rect.min.y * ppp) as u32);
    let (x1, y1) = ((rect.max.x * ppp) as u32, (rect.max.y * ppp) as u32);
    let mut out = Vec::new();
    for y in y0..y1.min(image.height()) {
        for x in x0..x1.min(image.width()) {
            out.extend_from_slice(&image.get_pixel(x, y).0);
        }
    }
    assert!(!out.is_empty());
    out
}

/// How many pixels differ between two captures of the same rectangle.
pub fn differing(a: &[u8], b: &[u8]) -> usize {
    a.chunks(4).zip(b.chunks(4)).filter(|(p, q)| p != q).count()
}

/// Drags with the primary button from `a` to `b` in a few frames, as a hand on a slider does.
pub fn drag_slider(h: &mut Harness<'static, EditorApp>, a: egui::Pos2, b: egui::Pos2) {
    h.hover_at(a);
    h.step();
    h.drag_at(a);
    h.step();
    for t in [0.25f32, 0.5, 0.75, 1.0] {
        h.hover_at(a + (b - a) * t);
        h.step();
    }
    h.drop_at(b);
    h.run_steps(3);
}

/// Steps until the node thumbnails are drawn from the current material: none building and
/// none stale, for a few frames in a row (they start two a frame, after the preview's compile).
pub fn settle_thumbnails(h: &mut Harness<'static, EditorApp>) {
    let start = std::time::Instant::now();
    let mut quiet = 0;
    while quiet < 10 {
        h.step();
        let app = h.state();
        let t = &app.canvas.thumbnails;
        let fresh = app
            .session
            .doc()
            .nodes()
            .all(|n| t.shown(n.id).is_none_or(|s| !s.stale));
        quiet = if !t.building() && fresh { quiet + 1 } else { 0 };
        assert!(
            start.elapsed() < std::time::Duration::from_secs(120),
            "the thumbnails never settled"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// The editor at a window size, with the canvas's own first view (no fixed view).
pub fn harness_free(session: Session, size: [f32; 2]) -> Harness<'static, EditorApp> {
    let app = EditorApp::new(session, None);
    let mut h = Harness::builder()
        .with_size(size)
        .build_ui_state(|ui, app: &mut EditorApp| app.show(ui), app);
    h.run_steps(40);
    h
}

/// A generated material of about `n` nodes and no positions (a file written by hand or by a
/// tool): chains of math over the uv and time, summed in a tree into a Lambert surface, with a
/// few properties read along the way.
pub fn generated_material(n: usize) -> String {
    let ops = ["multiply", "add", "sin", "fract", "one_minus", "saturate"];
    let mut nodes: Vec<String> = vec![
        r#""uv": { "op": "uv" }"#.to_owned(),
        r#""t": { "op": "time" }"#.to_owned(),
    ];
    let chains = (n / 12).max(1);
    let per = (n.saturating_sub(4 + chains)) / chains;
    let mut ends = Vec::new();
    for c in 0..chains {
        let mut prev = if c % 3 == 0 {
            "t".to_owned()
        } else {
            "uv".to_owned()
        };
        for k in 0..per.max(1) {
            let id = format!("c{c}_{k}");
            let op = ops[(c + k) % ops.len()];
            let inputs = match op {
                "multiply" => format!(r#"{{ "a": "{prev}", "b": "@_Scale" }}"#),
                "add" => format!(r#"{{ "a": "{prev}", "b": {} }}"#, (k % 7) as f64 * 0.125),
                _ => format!(r#"{{ "in": "{prev}" }}"#),
            };
            nodes.push(format!(r#""{id}": {{ "op": "{op}", "in": {inputs} }}"#));
            prev = id;
        }
        // Every chain ends as one float.
        let id = format!("c{c}_end");
        nodes.push(format!(
            r#""{id}": {{ "op": "dot", "in": {{ "a": "{prev}", "b": "{prev}" }} }}"#
        ));
        ends.push(id);
    }
    let mut level = 0;
    while ends.len() > 1 {
        let mut next = Vec::new();
        for (i, pair) in ends.chunks(2).enumerate() {
            if let [a, b] = pair {
                let id = format!("sum{level}_{i}");
                nodes.push(format!(
                    r#""{id}": {{ "op": "add", "in": {{ "a": "{a}", "b": "{b}" }} }}"#
                ));
                next.push(id);
            } else {
                next.push(pair[0].clone());
            }
        }
        ends = next;
        level += 1;
    }
    nodes.push(format!(
        r#""tint": {{ "op": "multiply", "in": {{ "a": "@_Tint.rgb", "b": "{}" }} }}"#,
        ends[0]
    ));
    nodes.push(
        r#""out": { "op": "surface_output", "lighting": "lambert", "in": { "albedo": "tint" } }"#
            .to_owned(),
    );
    format!(
        "{{\n  \"matgraph\": 1,\n  \"properties\": {{\n    \"_Scale\": {{ \"type\": \"float\", \"default\": 1.5 }},\n    \"_Tint\": {{ \"type\": \"color\", \"default\": [1, 0.6, 0.3, 1] }}\n  }},\n  \"nodes\": {{\n    {}\n  }}\n}}\n",
        nodes.join(",\n    ")
    )
}
