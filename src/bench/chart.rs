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

/// One point of a panel: the rows of one (method, stage, precision) of a model, one per scene.
struct Point {
    label: String,
    method: String,
    cost: f64,
    error: f64,
    /// Indices in the rows of the bench.
    rows: Vec<usize>,
}

fn points(rows: &[Row], lighting: &str, by_time: bool) -> Vec<Point> {
    let key = |r: &Row| {
        (
            r.method.clone(),
            r.evaluate.clone(),
            r.precision.clone(),
            r.f16,
        )
    };
    let mut out: Vec<(_, Point)> = Vec::new();
    for (i, r) in rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.lighting == lighting)
    {
        let k = key(r);
        if let Some((_, p)) = out.iter_mut().find(|(pk, _)| *pk == k) {
            p.rows.push(i);
            continue;
        }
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
        let point = Point {
            label: format!("{}{stage}{precision}", r.method),
            method: r.method.clone(),
            cost: 0.0,
            error: 0.0,
            rows: vec![i],
        };
        out.push((k, point));
    }
    // Cost and error are the means over the point's scenes.
    for (_, p) in &mut out {
        let n = p.rows.len() as f64;
        let cost = |r: &Row| {
            if by_time {
                r.frame_ms.unwrap_or(0.0)
            } else {
                r.weighted_cost_fs
            }
        };
        p.cost = p.rows.iter().map(|&i| cost(&rows[i])).sum::<f64>() / n;
        let error = p.rows.iter().map(|&i| rows[i].error.mean_abs).sum::<f64>() / n;
        p.error = (error * 255.0).max(ERROR_FLOOR);
    }
    out.into_iter().map(|(_, p)| p).collect()
}

/// The Pareto front: the indices of the points that every point at most as costly is less
/// accurate than (of equal points, one), by increasing cost.
fn pareto(points: &[Point]) -> Vec<usize> {
    let mut sorted: Vec<usize> = (0..points.len()).collect();
    sorted.sort_by(|&a, &b| {
        let (a, b) = (&points[a], &points[b]);
        a.cost.total_cmp(&b.cost).then(a.error.total_cmp(&b.error))
    });
    let mut front = Vec::new();
    let mut best = f64::INFINITY;
    for i in sorted {
        if points[i].error < best {
            best = points[i].error;
            front.push(i);
        }
    }
    front
}

/// For each row, whether its point is on its model's Pareto front in the chart (the CSV's
/// `on_front` column).
pub fn on_front(rows: &[Row]) -> Vec<bool> {
    let mut out = vec![false; rows.len()];
    let mut lightings: Vec<&str> = Vec::new();
    for r in rows {
        if !lightings.contains(&r.lighting.as_str()) {
            lightings.push(&r.lighting);
        }
    }
    for lighting in lightings {
        let pts = points(rows, lighting, false);
        for i in pareto(&pts) {
            for &r in &pts[i].rows {
                out[r] = true;
            }
        }
    }
    out
}

