//! Per-node type rules (spec sections 2, 3 and 5): each node kind's output type for typical
//! and edge-case inputs, and the diagnostics its ports give.

use matgraph_graph::{Diagnostics, Elem, Type, compile};

const PROPS: &str = r#"
    "f": { "type": "float", "default": 0.5 },
    "h": { "type": "half", "default": 0.5 },
    "x": { "type": "fixed", "default": 0.5 },
    "i": { "type": "int", "default": 2 },
    "v2": { "type": "float2", "default": [1, 2] },
    "v3": { "type": "float3", "default": [1, 2, 3] },
    "v4": { "type": "float4", "default": [1, 2, 3, 4] },
    "h3": { "type": "half3", "default": [1, 2, 3] },
    "x4": { "type": "fixed4", "default": [1, 0, 0, 1] },
    "i3": { "type": "int3", "default": [1, 2, 3] },
    "m": { "type": "float4x4" },
    "c": { "type": "color", "default": [1, 0, 0, 1] },
    "tex": { "type": "texture2d" },
    "cube": { "type": "texturecube" }
"#;

/// Compiles a document whose node `t` is `node`, kept live through a sink into the albedo
/// (`._m00` for matrices, `.x` otherwise).
fn check(node: &str, extra: &str) -> (Option<Type>, Diagnostics) {
    let (t, d) = check_with_sink(node, extra, "x");
    if t.is_none() && d.errors().any(|e| e.node.as_deref() == Some("sink")) {
        return check_with_sink(node, extra, "_m00");
    }
    (t, d)
}

fn check_with_sink(node: &str, extra: &str, mask: &str) -> (Option<Type>, Diagnostics) {
    let extra = if extra.is_empty() {
        String::new()
    } else {
        format!("{extra},")
    };
    let text = format!(
        r#"{{ "matgraph": 1, "properties": {{ {PROPS} }}, "nodes": {{ {extra}
            "t": {node},
            "sink": {{ "op": "swizzle", "mask": "{mask}", "in": {{ "in": "t" }} }},
            "out": {{ "op": "surface_output", "lighting": "unlit", "in": {{ "albedo": "sink" }} }} }} }}"#
    );
    let (m, d) = compile(&text);
    (m.and_then(|m| m.output_type("t", None)), d)
}

/// The output type of node `t`; panics with the diagnostics when it does not check.
fn ty(node: &str) -> Type {
    ty_with(node, "")
}

fn ty_with(node: &str, extra: &str) -> Type {
    let (t, d) = check(node, extra);
    t.unwrap_or_else(|| {
        panic!(
            "`{node}` did not check:\n{:#?}",
            d.errors().collect::<Vec<_>>()
        )
    })
}

/// The error codes of node `t` (sink errors excluded).
fn errors(node: &str) -> Vec<&'static str> {
    let (_, d) = check(node, "");
    d.errors()
        .filter(|e| e.node.as_deref() == Some("t"))
        .map(|e| e.code.as_str())
        .collect()
}

fn warnings(node: &str) -> Vec<&'static str> {
    let (_, d) = check(node, "");
    d.warnings()
        .filter(|e| e.node.as_deref() == Some("t"))
        .map(|e| e.code.as_str())
        .collect()
}

fn v(elem: Elem, w: u8) -> Type {
    Type::vector(elem, w)
}

use Elem::{Fixed, Float, Half, Int};

