"""Results of the FMU against the reference implementation (reference.py).

Every comparison uses the band 1e-6*Ms (conftest.TOL). Driving is sample by
sample through fmpy's FMU2Slave (conftest.Slave) or through simulate_fmu with
an input signal. With held inputs, the outputs after doStep(t, h) are the
operators at the inputs set at t: after n steps the FMU has seen the samples
0..n-1. With input derivative d the outputs after the step are the operators
at input(t) + d*h, reached along the path  committed -> input(t) -> input(t) + d*h.
"""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.simulation import Input

import reference as R
from conftest import (MAJOR, MINOR, MS, STEP, TOL, U_MAJOR, U_MINOR, CURVE_OF, assert_close,
                      fmpy_input_derivatives_fixed, legs, max_err, ref_forward, ref_inverse)

CURVES = [1, 2]


def _forward_path(path, curve, params=None):
    fm = R.ForwardModel(dict(R.PAPER, **(params or {})), curve)
    return np.array([fm.step(h) for h in path])


# --------------------------------------------------------------------------
# the operators, sample by sample (held inputs)


@pytest.mark.parametrize("anh", CURVES)
@pytest.mark.parametrize("signal", ["major", "minor"])
def test_forward_loops(any_slave, anh, signal, record_err):
    H = MAJOR if signal == "major" else MINOR
    s = any_slave(params=dict(anhysteretic=anh))
    v, M = s.run(STEP, H=H)
    err = assert_close(M, ref_forward(H, CURVE_OF[anh]), f"M on {signal} loop, {CURVE_OF[anh]}")
    record_err("max_err_M", err)
    assert np.all(v == 0.0), "v must stay 0 with u_d = 0"
    s.log.assert_clean()


@pytest.mark.parametrize("anh", CURVES)
@pytest.mark.parametrize("signal", ["major", "minor"])
def test_inverse_loops(any_slave, anh, signal, record_err):
    u = U_MAJOR if signal == "major" else U_MINOR
    s = any_slave(params=dict(anhysteretic=anh))
    v, M = s.run(STEP, u_d=u)
    v_ref, M_ref = ref_inverse(u, CURVE_OF[anh])
    assert np.allclose(M_ref, u, rtol=0, atol=TOL), "reference: all of u must be reachable"
    err = assert_close(v, v_ref, f"v on {signal} loops, {CURVE_OF[anh]}")
    record_err("max_err_v", err)
    assert np.all(M == 0.0), "M must stay 0 with H = 0 (not in series mode)"
    s.log.assert_clean()


@pytest.mark.parametrize("anh", CURVES)
def test_series_mode(any_slave, anh, record_err):
    """series = true: the actuator is driven by v in the same step, so M == u_d."""
    u = U_MINOR
    s = any_slave(params=dict(anhysteretic=anh, series=True))
    # input H must be ignored
    H_junk = np.linspace(-1e5, 2e5, len(u))
    v, M = s.run(STEP, u_d=u, H=H_junk)
    v_ref, _ = ref_inverse(u, CURVE_OF[anh])
    e_v = assert_close(v, v_ref, "v in series mode")
    e_u = assert_close(M, u, "M == u_d in series mode")
    e_f = assert_close(M, ref_forward(v_ref, CURVE_OF[anh]), "M == N(v_ref) in series mode")
    record_err("max_err_v", e_v)
    record_err("max_err_M_vs_u", e_u)
    record_err("max_err_M_vs_Nv", e_f)
    s.log.assert_clean()


def test_parameter_change_mid_run(any_slave, record_err):
    """Set k and a at a communication point: from there on the new values act,
    H and M carry over (ForwardModel.set_params keeps H and M)."""
    H = MINOR
    n1 = len(H) // 2
    new = dict(k=8000.0, a=1.2e5)
    s = any_slave()
    _, M1 = s.run(STEP, H=H[:n1])
    s.set_params(**new)
    _, M2 = s.run(STEP, H=H[n1:])
    fm = R.ForwardModel(R.PAPER, "ising")
    ref1 = [fm.step(h) for h in H[:n1]]
    fm.set_params(**new)
    ref2 = [fm.step(h) for h in H[n1:]]
    err = assert_close(np.r_[M1, M2], np.r_[ref1, ref2], "M with k, a changed mid-run")
    record_err("max_err_M", err)
    # the change must matter (otherwise the test proves nothing)
    assert max_err(ref2, ref_forward(H, "ising")[n1:]) > 1e3
    s.log.assert_clean()


