"""Simulations through the packaged FMU: compensator -> [amplifier] -> actuator.

Two instances of JilesAtherton.fmu are connected in the same communication step, exactly as
in the main job (examples/paper_experiment.py, `compensated`): set the compensator's u_d (the
value at the step's start, and the derivative that takes it linearly to the new value), step,
read v; pass v [through the amplifier] to the actuator's H the same way, step, read M. The
same calls with the same numbers give the same results bit for bit.

Two drivers make these calls:

* `native` (the default): the compiled module of examples/study/driver/ (native.py finds
  it) loads the FMU's library through its C ABI and runs a whole batch of simulations per
  call, the input arrays computed here with numpy;
* `fmpy`, the reference: FMPy's fmi2* functions (which check every status) with ctypes
  arrays allocated once per simulation, one Python call per FMI call.

Both read the value references and types from the FMU's model description by name (the
values of enumeration items too) and set the variables they are given in initialization
mode (Real, then Integer and Enumeration, then Boolean, one call per type): the parameters,
and with a temperature the input T, which then holds over the simulation. So a new
parameter of the FMU needs no change here or in the native code.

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
import pathlib
import shutil
import tempfile
import threading
import time
import zipfile
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from . import native
from .params import DT, NAMES, StudyInputError
from .signals import WAVES, Timing, time_axis, waveform

#: variables the study needs, with their types
REQUIRED = dict(u_d="Real", H="Real", v="Real", M="Real", Ms="Real", a="Real", alpha="Real",
                k="Real", c="Real", v_max="Real", anhysteretic="Enumeration")
#: the chain: compensator input and output, actuator input and output
WIRING = ("u_d", "v", "H", "M")
#: the FMU's variable that selects the anhysteretic curve (an Enumeration)
CURVE_VARIABLE = "anhysteretic"
DRIVERS = native.DRIVERS
#: variable types and the FMI 2.0 setter that sets them, in the order the setters are called
SETTERS = (("Real", ("Real",)), ("Integer", ("Integer", "Enumeration")), ("Boolean", ("Boolean",)))

#: per-process cache: FMU hash -> FmuRunner, and how often each FMU was extracted here
_RUNNERS: dict[str, "FmuRunner"] = {}
EXTRACTIONS: dict[str, int] = {}
_LOCK = threading.Lock()


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def read_fmu(path: str, here: bool = True, needs: dict | None = None) -> bytes:
    """The FMU's bytes, after checking that it is an FMI 2.0 co-simulation FMU of this model
    with the variables `needs` (name -> type) beside the REQUIRED ones and, if `here` (the
    simulations run on this machine), that it has a binary for it."""
    if not os.path.isfile(path):
        raise StudyInputError(f"FMU {path}: no such file (build it with ./package.sh)")
    with open(path, "rb") as fh:
        data = fh.read()
    check_fmu(data, path, here, needs)
    return data


def check_fmu(data: bytes, what: str = "FMU", here: bool = True,
              needs: dict | None = None) -> None:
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
    bad = [f"{n} ({t})" for n, t in (needs or {}).items() if types.get(n) != t]
    if bad:
        raise StudyInputError(f"FMU {what}: lacks the variables {', '.join(bad)} that the "
                              "study's parameters set (an FMU of an older version?)")
    if here:
        platforms = supported_platforms(io.BytesIO(data))
        if platform not in platforms:
            raise StudyInputError(f"FMU {what}: has no binary for this machine ({platform}; it "
                                  f"has {', '.join(platforms) or 'none'})")


class FmuRunner:
    """One extracted FMU in this process: its variables, and the compensated chain run by
    either driver (each thread keeps its own instances)."""

    def __init__(self, data: bytes, parent: str | None = None):
        """parent: the folder for the extracted copy (default: the system's temporary one)."""
        from fmpy import extract, platform, read_model_description, sharedLibraryExtension

        self.sha = sha256(data)
        self.dir = tempfile.mkdtemp(prefix="ja-study-fmu-", dir=parent)
        fmu_path = os.path.join(self.dir, "model.fmu")
        with open(fmu_path, "wb") as fh:
            fh.write(data)
        self.md = read_model_description(fmu_path, validate=False)
        self.unzipdir = extract(fmu_path, unzipdir=os.path.join(self.dir, "x"))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.types = {v.name: v.type for v in self.md.modelVariables}
        identifier = self.md.coSimulation.modelIdentifier
        # where FMPy finds the library, and the resource location it passes
        self.library = os.path.abspath(os.path.join(self.unzipdir, "binaries", platform,
                                                    identifier + sharedLibraryExtension))
        self.resource_uri = pathlib.Path(self.unzipdir, "resources").as_uri()
        self._local = threading.local()
        atexit.register(self.cleanup)

    def cleanup(self) -> None:
        self._drop_pair()
        self._local.native = None
        shutil.rmtree(self.dir, ignore_errors=True)

    def item(self, variable: str, name: str) -> int:
        """The value of the enumeration item `name` of the variable's type, from the model
        description."""
        var = next((v for v in self.md.modelVariables if v.name == variable), None)
        items = getattr(getattr(var, "declaredType", None), "items", None) or []
        for item in items:
            if item.name == name:
                return int(item.value)
        raise ValueError(f"FMU {self.sha[:12]}: {variable} has no item {name!r} (items: "
                         f"{', '.join(i.name for i in items) or 'none'})")

    def settings(self, names) -> list[tuple[str, list[int], list[str]]]:
        """How the variables `names` are set: [(setter, value references, names)] in the
        order of SETTERS, names in their given order, setters without variables left out."""
        names = list(names)
        missing = [n for n in names if n not in self.types]
        if missing:
            raise ValueError(f"FMU {self.sha[:12]}: has no variable(s) {', '.join(missing)}")
        out = []
        for setter, types in SETTERS:
            these = [n for n in names if self.types[n] in types]
            if these:
                out.append((setter, [self.vr[n] for n in these], these))
        other = [f"{n} ({self.types[n]})" for n in names
                 if not any(self.types[n] in t for _, t in SETTERS)]
        if other:
            raise ValueError(f"FMU {self.sha[:12]}: cannot set {', '.join(other)}")
        return out

    # ---------------------------------------------------------------- FMPy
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

    def _initialize(self, slave, params: dict) -> None:
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        for setter, vrs, names in self.settings(params):
            if setter == "Real":
                slave.setReal(vrs, [float(params[n]) for n in names])
            elif setter == "Integer":
                slave.setInteger(vrs, [int(params[n]) for n in names])
            else:
                slave.setBoolean(vrs, [bool(params[n]) for n in names])
        slave.exitInitializationMode()

    def _pair(self, compensator: dict, actuator: dict):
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
        self._initialize(pair[0], compensator)
        self._initialize(pair[1], actuator)
        return pair

    def _drop_pair(self) -> None:
        pair = getattr(self._local, "pair", None)
        self._local.pair = None
        for s in pair or ():
            try:
                s.freeInstance()
            except Exception:
                pass

    def run(self, compensator: dict, actuator: dict, ud: np.ndarray, step: float,
            amp_limit: float = np.inf, amp_slew: float = np.inf, profile: dict | None = None):
        """u_d -> compensator -> [amplifier] -> actuator -> u through FMPy (the reference
        driver); compensator and actuator: the values of the variables each instance gets
        in initialization mode, by name.

        Returns dict(v, H, u, saturated) with saturated the number of compensator steps that
        returned fmi2Warning (v at its limit). `profile`, if given, collects the time spent in
        the FMU's fmi2DoStep calls (bench.py).
        """
        from fmpy.fmi2 import fmi2Integer, fmi2Real, fmi2ValueReference

        try:
            comp, act = self._pair(compensator, actuator)
        except Exception:
            self._drop_pair()
            raise
        try:
            vr = {n: (fmi2ValueReference * 1)(self.vr[n]) for n in WIRING}
            order = (fmi2Integer * 1)(1)
            val, der, out = (fmi2Real * 1)(), (fmi2Real * 1)(), (fmi2Real * 1)()
            cc, ca = comp.component, act.component
            c_set, c_der, c_get = comp.fmi2SetReal, comp.fmi2SetRealInputDerivatives, comp.fmi2GetReal
            a_set, a_der, a_get = act.fmi2SetReal, act.fmi2SetRealInputDerivatives, act.fmi2GetReal
            c_step, a_step = comp.fmi2DoStep, act.fmi2DoStep
            if profile is not None:
                c_step, a_step = _timed_step(comp, profile), _timed_step(act, profile)
            vr_ud, vr_v, vr_H, vr_M = (vr[n] for n in WIRING)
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

    # ---------------------------------------------------------------- native
    def native_chain(self, driver_key: str | None = None):
        """This thread's native chain (two instances, made at its first run), loaded from
        the driver module with that hash (None: the installed one)."""
        chain = getattr(self._local, "native", None)
        if chain is None:
            module = native.module_for(driver_key)
            if not os.path.isfile(self.library):
                raise RuntimeError(f"FMU {self.sha[:12]}: no library {self.library}")
            chain = self._local.native = module.Chain(self.library, self.md.guid,
                                                      self.resource_uri)
        return chain

    def run_batch(self, compensator: list[dict], actuator: list[dict], ud: np.ndarray,
                  steps: np.ndarray, amp_limit: np.ndarray, amp_slew: np.ndarray,
                  driver_key: str | None = None, profile: dict | None = None):
        """The native driver: simulation i runs ud[i] (simulations x steps) with step size
        steps[i] and the amplifier's limits amp_limit[i], amp_slew[i]; compensator[i] and
        actuator[i] as for run (every simulation sets the same variables). Returns dict(v, H,
        u: simulations x steps; saturated: per simulation). `profile`, if given, collects the
        time inside fmi2DoStep (measured by the driver) and the number of calls."""
        sims = len(ud)
        ud = np.ascontiguousarray(ud, dtype=np.float64)
        v, H, u = np.empty_like(ud), np.empty_like(ud), np.empty_like(ud)
        saturated = np.zeros(sims, dtype=np.int64)
        if sims == 0:
            return dict(v=v, H=H, u=u, saturated=saturated)
        chain = self.native_chain(driver_key)
        ns, calls = chain.run(
            np.ascontiguousarray(steps, dtype=np.float64), ud,
            np.ascontiguousarray(amp_limit, dtype=np.float64),
            np.ascontiguousarray(amp_slew, dtype=np.float64),
            tuple(self.vr[n] for n in WIRING),
            self._native_settings(compensator), self._native_settings(actuator),
            v, H, u, saturated, profile=profile is not None)
        if profile is not None:
            profile["fmu_ns"] = profile.get("fmu_ns", 0) + ns
            profile["steps"] = profile.get("steps", 0) + calls
        return dict(v=v, H=H, u=u, saturated=saturated)

    def _native_settings(self, rows: list[dict]):
        """(real_vr, real, integer_vr, integer, boolean_vr, boolean) for the native driver."""
        names = list(rows[0])
        if any(list(r) != names for r in rows):
            raise ValueError("every simulation of a batch must set the same variables")
        groups = {setter: (vrs, these) for setter, vrs, these in self.settings(names)}
        out = []
        for setter, dtype, cast in (("Real", np.float64, float), ("Integer", np.int32, int),
                                    ("Boolean", np.int32, bool)):
            vrs, these = groups.get(setter, ([], []))
            values = np.array([[cast(r[n]) for n in these] for r in rows], dtype=dtype)
            out += [list(vrs), np.ascontiguousarray(values.reshape(len(rows), len(these)))]
        return tuple(out)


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


#: the columns of a design that describe the signal and the amplifier (the FMU model reads
#: them beside the actuator's parameters)
SIGNAL_COLUMNS = ("wave", "amp", "freq", "amp_limit", "amp_slew")
#: the columns of the default study's designs the FMU model reads
DESIGN_COLUMNS = NAMES + SIGNAL_COLUMNS
#: the columns it returns
OUTPUT_COLUMNS = ("max_err", "rms_err", "peak_v", "limited", "saturated")
#: the FMU's temperature input and the enumeration of the eddy currents' geometry
TEMPERATURE_VARIABLE = "T"
GEOMETRY_VARIABLE = "geometry"


@dataclass(frozen=True)
class FmuModel:
    """The tracking error of the mismatched chain, one design row per simulation.

    Design columns (`inputs`): the actuator's value of every parameter of `nominal` (Ms, a,
    alpha, k, c, and those of the dynamic field and the temperature law it carries); with
    `temperature`, dT (K: the actuator runs at T = T_ref + dT, the compensator at T_ref); wave
    (index into signals.WAVES); amp (u_d amplitude, A/m); freq (Hz); amp_limit, amp_slew (the
    amplifier's limits, inf for none). Outputs: max_err, rms_err (% of the amplitude), peak_v
    (A/m), limited (fraction of the steps the amplifier changed v), saturated (compensator
    steps at v_max).

    The compensator gets `nominal` with `compensator`'s values in their place (the
    parameters in which it differs from the actuator's nominal set), the actuator the row's
    values of the same parameters; both the curve and, if given, the geometry (enumeration
    items by name, their values read from the FMU). A parameter the set does not carry is
    not set: both instances keep the FMU's start value. `driver` runs the chain ("native" or
    "fmpy"); `driver_sha` is the hash of the native driver's module that workers load
    (native.py). The driver is not part of the description (the key of the stored
    results): both give the same results bit for bit.
    """

    fmu_sha: str
    nominal: tuple  # ((name, value), ...) in params.REALS order
    curve: str = "Ising"
    timing: Timing = field(default_factory=Timing)
    driver: str = "native"
    driver_sha: str | None = None
    geometry: str | None = None
    temperature: bool = False
    compensator: tuple = ()  # ((name, value), ...): where the compensator differs

    @property
    def inputs(self) -> tuple:
        return (tuple(n for n, _ in self.nominal) + ((DT,) if self.temperature else ())
                + SIGNAL_COLUMNS)

    def describe(self) -> dict:
        out = dict(model="fmu", fmu_sha256=self.fmu_sha, nominal=dict(self.nominal),
                   curve=self.curve, steps_per_period=self.timing.steps_per_period,
                   periods=self.timing.periods)
        # only where given, so that the default study keeps its key
        if self.geometry is not None:
            out["geometry"] = self.geometry
        if self.compensator:
            out["compensator"] = dict(self.compensator)
        if self.temperature:
            out["temperature"] = "actuator at T_ref + dT, compensator at T_ref"
        return out

    def __call__(self, design: pd.DataFrame, profile: dict | None = None) -> pd.DataFrame:
        """profile: if given, collects the time inside fmi2DoStep (bench.py)."""
        if self.driver not in DRIVERS:
            raise ValueError(f"unknown driver {self.driver!r} (choose from {', '.join(DRIVERS)})")
        runner = runner_for(self.fmu_sha)
        fixed = {CURVE_VARIABLE: runner.item(CURVE_VARIABLE, self.curve)}
        if self.geometry is not None:
            fixed[GEOMETRY_VARIABLE] = runner.item(GEOMETRY_VARIABLE, self.geometry)
        compensator = {**dict(self.nominal), **dict(self.compensator)}
        if self.temperature:
            compensator[TEMPERATURE_VARIABLE] = compensator["T_ref"]
        compensator.update(fixed)
        params = [n for n, _ in self.nominal]
        signals: dict = {}  # u_d of each (wave, amplitude, frequency) in the batch, made once
        sims = []
        for r in design.itertuples(index=False):
            act = {n: float(getattr(r, n)) for n in params}
            if self.temperature:  # the FMU's T - T_ref is then dT up to its rounding
                act[TEMPERATURE_VARIABLE] = act["T_ref"] + float(getattr(r, DT))
            act.update(fixed)
            A, freq = float(r.amp), float(r.freq)
            key = (int(r.wave), A, freq)
            ud = signals.get(key)
            if ud is None:
                ud = signals[key] = waveform(WAVES[key[0]], time_axis(freq, self.timing), A, freq)
            sims.append((act, ud, A, self.timing.step(freq), float(r.amp_limit),
                         float(r.amp_slew)))
        if self.driver == "fmpy":
            results = [runner.run(compensator, act, ud, step, lim, slew, profile)
                       for act, ud, _, step, lim, slew in sims]
        else:
            batch = runner.run_batch(
                [compensator] * len(sims), [x[0] for x in sims],
                np.array([x[1] for x in sims]).reshape(len(sims), self.timing.n_steps()),
                np.array([x[3] for x in sims]), np.array([x[4] for x in sims]),
                np.array([x[5] for x in sims]), self.driver_sha, profile)
            results = [{k: batch[k][i] for k in ("v", "H", "u", "saturated")}
                       for i in range(len(sims))]
        rows = []
        for (_, ud, A, _, lim, _), res in zip(sims, results):
            emax, erms = percent_errors(res["u"], ud, A)
            gap = np.abs(res["H"] - res["v"])
            limited = gap > 1e-6 * lim if np.isfinite(lim) else gap > 0
            rows.append((emax, erms, float(np.max(np.abs(res["v"]))), float(np.mean(limited)),
                         int(res["saturated"])))
        out = pd.DataFrame(rows, columns=list(OUTPUT_COLUMNS), index=design.index)
        return out.astype(dict(saturated="int64"))