#[test]
fn generic_math_unifies_width_and_precision() {
    assert_eq!(
        ty(r#"{ "op": "add", "in": { "a": "@h3", "b": "@f" } }"#),
        v(Float, 3)
    );
    assert_eq!(
        ty(r#"{ "op": "add", "in": { "a": "@h3", "b": 1 } }"#),
        v(Half, 3)
    );
    assert_eq!(
        ty(r#"{ "op": "multiply", "in": { "a": "@x4", "b": "@h" } }"#),
        v(Half, 4)
    );
    assert_eq!(
        ty(r#"{ "op": "subtract", "in": { "a": "@i", "b": "@i" } }"#),
        v(Int, 1)
    );
    assert_eq!(
        ty(r#"{ "op": "divide", "in": { "a": "@i3", "b": 2 } }"#),
        v(Int, 3)
    );
    assert_eq!(
        ty(r#"{ "op": "add", "in": { "a": "@i3", "b": "@f" } }"#),
        v(Float, 3)
    );
    assert_eq!(
        ty(r#"{ "op": "min", "in": { "a": [1, 2], "b": 3 } }"#),
        v(Float, 2)
    );
    assert_eq!(
        ty(r#"{ "op": "max", "in": { "a": "@x", "b": "@x" } }"#),
        v(Fixed, 1)
    );
    // The narrowest vector wins; the wider one truncates with a warning (HLSL rule).
    assert_eq!(
        ty(r#"{ "op": "add", "in": { "a": "@v4", "b": "@v2" } }"#),
        v(Float, 2)
    );
    assert_eq!(
        warnings(r#"{ "op": "add", "in": { "a": "@v4", "b": "@v2" } }"#),
        vec!["W0003"]
    );
}

#[test]
fn float_only_functions_turn_int_into_float() {
    assert_eq!(ty(r#"{ "op": "sin", "in": { "in": "@i" } }"#), v(Float, 1));
    assert_eq!(
        ty(r#"{ "op": "normalize", "in": { "in": "@i3" } }"#),
        v(Float, 3)
    );
    assert_eq!(ty(r#"{ "op": "abs", "in": { "in": "@i3" } }"#), v(Int, 3));
    assert_eq!(
        ty(r#"{ "op": "negate", "in": { "in": "@h3" } }"#),
        v(Half, 3)
    );
}

#[test]
fn unary_math_keeps_its_type() {
    for op in [
        "one_minus",
        "abs",
        "floor",
        "fract",
        "sqrt",
        "rsqrt",
        "sin",
        "cos",
        "exp2",
        "log2",
        "saturate",
        "normalize",
        "negate",
    ] {
        assert_eq!(
            ty(&format!(r#"{{ "op": "{op}", "in": {{ "in": "@h3" }} }}"#)),
            v(Half, 3),
            "{op}"
        );
    }
}

#[test]
fn reductions_give_scalars() {
    assert_eq!(
        ty(r#"{ "op": "dot", "in": { "a": "@v3", "b": "@h3" } }"#),
        v(Float, 1)
    );
    assert_eq!(
        ty(r#"{ "op": "dot", "in": { "a": "@h3", "b": "@h3" } }"#),
        v(Half, 1)
    );
    assert_eq!(
        ty(r#"{ "op": "length", "in": { "in": "@v4" } }"#),
        v(Float, 1)
    );
    assert_eq!(
        ty(r#"{ "op": "distance", "in": { "a": "@v2", "b": [0, 0] } }"#),
        v(Float, 1)
    );
}

#[test]
fn ternaries_and_steps() {
    assert_eq!(
        ty(r#"{ "op": "lerp", "in": { "a": "@v3", "b": [0, 0, 0], "t": 0.5 } }"#),
        v(Float, 3)
    );
    assert_eq!(
        ty(r#"{ "op": "clamp", "in": { "in": "@h3" } }"#),
        v(Half, 3)
    );
    assert_eq!(
        ty(r#"{ "op": "smoothstep", "in": { "edge0": 0, "edge1": 1, "in": "@v2" } }"#),
        v(Float, 2)
    );
    assert_eq!(
        ty(r#"{ "op": "step", "in": { "edge": 0.5, "in": "@x4" } }"#),
        v(Fixed, 4)
    );
    assert_eq!(
        ty(r#"{ "op": "pow", "method": "schlick", "in": { "a": "@h3", "b": 2 } }"#),
        v(Half, 3)
    );
}

#[test]
fn vectors() {
    assert_eq!(
        ty(r#"{ "op": "cross", "in": { "a": "@v3", "b": "@h3" } }"#),
        v(Float, 3)
    );
    assert_eq!(
        errors(r#"{ "op": "cross", "in": { "a": "@v2", "b": "@v3" } }"#),
        vec!["E0201"]
    );
    assert_eq!(
        ty(r#"{ "op": "reflect", "in": { "i": "@v3", "n": "@v3" } }"#),
        v(Float, 3)
    );
    assert_eq!(
        ty(r#"{ "op": "swizzle", "mask": "zyx", "in": { "in": "@h3" } }"#),
        v(Half, 3)
    );
    assert_eq!(
        ty(r#"{ "op": "swizzle", "mask": "xxxx", "in": { "in": "@f" } }"#),
        v(Float, 4)
    );
    assert_eq!(
        ty(r#"{ "op": "swizzle", "mask": "_m00_m11_m22", "in": { "in": "@m" } }"#),
        v(Float, 3)
    );
    assert_eq!(
        errors(r#"{ "op": "swizzle", "mask": "xw", "in": { "in": "@v3" } }"#),
        vec!["E0103"]
    );
    assert_eq!(
        ty(r#"{ "op": "append", "in": { "a": "@h3", "b": "@f" } }"#),
        v(Float, 4)
    );
    assert_eq!(
        errors(r#"{ "op": "append", "in": { "a": "@v3", "b": "@v2" } }"#),
        vec!["E0201"]
    );
    assert_eq!(
        ty(r#"{ "op": "combine", "in": { "x": 1, "z": "@f" } }"#),
        v(Float, 3)
    );
    assert_eq!(
        ty(r#"{ "op": "combine", "in": { "y": "@h" } }"#),
        v(Float, 2)
    );
}

#[test]
fn split_has_one_output_per_component() {
    let extra = r#""s": { "op": "split", "in": { "in": "@h3" } }"#;
    assert_eq!(
        ty_with(
            r#"{ "op": "add", "in": { "a": "s.z", "b": "s.x" } }"#,
            extra
        ),
        v(Half, 1)
    );
    let (_, d) = check(r#"{ "op": "add", "in": { "a": "s.w", "b": 1 } }"#, extra);
    assert!(
        d.errors()
            .any(|e| e.code == "E0201" && e.port.as_deref() == Some("a")),
        "{d:?}"
    );
}

#[test]
fn cast_and_mul() {
    assert_eq!(
        ty(r#"{ "op": "cast", "to": "half4", "in": { "in": "@f" } }"#),
        v(Half, 4)
    );
    assert_eq!(
        ty(r#"{ "op": "cast", "to": "int2", "in": { "in": "@v3" } }"#),
        v(Int, 2)
    );
    assert_eq!(
        ty(r#"{ "op": "cast", "to": "fixed3", "in": { "in": "@v4" } }"#),
        v(Fixed, 3)
    );
    assert!(warnings(r#"{ "op": "cast", "to": "fixed3", "in": { "in": "@v4" } }"#).is_empty());
    assert_eq!(
        errors(r#"{ "op": "cast", "to": "float4", "in": { "in": "@v2" } }"#),
        vec!["E0201"]
    );
    assert_eq!(
        ty(r#"{ "op": "mul", "in": { "a": "@m", "b": "@v4" } }"#),
        v(Float, 4)
    );
    assert_eq!(
        ty(r#"{ "op": "mul", "in": { "a": "@v4", "b": "@m" } }"#),
        v(Float, 4)
    );
    assert_eq!(
        ty(r#"{ "op": "mul", "in": { "a": "@m", "b": "@m" } }"#),
        Type::Matrix {
            elem: Float,
            rows: 4,
            cols: 4
        }
    );
    assert_eq!(
        errors(r#"{ "op": "mul", "in": { "a": "@m", "b": "@v3" } }"#),
        vec!["E0201"]
    );
}

#[test]
fn inputs_and_constants() {
    assert_eq!(ty(r#"{ "op": "uv", "set": 1 }"#), v(Float, 2));
    for op in ["position", "normal", "tangent", "view_dir"] {
        for space in ["object", "world", "view", "tangent"] {
            assert_eq!(
                ty(&format!(r#"{{ "op": "{op}", "space": "{space}" }}"#)),
                v(Float, 3)
            );
        }
    }
    for op in [
        "light_dir",
        "light_color",
        "camera_pos",
        "world_refl",
        "ambient",
    ] {
        assert_eq!(ty(&format!(r#"{{ "op": "{op}" }}"#)), v(Float, 3), "{op}");
    }
    assert_eq!(ty(r#"{ "op": "vertex_color" }"#), v(Float, 4));
    assert_eq!(ty(r#"{ "op": "time" }"#), v(Float, 1));
    assert_eq!(
        ty(r#"{ "op": "constant", "value": [1, 2, 3] }"#),
        v(Float, 3)
    );
    assert_eq!(
        ty(r#"{ "op": "constant", "value": 2, "type": "half2" }"#),
        v(Half, 2)
    );
    assert_eq!(
        ty(r#"{ "op": "constant", "value": 3, "type": "int" }"#),
        v(Int, 1)
    );
    assert_eq!(
        errors(r#"{ "op": "constant", "value": 3.5, "type": "int" }"#),
        vec!["E0107"]
    );
    assert_eq!(
        errors(r#"{ "op": "constant", "value": [1, 2], "type": "float3" }"#),
        vec!["E0107"]
    );
    assert_eq!(ty(r#"{ "op": "property", "name": "h3" }"#), v(Half, 3));
    assert_eq!(
        errors(r#"{ "op": "property", "name": "nope" }"#),
        vec!["E0102"]
    );
}

#[test]
fn textures_and_lighting() {
    assert_eq!(
        ty(r#"{ "op": "texture_sample", "in": { "texture": "@tex" } }"#),
        v(Float, 4)
    );
    assert_eq!(
        ty(r#"{ "op": "texture_sample_lod", "in": { "texture": "@tex", "lod": 2 } }"#),
        v(Float, 4)
    );
    assert_eq!(
        ty(r#"{ "op": "cube_sample", "in": { "texture": "@cube", "dir": "@v3" } }"#),
        v(Float, 4)
    );
    assert_eq!(
        errors(r#"{ "op": "cube_sample", "in": { "texture": "@tex", "dir": "@v3" } }"#),
        vec!["E0201"]
    );
    assert_eq!(
        errors(r#"{ "op": "texture_sample", "in": { "texture": "@f" } }"#),
        vec!["E0201"]
    );
    assert_eq!(
        errors(r#"{ "op": "texture_sample", "in": { "texture": "@tex", "uv": "@tex" } }"#),
        vec!["E0201"]
    );
    assert_eq!(
        errors(r#"{ "op": "texture_sample", "in": { "texture": "@tex", "uv": "@v3" } }"#),
        Vec::<&str>::new()
    );
    assert_eq!(
        warnings(r#"{ "op": "texture_sample", "in": { "texture": "@tex", "uv": "@v3" } }"#),
        vec!["W0003"]
    );
    for enc in ["rgb", "ag", "rg"] {
        assert_eq!(
            ty(&format!(
                r#"{{ "op": "normal_unpack", "encoding": "{enc}", "in": {{ "packed": "@v4" }} }}"#
            )),
            v(Float, 3)
        );
    }
    assert_eq!(
        ty(r#"{ "op": "tiling_offset", "in": { "tiling": [2, 2] } }"#),
        v(Float, 2)
    );
    assert_eq!(
        ty(r#"{ "op": "fresnel", "in": { "f0": "@h" } }"#),
        v(Half, 1)
    );
    assert_eq!(ty(r#"{ "op": "lambert" }"#), v(Float, 3));
    assert_eq!(ty(r#"{ "op": "phong", "method": "schlick" }"#), v(Float, 3));
    assert_eq!(
        ty(r#"{ "op": "blinn_phong", "in": { "shininess": "@h" } }"#),
        v(Float, 3)
    );
}

#[test]
fn port_conversions_follow_section_2() {
    // float into a half port narrows silently (recorded for the layout report); a narrower
    // vector into a wider port is an error.
    let (m, d) = compile_surface(r#""albedo": "@v3", "specular": "@f""#);
    assert!(!d.warnings().any(|w| w.code == "W0002"), "{d:?}");
    let m = m.expect("compiles");
    let n = m.narrowings();
    assert!(
        n.iter()
            .any(|n| n.node == "out" && n.port == "specular" && n.to.to_string() == "half"),
        "{n:?}"
    );
    let (_, d) = compile_surface(r#""albedo": "@v2""#);
    assert!(
        d.errors()
            .any(|e| e.code == "E0201" && e.port.as_deref() == Some("albedo"))
    );
    let (_, d) = compile_surface(r#""albedo": "@v4""#);
    assert!(d.warnings().any(|w| w.code == "W0003"));
    let (m, d) = compile_surface(r#""albedo": "@i", "gloss": "@x", "specular": "@h""#);
    assert!(
        m.is_some() && d.is_empty() || d.warnings().all(|w| w.code == "W0004"),
        "{d:?}"
    );
    let (_, d) = compile_surface(r#""albedo": true"#);
    assert!(d.errors().any(|e| e.code == "E0201"));
}

fn compile_surface(inputs: &str) -> (Option<matgraph_graph::Material>, Diagnostics) {
    compile(&format!(
        r#"{{ "matgraph": 1, "properties": {{ {PROPS} }}, "nodes": {{ "out": {{ "op": "surface_output", "in": {{ {inputs} }} }} }} }}"#
    ))
}
