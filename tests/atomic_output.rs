//! `meshc solve -o FILE` never leaves FILE half-written: killed (SIGKILL) while it writes a
//! large LP file, the file is either what it was before or the whole new file; a write that
//! fails leaves the old file as it was.

#[path = "../benches/models/mod.rs"]
mod models;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn meshc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_meshc"))
}

/// Temporary files that `-o` left in `dir` (anything but the model and the target).
fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".tmp"))
        .collect()
}

/// `meshc ARGS` run in `dir`, which must succeed (exit 0).
fn succeeds_in(dir: &Path, args: &[&str]) {
    let out = meshc().args(args).current_dir(dir).output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[cfg(unix)]
#[test]
fn sigkill_while_writing_leaves_the_old_file_or_the_whole_new_one() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("grid.mesh");
    std::fs::write(&model, models::mapped_grid(70, 7)).unwrap();
    let target = dir.path().join("grid.lp");
    // The whole file, for comparison.
    let status = meshc()
        .args(["solve", "grid.mesh", "--emit", "lp", "-o", "whole.lp"])
        .current_dir(dir.path())
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(0));
    let whole = std::fs::read(dir.path().join("whole.lp")).unwrap();
    assert!(
        whole.len() > 1_000_000,
        "a file large enough to take a while to write"
    );
    let mut caught_writing = 0;
    for _ in 0..2 {
        std::fs::write(&target, b"the old file\n").unwrap();
        let mut child = meshc()
            .args(["solve", "grid.mesh", "--emit", "lp", "-o", "grid.lp"])
            .current_dir(dir.path())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // Kill it as soon as its temporary file exists: in the middle of writing.
        let started = Instant::now();
        while temporaries(dir.path()).is_empty() && started.elapsed() < Duration::from_secs(60) {
            if child.try_wait().unwrap().is_some() {
                break;
            }
            std::thread::sleep(Duration::from_micros(200));
        }
        if !temporaries(dir.path()).is_empty() {
            caught_writing += 1;
        }
        let _ = child.kill();
        let _ = child.wait();
        let now = std::fs::read(&target).unwrap();
        assert!(
            now == b"the old file\n" || now == whole,
            "a half-written file of {} bytes",
            now.len()
        );
        for t in temporaries(dir.path()) {
            std::fs::remove_file(dir.path().join(t)).unwrap();
        }
    }
    assert!(caught_writing > 0, "never killed during the write");
}

#[test]
fn a_failed_write_leaves_the_old_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("m.mesh"),
        "curve a soft 4\ncurve b soft 4\nconstrain a + b = 9\n",
    )
    .unwrap();
    // The target is a directory: the rename over it fails after the file was written.
    std::fs::create_dir(dir.path().join("out.lp")).unwrap();
    std::fs::write(dir.path().join("out.lp").join("keep"), b"kept").unwrap();
    let out = meshc()
        .args(["solve", "m.mesh", "--emit", "lp", "-o", "out.lp"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("[E0004]") && stderr.contains("cannot write `out.lp`"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read(dir.path().join("out.lp").join("keep")).unwrap(),
        b"kept"
    );
    assert!(
        temporaries(dir.path()).is_empty(),
        "the temporary file is removed"
    );
}

/// `-o /dev/null` (the usual way to time a run without keeping its output) writes into the
/// device: a rename over it would leave a regular file at `/dev/null`, which every later program
/// on the machine then reads back (cargo's own rustc probe among them).
#[cfg(unix)]
#[test]
fn writing_to_dev_null_leaves_the_device_a_device() {
    use std::os::unix::fs::FileTypeExt;
    let null = Path::new("/dev/null");
    if !std::fs::metadata(null).is_ok_and(|m| m.file_type().is_char_device()) {
        panic!("/dev/null on this machine is not a character device before the test ran");
    }
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.mesh"), "curve a soft 4\n").unwrap();
    for emit in ["lp", "json"] {
        let args: &[&str] = if emit == "json" {
            &["solve", "m.mesh", "--format", "json", "-o", "/dev/null"]
        } else {
            &["solve", "m.mesh", "--emit", "lp", "-o", "/dev/null"]
        };
        succeeds_in(dir.path(), args);
        let kind = std::fs::metadata(null).unwrap().file_type();
        assert!(
            kind.is_char_device(),
            "{args:?} replaced /dev/null: {kind:?}"
        );
    }
}

/// A named pipe given to `-o` gets the output through the pipe and stays a pipe.
#[cfg(unix)]
#[test]
fn a_named_pipe_gets_the_output_and_stays_a_pipe() {
    use std::io::Read;
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("m.mesh"),
        "curve a soft 4\ncurve b soft 6\n",
    )
    .unwrap();
    let pipe = dir.path().join("out.lp");
    let made = Command::new("mkfifo").arg(&pipe).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("skipped: no mkfifo to make a named pipe");
        return;
    }
    let reader = {
        let pipe = pipe.clone();
        std::thread::spawn(move || {
            let mut text = String::new();
            std::fs::File::open(pipe)
                .unwrap()
                .read_to_string(&mut text)
                .unwrap();
            text
        })
    };
    succeeds_in(
        dir.path(),
        &["solve", "m.mesh", "--emit", "lp", "-o", "out.lp"],
    );
    // Checked before the reader is joined: a pipe renamed over would keep it waiting forever.
    let kind = std::fs::symlink_metadata(&pipe).unwrap().file_type();
    assert!(kind.is_fifo(), "the pipe was replaced: {kind:?}");
    let text = reader.join().unwrap();
    assert!(
        text.contains("Minimize") || text.contains("minimize"),
        "{text}"
    );
    assert!(text.contains(" a") && text.contains(" b"), "{text}");
    assert!(
        temporaries(dir.path()).is_empty(),
        "no temporary file is left"
    );
}

/// A symbolic link given to `-o` (a results folder linked into a work tree) is written
/// through: the file it points to gets the output, atomically, and the link stays a link.
#[cfg(unix)]
#[test]
fn a_symbolic_link_is_written_through() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.mesh"), "curve a soft 4\n").unwrap();
    std::fs::create_dir(dir.path().join("results")).unwrap();
    std::fs::write(dir.path().join("results/m.json"), b"old").unwrap();
    std::os::unix::fs::symlink("results/m.json", dir.path().join("m.json")).unwrap();
    succeeds_in(
        dir.path(),
        &["solve", "m.mesh", "--format", "json", "-o", "m.json"],
    );
    let link = std::fs::symlink_metadata(dir.path().join("m.json")).unwrap();
    assert!(
        link.file_type().is_symlink(),
        "the link was replaced by a file"
    );
    let written = std::fs::read_to_string(dir.path().join("results/m.json")).unwrap();
    assert!(written.contains("\"curves\""), "{written}");
    assert!(temporaries(&dir.path().join("results")).is_empty());
}
