"""Slow, clear reference implementation of the model in docs/model.md.

This module is the yardstick the tests hold the Rust FMU against. It is
independent of the Rust code in the ways that matter:

* Forward model: it integrates the UNCONDENSED Jiles-Atherton equations of the
  paper (eqs. 3-5), not the condensed susceptibility F (eq. 7) that the FMU
  integrates. The state is the irreversible magnetization Mirr; at every point
  M is solved from the implicit relation

      M = c*Man(H + alpha*M) + (1 - c)*Mirr          (scipy brentq)

  and Mirr follows eq. 3 (with k*delta in the denominator, as docs/model.md says)

      dMirr/dH = dtilde*(Man - Mirr) / (k*delta - alpha*(Man - Mirr)),

  dtilde = 1 when delta*(Man - Mirr) > 0, else 0. It is integrated along H with
  scipy's DOP853 (rtol 1e-12, atol 1e-9 A/m), and the dtilde switch is located
  with a solve_ivp event on Man - Mirr = 0 instead of being stepped across.
  Man' (the slope of the anhysteretic curve) is not used at all.
* Pole rule (the project's documented rule, implemented identically): the
  pinning denominator k - alpha*|Man - Mirr| (= k - alphat*|D| in condensed
  form) is replaced by max(k - alpha*|Man - Mirr|, 0.01*k). The place where the
  floor starts or stops acting is also located with an event.
* Inverse model: instead of integrating dH/dM = 1/F like the FMU, it searches
  the field: from the committed (H, Mirr) state the forward model is run
  monotonically towards the field limit and stopped by an event where
  M = u_d; the forward segment to that field is then re-run and, if needed,
  the field is refined by brentq on v. The committed state is the forward
  state at v, so forward(inverse(u)) == u wherever u is reachable.

Everything here is plain Python on scalars: clarity over speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

__all__ = [
    "PAPER",
    "CURVES",
    "POLE_FLOOR",
    "Params",
    "validate",
    "anhysteretic",
    "anhysteretic_slope",
    "langevin",
    "langevin_prime",
    "Anisotropic",
    "ForwardModel",
    "InverseModel",
    "forward",
    "inverse",
]

#: The paper's Terfenol-D parameters (A/m, except alpha and c).
PAPER = dict(Ms=7.65e5, a=1.5e5, alpha=0.032, k=5000.0, c=0.18)

CURVES = ("ising", "langevin")

#: The effective pinning k - alpha*|Man - Mirr| never drops below POLE_FLOOR*k.
POLE_FLOOR = 0.01

RTOL = 1e-12
ATOL = 1e-9  # A/m, on Mirr

_EPS = np.finfo(float).eps
_LANGEVIN_SWITCH = 0.05  # |z| below which the series is used


# --------------------------------------------------------------------------
# parameters


@dataclass(frozen=True)
class Params:
    Ms: float
    a: float
    alpha: float
    k: float
    c: float

    @classmethod
    def of(cls, p) -> "Params":
        """A Params from a Params or a mapping with keys Ms, a, alpha, k, c
        (other keys, such as 'curve', are ignored)."""
        if isinstance(p, Params):
            return p
        return cls(**{f.name: float(p[f.name]) for f in fields(cls)})

    def replace(self, **kw) -> "Params":
        d = {f.name: getattr(self, f.name) for f in fields(self)}
        d.update({k: float(v) for k, v in kw.items()})
        return Params(**d)

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


MU0 = 4e-7 * math.pi


@dataclass(frozen=True)
class Anisotropic:
    """The anisotropic curve of Ramesh, Jiles and Bi (J. Appl. Phys. 81, 1997),
    mixed with the Langevin curve: Man = t*Man_aniso + (1 - t)*Man_Langevin,
    with the anisotropy energy density K_an (J/m^3) at the angle psi (rad)
    between the easy axis and the field. Used as the `curve` argument."""

    K_an: float
    psi: float
    t: float


#: Gauss-Legendre nodes and weights on [0, pi] for the energy average over the
#: angle theta: 400 points, far more than the smooth integrand needs.
_GL_X, _GL_W = np.polynomial.legendre.leggauss(400)
_THETA = 0.5 * math.pi * (_GL_X + 1.0)
_W = 0.5 * math.pi * _GL_W


def anisotropic_average(z: float, K_an: float, psi: float, Ms: float, a: float) -> float:
    """Man_aniso/Ms: the average of cos(theta) with the weight
    exp((E1 + E2)/2) sin(theta), E1,2 = z cos(theta) - K/(mu0 Ms a) sin^2(psi -+ theta),
    as published (the two orientations of the easy axis averaged), integrated
    over theta directly; shifted by its maximum so nothing overflows."""
    kk = K_an / (MU0 * Ms * a)
    e = z * np.cos(_THETA) - 0.5 * kk * (np.sin(psi - _THETA) ** 2 + np.sin(psi + _THETA) ** 2)
    w = np.exp(e - e.max()) * np.sin(_THETA) * _W
    return float(np.dot(w, np.cos(_THETA)) / w.sum())


def _curve_of(params, curve):
    if curve is None and not isinstance(params, Params):
        curve = params.get("curve")
    if isinstance(curve, Anisotropic):
        return curve
    if curve not in CURVES:
        raise ValueError(f"curve must be one of {CURVES} or an Anisotropic, got {curve!r}")
    return curve


def validate(params, curve) -> None:
    """Raise ValueError naming the parameter when the ranges of docs/model.md are violated."""
    p = Params.of(params)
    curve = _curve_of(params, curve)
    for name in ("Ms", "a", "alpha", "k", "c"):
        if not math.isfinite(getattr(p, name)):
            raise ValueError(f"{name} must be finite")
    if not p.Ms > 0:
        raise ValueError("Ms must be > 0")
    if not p.a > 0:
        raise ValueError("a must be > 0")
    if not p.k > 0:
        raise ValueError("k must be > 0")
    if not 0 <= p.c < 1:
        raise ValueError("c must satisfy 0 <= c < 1")
    if curve == "ising" and not p.alpha * p.Ms / p.a < 1:
        raise ValueError("alpha must satisfy alpha*Ms/a < 1 (Ising)")
    if curve == "langevin" and not p.alpha * p.Ms / (3 * p.a) < 1:
        raise ValueError("alpha must satisfy alpha*Ms/(3a) < 1 (Langevin)")
    if isinstance(curve, Anisotropic):
        # the slope at zero field bounds the curve's slope (a difference quotient)
        h = 1e-4
        s0 = anhysteretic(h * p.a, p, curve) / (h * p.Ms)
        if not p.alpha * p.Ms * s0 / p.a < 1:
            raise ValueError("alpha must satisfy alpha*Ms*Man'(0)/a < 1 (anisotropic)")


# --------------------------------------------------------------------------
# anhysteretic curves


def langevin(z: float) -> float:
    """L(z) = coth(z) - 1/z; series near 0 (relative error < ~3e-13 everywhere)."""
    if abs(z) < _LANGEVIN_SWITCH:
        z2 = z * z
        return z * (1 / 3 - z2 * (1 / 45 - z2 * (2 / 945 - z2 * (1 / 4725 - z2 * (2 / 93555)))))
    return 1.0 / math.tanh(z) - 1.0 / z


def langevin_prime(z: float) -> float:
    """L'(z) = 1/z^2 - 1/sinh(z)^2; series near 0, no overflow for large |z|."""
    az = abs(z)
    if az < _LANGEVIN_SWITCH:
        z2 = z * z
        return 1 / 3 - z2 * (1 / 15 - z2 * (2 / 189 - z2 * (1 / 675 - z2 * (2 / 10395))))
    if az > 350.0:
        return 1.0 / (z * z)  # 1/sinh^2 < 1e-300
    return 1.0 / (z * z) - 1.0 / math.sinh(z) ** 2


