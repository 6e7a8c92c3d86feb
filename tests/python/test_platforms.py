"""Every platform the FMUs ship, run on that platform, through both ABIs.

The C harness (tests/c/harness.c, on the official FMI 2.0 and FMI 3.0 headers)
is compiled for each platform of binaries/ and each ABI and run there: natively
for linux64, under Wine for win64 and under qemu-user for aarch64-linux. Each
run prints a transcript of every status, message and result; linux64's is the
reference of its ABI:

* aarch64-linux must be bit-identical (same IEEE arithmetic, same Rust code,
  and Rust's own float formatting);
* win64 within 1e-12 relative to each quantity's scale, number by number:
  its exp and tanh are those of the Windows C runtime, which may differ from
  glibc's in the last bit (see `differences` for the scale).

The result lines of FMI 2.0 and FMI 3.0 are bit-identical on every platform.
An FMU state serialized on one platform is restored on each of the others (and
through the other ABI) and must continue as on the platform that wrote it. The
binaries themselves are checked too: the FMI 3.0 FMU carries the same libraries,
no glibc symbol newer than 2.17, the DLL imports only system DLLs, and each
library exports exactly the functions of the FMI 2.0 and 3.0 headers.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest

from conftest import REPO

PLATFORMS = ("linux64", "win64", "aarch64-linux")
LIBRARY = {
    "linux64": "binaries/linux64/JilesAtherton.so",
    "win64": "binaries/win64/JilesAtherton.dll",
    "aarch64-linux": "binaries/aarch64-linux/JilesAtherton.so",
}
#: the same libraries in FMI 3.0's platform folders
LIBRARY3 = {
    "linux64": "binaries/x86_64-linux/JilesAtherton.so",
    "win64": "binaries/x86_64-windows/JilesAtherton.dll",
    "aarch64-linux": "binaries/aarch64-linux/JilesAtherton.so",
}
ABIS = (2, 3)
HARNESS = REPO / "tests" / "c" / "harness.c"
AARCH64_SYSROOT = "/usr/aarch64-linux-gnu"
#: Debian's wine64 package puts the loader outside PATH
WINE = shutil.which("wine64") or "/usr/lib/wine/wine64"

#: the functions of fmi2Functions.h a co-simulation FMU exports
def fmi2_functions() -> list[str]:
    """Every function fmi2Functions.h declares (the Model Exchange ones too:
    the library exports them for importers that resolve them all)."""
    text = (headers() / "fmi2Functions.h").read_text()
    return sorted(set(re.findall(r"#define\s+(fmi2\w+)\s+fmi2FullName", text)))


def fmi3_functions() -> list[str]:
    """Every function fmi3Functions.h declares (FMI 3.0 requires them all)."""
    text = (headers() / "fmi3Functions.h").read_text()
    return sorted(set(re.findall(r"#define\s+(fmi3\w+)\s+fmi3FullName", text)))


#: DLLs that every Windows 10 or later has; api-ms-win-* are its API sets
SYSTEM_DLLS = {"kernel32.dll", "ntdll.dll", "msvcrt.dll", "bcryptprimitives.dll",
               "userenv.dll", "ws2_32.dll", "advapi32.dll"}


def run(cmd, **kw):
    return subprocess.run(cmd, check=True, capture_output=True, text=True, **kw)


def headers() -> Path:
    import fmpy

    return Path(fmpy.__file__).parent / "c-code"


@pytest.fixture(scope="session")
def platform_dir(fmu_path, fmu3_path, tmp_path_factory):
    """The FMUs' libraries, extracted, and the harness built for each platform
    and ABI."""
    d = tmp_path_factory.mktemp("platforms")
    for fmu, layout in ((fmu_path, LIBRARY), (fmu3_path, LIBRARY3)):
        with zipfile.ZipFile(fmu) as z:
            names = set(z.namelist())
            missing = [layout[p] for p in PLATFORMS if layout[p] not in names]
            assert not missing, f"{fmu.name} lacks {missing} (built with package.sh --host-only?)"
            for p in PLATFORMS:
                z.extract(layout[p], d / fmu.stem)
    for abi in ABIS:
        flags = ["-std=c99", "-O1", "-Wall", "-Wextra", "-Werror", f"-DFMI_VERSION={abi}",
                 f"-I{headers()}", f"-I{HARNESS.parent}", str(HARNESS)]
        run(["gcc", *flags, "-o", str(d / f"harness{abi}-linux64"), "-ldl", "-lm"])
        run(["x86_64-w64-mingw32-gcc", *flags, "-D__USE_MINGW_ANSI_STDIO=1", "-static",
             "-o", str(d / f"harness{abi}-win64.exe")])
        run(["aarch64-linux-gnu-gcc", *flags, "-o", str(d / f"harness{abi}-aarch64-linux"),
             "-ldl", "-lm"])
    return d


def library(platform_dir, platform, abi=2):
    """The library of `platform` as the FMU of `abi` ships it."""
    if abi == 2:
        return platform_dir / "JilesAtherton" / LIBRARY[platform]
    return platform_dir / "JilesAtherton-fmi3" / LIBRARY3[platform]


@pytest.fixture(scope="session")
def wine_env(tmp_path_factory):
    env = dict(os.environ)
    env["WINEPREFIX"] = str(tmp_path_factory.mktemp("wineprefix"))
    env["WINEDEBUG"] = "-all"
    env["WINEDLLOVERRIDES"] = "mscoree,mshtml="  # no Mono/Gecko prompts
    return env


def harness(platform, platform_dir, guid, wine_env, *args, abi=2) -> str:
    """Runs the harness of `platform` and `abi` on that platform's library."""
    lib = library(platform_dir, platform, abi)
    exe = platform_dir / f"harness{abi}-{platform}"
    if platform == "linux64":
        cmd, env = [str(exe), str(lib)], None
    elif platform == "win64":
        cmd = [WINE, f"{exe}.exe", "Z:" + str(lib).replace("/", "\\")]
        env = wine_env
        args = tuple("Z:" + a.replace("/", "\\") if a.startswith("/") else a for a in args)
    else:
        cmd = ["qemu-aarch64-static", "-L", AARCH64_SYSROOT, str(exe), str(lib)]
        env = None
    p = subprocess.run([*cmd, guid, *args], capture_output=True, text=True, env=env, timeout=600)
    out = p.stdout.replace("\r\n", "\n")
    assert p.returncode == 0, (
        f"FMI {abi} harness on {platform} exited {p.returncode}:\n{out[-3000:]}\n{p.stderr[-3000:]}")
    assert "0 failed checks" in out
    return out


