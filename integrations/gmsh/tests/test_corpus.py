"""The CAD corpus: real B-rep parts through `meshc-gmsh PART --compare`, as a user runs it.

The parts are the STEP files that ship with gmsh's PyPI package (`share/doc/gmsh/examples/`
and `tutorials/`, duplicates by content left out) and the parts `parts.py` builds with gmsh's
OpenCASCADE API (cylinders, holes, fillets, chamfers, a boss, cones, a torus, spheres,
revolved profiles, a pipe, a stepped shaft, a flange with bolt holes, elliptic and spline
extrusions, a bracket, a plate of more than 200 faces). Each must exit 0 with no traceback and
no `MISMATCH` (every curve meshed with meshc's count, every mapped face the assigned grid of
quads only, read from the `--report` JSON), no mapped face below minSJ 0.2, no face with an
inverted or degenerate element (minSJ > 0), and convert at least one face unless every face is one meshc cannot take (a sphere, a torus).
With `MESHC_CORPUS_TABLE=FILE` the test writes the table of BENCHMARKS.md there.

Needs `MESHC` and the `gmsh` package, like test_bridge.py.
"""

import glob
import hashlib
import json
import os
import re
import subprocess
import sys
import tempfile
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

import parts  # noqa: E402
from meshc_gmsh import run  # noqa: E402

TIME_LIMIT = "60"
"""meshc's interval time limit for each part (none of the corpus needs it today)."""

MAPPED_MIN_SJ = 0.2
"""No mapped face of the corpus is worse than this (gmsh's minSJ; the issue's bar)."""

# Parts every face of which meshc cannot take: nothing converted is expected.
NOTHING_CONVERTED = {"sphere", "torus", "step_header_data.stp"}

SUMMARY = re.compile(r"^meshed (\d+) surfaces \((\d+) mapped, (\d+) structured grids\), (\d+) curves", re.M)


def gmsh_step_files():
    """gmsh's own STEP examples, one per distinct content."""
    prefix = os.path.dirname(os.path.dirname(os.path.abspath(sys.executable)))
    doc = os.path.join(prefix, "share", "doc", "gmsh")
    found, seen = [], set()
    for path in sorted(glob.glob(os.path.join(doc, "**", "*.st*p"), recursive=True)):
        with open(path, "rb") as f:
            digest = hashlib.sha256(f.read()).hexdigest()
        if digest not in seen:
            seen.add(digest)
            found.append(path)
    return found


