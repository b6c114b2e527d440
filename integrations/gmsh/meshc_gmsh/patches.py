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
  split points projected onto the face (the same quads as the `.geo` export, docs/gmsh.md;
  on a curved face, for a triangle pinned from (u, v), their mean in (u, v), `place`).
- On a curved face (any gmsh type but `Plane`: cylinders, cones, spheres, tori, B-spline
  faces) meshc laid the cut nodes out in space, off the face, and a line or spline through
  them leaves it. There the cuts are laid out in the face's parameters (u, v) (`place`): the
  ends from their boundary curve or point (`reparametrizeOnSurface`), meshc's interior nodes
  by their closest points on the face, a spoke's evenly between its ends in (u, v); the cut is
  the smooth (Catmull-Rom) path in (u, v) through its nodes, mapped onto the face
  (`getValue`) at enough points (4 to 64 per interval, more at the ends) that the OCC spline
  through them stays within 1e-6 of the model's size of the face (`on_face`), so the
  fragment splits the face along it. The nodes are among those points, so every cut ends
  exactly on the nodes of the cuts it meets. A periodic face is taken as it is: its (u, v)
  are those of its own boundary (with its seam split, the default, a full cylinder or cone
  is two faces, each without a seam inside it); a path that leaves the face's parameter
  domain is a fallback, as below.
- `occ.fragment` of the model's top-dimensional entities with every cut curve at once splits
  the faces and the boundary curves the cuts end on (a neighbouring face's too, so the mesh
  stays conformal). Everything is found again afterwards: unchanged faces by area and centre
  of mass, patch faces by their four corners, points by position, curve pieces by where their
  midpoints lie on the old curves (a degenerate edge, at a pole or an apex, is none), cut
  pieces through the fragment's map; every piece gets its share of the count (the nodes
  between its ends).
- A surface that cannot be cut (not OpenCASCADE, a curve with a progression or bump, a node
  projecting outside the face, a cut on a curved face leaving it, a curve without end points)
  keeps the unstructured path with a note naming the face; when the cut model cannot be
  matched back the split is undone (the model read again) and the surfaces at fault (named,
  or those cut beside a face the fragment rebuilt, else the curved ones first) are meshed
  unstructured, with the reason, and the others cut again. A patch of a curved face that
  gmsh meshes below minSJ 0.3 has its interior nodes moved first, the grid the same
  (`polish`). A patch that meshes with an
  inverted element (gmsh's minSJ <= 0), or on a curved face below minSJ 0.2 (the bar maps are
  held to on the real face, `quality.py`), has its surface meshed unstructured by the
  bridge's next round (`cli.run`), with a note: the model is read again and cut without it,
  meshc's answer and the real faces' outcome kept (they do not depend on the cuts), every
  other surface's placed cuts too (`split`'s `memo`).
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
    surface at fault (its meshc name), or lists those that may be, when it is known."""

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
    # on a curved CAD face: its cuts laid out in the face's (u, v) by the bridge
    curved: bool = False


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

    def curve_param(self, name, k):
        """Node k of curve `name` as (gmsh tag, parameter on the curve)."""
        _, kind, coef = self.conv.transfinite.get(int(name[1:]), (0, "Progression", 1.0))
        if kind != "Progression" or abs(coef - 1.0) > 1e-12:
            raise Unsupported(f"gmsh curve {name[1:]} has a {kind.lower()} {coef}: its nodes are not where "
                              "a cut through them must end")
        ts, _, cum = self.samples(name)
        n = self.counts[name]
        target = cum[-1] * k / n
        i = min(max(int(np.searchsorted(cum, target)) - 1, 0), len(cum) - 2)
        f = (target - cum[i]) / (cum[i + 1] - cum[i]) if cum[i + 1] > cum[i] else 0.0
        return tag_of(self.conv, name), float(ts[i] + f * (ts[i + 1] - ts[i]))

    def curve_node(self, name, k):
        tag, t = self.curve_param(name, k)
        return list(gmsh.model.getValue(1, tag, [t]))

    def node_uv(self, node, face, x):
        """The parameters (u, v) on `face` of a boundary node at `x`: the boundary entity's own
        reparametrization on the face (right on either side of a periodic face's parameter
        range), or the closest point's when gmsh cannot reparametrize it there."""
        try:
            if "vertex" in node:
                uv = gmsh.model.reparametrizeOnSurface(0, tag_of(self.conv, node["vertex"]), [], face)
            else:
                tag, t = self.curve_param(node["curve"], node["node"])
                uv = gmsh.model.reparametrizeOnSurface(1, tag, [t], face)
            uv = in_bounds(face, [float(uv[0]), float(uv[1])])
            if math.dist(gmsh.model.getValue(2, face, uv), x) <= self.eps * 10:
                return uv
        except Exception:  # gmsh raises a bare Exception when it cannot
            pass
        _, uv = gmsh.model.getClosestPoint(2, face, x)
        return [float(uv[0]), float(uv[1])]

    def vertex(self, name):
        return list(gmsh.model.getValue(0, tag_of(self.conv, name), []))


