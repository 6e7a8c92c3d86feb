#!/usr/bin/env bash
# Compiles tests/c/harness.c against the FMI 2.0 headers shipped with FMPy and
# runs it on the release library under valgrind.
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

cargo build --release --lib
LIB="$CARGO_TARGET_DIR/release/libjiles_atherton.so"
GUID="$(sed -n 's/.*guid="\({[^"]*}\)".*/\1/p' modelDescription/modelDescription.xml | head -n1)"

BIN="$CARGO_TARGET_DIR/c/harness"
mkdir -p "$(dirname "$BIN")"
cc -std=c99 -Wall -Wextra -Werror -O1 -g -I"$HEADERS" tests/c/harness.c -o "$BIN" -ldl -lm

# RUST_BACKTRACE=0: a panic backtrace would fill std's symbol cache, a static
# that dlclose discards, which valgrind then reports as lost.
RUST_BACKTRACE=0 valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect \
  "$BIN" "$LIB" "$GUID"
