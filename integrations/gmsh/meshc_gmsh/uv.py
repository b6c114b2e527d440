"""Four-sided patches in a face's own (u, v) parametrization: the halves of split seams.

meshc judges a face's corners on a planar projection of its polyline sample; on a half cone or
a half torus band that projection bends (two half circles of different radii, arcs of a
meridian), so `auto` scores the map badly and paves the face, although gmsh, which builds a
transfinite face in (u, v), meshes it as a perfect grid. Here a face is read the way gmsh
meshes it: each boundary curve is put on the face (`reparametrizeOnSurface`, the pcurve on
this face: on a half of a split seam the old seam is at one end of the face's u range, and of
gmsh's two values for it the one inside the face's bounds is the one on this side), and it is
a patch when every curve is an iso-u or an iso-v line and they join, in loop order, into four
sides alternating between the two: its corners are the vertices where one side ends and the
next begins. Where two curves meet at one vertex but not in (u, v), the gap between them is
a degenerate edge the converter dropped (a cone's apex, an iso-line of the face that is one
point in space): when it is one whole side of the four, the face is a triangle whose corners
are the other sides' three vertices.

In: a face's tag and its meshc loops (signed curve tags, degenerate edges dropped) and each
curve's end points. Out: `Patch` (the corner point tags in loop order, and whether the loop
runs counter-clockwise in (u, v)), or the reason the face is not one.
"""

from dataclasses import dataclass

import gmsh

SAMPLES = 8
"""Points per curve (its ends included) checked to be on one iso-line."""

TOLERANCE = 1e-6
"""An iso-line's parameter varies by at most this fraction of the face's larger (u, v) span."""


@dataclass
class Patch:
    # the corner point tags, in loop order (the first curve's start is not always one): four,
    # or three when one side is a point in space (a cone's apex: a triangle)
    corners: list
    # the sides: per side, whether it is iso-u ("u") or iso-v ("v"), and its curves (signed;
    # none for the side that is a point)
    sides: list
    # the loop's orientation in (u, v): counter-clockwise (positive area) or not
    counter_clockwise: bool


def _on_face(s, c, lo, hi, span):
    """The (u, v) points of curve c on face s, its ends included, in the curve's direction: of
    the two sides of a seam (`which` 0 and 1), the one inside the face's bounds."""
    clo, chi = gmsh.model.getParametrizationBounds(1, c)
    ts = [clo[0] + (chi[0] - clo[0]) * k / (SAMPLES - 1) for k in range(SAMPLES)]
    best = None
    for which in (0, 1):
        flat = gmsh.model.reparametrizeOnSurface(1, c, ts, s, which=which)
        pts = [(float(flat[2 * k]), float(flat[2 * k + 1])) for k in range(SAMPLES)]
        outside = max(max(lo[i] - p[i], p[i] - hi[i], 0.0) for p in pts for i in (0, 1))
        if best is None or outside < best[0]:
            best = (outside, pts)
    if best[0] > 1e3 * TOLERANCE * span:
        return None
    return best[1]


