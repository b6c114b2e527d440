"""meshc's answer applied to the original gmsh model.

In: the loaded gmsh model, its `Conversion`, and the document of `meshc solve --format json`.
Out: meshing constraints on the model (and the list of surfaces set to be mapped, with their
corners and expected grid):

- every converted curve: its old constraints removed, `Transfinite Curve` with the assigned
  intervals + 1 nodes (keeping the progression or bump of a `Transfinite Curve` the model
  already had);
- every converted surface: recombined (quads); a `map` surface with corners on vertices gets
  `Transfinite Surface` on those four points, which gmsh meshes as an i x j grid whose sides
  may be chains of curves;
- a `map` surface with corners on mesh nodes (meshc chooses them only for an explicit `map`
  on a loop of fewer than four usable vertices, like a disk bounded by one circle) needs a gmsh
  point on each corner node. With the OpenCASCADE kernel the bridge splits the curve there
  (`split_at_nodes`): a point at node k of n, at fraction k / n of the curve's length (gmsh
  spaces a uniform transfinite curve's nodes evenly in length), then `occ.fragment` of the
  model with those points; each piece gets its share of the count, so every node stays where
  the uncut curve would put it. With the built-in kernel there is no general split: the
  surface is meshed unstructured with the same counts, and the report says so;
- `submap` and `triangle` surfaces that `patches.py` cut into their patches get those
  constraints from it (`patches.constrain`); `pave` surfaces and the others are meshed
  unstructured (Delaunay, then blossom recombination), which keeps every curve's count;
- with `--dim 3` (`structure_volumes`): a volume whose six faces are all maps on four corners,
  joined like a cube's with opposite sides of equal counts, gets `Transfinite Volume` on its
  eight corners and is recombined (an i x j x k block of hexahedra); every other volume keeps
  gmsh's unstructured 3D mesh, with the reason.
"""

import math
from dataclasses import dataclass

import gmsh

DENSE = 4096
"""Samples along a curve to place a node at a fraction of its length."""


@dataclass
class Mapped:
    # the surface's gmsh tag as the model was read
    surface: int
    corners: list
    # intervals along sides 1 and 2: the grid is i x j quads
    grid: tuple


def tag_of(conv, name):
    return conv.entities[name][1]


def node_corners(answer):
    """Corner nodes of maps with corners on mesh nodes: curve name -> sorted node indices."""
    out = {}
    for surface in answer.get("surfaces", []):
        if surface["scheme"] == "map":
            for c in surface["corners"]:
                if "curve" in c:
                    out.setdefault(c["curve"], set()).add(c["node"])
    return {name: sorted(nodes) for name, nodes in out.items()}


def is_occ(conv):
    occ = {t for _, t in gmsh.model.occ.getEntities(2)}
    return bool(conv.surfaces) and all(s in occ for s in conv.surfaces)


def along(tag):
    """Dense points along a curve with their parameters and cumulative lengths."""
    lo, hi = gmsh.model.getParametrizationBounds(1, tag)
    ts = [lo[0] + (hi[0] - lo[0]) * k / DENSE for k in range(DENSE + 1)]
    flat = gmsh.model.getValue(1, tag, ts)
    pts = [tuple(flat[3 * k : 3 * k + 3]) for k in range(DENSE + 1)]
    cum = [0.0]
    for a, b in zip(pts, pts[1:]):
        cum.append(cum[-1] + math.dist(a, b))
    return ts, pts, cum


def at_length(tag, samples, target):
    ts, _, cum = samples
    i = min(range(DENSE), key=lambda i: 0 if cum[i] <= target <= cum[i + 1] else 1)
    f = (target - cum[i]) / (cum[i + 1] - cum[i]) if cum[i + 1] > cum[i] else 0.0
    return gmsh.model.getValue(1, tag, [ts[i] + f * (ts[i + 1] - ts[i])])


