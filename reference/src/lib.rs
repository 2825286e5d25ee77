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

/// Renders the preview scene with the CPU reference evaluator, in a GPU's order: the vertex
/// stage, rasterisation (which triangle each pixel centre sees), then shading in 2x2 quads.
pub fn render(material: &Material, setup: &Setup) -> Image {
    // The strict mode's fixed quantisation is IR: quantised once here, not per quad.
    let quantized;
    let material = if setup.emulation.quantize_fixed {
        quantized = material.with_fixed_quantized();
        &quantized
    } else {
        material
    };
    let frame = Frame::new(material, setup);
    let vertices = frame.vertex_stage();
    let triangles: Vec<Triangle> = setup
        .mesh
        .indices
        .chunks_exact(3)
        .map(|t| Triangle::new([t[0], t[1], t[2]], &vertices))
        .collect();
    let coverage = rasterise(&triangles, setup.width as usize, setup.height as usize);
    frame.shade_quads(&Raster {
        vertices,
        triangles,
        coverage,
    })
}

/// What the phases of one render share: the material as evaluated (quantised in the strict
/// mode), the setup, each property's texture, the scene matrices as the IR reads them, and
/// which expressions the fragment stage and the vertex-evaluated terms need.
struct Frame<'a> {
    material: &'a Material,
    setup: &'a Setup<'a>,
    /// Per property: the setup's texture, else the property's default.
    textures: Vec<Option<Texture>>,
    /// [`Raw::View`] and [`Raw::NormalMatrix`] as the IR reads them.
    view: Value,
    normal_matrix: Value,
    /// What the surface's colour and alpha reach per fragment (not through a vertex-evaluated
    /// term).
    fragment_live: Vec<bool>,
    /// The vertex-evaluated terms the fragment stage reads, their arguments (computed per
    /// vertex, then interpolated), and what those arguments reach.
    terms: Vec<Handle>,
    term_args: Vec<Handle>,
    term_live: Vec<bool>,
}

/// One vertex as the vertex stage passes it on.
struct VertexOut {
    raws: Raws,
    clip: [f64; 4],
    /// The vertex-evaluated terms' arguments here, one per term.
    terms: Vec<Value>,
}

/// A mesh vertex's attributes in f64, as `vs_main` receives them.
struct Attributes {
    position: Vec3,
    normal: Vec3,
    tangent: [f64; 4],
    uv: [[f64; 2]; 2],
    color: [f64; 4],
}

impl Attributes {
    fn of(v: &scene::Vertex) -> Attributes {
        let f = |a: &[f32]| a.iter().map(|x| *x as f64).collect::<Vec<f64>>();
        let (p, n, t) = (f(&v.position), f(&v.normal), f(&v.tangent));
        Attributes {
            position: [p[0], p[1], p[2]],
            normal: [n[0], n[1], n[2]],
            tangent: [t[0], t[1], t[2], t[3]],
            uv: [v.uv0.map(f64::from), v.uv1.map(f64::from)],
            color: v.color.map(f64::from),
        }
    }

    /// The varyings with the position and normal given (the mesh's own, or displaced).
    fn raws(&self, scene: &Scene, position: Vec3, normal: Vec3) -> Raws {
        Raws::of_vertex(scene, [position, normal], self.tangent, self.uv, self.color)
    }
}

impl<'a> Frame<'a> {
    fn new(material: &'a Material, setup: &'a Setup<'a>) -> Frame<'a> {
        let textures = material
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
        // The fragment stage reads vertex-evaluated terms interpolated; the vertex stage
        // computes them at each vertex from the displaced data, as `vs_main` does.
        let module = material.module();
        let fragment_live = module.reachable_per_fragment(
            material
                .roots()
                .surface
                .iter()
                .flat_map(|s| [s.color, s.alpha]),
        );
        let terms = module.vertex_terms(&fragment_live);
        let term_args: Vec<Handle> = terms
            .iter()
            .flat_map(|t| module.expr(*t).op.args())
            .collect();
        let term_live = module.reachable(term_args.iter().copied());
        Frame {
            material,
            setup,
            textures,
            view: Value::from_slice(&columns(&setup.scene.view(), 4)),
            normal_matrix: Value::from_slice(&columns(&setup.scene.normal_matrix(), 3)),
            fragment_live,
            terms,
            term_args,
            term_live,
        }
    }

    /// An environment with these varyings and no interpolated terms (a term is evaluated in
    /// place).
    fn point(&self, raws: Raws) -> Point<'_> {
        Point {
            raws,
            setup: self.setup,
            material: self.material,
            textures: &self.textures,
            view: self.view,
            normal_matrix: self.normal_matrix,
            terms: &[],
            term_values: Vec::new(),
        }
    }

