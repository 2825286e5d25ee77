//! `custom_wgsl` functions (spec section 10): the node's WGSL wrapped in a function of its own
//! module (the "snippet"), parsed and validated by naga on its own, so that an error is found in
//! the user's text and located there (inside the JSON string, escapes counted); then imported
//! into the material's module, which calls it.
//!
//! The snippet is a module of its own, never text pasted into ours: a body that closes its
//! function early and declares a binding or an entry point makes a snippet with globals or entry
//! points, which is refused. What a custom function may contain is a whitelist
//! ([`check_subset`]), the same one the CPU interpreter ([`crate::custom_eval`]) runs.

use crate::scalar::wgsl_type;
use matgraph_graph::diag::{Diagnostic, codes};
use matgraph_graph::ir::custom::{CustomFn, Source};
use matgraph_graph::json::Spans;
use matgraph_graph::{Elem, Type};
use naga::{Expression as E, Function, Handle, Statement, TypeInner};
use std::collections::HashMap;
use std::ops::Range;

/// The name of the function the material's code calls, in the snippet.
const WRAPPER: &str = "matgraph_custom";

/// A custom function, parsed and validated: its module and the function to call.
#[derive(Clone, Debug)]
pub struct Compiled {
    pub module: naga::Module,
    pub wrapper: Handle<Function>,
}

/// The snippet's text and where the user's text sits in it.
struct Snippet {
    text: String,
    user: Range<usize>,
}

/// The Cg type names as WGSL aliases for this precision mode (`half3` is `vec3<f16>` where half
/// is f16, `vec3<f32>` otherwise), so that a body can name its parameters' types the way its
/// ports do.
fn aliases(use_f16: bool) -> String {
    let mut s = String::new();
    for (cg, elem) in [
        ("float", Elem::Float),
        ("half", Elem::Half),
        ("fixed", Elem::Fixed),
        ("int", Elem::Int),
        ("bool", Elem::Bool),
    ] {
        for width in 1..=4u8 {
            // `bool` is WGSL's own name.
            if width == 1 && elem == Elem::Bool {
                continue;
            }
            let name = if width == 1 {
                cg.to_owned()
            } else {
                format!("{cg}{width}")
            };
            let ty = wgsl_type(Type::vector(elem, width), use_f16);
            s.push_str(&format!("alias {name} = {ty};\n"));
        }
        if elem.is_float() {
            for n in 2..=4u8 {
                let ty = wgsl_type(
                    Type::Matrix {
                        elem,
                        rows: n,
                        cols: n,
                    },
                    use_f16,
                );
                s.push_str(&format!("alias {cg}{n}x{n} = {ty};\n"));
            }
        }
    }
    s
}

fn snippet(f: &CustomFn, use_f16: bool) -> Snippet {
    let mut text = String::new();
    if use_f16 {
        text.push_str("enable f16;\n");
    }
    text.push_str(&aliases(use_f16));
    let params: Vec<String> = f
        .params
        .iter()
        .map(|(name, ty)| format!("{name}: {}", wgsl_type(*ty, use_f16)))
        .collect();
    let signature = format!(
        "fn {WRAPPER}({}) -> {}",
        params.join(", "),
        wgsl_type(f.output.1, use_f16)
    );
    let user_start;
    match &f.source {
        Source::Body(body) => {
            text.push_str(&signature);
            text.push_str(" {\n");
            user_start = text.len();
            text.push_str(body);
            text.push_str("\n}\n");
        }
        Source::Code { code, entry } => {
            user_start = text.len();
            text.push_str(code);
            let args: Vec<&str> = f.params.iter().map(|(n, _)| n.as_str()).collect();
            text.push_str(&format!(
                "\n{signature} {{\n    return {entry}({});\n}}\n",
                args.join(", ")
            ));
        }
    }
    let user = user_start..user_start + f.source.text().len();
    Snippet { text, user }
}

