"""Self-checks of reference.py that do not involve the Rust code.

The main check integrates the CONDENSED susceptibility of docs/model.md,

    F = [dtilde*D/(k*delta - alphat*D) + c*Man'] / (1 - c*alpha*Man'),

with its own anhysteretic functions and a different integrator (LSODA), and
compares it with the reference, which integrates the uncondensed pair
(Mirr, implicit M) with DOP853.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import reference as R

MS = R.PAPER["Ms"]


# --------------------------------------------------------------------------
# an independent condensed-form integrator


def _bernoulli(n_max):
    """Bernoulli numbers B_0..B_n_max (B_1 = -1/2) as Fractions."""
    B = [Fraction(0)] * (n_max + 1)
    B[0] = Fraction(1)
    for m in range(1, n_max + 1):
        B[m] = -sum(math.comb(m + 1, j) * B[j] for j in range(m)) / (m + 1)
    return B


# coth z - 1/z = sum_{n>=1} 2^(2n) B_2n z^(2n-1) / (2n)!
_B = _bernoulli(30)
_LCOEF = [float(Fraction(2 ** (2 * n)) * _B[2 * n] / math.factorial(2 * n)) for n in range(1, 16)]


def _lang(z):
    """L(z) and L'(z): 15-term series for |z| < 0.25, closed forms elsewhere."""
    if abs(z) < 0.25:
        L = sum(cf * z ** (2 * n - 1) for n, cf in enumerate(_LCOEF, start=1))
        Lp = sum(cf * (2 * n - 1) * z ** (2 * n - 2) for n, cf in enumerate(_LCOEF, start=1))
        return L, Lp
    L = math.cosh(z) / math.sinh(z) - 1.0 / z if abs(z) < 300 else math.copysign(1.0, z) - 1.0 / z
    Lp = 1.0 / z**2 - (1.0 / math.sinh(z) ** 2 if abs(z) < 300 else 0.0)
    return L, Lp


def _man(He, p, curve):
    z = He / p["a"]
    if curve == "ising":
        t = math.tanh(z)
        return p["Ms"] * t, p["Ms"] / p["a"] * (1.0 - t * t)
    L, Lp = _lang(z)
    return p["Ms"] * L, p["Ms"] / p["a"] * Lp


def _F(H, M, delta, p, curve, dtilde):
    k, alpha, c = p["k"], p["alpha"], p["c"]
    man, dman = _man(H + alpha * M, p, curve)
    D = man - M
    irr = 0.0
    if dtilde and delta * D > 0:
        alphat = alpha / (1.0 - c)
        # D/(k*delta - alphat*D) = delta*D/(k - alphat*|D|), pole floored at 0.01k
        irr = delta * D / max(k - alphat * abs(D), 0.01 * k)
    return (irr + c * dman) / (1.0 - c * alpha * dman)


def condensed_forward(H_samples, p, curve, H0=0.0, M0=0.0):
    """Integrate dM/dH = F along the sampled path (LSODA, events on D = 0)."""
    H, M = H0, M0
    out = []
    for Hb in H_samples:
        Hb = float(Hb)
        if Hb != H:
            delta = 1.0 if Hb > H else -1.0
            D0 = _man(H + p["alpha"] * M, p, curve)[0] - M
            if delta * D0 < 0:  # reversible until D changes sign

                def ev(h, y):
                    return _man(h + p["alpha"] * y[0], p, curve)[0] - y[0]

                ev.terminal = True
                sol = solve_ivp(
                    lambda h, y: [_F(h, y[0], delta, p, curve, False)],
                    (H, Hb), [M], method="LSODA", rtol=1e-12, atol=1e-9, events=ev,
                )
                assert sol.success, sol.message
                if sol.t_events[0].size:
                    H, M = float(sol.t_events[0][0]), float(sol.y_events[0][0][0])
                else:
                    H, M = Hb, float(sol.y[0, -1])
            if H != Hb:
                sol = solve_ivp(
                    lambda h, y: [_F(h, y[0], delta, p, curve, True)],
                    (H, Hb), [M], method="LSODA", rtol=1e-12, atol=1e-9,
                )
                assert sol.success, sol.message
                M = float(sol.y[0, -1])
            H = Hb
        out.append(M)
    return np.array(out)


