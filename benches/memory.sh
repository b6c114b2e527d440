#!/usr/bin/env bash
# Peak memory per curve of every meshc command on the generated mapped grids (issue 27).
#
#   benches/memory.sh [SIZE...]        # sizes from benches/scale.rs: 1000 10000 100000 1000000
#
# Writes the models with `MESHC_MODEL_DIR=DIR cargo bench --bench scale -- --list` (the mapped
# grid (a) of benches/models/mod.rs: 15% of sides split, hard counts in some chains), builds the
# release binary, runs each command once under `/usr/bin/time -v` and prints a Markdown table of
# wall time, "Maximum resident set size" and that size per curve beside the target of 3 KB per
# curve (the output goes to files in DIR, which are written atomically like any `-o` file, or
# to /dev/null for stdout). Defaults: sizes 100000 1000000.
#
# Environment: MESHC_BIN measures another binary (an older build, for a before/after table);
# MESHC_MODEL_DIR keeps the models (default: target/memory-models, written once); MESHC_SKIP
# is a regular expression of commands not to run (an old `corners --format json` needs 12.6 KB
# per curve: 13 GB at 1M curves).
set -euo pipefail
cd "$(dirname "$0")/.."
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(100000 1000000)
dir=${MESHC_MODEL_DIR:-target/memory-models}
if [ -z "${MESHC_BIN:-}" ]; then
    cargo build --release --quiet
    bin=target/release/meshc
else
    bin=$MESHC_BIN
fi
for size in "${sizes[@]}"; do
    if ! [ -f "$dir/a-$size.mesh" ]; then
        MESHC_MODEL_DIR="$dir" cargo bench --quiet --bench scale -- --list >/dev/null
        break
    fi
done
target_kb=3
commands=(
    "check"
    "solve --format json"
    "solve --emit lp -o $dir/out.lp"
    "solve --emit mps -o $dir/out.mps"
    "solve --emit geo -o $dir/out.geo"
    "corners --format json"
)
if [ -z "${MESHC_BIN:-}" ]; then
    echo "binary: $bin, built from commit $(git rev-parse --short HEAD)$(git diff --quiet || echo ' with local changes')"
else
    echo "binary: $bin"
fi
for size in "${sizes[@]}"; do
    model="$dir/a-$size.mesh"
    curves=$(grep -c '^curve' "$model")
    echo
    echo "$model: $curves curves, $(du -m "$model" | cut -f1) MB"
    echo
    echo "| command | wall | max RSS | per curve | target |"
    echo "|---|---:|---:|---:|---|"
    for args in "${commands[@]}"; do
        if [ -n "${MESHC_SKIP:-}" ] && [[ $args =~ $MESHC_SKIP ]]; then
            echo "| \`${args%% -o *}\` | skipped | | | |"
            continue
        fi
        # shellcheck disable=SC2086
        /usr/bin/time -v -o "$dir/time.log" "$bin" $args "$model" >/dev/null 2>&1 || true
        kib=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$dir/time.log")
        wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$dir/time.log")
        # /usr/bin/time reports KiB; the table is in decimal units (MB = 10^6, KB = 10^3 bytes).
        mb=$(awk -v k="$kib" 'BEGIN {printf "%.0f", k * 1024 / 1e6}')
        per=$(awk -v k="$kib" -v n="$curves" 'BEGIN {printf "%.2f", k * 1024 / n / 1e3}')
        ok=$(awk -v p="$per" -v t="$target_kb" 'BEGIN {print (p <= t) ? "met" : "NOT met"}')
        shown=${args%% -o *}
        echo "| \`$shown\` | $wall | $mb MB | $per KB | ≤ $target_kb KB: $ok |"
    done
done
rm -f "$dir/out.lp" "$dir/out.mps" "$dir/out.geo" "$dir/time.log"
