//! GPU tests: they run on a real adapter (lavapipe on CI: `apt-get install
//! mesa-vulkan-drivers`). Without one each says on one line that it skipped and why, with the
//! install hint, and passes; with `MATGRAPH_REQUIRE_GPU=1` (as `.ci/run` sets) it fails instead.

mod common;

use common::*;
use matgraph_preview::Textures;
use matgraph_reference::scene::{self, Light, MeshKind, Scene};
use matgraph_reference::texture::{CubeData, TextureData};

const SIZE: u32 = 256;

fn unlit(albedo: [f64; 3]) -> String {
    format!(
        r#"{{ "matgraph": 1, "name": "unlit", "nodes": {{
            "out": {{ "op": "surface_output", "lighting": "unlit",
                      "in": {{ "albedo": [{}, {}, {}] }} }} }} }}"#,
        albedo[0], albedo[1], albedo[2]
    )
}

fn lit(lighting: &str, albedo: [f64; 3], specular: f64) -> String {
    format!(
        r#"{{ "matgraph": 1, "name": "{lighting}", "nodes": {{
            "out": {{ "op": "surface_output", "lighting": "{lighting}",
                      "in": {{ "albedo": [{}, {}, {}], "specular": {specular} }} }} }} }}"#,
        albedo[0], albedo[1], albedo[2]
    )
}

#[test]
fn unlit_centre_pixel_is_the_albedo_in_srgb() {
    let Some(mut r) = renderer() else {
        return;
    };
    let albedo = [0.8, 0.3, 0.1];
    set(&mut r, &unlit(albedo));
    let img = r.render(SIZE, SIZE).unwrap();
    assert_eq!(img.dimensions(), (SIZE, SIZE));
    assert_pixel(
        &img,
        (SIZE / 2, SIZE / 2),
        srgb8_rgb(albedo),
        1,
        "sphere centre",
    );
    assert_eq!(img.get_pixel(SIZE / 2, SIZE / 2).0[3], 255);
    let bg = Scene::default().background;
    assert_pixel(
        &img,
        (2, 2),
        srgb8_rgb([bg[0], bg[1], bg[2]]),
        1,
        "background corner",
    );
}

#[test]
fn lambert_head_on_from_the_camera() {
    // Light towards the camera: the centre of the sphere faces it, N.L = 1.
    let Some(mut r) = renderer() else {
        return;
    };
    let albedo = [0.6, 0.4, 0.2];
    set(&mut r, &lit("lambert", albedo, 0.1));
    let s = Scene {
        light: Light::Directional {
            towards: [0.0, 0.0, 1.0],
        },
        light_color: [0.9, 0.8, 0.7],
        ..Scene::default()
    };
    r.set_scene(&s);
    let img = r.render(SIZE, SIZE).unwrap();
    let expected = add(mul(albedo, s.light_color), mul(s.ambient, albedo));
    assert_pixel(
        &img,
        (SIZE / 2, SIZE / 2),
        srgb8_rgb(expected),
        1,
        "lambert centre",
    );
}

/// The sphere point facing the light L (P = L on the unit sphere), the exact point its pixel
/// sees, and the seed's N, L, V there.
fn facing_light(s: &Scene) -> ((u32, u32), [f64; 3], [f64; 3], [f64; 3]) {
    let Light::Directional { towards } = s.light else {
        unreachable!()
    };
    let l = scene::normalize(towards);
    let px = project(s, (SIZE, SIZE), l);
    let hit = sphere_hit(s, (SIZE, SIZE), px);
    let n = scene::normalize(hit);
    let v = scene::normalize(scene::sub(s.eye, hit));
    (px, n, l, v)
}