def _path(*corners, step=2.5e4):
    """Piecewise-linear path through the corners, sampled about every `step`."""
    pts = [float(corners[0])]
    for a, b in zip(corners[:-1], corners[1:]):
        n = max(1, int(math.ceil(abs(b - a) / step)))
        pts.extend(np.linspace(a, b, n + 1)[1:])
    return np.array(pts)


# major loop, then nested minor loops on the ascending and descending branches
MAJOR = (0.0, 3e5, -3e5, 3e5)
MINORS = (3e5, 5e4, 1.6e5, 8e4, 1.2e5, 9e4, -1.5e5, -4e4, -1.1e5, -7e4, 3e5)


# --------------------------------------------------------------------------
# tests


def test_langevin_matches_bernoulli_series():
    for z in np.concatenate([-np.geomspace(1e-9, 60, 300), [0.0], np.geomspace(1e-9, 60, 300)]):
        z = float(z)
        L, Lp = _lang(z)
        assert R.langevin(z) == pytest.approx(L, rel=1e-12, abs=1e-300)
        assert R.langevin_prime(z) == pytest.approx(Lp, rel=1e-12)


@pytest.mark.parametrize("curve", R.CURVES)
def test_agrees_with_condensed_formula(curve):
    H = np.concatenate([_path(*MAJOR), _path(*MINORS, step=2e4)[1:]])
    ref = R.forward(H, R.PAPER, curve)
    cond = condensed_forward(H, R.PAPER, curve)
    assert np.max(np.abs(ref - cond)) < 1e-8 * MS
    # sanity: the virgin curve reaches well into saturation at 3e5 A/m
    assert ref[len(_path(0.0, 3e5)) - 1] > 0.5 * MS


@pytest.mark.parametrize("curve", R.CURVES)
def test_sampling_does_not_matter(curve):
    corners = (0.0, 2.5e5, -1e5, 1.5e5, 2e4)
    coarse = R.forward(np.array(corners[1:]), R.PAPER, curve)
    fine = R.forward(_path(*corners, step=5e3), R.PAPER, curve)
    idx = np.cumsum([int(math.ceil(abs(b - a) / 5e3)) for a, b in zip(corners[:-1], corners[1:])])
    assert np.max(np.abs(fine[idx] - coarse)) < 1e-9 * MS


@pytest.mark.parametrize("curve", R.CURVES)
def test_inverse_round_trip(curve):
    amp = 0.8 * MS
    u = _path(0.0, amp, 0.3 * amp, 0.6 * amp, 0.45 * amp, -amp, -0.2 * amp, -0.5 * amp, amp,
              step=0.1 * amp)
    v, M = R.inverse(u, R.PAPER, curve)
    assert np.max(np.abs(M - u)) < 1e-8 * MS
    assert np.max(np.abs(R.forward(v, R.PAPER, curve) - u)) < 1e-8 * MS
    # the field moves with the magnetization
    assert np.all(np.sign(np.diff(v)) == np.sign(np.diff(u)))


def test_inverse_saturates_at_field_limit():
    v_max = 2e5
    im = R.InverseModel(R.PAPER, "ising", v_max=v_max)
    v = im.step(0.99 * MS)
    assert v == v_max and im.saturated
    assert im.M == pytest.approx(R.forward([v_max], R.PAPER, "ising")[0], abs=1e-9 * MS)
    # and it keeps going: back down to a reachable target
    v = im.step(0.5 * MS)
    assert not im.saturated and v < v_max
    assert im.M == pytest.approx(0.5 * MS, abs=1e-8 * MS)


@pytest.mark.parametrize("curve", R.CURVES)
def test_virgin_slope(curve):
    p = R.Params.of(R.PAPER)
    d0 = R.anhysteretic_slope(0.0, p, curve)
    expected = p.c * d0 / (1.0 - p.c * p.alpha * d0)
    h = 1.0
    m1, m2 = R.forward([h, 2 * h], R.PAPER, curve)
    slope = (4 * m1 - m2) / (2 * h)  # M(h) = s*h + b*h^2 + O(h^3)
    assert slope == pytest.approx(expected, rel=1e-7)
    fm = R.ForwardModel(R.PAPER, curve)
    assert fm.dM_dH(+1.0) == pytest.approx(expected, rel=1e-12)
    assert fm.dM_dH(-1.0) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("curve", R.CURVES)
