"""The FMU against the committed fmi-cross-check result set (cross_check/,
generated from the reference by make_cross_check.py).

It is run the way fmpy's cross-check runner runs a CS FMU
(fmpy.cross_check.__main__.simulate: simulate_fmu with the StepSize and
StopTime of the _ref.opt file and the _in.csv input) and judged with
fmpy.cross_check.validate_result (its band: 21 samples horizontally, 10 %
of the signal range vertically, at most 10 % outliers). That band is loose,
so the result is also compared sample by sample within 1e-6*Ms.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.cross_check import validate_result
from fmpy.util import read_csv, read_ref_opt_file

import make_cross_check
from conftest import assert_close

DIR = Path(__file__).resolve().parent / "cross_check"
NAME = "JilesAtherton"


def _run(fmu_path):
    opts = read_ref_opt_file(str(DIR / f"{NAME}_ref.opt"))
    inp = read_csv(str(DIR / f"{NAME}_in.csv"))
    ref = read_csv(str(DIR / f"{NAME}_ref.csv"))
    res = simulate_fmu(str(fmu_path), validate=False, step_size=opts["StepSize"], stop_time=opts["StopTime"],
                       input=inp, output=["v", "M"])
    return opts, ref, res


def test_cross_check_files_match_generator():
    """The committed inputs and options are what make_cross_check.py writes."""
    t, u_d, H = make_cross_check.inputs()
    inp = read_csv(str(DIR / f"{NAME}_in.csv"))
    assert np.array_equal(inp["time"], t) and np.array_equal(inp["u_d"], u_d) and np.array_equal(inp["H"], H)
    opts = read_ref_opt_file(str(DIR / f"{NAME}_ref.opt"))
    assert opts == {"StepSize": make_cross_check.STEP, "StartTime": 0.0, "StopTime": make_cross_check.STOP,
                    "RelTol": make_cross_check.RELTOL}


@pytest.mark.filterwarnings("ignore:Please import:DeprecationWarning")  # inside fmpy.cross_check
def test_cross_check_fmpy_validate_result(fmu_path, record_err):
    opts, ref, res = _run(fmu_path)
    problem = validate_result(result=res, reference=ref, t_start=opts["StartTime"], t_stop=opts["StopTime"])
    assert problem is None, problem
    # fmpy communicates on the reference grid (1 ms) ...
    assert np.allclose(res["time"], ref["time"], rtol=0, atol=1e-12)
    # ... and the values agree far inside fmpy's band
    record_err("v", assert_close(res["v"], ref["v"], "v against the cross-check reference"))
    record_err("M", assert_close(res["M"], ref["M"], "M against the cross-check reference"))
