#!/usr/bin/env bash
# The collect step after the array of run-planned.sbatch (README, "Release sweeps on many
# cores"): sbatch --dependency=afterany:<array job id> ci/scaleout/collect.sbatch DIR
# judges the stored runs, writes DIR/results.h5 and DIR/report.md; exit 3 lists missing runs
# (resubmit the array: tasks whose run is stored end at once), 1 a failed rule, 0 all pass.
#SBATCH --job-name=granval-collect
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --mem=4G
#SBATCH --time=00:30:00
#SBATCH --output=granval-collect-%j.log
set -euo pipefail
dir=${1:?usage: sbatch collect.sbatch DIR [granval collect options]}
exec "${GRANVAL:-granval}" collect "$dir" "${@:2}"
