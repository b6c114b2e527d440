"""All quads on an unstructured surface without touching its boundary: the triangles that gmsh's
recombination leaves are removed in pairs.

In: one surface's mesh as arrays: node coordinates (N x 3), quads (Q x 4 node indices), triangles
(T x 3), and per node whether it is fixed (on the surface's boundary curves or points). Out: the
new coordinates (the N old nodes first, moved only if not fixed, then the new ones) and the quads.
Only the elements a pairing reaches are made Python objects; the rest stay numpy rows, so a
surface of 100,000 quads with a few triangles costs a few tenths of a second (BENCHMARKS.md).

Why the triangles pair up: with T triangles, Q quads, B boundary edges and E interior edges,
3T + 4Q = 2E + B, so T and B have the same parity; meshc gives every paved surface an even
boundary sum, so T is even.

How (issue 25). First, every triangle of gmsh's that is inverted against the normals (on a face
whose curves have one or two edges, gmsh can cut a non-convex quadrilateral by the wrong
diagonal: a triangle folded over the chord of an arc) has its diagonal with a neighbouring
triangle flipped, when both new triangles are then the right way round (`_untangle`). Then one
pair at a time on the updated mesh:

1. From a triangle, a breadth-first search of the dual graph (elements, joined across interior
   edges) through quads only finds the nearest other triangle: a path t0, q1 .. qk, t1.
2. Every interior edge the path crosses is split at its midpoint. Each quad on the path becomes
   two quads when the path enters and leaves it through opposite edges, or three around a new
   node at its centre when through adjacent edges; each end triangle becomes a quad (its split
   edge gives it a fourth node). Two triangles next to each other (k = 0) are merged into one
   quad instead (a split there would leave a node in only two elements); when that quad has a
   corner no smoothing can mend (a sine below 0.2 between three fixed nodes), the longer path
   is taken if there is one, else the quad is re-cut with a neighbouring quad (`rotate`), else
   the pair is moved one layer inward (`move_inward`) and paired again.
3. No boundary edge, and no edge in `walls` (curves embedded in the surface), is ever crossed
   (a path only crosses edges between two elements), so every curve keeps its count, and every
   node of the input stays where it was until 4.
4. Smoothing, on the nodes the splits created or whose elements changed, and one ring of nodes
   around them (never a fixed node): a constrained Laplacian (a node moves to the mean of its
   edge neighbours, or half way, only if the worst corner of its quads does not get worse, or
   stays above 0.5), then, for every node of a quad whose worst quality is still below 0.35
   (`UNTANGLE_BELOW`), a compass search that maximizes that worst quality (untangling, and
   mending poor quads: stopping at 0.2 left quads at minSJ 0.16 on component8.step). A corner's quality is the sine
   of its angle signed by the surface's normal at the node (the CAD face's, `getNormal`, from
   `surface`; without them, the input elements' own orientation), so a quad whose four corners
   are positive is convex and not inverted; once they are, a quad also counts its worst corner
   Jacobian over the mean of its four (`_shape`, gmsh's minSJ of a planar quad), so that no
   edge shrinks to nothing. An optional `project` callback puts moved nodes back on a curved
   surface.
5. A small surface whose worst quad is still poor (below 0.4 with at most 24 triangles, else
   below 0.2) is paired again from other triangles, and the best of those meshes kept
   (`ATTEMPTS`).
0. (Before 1, after the untangling.) gmsh's own quads with a corner below 0.2 between three
   fixed nodes, which no smoothing can move, are re-cut with a neighbouring quad when that is
   better (`_recut`, `rotate`).
6. Every poor quad of the whole surface (`_shape` below 0.3, `POOR`), gmsh's own quads far from
   any triangle included, has its nodes and one ring around them smoothed the same way
   (`_polish`): on gmsh's tutorial t13 gmsh's own quads went down to minSJ 0.007 and were left
   so. `surface` does this also on a surface without triangles (its elements stay, nodes move).

`surface` then measures every quad of the surface as gmsh holds it against the CAD face's
normal (`inverted`); the bridge says MISMATCH for a surface with an inverted quad.
"""

import math
from collections import deque

import numpy as np


class OddTriangles(ValueError):
    """The surface has an odd number of triangles (an odd boundary sum): one cannot go."""


def _normals(xyz, elements):
    """Per node, the normalized sum of its elements' area vectors (the elements' orientation)."""
    n = np.zeros_like(xyz)
    for conn in elements:
        if len(conn) == 0:
            continue
        p = xyz[conn]
        if conn.shape[1] == 3:
            a = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        else:
            a = np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1])
        nodes = conn.reshape(-1)
        for x in range(3):
            n[:, x] += np.bincount(nodes, weights=np.repeat(a[:, x], conn.shape[1]), minlength=len(xyz))
    length = np.linalg.norm(n, axis=1)
    length[length == 0] = 1.0
    return n / length[:, None]


def _tri_quality(xyz, t, normals):
    """The worst corner sine of triangle t, signed by its nodes' normals."""
    return min(_corner(xyz[t[k]], xyz[t[k - 1]], xyz[t[(k + 1) % 3]], normals[t[k]]) for k in range(3))


def _untangle(xyz, triangles, normals, walls):
    """gmsh's triangles can be folded over (on a face whose curves have one or two edges, a
    triangle across the chord of an arc covers the hole the arc bounds): each triangle that is
    inverted against the normals gets the diagonal it shares with a neighbouring triangle
    flipped, when both new triangles are then the right way round and their worst corner is
    better. Returns the triangles (a new array if any was flipped) and how many flips."""
    if len(triangles) == 0:
        return triangles, 0
    p = xyz[triangles]
    area = np.einsum("ij,ij->i", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), normals[triangles].sum(axis=1))
    if np.all(area > 0):
        return triangles, 0
    tris = triangles.tolist()
    wall = {(min(int(a), int(b)), max(int(a), int(b))) for a, b in np.asarray(walls, dtype=np.int64).reshape(-1, 2)}
    xyz_l, nrm = xyz.tolist(), normals.tolist()
    flips = 0
    for _ in range(4 * len(tris)):
        edges = {}
        for i, t in enumerate(tris):
            for k in range(3):
                a, b = t[k], t[(k + 1) % 3]
                edges.setdefault((min(a, b), max(a, b)), []).append(i)
        done = False
        for i, t in enumerate(tris):
            qi = _tri_quality(xyz_l, t, nrm)
            if qi > 0:
                continue
            for k in range(3):
                a, b = t[k], t[(k + 1) % 3]
                key = (min(a, b), max(a, b))
                on = edges[key]
                if len(on) != 2 or key in wall:
                    continue
                j = on[0] if on[1] == i else on[1]
                (c,) = [v for v in t if v not in key]
                (d,) = [v for v in tris[j] if v not in key]
                # t is (a, b, c) in its order; the quad a d b c, cut along c-d instead
                n1, n2 = [a, d, c], [d, b, c]
                q = min(_tri_quality(xyz_l, n1, nrm), _tri_quality(xyz_l, n2, nrm))
                if q > 0 and q > min(qi, _tri_quality(xyz_l, tris[j], nrm)):
                    tris[i], tris[j] = n1, n2
                    flips += 1
                    done = True
                    break
            if done:
                break
        if not done:
            break
    return (np.asarray(tris, dtype=np.int64).reshape(-1, 3), flips) if flips else (triangles, 0)


