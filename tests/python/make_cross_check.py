"""Write a result set in the fmi-cross-check layout from the reference
implementation (reference.py), not from the FMU:

    cross_check/JilesAtherton_ref.opt   StepSize, StartTime, StopTime, RelTol
    cross_check/JilesAtherton_in.csv    time, u_d, H (the inputs, on the step grid)
    cross_check/JilesAtherton_ref.csv   time, v, M

Inputs: u_d is a 1 Hz triangle of amplitude 6e5 A/m; H is a field path with
nested minor loops (peaks 2.5e5, -1e5, 1.5e5, ... A/m), both sampled at 1 kHz.
The reference follows the FMU's held-input semantics: the row at t_{j+1} is
the operator at the input sample of t_j (row 0: after initialization at
t = 0). StopTime is 1 s so that fmpy's cross-check runner, which derives the
output interval from the default experiment (1 ms) and doubles it while
there would be more than 1000 intervals, communicates every 1 ms.

Usage: python tests/python/make_cross_check.py [output directory]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import reference as R  # noqa: E402

NAME = "JilesAtherton"
STEP = 1e-3
STOP = 1.0
RELTOL = 1e-6


def inputs():
    t = np.arange(int(round(STOP / STEP)) + 1) * STEP
    x = t % 1.0
    u_d = 6e5 * np.where(x < 0.25, 4 * x, np.where(x < 0.75, 2 - 4 * x, 4 * x - 4))
    knots_t = np.array([0.0, 0.125, 0.3, 0.45, 0.55, 0.65, 0.75, 0.8, 0.85, 1.0])
    knots_H = np.array([0.0, 2.5e5, -1e5, 1.5e5, -5e4, 1e5, 0.0, 6e4, 2e4, -2.5e5])
    H = np.interp(t, knots_t, knots_H)
    return t, u_d, H


def reference_outputs(u_d, H):
    v, _ = R.inverse(u_d[:-1], R.PAPER, "ising")
    M = R.forward(H[:-1], R.PAPER, "ising")
    return np.r_[0.0, v], np.r_[0.0, M]


def write(outdir: Path):
    outdir.mkdir(parents=True, exist_ok=True)
    t, u_d, H = inputs()
    v, M = reference_outputs(u_d, H)
    (outdir / f"{NAME}_ref.opt").write_text(
        f"StepSize,{STEP:g}\nStartTime,0\nStopTime,{STOP:g}\nRelTol,{RELTOL:g}\n")
    with open(outdir / f"{NAME}_in.csv", "w") as f:
        f.write('"time","u_d","H"\n')
        for row in zip(t, u_d, H):
            f.write(",".join(repr(float(x)) for x in row) + "\n")
    with open(outdir / f"{NAME}_ref.csv", "w") as f:
        f.write('"time","v","M"\n')
        for row in zip(t, v, M):
            f.write(",".join(repr(float(x)) for x in row) + "\n")


if __name__ == "__main__":
    write(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE / "cross_check")
