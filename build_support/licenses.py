"""The licences of what each platform's FMU library is built from, for the
FMU's documentation/licenses/ (package.sh runs it; the FMI 2.0 and the FMI 3.0
archive get the same folder).

    python3 build_support/licenses.py --out DIR \\
        --platform linux64=x86_64-unknown-linux-gnu:rustup \\
        --platform win64=x86_64-pc-windows-gnu:debian ...

Each --platform is FOLDER=TARGET:STD, FOLDER the FMI 2.0 folder of binaries/,
TARGET the Rust target the library is built for, STD where its Rust standard
library comes from: `rustup` (the prebuilt one of the rustup toolchain that
`rustc` on the PATH is) or `debian` (rebuilt from Debian's rust-web-src, as
build_support/platforms.sh does with -Zbuild-std).

What is compiled into a library, and so listed:
  * the FMU crate and its normal dependencies for TARGET (`cargo metadata
    --filter-platform TARGET`); build-dependencies and proc-macro crates run
    at build time on the build machine and are not linked, so they are not
    listed (nor what only they depend on);
  * the Rust standard library for TARGET: its in-tree crates (std, core,
    alloc, ...) and the crates it depends on, from the dependency graph of
    the standard library's workspace in rust-web-src (`cargo tree --target
    TARGET -e normal -p std -p panic_unwind` with std's features backtrace
    and panic-unwind, those -Zbuild-std builds it with); for `rustup`, the
    crates of that graph that the toolchain has an rlib of for TARGET, at the
    versions the rlibs were built from;
  * the runtime the linker adds: on Linux zig's compiler_rt and the static
    parts of glibc that zig builds (glibc itself is the system's); on
    x86_64-pc-windows-gnu the mingw-w64 C runtime and GCC's runtime library,
    linked statically (+crt-static), with their Debian packages' copyright
    files.

Each crate's licence text is its own licence files (LICENSE*, COPYING*,
NOTICE*, ... in the crate's root; for the prebuilt standard library's crates,
the notices of the toolchain's COPYRIGHT-library.html); a crate that ships
none gets the standard text of its declared licence (build_support/
license-texts/) with its authors as the copyright holders. Licence files are
read from the crates' sources in cargo's registry (~/.cargo/registry/src).

Writes into DIR: LICENSE.txt (the project's licence), one NAME-VERSION.txt per
component, index.html (offline, no external resources) and components.tsv
(platform, kind, name, version, licence, file), which the packager reads for
the FMU's documentation/index.html and the tests read to check the folder
against the binaries.

Works offline once cargo has the crates' sources (a build of each platform,
or one `cargo fetch`, puts them there); the standard library's graph needs
the packages its workspace's lock file names, which cargo fetches from
crates.io the first time.
"""

from __future__ import annotations

import argparse
import html
import json
import os
import re
import subprocess
import sys
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
TEXTS = HERE / "license-texts"
RUST_SRC = Path("/usr/lib/rustlib/src/rust")
STD_ROOTS = ("std", "panic_unwind")

#: Notices inside a crate that are not licence files of its root: the FMI
#: standard's headers that fmi-sys generates its bindings from.
EMBEDDED_NOTICES = {
    "fmi-sys": [
        ("fmi-standard2/headers/fmi2Functions.h", "FMI 2.0 headers (fmi2Functions.h and its companions)"),
        ("fmi-standard3/headers/fmi3Functions.h", "FMI 3.0 headers (fmi3Functions.h and its companions)"),
    ],
}

def zig_dir() -> Path:
    """zig as scripts/setup.sh installs it (the ziglang package of .venv)."""
    import importlib.util
    spec = importlib.util.find_spec("ziglang")
    if spec is None or spec.origin is None:
        sys.exit("licenses.py: ziglang is not installed (scripts/setup.sh installs it into .venv; "
                 "run this with .venv/bin/python)")
    return Path(spec.origin).parent


def zig_version() -> str:
    from importlib.metadata import version
    return version("ziglang")


def dpkg_version(package: str) -> str:
    return run(["dpkg-query", "-W", "-f", "${Version}", package]).strip()


def zig_runtimes():
    zig = zig_dir()
    return [
        ("zig-compiler-rt", zig_version, "MIT", [zig / "LICENSE"],
         "zig's compiler runtime (compiler_rt), which zig (cargo-zigbuild) links into the library"),
        ("glibc-static-parts", lambda: "2.17", "LGPL-2.1-or-later, with the notices of the text",
         [zig / "lib" / "libc" / "glibc" / "LICENSES", Path("/usr/share/common-licenses/LGPL-2.1")],
         "the parts of glibc 2.17 that are linked statically (start-up files, libc_nonshared), which zig "
         "builds from glibc's sources; glibc itself is the system's, loaded at run time"),
    ]


