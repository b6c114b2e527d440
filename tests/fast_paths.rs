//! The fast interval methods against the exact general path, end to end: small models from the
//! benchmark generators (mapped grids with split sides and hard sets, pave-only grids, mixed
//! grids, paved rings) go through the whole pipeline twice, once as `meshc solve` runs and once
//! with every block on the general path, and must get the same counts (the same optimum and
//! the same tie-break), both checked by the independent checker inside the stage. Every
//! network block is also certified optimal by residual cycles
//! (`meshc::intervals::certificate`), which needs no solver and so reaches larger grids.

use meshc::intervals::certificate::{certify, Verdict};
use meshc::intervals::{self, assemble, IntervalOptions, ObjectiveKind};
use meshc::source::Source;
use meshc::{compile, Options, Stage};

#[path = "../benches/models/mod.rs"]
mod models;

fn both_ways(name: &str, text: String, objective: ObjectiveKind) -> (bool, Vec<String>) {
    let source = Source::new(name, text);
    let out = compile(&source, &Options::default(), Stage::Corners);
    assert_eq!(out.exit_code(), 0, "{name}: {:?}", out.diagnostics.first());
    let (model, corners) = (out.model.unwrap(), out.corners.unwrap());
    let fast = IntervalOptions {
        objective,
        ..IntervalOptions::default()
    };
    let general = IntervalOptions {
        general_only: true,
        ..fast
    };
    let (a, da) = intervals::assign(&model, &corners, &fast);
    let (b, db) = intervals::assign(&model, &corners, &general);
    let (a, b) = (
        a.unwrap_or_else(|| panic!("{name}: {da:?}")),
        b.unwrap_or_else(|| panic!("{name}: {db:?}")),
    );
    assert_eq!(
        a.intervals, b.intervals,
        "{name} {objective:?}:\n{}",
        source.text
    );
    assert_eq!(a.values, b.values, "{name} {objective:?}");
    assert!(
        b.proof.exact,
        "{name}: the general path finished, so it is exact"
    );
    certified(name, &model, &corners, objective, &a.values);
    let methods = a
        .proof
        .by_method()
        .iter()
        .filter(|(m, _, _)| *m != intervals::dispatch::Method::General)
        .map(|(m, n, _)| format!("{} {n}", m.as_str()))
        .collect();
    (a.proof.exact, methods)
}

/// Every network block of the solved model certified optimal (the others are not of the
/// certificate's class); returns how many were.
fn certified(
    name: &str,
    model: &meshc::model::Model,
    corners: &meshc::corners::Corners,
    objective: ObjectiveKind,
    values: &[i64],
) -> usize {
    let problem = assemble::assemble(model, corners);
    let mut networks = 0;
    for block in problem.blocks() {
        let x: Vec<i64> = block.variables.iter().map(|v| values[v.0]).collect();
        match certify(&problem, &block, objective, &x) {
            Verdict::Optimal => networks += 1,
            Verdict::NotNetwork => {}
            Verdict::Improvable(steps) => panic!("{name}: not optimal, improved by {steps:?}"),
        }
    }
    networks
}

/// At least 1,000 models by default (`MESHC_SEEDS` seeds × 2 objectives × 4 generators).
#[test]
fn fast_methods_equal_the_general_path_on_generated_models() {
    fast_methods_equal_the_general_path(125);
}

/// The long run: `cargo test --release --test fast_paths -- --ignored` (about 10,000 models on
/// grids one size larger).
#[test]
#[ignore]
fn fast_methods_equal_the_general_path_long_run() {
    fast_methods_equal_the_general_path(1250);
}

