//! Draws `materials/tinted.json` (compiled by build.rs) with plain wgpu, headless, and prints
//! the centre pixel: `cargo run -p matgraph-build-step-example`.

use matgraph_build_step_example::{MaterialDesc, SceneUniforms, draw, tinted};

fn main() {
    // Typed uniforms: fields named after the properties, the rest at their defaults.
    let uniforms = tinted::MaterialUniforms {
        _Color: [0.8, 0.4, 0.2, 1.0],
        _Glow: [0.1, 0.1, 0.1],
        ..Default::default()
    };
    match draw(
        &MaterialDesc::tinted(&uniforms),
        &SceneUniforms::default(),
        8,
    ) {
        Ok(image) => {
            let [r, g, b, a] = image.pixel(4, 4);
            // Lambert, lit head-on: albedo * I_in + emission = (0.9, 0.5, 0.3).
            println!("centre pixel: {r} {g} {b} {a} (expected about 230 128 77 255)");
            let expected = [229.5, 127.5, 76.5, 255.0];
            if [r, g, b, a]
                .iter()
                .zip(expected)
                .any(|(x, e)| (*x as f64 - e).abs() > 1.5)
            {
                eprintln!("error: the pixel is not the expected colour");
                std::process::exit(1);
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