class _Lazy:
    """A list over the rows of numpy arrays, each row made a Python object on first use (most
    of a big surface is never looked at); assignments and appends live in Python."""

    def __init__(self, count, row):
        self.n0, self.row, self.over, self.extra = count, row, {}, []

    def __len__(self):
        return self.n0 + len(self.extra)

    def __getitem__(self, i):
        if i >= self.n0:
            return self.extra[i - self.n0]
        try:
            return self.over[i]
        except KeyError:
            got = self.over[i] = self.row(i)
            return got

    def __setitem__(self, i, value):
        if i >= self.n0:
            self.extra[i - self.n0] = value
        else:
            self.over[i] = value

    def append(self, value):
        self.extra.append(value)

    def pop(self):
        return self.extra.pop()


def _neighbours(quads, triangles, walls):
    """Per element (quads first, then triangles), per local edge k (nodes k, k + 1), the
    element across it, or -1 on the boundary and across a wall (vectorized)."""
    halves = []
    for first, conn in ((0, quads), (len(quads), triangles)):
        m = conn.shape[1]
        ids = first + np.arange(len(conn))
        for k in range(m):
            a, b = conn[:, k], conn[:, (k + 1) % m]
            halves.append(np.stack([np.minimum(a, b), np.maximum(a, b), ids, np.full(len(conn), k)], axis=1))
    h = np.concatenate(halves)
    order = np.lexsort((h[:, 1], h[:, 0]))
    h = h[order]
    same = (h[1:, 0] == h[:-1, 0]) & (h[1:, 1] == h[:-1, 1])
    if np.any(same[1:] & same[:-1]):
        raise ValueError("an edge is in more than two elements: the surface mesh is not a manifold")
    i = np.nonzero(same)[0]
    if len(walls) and len(i):
        top = int(h[:, 1].max()) + 1
        w = np.asarray(walls, dtype=np.int64).reshape(-1, 2)
        keys = np.minimum(w[:, 0], w[:, 1]) * top + np.maximum(w[:, 0], w[:, 1])
        i = i[~np.isin(h[i, 0] * top + h[i, 1], keys)]
    nbr = np.full((len(quads) + len(triangles), 4), -1, dtype=np.int64)
    nbr[h[i, 2], h[i, 3]] = h[i + 1, 2]
    nbr[h[i + 1, 2], h[i + 1, 3]] = h[i, 2]
    return nbr


