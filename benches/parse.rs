//! Parsing speed on a large generated model.
//!
//! The model has 100,000 curves in a chain, their 100,001 vertices, and one surface whose loop
//! lists every curve (7.6 MB of text): the size for which the whole `meshc check` must stay
//! under one second. Run with `cargo bench --bench parse`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use meshc::source::Source;
use std::fmt::Write;

/// A valid model of `curves` curves: a polyline of straight curves with soft goals, closed into
/// one loop by its last curve.
fn chain_model(curves: usize) -> String {
    let mut text = String::with_capacity(curves * 80);
    for i in 0..=curves {
        let _ = writeln!(text, "vertex v{i} ({i}, {}.5)", i % 7);
    }
    for i in 0..curves {
        let _ = writeln!(text, "curve c{i} v{i} -> v{} soft 3 min 1", i + 1);
    }
    text.push_str("surface s pave {\n  loop");
    for i in 0..curves {
        let _ = write!(text, " c{i}");
    }
    text.push_str("\n}\n");
    text
}

fn parse_large_model(c: &mut Criterion) {
    let source = Source::new("chain.mesh", chain_model(100_000));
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
