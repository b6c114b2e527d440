//! Theorem 1, stated per volume: does a hex mesh compatible with the surfaces' quads exist?
//!
//! In: the model, its corners and an assignment. Out: one [`Statement`] per volume, in
//! declaration order, which the text report prints and the solve JSON carries as `volumes[]`.
//! Theorem 1 (§3.1 of the paper) holds for a volume when its surfaces close into one shell,
//! every surface is a topological disk (a hexable volume's holes are cut) and every curve of its
//! surfaces, cuts included, has an even number of intervals. A hexable volume that breaks a
//! shell rule never gets this far (E0210–E0212), and its evenness is a rule of the assignment,
//! so for it the statement always holds; for a plain volume it says which condition fails.
//!
//! The theorem needs the quad mesh to be even in total. Mapped and submapped surfaces with even
//! sides always are (i × j with i, j sums of even curves); a triangle primitive of sides
//! a, b, c has l_a·l_b + l_b·l_c + l_c·l_a quads with l_a = (b + c − a) / 2, which can be odd,
//! and so can a map with corners on mesh nodes (its sides are pieces of curves) or a paved
//! surface (the paver decides). A hexable volume with such surfaces gets the paper's remark as
//! one note: which surfaces are odd, whether the total is then even or odd, and that an odd
//! total is made even by opening a pair of mesh edges that share a node into a quad.

use crate::corners::{Corners, LayoutKind};
use crate::intervals::Assignment;
use crate::model::shell::{self, NotDisk};
use crate::model::{CurveId, Model, SurfaceId, VolumeId};
use crate::solution::{layout_of_surface, surface_sides, SideOut};

/// Odd curves named in a reason before the rest are counted.
const MAX_NAMED: usize = 5;

/// What Theorem 1 says about one volume under an assignment.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Statement {
    pub volume: VolumeId,
    pub hexable: bool,
    pub surfaces: Vec<SurfaceId>,
    /// Cutting curves meshc inserted in its surfaces.
    pub cuts: Vec<CurveId>,
    /// Every surface a disk, every curve even, one closed shell.
    pub theorem1: bool,
    /// Why Theorem 1 does not apply (empty when it does), one condition each.
    pub reasons: Vec<String>,
    /// The §3.1 remark when some surfaces' quad counts are, or can be, odd (hexable volumes
    /// only; at most one).
    pub notes: Vec<String>,
}

/// The sentence for people: what holds, or which conditions fail.
impl Statement {
    pub fn sentence(&self) -> String {
        const HOLDS: &str =
            "every surface a disk, every curve even: a compatible hex mesh exists (Theorem 1)";
        match (self.hexable, self.theorem1) {
            (true, true) => format!("hexable: {HOLDS}"),
            (false, true) => format!("not marked hexable, but {HOLDS}"),
            (h, false) => format!(
                "{}Theorem 1 does not apply: {}",
                if h {
                    "hexable, but "
                } else {
                    "not marked hexable, and "
                },
                self.reasons.join("; ")
            ),
        }
    }
}

fn names(model: &Model, curves: &[CurveId]) -> String {
    let v: Vec<String> = curves
        .iter()
        .map(|&c| format!("`{}`", model.curve(c).name))
        .collect();
    match v.len() {
        0 => String::new(),
        1 => v[0].clone(),
        n => format!("{} and {}", v[..n - 1].join(", "), v[n - 1]),
    }
}

