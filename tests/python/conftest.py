"""Shared fixtures and helpers for the FMU tests.

The FMU under test is taken from the environment variable JA_FMU, by default
<repo>/target/fmu/JilesAtherton.fmu (written by ./package.sh). A missing FMU
is a test failure, never a skip.

Time semantics used throughout (docs/model.md, "Time semantics of the FMU"):
with held inputs, the outputs after fmi2DoStep(t, h) are the operators
evaluated at the inputs set at t (so the output row at t + h belongs to the
input sample at t); with input derivatives d the outputs after the step are
the operators at input(t) + d*h.
"""

from __future__ import annotations

import contextlib
import functools
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest

import reference as R

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
DEFAULT_FMU = REPO / "target" / "fmu" / "JilesAtherton.fmu"
DEFAULT_FMU3 = REPO / "target" / "fmu" / "JilesAtherton-fmi3.fmu"

MS = R.PAPER["Ms"]
#: acceptance band of every result comparison
TOL = 1e-6 * MS

#: value references, as in the model description (checked by the compliance tests)
VR = dict(u_d=1, H=2, v=3, M=4, Ms=5, a=6, alpha=7, k=8, c=9, v_max=10, anhysteretic=11, series=12,
          tolerance=13, K_an=14, psi=15, t=16, time=0, B=17, T=18, H_of_B=19, B_of_H=20,
          p_hyst=21, p_eddy=22, p_exc=23, w_cycle=24, drive=25, sigma=26, d=27, geometry=28,
          k_exc=29, T_ref=30, Ms_T=31, a_T=32, alpha_T=33, k_T=34, c_T=35, sigma_T=36, k_exc_T=37,
          epsilon=38, tau=39)
REAL_PARAMS = ("Ms", "a", "alpha", "k", "c", "v_max", "tolerance", "K_an", "psi", "t", "sigma", "d",
               "k_exc", "T_ref", "Ms_T", "a_T", "alpha_T", "k_T", "c_T", "sigma_T", "k_exc_T",
               "epsilon", "tau")
ENUM_PARAMS = ("anhysteretic", "drive", "geometry")
CURVE_OF = {1: "ising", 2: "langevin"}

STATUS = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"]


def fmu_file() -> Path:
    return Path(os.environ.get("JA_FMU", str(DEFAULT_FMU)))


@pytest.fixture(scope="session")
def fmu_path() -> Path:
    p = fmu_file()
    if not p.is_file():
        pytest.fail(
            f"FMU not found: {p} (build it with ./package.sh, or point JA_FMU at an FMU)",
            pytrace=False,
        )
    return p


def fmu3_file() -> Path:
    return Path(os.environ.get("JA_FMU3", str(DEFAULT_FMU3)))


@pytest.fixture(scope="session")
def fmu3_path() -> Path:
    p = fmu3_file()
    if not p.is_file():
        pytest.fail(
            f"FMI 3.0 FMU not found: {p} (build it with ./package.sh, or point JA_FMU3 at one)",
            pytrace=False,
        )
    return p


@pytest.fixture(scope="session")
def model_description3(fmu3_path):
    from fmpy import read_model_description

    return read_model_description(str(fmu3_path))


@pytest.fixture(scope="session")
def unzipdir3(fmu3_path):
    from fmpy import extract

    d = extract(str(fmu3_path))
    yield d
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="session")
def model_description(fmu_path):
    from fmpy import read_model_description

    return read_model_description(str(fmu_path))


@pytest.fixture(scope="session")
def unzipdir(fmu_path):
    from fmpy import extract

    d = extract(str(fmu_path))
    yield d
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture
def workdir():
    d = tempfile.mkdtemp(prefix="ja-test-")
    yield Path(d)
    shutil.rmtree(d, ignore_errors=True)


# --------------------------------------------------------------------------
# log capture


class Log:
    """Collects the FMU's log messages (fmi2CallbackLogger)."""

    def __init__(self):
        self.messages = []  # (status, category, message)

    def __call__(self, component, instance_name, status, category, message):
        self.messages.append(
            (int(status), (category or b"").decode("utf-8", "replace"), (message or b"").decode("utf-8", "replace"))
        )

    def complaints(self, min_status=1):
        """Messages with status WARNING or worse."""
        return [m for m in self.messages if m[0] >= min_status]

    def format(self, msgs=None):
        msgs = self.messages if msgs is None else msgs
        return "\n".join(f"[{STATUS[s] if 0 <= s < len(STATUS) else s}] {c}: {m}" for s, c, m in msgs)

    def assert_clean(self):
        bad = self.complaints()
        assert not bad, "the FMU logged warnings/errors:\n" + self.format(bad)