def project(face, x, eps, what):
    """`x` moved onto the face, or Unsupported when it lands outside the face."""
    closest, uv = gmsh.model.getClosestPoint(2, face, x)
    if not gmsh.model.isInside(2, face, list(uv), parametric=True):
        raise Unsupported(f"{what} projects outside the face")
    return list(closest)


def inside_uv(face, uv):
    """`uv` on the face, or shifted by a turn in u or v (a periodic face's parameters), or None."""
    for du, dv in ((0, 0), (TURN, 0), (-TURN, 0), (0, TURN), (0, -TURN)):
        shifted = [uv[0] + du, uv[1] + dv]
        if gmsh.model.isInside(2, face, shifted, parametric=True):
            return shifted
    return None


def in_bounds(face, uv):
    """`uv` shifted by a turn in u or v into the face's parameter bounds when it is outside
    them and the shift brings it in (a point on a periodic face's seam has two parameters; the
    face's own boundary is on one side), else as it is."""
    lo, hi = gmsh.model.getParametrizationBounds(2, face)
    tol = [1e-9 * (1 + h - l) for l, h in zip(lo, hi)]

    def inside(p):
        return all(l - t <= x <= h + t for x, l, h, t in zip(p, lo, hi, tol))

    if inside(uv):
        return uv
    for du, dv in ((TURN, 0), (-TURN, 0), (0, TURN), (0, -TURN)):
        shifted = [uv[0] + du, uv[1] + dv]
        if inside(shifted):
            return shifted
    return uv


TURN = 2 * math.pi
"""The period of a periodic OCC face's angular parameter (cylinders, cones, spheres, tori)."""

DENSE_PER_INTERVAL = (4, 8, 16, 32, 64)
"""Samples per cut interval tried, fewest first, for a cut on a curved face (module docs)."""


def smooth_uv(nodes, m):
    """Points along the uniform Catmull-Rom curve through `nodes` in (u, v), the nodes
    themselves included, and the index of every node among them: `m` points per stretch
    between nodes, four times as many on the first and the last stretch (where the spline's
    end conditions make it least exact)."""
    p = np.asarray(nodes, dtype=float)
    n = len(p) - 1
    ext = np.vstack([2 * p[0] - p[1], p, 2 * p[-1] - p[-2]])
    out, index = [], [0]
    for i in range(n):
        p0, p1, p2, p3 = ext[i], ext[i + 1], ext[i + 2], ext[i + 3]
        k = 4 * m if i in (0, n - 1) else m
        for s in range(k):
            t = s / k
            out.append(0.5 * ((2 * p1) + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t * t
                              + (-p0 + 3 * p1 - 3 * p2 + p3) * t ** 3))
        index.append(index[-1] + k)
    out.append(p[-1])
    return np.asarray(out), index


