"""The adaptive compensator through FMPy (docs/adaptive.md, "In the FMU"),
FMI 2.0 and FMI 3.0: two instances in co-simulation, the compensator adapting
from M_meas, the actuator's M of the step before plus seeded Gaussian noise of
0.5 % of Ms, the actuator an instance of known parameters (changed between
steps as tunables where they drift).

The independent references: the estimator's information, read as the
estimates' standard deviations, against the one the recursion of
docs/adaptive.md ("The estimator") builds from the sensitivities dM/dp taken
by finite differences of the independent reference model (reference.py)
along the compensator's field path; and the estimates against the actuator's
known parameters.

Each scenario's tracking error is the largest |M - u_d| of a period in % of
the amplitude, M the actuator's response to the command for u_d in the same
communication step (the instances are stepped Gauss-Seidel).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

import reference as R
from conftest import MS, legs, triangle

H = 1e-3
PER_PERIOD = 1000
AMPLITUDE = 0.85 * MS
NOISE = 0.005 * MS
NAMES = ("Ms", "a", "alpha", "k", "c")
NOMINAL = np.array([R.PAPER[p] for p in NAMES])
WRONG = dict(Ms=MS * 1.05, a=R.PAPER["a"] * 0.92, k=R.PAPER["k"] * 1.2)

#: the estimator's settings that are not parameters of the FMU
#: (docs/adaptive.md, "Settings"), and the FMU's start values of those that are
PRIOR, DRIFT_RATE, OFFSET_PRIOR = 0.1, 3e-4, 0.05
TIME_CONSTANT = 20.0


class Cosim:
    """The compensator `comp` driving the actuator `act` (Gauss-Seidel): at
    each step the compensator takes u_d and M_meas (the actuator's M after
    the last step plus noise), the actuator moves to its v."""

    def __init__(self, comp, act, seed=1, noise=NOISE):
        self.comp, self.act = comp, act
        self.rng = np.random.default_rng(seed)
        self.noise = noise
        self.m = act.get("M")

    def measurement(self):
        return self.m + self.noise * self.rng.standard_normal()

    def step(self, u_d, truth=None):
        """One step; `truth`: the actuator's parameters over it (set as
        tunables before it). Returns (v, M, Ms_est, a_est)."""
        self.comp.set(u_d=u_d, M_meas=self.measurement())
        self.comp.step(H)
        v, ms, a = self.comp.values("v", "Ms_est", "a_est")
        if truth is not None:
            self.act.set_params(**truth)
        self.act.set(H=v)
        self.act.step(H)
        self.m = self.act.get("M")
        return v, self.m, ms, a

    def run(self, u, truth=None):
        """Steps with u_d = u[k]; truth(t) the actuator's parameters at t.
        Arrays of v, M, Ms_est, a_est after each step."""
        out = np.empty((len(u), 4))
        for k, x in enumerate(u):
            out[k] = self.step(x, None if truth is None else truth(k * H))
        return out.T


def demand(periods, wave="triangle"):
    """The 1 Hz triangle or sine of 0.85 Ms at the ends of the steps."""
    t = np.arange(1, periods * PER_PERIOD + 1) * H
    if wave == "triangle":
        return triangle(t, AMPLITUDE)
    return AMPLITUDE * np.sin(2 * np.pi * t)


def drift(t):
    """The drifting actuator's parameters at t: Ms -5 %, a +5 % linearly
    over 60 s, then held."""
    x = min(t / 60.0, 1.0)
    return dict(Ms=MS * (1 - 0.05 * x), a=R.PAPER["a"] * (1 + 0.05 * x))


@pytest.fixture(params=["triangle", "sine"])
def wave(request):
    return request.param


def per_period(x):
    return np.asarray(x).reshape(-1, PER_PERIOD)


def tracking(M, u):
    """The largest |M - u_d| of each period, % of the amplitude."""
    return per_period(np.abs(M - u)).max(axis=1) / AMPLITUDE * 100


def within_from(errors, bound):
    """The first period from which every error stays within bound (None if
    the last does not)."""
    bad = np.nonzero(np.asarray(errors) > bound)[0]
    if len(bad) == 0:
        return 0
    return None if bad[-1] + 1 == len(errors) else int(bad[-1] + 1)


def pair(any_slave, comp_params=None, act_params=None):
    """(compensator adapting, actuator). The compensator is made last: through
    FMI 2.0, FMPy's logger proxy hands every message to the logger of the
    instance made last, so that the compensator's log is the one that
    receives them."""
    act = any_slave(params=dict(act_params or {}))
    comp = any_slave(params=dict(adapt=True, **(comp_params or {})))
    return comp, act


# --------------------------------------------------------------------------
# the sensitivities: the estimator's information against finite differences
# of the reference


@functools.lru_cache(maxsize=None)
def reference_sensitivities(v_path: tuple) -> np.ndarray:
    """dM/dp of the reference model along the field path v_path (from the
    demagnetized state), after each sample, for Ms, a, alpha, k, c: central
    differences at p +- 1e-4 p."""
    v = np.array(v_path)
    S = np.empty((len(v), len(NAMES)))
    for i, p in enumerate(NAMES):
        dp = 1e-4 * abs(R.PAPER[p])
        plus, minus = dict(R.PAPER), dict(R.PAPER)
        plus[p] += dp
        minus[p] -= dp
        S[:, i] = (R.forward(v, plus, "ising") - R.forward(v, minus, "ising")) / (2 * dp)
    return S


def predicted_deviations(S, h, noise, paired=0):
    """The standard deviations of the estimates of all five parameters after
    each step, by the estimator's recursion (docs/adaptive.md, "The
    estimator") in information form: the unknowns theta (ln(p/p0) for Ms, a,
    k; (p - p0)/|p0| for alpha, c), their rates, the offset; per measurement
    the forgetting towards the prior, the drift's transition, the
    measurement's information psi psi^T / r with psi = (S dp/dtheta / Ms0, 0,
    1). The step from t_j measures the point the step before reached (S of
    the sample before: `paired` = 0; another pairing for the control)."""
    n = len(NAMES)
    N = 2 * n + 1
    J0 = np.diag([PRIOR**-2] * n + [(DRIFT_RATE * TIME_CONSTANT) ** -2] * n + [OFFSET_PRIOR**-2])
    jacobian = np.abs(NOMINAL)  # dp/dtheta at the nominal values
    F = np.eye(N)
    F[:n, n:2 * n] = np.eye(n) * h / TIME_CONSTANT
    Fi = np.linalg.inv(F)
    forget = np.exp(-h / TIME_CONSTANT)
    r = (noise / MS) ** 2
    J = J0.copy()
    out = np.empty((len(S), n))
    out[0] = PRIOR * jacobian  # the first step measures nothing
    for j in range(1, len(S)):
        J = forget * J + (1 - forget) * J0
        J = Fi.T @ J @ Fi
        psi = np.zeros(N)
        psi[:n] = S[j - 1 + paired] * jacobian / MS
        psi[-1] = 1.0
        J = J + np.outer(psi, psi) / r
        out[j] = np.sqrt(np.diag(np.linalg.inv(J))[:n]) * jacobian
    return out


def test_the_estimators_information_follows_the_reference_sensitivities(any_slave, record_err):
    """All five parameters estimated on an exact actuator without noise: the
    estimates stay at the nominal values, so the information, and the
    standard deviations, are functions of the sensitivities along the path
    alone. Those of the FMU against those the reference's finite differences
    give, to 1e-6 (measured: 4e-8); pairing each measurement with the point
    of its own step instead of the one before would be off by up to 16 %."""
    comp, act = pair(any_slave, {f"estimate_{p}": True for p in NAMES})
    u = legs(0.0, 5e5, -3e5, 2e5, n=20)
    cosim = Cosim(comp, act, noise=0.0)
    v = np.empty(len(u))
    sd = np.empty((len(u), len(NAMES)))
    for k, x in enumerate(u):
        v[k] = cosim.step(x)[0]
        est = comp.values(*[f"{p}_est" for p in NAMES])
        assert np.array_equal(est, NOMINAL), f"step {k}: the estimates moved: {est}"
        sd[k] = comp.values(*[f"{p}_est_sd" for p in NAMES])
    S = reference_sensitivities(tuple(v))
    assert np.all(np.abs(S).max(axis=0) > 0)
    predicted = predicted_deviations(S, H, float(comp.get("adapt_noise")))
    err = np.abs(sd / predicted - 1).max(axis=0)
    record_err("sd_relative_deviation", err.max())
    assert np.all(err < 1e-6), dict(zip(NAMES, err))
    # The control: the other pairing is far outside that tolerance.
    control = predicted_deviations(S[:-1], H, float(comp.get("adapt_noise")), paired=1)
    record_err("sd_relative_deviation_other_pairing", np.abs(sd[:-1] / control - 1).max())
    assert np.abs(sd[:-1] / control - 1).max() > 1e-2


# --------------------------------------------------------------------------
# scenarios against the known truth (the goals of docs/adaptive.md); every
# scenario on the triangle and the sine, through FMI 2.0 and 3.0


def test_a_wrong_start_converges_to_the_actuators_parameters(any_slave, wave, record_err):
    """The actuator's Ms 5 % above, a 8 % below and k 20 % above the nominal
    values, the compensator estimating Ms, a and k: Ms_est and a_est within
    0.5 % of the actuator's within 10 periods (and from then on), and the
    tracking error then within 0.3 %, where without adaptation it is several
    %."""
    u = demand(10, wave)
    comp, act = pair(any_slave, dict(estimate_k=True), act_params=WRONG)
    v, M, ms, a = Cosim(comp, act).run(u)
    err_ms = per_period(np.abs(ms / WRONG["Ms"] - 1)).max(axis=1) * 100
    err_a = per_period(np.abs(a / WRONG["a"] - 1)).max(axis=1) * 100
    start = within_from(np.maximum(err_ms, err_a), 0.5)
    assert start is not None and start < 10, (err_ms, err_a)
    e = tracking(M, u)
    plain, act0 = any_slave(), any_slave(params=WRONG)
    without = tracking(Cosim(plain, act0).run(u)[1], u)
    record_err("within_from_period", start)
    record_err("tracking_then_pct", e[start:].max())
    record_err("tracking_without_pct", without[start:].max())
    assert without[-1] > 5.0, without
    assert e[start:].max() <= 0.3, e
    comp.log.assert_clean()


def test_a_drifting_actuator_is_followed(any_slave, wave, record_err):
    """Ms falls by 5 % and a rises by 5 % linearly over 60 periods, changed
    between steps as tunables of the actuator: the tracking error from period
    5 on stays within 0.5 %, while without adaptation it grows to several %;
    the estimates follow the truth."""
    periods = 60
    u = demand(periods, wave)
    comp, act = pair(any_slave)
    v, M, ms, a = Cosim(comp, act, seed=2).run(u, drift)
    e = tracking(M, u)
    plain, act0 = any_slave(), any_slave()
    without = tracking(Cosim(plain, act0, seed=2).run(u, drift)[1], u)
    record_err("tracking_from_5_pct", e[5:].max())
    record_err("tracking_without_from_5_pct", without[5:].max())
    assert e[5:].max() <= 0.5, e
    assert without[-1] > 5.0, without
    end = drift((len(u) - 1) * H)
    assert abs(ms[-1] / end["Ms"] - 1) < 5e-3 and abs(a[-1] / end["a"] - 1) < 5e-3
    comp.log.assert_clean()


def test_an_exact_actuator_is_not_harmed(any_slave, wave, record_err):
    """The actuator has the nominal parameters, the measurements their noise:
    over 100 periods the estimates stay within 0.2 % of the nominal values,
    and no period's tracking error is more than 0.05 % (of the amplitude)
    above that without adaptation."""
    u = demand(100, wave)
    comp, act = pair(any_slave)
    _, M, ms, a = Cosim(comp, act, seed=3).run(u)
    plain, act0 = any_slave(), any_slave()
    without = tracking(Cosim(plain, act0, seed=3).run(u)[1], u)
    excess = (tracking(M, u) - without).max()
    distance = max(np.abs(ms / MS - 1).max(), np.abs(a / R.PAPER["a"] - 1).max()) * 100
    record_err("excess_pct", excess)
    record_err("estimates_from_nominal_pct", distance)
    assert distance <= 0.2
    assert excess <= 0.05
    comp.log.assert_clean()


def test_without_excitation_the_estimates_stay_and_v_does_not_jump(any_slave, record_err):
    """The wrong actuator, the triangle for 5.125 periods (the estimates on
    their way), then u_d held for 100 periods' time, then the triangle again:
    the estimates do not change while it is held (after the first held step,
    which measures the last move), and when the demand moves again the steps
    of v are those of before the hold (no jump: v continues from where it
    was)."""
    comp, act = pair(any_slave, act_params=WRONG)
    cosim = Cosim(comp, act, seed=4)
    u = demand(7, "triangle")
    first = 5125
    before = cosim.run(u[:first])
    held = cosim.run(np.full(100 * PER_PERIOD, u[first - 1]))
    assert held[2][0] != MS, "the estimates had not moved before the hold"
    moved = max(np.abs(held[2] - held[2][0]).max(), np.abs(held[3] - held[3][0]).max())
    record_err("estimates_moved_while_held", moved)
    assert moved == 0.0
    after = cosim.run(u[first:])
    dv_before = np.abs(np.diff(before[0][-21:])).max()
    dv_after = np.abs(np.diff(np.r_[held[0][-1], after[0][:20]])).max()
    record_err("dv_before", dv_before)
    record_err("dv_after", dv_after)
    assert dv_after <= 1.5 * dv_before, (dv_after, dv_before)
    comp.log.assert_clean()


def test_adaptation_off_is_bit_identical_to_an_instance_without_the_new_variables(any_slave):
    """adapt = false (the default): M_meas is not read, and the settings of
    the estimator change nothing, bit for bit, against an instance whose new
    variables are never touched."""
    u = demand(2)
    touched = any_slave(params=dict(adapt_time_constant=3.0, adapt_noise=100.0, estimate_k=True))
    plain = any_slave()
    rng = np.random.default_rng(5)
    for x in u:
        touched.set(u_d=x, H=0.4 * x, M_meas=1e8 * rng.standard_normal())
        plain.set(u_d=x, H=0.4 * x)
        assert touched.step(H) == plain.step(H)
    assert touched.values("Ms_est", "a_est", "Ms_est_sd") == [MS, R.PAPER["a"], 0.0]


def test_a_refused_measurement_is_an_error_and_the_instance_continues(any_slave):
    """A NaN measurement is refused when it is set, one beyond 1.5 Ms_est by
    the step: an error with the physics' message and nothing committed; the
    state saved before brings the instance back, and with a good value it
    continues bit for bit as one that never saw the bad ones."""
    u = demand(1)
    b_comp, b_act = pair(any_slave, act_params=WRONG)
    a_comp, a_act = pair(any_slave, act_params=WRONG)
    a, b = Cosim(a_comp, a_act, seed=6), Cosim(b_comp, b_act, seed=6)
    a.run(u[:500])
    b.run(u[:500])
    saved = a_comp.get_state()
    with pytest.raises(FMICallException) as refused:
        a_comp.set(M_meas=float("nan"))
    assert refused.value.status == 3
    assert "input M_meas = NaN: inputs must be finite" in a_comp.log.format()
    a_comp.set_state(saved)
    a_comp.set(u_d=u[500], M_meas=1e9)
    with pytest.raises(FMICallException) as refused:
        a_comp.step(H)
    assert refused.value.status == 3
    assert "M_meas = 1e9 A/m lies beyond 1.5*Ms_est" in a_comp.log.format()
    assert "the measurement is refused" in a_comp.log.format()
    a_comp.set_state(saved)
    for x in u[500:]:
        assert a.step(x) == b.step(x)


def test_a_restored_state_continues_bit_for_bit_while_adapting(any_slave):
    u = demand(2)
    comp, act = pair(any_slave, act_params=WRONG)
    cosim = Cosim(comp, act, seed=7)
    cosim.run(u[:700])
    assert comp.get("Ms_est") != MS
    states = comp.get_state(), act.get_state()
    blobs = comp.serialize(states[0]), act.serialize(states[1])
    m, rng = cosim.m, cosim.rng.bit_generator.state
    first = cosim.run(u[700:])
    for restore in ("in place", "deserialized"):
        if restore == "in place":
            comp.set_state(states[0])
            act.set_state(states[1])
        else:
            comp.set_state(comp.deserialize(blobs[0]))
            act.set_state(act.deserialize(blobs[1]))
        comp.t = act.t = 700 * H
        cosim.m = m
        cosim.rng.bit_generator.state = rng
        again = cosim.run(u[700:])
        assert np.array_equal(again, first), restore


def test_fmi2_and_fmi3_adapt_bit_for_bit(slave, slave3):
    u = demand(2)
    runs = []
    for make in (slave, slave3):
        comp, act = pair(make, act_params=WRONG)
        cosim = Cosim(comp, act, seed=8)
        runs.append(cosim.run(u))
        runs[-1] = np.vstack([runs[-1], comp.values("Ms_est_sd", "a_est_sd")[0] * np.ones(len(u))])
    assert np.array_equal(runs[0], runs[1])
