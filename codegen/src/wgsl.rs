//! WGSL emission: one module with `vs_main` and `fs_main` (spec section 6).
//!
//! The writer walks the IR arena once per stage, in arena (topological) order, binding a `let`
//! for each live non-trivial expression; literals, properties and inputs are inlined by name.
//! It declares only what the emitted code asked for: attributes, varyings and bindings are
//! collected while the bodies are written, then the module is assembled in a fixed order, so
//! the output is byte-deterministic. It writes no formula of its own: guards, derived inputs and
//! the strict mode's fixed quantisation are IR, and each op is one WGSL expression.

use crate::Options;
use crate::layout;
use crate::plan::{self, Attribute, Carries, Plan, Scalar};
use matgraph_graph::eval::{self, Emulation};
use matgraph_graph::ir::{
    BinaryOp, FastMap, FastSet, Handle, Input, Module, OBJECT_UNIFORM, Op, Raw, SCENE_UNIFORM,
    TernaryOp, UnaryOp,
};
use matgraph_graph::{Elem, Material, Type};
use std::collections::HashMap;
use std::fmt::Write;

mod split;
pub use split::SPLIT_LOCALS;

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Stage {
    Vertex,
    Fragment,
}

pub struct Writer<'m> {
    m: &'m Material,
    module: &'m Module,
    plan: &'m Plan,
    emu: Emulation,
    /// The object-space normal after `vertex_output`, for the terms' vertex stage.
    displaced_normal: String,
    /// Generated local name -> node index, to name the node behind a validation error.
    pub local_nodes: HashMap<String, u32>,
    errors: Vec<(u32, String)>,
    /// A stage with more locals than this is split into functions of at most this many (see
    /// [`split`]).
    split_at: usize,
}

/// One local of a stage: `let {name} = {expr};` (or, in a split stage, an assignment to a
/// private variable of type `ty`).
struct Line {
    name: String,
    ty: String,
    expr: String,
}

/// Per-stage emission state.
struct Body {
    stage: Stage,
    /// A vertex stage reading the mesh data after `vertex_output` (`obj_pos`, `world`), as the
    /// fragment stage sees it: where vertex-evaluated terms are computed.
    displaced: bool,
    lines: Vec<Line>,
    names: FastMap<Handle, String>,
    taken: FastSet<String>,
    per_node: FastMap<u32, usize>,
    per_input: FastMap<Input, usize>,
}

impl Body {
    fn new(stage: Stage) -> Body {
        Body {
            stage,
            displaced: false,
            lines: Vec::new(),
            names: FastMap::default(),
            taken: FastSet::default(),
            per_node: FastMap::default(),
            per_input: FastMap::default(),
        }
    }
}

pub struct Emitted {
    pub wgsl: String,
    pub local_nodes: HashMap<String, u32>,
}

/// An emission failure that names the node (e.g. a constant that does not fit f16).
pub struct EmitError {
    pub node: u32,
    pub message: String,
}

impl<'m> Writer<'m> {
    pub fn new(m: &'m Material, opts: &Options, plan: &'m Plan) -> Self {
        Writer {
            m,
            module: m.module(),
            plan,
            emu: Emulation::of(opts.precision, opts.shader_f16),
            displaced_normal: String::new(),
            local_nodes: HashMap::new(),
            errors: Vec::new(),
            split_at: SPLIT_LOCALS,
        }
    }

    /// Splits stages with more than `locals` locals into functions (default [`SPLIT_LOCALS`]);
    /// tests use a small number to exercise the split on small materials.
    pub fn split_at(mut self, locals: usize) -> Self {
        self.split_at = locals;
        self
    }

    // ---- types and literals ----

    fn ty(&mut self, t: Type) -> String {
        plan::wgsl_type(t, self.plan.use_f16)
    }

    fn scalar_lit(&mut self, elem: Elem, x: f64) -> Result<String, String> {
        Ok(match plan::scalar(elem, self.plan.use_f16) {
            Scalar::F32 if !(x as f32).is_finite() => {
                return Err(format!("the constant {x} does not fit a float (f32)"));
            }
            Scalar::F32 => format!("{:?}f", x as f32),
            Scalar::F16 => {
                let h = half::f16::from_f64(x);
                if !h.is_finite() {
                    return Err(format!(
                        "the constant {x} does not fit a half (|x| <= 65504)"
                    ));
                }
                format!("{:?}h", h.to_f32())
            }
            // -2147483648i would negate an out-of-range literal.
            Scalar::I32 if x == i32::MIN as f64 => "(-2147483647i - 1i)".to_owned(),
            Scalar::I32 => format!("{}i", x as i64),
            Scalar::Bool => (x != 0.0).to_string(),
        })
    }

