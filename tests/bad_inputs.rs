//! The bad-input suite: one small material per mistake, under `tests/bad/`, each with the exact
//! diagnostics it must produce (code, severity, node, port, JSON pointer and 1-based line:column).
//!
//! The same cases make the catalogue `docs/diagnostics.md`: run with `MATGRAPH_BLESS=1` to
//! rewrite it; without it, `catalogue_is_current` fails when the file is stale.
//!
//! Where the compiler does not yet do what the spec requires, the case is written to the spec and
//! its test is `#[ignore = "compiler bug: ..."]`; such cases are left out of the catalogue.

use matgraph_codegen::{Options, build_at};
use matgraph_graph::diag::{QUOTED_WIDTH, SHOWN_PER_CODE};
use matgraph_graph::json::{line_col, line_cols};
use matgraph_graph::{Code, Diagnostic, Diagnostics, Severity};
use std::collections::{BTreeSet, HashMap};
use std::fmt::Write as _;
use std::path::PathBuf;

/// One diagnostic a case must produce.
#[derive(Clone, Debug)]
struct Expect {
    code: Code,
    severity: Severity,
    pointer: &'static str,
    line: usize,
    column: usize,
    node: Option<&'static str>,
    port: Option<&'static str>,
    /// Fragments the message or its notes must contain.
    says: Vec<&'static str>,
    /// Fragments neither the message nor its notes may contain.
    never_says: Vec<&'static str>,
}

fn expect(
    code: Code,
    severity: Severity,
    pointer: &'static str,
    line: usize,
    column: usize,
) -> Expect {
    Expect {
        code,
        severity,
        pointer,
        line,
        column,
        node: None,
        port: None,
        says: Vec::new(),
        never_says: Vec::new(),
    }
}

/// An error with its code, JSON pointer and line:column.
fn err(code: Code, pointer: &'static str, line: usize, column: usize) -> Expect {
    expect(code, Severity::Error, pointer, line, column)
}

/// A warning with its code, JSON pointer and line:column.
fn warn(code: Code, pointer: &'static str, line: usize, column: usize) -> Expect {
    expect(code, Severity::Warning, pointer, line, column)
}

impl Expect {
    fn node(mut self, node: &'static str) -> Self {
        self.node = Some(node);
        self
    }

    fn port(mut self, port: &'static str) -> Self {
        self.port = Some(port);
        self
    }

    fn says(mut self, fragment: &'static str) -> Self {
        self.says.push(fragment);
        self
    }

    fn never_says(mut self, fragment: &'static str) -> Self {
        self.never_says.push(fragment);
        self
    }
}

struct Case {
    /// `tests/bad/{name}.json`, and the name of its test.
    name: &'static str,
    title: &'static str,
    expect: Vec<Expect>,
    /// Warnings only: the material still builds.
    compiles: bool,
    /// Known gap: errors found while reading the document's structure do not yet name the node
    /// and port they are in. Normal runs accept a missing node or port here;
    /// `format_errors_name_their_node_and_port` (ignored) demands them.
    node_port_gap: bool,
    /// The compiler does not do what the spec requires yet; the case's test is ignored and the
    /// case is left out of the catalogue.
    bug: bool,
}

fn case(name: &'static str, title: &'static str, expect: Vec<Expect>) -> Case {
    Case {
        name,
        title,
        expect,
        compiles: false,
        node_port_gap: false,
        bug: false,
    }
}

impl Case {
    fn compiles(mut self) -> Self {
        self.compiles = true;
        self
    }

    fn node_port_gap(mut self) -> Self {
        self.node_port_gap = true;
        self
    }

    /// Marks a case that shows an open compiler bug (kept out of the catalogue); unused while
    /// there are none.
    #[allow(dead_code)]
    fn bug(mut self) -> Self {
        self.bug = true;
        self
    }
}

use matgraph_graph::diag::codes::*;

