//! Texel data shared by the GPU preview (which uploads it) and the CPU reference (which samples
//! it the way the GPU's sampler does): 8-bit RGBA levels with a CPU-built mip chain, default
//! textures, a generated sky cubemap, and bilinear / trilinear sampling with repeat addressing
//! (2D) or seamless across faces (cubes), with the level of detail a GPU derives from the
//! coordinate's screen-space derivatives.

/// One 2D image (or one cube face) with its mip chain; texels are 8-bit RGBA, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureData {
    pub width: u32,
    pub height: u32,
    /// Level 0 first; each level halves (rounding down, at least 1).
    pub levels: Vec<Vec<[u8; 4]>>,
    /// Texels are sRGB-encoded (decoded to linear before filtering, as an `*Srgb` format is).
    pub srgb: bool,
}

pub fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

pub fn linear_to_srgb(c: f64) -> f64 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.0031308 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

impl TextureData {
    /// A texture from level-0 texels; builds the mip chain (box filter in linear space).
    pub fn new(width: u32, height: u32, texels: Vec<[u8; 4]>, srgb: bool) -> TextureData {
        let mut t = TextureData {
            width,
            height,
            levels: vec![texels],
            srgb,
        };
        while let Some(next) = t.next_level() {
            t.levels.push(next);
        }
        t
    }

    /// One of the spec's default textures: white, black, gray or bump (a flat normal).
    pub fn default_named(name: &str) -> TextureData {
        let (texel, srgb) = match name {
            "black" => ([0, 0, 0, 255], true),
            "gray" => ([128, 128, 128, 255], true),
            "bump" => ([128, 128, 255, 128], false),
            _ => ([255, 255, 255, 255], true),
        };
        TextureData::new(1, 1, vec![texel], srgb)
    }

    pub fn level_size(&self, level: usize) -> (u32, u32) {
        ((self.width >> level).max(1), (self.height >> level).max(1))
    }

    fn decode(&self, t: [u8; 4]) -> [f64; 4] {
        let f = |x: u8| x as f64 / 255.0;
        if self.srgb {
            [
                srgb_to_linear(f(t[0])),
                srgb_to_linear(f(t[1])),
                srgb_to_linear(f(t[2])),
                f(t[3]),
            ]
        } else {
            [f(t[0]), f(t[1]), f(t[2]), f(t[3])]
        }
    }

    fn encode(&self, c: [f64; 4]) -> [u8; 4] {
        let q = |x: f64| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
        if self.srgb {
            [
                q(linear_to_srgb(c[0])),
                q(linear_to_srgb(c[1])),
                q(linear_to_srgb(c[2])),
                q(c[3]),
            ]
        } else {
            [q(c[0]), q(c[1]), q(c[2]), q(c[3])]
        }
    }

    fn next_level(&self) -> Option<Vec<[u8; 4]>> {
        let level = self.levels.len() - 1;
        let (w, h) = self.level_size(level);
        if w == 1 && h == 1 {
            return None;
        }
        let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
        let src = &self.levels[level];
        let mut out = Vec::with_capacity((nw * nh) as usize);
        for y in 0..nh {
            for x in 0..nw {
                let mut sum = [0.0; 4];
                let mut n = 0.0;
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    let (sx, sy) = ((2 * x + dx).min(w - 1), (2 * y + dy).min(h - 1));
                    let c = self.decode(src[(sy * w + sx) as usize]);
                    for k in 0..4 {
                        sum[k] += c[k];
                    }
                    n += 1.0;
                }
                out.push(self.encode(sum.map(|s| s / n)));
            }
        }
        Some(out)
    }

    fn texel(&self, level: usize, x: i64, y: i64) -> [f64; 4] {
        let (w, h) = self.level_size(level);
        let (x, y) = (x.rem_euclid(w as i64), y.rem_euclid(h as i64));
        self.decode(self.levels[level][(y as u32 * w + x as u32) as usize])
    }

    /// Bilinear sample of one level with repeat addressing, in linear colour.
    pub fn sample_level(&self, u: f64, v: f64, level: usize) -> [f64; 4] {
        let level = level.min(self.levels.len() - 1);
        let (w, h) = self.level_size(level);
        bilinear(u, v, (w, h), |x, y| self.texel(level, x, y))
    }

    /// Trilinear sample at a fractional level of detail.
    pub fn sample_lod(&self, u: f64, v: f64, lod: f64) -> [f64; 4] {
        let max = (self.levels.len() - 1) as f64;
        let lod = lod.clamp(0.0, max);
        let (l0, f) = (lod.floor(), lod - lod.floor());
        let a = self.sample_level(u, v, l0 as usize);
        if f == 0.0 {
            return a;
        }
        let b = self.sample_level(u, v, l0 as usize + 1);
        std::array::from_fn(|k| a[k] * (1.0 - f) + b[k] * f)
    }

    /// The level of detail for UV derivatives (in UV units per pixel), as a GPU computes it.
    pub fn lod_for(&self, du: [f64; 2], dv: [f64; 2]) -> f64 {
        let (w, h) = (self.width as f64, self.height as f64);
        let lx = ((du[0] * w).powi(2) + (du[1] * h).powi(2)).sqrt();
        let ly = ((dv[0] * w).powi(2) + (dv[1] * h).powi(2)).sqrt();
        let rho = lx.max(ly);
        if rho <= 0.0 { 0.0 } else { rho.log2().max(0.0) }
    }
}

