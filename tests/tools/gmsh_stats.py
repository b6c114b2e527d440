#!/usr/bin/env python3
"""Mesh a .geo file with the real gmsh and print what it made, as JSON on stdout.

Usage: gmsh_stats.py FILE.geo

Output: {"warnings": [...], "errors": [...],
         "curves": {name: {"nodes": n}},
         "surfaces": {name: {"quads": q, "triangles": t, "nodes": n}}}
Names come from the physical groups meshc writes (one per curve and per surface).
"""
import json
import sys

import gmsh


def main(path):
    gmsh.initialize(["gmsh", "-nopopup"])
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.logger.start()
    out = {"warnings": [], "errors": [], "curves": {}, "surfaces": {}}
    try:
        gmsh.open(path)
        gmsh.model.mesh.generate(2)
    except Exception as e:  # gmsh raises on errors; report them as data
        out["errors"].append(str(e))
    for line in gmsh.logger.get():
        if line.startswith("Warning"):
            out["warnings"].append(line)
        elif line.startswith("Error"):
            out["errors"].append(line)
    for dim, ptag in gmsh.model.getPhysicalGroups():
        name = gmsh.model.getPhysicalName(dim, ptag)
        for tag in gmsh.model.getEntitiesForPhysicalGroup(dim, ptag):
            if dim == 1:
                nodes, _, _ = gmsh.model.mesh.getNodes(1, tag, includeBoundary=True)
                out["curves"][name] = {"nodes": len(set(nodes))}
            elif dim == 2:
                types, elems, _ = gmsh.model.mesh.getElements(2, tag)
                counts = {int(t): len(e) for t, e in zip(types, elems)}
                nodes, _, _ = gmsh.model.mesh.getNodes(2, tag, includeBoundary=True)
                out["surfaces"][name] = {
                    "quads": counts.get(3, 0),
                    "triangles": counts.get(2, 0),
                    "other": sum(v for k, v in counts.items() if k not in (2, 3)),
                    "nodes": len(set(nodes)),
                }
    gmsh.logger.stop()
    gmsh.finalize()
    json.dump(out, sys.stdout, indent=1, sort_keys=True)
    print()


if __name__ == "__main__":
    main(sys.argv[1])
