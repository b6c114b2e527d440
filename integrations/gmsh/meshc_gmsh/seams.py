"""`--split-seams`: cut each full cylinder, cone, extrusion or band of revolution in two along
the iso-line opposite its seam.

In: the loaded gmsh model (OpenCASCADE). Out: the same model with every such face split, and a
note per face. A cylinder between two circles has a boundary that walks its seam once each way;
meshc's language takes a curve once per surface, and gmsh cannot map such a face (it sees the
two circles as a hole). The iso-line opposite the seam (first parameter halfway round) lies on
the face; `occ.fragment` with it splits the face into two four-sided halves and each circle into
two half circles, which meshc maps like any other face. A cone's halves have the apex (a
degenerate edge, dropped by the converter) as one side.

Only faces whose boundary, degenerate edges aside, is the seam walked both ways and one or two
closed curves, and whose opposite iso-line ends on those curves (or an apex) and is either a
straight segment (a cylinder's or cone's ruling, the direction of an extruded ellipse or closed
spline) or an arc of a circle (a torus band's, a hemisphere's meridian), checked on points
along it, are split: written as a line, or as two circle arcs through its middle. A full sphere
(no closed curve besides its seam) and a full torus (two seams) are not. The model's topology
changes: the mesh is of the split model, its entities renumbered by the fragment.
"""

import math

import gmsh


def _closed(c):
    ends = gmsh.model.getBoundary([(1, c)], combined=False, oriented=True, recursive=False)
    return len({abs(t) for _, t in ends}) == 1 and len(ends) > 0


def _length_scale():
    lo = gmsh.model.getBoundingBox(-1, -1)
    return math.dist(lo[:3], lo[3:]) or 1.0


def _on_curve(point, curves, tol):
    for c in curves:
        closest, _ = gmsh.model.getClosestPoint(1, c, point)
        if math.dist(closest, point) <= tol:
            return True
    return False


def ruling(s, degenerate, tol):
    """The iso-line opposite face s's seam, as `("line", a, b)` or `("arc", a, middle, b,
    centre)`, or None when s is not a band bounded by its seam and closed curves, or the
    iso-line is neither straight nor circular."""
    boundary = [t for _, t in gmsh.model.getBoundary([(2, s)], combined=False, oriented=True, recursive=False)]
    uses = [t for t in boundary if abs(t) not in degenerate]
    tags = [abs(t) for t in uses]
    seams = [c for c in set(tags) if tags.count(c) == 2]
    others = [c for c in set(tags) if tags.count(c) == 1]
    if len(seams) != 1 or len(uses) != 2 + len(others) or not 1 <= len(others) <= 2:
        return None
    seam = seams[0]
    if sorted(t for t in uses if abs(t) == seam) != [-seam, seam]:
        return None
    if not all(_closed(c) for c in others):
        return None
    lo, hi = gmsh.model.getParametrizationBounds(2, s)
    u = (lo[0] + hi[0]) / 2
    a = list(gmsh.model.getValue(2, s, [u, lo[1]]))
    b = list(gmsh.model.getValue(2, s, [u, hi[1]]))
    # Each end on one of the closed curves, or (a cone) on the apex.
    apex = [gmsh.model.getValue(0, abs(p), []) for d in degenerate
            for _, p in gmsh.model.getBoundary([(1, d)], combined=False)] if degenerate else []
    for p in (a, b):
        if not (_on_curve(p, others, tol) or any(math.dist(p, q) <= tol for q in apex)):
            return None
    if math.dist(a, b) <= tol:
        return None
    along = {f: list(gmsh.model.getValue(2, s, [u, lo[1] + f * (hi[1] - lo[1])])) for f in (0.25, 0.5, 0.75)}
    # The iso-line is the straight segment between its ends (a cylinder's or a cone's ruling,
    # an extrusion's direction): points along it on the chord.
    if all(math.dist(p, [x + f * (y - x) for x, y in zip(a, b)]) <= tol for f, p in along.items()):
        return ("line", a, b)
    # Or an arc of a circle (a torus band's or a sphere's meridian): through its ends and
    # middle, with the quarter points on the same circle.
    centre = circumcentre(a, along[0.5], b)
    if centre is None:
        return None
    radius = math.dist(a, centre)
    normal = cross(sub(a, centre), sub(b, centre))
    if math.hypot(*normal) <= tol * radius:
        normal = cross(sub(a, centre), sub(along[0.5], centre))
    unit = [x / math.hypot(*normal) for x in normal]
    for p in (along[0.25], along[0.75]):
        if abs(math.dist(p, centre) - radius) > tol or abs(dot(sub(p, centre), unit)) > tol:
            return None
    return ("arc", a, along[0.5], b, centre)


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


def split_seams(degenerate=frozenset()):
    """Split every seamed face `ruling` accepts along its opposite iso-line (see the module
    documentation). Returns notes, one per split face (its tag as read), or why nothing was
    split."""
    occ_faces = {t for _, t in gmsh.model.occ.getEntities(2)}
    faces = [s for _, s in gmsh.model.getEntities(2)]
    if not faces or any(s not in occ_faces for s in faces):
        return ["--split-seams needs an OpenCASCADE model: nothing split"] if faces else []
    tol = 1e-7 * _length_scale()
    found = []
    for s in faces:
        r = ruling(s, degenerate, tol)
        if r is not None:
            found.append((s, gmsh.model.getType(2, s), r))
    if not found:
        return []
    lines = []
    point = lambda p: gmsh.model.occ.addPoint(*p)
    for _, _, r in found:
        if r[0] == "line":
            lines.append(gmsh.model.occ.addLine(point(r[1]), point(r[2])))
        else:
            # Two arcs through the middle: each below half a turn, as addCircleArc needs.
            _, a, m, b, centre = r
            pa, pm, pb, pc = point(a), point(m), point(b), point(centre)
            lines += [gmsh.model.occ.addCircleArc(pa, pc, pm), gmsh.model.occ.addCircleArc(pm, pc, pb)]
    top = max(d for d, _ in gmsh.model.occ.getEntities())
    objects = gmsh.model.occ.getEntities(top if top >= 2 else 2)
    gmsh.model.occ.fragment(objects, [(1, l) for l in lines])
    gmsh.model.occ.synchronize()
    # A ruling that did not split its face would stay a free curve: remove it.
    free = [(1, c) for _, c in gmsh.model.getEntities(1) if len(gmsh.model.getAdjacencies(1, c)[0]) == 0]
    if free:
        gmsh.model.occ.remove(free, recursive=True)
        gmsh.model.occ.synchronize()
    return [f"gmsh surface {s} (gmsh type {kind}) split in two along the {'ruling' if r[0] == 'line' else 'arc'} "
            "opposite its seam" for s, kind, r in found]