/// A cubemap: six faces in the order +X, -X, +Y, -Y, +Z, -Z (WebGPU's layer order).
#[derive(Clone, Debug, PartialEq)]
pub struct CubeData {
    pub faces: [TextureData; 6],
}

/// Face index and face UV of a direction, by the cube-map selection rules of WebGPU / Vulkan.
pub fn cube_face(d: [f64; 3]) -> (usize, f64, f64) {
    let [x, y, z] = d;
    let (ax, ay, az) = (x.abs(), y.abs(), z.abs());
    let (face, sc, tc, ma) = if ax >= ay && ax >= az {
        if x >= 0.0 {
            (0, -z, -y, ax)
        } else {
            (1, z, -y, ax)
        }
    } else if ay >= az {
        if y >= 0.0 {
            (2, x, z, ay)
        } else {
            (3, x, -z, ay)
        }
    } else if z >= 0.0 {
        (4, x, -y, az)
    } else {
        (5, -x, -y, az)
    };
    let ma = if ma == 0.0 { 1.0 } else { ma };
    (face, 0.5 * (sc / ma + 1.0), 0.5 * (tc / ma + 1.0))
}

impl CubeData {
    /// Every face the same colour.
    pub fn uniform(name: &str) -> CubeData {
        let t = TextureData::default_named(name);
        CubeData {
            faces: std::array::from_fn(|_| t.clone()),
        }
    }

    /// A generated sky: blue above, a bright horizon, dark brown ground, `size` texels a side.
    pub fn sky(size: u32) -> CubeData {
        let faces = std::array::from_fn(|face| {
            let mut texels = Vec::with_capacity((size * size) as usize);
            for y in 0..size {
                for x in 0..size {
                    let (s, t) = (
                        (x as f64 + 0.5) / size as f64 * 2.0 - 1.0,
                        (y as f64 + 0.5) / size as f64 * 2.0 - 1.0,
                    );
                    let d = face_dir(face, s, t);
                    let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                    let up = d[1] / l;
                    let c = sky_color(up);
                    let t = TextureData {
                        width: 1,
                        height: 1,
                        levels: vec![],
                        srgb: true,
                    };
                    texels.push(t.encode([c[0], c[1], c[2], 1.0]));
                }
            }
            TextureData::new(size, size, texels, true)
        });
        CubeData { faces }
    }

    /// Trilinear, seamless sample at a fractional level of detail, as a WebGPU cube sampler with
    /// linear min/mag/mipmap filters does: levels `floor(lod)` and the next, blended by the
    /// fraction.
    pub fn sample(&self, dir: [f64; 3], lod: f64) -> [f64; 4] {
        let (face, u, v) = cube_face(dir);
        let max = (self.faces[face].levels.len() - 1) as f64;
        let lod = if lod.is_nan() {
            0.0
        } else {
            lod.clamp(0.0, max)
        };
        let (l0, f) = (lod.floor(), lod - lod.floor());
        let a = self.sample_level(face, u, v, l0 as usize);
        if f == 0.0 {
            return a;
        }
        let b = self.sample_level(face, u, v, l0 as usize + 1);
        std::array::from_fn(|k| a[k] * (1.0 - f) + b[k] * f)
    }

    /// Bilinear sample of one level of one face. WebGPU cube sampling is seamless: a tap past a
    /// face's edge reads the adjacent face's texel (the one nearest to the tap's direction; at a
    /// corner, one of the three texels that meet there).
    fn sample_level(&self, face: usize, u: f64, v: f64, level: usize) -> [f64; 4] {
        let t = &self.faces[face];
        let level = level.min(t.levels.len() - 1);
        let (w, h) = t.level_size(level);
        bilinear(u, v, (w, h), |x, y| self.texel(face, level, x, y))
    }

