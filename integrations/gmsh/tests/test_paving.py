"""All-quad paving (issue 25): the triangles gmsh's recombination leaves on unstructured
surfaces are removed by `meshc_gmsh.quadify`, every boundary count kept.

- Every example and fixture with a paved surface (the paved roof of `solve/paved-roof`, `holed`
  of `syntax/forms-2d`, the plates and box faces of the examples) and the submapped `u_plate`
  of `corners/w0403-deep-notch`: meshc's `.geo` export meshed by gmsh, then every surface with
  triangles quadified: 0 triangles on every surface, every physical curve exactly meshc's
  count, every quad convex (each corner's sine, signed by the face's normal, positive).
- A seeded property test over 240 random polygons (3 to 12 sides, 40% with a polygonal hole,
  random counts with an even sum), meshed as the bridge meshes unstructured surfaces (Delaunay,
  recombined), half with blossom recombination (the bridge's, a few triangles) and half with
  gmsh's simple recombination (hundreds of triangles, a harder test of the same code): 0
  triangles, exact counts, and every quad convex after smoothing (the check is convexity, which
  is stronger than a positive signed area: every corner's sine, in the polygon's plane and
  signed by its orientation, above 0.01).
- The pure function on small hand-made meshes, and the odd case.
- `meshc-gmsh` on the `.geo` of the roof: no triangles, no mismatch.

Needs `MESHC` (the meshc binary) and gmsh; `.ci/run` sets both.
"""

import glob
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import unittest

import gmsh
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))

from meshc_gmsh import quadify, run  # noqa: E402

QUAD, TRIANGLE = 3, 2


def meshc():
    found = os.environ.get("MESHC")
    if not found:
        raise unittest.SkipTest("MESHC is not set")
    return found


def element_counts(dim, tag):
    types, elements, _ = gmsh.model.mesh.getElements(dim, tag)
    return {int(t): len(e) for t, e in zip(types, elements)}


def worst_corner(tag):
    """The worst corner sine of surface `tag`'s quads, signed by the face's normal (the sum of
    its elements' area vectors: the face is planar)."""
    _, _, nodes = gmsh.model.mesh.getElements(2, tag)
    types = gmsh.model.mesh.getElements(2, tag)[0]
    conn = [n for t, n in zip(types, nodes) if t == QUAD]
    if not conn:
        return None
    quads = np.asarray(conn[0], dtype=np.int64).reshape(-1, 4)
    tags, xyz, _ = gmsh.model.mesh.getNodes()
    pos = dict(zip(np.asarray(tags, dtype=np.int64).tolist(), np.asarray(xyz).reshape(-1, 3).tolist()))
    p = np.array([[pos[v] for v in q] for q in quads.tolist()])
    normal = np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1]).sum(axis=0)
    normal /= np.linalg.norm(normal)
    worst = np.inf
    for k in range(4):
        u = p[:, (k + 1) % 4] - p[:, k]
        v = p[:, k - 1] - p[:, k]
        s = np.cross(u, v) @ normal / (np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1))
        worst = min(worst, float(s.min()))
    return worst


def paved_files():
    """Examples and fixtures that meshc solves with at least one paved surface, plus the
    submapped u_plate (issue 25 names it)."""
    out = []
    for path in sorted(glob.glob(os.path.join(ROOT, "examples", "*.mesh"))
                       + glob.glob(os.path.join(ROOT, "tests", "cases", "*", "*.mesh"))):
        done = subprocess.run([meshc(), "solve", path, "--format", "json"], capture_output=True, text=True)
        try:
            answer = json.loads(done.stdout)
        except ValueError:
            continue
        if answer.get("status") != "solved":
            continue
        schemes = {s["scheme"] for s in answer.get("surfaces", [])}
        if "pave" in schemes or path.endswith("w0403-deep-notch.mesh"):
            out.append((path, answer))
    return out