class _Mesh:
    def __init__(self, xyz, quads, triangles, normals, fixed, walls=()):
        nq, n = len(quads), len(quads) + len(triangles)
        self.xyz = _Lazy(len(xyz), lambda i: tuple(xyz[i].tolist()))
        self.normals = _Lazy(len(xyz), lambda i: tuple(normals[i].tolist()))
        self.fixed = _Lazy(len(xyz), lambda i: bool(fixed[i]))
        self.quads, self.nq = quads, nq
        self.elems = _Lazy(n, lambda e: quads[e].tolist() if e < nq else triangles[e - nq].tolist())
        nbr = _neighbours(quads, triangles, walls)
        self.nbr = _Lazy(n, lambda e: nbr[e].tolist() if e < nq else nbr[e, :3].tolist())
        # how many more times a poor corner pair may be moved inward (a guard, never reached)
        self.inward = 64
        self.triangles = set(range(nq, n))
        self.changed = set()

    def output(self, xyz):
        """The coordinates (the input's `xyz` as moved, then the new nodes) and the quads, as
        arrays."""
        out = xyz.copy()
        for v, p in self.xyz.over.items():
            out[v] = p
        out = np.concatenate([out, np.asarray(self.xyz.extra, dtype=float).reshape(-1, 3)])
        keep = np.ones(self.nq, dtype=bool)
        for e, conn in self.elems.over.items():
            if conn is None and e < self.nq:
                keep[e] = False
        new = [conn for conn in self.elems.extra if conn is not None]
        quads = np.concatenate([self.quads[keep], np.asarray(new, dtype=np.int64).reshape(-1, 4)])
        return out, quads

    def path(self, start, avoid=-1):
        """The nearest other triangle through quads: the elements from `start` to it (not
        stepping from `start` straight to `avoid`)."""
        parent = {start: None}
        queue = deque([start])
        while queue:
            e = queue.popleft()
            for f in self.nbr[e]:
                if f < 0 or f in parent or (e == start and f == avoid):
                    continue
                parent[f] = e
                if f in self.triangles:
                    out = [f]
                    while parent[out[-1]] is not None:
                        out.append(parent[out[-1]])
                    return out[::-1]
                queue.append(f)
        return None

    def local(self, e, f):
        """The local edge of element e that it shares with f."""
        return self.nbr[e].index(f)

    def add_node(self, around):
        """A new node at the mean of the nodes `around`, its normal the mean of theirs."""
        self.xyz.append(tuple(sum(self.xyz[v][x] for v in around) / len(around) for x in range(3)))
        n = [sum(self.normals[v][x] for v in around) for x in range(3)]
        length = math.sqrt(sum(x * x for x in n)) or 1.0
        self.normals.append(tuple(x / length for x in n))
        self.fixed.append(False)
        return len(self.xyz) - 1

    def midpoint(self, a, b):
        return self.add_node((a, b))

    def merged(self, path, poor_too=False):
        """The quad that two neighbouring triangles make, or None if it is poor (a corner's
        sine below 0.2: a straight or reflex corner, which smoothing cannot always mend when
        its nodes are on the boundary)."""
        t0, t1 = path
        k = self.local(t0, t1)
        a, b, c = (self.elems[t0][(k + i) % 3] for i in range(3))
        (d,) = [v for v in self.elems[t1] if v not in (a, b)]
        quad = [a, d, b, c]
        return quad if poor_too or quad_quality(self.xyz, quad, self.normals) >= 0.2 else None

    def replace(self, old, new):
        """Replace the elements `old` by the node lists `new`, keeping the neighbours right."""
        outside = set()
        for e in old:
            outside.update(f for f in self.nbr[e] if f >= 0 and f not in old)
        ids = []
        for conn in new:
            self.elems.append(conn)
            self.nbr.append([-1] * len(conn))
            ids.append(len(self.elems) - 1)
        for e in old:
            self.elems[e] = None
            self.nbr[e] = []
            self.triangles.discard(e)
        edges = {}
        for e in ids + sorted(outside):
            conn = self.elems[e]
            for k in range(len(conn)):
                a, b = conn[k], conn[(k + 1) % len(conn)]
                edges.setdefault((min(a, b), max(a, b)), []).append((e, k))
        for on in edges.values():
            if len(on) == 2:
                (e1, k1), (e2, k2) = on
                self.nbr[e1][k1] = e2
                self.nbr[e2][k2] = e1
        for e in outside:
            # an outside element's edge to an old element that is not shared any more
            self.nbr[e] = [f if f < 0 or self.elems[f] is not None else -1 for f in self.nbr[e]]
        self.changed.update(ids)
        self.changed.difference_update(old)

    def settled(self, conn):
        """The worst corner of a quad among those smoothing cannot change (a fixed node between
        two fixed nodes), and its worst corner of all."""
        fixed = self.fixed
        worst, every = 1.0, 1.0
        for k in range(4):
            p, a, b = conn[k], conn[k - 1], conn[(k + 1) % 4]
            q = _corner(self.xyz[p], self.xyz[a], self.xyz[b], self.normals[p])
            every = min(every, q)
            if fixed[p] and fixed[a] and fixed[b]:
                worst = min(worst, q)
        return worst, every

    def rotate(self, e):
        """Mend a poor quad (two merged triangles whose nodes are all on the boundary, say) with
        a neighbouring quad: of the hexagon the two make, take the split into two quads by the
        diagonal between opposite nodes that is best, if better than now: first by the worst
        corner smoothing cannot change, then by the worst corner."""
        conn = self.elems[e]
        best = (self.settled(conn), None)
        for k, f in enumerate(self.nbr[e]):
            if f < 0 or len(self.elems[f]) != 4:
                continue
            other = self.elems[f]
            j = other.index(conn[(k + 1) % 4])
            h = [conn[(k + 1) % 4], conn[(k + 2) % 4], conn[(k + 3) % 4], conn[k], other[(j + 2) % 4], other[(j + 3) % 4]]
            if len(set(h)) != 6:
                continue
            for i in (1, 2):
                a = [h[(i + m) % 6] for m in range(4)]
                b = [h[(i + 3 + m) % 6] for m in range(4)]
                sa, sb = self.settled(a), self.settled(b)
                q = (min(sa[0], sb[0]), min(sa[1], sb[1]))
                if q > best[0] and q[0] >= 0.2:
                    best = (q, (f, h, [a, b]))
            # three quads around a node at the hexagon's centre (kept only if chosen)
            o = self.add_node(h)
            for i in (0, 1):
                fan = [[h[(i + 2 * m) % 6], h[(i + 2 * m + 1) % 6], h[(i + 2 * m + 2) % 6], o] for m in range(3)]
                got = [self.settled(c) for c in fan]
                q = (min(g[0] for g in got), min(g[1] for g in got))
                if q > best[0] and q[0] >= 0.2:
                    best = (q, (f, h, fan))
            self.drop_last_node()
        if best[1] is not None:
            f, h, quads = best[1]
            if len(quads) == 3:
                o = self.add_node(h)
                quads = [[o if v == len(self.xyz) - 1 else v for v in c] for c in quads]
            self.replace([e, f], quads)
        return best[0][0] >= 0.2

    def move_inward(self, e):
        """A poor quad that no split with a neighbour mends (two triangles merged in a corner
        whose sides' nodes are collinear): split its edge to a neighbouring quad at the
        midpoint and cut each of the two pentagons into a quad and a triangle, so the pair of
        triangles sits one layer further in, where the next pairing takes them through a quad."""
        conn = self.elems[e]
        best = None
        for k, f in enumerate(self.nbr[e]):
            if f < 0 or len(self.elems[f]) != 4:
                continue
            other = self.elems[f]
            j = other.index(conn[(k + 1) % 4])
            # the pentagons, both from the shared edge's end: Q = p0 m p1 p2 p3, N = n0 m n1 n2 n3
            m = self.midpoint(conn[k], conn[(k + 1) % 4])
            p = [conn[(k + 1) % 4], conn[(k + 2) % 4], conn[(k + 3) % 4], conn[k]]
            n = [other[(j + 1) % 4], other[(j + 2) % 4], other[(j + 3) % 4], other[j]]
            for side_p in (0, 1):
                for side_n in (0, 1):
                    # a triangle at m's one neighbour or the other, the rest a quad
                    if side_p == 0:
                        tp, qp = [m, p[0], p[1]], [m, p[1], p[2], p[3]]
                    else:
                        tp, qp = [p[2], p[3], m], [m, p[0], p[1], p[2]]
                    if side_n == 0:
                        tn, qn = [m, n[0], n[1]], [m, n[1], n[2], n[3]]
                    else:
                        tn, qn = [n[2], n[3], m], [m, n[0], n[1], n[2]]
                    if side_p == side_n:
                        continue  # the triangles would share an edge at m
                    sp, sn = self.settled(qp), self.settled(qn)
                    q = (min(sp[0], sn[0]), min(sp[1], sn[1]))
                    if best is None or q > best[0]:
                        best = (q, f, [qp, qn, tp, tn])
            self.drop_last_node()
        if best is None:
            return
        _, f, new = best
        m = self.midpoint(conn[self.local(e, f)], conn[(self.local(e, f) + 1) % 4])
        self.replace([e, f], new)
        for t in range(len(self.elems) - 2, len(self.elems)):
            self.triangles.add(t)
        self.inward -= 1
        assert m == len(self.xyz) - 1

    def drop_last_node(self):
        self.xyz.pop()
        self.normals.pop()
        self.fixed.pop()

    def remove_pair(self, path):
        """Turn the two end triangles of `path` into quads (see the module documentation)."""
        elems = self.elems
        if len(path) == 2:
            self.replace(path, [self.merged(path, poor_too=True)])
            q = len(self.elems) - 1
            if self.settled(self.elems[q])[0] < 0.2 and not self.rotate(q) and self.inward:
                self.move_inward(q)
            return
        # the node splitting each crossed edge, by the edge's two elements
        mids = {}
        for e, f in zip(path, path[1:]):
            k = self.local(e, f)
            conn = elems[e]
            m = self.midpoint(conn[k], conn[(k + 1) % len(conn)])
            mids[(e, f)] = mids[(f, e)] = m
        new = []
        for i, e in enumerate(path):
            conn = elems[e]
            if i in (0, len(path) - 1):
                f = path[1] if i == 0 else path[-2]
                k = self.local(e, f)
                a, b, c = (conn[(k + j) % 3] for j in range(3))
                new.append([a, mids[(e, f)], b, c])
                continue
            ki, ko = self.local(e, path[i - 1]), self.local(e, path[i + 1])
            mi, mo = mids[(e, path[i - 1])], mids[(e, path[i + 1])]
            if (ko - ki) % 4 == 2:
                a, b, c, d = (conn[(ki + j) % 4] for j in range(4))
                new += [[a, mi, mo, d], [mi, b, c, mo]]
                continue
            # adjacent: the first of the two edges (in the quad's order) at local 0
            if (ko - ki) % 4 == 1:
                k, m1, m2 = ki, mi, mo
            else:
                k, m1, m2 = ko, mo, mi
            a, b, c, d = (conn[(k + j) % 4] for j in range(4))
            o = self.add_node((a, b, c, d))
            new += [[a, m1, o, d], [m1, b, m2, o], [m2, c, d, o]]
        self.replace(path, new)


