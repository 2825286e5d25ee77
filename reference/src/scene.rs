//! The preview scene shared by the GPU renderer and the CPU reference: meshes, camera, light.
//!
//! Pure data and math (no GPU types), so that `matgraph-preview` draws exactly what the
//! reference evaluator ray-casts. Scene matrices here are ordinary column-major GPU matrices
//! (unlike Cg material matrices, which the document writes row-major).

use matgraph_graph::ir::{OBJECT_UNIFORM, SCENE_UNIFORM, UniformMember, uniform_offsets};

/// Column-major 4x4 matrix: `m[col][row]`.
pub type Mat4 = [[f64; 4]; 4];

pub const IDENTITY: Mat4 = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

pub fn mat_mul(a: &Mat4, b: &Mat4) -> Mat4 {
    let mut out = [[0.0; 4]; 4];
    for (c, col) in out.iter_mut().enumerate() {
        for (r, x) in col.iter_mut().enumerate() {
            *x = (0..4).map(|k| a[k][r] * b[c][k]).sum();
        }
    }
    out
}

pub fn transform(m: &Mat4, v: [f64; 4]) -> [f64; 4] {
    let mut out = [0.0; 4];
    for (r, x) in out.iter_mut().enumerate() {
        *x = (0..4).map(|k| m[k][r] * v[k]).sum();
    }
    out
}

pub fn transpose(m: &Mat4) -> Mat4 {
    let mut out = [[0.0; 4]; 4];
    for (c, col) in out.iter_mut().enumerate() {
        for (r, x) in col.iter_mut().enumerate() {
            *x = m[r][c];
        }
    }
    out
}

/// Inverse of a 4x4 matrix by cofactors; None when singular.
pub fn invert(m: &Mat4) -> Option<Mat4> {
    // Work row-major on a flat copy for readability.
    let a: Vec<f64> = (0..16).map(|i| m[i % 4][i / 4]).collect();
    let mut inv = [0.0f64; 16];
    let mut aug: Vec<Vec<f64>> = (0..4)
        .map(|r| {
            let mut row: Vec<f64> = a[r * 4..r * 4 + 4].to_vec();
            row.extend((0..4).map(|c| if c == r { 1.0 } else { 0.0 }));
            row
        })
        .collect();
    for col in 0..4 {
        let pivot = (col..4).max_by(|&x, &y| aug[x][col].abs().total_cmp(&aug[y][col].abs()))?;
        if aug[pivot][col].abs() < 1e-300 {
            return None;
        }
        aug.swap(col, pivot);
        let p = aug[col][col];
        for x in aug[col].iter_mut() {
            *x /= p;
        }
        for r in 0..4 {
            if r != col {
                let f = aug[r][col];
                let pivot_row = aug[col].clone();
                for (x, pv) in aug[r].iter_mut().zip(pivot_row) {
                    *x -= f * pv;
                }
            }
        }
    }
    for r in 0..4 {
        for c in 0..4 {
            inv[r * 4 + c] = aug[r][4 + c];
        }
    }
    let mut out = [[0.0; 4]; 4];
    for (c, col) in out.iter_mut().enumerate() {
        for (r, x) in col.iter_mut().enumerate() {
            *x = inv[r * 4 + c];
        }
    }
    Some(out)
}

pub type Vec3 = [f64; 3];

pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub fn normalize(a: Vec3) -> Vec3 {
    let l = dot(a, a).sqrt();
    if l == 0.0 {
        a
    } else {
        [a[0] / l, a[1] / l, a[2] / l]
    }
}

/// Right-handed look-at view matrix.
pub fn look_at(eye: Vec3, target: Vec3, up: Vec3) -> Mat4 {
    let f = normalize(sub(target, eye));
    let s = normalize(cross(f, up));
    let u = cross(s, f);
    [
        [s[0], u[0], -f[0], 0.0],
        [s[1], u[1], -f[1], 0.0],
        [s[2], u[2], -f[2], 0.0],
        [-dot(s, eye), -dot(u, eye), dot(f, eye), 1.0],
    ]
}

