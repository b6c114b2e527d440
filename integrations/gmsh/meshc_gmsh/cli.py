"""`meshc-gmsh MODEL [-o out.msh]`: mesh a gmsh model with meshc's corners and intervals.

In: a model gmsh reads (`.geo`, `.step`/`.stp`, `.brep`, `.msh`) and the options below. Out: the
mesh (`-o`, default `MODEL` with `.msh`, written atomically), a short report on stdout, and an
exit code: 0 meshed, 1 meshc found errors in the converted model, 2 usage or I/O error, 3 meshc
found no assignment, 4 meshc's time limit, 5 a mapped surface or a patch of a submapped or
triangle surface did not come out as the grid meshc assigned, or a curve not with its count
(or, with `--dim 3`, a structured block not as hexahedra only), or an unstructured surface
left with triangles or with a quad inverted against its face's normal (`quadify.inverted`).

`run()` is the same as a function returning a `Result`, for tests and scripts.
"""

import argparse
import dataclasses
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field

import gmsh

from . import apply as apply_answer
from . import convert as converter
from . import patches
from . import quadify
from . import quality
from . import report
from . import seams
from . import uv


@dataclass
class Run:
    """One meshing of the model: per surface its mesh, per curve its edge count, per volume
    (in 3D) its elements by type."""

    surfaces: dict = field(default_factory=dict)
    edges: dict = field(default_factory=dict)
    volumes: dict = field(default_factory=dict)
    seconds: float = 0.0
    # unstructured surfaces whose triangles were removed (quadify.py): tag -> its stats, and
    # those where that failed: tag -> why
    quadified: dict = field(default_factory=dict)
    quadify_failed: dict = field(default_factory=dict)

    def mapped(self):
        return [s for s, m in self.surfaces.items() if m.structured]

    def hexahedral(self):
        return [v for v, m in self.volumes.items() if m.hexahedra and not m.others]


@dataclass
class Result:
    exit_code: int
    conversion: object = None
    answer: dict = None
    mapped: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    meshc: Run = None
    automatic: Run = None
    errors: list = field(default_factory=list)
    mesh_text: str = ""
    solve_seconds: float = 0.0
    output: str = ""
    # mapped surfaces whose mesh is not the grid meshc assigned: (tag, expected, got)
    mismatches: list = field(default_factory=list)
    # the model's full cylinders, cones and bands of revolution were split along the iso-line
    # opposite their seam (the default; off with --keep-seams), and what that did (seams.Split)
    split_seams: bool = True
    seams: object = None
    # with --dim 3: the volumes set to be structured blocks (apply.Block), and why each other
    # volume is not (volume tag -> reason)
    blocks: list = field(default_factory=list)
    unstructured: dict = field(default_factory=dict)
    # submapped and triangle surfaces cut into their patches (patches.Patched), and after
    # meshing each one's patches with their meshes: surface tag as read -> [(Patch, SurfaceMesh)]
    patched: list = field(default_factory=list)
    patch_meshes: dict = field(default_factory=dict)
    # patched surfaces whose patches came out inverted, or poor on a curved face: tag -> why
    weak: dict = field(default_factory=dict)
    # patches of curved faces whose interior nodes were moved after meshing (patches.polish):
    # (surface tag as read, patch index, grid, minSJ before, after)
    polished: list = field(default_factory=list)
    # the auto maps given back to meshc for their minSJ on the real face (quality.Outcome)
    real_faces: object = None


MAX_RESOLVES = 8
"""How many times the model is solved again after leaving to gmsh surfaces meshc rejects."""


def solve(meshc, mesh_path, time_limit, avoid=(), schemes=()):
    """meshc's JSON answer (or None), its exit code and the seconds it took; `avoid`: the
    `--avoid-map` values (quality.py), `schemes` the `--avoid-scheme` values (`run`)."""
    command = [meshc, "solve", mesh_path, "--format", "json"]
    for a in avoid:
        command += ["--avoid-map", a]
    for a in schemes:
        command += ["--avoid-scheme", a]
    if time_limit is not None:
        command += ["--time-limit", str(time_limit)]
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True)
    seconds = time.perf_counter() - start
    try:
        return json.loads(done.stdout), done.returncode, seconds
    except ValueError:
        return None, done.returncode, seconds


def surfaces_meshc_rejects(conv, answer):
    """Surfaces whose own statement, or one of whose curves' statements, meshc found an error
    in (a loop without area, a curve meshc cannot take): surface tag -> the message."""
    lines = {}
    for s in conv.surfaces:
        lines[conv.line_of(f"s{s}")] = [s]
    for c in conv.curves:
        users = [s for s in conv.surfaces if re.search(rf"\bc{c}\b", conv.items[s])]
        lines.setdefault(conv.line_of(f"c{c}"), []).extend(users)
    out = {}
    for d in answer.get("diagnostics", []):
        if d["severity"] == "error":
            for s in lines.get(d["primary"]["start"]["line"], []):
                out.setdefault(s, with_tags(conv, d["message"]))
    return out


def lines_of(answer):
    """Every `.mesh` line an error of meshc's answer points at, its primary span or another."""
    return {span["start"]["line"] for d in answer.get("diagnostics", []) if d["severity"] == "error"
            for span in [d["primary"]] + d.get("secondary", []) if "start" in span}


def find_meshc(given):
    for candidate in (given, os.environ.get("MESHC"), shutil.which("meshc")):
        if candidate:
            return candidate
    return None


