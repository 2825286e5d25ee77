//! `speed_accuracy.png`: one panel per lighting model, error against cost, every point labelled,
//! the Pareto front drawn (the points that no cheaper point beats in error).
//!
//! A point is one (method, evaluation stage, precision) of a model: its cost is the weighted
//! fragment instruction cost (`spirv`; frame times on a shared machine vary more than methods
//! differ, so they stay in the CSV and the tables), its error the mean absolute error over both scenes' compared pixels, in 8-bit steps on a
//! log axis (errors span four decades; cost differences are a few percent, so cost stays linear).

use super::{HAND_WRITTEN, Row};
use plotters::prelude::*;
use plotters::style::FontStyle;

const WIDTH: u32 = 1800;
const HEIGHT: u32 = 1400;
/// Errors below this (in 1/255 steps) sit on the axis floor.
const ERROR_FLOOR: f64 = 0.01;

struct Point {
    label: String,
    method: String,
    cost: f64,
    error: f64,
}

fn points(rows: &[Row], lighting: &str, by_time: bool) -> Vec<Point> {
    let mut out: Vec<Point> = Vec::new();
    let key = |r: &Row| {
        (
            r.method.clone(),
            r.evaluate.clone(),
            r.precision.clone(),
            r.f16,
        )
    };
    let mut seen = Vec::new();
    for r in rows.iter().filter(|r| r.lighting == lighting) {
        let k = key(r);
        if seen.contains(&k) {
            continue;
        }
        seen.push(k.clone());
        let same: Vec<&Row> = rows
            .iter()
            .filter(|s| s.lighting == lighting && key(s) == k)
            .collect();
        let cost = same
            .iter()
            .map(|s| {
                if by_time {
                    s.frame_ms.unwrap_or(0.0)
                } else {
                    s.weighted_cost_fs
                }
            })
            .sum::<f64>();
        let error = same.iter().map(|s| s.error.mean_abs).sum::<f64>() / same.len() as f64;
        let precision = if r.method == HAND_WRITTEN {
            String::new()
        } else {
            format!(" {}{}", r.precision, if r.f16 { "+f16" } else { "" })
        };
        let stage = if r.evaluate == "fragment" {
            String::new()
        } else {
            format!(" @{}", r.evaluate)
        };
        out.push(Point {
            label: format!("{}{stage}{precision}", r.method),
            method: r.method.clone(),
            cost: cost / same.len() as f64,
            error: (error * 255.0).max(ERROR_FLOOR),
        });
    }
    out
}

/// Points no cheaper (or equally cheap) point beats in error, by cost.
fn pareto(points: &[Point]) -> Vec<(f64, f64)> {
    let mut sorted: Vec<&Point> = points.iter().collect();
    sorted.sort_by(|a, b| a.cost.total_cmp(&b.cost).then(a.error.total_cmp(&b.error)));
    let mut front = Vec::new();
    let mut best = f64::INFINITY;
    for p in sorted {
        if p.error < best {
            best = p.error;
            front.push((p.cost, p.error));
        }
    }
    front
}

fn color_of(method: &str, methods: &[String]) -> RGBColor {
    const PALETTE: [RGBColor; 8] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(255, 127, 14),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(23, 190, 207),
    ];
    if method == HAND_WRITTEN {
        return RGBColor(0, 0, 0);
    }
    let i = methods.iter().position(|m| m == method).unwrap_or(0);
    PALETTE[i % PALETTE.len()]
}

