#!/usr/bin/env bash
# DSMC against SPARTA phase for phase, interleaved (S G S G …) so that machine load hits both
# alike. ../shared/anchors/compare.sh reads SPARTA's first run (the equilibration: no sampling)
# against bench_dsmc's BM_DsmcElasticCouette, which samples (a snapshot every 10 steps and the
# collisional transfer of every collision); this script compares like with like:
#   unsampled: SPARTA's equilibration run  vs BM_DsmcElasticCouetteUnsampled/200000;
#   sampled:   SPARTA's second run (fix ave/grid of n, u, T, p, P_xy, P_yy, q every 10 steps)
#              vs BM_DsmcElasticCouette/200000 (a snapshot every 10 steps).
# Prints each round, the medians and both ratios. Build the anchors first
# (../shared/anchors/README.md).
#   bench/scripts/compare_dsmc_phases.sh ANCHORS_DIR GRANVAL_BUILD_DIR [ROUNDS]
set -euo pipefail
A=$(cd "$1" && pwd); B=$(cd "$2" && pwd); R=${3:-3}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
shared=$here/../../../shared/anchors
run=$(mktemp -d)
trap 'rm -rf "$run"' EXIT
cp "$shared/sparta_in.couette" "$shared/ar.hs" "$run/"
cp "$A/sparta/bench/ar.species" "$run/" 2>/dev/null || cp "$A/sparta/data/ar.species" "$run/"
med() { sort -g | awk '{v[NR]=$1} END {print (NR%2 ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2)}'; }
gv() {  # moves/CPU-s of one bench_dsmc benchmark
  "$B/bin/bench_dsmc" --benchmark_filter="^$1\$" --benchmark_format=json 2>/dev/null |
    /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["benchmarks"][0]["moves_per_cpu_s"])'
}
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq "$R"); do
  (cd "$run" && "$A/sparta/src/spa_serial" -v neq 3000 -v nrun 1000 -log none <sparta_in.couette >sparta.out)
  grep 'Particle-moves/CPUsec/proc' "$run/sparta.out" | awk 'NR==1 {print $2 >> "'"$run/su"'"} NR==2 {print $2 >> "'"$run/ss"'"}'
  gv BM_DsmcElasticCouetteUnsampled/200000/min_time:5.000 >>"$run/gu"
  gv BM_DsmcElasticCouette/200000/min_time:5.000 >>"$run/gs"
  echo "round $r: unsampled SPARTA $(tail -1 "$run/su") granval $(tail -1 "$run/gu");" \
       "sampled SPARTA $(tail -1 "$run/ss") granval $(tail -1 "$run/gs") moves/CPU-s"
done
for p in u s; do
  sp=$(med <"$run/s$p"); g=$(med <"$run/g$p")
  [[ $p == u ]] && what=unsampled || what=sampled
  echo "$what: granval $g vs SPARTA $sp moves/CPU-s: ratio $(awk -v a="$g" -v b="$sp" 'BEGIN{printf "%.2f", a/b}')"
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
