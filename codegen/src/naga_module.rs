//! The naga `Module` of a material, built from the IR and its [`Plan`]: the one backend. It
//! is what naga validates, what the WGSL text is written from (naga's WGSL writer, `wgsl.rs`),
//! what naga's other targets write and what the renderers hand wgpu, so no compile parses our
//! own text (naga's WGSL front end was most of a big compile: docs/compile_time.md).
//!
//! It declares what the plan says (attributes, varyings, bindings, the uniform layout) and
//! builds each stage's live expressions (the plan's `Stages`) op by op. Each expression that
//! becomes a local is named after its node or input (`n_tint_out`, `in_light_dir`), each
//! uniform read after its member (`scene_light_pos`, loaded once per function), so the text
//! traces to the graph. A stage of more than [`SPLIT_LOCALS`] locals is built as part functions
//! (`fs_part_0`, ...) called in order by the entry point; a value read outside its part goes
//! through a private variable (`fs_n_tint_out`) that its part assigns at its end.
//!
//! Vertex-evaluated terms (`Op::Interpolated`) are computed in `vs_main` after `vertex_output`,
//! from the displaced position and normal (a second pass over the IR in the same stage), and
//! read by `fs_main` from their varyings `vt_{node}_{term}`.
//!
//! Every function expression's span is its IR index (`Span::new(i, i + 1)`), so a validation
//! error names the node behind it ([`node_of_span`]).

use crate::Options;
use crate::layout::{self, Layout};
use crate::plan::{Attribute, Carries, Plan};
use crate::scalar;
use matgraph_graph::eval::{self, Emulation};
use matgraph_graph::ir::{
    BinaryOp, FastMap, Handle, Input, Module as Ir, OBJECT_UNIFORM, Op, Raw, SCENE_UNIFORM,
    TernaryOp, UnaryOp, UniformMember, uniform_offsets,
};
use matgraph_graph::{Elem, Material, NO_SURFACE_COLOR, Type};
use naga::{
    AddressSpace, Binding, BuiltIn, Expression as E, Function, FunctionArgument, FunctionResult,
    GlobalVariable, Literal, MathFunction as M, ResourceBinding, ScalarKind, Span, Statement,
    StructMember, TypeInner, VectorSize,
};
use std::collections::HashMap;

type Ex = naga::Handle<E>;
type Ty = naga::Handle<naga::Type>;

/// No expression: spans of expressions that no IR expression stands behind.
const NO_SPAN: Span = Span::UNDEFINED;

/// The index of the shared uniform member `name`; evaluated in constants, so a name missing
/// from `ir::SCENE_UNIFORM` / `OBJECT_UNIFORM` fails the build.
const fn member(members: &[UniformMember], name: &str) -> u32 {
    let mut i = 0;
    while i < members.len() {
        let (a, b) = (members[i].name.as_bytes(), name.as_bytes());
        if a.len() == b.len() {
            let mut k = 0;
            while k < a.len() && a[k] == b[k] {
                k += 1;
            }
            if k == a.len() {
                return i as u32;
            }
        }
        i += 1;
    }
    panic!("no such uniform member")
}

const VIEW_PROJ: u32 = member(SCENE_UNIFORM, "view_proj");
const VIEW: u32 = member(SCENE_UNIFORM, "view");
const CAMERA_POS: u32 = member(SCENE_UNIFORM, "camera_pos");
const LIGHT_POS: u32 = member(SCENE_UNIFORM, "light_pos");
const LIGHT_COLOR: u32 = member(SCENE_UNIFORM, "light_color");
const AMBIENT: u32 = member(SCENE_UNIFORM, "ambient");
const TIME: u32 = member(SCENE_UNIFORM, "time");
const MODEL: u32 = member(OBJECT_UNIFORM, "model");
const NORMAL_MATRIX: u32 = member(OBJECT_UNIFORM, "normal_matrix");

/// The IR index behind a function expression's span, if any.
pub fn node_of_span(span: Span, ir: &Ir) -> Option<u32> {
    let r = span.to_range()?;
    ir.exprs.get(r.start).map(|e| e.origin.node)
}

#[derive(Copy, Clone, PartialEq, Eq)]
enum Stage {
    Vertex,
    Fragment,
}

struct Globals {
    scene: naga::Handle<GlobalVariable>,
    object: naga::Handle<GlobalVariable>,
    material: Option<naga::Handle<GlobalVariable>>,
    /// Per property index: (texture, sampler).
    textures: HashMap<usize, (naga::Handle<GlobalVariable>, naga::Handle<GlobalVariable>)>,
    /// Per property index: its member of the material struct.
    members: HashMap<usize, u32>,
}

struct Builder<'m> {
    m: &'m Material,
    ir: &'m Ir,
    plan: &'m Plan,
    module: naga::Module,
    types: HashMap<Type, Ty>,
    emu: Emulation,
    /// A stage with more locals than this is written as part functions of at most this many.
    split_at: usize,
    /// Constants that the target's types cannot hold: (node, message).
    errors: Vec<(u32, String)>,
    /// Each custom function, imported into the module once (by the function's address).
    customs: HashMap<usize, naga::Handle<naga::Function>>,
}

/// The most locals a stage function holds before the stage is split into part functions:
/// naga's WGSL front end is quadratic in one function's length (docs/compile_time.md), and the
/// text written from this module is parsed by whoever uses it.
pub const SPLIT_LOCALS: usize = 256;

/// An emission failure that names the node (e.g. a constant that does not fit f16).
#[derive(Debug)]
pub struct EmitError {
    pub node: u32,
    pub message: String,
}

/// The members of an entry point's argument struct, by what they hold.
#[derive(Default)]
struct Fields {
    /// `VertexIn`'s member per attribute location.
    attributes: HashMap<Attribute, u32>,
    /// `Varyings`' member per raw value.
    raws: HashMap<Raw, u32>,
    /// `Varyings`' member per vertex-evaluated term.
    terms: HashMap<Handle, u32>,
}

/// One function under construction: its expressions, the statements so far and the
/// expressions not yet covered by an `Emit`.
struct Func {
    f: Function,
    emit_from: Option<usize>,
    /// Uniform members loaded in this function, by (variable, member).
    loads: HashMap<(Global, u32), Ex>,
    /// Values of the stage's earlier functions read here, through their private variables.
    imports: HashMap<Value, Ex>,
    /// The private variables this function assigns at its end, and their values.
    exports: Vec<(Global, Ex)>,
    /// Named locals so far (a part is full at `SPLIT_LOCALS`).
    named: usize,
}

impl Func {
    fn new() -> Func {
        Func {
            f: Function::default(),
            emit_from: None,
            loads: HashMap::new(),
            imports: HashMap::new(),
            exports: Vec::new(),
            named: 0,
        }
    }
}

type Global = naga::Handle<GlobalVariable>;