fn fast_methods_equal_the_general_path(default_seeds: u64) {
    let mut cases = 0;
    let mut fast_blocks = std::collections::BTreeMap::<String, usize>::new();
    let seeds = std::env::var("MESHC_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default_seeds);
    for seed in 0..seeds {
        for objective in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
            // MESHC_GRID=r runs larger grids (slow: the general path is the reference).
            let r = std::env::var("MESHC_GRID")
                .ok()
                .and_then(|s| s.parse().ok())
                .unwrap_or(if default_seeds > 1000 { 3 } else { 2 });
            let models = [
                ("a", models::mapped_grid(r + (seed % 2) as usize, seed)),
                ("b", models::paved_grid(r, seed)),
                ("c", models::mixed_grid(r, seed)),
                ("ring", models::paved_ring(5 + (seed % 4) as usize, 3)),
            ];
            for (kind, text) in models {
                let (exact, methods) = both_ways(&format!("{kind}-{seed}.mesh"), text, objective);
                assert!(exact, "{kind}-{seed}");
                for m in methods {
                    *fast_blocks
                        .entry(format!("{kind}: {}", m.split(' ').next().unwrap()))
                        .or_default() += 1;
                }
                cases += 1;
            }
        }
    }
    assert!(
        cases >= 1_000 || std::env::var("MESHC_SEEDS").is_ok(),
        "{cases}"
    );
    eprintln!("fast blocks per generator and method: {fast_blocks:?}");
    // The fast methods were exercised, not only the general path.
    for key in [
        "a: necklace",
        "a: chain",
        "b: parity",
        "c: relaxation",
        "ring: parity",
    ] {
        assert!(
            fast_blocks.get(key).copied().unwrap_or(0) >= 10,
            "{key}: {fast_blocks:?}"
        );
    }
}

/// Mapped grids with split sides and hard sets too large for the general path in a test: every
/// block the fast methods settle is certified optimal by residual cycles.
#[test]
fn mapped_grids_beyond_the_general_path_are_certified_optimal() {
    let mut networks = 0;
    for seed in 0..24u64 {
        let r = 5 + (seed % 4) as usize;
        let source = Source::new("a.mesh", models::mapped_grid(r, seed));
        let out = compile(&source, &Options::default(), Stage::Intervals);
        assert_eq!(out.exit_code(), 0, "{:?}", out.diagnostics.first());
        let a = out.assignment.as_ref().expect("solved");
        assert!(a.proof.exact);
        let (model, corners) = (out.model.as_ref().unwrap(), out.corners.as_ref().unwrap());
        networks += certified("a.mesh", model, corners, ObjectiveKind::Relative, &a.values);
    }
    assert!(networks >= 100, "{networks} network blocks certified");
}

/// Brick walls (T-junctions: one network block that is neither a chain nor a necklace) go to
/// the network method: on small walls the same counts as the general path, on walls too large
/// for it every block certified optimal by the independent certificate; a wall whose hard
/// counts contradict each other is reported infeasible (E0501), never solved wrongly.
#[test]
fn brick_walls_are_settled_exactly_by_the_network_method() {
    let mut network_blocks = 0;
    for seed in 0..30u64 {
        let hard = if seed % 3 == 0 { 10 } else { 0 };
        let scale = [1.0, 2.5, 3.3][(seed % 3) as usize];
        let text = models::brick_wall(2 + (seed % 2) as usize, 2, seed, scale, hard);
        let source = Source::new("brick.mesh", text.clone());
        let out = compile(&source, &Options::default(), Stage::Corners);
        if out.exit_code() != 0 {
            continue;
        }
        let (model, corners) = (out.model.unwrap(), out.corners.unwrap());
        let (a, da) = intervals::assign(&model, &corners, &IntervalOptions::default());
        let general = IntervalOptions {
            general_only: true,
            ..IntervalOptions::default()
        };
        let (b, _) = intervals::assign(&model, &corners, &general);
        match (a, b) {
            (Some(a), Some(b)) => {
                assert_eq!(a.intervals, b.intervals, "seed {seed}:\n{text}");
                network_blocks += a
                    .proof
                    .blocks
                    .iter()
                    .filter(|s| s.method == meshc::intervals::dispatch::Method::Network)
                    .count();
            }
            (None, None) => assert!(da.iter().any(|d| d.code == meshc::codes::Code::E0501)),
            (a, b) => panic!(
                "seed {seed}: fast {:?}, general {:?}",
                a.is_some(),
                b.is_some()
            ),
        }
    }
    assert!(
        network_blocks >= 10,
        "{network_blocks} blocks by the network method"
    );
    for seed in 0..4u64 {
        let source = Source::new(
            "brick.mesh",
            models::brick_wall(8 + seed as usize, 6, seed, 3.3, 0),
        );
        let out = compile(&source, &Options::default(), Stage::Intervals);
        assert_eq!(out.exit_code(), 0, "{:?}", out.diagnostics.first());
        let a = out.assignment.as_ref().expect("solved");
        assert!(a.proof.exact, "seed {seed}");
        let (model, corners) = (out.model.as_ref().unwrap(), out.corners.as_ref().unwrap());
        let certified = certified(
            "brick.mesh",
            model,
            corners,
            ObjectiveKind::Relative,
            &a.values,
        );
        assert!(certified >= 1, "seed {seed}");
    }
}

