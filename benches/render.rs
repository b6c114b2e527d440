//! `meshc render` of a 2D model of 1,024 mapped surfaces (target: under 2 s), generator (a)
//! of `benches/models` at 32 × 32 cells. Three figures: the SVG alone from a compiled model
//! (preview grids included), the whole run as the command does it (compile, then SVG), and
//! rasterising that SVG to PNG (`-o FILE.png`, resvg).
//! Figures and the machine go in `BENCHMARKS.md`.

mod models;

use criterion::{criterion_group, criterion_main, Criterion};
use meshc::emit::render::{svg, Picture};
use meshc::source::Source;
use meshc::{compile, Options, Stage};
use std::hint::black_box;

fn picture_of(compiled: &meshc::Compiled, title: &str) -> String {
    let model = compiled.model.as_ref().expect("model");
    let corners = compiled.corners.as_ref().expect("corners");
    svg(&Picture {
        model,
        layouts: meshc::solution::layout_of_surface(model, corners),
        solved: Some((corners, compiled.assignment.as_ref().expect("assignment"))),
        errors: Vec::new(),
        title,
    })
}

fn bench(c: &mut Criterion) {
    let source = Source::new("grid.mesh", models::mapped_grid(32, 7));
    let compiled = compile(&source, &Options::default(), Stage::Intervals);
    assert_eq!(
        compiled.exit_code(),
        0,
        "{:?}",
        compiled.diagnostics.first()
    );
    let surfaces = compiled.model.as_ref().unwrap().surfaces.len();
    assert_eq!(surfaces, 1024);
    let once = picture_of(&compiled, "grid");
    // Every surface got its preview grid.
    assert_eq!(once.matches(", min SJ ").count(), surfaces);
    let mut group = c.benchmark_group("render");
    group.sample_size(10);
    group.bench_function("svg, 1,024 mapped surfaces", |b| {
        b.iter(|| black_box(picture_of(&compiled, "grid")))
    });
    group.bench_function("compile and svg, 1,024 mapped surfaces", |b| {
        b.iter(|| {
            let compiled = compile(&source, &Options::default(), Stage::Intervals);
            black_box(picture_of(&compiled, "grid"))
        })
    });
    group.bench_function("png of that svg", |b| {
        b.iter(|| black_box(meshc::emit::render::png(&once, 1.0).expect("rasterised")))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
