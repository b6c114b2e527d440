"""Submapped and triangle faces meshed as meshc's structured patches.

In: the loaded gmsh model (OpenCASCADE), its `Conversion` and meshc's solve JSON. Out: the
model cut along meshc's cuts, each patch a face of its own with its four corners, and the
`Patched` surfaces for `apply.py`, the mesh check and the report.

- A `submap` surface with `patches` and `cuts` (docs/json.md) is cut along each cut: a gmsh
  line through its end nodes when meshc's nodes of it are collinear, else a spline through
  them, every node projected onto the CAD face (`getClosestPoint`, checked inside the face).
  A cut's ends are exact: a vertex, node k of n of a curve at fraction k / n of its length (gmsh
  spaces a uniform transfinite curve's nodes evenly in length), or node m of an earlier cut.
- A `triangle` surface with `triangle_quads` (one loop, no hole; docs/json.md) is cut into the
  primitive's three quads: with sides a, b, c (corner k to corner k + 1) and s = (a + b + c) /
  2, side k is split s - (side k - 1) intervals after corner k (meshc's `splits`), and a spoke
  of s - (side k) intervals (`spokes`) runs from there to the centre, the mean of the three
  split points projected onto the face (the same quads as the `.geo` export, docs/gmsh.md).
- `occ.fragment` of the model's top-dimensional entities with every cut curve at once splits
  the faces and the boundary curves the cuts end on (a neighbouring face's too, so the mesh
  stays conformal). Everything is found again afterwards: unchanged faces by area and centre
  of mass, patch faces by their four corners, points by position, curve pieces by where their
  midpoints lie on the old curves, cut pieces through the fragment's map; every piece gets
  its share of the count (the nodes between its ends).
- A surface that cannot be cut (not OpenCASCADE, a curve with a progression or bump, a node
  projecting outside the face, a curve without end points) keeps the unstructured path with a
  note naming the face; when the cut model cannot be matched back the whole split is undone
  (the model read again) and every such surface is meshed unstructured, with the reason.
"""

import math
from dataclasses import dataclass, field

import gmsh
import numpy as np

from .apply import DENSE, is_occ, node_corners, tag_of

TOLERANCE = 1e-7
"""Relative (to the model's size) distance under which two points are one."""


class Unsupported(Exception):
    """This surface cannot be cut into its patches; the message says why. `surface` names the
    surface at fault (its meshc name), when one is."""

    def __init__(self, message, surface=None):
        super().__init__(message)
        self.surface = surface


@dataclass
class Patch:
    # the face's gmsh tag now, its four corner points, its grid (intervals along sides 0, 1)
    face: int
    corners: list
    grid: tuple


@dataclass
class Patched:
    # the surface's tag as read, its scheme, its patches and its cuts' pieces:
    # per cut (label, [(tag now, intervals)], intervals in all)
    surface: int
    scheme: str
    patches: list = field(default_factory=list)
    cuts: list = field(default_factory=list)


def key(node):
    """A node spec as a hashable key."""
    if "vertex" in node:
        return ("v", node["vertex"])
    if "curve" in node:
        return ("c", node["curve"], node["node"])
    if "cut" in node:
        return ("k", node["cut"], node["node"])
    return ("o",)


def node_text(node):
    """A node spec in gmsh's words: `gmsh point 4`, `node 2 of gmsh curve 7`, `node 1 of cut 0`."""
    if "vertex" in node:
        return f"gmsh point {node['vertex'][1:]}"
    if "curve" in node:
        return f"node {node['node']} of gmsh curve {node['curve'][1:]}"
    if "cut" in node:
        return f"node {node['node']} of cut {node['cut']}"
    return "the centre"


def triangle_layout(surface):
    """The triangle primitive's three quads (meshc's `triangle_quads`, docs/json.md) as cuts and
    patches, in submap form: spoke k from side k's split point to the centre, quad k at corner
    k (corner k, split k, centre, split k - 1)."""
    corners, quads = surface["corners"], surface["triangle_quads"]
    splits, spokes = quads["splits"], quads["spokes"]
    centre = {"centre": True}
    cuts = [{"from": splits[k], "to": centre, "intervals": spokes[k], "nodes": None} for k in range(3)]
    patches = [{"corners": [corners[k], splits[k], centre, splits[k - 1]], "grid": (spokes[k - 1], spokes[k])}
               for k in range(3)]
    return cuts, patches


