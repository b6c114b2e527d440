"""A gmsh model as a `.mesh` file.

In: the gmsh model currently loaded (any kernel; after `gmsh.open`). Out: a `Conversion`: the
`.mesh` text, and the maps between meshc names and gmsh tags (`p7` is point 7, `c3` curve 3,
`s12` surface 12).

- Vertices are the gmsh points that bound the converted curves.
- A straight curve (gmsh type `Line`) is a meshc line; any other curve is a polyline through
  points sampled along it (`via`, `SAMPLES` per curve, uniform in its parameter), so angles
  and turning are those of the real geometry to within half a sample's turn.
- Each surface's loops are OpenCASCADE's wires in gmsh's oriented boundary order (other
  kernels: the oriented boundary split where a loop closes); the loop with the largest
  bounding box is the outer one. Degenerate edges (no elements in gmsh's own 1D mesh: a cone's
  apex, a sphere's pole) are dropped from the loops and never become meshc curves. Every curve is written with gmsh's sign
  (`-c3` where gmsh walks curve 3 backwards), so the loops keep gmsh's orientation.
- Goals: gmsh's own 1D mesh (the model's sizes, fields and constraints) gives each curve's
  element count, written `soft N`; with `size`, `default size H` instead. With `keep`, a curve
  that already has a `Transfinite Curve` count is `hard` to it (nodes − 1).
- A surface meshc cannot describe (a seam walked once each way, like a cylinder's, when the
  bridge did not split it first, `seams.py`; a closed
  curve too short to sample; a curve without end points; loops that do not close) is left out
  with the reason, naming the gmsh tags, and gmsh meshes it as the model says.
- A closed curve (one end point: a circle, an ellipse, a closed spline) is a closed polyline.
- Every surface takes the `default scheme`, but for those in `Conversion.forced` (the bridge
  pins a seam's half that is four-sided in its (u, v) parametrization, `uv.py`): `surface sN
  map { loop ... corners pA pB pC pD }`, or `triangle` on three corners where one side is a
  point. `render` writes the text as `forced` stands.
"""

import math
import re
from dataclasses import dataclass, field

import gmsh

SAMPLES = 24
"""Points sampled along a curved curve (its polyline has this many segments)."""


@dataclass
class Conversion:
    text: str
    # meshc name -> (dim, gmsh tag)
    entities: dict = field(default_factory=dict)
    # gmsh surface tag -> why it was left out
    skipped: dict = field(default_factory=dict)
    # curve name -> its goal, gmsh's 1D element count (empty with --size)
    goals: dict = field(default_factory=dict)
    # gmsh curve tag -> (nodes, mesh type, coefficient) of an existing Transfinite Curve
    transfinite: dict = field(default_factory=dict)
    surfaces: list = field(default_factory=list)
    curves: list = field(default_factory=list)
    # the text before the surfaces, and each surface's items (`loop ... hole ...`)
    head: str = ""
    items: dict = field(default_factory=dict)
    # gmsh curve tag -> its periodic master's tag
    periodic: dict = field(default_factory=dict)
    # gmsh curve tag -> its start and end point tags
    ends: dict = field(default_factory=dict)

    # curve name -> its pieces (gmsh tag, intervals) after the bridge split it at corner nodes
    pieces: dict = field(default_factory=dict)
    # gmsh surface tag -> its loops (signed curve tags, outer first, degenerate edges dropped)
    loops: dict = field(default_factory=dict)
    # gmsh surface tag -> the corner point tags of the map (four) or triangle (three) it is
    # written with instead of the default scheme (`surface sN map { ... corners pA pB pC pD }`:
    # a seam's half, four-sided in its (u, v) parametrization, `uv.py`)
    forced: dict = field(default_factory=dict)

    def curve_parts(self):
        """Each converted curve's name and its gmsh curves now: itself, or its pieces after
        the bridge split it at corner nodes."""
        return {
            f"c{c}": [t for t, _ in self.pieces[f"c{c}"]] if f"c{c}" in self.pieces else [self.entities[f"c{c}"][1]]
            for c in self.curves
        }

    def drop(self, surfaces, why):
        """Leave some surfaces to gmsh (meshc cannot take them), saying why."""
        for s in surfaces:
            self.surfaces.remove(s)
            self.skipped[s] = why

    def line_of(self, name):
        """The line (from 1) of the `.mesh` statement that defines `name`."""
        word = {"c": "curve", "s": "surface", "p": "vertex"}[name[0]]
        for i, line in enumerate(self.text.split("\n")):
            if line.startswith(f"{word} {name} "):
                return i + 1
        return None

    def render(self):
        """The `.mesh` text of the surfaces still converted."""
        lines = [self.head]
        for s in self.surfaces:
            if s in self.forced:
                pins = " ".join(f"p{p}" for p in self.forced[s])
                scheme = "map" if len(self.forced[s]) == 4 else "triangle"
                lines.append(f"surface s{s} {scheme} {{ {self.items[s]} corners {pins} }}")
            else:
                lines.append(f"surface s{s} {{ {self.items[s]} }}")
        # gmsh copies a periodic curve's mesh from its master: equal counts. A master that is
        # not converted gets the count of its first converted copy (apply.py sets it).
        first = {}
        for c in self.curves:
            m = self.periodic.get(c)
            if m is None:
                continue
            if m in self.curves:
                lines.append(f"constrain c{c} = c{m}")
            elif m in first:
                lines.append(f"constrain c{c} = c{first[m]}")
            else:
                first[m] = c
        return "\n".join(lines) + "\n"

    def gmsh_name(self, meshc_name):
        """`surface 12` for `s12`, or None for a name that is not an entity."""
        dim_tag = self.entities.get(meshc_name)
        if dim_tag is None:
            return None
        return f"{['point', 'curve', 'surface'][dim_tag[0]]} {dim_tag[1]}"


