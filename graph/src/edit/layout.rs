//! Auto-layout: node positions for a whole document, computed from its wires (the editor's
//! Arrange, [`Command::Arrange`](super::Command::Arrange)).
//!
//! A layered drawing in the Sugiyama manner, left to right:
//! 1. the wire graph (a petgraph `DiGraph`, source node -> reading node), with the back edges
//!    of a depth-first search in document order set aside, so that a cyclic (invalid) document
//!    still lays out;
//! 2. columns by the longest path to a node that nobody reads (the outputs, on the right; a
//!    node that feeds several columns sits left of the leftmost one it feeds), so every wire
//!    goes left to right; a wire that spans several columns gets a point in each column between
//!    (it takes room there, so that the wire passes between nodes, not through them);
//! 3. the order inside each column by barycentre sweeps (each node at the mean place of the
//!    ports it is wired to, in the column to its right, then in the column to its left), port
//!    order counted, keeping the order with the fewest wire crossings seen;
//! 4. vertical places: each column's nodes as near the ports they are wired to as the order and
//!    the spacing allow (the least-squares answer, by pool-adjacent-violators), in sweeps.
//!
//! Sizes come from the caller (the editor measures its nodes; a thumbnail makes a node
//! taller); a node with none gets [`estimate_size`]. Columns are as wide as their widest node
//! and nodes of a column are stacked with a gap, so no two node rectangles overlap. Everything
//! iterates in document order with stable sorts: the same document and sizes give the same
//! positions.

use super::Doc;
use super::doc::{InPort, Input, NodeView};
use crate::catalog::Category;
use petgraph::graph::{DiGraph, NodeIndex};
use petgraph::visit::{DfsEvent, depth_first_search};
use std::collections::{BTreeMap, HashMap, HashSet};

/// Horizontal gap between columns (room for the wires' curves).
pub const GAP_X: f64 = 80.0;
/// Vertical gap between two nodes of a column.
pub const GAP_Y: f64 = 32.0;
/// Vertical room a wire passing through a column takes, and its gap to a neighbour.
const PASS_H: f64 = 8.0;
const PASS_GAP: f64 = 12.0;
/// Where a node's pin rows are, for an estimate of where a wire meets the node: the header's
/// height and one row's height (the editor's canvas, at its default style).
const HEADER: f64 = 34.0;
const ROW: f64 = 19.0;

/// Sizes (width, height) by node id, in canvas units.
pub type Sizes = BTreeMap<String, [f64; 2]>;

/// A node's size when the caller measured none: from its catalog ports and settings, with room
/// for a thumbnail under the pins (every node but an output shows one in the editor).
pub fn estimate_size(node: &NodeView) -> [f64; 2] {
    let def = node.def();
    let (ins, outs) = pin_rows(node);
    let settings = def.map_or(0, |d| d.settings.len());
    let rows = ins.max(outs) as f64;
    let body = settings as f64 * 22.0;
    let thumbnail = if def.is_some_and(|d| d.category == Category::Output) {
        0.0
    } else {
        56.0
    };
    let width = 200.0 + if settings > 0 { 140.0 } else { 0.0 };
    [width, HEADER + (rows * ROW).max(body) + 12.0 + thumbnail]
}

/// A node's input and output pin rows (at least one each): its catalog ports, or for a
/// placeholder (an unknown op) the inputs its JSON names and one output.
fn pin_rows(node: &NodeView) -> (usize, usize) {
    match node.def() {
        Some(d) => (d.inputs.len().max(1), d.outputs.len().max(1)),
        None => (node.inputs().len().max(1), 1),
    }
}

/// One wire between two nodes: source, its output row, reader, its input row.
#[derive(Clone, Copy, Debug)]
struct Wire {
    from: usize,
    out_row: usize,
    to: usize,
    in_row: usize,
}

/// What is placed in a column: a node (index into the laid-out nodes) or a wire passing.
#[derive(Clone, Copy, Debug)]
struct Item {
    node: Option<usize>,
    size: [f64; 2],
}

/// A wire's piece between two neighbouring columns: left item and the y of its end there
/// (relative to the item's top), right item likewise.
#[derive(Clone, Copy, Debug)]
struct Segment {
    left: usize,
    left_dy: f64,
    /// The end's place among the item's rows, as a fraction of one rank (for ordering).
    left_frac: f64,
    right: usize,
    right_dy: f64,
    right_frac: f64,
}

