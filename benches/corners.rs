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
//! Plus `provable`: `pick_map` with `--corners provable` (the §2.2 cases, then shifting) on a
//! disk of n curves for each case, built so that the case does all its work:
//! - `soft-0`: every curve hard-set, counts 1–6 repeating after n/2 curves, so every vertex
//!   halves the loop (n/2 halving pairs to pair up);
//! - `soft-1`: one soft curve between two hard curves of M, the rest 1–6 summing to M − 1: no
//!   pair of equal runs works until the sum M, so every run of the rest is merged first;
//! - `soft-2`: the same with a second soft curve in the middle, the two arcs between the soft
//!   curves of equal sums, so no adjacent-sides choice exists and the one-soft reduction runs;
//! - `soft-3`: three soft curves among hard ones 1–6 (the O(n) construction, then shifting).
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

/// Deterministic counts 1–6.
fn counts_1_to_6(n: usize, seed: u64) -> Vec<u32> {
    let mut x = seed;
    (0..n)
        .map(|_| {
            x = x
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            1 + ((x >> 33) % 6) as u32
        })
        .collect()
}

/// A disk whose curves have these hard counts (0: soft).
fn hard_disk(hard: &[u32]) -> LoopView {
    let n = hard.len();
    let points: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / n as f64;
            [t.cos(), t.sin()]
        })
        .collect();
    let counts = Count::hard_or_soft(hard, 3.0);
    LoopView::polygon(&points, &counts)
}

/// The loops of the `provable` group (see the module docs).
fn provable_loop(soft: usize, n: usize) -> LoopView {
    let hard = match soft {
        0 => {
            let half = counts_1_to_6(n / 2, 1);
            half.iter().chain(&half).copied().collect()
        }
        1 => {
            let rest = counts_1_to_6(n - 3, 2);
            let m = rest.iter().sum::<u32>() + 1;
            let mut h = vec![0, m];
            h.extend(rest);
            h.push(m);
            h
        }
        2 => {
            let half = counts_1_to_6((n - 4) / 2, 3);
            let m = 2 * half.iter().sum::<u32>() + 2;
            let mut h = vec![0, m];
            h.extend(&half);
            h.push(0);
            h.extend(half.iter().rev());
            h.push(m);
            h
        }
        _ => {
            let mut h = counts_1_to_6(n, 4);
            for k in 0..3 {
                h[k * n / 3 + 1] = 0;
            }
            h
        }
    };
    hard_disk(&hard)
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

    let mut group = c.benchmark_group("provable");
    for n in [100usize, 1_000, 10_000] {
        for soft in 0..4 {
            let view = provable_loop(soft, n);
            if n >= 10_000 && (soft == 1 || soft == 2) {
                group.sample_size(10);
                group.warm_up_time(Duration::from_millis(1));
                group.measurement_time(Duration::from_secs(1));
            } else {
                group.sample_size(10);
                group.warm_up_time(Duration::from_millis(500));
                group.measurement_time(Duration::from_secs(2));
            }
            let pins = Pins::none(view.len());
            let id = BenchmarkId::new(format!("soft-{soft}"), n);
            group.bench_with_input(id, &view, |b, view| {
                b.iter(|| {
                    let got = pick_map(black_box(view), &pins, Strategy::Provable);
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
