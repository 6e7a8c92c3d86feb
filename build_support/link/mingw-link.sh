#!/usr/bin/env bash
# Linker for the shipped win64 DLL: x86_64-w64-mingw32-gcc, with the export
# list that rustc writes (a .def file) reduced to the FMI functions. rustc
# exports every #[no_mangle] function of every crate it links, and fmi-sys,
# whose bindings the FMU's types come from, has one that is not ours
# (callback_log); on Windows only the .def file decides, so it is filtered.
set -euo pipefail
filtered=0
for arg in "$@"; do
  def="${arg#-Wl,}"  # rustc passes it as -Wl,PATH.def
  if [[ "$def" == *.def && -f "$def" ]]; then
    # Keep the header lines (LIBRARY, EXPORTS) and the fmi2*/fmi3* names
    # (written quoted or not).
    awk '/^[[:space:]]*(LIBRARY|EXPORTS)/ || /^[[:space:]]*"?fmi[23][A-Za-z]/' "$def" > "$def.fmi"
    mv "$def.fmi" "$def"
    filtered=1
  fi
done
# A DLL link without an export list would be a change in rustc worth knowing.
if [[ "$filtered" == 0 ]] && printf '%s\n' "$@" | grep -qx -- '-shared'; then
  echo "mingw-link.sh: no .def export list among the arguments of a DLL link" >&2
  exit 1
fi
exec "${MINGW_GCC:-x86_64-w64-mingw32-gcc}" "$@"