def test_compensator_parameter_change_mid_run(any_slave, record_err):
    u = U_MINOR
    n1 = len(u) // 3
    s = any_slave(params=dict(series=True))
    v1, M1 = s.run(STEP, u_d=u[:n1])
    s.set_params(k=7000.0, c=0.25)
    v2, M2 = s.run(STEP, u_d=u[n1:])
    im = R.InverseModel(R.PAPER, "ising")
    ref1 = [im.step(x) for x in u[:n1]]
    im.set_params(k=7000.0, c=0.25)
    ref2 = [im.step(x) for x in u[n1:]]
    e_v = assert_close(np.r_[v1, v2], np.r_[ref1, ref2], "v with k, c changed mid-run")
    e_u = assert_close(np.r_[M1, M2], u, "series M == u_d across a parameter change")
    record_err("max_err_v", e_v)
    record_err("max_err_M_vs_u", e_u)
    s.log.assert_clean()


# --------------------------------------------------------------------------
# time semantics


def test_repeated_set_get_does_not_accumulate(any_slave):
    """An iterating master sets inputs and reads outputs many times without a
    step: every read evaluates from the committed state."""
    s = any_slave()
    s.run(STEP, H=legs(0.0, 2e5, n=20), u_d=legs(0.0, 3e5, n=20))
    base = s.outputs()
    first = None
    for i in range(50):
        for H, u in ((2.5e5, 4e5), (-1e5, -2e5), (1.5e5, 2e5)):
            s.set(u_d=u, H=H)
            got = s.outputs()
            assert s.outputs() == got, "two reads without a change differ"
        s.set(u_d=3e5, H=2e5)
        back = s.outputs()
        assert back == base, f"iteration {i}: returning to the committed inputs gives {back}, not {base}"
        s.set(u_d=4e5, H=2.5e5)
        now = s.outputs()
        if first is None:
            first = now
        assert now == first, f"iteration {i}: {now} != {first}"
    # and the peeked values are the operators from the committed state
    fm = R.ForwardModel(R.PAPER, "ising")
    for h in legs(0.0, 2e5, n=20):
        fm.step(h)
    assert abs(first[1] - fm.peek(2.5e5)) <= TOL
    # stepping now commits exactly once
    v, M = s.step(STEP)
    assert (v, M) == first
    s.log.assert_clean()


def test_input_derivatives_slave(slave, record_err):
    """FMU2Slave.setRealInputDerivatives: the input moves along a line over the
    step; the output after the step is the operator at the end of the line,
    reached from the committed state through the value set at t. The slopes
    here overshoot the next sample (x1.5), so at every reversal the line
    end and the next start lie on opposite sides of a turn."""
    h = STEP
    H = MINOR
    dH = 1.5 * np.diff(np.r_[0.0, H]) / h  # slope of the leg arriving at each sample, overshooting
    u = U_MINOR[: len(H)] if len(U_MINOR) >= len(H) else np.resize(U_MINOR, len(H))
    du = 0.5 * np.diff(np.r_[0.0, u]) / h  # undershooting
    s = slave()
    v, M = s.run(h, u_d=u, H=H, du_d=du, dH=dH)
    path_H = np.column_stack([H, H + dH * h]).ravel()
    M_ref = _forward_path(path_H, "ising")[1::2]
    e_M = assert_close(M, M_ref, "M with input derivatives")
    im = R.InverseModel(R.PAPER, "ising")
    v_ref = np.array([(im.step(a), im.step(a + b * h))[1] for a, b in zip(u, du)])
    e_v = assert_close(v, v_ref, "v with input derivatives")
    # sanity: the end-of-line values differ from the held ones
    assert max_err(M_ref, ref_forward(H, "ising")) > 1e3
    record_err("max_err_M", e_M)
    record_err("max_err_v", e_v)
    s.log.assert_clean()


def test_input_derivative_line_starts_at_input(slave):
    """The line of a step starts at the value set at t, not at the committed
    input: committed at 2e5 (rising), then H(t) = 1e5 with dH/dt = 1e7 over
    1 ms: the field goes down to 1e5 and back up to 1.1e5, a small minor loop.
    Going straight from 2e5 to 1.1e5 would miss that reversal."""
    s = slave()
    s.run(STEP, H=legs(0.0, 2e5, n=10))
    s.set(H=1e5)
    s.set_der(H=1e7)
    _, M = s.step(STEP)
    fm = R.ForwardModel(R.PAPER, "ising")
    for h in legs(0.0, 2e5, n=10):
        fm.step(h)
    direct = fm.peek(1.1e5)
    fm.step(1e5)
    through = fm.step(1.1e5)
    assert abs(through - direct) > 1e3  # the two readings are distinguishable
    assert abs(M - through) <= TOL, (
        f"M = {M}: expected {through} (path 2e5 -> 1e5 -> 1.1e5); "
        f"going straight 2e5 -> 1.1e5 gives {direct}")


