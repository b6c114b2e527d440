"""`--split-seams`: cut each full cylinder, cone or extrusion in two along its opposite ruling.

In: the loaded gmsh model (OpenCASCADE). Out: the same model with every such face split, and a
note per face. A cylinder between two circles has a boundary that walks its seam once each way;
meshc's language takes a curve once per surface, and gmsh cannot map such a face (it sees the
two circles as a hole). The ruling opposite the seam (parameter u halfway round) is a straight
line on the face; `occ.fragment` with it splits the face into two four-sided halves and each
circle into two half circles, which meshc maps like any other face. A cone's halves have the
apex (a degenerate edge, dropped by the converter) as one side.

Only faces whose boundary, degenerate edges aside, is the seam (a straight line walked both ways)
and one or two closed curves, and whose iso-line halfway round in the first parameter is a
straight segment ending on those curves (a cylinder's or cone's ruling, the direction of an
extruded ellipse or closed spline), are split; a sphere's or torus's is not. The model's
topology changes: the mesh is of the split model, its entities renumbered by the fragment.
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
    """The two ends of the ruling opposite face s's seam, or None when s is not a full band
    the converter cannot take only for its seam."""
    boundary = [t for _, t in gmsh.model.getBoundary([(2, s)], combined=False, oriented=True, recursive=False)]
    uses = [t for t in boundary if abs(t) not in degenerate]
    tags = [abs(t) for t in uses]
    seams = [c for c in set(tags) if tags.count(c) == 2]
    others = [c for c in set(tags) if tags.count(c) == 1]
    if len(seams) != 1 or len(uses) != 2 + len(others) or not 1 <= len(others) <= 2:
        return None
    seam = seams[0]
    if sorted(t for t in uses if abs(t) == seam) != [-seam, seam] or gmsh.model.getType(1, seam) != "Line":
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
    # The iso-line must be the straight segment between its ends (a cylinder's or a cone's
    # ruling, an extrusion's direction): points along it on the chord.
    for f in (0.25, 0.5, 0.75):
        p = gmsh.model.getValue(2, s, [u, lo[1] + f * (hi[1] - lo[1])])
        q = [x + f * (y - x) for x, y in zip(a, b)]
        if math.dist(p, q) > tol:
            return None
    return a, b


def split_seams(degenerate=frozenset()):
    """Split every full cylindrical or conical face along its opposite ruling (see the module
    documentation). Returns notes, one per split face, or why nothing was split."""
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
    for _, _, (a, b) in found:
        lines.append(gmsh.model.occ.addLine(gmsh.model.occ.addPoint(*a), gmsh.model.occ.addPoint(*b)))
    top = max(d for d, _ in gmsh.model.occ.getEntities())
    objects = gmsh.model.occ.getEntities(top if top >= 2 else 2)
    gmsh.model.occ.fragment(objects, [(1, l) for l in lines])
    gmsh.model.occ.synchronize()
    # A ruling that did not split its face would stay a free curve: remove it.
    free = [(1, c) for _, c in gmsh.model.getEntities(1) if len(gmsh.model.getAdjacencies(1, c)[0]) == 0]
    if free:
        gmsh.model.occ.remove(free, recursive=True)
        gmsh.model.occ.synchronize()
    return [f"gmsh surface {s} (gmsh type {kind}) split in two along the ruling opposite its seam" for s, kind, _ in found]
