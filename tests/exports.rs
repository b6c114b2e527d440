//! The exports are accepted by the real programs they are for.
//!
//! * LP and MPS: every example's file, written by `meshc solve --emit lp|mps -o`, is solved by
//!   HiGHS (`tests/tools/highs_solve.py`); the solution read back passes meshc's independent
//!   checker and has exactly meshc's largest relative deviation (compared as fractions).
//! * `.geo`: every example's file, written by `meshc solve --emit geo -o`, is meshed by gmsh
//!   (`tests/tools/gmsh_stats.py`); gmsh's own counts show every curve with its intervals (and
//!   every piece of a cut curve with its own count), every mapped surface (corners on vertices
//!   or on mesh nodes) as a structured i × j grid, every other surface all quads, and gmsh
//!   prints no warning or error.
//!
//! The Python tools need `highspy` and `gmsh`. The interpreter comes from `MESHC_TEST_PYTHON`
//! (`.ci/run` makes a venv and sets it), else `python3` if it can import both; otherwise the
//! tests print why and skip, except under `CI=true`, where a missing tool fails them.

use meshc::corners::{Corners, LayoutKind};
use meshc::intervals::problem::{Problem, VarKind};
use meshc::intervals::{check, Assignment, Level, ObjectiveKind, Status};
use meshc::model::{CurveId, Model};
use meshc::source::Source;
use meshc::{compile, Options, Stage};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A Python that can import `modules`, or `None` (after saying why) when the tests may skip.
fn python(modules: &str) -> Option<PathBuf> {
    let can_import = |python: &Path| {
        Command::new(python)
            .args(["-c", &format!("import {modules}")])
            .output()
            .is_ok_and(|o| o.status.success())
    };
    let in_ci = std::env::var("CI").is_ok_and(|v| v == "true");
    if let Some(p) = std::env::var_os("MESHC_TEST_PYTHON") {
        let p = PathBuf::from(p);
        assert!(
            can_import(&p),
            "MESHC_TEST_PYTHON={} cannot import {modules}",
            p.display()
        );
        return Some(p);
    }
    let fallback = PathBuf::from("python3");
    if can_import(&fallback) {
        return Some(fallback);
    }
    let reason = format!(
        "no Python with {modules}: set MESHC_TEST_PYTHON to an interpreter that has them \
         (`.ci/run` makes one: python3 -m venv target/ci-venv && target/ci-venv/bin/pip install highspy gmsh)"
    );
    if in_ci {
        panic!("{reason}");
    }
    eprintln!("skipping: {reason}");
    None
}

fn examples() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("examples"))
        .expect("examples/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "mesh"))
        .collect();
    v.sort();
    assert!(v.len() >= 10, "the examples are missing");
    v
}

/// What meshc itself makes of a file: model, corners, its assignment (if any) and the problem.
struct Reference {
    source: Source,
    model: Model,
    corners: Corners,
    assignment: Option<Assignment>,
    problem: Problem,
}

fn reference(path: &Path) -> Reference {
    let text = std::fs::read_to_string(path).expect("readable");
    let source = Source::new(path.display().to_string(), text);
    let compiled = compile(&source, &Options::default(), Stage::Intervals);
    let model = compiled
        .model
        .unwrap_or_else(|| panic!("{} resolves", path.display()));
    let corners = compiled
        .corners
        .unwrap_or_else(|| panic!("{} gets corners", path.display()));
    let problem = meshc::intervals::assemble::assemble(&model, &corners);
    Reference {
        source,
        model,
        corners,
        assignment: compiled.assignment,
        problem,
    }
}

/// Run `meshc solve FILE --emit KIND -o OUT`; returns the exit code.
fn emit(path: &Path, kind: &str, out: &Path) -> i32 {
    emit_with_stderr(path, kind, out).0
}

