//! How long the exact interval solver takes on grids of mapped surfaces (the benchmark of
//! `docs/solver.md`): an R×R grid of cells, each mapped (opposite sides equal) or, one in ten,
//! paved (even total, at least 4); about 30% of the equality chains hold a hard-set curve; goals
//! are decimals between 2 and 10. `cargo bench --bench intervals` runs it; the sizes are the
//! ones `docs/solver.md` reports.

use criterion::{criterion_group, BenchmarkId, Criterion};
use meshc::intervals::dispatch::solve_block;
use meshc::intervals::general::Settings;
use meshc::intervals::problem::{
    Bound, Cause, Goal, Origin, Problem, Row, RowRelation, VarId, VarKind, Variable,
};
use meshc::intervals::{Backend, ObjectiveKind};
use meshc::model::CurveId;

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }
}

pub fn grid(r: usize, seed: u64) -> Problem {
    let mut rng = Lcg(seed);
    let mut p = Problem::default();
    let origin = || Origin::new(Cause::Constrain { index: 0 }, vec![]);
    let add = |p: &mut Problem, rng: &mut Lcg| {
        let id = p.variables.len();
        let goal = 2.0 + (rng.next() % 80) as f64 / 10.0;
        p.add_variable(Variable {
            name: meshc::name::Name::from(format!("c{id}")),
            kind: VarKind::Curve(CurveId(id)),
            lower: Bound {
                value: 1,
                origin: origin(),
            },
            upper: None,
            goal: Goal::from_f64(goal),
        })
    };
    // h[i][j]: horizontal edge j of row line i; v[i][j]: vertical edge i of column line j.
    let h: Vec<Vec<VarId>> = (0..=r)
        .map(|_| (0..r).map(|_| add(&mut p, &mut rng)).collect())
        .collect();
    let v: Vec<Vec<VarId>> = (0..r)
        .map(|_| (0..=r).map(|_| add(&mut p, &mut rng)).collect())
        .collect();
    for i in 0..r {
        for j in 0..r {
            let (bottom, top, left, right) = (h[i][j], h[i + 1][j], v[i][j], v[i][j + 1]);
            if rng.next() % 10 == 0 {
                let all = [(1, bottom), (1, right), (1, top), (1, left)];
                p.rows.push(Row::new(all, RowRelation::Even, 0, origin()));
                p.rows.push(Row::new(all, RowRelation::Ge, 4, origin()));
            } else {
                p.rows.push(Row::new(
                    [(1, bottom), (-1, top)],
                    RowRelation::Eq,
                    0,
                    origin(),
                ));
                p.rows.push(Row::new(
                    [(1, left), (-1, right)],
                    RowRelation::Eq,
                    0,
                    origin(),
                ));
            }
        }
    }
    // Hard-set one curve in about 30% of the column and row chains.
    #[allow(clippy::needless_range_loop)] // j picks a column across the rows of `h`
    for j in 0..r {
        if rng.next() % 10 < 3 {
            let x = h[(rng.next() as usize) % (r + 1)][j];
            hard(&mut p, x, 2 + (rng.next() % 8) as i64);
        }
    }
    for row in &v {
        if rng.next() % 10 < 3 {
            let x = row[(rng.next() as usize) % (r + 1)];
            hard(&mut p, x, 2 + (rng.next() % 8) as i64);
        }
    }
    p
}

fn hard(p: &mut Problem, x: VarId, n: i64) {
    let var = &mut p.variables[x.0];
    var.goal = None;
    var.lower.value = n;
    var.upper = Some(Bound {
        value: n,
        origin: var.lower.origin.clone(),
    });
}

fn solve(p: &Problem, objective: ObjectiveKind) {
    let settings = Settings {
        objective,
        backend: Backend::default(),
        deadline: None,
        general_only: false,
    };
    for block in p.blocks() {
        let x = solve_block(p, &block, settings, &mut |_| {}).expect("solver runs");
        assert!(x.is_some(), "grids are feasible");
    }
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("exact_grid");
    group.sample_size(10);
    for r in [4, 7] {
        let p = grid(r, 7);
        group.bench_with_input(
            BenchmarkId::new("relative", p.variables.len()),
            &p,
            |b, p| b.iter(|| solve(p, ObjectiveKind::Relative)),
        );
    }
    group.finish();
}

criterion_group!(benches, bench);

/// `MESHC_GRID_SIZES="4 7 10 14" cargo bench --bench intervals` prints one timed solve per grid
/// size (curves, soft curves, seconds for each objective) instead of the criterion runs.
fn main() {
    if let Ok(sizes) = std::env::var("MESHC_GRID_SIZES") {
        println!("R\tcurves\tsoft\trelative_s\tratio_s");
        for r in sizes
            .split_whitespace()
            .filter_map(|s| s.parse::<usize>().ok())
        {
            let p = grid(r, 7);
            let soft = p.variables.iter().filter(|v| v.goal.is_some()).count();
            let mut times = Vec::new();
            for objective in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
                let t = std::time::Instant::now();
                solve(&p, objective);
                times.push(t.elapsed().as_secs_f64());
            }
            println!(
                "{r}\t{}\t{soft}\t{:.3}\t{:.3}",
                p.variables.len(),
                times[0],
                times[1]
            );
        }
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
