//! `meshc solve --time-limit S` ends soon after S seconds whatever stage it is in: on a model
//! whose parsing and corner picking alone take longer than the limit (a paved ring of 99,999
//! curves: several seconds in a debug build), it ends with E0502 and
//! exit 4 (text on stderr, or the JSON document with status `time_limit`).

#[path = "../benches/models/mod.rs"]
mod models;

use std::process::Command;
use std::time::{Duration, Instant};

#[test]
fn the_whole_run_stops_at_the_time_limit() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("ring.mesh");
    std::fs::write(&model, models::paved_ring(99_999, 3)).unwrap();
    for format in ["text", "json"] {
        let started = Instant::now();
        let out = Command::new(env!("CARGO_BIN_EXE_meshc"))
            .args(["solve", "--time-limit", "0.2", "--format", format])
            .arg(&model)
            .output()
            .unwrap();
        let took = started.elapsed();
        assert_eq!(out.status.code(), Some(4), "{out:?}");
        let (stdout, stderr) = (
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr),
        );
        if format == "json" {
            let doc: serde_json::Value = serde_json::from_str(&stdout).expect("one JSON document");
            assert_eq!(doc["status"], "time_limit");
            assert_eq!(doc["diagnostics"][0]["code"], "E0502");
        } else {
            assert!(
                stderr.starts_with("[E0502] Error: the time limit of 0.2 s ran out"),
                "{stderr}"
            );
        }
        // The limit plus the watchdog's grace (0.7 s) plus room for a loaded machine.
        assert!(took < Duration::from_secs(4), "took {took:?}");
    }
}
