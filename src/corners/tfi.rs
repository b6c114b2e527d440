//! Transfinite interpolation (a Coons patch) of a mapped surface, as gmsh builds it, and the
//! quality of its cells.
//!
//! In: the boundary nodes of one loop in its plane, counter-clockwise (node `x` at index `x`,
//! as many as the loop's intervals), and the four corners as loop positions that divide it into
//! sides a, b, a, b. Out: the structured grid of (a + 1) × (b + 1) points ([`grid`]), its
//! [`CellQuality`] ([`quality`], without storing the grid), and the worst cell angle that corner
//! placement scores ([`worst_interior_corner`]).
//!
//! From a model: [`boundary_nodes`] puts a surface's outer-loop nodes where gmsh does for given
//! counts per use, and [`map_quality`] / [`map_grid`] take a surface, the outer-loop uses whose
//! start vertices are the four corners, and the counts of each use (assigned, or candidates
//! before assignment) straight to the grid's quality or to the grid.
//!
//! The patch is gmsh's (`meshGFaceTransfinite.cpp`): no smoothing, and the parameters `u` and
//! `v` run by the node spacing averaged over the two opposite sides. Grid row `j` runs from the
//! left side to the right one, `j = 0` is side 0 (corner 0 to corner 1), `j = b` is side 2
//! walked backwards; so the same nodes give the same grid gmsh meshes from meshc's `.geo`.
//!
//! The scaled Jacobian of a cell is gmsh's `minSJ` of a bilinear quad: the smallest Jacobian
//! determinant over the cell (the determinant of a bilinear map is linear in each parameter,
//! so its extremes are at the corners, where it is the cross product of the two edges there)
//! over the determinant at the cell's centre (the mean of the four, a quarter of the cross
//! products' sum, which is the cell's area). It is 1 for every parallelogram, below 1 for a
//! trapezoid, 0 for a cell with a straight corner and negative for a non-convex one. Like gmsh,
//! it measures each cell in its own orientation, so a cell turned over as a whole scores well;
//! [`inverted`] counts those too (and every non-convex or degenerate cell).

use crate::model::geometry::{add, cross, dot, newell, normalize, scale, Vec3};
use crate::model::{Model, Surface};

/// The plane a loop's nodes are put in: plane point `[s, t]` is the space point
/// `s · e1 + t · e2 + offset · normal`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    pub e1: Vec3,
    pub e2: Vec3,
    pub normal: Vec3,
    pub offset: f64,
}

impl Plane {
    /// The space point of a plane point.
    pub fn lift(&self, p: [f64; 2]) -> Vec3 {
        add(
            add(scale(self.e1, p[0]), scale(self.e2, p[1])),
            scale(self.normal, self.offset),
        )
    }
}