/// Run `meshc solve FILE --emit KIND -o OUT`; returns the exit code and what it printed on
/// stderr (its diagnostics).
fn emit_with_stderr(path: &Path, kind: &str, out: &Path) -> (i32, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_meshc"))
        .arg("solve")
        .arg(path)
        .args(["--emit", kind, "-o"])
        .arg(out)
        .output()
        .expect("meshc runs");
    assert!(
        out.exists(),
        "meshc wrote no {kind} file for {}: {}",
        path.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Run a tool script and parse the JSON on its last stdout line.
fn tool(python: &Path, script: &str, file: &Path) -> Value {
    tool_with(python, script, file, &[])
}

/// [`tool`] with more arguments after the file.
fn tool_with(python: &Path, script: &str, file: &Path, args: &[&str]) -> Value {
    let o = Command::new(python)
        .arg(root().join("tests/tools").join(script))
        .arg(file)
        .args(args)
        .output()
        .expect("python runs");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{script} {} failed: {}{}",
        file.display(),
        stdout,
        String::from_utf8_lossy(&o.stderr)
    );
    let last = stdout.lines().last().unwrap_or("");
    serde_json::from_str(last)
        .unwrap_or_else(|e| panic!("{script} printed no JSON ({e}): {stdout}"))
}

/// The solver's column values as interval counts per curve (every problem variable must be
/// there and integral).
fn intervals_from(solution: &Value, reference: &Reference, what: &str) -> Vec<i64> {
    let formulation =
        meshc::emit::formulation::build(&reference.model, &reference.source, &reference.problem);
    let names = formulation.variable_names();
    let columns = &solution["values"];
    let values: Vec<i64> = names
        .iter()
        .map(|name| {
            let v = columns[*name]
                .as_f64()
                .unwrap_or_else(|| panic!("{what}: no value for column {name}"));
            let r = v.round();
            assert!((v - r).abs() < 1e-6, "{what}: {name} = {v} is not integral");
            r as i64
        })
        .collect();
    (0..reference.model.curves.len())
        .map(|c| {
            let i = reference
                .problem
                .variables
                .iter()
                .position(|v| v.kind == VarKind::Curve(CurveId(c)))
                .expect("every curve has a variable");
            values[i]
        })
        .collect()
}

/// Whether two largest deviations agree: exactly, or within 1e-9 (goals that are in exact
/// proportion in the model, like two lengths over one size, become decimals that are not, so
/// two choices can differ in the 16th digit and a solver's tolerances cannot tell them apart).
fn same_level(a: &Level, b: &Level) -> bool {
    a == b || (a.to_f64() - b.to_f64()).abs() <= 1e-9
}

fn max_relative(model: &Model, intervals: Vec<i64>) -> Level {
    Assignment {
        status: Status::Solved,
        objective: ObjectiveKind::Relative,
        values: intervals.clone(),
        intervals,
        proof: meshc::intervals::Proof::default(),
        piece_bases: Vec::new(),
    }
    .maxima(model)
    .0
}

#[test]
fn highs_solves_every_example_lp_and_mps_to_meshcs_largest_deviation() {
    let Some(python) = python("highspy") else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let (mut checked, mut exact) = (0, 0);
    for path in examples() {
        let reference = reference(&path);
        let assignment = reference
            .assignment
            .as_ref()
            .unwrap_or_else(|| panic!("{} solves", path.display()));
        let expected = max_relative(&reference.model, assignment.intervals.clone());
        for kind in ["lp", "mps"] {
            let stem = path.file_stem().unwrap().to_string_lossy();
            let out = dir.path().join(format!("{stem}.{kind}"));
            assert_eq!(emit(&path, kind, &out), 0, "{}", path.display());
            let what = format!("{} ({kind})", path.display());
            let solution = tool(&python, "highs_solve.py", &out);
            assert_eq!(solution["status"], "Optimal", "{what}: {solution}");
            let intervals = intervals_from(&solution, &reference, &what);
            let violations = check::check(&reference.model, &reference.corners, &intervals);
            assert!(violations.is_empty(), "{what}: {violations:?}");
            let got = max_relative(&reference.model, intervals);
            assert!(
                same_level(&got, &expected),
                "{what}: largest relative deviation {got:?}, meshc {expected:?}"
            );
            exact += usize::from(got == expected);
            checked += 1;
        }
    }
    assert_eq!(checked, 2 * examples().len());
    eprintln!("{checked} files solved by HiGHS, {exact} with exactly meshc's largest deviation");
}

/// Names that LP readers treat specially, a negative constant and an even user constraint: the
/// files still read back as the same problem.
#[test]
fn awkward_names_and_constraints_survive_both_formats() {
    let Some(python) = python("highspy") else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("names.mesh");
    std::fs::write(
        &path,
        "vertex a (0, 0)\nvertex b (10, 0)\nvertex c (10, 4)\nvertex d (0, 4)\n\
         curve e1 a -> b soft 9.5\ncurve inf b -> c soft 3\ncurve st c -> d\ncurve free d -> a\n\
         curve e2 soft 2.5\ncurve E3 soft 4\ncurve nan min 0 max 7\n\
         surface bounds map { loop e1 inf st free }\n\
         constrain e2 + E3 = nan + 3\nconstrain e2 - E3 <= -1\nconstrain e2 + inf even\n",
    )
    .expect("write model");
    let reference = reference(&path);
    let assignment = reference.assignment.as_ref().expect("the model solves");
    let expected = max_relative(&reference.model, assignment.intervals.clone());
    for kind in ["lp", "mps"] {
        let out = dir.path().join(format!("names.{kind}"));
        assert_eq!(emit(&path, kind, &out), 0);
        let text = std::fs::read_to_string(&out).expect("written");
        for column in ["c_e1", "c_inf", "c_st", "c_free", "c_nan", "c_E3"] {
            assert!(text.contains(column), "{kind} lacks {column}");
        }
        let solution = tool(&python, "highs_solve.py", &out);
        assert_eq!(solution["status"], "Optimal", "{kind}: {solution}");
        let intervals = intervals_from(&solution, &reference, kind);
        assert!(check::check(&reference.model, &reference.corners, &intervals).is_empty());
        let got = max_relative(&reference.model, intervals);
        assert!(same_level(&got, &expected), "{kind}: {got:?} {expected:?}");
    }
}

/// An infeasible model still gets its file, written without solving (exit 0), and the solver
/// finds it infeasible.
#[test]
fn infeasible_models_are_written_and_stay_infeasible() {
    let Some(python) = python("highspy") else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("infeasible.mesh");
    std::fs::write(
        &path,
        "vertex a (0, 0)\nvertex b (10, 0)\nvertex c (10, 4)\nvertex d (0, 4)\n\
         curve bottom a -> b hard 10\ncurve right b -> c hard 3\ncurve top c -> d\ncurve left d -> a hard 4\n\
         surface plate pave { loop bottom right top left }\n\
         constrain top = 6\n",
    )
    .expect("write model");
    for kind in ["lp", "mps"] {
        let out = dir.path().join(format!("infeasible.{kind}"));
        assert_eq!(emit(&path, kind, &out), 0, "{kind}");
        let solution = tool(&python, "highs_solve.py", &out);
        assert_eq!(solution["status"], "Infeasible", "{kind}: {solution}");
    }
}

#[test]
fn gmsh_meshes_every_example_with_meshcs_counts() {
    let Some(python) = python("gmsh") else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let mut grids = Vec::new();
    let mut compared = Vec::new();
    for path in examples() {
        let stem = path.file_stem().unwrap().to_string_lossy().to_string();
        let out = dir.path().join(format!("{stem}.geo"));
        let (reference, stats) = mesh_and_check_curves(&python, &path, &out);
        compared.extend(
            check_quality(&reference, &stats, &stem)
                .into_iter()
                .map(|name| format!("{stem}/{name}")),
        );
        grids.extend(
            check_surfaces(&reference, &stats, &path.display().to_string())
                .into_iter()
                .map(|(name, kind)| format!("{stem}/{name} {kind}")),
        );
    }
    // Every mapped example was compared, corners on vertices and on mesh nodes, 2D and 3D, and
    // the triangle (its three quads together).
    for surface in [
        "plate/plate",
        "octagon/octagon",
        "l-bracket/bracket",
        "disk/disk",
        "circle-union/lens_union",
        "box/bottom_face",
        "triangle/gusset",
    ] {
        assert!(
            compared.iter().any(|c| c == surface),
            "{surface} not in {compared:?}"
        );
    }
    // The corners-on-nodes examples and the triangle are among the structured grids checked.
    for grid in [
        "disk/disk node-map",
        "circle-union/lens_union node-map",
        "triangle/gusset triangle",
    ] {
        assert!(grids.iter().any(|g| g == grid), "{grid} not in {grids:?}");
    }
    // The one map that folds: the L-bracket, whose side runs over its reflex corner (corner
    // picking on vertices cannot avoid it); meshc warns for it and for no other surface
    // (`check_fold_warnings`, in `mesh_and_check_curves`).
    let folded: Vec<&String> = grids.iter().filter(|g| g.contains(" folded ")).collect();
    assert_eq!(folded.len(), 1, "{folded:?}");
    assert!(
        folded[0].starts_with("l-bracket/bracket folded -"),
        "{folded:?}"
    );
}

/// meshc's preview quality of every mapped surface (`solve --quality`) is gmsh's own: the
/// smallest and the mean `minSJ` of the elements gmsh made from the `.geo`, to 1e-6. Returns the
/// surfaces compared.
fn check_quality(reference: &Reference, stats: &Value, what: &str) -> Vec<String> {
    let assignment = reference.assignment.as_ref().expect("the model solves");
    let mut compared = Vec::new();
    for (surface, layout) in meshc::solution::layouts(&reference.model, &reference.corners) {
        let Some(q) = meshc::solution::preview::surface_quality(
            &reference.model,
            (surface, layout),
            assignment,
        ) else {
            continue;
        };
        let got = &stats["surfaces"][surface.name.as_str()];
        let (min, mean) = (
            got["min_sj"].as_f64().expect("min_sj"),
            got["mean_sj"].as_f64().expect("mean_sj"),
        );
        assert!(
            (q.min_scaled_jacobian - min).abs() < 1e-6
                && (q.mean_scaled_jacobian - mean).abs() < 1e-6,
            "{what}: surface `{}`: meshc {q:?}, gmsh min {min} mean {mean}",
            surface.name
        );
        assert_eq!(got["quads"], q.cells, "{what}: `{}`", surface.name);
        compared.push(surface.name.to_string());
    }
    compared
}

/// Every surface as gmsh meshed it: no triangles; a mapped surface (corners on vertices or on
/// mesh nodes) exactly the i × j grid of meshc's side sums, (i + 1)(j + 1) nodes, every interior
/// node in four quads; any other surface some quads. Returns the mapped surfaces checked, with
/// `map` or `node-map`.
fn check_surfaces(reference: &Reference, stats: &Value, what: &str) -> Vec<(String, &'static str)> {
    let model = &reference.model;
    let assignment = reference.assignment.as_ref().expect("the model solves");
    let mut grids = Vec::new();
    for layout in &reference.corners.layouts {
        let surface = &model.surfaces[layout.surface.0];
        let got = &stats["surfaces"][surface.name.as_str()];
        assert_eq!(got["triangles"], 0, "{what}: surface `{}`", surface.name);
        let kind = match layout.kind {
            LayoutKind::Map { .. } => "map",
            LayoutKind::NodeMap { .. } => "node-map",
            LayoutKind::Triangle { .. } if surface.holes.is_empty() => {
                // Three transfinite quads meeting at a centre: with sides a, b, c and s half
                // their sum, the quads are (s − a)(s − b) + (s − b)(s − c) + (s − c)(s − a).
                let (_, sides) = meshc::solution::surface_sides(model, surface, layout, assignment);
                let s: i64 = sides.iter().map(|x| x.intervals).sum::<i64>() / 2;
                let k: Vec<i64> = sides.iter().map(|x| s - x.intervals).collect();
                assert_eq!(
                    got["quads"],
                    k[0] * k[1] + k[1] * k[2] + k[2] * k[0],
                    "{what}: triangle `{}`: {got}",
                    surface.name
                );
                assert_eq!(
                    got["folded"], 0,
                    "{what}: triangle `{}`: {got}",
                    surface.name
                );
                grids.push((surface.name.to_string(), "triangle"));
                continue;
            }
            LayoutKind::Submap { .. }
                if check_submap(reference, surface, layout, stats, what).is_some() =>
            {
                grids.push((surface.name.to_string(), "submap"));
                continue;
            }
            LayoutKind::Triangle { .. } | LayoutKind::Pave | LayoutKind::Submap { .. } => {
                assert!(
                    got["quads"].as_i64().is_some_and(|q| q > 0),
                    "{what}: surface `{}` has no quads: {got}",
                    surface.name
                );
                continue;
            }
        };
        let (_, sides) = meshc::solution::surface_sides(model, surface, layout, assignment);
        let (i, j) = (sides[0].intervals, sides[1].intervals);
        assert_eq!(
            got["quads"],
            i * j,
            "{what}: surface `{}` quads",
            surface.name
        );
        assert_eq!(
            got["nodes"],
            (i + 1) * (j + 1),
            "{what}: surface `{}` nodes",
            surface.name
        );
        // Structured: every interior node is shared by exactly four quads.
        let valence = got["interior_valence"].as_object().expect("valences");
        let interior = (i - 1).max(0) * (j - 1).max(0);
        if interior > 0 {
            assert_eq!(valence.len(), 1, "{what}: {valence:?}");
            assert_eq!(valence["4"], interior, "{what}: {valence:?}");
        }
        // Not folded: every quad convex and well shaped, by gmsh's own quality and by its
        // corner angles against the surface's orientation (gmsh's minSICN measures each
        // element against its own normal, so it misses a region folded over as a whole).
        let sicn = got["min_sicn"].as_f64().expect("min_sicn");
        let sine = got["min_corner_sine"].as_f64().expect("min_corner_sine");
        if reflex_vertex_in_a_side(surface, &layout.kind) {
            // A map whose side runs over a reflex vertex (an L-shape's inner corner): the
            // patch folds there whatever the corners; only reported (`docs/gmsh.md`).
            grids.push((format!("{} folded {sine}", surface.name), kind));
            continue;
        }
        assert!(
            sicn > MIN_QUALITY && sine > MIN_QUALITY && got["folded"] == 0,
            "{what}: surface `{}` has folded or poor quads: {got}",
            surface.name
        );
        grids.push((surface.name.to_string(), kind));
    }
    grids
}

/// A submapped surface as gmsh meshed it from the `.geo` export, when meshc cut it into
/// patches (else `None`): only quads, its interior nodes each in four quads, and its gmsh
/// surfaces exactly meshc's patches, each its own i × j grid with (i + 1)(j + 1) nodes, every
/// interior node in four quads, and gmsh's `minSJ` the patch's own as meshc computes it (to
/// 1e-6). Returns each patch's (i, j) and `minSJ`.
fn check_submap(
    reference: &Reference,
    surface: &meshc::model::Surface,
    layout: &meshc::corners::Layout,
    stats: &Value,
    what: &str,
) -> Option<Vec<(i64, i64, f64)>> {
    use meshc::solution::submap::{submap_geometry, submap_layout};
    let model = &reference.model;
    let values = &reference
        .assignment
        .as_ref()
        .expect("the model solves")
        .values;
    let l = submap_layout(model, surface, layout, values).ok()?;
    let g = submap_geometry(model, surface, &l, values).expect("patch geometry");
    let name = surface.name.as_str();
    let got = &stats["surfaces"][name];
    let mut expected: Vec<(i64, i64, f64)> = l
        .patches
        .iter()
        .zip(&g.patches)
        .map(|(p, n)| {
            let q = meshc::corners::tfi::quality(&n.nodes, n.corners).expect("a grid");
            // Sorted: gmsh's element counts tell i × j from j × i only by the patch's place.
            let (a, b) = p.size();
            (a.min(b), a.max(b), q.min_scaled_jacobian)
        })
        .collect();
    let cells: i64 = expected.iter().map(|&(a, b, _)| a * b).sum();
    let inside: i64 = expected.iter().map(|&(a, b, _)| (a - 1) * (b - 1)).sum();
    assert_eq!(got["triangles"], 0, "{what}: submap `{name}`: {got}");
    assert_eq!(got["other"], 0, "{what}: submap `{name}`: {got}");
    assert_eq!(got["quads"], cells, "{what}: submap `{name}`: {got}");
    let valence = got["interior_valence"].as_object().expect("valences");
    if inside > 0 {
        assert_eq!(valence.len(), 1, "{what}: `{name}`: {valence:?}");
        assert_eq!(valence["4"], inside, "{what}: `{name}`: {valence:?}");
    }
    let entities = got["entities"].as_array().expect("entities");
    assert_eq!(entities.len(), l.patches.len(), "{what}: `{name}`: {got}");
    let mut meshed: Vec<(i64, i64, f64)> = Vec::new();
    for e in entities {
        let patch = &stats["surface_entities"][e.to_string().as_str()];
        assert_eq!(patch["triangles"], 0, "{what}: `{name}` patch {e}: {patch}");
        let quads = patch["quads"].as_i64().expect("quads");
        let nodes = patch["nodes"].as_i64().expect("nodes");
        let sj = patch["min_sj"].as_f64().expect("min_sj");
        // The patch with this many quads and nodes: i × j and (i + 1)(j + 1) fix {i, j}.
        let size = expected
            .iter()
            .find(|&&(a, b, _)| a * b == quads && (a + 1) * (b + 1) == nodes)
            .unwrap_or_else(|| {
                panic!("{what}: `{name}` patch {e} is no patch of meshc's: {patch} {expected:?}")
            });
        let interior = (size.0 - 1) * (size.1 - 1);
        let v = patch["interior_valence"].as_object().expect("valences");
        if interior > 0 {
            assert_eq!(v.len(), 1, "{what}: `{name}` patch {e}: {patch}");
            assert_eq!(v["4"], interior, "{what}: `{name}` patch {e}: {patch}");
        }
        meshed.push((size.0, size.1, sj));
    }
    let key = |x: &(i64, i64, f64)| (x.0, x.1, (x.2 * 1e6).round() as i64);
    expected.sort_by_key(key);
    meshed.sort_by_key(key);
    assert_eq!(expected.len(), meshed.len());
    for (m, e) in meshed.iter().zip(&expected) {
        assert!(
            m.0 == e.0 && m.1 == e.1 && (m.2 - e.2).abs() < 1e-6,
            "{what}: `{name}`: gmsh {meshed:?}, meshc {expected:?}"
        );
    }
    Some(meshed)
}

/// Every example and fixture with a submapped surface, through `--emit geo` and gmsh: each
/// submap meshed as meshc's structured patches (`check_submap`), every curve with exactly its
/// count (`mesh_and_check_curves`). The examples' patches have `minSJ` at least 0.3.
#[test]
fn gmsh_meshes_every_submap_as_its_structured_patches() {
    let Some(python) = python("gmsh") else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let mut files = examples();
    for area in ["corners", "emit", "syntax", "solve"] {
        let mut more: Vec<PathBuf> = std::fs::read_dir(root().join("tests/cases").join(area))
            .expect("fixtures")
            .map(|e| e.expect("entry").path())
            .filter(|p| p.extension().is_some_and(|e| e == "mesh"))
            .collect();
        more.sort();
        files.extend(more);
    }
    let mut patched: Vec<String> = Vec::new();
    for path in files {
        // Only files that solve (the fixtures include errors and infeasible models).
        let text = std::fs::read_to_string(&path).expect("readable");
        let compiled = compile(
            &Source::new("f", text),
            &Options::default(),
            Stage::Intervals,
        );
        if compiled.assignment.is_none() || compiled.corners.is_none() {
            continue;
        }
        let r = reference(&path);
        let Some(assignment) = &r.assignment else {
            continue;
        };
        let submaps: Vec<_> = meshc::solution::layouts(&r.model, &r.corners)
            .filter(|(_, l)| matches!(l.kind, LayoutKind::Submap { .. }))
            .filter(|(s, l)| {
                meshc::solution::submap::submap_layout(&r.model, s, l, &assignment.values).is_ok()
            })
            .map(|(s, l)| (s.clone(), l.clone()))
            .collect();
        if submaps.is_empty() {
            continue;
        }
        let stem = path.file_stem().unwrap().to_string_lossy().to_string();
        let out = dir.path().join(format!("{stem}.geo"));
        let (reference, stats) = mesh_and_check_curves(&python, &path, &out);
        for (surface, layout) in &submaps {
            let patches =
                check_submap(&reference, surface, layout, &stats, &stem).expect("laid out");
            let example = path.starts_with(root().join("examples"));
            for &(a, b, sj) in &patches {
                eprintln!(
                    "{stem}/{}: patch {a} x {b}, gmsh minSJ {sj:.3}",
                    surface.name
                );
                if example {
                    assert!(sj >= 0.3, "{stem}/{}: {patches:?}", surface.name);
                }
            }
            patched.push(format!("{stem}/{}", surface.name));
        }
    }
    for expected in [
        "heat-sink/sink",
        "l-block/front",
        "l-block/back",
        "submap-square-hole/frame",
        "submap-sides-json/frame",
        "submap-u-slanted/u_plate",
        "submap-tunnel-box-geo/left",
        "submap-tunnel-box-geo/right",
    ] {
        assert!(
            patched.iter().any(|p| p == expected),
            "{expected} not in {patched:?}"
        );
    }
}

/// Twenty column polygons (a pseudo-random sequence: column k spans its width in x and
/// [bottom, top] in y, neighbours overlapping, every curve `size 0.5` so counts are twice the
/// lengths), half with a square hole in each wide and tall column: gmsh meshes every one as
/// meshc's structured patches, quads only, with every curve's count (`check_submap`).
#[test]
fn gmsh_meshes_random_stepped_submaps_as_their_patches() {
    let Some(python) = python("gmsh") else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let mut seed: u64 = 0x5eed;
    let mut next = |n: u64| {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((seed >> 33) % n) as i64
    };
    let mut patches = 0;
    for case in 0..20 {
        let columns = 1 + next(5) as usize;
        let widths: Vec<i64> = (0..columns).map(|_| 1 + next(4)).collect();
        let bottom: Vec<i64> = (0..columns).map(|_| next(3)).collect();
        let mut top: Vec<i64> = bottom.iter().map(|b| b + 1 + next(6)).collect();
        for k in 1..columns {
            top[k] = top[k].max(bottom[k - 1] + 1);
            top[k - 1] = top[k - 1].max(bottom[k] + 1);
        }
        let mut outer: Vec<(i64, i64)> = Vec::new();
        let mut x = 0;
        for k in 0..columns {
            outer.push((x, bottom[k]));
            outer.push((x + widths[k], bottom[k]));
            x += widths[k];
        }
        for k in (0..columns).rev() {
            outer.push((x, top[k]));
            outer.push((x - widths[k], top[k]));
            x -= widths[k];
        }
        outer.dedup();
        if outer.first() == outer.last() {
            outer.pop();
        }
        let n = outer.len();
        let outer: Vec<(i64, i64)> = (0..n)
            .filter(|&k| {
                let (a, b, c) = (outer[(k + n - 1) % n], outer[k], outer[(k + 1) % n]);
                (b.0 - a.0) * (c.1 - b.1) - (b.1 - a.1) * (c.0 - b.0) != 0
            })
            .map(|k| outer[k])
            .collect();
        let mut text = String::from("default size 0.5\n");
        let loop_of = |name: &str, points: &[(i64, i64)], text: &mut String| {
            for (k, p) in points.iter().enumerate() {
                text.push_str(&format!("vertex {name}v{k} ({}, {})\n", p.0, p.1));
            }
            (0..points.len())
                .map(|k| {
                    let next = (k + 1) % points.len();
                    text.push_str(&format!("curve {name}c{k} {name}v{k} -> {name}v{next}\n"));
                    format!("{name}c{k}")
                })
                .collect::<Vec<_>>()
                .join(" ")
        };
        let names = loop_of("o", &outer, &mut text);
        let mut holes = String::new();
        let mut x = 0;
        for k in 0..columns {
            if case % 2 == 1 && widths[k] >= 3 && top[k] - bottom[k] >= 3 {
                let (x0, x1, y0, y1) = (x + 1, x + widths[k] - 1, bottom[k] + 1, top[k] - 1);
                let h = loop_of(
                    &format!("h{k}"),
                    &[(x0, y0), (x1, y0), (x1, y1), (x0, y1)],
                    &mut text,
                );
                holes.push_str(&format!("    hole {h}\n"));
            }
            x += widths[k];
        }
        text.push_str(&format!(
            "surface p submap {{\n    loop {names}\n{holes}}}\n"
        ));
        let path = dir.path().join(format!("stepped-{case}.mesh"));
        std::fs::write(&path, &text).expect("written");
        let (reference, stats) = mesh_and_check_curves(
            &python,
            &path,
            &dir.path().join(format!("stepped-{case}.geo")),
        );
        let (surface, layout) = meshc::solution::layouts(&reference.model, &reference.corners)
            .next()
            .expect("laid out");
        let meshed = check_submap(&reference, surface, layout, &stats, &text)
            .unwrap_or_else(|| panic!("no patches:\n{text}"));
        for &(_, _, sj) in &meshed {
            assert!((sj - 1.0).abs() < 1e-6, "{text}: {meshed:?}");
        }
        patches += meshed.len();
    }
    assert!(patches > 40, "{patches} patches");
}

/// The worst quad a mapped surface may have, as gmsh's minSICN and as the sine of its worst
/// corner angle (1 for a square, 0 for a degenerate quad, below for a folded one).
const MIN_QUALITY: f64 = 0.1;

/// Whether a map with corners on vertices has a reflex vertex inside one of its sides.
fn reflex_vertex_in_a_side(surface: &meshc::model::Surface, kind: &LayoutKind) -> bool {
    let LayoutKind::Map { corners, .. } = kind else {
        return false;
    };
    surface
        .outer
        .uses
        .iter()
        .enumerate()
        .any(|(i, u)| !corners.contains(&i) && u.angle > std::f64::consts::PI + 1e-6)
}

/// meshc warns (`W0601`) exactly for the surfaces whose gmsh mesh has folded or non-convex
/// quads (`gmsh_stats.py`'s `folded`), and only for mapped ones (the transfinite surfaces).
fn check_fold_warnings(reference: &Reference, stats: &Value, stderr: &str, what: &str) {
    let mut folded = 0;
    for layout in &reference.corners.layouts {
        let surface = &reference.model.surfaces[layout.surface.0];
        let name = surface.name.as_str();
        let gmsh_folds = stats["surfaces"][name]["folded"]
            .as_i64()
            .unwrap_or_else(|| panic!("{what}: no `folded` for `{name}`: {stats}"))
            > 0;
        let warned = stderr.contains(&format!("gmsh's transfinite mesh of `{name}` folds"));
        assert_eq!(
            warned,
            gmsh_folds,
            "{what}: surface `{name}` ({}): gmsh {}, meshc {}: {}\n{stderr}",
            layout.scheme.as_str(),
            if gmsh_folds {
                "folds it"
            } else {
                "does not fold it"
            },
            if warned { "warns" } else { "does not warn" },
            stats["surfaces"][name]
        );
        if warned {
            assert!(
                matches!(
                    layout.kind,
                    LayoutKind::Map { .. } | LayoutKind::NodeMap { .. }
                ),
                "{what}: `{name}` is not mapped"
            );
            folded += 1;
        }
    }
    assert_eq!(stderr.matches("W0601").count(), folded, "{what}: {stderr}");
}

/// Every gmsh curve (each piece of a model curve that was cut) has the nodes its
/// `Transfinite Curve` line asks for: gmsh honoured every count, piece by piece.
fn check_pieces(geo: &str, stats: &Value, what: &str) {
    let mut checked = 0;
    for line in geo.lines() {
        let Some(rest) = line.strip_prefix("Transfinite Curve {") else {
            continue;
        };
        let (tag, nodes) = rest
            .trim_end_matches(';')
            .split_once("} = ")
            .unwrap_or_else(|| panic!("{what}: odd line {line}"));
        let nodes: i64 = nodes.parse().expect("a node count");
        let got = &stats["curve_entities"][tag];
        assert_eq!(got["nodes"], nodes, "{what}: gmsh curve {tag}: {got}");
        assert_eq!(
            got["elements"],
            nodes - 1,
            "{what}: gmsh curve {tag}: {got}"
        );
        checked += 1;
    }
    assert!(checked > 0, "{what}: no transfinite curve");
}

/// Write one model's `.geo` to `out`, mesh it, and check that gmsh printed no warning or error,
/// every gmsh curve (piece) has its transfinite count and every model curve its intervals
/// (+ 1 nodes, or as many for a closed curve); returns meshc's reference and gmsh's statistics.
fn mesh_and_check_curves(python: &Path, path: &Path, out: &Path) -> (Reference, Value) {
    let what = path.display().to_string();
    let reference = reference(path);
    let assignment = reference
        .assignment
        .clone()
        .unwrap_or_else(|| panic!("{what} solves"));
    let (exit, stderr) = emit_with_stderr(path, "geo", out);
    assert_eq!(exit, 0, "{what}: {stderr}");
    let stats = tool(python, "gmsh_stats.py", out);
    assert_eq!(stats["errors"], Value::Array(vec![]), "{what}: {stats}");
    assert_eq!(stats["warnings"], Value::Array(vec![]), "{what}: {stats}");
    check_fold_warnings(&reference, &stats, &stderr, &what);
    let geo = std::fs::read_to_string(out).expect("written");
    check_pieces(&geo, &stats, &what);
    for (i, curve) in reference.model.curves.iter().enumerate() {
        if curve.geometry.is_some() {
            let n = assignment.intervals[i];
            let got = &stats["curves"][curve.name.as_str()];
            assert_eq!(
                got["elements"], n,
                "{what}: curve `{}`: {stats}",
                curve.name
            );
            let nodes = if curve.is_closed() { n } else { n + 1 };
            assert_eq!(
                got["nodes"], nodes,
                "{what}: curve `{}`: {stats}",
                curve.name
            );
        }
    }
    (reference, stats)
}

/// A polyline side stays one transfinite curve of a structured grid; arcs beyond half a turn
/// are cut on their nodes; a 270° arc of one interval (in no surface) becomes a spline.
#[test]
fn gmsh_meshes_polylines_and_long_arcs_with_their_counts() {
    let Some(python) = python("gmsh") else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("shapes.mesh");
    std::fs::write(
        &path,
        "default size 0.5\n\
         vertex a (0, 0)\nvertex b (6, 0)\nvertex c (6, 3)\nvertex d (0, 3)\n\
         curve bottom a -> b via (2, -0.5) (4, 0.5)\ncurve right b -> c\ncurve top c -> d\ncurve left d -> a\n\
         surface plate map { loop bottom right top left }\n\
         vertex e (10, 0)\nvertex f (10, 2)\nvertex g (14, 0)\n\
         curve bow e -> f arc center (10, 1) cw\ncurve back f -> e\n\
         surface lens pave { loop bow back }\n\
         vertex u (22, 0)\nvertex w (20, 2)\n\
         curve hook u -> w arc center (20, 0) cw hard 1\n",
    )
    .expect("write model");
    let (reference, stats) = mesh_and_check_curves(&python, &path, &dir.path().join("model.geo"));
    let intervals = &reference.assignment.as_ref().unwrap().intervals;
    let n = |name: &str| intervals[reference.model.curve_named(name).unwrap().0];
    let (i, j) = (n("bottom"), n("right"));
    let plate = &stats["surfaces"]["plate"];
    assert_eq!(plate["quads"], i * j, "{stats}");
    assert_eq!(plate["nodes"], (i + 1) * (j + 1), "{stats}");
    assert!(
        stats["surfaces"]["lens"]["quads"].as_i64().unwrap() > 0,
        "{stats}"
    );
    assert_eq!(stats["surfaces"]["lens"]["triangles"], 0, "{stats}");
    let geo = std::fs::read_to_string(dir.path().join("model.geo")).unwrap();
    assert!(geo.contains("BSpline("), "the polyline is one B-spline");
    assert!(
        geo.lines().any(|l| l.starts_with("Spline(")),
        "the one-interval hook is a spline"
    );
    assert!(
        geo.lines().any(|l| l.starts_with("Circle(")),
        "the lens's half turn is cut"
    );
}

/// Corners on mesh nodes of curves that two surfaces share: a union of two circles meshed as a
/// lens and two crescents, all mapped with only two vertices each, none folded. Each inner arc
/// is cut at the lens's corners (the crescents hold none on their concave side), and both
/// surfaces' loops list the same pieces. A closed
/// polyline (an octagon) is cut on its nodes too, and a half disk's arc, cut for its corners,
/// is part of one side of a mapped frame with corners on vertices.
#[test]
fn gmsh_maps_surfaces_whose_corners_sit_on_shared_curves() {
    let Some(python) = python("gmsh") else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("lens.mesh");
    std::fs::write(
        &path,
        "default size 0.4\n\
         vertex upper (0, 2.2360679775)\nvertex lower (0, -2.2360679775)\n\
         curve west_arc upper -> lower arc center (-2, 0) ccw\n\
         curve east_arc lower -> upper arc center (2, 0) ccw\n\
         curve inner_w upper -> lower arc center (2, 0) ccw\n\
         curve inner_e lower -> upper arc center (-2, 0) ccw\n\
         surface west map { loop west_arc -inner_w }\n\
         surface lens map { loop inner_w inner_e }\n\
         surface east map { loop east_arc -inner_e }\n\
         vertex o (13, 0)\n\
         curve rim o -> o via (12.1213, 2.1213) (10, 3) (7.8787, 2.1213) (7, 0) \
         (7.8787, -2.1213) (10, -3) (12.1213, -2.1213)\n\
         surface octagon map { loop rim }\n\
         vertex a (0, 10)\nvertex b (4, 10)\nvertex p (-2, 10)\nvertex q (6, 10)\n\
         vertex r (6, 15)\nvertex s (-2, 15)\n\
         curve chord a -> b\ncurve bulge b -> a arc center (2, 10) ccw\n\
         curve pa p -> a\ncurve bq b -> q\ncurve qr q -> r\ncurve rs r -> s\ncurve sp s -> p\n\
         surface cap map { loop chord bulge }\n\
         surface frame map { loop pa -bulge bq qr rs sp }\n",
    )
    .expect("write model");
    let (reference, stats) = mesh_and_check_curves(&python, &path, &dir.path().join("model.geo"));
    let grids = check_surfaces(&reference, &stats, "lens");
    let names: Vec<&str> = grids
        .iter()
        .filter(|(_, kind)| *kind == "node-map")
        .map(|(name, _)| name.as_str())
        .collect();
    assert_eq!(names, ["west", "lens", "east", "octagon", "cap"]);
    // The frame's corners are vertices; its side p -> q runs over the cut bulge.
    assert!(grids.contains(&("frame".to_string(), "map")), "{grids:?}");
    // Each inner arc holds corners of two surfaces, so it is cut at both surfaces' nodes.
    let corners_on = |surface: &str, curve: &str| -> Vec<i64> {
        let model = &reference.model;
        let s = model
            .surfaces
            .iter()
            .position(|s| s.name == surface)
            .unwrap();
        let layout = reference
            .corners
            .layouts
            .iter()
            .find(|l| l.surface.0 == s)
            .unwrap();
        let (at, _) = meshc::solution::surface_sides(
            model,
            &model.surfaces[s],
            layout,
            reference.assignment.as_ref().unwrap(),
        );
        at.iter()
            .filter_map(|c| match c {
                meshc::solution::CornerAt::Node { curve: c, node }
                    if model.curves[c.0].name == curve =>
                {
                    Some(*node)
                }
                _ => None,
            })
            .collect()
    };
    let geo = std::fs::read_to_string(dir.path().join("model.geo")).unwrap();
    assert_eq!(corners_on("cap", "bulge").len(), 4);
    assert!(corners_on("frame", "bulge").is_empty());
    for (curve, a, b) in [("inner_w", "lens", "west"), ("inner_e", "lens", "east")] {
        // The inner arc is convex for the lens, which holds corners there, and concave for the
        // crescent, which holds none (a corner there would make a non-convex cell); the
        // crescent's loop runs over the lens's pieces and is still a clean grid (above).
        let mut nodes = corners_on(a, curve);
        let theirs = corners_on(b, curve);
        assert!(
            !nodes.is_empty() && theirs.is_empty(),
            "{curve}: {nodes:?} {theirs:?}"
        );
        nodes.sort_unstable();
        nodes.dedup();
        let cut = format!(
            "// cut at nodes {} (corners on mesh nodes, or where a triangle's quads meet)",
            nodes
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
        let header = format!("// curve {curve}: ");
        let at = geo.find(&header).expect("curve written");
        assert!(
            geo[at..].lines().nth(1) == Some(cut.as_str()),
            "{curve}: {geo}"
        );
    }
}

/// Mapped squares whose top is a polyline notched towards the bottom (no reflex vertex: the
/// bend is inside one curve): a centred notch meshes cleanly, notches pushed towards a
/// corner fold gmsh's transfinite grid, and meshc warns for exactly those
/// (`check_fold_warnings`), naming the notched curve.
#[test]
fn gmsh_folds_a_notched_map_exactly_where_meshc_warns() {
    let Some(python) = python("gmsh") else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("notches.mesh");
    let mut text = String::from("default size 0.4\n");
    for (k, (name, notch)) in [
        ("centred", (2.0, 1.0)),
        ("skew", (3.0, 1.0)),
        ("deep", (3.5, 0.8)),
    ]
    .iter()
    .enumerate()
    {
        let x = 10.0 * k as f64;
        text += &format!(
            "vertex {name}_a ({x}, 0)\nvertex {name}_b ({}, 0)\nvertex {name}_c ({}, 4)\n\
             vertex {name}_d ({x}, 4)\n\
             curve {name}_bottom {name}_a -> {name}_b\ncurve {name}_right {name}_b -> {name}_c\n\
             curve {name}_top {name}_c -> {name}_d via ({}, {})\n\
             curve {name}_left {name}_d -> {name}_a\n\
             surface {name} map {{ loop {name}_bottom {name}_right {name}_top {name}_left }}\n",
            x + 4.0,
            x + 4.0,
            x + notch.0,
            notch.1
        );
    }
    std::fs::write(&path, text).expect("write model");
    let out = dir.path().join("notches.geo");
    let (reference, stats) = mesh_and_check_curves(&python, &path, &out);
    let folded: Vec<&str> = ["centred", "skew", "deep"]
        .into_iter()
        .filter(|name| stats["surfaces"][name]["folded"].as_i64().unwrap_or(0) > 0)
        .collect();
    assert_eq!(folded, ["skew", "deep"], "{stats}");
    // Every square is mapped on its four vertices: the warning is about gmsh's patch.
    assert!(reference
        .corners
        .layouts
        .iter()
        .all(|l| matches!(l.kind, LayoutKind::Map { .. })));
    let (_, stderr) = emit_with_stderr(&path, "geo", &out);
    // No reflex vertex to name: the curve nearest the worst cell, the notched top.
    for name in ["skew", "deep"] {
        let message = format!("gmsh's transfinite mesh of `{name}` folds near curve `{name}_top`");
        assert!(stderr.contains(&message), "{stderr}");
    }
}

/// `auto` gives up a map whose gmsh grid would fold (the notched coin, the I-beam flange), takes
/// other corners that do not (the L), and keeps a map that does not fold (the thin bent strip):
/// meshed by gmsh from the `.geo` export, every
/// surface `auto` maps has no folded quad and a worst corner sine and minSICN above 0.1, with
/// no W0601.
#[test]
fn auto_maps_only_what_gmsh_meshes_without_folds() {
    let Some(python) = python("gmsh") else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    for (fixture, surface, scheme) in [
        ("auto-coin-notch", "coin", "pave"),
        ("auto-ibeam-flange", "flange", "pave"),
        ("auto-thin-strip", "strip", "map"),
        ("auto-l-next-corners", "plate", "map"),
    ] {
        let path = root().join(format!("tests/cases/corners/{fixture}.mesh"));
        let out = dir.path().join(format!("{fixture}.geo"));
        let (reference, stats) = mesh_and_check_curves(&python, &path, &out);
        let (_, stderr) = emit_with_stderr(&path, "geo", &out);
        assert!(!stderr.contains("W0601"), "{fixture}: {stderr}");
        for layout in &reference.corners.layouts {
            let name = reference.model.surfaces[layout.surface.0].name.as_str();
            assert_eq!(name, surface);
            assert_eq!(layout.scheme.as_str(), scheme, "{fixture}");
            let got = &stats["surfaces"][name];
            assert_eq!(got["triangles"], 0, "{fixture}: {got}");
            if matches!(layout.kind, LayoutKind::Map { .. }) {
                let sine = got["min_corner_sine"].as_f64().expect("min_corner_sine");
                let sicn = got["min_sicn"].as_f64().expect("min_sicn");
                assert!(
                    got["folded"] == 0 && sine > MIN_QUALITY && sicn > MIN_QUALITY,
                    "{fixture}: {got}"
                );
            }
        }
    }
}

/// A hexable volume's cuts are embedded in their surfaces and keep their counts: the tunnel
/// block's two holed end faces (`left`, `right`: surfaces 5 and 6), each cut to its hole.
#[test]
fn gmsh_embeds_a_hexable_cut_with_its_count() {
    let Some(python) = python("gmsh") else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let path = root().join("examples/box-with-hole.mesh");
    let (reference, stats) = mesh_and_check_curves(&python, &path, &dir.path().join("model.geo"));
    let cuts: Vec<&str> = reference
        .model
        .curves
        .iter()
        .filter(|c| c.generated)
        .map(|c| c.name.as_str())
        .collect();
    assert_eq!(cuts, ["left_cut1", "right_cut1"]);
    let geo = std::fs::read_to_string(dir.path().join("model.geo")).unwrap();
    assert!(geo.contains("} In Surface {5};"), "{geo}");
    assert!(geo.contains("} In Surface {6};"), "{geo}");
    for face in ["left", "right"] {
        assert!(stats["surfaces"][face]["quads"].as_i64().unwrap() > 0);
        assert_eq!(stats["surfaces"][face]["triangles"], 0, "{stats}");
    }
}

/// The intervals of the named curve in meshc's own assignment.
fn intervals_of(reference: &Reference, name: &str) -> i64 {
    let c = reference.model.curve_named(name).expect("the curve exists");
    reference.assignment.as_ref().expect("solved").intervals[c.0]
}

/// Theorem 1 made concrete: gmsh meshes the hexable box from meshc's `.geo` (its six mapped
/// faces, the `Surface Loop`, `Volume` and `Transfinite Volume`) into hexahedra only, an
/// nx × ny × nz grid of meshc's even counts, with (nx + 1)(ny + 1)(nz + 1) nodes.
#[test]
fn gmsh_meshes_the_hexable_box_into_hexahedra() {
    let Some(python) = python("gmsh") else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let path = root().join("examples/box.mesh");
    let out = dir.path().join("box.geo");
    let reference = reference(&path);
    assert_eq!(emit(&path, "geo", &out), 0);
    let geo = std::fs::read_to_string(&out).unwrap();
    assert!(
        geo.contains("Surface Loop(7) = {1, 2, 3, 4, 5, 6};"),
        "{geo}"
    );
    assert!(geo.contains("Volume(1) = {7};"), "{geo}");
    assert!(geo.contains("Transfinite Volume {1} = {"), "{geo}");
    assert!(geo.contains("Physical Volume(\"box\") = {1};"), "{geo}");
    let stats = tool_with(&python, "gmsh_stats.py", &out, &["3"]);
    assert_eq!(stats["errors"], Value::Array(vec![]), "{stats}");
    assert_eq!(stats["warnings"], Value::Array(vec![]), "{stats}");
    let (nx, ny, nz) = (
        intervals_of(&reference, "bx0"),
        intervals_of(&reference, "by1"),
        intervals_of(&reference, "z00"),
    );
    assert_eq!((nx, ny, nz), (8, 6, 4));
    let volume = &stats["volumes"]["box"];
    assert_eq!(volume["hexahedra"], nx * ny * nz, "{stats}");
    for other in ["tetrahedra", "prisms", "pyramids", "other"] {
        assert_eq!(volume[other], 0, "{other}: {stats}");
    }
    assert_eq!(volume["nodes"], (nx + 1) * (ny + 1) * (nz + 1), "{stats}");
    assert!(volume["min_sicn"].as_f64().unwrap() > 0.99, "{stats}");
}

/// The other hexable examples are no six-faced blocks, so gmsh has no hexahedral algorithm
/// for them (Theorem 1 says a hex mesh exists; building it is not gmsh's): their `Volume` is
/// meshed with tetrahedra, one pyramid on each boundary quad, and nothing inverted.
#[test]
fn gmsh_meshes_the_other_hexable_examples_in_3d() {
    let Some(python) = python("gmsh") else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    for (example, volume) in [("box-with-hole", "block"), ("l-block", "bracket")] {
        let path = root().join(format!("examples/{example}.mesh"));
        let out = dir.path().join(format!("{example}.geo"));
        assert_eq!(emit(&path, "geo", &out), 0);
        let geo = std::fs::read_to_string(&out).unwrap();
        assert!(geo.contains("Volume(1) = {"), "{geo}");
        assert!(!geo.contains("Transfinite Volume"), "{geo}");
        let stats = tool_with(&python, "gmsh_stats.py", &out, &["3"]);
        assert_eq!(stats["errors"], Value::Array(vec![]), "{example}: {stats}");
        assert_eq!(
            stats["warnings"],
            Value::Array(vec![]),
            "{example}: {stats}"
        );
        let quads: i64 = stats["surfaces"]
            .as_object()
            .unwrap()
            .values()
            .map(|s| s["quads"].as_i64().unwrap())
            .sum();
        let v = &stats["volumes"][volume];
        assert_eq!(v["pyramids"], quads, "{example}: {stats}");
        assert!(v["tetrahedra"].as_i64().unwrap() > 0, "{example}: {stats}");
        assert!(v["min_sicn"].as_f64().unwrap() > 0.0, "{example}: {stats}");
    }
}

/// `-o` replaces a file only with a complete export, and a failed write leaves it alone.
#[test]
fn exports_are_written_atomically() {
    let dir = tempfile::tempdir().expect("temp dir");
    let plate = root().join("examples/plate.mesh");
    let out = dir.path().join("plate.lp");
    std::fs::write(&out, "old").unwrap();
    assert_eq!(emit(&plate, "lp", &out), 0);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.starts_with("\\ meshc") && text.ends_with("End\n"),
        "{text}"
    );
    let missing = dir.path().join("no/such/dir/plate.mps");
    let o = Command::new(env!("CARGO_BIN_EXE_meshc"))
        .arg("solve")
        .arg(&plate)
        .args(["--emit", "mps", "-o"])
        .arg(&missing)
        .output()
        .expect("meshc runs");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("E0004"));
    // Without `-o` the export goes to stdout.
    let o = Command::new(env!("CARGO_BIN_EXE_meshc"))
        .arg("solve")
        .arg(&plate)
        .args(["--emit", "geo"])
        .output()
        .expect("meshc runs");
    assert_eq!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stdout).contains("Transfinite Surface {1} = {1, 2, 3, 4};"));
}

