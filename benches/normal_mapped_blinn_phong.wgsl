// Hand-written baseline for examples/bumped_specular.json, the seed's normal-mapped Blinn-Phong
// (Unity's Lighting.cginc semantics, _SpecColor 0.5): RGB normal map, directional light.

struct MaterialUniforms {
    color: vec4<f32>,
    shininess: f32,
}
@group(1) @binding(0) var<uniform> material: MaterialUniforms;
@group(1) @binding(1) var t_albedo: texture_2d<f32>;
@group(1) @binding(2) var s_albedo: sampler;
@group(1) @binding(3) var t_normal: texture_2d<f32>;
@group(1) @binding(4) var s_normal: sampler;
@group(1) @binding(5) var t_gloss: texture_2d<f32>;
@group(1) @binding(6) var s_gloss: sampler;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) tangent: vec4<f32>,
    @location(3) uv0: vec2<f32>,
}

struct Varyings {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) tangent: vec4<f32>,
    @location(3) uv0: vec2<f32>,
}

@vertex
fn vs_main(in: VertexIn) -> Varyings {
    let world = object.model * vec4<f32>(in.position, 1.0);
    var out: Varyings;
    out.clip = scene.view_proj * world;
    out.world_pos = world.xyz;
    out.normal = (object.normal_matrix * vec4<f32>(in.normal, 0.0)).xyz;
    out.tangent = vec4<f32>((object.model * vec4<f32>(in.tangent.xyz, 0.0)).xyz, in.tangent.w);
    out.uv0 = in.uv0;
    return out;
}

@fragment
fn fs_main(v: Varyings) -> @location(0) vec4<f32> {
    let albedo = textureSample(t_albedo, s_albedo, v.uv0).rgb * material.color.rgb;
    let n_ts = normalize(textureSample(t_normal, s_normal, v.uv0).rgb * 2.0 - 1.0);
    let gloss = textureSample(t_gloss, s_gloss, v.uv0).r;
    let nw = normalize(v.normal);
    let tw = normalize(v.tangent.xyz);
    let bw = cross(nw, tw) * v.tangent.w;
    let n = normalize(tw * n_ts.x + bw * n_ts.y + nw * n_ts.z);
    let l = scene.light_pos.xyz;
    let view = normalize(scene.camera_pos.xyz - v.world_pos);
    let h = normalize(l + view);
    let i_in = scene.light_color.rgb;
    let spec = pow(max(dot(n, h), 0.0), material.shininess * 128.0) * gloss;
    let c = albedo * (i_in * max(dot(n, l), 0.0) + scene.ambient.rgb) + i_in * vec3<f32>(0.5) * spec;
    return vec4<f32>(c, 1.0);
}
