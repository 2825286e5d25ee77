//! `speed_accuracy.png`: one panel per lighting model, error against cost, the Pareto front
//! drawn (the points that no cheaper point beats in error); the top row the mean error, the
//! bottom row the largest. Points are numbered (points within a few pixels of each other share
//! a number), the numbers placed where they overlap no marker and no other number, and listed
//! beside the panel with what each point is.
//!
//! A point is one (method, evaluation stage, precision) of a model: its cost is the weighted
//! fragment instruction cost (`spirv`; frame times on a shared machine vary more than methods
//! differ, so they stay in the CSV and the tables), its error the mean absolute error over both scenes' compared pixels, in 8-bit steps on a
//! log axis (errors span four decades; cost differences are a few percent, so cost stays linear).

use super::{HAND_WRITTEN, Row};
use plotters::prelude::*;
use plotters::style::FontStyle;

const WIDTH: u32 = 2800;
const HEIGHT: u32 = 1560;
/// The numbered list beside each panel.
const LIST_WIDTH: u32 = 300;
/// Points whose markers are closer than this (pixels) share a number.
const SAME_PLACE: i32 = 5;
/// Errors below this (in 1/255 steps) sit on the axis floor.
const ERROR_FLOOR: f64 = 0.01;

/// One point of a panel: the rows of one (method, stage, precision) of a model, one per scene.
struct Point {
    label: String,
    method: String,
    cost: f64,
    error: f64,
    /// The largest error of its rows, in 1/255 steps.
    max_error: f64,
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
            max_error: 0.0,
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
        let max = p
            .rows
            .iter()
            .map(|&i| rows[i].error.max_abs)
            .fold(0.0, f64::max);
        p.max_error = (max * 255.0).max(ERROR_FLOOR);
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

/// Which error a row of panels shows.
#[derive(Copy, Clone, PartialEq)]
enum Measure {
    Mean,
    Max,
}

/// A tick of the log error axis, short: 0.01, 0.1, 1, 10.
fn tick(v: f64) -> String {
    if v >= 10.0 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    }
}

/// The error axis: from a power of ten below the smallest error to one above the largest, so
/// that every panel has at least two labelled ticks.
fn error_range(lo: f64, hi: f64) -> (f64, f64) {
    let lo = 10f64.powf((lo / 1.5).log10().floor());
    let hi = 10f64.powf((hi * 1.5).log10().ceil()).max(lo * 10.0);
    // A little beyond the powers of ten, so that both ends are ticks inside the axis.
    (lo / 1.25, hi * 1.25)
}

/// Groups of points whose markers are within [`SAME_PLACE`] pixels (of the group's first), in
/// the order of their first point.
fn groups(pixels: &[(i32, i32)]) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = Vec::new();
    for (i, p) in pixels.iter().enumerate() {
        let near = |g: &Vec<usize>| {
            let q = pixels[g[0]];
            (p.0 - q.0).abs() <= SAME_PLACE && (p.1 - q.1).abs() <= SAME_PLACE
        };
        match out.iter_mut().find(|g| near(g)) {
            Some(g) => g.push(i),
            None => out.push(vec![i]),
        }
    }
    out
}

/// A box in pixels: left, top, right, bottom.
type Rect = (i32, i32, i32, i32);

fn overlaps(a: Rect, b: Rect) -> bool {
    a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
}

/// Where a label of `size` next to the marker at `at` overlaps nothing `taken` and stays
/// `within`: the first free of the places around the marker, ring by ring; `None` if all are
/// taken.
fn place(at: (i32, i32), size: (i32, i32), taken: &[Rect], within: Rect) -> Option<Rect> {
    let (w, h) = size;
    for ring in 1..=8 {
        let d = 6 + 7 * (ring - 1);
        let offsets = [
            (d, -h - d / 2),
            (d, d / 2),
            (-w - d, -h - d / 2),
            (-w - d, d / 2),
            (-w / 2, -h - d),
            (-w / 2, d),
            (d + 2, -h / 2),
            (-w - d - 2, -h / 2),
        ];
        for (dx, dy) in offsets {
            let r = (at.0 + dx, at.1 + dy, at.0 + dx + w, at.1 + dy + h);
            let inside = r.0 >= within.0 && r.1 >= within.1 && r.2 <= within.2 && r.3 <= within.3;
            if inside && !taken.iter().any(|t| overlaps(*t, r)) {
                return Some(r);
            }
        }
    }
    None
}