/// Parses and validates `f`'s snippet; an error is located in the document (`spans`, the
/// material's) inside the node's `body` or `code` string, or at the node for what the wrapper
/// adds.
// The error is the diagnostic itself, made once per custom function and build.
#[allow(clippy::result_large_err)]
pub fn compile(f: &CustomFn, use_f16: bool, spans: &Spans) -> Result<Compiled, Diagnostic> {
    let s = snippet(f, use_f16);
    // A node of a subgraph is located in the subgraph's file.
    let spans = f.file.as_ref().map_or(spans, |file| &file.spans);
    let in_file = |d: Diagnostic| match &f.file {
        Some(file) => d.in_file(file),
        None => d,
    };
    let locate = |span: Option<naga::Span>, message: String| -> Diagnostic {
        in_file(locate_in(f, &s, spans, span, message))
    };
    let module = naga::front::wgsl::parse_str(&s.text).map_err(|e| {
        let span = e.labels().next().map(|(span, _)| span);
        let mut d = locate(span, format!("custom WGSL: {}", e.message()));
        for (_, label) in e.labels().filter(|(_, l)| !l.is_empty()) {
            d = d.note(label.to_owned());
        }
        d
    })?;
    if let Some(why) = outside_the_function(&module) {
        return Err(locate(None, format!("custom WGSL: {why}"))
            .note("a custom function computes its output from its inputs: it has no bindings, entry points or overrides"));
    }
    let mut caps = naga::valid::Capabilities::default();
    if use_f16 {
        caps |= naga::valid::Capabilities::SHADER_FLOAT16;
    }
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps)
        .validate(&module)
        .map_err(|e| {
            // The innermost place in the user's text, else the first.
            let inside = |sp: &naga::Span| {
                sp.to_range()
                    .is_some_and(|r| r.start >= s.user.start && r.start < s.user.end)
            };
            let span = e
                .spans()
                .map(|(sp, _)| *sp)
                .filter(inside)
                .last()
                .or_else(|| e.spans().next().map(|(sp, _)| *sp));
            let mut message = e.as_inner().to_string();
            let mut source = std::error::Error::source(e.as_inner());
            while let Some(inner) = source {
                message.push_str(&format!(": {inner}"));
                source = inner.source();
            }
            let params: Vec<String> = f
                .params
                .iter()
                .map(|(n, t)| format!("{n}: {}", wgsl_type(*t, use_f16)))
                .collect();
            locate(span, format!("custom WGSL: {message}")).note(format!(
                "in this precision mode the function is `fn({}) -> {}`: convert explicitly (`f32(x)`) where types differ, so that it compiles in every mode",
                params.join(", "),
                wgsl_type(f.output.1, use_f16)
            ))
        })?;
    // The aliases declare types the code need not use: dropped, so that an f16 alias of a
    // function without half values adds no f16 type (nor `enable f16`) to the material's module.
    let mut module = module;
    naga::compact::compact(&mut module, naga::compact::KeepUnused::Yes);
    if let Some((span, what)) = check_subset(&module) {
        return Err(locate(
            span,
            format!("custom WGSL: {what} is not allowed in a custom function"),
        ));
    }
    let wrapper = module
        .functions
        .iter()
        .find(|(_, func)| func.name.as_deref() == Some(WRAPPER))
        .map(|(h, _)| h)
        .ok_or_else(|| {
            locate(
                None,
                "custom WGSL: the wrapper function is missing".to_owned(),
            )
        })?;
    Ok(Compiled { module, wrapper })
}

/// An error at `span` of the snippet: inside the user's string when it falls there.
fn locate_in(
    f: &CustomFn,
    s: &Snippet,
    spans: &Spans,
    span: Option<naga::Span>,
    message: String,
) -> Diagnostic {
    let d = Diagnostic::error(codes::CUSTOM_WGSL, message).node(&f.node);
    let range = span.and_then(|s| s.to_range());
    match range.filter(|r| r.start >= s.user.start && r.start <= s.user.end) {
        Some(r) => {
            let field = format!("{}/{}", f.pointer, f.source.setting());
            let start = r.start - s.user.start;
            let end = (r.end.min(s.user.end)).max(r.start) - s.user.start;
            match string_span(spans, &field, start..end) {
                Some(span) => d.at(field).span(span),
                None => d.at(field),
            }
        }
        // No place in the user's text: the whole string (a declaration outside the
        // function), or the node (the parameters, the call of `entry`).
        None if span.is_none() => d.at(format!("{}/{}", f.pointer, f.source.setting())),
        None => d.at(f.pointer.clone()),
    }
}

/// What the snippet declares beside functions, if anything (a custom function may not).
fn outside_the_function(m: &naga::Module) -> Option<String> {
    if let Some(ep) = m.entry_points.first() {
        return Some(format!("it declares the entry point `{}`", ep.name));
    }
    if let Some((_, g)) = m.global_variables.iter().next() {
        return Some(format!(
            "it declares the module variable `{}`",
            g.name.as_deref().unwrap_or("?")
        ));
    }
    if !m.overrides.is_empty() {
        return Some("it declares an override".to_owned());
    }
    None
}

