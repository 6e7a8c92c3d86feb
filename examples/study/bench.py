"""Simulations per second of the study's chain, serially and on a LocalCluster.

    PYTHONPATH=examples .venv/bin/python -m study.bench [--fmu F] [--sims 300] [--repeat 3]

Measures, on the default study's simulation (1 Hz triangle, 2 periods, 1000 steps per period:
2000 communication steps of two FMU instances):

1. serial: simulations per second in this process;
2. the split of one simulation into time inside the FMU's fmi2DoStep and everything else
   (FMPy's wrappers, ctypes, the Python loop): the calls are timed one by one; the cost of
   the timing itself and of a ctypes call is measured on fmi2GetReal of one variable (which
   does next to nothing inside the FMU) and subtracted;
3. the same simulations on a LocalCluster with 1 and with 2 worker processes, in batches of
   --batch-size, each batch written to a store as in the study (cluster start-up reported
   separately); scaling = rate(2 workers) / rate(serial). Serial, 1-worker and 2-worker runs
   alternate for --repeat rounds, so that they see the same load of a shared machine; the
   best round of each is reported, and all rounds;
4. the client's CPU cost per batch (with a LocalCluster its scheduler and nannies, which run
   in the same process), measured with a model that costs nothing; it bounds the rate one
   client can take in;
5. from these, the projected wall time of the default study on 1, 8 and 100 worker cores.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import time

import numpy as np
import pandas as pd

from . import designs
from .cli import config
from .engine import DaskEngine, SerialEngine, run_part
from .run import fmu_model
from .signals import time_axis, waveform
from .simulate import install_fmu
from .store import PartStore


def bench_design(cfg, n: int) -> pd.DataFrame:
    """n copies of a mismatched simulation: actuator k, a +10 % (the main job's Fig. 5(b))."""
    one = designs.mismatch(cfg.nominal, ("k",), 0.0, 0.0, 1, (("triangle", 6.5e5),))
    row = one[one["param"] == "k+a"].iloc[[0]]
    return pd.concat([row] * n, ignore_index=True)


def serial_round(model, design) -> tuple[float, float]:
    """(simulations per second of wall time, CPU seconds per simulation) in this process."""
    t0, c0 = time.perf_counter(), time.process_time()
    model(design)
    return len(design) / (time.perf_counter() - t0), (time.process_time() - c0) / len(design)


def split(cfg, n: int = 20) -> dict:
    """Per simulation: seconds inside fmi2DoStep (FMU) and the rest (importer)."""
    runner = install_fmu(cfg.fmu_data)
    nominal = cfg.nominal
    act = dict(nominal, k=nominal["k"] * 1.1, a=nominal["a"] * 1.1)
    step = cfg.timing.step(1.0)
    ud = waveform("triangle", time_axis(1.0, cfg.timing), 6.5e5, 1.0)
    runner.run(nominal, act, cfg.curve, ud, step)  # warm
    t0 = time.perf_counter()
    for _ in range(n):
        runner.run(nominal, act, cfg.curve, ud, step)
    total = (time.perf_counter() - t0) / n
    prof: dict = {}
    for _ in range(n):
        runner.run(nominal, act, cfg.curve, ud, step, profile=prof)
    steps = prof["steps"] / n
    window = prof["fmu_ns"] / prof["steps"] * 1e-9  # per doStep, with the timing and ctypes
    # the same timed window around a call that does next to nothing in the FMU
    from fmpy.fmi2 import fmi2Real, fmi2ValueReference

    comp = runner._local.pair[0]
    raw = comp._functions["fmi2GetReal"]
    vr, out = (fmi2ValueReference * 1)(runner.vr["v"]), (fmi2Real * 1)()
    clock, acc, m = time.perf_counter_ns, 0, 20000
    for _ in range(m):
        t1 = clock()
        raw(comp.component, vr, 1, out)
        acc += clock() - t1
    null = acc / m * 1e-9
    fmu = steps * max(window - null, 0.0)
    return dict(total_s=total, steps=steps, dostep_window_s=window, null_call_s=null,
                fmu_s=fmu, importer_s=total - fmu)


def start_cluster(cfg, model, design, workers: int):
    """A LocalCluster engine, warmed (imports, FMU extraction, first instances) by one small
    batch per worker; returns (engine, start-up seconds)."""
    t0 = time.perf_counter()
    engine = DaskEngine(cfg.fmu_data, workers=workers)
    startup = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        warm = PartStore(tmp, "warm", model.describe(), design.iloc[:workers], model.inputs)
        run_part(engine, warm, model, design.iloc[:workers], 1)
    return engine, startup


def cluster_round(engine, model, design, batch_size: int) -> tuple[float, float]:
    """(simulations per second, worker CPU seconds per simulation, CPU seconds of this
    process per simulation): the design in batches, each written to a store as in the study."""
    with tempfile.TemporaryDirectory() as tmp:
        store = PartStore(tmp, "bench", model.describe(), design, model.inputs)
        cpu0 = engine.client.run(time.process_time)
        t0, c0 = time.perf_counter(), time.process_time()
        run_part(engine, store, model, design, batch_size)
        wall, client = time.perf_counter() - t0, time.process_time() - c0
        cpu1 = engine.client.run(time.process_time)
    cpu = sum(cpu1[w] - cpu0[w] for w in cpu1 if w in cpu0)
    return len(design) / wall, cpu / len(design), client / len(design)


def client_cost(engine, batches: int = 200, batch_size: int = 32) -> float:
    """CPU seconds this process (client, and for a LocalCluster its scheduler and nannies)
    spends per batch: batches of a model that costs nothing (the Ishigami function) through
    the engine and the store, as in the study."""
    from .sobol import ISHIGAMI_PROBLEM, IshigamiModel, sample

    m = IshigamiModel()
    X = sample(ISHIGAMI_PROBLEM, 1024, 0)[: batches * batch_size]
    design = pd.DataFrame(X, columns=ISHIGAMI_PROBLEM["names"])
    with tempfile.TemporaryDirectory() as tmp:
        store = PartStore(tmp, "c", m.describe(), design, m.inputs)
        c0 = time.process_time()
        run_part(engine, store, m, design, batch_size)
        return (time.process_time() - c0) / batches


def default_sizes(cfg) -> dict:
    """Simulations per part of the study cfg describes (the default study for defaults)."""
    return dict(
        mismatch=len(designs.mismatch(cfg.nominal, cfg.mismatch_params, *cfg.mismatch_range,
                                      cfg.mismatch_points, cfg.mismatch_signals)),
        sobol=cfg.sobol_n * (len(cfg.sobol_params) + 2) * len(cfg.sobol_signals),
        envelope=len(cfg.envelope_waves) * len(cfg.envelope_amplitudes)
        * len(cfg.envelope_freqs))


def projection(sizes: dict, t_sim: float, eff: float, batch: int, client_s: float,
               cores: int) -> float:
    """Wall time of the default study on `cores` single-threaded workers: per part, rounds of
    equal batches (a part's batches over the cores), each batch batch*t_sim/eff seconds; not
    faster than the client can take the batches in (client_s each)."""
    total = 0.0
    for n in sizes.values():
        batches = math.ceil(n / batch)
        rounds = math.ceil(batches / cores)
        compute = rounds * min(batch, n) * t_sim / eff
        total += max(compute, batches * client_s)
    return total


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="benchmark of the study's simulations")
    p.add_argument("--fmu", default="target/fmu/JilesAtherton.fmu")
    p.add_argument("--sims", type=int, default=320, help="simulations per cluster run")
    p.add_argument("--batch-size", type=int, default=32)
    p.add_argument("--repeat", type=int, default=5, help="interleaved rounds")
    a = p.parse_args(argv)
    import logging

    logging.getLogger("distributed").setLevel(logging.WARNING)
    cfg = config(["--fmu", a.fmu, "--serial"])
    model = fmu_model(cfg)
    design = bench_design(cfg, a.sims)

    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at start")
    s = split(cfg)
    print(f"one simulation ({s['steps'] / 2:.0f} steps of 2 instances): {s['total_s'] * 1e3:.2f} ms; "
          f"inside the FMU (fmi2DoStep) {s['fmu_s'] * 1e3:.2f} ms "
          f"({s['fmu_s'] / s['steps'] * 1e9:.0f} ns per doStep), importer (FMPy, ctypes, Python) "
          f"{s['importer_s'] * 1e3:.2f} ms ({s['importer_s'] / s['total_s']:.0%}); "
          f"timed doStep window {s['dostep_window_s'] * 1e9:.0f} ns, null call "
          f"{s['null_call_s'] * 1e9:.0f} ns")
    SerialEngine(cfg.fmu_data)
    engines = {w: start_cluster(cfg, model, design, w) for w in (1, 2)}
    rounds = {0: [], 1: [], 2: []}  # 0: serial
    try:
        c = client_cost(engines[2][0], batch_size=a.batch_size)
        # interleaved rounds, so that the three see the same machine load
        for _ in range(a.repeat):
            rounds[0].append(serial_round(model, design))
            for w, (engine, _) in engines.items():
                rounds[w].append(cluster_round(engine, model, design, a.batch_size))
    finally:
        logging.getLogger("distributed").setLevel(logging.ERROR)
        for engine, _ in engines.values():
            engine.close()
    best = {k: max(v) for k, v in rounds.items()}  # by rate
    r1 = best[0][0]
    print(f"serial: {r1:.1f} simulations/s ({1e3 / r1:.2f} ms each, {best[0][1] * 1e3:.2f} ms "
          f"CPU); all rounds: {', '.join(f'{x:.1f}' for x, _ in rounds[0])}")
    for w, (_, startup) in engines.items():
        print(f"LocalCluster, {w} worker(s): {best[w][0]:.1f} simulations/s ({a.sims} in batches "
              f"of {a.batch_size}), worker CPU {best[w][1] * 1e3:.2f} ms per simulation, "
              f"start-up {startup:.1f} s; all rounds: "
              f"{', '.join(f'{r[0]:.1f}' for r in rounds[w])}")
    scale = best[2][0] / r1
    eff = scale / 2
    cpu_serial = min(c for _, c in rounds[0])
    cpu_worker = min(r[1] for r in rounds[2])
    cpu_client = min(r[2] for r in rounds[2])
    per_round = sorted(c[0] / s_[0] for s_, c in zip(rounds[0], rounds[2]))
    print(f"scaling, 2 workers vs serial: {scale:.2f}x best against best (efficiency {eff:.0%}), "
          f"{per_round[len(per_round) // 2]:.2f}x median of the rounds; "
          f"2 vs 1 worker: {best[2][0] / best[1][0]:.2f}x")
    print(f"CPU time per simulation: serial {cpu_serial * 1e3:.2f} ms, in a worker "
          f"{cpu_worker * 1e3:.2f} ms ({cpu_worker / cpu_serial - 1:+.0%}), client "
          f"{cpu_client * 1e3:.2f} ms; on 2 dedicated cores the workers would give "
          f"{2 * cpu_serial / cpu_worker:.2f}x serial")
    results = {2: dict(worker_cpu_per_sim=cpu_worker)}
    print(f"client and scheduler: {c * 1e3:.1f} ms CPU per batch (submit, result, Parquet "
          f"file; a model that costs nothing): one client takes at most "
          f"{a.batch_size / c:.0f} simulations/s in batches of {a.batch_size}")
    sizes = default_sizes(cfg)
    print(f"default study: {sum(sizes.values())} simulations "
          f"({', '.join(f'{k} {v}' for k, v in sizes.items())})")
    t_sim = 1 / r1
    t_cpu = results[2]["worker_cpu_per_sim"]
    def fmt(t):
        return f"{t / 60:.1f} min" if t >= 120 else f"{t:.0f} s"

    for cores in (1, 8, 100):
        e = 1.0 if cores == 1 else eff
        print(f"  projected on {cores:3d} worker cores: "
              f"{fmt(projection(sizes, t_sim, e, a.batch_size, c, cores)):>8} at the measured "
              f"serial rate and 2-worker efficiency, "
              f"{fmt(projection(sizes, t_cpu, 1.0, a.batch_size, c, cores)):>8} on dedicated "
              f"cores (a worker's CPU time per simulation); + start-up")
    big = 4 * a.batch_size
    print(f"  100 worker cores, batches of {big}: "
          f"{fmt(projection(sizes, t_cpu, 1.0, big, c, 100))} on dedicated cores")
    print(f"machine load average at the end {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
