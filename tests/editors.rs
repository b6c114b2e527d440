//! The editor support in `editors/` works in the real editors' engines.
//!
//! * Neovim (0.7, Debian's): run headless with `editors/vim` on its runtimepath, it detects the
//!   filetype, highlights with `syntax/mesh.vim`, starts `meshc lsp` through `lua/meshc.lua`,
//!   receives the diagnostic of a misspelt curve at its exact range (`vim.diagnostic.get`),
//!   reads `:make`'s `meshc check --format short` through `compiler/meshc.vim`, sees the
//!   diagnostic clear when the name is fixed in the buffer, and gets a hover with the curve's
//!   assigned intervals (`tests/tools/nvim_lsp.lua`).
//! * VS Code's TextMate engine (vscode-textmate with vscode-oniguruma, from npm): every token
//!   of every example and every fixture that parses gets the scope meshc's own parser says it
//!   should (keywords, declared and used names by kind, numbers, punctuation, operators,
//!   comments; `editors/vscode/test/grammar.js`).
//! * `@vscode/vsce package` builds the extension.
//!
//! The tools: Neovim from `MESHC_TEST_NVIM` or `nvim` on PATH; Node.js from `node` on PATH and
//! the npm packages in `editors/vscode/node_modules` (`.ci/run` installs both: apt-get neovim,
//! npm ci). Without them the tests print why and skip, except under `CI=true`, where they fail.

use meshc::source::Source;
use meshc::syntax::ast::{CurveAttrKind, CurveShape, Number, Statement, SurfaceItem};
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Skip (saying why) outside CI, fail in CI.
fn missing(reason: &str) {
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("{reason}");
    }
    eprintln!("skipping: {reason}");
}

fn runs(program: &Path, arg: &str) -> bool {
    Command::new(program)
        .arg(arg)
        .output()
        .is_ok_and(|o| o.status.success())
}

fn nvim() -> Option<PathBuf> {
    let program = std::env::var_os("MESHC_TEST_NVIM").map_or(PathBuf::from("nvim"), PathBuf::from);
    if runs(&program, "--version") {
        return Some(program);
    }
    missing(
        "no Neovim: install it (`apt-get install neovim`; `.ci/run` does) or set MESHC_TEST_NVIM",
    );
    None
}

/// `node`, if it runs and `editors/vscode/node_modules` has `package`.
fn node_with(package: &str) -> Option<PathBuf> {
    let node = PathBuf::from("node");
    let modules = root().join("editors/vscode/node_modules").join(package);
    if runs(&node, "--version") && modules.exists() {
        return Some(node);
    }
    missing(&format!(
        "no Node.js with {package}: run `npm ci` in editors/vscode (`.ci/run` does)"
    ));
    None
}

/// Run a command, killing it after `limit`.
fn run_with_limit(mut command: Command, limit: Duration) -> std::process::Output {
    let mut child = command
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("start");
    let start = Instant::now();
    while child.try_wait().expect("wait").is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    child.wait_with_output().expect("output")
}

