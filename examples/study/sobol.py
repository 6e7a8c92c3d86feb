"""Global sensitivity: SALib's Saltelli sampling and Sobol analysis, error quantiles.

The sample has N*(D + 2) rows (first-order and total indices, no second order): for each base
point j the rows A_j, AB_1j, ..., AB_Dj, B_j. The indices come from SALib's analysis of the
outputs in that order, with a seeded bootstrap for their confidence intervals, so the same
outputs always give the same numbers. The error distribution is taken over the 2N base points
(the A and B rows), which are uniform over the box.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import pandas as pd

#: quantiles of the error distribution reported
QUANTILES = (0.5, 0.9, 0.95, 0.99)


def problem(names, bounds) -> dict:
    return dict(num_vars=len(names), names=list(names), bounds=[list(b) for b in bounds])


def sample(prob: dict, N: int, seed: int) -> np.ndarray:
    from SALib.sample import sobol as sobol_sample

    with warnings.catch_warnings():  # N not a power of 2: allowed, SALib warns
        warnings.simplefilter("ignore")
        return sobol_sample.sample(prob, N, calc_second_order=False, scramble=True, seed=seed)


def analyze(prob: dict, Y: np.ndarray, seed: int, resamples: int = 1000) -> pd.DataFrame:
    """S1, S1_conf, ST, ST_conf per parameter (conf: half-width of the 95 % interval).

    The bootstrap is seeded with seed + 1: SALib takes a seed of 0 for no seed at all (and
    then draws from numpy's global generator)."""
    from SALib.analyze import sobol as sobol_analyze

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = sobol_analyze.analyze(prob, np.asarray(Y, dtype=float), calc_second_order=False,
                                    num_resamples=resamples, conf_level=0.95, seed=seed + 1)
    return pd.DataFrame({k: res[k] for k in ("S1", "S1_conf", "ST", "ST_conf")},
                        index=pd.Index(prob["names"], name="param"))


def base_rows(n_rows: int, D: int) -> np.ndarray:
    """Indices of the A and B rows of a Saltelli sample with n_rows = N*(D + 2)."""
    step = D + 2
    j = np.arange(n_rows // step) * step
    return np.sort(np.concatenate([j, j + D + 1]))


def quantiles(y: np.ndarray) -> dict:
    return {f"q{round(q * 100)}": float(np.quantile(y, q)) for q in QUANTILES}


@dataclass(frozen=True)
class IshigamiModel:
    """y = sin x1 + a sin^2 x2 + b x3^4 sin x1, x in [-pi, pi]^3: a check of the pipeline."""

    a: float = 7.0
    b: float = 0.1
    inputs = ("x1", "x2", "x3")

    def describe(self) -> dict:
        return dict(model="ishigami", a=self.a, b=self.b)

    def __call__(self, design: pd.DataFrame) -> pd.DataFrame:
        x1, x2, x3 = (design[n].to_numpy() for n in ("x1", "x2", "x3"))
        y = np.sin(x1) + self.a * np.sin(x2) ** 2 + self.b * x3**4 * np.sin(x1)
        return pd.DataFrame({"y": y}, index=design.index)

    def analytic(self) -> pd.DataFrame:
        """The exact first-order and total indices."""
        a, b, pi = self.a, self.b, math.pi
        V1 = 0.5 * (1 + b * pi**4 / 5) ** 2
        V2 = a**2 / 8
        V13 = b**2 * pi**8 * (1 / 18 - 1 / 50)
        V = V1 + V2 + V13
        return pd.DataFrame({"S1": [V1 / V, V2 / V, 0.0], "ST": [(V1 + V13) / V, V2 / V, V13 / V]},
                            index=pd.Index(["x1", "x2", "x3"], name="param"))


ISHIGAMI_PROBLEM = problem(["x1", "x2", "x3"], [(-math.pi, math.pi)] * 3)