/// The first statement or expression outside what custom functions may use (straight-line
/// code, built-in math, vectors, `let`/`var`, `if`, `switch`, loops, calls of its own helpers),
/// with its span.
fn check_subset(m: &naga::Module) -> Option<(Option<naga::Span>, String)> {
    for (_, func) in m.functions.iter() {
        for (h, e) in func.expressions.iter() {
            let bad = match e {
                E::Literal(_)
                | E::Constant(_)
                | E::ZeroValue(_)
                | E::Compose { .. }
                | E::Access { .. }
                | E::AccessIndex { .. }
                | E::Splat { .. }
                | E::Swizzle { .. }
                | E::FunctionArgument(_)
                | E::LocalVariable(_)
                | E::Load { .. }
                | E::Unary { .. }
                | E::Binary { .. }
                | E::Select { .. }
                | E::Derivative { .. }
                | E::Relational { .. }
                | E::Math { .. }
                | E::As { .. }
                | E::CallResult(_) => None,
                other => Some(format!("the expression {other:?}")),
            };
            if let Some(what) = bad {
                return Some((Some(func.expressions.get_span(h)), what));
            }
        }
        if let Some(what) = block_outside(&func.body) {
            return Some((None, what));
        }
    }
    for (_, t) in m.types.iter() {
        match &t.inner {
            TypeInner::Scalar(_)
            | TypeInner::Vector { .. }
            | TypeInner::Matrix { .. }
            | TypeInner::Pointer { .. }
            | TypeInner::ValuePointer { .. }
            | TypeInner::Struct { .. } => {}
            TypeInner::Array {
                size: naga::ArraySize::Constant(_),
                ..
            } => {}
            other => return Some((None, format!("the type {other:?}"))),
        }
    }
    None
}

fn block_outside(b: &naga::Block) -> Option<String> {
    for s in b.iter() {
        let inner = match s {
            Statement::Emit(_)
            | Statement::Break
            | Statement::Continue
            | Statement::Return { .. }
            | Statement::Store { .. }
            | Statement::Call { .. } => None,
            Statement::Block(b) => block_outside(b),
            Statement::If { accept, reject, .. } => {
                block_outside(accept).or_else(|| block_outside(reject))
            }
            Statement::Switch { cases, .. } => cases.iter().find_map(|c| block_outside(&c.body)),
            Statement::Loop {
                body, continuing, ..
            } => block_outside(body).or_else(|| block_outside(continuing)),
            Statement::Kill => Some("`discard`".to_owned()),
            other => Some(format!("the statement {other:?}")),
        };
        if inner.is_some() {
            return inner;
        }
    }
    None
}

/// The span in the document of bytes `range` of the decoded JSON string at `pointer`: escapes
/// (`\n`, `\"`, `\u0041`) counted as written.
fn string_span(spans: &Spans, pointer: &str, range: Range<usize>) -> Option<(usize, usize)> {
    let (start, end) = spans.value(pointer)?;
    let raw = spans.text().get(start..end)?;
    // The value is the string with its quotes.
    let body = raw.strip_prefix('"')?.strip_suffix('"')?;
    let base = start + 1;
    let at = |target: usize| -> usize {
        let mut decoded_pos = 0;
        let mut chars = body.char_indices().peekable();
        while let Some((i, c)) = chars.next() {
            if decoded_pos >= target {
                return base + i;
            }
            if c == '\\' {
                let Some((_, e)) = chars.next() else { break };
                let produced = match e {
                    'u' => {
                        let hex: String =
                            (0..4).filter_map(|_| chars.next().map(|x| x.1)).collect();
                        let cp = u32::from_str_radix(&hex, 16).unwrap_or(0xFFFD);
                        // A surrogate pair is one character in the decoded text.
                        if (0xD800..0xDC00).contains(&cp) {
                            for _ in 0..6 {
                                chars.next();
                            }
                            4
                        } else {
                            char::from_u32(cp).map_or(3, char::len_utf8)
                        }
                    }
                    _ => 1,
                };
                decoded_pos += produced;
            } else {
                decoded_pos += c.len_utf8();
            }
        }
        base + body.len()
    };
    Some((at(range.start), at(range.end).max(at(range.start))))
}

