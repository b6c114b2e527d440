"""meshc example files rebuilt as OpenCASCADE `.geo` scripts, for the bridge's tests.

`geo_of(mesh_text, counts)` reads the subset of the `.mesh` language the submapped examples and
fixtures use (vertices, straight curves and `arc center (x, y)` arcs, surfaces of loops and
holes) and writes a `SetFactory("OpenCASCADE")` script with one gmsh surface per meshc surface,
its curves shared, and each curve's `Transfinite Curve` count (intervals + 1) from `counts`
(meshc's answer for the file), so that `meshc-gmsh --keep` solves the same intervals. Anything
outside that subset raises ValueError naming the line.
"""

import re

NUMBER = r"-?\d+(?:\.\d+)?(?:e-?\d+)?"
VERTEX = re.compile(rf"^vertex\s+(\w+)\s*\(\s*({NUMBER})\s*,\s*({NUMBER})\s*(?:,\s*({NUMBER})\s*)?\)\s*$")
CURVE = re.compile(rf"^curve\s+(\w+)\s+(\w+)\s*->\s*(\w+)(?:\s+arc\s+center\s*\(\s*({NUMBER})\s*,\s*({NUMBER})\s*\))?\s*(?:\w+\s+\S+\s*)*$")
SURFACE = re.compile(r"^surface\s+(\w+)\s+\w+\s*\{(.*)\}\s*$", re.S)


def statements(text):
    """Statements without comments, a `surface ... { ... }` as one."""
    lines = [re.sub(r"#.*", "", line).strip() for line in text.splitlines()]
    out, block = [], None
    for line in lines:
        if not line:
            continue
        if block is not None:
            block += " " + line
            if "}" in line:
                out.append(block)
                block = None
        elif line.startswith(("surface", "volume")) and "}" not in line:
            block = line
        else:
            out.append(line)
    return out


def geo_of(text, counts):
    points, curves, surfaces = {}, {}, []
    out = ['SetFactory("OpenCASCADE");']
    for st in statements(text):
        if st.startswith(("default", "volume", "constrain")):
            continue
        m = VERTEX.match(st)
        if m:
            points[m.group(1)] = len(points) + 1
            z = m.group(4) or "0"
            out.append(f"Point({points[m.group(1)]}) = {{{m.group(2)}, {m.group(3)}, {z}}};")
            continue
        m = CURVE.match(st)
        if m:
            name, a, b = m.group(1), points[m.group(2)], points[m.group(3)]
            curves[name] = tag = len(curves) + 1
            if m.group(4) is not None:
                centre = len(points) + 1000 + tag
                out.append(f"Point({centre}) = {{{m.group(4)}, {m.group(5)}, 0}};")
                out.append(f"Circle({tag}) = {{{a}, {centre}, {b}}};")
            else:
                out.append(f"Line({tag}) = {{{a}, {b}}};")
            continue
        m = SURFACE.match(st)
        if m:
            loops = []
            for part in re.split(r"\b(?:loop|hole)\b", m.group(2))[1:]:
                names = part.split()
                loop = len(surfaces) * 10 + len(loops) + 1
                signed = [curves[n.lstrip("-")] for n in names]
                out.append(f"Curve Loop({loop}) = {{{', '.join(map(str, signed))}}};")
                loops.append(loop)
            surfaces.append(m.group(1))
            out.append(f"Plane Surface({len(surfaces)}) = {{{', '.join(map(str, loops))}}};")
            continue
        raise ValueError(f"not in the subset cad.py reads: {st}")
    for name, tag in curves.items():
        out.append(f"Transfinite Curve{{{tag}}} = {counts[name] + 1};")
    return "\n".join(out) + "\n", curves, surfaces
