"""Mechanical parts built with gmsh's OpenCASCADE API, for the bridge's CAD corpus.

`build(name, path)` writes part `name` as a STEP file; `PARTS` lists every name. Each part is
what a machined or turned part is made of: cylinders with holes, fillets and chamfers, bosses,
cones (with an apex: a degenerate edge), tori, spheres (poles and a seam), revolved profiles,
a pipe, a stepped shaft, a flange with bolt holes, a cross-drilled pipe, elliptic and spline extrusions, a filleted
rim (a torus band), a countersunk hole, a slot, a spherical cut, and a plate of more than 200
faces. Sizes are chosen so that gmsh's default 1D sizing gives a few elements
per edge (small models: the corpus runs in CI against a debug meshc).
"""

import math
import os
import sys

import gmsh

occ = None


def _box_with_hole():
    box = occ.addBox(0, 0, 0, 4, 3, 1)
    hole = occ.addCylinder(2, 1.5, -1, 0, 0, 3, 0.6)
    occ.cut([(3, box)], [(3, hole)])


def _cylinder():
    occ.addCylinder(0, 0, 0, 0, 0, 2, 1)


def _filleted_box():
    box = occ.addBox(0, 0, 0, 4, 3, 2)
    occ.synchronize()
    edges = sorted({abs(t) for d, t in gmsh.model.getBoundary(gmsh.model.getBoundary([(3, box)]), combined=False) if d == 1})
    occ.fillet([box], edges, [0.4])


def _chamfered_box():
    box = occ.addBox(0, 0, 0, 4, 3, 2)
    occ.synchronize()
    faces = [s for d, s in gmsh.model.getBoundary([(3, box)]) if d == 2]
    # The four edges of the top face (z = 2, the box's sixth face), chamfered from it.
    edges = sorted({abs(t) for d, t in gmsh.model.getBoundary([(2, faces[5])], combined=False)})
    occ.chamfer([box], edges, [faces[5]] * len(edges), [0.3] * len(edges))


def _boss():
    plate = occ.addBox(-3, -2, 0, 6, 4, 0.8)
    boss = occ.addCylinder(0, 0, 0.8, 0, 0, 1.2, 1)
    occ.fuse([(3, plate)], [(3, boss)])


def _cone():
    occ.addCone(0, 0, 0, 0, 0, 2, 1, 0)


def _truncated_cone():
    occ.addCone(0, 0, 0, 0, 0, 2, 1.2, 0.6)


def _torus():
    occ.addTorus(0, 0, 0, 2, 0.5)


def _sphere():
    occ.addSphere(0, 0, 0, 1)


def _hemisphere():
    ball = occ.addSphere(0, 0, 0, 1)
    cut = occ.addBox(-2, -2, -2, 4, 4, 2)
    occ.cut([(3, ball)], [(3, cut)])


def _revolved_profile():
    pts = [(1, 0), (2, 0), (2, 0.5), (1.5, 0.8), (1.5, 1.6), (1, 1.6)]
    tags = [occ.addPoint(x, 0, z) for x, z in pts]
    lines = [occ.addLine(tags[k], tags[(k + 1) % len(tags)]) for k in range(len(tags))]
    face = occ.addPlaneSurface([occ.addCurveLoop(lines)])
    occ.revolve([(2, face)], 0, 0, 0, 0, 0, 1, 2 * math.pi)


def _quarter_revolution():
    pts = [(1, 0), (2, 0), (2, 1), (1, 1)]
    tags = [occ.addPoint(x, 0, z) for x, z in pts]
    lines = [occ.addLine(tags[k], tags[(k + 1) % len(tags)]) for k in range(len(tags))]
    face = occ.addPlaneSurface([occ.addCurveLoop(lines)])
    occ.revolve([(2, face)], 0, 0, 0, 0, 0, 1, math.pi / 2)


def _pipe():
    outer = occ.addCylinder(0, 0, 0, 0, 0, 4, 1)
    inner = occ.addCylinder(0, 0, -1, 0, 0, 6, 0.7)
    occ.cut([(3, outer)], [(3, inner)])