def test_pole_is_not_reached_from_a_consistent_state(curve):
    # From a consistent state, alpha*|Man - Mirr|/k stays below alpha*max(Man'),
    # which the parameter ranges keep below 1: k = 500 does not hit the pole.
    p = dict(R.PAPER, k=500.0)
    fm = R.ForwardModel(p, curve)
    slope_max = p["Ms"] / p["a"] / (1.0 if curve == "ising" else 3.0)
    worst = 0.0
    for h in _path(*MAJOR, step=2e4):
        fm.step(h)
        d = R.anhysteretic(fm.H + p["alpha"] * fm.M, fm.p, curve) - fm.Mirr
        worst = max(worst, p["alpha"] * abs(d) / p["k"])
    assert fm.pole_hits == 0
    assert worst < p["alpha"] * slope_max


@pytest.mark.parametrize("curve", R.CURVES)
def test_pole_rule(curve):
    # The pole is reached when the state is far from the anhysteretic curve
    # for the pinning at hand: lower k mid-run (ascending through H = 0, where
    # alpha*|Man - Mirr| is ~800 A/m (Ising) / ~270 A/m (Langevin) with k = 5000),
    # and start from a user-set M far off the curve.
    fm = R.ForwardModel(R.PAPER, curve)
    for h in (3e5, -3e5, 0.0):
        fm.step(h)
    p = dict(R.PAPER, k=200.0)
    fm.set_params(k=p["k"])
    assert fm.p.k == p["k"] and fm.H == 0.0
    H0, M0 = fm.H, fm.M
    H = _path(0.0, 3e5, -3e5, 3e5, step=2e4)[1:]
    Ms, slopes = [], []
    for h in H:
        delta = 1.0 if h > fm.H else -1.0
        slopes.append(fm.dM_dH(delta))
        Ms.append(fm.step(h))
    Ms = np.array(Ms)
    assert fm.pole_hits > 0
    assert np.all(np.isfinite(Ms)) and np.all(np.abs(Ms) < p["Ms"])
    assert np.all(np.isfinite(slopes)) and np.all(np.array(slopes) >= 0)
    # right after the change the floor acts: F = [(1-c)|d|/(0.01k) + c*Man']/(1 - c*alpha*Man')
    q = R.Params.of(p)
    d = R.anhysteretic(H0 + q.alpha * M0, q, curve) - R.mirr_from_M(H0, M0, q, curve)
    assert q.alpha * abs(d) > 0.99 * q.k
    dman = R.anhysteretic_slope(H0 + q.alpha * M0, q, curve)
    F = ((1 - q.c) * abs(d) / (R.POLE_FLOOR * q.k) + q.c * dman) / (1 - q.c * q.alpha * dman)
    assert slopes[0] == pytest.approx(F, rel=1e-12)
    # the same rule in the condensed form gives the same path
    cond = condensed_forward(H, p, curve, H0=H0, M0=M0)
    assert np.max(np.abs(Ms - cond)) < 1e-8 * MS

    # user-set initial state off the curve: M0 = 0 at H0 = 2e5
    fm = R.ForwardModel(p, curve, H0=2e5, M0=0.0)
    m = [fm.step(h) for h in (2.5e5, 3e5, -3e5)]
    assert fm.pole_hits > 0
    assert np.all(np.isfinite(m)) and np.all(np.abs(m) < p["Ms"])
    assert m[0] > 0 and m[1] > m[0]


def test_parameter_change_keeps_H_and_M():
    fm = R.ForwardModel(R.PAPER, "ising")
    fm.step(2e5)
    H, M = fm.H, fm.M
    fm.set_params(dict(R.PAPER, c=0.3, alpha=0.02))
    assert (fm.H, fm.M) == (H, M)
    assert R.solve_M(fm.H, fm.Mirr, fm.p, fm.curve) == pytest.approx(M, abs=1e-9)
    fm.set_params(curve="langevin")
    assert (fm.H, fm.M) == (H, M)


@pytest.mark.parametrize(
    "kw, curve, name",
    [
        (dict(Ms=0.0), "ising", "Ms"),
        (dict(a=-1.0), "ising", "a"),
        (dict(k=0.0), "ising", "k"),
        (dict(c=1.0), "ising", "c"),
        (dict(alpha=0.2), "ising", "alpha"),
        (dict(alpha=0.6), "langevin", "alpha"),
        (dict(alpha=float("nan")), "ising", "alpha"),
    ],
)
def test_validation_names_the_parameter(kw, curve, name):
    with pytest.raises(ValueError, match=rf"^{name}\b"):
        R.validate(dict(R.PAPER, **kw), curve)
