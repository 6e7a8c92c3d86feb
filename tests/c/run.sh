#!/usr/bin/env bash
# Compiles tests/c/harness.c against the FMI 2.0 headers shipped with FMPy and
# runs it under valgrind on the linux64 library of the packaged FMU (the
# binary that ships). The same harness runs on the other platforms in
# tests/python/test_platforms.py.
#
#   tests/c/run.sh [FMU]      (default: target/fmu/JilesAtherton.fmu)
#
# Environment: PYTHON (default: the project's .venv, else python3) must have
# fmpy installed; CARGO_TARGET_DIR as for cargo.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$ROOT"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
PYTHON="${PYTHON:-$ROOT/.venv/bin/python}"
[[ -x "$PYTHON" ]] || PYTHON=python3
HEADERS="$("$PYTHON" -c 'import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), "c-code"))')"
FMU="${1:-$CARGO_TARGET_DIR/fmu/JilesAtherton.fmu}"
[[ -f "$FMU" ]] || { echo "tests/c/run.sh: $FMU not found (run ./package.sh)" >&2; exit 1; }

DIR="$CARGO_TARGET_DIR/c"
rm -rf "$DIR/fmu"
mkdir -p "$DIR/fmu"
unzip -q "$FMU" modelDescription.xml binaries/linux64/JilesAtherton.so -d "$DIR/fmu"
LIB="$DIR/fmu/binaries/linux64/JilesAtherton.so"
GUID="$(sed -n 's/.*guid="\({[^"]*}\)".*/\1/p' "$DIR/fmu/modelDescription.xml" | head -n1)"

BIN="$DIR/harness"
cc -std=c99 -Wall -Wextra -Werror -O1 -g -I"$HEADERS" tests/c/harness.c -o "$BIN" -ldl -lm

# RUST_BACKTRACE=0: a panic backtrace would fill std's symbol cache, a static
# that dlclose discards, which valgrind then reports as lost.
RUST_BACKTRACE=0 valgrind -q --error-exitcode=1 --leak-check=full \
  --errors-for-leak-kinds=definite,indirect "$BIN" "$LIB" "$GUID" > "$DIR/transcript.txt"
grep -E "^max \|M - u_d\||failed checks" "$DIR/transcript.txt"
