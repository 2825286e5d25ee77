//! [`Material`]: a checked material, the proof that `check` ran. Its fields are private: what
//! codegen and the renderers take is what `check` made, or a probe variant of it
//! ([`Material::probe_variant`]), whose added expressions are typed by the IR's own rules.

use super::Context;
use crate::eval::Precision;
use crate::format::{PropertyDecl, TestDecl};
use crate::ir::facts::Facts;
use crate::ir::precision::{self, Choice};
use crate::ir::{self, Expr, Handle, Literal, Op, Origin};
use crate::json::Spans;
use crate::types::{Elem, Type};
use crate::{AutoChoice, Blend, Lighting, Narrowing, Roots, SurfaceRoots};
use std::sync::Arc;

/// A checked material: its properties and its typed, optimised IR.
#[derive(Clone, Debug)]
pub struct Material {
    name: String,
    properties: Vec<PropertyDecl>,
    used_properties: Vec<bool>,
    module: ir::Module,
    roots: Roots,
    outputs: Vec<Vec<(&'static str, Handle)>>,
    tests: Vec<TestDecl>,
    narrowings: Vec<Narrowing>,
    auto_methods: Vec<AutoChoice>,
    spans: Arc<Spans>,
    settings: crate::Settings,
    /// The subgraph files its nodes read (spec section 10), in the order first read.
    files: Vec<std::path::PathBuf>,
    /// When the document is a subgraph: its outputs' values, by name.
    subgraph_outputs: Vec<(String, Handle)>,
    /// The builder's facts per expression (shorter than the module after a probe variant
    /// appended to it: the rest are unknown).
    facts: Arc<Vec<Facts>>,
    /// The document's `"precision"` and `"tolerance"`.
    precision: Option<Precision>,
    tolerance: f64,
}

/// What a probe variant shows as its pixel.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum ProbeVariant {
    /// The surface colour (rgb) and alpha.
    Surface,
    /// A value of the material (a node's output).
    Value(Handle),
}

/// The material `check` made of what its passes found.
pub(super) fn from(cx: &mut Context) -> Material {
    let mut outputs = cx.node_outputs();
    // The nodes of inlined subgraphs follow the material's own, as in the module.
    outputs.extend(cx.nested.inner.iter().map(|n| n.outputs.clone()));
    // A subgraph checked on its own: its outputs are what a test or a probe reads.
    let subgraph_outputs = doc_subgraph_outputs(cx);
    let doc = cx.doc;
    Material {
        name: doc.name.clone().unwrap_or_default(),
        narrowings: std::mem::take(&mut cx.b.narrowings),
        auto_methods: std::mem::take(&mut cx.b.auto_methods),
        outputs,
        tests: doc.tests.clone(),
        properties: doc.properties.clone(),
        used_properties: std::mem::take(&mut cx.used_properties),
        module: std::mem::take(&mut cx.b.module),
        roots: std::mem::take(&mut cx.roots),
        spans: doc.spans.clone(),
        settings: cx.settings,
        files: std::mem::take(&mut cx.nested.files),
        subgraph_outputs,
        facts: Arc::new(cx.b.take_facts()),
        precision: doc.precision.as_deref().and_then(Precision::parse),
        tolerance: doc.tolerance.unwrap_or(crate::auto::DEFAULT_TOLERANCE),
    }
}

fn doc_subgraph_outputs(cx: &Context) -> Vec<(String, Handle)> {
    let Some(sub) = &cx.doc.subgraph else {
        return Vec::new();
    };
    sub.outputs
        .iter()
        .zip(&cx.subgraph_values)
        .filter_map(|((name, _), h)| h.map(|h| (name.clone(), h)))
        .collect()
}

impl Material {
    pub fn name(&self) -> &str {
        &self.name
    }

    /// What the material was compiled for (the light kind; the layout report records it).
    pub fn settings(&self) -> crate::Settings {
        self.settings
    }

    pub fn properties(&self) -> &[PropertyDecl] {
        &self.properties
    }

    /// Per property: whether any live node reads it (only those reach the shader).
    pub fn used_properties(&self) -> &[bool] {
        &self.used_properties
    }

