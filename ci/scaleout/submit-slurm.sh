#!/usr/bin/env bash
# Plan a validation and submit it to Slurm: a job array of run-planned.sbatch, one task per run,
# and collect.sbatch once the array has ended (README, "Release sweeps on many cores").
#   ci/scaleout/submit-slurm.sh DIR [granval plan options: --preset release --method dsmc …]
# GRANVAL: the granval executable (default: granval on PATH); SBATCH_ARGS: extra sbatch
# options for both jobs (account, partition). Prints the two job ids.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
dir=${1:?usage: submit-slurm.sh DIR [granval plan options]}
shift
"${GRANVAL:-granval}" plan --out "$dir" "$@" >/dev/null
n=$(grep -c '^{"index":' "$dir/plan.json")
read -r -a extra <<<"${SBATCH_ARGS:-}"
array=$(sbatch --parsable "${extra[@]}" --array=0-$((n - 1)) "$here/run-planned.sbatch" "$dir")
array=${array%%;*}
collect=$(sbatch --parsable "${extra[@]}" --dependency=afterany:"$array" "$here/collect.sbatch" "$dir")
echo "submitted: $n runs as array job $array, collect as job ${collect%%;*}"