/// The outer loop's mesh nodes where gmsh puts them for `counts[u]` intervals on outer-loop
/// use `u` (node k of n at fraction k / n of its curve's length), in the loop's plane with the
/// loop counter-clockwise: node x of the loop at index x; and that plane. `None` when a curve
/// has no geometry, a count is below 1 or the loop has no plane.
pub fn boundary_nodes(
    model: &Model,
    surface: &Surface,
    counts: &[i64],
) -> Option<(Vec<[f64; 2]>, Plane)> {
    let uses = &surface.outer.uses;
    if counts.len() != uses.len() || counts.iter().any(|&n| n < 1) {
        return None;
    }
    let mut points = Vec::new();
    for (u, n) in uses.iter().zip(counts) {
        let g = model.curve(u.curve).geometry.as_ref()?;
        for k in 0..*n {
            let along = if u.reversed { n - k } else { k };
            points.push(g.point_at(along as f64 / *n as f64));
        }
    }
    let normal = normalize(newell(&points))?;
    let axis = if normal[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let e1 = normalize(cross(axis, normal))?;
    let e2 = cross(normal, e1);
    let offset = points.iter().map(|p| dot(*p, normal)).sum::<f64>() / points.len() as f64;
    let nodes = points.iter().map(|p| [dot(*p, e1), dot(*p, e2)]).collect();
    Some((
        nodes,
        Plane {
            e1,
            e2,
            normal,
            offset,
        },
    ))
}

/// The boundary and corner positions of a surface mapped on the start vertices of outer-loop
/// uses `corner_uses` (in loop order) with `counts[u]` intervals on use `u`, or `None` when
/// they do not make sides a, b, a, b or [`boundary_nodes`] fails.
fn map_boundary(
    model: &Model,
    surface: &Surface,
    corner_uses: [usize; 4],
    counts: &[i64],
) -> Option<(Vec<[f64; 2]>, [i64; 4], Plane)> {
    let (nodes, plane) = boundary_nodes(model, surface, counts)?;
    let total = nodes.len() as i64;
    let at = |u: usize| -> Option<i64> { Some(counts.get(..u)?.iter().sum()) };
    let mut corners = [0; 4];
    for k in 0..4 {
        corners[k] = at(corner_uses[k])?;
        // Corners in loop order may wrap past the loop's start.
        if k > 0 && corners[k] <= corners[k - 1] {
            corners[k] += total;
        }
    }
    Patch::new(&nodes, corners)?;
    Some((nodes, corners, plane))
}

/// The [`CellQuality`] of the grid of a surface mapped on the start vertices of outer-loop
/// uses `corner_uses` with `counts[u]` intervals on use `u`: what gmsh's transfinite mesh of it
/// would score. `None` when the counts do not make sides a, b, a, b.
pub fn map_quality(
    model: &Model,
    surface: &Surface,
    corner_uses: [usize; 4],
    counts: &[i64],
) -> Option<CellQuality> {
    let (nodes, corners, _) = map_boundary(model, surface, corner_uses, counts)?;
    quality(&nodes, corners)
}

/// The grid of [`map_quality`], in the loop's plane, and the plane.
pub fn map_grid(
    model: &Model,
    surface: &Surface,
    corner_uses: [usize; 4],
    counts: &[i64],
) -> Option<(Grid, Plane)> {
    let (nodes, corners, plane) = map_boundary(model, surface, corner_uses, counts)?;
    Some((grid(&nodes, corners)?, plane))
}

/// One patch: its boundary and gmsh's parameters along each pair of opposite sides.
struct Patch<'a> {
    nodes: &'a [[f64; 2]],
    corners: [i64; 4],
    /// Intervals of sides 0 and 2, and of sides 1 and 3.
    a: usize,
    b: usize,
    us: Vec<f64>,
    vs: Vec<f64>,
}

