"""Seams split (the bridge's default; `--keep-seams` turns it off): cut each full cylinder,
cone, extrusion or band of revolution in two along an iso-line across it.

In: the loaded gmsh model (OpenCASCADE). Out: the same model with every such face split, and a
`Split`: a note per face, its halves, and why each face still seamed was not cut. A cylinder
between two circles has a boundary that walks its seam once each way; meshc's language takes a
curve once per surface (E0204), and gmsh cannot map such a face (its transfinite mesher walks
the wire from a seam end, closes a loop on the first circle and reports "Surface N is
transfinite but has 1 hole": tried on gmsh 4.15.2 with every choice of corners). The iso-line
opposite the seam (first parameter halfway round) lies on the face; `occ.fragment` with it
splits the face into two four-sided halves and each circle into two half circles, which meshc
maps like any other face. A cone's halves have the apex (a degenerate edge, dropped by the
converter) as one side.

Only faces whose boundary, degenerate edges aside, is the seam walked both ways and closed
curves, and whose iso-line ends on two of those curves (or one and an apex) and is either a
straight segment (a cylinder's or cone's ruling, the direction of an extruded ellipse or closed
spline) or an arc of a circle (a torus band's, a hemisphere's meridian), checked on points
along it, are split: written as a line, or as two circle arcs through its middle. The other
closed curves are holes: the cut is then the first iso-line of `ISO_LINES` that stays on the
face (sampled with `isInside`), and where the face is trimmed (a drilled hole's wall, between
two saddle curves) the iso-line's ends are where it leaves the face. A full sphere (no closed
curve besides its seam) and a full torus (two seams) are not split. The model's topology
changes: the mesh is of the split model, its entities renumbered by the fragment.
"""

import math
from dataclasses import dataclass, field

import gmsh


def _closed(c):
    ends = gmsh.model.getBoundary([(1, c)], combined=False, oriented=True, recursive=False)
    return len({abs(t) for _, t in ends}) == 1 and len(ends) > 0


def _length_scale():
    lo = gmsh.model.getBoundingBox(-1, -1)
    return math.dist(lo[:3], lo[3:]) or 1.0


def _on_curve(point, curves, tol):
    """The first of `curves` that `point` lies on, or None."""
    for c in curves:
        closest, _ = gmsh.model.getClosestPoint(1, c, point)
        if math.dist(closest, point) <= tol:
            return c
    return None


def ruling(s, degenerate, tol):
    """The iso-line opposite face s's seam, as `("line", a, b)` or `("arc", a, middle, b,
    centre)`, or None when s is not a band bounded by its seam and closed curves, or the
    iso-line is neither straight nor circular."""
    return classify(s, degenerate, tol)[0]


def classify(s, degenerate, tol):
    """`(ruling, None, f)` for a face `split_seams` cuts, along the iso-line `f` of the way
    round from its seam (1/2 but for a face with holes); `(None, why, None)` for a face with a
    seam it does not cut, `why` saying what stops it; `(None, None, None)` for a face without
    a seam."""
    boundary = [t for _, t in gmsh.model.getBoundary([(2, s)], combined=False, oriented=True, recursive=False)]
    uses = [t for t in boundary if abs(t) not in degenerate]
    tags = [abs(t) for t in uses]
    seams = [c for c in sorted(set(tags)) if sorted(t for t in uses if abs(t) == c) == [-c, c]]
    others = [c for c in set(tags) if tags.count(c) == 1]
    if not seams:
        return None, None, None
    if len(seams) != 1:
        return None, f"it has {len(seams)} seams (gmsh curves {', '.join(map(str, seams))}); one cut would not open it", None
    if len(uses) != 2 + len(others) or not others:
        return None, ("its boundary walks a curve twice the same way" if others
                      else "its boundary is only its seam (it needs two cuts)"), None
    if not all(_closed(c) for c in others):
        return None, "its boundary is not its seam and closed curves", None
    lo, hi = gmsh.model.getParametrizationBounds(2, s)
    # Each end on one of the closed curves, or (a cone) on the apex.
    apex = [gmsh.model.getValue(0, abs(p), []) for d in degenerate
            for _, p in gmsh.model.getBoundary([(1, d)], combined=False)] if degenerate else []
    # Halfway round first; a face with holes (closed curves the iso-line does not end on) is
    # cut along the first of these iso-lines that stays on the face, clear of its holes.
    for f in ISO_LINES:
        u = lo[0] + f * (hi[0] - lo[0])
        r, why = _iso_line(s, u, lo[1], hi[1], others, apex, tol)
        if r is not None or why != CROSSES:
            return r, why, (f if r is not None else None)
    return None, "every iso-line tried crosses one of its holes", None


ISO_LINES = (0.5, 0.375, 0.625, 0.25, 0.75)
"""Where `classify` tries the cut, as fractions of the way round from the seam: halfway first."""

