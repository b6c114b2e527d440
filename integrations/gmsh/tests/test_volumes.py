"""`--dim 3`: volumes whose six faces meshc maps are meshed as blocks of hexahedra only.

The parts are built on the fly with gmsh's OpenCASCADE API (as `parts.py` does) and written as
BREP (which keeps the faces the fused blocks share; a STEP file writes each solid with its own
copy of them): a box, a box with a point imprinted on an edge, two and three boxes fused with `occ.fragment` (sharing faces), a block fused to a box with a
hole, and volumes that
are not six-sided mapped blocks (a cylinder, a box with a hole, a box whose faces are paved),
which are meshed by gmsh's unstructured 3D mesher with the reason printed; plus the corpus's
quarter revolution (`parts.py`, STEP), a curved block. Element counts come
from gmsh's own mesh (read back from the written `.msh` file), not from the bridge's report.

Needs `MESHC` and the `gmsh` package, like test_bridge.py.
"""

import os
import subprocess
import sys
import tempfile
import unittest
from collections import Counter

import gmsh

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

import parts  # noqa: E402

from meshc_gmsh import apply, cli, report, run  # noqa: E402

H = 0.5
"""`--size`: every curve's goal is its length / H, which the boxes below honour exactly."""


def box(occ):
    occ.addBox(0, 0, 0, 4, 3, 2)


def two_boxes(occ):
    a = occ.addBox(0, 0, 0, 2, 1, 1)
    b = occ.addBox(2, 0, 0, 1, 1, 1)
    occ.fragment([(3, a)], [(3, b)])


def three_boxes(occ):
    # An L of three blocks: b on a's x = 2 face, c on a's y = 1 face; every shared face is a
    # whole face of both blocks, so each stays six-sided.
    a = occ.addBox(0, 0, 0, 2, 1, 1)
    b = occ.addBox(2, 0, 0, 1, 1, 1)
    c = occ.addBox(0, 1, 0, 2, 1.5, 1)
    occ.fragment([(3, a)], [(3, b), (3, c)])


def box_with_a_split_edge(occ):
    # A point on one edge splits it in two: two faces have a side of two curves (five curves),
    # still four-cornered maps, and the block is the same 8 x 6 x 4.
    b = occ.addBox(0, 0, 0, 4, 3, 2)
    occ.fragment([(3, b)], [(0, occ.addPoint(1.5, 0, 0))])


def block_and_holed_box(occ):
    # A block fused to a box with a hole through it: the block stays six-sided, the other
    # volume has seven faces, eight with its hole's cylinder split in two (the default).
    a = occ.addBox(0, 0, 0, 2, 1, 1)
    b = occ.addBox(2, 0, 0, 2, 1, 1)
    hole = occ.addCylinder(3, 0.5, -1, 0, 0, 3, 0.3)
    holed, _ = occ.cut([(3, b)], [(3, hole)])
    occ.fragment([(3, a)], holed)


def cylinder(occ):
    occ.addCylinder(0, 0, 0, 0, 0, 2, 1)


def box_with_hole(occ):
    b = occ.addBox(0, 0, 0, 4, 3, 1)
    hole = occ.addCylinder(2, 1.5, -1, 0, 0, 3, 0.6)
    occ.cut([(3, b)], [(3, hole)])


def read_mesh(path):
    """From a written mesh: per volume its element types, and the whole mesh's node count,
    distinct node positions and hexahedron faces (each as its set of four nodes)."""
    gmsh.initialize(readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(path)
        volumes = {}
        hex_faces = Counter()
        for _, v in gmsh.model.getEntities(3):
            types, elements, nodes = gmsh.model.mesh.getElements(3, v)
            volumes[v] = {gmsh.model.mesh.getElementProperties(int(t))[0]: len(e) for t, e in zip(types, elements)}
            for t, n in zip(types, nodes):
                if t == report.HEXAHEDRON:
                    for k in range(0, len(n), 8):
                        h = [int(x) for x in n[k:k + 8]]
                        for f in ((0, 1, 2, 3), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)):
                            hex_faces[frozenset(h[i] for i in f)] += 1
        boundary_quads = 0
        for _, s in gmsh.model.getEntities(2):
            up, _ = gmsh.model.getAdjacencies(2, s)
            if len(up) == 1:
                types, elements, _ = gmsh.model.mesh.getElements(2, s)
                boundary_quads += sum(len(e) for t, e in zip(types, elements) if t == report.QUAD)
        tags, coords, _ = gmsh.model.mesh.getNodes()
        positions = {tuple(round(float(x), 9) for x in coords[3 * k:3 * k + 3]) for k in range(len(tags))}
        return volumes, len(tags), len(positions), hex_faces, boundary_quads
    finally:
        gmsh.finalize()


