"""Static compliance of the FMUs (FMI 2.0 and 3.0): fmpy's validation,
fmu-manipulation-toolbox's checker, and the interface the project specifies,
the same in both model descriptions."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import VR

VENV_BIN = Path(sys.executable).parent


@pytest.fixture(params=["2.0", "3.0"])
def version(request):
    return request.param


@pytest.fixture
def any_fmu(version, request):
    return request.getfixturevalue("fmu_path" if version == "2.0" else "fmu3_path")


@pytest.fixture
def any_md(version, request):
    return request.getfixturevalue("model_description" if version == "2.0" else "model_description3")


def test_fmpy_validate(any_fmu):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(any_fmu))
    assert problems == [], "fmpy validate found problems:\n" + "\n".join(problems)


def test_fmpy_validate_cli(any_fmu):
    r = subprocess.run([str(VENV_BIN / "fmpy"), "validate", str(any_fmu)],
                       capture_output=True, text=True, timeout=60)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    assert "No problems found" in out, out


def test_fmutool_check(any_fmu, version, workdir):
    """fmutool -input X.fmu -check: every line it prints must be INFO, and it
    must state both the conformity and the semantic verdict."""
    r = subprocess.run([str(VENV_BIN / "fmutool"), "-input", str(any_fmu), "-check"],
                       capture_output=True, text=True, timeout=120, cwd=workdir)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    lines = [ln for ln in out.splitlines() if ln.strip()]
    bad = [ln for ln in lines
           if not ln.startswith("INFO ")
           or re.search(r"\b(error|warning|not compliant|fail)", ln, re.I)
           and not re.search(r"No semantic error", ln)]
    assert not bad, "fmutool -check complained:\n" + "\n".join(bad) + "\n--- full output:\n" + out
    assert f"seems to be compliant with FMI-{version}" in out, out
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
    "tolerance": (13, "parameter", "tunable", "Real", "1", "1e-08"),
    "K_an": (14, "parameter", "tunable", "Real", "J/m3", "0"),
    "psi": (15, "parameter", "tunable", "Real", "rad", "0"),
    "t": (16, "parameter", "tunable", "Real", "1", "1"),
    "B": (17, "input", "continuous", "Real", "T", "0"),
    "T": (18, "input", "continuous", "Real", "K", "293.15"),
    "H_of_B": (19, "output", "continuous", "Real", "A/m", None),
    "B_of_H": (20, "output", "continuous", "Real", "T", None),
    "p_hyst": (21, "output", "continuous", "Real", "W/m3", None),
    "p_eddy": (22, "output", "continuous", "Real", "W/m3", None),
    "p_exc": (23, "output", "continuous", "Real", "W/m3", None),
    "w_cycle": (24, "output", "continuous", "Real", "J/m3", None),
    "drive": (25, "parameter", "fixed", "Enumeration", None, "1"),
    "sigma": (26, "parameter", "tunable", "Real", "S/m", "0"),
    "d": (27, "parameter", "tunable", "Real", "m", "0.001"),
    "geometry": (28, "parameter", "tunable", "Enumeration", None, "1"),
    "k_exc": (29, "parameter", "tunable", "Real", "A/m/(T/s)^0.5", "0"),
    "T_ref": (30, "parameter", "tunable", "Real", "K", "293.15"),
    **{f"{p}_T": (31 + i, "parameter", "tunable", "Real", "1/K", "0")
       for i, p in enumerate(("Ms", "a", "alpha", "k", "c", "sigma", "k_exc"))},
    "epsilon": (38, "parameter", "tunable", "Real", "F/m", "0"),
    "tau": (39, "parameter", "tunable", "Real", "s", "0"),
    # declared in FMI 3.0 only, which requires an independent variable
    "time": (0, "independent", "continuous", "Real", "s", None),
}
FMI3_ONLY = {"time"}
#: the FMI 3.0 names of the types
FMI3_TYPE = {"Real": "Float64", "Enumeration": "Enumeration", "Boolean": "Boolean"}


def _unit(var):
    if var.unit:
        return var.unit
    if var.declaredType is not None:
        return var.declaredType.unit
    return None


def test_variables(any_md, version):
    md = any_md
    vars_ = {v.name: v for v in md.modelVariables}
    expected = {n: e for n, e in EXPECTED.items() if version == "3.0" or n not in FMI3_ONLY}
    assert set(vars_) == set(expected), f"variables: {sorted(vars_)}"
    for name, (vr, caus, var, typ, unit, start) in expected.items():
        v = vars_[name]
        assert v.valueReference == vr == VR[name], name
        assert v.causality == caus, name
        assert v.variability == var, name
        assert v.type == (typ if version == "2.0" else FMI3_TYPE[typ]), name
        if unit is not None:
            assert _unit(v) == unit, f"{name}: unit {_unit(v)!r}"
        if start is None:
            assert v.start is None, f"{name} must not have a start value"
            if caus == "output":
                assert v.initial == "calculated", name
        else:
            assert v.start is not None, name
            if typ == "Real":
                assert float(v.start) == float(start), f"{name}: start {v.start}"
            else:
                assert str(v.start).lower() == start, f"{name}: start {v.start}"


def test_enumeration_items(any_md):
    var = next(v for v in any_md.modelVariables if v.name == "anhysteretic")
    items = {int(i.value): i.name for i in var.declaredType.items}
    assert items == {1: "Ising", 2: "Langevin", 3: "Anisotropic"}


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


def test_the_two_model_descriptions_describe_one_interface(model_description, model_description3,
                                                          fmu3_path):
    """The FMI 3.0 document is a translation of the FMI 2.0 source: same token,
    variables, ranges, units, items and structure."""
    a, b = model_description, model_description3
    assert b.fmiVersion == "3.0" and a.fmiVersion == "2.0"
    assert b.guid == a.guid, "instantiationToken is not the GUID"
    va = {v.name: v for v in a.modelVariables}
    vb = {v.name: v for v in b.modelVariables}
    assert set(vb) == set(va) | FMI3_ONLY
    for n in va:
        x, y = va[n], vb[n]
        for attr in ("valueReference", "causality", "variability", "start", "min", "max",
                     "description", "initial"):
            assert getattr(x, attr) == getattr(y, attr), (n, attr)
        assert _unit(x) == _unit(y), n
    # FMI 3.0's capability names, read from the document itself (fmpy 0.3.32
    # maps them onto FMI 2.0's and misses providesDirectionalDerivatives).
    import xml.etree.ElementTree as ET
    import zipfile

    with zipfile.ZipFile(fmu3_path) as z:
        cs = ET.fromstring(z.read("modelDescription.xml")).find("CoSimulation").attrib
    for flag in ("canGetAndSetFMUState", "canSerializeFMUState", "providesDirectionalDerivatives",
                 "providesAdjointDerivatives", "providesPerElementDependencies",
                 "canHandleVariableCommunicationStepSize"):
        assert cs.get(flag) == "true", flag
    assert cs.get("hasEventMode") == "true"
    for flag in ("providesIntermediateUpdate", "canBeInstantiatedOnlyOncePerProcess"):
        assert cs.get(flag) == "false", flag
    assert cs.get("maxOutputDerivativeOrder") == "1"


def test_model_structure(any_md):
    md = any_md
    outs = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md.outputs}
    actuator = ["B", "H", "u_d"]
    assert outs == {"v": ["u_d"], "M": actuator, "H_of_B": actuator, "B_of_H": actuator,
                    "p_hyst": [], "p_eddy": [], "p_exc": [], "w_cycle": []}, outs


def test_default_experiment(any_md):
    de = any_md.defaultExperiment
    assert de is not None
    assert float(de.stepSize) == 1e-3
