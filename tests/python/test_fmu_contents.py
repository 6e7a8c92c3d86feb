"""What the FMUs carry besides the model description and the binaries: the
licences of everything compiled into each binary, the icon, the FMI 3.0
terminals, and documentation that opens offline with no broken internal
link. (The reference results: test_cross_check.py.)"""

from __future__ import annotations

import html.parser
import posixpath
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest

from conftest import REPO

#: the binaries' folders (FMI 2.0, FMI 3.0) and their Rust targets
TARGETS = {"linux64": "x86_64-unknown-linux-gnu", "win64": "x86_64-pc-windows-gnu",
           "aarch64-linux": "aarch64-unknown-linux-gnu"}
FMI3_FOLDER = {"linux64": "x86_64-linux", "win64": "x86_64-windows", "aarch64-linux": "aarch64-linux"}
#: a phrase of every licence text the folder may carry
LICENCE_PHRASES = ("Permission is hereby granted", "Apache License", "Permission to use, copy, modify",
                   "Redistribution and use", "This software is provided 'as-is'",
                   "free and unencumbered software", "GNU LESSER GENERAL PUBLIC LICENSE",
                   "GNU GENERAL PUBLIC LICENSE", "Zope Public License")


@pytest.fixture(params=["2.0", "3.0"])
def version(request):
    return request.param


@pytest.fixture
def archive(version, request):
    path = request.getfixturevalue("fmu_path" if version == "2.0" else "fmu3_path")
    with zipfile.ZipFile(path) as z:
        yield z


def _platforms(z: zipfile.ZipFile):
    """(FMI 2.0 folder, library bytes) of each binary in the archive."""
    by3 = {v: k for k, v in FMI3_FOLDER.items()}
    out = []
    for name in z.namelist():
        m = re.fullmatch(r"binaries/([^/]+)/JilesAtherton\.(so|dll)", name)
        if m:
            out.append((by3.get(m.group(1), m.group(1)), z.read(name)))
    assert out, "no binaries"
    return out


def _components(z: zipfile.ZipFile):
    lines = z.read("documentation/licenses/components.tsv").decode().splitlines()
    assert lines[0].split("\t") == ["platform", "kind", "name", "version", "licence", "file"]
    return [dict(zip(lines[0].split("\t"), ln.split("\t"))) for ln in lines[1:]]


# --------------------------------------------------------------------------
# licences


def _crates_in_binary(library: bytes) -> set[tuple[str, str]]:
    """The crates whose source paths the binary names (panic locations, debug
    strings): cargo's registry, the prebuilt std's /rust/deps, the vendored
    sources of the std rebuilt from rust-web-src."""
    found = set()
    for m in re.finditer(rb"(?:registry/src/[^/]+|/rust/deps|library/vendor)/([A-Za-z0-9_-]+?)-"
                         rb"(\d+\.\d+\.\d+(?:\+[A-Za-z0-9.-]+)?)/", library):
        found.add((m.group(1).decode(), m.group(2).decode()))
    return found


