//! `meshc render`: the SVG of three examples as snapshots (reviewed by eye as PNG), what a
//! failed surface looks like, and PNG output.

use std::path::Path;
use std::process::Command;

fn render(args: &[&str], out: &Path) -> (i32, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_meshc"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("render")
        .args(args)
        .arg("-o")
        .arg(out)
        .args(["--color", "never"])
        .output()
        .expect("meshc runs");
    (
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

fn svg_of(args: &[&str]) -> String {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("out.svg");
    let (code, stderr) = render(args, &out);
    assert_eq!(code, 0, "{stderr}");
    std::fs::read_to_string(&out).expect("svg written")
}

#[test]
fn three_examples_render_as_their_snapshots() {
    for example in ["l-bracket", "heat-sink", "circle-union"] {
        let svg = svg_of(&[&format!("examples/{example}.mesh")]);
        assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
        insta::assert_snapshot!(format!("render-{example}"), svg);
    }
}

#[test]
fn a_mapped_surface_shows_its_grid_corners_and_quality() {
    let svg = svg_of(&["examples/octagon.mesh"]);
    // Four corner squares, the 8 × 8 grid with its quality (as `solve --quality`).
    assert_eq!(group(&svg, "corners").matches("<rect ").count(), 4);
    assert!(svg.contains("octagon (map)"), "{svg}");
    assert!(svg.contains("8×8, min SJ 0.850"), "{svg}");
    // The baseline's corners make a worse grid.
    let baseline = svg_of(&["examples/octagon.mesh", "--corners", "smallest-angle"]);
    assert!(baseline.contains("min SJ 0.429"), "{baseline}");
}

/// The text of the SVG group of that class.
fn group<'a>(svg: &'a str, class: &str) -> &'a str {
    let start = svg.find(&format!("<g class=\"{class}\"")).expect("group");
    let end = svg[start..].find("</g>").expect("group closes");
    &svg[start..start + end]
}

#[test]
fn a_surface_without_corners_is_drawn_in_red_with_the_reason() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("out.svg");
    let (code, stderr) = render(
        &["tests/cases/corners/e0403-no-feasible-corners.mesh"],
        &out,
    );
    assert_eq!(code, 3, "{stderr}");
    assert!(
        stderr.contains("[E0403] Error: no choice of corners"),
        "{stderr}"
    );
    let svg = std::fs::read_to_string(&out).expect("svg written");
    assert!(
        svg.contains("stroke=\"#d62728\" stroke-width=\"3\""),
        "{svg}"
    );
    assert!(svg.contains("no choice of corners lets `plate` be mapped"));
    assert!(
        svg.contains(">no interval assignment: no mesh nodes or<"),
        "{svg}"
    );
}

#[test]
fn png_output_is_a_png_of_the_documents_size() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("plate.png");
    let (code, stderr) = render(&["examples/plate.mesh", "--zoom", "0.5"], &out);
    assert_eq!(code, 0, "{stderr}");
    let bytes = std::fs::read(&out).expect("png written");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    // IHDR: width and height, big-endian, half the SVG's.
    let svg = svg_of(&["examples/plate.mesh"]);
    let width: f64 = svg
        .split("width=\"")
        .nth(1)
        .and_then(|s| s.split('"').next())
        .and_then(|s| s.parse().ok())
        .expect("svg width");
    let png_width = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    assert_eq!(png_width, (width * 0.5).ceil() as u32);
}

#[test]
fn a_png_too_large_is_refused_and_nothing_is_written() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("big.png");
    let (code, stderr) = render(&["examples/l-bracket.mesh", "--zoom", "8"], &out);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("[E0005] Error: cannot draw")
            && stderr.contains("a picture of 10960 × 8800 pixels is too large (at most 64000000)"),
        "{stderr}"
    );
    assert!(!out.exists());
}

#[test]
fn input_errors_draw_nothing_and_bad_paths_are_reported() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("out.svg");
    let bad = dir.path().join("bad.mesh");
    std::fs::write(&bad, "vertex a (0, 0\n").unwrap();
    let (code, stderr) = render(&[bad.to_str().unwrap()], &out);
    assert_eq!(code, 1, "{stderr}");
    assert!(!out.exists());
    let (code, stderr) = render(&["examples/plate.mesh"], Path::new("/no/such/dir/x.svg"));
    assert_eq!(code, 2);
    assert!(stderr.contains("[E0004] Error: cannot write"), "{stderr}");
}

/// Every fixture and example, whatever stage it fails at, renders without a panic: exit 0, or
/// the code of its diagnostics (1 input errors and nothing drawn, 3 infeasible and drawn, 4
/// time limit), and a picture whenever there is a model.
#[test]
fn every_fixture_renders_or_says_why() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<std::path::PathBuf> = Vec::new();
    for dir in ["examples"].iter().map(|d| root.join(d)).chain(
        std::fs::read_dir(root.join("tests/cases"))
            .unwrap()
            .map(|e| e.unwrap().path()),
    ) {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "mesh") {
                files.push(path);
            }
        }
    }
    files.sort();
    assert!(files.len() > 100, "{}", files.len());
    let dir = tempfile::tempdir().expect("temp dir");
    let mut drawn = 0;
    for (k, path) in files.iter().enumerate() {
        let out = dir.path().join(format!("{k}.svg"));
        let (code, stderr) = render(&[path.to_str().unwrap(), "--time-limit", "5"], &out);
        assert!(
            [0, 1, 2, 3, 4].contains(&code) && !stderr.contains("panicked"),
            "{}: exit {code}\n{stderr}",
            path.display()
        );
        if code == 0 || code == 3 {
            let svg =
                std::fs::read_to_string(&out).unwrap_or_else(|_| panic!("{}", path.display()));
            assert!(svg.ends_with("</svg>\n"), "{}", path.display());
            drawn += 1;
        }
    }
    assert!(drawn > 60, "{drawn} of {}", files.len());
}
