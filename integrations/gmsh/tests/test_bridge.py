"""The gmsh bridge on gmsh's own tutorial models and on models written for it.

Each model is converted, solved by meshc and meshed by gmsh; the bridge itself checks, from
gmsh's mesh, that every surface meshc maps is a structured grid with exactly the assigned
counts and that every curve has exactly its assigned number of edges (`Result.mismatches`).
The tests assert that, plus what each model is for (holes, arcs, splines, composite sides, a
3D model, STEP/BREP/MSH input, kept transfinite counts, errors naming gmsh tags, the comparison
with setTransfiniteAutomatic, and a model of more than 150 surfaces).

Needs `MESHC` (the meshc binary) and the `gmsh` package; `.ci/run` sets both.
"""

import glob
import json
import os
import stat
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import gmsh

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from meshc_gmsh import report, run  # noqa: E402

MODELS = os.path.join(HERE, "models")


def tutorials():
    """gmsh's tutorial `.geo` files, shipped with the PyPI package under share/doc."""
    prefix = os.path.dirname(os.path.dirname(os.path.abspath(sys.executable)))
    found = sorted(glob.glob(os.path.join(prefix, "share", "doc", "gmsh", "tutorials", "t*.geo")))
    return found


def surface_count(path):
    gmsh.initialize(readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(path)
        return len(gmsh.model.getEntities(2))
    finally:
        gmsh.finalize()


class Bridge(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)

    def out(self, name):
        return os.path.join(self.tmp.name, name)

    def meshed(self, model, **options):
        result = run(model, self.out(os.path.basename(model) + ".msh"), **options)
        self.assertEqual(result.errors, [], f"{model}: {result.errors}")
        self.assertEqual(result.mismatches, [], f"{model}: grids or counts differ from meshc's")
        self.assertEqual(result.exit_code, 0, model)
        self.assertTrue(os.path.getsize(result.output) > 0)
        for s in result.conversion.surfaces:
            m = result.meshc.surfaces[s]
            self.assertGreater(m.quads + m.others, 0, f"{model}: surface {s} has no elements")
        for m in result.mapped:
            got = result.meshc.surfaces[m.surface]
            self.assertTrue(got.structured, f"{model}: mapped surface {m.surface}")
            self.assertEqual(got.quads, m.grid[0] * m.grid[1])
            self.assertEqual(got.nodes, (m.grid[0] + 1) * (m.grid[1] + 1))
        return result

    def scheme_of(self, result, tag):
        return next(s["scheme"] for s in result.answer["surfaces"] if s["name"] == f"s{tag}")

    def test_every_tutorial_with_surfaces_converts_solves_and_meshes(self):
        models = [t for t in tutorials() if surface_count(t) > 0]
        self.assertGreaterEqual(len(models), 15, "gmsh's tutorials were not found")
        mapped = 0
        for t in models:
            with self.subTest(tutorial=os.path.basename(t)):
                result = self.meshed(t)
                mapped += len(result.mapped)
                if os.path.basename(t) == "t12.geo":
                    # Every surface is in a Compound Surface, which gmsh meshes as one.
                    self.assertEqual(result.conversion.surfaces, [])
                    self.assertEqual(set(result.conversion.skipped.values()), {"it is part of a Compound Surface"})
                else:
                    self.assertTrue(result.conversion.surfaces, t)
        self.assertGreater(mapped, 100)

    def test_output_through_a_symbolic_link_and_into_a_named_pipe(self):
        # A link is written through and stays a link; a pipe (or /dev/null) gets the bytes and
        # stays what it was, where a rename would have put a regular file in its place.
        model = os.path.join(MODELS, "sliver.geo")
        os.mkdir(self.out("results"))
        os.symlink(os.path.join("results", "m.msh"), self.out("m.msh"))
        result = run(model, self.out("m.msh"))
        self.assertEqual(result.errors, [])
        self.assertTrue(os.path.islink(self.out("m.msh")))
        with open(self.out("results/m.msh")) as f:
            self.assertIn("$MeshFormat", f.read())
        pipe = self.out("pipe.msh")
        os.mkfifo(pipe)
        got = []

        def read():
            with open(pipe) as f:
                got.append(f.read())

        reader = threading.Thread(target=read, daemon=True)
        reader.start()
        result = run(model, pipe)
        self.assertEqual(result.errors, [])
        self.assertTrue(stat.S_ISFIFO(os.lstat(pipe).st_mode), "the pipe was replaced")
        reader.join(30)
        self.assertIn("$MeshFormat", got[0])
        run(model, os.devnull)
        self.assertTrue(stat.S_ISCHR(os.stat(os.devnull).st_mode), "/dev/null was replaced")

    def test_a_tutorial_without_geometry_is_named_not_a_traceback(self):
        # t9 holds post-processing views only: gmsh cannot even write it back as .geo.
        t9 = next(t for t in tutorials() if os.path.basename(t) == "t9.geo")
        out = self.cli(t9, "-o", self.out("t9.msh"))
        self.assertEqual(out.returncode, 2, out.stderr)
        self.assertNotIn("Traceback", out.stderr)
        self.assertIn("holds no geometry (no points, curves, surfaces or volumes): nothing to mesh", out.stderr)
        self.assertFalse(os.path.exists(self.out("t9.msh")))

    def test_plate_with_a_hole_of_arcs_is_paved_with_the_hole(self):
        result = self.meshed(os.path.join(MODELS, "plate_with_hole.geo"))
        self.assertIn("hole -c8 -c7 -c6 -c5", result.mesh_text)  # as gmsh orients it
        self.assertIn(" via ", result.mesh_text)  # the arcs, sampled
        self.assertEqual(self.scheme_of(result, 1), "pave")
        self.assertEqual(result.meshc.surfaces[1].others, 0, "all quads")

    def test_an_unstructured_face_whose_triangles_stay_is_a_mismatch_naming_it(self):
        # Every scheme meshc assigns is quads only: when the triangles' removal fails on a face
        # meshed unstructured (here made to fail, on the sliver's triangle, which a built-in
        # kernel model cannot cut into its patches), gmsh's triangles stay and the bridge names
        # the face in a MISMATCH with why, exit 5, rather than passing it with a note only.
        from unittest import mock

        from meshc_gmsh import quadify

        def fails(tag):
            raise ValueError("made to fail")

        with mock.patch.object(quadify, "surface", fails):
            result = run(os.path.join(MODELS, "sliver.geo"), self.out("s.msh"))
        self.assertEqual(self.scheme_of(result, 1), "triangle")
        self.assertEqual(result.patched, [])
        got = result.meshc.surfaces[1]
        self.assertGreater(got.others, 0, "gmsh's recombination leaves triangles on this face")
        self.assertEqual(result.exit_code, 5)
        self.assertEqual(result.mismatches, [
            ("surface 1", "all quads",
             f"{got.quads} quads and {got.others} other elements (its triangles could not be removed: made to fail)"),
        ])
        self.assertIn("surface 1: its triangles could not be removed: made to fail", result.notes)

    def test_spline_sides_are_mapped(self):
        result = self.meshed(os.path.join(MODELS, "spline_patch.geo"))
        self.assertEqual(sorted(m.surface for m in result.mapped), [1, 2])
        for s in (1, 2):
            self.assertGreater(result.meshc.surfaces[s].min_sj, 0.5)

    def test_composite_sides_map_on_chains_of_curves(self):
        result = self.meshed(os.path.join(MODELS, "composite_sides.geo"))
        slab = next(s for s in result.answer["surfaces"] if s["name"] == "s2")
        self.assertEqual(slab["scheme"], "map")
        self.assertEqual(sorted(len(side["pieces"]) for side in slab["sides"]), [2, 2, 3, 3])
        self.assertIn(2, [m.surface for m in result.mapped])

    def test_sliver_is_a_triangle_under_auto(self):
        result = self.meshed(os.path.join(MODELS, "sliver.geo"))
        self.assertEqual(self.scheme_of(result, 1), "triangle")
        self.assertEqual(self.scheme_of(result, 2), "map")

    def test_3d_occ_model_maps_its_planar_faces_and_leaves_the_seam_face_with_keep_seams(self):
        result = self.meshed(os.path.join(MODELS, "box_occ.geo"), compare=True, split_seams=False)
        self.assertIn(", 1)", result.mesh_text)  # written in 3D
        self.assertEqual(len(result.conversion.skipped), 1)
        self.assertRegex(list(result.conversion.skipped.values())[0],
                         r"^gmsh curve \d+ is its seam \(walked once each way\).* \(kept whole: --keep-seams\)$")
        self.assertGreaterEqual(len(result.mapped), 10)
        holes = [s for s in result.conversion.surfaces if "hole" in result.conversion.items[s]]
        self.assertEqual(len(holes), 2)

    def test_3d_occ_model_maps_both_halves_of_its_seam_face_by_default(self):
        # The hole's cylinder is split along the ruling opposite its seam: two half cylinders,
        # each a map (its halves of the two circles and the two rulings), and the faces around
        # the hole keep their hole (of two half circles now).
        result = self.meshed(os.path.join(MODELS, "box_occ.geo"), compare=True)
        self.assertEqual(result.conversion.skipped, {})
        (split,) = result.seams.faces
        self.assertEqual((split["type"], split["along"], len(split["halves"])), ("Cylinder", "ruling", 2))
        mapped = {m.surface: m for m in result.mapped}
        grids = []
        for h in split["halves"]:
            self.assertIn(h, mapped)
            got = result.meshc.surfaces[h]
            self.assertEqual(got.grid, tuple(sorted(mapped[h].grid)))
            self.assertEqual(got.others, 0)
            self.assertGreaterEqual(got.min_sj, 0.2)
            grids.append(got.grid)
        self.assertEqual(grids[0], grids[1])
        holes = [s for s in result.conversion.surfaces if "hole" in result.conversion.items[s]]
        self.assertEqual(len(holes), 2)

    def test_gmsh_does_not_map_a_face_across_its_seam(self):
        # Why the bridge splits seamed faces instead of handing meshc a loop that walks its
        # seam both ways: gmsh's transfinite mesher, given a cylinder's wall with transfinite
        # circles and seam and the seam's ends as corners (four, two or none), takes the
        # second circle for a hole and meshes nothing. If a gmsh release maps it, this test
        # says so, and the split could become optional again.
        for corners in ("four", "two", "none"):
            with self.subTest(corners=corners):
                gmsh.initialize(readConfigFiles=False)
                try:
                    gmsh.option.setNumber("General.Terminal", 0)
                    gmsh.logger.start()
                    gmsh.model.occ.addCylinder(0, 0, 0, 0, 0, 3, 1)
                    gmsh.model.occ.synchronize()
                    (wall,) = [s for _, s in gmsh.model.getEntities(2) if gmsh.model.getType(2, s) == "Cylinder"]
                    uses = [abs(t) for _, t in gmsh.model.getBoundary([(2, wall)], combined=False, oriented=True)]
                    (seam,) = {c for c in uses if uses.count(c) == 2}
                    for c in set(uses):
                        gmsh.model.mesh.setTransfiniteCurve(c, 6 if c == seam else 13)
                    a, b = (p for _, p in gmsh.model.getBoundary([(1, seam)], combined=False))
                    tags = {"four": [a, b, b, a], "two": [a, b], "none": []}[corners]
                    gmsh.model.mesh.setTransfiniteSurface(wall, cornerTags=tags)
                    gmsh.model.mesh.setRecombine(2, wall)
                    try:
                        gmsh.model.mesh.generate(2)
                    except Exception:  # gmsh raises on its own logged error
                        pass
                    types, elements, _ = gmsh.model.mesh.getElements(2, wall)
                    self.assertEqual(sum(len(e) for e in elements), 0, "gmsh meshed the seamed face")
                    self.assertIn(f"Surface {wall} is transfinite but has 1 hole", "\n".join(gmsh.logger.get()))
                finally:
                    gmsh.logger.stop()
                    gmsh.finalize()

    def test_corners_on_mesh_nodes_split_the_occ_curves_there(self):
        result = self.meshed(os.path.join(MODELS, "disks_occ.geo"), scheme="map")
        self.assertEqual(len(result.mapped), 2, result.notes)
        self.assertEqual(result.notes, [])
        for surface in result.answer["surfaces"]:
            self.assertTrue(all("curve" in c for c in surface["corners"]), surface)
        # Every split curve's pieces add up to its count (checked by `meshed` on the joined
        # counts), and there are as many pieces as distinct cut nodes.
        self.assertTrue(result.conversion.pieces)
        for name, parts in result.conversion.pieces.items():
            nodes = {c["node"] for s in result.answer["surfaces"] for c in s["corners"] if c.get("curve") == name}
            count = next(c["intervals"] for c in result.answer["curves"] if c["name"] == name)
            self.assertEqual(len(parts), len(nodes | {0, count}) - 1, (name, parts))
            self.assertEqual(sum(k for _, k in parts), count)
        for m in result.mapped:
            self.assertGreater(result.meshc.surfaces[m.surface].min_sj, 0.3)

    def test_step_brep_and_msh_inputs(self):
        gmsh.initialize(readConfigFiles=False)
        try:
            gmsh.option.setNumber("General.Terminal", 0)
            gmsh.open(os.path.join(MODELS, "box_occ.geo"))
            gmsh.write(self.out("box.step"))
            gmsh.write(self.out("box.brep"))
            gmsh.clear()
            gmsh.open(os.path.join(MODELS, "spline_patch.geo"))
            gmsh.model.mesh.generate(2)
            gmsh.write(self.out("patch.msh"))
        finally:
            gmsh.finalize()
        for name in ("box.step", "box.brep"):
            with self.subTest(model=name):
                result = self.meshed(self.out(name))
                self.assertGreaterEqual(len(result.mapped), 10)
        result = self.meshed(self.out("patch.msh"))
        self.assertEqual(len(result.conversion.surfaces), 2)

    def test_keep_makes_transfinite_counts_hard(self):
        result = self.meshed(os.path.join(MODELS, "transfinite_keep.geo"), keep=True)
        self.assertIn("curve c1 p1 -> p2 hard 12", result.mesh_text)
        self.assertIn("curve c2 p2 -> p3 hard 6", result.mesh_text)
        self.assertEqual(result.meshc.edges["c1"], 12)
        self.assertEqual(result.meshc.edges["c2"], 6)
        self.assertEqual(result.meshc.edges["c3"], 12, "opposite c1 in the mapped plate")
        # Without --keep the counts are goals from gmsh's 1D mesh, which honours them too.
        result = self.meshed(os.path.join(MODELS, "transfinite_keep.geo"))
        self.assertIn("curve c1 p1 -> p2 soft 12", result.mesh_text)

    def test_a_periodic_curve_whose_master_is_left_to_gmsh_gets_meshcs_count_on_both(self):
        # gmsh copies curve 3's mesh onto curve 7; curve 3's surface is left to gmsh. Before,
        # curve 3 kept its own 4 elements and the mapped plate came out 4 x 4 against meshc's
        # 5 x 4 (exit 5, MISMATCH).
        result = self.meshed(os.path.join(MODELS, "periodic_master.geo"))
        self.assertEqual(result.conversion.periodic, {7: 3})
        self.assertEqual([m.surface for m in result.mapped], [2])
        count = next(c["intervals"] for c in result.answer["curves"] if c["name"] == "c7")
        self.assertEqual(result.meshc.edges["c7"], count)
        gmsh.initialize(readConfigFiles=False)
        try:
            gmsh.option.setNumber("General.Terminal", 0)
            gmsh.open(result.output)
            self.assertEqual(report.curve_edges(3), count, "the master has the copy's count")
            self.assertEqual(report.curve_edges(7), count)
        finally:
            gmsh.finalize()

    def test_a_closed_curve_too_short_to_sample_leaves_its_face_to_gmsh_named(self):
        # Before, the spline became `curve c5 p5 -> p5` with no shape: meshc's E0304 ("line
        # `c5` starts and ends at the same vertex") and exit 1 for the whole model.
        result = self.meshed(os.path.join(MODELS, "tiny_closed_curve.geo"))
        self.assertEqual(result.conversion.skipped,
                         {1: "gmsh curve 5 (Nurb) is closed or has coincident ends but is too short to sample"})
        self.assertEqual([m.surface for m in result.mapped], [2])
        self.assertNotIn("curve c5 ", result.mesh_text)

    def test_meshc_errors_name_gmsh_tags(self):
        result = run(os.path.join(MODELS, "conflicting_counts.geo"), self.out("c.msh"), keep=True, scheme="map")
        self.assertEqual(result.exit_code, 3)
        text = "\n".join(result.errors)
        self.assertIn("error[E0403]", text)
        self.assertIn("`s1` (gmsh surface 1)", text)
        self.assertIn("(gmsh curve 1)", text)
        self.assertFalse(os.path.exists(self.out("c.msh")), "no mesh is written on an error")

    def cli(self, *args):
        return subprocess.run(
            [sys.executable, "-m", "meshc_gmsh", *args], capture_output=True, text=True, cwd=os.path.dirname(HERE),
        )

    def test_a_time_limit_without_an_assignment_is_meshcs_message_and_exit_code(self):
        path = self.out("many.geo")
        with open(path, "w") as f:
            f.write(many_surfaces(13, 12))
        out = self.cli(path, "-o", self.out("many.msh"), "--time-limit", "0.0001", "--report", self.out("r.json"))
        self.assertEqual(out.returncode, 4, out.stderr)
        with open(self.out("r.json")) as f:
            doc = json.load(f)
        self.assertEqual((doc["exit_code"], doc["status"], doc["surfaces"]), (4, "time_limit", []))
        self.assertTrue(doc["errors"][0].startswith("error[E0502]"))
        self.assertNotIn("Traceback", out.stderr)
        self.assertIn("error[E0502]: the time limit of 0.0001 s ran out before any interval assignment was found",
                      out.stderr)
        self.assertEqual(out.stdout, "")
        self.assertFalse(os.path.exists(self.out("many.msh")), "no mesh is written without an assignment")

    def test_an_infeasible_keep_is_meshcs_message_and_exit_code(self):
        out = self.cli(os.path.join(MODELS, "conflicting_counts.geo"), "-o", self.out("c.msh"), "--keep",
                       "--scheme", "map")
        self.assertEqual(out.returncode, 3, out.stderr)
        self.assertNotIn("Traceback", out.stderr)
        self.assertIn("error[E0403]: no choice of corners lets `s1` (gmsh surface 1) be mapped", out.stderr)
        self.assertFalse(os.path.exists(self.out("c.msh")))

    def test_compare_meshes_with_set_transfinite_automatic_too(self):
        t1 = next(t for t in tutorials() if os.path.basename(t) == "t1.geo")
        result = self.meshed(t1, compare=True)
        self.assertEqual(result.meshc.mapped(), [1])
        self.assertEqual(result.automatic.mapped(), [1])
        out = subprocess.run(
            [sys.executable, "-m", "meshc_gmsh", t1, "-o", self.out("t1.msh"), "--compare"],
            capture_output=True, text=True, cwd=os.path.dirname(HERE),
        )
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertIn("meshed 1 surfaces (1 mapped, 1 structured grids)", out.stdout)
        self.assertIn("gmsh setTransfiniteAutomatic", out.stdout)
        self.assertIn("mapped surfaces           1       1", out.stdout)

    def test_a_model_of_more_than_150_surfaces_solves_and_meshes(self):
        path = self.out("many.geo")
        with open(path, "w") as f:
            f.write(many_surfaces(13, 12))
        start = time.perf_counter()
        result = self.meshed(path)
        seconds = time.perf_counter() - start
        self.assertEqual(len(result.conversion.surfaces), 156)
        print(
            f"\n156-surface model: {len(result.mapped)} mapped, meshc solve {result.solve_seconds:.2f} s, "
            f"gmsh mesh {result.meshc.seconds:.2f} s, end to end {seconds:.2f} s",
            file=sys.stderr,
        )


def many_surfaces(nx, ny):
    """A plate of nx x ny cells on a perturbed lattice; every seventh cell has a circular hole
    (paved), the rest are quads (mapped)."""
    import math

    lines = ["lc = 0.2;"]
    pid = lambda i, j: 1 + i + j * (nx + 1)
    for j in range(ny + 1):
        for i in range(nx + 1):
            x = i + 0.15 * math.sin(1.3 * i + 0.7 * j) * (0 < i < nx)
            y = j + 0.15 * math.cos(0.9 * i + 1.1 * j) * (0 < j < ny)
            lines.append(f"Point({pid(i, j)}) = {{{x:.6f}, {y:.6f}, 0, lc}};")
    horizontal = lambda i, j: 1 + i + j * nx
    vertical = lambda i, j: 1 + nx * (ny + 1) + i + j * (nx + 1)
    for j in range(ny + 1):
        for i in range(nx):
            lines.append(f"Line({horizontal(i, j)}) = {{{pid(i, j)}, {pid(i + 1, j)}}};")
    for j in range(ny):
        for i in range(nx + 1):
            lines.append(f"Line({vertical(i, j)}) = {{{pid(i, j)}, {pid(i, j + 1)}}};")
    next_tag = 100000
    for j in range(ny):
        for i in range(nx):
            k = i + j * nx
            loop = [horizontal(i, j), vertical(i + 1, j), -horizontal(i, j + 1), -vertical(i, j)]
            lines.append(f"Curve Loop({k + 1}) = {{{', '.join(map(str, loop))}}};")
            loops = [k + 1]
            if k % 7 == 3:
                cx, cy, r = i + 0.5, j + 0.5, 0.2
                c = next_tag
                lines.append(f"Point({c}) = {{{cx}, {cy}, 0, lc}};")
                for q in range(4):
                    a = q * math.pi / 2
                    lines.append(f"Point({c + 1 + q}) = {{{cx + r * math.cos(a):.6f}, {cy + r * math.sin(a):.6f}, 0, lc}};")
                for q in range(4):
                    lines.append(f"Circle({c + q}) = {{{c + 1 + q}, {c}, {c + 1 + (q + 1) % 4}}};")
                lines.append(f"Curve Loop({c}) = {{{c}, {c + 1}, {c + 2}, {c + 3}}};")
                loops.append(c)
                next_tag += 10
            lines.append(f"Plane Surface({k + 1}) = {{{', '.join(map(str, loops))}}};")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    unittest.main()