/// A mixed grid too large for the general path (maps, paved cells and triangles in one block)
/// that the bidirected method settles without a proof, and says so everywhere: W0502,
/// `exact: false`, a lower bound no larger than the worst deviation reached (here equal).
#[test]
fn a_large_block_settled_without_proof_says_so() {
    let source = Source::new("c.mesh", models::mixed_grid(22, 13));
    let out = compile(&source, &Options::default(), Stage::Intervals);
    assert_eq!(out.exit_code(), 0, "{:?}", out.diagnostics.first());
    let a = out.assignment.as_ref().expect("solved");
    assert!(!a.proof.exact);
    let big = a
        .proof
        .blocks
        .iter()
        .max_by_key(|b| b.variables)
        .expect("a block");
    assert_eq!(big.method.as_str(), "bidirected");
    let bound = a.proof.lower_bound.clone().expect("a bound");
    let (worst, _) = a.maxima(out.model.as_ref().unwrap());
    assert!(bound <= worst, "{bound:?} {worst:?}");
    assert_eq!(
        bound, worst,
        "the point reaches the relaxation's worst deviation"
    );
    let w = out
        .diagnostics
        .iter()
        .find(|d| d.code.to_string() == "W0502")
        .expect("W0502");
    assert!(
        w.message.contains("without a proof of optimality"),
        "{}",
        w.message
    );
    let text = meshc::emit::text::report(
        out.model.as_ref().unwrap(),
        out.corners.as_ref().unwrap(),
        a,
    );
    assert!(
        text.contains("optimum: not proven; the worst deviation is optimal (it is the lower bound"),
        "{text}"
    );
}

/// The direct methods run on several threads above 2,000 variables; the answer, merged in block
/// order, is byte for byte the same on one thread and on two.
#[test]
fn the_answer_does_not_depend_on_the_number_of_threads() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("a.mesh");
    std::fs::write(&path, models::mapped_grid(34, 5)).expect("written");
    let run = |threads: &str| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_meshc"))
            .args(["solve", "--format", "json"])
            .arg(&path)
            .env("MESHC_THREADS", threads)
            .output()
            .expect("meshc runs");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        out.stdout
    };
    let one = run("1");
    assert!(String::from_utf8_lossy(&one).contains("\"exact\": true"));
    assert_eq!(one, run("2"));
}