def open_model(path, split_seams=True):
    """Read the model; with `split_seams` (the default), cut its full cylinders, cones and
    bands of revolution in two along the iso-line opposite their seam (`seams.py`). Returns
    the `seams.Split`: notes on what was split, and why each face left with a seam was not."""
    gmsh.open(path)
    if path.lower().endswith(".msh"):
        # A mesh file has discrete entities: give them a parametrization so they can be
        # remeshed. Their existing 1D mesh is the sizing.
        gmsh.model.mesh.createGeometry()
    if not split_seams:
        return seams.Split()
    return seams.split_seams(lambda: {c for c, n in converter.gmsh_goals().items() if n == 0})


NAME = re.compile(r"`(-?)([pcs])(\d+)`")


def with_tags(conv, text):
    """A meshc message with each entity name followed by its gmsh tag."""

    def named(m):
        what = conv.gmsh_name(m.group(2) + m.group(3))
        return m.group(0) + (f" (gmsh {what})" if what else "")

    return NAME.sub(named, text) if text else text


def diagnostics_text(conv, answer, path):
    lines = []
    for d in answer.get("diagnostics", []):
        if d["severity"] != "error":
            continue
        start = d["primary"]["start"]
        label = d["primary"].get("message")
        lines.append(f"error[{d['code']}]: {with_tags(conv, d['message'])}")
        lines.append(f"  at {path}:{start['line']}:{start['column']}" + (f": {with_tags(conv, label)}" if label else ""))
        for s in d.get("secondary", []):
            if s.get("message"):
                lines.append(f"  also: {with_tags(conv, s['message'])}")
        for n in d.get("notes", []):
            lines.append(f"  note: {with_tags(conv, n)}")
        if d.get("help"):
            lines.append(f"  help: {with_tags(conv, d['help'])}")
    return lines


def mesh_and_measure(surfaces, curves, dim, all_quads=(), meshed_2d=False, after_2d=None):
    """Mesh; `surfaces` maps each surface's tag as read to its tag now, `curves` each curve's
    name to its gmsh curves now (pieces after a split). Results are keyed as read. The surfaces
    in `all_quads` (tags as read) are meshed in 2D first and their triangles removed
    (`quadify.py`) before any 3D mesh; with `meshed_2d` their 2D mesh is there already.
    `after_2d()`, if given, runs on the 2D mesh before any 3D mesh (`patches.polish`)."""
    start = time.perf_counter()
    run = Run()
    if all_quads or after_2d is not None:
        if not meshed_2d:
            gmsh.model.mesh.generate(2)
        if after_2d is not None:
            after_2d()
        for s in all_quads:
            try:
                stats = quadify.surface(surfaces[s])
            except ValueError as e:
                run.quadify_failed[s] = str(e)
                continue
            if stats is not None:
                run.quadified[s] = stats
        if dim == 3:
            gmsh.model.mesh.generate(3)
    else:
        gmsh.model.mesh.generate(dim)
    run.seconds = time.perf_counter() - start
    for s, now in surfaces.items():
        run.surfaces[s] = report.surface_mesh(now)
    for name, tags in curves.items():
        run.edges[name] = sum(report.curve_edges(t) for t in tags)
    if dim == 3:
        for _, v in gmsh.model.getEntities(3):
            run.volumes[v] = report.volume_mesh(v)
    return run


def block_mismatches(blocks, run):
    """Each volume set to be a structured block whose mesh is not its i x j x k hexahedra and
    nothing else: (`volume V`, expected, got), counted from gmsh's mesh per element type."""
    out = []
    for b in blocks:
        got = run.volumes.get(b.volume)
        i, j, k = b.counts
        if got is None or got.others or got.hexahedra != i * j * k:
            what = f"{got.hexahedra} hexahedra, {got.others_text()}" if got else "no elements"
            out.append((f"volume {b.volume}", f"{i} x {j} x {k} = {i * j * k} hexahedra only", what))
    return out


