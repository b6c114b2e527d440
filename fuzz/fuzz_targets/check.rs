//! Any bytes through the whole pipeline (`meshc check`, with a short time limit): no panic, no
//! internal error (a broken rule in an assignment, a solver failure), every span in the text.
#![no_main]

use libfuzzer_sys::fuzz_target;
use meshc::codes::Class;
use meshc::source::Source;
use meshc::{compile, Options, Stage};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let source = Source::new("fuzz.mesh", text);
    let mut options = Options::default();
    options.intervals.time_limit = Some(std::time::Duration::from_millis(500));
    let compiled = compile(&source, &options, Stage::Intervals);
    for d in &compiled.diagnostics {
        assert_ne!(d.code.class(), Class::Internal, "internal error: {d:#?}");
        assert!(d.primary.span.end() <= text.len(), "a span past the end: {d:?}");
    }
});
