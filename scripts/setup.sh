#!/usr/bin/env bash
# Prepare a machine for building and testing the project.
#
#  1. As root: install the Debian packages the project needs (apt-get),
#     running `apt-get update` only when something is missing.
#  2. Create the Python virtual environment .venv in the repository root
#     (if missing) and install tests/python/requirements.txt,
#     build_support/requirements.txt and examples/study/driver/requirements.txt
#     into it, skipped when the same requirements were already installed.
#  3. Build the study's native driver (examples/study/driver/, Rust and PyO3)
#     with maturin and install it into .venv, skipped when its sources, its
#     lock file, the interpreter and the tools are the same as at the last
#     build (cargo's build in target/study-driver/ is incremental too).
#
# Idempotent, and fast when everything is already in place. Works from any
# working directory. Environment:
#   PYTHON=python3.11   interpreter used to create the venv (default: python3)
#   SETUP_SKIP_APT=1    do not touch Debian packages
#
# Then, for example:  .venv/bin/python -m pytest tests/python
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

PYTHON="${PYTHON:-python3}"
VENV="$ROOT/.venv"
REQS=("$ROOT/tests/python/requirements.txt" "$ROOT/build_support/requirements.txt"
      "$ROOT/examples/study/driver/requirements.txt")
STAMP="$VENV/.requirements.sha256"

# ---------------------------------------------------------------- Debian
# libtbb12: runtime of ecospy's native library
# valgrind: memory checks of the FMU shared library
# gcc:      C compiler (linker for Rust, C test harnesses)
# unzip:    the C harness takes the library out of the packaged FMU
# libclang-dev: bindgen, which generates the FMI types from the standard's
#           headers (fmi-sys) for every target
# rustc-web, cargo-web, rust-web-src: Rust 1.96 with the sources of its std,
#           rebuilt for the cross targets (package.sh, -Zbuild-std)
# mingw-w64: the win64 linker and C runtime; wine64 runs the win64 tests
# gcc-aarch64-linux-gnu, libc6-dev-arm64-cross: the aarch64 C harness and
#           headers; qemu-user-static runs it
DEB_PACKAGES=(libtbb12 valgrind gcc unzip libclang-dev rustc-web cargo-web rust-web-src
              mingw-w64 wine64 gcc-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user-static)

deb_installed() {
    dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"
}

# A Debian-packaged python3 needs python3-venv for `python3 -m venv`.
if ! "$PYTHON" -c 'import venv, ensurepip' >/dev/null 2>&1; then
    DEB_PACKAGES+=(python3-venv)
fi

if [[ "${SETUP_SKIP_APT:-0}" != 1 ]]; then
    missing=()
    for p in "${DEB_PACKAGES[@]}"; do
        deb_installed "$p" || missing+=("$p")
    done
    if ((${#missing[@]})); then
        if [[ "$(id -u)" -eq 0 ]] && command -v apt-get >/dev/null 2>&1; then
            echo "setup: installing Debian packages: ${missing[*]}"
            export DEBIAN_FRONTEND=noninteractive
            apt-get update -qq
            apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
            echo "setup: installed ${missing[*]}"
        else
            echo "setup: WARNING: missing Debian packages (need root and apt-get to install): ${missing[*]}" >&2
        fi
    fi
fi

# ---------------------------------------------------------------- Python
if ! "$VENV/bin/python" -c '' >/dev/null 2>&1; then
    echo "setup: creating virtual environment $VENV"
    "$PYTHON" -m venv --clear "$VENV"
fi

# The stamp records what was installed: the requirements and the interpreter.
want="$( (cat "${REQS[@]}"; "$VENV/bin/python" -VV) | sha256sum | cut -d' ' -f1)"
have="$(cat "$STAMP" 2>/dev/null || true)"
if [[ "$want" != "$have" ]]; then
    echo "setup: installing Python packages from ${REQS[*]#"$ROOT/"}"
    "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check \
        --no-input "${REQS[@]/#/-r}"
    echo "$want" > "$STAMP"
    echo "setup: Python packages installed"
else
    echo "setup: Python packages up to date"
fi

# ---------------------------------------------------------------- the study's native driver
DRIVER="$ROOT/examples/study/driver"
DRIVER_TARGET="$ROOT/target/study-driver"
DRIVER_STAMP="$VENV/.study-driver.sha256"
# The stamp records what was built: the crate's sources and lock file, the
# interpreter, maturin and cargo.
want="$( (cd "$DRIVER" && cat Cargo.toml Cargo.lock pyproject.toml $(find src -name '*.rs' | sort)
          "$VENV/bin/python" -VV; "$VENV/bin/maturin" --version; cargo --version) \
        | sha256sum | cut -d' ' -f1)"
have="$(cat "$DRIVER_STAMP" 2>/dev/null || true)"
if [[ "$want" != "$have" ]] || ! "$VENV/bin/python" -c 'import ja_study_driver' >/dev/null 2>&1; then
    echo "setup: building the study's native driver (examples/study/driver)"
    rm -rf "$DRIVER_TARGET/wheels"
    "$VENV/bin/maturin" build --quiet --release --locked -m "$DRIVER/Cargo.toml" \
        --target-dir "$DRIVER_TARGET" -o "$DRIVER_TARGET/wheels" -i "$VENV/bin/python"
    "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --no-input \
        --no-deps --force-reinstall "$DRIVER_TARGET"/wheels/ja_study_driver-*.whl
    echo "$want" > "$DRIVER_STAMP"
    echo "setup: study driver installed"
else
    echo "setup: study driver up to date"
fi