class Volumes(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)

    def out(self, name):
        return os.path.join(self.tmp.name, name)

    def part(self, name, build):
        path = self.out(f"{name}.brep")
        parts.write_built(path, build)
        return path

    def cli(self, *args):
        return subprocess.run(
            [sys.executable, "-m", "meshc_gmsh", *args], capture_output=True, text=True, cwd=os.path.dirname(HERE),
        )

    def blocks(self, name, build, volumes, hexahedra, nodes):
        """Mesh with --dim 3 through the command line: exit 0, every volume a structured
        block, and gmsh's mesh (read back) hexahedra only, `hexahedra` of them on `nodes`
        nodes, conformal (every hexahedron face in one or two hexahedra, those in one exactly
        the boundary quads)."""
        path = self.part(name, build)
        msh = self.out(f"{name}.msh")
        done = self.cli(path, "-o", msh, "--dim", "3", "--size", str(H))
        self.assertEqual(done.returncode, 0, done.stdout + done.stderr)
        self.assertNotIn("Traceback", done.stderr)
        self.assertNotIn("MISMATCH", done.stdout)
        self.assertNotIn("not structured", done.stdout)
        self.assertIn(f", {volumes} volumes ({volumes} structured blocks)", done.stdout)
        got, node_count, positions, hex_faces, boundary_quads = read_mesh(msh)
        self.assertEqual(len(got), volumes)
        for v, types in got.items():
            self.assertEqual(list(types), ["Hexahedron 8"], f"volume {v}: {types}")
        self.assertEqual(sum(t["Hexahedron 8"] for t in got.values()), hexahedra)
        self.assertEqual(node_count, nodes)
        self.assertEqual(positions, nodes, "no two nodes at one place: the blocks share their faces' nodes")
        self.assertLessEqual(max(hex_faces.values()), 2)
        self.assertEqual(sum(1 for n in hex_faces.values() if n == 1), boundary_quads)
        return done

    def test_a_box_is_hexahedra_only_one_per_product_of_its_counts(self):
        done = self.blocks("box", box, 1, 8 * 6 * 4, 9 * 7 * 5)
        self.assertIn("volume 1: a structured block of ", done.stdout)
        result = run(self.part("box2", box), self.out("box2.msh"), size=H, dim=3)
        self.assertEqual((result.exit_code, result.mismatches, result.unstructured), (0, [], {}))
        (b,) = result.blocks
        self.assertEqual(sorted(b.counts), [4, 6, 8])
        self.assertEqual(len(set(b.corners)), 8)
        v = result.meshc.volumes[b.volume]
        self.assertEqual((v.hexahedra, v.others), (b.counts[0] * b.counts[1] * b.counts[2], {}))
        self.assertGreater(v.min_sj, 0.99)

    def test_a_block_whose_sides_are_chains_of_curves_is_hexahedra_only(self):
        done = self.blocks("split_edge", box_with_a_split_edge, 1, 8 * 6 * 4, 9 * 7 * 5)
        self.assertIn("13 curves", done.stdout)

    def test_a_curved_block_is_hexahedra_only(self):
        # The corpus's quarter revolution of a square: two of its faces are quarter cylinders
        # and two quarter annuli, all mapped; gmsh's default sizing.
        path = self.out("quarter.step")
        parts.build("quarter_revolution", path)
        result = run(path, self.out("quarter.msh"), dim=3)
        self.assertEqual((result.exit_code, result.mismatches, result.unstructured), (0, [], {}))
        (b,) = result.blocks
        got, *_ = read_mesh(result.output)
        self.assertEqual(got[b.volume], {"Hexahedron 8": b.counts[0] * b.counts[1] * b.counts[2]})
        self.assertGreater(result.meshc.volumes[b.volume].min_sj, 0.5)

    def test_two_fused_boxes_are_hexahedra_only_and_conformal(self):
        # 4 x 2 x 2 + 2 x 2 x 2 hexahedra; nodes 5 x 3 x 3 + 2 x 3 x 3 (the shared face's once).
        self.blocks("two_boxes", two_boxes, 2, 16 + 8, 45 + 18)

    def test_three_fused_boxes_are_hexahedra_only_and_conformal(self):
        # a 4 x 2 x 2, b 2 x 2 x 2, c 4 x 3 x 2 hexahedra; nodes 5 x 3 x 3 for a, 2 x 3 x 3 more
        # for b (a's x = 2 face shared), 5 x 3 x 3 more for c (its y = 1 face shared with a).
        self.blocks("three_boxes", three_boxes, 3, 16 + 8 + 24, 45 + 18 + 45)

    def test_a_block_beside_a_volume_that_is_not_one_is_hexahedra_the_other_unstructured(self):
        path = self.part("mixed", block_and_holed_box)
        msh = self.out("mixed.msh")
        done = self.cli(path, "-o", msh, "--dim", "3", "--size", str(H))
        self.assertEqual(done.returncode, 0, done.stdout + done.stderr)
        self.assertIn("2 volumes (1 structured blocks)", done.stdout)
        self.assertIn("volume 1: a structured block of ", done.stdout)
        self.assertIn("volume 2 not structured, meshed by gmsh's 3D mesher: 8 faces, not a six-sided block",
                      done.stdout)
        got, *_ = read_mesh(msh)
        self.assertEqual(got[1], {"Hexahedron 8": 4 * 2 * 2})
        self.assertEqual(sorted(got[2]), ["Pyramid 5", "Tetrahedron 4"], "pyramids on its quads, tetrahedra inside")

    def not_blocks(self, name, build, reason, *flags):
        path = self.part(name, build)
        msh = self.out(f"{name}.msh")
        done = self.cli(path, "-o", msh, "--dim", "3", *flags)
        self.assertEqual(done.returncode, 0, done.stdout + done.stderr)
        self.assertNotIn("Traceback", done.stderr)
        self.assertIn(f"volume 1 not structured, meshed by gmsh's 3D mesher: {reason}", done.stdout)
        self.assertIn("1 volumes (0 structured blocks)", done.stdout)
        got, *_ = read_mesh(msh)
        self.assertIn("Tetrahedron 4", got[1], "meshed as gmsh meshes it without meshc")
        self.assertNotIn("Hexahedron 8", got[1])
        return done

    def test_a_cylinder_is_not_claimed_structured_and_says_why(self):
        self.not_blocks("cylinder", cylinder, "4 faces, not a six-sided block")  # its wall split in two

    def test_a_box_with_a_hole_is_not_claimed_structured_and_says_why(self):
        self.not_blocks("box_with_hole", box_with_hole, "8 faces, not a six-sided block")

    def test_a_box_of_paved_faces_is_not_claimed_structured_and_names_the_faces(self):
        done = self.not_blocks("paved_box", box, "face 1 is paved; face 2 is paved", "--scheme", "pave")
        self.assertIn("face 6 is paved", done.stdout)

    def test_a_block_meshed_otherwise_than_hexahedra_is_a_mismatch_naming_the_volume(self):
        # The check itself, on a real mesh: a box meshed by gmsh unstructured (tetrahedra and
        # pyramids) but claimed as a 2 x 2 x 2 block.
        gmsh.initialize(readConfigFiles=False)
        try:
            gmsh.option.setNumber("General.Terminal", 0)
            box(gmsh.model.occ)
            gmsh.model.occ.synchronize()
            for _, s in gmsh.model.getEntities(2):
                gmsh.model.mesh.setRecombine(2, s)
            measured = cli.mesh_and_measure({}, {}, 3)
        finally:
            gmsh.finalize()
        (tag, expected, got), = cli.block_mismatches([apply.Block(1, list(range(1, 9)), (2, 2, 2))], measured)
        self.assertEqual(tag, "volume 1")
        self.assertEqual(expected, "2 x 2 x 2 = 8 hexahedra only")
        self.assertRegex(got, r"^0 hexahedra, \d+ pyramids, \d+ tetrahedra$")
        # and a block meshed as claimed passes
        hexes = report.VolumeMesh(1, 8, {}, 1.0)
        self.assertEqual(cli.block_mismatches([apply.Block(1, [], (2, 2, 2))], cli.Run(volumes={1: hexes})), [])


if __name__ == "__main__":
    unittest.main()