def write_atomically(path):
    """gmsh writes the mesh to a temporary file beside `path`, which then replaces `path`.
    A symbolic link is written through (the link stays); a path that is not a regular file
    (`/dev/null`, a named pipe) gets the bytes copied in, since a rename would put a regular
    file where the device was."""
    target = os.path.realpath(path)
    special = os.path.exists(target) and not os.path.isfile(target) and not os.path.isdir(target)
    # gmsh picks the format from the extension: `path`'s, or .msh for a device without one.
    stem, ext = os.path.splitext(os.path.basename(path))
    if special and not ext:
        ext = ".msh"
    directory = tempfile.gettempdir() if special else os.path.dirname(target)
    fd, tmp = tempfile.mkstemp(prefix=f".{stem}.", suffix=ext, dir=directory)
    os.close(fd)
    try:
        gmsh.write(tmp)
        if special:
            with open(tmp, "rb") as src, open(target, "wb") as dst:
                shutil.copyfileobj(src, dst)
        else:
            os.replace(tmp, target)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def run(model, output=None, size=None, keep=False, compare=False, meshc=None, scheme="auto",
        write_mesh=None, dim=2, time_limit=None, split_seams=True):
    """Convert, solve, apply, mesh; see the module documentation."""
    meshc = find_meshc(meshc)
    if meshc is None:
        return Result(2, errors=["meshc not found: pass --meshc PATH, set MESHC, or put meshc on PATH"],
                      split_seams=split_seams)
    if not os.path.exists(model):
        return Result(2, errors=[f"cannot read {model}: no such file"], split_seams=split_seams)
    output = output or os.path.splitext(model)[0] + ".msh"
    gmsh.initialize(["meshc-gmsh"], readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        uncut, cuts, given_back = {}, Cuts(), GivenBack()
        result = _run(model, output, size, keep, compare, meshc, scheme, write_mesh, dim, time_limit,
                      split_seams, uncut, MAX_ROUNDS > 1, cuts, given_back)
        for round in range(1, MAX_ROUNDS):
            if cuts.before is None:
                break
            if given_back.limit is None:
                given_back.limit = max(GIVE_BACK_LEAST, GIVE_BACK_FACTOR * result.solve_seconds)
            if scheme == "auto" and given_back.add(result, uncut):
                # An `auto` triangle or submap that could not be cut into its patches, or whose
                # patches came out inverted or poor: meshc gives that scheme up
                # (`--avoid-scheme`) and chooses again, so the face comes out as the scheme
                # meshc's answer names (a three-vertex face: pave). The counts may move with
                # it, so the whole model is solved, cut and meshed again.
                gmsh.clear()
                again_uncut, again_cuts = {}, Cuts()
                again = _run(model, output, size, keep, compare, meshc, scheme, write_mesh, dim, time_limit,
                             split_seams, again_uncut, round < MAX_ROUNDS - 1, again_cuts, given_back)
                if again is not None and again.exit_code == 0:
                    result, uncut, cuts = again, again_uncut, again_cuts
                    result.notes[:0] = given_back.notes
                    continue
                # meshc did not settle the model within the limit with them given back (or the
                # round failed): they are meshed unstructured with meshc's first counts, as with
                # an explicit scheme
                result.notes.extend(given_back.undo(again))
            if not result.weak:
                break
            # A patch came out inverted, or poor on a curved face, and meshc cannot be asked for
            # another scheme (an explicit scheme): mesh its surface unstructured instead, with
            # the reason in the notes (and, in `uncut` already, every surface whose cuts failed
            # this time, so they are not tried again). meshc's answer and the real faces'
            # outcome do not depend on the cuts: only the cutting and the meshing are done
            # again, on the model read again.
            uncut.update(result.weak)
            result = _cut(cuts, uncut, round < MAX_ROUNDS - 1)
        return result
    finally:
        gmsh.finalize()


MAX_ROUNDS = 4
"""How many times `run` meshes the model at most, each time with the schemes of the surfaces
whose patches came out weak the time before given back to meshc, or without their cuts."""


GIVE_BACK_LEAST = 3.0
"""Seconds meshc's solve with triangles or submaps given back may take at least, when no
`--time-limit` was given (`run`)."""

GIVE_BACK_FACTOR = 3.0
"""... and at most this many times the first solve, if longer: a model whose solve with them
given back does not settle by then keeps its first answer, those faces meshed unstructured
(on t20.geo giving twelve triangles back made meshc's solve 0.7 s -> 88 s: its curves on three
faces leave it to the general MILP path, whose queries grow with every paved face)."""


@dataclass
class GivenBack:
    """The `auto` triangles and submaps `run` gave back to meshc (`meshc solve --avoid-scheme`):
    the values, and the faces pinned from (u, v) written as `auto` again for it (`uv.py`)."""

    schemes: list = field(default_factory=list)
    unpinned: set = field(default_factory=set)
    # what was given back and why, for the notes of every round after
    notes: list = field(default_factory=list)
    # seconds a solve with them given back may take (None: not yet set; `run`)
    limit: float = None
    # the values of the last `add`, and those given back that did not settle (not tried again)
    last: list = field(default_factory=list)
    refused: set = field(default_factory=set)

    def undo(self, failed=None):
        """The last `add` taken back: its solve did not settle within `limit`, or its round
        ended with `failed` (a Result with an exit code): the notes."""
        notes = []
        why = (f"did not settle the model within {self.limit:.1f} s" if failed is None else
               f"ended with exit {failed.exit_code} ({'; '.join((failed.errors or [])[:1]) or 'see its notes'})")
        for value, note, pinned in self.last:
            self.schemes.remove(value)
            self.notes.remove(note)
            if pinned is not None:
                self.unpinned.discard(pinned)
            self.refused.add(value)
            surface, chosen = value[1:].split("=")
            notes.append(f"surface {surface}: giving its {chosen} back to meshc (`--avoid-scheme {value}`) {why}; "
                         f"meshed unstructured with meshc's first counts")
        self.last = []
        return notes

    def add(self, result, uncut):
        """Give back the scheme of every surface of `result` meshc made a triangle or a submap
        (`auto`, pinned from (u, v) or not) whose patches came out weak, or that could not be
        cut (`uncut`: surface -> why): whether there was any."""
        conv = result.conversion
        schemes = {s.get("name"): s.get("scheme") for s in (result.answer or {}).get("surfaces", [])}
        self.last = []
        for s, why in sorted({**uncut, **(result.weak or {})}.items()):
            chosen = schemes.get(f"s{s}")
            value = f"s{s}={chosen}"
            if chosen not in ("triangle", "submap") or value in self.schemes or value in self.refused:
                continue
            self.schemes.append(value)
            pinned = conv is not None and s in conv.forced
            if pinned:
                self.unpinned.add(s)
            note = (f"surface {s}: {chosen} given back to meshc (`meshc solve --avoid-scheme {value}`"
                    f"{', its corners pinned from (u, v) dropped' if pinned else ''}), which chose "
                    f"again: {why}")
            self.notes.append(note)
            self.last.append((value, note, s if pinned else None))
        return bool(self.last)


@dataclass
class Cuts:
    """What `_run` hands the rounds after the first (`run`): the result as it stood before the
    patches were cut, the conversion with its entities and pieces then, what the cut and the
    mesh need, and every surface's placed cuts (`patches.split`'s `placed`)."""

    before: Result = None
    conv: object = None
    entities: dict = None
    pieces: dict = None
    finish: tuple = ()
    reopen: object = None
    placed: dict = field(default_factory=dict)


def weak_patches(result):
    """The patched surfaces with a patch whose mesh has an inverted or degenerate element
    (gmsh's minSJ <= 0), or, on a curved face (whose cuts the bridge laid out, not meshc), a
    minSJ below `quality.MIN_SJ`, the bar maps are held to on the real face: surface tag as
    read -> why."""
    return weak_of(result.patched, result.patch_meshes)


def weak_of(patched, patch_meshes):
    """`weak_patches` of the patched surfaces and their patches' meshes."""
    bad = {}
    by_surface = {p.surface: p for p in patched}
    for s, rows in (patch_meshes or {}).items():
        for k, (p, m) in enumerate(rows):
            if m.min_sj is None:
                continue
            if m.min_sj <= 0:
                bad[s] = (f"its patch {k} ({p.grid[0]} x {p.grid[1]}) meshed with minSJ {m.min_sj:.3f} "
                          "(inverted elements)")
                break
            if by_surface[s].curved and m.min_sj < quality.MIN_SJ:
                bad[s] = (f"its patch {k} ({p.grid[0]} x {p.grid[1]}) meshed with minSJ {m.min_sj:.3f} "
                          f"on the curved face, below {quality.MIN_SJ}")
                break
    return bad


def _run(model, output, size, keep, compare, meshc, scheme, write_mesh, dim, time_limit, split_seams,
         uncut=None, may_retry=False, cuts=None, given_back=None):
    try:
        split = open_model(model, split_seams)
    except Exception as e:  # gmsh raises a bare Exception with its own message
        return Result(2, errors=[f"gmsh cannot read {model}: {e}"], split_seams=split_seams)
    if not gmsh.model.getEntities():
        # A post-processing file (views only, like gmsh's tutorial t9): gmsh cannot even write
        # it back, so say what it is instead of failing on the way.
        return Result(2, errors=[f"{model} holds no geometry (no points, curves, surfaces or volumes): nothing to mesh"],
                      split_seams=split_seams)
    result = Result(0, output=output, split_seams=split_seams, seams=split)
    result.notes.extend(split.notes)
    schemes = tuple(given_back.schemes) if given_back else ()
    # With schemes given back and no --time-limit of the user's, meshc's solve has
    # `given_back.limit`; an answer cut short by it is not taken (`run`).
    limited = given_back.limit if schemes and time_limit is None else time_limit

    def unsettled(answer):
        return limited is not time_limit and answer is not None and answer.get("status") == "time_limit"
    with tempfile.TemporaryDirectory(prefix="meshc-gmsh.") as scratch:
        script = ""
        if model.lower().endswith(".geo"):
            with open(model, errors="replace") as f:
                script = f.read()
        conv = converter.convert(scratch, size=size, keep=keep, scheme=scheme, script=script)
        result.conversion = conv
        for s, why in conv.skipped.items():
            # A seamed face left to gmsh: why the split did not cut it, or that it was not asked.
            if not split_seams and "is its seam" in why:
                conv.skipped[s] = f"{why} (kept whole: --keep-seams)"
            elif s in split.kept:
                conv.skipped[s] = f"{why}; not split: {split.kept[s]}"
        if scheme == "auto":
            # A seam's half that is a patch in (u, v) is mapped as gmsh meshes it; meshc's own
            # judgement, on a planar projection of the face, would not map it.
            result.notes.extend(uv.force_halves(conv, split))
            for s in (given_back.unpinned if given_back else ()):
                conv.forced.pop(s, None)  # its scheme is given back to meshc's `auto` (`run`)
            conv.text = conv.render()
        result.mesh_text = conv.text
        mesh_path = write_mesh or os.path.join(scratch, "model.mesh")
        if not conv.surfaces:
            # Nothing for meshc: gmsh meshes the model as it stands, and the report says why.
            result.notes.append("no surface could be converted: gmsh meshed the model as it stands")
            result.answer = {"curves": [], "surfaces": []}
            return finish(result, conv, model, output, compare, dim)
        for _ in range(MAX_RESOLVES + 1):
            conv.text = conv.render()
            result.mesh_text = conv.text
            with open(mesh_path, "w") as f:
                f.write(conv.text)
            answer, code, seconds = solve(meshc, mesh_path, limited, (), schemes)
            result.solve_seconds += seconds
            if unsettled(answer):
                return None  # `run` keeps the answer before the schemes were given back
            if answer is None:
                result.errors.append(f"meshc failed (exit {code})")
                result.exit_code = 2
                return result
            result.answer = answer
            if answer.get("status") in ("solved", "time_limit") and "surfaces" in answer:
                break
            if answer.get("status") == "time_limit":
                # The time limit ran out before any assignment (E0502): meshc's message and
                # exit code (4), nothing meshed or written.
                result.errors.extend(diagnostics_text(conv, answer, mesh_path if write_mesh else "model.mesh"))
                if not result.errors:
                    result.errors.append("meshc's time limit ran out before any interval assignment was found")
                result.exit_code = code or 4
                return result
            dropped = surfaces_meshc_rejects(conv, answer) if answer.get("status") == "error" else {}
            # Corners pinned from (u, v) that meshc cannot take, alone or with the rest of the
            # model: the face is meshc's `auto` again, rather than the model failing.
            pinned = sorted(s for s in dropped if s in conv.forced)
            if answer.get("status") == "infeasible" and conv.forced:
                # The pinned faces the explanation points at (their statements' lines), else all.
                pinned = sorted(s for s in conv.forced if conv.line_of(f"s{s}") in lines_of(answer)) or \
                    sorted(conv.forced)
            if pinned:
                if answer.get("status") == "infeasible":
                    first = next((d for d in answer.get("diagnostics", []) if d["severity"] == "error"), None)
                    why = "no interval assignment" + (f" (meshc: {with_tags(conv, first['message'])})" if first else "")
                else:
                    why = "; ".join(dropped[s] for s in pinned)
                what = f"surface {pinned[0]}" if len(pinned) == 1 else f"surfaces {', '.join(map(str, pinned))}"
                result.notes.append(f"{what}: the corners pinned from {'its' if len(pinned) == 1 else 'their'} (u, v) "
                                    f"parametrization gave {why}: meshc's `auto` chooses again")
                for s in pinned:
                    del conv.forced[s]
                continue
            if not dropped:
                result.errors.extend(diagnostics_text(conv, answer, mesh_path if write_mesh else "model.mesh"))
                result.exit_code = code or 1
                return result
            for s, why in dropped.items():
                conv.drop([s], f"meshc: {why}")
            if not conv.surfaces:
                result.notes.append("no surface could be converted: gmsh meshed the model as it stands")
                result.answer = answer = {"curves": [], "surfaces": []}
                break
        else:
            result.errors.extend(diagnostics_text(conv, answer, "model.mesh"))
            result.exit_code = 1
            return result
    def reopen():
        gmsh.clear()
        open_model(model, split_seams)

    # The real faces are measured on the model as read, with meshc's maps: any map given back
    # changes the answer, so the patches are cut afterwards, for the answer that stays.
    result.mapped, notes = apply_answer.apply(conv, answer)

    def solve_again(avoid):
        with tempfile.TemporaryDirectory(prefix="meshc-gmsh.") as scratch:
            path = write_mesh or os.path.join(scratch, "model.mesh")
            with open(path, "w") as f:
                f.write(conv.text)
            again, code, seconds = solve(meshc, path, limited, avoid, schemes)
        result.solve_seconds += seconds
        if unsettled(again):
            return None, f"meshc did not settle within {limited:.1f} s"
        if again is None or again.get("status") not in ("solved", "time_limit") or "surfaces" not in again:
            why = "; ".join(diagnostics_text(conv, again or {}, "model.mesh")[:1]) or f"meshc exit {code}"
            return None, why
        return again, None

    def reapply(again):
        nonlocal notes
        mapped, notes = apply_answer.apply(conv, again)
        return mapped

    outcome = quality.real_faces(conv, answer, result.mapped, solve_again, reapply)
    result.real_faces, result.answer, result.mapped = outcome, outcome.answer, outcome.mapped
    result.notes.extend(outcome.notes)
    if patches.wanted(conv, result.answer)[0] and not conv.pieces:
        # Cut on the model read again (without the maps' constraints), then applied again.
        cuts = cuts if cuts is not None else Cuts()
        cuts.before = result
        cuts.conv, cuts.entities = conv, dict(conv.entities)
        cuts.pieces = {name: list(p) for name, p in conv.pieces.items()}
        cuts.finish, cuts.reopen = (model, output, compare, dim), reopen
        return _cut(cuts, uncut, may_retry)
    # Nothing to cut, or the curves were split already: the notes say why (no change).
    result.notes.extend(patches.split(conv, result.answer, reopen, uncut)[1])
    result.notes.extend(notes)
    return _constrain_and_finish(result, conv, model, output, compare, dim, may_retry)


def _cut(cuts, uncut, may_retry):
    """Cut the patches (`patches.split`) without the surfaces in `uncut`, apply meshc's answer
    again and mesh: on a copy of the result as it was before the cut, the conversion as it was
    then, the model read again (the first time too: the cuts are made without the maps'
    constraints)."""
    before, conv = cuts.before, cuts.conv
    result = dataclasses.replace(before, notes=list(before.notes), errors=list(before.errors),
                                 mismatches=list(before.mismatches))
    conv.entities.clear()
    conv.entities.update(cuts.entities)
    conv.pieces.clear()
    conv.pieces.update({name: list(p) for name, p in cuts.pieces.items()})
    cuts.reopen()
    result.patched, cut_notes = patches.split(conv, result.answer, cuts.reopen, uncut, cuts.placed)
    result.notes.extend(cut_notes)
    result.mapped, notes = apply_answer.apply(conv, result.answer)
    result.notes.extend(notes)
    return _constrain_and_finish(result, conv, *cuts.finish, may_retry)


def _constrain_and_finish(result, conv, model, output, compare, dim, may_retry):
    patches.constrain(result.patched)
    if gmsh.option.getNumber("Mesh.SubdivisionAlgorithm") != 0:
        gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 0)
        result.notes.append("Mesh.SubdivisionAlgorithm set to 0: subdividing would change every count")
    return finish(result, conv, model, output, compare, dim, may_retry)