/// Right-handed perspective projection to WebGPU clip space (depth 0..1).
pub fn perspective(fov_y: f64, aspect: f64, near: f64, far: f64) -> Mat4 {
    let f = 1.0 / (fov_y / 2.0).tan();
    let r = far / (near - far);
    [
        [f / aspect, 0.0, 0.0, 0.0],
        [0.0, f, 0.0, 0.0],
        [0.0, 0.0, r, -1.0],
        [0.0, 0.0, r * near, 0.0],
    ]
}

/// One vertex with every attribute of spec section 6.
#[derive(Copy, Clone, Debug, PartialEq, Default)]
#[repr(C)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    /// xyz: tangent, w: handedness (+1 or -1).
    pub tangent: [f32; 4],
    pub uv0: [f32; 2],
    pub uv1: [f32; 2],
    pub color: [f32; 4],
}

impl Vertex {
    /// Size of one vertex in a vertex buffer (tightly packed f32s).
    pub const STRIDE: u64 = 18 * 4;
    /// Byte offsets of the attributes at locations 0..=5.
    pub const OFFSETS: [u64; 6] = [0, 12, 24, 40, 48, 56];

    pub fn to_bytes(&self) -> [u8; 72] {
        let mut out = [0u8; 72];
        let all = self
            .position
            .iter()
            .chain(&self.normal)
            .chain(&self.tangent)
            .chain(&self.uv0)
            .chain(&self.uv1)
            .chain(&self.color);
        for (i, x) in all.enumerate() {
            out[i * 4..i * 4 + 4].copy_from_slice(&x.to_le_bytes());
        }
        out
    }
}

/// An indexed triangle list (counter-clockwise front faces).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, Default)]
pub enum MeshKind {
    #[default]
    Sphere,
    Cube,
    Plane,
}

impl MeshKind {
    pub const NAMES: &'static [&'static str] = &["sphere", "cube", "plane"];

    pub fn parse(s: &str) -> Option<MeshKind> {
        Some(match s {
            "sphere" => MeshKind::Sphere,
            "cube" => MeshKind::Cube,
            "plane" => MeshKind::Plane,
            _ => return None,
        })
    }

    pub fn mesh(self) -> Mesh {
        match self {
            MeshKind::Sphere => sphere(64, 32),
            MeshKind::Cube => cube(),
            MeshKind::Plane => plane(),
        }
    }
}

fn vertex_color(p: Vec3) -> [f32; 4] {
    [
        (0.5 + 0.5 * p[0]) as f32,
        (0.5 + 0.5 * p[1]) as f32,
        (0.5 + 0.5 * p[2]) as f32,
        1.0,
    ]
}

/// A unit sphere: u runs around (longitude), v from the south pole (0) to the north pole (1);
/// the tangent points along +u.
pub fn sphere(segments: u32, rings: u32) -> Mesh {
    let mut mesh = Mesh::default();
    for r in 0..=rings {
        let v = r as f64 / rings as f64;
        let theta = std::f64::consts::PI * (1.0 - v); // 0 at the north pole
        for s in 0..=segments {
            let u = s as f64 / segments as f64;
            let phi = 2.0 * std::f64::consts::PI * u;
            let p = [
                theta.sin() * phi.cos(),
                theta.cos(),
                -theta.sin() * phi.sin(),
            ];
            let t = [-phi.sin(), 0.0, -phi.cos()];
            mesh.vertices.push(Vertex {
                position: p.map(|x| x as f32),
                normal: p.map(|x| x as f32),
                tangent: [t[0] as f32, t[1] as f32, t[2] as f32, 1.0],
                uv0: [u as f32, v as f32],
                uv1: [(u * 2.0) as f32, (v * 2.0) as f32],
                color: vertex_color(p),
            });
        }
    }
    let row = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let a = r * row + s;
            let b = a + row;
            mesh.indices.extend([a, a + 1, b + 1, a, b + 1, b]);
        }
    }
    mesh
}

/// A quad facing +normal in the plane spanned by `right` and `up`, centred at `normal`.
fn quad(mesh: &mut Mesh, normal: Vec3, right: Vec3, up: Vec3, half: f64) {
    let base = mesh.vertices.len() as u32;
    for (u, v) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] {
        let p: Vec3 = std::array::from_fn(|i| {
            normal[i] * half + (2.0 * u - 1.0) * half * right[i] + (2.0 * v - 1.0) * half * up[i]
        });
        mesh.vertices.push(Vertex {
            position: p.map(|x| x as f32),
            normal: normal.map(|x| x as f32),
            tangent: [right[0] as f32, right[1] as f32, right[2] as f32, 1.0],
            uv0: [u as f32, v as f32],
            uv1: [(u * 2.0) as f32, (v * 2.0) as f32],
            color: vertex_color(p),
        });
    }
    mesh.indices
        .extend([base, base + 1, base + 2, base, base + 2, base + 3]);
}

