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
from .simulate import DESIGN_COLUMNS, OUTPUT_COLUMNS, install_fmu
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
    rates = dict(fmpy=[], native=[])
    fmu_per_sim, same_run = [], []
    import ja_study_driver

    for _ in range(repeat):
        rates["fmpy"].append(len(d) / timed(fmpy, d))
        rates["native"].append(native_repeat * len(d)
                               / sum(timed(nat, d) for _ in range(native_repeat)))
        prof: dict = {}
        total = timed(nat, d, prof)
        overhead = ja_study_driver.timer_overhead_ns(200_000) * prof["steps"] * 1e-9
        fmu = prof["fmu_ns"] * 1e-9 - overhead
        fmu_per_sim.append(fmu / len(d))
        # the profiled run's own time less the timer's, over the FMU's time in it
        same_run.append((total - overhead) / fmu)
    return dict(rates=rates, fmu_per_sim=fmu_per_sim, same_run=same_run,
                steps_per_sim=prof["steps"] / len(d))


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


class FreeModel:
    """The study's design in, its outputs out, nothing computed: what the engine costs."""

    inputs = DESIGN_COLUMNS

    def describe(self) -> dict:
        return dict(model="free")

    def __call__(self, design: pd.DataFrame) -> pd.DataFrame:
        out = pd.DataFrame(0.0, index=design.index, columns=list(OUTPUT_COLUMNS))
        return out.astype(dict(saturated="int64"))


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