# --------------------------------------------------------------------------
# driving one FMU2Slave sample by sample


class Slave:
    """One co-simulation instance of the FMU, driven step by step.

    `params` may hold Ms, a, alpha, k, c, v_max (Real), `anhysteretic`
    (1 Ising, 2 Langevin) and `series` (bool); they are set before
    initialization. Inputs u_d and H at the start time are set in
    initialization mode.
    """

    def __init__(self, unzipdir, model_description, params=None, u_d=0.0, H=0.0, start_time=0.0,
                 name="ja", debug_logging=False):
        from fmpy.simulation import instantiate_fmu

        self.log = Log()
        self.md = model_description
        self.fmu = instantiate_fmu(unzipdir, model_description, "CoSimulation",
                                   debug_logging=debug_logging, logger=self.log)
        self.t = float(start_time)
        f = self.fmu
        f.setupExperiment(startTime=self.t)
        params = dict(params or {})
        f.enterInitializationMode()
        self.set_params(**params)
        f.setReal([VR["u_d"], VR["H"]], [float(u_d), float(H)])
        f.exitInitializationMode()
        self.closed = False

    # ---- values

    def set_params(self, **params):
        f = self.fmu
        for name, value in params.items():
            if name in REAL_PARAMS:
                f.setReal([VR[name]], [float(value)])
            elif name in ENUM_PARAMS:
                f.setInteger([VR[name]], [int(value)])
            elif name == "series":
                f.setBoolean([VR[name]], [bool(value)])
            else:
                raise KeyError(name)

    def set(self, u_d=None, H=None):
        if u_d is not None:
            self.fmu.setReal([VR["u_d"]], [float(u_d)])
        if H is not None:
            self.fmu.setReal([VR["H"]], [float(H)])

    def set_der(self, u_d=None, H=None):
        vrs, ders = [], []
        if u_d is not None:
            vrs.append(VR["u_d"]); ders.append(float(u_d))
        if H is not None:
            vrs.append(VR["H"]); ders.append(float(H))
        self.fmu.setRealInputDerivatives(vrs, [1] * len(vrs), ders)

    def outputs(self):
        """(v, M) now."""
        v, M = self.fmu.getReal([VR["v"], VR["M"]])
        return v, M

    def get(self, name):
        return self.fmu.getReal([VR[name]])[0]

    def output_derivatives(self):
        """(dv/dt, dM/dt) now."""
        return tuple(self.fmu.getRealOutputDerivatives([VR["v"], VR["M"]], [1, 1]))

    def step(self, h):
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=float(h))
        self.t += float(h)
        return self.outputs()

    # ---- FMU states and derivatives, in the words of either version

    def get_state(self):
        return self.fmu.getFMUstate()

    def set_state(self, state):
        self.fmu.setFMUstate(state)

    def free_state(self, state):
        self.fmu.freeFMUstate(state)

    def serialize(self, state):
        return self.fmu.serializeFMUstate(state)

    def deserialize(self, blob):
        return self.fmu.deSerializeFMUstate(blob)

    def directional(self, unknowns, knowns, seed):
        return self.fmu.getDirectionalDerivative(unknowns, knowns, seed)

    def run(self, h, u_d=None, H=None, du_d=None, dH=None):
        """For each sample n: set the inputs (and derivatives) at t_n, doStep(t_n, h),
        read (v, M). Returns arrays v, M of the outputs after each step."""
        n = len(u_d if u_d is not None else H)
        v, M = np.empty(n), np.empty(n)
        for i in range(n):
            self.set(None if u_d is None else u_d[i], None if H is None else H[i])
            if du_d is not None or dH is not None:
                self.set_der(None if du_d is None else du_d[i], None if dH is None else dH[i])
            v[i], M[i] = self.step(h)
        return v, M

    def close(self):
        if not self.closed:
            self.closed = True
            try:
                self.fmu.terminate()
            except Exception:
                # an instance in the error state may only be freed
                pass
            self.fmu.freeInstance()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class Log3(Log):
    """Collects the FMU's log messages (fmi3LogMessageCallback)."""

    def __call__(self, environment, status, category, message):
        super().__call__(None, None, status, category, message)


