//! Time budgets and what a slow model does to each command, as a user sees it (issue 23):
//! `check`'s budget covers `auto`'s rounds and running out is a warning; `solve --time-limit`
//! ends by its limit with the rounds included; `render` draws without counts when its budget
//! runs out; no progress line when stderr is not a terminal; `--emit lp` writes the MILP at
//! once, without solving, with the `auto` choices it was written for in its header.
//!
//! The slow model: two independent parts. `a`, `b`, `c` have real-valued points but no
//! whole-number one, which no simple argument shows, and no `max`, so the search for a point
//! runs until the deadline. `plate` is `auto`, and no scheme works for it (map and submap need
//! left = right, pave an even total): each round of `auto` choosing again (map, submap, pave)
//! solves the whole model again. Before the budget covered the stage and its rounds (the direct
//! methods were not bounded, and every round had a deadline of its own), `check` took 18 s with
//! its budget of 10 s and `check --time-limit 3` 5.5 s, and ended with an error.

#[path = "../benches/models/mod.rs"]
mod models;

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const SLOW: &str = "\
curve a soft 4
curve b soft 4
curve c soft 4
constrain 3 a >= 3 c + 1
constrain c >= b
constrain 3 a <= 3 b + 2
vertex p (0, 0)
vertex q (4, 0)
vertex r (4, 2)
vertex s (0, 2)
curve bottom p -> q
curve right  q -> r
curve top    r -> s
curve left   s -> p
surface plate auto { loop bottom right top left }
constrain top = bottom + 2
constrain left = right + 1
";

fn meshc(args: &[&str], file: &Path) -> (Output, Duration) {
    let started = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_meshc"))
        .args(args)
        .arg(file)
        .output()
        .expect("run meshc");
    (out, started.elapsed())
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn slow_model(dir: &Path) -> std::path::PathBuf {
    let path = dir.join("slow.mesh");
    std::fs::write(&path, SLOW).unwrap();
    path
}

/// The limit plus the stage's grace (0.3 s) plus room for a loaded two-core machine; the rounds
/// with a budget each took three limits and more.
const ROOM: Duration = Duration::from_secs(3);

#[test]
fn checks_budget_covers_autos_rounds_and_running_out_is_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let path = slow_model(dir.path());
    let (out, took) = meshc(&["check", "--time-limit", "3"], &path);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains("[W0503] Warning: `meshc check` ran out of its budget of 3 s"),
        "{stderr}"
    );
    assert!(!stderr.contains("Error"), "{stderr}");
    assert!(took < Duration::from_secs(3) + ROOM, "took {took:?}");

    let (out, _) = meshc(&["check", "--time-limit", "1", "--format", "json"], &path);
    assert_eq!(out.status.code(), Some(0));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let codes: Vec<&str> = doc["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["code"].as_str().unwrap())
        .collect();
    assert_eq!(codes, ["W0503"], "{doc}");
    assert_eq!(doc["diagnostics"][0]["severity"], "warning");
}

#[test]
fn solve_ends_by_its_time_limit_with_autos_rounds() {
    let dir = tempfile::tempdir().unwrap();
    let path = slow_model(dir.path());
    let (out, took) = meshc(&["solve", "--time-limit", "3"], &path);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(4), "{stderr}");
    assert!(
        stderr.starts_with("[E0502] Error: the time limit of 3 s ran out"),
        "{stderr}"
    );
    assert!(took < Duration::from_secs(3) + ROOM, "took {took:?}");
}

/// A pave-only grid of about 10,000 curves (e-pave-10000 of `BENCHMARKS.md`): one parity
/// block whose tied join the matching settles in about 8 s of a release build. Under a shorter
/// limit the level method's join is the answer, not proven, with the bound it reaches. (The
/// matching's reductions and pruning did not look at the deadline, so the direct methods ran
/// on past it, and the stage was abandoned with no assignment: E0502 at 3 s and at 5 s.)
#[test]
fn solve_under_a_short_limit_keeps_the_parity_join_with_its_bound() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pave.mesh");
    let grid = models::SurfaceGrid {
        nx: 67,
        ny: 67,
        seed: 15,
        paved_percent: 100,
        scale: 1.0,
        wmin: 2,
        wmax: 12,
        ..models::SurfaceGrid::default()
    };
    std::fs::write(&path, models::surface_grid(&grid)).unwrap();
    let (out, took) = meshc(&["solve", "--time-limit", "4", "--format", "json"], &path);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(doc["status"], "solved");
    let curves = doc["curves"].as_array().unwrap();
    assert!(curves.len() > 9_000, "{} curves", curves.len());
    assert!(curves.iter().all(|c| c["intervals"].as_i64() >= Some(1)));
    let objective = &doc["objective"];
    if objective["exact"] == false {
        // Not proven: the bound is stated, and (the parity method's first level is exact)
        // the worst deviation meets it.
        assert_eq!(
            objective["lower_bound"], objective["max_relative_deviation"],
            "{objective}"
        );
        assert_eq!(doc["diagnostics"][0]["code"], "W0502", "{doc:?}");
    }
    assert!(took < Duration::from_secs(4) + ROOM, "took {took:?}");
}