    /// Evaluates `live` at one vertex. The evaluator works on quads; the vertex stage has no
    /// neighbours, so all four lanes are this vertex.
    fn evaluate_vertex(&self, raws: Raws, live: &[bool]) -> Vec<[Value; 4]> {
        let env = self.point(raws);
        eval::evaluate_quad(
            self.material.module(),
            [&env; 4],
            self.setup.emulation,
            Some(live),
            true,
        )
    }

    /// The vertex stage, as `vs_main`: each mesh vertex displaced by the material's vertex
    /// outputs (if it has any), moved to clip space, and its vertex-evaluated terms computed
    /// from the displaced data.
    fn vertex_stage(&self) -> Vec<VertexOut> {
        let scene = self.setup.scene;
        let roots = self.material.roots();
        let outputs: Vec<Handle> = roots
            .vertex_position
            .iter()
            .chain(roots.vertex_normal.iter())
            .copied()
            .collect();
        let live = self.material.module().reachable(outputs.iter().copied());
        let aspect = self.setup.width as f64 / self.setup.height as f64;
        let view_proj = scene.view_proj(aspect);
        self.setup
            .mesh
            .vertices
            .iter()
            .map(|v| {
                let a = Attributes::of(v);
                let mut raws = a.raws(scene, a.position, a.normal);
                if !outputs.is_empty() {
                    let values = self.evaluate_vertex(raws, &live);
                    // An output the material lacks keeps the mesh's own value.
                    let output = |root: Option<Handle>, own: Vec3| {
                        root.map_or(own, |h| xyz4(values[h.index()][0]))
                    };
                    let position = output(roots.vertex_position, raws.get3(Raw::ObjPos));
                    let normal = output(roots.vertex_normal, raws.get3(Raw::ObjNormal));
                    raws = a.raws(scene, position, normal);
                }
                let wp = raws.get3(Raw::WorldPos);
                VertexOut {
                    raws,
                    clip: transform(&view_proj, [wp[0], wp[1], wp[2], 1.0]),
                    terms: self.vertex_terms(raws),
                }
            })
            .collect()
    }

    /// The vertex-evaluated terms' arguments at one vertex, rounded to f32 whatever the
    /// term's precision: the varyings that carry them to the fragment stage are f32.
    fn vertex_terms(&self, raws: Raws) -> Vec<Value> {
        if self.terms.is_empty() {
            return Vec::new();
        }
        let values = self.evaluate_vertex(raws, &self.term_live);
        let f32s = Emulation {
            float: eval::Round::F32,
            ..Emulation::EXACT
        };
        let module = self.material.module();
        self.term_args
            .iter()
            .map(|a| f32s.round(module.ty(*a), values[a.index()][0]))
            .collect()
    }

    /// Shades the covered pixels in 2x2 quads over the background. Every triangle that covers
    /// a pixel of a quad shades the whole quad once, as a GPU does: its lanes outside the
    /// triangle are helper lanes, which only feed the derivatives (and so texture levels).
    fn shade_quads(&self, raster: &Raster) -> Image {
        let Coverage { width, height, .. } = raster.coverage;
        let mut target = Target {
            width,
            pixels: vec![self.setup.scene.background; width * height],
            drawn: vec![false; width * height],
        };
        for qy in (0..height).step_by(2) {
            for qx in (0..width).step_by(2) {
                let quad = [(qx, qy), (qx + 1, qy), (qx, qy + 1), (qx + 1, qy + 1)];
                let mut shaded: Vec<usize> = Vec::new();
                for &lane in &quad {
                    let Some(t) = raster.coverage.at(lane) else {
                        continue;
                    };
                    if !shaded.contains(&t) {
                        shaded.push(t);
                        self.shade_quad(raster, t, &quad, &mut target);
                    }
                }
            }
        }
        Image {
            width: self.setup.width,
            height: self.setup.height,
            pixels: target.pixels,
            covered: raster
                .coverage
                .nearest
                .iter()
                .map(Option::is_some)
                .collect(),
            drawn: target.drawn,
        }
    }