def finish(result, conv, model, output, compare, dim, may_retry=False):
    """With `dim` 3 make every mapped six-sided block a transfinite volume; mesh the model as
    constrained, check the mapped grids, the blocks' hexahedra and the curve counts, write the
    mesh, and with `compare` mesh it again with gmsh's setTransfiniteAutomatic."""
    answer = result.answer
    if dim == 3:
        result.blocks, result.unstructured = apply_answer.structure_volumes(conv, answer, result.mapped)
    gmsh.model.mesh.clearHomologyRequests()
    now = {s: conv.entities[f"s{s}"][1] for s in conv.surfaces}
    # Every converted surface that is not a transfinite grid is meshed unstructured; meshc gave
    # it an even boundary sum, so its triangles pair up and are removed.
    structured = {m.surface for m in result.mapped} | {p.surface for p in result.patched}
    unstructured = [s for s in conv.surfaces if s not in structured]
    meshed = False
    if may_retry and dim == 2 and result.patched and unstructured:
        # The patches are looked at in the 2D mesh first: when one is weak the model is meshed
        # again without its cuts (`run`), and the unstructured surfaces' triangles (most of the
        # meshing time) are not removed for nothing. (In 3D the volumes are meshed after the
        # triangles' removal, which could fail first: that stays as it was.)
        try:
            gmsh.model.mesh.generate(2)
            meshed = True
        except Exception:  # gmsh raises a bare Exception: meshed again below, which says why
            gmsh.model.mesh.clear()
        if meshed:
            # the curved faces' patches below 0.3 have their interior nodes moved first
            result.polished = patches.polish(result.patched)
            rows, _ = patches.check(result.patched, Run(), report.surface_mesh, report.curve_edges)
            weak = weak_of(result.patched, rows)
            if weak:
                result.patch_meshes, result.weak = rows, weak
                return result  # no file, no comparison: `run` meshes the model again

    def polish():
        # the curved faces' weak patches mended in the 2D mesh (in the 2D pass above already)
        result.polished = patches.polish(result.patched)

    try:
        result.meshc = mesh_and_measure(now, conv.curve_parts(), dim, unstructured, meshed,
                                        polish if result.patched and not meshed else None)
    except Exception as e:  # gmsh raises a bare Exception with its own message
        result.errors.append(f"gmsh could not mesh the model: {e}")
        result.exit_code = 2
        return result
    for s, k, grid, before, after in result.polished:
        result.notes.append(f"surface {s}: patch {k} ({grid[0]} x {grid[1]}) meshed with minSJ {before:.3f} on the "
                            f"curved face: its interior nodes moved, now {after:.3f}")
    result.mismatches.extend(block_mismatches(result.blocks, result.meshc))
    result.patch_meshes, wrong = patches.check(result.patched, result.meshc, report.surface_mesh, report.curve_edges)
    result.mismatches.extend(wrong)
    for s, why in sorted(result.meshc.quadify_failed.items()):
        result.notes.append(f"surface {s}: its triangles could not be removed: {why}")
    for s, stats in sorted(result.meshc.quadified.items()):
        flips = stats.get("flips", 0)
        folded = f", {flips} folded triangles of gmsh's re-cut first" if flips else ""
        # the worst corner of the face's quads against the CAD face's own normal
        worst = stats.get("worst_face")
        if worst is None:
            worst = stats["worst"]
        recut = stats.get("recut", 0)
        if not stats["triangles"]:
            result.notes.append(
                f"surface {s}: {recut} of gmsh's quads with a corner no node can move (its three nodes on "
                f"curves) re-cut with a neighbouring quad (worst corner sine {worst:.2f})"
            )
            continue
        recut_text = f", {recut} of gmsh's quads re-cut" if recut else ""
        result.notes.append(
            f"surface {s}: {stats['triangles']} triangles left by gmsh's recombination removed "
            f"({stats['pairs']} pairings, {stats['nodes_added']} nodes added{folded}{recut_text}, "
            f"worst corner sine {worst:.2f})"
        )
    for s in unstructured:
        got = result.meshc.surfaces[s]
        if got.others:
            # every scheme meshc assigns is quads only: a face whose triangles could not be
            # removed is named too (the note above says why), not passed as meshed
            failed = result.meshc.quadify_failed.get(s)
            why = f" (its triangles could not be removed: {failed})" if failed else ""
            result.mismatches.append((f"surface {s}", "all quads",
                                      f"{got.quads} quads and {got.others} other elements{why}"))
        # all quads is only kept if none is inverted or degenerate: measured against the CAD
        # face's own normal (quadify.inverted), and by gmsh's minSJ
        stats = result.meshc.quadified.get(s)
        if stats is None:
            continue
        bad = stats.get("inverted", 0)
        if bad or (got.min_sj is not None and got.min_sj <= 0):
            result.mismatches.append((
                f"surface {s}",
                "all quads, none inverted",
                f"{bad} quads inverted against the face's normal after the triangles' removal "
                f"(worst corner sine {stats['worst_face']:.2f}, minSJ {got.min_sj:.3f})",
            ))
    for m in result.mapped:
        got = result.meshc.surfaces[m.surface]
        if not got.structured or got.grid != tuple(sorted(m.grid)):
            result.mismatches.append((f"surface {m.surface}", m.grid, got.grid))
    for c in answer["curves"]:
        got = result.meshc.edges.get(c["name"])
        if got != c["intervals"]:
            result.mismatches.append((f"curve {c['name'][1:]}", c["intervals"], got))
    result.weak = weak_patches(result)
    if result.weak and may_retry:
        return result  # `run` meshes the model again without these cuts: no file, no comparison
    try:
        write_atomically(output)
    except Exception as e:
        result.errors.append(f"cannot write {output}: {e}")
        result.exit_code = 2
        return result
    if compare:
        gmsh.clear()
        # The same model meshc saw: split again the same way (the split is deterministic).
        open_model(model, result.split_seams)
        gmsh.model.mesh.clearHomologyRequests()
        gmsh.model.mesh.setTransfiniteAutomatic(recombine=True)
        # The model as read again: every curve under its own tag.
        try:
            result.automatic = mesh_and_measure(
                {s: s for s in conv.surfaces}, {f"c{c}": [c] for c in conv.curves}, dim
            )
        except Exception as e:  # gmsh raises a bare Exception with its own message
            result.notes.append(f"--compare: gmsh's setTransfiniteAutomatic could not mesh the model: {e}")
    if result.mismatches:
        result.exit_code = 5
    return result