#[test]
fn neovim_receives_diagnostics_and_hover_from_meshc_lsp() {
    let Some(nvim) = nvim() else { return };
    let dir = tempfile::tempdir().expect("temporary directory");
    let plate = std::fs::read_to_string(root().join("examples/plate.mesh")).expect("example");
    let broken = plate.replace("loop bottom right top left", "loop bottom rigth top left");
    assert_ne!(broken, plate);
    let file = dir.path().join("plate.mesh");
    std::fs::write(&file, &broken).unwrap();
    let result = dir.path().join("result.json");
    let meshc = PathBuf::from(env!("CARGO_BIN_EXE_meshc"));
    let path = format!(
        "{}:{}",
        meshc.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut command = Command::new(&nvim);
    command
        .args(["--headless", "-u", "NONE", "-i", "NONE", "-n", "--cmd"])
        .arg(format!("set rtp^={}", root().join("editors/vim").display()))
        .arg("-c")
        .arg(format!(
            "luafile {}",
            root().join("tests/tools/nvim_lsp.lua").display()
        ))
        .current_dir(dir.path())
        .env("PATH", path)
        .env("MESHC_BIN", &meshc)
        .env("MESHC_NVIM_FILE", &file)
        .env("MESHC_NVIM_OUT", &result);
    let output = run_with_limit(command, Duration::from_secs(120));
    let text = std::fs::read_to_string(&result).unwrap_or_else(|_| {
        panic!(
            "Neovim wrote no result: {}\n{}",
            String::from_utf8_lossy(&output.stdout),
            String::from_utf8_lossy(&output.stderr)
        )
    });
    let got: Value = serde_json::from_str(&text).expect("JSON from Neovim");
    assert!(got.get("error").is_none(), "{got}");
    assert_eq!(got["filetype"], "mesh");
    assert_eq!(got["commentstring"], "# %s");
    let syntax: Vec<&str> = got["syntax"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    assert_eq!(syntax[0], "meshComment", "{syntax:?}");
    assert_eq!(syntax[2], "meshKeyword", "`default`: {syntax:?}");
    assert_eq!(syntax[4], "meshStatement", "`vertex`: {syntax:?}");
    assert_eq!(syntax[14], "meshStatement", "`surface`: {syntax:?}");
    assert_eq!(syntax[15], "meshKeyword", "`loop`: {syntax:?}");

    assert_eq!(
        got["declared"], "meshDeclared",
        "the name in `vertex a (0, 0)`"
    );
    assert_eq!(got["received"], true, "{got}");
    assert_eq!(
        got["diagnostics"],
        json!([{"lnum": 15, "col": 16, "end_lnum": 15, "end_col": 21, "severity": 1,
                "source": "meshc",
                "message": "unknown curve `rigth`\ndid you mean `right`?\nhelp: define it with `curve rigth FROM -> TO`"}]),
    );
    assert_eq!(
        got["quickfix"],
        json!([{"lnum": 16, "col": 17, "type": "e", "text": "unknown curve `rigth`", "valid": 1}])
    );
    assert_eq!(got["cleared"], true, "{got}");
    let hover = got["hover"]
        .as_str()
        .unwrap_or_else(|| panic!("no hover: {got}"));
    assert!(
        hover.starts_with("**curve `right`**: soft, goal 4\n"),
        "{hover}"
    );
    assert!(hover.contains("- intervals: **4**\n"), "{hover}");
    assert!(
        hover.contains("- surfaces: `plate` side 2 of 4 (map)\n"),
        "{hover}"
    );
}

/// Where each token of a file should be, by meshc's parser: (line, UTF-16 start, UTF-16 end,
/// scope), or `None` if the file does not parse.
fn expected_scopes(text: &str) -> Option<Vec<(usize, usize, usize, &'static str)>> {
    let source = Source::new("x", text);
    let ast = meshc::syntax::parse(&source).ok()?;
    let mut known: BTreeMap<usize, (usize, &'static str)> = BTreeMap::new();
    let mut name = |span: meshc::source::Span, scope: &'static str| {
        known.insert(span.start(), (span.end(), scope));
    };
    let numeric = "constant.numeric.mesh";
    let mut numbers: Vec<&Number> = Vec::new();
    for s in &ast.statements {
        match s {
            Statement::DefaultSize { size, .. } => numbers.push(size),
            Statement::Vertex(v) => {
                name(v.name.span, "entity.name.vertex.mesh");
                numbers.extend(&v.position.coords);
            }
            Statement::Curve(c) => {
                name(c.name.span, "entity.name.curve.mesh");
                if let Some((a, b)) = &c.ends {
                    name(a.span, "variable.other.vertex.mesh");
                    name(b.span, "variable.other.vertex.mesh");
                }
                match &c.shape {
                    CurveShape::Arc(round) | CurveShape::Circle(round) => {
                        numbers.extend(&round.center.coords);
                        if let Some(n) = &round.normal {
                            numbers.extend(&n.coords);
                        }
                    }
                    CurveShape::Via(via) => {
                        numbers.extend(via.points.iter().flat_map(|p| &p.coords));
                    }
                    CurveShape::Line => {}
                }
                for a in &c.attrs {
                    match &a.kind {
                        CurveAttrKind::Soft(n)
                        | CurveAttrKind::Hard(n)
                        | CurveAttrKind::Size(n)
                        | CurveAttrKind::Min(n)
                        | CurveAttrKind::Max(n) => numbers.push(n),
                        CurveAttrKind::Even => {}
                    }
                }
            }
            Statement::Surface(f) => {
                name(f.name.span, "entity.name.surface.mesh");
                for item in &f.items {
                    match item {
                        SurfaceItem::Loop { curves, .. } | SurfaceItem::Hole { curves, .. } => {
                            for r in curves {
                                name(r.name.span, "variable.other.curve.mesh");
                            }
                        }
                        SurfaceItem::Corners { vertices, .. } => {
                            for v in vertices {
                                name(v.span, "variable.other.vertex.mesh");
                            }
                        }
                        SurfaceItem::Angle {
                            vertex, degrees, ..
                        } => {
                            name(vertex.span, "variable.other.vertex.mesh");
                            numbers.push(degrees);
                        }
                    }
                }
            }
            Statement::Volume(v) => {
                name(v.name.span, "entity.name.volume.mesh");
                for s in &v.surfaces {
                    name(s.span, "variable.other.surface.mesh");
                }
            }
            Statement::Constrain(c) => {
                for t in c.lhs.iter().chain(&c.rhs) {
                    if let Some(curve) = &t.curve {
                        name(curve.span, "variable.other.curve.mesh");
                    }
                }
            }
            Statement::DefaultScheme { .. } => {}
        }
    }
    for n in numbers {
        name(n.span, numeric);
    }
    let constrains: Vec<meshc::source::Span> = ast
        .statements
        .iter()
        .filter(|s| matches!(s, Statement::Constrain(_)))
        .map(Statement::span)
        .collect();
    let in_constrain = |at: usize| constrains.iter().any(|s| s.start() <= at && at < s.end());
    let bytes = text.as_bytes();
    let mut tokens = Vec::new();
    let mut pos = if text.starts_with('\u{feff}') { 3 } else { 0 };
    while pos < bytes.len() {
        let c = bytes[pos];
        let rest = &text[pos..];
        let (len, scope): (usize, &'static str) = if let Some(&(end, scope)) = known.get(&pos) {
            (end - pos, scope)
        } else if c == b'#' {
            let line = &rest[..rest.find('\n').unwrap_or(rest.len())];
            (line.trim_end().len(), "comment.line.number-sign.mesh")
        } else if c.is_ascii_whitespace() {
            pos += 1;
            continue;
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let len = rest
                .find(|ch: char| !(ch.is_ascii_alphanumeric() || ch == '_'))
                .unwrap_or(rest.len());
            let word = &rest[..len];
            assert!(
                meshc::syntax::is_keyword(word),
                "`{word}` at {pos} is neither a name nor a keyword"
            );
            let scope = match word {
                "vertex" | "curve" | "surface" | "volume" => "storage.type.mesh",
                "map" | "submap" | "triangle" | "pave" | "auto" => "support.constant.scheme.mesh",
                _ => "keyword.other.mesh",
            };
            (len, scope)
        } else if c.is_ascii_digit() && in_constrain(pos) {
            let len = rest
                .find(|ch: char| !(ch.is_ascii_digit() || ch == '.'))
                .unwrap_or(rest.len());
            (len, numeric)
        } else if rest.starts_with("->") {
            (2, "keyword.operator.arrow.mesh")
        } else if rest.starts_with("<=") || rest.starts_with(">=") {
            (2, "keyword.operator.comparison.mesh")
        } else {
            let scope = match c {
                b'=' => "keyword.operator.comparison.mesh",
                b'+' => "keyword.operator.arithmetic.mesh",
                b'-' if in_constrain(pos) => "keyword.operator.arithmetic.mesh",
                b'-' => "keyword.operator.reverse.mesh",
                b'(' => "punctuation.section.parens.begin.mesh",
                b')' => "punctuation.section.parens.end.mesh",
                b',' => "punctuation.separator.comma.mesh",
                b'{' => "punctuation.section.block.begin.mesh",
                b'}' => "punctuation.section.block.end.mesh",
                _ => panic!("unexpected `{}` at {pos}", c as char),
            };
            (1, scope)
        };
        let start = source.line_col(pos);
        let end = source.line_col(pos + len);
        assert_eq!(start.line, end.line, "a token spans lines at {pos}");
        tokens.push((
            start.line - 1,
            start.column_utf16 - 1,
            end.column_utf16 - 1,
            scope,
        ));
        pos += len;
    }
    Some(tokens)
}

fn corpus() -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut dirs = vec![root().join("examples"), root().join("tests/cases")];
    while let Some(dir) = dirs.pop() {
        for e in std::fs::read_dir(dir).expect("directory") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "mesh") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

#[test]
fn the_textmate_grammar_scopes_every_token_like_meshc_parses_it() {
    let Some(node) = node_with("vscode-textmate") else {
        return;
    };
    let mut docs = Vec::new();
    let mut examples = 0;
    let mut count = 0;
    for path in corpus() {
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        let Some(tokens) = expected_scopes(&text) else {
            assert!(
                !path.starts_with(root().join("examples")),
                "{} must parse",
                path.display()
            );
            continue;
        };
        if path.starts_with(root().join("examples")) {
            examples += 1;
        }
        count += tokens.len();
        // The grammar sees the text after a byte-order mark, as the editor shows it.
        let shown = text.strip_prefix('\u{feff}').unwrap_or(&text);
        docs.push(json!({
            "file": path.strip_prefix(root()).unwrap().display().to_string(),
            "text": shown,
            "tokens": tokens.iter().map(|(l, s, e, scope)| json!({"line": l, "start": s, "end": e, "scope": scope})).collect::<Vec<_>>(),
        }));
    }
    // Every example was scoped (none failed to parse or was skipped).
    let on_disk = std::fs::read_dir(root().join("examples"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .is_ok_and(|e| e.path().extension().is_some_and(|x| x == "mesh"))
        })
        .count();
    assert!(on_disk >= 10, "{on_disk} examples");
    assert_eq!(examples, on_disk);
    let dir = tempfile::tempdir().unwrap();
    let expected = dir.path().join("expected.json");
    std::fs::write(&expected, serde_json::to_string(&docs).unwrap()).unwrap();
    let mut command = Command::new(node);
    command
        .arg(root().join("editors/vscode/test/grammar.js"))
        .arg(&expected)
        .current_dir(root().join("editors/vscode"));
    let out = run_with_limit(command, Duration::from_secs(120));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains(&format!(
            "checked {count} tokens in {} files: 0 wrong",
            docs.len()
        )),
        "{stdout}"
    );
    assert!(count > 5000, "{count}");
}

#[test]
fn the_vscode_extension_packages() {
    let Some(node) = node_with("@vscode/vsce") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let vsix = dir.path().join("meshc.vsix");
    let mut command = Command::new(node);
    command
        .arg(root().join("editors/vscode/node_modules/@vscode/vsce/vsce"))
        .args(["package", "--out"])
        .arg(&vsix)
        .current_dir(root().join("editors/vscode"));
    let out = run_with_limit(command, Duration::from_secs(300));
    assert!(
        out.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let size = std::fs::metadata(&vsix).expect("the .vsix").len();
    assert!(size > 10_000, "{size} bytes");
}
