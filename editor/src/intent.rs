//! What the canvas asks of the document, in the document's own terms (node ids, port names).
//!
//! The viewer collects these while it draws (it holds no mutable document) and the canvas turns
//! them into `matgraph_graph::edit` commands after the frame's drawing, in order.

use serde_json::Value;

/// An output port: node id, port name (`None`: the node's first output) and a swizzle.
#[derive(Clone, Debug, PartialEq)]
pub struct Out {
    pub node: String,
    pub port: Option<String>,
    pub swizzle: Option<String>,
}

/// An input port: node id and port name.
#[derive(Clone, Debug, PartialEq)]
pub struct In {
    pub node: String,
    pub port: String,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Intent {
    /// A node of `op` at `pos` (graph space); then, when given, a wire from `from` into its first
    /// compatible input, or from its first compatible output into `to`.
    AddNode {
        op: String,
        pos: (f32, f32),
        from: Option<Out>,
        to: Option<In>,
    },
    /// A wire; an input takes one wire, so this replaces the input's old source.
    Connect {
        from: Out,
        to: In,
    },
    /// The input goes back to its default.
    Disconnect {
        to: In,
    },
    /// A literal (number, 2-4 numbers, boolean) written into an unconnected input.
    SetInput {
        to: In,
        value: Value,
    },
    /// A `property` node reading `name`, wired into `to`, placed left of it.
    ReadProperty {
        to: In,
        name: String,
    },
    /// A node setting (`None`: the catalog default).
    SetSetting {
        node: String,
        name: String,
        value: Option<Value>,
    },
    /// A drag of a value ended: the next change is a new undo step.
    EndEdit,
    /// Nodes moved by a drag (one undo step).
    Move(Vec<(String, (f32, f32))>),
    /// Arrange: the whole graph laid out, from these node sizes (one undo step).
    Arrange(matgraph_graph::edit::Sizes),
    Remove(Vec<String>),
    Duplicate(Vec<String>),
    /// A JSON fragment pasted at `pos` (graph space).
    Paste {
        text: String,
        pos: (f32, f32),
    },
}