def _corner(p, prev, nxt, n):
    """The sine of the corner at p (from prev to next), signed by the normal n."""
    ux, uy, uz = nxt[0] - p[0], nxt[1] - p[1], nxt[2] - p[2]
    vx, vy, vz = prev[0] - p[0], prev[1] - p[1], prev[2] - p[2]
    cx, cy, cz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    lu = math.sqrt(ux * ux + uy * uy + uz * uz)
    lv = math.sqrt(vx * vx + vy * vy + vz * vz)
    if lu == 0 or lv == 0:
        return -1.0
    return (cx * n[0] + cy * n[1] + cz * n[2]) / (lu * lv)


def _shape(xyz, conn, normals):
    """The quality smoothing maximizes for one quad: its worst corner sine (signed by the
    normals), or, if lower, its worst corner's Jacobian over the mean of its four (what gmsh's
    minSJ measures of a planar quad: 1 for any parallelogram, 0 when a corner is flat or an
    edge has shrunk to nothing), once every sine is positive. The sine alone does not see an edge shrink: a
    node pushed onto its neighbour keeps every sine and makes a degenerate quad."""
    js, worst = [], 1.0
    for k in range(4):
        p, a, b = xyz[conn[k]], xyz[conn[k - 1]], xyz[conn[(k + 1) % 4]]
        n = normals[conn[k]]
        ux, uy, uz = b[0] - p[0], b[1] - p[1], b[2] - p[2]
        vx, vy, vz = a[0] - p[0], a[1] - p[1], a[2] - p[2]
        j = (uy * vz - uz * vy) * n[0] + (uz * vx - ux * vz) * n[1] + (ux * vy - uy * vx) * n[2]
        lu = math.sqrt(ux * ux + uy * uy + uz * uz)
        lv = math.sqrt(vx * vx + vy * vy + vz * vz)
        q = j / (lu * lv) if lu and lv else -1.0
        if q < worst:
            worst = q
        js.append(j)
    if worst <= 0:
        return worst  # untangling: the sines alone, which vary smoothly through zero
    ratio = min(js) / (sum(js) / 4)
    return ratio if ratio < worst else worst


def quad_quality(xyz, conn, normals):
    """The worst corner of one quad (the sine of its angle, signed by the nodes' normals)."""
    return min(
        _corner(xyz[conn[k]], xyz[conn[k - 1]], xyz[conn[(k + 1) % 4]], normals[conn[k]])
        for k in range(4)
    )


def _smooth(xyz, quads, movable, normals, project, sweeps=12):
    """Constrained Laplacian then compass-search untangling of the `movable` nodes, in place.
    `quads`: the quads (node lists) that hold them."""
    # the nodes involved as a plain dict (the lazy lists' lookups cost more than the geometry),
    # the movable ones written back at the end
    lazy = xyz
    xyz = {v: lazy[v] for conn in quads for v in conn}
    normals = {v: normals[v] for v in xyz}
    _smooth_nodes(xyz, quads, movable, normals, project, sweeps)
    for v in movable:
        lazy[v] = xyz[v]


