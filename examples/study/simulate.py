"""Simulations through the packaged FMU in FMPy: compensator -> [amplifier] -> actuator.

Two FMU2Slave instances of JilesAtherton.fmu are connected in the same communication step,
exactly as in the main job (examples/paper_experiment.py, `compensated`): set the
compensator's u_d (the value at the step's start, and the derivative that takes it linearly
to the new value), step, read v; pass v [through the amplifier] to the actuator's H the same
way, step, read M. The same calls with the same numbers give the same results bit for bit.

The loop calls FMPy's fmi2* functions (which check every status) with ctypes arrays that are
allocated once per simulation, instead of FMPy's convenience methods that build new arrays
on every call: a third of the cost, the same FMI calls.

An FMU is identified by the SHA-256 of its bytes. `install_fmu(data)` extracts it once per
process into a private temporary folder (no shared file system is assumed) and keeps the
extracted copy for every later simulation in that process; `runner_for(sha)` finds it, or on
a Dask worker installs it from the copy the engine uploaded to that worker.
"""

from __future__ import annotations

import atexit
import hashlib
import io
import os
import shutil
import tempfile
import threading
import time
import zipfile
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .params import CURVE_CODE, NAMES, StudyInputError
from .signals import WAVES, Timing, time_axis, waveform

#: variables the study needs, with their types
REQUIRED = dict(u_d="Real", H="Real", v="Real", M="Real", Ms="Real", a="Real", alpha="Real",
                k="Real", c="Real", v_max="Real", anhysteretic="Enumeration")

#: per-process cache: FMU hash -> FmuRunner, and how often each FMU was extracted here
_RUNNERS: dict[str, "FmuRunner"] = {}
EXTRACTIONS: dict[str, int] = {}
_LOCK = threading.Lock()


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def read_fmu(path: str, here: bool = True) -> bytes:
    """The FMU's bytes, after checking that it is an FMI 2.0 co-simulation FMU of this model
    and, if `here` (the simulations run on this machine), that it has a binary for it."""
    if not os.path.isfile(path):
        raise StudyInputError(f"FMU {path}: no such file (build it with ./package.sh)")
    with open(path, "rb") as fh:
        data = fh.read()
    check_fmu(data, path, here)
    return data


def check_fmu(data: bytes, what: str = "FMU", here: bool = True) -> None:
    from fmpy import platform, read_model_description, supported_platforms

    if not zipfile.is_zipfile(io.BytesIO(data)):
        raise StudyInputError(f"FMU {what}: not a zip archive, so not an FMU")
    try:
        md = read_model_description(io.BytesIO(data), validate=False)
    except Exception as e:  # fmpy raises several kinds
        raise StudyInputError(f"FMU {what}: no valid modelDescription.xml ({e})") from None
    if md.fmiVersion != "2.0":
        raise StudyInputError(f"FMU {what}: FMI version {md.fmiVersion}, the study needs 2.0")
    if md.coSimulation is None:
        raise StudyInputError(f"FMU {what}: has no co-simulation interface")
    types = {v.name: v.type for v in md.modelVariables}
    bad = [f"{n} ({t})" for n, t in REQUIRED.items() if types.get(n) != t]
    if bad:
        raise StudyInputError(f"FMU {what}: lacks the variables {', '.join(bad)} of the "
                              "Jiles-Atherton model")
    if here:
        platforms = supported_platforms(io.BytesIO(data))
        if platform not in platforms:
            raise StudyInputError(f"FMU {what}: has no binary for this machine ({platform}; it "
                                  f"has {', '.join(platforms) or 'none'})")


