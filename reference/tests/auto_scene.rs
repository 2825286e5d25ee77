//! The shading points of `"method": "auto"` (graph/src/check/catalog/auto.rs) are the preview scene's:
//! graph cannot depend on this crate, so it mirrors the scene's constants, and this keeps them
//! equal.

use matgraph_graph::auto;
use matgraph_reference::scene::{Light, Scene, normalize};

#[test]
fn auto_uses_the_preview_scene() {
    let s = Scene::default();
    assert_eq!(s.eye, auto::PREVIEW_EYE);
    let Light::Directional { towards } = s.light else {
        panic!("the preview light is directional")
    };
    assert_eq!(towards, normalize(auto::PREVIEW_LIGHT));
    assert_eq!(s.light_color, [1.0, 1.0, 1.0]);
    assert_eq!(s.ambient, [0.1, 0.1, 0.12]);
}