impl<'a> Patch<'a> {
    /// `None` unless there is one node per interval and the corners cut sides a, b, a, b of at
    /// least one interval each, in walking order.
    fn new(nodes: &'a [[f64; 2]], corners: [i64; 4]) -> Option<Patch<'a>> {
        let total = nodes.len() as i64;
        let a = corners[1] - corners[0];
        let b = corners[2] - corners[1];
        if a < 1 || b < 1 || corners[3] - corners[2] != a || 2 * (a + b) != total {
            return None;
        }
        let mut patch = Patch {
            nodes,
            corners,
            a: a as usize,
            b: b as usize,
            us: Vec::new(),
            vs: Vec::new(),
        };
        patch.us = patch.fractions(patch.a, &|p, i| p.bottom(i), &|p, i| p.top(i));
        patch.vs = patch.fractions(patch.b, &|p, j| p.right(j), &|p, j| p.left(j));
        Some(patch)
    }

    fn at(&self, x: i64) -> [f64; 2] {
        self.nodes[x.rem_euclid(self.nodes.len() as i64) as usize]
    }
    fn bottom(&self, i: usize) -> [f64; 2] {
        self.at(self.corners[0] + i as i64)
    }
    fn right(&self, j: usize) -> [f64; 2] {
        self.at(self.corners[1] + j as i64)
    }
    fn top(&self, i: usize) -> [f64; 2] {
        self.at(self.corners[3] - i as i64)
    }
    fn left(&self, j: usize) -> [f64; 2] {
        self.at(self.corners[0] - j as i64)
    }

    /// gmsh's parameters along a pair of sides: cumulative spacing averaged over both.
    fn fractions(
        &self,
        count: usize,
        one: &dyn Fn(&Self, usize) -> [f64; 2],
        other: &dyn Fn(&Self, usize) -> [f64; 2],
    ) -> Vec<f64> {
        let step = |f: &dyn Fn(&Self, usize) -> [f64; 2], i: usize| {
            let (q, r) = (f(self, i - 1), f(self, i));
            (r[0] - q[0]).hypot(r[1] - q[1])
        };
        let mut t = vec![0.0; count + 1];
        for i in 1..=count {
            t[i] = t[i - 1] + 0.5 * (step(one, i) + step(other, i));
        }
        let last = t[count];
        if last > 0.0 {
            t.iter_mut().for_each(|x| *x /= last);
        }
        t
    }

    /// Grid row `j`, left to right.
    fn row(&self, j: usize) -> Vec<[f64; 2]> {
        let (a, b) = (self.a, self.b);
        let (c00, c10, c11, c01) = (self.bottom(0), self.bottom(a), self.top(a), self.top(0));
        (0..=a)
            .map(|i| {
                if j == 0 {
                    return self.bottom(i);
                } else if j == b {
                    return self.top(i);
                } else if i == 0 {
                    return self.left(j);
                } else if i == a {
                    return self.right(j);
                }
                let (u, v) = (self.us[i], self.vs[j]);
                let (bo, to, le, ri) = (self.bottom(i), self.top(i), self.left(j), self.right(j));
                let mut q = [0.0; 2];
                for d in 0..2 {
                    q[d] = (1.0 - v) * bo[d] + v * to[d] + (1.0 - u) * le[d] + u * ri[d]
                        - ((1.0 - u) * (1.0 - v) * c00[d]
                            + u * (1.0 - v) * c10[d]
                            + u * v * c11[d]
                            + (1.0 - u) * v * c01[d]);
                }
                q
            })
            .collect()
    }

    /// Every cell, row by row, as (i, j, corners counter-clockwise from its lower left). Two
    /// rows are kept at a time, so a fine patch (a 12,000 × 4,000 plate) costs time in its cells
    /// but memory only in its width.
    fn for_each_cell(&self, mut f: impl FnMut(usize, usize, &[[f64; 2]; 4])) {
        self.for_each_cell_while(|i, j, cell| {
            f(i, j, cell);
            true
        });
    }

    /// [`Patch::for_each_cell`] until `f` returns false (the rows after are not built).
    fn for_each_cell_while(&self, mut f: impl FnMut(usize, usize, &[[f64; 2]; 4]) -> bool) {
        let mut lower = self.row(0);
        for j in 0..self.b {
            let upper = self.row(j + 1);
            for i in 0..self.a {
                if !f(i, j, &[lower[i], lower[i + 1], upper[i + 1], upper[i]]) {
                    return;
                }
            }
            lower = upper;
        }
    }
}

/// A structured grid: `(columns + 1) × (rows + 1)` points, row by row.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Intervals along sides 0 and 2 (the `i` direction).
    pub columns: usize,
    /// Intervals along sides 1 and 3 (the `j` direction).
    pub rows: usize,
    points: Vec<[f64; 2]>,
}

impl Grid {
    /// Grid point `(i, j)`: `(0, 0)` is corner 0, `(columns, 0)` corner 1, `(columns, rows)`
    /// corner 2, `(0, rows)` corner 3.
    pub fn point(&self, i: usize, j: usize) -> [f64; 2] {
        self.points[j * (self.columns + 1) + i]
    }

    /// Every point, row by row.
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }

    /// Cell `(i, j)`, counter-clockwise from `(i, j)`.
    pub fn cell(&self, i: usize, j: usize) -> [[f64; 2]; 4] {
        [
            self.point(i, j),
            self.point(i + 1, j),
            self.point(i + 1, j + 1),
            self.point(i, j + 1),
        ]
    }
}

/// The quality of a patch's cells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellQuality {
    /// The smallest [`scaled_jacobian`] of any cell.
    pub min_scaled_jacobian: f64,
    /// The mean over cells.
    pub mean_scaled_jacobian: f64,
    /// Cells that are degenerate, not convex or turned over against the surface
    /// ([`inverted`]).
    pub inverted: usize,
    pub cells: usize,
}

