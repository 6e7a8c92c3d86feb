#!/usr/bin/env python3
"""The paper's inverse-compensation experiment, run through JilesAtherton.fmu in fmpy.

    .venv/bin/python examples/paper_experiment.py --fmu target/fmu/JilesAtherton.fmu --out results

Reproduces, with the paper's Terfenol-D parameters (Ms = 7.65e5 A/m, a = 1.5e5 A/m,
alpha = 0.032, k = 5000 A/m, c = 0.18, Ising anhysteretic):

  fig4_loops.png           M-H: virgin curve, major loop, Ising and Langevin anhysteretic curves
  fig5_compensation.png    1 Hz triangular u_d through compensator -> actuator: exact parameters,
                           +-10 % mismatch in k and a, and no compensation (best linear gain)
  fig6_field_limits.png    prescribed field v vs. the field an amplifier with magnitude and
                           slew-rate limits delivers, and the resulting tracking error
  fig7_linear_control.png  a PI controller (with plant-inverse feedforward) designed for a
                           linear plant, through the compensated and the bare actuator
  fig8_dynamic.png         the compensator at 1, 100 and 1000 Hz on an actuator with eddy-current
                           and excess fields: static compensator against the dynamic one

with a CSV of the data behind each figure, summary.csv, and a summary table on stdout.

Everything hysteretic is computed by the FMU: the compensator (input u_d, output v) and the
actuator (input H, output M) are separate FMU instances connected in the same communication
step (set the compensator's u_d, step, read v, set the actuator's H, step, read M). Inputs move
linearly over each step (fmi2SetRealInputDerivatives). The amplifier, the linear-gain fit, the
plant and the controller are plain Python around the FMU.
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
import time
from collections import Counter
from dataclasses import dataclass

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fmu_instance import FmuFile  # noqa: E402

# ----------------------------------------------------------------------------- settings
PAPER = dict(Ms=7.65e5, a=1.5e5, alpha=0.032, k=5000.0, c=0.18)
MS = PAPER["Ms"]
STEP = 1e-3  # communication step, s (250 steps per quarter period of a 1 Hz triangle)

LOOP_FIELD = 3.0e5  # amplitude of the M-H loop, A/m
ANHYSTERETIC_C = 0.99999  # c -> 1 makes M = c*Man + (1-c)*Mirr follow Man

UD_AMPLITUDE = 6.5e5  # 1 Hz triangular u_d, A/m (85 % of Ms)
UD_PERIOD = 1.0  # s
RUN_TIME = 2.0  # s: virgin quarter period, then the periodic loop
MISMATCH = 0.10  # relative error of the actuator's k and a against the compensator's

AMP_LIMIT = 1.3e5  # amplifier magnitude limit, A/m
AMP_SLEW = 2.0e6  # amplifier slew-rate limit, A/m per s
SMALL_AMPLITUDE = 5.0e5  # limited u_d for the amplifier experiment, A/m

PLANT_TAU = 0.02  # first-order plant y' = (u - y)/tau, s
CLOSED_LOOP_TAU = 0.02  # designed closed-loop time constant, s
CONTROL_LIMIT = 7.0e5  # controller output limit (|u| the actuator is asked for), A/m
REF_AMPLITUDE = 6.0e5  # reference amplitude for the control experiment, A/m

# The dynamic field of fig8: a Terfenol-D rod of laminae (conductivity of Terfenol-D, the
# thickness of a 12.7 mm rod's four laminae) and an excess-loss coefficient for illustration.
DYNAMIC = dict(sigma=1.7e6, d=3.2e-3, k_exc=20.0)
FREQUENCIES = (1.0, 100.0, 1000.0)  # Hz, fig8
STEPS_PER_PERIOD = 1000  # fig8: the communication step scales with the period

COLORS = dict(ref="black", exact="tab:blue", plus="tab:orange", minus="tab:green",
              uncomp="tab:red", amp="tab:red", bare="tab:red", lin="0.55")


# ----------------------------------------------------------------------------- signals
def time_axis(duration: float) -> np.ndarray:
    """Communication points after t = 0: h, 2h, ..., duration."""
    n = int(round(duration / STEP))
    return np.arange(1, n + 1) * STEP


def triangle(t: np.ndarray, amplitude: float, period: float = UD_PERIOD) -> np.ndarray:
    """Triangle starting at 0 and rising: 0 -> A -> -A -> 0 per period."""
    ph = np.mod(t / period, 1.0)
    return amplitude * np.where(ph < 0.25, 4 * ph, np.where(ph < 0.75, 2 - 4 * ph, 4 * ph - 4))


SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def sci(x: float, digits: int = 2) -> str:
    """Number for a plot label: 6.5·10⁵ rather than 6.5e+05."""
    if x == 0:
        return "0"
    exp = int(np.floor(np.log10(abs(x))))
    if -2 <= exp < 4:
        return f"{round(x, digits - 1 - exp):g}"
    mant = f"{x / 10**exp:.{digits}g}"
    power = "10" + str(exp).translate(SUPERSCRIPT)
    return power if mant == "1" else f"{mant}·{power}"


def error_axis(ax, errors_pct: list[np.ndarray], what: str = "error") -> float:
    """Scale factor for plotting errors in % so tiny errors get an explicit unit."""
    peak = max(float(np.max(np.abs(e))) for e in errors_pct)
    exp = int(np.floor(np.log10(peak))) if peak > 0 else 0
    if exp >= -2:
        ax.set_ylabel(f"{what}  [% of amplitude]")
        return 1.0
    ax.set_ylabel(f"{what}  [10{str(exp).translate(SUPERSCRIPT)} % of amplitude]")
    return 10.0**-exp


def legend_headroom(ax, fraction: float = 0.4, **legend) -> None:
    """Extend the y range upwards so a legend at the top does not cover the curves."""
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + fraction * (hi - lo))
    ax.legend(loc="upper right", **legend)


def percent_errors(y: np.ndarray, ref: np.ndarray, amplitude: float) -> tuple[float, float]:
    """(max, RMS) of |y - ref| in percent of amplitude."""
    e = (np.asarray(y) - np.asarray(ref)) / amplitude * 100.0
    return float(np.max(np.abs(e))), float(np.sqrt(np.mean(e**2)))


def write_csv(path: str, columns: dict[str, np.ndarray]) -> None:
    names = list(columns)
    data = [np.asarray(columns[n]) for n in names]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for row in zip(*data):
            w.writerow([x if isinstance(x, str) else f"{x:.10g}" for x in row])


@dataclass
class Row:
    """One line of the summary table."""

    figure: str
    case: str
    amplitude: float
    max_err: float
    rms_err: float
    note: str = ""


# ----------------------------------------------------------------------------- FMU runs
def drive_actuator(fmu: FmuFile, field: np.ndarray, name: str = "actuator",
                   with_start: bool = False, **params) -> np.ndarray:
    """Actuator alone: field H(t) in, magnetization M(t) out (after each step).

    with_start: also return the output at t = 0 (before the first step) in front.
    """
    act = fmu.instance(name, STEP, **params)
    try:
        out = np.empty(len(field))
        start = act["M"]
        for i, H in enumerate(field):
            act.step(H=H, ramp=True)
            out[i] = act["M"]
        return np.concatenate([[start], out]) if with_start else out
    finally:
        act.free()


class Amplifier:
    """Power amplifier between compensator and actuator: magnitude and slew-rate limit."""

    def __init__(self, limit: float, slew: float):
        self.limit, self.slew, self.out = limit, slew, 0.0

    def __call__(self, command: float) -> float:
        dmax = self.slew * STEP
        self.out = float(np.clip(self.out + np.clip(command - self.out, -dmax, dmax),
                                 -self.limit, self.limit))
        return self.out


def compensated(fmu: FmuFile, ud: np.ndarray, actuator_params: dict | None = None,
                amplifier: Amplifier | None = None, compensator_params: dict | None = None,
                step: float = STEP) -> dict[str, np.ndarray]:
    """u_d -> compensator (paper parameters) -> [amplifier] -> actuator -> u.

    Two FMU instances, connected in the same communication step.
    """
    comp = fmu.instance("compensator", step, **(compensator_params or {}))
    act = fmu.instance("actuator", step, **(actuator_params or {}))
    v, H, u = (np.empty(len(ud)) for _ in range(3))
    try:
        for i, target in enumerate(ud):
            comp.step(u_d=target, ramp=True)
            v[i] = comp["v"]
            H[i] = amplifier(v[i]) if amplifier else v[i]
            act.step(H=H[i], ramp=True)
            u[i] = act["M"]
    finally:
        comp.free()
        act.free()
    return dict(v=v, H=H, u=u)


def series_mode(fmu: FmuFile, ud: np.ndarray, step: float = STEP, **params) -> np.ndarray:
    """The same exact chain inside one instance (series = true)."""
    x = fmu.instance("series", step, series=True, **params)
    try:
        out = np.empty(len(ud))
        for i, target in enumerate(ud):
            x.step(u_d=target, ramp=True)
            out[i] = x["M"]
        return out
    finally:
        x.free()


# ----------------------------------------------------------------------------- figure 4
def fig4_loops(fmu: FmuFile, out: str) -> list[str]:
    t = time_axis(2.0)
    H = triangle(t, LOOP_FIELD)
    M = {name: drive_actuator(fmu, H, with_start=True, anhysteretic=code)
         for name, code in (("Ising", 1), ("Langevin", 2))}
    Man = {name: drive_actuator(fmu, H, with_start=True, anhysteretic=code, c=ANHYSTERETIC_C)
           for name, code in (("Ising", 1), ("Langevin", 2))}
    t, H = np.concatenate([[0.0], t]), np.concatenate([[0.0], H])  # include the start point
    virgin = t <= 0.25 + 1e-12
    loop = t >= 1.0 - 1e-12  # second period: the periodic major loop
    branch = np.where(virgin, "virgin", np.where(loop, "major loop", "first cycle"))
    write_csv(os.path.join(out, "fig4_loops.csv"), {
        "t_s": t, "H_A_per_m": H, "branch": branch,
        "M_Ising_A_per_m": M["Ising"], "M_Langevin_A_per_m": M["Langevin"],
        "Man_Ising_A_per_m": Man["Ising"], "Man_Langevin_A_per_m": Man["Langevin"]})

    facts, loop_data = [], {}
    desc = (t >= 1.25 - 1e-12) & (t <= 1.75 + 1e-12)  # descending branch, +3e5 -> -3e5 A/m
    for name in ("Ising", "Langevin"):
        Hd, Md = H[desc][::-1], M[name][desc][::-1]  # increasing H for interpolation
        remanence = float(np.interp(0.0, Hd, Md))
        coercive = float(np.interp(0.0, Md, Hd))
        loop_data[name] = (remanence, coercive)
        facts.append(f"{name}: M(H = {LOOP_FIELD:.3g} A/m) = {np.max(M[name]):.4g} A/m "
                     f"({np.max(M[name]) / MS:.1%} of Ms), remanence {remanence:.4g} A/m, "
                     f"coercive field {abs(coercive):.4g} A/m")

    fig, axes = plt.subplots(1, 3, figsize=(15, 5.2), constrained_layout=True)
    s = 1e-5  # plot in 1e5 A/m
    loop_idx = np.where(loop)[0]
    for ax, name in zip(axes[:2], ("Ising", "Langevin")):
        ax.plot(H[loop_idx] * s, M[name][loop_idx] * s, color="tab:blue", lw=1.6,
                label=f"major loop (±{sci(LOOP_FIELD)} A/m)")
        ax.plot(H[virgin] * s, M[name][virgin] * s, color="tab:orange", lw=1.6, ls="--",
                label="virgin curve from M = 0")
        ax.plot(H[loop_idx] * s, Man["Ising"][loop_idx] * s, color="black", lw=1.1, ls=":",
                label="anhysteretic, Ising (eq. 2)", zorder=3)
        ax.plot(H[loop_idx] * s, Man["Langevin"][loop_idx] * s, color="tab:purple", lw=1.1,
                ls="-.", label="anhysteretic, Langevin (eq. 1)", zorder=3)
        ax.axhline(MS * s, color="0.6", lw=0.8)
        ax.axhline(-MS * s, color="0.6", lw=0.8)
        ax.text(-2.9, MS * s * 0.93, "±Ms", color="0.4", fontsize=9, va="top")
        ax.set_title("(a) Ising anhysteretic: the paper's model" if name == "Ising" else
                     "(b) same parameters, Langevin anhysteretic")
        ax.set_xlabel("applied field H  [10⁵ A/m]")
        ax.set_ylabel("magnetization M  [10⁵ A/m]")
        ax.set_xlim(-3.1, 3.1)
        ax.set_ylim(-8.2, 8.2)
        ax.grid(alpha=0.3)
        ax.legend(loc="lower right", fontsize=9)
    ax = axes[2]
    ax.plot(H[loop_idx] * 1e-3, M["Ising"][loop_idx] * s, color="tab:blue", lw=2, label="major loop")
    ax.plot(H[virgin] * 1e-3, M["Ising"][virgin] * s, color="tab:orange", lw=2, ls="--",
            label="virgin curve")
    ax.plot(H[loop_idx] * 1e-3, Man["Ising"][loop_idx] * s, color="black", lw=1, ls=":",
            label="anhysteretic, Ising")
    ax.set_xlim(-20, 20)
    ax.set_ylim(-1.2, 1.2)
    rem, coer = loop_data["Ising"]
    ax.text(0.03, 0.97, f"major loop: remanence {sci(abs(rem), 3)} A/m,\n"
            f"coercive field {sci(abs(coer), 3)} A/m", transform=ax.transAxes, va="top",
            fontsize=9, bbox=dict(boxstyle="round", fc="white", ec="0.7"))
    ax.set_title("(c) detail of (a) near the origin")
    ax.set_xlabel("applied field H  [10³ A/m]")
    ax.set_ylabel("magnetization M  [10⁵ A/m]")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=9)
    fig.suptitle("Jiles-Atherton model (paper Fig. 4, model only), paper parameters Ms = 7.65·10⁵ A/m, "
                 "a = 1.5·10⁵ A/m, α = 0.032, k = 5000 A/m, c = 0.18:\n"
                 f"the actuator FMU driven by a ±{sci(LOOP_FIELD)} A/m triangular field from the "
                 "demagnetized state; "
                 f"anhysteretic curves computed by the same FMU with c = {ANHYSTERETIC_C} "
                 "(M = c·Man + (1−c)·Mirr → Man)", fontsize=11)
    fig.savefig(os.path.join(out, "fig4_loops.png"), dpi=150)
    plt.close(fig)

    return facts


# ----------------------------------------------------------------------------- figure 5
def fit_linear_gain(fmu: FmuFile, field_amplitude: float) -> tuple[float, np.ndarray, np.ndarray]:
    """Least-squares gain u ~ g*H of the bare actuator on a 1 Hz triangular field."""
    t = time_axis(RUN_TIME)
    H = triangle(t, field_amplitude)
    M = drive_actuator(fmu, H, name="gain-fit")
    return float(H @ M / (H @ H)), H, M


def fig5_compensation(fmu: FmuFile, out: str) -> tuple[list[Row], float]:
    t = time_axis(RUN_TIME)
    ud = triangle(t, UD_AMPLITUDE)
    A = UD_AMPLITUDE

    exact = compensated(fmu, ud)
    u_series = series_mode(fmu, ud)
    plus = dict(k=PAPER["k"] * (1 + MISMATCH), a=PAPER["a"] * (1 + MISMATCH))
    minus = dict(k=PAPER["k"] * (1 - MISMATCH), a=PAPER["a"] * (1 - MISMATCH))
    mis_p = compensated(fmu, ud, plus)
    mis_m = compensated(fmu, ud, minus)
    field_amplitude = float(np.max(np.abs(exact["v"])))
    g, H_fit, u_fit = fit_linear_gain(fmu, field_amplitude)
    H_unc = ud / g
    u_unc = drive_actuator(fmu, H_unc, name="uncompensated")

    write_csv(os.path.join(out, "fig5_compensation.csv"), {
        "t_s": t, "u_d_A_per_m": ud,
        "v_exact_A_per_m": exact["v"], "u_exact_A_per_m": exact["u"],
        "u_exact_series_A_per_m": u_series,
        "v_mismatch_plus10_A_per_m": mis_p["v"], "u_mismatch_plus10_A_per_m": mis_p["u"],
        "v_mismatch_minus10_A_per_m": mis_m["v"], "u_mismatch_minus10_A_per_m": mis_m["u"],
        "H_uncompensated_A_per_m": H_unc, "u_uncompensated_A_per_m": u_unc,
        "H_gain_fit_A_per_m": H_fit, "u_gain_fit_A_per_m": u_fit})

    cases = [
        ("(a) exact parameters", [("u, actuator = compensator", exact["u"], COLORS["exact"], "-")]),
        (f"(b) actuator k, a off by ±{MISMATCH:.0%}",
         [(f"u, actuator k, a +{MISMATCH:.0%}", mis_p["u"], COLORS["plus"], "-"),
          (f"u, actuator k, a −{MISMATCH:.0%}", mis_m["u"], COLORS["minus"], "-")]),
        (f"(c) no compensation: H = u_d / g, g = {g:.3f}",
         [("u, bare actuator", u_unc, COLORS["uncomp"], "-")]),
    ]
    s = 1e-5
    fig, axes = plt.subplots(3, 3, figsize=(15, 11), constrained_layout=True,
                             gridspec_kw=dict(width_ratios=[2.0, 1.3, 1.0]))
    for r, (title, curves) in enumerate(cases):
        ax_t, ax_e, ax_x = axes[r]
        ax_t.plot(t, ud * s, color=COLORS["ref"], lw=1.2, label="u_d (desired)")
        scale = error_axis(ax_e, [(u - ud) / A * 100 for _, u, _, _ in curves])
        for label, u, c, ls in curves:
            ax_t.plot(t, u * s, color=c, lw=1.6, ls="--", label=label)
            emax, erms = percent_errors(u, ud, A)
            ax_e.plot(t, (u - ud) / A * 100 * scale, color=c, lw=1.2,
                      label=f"max {emax:.2g} %, RMS {erms:.2g} %")
            ax_x.plot(ud * s, u * s, color=c, lw=1.4)
        ax_x.plot([-A * s, A * s], [-A * s, A * s], color=COLORS["ref"], lw=0.8, ls=":",
                  label="u = u_d")
        ax_t.set_title(title)
        ax_t.set_ylabel("magnetization  [10⁵ A/m]")
        ax_t.legend(loc="lower left", fontsize=8.5)
        ax_e.set_title("tracking error u − u_d")
        legend_headroom(ax_e, 0.3 * len(curves), fontsize=8.5)
        ax_x.set_title("u against u_d")
        ax_x.set_xlabel("u_d  [10⁵ A/m]")
        ax_x.set_ylabel("u  [10⁵ A/m]")
        ax_x.set_aspect("equal")
        ax_x.legend(loc="upper left", fontsize=8.5)
        for ax in (ax_t, ax_e, ax_x):
            ax.grid(alpha=0.3)
        for ax in (ax_t, ax_e):
            ax.set_xlabel("time  [s]")
    fig.suptitle(
        f"Inverse compensation (paper Fig. 5): 1 Hz triangular u_d of amplitude "
        f"{sci(A)} A/m ({A / MS:.0%} of Ms) through the compensator (paper parameters) into the "
        "actuator\n"
        "compensator and actuator are two FMU instances, v fed to H in the same communication "
        f"step (h = {STEP * 1e3:g} ms); (b) actuator with k and a {MISMATCH:.0%} above or "
        "below the compensator's\n"
        "(c) no compensator: g = least-squares gain u ≈ g·H of the bare actuator on a "
        f"±{sci(field_amplitude, 3)} A/m triangular field (the peak of v in (a))",
        fontsize=11)
    fig.savefig(os.path.join(out, "fig5_compensation.png"), dpi=150)
    plt.close(fig)

    rows = [
        Row("fig5", "(a) exact, two instances", A, *percent_errors(exact["u"], ud, A),
            f"peak v {field_amplitude:.4g} A/m"),
        Row("fig5", "(a) exact, series=true in one instance", A,
            *percent_errors(u_series, ud, A),
            f"max |series - two instances| = {np.max(np.abs(u_series - exact['u'])):.2g} A/m"),
        Row("fig5", f"(b) actuator k, a +{MISMATCH:.0%}", A, *percent_errors(mis_p["u"], ud, A)),
        Row("fig5", f"(b) actuator k, a -{MISMATCH:.0%}", A, *percent_errors(mis_m["u"], ud, A)),
        Row("fig5", "(c) no compensation, H = u_d/g", A, *percent_errors(u_unc, ud, A),
            f"g = {g:.4g}"),
    ]
    return rows, g


# ----------------------------------------------------------------------------- figure 6
def fig6_field_limits(fmu: FmuFile, out: str) -> list[Row]:
    t = time_axis(RUN_TIME)
    cases = [
        ("(i) full u_d: triangle", UD_AMPLITUDE, triangle(t, UD_AMPLITUDE)),
        ("(ii) smaller u_d: triangle", SMALL_AMPLITUDE, triangle(t, SMALL_AMPLITUDE)),
        ("(iii) smaller, smooth u_d: sine", SMALL_AMPLITUDE,
         SMALL_AMPLITUDE * np.sin(2 * np.pi * t / UD_PERIOD)),
    ]
    columns = {"t_s": t}
    rows = []
    s = 1e-5
    fig, axes = plt.subplots(len(cases), 2, figsize=(14, 11), constrained_layout=True,
                             sharex=True)
    for r, (title, A, ud) in enumerate(cases):
        res = compensated(fmu, ud, amplifier=Amplifier(AMP_LIMIT, AMP_SLEW))
        key = ["full_triangle", "small_triangle", "small_sine"][r]
        columns.update({f"u_d_{key}_A_per_m": ud, f"v_{key}_A_per_m": res["v"],
                        f"H_delivered_{key}_A_per_m": res["H"], f"u_{key}_A_per_m": res["u"]})
        emax, erms = percent_errors(res["u"], ud, A)
        vpk = float(np.max(np.abs(res["v"])))
        rate = float(np.max(np.abs(np.diff(np.concatenate([[0.0], res["v"]])))) / STEP)
        limited = np.abs(res["H"] - res["v"]) > 1e-6 * AMP_LIMIT
        ax_v, ax_e = axes[r]
        ax_v.plot(t, res["v"] * s, color=COLORS["exact"], lw=1.6, label="v prescribed by the compensator")
        ax_v.plot(t, res["H"] * s, color=COLORS["amp"], lw=1.6, ls="--", label="H delivered by the amplifier")
        for y in (AMP_LIMIT, -AMP_LIMIT):
            ax_v.axhline(y * s, color="0.4", lw=0.9, ls=":")
        ax_v.fill_between(t, 0, 1, where=limited, transform=ax_v.get_xaxis_transform(),
                          color="tab:red", alpha=0.15, lw=0, label="amplifier limiting")
        ax_v.set_ylim(-2.6, 2.0)
        ax_v.set_title(f"{title}, amplitude {sci(A)} A/m", fontsize=10.5)
        ax_v.set_ylabel("field  [10⁵ A/m]")
        ax_v.legend(loc="lower center", fontsize=8.5, ncol=3)
        ax_v.text(0.5, 0.97, f"peak |v| {sci(vpk, 3)} A/m\npeak |dv/dt| {sci(rate)} A/m/s",
                  transform=ax_v.transAxes, va="top", ha="center", fontsize=8.5,
                  bbox=dict(boxstyle="round", fc="white", ec="0.7", alpha=0.9))
        err = (res["u"] - ud) / A * 100
        scale = error_axis(ax_e, [err])
        ax_e.plot(t, err * scale, color=COLORS["amp"], lw=1.2,
                  label=f"max {emax:.2g} %, RMS {erms:.2g} %")
        ax_e.fill_between(t, 0, 1, where=limited, transform=ax_e.get_xaxis_transform(),
                          color="tab:red", alpha=0.15, lw=0)
        ax_e.set_title("tracking error u − u_d of the actuator", fontsize=10.5)
        legend_headroom(ax_e, 0.25, fontsize=8.5)
        for ax in (ax_v, ax_e):
            ax.grid(alpha=0.3)
        rows.append(Row("fig6", f"{title.split(':')[0]}, A = {A:.3g}", A, emax, erms,
                        f"peak v {vpk:.3g} A/m, peak dv/dt {rate:.2g} A/m/s, "
                        f"amplifier limiting {limited.mean():.0%} of the time"))
    for ax in axes[-1]:
        ax.set_xlabel("time  [s]")
    fig.suptitle(
        "Field limits (paper Fig. 6): amplifier between compensator and actuator with magnitude "
        f"limit ±{sci(AMP_LIMIT)} A/m (dotted) and slew-rate limit {sci(AMP_SLEW)} A/m/s\n"
        "1 Hz u_d; the field rate dv/dt = (du_d/dt)/F peaks at the turning points, where the "
        "susceptibility F is small:\na smaller amplitude keeps v within the magnitude limit; "
        "a smooth reversal (du_d/dt → 0, sine) keeps it also within the rate limit",
        fontsize=11)
    fig.savefig(os.path.join(out, "fig6_field_limits.png"), dpi=150)
    plt.close(fig)
    write_csv(os.path.join(out, "fig6_field_limits.csv"), columns)
    return rows


# ----------------------------------------------------------------------------- figure 7
def control_reference(duration: float, hold: float = 0.5, ramp: float = 0.1):
    """Smoothed step sequence, then a 1 Hz sine: r(t) and dr/dt on t = 0, h, ..., duration+h."""
    t = np.arange(0, int(round(duration / STEP)) + 2) * STEP
    levels = [3e5, 6e5, -3e5, -6e5]
    r = np.zeros_like(t)
    dr = np.zeros_like(t)
    prev, t0 = 0.0, 0.1
    for level in levels:
        x = np.clip((t - t0) / ramp, 0.0, 1.0)
        w = 0.5 - 0.5 * np.cos(np.pi * x)
        dw = np.where((x > 0) & (x < 1), 0.5 * np.pi * np.sin(np.pi * x) / ramp, 0.0)
        on = t >= t0
        r = np.where(on, prev + (level - prev) * w, r)
        dr = np.where(on, (level - prev) * dw, dr)
        prev, t0 = level, t0 + hold
    on = t >= t0  # from -6e5: -A cos starts with zero slope
    w = 2 * np.pi / UD_PERIOD
    r = np.where(on, -REF_AMPLITUDE * np.cos(w * (t - t0)), r)
    dr = np.where(on, REF_AMPLITUDE * w * np.sin(w * (t - t0)), dr)
    return t, r, dr, t0


def closed_loop(fmu: FmuFile, mode: str, t, r, dr, g: float, feedforward: bool = True):
    """PI (+ plant-inverse feedforward) on the plant y' = (u - y)/tau.

    mode: "linear" (ideal actuator u = controller output), "compensated" (controller output
    is u_d of the compensator, v drives the actuator), "bare" (field H = controller output / g).
    """
    tau = PLANT_TAU
    kp, ki = pi_gains()
    a = np.exp(-STEP / tau)
    comp = fmu.instance("compensator", STEP) if mode == "compensated" else None
    act = fmu.instance("actuator", STEP) if mode != "linear" else None
    n = len(t) - 1
    y_out, u_out, c_out = np.empty(n), np.empty(n), np.empty(n)
    y = u = integ = 0.0
    try:
        for i in range(n):
            y_out[i], u_out[i] = y, u
            e = r[i] - y
            ff = r[i + 1] + tau * dr[i + 1] if feedforward else 0.0
            cmd = ff + kp * e + integ
            cmd_lim = float(np.clip(cmd, -CONTROL_LIMIT, CONTROL_LIMIT))
            if cmd_lim == cmd:  # conditional integration (anti-windup)
                integ += ki * e * STEP
            c_out[i] = cmd_lim
            if mode == "compensated":
                comp.step(u_d=cmd_lim, ramp=True)
                act.step(H=comp["v"], ramp=True)
                u_new = act["M"]
            elif mode == "bare":
                act.step(H=cmd_lim / g, ramp=True)
                u_new = act["M"]
            else:
                u_new = cmd_lim
            # exact step of the first-order plant for an input moving linearly u -> u_new
            y = a * y + (1 - a) * u + (u_new - u) * (1 - tau / STEP * (1 - a))
            u = u_new
    finally:
        for x in (comp, act):
            if x is not None:
                x.free()
    return y_out, u_out, c_out


def pi_gains() -> tuple[float, float]:
    """PI for the linear plant: its zero cancels the plant pole, so L(s) = 1/(tau_cl*s)."""
    kp = PLANT_TAU / CLOSED_LOOP_TAU
    return kp, kp / PLANT_TAU


def fig7_linear_control(fmu: FmuFile, out: str, g: float) -> list[Row]:
    t_all, r_all, dr, t_sine = control_reference(4.1)
    res = {m: closed_loop(fmu, m, t_all, r_all, dr, g) for m in ("linear", "compensated", "bare")}
    fb_only = {m: closed_loop(fmu, m, t_all, r_all, dr, g, feedforward=False)
               for m in ("compensated", "bare")}
    t, r = t_all[:-1], r_all[:-1]
    A = REF_AMPLITUDE
    write_csv(os.path.join(out, "fig7_linear_control.csv"), {
        "t_s": t, "r_A_per_m": r,
        "y_linear_actuator_A_per_m": res["linear"][0],
        "y_compensated_A_per_m": res["compensated"][0], "u_compensated_A_per_m": res["compensated"][1],
        "y_bare_A_per_m": res["bare"][0], "u_bare_A_per_m": res["bare"][1],
        "command_compensated_A_per_m": res["compensated"][2],
        "field_bare_A_per_m": res["bare"][2] / g,
        "y_compensated_pi_only_A_per_m": fb_only["compensated"][0],
        "y_bare_pi_only_A_per_m": fb_only["bare"][0]})

    s = 1e-5
    fig, axes = plt.subplots(2, 1, figsize=(13, 8.5), constrained_layout=True, sharex=True,
                             gridspec_kw=dict(height_ratios=[1.6, 1.0]))
    ax = axes[0]
    ax.plot(t, r * s, color=COLORS["ref"], lw=1.2, label="reference r")
    ax.plot(t, res["compensated"][0] * s, color=COLORS["exact"], lw=1.8, ls="--",
            label="y, compensated actuator (u_d = controller output)")
    ax.plot(t, res["bare"][0] * s, color=COLORS["bare"], lw=1.4,
            label=f"y, bare actuator (H = controller output / g, g = {g:.3f})")
    ax.set_ylabel("plant output y  [10⁵ A/m]")
    ax.set_title("plant output")
    ax.legend(loc="upper left", fontsize=9, ncol=3)
    ax.set_ylim(-8.0, 8.5)
    ax = axes[1]
    for m, c in (("compensated", COLORS["exact"]), ("bare", COLORS["bare"])):
        emax, erms = percent_errors(res[m][0], r, A)
        ax.plot(t, (res[m][0] - r) / A * 100, color=c, lw=1.3,
                label=f"{m}: max {emax:.2g} %, RMS {erms:.2g} %")
    ax.set_ylabel(f"y − r  [% of {sci(A)} A/m]")
    ax.set_xlabel("time  [s]")
    ax.set_title("tracking error")
    ax.legend(loc="upper left", fontsize=9)
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.axvline(t_sine, color="0.5", lw=0.8, ls=":")
    axes[0].text(t_sine - 0.03, -7.6, "← smoothed steps", ha="right", fontsize=9, color="0.35")
    axes[0].text(t_sine + 0.03, -7.6, "1 Hz sine →", ha="left", fontsize=9, color="0.35")
    fig.suptitle(
        f"Linear control on top of the compensator: plant y' = (u − y)/τ, τ = {PLANT_TAU * 1e3:g} ms, "
        f"driven by the actuator output u; PI designed for the linear plant (Kp = {pi_gains()[0]:.3g}, "
        f"Ki = {pi_gains()[1]:.3g} 1/s,\nclosed-loop time constant {CLOSED_LOOP_TAU * 1e3:g} ms) "
        f"with feedforward r + τ·dr/dt, output limit ±{sci(CONTROL_LIMIT)} A/m; "
        f"reference: smoothed steps, then a 1 Hz sine of {sci(A)} A/m", fontsize=11)
    fig.savefig(os.path.join(out, "fig7_linear_control.png"), dpi=150)
    plt.close(fig)

    rows = [Row("fig7", "linear actuator (design)", A, *percent_errors(res["linear"][0], r, A),
                "ideal u = controller output, plain Python")]
    for m in ("compensated", "bare"):
        dev = float(np.max(np.abs(res[m][0] - res["linear"][0]))) / A * 100
        rows.append(Row("fig7", f"PI + feedforward, {m}", A, *percent_errors(res[m][0], r, A),
                        f"max deviation from the linear design {dev:.2g} %"))
    for m in ("compensated", "bare"):
        rows.append(Row("fig7", f"PI only, {m}", A, *percent_errors(fb_only[m][0], r, A),
                        "error dominated by the loop's lag"))
    return rows


# ----------------------------------------------------------------------------- figure 8
def fig8_dynamic(fmu: FmuFile, out: str) -> list[Row]:
    """The compensator at 1, 100 and 1000 Hz on an actuator with eddy-current and excess
    fields: the static compensator against the one with the same dynamic terms."""
    A = UD_AMPLITUDE
    columns: dict[str, np.ndarray] = {}
    rows: list[Row] = []
    runs = {}
    for f in FREQUENCIES:
        period = 1.0 / f
        step = period / STEPS_PER_PERIOD
        t = np.arange(1, 2 * STEPS_PER_PERIOD + 1) * step
        ud = triangle(t, A, period)
        static = compensated(fmu, ud, DYNAMIC, step=step)
        dynamic = compensated(fmu, ud, DYNAMIC, compensator_params=DYNAMIC, step=step)
        series = series_mode(fmu, ud, step=step, **DYNAMIC)
        runs[f] = (t, ud, static, dynamic, series)
        tag = f"{f:g}Hz"
        columns.update({f"t_{tag}_s": t, f"u_d_{tag}_A_per_m": ud,
                        f"v_static_{tag}_A_per_m": static["v"],
                        f"u_static_{tag}_A_per_m": static["u"],
                        f"v_dynamic_{tag}_A_per_m": dynamic["v"],
                        f"u_dynamic_{tag}_A_per_m": dynamic["u"],
                        f"u_dynamic_series_{tag}_A_per_m": series})
        rows += [
            Row("fig8", f"{f:g} Hz, static compensator", A, *percent_errors(static["u"], ud, A),
                f"peak v {np.max(np.abs(static['v'])):.4g} A/m"),
            Row("fig8", f"{f:g} Hz, dynamic compensator", A,
                *percent_errors(dynamic["u"], ud, A),
                f"peak v {np.max(np.abs(dynamic['v'])):.4g} A/m"),
            Row("fig8", f"{f:g} Hz, dynamic, series=true", A, *percent_errors(series, ud, A),
                f"max |series - two instances| = {np.max(np.abs(series - dynamic['u'])):.2g} A/m"),
        ]
    write_csv(os.path.join(out, "fig8_dynamic.csv"), columns)

    fig, axes = plt.subplots(len(FREQUENCIES), 2, figsize=(14, 12), constrained_layout=True,
                             gridspec_kw=dict(width_ratios=[2.0, 1.0]))
    for (ax_e, ax_x), f in zip(axes, FREQUENCIES):
        t, ud, static, dynamic, series = runs[f]
        curves = [("static compensator", static["u"], COLORS["uncomp"]),
                  ("dynamic compensator", dynamic["u"], COLORS["exact"]),
                  ("dynamic, series=true", series, COLORS["minus"])]
        for label, u, c in curves:
            emax, erms = percent_errors(u, ud, A)
            err = np.maximum(np.abs(u - ud) / A * 100, 1e-12)
            ax_e.semilogy(t * f, err, color=c, lw=1.0,
                          label=f"{label}: max {emax:.2g} %, RMS {erms:.2g} %")
        ax_e.set_ylim(1e-10, 1e3)
        ax_e.set_title(f"{f:g} Hz: tracking error |u − u_d|")
        ax_e.set_ylabel("|error|  [% of amplitude]")
        ax_e.set_xlabel("time  [periods]")
        ax_e.legend(loc="upper right", fontsize=8.5, ncol=1)
        ax_x.plot(t * f, (dynamic["v"] - static["v"]) * 1e-3, color=COLORS["exact"], lw=1.2)
        ax_x.set_title(f"{f:g} Hz: the dynamic part of the command")
        ax_x.set_xlabel("time  [periods]")
        ax_x.set_ylabel("v_dynamic − v_static  [kA/m]")
        for ax in (ax_e, ax_x):
            ax.grid(alpha=0.3)
    fig.suptitle(
        f"The compensator at the operating frequency: triangular u_d of amplitude {sci(A)} A/m "
        f"({A / MS:.0%} of Ms), {STEPS_PER_PERIOD} communication steps per period\n"
        "into an actuator with eddy-current and excess fields "
        f"(sigma = {sci(DYNAMIC['sigma'])} S/m, laminae d = {DYNAMIC['d'] * 1e3:g} mm, "
        f"k_exc = {DYNAMIC['k_exc']:g} A/m/(T/s)^½)\n"
        "the static compensator (sigma = k_exc = 0) against one with the actuator's dynamic "
        "terms, as two instances and in one (series = true);\n"
        "between two instances the master ramps v linearly over each step, which spreads the "
        "jump of the dynamic field where u_d turns",
        fontsize=11)
    fig.savefig(os.path.join(out, "fig8_dynamic.png"), dpi=150)
    plt.close(fig)
    return rows


# ----------------------------------------------------------------------------- summary
def print_summary(rows: list[Row], out: str) -> None:
    with open(os.path.join(out, "summary.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["figure", "case", "amplitude_A_per_m", "max_error_pct", "rms_error_pct", "note"])
        for x in rows:
            w.writerow([x.figure, x.case, f"{x.amplitude:.6g}", f"{x.max_err:.6g}",
                        f"{x.rms_err:.6g}", x.note])
    width = max(len(x.case) for x in rows)
    head = f"{'fig':5} {'case':{width}} {'ampl. A/m':>10} {'max %':>10} {'RMS %':>10}  note"
    print("\nTracking error, in % of the amplitude of the desired signal")
    print(head)
    print("-" * len(head))
    for x in rows:
        print(f"{x.figure:5} {x.case:{width}} {x.amplitude:10.3g} {x.max_err:10.3g} "
              f"{x.rms_err:10.3g}  {x.note}")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--fmu", default="target/fmu/JilesAtherton.fmu", help="path to JilesAtherton.fmu")
    p.add_argument("--out", default="results", help="folder for figures, CSV files and summary")
    args = p.parse_args(argv)
    if not os.path.isfile(args.fmu):
        p.error(f"FMU not found: {args.fmu} (build it with ./package.sh)")
    os.makedirs(args.out, exist_ok=True)

    start = time.perf_counter()
    fmu = FmuFile(args.fmu)
    rows: list[Row] = []
    try:
        loop_facts = fig4_loops(fmu, args.out)
        r5, g = fig5_compensation(fmu, args.out)
        rows += r5
        rows += fig6_field_limits(fmu, args.out)
        rows += fig7_linear_control(fmu, args.out, g)
        rows += fig8_dynamic(fmu, args.out)
    finally:
        fmu.cleanup()
    warnings = [x for x in fmu.log if x[1] != "OK"]
    events = Counter(message.split(": ", 1)[-1] for _, _, category, message in fmu.log
                     if category == "logEvents")
    print(f"FMU log: {len(warnings)} warnings or errors")
    for name, status, category, message in warnings[:5]:
        print(f"  [{status}] {name} {category}: {message}")
    for message, count in events.most_common():
        print(f"  model event, {count} times: {message}")
    print("Major loop, paper parameters (fig4):")
    for line in loop_facts:
        print("  " + line)
    print_summary(rows, args.out)
    print(f"\nfigures, CSV data and summary.csv in {os.path.abspath(args.out)}; "
          f"{time.perf_counter() - start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