#[test]
fn render_draws_without_counts_when_its_budget_runs_out() {
    let dir = tempfile::tempdir().unwrap();
    let path = slow_model(dir.path());
    let svg = dir.path().join("slow.svg");
    let (out, took) = meshc(
        &["render", "--time-limit", "2", "-o", svg.to_str().unwrap()],
        &path,
    );
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains("[W0503] Warning: `meshc render`"),
        "{stderr}"
    );
    assert!(took < Duration::from_secs(2) + ROOM, "took {took:?}");
    let picture = std::fs::read_to_string(&svg).expect("the picture is written");
    assert!(picture.starts_with("<svg"), "{picture}");
    assert!(picture.contains("plate"), "the surface is drawn");
}

#[test]
fn no_progress_line_when_stderr_is_not_a_terminal() {
    let dir = tempfile::tempdir().unwrap();
    let path = slow_model(dir.path());
    // Two seconds: past the second after which a terminal gets a progress line.
    for args in [
        &["check", "--time-limit", "2"][..],
        &["solve", "--time-limit", "2"][..],
    ] {
        let (out, _) = meshc(args, &path);
        let stderr = text(&out.stderr);
        assert!(!stderr.contains("intervals:"), "{args:?}: {stderr}");
        assert!(!stderr.contains('\r'), "{args:?}: {stderr:?}");
        assert!(!stderr.contains("\u{1b}["), "{args:?}: {stderr:?}");
    }
}

