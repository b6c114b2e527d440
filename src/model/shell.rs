//! Volumes as shells: is each volume bounded by a closed, consistently oriented shell of disks?
//!
//! In: a resolved [`Model`] (the holes of a hexable volume's surfaces already cut, so a cutting
//! curve appears twice in one surface's outer loop). Out: per volume a [`Shell`] — the curves
//! on fewer or more than two of its surfaces, its connected pieces, the surfaces that face
//! against the rest, the surfaces that are not topological disks, and its cuts — and, from
//! [`check`], the diagnostics: for a hexable volume E0210 (the surfaces do not close), E0211 (a
//! surface faces the other way) and E0212 (a surface is not a disk); for a plain volume W0203
//! and W0204 (the same shell problems, as warnings).
//!
//! The rules are those of Theorem 1 in §3.1 of the paper: a hex mesh compatible with a quad mesh
//! of the surfaces exists when every bounding surface is a disk and every curve is even. The
//! surfaces bound a volume when every curve lies on exactly two of them (a cut lies on both of
//! its sides, which are the same surface), they are connected through their curves, and the two
//! surfaces on each curve walk it once each way (so one side of every surface is inside).
//! Which way a surface faces is its outer loop's direction as written (its normal is the Newell
//! normal of that loop); of two groups of surfaces facing opposite ways, the smaller is named.

use super::{CurveId, Model, SurfaceId, VertexId, Volume, VolumeId};
use crate::codes::Code;
use crate::diagnostic::{Diagnostic, Fix};
use crate::source::Span;
use std::collections::{BTreeMap, VecDeque};

/// One surface's use of a curve: which surface, which way, and where the loop names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Side {
    pub surface: SurfaceId,
    pub reversed: bool,
    pub span: Span,
}

/// A surface that faces against the rest of its shell, and one curve that shows it: `other`
/// walks `curve` the same way as `surface` does.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Flip {
    pub surface: SurfaceId,
    pub curve: CurveId,
    pub here: Span,
    /// `surface` walks `curve` backwards (and so does `other`).
    pub reversed: bool,
    pub other: SurfaceId,
    pub there: Span,
}

/// Why a surface is not a topological disk.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum NotDisk {
    /// It keeps `count` holes (only a hexable volume's surfaces are cut).
    Holes { surface: SurfaceId, count: usize },
    /// Its outer loop comes back to `vertex` (at `again`; first at `first`) without a cut
    /// explaining it: a hole touching the outer loop, or a loop pinched at a vertex.
    Touches {
        surface: SurfaceId,
        vertex: VertexId,
        first: Span,
        again: Span,
    },
}

impl NotDisk {
    pub fn surface(&self) -> SurfaceId {
        match self {
            NotDisk::Holes { surface, .. } | NotDisk::Touches { surface, .. } => *surface,
        }
    }
}

/// What a volume's surfaces make together.
#[derive(Debug, Clone, Default)]
pub struct Shell {
    /// Curves on only one of the volume's surfaces, in curve order.
    pub open: Vec<(CurveId, Side)>,
    /// Curves on three or more of its surfaces, in curve order.
    pub crowded: Vec<(CurveId, Vec<Side>)>,
    /// The surfaces connected through shared curves, each piece in listing order (one piece for
    /// a connected shell).
    pub pieces: Vec<Vec<SurfaceId>>,
    /// Per listed surface (in the volume's order): true when it faces like the larger group of
    /// its piece, i.e. gmsh's `Surface Loop` takes it as it is.
    pub agrees: Vec<bool>,
    /// The surfaces of the smaller group (none when all agree).
    pub flipped: Vec<Flip>,
    /// A curve around which no choice of facing works (the surfaces wind like a Möbius strip).
    pub twisted: Option<(CurveId, Side, Side)>,
    pub not_disks: Vec<NotDisk>,
    /// The cutting curves meshc inserted in the volume's surfaces, in curve order.
    pub cuts: Vec<CurveId>,
}

impl Shell {
    /// Every curve on exactly two surfaces and the surfaces connected.
    pub fn closed(&self) -> bool {
        self.open.is_empty() && self.crowded.is_empty() && self.pieces.len() <= 1
    }

    /// The surfaces on each curve walk it once each way.
    pub fn oriented(&self) -> bool {
        self.flipped.is_empty() && self.twisted.is_none()
    }
}

/// Across a curve on two surfaces: the other surface (its index in the volume's list), whether
/// the two walk the curve the same way (so they face opposite ways), the curve, this side and
/// the other side.
type Neighbour = (usize, bool, CurveId, Side, Side);

