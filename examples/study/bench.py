"""The study's speed: its drivers, its engine, and the default study projected onto clusters.

    PYTHONPATH=examples .venv/bin/python -m study.bench [--fmu F] [--repeat 5] [--quick]

Measures, on the default study's simulations (2 periods of 1000 communication steps of two
FMU instances each):

1. drivers, in this process (the work of one single-threaded worker): a sample of every
   part of the default study (every --stride-th simulation of the mismatch, Sobol and
   envelope designs) through FMPy and through the native driver, in interleaved rounds so
   that both see the same load of a shared machine; simulations per second of each, and
   the native driver's time per simulation against the FMU's own time in it (its
   fmi2DoStep calls, timed by the driver, less the timer's own cost per call);
2. the engine, on LocalClusters with the native driver: per batch, the CPU time of the
   client's thread (submit, result, Parquet file), of the rest of the client's process
   (the event loop that runs the client's communication and, in a LocalCluster, the
   scheduler and the nannies) and of the workers beyond their simulations, at each of
   --batch-sizes; simulations per second at each size, and the smallest that keeps the
   workers busy;
3. scaling: serial, 1-worker and 2-worker rounds interleaved, at --batch-size;
4. from these, the projected time of the default study's simulations on 1, 2, 8 and 100
   worker cores, and what limits it.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import statistics
import sys
import tempfile
import time

import numpy as np
import pandas as pd

from .cli import config
from .engine import DaskEngine, SerialEngine, batch_for, run_part
from .run import fmu_model, part_designs
from .simulate import install_fmu
from .store import PartStore


def load() -> str:
    return f"load average {os.getloadavg()[0]:.1f}"


def study_sample(cfg, stride: int) -> pd.DataFrame:
    """Every stride-th simulation of each part of the default study (its design columns)."""
    frames = [d.iloc[::stride] for d in part_designs(cfg).values()]
    return pd.concat(frames, ignore_index=True)


def timed(model, design, profile=None) -> float:
    t0 = time.perf_counter()
    model(design, profile=profile) if profile is not None else model(design)
    return time.perf_counter() - t0


def drivers(cfg, design, repeat: int, native_repeat: int) -> dict:
    """Interleaved FMPy and native rounds on the design, in this process."""
    base = fmu_model(cfg)
    fmpy = dataclasses.replace(base, driver="fmpy", driver_sha=None)
    nat = dataclasses.replace(base, driver="native")
    cols = list(base.inputs)
    d = design[cols]
    pd.testing.assert_frame_equal(fmpy(d), nat(d), check_exact=True)  # warm, and the same
    rates = dict(fmpy=[], native=[], profiled=[])
    fmu_per_sim = []
    import ja_study_driver

    for _ in range(repeat):
        rates["fmpy"].append(len(d) / timed(fmpy, d))
        rates["native"].append(native_repeat * len(d)
                               / sum(timed(nat, d) for _ in range(native_repeat)))
        prof: dict = {}
        rates["profiled"].append(len(d) / timed(nat, d, prof))
        overhead = ja_study_driver.timer_overhead_ns(200_000)
        fmu_per_sim.append((prof["fmu_ns"] - overhead * prof["steps"]) * 1e-9 / len(d))
    return dict(rates=rates, fmu_per_sim=fmu_per_sim, steps_per_sim=prof["steps"] / len(d))


def cpu_times(engine) -> tuple[float, float, dict]:
    """(this thread's CPU, this process's CPU, {worker: its process's CPU})."""
    return time.thread_time(), time.process_time(), engine.client.run(time.process_time)


def idle_rates(engine, seconds: float = 2.0) -> tuple[float, float]:
    """CPU seconds per second that the client's event loop (with a LocalCluster: also the
    scheduler and the nannies) and each worker spend with nothing to do: heartbeats,
    monitors, profilers. Subtracted from the rounds' CPU times."""
    t0, p0, w0 = cpu_times(engine)
    start = time.perf_counter()
    time.sleep(seconds)
    t1, p1, w1 = cpu_times(engine)
    wall = time.perf_counter() - start
    workers = [w1[w] - w0[w] for w in w1 if w in w0]
    return ((p1 - p0) - (t1 - t0)) / wall, sum(workers) / len(workers) / wall


def cluster_round(engine, model, design, batch_size: int, idle=(0.0, 0.0)) -> dict:
    """The design in batches through the engine, each written to a store as in the study:
    simulations per second, and CPU seconds per batch of the client's thread, of the rest of
    its process and of the workers, less their idle rates."""
    with tempfile.TemporaryDirectory() as tmp:
        store = PartStore(tmp, "bench", model.describe(), design, model.inputs)
        t0, p0, w0 = cpu_times(engine)
        start = time.perf_counter()
        run_part(engine, store, model, design, batch_size)
        wall = time.perf_counter() - start
        t1, p1, w1 = cpu_times(engine)
    batches = math.ceil(len(design) / batch_for(len(design), batch_size, engine.threads))
    common = [w for w in w1 if w in w0]
    workers = sum(w1[w] - w0[w] for w in common) - idle[1] * wall * len(common)
    loop = (p1 - p0) - (t1 - t0) - idle[0] * wall
    return dict(rate=len(design) / wall, wall=wall, batches=batches,
                client=(t1 - t0) / batches, loop=loop / batches, workers=workers / batches)


def fit(sizes, values) -> tuple[float, float]:
    """Least squares of values = fixed + per_sim * size: (fixed, per_sim)."""
    per_sim, fixed = np.polyfit(np.asarray(sizes, float), np.asarray(values, float), 1)
    return float(fixed), float(per_sim)


def start_cluster(cfg, model, design, workers: int):
    """A LocalCluster engine, warmed (imports, FMU and driver, first instances) by one
    small batch per worker; returns (engine, start-up seconds)."""
    t0 = time.perf_counter()
    engine = DaskEngine(cfg.fmu_data, workers=workers)
    startup = time.perf_counter() - t0
    cluster_round(engine, model, design.iloc[:2 * workers], 1)
    return engine, startup


def default_sizes(cfg) -> dict:
    """Simulations per part of the default study."""
    return {part: len(d) for part, d in part_designs(cfg).items()}


def projection(sizes: dict, t_sim: float, per_batch_worker: float, client: float,
               loop: float, batch: int, cores: int) -> tuple[float, str]:
    """Seconds of the default study's simulations on `cores` single-threaded workers with
    dedicated cores, the client and the scheduler each on a core of their own: per part, its
    batches (engine.batch_for) in rounds over the workers (size*t_sim + the worker's cost per
    batch each), and not faster than the client's thread or the scheduler's event loop take
    the batches in (client, loop: their CPU seconds per batch). Returns (seconds, what
    limits it most)."""
    total, limits = 0.0, {"workers": 0.0, "client": 0.0, "scheduler": 0.0}
    for n in sizes.values():
        size = batch_for(n, batch, cores)
        batches = math.ceil(n / size)
        rounds = math.ceil(batches / cores)
        parts = dict(workers=rounds * (size * t_sim + per_batch_worker),
                     client=batches * client, scheduler=batches * loop)
        worst = max(parts, key=parts.get)
        limits[worst] += parts[worst]
        total += parts[worst]
    return total, max(limits, key=limits.get)


def fmt(t: float) -> str:
    return f"{t / 60:.1f} min" if t >= 120 else f"{t:.1f} s"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="benchmark of the study's drivers and engine")
    p.add_argument("--fmu", default="target/fmu/JilesAtherton.fmu")
    p.add_argument("--stride", type=int, default=256,
                   help="the driver comparison takes every STRIDE-th simulation of each part")
    p.add_argument("--repeat", type=int, default=5, help="interleaved rounds")
    p.add_argument("--sims", type=int, default=4096,
                   help="simulations per cluster round (the first of the Sobol design)")
    p.add_argument("--batch-size", type=int, default=None,
                   help="batch size of the scaling rounds (default: the study's default)")
    p.add_argument("--batch-sizes", default="8,16,32,64,128,256,512",
                   help="batch sizes of the engine's rounds")
    p.add_argument("--quick", action="store_true", help="fewer and smaller rounds")
    a = p.parse_args(argv)
    if a.quick:
        a.repeat, a.sims, a.stride, a.batch_sizes = 2, 1024, 1024, "32,256"
    import logging

    logging.getLogger("distributed").setLevel(logging.ERROR)
    cfg = config(["--fmu", a.fmu, "--serial", "--no-progress"])
    batch = a.batch_size or cfg.batch_size
    sizes_list = [int(x) for x in a.batch_sizes.split(",")]
    print(f"machine: {os.cpu_count()} cores, shared with other work; {load()} at start")
    SerialEngine(cfg.fmu_data)
    install_fmu(cfg.fmu_data)

    # 1. drivers
    sample = study_sample(cfg, a.stride)
    r = drivers(cfg, sample, a.repeat, native_repeat=5)
    rf, rn = r["rates"]["fmpy"], r["rates"]["native"]
    ratios = [n / f for n, f in zip(rn, rf)]
    t_native = 1 / max(rn)
    fmu = min(r["fmu_per_sim"])
    print(f"\n1. drivers, in this process, {len(sample)} simulations of the default study "
          f"(every {a.stride}th of each part), {a.repeat} interleaved rounds ({load()}):")
    print(f"  FMPy:   {max(rf):7.1f} simulations/s best ({1e3 / max(rf):.2f} ms each), "
          f"rounds {', '.join(f'{x:.1f}' for x in rf)}")
    print(f"  native: {max(rn):7.1f} simulations/s best ({1e3 * t_native:.3f} ms each), "
          f"rounds {', '.join(f'{x:.0f}' for x in rn)}")
    print(f"  native / FMPy: {max(ratios):.1f}x best round, {statistics.median(ratios):.1f}x "
          f"median, {max(rn) / max(rf):.1f}x best against best")
    print(f"  inside the FMU (fmi2DoStep, timed by the native driver, {r['steps_per_sim']:.0f} "
          f"calls per simulation): {fmu * 1e3:.3f} ms per simulation "
          f"({fmu / r['steps_per_sim'] * 1e9:.0f} ns per call), all rounds "
          f"{', '.join(f'{x * 1e3:.3f}' for x in r['fmu_per_sim'])} ms; "
          f"native time per simulation / FMU time: {t_native / fmu:.2f}x")

    # 2. engine per batch, 3. scaling
    model = fmu_model(cfg)
    sobol = part_designs(cfg)["sobol"]
    design = sobol.iloc[: a.sims][list(model.inputs)]
    engines = {w: start_cluster(cfg, model, design, w) for w in (1, 2)}
    per_size = {b: [] for b in sizes_list}
    rounds = {0: [], 1: [], 2: []}
    try:
        idle = idle_rates(engines[2][0])
        for _ in range(a.repeat):
            for b in sizes_list:
                per_size[b].append(cluster_round(engines[2][0], model, design, b, idle))
        for _ in range(a.repeat):
            rounds[0].append(len(design) / timed(model, design))
            for w, (engine, _) in engines.items():
                rounds[w].append(cluster_round(engine, model, design, batch))
    finally:
        for engine, _ in engines.values():
            engine.close()

    print(f"\n2. engine, 2-worker LocalCluster, native driver, {len(design)} simulations per "
          f"round (the first of the Sobol design), {a.repeat} rounds per size ({load()}):")
    print(f"  idle (subtracted below): the client's event loop {idle[0] * 1e3:.0f} ms CPU per "
          f"second, a worker {idle[1] * 1e3:.0f} ms per second")
    print(f"  {'batch':>5} {'sims/s':>8} {'client thread':>14} {'event loop':>11} "
          f"{'workers':>8}   (best rate; CPU ms per batch, medians of the rounds)")
    med = {}
    for b, v in per_size.items():
        med[b] = {k: statistics.median(x[k] for x in v) for k in ("client", "loop", "workers")}
        print(f"  {b:5d} {max(x['rate'] for x in v):8.0f} {med[b]['client'] * 1e3:14.2f} "
              f"{med[b]['loop'] * 1e3:11.2f} {med[b]['workers'] * 1e3:8.1f}")
    cost = {k: fit(sizes_list, [med[b][k] for b in sizes_list])
            for k in ("client", "loop", "workers")}
    print("  per batch = fixed + per simulation x batch size (least squares): "
          + "; ".join(f"{name} {cost[k][0] * 1e3:.2f} ms + {cost[k][1] * 1e3:.4f} ms"
                      for k, name in (("client", "client thread"), ("loop", "event loop"),
                                      ("workers", "a worker"))))
    best_rate = max(max(x["rate"] for x in v) for v in per_size.values())
    busy = min(b for b, v in per_size.items() if max(x["rate"] for x in v) >= 0.9 * best_rate)
    t_sim, w_fixed = cost["workers"][1], max(cost["workers"][0], 0.0)

    def client_share(b: int, workers: int) -> float:
        """The share of a core the client's process needs to keep `workers` busy."""
        batch_s = b * t_sim + w_fixed
        per_batch = sum(cost[k][0] + cost[k][1] * b for k in ("client", "loop"))
        return workers * per_batch / batch_s

    print(f"  the smallest batch within 10 % of the best rate ({best_rate:.0f}/s): {busy}; "
          "the client's process (thread + event loop) needs, to keep 2 workers busy, "
          + ", ".join(f"{client_share(b, 2):.0%} of a core at {b}" for b in sizes_list))

    best = {w: max(x if w == 0 else x["rate"] for x in v) for w, v in rounds.items()}
    print(f"\n3. scaling, batches of {batch}, interleaved rounds ({load()}):")
    print(f"  serial (native, in this process): {best[0]:.0f} simulations/s best, rounds "
          f"{', '.join(f'{x:.0f}' for x in rounds[0])}")
    for w in (1, 2):
        all_rounds = ", ".join(f"{x['rate']:.0f}" for x in rounds[w])
        print(f"  LocalCluster, {w} worker(s): {best[w]:.0f} simulations/s best, rounds "
              f"{all_rounds}; start-up {engines[w][1]:.1f} s")
    pairs = sorted(x["rate"] / y["rate"] for x, y in zip(rounds[2], rounds[1]))
    print(f"  2 workers / 1 worker: {best[2] / best[1]:.2f}x best against best, "
          f"{pairs[len(pairs) // 2]:.2f}x median of the rounds")

    sizes = default_sizes(cfg)
    print(f"\n4. the default study: {sum(sizes.values())} simulations "
          f"({', '.join(f'{k} {v}' for k, v in sizes.items())}); its simulations projected "
          "from the fitted costs above, every process on a core of its own, + start-up:")
    for b in sorted({batch, busy, max(sizes_list)}):
        cells = []
        for cores in (1, 2, 8, 100):
            t, limit = projection(sizes, t_sim, w_fixed, *(
                cost[k][0] + cost[k][1] * batch_for(sum(sizes.values()), b, cores)
                for k in ("client", "loop")), b, cores)
            cells.append(f"{cores} workers {fmt(t)} ({limit})")
        print(f"  batches of {b}: " + ", ".join(cells))
    print(f"\nmachine {load()} at the end")
    return 0


if __name__ == "__main__":
    sys.exit(main())