def submap_layout(surface):
    cuts = [{"from": c["from"], "to": c["to"], "intervals": c["intervals"], "nodes": c.get("nodes")}
            for c in surface["cuts"]]
    patches = [{"corners": p["corners"], "grid": (p["sides"][0]["intervals"], p["sides"][1]["intervals"])}
               for p in surface["patches"]]
    return cuts, patches


def wanted(conv, answer):
    """Surfaces to cut into patches: name -> (scheme, cuts, patches), and notes on those that
    keep the unstructured path."""
    out, notes = {}, []
    for s in answer.get("surfaces", []):
        tag = int(s["name"][1:])
        if s["scheme"] == "submap":
            if "patches" not in s:
                # meshc's own words: `submapped, but ...: gmsh meshes it unstructured`
                notes.append(f"surface {tag}: {s.get('no_patches', 'submapped, but meshc cut it into no patches')}")
                continue
            out[s["name"]] = ("submap", *submap_layout(s))
        elif s["scheme"] == "triangle":
            if "triangle_quads" not in s:
                notes.append(f"surface {tag}: a triangle, but with a hole or a cut meshc gives it no three "
                             "quads: meshed unstructured")
                continue
            out[s["name"]] = ("triangle", *triangle_layout(s))
    return out, notes


class Geometry:
    """Where meshc's nodes are on the model as read."""

    def __init__(self, conv, answer):
        self.conv = conv
        self.counts = {c["name"]: c["intervals"] for c in answer.get("curves", [])}
        self.sampled = {}
        lo, hi = [math.inf] * 3, [-math.inf] * 3
        for _, p in gmsh.model.getEntities(0):
            x = gmsh.model.getValue(0, p, [])
            lo = [min(a, b) for a, b in zip(lo, x)]
            hi = [max(a, b) for a, b in zip(hi, x)]
        self.size = max((b - a for a, b in zip(lo, hi)), default=1.0) or 1.0
        self.eps = TOLERANCE * self.size

    def samples(self, name):
        tag = tag_of(self.conv, name)
        if tag not in self.sampled:
            self.sampled[tag] = along(tag)
        return self.sampled[tag]

    def curve_node(self, name, k):
        _, kind, coef = self.conv.transfinite.get(int(name[1:]), (0, "Progression", 1.0))
        if kind != "Progression" or abs(coef - 1.0) > 1e-12:
            raise Unsupported(f"gmsh curve {name[1:]} has a {kind.lower()} {coef}: its nodes are not where "
                              "a cut through them must end")
        ts, _, cum = self.samples(name)
        n = self.counts[name]
        target = cum[-1] * k / n
        i = min(max(int(np.searchsorted(cum, target)) - 1, 0), len(cum) - 2)
        f = (target - cum[i]) / (cum[i + 1] - cum[i]) if cum[i + 1] > cum[i] else 0.0
        return list(gmsh.model.getValue(1, tag_of(self.conv, name), [float(ts[i] + f * (ts[i + 1] - ts[i]))]))

    def vertex(self, name):
        return list(gmsh.model.getValue(0, tag_of(self.conv, name), []))


def project(face, x, eps, what):
    """`x` moved onto the face, or Unsupported when it lands outside the face."""
    closest, uv = gmsh.model.getClosestPoint(2, face, x)
    if not gmsh.model.isInside(2, face, list(uv), parametric=True):
        raise Unsupported(f"{what} projects outside the face")
    return list(closest)


