"""The importer matrix: a compensated 1 Hz triangle (u_d amplitude 6e5 A/m,
1 kHz communication steps, 1 s) through several masters, against the reference.

Notation: u_n = u_d(t_n), t_n = n*h. Held inputs: the outputs after
doStep(t_n, h) are the operators at u_n, so the row at t_{n+1} belongs to u_n
(a one-sample lag of the held-input semantics itself, present everywhere).
When the compensator and the actuator are two instances connected by the
master, the master may add a further step between them: after its step n the
actuator has been stepped with H = v_{n-1} (the compensator output of the
previous step, Jacobi) or with v_n (Gauss-Seidel). Each test states which one
its master is and builds the expected values with that delay explicitly.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.simulation import Input

import reference as R
from conftest import (MS, N_STEPS, STEP, TOL, U_AMP, VR, assert_close, fmpy_input_derivatives_fixed, ref_forward,
                      ref_inverse, triangle)

VENV_BIN = Path(sys.executable).parent

T = np.arange(N_STEPS + 1) * STEP
U = triangle(T, U_AMP)  # u_0 .. u_N


def _expected_chain(delay):
    """(v, M) after each of the N steps when the actuator gets the compensator's
    output `delay` steps late (0: same step, 1: previous step)."""
    u = U[:-1]
    v, Mc = ref_inverse(u, "ising")
    H = np.r_[np.zeros(delay), v[: len(v) - delay]]
    return v, ref_forward(H, "ising")


def _complaints(text):
    return [ln for ln in text.splitlines() if re.search(r"\b(warn|warning|error|fatal|critical)\b", ln, re.I)]


# --------------------------------------------------------------------------
# fmpy


def test_fmpy_slave_series(slave, record_err):
    s = slave(params=dict(series=True))
    v, M = s.run(STEP, u_d=U[:-1])
    v_ref, _ = ref_inverse(U[:-1], "ising")
    record_err("v", assert_close(v, v_ref, "v"))
    record_err("M_vs_u", assert_close(M, U[:-1], "M == u_n after step n"))
    s.log.assert_clean()


def test_fmpy_slave_two_instances(slave, record_err):
    """This test is the master: comp is stepped first and its fresh v is set
    on act before act's step (Gauss-Seidel), so no extra delay."""
    comp, act = slave(), slave()
    v = np.empty(N_STEPS)
    M = np.empty(N_STEPS)
    for n in range(N_STEPS):
        comp.set(u_d=U[n])
        v[n], _ = comp.step(STEP)
        act.set(H=v[n])
        _, M[n] = act.step(STEP)
    v_ref, M_ref = _expected_chain(0)
    record_err("v", assert_close(v, v_ref, "v"))
    record_err("M", assert_close(M, M_ref, "M"))
    assert_close(M, U[:-1], "M == u_n")
    comp.log.assert_clean()
    act.log.assert_clean()


def test_fmpy_slave_series_input_derivatives(slave, record_err):
    """Derivatives towards the next sample: after step n the outputs are at
    u_{n+1}, the held lag disappears."""
    du = np.diff(U) / STEP
    s = slave(params=dict(series=True))
    v, M = s.run(STEP, u_d=U[:-1], du_d=du)
    v_ref, _ = ref_inverse(U[1:], "ising")
    record_err("v", assert_close(v, v_ref, "v with input derivatives"))
    record_err("M_vs_u", assert_close(M, U[1:], "M == u_{n+1}"))
    s.log.assert_clean()


def _sig(**cols):
    names = list(cols)
    return np.array(list(zip(T, *(cols[n] for n in names))),
                    dtype=[("time", np.float64)] + [(n, np.float64) for n in names])