class FmuRunner:
    """One extracted FMU in this process: makes instances and runs the compensated chain."""

    def __init__(self, data: bytes, parent: str | None = None):
        """parent: the folder for the extracted copy (default: the system's temporary one)."""
        from fmpy import extract, read_model_description

        self.sha = sha256(data)
        self.dir = tempfile.mkdtemp(prefix="ja-study-fmu-", dir=parent)
        fmu_path = os.path.join(self.dir, "model.fmu")
        with open(fmu_path, "wb") as fh:
            fh.write(data)
        self.md = read_model_description(fmu_path, validate=False)
        self.unzipdir = extract(fmu_path, unzipdir=os.path.join(self.dir, "x"))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self._local = threading.local()
        atexit.register(self.cleanup)

    def cleanup(self) -> None:
        self._drop_pair()
        shutil.rmtree(self.dir, ignore_errors=True)

    def _new_slave(self, name: str):
        from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
        from fmpy.fmi2 import fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
        from fmpy import calloc, free

        slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzipdir,
                          modelIdentifier=self.md.coSimulation.modelIdentifier,
                          instanceName=name)
        cb = fmi2CallbackFunctions()  # quiet: saturation is counted from the step status
        cb.logger = fmi2CallbackLoggerTYPE(lambda env, inst, status, cat, msg: None)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        slave._study_callbacks = cb  # kept alive with the slave
        slave.instantiate(callbacks=cb, loggingOn=False)
        return slave

    def _initialize(self, slave, params: dict, curve: str) -> None:
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.setReal([self.vr[n] for n in NAMES], [float(params[n]) for n in NAMES])
        slave.setInteger([self.vr["anhysteretic"]], [CURVE_CODE[curve]])
        slave.exitInitializationMode()

    def _pair(self, nominal: dict, actuator: dict, curve: str):
        """The compensator and actuator instances of this thread, initialized.

        Made once per thread and reused: fmi2Reset takes an instance back to the state right
        after fmi2Instantiate (start values, demagnetized), which is cheaper than FMPy's new
        FMU2Slave (it loads the library and builds its function table every time). The
        results are the same bit for bit (tests: the main job makes new instances).
        """
        pair = getattr(self._local, "pair", None)
        if pair is None:
            pair = self._local.pair = (self._new_slave("compensator"), self._new_slave("actuator"))
        else:
            for s in pair:
                s.reset()
        self._initialize(pair[0], nominal, curve)
        self._initialize(pair[1], actuator, curve)
        return pair

    def _drop_pair(self) -> None:
        pair = getattr(self._local, "pair", None)
        self._local.pair = None
        for s in pair or ():
            try:
                s.freeInstance()
            except Exception:
                pass

    def run(self, nominal: dict, actuator: dict, curve: str, ud: np.ndarray, step: float,
            amp_limit: float = np.inf, amp_slew: float = np.inf, profile: dict | None = None):
        """u_d -> compensator(nominal) -> [amplifier] -> actuator(actuator) -> u.

        Returns dict(v, H, u, saturated) with saturated the number of compensator steps that
        returned fmi2Warning (v at its limit). `profile`, if given, collects the time spent in
        the FMU's fmi2DoStep calls (bench.py).
        """
        from fmpy.fmi2 import fmi2Integer, fmi2Real, fmi2ValueReference

        try:
            comp, act = self._pair(nominal, actuator, curve)
        except Exception:
            self._drop_pair()
            raise
        try:
            vr = {n: (fmi2ValueReference * 1)(self.vr[n]) for n in ("u_d", "H", "v", "M")}
            order = (fmi2Integer * 1)(1)
            val, der, out = (fmi2Real * 1)(), (fmi2Real * 1)(), (fmi2Real * 1)()
            cc, ca = comp.component, act.component
            c_set, c_der, c_get = comp.fmi2SetReal, comp.fmi2SetRealInputDerivatives, comp.fmi2GetReal
            a_set, a_der, a_get = act.fmi2SetReal, act.fmi2SetRealInputDerivatives, act.fmi2GetReal
            c_step, a_step = comp.fmi2DoStep, act.fmi2DoStep
            if profile is not None:
                c_step, a_step = _timed_step(comp, profile), _timed_step(act, profile)
            vr_ud, vr_H, vr_v, vr_M = vr["u_d"], vr["H"], vr["v"], vr["M"]
            limited = np.isfinite(amp_limit) or np.isfinite(amp_slew)
            dmax = amp_slew * step
            n = len(ud)
            v, H, u = np.empty(n), np.empty(n), np.empty(n)
            last_ud = last_H = amp_out = t = 0.0
            saturated = 0
            for i in range(n):
                target = float(ud[i])
                val[0] = last_ud
                c_set(cc, vr_ud, 1, val)
                der[0] = (target - last_ud) / step
                c_der(cc, vr_ud, 1, order, der)
                saturated += c_step(cc, t, step, 1) == 1
                c_get(cc, vr_v, 1, out)
                vi = out[0]
                last_ud = target
                if limited:  # magnitude and slew-rate limit, as the main job's Amplifier
                    d = vi - amp_out
                    d = dmax if d > dmax else (-dmax if d < -dmax else d)
                    amp_out = amp_out + d
                    amp_out = amp_limit if amp_out > amp_limit else (
                        -amp_limit if amp_out < -amp_limit else amp_out)
                    hi = amp_out
                else:
                    hi = vi
                val[0] = last_H
                a_set(ca, vr_H, 1, val)
                der[0] = (hi - last_H) / step
                a_der(ca, vr_H, 1, order, der)
                a_step(ca, t, step, 1)
                a_get(ca, vr_M, 1, out)
                v[i], H[i], u[i] = vi, hi, out[0]
                last_H = hi
                t += step
            for s in (comp, act):
                s.terminate()
        except BaseException:  # an instance in an unknown state is not reused
            self._drop_pair()
            raise
        return dict(v=v, H=H, u=u, saturated=saturated)