def on_face(face, uvs, a, b, eps, what):
    """The cut through node parameters `uvs` on a curved face as dense points in space (the
    first and last exactly `a` and `b`), dense enough that the spline through them stays on
    the face: its midpoints between samples, estimated by cubic interpolation of the four
    samples around them, within 10 eps of the face; with the index of every node among them.
    Unsupported when no density does, or when the path leaves the face's parameter domain."""
    worst = None
    for m in DENSE_PER_INTERVAL:
        dense, index = smooth_uv(uvs, m)
        if gmsh.model.isInside(2, face, dense[1:-1].ravel().tolist(), parametric=True) != len(dense) - 2:
            raise Unsupported(f"{what} leaves the face in its parameters")
        pts = np.asarray(gmsh.model.getValue(2, face, dense.ravel().tolist()), dtype=float).reshape(-1, 3)
        pts[0], pts[-1] = a, b
        # the spline's midpoints between samples, estimated by the cubic through the four
        # samples around them (at the ends, through the end's three and a cubic extrapolation)
        ext = np.vstack([3 * pts[0] - 3 * pts[1] + pts[2], pts, 3 * pts[-1] - 3 * pts[-2] + pts[-3]])
        mids = (-ext[:-3] + 9 * ext[1:-2] + 9 * ext[2:-1] - ext[3:]) / 16
        on, _ = gmsh.model.getClosestPoint(2, face, mids.ravel().tolist())
        worst = float(np.linalg.norm(np.asarray(on).reshape(-1, 3) - mids, axis=1).max())
        if worst <= 10 * eps:
            return pts.tolist(), index
    raise Unsupported(f"{what} does not stay on the face ({gmsh.model.getType(2, face)}) within "
                      f"{10 * eps:.3g}: {worst:.3g} off with {DENSE_PER_INTERVAL[-1]} samples per interval")


def place(geometry, face, cuts, patches, uv_centre=False):
    """Every node the cuts go through and every corner, in space: key -> point; per cut its
    nodes' points from `from` to `to` (interior nodes on the face); and per cut the points the
    OCC curve goes through (None: its nodes; on a curved face the dense points of `on_face`).

    On a plane the interior nodes are meshc's projected onto the face. On a curved face
    everything is laid out in the face's parameters (u, v): a boundary node's from its curve or
    point (`reparametrizeOnSurface`), meshc's interior nodes by their closest points; a
    triangle's spokes, which meshc gives no nodes, evenly between their ends in (u, v), or
    along their chord onto the face when that leaves the face; its centre the split points'
    mean in space onto the face, or their mean in (u, v) when that is off the face. The cut
    is the smooth path in (u, v) through its nodes, mapped onto the face (`getValue`).

    With `uv_centre` (a triangle pinned from the face's (u, v) parametrization, one side of
    which is a point there: a full cone's half, a quarter sphere) the centre is the split
    points' mean in (u, v) first: the face is a rectangle in (u, v) with one side collapsed,
    where the spokes are laid out, and the mean in space onto the face is pulled towards the
    collapsed side (the quarter sphere's centre at latitude 27 degrees, between splits at 0 and
    15: the two spokes to the meridians then meet at more than 180 degrees in the patch at the
    pole)."""
    curved = gmsh.model.getType(2, face) != "Plane"
    at, uvs = {}, {}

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
        else:
            return None
        if curved:
            uvs[k] = geometry.node_uv(node, face, at[k])
        return at[k]

    def uv_of(node):
        where(node)
        return uvs[key(node)]

    lines, shapes = [], []
    for c in cuts:
        a = where(c["from"])
        if "centre" in c["to"] and key(c["to"]) not in at:
            if curved:
                # the mean of the split points in space onto the face, else their mean in
                # (u, v) (which a pole or an apex among the corners distorts); for a triangle
                # pinned from (u, v), the mean in (u, v) first (docs above)
                uv = None
                if uv_centre:
                    ends = [uv_of(x["from"]) for x in cuts]
                    mean_uv = [sum(p[d] for p in ends) / len(ends) for d in range(2)]
                    if gmsh.model.isInside(2, face, mean_uv, parametric=True):
                        uv = mean_uv
                if uv is None:
                    ends = [where(x["from"]) for x in cuts]
                    mean = [sum(p[d] for p in ends) / len(ends) for d in range(3)]
                    _, uv = gmsh.model.getClosestPoint(2, face, mean)
                    uv = inside_uv(face, [float(uv[0]), float(uv[1])])
                if uv is None:
                    ends = [uv_of(x["from"]) for x in cuts]
                    uv = [sum(p[d] for p in ends) / len(ends) for d in range(2)]
                    if not gmsh.model.isInside(2, face, uv, parametric=True):
                        raise Unsupported("the triangle's centre is outside the face, in space and in its parameters")
                uvs[key(c["to"])] = uv
                at[key(c["to"])] = list(gmsh.model.getValue(2, face, uv))
            else:
                ends = [where(x["from"]) for x in cuts]
                mean = [sum(p[d] for p in ends) / len(ends) for d in range(3)]
                at[key(c["to"])] = project(face, mean, geometry.eps, "the triangle's centre")
        b = where(c["to"])
        n = c["intervals"]
        what = f"the cut from {node_text(c['from'])}"
        if math.dist(a, b) <= geometry.eps * 10:
            raise Unsupported(f"cut {len(lines)} starts where it ends")
        if curved:
            ua, ub = uv_of(c["from"]), uvs[key(c["to"])]
            # meshc's interior nodes onto the face; a spoke's (meshc gives it none) evenly
            # between its ends in (u, v), else (when that path leaves the face) evenly along
            # the chord onto the face
            given = c["nodes"] and len(c["nodes"]) == n + 1
            tries = []
            if not given:
                tries.append([[ua[d] + (ub[d] - ua[d]) * t / n for d in range(2)] for t in range(1, n)])
            chord = c["nodes"][1:-1] if given else [[a[d] + (b[d] - a[d]) * t / n for d in range(3)]
                                                    for t in range(1, n)]
            inner = []
            for x in chord:
                _, uv = gmsh.model.getClosestPoint(2, face, x)
                uv = inside_uv(face, [float(uv[0]), float(uv[1])])
                if uv is None:
                    if given:
                        raise Unsupported(f"a node of {what} projects outside the face")
                    break
                inner.append(uv)
            else:
                tries.append(inner)
            for k, inner in enumerate(tries):
                path = [ua] + inner + [ub]
                try:
                    dense, index = on_face(face, path, a, b, geometry.eps, what)
                    break
                except Unsupported:
                    if k == len(tries) - 1:
                        raise
            nodes_uv = path
            # the nodes are dense points too, so the spline passes through them
            points = [a] + [dense[index[t]] for t in range(1, n)] + [b]
            shapes.append(dense)
        else:
            if c["nodes"] and len(c["nodes"]) == n + 1:
                inner = c["nodes"][1:-1]
            else:
                inner = [[a[d] + (b[d] - a[d]) * t / n for d in range(3)] for t in range(1, n)]
            points = [a] + [project(face, x, geometry.eps, f"a node of {what}") for x in inner] + [b]
            shapes.append(None)
        lines.append(points)
        index = len(lines) - 1
        for m, x in enumerate(points[1:-1], start=1):
            at[("k", index, m)] = x
            if curved:
                uvs[("k", index, m)] = nodes_uv[m]
    for p in patches:
        for node in p["corners"]:
            if where(node) is None:
                raise Unsupported(f"patch corner {node_text(node)} is not a node meshc placed")
    return at, lines, shapes


