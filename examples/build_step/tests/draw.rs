//! Draws the build step's materials with plain wgpu (headless; lavapipe on CPU-only machines)
//! and checks pixels against the lighting formulas.

use matgraph_build_step_example::{Image, MaterialDesc, SceneUniforms, pulse, tinted};
use matgraph_preview::gpu_test;

/// `draw`, or None after saying that the test skipped for want of an adapter (a failure under
/// `MATGRAPH_REQUIRE_GPU=1`).
fn draw(material: &MaterialDesc, scene: &SceneUniforms, size: u32) -> Option<Image> {
    match matgraph_build_step_example::draw(material, scene, size) {
        Ok(image) => Some(image),
        Err(e) if e.starts_with("no GPU adapter") => {
            gpu_test::skip(&e);
            None
        }
        Err(e) => panic!("{e}"),
    }
}

fn close(actual: [u8; 4], expected: [f64; 4]) -> bool {
    actual
        .iter()
        .zip(expected)
        .all(|(a, e)| (*a as f64 - e * 255.0).abs() <= 1.5)
}

#[test]
fn tinted_lambert_lit_head_on() {
    let uniforms = tinted::MaterialUniforms {
        _Color: [0.8, 0.4, 0.2, 1.0],
        _Glow: [0.1, 0.1, 0.1],
        ..Default::default()
    };
    let Some(image) = draw(
        &MaterialDesc::tinted(&uniforms),
        &SceneUniforms::default(),
        8,
    ) else {
        return;
    };
    let p = image.pixel(4, 4);
    // albedo (white texel * _Color) * I_in * max(0, N.L) + I_a * albedo + emission.
    assert!(close(p, [0.9, 0.5, 0.3, 1.0]), "{p:?}");
    // The whole target is covered.
    assert!(close(image.pixel(0, 7), [0.9, 0.5, 0.3, 1.0]));
}

#[test]
fn tinted_defaults_and_ambient() {
    let scene = SceneUniforms {
        light_pos: [0.0, 0.0, -1.0, 0.0], // from behind: no diffuse
        ambient: [0.25, 0.25, 0.25, 1.0],
        ..Default::default()
    };
    let Some(image) = draw(
        &MaterialDesc::tinted(&tinted::MaterialUniforms::default()),
        &scene,
        4,
    ) else {
        return;
    };
    // Defaults: _Color white, _Glow 0: only I_a * albedo.
    assert!(
        close(image.pixel(2, 2), [0.25, 0.25, 0.25, 1.0]),
        "{:?}",
        image.pixel(2, 2)
    );
}

#[test]
fn pulse_follows_time() {
    let uniforms = pulse::MaterialUniforms::default(); // _Color (0.2, 0.6, 1), _Speed 2
    if draw(
        &MaterialDesc::pulse(&uniforms),
        &SceneUniforms::default(),
        1,
    )
    .is_none()
    {
        return;
    }
    let at = |t: f32| {
        let scene = SceneUniforms {
            time: [t, 0.0, 0.0, 0.0],
            ..Default::default()
        };
        draw(&MaterialDesc::pulse(&uniforms), &scene, 4)
            .expect("an adapter, as a moment ago")
            .pixel(1, 1)
    };
    // amp = lerp(0.5, 1, sin(t * 2)).
    assert!(close(at(0.0), [0.1, 0.3, 0.5, 1.0]), "{:?}", at(0.0));
    let t = std::f32::consts::FRAC_PI_4; // sin(pi/2) = 1
    assert!(close(at(t), [0.2, 0.6, 1.0, 1.0]), "{:?}", at(t));
}
