#!/usr/bin/env bash
# The trade studies of issue 12 (results in bench/RESULTS.md and validation/trade_models/):
# system A with DSMC and EDMD, the elastic Couette flow (system A's walls at alpha = 1,
# T+/T- = 1, dU = 4) with DSMC against the elastic literature, lammps_vs_dsmc with LAMMPS.
# Usage: bench/scripts/trade_studies.sh OUTDIR [which: dsmc elastic edmd lammps]
set -euo pipefail
out=${1:?OUTDIR}; shift
which=${*:-dsmc elastic edmd lammps}
bin=build/bin/granval
for w in $which; do
  case $w in
    dsmc) $bin tradeoff cases/system_A.toml --method dsmc --N 20000 --seeds 4 -j 2 --quiet \
            --out "$out/system_A.dsmc" > /dev/null ;;
    elastic) $bin tradeoff cases/system_A.toml --method dsmc --N 20000 --seeds 4 -j 2 --quiet \
            --set physics.alpha=1.0 --set physics.T_ratio=1.0 --set physics.dU=4.0 \
            --vary dsmc.dt_per_tcoll=0.2,0.4,0.8 --vary dsmc.cells_per_mfp=1.5,6 --quantity eta \
            --out "$out/elastic.dsmc" > /dev/null ;;
    edmd) $bin tradeoff cases/system_A.toml --method edmd --N 5000 --seeds 2 -j 2 --quiet \
            --out "$out/system_A.edmd" > /dev/null ;;
    lammps) $bin tradeoff cases/lammps_vs_dsmc.toml --method lammps --N 2000 --seeds 2 -j 2 \
            --quiet --set sampling.blocks=8 --out "$out/lammps_vs_dsmc.lammps" > /dev/null ;;
  esac
  echo "$w done $(date -u +%H:%M:%S)"
done
