#!/usr/bin/env bash
# The runs of a granval plan on one machine, J at a time, with GNU parallel (xargs -P where it is
# not installed), then collect (README, "Release sweeps on many cores").
#   ci/scaleout/parallel.sh DIR [J [granval collect options]]   (J: default the number of cores)
# DIR/plan.json must exist (granval plan --out DIR …). Runs stored already are not run again;
# exits with collect's status (3: runs missing, listed).
set -euo pipefail
dir=${1:?usage: parallel.sh DIR [J]}
jobs=${2:-$(nproc)}
g=${GRANVAL:-granval}
n=$(grep -c '^{"index":' "$dir/plan.json")
if command -v parallel >/dev/null; then
  seq 0 $((n - 1)) | parallel --will-cite -j "$jobs" --joblog "$dir/parallel.log" \
    "$g" run-planned "$dir/plan.json" --quiet --index {} || true
else
  seq 0 $((n - 1)) | xargs -P "$jobs" -I{} "$g" run-planned "$dir/plan.json" --quiet --index {} || true
fi
exec "$g" collect "$dir" "${@:3}"