/// Positions (top-left corners) for every node of `doc` that is a JSON object, in document
/// order. `sizes` gives measured sizes by node id; missing ones are estimated.
pub fn arrange(doc: &Doc, sizes: Option<&Sizes>) -> Vec<(String, [f64; 2])> {
    let nodes: Vec<NodeView> = doc.nodes().filter(|n| n.json.is_object()).collect();
    if nodes.is_empty() {
        return Vec::new();
    }
    let index: HashMap<&str, usize> = nodes.iter().enumerate().map(|(i, n)| (n.id, i)).collect();
    let size: Vec<[f64; 2]> = nodes
        .iter()
        .map(|n| {
            sizes
                .and_then(|s| s.get(n.id))
                .copied()
                .filter(|s| s.iter().all(|x| x.is_finite() && *x >= 0.0))
                .unwrap_or_else(|| estimate_size(n))
        })
        .collect();
    let wires = wires(doc, &nodes, &index);
    let (g, forward) = acyclic(nodes.len(), &wires);
    let column = columns(&g);
    let layers = Layers::new(&nodes, &size, &column, &forward);
    let ranks = layers.order();
    let col_x = layers.column_x();
    let y = layers.place_y(&ranks);

    // Whole numbers from (0, 0), in document order.
    let top = (0..nodes.len()).map(|i| y[i]).fold(f64::INFINITY, f64::min);
    (0..nodes.len())
        .map(|i| {
            (
                nodes[i].id.to_owned(),
                [col_x[column[i]].round(), (y[i] - top).round()],
            )
        })
        .collect()
}

/// Step 1: the wire graph (one petgraph node per laid-out node, in order) without the back
/// edges of a depth-first search in document order nor self-loops, and the wires it keeps.
fn acyclic(nodes: usize, wires: &[Wire]) -> (DiGraph<(), usize>, Vec<Wire>) {
    let mut g: DiGraph<(), usize> = DiGraph::with_capacity(nodes, wires.len());
    let ix: Vec<NodeIndex> = (0..nodes).map(|_| g.add_node(())).collect();
    for (w, wire) in wires.iter().enumerate() {
        g.add_edge(ix[wire.from], ix[wire.to], w);
    }
    let mut back: HashSet<(NodeIndex, NodeIndex)> = HashSet::new();
    depth_first_search(&g, ix.iter().copied(), |e| {
        if let DfsEvent::BackEdge(a, b) = e {
            back.insert((a, b));
        }
    });
    let forward: Vec<Wire> = wires
        .iter()
        .copied()
        .filter(|w| !back.contains(&(ix[w.from], ix[w.to])) && w.from != w.to)
        .collect();
    g.retain_edges(|g, e| {
        let (a, b) = g
            .edge_endpoints(e)
            .unwrap_or((NodeIndex::end(), NodeIndex::end()));
        a != b && !back.contains(&(a, b))
    });
    (g, forward)
}

/// Step 2: each node's column, the longest path to a node nobody reads (0: the outputs).
fn columns(g: &DiGraph<(), usize>) -> Vec<usize> {
    let order = petgraph::algo::toposort(g, None).unwrap_or_else(|_| g.node_indices().collect());
    let mut column = vec![0usize; g.node_count()];
    for &n in order.iter().rev() {
        column[n.index()] = g
            .neighbors(n)
            .map(|m| column[m.index()] + 1)
            .max()
            .unwrap_or(0);
    }
    column
}

/// The layered drawing: what each column holds (the nodes, then a passing point for each
/// column a long wire crosses) and the wires' pieces between neighbouring columns.
struct Layers {
    items: Vec<Item>,
    /// Each item's column.
    column: Vec<usize>,
    segments: Vec<Segment>,
    /// Segments by the column of their right end (between column c + 1 and c).
    between: Vec<Vec<usize>>,
}

