# How each platform's FMU library is built; sourced by package.sh and the
# platform tests. Each build_* function builds the cdylib of the FMU crate
# alone (`cargo rustc --crate-type cdylib`, which is what applies the release
# profile's LTO) and library_of prints where it lands.
#
# Needs ROOT and CARGO_TARGET_DIR. The cross builds use what scripts/setup.sh
# installs: cargo-zigbuild and ziglang in .venv (linking against glibc 2.17),
# Debian's Rust 1.96 with its sources (rustc-web, cargo-web, rust-web-src) to
# rebuild std for targets rustup has none for, mingw-w64, libclang for the
# bindings fmi-sys generates from the FMI headers for each target.

VENV="${VENV:-$ROOT/.venv}"

library_of() {
  case "$1" in
    host) echo "$CARGO_TARGET_DIR/release/libjiles_atherton.so" ;;
    linux64) echo "$CARGO_TARGET_DIR/x86_64-unknown-linux-gnu/release/libjiles_atherton.so" ;;
    win64) echo "$CARGO_TARGET_DIR/x86_64-pc-windows-gnu/release/jiles_atherton.dll" ;;
    aarch64-linux) echo "$CARGO_TARGET_DIR/aarch64-unknown-linux-gnu/release/libjiles_atherton.so" ;;
    *) echo "platforms.sh: unknown platform $1" >&2; return 2 ;;
  esac
}

# clang's own headers (stddef.h, mm_malloc.h, ...) for bindgen: libclang
# does not find them by itself for the mingw target.
clang_include() {
  local dirs=(/usr/lib/llvm-*/lib/clang/*/include)
  [[ -d "${dirs[-1]}" ]] || { echo "platforms.sh: no clang headers (install libclang-dev)" >&2; return 1; }
  printf '%s\n' "${dirs[@]}" | sort -V | tail -n1
}

need() {
  command -v "$1" >/dev/null || [[ -x "$1" ]] || {
    echo "platforms.sh: $1 is missing (scripts/setup.sh installs it)" >&2
    return 1
  }
}

# The rustup toolchain, for this machine only (its glibc).
build_host() {
  echo "==> host linux64 (this machine's glibc)" >&2
  cargo rustc --release --lib -p jiles-atherton --crate-type cdylib
}

# cargo-zigbuild, run from an empty directory: zig reports its header
# directories relative to the working directory when they lie below it, and
# cargo-zigbuild hands them to bindgen, which runs elsewhere (fmi-sys's build
# script), so from the repository they would not be found.
zigbuild() {
  need "$VENV/bin/cargo-zigbuild"
  local dir status=0
  dir="$(mktemp -d)"
  (cd "$dir" && PATH="$VENV/bin:$PATH" "$VENV/bin/cargo-zigbuild" "$1" \
    --manifest-path "$ROOT/Cargo.toml" "${@:2}") || status=$?
  rmdir "$dir"
  return "$status"
}

# x86_64 Linux against glibc 2.17: the rustup toolchain, linked by zig.
build_linux64() {
  echo "==> linux64 (x86_64-unknown-linux-gnu, glibc 2.17)" >&2
  zigbuild rustc --release --lib -p jiles-atherton --crate-type cdylib \
    --target x86_64-unknown-linux-gnu.2.17
}

# Environment of the std-rebuilding builds: Debian's cargo and rustc first
# (rustup's proxies would shadow them), unstable -Z flags allowed.
debian_rust() {
  need /usr/bin/rustc
  need /usr/bin/cargo
  [[ -d /usr/lib/rustlib/src/rust/library ]] || {
    echo "platforms.sh: Rust's std sources are missing (install rust-web-src)" >&2
    return 1
  }
  PATH="$VENV/bin:/usr/bin:$PATH" RUSTC=/usr/bin/rustc CARGO=/usr/bin/cargo RUSTC_BOOTSTRAP=1 "$@"
}

# x86_64 Windows: mingw-w64, with the C runtime and libgcc linked statically
# so that the DLL needs only system DLLs.
build_win64() {
  echo "==> win64 (x86_64-pc-windows-gnu)" >&2
  need x86_64-w64-mingw32-gcc
  local inc
  inc="$(clang_include)"
  debian_rust env \
    CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER="$ROOT/build_support/link/mingw-link.sh" \
    CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUSTFLAGS="-C target-feature=+crt-static" \
    BINDGEN_EXTRA_CLANG_ARGS_x86_64_pc_windows_gnu="-isystem $inc" \
    /usr/bin/cargo rustc --release --lib -p jiles-atherton --crate-type cdylib \
    -Zbuild-std=std,panic_unwind --target x86_64-pc-windows-gnu
}

# 64-bit ARM Linux against glibc 2.17: Debian's Rust rebuilding std, linked
# by zig.
build_aarch64_linux() {
  echo "==> aarch64-linux (aarch64-unknown-linux-gnu, glibc 2.17)" >&2
  debian_rust zigbuild rustc --release --lib -p jiles-atherton --crate-type cdylib \
    -Zbuild-std=std,panic_unwind --target aarch64-unknown-linux-gnu.2.17
}
