//! `meshc solve` end to end: every example solves and passes the independent checker, output is
//! byte-identical however the solve is threaded, and `-o` writes atomically.

use meshc::intervals::check;
use meshc::source::Source;
use meshc::{compile, Options, Stage};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn examples() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("examples"))
        .expect("examples/ exists")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "mesh"))
        .collect();
    v.sort();
    v
}

fn meshc(args: &[&str], envs: &[(&str, &str)]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_meshc"));
    cmd.args(args).current_dir(root());
    for (k, v) in envs {
        cmd.env(k, v);
    }
    cmd.output().expect("meshc runs")
}

#[test]
fn every_example_solves_and_passes_the_checker() {
    for path in examples() {
        let text = std::fs::read_to_string(&path).unwrap();
        let source = Source::new(path.display().to_string(), text);
        let compiled = compile(&source, &Options::default(), Stage::Intervals);
        assert_eq!(
            compiled.exit_code(),
            0,
            "{}: {:?}",
            path.display(),
            compiled.diagnostics
        );
        let (model, corners, assignment) = (
            compiled.model.as_ref().unwrap(),
            compiled.corners.as_ref().unwrap(),
            compiled.assignment.as_ref().unwrap(),
        );
        assert_eq!(assignment.status, meshc::intervals::Status::Solved);
        let violations = check::check(model, corners, &assignment.intervals);
        assert!(violations.is_empty(), "{}: {violations:?}", path.display());
    }
}

/// The solve uses no thread pool; with a time limit it runs on a worker thread. Either way, and
/// whatever thread-count variables say, the JSON is the same bytes.
#[test]
fn json_is_byte_identical_across_runs_and_threading() {
    for path in examples() {
        let p = path.to_str().unwrap();
        let inline = meshc(
            &["solve", "--format", "json", p],
            &[("RAYON_NUM_THREADS", "1")],
        );
        let worker = meshc(
            &["solve", "--format", "json", "--time-limit", "600", p],
            &[("RAYON_NUM_THREADS", "2")],
        );
        let again = meshc(&["solve", "--format", "json", p], &[]);
        assert_eq!(inline.status.code(), Some(0), "{p}");
        assert!(!inline.stdout.is_empty());
        assert_eq!(inline.stdout, worker.stdout, "{p}: worker thread differs");
        assert_eq!(inline.stdout, again.stdout, "{p}: second run differs");
    }
}

#[test]
fn output_file_is_written_whole_and_left_alone_on_failure() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("plate.json");
    let out_s = out.to_str().unwrap();
    let run = meshc(
        &[
            "solve",
            "--format",
            "json",
            "-o",
            out_s,
            "examples/plate.mesh",
        ],
        &[],
    );
    assert_eq!(run.status.code(), Some(0));
    assert!(
        run.stdout.is_empty(),
        "the result goes to the file, not stdout"
    );
    let stdout = meshc(&["solve", "--format", "json", "examples/plate.mesh"], &[]).stdout;
    assert_eq!(std::fs::read(&out).unwrap(), stdout);

    // An infeasible model leaves the existing file untouched and exits 3.
    let run = meshc(
        &[
            "solve",
            "-o",
            out_s,
            "tests/cases/solve/e0501-shared-curve.mesh",
        ],
        &[],
    );
    assert_eq!(run.status.code(), Some(3));
    assert_eq!(std::fs::read(&out).unwrap(), stdout);
    // Only the result file is in the directory: no temporary file is left behind.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);

    // A directory that does not exist is an I/O error with its own code.
    let missing = dir.path().join("no/such/dir/x.json");
    let run = meshc(
        &[
            "solve",
            "-o",
            missing.to_str().unwrap(),
            "examples/plate.mesh",
        ],
        &[],
    );
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("E0004") && stderr.contains("cannot write"),
        "{stderr}"
    );
}

#[test]
fn time_limit_must_be_a_positive_number() {
    let run = meshc(&["solve", "--time-limit=0", "examples/plate.mesh"], &[]);
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("not a positive number of seconds"),
        "{stderr}"
    );
}
