"""Submapped and triangle faces through `meshc-gmsh` come out as meshc's structured patches.

Every example and fixture with a laid-out submap (the heat sink, the L block's two L faces, the
frame around a square hole twice, the U plate with a bowed bottom) and the triangle primitives
(the gusset, the sliver), rebuilt as OpenCASCADE `.geo` scripts by `cad.py` with meshc's counts
as `Transfinite Curve`s, go through the bridge with `--keep`: exit 0, no MISMATCH, every such
face cut into exactly meshc's patches (the same grids as meshc's own solve of the file), each
patch exactly its i x j grid of quads with (i + 1)(j + 1) nodes (read back from the written
`.msh`), every curve exactly meshc's count, and on the examples every patch's minSJ >= 0.3.
Plus: a box with a tunnel built with the OpenCASCADE API (its two end faces submapped around
the hole) in 2D and with `--dim 3`; the fallbacks (a built-in-kernel `.geo`, a triangle whose
centre falls outside its face, the deep-notch U plate meshc lays out in no patches) with their
notes (faces on curved CAD surfaces: test_curved_patches.py); a patch meshed otherwise is a MISMATCH naming
it (exit 5); the `--report` JSON lists every patch with its minSJ.

Needs `MESHC` and the `gmsh` package, like test_bridge.py.
"""

import json
import os
import subprocess
import sys
import tempfile
import unittest
from collections import Counter
from unittest import mock

import gmsh

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))

import cad  # noqa: E402

from meshc_gmsh import cli, patches, run  # noqa: E402

QUAD = 3

# (file, --scheme, {surface name in the file: (scheme, is an example)})
CASES = [
    ("examples/heat-sink.mesh", "auto", {"sink": "submap"}),
    ("examples/l-block.mesh", "auto", {"front": "submap", "back": "submap"}),
    ("examples/triangle.mesh", "auto", {"gusset": "triangle"}),
    ("tests/cases/corners/submap-square-hole.mesh", "auto", {"frame": "submap"}),
    ("tests/cases/emit/submap-sides-json.mesh", "auto", {"frame": "submap"}),
    ("tests/cases/solve/submap-u-slanted.mesh", "submap", {"u_plate": "submap"}),
    ("tests/cases/corners/auto-sliver.mesh", "auto", {"sliver": "triangle"}),
]


def meshc():
    found = os.environ.get("MESHC")
    if not found:
        raise unittest.SkipTest("MESHC is not set")
    return found


def solve(path):
    done = subprocess.run([meshc(), "solve", path, "--format", "json"], capture_output=True, text=True)
    return json.loads(done.stdout)