/// A value computed in one of a stage's functions, with its type.
#[derive(Copy, Clone, PartialEq, Eq, Hash)]
struct Value {
    func: usize,
    ex: Ex,
    ty: Ty,
}

/// One stage under construction: its entry point, or (a stage longer than `split_at` locals)
/// part functions called in order by the entry point, which is then the last function.
struct Body {
    stage: Stage,
    funcs: Vec<Func>,
    /// The function being built.
    cur: usize,
    /// Locals per part where the stage is split.
    split: Option<usize>,
    /// Per IR expression: its value (literals have none: they are built where they are used).
    values: Vec<Option<Value>>,
    /// The span new expressions get (the IR expression being built).
    span: Span,
    /// The argument struct's members (`VertexIn` or `Varyings`).
    fields: Fields,
    /// In the vertex stage after `vertex_output`: the displaced data, from which the raw
    /// values that the vertex-evaluated terms read are computed.
    displaced: Option<Displaced>,
    /// The private variable of each value read outside its function.
    privates: HashMap<Value, Global>,
    /// How many intermediate locals each node and input has had (`n_tint_3`).
    per_node: FastMap<u32, usize>,
    per_input: FastMap<Input, usize>,
}

/// `vs_main`'s position and normal after `vertex_output`.
#[derive(Copy, Clone)]
struct Displaced {
    obj_pos: Value,
    /// `object.model * vec4<f32>(obj_pos, 1.0)`.
    world: Value,
    /// vertex_output's normal or the mesh's (`None` when the terms read no normal, so that the
    /// plan declared no normal attribute for them).
    obj_normal: Option<Value>,
}

impl Body {
    fn new(stage: Stage, n: usize, split: Option<usize>) -> Body {
        Body {
            stage,
            funcs: vec![Func::new()],
            cur: 0,
            split,
            values: vec![None; n],
            span: NO_SPAN,
            fields: Fields::default(),
            displaced: None,
            privates: HashMap::new(),
            per_node: FastMap::default(),
            per_input: FastMap::default(),
        }
    }

    fn func(&mut self) -> &mut Func {
        &mut self.funcs[self.cur]
    }

    fn push(&mut self, e: E) -> Ex {
        let span = self.span;
        let func = self.func();
        if e.needs_pre_emit() {
            Self::flush_func(func);
            return func.f.expressions.append(e, span);
        }
        if func.emit_from.is_none() {
            func.emit_from = Some(func.f.expressions.len());
        }
        func.f.expressions.append(e, span)
    }

    /// An expression that no `Emit` may cover (a call's result: the `Call` statement makes it).
    fn push_result(&mut self, e: E) -> Ex {
        let span = self.span;
        let func = self.func();
        Self::flush_func(func);
        func.f.expressions.append(e, span)
    }

    fn flush_func(func: &mut Func) {
        if let Some(start) = func.emit_from.take() {
            let range = func.f.expressions.range_from(start);
            func.f.body.push(Statement::Emit(range), NO_SPAN);
        }
    }

    fn flush(&mut self) {
        Self::flush_func(self.func());
    }

    fn statement(&mut self, s: Statement) {
        self.flush();
        self.func().f.body.push(s, NO_SPAN);
    }

    fn index(&mut self, base: Ex, index: u32) -> Ex {
        self.push(E::AccessIndex { base, index })
    }

    fn binary(&mut self, op: naga::BinaryOperator, left: Ex, right: Ex) -> Ex {
        self.push(E::Binary { op, left, right })
    }

    fn math(&mut self, fun: M, arg: Ex, arg1: Option<Ex>, arg2: Option<Ex>) -> Ex {
        self.push(E::Math {
            fun,
            arg,
            arg1,
            arg2,
            arg3: None,
        })
    }

    /// A value made in the current function.
    fn here(&self, ex: Ex, ty: Ty) -> Value {
        Value {
            func: self.cur,
            ex,
            ty,
        }
    }

    /// Names `ex` (naga's WGSL writer then declares it as a `let` of that name).
    fn name(&mut self, ex: Ex, name: String) {
        let func = self.func();
        func.f.named_expressions.insert(ex, name);
        func.named += 1;
    }

    /// Starts the next part when the current one is full.
    fn next_part_if_full(&mut self) {
        if let Some(n) = self.split
            && self.funcs[self.cur].named >= n
        {
            self.funcs.push(Func::new());
            self.cur += 1;
        }
    }

    /// Where the stage is split, the entry point's own function, after the parts.
    fn enter_tail(&mut self) {
        if self.split.is_some() {
            self.funcs.push(Func::new());
            self.cur = self.funcs.len() - 1;
        }
    }
}

fn size(n: u8) -> VectorSize {
    match n {
        2 => VectorSize::Bi,
        3 => VectorSize::Tri,
        _ => VectorSize::Quad,
    }
}

/// Builds the module of a material from its IR and its [`Plan`], splitting a stage of more
/// than `split_at` locals into part functions (see [`SPLIT_LOCALS`]).
pub fn build(
    m: &Material,
    options: &Options,
    plan: &Plan,
    split_at: usize,
) -> Result<naga::Module, EmitError> {
    let mut b = Builder {
        m,
        ir: m.module(),
        plan,
        module: naga::Module::default(),
        types: HashMap::new(),
        emu: Emulation::of(options.precision, options.shader_f16),
        split_at: split_at.max(1),
        errors: Vec::new(),
        customs: HashMap::new(),
    };
    let globals = b.globals(&plan.layout);
    let varyings = b.vertex(&globals);
    b.fragment(&globals, varyings);
    match b.errors.into_iter().next() {
        Some((node, message)) => Err(EmitError { node, message }),
        None => Ok(b.module),
    }
}