/// Analyse one volume's surfaces.
pub fn analyze(model: &Model, volume: VolumeId) -> Shell {
    let surfaces = &model.volumes[volume.0].surfaces;
    let mut shell = Shell::default();
    // Curve → the sides it is on, in listing and loop order.
    let mut sides: BTreeMap<CurveId, Vec<Side>> = BTreeMap::new();
    for &s in surfaces {
        let surface = model.surface(s);
        for u in surface.loops().flat_map(|l| &l.uses) {
            sides.entry(u.curve).or_default().push(Side {
                surface: s,
                reversed: u.reversed,
                span: u.span,
            });
            if model.curve(u.curve).generated && !shell.cuts.contains(&u.curve) {
                shell.cuts.push(u.curve);
            }
        }
        if let Some(d) = not_a_disk(model, s) {
            shell.not_disks.push(d);
        }
    }
    shell.cuts.sort();
    // Listing position of each surface (a search per side would be quadratic on big shells).
    let positions: BTreeMap<SurfaceId, usize> =
        surfaces.iter().enumerate().map(|(i, &s)| (s, i)).collect();
    let index = |s: SurfaceId| positions[&s];
    // Pieces: surfaces joined by any shared curve.
    let mut union = petgraph::unionfind::UnionFind::<usize>::new(surfaces.len());
    for list in sides.values() {
        for w in list.windows(2) {
            union.union(index(w[0].surface), index(w[1].surface));
        }
    }
    let mut piece_of: BTreeMap<usize, usize> = BTreeMap::new();
    for (i, &s) in surfaces.iter().enumerate() {
        let root = union.find(i);
        let next = piece_of.len();
        let p = *piece_of.entry(root).or_insert(next);
        if p == shell.pieces.len() {
            shell.pieces.push(Vec::new());
        }
        shell.pieces[p].push(s);
    }
    // Facing: propagate "same as the first surface of the piece" across curves on two
    // different surfaces; two sides agree when they walk the curve opposite ways.
    let mut neighbours: Vec<Vec<Neighbour>> = vec![Vec::new(); surfaces.len()];
    for (&c, list) in &sides {
        match list.as_slice() {
            [only] => shell.open.push((c, *only)),
            [a, b] if a.surface != b.surface => {
                let flip = a.reversed == b.reversed;
                neighbours[index(a.surface)].push((index(b.surface), flip, c, *a, *b));
                neighbours[index(b.surface)].push((index(a.surface), flip, c, *b, *a));
            }
            [_, _] => {}
            more => shell.crowded.push((c, more.to_vec())),
        }
    }
    let mut facing: Vec<Option<bool>> = vec![None; surfaces.len()];
    for piece in &shell.pieces {
        let start = index(piece[0]);
        facing[start] = Some(true);
        let mut queue = VecDeque::from([start]);
        while let Some(i) = queue.pop_front() {
            let fi = facing[i].expect("set before queued");
            for &(j, flip, c, here, there) in &neighbours[i] {
                let want = fi != flip;
                match facing[j] {
                    None => {
                        facing[j] = Some(want);
                        queue.push_back(j);
                    }
                    Some(f) if f != want && shell.twisted.is_none() => {
                        shell.twisted = Some((c, here, there));
                    }
                    Some(_) => {}
                }
            }
        }
    }
    let facing: Vec<bool> = facing.into_iter().map(|f| f.unwrap_or(true)).collect();
    shell.agrees = vec![true; surfaces.len()];
    if shell.twisted.is_none() {
        for piece in &shell.pieces {
            let same = piece.iter().filter(|&&s| facing[index(s)]).count();
            // The smaller group is the flipped one; on a tie, the group without the first.
            let majority = same * 2 >= piece.len();
            for &s in piece {
                let i = index(s);
                shell.agrees[i] = facing[i] == majority;
            }
        }
        for (i, &s) in surfaces.iter().enumerate() {
            if shell.agrees[i] {
                continue;
            }
            // The evidence: a curve shared with a surface that agrees.
            if let Some(&(_, _, curve, here, there)) = neighbours[i]
                .iter()
                .find(|&&(j, flip, ..)| shell.agrees[j] && flip)
            {
                shell.flipped.push(Flip {
                    surface: s,
                    curve,
                    here: here.span,
                    reversed: here.reversed,
                    other: there.surface,
                    there: there.span,
                });
            }
        }
    }
    shell
}

