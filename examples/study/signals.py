"""Desired signals u_d(t): triangle and sine, sampled at the communication points.

A signal of frequency f is run for `periods` periods with `steps_per_period` communication
steps per period, so its cost and its resolution do not depend on f (the model is
rate-independent; only the amplifier's slew-rate limit sees the frequency). At 1 Hz,
1000 steps per period and 2 periods this is exactly the main job's time axis and signals
(examples/paper_experiment.py): communication points h, 2h, ..., 2 s with h = 1 ms.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

WAVES = ("triangle", "sine")
WAVE_CODE = {w: i for i, w in enumerate(WAVES)}


@dataclass(frozen=True)
class Timing:
    steps_per_period: int = 1000
    periods: float = 2.0

    def step(self, freq: float) -> float:
        return 1.0 / (freq * self.steps_per_period)

    def n_steps(self) -> int:
        return int(round(self.periods * self.steps_per_period))


def time_axis(freq: float, timing: Timing) -> np.ndarray:
    """Communication points after t = 0: h, 2h, ..., periods/f."""
    return np.arange(1, timing.n_steps() + 1) * timing.step(freq)


def waveform(wave: str, t: np.ndarray, amplitude: float, freq: float) -> np.ndarray:
    """u_d at the times t. Both start at 0 and rise first."""
    period = 1.0 / freq
    if wave == "triangle":  # 0 -> A -> -A -> 0 per period
        ph = np.mod(t / period, 1.0)
        return amplitude * np.where(ph < 0.25, 4 * ph, np.where(ph < 0.75, 2 - 4 * ph, 4 * ph - 4))
    if wave == "sine":
        return amplitude * np.sin(2 * np.pi * t / period)
    raise ValueError(f"unknown waveform {wave!r}")


def parse_signal(text: str, Ms: float) -> tuple[str, float]:
    """'triangle:6.5e5' (A/m) or 'sine:0.5Ms' (a fraction of the nominal Ms) -> (wave, A/m)."""
    wave, sep, amp = text.partition(":")
    wave, amp = wave.strip(), amp.strip()
    if not sep or wave not in WAVES:
        raise ValueError(f"signal {text!r}: expected WAVE:AMPLITUDE with WAVE one of "
                         f"{', '.join(WAVES)} and AMPLITUDE in A/m (6.5e5) or a fraction of Ms "
                         "(0.5Ms)")
    relative = amp.endswith("Ms")
    try:
        a = float(amp[:-2] if relative else amp)
    except ValueError:
        raise ValueError(f"signal {text!r}: amplitude {amp!r} is not a number") from None
    A = a * Ms if relative else a
    if not 0 < A < Ms:
        raise ValueError(f"signal {text!r}: amplitude {A:g} A/m must be > 0 and below "
                         f"Ms = {Ms:g} A/m")
    return wave, A


def label(wave: str, amplitude: float, Ms: float) -> str:
    """'triangle 6.5e5 (0.85 Ms)'"""
    return f"{wave} {amplitude:.3g} ({amplitude / Ms:.2f} Ms)".replace("e+0", "e")