CROSSES = "the iso-line crosses one of its holes"

INSIDE_SAMPLES = 64
"""Points along an iso-line checked to be on the face (not in one of its holes)."""


def _inside(s, u, v):
    return gmsh.model.isInside(2, s, [u, v], parametric=True) == 1


def _edge(s, u, outside, inside):
    """Where the iso-line at u leaves the face between parameters `inside` and `outside`
    (bisection, to the float's precision)."""
    for _ in range(60):
        mid = (outside + inside) / 2
        if mid in (outside, inside):
            break
        if _inside(s, u, mid):
            inside = mid
        else:
            outside = mid
    return inside


def _extent(s, u, v0, v1):
    """The part of the iso-line at u that is on face s: `(v0, v1)` when all of it is (its
    parameter range is the face's), the ends found where it leaves the face when its ends are
    trimmed (a cylinder cut by another: its curves are not at constant v), or None when it
    leaves and comes back (it crosses a hole)."""
    n = INSIDE_SAMPLES
    vs = [v0 + k / n * (v1 - v0) for k in range(n + 1)]
    flags = [_inside(s, u, v) for v in vs]
    if all(flags):
        return v0, v1
    runs = [k for k in range(n + 1) if flags[k] and (k == 0 or not flags[k - 1])]
    if len(runs) != 1:
        return None
    first = runs[0]
    last = max(k for k in range(n + 1) if flags[k])
    if not all(flags[first:last + 1]):
        return None
    lo = v0 if first == 0 else _edge(s, u, vs[first - 1], vs[first])
    hi = v1 if last == n else _edge(s, u, vs[last + 1], vs[last])
    return lo, hi


def _iso_line(s, u, v0, v1, closed, apex, tol):
    """The iso-line of face s at first parameter u, as `classify` returns it, or `(None, why)`."""
    extent = _extent(s, u, v0, v1)
    if extent is None:
        return None, CROSSES
    v0, v1 = extent
    a = list(gmsh.model.getValue(2, s, [u, v0]))
    b = list(gmsh.model.getValue(2, s, [u, v1]))
    rims = set()
    for p in (a, b):
        c = _on_curve(p, closed, tol)
        if c is None and not any(math.dist(p, q) <= tol for q in apex):
            return None, "the iso-line opposite its seam does not end on its closed curves"
        rims.add(c)
    if math.dist(a, b) <= tol:
        return None, "the iso-line opposite its seam is a point"
    holes = [c for c in closed if c not in rims]
    if len(closed) > 2 and len(holes) != len(closed) - 2:
        return None, "the iso-line opposite its seam does not join two of its closed curves"
    along = {f: list(gmsh.model.getValue(2, s, [u, v0 + f * (v1 - v0)])) for f in (0.25, 0.5, 0.75)}
    # The iso-line is the straight segment between its ends (a cylinder's or a cone's ruling,
    # an extrusion's direction): points along it on the chord.
    if all(math.dist(p, [x + f * (y - x) for x, y in zip(a, b)]) <= tol for f, p in along.items()):
        return ("line", a, b), None
    # Or an arc of a circle (a torus band's or a sphere's meridian): through its ends and
    # middle, with the quarter points on the same circle.
    not_cut = "the iso-line opposite its seam is neither straight nor an arc of a circle"
    centre = circumcentre(a, along[0.5], b)
    if centre is None:
        return None, not_cut
    radius = math.dist(a, centre)
    normal = cross(sub(a, centre), sub(b, centre))
    if math.hypot(*normal) <= tol * radius:
        normal = cross(sub(a, centre), sub(along[0.5], centre))
    unit = [x / math.hypot(*normal) for x in normal]
    for p in (along[0.25], along[0.75]):
        if abs(math.dist(p, centre) - radius) > tol or abs(dot(sub(p, centre), unit)) > tol:
            return None, not_cut
    return ("arc", a, along[0.5], b, centre), None


def sub(a, b):
    return [x - y for x, y in zip(a, b)]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def circumcentre(a, m, b):
    """The centre of the circle through three points, or None when they are on one line."""
    u, v = sub(m, a), sub(b, a)
    w = cross(u, v)
    w2 = dot(w, w)
    if w2 <= 1e-24 * (dot(u, u) * dot(v, v) or 1.0):
        return None
    t = cross(w, u)
    r = cross(v, w)
    return [a[k] + (dot(u, u) * r[k] + dot(v, v) * t[k]) / (2 * w2) for k in range(3)]


@dataclass
class Split:
    """What `split_seams` did: a note per face split (its tag as read) or why nothing was;
    `faces`, each split face as read with its type, what it was cut along (`ruling` or `arc`)
    and its two halves' tags in the split model; `kept`, each face of the model as it stands
    afterwards that still has a seam, with why it was not cut (its tag after the split)."""

    notes: list = field(default_factory=list)
    faces: list = field(default_factory=list)
    kept: dict = field(default_factory=dict)


