#!/usr/bin/env bash
# Builds the release library and assembles target/fmu/JilesAtherton.fmu.
#
#   ./package.sh [--params PARAMS.json] [--output FILE.fmu]
#   ./package.sh [PARAMS.json]            (same as --params)
#
# PARAMS.json (optional) holds fitted parameters {"Ms":…, "a":…, "alpha":…,
# "k":…, "c":…[, "anhysteretic": "Ising"|"Langevin"]}: they become the start
# values of the packaged model description, and the library is built from that
# model description so its defaults and GUID agree with it.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$ROOT"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
PARAMS=""
OUTPUT=""
while (($#)); do
  case "$1" in
    --params) PARAMS="${2:?--params needs a file}"; shift 2 ;;
    --output) OUTPUT="${2:?--output needs a file}"; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    -*) echo "package.sh: unknown option $1" >&2; exit 2 ;;
    *) PARAMS="$1"; shift ;;
  esac
done
if [[ -n "$PARAMS" ]]; then PARAMS="$(cd "$OLDPWD" 2>/dev/null; realpath "$PARAMS")"; fi
if [[ -n "$OUTPUT" ]]; then OUTPUT="$(cd "$OLDPWD" 2>/dev/null; realpath -m "$OUTPUT")"; fi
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

# The report figures made by scripts/main.sh, when the checkout has them.
FIGURES=()
[[ -d docs/figures ]] && FIGURES=(--figures docs/figures)
"$PACKAGER" fmu \
  --xml "$STAGE/modelDescription.xml" \
  --lib "$CARGO_TARGET_DIR/release/libjiles_atherton.so" \
  --template docs/index.html.in \
  ${FIGURES[@]+"${FIGURES[@]}"} \
  --out "$OUT/JilesAtherton.fmu"
if [[ -n "$OUTPUT" ]]; then
  mkdir -p "$(dirname "$OUTPUT")"
  cp "$OUT/JilesAtherton.fmu" "$OUTPUT"
  echo "$OUTPUT"
else
  echo "$OUT/JilesAtherton.fmu"
fi
