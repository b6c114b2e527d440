"""Submapped and triangle faces on curved CAD faces come out as meshc's structured patches.

The cuts are laid out in the face's parameters (u, v) and built as splines on the face
(`patches.py`, docs/gmsh.md "Submapped and triangle faces as their patches"). Built with
gmsh's OpenCASCADE API and run through the bridge as a user runs it: a quarter of a cylinder
wall with a notch at one end (its outer face an L on the cylinder) and with a slot in the
middle of its top (both cylinder faces U shapes), a spherical triangle (a box's corner cut by a
ball turned so that no pole is on it) and a sphere's octant (a pole at a corner), and the
corpus parts whose curved faces were left unstructured before (`filleted_box`'s eight
spherical corners, `curved_bracket`'s two L faces on cylinders, `sphere_corner`'s spherical
triangle): exit 0, no MISMATCH, every such face cut into meshc's patches, quads only, each patch
exactly its i x j grid with (i + 1)(j + 1) nodes in the written mesh, every curve and cut its
count, minSJ above 0.3 per patch; a cone split in two (`--split-seams`), each half a triangle
with the apex as a corner, its halves cut likewise (the patch at the apex minSJ 0.21 as gmsh
meshes it, above 0.8 once the bridge moves its interior nodes), and a hemisphere's quarter
spheres (their centre in (u, v), the pole's patch's nodes moved: every patch above 0.4). And the
fallback that stays: triangles on the countersink's cone halves whose patches would be
inverted (with the halves left to meshc's `auto`, not pinned from (u, v)), meshed unstructured
with a note.

Needs `MESHC` and the `gmsh` package, like test_bridge.py.
"""

import math
import re
import os
import sys
import time
import unittest
from unittest import mock

import gmsh

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

import parts  # noqa: E402
import test_patches  # noqa: E402

from meshc_gmsh import cli, patches, run, uv  # noqa: E402

MIN_SJ = 0.3


def wall(occ):
    """A quarter of a cylinder wall, radius 2 to 2.3, height 3 (the solid's tag)."""
    outer = occ.addCylinder(0, 0, 0, 0, 0, 3, 2.3, angle=math.pi / 2)
    bore = occ.addCylinder(0, 0, -1, 0, 0, 5, 2)
    occ.cut([(3, outer)], [(3, bore)])
    return outer


def notched_wall(occ):
    # the top corner near the y axis cut away: the outer cylinder face is an L
    w = wall(occ)
    occ.cut([(3, w)], [(3, occ.addBox(-1, -1, 1.5, 2.6, 2.6, 2))])


def slotted_wall(occ):
    # a slot 1 wide and 1.5 deep down the middle of the top: both cylinder faces are Us
    w = wall(occ)
    slot = occ.addBox(-0.5, -0.5, 1.5, 1, 1, 2)
    occ.rotate([(3, slot)], 0, 0, 0, 0, 0, 1, math.pi / 4)
    occ.translate([(3, slot)], 2.15 * math.cos(math.pi / 4), 2.15 * math.sin(math.pi / 4), 0)
    occ.cut([(3, w)], [(3, slot)])


def spherical_corner(occ):
    # a box's corner cut by a ball turned about a horizontal axis: its poles are off the face
    box = occ.addBox(0, 0, 0, 2, 2, 2)
    ball = occ.addSphere(2, 2, 2, 1.2)
    occ.rotate([(3, ball)], 2, 2, 2, 1, -1, 0, 0.6)
    occ.cut([(3, box)], [(3, ball)])


def octant(occ):
    occ.addSphere(0, 0, 0, 1, angle1=0, angle2=math.pi / 2, angle3=math.pi / 2)


def unpinned():
    """The bridge without its maps pinned from (u, v) (`uv.force_halves`): seam halves are
    meshc's `auto`, as before those maps."""
    return mock.patch.object(uv, "force_halves", lambda conv, split: [])


def kept_by_meshc():
    """The bridge without giving weak or uncut triangles and submaps back to meshc
    (`cli.GivenBack`): their faces take the unstructured path, as with an explicit scheme or a
    solve that does not settle with them given back."""
    return mock.patch.object(cli.GivenBack, "add", lambda self, result, uncut: False)


