"""The flux-driven actuator, the dynamic field, the loss outputs and the temperature
through FMPy, against the independent reference of dynamic_reference.py (on the
uncondensed model of reference.py).

Time semantics (docs/model.md, "Time semantics of the FMU"): without input derivatives
an input moves over a step from where it was at the end of the last step to the value
set, which it reaches at the step's end; the outputs after the step are at that end.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import dynamic_reference as D
import reference as R
from conftest import MS, TOL, VR, Slave

MU0 = 4e-7 * math.pi
#: a laminated rod of the paper's material: conductivity, lamination thickness, excess
SIGMA, D_LAM, K_EXC = 1.6e6, 1e-3, 2.0
K_E = D.eddy_coefficient(SIGMA, D_LAM)
#: the FMU's default material and curve
PAPER = dict(R.PAPER, curve="ising")


def legs(tips, per_leg):
    out = []
    for a, b in zip(tips[:-1], tips[1:]):
        out.extend(a + (b - a) * (i + 1) / per_leg for i in range(per_leg))
    return np.array(out)


def drive(slave, name, values, h):
    """Set `name` to each value and step h; the outputs after each step."""
    rows = []
    for x in values:
        slave.fmu.setReal([VR[name]], [float(x)])
        slave.step(h)
        rows.append(slave.fmu.getReal([VR[n] for n in ("v", "M", "H_of_B", "B_of_H", "p_hyst",
                                                        "p_eddy", "p_exc", "w_cycle")]))
    return np.array(rows)


COLS = dict(v=0, M=1, H_of_B=2, B_of_H=3, p_hyst=4, p_eddy=5, p_exc=6, w_cycle=7)


def test_the_flux_driven_actuator_finds_the_field_of_the_reference(unzipdir, model_description):
    b = legs([0.0, 1.1 * MS, -1.1 * MS, 0.5 * MS, -0.2 * MS, 1.1 * MS], 30)
    B = MU0 * b
    with Slave(unzipdir, model_description, params=dict(drive=2)) as s:
        out = drive(s, "B", B, 1e-3)
        s.log.assert_clean()
    H_ref, _, M_ref = D.flux_response(B, 1e-3, PAPER)
    err_h = np.abs(out[:, COLS["H_of_B"]] - H_ref).max()
    err_m = np.abs(out[:, COLS["M"]] - M_ref).max()
    print(f"flux-driven: |H - H_ref| {err_h / MS:.2e} Ms, |M - M_ref| {err_m / MS:.2e} Ms")
    assert err_h <= TOL and err_m <= TOL
    # Its flux density is the input's.
    assert np.abs(out[:, COLS["B_of_H"]] - B).max() <= 1e-12


def test_the_dynamic_field_of_the_flux_is_the_references(unzipdir, model_description):
    # 1 kHz, 200 samples per period: the eddy and excess fields are a few % of H.
    b = legs([0.0, 0.9 * MS, -0.9 * MS, 0.9 * MS], 50)
    B = MU0 * b
    h = 1e-3 / 200
    params = dict(drive=2, sigma=SIGMA, d=D_LAM, k_exc=K_EXC)
    with Slave(unzipdir, model_description, params=params) as s:
        out = drive(s, "B", B, h)
        s.log.assert_clean()
    H_ref, Hh_ref, _ = D.flux_response(B, h, PAPER, k_e=K_E, k_x=K_EXC)
    err = np.abs(out[:, COLS["H_of_B"]] - H_ref).max()
    dyn = np.abs(H_ref - Hh_ref).max()
    print(f"dynamic flux: |H - H_ref| {err / MS:.2e} Ms, the dynamic field up to {dyn:.0f} A/m")
    assert err <= TOL and dyn > 1e3
    # The loss powers at each step's end: the static field times dB/dt, k_e (dB/dt)^2,
    # k_x |dB/dt|^1.5.
    rate = np.diff(np.concatenate([[0.0], B])) / h
    for name, want in [("p_hyst", Hh_ref * rate), ("p_eddy", K_E * rate ** 2),
                       ("p_exc", K_EXC * np.abs(rate) ** 1.5)]:
        got = out[:, COLS[name]]
        assert np.abs(got - want).max() <= 1e-6 * np.abs(want).max(), name


#: a ferrite-like relaxing dynamic field: k_2 = epsilon d^2/12 with a relaxation time
EPSILON, TAU = 1e-7, 1e-6
K_2 = D.eddy_coefficient(EPSILON, D_LAM)


def test_the_relaxing_dynamic_field_of_the_flux_is_the_references(unzipdir, model_description):
    # 100 kHz, 100 samples per period, B of the paper's material: the relaxation's
    # time constant is a tenth of the period.
    b = legs([0.0, 0.6 * MS, -0.6 * MS, 0.6 * MS, -0.6 * MS], 25)
    B = MU0 * b
    h = 1e-5 / 100
    params = dict(drive=2, sigma=SIGMA, d=D_LAM, k_exc=K_EXC, tau=TAU, epsilon=EPSILON)
    with Slave(unzipdir, model_description, params=params) as s:
        out = drive(s, "B", B, h)
        s.log.assert_clean()
    H_ref, Hh_ref, _ = D.flux_response(B, h, PAPER, k_e=K_E, k_x=K_EXC, k_2=K_2, tau=TAU)
    err = np.abs(out[:, COLS["H_of_B"]] - H_ref).max()
    dyn = np.abs(H_ref - Hh_ref).max()
    print(f"relaxing dynamic flux: |H - H_ref| {err / MS:.2e} Ms, dynamic field up to {dyn:.0f} A/m")
    assert err <= TOL and dyn > 1e4


def test_the_field_driven_actuator_with_a_relaxing_field_follows_the_reference(
        unzipdir, model_description):
    H = legs([0.0, 3e5, -3e5, 3e5], 20)
    h = 1e-3 / 60
    # A relaxation whose instant part (k_2/tau) is most of the eddy field's: the
    # reference's explicit steps stay stable.
    epsilon = 120.0
    params = dict(sigma=SIGMA, d=D_LAM, k_exc=K_EXC, tau=1e-4, epsilon=epsilon)
    k_2 = D.eddy_coefficient(epsilon, D_LAM)
    with Slave(unzipdir, model_description, params=params) as s:
        out = drive(s, "H", H, h)
        s.log.assert_clean()
    ref = D.field_driven(H, h, PAPER, k_e=K_E, k_x=K_EXC, substeps=100, k_2=k_2, tau=1e-4)
    plain = D.field_driven(H, h, PAPER, k_e=K_E, k_x=K_EXC, substeps=100)
    err = np.abs(out[:, COLS["M"]] - ref[:, 1]).max()
    effect = np.abs(plain[:, 1] - ref[:, 1]).max()
    print(f"field-driven, relaxing: |M - M_ref| {err / MS:.2e} Ms; the relaxation moves M by {effect / MS:.2e} Ms")
    assert err <= 1e-5 * MS and effect > 100 * err


def test_in_series_the_relaxing_compensator_makes_the_actuator_follow(unzipdir,
                                                                      model_description):
    n = 200
    u = legs([0.0, 0.85 * MS, -0.85 * MS, 0.85 * MS], n // 2)
    h = 1.0 / (100.0 * 2 * n)
    params = dict(series=True, sigma=SIGMA, d=D_LAM, k_exc=K_EXC, tau=1e-4, epsilon=120.0)
    with Slave(unzipdir, model_description, params=params) as s:
        out = drive(s, "u_d", u, h)
        s.log.assert_clean()
    err = np.abs(out[:, COLS["M"]] - u).max()
    print(f"100 Hz in series, relaxing: max |M - u_d| {err / MS:.2e} Ms")
    assert err <= 1e-5 * MS


def test_a_held_flux_has_no_dynamic_field(unzipdir, model_description):
    # After a ramp the input stays: the field at once the static one, no spike.
    ramp = MU0 * legs([0.0, 0.8 * MS], 40)
    B = np.concatenate([ramp, np.full(20, ramp[-1])])
    params = dict(drive=2, sigma=SIGMA, d=D_LAM, k_exc=K_EXC)
    with Slave(unzipdir, model_description, params=params) as s:
        out = drive(s, "B", B, 1e-4)
    held = out[40:, COLS["H_of_B"]]
    static = D.flux_response(B, 1e-4, PAPER)[0][40:]
    assert np.abs(held - static).max() <= TOL
    assert np.all(out[40:, COLS["p_eddy"]] == 0.0) and np.all(out[40:, COLS["p_exc"]] == 0.0)
    assert out[39, COLS["H_of_B"]] > held[0], "the ramp's dynamic field is gone once it stops"


def test_the_field_driven_dynamic_actuator_follows_the_fine_reference(unzipdir, model_description):
    # 1 kHz, 60 samples per period: H_hyst lags the applied field by several %.
    H = legs([0.0, 3e5, -3e5, 3e5], 20)
    h = 1e-3 / 60
    params = dict(sigma=SIGMA, d=D_LAM, k_exc=K_EXC)
    with Slave(unzipdir, model_description, params=params) as s:
        out = drive(s, "H", H, h)
        s.log.assert_clean()
    ref = D.field_driven(H, h, PAPER, k_e=K_E, k_x=K_EXC, substeps=100)
    err_m = np.abs(out[:, COLS["M"]] - ref[:, 1]).max()
    err_b = np.abs(out[:, COLS["B_of_H"]] - ref[:, 2]).max()
    static = R.forward(H, PAPER)
    lag = np.abs(static - ref[:, 1]).max()
    print(f"field-driven dynamic: |M - M_ref| {err_m / MS:.2e} Ms, dB {err_b:.2e} T; "
          f"the static model off by {lag / MS:.2e} Ms")
    assert err_m <= 1e-5 * MS and lag > 100 * err_m
    assert np.abs(out[:, COLS["H_of_B"]] - H).max() == 0.0


@pytest.mark.parametrize("freq", [1.0, 100.0])
def test_in_series_the_dynamic_compensator_makes_the_actuator_follow(unzipdir, model_description,
                                                                     freq):
    n = 200
    u = legs([0.0, 0.85 * MS, -0.85 * MS, 0.85 * MS], n // 2)
    h = 1.0 / (freq * 2 * n)
    params = dict(series=True, sigma=SIGMA, d=D_LAM, k_exc=K_EXC)
    with Slave(unzipdir, model_description, params=params) as s:
        out = drive(s, "u_d", u, h)
        s.log.assert_clean()
    err = np.abs(out[:, COLS["M"]] - u).max()
    print(f"{freq} Hz in series: max |M - u_d| {err / MS:.2e} Ms")
    assert err <= 1e-6 * MS


def test_no_dynamic_field_and_no_temperature_law_change_nothing(unzipdir, model_description):
    # Today's model bit for bit: the parameters at zero and a temperature that moves.
    u = legs([0.0, 0.6 * MS, -0.6 * MS, 0.3 * MS], 25)
    H = legs([0.0, 2e5, -2e5, 1e5], 25)
    runs = []
    for extra in [{}, dict(sigma=0.0, k_exc=0.0, d=0.01, geometry=2, T_ref=250.0)]:
        with Slave(unzipdir, model_description, params=extra) as s:
            rows = []
            for i, (ui, hi) in enumerate(zip(u, H)):
                s.fmu.setReal([VR["u_d"], VR["H"], VR["T"]], [ui, hi, 280.0 + i])
                rows.append(s.step(1e-3))
            runs.append(np.array(rows))
    assert np.array_equal(runs[0], runs[1])


def test_the_parameters_follow_the_temperature(unzipdir, model_description):
    # Ms falls by 10 % over 50 K: the loop at T is the reference's at 0.9 Ms.
    H = legs([0.0, 3e5, -3e5, 1e5], 25)
    params = dict(Ms_T=-2e-3, T_ref=293.15)
    with Slave(unzipdir, model_description, params=params) as s:
        s.fmu.setReal([VR["T"]], [343.15])
        out = drive(s, "H", H, 1e-3)
    ref = R.forward(H, dict(PAPER, Ms=0.9 * PAPER["Ms"]))
    err = np.abs(out[:, COLS["M"]] - ref).max()
    print(f"at T_ref + 50 K: |M - M_ref(0.9 Ms)| {err / MS:.2e} Ms")
    assert err <= TOL


def test_the_energy_of_a_cycle_is_the_loop_area(unzipdir, model_description):
    # A sine of B at 100 Hz, 200 samples per period, three periods: after the third
    # maximum w_cycle is the area of the loop between the second and the third.
    n = 200
    t = np.arange(1, 3 * n + 1) / n
    B = MU0 * 0.9 * MS * np.sin(2 * np.pi * t)
    h = 1e-2 / n
    params = dict(drive=2, sigma=SIGMA, d=D_LAM, k_exc=K_EXC)
    with Slave(unzipdir, model_description, params=params) as s:
        out = drive(s, "B", B, h)
    H_ref = D.flux_response(B, h, PAPER, k_e=K_E, k_x=K_EXC)[0]
    peaks = [i for i in range(1, len(B) - 1) if B[i] >= B[i - 1] and B[i] > B[i + 1]]
    a, b = peaks[1], peaks[2]
    want = D.loop_energy(H_ref[a:b + 1], B[a:b + 1])
    got = out[b + 1, COLS["w_cycle"]]
    print(f"w_cycle {got:.6g} J/m3, the reference loop {want:.6g}")
    assert want > 0 and abs(got - want) <= 1e-6 * want
    assert out[peaks[0], COLS["w_cycle"]] == 0.0, "no complete cycle before the second maximum"
