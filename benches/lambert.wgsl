// Hand-written baseline for examples/simple_surface.json (Lambert): what a careful programmer
// writes for a directional light, with no guards the preview scene does not need.

struct MaterialUniforms {
    color: vec4<f32>,
    emission: vec4<f32>,
}
@group(1) @binding(0) var<uniform> material: MaterialUniforms;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

struct Varyings {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
}

@vertex
fn vs_main(in: VertexIn) -> Varyings {
    var out: Varyings;
    out.clip = scene.view_proj * (object.model * vec4<f32>(in.position, 1.0));
    out.normal = (object.normal_matrix * vec4<f32>(in.normal, 0.0)).xyz;
    return out;
}

@fragment
fn fs_main(v: Varyings) -> @location(0) vec4<f32> {
    let n = normalize(v.normal);
    let l = scene.light_pos.xyz;
    let albedo = material.color.rgb;
    let c = albedo * (scene.light_color.rgb * max(dot(n, l), 0.0) + scene.ambient.rgb)
        + material.emission.rgb;
    return vec4<f32>(c, 1.0);
}
