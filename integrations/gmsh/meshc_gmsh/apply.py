"""meshc's answer applied to the original gmsh model.

In: the loaded gmsh model, its `Conversion`, and the document of `meshc solve --format json`.
Out: meshing constraints on the model (and the list of surfaces set to be mapped, with their
corners and expected grid):

- every converted curve: its old constraints removed, `Transfinite Curve` with the assigned
  intervals + 1 nodes (keeping the progression or bump of a `Transfinite Curve` the model
  already had);
- every converted surface: recombined (quads); a `map` surface with corners on vertices gets
  `Transfinite Surface` on those four points, which gmsh meshes as an i x j grid whose sides
  may be chains of curves;
- a `map` surface with corners on mesh nodes (meshc chooses them only for an explicit `map`
  on a loop of fewer than four usable vertices, like a disk bounded by one circle) would need
  a gmsh point on each corner node, which the bridge does not create: it is meshed
  unstructured with the same counts, and the report says so;
- `submap`, `triangle` and `pave` surfaces are meshed unstructured (Delaunay, then blossom
  recombination), which keeps every curve's count.
"""

from dataclasses import dataclass

import gmsh


@dataclass
class Mapped:
    surface: int
    corners: list
    # intervals along sides 1 and 2: the grid is i x j quads
    grid: tuple


def tag_of(conv, name):
    return conv.entities[name][1]


def apply(conv, answer):
    """Set the constraints; return (mapped surfaces, notes on surfaces not mapped as asked)."""
    notes = []
    dim_tags = [(1, c) for c in conv.curves] + [(2, s) for s in conv.surfaces]
    gmsh.model.mesh.removeConstraints(dim_tags)
    for curve in answer["curves"]:
        name = curve["name"]
        if name not in conv.entities:
            continue
        tag = tag_of(conv, name)
        _, kind, coef = conv.transfinite.get(tag, (0, "Progression", 1.0))
        gmsh.model.mesh.setTransfiniteCurve(tag, curve["intervals"] + 1, kind, coef)
    mapped = []
    for surface in answer["surfaces"]:
        tag = tag_of(conv, surface["name"])
        gmsh.model.mesh.setRecombine(2, tag)
        if surface["scheme"] != "map":
            gmsh.model.mesh.setAlgorithm(2, tag, 5)
            continue
        corners = surface["corners"]
        if all("vertex" in c for c in corners):
            points = [tag_of(conv, c["vertex"]) for c in corners]
            gmsh.model.mesh.setTransfiniteSurface(tag, "Left", points)
            sides = surface["sides"]
            mapped.append(Mapped(tag, points, (sides[0]["intervals"], sides[1]["intervals"])))
        else:
            gmsh.model.mesh.setAlgorithm(2, tag, 5)
            notes.append(
                f"surface {tag}: meshc maps it with corners on mesh nodes; gmsh needs points "
                "there, which this bridge does not create yet, so it is meshed unstructured "
                "with the same counts"
            )
    return mapped, notes
