"""The repository stands on its own: no tracked file reads or names anything
outside it (the specification, the measured data, the licences all live
inside), and every file the README and the documents point to is there.

These read the repository's files only; they need no FMU."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

from conftest import REPO

# What would name the folder that a development checkout may have beside the
# repository, which a user's clone does not. Built from parts, so that this
# file does not match itself.
_UP = re.escape("..") + "/"
_SHARED = "sha" + "red"
NEEDLES = [
    re.compile(rf"(?:{_UP})+{_SHARED}\b".encode()),
    re.compile(re.escape(f"{_SHARED}/MODEL").encode()),
    re.compile(re.escape(f"{_SHARED}/data").encode()),
    re.compile(re.escape("/work/" + _SHARED).encode()),
    # The first specification's file name; the project's own is docs/model.md.
    re.compile(re.escape("MODEL" + ".md").encode()),
]

#: What the README, the documents and the tests cite and a clone must carry.
REQUIRED = [
    "LICENSE",
    "docs/model.md",
    "docs/anisotropic.md",
    "data/README.md",
    "data/LICENSE-JAmodel",
    "data/mnzn_ferrite.csv",
    "data/m130_27s_steel.csv",
    "data/amorphous_alloy.csv",
]


def tracked_files() -> list[str]:
    r = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True, check=False)
    assert r.returncode == 0, f"git ls-files in {REPO} failed: {r.stderr.decode(errors='replace')}"
    files = [f for f in r.stdout.decode().split("\0") if f]
    assert files, f"git ls-files lists no files in {REPO}"
    return files


def naming_lines(path: Path) -> list[str]:
    """The lines of `path` that match a needle, as 'line N: text'."""
    hits = []
    for n, line in enumerate(path.read_bytes().splitlines(), 1):
        if any(p.search(line) for p in NEEDLES):
            hits.append(f"line {n}: {line.decode(errors='replace').strip()[:160]}")
    return hits


def test_no_tracked_file_reads_or_names_the_folder_beside_the_repository():
    files = tracked_files()
    offending = {}
    for f in files:
        path = REPO / f
        if path.is_file():
            hits = naming_lines(path)
            if hits:
                offending[f] = hits
    assert not offending, "files that read or name the folder beside the repository (the " \
        "project carries its own docs/model.md and data/):\n" + "\n".join(
            f"{f}: {h}" for f, hs in offending.items() for h in hs)


def test_the_files_the_docs_cite_are_in_the_repository():
    tracked = set(tracked_files())
    missing = [f for f in REQUIRED if f not in tracked or not (REPO / f).is_file()]
    assert not missing, f"not in the repository: {missing}"
    # Every data file a document, the README or a test names.
    cited = set()
    for f in tracked:
        if f.endswith((".md", ".rs", ".py", ".sh", ".in")):
            text = (REPO / f).read_text(errors="replace")
            cited |= set(re.findall(r"\bdata/[\w.-]+\.csv\b", text))
    assert {"data/mnzn_ferrite.csv", "data/m130_27s_steel.csv"} <= cited, cited
    missing = sorted(c for c in cited if c not in tracked)
    assert not missing, f"cited but not in the repository: {missing}"


def slug(heading: str) -> str:
    """The anchor GitHub gives a Markdown heading."""
    text = re.sub(r"[`*]", "", heading.strip().lower())
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(md: Path) -> set[str]:
    seen: dict[str, int] = {}
    out = set()
    for heading in re.findall(r"^#{1,6} +(.+?) *#*$", strip_code(md.read_text()), re.M):
        s = slug(heading)
        n = seen.get(s, 0)
        seen[s] = n + 1
        out.add(s if n == 0 else f"{s}-{n}")
    return out


def strip_code(text: str) -> str:
    """Markdown without its fenced and indented code blocks and code spans."""
    text = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
    text = re.sub(r"(?:^(?: {4}|\t).*\n)+", "", text, flags=re.M)
    return re.sub(r"`[^`\n]*`", "", text)


def markdown_files() -> list[str]:
    return [f for f in tracked_files() if f.endswith(".md")]


@pytest.mark.parametrize("doc", markdown_files())
def test_every_relative_link_of_a_document_resolves(doc):
    """Links and images to files of the repository, and to headings in them."""
    md = REPO / doc
    broken = []
    for target in re.findall(r"\]\(([^)\s]+)\)", strip_code(md.read_text())):
        if re.match(r"[a-z]+:", target):
            continue  # a URL
        file_part, _, anchor = target.partition("#")
        dest = (md.parent / file_part).resolve() if file_part else md
        if REPO.resolve() not in dest.parents and dest != REPO.resolve():
            broken.append(f"{target}: outside the repository")
        elif not dest.exists():
            broken.append(f"{target}: no such file")
        elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
            broken.append(f"{target}: no heading #{anchor} in {dest.relative_to(REPO.resolve())}")
    assert not broken, f"{doc}: " + "; ".join(broken)