def volume_summary(result):
    """`, 3 volumes (2 structured blocks)` with --dim 3, else nothing."""
    volumes = result.meshc.volumes if result.meshc else {}
    if not volumes:
        return ""
    return f", {len(volumes)} volumes ({len(result.blocks)} structured blocks)"


def deviation(run, goals):
    rows = report.furthest(run.edges, goals, count=1)
    return rows[0][3] if rows else 0.0


def text_report(result):
    conv, out = result.conversion, []
    if result.errors:
        return "\n".join(result.errors)
    m = result.meshc
    schemes = {}
    for s in result.answer["surfaces"]:
        schemes[int(s["name"][1:])] = s["scheme"]
    out.append(
        f"meshed {len(conv.surfaces)} surfaces ({len(result.mapped)} mapped, {len(m.mapped())} structured grids), "
        f"{len(conv.curves)} curves{volume_summary(result)}; meshc solve {result.solve_seconds:.2f} s, gmsh mesh {m.seconds:.2f} s"
    )
    out.append(f"wrote {result.output}")
    for s, why in sorted(conv.skipped.items()):
        out.append(f"gmsh surface {s} left to gmsh: {why}")
    out.extend(result.notes)
    if result.real_faces is not None:
        out.extend(quality.change_lines(result.real_faces.changes, m.surfaces))
        out.extend(quality.also_lines(result.real_faces.also))
        for s, (sj, why) in sorted(result.real_faces.kept.items()):
            out.append(f"surface {s}: mapped with minSJ {sj:.3f} < {quality.MIN_SJ} on the real face, kept: {why}")
    for b in result.blocks:
        out.append(f"volume {b.volume}: a structured block of {b.counts[0]} x {b.counts[1]} x {b.counts[2]} "
                   "hexahedra (six mapped faces, eight corners)")
    for v, why in sorted(result.unstructured.items()):
        out.append(f"volume {v} not structured, meshed by gmsh's 3D mesher: {why}")
    for tag, expected, got in result.mismatches:
        out.append(f"MISMATCH {tag}: meshc assigned {expected}, gmsh meshed {got}")
    out.append("")
    out.append("surface  scheme    grid       quads  other  minSJ")
    for s in conv.surfaces:
        sm = m.surfaces[s]
        grid = f"{sm.grid[0]} x {sm.grid[1]}" if sm.grid else "-"
        out.append(f"{s:<8} {schemes.get(s, '?'):<9} {grid:<10} {sm.quads:<6} {sm.others:<6} {sm.min_sj:.3f}")
    for s, rows in sorted(result.patch_meshes.items()):
        out.append("")
        out.append(f"surface {s}: {schemes.get(s, '?')} in {len(rows)} patch{'' if len(rows) == 1 else 'es'}")
        out.append("patch  face   assigned  grid       quads  other  minSJ")
        for k, (p, pm) in enumerate(rows):
            grid = f"{pm.grid[0]} x {pm.grid[1]}" if pm.grid else "-"
            assigned = f"{p.grid[0]} x {p.grid[1]}"
            out.append(f"{k:<6} {p.face:<6} {assigned:<9} {grid:<10} {pm.quads:<6} {pm.others:<6} {pm.min_sj:.3f}")
    if m.volumes:
        blocks = {b.volume: b.counts for b in result.blocks}
        out.append("")
        out.append("volume   block          hexahedra  other  minSJ")
        for v, vm in sorted(m.volumes.items()):
            block = " x ".join(map(str, blocks[v])) if v in blocks else "-"
            out.append(f"{v:<8} {block:<14} {vm.hexahedra:<10} {vm.other_count():<6} {vm.min_sj:.3f}")
    if conv.goals:
        out.append("")
        out.append("furthest from gmsh's 1D sizing")
        out.append("curve  goal  edges  relative deviation")
        for c, g, e, d in report.furthest(m.edges, conv.goals):
            out.append(f"{c[1:]:<6} {g:<5} {e:<6} {d:.3f}")
    a = result.automatic
    if a is not None:
        def worst(run):
            values = [run.surfaces[s].min_sj for s in conv.surfaces]
            return min(values) if values else float("nan")

        out.append("")
        out.append("                          meshc   gmsh setTransfiniteAutomatic")
        out.append(f"mapped surfaces           {len(m.mapped()):<7} {len(a.mapped())}")
        out.append(f"minimum scaled Jacobian   {worst(m):<7.3f} {worst(a):.3f}")
        if m.volumes:
            out.append(f"hexahedral volumes        {len(m.hexahedral()):<7} {len(a.hexahedral())}")
        if conv.goals:
            out.append(f"largest deviation (1D)    {deviation(m, conv.goals):<7.3f} {deviation(a, conv.goals):.3f}")
    return "\n".join(out)


