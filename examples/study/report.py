"""Tables of the study: identification tolerances, envelope limits, and the printed summary."""

from __future__ import annotations

import numpy as np
import pandas as pd

from .params import DT, NAMES, unit

#: max tracking errors (%) for which the identification tolerance is reported
TOLERANCES = (1.0, 5.0)
#: where the curves' errors are reported: relative offsets, and dT in K
AT_RELATIVE = (-0.3, -0.1, 0.1, 0.3)
AT_DT = (-30.0, -10.0, 10.0, 30.0)


def suffix(param: str) -> str:
    """The unit in the tables' column names: pct (of nominal) or K (dT)."""
    return "K" if param == DT else "pct"


def scale(param: str) -> float:
    """From an offset to its table value: percent, or K as it is."""
    return 1.0 if param == DT else 100.0


def range_text(name: str, lo: float, hi: float) -> str:
    """'k -10..+10 %', 'dT -20..+20 K'"""
    f = scale(name)
    return f"{name} {lo * f:+g}..{hi * f:+g} {unit(name)}"


def parameters_text(cfg) -> str:
    """The nominal set, the curve, and what the compensator and the temperature do."""
    text = ", ".join(f"{k}={v:g}" for k, v in cfg.nominal.items()) + f", {cfg.curve}"
    if cfg.geometry is not None:
        text += f", geometry {cfg.geometry}"
    if cfg.compensator:
        text += "; the compensator with " + ", ".join(f"{k}={v:g}"
                                                      for k, v in cfg.compensator.items())
    if cfg.temperature:
        text += "; the actuator at T_ref + dT, the compensator at T_ref"
    return text


def _crossing(off: np.ndarray, err: np.ndarray, thr: float, direction: int):
    """From the offset nearest 0 outwards: where err first reaches thr (linear
    interpolation), and whether it does within the grid; NaN where err reaches thr there
    already."""
    i = int(np.argmin(np.abs(off)))
    if err[i] >= thr:  # not even the nominal actuator: no interval
        return float("nan"), True
    j = i + direction
    while 0 <= j < len(off):
        if err[j] >= thr:
            p = j - direction
            x = off[p] + (thr - err[p]) / (err[j] - err[p]) * (off[j] - off[p])
            return float(x), True
        j += direction
    return float(off[-1] if direction > 0 else off[0]), False


def mismatch_tolerance(df: pd.DataFrame) -> pd.DataFrame:
    rows = []
    for (signal, param), g in df.groupby(["signal", "param"], sort=False):
        g = g.sort_values("offset")
        off, emax, erms = (g[c].to_numpy() for c in ("offset", "max_err", "rms_err"))
        row = dict(signal=signal, param=param)
        u, f = suffix(param), scale(param)
        if len(off) > 2:  # a curve
            for x in AT_DT if param == DT else AT_RELATIVE:
                if off[0] - 1e-12 <= x <= off[-1] + 1e-12:
                    row[f"max_err_at_{x * f:+.0f}{u}"] = float(np.interp(x, off, emax))
                    row[f"rms_err_at_{x * f:+.0f}{u}"] = float(np.interp(x, off, erms))
            for thr in TOLERANCES:
                for side, d in (("lo", -1), ("hi", 1)):
                    x, reached = _crossing(off, emax, thr, d)
                    row[f"tol{thr:g}_{side}_{u}"] = f * x
                    row[f"tol{thr:g}_{side}_within_range"] = reached
        else:  # the Fig. 5(b) pair
            for o, e1, e2 in zip(off, emax, erms):
                row[f"max_err_at_{o * 100:+.0f}pct"] = float(e1)
                row[f"rms_err_at_{o * 100:+.0f}pct"] = float(e2)
        rows.append(row)
    return pd.DataFrame(rows)


def envelope_limits(df: pd.DataFrame, thr: float) -> pd.DataFrame:
    """Per waveform and frequency: the largest amplitude (fraction of Ms) up to which every
    amplitude of the grid keeps the max error below thr (NaN if even the smallest does not)."""
    rows = []
    for (signal, freq), g in df.groupby(["signal", "freq"], sort=True):
        g = g.sort_values("amp_ms")
        ok = g["max_err"].to_numpy() < thr
        n_ok = len(ok) if ok.all() else int(np.argmin(ok))
        rows.append(dict(wave=signal, freq_hz=freq, threshold_pct=thr,
                         max_amplitude_ms=float(g["amp_ms"].iloc[n_ok - 1]) if n_ok else np.nan,
                         whole_grid=bool(ok.all())))
    return pd.DataFrame(rows)


def _tol_text(row, thr, u: str = "pct") -> str:
    lo, hi = row[f"tol{thr:g}_lo_{u}"], row[f"tol{thr:g}_hi_{u}"]
    if np.isnan(lo) or np.isnan(hi):
        return "none"
    lo_s = f"{lo:+.1f}" if row[f"tol{thr:g}_lo_within_range"] else f"<{lo:+.0f}"
    hi_s = f"{hi:+.1f}" if row[f"tol{thr:g}_hi_within_range"] else f">{hi:+.0f}"
    return f"{lo_s}..{hi_s}"


