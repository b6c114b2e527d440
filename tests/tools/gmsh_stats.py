#!/usr/bin/env python3
"""Mesh a .geo file with gmsh (2D, or 3D) and print what came out, as JSON, on the last stdout line.

Usage: gmsh_stats.py FILE.geo [3]

Prints {"warnings": [...], "errors": [...], "curves": {name: {"nodes": n, "elements": e}},
"curve_entities": {tag: {"nodes": n, "elements": e}},
"surface_entities": {tag: {"quads": q, "triangles": t, "nodes": n, "interior_valence": {...},
"min_sj": j}},
"surfaces": {name: {"entities": [tags], "quads": q, "triangles": t, "other": o, "nodes": n,
"interior_valence": {...}, "min_sicn": m, "inverted": k, "min_corner_sine": c,
"folded": f, "min_sj": j, "mean_sj": s}}},
keyed by the names of the file's physical groups (`curve_entities`: every gmsh curve, by tag,
so the pieces of one named curve can be checked one by one; `surface_entities`: every gmsh
surface, by tag, so the patches of one named surface can be checked one by one). Node counts include the entity's boundary
(a curve of n intervals has n + 1 nodes). `interior_valence` counts the interior nodes of a
surface by how many of its elements meet there (a structured grid has only 4). `min_sicn` is
the smallest of gmsh's `minSICN` element qualities (signed inverse condition number: 1 for a
square, <= 0 for an inverted or degenerate element; null without elements) and `inverted` how
many elements have `minSICN` <= 0. `min_sj` and `mean_sj` are the smallest and the mean of
gmsh's `minSJ` element qualities (scaled Jacobian), unrounded. gmsh measures each element against its own normal, so a
region of the grid folded over as a whole still scores well there; `min_corner_sine` is the
smallest sine of an element's corner angle signed against the orientation of the surface's
mesh (by total area, about the surface normal): <= 0 where an element is flipped or not
convex, and `folded` counts those elements. With `3` the file is meshed in 3D and "volumes":
{name: {"hexahedra": h, "tetrahedra": t, "prisms": p, "pyramids": y, "other": o, "nodes": n,
"min_sicn": m}} is added for its physical volumes. Exits 0 when gmsh ran, even if meshing failed
(that shows in "errors").
"""
import json
import sys
from collections import Counter

import gmsh

def corner_sines(points, normal):
    """Sine of each corner angle of a planar polygon, signed about `normal`."""
    out = []
    k = len(points)
    for i in range(k):
        o, nxt, prv = points[i], points[(i + 1) % k], points[(i - 1) % k]
        e1 = [nxt[d] - o[d] for d in range(3)]
        e2 = [prv[d] - o[d] for d in range(3)]
        cross = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ]
        l1 = sum(x * x for x in e1) ** 0.5
        l2 = sum(x * x for x in e2) ** 0.5
        out.append(sum(c * n for c, n in zip(cross, normal)) / (l1 * l2) if l1 * l2 > 0 else 0.0)
    return out


def element_sines(entity, element_nodes):
    """Per element, its corner sines signed so that the mesh's own orientation is positive."""
    lo, hi = gmsh.model.getParametrizationBounds(2, entity)
    mid = [(a + b) / 2 for a, b in zip(lo, hi)]
    normal = list(gmsh.model.getNormal(entity, mid))
    result = []
    for element in element_nodes:
        points = [list(gmsh.model.mesh.getNode(n)[0]) for n in element[:4]]
        result.append(corner_sines(points, normal))
    # Orientation by total (sine-weighted) vote: folded elements are the minority.
    sign = 1.0 if sum(sum(s) for s in result) >= 0 else -1.0
    return [[sign * x for x in s] for s in result]

LINE, TRIANGLE, QUAD = 1, 2, 3
TETRAHEDRON, HEXAHEDRON, PRISM, PYRAMID = 4, 5, 6, 7


