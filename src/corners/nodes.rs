//! Corners on mesh nodes, before assignment: the piece system of a loop whose vertices cannot
//! hold the four map corners (a disk bounded by one circle; a union of circles whose vertices
//! are all reflex).
//!
//! In ([`plan`]): the turning along each use of the loop. Out: a [`PiecePlan`]: how many corners each use
//! holds, its pieces (a use holding k corners splits into k + 1 pieces of at least one interval
//! each; the loop's vertices stay piece boundaries but are not corners), and the map rule on the
//! pieces (the two pairs of opposite sides, as piece lists, with equal sums).
//!
//! Corners are spread by turning: the tangent turns 2π around the loop and a corner is due every
//! quarter turn, so each use gets its share of the four corners by largest remainder of
//! `4 · turning / Σ turning` over the convex uses (ties in loop order). A concave use (turning
//! against the loop, like the inner arc of a crescent) holds none: each of its interior nodes
//! has an interior angle above π, and a corner there leaves a non-convex corner cell.
//!
//! After assignment, [`place`] chooses among the exact divisions of the loop (sides a, b, a, b
//! with every corner strictly inside its use; O(N²) of them for N intervals, as in §2.1 of the
//! paper, which places corners on meshed curves the same way) and [`piece_lengths`] turns the
//! chosen node positions into pieces. gmsh meshes the map as a transfinite (Coons) patch of the
//! boundary nodes, and a Coons patch folds when the boundary turns inwards near a corner or a
//! side bends far from straight, so a division is chosen in two steps:
//!
//! 1. A cheap measure, O(1) per division plus O(vertices), ranks them all (smaller is better):
//!    - per side, the paper's turn-angle function of its turning against a quarter of the loop's
//!      (the measure meshc used alone before);
//!    - per corner, the paper's corner-angle function (target π/2, blowing up towards π) twice:
//!      of the angle the patch sees, π minus the turning over a quarter of the shorter adjacent
//!      side on either side of the corner node (a sharp vertex there makes a good corner), and
//!      of the corner cell's own angle, π minus the turning at the node (π inside a straight
//!      stretch: a degenerate cell; above π on a concave stretch);
//!    - per reflex vertex inside a side, |exterior turn| · (1 − 2t)² / (4t(1 − t)) for its
//!      position t ∈ (0, 1) along the side: 0 in the middle, unbounded at the side's ends. The
//!      turning terms alone are blind to where a reflex vertex sits (the union of circles tied
//!      every rotation and took corners one node from its reflex vertices: 8 of 276 quads
//!      inverted);
//!    - ties (costs within about a billionth, relatively) go to the division whose vertices sit
//!      closest to the middles of their sides (the disk's vertex in the middle of a side), then
//!      to loop order.
//! 2. The Coons patch itself decides: in that order, the first division whose patch has no cell
//!    angle with a sine below [`SAFE_PATCH`] (the patch's four corner angles aside, they are the
//!    boundary's and scored above) is taken; the patch is built like gmsh's (`u`, `v` by node
//!    spacing averaged over opposite sides) on the nodes where gmsh puts them. If none is safe
//!    within [`PATCH_BUDGET`] cells, the division with the best worst cell is taken. The budget
//!    counts cells, not time, so the choice is the same on every machine; for the examples it
//!    checks every division.
//!
//! In ([`place`]): a [`LoopShape`] (counts, corner shares, turning, vertex angles, lengths and,
//! from the export, the nodes where gmsh puts them; without them the nodes are rebuilt from
//! lengths and turning, exact for lines and arcs up to a rigid motion). Out: the four corner
//! positions.
//!
//! Not every loop can avoid a poor cell: opposite corners are half the loop apart, so on a
//! closed polyline with an odd number of bends (a pentagon) one corner always lands inside a
//! straight stretch, where its cell is degenerate (angle π).

