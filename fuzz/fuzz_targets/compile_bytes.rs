//! Any bytes, as UTF-8 text, through parse -> check -> WGSL -> naga, in several option sets.
//! Seeded from `examples/` and `tests/bad/` (see docs/fuzzing.md).

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = matgraph_fuzz::check_text(text);
    }
});