def _crates_in_tree(target: str) -> set[tuple[str, str]]:
    """The FMU crate's normal dependencies for `target` as `cargo tree` sees
    them, proc-macros (run at build time) left out."""
    r = subprocess.run(["cargo", "tree", "--manifest-path", str(REPO / "Cargo.toml"), "-p", "jiles-atherton",
                        "--target", target, "-e", "normal,no-proc-macro", "--prefix", "none", "-f", "{p}"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    out = set()
    for line in r.stdout.splitlines():
        m = re.match(r"(\S+) v(\S+)( \(/)?", line.strip())
        if m and not m.group(3):  # the workspace's own crates are the project's
            out.add((m.group(1), m.group(2)))
    return out


def test_every_crate_compiled_into_a_binary_has_its_licence_text(archive):
    rows = _components(archive)
    texts = {}
    for folder, library in _platforms(archive):
        listed = {(r["name"], r["version"]): r["file"] for r in rows if r["platform"] == folder}
        compiled = _crates_in_binary(library) | _crates_in_tree(TARGETS[folder])
        assert len(compiled) >= 5, (folder, compiled)
        missing = sorted(c for c in compiled if c not in listed)
        assert not missing, f"{folder}: crates compiled in without a licence entry: {missing}"
        kinds = {r["kind"] for r in rows if r["platform"] == folder}
        assert {"project", "std", "runtime"} <= kinds, (folder, kinds)
        if library[:2] == b"MZ":  # linked with mingw-w64's C runtime and libgcc
            names = {r["name"] for r in rows if r["platform"] == folder}
            assert {"mingw-w64-runtime", "gcc-runtime-libraries"} <= names, names
        for name, version in compiled:
            texts[(name, version)] = listed[(name, version)]
    for r in rows:
        body = archive.read(f"documentation/licenses/{r['file']}").decode(errors="replace")
        assert any(p in body for p in LICENCE_PHRASES), f"{r['file']} holds no licence text"
    assert "MIT" in archive.read("documentation/licenses/LICENSE.txt").decode()
    assert archive.read("documentation/licenses/LICENSE.txt") == (REPO / "LICENSE").read_bytes()


def test_the_test_sees_a_crate_without_its_entry(archive):
    """The check above must be able to fail: a binary naming a crate the
    folder does not list is caught."""
    rows = _components(archive)
    folder, library = _platforms(archive)[0]
    fake = library + b"/root/.cargo/registry/src/index.crates.io-0/unlisted-crate-9.9.9/src/lib.rs"
    listed = {(r["name"], r["version"]) for r in rows if r["platform"] == folder}
    assert ("unlisted-crate", "9.9.9") in _crates_in_binary(fake) - listed


# --------------------------------------------------------------------------
# icon and terminals


def test_the_icon_is_the_builds(archive, version, tmp_path):
    """model.png (FMI 2.0), terminalsAndIcons/icon.png and icon.svg (FMI
    3.0): the images build_support/icon.py draws, reproducibly."""
    subprocess.run([sys.executable, str(REPO / "build_support" / "icon.py"), str(tmp_path)], check=True,
                   timeout=120)
    if version == "2.0":
        assert archive.read("model.png") == (tmp_path / "icon.png").read_bytes()
        assert not [n for n in archive.namelist() if n.startswith("terminalsAndIcons/")]
    else:
        png = archive.read("terminalsAndIcons/icon.png")
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and png == (tmp_path / "icon.png").read_bytes()
        svg = archive.read("terminalsAndIcons/icon.svg")
        assert ET.fromstring(svg).tag.endswith("svg") and svg == (tmp_path / "icon.svg").read_bytes()


def _terminals_xml(fmu3_path):
    with zipfile.ZipFile(fmu3_path) as z:
        return z.read("terminalsAndIcons/terminalsAndIcons.xml")


def test_the_terminals_are_valid_against_the_standards_schema(fmu3_path):
    import fmpy
    from lxml import etree

    xsd = Path(fmpy.__file__).parent / "schema" / "fmi3" / "fmi3TerminalsAndIcons.xsd"
    schema = etree.XMLSchema(file=str(xsd))
    doc = etree.fromstring(_terminals_xml(fmu3_path))
    assert schema.validate(doc), schema.error_log


def test_the_terminals_group_the_operators_ports(fmu3_path, model_description3):
    root = ET.fromstring(_terminals_xml(fmu3_path))
    terminals = {t.get("name"): [(m.get("memberName"), m.get("variableName"), m.get("variableKind"))
                                 for m in t.findall("TerminalMemberVariable")]
                 for t in root.iter("Terminal")}
    assert terminals == {"compensator": [("u_d", "u_d", "signal"), ("v", "v", "signal")],
                         "actuator": [("H", "H", "signal"), ("M", "M", "signal")]}
    causality = {v.name: v.causality for v in model_description3.modelVariables}
    assert [causality[m] for _, m, _ in terminals["compensator"]] == ["input", "output"]
    assert [causality[m] for _, m, _ in terminals["actuator"]] == ["input", "output"]


def test_fmu_manipulation_toolbox_reads_the_terminals(fmu3_path, tmp_path):
    from fmu_manipulation_toolbox.terminals import Terminals

    with zipfile.ZipFile(fmu3_path) as z:
        z.extractall(tmp_path)
    found = {t.name: dict(t.members) for t in Terminals(tmp_path)}
    assert found == {"compensator": {"u_d": "u_d", "v": "v"}, "actuator": {"H": "H", "M": "M"}}


# --------------------------------------------------------------------------
# documentation


class _Page(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.links, self.ids, self.external, self.text = [], set(), [], []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        for key in ("href", "src"):
            if key in a:
                self.links.append((tag, a[key]))
        if tag in ("link", "script", "iframe") or (tag == "img" and re.match(r"\w+:", a.get("src", ""))):
            self.external.append((tag, a))

    def handle_data(self, data):
        self.text.append(data)


def _pages(z: zipfile.ZipFile):
    return [n for n in z.namelist() if n.startswith("documentation/") and n.endswith(".html")]


def test_the_documentation_has_no_broken_internal_link(archive):
    names = set(archive.namelist())
    parsed = {}
    for page in _pages(archive):
        p = _Page()
        p.feed(archive.read(page).decode())
        parsed[page] = p
    assert "documentation/index.html" in parsed and "documentation/licenses/index.html" in parsed
    broken = []
    for page, p in parsed.items():
        assert not p.external, f"{page} loads external resources: {p.external}"
        for tag, link in p.links:
            if re.match(r"[a-z]+:", link):
                continue  # a link out (none is needed to read the page)
            path, _, anchor = link.partition("#")
            target = posixpath.normpath(posixpath.join(posixpath.dirname(page), path)) if path else page
            if target not in names:
                broken.append(f"{page}: {tag} {link} -> {target} is not in the archive")
            elif anchor and (target not in parsed or anchor not in parsed[target].ids):
                broken.append(f"{page}: {tag} {link}: no id {anchor!r}")
    assert not broken, "\n".join(broken)


def test_the_documentation_describes_every_variable(archive, version, request):
    md = request.getfixturevalue("model_description" if version == "2.0" else "model_description3")
    p = _Page()
    p.feed(archive.read("documentation/index.html").decode())
    for v in md.modelVariables:
        assert f"var-{v.name}" in p.ids, v.name
    text = " ".join(p.text)
    for needle in ("A/m", "J/m3", "rad", "Event Mode", "tolerance", "reference-results", "licenses",
                   "1e-6"):
        assert needle in text or needle in archive.read("documentation/index.html").decode(), needle
    for run in ("forward_minor_loops", "compensator", "series", "parameter_change"):
        assert run in text, run
