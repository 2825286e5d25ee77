//! The matgraph CPU reference: the preview scene ([`scene`]), texel data with CPU sampling
//! ([`texture`]), the reference renderer and probes (this module), and the document's graph unit
//! tests run on them ([`unit`](mod@unit)).
//!
//! Kept apart from `matgraph-graph` because `matgraph-codegen`, which users' crates add as a
//! build-dependency, never needs it: it depends on `matgraph-graph` only, and this crate is not in
//! its dependency graph (`codegen/src/build.rs`, `codegen_pulls_in_no_gpu_or_ui_crates`).
//! `matgraph-graph` keeps the evaluator ([`matgraph_graph::eval`]: constant folding uses it),
//! whose texture samples and inputs come through its [`Env`] trait, implemented here.
//!
//! The reference renderer: the preview scene drawn by evaluating the material's IR in f64
//! (or with any precision emulated) per pixel.
//!
//! It rasterises the same meshes with the same camera as the GPU preview (pixel centres,
//! counter-clockwise front faces, back-face culling, a depth test), interpolates vertex data
//! perspective-correctly, shades 2x2 quads in lockstep so that derivatives and texture levels
//! behave as on a GPU, blends over the background, and encodes sRGB. It supplies only the IR's
//! raw values (`ir::Raw`: the varyings, as `vs_main` computes them, and the scene's uniforms);
//! every derived input (spaces, view and light directions) is IR, lowered once by the builder.

pub mod scene;
pub mod texture;
pub mod unit;

use crate::scene::{Mesh, Scene, Vec3, transform};
use crate::texture::{CubeData, TextureData, linear_to_srgb};
use matgraph_graph::eval::{self, Emulation, Env, Lod, Value};
use matgraph_graph::ir::{Handle, Raw};
use matgraph_graph::{Blend, Material, PropertyType};

/// What a texture property samples.
#[derive(Clone, Debug)]
pub enum Texture {
    Flat(TextureData),
    Cube(CubeData),
}

impl Texture {
    /// The property's default texture (a cube property without a file gets the generated sky,
    /// as in the preview, unless its default is named).
    pub fn default_for(p: &matgraph_graph::PropertyDecl) -> Option<Texture> {
        match p.ty {
            PropertyType::Texture2d => {
                let mut t =
                    TextureData::default_named(p.texture_default.as_deref().unwrap_or("white"));
                t.srgb = p.srgb;
                Some(Texture::Flat(t))
            }
            PropertyType::TextureCube => Some(Texture::Cube(CubeData::sky(64))),
            _ => None,
        }
    }
}

/// A linear RGBA image, row-major from the top-left pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[f64; 4]>,
    /// Per pixel: a front-facing triangle covers its centre (discarded fragments included).
    pub covered: Vec<bool>,
    /// Per pixel: a fragment survived the alpha clip and was written.
    pub drawn: Vec<bool>,
}

impl Image {
    /// 8-bit sRGB RGBA, as an `Rgba8UnormSrgb` render target stores it.
    pub fn to_srgb8(&self) -> Vec<u8> {
        let q = |x: f64| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
        self.pixels
            .iter()
            .flat_map(|p| {
                [
                    q(linear_to_srgb(p[0])),
                    q(linear_to_srgb(p[1])),
                    q(linear_to_srgb(p[2])),
                    q(p[3]),
                ]
            })
            .collect()
    }
}

/// Everything a reference render needs besides the material.
pub struct Setup<'a> {
    pub scene: &'a Scene,
    pub mesh: &'a Mesh,
    pub width: u32,
    pub height: u32,
    /// Per property (indexed like `Material::properties`); `None` takes the default.
    pub values: &'a [Option<Vec<f64>>],
    /// Per property; `None` takes [`Texture::default_for`].
    pub textures: &'a [Option<Texture>],
    pub emulation: Emulation,
}

/// Per-vertex data after the vertex stage, as the varyings carry it: one value per
/// [`Raw::VARYINGS`], interpolated alike.
#[derive(Copy, Clone, Debug)]
struct Raws([Value; 9]);

impl Raws {
    fn slot(r: Raw) -> usize {
        Raw::VARYINGS
            .iter()
            .position(|v| *v == r)
            .expect("a varying")
    }

    fn get(&self, r: Raw) -> Value {
        self.0[Raws::slot(r)]
    }

    fn get3(&self, r: Raw) -> Vec3 {
        xyz4(self.get(r))
    }