fn check_lit(lighting: &str, light: [f64; 3], specular: f64, tol: u8) {
    let Some(mut r) = renderer() else {
        return;
    };
    let albedo = [0.5, 0.35, 0.2];
    set(&mut r, &lit(lighting, albedo, specular));
    let s = Scene {
        light: Light::Directional { towards: light },
        ..Scene::default()
    };
    r.set_scene(&s);
    let img = r.render(SIZE, SIZE).unwrap();
    let (px, n, l, v) = facing_light(&s);
    let i_in = s.light_color;
    let diff = scene::dot(n, l).max(0.0);
    let exponent = specular * 128.0;
    let spec = match lighting {
        "lambert" => 0.0,
        "phong" => {
            // R = reflect(-L, N)
            let d = scene::dot(n, l);
            let refl = scene::sub(scale(n, 2.0 * d), l);
            scene::dot(refl, v).max(0.0).powf(exponent)
        }
        "blinn_phong" => {
            let h = scene::normalize(add(l, v));
            scene::dot(n, h).max(0.0).powf(exponent)
        }
        _ => unreachable!(),
    };
    let gloss = 1.0;
    let spec_color = [0.5; 3];
    let c = add(
        add(
            scale(mul(albedo, i_in), diff),
            scale(mul(i_in, spec_color), spec * gloss),
        ),
        mul(s.ambient, albedo),
    );
    assert!(diff > 0.999, "the pixel faces the light: N.L = {diff}");
    if lighting != "lambert" {
        assert!(
            spec > 0.1 && spec < 0.9,
            "{lighting}: the test point should sit on the highlight's slope, spec = {spec}"
        );
    }
    assert_pixel(&img, px, srgb8_rgb(c), tol, lighting);
}

#[test]
fn lambert_at_the_point_facing_the_light() {
    check_lit("lambert", [-0.5, 0.6, 0.8], 0.1, 1);
}

#[test]
fn phong_at_the_point_facing_the_light() {
    // n = 8: R.V = L.V about 0.87 at the point facing the light.
    check_lit("phong", [-0.35, 0.3, 0.9], 0.0625, 2);
}

#[test]
fn blinn_phong_at_the_point_facing_the_light() {
    // n = 32: N.H = cos(angle(L, V) / 2), about 0.97.
    check_lit("blinn_phong", [-0.35, 0.3, 0.9], 0.25, 2);
}

const TINTED: &str = r#"{ "matgraph": 1, "name": "tinted",
  "properties": { "_Color": { "type": "color", "default": [1, 0, 0, 1] } },
  "nodes": { "out": { "op": "surface_output", "lighting": "unlit",
                      "in": { "albedo": "@_Color.rgb" } } } }"#;

#[test]
fn set_properties_changes_the_image_but_not_the_pipeline() {
    let Some(mut r) = renderer() else {
        return;
    };
    set(&mut r, TINTED);
    assert_eq!(r.pipelines_built(), 1);
    let c = (SIZE / 2, SIZE / 2);
    let red = r.render(SIZE, SIZE).unwrap();
    assert_pixel(&red, c, [255, 0, 0], 0, "default colour");
    r.set_properties(&[Some(vec![0.0, 0.5, 1.0, 1.0])]).unwrap();
    let blue = r.render(SIZE, SIZE).unwrap();
    assert_pixel(
        &blue,
        c,
        srgb8_rgb([0.0, 0.5, 1.0]),
        1,
        "after set_properties",
    );
    r.set_property("_Color", vec![0.2, 0.2, 0.2, 1.0]).unwrap();
    let gray = r.render(SIZE, SIZE).unwrap();
    assert_pixel(&gray, c, srgb8_rgb([0.2; 3]), 1, "after set_property");
    r.set_properties(&[None]).unwrap();
    assert_eq!(
        r.render(SIZE, SIZE).unwrap(),
        red,
        "None restores the default"
    );
    assert_eq!(r.pipelines_built(), 1, "no pipeline was rebuilt");
    assert!(r.set_property("_Nope", vec![1.0]).is_err());
    assert!(r.set_property("_Color", vec![1.0]).is_err(), "wrong width");
    assert!(
        r.set_property("_Color", vec![f64::NAN, 0.0, 0.0, 1.0])
            .is_err()
    );
    assert!(r.set_properties(&[None, None]).is_err(), "too many values");
    assert_eq!(
        r.render(SIZE, SIZE).unwrap(),
        red,
        "refused values change nothing"
    );
}