/// A cube from -1 to 1, each face with its own UVs.
pub fn cube() -> Mesh {
    let mut mesh = Mesh::default();
    for (n, r, u) in [
        ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]),
        ([-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
        ([0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]),
        ([0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
    ] {
        quad(&mut mesh, n, r, u, 0.8);
    }
    mesh
}

/// A plane facing +z (towards the default camera), from -1 to 1.
pub fn plane() -> Mesh {
    let mut mesh = Mesh::default();
    quad(
        &mut mesh,
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        1.0,
    );
    for v in &mut mesh.vertices {
        v.position[2] = 0.0;
    }
    mesh
}

/// The light: directional (towards the light) or a point light (the seed's point source).
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Light {
    Directional { towards: Vec3 },
    Point { position: Vec3 },
}

/// Everything the scene uniform holds, plus the object transform.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub eye: Vec3,
    pub target: Vec3,
    pub fov_y_degrees: f64,
    pub light: Light,
    /// I_in.
    pub light_color: Vec3,
    /// I_a.
    pub ambient: Vec3,
    pub time: f64,
    /// The object's model matrix.
    pub model: Mat4,
    /// Background colour (linear RGBA).
    pub background: [f64; 4],
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            eye: [0.0, 0.0, 3.2],
            target: [0.0, 0.0, 0.0],
            fov_y_degrees: 45.0,
            light: Light::Directional {
                towards: normalize([-0.5, 0.6, 0.8]),
            },
            light_color: [1.0, 1.0, 1.0],
            ambient: [0.1, 0.1, 0.12],
            time: 0.0,
            model: IDENTITY,
            background: [0.02, 0.02, 0.025, 1.0],
        }
    }
}

