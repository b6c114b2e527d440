//! `meshc solve` end to end: every example solves and passes the independent checker, output is
//! byte-identical however the solve is threaded, and `-o` writes atomically.

use meshc::intervals::check;
use meshc::source::Source;
use meshc::{compile, Options, Stage};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn examples() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("examples"))
        .expect("examples/ exists")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "mesh"))
        .collect();
    v.sort();
    v
}

fn meshc(args: &[&str], envs: &[(&str, &str)]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_meshc"));
    cmd.args(args).current_dir(root());
    for (k, v) in envs {
        cmd.env(k, v);
    }
    cmd.output().expect("meshc runs")
}

#[test]
fn every_example_solves_and_passes_the_checker() {
    for path in examples() {
        let text = std::fs::read_to_string(&path).unwrap();
        let source = Source::new(path.display().to_string(), text);
        let compiled = compile(&source, &Options::default(), Stage::Intervals);
        assert_eq!(
            compiled.exit_code(),
            0,
            "{}: {:?}",
            path.display(),
            compiled.diagnostics
        );
        let (model, corners, assignment) = (
            compiled.model.as_ref().unwrap(),
            compiled.corners.as_ref().unwrap(),
            compiled.assignment.as_ref().unwrap(),
        );
        assert_eq!(assignment.status, meshc::intervals::Status::Solved);
        let violations = check::check(model, corners, &assignment.intervals);
        assert!(violations.is_empty(), "{}: {violations:?}", path.display());
    }
}

/// The solve uses no thread pool; with a time limit it runs on a worker thread. Either way, and
/// whatever thread-count variables say, the JSON is the same bytes.
#[test]
fn json_is_byte_identical_across_runs_and_threading() {
    for path in examples() {
        let p = path.to_str().unwrap();
        let inline = meshc(
            &["solve", "--format", "json", p],
            &[("RAYON_NUM_THREADS", "1")],
        );
        let worker = meshc(
            &["solve", "--format", "json", "--time-limit", "600", p],
            &[("RAYON_NUM_THREADS", "2")],
        );
        let again = meshc(&["solve", "--format", "json", p], &[]);
        assert_eq!(inline.status.code(), Some(0), "{p}");
        assert!(!inline.stdout.is_empty());
        assert_eq!(inline.stdout, worker.stdout, "{p}: worker thread differs");
        assert_eq!(inline.stdout, again.stdout, "{p}: second run differs");
    }
}

#[test]
fn output_file_is_written_whole_and_left_alone_on_failure() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("plate.json");
    let out_s = out.to_str().unwrap();
    let run = meshc(
        &[
            "solve",
            "--format",
            "json",
            "-o",
            out_s,
            "examples/plate.mesh",
        ],
        &[],
    );
    assert_eq!(run.status.code(), Some(0));
    assert!(
        run.stdout.is_empty(),
        "the result goes to the file, not stdout"
    );
    let stdout = meshc(&["solve", "--format", "json", "examples/plate.mesh"], &[]).stdout;
    assert_eq!(std::fs::read(&out).unwrap(), stdout);

    // An infeasible model leaves the existing file untouched and exits 3.
    let run = meshc(
        &[
            "solve",
            "-o",
            out_s,
            "tests/cases/solve/e0501-shared-curve.mesh",
        ],
        &[],
    );
    assert_eq!(run.status.code(), Some(3));
    assert_eq!(std::fs::read(&out).unwrap(), stdout);
    // Only the result file is in the directory: no temporary file is left behind.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);

    // A directory that does not exist is an I/O error with its own code.
    let missing = dir.path().join("no/such/dir/x.json");
    let run = meshc(
        &[
            "solve",
            "-o",
            missing.to_str().unwrap(),
            "examples/plate.mesh",
        ],
        &[],
    );
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("E0004") && stderr.contains("cannot write"),
        "{stderr}"
    );
}

#[test]
fn time_limit_must_be_a_positive_number() {
    let run = meshc(&["solve", "--time-limit=0", "examples/plate.mesh"], &[]);
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("not a positive number of seconds"),
        "{stderr}"
    );
}

/// `--emit lp --objective ratio` on an `auto` model has two things to say about the file: it is
/// written for `auto`'s first choices, unsolved, and it minimises the relative deviation. Both
/// notes are printed (the second once replaced the first).
#[test]
fn emit_lp_with_ratio_on_an_auto_model_keeps_both_notes() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("auto.mesh");
    std::fs::write(
        &model,
        "vertex t0 (0, 0)\nvertex t1 (20, 0)\nvertex t2 (20, 5)\nvertex t3 (0, 5)\n\
         curve t01 t0 -> t1 soft 8\ncurve t12 t1 -> t2 soft 2\n\
         curve t23 t2 -> t3 soft 8\ncurve t30 t3 -> t0 soft 2\n\
         surface tab auto { loop t01 t12 t23 t30 }\n",
    )
    .unwrap();
    for kind in ["lp", "mps"] {
        let file = dir.path().join(format!("auto.{kind}"));
        let run = meshc(
            &[
                "solve",
                "--emit",
                kind,
                "--objective",
                "ratio",
                "-o",
                file.to_str().unwrap(),
                model.to_str().unwrap(),
            ],
            &[],
        );
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(0), "{stderr}");
        assert_eq!(
            stderr,
            format!(
                "note: the {kind} file is written for `auto`'s first choices of scheme and corners on 1 surface (listed in its header), without solving\n\
                 note: the {kind} file minimises the relative deviation: the ratio measure is not linear\n"
            ),
        );
        assert!(file.exists());
    }
}