def number(x):
    """A float as the `.mesh` language reads it: decimal, 12 significant digits."""
    if abs(x) < 1e-300:
        return "0"
    text = f"{x:.12g}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    return text


def point_text(p, three_d):
    if three_d:
        return f"({number(p[0])}, {number(p[1])}, {number(p[2])})"
    return f"({number(p[0])}, {number(p[1])})"


def curve_ends(tag):
    """The start and end point tags of a curve, or None (a curve without end points)."""
    ends = gmsh.model.getBoundary([(1, tag)], combined=False, oriented=True, recursive=False)
    if len(ends) == 2:
        return abs(ends[0][1]), abs(ends[1][1])
    if len(ends) == 1:
        return abs(ends[0][1]), abs(ends[0][1])
    return None


def point_of(tag):
    return list(gmsh.model.getValue(0, tag, []))


def distance(a, b):
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))


def samples(tag, start, end):
    """Points strictly inside the curve, in its direction from `start` to `end`."""
    lo, hi = gmsh.model.getParametrizationBounds(1, tag)
    lo, hi = lo[0], hi[0]
    params = [lo + (hi - lo) * k / SAMPLES for k in range(SAMPLES + 1)]
    flat = gmsh.model.getValue(1, tag, params)
    pts = [list(flat[3 * k : 3 * k + 3]) for k in range(SAMPLES + 1)]
    # gmsh's parameter may run against the curve's own start and end (it should not, but
    # discrete curves are what they are): follow the end points.
    if distance(pts[0], end) + distance(pts[-1], start) < distance(pts[0], start) + distance(pts[-1], end):
        pts.reverse()
    inner = pts[1:-1]
    # Drop repeated points: the language rejects a polyline that repeats a point.
    out = []
    for p in inner:
        last = out[-1] if out else start
        if distance(p, last) > 1e-9 * (1 + distance(start, end)):
            out.append(p)
    if out and distance(out[-1], end) <= 1e-9 * (1 + distance(start, end)):
        out.pop()
    return out


def split_loops(signed, ends):
    """The oriented boundary of a surface cut into closed loops, each a list of signed tags."""
    loops, current, loop_start = [], [], None
    for s in signed:
        a, b = ends[abs(s)]
        first, last = (a, b) if s > 0 else (b, a)
        if not current:
            loop_start = first
        current.append(s)
        if last == loop_start:
            loops.append(current)
            current = []
    if current:
        loops.append(current)
    return loops


def wires_of(surface, signed):
    """The oriented boundary cut into OpenCASCADE's wires (`occ.getCurveLoops`), or None when
    the surface is not an OpenCASCADE face or its wires do not partition the boundary in
    order. Splitting where a walk returns to its start cannot tell a seam face's loop (a
    circle, the seam, the other circle, the seam back) from separate loops; the wires can."""
    try:
        _, wires = gmsh.model.occ.getCurveLoops(surface)
    except Exception:
        return None
    out, k = [], 0
    for w in wires:
        chunk = signed[k : k + len(w)]
        if sorted(abs(t) for t in chunk) != sorted(abs(int(t)) for t in w):
            return None
        out.append(chunk)
        k += len(w)
    return out if k == len(signed) and out else None


def is_closed_walk(loop, ends):
    """Each curve starts where the one before it ends, and the last ends where the first
    starts."""
    heads = [ends[abs(t)][0 if t > 0 else 1] for t in loop]
    tails = [ends[abs(t)][1 if t > 0 else 0] for t in loop]
    return all(tails[k - 1] == heads[k] for k in range(len(loop)))


def loop_extent(loop, coords, ends):
    pts = [coords[p] for s in loop for p in ends[abs(s)]]
    return max(max(p[k] for p in pts) - min(p[k] for p in pts) for k in range(3)) + sum(
        max(p[k] for p in pts) - min(p[k] for p in pts) for k in range(3)
    )