class Fixtures(unittest.TestCase):
    def test_every_paved_example_and_fixture_is_all_quads_with_meshcs_counts(self):
        files = paved_files()
        names = {os.path.relpath(p, ROOT) for p, _ in files}
        for wanted in ("tests/cases/solve/paved-roof.mesh", "tests/cases/syntax/forms-2d.mesh",
                       "tests/cases/corners/w0403-deep-notch.mesh", "examples/plate-with-hole.mesh",
                       "examples/box-with-hole.mesh"):
            self.assertIn(wanted, names)
        removed = {}
        with tempfile.TemporaryDirectory() as tmp:
            for path, answer in files:
                geo = os.path.join(tmp, os.path.basename(path) + ".geo")
                done = subprocess.run([meshc(), "solve", path, "--emit", "geo", "-o", geo], capture_output=True, text=True)
                self.assertEqual(done.returncode, 0, f"{path}: {done.stderr}")
                counts = {c["name"]: c["intervals"] for c in answer["curves"]}
                gmsh.initialize(readConfigFiles=False)
                try:
                    gmsh.option.setNumber("General.Terminal", 0)
                    gmsh.open(geo)
                    gmsh.model.mesh.generate(2)
                    for _, s in gmsh.model.getEntities(2):
                        before = element_counts(2, s).get(TRIANGLE, 0)
                        stats = quadify.surface(s)
                        if stats is not None:
                            removed[(os.path.relpath(path, ROOT), s)] = before
                        got = element_counts(2, s)
                        self.assertEqual(got.get(TRIANGLE, 0), 0, f"{path}: surface {s} keeps triangles")
                        self.assertEqual(set(got) - {QUAD}, set(), f"{path}: surface {s}: {got}")
                        worst = worst_corner(s)
                        self.assertGreater(worst, 0.01, f"{path}: surface {s} has a quad that is not convex")
                    for dim, group in gmsh.model.getPhysicalGroups(1):
                        name = gmsh.model.getPhysicalName(dim, group)
                        if name not in counts:
                            continue
                        edges = sum(element_counts(1, c).get(1, 0) for c in gmsh.model.getEntitiesForPhysicalGroup(1, group))
                        self.assertEqual(edges, counts[name], f"{path}: curve {name}")
                finally:
                    gmsh.finalize()
        # the roof of issue 25 had 4 triangles, holed 2
        roof = [n for (f, _), n in removed.items() if f.endswith("paved-roof.mesh")]
        holed = [n for (f, _), n in removed.items() if f.endswith("forms-2d.mesh")]
        self.assertEqual(roof, [4])
        self.assertEqual(holed, [2])
        print(f"\n{len(files)} files, triangles removed on {len(removed)} surfaces: "
              + ", ".join(f"{f} s{s} ({n})" for (f, s), n in sorted(removed.items())))

    def test_meshc_gmsh_meshes_the_roof_all_quads(self):
        roof = os.path.join(ROOT, "tests", "cases", "solve", "paved-roof.mesh")
        with tempfile.TemporaryDirectory() as tmp:
            geo = os.path.join(tmp, "roof.geo")
            subprocess.run([meshc(), "solve", roof, "--emit", "geo", "-o", geo], check=True, capture_output=True)
            result = run(geo, os.path.join(tmp, "roof.msh"), keep=True, meshc=meshc())
            self.assertEqual(result.errors, [])
            self.assertEqual(result.mismatches, [])
            self.assertEqual(result.exit_code, 0)
            self.assertEqual([m.others for m in result.meshc.surfaces.values()], [0, 0])
            self.assertEqual(list(result.meshc.quadified), [2])
            self.assertTrue(any("4 triangles left by gmsh's recombination removed" in n for n in result.notes))
            counts = {c["name"]: c["intervals"] for c in result.answer["curves"]}
            self.assertEqual(sorted(counts.values()), [2, 2, 5, 5, 12, 12])
            self.assertEqual(result.meshc.edges, counts)


def gmsh_example(*parts):
    """A file shipped with the gmsh package (share/doc/gmsh/...)."""
    return os.path.join(sys.prefix, "share", "doc", "gmsh", *parts)


class RealParts(unittest.TestCase):
    """gmsh's tutorial t13 (an STL classified into discrete faces) through the bridge: gmsh's
    own quads on its paved faces were as poor as minSJ 0.007 (face 2, far from any triangle),
    and only the quads near a removed triangle were smoothed; now every poor quad of a paved
    face is (`quadify._polish`). Measured: every converted face at minSJ 0.325 or more."""

    @classmethod
    def setUpClass(cls):
        cls.model = gmsh_example("tutorials", "t13.geo")
        with tempfile.TemporaryDirectory() as tmp:
            cls.result = run(cls.model, os.path.join(tmp, "t13.msh"), meshc=meshc())

    def test_t13s_paved_faces_have_min_sj_above_0_3(self):
        result = self.result
        self.assertEqual((result.exit_code, result.errors, result.mismatches), (0, [], []))
        paved = [s for s in result.answer["surfaces"] if s["scheme"] == "pave"]
        self.assertGreaterEqual(len(paved), 8)
        self.assertGreaterEqual(len(result.meshc.quadified), 6)
        for s, got in result.meshc.surfaces.items():
            self.assertEqual(got.others, 0, f"surface {s}")
            self.assertGreater(got.min_sj, 0.3, f"surface {s}")
        for s, stats in result.meshc.quadified.items():
            self.assertEqual(stats["inverted"], 0, f"surface {s}")

    def test_t13s_discrete_points_are_read_before_gmshs_1d_mesh_is_cleared(self):
        # A discrete point sits where its mesh node is; once the bridge has measured gmsh's 1D
        # mesh and cleared it, gmsh read t13's point 11 from freed memory, (-15.358, 4.7e-310,
        # 0) in some runs: a wrong vertex, or a zero-length piece (E0304). The converted
        # vertices must be the model's points as gmsh reads them before any mesh.
        gmsh.initialize(readConfigFiles=False)
        try:
            gmsh.option.setNumber("General.Terminal", 0)
            gmsh.open(self.model)
            points = {t: list(gmsh.model.getValue(0, t, [])) for _, t in gmsh.model.getEntities(0)}
        finally:
            gmsh.finalize()
        self.assertEqual(self.result.exit_code, 0, self.result.errors)
        written = {}
        for line in self.result.mesh_text.splitlines():
            if line.startswith("vertex p"):
                name, rest = line.split(" ", 2)[1:]
                written[int(name[1:])] = [float(x) for x in rest.strip("()").split(",")]
        self.assertEqual(set(written), set(points))
        for t, xyz in written.items():
            self.assertLess(math.dist(xyz, points[t]), 1e-6, f"point {t}: {xyz}, gmsh {points[t]}")


