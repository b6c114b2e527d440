//! Corners on mesh nodes, before assignment: the piece system of a loop whose vertices cannot
//! hold the four map corners (a disk bounded by one circle; a union of circles whose vertices
//! are all reflex).
//!
//! In: the turning along each use of the loop. Out: a [`PiecePlan`]: how many corners each use
//! holds, its pieces (a use holding k corners splits into k + 1 pieces of at least one interval
//! each; the loop's vertices stay piece boundaries but are not corners), and the map rule on the
//! pieces (the two pairs of opposite sides, as piece lists, with equal sums).
//!
//! Corners are spread by turning: the tangent turns 2π around the loop and a corner is due every
//! quarter turn, so each use gets its share of the four corners by largest remainder of
//! `4 · |turning| / Σ|turning|` (ties in loop order).
//!
//! After assignment, [`place`] chooses among the exact divisions of the loop (sides a, b, a, b
//! with every corner strictly inside its use) the one whose sides turn closest to a quarter of
//! the loop's turning each; [`piece_lengths`] turns those node positions into pieces.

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
/// `None` for an empty loop or one that does not turn.
pub fn plan(turning: &[f64]) -> Option<PiecePlan> {
    let total: f64 = turning.iter().map(|t| t.abs()).sum();
    if turning.is_empty() || total <= 0.0 {
        return None;
    }
    let shares: Vec<f64> = turning.iter().map(|t| 4.0 * t.abs() / total).collect();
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

/// Corner positions on the loop's nodes (counted from the start of use 0), or `None` when no
/// exact division exists. `lengths`: intervals per use; `turning`: turning along each use;
/// `exterior`: the exterior turn at each use's start vertex (π − interior angle). The turning
/// inside a use is taken as growing evenly with its nodes. Ties go to the first division found.
pub fn place(
    lengths: &[i64],
    corners_per_use: &[usize],
    turning: &[f64],
    exterior: &[f64],
) -> Option<[i64; 4]> {
    let n = lengths.len();
    if n == 0 || corners_per_use.len() != n || turning.len() != n || exterior.len() != n {
        return None;
    }
    if lengths.iter().any(|&l| l < 1) || corners_per_use.iter().sum::<usize>() != 4 {
        return None;
    }
    let total: i64 = lengths.iter().sum();
    if total % 2 != 0 {
        return None;
    }
    let mut starts = Vec::with_capacity(n);
    let mut ranges: Vec<(usize, i64, i64)> = Vec::new();
    let mut at = 0;
    for u in 0..n {
        starts.push(at);
        for _ in 0..corners_per_use[u] {
            ranges.push((u, at, at + lengths[u]));
        }
        at += lengths[u];
    }
    let full: f64 = turning.iter().chain(exterior).sum();
    // Turning from just after vertex 0 up to node p of use u.
    let turn_at = |u: usize, p: i64| -> f64 {
        let before: f64 = (0..u).map(|v| turning[v] + exterior[(v + 1) % n]).sum();
        before + turning[u] * (p - starts[u]) as f64 / lengths[u] as f64
    };
    let half = total / 2;
    let mut best: Option<(f64, [i64; 4])> = None;
    for c in ranges[0].1 + 1..ranges[0].2 {
        for a in 1..half {
            let p = [c, c + a, c + half, c + half + a];
            if !(0..4).all(|k| ranges[k].1 < p[k] && p[k] < ranges[k].2) {
                continue;
            }
            let t: Vec<f64> = (0..4).map(|k| turn_at(ranges[k].0, p[k])).collect();
            let sides = [t[1] - t[0], t[2] - t[1], t[3] - t[2], full - (t[3] - t[0])];
            let cost: f64 = sides.iter().map(|s| (s - full / 4.0).powi(2)).sum();
            if best.as_ref().is_none_or(|(b, _)| cost < *b - 1e-12) {
                best = Some((cost, p));
            }
        }
    }
    best.map(|(_, p)| p)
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
    fn the_disk_is_placed_a_quarter_apart_and_odd_totals_do_not_divide() {
        let p = plan(&[2.0 * PI]).expect("plan");
        let at = place(&[38], &p.corners_per_use, &[2.0 * PI], &[0.0]).expect("placed");
        let sides = [
            at[1] - at[0],
            at[2] - at[1],
            at[3] - at[2],
            38 - (at[3] - at[0]),
        ];
        assert_eq!(sides[0], sides[2]);
        assert_eq!(sides[1], sides[3]);
        assert!(sides.iter().all(|&s| (s - 9).abs() <= 1), "{sides:?}");
        assert_eq!(piece_lengths(&[38], &at)[0].iter().sum::<i64>(), 38);
        assert!(place(&[37], &p.corners_per_use, &[2.0 * PI], &[0.0]).is_none());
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
