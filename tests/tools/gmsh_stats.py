#!/usr/bin/env python3
"""Mesh a .geo file with gmsh (2D) and print what came out, as JSON, on the last stdout line.

Usage: gmsh_stats.py FILE.geo

Prints {"warnings": [...], "errors": [...], "curves": {name: {"nodes": n, "elements": e}},
"curve_entities": {tag: {"nodes": n, "elements": e}},
"surfaces": {name: {"quads": q, "triangles": t, "other": o, "nodes": n,
"interior_valence": {...}}}},
keyed by the names of the file's physical groups (`curve_entities`: every gmsh curve, by tag,
so the pieces of one named curve can be checked one by one). Node counts include the entity's boundary
(a curve of n intervals has n + 1 nodes). `interior_valence` counts the interior nodes of a
surface by how many of its elements meet there (a structured grid has only 4). Exits 0 when
gmsh ran, even if meshing failed (that shows in "errors").
"""
import json
import sys
from collections import Counter

import gmsh

LINE, TRIANGLE, QUAD = 1, 2, 3


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    gmsh.initialize(["gmsh", "-nopopup"], readConfigFiles=False)
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.logger.start()
    result = {"warnings": [], "errors": [], "curves": {}, "curve_entities": {}, "surfaces": {}}
    try:
        gmsh.open(sys.argv[1])
        gmsh.model.mesh.generate(2)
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
    for dim, tag in gmsh.model.getPhysicalGroups():
        name = gmsh.model.getPhysicalName(dim, tag)
        nodes = set()
        counts = Counter()
        boundary_nodes = set()
        element_nodes = []
        for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
            node_tags, _, _ = gmsh.model.mesh.getNodes(dim, entity, includeBoundary=True)
            nodes.update(int(n) for n in node_tags)
            types, _, conn = gmsh.model.mesh.getElements(dim, entity)
            for t, c in zip(types, conn):
                per = gmsh.model.mesh.getElementProperties(t)[3]
                counts[int(t)] += len(c) // per
                element_nodes.extend(
                    [int(x) for x in c[i : i + per]] for i in range(0, len(c), per)
                )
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
            result["surfaces"][name] = {
                "quads": counts[QUAD],
                "triangles": counts[TRIANGLE],
                "other": sum(v for k, v in counts.items() if k not in (TRIANGLE, QUAD)),
                "nodes": len(nodes),
                "interior_valence": {str(k): v for k, v in sorted(Counter(valence.values()).items())},
            }
    gmsh.finalize()
    print(json.dumps(result, sort_keys=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