impl Layers {
    fn new(nodes: &[NodeView], size: &[[f64; 2]], column: &[usize], forward: &[Wire]) -> Layers {
        let columns = column.iter().copied().max().unwrap_or(0) + 1;
        let mut items: Vec<Item> = (0..nodes.len())
            .map(|i| Item {
                node: Some(i),
                size: size[i],
            })
            .collect();
        let mut item_column: Vec<usize> = column.to_vec();
        let rows = |i: usize, input: bool| -> usize {
            let (ins, outs) = pin_rows(&nodes[i]);
            if input { ins } else { outs }
        };
        let mut segments: Vec<Segment> = Vec::new();
        for w in forward {
            let out_dy = HEADER + (w.out_row as f64 + 0.5) * ROW;
            let in_dy = HEADER + (w.in_row as f64 + 0.5) * ROW;
            let out_frac = (w.out_row as f64 + 0.5) / rows(w.from, false) as f64;
            let in_frac = (w.in_row as f64 + 0.5) / rows(w.to, true) as f64;
            let mut left = w.from;
            let (mut left_dy, mut left_frac) = (out_dy, out_frac);
            for c in (column[w.to] + 1..column[w.from]).rev() {
                let pass = items.len();
                items.push(Item {
                    node: None,
                    size: [0.0, PASS_H],
                });
                item_column.push(c);
                segments.push(Segment {
                    left,
                    left_dy,
                    left_frac,
                    right: pass,
                    right_dy: PASS_H / 2.0,
                    right_frac: in_frac,
                });
                left = pass;
                left_dy = PASS_H / 2.0;
                left_frac = in_frac;
            }
            segments.push(Segment {
                left,
                left_dy,
                left_frac,
                right: w.to,
                right_dy: in_dy,
                right_frac: in_frac,
            });
        }
        let mut between: Vec<Vec<usize>> = vec![Vec::new(); columns];
        for (s, seg) in segments.iter().enumerate() {
            between[item_column[seg.right]].push(s);
        }
        Layers {
            items,
            column: item_column,
            segments,
            between,
        }
    }

    fn columns(&self) -> usize {
        self.between.len()
    }

    /// Step 3: the order inside the columns (items by rank), the fewest crossings seen over
    /// barycentre sweeps from the outputs leftwards and back.
    fn order(&self) -> Vec<Vec<usize>> {
        let mut ranks: Vec<Vec<usize>> = vec![Vec::new(); self.columns()];
        for (i, &c) in self.column.iter().enumerate() {
            ranks[c].push(i);
        }
        let mut rank = vec![0usize; self.items.len()];
        set_ranks(&ranks, &mut rank);
        let mut best = (self.crossings(&rank), ranks.clone());
        for round in 0..12 {
            self.sweep(&mut ranks, &mut rank, round % 2 == 0);
            let n = self.crossings(&rank);
            if n < best.0 {
                best = (n, ranks.clone());
            }
            if best.0 == 0 {
                break;
            }
        }
        best.1
    }

    /// Wire crossings between every two neighbouring columns, ports counted.
    fn crossings(&self, rank: &[usize]) -> usize {
        self.between
            .iter()
            .map(|segs| {
                let mut ends: Vec<(f64, f64)> = segs
                    .iter()
                    .map(|&s| {
                        let g = &self.segments[s];
                        (
                            rank[g.left] as f64 + g.left_frac,
                            rank[g.right] as f64 + g.right_frac,
                        )
                    })
                    .collect();
                ends.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
                let mut rights: Vec<f64> = ends.into_iter().map(|e| e.1).collect();
                inversions(&mut rights)
            })
            .sum()
    }

