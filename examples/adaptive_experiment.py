#!/usr/bin/env python3
"""The adaptive compensator following a drifting actuator, through JilesAtherton.fmu in fmpy.

    .venv/bin/python examples/adaptive_experiment.py --fmu target/fmu/JilesAtherton.fmu --out results

  fig9_adaptive.png   the tracking error per period while the actuator's Ms falls by 5 % and its
                      a rises by 5 % over 60 periods, with and without adaptation, and the
                      estimates Ms_est, a_est against the actuator's parameters

with fig9_adaptive.csv, the data behind it. examples/paper_experiment.py calls fig9_adaptive.

Two FMU instances in co-simulation (docs/adaptive.md): at each communication step the
compensator receives u_d and M_meas, the actuator's M after the previous step plus Gaussian
sensor noise of 0.5 % of Ms (seeded), and its command v drives the actuator in the same step.
The actuator's drifting Ms and a are set as tunable parameters between steps. The compensator
without adaptation runs on the same demand and the same drifting actuator. Both inputs are
held over each step. The tracking error of a period is its largest |M - u_d| in % of the
amplitude.
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
import time

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fmu_instance import FmuFile  # noqa: E402

PAPER = dict(Ms=7.65e5, a=1.5e5, alpha=0.032, k=5000.0, c=0.18)
MS = PAPER["Ms"]
STEPS_PER_PERIOD = 1000  # 1 Hz demand
STEP = 1.0 / STEPS_PER_PERIOD
AMPLITUDE = 0.85 * MS
NOISE = 0.005 * MS  # standard deviation of the sensor noise on M_meas, A/m
PERIODS = 60  # the drift's duration, periods
DRIFT = dict(Ms=-0.05, a=0.05)  # relative change of the actuator's parameters over PERIODS
SEED = 2  # the noise's seed
FROM_PERIOD = 5  # the tracking goal holds after this many periods


def demand(periods: int, wave: str = "triangle") -> np.ndarray:
    """u_d of each step, the demand at its end h, 2h, ...: a 1 Hz triangle (0 first, rising)
    or sine."""
    t = np.arange(1, periods * STEPS_PER_PERIOD + 1) * STEP
    if wave == "sine":
        return AMPLITUDE * np.sin(2 * np.pi * t)
    ph = np.mod(t, 1.0)
    return AMPLITUDE * np.where(ph < 0.25, 4 * ph, np.where(ph < 0.75, 2 - 4 * ph, 4 * ph - 4))


def actuator_parameters(t: float) -> dict[str, float]:
    """The drifting actuator's Ms and a at time t."""
    x = min(t / PERIODS, 1.0)
    return {p: PAPER[p] * (1 + change * x) for p, change in DRIFT.items()}


def cosimulate(fmu: FmuFile, ud: np.ndarray, adapt: bool, seed: int = SEED) -> dict:
    """The compensator (adapting or not) driving the drifting actuator: per step the
    actuator's M after it, and the estimates and their standard deviations."""
    comp = fmu.instance("compensator", STEP, adapt=adapt)
    act = fmu.instance("actuator", STEP)
    rng = np.random.default_rng(seed)
    n = len(ud)
    out = {name: np.empty(n) for name in ("v", "M", "Ms_est", "a_est", "Ms_est_sd", "a_est_sd")}
    measured = act["M"]
    try:
        for i, target in enumerate(ud):
            comp.step(u_d=target, M_meas=measured + NOISE * rng.standard_normal())
            v = comp["v"]
            for p, value in actuator_parameters(i * STEP).items():
                act.set(p, value)
            act.step(H=v)
            measured = act["M"]
            out["v"][i], out["M"][i] = v, measured
            for name in ("Ms_est", "a_est", "Ms_est_sd", "a_est_sd"):
                out[name][i] = comp[name]
    finally:
        comp.free()
        act.free()
    return out


def per_period_error(M: np.ndarray, ud: np.ndarray) -> np.ndarray:
    """The largest |M - u_d| of each period, % of the amplitude."""
    return (np.abs(M - ud).reshape(-1, STEPS_PER_PERIOD).max(axis=1) / AMPLITUDE * 100)


