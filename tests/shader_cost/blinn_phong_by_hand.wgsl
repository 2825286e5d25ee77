// Hand-written for examples/blinn_phong_by_hand.json (a check of the cost goal beyond the
// bench's three): ambient + Lambert + Blinn-Phong with Schlick's pow, a directional light.

struct MaterialUniforms {
    color: vec4<f32>,
    ambient: vec4<f32>,
    specular: vec4<f32>,
    shininess: f32,
}
@group(1) @binding(0) var<uniform> material: MaterialUniforms;
@group(1) @binding(1) var t_main: texture_2d<f32>;
@group(1) @binding(2) var s_main: sampler;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(3) uv0: vec2<f32>,
}

struct Varyings {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv0: vec2<f32>,
}

@vertex
fn vs_main(in: VertexIn) -> Varyings {
    let world = object.model * vec4<f32>(in.position, 1.0);
    var out: Varyings;
    out.clip = scene.view_proj * world;
    out.world_pos = world.xyz;
    out.normal = (object.normal_matrix * vec4<f32>(in.normal, 0.0)).xyz;
    out.uv0 = in.uv0;
    return out;
}

@fragment
fn fs_main(v: Varyings) -> @location(0) vec4<f32> {
    let k_d = textureSample(t_main, s_main, v.uv0).rgb * material.color.rgb;
    let n = normalize(v.normal);
    let l = scene.light_pos.xyz;
    let view = normalize(scene.camera_pos.xyz - v.world_pos);
    let h = normalize(l + view);
    let x = max(dot(n, h), 0.0);
    let s = material.shininess;
    let spec = x / (s - s * x + x);
    let c = scene.ambient.rgb * k_d * material.ambient.rgb
        + scene.light_color.rgb * (k_d * max(dot(n, l), 0.0) + material.specular.rgb * spec);
    return vec4<f32>(c, 1.0);
}