def mingw_runtimes():
    return [
        ("mingw-w64-runtime", lambda: dpkg_version("mingw-w64-x86-64-dev"),
         "ZPL-2.1 AND MIT AND BSD-3-Clause AND others (see the text)",
         [Path("/usr/share/doc/mingw-w64-x86-64-dev/copyright")],
         "the mingw-w64 C runtime (CRT start-up code, libmingwex, winpthreads) of Debian's "
         "mingw-w64-x86-64-dev, linked statically"),
        ("gcc-runtime-libraries", lambda: dpkg_version("gcc-mingw-w64-x86-64-win32"),
         "GPL-3.0-or-later WITH GCC-exception-3.1", [Path("/usr/share/doc/gcc-mingw-w64-base/copyright")],
         "GCC's runtime library (libgcc, libgcc_eh: the unwinder) of Debian's gcc-mingw-w64-x86-64-win32, "
         "linked statically; the GCC Runtime Library Exception allows this without obligations on the "
         "binary"),
    ]


#: The runtime a target's library links statically besides Rust's: (name,
#: version, licence, texts, what it is), as build_support/platforms.sh builds
#: it (zig links the Linux libraries, mingw-w64's gcc the Windows one).
RUNTIMES = {
    "x86_64-unknown-linux-gnu": zig_runtimes,
    "aarch64-unknown-linux-gnu": zig_runtimes,
    "x86_64-pc-windows-gnu": mingw_runtimes,
}

LICENSE_FILE = re.compile(r"^(licen[cs]e|copying|copyright|notice|unlicense)", re.I)


@dataclass
class Component:
    kind: str  # project, crate, std, runtime
    name: str
    version: str
    licence: str
    origin: str
    authors: list[str] = field(default_factory=list)
    texts: list[tuple[str, str]] = field(default_factory=list)  # (title, text)
    platforms: list[str] = field(default_factory=list)

    @property
    def file(self) -> str:
        if self.kind == "project":
            return "LICENSE.txt"
        return f"{self.name}-{self.version}.txt"


def run(cmd, **kw) -> str:
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.exit(f"licenses.py: {' '.join(map(str, cmd))} failed:\n{r.stderr}")
    return r.stdout


def metadata(manifest: Path, target: str, cargo: str = "cargo", env=None, locked=False) -> dict:
    cmd = [cargo, "metadata", "--format-version", "1", "--filter-platform", target,
           "--manifest-path", str(manifest)]
    if locked:
        cmd.append("--locked")
    return json.loads(run(cmd, env=env, cwd="/"))


def closure(meta: dict, roots) -> list[dict]:
    """The packages reached from `roots` by normal dependencies, not entering
    proc-macro crates (compiled for the build machine, not linked)."""
    packages = {p["id"]: p for p in meta["packages"]}
    nodes = {n["id"]: n for n in meta["resolve"]["nodes"]}
    todo = [p["id"] for p in meta["packages"] if p["name"] in roots and p["id"] in nodes]
    seen: dict[str, dict] = {}
    while todo:
        pid = todo.pop()
        if pid in seen:
            continue
        pkg = packages[pid]
        if any("proc-macro" in t["kind"] for t in pkg["targets"]):
            continue
        seen[pid] = pkg
        for dep in nodes[pid]["deps"]:
            if any(k["kind"] is None for k in dep["dep_kinds"]):
                todo.append(dep["pkg"])
    return sorted(seen.values(), key=lambda p: (p["name"], p["version"]))


def licence_files(crate_dir: Path, declared: str | None = None) -> list[tuple[str, str]]:
    found = []
    if crate_dir.is_dir():
        for f in sorted(crate_dir.iterdir()):
            if f.is_file() and LICENSE_FILE.match(f.name):
                found.append((f.name, f.read_text(errors="replace")))
    if declared:
        f = crate_dir / declared
        if f.is_file() and all(n != f.name for n, _ in found):
            found.append((declared, f.read_text(errors="replace")))
    return found


def registry_dir(name: str, version: str) -> Path | None:
    home = Path(os.environ.get("CARGO_HOME", Path.home() / ".cargo"))
    for index in sorted((home / "registry" / "src").glob("*")):
        d = index / f"{name}-{version}"
        if d.is_dir():
            return d
    return None


# ------------------------------------------------------------- SPDX texts

