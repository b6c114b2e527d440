"""No inverted quad after the triangles' removal (issue 25), on real CAD parts.

`meshc_gmsh.quadify` used to leave inverted quads on gmsh's example part `as1-tu-203.stp`
(plates around holes whose arcs have one edge each: gmsh's own triangles there are folded over
the chord of an arc, and the pairing built on them; minSJ down to -45.8) and degenerate ones on
the curved triangle faces of `component8.step` (smoothing pushed the centre node of a
three-quad fan onto a boundary node: every corner sine stays the same as an edge shrinks, and
gmsh's minSJ was 0.000). Both parts go through `meshc-gmsh --compare --report` as a user runs
them: exit 0, no MISMATCH, and every face of the report has minSJ > 0 (gmsh's
`getElementQualities`); the bridge itself measures every quad it made against the CAD face's
normal and says MISMATCH when one is inverted, so exit 0 means none is.

Also: with the folded triangles not re-cut (the fix disabled), the bridge names each face left
with an inverted quad in a MISMATCH and exits 5; the pure function on the folded triangulation
gmsh gives one of those plates; and the measure of a quad inverted on purpose.

Needs `MESHC` and the `gmsh` package, like test_bridge.py.
"""

import json
import os
import re
import subprocess
import sys
import tempfile
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from meshc_gmsh import quadify  # noqa: E402

NOTE = re.compile(r"^surface (\d+): \d+ triangles left by gmsh's recombination removed .*worst corner sine (-?[\d.]+)\)$")


def example(relative):
    prefix = os.path.dirname(os.path.dirname(os.path.abspath(sys.executable)))
    path = os.path.join(prefix, "share", "doc", "gmsh", "examples", relative)
    if not os.path.exists(path):
        raise unittest.SkipTest(f"gmsh's example {relative} is not installed")
    return path


class Parts(unittest.TestCase):
    def check(self, relative, quadified_faces):
        if not os.environ.get("MESHC"):
            self.skipTest("MESHC is not set")
        with tempfile.TemporaryDirectory() as tmp:
            report = os.path.join(tmp, "report.json")
            done = subprocess.run(
                [sys.executable, "-m", "meshc_gmsh", example(relative), "-o", os.path.join(tmp, "out.msh"),
                 "--compare", "--report", report],
                capture_output=True, text=True, cwd=os.path.dirname(HERE),
            )
            self.assertNotIn("Traceback", done.stderr)
            self.assertNotIn("MISMATCH", done.stdout)
            self.assertEqual(done.returncode, 0, done.stdout + done.stderr)
            with open(report) as f:
                doc = json.load(f)
        self.assertEqual(doc["mismatches"], [])
        for face in doc["surfaces"]:
            self.assertGreater(face["min_sj"], 0, f"gmsh surface {face['surface']} ({face['scheme']}) has an inverted or degenerate element")
        notes = [NOTE.match(n) for n in doc["notes"]]
        worst = {int(m.group(1)): float(m.group(2)) for m in notes if m}
        for s in quadified_faces:
            self.assertIn(s, worst, f"surface {s}'s triangles were not removed")
        for s, sine in worst.items():
            self.assertGreater(sine, 0, f"surface {s}: a quad is inverted against the face's normal")
        return doc

    def test_as1_tu_203_has_no_inverted_quad(self):
        # the paved plates 47, 62 and 141 had a corner sine of -0.48
        self.check("api/as1-tu-203.stp", [47, 62, 141])

    def test_component8_has_no_degenerate_quad(self):
        # the curved triangle faces 2, 11 and 14 (meshed unstructured) had minSJ 0.000. The
        # bridge now cuts 10 to 14 on their B-spline faces into the triangle's three quads, but
        # those come out below minSJ 0.2 (a 1 x 1 patch at 0.09), so it meshes them
        # unstructured again (patches.py); 2's spokes do not stay on its face.
        doc = self.check("boolean/component8.step", [2, 11, 14])
        self.assertEqual([face["surface"] for face in doc["surfaces"] if face.get("patches")], [])
        weak = sorted(int(n.split(":")[0].split()[1]) for n in doc["notes"] if "on the curved face, below 0.2" in n)
        self.assertEqual(weak, [10, 11, 12, 13, 14])
        # the faces whose triangles were removed: 15 and 16 (8 triangles, two quads of 0.693,
        # every node on the boundary) came out at 0.243 and 0.157, 19 at 0.205, when only the
        # first pairing whose worst quad reached 0.2 was smoothed; now the small faces try
        # pairings up to 0.4 and the compass search runs below 0.35 (quadify.py): 0.403,
        # 0.403, 0.477, 0.477, and the 4-triangle faces 2, 10-14 0.287
        sj = {face["surface"]: face["min_sj"] for face in doc["surfaces"]}
        removed = [int(m.group(1)) for m in (NOTE.match(n) for n in doc["notes"]) if m]
        self.assertEqual(sorted(removed), [2, 10, 11, 12, 13, 14, 15, 16, 19, 20])
        for s in removed:
            self.assertGreater(sj[s], 0.25, f"surface {s}")
        for s in (15, 16, 19, 20):
            self.assertGreater(sj[s], 0.35, f"surface {s}")

    def test_a_face_left_with_inverted_quads_is_named_and_exit_5(self):
        # without re-cutting gmsh's folded triangles the plates of as1-tu-203 cannot come out
        # right: the bridge must say so, per face, not write inverted quads silently
        from unittest import mock

        from meshc_gmsh import run

        if not os.environ.get("MESHC"):
            self.skipTest("MESHC is not set")
        with tempfile.TemporaryDirectory() as tmp, \
                mock.patch.object(quadify, "_untangle", lambda xyz, triangles, normals, walls: (triangles, 0)):
            result = run(example("api/as1-tu-203.stp"), os.path.join(tmp, "out.msh"))
        self.assertEqual(result.exit_code, 5)
        named = {tag for tag, expected, _ in result.mismatches if expected == "all quads, none inverted"}
        self.assertIn("surface 47", named)
        for tag, _, got in result.mismatches:
            self.assertIn("inverted against the face's normal", got, tag)