def _stepped_shaft():
    parts = [occ.addCylinder(0, 0, 0, 0, 0, 2, 0.6), occ.addCylinder(0, 0, 2, 0, 0, 3, 0.9),
             occ.addCylinder(0, 0, 5, 0, 0, 1.5, 0.5)]
    occ.fuse([(3, parts[0])], [(3, p) for p in parts[1:]])


def _flange():
    disk = occ.addCylinder(0, 0, 0, 0, 0, 0.6, 3)
    holes = [occ.addCylinder(0, 0, -1, 0, 0, 3, 1)]
    for k in range(6):
        a = 2 * math.pi * k / 6
        holes.append(occ.addCylinder(2.2 * math.cos(a), 2.2 * math.sin(a), -1, 0, 0, 3, 0.3))
    occ.cut([(3, disk)], [(3, h) for h in holes])


def _cross_drilled_pipe():
    # The pipe with a radial hole through both walls at half height, on the side opposite the
    # cylinders' seams (where the seam split would cut first): each wall has a hole, and the
    # hole's own wall is a cylinder between two closed saddle curves.
    _pipe()
    occ.cut([(3, 1)], [(3, occ.addCylinder(0, 0, 2, -2, 0, 0, 0.25))])


def _elliptic_cylinder():
    e = occ.addEllipse(0, 0, 0, 2, 1)
    face = occ.addPlaneSurface([occ.addCurveLoop([e])])
    occ.extrude([(2, face)], 0, 0, 1.5)


def _spline_extrusion():
    pts = [occ.addPoint(2 * math.cos(a) * (1 + 0.2 * math.sin(3 * a)), 1.5 * math.sin(a), 0)
           for a in (2 * math.pi * k / 8 for k in range(8))]
    curve = occ.addBSpline(pts + [pts[0]])
    face = occ.addPlaneSurface([occ.addCurveLoop([curve])])
    occ.extrude([(2, face)], 0, 0, 1)


def _bracket():
    base = occ.addBox(0, 0, 0, 4, 3, 0.5)
    wall = occ.addBox(0, 0, 0, 0.5, 3, 3)
    out, _ = occ.fuse([(3, base)], [(3, wall)])
    occ.synchronize()
    # The inner corner edge: along y at x = 0.5, z = 0.5.
    inner = gmsh.model.getEntitiesInBoundingBox(0.49, -0.01, 0.49, 0.51, 3.01, 0.51, 1)
    occ.fillet([out[0][1]], [t for _, t in inner], [0.3])
    occ.synchronize()
    hole = occ.addCylinder(2.5, 1.5, -1, 0, 0, 3, 0.5)
    occ.cut(occ.getEntities(3)[:1], [(3, hole)])


def _thin_bracket():
    # The bracket with thin legs and a small inner fillet: its two L faces map (one reflex
    # vertex passed) with a cell whose sine meshc's check lets through (above 0.1) but whose
    # gmsh minSJ is 0.135, below the corpus's 0.2: the bridge gives them back to meshc.
    base = occ.addBox(0, 0, 0, 3, 3, 0.2)
    wall = occ.addBox(0, 0, 0, 0.2, 3, 3)
    out, _ = occ.fuse([(3, base)], [(3, wall)])
    occ.synchronize()
    inner = gmsh.model.getEntitiesInBoundingBox(0.19, -0.01, 0.19, 0.21, 3.01, 0.21, 1)
    occ.fillet([out[0][1]], [t for _, t in inner], [0.1])


def _curved_bracket():
    # An L-shaped strip of a cylinder wall (radius 2 to 2.3): its inner and outer faces are
    # L shapes on cylinders; meshc maps the inner one with gmsh minSJ 0.186 on the real face.
    wall = occ.addCylinder(0, 0, -1, 0, 0, 4, 2.3)
    bore = occ.addCylinder(0, 0, -1.5, 0, 0, 5, 2)
    occ.cut([(3, wall)], [(3, bore)])
    foot = occ.addBox(0, -1.75, 0, 4, 3.5, 0.3)
    leg = occ.addBox(0, -1.75, 0, 4, 0.3, 2)
    occ.fuse([(3, foot)], [(3, leg)])
    occ.intersect([(3, wall)], [(3, foot)])


