//! Submap vertex types and logical directions (the generalisation of mapping behind the
//! paper's heat sink, Figure 8).
//!
//! In: every loop of a surface (outer first, then holes) as interior angles, the turning along
//! each use and each loop's first tangent; pinned positions of the outer loop. Out: a
//! [`SubmapTyping`]: per vertex a [`VertexType`], per use a logical [`Direction`], and the two
//! equal-sum pairs interval assembly turns into rows.
//!
//! - Types from angles: end (90°), side (180°), corner (270°), reversal (360°), the nearest one;
//!   a pinned vertex (`corners`) is an end.
//! - Each loop's rule: Σ (ends − corners − 2·reversals) is 4 for the outer loop and −4 for each
//!   hole. When the nearest types break it, types move one step at a time (end ↔ side ↔ corner ↔
//!   reversal) at the least total cost `|angle − ideal angle|`, in degrees. Each vertex's cost is
//!   convex in its type, so taking the cheapest step until the rule holds is optimal.
//! - Directions: the outer loop's first use is +i; each vertex turns the direction a quarter
//!   left per end, none per side, a quarter right per corner and a half per reversal. A hole's
//!   first use gets the axis nearest its tangent measured from the outer loop's first tangent.
//! - Constraints: the uses running +i sum to the uses running −i, and +j to −j.
//! - Simplicity: the outer loop's logical polygon, each use as long as its interval goal in its
//!   direction, must not touch itself; where it does (a notch whose goals make it deeper than
//!   its arms), meshc warns (W0403) naming the vertices, because the equal sums then force
//!   intervals far from their goals or a folded mesh.

use std::f64::consts::PI;

/// How a vertex takes part in the logical rectangle structure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum VertexType {
    /// About 90°: the logical boundary turns left.
    End,
    /// About 180°: straight on.
    Side,
    /// About 270°: turns right.
    Corner,
    /// About 360°: turns back.
    Reversal,
}

impl VertexType {
    const ALL: [VertexType; 4] = [
        VertexType::End,
        VertexType::Side,
        VertexType::Corner,
        VertexType::Reversal,
    ];

    /// The ideal interior angle, degrees.
    pub fn ideal_degrees(self) -> f64 {
        90.0 * f64::from(self.index() + 1)
    }

    fn index(self) -> u8 {
        match self {
            VertexType::End => 0,
            VertexType::Side => 1,
            VertexType::Corner => 2,
            VertexType::Reversal => 3,
        }
    }

    /// The term in ends − corners − 2·reversals, which is also the left turn in quarters.
    pub fn quarter_turns(self) -> i32 {
        1 - i32::from(self.index())
    }

    pub fn as_str(self) -> &'static str {
        match self {
            VertexType::End => "end",
            VertexType::Side => "side",
            VertexType::Corner => "corner",
            VertexType::Reversal => "reversal",
        }
    }

    /// The nearest type to an interior angle in degrees.
    pub fn nearest(degrees: f64) -> VertexType {
        let k = ((degrees / 90.0).round() as i64 - 1).clamp(0, 3);
        VertexType::ALL[k as usize]
    }
}

/// A logical direction: +i, +j, −i, −j (quarter turns from +i).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Direction {
    PlusI,
    PlusJ,
    MinusI,
    MinusJ,
}

impl Direction {
    pub fn from_quarters(q: i32) -> Direction {
        match q.rem_euclid(4) {
            0 => Direction::PlusI,
            1 => Direction::PlusJ,
            2 => Direction::MinusI,
            _ => Direction::MinusJ,
        }
    }

    pub fn quarters(self) -> i32 {
        match self {
            Direction::PlusI => 0,
            Direction::PlusJ => 1,
            Direction::MinusI => 2,
            Direction::MinusJ => 3,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Direction::PlusI => "+i",
            Direction::PlusJ => "+j",
            Direction::MinusI => "-i",
            Direction::MinusJ => "-j",
        }
    }

    /// The unit step in the logical plane.
    fn step(self) -> (i64, i64) {
        match self {
            Direction::PlusI => (1, 0),
            Direction::PlusJ => (0, 1),
            Direction::MinusI => (-1, 0),
            Direction::MinusJ => (0, -1),
        }
    }
}

/// One loop as submapping sees it.
#[derive(Debug, Clone)]
pub struct SubmapLoop {
    /// Interior angle at each use's start vertex, radians.
    pub angles: Vec<f64>,
    /// Turning along each use, radians.
    pub turning: Vec<f64>,
    /// Angle of the loop's first tangent from the outer loop's first tangent, radians (0 for
    /// the outer loop).
    pub start_angle: f64,
    /// Interval goal of each use (its length in the logical plane for the simplicity check).
    pub goals: Vec<f64>,
    pub hole: bool,
}

