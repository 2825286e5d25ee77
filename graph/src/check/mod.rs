//! Resolution and type checking: document -> typed IR.
//!
//! Sources are resolved to edges, the graph is checked for cycles and dead nodes with petgraph,
//! then each live node is lowered in topological order: its sources are looked up, its generic
//! ports unified, every input converted by the section 2 rules (with their warnings), and its
//! definition's `lower` called. A node whose inputs failed is skipped without further noise, so
//! every independent error is reported once.
//!
//! The node catalog ([`catalog`]: every node kind's ports, settings and `lower`) lives in this
//! folder (`check/catalog/`), with the checking that reads it.

pub mod auto;

use crate::catalog::{self, NodeDef, OutputKind, PortDefault, PortType};
use crate::diag::{Code, Diagnostic, Diagnostics, codes};
use crate::format::{Document, NodeDecl, SourceDecl};
use crate::ir::{Handle, Op};
use crate::lower::{Builder, NodeCtx, Problem};
use crate::source::{parse_ref, parse_swizzle};
use crate::types::{Conversion, Elem, Type, conversion};
use crate::{Material, Narrowing, Roots};
use petgraph::graph::{DiGraph, NodeIndex};
use std::collections::HashMap;

/// A resolved source before conversion to its port.
enum Resolved {
    Value(Handle),
    /// Literal components; takes the port's precision.
    Literal(Vec<f64>),
    Bool(bool),
}

struct NodeInfo<'d> {
    decl: &'d NodeDecl,
    def: &'static NodeDef,
}

