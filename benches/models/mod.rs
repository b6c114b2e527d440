//! Generated `.mesh` models for the interval benchmarks (`benches/scale.rs`) and the tests that
//! run them end to end. Each function returns the model's text; the size is given in cells or
//! curves, and a seed makes the random choices repeatable.
//!
//! * [`mapped_grid`]: generator (a) of issue 11, an R × R grid of mapped unit cells, about 15%
//!   of the horizontal sides split into two curves, about 10% of the column and row chains
//!   hard-set (on one unsplit curve, so the hard sets are consistent), goals 2.0–10.0.
//! * [`paved_grid`]: generator (b), an R × R grid of paved cells, every inner curve on two of
//!   them, goals below and above 1 and halfway between counts, so odd sums are common.
//! * [`paved_ring`]: one paved polygon of `n` curves, each with goal `goal`.
//! * [`brick_wall`]: mapped cells laid like bricks (every other row shifted by half a cell), so
//!   each cell's bottom and top are two curves shared with two different cells: one network
//!   of T-junctions that is neither a chain nor a necklace, as in real models; goals from
//!   length × `scale` ± 25%, about `hard_percent`% of the curves hard-set to their rounded
//!   length (consistent only by chance: some seeds are infeasible).
//! * [`surface_grid`]: generator (e), a grid of cells of random widths, each mapped or paved,
//!   with split sides and hard chains in the proportions asked for (see [`SurfaceGrid`]): the
//!   families of issue 23, where maps and paved cells share one block.
#![allow(dead_code)] // each bench or test uses some of these

use std::fmt::Write;

