//! The sample textures of `examples/textures/`, made by code, not downloaded (README.md there).
//!
//! Every image is a function of its pixel coordinates only (integer hashes and f64 arithmetic
//! with `+ - * /` and `sqrt`, no library transcendentals), so the output is the same on every
//! machine. `tests/textures.rs` compares the committed PNGs with [`all`] and, with
//! `MATGRAPH_BLESS=1`, rewrites them.
//!
//! Image rows are stored top row first, as PNG files are. The preview loads 2D textures with the
//! bottom row at v = 0 (`matgraph_preview::load_png`), so a normal map's +Y (green) points up the
//! picture; cube faces are stored as the sampler reads them (no flip).

use image::{Rgba, RgbaImage};

/// Side of the brick textures (albedo, normal maps, height, gloss).
const BRICK_SIZE: u32 = 128;
/// Bricks are 32 x 16 texels, with 3 texels of mortar; rows alternate by half a brick.
const BRICK_W: u32 = 32;
const BRICK_H: u32 = 16;
const MORTAR: f64 = 3.0;
/// Width of the bevel from mortar to brick face, in texels.
const BEVEL: f64 = 3.0;
/// Normal-map strength: height units per texel of slope.
const STRENGTH: f64 = 2.5;

/// Every sample texture: file name and image.
pub fn all() -> Vec<(&'static str, RgbaImage)> {
    let height = brick_height();
    let mut out = vec![
        ("bricks_albedo.png", bricks_albedo()),
        ("bricks_normal_rgb.png", normal_map(&height, Encoding::Rgb)),
        ("bricks_normal_ag.png", normal_map(&height, Encoding::Ag)),
        ("bricks_normal_rg.png", normal_map(&height, Encoding::Rg)),
        ("bricks_height.png", height_map(&parallax_height())),
        ("bricks_gloss.png", bricks_gloss()),
        ("uv_grid.png", uv_grid()),
        ("leaves.png", leaves()),
        ("splat.png", splat()),
    ];
    for (face, name) in [
        "env_px.png",
        "env_nx.png",
        "env_py.png",
        "env_ny.png",
        "env_pz.png",
        "env_nz.png",
    ]
    .into_iter()
    .enumerate()
    {
        out.push((name, env_face(face)));
    }
    out
}