    /// Shades triangle `t` on one quad and writes the lanes whose pixel sees it: alpha clip,
    /// then the surface's blend over what is there.
    fn shade_quad(&self, raster: &Raster, t: usize, quad: &[(usize, usize); 4], out: &mut Target) {
        let written = quad
            .iter()
            .enumerate()
            .filter(|(_, lane)| raster.coverage.at(**lane) == Some(t));
        let Some(s) = self.material.roots().surface else {
            for (_, &lane) in written {
                out.write(lane, matgraph_graph::NO_SURFACE_COLOR);
            }
            return;
        };
        let (w, h) = (raster.coverage.width, raster.coverage.height);
        let triangle = &raster.triangles[t];
        let points: Vec<Point> = quad
            .iter()
            .map(|&(x, y)| self.fragment(&raster.vertices, triangle, pixel_ndc(x, y, w, h)))
            .collect();
        let values = eval::evaluate_quad(
            self.material.module(),
            [&points[0], &points[1], &points[2], &points[3]],
            self.setup.emulation,
            Some(&self.fragment_live),
            false,
        );
        for (k, &lane) in written {
            let color = values[s.color.index()][k];
            let alpha = values[s.alpha.index()][k].as_slice()[0];
            if s.clips(alpha) {
                continue;
            }
            let c = color.as_slice();
            let src = [c[0], c[1], c[2], alpha].map(|x| x.clamp(0.0, 1.0));
            out.write(lane, blend(s.blend, src, out.at(lane)));
        }
    }

    /// One lane's environment: the triangle's vertex data interpolated perspective-correctly
    /// at a point of its plane (NDC). A helper lane's point lies outside the triangle, where
    /// the same weights extrapolate.
    fn fragment(&self, vertices: &[VertexOut], triangle: &Triangle, q: [f64; 2]) -> Point<'_> {
        let b = triangle.perspective_weights(q);
        let v = triangle.index.map(|i| &vertices[i as usize]);
        let mut env = self.point(Raws::lerp3(v.map(|v| &v.raws), b));
        env.terms = &self.terms;
        env.term_values = (0..self.terms.len())
            .map(|k| {
                let at = v.map(|v| v.terms[k].as_slice());
                let mixed: Vec<f64> = (0..at[0].len())
                    .map(|c| b[0] * at[0][c] + b[1] * at[1][c] + b[2] * at[2][c])
                    .collect();
                Value::from_slice(&mixed)
            })
            .collect();
        env
    }
}

/// A triangle as the rasteriser sees it.
struct Triangle {
    /// Its vertices (indices into the vertex stage's output).
    index: [u32; 3],
    clip: [[f64; 4]; 3],
    ndc: [[f64; 3]; 3],
    /// Twice its signed area in NDC: positive when counter-clockwise, that is front-facing.
    area: f64,
}

impl Triangle {
    fn new(index: [u32; 3], vertices: &[VertexOut]) -> Triangle {
        let clip = index.map(|i| vertices[i as usize].clip);
        let ndc = clip.map(|c| [c[0] / c[3], c[1] / c[3], c[2] / c[3]]);
        Triangle {
            index,
            clip,
            ndc,
            area: edge(ndc[0], ndc[1], [ndc[2][0], ndc[2][1]]),
        }
    }

    /// The screen-space barycentric weights of a point (all >= 0 inside the triangle).
    fn barycentric(&self, q: [f64; 2]) -> [f64; 3] {
        let p = self.ndc;
        [
            edge(p[1], p[2], q) / self.area,
            edge(p[2], p[0], q) / self.area,
            edge(p[0], p[1], q) / self.area,
        ]
    }

    /// The weights that interpolate vertex data at a point as a GPU does: the screen-space
    /// weights divided by each vertex's clip w and renormalised, which is linear in the
    /// triangle's own space, not the screen's.
    fn perspective_weights(&self, q: [f64; 2]) -> [f64; 3] {
        let (b, c) = (self.barycentric(q), self.clip);
        let bw = [b[0] / c[0][3], b[1] / c[1][3], b[2] / c[2][3]];
        let s = bw[0] + bw[1] + bw[2];
        bw.map(|v| v / s)
    }