/// A piece: (use position in the loop, piece index along the use in walking order).
pub type PieceRef = (usize, usize);

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PiecePlan {
    /// Corners on each use's interior nodes.
    pub corners_per_use: Vec<usize>,
    /// The four sides, each the pieces it runs over in walking order; side k starts at corner k.
    pub sides: [Vec<PieceRef>; 4],
}

impl PiecePlan {
    /// The map rule on pieces: side 0 with side 2, side 1 with side 3.
    pub fn equal_sums(&self) -> [(&[PieceRef], &[PieceRef]); 2] {
        [
            (&self.sides[0], &self.sides[2]),
            (&self.sides[1], &self.sides[3]),
        ]
    }

    /// The pieces of use `u` (its corner count plus one).
    pub fn pieces_of(&self, u: usize) -> usize {
        self.corners_per_use[u] + 1
    }
}

/// Spread four corners over the uses by turning, and cut the loop into sides of pieces.
/// Only curves that turn the loop's way (convex ones) hold corners: every interior node of a
/// concave curve has an interior angle above π, so a corner there makes a non-convex cell.
/// `None` for an empty loop or one whose curves do not turn.
pub fn plan(turning: &[f64]) -> Option<PiecePlan> {
    let way = turning.iter().sum::<f64>().signum();
    let convex: Vec<f64> = turning.iter().map(|t| (t * way).max(0.0)).collect();
    let total: f64 = convex.iter().sum();
    if turning.is_empty() || total <= 0.0 {
        return None;
    }
    let shares: Vec<f64> = convex.iter().map(|t| 4.0 * t / total).collect();
    let mut corners: Vec<usize> = shares.iter().map(|s| s.floor() as usize).collect();
    let mut left = 4 - corners.iter().sum::<usize>();
    let mut order: Vec<usize> = (0..turning.len()).collect();
    order.sort_by(|&a, &b| {
        let ra = shares[a] - shares[a].floor();
        let rb = shares[b] - shares[b].floor();
        rb.total_cmp(&ra).then(a.cmp(&b))
    });
    for &u in &order {
        if left == 0 {
            break;
        }
        corners[u] += 1;
        left -= 1;
    }
    // Walk the pieces; a corner sits between piece j and j + 1 of the same use.
    let mut walk: Vec<PieceRef> = Vec::new();
    let mut cut_after: Vec<usize> = Vec::new();
    for (u, &k) in corners.iter().enumerate() {
        for j in 0..=k {
            walk.push((u, j));
            if j < k {
                cut_after.push(walk.len() - 1);
            }
        }
    }
    let m = walk.len();
    let mut sides: [Vec<PieceRef>; 4] = Default::default();
    for (s, side) in sides.iter_mut().enumerate() {
        let start = cut_after[s] + 1;
        let end = cut_after[(s + 1) % 4] + 1;
        let len = (end + m - start) % m;
        let len = if len == 0 { m } else { len };
        *side = (0..len).map(|i| walk[(start + i) % m]).collect();
    }
    Some(PiecePlan {
        corners_per_use: corners,
        sides,
    })
}

/// The loop as [`place`] sees it: per use its intervals, corner share, turning, the exterior
/// turn at its start vertex and its length.
#[derive(Debug, Clone, Copy)]
pub struct LoopShape<'a> {
    /// Intervals per use (after assignment).
    pub lengths: &'a [i64],
    pub corners_per_use: &'a [usize],
    /// Signed turning along each use (positive = left).
    pub turning: &'a [f64],
    /// π − interior angle at each use's start vertex (negative at a reflex vertex).
    pub exterior: &'a [f64],
    /// Length of each use in model units (the node spacing of its curve is length / intervals).
    pub arc_lengths: &'a [f64],
    /// The loop's nodes in its plane (counter-clockwise, node x at index x, one per interval),
    /// when the geometry is known; else they are rebuilt from lengths and turning.
    pub nodes: Option<&'a [[f64; 2]]>,
}

/// How many Coons-patch cells [`place`] may evaluate in all (the candidates best by the cheap
/// measure first). A budget in cells, not time, keeps the choice the same on every machine.
pub const PATCH_BUDGET: u64 = 4_000_000;