pub struct Lcg(pub u64);
impl Lcg {
    pub fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

fn vertices(t: &mut String, r: usize) {
    for i in 0..=r {
        for j in 0..=r {
            let _ = writeln!(t, "vertex v{i}_{j} ({i}, {j})");
        }
    }
}

/// Generator (a): mapped cells, split sides, consistent hard sets.
pub fn mapped_grid(r: usize, seed: u64) -> String {
    grid(r, seed, false)
}

/// Generator (c): generator (a) with paved cells, triangles and `constrain` rows.
pub fn mixed_grid(r: usize, seed: u64) -> String {
    grid(r, seed, true)
}

fn grid(r: usize, seed: u64, mixed: bool) -> String {
    let mut rng = Lcg(seed);
    let mut t = String::with_capacity(r * r * 200);
    vertices(&mut t, r);
    let goal = |rng: &mut Lcg| format!("soft {}.{}", 2 + rng.below(8), rng.below(10));
    // Each side's goal or hard count, for the triangles' diagonals.
    let mut goals: std::collections::HashMap<String, f64> = Default::default();
    let value = |g: &str| {
        g.rsplit(' ')
            .next()
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(1.0)
    };
    // Horizontal sides h{i}_{j}: from (i, j) to (i+1, j); split ones are h{i}_{j}a + h{i}_{j}b.
    let mut split = vec![vec![false; r + 1]; r];
    // One hard count per column chain (on an unsplit side) in about 10% of the columns.
    let mut hard_h = vec![None; r];
    for (i, column) in split.iter_mut().enumerate() {
        for s in column.iter_mut() {
            *s = rng.below(100) < 15;
        }
        if rng.below(10) == 0 {
            if let Some(j) = (0..=r).find(|&j| !column[j]) {
                hard_h[i] = Some((j, 2 + rng.below(8)));
            }
        }
    }
    for (i, column) in split.iter().enumerate() {
        for (j, &is_split) in column.iter().enumerate() {
            if is_split {
                let _ = writeln!(t, "vertex m{i}_{j} ({i}.5, {j})");
                let (ga, gb) = (goal(&mut rng), goal(&mut rng));
                let _ = writeln!(t, "curve h{i}_{j}a v{i}_{j} -> m{i}_{j} {ga}");
                let _ = writeln!(t, "curve h{i}_{j}b m{i}_{j} -> v{}_{j} {gb}", i + 1);
            } else {
                let g = match hard_h[i] {
                    Some((hj, n)) if hj == j => format!("hard {n}"),
                    _ => goal(&mut rng),
                };
                goals.insert(format!("h{i}_{j}"), value(&g));
                let _ = writeln!(t, "curve h{i}_{j} v{i}_{j} -> v{}_{j} {g}", i + 1);
            }
        }
    }
    // Vertical sides w{i}_{j}: from (i, j) to (i, j+1).
    for j in 0..r {
        let hard =
            (rng.below(10) == 0).then(|| (rng.below(r as u64 + 1) as usize, 2 + rng.below(8)));
        for i in 0..=r {
            let g = match hard {
                Some((hi, n)) if hi == i => format!("hard {n}"),
                _ => goal(&mut rng),
            };
            goals.insert(format!("w{i}_{j}"), value(&g));
            let _ = writeln!(t, "curve w{i}_{j} v{i}_{j} -> v{i}_{} {g}", j + 1);
        }
    }
    let side = |i: usize, j: usize, reversed: bool| -> String {
        match (split[i][j], reversed) {
            (false, false) => format!("h{i}_{j}"),
            (false, true) => format!("-h{i}_{j}"),
            (true, false) => format!("h{i}_{j}a h{i}_{j}b"),
            (true, true) => format!("-h{i}_{j}b -h{i}_{j}a"),
        }
    };
    #[allow(clippy::needless_range_loop)] // a cell reads the sides below and above it
    for i in 0..r {
        for j in 0..r {
            let pick = if mixed { rng.below(100) } else { 99 };
            if pick < 10 {
                let _ = writeln!(
                    t,
                    "surface s{i}_{j} pave {{ loop {} w{}_{j} {} -w{i}_{j} }}",
                    side(i, j, false),
                    i + 1,
                    side(i, j + 1, true),
                );
                continue;
            }
            if pick < 13 && !split[i][j] && !split[i][j + 1] {
                // Two triangles split by the diagonal from (i, j) to (i+1, j+1), whose goal sits
                // in the middle of what the triangle rules allow for the sides' goals.
                let g = |name: String| goals.get(&name).copied().unwrap_or(4.0);
                let (a1, b1) = (g(format!("h{i}_{j}")), g(format!("w{}_{j}", i + 1)));
                let (a2, b2) = (g(format!("h{i}_{}", j + 1)), g(format!("w{i}_{j}")));
                let d = (a1.max(b1) + a2.max(b2)) / 2.0;
                let _ = writeln!(
                    t,
                    "curve d{i}_{j} v{i}_{j} -> v{}_{} soft {d:.1}",
                    i + 1,
                    j + 1,
                );
                let _ = writeln!(
                    t,
                    "surface s{i}_{j} triangle {{ loop h{i}_{j} w{}_{j} -d{i}_{j} }}",
                    i + 1
                );
                let _ = writeln!(
                    t,
                    "surface u{i}_{j} triangle {{ loop d{i}_{j} -h{i}_{} -w{i}_{j} }}",
                    j + 1
                );
                continue;
            }
            let _ = writeln!(
                t,
                "surface s{i}_{j} map {{ loop {} w{}_{j} {} -w{i}_{j} corners v{i}_{j} v{}_{j} v{}_{} v{i}_{} }}",
                side(i, j, false),
                i + 1,
                side(i, j + 1, true),
                i + 1,
                i + 1,
                j + 1,
                j + 1
            );
        }
    }
    if mixed {
        // Every 50 columns, a column's first side is at least its neighbour's.
        for i in (1..r).step_by(50) {
            if hard_h[i].is_some() || hard_h[i - 1].is_some() {
                continue;
            }
            let name = |i: usize| {
                if split[i][0] {
                    format!("h{i}_0a")
                } else {
                    format!("h{i}_0")
                }
            };
            let _ = writeln!(t, "constrain {} >= {}", name(i), name(i - 1));
        }
    }
    t
}

/// Generator (b): paved cells only.
pub fn paved_grid(r: usize, seed: u64) -> String {
    const GOALS: [&str; 10] = [
        "0.5", "0.667", "0.8", "1.3", "1.5", "2.5", "3", "3.5", "4", "5.5",
    ];
    let mut rng = Lcg(seed);
    let mut t = String::with_capacity(r * r * 160);
    vertices(&mut t, r);
    for i in 0..r {
        for j in 0..=r {
            let g = GOALS[rng.below(GOALS.len() as u64) as usize];
            let _ = writeln!(t, "curve h{i}_{j} v{i}_{j} -> v{}_{j} soft {g}", i + 1);
        }
    }
    for j in 0..r {
        for i in 0..=r {
            let g = GOALS[rng.below(GOALS.len() as u64) as usize];
            let _ = writeln!(t, "curve w{i}_{j} v{i}_{j} -> v{i}_{} soft {g}", j + 1);
        }
    }
    for i in 0..r {
        for j in 0..r {
            let _ = writeln!(
                t,
                "surface s{i}_{j} pave {{ loop h{i}_{j} w{}_{j} -h{i}_{} -w{i}_{j} }}",
                i + 1,
                j + 1
            );
        }
    }
    t
}

/// One paved polygon of `n` straight curves with the same goal.
pub fn paved_ring(n: usize, goal: u32) -> String {
    let mut t = String::with_capacity(n * 80);
    for k in 0..n {
        let a = std::f64::consts::TAU * k as f64 / n as f64;
        let _ = writeln!(
            t,
            "vertex p{k} ({:.9}, {:.9})",
            1000.0 * a.cos(),
            1000.0 * a.sin()
        );
    }
    for k in 0..n {
        let _ = writeln!(t, "curve c{k} p{k} -> p{} soft {goal}", (k + 1) % n);
    }
    t.push_str("surface ring pave { loop");
    for k in 0..n {
        let _ = write!(t, " c{k}");
    }
    t.push_str(" }\n");
    t
}

/// Generator (d): a brick wall of `nx` × `ny` mapped cells, two units wide and one high, every
/// odd row shifted by one unit (see the module doc).
pub fn brick_wall(nx: usize, ny: usize, seed: u64, scale: f64, hard_percent: u64) -> String {
    let mut rng = Lcg(seed);
    let width = 2 * nx;
    let mut t = String::with_capacity(nx * ny * 300);
    for x in 0..=width {
        for y in 0..=ny {
            let _ = writeln!(t, "vertex v{x}_{y} ({x}, {y})");
        }
    }
    let goal = |rng: &mut Lcg| {
        if rng.below(100) < hard_percent {
            format!("hard {}", (scale.round() as i64).max(1))
        } else {
            // length 1 × scale × (0.75 … 1.25), two decimals
            let g = scale * (75 + rng.below(51)) as f64 / 100.0;
            format!("soft {:.2}", g.max(0.1))
        }
    };
    for y in 0..=ny {
        for x in 0..width {
            let g = goal(&mut rng);
            let _ = writeln!(t, "curve h{x}_{y} v{x}_{y} -> v{}_{y} {g}", x + 1);
        }
    }
    for y in 0..ny {
        let shift = y % 2;
        let mut xs: Vec<usize> = (shift..=width).step_by(2).collect();
        if xs[0] != 0 {
            xs.insert(0, 0);
        }
        if *xs.last().unwrap() != width {
            xs.push(width);
        }
        for &x in &xs {
            let g = goal(&mut rng);
            let _ = writeln!(t, "curve w{x}_{y} v{x}_{y} -> v{x}_{} {g}", y + 1);
        }
        for pair in xs.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let bottom: Vec<String> = (a..b).map(|x| format!("h{x}_{y}")).collect();
            let top: Vec<String> = (a..b).rev().map(|x| format!("-h{x}_{}", y + 1)).collect();
            let _ = writeln!(
                t,
                "surface c{a}_{y} map {{ loop {} w{b}_{y} {} -w{a}_{y} corners v{a}_{y} v{b}_{y} v{b}_{} v{a}_{} }}",
                bottom.join(" "),
                top.join(" "),
                y + 1,
                y + 1
            );
        }
    }
    t
}

