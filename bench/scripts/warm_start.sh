#!/usr/bin/env bash
# Warm-up time to steady state from the theory start and from the linear start (issue 12 item
# 2), for systems A–F with DSMC at the default preset's N = 5e4, seeds 1 and 2. warmup_min = 0
# so that the steady-state criterion alone decides (sampling.warmup_min is a floor otherwise);
# 2 sampling blocks (sampling does not affect the warm-up). Prints one TSV row per run.
# Usage: bench/scripts/warm_start.sh [granval binary] > warm_start.tsv
set -euo pipefail
bin=${1:-build/bin/granval}
printf 'case\tstart\tseed\twarmup_time\tcpu_s\n'
for c in A B C D E F; do
  for start in theory linear; do
    for seed in 1 2; do
      "$bin" run "cases/system_$c.toml" --quiet --json --N 50000 --seed "$seed" \
        --set sampling.warmup_min=0 --set sampling.blocks=2 --set "sampling.start=\"$start\"" |
        python3 -c 'import json,sys; j=json.load(sys.stdin); print("\t".join(map(str,[j["case"],sys.argv[1],j["seed"],j["warmup_time"],round(j["cost"]["cpu_s"],2)])))' "$start"
    done
  done
done
