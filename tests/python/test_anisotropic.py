"""The anisotropic curve in the FMU (anhysteretic = 3, K_an, psi, t) against
the independent reference: reference.py's energy average over the angle in
the published form (Ramesh, Jiles and Bi 1997), integrated over theta by
Gauss-Legendre, inside its uncondensed model; through both FMI versions."""

from __future__ import annotations

import numpy as np
import pytest

import reference as R
from conftest import MINOR, STEP, TOL, U_MAJOR, assert_close

CASES = {
    # oblique easy axis, mixed with 30 % Langevin
    "oblique mixed": dict(K_an=2000.0, psi=0.3, t=0.7),
    # easy axis across the field, pure anisotropic
    "hard axis": dict(K_an=400.0, psi=np.pi / 2, t=1.0),
}


@pytest.mark.parametrize("case", CASES)
def test_forward_loops_against_the_reference(any_slave, case, record_err):
    aniso = CASES[case]
    H = MINOR[::3]
    s = any_slave(params=dict(anhysteretic=3, **aniso))
    _, M = s.run(STEP, H=H)
    fm = R.ForwardModel(R.PAPER, R.Anisotropic(**aniso))
    expected = np.array([fm.step(h) for h in H])
    record_err("max_err", assert_close(M, expected, f"M, anisotropic {case}"))
    s.log.assert_clean()


def test_compensated_in_series(any_slave, record_err):
    aniso = CASES["oblique mixed"]
    u = U_MAJOR[::4]
    s = any_slave(params=dict(anhysteretic=3, series=True, **aniso))
    v, M = s.run(STEP, u_d=u)
    im = R.InverseModel(R.PAPER, R.Anisotropic(**aniso))
    v_ref = np.array([im.step(x) for x in u])
    record_err("v", assert_close(v, v_ref, "v, anisotropic compensator"))
    record_err("M", assert_close(M, u, "M == u_d through the anisotropic pair"))


def test_no_anisotropy_is_the_langevin_curve_bit_for_bit(any_slave):
    H = MINOR
    lang = any_slave(params=dict(anhysteretic=2))
    _, M_l = lang.run(STEP, H=H)
    for aniso in (dict(K_an=0.0, psi=0.7, t=1.0), dict(K_an=3000.0, psi=0.2, t=0.0)):
        s = any_slave(params=dict(anhysteretic=3, **aniso))
        _, M_a = s.run(STEP, H=H)
        assert np.array_equal(M_a, M_l), aniso


def test_anisotropy_is_tunable_mid_run(any_slave, record_err):
    H = MINOR[::3]
    n = len(H) // 2
    s = any_slave(params=dict(anhysteretic=3, K_an=1000.0, psi=0.4, t=0.8))
    _, M1 = s.run(STEP, H=H[:n])
    s.set_params(K_an=2500.0, t=0.6)
    _, M2 = s.run(STEP, H=H[n:])
    fm = R.ForwardModel(R.PAPER, R.Anisotropic(1000.0, 0.4, 0.8))
    e1 = np.array([fm.step(h) for h in H[:n]])
    fm.set_params(curve=R.Anisotropic(2500.0, 0.4, 0.6))
    e2 = np.array([fm.step(h) for h in H[n:]])
    record_err("max_err", assert_close(np.r_[M1, M2], np.r_[e1, e2], "M, K_an and t changed"))