def off_line(points):
    a, b = points[0], points[-1]
    ab = [y - x for x, y in zip(a, b)]
    length2 = sum(v * v for v in ab) or 1.0
    worst = 0.0
    for p in points[1:-1]:
        t = sum((q - x) * v for q, x, v in zip(p, a, ab)) / length2
        worst = max(worst, math.dist(p, [x + t * v for x, v in zip(a, ab)]))
    return worst


def add_cut(points, tags, k_from, k_to, eps, shape=None):
    """The cut's OCC curve through its points, or through `shape` (the dense points on a
    curved face) when given: a line when they are collinear, else a spline."""
    through = shape if shape is not None else points
    ends = []
    for k, x in ((k_from, points[0]), (k_to, points[-1])):
        if k not in tags:
            tags[k] = gmsh.model.occ.addPoint(*x)
        ends.append(tags[k])
    if off_line(through) <= eps:
        return gmsh.model.occ.addLine(*ends)
    inner = [gmsh.model.occ.addPoint(*x) for x in through[1:-1]]
    tag = gmsh.model.occ.addSpline([ends[0], *inner, ends[1]])
    if shape is not None:
        # the dense points are no vertices of the spline: left in the model they would be
        # free points, one of them maybe where a vertex is (a point found twice)
        gmsh.model.occ.remove([(0, t) for t in inner])
    return tag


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