def random_polygon(rng, model):
    """A random simple polygon (star-shaped around the origin), maybe with a polygonal hole,
    with random counts whose sum is even, meshed as the bridge meshes unstructured surfaces.
    Returns the surface tag and its (curve, count) pairs."""
    n = rng.randint(3, 12)
    angles = [2 * math.pi * k / n + rng.uniform(-0.3, 0.3) * 2 * math.pi / n for k in range(n)]
    pts = [(10 * r * math.cos(a), 10 * r * math.sin(a)) for r, a in ((rng.uniform(0.6, 1.4), a) for a in angles)]
    size = rng.uniform(0.6, 2.0)
    counts = [max(1, round(math.dist(pts[i], pts[(i + 1) % n]) / size * rng.uniform(0.6, 1.6))) for i in range(n)]
    hole = []
    if rng.random() < 0.4:
        def distance(a, b):
            t = max(0, min(1, -(a[0] * (b[0] - a[0]) + a[1] * (b[1] - a[1])) / ((b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2)))
            return math.hypot(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
        radius = rng.uniform(0.25, 0.6) * min(distance(pts[i], pts[(i + 1) % n]) for i in range(n))
        m = rng.randint(3, 6)
        hole = [(radius * math.cos(2 * math.pi * k / m), radius * math.sin(2 * math.pi * k / m)) for k in range(m)]
        hole_counts = [max(2, round(math.dist(hole[k], hole[(k + 1) % m]) / size * rng.uniform(0.7, 1.4))) for k in range(m)]
    else:
        hole_counts = []
    if (sum(counts) + sum(hole_counts)) % 2:
        counts[rng.randrange(n)] += 1
    geo = gmsh.model.geo
    points = [geo.addPoint(x, y, 0) for x, y in pts]
    curves = [geo.addLine(points[i], points[(i + 1) % n]) for i in range(n)]
    loops = [geo.addCurveLoop(curves)]
    pairs = list(zip(curves, counts))
    if hole:
        hp = [geo.addPoint(x, y, 0) for x, y in hole]
        hc = [geo.addLine(hp[i], hp[(i + 1) % len(hp)]) for i in range(len(hp))]
        loops.append(geo.addCurveLoop(hc))
        pairs += list(zip(hc, hole_counts))
    s = geo.addPlaneSurface(loops)
    geo.synchronize()
    for c, k in pairs:
        gmsh.model.mesh.setTransfiniteCurve(c, k + 1)
    gmsh.model.mesh.setRecombine(2, s)
    gmsh.model.mesh.setAlgorithm(2, s, 5)
    return s, pairs


class Property(unittest.TestCase):
    def test_random_paved_polygons_come_out_all_quads_convex_with_their_counts(self):
        rng = random.Random(25)
        gmsh.initialize(readConfigFiles=False)
        quadified = removed = 0
        worst_all = sj_all = 1.0
        try:
            gmsh.option.setNumber("General.Terminal", 0)
            gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
            gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 1)
            for case in range(240):
                gmsh.clear()
                gmsh.option.setNumber("Mesh.RecombinationAlgorithm", 1 if case % 2 else 0)
                s, pairs = random_polygon(rng, case)
                gmsh.model.mesh.generate(2)
                before = element_counts(2, s).get(TRIANGLE, 0)
                stats = quadify.surface(s)
                if stats is not None:
                    quadified += 1
                    removed += before
                got = element_counts(2, s)
                self.assertEqual(got.get(TRIANGLE, 0), 0, f"case {case}")
                for c, k in pairs:
                    self.assertEqual(element_counts(1, c).get(1, 0), k, f"case {case}: curve {c}")
                worst = worst_corner(s)
                self.assertGreater(worst, 0.01, f"case {case}: a quad is not convex")
                worst_all = min(worst_all, worst)
                # gmsh's own measure: 0.304 at worst (0.212 when only the first pairing to
                # reach 0.2 was smoothed and the compass search stopped at 0.2)
                tags, _ = gmsh.model.mesh.getElementsByType(QUAD, s)
                sj = min(gmsh.model.mesh.getElementQualities(list(tags), "minSJ"))
                self.assertGreater(sj, 0.25, f"case {case}: minSJ")
                sj_all = min(sj_all, sj)
        finally:
            gmsh.finalize()
        self.assertGreater(quadified, 120, "too few polygons had triangles to remove")
        print(f"\n240 polygons, {quadified} with triangles ({removed} removed), worst corner sine {worst_all:.3f}, "
              f"worst minSJ {sj_all:.3f}")


def surface_mesh(quads, triangles, xyz, fixed):
    return quadify.quadify(np.array(xyz, float), np.array(quads, np.int64).reshape(-1, 4),
                           np.array(triangles, np.int64).reshape(-1, 3), fixed)


class Pure(unittest.TestCase):
    def test_two_neighbouring_triangles_become_one_quad(self):
        xyz = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
        _, quads, stats = surface_mesh([], [(0, 1, 2), (0, 2, 3)], xyz, [True] * 4)
        self.assertEqual(len(quads), 1)
        self.assertEqual(sorted(quads[0].tolist()), [0, 1, 2, 3])
        self.assertEqual(stats["nodes_added"], 0)

    def test_a_path_through_a_quad_splits_it_and_keeps_the_boundary(self):
        # triangle 0-1-5 | quad 1-2-4-5 | triangle 2-3-4, every node on the boundary
        xyz = [(0, 0.5, 0), (1, 0, 0), (2, 0, 0), (3, 0.5, 0), (2, 1, 0), (1, 1, 0)]
        out, quads, stats = surface_mesh([(1, 2, 4, 5)], [(0, 1, 5), (2, 3, 4)], xyz, [True] * 6)
        # the quad is crossed through opposite edges (1-5 and 2-4): two quads; each triangle one
        self.assertEqual(len(quads), 4)
        self.assertEqual(stats["nodes_added"], 2)
        edges = {tuple(sorted((int(c[k]), int(c[(k + 1) % 4])))) for c in quads for k in range(4)}
        for boundary in ((0, 1), (1, 2), (2, 3), (3, 4), (4, 5), (0, 5)):
            self.assertIn(boundary, edges, "a boundary edge was split")
        # the boundary nodes did not move; the two new ones stay on the line y = 0.5 between
        # the quad's sides (the mesh is symmetric about it), where every quad is convex
        np.testing.assert_allclose(out[:6], np.array(xyz, float))
        np.testing.assert_allclose(out[6:, 1], [0.5, 0.5], atol=1e-9)
        a, b = sorted(out[6:, 0].tolist())
        self.assertLess(1.0, a)
        self.assertLess(a, b)
        self.assertLess(b, 2.0)
        for c in quads.tolist():
            self.assertGreater(quadify.quad_quality([tuple(p) for p in out.tolist()], c, [(0, 0, 1)] * len(out)), 0.3)

    def test_a_quad_no_node_can_mend_is_recut_with_its_neighbour(self):
        # a 2 x 1 rectangle, every node on the boundary, cut by the diagonal 2-5 into two quads
        # with a straight corner each (at 1 and at 4, between three fixed nodes): re-cut along
        # 1-4 into the two unit squares (the plate with 54 bosses had such a quad at minSJ 0.010)
        xyz = [(0, 0, 0), (1, 0, 0), (2, 0, 0), (2, 1, 0), (1, 1, 0), (0, 1, 0)]
        out, quads, stats = surface_mesh([(0, 1, 2, 5), (2, 3, 4, 5)], [], xyz, [True] * 6)
        self.assertEqual(stats["recut"], 1)
        self.assertEqual(sorted(sorted(q) for q in quads.tolist()), [[0, 1, 4, 5], [1, 2, 3, 4]])
        np.testing.assert_allclose(out, np.array(xyz, float))
        self.assertGreater(quadify.corner_sines(out, quads, np.tile([0.0, 0.0, 1.0], (len(out), 1))).min(), 0.99)

    def test_an_odd_number_of_triangles_is_an_error(self):
        xyz = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (2, 0.5, 0)]
        with self.assertRaises(quadify.OddTriangles):
            surface_mesh([], [(0, 1, 2), (0, 2, 3), (1, 4, 2)], xyz, [True] * 5)


if __name__ == "__main__":
    unittest.main()
