"""Model parameters: the nominal set, their valid ranges (docs/model.md, "Parameters"), parameter files.

Every check raises StudyInputError with a message that names the parameter and the violated
condition, so the command line can refuse bad input before any simulation starts.
"""

from __future__ import annotations

import json
import math
import os

#: the paper's Terfenol-D parameters (A/m, except alpha and c)
PAPER = dict(Ms=7.65e5, a=1.5e5, alpha=0.032, k=5000.0, c=0.18)
NAMES = ("Ms", "a", "alpha", "k", "c")
CURVES = ("Ising", "Langevin")
#: the FMU's enumeration items of `anhysteretic`
CURVE_CODE = {"Ising": 1, "Langevin": 2}
#: keys a ja-fit parameter file may hold besides the parameters (read by the packager too)
FILE_EXTRA_KEYS = ("anhysteretic", "errors", "fit")


class StudyInputError(ValueError):
    """Bad input to the study: the message says what is wrong."""


def check_names(names, what: str) -> None:
    unknown = [n for n in names if n not in NAMES]
    if unknown:
        raise StudyInputError(
            f"{what}: unknown parameter name(s) {', '.join(map(repr, unknown))} "
            f"(the parameters are {', '.join(NAMES)})")


def check_params(p: dict, curve: str, what: str) -> None:
    """The valid ranges of docs/model.md ("Parameters"), for one full parameter set."""
    for name in NAMES:
        x = p[name]
        if not isinstance(x, (int, float)) or isinstance(x, bool) or not math.isfinite(x):
            raise StudyInputError(f"{what}: {name} = {x!r} must be a finite number")
    for name in ("Ms", "a", "k"):
        if p[name] <= 0:
            raise StudyInputError(f"{what}: {name} = {p[name]:g} violates {name} > 0")
    if not 0 <= p["c"] < 1:
        raise StudyInputError(f"{what}: c = {p['c']:g} violates 0 <= c < 1")
    coupling = p["alpha"] * p["Ms"] / p["a"]
    if curve == "Ising" and coupling >= 1:
        raise StudyInputError(f"{what}: alpha*Ms/a = {coupling:.4g} violates alpha*Ms/a < 1 "
                              "(Ising anhysteretic must be single-valued)")
    if curve == "Langevin" and coupling / 3 >= 1:
        raise StudyInputError(f"{what}: alpha*Ms/(3a) = {coupling / 3:.4g} violates "
                              "alpha*Ms/(3a) < 1 (Langevin anhysteretic must be single-valued)")


def check_box(nominal: dict, curve: str, rel: dict[str, tuple[float, float]], what: str) -> None:
    """Every point of the box nominal*(1 + rel) must be a valid parameter set.

    rel maps a parameter name to its (min, max) relative offset. The conditions are monotone
    in each parameter, so checking the corners is enough.
    """
    for name, (lo, hi) in rel.items():
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise StudyInputError(f"{what}: range of {name} must be finite, got {lo:g}..{hi:g}")
        if lo > hi:
            raise StudyInputError(f"{what}: range of {name} has min {lo * 100:g} % > "
                                  f"max {hi * 100:g} %")
    names = list(rel)
    for corner in range(2 ** len(names)):
        p = dict(nominal)
        for i, name in enumerate(names):
            lo, hi = rel[name]
            p[name] = nominal[name] * (1 + (hi if corner >> i & 1 else lo))
        desc = ", ".join(f"{n} {100 * (p[n] / nominal[n] - 1):+g} %" for n in names)
        check_params(p, curve, f"{what} (at {desc})")


def load_params(path: str) -> tuple[dict, str]:
    """A ja-fit parameter file: {"Ms", "a", "alpha", "k", "c"[, "anhysteretic"]} (+ errors, fit)."""
    what = f"parameter file {path}"
    if not os.path.isfile(path):
        raise StudyInputError(f"{what}: no such file")
    try:
        with open(path, encoding="utf-8") as fh:
            obj = json.load(fh)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise StudyInputError(f"{what}: not valid JSON ({e})") from None
    if not isinstance(obj, dict):
        raise StudyInputError(f"{what}: must be a JSON object")
    unknown = [k for k in obj if k not in NAMES and k not in FILE_EXTRA_KEYS]
    if unknown:
        raise StudyInputError(f"{what}: unknown key(s) {', '.join(map(repr, unknown))} "
                              f"(allowed: {', '.join(NAMES + FILE_EXTRA_KEYS)})")
    missing = [n for n in NAMES if n not in obj]
    if missing:
        raise StudyInputError(f"{what}: missing {', '.join(missing)}")
    p = {}
    for n in NAMES:
        x = obj[n]
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            raise StudyInputError(f"{what}: {n} must be a number, got {x!r}")
        p[n] = float(x)
    curve = obj.get("anhysteretic", "Ising")
    if curve not in CURVES:
        raise StudyInputError(f"{what}: anhysteretic must be \"Ising\" or \"Langevin\", "
                              f"got {curve!r}")
    check_params(p, curve, what)
    return p, curve