    fn literal(&mut self, t: Type, v: &[f64]) -> Result<String, String> {
        let elem = t.elem().unwrap_or(Elem::Float);
        let rounded = self.emu.round(t, eval::Value::from_slice(v));
        let v = rounded.as_slice();
        if t.is_scalar() {
            return self.scalar_lit(elem, v[0]);
        }
        let ty = self.ty(t);
        if v.iter().all(|x| *x == v[0]) && t.is_vector_or_scalar() {
            return Ok(format!("{ty}({})", self.scalar_lit(elem, v[0])?));
        }
        let parts: Result<Vec<String>, String> =
            v.iter().map(|x| self.scalar_lit(elem, *x)).collect();
        Ok(format!("{ty}({})", parts?.join(", ")))
    }

    /// A constant of type `t`'s scalar kind, as a typed literal.
    fn k(&mut self, t: Type, x: f64) -> String {
        self.scalar_lit(t.elem().unwrap_or(Elem::Float), x)
            .unwrap_or_else(|_| "0.0".into())
    }

    // ---- inputs ----

    /// A raw value in this stage: a varying or, in the vertex stage, what the vertex stage
    /// computes it from (the pass-through of `vs_main`'s tail); a scene value from its uniform.
    fn raw(&mut self, body: &Body, r: Raw) -> String {
        match r {
            Raw::Time => return "scene.time.x".into(),
            Raw::LightPos => return "scene.light_pos".into(),
            Raw::LightColor => return "scene.light_color.xyz".into(),
            Raw::Ambient => return "scene.ambient.xyz".into(),
            Raw::CameraPos => return "scene.camera_pos.xyz".into(),
            Raw::View => return "scene.view".into(),
            Raw::NormalMatrix => {
                return "mat3x3<f32>(object.normal_matrix[0].xyz, object.normal_matrix[1].xyz, object.normal_matrix[2].xyz)".into();
            }
            _ => {}
        }
        match body.stage {
            Stage::Fragment => format!("v.{}", r.name()),
            Stage::Vertex if body.displaced && matches!(r, Raw::WorldPos | Raw::ObjPos) => {
                if r == Raw::WorldPos {
                    "world.xyz".into()
                } else {
                    "obj_pos".into()
                }
            }
            Stage::Vertex if body.displaced && matches!(r, Raw::WorldNormal | Raw::ObjNormal) => {
                let n = self.displaced_normal.clone();
                if r == Raw::WorldNormal {
                    format!("(object.normal_matrix * vec4<f32>({n}, 0.0)).xyz")
                } else {
                    n
                }
            }
            Stage::Vertex => {
                let a = Attribute::of(r).map(|a| format!("in.{}", a.name()));
                let a = a.unwrap_or_default();
                match r {
                    Raw::WorldPos => format!("(object.model * vec4<f32>({a}, 1.0)).xyz"),
                    Raw::WorldNormal => {
                        format!("(object.normal_matrix * vec4<f32>({a}, 0.0)).xyz")
                    }
                    Raw::WorldTangent => {
                        format!("vec4<f32>((object.model * vec4<f32>({a}.xyz, 0.0)).xyz, {a}.w)")
                    }
                    Raw::ObjTangent => format!("{a}.xyz"),
                    _ => a,
                }
            }
        }
    }

    // ---- expressions ----

    fn arg(&self, body: &Body, h: Handle) -> String {
        body.names[&h].clone()
    }

    fn property(&mut self, body: &Body, index: u32, t: Type) -> String {
        let p = &self.m.properties()[index as usize];
        let stored = layout::stored_type(p);
        let access = format!("material.{}", crate::names::member(p));
        let _ = body;
        if stored == t || self.ty(stored) == self.ty(t) {
            access
        } else {
            format!("{}({access})", self.ty(t))
        }
    }

    fn sample(
        &mut self,
        body: &mut Body,
        texture: u32,
        coord: Handle,
        lod: Option<Handle>,
    ) -> String {
        let p = &self.m.properties()[texture as usize];
        let (t, s) = (crate::names::texture(p), crate::names::sampler(p));
        let c = self.arg(body, coord);
        match (lod, body.stage) {
            (Some(l), _) => format!("textureSampleLevel({t}, {s}, {c}, {})", self.arg(body, l)),
            (None, Stage::Vertex) => format!("textureSampleLevel({t}, {s}, {c}, 0.0)"),
            (None, Stage::Fragment) => format!("textureSample({t}, {s}, {c})"),
        }
    }