/// The statement for every volume, in declaration order.
pub fn statements(model: &Model, corners: &Corners, assignment: &Assignment) -> Vec<Statement> {
    let layouts = layout_of_surface(model, corners);
    (0..model.volumes.len())
        .map(|v| {
            let volume = &model.volumes[v];
            let shell = shell::analyze(model, VolumeId(v));
            let mut reasons = Vec::new();
            if !shell.open.is_empty() {
                let open: Vec<CurveId> = shell.open.iter().map(|(c, _)| *c).collect();
                reasons.push(format!(
                    "its surfaces do not close: open along {}",
                    names(model, &open)
                ));
            }
            if !shell.crowded.is_empty() {
                let crowded: Vec<CurveId> = shell.crowded.iter().map(|(c, _)| *c).collect();
                reasons.push(format!(
                    "more than two of its surfaces meet along {}",
                    names(model, &crowded)
                ));
            }
            if shell.pieces.len() > 1 {
                reasons.push(format!(
                    "its surfaces form {} separate shells",
                    shell.pieces.len()
                ));
            }
            for nd in &shell.not_disks {
                let s = &model.surface(nd.surface()).name;
                reasons.push(match nd {
                    NotDisk::Holes { count, .. } => format!(
                        "surface `{s}` is not a disk: it has {count} hole{}",
                        if *count == 1 { "" } else { "s" }
                    ),
                    NotDisk::Touches { vertex, .. } => format!(
                        "surface `{s}` is not a disk: its boundary touches itself at `{}`",
                        model.vertex(*vertex).name
                    ),
                });
            }
            let mut curves: Vec<CurveId> = volume
                .surfaces
                .iter()
                .flat_map(|&s| model.surface(s).loops().flat_map(|l| &l.uses))
                .map(|u| u.curve)
                .collect();
            curves.sort();
            curves.dedup();
            let odd: Vec<CurveId> = curves
                .into_iter()
                .filter(|c| assignment.intervals[c.0] % 2 != 0)
                .collect();
            if !odd.is_empty() {
                let shown: Vec<String> = odd
                    .iter()
                    .take(MAX_NAMED)
                    .map(|&c| format!("`{}` ({})", model.curve(c).name, assignment.intervals[c.0]))
                    .collect();
                let more = odd.len().saturating_sub(MAX_NAMED);
                reasons.push(format!(
                    "{} odd: {}{}",
                    if odd.len() == 1 {
                        "one curve is"
                    } else {
                        "curves are"
                    },
                    shown.join(", "),
                    if more > 0 {
                        format!(" and {more} more")
                    } else {
                        String::new()
                    }
                ));
            }
            let hexable = volume.hexable.is_some();
            let notes = if hexable {
                quad_note(model, &layouts, &volume.surfaces, assignment)
                    .into_iter()
                    .collect()
            } else {
                Vec::new()
            };
            Statement {
                volume: VolumeId(v),
                hexable,
                surfaces: volume.surfaces.clone(),
                cuts: shell.cuts,
                theorem1: reasons.is_empty(),
                reasons,
                notes,
            }
        })
        .collect()
}

/// How many quads a surface gets, as far as the assignment decides it.
enum Quads {
    /// Known: a triangle primitive, or a map on mesh-node corners.
    Count(i64),
    /// Even whatever the counts (a map or submap whose sides are sums of even curves).
    Even,
    /// Up to the paver.
    Unknown,
}

fn quads(
    model: &Model,
    s: SurfaceId,
    layout: &crate::corners::Layout,
    assignment: &Assignment,
) -> Quads {
    let surface = model.surface(s);
    let sides = || surface_sides(model, surface, layout, assignment).1;
    let side = |sides: &[SideOut], k: usize| sides.get(k).map_or(0, |s| s.intervals);
    match &layout.kind {
        LayoutKind::Map { .. } | LayoutKind::Submap { .. } => Quads::Even,
        LayoutKind::NodeMap { .. } => {
            let sides = sides();
            Quads::Count(side(&sides, 0) * side(&sides, 1))
        }
        LayoutKind::Triangle { .. } => {
            let sides = sides();
            let [a, b, c] = [0, 1, 2].map(|k| side(&sides, k));
            let (la, lb, lc) = ((b + c - a) / 2, (c + a - b) / 2, (a + b - c) / 2);
            Quads::Count(la * lb + lb * lc + lc * la)
        }
        LayoutKind::Pave => Quads::Unknown,
    }
}