#[test]
fn set_material_swaps_materials_on_one_renderer() {
    let Some(mut r) = renderer() else {
        return;
    };
    set(&mut r, TINTED);
    let first = r.render(SIZE, SIZE).unwrap();
    let green = [0.1, 0.9, 0.2];
    set(&mut r, &unlit(green));
    let second = r.render(SIZE, SIZE).unwrap();
    assert_pixel(
        &second,
        (SIZE / 2, SIZE / 2),
        srgb8_rgb(green),
        1,
        "second material",
    );
    // A material with textures, then back to the first.
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/bumped_specular.json"
    ))
    .unwrap();
    set(&mut r, &text);
    r.render(SIZE, SIZE).unwrap();
    set(&mut r, TINTED);
    assert_eq!(
        r.render(SIZE, SIZE).unwrap(),
        first,
        "same material, same image"
    );
    assert_eq!(r.pipelines_built(), 4);
}

#[test]
fn user_textures_replace_defaults() {
    let Some(mut r) = renderer() else {
        return;
    };
    let text = r#"{ "matgraph": 1, "name": "textured",
      "properties": { "_MainTex": { "type": "texture2d", "default": "white" } },
      "nodes": {
        "tex": { "op": "texture_sample", "in": { "texture": "@_MainTex" } },
        "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "tex.rgb" } } } }"#;
    let (m, s) = compile(&r, text);
    r.set_material(&m, &s, &Textures::default()).unwrap();
    let c = (SIZE / 2, SIZE / 2);
    assert_pixel(
        &r.render(SIZE, SIZE).unwrap(),
        c,
        [255; 3],
        0,
        "white default",
    );
    let mut t = Textures::default();
    t.images.insert(
        "_MainTex".into(),
        TextureData::new(4, 4, vec![[40, 200, 90, 255]; 16], true),
    );
    r.set_material(&m, &s, &t).unwrap();
    // sRGB texels decode to linear and encode back: the same bytes.
    assert_pixel(
        &r.render(SIZE, SIZE).unwrap(),
        c,
        [40, 200, 90],
        1,
        "user texture",
    );
    // The wrong kind is refused, not rendered.
    let mut bad = Textures::default();
    bad.cubes
        .insert("_MainTex".into(), CubeData::uniform("white"));
    assert!(bad.check(&m).is_err());
    assert!(r.set_material(&m, &s, &bad).is_err());
    let mut unknown = Textures::default();
    unknown
        .images
        .insert("_Typo".into(), TextureData::default_named("white"));
    assert!(
        unknown
            .check(&m)
            .unwrap_err()
            .to_string()
            .contains("_MainTex")
    );
}

#[test]
fn cube_defaults_and_sky() {
    let Some(mut r) = renderer() else {
        return;
    };
    let text = r#"{ "matgraph": 1, "name": "cube",
      "properties": { "_Cube": { "type": "texturecube", "default": "white" } },
      "nodes": {
        "n": { "op": "normal", "space": "world" },
        "tex": { "op": "cube_sample", "in": { "texture": "@_Cube", "dir": "n" } },
        "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "tex.rgb" } } } }"#;
    let (m, s) = compile(&r, text);
    r.set_material(&m, &s, &Textures::default()).unwrap();
    let img = r.render(SIZE, SIZE).unwrap();
    assert_pixel(&img, (SIZE / 2, SIZE / 2), [255; 3], 0, "white cube");
    r.set_material(&m, &s, &Textures::with_sky()).unwrap();
    let img = r.render(SIZE, SIZE).unwrap();
    // Up (+Y) is sky blue, down is brown ground.
    let top = img.get_pixel(SIZE / 2, SIZE / 2 - 90).0;
    let bottom = img.get_pixel(SIZE / 2, SIZE / 2 + 90).0;
    assert!(top[2] > top[0] && top[2] > 150, "sky above: {top:?}");
    assert!(
        bottom[0] > bottom[2] && bottom[0] < 150,
        "ground below: {bottom:?}"
    );
}

#[test]
fn every_example_renders_on_every_mesh() {
    let Some(mut r) = renderer() else {
        return;
    };
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples");
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    assert!(!paths.is_empty());
    for path in paths {
        let text = std::fs::read_to_string(&path).unwrap();
        let place = matgraph_graph::check::Place::file(&path);
        let (m, s) = compile_at(&r, &text, &place);
        // With the example's default texture files, as `matgraph render` loads them.
        let mut textures = Textures::with_sky();
        let load = textures.load_defaults(&m, path.parent().unwrap());
        assert!(load.is_empty(), "{}: {load:?}", path.display());
        r.set_material(&m, &s, &textures)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        for mesh in [MeshKind::Sphere, MeshKind::Cube, MeshKind::Plane] {
            r.set_mesh(mesh);
            let img = r
                .render(64, 48)
                .unwrap_or_else(|e| panic!("{} on {mesh:?}: {e}", path.display()));
            let bg = r.render(64, 48).unwrap().get_pixel(0, 0).0;
            // Something other than the background was drawn.
            assert!(
                img.pixels().any(|p| p.0 != bg),
                "{} on {mesh:?} draws nothing",
                path.display()
            );
        }
    }
}

#[test]
fn size_and_order_errors() {
    let Some(mut r) = renderer() else {
        return;
    };
    assert!(r.render(16, 16).is_err(), "render before set_material");
    assert!(r.set_properties(&[]).is_err());
    set(&mut r, &unlit([1.0; 3]));
    assert!(r.render(0, 16).is_err());
    assert!(r.render(1 << 20, 16).is_err());
    let img = r.render(7, 3).unwrap();
    assert_eq!(img.dimensions(), (7, 3));
}

#[test]
fn cube_faces_are_in_webgpu_layer_order() {
    // Sample the cube by the world normal: the sphere's centre faces +Z, its top +Y, its right
    // side +X, its left side -X, its bottom -Y.
    let Some(mut r) = renderer() else {
        return;
    };
    let text = r#"{ "matgraph": 1, "name": "cube faces",
      "properties": { "_Cube": { "type": "texturecube", "default": "black" } },
      "nodes": {
        "n": { "op": "normal", "space": "world" },
        "tex": { "op": "cube_sample", "in": { "texture": "@_Cube", "dir": "n" } },
        "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "tex.rgb" } } } }"#;
    let colours: [[u8; 3]; 6] = [
        [255, 0, 0],
        [0, 255, 255],
        [0, 255, 0],
        [255, 0, 255],
        [0, 0, 255],
        [255, 255, 0],
    ];
    let faces = colours.map(|c| TextureData::new(8, 8, vec![[c[0], c[1], c[2], 255]; 64], true));
    let mut t = Textures::default();
    t.cubes.insert("_Cube".into(), CubeData { faces });
    let (m, s) = compile(&r, text);
    r.set_material(&m, &s, &t).unwrap();
    let img = r.render(SIZE, SIZE).unwrap();
    let sc = Scene::default();
    let at = |p: [f64; 3]| project(&sc, (SIZE, SIZE), p);
    let c = SIZE / 2;
    assert_pixel(&img, (c, c), colours[4], 0, "+Z at the centre");
    // Points on the sphere well inside each face's region of directions.
    let k = 0.8f64;
    let side = (1.0 - k * k).sqrt();
    assert_pixel(&img, at([k, 0.0, side]), colours[0], 0, "+X on the right");
    assert_pixel(&img, at([-k, 0.0, side]), colours[1], 0, "-X on the left");
    assert_pixel(&img, at([0.0, k, side]), colours[2], 0, "+Y at the top");
    assert_pixel(&img, at([0.0, -k, side]), colours[3], 0, "-Y at the bottom");
}

#[test]
fn png_textures_are_upright_on_the_plane() {
    // A PNG whose top half is red and bottom half blue: load_png stores rows bottom-up, so that
    // UV (0, 0) is the picture's bottom-left corner and the plane shows the picture upright.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("updown.png");
    let img = matgraph_preview::RgbaImage::from_fn(16, 16, |_, y| {
        if y < 8 {
            image::Rgba([255, 0, 0, 255])
        } else {
            image::Rgba([0, 0, 255, 255])
        }
    });
    std::fs::write(&path, matgraph_preview::encode_png(&img).unwrap()).unwrap();
    let Some(mut r) = renderer() else {
        return;
    };
    let text = r#"{ "matgraph": 1, "name": "upright",
      "properties": { "_MainTex": { "type": "texture2d", "default": "white" } },
      "nodes": {
        "t": { "op": "texture_sample", "in": { "texture": "@_MainTex" } },
        "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": "t.rgb" } } } }"#;
    let (m, s) = compile(&r, text);
    let mut t = Textures::default();
    t.images.insert(
        "_MainTex".into(),
        matgraph_preview::load_png(&path, true).unwrap(),
    );
    r.set_material(&m, &s, &t).unwrap();
    r.set_mesh(MeshKind::Plane);
    let out = r.render(SIZE, SIZE).unwrap();
    let sc = Scene::default();
    let top = project(&sc, (SIZE, SIZE), [0.0, 0.5, 0.0]);
    let bottom = project(&sc, (SIZE, SIZE), [0.0, -0.5, 0.0]);
    assert_pixel(&out, top, [255, 0, 0], 0, "top of the plane");
    assert_pixel(&out, bottom, [0, 0, 255], 0, "bottom of the plane");
}

