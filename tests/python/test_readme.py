"""The README as a new user runs it: its FMPy snippet and its ja-fit commands,
taken from README.md as they are written, run in the repository, and what they
print or write checked, so that the README cannot drift from the product. The
commands use only what the repository carries (the measured loops of data/),
so they run in a plain clone."""

from __future__ import annotations

import re
import subprocess
import sys
import zipfile

import pytest

from conftest import REPO

README = REPO / "README.md"


def section(title: str) -> str:
    text = README.read_text()
    start = text.index(title)
    end = text.find("\n## ", start + len(title))
    return text[start:] if end < 0 else text[start:end]


def test_the_first_example_runs_as_written_and_prints_what_the_readme_promises(fmu_path):
    sec = section("## Using the FMU from FMPy")
    code = re.search(r"```python\n(.*?)```", sec, re.S).group(1)
    r = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True,
                       timeout=300)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    assert "Warning" not in out and "warning" not in out, out
    m = re.fullmatch(r"(\d+) rows, max \|M - u_d\| = ([0-9.e+-]+) A/m \(([0-9.e+-]+) of the amplitude\)\n",
                     r.stdout)
    assert m, r.stdout
    rows, err = int(m.group(1)), float(m.group(2))
    assert rows == 2001  # 2 s at the 1 ms communication step, both ends included
    assert err < 0.1  # A/m: within 1e-7 of the amplitude
    # The line the README says it prints is the line it prints.
    promised = re.search(r"It prints `([^`]*)`", sec).group(1)
    assert r.stdout.strip() == promised


def test_the_fit_commands_run_as_written(fmu_path, tmp_path):
    """ja-fit on the measured ferrite loops, then an FMU packaged with the
    fitted start values: both commands of the README, in the repository.
    They write ferrite.json, ferrite.png, ferrite.fmu and ferrite-fmi3.fmu
    there, which are removed again; target/fmu is left alone."""
    sec = section("## Fitting your own actuator")
    block = re.search(r"\n\n((?:    .*\n)+)", sec).group(1)
    commands = [c.strip() for c in re.sub(r"\\\n\s*", " ", block).splitlines() if c.strip()]
    assert commands[0].startswith("cargo run --release -p ja-fit --")
    assert commands[1].startswith("./package.sh --params ferrite.json")
    # The example's data are the repository's own, so that it runs in any clone.
    data = re.search(r"--input (\S+)", commands[0]).group(1)
    inside = (REPO / data).resolve()
    assert REPO.resolve() in inside.parents and inside.is_file(), \
        f"the example's --input {data} is not a file of the repository"
    made = [REPO / n for n in ("ferrite.json", "ferrite.png", "ferrite.fmu", "ferrite-fmi3.fmu")]
    before = fmu_path.read_bytes()
    try:
        for c in commands:
            r = subprocess.run(["bash", "-c", c], cwd=REPO, capture_output=True, text=True,
                               timeout=1800)
            assert r.returncode == 0, f"{c}\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
        for f in made:
            assert f.is_file() and f.stat().st_size > 0, f
        import json

        fitted = json.loads((REPO / "ferrite.json").read_text())
        assert fitted["anhysteretic"] == "Ising"
        assert all(e["nrms"] < 0.03 for e in fitted["errors"]["loops"])
        from fmpy import read_model_description

        for fmu in made[2:]:
            md = read_model_description(str(fmu))
            starts = {v.name: v.start for v in md.modelVariables}
            for name in ("Ms", "a", "alpha", "k", "c"):
                assert float(starts[name]) == pytest.approx(fitted[name], rel=1e-15), (fmu, name)
            with zipfile.ZipFile(fmu) as z:
                assert any(n.startswith("binaries/") for n in z.namelist())
        assert fmu_path.read_bytes() == before, "packaging with --output changed target/fmu"
    finally:
        for f in made:
            f.unlink(missing_ok=True)


def test_the_variables_table_lists_every_variable_as_the_model_description_declares_it():
    """The README's table of variables against modelDescription/modelDescription.xml, the
    interface's one source: every variable has a row with its causality, variability and
    start value (enumerations by item name), and no row names a variable that does not exist."""
    import xml.etree.ElementTree as ET

    root = ET.parse(REPO / "modelDescription" / "modelDescription.xml").getroot()
    items = {t.get("name"): {i.get("value"): i.get("name") for i in t.iter("Item")}
             for t in root.iter("SimpleType")}
    declared = {}
    for v in root.iter("ScalarVariable"):
        (typ,) = list(v)
        start = typ.get("start")
        if typ.tag == "Enumeration":
            start = items[typ.get("declaredType")][start]
        declared[v.get("name")] = (v.get("causality"), v.get("variability"), start)
    table = section("### Variables")
    rows = {}
    for line in table.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 6 or not cells[0].startswith("`"):
            continue
        for name in re.findall(r"`([^`]+)`", cells[0]):
            rows[name] = (cells[1], cells[2], cells[3])
    rows.pop("time", None)  # FMI 3.0's independent variable, not in the FMI 2.0 description
    assert sorted(rows) == sorted(declared), "README rows and model description differ"
    for name, (causality, variability, start) in declared.items():
        got = rows[name]
        assert got[:2] == (causality, variability), (name, got, declared[name])
        if start is not None:
            assert got[2] == start or float(got[2]) == float(start), (name, got[2], start)


def test_the_fmus_documentation_carries_the_readmes_example():
    """documentation/index.html's example is the README's snippet (for the archive's own name),
    so the FMU's offline documentation runs and prints what the README's test checks."""
    import html

    sec = section("## Using the FMU from FMPy")
    code = re.search(r"```python\n(.*?)```", sec, re.S).group(1)
    page = (REPO / "docs" / "index.html.in").read_text()
    example = html.unescape(re.search(r'<h2 id="example">.*?<pre>\n(.*?)</pre>', page, re.S).group(1))
    assert example == code.replace("target/fmu/JilesAtherton.fmu", "JilesAtherton.fmu")
    printed = re.search(r"It prints `([^`]*)`", sec).group(1)
    assert html.escape(printed, quote=False) in page
