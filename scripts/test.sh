#!/usr/bin/env bash
# The project's test command: sets up the machine (scripts/setup.sh), then runs
# every check. Exits non-zero when any of them fails.
#
#   1. formatting and lints (cargo fmt --check, cargo clippy -D warnings), of
#      the workspace and of the study's native driver (its own workspace)
#   2. the Rust test suites (cargo test): physics against independent
#      references, the FMI layer through its C ABI, the fitter
#   3. the abuse checks (tests/abuse/run.sh): bad-input matrix, memory,
#      concurrency, 10^7-step endurance in release
#   4. packaging (package.sh: both FMUs, every platform), the C harness
#      against the official FMI 2.0 and 3.0 headers under valgrind, and FMPy
#      instantiate/step/free cycles under valgrind
#   5. the Python suite (pytest) on the packaged FMUs: fmpy validate, fmutool,
#      results against the independent Python reference, FMI 2.0 against 3.0,
#      importers, every platform's library run on its platform, the README's
#      snippet and commands
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

step() { printf '\n==> %s\n' "$*"; }

step "setup"
scripts/setup.sh

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy"
cargo clippy --workspace --all-targets -- -D warnings

step "the study's native driver: cargo fmt --check, cargo clippy"
cargo fmt --manifest-path examples/study/driver/Cargo.toml -- --check
PYO3_PYTHON="$ROOT/.venv/bin/python" cargo clippy --manifest-path examples/study/driver/Cargo.toml \
    --target-dir target/study-driver --locked --all-targets -- -D warnings

step "cargo test"
cargo test --workspace

step "abuse: bad-input matrix, memory, concurrency, 10^7-step endurance"
tests/abuse/run.sh

step "package the FMU"
./package.sh

step "C harness under valgrind, both ABIs"
tests/c/run.sh

step "the FMU in FMPy under valgrind"
tests/abuse/valgrind_fmpy.sh target/fmu/JilesAtherton.fmu 50

step "Python suite"
.venv/bin/python -m pytest tests/python -q -p no:cacheprovider