class Slave3(Slave):
    """The same instance through FMI 3.0 (fmpy's FMU3Slave): the same calls in
    FMI 3.0's words. FMI 3.0 has no input derivatives."""

    def __init__(self, unzipdir, model_description, params=None, u_d=0.0, H=0.0, start_time=0.0,
                 name="ja", debug_logging=False, tolerance=None):
        from fmpy.fmi3 import FMU3Slave

        self.log = Log3()
        self.md = model_description
        self.fmu = FMU3Slave(guid=model_description.guid, unzipDirectory=unzipdir,
                             modelIdentifier=model_description.coSimulation.modelIdentifier,
                             instanceName=name)
        self.fmu.instantiate(loggingOn=debug_logging, logMessage=self.log)
        self.t = float(start_time)
        self.closed = False
        params = dict(params or {})
        self.set_params(**params)
        self.fmu.enterInitializationMode(tolerance=tolerance, startTime=self.t)
        self.fmu.setFloat64([VR["u_d"], VR["H"]], [float(u_d), float(H)])
        self.fmu.exitInitializationMode()

    def set_params(self, **params):
        f = self.fmu
        for name, value in params.items():
            if name in REAL_PARAMS:
                f.setFloat64([VR[name]], [float(value)])
            elif name in ENUM_PARAMS:
                f.setInt64([VR[name]], [int(value)])
            elif name == "series":
                f.setBoolean([VR[name]], [bool(value)])
            else:
                raise KeyError(name)

    def set(self, u_d=None, H=None):
        if u_d is not None:
            self.fmu.setFloat64([VR["u_d"]], [float(u_d)])
        if H is not None:
            self.fmu.setFloat64([VR["H"]], [float(H)])

    def set_der(self, u_d=None, H=None):
        raise AssertionError("FMI 3.0 has no input derivatives")

    def outputs(self):
        v, M = self.fmu.getFloat64([VR["v"], VR["M"]])
        return v, M

    def get(self, name):
        return self.fmu.getFloat64([VR[name]])[0]

    def output_derivatives(self):
        return tuple(self.fmu.getOutputDerivatives([VR["v"], VR["M"]], [1, 1]))

    def get_state(self):
        return self.fmu.getFMUState()

    def set_state(self, state):
        self.fmu.setFMUState(state)

    def free_state(self, state):
        self.fmu.freeFMUState(state)

    def serialize(self, state):
        return self.fmu.serializeFMUState(state)

    def deserialize(self, blob):
        return self.fmu.deserializeFMUState(blob)

    def step(self, h):
        event, terminate, early, last = self.fmu.doStep(
            currentCommunicationPoint=self.t, communicationStepSize=float(h))
        assert not (event or terminate or early), (event, terminate, early)
        self.t += float(h)
        assert last == self.t, (last, self.t)
        return self.outputs()

    def close(self):
        if not self.closed:
            self.closed = True
            try:
                self.fmu.terminate()
            except Exception:
                pass
            self.fmu.freeInstance()


@pytest.fixture
def slave(unzipdir, model_description):
    """Factory: slave(params=..., u_d=..., H=...) -> Slave; all are closed at teardown."""
    made = []

    def make(**kw):
        s = Slave(unzipdir, model_description, **kw)
        made.append(s)
        return s

    yield make
    for s in made:
        s.close()


@pytest.fixture
def slave3(unzipdir3, model_description3):
    """Factory like `slave`, through FMI 3.0."""
    made = []

    def make(**kw):
        s = Slave3(unzipdir3, model_description3, **kw)
        made.append(s)
        return s

    yield make
    for s in made:
        s.close()


@pytest.fixture(params=["fmi2", "fmi3"])
def any_slave(request):
    """`slave` or `slave3`: for the tests that hold for both versions."""
    return request.getfixturevalue("slave" if request.param == "fmi2" else "slave3")


# --------------------------------------------------------------------------
# fmpy workaround


@contextlib.contextmanager
def fmpy_input_derivatives_fixed():
    """fmpy 0.3.32 allocates the input-derivative buffer of simulate_fmu's
    Input with a fixed length of 9 ((value_type * 9)() in Input.__init__), so
    set_input_derivatives=True fails with "ValueError: Can only assign
    sequence of same size" for any FMU whose number of continuous Real inputs
    is not 9. This resizes the buffer to the number of inputs; fmpy's own
    interpolation and its calls of fmi2SetRealInputDerivatives are unchanged."""
    from fmpy import simulation as S

    orig = S.Input.__init__

    def init(self, *args, **kwargs):
        orig(self, *args, **kwargs)
        if getattr(self, "t", None) is not None:
            self.continuous = [c._replace(derivatives=(c.derivatives._type_ * len(c.vrs))())
                               for c in self.continuous]

    S.Input.__init__ = init
    try:
        yield
    finally:
        S.Input.__init__ = orig