/// The parameters of [`surface_grid`].
#[derive(Debug, Clone, Copy, Default)]
pub struct SurfaceGrid {
    pub nx: usize,
    pub ny: usize,
    pub seed: u64,
    /// Percent of the cells paved (the others mapped).
    pub paved_percent: u64,
    /// Percent of the horizontal sides split into two curves.
    pub split_percent: u64,
    /// Percent of the columns and rows whose curves may be hard-set (each curve of such a chain
    /// with probability one third, to its rounded width × scale: consistent along the chain, not
    /// across split sides or other chains, so some seeds are infeasible).
    pub hard_percent: u64,
    /// Goals are the width × scale ± 25%.
    pub scale: f64,
    /// Cell widths are drawn from `wmin..=wmax` units.
    pub wmin: u64,
    pub wmax: u64,
    /// Percent of the cells that are triangle primitives (three of their four grid vertices
    /// pinned as corners; the fourth lies on a side).
    pub triangle_percent: u64,
    /// Percent of the cells with a hole in the middle: a square one (four vertices, the cell
    /// paved or submapped) or a round one (one closed circle, the cell paved; half of these
    /// disks are themselves mapped surfaces, whose corners lie on the circle's mesh nodes).
    pub hole_percent: u64,
    /// Percent of the cells that become the corner of an L-shaped submapped surface over that
    /// cell and its neighbours to the right and above (the two curves between them left out).
    pub l_percent: u64,
}

