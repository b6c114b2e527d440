//! Every example in `examples/` must check clean: exit 0 and no diagnostic at all.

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
