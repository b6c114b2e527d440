//! `meshc lsp` under random editing (issue 27): the binary is started and driven over stdio
//! with random sequences of full and ranged `didChange`s (positions in UTF-16, also past the end
//! of a line or of the text and inside surrogate pairs, and reversed ranges), hover, completion,
//! formatting and rename, on the examples, fixtures and `random_model`s, mutated by random
//! insertions and deletions of names, keywords, punctuation and non-ASCII text.
//!
//! Every request must be answered (within a minute; an error response is an answer, but not
//! an internal error, which is how the server reports a caught panic), the server must never
//! say it hit a bug on standard error, and after the last change the diagnostics it publishes
//! must equal those of `meshc check --format json` on the text the test itself computed from
//! the edits (its own UTF-16 arithmetic, independent of the server's): same codes, severities,
//! messages (with labels, notes and help, as the server joins them) and ranges.
//!
//! `PROPTEST_CASES=N` runs more sessions (the default here is 24).

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use serde_json::{json, Value};
use std::io::Read;
use std::process::{Command, Stdio};

#[path = "support/random_model.rs"]
mod random_model;

const URI: &str = "file:///tmp/random.mesh";

#[path = "support/lsp_client.rs"]
mod lsp_client;
use lsp_client::Client;

/// The server, initialized, its standard error kept for [`Finish::finish`].
fn start_server() -> Client {
    let mut client = Client::start(URI, Stdio::piped());
    client
        .call("initialize", json!({"capabilities": {}}))
        .expect("initialized");
    client.notify("initialized", json!({}));
    client
}

/// Shutting down, on top of the shared client.
trait Finish {
    fn finish(self) -> String;
}

impl Finish for Client {
    /// Shut down, and what the server wrote on standard error.
    fn finish(mut self) -> String {
        self.call("shutdown", Value::Null).expect("shutdown");
        self.notify("exit", Value::Null);
        let status = self.child.wait().expect("exit");
        let mut stderr = String::new();
        if let Some(mut e) = self.child.stderr.take() {
            let _ = e.read_to_string(&mut stderr);
        }
        assert!(status.success(), "exit status {status}: {stderr}");
        stderr
    }
}

/// One step of the session.
#[derive(Debug, Clone)]
enum Op {
    Full(String),
    /// A ranged change: start (line, character), end, new text.
    Ranged(u32, u32, u32, u32, String),
    Hover(u32, u32),
    Completion(u32, u32),
    Formatting,
    Rename(u32, u32, String),
}

/// The client's own UTF-16 arithmetic: the line is cut at `\n` (as the server does), a column
/// past the line's end is its end, a line past the last is the end of the text, a column inside
/// a surrogate pair is the pair's start.
fn unit_offset(units: &[u16], line: u32, character: u32) -> usize {
    let mut start = 0;
    for _ in 0..line {
        match units[start..].iter().position(|&u| u == u16::from(b'\n')) {
            Some(i) => start += i + 1,
            None => return units.len(),
        }
    }
    let end = units[start..]
        .iter()
        .position(|&u| u == u16::from(b'\n'))
        .map_or(units.len(), |i| start + i);
    let mut at = (start + character as usize).min(end);
    if at > start && at < end && (0xDC00..0xE000).contains(&units[at]) {
        at -= 1;
    }
    at
}

fn apply_ranged(text: &str, (l0, c0, l1, c1): (u32, u32, u32, u32), new: &str) -> String {
    let mut units: Vec<u16> = text.encode_utf16().collect();
    let a = unit_offset(&units, l0, c0);
    let b = unit_offset(&units, l1, c1).max(a);
    units.splice(a..b, new.encode_utf16());
    String::from_utf16(&units).expect("edits at character boundaries keep the text whole")
}

/// What the server should publish for `text`: `meshc check --format json`'s diagnostics in the
/// server's form (message joined with the label, notes and help; UTF-16 range from the byte
/// offsets), sorted.
fn expected(text: &str) -> Vec<(String, i64, String, [u32; 4])> {
    let dir = tempfile::tempdir().expect("temporary directory");
    let path = dir.path().join("random.mesh");
    std::fs::write(&path, text).expect("written");
    let out = Command::new(env!("CARGO_BIN_EXE_meshc"))
        .args(["check", "--format", "json"])
        .arg(&path)
        .output()
        .expect("meshc check runs");
    let doc: Value = serde_json::from_slice(&out.stdout).expect("check prints JSON");
    let position = |offset: &Value| -> [u32; 2] {
        let offset = offset.as_u64().expect("offset") as usize;
        let before = &text[..offset.min(text.len())];
        let line = before.matches('\n').count();
        let start = before.rfind('\n').map_or(0, |i| i + 1);
        [line as u32, before[start..].encode_utf16().count() as u32]
    };
    let mut all: Vec<_> = doc["diagnostics"]
        .as_array()
        .expect("diagnostics")
        .iter()
        .map(|d| {
            let mut message = d["message"].as_str().expect("message").to_string();
            if let Some(label) = d["primary"]["message"].as_str() {
                message.push('\n');
                message.push_str(label);
            }
            for n in d["notes"].as_array().into_iter().flatten() {
                message.push_str("\nnote: ");
                message.push_str(n.as_str().expect("note"));
            }
            if let Some(h) = d["help"].as_str() {
                message.push_str("\nhelp: ");
                message.push_str(h);
            }
            let severity = match d["severity"].as_str() {
                Some("error") => 1,
                Some("warning") => 2,
                _ => 3,
            };
            let [a, b] = position(&d["primary"]["start"]["offset"]);
            let [c, e] = position(&d["primary"]["end"]["offset"]);
            (
                d["code"].as_str().expect("code").to_string(),
                severity,
                message,
                [a, b, c, e],
            )
        })
        .collect();
    all.sort();
    all
}