fn cases() -> Vec<Case> {
    vec![
        // --- JSON syntax -------------------------------------------------------------------
        case(
            "json_truncated",
            "JSON syntax error: truncated file",
            vec![err(JSON_SYNTAX, "", 5, 1).says("EOF while parsing")],
        ),
        case(
            "json_trailing_comma",
            "JSON syntax error: trailing comma",
            vec![err(JSON_SYNTAX, "", 4, 38).says("trailing comma")],
        ),
        case(
            "empty_file",
            "An empty file",
            vec![err(JSON_SYNTAX, "", 1, 1).says("EOF")],
        ),
        case(
            "number_1e400",
            "A number beyond f64 (1e400) is a JSON error",
            vec![err(JSON_SYNTAX, "", 4, 41).says("number out of range")],
        ),
        case(
            "nan_literal",
            "NaN is not JSON (and not a literal)",
            vec![err(JSON_SYNTAX, "", 4, 55)],
        ),
        // --- duplicate keys ----------------------------------------------------------------
        case(
            "duplicate_key_top",
            "Duplicate key at the top level",
            vec![err(DUPLICATE_KEY, "/matgraph", 4, 3).says("duplicate key")],
        ),
        case(
            "duplicate_key_node",
            "Duplicate key inside a node (a setting given twice)",
            vec![err(DUPLICATE_KEY, "/nodes/out/lighting", 4, 59).node("out")],
        )
        .node_port_gap(),
        case(
            "duplicate_key_in",
            "Duplicate key inside `in` (a port connected twice)",
            vec![
                err(DUPLICATE_KEY, "/nodes/out/in/albedo", 6, 36)
                    .node("out")
                    .port("albedo"),
            ],
        )
        .node_port_gap(),
        case(
            "duplicate_property",
            "A property declared twice",
            vec![err(DUPLICATE_KEY, "/properties/_Color", 5, 5)],
        ),
        case(
            "duplicate_key_escaped",
            "Duplicate key spelled with a JSON escape (`lightin\\u0067`)",
            vec![err(DUPLICATE_KEY, "/nodes/out/lighting", 3, 68).node("out")],
        )
        .node_port_gap(),
        case(
            "duplicate_key_editor",
            "Duplicate key inside editor layout (still a duplicate)",
            vec![err(DUPLICATE_KEY, "/nodes/out/editor/x", 4, 68).node("out")],
        )
        .node_port_gap(),
        // --- structure ---------------------------------------------------------------------
        case(
            "unknown_top_field",
            "Unknown top-level field (a typo of `properties`)",
            vec![
                err(UNKNOWN_FIELD, "/propertys", 3, 3)
                    .says("unknown field `propertys`")
                    .says("did you mean `properties`?"),
            ],
        ),
        case(
            "unknown_node_field",
            "Unknown node field (a typo of the setting `lighting`)",
            vec![
                err(UNKNOWN_FIELD, "/nodes/out/lightning", 4, 38)
                    .node("out")
                    .says("did you mean `lighting`?"),
            ],
        ),
        case(
            "missing_op",
            "A node without `op`",
            vec![
                err(MISSING_FIELD, "/nodes/c", 4, 12)
                    .node("c")
                    .says("no `op`"),
            ],
        ),
        case(
            "missing_setting",
            "A required setting left out (`constant` without `value`)",
            vec![
                err(MISSING_FIELD, "/nodes/c", 4, 12)
                    .node("c")
                    .says("`value`"),
            ],
        ),
        case(
            "not_an_object",
            "The document is not an object",
            vec![err(WRONG_JSON_TYPE, "", 1, 1).says("found an array")],
        ),
        case(
            "wrong_type_node",
            "A node that is a string, not an object",
            vec![err(WRONG_JSON_TYPE, "/nodes/c", 4, 12).node("c")],
        )
        .node_port_gap(),
        case(
            "wrong_type_in",
            "`in` is an array, not an object",
            vec![err(WRONG_JSON_TYPE, "/nodes/out/in", 4, 44).node("out")],
        )
        .node_port_gap(),
        case(
            "wrong_type_op",
            "`op` is a number",
            vec![err(WRONG_JSON_TYPE, "/nodes/c/op", 4, 20).node("c")],
        )
        .node_port_gap(),
        case(
            "wrong_type_source",
            "A source that is null",
            vec![
                err(WRONG_JSON_TYPE, "/nodes/out/in/albedo", 4, 56)
                    .node("out")
                    .port("albedo")
                    .says("found null"),
            ],
        )
        .node_port_gap(),
        case(
            "wrong_type_nodes",
            "`nodes` is an array: one error, no follow-on `no output node`",
            vec![err(WRONG_JSON_TYPE, "/nodes", 3, 12)],
        ),
        // --- versions ----------------------------------------------------------------------
        case(
            "version_2",
            "Format version 2",
            vec![err(VERSION, "/matgraph", 2, 15).says("version 2")],
        ),
        case(
            "version_missing",
            "No format version",
            vec![err(MISSING_FIELD, "", 1, 1).says("`matgraph`")],
        ),
        case(
            "version_string",
            "The version as a string (\"1\")",
            vec![err(VERSION, "/matgraph", 2, 15).says("the integer 1, not the string \"1\"")],
        ),
        case(
            "unicode_column",
            "Columns count characters, not bytes",
            vec![err(VERSION, "/matgraph", 1, 43)],
        ),
        // --- identifiers and limits ----------------------------------------------------------
        case(
            "bad_node_id",
            "A node id that is not an identifier",
            vec![
                err(BAD_IDENTIFIER, "/nodes/main-output", 4, 5)
                    .node("main-output")
                    .says("not an identifier"),
            ],
        ),
        case(
            "long_node_id",
            "A node id longer than 64 characters",
            vec![
                err(
                    BAD_IDENTIFIER,
                    "/nodes/an_output_node_whose_name_is_longer_than_sixty_four_characters_xyz",
                    4,
                    5,
                )
                .node("an_output_node_whose_name_is_longer_than_sixty_four_characters_xyz"),
            ],
        ),
        case(
            "pointer_escape",
            "`/` and `~` in a key are escaped in the pointer (RFC 6901)",
            vec![err(BAD_IDENTIFIER, "/nodes/a~1b~0c", 4, 5).node("a/b~c")],
        ),
        case(
            "bad_property_name",
            "A property name that is not an identifier",
            vec![err(BAD_IDENTIFIER, "/properties/2Color", 4, 5).says("`2Color`")],
        ),
        case(
            "string_too_long",
            "A string over the 4096-byte limit",
            vec![err(LIMIT, "/name", 4, 5).says("4097 bytes")],
        ),
        case(
            "nesting_too_deep",
            "Arrays and objects nested deeper than 127 levels",
            vec![err(LIMIT, "", 4, 148).says("the limit is 127 levels")],
        ),
        // --- ops ---------------------------------------------------------------------------
        case(
            "unknown_op",
            "Unknown op, with a did-you-mean note",
            vec![
                err(UNKNOWN_OP, "/nodes/tint/op", 4, 21)
                    .node("tint")
                    .says("unknown op `multipy`")
                    .says("did you mean `multiply`?"),
            ],
        ),
        case(
            "unknown_op_referenced",
            "Unknown op in a node that others use: no follow-on `no node` error",
            vec![
                err(UNKNOWN_OP, "/nodes/tint/op", 4, 21)
                    .node("tint")
                    .says("did you mean `multiply`?"),
            ],
        ),
        // --- numbers -----------------------------------------------------------------------
        case(
            "number_too_large",
            "A number over the 1e30 limit",
            vec![
                err(BAD_NUMBER, "/nodes/c/value", 4, 41)
                    .node("c")
                    .says("out of range"),
            ],
        )
        .node_port_gap(),
        case(
            "literal_too_large",
            "Array literal components over the limit (each reported)",
            vec![
                err(BAD_NUMBER, "/nodes/out/in/albedo/1", 4, 62)
                    .node("out")
                    .port("albedo"),
                err(BAD_NUMBER, "/nodes/out/in/albedo/2", 4, 69)
                    .node("out")
                    .port("albedo"),
            ],
        )
        .node_port_gap(),
        case(
            "half_literal",
            "A literal too big for a half port",
            vec![
                err(BAD_NUMBER, "/nodes/out/in/specular", 4, 58)
                    .node("out")
                    .port("specular")
                    .says("half"),
            ],
        ),
        case(
            "half_constant",
            "A half constant over 65504",
            vec![
                err(BAD_NUMBER, "/nodes/c/value", 4, 41)
                    .node("c")
                    .says("half"),
            ],
        ),
        // --- property declarations -----------------------------------------------------------
        case(
            "range_min_max",
            "A range with min >= max",
            vec![
                err(BAD_PROPERTY, "/properties/_Gloss/min", 4, 41)
                    .says("min 1 must be below max 0"),
            ],
        ),
        case(
            "range_default_outside",
            "A range default outside min..max",
            vec![err(BAD_PROPERTY, "/properties/_Gloss/default", 4, 65).says("outside the range")],
        ),
        case(
            "range_missing_max",
            "A range without `max`",
            vec![err(MISSING_FIELD, "/properties/_Gloss", 4, 15).says("`max`")],
        ),
        case(
            "texture_default",
            "An unknown texture default",
            vec![err(BAD_PROPERTY, "/properties/_MainTex/default", 4, 51).says("`red`")],
        ),
        case(
            "texture_file_missing",
            "A texture default names a file that is not there (a warning for build and check; render and test fail with E0301)",
            vec![
                warn(TEXTURE_FILE, "/properties/_MainTex/default", 4, 51)
                    .says("textures/no_such_file.png")
                    .says("_MainTex"),
            ],
        )
        .compiles(),
        case(
            "texture_cube_faces",
            "A texturecube default with five face paths (it takes six: +X -X +Y -Y +Z -Z)",
            vec![
                err(BAD_PROPERTY, "/properties/_Cube/default", 4, 50)
                    .says("six PNG paths")
                    .says("found 5"),
            ],
        ),
        case(
            "color_over_one",
            "A colour above 1 without `hdr`",
            vec![err(BAD_PROPERTY, "/properties/_Color/default", 4, 45).says("hdr")],
        ),
        case(
            "default_length",
            "A float3 default with two numbers",
            vec![err(BAD_PROPERTY, "/properties/_Tint/default", 4, 45).says("3 numbers, found 2")],
        ),
        case(
            "property_type",
            "An unknown property type",
            vec![err(BAD_PROPERTY, "/properties/_Tint/type", 4, 24).says("`float5`")],
        ),
        case(
            "property_field_misplaced",
            "`hdr` on a float property",
            vec![err(BAD_PROPERTY, "/properties/_Speed/hdr", 4, 48)],
        ),
        case(
            "int_property_fraction",
            "An int property with a fractional default",
            vec![err(BAD_PROPERTY, "/properties/_Steps/default", 4, 43)],
        ),
        case(
            "bad_property_used",
            "A bad property declaration that a node uses: no follow-on `not declared` error",
            vec![err(BAD_PROPERTY, "/properties/_Gloss/min", 4, 41)],
        ),
        // --- sources -----------------------------------------------------------------------
        case(
            "unknown_node",
            "A source naming no node (did you mean)",
            vec![
                err(UNKNOWN_NODE, "/nodes/out/in/albedo", 5, 57)
                    .node("out")
                    .port("albedo")
                    .says("no node `tnit`")
                    .says("did you mean `tint`?"),
                warn(DEAD_NODE, "/nodes/tint", 4, 5).node("tint"),
            ],
        ),
        case(
            "bad_source",
            "A malformed source (`n..xyz`)",
            vec![
                err(UNKNOWN_NODE, "/nodes/out/in/albedo", 5, 56)
                    .node("out")
                    .port("albedo")
                    .says("empty part"),
            ],
        ),
        case(
            "source_too_many_parts",
            "A property source with a port and a swizzle (`@_C.rgb.x`)",
            vec![
                err(UNKNOWN_NODE, "/nodes/out/in/albedo", 4, 65)
                    .node("out")
                    .port("albedo")
                    .says("too many parts"),
            ],
        ),
        case(
            "source_output_node",
            "A source naming an output node, which has no outputs",
            vec![
                err(UNKNOWN_NODE, "/nodes/out/in/albedo", 5, 56)
                    .node("out")
                    .port("albedo")
                    .says("no outputs"),
            ],
        ),
        case(
            "unknown_output_port",
            "A source naming an output port the node lacks",
            vec![
                err(UNKNOWN_NODE, "/nodes/out/in/albedo", 5, 56)
                    .node("out")
                    .port("albedo")
                    .says("no output `color`"),
            ],
        ),
        case(
            "unknown_property",
            "A source naming an undeclared property (did you mean)",
            vec![
                err(UNKNOWN_PROPERTY, "/nodes/out/in/albedo", 7, 56)
                    .node("out")
                    .port("albedo")
                    .says("`_Colour`")
                    .says("did you mean `@_Color`?"),
            ],
        ),
        case(
            "property_node_unknown",
            "A `property` node naming an undeclared property",
            vec![err(UNKNOWN_PROPERTY, "/nodes/p/name", 4, 40).node("p")],
        ),
        // --- swizzles ----------------------------------------------------------------------
        case(
            "swizzle_mixed",
            "A swizzle mixing xyzw and rgba (`xg`)",
            vec![
                err(BAD_SWIZZLE, "/nodes/out/in/albedo", 7, 56)
                    .node("out")
                    .port("albedo")
                    .says("mixes"),
            ],
        ),
        case(
            "swizzle_out_of_range",
            "`.w` of a float3",
            vec![
                err(BAD_SWIZZLE, "/nodes/out/in/albedo", 5, 56)
                    .node("out")
                    .port("albedo")
                    .says("float3"),
            ],
        ),
        case(
            "swizzle_too_long",
            "A swizzle of five letters",
            vec![
                err(BAD_SWIZZLE, "/nodes/out/in/albedo", 5, 56)
                    .node("out")
                    .port("albedo")
                    .says("1 to 4"),
            ],
        ),
        case(
            "swizzle_matrix",
            "A matrix element outside a 4x4 matrix (`._m44`)",
            vec![
                err(BAD_SWIZZLE, "/nodes/out/in/alpha", 7, 55)
                    .node("out")
                    .port("alpha")
                    .says("4x4"),
            ],
        ),
        case(
            "swizzle_texture",
            "A swizzle of a texture",
            vec![
                err(BAD_SWIZZLE, "/nodes/out/in/albedo", 7, 56)
                    .node("out")
                    .port("albedo"),
            ],
        ),
        case(
            "swizzle_node_mask",
            "A `swizzle` node with a bad mask",
            vec![err(BAD_SWIZZLE, "/nodes/sw/mask", 5, 39).node("sw")],
        ),
        // --- ports and settings -------------------------------------------------------------
        case(
            "unknown_input",
            "An input port the node does not have (did you mean)",
            vec![
                err(UNKNOWN_INPUT, "/nodes/out/in/albdo", 4, 67)
                    .node("out")
                    .port("albdo")
                    .says("did you mean `albedo`?"),
            ],
        ),
        case(
            "missing_input",
            "A required input left open",
            vec![
                err(MISSING_INPUT, "/nodes/m", 4, 12)
                    .node("m")
                    .port("b")
                    .says("input `b`"),
            ],
        ),
        case(
            "bad_setting",
            "A bad setting value (`lighting: toon`)",
            vec![
                err(BAD_SETTING, "/nodes/out/lighting", 4, 50)
                    .node("out")
                    .says("`toon`")
                    .says("unlit, lambert, phong, blinn_phong"),
            ],
        ),
        case(
            "bad_precision",
            "A document precision that is no mode, and a tolerance outside (0, 1]",
            vec![
                err(BAD_SETTING, "/precision", 3, 16)
                    .says("`atuo`")
                    .says("declared, all-float, strict, auto")
                    .says("did you mean `auto`?"),
                err(BAD_SETTING, "/tolerance", 4, 16).says("(0, 1]"),
            ],
        ),
        case(
            "bad_setting_number",
            "A numeric setting out of its range (`uv` set 2)",
            vec![err(BAD_SETTING, "/nodes/uv/set", 4, 33).node("uv")],
        ),
        case(
            "alpha_clip_range",
            "`alpha_clip` above 1",
            vec![err(BAD_SETTING, "/nodes/out/alpha_clip", 3, 61).node("out")],
        ),
        case(
            "bad_cast_type",
            "`cast` to an unknown type",
            vec![
                err(BAD_SETTING, "/nodes/c/to", 4, 34)
                    .node("c")
                    .says("`float5`"),
            ],
        ),
        // --- literals ----------------------------------------------------------------------
        case(
            "int_constant_fraction",
            "An int constant with a fraction",
            vec![
                err(BAD_LITERAL, "/nodes/steps/value", 4, 43)
                    .node("steps")
                    .says("whole number"),
            ],
        ),
        case(
            "constant_ref",
            "A constant whose value is a source string",
            vec![err(BAD_LITERAL, "/nodes/c/value", 4, 41).node("c")],
        ),
        case(
            "array_literal_length",
            "An array literal of five numbers",
            vec![
                err(BAD_LITERAL, "/nodes/out/in/albedo", 4, 56)
                    .node("out")
                    .port("albedo")
                    .says("2 to 4"),
            ],
        )
        .node_port_gap(),
        // --- types -------------------------------------------------------------------------
        case(
            "mismatch_width",
            "float2 into a float3 port",
            vec![
                err(TYPE_MISMATCH, "/nodes/out/in/albedo", 5, 56)
                    .node("out")
                    .port("albedo")
                    .says("float2")
                    .says("float3"),
            ],
        ),
        case(
            "mismatch_texture_into_value",
            "A texture into a value port",
            vec![
                err(TYPE_MISMATCH, "/nodes/out/in/albedo", 7, 56)
                    .node("out")
                    .port("albedo")
                    .says("texture2d"),
            ],
        ),
        case(
            "mismatch_value_into_texture",
            "A float into a texture port",
            vec![
                err(TYPE_MISMATCH, "/nodes/tex/in/texture", 7, 57)
                    .node("tex")
                    .port("texture"),
            ],
        ),
        case(
            "mismatch_literal_into_texture",
            "A literal into a texture port",
            vec![
                err(TYPE_MISMATCH, "/nodes/tex/in/texture", 4, 57)
                    .node("tex")
                    .port("texture"),
            ],
        ),
        case(
            "mismatch_cube",
            "A 2D texture into a cubemap port",
            vec![
                err(TYPE_MISMATCH, "/nodes/env/in/texture", 8, 54)
                    .node("env")
                    .port("texture")
                    .says("texturecube"),
            ],
        ),
        case(
            "bool_into_float",
            "A boolean into a number port",
            vec![
                err(TYPE_MISMATCH, "/nodes/out/in/alpha", 4, 55)
                    .node("out")
                    .port("alpha")
                    .says("boolean"),
            ],
        ),
        case(
            "split_w",
            "`split.w` of a float3",
            vec![
                err(TYPE_MISMATCH, "/nodes/out/in/alpha", 6, 55)
                    .node("out")
                    .port("alpha")
                    .says("`w`"),
            ],
        ),
        case(
            "append_too_wide",
            "`append` of float3 and float2 (five components)",
            vec![err(TYPE_MISMATCH, "/nodes/ap/in", 6, 36).node("ap")],
        ),
        case(
            "mul_mismatch",
            "`mul` of two vectors",
            vec![err(TYPE_MISMATCH, "/nodes/m/in", 5, 33).node("m")],
        ),
        case(
            "narrowing",
            "Warning: constants that half and fixed cannot hold (other narrowing is silent)",
            vec![
                warn(NARROWING, "/nodes/out/in/specular", 5, 58)
                    .node("out")
                    .port("specular")
                    .says("`big` (float) narrows to half")
                    .says("70000")
                    .says("65504"),
                warn(NARROWING, "/nodes/out/in/gloss", 5, 74)
                    .node("out")
                    .port("gloss")
                    .says("fixed")
                    .says("[-2, 2]"),
            ],
        )
        .compiles(),
        case(
            "truncation",
            "Warning: a float4 into a float3 port",
            vec![
                warn(TRUNCATION, "/nodes/out/in/albedo", 5, 56)
                    .node("out")
                    .port("albedo")
                    .says("float4")
                    .says("float3"),
            ],
        )
        .compiles(),
        case(
            "truncation_generic",
            "Warning: generic ports unify to the narrowest width",
            vec![
                warn(TRUNCATION, "/nodes/sum/in/b", 6, 51)
                    .node("sum")
                    .port("b"),
            ],
        )
        .compiles(),
        // --- graph -------------------------------------------------------------------------
        case(
            "cycle",
            "A cycle through three nodes (all named)",
            vec![
                err(CYCLE, "/nodes/a", 4, 12)
                    .node("a")
                    .says("`a`, `b`, `c`"),
            ],
        ),
        case(
            "self_loop",
            "A node that reads itself",
            vec![err(CYCLE, "/nodes/a", 4, 12).node("a").says("`a`")],
        ),
        case(
            "two_surface_outputs",
            "Two surface_output nodes",
            vec![
                err(OUTPUTS, "/nodes/out2", 5, 13)
                    .node("out2")
                    .says("the first is `out`"),
            ],
        ),
        case(
            "two_vertex_outputs",
            "Two vertex_output nodes",
            vec![err(OUTPUTS, "/nodes/vo2", 5, 12).node("vo2")],
        ),
        case(
            "no_output",
            "No output node",
            vec![err(OUTPUTS, "/nodes", 3, 12).says("no output node")],
        ),
        case(
            "unused_property_after_error",
            "An error in the output node: no guessed `unused property` warnings",
            vec![
                err(TYPE_MISMATCH, "/nodes/out/in/emission", 8, 83)
                    .node("out")
                    .port("emission"),
            ],
        ),
        case(
            "dead_node",
            "Warning: a node that reaches no output",
            vec![
                warn(DEAD_NODE, "/nodes/unused", 4, 5)
                    .node("unused")
                    .says("`unused`"),
            ],
        )
        .compiles(),
        case(
            "unused_property",
            "Warning: a property no node reads",
            vec![warn(UNUSED_PROPERTY, "/properties/_Unused", 4, 5).says("`_Unused`")],
        )
        .compiles(),
        case(
            "stage_ddx",
            "A derivative (ddx) feeding vertex_output",
            vec![
                err(STAGE, "/nodes/slope", 5, 14)
                    .node("slope")
                    .says("`slope`")
                    .says("vertex_output"),
            ],
        ),
        case(
            "stage_ddx_constant",
            "ddx of a constant feeding vertex_output (not folded away)",
            vec![err(STAGE, "/nodes/slope", 5, 14).node("slope")],
        ),
        case(
            "stage_fwidth_shared",
            "fwidth feeding both outputs",
            vec![err(STAGE, "/nodes/fw", 5, 14).node("fw")],
        ),
        case(
            "vertex_term_texture",
            "A textured term evaluated per vertex",
            vec![
                err(VERTEX_TERM, "/nodes/diffuse/evaluate", 9, 47)
                    .node("diffuse")
                    .says("`diffuse`")
                    .says("`tex`")
                    .says("texture sample"),
            ],
        ),
        case(
            "vertex_term_normal_map",
            "A normal-mapped surface_output evaluated per vertex",
            vec![
                err(VERTEX_TERM, "/nodes/out/evaluate", 10, 80)
                    .node("out")
                    .says("`out`")
                    .says("`bump`"),
            ],
        ),
        case(
            "vertex_term_derivative",
            "A flat-shaded (derivative) normal in a term evaluated per vertex",
            vec![
                err(VERTEX_TERM, "/nodes/diffuse/evaluate", 9, 47)
                    .node("diffuse")
                    .says("derivatives")
                    .says("(`dd"),
            ],
        ),
        case(
            "vertex_term_too_many",
            "More vertex-evaluated terms than varying locations",
            vec![
                err(VERTEX_TERM, "/nodes/l1/evaluate", 4, 43)
                    .node("l1")
                    .says("7 terms")
                    .says("locations for 6")
                    .says("`l7`"),
            ],
        ),
        case(
            "divide_by_zero",
            "Constants divided by zero",
            vec![
                err(NOT_FINITE, "/nodes/q", 6, 13)
                    .node("q")
                    .says("not finite"),
            ],
        ),
        case(
            "divide_by_zero_literals",
            "Literals divided by zero: the message speaks the user's language, not IR",
            vec![
                err(NOT_FINITE, "/nodes/q", 4, 12)
                    .node("q")
                    .says("not finite")
                    .never_says("Handle("),
            ],
        ),
        case(
            "fold_overflow",
            "Constants whose product overflows f32 (1e30 * 1e30)",
            vec![
                err(NOT_FINITE, "/nodes/sq", 4, 12)
                    .node("sq")
                    .never_says("internal"),
            ],
        ),
        // --- minified files: one long line -----------------------------------------------------
        case(
            "minified_dead_nodes",
            "A minified file (one 100 KB line) whose 2,000 nodes all reach no output: ten quoted, the rest counted",
            dead_nodes_on_one_line(),
        )
        .compiles(),
        case(
            "one_megabyte_line",
            "A 1 MB single-line file (a 20,000-node chain) with two mistakes: the line is quoted cut around each",
            vec![
                err(UNKNOWN_OP, "/nodes/typo/op", 1, 510_108)
                    .node("typo")
                    .says("did you mean `time`?"),
                err(UNKNOWN_INPUT, "/nodes/n20000/in/c", 1, 1_020_114)
                    .node("n20000")
                    .port("c"),
            ],
        ),
        // --- subgraphs (spec section 10) --------------------------------------------------------
        case(
            "subgraph_missing",
            "A subgraph file that does not exist (did you mean)",
            vec![
                err(SUBGRAPH_FILE, "/nodes/wrap/graph", 4, 42)
                    .node("wrap")
                    .says("tests/bad/lib/wrapp.json")
                    .says("did you mean `lib/wrap.json`?"),
            ],
        ),
        case(
            "subgraph_absolute",
            "An absolute subgraph path",
            vec![err(SUBGRAPH_PATH, "/nodes/wrap/graph", 4, 42).node("wrap")],
        ),
        case(
            "subgraph_not_subgraph",
            "A subgraph node naming a material",
            vec![
                err(NOT_SUBGRAPH, "/nodes/wrap/graph", 4, 42)
                    .node("wrap")
                    .says("not a subgraph"),
            ],
        ),
        case(
            "subgraph_cycle",
            "Subgraph files that use each other: the chain named in full, located in the file that closes it",
            vec![
                err(SUBGRAPH_CYCLE, "/nodes/a/graph", 4, 39)
                    .node("a")
                    .says("tests/bad/lib/cycle_a.json -> tests/bad/lib/cycle_b.json -> tests/bad/lib/cycle_a.json")
                    .says("used by node `a` of `tests/bad/subgraph_cycle.json`"),
            ],
        ),
        case(
            "subgraph_unknown_port",
            "An input the subgraph does not have (did you mean, from its properties)",
            vec![
                err(UNKNOWN_INPUT, "/nodes/wrap/in/albdo", 4, 67)
                    .node("wrap")
                    .port("albdo")
                    .says("did you mean `albedo`?"),
            ],
        ),
        case(
            "subgraph_port_type",
            "A value of the wrong type at a subgraph's input",
            vec![
                err(TYPE_MISMATCH, "/nodes/wrap/in/albedo", 4, 77)
                    .node("wrap")
                    .port("albedo"),
            ],
        ),
        case(
            "subgraph_inner_error",
            "An error inside a subgraph: located in its own file, naming the using node",
            vec![
                err(UNKNOWN_OP, "/nodes/twice/op", 5, 22)
                    .node("twice")
                    .says("used by node `twice` of `tests/bad/subgraph_inner_error.json`"),
            ],
        ),
        case(
            "custom_wgsl_error",
            "A WGSL error in a custom function: at its line and column inside the JSON string",
            vec![
                err(CUSTOM_WGSL, "/nodes/toon/body", 7, 65)
                    .node("toon")
                    .says("kk"),
            ],
        ),
        // --- several at once ------------------------------------------------------------------
        case(
            "multiple_errors",
            "Five independent errors, all reported",
            vec![
                err(BAD_PROPERTY, "/properties/_Color/default", 4, 47),
                err(UNKNOWN_OP, "/nodes/tex/op", 8, 21).node("tex"),
                err(UNKNOWN_PROPERTY, "/nodes/tint/in/a", 9, 46)
                    .node("tint")
                    .port("a"),
                err(TYPE_MISMATCH, "/nodes/glow/in/b", 11, 52)
                    .node("glow")
                    .port("b"),
                err(BAD_SETTING, "/nodes/out/lighting", 12, 51).node("out"),
            ],
        ),
        case(
            "independent_port_errors",
            "Errors on two ports of one node are both reported",
            vec![
                err(UNKNOWN_NODE, "/nodes/out/in/albedo", 5, 56)
                    .node("out")
                    .port("albedo"),
                err(TYPE_MISMATCH, "/nodes/out/in/emission", 5, 79)
                    .node("out")
                    .port("emission"),
            ],
        ),
    ]
}