    fn set(&mut self, r: Raw, v: &[f64]) {
        self.0[Raws::slot(r)] = Value::from_slice(v);
    }

    /// What the vertex stage passes on for one vertex, from its attributes (the object-space
    /// position and normal possibly displaced by `vertex_output`), as `vs_main`'s tail does.
    fn of_vertex(
        scene: &Scene,
        obj: [Vec3; 2],
        tangent: [f64; 4],
        uv: [[f64; 2]; 2],
        color: [f64; 4],
    ) -> Raws {
        let [p, n] = obj;
        let nm = scene.normal_matrix();
        let t = [tangent[0], tangent[1], tangent[2]];
        let wt = transform(&scene.model, [t[0], t[1], t[2], 0.0]);
        let mut r = Raws([Value::splat(0, 0.0); 9]);
        r.set(
            Raw::WorldPos,
            &xyz(transform(&scene.model, [p[0], p[1], p[2], 1.0])),
        );
        r.set(
            Raw::WorldNormal,
            &xyz(transform(&nm, [n[0], n[1], n[2], 0.0])),
        );
        r.set(Raw::WorldTangent, &[wt[0], wt[1], wt[2], tangent[3]]);
        r.set(Raw::ObjPos, &p);
        r.set(Raw::ObjNormal, &n);
        r.set(Raw::ObjTangent, &t);
        r.set(Raw::Uv0, &uv[0]);
        r.set(Raw::Uv1, &uv[1]);
        r.set(Raw::Color, &color);
        r
    }

    fn lerp3(v: [&Raws; 3], b: [f64; 3]) -> Raws {
        let mut out = *v[0];
        for (k, slot) in out.0.iter_mut().enumerate() {
            let vals = v.map(|r| r.0[k]);
            let mixed: Vec<f64> = (0..vals[0].len())
                .map(|i| (0..3).map(|j| b[j] * vals[j].as_slice()[i]).sum())
                .collect();
            *slot = Value::from_slice(&mixed);
        }
        out
    }
}

fn xyz(v: [f64; 4]) -> Vec3 {
    [v[0], v[1], v[2]]
}

/// A column-major matrix's columns (the first `n` rows of the first `n`), concatenated: the
/// row-major elements of the Cg matrix that WGSL reads as that matrix.
fn columns(m: &scene::Mat4, n: usize) -> Vec<f64> {
    m.iter().take(n).flat_map(|c| c[..n].to_vec()).collect()
}

/// One point's environment: interpolated data, scene, properties and textures.
struct Point<'a> {
    raws: Raws,
    setup: &'a Setup<'a>,
    material: &'a Material,
    textures: &'a [Option<Texture>],
    /// The scene values as the IR reads them ([`Raw::View`], [`Raw::NormalMatrix`], ...).
    view: Value,
    normal_matrix: Value,
    /// The vertex-evaluated terms (`Op::Interpolated`) and their values here, interpolated from
    /// the triangle's vertices; empty in the vertex stage and at a probe point, where a term is
    /// evaluated in place.
    terms: &'a [Handle],
    term_values: Vec<Value>,
}

fn xyz4(v: Value) -> Vec3 {
    let s = v.as_slice();
    [s[0], s[1], s[2]]
}

impl Env for Point<'_> {
    fn input(&self, raw: Raw) -> Value {
        let scene = self.setup.scene;
        match raw {
            Raw::Time => Value::from_slice(&[scene.time]),
            Raw::LightPos => Value::from_slice(&scene.light_pos()),
            Raw::LightColor => Value::from_slice(&scene.light_color),
            Raw::Ambient => Value::from_slice(&scene.ambient),
            Raw::CameraPos => Value::from_slice(&scene.eye),
            Raw::View => self.view,
            Raw::NormalMatrix => self.normal_matrix,
            varying => self.raws.get(varying),
        }
    }

    fn property(&self, index: u32) -> Value {
        let i = index as usize;
        let p = &self.material.properties()[i];
        let v = self
            .setup
            .values
            .get(i)
            .cloned()
            .flatten()
            .unwrap_or_else(|| p.default.clone());
        Value::from_slice(&v)
    }

    fn interpolated(&self, term: Handle) -> Option<Value> {
        let k = self.terms.iter().position(|t| *t == term)?;
        self.term_values.get(k).copied()
    }

    fn sample(&self, texture: u32, coord: &Value, lod: Lod) -> Value {
        let c = coord.as_slice();
        match &self.textures[texture as usize] {
            Some(Texture::Flat(t)) => {
                let level = match lod {
                    Lod::Level(l) => l,
                    Lod::Derivatives { dx, dy } => t.lod_for(
                        [dx.as_slice()[0], dx.as_slice()[1]],
                        [dy.as_slice()[0], dy.as_slice()[1]],
                    ),
                };
                Value::from_slice(&t.sample_lod(c[0], c[1], level))
            }
            Some(Texture::Cube(cube)) => {
                let dir = [c[0], c[1], c[2]];
                let level = match lod {
                    Lod::Level(l) => l,
                    Lod::Derivatives { dx, dy } => cube.lod_for(dir, dx, dy),
                };
                Value::from_slice(&cube.sample(dir, level))
            }
            None => Value::from_slice(&[0.0, 0.0, 0.0, 1.0]),
        }
    }
}

