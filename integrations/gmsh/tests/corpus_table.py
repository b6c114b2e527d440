"""Print the CAD corpus table of BENCHMARKS.md: `MESHC=... python corpus_table.py`.

Every part of test_corpus.py (gmsh's STEP examples and the parts of parts.py), each with the
default flags (seamed faces split) and, where that splits something, again with `--keep-seams`,
through the bridge with `--compare`:
faces, faces converted, faces mapped by meshc and structured by gmsh's setTransfiniteAutomatic,
the worst and mean minSJ over those faces, the worst and the mean minSJ over every converted
face (paved ones included) for both, the faces whose map was given back to meshc for its minSJ
on the real face (`quality.py`; `-` for a bridge without that), the exit code and the wall time.
"""

import os
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

import parts  # noqa: E402
from meshc_gmsh import run  # noqa: E402
from test_corpus import TIME_LIMIT, gmsh_step_files  # noqa: E402


def stats(values):
    if not values:
        return "-", "-"
    return f"{min(values):.3f}", f"{sum(values) / len(values):.3f}"


def given_back(r):
    """The faces whose map was below minSJ 0.2 on the real face: `surface (minSJ before ->
    scheme after)`, or `-` for a bridge that does not measure it."""
    real = getattr(r, "real_faces", None)
    if real is None:
        return "-"
    if not real.changes:
        return "0"
    return ", ".join(
        f"{s} ({min(sj for _, sj in c.tried):.3f} -> {c.scheme})" for s, c in sorted(real.changes.items())
    )


def row(name, path, out, split):
    start = time.perf_counter()
    r = run(path, out, compare=True, split_seams=split, time_limit=float(TIME_LIMIT))
    seconds = time.perf_counter() - start
    did_split = any("split in two" in n for n in r.notes)
    if r.meshc is None:
        return [name, "-", "-", "-", "-", "-", "-", "-", "-", "-", f"exit {r.exit_code}", f"{seconds:.1f} s"], did_split
    conv, m, a = r.conversion, r.meshc, r.automatic
    faces = len(conv.surfaces) + len(conv.skipped)
    mapped = [m.surfaces[x.surface].min_sj for x in r.mapped]
    auto = [a.surfaces[s].min_sj for s in conv.surfaces if a.surfaces[s].structured]
    every = lambda run_: min((run_.surfaces[s].min_sj for s in conv.surfaces), default=float("nan"))
    mean = lambda run_: (sum(run_.surfaces[s].min_sj for s in conv.surfaces) / len(conv.surfaces)
                         if conv.surfaces else float("nan"))
    mw, mm = stats(mapped)
    aw, am = stats(auto)
    return [name + ("" if split else " (keep seams)"), str(faces), str(len(conv.surfaces)),
            f"{len(mapped)} / {len(auto)}", f"{mw} / {aw}", f"{mm} / {am}",
            f"{every(m):.3f} / {every(a):.3f}", f"{mean(m):.3f} / {mean(a):.3f}", str(len(conv.curves)),
            given_back(r), f"{r.solve_seconds:.2f} s",
            f"exit {r.exit_code}", f"{seconds:.1f} s"], did_split


def main():
    print("| part | faces | converted | mapped: meshc / gmsh auto | worst minSJ of those | mean minSJ of those "
          "| worst minSJ, every converted face | mean minSJ, every converted face | curves "
          "| given back on the real face | meshc solve | result | end to end |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        models = [(os.path.basename(p), p) for p in gmsh_step_files()]
        for name in parts.PARTS:
            path = os.path.join(tmp, f"{name}.step")
            parts.build(name, path)
            models.append((name, path))
        for name, path in models:
            out = os.path.join(tmp, "out.msh")
            cells, did_split = row(name, path, out, True)
            print("| " + " | ".join(cells) + " |", flush=True)
            if did_split:
                print("| " + " | ".join(row(name, path, out, False)[0]) + " |", flush=True)


if __name__ == "__main__":
    main()