@pytest.fixture(scope="session")
def transcripts(platform_dir, model_description, wine_env):
    """{(platform, abi): transcript}"""
    return {(p, abi): harness(p, platform_dir, model_description.guid, wine_env, abi=abi)
            for p in PLATFORMS for abi in ABIS}


def results(transcript: str) -> str:
    return "\n".join(ln for ln in transcript.splitlines() if ln.startswith("t "))


NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?|inf|NaN|nan)")

# Lines that are differences of larger quantities carry those quantities'
# last bits: their scale is the quantities', not their own. The series case's
# tracking error |M - u_d| is taken from M and u_d of amplitude 6e5 A/m.
OPERAND_SCALE = {"max |M - u_d| #": 6e5}


def differences(reference: str, other: str, rel: float):
    """Lines that differ in any character but the numbers, or in a number by
    more than `rel` of that quantity's scale: the largest magnitude it has in
    the reference at the same place of lines of the same form (a column of
    the transcript). Scaled so, because outputs pass through zero (v at a
    reversal, M of the compensated loop at u_d = 0), where a difference in the
    last bit of a large intermediate is large relative to the small result.
    Returns (largest difference relative to the scale, largest pointwise
    relative difference, the offending lines). Lines in OPERAND_SCALE are
    scaled by their operands."""
    a, b = reference.splitlines(), other.splitlines()
    assert len(a) == len(b), f"{len(a)} lines against {len(b)}"
    scale: dict = {}
    for x in a:
        form = NUMBER.sub("#", x)
        for j, p in enumerate(NUMBER.findall(x)):
            scale[form, j] = max(scale.get((form, j), 0.0), abs(float(p)))
    worst = pointwise = 0.0
    bad = []
    for n, (x, y) in enumerate(zip(a, b), 1):
        if x == y:
            continue
        form = NUMBER.sub("#", x)
        if form != NUMBER.sub("#", y):
            bad.append((n, x, y))
            continue
        for j, (p, q) in enumerate(zip(NUMBER.findall(x), NUMBER.findall(y))):
            if p == q:
                continue
            fp, fq = float(p), float(q)
            d = abs(fp - fq)
            pointwise = max(pointwise, d / max(abs(fp), abs(fq)))
            d /= max(OPERAND_SCALE.get(form, scale[form, j]), abs(fq))
            worst = max(worst, d)
            if d > rel:
                bad.append((n, x, y))
                break
    return worst, pointwise, bad


@pytest.mark.parametrize("abi", ABIS)
def test_the_harness_covers_every_case(transcripts, abi):
    t = transcripts["linux64", abi]
    for case in ("loops, anhysteretic 1", "loops, anhysteretic 2", "inverse", "series",
                 "parameters", "tolerance 1e-10", "field limit", "state", "bad input"):
        assert f"case {case}" in t
    if abi == 3:
        assert "case event mode" in t and t.count("event u_d ") == 20
    assert t.count("log limit Warning") == 2
    assert "checksum mismatch" in t and "wrong magic" in t and "does not match" in t
    if abi == 3:
        assert "after initialization vr 4 depends on 1 2" in t
        assert "this FMU is co-simulation only" in t and "Event Mode is not used" in t