/// Renders the preview scene with the CPU reference evaluator.
pub fn render(material: &Material, setup: &Setup) -> Image {
    // The strict mode's fixed quantisation is IR: quantised once here, not per quad.
    let quantized;
    let material = if setup.emulation.quantize_fixed {
        quantized = material.with_fixed_quantized();
        &quantized
    } else {
        material
    };
    let textures: Vec<Option<Texture>> = material
        .properties()
        .iter()
        .enumerate()
        .map(|(i, p)| {
            setup
                .textures
                .get(i)
                .cloned()
                .flatten()
                .or_else(|| Texture::default_for(p))
        })
        .collect();
    let scene = setup.scene;
    let view = Value::from_slice(&columns(&scene.view(), 4));
    let normal_matrix = Value::from_slice(&columns(&scene.normal_matrix(), 3));
    // The fragment stage reads vertex-evaluated terms interpolated; the vertex stage computes
    // them at each vertex from the displaced data, as `vs_main` does.
    let surface = material.roots().surface;
    let flive = material
        .module()
        .reachable_per_fragment(surface.iter().flat_map(|s| [s.color, s.alpha]));
    let terms = material.module().vertex_terms(&flive);
    let term_args: Vec<Handle> = terms
        .iter()
        .flat_map(|t| material.module().expr(*t).op.args())
        .collect();
    let tlive = material.module().reachable(term_args.iter().copied());
    let point = |raws: Raws| Point {
        raws,
        setup,
        material,
        textures: &textures,
        view,
        normal_matrix,
        terms: &[],
        term_values: Vec::new(),
    };

    // Vertex stage.
    let vroots: Vec<_> = material
        .roots()
        .vertex_position
        .iter()
        .chain(material.roots().vertex_normal.iter())
        .copied()
        .collect();
    let vlive = material.module().reachable(vroots.iter().copied());
    let verts: Vec<(Raws, [f64; 4], Vec<Value>)> = setup
        .mesh
        .vertices
        .iter()
        .map(|v| {
            let f = |a: &[f32]| a.iter().map(|x| *x as f64).collect::<Vec<f64>>();
            let (p, n, t) = (f(&v.position), f(&v.normal), f(&v.tangent));
            let uv = [v.uv0.map(f64::from), v.uv1.map(f64::from)];
            let color = v.color.map(f64::from);
            let tangent = [t[0], t[1], t[2], t[3]];
            let attr = Raws::of_vertex(
                scene,
                [[p[0], p[1], p[2]], [n[0], n[1], n[2]]],
                tangent,
                uv,
                color,
            );
            let mut out = attr;
            if !vroots.is_empty() {
                let env = point(attr);
                let values = eval::evaluate_quad(
                    material.module(),
                    [&env; 4],
                    setup.emulation,
                    Some(&vlive),
                    true,
                );
                let pos = material
                    .roots()
                    .vertex_position
                    .map_or(attr.get3(Raw::ObjPos), |h| xyz4(values[h.index()][0]));
                let normal = material
                    .roots()
                    .vertex_normal
                    .map_or(attr.get3(Raw::ObjNormal), |h| xyz4(values[h.index()][0]));
                out = Raws::of_vertex(scene, [pos, normal], tangent, uv, color);
            }
            let wp = out.get3(Raw::WorldPos);
            let clip = transform(
                &scene.view_proj(setup.width as f64 / setup.height as f64),
                [wp[0], wp[1], wp[2], 1.0],
            );
            let term_values = if terms.is_empty() {
                Vec::new()
            } else {
                let env = point(out);
                let values = eval::evaluate_quad(
                    material.module(),
                    [&env; 4],
                    setup.emulation,
                    Some(&tlive),
                    true,
                );
                // The varyings are f32, whatever the term's precision.
                let f32s = Emulation {
                    float: eval::Round::F32,
                    ..Emulation::EXACT
                };
                term_args
                    .iter()
                    .map(|a| f32s.round(material.module().ty(*a), values[a.index()][0]))
                    .collect()
            };
            (out, clip, term_values)
        })
        .collect();

    // Rasterise: nearest front-facing triangle per pixel centre.
    let (w, h) = (setup.width as usize, setup.height as usize);
    let mut depth = vec![f64::INFINITY; w * h];
    let mut tri_of = vec![u32::MAX; w * h];
    let ndc = |c: [f64; 4]| [c[0] / c[3], c[1] / c[3], c[2] / c[3]];
    let tris: Vec<[u32; 3]> = setup
        .mesh
        .indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    let edge = |a: [f64; 3], b: [f64; 3], p: [f64; 2]| {
        (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
    };
    let pixel_ndc = |x: usize, y: usize| {
        [
            (x as f64 + 0.5) / w as f64 * 2.0 - 1.0,
            1.0 - (y as f64 + 0.5) / h as f64 * 2.0,
        ]
    };
    for (ti, t) in tris.iter().enumerate() {
        let c = t.map(|i| verts[i as usize].1);
        if c.iter().any(|c| c[3] <= 1e-6) {
            continue;
        }
        let p = c.map(ndc);
        let area = edge(p[0], p[1], [p[2][0], p[2][1]]);
        if area <= 0.0 {
            continue; // back face (clockwise in NDC)
        }
        let to_px = |x: f64, size: usize| ((x + 1.0) / 2.0 * size as f64).floor();
        let xs = p.map(|q| to_px(q[0], w));
        let ys = p.map(|q| to_px(-q[1], h));
        let x0 = xs.iter().cloned().fold(f64::INFINITY, f64::min).max(0.0) as usize;
        let x1 = (xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max) + 1.0)
            .min(w as f64 - 1.0)
            .max(0.0) as usize;
        let y0 = ys.iter().cloned().fold(f64::INFINITY, f64::min).max(0.0) as usize;
        let y1 = (ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max) + 1.0)
            .min(h as f64 - 1.0)
            .max(0.0) as usize;
        for y in y0..=y1 {
            for x in x0..=x1 {
                let q = pixel_ndc(x, y);
                let b = [
                    edge(p[1], p[2], q) / area,
                    edge(p[2], p[0], q) / area,
                    edge(p[0], p[1], q) / area,
                ];
                if b.iter().any(|v| *v < 0.0) {
                    continue;
                }
                let z = b[0] * p[0][2] + b[1] * p[1][2] + b[2] * p[2][2];
                if !(0.0..=1.0).contains(&z) || z >= depth[y * w + x] {
                    continue;
                }
                depth[y * w + x] = z;
                tri_of[y * w + x] = ti as u32;
            }
        }
    }

    // Shade 2x2 quads: every triangle that covers a pixel of the quad shades the whole quad
    // (uncovered lanes are helper lanes extrapolated on its plane), as a GPU does.
    let bg = scene.background;
    let mut pixels = vec![bg; w * h];
    let mut drawn = vec![false; w * h];
    for qy in (0..h).step_by(2) {
        for qx in (0..w).step_by(2) {
            let lanes = [(qx, qy), (qx + 1, qy), (qx, qy + 1), (qx + 1, qy + 1)];
            let mut done: Vec<u32> = Vec::new();
            for &(x, y) in &lanes {
                if x >= w || y >= h {
                    continue;
                }
                let ti = tri_of[y * w + x];
                if ti == u32::MAX || done.contains(&ti) {
                    continue;
                }
                done.push(ti);
                let t = tris[ti as usize];
                let c = t.map(|i| verts[i as usize].1);
                let p = c.map(ndc);
                let area = edge(p[0], p[1], [p[2][0], p[2][1]]);
                let envs: Vec<Point> = lanes
                    .iter()
                    .map(|&(lx, ly)| {
                        let q = pixel_ndc(lx, ly);
                        let b = [
                            edge(p[1], p[2], q) / area,
                            edge(p[2], p[0], q) / area,
                            edge(p[0], p[1], q) / area,
                        ];
                        // Perspective-correct weights.
                        let bw = [b[0] / c[0][3], b[1] / c[1][3], b[2] / c[2][3]];
                        let s = bw[0] + bw[1] + bw[2];
                        let bp = bw.map(|v| v / s);
                        let mut env = point(Raws::lerp3(t.map(|i| &verts[i as usize].0), bp));
                        env.terms = &terms;
                        env.term_values = (0..terms.len())
                            .map(|k| {
                                let at = t.map(|i| verts[i as usize].2[k].as_slice());
                                let v: Vec<f64> = (0..at[0].len())
                                    .map(|c| bp[0] * at[0][c] + bp[1] * at[1][c] + bp[2] * at[2][c])
                                    .collect();
                                Value::from_slice(&v)
                            })
                            .collect();
                        env
                    })
                    .collect();
                let Some(s) = surface else {
                    for (k, &(lx, ly)) in lanes.iter().enumerate() {
                        if lx < w && ly < h && tri_of[ly * w + lx] == ti {
                            let _ = k;
                            pixels[ly * w + lx] = [0.5, 0.5, 0.5, 1.0];
                            drawn[ly * w + lx] = true;
                        }
                    }
                    continue;
                };
                let values = eval::evaluate_quad(
                    material.module(),
                    [&envs[0], &envs[1], &envs[2], &envs[3]],
                    setup.emulation,
                    Some(&flive),
                    false,
                );
                for (k, &(lx, ly)) in lanes.iter().enumerate() {
                    if lx >= w || ly >= h || tri_of[ly * w + lx] != ti {
                        continue;
                    }
                    let color = values[s.color.index()][k];
                    let alpha = values[s.alpha.index()][k].as_slice()[0];
                    if s.alpha_clip
                        .is_some_and(|clip| (alpha as f32) < clip as f32)
                    {
                        continue;
                    }
                    let c = color.as_slice();
                    let src = [c[0], c[1], c[2], alpha].map(|x| x.clamp(0.0, 1.0));
                    let dst = pixels[ly * w + lx];
                    drawn[ly * w + lx] = true;
                    pixels[ly * w + lx] = match s.blend {
                        Blend::Opaque => src,
                        Blend::Alpha => std::array::from_fn(|i| {
                            if i < 3 {
                                src[i] * src[3] + dst[i] * (1.0 - src[3])
                            } else {
                                src[3] + dst[3] * (1.0 - src[3])
                            }
                        }),
                        Blend::Additive => std::array::from_fn(|i| (src[i] + dst[i]).min(1.0)),
                    };
                }
            }
        }
    }
    Image {
        width: setup.width,
        height: setup.height,
        pixels,
        covered: tri_of.iter().map(|t| *t != u32::MAX).collect(),
        drawn,
    }
}