def place(geometry, face, cuts, patches):
    """Every node the cuts go through and every corner, in space: key -> point, and per cut its
    points from `from` to `to` (interior nodes projected onto the face)."""
    at = {}

    def where(node):
        k = key(node)
        if k in at:
            return at[k]
        if "vertex" in node:
            at[k] = geometry.vertex(node["vertex"])
        elif "curve" in node:
            at[k] = geometry.curve_node(node["curve"], node["node"])
        elif "cut" in node:
            raise Unsupported(f"cut {node['cut']} is used before it is placed")
        return at.get(k)

    lines = []
    for c in cuts:
        a = where(c["from"])
        if "centre" in c["to"] and key(c["to"]) not in at:
            ends = [where(x["from"]) for x in cuts]
            mean = [sum(p[d] for p in ends) / len(ends) for d in range(3)]
            at[key(c["to"])] = project(face, mean, geometry.eps, "the triangle's centre")
        b = where(c["to"])
        n = c["intervals"]
        if c["nodes"] and len(c["nodes"]) == n + 1:
            inner = c["nodes"][1:-1]
        else:
            inner = [[a[d] + (b[d] - a[d]) * t / n for d in range(3)] for t in range(1, n)]
        points = [a] + [project(face, x, geometry.eps, f"a node of the cut from {node_text(c['from'])}") for x in inner] + [b]
        if gmsh.model.getType(2, face) != "Plane":
            # The cut is a line or spline through its nodes: on a curved face it must still lie
            # on the face for the fragment to split it, checked halfway between nodes.
            for x, y in zip(points, points[1:]):
                mid = [(u + v) / 2 for u, v in zip(x, y)]
                on, _ = gmsh.model.getClosestPoint(2, face, mid)
                if math.dist(on, mid) > geometry.eps * 10:
                    raise Unsupported(f"the face is curved ({gmsh.model.getType(2, face)}) and a cut through "
                                      f"meshc's nodes leaves it by {math.dist(on, mid):.3g}")
        lines.append(points)
        index = len(lines) - 1
        for m, x in enumerate(points[1:-1], start=1):
            at[("k", index, m)] = x
    for p in patches:
        for node in p["corners"]:
            if where(node) is None:
                raise Unsupported(f"patch corner {node_text(node)} is not a node meshc placed")
    return at, lines


def off_line(points):
    a, b = points[0], points[-1]
    ab = [y - x for x, y in zip(a, b)]
    length2 = sum(v * v for v in ab) or 1.0
    worst = 0.0
    for p in points[1:-1]:
        t = sum((q - x) * v for q, x, v in zip(p, a, ab)) / length2
        worst = max(worst, math.dist(p, [x + t * v for x, v in zip(a, ab)]))
    return worst


def add_cut(points, tags, k_from, k_to, eps):
    """The cut's OCC curve through its points (a line when they are collinear)."""
    ends = []
    for k, x in ((k_from, points[0]), (k_to, points[-1])):
        if k not in tags:
            tags[k] = gmsh.model.occ.addPoint(*x)
        ends.append(tags[k])
    if off_line(points) <= eps:
        return gmsh.model.occ.addLine(*ends)
    inner = [gmsh.model.occ.addPoint(*x) for x in points[1:-1]]
    return gmsh.model.occ.addSpline([ends[0], *inner, ends[1]])


def along(tag):
    """Dense points along a curve with their parameters and cumulative lengths (numpy arrays;
    `apply.along`'s samples)."""
    lo, hi = gmsh.model.getParametrizationBounds(1, tag)
    ts = np.linspace(lo[0], hi[0], DENSE + 1)
    pts = np.asarray(gmsh.model.getValue(1, tag, ts.tolist()), dtype=float).reshape(-1, 3)
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    return ts, pts, cum


def fraction_of(samples, point):
    """Where along a sampled curve a point lies (fraction of its length) and how far off it is
    (`apply.fraction_of`, with numpy: a curve has 4096 samples)."""
    _, pts, cum = samples
    a = pts[:-1]
    ab = pts[1:] - a
    length2 = (ab * ab).sum(axis=1)
    p = np.asarray(point, dtype=float)
    t = np.where(length2 > 0, ((p - a) * ab).sum(axis=1) / np.where(length2 > 0, length2, 1), 0.0).clip(0, 1)
    d = np.linalg.norm(a + t[:, None] * ab - p, axis=1)
    i = int(d.argmin())
    return float((cum[i] + t[i] * (cum[i + 1] - cum[i])) / cum[-1]), float(d[i])