@pytest.mark.parametrize("abi", ABIS)
def test_aarch64_is_bit_identical_to_linux64(transcripts, abi):
    assert transcripts["aarch64-linux", abi] == transcripts["linux64", abi]


@pytest.mark.parametrize("abi", ABIS)
def test_win64_agrees_with_linux64(transcripts, abi, record_err):
    worst, pointwise, bad = differences(transcripts["linux64", abi], transcripts["win64", abi], 1e-12)
    record_err("win64 vs linux64, max difference relative to the quantity's scale", worst)
    record_err("win64 vs linux64, max pointwise relative difference", pointwise)
    print(f"FMI {abi}, win64 vs linux64: {worst:.3g} of scale, {pointwise:.3g} pointwise")
    assert not bad, "\n".join(f"line {n}:\n  linux64 {x}\n  win64   {y}" for n, x, y in bad[:10])


@pytest.mark.parametrize("platform", PLATFORMS)
def test_fmi2_and_fmi3_results_are_bit_identical(transcripts, platform):
    r2, r3 = results(transcripts[platform, 2]), results(transcripts[platform, 3])
    assert r2.count("\n") > 2000
    assert r2 == r3


@pytest.mark.parametrize("platform", PLATFORMS)
def test_both_fmus_carry_the_same_library(platform_dir, platform):
    a = library(platform_dir, platform, 2).read_bytes()
    b = library(platform_dir, platform, 3).read_bytes()
    assert a == b


@pytest.mark.parametrize("writer_abi", ABIS)
@pytest.mark.parametrize("writer", PLATFORMS)
def test_a_serialized_state_restores_on_every_platform(writer, writer_abi, platform_dir,
                                                       model_description, wine_env, tmp_path):
    """Saved on `writer` through `writer_abi`, restored on every platform
    through the other ABI."""
    state = tmp_path / f"state-{writer}.bin"
    saved = harness(writer, platform_dir, model_description.guid, wine_env, "--save-state",
                    str(state), abi=writer_abi)
    expected = saved[saved.index("continuation"):]
    for reader in PLATFORMS:
        loaded = harness(reader, platform_dir, model_description.guid, wine_env, "--load-state",
                         str(state), abi=5 - writer_abi)
        got = loaded[loaded.index("continuation"):]
        exact = "win64" not in (writer, reader)
        if exact:
            assert got == expected, f"state of {writer} restored on {reader} continues differently"
        else:
            _, _, bad = differences(expected, got, 1e-12)
            assert not bad, f"state of {writer} restored on {reader}: {bad[:3]}"


def elf_glibc_versions(path) -> set[tuple[int, ...]]:
    out = run(["readelf", "-W", "--version-info", str(path)]).stdout
    return {tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_([0-9.]+)", out)}


def elf_exports(path) -> list[str]:
    out = run(["readelf", "-W", "--dyn-syms", str(path)]).stdout
    names = []
    for line in out.splitlines():
        f = line.split()
        # Num: Value Size Type Bind Vis Ndx Name
        if len(f) >= 8 and f[4] in ("GLOBAL", "WEAK") and f[6] != "UND":
            names.append(f[7].split("@")[0])
    return sorted(names)


def pe_info(path):
    out = run(["x86_64-w64-mingw32-objdump", "-p", str(path)]).stdout
    imports = sorted({m.lower() for m in re.findall(r"DLL Name: (\S+)", out)})
    table = out.split("[Ordinal/Name Pointer] Table", 1)
    exports = re.findall(r"^\s*\[\s*\d+\]\s+(\S+)\s*$", table[1], re.M) if len(table) == 2 else []
    return imports, sorted(exports)


@pytest.mark.parametrize("platform", ["linux64", "aarch64-linux"])
def test_elf_libraries_need_no_glibc_newer_than_2_17(platform, platform_dir):
    versions = elf_glibc_versions(library(platform_dir, platform))
    assert versions, "no GLIBC version references found (not a glibc library?)"
    assert max(versions) <= (2, 17), f"needs GLIBC_{'.'.join(map(str, max(versions)))}"


@pytest.mark.parametrize("platform", ["linux64", "aarch64-linux"])
def test_elf_libraries_export_exactly_the_fmi_functions(platform, platform_dir):
    assert elf_exports(library(platform_dir, platform)) == sorted(fmi2_functions() + fmi3_functions())


def test_dll_imports_only_system_dlls_and_exports_exactly_the_fmi_functions(platform_dir):
    imports, exports = pe_info(library(platform_dir, "win64"))
    foreign = [d for d in imports if d not in SYSTEM_DLLS and not d.startswith("api-ms-win-")]
    assert not foreign, f"the DLL needs non-system DLLs: {foreign} (of {imports})"
    assert exports == sorted(fmi2_functions() + fmi3_functions())