    /// Texel (x, y) of a face's level; coordinates past the edge continue on the adjacent face.
    fn texel(&self, face: usize, level: usize, x: i64, y: i64) -> [f64; 4] {
        let t = &self.faces[face];
        let (w, h) = t.level_size(level);
        if (0..w as i64).contains(&x) && (0..h as i64).contains(&y) {
            return t.texel(level, x, y);
        }
        let s = (x as f64 + 0.5) / w as f64 * 2.0 - 1.0;
        let tt = (y as f64 + 0.5) / h as f64 * 2.0 - 1.0;
        let (f2, u2, v2) = cube_face(face_dir(face, s, tt));
        let t2 = &self.faces[f2];
        let level = level.min(t2.levels.len() - 1);
        let (w2, h2) = t2.level_size(level);
        let ix = ((u2 * w2 as f64).floor() as i64).clamp(0, w2 as i64 - 1);
        let iy = ((v2 * h2 as f64).floor() as i64).clamp(0, h2 as i64 - 1);
        t2.texel(level, ix, iy)
    }

    /// The level of detail of an implicit cube sample, as Vulkan defines it for cube maps: the
    /// direction `d` and its screen-space derivatives `dx`, `dy` (per pixel step) are projected
    /// onto `d`'s major-axis face, s = (sc / |ma| + 1) / 2 (t likewise), so
    /// ds/dx = (dsc/dx |ma| - sc d|ma|/dx) / (2 ma^2); rho is the longer of the two screen steps
    /// in face texels, lambda = log2(rho) (0 where rho is 0 or the direction is 0).
    pub fn lod_for(&self, d: [f64; 3], dx: [f64; 3], dy: [f64; 3]) -> f64 {
        let (face, _, _) = cube_face(d);
        let (sv, tv, mv) = FACE_AXES[face];
        let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let ma = dot(d, mv);
        if ma <= 0.0 || !ma.is_finite() {
            return 0.0;
        }
        let (sc, tc) = (dot(d, sv), dot(d, tv));
        let size = self.faces[face].width as f64;
        let step = |g: [f64; 3]| {
            let dma = dot(g, mv);
            let ds = (dot(g, sv) * ma - sc * dma) / (2.0 * ma * ma);
            let dt = (dot(g, tv) * ma - tc * dma) / (2.0 * ma * ma);
            size * (ds * ds + dt * dt).sqrt()
        };
        let rho = step(dx).max(step(dy));
        if rho > 0.0 && rho.is_finite() {
            rho.log2()
        } else {
            0.0
        }
    }
}

