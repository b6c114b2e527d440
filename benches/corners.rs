//! Corner picking on one surface of 10, 100, 1,000 and 10,000 curves (target: 1,000 under 20 ms,
//! growth exponent at most 2.1). Figures and the machine go in `BENCHMARKS.md`.
//!
//! Two loops per size, both through `pick_map` with `--corners auto` (so 10 curves already use
//! the heuristic):
//! - `disk`: a circle split into n straight curves, every seventh hard-set to 2. Every vertex has
//!   the same angle, so no corner can be ruled out by its angle alone: the worst case for the
//!   heuristic's pruning.
//! - `plate`: a 3 × 1 rectangle whose sides are split into n/4 curves with goals from length, a
//!   typical mapped surface.
//!
//! Plus `nodes::place` (corners on mesh nodes, after assignment) on a disk of 38, 1,884 and
//! 31,416 intervals: the cheap measure over the exact divisions (on a stride beyond about a
//! million), then the Coons-patch check within its cell budget.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use meshc::corners::view::{Count, LoopView, Pins};
use meshc::corners::{nodes, pick_map, Strategy};
use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Duration;

fn disk(n: usize) -> LoopView {
    let points: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / n as f64;
            [t.cos(), t.sin()]
        })
        .collect();
    let counts: Vec<Count> = (0..n)
        .map(|k| {
            if k % 7 == 3 {
                Count::hard(2)
            } else {
                Count::soft(2.0)
            }
        })
        .collect();
    LoopView::polygon(&points, &counts)
}

fn plate(n: usize) -> LoopView {
    let (w, h) = (3.0, 1.0);
    let corners = [[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]];
    let per_side = (n / 4).max(1);
    let mut points = Vec::new();
    for k in 0..4 {
        let (p, q) = (corners[k], corners[(k + 1) % 4]);
        for i in 0..per_side {
            let t = i as f64 / per_side as f64;
            points.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
        }
    }
    let size = 4.0 * (w + h) / n as f64 / 2.0;
    let counts: Vec<Count> = (0..points.len())
        .map(|i| {
            let (p, q) = (points[i], points[(i + 1) % points.len()]);
            Count::soft(((q[0] - p[0]).hypot(q[1] - p[1]) / size).max(1.0))
        })
        .collect();
    LoopView::polygon(&points, &counts)
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("corners");
    for n in [10usize, 100, 1_000, 10_000] {
        if n >= 10_000 {
            group.sample_size(10);
            group.warm_up_time(Duration::from_secs(1));
            group.measurement_time(Duration::from_secs(5));
        } else {
            group.sample_size(20);
            group.measurement_time(Duration::from_secs(3));
        }
        for (name, view) in [("disk", disk(n)), ("plate", plate(n))] {
            let pins = Pins::none(view.len());
            group.bench_with_input(BenchmarkId::new(name, n), &view, |b, view| {
                b.iter(|| {
                    let got = pick_map(black_box(view), &pins, Strategy::Auto);
                    assert!(got.choice.is_some());
                    got
                })
            });
        }
    }
    group.finish();

    let mut group = c.benchmark_group("place");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(3));
    let plan = nodes::plan(&[2.0 * PI]).expect("a disk has a plan");
    for total in [38i64, 1_884, 31_416] {
        let lengths = [total];
        let shape = nodes::LoopShape {
            lengths: &lengths,
            corners_per_use: &plan.corners_per_use,
            turning: &[2.0 * PI],
            exterior: &[0.0],
            arc_lengths: &[2.0 * PI],
            nodes: None,
        };
        group.bench_with_input(BenchmarkId::new("disk", total), &shape, |b, shape| {
            b.iter(|| nodes::place(black_box(shape)).expect("placed"))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
