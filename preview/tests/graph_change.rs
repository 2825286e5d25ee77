//! A graph change to its first frame: compile (parse, check, module, validation, text), pipeline
//! from the module (`ShaderSource::Naga`), one frame rendered and read back; beside it, in the
//! same run, what the step that handing wgpu the module removed cost: naga's WGSL front end on
//! the same text (what `ShaderSource::Wgsl` ran inside wgpu before its own validation).
//! A measurement, not a check (docs/editor.md): `cargo test -p matgraph-preview --test
//! graph_change -- --ignored --nocapture`.

mod common;

use common::*;
use matgraph_preview::Textures;
use std::time::{Duration, Instant};

#[test]
#[ignore]
fn graph_change_to_first_frame() {
    let Some(mut r) = renderer() else {
        return;
    };
    const RUNS: usize = 15;
    let median = |mut v: Vec<Duration>| {
        v.sort();
        v[v.len() / 2].as_secs_f64() * 1e3
    };
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    for stem in [
        "blinn_phong_by_hand",
        "bumped_specular",
        "hologram_additive",
    ] {
        let text = std::fs::read_to_string(dir.join(format!("{stem}.json"))).expect("example");
        let (mut change, mut parse) = (Vec::new(), Vec::new());
        for _ in 0..RUNS {
            let t = Instant::now();
            let (m, s) = compile(&r, &text);
            r.set_material(&m, &s, &Textures::default())
                .expect("set_material");
            r.render(64, 64).expect("a frame");
            change.push(t.elapsed());
            let t = Instant::now();
            let parsed = wgpu::naga::front::wgsl::parse_str(&s.wgsl).expect("the text parses");
            parse.push(t.elapsed());
            drop(parsed);
        }
        let (c, p) = (median(change), median(parse));
        println!(
            "{stem}: graph change to first frame {c:.2} ms (module); the text's parse it no longer \
             runs {p:.2} ms; before = {:.2} ms, now / before = {:.2}",
            c + p,
            c / (c + p)
        );
    }
}