pub fn check(doc: &Document) -> (Option<Material>, Diagnostics) {
    let mut diags = Diagnostics::default();
    let nodes: Vec<NodeInfo> = doc
        .nodes
        .iter()
        .filter_map(|decl| catalog::lookup(&decl.op).map(|def| NodeInfo { decl, def }))
        .collect();
    let index: HashMap<&str, usize> = nodes
        .iter()
        .enumerate()
        .map(|(i, n)| (n.decl.id.as_str(), i))
        .collect();
    let props: HashMap<&str, usize> = doc
        .properties
        .iter()
        .enumerate()
        .map(|(i, p)| (p.name.as_str(), i))
        .collect();

    // Edges, and structural checks of every source (dead nodes included).
    let mut graph: DiGraph<usize, ()> = DiGraph::with_capacity(nodes.len(), nodes.len());
    for i in 0..nodes.len() {
        graph.add_node(i);
    }
    // Per node, the ports whose sources were found broken (and reported) here.
    let mut broken: Vec<Vec<&str>> = vec![Vec::new(); nodes.len()];
    for (i, n) in nodes.iter().enumerate() {
        for (port, src) in &n.decl.inputs {
            let SourceDecl::Ref(s) = src else { continue };
            // Pointers are built only for diagnostics: most inputs never need one.
            let err = |code, msg: String| {
                Diagnostic::error(code, msg)
                    .at(n.decl.input_pointer(port))
                    .node(&n.decl.id)
                    .port(port)
            };
            match parse_ref(s) {
                Err(e) => {
                    diags.push(err(codes::UNKNOWN_NODE, format!("bad source `{s}`: {e}")));
                    broken[i].push(port);
                }
                Ok(r) if r.property => {
                    if doc.unreadable.properties.contains(r.name) {
                        broken[i].push(port);
                    } else if !props.contains_key(r.name) {
                        let names: Vec<&str> =
                            doc.properties.iter().map(|p| p.name.as_str()).collect();
                        let mut d = err(
                            codes::UNKNOWN_PROPERTY,
                            format!("no property `{}` is declared", r.name),
                        );
                        if let Some(best) = crate::format::closest(r.name, &names) {
                            d = d.note(format!("did you mean `@{best}`?"));
                        }
                        diags.push(d);
                        broken[i].push(port);
                    }
                }
                Ok(r) => match index.get(r.name) {
                    Some(&j) => {
                        graph.add_edge(NodeIndex::new(j), NodeIndex::new(i), ());
                    }
                    None => {
                        let declared = doc.nodes.iter().any(|d| d.id == r.name)
                            || doc.unreadable.nodes.contains(r.name);
                        if !declared {
                            let names: Vec<&str> =
                                nodes.iter().map(|n| n.decl.id.as_str()).collect();
                            let mut d = err(
                                codes::UNKNOWN_NODE,
                                format!("no node `{}` in this material", r.name),
                            );
                            if let Some(best) = crate::format::closest(r.name, &names) {
                                d = d.note(format!("did you mean `{best}`?"));
                            }
                            diags.push(d);
                        }
                        broken[i].push(port);
                    }
                },
            }
        }
    }

    // Cycles: every strongly connected component with more than one node, or a self loop.
    let mut on_cycle = vec![false; nodes.len()];
    for scc in petgraph::algo::kosaraju_scc(&graph) {
        let self_loop = scc.len() == 1 && graph.contains_edge(scc[0], scc[0]);
        if scc.len() > 1 || self_loop {
            let mut members: Vec<usize> = scc.iter().map(|ix| graph[*ix]).collect();
            members.sort_unstable();
            let names: Vec<&str> = members.iter().map(|&m| nodes[m].decl.id.as_str()).collect();
            let first = &nodes[members[0]].decl;
            diags.push(
                Diagnostic::error(
                    codes::CYCLE,
                    format!(
                        "the graph has a cycle through {}",
                        names
                            .iter()
                            .map(|n| format!("`{n}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
                .at(first.pointer())
                .node(&first.id)
                .note("a material is a DAG: break the cycle by removing one of these connections"),
            );
            for m in members {
                on_cycle[m] = true;
            }
        }
    }

    // Outputs: one of each kind at most.
    let mut outputs: Vec<usize> = Vec::new();
    for kind in [OutputKind::Surface, OutputKind::Vertex] {
        let of_kind: Vec<usize> = (0..nodes.len())
            .filter(|&i| nodes[i].def.output == kind)
            .collect();
        if of_kind.len() > 1 {
            for &extra in &of_kind[1..] {
                let d = nodes[extra].decl;
                diags.push(
                    Diagnostic::error(
                        codes::OUTPUTS,
                        format!(
                            "a second `{}` node (the first is `{}`)",
                            d.op, nodes[of_kind[0]].decl.id
                        ),
                    )
                    .at(d.pointer())
                    .node(&d.id),
                );
            }
        }
        outputs.extend(of_kind.first());
    }
    let outputs_unknown = doc.unreadable.all_nodes || !doc.unreadable.nodes.is_empty();
    if outputs.is_empty() && !outputs_unknown {
        diags.push(
            Diagnostic::error(codes::OUTPUTS, "the material has no output node")
                .at("/nodes")
                .note("add a `surface_output` node (and optionally a `vertex_output`)"),
        );
    }

    // Liveness: what reaches an output (reverse search from the outputs, no recursion).
    let mut live = vec![false; nodes.len()];
    let mut stack: Vec<NodeIndex> = outputs.iter().map(|&i| NodeIndex::new(i)).collect();
    while let Some(ix) = stack.pop() {
        if std::mem::replace(&mut live[ix.index()], true) {
            continue;
        }
        stack.extend(graph.neighbors_directed(ix, petgraph::Direction::Incoming));
    }
    for (i, n) in nodes.iter().enumerate() {
        if !live[i] && n.def.output == OutputKind::None {
            diags.push(
                Diagnostic::warning(
                    codes::DEAD_NODE,
                    format!(
                        "node `{}` does not reach an output; it generates no code",
                        n.decl.id
                    ),
                )
                .at(n.decl.pointer())
                .at_key()
                .node(&n.decl.id),
            );
        }
    }

    // Lower live nodes in topological order.
    let order: Vec<usize> = match petgraph::algo::toposort(&graph, None) {
        Ok(o) => o.into_iter().map(|ix| graph[ix]).collect(),
        Err(_) => Vec::new(), // cycles were reported above
    };
    let defs: Vec<&'static NodeDef> = nodes.iter().map(|n| n.def).collect();
    let mut b = Builder::default();
    b.module.nodes = nodes.iter().map(|n| n.decl.id.clone()).collect();
    let mut roots = Roots::default();
    let mut node_outputs: Vec<Option<Vec<Option<Handle>>>> = vec![None; nodes.len()];
    let mut raw = Vec::new();
    for i in order {
        if !live[i] || on_cycle[i] {
            continue;
        }
        let info = &nodes[i];
        b.begin_node(i as u32);
        if let Some(outs) = lower_node(
            info,
            &defs,
            &index,
            &props,
            doc,
            &node_outputs,
            &mut b,
            &mut roots,
            &mut raw,
            &broken[i],
        ) {
            node_outputs[i] = Some(outs);
        }
        for p in std::mem::take(&mut b.problems) {
            let d = match p {
                Problem::Internal(e) => Diagnostic::error(
                    codes::INTERNAL,
                    format!(
                        "internal compiler error while lowering `{}`: {e}",
                        info.decl.id
                    ),
                )
                .note("this is a matgraph bug; please report it with this material"),
                Problem::NotFinite(e) => Diagnostic::error(
                    codes::NOT_FINITE,
                    format!(
                        "node `{}` computes a constant that is not finite: {e}",
                        info.decl.id
                    ),
                ),
            };
            raw.push(d.at(info.decl.pointer()).node(&info.decl.id));
        }
    }
    for d in raw {
        diags.push(d);
    }

    // Stages: what feeds vertex_output runs per vertex, and must not need the fragment stage.
    let narrowings = std::mem::take(&mut b.narrowings);
    let auto_methods = std::mem::take(&mut b.auto_methods);
    let module = b.module;
    let vertex_roots: Vec<Handle> = roots
        .vertex_position
        .iter()
        .chain(roots.vertex_normal.iter())
        .copied()
        .collect();
    let in_vertex = module.reachable(vertex_roots);
    let mut reported = std::collections::HashSet::new();
    for (i, e) in module.exprs.iter().enumerate() {
        if in_vertex[i]
            && let Op::Unary(u, _) = e.op
            && u.needs_derivatives()
            && reported.insert(e.origin.node)
        {
            let n = nodes[e.origin.node as usize].decl;
            diags.push(
                        Diagnostic::error(codes::STAGE, format!("node `{}` needs screen-space derivatives, which only the fragment stage has, but it feeds `vertex_output`", n.id))
                            .at(n.pointer())
                            .node(&n.id),
                    );
        }
    }

    // A property is used when a live expression reads it (a `@name` source, a `property` node,
    // or a texture sample); reads that lowering dropped (specular under unlit, say) do not count.
    let live = module.reachable(roots.handles());
    let mut used_props = vec![false; doc.properties.len()];
    for (i, e) in module.exprs.iter().enumerate() {
        match e.op {
            Op::Property(p) if live[i] => used_props[p as usize] = true,
            Op::Sample { texture, .. } if live[i] => used_props[texture as usize] = true,
            _ => {}
        }
    }
    // With errors, lowering stopped early: "unused" would be a guess, so say nothing.
    let lowering_complete = !diags.has_errors();
    for (i, p) in doc.properties.iter().enumerate() {
        if !used_props[i] && lowering_complete {
            diags.push(
                Diagnostic::warning(
                    codes::UNUSED_PROPERTY,
                    format!(
                        "property `{}` is not used; it is left out of the shader",
                        p.name
                    ),
                )
                .at(p.pointer())
                .at_key(),
            );
        }
    }

    if diags.has_errors() {
        return (None, diags);
    }
    let outputs = node_outputs
        .iter()
        .zip(&nodes)
        .map(|(outs, n)| {
            outs.iter()
                .flatten()
                .zip(n.def.outputs)
                .filter_map(|(h, def)| h.map(|h| (def.name, h)))
                .collect()
        })
        .collect();
    let material = Material {
        name: doc.name.clone().unwrap_or_default(),
        narrowings,
        auto_methods,
        outputs,
        tests: doc.tests.clone(),
        properties: doc.properties.clone(),
        used_properties: used_props,
        module,
        roots,
        spans: doc.spans.clone(),
    };
    (Some(material), diags)
}

#[allow(clippy::too_many_arguments)]
fn lower_node(
    info: &NodeInfo,
    defs: &[&'static NodeDef],
    index: &HashMap<&str, usize>,
    props: &HashMap<&str, usize>,
    doc: &Document,
    node_outputs: &[Option<Vec<Option<Handle>>>],
    b: &mut Builder,
    roots: &mut Roots,
    diags: &mut Vec<Diagnostic>,
    reported: &[&str],
) -> Option<Vec<Option<Handle>>> {
    let (decl, def) = (info.decl, info.def);
    let mut failed = false;
    let mut resolved: Vec<Option<Resolved>> = Vec::with_capacity(def.inputs.len());
    for port in def.inputs {
        let src = decl
            .inputs
            .iter()
            .find(|(p, _)| p == port.name)
            .map(|(_, s)| s);
        let err = |code, msg: String| {
            Diagnostic::error(code, msg)
                .at(decl.input_pointer(port.name))
                .node(&decl.id)
                .port(port.name)
        };
        let r = match src {
            Some(SourceDecl::Number(x)) => Some(Resolved::Literal(vec![*x])),
            Some(SourceDecl::Array(v)) => Some(Resolved::Literal(v.clone())),
            Some(SourceDecl::Bool(v)) => Some(Resolved::Bool(*v)),
            Some(SourceDecl::Ref(s)) => {
                match resolve_ref(s, index, props, doc, node_outputs, defs, b) {
                    Ok(Some(h)) => Some(Resolved::Value(h)),
                    Ok(None) => {
                        failed = true; // the source node failed and was reported
                        None
                    }
                    Err((code, msg)) => {
                        if !reported.contains(&port.name) {
                            diags.push(err(code, msg));
                        }
                        failed = true;
                        None
                    }
                }
            }
            None => {
                match port.default {
                    PortDefault::Required => {
                        diags.push(
                        Diagnostic::error(codes::MISSING_INPUT, format!("input `{}` of `{}` node `{}` is not connected and has no default", port.name, def.op, decl.id))
                            .at(decl.pointer())
                            .node(&decl.id)
                            .port(port.name),
                    );
                        failed = true;
                        None
                    }
                    PortDefault::Optional => None,
                    PortDefault::Value(v) => Some(Resolved::Literal(v.to_vec())),
                    PortDefault::Input(input) => Some(Resolved::Value(b.input(input))),
                }
            }
        };
        resolved.push(r);
    }
    // Unify the generic ports: narrowest connected vector width, widest precision.
    let generic_ports: Vec<usize> = (0..def.inputs.len())
        .filter(|&i| matches!(def.inputs[i].ty, PortType::Generic | PortType::Generic3))
        .collect();
    if failed {
        // A generic port's source failed: its type is unknown, so the other generic ports cannot
        // be unified; concrete ports are still checked below, so their errors show too.
        for &i in &generic_ports {
            resolved[i] = None;
        }
    }
    let generic = if generic_ports.is_empty() || failed {
        None
    } else {
        let mut width: Option<u8> = None;
        let mut elem: Option<Elem> = None;
        for &i in &generic_ports {
            let (w, e) = match &resolved[i] {
                Some(Resolved::Value(h)) => {
                    let t = b.ty(*h);
                    if !t.is_numeric_vector() {
                        diags.push(
                            Diagnostic::error(
                                codes::TYPE_MISMATCH,
                                format!(
                                    "input `{}` takes a numeric scalar or vector, found {t}",
                                    def.inputs[i].name
                                ),
                            )
                            .at(decl.input_pointer(def.inputs[i].name))
                            .node(&decl.id)
                            .port(def.inputs[i].name),
                        );
                        return None;
                    }
                    (t.width().unwrap_or(1), t.elem())
                }
                Some(Resolved::Literal(v)) => (v.len() as u8, None),
                Some(Resolved::Bool(_)) => {
                    diags.push(
                        Diagnostic::error(
                            codes::TYPE_MISMATCH,
                            format!(
                                "input `{}` takes a number, not a boolean",
                                def.inputs[i].name
                            ),
                        )
                        .at(decl.input_pointer(def.inputs[i].name))
                        .node(&decl.id)
                        .port(def.inputs[i].name),
                    );
                    return None;
                }
                None => continue,
            };
            if w > 1 {
                width = Some(width.map_or(w, |cur| cur.min(w)));
            }
            if let Some(e) = e {
                elem = Some(elem.map_or(e, |cur| cur.widest(e)));
            }
        }
        let mut elem = elem.unwrap_or(Elem::Float);
        if def.float_only && elem == Elem::Int {
            elem = Elem::Float;
        }
        let width = if generic_ports
            .iter()
            .any(|&i| def.inputs[i].ty == PortType::Generic3)
        {
            3
        } else {
            width.unwrap_or(1)
        };
        Some(Type::vector(elem, width))
    };

    // Convert every input to its port type.
    let mut inputs = Vec::with_capacity(def.inputs.len());
    for (i, port) in def.inputs.iter().enumerate() {
        let Some(r) = resolved[i].take() else {
            inputs.push(None);
            continue;
        };
        let target = match port.ty {
            PortType::Concrete(t) => Some(t),
            PortType::Generic | PortType::Generic3 => generic,
            PortType::Any => None,
        };
        let err = |code, msg: String| {
            Diagnostic::error(code, msg)
                .at(decl.input_pointer(port.name))
                .node(&decl.id)
                .port(port.name)
        };
        let h = match (r, target) {
            (Resolved::Bool(v), Some(t)) if t.elem() == Some(Elem::Bool) => {
                b.lit(t, &[f64::from(u8::from(v))])
            }
            (Resolved::Bool(v), None) => b.lit(Type::BOOL, &[f64::from(u8::from(v))]),
            (Resolved::Bool(_), Some(t)) => {
                diags.push(err(
                    codes::TYPE_MISMATCH,
                    format!("`{}` takes {t}, not a boolean", port.name),
                ));
                {
                    failed = true;
                    inputs.push(None);
                    continue;
                }
            }
            (Resolved::Literal(v), target) => {
                let natural = Type::vector(Elem::Float, v.len() as u8);
                let Some(t) = target else {
                    inputs.push(Some(b.lit(natural, &v)));
                    continue;
                };
                if t.is_resource() {
                    diags.push(err(
                        codes::TYPE_MISMATCH,
                        format!("`{}` takes a {t} property, not a literal", port.name),
                    ));
                    {
                        failed = true;
                        inputs.push(None);
                        continue;
                    }
                }
                let Some(elem) = t.elem().filter(|e| e.is_numeric()) else {
                    diags.push(err(
                        codes::TYPE_MISMATCH,
                        format!("`{}` takes {t}, not a number", port.name),
                    ));
                    {
                        failed = true;
                        inputs.push(None);
                        continue;
                    }
                };
                if elem == Elem::Int && v.iter().any(|x| !crate::types::is_i32(*x)) {
                    diags.push(err(
                        codes::BAD_LITERAL,
                        format!(
                            "`{}` takes {t}: the literal must be a whole number within the range of i32",
                            port.name
                        ),
                    ));
                    {
                        failed = true;
                        inputs.push(None);
                        continue;
                    }
                }
                if elem == Elem::Half && v.iter().any(|x| x.abs() > 65504.0) {
                    diags.push(err(
                        codes::BAD_NUMBER,
                        format!(
                            "the literal does not fit the half port `{}` (|x| <= 65504)",
                            port.name
                        ),
                    ));
                    {
                        failed = true;
                        inputs.push(None);
                        continue;
                    }
                }
                if let Some(why) = (elem == Elem::Fixed)
                    .then(|| unrepresentable(Some(&v), t))
                    .flatten()
                {
                    diags.push(
                        Diagnostic::warning(
                            codes::NARROWING,
                            format!(
                                "the literal at the fixed port `{}` of `{}`: {why}",
                                port.name, decl.id
                            ),
                        )
                        .at(decl.input_pointer(port.name))
                        .node(decl.id.as_str())
                        .port(port.name),
                    );
                }
                let lit = b.lit(natural.with_elem(elem), &v);
                match convert_to_port(b, lit, t, port.name, decl, "a literal", diags) {
                    Some(h) => h,
                    None => {
                        failed = true;
                        inputs.push(None);
                        continue;
                    }
                }
            }
            (Resolved::Value(h), None) => {
                if b.ty(h).is_resource() {
                    diags.push(err(
                        codes::TYPE_MISMATCH,
                        format!("`{}` takes a value, not a {}", port.name, b.ty(h)),
                    ));
                    {
                        failed = true;
                        inputs.push(None);
                        continue;
                    }
                }
                h
            }
            (Resolved::Value(h), Some(t)) => {
                let what = describe_source(decl, port.name);
                match convert_to_port(b, h, t, port.name, decl, &what, diags) {
                    Some(h) => h,
                    None => {
                        failed = true;
                        inputs.push(None);
                        continue;
                    }
                }
            }
        };
        inputs.push(Some(h));
    }
    if failed {
        return None;
    }

    let mut problems = Vec::new();
    let mut ctx = NodeCtx {
        def,
        decl,
        b,
        inputs,
        generic,
        outputs: vec![None; def.outputs.len()],
        diags: &mut problems,
        properties: &doc.properties,
        roots,
    };
    let ok = (def.lower)(&mut ctx).is_ok();
    let outputs = std::mem::take(&mut ctx.outputs);
    diags.extend(problems);
    ok.then_some(outputs)
}

fn describe_source(decl: &NodeDecl, port: &str) -> String {
    match decl.inputs.iter().find(|(p, _)| p == port) {
        Some((_, SourceDecl::Ref(s))) => format!("`{s}`"),
        _ => "the default".to_owned(),
    }
}

/// Applies the section 2 conversion of `h` into a port of type `to`, with its diagnostic.
#[allow(clippy::too_many_arguments)]
fn convert_to_port(
    b: &mut Builder,
    h: Handle,
    to: Type,
    port: &str,
    decl: &NodeDecl,
    what: &str,
    diags: &mut Vec<Diagnostic>,
) -> Option<Handle> {
    let node = decl.id.as_str();
    let from = b.ty(h);
    let at = |d: Diagnostic| d.at(decl.input_pointer(port)).node(node).port(port);
    let conv = conversion(from, to);
    if matches!(
        conv,
        Conversion::Narrowing | Conversion::NarrowingTruncation
    ) {
        // Silent, as in Cg (spec section 2), but recorded for the layout report; only a
        // constant that the narrower type cannot hold is worth a warning.
        b.narrowings.push(Narrowing {
            node: node.to_owned(),
            port: port.to_owned(),
            from,
            to,
        });
        if let Some(why) = unrepresentable(b.module.literal(h), to) {
            diags.push(at(Diagnostic::warning(
                codes::NARROWING,
                format!("{what} ({from}) narrows to {to} at input `{port}` of `{node}`: {why}"),
            )));
        }
    }
    match conv {
        Conversion::Identity | Conversion::Implicit | Conversion::Narrowing => {}
        Conversion::Truncation | Conversion::NarrowingTruncation => {
            diags.push(at(Diagnostic::warning(
                codes::TRUNCATION,
                format!("{what} ({from}) is truncated to {to} at input `{port}` of `{node}`"),
            )))
        }
        Conversion::Error => {
            let hint = match (from, to) {
                (Type::Vector { width: fw, .. }, Type::Vector { width: tw, .. })
                    if fw < tw && fw > 1 =>
                {
                    " (a narrower vector never widens implicitly: use `append` or `combine`)"
                }
                _ if from.is_resource() || to.is_resource() => {
                    " (textures go only into texture ports)"
                }
                _ => "",
            };
            diags.push(at(Diagnostic::error(
                codes::TYPE_MISMATCH,
                format!("{what} is {from}, but input `{port}` of `{node}` takes {to}{hint}"),
            )));
            return None;
        }
    }
    Some(b.coerce(h, to))
}

/// Why a constant's components cannot be held by the narrower `to` (half: |x| <= 65504; fixed:
/// the range [-2, 2]); None for a value that is not a constant, or one that fits.
fn unrepresentable(constant: Option<&[f64]>, to: Type) -> Option<String> {
    let v = constant?;
    let worst = v.iter().copied().fold(0.0, |m: f64, x| m.max(x.abs()));
    match to.elem()? {
        Elem::Half if worst > 65504.0 => Some(format!(
            "the constant {} is beyond half's largest finite value 65504",
            v.iter()
                .copied()
                .find(|x| x.abs() == worst)
                .unwrap_or(worst)
        )),
        Elem::Fixed if worst > 2.0 => Some(format!(
            "the constant {} is outside fixed's range [-2, 2]",
            v.iter()
                .copied()
                .find(|x| x.abs() == worst)
                .unwrap_or(worst)
        )),
        _ => None,
    }
}

/// Resolves a source string to the value it names (after its swizzle).
/// `Ok(None)`: the source node exists but failed earlier (already reported).
fn resolve_ref(
    s: &str,
    index: &HashMap<&str, usize>,
    props: &HashMap<&str, usize>,
    doc: &Document,
    node_outputs: &[Option<Vec<Option<Handle>>>],
    defs: &[&'static NodeDef],
    b: &mut Builder,
) -> Result<Option<Handle>, (Code, String)> {
    let r = parse_ref(s).map_err(|e| (codes::UNKNOWN_NODE, e))?;
    let (value, swizzle) = if r.property {
        let &i = props
            .get(r.name)
            .ok_or((codes::UNKNOWN_PROPERTY, format!("no property `{}`", r.name)))?;
        let ty = doc.properties[i].value_type();
        (
            b.add(Op::Property(i as u32), Some(ty)),
            r.rest.first().copied(),
        )
    } else {
        let &j = index
            .get(r.name)
            .ok_or((codes::UNKNOWN_NODE, format!("no node `{}`", r.name)))?;
        let def = defs[j];
        let Some(outs) = &node_outputs[j] else {
            return Ok(None);
        };
        if def.outputs.is_empty() {
            return Err((
                codes::UNKNOWN_NODE,
                format!("`{}` is a `{}` node, which has no outputs", r.name, def.op),
            ));
        }
        let (port_index, swizzle) = match r.rest.as_slice() {
            [] => (0, None),
            [word] => match def.outputs.iter().position(|o| o.name == *word) {
                Some(p) => (p, None),
                None => (0, Some(*word)),
            },
            [port, sw] => match def.outputs.iter().position(|o| o.name == *port) {
                Some(p) => (p, Some(*sw)),
                None => {
                    let names: Vec<&str> = def.outputs.iter().map(|o| o.name).collect();
                    return Err((
                        codes::UNKNOWN_NODE,
                        format!(
                            "`{}` has no output `{port}`; its outputs are: {}",
                            r.name,
                            names.join(", ")
                        ),
                    ));
                }
            },
            _ => unreachable!("parse_ref allows at most two parts"),
        };
        let Some(h) = outs[port_index] else {
            return Err((
                codes::TYPE_MISMATCH,
                format!(
                    "`{}` has no value at output `{}`",
                    r.name, def.outputs[port_index].name
                ),
            ));
        };
        (h, swizzle)
    };
    match swizzle {
        None => Ok(Some(value)),
        Some(mask) => {
            let ty = b.ty(value);
            let idx = parse_swizzle(mask, ty)
                .map_err(|e| (codes::BAD_SWIZZLE, format!("bad swizzle in `{s}`: {e}")))?;
            Ok(Some(b.swizzle(value, &idx)))
        }
    }
}