def _smooth_nodes(xyz, quads, movable, normals, project, sweeps):
    around = {v: [] for v in movable}
    edge_nb = {v: set() for v in movable}
    for conn in quads:
        for k, v in enumerate(conn):
            if v in around:
                around[v].append(conn)
                edge_nb[v].add(conn[k - 1])
                edge_nb[v].add(conn[(k + 1) % 4])
    order = sorted(movable)

    def worst(v):
        w = 1.0
        for conn in around[v]:
            q = _shape(xyz, conn, normals)
            if q < w:
                w = q
        return w

    def place(p):
        return project(p) if project is not None else p

    for _ in range(sweeps):
        moved = 0.0
        for v in order:
            p = xyz[v]
            nb = edge_nb[v]
            sx = sy = sz = 0.0
            for u in nb:
                x, y, z = xyz[u]
                sx += x
                sy += y
                sz += z
            k = len(nb)
            target = (sx / k, sy / k, sz / k)
            old = worst(v)
            for t in (1.0, 0.5):
                cand = place((p[0] + t * (target[0] - p[0]), p[1] + t * (target[1] - p[1]), p[2] + t * (target[2] - p[2])))
                xyz[v] = cand
                new = worst(v)
                if new >= old or new >= 0.5:
                    d = math.dist(p, cand) / (math.dist(p, xyz[next(iter(nb))]) or 1.0)
                    moved = max(moved, d)
                    break
                xyz[v] = p
        # converged: no node moved by more than 1% of an edge
        if moved < 0.01:
            break
    # untangling: rounds of compass searches on the nodes of poor quads, until a round mends
    # nothing more (a node whose neighbour moved may now find a better place)
    for _ in range(UNTANGLE_ROUNDS):
        bad = [v for v in order if worst(v) < UNTANGLE_BELOW]
        if not bad:
            break
        before = sum(worst(v) for v in bad)
        for v in bad:
            _compass(xyz, v, edge_nb[v], worst, place, normals[v])
        if sum(worst(v) for v in bad) <= before + 1e-9:
            break


UNTANGLE_ROUNDS = 8
"""At most this many rounds of compass searches (`_smooth`)."""

UNTANGLE_BELOW = 0.35
"""The compass search runs on every node of a quad whose `_shape` is below this (`_smooth`):
not only inverted quads, but poor ones (gmsh's `minSJ` of a quad is its `_shape` on a plane)."""


def _compass(xyz, v, nb, worst, place, n):
    """Move node v to maximize the worst corner of its quads: a compass search in the tangent
    plane, steps from half its mean edge down to 1/256 of it."""
    p = xyz[v]
    # steps from half the mean edge (not the shortest: a node next to a neighbour it nearly
    # touches must be able to leave it)
    h = sum(math.dist(p, xyz[u]) for u in nb) / len(nb) if nb else 0.0
    if h == 0.0:
        return
    # two tangent directions
    a = (1.0, 0.0, 0.0) if abs(n[0]) < 0.9 else (0.0, 1.0, 0.0)
    t1 = (n[1] * a[2] - n[2] * a[1], n[2] * a[0] - n[0] * a[2], n[0] * a[1] - n[1] * a[0])
    l1 = math.sqrt(sum(x * x for x in t1)) or 1.0
    t1 = tuple(x / l1 for x in t1)
    t2 = (n[1] * t1[2] - n[2] * t1[1], n[2] * t1[0] - n[0] * t1[2], n[0] * t1[1] - n[1] * t1[0])
    best = worst(v)
    step = h / 2
    dirs = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)]
    while step > h / 256:
        base = xyz[v]
        improved = False
        for a1, a2 in dirs:
            cand = place(tuple(base[x] + step * (a1 * t1[x] + a2 * t2[x]) for x in range(3)))
            xyz[v] = cand
            q = worst(v)
            if q > best + 1e-12:
                best, improved, base = q, True, cand
                break
            xyz[v] = base
        if not improved:
            step /= 2


def quadify(xyz, quads, triangles, fixed, project=None, walls=(), normals=None):
    """Remove every triangle of a surface mesh (module documentation).

    xyz: (N, 3) floats; quads: (Q, 4) and triangles: (T, 3) node indices, both oriented alike;
    fixed: N booleans (boundary nodes, never moved). `project(point) -> point` puts a moved node
    back on the surface (None: a plane). `walls`: pairs of nodes whose edge no path may cross
    (the edges of curves embedded in the surface). `normals`: (N, 3) the surface's own normal at
    each node (the CAD face's, `surface` gives them), oriented by the elements' majority; None:
    from the elements' own orientation. Returns (xyz, quads, stats): N + new nodes, the quads,
    and a dict with `pairs`, `nodes_added` and `worst` (the worst corner sine of the quads whose
    nodes moved or were added; all corners of a quad positive = convex), `recut` (gmsh's quads
    re-cut with a neighbour, `_recut`) and `polished` (the poor quads smoothed at the end).
    Raises OddTriangles when the number of triangles is odd.
    """
    xyz = np.asarray(xyz, dtype=float).reshape(-1, 3)
    quads = np.asarray(quads, dtype=np.int64).reshape(-1, 4)
    triangles = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    if len(triangles) % 2:
        raise OddTriangles(f"{len(triangles)} triangles, an odd number (the boundary sum is odd)")
    stats = {"triangles": len(triangles), "pairs": 0, "nodes_added": 0, "worst": None, "flips": 0,
             "polished": 0, "recut": 0}
    if len(triangles) == 0 and len(quads) == 0:
        return xyz, quads, stats
    own = _normals(xyz, [quads, triangles])
    if normals is None:
        normals = own
    else:
        normals = _trusted(np.asarray(normals, dtype=float).reshape(-1, 3), own)
    fixed = np.asarray(fixed, dtype=bool)
    got = _quadify(xyz, quads, triangles, normals, fixed, walls, project, True)
    if got[2]["recut"]:
        # a re-cut is judged on the whole result: kept only if the surface's worst quad,
        # smoothed, is better than without it
        other = _quadify(xyz, quads, triangles, normals, fixed, walls, project, False)
        if shapes(other[0], other[1], other[3]).min() >= shapes(got[0], got[1], got[3]).min():
            got = other
    out_xyz, out_quads, got_stats = got[:3]
    stats.update(got_stats)
    return out_xyz, out_quads, stats