COMPOUND = re.compile(r"Compound (Curve|Line|Surface)\s*\{([^}]*)\}")


def tags_in(text):
    return [abs(int(t)) for t in re.split(r"[,\s]+", text.strip()) if t.lstrip("-").isdigit()]


TRANSFINITE_LINE = re.compile(
    r"Transfinite (?:Curve|Line)\s*\{([^}]*)\}\s*=\s*([0-9.eE+-]+)(?:\s+Using\s+(\w+)\s+([0-9.eE+-]+))?"
)


def unrolled(scratch_dir):
    """The loaded model as gmsh's own `.geo_unrolled` text: it lists the meshing constraints
    the API has no getter for."""
    path = f"{scratch_dir}/model.geo_unrolled"
    try:
        gmsh.write(path)
    except Exception:  # gmsh raises a bare Exception with its last error
        # gmsh cannot unroll every model: a surface mesh merged under an OpenCASCADE script
        # (its example simple_geo/sphere-discrete.geo) fails with "No OpenCASCADE model
        # found". Its constraints are then read from the script alone.
        return ""
    with open(path) as f:
        return f.read()


def existing_transfinite(text):
    """`Transfinite Curve` settings: curve tag -> (nodes, type, coef)."""
    out = {}
    for m in TRANSFINITE_LINE.finditer(text):
        nodes = int(float(m.group(2)))
        kind = m.group(3) or "Progression"
        coef = float(m.group(4)) if m.group(4) else 1.0
        for t in tags_in(m.group(1)):
            out[t] = (nodes, kind, coef)
    return out


def compounds(text):
    """Curves and surfaces under a `Compound` constraint: gmsh meshes each group as one."""
    curves, surfaces = set(), set()
    for m in COMPOUND.finditer(text):
        (surfaces if m.group(1) == "Surface" else curves).update(tags_in(m.group(2)))
    return curves, surfaces


def gmsh_goals():
    """Each curve's element count in gmsh's own 1D mesh of the model."""
    # Homology requests run after meshing and fail on a 1D mesh; the bridge meshes surfaces.
    gmsh.model.mesh.clearHomologyRequests()
    gmsh.model.mesh.generate(1)
    goals = {}
    for _, c in gmsh.model.getEntities(1):
        _, tags, _ = gmsh.model.mesh.getElements(1, c)
        goals[c] = sum(len(t) for t in tags)
    gmsh.model.mesh.clear()
    return goals


