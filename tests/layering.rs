//! The house rules of `ARCHITECTURE.md`, checked on the source: every file is where its module
//! path says (no `#[path]`), no two files import each other (no cycle through `use` lines), and
//! no stage imports from a stage above it.
//!
//! The graph has one node per file (`src/a/b.rs` and `src/a/b/mod.rs` are `crate::a::b`) and
//! an edge for every top-level `use crate::…`, `use super::…` or `use self::…` item, to the file
//! of the longest module prefix of the imported path. A `pub use` of a module's own descendant
//! (a folder's `mod.rs` re-exporting its files) is the module's front door, not a dependency,
//! so it makes no edge; nor do the `use` lines of inline modules (unit tests), which are
//! indented. Paths written inline in code (`crate::a::b::f(..)`, `super::x::T`) make edges
//! too, up to the file's inline test module (comments and doc links do not). Files that are
//! unit tests (`#[cfg(test)] mod tests;`) make no edges, like inline test modules.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The top-level modules from the bottom of the pipeline to the top. A module may import only
/// from modules at its rank or below.
const STAGES: &[(&str, u32)] = &[
    ("source", 0),
    ("limits", 0),
    ("name", 0),
    ("codes", 1),
    ("diagnostic", 2),
    ("syntax", 3),
    ("model", 4),
    ("corners", 5),
    ("intervals", 6),
    ("solution", 7),
    ("emit", 8),
    ("pipeline", 9),
    // lib.rs: only declarations and the re-exports of the pipeline.
    ("crate", 9),
    ("lsp", 10),
    ("cli", 11),
];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("src/ readable") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// `crate::a::b` for `src/a/b.rs` or `src/a/b/mod.rs`; `crate` for `src/lib.rs`.
fn module_of(src: &Path, file: &Path) -> String {
    let rel = file
        .strip_prefix(src)
        .expect("under src/")
        .with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib")) {
        parts.pop();
    }
    std::iter::once("crate".to_string())
        .chain(parts)
        .collect::<Vec<_>>()
        .join("::")
}

/// The paths a use tree names: `a::{b, c::{d, e as f}}` is `a::b`, `a::c::d`, `a::c::e`.
fn expand(tree: &str) -> Vec<String> {
    let tree = tree.trim();
    let Some(open) = tree.find('{') else {
        let path = tree.split(" as ").next().unwrap_or(tree);
        return vec![path.replace(' ', "")];
    };
    let (prefix, inner) = (
        &tree[..open],
        &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())],
    );
    let mut items = Vec::new();
    let (mut depth, mut current) = (0, String::new());
    for c in inner.chars() {
        match c {
            ',' if depth == 0 => items.push(std::mem::take(&mut current)),
            '{' => {
                depth += 1;
                current.push(c);
            }
            '}' => {
                depth -= 1;
                current.push(c);
            }
            _ => current.push(c),
        }
    }
    items.push(current);
    items
        .iter()
        .filter(|item| !item.trim().is_empty())
        .flat_map(|item| expand(item))
        .map(|path| format!("{}{path}", prefix.replace(' ', "")))
        .collect()
}

/// Every top-level `use` item of `text`: whether it is `pub` (of any kind) and its tree.
fn use_items(text: &str) -> Vec<(bool, String)> {
    let mut items = Vec::new();
    let mut lines = text.lines();
    while let Some(line) = lines.next() {
        let (public, rest) = match line.strip_prefix("use ") {
            Some(rest) => (false, rest),
            None => {
                let Some(after_pub) = line.strip_prefix("pub") else {
                    continue;
                };
                let after_vis = match after_pub.strip_prefix('(') {
                    Some(inner) => inner.split_once(')').map_or("", |(_, r)| r),
                    None => after_pub,
                };
                match after_vis.strip_prefix(" use ") {
                    Some(rest) => (true, rest),
                    None => continue,
                }
            }
        };
        let mut tree = rest.to_string();
        while !tree.contains(';') {
            let Some(more) = lines.next() else { break };
            tree.push(' ');
            tree.push_str(more);
        }
        let tree = tree.split(';').next().unwrap_or("");
        items.push((
            public,
            tree.split_whitespace().collect::<Vec<_>>().join(" "),
        ));
    }
    items
}

/// Every `crate::…`, `super::…` or `self::…` path written inline in the code of `text` (not in
/// comments), up to its inline test module: the paths `use` lines do not show.
fn inline_paths(text: &str) -> Vec<String> {
    let mut paths = Vec::new();
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        // An inline test module ends the code (a test file's `mod tests;` does not).
        if line.starts_with("#[cfg(test)]") && lines.peek().is_some_and(|l| l.ends_with('{')) {
            break;
        }
        let code = line.split("//").next().unwrap_or("");
        if code.trim_start().starts_with("use ") || code.contains(" use ") {
            continue; // the `use` items, read whole by `use_items`
        }
        for root in ["crate::", "super::", "self::"] {
            let mut from = 0;
            while let Some(at) = code[from..].find(root) {
                let start = from + at;
                from = start + root.len();
                let before = code[..start].chars().next_back();
                if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
                    continue; // part of a longer path or name
                }
                let path: String = code[start..]
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
                    .collect();
                paths.push(path.trim_end_matches(':').to_string());
            }
        }
    }
    paths
}