def found_point(x, eps, prefer=None):
    """The one point at `x`; where there are several (a model with two vertices in one place,
    as at the ends of a degenerate edge), `prefer` when it is one of them, else None."""
    found = gmsh.model.getEntitiesInBoundingBox(x[0] - eps, x[1] - eps, x[2] - eps,
                                                x[0] + eps, x[1] + eps, x[2] + eps, 0)
    if len(found) == 1:
        return found[0][1]
    return prefer if prefer is not None and (0, prefer) in found else None


def split(conv, answer, reopen, uncut=None, memo=None):
    """Cut every submapped and triangle surface of `answer` into its patches (module docs).
    Returns (the `Patched` surfaces, notes). `reopen()` reads the model again as it was (used
    when the cut model cannot be matched back). `uncut`: surface tag as read -> why it is not
    to be cut (a patch of it meshed weak before); the surfaces whose cuts cannot be placed or
    whose split fails are added to it. `memo`: surface name -> its `place` (or the Unsupported it raised), kept from an
    earlier call on the same model and answer (`cli.run`'s rounds), filled in. `conv` is
    updated: every entity's tag
    now, the split curves' pieces in `conv.pieces`, a patched surface named by its first patch
    face."""
    todo, notes = wanted(conv, answer)
    for s, why in sorted((uncut or {}).items()):
        name = f"s{s}"
        if name in todo:
            notes.append(f"surface {s}: {todo[name][0]} not cut into patches: {why}; meshed unstructured")
            del todo[name]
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
        if memo is not None and name in memo:
            got = memo[name]
        else:
            try:
                # a triangle pinned on three vertices from its (u, v) parametrization (`uv.py`)
                pinned = scheme == "triangle" and len(conv.forced.get(int(name[1:]), ())) == 3
                got = place(geometry, tag_of(conv, name), cuts, patches, uv_centre=pinned)
            except Unsupported as e:
                got = e
            if memo is not None:
                memo[name] = got
        if isinstance(got, Unsupported):
            notes.append(f"surface {name[1:]}: {scheme} not cut into patches: {got}; meshed unstructured")
            if uncut is not None:
                uncut[int(name[1:])] = str(got)  # the same cuts would fail again
        else:
            placed[name] = (scheme, cuts, patches, *got)
    if not placed:
        return [], notes
    saved = dict(conv.entities)
    failed = 0
    while placed:
        try:
            return _fragment(conv, geometry, placed), notes
        except Exception as e:  # Unsupported, or gmsh's bare Exception on the cut model
            conv.entities.clear()
            conv.entities.update(saved)
            conv.pieces.clear()
            reopen()
            failed += 1
            at_fault = suspects(placed, getattr(e, "surface", None))
            for name in at_fault:
                notes.append(f"surface {name[1:]}: {placed[name][0]} not cut into patches: {e}; "
                             "the split was undone, meshed unstructured")
                if uncut is not None:
                    uncut[int(name[1:])] = f"{e}; the split was undone"  # not tried again
                del placed[name]
            if failed >= CURVED_RETRIES:
                # each retry is a fragment of the whole model: after a few, the curved faces
                # left (whose cuts are the ones that fail) are given up together
                for name, (scheme, *_, shapes) in list(placed.items()):
                    if any(x is not None for x in shapes):
                        why = f"{failed} splits failed before it (the curved faces left are given up together)"
                        notes.append(f"surface {name[1:]}: {scheme} not cut into patches: {why}; meshed unstructured")
                        if uncut is not None:
                            uncut[int(name[1:])] = why
                        del placed[name]
    return [], notes


CURVED_RETRIES = 3
"""After this many failed splits, the curved faces not yet at fault are meshed unstructured too."""