fn published(diagnostics: &[Value]) -> Vec<(String, i64, String, [u32; 4])> {
    let n = |v: &Value| v.as_u64().expect("number") as u32;
    let mut all: Vec<_> = diagnostics
        .iter()
        .map(|d| {
            let r = &d["range"];
            (
                d["code"].as_str().expect("code").to_string(),
                d["severity"].as_i64().expect("severity"),
                d["message"].as_str().expect("message").to_string(),
                [
                    n(&r["start"]["line"]),
                    n(&r["start"]["character"]),
                    n(&r["end"]["line"]),
                    n(&r["end"]["character"]),
                ],
            )
        })
        .collect();
    all.sort();
    all
}

/// Run one session and check it.
fn session(start: &str, ops: &[Op]) {
    let mut client = start_server();
    let mut text = start.to_string();
    let mut version = 1;
    client.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": URI, "languageId": "mesh", "version": version, "text": text}}),
    );
    let at = |l: u32, c: u32| json!({"textDocument": {"uri": URI}, "position": {"line": l, "character": c}});
    for op in ops {
        match op {
            Op::Full(new) => {
                version += 1;
                text = new.clone();
                client.notify(
                    "textDocument/didChange",
                    json!({"textDocument": {"uri": URI, "version": version},
                           "contentChanges": [{"text": new}]}),
                );
            }
            Op::Ranged(l0, c0, l1, c1, new) => {
                version += 1;
                text = apply_ranged(&text, (*l0, *c0, *l1, *c1), new);
                let range = json!({"start": {"line": l0, "character": c0},
                                   "end": {"line": l1, "character": c1}});
                client.notify(
                    "textDocument/didChange",
                    json!({"textDocument": {"uri": URI, "version": version},
                           "contentChanges": [{"range": range, "text": new}]}),
                );
            }
            Op::Hover(l, c) => {
                let _ = client.call("textDocument/hover", at(*l, *c));
            }
            Op::Completion(l, c) => {
                let _ = client.call("textDocument/completion", at(*l, *c));
            }
            Op::Formatting => {
                let _ = client.call(
                    "textDocument/formatting",
                    json!({"textDocument": {"uri": URI},
                           "options": {"tabSize": 4, "insertSpaces": true}}),
                );
            }
            Op::Rename(l, c, name) => {
                let mut params = at(*l, *c);
                params["newName"] = json!(name);
                let _ = client.call("textDocument/prepareRename", at(*l, *c));
                let _ = client.call("textDocument/rename", params);
            }
        }
    }
    // Hover waits for the whole pipeline on the current version, which publishes first.
    let _ = client.call("textDocument/hover", at(0, 0));
    let last = client
        .published
        .iter()
        .rev()
        .find(|(v, _)| *v == Some(version))
        .map(|(_, d)| d.clone())
        .unwrap_or_else(|| panic!("no diagnostics published for version {version}"));
    let stderr = client.finish();
    assert!(!stderr.contains("a bug in meshc"), "{stderr}");
    assert_eq!(
        published(&last),
        expected(&text),
        "the server's diagnostics differ from `meshc check` on:\n{text}"
    );
}

/// The texts sessions start from: every example and every fixture that is not about files.
fn corpus() -> Vec<String> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut paths: Vec<_> = std::fs::read_dir(root.join("examples"))
        .expect("examples")
        .map(|e| e.expect("entry").path())
        .collect();
    for area in ["syntax", "model", "corners", "solve", "geometry"] {
        paths.extend(
            std::fs::read_dir(root.join("tests/cases").join(area))
                .expect("fixtures")
                .map(|e| e.expect("entry").path())
                .filter(|p| p.extension().is_some_and(|e| e == "mesh")),
        );
    }
    paths.sort();
    paths
        .iter()
        .filter_map(|p| std::fs::read_to_string(p).ok())
        .collect()
}

