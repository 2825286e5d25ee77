// Hand-written baseline for examples/phong_by_hand.json: ambient + Lambert + Phong specular for
// a directional light.

struct MaterialUniforms {
    ambient: vec4<f32>,
    diffuse: vec4<f32>,
    specular: vec4<f32>,
    shininess: f32,
}
@group(1) @binding(0) var<uniform> material: MaterialUniforms;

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
    let l = scene.light_pos.xyz;
    let view = normalize(scene.camera_pos.xyz - v.world_pos);
    let i_in = scene.light_color.rgb;
    let r = reflect(-l, n);
    let spec = pow(max(dot(r, view), 0.0), material.shininess);
    let c = scene.ambient.rgb * material.ambient.rgb
        + i_in * (material.diffuse.rgb * max(dot(l, n), 0.0) + material.specular.rgb * spec);
    return vec4<f32>(c, 1.0);
}
