"""Static compliance of the FMU: fmpy's validation, fmu-manipulation-toolbox's
checker, and the interface the project specifies."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import VR

VENV_BIN = Path(sys.executable).parent


def test_fmpy_validate(fmu_path):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(fmu_path))
    assert problems == [], "fmpy validate found problems:\n" + "\n".join(problems)


def test_fmpy_validate_cli(fmu_path):
    r = subprocess.run([str(VENV_BIN / "fmpy"), "validate", str(fmu_path)],
                       capture_output=True, text=True, timeout=60)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    assert "No problems found" in out, out


def test_fmutool_check(fmu_path, workdir):
    """fmutool -input X.fmu -check: every line it prints must be INFO, and it
    must state both the conformity and the semantic verdict."""
    r = subprocess.run([str(VENV_BIN / "fmutool"), "-input", str(fmu_path), "-check"],
                       capture_output=True, text=True, timeout=120, cwd=workdir)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    lines = [ln for ln in out.splitlines() if ln.strip()]
    bad = [ln for ln in lines
           if not ln.startswith("INFO ")
           or re.search(r"\b(error|warning|not compliant|fail)", ln, re.I)
           and not re.search(r"No semantic error", ln)]
    assert not bad, "fmutool -check complained:\n" + "\n".join(bad) + "\n--- full output:\n" + out
    assert "seems to be compliant with FMI-2.0" in out, out
    assert "No semantic error" in out, out


# --------------------------------------------------------------------------
# the specified interface


EXPECTED = {
    # name: (vr, causality, variability, type, unit, start)
    "u_d": (1, "input", "continuous", "Real", "A/m", "0"),
    "H": (2, "input", "continuous", "Real", "A/m", "0"),
    "v": (3, "output", "continuous", "Real", "A/m", None),
    "M": (4, "output", "continuous", "Real", "A/m", None),
    "Ms": (5, "parameter", "tunable", "Real", "A/m", "765000"),
    "a": (6, "parameter", "tunable", "Real", "A/m", "150000"),
    "alpha": (7, "parameter", "tunable", "Real", "1", "0.032"),
    "k": (8, "parameter", "tunable", "Real", "A/m", "5000"),
    "c": (9, "parameter", "tunable", "Real", "1", "0.18"),
    "v_max": (10, "parameter", "tunable", "Real", "A/m", "1000000"),
    "anhysteretic": (11, "parameter", "fixed", "Enumeration", None, "1"),
    "series": (12, "parameter", "fixed", "Boolean", None, "false"),
}


def _unit(var):
    if var.unit:
        return var.unit
    if var.declaredType is not None:
        return var.declaredType.unit
    return None


def test_variables(model_description):
    md = model_description
    vars_ = {v.name: v for v in md.modelVariables}
    assert set(vars_) == set(EXPECTED), f"variables: {sorted(vars_)}"
    for name, (vr, caus, var, typ, unit, start) in EXPECTED.items():
        v = vars_[name]
        assert v.valueReference == vr == VR[name], name
        assert v.causality == caus, name
        assert v.variability == var, name
        assert v.type == typ, name
        if unit is not None:
            assert _unit(v) == unit, f"{name}: unit {_unit(v)!r}"
        if start is None:
            assert v.start is None, f"{name} must not have a start value"
            assert v.initial == "calculated", name
        else:
            assert v.start is not None, name
            if typ == "Real":
                assert float(v.start) == float(start), f"{name}: start {v.start}"
            else:
                assert str(v.start).lower() == start, f"{name}: start {v.start}"


def test_enumeration_items(model_description):
    var = next(v for v in model_description.modelVariables if v.name == "anhysteretic")
    items = {int(i.value): i.name for i in var.declaredType.items}
    assert items == {1: "Ising", 2: "Langevin"}


def test_capabilities(model_description):
    cs = model_description.coSimulation
    assert model_description.fmiVersion == "2.0"
    assert cs is not None and model_description.modelExchange is None
    assert cs.modelIdentifier == "JilesAtherton"
    assert cs.canHandleVariableCommunicationStepSize
    assert cs.canInterpolateInputs
    assert cs.maxOutputDerivativeOrder == 1
    assert cs.canGetAndSetFMUstate
    assert cs.canSerializeFMUstate
    assert cs.providesDirectionalDerivative
    assert not cs.needsExecutionTool
    assert not cs.canBeInstantiatedOnlyOncePerProcess


def test_model_structure(model_description):
    md = model_description
    outs = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md.outputs}
    assert outs == {"v": ["u_d"], "M": ["H", "u_d"]}, outs


def test_default_experiment(model_description):
    de = model_description.defaultExperiment
    assert de is not None
    assert float(de.stepSize) == 1e-3