/// What one cell of [`surface_grid`] is.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Cell {
    Map,
    Pave,
    Triangle,
    /// Paved (`false`) or submapped (`true`) around a square hole.
    SquareHole(bool),
    /// Paved around a circle, the disk inside mapped (`true`) or empty.
    RoundHole(bool),
    /// The corner cell of an L-shaped submap.
    L,
    /// Part of an L-shaped submap whose corner cell is below or to the left.
    InL,
}

/// Generator (e): see [`SurfaceGrid`]. The cell kinds beyond map and pave come from a random
/// stream of their own, so with their percentages at 0 the models are those of earlier runs.
pub fn surface_grid(p: &SurfaceGrid) -> String {
    let mut rng = Lcg(p.seed);
    let (cells, mut kinds) = l_shapes(p);
    let widths = |n: usize, rng: &mut Lcg| -> Vec<u64> {
        let mut at = vec![0u64];
        for _ in 0..n {
            let w = p.wmin + rng.below(p.wmax - p.wmin + 1);
            at.push(at.last().unwrap() + w);
        }
        at
    };
    let xs = widths(p.nx, &mut rng);
    let ys = widths(p.ny, &mut rng);
    let mut t = String::with_capacity(p.nx * p.ny * 260);
    for (i, x) in xs.iter().enumerate() {
        for (j, y) in ys.iter().enumerate() {
            let _ = writeln!(t, "vertex v{i}_{j} ({x}, {y})");
        }
    }
    let goal = |w: f64, rng: &mut Lcg| {
        let g = w * p.scale * (75 + rng.below(51)) as f64 / 100.0;
        format!("soft {:.2}", g.max(0.1))
    };
    let chain = |w: u64, rng: &mut Lcg| -> Option<i64> {
        (rng.below(100) < 3 * p.hard_percent).then(|| ((w as f64 * p.scale).round() as i64).max(1))
    };
    let hard_col: Vec<Option<i64>> = (0..p.nx)
        .map(|i| chain(xs[i + 1] - xs[i], &mut rng))
        .collect();
    let hard_row: Vec<Option<i64>> = (0..p.ny)
        .map(|j| chain(ys[j + 1] - ys[j], &mut rng))
        .collect();
    // The sides inside an L: the horizontal one above its corner cell, the vertical one to
    // its right.
    let inside_h = |i: usize, j: usize| j > 0 && j < p.ny && cells[i][j - 1] == Cell::L;
    let inside_w = |i: usize, j: usize| i > 0 && i < p.nx && cells[i - 1][j] == Cell::L;
    let mut split = vec![vec![false; p.ny + 1]; p.nx];
    for i in 0..p.nx {
        let w = (xs[i + 1] - xs[i]) as f64;
        for j in 0..=p.ny {
            split[i][j] = rng.below(100) < p.split_percent && !inside_h(i, j);
            if split[i][j] {
                let _ = writeln!(t, "vertex m{i}_{j} ({}, {})", xs[i] as f64 + w / 2.0, ys[j]);
                let (a, b) = (goal(w / 2.0, &mut rng), goal(w / 2.0, &mut rng));
                let _ = writeln!(t, "curve h{i}_{j}a v{i}_{j} -> m{i}_{j} {a}");
                let _ = writeln!(t, "curve h{i}_{j}b m{i}_{j} -> v{}_{j} {b}", i + 1);
            } else {
                let g = match hard_col[i] {
                    Some(n) if rng.below(3) == 0 => format!("hard {n}"),
                    _ => goal(w, &mut rng),
                };
                if !inside_h(i, j) {
                    let _ = writeln!(t, "curve h{i}_{j} v{i}_{j} -> v{}_{j} {g}", i + 1);
                }
            }
        }
    }
    for j in 0..p.ny {
        let w = (ys[j + 1] - ys[j]) as f64;
        for i in 0..=p.nx {
            let g = match hard_row[j] {
                Some(n) if rng.below(3) == 0 => format!("hard {n}"),
                _ => goal(w, &mut rng),
            };
            if !inside_w(i, j) {
                let _ = writeln!(t, "curve w{i}_{j} v{i}_{j} -> v{i}_{} {g}", j + 1);
            }
        }
    }
    let side = |i: usize, j: usize, reverse: bool| match (split[i][j], reverse) {
        (true, false) => format!("h{i}_{j}a h{i}_{j}b"),
        (true, true) => format!("-h{i}_{j}b -h{i}_{j}a"),
        (false, false) => format!("h{i}_{j}"),
        (false, true) => format!("-h{i}_{j}"),
    };
    let mut holes = Lcg(p.seed ^ 0x6a09_e667_f3bc_c908);
    for i in 0..p.nx {
        for j in 0..p.ny {
            let (x0, x1, y0, y1) = (
                xs[i] as f64,
                xs[i + 1] as f64,
                ys[j] as f64,
                ys[j + 1] as f64,
            );
            let lp = format!(
                "loop {} w{}_{j} {} -w{i}_{j}",
                side(i, j, false),
                i + 1,
                side(i, j + 1, true)
            );
            let hole_goal = |length: f64, rng: &mut Lcg| goal(length, rng);
            let cell = match cells[i][j] {
                Cell::Map => {
                    let paved = rng.below(100) < p.paved_percent;
                    other_kind(p, paved, &mut kinds)
                }
                kind => kind,
            };
            match cell {
                Cell::InL => {}
                Cell::L => {
                    let _ = writeln!(
                        t,
                        "surface s{i}_{j} submap {{ loop {} {} w{}_{j} {} w{}_{} {} -w{i}_{} -w{i}_{j} }}",
                        side(i, j, false),
                        side(i + 1, j, false),
                        i + 2,
                        side(i + 1, j + 1, true),
                        i + 1,
                        j + 1,
                        side(i, j + 2, true),
                        j + 1,
                    );
                }
                Cell::Pave => {
                    let _ = writeln!(t, "surface s{i}_{j} pave {{ {lp} }}");
                }
                Cell::Map => {
                    let _ = writeln!(
                        t,
                        "surface s{i}_{j} map {{ {lp} corners v{i}_{j} v{}_{j} v{}_{} v{i}_{} }}",
                        i + 1,
                        i + 1,
                        j + 1,
                        j + 1
                    );
                }
                Cell::Triangle => {
                    let _ = writeln!(
                        t,
                        "surface s{i}_{j} triangle {{ {lp} corners v{i}_{j} v{}_{j} v{}_{} }}",
                        i + 1,
                        i + 1,
                        j + 1
                    );
                }
                Cell::SquareHole(submapped) => {
                    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
                    let r = (x1 - x0).min(y1 - y0) / 4.0;
                    let q = [
                        (cx - r, cy - r),
                        (cx + r, cy - r),
                        (cx + r, cy + r),
                        (cx - r, cy + r),
                    ];
                    for (k, (x, y)) in q.iter().enumerate() {
                        let _ = writeln!(t, "vertex q{i}_{j}_{k} ({x}, {y})");
                    }
                    for k in 0..4 {
                        let g = hole_goal(2.0 * r, &mut holes);
                        let _ = writeln!(
                            t,
                            "curve g{i}_{j}_{k} q{i}_{j}_{k} -> q{i}_{j}_{} {g}",
                            (k + 1) % 4
                        );
                    }
                    let scheme = if submapped { "submap" } else { "pave" };
                    let _ = writeln!(
                        t,
                        "surface s{i}_{j} {scheme} {{ {lp} hole g{i}_{j}_0 g{i}_{j}_1 g{i}_{j}_2 g{i}_{j}_3 }}"
                    );
                }
                Cell::RoundHole(disk) => {
                    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
                    let r = (x1 - x0).min(y1 - y0) / 4.0;
                    let _ = writeln!(t, "vertex b{i}_{j} ({}, {cy})", cx + r);
                    let g = hole_goal(std::f64::consts::TAU * r, &mut holes);
                    let _ = writeln!(
                        t,
                        "curve bore{i}_{j} b{i}_{j} -> b{i}_{j} circle center ({cx}, {cy}) {g}"
                    );
                    let _ = writeln!(t, "surface s{i}_{j} pave {{ {lp} hole bore{i}_{j} }}");
                    if disk {
                        let _ = writeln!(t, "surface d{i}_{j} map {{ loop bore{i}_{j} }}");
                    }
                }
            }
        }
    }
    t
}