class Corpus(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.models = {}
        for path in gmsh_step_files():
            cls.models[os.path.basename(path)] = path
        for name in parts.PARTS:
            path = os.path.join(cls.tmp.name, f"{name}.step")
            parts.build(name, path)
            cls.models[name] = path
        cls.rows = []

    @classmethod
    def tearDownClass(cls):
        table = os.environ.get("MESHC_CORPUS_TABLE")
        if table:
            with open(table, "w") as f:
                f.write("| part | faces | converted | mapped | curves | result | minSJ meshc | minSJ gmsh auto | mapped gmsh auto | time |\n")
                f.write("|---|---|---|---|---|---|---|---|---|---|\n")
                for row in cls.rows:
                    f.write("| " + " | ".join(row) + " |\n")
        cls.tmp.cleanup()

    def test_every_part_meshes_with_meshcs_counts(self):
        self.assertGreaterEqual(len(gmsh_step_files()), 3, "gmsh's STEP examples were not found")
        self.assertGreaterEqual(len(parts.PARTS), 15)
        for name, path in self.models.items():
            for flags in ([], ["--split-seams"]):
                with self.subTest(part=name, flags=flags):
                    self.part(name, path, flags)

    def part(self, name, path, flags):
        out_path = os.path.join(self.tmp.name, f"{name}.msh")
        report_path = os.path.join(self.tmp.name, f"{name}.json")
        start = time.perf_counter()
        done = subprocess.run(
            [sys.executable, "-m", "meshc_gmsh", path, "-o", out_path, "--compare", "--time-limit", TIME_LIMIT,
             "--report", report_path, *flags],
            capture_output=True, text=True, cwd=os.path.dirname(HERE),
        )
        seconds = time.perf_counter() - start
        self.assertNotIn("Traceback", done.stderr)
        self.assertNotIn("MISMATCH", done.stdout)
        self.assertEqual(done.returncode, 0, done.stderr)
        with open(report_path) as f:
            doc = json.load(f)
        self.assertEqual(doc["mismatches"], [])
        for c in doc["curves"]:
            self.assertEqual(c["edges"], c["intervals"], f"gmsh curve {c['curve']}")
        # Every auto map below minSJ 0.2 on the real face was given back to meshc and none kept.
        self.assertEqual(doc.get("real_faces", {}).get("kept", []), [])
        for face in doc["surfaces"]:
            # no inverted or degenerate element on any face meshc took (issue 25: the quads
            # the triangles' removal makes included)
            self.assertGreater(face["min_sj"], 0, f"gmsh surface {face['surface']} ({face['scheme']})")
            if face["mapped"]:
                self.assertEqual(face["grid"], face["assigned_grid"], f"gmsh surface {face['surface']}")
                self.assertEqual(face["other"], 0)
                self.assertGreaterEqual(face["min_sj"], MAPPED_MIN_SJ, f"gmsh surface {face['surface']}")
        m = SUMMARY.search(done.stdout)
        self.assertIsNotNone(m, done.stdout)
        converted, mapped, structured, curves = map(int, m.groups())
        self.assertLessEqual(mapped, structured, "every mapped face is a structured grid")
        if name in NOTHING_CONVERTED:
            self.assertEqual(converted, 0)
        else:
            self.assertGreater(converted, 0, done.stdout)
        faces = converted + len(re.findall(r"^gmsh surface \d+ left to gmsh", done.stdout, re.M))
        sj = re.search(r"^minimum scaled Jacobian\s+(\S+)\s+(\S+)", done.stdout, re.M)
        auto = re.search(r"^mapped surfaces\s+\d+\s+(\d+)", done.stdout, re.M)
        self.rows.append([
            name + (" (split seams)" if flags else ""), str(faces), str(converted), str(mapped), str(curves),
            "exit 0", sj.group(1) if sj else "-", sj.group(2) if sj else "-", auto.group(1) if auto else "-",
            f"{seconds:.1f} s",
        ])

    def test_split_seams_maps_the_cylinders_of_a_pipe_a_shaft_and_a_flange(self):
        # Without --split-seams each cylinder is left to gmsh for its seam; with it, each is
        # two four-sided halves, and every half is mapped.
        for name, cylinders in (("pipe", 2), ("stepped_shaft", 3), ("flange", 8)):
            with self.subTest(part=name):
                plain = run(self.models[name], os.path.join(self.tmp.name, f"{name}-plain.msh"))
                self.assertEqual(plain.exit_code, 0, plain.errors)
                seams = [w for w in plain.conversion.skipped.values() if "is its seam" in w]
                self.assertEqual(len(seams), cylinders)
                result = run(self.models[name], os.path.join(self.tmp.name, f"{name}.msh"), split_seams=True,
                             compare=True)
                self.assertEqual(result.exit_code, 0, result.errors)
                self.assertEqual(result.mismatches, [])
                self.assertEqual(result.conversion.skipped, {})
                self.assertEqual(sum("split in two along the ruling" in n for n in result.notes), cylinders)
                halves = [s for s in result.conversion.surfaces
                          if result.meshc.surfaces[s].structured and s in [m.surface for m in result.mapped]]
                self.assertGreaterEqual(len(halves), 2 * cylinders)
                for m in result.mapped:
                    got = result.meshc.surfaces[m.surface]
                    self.assertEqual(got.grid, tuple(sorted(m.grid)))
                    self.assertGreater(got.min_sj, 0.2)

    def test_maps_below_minsj_on_the_real_face_are_given_back_to_meshc(self):
        # The thin bracket's two planar L faces and the curved bracket's inner L face (a
        # cylinder): meshc's own check lets their maps through, gmsh's mesh of them on the CAD
        # face has minSJ below 0.2. The bridge gives each back (`--avoid-map`), meshc takes the
        # next corner set, then submap, then pave, and no mapped face is left below 0.2.
        for name, faces in (("thin_bracket", 2), ("curved_bracket", 1)):
            with self.subTest(part=name):
                mesh = os.path.join(self.tmp.name, f"{name}.mesh")
                result = run(self.models[name], os.path.join(self.tmp.name, f"{name}.msh"), write_mesh=mesh)
                self.assertEqual(result.exit_code, 0, result.errors)
                self.assertEqual(result.mismatches, [])
                changes = result.real_faces.changes
                self.assertEqual(len(changes), faces, result.real_faces)
                self.assertEqual(result.real_faces.kept, {})
                # Without the feedback meshc maps each of them on the corners given up first.
                done = subprocess.run([os.environ["MESHC"], "solve", mesh, "--format", "json"],
                                      capture_output=True, text=True)
                self.assertEqual(done.returncode, 0, done.stderr)
                plain = {s["name"]: s for s in json.loads(done.stdout)["surfaces"]}
                answer = {s["name"]: s for s in result.answer["surfaces"]}
                for s, change in changes.items():
                    first, sj = change.tried[0]
                    self.assertLess(sj, 0.2)
                    self.assertEqual(plain[f"s{s}"]["scheme"], "map")
                    self.assertEqual([c["vertex"] for c in plain[f"s{s}"]["corners"]], first)
                    self.assertNotEqual((answer[f"s{s}"]["scheme"], answer[f"s{s}"]["corners"]),
                                        ("map", plain[f"s{s}"]["corners"]))
                    self.assertEqual(change.scheme, answer[f"s{s}"]["scheme"])
                    if change.scheme == "map":
                        self.assertNotIn(change.corners, [k for k, _ in change.tried])
                # Every face whose layout differs from meshc's first answer is reported: given
                # back, or changed with them (`also`).
                layout = lambda f: (f["scheme"], f["corners"])
                moved = {int(n[1:]) for n, f in answer.items() if layout(f) != layout(plain[n])}
                self.assertEqual(moved, set(changes) | set(result.real_faces.also))
                for m in result.mapped:
                    self.assertGreaterEqual(result.meshc.surfaces[m.surface].min_sj, 0.2, f"gmsh surface {m.surface}")
                # The --avoid-map values reproduce the answer with meshc alone.
                args = [x for a in result.real_faces.avoid for x in ("--avoid-map", a)]
                again = subprocess.run([os.environ["MESHC"], "solve", mesh, "--format", "json", *args],
                                       capture_output=True, text=True)
                self.assertEqual(json.loads(again.stdout)["surfaces"], result.answer["surfaces"])

    def test_report_says_which_faces_changed_on_the_real_face(self):
        path = os.path.join(self.tmp.name, "thin.json")
        done = subprocess.run(
            [sys.executable, "-m", "meshc_gmsh", self.models["thin_bracket"], "-o",
             os.path.join(self.tmp.name, "t.msh"), "--report", path],
            capture_output=True, text=True, cwd=os.path.dirname(HERE),
        )
        self.assertEqual(done.returncode, 0, done.stderr)
        lines = re.findall(r"^surface (\d+): map below minSJ 0.2 on the real face \(map on [p\d ]+ gmsh minSJ (0\.\d+)\): now (\w+)",
                           done.stdout, re.M)
        self.assertEqual(len(lines), 2, done.stdout)
        with open(path) as f:
            real = json.load(f)["real_faces"]
        self.assertEqual(real["min_sj"], 0.2)
        self.assertEqual(real["kept"], [])
        self.assertEqual(sorted(c["surface"] for c in real["changed"]), sorted(int(s) for s, _, _ in lines))
        for c, (s, sj, scheme) in zip(sorted(real["changed"], key=lambda c: c["surface"]), sorted(lines)):
            self.assertEqual(c["scheme"], scheme)
            self.assertAlmostEqual(c["given_up"][0]["min_sj"], float(sj), places=3)
            self.assertLess(c["given_up"][0]["min_sj"], 0.2)
            self.assertEqual(len(c["given_up"][0]["corners"]), 4)
            self.assertGreaterEqual(c["min_sj"], 0.2)
        self.assertEqual(len(real["avoid_map"]), 2)

    def test_an_explicit_map_below_minsj_on_the_real_face_is_kept_and_named(self):
        # `--scheme map`: meshc never changes an explicit scheme, so the bridge gives nothing
        # back; the two L faces, folded on the real face, are named with the reason.
        result = run(self.models["thin_bracket"], os.path.join(self.tmp.name, "tm.msh"), scheme="map")
        self.assertEqual(result.exit_code, 0, result.errors)
        self.assertEqual(result.real_faces.changes, {})
        self.assertEqual(result.real_faces.avoid, [])
        self.assertEqual(len(result.real_faces.kept), 2, result.real_faces.kept)
        for s, (sj, why) in result.real_faces.kept.items():
            self.assertLess(sj, 0.2)
            self.assertAlmostEqual(sj, result.meshc.surfaces[s].min_sj, places=6)
            self.assertIn("explicit map", why)

    def test_report_file_lists_every_face_and_curve(self):
        path = os.path.join(self.tmp.name, "pipe.json")
        done = subprocess.run(
            [sys.executable, "-m", "meshc_gmsh", self.models["pipe"], "-o", os.path.join(self.tmp.name, "p.msh"),
             "--split-seams", "--compare", "--report", path],
            capture_output=True, text=True, cwd=os.path.dirname(HERE),
        )
        self.assertEqual(done.returncode, 0, done.stderr)
        with open(path) as f:
            doc = json.load(f)
        self.assertEqual((doc["version"], doc["exit_code"], doc["status"]), (1, 0, "solved"))
        self.assertEqual(len(doc["surfaces"]), 6)
        self.assertEqual(doc["left_to_gmsh"], [])
        self.assertEqual(doc["mismatches"], [])
        mapped = [s for s in doc["surfaces"] if s["mapped"]]
        self.assertEqual(len(mapped), 4, "the four half cylinders")
        for s in mapped:
            self.assertEqual(s["scheme"], "map")
            self.assertEqual(s["grid"], s["assigned_grid"])
            self.assertEqual(s["quads"], s["grid"][0] * s["grid"][1])
            self.assertEqual(s["other"], 0)
            self.assertGreater(s["min_sj"], 0.2)
        self.assertEqual(len(doc["curves"]), 12)
        for c in doc["curves"]:
            self.assertEqual(c["intervals"], c["edges"], c)
            self.assertGreaterEqual(c["goal"], 1)
        self.assertEqual(doc["compare"]["structured"], {"meshc": 4, "automatic": 4})

    def test_degenerate_edges_are_dropped_from_loops(self):
        # A box with every edge filleted: its eight corner patches are spheres with a
        # degenerate edge; gmsh meshes such an edge with no elements, so it must not reach meshc.
        result = run(self.models["filleted_box"], os.path.join(self.tmp.name, "f.msh"))
        self.assertEqual(result.exit_code, 0, result.errors)
        self.assertEqual(result.mismatches, [])
        self.assertEqual(result.conversion.skipped, {})
        self.assertEqual(len(result.conversion.surfaces), 26)
        # The cone's apex edge is dropped; its lateral face is left to gmsh for its seam, named.
        result = run(self.models["cone"], os.path.join(self.tmp.name, "c.msh"))
        self.assertEqual(result.exit_code, 0, result.errors)
        (why,) = result.conversion.skipped.values()
        m = re.match(r"^gmsh curve \d+ is its seam \(walked once each way\) \(after dropping degenerate gmsh curve (\d+)\)", why)
        self.assertIsNotNone(m, why)
        self.assertNotIn(f"curve c{m.group(1)} ", result.mesh_text, "no degenerate curve in the .mesh")

    def test_closed_edges_are_closed_polylines(self):
        # The caps of a cylinder, an ellipse and a closed B-spline: each one closed curve with
        # its shape, a loop by itself.
        for name in ("cylinder", "elliptic_cylinder", "spline_extrusion"):
            with self.subTest(part=name):
                result = run(self.models[name], os.path.join(self.tmp.name, f"{name}.msh"))
                self.assertEqual(result.exit_code, 0, result.errors)
                closed = re.findall(r"^curve (c\d+) (p\d+) -> (p\d+) via ", result.mesh_text, re.M)
                closed = [c for c, a, b in closed if a == b]
                self.assertEqual(len(closed), 2, result.mesh_text)
                self.assertEqual(len(result.conversion.surfaces), 2)
                for c in closed:
                    self.assertEqual(result.meshc.edges[c], next(x["intervals"] for x in result.answer["curves"] if x["name"] == c))


if __name__ == "__main__":
    unittest.main()
