"""A small wrapper around one fmpy FMU2Slave instance of JilesAtherton.fmu.

    fmu = FmuFile("target/fmu/JilesAtherton.fmu")      # read + extract once
    act = fmu.instance("actuator", k=5500.0)           # parameters / start values
    act.step(H=1e5)                                    # held input over one step
    act.step(H=2e5, ramp=True)                         # input moves linearly
    M = act["M"]
    act.free()

Only the FMI interface is used: the model itself lives in the FMU.
"""

from __future__ import annotations

import shutil
from ctypes import byref

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.fmi2 import fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
from fmpy import calloc, free

try:  # formats the FMU's printf-style log messages before they reach Python
    from fmpy.logging import addLoggerProxy
except Exception:  # pragma: no cover - platform without the native proxy
    addLoggerProxy = None

STATUS = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"]


class FmuFile:
    """The FMU on disk: model description and one extracted copy."""

    def __init__(self, path: str):
        self.path = path
        self.md = read_model_description(path)
        self.dir = extract(path)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.log: list[tuple[str, str, str, str]] = []  # (instance, status, category, message)

    def instance(self, name: str, step_size: float = 1e-3, **start) -> "FmuInstance":
        return FmuInstance(self, name, step_size, **start)

    def cleanup(self) -> None:
        shutil.rmtree(self.dir, ignore_errors=True)


class FmuInstance:
    """One co-simulation instance, stepped with a fixed communication step."""

    def __init__(self, fmu: FmuFile, name: str, step_size: float = 1e-3, **start):
        self.fmu = fmu
        self.name = name
        self.h = step_size
        self.t = 0.0
        self.log: list[tuple[str, str, str]] = []  # (status, category, message)
        self._last = {}  # input values at the current communication point
        self._ramped = set()  # inputs whose last step had a derivative set
        self._vr = {n: v.valueReference for n, v in fmu.vars.items()}

        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(self._logger)
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        if addLoggerProxy is not None:
            addLoggerProxy(byref(self._callbacks))

        self.slave = FMU2Slave(
            guid=fmu.md.guid,
            unzipDirectory=fmu.dir,
            modelIdentifier=fmu.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        # logging off at instantiation, then on for the chosen categories only
        # (not logCalls, which would report every fmi2 call)
        self.slave.instantiate(callbacks=self._callbacks, loggingOn=False)
        self.slave.setDebugLogging(True, ["logStatusWarning", "logStatusError", "logEvents"])
        self.slave.setupExperiment(startTime=0.0)
        self.slave.enterInitializationMode()
        for key, value in start.items():
            self.set(key, value)
            if key in ("u_d", "H"):
                self._last[key] = float(value)
        self.slave.exitInitializationMode()

    # ------------------------------------------------------------------ logging
    def _logger(self, env, instance, status, category, message):
        self.log.append((STATUS[status], (category or b"").decode(), (message or b"").decode()))

    def messages(self, category: str | None = None) -> list[str]:
        """Logged messages: all non-OK ones, or all of one category."""
        if category is None:
            return [m for s, _, m in self.log if s != "OK"]
        return [m for _, c, m in self.log if c == category]

    # ------------------------------------------------------------------ access
    def set(self, name: str, value) -> None:
        var = self.fmu.vars[name]
        vr = [self._vr[name]]
        if var.type == "Real":
            self.slave.setReal(vr, [float(value)])
        elif var.type == "Boolean":
            self.slave.setBoolean(vr, [bool(value)])
        else:  # Integer, Enumeration
            self.slave.setInteger(vr, [int(value)])

    def __getitem__(self, name: str) -> float:
        return self.slave.getReal([self._vr[name]])[0]

    # ------------------------------------------------------------------ stepping
    def step(self, ramp: bool = False, **inputs) -> None:
        """Advance one communication step from self.t to self.t + h.

        inputs are the values at the END of the step. Held (ramp=False): the
        value is set at t and held over the step. Ramped (ramp=True): the value
        at t is the previous one and the input moves linearly to the new value
        (fmi2SetRealInputDerivatives, order 1).
        """
        for name, value in inputs.items():
            value = float(value)
            vr = [self._vr[name]]
            if ramp:
                start = self._last.get(name, 0.0)
                self.slave.setReal(vr, [start])
                self.slave.setRealInputDerivatives(vr, [1], [(value - start) / self.h])
            else:
                self.slave.setReal(vr, [value])
                if name in self._ramped:  # cancel a derivative set earlier
                    self.slave.setRealInputDerivatives(vr, [1], [0.0])
            if ramp:
                self._ramped.add(name)
            else:
                self._ramped.discard(name)
            self._last[name] = value
        self.slave.doStep(self.t, self.h)
        self.t += self.h

    def free(self) -> None:
        """Terminate and free; the instance's log is kept in FmuFile.log."""
        try:
            self.slave.terminate()
        finally:
            self.slave.freeInstance()
            self.fmu.log += [(self.name, *entry) for entry in self.log]