/// The fold warning is about the `.geo` file: `solve` (report or JSON) and `check` stay quiet
/// on the L-bracket; with `--emit geo` it is printed, also in the JSON document's diagnostics
/// with `--format json`, and the file is written (exit 0).
#[test]
fn only_the_geo_export_warns_that_gmsh_folds() {
    let bracket = root().join("examples/l-bracket.mesh");
    let run = |args: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_meshc"))
            .args(args)
            .arg(&bracket)
            .output()
            .expect("meshc runs");
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stdout).into_owned(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    for args in [
        &["check"][..],
        &["solve"],
        &["solve", "--format", "json"],
        &["solve", "--emit", "json"],
        &["solve", "--emit", "lp"],
    ] {
        let (code, stdout, stderr) = run(args);
        assert_eq!(code, Some(0), "{args:?}: {stderr}");
        assert!(
            !stdout.contains("W0601") && !stderr.contains("W0601"),
            "{args:?}: {stdout}{stderr}"
        );
    }
    let (code, stdout, stderr) = run(&["solve", "--emit", "geo"]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stdout.contains("Transfinite Surface {1}"), "{stdout}");
    assert!(
        stderr.contains("warning") || stderr.contains("Warning"),
        "{stderr}"
    );
    assert!(
        stderr.contains("gmsh's transfinite mesh of `bracket` folds near `inner`"),
        "{stderr}"
    );
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("bracket.geo");
    let o = Command::new(env!("CARGO_BIN_EXE_meshc"))
        .arg("solve")
        .arg(&bracket)
        .args(["--format", "json", "--emit", "geo", "-o"])
        .arg(&out)
        .output()
        .expect("meshc runs");
    assert_eq!(o.status.code(), Some(0));
    assert!(out.exists());
    let doc: Value = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
    let codes: Vec<&str> = doc["diagnostics"]
        .as_array()
        .expect("diagnostics")
        .iter()
        .filter_map(|d| d["code"].as_str())
        .collect();
    assert_eq!(codes, ["W0601"], "{doc}");
}