    fn expr(&mut self, body: &mut Body, h: Handle) -> Result<String, String> {
        let e = self.module.expr(h);
        let t = e.ty;
        let arg_ty = |a: Handle| self.module.ty(a);
        Ok(match &e.op {
            Op::Literal(l) => self.literal(t, &l.0)?,
            Op::Input(raw) => self.raw(body, *raw),
            Op::Property(p) => self.property(body, *p, t),
            Op::Sample {
                texture,
                coord,
                lod,
            } => self.sample(body, *texture, *coord, *lod),
            // In the vertex stage the term is its value; the fragment stage reads its varying.
            Op::Interpolated { value, .. } if body.stage == Stage::Vertex => self.arg(body, *value),
            Op::Interpolated { .. } => {
                let name = &self
                    .plan
                    .interface
                    .vertex_terms
                    .iter()
                    .find(|t| t.expr == h)
                    .expect("the plan has a varying for every term the fragment stage reads")
                    .varying;
                let wide = self.ty(t.with_elem(Elem::Float));
                let ty = self.ty(t);
                if ty == wide {
                    format!("v.{name}")
                } else {
                    format!("{ty}(v.{name})")
                }
            }
            Op::Convert(a) | Op::Splat(a) => {
                let ty = self.ty(t);
                let a_text = self.arg(body, *a);
                if self.ty(arg_ty(*a)) == ty {
                    a_text
                } else {
                    format!("{ty}({a_text})")
                }
            }
            Op::Swizzle(a, idx) => {
                let at = arg_ty(*a);
                let a_text = self.arg(body, *a);
                match at {
                    Type::Matrix { cols, .. } => {
                        let parts: Vec<String> = idx
                            .iter()
                            .map(|&k| format!("{a_text}[{}][{}]", k / cols, k % cols))
                            .collect();
                        if parts.len() == 1 {
                            parts[0].clone()
                        } else {
                            format!("{}({})", self.ty(t), parts.join(", "))
                        }
                    }
                    _ if at.is_scalar() => {
                        if idx.len() == 1 {
                            a_text
                        } else {
                            format!("{}({a_text})", self.ty(t))
                        }
                    }
                    _ => {
                        let mask: String = idx
                            .iter()
                            .map(|&i| ['x', 'y', 'z', 'w'][i as usize])
                            .collect();
                        format!("{a_text}.{mask}")
                    }
                }
            }
            Op::Compose(parts) => {
                let parts: Vec<String> = parts.iter().map(|p| self.arg(body, *p)).collect();
                format!("{}({})", self.ty(t), parts.join(", "))
            }
            Op::Unary(u, a) => {
                let x = self.arg(body, *a);
                let at = arg_ty(*a);
                match u {
                    UnaryOp::Negate => format!("-({x})"),
                    UnaryOp::Abs => format!("abs({x})"),
                    UnaryOp::Floor => format!("floor({x})"),
                    UnaryOp::Round => format!("round({x})"),
                    UnaryOp::Fract => format!("fract({x})"),
                    UnaryOp::Sqrt => format!("sqrt({x})"),
                    UnaryOp::Rsqrt => format!("inverseSqrt({x})"),
                    UnaryOp::Sin => format!("sin({x})"),
                    UnaryOp::Cos => format!("cos({x})"),
                    UnaryOp::Exp2 => format!("exp2({x})"),
                    UnaryOp::Log2 => format!("log2({x})"),
                    UnaryOp::Saturate => format!("saturate({x})"),
                    UnaryOp::Length => format!("length({x})"),
                    // WGSL's derivatives take f32 only: a half value goes through f32.
                    UnaryOp::Dpdx | UnaryOp::Dpdy | UnaryOp::Fwidth => {
                        let f = match u {
                            UnaryOp::Dpdx => "dpdx",
                            UnaryOp::Dpdy => "dpdy",
                            _ => "fwidth",
                        };
                        let ty = self.ty(at);
                        let wide = self.ty(at.with_elem(Elem::Float));
                        if ty == wide {
                            format!("{f}({x})")
                        } else {
                            format!("{ty}({f}({wide}({x})))")
                        }
                    }
                    UnaryOp::Transpose => format!("transpose({x})"),
                }
            }
            Op::Binary(b, x, y) => {
                let (xa, ya) = (self.arg(body, *x), self.arg(body, *y));
                let xt = arg_ty(*x);
                match b {
                    BinaryOp::Add => format!("({xa} + {ya})"),
                    BinaryOp::Subtract => format!("({xa} - {ya})"),
                    BinaryOp::Multiply => format!("({xa} * {ya})"),
                    BinaryOp::Divide => format!("({xa} / {ya})"),
                    BinaryOp::Min => format!("min({xa}, {ya})"),
                    BinaryOp::Max => format!("max({xa}, {ya})"),
                    BinaryOp::Pow => format!("pow({xa}, {ya})"),
                    BinaryOp::Less => format!("({xa} < {ya})"),
                    BinaryOp::LessEqual => format!("({xa} <= {ya})"),
                    BinaryOp::Greater => format!("({xa} > {ya})"),
                    BinaryOp::Equal => format!("({xa} == {ya})"),
                    BinaryOp::Step => format!("step({xa}, {ya})"),
                    BinaryOp::Dot if xt.is_scalar() => format!("({xa} * {ya})"),
                    BinaryOp::Dot => format!("dot({xa}, {ya})"),
                    BinaryOp::Cross => format!("cross({xa}, {ya})"),
                    BinaryOp::Distance => format!("distance({xa}, {ya})"),
                    BinaryOp::Reflect if xt.is_scalar() => {
                        format!("({xa} - {} * {ya} * {xa} * {ya})", self.k(xt, 2.0))
                    }
                    BinaryOp::Reflect => format!("reflect({xa}, {ya})"),
                    // Cg matrices are stored row-major, so WGSL sees their transposes:
                    // mul(M, v) = v * M', mul(v, M) = M' * v, mul(A, B) = B' * A'.
                    BinaryOp::Mul => format!("({ya} * {xa})"),
                }
            }
            Op::Ternary(op, a, b, c) => {
                let (aa, ba, ca) = (self.arg(body, *a), self.arg(body, *b), self.arg(body, *c));
                match op {
                    TernaryOp::Clamp => format!("clamp({aa}, {ba}, {ca})"),
                    TernaryOp::Lerp => format!("mix({aa}, {ba}, {ca})"),
                    TernaryOp::Select => format!("select({aa}, {ba}, {ca})"),
                }
            }
        })
    }

