//! `meshc fmt` keeps the model and settles in one step.
//!
//! On every example and every fixture that parses: formatting twice gives what formatting once
//! gave; the formatted text parses to the same syntax tree (compared with every span blanked
//! out: names, numbers as written, attributes, items, terms); and the whole pipeline gives the
//! same diagnostics (code, severity, message, the text under the label) and, where it solves,
//! the same solve JSON. The examples are in the canonical layout already. The CLI's `--check`,
//! `--write` and error exits are checked on files in a temporary directory.

#[path = "support/spans.rs"]
mod spans;

use meshc::source::Source;
use meshc::{compile, Options, Stage};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn mesh_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("directory")
        .map(|e| e.expect("entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            mesh_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "mesh") {
            out.push(p);
        }
    }
}

/// What the pipeline made of a text, without positions.
fn outcome(source: &Source) -> (Vec<String>, Option<String>) {
    let compiled = compile(source, &Options::default(), Stage::Intervals);
    let diagnostics = compiled
        .diagnostics
        .iter()
        .map(|d| {
            format!(
                "{:?} {} {} [{}]",
                d.severity,
                d.code,
                d.message,
                source.slice(d.primary.span)
            )
        })
        .collect();
    let solved = match (&compiled.model, &compiled.corners, &compiled.assignment) {
        (Some(m), Some(c), Some(a)) => Some(meshc::emit::json::solved(m, c, a, Vec::new())),
        _ => None,
    };
    (diagnostics, solved)
}

#[test]
fn formatting_is_idempotent_and_keeps_the_model_on_every_example_and_fixture() {
    let mut files = Vec::new();
    mesh_files(&root().join("examples"), &mut files);
    mesh_files(&root().join("tests/cases"), &mut files);
    let mut formatted_count = 0;
    let mut changed = 0;
    for path in &files {
        // (One fixture is deliberately not UTF-8: there is nothing to format.)
        let Ok(text) = std::fs::read_to_string(path) else {
            continue;
        };
        let source = Source::new(path.display().to_string(), text.clone());
        let Ok(ast) = meshc::syntax::parse(&source) else {
            assert!(meshc::syntax::format::format(&source).is_err());
            continue;
        };
        let once = meshc::syntax::format::format(&source).expect("parses");
        let formatted = Source::new(path.display().to_string(), once.clone());
        let twice = meshc::syntax::format::format(&formatted).expect("formatted text parses");
        assert_eq!(twice, once, "{}: not idempotent", path.display());
        let ast2 = meshc::syntax::parse(&formatted).expect("formatted text parses");
        assert_eq!(
            spans::without_spans(&format!("{ast2:?}")),
            spans::without_spans(&format!("{ast:?}")),
            "{}: the syntax tree changed",
            path.display()
        );
        assert_eq!(
            outcome(&formatted),
            outcome(&source),
            "{}: the pipeline's result changed",
            path.display()
        );
        let comments = |t: &str| t.matches('#').count();
        assert_eq!(
            comments(&once),
            comments(&text),
            "{}: comments",
            path.display()
        );
        formatted_count += 1;
        if once != text {
            changed += 1;
        }
        if path.starts_with(root().join("examples")) {
            assert_eq!(
                once,
                text,
                "{} is not in the canonical layout",
                path.display()
            );
        }
    }
    assert!(
        formatted_count >= 100,
        "only {formatted_count} files parsed"
    );
    assert!(
        changed >= 20,
        "only {changed} files changed: the test would not notice much"
    );
}

fn meshc(args: &[&str], dir: &Path) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_meshc"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run meshc");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn check_write_and_their_exit_codes() {
    let dir = tempfile::tempdir().expect("temporary directory");
    let tidy = "vertex a (0, 0)\nvertex b (1, 0)\n";
    let messy = "vertex a   (0,0)\n\n\n\nvertex b (1 , 0)   # here\n";
    std::fs::write(dir.path().join("tidy.mesh"), tidy).unwrap();
    std::fs::write(dir.path().join("messy.mesh"), messy).unwrap();
    std::fs::write(dir.path().join("broken.mesh"), "vertex a (0, \n").unwrap();

    assert_eq!(
        meshc(&["fmt", "--check", "tidy.mesh"], dir.path()),
        (0, String::new(), String::new())
    );
    let (code, stdout, _) = meshc(&["fmt", "--check", "tidy.mesh", "messy.mesh"], dir.path());
    assert_eq!((code, stdout.as_str()), (1, "messy.mesh\n"));
    let (code, stdout, _) = meshc(&["fmt", "messy.mesh"], dir.path());
    assert_eq!(
        (code, stdout.as_str()),
        (0, "vertex a (0, 0)\n\nvertex b (1, 0)  # here\n")
    );
    assert_eq!(
        std::fs::read_to_string(dir.path().join("messy.mesh")).unwrap(),
        messy
    );
    assert_eq!(
        meshc(&["fmt", "--write", "messy.mesh", "tidy.mesh"], dir.path()).0,
        0
    );
    assert_eq!(
        std::fs::read_to_string(dir.path().join("messy.mesh")).unwrap(),
        "vertex a (0, 0)\n\nvertex b (1, 0)  # here\n"
    );
    assert_eq!(meshc(&["fmt", "--check", "messy.mesh"], dir.path()).0, 0);

    let (code, stdout, stderr) = meshc(&["fmt", "--check", "broken.mesh"], dir.path());
    assert_eq!((code, stdout.as_str()), (1, ""));
    assert!(stderr.contains("[E0101]"), "{stderr}");
    let (code, _, stderr) = meshc(&["fmt", "--write", "broken.mesh"], dir.path());
    assert_eq!(code, 1);
    assert!(stderr.contains("[E0101]"), "{stderr}");
    assert_eq!(
        std::fs::read_to_string(dir.path().join("broken.mesh")).unwrap(),
        "vertex a (0, \n"
    );
    let (code, _, stderr) = meshc(&["fmt", "missing.mesh"], dir.path());
    assert_eq!(code, 2);
    assert!(stderr.contains("[E0001]"), "{stderr}");
    let (code, _, stderr) = meshc(&["fmt", "--write", "--check", "tidy.mesh"], dir.path());
    assert_eq!(code, 2, "{stderr}");
    assert_eq!(meshc(&["fmt", "--write", "-"], dir.path()).0, 2);
}