/// A 32-bit integer hash (lowbias32), for per-brick and per-texel variation.
fn hash(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// A value in 0..1 from two integers and a seed.
fn rand2(a: u32, b: u32, seed: u32) -> f64 {
    hash(a.wrapping_mul(0x9e37_79b9) ^ hash(b ^ seed.wrapping_mul(0x85eb_ca6b))) as f64
        / u32::MAX as f64
}

fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

fn byte(x: f64) -> u8 {
    (x.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// Value noise on a lattice of `cell` texels, wrapping at `size`.
fn value_noise(x: u32, y: u32, cell: u32, size: u32, seed: u32) -> f64 {
    let n = size / cell;
    let (cx, cy) = (x / cell, y / cell);
    let (fx, fy) = (
        (x % cell) as f64 / cell as f64,
        (y % cell) as f64 / cell as f64,
    );
    let (sx, sy) = (smoothstep(0.0, 1.0, fx), smoothstep(0.0, 1.0, fy));
    let v = |i: u32, j: u32| rand2(i % n, j % n, seed);
    let top = v(cx, cy) * (1.0 - sx) + v(cx + 1, cy) * sx;
    let bottom = v(cx, cy + 1) * (1.0 - sx) + v(cx + 1, cy + 1) * sx;
    top * (1.0 - sy) + bottom * sy
}

/// Which brick a texel is in, and its distance (texels) to the brick's edge (negative in mortar).
fn brick_at(x: u32, y: u32) -> ((u32, u32), f64) {
    let row = y / BRICK_H;
    let shift = if row % 2 == 1 { BRICK_W / 2 } else { 0 };
    let xs = (x + shift) % BRICK_SIZE;
    let col = xs / BRICK_W;
    // Texel centre within the brick cell; mortar is split between the cell's edges.
    let (px, py) = ((xs % BRICK_W) as f64 + 0.5, (y % BRICK_H) as f64 + 0.5);
    let half = MORTAR / 2.0;
    let dx = (px - half).min(BRICK_W as f64 - half - px);
    let dy = (py - half).min(BRICK_H as f64 - half - py);
    ((col, row), dx.min(dy))
}

/// Height in 0..1: mortar 0, brick faces about 1 with a bevel and a little noise.
fn brick_height() -> Vec<f64> {
    let mut h = Vec::with_capacity((BRICK_SIZE * BRICK_SIZE) as usize);
    for y in 0..BRICK_SIZE {
        for x in 0..BRICK_SIZE {
            let ((col, row), d) = brick_at(x, y);
            let face = smoothstep(0.0, BEVEL, d);
            let rough = value_noise(x, y, 16, BRICK_SIZE, 7) - 0.5;
            let tilt = rand2(col, row, 3) * 0.15;
            h.push(face * (0.8 + tilt + 0.2 * rough));
        }
    }
    h
}

fn bricks_albedo() -> RgbaImage {
    RgbaImage::from_fn(BRICK_SIZE, BRICK_SIZE, |x, y| {
        let ((col, row), d) = brick_at(x, y);
        let mortar = [0.78, 0.76, 0.72];
        let k = 0.8 + 0.4 * rand2(col, row, 11);
        let brick = [0.66 * k, 0.29 * k, 0.2 * k];
        let dirt = 0.9 + 0.2 * value_noise(x, y, 8, BRICK_SIZE, 5);
        let t = smoothstep(-0.5, 0.5, d);
        let c: [f64; 3] = std::array::from_fn(|i| (mortar[i] * (1.0 - t) + brick[i] * t) * dirt);
        Rgba([byte(c[0]), byte(c[1]), byte(c[2]), 255])
    })
}

/// Gloss: brick faces 0.3..0.7 by brick, mortar dull.
fn bricks_gloss() -> RgbaImage {
    RgbaImage::from_fn(BRICK_SIZE, BRICK_SIZE, |x, y| {
        let ((col, row), d) = brick_at(x, y);
        let g = smoothstep(0.0, BEVEL, d) * (0.3 + 0.4 * rand2(col, row, 13));
        let g = byte(g);
        Rgba([g, g, g, 255])
    })
}

/// A smoother height for parallax mapping: the bricks' layout with a wide bevel and no noise.
/// Parallax offsets follow the height's value, and the GPU and the CPU reference pick slightly
/// different mip levels of a minified texture: sharp detail there would move the lookups apart.
fn parallax_height() -> Vec<f64> {
    let mut h = Vec::with_capacity((BRICK_SIZE * BRICK_SIZE) as usize);
    for y in 0..BRICK_SIZE {
        for x in 0..BRICK_SIZE {
            let (_, d) = brick_at(x, y);
            h.push(smoothstep(-1.5, 3.0 * BEVEL, d));
        }
    }
    h
}

/// The height in every channel (the parallax example reads alpha).
fn height_map(h: &[f64]) -> RgbaImage {
    RgbaImage::from_fn(BRICK_SIZE, BRICK_SIZE, |x, y| {
        let v = byte(h[(y * BRICK_SIZE + x) as usize]);
        Rgba([v, v, v, v])
    })
}

#[derive(Copy, Clone)]
enum Encoding {
    /// xyz = rgb * 2 - 1.
    Rgb,
    /// Unity's DXT5nm: x in alpha, y in green (red 1, blue 0).
    Ag,
    /// BC5: x in red, y in green.
    Rg,
}

/// The tangent-space normal of a height field (central differences, wrapping), encoded.
fn normal_map(h: &[f64], encoding: Encoding) -> RgbaImage {
    let n = BRICK_SIZE;
    let at = |x: u32, y: u32| h[((y % n) * n + (x % n)) as usize];
    RgbaImage::from_fn(n, n, |x, y| {
        let dx = (at(x + 1, y) - at(x + n - 1, y)) / 2.0;
        // Image rows go down, the texture's v (and the normal's +y) up.
        let dv = -(at(x, y + 1) - at(x, y + n - 1)) / 2.0;
        let v = [-STRENGTH * dx, -STRENGTH * dv, 1.0];
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let e = |c: f64| byte(c / l * 0.5 + 0.5);
        let (ex, ey, ez) = (e(v[0]), e(v[1]), e(v[2]));
        match encoding {
            Encoding::Rgb => Rgba([ex, ey, ez, 255]),
            Encoding::Ag => Rgba([255, ey, 0, ex]),
            Encoding::Rg => Rgba([ex, ey, 0, 255]),
        }
    })
}

/// A UV test pattern: 8 x 8 cells, red growing along u, green along v (up), blue in a
/// checkerboard, dark grid lines, and a white mark in the cell at uv (0, 0).
fn uv_grid() -> RgbaImage {
    const N: u32 = 64;
    const CELL: u32 = 8;
    RgbaImage::from_fn(N, N, |x, y| {
        let (i, j) = (x / CELL, (N - 1 - y) / CELL);
        let (lx, ly) = (x % CELL, y % CELL);
        if lx == 0 || ly == 0 {
            return Rgba([30, 30, 30, 255]);
        }
        if i == 0 && j == 0 && (2..6).contains(&lx) && (2..6).contains(&ly) {
            return Rgba([255, 255, 255, 255]);
        }
        let r = (i as f64 + 0.5) / 8.0;
        let g = (j as f64 + 0.5) / 8.0;
        let b = if (i + j) % 2 == 0 { 0.85 } else { 0.2 };
        Rgba([byte(r), byte(g), byte(b), 255])
    })
}

/// Leaves for the alpha-clip example: sixteen leaf shapes (alpha 1 inside, fading out at the edge,
/// 0 between them), green with a lighter midrib.
fn leaves() -> RgbaImage {
    const N: u32 = 64;
    const CELL: u32 = 16;
    // One leaf per 16 x 16 cell: centre, half-lengths along the leaf and across it, and the
    // leaf's direction (one of four, by a hash of the cell).
    let dirs = [[0.8, 0.6], [-0.6, 0.8], [0.6, 0.8], [0.8, -0.6]];
    let mut leaves = Vec::new();
    for j in 0..N / CELL {
        for i in 0..N / CELL {
            let c = [
                (i * CELL) as f64 + 8.0 + 2.0 * (rand2(i, j, 31) - 0.5),
                (j * CELL) as f64 + 8.0 + 2.0 * (rand2(i, j, 37) - 0.5),
            ];
            let d = dirs[(hash(i * 7 + j * 13) % 4) as usize];
            leaves.push((c, 7.5, 3.6, d));
        }
    }
    RgbaImage::from_fn(N, N, |x, y| {
        let p = [x as f64 + 0.5, y as f64 + 0.5];
        let mut best = (0.0f64, 0.0f64);
        for &(c, a, b, d) in &leaves {
            let (rx, ry) = (p[0] - c[0], p[1] - c[1]);
            let (along, across) = (rx * d[0] + ry * d[1], -rx * d[1] + ry * d[0]);
            // A leaf: an ellipse whose width narrows towards the tip.
            let width = b * (1.0 - 0.35 * along / a);
            let r = (along / a) * (along / a) + (across / width) * (across / width);
            let alpha = 1.0 - smoothstep(0.7, 1.0, r);
            if alpha > best.0 {
                best = (alpha, across.abs());
            }
        }
        let (alpha, across) = best;
        let rib = 1.0 - smoothstep(0.4, 1.2, across);
        let shade = 0.7 + 0.3 * value_noise(x, y, 4, N, 17);
        let g = [0.2 + 0.35 * rib, 0.55 + 0.3 * rib, 0.12 + 0.2 * rib].map(|c| c * shade);
        Rgba([byte(g[0]), byte(g[1]), byte(g[2]), byte(alpha)])
    })
}

/// Splat weights (rgba, summing to 1): four soft regions across the texture.
fn splat() -> RgbaImage {
    const N: u32 = 64;
    RgbaImage::from_fn(N, N, |x, y| {
        let (u, v) = ((x as f64 + 0.5) / N as f64, (y as f64 + 0.5) / N as f64);
        let n = value_noise(x, y, 8, N, 23) - 0.5;
        let w = [
            smoothstep(0.35, 0.65, u + 0.2 * n) * (1.0 - smoothstep(0.35, 0.65, v)),
            (1.0 - smoothstep(0.35, 0.65, u - 0.2 * n)) * (1.0 - smoothstep(0.35, 0.65, v)),
            smoothstep(0.35, 0.65, u + 0.2 * n) * smoothstep(0.35, 0.65, v),
            (1.0 - smoothstep(0.35, 0.65, u - 0.2 * n)) * smoothstep(0.35, 0.65, v),
        ];
        let sum: f64 = w.iter().sum::<f64>().max(1e-9);
        let w = w.map(|c| byte(c / sum));
        Rgba(w)
    })
}

/// The direction of face-local coordinates s, t in -1..1 for cube face `face` (+X, -X, +Y, -Y,
/// +Z, -Z), as the sampler selects faces (`matgraph_reference::texture::cube_face`).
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

/// One face of a small environment: a blue sky with a warm sun towards the preview's light, a
/// bright horizon, reddish towards +X and greenish towards -X, and a brown ground with a lighter
/// ring. Everything is smooth: the CPU reference samples cubes at mip level 0 where the GPU
/// picks a level from the derivatives, so sharp detail would show up as a difference.
fn env_face(face: usize) -> RgbaImage {
    const N: u32 = 32;
    RgbaImage::from_fn(N, N, |x, y| {
        let (s, t) = (
            (x as f64 + 0.5) / N as f64 * 2.0 - 1.0,
            (y as f64 + 0.5) / N as f64 * 2.0 - 1.0,
        );
        let d = face_dir(face, s, t);
        let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let d = [d[0] / l, d[1] / l, d[2] / l];
        let c = if d[1] >= 0.0 {
            let k = d[1];
            let mut c = [0.85 - 0.6 * k, 0.88 - 0.4 * k, 0.95 - 0.1 * k];
            // Coloured bands just above the horizon.
            let band = 1.0 - smoothstep(0.0, 0.45, k);
            let side = d[0];
            let (red, green) = (smoothstep(0.0, 0.8, side), smoothstep(0.0, 0.8, -side));
            c = [
                c[0] * (1.0 - 0.6 * band * green),
                c[1] * (1.0 - 0.6 * band * red),
                c[2] * (1.0 - 0.6 * band * (red + green)),
            ];
            // The sun, towards (-0.5, 0.6, 0.8) normalised.
            let sun = [-0.5, 0.6, 0.8];
            let sl = (0.25f64 + 0.36 + 0.64).sqrt();
            let cos = (d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2]) / sl;
            let glow = 0.8 * smoothstep(0.8, 1.0, cos);
            [c[0] + glow, c[1] + 0.9 * glow, c[2] + 0.6 * glow]
        } else {
            // The ground: warm, darkening towards the nadir, with a soft lighter ring.
            let k = -d[1];
            let ring = smoothstep(0.2, 0.45, k) * (1.0 - smoothstep(0.45, 0.75, k));
            let v = 0.42 - 0.25 * smoothstep(0.0, 1.0, k) + 0.12 * ring;
            [v, v * 0.85, v * 0.7]
        };
        Rgba([byte(c[0]), byte(c[1]), byte(c[2]), 255])
    })
}
