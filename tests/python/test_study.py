"""The robustness and sensitivity study (examples/study/, docs/study.md).

Small sizes throughout; shorter signals (250 steps per period) where only the engine is
under test. References that do not come from the engine under test:
* FMPy (the reference driver), for the native driver (bit for bit, on a sample of every part
  of the default study, whole trajectories included);
* the serial run, for the LocalCluster, the killed worker and the resumed runs (bit for bit);
* the analytic Sobol indices of the Ishigami function, through the same sampling, engine,
  store and analysis;
* the main job's own Fig. 5(b) numbers (examples/paper_experiment.py).
"""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import socket
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
EXAMPLES = REPO / "examples"
sys.path.insert(0, str(EXAMPLES))

from study import cli, designs, native  # noqa: E402
from study import sobol as sb  # noqa: E402
from study.engine import (DaskEngine, SerialEngine, evaluate_batch, run_part,  # noqa: E402
                          worker_drivers, worker_extractions)
from study.run import fmu_model, part_designs, run_design  # noqa: E402
from study.signals import time_axis, waveform  # noqa: E402
from study.simulate import install_fmu  # noqa: E402
from study.store import PartStore  # noqa: E402

SMALL = ["--steps-per-period", "250", "--no-progress"]


def make_cfg(fmu_path, out, *args):
    return cli.config(["--fmu", str(fmu_path), "--out", str(out), *SMALL, *args])


def small_design(cfg):
    """A mismatch design of 2 signals x 2 parameters x 3 offsets + the Fig. 5(b) pairs."""
    return designs.mismatch(cfg.nominal, ("a", "Ms"), -0.2, 0.2, 3,
                            (("triangle", 6.5e5), ("sine", 3e5)))


@pytest.fixture(scope="module")
def cluster2(fmu_path):
    """A 2-process LocalCluster engine with the FMU installed, shared by this module."""
    cfg = make_cfg(fmu_path, "unused")
    with DaskEngine(cfg.fmu_data, workers=2) as engine:
        yield engine


def assert_same(a: pd.DataFrame, b: pd.DataFrame):
    pd.testing.assert_frame_equal(a, b, check_exact=True)


# ------------------------------------------------------------------------ determinism
def serial_reference(cfg, tmp_path, design, name="ref"):
    model = fmu_model(cfg)
    store = PartStore(str(tmp_path / name), "p", model.describe(), design, model.inputs)
    return run_part(SerialEngine(cfg.fmu_data), store, model, design, 4)


def test_local_cluster_equals_serial_bit_for_bit(fmu_path, tmp_path, cluster2):
    cfg = make_cfg(fmu_path, tmp_path)
    design = small_design(cfg)
    model = fmu_model(cfg)
    ref = serial_reference(cfg, tmp_path, design)
    store = PartStore(str(tmp_path / "dask"), "p", model.describe(), design, model.inputs)
    got = run_part(cluster2, store, model, design, 3)
    assert_same(got, ref)
    assert np.all(np.isfinite(ref.to_numpy(dtype=float)))
    assert ref["max_err"].max() > 1.0  # the mismatched cases do have errors
    # the FMU went to each worker process as bytes and was extracted there once
    ext = cluster2.client.run(worker_extractions)
    assert len(ext) == 2
    dirs = set()
    for per_worker in ext.values():
        ((count, where),) = per_worker.values()
        assert count == 1
        dirs.add(where)
    assert len(dirs) == 2 and str(fmu_path.parent) not in "".join(dirs)
    # the native driver too: each worker loaded the client's copy from its own directory
    assert_shipped_driver(cluster2.client)


def assert_shipped_driver(client):
    """Every worker ran the client's native driver, loaded from the copy in its own local
    directory (not from an installed module)."""
    loaded = client.run(worker_drivers)
    where = client.run(lambda dask_worker: dask_worker.local_directory)
    assert loaded and set(loaded) == set(where)
    for worker, modules in loaded.items():
        ((sha, path),) = modules.items()
        assert sha == native.installed_sha()
        assert path.startswith(where[worker] + os.sep), (path, where[worker])