    /// The pixels whose centres may lie inside: the NDC bounding box in pixels (one more on
    /// the right and bottom), clamped to the image; inclusive ranges, empty when off-screen.
    fn pixel_bounds(&self, w: usize, h: usize) -> [std::ops::RangeInclusive<usize>; 2] {
        let to_px = |x: f64, size: usize| ((x + 1.0) / 2.0 * size as f64).floor();
        let xs = self.ndc.map(|q| to_px(q[0], w));
        let ys = self.ndc.map(|q| to_px(-q[1], h));
        let lo = |v: [f64; 3]| v.iter().cloned().fold(f64::INFINITY, f64::min).max(0.0) as usize;
        let hi = |v: [f64; 3], size: usize| {
            (v.iter().cloned().fold(f64::NEG_INFINITY, f64::max) + 1.0)
                .min(size as f64 - 1.0)
                .max(0.0) as usize
        };
        [lo(xs)..=hi(xs, w), lo(ys)..=hi(ys, h)]
    }
}

/// Twice the signed area of (a, b, p) in the xy plane: positive when p is left of a -> b.
fn edge(a: [f64; 3], b: [f64; 3], p: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
}

/// Pixel (x, y)'s centre in NDC (y up, the top row first).
fn pixel_ndc(x: usize, y: usize, w: usize, h: usize) -> [f64; 2] {
    [
        (x as f64 + 0.5) / w as f64 * 2.0 - 1.0,
        1.0 - (y as f64 + 0.5) / h as f64 * 2.0,
    ]
}

/// Which triangle each pixel centre sees: the nearest front-facing one that covers it.
struct Coverage {
    width: usize,
    height: usize,
    nearest: Vec<Option<usize>>,
}

impl Coverage {
    /// The triangle pixel (x, y) sees; none outside the image.
    fn at(&self, (x, y): (usize, usize)) -> Option<usize> {
        if x < self.width && y < self.height {
            self.nearest[y * self.width + x]
        } else {
            None
        }
    }
}

/// The vertex stage's output, the triangles on screen, and which one each pixel sees.
struct Raster {
    vertices: Vec<VertexOut>,
    triangles: Vec<Triangle>,
    coverage: Coverage,
}

/// Rasterisation: for each pixel centre, the nearest front-facing triangle covering it (a
/// depth test on NDC z in [0, 1]; on a tie the earlier triangle stays, as with a less-than
/// depth test).
fn rasterise(triangles: &[Triangle], w: usize, h: usize) -> Coverage {
    let mut depth = vec![f64::INFINITY; w * h];
    let mut nearest = vec![None; w * h];
    for (t, tri) in triangles.iter().enumerate() {
        // A vertex at or behind the eye drops the triangle (there is no clipping).
        if tri.clip.iter().any(|c| c[3] <= 1e-6) {
            continue;
        }
        if tri.area <= 0.0 {
            continue; // back face (clockwise in NDC)
        }
        let [xs, ys] = tri.pixel_bounds(w, h);
        for y in ys {
            for x in xs.clone() {
                let b = tri.barycentric(pixel_ndc(x, y, w, h));
                if b.iter().any(|v| *v < 0.0) {
                    continue;
                }
                let p = tri.ndc;
                let z = b[0] * p[0][2] + b[1] * p[1][2] + b[2] * p[2][2];
                let i = y * w + x;
                if !(0.0..=1.0).contains(&z) || z >= depth[i] {
                    continue;
                }
                depth[i] = z;
                nearest[i] = Some(t);
            }
        }
    }
    Coverage {
        width: w,
        height: h,
        nearest,
    }
}

/// The colour target, and which of its pixels a fragment was written to.
struct Target {
    width: usize,
    pixels: Vec<[f64; 4]>,
    drawn: Vec<bool>,
}

impl Target {
    fn at(&self, (x, y): (usize, usize)) -> [f64; 4] {
        self.pixels[y * self.width + x]
    }

    fn write(&mut self, (x, y): (usize, usize), color: [f64; 4]) {
        self.pixels[y * self.width + x] = color;
        self.drawn[y * self.width + x] = true;
    }
}

/// A fragment's colour `src` (clamped to [0, 1]) blended over `dst` as the surface's blend
/// state says.
fn blend(mode: Blend, src: [f64; 4], dst: [f64; 4]) -> [f64; 4] {
    match mode {
        Blend::Opaque => src,
        Blend::Alpha => std::array::from_fn(|i| {
            if i < 3 {
                src[i] * src[3] + dst[i] * (1.0 - src[3])
            } else {
                src[3] + dst[3] * (1.0 - src[3])
            }
        }),
        Blend::Additive => std::array::from_fn(|i| (src[i] + dst[i]).min(1.0)),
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
        return Ok(matgraph_graph::NO_SURFACE_COLOR);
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