#[test]
fn blending_modes() {
    let Some(mut r) = renderer() else {
        return;
    };
    let bg = Scene::default().background;
    let c = (SIZE / 2, SIZE / 2);
    // Additive: background + colour.
    set(
        &mut r,
        r#"{ "matgraph": 1, "name": "add", "nodes": { "out": { "op": "surface_output",
            "lighting": "unlit", "blend": "additive", "in": { "albedo": [0.25, 0.1, 0.0] } } } }"#,
    );
    let img = r.render(SIZE, SIZE).unwrap();
    assert_pixel(
        &img,
        c,
        srgb8_rgb([0.25 + bg[0], 0.1 + bg[1], bg[2]]),
        1,
        "additive",
    );
    // Alpha: colour * a + background * (1 - a).
    set(
        &mut r,
        r#"{ "matgraph": 1, "name": "alpha", "nodes": { "out": { "op": "surface_output",
            "lighting": "unlit", "blend": "alpha", "in": { "albedo": [1, 0.5, 0], "alpha": 0.5 } } } }"#,
    );
    let img = r.render(SIZE, SIZE).unwrap();
    let mix = |a: f64, b: f64| a * 0.5 + b * 0.5;
    assert_pixel(
        &img,
        c,
        srgb8_rgb([mix(1.0, bg[0]), mix(0.5, bg[1]), mix(0.0, bg[2])]),
        1,
        "alpha",
    );
}