/// The same runs on a terminal (a pseudo-terminal from `script`, where it exists) do show it.
#[test]
fn a_long_run_on_a_terminal_shows_its_progress() {
    let script = Path::new("/usr/bin/script");
    if !script.exists() {
        eprintln!("skipped: no /usr/bin/script to run meshc on a pseudo-terminal");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let path = slow_model(dir.path());
    let command = format!(
        "{} check --time-limit 2 {}",
        env!("CARGO_BIN_EXE_meshc"),
        path.display()
    );
    let out = Command::new(script)
        .args(["-q", "-e", "-c", &command, "/dev/null"])
        .stdin(std::process::Stdio::null())
        .output()
        .expect("run script");
    let shown = text(&out.stdout);
    assert!(
        shown.contains("intervals: direct methods, block"),
        "{shown:?}"
    );
    assert!(shown.contains("[W0503]"), "{shown:?}");
    // `--format json` stays silent on a terminal too.
    let command = format!(
        "{} check --time-limit 2 --format json {}",
        env!("CARGO_BIN_EXE_meshc"),
        path.display()
    );
    let out = Command::new(script)
        .args(["-q", "-e", "-c", &command, "/dev/null"])
        .stdin(std::process::Stdio::null())
        .output()
        .expect("run script");
    let shown = text(&out.stdout);
    assert!(!shown.contains("intervals:"), "{shown:?}");
    assert!(shown.contains("\"W0503\""), "{shown:?}");
}

/// A paved grid of `r` × `r` cells 2 to 12 units wide, each curve's goal its length ± 25%: a
/// family on which the interval stage finds no assignment in 30 s today (issue 23), and beside
/// it an `auto` rectangle of its own, so that the model has an `auto` surface.
fn slow_auto_model(r: usize, seed: u64) -> String {
    use std::fmt::Write;
    let mut rng = models::Lcg(seed);
    let mut width = || 2 + rng.next() % 11;
    let xs: Vec<u64> = std::iter::once(0)
        .chain((0..r).scan(0, |at, _| {
            *at += width();
            Some(*at)
        }))
        .collect();
    let ys: Vec<u64> = std::iter::once(0)
        .chain((0..r).scan(0, |at, _| {
            *at += width();
            Some(*at)
        }))
        .collect();
    let mut goal = |length: u64| {
        let noise = (rng.next() % 1001) as f64 / 1000.0 * 0.5 - 0.25;
        format!("soft {:.2}", length as f64 * (1.0 + noise))
    };
    let mut t = String::new();
    for (i, x) in xs.iter().enumerate() {
        for (j, y) in ys.iter().enumerate() {
            let _ = writeln!(t, "vertex v{i}_{j} ({x}, {y})");
        }
    }
    for i in 0..r {
        for j in 0..=r {
            let g = goal(xs[i + 1] - xs[i]);
            let _ = writeln!(t, "curve h{i}_{j} v{i}_{j} -> v{}_{j} {g}", i + 1);
        }
    }
    for j in 0..r {
        for i in 0..=r {
            let g = goal(ys[j + 1] - ys[j]);
            let _ = writeln!(t, "curve w{i}_{j} v{i}_{j} -> v{i}_{} {g}", j + 1);
        }
    }
    for i in 0..r {
        for j in 0..r {
            let _ = writeln!(
                t,
                "surface s{i}_{j} pave {{ loop h{i}_{j} w{}_{j} -h{i}_{} -w{i}_{j} }}",
                i + 1,
                j + 1
            );
        }
    }
    t.push_str(
        "vertex t0 (-30, 0)\nvertex t1 (-10, 0)\nvertex t2 (-10, 5)\nvertex t3 (-30, 5)\n\
         curve t01 t0 -> t1 soft 8\ncurve t12 t1 -> t2 soft 2\n\
         curve t23 t2 -> t3 soft 8\ncurve t30 t3 -> t0 soft 2\n\
         surface tab auto { loop t01 t12 t23 t30 }\n",
    );
    t
}

/// `--emit lp|mps` on that model is written once the model is read and its corners picked, with
/// the `auto` choice it was written for in its header; before, it waited for the solve.
#[test]
fn emit_lp_on_a_slow_auto_model_is_written_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("slow-auto.mesh");
    std::fs::write(&path, slow_auto_model(60, 11)).unwrap();
    // Reading the model and picking corners is all `--emit lp` has to do.
    let (out, read) = meshc(&["corners"], &path);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    for kind in ["lp", "mps"] {
        let file = dir.path().join(format!("slow-auto.{kind}"));
        let (out, took) = meshc(
            &["solve", "--emit", kind, "-o", file.to_str().unwrap()],
            &path,
        );
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{stderr}");
        assert!(
            stderr.contains(&format!(
                "note: the {kind} file is written for `auto`'s first choices of scheme and corners on 1 surface"
            )),
            "{stderr}"
        );
        assert!(took < read * 2 + ROOM, "took {took:?}, reading {read:?}");
        let written = std::fs::read_to_string(&file).expect("the file is written");
        let comment = if kind == "lp" { "\\" } else { "*" };
        let header: Vec<&str> = written
            .lines()
            .take_while(|l| l.starts_with(comment))
            .collect();
        assert!(
            header.contains(&format!("{comment} written without solving, for `auto`'s first choices below; `meshc solve` chooses again for an `auto` surface that leaves the model without an assignment, or whose map folds with the assigned counts:").as_str()),
            "{header:#?}"
        );
        assert_eq!(
            header.last(),
            Some(&format!("{comment}   tab: map, corners t0 t1 t2 t3").as_str()),
            "{header:#?}"
        );
    }
}

/// Corner picking is within the budget too: an exhaustive search over the 8 million corner sets
/// of a 120-gon (about 3 s in a release build, more in a debug one) is stopped at the budget.
#[test]
fn checks_budget_covers_corner_picking() {
    use std::fmt::Write;
    let n = 120;
    let mut model = String::new();
    for k in 0..n {
        let a = std::f64::consts::TAU * k as f64 / n as f64;
        let _ = writeln!(
            model,
            "vertex p{k} ({:.6}, {:.6})",
            1000.0 * a.cos(),
            1000.0 * a.sin()
        );
    }
    for k in 0..n {
        let _ = writeln!(model, "curve c{k} p{k} -> p{} soft 3", (k + 1) % n);
    }
    let names: Vec<String> = (0..n).map(|k| format!("c{k}")).collect();
    let _ = writeln!(model, "surface ring map {{ loop {} }}", names.join(" "));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ring.mesh");
    std::fs::write(&path, model).unwrap();
    let (out, took) = meshc(
        &["check", "--corners", "exhaustive", "--time-limit", "0.5"],
        &path,
    );
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains("[W0503] Warning: `meshc check` ran out of its budget of 0.5 s"),
        "{stderr}"
    );
    assert!(
        stderr.contains("corner picking was still running"),
        "{stderr}"
    );
    assert!(took < Duration::from_millis(500) + ROOM, "took {took:?}");
}
