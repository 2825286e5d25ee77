//! The add-node search: fuzzy matching over the catalog's names, categories and docs (the
//! catalog is the only list of nodes), optionally filtered to nodes that accept a dropped wire.

use eframe::egui::{self, Key, RichText, Ui};
use matgraph_graph::Type;
use matgraph_graph::catalog::{self, Category, NodeDef, OutputType, PortType};
use matgraph_graph::types::{Conversion, conversion};

/// A dropped wire's end: nodes offered must take it.
#[derive(Copy, Clone, Debug)]
pub enum WireFilter {
    /// A wire from an output of this type (`None`: not known yet) wants an input.
    FromOutput(Option<Type>),
    /// A wire into an input of this type (`None`: generic) wants an output.
    IntoInput(Option<Type>),
}

pub fn category_name(c: Category) -> &'static str {
    match c {
        Category::Input => "input",
        Category::Constant => "constant",
        Category::Math => "math",
        Category::Vector => "vector",
        Category::Texture => "texture",
        Category::Lighting => "lighting",
        Category::Output => "output",
        Category::Graph => "graph",
        Category::Utility => "utility",
    }
}

/// Whether a value of type `from` may enter a port typed `port`.
fn port_takes(port: PortType, from: Option<Type>) -> bool {
    let Some(from) = from else {
        return true;
    };
    match port {
        PortType::Concrete(t) => conversion(from, t) != Conversion::Error,
        PortType::Generic | PortType::Generic3 => from.is_vector_or_scalar() && !from.is_resource(),
        PortType::Any => !from.is_resource(),
    }
}

/// The input of `def` a wire of type `from` would go into (the first that takes it).
pub fn input_for(def: &NodeDef, from: Option<Type>) -> Option<usize> {
    def.inputs.iter().position(|i| port_takes(i.ty, from))
}

/// The output of `def` that can feed a port of type `to`.
pub fn output_for(def: &NodeDef, to: Option<Type>) -> Option<usize> {
    def.outputs.iter().position(|o| match (o.ty, to) {
        (_, None) => true,
        (OutputType::Concrete(t), Some(to)) => conversion(t, to) != Conversion::Error,
        // A generic or computed output's type is known only once connected: offer it for
        // any value port.
        (_, Some(to)) => !to.is_resource(),
    })
}

fn accepts(def: &NodeDef, filter: Option<WireFilter>) -> bool {
    match filter {
        None => true,
        Some(WireFilter::FromOutput(t)) => input_for(def, t).is_some(),
        Some(WireFilter::IntoInput(t)) => output_for(def, t).is_some(),
    }
}

/// How well `query` matches `def` (higher is better); `None`: not at all. Name matches beat
/// category matches beat documentation matches; within the name, a prefix beats a substring
/// beats a subsequence (`bp` finds `blinn_phong`).
pub fn score(def: &NodeDef, query: &str) -> Option<i32> {
    let q = query.trim().to_lowercase();
    if q.is_empty() {
        return Some(0);
    }
    let name = def.op;
    if name == q {
        return Some(1000);
    }
    if name.starts_with(&q) {
        return Some(900 - name.len() as i32);
    }
    // Words of the name (`normal_unpack`: "normal", "unpack"), each starting a match.
    let initials: String = name.split('_').filter_map(|w| w.chars().next()).collect();
    if initials.starts_with(&q) {
        return Some(850);
    }
    if name.contains(&q) {
        return Some(800 - name.len() as i32);
    }
    if is_subsequence(&q, name) {
        return Some(600 - name.len() as i32);
    }
    if category_name(def.category).contains(&q) {
        return Some(400);
    }
    if def.doc.to_lowercase().contains(&q) {
        return Some(200);
    }
    None
}

fn is_subsequence(needle: &str, hay: &str) -> bool {
    let mut it = hay.chars();
    needle.chars().all(|c| it.any(|h| h == c))
}

/// The catalog's nodes matching `query` (and the filter), best first.
pub fn results(query: &str, filter: Option<WireFilter>) -> Vec<&'static NodeDef> {
    let mut found: Vec<(i32, &'static NodeDef)> = catalog::all()
        .iter()
        .filter(|d| accepts(d, filter))
        .filter_map(|d| score(d, query).map(|s| (s, *d)))
        .collect();
    // Stable: equal scores keep catalog order (grouped by category).
    found.sort_by_key(|&(score, _)| std::cmp::Reverse(score));
    found.into_iter().map(|(_, d)| d).collect()
}

/// The search box's state (one per canvas: only one search is open at a time).
#[derive(Default)]
pub struct Search {
    pub query: String,
    pub selected: usize,
    /// Focus the text field on the next show (a newly opened popup).
    pub focus: bool,
}

impl Search {
    pub fn reset(&mut self) {
        self.query.clear();
        self.selected = 0;
        self.focus = true;
    }

    /// Shows the search field and its results; returns the op chosen (click or Enter).
    pub fn show(&mut self, ui: &mut Ui, filter: Option<WireFilter>) -> Option<String> {
        let field = ui.add(
            egui::TextEdit::singleline(&mut self.query)
                .hint_text("search nodes")
                .desired_width(220.0)
                .id_salt("node search"),
        );
        if self.focus || !field.has_focus() && self.query.is_empty() {
            field.request_focus();
            self.focus = false;
        }
        if field.changed() {
            self.selected = 0;
        }
        let found = results(&self.query, filter);
        let (down, up, enter) = ui.input(|i| {
            (
                i.key_pressed(Key::ArrowDown),
                i.key_pressed(Key::ArrowUp),
                i.key_pressed(Key::Enter),
            )
        });
        if down {
            self.selected = (self.selected + 1).min(found.len().saturating_sub(1));
        }
        if up {
            self.selected = self.selected.saturating_sub(1);
        }
        let mut chosen = None;
        if enter && let Some(d) = found.get(self.selected) {
            chosen = Some(d.op.to_owned());
        }
        egui::ScrollArea::vertical()
            .max_height(320.0)
            .id_salt("node search results")
            .show(ui, |ui| {
                for (i, def) in found.iter().enumerate().take(40) {
                    ui.horizontal(|ui| {
                        let r = ui
                            .selectable_label(i == self.selected, def.op)
                            .on_hover_text(def.doc);
                        ui.label(RichText::new(category_name(def.category)).small().weak());
                        if r.clicked() {
                            chosen = Some(def.op.to_owned());
                        }
                    });
                }
                if found.is_empty() {
                    ui.label(RichText::new("no node matches").weak());
                }
            });
        chosen
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_beat_docs_and_initials_find_words() {
        assert_eq!(results("lambert", None)[0].op, "lambert");
        assert_eq!(results("bp", None)[0].op, "blinn_phong");
        assert_eq!(results("nu", None)[0].op, "normal_unpack");
        assert!(results("zzzz", None).is_empty());
    }

    #[test]
    fn a_texture_wire_is_offered_only_to_nodes_that_sample() {
        let found = results("", Some(WireFilter::FromOutput(Some(Type::Texture2d))));
        assert!(found.iter().any(|d| d.op == "texture_sample"));
        assert!(!found.iter().any(|d| d.op == "lambert"));
    }
}