    /// The typed, optimised IR.
    pub fn module(&self) -> &ir::Module {
        &self.module
    }

    /// What the output nodes computed: the roots of the IR.
    pub fn roots(&self) -> &Roots {
        &self.roots
    }

    /// Per node (indexed like `module().nodes`): its output ports and their values; empty for
    /// dead nodes, which are not lowered.
    pub fn outputs(&self) -> &[Vec<(&'static str, Handle)>] {
        &self.outputs
    }

    /// The subgraph files the material's nodes read (spec section 10), in the order first read:
    /// the layout report lists them, and a build step reruns when one changes.
    pub fn files(&self) -> &[std::path::PathBuf] {
        &self.files
    }

    /// When the document is a subgraph (checked on its own): its outputs' values, by name.
    pub fn subgraph_outputs(&self) -> &[(String, Handle)] {
        &self.subgraph_outputs
    }

    /// Why the CPU evaluator cannot compute the values `roots` (a custom function it cannot
    /// interpret, or one no backend has compiled for it); `None`: it can. Callers report this
    /// instead of evaluating, so no NaN of an uninterpreted function is taken for a result.
    pub fn cpu_blocker(&self, roots: &[Handle]) -> Option<String> {
        let live = self.module.reachable(roots.iter().copied());
        self.module
            .exprs
            .iter()
            .enumerate()
            .find_map(|(i, e)| match &e.op {
                Op::Custom(f, _) if live[i] => f.cpu_blocker().map(|why| {
                    format!(
                        "node `{}` is custom WGSL that the CPU evaluator cannot run: {why}",
                        f.node
                    )
                }),
                _ => None,
            })
    }

    /// Checks the IR invariants every material holds (see `validate.rs`): arguments before
    /// their uses, stored types as inferred, declared properties, roots in the arena.
    pub fn validate(&self) -> Result<(), String> {
        super::validate::validate_parts(&self.module, &self.properties, &self.roots, &self.outputs)
    }

    /// The document's graph unit tests.
    pub fn tests(&self) -> &[TestDecl] {
        &self.tests
    }

    /// The method each `"method": "auto"` node compiled to, with every candidate's cost and
    /// error ([`crate::auto`]), in lowering order.
    pub fn auto_methods(&self) -> &[AutoChoice] {
        &self.auto_methods
    }

    /// Every implicit narrowing (float into a half or fixed port) among the live nodes: silent,
    /// as in Cg, and listed in the layout report so that a user can audit them.
    pub fn narrowings(&self) -> &[Narrowing] {
        &self.narrowings
    }

    /// The document's spans, to locate later diagnostics (codegen's, texture files') with
    /// [`Diagnostics::locate`](crate::Diagnostics::locate).
    pub fn spans(&self) -> &Arc<Spans> {
        &self.spans
    }

    /// The value of `node`'s output `port` (`None`: the default output).
    pub fn output(&self, node: &str, port: Option<&str>) -> Option<Handle> {
        let i = self.module.nodes.iter().position(|n| n == node)?;
        let outs = &self.outputs[i];
        match port {
            None => outs.first().map(|(_, h)| *h),
            Some(p) => outs.iter().find(|(name, _)| *name == p).map(|(_, h)| *h),
        }
    }

    /// The type of `node`'s output `port`.
    pub fn output_type(&self, node: &str, port: Option<&str>) -> Option<Type> {
        self.output(node, port).map(|h| self.module.ty(h))
    }

    /// The same material with each constant's components changed by `f` (given the constant's
    /// type); its structure and types stay, so it is still what `check` guarantees. For error
    /// analysis, which perturbs every constant.
    pub fn with_constants(&self, mut f: impl FnMut(Type, &mut [f64])) -> Material {
        let mut m = self.clone();
        for e in &mut m.module.exprs {
            if let Op::Literal(Literal(v)) = &mut e.op {
                f(e.ty, v);
            }
        }
        m
    }

    /// The document's precision mode (`"precision"`), when it names one: what a build in
    /// the declared mode (the default) uses.
    pub fn precision(&self) -> Option<Precision> {
        self.precision
    }

    /// The document's `"tolerance"` for auto precision (default 1/255).
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// The precision a build in mode `asked` uses: the declared mode defers to the document's
    /// `"precision"`, any other mode is what it says.
    pub fn effective_precision(&self, asked: Precision) -> Precision {
        match (asked, self.precision) {
            (Precision::Declared, Some(p)) => p,
            (p, _) => p,
        }
    }

    /// `"precision": "auto"`'s form of this material (`ir::precision`): each float value in
    /// half (f16 where the target has shader-f16) or float as the error bound allows within
    /// `tolerance` (`None`: the document's), conversions where precisions meet, the roots
    /// float. Code generation in auto precision and the reference under the declared emulation
    /// read this form. Returns it with the choice (each value's precision, range and bound).
    pub fn with_auto_precision(&self, tolerance: Option<f64>) -> (Material, Choice) {
        let tolerance = tolerance.unwrap_or(self.tolerance);
        let roots: Vec<Handle> = self
            .roots
            .surface
            .iter()
            .flat_map(|s| [s.color, s.alpha])
            .collect();
        let vertex_roots: Vec<Handle> = self
            .roots
            .vertex_position
            .iter()
            .chain(&self.roots.vertex_normal)
            .copied()
            .collect();
        let mut choice = precision::choose(
            &self.module,
            &self.facts,
            &self.properties,
            &roots,
            &vertex_roots,
            tolerance,
        );
        let (module, map) = precision::retype(&self.module, &choice.half);
        choice.at = map.clone();
        let at = |h: Handle| map[h.index()];
        let mut m = Material {
            module,
            facts: Arc::new(Vec::new()),
            ..self.clone()
        };
        for outs in &mut m.outputs {
            for (_, h) in outs {
                *h = at(*h);
            }
        }
        // Every root stays float (a constant root may have been written in half for its
        // fragment-stage users).
        let float_root = |m: &mut Material, root: Option<Handle>| {
            root.and_then(|h| {
                let origin = Origin {
                    port: None,
                    ..m.module.expr(at(h)).origin
                };
                m.as_float(at(h), origin).ok()
            })
        };
        m.roots.vertex_position = float_root(&mut m, self.roots.vertex_position);
        m.roots.vertex_normal = float_root(&mut m, self.roots.vertex_normal);
        if let Some(s) = self.roots.surface {
            let origin = |h: Handle| Origin {
                port: None,
                ..self.module.expr(h).origin
            };
            let color = m.as_float(at(s.color), origin(s.color));
            let alpha = m.as_float(at(s.alpha), origin(s.alpha));
            if let (Ok(color), Ok(alpha), Some(ms)) = (color, alpha, &mut m.roots.surface) {
                ms.color = color;
                ms.alpha = alpha;
            }
        }
        debug_assert_eq!(super::validate(&m), Ok(()));
        (m, choice)
    }

    /// The strict precision mode's form of this material: every fixed value quantised by IR
    /// ([`ir::Module::with_fixed_quantized`]), roots and outputs following their values. Code
    /// generation in strict mode and the reference under a strict emulation read this form, so
    /// the quantisation is defined once. Unchanged if already quantised.
    pub fn with_fixed_quantized(&self) -> Material {
        if self.module.fixed_quantized {
            return self.clone();
        }
        let (module, map) = self.module.with_fixed_quantized();
        let at = |h: Handle| map[h.index()];
        let mut m = Material {
            module,
            ..self.clone()
        };
        if let Some(s) = &mut m.roots.surface {
            s.color = at(s.color);
            s.alpha = at(s.alpha);
        }
        m.roots.vertex_position = m.roots.vertex_position.map(at);
        m.roots.vertex_normal = m.roots.vertex_normal.map(at);
        for outs in &mut m.outputs {
            for (_, h) in outs {
                *h = at(*h);
            }
        }
        for (_, h) in &mut m.subgraph_outputs {
            *h = at(*h);
        }
        debug_assert_eq!(m.validate(), Ok(()));
        m
    }

    /// How many components a probe of `what` reads (one variant per four), or why it cannot
    /// be probed.
    pub fn probe_width(&self, what: ProbeVariant) -> Result<usize, String> {
        let ProbeVariant::Value(value) = what else {
            return Ok(4);
        };
        let ty = self.module.ty(value);
        if !(ty.is_vector_or_scalar() || matches!(ty, Type::Matrix { .. })) {
            return Err(format!("a {ty} value cannot be probed"));
        }
        Ok(ty.components())
    }

    /// The GPU probe's variant: components `first..first + 4` of `what` (as float, zero padded)
    /// become the unlit, opaque colour (0-2) and alpha (3); the vertex outputs are dropped (the
    /// probe gives position and normal directly). Without a surface output, a probe of the
    /// surface keeps none (the shader writes its fixed grey). The variant passes
    /// [`validate`](super::validate); an error is a bug of this construction.
    pub fn probe_variant(&self, what: ProbeVariant, first: usize) -> Result<Material, String> {
        let mut m = self.clone();
        m.roots.vertex_position = None;
        m.roots.vertex_normal = None;
        // A probe is one point: there a vertex-evaluated term equals its per-fragment value (the
        // reference probe evaluates it in place), while the probe's triangle has its corners far
        // away, so the variant computes the term per fragment.
        m.module.evaluate_terms_per_fragment();
        let value = match what {
            ProbeVariant::Value(h) => h,
            ProbeVariant::Surface => {
                let Some(s) = self.roots.surface else {
                    return Ok(m);
                };
                let origin = self.module.expr(s.color).origin;
                let c = m.as_float(s.color, origin)?;
                let a = m.as_float(s.alpha, origin)?;
                m.push(Op::Compose(vec![c, a]), None, origin)?
            }
        };
        let ty = m.module.ty(value);
        let origin = Origin {
            port: None,
            ..m.module.expr(value).origin
        };
        let n = ty.components();
        let k = n.saturating_sub(first).clamp(1, 4);
        let part = if ty.is_vector_or_scalar() && first == 0 && k == n {
            value
        } else {
            let idx: Vec<u8> = (first..first + k).map(|i| i as u8).collect();
            m.push(Op::Swizzle(value, idx), None, origin)?
        };
        let part = m.as_float(part, origin)?;
        let rgba = if k == 4 {
            part
        } else {
            let ty = Type::vector(Elem::Float, (4 - k) as u8);
            let zeros = m.push(Op::Literal(Literal(vec![0.0; 4 - k])), Some(ty), origin)?;
            m.push(Op::Compose(vec![part, zeros]), None, origin)?
        };
        let color = m.push(Op::Swizzle(rgba, vec![0, 1, 2]), None, origin)?;
        let alpha = m.push(Op::Swizzle(rgba, vec![3]), None, origin)?;
        m.roots.surface = Some(SurfaceRoots {
            color,
            alpha,
            lighting: Lighting::Unlit,
            blend: Blend::Opaque,
            alpha_clip: None,
        });
        m.validate()?;
        Ok(m)
    }

    /// Appends an expression typed by [`ir::infer`] (`hint`: a literal's or conversion's type).
    fn push(&mut self, op: Op, hint: Option<Type>, origin: Origin) -> Result<Handle, String> {
        let mut args = Vec::with_capacity(3);
        op.for_each_arg(|a| args.push(self.module.ty(a)));
        let ty = ir::infer(&op, &args, hint)?;
        self.module.exprs.push(Expr { op, ty, origin });
        Ok(Handle(self.module.exprs.len() as u32 - 1))
    }

    fn as_float(&mut self, h: Handle, origin: Origin) -> Result<Handle, String> {
        let ty = self.module.ty(h);
        if ty.elem() == Some(Elem::Float) {
            Ok(h)
        } else {
            self.push(Op::Convert(h), Some(ty.with_elem(Elem::Float)), origin)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::{BinaryOp, Raw};

    fn material() -> Material {
        let text = r#"{"matgraph": 1, "properties": {"_M": {"type": "float4x4"}},
          "nodes": {
            "n": {"op": "normal"},
            "m": {"op": "mul", "in": {"a": "@_M", "b": [1, 2, 3, 4]}},
            "out": {"op": "surface_output", "in": {"albedo": "n", "emission": "m.xyz"}}}}"#;
        let (m, d) = crate::compile(text);
        m.unwrap_or_else(|| panic!("{d:?}"))
    }

    #[test]
    fn what_check_makes_validates() {
        let m = material();
        assert_eq!(super::super::validate(&m), Ok(()));
    }

    #[test]
    fn probe_variants_validate_and_show_the_value() {
        let m = material();
        let mut what = vec![ProbeVariant::Surface];
        what.extend(
            m.outputs()
                .iter()
                .flatten()
                .map(|(_, h)| ProbeVariant::Value(*h)),
        );
        for w in what {
            let n = m.probe_width(w).expect("probe-able");
            for first in (0..n).step_by(4) {
                let v = m.probe_variant(w, first).expect("a valid variant");
                let s = v.roots().surface.expect("a surface");
                assert_eq!(s.lighting, Lighting::Unlit);
                assert_eq!(v.module().ty(s.color), Type::FLOAT3);
                assert_eq!(v.module().ty(s.alpha), Type::FLOAT);
                assert!(v.roots().vertex_position.is_none());
            }
        }
    }

    /// The strict mode's fixed quantisation is IR: the evaluator computes it from the
    /// quantised module's ops (clamp to [-2, 2], steps of 1/256), under a strict emulation even
    /// when handed the plain module, and not at all otherwise.
    #[test]
    fn strict_fixed_is_quantised_by_the_ir() {
        use crate::eval::{self, Emulation, Env, Lod, Precision, Value};
        let text = r#"{"matgraph": 1,
          "properties": {"_F": {"type": "fixed3", "default": [3.0, 0.3, -0.001]}},
          "nodes": {"out": {"op": "surface_output", "lighting": "unlit", "in": {"albedo": "@_F"}}}}"#;
        let (m, d) = crate::compile(text);
        let m = m.unwrap_or_else(|| panic!("{d:?}"));
        struct Defaults<'a>(&'a Material);
        impl Env for Defaults<'_> {
            fn input(&self, raw: Raw) -> Value {
                Value::splat(raw.ty().components(), 0.0)
            }
            fn property(&self, index: u32) -> Value {
                Value::from_slice(&self.0.properties()[index as usize].default)
            }
            fn sample(&self, _: u32, _: &Value, _: Lod) -> Value {
                Value::splat(4, 0.0)
            }
        }
        let color = |m: &Material, precision| {
            let values = eval::evaluate(
                m.module(),
                &Defaults(m),
                Emulation::of(precision, false),
                None,
            );
            values[m.roots().surface.expect("a surface").color.index()]
                .as_slice()
                .to_vec()
        };
        let strict = [2.0, 77.0 / 256.0, 0.0];
        assert_eq!(color(&m, Precision::Strict), strict);
        let q = m.with_fixed_quantized();
        assert!(q.module().fixed_quantized);
        let rounds = |e: &Expr| matches!(e.op, Op::Unary(ir::UnaryOp::Round, _));
        assert!(q.module().exprs.iter().any(rounds));
        assert!(!m.module().exprs.iter().any(rounds));
        assert_eq!(color(&q, Precision::Strict), strict);
        assert_eq!(super::super::validate(&q), Ok(()));
        let declared = color(&m, Precision::Declared);
        assert_eq!(declared, [3.0, 0.3f32 as f64, -0.001f32 as f64]);
    }

    #[test]
    fn the_validator_refuses_what_check_never_makes() {
        let good = material();
        // An argument after its user.
        let mut late = good.clone();
        let last = Handle(late.module.exprs.len() as u32);
        let origin = late.module.exprs[0].origin;
        late.module.exprs.push(Expr {
            op: Op::Binary(BinaryOp::Add, last, last),
            ty: Type::FLOAT3,
            origin,
        });
        assert!(super::super::validate(&late).is_err());
        // A stored type that is not the op's.
        let mut typed = good.clone();
        typed.module.exprs.push(Expr {
            op: Op::Input(Raw::Time),
            ty: Type::FLOAT3,
            origin,
        });
        let e = super::super::validate(&typed).unwrap_err();
        assert!(e.contains("stored as float3"), "{e}");
        // A root beyond the arena.
        let mut rooted = good;
        rooted.roots.vertex_position = Some(Handle(u32::MAX));
        assert!(super::super::validate(&rooted).is_err());
    }
}