/// One shading point with every input given directly: what a graph unit test sets.
///
/// Directions are world space; the object transform is the identity, so object-space inputs
/// equal world-space ones. The camera sits one unit along `view_dir` from `position` and the
/// light is directional, so `view_dir` and `light_dir` arrive exactly as given.
#[derive(Clone, Debug, PartialEq)]
pub struct Probe {
    pub position: Vec3,
    pub normal: Vec3,
    /// xyz: tangent, w: handedness.
    pub tangent: [f64; 4],
    pub view_dir: Vec3,
    pub light_dir: Vec3,
    pub light_color: Vec3,
    pub ambient: Vec3,
    pub uv0: [f64; 2],
    pub uv1: [f64; 2],
    pub color: [f64; 4],
    pub time: f64,
    /// Property values by name; others take their defaults.
    pub properties: Vec<(String, Vec<f64>)>,
}

impl Default for Probe {
    fn default() -> Self {
        Probe {
            position: [0.0; 3],
            normal: [0.0, 0.0, 1.0],
            tangent: [1.0, 0.0, 0.0, 1.0],
            view_dir: [0.0, 0.0, 1.0],
            light_dir: [0.0, 0.0, 1.0],
            light_color: [1.0, 1.0, 1.0],
            ambient: [0.0, 0.0, 0.0],
            uv0: [0.5, 0.5],
            uv1: [0.5, 0.5],
            color: [1.0, 1.0, 1.0, 1.0],
            time: 0.0,
            properties: Vec::new(),
        }
    }
}