def test_fmpy_simulate_series(fmu_path, record_err):
    logs = []
    res = simulate_fmu(str(fmu_path), stop_time=T[-1], output_interval=STEP, input=_sig(u_d=U, H=0 * U),
                       output=["v", "M"], start_values={"series": True}, logger=lambda *a: logs.append(a))
    v_ref, _ = ref_inverse(U[:-1], "ising")
    record_err("v", assert_close(res["v"], np.r_[0.0, v_ref], "v"))
    record_err("M_vs_u", assert_close(res["M"], np.r_[0.0, U[:-1]], "M (row t_{n+1} == u_n)"))
    assert not [a for a in logs if a[2] >= 1], logs


def test_fmpy_simulate_series_input_derivatives(fmu_path, record_err):
    """fmpy sets at t_n the table value and the slope of the segment ending at
    t_n (backward difference, see test_fmu_results), so the line over
    [t_n, t_n+h] extrapolates the previous segment: it ends at u_{n+1} except
    in the step right after each peak, where it overshoots."""
    logs = []
    with fmpy_input_derivatives_fixed():
        res = simulate_fmu(str(fmu_path), stop_time=T[-1], output_interval=STEP, input=_sig(u_d=U, H=0 * U),
                           output=["v", "M"], start_values={"series": True}, set_input_derivatives=True,
                           logger=lambda *a: logs.append(a))
    table = np.array([U])
    path = []
    for tn in res["time"][:-1]:
        val, der = Input.interpolate(time=tn, t=T, table=table)
        path += [float(val[0]), float(val[0] + der[0] * STEP)]
    im = R.InverseModel(R.PAPER, "ising")
    v_ref = np.array([im.step(x) for x in path])[1::2]
    record_err("v", assert_close(res["v"], np.r_[0.0, v_ref], "v"))
    record_err("M_vs_u", assert_close(res["M"], np.r_[0.0, path[1::2]], "M == end of the input line"))
    assert not [a for a in logs if a[2] >= 1], logs


# --------------------------------------------------------------------------
# libcosim


def _libcosim_run(fmu_path, two_instances):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_step_size(int(round(STEP * 1e9)))  # nanoseconds
    comp = ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_path), instance_name="comp"))
    assert comp >= 0, "libcosim could not load the FMU"
    if two_instances:
        act = ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_path), instance_name="act"))
        assert act >= 0
        # returns the libcosim status code, 0 on success
        assert ex.connect_real_variables(comp, 3, act, 2) == 0, "connect comp.v -> act.H"
    else:
        act = comp
        assert ex.boolean_initial_value(comp, 12, True), "series = true"
    man = CosimManipulator.create_override()
    assert ex.add_manipulator(man)
    obs = CosimObserver.create_last_value()
    assert ex.add_observer(obs)
    v = np.empty(N_STEPS)
    M = np.empty(N_STEPS)
    for n in range(N_STEPS):
        assert man.slave_real_values(comp, [1], [float(U[n])])
        assert ex.step(1), f"libcosim step {n} failed"
        v[n] = obs.last_real_values(comp, [3])[0]
        M[n] = obs.last_real_values(act, [4])[0]
    return v, M


#: libcosim's one warning per Enumeration variable of the FMU
LIBCOSIM_ENUM_WARNINGS = [
    f"FMI 2.0 Enumeration variable type not supported, variable with name {name} will be ignored"
    for name in ("anhysteretic", "drive", "geometry")
]


def _known(line):
    return any(w in line for w in LIBCOSIM_ENUM_WARNINGS)


def _libcosim_complaints(text):
    return [ln for ln in _complaints(text) if not _known(ln)]


def test_libcosim_two_instances(fmu_path, capfd, record_err):
    """libcosim's fixed_step_algorithm steps all slaves (in parallel) and then
    transfers the connections (Jacobi), and its observer records the values
    read right after doStep: after step n, act has been stepped with
    H = v_{n-1}, so M = N(v_{n-1}) = u_{n-1}: one step of master delay."""
    v, M = _libcosim_run(fmu_path, two_instances=True)
    out = capfd.readouterr()
    v_ref, M_ref = _expected_chain(1)
    record_err("v", assert_close(v, v_ref, "comp v"))
    record_err("M", assert_close(M, M_ref, "act M, one step behind (Jacobi)"))
    assert_close(M[1:], U[:-2], "act M == u_{n-1}")
    bad = _libcosim_complaints(out.out + out.err)
    assert not bad, "libcosim complained:\n" + "\n".join(bad)


