"""The halves of split seams (cones, tori, cylinders) are mapped as their (u, v) patches.

Built with gmsh's OpenCASCADE API and run through the bridge as a user runs it: a truncated
cone, a cylinder with a filleted top edge (its fillet a quarter torus band), a stepped shaft with
a concave fillet at the step (another torus band) and a plate with a countersunk hole (a cone
between the hole's cylinder and the top face). Each seamed face is split in two (`seams.py`),
and each half, four-sided in its (u, v) parametrization, is written to meshc as a map pinned on
its four patch corners (`uv.py`; a full cone's halves, whose apex is one side in (u, v), as
triangles pinned on their three vertices): exit 0, no MISMATCH, every half mapped on those corners, its
gmsh mesh in the written file exactly meshc's i x j quads on (i + 1)(j + 1) nodes, minSJ at least
0.3. Before, meshc's `auto` paved the cone and torus halves (their map scored on a planar
projection) and gave the countersink's halves a triangle whose patches meshed inverted.

The pinned maps are held to the real-face rule like any `auto` map: with the bar raised above
the countersink halves' minSJ they are given back to meshc (the parametrization's corners as
their first corner set) and the report says so; a pinned map meshc finds no assignment for
(hard counts that opposite sides cannot share) leaves the face to meshc's `auto`, with a note;
so does a boundary gmsh cannot put on the face (its error named with the surface's tag).

Needs `MESHC` and the `gmsh` package, like test_bridge.py.
"""

import os
import re
import sys
import unittest
from unittest import mock

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

import parts  # noqa: E402
import test_patches  # noqa: E402

from meshc_gmsh import cli, quality, run  # noqa: E402

QUAD = 3
MIN_SJ = 0.3


def filleted_shaft(occ):
    # a shaft of radius 0.6 on a collar of radius 1.2, the inner edge of the step filleted:
    # a concave quarter torus band between the step's top face and the shaft
    collar = occ.addCylinder(0, 0, 0, 0, 0, 1, 1.2)
    shaft = occ.addCylinder(0, 0, 1, 0, 0, 2, 0.6)
    fused, _ = occ.fuse([(3, collar)], [(3, shaft)])
    occ.synchronize()
    import gmsh
    step = [t for _, t in gmsh.model.getEntitiesInBoundingBox(-0.7, -0.7, 0.9, 0.7, 0.7, 1.1, 1)]
    occ.fillet([t for _, t in fused], step, [0.2])


