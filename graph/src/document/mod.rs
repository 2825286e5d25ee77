//! The serialized document and what reads it as written: the parser ([`format`](mod@format)),
//! the JSON scan for duplicate keys and positions ([`json`]), source strings and swizzles
//! ([`source`]), identifiers and did-you-mean ([`ident`]), input limits ([`limits`]), and the image files named by texture defaults
//! ([`files`]).

pub mod files;
pub mod format;
pub mod ident;
pub mod json;
pub mod limits;
pub mod source;