    /// One sweep: each column sorted by the barycentre of its items' ends in the column on its
    /// right (`leftwards`) or on its left.
    fn sweep(&self, ranks: &mut [Vec<usize>], rank: &mut [usize], leftwards: bool) {
        let columns = self.columns();
        let cols: Vec<usize> = if leftwards {
            (1..columns).collect()
        } else {
            (0..columns.saturating_sub(1)).rev().collect()
        };
        for c in cols {
            let mut sum: HashMap<usize, (f64, f64)> = HashMap::new();
            let segs = if leftwards {
                &self.between[c - 1]
            } else {
                &self.between[c]
            };
            for &s in segs {
                let g = &self.segments[s];
                let (own, other, frac) = if leftwards {
                    (g.left, g.right, g.right_frac)
                } else {
                    (g.right, g.left, g.left_frac)
                };
                let e = sum.entry(own).or_insert((0.0, 0.0));
                e.0 += rank[other] as f64 + frac;
                e.1 += 1.0;
            }
            let key = |i: usize, r: usize| match sum.get(&i) {
                Some((s, n)) => s / n,
                // Nothing wired on that side: it keeps its place.
                None => r as f64 + 0.5,
            };
            let mut keyed: Vec<(f64, usize)> = ranks[c]
                .iter()
                .enumerate()
                .map(|(r, &i)| (key(i, r), i))
                .collect();
            keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
            ranks[c] = keyed.into_iter().map(|(_, i)| i).collect();
            for (r, &i) in ranks[c].iter().enumerate() {
                rank[i] = r;
            }
        }
    }

    /// Step 4, x: columns as wide as their widest node, the outputs' column on the right.
    fn column_x(&self) -> Vec<f64> {
        let columns = self.columns();
        let mut width = vec![0f64; columns];
        for (i, it) in self.items.iter().enumerate() {
            width[self.column[i]] = width[self.column[i]].max(it.size[0]);
        }
        let mut col_x = vec![0f64; columns];
        let mut x = 0.0;
        for c in (0..columns).rev() {
            col_x[c] = x;
            x += width[c] + GAP_X;
        }
        col_x
    }

    /// Step 4, y: stacked first, then each column pulled towards what it is wired to, in
    /// sweeps.
    fn place_y(&self, ranks: &[Vec<usize>]) -> Vec<f64> {
        let mut y = vec![0f64; self.items.len()];
        for col in ranks {
            let mut at = 0.0;
            for (k, &i) in col.iter().enumerate() {
                if k > 0 {
                    at += gap(&self.items[col[k - 1]], &self.items[i]);
                }
                y[i] = at;
                at += self.items[i].size[1];
            }
        }
        let columns = self.columns();
        for c in 1..columns {
            self.pull(ranks, &mut y, c, false);
        }
        for round in 0..4 {
            if round % 2 == 0 {
                for c in (0..columns).rev() {
                    self.pull(ranks, &mut y, c, true);
                }
            } else {
                for c in 0..columns {
                    self.pull(ranks, &mut y, c, true);
                }
            }
        }
        y
    }

    /// Column `c`'s items as near the ends they are wired to (in the column on the right, and
    /// on the left too if `both`) as the order and the gaps allow: the least-squares answer.
    fn pull(&self, ranks: &[Vec<usize>], y: &mut [f64], c: usize, both: bool) {
        let mut sum: HashMap<usize, (f64, f64)> = HashMap::new();
        let mut add = |own: usize, own_dy: f64, other_y: f64| {
            let e = sum.entry(own).or_insert((0.0, 0.0));
            e.0 += other_y - own_dy;
            e.1 += 1.0;
        };
        if c > 0 {
            for &s in &self.between[c - 1] {
                let g = &self.segments[s];
                add(g.left, g.left_dy, y[g.right] + g.right_dy);
            }
        }
        if both {
            for &s in &self.between[c] {
                let g = &self.segments[s];
                add(g.right, g.right_dy, y[g.left] + g.left_dy);
            }
        }
        let col = &ranks[c];
        // Shift out the gaps, pool adjacent violators, shift back. An item wired to nothing
        // keeps its place.
        let mut offset = vec![0f64; col.len()];
        for k in 1..col.len() {
            let (a, b) = (&self.items[col[k - 1]], &self.items[col[k]]);
            offset[k] = offset[k - 1] + a.size[1] + gap(a, b);
        }
        let target: Vec<(f64, f64)> = col
            .iter()
            .enumerate()
            .map(|(k, &i)| match sum.get(&i) {
                Some((s, n)) => (s / n - offset[k], 1.0),
                None => (y[i] - offset[k], 0.25),
            })
            .collect();
        let z = isotonic(&target);
        for (k, &i) in col.iter().enumerate() {
            y[i] = z[k] + offset[k];
        }
    }
}

/// Each item's rank from the columns' orders.
fn set_ranks(ranks: &[Vec<usize>], rank: &mut [usize]) {
    for col in ranks {
        for (r, &i) in col.iter().enumerate() {
            rank[i] = r;
        }
    }
}

