//! The README's screenshot: the editor on the seed's normal-mapped Blinn-Phong, rendered through
//! egui's wgpu renderer (lavapipe on a machine without a GPU). Written to docs/images/editor.png
//! only with `MATGRAPH_SCREENSHOT=1`; otherwise the test checks that the frame renders and is
//! not blank.

mod common;

use matgraph_editor::{EditorApp, Session};

#[test]
fn the_editor_renders_the_normal_mapped_blinn_phong() {
    if let Err(why) = matgraph_preview::adapter_available() {
        matgraph_preview::gpu_test::skip(&why);
        return;
    }
    let session = Session::open(&common::example("bumped_specular.json")).expect("opens");
    let app = EditorApp::new(session, None);
    let mut h = egui_kittest::Harness::builder()
        .with_size([1600.0, 900.0])
        .wgpu()
        .build_ui_state(|ui, app: &mut EditorApp| app.show(ui), app);
    h.run_steps(6);
    let image = h.render().expect("the frame renders");
    let first = image.get_pixel(0, 0);
    assert!(
        image.pixels().any(|p| p != first),
        "the rendered frame is one colour"
    );
    if std::env::var_os("MATGRAPH_SCREENSHOT").is_some() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/images/editor.png");
        image.save(path).expect("the screenshot is written");
    }
}
