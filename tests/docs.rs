//! The documentation must match the code: every diagnostic code has an entry with an example in
//! `docs/errors.md`, and every entry there is a real code.

use meshc::codes::Code;

#[test]
fn every_code_is_documented_with_an_example() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("docs/errors.md")).expect("docs/errors.md");
    let headings: Vec<&str> = doc
        .lines()
        .filter_map(|l| l.strip_prefix("## "))
        .map(|h| h.split_whitespace().next().unwrap_or(""))
        .collect();
    for code in Code::ALL {
        let at = doc
            .find(&format!("## {code}"))
            .unwrap_or_else(|| panic!("docs/errors.md has no `## {code}` entry"));
        let section = &doc[at + 3..];
        let section = &section[..section.find("\n## ").unwrap_or(section.len())];
        assert!(
            section.contains("```"),
            "the entry for {code} in docs/errors.md needs an example"
        );
    }
    for h in headings {
        assert!(
            Code::ALL.iter().any(|c| c.as_str() == h),
            "docs/errors.md documents `{h}`, which is not a code"
        );
    }
}

/// Every key of the solve JSON of the examples and the submap fixtures (surfaces, their sides,
/// patches and cuts, volumes, objective, solver) is named in `docs/json.md`'s field reference.
#[test]
fn every_solve_json_field_is_documented() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("docs/json.md")).expect("docs/json.md");
    let start = doc.find("## Field reference").expect("a field reference");
    let table = &doc[start..];
    let table = &table[..table[3..].find("\n## ").map_or(table.len(), |e| e + 3)];
    let mut files: Vec<std::path::PathBuf> = std::fs::read_dir(root.join("examples"))
        .expect("examples")
        .map(|e| e.expect("entry").path())
        .collect();
    files.push(root.join("tests/cases/emit/submap-sides-json.mesh"));
    files.push(root.join("tests/cases/corners/w0403-deep-notch.mesh"));
    let mut keys = std::collections::BTreeSet::new();
    for path in files {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_meshc"))
            .args(["solve", "--format", "json"])
            .arg(&path)
            .output()
            .expect("meshc runs");
        let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
        collect_keys(&doc["surfaces"], &mut keys);
        collect_keys(&doc["volumes"], &mut keys);
        collect_keys(&doc["objective"], &mut keys);
        collect_keys(&doc["solver"], &mut keys);
    }
    for key in ["patches", "cuts", "ij", "points", "direction", "from_node"] {
        assert!(keys.contains(key), "no example shows `{key}`: {keys:?}");
    }
    for key in &keys {
        let named = table.contains(&format!("`{key}`"))
            || table.contains(&format!(".{key}`"))
            || table.contains(&format!(".{key}[]"))
            || table.contains(&format!("\"{key}\""));
        assert!(
            named,
            "docs/json.md's field reference does not name `{key}`"
        );
    }
}

fn collect_keys(value: &serde_json::Value, keys: &mut std::collections::BTreeSet<String>) {
    match value {
        serde_json::Value::Object(map) => {
            for (k, v) in map {
                keys.insert(k.clone());
                collect_keys(v, keys);
            }
        }
        serde_json::Value::Array(items) => items.iter().for_each(|v| collect_keys(v, keys)),
        _ => {}
    }
}