def spdx_ids(expression: str) -> list[str]:
    """The licences one must satisfy for `expression`: every conjunct of the
    AND, of each OR the first that has a standard text (MIT preferred), and
    the exception of a WITH."""
    expr = expression.replace("/", " OR ")
    tokens = re.findall(r"\(|\)|[A-Za-z0-9.+-]+", expr)
    pos = 0

    def parse_or():
        nonlocal pos
        options = [parse_and()]
        while pos < len(tokens) and tokens[pos].upper() == "OR":
            pos += 1
            options.append(parse_and())
        available = [o for o in options if all((TEXTS / f"{i}.txt").is_file() for i in o)]
        chosen = available or options
        for o in chosen:
            if "MIT" in o:
                return o
        return chosen[0]

    def parse_and():
        nonlocal pos
        ids = parse_atom()
        while pos < len(tokens) and tokens[pos].upper() == "AND":
            pos += 1
            ids = ids + parse_atom()
        return ids

    def parse_atom():
        nonlocal pos
        if tokens[pos] == "(":
            pos += 1
            ids = parse_or()
            pos += 1  # ")"
            return ids
        ids = [tokens[pos]]
        pos += 1
        if pos < len(tokens) and tokens[pos].upper() == "WITH":
            ids.append(tokens[pos + 1])
            pos += 2
        return ids

    return list(dict.fromkeys(parse_or()))


def standard_texts(expression: str, holders: str,
                   note: str = "the crate ships no licence file") -> list[tuple[str, str]]:
    out = []
    for spdx in spdx_ids(expression):
        path = TEXTS / f"{spdx}.txt"
        if not path.is_file():
            sys.exit(f"licenses.py: no standard text for {spdx} (of {expression!r}) in {TEXTS}")
        text = path.read_text()
        text = re.sub(r"^Copyright \(c\) <year> <copyright holders>|^<copyright notice>|"
                      r"^Copyright \(c\) <year> <owner> ?|^Copyright \([cC]\) <copyright holders>",
                      f"Copyright (c) {holders}", text, count=1, flags=re.M)
        out.append((f"{spdx} (standard text; {note})", text))
    return out


# ------------------------------------------------- the prebuilt std (rustup)

def rustup_std(target: str, graph_names: set[str]):
    """(rustc version, {crate: version}, notices) of the prebuilt standard
    library of the toolchain of `rustc` on the PATH."""
    sysroot = Path(run(["rustc", "--print", "sysroot"]).strip())
    release = run(["rustc", "--version"]).split()[1]
    libdir = sysroot / "lib" / "rustlib" / target / "lib"
    versions: dict[str, str] = {}
    for rlib in sorted(libdir.glob("lib*.rlib")):
        crate = rlib.name[3:].rsplit("-", 1)[0]
        if crate not in graph_names:
            continue
        data = rlib.read_bytes()
        dash = crate.replace("_", "-")
        m = re.search(rb"/rust/deps/(" + re.escape(dash.encode()) + rb"|" + re.escape(crate.encode())
                      + rb")-(\d+\.\d+\.\d+(?:[+-][A-Za-z0-9.+-]*?)?)/", data)
        versions[crate] = m.group(2).decode() if m else ""
    notices = {}
    page = sysroot / "share" / "doc" / "rust" / "COPYRIGHT-library.html"
    if page.is_file():
        for block in page.read_text().split("<h3>")[1:]:
            m = re.match(r"📦 (.+?)</h3>", block)
            if not m:
                continue
            authors = re.search(r"<b>Authors:</b>(.*?)</p>", block, re.S)
            licence = re.search(r"<b>License:</b>(.*?)</p>", block, re.S)
            texts = [(html.unescape(t), html.unescape(body).strip("\n"))
                     for t, body in re.findall(r"<summary><code>(.*?)</code></summary>\s*<pre>(.*?)</pre>",
                                               block, re.S)]
            notices[m.group(1)] = (html.unescape(authors.group(1)).strip() if authors else "",
                                   html.unescape(licence.group(1)).strip() if licence else "", texts)
    return release, versions, notices


def std_graph(target: str, env) -> list[dict]:
    """The standard library's crates for `target`: name, version, licence,
    and whether it is one of the workspace's own (in-tree)."""
    out = run(["/usr/bin/cargo", "tree", "--locked", "--manifest-path", str(RUST_SRC / "library" / "Cargo.toml"),
               "--target", target, "-e", "normal", "--prefix", "none", "-f", "{p}|{l}",
               *(a for root in STD_ROOTS for a in ("-p", root)),
               "-F", "std/backtrace", "-F", "std/panic-unwind"], env=env, cwd="/")
    crates = {}
    for line in out.splitlines():
        m = re.match(r"(\S+) v(\S+)( \((/[^)]*)\))?[^|]*\|(.*?)( \(\*\))?$", line.strip())
        if not m:
            continue
        name, version, path, licence = m.group(1), m.group(2), m.group(4), m.group(5)
        crates[(name, version)] = dict(name=name, version=version, license=licence, in_tree=path is not None,
                                       dir=Path(path) if path else RUST_SRC / "library" / "vendor" /
                                       f"{name}-{version}")
    return sorted(crates.values(), key=lambda c: (c["name"], c["version"]))


