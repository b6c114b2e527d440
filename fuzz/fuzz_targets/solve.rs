//! Structurally valid models built from the fuzzer's bytes (`tests/support/random_model.rs`):
//! they resolve without input errors, and `solve` ends in an assignment the independent checker
//! accepts, in infeasibility (exit 3), or in the time limit, never in an internal error.
#![no_main]

#[path = "../../tests/support/random_model.rs"]
mod random_model;

use libfuzzer_sys::arbitrary::Unstructured;
use libfuzzer_sys::fuzz_target;
use meshc::codes::Class;
use meshc::source::Source;
use meshc::{compile, Options, Stage};

fuzz_target!(|data: &[u8]| {
    let mut bytes = Unstructured::new(data);
    let text = random_model::random_model(&mut |n| bytes.int_in_range(0..=n - 1).unwrap_or(0));
    let source = Source::new("fuzz.mesh", text.as_str());
    let mut options = Options::default();
    options.intervals.time_limit = Some(std::time::Duration::from_secs(2));
    let compiled = compile(&source, &options, Stage::Intervals);
    for d in &compiled.diagnostics {
        assert!(
            !matches!(d.code.class(), Class::Internal | Class::Input),
            "{text}\n{d:#?}"
        );
    }
    if let (Some(model), Some(corners), Some(a)) =
        (&compiled.model, &compiled.corners, &compiled.assignment)
    {
        let broken = meshc::intervals::check::check(model, corners, &a.intervals);
        assert!(broken.is_empty(), "{text}\n{broken:?}");
    }
    assert!(matches!(compiled.exit_code().code(), 0 | 3 | 4), "{text}\n{compiled:#?}");
});
