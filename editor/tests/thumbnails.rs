//! Node thumbnails on the window's wgpu device (lavapipe in CI): a visible node's thumbnail is
//! drawn from the probe variant of its output, an edit makes it stale and dims it until it is
//! redrawn, and redrawn it is the same image again when the node's value did not change.

mod common;

use egui_kittest::Harness;
use matgraph_editor::{EditorApp, Session};
use matgraph_graph::edit::{Command, InPort, OutPort};
use std::time::{Duration, Instant};

/// The editor on common's wgpu harness with `examples/NAME`, stepped until its first material's
/// thumbnails are all built (the workers run below the UI thread, so on a loaded machine they
/// take a while), or `None` after the skip line.
fn gpu_harness(name: &str) -> Option<Harness<'static, EditorApp>> {
    let session = Session::open(&common::example(name)).expect("the example opens");
    let mut h = common::gpu_harness(session)?;
    common::settle(&mut h);
    common::settle_thumbnails(&mut h);
    Some(h)
}

/// Steps until `done` holds (the compile worker and the thumbnails take a few frames).
fn step_until(h: &mut Harness<'static, EditorApp>, what: &str, done: impl Fn(&EditorApp) -> bool) {
    let start = Instant::now();
    while !done(h.state()) {
        assert!(start.elapsed() < Duration::from_secs(120), "never: {what}");
        h.step();
        std::thread::sleep(Duration::from_millis(5));
    }
    h.run_steps(2);
}

/// The thumbnail's pixels as they are on screen.
fn pixels(h: &mut Harness<'static, EditorApp>, id: &str) -> Vec<[u8; 4]> {
    let rect = h
        .state()
        .canvas
        .thumbnail_rect(id)
        .expect("the thumbnail is laid out");
    let image = h.render().expect("the harness renders");
    let ppp = h.ctx.pixels_per_point();
    let mut out = Vec::new();
    for y in (rect.min.y * ppp) as u32..(rect.max.y * ppp) as u32 {
        for x in (rect.min.x * ppp) as u32..(rect.max.x * ppp) as u32 {
            out.push(image.get_pixel(x, y).0);
        }
    }
    assert!(!out.is_empty());
    out
}

fn brightness(p: &[[u8; 4]]) -> f64 {
    p.iter()
        .map(|c| (c[0] as f64 + c[1] as f64 + c[2] as f64) / 3.0)
        .sum::<f64>()
        / p.len() as f64
}

#[test]
fn a_thumbnail_appears_dims_after_an_edit_and_is_redrawn() {
    let Some(mut h) = gpu_harness("blinn_phong_by_hand.json") else {
        return;
    };
    let fresh = |app: &EditorApp| {
        app.canvas
            .thumbnails
            .shown("k_diffuse")
            .is_some_and(|s| !s.stale)
    };
    step_until(&mut h, "the k_diffuse thumbnail is drawn", fresh);
    // The albedo of a white texture times a white tint: the sphere is white, unlit, on the
    // preview's background.
    let drawn = pixels(&mut h, "k_diffuse");
    assert!(
        drawn.iter().any(|p| p[..3] == [255, 255, 255]),
        "no white sphere in the thumbnail"
    );
    // Only nodes on screen are drawn: `sum` lies beyond the canvas's right edge (under the
    // side panels) in this layout.
    let canvas = &h.state().canvas;
    assert!(
        !canvas
            .viewport()
            .intersects(canvas.screen_rect("sum").unwrap())
    );
    assert!(h.state().canvas.thumbnails.shown("sum").is_none());

    // Hold the redraws, then edit the graph: the material changes, so every thumbnail is
    // stale, and shown dimmed.
    h.state_mut().canvas.thumbnails.per_frame = 0;
    let drawn_count = h.state().canvas.thumbnails.drawn;
    h.state_mut()
        .session
        .apply(Command::Connect {
            from: OutPort::node("i_diffuse"),
            to: InPort::new("out", "albedo"),
        })
        .expect("the connection is allowed");
    let stale = |app: &EditorApp| {
        app.canvas
            .thumbnails
            .shown("k_diffuse")
            .is_some_and(|s| s.stale)
    };
    step_until(&mut h, "the thumbnail goes stale after the edit", stale);
    let dimmed = pixels(&mut h, "k_diffuse");
    assert!(
        brightness(&dimmed) < 0.6 * brightness(&drawn),
        "the stale thumbnail is not dimmed: {} vs {}",
        brightness(&dimmed),
        brightness(&drawn)
    );
    assert_eq!(h.state().canvas.thumbnails.drawn, drawn_count);

    // Redrawn from the new material: k_diffuse's value did not change, nor does its image.
    h.state_mut().canvas.thumbnails.per_frame = 2;
    step_until(&mut h, "the thumbnail is redrawn", fresh);
    assert!(h.state().canvas.thumbnails.drawn > drawn_count);
    assert_eq!(pixels(&mut h, "k_diffuse"), drawn);
}