def main() -> int:
    if len(sys.argv) not in (2, 3) or sys.argv[2:] not in ([], ["3"]):
        print(__doc__, file=sys.stderr)
        return 2
    dimension = int(sys.argv[2]) if len(sys.argv) == 3 else 2
    gmsh.initialize(["gmsh", "-nopopup"], readConfigFiles=False)
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.logger.start()
    result = {
        "warnings": [],
        "errors": [],
        "curves": {},
        "curve_entities": {},
        "surface_entities": {},
        "surfaces": {},
    }
    if dimension == 3:
        result["volumes"] = {}
    try:
        gmsh.open(sys.argv[1])
        gmsh.model.mesh.generate(dimension)
    except Exception as e:  # gmsh raises on errors; they are in the log too
        result["errors"].append(f"exception: {e}")
    for line in gmsh.logger.get():
        if line.startswith("Warning"):
            result["warnings"].append(line)
        elif line.startswith("Error"):
            result["errors"].append(line)
    gmsh.logger.stop()
    for _, tag in gmsh.model.getEntities(1):
        node_tags, _, _ = gmsh.model.mesh.getNodes(1, tag, includeBoundary=True)
        types, _, conn = gmsh.model.mesh.getElements(1, tag)
        lines = sum(len(c) // 2 for t, c in zip(types, conn) if int(t) == LINE)
        result["curve_entities"][str(tag)] = {"nodes": len(set(node_tags)), "elements": lines}
    for _, tag in gmsh.model.getEntities(2):
        node_tags, _, _ = gmsh.model.mesh.getNodes(2, tag, includeBoundary=True)
        types, tags, conn = gmsh.model.mesh.getElements(2, tag)
        counts = Counter()
        own_tags = []
        on_boundary = set()
        for bdim, btag in gmsh.model.getBoundary([(2, tag)], oriented=False):
            bn, _, _ = gmsh.model.mesh.getNodes(bdim, abs(btag), includeBoundary=True)
            on_boundary.update(int(n) for n in bn)
        valence = Counter()
        for t, e, c in zip(types, tags, conn):
            per = gmsh.model.mesh.getElementProperties(t)[3]
            counts[int(t)] += len(c) // per
            own_tags.extend(int(x) for x in e)
            for n in c:
                if int(n) not in on_boundary:
                    valence[int(n)] += 1
        jacobians = list(gmsh.model.mesh.getElementQualities(own_tags, "minSJ")) if own_tags else []
        result["surface_entities"][str(tag)] = {
            "quads": counts[QUAD],
            "triangles": counts[TRIANGLE],
            "nodes": len(set(int(n) for n in node_tags)),
            "interior_valence": {str(k): v for k, v in sorted(Counter(valence.values()).items())},
            "min_sj": min(jacobians) if jacobians else None,
        }
    for dim, tag in gmsh.model.getPhysicalGroups():
        name = gmsh.model.getPhysicalName(dim, tag)
        nodes = set()
        counts = Counter()
        boundary_nodes = set()
        element_nodes = []
        element_tags = []
        sines = []
        for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
            node_tags, _, _ = gmsh.model.mesh.getNodes(dim, entity, includeBoundary=True)
            nodes.update(int(n) for n in node_tags)
            types, tags, conn = gmsh.model.mesh.getElements(dim, entity)
            if dim in (2, 3):
                for t, e in zip(types, tags):
                    element_tags.extend(int(x) for x in e)
            own = []
            for t, c in zip(types, conn):
                per = gmsh.model.mesh.getElementProperties(t)[3]
                counts[int(t)] += len(c) // per
                own.extend([int(x) for x in c[i : i + per]] for i in range(0, len(c), per))
            element_nodes.extend(own)
            if dim == 2 and own:
                sines.extend(element_sines(entity, own))
            if dim == 2:
                for bdim, btag in gmsh.model.getBoundary([(dim, entity)], oriented=False):
                    bn, _, _ = gmsh.model.mesh.getNodes(bdim, abs(btag), includeBoundary=True)
                    boundary_nodes.update(int(n) for n in bn)
                # embedded curves hold nodes that are inside the surface but on a curve
        if dim == 1:
            result["curves"][name] = {"nodes": len(nodes), "elements": counts[LINE]}
        elif dim == 2:
            valence = Counter()
            for element in element_nodes:
                for n in element:
                    if n not in boundary_nodes:
                        valence[n] += 1
            qualities = (
                list(gmsh.model.mesh.getElementQualities(element_tags, "minSICN"))
                if element_tags
                else []
            )
            jacobians = (
                list(gmsh.model.mesh.getElementQualities(element_tags, "minSJ"))
                if element_tags
                else []
            )
            result["surfaces"][name] = {
                "entities": sorted(int(e) for e in gmsh.model.getEntitiesForPhysicalGroup(dim, tag)),
                "min_sj": min(jacobians) if jacobians else None,
                "mean_sj": sum(jacobians) / len(jacobians) if jacobians else None,
                "min_sicn": round(min(qualities), 4) if qualities else None,
                "inverted": sum(1 for q in qualities if q <= 0),
                "min_corner_sine": round(min(min(x) for x in sines), 4) if sines else None,
                "folded": sum(1 for x in sines if min(x) <= 0),
                "quads": counts[QUAD],
                "triangles": counts[TRIANGLE],
                "other": sum(v for k, v in counts.items() if k not in (TRIANGLE, QUAD)),
                "nodes": len(nodes),
                "interior_valence": {str(k): v for k, v in sorted(Counter(valence.values()).items())},
            }
        elif dim == 3 and dimension == 3:
            qualities = (
                list(gmsh.model.mesh.getElementQualities(element_tags, "minSICN"))
                if element_tags
                else []
            )
            solid = (TETRAHEDRON, HEXAHEDRON, PRISM, PYRAMID)
            result["volumes"][name] = {
                "hexahedra": counts[HEXAHEDRON],
                "tetrahedra": counts[TETRAHEDRON],
                "prisms": counts[PRISM],
                "pyramids": counts[PYRAMID],
                "other": sum(v for k, v in counts.items() if k not in solid),
                "nodes": len(nodes),
                "min_sicn": round(min(qualities), 4) if qualities else None,
            }
    gmsh.finalize()
    print(json.dumps(result, sort_keys=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
