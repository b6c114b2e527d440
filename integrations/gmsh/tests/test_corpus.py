"""The CAD corpus: real B-rep parts through `meshc-gmsh PART --compare`, as a user runs it.

The parts are the STEP files that ship with gmsh's PyPI package (`share/doc/gmsh/examples/`
and `tutorials/`, duplicates by content left out) and the parts `parts.py` builds with gmsh's
OpenCASCADE API (cylinders, holes, fillets, chamfers, a boss, cones, a torus, spheres,
revolved profiles, a pipe, a stepped shaft, a flange with bolt holes, elliptic and spline
extrusions, a bracket, a plate of more than 200 faces). Each must exit 0 with no traceback and
no `MISMATCH` (every curve meshed with meshc's count, every face quads only, every mapped face
and every patch of a submapped or triangle face its assigned grid, read from the `--report`
JSON), no mapped face below minSJ 0.2, no face with an inverted or degenerate element (minSJ >
0), and convert at least one face unless every face is one meshc cannot take (a sphere, a
torus); the largest part has more than 200 faces.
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
from unittest import mock

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

import parts  # noqa: E402
from meshc_gmsh import cli, run  # noqa: E402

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


def msh_elements(path, surfaces):
    """Per surface in `surfaces`, its 2D elements in the `.msh` file at `path` by gmsh element
    type: tag -> {type: count}."""
    import gmsh

    gmsh.initialize(readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(path)
        out = {}
        for s in surfaces:
            types, tags, _ = gmsh.model.mesh.getElements(2, s)
            out[s] = {int(t): len(e) for t, e in zip(types, tags) if len(e)}
        return out
    finally:
        gmsh.finalize()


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
        cls.faces = {}  # (part, flags) -> its faces, converted or left to gmsh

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
            for flags in ([], ["--keep-seams"]):
                with self.subTest(part=name, flags=flags):
                    self.part(name, path, flags)
        # the part of more than 200 faces (many_faces) is there and went through
        self.assertGreaterEqual(max(n for (name, _), n in self.faces.items() if name in parts.PARTS), 200)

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
            # every scheme is quads only (a map its grid, a submap or triangle its patches'
            # grids, a pave and any face meshed unstructured all quads), read from the report
            # itself, not only from the bridge's exit code
            self.assertEqual(face["other"], 0, f"gmsh surface {face['surface']} ({face['scheme']})")
            self.assertGreater(face["quads"], 0, f"gmsh surface {face['surface']} ({face['scheme']})")
            for k, patch in enumerate(face.get("patches", [])):
                i, j = patch["assigned_grid"]
                self.assertEqual((sorted(patch["grid"] or []), patch["quads"], patch["other"]),
                                 (sorted((i, j)), i * j, 0), f"gmsh surface {face['surface']} patch {k}")
            if face["scheme"] in ("triangle", "submap"):
                # as its scheme: cut into its patches (one that cannot be cut, or whose patches
                # mesh weak, is given back to meshc, which chooses another scheme)
                self.assertTrue(face.get("patches"), f"gmsh surface {face['surface']} ({face['scheme']}) "
                                                     "is not cut into its patches")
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
        self.faces[name, tuple(flags)] = faces
        sj = re.search(r"^minimum scaled Jacobian\s+(\S+)\s+(\S+)", done.stdout, re.M)
        auto = re.search(r"^mapped surfaces\s+\d+\s+(\d+)", done.stdout, re.M)
        self.rows.append([
            name + (" (keep seams)" if flags else ""), str(faces), str(converted), str(mapped), str(curves),
            "exit 0", sj.group(1) if sj else "-", sj.group(2) if sj else "-", auto.group(1) if auto else "-",
            f"{seconds:.1f} s",
        ])

    def test_cylinders_of_a_pipe_a_shaft_and_a_flange_are_mapped_by_default(self):
        # With default flags every full cylinder between two circles is split along the ruling
        # opposite its seam (gmsh cannot map a face across its seam: it sees the two circles
        # as a hole) and both halves are mapped: from the --report JSON, each half the grid
        # meshc assigned, quads only, i x j of them, minSJ at least 0.2; nothing left to gmsh.
        # The pipe's bore and outside (2 cylinders), the shaft's three steps, the flange's rim,
        # bore and six bolt holes (8).
        for name, cylinders in (("pipe", 2), ("stepped_shaft", 3), ("flange", 8)):
            with self.subTest(part=name):
                doc, out = self.report(name)
                self.assertEqual(doc["exit_code"], 0, doc["errors"])
                self.assertEqual(doc["mismatches"], [])
                self.assertEqual(doc["left_to_gmsh"], [])
                self.assertTrue(doc["split_seams"])
                split = doc["seams"]["split"]
                self.assertEqual([f["type"] for f in split], ["Cylinder"] * cylinders)
                self.assertEqual(doc["seams"]["not_split"], [])
                self.assertEqual(sum("split in two along the ruling opposite its seam: now gmsh surfaces" in n
                                     for n in doc["notes"]), cylinders)
                faces = {f["surface"]: f for f in doc["surfaces"]}
                halves = [h for f in split for h in f["halves"]]
                self.assertEqual(len(halves), 2 * cylinders)
                self.assertEqual(len(set(halves)), len(halves))
                for f in split:
                    self.assertEqual(f["along"], "ruling")
                    a, b = (faces[h] for h in f["halves"])
                    # the two halves of one cylinder: the same grid (its circles' halves and
                    # the seam and the ruling are opposite sides)
                    self.assertEqual(a["assigned_grid"], b["assigned_grid"])
                for h in halves:
                    face = faces[h]
                    self.assertEqual(face["scheme"], "map", face)
                    self.assertTrue(face["mapped"] and face["structured"], face)
                    self.assertEqual(face["grid"], face["assigned_grid"], face)
                    i, j = face["grid"]
                    self.assertEqual((face["quads"], face["other"]), (i * j, 0), face)
                    self.assertEqual(face["nodes"], (i + 1) * (j + 1), face)
                    self.assertGreaterEqual(face["min_sj"], MAPPED_MIN_SJ, face)
                for c in doc["curves"]:
                    self.assertEqual(c["edges"], c["intervals"], c)
                # The written mesh: exactly those quads on each half (element type 3, 4-node
                # quadrangle), nothing else.
                quads = msh_elements(out, halves)
                for h in halves:
                    self.assertEqual(quads[h], {3: faces[h]["quads"]}, f"gmsh surface {h}")

    def test_a_cylinder_with_a_hole_is_split_clear_of_it(self):
        # The cross-drilled pipe: a radial hole through both walls on the side opposite the
        # seams, where the cut would go first. Each wall is cut along the ruling 3/8 of the way
        # round instead, clear of the hole: the half without the hole is mapped, the half with
        # it converted (paved, quads only). The drilled hole's own wall, a cylinder between two
        # closed saddle curves, is cut along its opposite ruling (its ends found where the
        # iso-line leaves the trimmed face) and both its halves are mapped.
        doc, _ = self.report("cross_drilled_pipe")
        self.assertEqual(doc["exit_code"], 0, doc["errors"])
        self.assertEqual(doc["mismatches"], [])
        self.assertEqual(doc["left_to_gmsh"], [])
        faces = {f["surface"]: f for f in doc["surfaces"]}
        split = doc["seams"]["split"]
        self.assertEqual(sorted(f["at"] for f in split), [0.375, 0.375, 0.5])
        for f in split:
            halves = [faces[h] for h in f["halves"]]
            self.assertEqual(len(halves), 2)
            mapped = [h for h in halves if h["mapped"]]
            self.assertEqual(len(mapped), 1 if f["at"] == 0.375 else 2, halves)
            for h in halves:
                self.assertEqual(h["other"], 0, h)
                self.assertGreater(h["min_sj"], 0, h)
            for h in mapped:
                i, j = h["grid"]
                self.assertEqual(h["grid"], h["assigned_grid"], h)
                self.assertEqual(h["quads"], i * j, h)
                self.assertGreaterEqual(h["min_sj"], MAPPED_MIN_SJ, h)

    def test_keep_seams_leaves_the_cylinders_to_gmsh_and_names_each_seam(self):
        for name, cylinders in (("pipe", 2), ("stepped_shaft", 3), ("flange", 8)):
            with self.subTest(part=name):
                doc, _ = self.report(name, "--keep-seams")
                self.assertEqual(doc["exit_code"], 0, doc["errors"])
                self.assertFalse(doc["split_seams"])
                self.assertEqual(doc["seams"], {"split": [], "not_split": []})
                left = [f["reason"] for f in doc["left_to_gmsh"]]
                self.assertEqual(len(left), cylinders)
                for why in left:
                    self.assertRegex(why, r"^gmsh curve \d+ is its seam \(walked once each way\).*"
                                          r" \(kept whole: --keep-seams\)$")
                self.assertFalse(any(f["mapped"] for f in doc["surfaces"] if f["surface"] in [1, 4]))
        # The Python API: run(..., split_seams=False) is the same.
        plain = run(self.models["pipe"], os.path.join(self.tmp.name, "pipe-plain.msh"), split_seams=False)
        self.assertEqual(plain.exit_code, 0, plain.errors)
        self.assertEqual(len([w for w in plain.conversion.skipped.values() if "is its seam" in w]), 2)

    def test_a_seamed_face_that_cannot_be_split_says_why(self):
        # A full torus has two seams and a sphere only its seam (and poles): one cut would
        # not open either, so each is left to gmsh with the reason; the report lists it.
        for name, why in (("torus", "it has 2 seams"), ("sphere", "its boundary is only its seam")):
            with self.subTest(part=name):
                doc, _ = self.report(name)
                self.assertEqual(doc["exit_code"], 0, doc["errors"])
                self.assertEqual(doc["seams"]["split"], [])
                (kept,) = doc["seams"]["not_split"]
                self.assertTrue(kept["reason"].startswith(why), kept)
                (left,) = doc["left_to_gmsh"]
                self.assertEqual(left["surface"], kept["surface"])
                self.assertIn(f"; not split: {kept['reason']}", left["reason"])

    def report(self, name, *flags):
        """`meshc-gmsh PART --report FILE` with `flags`: the report's JSON and the mesh's path."""
        out = os.path.join(self.tmp.name, f"{name}-default.msh")
        path = os.path.join(self.tmp.name, f"{name}-default.json")
        done = subprocess.run(
            [sys.executable, "-m", "meshc_gmsh", self.models[name], "-o", out, "--report", path, *flags],
            capture_output=True, text=True, cwd=os.path.dirname(HERE),
        )
        self.assertNotIn("Traceback", done.stderr)
        self.assertNotIn("MISMATCH", done.stdout)
        with open(path) as f:
            return json.load(f), out

    def test_maps_below_minsj_on_the_real_face_are_given_back_to_meshc(self):
        # The thin bracket's two planar L faces and the curved bracket's inner L face (a
        # cylinder): meshc's own check lets their maps through, gmsh's mesh of them on the CAD
        # face has minSJ below 0.2. The bridge gives each back (`--avoid-map`), meshc takes the
        # next corner set, then submap, then pave, and no mapped face is left below 0.2. (The
        # curved bracket's two planar triangles, whose centre is off the face, are kept as meshc
        # answers them here: given back to meshc, they change its counts so that the curved L
        # face's first map no longer passes meshc's own check, and nothing is left to give back.)
        for name, faces in (("thin_bracket", 2), ("curved_bracket", 1)):
            with self.subTest(part=name), mock.patch.object(cli.GivenBack, "add", lambda self, result, uncut: False):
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

    def test_triangles_that_cannot_be_cut_or_mesh_weak_are_given_back_to_meshc(self):
        # component8's B-spline triangles: five (surfaces 10-14) are cut into 1 x 1 patches
        # that gmsh meshes at minSJ 0.091 on the face, four more (15, 16, 19, 20) break the
        # fragment and one (2) cannot be cut on the face. Each is given back to meshc
        # (`--avoid-scheme sN=triangle`), which paves it (three vertices): every face comes
        # out as the scheme of meshc's answer, and the values reproduce it with meshc alone.
        mesh = os.path.join(self.tmp.name, "c8.mesh")
        result = run(self.models["component8.step"], os.path.join(self.tmp.name, "c8.msh"), write_mesh=mesh)
        self.assertEqual(result.exit_code, 0, result.errors)
        self.assertEqual(result.mismatches, [])
        given = {int(re.match(r"surface (\d+): triangle given back to meshc", n).group(1))
                 for n in result.notes if re.match(r"surface \d+: triangle given back to meshc", n)}
        self.assertEqual(given, {2, 10, 11, 12, 13, 14, 15, 16, 19, 20}, result.notes)
        answer = {s["name"]: s for s in result.answer["surfaces"]}
        for s in given:
            self.assertEqual(answer[f"s{s}"]["scheme"], "pave")
            self.assertIn("triangle is given up by --avoid-scheme", answer[f"s{s}"]["auto"])
            got = result.meshc.surfaces[s]
            self.assertEqual(got.others, 0, f"gmsh surface {s}")
            self.assertGreater(got.min_sj, 0.2, f"gmsh surface {s}")
        self.assertFalse([s for s in answer.values() if s["scheme"] == "triangle"], "a triangle left")
        values = sorted(f"s{s}=triangle" for s in given)
        args = [x for v in values for x in ("--avoid-scheme", v)]
        args += [x for a in (result.real_faces.avoid if result.real_faces else []) for x in ("--avoid-map", a)]
        again = subprocess.run([os.environ["MESHC"], "solve", mesh, "--format", "json", *args],
                               capture_output=True, text=True)
        self.assertEqual(again.returncode, 0, again.stderr)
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
        # The cone's apex edge is dropped; kept whole (--keep-seams), its lateral face is left
        # to gmsh for its seam, named.
        result = run(self.models["cone"], os.path.join(self.tmp.name, "c.msh"), split_seams=False)
        self.assertEqual(result.exit_code, 0, result.errors)
        (why,) = result.conversion.skipped.values()
        m = re.match(r"^gmsh curve \d+ is its seam \(walked once each way\) \(after dropping degenerate gmsh curve (\d+)\)", why)
        self.assertIsNotNone(m, why)
        self.assertNotIn(f"curve c{m.group(1)} ", result.mesh_text, "no degenerate curve in the .mesh")
        # Split (the default), both halves are converted, each with the apex as a vertex and
        # no degenerate curve (the split renumbers them: gmsh's 1D mesh of the split model says
        # which they are).
        result = run(self.models["cone"], os.path.join(self.tmp.name, "c2.msh"))
        self.assertEqual(result.exit_code, 0, result.errors)
        self.assertEqual(result.conversion.skipped, {})
        self.assertEqual(len(result.conversion.surfaces), 3)
        self.assertEqual([f["type"] for f in result.seams.faces], ["Cone"])
        self.assertEqual(sorted(result.seams.faces[0]["halves"]), sorted(result.conversion.surfaces)[:2])
        self.assertEqual(result.mismatches, [])

    def test_closed_edges_are_closed_polylines(self):
        # The caps of a cylinder, an ellipse and a closed B-spline: each one closed curve with
        # its shape, a loop by itself (the seams kept: split, each cap is two half curves).
        for name in ("cylinder", "elliptic_cylinder", "spline_extrusion"):
            with self.subTest(part=name):
                result = run(self.models[name], os.path.join(self.tmp.name, f"{name}.msh"), split_seams=False)
                self.assertEqual(result.exit_code, 0, result.errors)
                closed = re.findall(r"^curve (c\d+) (p\d+) -> (p\d+) via ", result.mesh_text, re.M)
                closed = [c for c, a, b in closed if a == b]
                self.assertEqual(len(closed), 2, result.mesh_text)
                self.assertEqual(len(result.conversion.surfaces), 2)
                for c in closed:
                    self.assertEqual(result.meshc.edges[c], next(x["intervals"] for x in result.answer["curves"] if x["name"] == c))


if __name__ == "__main__":
    unittest.main()


class GmshExamples(unittest.TestCase):
    def test_a_surface_mesh_merged_under_an_opencascade_script_is_left_to_gmsh(self):
        # gmsh's simple_geo/sphere-discrete.geo merges an STL: gmsh cannot write that model
        # unrolled ("No OpenCASCADE model found"), which the bridge raised as a traceback.
        prefix = os.path.dirname(os.path.dirname(os.path.abspath(sys.executable)))
        model = os.path.join(prefix, "share", "doc", "gmsh", "examples", "simple_geo", "sphere-discrete.geo")
        if not os.path.exists(model):
            self.skipTest(f"gmsh's example {model} is not installed")
        with tempfile.TemporaryDirectory() as tmp:
            done = subprocess.run(
                [sys.executable, "-m", "meshc_gmsh", model, "-o", os.path.join(tmp, "sphere.msh")],
                capture_output=True, text=True, cwd=os.path.dirname(HERE),
            )
        self.assertNotIn("Traceback", done.stderr)
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assertIn("gmsh surface 1 left to gmsh: it has no boundary curves", done.stdout)
        self.assertIn("no surface could be converted", done.stdout)