def test_libcosim_series(fmu_path, capfd, record_err):
    v, M = _libcosim_run(fmu_path, two_instances=False)
    out = capfd.readouterr()
    v_ref, _ = ref_inverse(U[:-1], "ising")
    record_err("v", assert_close(v, v_ref, "v"))
    record_err("M_vs_u", assert_close(M, U[:-1], "M == u_n"))
    bad = _libcosim_complaints(out.out + out.err)
    assert not bad, "libcosim complained:\n" + "\n".join(bad)


def test_libcosim_loads_with_only_its_known_enumeration_limitation(fmu_path, capfd):
    """What libcosim prints while loading the FMU. libcosim 0.0.6 has no FMI 2.0
    Enumeration support: it prints one warning for each Enumeration variable and
    ignores `anhysteretic`, `drive` and `geometry`, so the Langevin curve, the
    flux drive and the rod geometry cannot be selected from libcosim (the
    importer's limitation, documented in docs/importers.md; the interface keeps
    the Enumeration type the FMI standard provides for such a choice). Anything
    else it prints about the FMU fails the test."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_step_size(int(round(STEP * 1e9)))
    assert ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_path), instance_name="x")) >= 0
    out = capfd.readouterr()
    text = out.out + out.err
    bad = _libcosim_complaints(text)
    assert not bad, "libcosim warned about the FMU:\n" + "\n".join(bad)
    known = [ln for ln in _complaints(text) if _known(ln)]
    assert len(known) <= len(LIBCOSIM_ENUM_WARNINGS), known


# --------------------------------------------------------------------------
# Ecos


def _ecos_run(fmu_path, two_instances):
    from ecospy import EcosLib, EcosSimulation, EcosSimulationStructure

    EcosLib.set_log_level("warn")
    ss = EcosSimulationStructure()
    ss.add_model("comp", str(fmu_path))
    if two_instances:
        ss.add_model("act", str(fmu_path))
        ss.make_real_connection("comp::v", "act::H")
        act = "act"
    else:
        ss.add_parameter_set("series", {"comp::series": True})
        act = "comp"
    sim = EcosSimulation(structure=ss, step_size=STEP)
    try:
        sim.init(parameter_set=None if two_instances else "series")
        if not two_instances:
            assert sim.get_bool("comp::series") is True
        v = np.empty(N_STEPS)
        M = np.empty(N_STEPS)
        for n in range(N_STEPS):
            sim.set_real("comp::u_d", float(U[n]))
            sim.step(1)
            v[n] = sim.get_real("comp::v")
            M[n] = sim.get_real(f"{act}::M")
        sim.terminate()
    finally:
        sim.free()
        ss.free()
    return v, M


def test_ecos_two_instances(fmu_path, capfd, record_err):
    """Ecos' fixed_step_algorithm steps all instances in parallel (Jacobi), so
    act's doStep in step n commits H = v_{n-1}. But after the step Ecos
    transfers the connections, sets act.H = v_n and reads the outputs again
    (simulation::step: transferData, apply_sets, apply_gets). M has direct
    feedthrough from H, and the FMU evaluates a read after a set from its
    committed state without accumulating, so the M Ecos shows is N(v_n) = u_n:
    no visible delay, while act's committed memory is one step behind (it
    catches up in the next doStep)."""
    v, M = _ecos_run(fmu_path, two_instances=True)
    out = capfd.readouterr()
    v_ref, M_ref = _expected_chain(0)
    record_err("v", assert_close(v, v_ref, "comp v"))
    record_err("M", assert_close(M, M_ref, "act M (read after the transfer)"))
    assert_close(M, U[:-1], "act M == u_n")
    bad = _complaints(out.out + out.err)
    assert not bad, "Ecos complained:\n" + "\n".join(bad)


def test_ecos_series(fmu_path, capfd, record_err):
    v, M = _ecos_run(fmu_path, two_instances=False)
    out = capfd.readouterr()
    v_ref, _ = ref_inverse(U[:-1], "ising")
    record_err("v", assert_close(v, v_ref, "v"))
    record_err("M_vs_u", assert_close(M, U[:-1], "M == u_n"))
    bad = _complaints(out.out + out.err)
    assert not bad, "Ecos complained:\n" + "\n".join(bad)


# --------------------------------------------------------------------------
# fmu-manipulation-toolbox: fmucontainer


CONTAINER_CSV = """rule;from_fmu;from_port;to_fmu;to_port
FMU;comp.fmu;;;
FMU;act.fmu;;;
INPUT;;u_d;comp.fmu;u_d
LINK;comp.fmu;v;act.fmu;H
OUTPUT;comp.fmu;v;;v
OUTPUT;act.fmu;M;;M
DROP;comp.fmu;M;;
DROP;act.fmu;v;;
"""

# the container runtime prints its banner with statuses WARNING/ERROR and category "Error"
CONTAINER_BANNER = (re.compile(r"^FMUContainer 'V[\d.]+'$"), re.compile(r"^Solver configure\.*$"),
                    re.compile(r"^Container use (PARALLEL|SEQUENTIAL) mode"))


def _build_container(fmu_path, workdir, sequential):
    shutil.copy(fmu_path, workdir / "comp.fmu")
    shutil.copy(fmu_path, workdir / "act.fmu")
    (workdir / "chain.csv").write_text(CONTAINER_CSV)
    cmd = [str(VENV_BIN / "fmucontainer"), "-container", "chain.csv:%g" % STEP, "-fmu-directory", str(workdir)]
    if sequential:
        cmd.append("-sequential")
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=workdir, timeout=120)
    out = r.stdout + r.stderr
    assert r.returncode == 0 and (workdir / "chain.fmu").is_file(), out
    bad = [ln for ln in out.splitlines() if ln.strip() and not ln.startswith("INFO")]
    assert not bad, "fmucontainer complained:\n" + "\n".join(bad)
    return workdir / "chain.fmu"


@pytest.mark.parametrize("sequential", [False, True], ids=["parallel", "sequential"])
def test_fmucontainer_chain(fmu_path, workdir, sequential, record_err):
    """The container's default (parallel) mode steps the embedded FMUs with the
    link values of the previous step (Jacobi): act's H in the container step
    n is v_{n-1}, one step of master delay. -sequential steps them in order
    and updates the link in between (Gauss-Seidel): no delay. On top of that,
    the container itself is driven by fmpy with held inputs (row t_{n+1}
    belongs to u_n)."""
    chain = _build_container(fmu_path, workdir, sequential)
    logs = []
    res = simulate_fmu(str(chain), stop_time=T[-1], output_interval=STEP,
                       input=_sig(**{"u_d": U, "H": 0 * U, "act.u_d": 0 * U}), output=["v", "M"],
                       logger=lambda *a: logs.append(a))
    delay = 0 if sequential else 1
    v_ref, M_ref = _expected_chain(delay)
    record_err("v", assert_close(res["v"], np.r_[0.0, v_ref], "container v"))
    record_err("M", assert_close(res["M"], np.r_[0.0, M_ref], f"container M, delay {delay}"))
    bad = [a for a in logs if a[2] >= 1 and not any(p.search(a[4].decode()) for p in CONTAINER_BANNER)]
    assert not bad, "container logged:\n" + "\n".join(f"[{a[2]}] {a[3]}: {a[4]}" for a in bad)


# --------------------------------------------------------------------------
# fmuloader: resolves every function of the standard's header when it loads
# the library (FMI 2.0's Model Exchange functions too)


def _fmuloader_messages():
    messages = []

    def log(*args):
        messages.append(args)

    return messages, log


def _fmuloader_bad(messages):
    """Messages at status warning or worse: (..., status, category, message)
    with the status the first int among the arguments."""
    return [m for m in messages if next(a for a in m if isinstance(a, int)) >= 1]


def test_fmuloader_fmi2_series(fmu_path, model_description, record_err):
    from fmuloader.fmi2 import Fmi2Slave, Fmi2Type

    messages, log = _fmuloader_messages()
    s = Fmi2Slave(fmu_path, model_identifier="JilesAtherton")
    s.instantiate("series", Fmi2Type.CO_SIMULATION, guid=model_description.guid, log_message_callback=log)
    s.set_boolean([VR["series"]], [True])
    s.setup_experiment(start_time=0.0)
    s.enter_initialization_mode()
    s.exit_initialization_mode()
    v = np.empty(N_STEPS)
    M = np.empty(N_STEPS)
    for n in range(N_STEPS):
        s.set_real([1], [float(U[n])])
        s.do_step(n * STEP, STEP)
        v[n], M[n] = s.get_real([3, 4])
    # and the Model Exchange functions it bound refuse, saying why
    with pytest.raises(Exception):
        s.enter_event_mode()
    s.free_instance()
    v_ref, _ = ref_inverse(U[:-1], "ising")
    record_err("v", assert_close(v, v_ref, "v"))
    record_err("M_vs_u", assert_close(M, U[:-1], "M == u_n"))
    # fmuloader's FMI 2.0 logger is a ctypes callback without the variadic
    # arguments: it receives the format ("%s") instead of the message, so only
    # the one error (of the Model Exchange call) can be checked
    bad = _fmuloader_bad(messages)
    assert [(m[2], m[3]) for m in bad] == [(3, b"logStatusError")], bad


def test_fmuloader_fmi3_series_and_event_mode(fmu3_path, model_description3, record_err):
    """Series mode stepped as usual, then the compensator driven through
    Event Mode: v(t_n) read in Event Mode answers u_d(t_n)."""
    from fmuloader.fmi3 import Fmi3Slave

    messages, log = _fmuloader_messages()
    s = Fmi3Slave(fmu3_path, model_identifier="JilesAtherton")
    s.instantiate_co_simulation("series", instantiation_token=model_description3.guid,
                                log_message_callback=log)
    s.set_boolean([VR["series"]], [True])
    s.enter_initialization_mode(start_time=0.0)
    s.exit_initialization_mode()
    v = np.empty(N_STEPS)
    M = np.empty(N_STEPS)
    for n in range(N_STEPS):
        s.set_float64([1], [float(U[n])])
        s.do_step(n * STEP, STEP)
        v[n], M[n] = s.get_float64([3, 4])
    s.terminate()
    s.free_instance()
    v_ref, _ = ref_inverse(U[:-1], "ising")
    record_err("v", assert_close(v, v_ref, "v"))
    record_err("M_vs_u", assert_close(M, U[:-1], "M == u_n"))

    e = Fmi3Slave(fmu3_path, model_identifier="JilesAtherton")
    e.instantiate_co_simulation("events", instantiation_token=model_description3.guid,
                                event_mode_used=True, log_message_callback=log)
    e.enter_initialization_mode(start_time=0.0)
    e.exit_initialization_mode()
    e.update_discrete_states()
    e.enter_step_mode()
    v_event = np.empty(N_STEPS)
    for n in range(N_STEPS):
        e.enter_event_mode()
        e.set_float64([1], [float(U[n])])
        v_event[n] = e.get_float64([3])[0]
        e.enter_step_mode()
        e.do_step(n * STEP, STEP)
    e.terminate()
    e.free_instance()
    record_err("v_event", assert_close(v_event, v_ref, "v in Event Mode, no delay"))
    assert not _fmuloader_bad(messages), messages
