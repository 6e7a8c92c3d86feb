#!/usr/bin/env bash
# The FMU in FMPy under valgrind: instantiate/step/state/free cycles
# (tests/abuse/fmpy_cycles.py). Python itself is noisy under valgrind, so only
# errors and leaks whose stack passes through JilesAtherton.so count; the
# script fails if there is any.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
FMU="${1:-$ROOT/target/fmu/JilesAtherton.fmu}"
CYCLES="${2:-200}"
OUT="$(mktemp -d)"
trap 'rm -rf "$OUT"' EXIT
PYTHONMALLOC=malloc valgrind --xml=yes --xml-file="$OUT/vg.xml" --leak-check=full \
    --show-leak-kinds=definite,indirect --errors-for-leak-kinds=definite,indirect \
    "$ROOT/.venv/bin/python" "$ROOT/tests/abuse/fmpy_cycles.py" "$FMU" "$CYCLES" >/dev/null
"$ROOT/.venv/bin/python" - "$OUT/vg.xml" "$CYCLES" <<'PY'
import sys
import xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
errors = root.findall("error")
ours = [e for e in errors
        if any("JilesAtherton" in (f.findtext("obj") or "") for f in e.iter("frame"))]
print(f"valgrind: {sys.argv[2]} FMU cycles in FMPy; {len(errors)} reports in all, "
      f"{len(ours)} with JilesAtherton.so on the stack")
for e in ours:
    print(" ", e.findtext("kind"), e.findtext("what") or e.findtext("xwhat/text"))
sys.exit(1 if ours else 0)
PY