/// Triangle primitives are written as three transfinite quads meeting at a centre point, so
/// gmsh meshes them all quads with meshc's counts (Delaunay and blossom left 2 triangles on
/// each of these, `docs/gmsh.md`), also as faces of a volume.
#[test]
fn gmsh_meshes_triangle_primitives_as_three_structured_quads() {
    let Some(python) = python("gmsh") else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let mut triangles = Vec::new();
    for fixture in ["solve/schemes", "solve/hexable-tetrahedron-json"] {
        let path = root().join(format!("tests/cases/{fixture}.mesh"));
        let out = dir.path().join("triangles.geo");
        let (reference, stats) = mesh_and_check_curves(&python, &path, &out);
        let compared = check_quality(&reference, &stats, fixture);
        assert!(
            compared.iter().any(|s| s == "wedge" || s == "slant"),
            "{compared:?}"
        );
        triangles.extend(
            check_surfaces(&reference, &stats, fixture)
                .into_iter()
                .filter(|(_, kind)| *kind == "triangle")
                .map(|(name, _)| name),
        );
        if fixture.contains("tetrahedron") {
            let solid = tool_with(&python, "gmsh_stats.py", &out, &["3"]);
            assert_eq!(solid["errors"], Value::Array(vec![]), "{solid}");
            let tet = &solid["volumes"]["tet"];
            assert!(tet["tetrahedra"].as_i64().is_some_and(|n| n > 0), "{solid}");
        }
    }
    assert_eq!(triangles, ["wedge", "base", "y0", "x0", "slant"]);
}
