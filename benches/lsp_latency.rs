//! How fast `meshc lsp` answers a keystroke in a large file (issue 27), and whether its memory
//! stays put over many of them.
//!
//!     cargo bench --bench lsp_latency [-- EDITS]      # default 1000 edits
//!
//! Opens the 100,000-curve mapped grid (216 × 216 cells, generator (a) of `benches/models`)
//! in `meshc lsp` over stdio (the binary the bench was built with, or `MESHC_BIN`), waits for
//! its first whole analysis, then sends EDITS single-character ranged `didChange`s, one at a
//! time: the comma of a random vertex line replaced by a space (a syntax error), then put back
//! (the error cleared). Each is timed from the moment the change is written to the moment the
//! server's diagnostics for that version arrive. Prints the median, 90th percentile and
//! maximum, the server's resident memory every 100 edits, and how long the whole check of the
//! last text takes to arrive (a hover waits for it). `MESHC_LSP_PAUSE_MS` waits between edits,
//! as a typist would (default: none, the next edit as soon as the last one is answered).
//! A bench, not a test: the figures go to BENCHMARKS.md.

#[path = "../tests/support/lsp_client.rs"]
mod lsp_client;
#[path = "models/mod.rs"]
mod models;

use lsp_client::Client;
use serde_json::json;
use std::process::Stdio;
use std::time::{Duration, Instant};

const URI: &str = "file:///tmp/grid-100k.mesh";

fn rss_mb(pid: u32) -> f64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb * 1024.0 / 1e6)
}

/// Wait for the diagnostics of `version`; returns when they came.
fn published(client: &mut Client, version: i64) -> Instant {
    loop {
        let m = client.receive();
        if m["method"] == "textDocument/publishDiagnostics"
            && m["params"]["version"].as_i64() == Some(version)
        {
            return Instant::now();
        }
    }
}

fn percentile(sorted: &[Duration], p: f64) -> Duration {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

fn main() {
    let edits: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(1000);
    let pause = Duration::from_millis(
        std::env::var("MESHC_LSP_PAUSE_MS")
            .ok()
            .and_then(|p| p.parse().ok())
            .unwrap_or(0),
    );
    let binary = std::env::var("MESHC_BIN").unwrap_or_else(|_| env!("CARGO_BIN_EXE_meshc").into());
    let text = models::mapped_grid(216, 11);
    let lines: Vec<&str> = text.lines().collect();
    let vertices: Vec<usize> = (0..lines.len())
        .filter(|&l| lines[l].starts_with("vertex") && lines[l].contains(','))
        .collect();
    println!(
        "{binary}: {} curves, {:.1} MB, {edits} edits",
        lines.iter().filter(|l| l.starts_with("curve")).count(),
        text.len() as f64 / 1e6
    );

    let mut client = Client::start_binary(&binary, URI, Stdio::inherit());
    let pid = client.child.id();
    client.request(
        "initialize",
        json!({"processId": null, "rootUri": null, "capabilities": {}}),
    );
    client.notify("initialized", json!({}));
    let opened = Instant::now();
    client.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": URI, "languageId": "mesh", "version": 1, "text": text}}),
    );
    let hover = json!({"textDocument": {"uri": URI}, "position": {"line": 0, "character": 0}});
    client.request("textDocument/hover", hover.clone());
    println!(
        "open to the whole check: {:.2} s, RSS {:.0} MB",
        opened.elapsed().as_secs_f64(),
        rss_mb(pid)
    );

    let mut seed = 27u64;
    let mut latencies = Vec::with_capacity(edits);
    let mut line = 0;
    for k in 0..edits {
        let version = k as i64 + 2;
        let (column, new_text) = if k % 2 == 0 {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            line = vertices[(seed >> 33) as usize % vertices.len()];
            (lines[line].find(',').expect("a comma"), " ")
        } else {
            (lines[line].find(',').expect("a comma"), ",")
        };
        let range = json!({"start": {"line": line, "character": column},
                           "end": {"line": line, "character": column + 1}});
        let sent = Instant::now();
        client.notify(
            "textDocument/didChange",
            json!({"textDocument": {"uri": URI, "version": version},
                   "contentChanges": [{"range": range, "text": new_text}]}),
        );
        latencies.push(published(&mut client, version) - sent);
        if (k + 1) % 100 == 0 || k + 1 == edits {
            println!("after {:>5} edits: RSS {:.0} MB", k + 1, rss_mb(pid));
        }
        std::thread::sleep(pause);
    }
    let last = Instant::now();
    client.request("textDocument/hover", hover);
    let whole = last.elapsed();
    latencies.sort();
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!(
        "change to syntax diagnostics: median {:.1} ms, p90 {:.1} ms, max {:.1} ms ({} edits)",
        ms(percentile(&latencies, 0.5)),
        ms(percentile(&latencies, 0.9)),
        ms(*latencies.last().expect("an edit")),
        latencies.len()
    );
    println!(
        "last change to the whole check: {:.2} s",
        whole.as_secs_f64()
    );
    client.request("shutdown", json!(null));
    client.notify("exit", json!(null));
    let _ = client.child.wait();
}
