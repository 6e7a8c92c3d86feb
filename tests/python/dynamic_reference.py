"""Slow, clear reference of the flux-driven and dynamic model of docs/model.md.

Written from the equations, on the uncondensed static model of reference.py
(Mirr by eq. 3, M solved implicitly at every point); nothing here uses the
FMU's integrators:

* Flux-driven static operator: the field H at which H + M(H) reaches B/mu0,
  found by bracketing and brentq on the forward model run monotonically from
  its committed state (H + M is increasing in H on every branch).
* Dynamic field: H = H_hyst(B) + H_lin + k_x |dB/dt|^(1/2) sign(dB/dt), with the
  linear field H_lin = k_e dB/dt, k_e = sigma d^2 / 12 (laminations) or sigma d^2 / 8
  (a rod of radius d); with a relaxation time tau, H_lin solves
  tau dH_lin/dt + H_lin = k_e dB/dt + k_2 d2B/dt2 (G(s) = (k_e s + k_2 s^2)/(1 + tau s)).
* Field-driven dynamic actuator: the ODE in time of (H_hyst, Mirr),
  dH_hyst/dt = R^-1(H_a - H_hyst) / (mu0 (1 + dM/dH)),
  dMirr/dt = dMirr/dH * dH_hyst/dt, by classic RK4 in fine fixed steps, with
  R^-1 from the quadratic in sqrt|dB/dt| and dM/dH from the uncondensed
  relations.
* Inputs between samples move linearly from the last sample to the next
  (the FMU's rule without input derivatives).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

import reference as R

MU0 = 4e-7 * math.pi


def eddy_coefficient(sigma: float, d: float, geometry: str = "lamination") -> float:
    """k_e = sigma d^2 / 12 for laminations of thickness d, sigma d^2 / 8 for a rod of radius d."""
    return sigma * d * d / (12.0 if geometry == "lamination" else 8.0)


def dynamic_field(k_e: float, k_x: float, b_rate: float) -> float:
    """R(dB/dt) = k_e dB/dt + k_x |dB/dt|^(1/2) sign(dB/dt), A/m."""
    return k_e * b_rate + k_x * math.copysign(math.sqrt(abs(b_rate)), b_rate)


def flux_rate(k_e: float, k_x: float, g: float) -> float:
    """R^-1(g): the dB/dt whose dynamic field is g, from k_e s^2 + k_x s = |g|, s = |dB/dt|^(1/2)."""
    if g == 0.0:
        return 0.0
    if k_e == 0.0:
        s = abs(g) / k_x
    else:
        s = (-k_x + math.sqrt(k_x * k_x + 4.0 * k_e * abs(g))) / (2.0 * k_e)
    return math.copysign(s * s, g)


class FluxModel:
    """The flux-driven static operator B -> H on the uncondensed forward model."""

    def __init__(self, params, curve=None):
        self.fwd = R.ForwardModel(params, curve)

    @property
    def H(self) -> float:
        return self.fwd.H

    @property
    def M(self) -> float:
        return self.fwd.M

    def step(self, B: float) -> float:
        """Move to the flux density B (T), commit, return H."""
        b = B / MU0
        f = self.fwd
        b0 = f.H + f.M
        if b == b0:
            return f.H
        delta = 1.0 if b > b0 else -1.0
        phi = lambda H: H + f.peek(H) - b
        # H + M grows at least as H: within |b - b0| of the committed field.
        lo, hi = f.H, f.H + delta * abs(b - b0)
        root = brentq(phi, min(lo, hi), max(lo, hi), xtol=1e-12 * max(1.0, abs(hi)), rtol=1e-14)
        f.step(root)
        return root


def relaxed_linear_field(k_e: float, k_2: float, tau: float, rates, dt: float):
    """H_lin after each step of a piecewise-constant flux rate (a piecewise-linear B):
    tau dH_lin/dt + H_lin = k_e dB/dt + k_2 d2B/dt2, whose d2B/dt2 is a sum of steps'
    jumps of the rate. Between the jumps H_lin relaxes to k_e r; at a jump of the rate by
    dr it jumps by k_2 dr / tau."""
    h_lin, out, prev = 0.0, [], 0.0
    for r in rates:
        h_lin += k_2 * (r - prev) / tau
        h_lin = k_e * r + (h_lin - k_e * r) * math.exp(-dt / tau)
        out.append(h_lin)
        prev = r
    return np.array(out)


def flux_response(B, dt, params, curve=None, k_e=0.0, k_x=0.0, k_2=0.0, tau=0.0):
    """(H_applied, H_hyst, M) after each sample of the flux B (T), moving
    linearly between samples every dt seconds from B = 0."""
    m = FluxModel(params, curve)
    out_hh, out_m = [], []
    rates = np.diff(np.concatenate([[0.0], np.asarray(B, float)])) / dt
    for b in B:
        out_hh.append(m.step(b))
        out_m.append(m.M)
    if tau > 0.0:
        lin = relaxed_linear_field(k_e, k_2, tau, rates, dt)
    else:
        lin = k_e * rates
    exc = np.array([dynamic_field(0.0, k_x, r) for r in rates])
    out_hh = np.array(out_hh)
    return out_hh + lin + exc, out_hh, np.array(out_m)


def _susceptibility(H, Mirr, delta, p, curve):
    """dM/dH from the uncondensed relations at (H, Mirr) moving in delta."""
    M = R.solve_M(H, Mirr, p, curve)
    dman = R.anhysteretic_slope(H + p.alpha * M, p, curve)
    r = R.dmirr_dh(H, Mirr, delta, p, curve)
    return M, (p.c * dman + (1.0 - p.c) * r) / (1.0 - p.c * p.alpha * dman), r


def field_driven(H, dt, params, curve=None, k_e=0.0, k_x=0.0, substeps=200, k_2=0.0, tau=0.0):
    """The field-driven dynamic actuator: (H_hyst, M, B) after each sample of
    the applied field H (A/m), moving linearly between samples every dt
    seconds from H = 0, by RK4 in `substeps` fixed steps per sample. With a
    relaxation the linear field is k_2/tau dB/dt + (k_e - k_2/tau) w,
    tau dw/dt = dB/dt - w (the same G(s)), and the rate follows from
    H_a - H_hyst - (k_e - k_2/tau) w = k_2/tau dB/dt + k_x |dB/dt|^(1/2) sign."""
    p = R.Params.of(params)
    cv = R._curve_of(params, curve)
    y = np.array([0.0, 0.0, 0.0])  # H_hyst, Mirr, w
    instant = k_2 / tau if tau > 0.0 else k_e
    weight = k_e - instant if tau > 0.0 else 0.0

    def rhs(h_a, y):
        g = h_a - y[0] - weight * y[2]
        rate = flux_rate(instant, k_x, g)
        delta = 1.0 if g >= 0.0 else -1.0
        _, F, r = _susceptibility(y[0], y[1], delta, p, cv)
        h_rate = rate / (MU0 * (1.0 + F))
        w_rate = (rate - y[2]) / tau if tau > 0.0 else 0.0
        return np.array([h_rate, r * h_rate, w_rate])

    out = []
    prev = 0.0
    d = dt / substeps
    for h in H:
        slope = (h - prev) / dt
        for i in range(substeps):
            t = i * d
            at = lambda s: prev + slope * s
            k1 = rhs(at(t), y)
            k2 = rhs(at(t + 0.5 * d), y + 0.5 * d * k1)
            k3 = rhs(at(t + 0.5 * d), y + 0.5 * d * k2)
            k4 = rhs(at(t + d), y + d * k3)
            y = y + d / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        M = R.solve_M(y[0], y[1], p, cv)
        out.append((y[0], M, MU0 * (y[0] + M)))
        prev = h
    return np.array(out)


def loop_energy(H, B) -> float:
    """The energy density taken in over a closed loop, sum of 0.5 (H_i + H_{i+1}) (B_{i+1} - B_i), J/m^3."""
    H = np.asarray(H)
    B = np.asarray(B)
    return float(np.sum(0.5 * (H[1:] + H[:-1]) * (B[1:] - B[:-1])))
