"""Quality measured on the real face: meshc's `auto` maps judged by the mesh gmsh makes of them.

meshc's quality-aware `auto` gives up a map whose grid, as gmsh builds it from the counts, would
fold (`docs/language.md`, "Corner picking"), but it judges the grid on its own geometry: the
converted face's polyline sample, projected on one plane. gmsh builds a transfinite face in the
face's own parametrization and puts every node on the CAD surface, so on a curved face the real
grid can be far worse than meshc's estimate. Here each mapped `auto` face is meshed on the real
face and measured with gmsh's own `minSJ`; every one below `MIN_SJ` is given back to meshc
(`meshc solve --avoid-map sN=pA,pB,pC,pD`, `docs/language.md`) and the model is solved again:
the face takes its next corner set, and after `MAX_CORNER_SETS` sets map is given up (then
submap, then pave), the rule meshc applies on its own geometry. A map the bridge pinned from the
face's (u, v) parametrization (`conv.forced`, `uv.py`: written `map ... corners`, not `auto`)
is held to the same rule: below `MIN_SJ` the face is written as `auto` again, without its pins,
and those corners are its first set given up.

In: the model with meshc's answer applied (`apply.py`), the conversion, the answer, a function
that solves the model again with a list of `--avoid-map` values and one that applies an answer.
Out: the answer and mapped faces to mesh, and per changed face what happened (`Change`).
Bounded: at most `MAX_ROUNDS` solves beyond the first. A round whose solve does not give an
assignment keeps the previous answer, and says so.
"""

from dataclasses import dataclass, field

import gmsh

from . import report

MIN_SJ = 0.2
"""A mapped face whose gmsh minSJ on the real face is below this is given back to meshc."""

MAX_CORNER_SETS = 3
"""meshc's `MAX_CORNER_SETS` (`src/corners/pick/auto.rs`): the third corner set given up gives
up map."""

MAX_ROUNDS = MAX_CORNER_SETS
"""Solves beyond the first: enough for one face to go through every corner set meshc tries."""


@dataclass
class Change:
    """One face whose map was given up on the real face."""

    surface: int
    # the maps given up, in order: (corner vertex names, gmsh minSJ on the real face)
    tried: list = field(default_factory=list)
    # the first map given up was pinned from the face's (u, v) parametrization (`uv.py`)
    forced: bool = False
    # meshc's choice in the end (scheme, corner vertex names, meshc's `auto` reason)
    scheme: str = None
    corners: list = None
    why: str = None


@dataclass
class Outcome:
    answer: dict
    mapped: list
    changes: dict = field(default_factory=dict)
    # the `--avoid-map` values of the last solve (to reproduce it with `meshc solve`)
    avoid: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    # mapped faces still below MIN_SJ in the end, with why they were kept: tag -> (minSJ, why)
    kept: dict = field(default_factory=dict)
    # faces not given back whose layout changed anyway (the counts moved with the faces given
    # back, and meshc's own check or its feasibility chose again): tag -> (scheme, corners)
    # before, then after, and meshc's `auto` reason
    also: dict = field(default_factory=dict)


def vertex_corners(surface):
    """The corner vertex names of a map on vertices, else None (corners on mesh nodes)."""
    corners = surface.get("corners") or []
    if len(corners) != 4 or any("vertex" not in c for c in corners):
        return None
    return [c["vertex"] for c in corners]


def measure(conv, mapped):
    """Mesh the model in 2D as constrained and return each mapped face's gmsh minSJ (by its tag
    as read); the mesh is cleared again."""
    try:
        gmsh.model.mesh.generate(2)
        return {m.surface: report.surface_mesh(conv.entities[f"s{m.surface}"][1]).min_sj for m in mapped}
    finally:
        gmsh.model.mesh.clear()