def found_point(x, eps):
    found = gmsh.model.getEntitiesInBoundingBox(x[0] - eps, x[1] - eps, x[2] - eps,
                                                x[0] + eps, x[1] + eps, x[2] + eps, 0)
    return found[0][1] if len(found) == 1 else None


def split(conv, answer, reopen):
    """Cut every submapped and triangle surface of `answer` into its patches (module docs).
    Returns (the `Patched` surfaces, notes). `reopen()` reads the model again as it was (used
    when the cut model cannot be matched back). `conv` is updated: every entity's tag now, the
    split curves' pieces in `conv.pieces`, a patched surface named by its first patch face."""
    todo, notes = wanted(conv, answer)
    if not todo:
        return [], notes
    why = None
    if not is_occ(conv):
        why = "the bridge cuts faces only in OpenCASCADE models (STEP, BREP, SetFactory(\"OpenCASCADE\"))"
    elif node_corners(answer):
        why = "maps with corners on mesh nodes split the model too (one split at a time)"
    elif conv.pieces:
        why = "the model's curves were split already"
    if why:
        for name in todo:
            notes.append(f"surface {name[1:]}: {todo[name][0]} not cut into patches: {why}; meshed unstructured")
        return [], notes
    geometry = Geometry(conv, answer)
    placed = {}
    for name, (scheme, cuts, patches) in todo.items():
        try:
            placed[name] = (scheme, cuts, patches, *place(geometry, tag_of(conv, name), cuts, patches))
        except Unsupported as e:
            notes.append(f"surface {name[1:]}: {scheme} not cut into patches: {e}; meshed unstructured")
    if not placed:
        return [], notes
    saved = dict(conv.entities)
    while placed:
        try:
            return _fragment(conv, geometry, placed), notes
        except Exception as e:  # Unsupported, or gmsh's bare Exception on the cut model
            conv.entities.clear()
            conv.entities.update(saved)
            conv.pieces.clear()
            reopen()
            # Without the surface at fault the others may still be cut; with none named, give up.
            at_fault = [e.surface] if getattr(e, "surface", None) in placed else list(placed)
            for name in at_fault:
                notes.append(f"surface {name[1:]}: {placed[name][0]} not cut into patches: {e}; "
                             "the split was undone, meshed unstructured")
                del placed[name]
    return [], notes