def fraction_of(samples, point):
    """Where along a sampled curve a point lies (fraction of its length) and how far off it is
    (from the nearest segment between samples)."""
    _, pts, cum = samples
    best = (math.inf, 0.0)
    for i in range(len(pts) - 1):
        a, b = pts[i], pts[i + 1]
        ab = [y - x for x, y in zip(a, b)]
        length2 = sum(v * v for v in ab)
        t = 0.0 if length2 == 0 else max(0.0, min(1.0, sum((p - x) * v for p, x, v in zip(point, a, ab)) / length2))
        d = math.dist(point, [x + t * v for x, v in zip(a, ab)])
        if d < best[0]:
            best = (d, cum[i] + t * (cum[i + 1] - cum[i]))
    return best[1] / cum[-1], best[0]


def split_at_nodes(conv, answer):
    """Split each curve holding node corners at those nodes (OpenCASCADE surface models).
    Returns the new point tag of each (curve name, node), or None when the model cannot be
    split, and per split curve its pieces (tag, count). The fragment may renumber any entity,
    so every converted point, curve and surface is found again afterwards: surfaces through
    the fragment's map, points by position, curves by where their midpoints lie."""
    wanted = node_corners(answer)
    if not wanted or not is_occ(conv):
        return None, {}
    top = max(d for d, _ in gmsh.model.getEntities())
    if top != 2:
        return None, {}
    counts = {c["name"]: c["intervals"] for c in answer["curves"]}
    curve_names = {t: name for name, (d, t) in conv.entities.items() if d == 1}
    point_names = {t: name for name, (d, t) in conv.entities.items() if d == 0}
    sampled = {t: along(t) for t in curve_names}
    old_points = {t: gmsh.model.getValue(0, t, []) for t in point_names}
    added = []
    for name, nodes in wanted.items():
        tag, n = conv.entities[name][1], counts[name]
        for k in nodes:
            x, y, z = at_length(tag, sampled[tag], sampled[tag][2][-1] * k / n)
            added.append(((name, k), gmsh.model.occ.addPoint(x, y, z)))
    objects = gmsh.model.occ.getEntities(2)
    _, mapping = gmsh.model.occ.fragment(objects, [(0, p) for _, p in added])
    gmsh.model.occ.synchronize()
    renamed = {}
    for (_, old), new in zip(objects, mapping[: len(objects)]):
        if len(new) != 1:
            raise RuntimeError(f"splitting curves split gmsh surface {old}")
        renamed[old] = new[0][1]
    for name, (d, t) in list(conv.entities.items()):
        if d == 2 and t in renamed:
            conv.entities[name] = (2, renamed[t])
    corner_points = {key: new[0][1] for (key, _), new in zip(added, mapping[len(objects):])}
    for old, name in point_names.items():
        x, y, z = old_points[old]
        e = 1e-9 * (1 + abs(x) + abs(y) + abs(z))
        found = gmsh.model.getEntitiesInBoundingBox(x - e, y - e, z - e, x + e, y + e, z + e, 0)
        if found:
            conv.entities[name] = (0, found[0][1])
    on = {old: [] for old in curve_names}
    boxes = {}
    for old, (_, pts, cum) in sampled.items():
        e = 1e-5 * (1 + cum[-1])
        boxes[old] = [(min(p[k] for p in pts) - e, max(p[k] for p in pts) + e) for k in range(3)]
    for _, t in gmsh.model.getEntities(1):
        lo, hi = gmsh.model.getParametrizationBounds(1, t)
        mid = gmsh.model.getValue(1, t, [(lo[0] + hi[0]) / 2])
        for old in curve_names:
            if not all(a <= x <= b for x, (a, b) in zip(mid, boxes[old])):
                continue
            f, off = fraction_of(sampled[old], mid)
            if off <= 1e-5 * (1 + sampled[old][2][-1]):
                on[old].append((t, f))
                break
    pieces = {}
    for old, name in curve_names.items():
        found = on[old]
        if name not in wanted:
            if len(found) != 1:
                raise RuntimeError(f"splitting curves changed gmsh curve {old}")
            conv.entities[name] = (1, found[0][0])
            continue
        n = counts[name]
        cuts = sorted({0, n, *wanted[name]})
        for t, f in found:
            k = f * n
            a, b = next((a, b) for a, b in zip(cuts, cuts[1:]) if a <= k <= b)
            pieces.setdefault(name, []).append((t, b - a))
    return corner_points, pieces