/// How many divisions [`place`] scores with the cheap measure at most (a stride beyond).
pub const MAX_DIVISIONS: u64 = 1 << 20;

/// How many divisions, best by the cheap measure, [`place`] keeps for the patch check.
pub const KEPT: usize = 1 << 14;

/// A Coons patch whose worst cell angle has at least this sine is fold-free with a margin: a
/// cell angle within 6° of 0 or π is nearly degenerate even where it does not fold.
pub const SAFE_PATCH: f64 = 0.1;

/// Corner positions on the loop's nodes (counted from the start of use 0), or `None` when no
/// exact division exists. See the module docs for how a division is chosen.
pub fn place(shape: &LoopShape) -> Option<[i64; 4]> {
    let LoopShape {
        lengths,
        corners_per_use,
        turning,
        exterior,
        arc_lengths,
        ..
    } = *shape;
    let n = lengths.len();
    if n == 0
        || corners_per_use.len() != n
        || turning.len() != n
        || exterior.len() != n
        || arc_lengths.len() != n
    {
        return None;
    }
    if lengths.iter().any(|&l| l < 1) || corners_per_use.iter().sum::<usize>() != 4 {
        return None;
    }
    let total: i64 = lengths.iter().sum();
    if total % 2 != 0 {
        return None;
    }
    let profile = Profile::new(shape);
    let mut ranges: Vec<(i64, i64)> = Vec::new();
    for u in 0..n {
        for _ in 0..corners_per_use[u] {
            ranges.push((profile.starts[u], profile.starts[u] + lengths[u]));
        }
    }
    let half = total / 2;
    // Costs within about a billionth of each other (relative: ln(1 + cost) in steps of 1e-9)
    // are ties, so rounding noise cannot break a symmetric shape's ties; then balance, then
    // loop order: a total order.
    let key = |cost: f64, balance: f64, p: [i64; 4]| {
        (
            (cost.max(0.0).ln_1p() * 1e9).round() as i64,
            (balance * 1e6).round() as i64,
            p,
        )
    };
    let mut candidates: Vec<(i64, i64, [i64; 4])> = Vec::new();
    // Every (c, a) up to [`MAX_DIVISIONS`]; beyond, both run on an even stride (a disk of
    // 31,416 intervals has 123 million divisions: the corners move by a few nodes at most).
    let pairs = (ranges[0].1 - ranges[0].0 - 1).max(0) as u128 * (half - 1).max(0) as u128;
    let stride = if pairs > MAX_DIVISIONS as u128 {
        ((pairs as f64 / MAX_DIVISIONS as f64).sqrt().ceil() as i64).max(1)
    } else {
        1
    };
    for c in (ranges[0].0 + 1..ranges[0].1).step_by(stride as usize) {
        for a in (1..half).step_by(stride as usize) {
            let p = [c, c + a, c + half, c + half + a];
            if (0..4).all(|k| ranges[k].0 < p[k] && p[k] < ranges[k].1) {
                let (cost, balance) = profile.cost(&p);
                candidates.push(key(cost, balance, p));
                // Only the best [`KEPT`] can be checked within the budget: keep memory bounded.
                if candidates.len() >= 2 * KEPT {
                    candidates.select_nth_unstable(KEPT);
                    candidates.truncate(KEPT);
                }
            }
        }
    }
    candidates.sort_unstable();
    let first = candidates.first()?.2;
    let nodes = profile.nodes.clone();
    let mut spent: u64 = 0;
    let mut best: Option<(f64, [i64; 4])> = None;
    for &(_, _, p) in &candidates {
        let cells = (p[1] - p[0]) as u64 * (p[2] - p[1]) as u64;
        // A patch beyond the budget is not built at all (a 7,854 × 7,854 grid is a gigabyte):
        // the cheap measure's choice stands.
        if spent + cells > PATCH_BUDGET {
            break;
        }
        spent += cells;
        // Only a patch better than the best so far (or safe, which is better) matters: the
        // scan of one that is not stops at its first cell as bad as the best (the budget is
        // charged in full all the same, so the choice does not depend on where it stopped).
        // (Below the safe sine too, so that a stopped scan is never taken for a safe one.)
        let enough = best.map_or(f64::NEG_INFINITY, |(b, _)| {
            (b + 1e-9).min(SAFE_PATCH - f64::EPSILON)
        });
        let worst = coons_worst_cell_until(&nodes, total, &p, enough);
        if worst >= SAFE_PATCH {
            return Some(p);
        }
        if best.as_ref().is_none_or(|(b, _)| worst > *b + 1e-9) {
            best = Some((worst, p));
        }
    }
    Some(best.map_or(first, |(_, p)| p))
}

