//! Input limits. Each has a clear error (code E0011) when exceeded; see docs/limits.md.

/// Largest document accepted, in bytes.
pub const FILE_BYTES: usize = 64 * 1024 * 1024;
/// Most nodes in one document.
pub const NODES: usize = 1_000_000;
/// Longest string value (names, sources), in bytes.
pub const STRING_LEN: usize = 4096;
/// Longest identifier (node ids, property names), in characters.
pub const IDENTIFIER_LEN: usize = 64;
/// Largest magnitude of a number in a document (fits f32 with room).
pub const NUMBER_MAGNITUDE: f64 = 1.0e30;
/// Deepest nesting of arrays and objects (the document itself is level 1): serde_json's
/// recursion limit, which refuses deeper input before it can overflow the stack. Reported as
/// E0011 (`format::parse`).
pub const NESTING_DEPTH: usize = 127;