#[test]
fn a_collapsed_node_is_not_redrawn_until_expanded() {
    let Some(mut h) = gpu_harness("blinn_phong_by_hand.json") else {
        return;
    };
    let fresh = |id: &'static str| {
        move |app: &EditorApp| app.canvas.thumbnails.shown(id).is_some_and(|s| !s.stale)
    };
    step_until(&mut h, "k_ambient's thumbnail is drawn", fresh("k_ambient"));
    let n = h
        .state()
        .canvas
        .node_of("k_ambient")
        .expect("on the canvas");
    h.state_mut().canvas.set_open(n, false);
    let built = h.state().panels.preview.pipelines_built();
    h.state_mut()
        .session
        .apply(Command::SetSetting {
            node: "out".into(),
            name: "lighting".into(),
            value: Some(serde_json::json!("lambert")),
        })
        .expect("lambert is a lighting model");
    // The new material is the last good one once the master preview has its pipeline (until
    // then every thumbnail is fresh for the old one).
    step_until(&mut h, "the new material is built", |app| {
        app.panels.preview.pipelines_built() > built
    });
    // A new material, the same nodes live: the open nodes are redrawn from it; the collapsed
    // one is not on screen.
    step_until(&mut h, "k_diffuse is redrawn", fresh("k_diffuse"));
    h.run_steps(5);
    let shown = h.state().canvas.thumbnails.shown("k_ambient");
    assert!(shown.is_some_and(|s| s.stale), "{shown:?}");
    assert!(h.state().canvas.thumbnail_rect("k_ambient").is_none());
    h.state_mut().canvas.set_open(n, true);
    step_until(
        &mut h,
        "k_ambient is redrawn once expanded",
        fresh("k_ambient"),
    );
}

#[test]
fn a_property_value_redraws_the_thumbnail_with_no_new_pipeline() {
    let Some(mut h) = gpu_harness("blinn_phong_by_hand.json") else {
        return;
    };
    let fresh = |app: &EditorApp| {
        app.canvas
            .thumbnails
            .shown("k_diffuse")
            .is_some_and(|s| !s.stale)
    };
    step_until(&mut h, "the k_diffuse thumbnail is drawn", fresh);
    // `gpu_harness` waited for every thumbnail's pipeline: only the value change is counted.
    let white = pixels(&mut h, "k_diffuse");
    let pipelines = h.state().canvas.thumbnails.pipelines_built();
    // k_diffuse is the texture times the tint: a red tint makes it red.
    h.state_mut()
        .session
        .apply(Command::SetPropertyDefault {
            name: "_Color".into(),
            value: serde_json::json!([1, 0, 0, 1]),
        })
        .expect("a colour");
    step_until(&mut h, "the value reaches the thumbnail", |app| {
        fresh(app) && app.canvas.thumbnails.drawn > 0
    });
    h.run_steps(4);
    let red = pixels(&mut h, "k_diffuse");
    assert_ne!(red, white);
    let side = (red.len() as f64).sqrt() as usize;
    let centre = red[side / 2 * side + side / 2];
    assert!(
        centre[0] > 200 && centre[1] < 40 && centre[2] < 40,
        "not red: {centre:?}"
    );
    assert!(
        !red.iter().any(|p| p[..3] == [255, 255, 255]),
        "still white"
    );
    assert_eq!(
        h.state().canvas.thumbnails.pipelines_built(),
        pipelines,
        "a value change built a thumbnail pipeline"
    );
}