/// The grid of the patch on `nodes` with corners at loop positions `corners`, or `None` when
/// they do not make sides a, b, a, b ([`module docs`](self)).
pub fn grid(nodes: &[[f64; 2]], corners: [i64; 4]) -> Option<Grid> {
    let patch = Patch::new(nodes, corners)?;
    let mut points = Vec::with_capacity((patch.a + 1) * (patch.b + 1));
    for j in 0..=patch.b {
        points.extend(patch.row(j));
    }
    Some(Grid {
        columns: patch.a,
        rows: patch.b,
        points,
    })
}

/// The quality of the patch's cells ([`scaled_jacobian`]), computed row by row without the
/// whole grid; `None` as for [`grid`].
pub fn quality(nodes: &[[f64; 2]], corners: [i64; 4]) -> Option<CellQuality> {
    let patch = Patch::new(nodes, corners)?;
    let mut q = CellQuality {
        min_scaled_jacobian: f64::INFINITY,
        mean_scaled_jacobian: 0.0,
        inverted: 0,
        cells: 0,
    };
    let mut sum = 0.0;
    patch.for_each_cell(|_, _, cell| {
        let sj = scaled_jacobian(cell);
        q.min_scaled_jacobian = q.min_scaled_jacobian.min(sj);
        sum += sj;
        q.cells += 1;
        q.inverted += usize::from(inverted(cell));
    });
    q.mean_scaled_jacobian = sum / q.cells as f64;
    Some(q)
}

/// The quality of a grid's cells, as [`quality`] computes it.
pub fn grid_quality(grid: &Grid) -> CellQuality {
    let mut q = CellQuality {
        min_scaled_jacobian: f64::INFINITY,
        mean_scaled_jacobian: 0.0,
        inverted: 0,
        cells: grid.columns * grid.rows,
    };
    let mut sum = 0.0;
    for j in 0..grid.rows {
        for i in 0..grid.columns {
            let cell = grid.cell(i, j);
            let sj = scaled_jacobian(&cell);
            q.min_scaled_jacobian = q.min_scaled_jacobian.min(sj);
            sum += sj;
            q.inverted += usize::from(inverted(&cell));
        }
    }
    q.mean_scaled_jacobian = sum / q.cells.max(1) as f64;
    q
}

/// The four corner cross products of a cell (each twice the area of the triangle at that
/// corner; their sum is four times the cell's area), counter-clockwise positive.
fn corner_crosses(cell: &[[f64; 2]; 4]) -> [f64; 4] {
    let cross = |k: usize| {
        let (o, next, prev) = (cell[k], cell[(k + 1) % 4], cell[(k + 3) % 4]);
        let (e1, e2) = (
            [next[0] - o[0], next[1] - o[1]],
            [prev[0] - o[0], prev[1] - o[1]],
        );
        e1[0] * e2[1] - e1[1] * e2[0]
    };
    [cross(0), cross(1), cross(2), cross(3)]
}

/// gmsh's `minSJ` of a bilinear quad (module docs): the smallest corner cross product over
/// the cell's area, both taken in the cell's own orientation as gmsh does, so a cell turned
/// over as a whole scores as if it were not (see [`inverted`]). 0 for a cell of no area.
pub fn scaled_jacobian(cell: &[[f64; 2]; 4]) -> f64 {
    let c = corner_crosses(cell);
    let area = c.iter().sum::<f64>() / 4.0;
    if area == 0.0 {
        return 0.0;
    }
    let sign = area.signum();
    c.iter().map(|x| x * sign).fold(f64::INFINITY, f64::min) / area.abs()
}

/// Whether a cell is degenerate, not convex or turned over against the surface (some corner
/// cross product at most 0 with the surface counter-clockwise); unlike [`scaled_jacobian`]
/// this sees a cell folded over as a whole.
pub fn inverted(cell: &[[f64; 2]; 4]) -> bool {
    corner_crosses(cell).iter().any(|&x| x <= 0.0)
}