class Folded(unittest.TestCase):
    # as1-tu-203's plate 28: a 20 x 15 rectangle around a hole of radius 5 whose four arcs have
    # one edge each (the chords make a diamond); gmsh's eight triangles, two of them folded over
    # a chord (across the quads 0-1-7-5 and 2-3-6-4, which are not convex, by the wrong diagonal)
    XYZ = [(15, 67.5, -3), (35, 67.5, -3), (15, 82.5, -3), (35, 82.5, -3),
           (30, 75, -3), (20, 75, -3), (25, 80, -3), (25, 70, -3)]
    TRIANGLES = [(5, 1, 0), (1, 5, 7), (2, 5, 0), (5, 2, 6), (1, 4, 3), (4, 1, 7), (4, 2, 3), (2, 4, 6)]
    WALLS = [(0, 1), (2, 0), (3, 2), (1, 3), (4, 6), (6, 5), (5, 7), (7, 4)]

    def test_folded_triangles_are_recut_and_every_quad_is_convex(self):
        xyz = np.array(self.XYZ, float)
        normals = np.tile([0.0, 0.0, -1.0], (len(xyz), 1))
        out, quads, stats = quadify.quadify(xyz, np.zeros((0, 4), np.int64), np.array(self.TRIANGLES), [True] * 8,
                                            None, self.WALLS, normals)
        self.assertEqual(stats["flips"], 2)
        np.testing.assert_allclose(out[:8], xyz)
        edges = {tuple(sorted((int(c[k]), int(c[(k + 1) % 4])))) for c in quads for k in range(4)}
        for wall in self.WALLS:
            self.assertIn(tuple(sorted(wall)), edges, "a boundary edge was split")
        sines = quadify.corner_sines(out, quads, np.tile([0.0, 0.0, -1.0], (len(out), 1)))
        self.assertGreater(sines.min(), 0.2)


class Measured(unittest.TestCase):
    def test_an_inverted_quad_is_counted_against_the_faces_normal(self):
        # the check the bridge makes after every removal (a MISMATCH when a quad is inverted):
        # a 2 x 2 grid on a square, then its middle node moved out past a corner
        import gmsh

        gmsh.initialize(readConfigFiles=False)
        try:
            gmsh.option.setNumber("General.Terminal", 0)
            s = gmsh.model.occ.addRectangle(0, 0, 0, 2, 2)
            gmsh.model.occ.synchronize()
            for _, c in gmsh.model.getEntities(1):
                gmsh.model.mesh.setTransfiniteCurve(c, 3)
            gmsh.model.mesh.setTransfiniteSurface(s)
            gmsh.model.mesh.setRecombine(2, s)
            gmsh.model.mesh.generate(2)
            self.assertEqual(quadify.inverted(s)[0], 0)
            self.assertAlmostEqual(quadify.inverted(s)[1], 1.0)
            (middle,), _, _ = gmsh.model.mesh.getNodes(2, s, includeBoundary=False)
            gmsh.model.mesh.setNode(int(middle), [2.5, 2.5, 0], [2.5, 2.5])
            count, worst = quadify.inverted(s)
            self.assertGreater(count, 0)
            self.assertLess(worst, 0)
        finally:
            gmsh.finalize()


if __name__ == "__main__":
    unittest.main()