/// The turning along the loop as a function of the loop position (intervals from vertex 0).
struct Profile<'a> {
    shape: &'a LoopShape<'a>,
    starts: Vec<i64>,
    /// Turning from just after vertex 0 to the start of each use (its start vertex included).
    before: Vec<f64>,
    total: i64,
    /// The whole loop's turning (2π for a simple loop).
    full: f64,
    /// The loop's nodes in the plane (given, or rebuilt).
    nodes: Vec<[f64; 2]>,
    /// With given nodes: the turning up to each node (x = 0..=total), measured on the chords
    /// between nodes, which sees a polyline's bends where they are.
    at_nodes: Option<Vec<f64>>,
}

impl<'a> Profile<'a> {
    fn new(shape: &'a LoopShape<'a>) -> Profile<'a> {
        let n = shape.lengths.len();
        let mut starts = Vec::with_capacity(n);
        let mut before = Vec::with_capacity(n);
        let (mut at, mut turned) = (0, 0.0);
        for u in 0..n {
            if u > 0 {
                turned += shape.exterior[u];
            }
            starts.push(at);
            before.push(turned);
            at += shape.lengths[u];
            turned += shape.turning[u];
        }
        let mut profile = Profile {
            shape,
            starts,
            before,
            total: at,
            full: turned + shape.exterior[0],
            nodes: Vec::new(),
            at_nodes: None,
        };
        match shape.nodes {
            Some(nodes) if nodes.len() as i64 == profile.total && nodes.len() >= 3 => {
                let m = nodes.len();
                let chord = |i: usize| {
                    let (a, b) = (nodes[i % m], nodes[(i + 1) % m]);
                    [b[0] - a[0], b[1] - a[1]]
                };
                let mut at_nodes = vec![0.0; m + 1];
                for x in 1..=m {
                    let (d, e) = (chord(x - 1), chord(x));
                    let turn = (d[0] * e[1] - d[1] * e[0]).atan2(d[0] * e[0] + d[1] * e[1]);
                    at_nodes[x] = at_nodes[x - 1] + turn;
                }
                profile.full = at_nodes[m];
                profile.nodes = nodes.to_vec();
                profile.at_nodes = Some(at_nodes);
            }
            _ => profile.nodes = profile.rebuilt_nodes(),
        }
        profile
    }

    /// Turning up to loop position `x` (any real; a vertex's turn counts once `x` reaches it).
    fn turn_at(&self, x: f64) -> f64 {
        let total = self.total as f64;
        let laps = (x / total).floor();
        let r = x - laps * total;
        if let Some(at) = &self.at_nodes {
            let i = (r.floor() as usize).min(at.len() - 2);
            let f = r - i as f64;
            return laps * self.full + at[i] + f * (at[i + 1] - at[i]);
        }
        let u = self.starts.partition_point(|&s| (s as f64) <= r).max(1) - 1;
        let into = r - self.starts[u] as f64;
        laps * self.full
            + self.before[u]
            + self.shape.turning[u] * into / self.shape.lengths[u] as f64
    }

    /// The turning at node `x` itself (between the chords on either side of it).
    fn turn_of_node(&self, x: i64) -> f64 {
        match &self.at_nodes {
            Some(at) => {
                let i = x.rem_euclid(self.total) as usize;
                let i = if i == 0 { at.len() - 1 } else { i };
                at[i] - at[i - 1]
            }
            None => self.turn_at(x as f64 + 0.5) - self.turn_at(x as f64 - 0.5),
        }
    }

    /// The cheap measure of a division (module docs) and its balance (tie-breaker: how far
    /// the loop's vertices sit from the middles of their sides).
    fn cost(&self, p: &[i64; 4]) -> (f64, f64) {
        use super::quality::{corner_angle_function, turn_angle_function};
        use std::f64::consts::{FRAC_PI_2, PI};
        let total = self.total;
        let end = |k: usize| if k == 4 { p[0] + total } else { p[k] };
        let len = |k: usize| (end(k + 1) - end(k)) as f64;
        let mut cost = 0.0;
        for (k, &corner) in p.iter().enumerate() {
            let turn = self.turn_at(end(k + 1) as f64) - self.turn_at(end(k) as f64);
            cost += turn_angle_function(turn, self.full / 4.0);
            // The corner as the patch sees it: the turning over a quarter of the shorter side
            // on either side of the corner node (a vertex there turns the corner too).
            let reach = (len(k).min(len((k + 3) % 4)) / 4.0).max(1.0);
            let x = corner as f64;
            let angle = PI - (self.turn_at(x + reach) - self.turn_at(x - reach));
            cost += corner_angle_function(angle, FRAC_PI_2);
            // The corner cell's own angle: at π (a corner inside a straight stretch) the cell
            // is degenerate, beyond it not convex.
            cost += corner_angle_function(PI - self.turn_of_node(corner), FRAC_PI_2);
        }
        let mut balance = 0.0;
        for (v, &e) in self.shape.exterior.iter().enumerate() {
            let at = self.starts[v];
            // The side holding vertex v (no corner sits on a vertex).
            let k = (0..4)
                .find(|&k| {
                    let (a, b) = (end(k), end(k + 1));
                    (a < at && at < b) || (a < at + total && at + total < b)
                })
                .unwrap_or(0);
            let from = (at - end(k)).rem_euclid(total) as f64;
            let t = from / len(k);
            balance += (t - 0.5).powi(2);
            if e < 0.0 {
                // A reflex vertex pulls the patch inwards: near a corner that folds it.
                cost += -e * (1.0 - 2.0 * t).powi(2) / (4.0 * t * (1.0 - t));
            }
        }
        (cost, balance)
    }

    /// The loop's nodes rebuilt in the plane from lengths and turning (exact for lines and
    /// arcs, up to a rigid motion): node `x` at index `x`.
    fn rebuilt_nodes(&self) -> Vec<[f64; 2]> {
        let s = self.shape;
        let mut out = Vec::with_capacity(self.total as usize + 1);
        let (mut x, mut y, mut heading) = (0.0f64, 0.0f64, 0.0f64);
        out.push([x, y]);
        // Without every length, one unit per interval.
        let measured = s.arc_lengths.iter().all(|&l| l > 0.0);
        for u in 0..s.lengths.len() {
            if u > 0 {
                heading += s.exterior[u];
            }
            let steps = s.lengths[u] as f64;
            let delta = s.turning[u] / steps;
            let spacing = if measured {
                s.arc_lengths[u] / steps
            } else {
                1.0
            };
            // The chord of an arc of turn δ is its length times sin(δ/2) / (δ/2).
            let chord = if delta.abs() > 1e-12 {
                spacing * (delta / 2.0).sin() / (delta / 2.0)
            } else {
                spacing
            };
            for _ in 0..s.lengths[u] {
                let mid = heading + delta / 2.0;
                x += chord * mid.cos();
                y += chord * mid.sin();
                heading += delta;
                out.push([x, y]);
            }
        }
        out.pop(); // back at node 0
        out
    }
}