def anhysteretic(He: float, p: Params, curve) -> float:
    """Man(He) in A/m."""
    z = He / p.a
    if curve == "ising":
        return p.Ms * math.tanh(z)
    if isinstance(curve, Anisotropic):
        f = anisotropic_average(z, curve.K_an, curve.psi, p.Ms, p.a)
        return p.Ms * (curve.t * f + (1.0 - curve.t) * langevin(z))
    return p.Ms * langevin(z)


def anhysteretic_slope(He: float, p: Params, curve: str) -> float:
    """dMan/dHe (dimensionless). Not used by the model itself; for tests."""
    z = He / p.a
    if curve == "ising":
        t = math.tanh(z)
        return p.Ms / p.a * (1.0 - t * t)
    return p.Ms / p.a * langevin_prime(z)


# --------------------------------------------------------------------------
# the uncondensed model at one point


def solve_M(H: float, Mirr: float, p: Params, curve: str) -> float:
    """The M that satisfies M = c*Man(H + alpha*M) + (1-c)*Mirr.

    g(M) = M - c*Man(H + alpha*M) - (1-c)*Mirr is strictly increasing
    (g' = 1 - c*alpha*Man' > 0 for valid parameters) and changes sign on
    [(1-c)*Mirr - c*Ms, (1-c)*Mirr + c*Ms] because |Man| <= Ms.
    """
    if p.c == 0.0:
        return Mirr
    base = (1.0 - p.c) * Mirr
    span = p.c * p.Ms

    def g(M):
        return M - p.c * anhysteretic(H + p.alpha * M, p, curve) - base

    return brentq(g, base - span, base + span, xtol=1e-13, rtol=4 * _EPS, maxiter=200)