/// Solving again with the same block cache (what `auto`'s revisits do) gives the same answer,
/// and after one curve's goal changes only the block holding it is settled anew.
#[test]
fn a_block_cache_settles_only_the_blocks_that_changed() {
    let text = models::mapped_grid(8, 3);
    let changed: String = text
        .lines()
        .map(|l| {
            if l.starts_with("curve w0_0 ") {
                let cut = l.rfind("soft").expect("a soft curve");
                format!("{}soft 7.7\n", &l[..cut])
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    assert_ne!(text, changed);
    let corners_of = |t: &str| {
        let out = compile(
            &Source::new("a.mesh", t.to_string()),
            &Options::default(),
            Stage::Corners,
        );
        (out.model.unwrap(), out.corners.unwrap())
    };
    let cache = intervals::BlockCache::default();
    let options = IntervalOptions::default();
    let (model, corners) = corners_of(&text);
    let solve = |m, c| {
        intervals::assign_reusing(
            m,
            c,
            &options,
            &mut |_| {},
            Some(&cache),
            &Default::default(),
        )
        .0
        .unwrap()
    };
    let first = solve(&model, &corners);
    let blocks = cache.len();
    assert_eq!(blocks, first.proof.blocks.len());
    let again = solve(&model, &corners);
    assert_eq!(again.values, first.values);
    assert_eq!(cache.len(), blocks, "nothing new was settled");
    let (model2, corners2) = corners_of(&changed);
    let after = solve(&model2, &corners2);
    assert_eq!(
        cache.len(),
        blocks + 1,
        "only the changed block was settled"
    );
    let fresh = intervals::assign(&model2, &corners2, &options).0.unwrap();
    assert_eq!(after.values, fresh.values);
}

/// Pave-only grids large enough that the parity method's levels tie (cycles of equally dear
/// steps), small enough for the general path: the tied components are settled exactly by
/// matching (`src/intervals/tjoin.rs`), so every block is exact, and the counts are the general
/// path's, tie-break included.
#[test]
fn tied_pave_only_grids_are_matched_exactly() {
    let seeds: u64 = std::env::var("MESHC_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(40);
    let r: usize = std::env::var("MESHC_GRID")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(4);
    let mut tied = 0;
    for seed in 0..seeds {
        for objective in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
            let text = models::paved_grid(r, 1000 + seed);
            let name = format!("b-{r}-{seed}.mesh");
            let (exact, methods) = both_ways(&name, text.clone(), objective);
            assert!(exact, "{name}");
            assert!(
                methods.iter().any(|m| m.starts_with("parity")),
                "{name}: {methods:?}"
            );
            let source = Source::new("b.mesh", text);
            let out = compile(&source, &Options::default(), Stage::Corners);
            let problem =
                assemble::assemble(out.model.as_ref().unwrap(), out.corners.as_ref().unwrap());
            tied += usize::from(intervals::dispatch::parity_ties(&problem, objective) > 0);
        }
    }
    eprintln!("{tied} of {} solves had tied levels", 2 * seeds);
    assert!(
        tied * 4 >= 2 * seeds as usize,
        "only {tied} solves had a tie to match"
    );
}

/// Generator (e) with random parameters per seed (issue 23's families: paved share 0–100%,
/// split sides, hard chains, goal scales 0.5–10, cell widths 1–20): every model gets an answer —
/// an assignment (checked by the independent checker inside the stage) or an explained
/// infeasibility — never a time limit or an undecided group; and where the fast methods call
/// their answer exact, it is the general path's, tie-break included.
#[test]
fn every_surface_grid_gets_an_answer() {
    let mut rng = models::Lcg(0x5eed23);
    let mut pick = |options: &[u64]| options[(rng.next() % options.len() as u64) as usize];
    let (mut solved, mut infeasible, mut exact, mut bidirected) = (0, 0, 0, 0);
    for seed in 0..160 {
        let grid = models::SurfaceGrid {
            nx: pick(&[2, 3, 4, 5]) as usize,
            ny: pick(&[1, 2, 3, 4, 5]) as usize,
            seed,
            paved_percent: pick(&[0, 5, 10, 30, 60, 100]),
            split_percent: pick(&[0, 15, 30]),
            hard_percent: pick(&[0, 5, 10]),
            scale: [0.5, 1.0, 3.0, 10.0][pick(&[0, 1, 2, 3]) as usize],
            wmin: pick(&[1, 2]),
            wmax: pick(&[3, 12, 20]),
            ..models::SurfaceGrid::default()
        };
        let name = format!("e-{seed}.mesh");
        let source = Source::new(&name, models::surface_grid(&grid));
        let out = compile(&source, &Options::default(), Stage::Corners);
        if out.exit_code() != 0 {
            // Hard counts that no corner choice can meet: explained by the corner stage.
            let first = out.diagnostics.first().expect("a diagnostic");
            assert!(first.help.is_some(), "{grid:?}: {first:?}");
            infeasible += 1;
            continue;
        }
        let (model, corners) = (out.model.unwrap(), out.corners.unwrap());
        let fast = IntervalOptions::default();
        let (a, diagnostics) = intervals::assign(&model, &corners, &fast);
        let Some(a) = a else {
            infeasible += 1;
            let codes: Vec<String> = diagnostics.iter().map(|d| d.code.to_string()).collect();
            assert!(
                codes
                    .iter()
                    .any(|c| c.starts_with("E050") && c != "E0502" && c != "E0506"),
                "{grid:?}: {codes:?}"
            );
            continue;
        };
        solved += 1;
        bidirected += a
            .proof
            .by_method()
            .iter()
            .filter(|(m, _, _)| m.as_str() == "bidirected")
            .count();
        if a.proof.exact {
            exact += 1;
            let general = IntervalOptions {
                general_only: true,
                ..fast
            };
            let (b, db) = intervals::assign(&model, &corners, &general);
            let b = b.unwrap_or_else(|| panic!("{grid:?}: {db:?}"));
            assert_eq!(a.values, b.values, "{grid:?}:\n{}", source.text);
        }
    }
    assert!(
        solved >= 120 && infeasible >= 1 && exact >= 120 && bidirected >= 40,
        "{solved} solved, {infeasible} infeasible, {exact} exact, {bidirected} by the bidirected method"
    );
}

/// Issue 23's families, each drawn per seed: goal scale 0.5–50, cell sizes 1–20, hard chains,
/// split sides, paved cells 0–100%, triangles, L-shaped submaps, square and round holes (paved
/// or submapped; half of the round ones filled by a disk mapped on its circle's nodes), strips
/// of up to 12 cells in a row. Every model must end with an answer: an exact assignment equal to
/// the general path's (both objectives, same vector and tie-break), or a proof that there is
/// none, given by both paths alike.
#[test]
fn every_family_agrees_with_the_general_path() {
    // 2,000 models in a release build (`cargo test --release --test fast_paths`, about 6 min on
    // 2 cores), 300 in the debug build of `cargo test`, whose general path is ten times slower;
    // MESHC_MODELS=n draws another number.
    let default = if cfg!(debug_assertions) { 300 } else { 2_000 };
    let models: usize = std::env::var("MESHC_MODELS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default);
    let mut rng = models::Lcg(0xfa3111e5);
    let mut draw = |low: u64, high: u64| low + rng.next() % (high - low + 1);
    let (mut solved, mut infeasible, mut compared, mut kinds) = (0, 0, 0, [0usize; 5]);
    let (mut failures, mut unproven) = (Vec::new(), Vec::new());
    for seed in 0..models as u64 {
        let strip = draw(0, 5) == 0;
        let wmin = draw(1, 10);
        let grid = models::SurfaceGrid {
            nx: if strip { draw(6, 12) } else { draw(1, 4) } as usize,
            ny: if strip { 1 } else { draw(1, 3) } as usize,
            seed,
            paved_percent: [0, 10, 30, 60, 100][draw(0, 4) as usize],
            split_percent: draw(0, 30),
            hard_percent: draw(0, 10),
            scale: [0.5, 1.0, 2.0, 5.0, 20.0, 50.0][draw(0, 5) as usize],
            wmin,
            wmax: wmin + draw(0, 20 - wmin),
            triangle_percent: [0, 0, 10, 30][draw(0, 3) as usize],
            hole_percent: [0, 0, 15, 40][draw(0, 3) as usize],
            l_percent: [0, 0, 30, 60][draw(0, 3) as usize],
        };
        let objective = if seed % 2 == 0 {
            ObjectiveKind::Relative
        } else {
            ObjectiveKind::Ratio
        };
        let text = models::surface_grid(&grid);
        for (k, word) in ["triangle", "submap", "hole", "circle", "pave"]
            .iter()
            .enumerate()
        {
            kinds[k] += usize::from(text.contains(word));
        }
        let source = Source::new(format!("family-{seed}.mesh"), text);
        let out = compile(&source, &Options::default(), Stage::Corners);
        if out.exit_code() != 0 {
            // Hard counts or pinned corners that no corner choice can meet, explained there.
            let first = out.diagnostics.first().expect("a diagnostic");
            assert!(first.help.is_some(), "{grid:?}: {first:?}\n{}", source.text);
            infeasible += 1;
            continue;
        }
        let (model, corners) = (out.model.unwrap(), out.corners.unwrap());
        // The reference gets a time limit: the general path's branch and bound can take a
        // minute on a block of 50 curves, and a model it does not finish is only checked for
        // the fast path's own claims.
        let fast = IntervalOptions {
            objective,
            ..IntervalOptions::default()
        };
        let general = IntervalOptions {
            general_only: true,
            time_limit: Some(std::time::Duration::from_secs(5)),
            ..fast
        };
        let (a, da) = intervals::assign(&model, &corners, &fast);
        let (b, db) = intervals::assign(&model, &corners, &general);
        let codes = |d: &[meshc::diagnostic::Diagnostic]| -> Vec<String> {
            d.iter().map(|d| d.code.to_string()).collect()
        };
        let proven_infeasible = |d: &[meshc::diagnostic::Diagnostic]| {
            codes(d)
                .iter()
                .any(|c| c.starts_with("E050") && c != "E0502" && c != "E0506")
        };
        if a.as_ref().is_some_and(|a| !a.proof.exact) {
            // An answer that meets every rule with a proven bound, not the proven optimum:
            // counted and reported (issue 23 asks for none), not a wrong answer.
            unproven.push(format!("{grid:?} {objective:?}"));
        }
        let failure = match (&a, &b) {
            (Some(a), Some(b)) if a.proof.exact && b.proof.exact && a.values != b.values => {
                Some("the general path's optimum differs".to_string())
            }
            (Some(_), None) if proven_infeasible(&db) => {
                Some("the general path proves it infeasible".to_string())
            }
            (Some(_), _) => None,
            (None, _) if !proven_infeasible(&da) => Some(format!("no answer: {:?}", codes(&da))),
            (None, Some(_)) => Some("the general path solves it".to_string()),
            (None, None) => None,
        };
        match (&a, failure) {
            (_, Some(why)) => {
                if failures.is_empty() {
                    eprintln!(
                        "first failure, {grid:?} {objective:?}: {why}\n{}",
                        source.text
                    );
                }
                failures.push(format!("{grid:?} {objective:?}: {why}"));
            }
            (Some(_), None) => {
                solved += 1;
                compared += usize::from(b.as_ref().is_some_and(|b| b.proof.exact));
            }
            (None, None) => infeasible += 1,
        }
    }
    eprintln!(
        "{models} models: {solved} solved ({compared} compared with the general path's optimum), \
         {infeasible} infeasible; with triangles, submaps, holes, disks, paved cells: {kinds:?}"
    );
    eprintln!(
        "{} answers not proven optimal (each with a proven bound):\n{}",
        unproven.len(),
        unproven.join("\n")
    );
    // Issue 23 asks for none: a block of these sizes that the cycles do not prove is proven
    // within two steps of its point (`intervals::proximity`).
    assert!(unproven.is_empty(), "{} unproven", unproven.len());
    assert!(
        failures.is_empty(),
        "{} of {models} models failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
    assert!(
        solved * 10 >= models * 6 && (infeasible >= 1 || models < 1_000),
        "{solved} solved, {infeasible} infeasible of {models}"
    );
    assert!(kinds.iter().all(|&k| k * 10 >= models), "{kinds:?}");
}
