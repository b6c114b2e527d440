"""Benchmark: the triangle removal of `meshc_gmsh.quadify` on a paved surface of about 100,000
quads (issue 25; target 1 s). Not a test: run it by hand and copy its lines into BENCHMARKS.md.

    /path/to/venv/bin/python integrations/gmsh/bench_quadify.py [--cells N] [--repeat R]

The surface: a square plate of side 100 with a circular hole of radius 20, its outer sides N
intervals each (default 330) and the hole the even count nearest its length at the same size
(416 for N = 330), meshed by gmsh as
the bridge meshes paved surfaces (Delaunay, `Mesh.Algorithm = 5`, blossom recombination). Three
inputs are timed, each the best of R runs of `quadify.quadify` on arrays (the pure function:
building the dual graph, every pairing, the smoothing) and once of `quadify.surface` (the same
through the gmsh API, replacing the face's elements):

- `blossom`: gmsh's own mesh, with whatever triangles blossom left (often none at this size);
- `scattered`: the same mesh with 20 interior quads far apart each split into two triangles
  by a diagonal (`scatter`): the fixed cost on 100,000 quads plus 20 merges;
- `simple`: gmsh's simple recombination (`Mesh.RecombinationAlgorithm = 0`) on a smaller
  plate (`--simple-cells`, default 60: about 4,000 elements), which leaves about a quarter of
  its elements triangles, far more than the bridge's meshes have: the cost per pair when
  paths and smoothing regions are many.
"""

import argparse
import os
import sys
import time

import gmsh
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from meshc_gmsh import quadify  # noqa: E402


def plate(cells, recombination):
    gmsh.clear()
    gmsh.option.setNumber("Mesh.RecombinationAlgorithm", recombination)
    occ = gmsh.model.occ
    square = occ.addRectangle(0, 0, 0, 100, 100)
    hole = occ.addDisk(50, 50, 0, 20, 20)
    (surface,), _ = occ.cut([(2, square)], [(2, hole)])
    occ.synchronize()
    s = surface[1]
    for _, c in gmsh.model.getBoundary([(2, s)], oriented=False):
        lo, hi = gmsh.model.getParametrizationBounds(1, c)
        pts = gmsh.model.getValue(1, c, np.linspace(lo[0], hi[0], 65).tolist())
        p = np.asarray(pts).reshape(-1, 3)
        length = float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())
        n = cells if length < 101 else 2 * ((int(round(length * cells / 100)) + 1) // 2)
        gmsh.model.mesh.setTransfiniteCurve(c, n + 1)
    gmsh.model.mesh.setRecombine(2, s)
    gmsh.model.mesh.setAlgorithm(2, s, 5)
    gmsh.model.mesh.generate(2)
    return s


def arrays(s):
    types, _, nodes = gmsh.model.mesh.getElements(2, s)
    by = {int(t): np.asarray(n, dtype=np.int64) for t, n in zip(types, nodes)}
    inner, _, _ = gmsh.model.mesh.getNodes(2, s, includeBoundary=False, returnParametricCoord=False)
    tags, xyz, _ = gmsh.model.mesh.getNodes(returnParametricCoord=False)
    tags = np.asarray(tags, dtype=np.int64)
    order = np.argsort(tags)
    tags, xyz = tags[order], np.asarray(xyz).reshape(-1, 3)[order]
    local = lambda conn: np.searchsorted(tags, conn)
    quads = local(by.get(3, np.zeros(0, np.int64))).reshape(-1, 4)
    tris = local(by.get(2, np.zeros(0, np.int64))).reshape(-1, 3)
    fixed = ~np.isin(tags, np.asarray(inner, dtype=np.int64))
    return xyz, quads, tris, fixed


def scatter(xyz, quads, fixed, count, seed=25):
    """Split `count` interior quads, chosen at random and sharing no node, each into two
    triangles by its diagonal: the removal then merges each pair back (the shortest path is
    the shared edge), so this measures the fixed cost on a big surface and the per-pair cost
    of a merge, not long paths."""
    rng = np.random.default_rng(seed)
    interior = np.nonzero(~fixed[quads].any(axis=1))[0]
    chosen, used = [], set()
    for q in rng.permutation(interior).tolist():
        if len(chosen) == count:
            break
        if used & set(quads[q].tolist()):
            continue
        chosen.append(q)
        used.update(quads[q].tolist())
    tris = []
    for q in chosen:
        a, b, c, d = quads[q].tolist()
        tris += [[a, b, c], [a, c, d]]
    keep = np.ones(len(quads), dtype=bool)
    keep[chosen] = False
    return quads[keep], np.asarray(tris, np.int64).reshape(-1, 3)


def best_of(repeat, f):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - start)
    return min(times), out


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--cells", type=int, default=330)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--simple-cells", type=int, default=60,
                   help="outer intervals per side for the simple-recombination case (slow: thousands of triangles)")
    args = p.parse_args()
    gmsh.initialize(readConfigFiles=False)
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 1)
    try:
        for name, recombination, cells in (("blossom", 1, args.cells), ("simple", 0, args.simple_cells)):
            start = time.perf_counter()
            s = plate(cells, recombination)
            meshed = time.perf_counter() - start
            xyz, quads, tris, fixed = arrays(s)
            inputs = [(name, quads, tris)]
            if name == "blossom":
                inputs.append(("scattered",) + scatter(xyz, quads, fixed, 20))
            for label, q, t in inputs:
                seconds, (out_xyz, out_quads, stats) = best_of(args.repeat, lambda: quadify.quadify(xyz, q, t, fixed))
                print(f"{label:<10} {len(q):>7} quads {len(t):>5} triangles -> {len(out_quads):>7} quads, "
                      f"{stats['nodes_added']} nodes added, worst corner sine {stats['worst'] if stats['worst'] is not None else float('nan'):.3f}: "
                      f"quadify {seconds:.3f} s (best of {args.repeat}; gmsh meshed it in {meshed:.1f} s)")
            if len(tris):
                start = time.perf_counter()
                quadify.surface(s)
                print(f"{name:<10} quadify.surface through the gmsh API: {time.perf_counter() - start:.3f} s")
    finally:
        gmsh.finalize()


if __name__ == "__main__":
    main()
