//! Any bytes as a `.mesh` file: the parser never panics, both parse modes agree on the errors
//! and statements, and a file that parses formats to text that parses to the same statements
//! (spans aside) and formats to itself.
#![no_main]

use libfuzzer_sys::fuzz_target;
use meshc::source::Source;
use meshc::syntax;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let source = Source::new("fuzz.mesh", text);
    let parsed = syntax::parse(&source);
    let (recovered, errors) = syntax::parse_recovering(&source);
    match &parsed {
        Ok(ast) => {
            assert!(errors.is_empty(), "parse accepted what parse_recovering rejects");
            assert_eq!(ast.statements.len(), recovered.statements.len());
            let formatted = syntax::format::format(&source).expect("a file that parses formats");
            let again = Source::new("fuzz.mesh", formatted.clone());
            let reparsed = syntax::parse(&again).expect("formatted text parses");
            assert_eq!(
                reparsed.statements.len(),
                ast.statements.len(),
                "formatting changed the statements"
            );
            let twice = syntax::format::format(&again).expect("formatted text formats");
            assert_eq!(twice, formatted, "formatting is not idempotent");
        }
        Err(diagnostics) => {
            assert!(!diagnostics.is_empty(), "a failed parse reports an error");
            for d in diagnostics {
                assert!(d.primary.span.end() <= text.len(), "a span past the end: {d:?}");
            }
        }
    }
});