/// The §3.1 remark for a hexable volume some of whose surfaces get (or may get) an odd number
/// of quads: whether the total is even, odd, or up to the paver. `None` when every surface's
/// count is even.
fn quad_note(
    model: &Model,
    layouts: &[Option<&crate::corners::Layout>],
    surfaces: &[SurfaceId],
    assignment: &Assignment,
) -> Option<String> {
    const OPEN: &str = "open a pair of mesh edges that share a node into a quad (§3.1)";
    let mut odd: Vec<(SurfaceId, i64)> = Vec::new();
    let mut paved: Vec<SurfaceId> = Vec::new();
    for &s in surfaces {
        let Some(layout) = layouts.get(s.0).copied().flatten() else {
            continue;
        };
        match quads(model, s, layout, assignment) {
            Quads::Count(n) if n % 2 != 0 => odd.push((s, n)),
            Quads::Count(_) | Quads::Even => {}
            Quads::Unknown => paved.push(s),
        }
    }
    let list = |ids: &mut dyn Iterator<Item = SurfaceId>| {
        let v: Vec<String> = ids
            .map(|s| format!("`{}`", model.surface(s).name))
            .collect();
        match v.len() {
            0 => String::new(),
            1 => v[0].clone(),
            n => format!("{} and {}", v[..n - 1].join(", "), v[n - 1]),
        }
    };
    let odd_text = || {
        let counts: Vec<String> = odd.iter().map(|(_, n)| n.to_string()).collect();
        format!(
            "{} {} an odd number of quads ({})",
            list(&mut odd.iter().map(|(s, _)| *s)),
            if odd.len() == 1 { "gets" } else { "each get" },
            counts.join(", ")
        )
    };
    if !paved.is_empty() {
        let also = if odd.is_empty() {
            String::new()
        } else {
            format!(", and {}", odd_text())
        };
        return Some(format!(
            "{} {} paved, so {} number of quads is the paver's and can be odd{also}; if the volume's total is odd, {OPEN} to make it even",
            list(&mut paved.iter().copied()),
            if paved.len() == 1 { "is" } else { "are" },
            if paved.len() == 1 { "its" } else { "their" },
        ));
    }
    if odd.is_empty() {
        return None;
    }
    Some(if odd.len() % 2 == 0 {
        format!(
            "{}, but the volume's total is even, as Theorem 1 needs",
            odd_text()
        )
    } else {
        format!(
            "{}, so the volume's total is odd: {OPEN} to make it even",
            odd_text()
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn statements_of(text: &str) -> (Model, Vec<Statement>) {
        let source = crate::source::Source::new("test.mesh", text);
        let c = crate::compile(&source, &crate::Options::default(), crate::Stage::Intervals);
        assert!(
            c.diagnostics.iter().all(|d| !d.is_error()),
            "{:#?}",
            c.diagnostics
        );
        let (m, corners, a) = (c.model.unwrap(), c.corners.unwrap(), c.assignment.unwrap());
        let s = statements(&m, &corners, &a);
        (m, s)
    }

    use super::super::tests::example;

    #[test]
    fn the_tunnel_block_holds_with_its_cuts_and_a_note_on_its_paved_ends() {
        let (m, s) = statements_of(&example("box-with-hole"));
        assert_eq!(s.len(), 1);
        let st = &s[0];
        assert!(st.hexable && st.theorem1 && st.reasons.is_empty());
        assert_eq!(st.surfaces.len(), 10);
        let cuts: Vec<&str> = st.cuts.iter().map(|&c| m.curve(c).name.as_str()).collect();
        assert_eq!(cuts, ["left_cut1", "right_cut1"]);
        assert_eq!(st.notes.len(), 1);
        assert!(
            st.notes[0].starts_with("`left` and `right` are paved"),
            "{}",
            st.notes[0]
        );
        assert_eq!(
            st.sentence(),
            "hexable: every surface a disk, every curve even: a compatible hex mesh exists (Theorem 1)"
        );
    }

    #[test]
    fn a_mapped_box_needs_no_note_and_a_plain_odd_box_says_why_not() {
        let text = example("box");
        let (_, s) = statements_of(&text);
        assert!(s[0].theorem1 && s[0].notes.is_empty() && s[0].cuts.is_empty());
        let plain = text
            .replace("default size 0.5", "default size 0.7")
            .replace("volume box hexable", "volume box");
        let (_, s) = statements_of(&plain);
        let st = &s[0];
        assert!(!st.hexable && !st.theorem1);
        assert_eq!(
            st.reasons,
            ["curves are odd: `z00` (3), `z10` (3), `z11` (3), `z01` (3)"]
        );
        assert!(st.notes.is_empty(), "notes are for hexable volumes");
        assert!(st
            .sentence()
            .starts_with("not marked hexable, and Theorem 1 does not apply: curves are odd"));
        // A plain open box: the shell reason, and its curves' parity still checked.
        let open = plain
            .replace("surface top_face    map { loop tx0 ty1 tx1 ty0 }\n", "")
            .replace("surfaces bottom_face top_face", "surfaces bottom_face");
        let (_, s) = statements_of(&open);
        assert_eq!(
            s[0].reasons[0],
            "its surfaces do not close: open along `tx0`, `ty1`, `tx1` and `ty0`"
        );
    }

    #[test]
    fn a_plain_plate_with_a_hole_is_not_a_disk() {
        let text = example("plate-with-hole") + "volume v { surfaces plate }\n";
        let (_, s) = statements_of(&text);
        assert!(!s[0].theorem1);
        assert!(s[0]
            .reasons
            .contains(&"surface `plate` is not a disk: it has 1 hole".to_string()));
    }
}
