//! Parsing speed on a large generated model.
//!
//! The model is a ring of 100,000 straight curves between 100,000 vertices on a circle, and one
//! paved surface whose loop lists every curve (9 MB of text): the size for which the whole
//! `meshc check` must stay under one second. Run with `cargo bench --bench parse`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use meshc::source::Source;
use std::fmt::Write;

/// A valid model of `curves` curves with soft goals around a circle, bounding one surface.
fn ring_model(curves: usize) -> String {
    let mut text = String::with_capacity(curves * 90);
    for i in 0..curves {
        let angle = std::f64::consts::TAU * i as f64 / curves as f64;
        let (y, x) = angle.sin_cos();
        let _ = writeln!(text, "vertex v{i} ({:.6}, {:.6})", 1e4 * x, 1e4 * y);
    }
    for i in 0..curves {
        let _ = writeln!(
            text,
            "curve c{i} v{i} -> v{} soft 3 min 1",
            (i + 1) % curves
        );
    }
    text.push_str("surface s pave {\n  loop");
    for i in 0..curves {
        let _ = write!(text, " c{i}");
    }
    text.push_str("\n}\n");
    text
}

fn parse_large_model(c: &mut Criterion) {
    let source = Source::new("ring.mesh", ring_model(100_000));
    let mut group = c.benchmark_group("parse");
    group.sample_size(10);
    group.throughput(Throughput::Bytes(source.text.len() as u64));
    group.bench_function("100k curves", |b| {
        b.iter(|| match meshc::syntax::parse(&source) {
            Ok(ast) => ast.statements.len(),
            Err(diagnostics) => panic!("the generated model must parse: {diagnostics:?}"),
        })
    });
    group.finish();
}

criterion_group!(benches, parse_large_model);
criterion_main!(benches);
