"""Command line of the study: arguments, and every check of them before any work starts.

    python -m study [options]          (with examples/ on the Python path; scripts/study.sh)

A bad argument ends the command with exit status 2 and one line naming what is wrong, before
the FMU is run or a worker is started.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
from dataclasses import dataclass, field

import numpy as np

from . import native
from .params import (DEFAULTS, DT, DYNAMIC, NAMES, PAPER, REALS, SWEEPABLE, TEMPERATURE,
                     StudyInputError, check_box, check_names, check_params, check_relative,
                     load_params, parse_assignments, unit)
from .signals import WAVES, Timing, parse_signal

PARTS = ("mismatch", "sobol", "envelope")
#: default signals: for the paper's parameters the main job's amplitude 6.5e5 A/m (its
#: "85 % of Ms", Fig. 5), for other nominal parameters 0.85 Ms; and 0.5 Ms
DEFAULT_SIGNALS = dict(paper="triangle:6.5e5,sine:6.5e5,triangle:0.5Ms,sine:0.5Ms",
                       other="triangle:0.85Ms,sine:0.85Ms,triangle:0.5Ms,sine:0.5Ms")
DEFAULT_SOBOL_SIGNALS = dict(paper="triangle:6.5e5", other="triangle:0.85Ms")


@dataclass
class Config:
    """Everything the study needs, validated."""

    fmu: str
    fmu_data: bytes
    out: str
    nominal: dict
    curve: str
    params_source: str
    parts: tuple
    serial: bool
    workers: int | None
    scheduler: str | None
    connect_timeout: float
    batch_size: int
    timing: Timing
    progress: bool
    driver: str = "native"
    #: the eddy currents' geometry of both instances (None: not set, the FMU's start value)
    geometry: str | None = None
    #: the actuator at T_ref + dT, the compensator at T_ref (the designs have dT)
    temperature: bool = False
    #: the parameters in which the compensator differs from the nominal set
    compensator: dict = field(default_factory=dict)
    # mismatch curves
    mismatch_params: tuple = NAMES
    mismatch_range: tuple = (-0.30, 0.30)
    mismatch_points: int = 25
    mismatch_signals: tuple = ()
    mismatch_freqs: tuple = (1.0,)
    mismatch_dT: tuple = (-50.0, 50.0)  # K
    # global sensitivity
    sobol_params: tuple = NAMES
    sobol_bounds: dict = field(default_factory=dict)  # name -> (lo, hi), relative; dT in K
    sobol_n: int = 4096
    sobol_signals: tuple = ()
    sobol_freqs: tuple = (1.0,)
    seed: int = 0
    # envelope
    amp_limit: float = 1.3e5
    amp_slew: float = 2.0e6
    envelope_waves: tuple = WAVES
    envelope_amplitudes: tuple = ()
    envelope_freqs: tuple = ()
    threshold: float = 1.0


def _signals(text: str, what: str, Ms: float) -> tuple:
    try:
        out = tuple(parse_signal(s, Ms) for s in _list(text))
    except ValueError as e:
        raise StudyInputError(f"{what}: {e}") from None
    if not out:
        raise StudyInputError(f"{what}: no signal")
    return out


def _list(text: str) -> list[str]:
    return [s.strip() for s in text.split(",") if s.strip()]


def _percent_range(text: str, what: str, unit: str = "%") -> tuple[float, float]:
    """MIN:MAX in percent (returned as fractions), or with unit "K" in kelvin (as given)."""
    m = re.fullmatch(r"\s*([-+]?[\d.eE+-]+)\s*:\s*([-+]?[\d.eE+-]+)\s*", text)
    example = "in percent, e.g. -30:30" if unit == "%" else "in K, e.g. -20:20"
    try:
        lo, hi = float(m.group(1)), float(m.group(2))
    except (AttributeError, ValueError):
        raise StudyInputError(f"{what}: {text!r} is not MIN:MAX {example}") from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise StudyInputError(f"{what}: {text!r} must be finite")
    if lo > hi:
        raise StudyInputError(f"{what}: min {lo:g} {unit} > max {hi:g} {unit}")
    return (lo / 100, hi / 100) if unit == "%" else (lo, hi)


def _freqs(text: str, what: str) -> tuple:
    freqs = _grid(text, what, log=True)
    if not all(f > 0 for f in freqs):
        raise StudyInputError(f"{what}: frequencies must be > 0")
    return freqs


def _grid(text: str, what: str, log: bool) -> tuple:
    """START:STOP:COUNT (evenly, or logarithmically spaced) or a comma list of values."""
    try:
        if ":" in text:
            a, b, n = text.split(":")
            a, b, n = float(a), float(b), int(n)
            if n <= 0:
                raise StudyInputError(f"{what}: count {n} must be positive")
            if a > b:
                raise StudyInputError(f"{what}: start {a:g} > stop {b:g}")
            if log and a <= 0:
                raise StudyInputError(f"{what}: {a:g} must be > 0")
            vals = np.geomspace(a, b, n) if log else np.linspace(a, b, n)
        else:
            vals = np.array([float(x) for x in _list(text)])
    except ValueError:
        raise StudyInputError(f"{what}: {text!r} is not START:STOP:COUNT or a list of numbers") \
            from None
    if len(vals) == 0 or not np.all(np.isfinite(vals)):
        raise StudyInputError(f"{what}: {text!r} gives no finite values")
    return tuple(float(v) for v in np.round(vals, 12))


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="study", description="Robustness and sensitivity of the inverse compensator: "
        "mismatch curves, Sobol indices and the amplifier's operating envelope, through the "
        "packaged FMU, on Dask. Ranges that start with a minus sign are given with '=', "
        "e.g. --mismatch-range=-30:30.", formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    g = p.add_argument_group("model and output")
    g.add_argument("--fmu", default="target/fmu/JilesAtherton.fmu", help="the packaged FMU")
    g.add_argument("--params", help="nominal parameters from a ja-fit JSON file "
                   "(if not given: the paper's Ms=7.65e5, a=1.5e5, alpha=0.032, k=5000, c=0.18, "
                   "Ising); beside Ms, a, alpha, k, c and anhysteretic it may give the dynamic "
                   "field's and the temperature law's parameters under the FMU's names")
    g.add_argument("--nominal", action="append", metavar="NAME=VALUE,...",
                   help="nominal parameters in place of or beside the paper's or the file's "
                   f"(repeatable): {', '.join(REALS)} (the FMU's units: sigma S/m, d m, k_exc "
                   "A/m/(T/s)^0.5, epsilon F/m, tau s, T_ref K, coefficients 1/K) and "
                   "geometry=lamination|rod, e.g. --nominal sigma=1.7e6,d=3.2e-3,k_exc=20; "
                   "those not given keep the FMU's start values")
    g.add_argument("--compensator", action="append", metavar="NAME=VALUE,...",
                   help="parameters in which the compensator differs from the nominal set, "
                   f"which the actuator has (repeatable; of {', '.join(NAMES + DYNAMIC)}), e.g. "
                   "--compensator sigma=0,k_exc=0 for a static compensator on a dynamic "
                   "actuator")
    g.add_argument("--out", default="results/study", help="figures, data and the resumable runs")
    g.add_argument("--parts", default=",".join(PARTS), help="which parts")
    g.add_argument("--steps-per-period", type=int, default=1000,
                   help="communication steps per period of u_d (1000: h = 1 ms at 1 Hz)")
    g.add_argument("--periods", type=float, default=2.0, help="periods of u_d per simulation")
    g = p.add_argument_group("engine")
    g.add_argument("--serial", action="store_true", help="no Dask: run in this process")
    g.add_argument("--workers", type=int, help="LocalCluster worker processes (if not given: "
                   "one per core)")
    g.add_argument("--scheduler", help="address of an existing Dask scheduler, e.g. "
                   "tcp://10.0.0.5:8786, instead of a LocalCluster")
    g.add_argument("--connect-timeout", type=float, default=10.0,
                   help="seconds to wait for --scheduler")
    g.add_argument("--batch-size", type=int, default=256,
                   help="simulations per task (at most: fewer, down to 32, where a part would "
                   "have fewer than 2 tasks per worker thread)")
    g.add_argument("--driver", choices=native.DRIVERS, default="native",
                   help="what runs the FMU: native, the compiled driver (examples/study/driver/, "
                   "built by scripts/setup.sh), whole batches through the FMU's C ABI; fmpy, "
                   "the reference, FMPy's calls from Python (the same results bit for bit, "
                   "about 20 times slower)")
    g.add_argument("--no-progress", action="store_true", help="no progress bar")
    g = p.add_argument_group("mismatch curves (one actuator parameter off at a time)")
    g.add_argument("--mismatch-params", default=",".join(NAMES),
                   help=f"parameters to vary, of {', '.join(SWEEPABLE)}; dT: the actuator at "
                   "T_ref + dT, the compensator at T_ref")
    g.add_argument("--mismatch-range", default="-30:30", help="MIN:MAX offset in %% of nominal")
    g.add_argument("--mismatch-dT", default="-50:50",
                   help="MIN:MAX of dT in K (with dT in --mismatch-params)")
    g.add_argument("--mismatch-points", type=int, default=25, help="offsets from MIN to MAX")
    g.add_argument("--mismatch-signals",
                   help="list of WAVE:AMPLITUDE (at --mismatch-freqs), amplitude in A/m or "
                   "as a fraction of Ms (0.5Ms); if not given: " + DEFAULT_SIGNALS["paper"]
                   + " for the paper's parameters (6.5e5 A/m is the main job's 0.85 Ms), "
                   + DEFAULT_SIGNALS["other"] + " with --params or another Ms")
    g.add_argument("--mismatch-freqs", default="1",
                   help="frequencies of the signals, Hz: a list or START:STOP:COUNT "
                   "(log-spaced); every signal at each")
    g = p.add_argument_group("global sensitivity (Sobol indices of the RMS tracking error)")
    g.add_argument("--sobol-params", default=",".join(NAMES),
                   help="parameters to vary (as --mismatch-params)")
    g.add_argument("--sobol-range", type=float, default=10.0,
                   help="every varied parameter uniformly within +-this %%")
    g.add_argument("--range", action="append", default=None, metavar="NAME=MIN:MAX",
                   help="range of one parameter in %% (overrides --sobol-range; repeatable); "
                   "of dT in K, and required for it, e.g. --range=dT=-20:20")
    g.add_argument("--sobol-n", type=int, default=4096,
                   help="Saltelli base sample N (simulations: N*(D+2) per signal)")
    g.add_argument("--sobol-signals",
                   help="signals (as --mismatch-signals), each with its own indices; if not "
                   f"given: {DEFAULT_SOBOL_SIGNALS['paper']} for the paper's parameters, "
                   f"{DEFAULT_SOBOL_SIGNALS['other']} with --params or another Ms")
    g.add_argument("--sobol-freqs", default="1",
                   help="frequencies of the signals (as --mismatch-freqs), each with its own "
                   "indices")
    g.add_argument("--seed", type=int, default=0, help="seed of the Sobol' sequence scrambling "
                   "and of the bootstrap")
    g = p.add_argument_group("operating envelope (the nominal actuator behind the Fig. 6 "
                             "amplifier)")
    g.add_argument("--amp-limit", type=float, default=1.3e5, help="magnitude limit, A/m")
    g.add_argument("--amp-slew", type=float, default=2.0e6, help="slew-rate limit, A/m/s")
    g.add_argument("--envelope-waves", default=",".join(WAVES), help="waveforms")
    g.add_argument("--envelope-amplitudes", default="0.05:0.95:19",
                   help="START:STOP:COUNT or list, fraction of Ms")
    g.add_argument("--envelope-freqs", default="0.1:100:16",
                   help="START:STOP:COUNT (log-spaced) or list, Hz")
    g.add_argument("--envelope-threshold", type=float, default=1.0,
                   help="max tracking error of the envelope's region, %%")
    return p


def config(argv=None) -> Config:
    """Parses and checks everything except the scheduler (checked when connecting)."""
    a = parser().parse_args(argv)

    parts = tuple(_list(a.parts))
    bad = [x for x in parts if x not in PARTS]
    if bad or not parts:
        raise StudyInputError(f"--parts: unknown part(s) {', '.join(map(repr, bad))} "
                              f"(choose from {', '.join(PARTS)})")
    for name, value in (("--batch-size", a.batch_size), ("--mismatch-points", a.mismatch_points),
                        ("--sobol-n", a.sobol_n), ("--steps-per-period", a.steps_per_period)):
        if value <= 0:
            raise StudyInputError(f"{name}: {value} must be positive")
    if a.workers is not None and a.workers <= 0:
        raise StudyInputError(f"--workers: {a.workers} must be positive")
    if not (math.isfinite(a.periods) and a.periods > 0):
        raise StudyInputError(f"--periods: {a.periods:g} must be positive")
    if a.serial and (a.scheduler or a.workers):
        raise StudyInputError("--serial runs in this process: no --workers or --scheduler")
    if a.scheduler and a.workers:
        raise StudyInputError("--workers sets up a LocalCluster: not with --scheduler")
    if a.scheduler is not None and not re.fullmatch(r"(tcp|tls|inproc|ucx|ws|wss)://\S+|\S+:\d+",
                                                    a.scheduler):
        raise StudyInputError(f"--scheduler: {a.scheduler!r} is not an address like "
                              "tcp://HOST:PORT")
    if a.seed < 0:
        raise StudyInputError(f"--seed: {a.seed} must be >= 0")
    if not (a.connect_timeout > 0):
        raise StudyInputError(f"--connect-timeout: {a.connect_timeout:g} must be positive")

    geometry = None
    if a.params:
        nominal, curve, geometry = load_params(a.params)
        source = a.params
    else:
        nominal, curve, source = dict(PAPER), "Ising", "paper"
    kind = "paper" if source == "paper" else "other"
    given = parse_assignments(a.nominal, "--nominal")
    if given:
        source += " with --nominal " + ",".join(
            f"{n}={v:g}" if isinstance(v, float) else f"{n}={v}" for n, v in given.items())
        geometry = given.pop("geometry", geometry)
        given.pop("drive", None)  # "field", checked
        nominal.update(given)
        if nominal["Ms"] != PAPER["Ms"]:
            kind = "other"
        check_params(nominal, curve, "--nominal")
    comp = parse_assignments(a.compensator, "--compensator")
    bad = [n for n in comp if n not in NAMES + DYNAMIC]
    if bad:
        raise StudyInputError(f"--compensator: {', '.join(bad)}: only the parameters of the "
                              "static model and of the dynamic field "
                              f"({', '.join(NAMES + DYNAMIC)}) may differ for the compensator "
                              "(it runs at T_ref)")
    check_params({**nominal, **comp}, curve, "--compensator")
    if a.mismatch_signals is None:
        a.mismatch_signals = DEFAULT_SIGNALS[kind]
    if a.sobol_signals is None:
        a.sobol_signals = DEFAULT_SOBOL_SIGNALS[kind]

    mm_params = tuple(_list(a.mismatch_params))
    check_names(mm_params, "--mismatch-params")
    mm_range = _percent_range(a.mismatch_range, "--mismatch-range")
    mm_dT = _percent_range(a.mismatch_dT, "--mismatch-dT", "K")
    mm_signals = _signals(a.mismatch_signals, "--mismatch-signals", nominal["Ms"])
    mm_freqs = _freqs(a.mismatch_freqs, "--mismatch-freqs")
    sb_params = tuple(_list(a.sobol_params))
    check_names(sb_params, "--sobol-params")
    if not sb_params:
        raise StudyInputError("--sobol-params: no parameter")
    if not (math.isfinite(a.sobol_range) and a.sobol_range >= 0):
        raise StudyInputError(f"--sobol-range: {a.sobol_range:g} must be >= 0")
    bounds = {n: (-a.sobol_range / 100, a.sobol_range / 100) for n in sb_params}
    ranged = set()
    for spec in a.range or ():
        name, sep, rng = spec.partition("=")
        name = name.strip()
        if not sep:
            raise StudyInputError(f"--range: {spec!r} is not NAME=MIN:MAX")
        check_names([name], "--range")
        if name not in sb_params:
            raise StudyInputError(f"--range: {name} is not among --sobol-params "
                                  f"({', '.join(sb_params)})")
        bounds[name] = _percent_range(rng, f"--range {name}", unit(name))
        ranged.add(name)
    if DT in sb_params and DT not in ranged and "sobol" in parts:
        raise StudyInputError("--sobol-params: dT is an absolute offset in K, not in % of a "
                              "nominal value: give its range with --range, e.g. "
                              "--range=dT=-20:20")
    flat = [n for n, (lo, hi) in bounds.items() if lo == hi]
    if flat and "sobol" in parts:
        raise StudyInputError(f"Sobol range of {', '.join(flat)} is empty (min = max): "
                              "leave it out of --sobol-params")
    # a relative offset needs a nominal value other than 0; every swept parameter and every
    # one the compensator sets gets a column of the design (at the FMU's start value where
    # the nominal set has none)
    swept = (mm_params if "mismatch" in parts else ()) + (sb_params if "sobol" in parts else ())
    if "mismatch" in parts:
        check_relative(nominal, mm_params, "--mismatch-params")
    if "sobol" in parts:
        check_relative(nominal, sb_params, "--sobol-params")
    for n in tuple(comp) + swept:
        if n != DT and n not in nominal:
            nominal[n] = DEFAULTS[n]
    temperature = DT in swept or any(n in nominal for n in TEMPERATURE)
    if temperature:
        nominal.setdefault("T_ref", DEFAULTS["T_ref"])
    nominal = {n: nominal[n] for n in REALS if n in nominal}
    sb_signals = _signals(a.sobol_signals, "--sobol-signals", nominal["Ms"])

    env_waves = tuple(_list(a.envelope_waves))
    bad = [w for w in env_waves if w not in WAVES]
    if bad or not env_waves:
        raise StudyInputError(f"--envelope-waves: unknown waveform(s) {', '.join(map(repr, bad))}"
                              f" (choose from {', '.join(WAVES)})")
    amps = _grid(a.envelope_amplitudes, "--envelope-amplitudes", log=False)
    if not all(0 < x < 1 for x in amps):
        raise StudyInputError("--envelope-amplitudes: amplitudes must be fractions of Ms in (0, 1)")
    freqs = _grid(a.envelope_freqs, "--envelope-freqs", log=True)
    if not all(f > 0 for f in freqs):
        raise StudyInputError("--envelope-freqs: frequencies must be > 0")
    for name, x in (("--amp-limit", a.amp_limit), ("--amp-slew", a.amp_slew)):
        if not x > 0:  # inf allowed: no limit
            raise StudyInputError(f"{name}: {x:g} must be > 0 (inf for no limit)")
    if not (math.isfinite(a.envelope_threshold) and a.envelope_threshold > 0):
        raise StudyInputError(f"--envelope-threshold: {a.envelope_threshold:g} must be > 0")

    sb_freqs = _freqs(a.sobol_freqs, "--sobol-freqs")

    # every actuator the study will build must be a valid parameter set (docs/model.md)
    if "mismatch" in parts:
        for n in mm_params:
            if n == DT:
                check_box(nominal, curve, {DT: mm_dT}, "--mismatch-dT")
            else:
                check_box(nominal, curve, {n: mm_range}, f"--mismatch-range for {n}")
        check_box(nominal, curve, {"k": (-0.1, 0.1), "a": (-0.1, 0.1)}, "Fig. 5(b) case")
    if "sobol" in parts:
        check_box(nominal, curve, bounds, "Sobol ranges")

    from .simulate import GEOMETRY_VARIABLE, TEMPERATURE_VARIABLE, read_fmu  # reads the file

    needs = {n: "Real" for n in nominal}
    if temperature:
        needs[TEMPERATURE_VARIABLE] = "Real"
    if geometry is not None:
        needs[GEOMETRY_VARIABLE] = "Enumeration"
    fmu_data = read_fmu(a.fmu, here=not a.scheduler, needs=needs)  # a cluster's machines may differ
    if a.driver == "native" and native.installed_sha() is None:
        raise StudyInputError(f"--driver native: the native driver ({native.MODULE}) is not "
                              "installed in this environment (scripts/setup.sh builds it); "
                              "--driver fmpy runs without it")
    return Config(
        fmu=a.fmu, fmu_data=fmu_data, out=a.out, nominal=nominal, curve=curve,
        params_source=source, parts=parts, serial=a.serial, workers=a.workers,
        scheduler=a.scheduler, connect_timeout=a.connect_timeout, batch_size=a.batch_size,
        timing=Timing(a.steps_per_period, a.periods), progress=not a.no_progress,
        driver=a.driver, geometry=geometry, temperature=temperature, compensator=comp,
        mismatch_params=mm_params, mismatch_range=mm_range, mismatch_points=a.mismatch_points,
        mismatch_signals=mm_signals, mismatch_freqs=mm_freqs, mismatch_dT=mm_dT,
        sobol_params=sb_params, sobol_bounds=bounds, sobol_n=a.sobol_n,
        sobol_signals=sb_signals, sobol_freqs=sb_freqs, seed=a.seed, amp_limit=a.amp_limit,
        amp_slew=a.amp_slew, envelope_waves=env_waves, envelope_amplitudes=amps,
        envelope_freqs=freqs, threshold=a.envelope_threshold)


def main(argv=None) -> int:
    from .run import run_study

    try:
        cfg = config(argv)
        return run_study(cfg)
    except StudyInputError as e:
        print(f"study: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("study: interrupted; finished batches are kept, the same command resumes",
              file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