def apply(conv, answer):
    """Set the constraints; return (mapped surfaces, notes on surfaces not mapped as asked)."""
    notes = []
    # (patches.py may have split curves already: its pieces stay.)
    corner_points, pieces = split_at_nodes(conv, answer)
    conv.pieces.update(pieces)
    live = [t for tags in conv.curve_parts().values() for t in tags]
    dim_tags = [(1, c) for c in live] + [(2, tag_of(conv, f"s{s}")) for s in conv.surfaces]
    # A converted curve whose periodic master is not converted: gmsh copies the master's mesh,
    # so the master gets the same count.
    counts = {c["name"]: c["intervals"] for c in answer.get("curves", [])}
    masters = {m: f"c{c}" for c, m in sorted(conv.periodic.items(), reverse=True) if m not in conv.curves}
    dim_tags += [(1, m) for m in masters]
    gmsh.model.mesh.removeConstraints(dim_tags)
    for m, name in masters.items():
        if name in counts:
            gmsh.model.mesh.setTransfiniteCurve(m, counts[name] + 1)
    for curve in answer["curves"]:
        name = curve["name"]
        if name not in conv.entities:
            continue
        if name in conv.pieces:
            for piece, count in conv.pieces[name]:
                gmsh.model.mesh.setTransfiniteCurve(piece, count + 1)
            continue
        # The model's own progression or bump, found under the curve's tag as read.
        _, kind, coef = conv.transfinite.get(int(name[1:]), (0, "Progression", 1.0))
        gmsh.model.mesh.setTransfiniteCurve(tag_of(conv, name), curve["intervals"] + 1, kind, coef)
    mapped = []
    for surface in answer["surfaces"]:
        tag = tag_of(conv, surface["name"])
        gmsh.model.mesh.setRecombine(2, tag)
        if surface["scheme"] != "map":
            gmsh.model.mesh.setAlgorithm(2, tag, 5)
            continue
        corners = surface["corners"]
        on_nodes = [c for c in corners if "curve" in c]
        if on_nodes and corner_points is None:
            gmsh.model.mesh.setAlgorithm(2, tag, 5)
            notes.append(
                f"surface {tag}: meshc maps it with corners on mesh nodes; gmsh needs points "
                "there, which the bridge creates only in OpenCASCADE models, so it is meshed "
                "unstructured with the same counts"
            )
            continue
        points = [
            corner_points[(c["curve"], c["node"])] if "curve" in c else tag_of(conv, c["vertex"])
            for c in corners
        ]
        gmsh.model.mesh.setTransfiniteSurface(tag, "Left", points)
        sides = surface["sides"]
        # Named by its tag as read (the split may have renumbered it in the model).
        read_as = int(surface["name"][1:])
        mapped.append(Mapped(read_as, points, (sides[0]["intervals"], sides[1]["intervals"])))
    return mapped, notes


@dataclass
class Block:
    # the volume's gmsh tag
    volume: int
    # the eight corners: one face's four in loop order, then the corner across from each
    corners: list
    # intervals along the block's three directions: i x j x k hexahedra
    counts: tuple


SCHEME_WORDS = {"pave": "paved", "submap": "submapped (its patches are not one block's face)",
                "triangle": "a triangle (three patches, not one block's face)"}