def test_existing_cluster_by_address_without_the_repository(fmu_path, tmp_path):
    """--scheduler ADDRESS: a scheduler and a worker started as their own processes, in a
    folder of their own and without this repository on their Python path (so the study's
    code and the FMU must travel to them), give the serial numbers bit for bit."""
    port = free_port()
    bindir = Path(sys.executable).parent
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    where = tmp_path / "cluster"
    where.mkdir()
    procs = []
    try:
        procs.append(subprocess.Popen(
            [str(bindir / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
             "--dashboard-address", ":0"], cwd=where, env=env,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        procs.append(subprocess.Popen(
            [str(bindir / "dask"), "worker", f"tcp://127.0.0.1:{port}", "--nworkers", "1",
             "--nthreads", "1", "--dashboard-address", ":0", "--local-directory", str(where)],
            cwd=where, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        cfg = make_cfg(fmu_path, tmp_path)
        design = small_design(cfg)
        model = fmu_model(cfg)
        ref = serial_reference(cfg, tmp_path, design)
        with DaskEngine(cfg.fmu_data, scheduler=f"tcp://127.0.0.1:{port}",
                        connect_timeout=30) as engine:
            deadline = time.monotonic() + 30
            while not engine.client.nthreads() and time.monotonic() < deadline:
                time.sleep(0.2)
            assert engine.client.nthreads(), "the worker did not join the scheduler"
            store = PartStore(str(tmp_path / "ext"), "p", model.describe(), design, model.inputs)
            got = run_part(engine, store, model, design, 4)
            paths = engine.client.run(lambda: list(sys.path))
            assert_shipped_driver(engine.client)
        assert_same(got, ref)
        (path,) = paths.values()
        assert str(EXAMPLES) not in path and str(REPO) not in path
    finally:
        for p in reversed(procs):
            p.terminate()
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


# ------------------------------------------------------------------------ killed worker
class KillOnce:
    """Wraps the model: the first attempt at the batch holding sample `victim` kills its own
    worker process (SIGKILL) in the middle of the batch; later attempts run normally."""

    def __init__(self, model, victim: int, flag: str):
        self.model, self.victim, self.flag = model, victim, flag
        self.inputs = model.inputs

    def describe(self):
        return self.model.describe()

    def __call__(self, design):
        if self.victim in design.index and not os.path.exists(self.flag):
            first = self.model(design.iloc[:1])  # part of the batch done
            Path(self.flag).write_text(str(os.getpid()))
            os.kill(os.getpid(), signal.SIGKILL)
            return first
        return self.model(design)


def test_worker_killed_mid_run_study_completes_each_sample_once(fmu_path, tmp_path):
    cfg = make_cfg(fmu_path, tmp_path)
    design = small_design(cfg)
    model = fmu_model(cfg)
    ref = serial_reference(cfg, tmp_path, design)
    flag = tmp_path / "killed"
    victim = len(design) // 2
    with DaskEngine(cfg.fmu_data, workers=2) as engine:
        before = set(engine.client.run(os.getpid).values())
        store = PartStore(str(tmp_path / "dask"), "p", model.describe(), design, model.inputs)
        got = run_part(engine, store, KillOnce(model, victim, str(flag)), design, 3)
        killed = int(flag.read_text())
        assert killed in before
        # the nanny replaced the dead worker; it got the FMU from the plugin, extracted once
        deadline = time.monotonic() + 30
        while len(engine.client.nthreads()) < 2 and time.monotonic() < deadline:
            time.sleep(0.2)
        after = set(engine.client.run(os.getpid).values())
        assert killed not in after and len(after) == 2
        assert all(c == 1 for per in engine.client.run(worker_extractions).values()
                   for c, _ in per.values())
    assert store.pending(3) == [] and store.n_done() == len(design)
    assert_same(got, ref)  # every sample exactly once (load checks), the same numbers


# ------------------------------------------------------------------------ interrupt, resume
class Interrupt(Exception):
    pass


def test_interrupt_and_resume_in_process(fmu_path, tmp_path):
    cfg = make_cfg(fmu_path, tmp_path)
    design = small_design(cfg)
    model = fmu_model(cfg)
    ref = serial_reference(cfg, tmp_path, design)
    seen = []

    def stop_after_three(start, stop):
        seen.append((start, stop))
        if len(seen) == 3:
            raise Interrupt

    out = tmp_path / "run"
    cfg.out, cfg.batch_size = str(out), 3
    with pytest.raises(Interrupt):
        run_design(cfg, SerialEngine(cfg.fmu_data), "p", model, design, stop_after_three)
    store = PartStore(str(out), "p", model.describe(), design, model.inputs)
    assert store.done() == seen  # what was reported done is on disk, nothing else
    df, stats = run_design(cfg, SerialEngine(cfg.fmu_data), "p", model, design)
    done3 = sum(b - a for a, b in seen)
    assert (stats["reused"], stats["computed"]) == (done3, len(design) - done3)
    assert_same(df[ref.columns], ref)
    # a third run computes nothing
    _, stats = run_design(cfg, SerialEngine(cfg.fmu_data), "p", model, design)
    assert stats["computed"] == 0


def test_cli_interrupted_on_local_cluster_resumes_serially(fmu_path, tmp_path):
    """The real command on a 2-worker LocalCluster, stopped by SIGINT after its first
    batches; the same command with --serial finishes it: no duplicates, no gaps, and the same
    numbers as one uninterrupted serial run."""
    # full-length signals and many small batches, so that the run is still going when the
    # signal arrives
    points = 101
    args = ["--fmu", str(fmu_path), "--no-progress", "--parts", "mismatch", "--mismatch-params",
            "Ms,a,k", "--mismatch-points", str(points), "--mismatch-signals",
            "triangle:6.5e5,sine:0.5Ms", "--batch-size", "2"]
    env = dict(os.environ, PYTHONPATH=str(EXAMPLES))
    out = tmp_path / "interrupted"
    # SIGINT at its default in the child whatever this process inherited (a shell's background
    # job starts with it ignored, and Python then installs no KeyboardInterrupt for it)
    proc = subprocess.Popen([sys.executable, "-m", "study", *args, "--workers", "2",
                             "--out", str(out)], env=env, cwd=REPO,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    runs = out / "runs"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and proc.poll() is None:
        batches = list(runs.glob("*/batch-*.parquet")) if runs.exists() else []
        if len(batches) >= 3:
            break
        time.sleep(0.01)
    assert proc.poll() is None, "the study finished before it could be interrupted"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "resumes" in err
    (part_dir,) = runs.iterdir()
    n_before = len(list(part_dir.glob("batch-*.parquet")))
    total = 3 * points * 2 + 2 * 2
    assert 3 <= n_before < total // 2

    resumed = subprocess.run([sys.executable, "-m", "study", *args, "--serial", "--out",
                              str(out)], env=env, cwd=REPO, capture_output=True, text=True,
                             timeout=120)
    assert resumed.returncode == 0, resumed.stderr
    cfg = cli.config([*args, "--out", str(tmp_path / "once")])
    d = designs.mismatch(cfg.nominal, cfg.mismatch_params, *cfg.mismatch_range,
                         cfg.mismatch_points, cfg.mismatch_signals)
    once, _ = run_design(cfg, SerialEngine(cfg.fmu_data), "mismatch", fmu_model(cfg), d)
    a = pd.read_parquet(out / "mismatch.parquet").set_index("sample")
    assert list(a.index) == list(range(total))
    cols = ["offset", *fmu_model(cfg).inputs, "max_err", "rms_err", "peak_v", "limited",
            "saturated"]
    assert_same(a[cols], once[cols])
    # the resumed run reused exactly the batches the interrupted one had written
    line = [x for x in resumed.stdout.splitlines() if x.strip().startswith("mismatch")][0]
    reused = int(line.split("simulations,")[1].split("from")[0])
    assert reused == 2 * n_before


# ------------------------------------------------------------------------ Sobol, Ishigami
def test_ishigami_indices_through_the_pipeline_match_analytic(tmp_path, cluster2):
    model = sb.IshigamiModel()
    prob = sb.ISHIGAMI_PROBLEM
    X = sb.sample(prob, 4096, seed=0)
    design = pd.DataFrame(X, columns=prob["names"])
    store = PartStore(str(tmp_path), "ishigami", model.describe(), design, model.inputs)
    res = run_part(cluster2, store, model, design, 2048)
    ind = sb.analyze(prob, res["y"].to_numpy(), seed=0)
    # the bootstrap is seeded: the same outputs give the same intervals
    assert_same(sb.analyze(prob, res["y"].to_numpy(), seed=0), ind)
    exact = model.analytic()
    for name in prob["names"]:
        for idx in ("S1", "ST"):
            est, conf, true = ind.loc[name, idx], ind.loc[name, f"{idx}_conf"], exact.loc[name, idx]
            assert abs(est - true) <= conf, f"{idx}({name}) = {est:.4f} +- {conf:.4f}, exact {true:.4f}"
            assert conf < 0.05
    # the analytic values themselves (Saltelli et al.): S1 = 0.3139, 0.4424, 0
    assert exact["S1"].round(4).tolist() == [0.3139, 0.4424, 0.0]
    assert exact["ST"].round(4).tolist() == [0.5576, 0.4424, 0.2437]


# ------------------------------------------------------------------------ the main job
@pytest.fixture(scope="module")
def main_job(fmu_path, tmp_path_factory):
    """The main job's own Fig. 5 and Fig. 6 rows: {case: (max %, RMS %)}."""
    import paper_experiment as pe
    from fmu_instance import FmuFile

    out = str(tmp_path_factory.mktemp("main-job"))
    fmu = FmuFile(str(fmu_path))
    try:
        rows, _ = pe.fig5_compensation(fmu, out)
        rows += pe.fig6_field_limits(fmu, out)
    finally:
        fmu.cleanup()
    return {r.case: (r.max_err, r.rms_err) for r in rows}


def test_fig5b_value_equals_main_job(fmu_path, tmp_path, main_job):
    """The study's k, a +-10 % cases (at full resolution, after other simulations in the same
    process, so with reused FMU instances) equal the main job's Fig. 5(b) bit for bit."""
    main = main_job
    cfg = cli.config(["--fmu", str(fmu_path), "--out", str(tmp_path), "--no-progress",
                      "--parts", "mismatch", "--mismatch-params", "k", "--mismatch-points", "3",
                      "--mismatch-signals", "triangle:6.5e5"])
    d = designs.mismatch(cfg.nominal, cfg.mismatch_params, *cfg.mismatch_range,
                         cfg.mismatch_points, cfg.mismatch_signals)
    df, _ = run_design(cfg, SerialEngine(cfg.fmu_data), "mismatch", fmu_model(cfg), d)
    pair = df[df["param"] == "k+a"].set_index("offset")
    assert (pair.loc[0.1, "max_err"], pair.loc[0.1, "rms_err"]) == main["(b) actuator k, a +10%"]
    assert (pair.loc[-0.1, "max_err"], pair.loc[-0.1, "rms_err"]) == main["(b) actuator k, a -10%"]
    assert 5 < pair.loc[0.1, "max_err"] < 7  # "about 6 %"
    exact = df[(df["param"] == "k") & (df["offset"] == 0.0)]
    assert exact["max_err"].iloc[0] < 1e-5  # nominal actuator: exact compensation


def test_amplifier_cases_equal_main_job_fig6(fmu_path, main_job):
    """The envelope's simulation (exact actuator behind the amplifier) at the main job's three
    Fig. 6 cases gives its numbers bit for bit."""
    cfg = cli.config(["--fmu", str(fmu_path), "--no-progress"])
    inf = float("inf")
    rows = [dict(cfg.nominal, wave=w, amp=A, freq=1.0, amp_limit=1.3e5, amp_slew=2.0e6)
            for w, A in ((0, 6.5e5), (0, 5e5), (1, 5e5))]
    SerialEngine(cfg.fmu_data)
    res = fmu_model(cfg)(pd.DataFrame(rows))
    cases = ["(i) full u_d, A = 6.5e+05", "(ii) smaller u_d, A = 5e+05",
             "(iii) smaller, smooth u_d, A = 5e+05"]
    for i, case in enumerate(cases):
        assert (res["max_err"][i], res["rms_err"][i]) == main_job[case], case
    # the amplifier limits both triangles, and not the smooth sine (the paper's point)
    assert res["limited"][0] > 0 and res["limited"][1] > 0 and res["limited"][2] == 0
    # and without the amplifier the same chain is exact
    free = fmu_model(cfg)(pd.DataFrame(rows).assign(amp_limit=inf, amp_slew=inf))
    assert free["max_err"].max() < 1e-5


# ------------------------------------------------------------------------ dynamic, temperature
@pytest.fixture(scope="module")
def main_job_fig8(fmu_path, tmp_path_factory):
    """The main job's own fig8 rows: {case: (max %, RMS %)}."""
    import paper_experiment as pe
    from fmu_instance import FmuFile

    out = str(tmp_path_factory.mktemp("main-job-fig8"))
    fmu = FmuFile(str(fmu_path))
    try:
        rows = pe.fig8_dynamic(fmu, out)
    finally:
        fmu.cleanup()
    return {r.case: (r.max_err, r.rms_err) for r in rows}


def test_dynamic_mismatch_equals_main_job_fig8(fmu_path, tmp_path, main_job_fig8):
    """At the main job's fig8 settings (its actuator's dynamic field, triangle of 6.5e5 A/m,
    1000 steps per period, 2 periods, 1, 100 and 1000 Hz) the study's sigma curve at +0 % is
    the main job's dynamic compensator bit for bit, and with --compensator sigma=0,k_exc=0
    its static compensator."""
    import paper_experiment as pe

    dyn = ",".join(f"{k}={v!r}" for k, v in pe.DYNAMIC.items())
    base = ["--fmu", str(fmu_path), "--no-progress", "--parts", "mismatch", "--nominal", dyn,
            "--mismatch-params", "sigma", "--mismatch-points", "3",
            "--mismatch-freqs", ",".join(f"{f:g}" for f in pe.FREQUENCIES),
            "--mismatch-signals", f"triangle:{pe.UD_AMPLITUDE!r}"]

    def sigma_curve(*extra, out):
        cfg = cli.config([*base, *extra, "--out", str(tmp_path / out)])
        assert (cfg.timing.steps_per_period, cfg.timing.periods) == (pe.STEPS_PER_PERIOD, 2.0)
        assert {k: cfg.nominal[k] for k in pe.DYNAMIC} == pe.DYNAMIC
        d = part_designs(cfg)["mismatch"]
        df, _ = run_design(cfg, SerialEngine(cfg.fmu_data), "mismatch", fmu_model(cfg), d)
        return df[df["param"] == "sigma"]

    dynamic = sigma_curve(out="dynamic")
    static = sigma_curve("--compensator", "sigma=0,k_exc=0", out="static")
    errors = {}
    for f in pe.FREQUENCIES:
        for curve, case in ((dynamic, "dynamic compensator"), (static, "static compensator")):
            at = curve[(curve["freq"] == f) & (curve["offset"] == 0.0)]
            assert len(at) == 1
            errors[f, case] = (at["max_err"].iloc[0], at["rms_err"].iloc[0])
            assert errors[f, case] == main_job_fig8[f"{f:g} Hz, {case}"], (f, case)
    # the static compensator falls behind with the frequency, to several % at 1000 Hz; the
    # one with the actuator's dynamic field is exact at 1 Hz
    static_max = [errors[f, "static compensator"][0] for f in pe.FREQUENCIES]
    assert static_max == sorted(static_max) and static_max[-1] > 3.0
    assert errors[1.0, "dynamic compensator"][0] < 0.01
    # a sigma error matters more at 1000 Hz than at 1 Hz
    off = dynamic[dynamic["offset"] == 0.3].set_index("freq")["max_err"]
    assert off[1000.0] - errors[1000.0, "dynamic compensator"][0] > 0.5
    assert off[1.0] - errors[1.0, "dynamic compensator"][0] < 0.01


def mismatch_of(cfg):
    d = part_designs(cfg)["mismatch"]
    df, _ = run_design(cfg, SerialEngine(cfg.fmu_data), "mismatch", fmu_model(cfg), d)
    return df


def test_temperature_sweep_of_zero_coefficients_costs_nothing(fmu_path, tmp_path):
    """With every temperature coefficient 0, the actuator at T_ref + dT (the input T set to
    it) tracks exactly as the actuator at T_ref, bit for bit, and as the chain without any
    temperature."""
    cfg = make_cfg(fmu_path, tmp_path / "a", "--parts", "mismatch", "--mismatch-params", "dT,k",
                   "--mismatch-dT=-40:60", "--mismatch-points", "5",
                   "--mismatch-signals", "triangle:6.5e5")
    assert cfg.temperature and "dT" in fmu_model(cfg).inputs
    df = mismatch_of(cfg)
    sweep = df[df["param"] == "dT"]
    assert sorted(sweep["offset"]) == [-40.0, -15.0, 10.0, 35.0, 60.0]
    plain = mismatch_of(make_cfg(fmu_path, tmp_path / "b", "--parts", "mismatch",
                                 "--mismatch-params", "k", "--mismatch-points", "3",
                                 "--mismatch-signals", "triangle:6.5e5"))
    exact = plain[(plain["param"] == "k") & (plain["offset"] == 0.0)]
    assert exact["max_err"].iloc[0] < 1e-5
    for col in ("max_err", "rms_err"):
        assert (sweep[col] == exact[col].iloc[0]).all(), col


def test_temperature_sweep_is_the_parameters_at_that_temperature(fmu_path, tmp_path):
    """Ms_T = -1/1024 per K about T_ref = 300 K: the actuator at dT = +-8 K has Ms off by
    -+1/128 (exact in binary), the same chain as the Ms mismatch of -+0.78125 % run in the
    same study (compensator at T_ref)."""
    cfg = make_cfg(fmu_path, tmp_path, "--parts", "mismatch", "--nominal",
                   f"T_ref=300,Ms_T={-1 / 1024!r}", "--mismatch-params", "dT,Ms",
                   "--mismatch-dT=-8:8", "--mismatch-range=-0.78125:0.78125",
                   "--mismatch-points", "3", "--mismatch-signals", "triangle:6.5e5,sine:0.5Ms")
    df = mismatch_of(cfg)
    for signal, g in df.groupby("signal"):
        by = {(p, o): r for p, o, r in zip(g["param"], g["offset"], g.itertuples())}
        for dT, off in ((8.0, -0.0078125), (-8.0, 0.0078125)):
            t, m = by["dT", dT], by["Ms", off]
            assert m.max_err > 0.5
            assert (t.max_err, t.rms_err) == (m.max_err, m.rms_err), (signal, dT)
        assert by["dT", 0.0].max_err == by["Ms", 0.0].max_err < 1e-5


def test_results_key_has_the_new_parameters(fmu_path, tmp_path):
    """The stored results' key (the model's description and the design's columns) changes
    with every new nominal value, with the compensator's own values and the geometry, which
    are no columns of the design; a resumed run with another one reuses nothing. The default
    study's description is the one it always had."""
    default = fmu_model(make_cfg(fmu_path, tmp_path))
    assert default.describe() == dict(model="fmu", fmu_sha256=default.fmu_sha,
                                      nominal=dict(Ms=7.65e5, a=1.5e5, alpha=0.032, k=5000.0,
                                                   c=0.18),
                                      curve="Ising", steps_per_period=250, periods=2.0)
    assert default.inputs == ("Ms", "a", "alpha", "k", "c", "wave", "amp", "freq",
                              "amp_limit", "amp_slew")
    common = ["--parts", "mismatch", "--mismatch-params", "sigma", "--mismatch-points", "3",
              "--mismatch-signals", "triangle:6.5e5", "--mismatch-freqs", "100"]
    variants = [["--nominal", "sigma=1.7e6,d=3.2e-3"], ["--nominal", "sigma=1.6e6,d=3.2e-3"],
                ["--nominal", "sigma=1.7e6,d=3.2e-3,geometry=rod"],
                ["--nominal", "sigma=1.7e6,d=3.2e-3", "--compensator", "sigma=0"],
                ["--nominal", "sigma=1.7e6,d=3.2e-3,k_exc_T=1e-3"],
                ["--nominal", "sigma=1.7e6,d=3.2e-3,tau=1e-4,epsilon=120"]]
    keys, out = [], tmp_path / "runs"
    for args in variants:
        cfg = make_cfg(fmu_path, out, *common, *args)
        model, design = fmu_model(cfg), part_designs(cfg)["mismatch"]
        keys.append(PartStore(str(out), "mismatch", model.describe(), design, model.inputs).key)
        _, stats = run_design(cfg, SerialEngine(cfg.fmu_data), "mismatch", model, design)
        assert stats["reused"] == 0
        _, stats = run_design(cfg, SerialEngine(cfg.fmu_data), "mismatch", model, design)
        assert stats["computed"] == 0  # the same arguments find their results
    assert len(set(keys)) == len(variants)


def test_parameter_file_with_dynamic_and_temperature_keys(fmu_path, tmp_path):
    """A parameter file may give the new parameters under the FMU's names (geometry by item
    name or number, drive only "field"); --nominal overrides the file's values."""
    good = dict(Ms=7.65e5, a=1.5e5, alpha=0.032, k=5000, c=0.18, anhysteretic="Langevin",
                sigma=1.7e6, d=3.2e-3, k_exc=20, epsilon=120, tau=1e-4, geometry="rod",
                T_ref=300, Ms_T=-1e-3, k_exc_T=2e-3, drive="field")
    path = write(tmp_path / "dyn.json", json.dumps(good))
    cfg = make_cfg(fmu_path, tmp_path, "--params", path, "--parts", "envelope")
    assert cfg.curve == "Langevin" and cfg.geometry == "rod" and cfg.temperature
    assert cfg.nominal == {k: float(v) for k, v in good.items()
                           if k not in ("anhysteretic", "geometry", "drive")}
    by_number = write(tmp_path / "num.json", json.dumps(dict(good, geometry=2, drive=1)))
    assert make_cfg(fmu_path, tmp_path, "--params", by_number).geometry == "rod"
    cfg = make_cfg(fmu_path, tmp_path, "--params", path, "--nominal",
                   "sigma=1e6,geometry=lamination")
    assert cfg.nominal["sigma"] == 1e6 and cfg.geometry == "lamination"
    assert cfg.params_source == f"{path} with --nominal sigma=1e+06,geometry=lamination"


def test_defaults_and_value_references_are_the_model_descriptions(fmu_path):
    """The study's start values of the new parameters and the geometry's items are the model
    description's (read here with ElementTree from the FMU), and both drivers set the new
    variables at the description's value references, with the items' values."""
    import xml.etree.ElementTree as ET

    from study import params

    with zipfile.ZipFile(fmu_path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    xml = {}
    for v in root.iter("ScalarVariable"):
        (typ,) = list(v)
        xml[v.get("name")] = (int(v.get("valueReference")), typ.tag, typ.get("start"))
    items = {t.get("name"): [(i.get("name"), int(i.get("value"))) for i in t.iter("Item")]
             for t in root.iter("SimpleType")}
    for name, value in params.DEFAULTS.items():
        assert float(xml[name][2]) == value, name
    assert [n for n, _ in items["EddyGeometry"]] == list(params.GEOMETRIES)
    cfg = cli.config(["--fmu", str(fmu_path), "--no-progress"])
    runner = install_fmu(cfg.fmu_data)
    names = [*params.DYNAMIC, *params.TEMPERATURE, "T", "geometry"]
    for setter, vrs, these in runner.settings(names):
        assert setter == ("Real" if these != ["geometry"] else "Integer")
        assert vrs == [xml[n][0] for n in these]
    assert sorted(n for _, _, these in runner.settings(names) for n in these) == sorted(names)
    for name, value in items["EddyGeometry"]:
        assert runner.item("geometry", name) == value
    assert [runner.item("anhysteretic", c) for c in params.CURVES] == [
        dict(items["Anhysteretic"])[c] for c in params.CURVES]
    with pytest.raises(ValueError, match="geometry has no item 'hexagon'"):
        runner.item("geometry", "hexagon")


# ------------------------------------------------------------------------ the two drivers
def both_drivers(cfg):
    base = fmu_model(cfg)
    return (dataclasses.replace(base, driver="fmpy", driver_sha=None),
            dataclasses.replace(base, driver="native", driver_sha=native.installed_sha()))


def test_native_driver_is_the_default_and_fmpy_an_option(fmu_path, tmp_path):
    cfg = make_cfg(fmu_path, tmp_path)
    assert cfg.driver == "native" and fmu_model(cfg).driver == "native"
    assert fmu_model(cfg).driver_sha == native.installed_sha() is not None
    fmpy = make_cfg(fmu_path, tmp_path, "--driver", "fmpy")
    assert fmpy.driver == "fmpy" and fmu_model(fmpy).driver_sha is None
    # the driver is no part of the stored results' key: both give the same results
    assert fmu_model(cfg).describe() == fmu_model(fmpy).describe()


def test_drivers_equal_bit_for_bit_on_a_sample_of_every_part(fmu_path):
    """Every 512th simulation of each part of the default study (full resolution, a batch
    per part): the native driver's outputs equal FMPy's bit for bit. The sample has the
    amplifier's limits at work and mismatched actuators with errors of several %."""
    cfg = cli.config(["--fmu", str(fmu_path), "--no-progress"])
    parts = part_designs(cfg)
    assert set(parts) == set(cli.PARTS)
    fmpy, nat = both_drivers(cfg)
    SerialEngine(cfg.fmu_data)
    cols = list(fmpy.inputs)
    for part, design in parts.items():
        sample = design.iloc[::512] if part == "sobol" else design.iloc[::12]
        ref = fmpy(sample[cols])
        got = nat(sample[cols])
        assert_same(got, ref)
        assert len(got) >= 40 and np.all(np.isfinite(got.to_numpy(dtype=float)))
        if part == "envelope":
            assert (got["limited"] > 0).any() and (got["limited"] == 0).any()
        else:
            assert got["max_err"].max() > 1.0


def trajectory_cases(nominal):
    """(compensator, actuator, wave, amplitude, frequency, amp_limit, amp_slew): mismatched,
    both curves, a compensator at a low v_max (saturated steps), the amplifier's limits;
    every instance also sets a Boolean (series, at its start value false); all of one
    length, with different step sizes."""
    inf = float("inf")
    ising = {**nominal, "anhysteretic": 1, "v_max": 1e6, "series": False}
    langevin = dict(ising, anhysteretic=2)
    off = dict(ising, k=nominal["k"] * 1.1, a=nominal["a"] * 1.1)
    low = dict(ising, v_max=1.2e5)
    return [
        (ising, off, "triangle", 6.5e5, 1.0, inf, inf),
        (langevin, dict(langevin, Ms=nominal["Ms"] * 0.95), "sine", 3e5, 2.5, inf, inf),
        (low, ising, "triangle", 6.5e5, 1.0, inf, inf),
        (ising, ising, "triangle", 5e5, 4.0, 1.3e5, 2e6),
        (ising, off, "sine", 6e5, 0.1, 1.3e5, 2e6),
    ]


def test_drivers_equal_trajectories_bit_for_bit(fmu_path):
    """The whole trajectories v, H, u and the saturated steps of FMPy's run and the native
    batch, simulation by simulation, including parameters beyond the study's five (v_max, a
    Real; series, a Boolean) that the native code knows nothing of."""
    cfg = cli.config(["--fmu", str(fmu_path), "--no-progress"])
    runner = install_fmu(cfg.fmu_data)
    cases = trajectory_cases(cfg.nominal)
    uds, steps = [], []
    refs = []
    for comp, act, wave, A, f, lim, slew in cases:
        ud = waveform(wave, time_axis(f, cfg.timing), A, f)
        step = cfg.timing.step(f)
        uds.append(ud)
        steps.append(step)
        refs.append(runner.run(comp, act, ud, step, lim, slew))
    got = runner.run_batch([c[0] for c in cases], [c[1] for c in cases], np.array(uds),
                           np.array(steps), np.array([c[5] for c in cases]),
                           np.array([c[6] for c in cases]), native.installed_sha())
    for i, ref in enumerate(refs):
        for k in ("v", "H", "u"):
            assert got[k][i].tobytes() == ref[k].tobytes(), (i, k)
        assert got["saturated"][i] == ref["saturated"], i
    assert refs[2]["saturated"] > 0  # v_max was set: the compensator saturates
    assert refs[0]["saturated"] == 0
    assert np.any(refs[3]["H"] != refs[3]["v"])  # the amplifier limits


def test_drivers_equal_bit_for_bit_with_the_dynamic_field_and_the_temperature(fmu_path):
    """A sample of every part with the new columns (the dynamic field's parameters, a
    temperature coefficient, dT, the geometry, a compensator of its own, 1 Hz to 1 kHz): the
    native driver's outputs equal FMPy's bit for bit."""
    cfg = cli.config([
        "--fmu", str(fmu_path), "--no-progress", "--nominal",
        "sigma=1.7e6,d=3.2e-3,k_exc=20,tau=1e-4,epsilon=120,Ms_T=-1e-3,sigma_T=4e-3,"
        "geometry=rod", "--compensator", "k_exc=15", "--mismatch-params", "sigma,d,tau,dT",
        "--mismatch-points", "5", "--mismatch-freqs", "1,100,1000", "--mismatch-signals",
        "triangle:6.5e5,sine:0.5Ms", "--sobol-params", "sigma,k_exc,epsilon,Ms_T,dT",
        "--range=dT=-20:20", "--sobol-n", "8", "--sobol-freqs", "1,300",
        "--envelope-freqs", "1,100,1000", "--envelope-amplitudes", "0.3,0.6"])
    assert cfg.temperature and cfg.geometry == "rod"
    fmpy, nat = both_drivers(cfg)
    SerialEngine(cfg.fmu_data)
    cols = list(fmpy.inputs)
    assert {"sigma", "d", "k_exc", "tau", "epsilon", "Ms_T", "sigma_T", "T_ref", "dT"} <= set(cols)
    for part, design in part_designs(cfg).items():
        sample = design if part == "envelope" else design.iloc[::4]
        got = nat(sample[cols])
        assert_same(got, fmpy(sample[cols]))
        assert len(got) >= 6 and np.all(np.isfinite(got.to_numpy(dtype=float)))
        assert sample["freq"].nunique() > 1
        if part != "envelope":
            assert sample["dT"].abs().max() > 0 and got["max_err"].max() > 0.5


def test_drivers_equal_trajectories_with_the_dynamic_field_and_the_temperature(fmu_path):
    """Whole trajectories, FMPy against the native batch: the dynamic field (with the
    relaxation, for a rod), the actuator's temperature input T away from T_ref, the
    compensator static or dynamic, at 1 Hz to 1 kHz."""
    cfg = cli.config(["--fmu", str(fmu_path), "--no-progress"])
    runner = install_fmu(cfg.fmu_data)
    inf = float("inf")
    base = {**cfg.nominal, "anhysteretic": 1, "geometry": 1, "sigma": 1.7e6, "d": 3.2e-3,
            "k_exc": 20.0, "epsilon": 0.0, "tau": 0.0, "T_ref": 300.0, "Ms_T": -1e-3,
            "sigma_T": 4e-3, "T": 300.0}
    static = dict(base, sigma=0.0, k_exc=0.0)
    rod = dict(base, geometry=2, tau=1e-4, epsilon=120.0)
    cases = [(base, dict(base, T=320.0), "triangle", 6.5e5, 100.0, inf, inf),
             (static, dict(base, sigma=1.9e6), "triangle", 6.5e5, 1000.0, inf, inf),
             (rod, dict(rod, T=290.0, k_exc=25.0), "sine", 4e5, 50.0, inf, inf),
             (base, dict(base, T=310.0), "sine", 5e5, 1.0, 1.3e5, 2e6)]
    uds, steps, refs = [], [], []
    for comp, act, wave, A, f, lim, slew in cases:
        ud = waveform(wave, time_axis(f, cfg.timing), A, f)
        uds.append(ud)
        steps.append(cfg.timing.step(f))
        refs.append(runner.run(comp, act, ud, steps[-1], lim, slew))
    got = runner.run_batch([c[0] for c in cases], [c[1] for c in cases], np.array(uds),
                           np.array(steps), np.array([c[5] for c in cases]),
                           np.array([c[6] for c in cases]), native.installed_sha())
    for i, ref in enumerate(refs):
        for k in ("v", "H", "u"):
            assert got[k][i].tobytes() == ref[k].tobytes(), (i, k)
        assert got["saturated"][i] == ref["saturated"], i
    # the temperature and the dynamic field act: the errors are not the exact chain's
    for ref, (_, _, _, A, _, _, _), ud in zip(refs, cases, uds):
        assert np.max(np.abs(ref["u"] - ud)) / A > 1e-3


def test_native_driver_errors_are_clear_exceptions(fmu_path, tmp_path):
    """A library that cannot be loaded, one without the FMI functions, a wrong GUID, a
    parameter or an input the FMU refuses, an unknown variable, arrays of the wrong size:
    each raises a Python exception that says what is wrong, with the FMU's own message where
    it logged one; the process goes on, and the chain works again afterwards."""
    import ctypes.util

    mod = native.module_for(None)
    cfg = cli.config(["--fmu", str(fmu_path), "--no-progress"])
    runner = install_fmu(cfg.fmu_data)
    with pytest.raises(mod.LibraryError, match=r"cannot load the FMU's library .*none\.so"):
        mod.Chain(str(tmp_path / "none.so"), runner.md.guid, runner.resource_uri)
    text = tmp_path / "text.so"
    text.write_text("not a library")
    with pytest.raises(mod.LibraryError, match=r"cannot load the FMU's library .*text\.so"):
        mod.Chain(str(text), runner.md.guid, runner.resource_uri)
    with pytest.raises(mod.LibraryError, match=r"lacks the FMI 2.0 function\(s\) "
                       r"fmi2GetTypesPlatform, .*fmi2DoStep"):
        mod.Chain(ctypes.util.find_library("m"), runner.md.guid, runner.resource_uri)

    comp = {**cfg.nominal, "anhysteretic": 1}
    n = 200
    ud = np.linspace(0.0, 4e5, n)

    def run(chain, act=comp, ud=ud, limits=(np.inf,)):
        v, H, u = np.empty((1, n)), np.empty((1, n)), np.empty((1, n))
        sat = np.zeros(1, dtype=np.int64)
        chain.run(np.array([1e-3]), ud.reshape(1, n), np.array(limits), np.array([np.inf]),
                  tuple(runner.vr[x] for x in ("u_d", "v", "H", "M")),
                  runner._native_settings([comp]), runner._native_settings([act]), v, H, u, sat)
        return u

    wrong = mod.Chain(runner.library, "{00000000-0000-0000-0000-000000000000}",
                      runner.resource_uri)
    with pytest.raises(mod.FmuError, match=r"fmi2Instantiate of instance 'compensator' failed"
                       r".*the FMU logged: .*fmuGUID \{00000000-.*does not match"):
        run(wrong)

    chain = mod.Chain(runner.library, runner.md.guid, runner.resource_uri)
    good = run(chain)
    assert chain.has_instances
    with pytest.raises(mod.FmuError, match=r"fmi2SetReal of the parameters of instance "
                       r"'actuator' returned fmi2Error \(3\); the FMU logged: .*c = 1.5"):
        run(chain, act=dict(comp, c=1.5))
    assert not chain.has_instances  # freed after the failure
    bad = ud.copy()
    bad[5] = np.nan
    with pytest.raises(mod.FmuError, match=r"fmi2SetRealInputDerivatives at step 5 .* of "
                       r"instance 'compensator' returned fmi2Error.*must be finite"):
        run(chain, ud=bad)
    assert run(chain).tobytes() == good.tobytes()  # new instances, the same numbers
    with pytest.raises(ValueError, match="amp_limit: 2 values for 1 simulations"):
        run(chain, limits=(np.inf, np.inf))
    with pytest.raises(ValueError, match="has no variable.*beta"):
        runner.settings(["Ms", "beta"])
    model = dataclasses.replace(fmu_model(cfg), nominal=(("Ms", 7.65e5), ("beta", 1.0)))
    with pytest.raises(ValueError, match="has no variable.*beta"):
        model(designs.envelope(cfg.nominal, ("sine",), (0.5,), (1.0,), np.inf, np.inf)
              .assign(beta=1.0))


def test_native_driver_refuses_a_bad_fmu_binary(fmu_path, tmp_path):
    """An FMU whose library is not a shared library: the simulation raises LibraryError
    naming the library, in the process that runs it."""
    bad = tmp_path / "badlib.fmu"
    with zipfile.ZipFile(fmu_path) as src, zipfile.ZipFile(bad, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename.startswith("binaries/") and item.filename.endswith(".so"):
                data = b"garbage" * 100
            dst.writestr(item, data)
    cfg = cli.config(["--fmu", str(bad), "--no-progress"])
    SerialEngine(cfg.fmu_data)
    design = designs.envelope(cfg.nominal, ("sine",), (0.5,), (1.0,), np.inf, np.inf)
    mod = native.module_for(None)
    with pytest.raises(mod.LibraryError, match=r"cannot load the FMU's library .*\.so"):
        fmu_model(cfg)(design[list(fmu_model(cfg).inputs)])


def test_native_failure_in_a_worker_reaches_the_client_and_the_worker_lives(fmu_path,
                                                                            cluster2):
    cfg = cli.config(["--fmu", str(fmu_path), "--no-progress"])
    model = fmu_model(cfg)
    design = designs.envelope(cfg.nominal, ("sine",), (0.5,), (1.0, 2.0), np.inf, np.inf)
    design = design[list(model.inputs)]
    pids = set(cluster2.client.run(os.getpid).values())
    bad = design.assign(c=1.5)
    fut = cluster2.client.submit(evaluate_batch, model, bad, pure=False)
    with pytest.raises(RuntimeError, match=r"invalid parameter c = 1.5"):
        fut.result()
    assert set(cluster2.client.run(os.getpid).values()) == pids
    SerialEngine(cfg.fmu_data)
    good = cluster2.client.submit(evaluate_batch, model, design, pure=False).result()
    assert_same(good, model(design))


def test_native_driver_missing_is_refused_before_any_work(fmu_path, tmp_path, capsys,
                                                          monkeypatch):
    monkeypatch.setattr(native, "_INSTALLED", {"path": None, "sha": None})
    out = tmp_path / "out"
    code = cli.main(["--fmu", str(fmu_path), "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert err.startswith("study: error: --driver native: the native driver (ja_study_driver) "
                          "is not installed"), err
    assert not out.exists()
    assert cli.config(["--fmu", str(fmu_path), "--driver", "fmpy"]).driver == "fmpy"


# ------------------------------------------------------------------------ bad input
def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def write(path: Path, text: str) -> str:
    path.write_text(text)
    return str(path)


def bad_cases(tmp: Path, fmu: Path):
    good = dict(Ms=7.65e5, a=1.5e5, alpha=0.032, k=5000, c=0.18)
    notzip = write(tmp / "text.fmu", "not an FMU")
    empty_zip = tmp / "empty.fmu"
    with zipfile.ZipFile(empty_zip, "w") as z:
        z.writestr("readme.txt", "no model description")
    no_binary = tmp / "nobinary.fmu"
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(no_binary, "w") as dst:
        for item in src.infolist():
            if not item.filename.startswith("binaries/"):
                dst.writestr(item, src.read(item))
    return [
        (["--mismatch-params", "Ms,beta"], "unknown parameter name(s) 'beta'"),
        (["--sobol-params", "kk"], "unknown parameter name(s) 'kk'"),
        (["--range=q=-1:1"], "unknown parameter name(s) 'q'"),
        (["--mismatch-range", "10:-10"], "min 10 % > max -10 %"),
        (["--range", "k=5:-5"], "min 5 % > max -5 %"),
        (["--mismatch-range=-100:10"], "Ms = 0 violates Ms > 0"),
        (["--mismatch-range=-10:500"], "violates 0 <= c < 1"),
        (["--sobol-params", "alpha", "--range", "alpha=-10:600"], "violates alpha*Ms/a < 1"),
        (["--sobol-n", "0"], "--sobol-n: 0 must be positive"),
        (["--sobol-n", "-4"], "--sobol-n: -4 must be positive"),
        (["--batch-size", "0"], "--batch-size: 0 must be positive"),
        (["--seed=-1"], "--seed: -1 must be >= 0"),
        (["--mismatch-signals", "square:0.5Ms"], "expected WAVE:AMPLITUDE"),
        (["--scheduler", f"tcp://127.0.0.1:{free_port()}", "--connect-timeout", "1"],
         "not reachable within 1 s"),
        (["--scheduler", "no address"], "is not an address"),
        (["--fmu", str(tmp / "missing.fmu")], "missing.fmu: no such file"),
        (["--fmu", notzip], "not a zip archive"),
        (["--fmu", str(empty_zip)], "no valid modelDescription.xml"),
        (["--fmu", str(no_binary)], "has no binary for this machine"),
        (["--params", str(tmp / "none.json")], "none.json: no such file"),
        (["--params", write(tmp / "broken.json", "{Ms: 1")], "not valid JSON"),
        (["--params", write(tmp / "extra.json", json.dumps({**good, "beta": 1}))],
         "unknown key(s) 'beta'"),
        (["--params", write(tmp / "c.json", json.dumps({**good, "c": 1.5}))],
         "c = 1.5 violates 0 <= c < 1"),
        (["--params", write(tmp / "miss.json", json.dumps({"Ms": 1e5}))], "missing a, alpha, k, c"),
        # the dynamic field's and the temperature law's parameters
        (["--nominal", "sigma=-1"], "--nominal: sigma = -1 violates sigma >= 0"),
        (["--nominal", "d=0"], "--nominal: d = 0 violates d > 0"),
        (["--nominal", "k_exc=-2"], "--nominal: k_exc = -2 violates k_exc >= 0"),
        (["--nominal", "tau=-1e-3"], "--nominal: tau = -0.001 violates tau >= 0"),
        (["--nominal", "epsilon=1e-9"], "epsilon = 1e-09 violates epsilon = 0 where tau = 0"),
        (["--nominal", "sigma=1e6,tau=1e-3"], "a relaxing eddy field (tau = 0.001 > 0) without "
         "epsilon or k_exc cannot be driven by the field"),
        (["--nominal", "sigma=1e300,d=1e10"], "sigma = 1e+300 violates sigma*d^2 finite"),
        (["--nominal", "T_ref=0"], "--nominal: T_ref = 0 violates T_ref > 0"),
        (["--nominal", "sigmaa=1"], "--nominal: unknown parameter 'sigmaa'"),
        (["--nominal", "sigma=fast"], "--nominal: sigma = 'fast' is not a number"),
        (["--nominal", "sigma=inf"], "--nominal: sigma = inf must be a finite number"),
        (["--nominal", "sigma"], "--nominal: 'sigma' is not NAME=VALUE"),
        (["--nominal", "sigma=1", "--nominal", "sigma=2"], "--nominal: sigma is given twice"),
        (["--nominal", "geometry=hexagon"], "geometry must be 'lamination' or 'rod'"),
        (["--nominal", "drive=flux"], "drive = 'flux': drive is fixed"),
        (["--nominal", "T=300"], "unknown parameter 'T' (the parameters are"),
        (["--compensator", "T_ref=300"], "--compensator: T_ref: only the parameters of the "
         "static model and of the dynamic field"),
        (["--compensator", "sigma=-1"], "--compensator: sigma = -1 violates sigma >= 0"),
        (["--mismatch-params", "Ms,sigma"], "--mismatch-params: sigma is 0 in the nominal set, "
         "and a relative offset of 0 is 0: give sigma a nominal value (--nominal sigma=VALUE"),
        (["--sobol-params", "k_exc"], "--sobol-params: k_exc is 0 in the nominal set"),
        (["--nominal", "sigma=1e6", "--mismatch-params", "Ms_T"],
         "--mismatch-params: Ms_T is 0 in the nominal set"),
        (["--mismatch-params", "geometry"], "--mismatch-params: geometry is an enumeration"),
        (["--sobol-params", "T_ref"], "--sobol-params: T_ref is the reference of both "
         "instances: sweep dT"),
        (["--sobol-params", "Ms,dT"], "--sobol-params: dT is an absolute offset in K"),
        (["--sobol-params", "Ms,dT", "--range=dT=5:-5"], "--range dT: min 5 K > max -5 K"),
        (["--mismatch-params", "dT", "--mismatch-dT", "10:-10"], "min 10 K > max -10 K"),
        (["--mismatch-params", "dT", "--mismatch-dT", "cold"], "is not MIN:MAX in K"),
        (["--mismatch-params", "dT", "--mismatch-dT=-400:10"],
         "--mismatch-dT (at dT -400 K): T = T_ref + dT = -106.85 K violates T > 0"),
        (["--nominal", "Ms_T=-1e-2", "--mismatch-params", "dT", "--mismatch-dT=-10:150"],
         "(at dT +150 K), at T = 443.15 K: Ms = -382500 violates Ms > 0"),
        (["--nominal", "alpha_T=1,Ms_T=-0.04", "--mismatch-params", "dT",
          "--mismatch-dT=0:24"], "(at dT +12 K), at T = 305.15 K: alpha*Ms/a = 1.103 violates "
         "alpha*Ms/a < 1"),
        (["--nominal", "sigma=1e6", "--sobol-params", "sigma", "--range", "sigma=-110:0"],
         "Sobol ranges (at sigma -110 %): sigma = -100000 violates sigma >= 0"),
        (["--mismatch-freqs", "0,1"], "--mismatch-freqs: frequencies must be > 0"),
        (["--sobol-freqs", "fast"], "--sobol-freqs: 'fast' is not START:STOP:COUNT"),
        (["--params", write(tmp / "sig.json", json.dumps({**good, "sigma": "high"}))],
         "sigma must be a number, got 'high'"),
        (["--params", write(tmp / "geo.json", json.dumps({**good, "geometry": "hexagon"}))],
         "geometry must be 'lamination' or 'rod'"),
        (["--params", write(tmp / "drive.json", json.dumps({**good, "drive": "flux"}))],
         "drive = 'flux': drive is fixed"),
        (["--params", write(tmp / "tau.json", json.dumps({**good, "sigma": 1e6, "tau": 1e-3}))],
         "a relaxing eddy field (tau = 0.001 > 0) without epsilon or k_exc"),
    ]


BAD_IDS = ["unknown-mismatch-param", "unknown-sobol-param", "unknown-range-param",
           "mismatch-min-gt-max", "range-min-gt-max", "Ms-not-positive", "c-out-of-range",
           "alpha-coupling", "N-zero", "N-negative", "batch-zero", "seed-negative", "bad-signal",
           "scheduler-unreachable", "scheduler-malformed", "fmu-missing", "fmu-not-zip",
           "fmu-no-model-description", "fmu-no-binary", "params-missing", "params-bad-json",
           "params-unknown-key", "params-invalid-value", "params-incomplete",
           "sigma-negative", "d-zero", "k_exc-negative", "tau-negative", "epsilon-without-tau",
           "relaxing-without-instant-part", "sigma-d2-infinite", "T_ref-zero",
           "nominal-unknown", "nominal-not-a-number", "nominal-infinite", "nominal-no-value",
           "nominal-twice", "geometry-unknown", "drive-flux", "nominal-T-input",
           "compensator-T_ref", "compensator-invalid", "mismatch-zero-nominal",
           "sobol-zero-nominal", "coefficient-zero-nominal", "sweep-geometry", "sweep-T_ref",
           "sobol-dT-without-range", "range-dT-min-gt-max", "mismatch-dT-min-gt-max",
           "mismatch-dT-malformed", "dT-below-absolute-zero", "Ms-at-temperature",
           "coupling-inside-dT-range", "sobol-sigma-negative", "freqs-zero", "freqs-malformed",
           "params-sigma-not-a-number", "params-geometry-unknown", "params-drive-flux",
           "params-relaxing-without-instant-part"]


@pytest.mark.parametrize("case", range(len(BAD_IDS)), ids=BAD_IDS)
def test_bad_input_refused_before_any_work(case, fmu_path, tmp_path, capsys):
    args, message = bad_cases(tmp_path, fmu_path)[case]
    out = tmp_path / "out"
    argv = ["--fmu", str(fmu_path), "--out", str(out), "--no-progress", *args]
    code = cli.main(argv)
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith("study: error: ") and message in err, err
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()  # nothing was started


def test_bad_input_exit_status_of_the_command(fmu_path, tmp_path):
    r = subprocess.run([sys.executable, "-m", "study", "--fmu", str(fmu_path), "--sobol-n", "0",
                        "--out", str(tmp_path / "o")], env=dict(os.environ, PYTHONPATH=str(EXAMPLES)),
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    assert r.stderr.strip() == "study: error: --sobol-n: 0 must be positive"