def test_input_derivative_reset_by_step(slave):
    """A derivative set for one step does not leak into the next one (the master
    sets derivatives per step; without a new call the input is held)."""
    s = slave()
    s.set(H=1e5)
    s.set_der(H=1e7)  # line to 1.1e5
    _, M1 = s.step(STEP)
    s.set(H=1.1e5)
    _, M2 = s.step(STEP)
    fm = R.ForwardModel(R.PAPER, "ising")
    assert abs(M1 - (fm.step(1e5), fm.step(1.1e5))[1]) <= TOL
    assert abs(M2 - fm.step(1.1e5)) <= TOL


def _signal(t, H):
    return np.array(list(zip(t, H)), dtype=[("time", np.float64), ("H", np.float64)])


def _u_signal(t, u):
    return np.array(list(zip(t, u)), dtype=[("time", np.float64), ("u_d", np.float64)])


@pytest.mark.parametrize("anh", CURVES)
def test_simulate_fmu_held(fmu_path, anh, record_err):
    """simulate_fmu with an input table on the communication grid and no input
    derivatives: fmpy applies input(t) before doStep(t, h); the row at t + h
    is therefore the operator at the sample of t (a one-sample lag that is
    part of the held-input semantics, not an error)."""
    H = np.r_[0.0, MAJOR]
    t = np.arange(len(H)) * STEP
    logs = []
    res = simulate_fmu(str(fmu_path), start_time=0.0, stop_time=t[-1], output_interval=STEP,
                       input=_signal(t, H), output=["M", "v"], start_values={"anhysteretic": anh},
                       logger=lambda *a: logs.append(a), validate=True)
    assert np.allclose(res["time"], t, rtol=0, atol=1e-12)
    # row 0: after initialization with H(0); row j: after doStep(t_{j-1}) with H(t_{j-1})
    expected = np.r_[0.0, ref_forward(H[:-1], CURVE_OF[anh])]
    err = assert_close(res["M"], expected, "simulate_fmu M, held inputs")
    record_err("max_err_M", err)
    assert not [a for a in logs if a[2] >= 1], logs


@pytest.mark.parametrize("aligned", [True, False], ids=["knots-on-grid", "knots-off-grid"])
def test_simulate_fmu_input_derivatives(fmu_path, aligned, record_err):
    """simulate_fmu(set_input_derivatives=True). fmpy (Input.apply) sets, before
    doStep(t, h), the value interpolated at t and the slope of the table segment
    it interpolates on; at a knot exactly on t that is the segment ENDING at t
    (np.searchsorted side 'left'), i.e. a backward difference, so the line
    extrapolates the previous segment over the step. The expected values
    follow the same path from the reference: committed -> input(t) -> input(t)+d*h.
    With knots on the grid the line overshoots at every reversal; with knots
    between grid points a knot inside the step bends the true signal away
    from the line."""
    h = STEP
    if aligned:
        tk = np.arange(len(MINOR) + 1) * h
    else:
        tk = (np.arange(len(MINOR) + 1) * 2.5 + 0.5) * h
        tk[0] = 0.0
    Hk = np.r_[0.0, MINOR]
    stop = round(tk[-1] / h) * h
    sig = _signal(tk, Hk)
    logs = []
    with pytest.raises(ValueError, match="same size"):
        # fmpy 0.3.32 as released (see conftest.fmpy_input_derivatives_fixed); if
        # this stops raising, fmpy has been fixed and the workaround can go
        simulate_fmu(str(fmu_path), start_time=0.0, stop_time=stop, output_interval=h, input=sig,
                     output=["M"], set_input_derivatives=True)
    with fmpy_input_derivatives_fixed():
        res = simulate_fmu(str(fmu_path), start_time=0.0, stop_time=stop, output_interval=h, input=sig,
                           output=["M"], set_input_derivatives=True, logger=lambda *a: logs.append(a))
    times = res["time"]
    table = np.array([Hk])
    path = []
    for tn in times[:-1]:
        val, der = Input.interpolate(time=tn, t=tk, table=table)
        path += [float(val[0]), float(val[0] + der[0] * h)]
    expected = np.r_[0.0, _forward_path(path, "ising")[1::2]]
    err = assert_close(res["M"], expected, "simulate_fmu M with input derivatives")
    record_err("max_err_M", err)
    # and it is not the held result
    held = np.r_[0.0, _forward_path([float(Input.interpolate(tn, tk, table)[0][0]) for tn in times[:-1]], "ising")]
    assert max_err(held, expected) > 1e3
    assert not [a for a in logs if a[2] >= 1], logs