/// The worst cell of the Coons patch (transfinite interpolation) that the four corners at loop
/// positions `p` make of the boundary nodes, as the smallest sine of a cell angle over all cell
/// corners but the patch's four (boundary angles, which the cheap measure scores): negative for
/// a folded or non-convex cell. The patch is gmsh's, built by [`tfi`](super::tfi), which the
/// `.geo` export's fold check (`solution::folds::fold_warnings`) uses too. `p` must divide the loop
/// into sides a, b, a, b (`total` = 2(a + b)), nodes counter-clockwise; otherwise the patch is
/// as bad as can be (-1).
#[cfg(test)]
pub(crate) fn coons_worst_cell(nodes: &[[f64; 2]], total: i64, p: &[i64; 4]) -> f64 {
    coons_worst_cell_until(nodes, total, p, f64::NEG_INFINITY)
}

/// [`coons_worst_cell`], or any cell's sine at most `enough` when the worst is there or below
/// ([`super::tfi::worst_interior_corner_until`]).
fn coons_worst_cell_until(nodes: &[[f64; 2]], total: i64, p: &[i64; 4], enough: f64) -> f64 {
    let nodes = nodes.get(..total.max(0) as usize).unwrap_or(nodes);
    super::tfi::worst_interior_corner_until(nodes, *p, enough).map_or(-1.0, |(sine, _)| sine)
}

