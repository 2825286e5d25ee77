//! Structure-aware: an `arbitrary` document model (catalog ops, their ports and settings,
//! sources from earlier nodes, properties, literals, hostile identifiers) -> JSON text -> the
//! same checks as `compile_bytes`.

#![no_main]

use libfuzzer_sys::fuzz_target;
use matgraph_fuzz::structured::Document;

fuzz_target!(|doc: Document| {
    let text = doc.to_text();
    matgraph_fuzz::stats::record(matgraph_fuzz::check_text(&text));
});
