//! How long name resolution, loop walking and geometry take on a large model.
//!
//! In: a generated grid of n × n square `map` surfaces (4 curves each, shared with their
//! neighbours), built directly as an AST so this measures the model stage alone. Out:
//! criterion timings. The target (issue 2): 100,000 curves well under a second, so that
//! `meshc check` on such a file stays under 1 s.

use criterion::{criterion_group, criterion_main, Criterion};
use meshc::source::{Source, Span};
use meshc::syntax::ast::*;

fn ident(name: String) -> Ident {
    Ident {
        name: name.into(),
        span: Span::default(),
    }
}

fn number(v: f64) -> Number {
    Number {
        value: v,
        text: v.to_string().into(),
        span: Span::default(),
    }
}

/// A grid of `n × n` unit squares: (n+1)² vertices, 2n(n+1) curves, n² surfaces.
pub fn grid(n: usize) -> Ast {
    let mut statements = Vec::new();
    let v = |i: usize, j: usize| format!("v{i}_{j}");
    let h = |i: usize, j: usize| format!("h{i}_{j}");
    let u = |i: usize, j: usize| format!("u{i}_{j}");
    for i in 0..=n {
        for j in 0..=n {
            statements.push(Statement::Vertex(VertexDecl {
                name: ident(v(i, j)),
                position: Point {
                    coords: vec![number(i as f64), number(j as f64)],
                    span: Span::default(),
                },
                span: Span::default(),
            }));
        }
    }
    let curve = |name: String, a: String, b: String| {
        Statement::Curve(CurveDecl {
            name: ident(name),
            ends: Some((ident(a), ident(b))),
            shape: CurveShape::Line,
            attrs: vec![],
            span: Span::default(),
        })
    };
    for i in 0..n {
        for j in 0..=n {
            statements.push(curve(h(i, j), v(i, j), v(i + 1, j)));
            statements.push(curve(u(j, i), v(j, i), v(j, i + 1)));
        }
    }
    let r = |name: String| CurveRef {
        name: ident(name),
        reversed: false,
        span: Span::default(),
    };
    for i in 0..n {
        for j in 0..n {
            statements.push(Statement::Surface(SurfaceDecl {
                name: ident(format!("s{i}_{j}")),
                scheme: Some((Scheme::Map, Span::default())),
                items: vec![SurfaceItem::Loop {
                    curves: vec![r(h(i, j)), r(u(i + 1, j)), r(h(i, j + 1)), r(u(i, j))],
                    span: Span::default(),
                }],
                span: Span::default(),
            }));
        }
    }
    Ast { statements }
}

fn bench(c: &mut Criterion) {
    let source = Source::new("grid.mesh", "");
    // 2·223·224 = 99,904 curves.
    let ast = grid(223);
    let mut group = c.benchmark_group("resolve");
    group.sample_size(10);
    group.bench_function("grid 100k curves", |b| {
        b.iter(|| {
            let (model, diags) = meshc::model::resolve(&ast, &source);
            assert!(diags.is_empty(), "{:?}", diags.first());
            model.expect("resolves")
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