def _many_faces():
    plate = occ.addBox(0, 0, 0, 18, 12, 0.5)
    tools = []
    for i in range(9):
        for j in range(6):
            x, y = 1 + 2 * i, 1 + 2 * j
            if (i + j) % 3 == 0:
                tools.append(occ.addCylinder(x, y, 0.5, 0, 0, 0.6, 0.4))
            else:
                tools.append(occ.addBox(x - 0.4, y - 0.4, 0.5, 0.8, 0.8, 0.6))
    occ.fuse([(3, plate)], [(3, t) for t in tools])


def _filleted_cylinder():
    cyl = occ.addCylinder(0, 0, 0, 0, 0, 2, 1)
    occ.synchronize()
    top = gmsh.model.getEntitiesInBoundingBox(-1.1, -1.1, 1.9, 1.1, 1.1, 2.1, 1)
    occ.fillet([cyl], [t for _, t in top], [0.3])


def _countersunk_plate():
    plate = occ.addBox(-2, -2, 0, 4, 4, 1)
    hole = occ.addCylinder(0, 0, -1, 0, 0, 3, 0.4)
    sink = occ.addCone(0, 0, 0.5, 0, 0, 0.6, 0.3, 0.9)
    occ.cut([(3, plate)], [(3, hole), (3, sink)])


def _slot():
    plate = occ.addBox(-3, -2, 0, 6, 4, 0.6)
    slot = occ.addBox(-1, -0.4, -1, 2, 0.8, 3)
    ends = [occ.addCylinder(x, 0, -1, 0, 0, 3, 0.4) for x in (-1, 1)]
    tool, _ = occ.fuse([(3, slot)], [(3, e) for e in ends])
    occ.cut([(3, plate)], tool)


def _sphere_corner():
    box = occ.addBox(0, 0, 0, 2, 2, 2)
    ball = occ.addSphere(2, 2, 2, 1.2)
    occ.cut([(3, box)], [(3, ball)])


PARTS = {
    "cylinder": _cylinder,
    "box_with_hole": _box_with_hole,
    "filleted_box": _filleted_box,
    "chamfered_box": _chamfered_box,
    "boss": _boss,
    "cone": _cone,
    "truncated_cone": _truncated_cone,
    "torus": _torus,
    "sphere": _sphere,
    "hemisphere": _hemisphere,
    "revolved_profile": _revolved_profile,
    "quarter_revolution": _quarter_revolution,
    "pipe": _pipe,
    "stepped_shaft": _stepped_shaft,
    "flange": _flange,
    "cross_drilled_pipe": _cross_drilled_pipe,
    "elliptic_cylinder": _elliptic_cylinder,
    "spline_extrusion": _spline_extrusion,
    "bracket": _bracket,
    "filleted_cylinder": _filleted_cylinder,
    "countersunk_plate": _countersunk_plate,
    "slot": _slot,
    "sphere_corner": _sphere_corner,
    "thin_bracket": _thin_bracket,
    "curved_bracket": _curved_bracket,
    "many_faces": _many_faces,
}


def build(name, path):
    """Write part `name` to `path` (STEP). Opens and closes its own gmsh session."""

    def make(kernel):
        global occ
        occ = kernel
        PARTS[name]()

    write_built(path, make, name)


def write_built(path, make, name="part"):
    """Write the model `make(occ)` builds to `path` (STEP, BREP: by its extension), in a gmsh
    session of its own."""
    gmsh.initialize(readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add(name)
        make(gmsh.model.occ)
        gmsh.model.occ.synchronize()
        # OpenCASCADE's STEP writer prints its statistics on file descriptor 1.
        sys.stdout.flush()
        saved = os.dup(1)
        try:
            with open(os.devnull, "w") as null:
                os.dup2(null.fileno(), 1)
                gmsh.write(path)
        finally:
            os.dup2(saved, 1)
            os.close(saved)
    finally:
        gmsh.finalize()
