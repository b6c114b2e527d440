//! Every example in `examples/` must check clean: exit 0 and no diagnostic at all.

use std::process::Command;

#[test]
fn every_example_checks_clean() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut examples: Vec<_> = std::fs::read_dir(root.join("examples"))
        .expect("examples/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "mesh"))
        .collect();
    examples.sort();
    assert!(
        examples.len() >= 10,
        "the foundation issue asks for ten examples"
    );
    for path in examples {
        let out = Command::new(env!("CARGO_BIN_EXE_meshc"))
            .arg("check")
            .arg(&path)
            .output()
            .expect("meshc runs");
        assert_eq!(
            out.status.code(),
            Some(0),
            "{} exits {:?}:\n{}",
            path.display(),
            out.status.code(),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            out.stderr.is_empty() && out.stdout.is_empty(),
            "{} prints diagnostics:\n{}",
            path.display(),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}