/// A use of a curve by a loop: (loop index, 0 = outer; position in the loop).
pub type UseRef = (usize, usize);

/// Types and directions of every loop of a surface.
#[derive(Debug, Clone, PartialEq)]
pub struct SubmapTyping {
    /// Per loop (outer first), per vertex.
    pub vertex_types: Vec<Vec<VertexType>>,
    /// Per loop, per use.
    pub directions: Vec<Vec<Direction>>,
    /// Σ |angle − ideal| over every vertex, degrees.
    pub cost: f64,
    /// Vertices whose type is not the nearest one (repaired to make a loop's rule hold).
    pub repaired: Vec<UseRef>,
}

impl SubmapTyping {
    /// The equal-sum pairs: (uses running +i, uses running −i) and (+j, −j).
    pub fn equal_sums(&self) -> Vec<(Vec<UseRef>, Vec<UseRef>)> {
        let with = |d: Direction| -> Vec<UseRef> {
            let mut out = Vec::new();
            for (l, dirs) in self.directions.iter().enumerate() {
                for (i, &x) in dirs.iter().enumerate() {
                    if x == d {
                        out.push((l, i));
                    }
                }
            }
            out
        };
        vec![
            (with(Direction::PlusI), with(Direction::MinusI)),
            (with(Direction::PlusJ), with(Direction::MinusJ)),
        ]
    }
}

/// Why a loop cannot be typed at all.
#[derive(Debug, Clone, PartialEq)]
pub enum SubmapError {
    /// Even moving every vertex to its extreme type cannot reach the loop's rule.
    RuleUnreachable {
        loop_index: usize,
        sum: i32,
        needed: i32,
    },
}

/// The rule sum of a loop.
pub fn rule_sum(types: &[VertexType]) -> i32 {
    types.iter().map(|t| t.quarter_turns()).sum()
}

/// Type every vertex (pins, outer loop positions, are ends), repair each loop's rule at least
/// cost, and give every use a direction.
pub fn type_loops(loops: &[SubmapLoop], pins: &[usize]) -> Result<SubmapTyping, SubmapError> {
    let mut vertex_types = Vec::with_capacity(loops.len());
    let mut repaired = Vec::new();
    let mut cost = 0.0;
    for (l, lp) in loops.iter().enumerate() {
        let degrees: Vec<f64> = lp.angles.iter().map(|a| a.to_degrees()).collect();
        let fixed = |i: usize| l == 0 && pins.contains(&i);
        let mut types: Vec<VertexType> = degrees
            .iter()
            .enumerate()
            .map(|(i, &d)| {
                if fixed(i) {
                    VertexType::End
                } else {
                    VertexType::nearest(d)
                }
            })
            .collect();
        let nearest = types.clone();
        let needed = if lp.hole { -4 } else { 4 };
        let mut sum = rule_sum(&types);
        while sum != needed {
            // More ends needed: move a type down (towards end); fewer: up.
            let down = sum < needed;
            let step_cost = |i: usize, t: VertexType| -> Option<f64> {
                let k = t.index();
                let next = if down {
                    k.checked_sub(1)?
                } else if k < 3 {
                    k + 1
                } else {
                    return None;
                };
                let to = VertexType::ALL[usize::from(next)];
                Some(
                    (degrees[i] - to.ideal_degrees()).abs()
                        - (degrees[i] - t.ideal_degrees()).abs(),
                )
            };
            let best = (0..types.len())
                .filter(|&i| !fixed(i))
                .filter_map(|i| step_cost(i, types[i]).map(|c| (i, c)))
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
            let Some((i, _)) = best else {
                return Err(SubmapError::RuleUnreachable {
                    loop_index: l,
                    sum: rule_sum(&nearest),
                    needed,
                });
            };
            let k = types[i].index();
            types[i] = VertexType::ALL[usize::from(if down { k - 1 } else { k + 1 })];
            sum = rule_sum(&types);
        }
        for (i, (&t, &n)) in types.iter().zip(&nearest).enumerate() {
            if t != n && !fixed(i) {
                repaired.push((l, i));
            }
            cost += (degrees[i] - t.ideal_degrees()).abs();
        }
        vertex_types.push(types);
    }
    let directions = loops
        .iter()
        .zip(&vertex_types)
        .map(|(lp, types)| {
            let mut q = (lp.start_angle / (PI / 2.0)).round() as i32;
            let mut dirs = Vec::with_capacity(types.len());
            for (i, t) in types.iter().enumerate() {
                if i > 0 {
                    q += t.quarter_turns();
                }
                dirs.push(Direction::from_quarters(q));
                // Turning along a curve counts too (a quarter arc between two sides).
                q += (lp.turning[i] / (PI / 2.0)).round() as i32;
            }
            dirs
        })
        .collect();
    Ok(SubmapTyping {
        vertex_types,
        directions,
        cost,
        repaired,
    })
}