def _quadify(xyz, quads, triangles, normals, fixed, walls, project, recut):
    """`quadify` after the normals, with gmsh's stuck quads re-cut first or not (`recut`).
    Returns the coordinates, the quads, the stats and every node's normal."""
    stats = {}
    n0 = len(xyz)
    stats["recut"], sh = 0, None
    if recut:
        xyz, quads, normals, fixed, stats["recut"], sh = _recut(xyz, quads, triangles, normals, fixed, walls)
    if len(triangles) == 0:
        # nothing to pair: only gmsh's own poor quads re-cut and smoothed
        out = xyz.copy()
        stats["polished"], stats["worst"] = _polish(out, quads, normals, fixed, project, sh)
        stats["nodes_added"] = len(out) - n0
        return out, quads, stats, normals
    triangles, stats["flips"] = _untangle(xyz, triangles, normals, walls)
    best, seen = None, set()
    for attempt in range(ATTEMPTS if len(quads) + len(triangles) <= RETRY_SIZE else 1):
        got = _attempt(xyz, quads, triangles, normals, fixed, walls, project, attempt, seen)
        if got is None:
            continue  # the same quads as an earlier attempt
        if best is None or got[3] > best[3]:
            best = got
        if best[3] >= (GOOD if len(triangles) <= FEW else FAIR):
            break
    out_xyz, out_quads, got_stats, _, out_normals = best
    stats.update(got_stats)
    stats["nodes_added"] = len(out_xyz) - n0
    stats["polished"], worst = _polish(out_xyz, out_quads, out_normals, fixed, project)
    if worst is not None and stats["worst"] is not None:
        stats["worst"] = min(stats["worst"], worst)
    return out_xyz, out_quads, stats, out_normals


def _recut(xyz, quads, triangles, normals, fixed, walls):
    """gmsh's own quads with a corner below 0.2 between three fixed nodes, which no smoothing
    can mend (on the plate with 54 bosses, a quad whose four nodes are on the plate's edge and
    a boss's circle: minSJ 0.010), each re-cut with a neighbouring quad when that is better
    (`_Mesh.rotate`: the hexagon of the two split by another diagonal, or into three quads
    around its centre). Only quads change; no boundary or wall edge is crossed. Returns the
    coordinates, quads, normals and fixed flags (a centre node appended, not fixed) and how
    many quads were re-cut, and, when none was, every quad's `_shape` (`shapes`)."""
    sh, sines = shapes(xyz, quads, normals, corners=True)
    f = fixed[quads]
    stuck = f & np.roll(f, 1, axis=1) & np.roll(f, -1, axis=1) & (sines < 0.2)
    candidates = np.nonzero((sh < FAIR) & stuck.any(axis=1))[0].tolist()
    if not candidates:
        return xyz, quads, normals, fixed, 0, sh
    # only the quads around the candidates get a dual graph (a big surface's would cost more
    # than the rest of the removal): a neighbour outside them is a wall for `rotate`
    near = np.isin(quads, np.unique(quads[candidates])).any(axis=1)
    sub = np.nonzero(near)[0]
    nodes = np.unique(quads[sub])
    w = np.asarray(walls, dtype=np.int64).reshape(-1, 2)
    w = w[np.isin(w, nodes).all(axis=1)]
    mesh = _Mesh(xyz, quads[sub], np.zeros((0, 3), np.int64), normals, fixed, w)
    local = {int(e): k for k, e in enumerate(sub.tolist())}
    count = 0
    for e in candidates:
        conn = mesh.elems[local[e]]
        if conn is None or mesh.settled(conn)[0] >= 0.2:
            continue  # replaced by an earlier re-cut, or mended by it
        if mesh.rotate(local[e]):
            count += 1
    if not count:
        return xyz, quads, normals, fixed, 0, sh
    out_xyz, sub_quads = mesh.output(xyz)
    out_quads = np.concatenate([quads[~near], sub_quads])
    extra = len(out_xyz) - len(xyz)
    out_normals = np.concatenate([normals, np.asarray(mesh.normals.extra, dtype=float).reshape(-1, 3)])
    out_fixed = np.concatenate([fixed, np.zeros(extra, dtype=bool)])
    return out_xyz, out_quads, out_normals, out_fixed, count, None


def _polish(xyz, quads, normals, fixed, project, sh=None):
    """The last step of `quadify`: every poor quad of the whole surface (`_shape` below POOR,
    gmsh's own quads far from any triangle included) has its movable nodes and one ring around
    them smoothed like the pairing's changes (`_smooth`), in place in `xyz`. Returns how many
    poor quads there were and the worst corner sine of the quads that hold a moved node (None
    when none moved). `sh`: every quad's `shapes`, if known."""
    poor = quads[(shapes(xyz, quads, normals) if sh is None else sh) < POOR]
    if len(poor) == 0:
        return 0, None
    n0 = len(fixed)
    movable_of = np.concatenate([~np.asarray(fixed, dtype=bool), np.ones(len(xyz) - n0, dtype=bool)])
    near = np.isin(quads, np.unique(poor)).any(axis=1)
    ring = np.unique(quads[near])
    moving = ring[movable_of[ring]]
    if len(moving) == 0:
        return len(poor), None
    holding = quads[np.isin(quads, moving).any(axis=1)].tolist()
    points, nrm = _Points(xyz), _Points(normals)
    _smooth(points, holding, set(moving.tolist()), nrm, project)
    return len(poor), min(quad_quality(points, c, nrm) for c in holding)


class _Points:
    """Rows of an (N, 3) array read as tuples and written back (what `_smooth` expects)."""

    def __init__(self, array):
        self.array = array

    def __getitem__(self, v):
        return tuple(self.array[v].tolist())

    def __setitem__(self, v, p):
        self.array[v] = p


ATTEMPTS = 6
"""A small surface whose quads come out poor (a worst quad below GOOD, `_shape`) is paired again
from other triangles first, up to this many times in all, and the best mesh kept: on a face
with few elements and every node fixed (a plate around a hole whose arcs have one edge each),
which pairs go through which quads decides what smoothing can reach."""

RETRY_SIZE = 2000
"""Only surfaces of at most this many elements are paired more than once."""

GOOD = 0.4
"""A worst quad (`_shape`) at least this good is kept without trying other pairings..."""

FEW = 24
"""... on a surface with at most this many triangles (the bridge's faces have a few: 8 on
component8's, 22 on t13's). On one with more, each pairing and its smoothing costs more and
the next pairing is tried only while the worst quad is below FAIR."""

FAIR = 0.2

POOR = 0.3
"""gmsh's own quads whose `_shape` is below this (wherever they are on the surface, not only
next to a triangle) have their nodes smoothed with the nodes the pairing changed: on gmsh's
tutorial t13 (an STL remeshed) the worst quads of the paved faces were gmsh's, far from any
triangle, at minSJ 0.007, and stayed so when only the changes' ring was smoothed."""