def seamed(degenerate=frozenset()):
    """Every face of the model as it stands with a seam: tag -> `(ruling, why, f)` (`classify`)."""
    tol = 1e-7 * _length_scale()
    out = {}
    for _, s in gmsh.model.getEntities(2):
        r, why, f = classify(s, degenerate, tol)
        if r is not None or why is not None:
            out[s] = (r, why, f)
    return out


def repeated_faces():
    """The faces whose boundary walks a curve twice, from the topology alone (nothing evaluated)."""
    out = []
    for _, s in gmsh.model.getEntities(2):
        tags = [abs(t) for _, t in gmsh.model.getBoundary([(2, s)], combined=False, oriented=True, recursive=False)]
        if len(set(tags)) < len(tags):
            out.append(s)
    return out


def any_repeated():
    """Whether some face's boundary walks a curve twice (a cheap test before `split_seams`)."""
    return bool(repeated_faces())


def split_seams(degenerate_of=frozenset):
    """Split every seamed face `classify` accepts along its opposite iso-line (see the module
    documentation). `degenerate_of()`: the degenerate curves of the model as it stands (asked
    again after the split, which renumbers them). Returns a `Split`."""
    repeated = repeated_faces()
    if not repeated:
        return Split()
    occ_faces = {t for _, t in gmsh.model.occ.getEntities(2)}
    faces = [s for _, s in gmsh.model.getEntities(2)]
    if not faces or any(s not in occ_faces for s in faces):
        # Only an OpenCASCADE model can be fragmented; say so only when a face has a seam.
        # Nothing is evaluated on such a model: asking a discrete face (an STL's, gmsh's t13)
        # for its parametrization makes gmsh build one, which moves the model's points.
        found = repeated
        kept = {s: "splitting a seam needs an OpenCASCADE model" for s in found}
        notes = [f"gmsh surfaces {', '.join(map(str, sorted(found)))} have a seam, but splitting needs an "
                 "OpenCASCADE model: nothing split"] if found else []
        return Split(notes, [], kept)
    degenerate = degenerate_of()
    found = seamed(degenerate)
    cut = [(s, gmsh.model.getType(2, s), r, f) for s, (r, _, f) in sorted(found.items()) if r is not None]
    if not cut:
        return Split([], [], {s: why for s, (_, why, _) in found.items()})
    lines, owner = [], []
    point = lambda p: gmsh.model.occ.addPoint(*p)
    for k, (_, _, r, _) in enumerate(cut):
        if r[0] == "line":
            lines.append(gmsh.model.occ.addLine(point(r[1]), point(r[2])))
            owner.append(k)
        else:
            # Two arcs through the middle: each below half a turn, as addCircleArc needs.
            _, a, m, b, centre = r
            pa, pm, pb, pc = point(a), point(m), point(b), point(centre)
            lines += [gmsh.model.occ.addCircleArc(pa, pc, pm), gmsh.model.occ.addCircleArc(pm, pc, pb)]
            owner += [k, k]
    top = max(d for d, _ in gmsh.model.occ.getEntities())
    objects = gmsh.model.occ.getEntities(top if top >= 2 else 2)
    _, pieces = gmsh.model.occ.fragment(objects, [(1, l) for l in lines])
    gmsh.model.occ.synchronize()
    # A ruling that did not split its face would stay a free curve: remove it.
    free = [(1, c) for _, c in gmsh.model.getEntities(1) if len(gmsh.model.getAdjacencies(1, c)[0]) == 0]
    if free:
        gmsh.model.occ.remove(free, recursive=True)
        gmsh.model.occ.synchronize()
    curves = {c for _, c in gmsh.model.getEntities(1)}
    # Each cut face's halves: the faces on its cut's pieces (the fragment's map of the tools
    # follows the objects').
    halves = [set() for _ in cut]
    for k, l in zip(owner, pieces[len(objects):]):
        for _, c in l:
            if c in curves:
                halves[k].update(gmsh.model.getAdjacencies(1, c)[0])
    out = Split()
    for (s, kind, r, f), h in zip(cut, halves):
        along = "ruling" if r[0] == "line" else "arc"
        h = sorted(int(x) for x in h)
        out.faces.append({"surface": s, "type": kind, "along": along, "at": f, "halves": h})
        where = "opposite its seam" if f == 0.5 else f"{f:g} of the way round from its seam, clear of its holes"
        now = f": now gmsh surfaces {' and '.join(map(str, h))}" if h else ": no face on the cut (not split)"
        out.notes.append(f"gmsh surface {s} (gmsh type {kind}) split in two along the {along} {where}{now}")
    if any_repeated():
        out.kept = {s: why or "it was not split" for s, (_, why, _) in seamed(degenerate_of()).items()}
    return out
