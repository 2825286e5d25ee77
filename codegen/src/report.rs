//! The JSON layout report (spec section 8, `--layout`): what an engine needs to bind a
//! material, read from the uniform layout and the interface plan.

use crate::layout::{Layout, type_name};
use crate::plan::Interface;
use crate::scalar::wgsl_type;
use matgraph_graph::{Material, PropertyType};
use serde_json::{Value, json};

/// The JSON layout report (`--layout`, `<stem>.layout.json`). Its keys: `name`; `uniform` (group,
/// binding, struct, size, present, members: property, name, type as the document spells it,
/// `wgsl` the stored type, offset, size, default); `textures` (property, kind, group, texture
/// and sampler names and bindings, default, srgb, stages); `dropped_properties`; `scene` and
/// `object` (group, binding, struct); `vertex_attributes` and `varyings` (location, name, WGSL
/// type); `helpers` (always `[]` since the guards and derived inputs are IR; kept so that readers
/// of the format need no change); `vertex_terms` (node, term, varying, location, type);
/// `auto_methods`; `narrowing`; `entry_points`; `blend`; `alpha_clip`; `f16`. Names are the
/// plan's (`Interface`); naga's WGSL writer appends `_` to one that ends in a digit (`uv0_`).
pub fn layout_report(
    m: &Material,
    layout: &Layout,
    interface: &Interface,
    auto: Option<&crate::AutoPrecision>,
) -> Value {
    let kept: Vec<usize> = layout
        .members
        .iter()
        .map(|x| x.property)
        .chain(layout.textures.iter().map(|t| t.property))
        .collect();
    let dropped: Vec<&str> = m
        .properties()
        .iter()
        .enumerate()
        .filter(|(i, _)| !kept.contains(i))
        .map(|(_, p)| p.name.as_str())
        .collect();
    json!({
        "name": m.name(),
        "uniform": {
            "group": 1,
            "binding": 0,
            "struct": "MaterialUniforms",
            "size": layout.size,
            "present": !layout.members.is_empty(),
            "members": layout.members.iter().map(|x| {
                let p = &m.properties()[x.property];
                json!({
                    "property": p.name,
                    "name": x.name,
                    "type": type_name(p),
                    "wgsl": x.wgsl(),
                    "offset": x.offset,
                    "size": x.size,
                    "default": p.default,
                    // A `range` property's value is assumed within its bounds: the module may
                    // leave out guards that the bounds make unnecessary (issue 23), so an engine
                    // clamps what it writes.
                    "range": match p.ty {
                        PropertyType::Range { min, max } => json!([min, max]),
                        _ => Value::Null,
                    },
                })
            }).collect::<Vec<_>>(),
        },
        "textures": layout.textures.iter().map(|t| {
            let p = &m.properties()[t.property];
            json!({
                "property": p.name,
                "kind": if t.cube { "texturecube" } else { "texture2d" },
                "group": 1,
                "texture": { "name": t.texture, "binding": t.texture_binding },
                "sampler": { "name": t.sampler, "binding": t.sampler_binding },
                // The built-in name, or the file(s) as written (relative to the material file).
                "default": match (t.cube, p.texture_files.as_slice()) {
                    (_, []) => json!(p.texture_default),
                    (false, [f, ..]) => json!(f),
                    (true, files) => json!(files),
                },
                "srgb": p.srgb,
                "stages": if interface.vertex_textures.contains(&t.property) { vec!["vertex", "fragment"] } else { vec!["fragment"] },
            })
        }).collect::<Vec<_>>(),
        "dropped_properties": dropped,
        // The subgraph files the material read (spec section 10): an engine's asset pipeline
        // rebuilds the material when one changes.
        "subgraphs": m.files().iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
        // The light kind the module was built for (`--light`): `directional` needs w = 0 and a
        // unit light_pos.xyz, `point` w = 1 (spec section 6).
        "scene": { "group": 0, "binding": 0, "struct": "Scene", "light": m.settings().light.name() },
        "object": { "group": 0, "binding": 1, "struct": "Object" },
        "vertex_attributes": interface.attributes.iter().map(|a| json!({"location": a.location, "name": a.name(), "type": wgsl_type(a.ty(), false)})).collect::<Vec<_>>(),
        "varyings": interface.varyings.iter().map(|v| json!({"location": v.location, "name": v.name, "type": wgsl_type(v.ty, false)})).collect::<Vec<_>>(),
        // Helper functions the module declares: none since the guards, the derived inputs and
        // the strict mode's quantisation are IR; the key stays, empty, in the report's format.
        "helpers": [],
        // Terms evaluated per vertex and interpolated (`"evaluate": "vertex"`); every other
        // term is per fragment.
        "vertex_terms": interface.vertex_terms.iter().map(|t| json!({"node": t.node, "term": t.term, "varying": t.varying, "location": t.location, "type": wgsl_type(t.ty, false)})).collect::<Vec<_>>(),
        // Implicit float -> half / fixed conversions: silent in the diagnostics, as in Cg, and
        // listed here so that they can be audited.
        // `"method": "auto"` nodes: the method each compiled to and the error measured.
        "auto_methods": m.auto_methods().iter().map(|a| json!({
            "node": m.module().nodes[a.node as usize],
            "picked": a.picked,
            "error": a.error,
            "tolerance": a.tolerance,
            "candidates": a.candidates.iter().map(|c| json!({"method": c.method, "cost": c.cost, "error": c.error})).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "narrowing": m.narrowings().iter().map(|n| json!({"node": n.node, "port": n.port, "from": n.from.to_string(), "to": n.to.to_string()})).collect::<Vec<_>>(),
        "entry_points": { "vertex": "vs_main", "fragment": "fs_main" },
        "blend": interface.blend.name(),
        "alpha_clip": interface.alpha_clip,
        "f16": interface.uses_f16,
        "precision": precision_report(m, auto),
    })
}

/// `precision`: the mode; in auto precision the tolerance, the bound over the outputs, the
/// share of the weighed operations in f16, and per float value (node, port, type) its choice
/// (`f16` or `f32`), its range, its bound and why it stays f32. The bound is the distance
/// from the same program in f32 (`ir::precision`).
pub fn precision_report(m: &Material, auto: Option<&crate::AutoPrecision>) -> Value {
    let Some(a) = auto else {
        let mode = m.precision().map_or("declared", |p| p.name());
        return json!({ "mode": mode });
    };
    let c = &a.choice;
    let (half, total) = half_share(&a.material);
    let finite = |x: f64| if x.is_finite() { json!(x) } else { json!(null) };
    json!({
        "mode": "auto",
        "tolerance": c.tolerance,
        "bound": finite(c.bound),
        "f16_share": if total > 0.0 { half / total } else { 0.0 },
        "values": c.values.iter().map(|v| {
            let e = m.module().expr(v.value);
            json!({
                "node": m.module().node_id(e.origin),
                "port": e.origin.port,
                "type": e.ty.to_string(),
                "precision": if v.half { "f16" } else { "f32" },
                "range": [finite(v.lo), finite(v.hi)],
                "bound": finite(v.bound),
                "why_f32": v.why_f32,
            })
        }).collect::<Vec<_>>(),
    })
}

/// The weighed operations of the fragment stage in f16, and all of them (an f16 operation at
/// half weight, docs/performance.md).
pub fn half_share(m: &Material) -> (f64, f64) {
    let roots: Vec<_> = m
        .roots()
        .surface
        .iter()
        .flat_map(|s| [s.color, s.alpha])
        .collect();
    matgraph_graph::precision::half_share(m.module(), &roots)
}