impl Builder<'_> {
    // ---- types ----

    fn scalar(&self, elem: Elem) -> naga::Scalar {
        match scalar::scalar(elem, self.plan.use_f16) {
            scalar::Scalar::F32 => naga::Scalar::F32,
            scalar::Scalar::F16 => naga::Scalar::F16,
            scalar::Scalar::I32 => naga::Scalar::I32,
            scalar::Scalar::Bool => naga::Scalar::BOOL,
        }
    }

    fn inner(&self, t: Type) -> TypeInner {
        match t {
            Type::Vector { elem, width: 1 } => TypeInner::Scalar(self.scalar(elem)),
            Type::Vector { elem, width } => TypeInner::Vector {
                size: size(width),
                scalar: self.scalar(elem),
            },
            // Cg's R x C matrix is WGSL's matRxC: R columns of C rows (its transpose).
            Type::Matrix { elem, rows, cols } => TypeInner::Matrix {
                columns: size(rows),
                rows: size(cols),
                scalar: self.scalar(elem),
            },
            Type::Texture2d | Type::TextureCube => TypeInner::Image {
                dim: if t == Type::Texture2d {
                    naga::ImageDimension::D2
                } else {
                    naga::ImageDimension::Cube
                },
                arrayed: false,
                class: naga::ImageClass::Sampled {
                    kind: ScalarKind::Float,
                    multi: false,
                },
            },
        }
    }

    fn ty(&mut self, t: Type) -> Ty {
        if let Some(h) = self.types.get(&t) {
            return *h;
        }
        let inner = self.inner(t);
        let h = self.add_type(None, inner);
        self.types.insert(t, h);
        h
    }

    fn add_type(&mut self, name: Option<&str>, inner: TypeInner) -> Ty {
        self.module.types.insert(
            naga::Type {
                name: name.map(str::to_owned),
                inner,
            },
            NO_SPAN,
        )
    }

    fn f32_ty(&mut self, width: u8) -> Ty {
        self.ty(Type::vector(Elem::Float, width))
    }

    fn mat4(&mut self) -> Ty {
        self.ty(Type::Matrix {
            elem: Elem::Float,
            rows: 4,
            cols: 4,
        })
    }

    fn struct_ty(&mut self, name: &str, members: Vec<(String, Ty, u32)>, span: u32) -> Ty {
        let members = members
            .into_iter()
            .map(|(name, ty, offset)| StructMember {
                name: Some(name),
                ty,
                binding: None,
                offset,
            })
            .collect();
        self.add_type(Some(name), TypeInner::Struct { members, span })
    }

    // ---- globals ----

    fn global(
        &mut self,
        name: &str,
        space: AddressSpace,
        (group, binding): (u32, u32),
        ty: Ty,
    ) -> naga::Handle<GlobalVariable> {
        self.module.global_variables.append(
            GlobalVariable {
                name: Some(name.to_owned()),
                space,
                binding: Some(ResourceBinding { group, binding }),
                ty,
                init: None,
                memory_decorations: Default::default(),
            },
            NO_SPAN,
        )
    }

    fn globals(&mut self, layout: &Layout) -> Globals {
        let (m4, v4) = (self.mat4(), self.f32_ty(4));
        let mut shared = |name: &str, members: &[UniformMember]| {
            let (offsets, span) = uniform_offsets(members);
            let fields = members
                .iter()
                .zip(offsets)
                .map(|(m, at)| (m.name.to_owned(), if m.matrix { m4 } else { v4 }, at))
                .collect();
            self.struct_ty(name, fields, span)
        };
        let scene_ty = shared("Scene", SCENE_UNIFORM);
        let object_ty = shared("Object", OBJECT_UNIFORM);
        let scene = self.global("scene", AddressSpace::Uniform, (0, 0), scene_ty);
        let object = self.global("object", AddressSpace::Uniform, (0, 1), object_ty);
        let mut members = HashMap::new();
        let material = (!layout.members.is_empty()).then(|| {
            let fields = layout
                .members
                .iter()
                .enumerate()
                .map(|(i, mem)| {
                    members.insert(mem.property, i as u32);
                    // Stored types are f32 / i32 whatever the precision.
                    let ty = self.ty(mem.ty);
                    (mem.name.clone(), ty, mem.offset)
                })
                .collect();
            let ty = self.struct_ty("MaterialUniforms", fields, layout.size);
            self.global("material", AddressSpace::Uniform, (1, 0), ty)
        });
        let mut textures = HashMap::new();
        for t in &layout.textures {
            let tex_ty = self.ty(if t.cube {
                Type::TextureCube
            } else {
                Type::Texture2d
            });
            let samp_ty = self.add_type(None, TypeInner::Sampler { comparison: false });
            let tex = self.global(
                &t.texture,
                AddressSpace::Handle,
                (1, t.texture_binding),
                tex_ty,
            );
            let samp = self.global(
                &t.sampler,
                AddressSpace::Handle,
                (1, t.sampler_binding),
                samp_ty,
            );
            textures.insert(t.property, (tex, samp));
        }
        Globals {
            scene,
            object,
            material,
            textures,
            members,
        }
    }

    /// A uniform struct member's value (`scene.view`), loaded once per function and named
    /// after the member (`scene_view`).
    fn uniform(&self, body: &mut Body, g: Global, member: u32) -> Ex {
        if let Some(&ex) = body.func().loads.get(&(g, member)) {
            return ex;
        }
        let ptr = body.push(E::GlobalVariable(g));
        let field = body.index(ptr, member);
        let ex = body.push(E::Load { pointer: field });
        let var = &self.module.global_variables[g];
        let member_name = match &self.module.types[var.ty].inner {
            TypeInner::Struct { members, .. } => members[member as usize].name.as_deref(),
            _ => None,
        };
        let name = format!(
            "{}_{}",
            var.name.as_deref().unwrap_or("uniform"),
            member_name.unwrap_or("member")
        );
        let func = body.func();
        func.f.named_expressions.insert(ex, name);
        func.loads.insert((g, member), ex);
        ex
    }

    /// `v` in the current function: itself, or, made in an earlier function of the stage, a load
    /// of the private variable that function assigns it to (`fs_n_tint_out`).
    fn get(&mut self, body: &mut Body, v: Value, label: impl FnOnce() -> String) -> Ex {
        if v.func == body.cur {
            return v.ex;
        }
        if let Some(&ex) = body.func().imports.get(&v) {
            return ex;
        }
        let local = body.funcs[v.func]
            .f
            .named_expressions
            .get(&v.ex)
            .cloned()
            .unwrap_or_else(label);
        let g = match body.privates.get(&v) {
            Some(&g) => g,
            None => {
                let prefix = match body.stage {
                    Stage::Vertex => "vs",
                    Stage::Fragment => "fs",
                };
                let g = self.module.global_variables.append(
                    GlobalVariable {
                        name: Some(format!("{prefix}_{local}")),
                        space: AddressSpace::Private,
                        binding: None,
                        ty: v.ty,
                        init: None,
                        memory_decorations: Default::default(),
                    },
                    NO_SPAN,
                );
                body.funcs[v.func].exports.push((g, v.ex));
                body.privates.insert(v, g);
                g
            }
        };
        let pointer = body.push(E::GlobalVariable(g));
        let ex = body.push(E::Load { pointer });
        let func = body.func();
        func.f.named_expressions.insert(ex, local);
        func.imports.insert(v, ex);
        ex
    }

    /// The value of IR expression `h` in the current function. Literals are built where they
    /// are used, as the text would write them.
    fn arg(&mut self, body: &mut Body, h: Handle) -> Ex {
        let ir = self.ir;
        let e = ir.expr(h);
        if let Op::Literal(l) = &e.op {
            self.check_literal(e.origin.node, e.ty, &l.0);
            return self.literal(body, e.ty, &l.0);
        }
        let v = body.values[h.index()].expect("arguments come first");
        self.get(body, v, || match e.op {
            Op::Input(r) => format!("in_{}", r.name()),
            _ => format!("e{}", h.0),
        })
    }

    /// `h`'s value as a [`Value`] (for the displaced data, which later functions may read).
    fn value_of(&mut self, body: &mut Body, h: Handle) -> Value {
        let ex = self.arg(body, h);
        let ty = self.ty(self.ir.ty(h));
        body.here(ex, ty)
    }

    /// Records an error for a constant the target's type cannot hold (the writer's old check:
    /// an overflow to infinity would change the material's meaning).
    fn check_literal(&mut self, node: u32, t: Type, v: &[f64]) {
        let elem = t.elem().unwrap_or(Elem::Float);
        let rounded = self.emu.round(t, eval::Value::from_slice(v));
        for &x in rounded.as_slice() {
            let msg = match scalar::scalar(elem, self.plan.use_f16) {
                scalar::Scalar::F32 if !(x as f32).is_finite() => {
                    format!("the constant {x} does not fit a float (f32)")
                }
                scalar::Scalar::F16 if !half::f16::from_f64(x).is_finite() => {
                    format!("the constant {x} does not fit a half (|x| <= 65504)")
                }
                _ => continue,
            };
            self.errors.push((node, msg));
            return;
        }
    }

    // ---- constants ----

    fn scalar_literal(&self, elem: Elem, x: f64) -> Literal {
        match self.scalar(elem) {
            naga::Scalar::F16 => Literal::F16(half::f16::from_f64(x)),
            naga::Scalar::I32 => Literal::I32(x as i32),
            naga::Scalar::BOOL => Literal::Bool(x != 0.0),
            _ => Literal::F32(x as f32),
        }
    }

    fn literal(&mut self, body: &mut Body, t: Type, v: &[f64]) -> Ex {
        let elem = t.elem().unwrap_or(Elem::Float);
        let rounded = self.emu.round(t, eval::Value::from_slice(v));
        let v = rounded.as_slice();
        if t.is_scalar() {
            return body.push(E::Literal(self.scalar_literal(elem, v[0])));
        }
        if let Type::Vector { width, .. } = t
            && v.iter().all(|x| *x == v[0])
        {
            let value = body.push(E::Literal(self.scalar_literal(elem, v[0])));
            return body.push(E::Splat {
                size: size(width),
                value,
            });
        }
        let components = match t {
            Type::Matrix { rows, cols, .. } => (0..rows as usize)
                .map(|r| {
                    let col = Type::vector(elem, cols);
                    self.literal(body, col, &v[r * cols as usize..(r + 1) * cols as usize])
                })
                .collect(),
            _ => v
                .iter()
                .map(|x| body.push(E::Literal(self.scalar_literal(elem, *x))))
                .collect(),
        };
        let ty = self.ty(t);
        body.push(E::Compose { ty, components })
    }

    /// A constant of `t`'s shape and kind.
    fn splat(&mut self, body: &mut Body, t: Type, x: f64) -> Ex {
        let v = vec![x; t.components()];
        self.literal(body, t, &v)
    }

    /// An f32 vector from parts (`vec4<f32>(p, 1.0)`).
    fn compose_f32(&mut self, body: &mut Body, width: u8, components: Vec<Ex>) -> Ex {
        let ty = self.f32_ty(width);
        body.push(E::Compose { ty, components })
    }

    fn f32(&self, body: &mut Body, x: f32) -> Ex {
        body.push(E::Literal(Literal::F32(x)))
    }

    fn xyz(&self, body: &mut Body, v: Ex) -> Ex {
        use naga::SwizzleComponent::{X, Y, Z};
        body.push(E::Swizzle {
            size: VectorSize::Tri,
            vector: v,
            pattern: [X, Y, Z, X],
        })
    }

    /// `(m * vec4<f32>(v, w)).xyz`.
    fn transform(&mut self, body: &mut Body, m: Ex, v: Ex, w: f32) -> Ex {
        let w = self.f32(body, w);
        let v4 = self.compose_f32(body, 4, vec![v, w]);
        let r = body.binary(naga::BinaryOperator::Multiply, m, v4);
        self.xyz(body, r)
    }

    // ---- raw values ----

    /// A member of the entry point's argument struct.
    fn field(&self, body: &mut Body, index: u32) -> Ex {
        let arg = body.push(E::FunctionArgument(0));
        body.index(arg, index)
    }

    /// A vertex attribute (the plan declares every one the vertex stage reads).
    fn attribute(&self, body: &mut Body, a: Attribute) -> Ex {
        let index = body.fields.attributes[&a];
        self.field(body, index)
    }

    fn raw(&mut self, body: &mut Body, g: &Globals, r: Raw) -> Ex {
        let scene = |w: &Self, body: &mut Body, member: u32| w.uniform(body, g.scene, member);
        match r {
            Raw::Time => {
                let t = scene(self, body, TIME);
                return body.index(t, 0);
            }
            Raw::LightPos => return scene(self, body, LIGHT_POS),
            Raw::LightColor => {
                let v = scene(self, body, LIGHT_COLOR);
                return self.xyz(body, v);
            }
            Raw::Ambient => {
                let v = scene(self, body, AMBIENT);
                return self.xyz(body, v);
            }
            Raw::CameraPos => {
                let v = scene(self, body, CAMERA_POS);
                return self.xyz(body, v);
            }
            Raw::View => return scene(self, body, VIEW),
            Raw::NormalMatrix => {
                let nm = self.uniform(body, g.object, NORMAL_MATRIX);
                let cols = (0..3)
                    .map(|i| {
                        let c = body.index(nm, i);
                        self.xyz(body, c)
                    })
                    .collect();
                let ty = self.ty(Type::Matrix {
                    elem: Elem::Float,
                    rows: 3,
                    cols: 3,
                });
                return body.push(E::Compose {
                    ty,
                    components: cols,
                });
            }
            // The mesh's values: read below.
            Raw::WorldPos
            | Raw::WorldNormal
            | Raw::WorldTangent
            | Raw::ObjPos
            | Raw::ObjNormal
            | Raw::ObjTangent
            | Raw::Uv0
            | Raw::Uv1
            | Raw::Color => {}
        }
        if body.stage == Stage::Fragment {
            let index = body.fields.raws[&r];
            return self.field(body, index);
        }
        if let Some(d) = body.displaced {
            match r {
                Raw::WorldPos => {
                    let world = self.get(body, d.world, || "world".into());
                    return self.xyz(body, world);
                }
                Raw::ObjPos => return self.get(body, d.obj_pos, || "obj_pos".into()),
                Raw::WorldNormal | Raw::ObjNormal => {
                    let n = d
                        .obj_normal
                        .expect("the plan declares the normal the terms read");
                    let n = self.get(body, n, || "obj_normal".into());
                    if r == Raw::ObjNormal {
                        return n;
                    }
                    let nm = self.uniform(body, g.object, NORMAL_MATRIX);
                    return self.transform(body, nm, n, 0.0);
                }
                _ => {}
            }
        }
        // Spec section 6: the model and normal-matrix products of the mesh data.
        let model = |w: &Self, body: &mut Body| w.uniform(body, g.object, MODEL);
        let Some(a) = Attribute::of(r) else {
            unreachable!("the scene's uniforms are read above")
        };
        let x = self.attribute(body, a);
        match r {
            Raw::WorldPos => {
                let m = model(self, body);
                self.transform(body, m, x, 1.0)
            }
            Raw::WorldNormal => {
                let nm = self.uniform(body, g.object, NORMAL_MATRIX);
                self.transform(body, nm, x, 0.0)
            }
            Raw::WorldTangent => {
                let t3 = self.xyz(body, x);
                let m = model(self, body);
                let wt = self.transform(body, m, t3, 0.0);
                let w = body.index(x, 3);
                self.compose_f32(body, 4, vec![wt, w])
            }
            Raw::ObjTangent => self.xyz(body, x),
            _ => x,
        }
    }

    // ---- expressions ----

    /// Custom function `f` in the module (imported on its first call), or `None` after
    /// recording why it cannot be (`generate` compiled it before: only a bug gets here).
    fn custom(
        &mut self,
        f: &matgraph_graph::ir::custom::FnRef,
        node: u32,
    ) -> Option<naga::Handle<naga::Function>> {
        let key = std::sync::Arc::as_ptr(&f.0) as usize;
        if let Some(h) = self.customs.get(&key) {
            return Some(*h);
        }
        // Compiled by `generate`; compiled here only for a plan made without it.
        let plan = self.plan;
        let known = plan
            .customs
            .iter()
            .find(|(g, _)| std::sync::Arc::ptr_eq(g, &f.0))
            .map(|(_, c)| c);
        let made;
        let compiled = match known {
            Some(c) => c,
            None => match crate::custom::compile(f, plan.use_f16, self.m.spans()) {
                Ok(c) => {
                    made = c;
                    &made
                }
                Err(d) => {
                    self.errors.push((node, d.message));
                    return None;
                }
            },
        };
        let name = format!("custom_{}", f.node);
        let h = crate::custom::import(&mut self.module, compiled, &name);
        self.customs.insert(key, h);
        Some(h)
    }

    /// The value of IR expression `h`, its arguments already built: one arm per op kind.
    fn expr(&mut self, body: &mut Body, g: &Globals, h: Handle) -> Ex {
        let e = self.ir.expr(h);
        let t = e.ty;
        match &e.op {
            Op::Literal(l) => self.literal(body, t, &l.0),
            Op::Input(r) => self.raw(body, g, *r),
            // In the vertex stage the term is its value; the fragment stage reads its varying
            // (f32, whatever the term's precision).
            Op::Interpolated { value, .. } if body.stage == Stage::Vertex => self.arg(body, *value),
            Op::Interpolated { .. } => {
                let index = body.fields.terms[&h];
                let x = self.field(body, index);
                self.convert_to(body, x, t.with_elem(Elem::Float), t)
            }
            Op::Property(p) => {
                let index = g.members[&(*p as usize)];
                let material = g.material.expect("a material struct");
                let v = self.uniform(body, material, index);
                let stored = layout::stored_type(&self.m.properties()[*p as usize]);
                self.convert_to(body, v, stored, t)
            }
            Op::Sample {
                texture,
                coord,
                lod,
            } => self.sample(body, g, *texture, *coord, *lod),
            Op::Convert(a) => {
                let x = self.arg(body, *a);
                self.convert_to(body, x, self.ir.ty(*a), t)
            }
            Op::Custom(f, args) => {
                let arguments: Vec<Ex> = args.iter().map(|&a| self.arg(body, a)).collect();
                let Some(function) = self.custom(f, e.origin.node) else {
                    return self.literal(body, t, &vec![0.0; t.components()]);
                };
                let result = body.push_result(E::CallResult(function));
                body.statement(Statement::Call {
                    function,
                    arguments,
                    result: Some(result),
                });
                // naga's WGSL writer names a call's result `_eN`: a conversion to its own type
                // (free after any optimiser) takes the node's name (`n_poster_out`).
                let s = self.scalar(t.elem().unwrap_or(Elem::Float));
                body.push(E::As {
                    expr: result,
                    kind: s.kind,
                    convert: Some(s.width),
                })
            }
            Op::Splat(a) => {
                let x = self.arg(body, *a);
                match t.width() {
                    Some(w) if w > 1 => body.push(E::Splat {
                        size: size(w),
                        value: x,
                    }),
                    _ => x,
                }
            }
            Op::Swizzle(a, idx) => self.swizzle(body, *a, idx, t),
            Op::Compose(parts) => {
                let components = parts.iter().map(|p| self.arg(body, *p)).collect();
                let ty = self.ty(t);
                body.push(E::Compose { ty, components })
            }
            Op::Unary(u, a) => self.unary(body, *u, *a),
            Op::Binary(op, a, b) => self.binary(body, *op, *a, *b),
            Op::Ternary(op, a, b, c) => {
                let (x, y, z) = (self.arg(body, *a), self.arg(body, *b), self.arg(body, *c));
                match op {
                    TernaryOp::Clamp => body.math(M::Clamp, x, Some(y), Some(z)),
                    TernaryOp::Lerp => body.math(M::Mix, x, Some(y), Some(z)),
                    TernaryOp::Select => body.push(E::Select {
                        condition: z,
                        accept: y,
                        reject: x,
                    }),
                }
            }
        }
    }

    /// `x`, of type `from`, as type `to`: itself where the two are one naga type, else a
    /// conversion to `to`'s scalar.
    fn convert_to(&mut self, body: &mut Body, x: Ex, from: Type, to: Type) -> Ex {
        if self.inner(from) == self.inner(to) {
            return x;
        }
        let s = self.scalar(to.elem().unwrap_or(Elem::Float));
        body.push(E::As {
            expr: x,
            kind: s.kind,
            convert: Some(s.width),
        })
    }

    /// A texture sample: at `lod` when given; at level 0 in the vertex stage (no derivatives
    /// there), with implicit derivatives in the fragment stage.
    fn sample(
        &mut self,
        body: &mut Body,
        g: &Globals,
        texture: u32,
        coord: Handle,
        lod: Option<Handle>,
    ) -> Ex {
        let (tex, samp) = g.textures[&(texture as usize)];
        let image = body.push(E::GlobalVariable(tex));
        let sampler = body.push(E::GlobalVariable(samp));
        let coordinate = self.arg(body, coord);
        let level = match (lod, body.stage) {
            (Some(l), _) => naga::SampleLevel::Exact(self.arg(body, l)),
            (None, Stage::Vertex) => {
                naga::SampleLevel::Exact(body.push(E::Literal(Literal::F32(0.0))))
            }
            (None, Stage::Fragment) => naga::SampleLevel::Auto,
        };
        body.push(E::ImageSample {
            image,
            sampler,
            gather: None,
            coordinate,
            array_index: None,
            offset: None,
            level,
            depth_ref: None,
            clamp_to_edge: false,
        })
    }

    /// A swizzle of `a` by component indices `idx` (row-major `r * cols + c` for a matrix).
    fn swizzle(&mut self, body: &mut Body, a: Handle, idx: &[u8], t: Type) -> Ex {
        let at = self.ir.ty(a);
        let x = self.arg(body, a);
        match at {
            Type::Matrix { cols, .. } => {
                let parts: Vec<Ex> = idx
                    .iter()
                    .map(|&k| {
                        let c = body.index(x, (k / cols) as u32);
                        body.index(c, (k % cols) as u32)
                    })
                    .collect();
                if parts.len() == 1 {
                    parts[0]
                } else {
                    let ty = self.ty(t);
                    body.push(E::Compose {
                        ty,
                        components: parts,
                    })
                }
            }
            _ if at.is_scalar() => {
                if idx.len() == 1 {
                    x
                } else {
                    body.push(E::Splat {
                        size: size(idx.len() as u8),
                        value: x,
                    })
                }
            }
            _ if idx.len() == 1 => body.index(x, idx[0] as u32),
            _ => {
                use naga::SwizzleComponent as S;
                let c = |i: u8| [S::X, S::Y, S::Z, S::W][i as usize];
                let mut pattern = [S::X; 4];
                for (p, i) in pattern.iter_mut().zip(idx) {
                    *p = c(*i);
                }
                body.push(E::Swizzle {
                    size: size(idx.len() as u8),
                    vector: x,
                    pattern,
                })
            }
        }
    }

    fn unary(&mut self, body: &mut Body, u: UnaryOp, a: Handle) -> Ex {
        let x = self.arg(body, a);
        let math = |body: &mut Body, f: M| body.math(f, x, None, None);
        match u {
            UnaryOp::Negate => body.push(E::Unary {
                op: naga::UnaryOperator::Negate,
                expr: x,
            }),
            UnaryOp::Abs => math(body, M::Abs),
            UnaryOp::Floor => math(body, M::Floor),
            UnaryOp::Round => math(body, M::Round),
            UnaryOp::Fract => math(body, M::Fract),
            UnaryOp::Sqrt => math(body, M::Sqrt),
            UnaryOp::Rsqrt => math(body, M::InverseSqrt),
            UnaryOp::Sin => math(body, M::Sin),
            UnaryOp::Cos => math(body, M::Cos),
            UnaryOp::Exp2 => math(body, M::Exp2),
            UnaryOp::Log2 => math(body, M::Log2),
            UnaryOp::Saturate => math(body, M::Saturate),
            UnaryOp::Length => math(body, M::Length),
            UnaryOp::Transpose => math(body, M::Transpose),
            UnaryOp::Dpdx => self.derivative(body, naga::DerivativeAxis::X, x, a),
            UnaryOp::Dpdy => self.derivative(body, naga::DerivativeAxis::Y, x, a),
            UnaryOp::Fwidth => self.derivative(body, naga::DerivativeAxis::Width, x, a),
        }
    }

    /// A screen-space derivative of `x` (the value of `a`). WGSL's derivatives take f32 only:
    /// a half value goes through f32.
    fn derivative(&mut self, body: &mut Body, axis: naga::DerivativeAxis, x: Ex, a: Handle) -> Ex {
        let at = self.ir.ty(a);
        let wide = at.with_elem(Elem::Float);
        let narrow = self.inner(at) != self.inner(wide);
        let conv = |body: &mut Body, expr: Ex, s: naga::Scalar| {
            body.push(E::As {
                expr,
                kind: s.kind,
                convert: Some(s.width),
            })
        };
        let x = if narrow {
            conv(body, x, naga::Scalar::F32)
        } else {
            x
        };
        let d = body.push(E::Derivative {
            axis,
            ctrl: naga::DerivativeControl::None,
            expr: x,
        });
        if narrow {
            conv(body, d, self.scalar(at.elem().unwrap_or(Elem::Float)))
        } else {
            d
        }
    }

    fn binary(&mut self, body: &mut Body, op: BinaryOp, a: Handle, b: Handle) -> Ex {
        use naga::BinaryOperator as B;
        let (x, y) = (self.arg(body, a), self.arg(body, b));
        let xt = self.ir.ty(a);
        let math2 = |body: &mut Body, f: M| body.math(f, x, Some(y), None);
        match op {
            BinaryOp::Add => body.binary(B::Add, x, y),
            BinaryOp::Subtract => body.binary(B::Subtract, x, y),
            BinaryOp::Multiply => body.binary(B::Multiply, x, y),
            BinaryOp::Divide => body.binary(B::Divide, x, y),
            BinaryOp::Min => math2(body, M::Min),
            BinaryOp::Max => math2(body, M::Max),
            BinaryOp::Pow => math2(body, M::Pow),
            BinaryOp::Step => math2(body, M::Step),
            BinaryOp::Dot if xt.is_scalar() => body.binary(B::Multiply, x, y),
            BinaryOp::Dot => math2(body, M::Dot),
            BinaryOp::Cross => math2(body, M::Cross),
            BinaryOp::Distance => math2(body, M::Distance),
            BinaryOp::Reflect if xt.is_scalar() => {
                // x - 2 * y * x * y
                let two = self.splat(body, xt, 2.0);
                let k = body.binary(B::Multiply, two, y);
                let k = body.binary(B::Multiply, k, x);
                let k = body.binary(B::Multiply, k, y);
                body.binary(B::Subtract, x, k)
            }
            BinaryOp::Reflect => math2(body, M::Reflect),
            // Cg matrices are stored row-major, so WGSL sees their transposes.
            BinaryOp::Mul => body.binary(B::Multiply, y, x),
            BinaryOp::Less => body.binary(B::Less, x, y),
            BinaryOp::LessEqual => body.binary(B::LessEqual, x, y),
            BinaryOp::Greater => body.binary(B::Greater, x, y),
            BinaryOp::Equal => body.binary(B::Equal, x, y),
        }
    }

    /// Builds every expression of a stage's live set, in arena order.
    fn stage(&mut self, body: &mut Body, g: &Globals, live: &[bool]) {
        let ir = self.ir;
        for (i, is_live) in live.iter().enumerate() {
            if !is_live || matches!(ir.exprs[i].op, Op::Literal(_)) {
                continue;
            }
            body.next_part_if_full();
            let h = Handle(i as u32);
            body.span = Span::new(i as u32, i as u32 + 1);
            let before = body.func().f.expressions.len();
            let ex = self.expr(body, g, h);
            if ex.index() >= before && self.is_local(body, h, ex) {
                let name = self.local_name(body, h);
                body.name(ex, name);
            }
            let ty = self.ty(ir.exprs[i].ty);
            body.values[i] = Some(body.here(ex, ty));
        }
        body.span = NO_SPAN;
    }

    /// Whether the naga expression `ex` made for IR expression `h` is a local of its own: not
    /// a plain access (`v.uv0`, `in.position`), which the text reads where it is used, and not
    /// already named (a uniform read, a value of another part).
    fn is_local(&self, body: &Body, h: Handle, ex: Ex) -> bool {
        let f = &body.funcs[body.cur].f;
        let x = &f.expressions[ex];
        if x.needs_pre_emit() || f.named_expressions.contains_key(&ex) {
            return false;
        }
        match self.ir.expr(h).op {
            Op::Input(_) | Op::Interpolated { .. } | Op::Property(_) => {
                !matches!(x, E::AccessIndex { .. })
            }
            _ => true,
        }
    }

    /// The local's name: after the geometric input it lowers (`in_light_dir`,
    /// `in_light_dir_3`) or its node and port (`n_tint_out`), numbered for a node's
    /// intermediate values (`n_tint_3`).
    fn local_name(&self, body: &mut Body, h: Handle) -> String {
        let e = self.ir.expr(h);
        let origin = e.origin;
        if let Op::Input(raw) = e.op {
            return format!("in_{}", raw.name());
        }
        if let Some(input) = origin.input {
            let k = body.per_input.entry(input).or_insert(0);
            let name = crate::names::input_local(&input.name(), origin.port.is_some(), *k);
            if origin.port.is_none() {
                *k += 1;
            }
            return name;
        }
        let node = self.ir.node_id(origin);
        let k = body.per_node.entry(origin.node).or_insert(0);
        let name = crate::names::local(node, origin.port, *k);
        if origin.port.is_none() {
            *k += 1;
        }
        name
    }

    /// Part functions of at most `split_at` locals where the stage's live expressions (those
    /// that become locals) are more than that.
    fn split_for(&self, lives: &[&[bool]]) -> Option<usize> {
        let locals: usize = lives
            .iter()
            .map(|live| {
                live.iter()
                    .zip(&self.ir.exprs)
                    .filter(|(l, e)| **l && !matches!(e.op, Op::Literal(_) | Op::Property(_)))
                    .count()
            })
            .sum();
        (locals > self.split_at).then_some(self.split_at)
    }

    /// The stage's functions: the parts (added to the module, each assigning the values later
    /// functions read to their private variables) and the entry point's function, which calls
    /// them in order before its own statements.
    fn finish(&mut self, body: Body, prefix: &str, param: &str, param_ty: Ty) -> Function {
        let argument = || FunctionArgument {
            name: Some(param.into()),
            ty: param_ty,
            binding: None,
        };
        let split = body.split.is_some();
        let mut funcs = body.funcs;
        let mut entry = funcs.pop().expect("a stage has an entry point");
        let mut calls = naga::Block::new();
        if split {
            for (k, mut part) in funcs.into_iter().enumerate() {
                Body::flush_func(&mut part);
                for (g, value) in std::mem::take(&mut part.exports) {
                    let pointer = part.f.expressions.append(E::GlobalVariable(g), NO_SPAN);
                    part.f
                        .body
                        .push(Statement::Store { pointer, value }, NO_SPAN);
                }
                part.f.name = Some(format!("{prefix}_part_{k}"));
                part.f.arguments.push(argument());
                let function = self.module.functions.append(part.f, NO_SPAN);
                let arg = entry.f.expressions.append(E::FunctionArgument(0), NO_SPAN);
                calls.push(
                    Statement::Call {
                        function,
                        arguments: vec![arg],
                        result: None,
                    },
                    NO_SPAN,
                );
            }
        }
        Body::flush_func(&mut entry);
        let own = std::mem::replace(&mut entry.f.body, naga::Block::new());
        calls.extend_block(own);
        entry.f.body = calls;
        entry.f.arguments.push(argument());
        entry.f
    }

    /// An entry point's argument or result struct: the clip position first where `clip`, then
    /// one f32 member per location.
    fn io_struct(&mut self, name: &str, clip: bool, fields: &[(u32, String, Type)]) -> Ty {
        let mut members = Vec::new();
        let mut offset = 0;
        if clip {
            let ty = self.f32_ty(4);
            members.push(StructMember {
                name: Some("clip".into()),
                ty,
                binding: Some(Binding::BuiltIn(BuiltIn::Position { invariant: false })),
                offset,
            });
            offset += 16;
        }
        for (location, name, t) in fields {
            let ty = self.ty(*t);
            members.push(StructMember {
                name: Some(name.clone()),
                ty,
                binding: Some(Binding::Location {
                    location: *location,
                    interpolation: Some(naga::Interpolation::Perspective),
                    sampling: Some(naga::Sampling::Center),
                    blend_src: None,
                    per_primitive: false,
                }),
                offset,
            });
            offset += 16;
        }
        self.add_type(
            Some(name),
            TypeInner::Struct {
                members,
                span: offset,
            },
        )
    }

    fn entry(&mut self, name: &str, stage: naga::ShaderStage, function: Function) {
        self.module.entry_points.push(naga::EntryPoint {
            name: name.into(),
            stage,
            early_depth_test: None,
            workgroup_size: [0; 3],
            workgroup_size_overrides: None,
            function,
            mesh_info: None,
            task_payload: None,
            incoming_ray_payload: None,
        });
    }

    /// `vs_main`; returns the `Varyings` type and its fields for the fragment stage.
    fn vertex(&mut self, g: &Globals) -> (Ty, Fields) {
        let plan = self.plan;
        let interface = &plan.interface;
        let n = self.ir.exprs.len();
        let split = self.split_for(&[&plan.stages.vertex, &plan.stages.terms]);
        let mut body = Body::new(Stage::Vertex, n, split);
        let attributes: Vec<(u32, String, Type)> = interface
            .attributes
            .iter()
            .map(|a| (a.location, a.name().to_owned(), a.ty()))
            .collect();
        let in_ty = self.io_struct("VertexIn", false, &attributes);
        for (i, a) in interface.attributes.iter().enumerate() {
            body.fields.attributes.insert(*a, i as u32);
        }
        let varyings: Vec<(u32, String, Type)> = interface
            .varyings
            .iter()
            .map(|v| (v.location, v.name.clone(), v.ty))
            .collect();
        let out_ty = self.io_struct("Varyings", true, &varyings);
        // Member 0 is the clip position.
        let mut out_fields = Fields::default();
        for (i, v) in interface.varyings.iter().enumerate() {
            let member = i as u32 + 1;
            match v.carries {
                Carries::Raw(r) => out_fields.raws.insert(r, member),
                Carries::Term(h) => out_fields.terms.insert(h, member),
            };
        }
        let roots = self.m.roots();
        self.stage(&mut body, g, &plan.stages.vertex);
        let (f3, f4) = (self.f32_ty(3), self.f32_ty(4));
        let obj_pos = match roots.vertex_position {
            Some(h) => self.value_of(&mut body, h),
            None => {
                let p = self.attribute(&mut body, Attribute::POSITION);
                body.here(p, f3)
            }
        };
        let p = self.get(&mut body, obj_pos, || "obj_pos".into());
        let model = self.uniform(&mut body, g.object, MODEL);
        let one = self.f32(&mut body, 1.0);
        let p4 = self.compose_f32(&mut body, 4, vec![p, one]);
        let world = body.binary(naga::BinaryOperator::Multiply, model, p4);
        body.func()
            .f
            .named_expressions
            .insert(world, "world".into());
        let world = body.here(world, f4);
        let term_values = self.vertex_terms(&mut body, g, obj_pos, world);
        body.enter_tail();
        let view_proj = self.uniform(&mut body, g.scene, VIEW_PROJ);
        let world_ex = self.get(&mut body, world, || "world".into());
        let clip = body.binary(naga::BinaryOperator::Multiply, view_proj, world_ex);
        let mut components = vec![clip];
        for v in &interface.varyings {
            let r = match v.carries {
                Carries::Term(h) => {
                    let value = self.get(&mut body, term_values[&h], || v.name.clone());
                    components.push(value);
                    continue;
                }
                Carries::Raw(r) => r,
            };
            // The pass-through of spec section 6, from the displaced position and normal.
            let value = match r {
                Raw::WorldPos => {
                    let w = self.get(&mut body, world, || "world".into());
                    self.xyz(&mut body, w)
                }
                Raw::ObjPos => self.get(&mut body, obj_pos, || "obj_pos".into()),
                Raw::WorldNormal | Raw::ObjNormal => {
                    let n = match roots.vertex_normal {
                        Some(h) => self.arg(&mut body, h),
                        None => self.attribute(&mut body, Attribute::NORMAL),
                    };
                    if r == Raw::WorldNormal {
                        let nm = self.uniform(&mut body, g.object, NORMAL_MATRIX);
                        self.transform(&mut body, nm, n, 0.0)
                    } else {
                        n
                    }
                }
                other => self.raw(&mut body, g, other),
            };
            components.push(value);
        }
        let out = body.push(E::Compose {
            ty: out_ty,
            components,
        });
        body.statement(Statement::Return { value: Some(out) });
        let mut f = self.finish(body, "vs", "in", in_ty);
        f.name = Some("vs_main".into());
        f.result = Some(FunctionResult {
            ty: out_ty,
            binding: None,
        });
        self.entry("vs_main", naga::ShaderStage::Vertex, f);
        (out_ty, out_fields)
    }

    /// The vertex-evaluated terms' values, by term: a second pass over the IR in `vs_main`,
    /// reading the displaced position and normal (what the fragment stage sees at the vertex),
    /// each value as f32 (varyings are f32 whatever the term's precision).
    fn vertex_terms(
        &mut self,
        body: &mut Body,
        g: &Globals,
        obj_pos: Value,
        world: Value,
    ) -> HashMap<Handle, Value> {
        let mut out = HashMap::new();
        let plan = self.plan;
        if plan.interface.vertex_terms.is_empty() {
            return out;
        }
        let obj_normal = match self.m.roots().vertex_normal {
            Some(h) => Some(self.value_of(body, h)),
            None => {
                let index = body.fields.attributes.get(&Attribute::NORMAL).copied();
                let f3 = self.f32_ty(3);
                index.map(|i| {
                    let n = self.field(body, i);
                    body.here(n, f3)
                })
            }
        };
        let vertex_output = std::mem::replace(&mut body.values, vec![None; self.ir.exprs.len()]);
        body.displaced = Some(Displaced {
            obj_pos,
            world,
            obj_normal,
        });
        self.stage(body, g, &plan.stages.terms);
        for t in &plan.interface.vertex_terms {
            let Op::Interpolated { value, .. } = self.ir.expr(t.expr).op else {
                unreachable!("a vertex term is an Interpolated expression")
            };
            let ty = self.ir.ty(value);
            let v = self.arg(body, value);
            let v = if self.inner(ty) == self.inner(t.ty) {
                v
            } else {
                body.push(E::As {
                    expr: v,
                    kind: ScalarKind::Float,
                    convert: Some(4),
                })
            };
            let wide = self.ty(t.ty);
            out.insert(t.expr, body.here(v, wide));
        }
        body.displaced = None;
        body.values = vertex_output;
        out
    }

    fn fragment(&mut self, g: &Globals, (in_ty, fields): (Ty, Fields)) {
        let plan = self.plan;
        let split = self.split_for(&[&plan.stages.fragment]);
        let mut body = Body::new(Stage::Fragment, self.ir.exprs.len(), split);
        body.fields = fields;
        let surface = self.m.roots().surface;
        self.stage(&mut body, g, &plan.stages.fragment);
        body.enter_tail();
        let out = match surface {
            Some(s) => {
                let c = self.arg(&mut body, s.color);
                let a = self.arg(&mut body, s.alpha);
                if let Some(clip) = s.clip_threshold() {
                    let k = self.f32(&mut body, clip);
                    let condition = body.binary(naga::BinaryOperator::Less, a, k);
                    body.flush();
                    let mut accept = naga::Block::new();
                    accept.push(Statement::Kill, NO_SPAN);
                    body.statement(Statement::If {
                        condition,
                        accept,
                        reject: naga::Block::new(),
                    });
                }
                self.compose_f32(&mut body, 4, vec![c, a])
            }
            None => {
                // One constant per distinct component (the grey once, then the opaque alpha).
                let mut made: Vec<(f64, Ex)> = Vec::new();
                let mut parts = Vec::with_capacity(4);
                for x in NO_SURFACE_COLOR {
                    let h = match made.iter().find(|(y, _)| *y == x) {
                        Some(&(_, h)) => h,
                        None => {
                            let h = self.f32(&mut body, x as f32);
                            made.push((x, h));
                            h
                        }
                    };
                    parts.push(h);
                }
                self.compose_f32(&mut body, 4, parts)
            }
        };
        body.statement(Statement::Return { value: Some(out) });
        let mut f = self.finish(body, "fs", "v", in_ty);
        f.name = Some("fs_main".into());
        let ty = self.f32_ty(4);
        f.result = Some(FunctionResult {
            ty,
            binding: Some(Binding::Location {
                location: 0,
                interpolation: None,
                sampling: None,
                blend_src: None,
                per_primitive: false,
            }),
        });
        self.entry("fs_main", naga::ShaderStage::Fragment, f);
    }
}