impl Probe {
    /// The scene that produces this probe's view and light directions at `position`.
    pub fn scene(&self) -> Scene {
        let v = scene::normalize(self.view_dir);
        Scene {
            eye: [
                self.position[0] + v[0],
                self.position[1] + v[1],
                self.position[2] + v[2],
            ],
            target: self.position,
            light: scene::Light::Directional {
                towards: scene::normalize(self.light_dir),
            },
            light_color: self.light_color,
            ambient: self.ambient,
            time: self.time,
            ..Scene::default()
        }
    }

    /// Property values in the material's order (`None`: default), or the unknown name.
    pub fn values(&self, material: &Material) -> Result<Vec<Option<Vec<f64>>>, String> {
        let mut values = vec![None; material.properties().len()];
        for (name, v) in &self.properties {
            let i = material
                .properties()
                .iter()
                .position(|p| &p.name == name)
                .ok_or_else(|| format!("the material has no property `{name}`"))?;
            let want = material.properties()[i].value_type().components();
            let v = if v.len() == 1 && want > 1 {
                vec![v[0]; want]
            } else {
                v.clone()
            };
            if v.len() != want {
                return Err(format!(
                    "property `{name}` takes {want} numbers, the probe gives {}",
                    v.len()
                ));
            }
            values[i] = Some(v);
        }
        Ok(values)
    }
}