/// The solve JSON of a submapped surface lists its sides with their loop, direction and
/// pieces, and its vertex types: per axis the +i sides sum to the −i sides and +j to −j, and
/// every side's sum is its pieces' counts, which are the curves'.
#[test]
fn submapped_surfaces_have_four_directions_with_equal_opposite_sums() {
    let mut seen = 0;
    for path in examples()
        .into_iter()
        .chain([root().join("tests/cases/corners/submap-square-hole.mesh")])
        .filter(|p| p.exists())
    {
        let out = meshc(&["solve", path.to_str().unwrap(), "--format", "json"], &[]);
        let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
        let intervals: std::collections::BTreeMap<String, i64> = doc["curves"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|c| {
                (
                    c["name"].as_str().unwrap().to_string(),
                    c["intervals"].as_i64().unwrap(),
                )
            })
            .collect();
        for surface in doc["surfaces"].as_array().into_iter().flatten() {
            if surface["scheme"] != "submap" {
                assert!(surface.get("vertex_types").is_none(), "{surface}");
                continue;
            }
            seen += 1;
            let mut sums = std::collections::BTreeMap::<&str, i64>::new();
            for side in surface["sides"].as_array().expect("sides") {
                let direction = side["direction"].as_str().expect("direction");
                assert!(["+i", "-i", "+j", "-j"].contains(&direction), "{side}");
                let pieces: i64 = side["pieces"]
                    .as_array()
                    .expect("pieces")
                    .iter()
                    .map(|p| {
                        let n = intervals[p["curve"].as_str().unwrap()];
                        assert_eq!(
                            (p["from_node"].as_i64().unwrap() - p["to_node"].as_i64().unwrap())
                                .abs(),
                            n
                        );
                        n
                    })
                    .sum();
                assert_eq!(side["intervals"], pieces, "{side}");
                *sums.entry(direction).or_default() += pieces;
            }
            assert_eq!(sums.len(), 4, "{}: {sums:?}", path.display());
            assert_eq!(sums["+i"], sums["-i"], "{}: {sums:?}", path.display());
            assert_eq!(sums["+j"], sums["-j"], "{}: {sums:?}", path.display());
            assert!(sums["+i"] > 0 && sums["+j"] > 0);
            let loops = surface["vertex_types"].as_array().expect("vertex types");
            let types: Vec<&str> = loops
                .iter()
                .flat_map(|l| l.as_array().unwrap())
                .map(|v| v["type"].as_str().unwrap())
                .collect();
            assert!(types
                .iter()
                .all(|t| ["end", "side", "corner", "reversal"].contains(t)));
            // The outer loop's rule: ends − corners − 2 reversals = 4.
            let outer = loops[0].as_array().unwrap();
            let rule: i64 = outer
                .iter()
                .map(|v| match v["type"].as_str().unwrap() {
                    "end" => 1,
                    "side" => 0,
                    "corner" => -1,
                    _ => -2,
                })
                .sum();
            assert_eq!(rule, 4, "{surface}");
        }
    }
    assert!(seen >= 1, "no submapped surface among the examples");
}

/// `meshc solve - --format json` on `text` with `flag VALUE` for each of `values`: the exit
/// code, the JSON document (null when there is none) and stderr.
fn solve_avoiding(
    text: &str,
    flag: &str,
    values: &[&str],
) -> (Option<i32>, serde_json::Value, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_meshc"));
    cmd.args(["solve", "-", "--format", "json"]);
    for v in values {
        cmd.args([flag, v]);
    }
    let mut child = cmd
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("meshc runs");
    use std::io::Write;
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(text.as_bytes())
        .expect("written");
    let out = child.wait_with_output().expect("meshc ends");
    let doc = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    (out.status.code(), doc, stderr)
}

