#!/usr/bin/env bash
# The MagNet benchmark (docs/ja-fit.md, "The MagNet benchmark"): builds the
# release ja-magnet, then fits one parameter set per material of the given
# files (CSV, gzip-compressed: the MagNet database's cycles in the layout
# `material, cycle, index, freq_Hz, temp_C, B_T, H_A_per_m, split`) on their
# `train` cycles and predicts their `test` cycles from B alone. Prints, per
# material, the score of the static model and of each added term, and last
# the material's line. The data are not part of the repository: pass their
# paths. Options after the files are passed on (`scripts/magnet.sh --help`).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cargo build --quiet --release --manifest-path "$ROOT/Cargo.toml" -p ja-fit --bin ja-magnet
exec "$ROOT/target/release/ja-magnet" "$@"
