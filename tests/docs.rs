//! The documentation must match the code: every diagnostic code has an entry with an example in
//! `docs/errors.md`, and every entry there is a real code.

use meshc::codes::Code;

#[test]
fn every_code_is_documented_with_an_example() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("docs/errors.md")).expect("docs/errors.md");
    let headings: Vec<&str> = doc
        .lines()
        .filter_map(|l| l.strip_prefix("## "))
        .map(|h| h.split_whitespace().next().unwrap_or(""))
        .collect();
    for code in Code::ALL {
        let at = doc
            .find(&format!("## {code}"))
            .unwrap_or_else(|| panic!("docs/errors.md has no `## {code}` entry"));
        let section = &doc[at + 3..];
        let section = &section[..section.find("\n## ").unwrap_or(section.len())];
        assert!(
            section.contains("```"),
            "the entry for {code} in docs/errors.md needs an example"
        );
    }
    for h in headings {
        assert!(
            Code::ALL.iter().any(|c| c.as_str() == h),
            "docs/errors.md documents `{h}`, which is not a code"
        );
    }
}