def patch(s, loops, ends):
    """Face s as a four-sided patch in (u, v) (see the module documentation): `(Patch, None)`,
    or `(None, why)`."""
    if len(loops) != 1:
        return None, "it has holes"
    (loop,) = loops
    lo, hi = gmsh.model.getParametrizationBounds(2, s)
    span = max(hi[0] - lo[0], hi[1] - lo[1])
    if not span > 0:
        return None, "its (u, v) bounds are empty"
    tol = TOLERANCE * span
    walks = []
    for t in loop:
        pts = _on_face(s, abs(t), lo, hi, span)
        if pts is None:
            return None, f"gmsh curve {abs(t)} does not lie inside the face's (u, v) bounds"
        walks.append(pts if t > 0 else pts[::-1])
    # Segments in loop order: each curve, and between two curves that do not join in (u, v)
    # the gap at their common vertex, a degenerate edge dropped from the loop (a cone's apex:
    # a side of the patch that is one point in space), as (kind, value, curve or None).
    iso = lambda pts: ("u", pts) if max(p[0] for p in pts) - min(p[0] for p in pts) <= tol else \
        ("v", pts) if max(p[1] for p in pts) - min(p[1] for p in pts) <= tol else (None, pts)
    segments = []
    for k, (t, pts) in enumerate(zip(loop, walks)):
        a, b = walks[k - 1][-1], pts[0]
        if max(abs(a[0] - b[0]), abs(a[1] - b[1])) > 100 * tol:
            kind, _ = iso([a, b])
            if kind is None:
                return None, (f"gmsh curves {abs(loop[k - 1])} and {abs(t)} do not join in (u, v), "
                              "nor along an iso-line")
            segments.append((kind, a[0 if kind == "u" else 1], None))
        kind, _ = iso(pts)
        if kind is None:
            return None, f"gmsh curve {abs(t)} is neither an iso-u nor an iso-v line of the face"
        i = 0 if kind == "u" else 1
        segments.append((kind, sum(p[i] for p in pts) / len(pts), t))
    # Sides: runs of segments on one iso-line, the run across the loop's start included.
    same = lambda x, y: x[0] == y[0] and abs(x[1] - y[1]) <= 100 * tol
    n = len(segments)
    starts = [k for k in range(n) if not same(segments[k - 1], segments[k])]
    if len(starts) != 4:
        return None, f"its boundary is {len(starts) or 1} iso-line sides in (u, v), not four"
    sides = [(segments[a][0], [segments[k % n][2] for k in range(a, b if b > a else b + n)])
             for a, b in zip(starts, starts[1:] + starts[:1])]
    if any(x == y for (x, _), (y, _) in zip(sides, sides[1:] + sides[:1])):
        return None, "its iso-line sides do not alternate between u and v"
    mixed = [c for _, c in sides if None in c and any(x is not None for x in c)]
    if mixed or sum(all(x is None for x in c) for _, c in sides) > 1:
        return None, "its degenerate edges are not one whole side in (u, v)"
    head = lambda t: ends[abs(t)][0 if t > 0 else 1]
    # A side that is one point has no corner of its own: its ends are the next side's head.
    corners = [head(curves[0]) for _, curves in sides if curves[0] is not None]
    pts = [p for w in walks for p in w]
    area = sum(p[0] * q[1] - q[0] * p[1] for p, q in zip(pts, pts[1:] + pts[:1])) / 2
    return Patch(corners, [(k, [c for c in curves if c is not None]) for k, curves in sides], area > 0), None


def force_halves(conv, split):
    """Write every converted half of a split seam (`seams.Split.faces`) that is a four-sided
    patch in (u, v) as a map pinned on its patch corners, or, with one side a point (a cone's
    apex), a triangle pinned on its three (`conv.forced`). Returns the notes: per half, its
    corners, or why it keeps the default scheme."""
    notes = []
    for face in split.faces:
        for h in face["halves"]:
            if h not in conv.surfaces:
                continue
            try:
                got, why = patch(h, conv.loops[h], conv.ends)
            except Exception as e:  # gmsh raises a bare Exception with its own message
                got, why = None, f"gmsh could not put its boundary on the face: {e}"
            what = f"surface {h} (half of gmsh surface {face['surface']}, {face['type']})"
            if got is None:
                notes.append(f"{what}: not a four-sided patch in its (u, v) parametrization ({why}): "
                             "its scheme is meshc's")
                continue
            conv.forced[h] = got.corners
            pins = " ".join(f"p{p}" for p in got.corners)
            if len(got.corners) == 4:
                notes.append(f"{what}: four-sided in its (u, v) parametrization (two iso-u and two iso-v "
                             f"sides): map pinned on {pins}")
            else:
                notes.append(f"{what}: four-sided in its (u, v) parametrization, one side a point (a "
                             f"degenerate edge): triangle pinned on {pins}")
    return notes
