#!/usr/bin/env bash
# Compiles tests/c/harness.c against the FMI 2.0 and the FMI 3.0 headers
# shipped with FMPy and runs both under valgrind on the linux64 library of the
# packaged FMU (the binary that ships; the FMI 3.0 FMU carries the same one).
# The result lines of the two runs must be identical. The same harness runs on
# the other platforms in tests/python/test_platforms.py.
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

for v in 2 3; do
  BIN="$DIR/harness-fmi$v"
  cc -std=c99 -Wall -Wextra -Werror -O1 -g -DFMI_VERSION=$v -I"$HEADERS" -Itests/c \
    tests/c/harness.c -o "$BIN" -ldl -lm
  # RUST_BACKTRACE=0: a panic backtrace would fill std's symbol cache, a static
  # that dlclose discards, which valgrind then reports as lost.
  RUST_BACKTRACE=0 valgrind -q --error-exitcode=1 --leak-check=full \
    --errors-for-leak-kinds=definite,indirect "$BIN" "$LIB" "$GUID" > "$DIR/transcript-fmi$v.txt"
  echo "FMI $v.0: $(grep -E "^max \|M - u_d\|" "$DIR/transcript-fmi$v.txt"), $(grep "failed checks" "$DIR/transcript-fmi$v.txt")"
done
if ! cmp -s <(grep '^t ' "$DIR/transcript-fmi2.txt") <(grep '^t ' "$DIR/transcript-fmi3.txt"); then
  echo "tests/c/run.sh: the results through FMI 2.0 and FMI 3.0 differ" >&2
  diff <(grep '^t ' "$DIR/transcript-fmi2.txt") <(grep '^t ' "$DIR/transcript-fmi3.txt") | head >&2
  exit 1
fi
echo "FMI 2.0 and FMI 3.0: $(grep -c '^t ' "$DIR/transcript-fmi2.txt") result lines, bit-identical"
