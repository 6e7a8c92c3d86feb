"""Write the reference results in the fmi-cross-check layout from the
independent reference implementation (reference.py), not from the FMU: one
folder per run under cross_check/, each with

    JilesAtherton_in.csv     the inputs on the communication grid: time, u_d,
                             H, and a tunable parameter where the run changes
                             one (a repeated time stamp is the instant of the
                             change: the first row holds the old value, the
                             second the new one)
    JilesAtherton_ref.csv    time, v, M: the reference outputs
    JilesAtherton_ref.opt    StepSize, StartTime, StopTime, RelTol
    JilesAtherton_start.csv  name, value: start values that differ from the
                             model description's (only where a run has any)
    ReadMe.txt               what the run checks (first line) and how

Every run communicates every 1 ms for 1 s; the FMU's outputs after the step
from t_j are the operators at the inputs of t_j (held inputs), so the row at
t_{j+1} belongs to the input row at t_j, and row 0 is the state after
initialization at t = 0. StopTime is 1 s so that fmpy's cross-check runner,
which derives the output interval from the default experiment (1 ms) and
doubles it while there would be more than 1000 intervals, communicates every
1 ms. package.sh ships the runs in both FMUs under
documentation/reference-results/.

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
#: the agreement a correct importer reaches, per sample, in every run
TOLERANCE = 1e-6 * R.PAPER["Ms"]

T = np.arange(int(round(STOP / STEP)) + 1) * STEP
ZERO = np.zeros_like(T)
#: where parameter_change changes k and c, and their values after it
CHANGE_AT = 0.5
CHANGED = dict(k=8000.0, c=0.25)


def _path(knots):
    return np.interp(T, np.linspace(0.0, STOP, len(knots)), knots)


def triangle():
    x = T % 1.0
    return 6e5 * np.where(x < 0.25, 4 * x, np.where(x < 0.75, 2 - 4 * x, 4 * x - 4))


def minor_loops():
    knots_t = np.array([0.0, 0.125, 0.3, 0.45, 0.55, 0.65, 0.75, 0.8, 0.85, 1.0])
    knots_H = np.array([0.0, 2.5e5, -1e5, 1.5e5, -5e4, 1e5, 0.0, 6e4, 2e4, -2.5e5])
    return np.interp(T, knots_t, knots_H)


def _held(outputs):
    """Rows of the held-input semantics: 0 after initialization, then the
    operator after each input sample but the last."""
    return np.r_[0.0, outputs]


def run_forward():
    H = minor_loops()
    M = R.forward(H[:-1], R.PAPER, "ising")
    return dict(u_d=ZERO, H=H), dict(v=ZERO, M=_held(M)), {}


def run_compensator():
    u = _path([0.0, 5e5, -2e5, 3e5, -1e5, 2e5, 0.0, 4e5, -5.5e5])
    v, _ = R.inverse(u[:-1], R.PAPER, "ising")
    return dict(u_d=u, H=ZERO), dict(v=_held(v), M=ZERO), {}


def run_series():
    u = triangle()
    v, _ = R.inverse(u[:-1], R.PAPER, "ising")
    M = R.forward(v, R.PAPER, "ising")
    return dict(u_d=u, H=ZERO), dict(v=_held(v), M=_held(M)), {"series": "true"}


def run_parameter_change():
    H = _path([0.0, 3e5, -3e5, 3e5])
    fm = R.ForwardModel(R.PAPER, "ising")
    M = []
    for t, h in zip(T[:-1], H[:-1]):
        if abs(t - CHANGE_AT) < STEP / 2:
            fm.set_params(**CHANGED)
        M.append(fm.step(h))
    k = np.where(T < CHANGE_AT - STEP / 2, R.PAPER["k"], CHANGED["k"])
    c = np.where(T < CHANGE_AT - STEP / 2, R.PAPER["c"], CHANGED["c"])
    return dict(u_d=ZERO, H=H, k=k, c=c), dict(v=ZERO, M=_held(np.array(M))), {}


#: name: (what it checks, its inputs and outputs)
RUNS = {
    "forward_minor_loops": (
        "The actuator N (H -> M) along a field path with nested minor loops (Ising curve, the "
        "default parameters).", run_forward),
    "compensator": (
        "The compensator N^-1 (u_d -> v) along a desired magnetization with minor loops.",
        run_compensator),
    "series": (
        "Series mode (start value series = true): the compensator drives the actuator inside the "
        "FMU, M follows u_d of the step before.", run_series),
    "parameter_change": (
        f"The tunable parameters k and c changed at t = {CHANGE_AT:g} s "
        f"(k {R.PAPER['k']:g} -> {CHANGED['k']:g} A/m, c {R.PAPER['c']:g} -> {CHANGED['c']:g}) "
        "on a major loop of the actuator; the hysteresis state carries over.", run_parameter_change),
}


def rows(columns, duplicate_at=None):
    """The CSV rows of `columns` (time first); a row at `duplicate_at` is
    written twice, with the values before and after it."""
    names = list(columns)
    out = []
    for j, t in enumerate(T):
        row = [columns[n][j] for n in names]
        if duplicate_at is not None and abs(t - duplicate_at) < STEP / 2 and j > 0:
            before = [columns[n][j - 1] if n in ("k", "c") else columns[n][j] for n in names]
            out.append([t] + before)
        out.append([t] + row)
    return names, out


def write_csv(path: Path, names, table):
    with open(path, "w") as f:
        f.write(",".join(f'"{n}"' for n in ["time"] + names) + "\n")
        for row in table:
            f.write(",".join(repr(float(x)) for x in row) + "\n")


def readme(name, what, start, inputs):
    lines = [what, ""]
    lines.append(f"Inputs (JilesAtherton_in.csv): {', '.join(inputs)}; outputs to compare "
                 "(JilesAtherton_ref.csv): v, M.")
    if start:
        lines.append("Start values (JilesAtherton_start.csv): "
                     + ", ".join(f"{k} = {v}" for k, v in start.items())
                     + "; set them before initialization.")
    if "k" in inputs:
        lines.append("k and c are tunable parameters: set them as inputs at each communication point; "
                     "the repeated time stamp is the instant of the change.")
    lines += [
        f"Communication step {STEP:g} s from 0 to {STOP:g} s, inputs held over each step: the output "
        "row at t + h answers the input row at t.",
        f"A correct importer agrees with every sample within {TOLERANCE:g} A/m (1e-6 Ms); the FMU's own "
        "runs through FMPy agree far closer.",
        "Generated from the independent Python reference of the model (tests/python/reference.py of "
        "the source repository), not from the FMU.",
    ]
    return "\n".join(lines) + "\n"


def write(outdir: Path):
    for name, (what, run) in RUNS.items():
        d = outdir / name
        d.mkdir(parents=True, exist_ok=True)
        inputs, outputs, start = run()
        names, table = rows(inputs, CHANGE_AT if "k" in inputs else None)
        write_csv(d / f"{NAME}_in.csv", names, table)
        names, table = rows(outputs)
        write_csv(d / f"{NAME}_ref.csv", names, table)
        (d / f"{NAME}_ref.opt").write_text(
            f"StepSize,{STEP:g}\nStartTime,0\nStopTime,{STOP:g}\nRelTol,{RELTOL:g}\n")
        start_file = d / f"{NAME}_start.csv"
        if start:
            start_file.write_text('"name","value"\n' + "".join(f"{k},{v}\n" for k, v in start.items()))
        elif start_file.exists():
            start_file.unlink()
        (d / "ReadMe.txt").write_text(readme(name, what, start, list(inputs)))


if __name__ == "__main__":
    write(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE / "cross_check")