def shapes(xyz, quads, normals, corners=False):
    """`_shape` of every quad (Q x 4 node indices) at once: the worst corner sine signed by the
    normals, or, when every sine is positive and it is lower, the worst corner Jacobian over
    the mean of the four. With `corners`, also every corner's sine (Q x 4)."""
    if len(quads) == 0:
        return (np.zeros(0), np.zeros((0, 4))) if corners else np.zeros(0)
    j, every = _corners(xyz, quads, normals)
    with np.errstate(invalid="ignore", divide="ignore"):
        sines = every.min(axis=1)
        mean = j.mean(axis=1)
        ratio = np.where(mean > 0, j.min(axis=1) / np.where(mean > 0, mean, 1.0), -1.0)
    out = np.where(sines <= 0, sines, np.minimum(sines, ratio))
    return (out, every) if corners else out


def _attempt(xyz, quads, triangles, normals, fixed, walls, project, attempt, seen):
    """One pairing of every triangle and the smoothing after it (`quadify`): attempt 0 starts
    each pairing from the lowest-numbered triangle left, 1 from the highest, the others from
    one picked at random (seeded by the attempt, so runs are reproducible). Returns (xyz, quads,
    stats, the worst `_shape` of the quads near the changes), or None when the pairing made
    the same quads as an earlier attempt (`seen`: the quads of those, before smoothing, a new
    node known by where it was placed)."""
    import random

    pick = random.Random(attempt)
    n0 = len(xyz)
    stats = {"pairs": 0}
    mesh = _Mesh(xyz, quads, triangles, normals, fixed, walls)
    while mesh.triangles:
        if attempt == 0:
            start = min(mesh.triangles)
        elif attempt == 1:
            start = max(mesh.triangles)
        else:
            start = pick.choice(sorted(mesh.triangles))
        path = mesh.path(start)
        if path is None:
            raise ValueError("a triangle is cut off from every other one through quads")
        if len(path) == 2 and mesh.merged(path) is None:
            path = mesh.path(start, avoid=path[1]) or path
        mesh.remove_pair(path)
        stats["pairs"] += 1

    def label(v):
        return v if v < n0 else tuple(round(x, 9) for x in mesh.xyz[v])

    key = frozenset(tuple(sorted((label(v) for v in mesh.elems[e]), key=repr)) for e in mesh.changed)
    if key in seen:
        return None
    seen.add(key)
    extra = len(mesh.xyz) - n0
    touched = {v for e in mesh.changed for v in mesh.elems[e]}
    _, arr = mesh.output(xyz)
    # one ring: every node of a quad that holds a touched node
    near = np.isin(arr, np.fromiter(touched, dtype=np.int64, count=len(touched))).any(axis=1)
    ring = np.unique(arr[near])
    movable = {v for v in ring.tolist() if not mesh.fixed[v]}
    moving = np.fromiter(movable, dtype=np.int64, count=len(movable))
    holding = np.isin(arr, moving).any(axis=1)
    _smooth(mesh.xyz, arr[holding].tolist(), movable, mesh.normals, project)
    near_quads = arr[near | holding].tolist()
    stats["nodes_added"] = extra
    stats["worst"] = min(quad_quality(mesh.xyz, c, mesh.normals) for c in near_quads) if near_quads else None
    shape = min(_shape(mesh.xyz, c, mesh.normals) for c in near_quads) if near_quads else 1.0
    out_xyz, out_quads = mesh.output(xyz)
    out_normals = np.concatenate([normals, np.asarray(mesh.normals.extra, dtype=float).reshape(-1, 3)])
    return out_xyz, out_quads, stats, shape, out_normals


QUAD, TRIANGLE = 3, 2
"""gmsh's element types of 4-node quadrangles and 3-node triangles."""


def _coordinates(tags):
    """Coordinates of the given node tags, from one call for every node of the model."""
    import gmsh

    every, xyz, _ = gmsh.model.mesh.getNodes(returnParametricCoord=False)
    every = np.asarray(every, dtype=np.int64)
    xyz = np.asarray(xyz, dtype=float).reshape(-1, 3)
    order = np.argsort(every)
    return xyz[order[np.searchsorted(every[order], tags)]]


def _any_poor(conn):
    """Whether any quad of these gmsh node tags (flat, 4 per quad) has a `_shape` below POOR,
    measured against the quads' own orientation (a cheap first look: `surface` measures again
    against the CAD face's normals)."""
    tags, index = np.unique(np.asarray(conn, dtype=np.int64), return_inverse=True)
    quads = index.reshape(-1, 4)
    xyz = _coordinates(tags)
    return bool(np.any(shapes(xyz, quads, _normals(xyz, [quads])) < POOR))