def _fragment(conv, geometry, placed):
    eps = geometry.eps
    # Before: what every converted face, point and curve is, to find them again.
    faces_before = {}
    for s in conv.surfaces:
        tag = conv.entities[f"s{s}"][1]
        faces_before[f"s{s}"] = (gmsh.model.occ.getMass(2, tag), gmsh.model.occ.getCenterOfMass(2, tag))
    point_names = {t: name for name, (d, t) in conv.entities.items() if d == 0}
    curve_names = {t: name for name, (d, t) in conv.entities.items() if d == 1}
    old_points = {t: gmsh.model.getValue(0, t, []) for t in point_names}
    for t in curve_names:
        if t not in geometry.sampled:
            geometry.sampled[t] = along(t)
    # The split nodes of every boundary curve: where cuts end and patches have corners.
    splits = {}
    for _, cuts, patches, _, _ in placed.values():
        for node in [c[e] for c in cuts for e in ("from", "to")] + [n for p in patches for n in p["corners"]]:
            if "curve" in node:
                splits.setdefault(node["curve"], set()).add(node["node"])
    point_tags, tools, labels = {}, [], []
    for name, (scheme, cuts, patches, at, lines) in placed.items():
        for k, (c, points) in enumerate(zip(cuts, lines)):
            ends = [(name, *key(c["from"])), (name, *key(c["to"]))]
            if math.dist(points[0], points[-1]) <= eps * 10:
                raise Unsupported(f"cut {k} of gmsh surface {name[1:]} starts where it ends", name)
            try:
                tools.append((1, add_cut(points, point_tags, ends[0], ends[1], eps)))
            except Exception as e:  # gmsh raises a bare Exception with its own message
                raise Unsupported(f"gmsh could not make cut {k} of gmsh surface {name[1:]}: {e}", name)
            labels.append((name, k))
    top = max(d for d, _ in gmsh.model.getEntities())
    objects = gmsh.model.occ.getEntities(top)
    try:
        _, mapping = gmsh.model.occ.fragment(objects, tools)
        gmsh.model.occ.synchronize()
    except Exception as e:  # gmsh raises a bare Exception with its own message
        raise Unsupported(f"gmsh's fragment failed: {e}")
    cut_pieces = dict(zip(labels, mapping[len(objects):]))
    # Points by position.
    for old, name in point_names.items():
        tag = found_point(old_points[old], eps * 10)
        if tag is None:
            raise Unsupported(f"gmsh point {old} not found after the split")
        conv.entities[name] = (0, tag)
    # Faces: unchanged ones by area and centre of mass; patch faces by their corners.
    now_faces = gmsh.model.getEntities(2)
    measures = {t: (gmsh.model.occ.getMass(2, t), gmsh.model.occ.getCenterOfMass(2, t)) for _, t in now_faces}
    used = set()
    for name, (mass, centre) in faces_before.items():
        if name in placed:
            continue
        # A face beside a cut boundary curve is rebuilt by the fragment, which can move its
        # area and centre a little (5e-6 of its area seen on a B-spline face of tutorial t20).
        match = sorted((math.dist(c, centre), t) for t, (m, c) in measures.items()
                       if abs(m - mass) <= 1e-4 * mass and math.dist(c, centre) <= 1e-4 * geometry.size and t not in used)
        match = [t for _, t in match[:1]]
        if not match:
            near = min(((abs(m - mass) / mass, math.dist(c, centre), t) for t, (m, c) in measures.items()), default=None)
            raise Unsupported(f"gmsh surface {name[1:]} not found after the split (nearest: {near})")
        used.add(match[0])
        conv.entities[name] = (2, match[0])
    corners_of = {t: {abs(p) for _, p in gmsh.model.getBoundary([(2, t)], combined=False, oriented=False, recursive=True)}
                  for t in measures}
    out = []
    for name, (scheme, cuts, patches, at, lines) in placed.items():
        surface = Patched(int(name[1:]), scheme)
        area = 0.0
        for p in patches:
            points = [found_point(at[key(n)], eps * 10) for n in p["corners"]]
            if None in points:
                raise Unsupported(f"a corner of a patch of gmsh surface {name[1:]} not found after the split", name)
            mean = [sum(at[key(n)][d] for n in p["corners"]) / 4 for d in range(3)]
            match = sorted((math.dist(measures[t][1], mean), t) for t in measures
                           if t not in used and set(points) <= corners_of[t])
            if not match:
                raise Unsupported(f"no face of gmsh surface {name[1:]} has the corners of its patch {p['grid'][0]} x {p['grid'][1]}", name)
            face = match[0][1]
            used.add(face)
            area += measures[face][0]
            surface.patches.append(Patch(face, points, tuple(p["grid"])))
        if abs(area - faces_before[name][0]) > 1e-6 * faces_before[name][0]:
            raise Unsupported(f"the patches of gmsh surface {name[1:]} do not tile it (area {area:.6g} of {faces_before[name][0]:.6g})", name)
        conv.entities[name] = (2, surface.patches[0].face)
        for k, (c, points) in enumerate(zip(cuts, lines)):
            pieces = []
            for _, t in cut_pieces[(name, k)]:
                ends = [gmsh.model.getValue(0, abs(p), []) for _, p in
                        gmsh.model.getBoundary([(1, t)], combined=False, oriented=False)]
                index = [min(range(len(points)), key=lambda i: math.dist(points[i], x)) for x in ends]
                if len(index) != 2 or any(math.dist(points[i], x) > eps * 100 for i, x in zip(index, ends)):
                    raise Unsupported(f"a piece of a cut of gmsh surface {name[1:]} does not end on its nodes", name)
                pieces.append((t, abs(index[1] - index[0])))
            surface.cuts.append((f"cut {k} of surface {name[1:]}", pieces, c["intervals"]))
        out.append(surface)
    _find_curves(conv, geometry, curve_names, splits, cut_pieces)
    return out