def convert(scratch_dir, size=None, keep=False, scheme="auto", script=""):
    """The loaded gmsh model as `.mesh` text (see the module documentation). `script` is the
    text of a `.geo` input: gmsh's unrolled export leaves out `Compound` constraints, so they
    are read from it (with literal tags)."""
    conv = Conversion(text="")
    geo = unrolled(scratch_dir) + "\n" + script
    conv.transfinite = existing_transfinite(geo)
    compound_curves, compound_surfaces = compounds(geo)
    # The points' coordinates before gmsh_goals meshes and clears the mesh: a discrete point
    # (an STL classified into a model, gmsh's tutorial t13) is where its mesh node was, and
    # after `mesh.clear()` gmsh reads it from freed memory (t13's `p11` came out as
    # (-15.358, 4.7e-310, 0) in some runs, its curve then a zero-length piece, E0304).
    coords = {p: point_of(p) for _, p in gmsh.model.getEntities(0)}
    elements = gmsh_goals()
    goals = elements if size is None else {}
    ends = {}
    for _, c in gmsh.model.getEntities(1):
        e = curve_ends(c)
        if e is not None:
            ends[c] = e
    # gmsh meshes a degenerate edge (a cone's apex, a sphere's pole) with no elements, so
    # meshc must not get it as a curve: it is dropped from the loops, the face having a vertex
    # there. gmsh's own 1D mesh says which edges those are.
    degenerate = {c for c, n in elements.items() if n == 0}
    shapes = {}
    unusable = {}
    for c in ends:
        if c in degenerate:
            continue
        a, b = ends[c]
        via = []
        if gmsh.model.getType(1, c) != "Line" or a == b:
            via = samples(c, coords[a], coords[b])
        shapes[c] = via
        if not via and (a == b or distance(coords[a], coords[b]) <= 1e-12 * (1 + max(map(abs, coords[a])))):
            unusable[c] = (
                f"gmsh curve {c} ({gmsh.model.getType(1, c)}) is closed or has coincident ends "
                "but is too short to sample"
            )
    surfaces = []
    for _, s in gmsh.model.getEntities(2):
        boundary = gmsh.model.getBoundary([(2, s)], combined=False, oriented=True, recursive=False)
        signed = [t for _, t in boundary]
        tags = [abs(t) for t in signed]
        why = None
        loops = None
        if "Partition" in gmsh.model.getType(2, s):
            why = "it is a mesh partition"
        elif s in compound_surfaces:
            why = "it is part of a Compound Surface"
        elif any(t in compound_curves for t in tags):
            why = "a boundary curve is part of a Compound Curve"
        elif not signed:
            why = "it has no boundary curves"
        else:
            no_ends = [t for t in tags if t not in ends]
            bad = [t for t in tags if t in unusable]
            if no_ends:
                why = f"gmsh curve {no_ends[0]} on its boundary has no end points"
            elif bad:
                why = unusable[bad[0]]
        if why is None:
            loops = wires_of(s, signed) or split_loops(signed, ends)
            # Degenerate edges out: the walk stays closed, since such an edge starts and
            # ends at one point.
            loops = [[t for t in l if abs(t) not in degenerate] for l in loops]
            loops = [l for l in loops if l]
            why = loop_problem(loops, ends, degenerate & set(tags))
        if why is not None:
            conv.skipped[s] = why
            continue
        loops.sort(key=lambda l: -loop_extent(l, coords, ends))
        surfaces.append((s, loops))
    used_curves = sorted({abs(t) for _, loops in surfaces for l in loops for t in l})
    used_points = sorted({p for c in used_curves for p in ends[c]})
    three_d = any(abs(coords[p][2]) > 0 for p in used_points)
    lines = [
        "# written by meshc-gmsh from a gmsh model: pN is gmsh point N, cN curve N, sN surface N",
    ]
    if size is not None:
        lines.append(f"default size {number(size)}")
    lines.append(f"default scheme {scheme}")
    for p in used_points:
        conv.entities[f"p{p}"] = (0, p)
        lines.append(f"vertex p{p} {point_text(coords[p], three_d)}")
    for c in used_curves:
        conv.entities[f"c{c}"] = (1, c)
        a, b = ends[c]
        shape = ""
        if shapes[c]:
            shape = " via " + " ".join(point_text(p, three_d) for p in shapes[c])
        firmness = ""
        if keep and c in conv.transfinite:
            firmness = f" hard {max(1, conv.transfinite[c][0] - 1)}"
        elif size is None:
            goal = max(1, goals.get(c, 1))
            conv.goals[f"c{c}"] = goal
            firmness = f" soft {goal}"
        lines.append(f"curve c{c} p{a} -> p{b}{shape}{firmness}")
    for s, loops in surfaces:
        conv.entities[f"s{s}"] = (2, s)
        refs = lambda l: " ".join(f"-c{-t}" if t < 0 else f"c{t}" for t in l)
        conv.items[s] = " ".join([f"loop {refs(loops[0])}"] + [f"hole {refs(l)}" for l in loops[1:]])
        conv.loops[s] = loops
    conv.ends = ends
    conv.surfaces = [s for s, _ in surfaces]
    conv.curves = used_curves
    conv.periodic = periodic_masters(used_curves)
    conv.head = "\n".join(lines)
    conv.text = conv.render()
    return conv


def loop_problem(loops, ends, degenerate):
    """Why these loops cannot be a meshc surface, naming gmsh tags, or None."""
    dropped = f" (after dropping degenerate gmsh curve{'s' if len(degenerate) > 1 else ''} " \
        f"{', '.join(map(str, sorted(degenerate)))})" if degenerate else ""
    if not loops:
        return f"its boundary is only degenerate edges{dropped}"
    for l in loops:
        if not is_closed_walk(l, ends):
            return f"its boundary does not split into closed loops{dropped}"
    seen = {}
    for k, l in enumerate(loops):
        for t in l:
            seen.setdefault(abs(t), []).append((k, t > 0))
    for c, uses in sorted(seen.items()):
        if len(uses) == 1:
            continue
        if len(uses) > 2:
            return f"its boundary walks gmsh curve {c} {len(uses)} times"
        (k1, f1), (k2, f2) = uses
        if k1 != k2:
            return f"gmsh curve {c} is on two of its loops"
        if f1 == f2:
            return f"its boundary walks gmsh curve {c} twice the same way"
        if len(loops) == 1 and len(loops[0]) == 2:
            return f"its boundary is only gmsh curve {c} walked both ways (a seam){dropped}: it encloses no area"
        return (
            f"gmsh curve {c} is its seam (walked once each way){dropped}: meshc takes a curve "
            "once per surface, and gmsh does not map a face across its seam"
        )
    return None


def periodic_masters(curves):
    """Each converted periodic curve's master (converted or not): their counts must be equal."""
    out = {}
    if not curves:
        return out
    masters = gmsh.model.mesh.getPeriodic(1, curves)
    for c, m in zip(curves, masters):
        if m != c:
            out[c] = int(m)
    return out