# --------------------------------------------------------------------------
# measured errors: tests call record_err(name, value); with JA_ERRORS=<file>
# the values are written there as JSON at the end of the session


_ERRORS: dict = {}


@pytest.fixture
def record_err(request):
    def rec(name, value):
        _ERRORS.setdefault(request.node.nodeid, {})[name] = float(value)

    return rec


def pytest_sessionfinish(session, exitstatus):
    out = os.environ.get("JA_ERRORS")
    if out and _ERRORS:
        import json

        Path(out).write_text(json.dumps(_ERRORS, indent=1, sort_keys=True))


# --------------------------------------------------------------------------
# signals


def legs(*points, n_per_unit=None, n=None):
    """Piecewise linear field path through `points` (start excluded), each leg
    sampled with n samples, or with ceil(|leg|*n_per_unit) samples."""
    out = []
    for a, b in zip(points[:-1], points[1:]):
        k = n if n is not None else max(1, int(np.ceil(abs(b - a) * n_per_unit)))
        out.append(np.linspace(a, b, k + 1)[1:])
    return np.concatenate(out)


def triangle(t, amplitude, freq=1.0):
    """Triangle wave, 0 at t = 0, rising first, peaks +-amplitude."""
    x = (np.asarray(t, dtype=float) * freq) % 1.0
    return amplitude * np.where(x < 0.25, 4 * x, np.where(x < 0.75, 2 - 4 * x, 4 * x - 4))


#: major loop 0 -> 3e5 -> -3e5 -> 3e5 (A/m), 5 kA/m per sample
MAJOR = legs(0.0, 3e5, -3e5, 3e5, n_per_unit=1 / 5e3)
#: nested minor loops inside a major branch
MINOR = legs(0.0, 2.5e5, -1e5, 1.5e5, -5e4, 1e5, 0.0, 6e4, 2e4, 2.5e5, -2.5e5, n_per_unit=1 / 5e3)
#: desired magnetization for the compensator, major and minor loops (A/m), below 0.8*Ms
U_MAJOR = legs(0.0, 6e5, -6e5, 6e5, n_per_unit=1 / 1e4)
U_MINOR = legs(0.0, 5e5, -2e5, 3e5, -1e5, 2e5, 0.0, 4e5, -5.5e5, n_per_unit=1 / 1e4)

#: the importer test signal: 1 Hz triangle, 1 kHz communication steps, 1 s
STEP = 1e-3
T_END = 1.0
N_STEPS = int(round(T_END / STEP))
U_AMP = 6e5


# --------------------------------------------------------------------------
# reference results, cached for the session (the reference is slow)


def _key(a):
    return tuple(float(x) for x in np.asarray(a, dtype=float).ravel())


@functools.lru_cache(maxsize=None)
def _ref_forward(H, curve, params):
    return R.forward(np.array(H), dict(params), curve)


@functools.lru_cache(maxsize=None)
def _ref_inverse(u, curve, params, v_max):
    return R.inverse(np.array(u), dict(params), curve, v_max=v_max)


def _pkey(params):
    p = dict(R.PAPER)
    p.update(params or {})
    return tuple(sorted((k, float(v)) for k, v in p.items()))


def ref_forward(H, curve="ising", params=None) -> np.ndarray:
    """Reference M after each sample of H (virgin start)."""
    return _ref_forward(_key(H), curve, _pkey(params)).copy()


def ref_inverse(u, curve="ising", params=None, v_max=1e6):
    """Reference (v, M) of the compensator after each sample of u (virgin start)."""
    v, M = _ref_inverse(_key(u), curve, _pkey(params), float(v_max))
    return v.copy(), M.copy()


def max_err(a, b) -> float:
    return float(np.max(np.abs(np.asarray(a, dtype=float) - np.asarray(b, dtype=float))))


def assert_close(actual, expected, what, tol=TOL):
    actual = np.asarray(actual, dtype=float)
    expected = np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape} != {expected.shape}"
    assert np.all(np.isfinite(actual)), f"{what}: non-finite values"
    err = np.abs(actual - expected)
    i = int(np.argmax(err))
    assert err[i] <= tol, (
        f"{what}: max error {err[i]:.3e} A/m > {tol:.3e} at sample {i} "
        f"(got {actual.flat[i]!r}, expected {expected.flat[i]!r})"
    )
    return float(err[i])
