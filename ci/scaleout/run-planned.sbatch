#!/usr/bin/env bash
# One entry of a granval plan per Slurm array task (README, "Release sweeps on many cores").
#   n=$(grep -c '^{"index":' DIR/plan.json)
#   sbatch --array=0-$((n-1)) ci/scaleout/run-planned.sbatch DIR
# Task I runs `granval run-planned DIR/plan.json --index I` and stores DIR/runs/<id>.h5 (DIR must
# be on a file system every node sees). A task whose run is stored already ends at once, so a
# resubmitted array runs only what is missing. Set GRANVAL to the executable when it is not on
# PATH; size --time from the largest estimate in plan.json (the first run line).
#SBATCH --job-name=granval-run
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=04:00:00
#SBATCH --output=granval-run-%A_%a.log
set -euo pipefail
dir=${1:?usage: sbatch --array=0-N run-planned.sbatch DIR}
: "${SLURM_ARRAY_TASK_ID:?not a job array task: submit with sbatch --array=0-N}"
exec "${GRANVAL:-granval}" run-planned "$dir/plan.json" --index "$SLURM_ARRAY_TASK_ID" --quiet