/// `--avoid-map`: an `auto` octagon gives up the corner sets named one by one, as a folding
/// map does (the next best set each time), and after the third set, or with no corners, map
/// altogether (then pave: its 135° vertices do not submap). Names that are not there are a
/// usage error.
#[test]
fn avoid_map_gives_up_corner_sets_then_map() {
    let text = std::fs::read_to_string(root().join("examples/octagon.mesh"))
        .expect("example")
        .replace("surface octagon map", "surface octagon auto");
    let solve = |avoid: &[&str]| solve_avoiding(&text, "--avoid-map", avoid);
    let layout = |doc: &serde_json::Value| -> (String, Vec<String>, String) {
        let s = &doc["surfaces"][0];
        let corners = s["corners"]
            .as_array()
            .map(|a| {
                a.iter()
                    .map(|c| c["vertex"].as_str().unwrap_or("").to_string())
                    .collect()
            })
            .unwrap_or_default();
        let auto = s["auto"].as_str().unwrap_or("").to_string();
        (
            s["scheme"].as_str().unwrap_or("").to_string(),
            corners,
            auto,
        )
    };
    let (code, doc, _) = solve(&[]);
    assert_eq!(code, Some(0));
    let (scheme, first, _) = layout(&doc);
    assert_eq!(scheme, "map");
    let mut given_up: Vec<String> = Vec::new();
    let mut sets = vec![first];
    for round in 1..=3 {
        given_up.push(format!("octagon={}", sets.last().unwrap().join(",")));
        let args: Vec<&str> = given_up.iter().map(String::as_str).collect();
        let (code, doc, stderr) = solve(&args);
        assert_eq!(code, Some(0), "{stderr}");
        let (scheme, corners, auto) = layout(&doc);
        assert!(
            auto.contains(&format!(
                "(corner set {round} of at most 3) is given up by --avoid-map"
            )),
            "{auto}"
        );
        if round < 3 {
            assert_eq!(scheme, "map", "{auto}");
            assert!(!sets.contains(&corners), "round {round}: {corners:?} again");
            sets.push(corners);
        } else {
            assert_eq!(scheme, "pave", "{auto}");
        }
    }
    let (code, doc, _) = solve(&["octagon"]);
    assert_eq!(code, Some(0));
    assert_eq!(layout(&doc).0, "pave");
    for (bad, says) in [
        ("nowhere", "there is no surface `nowhere`"),
        (
            "octagon=p0,p1,p2,zz",
            "`zz` is not a vertex of the outer loop",
        ),
        ("octagon=p0,p1,p1,p2", "four distinct corners"),
        ("octagon=p0,p1", "four vertex names"),
    ] {
        let (code, _, stderr) = solve(&[bad]);
        assert_eq!(code, Some(2), "{bad}: {stderr}");
        assert!(stderr.contains(says), "{bad}: {stderr}");
    }
}

/// `--avoid-scheme`: an `auto` triangle gives up the triangle primitive (then pave), an `auto`
/// L gives up submap (then pave), and the reason says so; other schemes, surfaces that are not
/// `auto` or not there are usage errors (exit 2).
#[test]
fn avoid_scheme_gives_up_triangle_and_submap() {
    let triangle = std::fs::read_to_string(root().join("examples/triangle.mesh"))
        .expect("example")
        .replace("surface gusset triangle", "surface gusset auto");
    let l_block = std::fs::read_to_string(root().join("examples/l-block.mesh"))
        .expect("example")
        .replace("surface front submap", "surface front auto");
    let solve = |text: &str, avoid: &[&str]| solve_avoiding(text, "--avoid-scheme", avoid);
    let scheme_of = |doc: &serde_json::Value, name: &str| -> (String, String) {
        let s = doc["surfaces"]
            .as_array()
            .and_then(|a| a.iter().find(|s| s["name"] == name))
            .cloned()
            .unwrap_or_default();
        (
            s["scheme"].as_str().unwrap_or("").to_string(),
            s["auto"].as_str().unwrap_or("").to_string(),
        )
    };
    for (text, surface, first) in [
        (&triangle, "gusset", "triangle"),
        (&l_block, "front", "submap"),
    ] {
        let (code, doc, stderr) = solve(text, &[]);
        assert_eq!(code, Some(0), "{stderr}");
        assert_eq!(scheme_of(&doc, surface).0, first);
        let avoid = format!("{surface}={first}");
        let (code, doc, stderr) = solve(text, &[&avoid]);
        assert_eq!(code, Some(0), "{stderr}");
        let (scheme, auto) = scheme_of(&doc, surface);
        assert_eq!(scheme, "pave", "{auto}");
        assert!(
            auto.contains(&format!("{first} is given up by --avoid-scheme")),
            "{auto}"
        );
        // Every curve still gets a count the paved surface takes (an even loop).
        assert_eq!(doc["status"], "solved");
    }
    for (bad, says) in [
        ("gusset=pave", "`pave` cannot be given up here"),
        ("gusset=map", "`map` cannot be given up here"),
        ("gusset", "write SURFACE=triangle"),
        ("nowhere=triangle", "there is no surface `nowhere`"),
    ] {
        let (code, _, stderr) = solve(&triangle, &[bad]);
        assert_eq!(code, Some(2), "{bad}: {stderr}");
        assert!(stderr.contains(says), "{bad}: {stderr}");
    }
    let plain = std::fs::read_to_string(root().join("examples/triangle.mesh")).expect("example");
    let (code, _, stderr) = solve(&plain, &["gusset=triangle"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("is not an `auto` surface"), "{stderr}");
}
