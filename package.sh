#!/usr/bin/env bash
# Builds the release library and assembles target/fmu/JilesAtherton.fmu.
#
#   ./package.sh [PARAMS.json]
#
# PARAMS.json (optional) holds fitted parameters {"Ms":…, "a":…, "alpha":…,
# "k":…, "c":…[, "anhysteretic": "Ising"|"Langevin"]}: they become the start
# values of the packaged model description, and the library is built from that
# model description so its defaults and GUID agree with it.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$ROOT"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
PARAMS="${1:-}"
OUT="$CARGO_TARGET_DIR/fmu"
STAGE="$OUT/stage"
mkdir -p "$STAGE"

cargo build --release -p jiles-atherton-packager
PACKAGER="$CARGO_TARGET_DIR/release/jiles-atherton-packager"

if [[ -n "$PARAMS" ]]; then
  "$PACKAGER" xml --params "$PARAMS" --out "$STAGE/modelDescription.xml"
  JA_MODEL_DESCRIPTION="$STAGE/modelDescription.xml" cargo build --release --lib -p jiles-atherton
else
  "$PACKAGER" xml --out "$STAGE/modelDescription.xml"
  cargo build --release --lib -p jiles-atherton
fi

"$PACKAGER" fmu \
  --xml "$STAGE/modelDescription.xml" \
  --lib "$CARGO_TARGET_DIR/release/libjiles_atherton.so" \
  --template docs/index.html.in \
  --out "$OUT/JilesAtherton.fmu"
echo "$OUT/JilesAtherton.fmu"
