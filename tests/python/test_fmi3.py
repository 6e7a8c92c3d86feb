"""The FMI 3.0 FMU against the FMI 2.0 one and the reference: the two ABIs are
shells over one core, so the same inputs give bit-identical results, a state
saved by one restores in the other, and what FMI 3.0 adds (dependencies,
adjoint derivatives, fmi3DoStep's out-arguments, Event Mode, the refused
interface types) does what the model description declares.

The results tests of test_fmu_results.py run through both versions too
(conftest's `any_slave`)."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import (CURVE_OF, MAJOR, MINOR, STEP, TOL, U_MAJOR, VR, Log3, assert_close,
                      ref_forward, ref_inverse)

CURVES = [1, 2]


def _runs(slave, slave3, params, u_d=None, H=None):
    """The same inputs through both versions: ((v2, M2), (v3, M3))."""
    a = slave(params=dict(params))
    b = slave3(params=dict(params))
    return a.run(STEP, u_d=u_d, H=H), b.run(STEP, u_d=u_d, H=H)


@pytest.mark.parametrize("anh", CURVES)
def test_fmi2_and_fmi3_are_bit_identical(slave, slave3, anh):
    H = MINOR
    u = np.resize(U_MAJOR, len(H))
    for params in (dict(anhysteretic=anh), dict(anhysteretic=anh, series=True)):
        (v2, M2), (v3, M3) = _runs(slave, slave3, params, u_d=u, H=H)
        assert np.array_equal(v2, v3) and np.array_equal(M2, M3), params
    # a tunable parameter changed mid-run, in both
    a, b = slave(params=dict(anhysteretic=anh)), slave3(params=dict(anhysteretic=anh))
    n = len(H) // 2
    outs = []
    for s in (a, b):
        first = s.run(STEP, u_d=u[:n], H=H[:n])
        s.set_params(k=4200.0, c=0.2)
        outs.append((first, s.run(STEP, u_d=u[n:], H=H[n:])))
    for (x, y) in zip(outs[0], outs[1]):
        assert np.array_equal(x[0], y[0]) and np.array_equal(x[1], y[1])


@pytest.mark.parametrize("anh", CURVES)
def test_simulate_fmu_fmi3_against_the_reference(fmu_path, fmu3_path, anh, record_err):
    H = np.r_[0.0, MAJOR]  # the row at t + h is the operator at the sample of t
    t = np.arange(len(H)) * STEP
    sig = np.array(list(zip(t, H, np.zeros_like(H))),
                   dtype=[("time", float), ("H", float), ("u_d", float)])
    kw = dict(start_time=0.0, stop_time=t[-1], output_interval=STEP, input=sig,
              start_values={"anhysteretic": anh}, output=["M", "v"])
    r3 = simulate_fmu(str(fmu3_path), **kw)
    r2 = simulate_fmu(str(fmu_path), **kw)
    assert np.array_equal(r2["M"], r3["M"]) and np.array_equal(r2["v"], r3["v"])
    expected = np.r_[0.0, ref_forward(H[:-1], CURVE_OF[anh])]
    err = assert_close(r3["M"], expected, "simulate_fmu FMI 3.0 M, held inputs")
    record_err("max_err", err)


@pytest.mark.parametrize("fmi", ["2.0", "3.0"])
@pytest.mark.parametrize("tolerance", [None, 1e-3, 1e-4])
def test_an_importers_tolerance_does_not_loosen_the_result(fmu_path, fmu3_path, fmi, tolerance,
                                                          record_err):
    """FMPy passes relative_tolerance to the setup (fmi2SetupExperiment,
    fmi3EnterInitializationMode); OMSimulator passes 1e-4 by default. The
    result stays within 1e-6 Ms of the reference: the FMU's own tolerance
    parameter applies."""
    fmu = fmu_path if fmi == "2.0" else fmu3_path
    H = np.r_[0.0, MINOR]
    t = np.arange(len(H)) * STEP
    sig = np.array(list(zip(t, H)), dtype=[("time", float), ("H", float)])
    res = simulate_fmu(str(fmu), start_time=0.0, stop_time=t[-1], output_interval=STEP,
                       input=sig, output=["M"], relative_tolerance=tolerance)
    expected = np.r_[0.0, ref_forward(H[:-1], "ising")]
    err = assert_close(res["M"], expected, f"FMI {fmi}, importer tolerance {tolerance}")
    assert err < TOL
    record_err("max_err", err)


@pytest.mark.parametrize("writer", ["fmi2", "fmi3"])
def test_a_state_of_one_version_restores_in_the_other(slave, slave3, writer):
    H = MINOR
    n = len(H) // 2
    make = {"fmi2": slave, "fmi3": slave3}
    a = make[writer]()
    a.run(STEP, H=H[:n])
    t0 = a.t
    st = a.get_state()
    blob = a.serialize(st)
    a.free_state(st)
    _, M_a = a.run(STEP, H=H[n:])
    b = make["fmi3" if writer == "fmi2" else "fmi2"]()
    st = b.deserialize(blob)
    b.set_state(st)
    b.free_state(st)
    b.t = t0
    _, M_b = b.run(STEP, H=H[n:])
    assert np.array_equal(M_a, M_b)


def _lib(s):
    return s.fmu.dll


def test_variable_dependencies_are_the_model_structures(slave3):
    """fmi3GetNumberOfVariableDependencies / fmi3GetVariableDependencies
    (providesPerElementDependencies = true), called through ctypes: fmpy
    0.3.32's wrapper of the first passes the type c_size_t instead of an
    instance."""
    s = slave3()
    # The standard allows these in Instantiated, Initialization Mode, Event
    # Mode and Terminated, not in Step Mode.
    s.fmu.terminate()
    lib, c = _lib(s), s.fmu.component

    def deps(vr):
        n = ctypes.c_size_t()
        assert lib.fmi3GetNumberOfVariableDependencies(c, ctypes.c_uint32(vr), ctypes.byref(n)) == 0
        k = n.value
        ei, vrs, ej = (ctypes.c_size_t * k)(), (ctypes.c_uint32 * k)(), (ctypes.c_size_t * k)()
        kinds = (ctypes.c_int * k)()  # fmpy declares fmi3DependencyKind as an int
        assert lib.fmi3GetVariableDependencies(c, ctypes.c_uint32(vr), ei, vrs, ej, kinds,
                                               ctypes.c_size_t(k)) == 0
        return sorted(vrs), set(kinds)

    # after initialization: the outputs' runtime dependencies; 5 = fmi3Dependent
    assert deps(VR["v"]) == ([VR["u_d"]], {5})
    assert deps(VR["M"]) == ([VR["u_d"], VR["H"], VR["B"]], {5})
    assert deps(VR["H_of_B"]) == ([VR["u_d"], VR["H"], VR["B"]], {5})
    # the loss outputs are the last step's: no input acts at an instant
    assert deps(VR["p_hyst"]) == ([], set())
    assert deps(VR["u_d"]) == ([], set())
    s.log.assert_clean()


def test_adjoint_is_the_transpose_of_directional(slave3):
    s = slave3(params=dict(series=True))
    s.run(STEP, u_d=U_MAJOR[:40])
    unknowns, knowns = [VR["v"], VR["M"]], [VR["u_d"], VR["H"]]
    J = np.array([s.fmu.getDirectionalDerivative(unknowns, knowns, list(e)) for e in np.eye(2)]).T
    JT = np.array([s.fmu.getAdjointDerivative(unknowns, knowns, list(e)) for e in np.eye(2)]).T
    assert np.array_equal(J.T, JT)
    assert J[0, 0] > 0 and J[1, 0] > 0 and J[0, 1] == 0 and J[1, 1] == 0


def test_do_step_reports_the_time_reached(slave3):
    """Every step of the Slave3 driver checks the out-arguments (no event,
    no termination, no early return, lastSuccessfulTime = t + h); here a step
    that is refused leaves them at the start of the step."""
    s = slave3()
    s.run(STEP, H=MINOR[:5])
    ev, term, early, last = (ctypes.c_bool(True), ctypes.c_bool(True), ctypes.c_bool(True),
                             ctypes.c_double(-1.0))
    status = _lib(s).fmi3DoStep(s.fmu.component, ctypes.c_double(s.t), ctypes.c_double(-1.0),
                                ctypes.c_bool(True), ctypes.byref(ev), ctypes.byref(term),
                                ctypes.byref(early), ctypes.byref(last))
    assert status == 3  # fmi3Error: a negative step size
    assert (ev.value, term.value, early.value, last.value) == (False, False, False, s.t)
    assert any("communicationStepSize = -1" in m for _, _, m in s.log.messages)


def test_other_interface_types_are_refused_with_a_message(unzipdir3, model_description3):
    from fmpy.fmi3 import FMU3Model, FMU3Slave

    log = Log3()
    me = FMU3Model(guid=model_description3.guid, unzipDirectory=unzipdir3,
                   modelIdentifier="JilesAtherton", instanceName="me")
    with pytest.raises(Exception):
        me.instantiate(logMessage=log)
    assert any("Model Exchange is not supported" in m for _, _, m in log.messages), log.format()
    cs = FMU3Slave(guid=model_description3.guid, unzipDirectory=unzipdir3,
                   modelIdentifier="JilesAtherton", instanceName="no-events")
    cs.instantiate(eventModeUsed=False, logMessage=log)
    cs.enterInitializationMode()
    cs.exitInitializationMode()
    with pytest.raises(Exception):
        cs.enterEventMode()
    assert any("Event Mode is not used" in m for _, _, m in log.messages), log.format()
    cs.freeInstance()


def _event_mode_master(unzipdir3, model_description3, u_d, H):
    """Drives the FMU as a master that evaluates direct feedthrough at each
    communication point (Simulink with an FMI 3.0 co-simulation FMU that has
    Event Mode): per step, Event Mode at t_n with the inputs of t_n, the
    outputs of t_n read there, then Step Mode and the step. Returns v and M
    read in Event Mode, and the flags the FMU reported."""
    from fmpy.fmi3 import FMU3Slave

    log = Log3()
    fmu = FMU3Slave(guid=model_description3.guid, unzipDirectory=unzipdir3,
                    modelIdentifier="JilesAtherton", instanceName="simulink-like")
    fmu.instantiate(eventModeUsed=True, logMessage=log)
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()  # into Event Mode
    flags = [fmu.updateDiscreteStates()]
    fmu.enterStepMode()
    v = np.empty(len(u_d))
    M = np.empty(len(u_d))
    steps = []
    for n in range(len(u_d)):
        fmu.enterEventMode()
        fmu.setFloat64([VR["u_d"], VR["H"]], [float(u_d[n]), float(H[n])])
        v[n], M[n] = fmu.getFloat64([VR["v"], VR["M"]])
        flags.append(fmu.updateDiscreteStates())
        fmu.enterStepMode()
        steps.append(fmu.doStep(currentCommunicationPoint=n * STEP, communicationStepSize=STEP))
    fmu.terminate()
    fmu.freeInstance()
    log.assert_clean()
    return v, M, flags, steps


def test_event_mode_gives_the_feedthrough_without_a_steps_delay(unzipdir3, model_description3,
                                                                record_err):
    """v(t_n) read in Event Mode answers u_d(t_n) and M(t_n) answers H(t_n):
    the reference after each sample, with no lag (a master without Event Mode
    reads the outputs after the step, which the held inputs make the same
    values one communication point later). The FMU asks for nothing: no
    discrete-state update, no event, no termination."""
    u = U_MAJOR
    H = np.resize(MINOR, len(u))
    v, M, flags, steps = _event_mode_master(unzipdir3, model_description3, u, H)
    v_ref, _ = ref_inverse(u, "ising")
    record_err("v", assert_close(v, v_ref, "v read in Event Mode at t_n"))
    record_err("M", assert_close(M, ref_forward(H, "ising"), "M read in Event Mode at t_n"))
    # the lag would be visible: the reference one sample late is far off
    assert np.max(np.abs(v[1:] - v_ref[:-1])) > 1e2
    assert all(f == (False, False, False, False, False, 0.0) for f in flags), flags[:3]
    assert all(not (event or terminate or early) for event, terminate, early, _ in steps)