/// The labels of a panel: points at the same place (within 1% of the largest cost `hi` and 5% in
/// error) with the same method and stage share one label, the method then its precisions.
fn labels(pts: &[Point], hi: f64) -> Vec<(f64, f64, String)> {
    let mut merged: Vec<(f64, f64, String, Vec<String>)> = Vec::new();
    for p in pts {
        let (head, tail) = p.label.rsplit_once(' ').unwrap_or((p.label.as_str(), ""));
        match merged.iter_mut().find(|(c, r, h, _)| {
            h == head
                && (c - p.cost).abs() <= 0.01 * hi.max(1e-9)
                && (r / p.error - 1.0).abs() < 0.05
        }) {
            Some(l) => l.3.push(tail.to_owned()),
            None => merged.push((p.cost, p.error, head.to_owned(), vec![tail.to_owned()])),
        }
    }
    merged
        .into_iter()
        .map(|(c, r, head, tails)| {
            let label = match tails.len() {
                1 if tails[0].is_empty() => head,
                1 => format!("{head} {}", tails[0]),
                n if n >= 4 => format!("{head} ({n} precision modes)"),
                _ => format!("{head} {}", tails.join(", ")),
            };
            (c, r, label)
        })
        .collect()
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
                    pareto(&pts)
                        .into_iter()
                        .map(|i| (pts[i].cost, pts[i].error)),
                    ShapeStyle::from(&RGBColor(120, 120, 120)).stroke_width(2),
                ))
                .map_err(e)?
                .label("Pareto front")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(120, 120, 120))
                });
            let labelled = labels(&pts, hi);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::Error;

    fn row(method: &str, precision: &str, scene: &str, cost: f64, mean_abs: f64) -> Row {
        Row {
            material: "m".into(),
            lighting: "phong".into(),
            method: method.into(),
            evaluate: "fragment".into(),
            precision: precision.into(),
            f16: false,
            scene: scene.into(),
            adapter: "none".into(),
            clock: "none".into(),
            frame_ms: None,
            instructions_fs: 1,
            instructions_vs: 1,
            weighted_cost_fs: cost,
            weighted_cost_vs: 1.0,
            opt_instructions_fs: None,
            opt_alu_fs: None,
            error: Error {
                mean_abs,
                ..Error::default()
            },
            error_source: "reference",
        }
    }

    fn point(label: &str, cost: f64, error: f64) -> Point {
        Point {
            label: label.into(),
            method: label.split(' ').next().unwrap_or("").into(),
            cost,
            error,
            rows: vec![],
        }
    }

    fn front_of(pts: &[Point]) -> Vec<(f64, f64)> {
        pareto(pts)
            .into_iter()
            .map(|i| (pts[i].cost, pts[i].error))
            .collect()
    }

    #[test]
    fn the_front_keeps_the_points_no_cheaper_point_beats() {
        let pts = [
            point("a", 10.0, 5.0),
            point("b", 12.0, 1.0),
            point("dominated", 13.0, 2.0), // b is cheaper and more accurate
            point("c", 20.0, 0.5),
            point("cheap", 5.0, 9.0),
            point("worse", 20.0, 0.7), // as costly as c, less accurate
        ];
        assert_eq!(
            front_of(&pts),
            [(5.0, 9.0), (10.0, 5.0), (12.0, 1.0), (20.0, 0.5)]
        );
    }

    #[test]
    fn of_equal_points_the_front_takes_one_and_a_tie_in_error_goes_to_the_cheaper() {
        let pts = [
            point("a", 10.0, 1.0),
            point("a again", 10.0, 1.0),
            point("as accurate, dearer", 11.0, 1.0),
        ];
        assert_eq!(front_of(&pts), [(10.0, 1.0)]);
        assert!(front_of(&[]).is_empty());
    }

    /// Over a spread of points, the front is exactly the points that no other point is at most
    /// as costly and strictly more accurate than, less repeats.
    #[test]
    fn the_front_matches_its_definition_on_many_points() {
        let pts: Vec<Point> = (0..60u32)
            .map(|k| {
                let cost = f64::from((k * 37) % 23);
                let error = f64::from((k * 53) % 17) + 0.5;
                point(&format!("p{k}"), cost, error)
            })
            .collect();
        let front = pareto(&pts);
        for (i, p) in pts.iter().enumerate() {
            let beaten = pts.iter().any(|q| {
                q.cost <= p.cost && q.error < p.error || q.cost < p.cost && q.error <= p.error
            });
            let twin_on_front = front
                .iter()
                .any(|&j| j != i && pts[j].cost == p.cost && pts[j].error == p.error);
            assert_eq!(
                front.contains(&i),
                !beaten && !twin_on_front,
                "{} ({}, {})",
                p.label,
                p.cost,
                p.error
            );
        }
        for w in front.windows(2) {
            assert!(pts[w[0]].cost < pts[w[1]].cost && pts[w[0]].error > pts[w[1]].error);
        }
    }

    #[test]
    fn a_point_is_the_mean_of_its_scenes_and_each_row_knows_its_point_is_on_the_front() {
        let rows = [
            row("exact", "all-float", "sphere", 100.0, 1.0 / 255.0),
            row("exact", "all-float", "plane", 100.0, 3.0 / 255.0),
            row("schlick", "all-float", "sphere", 90.0, 9.0 / 255.0),
            row("schlick", "all-float", "plane", 90.0, 11.0 / 255.0),
            // Dearer and less accurate than exact: off the front.
            row("slow", "all-float", "sphere", 120.0, 4.0 / 255.0),
            row("slow", "all-float", "plane", 120.0, 4.0 / 255.0),
            // Exact to the floor: below 0.01/255 counts as 0.01/255.
            row("exact", "strict", "sphere", 130.0, 0.0),
            row("exact", "strict", "plane", 130.0, 0.0),
        ];
        let pts = points(&rows, "phong", false);
        let got: Vec<(&str, f64, f64, &[usize])> = pts
            .iter()
            .map(|p| {
                (
                    p.label.as_str(),
                    p.cost,
                    (p.error * 1e9).round() / 1e9,
                    &p.rows[..],
                )
            })
            .collect();
        assert_eq!(
            got,
            [
                ("exact all-float", 100.0, 2.0, &[0, 1][..]),
                ("schlick all-float", 90.0, 10.0, &[2, 3][..]),
                ("slow all-float", 120.0, 4.0, &[4, 5][..]),
                ("exact strict", 130.0, ERROR_FLOOR, &[6, 7][..]),
            ]
        );
        assert_eq!(
            on_front(&rows),
            [true, true, true, true, false, false, true, true]
        );
        // Another model's points are another front.
        let mut two = rows.to_vec();
        two.push(Row {
            lighting: "lambert".into(),
            ..row("exact", "declared", "sphere", 500.0, 0.5)
        });
        assert_eq!(on_front(&two).last(), Some(&true));
        assert_eq!(points(&two, "lambert", false).len(), 1);
    }

    #[test]
    fn points_at_one_place_share_a_label_and_many_precisions_are_counted() {
        let pts = [
            point("exact declared", 100.0, 1.0),
            point("exact all-float", 100.5, 1.02),
            point("schlick declared", 100.0, 1.0), // same place, other method: its own label
            point("exact strict", 100.0, 2.0),     // same method, another error
            point("exact @vertex declared", 10.0, 8.0),
            point("hand-written", 60.0, 1.0),
            point("pow declared", 200.0, 3.0),
            point("pow all-float", 200.0, 3.0),
            point("pow strict", 200.0, 3.0),
            point("pow declared+f16", 200.0, 3.0),
        ];
        let got: Vec<String> = labels(&pts, 200.0).into_iter().map(|l| l.2).collect();
        assert_eq!(
            got,
            [
                "exact declared, all-float",
                "schlick declared",
                "exact strict",
                "exact @vertex declared",
                "hand-written",
                "pow (4 precision modes)",
            ]
        );
        // Apart by more than 1% of the widest cost: two labels.
        let apart = [
            point("exact declared", 100.0, 1.0),
            point("exact strict", 103.0, 1.0),
        ];
        assert_eq!(labels(&apart, 200.0).len(), 2);
    }

    #[test]
    fn the_chart_draws_a_png_of_its_size() {
        let rows = [
            row("exact", "all-float", "sphere", 100.0, 1.0 / 255.0),
            row("schlick", "all-float", "sphere", 90.0, 9.0 / 255.0),
        ];
        let png = draw(&rows, "test adapter").expect("the chart draws");
        let image = image::load_from_memory(&png).expect("a PNG");
        assert_eq!((image.width(), image.height()), (WIDTH, HEIGHT));
    }
}
