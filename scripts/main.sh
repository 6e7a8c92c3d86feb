#!/usr/bin/env bash
# The main job: sets up the machine, builds and packages the FMU, and runs the
# paper's compensation experiment through it in fmpy. Figures, CSV data and a
# summary table land in results/ (or the folder given as $1).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
scripts/setup.sh
./package.sh
.venv/bin/python examples/paper_experiment.py --fmu target/fmu/JilesAtherton.fmu --out "${1:-results}"
