#!/usr/bin/env bash
# Issue 23's real models: every .geo, .step, .stp and .brep file that gmsh's PyPI package ships
# (tutorials and examples), converted by `meshc-gmsh MODEL --write-mesh FILE` (2D, every surface
# `auto`, goals from gmsh's 1D sizing), then `meshc solve --format json FILE` by the release
# binary: curves, wall time, and whether the answer is exact. Models the bridge cannot convert
# (post-processing views, discrete geometry) have no .mesh file and no row.
# Usage: benches/gmsh_corpus.sh [dir]   (default /tmp/meshc-gmsh-corpus; needs the venv of .ci/run)
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
dir=${1:-/tmp/meshc-gmsh-corpus}
venv=$root/target/ci-venv
bin=${MESHC_BIN:-$root/target/release/meshc}
[ -x "$bin" ] || (cd "$root" && cargo build --release --quiet)
[ -x "$venv/bin/meshc-gmsh" ] || { echo "run .ci/run once first (it installs gmsh and meshc-gmsh into $venv)" >&2; exit 2; }
share=$(find "$venv" -type d -path '*share/doc/gmsh' | head -1)
mkdir -p "$dir"
export MESHC=$bin
for f in $(find "$share" \( -name '*.geo' -o -name '*.step' -o -name '*.stp' -o -name '*.brep' \) | sort); do
  n=$(echo "${f#"$share"/}" | tr '/' '_'); n=${n%.*}
  [ -f "$dir/$n.mesh" ] || timeout 180 "$venv/bin/meshc-gmsh" "$f" -o "$dir/$n.msh" --write-mesh "$dir/$n.mesh" \
    --time-limit 60 >"$dir/$n.log" 2>&1
done
python3 - "$bin" "$dir" <<'PY'
import glob, json, os, subprocess, sys, time
binary, folder = sys.argv[1:]
print(f"{'model':45s} {'curves':>6s} {'solve_s':>8s} exact")
for f in sorted(glob.glob(os.path.join(folder, '*.mesh'))):
    start = time.perf_counter()
    p = subprocess.run([binary, 'solve', '--format', 'json', f], capture_output=True, text=True)
    seconds = time.perf_counter() - start
    try:
        j = json.loads(p.stdout)
    except ValueError:
        j = {}
    curves = len(j.get('curves', []))
    exact = (j.get('objective') or {}).get('exact') if curves else j.get('status', f'exit {p.returncode}')
    print(f"{os.path.basename(f)[:-5]:45s} {curves:6d} {seconds:8.2f} {exact}", flush=True)
PY