class SeamHalves(test_patches.Scratch):
    def mesh(self, name, build=None, **options):
        path = self.out(f"{name}.brep" if build else f"{name}.step")
        if build:
            parts.write_built(path, build)
        else:
            parts.build(name, path)
        return run(path, self.out(f"{name}.msh"), write_mesh=self.out(f"{name}.mesh"), **options)

    def halves(self, result):
        """The split faces' halves as the bridge converted them: tag -> the split face's type."""
        return {h: f["type"] for f in result.seams.faces for h in f["halves"]}

    def expect_mapped(self, name, result, types):
        """Every half of a split face mapped on its (u, v) corners, the faces split being of
        `types` (sorted); each half's mesh in the written file exactly its grid, minSJ >= 0.3.
        Returns per half its grid and minSJ."""
        self.assertEqual(result.exit_code, 0, (result.errors, result.mismatches, result.notes))
        self.assertEqual(result.mismatches, [])
        self.assertEqual(sorted(f["type"] for f in result.seams.faces), types)
        halves = self.halves(result)
        self.assertEqual(len(halves), 2 * len(types))
        faces, edges = test_patches.read_mesh(self.out(f"{name}.msh"))
        with open(self.out(f"{name}.mesh")) as f:
            text = f.read()
        answered = {int(s["name"][1:]): s for s in result.answer["surfaces"]}
        mapped = {m.surface: m for m in result.mapped}
        out = {}
        for h, kind in sorted(halves.items()):
            pins = result.conversion.forced.get(h)
            self.assertIsNotNone(pins, f"{name}: surface {h} ({kind}) not pinned: {result.notes}")
            # written as a map on those corners, and meshc mapped it there
            self.assertRegex(text, rf"surface s{h} map \{{ loop [^}}]* corners {' '.join(f'p{p}' for p in pins)} \}}")
            self.assertEqual(answered[h]["scheme"], "map", answered[h])
            self.assertEqual(sorted(c["vertex"] for c in answered[h]["corners"]), sorted(f"p{p}" for p in pins))
            self.assertIn(h, mapped, f"{name}: surface {h} not set transfinite")
            i, j = mapped[h].grid
            types, nodes = faces[result.conversion.entities[f"s{h}"][1]]
            self.assertEqual(dict(types), {QUAD: i * j}, f"{name}: surface {h}")
            self.assertEqual(nodes, (i + 1) * (j + 1), f"{name}: surface {h}")
            got = result.meshc.surfaces[h]
            self.assertTrue(got.structured, f"{name}: surface {h}")
            self.assertEqual(got.grid, tuple(sorted((i, j))))
            self.assertGreaterEqual(got.min_sj, MIN_SJ, f"{name}: surface {h}")
            out[h] = ((i, j), got.min_sj)
        # every curve its count in the written mesh
        for c in result.answer["curves"]:
            tags = result.conversion.curve_parts()[c["name"]]
            self.assertEqual(sum(edges[t] for t in tags), c["intervals"], c["name"])
        doc = {f["surface"]: f for f in cli.json_report(result, name)["surfaces"]}
        for h, f in doc.items():
            pins = result.conversion.forced.get(h)
            self.assertEqual(f["pinned"], [f"p{p}" for p in pins] if pins else None, f"{name}: surface {h}")
        report = cli.text_report(result)
        self.assertNotIn("MISMATCH", report)
        for h in halves:
            self.assertRegex(report, rf"(?m)^surface {h} \(half of gmsh surface \d+, \w+\): four-sided in its "
                                     rf"\(u, v\) parametrization \(two iso-u and two iso-v sides\): map pinned on "
                                     rf"p\d+ p\d+ p\d+ p\d+$")
        print(f"{name}: " + ", ".join(f"s{h} {g[0]} x {g[1]} {sj:.3f}" for h, (g, sj) in out.items()), file=sys.stderr)
        return out

    def test_a_truncated_cone_has_both_halves_mapped(self):
        result = self.mesh("truncated_cone")
        got = self.expect_mapped("truncated_cone", result, ["Cone"])
        # the two halves are mirror images: one grid, one minSJ
        self.assertEqual(len({g for g, _ in got.values()}), 1, got)

    def test_a_filleted_cylinder_has_its_torus_band_halves_mapped(self):
        result = self.mesh("filleted_cylinder")
        self.expect_mapped("filleted_cylinder", result, ["Cylinder", "Torus"])

    def test_a_concave_fillet_at_a_shaft_step_has_its_torus_band_halves_mapped(self):
        result = self.mesh("filleted_shaft", filleted_shaft)
        types = sorted(f["type"] for f in result.seams.faces)
        self.assertIn("Torus", types, result.notes)
        self.expect_mapped("filleted_shaft", result, types)

    def test_a_countersunk_hole_has_its_cone_halves_mapped_not_inverted(self):
        result = self.mesh("countersunk_plate")
        self.expect_mapped("countersunk_plate", result, ["Cone", "Cylinder"])
        # nothing meshed unstructured for an inverted patch, nothing given back
        self.assertEqual([n for n in result.notes if "inverted" in n], [])
        self.assertEqual(result.real_faces.changes, {})

    def test_a_pinned_map_below_the_bar_is_given_back_to_meshc(self):
        # The countersink's cone halves map with minSJ 0.667 on the real face; with the bar
        # above that they go through the real-face rule: their (u, v) corners are their first
        # corner set given up, and meshc's `auto` takes it from there.
        first = self.mesh("countersunk_plate")
        cones = sorted(h for h, kind in self.halves(first).items() if kind == "Cone")
        sj = {h: first.meshc.surfaces[h].min_sj for h in cones}
        self.assertTrue(all(0.3 < x < 0.9 for x in sj.values()), sj)
        with mock.patch.object(quality, "MIN_SJ", 0.9):
            result = self.mesh("countersunk_plate")
        self.assertEqual(result.exit_code, 0, (result.errors, result.mismatches))
        self.assertEqual(result.mismatches, [])
        changes = result.real_faces.changes
        for h in cones:
            self.assertIn(h, changes, result.notes)
            c = changes[h]
            self.assertTrue(c.forced)
            pins = sorted(f"p{p}" for p in first.conversion.forced[h])
            self.assertEqual(sorted(c.tried[0][0]), pins)
            self.assertAlmostEqual(c.tried[0][1], sj[h], places=6)
            self.assertNotIn(h, result.conversion.forced)
            self.assertIn(f"s{h}=" + ",".join(c.tried[0][0]), result.real_faces.avoid)
            # now meshc's own choice: not the given-up map
            face = next(s for s in result.answer["surfaces"] if s["name"] == f"s{h}")
            self.assertIsNotNone(face["auto"])
            if face["scheme"] == "map":
                self.assertNotEqual(sorted(x["vertex"] for x in face["corners"]), pins)
        # the cylinder halves (minSJ 1) keep their pinned maps
        for h, kind in self.halves(result).items():
            if kind == "Cylinder":
                self.assertIn(h, result.conversion.forced)
                self.assertNotIn(h, changes)
        with mock.patch.object(quality, "MIN_SJ", 0.9):
            report = cli.text_report(result)
        for h in cones:
            self.assertRegex(report, rf"(?m)^surface {h}: map below minSJ 0.9 on the real face \(map on "
                                     rf"(p\d+ ){{3}}p\d+ \(pinned from its \(u, v\) parametrization\) gmsh minSJ "
                                     rf"{sj[h]:.3f}.*\): now \w+")
        doc = cli.json_report(result, "countersunk_plate.step")
        changed = {c["surface"]: c for c in doc["real_faces"]["changed"]}
        self.assertTrue(all(changed[h]["pinned_from_uv"] for h in cones))

    def test_a_pinned_map_meshc_cannot_solve_is_meshcs_auto_again(self):
        # A stand-in meshc that makes the truncated cone's half circles hard, 10 at the base
        # and 5 at the top: opposite sides of a map on the (u, v) corners cannot be equal, so
        # meshc finds no assignment; the bridge writes the halves without their pins and
        # meshc's `auto` meshes them otherwise.
        wrapper = self.out("meshc-hard")
        with open(wrapper, "w") as f:
            f.write("#!/bin/sh\n"
                    "sed -i -E 's/^(curve c[0-9]+ .* via .*, 0\\)) soft [0-9.]+$/\\1 hard 10/; "
                    "s/^(curve c[0-9]+ .* via .*, 2\\)) soft [0-9.]+$/\\1 hard 5/' \"$2\"\n"
                    f"exec '{os.environ['MESHC']}' \"$@\"\n")
        os.chmod(wrapper, 0o755)
        result = self.mesh("truncated_cone", meshc=wrapper)
        self.assertEqual(result.exit_code, 0, (result.errors, result.mismatches))
        self.assertEqual(result.mismatches, [])
        halves = sorted(self.halves(result))
        self.assertEqual(result.conversion.forced, {})
        notes = [n for n in result.notes if "pinned from" in n]
        self.assertTrue(notes)
        named = []
        for n in notes:
            m = re.fullmatch(r"surfaces? ([\d, ]+): the corners pinned from (?:its|their) \(u, v\) parametrization "
                             r"gave no interval assignment \(meshc: .+\): meshc's `auto` chooses again", n)
            self.assertIsNotNone(m, n)
            named += [int(x) for x in m.group(1).split(", ")]
        self.assertEqual(sorted(named), halves)
        for h in halves:
            face = next(s for s in result.answer["surfaces"] if s["name"] == f"s{h}")
            self.assertIsNotNone(face["auto"])
            self.assertNotEqual(face["scheme"], "map")
        counts = {c["name"]: c["intervals"] for c in result.answer["curves"]}
        with open(self.out("truncated_cone.mesh")) as f:
            hard = re.findall(r"^curve (c\d+) .* hard (\d+)$", f.read(), re.M)
        self.assertEqual(len(hard), 4)
        for name, n in hard:
            self.assertEqual(counts[name], int(n))

    def test_a_full_cones_halves_are_triangles_pinned_with_the_apex_as_a_corner(self):
        # Each half's apex is a degenerate edge, dropped from meshc's loop: in (u, v) it is one
        # of the four sides, a point in space, so the half is a triangle on the other three
        # vertices, one of them the apex.
        result = self.mesh("cone")
        self.assertEqual(result.exit_code, 0, (result.errors, result.mismatches))
        self.assertEqual(result.mismatches, [])
        with open(self.out("cone.mesh")) as f:
            text = f.read()
        # the apex: the one vertex at z = 2 (on the axis to rounding)
        apex = [name for name, x, y, z in re.findall(r"^vertex (p\d+) \((\S+), (\S+), (\S+)\)$", text, re.M)
                if float(z) == 2 and abs(float(x)) + abs(float(y)) < 1e-9]
        self.assertEqual(len(apex), 1, text)
        halves = sorted(self.halves(result))
        self.assertEqual(len(halves), 2)
        answered = {int(s["name"][1:]): s for s in result.answer["surfaces"]}
        for h in halves:
            pins = [f"p{p}" for p in result.conversion.forced[h]]
            self.assertEqual(len(pins), 3)
            self.assertIn(apex[0], pins)
            self.assertRegex(text, rf"surface s{h} triangle \{{ loop [^}}]* corners {' '.join(pins)} \}}")
            self.assertEqual(answered[h]["scheme"], "triangle")
            self.assertEqual(sorted(c["vertex"] for c in answered[h]["corners"]), sorted(pins))
            self.assertRegex(cli.text_report(result), rf"(?m)^surface {h} \(half of gmsh surface 1, Cone\): four-sided "
                                                      rf"in its \(u, v\) parametrization, one side a point \(a "
                                                      rf"degenerate edge\): triangle pinned on {' '.join(pins)}$")
        # cut into meshc's three patches, each its grid (test_curved_patches.py checks them)
        self.assertEqual(sorted(p.surface for p in result.patched), halves)

    def test_a_boundary_gmsh_cannot_put_on_the_face_keeps_meshcs_auto_with_the_tag_named(self):
        # gmsh's reparametrization failing (as it may on a broken pcurve): no traceback, each
        # half named with gmsh's message, and meshed as meshc's `auto` chooses.
        import gmsh

        def broken(*args, **kwargs):
            raise Exception("reparametrization failed")

        with mock.patch.object(gmsh.model, "reparametrizeOnSurface", broken):
            result = self.mesh("truncated_cone")
        self.assertEqual(result.exit_code, 0, (result.errors, result.mismatches))
        self.assertEqual(result.conversion.forced, {})
        for h in sorted(self.halves(result)):
            self.assertIn(f"surface {h} (half of gmsh surface 1, Cone): not a four-sided patch in its (u, v) "
                          "parametrization (gmsh could not put its boundary on the face: reparametrization "
                          "failed): its scheme is meshc's", result.notes)

    def test_keep_seams_and_explicit_schemes_pin_nothing(self):
        for options in ({"split_seams": False}, {"scheme": "pave"}):
            with self.subTest(**options):
                result = self.mesh("truncated_cone", **options)
                self.assertEqual(result.exit_code, 0, (result.errors, result.mismatches))
                self.assertEqual(result.conversion.forced, {})
                self.assertNotIn("corners", result.mesh_text)


if __name__ == "__main__":
    unittest.main()
