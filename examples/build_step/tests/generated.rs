//! The code build.rs generated: typed uniform structs whose bytes are matgraph's own packing
//! for every example material in the repository, the layout report agreeing with the
//! constants, and a broken material failing `compile_dir` with a readable diagnostic.

use std::path::Path;

/// Every material of the repository's examples/, compiled by build.rs with `compile_dir_to`.
mod all {
    include!(concat!(env!("OUT_DIR"), "/examples/matgraph_materials.rs"));
}

fn examples_dir() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples"))
}

#[test]
fn uniform_structs_pack_like_matgraph_for_every_example() {
    let files = matgraph_codegen::build::materials_in(examples_dir()).unwrap();
    assert!(files.len() >= 10, "{files:?}");
    assert_eq!(
        all::ALL.len(),
        files.len(),
        "build.rs compiled every example"
    );
    for (module, stem) in all::ALL {
        let path = examples_dir().join(format!("{stem}.json"));
        let text = std::fs::read_to_string(&path).unwrap();
        // At the file, so that a subgraph's path is read relative to it, as build.rs did.
        let place = matgraph_graph::check::Place::file(&path);
        let (built, diags) = matgraph_codegen::build_at(&text, &place, &Default::default());
        let (material, shader) = built.unwrap_or_else(|| panic!("{}", diags.render(stem, &text)));
        let expected = shader.layout.pack(&material, &[]);
        let actual = all::default_uniform_bytes(module).unwrap();
        assert_eq!(
            actual, expected,
            "{stem}: bytes_of(MaterialUniforms::default())"
        );
        assert_eq!(all::wgsl(module), Some(shader.wgsl.as_str()), "{stem}");
    }
}

#[test]
fn packing_with_values_matches_too() {
    // bumped_specular has a color and a range: set both through the typed struct.
    let path = examples_dir().join("bumped_specular.json");
    let text = std::fs::read_to_string(path).unwrap();
    let (built, _) = matgraph_codegen::build(&text, &Default::default());
    let (material, shader) = built.unwrap();
    let mut u = all::bumped_specular::MaterialUniforms::default();
    let mut values = vec![None; material.properties().len()];
    for (i, p) in material.properties().iter().enumerate() {
        match p.name.as_str() {
            "_Color" => {
                u._Color = [0.25, 0.5, 0.75, 1.0];
                values[i] = Some(vec![0.25, 0.5, 0.75, 1.0]);
            }
            "_Shininess" => {
                u._Shininess = 0.5;
                values[i] = Some(vec![0.5]);
            }
            _ => {}
        }
    }
    assert!(values.iter().filter(|v| v.is_some()).count() == 2);
    assert_eq!(
        bytemuck::bytes_of(&u),
        shader.layout.pack(&material, &values)
    );
}

#[test]
fn layout_report_agrees_with_the_generated_constants() {
    let report: serde_json::Value = serde_json::from_str(include_str!(concat!(
        env!("OUT_DIR"),
        "/tinted.layout.json"
    )))
    .unwrap();
    use matgraph_build_step_example::tinted;
    assert_eq!(report["uniform"]["size"], tinted::UNIFORM_SIZE);
    assert_eq!(
        std::mem::size_of::<tinted::MaterialUniforms>(),
        tinted::UNIFORM_SIZE
    );
    let members = report["uniform"]["members"].as_array().unwrap();
    assert_eq!(members[0]["name"], "_Color");
    assert_eq!(members[0]["offset"], 0);
    assert_eq!(members[1]["name"], "_Glow");
    assert_eq!(members[1]["offset"], 16);
    assert_eq!(std::mem::offset_of!(tinted::MaterialUniforms, _Glow), 16);
    let tex = &report["textures"][0];
    assert_eq!(tex["property"], "_MainTex");
    assert_eq!(tex["texture"]["binding"], tinted::t__MainTex);
    assert_eq!(tex["sampler"]["binding"], tinted::s__MainTex);
    assert_eq!(tinted::TEXTURES[0].texture_binding, tinted::t__MainTex);
    assert_eq!(tinted::VERTEX_ATTRIBUTES, &[0, 1, 3]);
    assert_eq!(tinted::BLEND, "opaque");
}

#[test]
fn a_broken_material_fails_compile_dir_with_a_readable_diagnostic() {
    let dir = tempfile::tempdir().unwrap();
    let materials = dir.path().join("materials");
    std::fs::create_dir(&materials).unwrap();
    std::fs::write(
        materials.join("broken.json"),
        concat!(
            "{\n",
            "  \"matgraph\": 1,\n",
            "  \"properties\": { \"_Offset\": { \"type\": \"float2\" } },\n",
            "  \"nodes\": {\n",
            "    \"out\": { \"op\": \"surface_output\", \"in\": { \"albedo\": \"@_Offset\" } }\n",
            "  }\n",
            "}\n"
        ),
    )
    .unwrap();
    std::fs::copy(
        concat!(env!("CARGO_MANIFEST_DIR"), "/materials/pulse.json"),
        materials.join("pulse.json"),
    )
    .unwrap();
    let err =
        matgraph_codegen::build::compile_dir_to(&materials, dir.path().join("out")).unwrap_err();
    let text = err.to_string();
    let file = materials.join("broken.json").display().to_string();
    // rustc style: code and message, file:line:column, the source line, a caret label.
    assert!(text.contains("error[E0201]"), "{text}");
    assert!(text.contains(&format!("{file}:5:")), "{text}");
    assert!(
        text.contains(r#""out": { "op": "surface_output", "in": { "albedo": "@_Offset" } }"#),
        "{text}"
    );
    assert!(text.contains("^^^^"), "{text}");
    assert!(
        text.contains("could not compile 1 of 2 materials"),
        "{text}"
    );
    // `unwrap()` in a build script prints Debug: the same text.
    assert!(format!("{err:?}").contains(&text));
}