/// Pieces of text an editor sends: names, keywords, punctuation, numbers, line feeds and
/// characters of 2, 3 and 4 bytes (the last a surrogate pair in UTF-16).
fn snippet() -> impl Strategy<Value = String> {
    let pieces = prop::sample::select(vec![
        "",
        "a",
        "b",
        "curve",
        "vertex",
        "surface",
        "volume",
        "map",
        "pave",
        "auto",
        "hard",
        "soft",
        "goal",
        "size",
        "->",
        "(",
        ")",
        "{",
        "}",
        ",",
        "=",
        "-",
        " ",
        "\n",
        "\n\n",
        "#",
        "# 𝔸é\n",
        "é",
        "€",
        "𝔸",
        "😀",
        "\t",
        "0",
        "1",
        "2.5",
        "1e9",
        "99999999999999999999",
        "top",
        "bottom",
        "left",
        "right",
        "plate",
        "constrain",
        "default",
    ]);
    prop::collection::vec(pieces, 0..4).prop_map(|v| v.concat())
}

fn op() -> impl Strategy<Value = Op> {
    let line = 0u32..40;
    let character = prop_oneof![0u32..12, 0u32..200];
    let position = (line, character);
    prop_oneof![
        3 => (position.clone(), position.clone(), snippet())
            .prop_map(|((l0, c0), (l1, c1), t)| Op::Ranged(l0, c0, l1, c1, t)),
        // Mostly short ranges, as typing makes them.
        3 => (position.clone(), 0u32..3, snippet())
            .prop_map(|((l, c), n, t)| Op::Ranged(l, c, l, c + n, t)),
        1 => snippet().prop_map(Op::Full),
        2 => position.clone().prop_map(|(l, c)| Op::Hover(l, c)),
        2 => position.clone().prop_map(|(l, c)| Op::Completion(l, c)),
        1 => Just(Op::Formatting),
        1 => (position, prop::sample::select(vec!["x", "new_name", "𝔸", "1a", "curve", ""]))
            .prop_map(|((l, c), n)| Op::Rename(l, c, n.to_string())),
    ]
}

#[test]
fn random_edits_never_break_the_server_and_end_in_checks_diagnostics() {
    let corpus = corpus();
    assert!(corpus.len() > 50, "{}", corpus.len());
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(24);
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    });
    let start = prop_oneof![
        3 => prop::sample::select(corpus),
        1 => prop::collection::vec(0u32..1000, 64).prop_map(|choices| {
            let mut k = 0;
            random_model::random_model(&mut |n| {
                k += 1;
                choices[k % choices.len()] % n.max(1)
            })
        }),
    ];
    runner
        .run(
            &(start, prop::collection::vec(op(), 0..25)),
            |(start, ops)| {
                session(&start, &ops);
                Ok(())
            },
        )
        .unwrap();
}

#[test]
fn the_client_arithmetic_clamps_like_the_protocol_says() {
    let t = "ab𝔸c\nxyz";
    assert_eq!(apply_ranged(t, (0, 3, 0, 4), "-"), "ab-c\nxyz");
    assert_eq!(apply_ranged(t, (0, 5, 0, 99), "!"), "ab𝔸c!\nxyz");
    assert_eq!(apply_ranged(t, (9, 0, 1, 1), "?"), "ab𝔸c\nxyz?");
    assert_eq!(apply_ranged(t, (1, 1, 0, 0), "?"), "ab𝔸c\nx?yz");
}

#[path = "../benches/models/mod.rs"]
mod models;

/// The 100k-curve mapped grid (216 × 216 cells, `benches/scale.rs`) opened in the server and
/// edited one character at a time with ranged changes (`MESHC_LSP_EDITS`, default 200: a
/// digit of a vertex coordinate replaced, or a space inserted after a name), a completion after
/// every edit: every answer arrives, and the final diagnostics equal `meshc check`'s.
///
/// Ignored in the default run: generating the 11 MB file, opening it and checking it (in the
/// server and in `meshc check`) take a while, most of all in a debug build. Run it with
/// `cargo test --release --test lsp_random -- --ignored`.
#[test]
#[ignore = "slow: a 100,000-curve file checked by the server and by `meshc check`"]
fn a_100k_curve_file_survives_single_character_edits() {
    let edits: usize = std::env::var("MESHC_LSP_EDITS")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(200);
    let start = models::mapped_grid(216, 11);
    let lines: Vec<&str> = start.lines().collect();
    // Vertex lines `vertex v3_4 (3, 4)`: edit the last digit before `)`.
    let vertices: Vec<u32> = (0..lines.len() as u32)
        .filter(|&l| lines[l as usize].starts_with("vertex"))
        .collect();
    let mut ops = Vec::new();
    let mut seed = 7u64;
    for k in 0..edits {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let line = vertices[(seed >> 33) as usize % vertices.len()];
        let text = lines[line as usize];
        let close = text.rfind(')').expect("a vertex line ends with `)`") as u32;
        if k % 2 == 0 {
            let digit = char::from(b'0' + (seed >> 20) as u8 % 10).to_string();
            ops.push(Op::Ranged(line, close - 1, line, close, digit));
        } else {
            ops.push(Op::Ranged(line, 6, line, 6, " ".to_string()));
        }
        ops.push(Op::Completion(line, 3));
    }
    session(&start, &ops);
}