def surface(tag):
    """Remove the triangles of gmsh surface `tag`'s mesh in place (the model must be meshed in
    2D). Its quads and triangles are replaced by quads through the gmsh API; the nodes on its
    boundary curves and points are fixed, its interior nodes may move (put back on the CAD
    surface with `getClosestPoint` when it is not a plane). A surface without triangles keeps
    its elements, but its poor quads are smoothed all the same (`_polish`). Returns the stats
    of `quadify`, or None when the surface has no triangles; raises OddTriangles or
    ValueError."""
    import gmsh

    types, elements, nodes = gmsh.model.mesh.getElements(2, tag)
    by_type = {int(t): (np.asarray(e, dtype=np.int64), np.asarray(n, dtype=np.int64)) for t, e, n in zip(types, elements, nodes)}
    if set(by_type) - {QUAD, TRIANGLE}:
        raise ValueError(f"surface {tag} has elements other than 3-node triangles and 4-node quads")
    paired = TRIANGLE in by_type and len(by_type[TRIANGLE][0]) > 0
    if not paired and (QUAD not in by_type or not _any_poor(by_type[QUAD][1])):
        return None
    inner, _, _ = gmsh.model.mesh.getNodes(2, tag, includeBoundary=False, returnParametricCoord=False)
    # every node of the elements (nodes of embedded curves and points too), fixed unless
    # classified on the surface itself
    used = [by_type[t][1] for t in by_type]
    tags = np.unique(np.concatenate(used))
    xyz = np.array([gmsh.model.mesh.getNode(int(t))[0] for t in tags.tolist()], dtype=float).reshape(-1, 3) \
        if len(tags) < 64 else _coordinates(tags)
    fixed = ~np.isin(tags, np.asarray(inner, dtype=np.int64))
    quads = np.searchsorted(tags, by_type[QUAD][1]).reshape(-1, 4) if QUAD in by_type else np.zeros((0, 4), np.int64)
    tris = np.searchsorted(tags, by_type[TRIANGLE][1]).reshape(-1, 3) if paired else np.zeros((0, 3), np.int64)
    # edges of curves (boundary or embedded): never split
    _, lines = gmsh.model.mesh.getElementsByType(1)
    lines = np.asarray(lines, dtype=np.int64).reshape(-1, 2)
    on = np.isin(lines, tags).all(axis=1)
    walls = np.searchsorted(tags, lines[on])
    plane = gmsh.model.getType(2, tag) == "Plane"

    def onto_face(p):
        got, _ = gmsh.model.getClosestPoint(2, tag, list(p))
        return tuple(got)

    project = None if plane else onto_face
    new_xyz, new_quads, stats = quadify(xyz, quads, tris, fixed, project, walls, face_normals(tag, xyz, plane))
    n0 = len(tags)
    moved = np.nonzero(~fixed & np.any(new_xyz[:n0] != xyz, axis=1))[0].tolist()
    first_new = int(gmsh.model.mesh.getMaxNodeTag()) + 1
    new_tags = list(range(first_new, first_new + len(new_xyz) - n0))
    all_tags = np.concatenate([tags, np.asarray(new_tags, dtype=np.int64)])
    # parametric coordinates of every moved or new interior node, where the surface has them
    def on_surface(points):
        flat = [x for p in points for x in p]
        got, uv = gmsh.model.getClosestPoint(2, tag, flat)
        return list(got), list(uv)

    rewrite = paired or stats["recut"] > 0
    if rewrite:
        gmsh.model.mesh.removeElements(2, tag)
    if moved:
        pts, uv = on_surface(new_xyz[moved].tolist())
        for k, i in enumerate(moved):
            gmsh.model.mesh.setNode(int(tags[i]), pts[3 * k: 3 * k + 3], uv[2 * k: 2 * k + 2])
    if not rewrite:
        return None
    if new_tags:
        pts, uv = on_surface(new_xyz[n0:].tolist())
        gmsh.model.mesh.addNodes(2, tag, new_tags, pts, uv)
    first_elem = int(gmsh.model.mesh.getMaxElementTag()) + 1
    conn = all_tags[new_quads].reshape(-1).tolist()
    gmsh.model.mesh.addElementsByType(tag, QUAD, list(range(first_elem, first_elem + len(new_quads))), conn)
    stats["inverted"], stats["worst_face"] = inverted(tag)
    return stats


TRUSTED = 0.7
"""The CAD face's normal at a node is used where it is within about 45 degrees of the normal
of the node's elements (`_trusted`)."""


def _trusted(normals, own):
    """The CAD face's normals (N x 3), turned to agree with the elements' majority (gmsh's
    elements may face the other way than the face), except at a node where the face's normal is
    not defined or far from its elements' own (`own`, `_normals`): a cone's apex, a sphere's
    pole, where `getNormal` gives the normal of one ruling or nothing; there the elements'."""
    normals = np.nan_to_num(normals)
    if np.einsum("ij,ij->", normals, own) < 0:
        normals = -normals
    length = np.linalg.norm(normals, axis=1)
    agree = np.einsum("ij,ij->i", normals, own)
    bad = (np.abs(length - 1) > 1e-6) | (agree < TRUSTED * np.maximum(length, 1e-300))
    return np.where(bad[:, None], own, normals)


def face_normals(tag, xyz, plane=False):
    """The CAD face's unit normal (`getNormal`) at each point of `xyz` (N x 3), at the
    parametric coordinates of its closest point on the face; one normal for a plane."""
    import gmsh

    xyz = np.asarray(xyz, dtype=float).reshape(-1, 3)
    if plane:
        lo, hi = gmsh.model.getParametrizationBounds(2, tag)
        mid = [(a + b) / 2 for a, b in zip(lo, hi)]
        n = np.asarray(gmsh.model.getNormal(tag, mid), dtype=float)
        return np.tile(n, (len(xyz), 1))
    _, uv = gmsh.model.getClosestPoint(2, tag, xyz.reshape(-1).tolist())
    n = np.asarray(gmsh.model.getNormal(tag, list(uv)), dtype=float).reshape(-1, 3)
    length = np.linalg.norm(n, axis=1)
    length[length == 0] = 1.0
    return n / length[:, None]


def corner_sines(xyz, quads, normals):
    """Per quad (Q x 4 node indices), the sine of each corner (Q x 4), signed by the normal at
    the corner's node: all four positive is a convex quad, the right way round."""
    return _corners(xyz, quads, normals)[1]


def _corners(xyz, quads, normals):
    """Per quad and corner (Q x 4): the corner's Jacobian (the cross product of its two edges
    along the node's normal) and its sine (-1 where an edge has no length)."""
    p = xyz[quads]
    nxt, prev = np.roll(p, -1, axis=1) - p, np.roll(p, 1, axis=1) - p
    j = np.einsum("qkx,qkx->qk", np.cross(nxt, prev), normals[quads])
    lengths = np.linalg.norm(nxt, axis=2) * np.linalg.norm(prev, axis=2)
    with np.errstate(invalid="ignore", divide="ignore"):
        sines = np.where(lengths > 0, j / np.where(lengths > 0, lengths, 1.0), -1.0)
    return j, sines


def inverted(tag):
    """Surface `tag`'s quads as gmsh now holds them, measured against the CAD face's own normal
    (oriented by the quads' majority, since gmsh's elements may face the other way): how many
    have a corner whose sine is not positive (inverted, folded or degenerate), and the worst
    corner sine of all."""
    import gmsh

    _, nodes = gmsh.model.mesh.getElementsByType(QUAD, tag)
    conn = np.asarray(nodes, dtype=np.int64).reshape(-1, 4)
    if len(conn) == 0:
        return 0, None
    tags, index = np.unique(conn, return_inverse=True)
    quads = index.reshape(-1, 4)
    xyz = _coordinates(tags)
    normals = face_normals(tag, xyz, gmsh.model.getType(2, tag) == "Plane")
    normals = _trusted(normals, _normals(xyz, [quads]))
    sines = corner_sines(xyz, quads, normals)
    worst = sines.min(axis=1)
    return int(np.count_nonzero(worst <= 0)), float(worst.min())