def real_faces(conv, answer, mapped, solve_again, apply):
    """Give every `auto` map whose real face is below MIN_SJ back to meshc until none is (see
    the module documentation). `solve_again(avoid)` returns meshc's answer for the model solved
    with those `--avoid-map` values, or (None, why) when it gives no assignment; `apply(answer)`
    applies an answer and returns its mapped faces."""
    out = Outcome(answer, mapped)
    for round_ in range(MAX_ROUNDS + 1):
        if not out.mapped:
            break
        if conv.pieces:
            # Corners on mesh nodes split curves (an explicit `map`): nothing to give back.
            break
        try:
            real = measure(conv, out.mapped)
        except Exception as e:  # gmsh raises a bare Exception with its own message
            out.notes.append(f"the mapped faces could not be measured on the real faces: gmsh: {e}")
            break
        surfaces = {int(s["name"][1:]): s for s in out.answer["surfaces"]}
        bad = {s: sj for s, sj in real.items() if sj != sj or sj < MIN_SJ}
        given = []
        unforced = {}
        for s, sj in sorted(bad.items()):
            face = surfaces[s]
            corners = vertex_corners(face)
            if face.get("auto") is None and s not in conv.forced:
                out.kept[s] = (sj, "an explicit map keeps its map (--scheme map)")
            elif corners is None:
                out.kept[s] = (sj, "its corners are on mesh nodes")
            elif round_ == MAX_ROUNDS:
                out.kept[s] = (sj, f"still below after {MAX_ROUNDS} rounds of solving again")
            else:
                if s in conv.forced:
                    # A map pinned from the (u, v) parametrization is held to the same rule:
                    # the face goes back to `auto` with that corner set given up (its first),
                    # so it takes meshc's next corner set, then submap, then pave.
                    unforced[s] = conv.forced.pop(s)
                given.append((s, corners, sj))
        if not given:
            break
        avoid = out.avoid + [f"s{s}=" + ",".join(corners) for s, corners, _ in given]
        if unforced:
            conv.text = conv.render()
        new, why = solve_again(avoid)
        if new is None:
            # The answer stays the one measured: so does the text it was solved from.
            conv.forced.update(unforced)
            conv.text = conv.render()
            for s, corners, sj in given:
                out.kept[s] = (sj, f"meshc found no assignment with its map given up: {why}")
            break
        for s, corners, sj in given:
            change = out.changes.setdefault(s, Change(s, forced=s in unforced))
            change.tried.append((corners, sj))
        out.avoid, out.answer = avoid, new
        out.mapped = apply(new)
    surfaces = {int(s["name"][1:]): s for s in out.answer["surfaces"]}
    layout = lambda face: (face.get("scheme"), vertex_corners(face) if face.get("scheme") == "map" else None)
    if out.answer is not answer:
        for face in answer["surfaces"]:
            s = int(face["name"][1:])
            after = surfaces.get(s)
            if s not in out.changes and after is not None and layout(after) != layout(face):
                out.also[s] = (layout(face), layout(after), after.get("auto"))
    for s, change in out.changes.items():
        face = surfaces.get(s, {})
        change.scheme = face.get("scheme")
        change.corners = vertex_corners(face) if change.scheme == "map" else None
        change.why = face.get("auto")
    return out


def change_lines(changes, meshed):
    """The text report's lines: per changed face, the maps given up and what it became, with
    its minSJ in the mesh written (`meshed`: tag -> report.SurfaceMesh)."""
    lines = []
    for s, c in sorted(changes.items()):
        pinned = lambda i: " (pinned from its (u, v) parametrization)" if c.forced and i == 0 else ""
        tried = "; ".join(f"map on {' '.join(k)}{pinned(i)} gmsh minSJ {sj:.3f}" for i, (k, sj) in enumerate(c.tried))
        now = f"{c.scheme} on {' '.join(c.corners)}" if c.corners else c.scheme
        sj = meshed[s].min_sj if s in meshed else float("nan")
        lines.append(
            f"surface {s}: map below minSJ {MIN_SJ} on the real face ({tried}): now {now}, minSJ {sj:.3f}"
        )
    return lines


def also_lines(also):
    """The text report's lines for faces that changed without being given back."""
    words = lambda scheme, corners: f"{scheme} on {' '.join(corners)}" if corners else scheme
    return [
        f"surface {s}: {words(*before)} in meshc's first answer, now {words(*after)} "
        f"(the counts moved with the faces given back; meshc: {why})"
        for s, (before, after, why) in sorted(also.items())
    ]


def report_json(outcome, meshed):
    """The `real_faces` part of the `--report` document (docs/gmsh.md)."""
    finite = lambda x: None if x is None or x != x else round(float(x), 6)
    return {
        "min_sj": MIN_SJ,
        "changed": [
            {
                "surface": s,
                "given_up": [{"corners": k, "min_sj": finite(sj)} for k, sj in c.tried],
                "pinned_from_uv": c.forced,
                "scheme": c.scheme,
                "corners": c.corners,
                "auto": c.why,
                "min_sj": finite(meshed[s].min_sj) if s in meshed else None,
            }
            for s, c in sorted(outcome.changes.items())
        ],
        "also_changed": [
            {"surface": s, "before": {"scheme": b[0], "corners": b[1]}, "scheme": a[0], "corners": a[1], "auto": why,
             "min_sj": finite(meshed[s].min_sj) if s in meshed else None}
            for s, (b, a, why) in sorted(outcome.also.items())
        ],
        "kept": [{"surface": s, "min_sj": finite(sj), "reason": why} for s, (sj, why) in sorted(outcome.kept.items())],
        "avoid_map": outcome.avoid,
    }
