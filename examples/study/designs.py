"""The designs (one row per simulation) of the three parts of the study.

Every design has the FMU model's columns (FmuModel.inputs: the actuator's value of every
parameter of the nominal set, dT where the temperature is in play, and the signal's and the
amplifier's columns) and label columns that the model ignores but the analysis and the
figures use.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .params import DT
from .signals import WAVE_CODE, label

INF = float("inf")
#: the main job's Fig. 5(b): the actuator's k and a off together by this much
FIG5B_PARAMS = ("k", "a")
FIG5B_OFFSET = 0.10


def actuator(nominal: dict, offsets: dict) -> dict:
    """nominal*(1 + offset) for the parameters in offsets, the others nominal."""
    return {n: nominal[n] * (1 + offsets[n]) if n in offsets else nominal[n] for n in nominal}


def offsets_grid(lo: float, hi: float, points: int) -> np.ndarray:
    """points offsets from lo to hi; rounded so that 0 and +-0.1 come out exact."""
    return np.round(np.linspace(lo, hi, points), 12) + 0.0


def _signal_columns(nominal: dict, wave: str, amp: float, freq: float, freqs) -> dict:
    """The signal's columns; its label names the frequency unless the part runs at 1 Hz only."""
    text = label(wave, amp, nominal["Ms"])
    if tuple(freqs) != (1.0,):
        text += f" {freq:g} Hz"
    return dict(wave=WAVE_CODE[wave], amp=amp, freq=float(freq), amp_limit=INF, amp_slew=INF,
                signal=text)


def mismatch(nominal: dict, params, lo: float, hi: float, points: int, signals,
             freqs=(1.0,), temperature: bool = False,
             dT_range: tuple[float, float] = (0.0, 0.0)) -> pd.DataFrame:
    """One parameter off at a time (relatively from lo to hi; dT absolutely over dT_range, K),
    for each signal (wave, amplitude A/m) at each frequency; plus, per signal and frequency,
    the main job's Fig. 5(b) cases: k and a off together by +-10 %. With `temperature`, every
    row has the actuator's dT (0 but where dT is swept)."""
    rows = []
    at = {DT: 0.0} if temperature else {}
    for wave, amp in signals:
        for freq in freqs:
            base = _signal_columns(nominal, wave, amp, freq, freqs)
            for name in params:
                if name == DT:
                    for off in offsets_grid(*dT_range, points):
                        rows.append({**nominal, DT: float(off), **base, "param": name,
                                     "offset": float(off)})
                    continue
                for off in offsets_grid(lo, hi, points):
                    rows.append({**actuator(nominal, {name: off}), **at, **base, "param": name,
                                 "offset": float(off)})
            for off in (FIG5B_OFFSET, -FIG5B_OFFSET):
                rows.append({**actuator(nominal, {n: off for n in FIG5B_PARAMS}), **at, **base,
                             "param": "+".join(FIG5B_PARAMS), "offset": off})
    return pd.DataFrame(rows)


def sobol(nominal: dict, X: np.ndarray, names, signals, freqs=(1.0,),
          temperature: bool = False) -> pd.DataFrame:
    """The Saltelli sample X (relative offsets of `names`, dT in K) for each signal and
    frequency, signal-major."""
    frames = []
    for wave, amp in signals:
        for freq in freqs:
            cols = {n: nominal[n] * (1 + X[:, names.index(n)]) if n in names
                    else np.full(len(X), nominal[n]) for n in nominal}
            if temperature:
                cols[DT] = X[:, names.index(DT)] + 0.0 if DT in names else np.zeros(len(X))
            frames.append(pd.DataFrame({**cols, **_signal_columns(nominal, wave, amp, freq,
                                                                  freqs)}))
    return pd.concat(frames, ignore_index=True)


def envelope(nominal: dict, waves, amplitudes, freqs, limit: float, slew: float,
             temperature: bool = False) -> pd.DataFrame:
    """Exact actuator behind the amplifier, over amplitude (fraction of Ms) x frequency for
    each waveform."""
    rows = []
    at = {DT: 0.0} if temperature else {}
    for wave in waves:
        for amp in amplitudes:
            for f in freqs:
                rows.append({**nominal, **at, "wave": WAVE_CODE[wave], "amp": amp * nominal["Ms"],
                             "freq": float(f), "amp_limit": limit, "amp_slew": slew,
                             "signal": wave, "amp_ms": float(amp)})
    return pd.DataFrame(rows)