/// Whether four corners fit on interior nodes of the uses of a loop of `lengths` intervals,
/// each use holding `shares[u]` of them (strictly inside it), so that the sides are a, b, a, b.
/// Positions are loop nodes counted from the start of the first use: corner 0 at `c`, 1 at
/// `c + a`, 2 at `c + N/2`, 3 at `c + N/2 + a` with `0 < a < N/2`. For each `c` the choices of
/// `a` form one open range, so the test is linear in the first corner's use.
pub fn corners_fit(lengths: &[i64], shares: &[usize]) -> bool {
    if lengths.len() != shares.len() || lengths.iter().any(|&n| n < 1) {
        return false;
    }
    let total: i64 = lengths.iter().sum();
    if total % 2 != 0 || shares.iter().sum::<usize>() != 4 {
        return false;
    }
    // The open node range of the use each corner belongs to.
    let mut ranges: Vec<(i64, i64)> = Vec::with_capacity(4);
    let mut start = 0;
    for (&n, &k) in lengths.iter().zip(shares) {
        ranges.extend(std::iter::repeat_n((start, start + n), k));
        start += n;
    }
    let half = total / 2;
    let (r0, r1, r2, r3) = (ranges[0], ranges[1], ranges[2], ranges[3]);
    (r0.0 + 1..r0.1).any(|c| {
        let opposite = c + half;
        if !(r2.0 < opposite && opposite < r2.1) {
            return false;
        }
        // a > lo and a < hi, both strict.
        let lo = 0.max(r1.0 - c).max(r3.0 - opposite);
        let hi = half.min(r1.1 - c).min(r3.1 - opposite);
        hi - lo >= 2
    })
}