/// Whether surface `s` is a topological disk: no holes left, and its outer loop visits each
/// vertex once, plus once more per cut that starts there.
fn not_a_disk(model: &Model, s: SurfaceId) -> Option<NotDisk> {
    let surface = model.surface(s);
    if !surface.holes.is_empty() {
        return Some(NotDisk::Holes {
            surface: s,
            count: surface.holes.len(),
        });
    }
    // vertex → visits allowed; a cut adds one at each of its ends (where its two uses start).
    let mut allowed: BTreeMap<VertexId, usize> = BTreeMap::new();
    for u in &surface.outer.uses {
        if model.curve(u.curve).generated {
            *allowed.entry(u.start).or_insert(1) += 1;
        }
    }
    let mut first: BTreeMap<VertexId, (usize, Span)> = BTreeMap::new();
    for u in &surface.outer.uses {
        let (n, at) = first.entry(u.start).or_insert((0, u.span));
        *n += 1;
        if *n > allowed.get(&u.start).copied().unwrap_or(1) {
            return Some(NotDisk::Touches {
                surface: s,
                vertex: u.start,
                first: *at,
                again: u.span,
            });
        }
    }
    None
}

/// At most this many curves are labelled in one diagnostic; the rest are counted in a note.
const MAX_LABELS: usize = 8;

/// `a`, `b` and `c`.
fn names<'a>(items: impl IntoIterator<Item = &'a str>) -> String {
    let v: Vec<String> = items.into_iter().map(|n| format!("`{n}`")).collect();
    match v.len() {
        0 => String::new(),
        1 => v[0].clone(),
        n => format!("{} and {}", v[..n - 1].join(", "), v[n - 1]),
    }
}

/// The loop of a surface without holes or cuts, written the other way round: reverse order,
/// each curve walked the other way (`-name` when the new walk is backwards).
fn reversed_loop(model: &Model, s: SurfaceId) -> Option<String> {
    let surface = model.surface(s);
    let uses = &surface.outer.uses;
    if !surface.holes.is_empty() || uses.iter().any(|u| model.curve(u.curve).generated) {
        return None;
    }
    let words: Vec<String> = uses
        .iter()
        .rev()
        .map(|u| {
            let name = &model.curve(u.curve).name;
            if u.reversed {
                name.to_string()
            } else {
                format!("-{name}")
            }
        })
        .collect();
    Some(format!("loop {}", words.join(" ")))
}

/// The shell diagnostics of every volume (see the module docs for the codes).
pub fn check(model: &Model) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for (v, volume) in model.volumes.iter().enumerate() {
        if volume.surfaces.is_empty() {
            continue;
        }
        let shell = analyze(model, VolumeId(v));
        closing_errors(model, volume, &shell, &mut out);
        facing_errors(model, volume, &shell, &mut out);
        if volume.hexable.is_some() {
            disk_errors(model, volume, &shell, &mut out);
        }
    }
    out
}

/// Whether the volume's surfaces close into one shell: open curves, curves on more than two
/// surfaces, separate shells (E0210 for a hexable volume, else W0203).
fn closing_errors(model: &Model, volume: &Volume, shell: &Shell, out: &mut Vec<Diagnostic>) {
    let hexable = volume.hexable.is_some();
    let kind = if hexable { "hexable volume" } else { "volume" };
    let vname = &volume.name;
    let curve = |c: CurveId| model.curve(c).name.as_str();
    let surface = |s: SurfaceId| model.surface(s).name.as_str();
    let shell_code = if hexable { Code::E0210 } else { Code::W0203 };
    let why = if hexable {
        "Theorem 1 promises a hex mesh only for a closed shell: every curve on exactly two of \
         the volume's surfaces (a cut counts on both of its sides)"
    } else {
        "a volume is bounded by a closed shell: every curve on exactly two of its surfaces"
    };
    if !shell.open.is_empty() {
        let n = shell.open.len();
        let mut d = Diagnostic::at(
            shell_code,
            format!("the surfaces of {kind} `{vname}` do not close"),
            volume.name_span,
            format!("open along {n} curve{}", if n == 1 { "" } else { "s" }),
        );
        for (c, side) in shell.open.iter().take(MAX_LABELS) {
            d = d.with_secondary(
                side.span,
                format!("`{}` lies only on `{}`", curve(*c), surface(side.surface)),
            );
        }
        d = d.with_note(why).with_note(format!(
            "open curves: {}",
            names(shell.open.iter().map(|(c, _)| curve(*c)))
        ));
        out.push(d.with_help(format!(
            "list the surfaces that close `{vname}` along these curves{}",
            if hexable {
                ", or drop `hexable` if no hex mesh is needed"
            } else {
                ""
            }
        )));
    }
    for (c, list) in &shell.crowded {
        let mut d = Diagnostic::at(
            shell_code,
            format!(
                "curve `{}` lies on {} surfaces of {kind} `{vname}`",
                curve(*c),
                list.len()
            ),
            volume.name_span,
            "more than two surfaces meet along one curve",
        );
        for side in list.iter().take(MAX_LABELS) {
            d = d.with_secondary(side.span, format!("on `{}`", surface(side.surface)));
        }
        out.push(d.with_note(why).with_help(format!(
            "split `{vname}` into volumes whose surfaces each close, sharing the surfaces between them"
        )));
    }
    if shell.pieces.len() > 1 && shell.open.is_empty() && shell.crowded.is_empty() {
        let mut d = Diagnostic::at(
            shell_code,
            format!(
                "the surfaces of {kind} `{vname}` form {} separate shells",
                shell.pieces.len()
            ),
            volume.name_span,
            "its surfaces share no curve across these groups",
        );
        for piece in &shell.pieces {
            let first = piece[0];
            d = d.with_secondary(
                model.surface(first).name_span,
                format!("one shell: {}", names(piece.iter().map(|&s| surface(s)))),
            );
        }
        out.push(
            d.with_note("the surfaces of a volume must be connected through shared curves")
                .with_help(format!("make one volume per shell instead of `{vname}`")),
        );
    }
}

