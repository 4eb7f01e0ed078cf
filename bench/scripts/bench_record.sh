#!/usr/bin/env bash
# Records the Google Benchmark JSON of every bench program (3 repetitions each) into a directory,
# by default bench/results/ (committed: the last measurement, small and textual). Run it on a
# quiet machine (no build, no other job: check `uptime`), then compare a later build with
#   new=$(mktemp -d) && bench/scripts/bench_record.sh build/bin "$new" && \
#   for f in bench/results/*.json; do bench/scripts/bench_compare.py "$f" "$new/${f##*/}"; done
# Usage: bench/scripts/bench_record.sh [bin dir] [out dir] [extra benchmark flags...]
# PROGRAMS="bench_dsmc bench_edmd" limits it to those programs (bench_lammps alone takes > 10 min,
# bench_scaling ~10 min).
set -euo pipefail
bin=${1:-build/bin}
out=${2:-bench/results}
shift $(( $# > 2 ? 2 : $# ))
mkdir -p "$out"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
for b in "$bin"/bench_*; do
  name=${b##*/}
  [[ -z "${PROGRAMS:-}" || " $PROGRAMS " == *" $name "* ]] || continue
  echo "$name …" >&2
  "$b" --benchmark_repetitions=3 --benchmark_out="$out/$name.json" --benchmark_out_format=json \
    "$@" > /dev/null
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