def mirr_from_M(H: float, M: float, p: Params, curve: str) -> float:
    """Mirr consistent with (H, M): Mirr = (M - c*Man(H + alpha*M))/(1-c)."""
    return (M - p.c * anhysteretic(H + p.alpha * M, p, curve)) / (1.0 - p.c)


def _pinning(d: float, p: Params) -> float:
    """Effective pinning with the pole rule: max(k - alpha*|d|, 0.01*k)."""
    return max(p.k - p.alpha * abs(d), POLE_FLOOR * p.k)


def dmirr_dh(H: float, Mirr: float, delta: float, p: Params, curve: str) -> float:
    """Eq. 3 with the dtilde switch and the pole rule, at one point."""
    M = solve_M(H, Mirr, p, curve)
    d = anhysteretic(H + p.alpha * M, p, curve) - Mirr
    if delta * d <= 0.0:
        return 0.0
    # d/(k*delta - alpha*d) = delta*d/(k - alpha*|d|) when delta*d > 0
    return delta * d / _pinning(d, p)


# --------------------------------------------------------------------------
# forward model


class ForwardModel:
    """The forward model N: H -> M, sample by sample.

    State: (H, M, Mirr). Starts demagnetized (H = 0, M = 0, Mirr = 0) unless
    H0/M0 are given; Mirr is then derived from them.
    """

    def __init__(self, params, curve=None, H0: float = 0.0, M0: float = 0.0):
        self.p = Params.of(params)
        self.curve = _curve_of(params, curve)
        validate(self.p, self.curve)
        self.H = float(H0)
        self.M = float(M0)
        self.Mirr = mirr_from_M(self.H, self.M, self.p, self.curve)
        #: number of committed integration phases in which the pole floor acted
        #: (entered it, or started inside it)
        self.pole_hits = 0

    # ---- public API

    def step(self, H_new: float) -> float:
        """Move monotonically from the committed H to H_new, commit, return M."""
        return self._commit(self._advance(self.H, self.Mirr, float(H_new)))

    def peek(self, H_new: float) -> float:
        """M at H_new reached from the committed state, without committing."""
        return self._advance(self.H, self.Mirr, float(H_new))[2]

    def _commit(self, result) -> float:
        H, Mirr, M, hits = result[:4]
        self.H, self.Mirr, self.M = H, Mirr, M
        self.pole_hits += hits
        return M

    def set_params(self, params=None, curve=None, **kw) -> None:
        """Change parameters (a Params/dict, and/or keywords such as k=...)
        keeping H and M; Mirr is recomputed from M."""
        p = self.p if params is None else Params.of(params)
        if params is not None and curve is None and not isinstance(params, Params):
            curve = params.get("curve")
        p = p.replace(**kw)
        curve = self.curve if curve is None else curve
        validate(p, curve)
        self.p, self.curve = p, curve
        self.Mirr = mirr_from_M(self.H, self.M, p, curve)

    def state(self) -> dict:
        return dict(H=self.H, M=self.M, Mirr=self.Mirr)

    def dM_dH(self, delta: float) -> float:
        """dM/dH at the committed state for direction delta (+1/-1), from the
        uncondensed relations: differentiate M = c*Man(H + alpha*M) + (1-c)*Mirr."""
        p, cv = self.p, self.curve
        dman = anhysteretic_slope(self.H + p.alpha * self.M, p, cv)
        r = dmirr_dh(self.H, self.Mirr, delta, p, cv)
        return (p.c * dman + (1.0 - p.c) * r) / (1.0 - p.c * p.alpha * dman)

    # ---- integration

    def _advance(self, H_a, Mirr_a, H_b, target=None):
        """Integrate from (H_a, Mirr_a) monotonically to H_b.

        Returns (H_end, Mirr_end, M_end, pole_hits); H_end == H_b unless
        `target` is given and M reaches it first, in which case H_end is the
        field where M == target (and the result has a fifth item True).
        """
        p, cv = self.p, self.curve
        if H_b == H_a:
            M = solve_M(H_a, Mirr_a, p, cv)
            return (H_a, Mirr_a, M, 0) if target is None else (H_a, Mirr_a, M, 0, False)
        delta = 1.0 if H_b > H_a else -1.0

        def M_of(H, Mirr):
            return solve_M(H, Mirr, p, cv)

        def gap(H, Mirr):  # Man - Mirr
            return anhysteretic(H + p.alpha * M_of(H, Mirr), p, cv) - Mirr

        def target_event(H, y):
            return M_of(H, y[0]) - target

        target_event.terminal = True

        H, Mirr = H_a, Mirr_a
        hits = 0

        # Phase 0 (dtilde = 0): Mirr is constant, M moves reversibly. It lasts
        # until Man - Mirr changes sign, which the event locates. delta*gap
        # grows monotonically along the path, so there is at most one switch.
        if delta * gap(H, Mirr) < 0.0:

            def switch(H, y):
                return gap(H, y[0])

            switch.terminal = True
            switch.direction = delta
            events = [switch] if target is None else [switch, target_event]
            sol = solve_ivp(
                lambda H, y: [0.0],
                (H, H_b),
                [Mirr],
                method="DOP853",
                rtol=RTOL,
                atol=ATOL,
                first_step=abs(H_b - H),
                events=events,
            )
            if target is not None and sol.t_events[1].size:
                He = float(sol.t_events[1][0])
                return He, Mirr, M_of(He, Mirr), 0, True
            if not sol.t_events[0].size:
                M = M_of(H_b, Mirr)
                return (H_b, Mirr, M, 0) if target is None else (H_b, Mirr, M, 0, False)
            H = float(sol.t_events[0][0])

        # Phase 1 (dtilde = 1) until H_b. The pole floor is a kink in the
        # right-hand side: its start and end are located by an event too.
        def rhs(H, y):
            return [dmirr_dh(H, y[0], delta, p, cv)]

        def floor_event(H, y):
            d = gap(H, y[0])
            return (p.k - p.alpha * abs(d)) - POLE_FLOOR * p.k

        floor_event.terminal = True
        floor_on = floor_event(H, [Mirr]) < 0.0
        hits += floor_on
        while H != H_b:
            # crossing into the floor: + to -; out of it: - to +
            floor_event.direction = 1.0 if floor_on else -1.0
            events = [floor_event] if target is None else [floor_event, target_event]
            sol = solve_ivp(rhs, (H, H_b), [Mirr], method="DOP853", rtol=RTOL, atol=ATOL, events=events)
            if not sol.success:
                raise RuntimeError(f"integration failed: {sol.message}")
            if target is not None and sol.t_events[1].size:
                He = float(sol.t_events[1][0])
                Mirr_e = float(sol.y_events[1][0][0])
                return He, Mirr_e, M_of(He, Mirr_e), hits, True
            if sol.t_events[0].size and sol.t_events[0][0] != H_b:
                H = float(sol.t_events[0][0])
                Mirr = float(sol.y_events[0][0][0])
                floor_on = not floor_on
                hits += floor_on
                continue
            H, Mirr = H_b, float(sol.y[0, -1])
        M = M_of(H_b, Mirr)
        return (H_b, Mirr, M, hits) if target is None else (H_b, Mirr, M, hits, False)


