//! Texel data shared by the GPU preview (which uploads it) and the CPU reference (which samples
//! it the way the GPU's sampler does): 8-bit RGBA levels with a CPU-built mip chain, default
//! textures, a generated sky cubemap, and bilinear / trilinear sampling with repeat addressing.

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
            let c = self.texel(level, x0 + dx, y0 + dy);
            for k in 0..4 {
                out[k] += wgt * c[k];
            }
        }
        out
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

    pub fn sample(&self, dir: [f64; 3], lod: f64) -> [f64; 4] {
        let (face, u, v) = cube_face(dir);
        self.faces[face].sample_lod_clamped(u, v, lod)
    }
}

impl TextureData {
    /// Like `sample_lod`, but clamping at the edges (cube faces).
    pub fn sample_lod_clamped(&self, u: f64, v: f64, lod: f64) -> [f64; 4] {
        let max = (self.levels.len() - 1) as f64;
        let lod = lod.clamp(0.0, max);
        let level = lod.round() as usize;
        let (w, h) = self.level_size(level);
        let (x, y) = (
            (u * w as f64 - 0.5).clamp(0.0, w as f64 - 1.0),
            (v * h as f64 - 0.5).clamp(0.0, h as f64 - 1.0),
        );
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let clamp = |v: i64, n: u32| v.clamp(0, n as i64 - 1);
        let mut out = [0.0; 4];
        for (dx, dy, wgt) in [
            (0, 0, (1.0 - fx) * (1.0 - fy)),
            (1, 0, fx * (1.0 - fy)),
            (0, 1, (1.0 - fx) * fy),
            (1, 1, fx * fy),
        ] {
            let c = self.texel(level, clamp(x0 + dx, w), clamp(y0 + dy, h));
            for k in 0..4 {
                out[k] += wgt * c[k];
            }
        }
        out
    }
}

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

    #[test]
    fn srgb_round_trip() {
        for i in 0..=255u8 {
            let c = i as f64 / 255.0;
            assert!((linear_to_srgb(srgb_to_linear(c)) - c).abs() < 1e-9);
        }
    }
}