def summary(cfg, an: dict, stats: dict, wall: float, engine: str) -> str:
    L = []
    L.append("Robustness and sensitivity of the inverse compensator "
             f"(nominal parameters: {cfg.params_source}, {cfg.curve})")
    if set(cfg.nominal) != set(NAMES) or cfg.geometry is not None or cfg.compensator:
        L.append(f"Parameters: {parameters_text(cfg)}")
    L.append("Tracking error u - u_d in % of the amplitude of u_d; 1 Hz unless stated; "
             f"{cfg.timing.steps_per_period} steps per period, {cfg.timing.periods:g} periods")
    if "mismatch" in an:
        t = an["mismatch"]
        L.append("")
        L.append("1. Mismatch curves: actuator with one parameter off (others nominal)")
        curves = t[t["param"] != "k+a"]
        sw = max([27] + [len(x) for x in t["signal"]])
        pw = max([5] + [len(x) for x in curves["param"]])
        for u, rows in (("pct", curves[curves["param"] != DT]),
                        ("K", curves[curves["param"] == DT])):
            if rows.empty:
                continue
            sign = "%" if u == "pct" else "K"
            head = (f"  {'signal':{sw}} {'param':{pw}} {f'max@-10{sign}':>9} "
                    f"{f'max@+10{sign}':>9} {f'max@-30{sign}':>9} {f'max@+30{sign}':>9} "
                    f"{f'rms@+10{sign}':>9}  {'offset for max<1%':>17}  {'max<5%':>15}")
            if u == "K":
                L.append("  the actuator's temperature T_ref + dT, the compensator at T_ref "
                         "(dT in K):")
            L.append(head)
            L.append("  " + "-" * (len(head) - 2))
            for _, r in rows.iterrows():
                cells = [r.get(f"{m}_err_at_{x}{u}", np.nan) for m, x in
                         (("max", "-10"), ("max", "+10"), ("max", "-30"), ("max", "+30"),
                          ("rms", "+10"))]
                L.append(f"  {r['signal']:{sw}} {r['param']:{pw}} "
                         + " ".join("        -" if np.isnan(c) else f"{c:9.3g}" for c in cells)
                         + f"  {_tol_text(r, 1.0, u):>17}  {_tol_text(r, 5.0, u):>15}")
        fig5 = t[t["param"] == "k+a"]
        for _, r in fig5.iterrows():
            L.append(f"  {r['signal']:{sw}} k and a together (Fig. 5(b)): +10 %: max "
                     f"{r['max_err_at_+10pct']:.4g} %, RMS {r['rms_err_at_+10pct']:.4g} %; "
                     f"-10 %: max {r['max_err_at_-10pct']:.4g} %, RMS {r['rms_err_at_-10pct']:.4g} %")
    if "sobol" in an:
        s, q = an["sobol"], an["sobol_quantiles"]
        bounds = ", ".join(range_text(n, *cfg.sobol_bounds[n]) for n in cfg.sobol_params)
        L.append("")
        L.append(f"2. Global sensitivity of the RMS error: {bounds} (uniform), "
                 f"N = {cfg.sobol_n} ({stats['sobol']['samples']} simulations)")
        sw = max([27] + [len(x) for x in s["signal"]])
        pw = max([5] + [len(x) for x in s["param"]])
        L.append(f"  {'signal':{sw}} {'param':{pw}} {'S1':>7} {'+-95%':>6} {'ST':>7} {'+-95%':>6}")
        for _, r in s.iterrows():
            L.append(f"  {r['signal']:{sw}} {r['param']:{pw}} {r['S1']:7.3f} {r['S1_conf']:6.3f} "
                     f"{r['ST']:7.3f} {r['ST_conf']:6.3f}")
        worst = float(np.nanmax(s[["S1_conf", "ST_conf"]].to_numpy()))
        L.append(f"  largest confidence half-width: {worst:.3f}")
        for signal, g in q.groupby("signal", sort=False):
            m = g.set_index("metric")
            L.append(f"  {signal}: with these identification errors the RMS error stays below "
                     f"{m.loc['rms_err', 'q95']:.2f} % and the max error below "
                     f"{m.loc['max_err', 'q95']:.2f} % in 95 % of cases (median RMS "
                     f"{m.loc['rms_err', 'q50']:.2f} %, 99 %: RMS {m.loc['rms_err', 'q99']:.2f} %,"
                     f" max {m.loc['max_err', 'q99']:.2f} %; {int(m.loc['rms_err', 'samples'])} "
                     "base points)")
    if "envelope" in an:
        e = an["envelope"]
        L.append("")
        actuator = "nominal actuator" if cfg.compensator else "exact actuator"
        L.append(f"3. Operating envelope behind the amplifier (|H| <= {cfg.amp_limit:g} A/m, "
                 f"|dH/dt| <= {cfg.amp_slew:g} A/m/s), {actuator}: largest amplitude "
                 f"(fraction of Ms) with max error < {cfg.threshold:g} %")
        for wave, g in e.groupby("wave", sort=False):
            cells = []
            for _, r in g.iterrows():
                a = r["max_amplitude_ms"]
                txt = "none" if np.isnan(a) else (f">={a:.2f}" if r["whole_grid"] else f"{a:.2f}")
                cells.append(f"{r['freq_hz']:.3g} Hz: {txt}")
            L.append(f"  {wave:8}: " + ", ".join(cells))
    L.append("")
    L.append(f"Engine: {engine}; driver {cfg.driver}; wall time {wall:.1f} s")
    for part, st in stats.items():
        rate = st["computed"] / st["seconds"] if st["seconds"] > 0 and st["computed"] else 0
        L.append(f"  {part:9} {st['samples']:7d} simulations, {st['reused']:7d} from an "
                 f"earlier run, {st['computed']:7d} computed in {st['seconds']:.1f} s"
                 + (f" ({rate:.1f}/s)" if rate else ""))
    return "\n".join(L) + "\n"