    fn local_name(&mut self, body: &mut Body, h: Handle) -> String {
        let e = self.module.expr(h);
        let origin = e.origin;
        let mut name = if let Op::Input(raw) = e.op {
            format!("in_{}", raw.name())
        } else if let Some(input) = origin.input {
            let k = body.per_input.entry(input).or_insert(0);
            let name = crate::names::input_local(&input.name(), origin.port.is_some(), *k);
            if origin.port.is_none() {
                *k += 1;
            }
            name
        } else {
            let node = self.module.node_id(origin);
            let k = body.per_node.entry(origin.node).or_insert(0);
            let name = crate::names::local(node, origin.port, *k);
            if origin.port.is_none() {
                *k += 1;
            }
            name
        };
        while !body.taken.insert(name.clone()) {
            name.push('_');
        }
        self.local_nodes.insert(name.clone(), origin.node);
        name
    }

    /// Emits the live expressions for `roots` into `body`.
    fn emit_stage(&mut self, body: &mut Body, live: &[bool]) {
        for (i, is_live) in live.iter().enumerate() {
            if !is_live {
                continue;
            }
            let h = Handle(i as u32);
            let e = self.module.expr(h);
            let text = match self.expr(body, h) {
                Ok(t) => t,
                Err(msg) => {
                    self.errors.push((e.origin.node, msg));
                    "0".into()
                }
            };
            // Literals, uniform reads and raw values that are a plain access (`v.uv0`) are used
            // by name; so is a conversion that WGSL does not see (half stored as f32, say).
            let trivial = match e.op {
                Op::Literal(_) | Op::Property(_) => true,
                Op::Input(_) => is_access(&text),
                _ => false,
            };
            if trivial || is_plain_name(&text) {
                body.names.insert(h, text);
            } else {
                let name = self.local_name(body, h);
                let ty = self.ty(e.ty);
                body.lines.push(Line {
                    name: name.clone(),
                    ty,
                    expr: text,
                });
                body.names.insert(h, name);
            }
        }
    }