def layout_grids(surface):
    """The sorted grids of a submap's patches (meshc's JSON) or of a triangle's three quads."""
    if surface["scheme"] == "submap":
        return sorted(tuple(sorted((p["sides"][0]["intervals"], p["sides"][1]["intervals"])))
                      for p in surface["patches"])
    # meshc's spokes are s - (side k), s half the boundary
    counts = [s["intervals"] for s in surface["sides"]]
    spokes = surface["triangle_quads"]["spokes"]
    assert spokes == [sum(counts) // 2 - c for c in counts], (spokes, counts)
    return sorted(tuple(sorted((spokes[k - 1], spokes[k]))) for k in range(3))


def read_mesh(path):
    """Per surface entity its element types and node count, per curve entity its edges, from
    the written mesh."""
    gmsh.initialize(readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(path)
        faces = {}
        for _, t in gmsh.model.getEntities(2):
            types, elements, _ = gmsh.model.mesh.getElements(2, t)
            nodes, _, _ = gmsh.model.mesh.getNodes(2, t, includeBoundary=True)
            faces[t] = (Counter({int(k): len(e) for k, e in zip(types, elements)}), len(set(nodes)))
        edges = {t: sum(len(e) for e in gmsh.model.mesh.getElements(1, t)[1]) for _, t in gmsh.model.getEntities(1)}
        return faces, edges
    finally:
        gmsh.finalize()


def tunnel_box(path):
    """A 4 x 4 x 3 box with a 2 x 1 tunnel through it along x (OpenCASCADE, BREP)."""
    gmsh.initialize(readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        b = gmsh.model.occ.addBox(0, 0, 0, 4, 4, 3)
        t = gmsh.model.occ.addBox(0, 1, 1, 4, 2, 1)
        gmsh.model.occ.cut([(3, b)], [(3, t)])
        gmsh.model.occ.synchronize()
        gmsh.write(path)
    finally:
        gmsh.finalize()


class Scratch(unittest.TestCase):
    """A test case with meshc found (`meshc()`) and a scratch directory for its files."""

    def setUp(self):
        meshc()
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)

    def out(self, name):
        return os.path.join(self.tmp.name, name)


class Patches(Scratch):

    def build(self, rel):
        """The file as an OpenCASCADE `.geo` with meshc's counts; meshc's answer for it."""
        path = os.path.join(ROOT, rel)
        answer = solve(path)
        counts = {c["name"]: c["intervals"] for c in answer["curves"]}
        with open(path) as f:
            text, curves, surfaces = cad.geo_of(f.read(), counts)
        geo = self.out(os.path.basename(rel).replace(".mesh", ".geo"))
        with open(geo, "w") as f:
            f.write(text)
        return geo, answer, curves, surfaces

    def check_patched(self, result, msh, expected_grids, min_sj=None):
        """Every surface in `expected_grids` (tag -> sorted list of sorted grids) cut into those
        patches, each exactly its grid in the written mesh; every surface quads only."""
        self.assertEqual(result.exit_code, 0, (result.errors, result.mismatches, result.notes))
        self.assertEqual(result.mismatches, [])
        faces, edges = read_mesh(msh)
        for face, (types, _) in faces.items():
            self.assertEqual(set(types), {QUAD}, f"face {face}: {dict(types)}")
        patched = {p.surface: p for p in result.patched}
        for s, grids in expected_grids.items():
            self.assertIn(s, patched, f"surface {s} not cut into patches: {result.notes}")
            got = sorted(tuple(sorted(p.grid)) for p in patched[s].patches)
            self.assertEqual(got, grids, f"surface {s}")
            for p, pm in result.patch_meshes[s]:
                i, j = p.grid
                types, nodes = faces[p.face]
                self.assertEqual(types[QUAD], i * j, f"surface {s} face {p.face}")
                self.assertEqual(nodes, (i + 1) * (j + 1), f"surface {s} face {p.face}")
                self.assertTrue(pm.structured)
                self.assertEqual(pm.grid, tuple(sorted(p.grid)))
                if min_sj is not None:
                    self.assertGreaterEqual(pm.min_sj, min_sj, f"surface {s} patch {p.grid}")
            for label, pieces, n in patched[s].cuts:
                self.assertEqual(sum(edges[t] for t, _ in pieces), n, label)
                self.assertEqual(sum(k for _, k in pieces), n, label)
        for name, parts in result.conversion.curve_parts().items():
            want = next(c["intervals"] for c in result.answer["curves"] if c["name"] == name)
            self.assertEqual(sum(edges[t] for t in parts), want, f"curve {name}")

    def test_every_submapped_and_triangle_example_and_fixture_comes_out_as_its_patches(self):
        for rel, scheme, surfaces in CASES:
            with self.subTest(rel):
                geo, answer, curves, names = self.build(rel)
                msh = self.out(os.path.basename(geo) + ".msh")
                result = run(geo, msh, keep=True, scheme=scheme)
                # every curve exactly meshc's count for the file itself
                counts = {c["name"]: c["intervals"] for c in answer["curves"]}
                for name, tag in curves.items():
                    got = next(c["intervals"] for c in result.answer["curves"] if c["name"] == f"c{tag}")
                    self.assertEqual(got, counts[name], f"{rel}: curve {name}")
                expected = {}
                by_name = {s["name"]: s for s in answer["surfaces"]}
                for name, kind in surfaces.items():
                    tag = names.index(name) + 1
                    mine = next(s for s in result.answer["surfaces"] if s["name"] == f"s{tag}")
                    self.assertEqual(mine["scheme"], kind, f"{rel}: {name}")
                    # the bridge's own answer's patches (its loops may start or run
                    # elsewhere than the file's, which can send a cut the other way), covering
                    # as many cells as meshc's layout of the file itself
                    grids, theirs = layout_grids(mine), layout_grids(by_name[name])
                    self.assertEqual(sum(i * j for i, j in grids), sum(i * j for i, j in theirs), f"{rel}: {name}")
                    self.assertEqual(len(grids), len(theirs), f"{rel}: {name}")
                    expected[tag] = grids
                example = rel.startswith("examples/")
                self.check_patched(result, msh, expected, 0.3 if example else None)
                for s in expected:
                    for p, pm in result.patch_meshes[s]:
                        print(f"{rel} s{s}: patch {p.grid[0]} x {p.grid[1]}, minSJ {pm.min_sj:.3f}", file=sys.stderr)

    def tunnel(self, dim):
        brep = self.out("tunnel.brep")
        tunnel_box(brep)
        msh = self.out(f"tunnel{dim}.msh")
        result = run(brep, msh, size=0.5, dim=dim)
        ends = [s["name"] for s in result.answer["surfaces"] if s["scheme"] == "submap"]
        self.assertEqual(len(ends), 2, result.answer["surfaces"])
        grid = {int(n[1:]): [(2, 4), (2, 4), (2, 6), (2, 6)] for n in ends}
        self.check_patched(result, msh, grid, 0.99)
        for c in result.answer["curves"]:
            self.assertEqual(c["intervals"] % 2, 0, c)
        return result, msh

    def test_a_box_with_a_tunnel_has_its_end_faces_cut_around_the_hole(self):
        result, _ = self.tunnel(2)
        self.assertEqual(result.unstructured, {})

    def test_a_box_with_a_tunnel_in_3d_keeps_every_face_all_quads_with_even_counts(self):
        result, msh = self.tunnel(3)
        self.assertEqual(list(result.unstructured), [1])
        # the volume is meshed (tetrahedra and pyramids on the quads) inside the patched faces
        self.assertGreater(result.meshc.volumes[1].other_count(), 0)

    def test_a_built_in_kernel_model_keeps_the_unstructured_path_with_a_note(self):
        geo, *_ = self.build("examples/heat-sink.mesh")
        with open(geo) as f:
            text = f.read().replace('SetFactory("OpenCASCADE");', "")
        with open(geo, "w") as f:
            f.write(text)
        result = run(geo, self.out("builtin.msh"), keep=True)
        self.assertEqual(result.exit_code, 0, result.mismatches)
        self.assertEqual(result.patched, [])
        self.assertTrue(any("only in OpenCASCADE models" in n for n in result.notes), result.notes)
        self.assertEqual(result.meshc.surfaces[1].others, 0, "all quads still (quadify)")

    def test_a_triangle_whose_centre_is_outside_its_face_is_given_back_to_meshc(self):
        # `auto` takes the U plate as a triangle in the bridge's conversion; its centre is in
        # the notch, so it cannot be cut: meshc is asked again without the triangle and paves
        # the plate.
        geo, *_ = self.build("tests/cases/solve/submap-u-slanted.mesh")
        result = run(geo, self.out("u.msh"), keep=True)
        self.assertEqual(result.exit_code, 0, result.mismatches)
        self.assertEqual(result.answer["surfaces"][0]["scheme"], "pave")
        self.assertIn("triangle is given up by --avoid-scheme", result.answer["surfaces"][0]["auto"])
        self.assertIn("surface 1: triangle given back to meshc (`meshc solve --avoid-scheme s1=triangle`), which "
                      "chose again: the triangle's centre projects outside the face", result.notes)
        self.assertEqual(result.meshc.surfaces[1].others, 0)

    def test_a_triangle_whose_centre_is_outside_its_face_keeps_the_unstructured_path(self):
        # The same plate when the triangle stays meshc's answer (an explicit scheme, or a solve
        # that does not settle with it given back): meshed unstructured, all quads, with a note.
        geo, *_ = self.build("tests/cases/solve/submap-u-slanted.mesh")
        with mock.patch.object(cli.GivenBack, "add", lambda self, result, uncut: False):
            result = run(geo, self.out("u.msh"), keep=True)
        self.assertEqual(result.answer["surfaces"][0]["scheme"], "triangle")
        self.assertEqual(result.exit_code, 0, result.mismatches)
        self.assertEqual(result.patched, [])
        self.assertIn("surface 1: triangle not cut into patches: the triangle's centre projects outside the face; "
                      "meshed unstructured", result.notes)
        self.assertEqual(result.meshc.surfaces[1].others, 0)

    def test_a_submap_meshc_lays_out_in_no_patches_keeps_the_unstructured_path(self):
        # The U plate whose notch is deeper than the plate (W0403): its logical polygon touches
        # itself.
        geo, *_ = self.build("tests/cases/corners/w0403-deep-notch.mesh")
        result = run(geo, self.out("notch.msh"), keep=True)
        self.assertEqual(result.answer["surfaces"][0]["scheme"], "submap")
        self.assertEqual(result.exit_code, 0, result.mismatches)
        self.assertEqual(result.patched, [])
        self.assertIn("surface 1: submapped, but its logical polygon touches itself: gmsh meshes it unstructured",
                      result.notes)
        self.assertEqual(result.meshc.surfaces[1].others, 0)

    def test_a_patch_meshed_otherwise_is_a_mismatch_naming_it(self):
        geo, *_ = self.build("examples/heat-sink.mesh")
        real = patches.constrain

        def spoiled(patched):
            real(patched)
            face = patched[0].patches[1].face
            gmsh.model.mesh.removeConstraints([(2, face)])
            gmsh.model.mesh.setRecombine(2, face)

        with mock.patch.object(patches, "constrain", spoiled):
            result = run(geo, self.out("spoiled.msh"), keep=True)
        self.assertEqual(result.exit_code, 5)
        face = result.patched[0].patches[1].face
        (entity, expected, got), = result.mismatches
        self.assertEqual(entity, f"surface 1 patch 1 (gmsh face {face})")
        self.assertEqual(expected, "a 4 x 16 grid")

    def test_the_report_lists_every_patch_with_its_min_sj(self):
        geo, *_ = self.build("examples/heat-sink.mesh")
        report = self.out("report.json")
        done = subprocess.run([sys.executable, "-m", "meshc_gmsh", geo, "--keep", "-o", self.out("r.msh"),
                               "--report", report], capture_output=True, text=True, cwd=os.path.dirname(HERE))
        self.assertEqual(done.returncode, 0, done.stdout + done.stderr)
        self.assertIn("surface 1: submap in 4 patches", done.stdout)
        with open(report) as f:
            doc = json.load(f)
        (surface,) = doc["surfaces"]
        self.assertEqual(surface["quads"], 40 * 8 + 3 * 4 * 16)
        self.assertEqual(sorted(p["assigned_grid"] for p in surface["patches"]), [[4, 16]] * 3 + [[40, 8]])
        for p in surface["patches"]:
            self.assertTrue(p["structured"])
            self.assertEqual(p["other"], 0)
            self.assertEqual(p["min_sj"], 1.0)


if __name__ == "__main__":
    unittest.main()