/// Draws the chart and returns the PNG bytes.
pub fn draw(rows: &[Row], adapter: &str) -> Result<Vec<u8>, String> {
    // No system font library: the font is compiled in. Registering twice is harmless.
    let _ =
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    // Frame times on a shared machine vary by more than the methods differ; the weighted
    // instruction cost is deterministic, so it is the axis (frame times are in the CSV).
    let by_time = false;
    let mut lightings: Vec<String> = Vec::new();
    let mut methods: Vec<String> = Vec::new();
    for r in rows {
        if !lightings.contains(&r.lighting) {
            lightings.push(r.lighting.clone());
        }
        if !methods.contains(&r.method) {
            methods.push(r.method.clone());
        }
    }
    let mut buffer = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
    {
        let e = |e: DrawingAreaErrorKind<_>| format!("drawing the chart failed: {e:?}");
        let root = BitMapBackend::with_buffer(&mut buffer, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let (title, body) = root.split_vertically(50);
        title
            .draw(&Text::new(
                format!(
                    "matgraph speed vs accuracy: {adapter}; error = mean |GPU - f64 reference|, \
                     both preview scenes"
                ),
                (20, 15),
                ("sans-serif", 22).into_font(),
            ))
            .map_err(e)?;
        let panels = body.split_evenly((2, 2));
        for (area, lighting) in panels.iter().zip(&lightings) {
            let pts = points(rows, lighting, by_time);
            if pts.is_empty() {
                continue;
            }
            let (lo, hi) = pts.iter().fold((f64::INFINITY, 0f64), |(lo, hi), p| {
                (lo.min(p.cost), hi.max(p.cost))
            });
            let pad = ((hi - lo) * 0.15).max(hi * 0.05).max(1e-3);
            let (elo, ehi) = pts.iter().fold((f64::INFINITY, 0f64), |(lo, hi), p| {
                (lo.min(p.error), hi.max(p.error))
            });
            let x_desc = if by_time {
                "median frame time, ms (mean of the scenes)"
            } else {
                "weighted fragment cost (FMA-rate operations per pixel, docs/performance.md)"
            };
            let mut chart = ChartBuilder::on(area)
                .caption(lighting.as_str(), ("sans-serif", 24))
                .margin(14)
                .x_label_area_size(45)
                .y_label_area_size(70)
                .build_cartesian_2d(
                    (lo - pad)..(hi + pad * 2.5),
                    ((elo / 2.0)..(ehi * 3.0)).log_scale(),
                )
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc(x_desc)
                .y_desc("mean abs error, 1/255 steps (log)")
                .label_style(("sans-serif", 15))
                .axis_desc_style(("sans-serif", 16))
                .draw()
                .map_err(e)?;
            chart
                .draw_series(LineSeries::new(
                    pareto(&pts),
                    ShapeStyle::from(&RGBColor(120, 120, 120)).stroke_width(2),
                ))
                .map_err(e)?
                .label("Pareto front")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(120, 120, 120))
                });
            // Points at the same place share one label: the method, then its precisions.
            let mut labelled: Vec<(f64, f64, String, Vec<String>)> = Vec::new();
            for p in &pts {
                let (head, tail) = p.label.rsplit_once(' ').unwrap_or((p.label.as_str(), ""));
                match labelled.iter_mut().find(|(c, r, h, _)| {
                    h == head
                        && (c - p.cost).abs() <= 0.01 * hi.max(1e-9)
                        && (r / p.error - 1.0).abs() < 0.05
                }) {
                    Some(l) => l.3.push(tail.to_owned()),
                    None => {
                        labelled.push((p.cost, p.error, head.to_owned(), vec![tail.to_owned()]))
                    }
                }
            }
            let labelled: Vec<(f64, f64, String)> = labelled
                .into_iter()
                .map(|(c, r, head, tails)| {
                    let label = match tails.len() {
                        1 => format!("{head} {}", tails[0]),
                        n if n >= 4 => format!("{head} ({n} precision modes)"),
                        _ => format!("{head} {}", tails.join(", ")),
                    };
                    (c, r, label)
                })
                .collect();
            chart
                .draw_series(pts.iter().map(|p| {
                    Circle::new((p.cost, p.error), 6, color_of(&p.method, &methods).filled())
                }))
                .map_err(e)?;
            chart
                .draw_series(labelled.iter().map(|(c, r, label)| {
                    EmptyElement::at((*c, *r))
                        + Text::new(label.clone(), (8, -14), ("sans-serif", 14).into_font())
                }))
                .map_err(e)?;
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .draw()
                .map_err(e)?;
        }
        root.present().map_err(e)?;
    }
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(&buffer, WIDTH, HEIGHT, image::ExtendedColorType::Rgb8)
        .map_err(|e| format!("cannot encode the chart: {e}"))?;
    Ok(png)
}

use image::ImageEncoder;