/// The vertical gap between two neighbours of a column.
fn gap(a: &Item, b: &Item) -> f64 {
    if a.node.is_some() && b.node.is_some() {
        GAP_Y
    } else {
        PASS_GAP
    }
}

/// Every wire between laid-out nodes, in document order (reader, then its input rows).
fn wires(doc: &Doc, nodes: &[NodeView], index: &HashMap<&str, usize>) -> Vec<Wire> {
    let mut out = Vec::new();
    for (to, n) in nodes.iter().enumerate() {
        let ports: Vec<String> = match n.def() {
            Some(d) => {
                let mut p: Vec<String> = d.inputs.iter().map(|i| i.name.to_owned()).collect();
                for (name, _) in n.inputs() {
                    if !p.iter().any(|q| q == name) {
                        p.push(name.to_owned());
                    }
                }
                p
            }
            None => n.inputs().into_iter().map(|(k, _)| k.to_owned()).collect(),
        };
        for (in_row, port) in ports.iter().enumerate() {
            let Some(Input::Wire(w)) = doc.input(&InPort::new(n.id, port.as_str())) else {
                continue;
            };
            let Some(&from) = index.get(w.node.as_str()) else {
                continue;
            };
            let out_row = match (&w.port, nodes[from].def()) {
                (Some(p), Some(d)) => d.outputs.iter().position(|o| o.name == p).unwrap_or(0),
                _ => 0,
            };
            out.push(Wire {
                from,
                out_row,
                to,
                in_row,
            });
        }
    }
    out
}

/// How many pairs `i < j` have `v[i] > v[j]` (merge sort; `v` ends sorted).
fn inversions(v: &mut [f64]) -> usize {
    if v.len() < 2 {
        return 0;
    }
    let mid = v.len() / 2;
    let mut n = inversions(&mut v[..mid]) + inversions(&mut v[mid..]);
    let mut merged = Vec::with_capacity(v.len());
    let (mut i, mut j) = (0, mid);
    while i < mid && j < v.len() {
        if v[j] < v[i] {
            n += mid - i;
            merged.push(v[j]);
            j += 1;
        } else {
            merged.push(v[i]);
            i += 1;
        }
    }
    merged.extend_from_slice(&v[i..mid]);
    merged.extend_from_slice(&v[j..]);
    v.copy_from_slice(&merged);
    n
}

/// Weighted isotonic regression (non-decreasing) of `(target, weight)` by pool adjacent
/// violators: the non-decreasing sequence nearest the targets in weighted least squares.
fn isotonic(t: &[(f64, f64)]) -> Vec<f64> {
    // Blocks: (mean, weight, count).
    let mut blocks: Vec<(f64, f64, usize)> = Vec::with_capacity(t.len());
    for &(v, w) in t {
        blocks.push((v, w, 1));
        while blocks.len() > 1 {
            let (b, a) = (blocks[blocks.len() - 1], blocks[blocks.len() - 2]);
            if a.0 <= b.0 {
                break;
            }
            let w = a.1 + b.1;
            let mean = if w > 0.0 {
                (a.0 * a.1 + b.0 * b.1) / w
            } else {
                (a.0 + b.0) / 2.0
            };
            blocks.pop();
            if let Some(last) = blocks.last_mut() {
                *last = (mean, w, a.2 + b.2);
            }
        }
    }
    blocks
        .into_iter()
        .flat_map(|(m, _, n)| std::iter::repeat_n(m, n))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inversions_count_pairs_out_of_order() {
        assert_eq!(inversions(&mut [1.0, 2.0, 3.0]), 0);
        assert_eq!(inversions(&mut [3.0, 2.0, 1.0]), 3);
        assert_eq!(inversions(&mut [2.0, 1.0, 3.0, 0.5]), 4);
    }

    #[test]
    fn isotonic_pools_violators() {
        assert_eq!(
            isotonic(&[(1.0, 1.0), (3.0, 1.0), (2.0, 1.0)]),
            [1.0, 2.5, 2.5]
        );
        assert_eq!(isotonic(&[(0.0, 1.0), (1.0, 1.0)]), [0.0, 1.0]);
    }
}