def _hexahedron(maps):
    """The eight corners (one face's four in loop order, then the corner across from each) and
    the three counts of a volume whose six faces are maps, or the reason it is not a
    topological hexahedron with opposite sides of equal counts. `maps` is, per face, its four
    corner points in meshc's corner order and its sides' intervals (side k from corner k to
    k + 1; a side may be a chain of curves, which gmsh's transfinite volume accepts)."""
    for f, (corners, _) in maps.items():
        if len(set(corners)) != 4:
            return None, f"face {f}'s map corners are not four distinct points"
    points = sorted({p for corners, _ in maps.values() for p in corners})
    if len(points) != 8:
        return None, f"its faces' map corners are {len(points)} points, not a hexahedron's 8"
    sides = {}
    for f, (corners, counts) in maps.items():
        for k in range(4):
            sides.setdefault(frozenset((corners[k], corners[(k + 1) % 4])), []).append((f, counts[k]))
    if len(sides) != 12 or any(len(on) != 2 for on in sides.values()):
        return None, f"its faces' map sides are {len(sides)} pairs of corners, not 12 each on two faces"
    for pair, on in sides.items():
        if on[0][1] != on[1][1]:
            (f, a), (g, b) = on
            return None, f"the side between points {' and '.join(map(str, sorted(pair)))} has {a} intervals on face {f}, {b} on face {g}"
    around = {p: [pair for pair in sides if p in pair] for p in points}
    if any(len(pairs) != 3 for pairs in around.values()):
        p = next(p for p, pairs in around.items() if len(pairs) != 3)
        return None, f"point {p} is the corner of {len(around[p])} sides, not three"
    first = next(iter(maps))
    loop = list(maps[first][0])
    bottom = {frozenset((loop[k], loop[(k + 1) % 4])) for k in range(4)}
    above = []
    for p in loop:
        (up,) = [pair for pair in around[p] if pair not in bottom]
        above.append(next(q for q in up if q != p))
    corner_sets = {frozenset(corners) for corners, _ in maps.values()}
    wanted = [frozenset(above)] + [frozenset((loop[k], loop[(k + 1) % 4], above[k], above[(k + 1) % 4]))
                                   for k in range(4)]
    if len(set(above) | set(loop)) != 8 or any(w not in corner_sets for w in wanted):
        return None, "its faces are not joined like a cube's"
    count = lambda a, b: sides[frozenset((a, b))][0][1]
    block = []
    for pairs in (
        [(loop[0], loop[1]), (loop[3], loop[2]), (above[0], above[1]), (above[3], above[2])],
        [(loop[1], loop[2]), (loop[0], loop[3]), (above[1], above[2]), (above[0], above[3])],
        [(loop[k], above[k]) for k in range(4)],
    ):
        got = [count(a, b) for a, b in pairs]
        if len(set(got)) != 1:
            text = ", ".join(f"points {a}-{b}: {n}" for (a, b), n in zip(pairs, got))
            return None, f"opposite sides have different counts ({text})"
        block.append(got[0])
    return (loop + above, tuple(block)), None


def structure_volumes(conv, answer, mapped):
    """For `--dim 3`: every volume whose six faces are maps on four corners each and that is a
    topological hexahedron gets `Transfinite Volume` on its eight corners and is recombined,
    so gmsh meshes it as an i x j x k block of hexahedra. Returns the blocks and, for every
    other volume, why it is left to gmsh's unstructured 3D mesher: volume tag -> reason."""
    blocks, why = [], {}
    now_of = {s: conv.entities[f"s{s}"][1] for s in conv.surfaces}
    read_of = {now: s for s, now in now_of.items()}
    answered = {tag_of(conv, s["name"]): s for s in answer.get("surfaces", [])}
    maps = {}
    for m in mapped:
        if m.surface in now_of:
            now = now_of[m.surface]
            maps[now] = ([int(p) for p in m.corners], [side["intervals"] for side in answered[now]["sides"]])
    for _, v in gmsh.model.getEntities(3):
        faces = sorted({int(abs(t)) for _, t in gmsh.model.getBoundary([(3, v)], combined=False, oriented=False)})
        if len(faces) != 6:
            why[v] = f"{len(faces)} faces, not a six-sided block"
            continue
        reasons = []
        for f in faces:
            if f not in read_of:
                skipped = conv.skipped.get(f)
                reasons.append(f"face {f} is left to gmsh" + (f" ({skipped})" if skipped else ""))
            elif answered.get(f, {}).get("scheme") != "map":
                scheme = answered.get(f, {}).get("scheme")
                reasons.append(f"face {f} is {SCHEME_WORDS.get(scheme, scheme or 'not solved')}")
            elif f not in maps:
                reasons.append(f"face {f} is meshed unstructured (its map's corners are on mesh nodes)")
        if reasons:
            why[v] = "; ".join(reasons)
            continue
        found, reason = _hexahedron({f: maps[f] for f in faces})
        if found is None:
            why[v] = reason
            continue
        corners, block = found
        gmsh.model.mesh.setTransfiniteVolume(v, corners)
        gmsh.model.mesh.setRecombine(3, v)
        blocks.append(Block(v, corners, block))
    return blocks, why