/// The smallest sine of any cell angle of the patch over all cell corners but the patch's own
/// four (boundary angles, which corner placement scores on its own), and the grid point where
/// it is; negative for a folded or non-convex cell. `None` as for [`grid`].
pub fn worst_interior_corner(nodes: &[[f64; 2]], corners: [i64; 4]) -> Option<(f64, [f64; 2])> {
    worst_interior_corner_until(nodes, corners, f64::NEG_INFINITY)
}

/// [`worst_interior_corner`], but the scan stops at the first cell corner whose sine is at most
/// `enough` (then that corner is returned, not necessarily the worst): for a caller that only
/// asks whether the worst is above `enough`, and scans many patches.
pub fn worst_interior_corner_until(
    nodes: &[[f64; 2]],
    corners: [i64; 4],
    enough: f64,
) -> Option<(f64, [f64; 2])> {
    let patch = Patch::new(nodes, corners)?;
    let (a, b) = (patch.a, patch.b);
    let mut worst = (f64::INFINITY, patch.bottom(0));
    patch.for_each_cell_while(|i, j, cell| {
        // Each edge's vector and length once per cell (two corners use it): the same values
        // as `corner_sine` at each corner, with half its square roots (the negated vector of
        // an edge walked back is exact, and so is its length).
        let edge = |k: usize| {
            let (o, next) = (cell[k], cell[(k + 1) % 4]);
            let e = [next[0] - o[0], next[1] - o[1]];
            (e, e[0].hypot(e[1]))
        };
        let edges = [edge(0), edge(1), edge(2), edge(3)];
        for k in 0..4 {
            let patch_corner = matches!(
                (k, i == 0, i + 1 == a, j == 0, j + 1 == b),
                (0, true, _, true, _)
                    | (1, _, true, true, _)
                    | (2, _, true, _, true)
                    | (3, true, _, _, true)
            );
            if patch_corner {
                continue;
            }
            let ((e1, l1), (back, l2)) = (edges[k], edges[(k + 3) % 4]);
            let e2 = [-back[0], -back[1]];
            let l = l1 * l2;
            let sine = if l > 0.0 {
                (e1[0] * e2[1] - e1[1] * e2[0]) / l
            } else {
                0.0
            };
            if sine < worst.0 {
                worst = (sine, cell[k]);
            }
        }
        worst.0 > enough
    });
    Some(worst)
}

