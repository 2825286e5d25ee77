//! Shared helpers for the GPU tests: a renderer that must exist, compiling, and the seed's
//! formulas evaluated on the CPU at the exact sphere point a pixel sees.
#![allow(dead_code)]

use matgraph_codegen::{Options, Shader};
use matgraph_graph::Material;
use matgraph_preview::{Renderer, RgbaImage, Textures};
use matgraph_reference::scene::{self, Scene, Vec3};
use matgraph_reference::texture::linear_to_srgb;

/// A renderer, or None after one line on standard error saying that the test skipped and how to
/// get an adapter (a failure under `MATGRAPH_REQUIRE_GPU=1`: never a silent skip).
pub fn renderer() -> Option<Renderer> {
    matgraph_preview::gpu_test::renderer()
}

pub fn compile(r: &Renderer, text: &str) -> (Material, Shader) {
    compile_at(r, text, &matgraph_graph::check::Place::default())
}

/// [`compile`] for text read from `place` (its subgraph paths are relative to it).
pub fn compile_at(
    r: &Renderer,
    text: &str,
    place: &matgraph_graph::check::Place,
) -> (Material, Shader) {
    let options = Options {
        shader_f16: r.shader_f16(),
        ..Options::default()
    };
    let (result, diags) = matgraph_codegen::build_at(text, place, &options);
    match result {
        Some(x) => x,
        None => panic!(
            "material does not compile:\n{}",
            diags.render_with("test", text, false)
        ),
    }
}

pub fn set(r: &mut Renderer, text: &str) {
    let (m, s) = compile(r, text);
    r.set_material(&m, &s, &Textures::default())
        .unwrap_or_else(|e| panic!("set_material: {e}"));
}

/// Linear colour -> the 8-bit sRGB value an `Rgba8UnormSrgb` target stores.
pub fn srgb8(c: f64) -> u8 {
    (linear_to_srgb(c) * 255.0).round() as u8
}

pub fn srgb8_rgb(c: Vec3) -> [u8; 3] {
    c.map(srgb8)
}

/// Asserts a pixel's RGB within `tol` steps of `expected`.
pub fn assert_pixel(img: &RgbaImage, (x, y): (u32, u32), expected: [u8; 3], tol: u8, what: &str) {
    let p = img.get_pixel(x, y).0;
    let ok = (0..3).all(|k| p[k].abs_diff(expected[k]) <= tol);
    assert!(
        ok,
        "{what}: pixel ({x}, {y}) is {:?}, expected {expected:?} (+-{tol})",
        &p[..3]
    );
}

/// The pixel a world point projects into.
pub fn project(scene: &Scene, size: (u32, u32), p: Vec3) -> (u32, u32) {
    let vp = scene.view_proj(size.0 as f64 / size.1 as f64);
    let c = scene::transform(&vp, [p[0], p[1], p[2], 1.0]);
    let (nx, ny) = (c[0] / c[3], c[1] / c[3]);
    let x = ((nx * 0.5 + 0.5) * size.0 as f64).floor() as u32;
    let y = ((0.5 - ny * 0.5) * size.1 as f64).floor() as u32;
    (x, y)
}

/// Where the ray through the centre of pixel (x, y) meets the unit sphere at the origin.
pub fn sphere_hit(scene: &Scene, size: (u32, u32), (x, y): (u32, u32)) -> Vec3 {
    let vp = scene.view_proj(size.0 as f64 / size.1 as f64);
    let inv = scene::invert(&vp).expect("invertible view_proj");
    let nx = (x as f64 + 0.5) / size.0 as f64 * 2.0 - 1.0;
    let ny = 1.0 - (y as f64 + 0.5) / size.1 as f64 * 2.0;
    let un = |z: f64| {
        let h = scene::transform(&inv, [nx, ny, z, 1.0]);
        [h[0] / h[3], h[1] / h[3], h[2] / h[3]]
    };
    let (a, b) = (un(0.0), un(1.0));
    let d = scene::normalize(scene::sub(b, a));
    // |a + t d| = 1
    let bq = scene::dot(a, d);
    let cq = scene::dot(a, a) - 1.0;
    let disc = bq * bq - cq;
    assert!(disc > 0.0, "pixel ({x}, {y}) misses the sphere");
    let t = -bq - disc.sqrt();
    [a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]]
}

pub fn mul(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] * b[0], a[1] * b[1], a[2] * b[2]]
}

pub fn scale(a: Vec3, s: f64) -> Vec3 {
    a.map(|x| x * s)
}

pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