/// Brings `c`'s functions (the wrapper and its helpers) and what they use into `dst`; the
/// wrapper's handle there.
pub fn import(dst: &mut naga::Module, c: &Compiled, name: &str) -> Handle<Function> {
    let src = &c.module;
    let used = used_types(src);
    let mut types: HashMap<Handle<naga::Type>, Handle<naga::Type>> = HashMap::new();
    for (h, t) in src.types.iter().filter(|(h, _)| used.contains(h)) {
        let inner = match &t.inner {
            TypeInner::Pointer { base, space } => TypeInner::Pointer {
                base: types[base],
                space: *space,
            },
            TypeInner::Array { base, size, stride } => TypeInner::Array {
                base: types[base],
                size: *size,
                stride: *stride,
            },
            TypeInner::Struct { members, span } => TypeInner::Struct {
                members: members
                    .iter()
                    .map(|m| naga::StructMember {
                        ty: types[&m.ty],
                        ..m.clone()
                    })
                    .collect(),
                span: *span,
            },
            other => other.clone(),
        };
        let new = dst.types.insert(
            naga::Type {
                name: t.name.clone(),
                inner,
            },
            src.types.get_span(h),
        );
        types.insert(h, new);
    }
    let ty = |h: &Handle<naga::Type>| types[h];
    // Module-scope constants and their expressions.
    let mut global_exprs = HashMap::new();
    let mut constants = HashMap::new();
    for (h, e) in src.global_expressions.iter() {
        let e = remap(e, &ty, &constants, &HashMap::new(), |x| global_exprs[&x]);
        let new = dst
            .global_expressions
            .append(e, src.global_expressions.get_span(h));
        global_exprs.insert(h, new);
        // Constants appear in order after their initialisers.
        for (ch, k) in src.constants.iter().filter(|(_, k)| k.init == h) {
            let new = dst.constants.append(
                naga::Constant {
                    name: k.name.clone(),
                    ty: ty(&k.ty),
                    init: global_exprs[&k.init],
                },
                src.constants.get_span(ch),
            );
            constants.insert(ch, new);
        }
    }
    let mut functions = HashMap::new();
    let mut wrapper = None;
    for (h, f) in src.functions.iter() {
        let mut f = f.clone();
        for a in &mut f.arguments {
            a.ty = ty(&a.ty);
        }
        if let Some(r) = &mut f.result {
            r.ty = ty(&r.ty);
        }
        for (_, l) in f.local_variables.iter_mut() {
            l.ty = ty(&l.ty);
        }
        for (_, e) in f.expressions.iter_mut() {
            *e = remap(e, &ty, &constants, &functions, |x| x);
        }
        remap_calls(&mut f.body, &functions);
        f.diagnostic_filter_leaf = None;
        if h == c.wrapper {
            f.name = Some(name.to_owned());
        }
        let new = dst.functions.append(f, src.functions.get_span(h));
        functions.insert(h, new);
        if h == c.wrapper {
            wrapper = Some(new);
        }
    }
    wrapper.expect("the wrapper was found when compiled")
}

/// The types the snippet's functions and constants use, with what those types are built of
/// (the aliases declare others, which the material's module must not get: an unused f16 type
/// would make it `enable f16`).
fn used_types(m: &naga::Module) -> std::collections::HashSet<Handle<naga::Type>> {
    let mut todo: Vec<Handle<naga::Type>> = Vec::new();
    todo.extend(m.constants.iter().map(|(_, k)| k.ty));
    for (_, f) in m.functions.iter() {
        todo.extend(f.arguments.iter().map(|a| a.ty));
        todo.extend(f.result.iter().map(|r| r.ty));
        todo.extend(f.local_variables.iter().map(|(_, l)| l.ty));
        for (_, e) in f.expressions.iter() {
            if let E::Compose { ty, .. } | E::ZeroValue(ty) = e {
                todo.push(*ty);
            }
        }
    }
    for (_, e) in m.global_expressions.iter() {
        if let E::Compose { ty, .. } | E::ZeroValue(ty) = e {
            todo.push(*ty);
        }
    }
    let mut used = std::collections::HashSet::new();
    while let Some(h) = todo.pop() {
        if !used.insert(h) {
            continue;
        }
        match &m.types[h].inner {
            TypeInner::Pointer { base, .. } | TypeInner::Array { base, .. } => todo.push(*base),
            TypeInner::Struct { members, .. } => todo.extend(members.iter().map(|m| m.ty)),
            _ => {}
        }
    }
    used
}

