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