/// The files that are unit tests: declared `mod name;` right under `#[cfg(test)]`.
fn test_modules(src: &Path, files: &[PathBuf]) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for file in files {
        let module = module_of(src, file);
        let text = std::fs::read_to_string(file).expect("source readable");
        let mut lines = text.lines().peekable();
        while let Some(line) = lines.next() {
            if line.trim() != "#[cfg(test)]" {
                continue;
            }
            let Some(next) = lines.peek() else { break };
            let declared = next.trim().trim_start_matches("pub(crate) ");
            if let Some(name) = declared
                .strip_prefix("mod ")
                .and_then(|r| r.strip_suffix(';'))
            {
                out.insert(format!("{module}::{name}"));
            }
        }
    }
    out
}

struct Graph {
    modules: BTreeSet<String>,
    edges: BTreeMap<String, BTreeSet<String>>,
}

fn graph() -> Graph {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.retain(|f| !f.ends_with("main.rs"));
    let modules: BTreeSet<String> = files.iter().map(|f| module_of(&src, f)).collect();
    let test_only = test_modules(&src, &files);
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in &files {
        let module = module_of(&src, file);
        if test_only.contains(&module) {
            continue; // unit tests may use any stage, like the inline ones
        }
        let text = std::fs::read_to_string(file).expect("source readable");
        let used = use_items(&text)
            .into_iter()
            .flat_map(|(public, tree)| expand(&tree).into_iter().map(move |p| (public, p)));
        let inline = inline_paths(&text).into_iter().map(|p| (false, p));
        {
            for (public, path) in used.chain(inline) {
                let mut segments: Vec<&str> = path.split("::").collect();
                let mut full: Vec<&str> = match segments.first() {
                    Some(&"crate") => Vec::new(),
                    Some(&"self") => {
                        segments.remove(0);
                        module.split("::").collect()
                    }
                    Some(&"super") => {
                        let mut base: Vec<&str> = module.split("::").collect();
                        while segments.first() == Some(&"super") {
                            segments.remove(0);
                            base.pop();
                        }
                        base
                    }
                    // std, a dependency, or a name of this module.
                    _ => continue,
                };
                full.extend(segments);
                let mut target = full.join("::");
                while !modules.contains(&target) {
                    match target.rfind("::") {
                        Some(i) => target.truncate(i),
                        None => break,
                    }
                }
                let front_door = public && target.starts_with(&format!("{module}::"));
                if target != module && !front_door {
                    edges.entry(module.clone()).or_default().insert(target);
                }
            }
        }
    }
    Graph { modules, edges }
}

/// The strongly connected components of more than one module (Tarjan).
fn cycles(g: &Graph) -> Vec<Vec<String>> {
    struct State<'g> {
        g: &'g Graph,
        index: BTreeMap<&'g str, usize>,
        low: BTreeMap<&'g str, usize>,
        stack: Vec<&'g str>,
        found: Vec<Vec<String>>,
    }
    fn visit<'g>(s: &mut State<'g>, v: &'g str) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        for w in s.g.edges.get(v).into_iter().flatten() {
            if !s.index.contains_key(w.as_str()) {
                visit(s, w);
                let low = s.low[v].min(s.low[w.as_str()]);
                s.low.insert(v, low);
            } else if s.stack.contains(&w.as_str()) {
                let low = s.low[v].min(s.index[w.as_str()]);
                s.low.insert(v, low);
            }
        }
        if s.low[v] == s.index[v] {
            let at = s.stack.iter().rposition(|&x| x == v).expect("on the stack");
            let component: Vec<String> = s.stack.drain(at..).map(str::to_string).collect();
            if component.len() > 1 {
                s.found.push(component);
            }
        }
    }
    let mut s = State {
        g,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        found: Vec::new(),
    };
    for m in &g.modules {
        if !s.index.contains_key(m.as_str()) {
            visit(&mut s, m);
        }
    }
    s.found
}

#[test]
fn use_trees_expand_to_every_path() {
    assert_eq!(
        expand("crate::a::{b, c::{d, e as f}, g}"),
        [
            "crate::a::b",
            "crate::a::c::d",
            "crate::a::c::e",
            "crate::a::g"
        ]
    );
    assert_eq!(expand("super::x as y"), ["super::x"]);
}

#[test]
fn no_file_imports_a_file_that_imports_it_back() {
    let g = graph();
    assert!(g.modules.contains("crate::corners::pick::auto"));
    assert!(
        g.edges["crate::syntax::parser"].contains("crate::syntax::errors"),
        "the graph sees `use super::…` lines"
    );
    assert!(
        g.edges["crate::intervals"].contains("crate::model::fixes"),
        "the graph sees paths written inline (`crate::model::fixes::remove_constraint`)"
    );
    let found = cycles(&g);
    assert!(found.is_empty(), "import cycles between files: {found:#?}");
}

#[test]
fn no_stage_imports_from_a_stage_above_it() {
    let g = graph();
    let rank = |module: &str| {
        let top = module.split("::").nth(1).unwrap_or("crate");
        STAGES
            .iter()
            .find(|(name, _)| *name == top)
            .map(|&(_, r)| r)
            .unwrap_or_else(|| panic!("`{top}` has no place in STAGES: add it"))
    };
    let mut upward = Vec::new();
    for (from, targets) in &g.edges {
        for to in targets {
            if rank(to) > rank(from) {
                upward.push(format!("{from} -> {to}"));
            }
        }
    }
    assert!(
        upward.is_empty(),
        "imports from a higher stage: {upward:#?}"
    );
}

#[test]
fn every_file_is_where_its_module_path_says() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let with_path: Vec<String> = files
        .iter()
        .filter(|f| {
            std::fs::read_to_string(f)
                .expect("source readable")
                .lines()
                .any(|l| l.trim_start().starts_with("#[path"))
        })
        .map(|f| f.display().to_string())
        .collect();
    assert!(
        with_path.is_empty(),
        "files placed by #[path]: {with_path:?}"
    );
}