/// The sine of the angle at `o` from the edge towards `next` to the edge towards `prev`
/// (positive for a convex corner of a counter-clockwise cell; 0 for a degenerate one).
pub fn corner_sine(o: [f64; 2], next: [f64; 2], prev: [f64; 2]) -> f64 {
    let e1 = [next[0] - o[0], next[1] - o[1]];
    let e2 = [prev[0] - o[0], prev[1] - o[1]];
    let l = e1[0].hypot(e1[1]) * e2[0].hypot(e2[1]);
    if l > 0.0 {
        (e1[0] * e2[1] - e1[1] * e2[0]) / l
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The boundary of an axis-parallel `w × h` rectangle with `a × b` intervals, counter-
    /// clockwise from the origin; corners at 0, a, a + b, 2a + b.
    fn rectangle(w: f64, h: f64, a: usize, b: usize) -> (Vec<[f64; 2]>, [i64; 4]) {
        let mut nodes = Vec::new();
        for i in 0..a {
            nodes.push([w * i as f64 / a as f64, 0.0]);
        }
        for j in 0..b {
            nodes.push([w, h * j as f64 / b as f64]);
        }
        for i in 0..a {
            nodes.push([w - w * i as f64 / a as f64, h]);
        }
        for j in 0..b {
            nodes.push([0.0, h - h * j as f64 / b as f64]);
        }
        let (a, b) = (a as i64, b as i64);
        (nodes, [0, a, a + b, 2 * a + b])
    }

    #[test]
    fn a_rectangle_is_a_uniform_grid_of_perfect_cells() {
        let (nodes, corners) = rectangle(3.0, 2.0, 3, 4);
        let g = grid(&nodes, corners).unwrap();
        assert_eq!((g.columns, g.rows, g.points().len()), (3, 4, 20));
        assert_eq!(g.point(0, 0), [0.0, 0.0]);
        assert_eq!(g.point(3, 4), [3.0, 2.0]);
        assert_eq!(g.point(1, 2), [1.0, 1.0]);
        let q = quality(&nodes, corners).unwrap();
        assert_eq!(q.cells, 12);
        assert_eq!(q.inverted, 0);
        assert!((q.min_scaled_jacobian - 1.0).abs() < 1e-12);
        assert!((q.mean_scaled_jacobian - 1.0).abs() < 1e-12);
        assert_eq!(grid_quality(&g), q);
        // Starting the corners one side later turns the grid, not its quality.
        let turned = quality(&nodes, [3, 7, 10, 14]).unwrap();
        assert_eq!((turned.cells, turned.inverted), (12, 0));
    }

    /// The worst interior corner is exactly (bit for bit) the least `corner_sine` over every
    /// cell corner but the patch's four, on patches with jittered, folded and repeated nodes.
    #[test]
    fn the_worst_interior_corner_is_the_least_corner_sine() {
        let mut state = 0x5eed_u64;
        let mut jitter = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 33) as f64 / (1u64 << 31) as f64 - 0.5) * 0.8
        };
        for case in 0..60 {
            let (a, b) = (1 + case % 5, 1 + case % 7);
            let (mut nodes, corners) = rectangle(2.0, 1.5, a, b);
            for n in nodes.iter_mut().skip(1) {
                n[0] += jitter() * if case % 3 == 0 { 3.0 } else { 0.5 };
                n[1] += jitter() * 0.5;
            }
            if case % 4 == 1 {
                nodes[2] = nodes[1]; // an edge of no length
            }
            let patch = Patch::new(&nodes, corners).unwrap();
            let mut expected = (f64::INFINITY, patch.bottom(0));
            patch.for_each_cell(|i, j, cell| {
                for k in 0..4 {
                    let own = [(0, 0), (a - 1, 0), (a - 1, b - 1), (0, b - 1)][k] == (i, j);
                    let sine = corner_sine(cell[k], cell[(k + 1) % 4], cell[(k + 3) % 4]);
                    if !own && sine < expected.0 {
                        expected = (sine, cell[k]);
                    }
                }
            });
            let got = worst_interior_corner(&nodes, corners).unwrap();
            assert_eq!(got.0.to_bits(), expected.0.to_bits(), "case {case}");
            assert_eq!(got.1, expected.1, "case {case}");
        }
    }

    #[test]
    fn scaled_jacobians_match_gmsh_on_single_quads() {
        // gmsh 4.15 `getElementQualities(.., "minSJ")` of each quad, by hand through its API.
        let cases: [([[f64; 2]; 4], f64); 5] = [
            ([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], 1.0),
            ([[0.0, 0.0], [1.0, 0.0], [1.5, 1.0], [0.5, 1.0]], 1.0),
            (
                [[0.0, 0.0], [0.4, 0.0], [4.0 / 9.0, 1.0], [0.0, 1.0]],
                0.947_368_421_052_631_4,
            ),
            ([[0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [0.0, 1.0]], 2.0 / 3.0),
            (
                [[0.0, 0.0], [1.0, 0.0], [0.3, 0.3], [0.0, 1.0]],
                -1.333_333_333_333_333,
            ),
        ];
        for (cell, gmsh) in cases {
            assert!((scaled_jacobian(&cell) - gmsh).abs() < 1e-12, "{cell:?}");
        }
        // Turned over as a whole: gmsh measures it in its own orientation; it is inverted.
        let flipped = [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]];
        assert_eq!(scaled_jacobian(&flipped), 1.0);
        assert!(inverted(&flipped));
        // gmsh: a non-convex cell turned over, -0.18181818 (the L-bracket's grid).
        let mixed = [[0.0, 0.0], [1.0, 0.0], [1.0, -1.0], [-0.2, 0.2]];
        let c = corner_crosses(&mixed);
        let area: f64 = c.iter().sum::<f64>() / 4.0;
        assert!(area < 0.0 && c.iter().any(|&x| x > 0.0), "{c:?}");
        assert!(scaled_jacobian(&mixed) < 0.0 && inverted(&mixed));
        assert!(!inverted(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]));
        assert_eq!(scaled_jacobian(&[[0.0, 0.0]; 4]), 0.0);
    }

    #[test]
    fn a_model_surface_goes_straight_to_its_quality() {
        let path = format!("{}/examples/l-bracket.mesh", env!("CARGO_MANIFEST_DIR"));
        let source =
            crate::source::Source::new("l-bracket.mesh", std::fs::read_to_string(path).unwrap());
        let c = crate::compile(&source, &crate::Options::default(), crate::Stage::Intervals);
        let (model, corners, a) = (c.model.unwrap(), c.corners.unwrap(), c.assignment.unwrap());
        let surface = &model.surfaces[0];
        let crate::corners::LayoutKind::Map { corners: at, .. } = corners.layouts[0].kind else {
            panic!("mapped")
        };
        let counts: Vec<i64> = surface
            .outer
            .uses
            .iter()
            .map(|u| a.intervals[u.curve.0])
            .collect();
        let q = map_quality(&model, surface, at, &counts).unwrap();
        // As `solve --quality` and gmsh: -12 over 90 cells, 10 inverted.
        assert!((q.min_scaled_jacobian + 12.0).abs() < 1e-6, "{q:?}");
        assert_eq!((q.cells, q.inverted), (90, 10));
        let (g, plane) = map_grid(&model, surface, at, &counts).unwrap();
        assert_eq!((g.columns, g.rows), (15, 6));
        // Grid point (0, 0) is corner 0's vertex.
        let p = plane.lift(g.point(0, 0));
        let v = model.vertex(surface.outer.uses[at[0]].start).position;
        assert!((0..3).all(|d| (p[d] - v[d]).abs() < 1e-9), "{p:?} {v:?}");
        // Counts that do not balance the sides give nothing, and no panic.
        let mut off = counts.clone();
        off[0] += 1;
        assert!(map_quality(&model, surface, at, &off).is_none());
        assert!(map_quality(&model, surface, at, &counts[1..]).is_none());
        // The same corners listed from the second one: the same grid, turned.
        let turned = [at[1], at[2], at[3], at[0]];
        let t = map_quality(&model, surface, turned, &counts).unwrap();
        assert_eq!((t.cells, t.inverted), (90, 10));
    }

    #[test]
    fn corners_that_do_not_make_a_b_a_b_give_nothing() {
        let (nodes, _) = rectangle(3.0, 2.0, 3, 4);
        assert!(grid(&nodes, [0, 3, 7, 11]).is_none());
        assert!(grid(&nodes, [0, 0, 7, 7]).is_none());
        assert!(quality(&nodes[1..], [0, 3, 7, 10]).is_none());
        assert!(worst_interior_corner(&[], [0, 1, 2, 3]).is_none());
    }

    #[test]
    fn an_l_whose_side_runs_over_its_reflex_vertex_folds() {
        // An L of 2 × 2 without the square (1..2, 1..2), mapped on (0,0), (2,0), (2,1), (1,2):
        // side 2 runs over the reflex vertex (1,1), and the patch folds there.
        let path = [
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ];
        let counts = [4, 4, 1, 3, 3, 1];
        let mut nodes = Vec::new();
        for k in 0..6 {
            let (p, q) = (path[k], path[(k + 1) % 6]);
            for s in 0..counts[k] {
                let t = s as f64 / counts[k] as f64;
                nodes.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
            }
        }
        let q = quality(&nodes, [0, 4, 8, 12]).unwrap();
        let (sine, at) = worst_interior_corner(&nodes, [0, 4, 8, 12]).unwrap();
        assert!(q.min_scaled_jacobian < 0.0 && q.inverted > 0, "{q:?}");
        assert!(sine < 0.0, "{sine}");
        assert!((at[0] - 1.0).hypot(at[1] - 1.0) < 0.6, "{at:?}");
    }
}