def finite(x):
    """A float for JSON: NaN (no elements) as null."""
    return None if x is None or x != x else round(float(x), 6)


def json_report(result, model):
    """The `--report FILE` document (docs/gmsh.md): per face its scheme, grid, element counts
    and minSJ, per curve its goal, meshc's count and gmsh's edges, faces left to gmsh and why."""
    conv, m, a = result.conversion, result.meshc, result.automatic
    doc = {
        "version": 1,
        "model": model,
        "exit_code": result.exit_code,
        "status": (result.answer or {}).get("status"),
        "errors": result.errors,
        "notes": result.notes,
        "split_seams": result.split_seams,
        "seams": {
            "split": result.seams.faces if result.seams else [],
            "not_split": [{"surface": s, "reason": why}
                          for s, why in sorted(result.seams.kept.items() if result.seams else [])],
        },
        "surfaces": [],
        "left_to_gmsh": [],
        "curves": [],
        "mismatches": [{"entity": t, "meshc": e, "gmsh": g} for t, e, g in result.mismatches],
        "volumes": [],
    }
    if conv is not None:
        doc["left_to_gmsh"] = [{"surface": s, "reason": why} for s, why in sorted(conv.skipped.items())]
    if conv is None or m is None:
        return doc
    answered = {int(s["name"][1:]): s for s in result.answer.get("surfaces", [])}
    mapped = {x.surface: x for x in result.mapped}
    for s in conv.surfaces:
        sm, ans = m.surfaces[s], answered.get(s, {})
        doc["surfaces"].append({
            "surface": s,
            "scheme": ans.get("scheme"),
            "auto": ans.get("auto"),
            "pinned": [f"p{p}" for p in conv.forced[s]] if s in conv.forced else None,
            "mapped": s in mapped,
            "grid": list(sm.grid) if sm.grid else None,
            "assigned_grid": sorted(mapped[s].grid) if s in mapped else None,
            "structured": sm.structured,
            "quads": sm.quads,
            "other": sm.others,
            "nodes": sm.nodes,
            "min_sj": finite(sm.min_sj),
        })
        if s in result.patch_meshes:
            doc["surfaces"][-1]["patches"] = [{
                "face": p.face,
                "assigned_grid": list(p.grid),
                "grid": list(pm.grid) if pm.grid else None,
                "structured": pm.structured,
                "quads": pm.quads,
                "other": pm.others,
                "min_sj": finite(pm.min_sj),
            } for p, pm in result.patch_meshes[s]]
    counts = {c["name"]: c for c in result.answer.get("curves", [])}
    for c in conv.curves:
        name = f"c{c}"
        doc["curves"].append({
            "curve": c,
            "goal": conv.goals.get(name),
            "intervals": counts.get(name, {}).get("intervals"),
            "edges": m.edges.get(name),
        })
    blocks = {b.volume: b for b in result.blocks}
    for v, vm in sorted(m.volumes.items()):
        b = blocks.get(v)
        doc["volumes"].append({
            "volume": v,
            "structured": b is not None,
            "block": list(b.counts) if b else None,
            "corners": b.corners if b else None,
            "reason": result.unstructured.get(v),
            "hexahedra": vm.hexahedra,
            "other": dict(sorted(vm.others.items())),
            "min_sj": finite(vm.min_sj),
        })
    if result.real_faces is not None:
        doc["real_faces"] = quality.report_json(result.real_faces, m.surfaces)
    doc["seconds"] = {"solve": round(result.solve_seconds, 3), "mesh": round(m.seconds, 3)}
    if a is not None:
        worst = lambda run: finite(min((run.surfaces[s].min_sj for s in conv.surfaces), default=None))
        doc["compare"] = {
            "structured": {"meshc": len(m.mapped()), "automatic": len(a.mapped())},
            "min_sj": {"meshc": worst(m), "automatic": worst(a)},
        }
        if m.volumes:
            doc["compare"]["hexahedral_volumes"] = {"meshc": len(m.hexahedral()), "automatic": len(a.hexahedral())}
    return doc