def test_simulate_fmu_series_inverse(fmu_path, record_err):
    """simulate_fmu in series mode, u_d from a table: v is the compensator, M == u_d."""
    u = np.r_[0.0, U_MAJOR]
    t = np.arange(len(u)) * STEP
    res = simulate_fmu(str(fmu_path), start_time=0.0, stop_time=t[-1], output_interval=STEP,
                       input=_u_signal(t, u), output=["M", "v"], start_values={"series": True})
    v_ref, _ = ref_inverse(u[:-1], "ising")
    e_v = assert_close(res["v"], np.r_[0.0, v_ref], "simulate_fmu v, series")
    e_u = assert_close(res["M"], np.r_[0.0, u[:-1]], "simulate_fmu M == u_d (one-sample held lag)")
    record_err("max_err_v", e_v)
    record_err("max_err_M_vs_u", e_u)


# --------------------------------------------------------------------------
# FMU state


def test_state_get_set_bit_identical(any_slave):
    H = MINOR
    u = np.resize(U_MINOR, len(H))
    n1 = len(H) // 3
    s = any_slave()
    s.run(STEP, H=H[:n1], u_d=u[:n1])
    t0 = s.t
    st = s.get_state()
    vA, MA = s.run(STEP, H=H[n1:], u_d=u[n1:])
    s.set_state(st)
    s.t = t0
    vB, MB = s.run(STEP, H=H[n1:], u_d=u[n1:])
    assert np.array_equal(MA, MB) and np.array_equal(vA, vB), "restored state does not reproduce the run bit for bit"
    # the state holds parameters too: change k, restore, rerun
    s.set_state(st)
    s.t = t0
    s.set_params(k=9000.0)
    s.set_state(st)
    vC, MC = s.run(STEP, H=H[n1:], u_d=u[n1:])
    assert np.array_equal(MA, MC) and np.array_equal(vA, vC), "parameters are not part of the FMU state"
    s.free_state(st)
    s.log.assert_clean()