/// Positions of the outer loop where the logical polygon (each use as long as its goal, in its
/// direction) touches or crosses an earlier part of itself: the start vertex of the use that
/// runs into a visited point. Empty when the polygon is simple.
pub fn self_touching_vertices(directions: &[Direction], goals: &[f64]) -> Vec<usize> {
    // Walk in unit steps of a common scale; goals are rounded to whole steps.
    let mut visited = std::collections::BTreeMap::new();
    let (mut x, mut y) = (0i64, 0i64);
    visited.insert((0, 0), usize::MAX);
    let mut out = Vec::new();
    let n = directions.len();
    for (i, (&d, &g)) in directions.iter().zip(goals).enumerate() {
        let steps = g.round().max(1.0) as i64;
        let (dx, dy) = d.step();
        for s in 1..=steps {
            x += dx;
            y += dy;
            let closing = i + 1 == n && s == steps;
            if closing {
                continue;
            }
            if visited.insert((x, y), i).is_some() && !out.contains(&i) {
                out.push(i);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lp(degrees: &[f64], hole: bool) -> SubmapLoop {
        SubmapLoop {
            angles: degrees.iter().map(|d| d.to_radians()).collect(),
            turning: vec![0.0; degrees.len()],
            start_angle: 0.0,
            goals: vec![1.0; degrees.len()],
            hole,
        }
    }

    #[test]
    fn nearest_types_and_rule_of_an_l() {
        let t = type_loops(&[lp(&[90.0, 90.0, 90.0, 270.0, 90.0, 90.0], false)], &[]).unwrap();
        use VertexType::*;
        assert_eq!(t.vertex_types[0], vec![End, End, End, Corner, End, End]);
        assert_eq!(rule_sum(&t.vertex_types[0]), 4);
        assert!(t.repaired.is_empty());
        use Direction::*;
        assert_eq!(
            t.directions[0],
            vec![PlusI, PlusJ, MinusI, PlusJ, MinusI, MinusJ]
        );
    }

    #[test]
    fn a_regular_hexagon_is_repaired_at_least_cost() {
        // Every vertex is 120°: nearest type end gives 6; two must become sides (cost 60 - 30
        // more each), and the first two in loop order are taken on ties.
        let t = type_loops(&[lp(&[120.0; 6], false)], &[]).unwrap();
        assert_eq!(rule_sum(&t.vertex_types[0]), 4);
        assert_eq!(t.repaired.len(), 2);
        assert!((t.cost - (4.0 * 30.0 + 2.0 * 60.0)).abs() < 1e-9);
    }

    #[test]
    fn a_pinned_vertex_stays_an_end() {
        // A 180° vertex pinned as a corner: another vertex gives up its end.
        let t = type_loops(&[lp(&[90.0, 90.0, 180.0, 90.0, 90.0], false)], &[2]).unwrap();
        assert_eq!(t.vertex_types[0][2], VertexType::End);
        assert_eq!(rule_sum(&t.vertex_types[0]), 4);
    }

    #[test]
    fn a_square_hole_sums_to_minus_four() {
        let t = type_loops(&[lp(&[90.0; 4], false), lp(&[270.0; 4], true)], &[]).unwrap();
        assert_eq!(rule_sum(&t.vertex_types[1]), -4);
        let pairs = t.equal_sums();
        assert_eq!(pairs[0].0.len(), 2);
        assert_eq!(pairs[0].1.len(), 2);
    }

    #[test]
    fn a_u_whose_notch_is_deeper_than_its_arms_touches_itself() {
        // Outer walk of a U: bottom 3, right arm up 2, in 1, notch down 3 (deeper than the arm),
        // in 1, left arm up 2... with nearest types the logical walk crosses the bottom.
        use Direction::*;
        let dirs = [PlusI, PlusJ, MinusI, MinusJ, MinusI, PlusJ, MinusI, MinusJ];
        let shallow = [3.0, 2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0];
        assert!(self_touching_vertices(&dirs, &shallow).is_empty());
        let deep = [3.0, 2.0, 1.0, 3.0, 1.0, 3.0, 1.0, 2.0];
        assert_eq!(self_touching_vertices(&dirs, &deep), vec![3, 5]);
    }
}