/// Per face (+X, -X, +Y, -Y, +Z, -Z): the axes whose dot products with a direction give sc, tc
/// and the major-axis magnitude |ma| (the same table as [`cube_face`]).
const FACE_AXES: [([f64; 3], [f64; 3], [f64; 3]); 6] = [
    ([0.0, 0.0, -1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]),
    ([0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [-1.0, 0.0, 0.0]),
    ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
    ([1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, -1.0, 0.0]),
    ([1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]),
    ([-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]),
];

/// The direction of face-local coordinates s, t in -1..1 (inverse of `cube_face`).
fn face_dir(face: usize, s: f64, t: f64) -> [f64; 3] {
    match face {
        0 => [1.0, -t, -s],
        1 => [-1.0, -t, s],
        2 => [s, 1.0, t],
        3 => [s, -1.0, -t],
        4 => [s, -t, 1.0],
        _ => [-s, -t, -1.0],
    }
}

fn sky_color(up: f64) -> [f64; 3] {
    if up >= 0.0 {
        let k = up.powf(0.5);
        [0.9 - 0.7 * k, 0.9 - 0.5 * k, 1.0 - 0.2 * k]
    } else {
        let k = (-up).powf(0.5);
        [0.35 - 0.25 * k, 0.3 - 0.22 * k, 0.25 - 0.2 * k]
    }
}

/// Bilinear filtering at (u, v) of a w x h level whose texel (x, y) is `texel(x, y)` (texel
/// centres at half-integers; addressing past the edge is the caller's: repeat for 2D textures,
/// the adjacent face for cubes).
fn bilinear(u: f64, v: f64, (w, h): (u32, u32), texel: impl Fn(i64, i64) -> [f64; 4]) -> [f64; 4] {
    let (x, y) = (u * w as f64 - 0.5, v * h as f64 - 0.5);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let (x0, y0) = (x0 as i64, y0 as i64);
    let mut out = [0.0; 4];
    for (dx, dy, wgt) in [
        (0, 0, (1.0 - fx) * (1.0 - fy)),
        (1, 0, fx * (1.0 - fy)),
        (0, 1, (1.0 - fx) * fy),
        (1, 1, fx * fy),
    ] {
        // A coordinate beyond i64 (a huge or infinite UV) saturates rather than overflows.
        let c = texel(x0.saturating_add(dx), y0.saturating_add(dy));
        for k in 0..4 {
            out[k] += wgt * c[k];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mip_chain_and_defaults() {
        let t = TextureData::new(4, 2, vec![[255, 0, 0, 255]; 8], true);
        assert_eq!(t.levels.len(), 3);
        assert_eq!(t.levels[2], vec![[255, 0, 0, 255]]);
        let w = TextureData::default_named("white");
        assert_eq!(w.sample_lod(0.3, 0.7, 0.0), [1.0; 4]);
        let b = TextureData::default_named("bump");
        let c = b.sample_level(0.0, 0.0, 0);
        assert!((c[2] - 1.0).abs() < 1e-12 && (c[0] - 128.0 / 255.0).abs() < 1e-12);
    }

    #[test]
    fn cube_faces_round_trip() {
        for face in 0..6 {
            let d = face_dir(face, 0.25, -0.5);
            let (f, u, v) = cube_face(d);
            assert_eq!(f, face);
            assert!(
                (u - 0.625).abs() < 1e-12 && (v - 0.25).abs() < 1e-12,
                "face {face}: {u} {v}"
            );
        }
    }

    /// A sky of `size` texels a side whose faces are solid colours (face k: red = k * 40).
    fn solid_faces(size: u32) -> CubeData {
        CubeData {
            faces: std::array::from_fn(|k| {
                let texel = [k as u8 * 40, 0, 0, 255];
                TextureData::new(size, size, vec![texel; (size * size) as usize], false)
            }),
        }
    }

    #[test]
    fn cube_lod_is_log2_of_face_texels_per_pixel() {
        let cube = solid_faces(64);
        // Straight at +Z's centre, a step of 2/64 in x (the face spans x in -1..1 over 64
        // texels, so 2/64 in x is one texel) per pixel: lambda = log2(1) = 0; N texels: log2 N.
        for n in [1.0, 2.0, 4.0, 8.0, 16.0, 3.0] {
            let dx = [n * 2.0 / 64.0, 0.0, 0.0];
            let lod = cube.lod_for([0.0, 0.0, 1.0], dx, [0.0; 3]);
            assert!((lod - f64::log2(n)).abs() < 1e-9, "{n}: {lod}");
            // The y derivative counts as well, the longer of the two wins; and so does any
            // direction length (the projection divides by |ma|).
            let lod = cube.lod_for([0.0, 0.0, 3.0], [0.0; 3], [0.0, 3.0 * n * 2.0 / 64.0, 0.0]);
            assert!((lod - f64::log2(n)).abs() < 1e-9, "{n} along y: {lod}");
        }
        // A derivative along the direction itself moves nothing on the face: lambda 0 (clamped).
        assert_eq!(
            cube.lod_for([0.0, 0.0, 1.0], [0.0, 0.0, 0.5], [0.0; 3]),
            0.0
        );
        // Off-centre the face coordinate changes more slowly along the major axis: at
        // d = (0.5, 0, 1), a step dz = 0.25 gives ds = -sc dma / (2 ma^2) = -0.0625, 4 texels.
        let lod = cube.lod_for([0.5, 0.0, 1.0], [0.0, 0.0, 0.25], [0.0; 3]);
        assert!((lod - 2.0).abs() < 1e-9, "{lod}");
        // On -X: sc = z, so a step in z spans texels there too.
        let lod = cube.lod_for([-1.0, 0.1, 0.0], [0.0, 0.0, 8.0 * 2.0 / 64.0], [0.0; 3]);
        assert!((lod - 3.0).abs() < 1e-9, "{lod}");
    }

    #[test]
    fn cube_sampling_is_trilinear_and_seamless() {
        // Level 0 of +Z red 160, its 1x1 top level too; a gradient face would blur, so check
        // the blend between levels with different colours instead.
        let mut cube = solid_faces(4);
        let z = &mut cube.faces[4];
        z.levels[1] = vec![[0, 0, 0, 255]; 4];
        let red = |c: [f64; 4]| c[0] * 255.0;
        assert!((red(cube.sample([0.0, 0.0, 1.0], 0.0)) - 160.0).abs() < 1e-9);
        assert!(red(cube.sample([0.0, 0.0, 1.0], 1.0)).abs() < 1e-9);
        assert!((red(cube.sample([0.0, 0.0, 1.0], 0.25)) - 120.0).abs() < 1e-9);
        // At +Z's right edge (s = 1, i.e. x = z) the bilinear footprint straddles +Z (160) and
        // +X (0) half and half: seamless, not clamped to +Z.
        let cube = solid_faces(4);
        let edge = red(cube.sample([1.0, 0.1, 1.0 + 1e-9], 0.0));
        assert!((edge - 80.0).abs() < 1e-3, "{edge}");
        // A texel's width inside the edge, only +Z.
        let inside = red(cube.sample([0.75, 0.1, 1.0], 0.0));
        assert!((inside - 160.0).abs() < 1e-9, "{inside}");
    }

    #[test]
    fn srgb_round_trip() {
        for i in 0..=255u8 {
            let c = i as f64 / 255.0;
            assert!((linear_to_srgb(srgb_to_linear(c)) - c).abs() < 1e-9);
        }
    }
}
