"""What a mesh of the model is like, from gmsh's own data.

In: a meshed gmsh model. Out: per surface its element counts, whether it is a structured grid
(every element a quad, every interior node in four quads, exactly four boundary nodes in one
quad: the corners), its grid size when it is, and its minimum scaled Jacobian (gmsh's
`getElementQualities(..., "minSJ")`); per curve its number of mesh edges; per volume (`--dim
3`) its hexahedra, every other element type counted, and its minimum scaled Jacobian.
"""

from collections import Counter
from dataclasses import dataclass

import gmsh

QUAD = 3
"""gmsh's element type of a 4-node quadrangle."""


@dataclass
class SurfaceMesh:
    tag: int
    quads: int
    others: int
    structured: bool
    # (i, j) quads along the grid's two directions when structured
    grid: tuple
    min_sj: float
    nodes: int


def surface_mesh(tag):
    types, elements, nodes = gmsh.model.mesh.getElements(2, tag)
    quads, others, conn = 0, 0, []
    all_tags = []
    for t, e, n in zip(types, elements, nodes):
        all_tags.extend(int(x) for x in e)
        if t == QUAD:
            quads += len(e)
            conn.extend([list(n[4 * k : 4 * k + 4]) for k in range(len(e))])
        else:
            others += len(e)
    inner, _, _ = gmsh.model.mesh.getNodes(2, tag, includeBoundary=False, returnParametricCoord=False)
    every, _, _ = gmsh.model.mesh.getNodes(2, tag, includeBoundary=True, returnParametricCoord=False)
    inner = set(int(x) for x in inner)
    valence = Counter(int(x) for q in conn for x in q)
    structured = (
        others == 0
        and quads > 0
        and all(valence[v] == 4 for v in inner)
        and sum(1 for v, k in valence.items() if v not in inner and k == 1) == 4
        and all(k <= 2 for v, k in valence.items() if v not in inner)
    )
    grid = None
    if structured:
        # Boundary nodes: 2(i + j); quads: i j.
        half = (len(set(every)) - len(inner)) // 2
        for i in range(1, half):
            if i * (half - i) == quads:
                grid = tuple(sorted((i, half - i)))
                break
    min_sj = min(gmsh.model.mesh.getElementQualities(all_tags, "minSJ")) if all_tags else float("nan")
    return SurfaceMesh(tag, quads, others, structured, grid, float(min_sj), len(set(every)))


def curve_edges(tag):
    _, elements, _ = gmsh.model.mesh.getElements(1, tag)
    return sum(len(e) for e in elements)


def furthest(edges, goals, count=5):
    """The curves furthest from their goals: (tag, goal, edges, relative deviation)."""
    rows = [(c, g, edges[c], abs(edges[c] - g) / g) for c, g in goals.items() if g and c in edges]
    rows.sort(key=lambda r: (-r[3], r[0]))
    return rows[:count]


HEXAHEDRON = 5
"""gmsh's element type of an 8-node hexahedron."""


@dataclass
class VolumeMesh:
    tag: int
    hexahedra: int
    # every other element type in the volume: gmsh's name (plural, lower case) -> count
    others: dict
    min_sj: float

    def other_count(self):
        return sum(self.others.values())

    def others_text(self):
        return ", ".join(f"{n} {name}" for name, n in sorted(self.others.items())) or "nothing else"


NAMES = {4: "tetrahedra", 6: "prisms", 7: "pyramids"}


def volume_mesh(tag):
    """A volume's 3D elements by type (counted from gmsh's own mesh) and their worst minSJ."""
    types, elements, _ = gmsh.model.mesh.getElements(3, tag)
    hexahedra, others, all_tags = 0, {}, []
    for t, e in zip(types, elements):
        all_tags.extend(int(x) for x in e)
        if t == HEXAHEDRON:
            hexahedra += len(e)
        else:
            name = NAMES.get(int(t)) or gmsh.model.mesh.getElementProperties(int(t))[0]
            others[name] = others.get(name, 0) + len(e)
    min_sj = min(gmsh.model.mesh.getElementQualities(all_tags, "minSJ")) if all_tags else float("nan")
    return VolumeMesh(tag, hexahedra, others, float(min_sj))
