"""The designs (one row per simulation) of the three parts of the study.

Every design has the FMU model's columns (simulate.DESIGN_COLUMNS) and label columns that
the model ignores but the analysis and the figures use.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .params import NAMES
from .signals import WAVE_CODE, label

INF = float("inf")
#: the main job's Fig. 5(b): the actuator's k and a off together by this much
FIG5B_PARAMS = ("k", "a")
FIG5B_OFFSET = 0.10


def actuator(nominal: dict, offsets: dict) -> dict:
    """nominal*(1 + offset) for the parameters in offsets, the others nominal."""
    return {n: nominal[n] * (1 + offsets[n]) if n in offsets else nominal[n] for n in NAMES}


def offsets_grid(lo: float, hi: float, points: int) -> np.ndarray:
    """points relative offsets from lo to hi; rounded so that 0 and +-0.1 come out exact."""
    return np.round(np.linspace(lo, hi, points), 12) + 0.0


def mismatch(nominal: dict, params, lo: float, hi: float, points: int, signals) -> pd.DataFrame:
    """One parameter off at a time, for each signal (wave, amplitude A/m) at 1 Hz; plus, per
    signal, the main job's Fig. 5(b) cases: k and a off together by +-10 %."""
    rows = []
    for wave, amp in signals:
        base = dict(wave=WAVE_CODE[wave], amp=amp, freq=1.0, amp_limit=INF, amp_slew=INF,
                    signal=label(wave, amp, nominal["Ms"]))
        for name in params:
            for off in offsets_grid(lo, hi, points):
                rows.append({**actuator(nominal, {name: off}), **base, "param": name,
                             "offset": float(off)})
        for off in (FIG5B_OFFSET, -FIG5B_OFFSET):
            rows.append({**actuator(nominal, {n: off for n in FIG5B_PARAMS}), **base,
                         "param": "+".join(FIG5B_PARAMS), "offset": off})
    return pd.DataFrame(rows)


def sobol(nominal: dict, X: np.ndarray, names, signals) -> pd.DataFrame:
    """The Saltelli sample X (relative offsets of `names`) for each signal, signal-major."""
    frames = []
    for wave, amp in signals:
        cols = {n: nominal[n] * (1 + X[:, names.index(n)]) if n in names
                else np.full(len(X), nominal[n]) for n in NAMES}
        frames.append(pd.DataFrame({**cols, "wave": WAVE_CODE[wave], "amp": amp, "freq": 1.0,
                                    "amp_limit": INF, "amp_slew": INF,
                                    "signal": label(wave, amp, nominal["Ms"])}))
    return pd.concat(frames, ignore_index=True)


def envelope(nominal: dict, waves, amplitudes, freqs, limit: float, slew: float) -> pd.DataFrame:
    """Exact actuator behind the amplifier, over amplitude (fraction of Ms) x frequency for
    each waveform."""
    rows = []
    for wave in waves:
        for amp in amplitudes:
            for f in freqs:
                rows.append({**nominal, "wave": WAVE_CODE[wave], "amp": amp * nominal["Ms"],
                             "freq": float(f), "amp_limit": limit, "amp_slew": slew,
                             "signal": wave, "amp_ms": float(amp)})
    return pd.DataFrame(rows)