def forward(H_samples, params, curve=None, H0: float = 0.0, M0: float = 0.0) -> np.ndarray:
    """M at each sample of H. The state is carried from sample to sample; the
    path goes from H0 to H_samples[0] first. Demagnetized start by default."""
    fm = ForwardModel(params, curve, H0=H0, M0=M0)
    return np.array([fm.step(h) for h in np.asarray(H_samples, dtype=float)])


# --------------------------------------------------------------------------
# inverse model (compensator)


class InverseModel:
    """The compensator N^-1: u_d -> v, sample by sample.

    It holds a ForwardModel (the committed (v, M, Mirr) state). For each
    desired u_d it finds the field v that the forward model, run monotonically
    from the committed state, needs to reach M = u_d; if not even |v| = v_max
    reaches it, v = +-v_max and the state is the one there (`saturated`).
    """

    def __init__(self, params, curve=None, v_max: float = 1e6, v0: float = 0.0, M0: float = 0.0):
        self.fm = ForwardModel(params, curve, H0=v0, M0=M0)
        self.v_max = float(v_max)
        self.saturated = False

    @property
    def v(self) -> float:
        return self.fm.H

    @property
    def M(self) -> float:
        return self.fm.M

    def set_params(self, params=None, curve=None, **kw) -> None:
        self.fm.set_params(params, curve, **kw)

    def step(self, u: float) -> float:
        fm = self.fm
        u = float(u)
        Hc, Mc = fm.H, fm.M
        if u == Mc:
            self.saturated = False
            return Hc
        s = 1.0 if u > Mc else -1.0
        H_lim = s * self.v_max
        if s * (H_lim - Hc) <= 0.0:  # already at the limit
            self.saturated = True
            return Hc
        tol = 1e-10 * fm.p.Ms
        # 1) run towards the limit and stop where M == u
        H_e, _, _, _, hit = fm._advance(Hc, fm.Mirr, H_lim, target=u)
        if not hit:
            self.saturated = True
            fm.step(H_lim)
            return H_lim
        self.saturated = False
        # 2) the forward segment to that field, and refinement by brentq on v
        v = H_e
        result = fm._advance(Hc, fm.Mirr, v)
        res = result[2] - u
        if abs(res) > tol:
            def phi(v):
                return fm.peek(v) - u

            # On the interval between Hc and the limit, phi increases with v
            # (F > 0): widen a bracket around the event's estimate until phi
            # changes sign.
            I_lo, I_hi = min(Hc, H_lim), max(Hc, H_lim)
            dv = 1e-6 * max(1.0, abs(v - Hc))
            lo = hi = v
            if res > 0:
                while lo > I_lo and phi(lo) > 0:
                    lo = max(v - dv, I_lo)
                    dv *= 4
            else:
                while hi < I_hi and phi(hi) < 0:
                    hi = min(v + dv, I_hi)
                    dv *= 4
            v = brentq(phi, lo, hi, xtol=1e-9, rtol=4 * _EPS)
            result = fm._advance(Hc, fm.Mirr, v)
        fm._commit(result)
        return v


def inverse(u_samples, params, curve=None, v_max: float = 1e6, v0: float = 0.0, M0: float = 0.0):
    """The compensator over a sequence of desired magnetizations.

    Returns (v, M): the field at each sample and the forward model's M there
    (equal to u where reachable, the saturated M otherwise)."""
    im = InverseModel(params, curve, v_max=v_max, v0=v0, M0=M0)
    v, M = [], []
    for u in np.asarray(u_samples, dtype=float):
        v.append(im.step(u))
        M.append(im.M)
    return np.array(v), np.array(M)