def _timed_step(slave, profile: dict):
    """fmi2DoStep straight through ctypes, timed; FMPy's status check kept."""
    from fmpy.fmi1 import FMICallException

    raw = slave._functions["fmi2DoStep"]
    clock = time.perf_counter_ns

    def step(c, t, h, flag):
        t0 = clock()
        res = raw(c, t, h, flag)
        profile["fmu_ns"] = profile.get("fmu_ns", 0) + clock() - t0
        profile["steps"] = profile.get("steps", 0) + 1
        if res > 1:
            raise FMICallException(function="fmi2DoStep", status=res)
        return res

    return step


def install_fmu(data: bytes, parent: str | None = None) -> FmuRunner:
    """The runner of these FMU bytes in this process; extracts them on first use only."""
    key = sha256(data)
    with _LOCK:
        runner = _RUNNERS.get(key)
        if runner is None:
            runner = _RUNNERS[key] = FmuRunner(data, parent)
            EXTRACTIONS[key] = EXTRACTIONS.get(key, 0) + 1
        return runner


def fmu_file_name(key: str) -> str:
    """The FMU's file name in a Dask worker's local directory (engine.py uploads it)."""
    return f"ja-study-{key[:16]}.fmu"


def runner_for(key: str) -> FmuRunner:
    """The FMU with this hash, extracted in this process: installed by install_fmu, or, in a
    Dask worker, from the file the engine uploaded to the worker's local directory."""
    runner = _RUNNERS.get(key)
    if runner is not None:
        return runner
    try:
        from distributed import get_worker

        local = get_worker().local_directory
    except (ImportError, ValueError):  # not in a Dask worker
        local = None
    path = local and os.path.join(local, fmu_file_name(key))
    if path is None or not os.path.isfile(path):
        raise RuntimeError(f"FMU {key[:12]} is not installed in process {os.getpid()}")
    with open(path, "rb") as fh:
        data = fh.read()
    if sha256(data) != key:
        raise RuntimeError(f"{path}: not the FMU {key[:12]}")
    # extracted into the worker's own directory, which Dask removes with the worker
    return install_fmu(data, parent=local)


def percent_errors(y: np.ndarray, ref: np.ndarray, amplitude: float) -> tuple[float, float]:
    """(max, RMS) of |y - ref| in percent of the amplitude, as the main job computes them."""
    e = (np.asarray(y) - np.asarray(ref)) / amplitude * 100.0
    return float(np.max(np.abs(e))), float(np.sqrt(np.mean(e**2)))


#: the columns of a design the FMU model reads
DESIGN_COLUMNS = NAMES + ("wave", "amp", "freq", "amp_limit", "amp_slew")
#: the columns it returns
OUTPUT_COLUMNS = ("max_err", "rms_err", "peak_v", "limited", "saturated")


@dataclass(frozen=True)
class FmuModel:
    """The tracking error of the mismatched chain, one design row per simulation.

    Design columns: the actuator's Ms, a, alpha, k, c; wave (index into signals.WAVES); amp
    (u_d amplitude, A/m); freq (Hz); amp_limit, amp_slew (the
    amplifier's limits, inf for none). Outputs: max_err, rms_err (% of the amplitude), peak_v
    (A/m), limited (fraction of the steps the amplifier changed v), saturated (compensator
    steps at v_max).
    """

    fmu_sha: str
    nominal: tuple  # ((name, value), ...) in NAMES order
    curve: str = "Ising"
    timing: Timing = field(default_factory=Timing)
    inputs = DESIGN_COLUMNS

    def describe(self) -> dict:
        return dict(model="fmu", fmu_sha256=self.fmu_sha, nominal=dict(self.nominal),
                    curve=self.curve, steps_per_period=self.timing.steps_per_period,
                    periods=self.timing.periods)

    def __call__(self, design: pd.DataFrame) -> pd.DataFrame:
        runner = runner_for(self.fmu_sha)
        nominal = dict(self.nominal)
        rows = []
        for r in design.itertuples(index=False):
            act = {n: float(getattr(r, n)) for n in NAMES}
            A = float(r.amp)
            freq = float(r.freq)
            t = time_axis(freq, self.timing)
            ud = waveform(WAVES[int(r.wave)], t, A, freq)
            res = runner.run(nominal, act, self.curve, ud, self.timing.step(freq),
                             float(r.amp_limit), float(r.amp_slew))
            emax, erms = percent_errors(res["u"], ud, A)
            gap = np.abs(res["H"] - res["v"])
            limited = gap > 1e-6 * float(r.amp_limit) if np.isfinite(r.amp_limit) else gap > 0
            rows.append((emax, erms, float(np.max(np.abs(res["v"]))), float(np.mean(limited)),
                         int(res["saturated"])))
        out = pd.DataFrame(rows, columns=list(OUTPUT_COLUMNS), index=design.index)
        return out.astype(dict(saturated="int64"))
