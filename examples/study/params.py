"""Model parameters: the nominal set, their valid ranges (docs/model.md, "Parameters"), parameter files.

A nominal set always has the five parameters of the static model (NAMES) and may carry the
dynamic field's (DYNAMIC, and the enumeration `geometry`) and the temperature law's
(TEMPERATURE: T_ref and the coefficients). A parameter the set does not carry is not set in
the FMU, which keeps its start value (DEFAULTS).

The actuator's temperature is a sweep of its own: the actuator runs at T = T_ref + dT while
the compensator assumes T_ref; `dT` (K) is an absolute offset, every other swept parameter a
relative one.

Every check raises StudyInputError with a message that names the parameter and the violated
condition, so the command line can refuse bad input before any simulation starts.
"""

from __future__ import annotations

import json
import math
import os

#: the paper's Terfenol-D parameters (A/m, except alpha and c)
PAPER = dict(Ms=7.65e5, a=1.5e5, alpha=0.032, k=5000.0, c=0.18)
#: the static model's parameters: in every nominal set
NAMES = ("Ms", "a", "alpha", "k", "c")
#: the dynamic field's Real parameters: conductivity S/m, thickness (or radius) m, excess
#: coefficient A/m/(T/s)^0.5, permittivity F/m, relaxation time s
DYNAMIC = ("sigma", "d", "k_exc", "epsilon", "tau")
#: the temperature coefficients, 1/K: p(T) = p*(1 + p_T*(T - T_ref))
COEFFICIENTS = ("Ms_T", "a_T", "alpha_T", "k_T", "c_T", "sigma_T", "k_exc_T")
#: the temperature law: reference temperature (K) and coefficients
TEMPERATURE = ("T_ref",) + COEFFICIENTS
#: every Real parameter a nominal set may carry, in the order they are set
REALS = NAMES + DYNAMIC + TEMPERATURE
#: the FMU's start values of the parameters beyond the five (docs/model.md; the tests check
#: them against the model description): what an instance has where the study sets nothing
DEFAULTS = dict(sigma=0.0, d=1e-3, k_exc=0.0, epsilon=0.0, tau=0.0, T_ref=293.15,
                **{n: 0.0 for n in COEFFICIENTS})
#: the actuator's temperature offset from T_ref, K: a design column, swept absolutely
DT = "dT"
#: what --mismatch-params and --sobol-params accept
SWEEPABLE = NAMES + DYNAMIC + COEFFICIENTS + (DT,)
#: parameters that are given but not swept, and why
NOT_SWEPT = {
    "geometry": "geometry is an enumeration, the same for both instances (give it with "
                "--nominal geometry=rod or in --params)",
    "T_ref": "T_ref is the reference of both instances: sweep dT (the actuator at T_ref + dT)",
    "T": "T is the actuator's temperature input: sweep dT (the actuator at T_ref + dT, the "
         "compensator at T_ref)",
    "drive": "drive is fixed: the chain drives the actuator by the compensator's field",
}
CURVES = ("Ising", "Langevin")
#: the items of the FMU's enumeration `geometry` (the simulations set them by name: their
#: values are read from the FMU's model description)
GEOMETRIES = ("lamination", "rod")
#: the only drive of the study's chain: the actuator's input is the compensator's field
DRIVE = "field"
#: keys a ja-fit parameter file may hold besides the parameters (read by the packager too)
FILE_EXTRA_KEYS = ("anhysteretic", "errors", "fit")
#: the non-Real parameters a parameter file or --nominal may give
ENUM_KEYS = ("geometry", "drive")


class StudyInputError(ValueError):
    """Bad input to the study: the message says what is wrong."""


def unit(name: str) -> str:
    """How an offset of the parameter is given: '%' (relative) or 'K' (dT, absolute)."""
    return "K" if name == DT else "%"


def check_names(names, what: str) -> None:
    for n in names:
        if n in NOT_SWEPT:
            raise StudyInputError(f"{what}: {NOT_SWEPT[n]}")
    unknown = [n for n in names if n not in SWEEPABLE]
    if unknown:
        raise StudyInputError(
            f"{what}: unknown parameter name(s) {', '.join(map(repr, unknown))} "
            f"(the parameters are {', '.join(SWEEPABLE)})")


def check_relative(nominal: dict, names, what: str) -> None:
    """A relative offset of a parameter whose nominal value is 0 leaves it 0: refused."""
    for n in names:
        if n != DT and full(nominal)[n] == 0:
            raise StudyInputError(
                f"{what}: {n} is 0 in the nominal set, and a relative offset of 0 is 0: give "
                f"{n} a nominal value (--nominal {n}=VALUE or in --params) or leave it out")