/// Where the L shapes go (each needs its two neighbours free); every other cell is `Map` here
/// and gets its kind from [`other_kind`]. Returns the random stream of the kinds beyond map and
/// pave, which the stream of the mapped grid does not see.
fn l_shapes(p: &SurfaceGrid) -> (Vec<Vec<Cell>>, Lcg) {
    let mut kinds = Lcg(p.seed ^ 0xbb67_ae85_84ca_a73b);
    let mut cells = vec![vec![Cell::Map; p.ny]; p.nx];
    for i in 0..p.nx.saturating_sub(1) {
        for j in 0..p.ny.saturating_sub(1) {
            let free = cells[i][j] == Cell::Map
                && cells[i + 1][j] == Cell::Map
                && cells[i][j + 1] == Cell::Map;
            if free && p.l_percent > 0 && kinds.below(100) < p.l_percent {
                cells[i][j] = Cell::L;
                cells[i + 1][j] = Cell::InL;
                cells[i][j + 1] = Cell::InL;
            }
        }
    }
    (cells, kinds)
}

/// A cell that is not part of an L: a triangle, a holed cell, or mapped or paved as `paved`.
fn other_kind(p: &SurfaceGrid, paved: bool, kinds: &mut Lcg) -> Cell {
    if p.triangle_percent > 0 && kinds.below(100) < p.triangle_percent {
        return Cell::Triangle;
    }
    if p.hole_percent > 0 && kinds.below(100) < p.hole_percent {
        return match kinds.below(4) {
            0 => Cell::SquareHole(false),
            1 => Cell::SquareHole(true),
            2 => Cell::RoundHole(false),
            _ => Cell::RoundHole(true),
        };
    }
    if paved {
        Cell::Pave
    } else {
        Cell::Map
    }
}