def projection(sizes: dict, t_sim: float, per_batch_worker: float, capacity, batch: int,
               cores: int) -> tuple[float, str]:
    """Seconds of the default study's simulations on `cores` single-threaded workers with
    dedicated cores: per part, its batches (engine.batch_for) in rounds over the workers
    (size*t_sim + the worker's cost per batch each), and not faster than the client and the
    scheduler take batches of that size in (capacity(size), batches per second of their
    CPU). Returns (seconds, what limits it most)."""
    total, limits = 0.0, {"workers": 0.0, "client and scheduler": 0.0}
    for n in sizes.values():
        size = batch_for(n, batch, cores)
        batches = math.ceil(n / size)
        rounds = math.ceil(batches / cores)
        parts = {"workers": rounds * (size * t_sim + per_batch_worker),
                 "client and scheduler": batches / capacity(size)}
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
    p.add_argument("--repeat", type=int, default=5, help="interleaved rounds of the drivers")
    p.add_argument("--engine-repeat", type=int, default=3,
                   help="rounds per batch size, and of the scaling")
    p.add_argument("--sims", type=int, default=2048,
                   help="simulations per cluster round (the first of the Sobol design)")
    p.add_argument("--free-batches", type=int, default=40,
                   help="batches per round of the model that computes nothing")
    p.add_argument("--batch-size", type=int, default=None,
                   help="batch size of the scaling rounds (default: the study's default)")
    p.add_argument("--batch-sizes", default="16,32,64,128,256,512",
                   help="batch sizes of the engine's rounds")
    p.add_argument("--quick", action="store_true", help="fewer and smaller rounds")
    p.add_argument("--drivers-only", action="store_true", help="only 1.: the drivers")
    a = p.parse_args(argv)
    if a.quick:
        a.repeat, a.engine_repeat, a.sims, a.stride, a.batch_sizes = 2, 1, 1024, 1024, "32,256"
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
    # per round: the native time per simulation over the FMU's time in the same round
    own = [1 / n / fmu for n, fmu in zip(rn, r["fmu_per_sim"])]
    print(f"\n1. drivers, in this process, {len(sample)} simulations of the default study "
          f"(every {a.stride}th of each part), {a.repeat} interleaved rounds ({load()}):")
    print(f"  FMPy:   {max(rf):7.1f} simulations/s best ({1e3 / max(rf):.2f} ms each), "
          f"rounds {', '.join(f'{x:.1f}' for x in rf)}")
    print(f"  native: {max(rn):7.1f} simulations/s best ({1e3 * t_native:.3f} ms each), "
          f"rounds {', '.join(f'{x:.0f}' for x in rn)}")
    print(f"  native / FMPy: {statistics.median(ratios):.1f}x median of the rounds, "
          f"{min(ratios):.1f}x to {max(ratios):.1f}x; {max(rn) / max(rf):.1f}x best against best")
    print(f"  inside the FMU (its fmi2DoStep calls, timed by the native driver, "
          f"{r['steps_per_sim']:.0f} per simulation, less the timer's cost): "
          f"{', '.join(f'{x * 1e3:.3f}' for x in r['fmu_per_sim'])} ms per simulation "
          f"({min(r['fmu_per_sim']) / r['steps_per_sim'] * 1e9:.0f} ns per call at best); "
          f"native time per simulation / FMU time: in the same (profiled) run "
          f"{', '.join(f'{x:.2f}' for x in r['same_run'])}x (median "
          f"{statistics.median(r['same_run']):.2f}x); the unprofiled rounds' time over it "
          f"{', '.join(f'{x:.2f}' for x in own)}x (median {statistics.median(own):.2f}x)")

    if a.drivers_only:
        return 0

    # 2. engine per batch, 3. scaling
    model = fmu_model(cfg)
    sobol = part_designs(cfg)["sobol"]
    design = sobol.iloc[: a.sims][list(model.inputs)]
    free_design = sobol.iloc[: a.free_batches * max(sizes_list)][list(model.inputs)]
    engines = {w: start_cluster(cfg, model, design, w) for w in (1, 2)}
    per_size = {b: [] for b in sizes_list}
    free = {b: [] for b in sizes_list}
    rounds = {0: [], 1: [], 2: []}
    free_model = FreeModel()
    try:
        idle = idle_rates(engines[2][0])
        for _ in range(a.engine_repeat):
            for b in sizes_list:
                # a.free_batches batches of b through the engine, nothing computed
                free[b].append(cluster_round(engines[2][0], free_model,
                                             free_design.iloc[: a.free_batches * b], b, idle))
                per_size[b].append(cluster_round(engines[2][0], model, design, b, idle))
        for _ in range(a.engine_repeat):
            t0 = time.process_time()
            rounds[0].append((len(design) / timed(model, design),
                              (time.process_time() - t0) / len(design)))
            for w, (engine, _) in engines.items():
                rounds[w].append(cluster_round(engine, model, design, batch))
    finally:  # last made, first closed: each restores the log levels it found
        for engine, _ in reversed(list(engines.values())):
            engine.close()

    print(f"\n2. engine, 2-worker LocalCluster, {a.engine_repeat} rounds per batch size "
          f"({load()}); CPU ms per batch, medians of the rounds, less the idle rates (the "
          f"client's event loop {idle[0] * 1e3:.0f} ms CPU per second, a worker "
          f"{idle[1] * 1e3:.0f} ms per second):")
    print(f"  {'':5} {'nothing computed':^37} | {'the FMU, native driver':^45}")
    print(f"  {'batch':>5} {'batches/s':>10} {'client':>8} {'loop':>7} {'workers':>8} | "
          f"{'sims/s':>7} {'client':>8} {'loop':>7} {'workers':>8} {'per sim':>8}")
    med, cap, wall_cap = {}, {}, {}
    for b in sizes_list:
        f = {k: statistics.median(x[k] for x in free[b]) for k in ("client", "loop", "workers")}
        wall_cap[b] = max(x["batches"] / x["wall"] for x in free[b])
        # on cores of their own, the client's thread and event loop take a batch in this CPU
        cap[b] = 1.0 / (f["client"] + f["loop"])
        med[b] = {k: statistics.median(x[k] for x in per_size[b])
                  for k in ("client", "loop", "workers")}
        print(f"  {b:5d} {wall_cap[b]:10.0f} {f['client'] * 1e3:8.2f} {f['loop'] * 1e3:7.2f} "
              f"{f['workers'] * 1e3:8.2f} | {max(x['rate'] for x in per_size[b]):7.0f} "
              f"{med[b]['client'] * 1e3:8.2f} {med[b]['loop'] * 1e3:7.2f} "
              f"{med[b]['workers'] * 1e3:8.1f} {med[b]['workers'] / b * 1e3:8.3f}")
    w_fixed, t_sim = fit(sizes_list, [med[b]["workers"] for b in sizes_list])
    w_fixed = max(w_fixed, 0.0)
    best_rate = max(max(x["rate"] for x in v) for v in per_size.values())
    busy = min(b for b, v in per_size.items() if max(x["rate"] for x in v) >= 0.9 * best_rate)

    def capacity(size: int) -> float:  # batches per second, at the nearest measured size
        return cap[min(cap, key=lambda b: abs(math.log(b / size)))]

    def client_share(b: int, workers: int) -> float:
        """The share of a core the client's process needs to keep `workers` busy."""
        return workers * (med[b]["client"] + med[b]["loop"]) / (b * t_sim + w_fixed)

    print("  (batches/s: as they come, 4 in flight; the client and the event loop would take "
          + ", ".join(f"{cap[b]:.0f}" for b in sizes_list) + " batches/s on cores of their own)")
    print(f"  a worker, per batch: {w_fixed * 1e3:.2f} ms + {t_sim * 1e3:.3f} ms per simulation "
          f"(least squares); the smallest batch within 10 % of the best rate "
          f"({best_rate:.0f}/s): {busy}; the client's process (thread + event loop) busy while "
          "it keeps 2 workers busy: "
          + ", ".join(f"{client_share(b, 2):.0%} of a core at {b}" for b in sizes_list))

    best = {w: max(x[0] if w == 0 else x["rate"] for x in v) for w, v in rounds.items()}
    print(f"\n3. scaling, {len(design)} simulations in batches of {batch}, interleaved rounds "
          f"({load()}):")
    print(f"  serial (native, in this process): {best[0]:.0f} simulations/s best, rounds "
          f"{', '.join(f'{x[0]:.0f}' for x in rounds[0])}; CPU per simulation "
          f"{min(x[1] for x in rounds[0]) * 1e3:.3f} ms")
    cpu = {}
    for w in (1, 2):
        all_rounds = ", ".join(f"{x['rate']:.0f}" for x in rounds[w])
        cpu[w] = min(x["workers"] for x in rounds[w]) / (len(design) / rounds[w][0]["batches"])
        print(f"  LocalCluster, {w} worker(s): {best[w]:.0f} simulations/s best, rounds "
              f"{all_rounds}; workers' CPU per simulation {cpu[w] * 1e3:.3f} ms; start-up "
              f"{engines[w][1]:.1f} s")
    pairs = sorted(x["rate"] / y["rate"] for x, y in zip(rounds[2], rounds[1]))
    print(f"  2 workers / 1 worker: {best[2] / best[1]:.2f}x best against best, "
          f"{pairs[len(pairs) // 2]:.2f}x median of the rounds; on 2 dedicated cores "
          f"{2 * cpu[1] / cpu[2]:.2f}x (the workers' CPU per simulation)")

    sizes = default_sizes(cfg)
    print(f"\n4. the default study: {sum(sizes.values())} simulations "
          f"({', '.join(f'{k} {v}' for k, v in sizes.items())}); its simulations projected "
          f"from the costs above (a worker {w_fixed * 1e3:.1f} ms per batch + "
          f"{t_sim * 1e3:.3f} ms per simulation; the client's thread and event loop "
          "their CPU per batch with nothing computed), every process on a core of its own, "
          "+ start-up:")
    for b in sorted({batch, busy, max(sizes_list)}):
        cells = []
        for cores in (1, 2, 8, 100):
            t, limit = projection(sizes, t_sim, w_fixed, capacity, b, cores)
            cells.append(f"{cores} workers {fmt(t)} ({limit})")
        print(f"  batches of {b}: " + ", ".join(cells))
    print(f"\nmachine {load()} at the end")
    return 0


if __name__ == "__main__":
    sys.exit(main())