def full(p: dict) -> dict:
    """The set with the FMU's start values where it has no value."""
    return {**DEFAULTS, **p}


def at_temperature(p: dict, dT: float) -> dict:
    """The parameters at T = T_ref + dT, computed as the FMU computes them
    (physics/src/temperature.rs): p*(1 + p_T*(T - T_ref)) where p_T is not 0."""
    q = full(p)
    t_ref = q["T_ref"]
    t = t_ref + dT
    for n in NAMES + ("sigma", "k_exc"):
        coefficient = q[f"{n}_T"]
        if coefficient != 0:
            q[n] = q[n] * (1.0 + coefficient * (t - t_ref))
    return q


def _check_set(p: dict, curve: str, what: str) -> None:
    """The ranges of one parameter set (all of REALS present), at one temperature."""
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
    for name in ("sigma", "k_exc", "epsilon", "tau"):
        if p[name] < 0:
            raise StudyInputError(f"{what}: {name} = {p[name]:g} violates {name} >= 0")
    if p["d"] <= 0:
        raise StudyInputError(f"{what}: d = {p['d']:g} violates d > 0")
    for name in ("sigma", "epsilon"):
        if not math.isfinite(p[name] * p["d"] ** 2):
            raise StudyInputError(f"{what}: {name} = {p[name]:g} violates {name}*d^2 finite")
    if p["epsilon"] > 0 and p["tau"] == 0:
        raise StudyInputError(f"{what}: epsilon = {p['epsilon']:g} violates epsilon = 0 where "
                              "tau = 0 (the second-order term acts through the relaxation)")
    if p["tau"] > 0 and p["sigma"] > 0 and p["epsilon"] == 0 and p["k_exc"] == 0:
        raise StudyInputError(f"{what}: a relaxing eddy field (tau = {p['tau']:g} > 0) without "
                              "epsilon or k_exc cannot be driven by the field: set epsilon > 0 "
                              "or k_exc > 0")


def check_params(p: dict, curve: str, what: str, dT: float = 0.0) -> None:
    """The valid ranges of docs/model.md ("Parameters"), for one full parameter set (the
    FMU's start values where p has none) at T_ref and, for the actuator at T_ref + dT, at
    that temperature."""
    q = full(p)
    for name in REALS:
        x = q[name]
        if not isinstance(x, (int, float)) or isinstance(x, bool) or not math.isfinite(x):
            raise StudyInputError(f"{what}: {name} = {x!r} must be a finite number")
    _check_set(q, curve, what)
    if q["T_ref"] <= 0:
        raise StudyInputError(f"{what}: T_ref = {q['T_ref']:g} violates T_ref > 0")
    if dT != 0:
        t = q["T_ref"] + dT
        if not (math.isfinite(t) and t > 0):
            raise StudyInputError(f"{what}: T = T_ref + dT = {t:g} K violates T > 0")
        if any(q[n] != 0 for n in COEFFICIENTS):
            _check_set(at_temperature(q, dT), curve, f"{what}, at T = {t:g} K")


def _coupling_peak(p: dict, curve: str, lo: float, hi: float) -> list[float]:
    """The dT within (lo, hi) where the coupling bound at T = T_ref + dT is closest to failing,
    if it lies inside: alpha(T)*Ms(T) - s*a(T) (s = 1 Ising, 3 Langevin) is a quadratic in dT,
    every other condition is linear in dT (so checked at lo and hi)."""
    q = full(p)
    s = 1.0 if curve == "Ising" else 3.0
    A, B, C = q["alpha_T"], q["Ms_T"], q["a_T"]
    am = q["alpha"] * q["Ms"]
    if am * A * B == 0:
        return []
    x = (s * q["a"] * C / am - A - B) / (2 * A * B)
    return [x] if lo < x < hi else []


