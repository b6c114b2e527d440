//! The whole of `meshc check` on 100,800 curves: the issue-2 target (under 1 s, under 300 MB).
//!
//! In: a generated 224 × 224 grid of unit `map` cells (50,625 vertices, 100,800 curves, 50,176
//! surfaces, 7.6 MB of text, `default size 0.25`). Out: criterion timings of
//! `compile(.., Stage::Intervals)` — parse, resolve, corners, interval assignment and the
//! independent checker — and, printed once before them, the peak resident memory of this
//! process after one run (Linux: `VmHWM` from `/proc/self/status`).
//!
//! `cargo bench --bench check`. With `MESHC_GRID_FILE=path` the model is also written there,
//! for timing the binary itself: `/usr/bin/time -v target/release/meshc check path`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use meshc::source::Source;
use meshc::{compile, Options, Stage};
use std::fmt::Write;

/// An `r × r` grid of unit squares: (r+1)² vertices, 2r(r+1) curves, r² mapped surfaces.
fn grid(r: usize) -> String {
    let mut t = String::with_capacity(r * r * 160);
    t.push_str("default size 0.25\n");
    for i in 0..=r {
        for j in 0..=r {
            let _ = writeln!(t, "vertex v{i}_{j} ({i}, {j})");
        }
    }
    for i in 0..r {
        for j in 0..=r {
            let _ = writeln!(t, "curve h{i}_{j} v{i}_{j} -> v{}_{j}", i + 1);
        }
    }
    for i in 0..=r {
        for j in 0..r {
            let _ = writeln!(t, "curve w{i}_{j} v{i}_{j} -> v{i}_{}", j + 1);
        }
    }
    for i in 0..r {
        for j in 0..r {
            let _ = writeln!(
                t,
                "surface s{i}_{j} map {{ loop h{i}_{j} w{}_{j} h{i}_{} w{i}_{j} }}",
                i + 1,
                j + 1
            );
        }
    }
    t
}

fn peak_rss() -> Option<String> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    Some(line.trim_start_matches("VmHWM:").trim().to_string())
}

fn bench(c: &mut Criterion) {
    let text = grid(224);
    if let Some(path) = std::env::var_os("MESHC_GRID_FILE") {
        std::fs::write(&path, &text).expect("grid file written");
    }
    let source = Source::new("grid.mesh", text);
    let once = compile(&source, &Options::default(), Stage::Intervals);
    assert_eq!(once.exit_code(), 0, "{:?}", once.diagnostics.first());
    let assignment = once.assignment.as_ref().expect("the grid solves");
    assert_eq!(assignment.intervals.len(), 100_800);
    assert!(assignment.intervals.iter().all(|&n| n == 4));
    drop(once);
    eprintln!(
        "check, grid 100,800 curves: peak RSS after one run {}",
        peak_rss().unwrap_or_else(|| "unavailable".into())
    );
    let mut group = c.benchmark_group("check");
    group.sample_size(10);
    group.throughput(Throughput::Bytes(source.text.len() as u64));
    group.bench_function("grid 100,800 curves", |b| {
        b.iter(|| compile(&source, &Options::default(), Stage::Intervals))
    });
    group.finish();
    render_warnings(c, &source);
}

/// Printing 2,000 warnings spread over the 7.6 MB grid, as `meshc check` does on a model with a
/// warning on every fiftieth surface: in proportion to the warnings, not to warnings × file
/// (ariadne indexes the lines of the text it is given; once per file, not per warning).
fn render_warnings(c: &mut Criterion, source: &Source) {
    use meshc::codes::Code;
    use meshc::diagnostic::{Diagnostic, Label, TextRenderer};
    use meshc::source::Span;
    let surfaces: Vec<usize> = source
        .text
        .match_indices("surface ")
        .map(|(at, _)| at)
        .collect();
    let warnings: Vec<Diagnostic> = surfaces
        .iter()
        .step_by(surfaces.len() / 2000)
        .map(|&at| {
            Diagnostic::new(
                Code::W0403,
                "the submap shape overlaps itself",
                Label::new(Span::new(at, at + 7), "here"),
            )
            .with_help("mesh it with pave")
        })
        .collect();
    let mut group = c.benchmark_group("render");
    group.sample_size(10);
    group.throughput(Throughput::Elements(warnings.len() as u64));
    group.bench_function("2,000 warnings on the 100,800-curve grid", |b| {
        b.iter(|| {
            let renderer = TextRenderer::new(source);
            warnings
                .iter()
                .map(|d| renderer.render(d, false).len())
                .sum::<usize>()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
