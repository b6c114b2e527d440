//! Every example in `examples/` must check and solve clean: exit 0 and no diagnostic at all. The
//! hexable examples state Theorem 1, with every curve even.

use std::process::Command;

#[test]
fn every_example_checks_clean() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut examples: Vec<_> = std::fs::read_dir(root.join("examples"))
        .expect("examples/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "mesh"))
        .collect();
    examples.sort();
    assert!(
        examples.len() >= 10,
        "the foundation issue asks for ten examples"
    );
    for path in examples {
        let out = Command::new(env!("CARGO_BIN_EXE_meshc"))
            .arg("check")
            .arg(&path)
            .output()
            .expect("meshc runs");
        assert_eq!(
            out.status.code(),
            Some(0),
            "{} exits {:?}:\n{}",
            path.display(),
            out.status.code(),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            out.stderr.is_empty() && out.stdout.is_empty(),
            "{} prints diagnostics:\n{}",
            path.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        let solved = Command::new(env!("CARGO_BIN_EXE_meshc"))
            .arg("solve")
            .arg(&path)
            .output()
            .expect("meshc runs");
        assert_eq!(solved.status.code(), Some(0), "{} solve", path.display());
        assert!(
            solved.stderr.is_empty(),
            "{} solve prints diagnostics:\n{}",
            path.display(),
            String::from_utf8_lossy(&solved.stderr)
        );
    }
}

/// The box, the tunnel block and the L block: `solve` states that Theorem 1 applies, the JSON
/// says the same, and every curve (cuts included) is even.
#[test]
fn hexable_examples_state_theorem_1_with_every_curve_even() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    for (example, volume, cuts) in [
        ("box", "box", 0),
        ("box-with-hole", "block", 2),
        ("l-block", "bracket", 0),
    ] {
        let path = root.join(format!("examples/{example}.mesh"));
        let text = Command::new(env!("CARGO_BIN_EXE_meshc"))
            .arg("solve")
            .arg(&path)
            .output()
            .expect("meshc runs");
        let stdout = String::from_utf8_lossy(&text.stdout);
        let statement = format!(
            "\nvolumes\n  {volume}: hexable: every surface a disk, every curve even: a compatible hex mesh exists (Theorem 1)\n"
        );
        assert!(stdout.contains(&statement), "{example}:\n{stdout}");
        let json = Command::new(env!("CARGO_BIN_EXE_meshc"))
            .args(["solve", "--format", "json"])
            .arg(&path)
            .output()
            .expect("meshc runs");
        let doc: serde_json::Value = serde_json::from_slice(&json.stdout).expect("JSON");
        let v = &doc["volumes"][0];
        assert_eq!(v["name"], volume);
        assert_eq!(v["hexable"], true);
        assert_eq!(v["theorem1"], true, "{example}: {v}");
        assert_eq!(v["reasons"], serde_json::json!([]));
        assert_eq!(v["cuts"].as_array().unwrap().len(), cuts, "{example}: {v}");
        let curves = doc["curves"].as_array().unwrap();
        assert!(curves.len() >= 12);
        for c in curves {
            let n = c["intervals"].as_i64().unwrap();
            assert!(n > 0 && n % 2 == 0, "{example}: {c}");
        }
    }
}

/// Incremental shifting never makes an example's corners worse than the strategy alone chose
/// them, under `auto`, `heuristic` and `provable`, and whatever it returns is feasible.
#[test]
fn shifting_never_worsens_an_example() {
    use meshc::corners::quality::map_feasible;
    use meshc::corners::view::{LoopView, Pins};
    use meshc::corners::{pick_map, pick_map_unshifted, Strategy};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut maps = 0;
    let mut shifted = 0;
    for entry in std::fs::read_dir(root.join("examples")).expect("examples/ exists") {
        let path = entry.expect("readable entry").path();
        if path.extension().is_none_or(|e| e != "mesh") {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("readable example");
        let source = meshc::source::Source::new(path.display().to_string(), text);
        let out = meshc::compile(&source, &Default::default(), meshc::Stage::Resolve);
        let model = out.model.expect("examples resolve");
        for surface in &model.surfaces {
            let view = LoopView::of_surface(&model, surface);
            if view.len() < 4 {
                continue;
            }
            let pins: Vec<usize> = surface
                .pins
                .iter()
                .filter_map(|p| surface.outer.uses.iter().position(|u| u.start == p.vertex))
                .collect();
            let pins = Pins::new(view.len(), &pins);
            for strategy in [Strategy::Auto, Strategy::Heuristic, Strategy::Provable] {
                let before = pick_map_unshifted(&view, &pins, strategy);
                let after = pick_map(&view, &pins, strategy);
                let (Some((_, q0)), Some((c, q1))) = (before.choice, after.choice) else {
                    assert_eq!(before.choice.is_some(), after.choice.is_some());
                    continue;
                };
                maps += 1;
                assert!(map_feasible(&view, c));
                assert!(
                    q1.total() <= q0.total(),
                    "{} / {}: {strategy:?} {} -> {}",
                    path.display(),
                    surface.name,
                    q0.total(),
                    q1.total()
                );
                if q1.total() < q0.total() {
                    shifted += 1;
                }
            }
        }
    }
    assert!(maps >= 10, "the examples have mapped loops ({maps})");
    println!("{maps} example loops x strategies with a map choice, {shifted} improved by shifting");
}