def suspects(placed, named):
    """The surfaces to leave uncut after a failed split: those at fault when they are named;
    else the curved ones (their cuts are splines on the face, the planar ones' exact lines), the
    later half of them when all are curved, so that the others may still be cut; else all."""
    named = [x for x in (named if isinstance(named, list) else [named]) if x in placed]
    if named:
        return named
    curved = [name for name, (*_, shapes) in placed.items() if any(x is not None for x in shapes)]
    if curved and len(curved) < len(placed):
        return curved
    if len(curved) > 1:
        return curved[len(curved) // 2:]
    return list(placed)


def _fragment(conv, geometry, placed):
    eps = geometry.eps
    # Before: what every converted face, point and curve is, to find them again.
    faces_before, bounds = {}, {}
    for s in conv.surfaces:
        tag = conv.entities[f"s{s}"][1]
        faces_before[f"s{s}"] = (gmsh.model.occ.getMass(2, tag), gmsh.model.occ.getCenterOfMass(2, tag))
        bounds[f"s{s}"] = {abs(t) for _, t in gmsh.model.getBoundary([(2, tag)], combined=False, oriented=False)}
    point_names = {t: name for name, (d, t) in conv.entities.items() if d == 0}
    curve_names = {t: name for name, (d, t) in conv.entities.items() if d == 1}
    old_points = {t: gmsh.model.getValue(0, t, []) for t in point_names}
    for t in curve_names:
        if t not in geometry.sampled:
            geometry.sampled[t] = along(t)
    # The split nodes of every boundary curve: where cuts end and patches have corners.
    splits = {}
    for _, cuts, patches, _, _, _ in placed.values():
        for node in [c[e] for c in cuts for e in ("from", "to")] + [n for p in patches for n in p["corners"]]:
            if "curve" in node:
                splits.setdefault(node["curve"], set()).add(node["node"])
    point_tags, tools, labels = {}, [], []
    for name, (scheme, cuts, patches, at, lines, shapes) in placed.items():
        for k, (c, points, shape) in enumerate(zip(cuts, lines, shapes)):
            ends = [(name, *key(c["from"])), (name, *key(c["to"]))]
            if math.dist(points[0], points[-1]) <= eps * 10:
                raise Unsupported(f"cut {k} of gmsh surface {name[1:]} starts where it ends", name)
            try:
                tools.append((1, add_cut(points, point_tags, ends[0], ends[1], eps, shape)))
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
        tag = found_point(old_points[old], eps * 10, old)
        if tag is None:
            raise Unsupported(f"gmsh point {old} not found after the split")
        conv.entities[name] = (0, tag)
    # Faces: unchanged ones by area and centre of mass; patch faces by their corners.
    now_faces = gmsh.model.getEntities(2)
    measures = {t: (gmsh.model.occ.getMass(2, t), gmsh.model.occ.getCenterOfMass(2, t)) for _, t in now_faces}
    used, lost = set(), []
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
            lost.append((name, near))
            continue
        used.add(match[0])
        conv.entities[name] = (2, match[0])
    if lost:
        # the fragment rebuilt them: the surfaces cut beside any of them are at fault
        beside = [p for p in placed if any(bounds[p] & bounds[name] for name, _ in lost)] or None
        name, near = lost[0]
        more = f" (and {len(lost) - 1} more)" if len(lost) > 1 else ""
        raise Unsupported(f"gmsh surface {name[1:]}{more} not found after the split (nearest: {near})", beside)
    corners_of = {t: {abs(p) for _, p in gmsh.model.getBoundary([(2, t)], combined=False, oriented=False, recursive=True)}
                  for t in measures}
    out = []
    for name, (scheme, cuts, patches, at, lines, shapes) in placed.items():
        surface = Patched(int(name[1:]), scheme, curved=any(x is not None for x in shapes))
        area = 0.0
        for p in patches:
            points = [found_point(at[key(n)], eps * 10, conv.entities[n["vertex"]][1] if "vertex" in n else None)
                      for n in p["corners"]]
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
        # OpenCASCADE integrates a curved face's area to about 1e-5 of it (6e-6 seen on a
        # sphere's octant cut in three), a plane's exactly
        share = 1e-6 if gmsh.model.getType(2, surface.patches[0].face) == "Plane" else 1e-4
        if abs(area - faces_before[name][0]) > share * faces_before[name][0]:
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
        ends = np.asarray(gmsh.model.getValue(1, t, [lo[0], (lo[0] + hi[0]) / 2, hi[0]])).reshape(-1, 3)
        if np.linalg.norm(ends - ends[0], axis=1).max() <= geometry.eps:
            continue  # a degenerate edge (a sphere's or a cone's pole): no piece of any curve
        mid = ends[1].tolist()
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


POLISH_BELOW = 0.3
"""A patch on a curved face whose gmsh minSJ is below this has its interior nodes moved
(`polish`)."""


def polish(patched):
    """After the 2D mesh, before any 3D mesh: every patch of a curved face (`Patched.curved`)
    whose gmsh minSJ is below POLISH_BELOW has its interior nodes moved, one at a time, each
    where the worst gmsh minSJ of its quads is highest: a compass search in the face's tangent
    plane (steps from half its mean edge down to 1/256 of it, `getClosestPoint` back onto the
    face, kept inside it), a few sweeps until none moves. gmsh's transfinite mesher lays the
    nodes out by interpolation in the face's (u, v), where an apex or a pole (a corner of a
    full cone's or a quarter sphere's patch) is one point for a whole side: the quads around it
    come out skewed (the cone's apex patch 0.212), which moving the nodes mends. The grid is
    the same (no element changes, boundary and cut nodes stay). Returns (surface tag as read,
    patch index, grid, minSJ before, after) per patch moved."""
    out = []
    for surface in patched:
        if not surface.curved:
            continue
        for k, p in enumerate(surface.patches):
            got = _polish_face(p.face)
            if got is not None:
                out.append((surface.surface, k, p.grid, *got))
    return out


POLISH_SWEEPS = 6
"""At most this many sweeps over a patch's interior nodes (`polish`)."""

POLISH_FINEST = 256
"""The compass search's last step is the node's mean edge over this (`polish`)."""


def _polish_face(face):
    types, elements, nodes = gmsh.model.mesh.getElements(2, face)
    tags = [int(e) for t, es in zip(types, elements) for e in es]
    if not tags:
        return None
    before = float(min(gmsh.model.mesh.getElementQualities(tags, "minSJ")))
    if before >= POLISH_BELOW:
        return None
    conn = {}
    for t, es, ns in zip(types, elements, nodes):
        k = len(ns) // len(es)
        for i, e in enumerate(es):
            conn[int(e)] = [int(x) for x in ns[k * i:k * i + k]]
    inner, _, _ = gmsh.model.mesh.getNodes(2, face, includeBoundary=False, returnParametricCoord=False)
    inner = [int(x) for x in inner]
    holding = {v: [] for v in inner}
    for e, ns in conn.items():
        for v in ns:
            if v in holding:
                holding[v].append(e)

    def node(v):
        got = gmsh.model.mesh.getNode(v)
        return [float(x) for x in got[0]], [float(x) for x in got[1]]

    def worst(v):
        return min(gmsh.model.mesh.getElementQualities(holding[v], "minSJ"))

    def put(v, point):
        """Node v at `point` moved onto the face, if that is inside it: its place, else None
        (the node is not moved)."""
        on, uv = gmsh.model.getClosestPoint(2, face, point)
        if not gmsh.model.isInside(2, face, list(uv), parametric=True):
            return None
        gmsh.model.mesh.setNode(v, list(on), list(uv))
        return [float(x) for x in on], [float(x) for x in uv]

    for _ in range(POLISH_SWEEPS):
        moved = False
        for v in inner:
            base = node(v)
            nb = {u for e in holding[v] for u in conn[e]} - {v}
            h = sum(math.dist(base[0], node(u)[0]) for u in nb) / len(nb) if nb else 0.0
            n = np.asarray(gmsh.model.getNormal(face, base[1]), dtype=float)
            if h == 0.0 or not np.linalg.norm(n) > 0:
                continue
            # two tangent directions
            t1 = np.cross(n, (1.0, 0.0, 0.0) if abs(n[0]) < 0.9 * np.linalg.norm(n) else (0.0, 1.0, 0.0))
            t1 /= np.linalg.norm(t1)
            t2 = np.cross(n / np.linalg.norm(n), t1)
            best, step = worst(v), h / 2
            while step > h / POLISH_FINEST:
                improved = False
                for a1, a2 in ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)):
                    cand = put(v, (np.asarray(base[0]) + step * (a1 * t1 + a2 * t2)).tolist())
                    if cand is None:
                        continue
                    q = worst(v)
                    if q > best + 1e-9:
                        best, base, improved, moved = q, cand, True, True
                        break
                    gmsh.model.mesh.setNode(v, base[0], base[1])
                if not improved:
                    step /= 2
        if not moved:
            break
    return before, float(min(gmsh.model.mesh.getElementQualities(tags, "minSJ")))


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