def check_box(nominal: dict, curve: str, box: dict[str, tuple[float, float]], what: str) -> None:
    """Every point of the box must be a valid parameter set: nominal*(1 + offset) for the
    parameters in box (relative offsets), the actuator at T_ref + dT for dT (K, absolute).

    box maps a name to its (min, max) offset. The conditions are monotone in each parameter
    at a given temperature (linear in each, or a ratio of such), so checking the corners is
    enough, with, along dT, the one point inside where the coupling bound (a quadratic in dT)
    may be closest to failing.
    """
    for name, (lo, hi) in box.items():
        u = unit(name)
        scale = 1 if u == "K" else 100
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise StudyInputError(f"{what}: range of {name} must be finite, got {lo:g}..{hi:g}")
        if lo > hi:
            raise StudyInputError(f"{what}: range of {name} has min {lo * scale:g} {u} > "
                                  f"max {hi * scale:g} {u}")
    names = [n for n in box if n != DT]
    q = full(nominal)
    for corner in range(2 ** len(names)):
        p = dict(q)
        for i, name in enumerate(names):
            lo, hi = box[name]
            p[name] = q[name] * (1 + (hi if corner >> i & 1 else lo))
        temps = [0.0]
        if DT in box:
            lo, hi = box[DT]
            temps = [lo, hi] + _coupling_peak(p, curve, lo, hi)
        for dT in temps:
            parts = [f"{n} {100 * (p[n] / q[n] - 1):+g} %" for n in names]
            if DT in box:
                parts.append(f"dT {dT:+g} K")
            check_params(p, curve, f"{what} (at {', '.join(parts)})", dT)


def _number(x, what: str, name: str) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise StudyInputError(f"{what}: {name} must be a number, got {x!r}")
    return float(x)


def enum_value(name: str, x, what: str) -> str:
    """The item name of geometry or drive: given as the FMU's item name (or its number)."""
    items = GEOMETRIES if name == "geometry" else ("field", "flux")
    if isinstance(x, int) and not isinstance(x, bool) and 1 <= x <= len(items):
        x = items[x - 1]
    if x not in items:
        raise StudyInputError(f"{what}: {name} must be {' or '.join(map(repr, items))} (or "
                              f"the item's number), got {x!r}")
    if name == "drive" and x != DRIVE:
        raise StudyInputError(f"{what}: drive = {x!r}: {NOT_SWEPT['drive']} (drive = field)")
    return x


def load_params(path: str) -> tuple[dict, str, str | None]:
    """A ja-fit parameter file: {"Ms", "a", "alpha", "k", "c"[, "anhysteretic"]} (+ errors,
    fit), optionally the dynamic field's and the temperature law's parameters under the FMU's
    names (sigma, d, k_exc, epsilon, tau, geometry; T_ref, Ms_T, ..., k_exc_T) and drive
    (only "field"). Returns (the Real parameters, curve, geometry or None)."""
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
    allowed = REALS + ENUM_KEYS + FILE_EXTRA_KEYS
    unknown = [k for k in obj if k not in allowed]
    if unknown:
        raise StudyInputError(f"{what}: unknown key(s) {', '.join(map(repr, unknown))} "
                              f"(allowed: {', '.join(allowed)})")
    missing = [n for n in NAMES if n not in obj]
    if missing:
        raise StudyInputError(f"{what}: missing {', '.join(missing)}")
    p = {n: _number(obj[n], what, n) for n in REALS if n in obj}
    curve = obj.get("anhysteretic", "Ising")
    if curve not in CURVES:
        raise StudyInputError(f"{what}: anhysteretic must be \"Ising\" or \"Langevin\", "
                              f"got {curve!r}")
    geometry = enum_value("geometry", obj["geometry"], what) if "geometry" in obj else None
    if "drive" in obj:
        enum_value("drive", obj["drive"], what)
    check_params(p, curve, what)
    return p, curve, geometry


def parse_assignments(texts, what: str) -> dict:
    """NAME=VALUE[,NAME=VALUE...] (repeatable): Real parameters as numbers, geometry (and
    drive) as item names; each name at most once."""
    out: dict = {}
    for text in texts or ():
        for item in (s.strip() for s in text.split(",")):
            if not item:
                continue
            name, sep, value = (s.strip() for s in item.partition("="))
            if not sep or not name:
                raise StudyInputError(f"{what}: {item!r} is not NAME=VALUE")
            if name in out:
                raise StudyInputError(f"{what}: {name} is given twice")
            if name in ENUM_KEYS:
                out[name] = enum_value(name, value, what)
                continue
            if name not in REALS:
                hint = f"; {NOT_SWEPT[name]}" if name in NOT_SWEPT else ""
                raise StudyInputError(f"{what}: unknown parameter {name!r} (the parameters are "
                                      f"{', '.join(REALS + ('geometry',))}){hint}")
            try:
                x = float(value)
            except ValueError:
                raise StudyInputError(f"{what}: {name} = {value!r} is not a number") from None
            if not math.isfinite(x):
                raise StudyInputError(f"{what}: {name} = {value} must be a finite number")
            out[name] = x
    return out