/// Whether the snippet computes in f16 (a used f16 type, an f16 literal or conversion): the
/// material's module then enables f16 although its own values may have none.
pub fn uses_f16(c: &Compiled) -> bool {
    let m = &c.module;
    let f16 = |s: naga::Scalar| s == naga::Scalar::F16;
    let typed = used_types(m)
        .into_iter()
        .any(|h| m.types[h].inner.scalar().is_some_and(f16));
    typed
        || m.functions.iter().any(|(_, f)| {
            f.expressions.iter().any(|(_, e)| {
                matches!(
                    e,
                    E::Literal(naga::Literal::F16(_))
                        | E::As {
                            kind: naga::ScalarKind::Float,
                            convert: Some(2),
                            ..
                        }
                )
            })
        })
}

fn remap(
    e: &E,
    ty: &impl Fn(&Handle<naga::Type>) -> Handle<naga::Type>,
    constants: &HashMap<Handle<naga::Constant>, Handle<naga::Constant>>,
    functions: &HashMap<Handle<Function>, Handle<Function>>,
    expr: impl Fn(Handle<E>) -> Handle<E>,
) -> E {
    match e {
        E::Constant(c) => E::Constant(constants[c]),
        E::ZeroValue(t) => E::ZeroValue(ty(t)),
        E::Compose { ty: t, components } => E::Compose {
            ty: ty(t),
            components: components.iter().map(|&c| expr(c)).collect(),
        },
        E::CallResult(f) => E::CallResult(functions[f]),
        E::Splat { size, value } => E::Splat {
            size: *size,
            value: expr(*value),
        },
        E::Swizzle {
            size,
            vector,
            pattern,
        } => E::Swizzle {
            size: *size,
            vector: expr(*vector),
            pattern: *pattern,
        },
        E::Access { base, index } => E::Access {
            base: expr(*base),
            index: expr(*index),
        },
        E::AccessIndex { base, index } => E::AccessIndex {
            base: expr(*base),
            index: *index,
        },
        E::Unary { op, expr: x } => E::Unary {
            op: *op,
            expr: expr(*x),
        },
        E::Binary { op, left, right } => E::Binary {
            op: *op,
            left: expr(*left),
            right: expr(*right),
        },
        E::As {
            expr: x,
            kind,
            convert,
        } => E::As {
            expr: expr(*x),
            kind: *kind,
            convert: *convert,
        },
        E::Math {
            fun,
            arg,
            arg1,
            arg2,
            arg3,
        } => E::Math {
            fun: *fun,
            arg: expr(*arg),
            arg1: arg1.map(&expr),
            arg2: arg2.map(&expr),
            arg3: arg3.map(&expr),
        },
        // The rest of the subset holds no handle of the module (function expressions keep
        // their own arena, copied whole).
        other => other.clone(),
    }
}

fn remap_calls(b: &mut naga::Block, functions: &HashMap<Handle<Function>, Handle<Function>>) {
    for s in b.iter_mut() {
        match s {
            Statement::Call { function, .. } => *function = functions[function],
            Statement::Block(b) => remap_calls(b, functions),
            Statement::If { accept, reject, .. } => {
                remap_calls(accept, functions);
                remap_calls(reject, functions);
            }
            Statement::Switch { cases, .. } => {
                for c in cases {
                    remap_calls(&mut c.body, functions);
                }
            }
            Statement::Loop {
                body, continuing, ..
            } => {
                remap_calls(body, functions);
                remap_calls(continuing, functions);
            }
            _ => {}
        }
    }
}

/// Every custom function of a material, compiled for `use_f16` (errors located), each once.
pub fn compile_all(
    m: &matgraph_graph::Material,
    use_f16: bool,
) -> Result<Vec<(std::sync::Arc<CustomFn>, Compiled)>, matgraph_graph::Diagnostics> {
    let mut out: Vec<(std::sync::Arc<CustomFn>, Compiled)> = Vec::new();
    let mut errors = matgraph_graph::Diagnostics::default();
    for e in &m.module().exprs {
        if let matgraph_graph::ir::Op::Custom(f, _) = &e.op {
            if out.iter().any(|(g, _)| std::sync::Arc::ptr_eq(g, &f.0)) {
                continue;
            }
            match compile(f, use_f16, m.spans()) {
                Ok(c) => out.push((f.0.clone(), c)),
                Err(d) => errors.push(d),
            }
        }
    }
    if errors.has_errors() {
        Err(errors)
    } else {
        Ok(out)
    }
}