def main(argv=None):
    p = argparse.ArgumentParser(
        prog="meshc-gmsh",
        description="Mesh a gmsh model with meshc's corners and interval counts.",
    )
    p.add_argument("model", help="a .geo, .step, .brep or .msh file")
    p.add_argument("-o", "--output", help="the mesh to write (default: MODEL with .msh)")
    p.add_argument("--size", type=float, help="goal edge length for every curve instead of gmsh's 1D sizing")
    p.add_argument("--keep", action="store_true", help="keep the model's Transfinite Curve counts as hard counts")
    p.add_argument("--compare", action="store_true", help="also mesh with gmsh's setTransfiniteAutomatic and compare")
    p.add_argument("--scheme", default="auto", choices=["auto", "map", "submap", "triangle", "pave"],
                   help="the scheme of every surface (default: auto)")
    p.add_argument("--meshc", help="the meshc binary (default: $MESHC, else meshc on PATH)")
    p.add_argument("--write-mesh", metavar="FILE", help="also keep the .mesh file meshc solved")
    p.add_argument("--dim", type=int, default=2, choices=[2, 3], help="mesh dimension (default 2)")
    p.add_argument("--time-limit", type=float, help="meshc's interval time limit, seconds")
    p.add_argument("--report", metavar="FILE", help="also write the report as JSON (docs/gmsh.md)")
    seam = p.add_mutually_exclusive_group()
    seam.add_argument("--split-seams", dest="split_seams", action="store_true", default=True,
                      help="cut full cylinders, cones and bands of revolution in two along the iso-line opposite "
                           "their seam, so they can be mapped (the default)")
    seam.add_argument("--keep-seams", dest="split_seams", action="store_false",
                      help="do not split seamed faces: they are left to gmsh, as gmsh cannot map a face across its seam")
    args = p.parse_args(argv)
    result = run(args.model, args.output, args.size, args.keep, args.compare, args.meshc, args.scheme,
                 args.write_mesh, args.dim, args.time_limit, args.split_seams)
    text = text_report(result)
    print(text, file=sys.stderr if result.errors else sys.stdout)
    if args.report:
        try:
            with open(args.report, "w") as f:
                json.dump(json_report(result, args.model), f, indent=1)
                f.write("\n")
        except OSError as e:
            print(f"cannot write {args.report}: {e}", file=sys.stderr)
            return 2
    return result.exit_code


if __name__ == "__main__":
    sys.exit(main())