    pub fn write(mut self) -> Result<Emitted, EmitError> {
        let m = self.m;
        let surface = m.roots().surface;

        // Fragment stage.
        let plan = self.plan;
        let mut frag = Body::new(Stage::Fragment);
        self.emit_stage(&mut frag, &plan.stages.fragment);
        let mut frag_tail = String::new();
        match surface {
            Some(s) => {
                let (c, a) = (self.arg(&frag, s.color), self.arg(&frag, s.alpha));
                if let Some(clip) = s.alpha_clip {
                    let _ = writeln!(
                        frag_tail,
                        "    if ({a} < {:?}f) {{\n        discard;\n    }}",
                        clip as f32
                    );
                }
                let _ = writeln!(frag_tail, "    return vec4<f32>({c}, {a});");
            }
            None => frag_tail.push_str("    return vec4<f32>(0.5, 0.5, 0.5, 1.0);\n"),
        }

        // Vertex stage: vertex_output's expressions, then the pass-through of what the fragment
        // stage reads.
        let mut vert = Body::new(Stage::Vertex);
        self.emit_stage(&mut vert, &plan.stages.vertex);
        let obj_pos = match m.roots().vertex_position {
            Some(h) => self.arg(&vert, h),
            None => "in.position".into(),
        };
        let obj_normal = m.roots().vertex_normal.map(|h| self.arg(&vert, h));
        let mut vtail = String::new();
        let world = "object.model * vec4<f32>(obj_pos, 1.0)";
        // Vertex-evaluated terms: computed after vertex_output from the displaced data (what
        // the fragment stage would see at the vertex), written to their varyings below.
        let terms = &plan.interface.vertex_terms;
        let mut term_values = Vec::new();
        if terms.is_empty() {
            let _ = writeln!(vtail, "    let obj_pos = {obj_pos};");
            let _ = writeln!(vtail, "    let world = {world};");
        } else {
            for (name, ty, expr) in [
                ("obj_pos", "vec3<f32>", obj_pos.clone()),
                ("world", "vec4<f32>", world.to_owned()),
            ] {
                vert.taken.insert(name.to_owned());
                vert.lines.push(Line {
                    name: name.to_owned(),
                    ty: ty.to_owned(),
                    expr,
                });
            }
            self.displaced_normal = match &obj_normal {
                Some(n) => n.clone(),
                None => "in.normal".into(),
            };
            let mut tv = Body::new(Stage::Vertex);
            tv.displaced = true;
            tv.taken = std::mem::take(&mut vert.taken);
            tv.per_node = std::mem::take(&mut vert.per_node);
            self.emit_stage(&mut tv, &plan.stages.terms);
            for term in terms {
                let Op::Interpolated { value, .. } = self.module.expr(term.expr).op else {
                    unreachable!("a vertex term is an Interpolated expression")
                };
                let (h, name) = (term.expr, &term.varying);
                let value = &value;
                let t = self.module.ty(h);
                let (ty, wide) = (self.ty(t), self.ty(t.with_elem(Elem::Float)));
                let v = self.arg(&tv, *value);
                let v = if ty == wide {
                    v
                } else {
                    format!("{wide}({v})")
                };
                term_values.push((name.clone(), wide, v));
            }
            vert.lines.append(&mut tv.lines);
        }
        let _ = writeln!(vtail, "    var out: Varyings;");
        let _ = writeln!(vtail, "    out.clip = scene.view_proj * world;");
        let varyings: Vec<Raw> = plan
            .interface
            .varyings
            .iter()
            .filter_map(|v| match v.carries {
                Carries::Raw(r) => Some(r),
                Carries::Term(_) => None,
            })
            .collect();
        for r in &varyings {
            let name = r.name();
            let value = match r {
                Raw::WorldPos => "world.xyz".to_owned(),
                Raw::ObjPos => "obj_pos".to_owned(),
                Raw::WorldNormal | Raw::ObjNormal => {
                    let n = match &obj_normal {
                        Some(n) => n.clone(),
                        None => "in.normal".into(),
                    };
                    if *r == Raw::WorldNormal {
                        format!("(object.normal_matrix * vec4<f32>({n}, 0.0)).xyz")
                    } else {
                        n
                    }
                }
                other => self.raw(&vert, *other),
            };
            let _ = writeln!(vtail, "    out.{name} = {value};");
        }
        for (name, _, value) in &term_values {
            let _ = writeln!(vtail, "    out.{name} = {value};");
        }
        let _ = writeln!(vtail, "    return out;");

        if let Some((node, message)) = self.errors.first().cloned() {
            return Err(EmitError { node, message });
        }

        // Assemble.
        let layout = &plan.layout;
        let mut out = String::new();
        if plan.interface.uses_f16 {
            out.push_str("enable f16;\n\n");
        }
        let _ = writeln!(
            out,
            "// Generated by matgraph from \"{}\". Do not edit.",
            escape_comment(m.name())
        );
        out.push_str(&scene_decls());
        if !layout.members.is_empty() {
            out.push_str("\nstruct MaterialUniforms {\n");
            for mem in &layout.members {
                let _ = writeln!(
                    out,
                    "    {}: {}, // offset {}, size {}",
                    mem.name,
                    mem.wgsl(),
                    mem.offset,
                    mem.size
                );
            }
            out.push_str("}\n@group(1) @binding(0) var<uniform> material: MaterialUniforms;\n");
        }
        for t in &layout.textures {
            let kind = if t.cube {
                "texture_cube<f32>"
            } else {
                "texture_2d<f32>"
            };
            let _ = writeln!(
                out,
                "@group(1) @binding({}) var {}: {kind};",
                t.texture_binding, t.texture
            );
            let _ = writeln!(
                out,
                "@group(1) @binding({}) var {}: sampler;",
                t.sampler_binding, t.sampler
            );
        }
        out.push_str("\nstruct VertexIn {\n");
        for a in &plan.interface.attributes {
            let ty = self.ty(a.ty());
            let _ = writeln!(out, "    @location({}) {}: {ty},", a.location, a.name());
        }
        out.push_str("}\n\nstruct Varyings {\n    @builtin(position) clip: vec4<f32>,\n");
        for v in &plan.interface.varyings {
            let ty = self.ty(v.ty);
            let _ = writeln!(out, "    @location({}) {}: {ty},", v.location, v.name);
        }
        out.push_str("}\n");
        let vs = split::stage_body(
            &vert.lines,
            &vtail,
            "vs",
            "in: VertexIn",
            "in",
            self.split_at,
        );
        let fs = split::stage_body(
            &frag.lines,
            &frag_tail,
            "fs",
            "v: Varyings",
            "v",
            self.split_at,
        );
        let (vtail, frag_tail) = (&vs.tail, &fs.tail);
        for part in [&vs, &fs] {
            out.push_str(&part.privates);
            out.push_str(&part.functions);
        }
        let _ = write!(
            out,
            "\n@vertex\nfn vs_main(in: VertexIn) -> Varyings {{\n{}{vtail}}}\n",
            vs.entry
        );
        let _ = write!(
            out,
            "\n@fragment\nfn fs_main(v: Varyings) -> @location(0) vec4<f32> {{\n{}{frag_tail}}}\n",
            fs.entry
        );

        Ok(Emitted {
            wgsl: out,
            local_nodes: self.local_nodes,
        })
    }
}

