//! Where new things go on the canvas: in free space, near where the user looks.
//!
//! A node added from the search popup goes near the pointer, one added from a dropped wire
//! beside the pin it connects to, a `property` node from `@` left of the input it feeds, a
//! paste or a duplicate near its origin; in every case the first place, nearest the wanted one,
//! where it overlaps no node already drawn ([`free_spot`]). Nodes of a file without positions
//! are arranged ([`unplaced`]); where some nodes have positions, the arranged block of the
//! others goes under them, never on top.

use eframe::egui::{Pos2, Rect, Vec2, pos2, vec2};
use matgraph_graph::edit::{self, Doc};
use std::collections::HashMap;

/// Free margin kept around a placed node (room for wires between neighbours).
pub const GAP: f32 = 24.0;

/// The top-left corner nearest `want.min` at which a rectangle of `want`'s size overlaps none
/// of `taken` (each grown by [`GAP`]). Candidates are on a grid of one gap around the wanted
/// corner, nearest first, out to a few thousand units; past that the wanted corner itself.
pub fn free_spot(want: Rect, taken: &[Rect]) -> Pos2 {
    let size = want.size();
    let reach = 3000.0 + size.length();
    let near: Vec<Rect> = taken
        .iter()
        .filter(|r| r.is_finite() && r.distance_to_pos(want.center()) < reach)
        .map(|r| r.expand(GAP))
        .collect();
    let free = |min: Pos2| {
        let r = Rect::from_min_size(min, size);
        !near.iter().any(|t| t.intersects(r))
    };
    if free(want.min) {
        return want.min;
    }
    let step = GAP;
    let rings = (reach / step) as i32;
    // Ring by ring (the square of cells at this distance), each ring's cells nearest first.
    for ring in 1..=rings {
        let mut cells: Vec<Vec2> = Vec::with_capacity(8 * ring as usize);
        for i in -ring..=ring {
            cells.push(vec2(i as f32, -ring as f32));
            cells.push(vec2(i as f32, ring as f32));
        }
        for i in (1 - ring)..ring {
            cells.push(vec2(-ring as f32, i as f32));
            cells.push(vec2(ring as f32, i as f32));
        }
        cells.sort_by(|a, b| a.length_sq().total_cmp(&b.length_sq()));
        if let Some(c) = cells.into_iter().find(|c| free(want.min + *c * step)) {
            return want.min + c * step;
        }
    }
    want.min
}

/// The size a node of `op` will have before it is drawn (the layout's estimate).
pub fn estimated_size(op: &str) -> Vec2 {
    let json = serde_json::json!({ "op": op });
    let view = edit::NodeView {
        id: "new",
        json: &json,
        folder: None,
    };
    let [w, h] = edit::estimate_size(&view);
    vec2(w as f32, h as f32)
}

/// Positions for the nodes of `doc` that have none in the document: where Arrange would put
/// them (from `sizes`, measured or estimated); when other nodes have positions (`placed`, their
/// rectangles), the arranged block of the unplaced goes under them, left-aligned with them.
pub fn unplaced(doc: &Doc, sizes: &edit::Sizes, placed: &[Rect]) -> HashMap<String, Pos2> {
    let missing: Vec<&str> = doc
        .nodes()
        .filter(|n| n.position().is_none())
        .map(|n| n.id)
        .collect();
    if missing.is_empty() {
        return HashMap::new();
    }
    let arranged: HashMap<String, Pos2> = edit::arrange(doc, Some(sizes))
        .into_iter()
        .filter(|(id, _)| missing.contains(&id.as_str()))
        .map(|(id, [x, y])| (id, pos2(x as f32, y as f32)))
        .collect();
    let placed_box = placed.iter().fold(Rect::NOTHING, |a, r| a.union(*r));
    if !placed_box.is_finite() {
        return arranged;
    }
    let size_of = |id: &str| -> Vec2 {
        sizes
            .get(id)
            .map(|[w, h]| vec2(*w as f32, *h as f32))
            .or_else(|| {
                doc.node(id).map(|n| {
                    let [w, h] = edit::estimate_size(&n);
                    vec2(w as f32, h as f32)
                })
            })
            .unwrap_or(Vec2::splat(100.0))
    };
    let block = arranged.iter().fold(Rect::NOTHING, |a, (id, p)| {
        a.union(Rect::from_min_size(*p, size_of(id)))
    });
    let offset = pos2(placed_box.left(), placed_box.bottom() + 4.0 * GAP) - block.min;
    arranged
        .into_iter()
        .map(|(id, p)| (id, (p + offset).round()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_free_spot_is_taken_as_it_is() {
        let want = Rect::from_min_size(pos2(0.0, 0.0), vec2(100.0, 50.0));
        let far = Rect::from_min_size(pos2(500.0, 500.0), vec2(100.0, 50.0));
        assert_eq!(free_spot(want, &[far]), want.min);
    }

    #[test]
    fn an_occupied_spot_moves_to_the_nearest_free_one() {
        let want = Rect::from_min_size(pos2(0.0, 0.0), vec2(100.0, 50.0));
        let blocker = Rect::from_min_size(pos2(10.0, 10.0), vec2(100.0, 50.0));
        let crowd = [blocker, blocker.translate(vec2(0.0, 80.0))];
        let at = free_spot(want, &crowd);
        let got = Rect::from_min_size(at, want.size());
        for r in &crowd {
            assert!(!got.intersects(r.expand(GAP - 0.5)), "{got:?} on {r:?}");
        }
        // Nearer than going round the whole crowd.
        assert!((at - want.min).length() < 200.0, "{at:?}");
    }

    #[test]
    fn the_unplaced_go_under_the_placed() {
        let doc = Doc::open(
            r#"{ "matgraph": 1, "nodes": {
                "uv": { "op": "uv" },
                "m": { "op": "multiply", "in": { "a": "uv", "b": 2 } },
                "out": { "op": "surface_output", "in": { "albedo": "m.xyx" }, "editor": { "x": 0, "y": 0 } }
            } }"#,
        )
        .expect("opens");
        let out = Rect::from_min_size(pos2(0.0, 0.0), vec2(200.0, 300.0));
        let at = unplaced(&doc, &edit::Sizes::new(), &[out]);
        assert_eq!(at.len(), 2);
        for p in at.values() {
            assert!(p.y >= out.bottom() + GAP, "{p:?}");
        }
    }
}
