#!/usr/bin/env bash
# Builds the FMU's libraries and assembles the FMUs: target/fmu/JilesAtherton.fmu
# (FMI 2.0) and target/fmu/JilesAtherton-fmi3.fmu (FMI 3.0), with the same
# libraries (each exports both ABIs over one core) and model descriptions
# from the one source, modelDescription/modelDescription.xml. Each FMU also
# carries its documentation (documentation/index.html), the licences of what
# its libraries are built from (documentation/licenses/, written by
# build_support/licenses.py from each platform's dependency tree), the
# reference results (documentation/reference-results/, from
# tests/python/cross_check/) and the icon (build_support/icon.py): model.png
# in FMI 2.0, terminalsAndIcons/ with the terminals in FMI 3.0. The reference
# results are also written to target/fmu/reference-results/2.0/ and 3.0/
# (not with --output).
#
#   ./package.sh [--params PARAMS.json] [--output FILE.fmu] [--host-only]
#
# --output FILE.fmu  writes the FMI 2.0 FMU there instead, and the FMI 3.0 one
#                    next to it as FILE-fmi3.fmu (target/fmu/ is left as it was)
#   ./package.sh [PARAMS.json]            (same as --params)
#
# Platforms (binaries/<folder>/ of the FMU), each a cdylib built alone so that
# the release profile's LTO applies:
#   linux64        x86_64 Linux against glibc 2.17 (cargo-zigbuild)
#   win64          x86_64 Windows 10 or later (x86_64-pc-windows-gnu, mingw-w64)
#   aarch64-linux  64-bit ARM Linux against glibc 2.17 (cargo-zigbuild)
# The cross builds rebuild Rust's std for their target with Debian's Rust and
# its sources (rustc-web, rust-web-src): the first build of each takes minutes.
# scripts/setup.sh installs what they need.
#
# --host-only   builds linux64 alone with the normal toolchain, for a quick
#               local loop; that library needs this machine's glibc (not 2.17)
#               and the FMU is not for shipping.
# PARAMS.json   fitted parameters {"Ms":…, "a":…, "alpha":…, "k":…, "c":…[,
#               "anhysteretic": "Ising"|"Langevin"]} (ja-fit writes them): they
#               become the start values of the packaged model description,
#               and the libraries are built from that model description so
#               that their defaults and GUID agree with it.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$ROOT"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
PARAMS=""
OUTPUT=""
HOST_ONLY=0
while (($#)); do
  case "$1" in
    --params) PARAMS="${2:?--params needs a file}"; shift 2 ;;
    --output) OUTPUT="${2:?--output needs a file}"; shift 2 ;;
    --host-only) HOST_ONLY=1; shift ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d'; exit 0 ;;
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
else
  "$PACKAGER" xml --out "$STAGE/modelDescription.xml"
fi
# Every library is built from the staged model description.
export JA_MODEL_DESCRIPTION="$STAGE/modelDescription.xml"

source build_support/platforms.sh

# The platforms' folders in FMI 2.0 and in FMI 3.0.
declare -A FMI3_FOLDER=([linux64]=x86_64-linux [win64]=x86_64-windows [aarch64-linux]=aarch64-linux)
# Their Rust targets and where their standard library comes from
# (build_support/platforms.sh: the rustup toolchain's, or rebuilt from
# Debian's rust-web-src), for the licences.
declare -A RUST_TARGET=([linux64]=x86_64-unknown-linux-gnu:rustup [win64]=x86_64-pc-windows-gnu:debian
                        [aarch64-linux]=aarch64-unknown-linux-gnu:debian)
BINARIES=()
BINARIES3=()
LICENSE_PLATFORMS=()
add() {  # platform library
  BINARIES+=(--binary "$1=$2")
  BINARIES3+=(--binary "${FMI3_FOLDER[$1]}=$2")
  LICENSE_PLATFORMS+=(--platform "$1=${RUST_TARGET[$1]}")
}
if ((HOST_ONLY)); then
  build_host
  add linux64 "$(library_of host)"
else
  for platform in linux64 win64 aarch64-linux; do
    "build_$(tr -- - _ <<<"$platform")"
    add "$platform" "$(library_of "$platform")"
  done
fi

# The licences of each platform's dependency tree, and the icon.
"$VENV/bin/python" build_support/licenses.py --out "$STAGE/licenses" "${LICENSE_PLATFORMS[@]}"
"$VENV/bin/python" build_support/icon.py "$STAGE/icon"
REFERENCE=tests/python/cross_check

# The report figures made by scripts/main.sh, when the checkout has them.
FIGURES=()
[[ -d docs/figures ]] && FIGURES=(--figures docs/figures)
FMU2="$OUT/JilesAtherton.fmu"
FMU3="$OUT/JilesAtherton-fmi3.fmu"
if [[ -n "$OUTPUT" ]]; then
  mkdir -p "$(dirname "$OUTPUT")"
  FMU2="$OUTPUT"
  FMU3="${OUTPUT%.fmu}-fmi3.fmu"
fi
for version in 2 3; do
  if [[ $version == 2 ]]; then
    binaries=("${BINARIES[@]}") fmu="$FMU2"
  else
    binaries=("${BINARIES3[@]}") fmu="$FMU3"
  fi
  "$PACKAGER" fmu \
    --xml "$STAGE/modelDescription.xml" \
    --fmi-version "$version" \
    "${binaries[@]}" \
    --template docs/index.html.in \
    --licenses "$STAGE/licenses" \
    --reference-results "$REFERENCE" \
    --icon "$STAGE/icon" \
    ${FIGURES[@]+"${FIGURES[@]}"} \
    --out "$fmu"
  echo "package.sh: FMI $version.0: $fmu, platforms: $(printf '%s ' "${binaries[@]}" | sed 's/--binary //g; s/=[^ ]*//g')" >&2
  if [[ -z "$OUTPUT" ]]; then
    results="$OUT/reference-results/$version.0"
    rm -rf "$results"
    mkdir -p "$results"
    cp -r "$REFERENCE"/*/ "$results/"
    echo "package.sh: FMI $version.0 reference results: $results" >&2
  fi
done
echo "$FMU2"
