//! Corners by angle alone: the method the paper replaced, kept as a baseline.
//!
//! In: a [`LoopView`], [`Pins`], how many corners, and a key on the interior angle. Out: the
//! pinned positions plus the unpinned ones with the smallest key, ties broken in loop order,
//! sorted. `--corners smallest-angle` uses the angle itself; the provisional triangle choice uses
//! the distance from 60°. Keys are compared to 1e-9 (rounding noise in computed angles is a tie).

use super::view::{LoopView, Pins};

/// `k` corners: all pins, then the smallest keys (first in loop order among equals).
pub fn pick_by(
    view: &LoopView,
    pins: &Pins,
    k: usize,
    key: impl Fn(f64) -> f64,
) -> Option<Vec<usize>> {
    if view.len() < k || pins.len() > k {
        return None;
    }
    let mut rest: Vec<(i64, usize)> = (0..view.len())
        .filter(|&p| !pins.contains(p))
        .map(|p| ((key(view.uses[p].angle) * 1e9).round() as i64, p))
        .collect();
    rest.sort_unstable();
    let mut chosen: Vec<usize> = pins.positions().to_vec();
    chosen.extend(rest.iter().take(k - pins.len()).map(|&(_, p)| p));
    chosen.sort_unstable();
    Some(chosen)
}

/// The four smallest interior angles.
pub fn pick(view: &LoopView, pins: &Pins) -> Option<[usize; 4]> {
    let chosen = pick_by(view, pins, 4, |angle| angle)?;
    chosen.try_into().ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::corners::view::Count;

    #[test]
    fn takes_the_smallest_angles_and_breaks_ties_in_loop_order() {
        // A regular hexagon: all angles equal, so loop order decides.
        let pts: Vec<[f64; 2]> = (0..6)
            .map(|k| {
                let t = f64::from(k) * std::f64::consts::PI / 3.0;
                [t.cos(), t.sin()]
            })
            .collect();
        let v = LoopView::polygon(&pts, &[Count::soft(1.0)]);
        assert_eq!(pick(&v, &Pins::none(6)), Some([0, 1, 2, 3]));
        assert_eq!(pick(&v, &Pins::new(6, &[5])), Some([0, 1, 2, 5]));
    }

    #[test]
    fn prefers_sharper_vertices() {
        // A right trapezoid: angles 90, 90, ~63 and ~117 degrees, plus a flat vertex.
        let pts = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.5, 1.0], [0.0, 1.0]];
        let v = LoopView::polygon(&pts, &[Count::soft(1.0)]);
        assert_eq!(pick(&v, &Pins::none(5)), Some([0, 2, 3, 4]));
    }
}