def _find_curves(conv, geometry, curve_names, splits, cut_pieces):
    """Every old curve's tag now, or its pieces with their counts (conv.pieces)."""
    on_cut = {abs(t) for pieces in cut_pieces.values() for _, t in pieces}
    on = {old: [] for old in curve_names}
    boxes = {}
    for old in curve_names:
        _, pts, cum = geometry.sampled[old]
        e = 1e-5 * (1 + cum[-1])
        boxes[old] = list(zip(pts.min(axis=0) - e, pts.max(axis=0) + e))
    for _, t in gmsh.model.getEntities(1):
        if t in on_cut:
            continue
        lo, hi = gmsh.model.getParametrizationBounds(1, t)
        mid = gmsh.model.getValue(1, t, [(lo[0] + hi[0]) / 2])
        for old in curve_names:
            if not all(a <= x <= b for x, (a, b) in zip(mid, boxes[old])):
                continue
            f, off = fraction_of(geometry.sampled[old], mid)
            if off <= 1e-5 * (1 + geometry.sampled[old][2][-1]):
                on[old].append((t, f))
                break
    for old, name in curve_names.items():
        found = on[old]
        if len(found) == 1:
            conv.entities[name] = (1, found[0][0])
            continue
        if name not in splits or name not in geometry.counts:
            raise Unsupported(f"gmsh curve {old} not found after the split")
        n = geometry.counts[name]
        cuts = sorted({0, n, *splits[name]})
        if len(found) != len(cuts) - 1:
            raise Unsupported(f"gmsh curve {old} is in {len(found)} pieces after the split, not {len(cuts) - 1}")
        pieces = []
        for t, f in found:
            k = f * n
            a, b = next((a, b) for a, b in zip(cuts, cuts[1:]) if a <= k <= b)
            pieces.append((t, b - a))
        conv.entities[name] = (1, pieces[0][0])
        conv.pieces[name] = pieces


def constrain(patched):
    """After `apply.apply`: every cut piece's count, every patch transfinite on its corners and
    recombined."""
    for surface in patched:
        for _, pieces, _ in surface.cuts:
            for t, n in pieces:
                gmsh.model.mesh.setTransfiniteCurve(t, n + 1)
        for p in surface.patches:
            gmsh.model.mesh.setRecombine(2, p.face)
            gmsh.model.mesh.setTransfiniteSurface(p.face, "Left", p.corners)


def check(patched, run, surface_mesh, curve_edges):
    """After meshing: per patched surface its patches' meshes (surface tag as read -> list of
    (Patch, SurfaceMesh)), the mismatches (entity, expected, got), and the surface's total in
    `run.surfaces` (every patch's elements together)."""
    meshes, mismatches = {}, []
    for surface in patched:
        rows = [(p, surface_mesh(p.face)) for p in surface.patches]
        meshes[surface.surface] = rows
        for k, (p, m) in enumerate(rows):
            if not m.structured or m.grid != tuple(sorted(p.grid)):
                got = f"{m.grid[0]} x {m.grid[1]} grid" if m.structured else f"{m.quads} quads and {m.others} other elements, not a grid"
                mismatches.append((f"surface {surface.surface} patch {k} (gmsh face {p.face})",
                                   f"a {p.grid[0]} x {p.grid[1]} grid", got))
        for label, pieces, n in surface.cuts:
            got = sum(curve_edges(t) for t, _ in pieces)
            if got != n:
                mismatches.append((label, n, got))
        total = rows[0][1]
        total = type(total)(
            tag=total.tag,
            quads=sum(m.quads for _, m in rows),
            others=sum(m.others for _, m in rows),
            structured=False,
            grid=None,
            min_sj=min(m.min_sj for _, m in rows),
            nodes=sum(m.nodes for _, m in rows),
        )
        run.surfaces[surface.surface] = total
    return meshes, mismatches