def crate_authors(crate_dir: Path) -> list[str]:
    manifest = crate_dir / "Cargo.toml"
    if not manifest.is_file():
        return []
    return tomllib.loads(manifest.read_text()).get("package", {}).get("authors", [])


def rust_copyright() -> str:
    for p in (RUST_SRC / "COPYRIGHT",):
        if p.is_file():
            return p.read_text()
    sys.exit("licenses.py: Rust's COPYRIGHT is missing (install rust-web-src)")


# ---------------------------------------------------------------- collect

def collect(platforms, project_licence: Path) -> list[Component]:
    components: dict[tuple[str, str, str], Component] = {}

    def add(c: Component, platform: str):
        key = (c.kind, c.name, c.version)
        have = components.setdefault(key, c)
        if platform not in have.platforms:
            have.platforms.append(platform)

    project = Component("project", "JilesAtherton FMU", "", "MIT", "this FMU's source (the crates "
                        "jiles-atherton and ja-physics)", texts=[("LICENSE", project_licence.read_text())])
    debian_env = dict(os.environ, RUSTC_BOOTSTRAP="1", RUSTC="/usr/bin/rustc")
    for folder, target, std in platforms:
        add(project, folder)
        meta = metadata(ROOT / "Cargo.toml", target)
        local = {p["id"] for p in meta["packages"] if p["source"] is None}
        for pkg in closure(meta, ["jiles-atherton"]):
            if pkg["id"] in local:
                continue
            crate_dir = Path(pkg["manifest_path"]).parent
            texts = licence_files(crate_dir, pkg.get("license_file"))
            licence = pkg.get("license") or f"see {pkg.get('license_file')}"
            if not texts:
                texts = standard_texts(licence, holders(pkg["name"], pkg["authors"]))
            for rel, what in EMBEDDED_NOTICES.get(pkg["name"], []):
                texts.append((f"{what}: {rel}", embedded_notice(crate_dir / rel)))
            add(Component("crate", pkg["name"], pkg["version"], licence, "crates.io", pkg["authors"], texts),
                folder)

        graph = std_graph(target, debian_env)
        in_tree = [c for c in graph if c["in_tree"]]
        third = [c for c in graph if not c["in_tree"]]
        if std == "rustup":
            release, versions, notices = rustup_std(target, {c["name"].replace("-", "_") for c in graph})
            origin = f"the Rust standard library {release}, prebuilt by the Rust project (rustup)"
            third_party = [(c, versions[c["name"].replace("-", "_")] or c["version"], notices)
                           for c in third if c["name"].replace("-", "_") in versions]
        else:
            release = run(["/usr/bin/rustc", "--version"]).split()[1]
            origin = f"the Rust standard library {release}, rebuilt from Debian's rust-web-src"
            third_party = [(c, c["version"], {}) for c in third]
        add(Component("std", "rust-std", f"{release}-{std}", "MIT OR Apache-2.0, compiler_builtins also "
                      "Apache-2.0 WITH LLVM-exception", origin + ": the in-tree crates "
                      + ", ".join(c["name"] for c in in_tree), ["The Rust Project Developers"],
                      [("COPYRIGHT", rust_copyright())]
                      + standard_texts("MIT AND Apache-2.0 WITH LLVM-exception", "The Rust Project Developers",
                                       "the licences Rust's COPYRIGHT names")),
            folder)
        for c, version, notices in third_party:
            texts = []
            src = registry_dir(c["name"], version)
            authors = crate_authors(src or c["dir"])
            licence = c["license"]
            notice = notices.get(f"{c['name']}-{version}")
            if src is not None:
                texts = licence_files(src)
            if not texts and notice:
                authors = [notice[0]] if notice[0] else authors
                licence = notice[1] or licence
                texts = [(f"{t} (from the toolchain's COPYRIGHT-library.html)", body) for t, body in notice[2]]
            if not texts:
                texts = standard_texts(licence, holders(c["name"], authors))
            add(Component("crate", c["name"], version, licence, origin, authors, texts), folder)

        for name, version, licence, paths, what in RUNTIMES.get(target, list)():
            texts = [(str(p), p.read_text(errors="replace")) for p in paths]
            add(Component("runtime", name, version(), licence, what, texts=texts), folder)
    return sorted(components.values(), key=lambda c: ({"project": 0, "std": 1, "runtime": 2}.get(c.kind, 3),
                                                      c.name.lower(), c.version))


