#!/usr/bin/env bash
# Issue 23's scaling runs: every family of `benches/scale.rs` (MESHC_MODEL_DIR) solved by the
# release binary, with its time, peak memory per curve, whether it is exact, and the ratio of
# `meshc solve` to `meshc corners` (parse, resolve, corners) on the same file.
# Usage: benches/families.sh [dir] [pattern]   (default: /tmp/meshc-models, every e-* model)
set -euo pipefail
dir=${1:-/tmp/meshc-models}
pattern=${2:-e-*}
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${MESHC_BIN:-$root/target/release/meshc}
[ -x "$bin" ] || (cd "$root" && cargo build --release --quiet)
[ -d "$dir" ] || MESHC_MODEL_DIR="$dir" cargo bench --quiet --manifest-path "$root/Cargo.toml" --bench scale -- --test >/dev/null
printf '%-28s %9s %8s %8s %9s %6s %s\n' model curves solve_s KB/curve corners_s ratio exact
for f in "$dir"/$pattern.mesh; do
  t0=$(date +%s.%N)
  mem=$( { /usr/bin/time -f '%M' "$bin" solve --format json --time-limit 120 "$f" >/tmp/families.json; } 2>&1 | tail -1 || true)
  t1=$(date +%s.%N)
  "$bin" corners --format json "$f" >/dev/null 2>&1 || true
  t2=$(date +%s.%N)
  read -r curves exact < <(python3 -c "import json;j=json.load(open('/tmp/families.json'));print(len(j.get('curves',[])), j.get('objective',{}).get('exact') if j.get('curves') else j.get('status'))" 2>/dev/null || echo "? ?")
  python3 - "$f" "$curves" "$t0" "$t1" "$t2" "$mem" "$exact" <<'PY'
import sys, os
f, curves, t0, t1, t2, mem, exact = sys.argv[1:]
solve, corners = float(t1) - float(t0), float(t2) - float(t1)
per = int(mem) / int(curves) if curves.isdigit() and int(curves) > 0 and mem.isdigit() else float('nan')
print(f"{os.path.basename(f):28s} {curves:>9s} {solve:8.2f} {per:8.2f} {corners:9.2f} {solve / max(corners, 1e-9):6.2f} {exact}")
PY
done