/// Whether the volume's surfaces all face one way: surfaces that face against the rest, and a
/// one-sided shell (E0211 for a hexable volume, else W0204).
fn facing_errors(model: &Model, volume: &Volume, shell: &Shell, out: &mut Vec<Diagnostic>) {
    let hexable = volume.hexable.is_some();
    let kind = if hexable { "hexable volume" } else { "volume" };
    let vname = &volume.name;
    let curve = |c: CurveId| model.curve(c).name.as_str();
    let surface = |s: SurfaceId| model.surface(s).name.as_str();
    let flip_code = if hexable { Code::E0211 } else { Code::W0204 };
    for f in &shell.flipped {
        let s = model.surface(f.surface);
        let c = curve(f.curve);
        let way = model.curve(f.curve).ends.map_or(String::new(), |(a, b)| {
            let (a, b) = if f.reversed { (b, a) } else { (a, b) };
            format!(
                " from `{}` to `{}`",
                model.vertex(a).name,
                model.vertex(b).name
            )
        });
        let mut d = Diagnostic::at(
            flip_code,
            format!(
                "surface `{}` faces the other way from the rest of {kind} `{vname}`",
                s.name
            ),
            f.here,
            format!("`{}` walks `{c}`{way}", s.name),
        )
        .with_secondary(f.there, format!("so does `{}`", surface(f.other)))
        .with_note(
            "in a closed shell the two surfaces on a curve walk it once each way, so that \
             every surface has the volume on the same side",
        );
        d = match reversed_loop(model, f.surface) {
            Some(text) => d.with_fix(Fix::replace(
                s.outer.span,
                text.clone(),
                format!("write the loop of `{}` the other way round: `{text}`", s.name),
            )),
            None => d.with_help(format!(
                "write each loop of `{}` the other way round: the curves in reverse order, each negated (`a` ↔ `-a`)",
                s.name
            )),
        };
        out.push(d);
    }
    if let Some((c, here, there)) = shell.twisted {
        out.push(
            Diagnostic::at(
                flip_code,
                format!("the surfaces of {kind} `{vname}` cannot all face one way"),
                here.span,
                format!("`{}` walks `{}` this way", surface(here.surface), curve(c)),
            )
            .with_secondary(
                there.span,
                format!("and `{}` the same way", surface(there.surface)),
            )
            .with_note(
                "turning surfaces round to agree along every curve comes back to this curve \
                 disagreeing: the shell is one-sided and bounds no volume",
            )
            .with_help(format!("check which surfaces `{vname}` lists")),
        );
    }
}

/// Every surface of a hexable volume must be a disk: one whose boundary touches itself is
/// E0212.
fn disk_errors(model: &Model, volume: &Volume, shell: &Shell, out: &mut Vec<Diagnostic>) {
    let vname = &volume.name;
    let surface = |s: SurfaceId| model.surface(s).name.as_str();
    for nd in &shell.not_disks {
        let NotDisk::Touches {
            surface: s,
            vertex,
            first,
            again,
        } = nd
        else {
            // A hexable volume's holes are always cut.
            continue;
        };
        let p = &model.vertex(*vertex).name;
        let sname = surface(*s);
        out.push(
            Diagnostic::at(
                Code::E0212,
                format!("surface `{sname}` of hexable volume `{vname}` is not a disk"),
                *again,
                format!("its boundary comes back to `{p}` here"),
            )
            .with_secondary(*first, format!("and passes `{p}` here"))
            .with_note(
                "Theorem 1 needs every surface of a hexable volume to be a topological \
                 disk; meshc cuts holes, but a boundary that touches itself stays pinched",
            )
            .with_help(format!(
                "split `{sname}` at `{p}` into surfaces that each pass it once, or give the hole its own vertices so meshc can cut it"
            )),
        );
    }
}