/// `v.world_pos`, `scene.light_color.xyz`: reading it again costs nothing.
fn is_access(s: &str) -> bool {
    s.bytes()
        .all(|c| c.is_ascii_alphanumeric() || c == b'_' || c == b'.')
}

fn is_plain_name(s: &str) -> bool {
    s.bytes().all(|c| c.is_ascii_alphanumeric() || c == b'_')
        && s.starts_with(|c: char| c.is_ascii_alphabetic())
}

fn escape_comment(s: &str) -> String {
    // WGSL line comments end at any line break, including U+2028 and U+2029.
    s.chars()
        .map(|c| {
            if c.is_control() || matches!(c, '\u{2028}' | '\u{2029}') {
                ' '
            } else {
                c
            }
        })
        .collect()
}

/// The scene interface every material shares (spec section 6), declared from
/// `ir::SCENE_UNIFORM` and `ir::OBJECT_UNIFORM`.
pub fn scene_decls() -> String {
    let mut out = String::new();
    for (name, members) in [("Scene", SCENE_UNIFORM), ("Object", OBJECT_UNIFORM)] {
        let _ = writeln!(out, "\nstruct {name} {{");
        for m in members {
            if !m.doc.is_empty() {
                let _ = writeln!(out, "    // {}", m.doc);
            }
            let ty = if m.matrix { "mat4x4<f32>" } else { "vec4<f32>" };
            let _ = writeln!(out, "    {}: {ty},", m.name);
        }
        out.push_str("}\n");
    }
    out.push_str("\n@group(0) @binding(0) var<uniform> scene: Scene;\n@group(0) @binding(1) var<uniform> object: Object;\n");
    out
}