def face_types(path):
    gmsh.initialize(readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(path)
        return {t: gmsh.model.getType(2, t) for _, t in gmsh.model.getEntities(2)}
    finally:
        gmsh.finalize()


class CurvedPatches(test_patches.Scratch):
    check_patched = test_patches.Patches.check_patched

    def counting_meshc(self):
        """A wrapper passed as the meshc binary that logs every call's arguments: (its path,
        the log's path)."""
        log = self.out("meshc-calls.log")
        wrapper = self.out("meshc-counting")
        with open(wrapper, "w") as f:
            f.write(f"#!/bin/sh\necho \"$*\" >> '{log}'\nexec '{os.environ['MESHC']}' \"$@\"\n")
        os.chmod(wrapper, 0o755)
        return wrapper, log

    def mesh(self, name, build=None, **options):
        """The part through the bridge; its faces' gmsh types (as read) and the result."""
        path = self.out(f"{name}.brep" if build else f"{name}.step")
        if build:
            parts.write_built(path, build)
        else:
            parts.build(name, path)
        start = time.perf_counter()
        result = run(path, self.out(f"{name}.msh"), **options)
        seconds = time.perf_counter() - start
        # the faces' types as read (with split seams, of the faces as the bridge split them)
        types = None if any("split in two" in n for n in result.notes) else face_types(path)
        print(f"{name}: {seconds:.2f} s", file=sys.stderr)
        return types, result

    def expect(self, name, result, surfaces, counts):
        """Every surface in `surfaces` (tags as read) cut into patches of the grids `counts`
        (sorted list of sorted grids; None: any), quads only, each its grid, minSJ > 0.3."""
        expected = {}
        by_tag = {int(s["name"][1:]): s for s in result.answer["surfaces"]}
        for s in surfaces:
            grids = test_patches.layout_grids(by_tag[s])
            if counts is not None:
                self.assertEqual(grids, counts, f"{name}: surface {s}")
            expected[s] = grids
        self.check_patched(result, self.out(f"{name}.msh"), expected, MIN_SJ)
        for s in surfaces:
            sjs = ", ".join(f"{p.grid[0]} x {p.grid[1]} {pm.min_sj:.3f}" for p, pm in result.patch_meshes[s])
            print(f"{name} s{s} ({by_tag[s]['scheme']}): {sjs}", file=sys.stderr)

    def curved(self, types, result, scheme):
        return [int(s["name"][1:]) for s in result.answer["surfaces"]
                if s["scheme"] == scheme and types[int(s["name"][1:])] != "Plane"]

    def test_an_l_shaped_face_on_a_cylinder_comes_out_as_its_patches(self):
        types, result = self.mesh("notched_wall", notched_wall, size=0.25)
        submaps = self.curved(types, result, "submap")
        self.assertEqual([types[s] for s in submaps], ["Cylinder"], result.answer["surfaces"])
        self.expect("notched_wall", result, submaps, [(5, 6), (6, 6), (6, 13)])

    def test_u_shaped_faces_on_a_cylinder_come_out_as_their_patches(self):
        types, result = self.mesh("slotted_wall", slotted_wall, size=0.25)
        submaps = self.curved(types, result, "submap")
        # the outer face and the bore's
        self.assertEqual([types[s] for s in submaps], ["Cylinder", "Cylinder"], result.answer["surfaces"])
        self.expect("slotted_wall", result, submaps, [(5, 6), (5, 6), (6, 14)])

    def test_a_spherical_triangle_comes_out_as_its_three_quads(self):
        types, result = self.mesh("spherical_corner", spherical_corner, size=0.15)
        triangles = self.curved(types, result, "triangle")
        self.assertEqual([types[s] for s in triangles], ["Sphere"])
        self.expect("spherical_corner", result, triangles, [(8, 8), (8, 9), (8, 9)])

    def test_a_sphere_octant_with_a_pole_at_a_corner_comes_out_as_its_three_quads(self):
        types, result = self.mesh("octant", octant, size=0.15)
        triangles = self.curved(types, result, "triangle")
        self.assertEqual([types[s] for s in triangles], ["Sphere"])
        self.expect("octant", result, triangles, [(5, 5)] * 3)

    def test_the_corpus_parts_curved_triangles_and_submaps_are_cut(self):
        # left unstructured before, each with "the face is curved (...)" in its note
        for name, scheme, kind, n in [("filleted_box", "triangle", "Sphere", 8),
                                      ("curved_bracket", "submap", "Cylinder", 2),
                                      ("sphere_corner", "triangle", "Sphere", 1)]:
            with self.subTest(name), kept_by_meshc():
                # (curved_bracket's two triangles whose centre is off the face, given back to
                # meshc, change its counts so that its curved L faces are mapped instead)
                types, result = self.mesh(name)
                faces = self.curved(types, result, scheme)
                self.assertEqual([types[s] for s in faces], [kind] * n, result.notes)
                self.expect(name, result, faces, None)

    def test_curved_faces_whose_patches_would_be_inverted_keep_the_unstructured_path_with_a_note(self):
        # The countersink's cone, split in two, left to meshc's `auto` (the bridge now pins
        # each half's map from its (u, v) parametrization, test_seam_halves.py; without that,
        # as here): meshc's triangle on each half has a corner inside a side where the face
        # turns 90 degrees in (u, v), whose patch meshes inverted (minSJ -5.5); the bridge
        # meshes both faces again unstructured, all quads, none inverted.
        with unpinned(), kept_by_meshc():
            _, result = self.mesh("countersunk_plate", split_seams=True)
        self.assertEqual(result.exit_code, 0, result.mismatches)
        self.assertEqual(result.mismatches, [])
        self.assertEqual(result.patched, [])
        notes = [n for n in result.notes if "not cut into patches" in n]
        self.assertEqual(len(notes), 2, result.notes)
        for n in notes:
            self.assertRegex(n, r"^surface \d+: triangle not cut into patches: its patch \d \(\d x \d\) meshed with "
                                r"minSJ -[\d.]+ \(inverted elements\); meshed unstructured$")
        for s in result.conversion.surfaces:
            got = result.meshc.surfaces[s]
            self.assertEqual(got.others, 0, f"surface {s}")
            self.assertGreater(got.min_sj, 0, f"surface {s}")

    def test_a_weak_patch_retry_does_not_solve_again(self):
        # The countersink's weak patches make `run` cut and mesh the model again without them;
        # meshc's answer and the real faces' outcome do not depend on the cuts, so the retry
        # reuses them: meshc runs as often as without any retry (here once: no map is given
        # back on the real face). Counted by a wrapper passed as the meshc binary.
        wrapper, log = self.counting_meshc()
        with unpinned(), kept_by_meshc():
            _, result = self.mesh("countersunk_plate", split_seams=True, meshc=wrapper)
        self.assertEqual(result.exit_code, 0, result.mismatches)
        weak = [n for n in result.notes if "(inverted elements); meshed unstructured" in n]
        self.assertEqual(len(weak), 2, result.notes)  # the retry did happen
        with open(log) as f:
            calls = [line for line in f if line.startswith("solve ")]
        self.assertEqual(result.real_faces.changes, {})
        self.assertEqual(len(calls), 1, calls)

    def test_weak_patches_of_auto_faces_are_given_back_to_meshc(self):
        # The countersink's cone halves as meshc's `auto` (unpinned): their triangles' patches
        # mesh inverted, so each triangle goes back to meshc (`--avoid-scheme`), which chooses
        # another scheme; meshc runs once more, with those values, and no face of the part is
        # left a triangle meshed unstructured.
        wrapper, log = self.counting_meshc()
        with unpinned():
            _, result = self.mesh("countersunk_plate", split_seams=True, meshc=wrapper)
        self.assertEqual(result.exit_code, 0, result.mismatches)
        self.assertEqual(result.mismatches, [])
        given = [n for n in result.notes if "given back to meshc" in n]
        self.assertEqual(len(given), 2, result.notes)
        values = []
        for n in given:
            m = re.match(r"^surface (\d+): triangle given back to meshc \(`meshc solve --avoid-scheme "
                         r"(s\d+=triangle)`\), which chose again: its patch \d \(\d x \d\) meshed with "
                         r"minSJ -[\d.]+ \(inverted elements\)$", n)
            self.assertIsNotNone(m, n)
            values.append(m.group(2))
            scheme = next(s["scheme"] for s in result.answer["surfaces"] if s["name"] == f"s{m.group(1)}")
            self.assertNotEqual(scheme, "triangle")
        with open(log) as f:
            calls = [line for line in f if line.startswith("solve ")]
        self.assertEqual(len(calls), 2, calls)
        self.assertNotIn("--avoid-scheme", calls[0])
        self.assertEqual(sorted(re.findall(r"--avoid-scheme (\S+)", calls[1])), sorted(values))
        for s in result.conversion.surfaces:
            got = result.meshc.surfaces[s]
            self.assertEqual(got.others, 0, f"surface {s}")
            self.assertGreater(got.min_sj, 0, f"surface {s}")

    def test_a_split_cone_has_both_halves_cut_across_the_apex(self):
        # --split-seams: each half cone is a triangle (the base half circle and two rulings
        # meeting at the apex, a degenerate edge); one ruling is the old seam, whose (u, v)
        # on the half is a turn from the other half's. gmsh's transfinite mesher lays the apex
        # patch out in (u, v), where the apex is one point for a whole side, and its quads
        # around the apex come out skewed (minSJ 0.212); the bridge moves that patch's
        # interior nodes (`patches.polish`), the grid the same: above 0.8.
        _, result = self.mesh("cone", split_seams=True)
        halves = [int(s["name"][1:]) for s in result.answer["surfaces"] if s["scheme"] == "triangle"]
        self.assertEqual(len(halves), 2, result.answer["surfaces"])
        self.expect_cut("cone", result, halves, 0.8)
        self.assertEqual(sorted(s for s, *_ in result.polished), halves)
        for s, k, grid, before, after in result.polished:
            self.assertLess(before, 0.3)
            self.assertEqual(after, result.patch_meshes[s][k][1].min_sj)
            self.assertIn(f"surface {s}: patch {k} ({grid[0]} x {grid[1]}) meshed with minSJ {before:.3f} on the "
                          f"curved face: its interior nodes moved, now {after:.3f}", result.notes)
        # Without the nodes moved, as gmsh meshes it: the apex patch below 0.3.
        with mock.patch.object(patches, "polish", lambda patched: []):
            _, plain = self.mesh("cone", split_seams=True)
        self.assertLess(min(pm.min_sj for s in halves for _, pm in plain.patch_meshes[s]), 0.3)

    def test_a_hemispheres_quarter_spheres_are_cut_with_the_centre_in_uv(self):
        # Each quarter sphere is a triangle pinned from (u, v) (the half equator and two
        # meridians meeting at the pole, a degenerate edge). With the centre at the split
        # points' mean in space onto the sphere (latitude 27 degrees, the meridians' splits at
        # 15), the two spokes to the meridians meet at more than 180 degrees in the patch at
        # the pole, whose minSJ is 0.086 however its interior nodes move, and both faces went
        # back to unstructured; with the centre at their mean in (u, v) (latitude 10) and the
        # pole patch's interior nodes moved, every patch is above 0.4 and both faces stay
        # structured.
        _, result = self.mesh("hemisphere")
        halves = [int(s["name"][1:]) for s in result.answer["surfaces"] if s["scheme"] == "triangle"]
        self.assertEqual(len(halves), 2, result.answer["surfaces"])
        self.assertEqual(sorted(result.conversion.forced), halves, "pinned from (u, v)")
        self.assertEqual(result.weak, {})
        self.assertFalse([n for n in result.notes if "not cut into patches" in n], result.notes)
        self.expect_cut("hemisphere", result, halves, 0.4)
        self.assertEqual(sorted(s for s, *_ in result.polished), halves)
        # The centre as before (the mean in space onto the face): the pole patch is weak again.
        place = patches.place
        with mock.patch.object(patches, "place", lambda g, f, c, p, uv_centre=False: place(g, f, c, p)), \
                kept_by_meshc():
            _, before = self.mesh("hemisphere")
        self.assertEqual(before.patched, [])
        weak = [n for n in before.notes if "not cut into patches" in n]
        self.assertEqual(len(weak), 2, before.notes)
        for n in weak:
            self.assertRegex(n, r"^surface \d+: triangle not cut into patches: its patch \d \(5 x 5\) meshed with "
                                r"minSJ 0.086 on the curved face, below 0.2; meshed unstructured$")

    def expect_cut(self, name, result, surfaces, min_sj):
        by_tag = {int(s["name"][1:]): s for s in result.answer["surfaces"]}
        expected = {s: test_patches.layout_grids(by_tag[s]) for s in surfaces}
        self.check_patched(result, self.out(f"{name}.msh"), expected, min_sj)
        for s in surfaces:
            sjs = ", ".join(f"{p.grid[0]} x {p.grid[1]} {pm.min_sj:.3f}" for p, pm in result.patch_meshes[s])
            print(f"{name} s{s} ({by_tag[s]['scheme']}): {sjs}", file=sys.stderr)


if __name__ == "__main__":
    unittest.main()