/// A rotation about the y axis, then about the x axis (radians).
pub fn rotation_yx(yaw: f64, pitch: f64) -> Mat4 {
    let (sy, cy) = yaw.sin_cos();
    let (sx, cx) = pitch.sin_cos();
    let ry: Mat4 = [
        [cy, 0.0, -sy, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [sy, 0.0, cy, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ];
    let rx: Mat4 = [
        [1.0, 0.0, 0.0, 0.0],
        [0.0, cx, sx, 0.0],
        [0.0, -sx, cx, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ];
    mat_mul(&rx, &ry)
}

impl Scene {
    /// The preview's model matrix for a mesh: the cube turned to show three faces, the sphere
    /// and the plane as they are (the plane faces the camera).
    pub fn model_for(mesh: MeshKind) -> Mat4 {
        match mesh {
            MeshKind::Cube => rotation_yx(-35f64.to_radians(), 25f64.to_radians()),
            MeshKind::Sphere | MeshKind::Plane => IDENTITY,
        }
    }

    pub fn view(&self) -> Mat4 {
        look_at(self.eye, self.target, [0.0, 1.0, 0.0])
    }

    pub fn proj(&self, aspect: f64) -> Mat4 {
        perspective(self.fov_y_degrees.to_radians(), aspect, 0.1, 100.0)
    }

    pub fn view_proj(&self, aspect: f64) -> Mat4 {
        mat_mul(&self.proj(aspect), &self.view())
    }

    /// Inverse transpose of the model matrix (the w row/column kept as identity).
    pub fn normal_matrix(&self) -> Mat4 {
        let mut m3 = self.model;
        m3[3] = [0.0, 0.0, 0.0, 1.0];
        for col in m3.iter_mut().take(3) {
            col[3] = 0.0;
        }
        invert(&m3).map(|i| transpose(&i)).unwrap_or(IDENTITY)
    }

    /// The light kind a module for this scene is built for (`--light`).
    pub fn light_kind(&self) -> matgraph_graph::LightKind {
        matgraph_graph::LightKind::of_light_w(self.light_pos()[3])
    }

    /// `light_pos` as the shader reads it: w = 0 direction towards the light, w = 1 position.
    pub fn light_pos(&self) -> [f64; 4] {
        match self.light {
            Light::Directional { towards } => {
                let t = normalize(towards);
                [t[0], t[1], t[2], 0.0]
            }
            Light::Point { position } => [position[0], position[1], position[2], 1.0],
        }
    }

    /// The `Scene` uniform struct's bytes, member by member as `ir::SCENE_UNIFORM` lists them.
    pub fn scene_uniform(&self, aspect: f64) -> Vec<u8> {
        let member = |name: &str| -> Vec<f64> {
            let v4 = |v: Vec3, w: f64| vec![v[0], v[1], v[2], w];
            match name {
                "view_proj" => self.view_proj(aspect).concat(),
                "view" => self.view().concat(),
                "camera_pos" => v4(self.eye, 1.0),
                "light_pos" => self.light_pos().to_vec(),
                "light_color" => v4(self.light_color, 1.0),
                "ambient" => v4(self.ambient, 1.0),
                "time" => vec![self.time, 0.0, 0.0, 0.0],
                other => unreachable!("scene uniform member `{other}` has no value"),
            }
        };
        uniform_bytes(SCENE_UNIFORM, member)
    }

    /// The `Object` uniform struct's bytes (`ir::OBJECT_UNIFORM`: model and normal matrix).
    pub fn object_uniform(&self) -> Vec<u8> {
        uniform_bytes(OBJECT_UNIFORM, |name| match name {
            "model" => self.model.concat(),
            "normal_matrix" => self.normal_matrix().concat(),
            other => unreachable!("object uniform member `{other}` has no value"),
        })
    }
}

/// A uniform struct's bytes: each member's values as f32, in the members' order (column-major
/// matrices, as WGSL reads them).
fn uniform_bytes(members: &[UniformMember], value: impl Fn(&str) -> Vec<f64>) -> Vec<u8> {
    let (_, size) = uniform_offsets(members);
    let mut out = Vec::with_capacity(size as usize);
    for m in members {
        let v = value(m.name);
        debug_assert_eq!(v.len(), if m.matrix { 16 } else { 4 });
        for x in v {
            out.extend_from_slice(&(x as f32).to_le_bytes());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_is_unit_with_orthogonal_tangents() {
        let m = sphere(16, 8);
        for v in &m.vertices {
            let p = v.position.map(f64::from);
            assert!((dot(p, p) - 1.0).abs() < 1e-5);
            let t = [
                v.tangent[0] as f64,
                v.tangent[1] as f64,
                v.tangent[2] as f64,
            ];
            assert!(dot(t, p).abs() < 1e-5);
        }
        assert_eq!(m.indices.len(), 16 * 8 * 6);
    }

    #[test]
    fn projection_maps_target_to_centre() {
        let s = Scene::default();
        let c = transform(&s.view_proj(1.0), [0.0, 0.0, 0.0, 1.0]);
        assert!((c[0] / c[3]).abs() < 1e-12 && (c[1] / c[3]).abs() < 1e-12);
        let z = c[2] / c[3];
        assert!(z > 0.0 && z < 1.0);
    }

    #[test]
    fn inverse_is_inverse() {
        let m = mat_mul(
            &look_at([1.0, 2.0, 3.0], [0.0; 3], [0.0, 1.0, 0.0]),
            &perspective(1.0, 1.5, 0.1, 10.0),
        );
        let i = invert(&m).unwrap();
        let p = mat_mul(&m, &i);
        for c in 0..4 {
            for r in 0..4 {
                assert!((p[c][r] - IDENTITY[c][r]).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn vertex_bytes_follow_the_attribute_list() {
        let mut at = 0;
        for (a, offset) in matgraph_graph::ir::VERTEX_ATTRIBUTES
            .iter()
            .zip(Vertex::OFFSETS)
        {
            assert_eq!(offset, at, "{}", a.name);
            at += u64::from(a.width) * 4;
        }
        assert_eq!(at, Vertex::STRIDE);
    }

    #[test]
    fn uniform_sizes_match_the_shader_interface() {
        let s = Scene::default();
        assert_eq!(s.scene_uniform(1.0).len(), 208);
        assert_eq!(s.object_uniform().len(), 128);
        assert_eq!(uniform_offsets(SCENE_UNIFORM).1, 208);
    }
}