def fig9_adaptive(fmu: FmuFile, out: str, wave: str = "triangle") -> list[tuple]:
    """Runs the drift with and without adaptation, writes fig9_adaptive.png and .csv; returns
    the summary rows (case, amplitude, max %, RMS % after the first FROM_PERIOD periods,
    note)."""
    ud = demand(PERIODS, wave)
    runs = {adapt: cosimulate(fmu, ud, adapt) for adapt in (False, True)}
    t = np.arange(len(ud)) * STEP
    truth = {p: np.array([actuator_parameters(x)[p] for x in t]) for p in DRIFT}
    errors = {adapt: per_period_error(r["M"], ud) for adapt, r in runs.items()}

    with open(os.path.join(out, "fig9_adaptive.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["t_s", "u_d_A_per_m", "Ms_actuator_A_per_m", "a_actuator_A_per_m",
                    "v_A_per_m", "M_A_per_m", "Ms_est_A_per_m", "a_est_A_per_m",
                    "Ms_est_sd_A_per_m", "a_est_sd_A_per_m", "v_without_A_per_m",
                    "M_without_A_per_m"])
        r, r0 = runs[True], runs[False]
        for row in zip(t, ud, truth["Ms"], truth["a"], r["v"], r["M"], r["Ms_est"], r["a_est"],
                       r["Ms_est_sd"], r["a_est_sd"], r0["v"], r0["M"]):
            w.writerow([f"{x:.10g}" for x in row])

    fig, (ax_e, ax_p) = plt.subplots(2, 1, figsize=(11, 8.5), sharex=True,
                                     constrained_layout=True)
    periods = np.arange(1, PERIODS + 1)
    rows = []
    for adapt, label, color in ((False, "without adaptation", "tab:red"),
                                (True, "with adaptation", "tab:blue")):
        e = errors[adapt]
        late = e[FROM_PERIOD:]
        ax_e.semilogy(periods, e, "o-", ms=3, lw=1.2, color=color,
                      label=f"{label}: after the first {FROM_PERIOD} periods at most {late.max():.3g} %")
        err_late = (runs[adapt]["M"] - ud)[FROM_PERIOD * STEPS_PER_PERIOD:] / AMPLITUDE * 100
        rows.append((f"drift, {wave}, {label}", AMPLITUDE, float(late.max()),
                     float(np.sqrt(np.mean(err_late**2))),
                     f"Ms -5 %, a +5 % over {PERIODS} periods; after the first {FROM_PERIOD}, "
                     f"the last period {e[-1]:.3g} %"))
    ax_e.axhline(0.5, color="0.5", ls="--", lw=1.0, label="goal 0.5 %")
    ax_e.set_ylabel("largest |M − u_d| of the period  [% of amplitude]")
    ax_e.set_title("(a) tracking error per period")
    ax_e.legend(loc="center right", fontsize=9)
    r = runs[True]
    for p, color in (("Ms", "tab:blue"), ("a", "tab:green")):
        rel = lambda x: (x / PAPER[p] - 1) * 100  # noqa: E731
        est, sd = r[f"{p}_est"], r[f"{p}_est_sd"]
        ax_p.plot(t, rel(truth[p]), color="black", lw=1.0, ls="--")
        ax_p.plot(t, rel(est), color=color, lw=1.4, label=f"{p}_est")
        ax_p.fill_between(t, rel(est - 2 * sd), rel(est + 2 * sd), color=color, alpha=0.2, lw=0,
                          label=f"{p}_est ± 2 {p}_est_sd")
    ax_p.plot([], [], color="black", lw=1.0, ls="--", label="the actuator's Ms and a")
    ax_p.set_ylim(-8, 8)  # the band starts at the prior's 10 %
    ax_p.set_ylabel("change from the nominal value  [%]")
    ax_p.set_xlabel("time  [s] = periods")
    ax_p.set_title("(b) the estimates against the actuator's parameters")
    ax_p.legend(loc="center left", fontsize=9)
    for ax in (ax_e, ax_p):
        ax.grid(alpha=0.3)
    fig.suptitle(
        f"Adaptive compensation of a drifting actuator: 1 Hz {wave} u_d of {AMPLITUDE / MS:.0%} "
        f"of Ms, {STEPS_PER_PERIOD} communication steps per period;\nthe actuator's Ms falls by "
        f"5 % and its a rises by 5 % over {PERIODS} periods; M_meas = the actuator's M plus "
        f"noise of {NOISE / MS:.1%} of Ms", fontsize=11)
    fig.savefig(os.path.join(out, "fig9_adaptive.png"), dpi=150)
    plt.close(fig)
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--fmu", default="target/fmu/JilesAtherton.fmu", help="path to JilesAtherton.fmu")
    p.add_argument("--out", default="results", help="folder for the figure and its CSV data")
    p.add_argument("--wave", choices=("triangle", "sine"), default="triangle")
    args = p.parse_args(argv)
    if not os.path.isfile(args.fmu):
        p.error(f"FMU not found: {args.fmu} (build it with ./package.sh)")
    os.makedirs(args.out, exist_ok=True)
    start = time.perf_counter()
    fmu = FmuFile(args.fmu)
    try:
        rows = fig9_adaptive(fmu, args.out, args.wave)
    finally:
        fmu.cleanup()
    problems = [x for x in fmu.log if x[1] != "OK"]
    print(f"FMU log: {len(problems)} warnings or errors")
    for case, _, max_err, rms_err, note in rows:
        print(f"{case}: max {max_err:.3g} %, RMS {rms_err:.3g} % ({note})")
    print(f"fig9_adaptive.png in {os.path.abspath(args.out)}; {time.perf_counter() - start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
