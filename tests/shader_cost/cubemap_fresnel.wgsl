// Hand-written for examples/cubemap_fresnel.json (a check of the cost goal beyond the bench's
// three): Lambert + ambient, blended with a cubemap reflection by Schlick's Fresnel.

struct MaterialUniforms {
    color: vec4<f32>,
    f0: f32,
    refl_boost: f32,
}
@group(1) @binding(0) var<uniform> material: MaterialUniforms;
@group(1) @binding(1) var t_cube: texture_cube<f32>;
@group(1) @binding(2) var s_cube: sampler;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

struct Varyings {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

@vertex
fn vs_main(in: VertexIn) -> Varyings {
    let world = object.model * vec4<f32>(in.position, 1.0);
    var out: Varyings;
    out.clip = scene.view_proj * world;
    out.world_pos = world.xyz;
    out.normal = (object.normal_matrix * vec4<f32>(in.normal, 0.0)).xyz;
    return out;
}

@fragment
fn fs_main(v: Varyings) -> @location(0) vec4<f32> {
    let n = normalize(v.normal);
    let view = normalize(scene.camera_pos.xyz - v.world_pos);
    let env = textureSample(t_cube, s_cube, reflect(-view, n)).rgb * material.refl_boost;
    let k = material.color.rgb;
    let base = k * (scene.light_color.rgb * max(dot(n, scene.light_pos.xyz), 0.0) + scene.ambient.rgb);
    let f = material.f0 + (1.0 - material.f0) * pow(1.0 - max(dot(n, view), 0.0), 5.0);
    return vec4<f32>(mix(base, env, f), 1.0);
}