def holders(name: str, authors: list[str]) -> str:
    if authors:
        return f"the {name} authors: " + ", ".join(authors)
    return f"the {name} authors"


def embedded_notice(path: Path) -> str:
    """The licence notice in the header comment of `path`, from its copyright
    line to the end of the comment."""
    text = path.read_text(errors="replace")
    start = text.find("Copyright")
    end = text.find("*/", start)
    if start < 0 or end < 0:
        sys.exit(f"licenses.py: no licence notice in {path}")
    return "\n".join(line.rstrip() for line in text[start:end].splitlines()).strip() + "\n"


# ------------------------------------------------------------------ write

STYLE = ("body { font-family: sans-serif; max-width: 60em; margin: 2em auto; line-height: 1.4; }\n"
         "table { border-collapse: collapse; } td, th { border: 1px solid #bbb; padding: 0.2em 0.5em; "
         "vertical-align: top; }\ncode { background: #f3f3f3; }\n")


def write(out: Path, components: list[Component], platforms):
    out.mkdir(parents=True, exist_ok=True)
    for old in out.glob("*"):
        if old.is_file():
            old.unlink()
    for c in components:
        head = [c.name + (f" {c.version}" if c.version else ""), f"Licence: {c.licence}", f"From: {c.origin}"]
        if c.authors:
            head.append("Authors: " + ", ".join(c.authors))
        head.append("Compiled into the libraries of: " + ", ".join(c.platforms))
        body = "\n".join(head) + "\n"
        for title, text in c.texts:
            body += f"\n{'=' * 78}\n{title}\n{'=' * 78}\n\n{text.rstrip()}\n"
        if c.kind == "project":
            body = c.texts[0][1]
        (out / c.file).write_text(body)
    with open(out / "components.tsv", "w") as f:
        f.write("platform\tkind\tname\tversion\tlicence\tfile\n")
        for folder, _, _ in platforms:
            for c in components:
                if folder in c.platforms:
                    f.write("\t".join([folder, c.kind, c.name, c.version, c.licence, c.file]) + "\n")
    rows = []
    for folder, target, std in platforms:
        here = [c for c in components if folder in c.platforms]
        rows.append(f"<h2 id=\"{folder}\">{html.escape(folder)} ({html.escape(target)}), {len(here)} "
                    f"components</h2>\n<table>\n<tr><th>component</th><th>version</th><th>licence</th>"
                    f"<th>from</th></tr>\n")
        for c in here:
            rows.append(f"<tr><td><a href=\"{html.escape(c.file)}\">{html.escape(c.name)}</a></td>"
                        f"<td>{html.escape(c.version)}</td><td>{html.escape(c.licence)}</td>"
                        f"<td>{html.escape(c.origin)}</td></tr>\n")
        rows.append("</table>\n")
    (out / "index.html").write_text(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        "<title>Licences of the JilesAtherton FMU</title>\n<style>\n" + STYLE + "</style>\n</head>\n<body>\n"
        "<h1>Licences</h1>\n<p>The FMU's own code is under the MIT licence: <a href=\"LICENSE.txt\">LICENSE.txt</a>. "
        "Each platform's library also contains, compiled in, the crates and runtime libraries listed below; "
        "each row links to its licence texts and notices, which travel with the binary as their licences "
        "require. Build-dependencies and proc-macro crates run only while building and are not part of a "
        "binary, so they are not listed. The same list as a table: <a href=\"components.tsv\">components.tsv</a>. "
        "Back to the <a href=\"../index.html\">documentation</a>.</p>\n"
        + "".join(rows) + "</body>\n</html>\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, type=Path)
    ap.add_argument("--platform", action="append", required=True, metavar="FOLDER=TARGET:STD")
    ap.add_argument("--license", type=Path, default=ROOT / "LICENSE", help="the project's licence")
    args = ap.parse_args(argv)
    platforms = []
    for spec in args.platform:
        m = re.fullmatch(r"([\w-]+)=([\w.-]+):(rustup|debian)", spec)
        if not m:
            ap.error(f"--platform {spec}: expected FOLDER=TARGET:rustup|debian")
        platforms.append(m.groups())
    components = collect(platforms, args.license)
    write(args.out, components, platforms)
    for folder, _, _ in platforms:
        n = sum(folder in c.platforms for c in components)
        print(f"licenses.py: {folder}: {n} components", file=sys.stderr)


if __name__ == "__main__":
    main()
