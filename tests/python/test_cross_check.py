"""The reference results the FMUs ship (documentation/reference-results/, in
the fmi-cross-check layout, generated from the independent reference by
make_cross_check.py), replayed from the FMU's own copy through FMPy for both
FMUs.

Each run is replayed the way fmpy's cross-check runner runs a CS FMU
(fmpy.cross_check.__main__.simulate: simulate_fmu with the StepSize and
StopTime of the _ref.opt file and the _in.csv input), with the run's start
values, and judged with fmpy.cross_check.validate_result (its band: 21
samples horizontally, 10 % of the signal range vertically, at most 10 %
outliers). That band is loose, so the result is also compared sample by
sample within make_cross_check.TOLERANCE (1e-6*Ms), the agreement the
documentation promises.
"""

from __future__ import annotations

import csv
import io
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.cross_check import validate_result

import make_cross_check
from conftest import assert_close

DIR = Path(__file__).resolve().parent / "cross_check"
NAME = make_cross_check.NAME
RUNS = sorted(make_cross_check.RUNS)
SHIPPED = "documentation/reference-results"


@pytest.fixture(params=["2.0", "3.0"])
def any_fmu(request):
    return request.getfixturevalue("fmu_path" if request.param == "2.0" else "fmu3_path")


def _csv(text: str) -> np.ndarray:
    rows = list(csv.reader(io.StringIO(text)))
    names = [n.strip('"') for n in rows[0]]
    return np.array([tuple(float(x) for x in r) for r in rows[1:]], dtype=[(n, float) for n in names])


def _shipped(fmu: Path, run: str) -> dict[str, str]:
    with zipfile.ZipFile(fmu) as z:
        prefix = f"{SHIPPED}/{run}/"
        return {n[len(prefix):]: z.read(n).decode() for n in z.namelist() if n.startswith(prefix)}


def _options(text: str) -> dict[str, float]:
    return {k: float(v) for k, v in (line.split(",") for line in text.splitlines() if line.strip())}


def _start_values(files: dict[str, str]) -> dict[str, object]:
    text = files.get(f"{NAME}_start.csv")
    if text is None:
        return {}
    out = {}
    for name, value in list(csv.reader(io.StringIO(text)))[1:]:
        out[name] = {"true": True, "false": False}.get(value, value)
    return out


def test_the_committed_results_are_the_references(tmp_path):
    """Regenerated from reference.py, every file of every run is the same."""
    make_cross_check.write(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == RUNS
    for run in RUNS:
        names = sorted(p.name for p in (DIR / run).iterdir())
        assert sorted(p.name for p in (tmp_path / run).iterdir()) == names, run
        for name in names:
            assert (tmp_path / run / name).read_text() == (DIR / run / name).read_text(), f"{run}/{name}"
        opts = _options((DIR / run / f"{NAME}_ref.opt").read_text())
        assert opts == {"StepSize": make_cross_check.STEP, "StartTime": 0.0,
                        "StopTime": make_cross_check.STOP, "RelTol": make_cross_check.RELTOL}, run


@pytest.mark.parametrize("run", RUNS)
def test_the_fmus_ship_the_runs(any_fmu, run):
    shipped = _shipped(any_fmu, run)
    committed = {p.name: p.read_text() for p in (DIR / run).iterdir()}
    assert shipped == committed, run


@pytest.mark.filterwarnings("ignore:Please import:DeprecationWarning")  # inside fmpy.cross_check
@pytest.mark.parametrize("run", RUNS)
def test_replay_through_fmpy(any_fmu, run, record_err):
    files = _shipped(any_fmu, run)
    opts = _options(files[f"{NAME}_ref.opt"])
    inp = _csv(files[f"{NAME}_in.csv"])
    ref = _csv(files[f"{NAME}_ref.csv"])
    res = simulate_fmu(str(any_fmu), validate=False, step_size=opts["StepSize"], stop_time=opts["StopTime"],
                       input=inp, output=["v", "M"], start_values=_start_values(files))
    problem = validate_result(result=res, reference=ref, t_start=opts["StartTime"], t_stop=opts["StopTime"])
    assert problem is None, problem
    # fmpy communicates on the reference grid ...
    assert np.allclose(res["time"], ref["time"], rtol=0, atol=1e-12)
    # ... and the values agree within the documented tolerance
    tol = make_cross_check.TOLERANCE
    record_err(f"{run}_v", assert_close(res["v"], ref["v"], f"{run}: v", tol=tol))
    record_err(f"{run}_M", assert_close(res["M"], ref["M"], f"{run}: M", tol=tol))
    # a run that changes nothing would prove nothing
    assert max(np.ptp(ref["v"]), np.ptp(ref["M"])) > 1e5, run