/// Splits `text` into lines of at most `width` characters, at spaces.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = vec![String::new()];
    for word in text.split(' ') {
        let line = lines.last_mut().expect("one line");
        if !line.is_empty() && line.len() + 1 + word.len() > width {
            lines.push(word.to_owned());
        } else {
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
    }
    lines
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// One panel: the chart of `lighting`'s points by `measure`, and beside it the list of its
/// numbered points.
fn panel(
    root: &Area,
    area: &Area,
    rows: &[Row],
    lighting: &str,
    measure: Measure,
    methods: &[String],
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<_>| format!("drawing the chart failed: {e:?}");
    let by_time = false;
    let mut pts = points(rows, lighting, by_time);
    if pts.is_empty() {
        return Ok(());
    }
    if measure == Measure::Max {
        for p in &mut pts {
            p.error = p.max_error;
        }
    }
    let (w, _) = area.dim_in_pixel();
    let (plot, list) = area.split_horizontally(w.saturating_sub(LIST_WIDTH));
    let (lo, hi) = pts.iter().fold((f64::INFINITY, 0f64), |(lo, hi), p| {
        (lo.min(p.cost), hi.max(p.cost))
    });
    let pad = ((hi - lo) * 0.1).max(hi * 0.03).max(1e-3);
    let (elo, ehi) = pts.iter().fold((f64::INFINITY, 0f64), |(lo, hi), p| {
        (lo.min(p.error), hi.max(p.error))
    });
    let (ylo, yhi) = error_range(elo, ehi);
    let (caption, y_desc) = match measure {
        Measure::Mean => (
            format!("{lighting}: mean error"),
            "mean abs error, 1/255 steps (log)",
        ),
        Measure::Max => (
            format!("{lighting}: largest error"),
            "max abs error, 1/255 steps (log)",
        ),
    };
    let mut chart = ChartBuilder::on(&plot)
        .caption(caption, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(62)
        .build_cartesian_2d((lo - pad)..(hi + pad), (ylo..yhi).log_scale())
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("weighted fragment cost (docs/performance.md)")
        .y_desc(y_desc)
        .x_labels(6)
        .y_labels(8)
        .y_label_formatter(&|v| tick(*v))
        .x_label_formatter(&|v| format!("{v:.0}"))
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(e)?;
    chart
        .draw_series(LineSeries::new(
            pareto(&pts)
                .into_iter()
                .map(|i| (pts[i].cost, pts[i].error)),
            ShapeStyle::from(&RGBColor(120, 120, 120)).stroke_width(2),
        ))
        .map_err(e)?;
    chart
        .draw_series(
            pts.iter()
                .map(|p| Circle::new((p.cost, p.error), 5, color_of(&p.method, methods).filled())),
        )
        .map_err(e)?;
    // Numbers, placed in pixels where they overlap no marker and no other number.
    let pixels: Vec<(i32, i32)> = pts
        .iter()
        .map(|p| chart.backend_coord(&(p.cost, p.error)))
        .collect();
    let mut taken: Vec<Rect> = pixels
        .iter()
        .map(|&(x, y)| (x - 6, y - 6, x + 6, y + 6))
        .collect();
    let (base, (pw, ph)) = (plot.get_base_pixel(), plot.dim_in_pixel());
    let within = (
        base.0 + 64,
        base.1 + 30,
        base.0 + pw as i32 - 4,
        base.1 + ph as i32 - 48,
    );
    let font = ("sans-serif", 15).into_font();
    let groups = groups(&pixels);
    let mut entries = Vec::new();
    for (k, g) in groups.iter().enumerate() {
        let number = (k + 1).to_string();
        let (tw, th) = root
            .estimate_text_size(&number, &TextStyle::from(font.clone()))
            .map_err(e)?;
        let color = color_of(&pts[g[0]].method, methods);
        let at = pixels[g[0]];
        let spot = place(at, (tw as i32 + 2, th as i32), &taken, within);
        if let Some(r) = spot {
            taken.push(r);
            let far = (r.0 - at.0).abs().max((r.1 - at.1).abs()) > 16;
            if far {
                let mid = ((r.0 + r.2) / 2, (r.1 + r.3) / 2);
                root.draw(&PathElement::new(vec![at, mid], color.mix(0.5)))
                    .map_err(e)?;
            }
            root.draw(&Text::new(
                number.clone(),
                (r.0 + 1, r.1),
                font.color(&color),
            ))
            .map_err(e)?;
        }
        let members: Vec<Point> = g
            .iter()
            .map(|&i| Point {
                label: pts[i].label.clone(),
                method: pts[i].method.clone(),
                cost: pts[i].cost,
                error: pts[i].error,
                max_error: pts[i].max_error,
                rows: Vec::new(),
            })
            .collect();
        let text = labels(&members, f64::INFINITY)
            .into_iter()
            .map(|l| l.2)
            .collect::<Vec<_>>()
            .join("; ");
        // A number with no free place is listed as such (it never overlaps another).
        let shown = if spot.is_some() { "" } else { " (unplaced)" };
        entries.push((format!("{number}{shown}: {text}"), color));
    }
    // The list, wrapped to its column; a smaller font where it would not fit.
    let (_, lh) = list.dim_in_pixel();
    let mut size = 13u32;
    loop {
        let chars = (LIST_WIDTH as f64 / (size as f64 * 0.52)) as usize;
        let lines: usize = entries.iter().map(|(t, _)| wrap(t, chars).len()).sum();
        if (lines as u32 + 3) * (size + 3) <= lh || size <= 8 {
            let mut y = 40;
            for (t, color) in &entries {
                for line in wrap(t, chars) {
                    list.draw(&Text::new(
                        line,
                        (4, y),
                        ("sans-serif", size).into_font().color(color),
                    ))
                    .map_err(e)?;
                    y += size as i32 + 3;
                }
            }
            break;
        }
        size -= 1;
    }
    Ok(())
}

/// Draws the chart and returns the PNG bytes.
pub fn draw(rows: &[Row], adapter: &str) -> Result<Vec<u8>, String> {
    // No system font library: the font is compiled in. Registering twice is harmless.
    let _ =
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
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
    let emulated = rows.iter().any(|r| r.error_source == "reference-f16");
    let mut buffer = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
    {
        let e = |e: DrawingAreaErrorKind<_>| format!("drawing the chart failed: {e:?}");
        let root = BitMapBackend::with_buffer(&mut buffer, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let (title, body) = root.split_vertically(60);
        let source = if emulated {
            "; f16 rows: the reference emulating f16 (this adapter computes half in f32)"
        } else {
            ""
        };
        title
            .draw(&Text::new(
                format!(
                    "matgraph speed vs accuracy: {adapter}; error = |GPU - f64 reference| over \
                     both preview scenes{source}"
                ),
                (20, 18),
                ("sans-serif", 22).into_font(),
            ))
            .map_err(e)?;
        let (_, bh) = body.dim_in_pixel();
        let (top, bottom) = body.split_vertically(bh / 2);
        let n = lightings.len().max(1);
        for (half, measure) in [(top, Measure::Mean), (bottom, Measure::Max)] {
            for (area, lighting) in half.split_evenly((1, n)).iter().zip(&lightings) {
                panel(&root, area, rows, lighting, measure, &methods)?;
            }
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
            max_error: error,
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

    /// The rows of a bench CSV (`docs/bench/speed_accuracy.csv`), as far as the chart reads them.
    fn rows_of_csv(text: &str) -> Vec<Row> {
        let split = |line: &str| {
            let (mut fields, mut field, mut quoted) = (Vec::new(), String::new(), false);
            for c in line.chars() {
                match c {
                    '"' => quoted = !quoted,
                    ',' if !quoted => fields.push(std::mem::take(&mut field)),
                    c => field.push(c),
                }
            }
            fields.push(field);
            fields
        };
        let mut lines = text.lines();
        let header = split(lines.next().unwrap_or_default());
        let at = |name: &str| header.iter().position(|h| h == name).expect("a column");
        lines
            .map(|line| {
                let f = split(line);
                let num = |name: &str| f[at(name)].parse::<f64>().unwrap_or(0.0);
                let mut r = row(
                    &f[at("method")],
                    &f[at("precision")],
                    &f[at("scene")],
                    num("weighted_cost_fs"),
                    num("mean_abs_err"),
                );
                r.lighting = f[at("lighting")].clone();
                r.evaluate = f[at("evaluate")].clone();
                r.f16 = f[at("f16")] == "true";
                r.error.max_abs = num("max_abs_err");
                r
            })
            .collect()
    }

    /// The chart of the last full bench run's CSV draws (`MATGRAPH_CHART_OUT=file.png` writes
    /// it, to look at the layout without a bench run), and its numbers never overlap.
    #[test]
    fn the_chart_of_a_real_run_draws() {
        let csv = include_str!("../../docs/bench/speed_accuracy.csv");
        let rows = rows_of_csv(csv);
        assert!(rows.len() > 20);
        let png = draw(&rows, "the CSV of docs/bench").expect("the chart draws");
        if let Some(out) = std::env::var_os("MATGRAPH_CHART_OUT") {
            std::fs::write(out, &png).expect("writable");
        }
    }

    #[test]
    fn numbers_are_placed_apart_and_near_points_share_one() {
        let pixels = [(100, 100), (102, 101), (100, 100), (300, 300), (104, 99)];
        let g = groups(&pixels);
        assert_eq!(g, vec![vec![0, 1, 2, 4], vec![3]]);
        let within = (0, 0, 1000, 1000);
        let mut taken: Vec<Rect> = Vec::new();
        for _ in 0..20 {
            let r = place((500, 500), (20, 14), &taken, within).expect("a free place");
            assert!(taken.iter().all(|t| !overlaps(*t, r)));
            taken.push(r);
        }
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
