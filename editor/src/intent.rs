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
    /// A `property` node reading `name`, wired into `to`, at `at` (graph space; the canvas
    /// puts it in free space left of the input) or, without one, left of `to`'s node.
    ReadProperty {
        to: In,
        name: String,
        at: Option<(f32, f32)>,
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
    /// Copies of the nodes, moved by `offset` (the canvas picks one that lands in free space).
    Duplicate {
        ids: Vec<String>,
        offset: (f32, f32),
    },
    /// A JSON fragment pasted at `pos` (graph space).
    Paste {
        text: String,
        pos: (f32, f32),
    },
    /// Nodes moved by the arrow keys: consecutive nudges of the same nodes are one undo step.
    Nudge(Vec<(String, (f32, f32))>),
    /// A reroute point on the wire into `to`, at `at` (graph space, its top-left corner): the
    /// wire's source goes into the point, the point into `to` (one undo step).
    Reroute {
        to: In,
        at: (f32, f32),
    },
    /// A free reroute point dropped on the wire into `to`, at `at`: the point takes the wire
    /// (one undo step; it is made again on the wire, just before `to`'s node in the document,
    /// as a double-click makes one).
    DropOnWire {
        point: String,
        to: In,
        at: (f32, f32),
    },
    /// The frames and notes changed (the document's top-level `"editor"` object, `None`: no
    /// longer any), with the nodes a moved frame carried (one undo step).
    Annotate {
        editor: Option<Value>,
        moves: Vec<(String, (f32, f32))>,
    },
}
