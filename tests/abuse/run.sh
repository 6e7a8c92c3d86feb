#!/usr/bin/env bash
# Abuse checks beyond `cargo test`: the bad-input matrix and its document,
# memory and concurrency, and the full endurance run of 10^7 communication
# steps (release build). Optionally (ABUSE_FUZZ_SMOKE=1, needs cargo-fuzz) a
# 30-second run of each fuzz target.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$ROOT"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"

cargo test --test bad_input_matrix
ENDURANCE_STEPS=10000000 cargo test --release --test robustness -- --nocapture --test-threads=1

if [[ "${ABUSE_FUZZ_SMOKE:-0}" == 1 ]] && command -v cargo-fuzz >/dev/null; then
  for t in fmi_calls deserialize_state; do
    mkdir -p "fuzz/corpus/$t"
    RUSTC_BOOTSTRAP=1 cargo fuzz run -O "$t" "fuzz/corpus/$t" -- -max_total_time=30 -timeout=60
  done
fi