/// The values of every expression at one probe point (derivatives are 0 at a single point;
/// textures sample level 0).
pub fn probe_values(
    material: &Material,
    probe: &Probe,
    textures: &[Option<Texture>],
    emulation: Emulation,
) -> Result<Vec<Value>, String> {
    let scene = probe.scene();
    let values = probe.values(material)?;
    let textures: Vec<Option<Texture>> = material
        .properties()
        .iter()
        .enumerate()
        .map(|(i, p)| {
            textures
                .get(i)
                .cloned()
                .flatten()
                .or_else(|| Texture::default_for(p))
        })
        .collect();
    let mesh = Mesh::default();
    let setup = Setup {
        scene: &scene,
        mesh: &mesh,
        width: 1,
        height: 1,
        values: &values,
        textures: &[],
        emulation,
    };
    // The object transform is the identity: object space is world space.
    let t = probe.tangent;
    let obj = [probe.position, probe.normal];
    let raws = Raws::of_vertex(&scene, obj, t, [probe.uv0, probe.uv1], probe.color);
    let env = Point {
        raws,
        setup: &setup,
        material,
        textures: &textures,
        view: Value::from_slice(&columns(&scene.view(), 4)),
        normal_matrix: Value::from_slice(&columns(&scene.normal_matrix(), 3)),
        terms: &[],
        term_values: Vec::new(),
    };
    Ok(eval::evaluate(material.module(), &env, emulation, None))
}

/// The surface colour (rgb) and alpha at a probe point, before blending.
pub fn probe_color(
    material: &Material,
    probe: &Probe,
    emulation: Emulation,
) -> Result<[f64; 4], String> {
    probe_color_with(material, probe, &[], emulation)
}

/// [`probe_color`] with texture data per property (`None`: [`Texture::default_for`]).
pub fn probe_color_with(
    material: &Material,
    probe: &Probe,
    textures: &[Option<Texture>],
    emulation: Emulation,
) -> Result<[f64; 4], String> {
    let values = probe_values(material, probe, textures, emulation)?;
    let Some(s) = material.roots().surface else {
        return Ok([0.5, 0.5, 0.5, 1.0]);
    };
    let c = values[s.color.index()];
    let c = c.as_slice();
    Ok([c[0], c[1], c[2], values[s.alpha.index()].as_slice()[0]])
}

/// The value of `node`'s output `port` (default output when None) at a probe point.
pub fn probe_node(
    material: &Material,
    node: &str,
    port: Option<&str>,
    probe: &Probe,
    emulation: Emulation,
) -> Result<Vec<f64>, String> {
    probe_node_with(material, node, port, probe, &[], emulation)
}

/// [`probe_node`] with texture data per property (`None`: [`Texture::default_for`]).
pub fn probe_node_with(
    material: &Material,
    node: &str,
    port: Option<&str>,
    probe: &Probe,
    textures: &[Option<Texture>],
    emulation: Emulation,
) -> Result<Vec<f64>, String> {
    let h = material.output(node, port).ok_or_else(|| match port {
        Some(p) => {
            format!("node `{node}` has no live output `{p}` (is it dead, or an output node?)")
        }
        None => format!("node `{node}` has no live output (is it dead, or an output node?)"),
    })?;
    let values = probe_values(material, probe, textures, emulation)?;
    Ok(values[h.index()].as_slice().to_vec())
}