/// The pieces of each use, in walking order, for corners at loop positions `corners`.
pub fn piece_lengths(lengths: &[i64], corners: &[i64; 4]) -> Vec<Vec<i64>> {
    let mut out = Vec::with_capacity(lengths.len());
    let mut start = 0;
    for &len in lengths {
        let mut cuts: Vec<i64> = corners
            .iter()
            .filter(|&&p| start < p && p < start + len)
            .map(|&p| p - start)
            .collect();
        cuts.sort_unstable();
        let mut prev = 0;
        let mut pieces = Vec::with_capacity(cuts.len() + 1);
        for c in cuts {
            pieces.push(c - prev);
            prev = c;
        }
        pieces.push(len - prev);
        out.push(pieces);
        start += len;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn shape<'a>(
        lengths: &'a [i64],
        corners_per_use: &'a [usize],
        turning: &'a [f64],
        exterior: &'a [f64],
        arc_lengths: &'a [f64],
    ) -> LoopShape<'a> {
        LoopShape {
            lengths,
            corners_per_use,
            turning,
            exterior,
            arc_lengths,
            nodes: None,
        }
    }

    fn sides(at: &[i64; 4], total: i64) -> [i64; 4] {
        [
            at[1] - at[0],
            at[2] - at[1],
            at[3] - at[2],
            total - (at[3] - at[0]),
        ]
    }

    #[test]
    fn a_one_circle_disk_gets_four_corners_and_five_pieces() {
        let p = plan(&[2.0 * PI]).expect("plan");
        assert_eq!(p.corners_per_use, vec![4]);
        assert_eq!(p.pieces_of(0), 5);
        // The circle's own vertex joins pieces 4 and 0 inside one side.
        assert_eq!(
            p.sides,
            [
                vec![(0, 1)],
                vec![(0, 2)],
                vec![(0, 3)],
                vec![(0, 4), (0, 0)]
            ]
        );
        let [(a, b), (c, d)] = p.equal_sums();
        assert_eq!((a, b), (&[(0, 1)][..], &[(0, 3)][..]));
        assert_eq!((c, d), (&[(0, 2)][..], &[(0, 4), (0, 0)][..]));
    }

    #[test]
    fn two_equal_arcs_get_two_corners_each_and_no_corner_at_their_vertices() {
        // The union of two circles: two arcs of equal turning meeting at two reflex vertices.
        let t = 264f64.to_radians();
        let p = plan(&[t, t]).expect("plan");
        assert_eq!(p.corners_per_use, vec![2, 2]);
        assert_eq!(
            p.sides,
            [
                vec![(0, 1)],
                vec![(0, 2), (1, 0)],
                vec![(1, 1)],
                vec![(1, 2), (0, 0)]
            ]
        );
    }

    #[test]
    fn the_disk_is_placed_a_quarter_apart_around_its_vertex_and_odd_totals_do_not_divide() {
        let p = plan(&[2.0 * PI]).expect("plan");
        let r = 3.0;
        let circle = [2.0 * PI * r];
        let at = place(&shape(
            &[38],
            &p.corners_per_use,
            &[2.0 * PI],
            &[0.0],
            &circle,
        ))
        .expect("placed");
        // 9, 10, 9, 10, and the circle's vertex (node 0) in the middle of the last side.
        assert_eq!(sides(&at, 38), [9, 10, 9, 10]);
        assert_eq!(at, [5, 14, 24, 33]);
        assert_eq!(piece_lengths(&[38], &at)[0].iter().sum::<i64>(), 38);
        assert!(place(&shape(
            &[37],
            &p.corners_per_use,
            &[2.0 * PI],
            &[0.0],
            &circle
        ))
        .is_none());
    }

    /// The union of two circles of radius 3, centres 4 apart (`examples/circle-union.mesh`).
    fn union_arcs() -> ([f64; 2], [f64; 2], [f64; 2]) {
        let half = (2.0f64).atan2(5f64.sqrt()); // half the angle between the radii at a vertex
        let sweep = PI + 2.0 * half;
        let reflex = -(PI - 2.0 * (PI / 2.0 - half));
        ([sweep, sweep], [reflex, reflex], [3.0 * sweep, 3.0 * sweep])
    }

    /// A disk of 31,416 intervals has 123 million exact divisions: they are scored on a stride
    /// and no patch beyond the budget is built, and the corners still divide the loop exactly,
    /// about a quarter apart.
    #[test]
    fn a_fine_disk_is_still_divided_exactly() {
        let p = plan(&[2.0 * PI]).expect("plan");
        let total = 31_416;
        let at = place(&shape(
            &[total],
            &p.corners_per_use,
            &[2.0 * PI],
            &[0.0],
            &[2.0 * PI],
        ))
        .expect("placed");
        assert!(corners_fit(&[total], &p.corners_per_use));
        let half = total / 2;
        assert_eq!(at[2] - at[0], half, "{at:?}");
        assert_eq!(at[3] - at[1], half, "{at:?}");
        assert!(0 < at[0] && at[3] < total, "{at:?}");
        for k in 0..3 {
            let side = at[k + 1] - at[k];
            assert!((side - total / 4).abs() <= 8, "{at:?}");
        }
    }

    #[test]
    fn union_corners_keep_away_from_the_reflex_vertices() {
        let (turning, exterior, arcs) = union_arcs();
        let total = turning.iter().sum::<f64>() + exterior.iter().sum::<f64>();
        assert!((total - 2.0 * PI).abs() < 1e-9, "{total}");
        let at = place(&shape(&[35, 35], &[2, 2], &turning, &exterior, &arcs)).expect("placed");
        // Each reflex vertex in the middle of its side: the side from corner 1 to corner 2
        // holds node 35 (vertex `lower`), the last side node 70 (vertex `upper`).
        let s = sides(&at, 70);
        assert_eq!((s[0], s[1]), (s[2], s[3]));
        assert!((35 - at[1] - at[0]).abs() <= 1, "{at:?}");
        assert!(at[0] >= 7 && 35 - at[1] >= 7, "{at:?}");
        // Right next to a reflex vertex the patch folds; the cheap measure alone would tie.
        let nodes = Profile::new(&shape(&[35, 35], &[2, 2], &turning, &exterior, &arcs)).nodes;
        assert!(coons_worst_cell(&nodes, 70, &at) >= SAFE_PATCH);
        assert!(coons_worst_cell(&nodes, 70, &[1, 13, 36, 48]) < 0.0);
    }

    #[test]
    fn a_concave_curve_holds_no_corner() {
        // A crescent: a convex arc of 264° and a concave one of -96° meeting at two tips. By
        // |turning| the concave arc would get one corner, whose cell could not be convex.
        let p = plan(&[263.6f64.to_radians(), -96.4f64.to_radians()]).expect("plan");
        assert_eq!(p.corners_per_use, vec![4, 0]);
        // The concave arc lies inside the last side, between the two pieces at the tips.
        assert_eq!(p.sides[3], vec![(0, 4), (1, 0), (0, 0)]);
    }

    #[test]
    fn on_a_closed_polyline_corners_sit_next_to_its_bends() {
        // A regular octagon as one closed polyline of 46 intervals: its bends (45° each) fall
        // between nodes, and a corner inside a straight stretch makes a degenerate cell.
        let (r, total) = (3.0f64, 46usize);
        let bend = |k: usize| {
            let a = -PI / 8.0 + k as f64 * PI / 4.0;
            [r * a.cos(), r * a.sin()]
        };
        let side = 2.0 * r * (PI / 8.0).sin();
        let nodes: Vec<[f64; 2]> = (0..total)
            .map(|x| {
                // Node 0 (the polyline's vertex) in the middle of a segment, as in the test
                // `gmsh_maps_surfaces_whose_corners_sit_on_shared_curves`.
                let along = x as f64 * 8.0 * side / total as f64 + side / 2.0;
                let k = (along / side).floor() as usize;
                let f = along / side - k as f64;
                let (a, b) = (bend(k % 8), bend((k + 1) % 8));
                [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
            })
            .collect();
        let perimeter = [8.0 * side];
        let loop_shape = LoopShape {
            nodes: Some(&nodes),
            ..shape(&[46], &[4], &[2.0 * PI], &[0.0], &perimeter)
        };
        let at = place(&loop_shape).expect("placed");
        let profile = Profile::new(&loop_shape);
        for corner in at {
            let turn = profile.turn_of_node(corner);
            assert!(turn > 0.1, "corner at node {corner} of {at:?} turns {turn}");
        }
        assert!(coons_worst_cell(&profile.nodes, 46, &at) >= SAFE_PATCH);
    }

    #[test]
    fn corners_follow_the_turning() {
        // Three quarter-turns on the first use, one on the second.
        let p = plan(&[1.5 * PI, 0.5 * PI]).expect("plan");
        assert_eq!(p.corners_per_use, vec![3, 1]);
        assert!(plan(&[]).is_none());
        assert!(plan(&[0.0]).is_none());
    }
}