/// `minified_dead_nodes`: `{"matgraph":1,"nodes":{` then 2,000 nodes `"n0000":{...},` of 50
/// characters each, none read by the output: a W0001 at each key, at its column on line 1.
fn dead_nodes_on_one_line() -> Vec<Expect> {
    const PREFIX: usize = r#"{"matgraph":1,"nodes":{"#.len();
    const NODE: usize = r#""n0000":{"op":"constant","value":[0.25,0.5,0.75]},"#.len();
    (0..2_000)
        .map(|i| {
            let id: &'static str = Box::leak(format!("n{i:04}").into_boxed_str());
            let pointer: &'static str = Box::leak(format!("/nodes/{id}").into_boxed_str());
            warn(DEAD_NODE, pointer, 1, PREFIX + i * NODE + 1).node(id)
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn bad_dir() -> PathBuf {
    root().join("tests").join("bad")
}

fn read_case(name: &str) -> String {
    let path = bad_dir().join(format!("{name}.json"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Builds a case as `matgraph check` does: the compiler's diagnostics, then a warning for each
/// texture default's file that cannot be opened, relative to `tests/bad/` (as a relative path:
/// the catalogue must not depend on where the repository is).
/// Builds case `name` as `matgraph build tests/bad/NAME.json` does: its subgraph paths are
/// relative to tests/bad/ (their files are under tests/bad/lib/).
fn build_case(name: &str, text: &str) -> (Option<()>, matgraph_graph::Diagnostics) {
    // Relative, as a user types it: messages name `tests/bad/lib/...`, on any machine.
    let path = std::path::Path::new("tests/bad").join(format!("{name}.json"));
    let place = matgraph_graph::check::Place::file(&path);
    let (result, mut diags) = build_at(text, &place, &Options::default());
    let Some((material, _)) = result else {
        return (None, diags);
    };
    let mut files = matgraph_graph::files::check_texture_files(
        material.properties(),
        std::path::Path::new("tests/bad"),
    );
    files.locate(material.spans());
    diags.extend(files);
    (Some(()), diags)
}

fn find_case(name: &str) -> Case {
    cases()
        .into_iter()
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("no case `{name}` in cases()"))
}

fn severity_name(s: Severity) -> &'static str {
    match s {
        Severity::Error => "error",
        Severity::Warning => "warning",
    }
}

fn describe(d: &Diagnostic, text: &str) -> String {
    let at = d.span.map_or_else(
        || "no location".to_owned(),
        |(s, e)| {
            let (l, c) = line_col(text, s);
            let snippet: String = text[s..e.max(s)].chars().take(40).collect();
            format!("{l}:{c} {snippet:?}")
        },
    );
    format!(
        "{} {} node={:?} port={:?} pointer={:?} at {at}: {}{}",
        d.code,
        severity_name(d.severity),
        d.node,
        d.port,
        d.pointer,
        d.message,
        d.notes
            .iter()
            .map(|n| format!("\n      note: {n}"))
            .collect::<String>()
    )
}

fn full_text(d: &Diagnostic) -> String {
    let mut s = d.message.clone();
    for n in &d.notes {
        s.push('\n');
        s.push_str(n);
    }
    s
}

/// Compiles `case` and compares its diagnostics with the expectations. With `strict`, a node
/// or port missing in a `node_port_gap` case is a failure too.
fn compare(case: &Case, strict: bool) -> Result<(), String> {
    let text = read_case(case.name);
    let (result, diags) = build_case(case.name, &text);
    let mut problems = Vec::new();
    if result.is_some() != case.compiles {
        problems.push(if case.compiles {
            "the material should build (warnings only), but it failed".to_owned()
        } else {
            "the material should not build, but it did".to_owned()
        });
    }
    let file = format!("{}.json", case.name);
    let rendered = diags.render(&file, &text);
    problems.extend(rendering_problems(&diags, &rendered));
    let shown = shown_in_rendering(&diags);
    // Every line and column in one pass: a long line scanned once per diagnostic is slow.
    let starts: Vec<usize> = diags.iter().map(|d| d.span.map_or(0, |(s, _)| s)).collect();
    let mut positions = line_cols(&text, &starts);
    // One located in a subgraph's file: its line and column there.
    for (i, d) in diags.iter().enumerate() {
        if let (Some(f), Some((start, _))) = (&d.file, d.span) {
            positions[i] = line_cols(f.spans.text(), &[start])[0];
        }
    }
    let mut unmatched: Vec<(usize, &Diagnostic)> = diags.iter().enumerate().collect();
    for e in &case.expect {
        let Some(i) = unmatched.iter().position(|&(i, d)| {
            d.code == e.code
                && d.severity == e.severity
                && d.pointer == e.pointer
                && d.span.map(|_| positions[i]) == Some((e.line, e.column))
        }) else {
            problems.push(format!(
                "missing: {} {} at {:?} {}:{}",
                e.code,
                severity_name(e.severity),
                e.pointer,
                e.line,
                e.column
            ));
            continue;
        };
        let (index, d) = unmatched.remove(i);
        let lenient = case.node_port_gap && !strict;
        let field_ok = |got: &Option<String>, want: Option<&str>| {
            got.as_deref() == want || (lenient && got.is_none())
        };
        if !field_ok(&d.node, e.node) {
            problems.push(format!(
                "{} at {}: node is {:?}, expected {:?}",
                e.code, e.pointer, d.node, e.node
            ));
        }
        if !field_ok(&d.port, e.port) {
            problems.push(format!(
                "{} at {}: port is {:?}, expected {:?}",
                e.code, e.pointer, d.port, e.port
            ));
        }
        let all = full_text(d);
        for s in &e.says {
            if !all.contains(s) {
                problems.push(format!(
                    "{} at {}: the message lacks {s:?}",
                    e.code, e.pointer
                ));
            }
        }
        for s in &e.never_says {
            if all.contains(s) {
                problems.push(format!(
                    "{} at {}: the message should not contain {s:?}",
                    e.code, e.pointer
                ));
            }
        }
        // Rendered rustc-style: the code, file:line:col and the source line (a long one cut to
        // a window that starts at most 40 characters before the span), unless it is one of
        // those the rendering counts instead of showing.
        if !shown[index] {
            continue;
        }
        let header = format!("{}[{}]", severity_name(d.severity), d.code);
        // One located in a subgraph's file is shown at its place there.
        let (file, text) = match &d.file {
            Some(f) => (f.name.as_str(), f.spans.text()),
            None => (file.as_str(), text.as_str()),
        };
        let location = format!("{file}:{}:{}", e.line, e.column);
        let line = text.lines().nth(e.line - 1).unwrap_or("");
        let source_line = if line.chars().count() <= QUOTED_WIDTH {
            line.trim().to_owned()
        } else {
            let start = d.span.map_or(0, |(s, _)| s);
            text[start..]
                .chars()
                .take(60)
                .take_while(|&c| c != '\n')
                .collect()
        };
        for needle in [header.as_str(), location.as_str(), source_line.as_str()] {
            if !rendered.contains(needle) {
                problems.push(format!("the rendered text lacks {needle:?}"));
            }
        }
    }
    for (_, d) in unmatched {
        problems.push(format!("unexpected: {}", describe(d, &text)));
    }
    if problems.is_empty() {
        Ok(())
    } else {
        let actual: String = diags
            .iter()
            .map(|d| format!("\n    {}", describe(d, &text)))
            .collect();
        Err(format!(
            "case `{}` ({}):\n  {}\n  actual diagnostics:{actual}\n  rendered:\n{rendered}",
            case.name,
            case.title,
            problems.join("\n  ")
        ))
    }
}

/// Whether each diagnostic is among the first `SHOWN_PER_CODE` of its code: those the
/// rendering shows; the others it counts.
fn shown_in_rendering(diags: &Diagnostics) -> Vec<bool> {
    let mut seen: HashMap<Code, usize> = HashMap::new();
    diags
        .iter()
        .map(|d| {
            let n = seen.entry(d.code).or_default();
            *n += 1;
            *n <= SHOWN_PER_CODE
        })
        .collect()
}

/// What every rendering must be: no quoted source line wider than the window (with its two
/// ellipses and the gutter of a multi-line span), and for each code with more diagnostics than
/// are shown, one line that counts the rest.
fn rendering_problems(diags: &Diagnostics, rendered: &str) -> Vec<String> {
    let mut problems = Vec::new();
    for line in rendered.lines() {
        let quoted = line
            .split_once(" │ ")
            .filter(|(gutter, _)| gutter.trim().parse::<usize>().is_ok());
        if let Some((_, source)) = quoted
            && source.chars().count() > QUOTED_WIDTH + 2 + 4
        {
            problems.push(format!(
                "a quoted line of {} characters: {:?}…",
                source.chars().count(),
                source.chars().take(80).collect::<String>()
            ));
        }
    }
    let mut counts: Vec<(Code, Severity, usize)> = Vec::new();
    for d in diags.iter() {
        match counts.iter_mut().find(|c| c.0 == d.code) {
            Some(c) => c.2 += 1,
            None => counts.push((d.code, d.severity, 1)),
        }
    }
    for (code, severity, n) in counts {
        let summary = format!("{}[{code}]: ... and ", severity_name(severity));
        if (n > SHOWN_PER_CODE) != rendered.contains(&summary) {
            problems.push(format!(
                "{n} diagnostics of {code}: the rendering {} {summary:?}",
                if n > SHOWN_PER_CODE {
                    "lacks"
                } else {
                    "should not have"
                }
            ));
        }
    }
    problems
}

fn check_case(name: &str) {
    if let Err(e) = compare(&find_case(name), false) {
        panic!("{e}");
    }
}

macro_rules! case_tests {
    ($($(#[$meta:meta])* $name:ident),* $(,)?) => {
        /// Every case that has a test function.
        const TESTED: &[&str] = &[$(stringify!($name)),*];
        $(
            $(#[$meta])*
            #[test]
            fn $name() {
                check_case(stringify!($name));
            }
        )*
    };
}

case_tests! {
    custom_wgsl_error,
    subgraph_missing,
    subgraph_absolute,
    subgraph_not_subgraph,
    subgraph_cycle,
    subgraph_unknown_port,
    subgraph_port_type,
    subgraph_inner_error,
    json_truncated,
    json_trailing_comma,
    empty_file,
    number_1e400,
    nan_literal,
    duplicate_key_top,
    duplicate_key_node,
    duplicate_key_in,
    duplicate_property,
    duplicate_key_escaped,
    duplicate_key_editor,
    unknown_top_field,
    unknown_node_field,
    missing_op,
    missing_setting,
    not_an_object,
    wrong_type_node,
    wrong_type_in,
    wrong_type_op,
    wrong_type_source,
    wrong_type_nodes,
    version_2,
    version_missing,
    version_string,
    unicode_column,
    bad_node_id,
    long_node_id,
    pointer_escape,
    bad_property_name,
    string_too_long,
    nesting_too_deep,
    unknown_op,
    unknown_op_referenced,
    number_too_large,
    literal_too_large,
    half_literal,
    half_constant,
    range_min_max,
    range_default_outside,
    range_missing_max,
    texture_default,
    texture_file_missing,
    texture_cube_faces,
    color_over_one,
    default_length,
    property_type,
    property_field_misplaced,
    int_property_fraction,
    bad_property_used,
    unknown_node,
    bad_source,
    source_too_many_parts,
    source_output_node,
    unknown_output_port,
    unknown_property,
    property_node_unknown,
    swizzle_mixed,
    swizzle_out_of_range,
    swizzle_too_long,
    swizzle_matrix,
    swizzle_texture,
    swizzle_node_mask,
    unknown_input,
    missing_input,
    bad_setting,
    bad_precision,
    bad_setting_number,
    alpha_clip_range,
    bad_cast_type,
    int_constant_fraction,
    constant_ref,
    array_literal_length,
    mismatch_width,
    mismatch_texture_into_value,
    mismatch_value_into_texture,
    mismatch_literal_into_texture,
    mismatch_cube,
    bool_into_float,
    split_w,
    append_too_wide,
    mul_mismatch,
    narrowing,
    truncation,
    truncation_generic,
    cycle,
    self_loop,
    two_surface_outputs,
    two_vertex_outputs,
    no_output,
    unused_property_after_error,
    dead_node,
    unused_property,
    stage_ddx,
    stage_ddx_constant,
    stage_fwidth_shared,
    vertex_term_texture,
    vertex_term_normal_map,
    vertex_term_derivative,
    vertex_term_too_many,
    divide_by_zero,
    divide_by_zero_literals,
    fold_overflow,
    minified_dead_nodes,
    one_megabyte_line,
    multiple_errors,
    independent_port_errors,
}

#[test]
fn format_errors_name_their_node_and_port() {
    let failures: Vec<String> = cases()
        .iter()
        .filter(|c| c.node_port_gap && !c.bug)
        .filter_map(|c| compare(c, true).err())
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn every_case_has_a_file_and_a_test() {
    let cases = cases();
    let names: BTreeSet<&str> = cases.iter().map(|c| c.name).collect();
    assert_eq!(names.len(), cases.len(), "two cases share a name");
    assert!(cases.len() >= 40, "the suite has {} cases", cases.len());
    let tested: BTreeSet<&str> = TESTED.iter().copied().collect();
    assert_eq!(names, tested, "cases() and case_tests! differ");
    let files: BTreeSet<String> = std::fs::read_dir(bad_dir())
        .expect("tests/bad")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    let names: BTreeSet<String> = names.iter().map(|s| (*s).to_owned()).collect();
    assert_eq!(files, names, "tests/bad/*.json and cases() differ");
    for c in &cases {
        assert!(!c.expect.is_empty(), "case `{}` expects nothing", c.name);
    }
}

/// Every diagnostic of every case has a location, whatever the case expects.
#[test]
fn every_diagnostic_has_a_location() {
    for c in cases() {
        let text = read_case(c.name);
        let (_, diags) = build_case(c.name, &text);
        for d in diags.iter() {
            assert!(
                d.span.is_some(),
                "case `{}`: {} has no span",
                c.name,
                describe(d, &text)
            );
        }
    }
}

// --- the catalogue ---------------------------------------------------------------------------

/// Lines longer than this are cut in the catalogue (the E0011 case has a 4097-byte string).
const MAX_LINE: usize = 160;

fn shorten_lines(text: &str) -> String {
    let mut out = String::new();
    for line in text.lines() {
        if line.chars().count() > MAX_LINE {
            out.extend(line.chars().take(MAX_LINE));
            out.push_str(" …");
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    out
}

fn catalogue() -> String {
    let mut out = String::new();
    out.push_str(
        "# Diagnostics\n\n\
         <!-- Generated by tests/bad_inputs.rs from tests/bad/*.json; do not edit by hand.\n     \
         Regenerate: MATGRAPH_BLESS=1 cargo test -p matgraph --test bad_inputs -->\n\n\
         Every diagnostic has a stable code, a severity, a message, the node id and port where it\n\
         applies, the JSON pointer into the document and its line and column (1-based; columns count\n\
         characters). `matgraph check` prints them rustc-style with the source line, or as JSON with\n\
         `--format json`. Errors stop the build (exit status 1); warnings do not.\n\n\
         ## Codes\n\n\
         | code | severity | meaning | examples |\n\
         | --- | --- | --- | --- |\n",
    );
    let cases: Vec<Case> = cases().into_iter().filter(|c| !c.bug).collect();
    for &code in Code::all() {
        let meaning = code.meaning();
        let severity = match code.severity() {
            Severity::Warning => "warning",
            Severity::Error => "error",
        };
        let examples: Vec<String> = cases
            .iter()
            .filter(|c| c.expect.iter().any(|e| e.code == code))
            .map(|c| format!("[{0}](#{0})", c.name))
            .collect();
        let _ = writeln!(
            out,
            "| {code} | {severity} | {meaning} | {} |",
            examples.join(", ")
        );
    }
    out.push_str("\n## Examples\n\nEach example is a file under `tests/bad/` and the diagnostics it produces.\n");
    let mut ordered: Vec<&Case> = cases.iter().collect();
    ordered.sort_by_key(|c| c.expect[0].code);
    let mut last_code = None;
    for c in ordered {
        let code = c.expect[0].code;
        if last_code != Some(code) {
            let name = code.name();
            let _ = writeln!(out, "\n### {code} `{name}`");
            last_code = Some(code);
        }
        let text = read_case(c.name);
        let file = format!("{}.json", c.name);
        let (_, diags) = build_case(c.name, &text);
        let _ = write!(
            out,
            "\n<a id=\"{0}\"></a>\n#### {1}\n\n`tests/bad/{0}.json`:\n\n```json\n{2}```\n\n```text\n{3}```\n",
            c.name,
            c.title,
            if text.is_empty() {
                "\n".to_owned()
            } else {
                shorten_lines(&text)
            },
            shorten_lines(diags.render(&file, &text).trim_end()),
        );
    }
    out
}

#[test]
fn every_code_has_a_meaning() {
    assert!(Code::all().len() >= 20, "{} codes", Code::all().len());
    let strings: BTreeSet<&str> = Code::all().iter().map(|c| c.as_str()).collect();
    assert_eq!(strings.len(), Code::all().len(), "two codes share a string");
    for &code in Code::all() {
        let meaning = code.meaning();
        assert!(
            meaning.len() > 10 && meaning.ends_with('.'),
            "{code} ({}) has no meaning (a sentence beside it in graph/src/diag.rs): {meaning:?}",
            code.name()
        );
        assert_eq!(Code::parse(code.as_str()), Some(code));
        let letter = match code.severity() {
            Severity::Error => 'E',
            Severity::Warning => 'W',
        };
        assert!(
            code.as_str().starts_with(letter),
            "{code}: {:?}",
            code.severity()
        );
    }
    assert_eq!(Code::parse("E9999"), None);
}

/// Every code that `build` can give has a case in the suite (and so an example in the
/// catalogue). Two cannot: an internal error is a compiler bug, and a texture default that
/// cannot be loaded is an error only where the pixels are needed (`render`, `test`: see
/// tests/texture_files_cli.rs).
#[test]
fn every_code_has_an_example() {
    let cases: Vec<Case> = cases().into_iter().filter(|c| !c.bug).collect();
    let missing: Vec<String> = Code::all()
        .iter()
        .filter(|&&code| !matches!(code, Code::Internal | Code::TextureLoad))
        .filter(|&&code| {
            !cases
                .iter()
                .any(|c| c.expect.iter().any(|e| e.code == code))
        })
        .map(|c| format!("{c} ({})", c.name()))
        .collect();
    assert!(missing.is_empty(), "no case shows {}", missing.join(", "));
}

#[test]
fn catalogue_is_current() {
    let path: PathBuf = root().join("docs").join("diagnostics.md");
    let want = catalogue();
    if std::env::var_os("MATGRAPH_BLESS").is_some_and(|v| v == "1") {
        std::fs::create_dir_all(path.parent().unwrap()).expect("create docs/");
        std::fs::write(&path, &want).expect("write docs/diagnostics.md");
        return;
    }
    let have = std::fs::read_to_string(&path).unwrap_or_default();
    if have != want {
        let first = have
            .lines()
            .zip(want.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| have.lines().count().min(want.lines().count()));
        panic!(
            "{} is stale (first difference at line {}); rerun with MATGRAPH_BLESS=1:\n  on disk: {:?}\n  wanted:  {:?}",
            path.display(),
            first + 1,
            have.lines().nth(first),
            want.lines().nth(first)
        );
    }
}
