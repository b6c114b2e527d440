//! `meshc lsp` driven over stdio the way an editor drives it: the `meshc` binary is started,
//! spoken to in framed JSON-RPC, and every answer is checked for exact values and ranges.
//!
//! One session: initialize; open a file with a misspelt curve (one diagnostic, at the name);
//! change it to fix the name (diagnostics cleared); hover a curve, a surface and a vertex;
//! inlay hints; definition; references; rename (and its refusals); document symbols;
//! completion; a half-typed file (syntax diagnostics, the server survives); an infeasible
//! change whose quick fix is applied (diagnostics cleared again); formatting (the same text as
//! `meshc fmt`, the edit's range ending after a non-ASCII comment in UTF-16 units); save
//! (checked again, from the text it carries); shutdown and exit with status 0. Two more
//! sessions: a stale analysis is dropped; `exit` without `shutdown` is status 1.

use serde_json::{json, Value};
use std::io::Write;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

const URI: &str = "file:///tmp/plate.mesh";

#[path = "support/lsp_client.rs"]
mod lsp_client;
use lsp_client::{Client, WAIT};

/// What the editor session needs on top of the shared client.
trait Session {
    fn diagnostics(&mut self, version: i64) -> Vec<Value>;
    fn change(&mut self, version: i64, text: &str);
}

impl Session for Client {
    /// The diagnostics of `version` once the whole pipeline has run on it: the last of the
    /// (one or two) publications for that version, taken when hover, which waits for the
    /// pipeline, has answered.
    fn diagnostics(&mut self, version: i64) -> Vec<Value> {
        // A hover is answered only after the analysis of the current version has finished
        // (or it failed at parse or resolve), and that analysis publishes first.
        self.request(
            "textDocument/hover",
            json!({"textDocument": {"uri": URI}, "position": {"line": 0, "character": 0}}),
        );
        self.published
            .iter()
            .rev()
            .find(|(v, _)| *v == Some(version))
            .map(|(_, d)| d.clone())
            .unwrap_or_else(|| panic!("no diagnostics published for version {version}"))
    }

    fn change(&mut self, version: i64, text: &str) {
        self.notify(
            "textDocument/didChange",
            json!({"textDocument": {"uri": URI, "version": version},
                   "contentChanges": [{"text": text}]}),
        );
    }
}

fn at(line: u32, character: u32) -> Value {
    json!({"textDocument": {"uri": URI}, "position": {"line": line, "character": character}})
}

fn range(l0: u32, c0: u32, l1: u32, c1: u32) -> Value {
    json!({"start": {"line": l0, "character": c0}, "end": {"line": l1, "character": c1}})
}

/// A byte offset of an LSP position, counting UTF-16 units as the protocol does (the test's
/// own conversion, independent of the server's).
fn offset(text: &str, p: &Value) -> usize {
    let line = p["line"].as_u64().unwrap() as usize;
    let character = p["character"].as_u64().unwrap() as usize;
    let start: usize = text.split_inclusive('\n').take(line).map(str::len).sum();
    let mut units = 0;
    for (i, c) in text[start..].char_indices() {
        if units >= character || c == '\n' {
            return start + i;
        }
        units += c.len_utf16();
    }
    text.len()
}