#[test]
fn vertex_stage_textures_displace_the_mesh() {
    // A white height map pushes the unit sphere out along its normal by _Amount.
    let Some(mut r) = renderer() else {
        return;
    };
    let text = r#"{ "matgraph": 1, "name": "vertex texture",
      "properties": { "_Height": { "type": "texture2d", "default": "white", "srgb": false },
                      "_Amount": { "type": "float", "default": 0.3 } },
      "nodes": {
        "p": { "op": "position", "space": "object" },
        "n": { "op": "normal", "space": "object" },
        "h": { "op": "texture_sample", "in": { "texture": "@_Height" } },
        "k": { "op": "multiply", "in": { "a": "h.r", "b": "@_Amount" } },
        "o": { "op": "multiply", "in": { "a": "n", "b": "k" } },
        "d": { "op": "add", "in": { "a": "p", "b": "o" } },
        "vout": { "op": "vertex_output", "in": { "position": "d" } },
        "out": { "op": "surface_output", "lighting": "unlit", "in": { "albedo": [1, 1, 1] } } } }"#;
    let (m, s) = compile(&r, text);
    assert!(
        !s.interface.vertex_textures.is_empty(),
        "the height map is read in the vertex stage"
    );
    r.set_material(&m, &s, &Textures::default()).unwrap();
    let probe = project(&Scene::default(), (SIZE, SIZE), [1.15, 0.0, 0.0]);
    let grown = r.render(SIZE, SIZE).unwrap();
    assert_pixel(&grown, probe, [255; 3], 0, "displaced silhouette");
    r.set_property("_Amount", vec![0.0]).unwrap();
    let unit = r.render(SIZE, SIZE).unwrap();
    let bg = Scene::default().background;
    assert_pixel(
        &unit,
        probe,
        srgb8_rgb([bg[0], bg[1], bg[2]]),
        1,
        "unit sphere",
    );
    assert_eq!(r.pipelines_built(), 1);
}
