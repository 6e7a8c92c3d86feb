#!/usr/bin/env bash
# The robustness and sensitivity study: sets up the machine (scripts/setup.sh,
# which also builds the study's native driver), packages the FMU if it is
# missing (./package.sh), then runs the study through it on Dask
# (examples/study/, docs/study.md). Figures, data and a
# summary table land in results/study/ (or --out DIR). Arguments are passed on
# to the study (`scripts/study.sh --help` lists them); relative paths are taken
# from the repository root. An interrupted study resumes when run again with
# the same arguments.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
scripts/setup.sh
if [[ ! -f target/fmu/JilesAtherton.fmu ]]; then
    ./package.sh
fi
export PYTHONPATH="$ROOT/examples${PYTHONPATH:+:$PYTHONPATH}"
exec .venv/bin/python -m study "$@"
