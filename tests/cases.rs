//! Golden tests: every `tests/cases/**/*.mesh` fixture is run through the `meshc` binary and
//! what the user sees (exit code, stdout, stderr) is compared with its insta snapshot in
//! `tests/snapshots/`. A fixture's first line may be `# args: <subcommand> [flags]` (default
//! `check`); the fixture path is appended. Review new snapshots with `cargo insta review`, or
//! accept after reading them with `INSTA_UPDATE=always cargo test --test cases`.

use std::path::Path;
use std::process::Command;

fn run_case(path: &Path) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let rel = path.strip_prefix(root).unwrap_or(path);
    let source = std::fs::read(path).expect("fixture readable");
    let first_line = String::from_utf8_lossy(&source)
        .lines()
        .next()
        .unwrap_or("")
        .to_string();
    let args: Vec<String> = match first_line.strip_prefix("# args:") {
        Some(rest) => rest.split_whitespace().map(str::to_string).collect(),
        None => vec!["check".to_string()],
    };
    let output = Command::new(env!("CARGO_BIN_EXE_meshc"))
        .args(&args)
        .arg(rel)
        .current_dir(root)
        .env_remove("NO_COLOR")
        .output()
        .expect("meshc runs");
    format!(
        "args: {}\nexit: {}\n--- stdout\n{}--- stderr\n{}",
        args.join(" "),
        output
            .status
            .code()
            .map_or("signal".to_string(), |c| c.to_string()),
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr),
    )
}

#[test]
fn cases() {
    insta::glob!("cases/**/*.mesh", |path| {
        let text = run_case(path);
        insta::with_settings!({
            omit_expression => true,
            description => String::from_utf8_lossy(&std::fs::read(path).unwrap()).into_owned(),
        }, {
            insta::assert_snapshot!(text);
        });
    });
}
