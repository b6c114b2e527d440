//! Interval assignment at scale, end to end through the pipeline (parse → corners →
//! intervals → checker), on the generated models of `benches/models.rs`.
//!
//! `cargo bench --bench scale` runs criterion on the 10,000-curve sizes. With
//! `MESHC_MODEL_DIR=dir` it first writes every size of every generator there (for timing the
//! binary: `/usr/bin/time -v target/release/meshc solve dir/a-100000.mesh`), the sizes of
//! BENCHMARKS.md.

use criterion::{criterion_group, Criterion};
use meshc::source::Source;
use meshc::{compile, Options, Stage};

#[path = "models/mod.rs"]
mod models;

/// Grid sizes giving about 1,000, 10,000, 100,000 and 1,000,000 curves.
const SIZES: [(usize, usize, &str); 4] = [
    (22, 22, "1000"),
    (68, 70, "10000"),
    (216, 223, "100000"),
    (682, 706, "1000000"),
];

fn solve(name: &str, text: String) {
    let source = Source::new(name, text);
    let out = compile(&source, &Options::default(), Stage::Intervals);
    assert_eq!(out.exit_code(), 0, "{:?}", out.diagnostics.first());
}

/// Generator (e) as issue 23's families use it: cells 2–12 units wide, goals width ± 25%, and
/// `(paved, split, hard)` percentages.
fn surface_family(nx: usize, ny: usize, seed: u64, percents: (u64, u64, u64)) -> String {
    models::surface_grid(&family_grid(nx, ny, seed, percents))
}

/// The parameters of [`surface_family`], for a family that sets more of them.
fn family_grid(
    nx: usize,
    ny: usize,
    seed: u64,
    (paved, split, hard): (u64, u64, u64),
) -> models::SurfaceGrid {
    models::SurfaceGrid {
        nx,
        ny,
        seed,
        paved_percent: paved,
        split_percent: split,
        hard_percent: hard,
        scale: 1.0,
        wmin: 2,
        wmax: 12,
        ..models::SurfaceGrid::default()
    }
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("scale");
    group.sample_size(10);
    let (ra, rb, _) = SIZES[1];
    let a = models::mapped_grid(ra, 11);
    let b = models::paved_grid(rb, 12);
    group.bench_function("a mapped+split+hard 10k", |bench| {
        bench.iter(|| solve("a.mesh", a.clone()))
    });
    group.bench_function("b pave-only 10k", |bench| {
        bench.iter(|| solve("b.mesh", b.clone()))
    });
    let e = surface_family(67, 67, 15, (10, 15, 10));
    group.bench_function("e mixed maps and paved cells 10k", |bench| {
        bench.iter(|| solve("e.mesh", e.clone()))
    });
    group.finish();
}

criterion_group!(benches, bench);

fn main() {
    if let Some(dir) = std::env::var_os("MESHC_MODEL_DIR") {
        let dir = std::path::PathBuf::from(dir);
        std::fs::create_dir_all(&dir).expect("model directory");
        for (ra, rb, label) in SIZES {
            std::fs::write(
                dir.join(format!("a-{label}.mesh")),
                models::mapped_grid(ra, 11),
            )
            .expect("written");
            std::fs::write(
                dir.join(format!("b-{label}.mesh")),
                models::paved_grid(rb, 12),
            )
            .expect("written");
            std::fs::write(
                dir.join(format!("c-{label}.mesh")),
                models::mixed_grid(ra, 13),
            )
            .expect("written");
            // (d) the brick wall: about 2.5 curves per brick, bricks 3:2 wide as the rows.
            let bricks = label.parse::<f64>().expect("a number") / 2.5;
            let rows = (bricks / 1.5).sqrt().round() as usize;
            let per_row = (bricks / rows as f64).round() as usize;
            std::fs::write(
                dir.join(format!("d-{label}.mesh")),
                models::brick_wall(per_row, rows, 14, 3.3, 0),
            )
            .expect("written");
        }
        // (e) the surface-grid families of issue 23 (about 2.2 curves per cell), and the long
        // pave-only strip of three rows.
        for (label, curves) in [("10000", 10_000.0), ("100000", 100_000.0), ("1000000", 1e6)] {
            let r = (curves / 2.2f64).sqrt().round() as usize;
            for (family, paved, split, hard) in [
                ("mixed", 10, 15, 10),
                ("paveheavy", 60, 30, 10),
                ("pave", 100, 0, 0),
            ] {
                std::fs::write(
                    dir.join(format!("e-{family}-{label}.mesh")),
                    surface_family(r, r, 15, (paved, split, hard)),
                )
                .expect("written");
            }
            std::fs::write(
                dir.join(format!("e-strip-{label}.mesh")),
                surface_family((curves / 7.0) as usize, 3, 16, (100, 0, 0)),
            )
            .expect("written");
            // Every scheme at once: 30% paved, 5% triangles, 10% holes (half of the round
            // ones with a disk mapped on the circle's nodes), 10% L-shaped submaps; no hard
            // chains, which make some triangles infeasible at 1M (E0402, explained).
            let every = models::SurfaceGrid {
                triangle_percent: 5,
                hole_percent: 10,
                l_percent: 10,
                ..family_grid(r, r, 17, (30, 15, 0))
            };
            std::fs::write(
                dir.join(format!("e-every-{label}.mesh")),
                models::surface_grid(&every),
            )
            .expect("written");
        }
        std::fs::write(dir.join("ring-99999.mesh"), models::paved_ring(99_999, 3))
            .expect("written");
        std::fs::write(dir.join("ring-100000.mesh"), models::paved_ring(100_000, 3))
            .expect("written");
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