/// The text with LSP text edits applied (last first).
fn apply(text: &str, edits: &[Value]) -> String {
    let mut spans: Vec<(usize, usize, String)> = edits
        .iter()
        .map(|e| {
            (
                offset(text, &e["range"]["start"]),
                offset(text, &e["range"]["end"]),
                e["newText"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    spans.sort_by_key(|s| std::cmp::Reverse(s.0));
    let mut out = text.to_string();
    for (a, b, new) in spans {
        out.replace_range(a..b, &new);
    }
    out
}

const MISSPELT: &str = "# Plaque d’essai — 𝔸
default size 1

vertex a (0, 0)
vertex b (10,0)
vertex c (10, 4)
vertex d (0, 4)

curve bottom a -> b
curve right  b -> c
curve top    c -> d   # côté 𝔸
curve left   d -> a hard 4

surface plate map {
    loop bottom rigth top left
}
# fin — 𝔸";

fn hover_text(client: &mut Client, line: u32, character: u32) -> String {
    let h = client.request("textDocument/hover", at(line, character));
    assert_eq!(h["contents"]["kind"], "markdown", "{h}");
    h["contents"]["value"].as_str().unwrap().to_string()
}

#[test]
fn an_editor_session_over_stdio() {
    let mut client = Client::start(URI, Stdio::inherit());
    let init = client.request(
        "initialize",
        json!({"processId": null, "rootUri": null, "capabilities": {}}),
    );
    let caps = &init["capabilities"];
    for cap in [
        "hoverProvider",
        "definitionProvider",
        "referencesProvider",
        "renameProvider",
        "documentSymbolProvider",
        "completionProvider",
        "inlayHintProvider",
        "codeActionProvider",
        "documentFormattingProvider",
    ] {
        assert!(!caps[cap].is_null(), "{cap} missing from {caps}");
    }
    client.notify("initialized", json!({}));

    // Open: one error, exactly at `rigth` (line 15, columns 16..21).
    client.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": URI, "languageId": "mesh", "version": 1, "text": MISSPELT}}),
    );
    let diags = client.diagnostics(1);
    assert_eq!(diags.len(), 1, "{diags:?}");
    let d = &diags[0];
    assert_eq!(d["range"], range(14, 16, 14, 21));
    assert_eq!(d["severity"], 1);
    assert_eq!(d["code"], "E0202");
    assert_eq!(d["source"], "meshc");
    let message = d["message"].as_str().unwrap();
    assert!(
        message.starts_with("unknown curve `rigth`\ndid you mean `right`?"),
        "{message}"
    );
    assert_eq!(
        d["relatedInformation"][0]["location"]["range"],
        range(9, 6, 9, 11)
    );

    // Fix it: the diagnostics are cleared.
    let fixed = MISSPELT.replace("rigth", "right");
    client.change(2, &fixed);
    assert_eq!(client.diagnostics(2), Vec::<Value>::new());

    // Hover: a curve (in the loop), the surface, a vertex.
    let curve = hover_text(&mut client, 14, 18);
    assert!(
        curve.starts_with("**curve `right`**: soft, goal 4\n"),
        "{curve}"
    );
    assert!(curve.contains("- bounds: min 1, no max\n"), "{curve}");
    assert!(curve.contains("- intervals: **4**\n"), "{curve}");
    assert!(
        curve.contains("- surfaces: `plate` side 2 of 4 (map)\n"),
        "{curve}"
    );
    let surface = hover_text(&mut client, 13, 9);
    assert!(
        surface.starts_with("**surface `plate`**: map (exhaustive)\n"),
        "{surface}"
    );
    assert!(surface.contains("- corners: a b c d\n"), "{surface}");
    assert!(surface.contains("- side sums: 10 4 10 4\n"), "{surface}");
    assert!(surface.contains("- quality "), "{surface}");
    let vertex = hover_text(&mut client, 3, 7);
    assert!(
        vertex.starts_with("**vertex `a`** at (0, 0, 0)\n"),
        "{vertex}"
    );
    assert!(
        vertex.contains("- in `plate`: angle 90°, a corner\n"),
        "{vertex}"
    );
    let nothing = client.request("textDocument/hover", at(1, 3));
    assert!(nothing.is_null(), "no hover on a keyword: {nothing}");

    // Inlay hints: counts after each curve, corners after the scheme.
    let hints = client.request(
        "textDocument/inlayHint",
        json!({"textDocument": {"uri": URI}, "range": range(0, 0, 17, 0)}),
    );
    let hints: Vec<(u64, u64, String)> = hints
        .as_array()
        .unwrap()
        .iter()
        .map(|h| {
            (
                h["position"]["line"].as_u64().unwrap(),
                h["position"]["character"].as_u64().unwrap(),
                h["label"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    let expected: Vec<(u64, u64, String)> = vec![
        (8, 19, "10 intervals".into()),
        (9, 19, "4 intervals".into()),
        (10, 19, "10 intervals".into()),
        (11, 26, "4 intervals".into()),
        (13, 17, "corners a b c d".into()),
    ];
    assert_eq!(hints, expected);

    // Definition and references of `right`, from its use in the loop.
    let def = client.request("textDocument/definition", at(14, 18));
    assert_eq!(def["uri"], URI);
    assert_eq!(def["range"], range(9, 6, 9, 11));
    let refs = client.request(
        "textDocument/references",
        json!({"textDocument": {"uri": URI}, "position": {"line": 14, "character": 18},
               "context": {"includeDeclaration": true}}),
    );
    let ranges: Vec<&Value> = refs
        .as_array()
        .unwrap()
        .iter()
        .map(|r| &r["range"])
        .collect();
    assert_eq!(ranges, [&range(9, 6, 9, 11), &range(14, 16, 14, 21)]);
    // A vertex's references: its declaration, its two curves and nothing else.
    let refs = client.request(
        "textDocument/references",
        json!({"textDocument": {"uri": URI}, "position": {"line": 5, "character": 7},
               "context": {"includeDeclaration": false}}),
    );
    let ranges: Vec<&Value> = refs
        .as_array()
        .unwrap()
        .iter()
        .map(|r| &r["range"])
        .collect();
    assert_eq!(ranges, [&range(9, 18, 9, 19), &range(10, 13, 10, 14)]);

    // Rename: every use; refused for a keyword, a clash and a non-name.
    let prepared = client.request("textDocument/prepareRename", at(9, 8));
    assert_eq!(prepared, range(9, 6, 9, 11));
    let rename = |client: &mut Client, name: &str| {
        client.call(
            "textDocument/rename",
            json!({"textDocument": {"uri": URI}, "position": {"line": 9, "character": 8},
                   "newName": name}),
        )
    };
    let edit = rename(&mut client, "east").unwrap();
    let edits = edit["changes"][URI].as_array().unwrap().clone();
    assert_eq!(edits.len(), 2);
    let renamed = apply(&fixed, &edits);
    assert_eq!(renamed, fixed.replace("right", "east"));
    for (name, why) in [
        ("loop", "`loop` is a keyword"),
        ("top", "a curve named `top` exists already"),
        ("2nd", "`2nd` is not a name"),
    ] {
        let err = rename(&mut client, name).unwrap_err();
        assert!(
            err["message"].as_str().unwrap().starts_with(why),
            "{name}: {err}"
        );
    }

    // Document symbols: every declaration, in order, with its name's range.
    let symbols = client.request(
        "textDocument/documentSymbol",
        json!({"textDocument": {"uri": URI}}),
    );
    let names: Vec<&str> = symbols
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        ["a", "b", "c", "d", "bottom", "right", "top", "left", "plate"]
    );
    assert_eq!(symbols[8]["selectionRange"], range(13, 8, 13, 13));
    assert_eq!(symbols[8]["range"], range(13, 0, 15, 1));

    // Completion: curve names in a loop, vertex names after `->`.
    let labels = |v: Value| -> Vec<String> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|i| i["label"].as_str().unwrap().to_string())
            .collect()
    };
    let in_loop = labels(client.request("textDocument/completion", at(14, 16)));
    assert_eq!(in_loop, ["bottom", "right", "top", "left"]);
    let after_arrow = labels(client.request("textDocument/completion", at(9, 18)));
    assert_eq!(after_arrow, ["a", "b", "c", "d"]);

    // A half-typed file: syntax diagnostics, names still known, the server still answers.
    let half = format!("{fixed}\ncurve diag a ->");
    client.change(3, &half);
    let diags = client.diagnostics(3);
    assert_eq!(diags.len(), 1, "{diags:?}");
    assert_eq!(diags[0]["code"], "E0101");
    let def = client.request("textDocument/definition", at(14, 18));
    assert_eq!(def["range"], range(9, 6, 9, 11));
    let completion = labels(client.request(
        "textDocument/completion",
        at(17, "curve diag a ->".len() as u32),
    ));
    assert_eq!(completion, ["a", "b", "c", "d"]);

    // Infeasible: `right` hard 3 against `left` hard 4. A quick fix is applied.
    let infeasible = fixed.replace("curve right  b -> c", "curve right  b -> c hard 3");
    client.change(4, &infeasible);
    let diags = client.diagnostics(4);
    assert_eq!(diags.len(), 1, "{diags:?}");
    let d = diags[0].clone();
    assert_eq!(d["code"], "E0403", "{d}");
    let actions = client.request(
        "textDocument/codeAction",
        json!({"textDocument": {"uri": URI}, "range": d["range"],
               "context": {"diagnostics": [d]}}),
    );
    let actions = actions.as_array().unwrap();
    assert!(!actions.is_empty());
    let first = &actions[0];
    assert_eq!(first["kind"], "quickfix");
    assert_eq!(first["isPreferred"], true);
    assert_eq!(first["diagnostics"][0]["code"], "E0403");
    let title = first["title"].as_str().unwrap();
    let help = d["message"].as_str().unwrap();
    assert!(
        help.contains(&format!("help: {title}")),
        "{title} not in {help}"
    );
    let edits = first["edit"]["changes"][URI].as_array().unwrap().clone();
    let repaired = apply(&infeasible, &edits);
    assert_ne!(repaired, infeasible);
    client.change(5, &repaired);
    assert_eq!(
        client.diagnostics(5),
        Vec::<Value>::new(),
        "after `{title}`"
    );

    // Formatting: the text `meshc fmt` prints, as one edit ending after the last comment
    // (`# fin — 𝔸`: 10 UTF-16 units, 14 bytes).
    client.change(6, &fixed);
    client.diagnostics(6);
    let edits = client.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": URI}, "options": {"tabSize": 4, "insertSpaces": true}}),
    );
    let edits = edits.as_array().unwrap().clone();
    assert_eq!(edits.len(), 1);
    assert_eq!(edits[0]["range"], range(0, 0, 16, 10));
    let formatted = apply(&fixed, &edits);
    let mut fmt = Command::new(env!("CARGO_BIN_EXE_meshc"))
        .args(["fmt", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    fmt.stdin
        .take()
        .unwrap()
        .write_all(fixed.as_bytes())
        .unwrap();
    let out = fmt.wait_with_output().unwrap();
    assert_eq!(formatted, String::from_utf8(out.stdout).unwrap());
    assert!(formatted.contains("vertex b (10, 0)\n"));
    client.change(7, &formatted);
    let again = client.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": URI}, "options": {"tabSize": 4, "insertSpaces": true}}),
    );
    assert_eq!(again, json!([]), "formatted text needs no edit");

    // Save: the file is checked again (its text from the notification).
    client.diagnostics(7);
    let before = client.published.len();
    client.notify(
        "textDocument/didSave",
        json!({"textDocument": {"uri": URI}, "text": formatted.replace("hard 4", "hard 0")}),
    );
    let diags = client.diagnostics(7);
    assert!(client.published.len() > before, "saving publishes again");
    assert_eq!(diags.len(), 1, "{diags:?}");
    assert_eq!(diags[0]["code"], "E0105", "{diags:?}");
    // Saving again, the text as it is: the same diagnostics, published again.
    let before = client.published.len();
    client.notify(
        "textDocument/didSave",
        json!({"textDocument": {"uri": URI}}),
    );
    assert_eq!(client.diagnostics(7), diags);
    assert!(client.published.len() > before, "saving publishes again");

    // Every publication carried the version it was computed for, in order.
    let versions: Vec<i64> = client.published.iter().filter_map(|(v, _)| *v).collect();
    assert!(versions.windows(2).all(|w| w[0] <= w[1]), "{versions:?}");

    // Shutdown, exit, status 0.
    assert_eq!(client.request("shutdown", Value::Null), Value::Null);
    client.notify("exit", Value::Null);
    let status = wait(&mut client.child);
    assert_eq!(status.code(), Some(0));
}

/// An n × n grid of mapped squares: enough work for the corner and interval stages that its
/// analysis is still running when the next change arrives.
fn grid(n: usize) -> String {
    let mut t = String::from("default size 1\n");
    for i in 0..=n {
        for j in 0..=n {
            t += &format!("vertex v{i}_{j} ({i}, {j})\n");
        }
    }
    for i in 0..=n {
        for j in 0..=n {
            if i < n {
                t += &format!("curve h{i}_{j} v{i}_{j} -> v{}_{j}\n", i + 1);
            }
            if j < n {
                t += &format!("curve w{i}_{j} v{i}_{j} -> v{i}_{}\n", j + 1);
            }
        }
    }
    for i in 0..n {
        for j in 0..n {
            t += &format!(
                "surface s{i}_{j} map {{ loop h{i}_{j} w{}_{j} -h{i}_{} -w{i}_{j} }}\n",
                i + 1,
                j + 1
            );
        }
    }
    t
}

#[test]
fn results_for_a_version_the_editor_has_left_are_dropped() {
    let mut client = Client::start(URI, Stdio::inherit());
    client.request(
        "initialize",
        json!({"processId": null, "rootUri": null, "capabilities": {}}),
    );
    client.notify("initialized", json!({}));
    let fixed = MISSPELT.replace("rigth", "right");
    // Infeasible once corners are picked: `s0_0`'s opposite sides are hard-set to 2 and 3.
    let big = grid(24)
        .replace(
            "curve h0_0 v0_0 -> v1_0\n",
            "curve h0_0 v0_0 -> v1_0 hard 2\n",
        )
        .replace(
            "curve h0_1 v0_1 -> v1_1\n",
            "curve h0_1 v0_1 -> v1_1 hard 3\n",
        );
    assert_ne!(big, grid(24));
    client.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": URI, "languageId": "mesh", "version": 1, "text": big}}),
    );
    client.change(2, &fixed.replace("hard 4", "hard 5"));
    client.change(3, &fixed);
    assert_eq!(client.diagnostics(3), Vec::<Value>::new());
    let versions: Vec<i64> = client.published.iter().filter_map(|(v, _)| *v).collect();
    assert!(versions.windows(2).all(|w| w[0] <= w[1]), "{versions:?}");
    assert_eq!(
        versions.iter().filter(|v| **v == 1).count(),
        1,
        "version 1: its syntax only, its whole analysis cancelled or dropped: {versions:?}"
    );
    assert_eq!(versions.last(), Some(&3));
    assert!(client.published.last().unwrap().1.is_empty());
    let curve = hover_text(&mut client, 14, 18);
    assert!(
        curve.contains("- intervals: **4**\n"),
        "version 3's own analysis: {curve}"
    );
    // The grid's own analysis when it is current again: its error, and hover on its names.
    client.change(4, &big);
    let diags = client.diagnostics(4);
    assert_eq!(diags.len(), 1, "{diags:?}");
    assert_eq!(diags[0]["code"], "E0403");
    let hover = hover_text(&mut client, 1, 8);
    assert!(
        hover.starts_with("**vertex `v0_0`** at (0, 0, 0)\n"),
        "{hover}"
    );
    assert!(
        hover.contains("- in `s0_0`: angle 90°, corner: not available"),
        "{hover}"
    );
    assert_eq!(client.request("shutdown", Value::Null), Value::Null);
    client.notify("exit", Value::Null);
    assert_eq!(wait(&mut client.child).code(), Some(0));
}

#[test]
fn exit_without_shutdown_is_status_1() {
    let mut client = Client::start(URI, Stdio::inherit());
    client.request(
        "initialize",
        json!({"processId": null, "rootUri": null, "capabilities": {}}),
    );
    client.notify("initialized", json!({}));
    client.notify("exit", Value::Null);
    assert_eq!(wait(&mut client.child).code(), Some(1));
}

fn wait(child: &mut Child) -> std::process::ExitStatus {
    let start = std::time::Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("wait") {
            return status;
        }
        assert!(start.elapsed() < WAIT, "meshc lsp did not exit");
        std::thread::sleep(Duration::from_millis(20));
    }
}