def test_state_serialize_bit_identical(any_slave):
    H = MINOR
    u = np.resize(U_MINOR, len(H))
    n1 = len(H) // 2
    s = any_slave()
    s.run(STEP, H=H[:n1], u_d=u[:n1])
    t0 = s.t
    st = s.get_state()
    blob = s.serialize(st)
    s.free_state(st)
    assert isinstance(blob, (bytes, bytearray)) and len(blob) > 0
    vA, MA = s.run(STEP, H=H[n1:], u_d=u[n1:])
    # into the same instance
    st2 = s.deserialize(blob)
    s.set_state(st2)
    s.free_state(st2)
    s.t = t0
    vB, MB = s.run(STEP, H=H[n1:], u_d=u[n1:])
    assert np.array_equal(MA, MB) and np.array_equal(vA, vB)
    # into a fresh instance
    s2 = any_slave()
    st3 = s2.deserialize(blob)
    s2.set_state(st3)
    s2.free_state(st3)
    s2.t = t0
    vC, MC = s2.run(STEP, H=H[n1:], u_d=u[n1:])
    assert np.array_equal(MA, MC) and np.array_equal(vA, vC)
    # a corrupted blob is refused, not silently accepted
    with pytest.raises(Exception):
        s2.deserialize(bytes(blob[: len(blob) // 2]))
    s.log.assert_clean()


# --------------------------------------------------------------------------
# derivatives


EPS_H = 1.0  # A/m, finite-difference step


def _fd_forward(fm, delta):
    """One-sided difference in the direction delta, Richardson-extrapolated
    (error O(EPS_H^2)): hysteresis has no two-sided derivative at a reversal."""
    d1 = (fm.peek(fm.H + delta * EPS_H) - fm.M) / (delta * EPS_H)
    d2 = (fm.peek(fm.H + delta * EPS_H / 2) - fm.M) / (delta * EPS_H / 2)
    return 2 * d2 - d1


def _states(path):
    """Yield (index, ForwardModel) after each sample of the path."""
    fm = R.ForwardModel(R.PAPER, "ising")
    for i, h in enumerate(path):
        fm.step(h)
        yield i, fm


CHECK_PATH = legs(0.0, 2e5, -1e5, 1.5e5, n=8)


@pytest.mark.parametrize("delta", [1.0, -1.0])
def test_output_derivative_dM_dt(slave, delta, record_err):
    """dM/dt = F(H, M; delta)*dH/dt at the committed point, for both directions
    (including the reversible branch right after each reversal), against a
    finite difference of the reference."""
    s = slave()
    rate = delta * 2e6  # A/m/s
    worst = 0.0
    for i, fm in _states(CHECK_PATH):
        s.set(H=CHECK_PATH[i])
        s.step(STEP)
        s.set_der(H=rate)
        _, dM = s.output_derivatives()
        # Withdraw the slope again: it would otherwise move H over the next step.
        s.set_der(H=0.0)
        F = _fd_forward(fm, delta)
        rel = abs(dM - F * rate) / abs(F * rate)
        worst = max(worst, rel)
        assert rel < 1e-4, f"sample {i}: dM/dt {dM} vs F*dH/dt {F * rate}"
    record_err("max_rel_err", worst)
    s.log.assert_clean()


@pytest.mark.parametrize("delta", [1.0, -1.0])
def test_output_derivative_dv_dt(slave, delta, record_err):
    """dv/dt = du_d/dt / F(v, u_d; delta), the compensator at its committed state."""
    u = np.array([1e5, 3e5, 5e5, 2e5, -1e5, 1e5, 4e5])
    s = slave()
    im = R.InverseModel(R.PAPER, "ising")
    rate = delta * 1e6
    worst = 0.0
    for x in u:
        s.set(u_d=x)
        s.step(STEP)
        im.step(x)
        s.set_der(u_d=rate)
        dv, _ = s.output_derivatives()
        s.set_der(u_d=0.0)
        F = _fd_forward(im.fm, delta)
        rel = abs(dv - rate / F) / abs(rate / F)
        worst = max(worst, rel)
        assert rel < 1e-4, f"u_d={x}: dv/dt {dv} vs {rate / F}"
    record_err("max_rel_err", worst)


def test_output_derivative_after_step(slave):
    """After doStep with input derivative d, the output derivative relates to
    the end of the step (FMI 2.0: 'after fmi2DoStep the returned values are
    related to the end of the communication time step'), where the input
    line still has slope d: dM/dt = F(end)*d."""
    s = slave()
    s.run(STEP, H=legs(0.0, 1e5, n=5))
    rate = 1e7
    s.set(H=1e5)
    s.set_der(H=rate)
    _, M = s.step(STEP)
    fm = R.ForwardModel(R.PAPER, "ising")
    for h in legs(0.0, 1e5, n=5):
        fm.step(h)
    fm.step(1e5 + rate * STEP)
    assert abs(M - fm.M) <= TOL
    _, dM = s.output_derivatives()
    F = _fd_forward(fm, 1.0)
    assert abs(dM - F * rate) <= 1e-4 * abs(F * rate), (
        f"dM/dt after a step with dH/dt = {rate}: got {dM}, expected F*dH/dt = {F * rate}")


def test_directional_derivatives(any_slave, record_err):
    """dM/dH and dv/du_d at the committed state, in the direction of the last
    motion, against finite differences of the reference."""
    s = any_slave()
    fm = R.ForwardModel(R.PAPER, "ising")
    im = R.InverseModel(R.PAPER, "ising")
    u_path = legs(0.0, 5e5, -1e5, 4e5, 3.5e5, n=6)
    H_path = legs(0.0, 2.5e5, -5e4, 2e5, 1.8e5, n=6)
    worst = 0.0
    prev_H = prev_u = 0.0
    for H, u in zip(H_path, u_path):
        s.set(H=H, u_d=u)
        s.step(STEP)
        fm.step(H)
        im.step(u)
        dMdH = s.directional([4], [2], [1.0])[0]
        dvdu = s.directional([3], [1], [1.0])[0]
        F = _fd_forward(fm, np.sign(H - prev_H))
        Fi = _fd_forward(im.fm, np.sign(u - prev_u))
        r1 = abs(dMdH - F) / F
        r2 = abs(dvdu - 1 / Fi) * Fi
        worst = max(worst, r1, r2)
        assert r1 < 1e-4, f"H={H}: dM/dH {dMdH} vs {F}"
        assert r2 < 1e-4, f"u_d={u}: dv/du_d {dvdu} vs {1 / Fi}"
        prev_H, prev_u = H, u
    # linearity in the seed
    assert s.directional([4], [2], [2.0])[0] == pytest.approx(2 * dMdH, rel=1e-12)
    record_err("max_rel_err", worst)
    s.log.assert_clean()
