"""The study: builds each part's design, runs it on the engine, analyses and writes the results.

Outputs in cfg.out (results/study/ by default):

  mismatch.parquet, envelope.parquet, sobol.parquet   every simulation: design and outputs
  mismatch_tolerance.csv    per signal and parameter: errors at +-10/+-30 %, and the offset
                            range within which the max error stays below 1 % and 5 %
  sobol_indices.csv         S1, ST and their 95 % confidence half-widths per signal
  sobol_quantiles.csv       quantiles of the max and RMS error over the base sample
  envelope_limits.csv       per waveform and frequency, the largest amplitude within the
                            threshold
  fig_mismatch.png, fig_sobol.png, fig_envelope.png, summary.txt
  runs/                     the resumable per-batch results (store.py)
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np
import pandas as pd

from . import designs, native, report
from . import sobol as sb
from .engine import make_engine, run_part
from .simulate import FmuModel, sha256
from .store import PartStore


def progress_bar(cfg, part: str, total: int, initial: int):
    if not cfg.progress:
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, desc=f"{part:9}", unit="sim", file=sys.stderr,
                dynamic_ncols=True, smoothing=0.05)


def run_design(cfg, engine, part: str, model, design: pd.DataFrame, on_batch=None):
    """Results of a design (resuming from cfg.out/runs), joined to the design."""
    store = PartStore(cfg.out, part, model.describe(), design, model.inputs)
    done = store.n_done()
    bar = progress_bar(cfg, part, len(design), done)
    t0 = time.perf_counter()
    try:
        res = run_part(engine, store, model, design, cfg.batch_size, bar, on_batch)
    finally:
        if bar is not None:
            bar.close()
    stats = dict(samples=len(design), reused=done, computed=len(design) - done,
                 seconds=time.perf_counter() - t0)
    return design.rename_axis("sample").join(res), stats


def fmu_model(cfg) -> FmuModel:
    return FmuModel(sha256(cfg.fmu_data), tuple((n, cfg.nominal[n]) for n in cfg.nominal),
                    cfg.curve, cfg.timing, cfg.driver,
                    native.installed_sha() if cfg.driver == "native" else None,
                    geometry=cfg.geometry, temperature=cfg.temperature,
                    compensator=tuple(cfg.compensator.items()))


def sobol_problem(cfg) -> dict:
    names = list(cfg.sobol_params)
    return sb.problem(names, [cfg.sobol_bounds[n] for n in names])


def part_designs(cfg) -> dict:
    """The design of each part cfg asks for, in the order they run."""
    out = {}
    if "mismatch" in cfg.parts:
        out["mismatch"] = designs.mismatch(cfg.nominal, cfg.mismatch_params, *cfg.mismatch_range,
                                           cfg.mismatch_points, cfg.mismatch_signals,
                                           cfg.mismatch_freqs, cfg.temperature, cfg.mismatch_dT)
    if "sobol" in cfg.parts:
        prob = sobol_problem(cfg)
        X = sb.sample(prob, cfg.sobol_n, cfg.seed)
        out["sobol"] = designs.sobol(cfg.nominal, X, prob["names"], cfg.sobol_signals,
                                     cfg.sobol_freqs, cfg.temperature)
    if "envelope" in cfg.parts:
        out["envelope"] = designs.envelope(cfg.nominal, cfg.envelope_waves,
                                           cfg.envelope_amplitudes, cfg.envelope_freqs,
                                           cfg.amp_limit, cfg.amp_slew, cfg.temperature)
    return out


def run_study(cfg, on_batch=None) -> int:
    model = fmu_model(cfg)
    t_start = time.perf_counter()
    with make_engine(cfg.fmu_data, cfg.serial, cfg.workers, cfg.scheduler,
                     cfg.connect_timeout) as engine:
        engine_text = engine.describe()
        os.makedirs(cfg.out, exist_ok=True)
        print(f"study: {engine_text}; driver {cfg.driver}; nominal parameters: {cfg.params_source} "
              f"({report.parameters_text(cfg)}); output in {os.path.abspath(cfg.out)}",
              file=sys.stderr)
        results, stats = {}, {}
        for part, d in part_designs(cfg).items():
            results[part], stats[part] = run_design(cfg, engine, part, model, d, on_batch)
    wall = time.perf_counter() - t_start
    analyses = analyse(cfg, results)
    write_outputs(cfg, results, analyses)
    text = report.summary(cfg, analyses, stats, wall, engine_text)
    with open(os.path.join(cfg.out, "summary.txt"), "w") as fh:
        fh.write(text)
    print(text)
    return 0


def analyse(cfg, results: dict) -> dict:
    out = {}
    if "mismatch" in results:
        out["mismatch"] = report.mismatch_tolerance(results["mismatch"])
    if "sobol" in results:
        prob = sobol_problem(cfg)
        df = results["sobol"]
        idx, qs = [], []
        for signal, g in df.groupby("signal", sort=False):
            ind = sb.analyze(prob, g["rms_err"].to_numpy(), cfg.seed)
            idx.append(ind.assign(signal=signal).reset_index())
            base = g.iloc[sb.base_rows(len(g), prob["num_vars"])]
            for metric in ("max_err", "rms_err"):
                qs.append(dict(signal=signal, metric=metric, samples=len(base),
                               **sb.quantiles(base[metric].to_numpy())))
        out["sobol"] = pd.concat(idx, ignore_index=True)
        out["sobol_quantiles"] = pd.DataFrame(qs)
    if "envelope" in results:
        out["envelope"] = report.envelope_limits(results["envelope"], cfg.threshold)
    return out


def write_outputs(cfg, results: dict, analyses: dict) -> None:
    from . import figures

    for part, df in results.items():
        df.reset_index(names="sample").to_parquet(os.path.join(cfg.out, f"{part}.parquet"),
                                                  index=False)
    if "mismatch" in analyses:
        analyses["mismatch"].to_csv(os.path.join(cfg.out, "mismatch_tolerance.csv"), index=False)
        figures.mismatch(results["mismatch"], os.path.join(cfg.out, "fig_mismatch.png"))
    if "sobol" in analyses:
        analyses["sobol"].to_csv(os.path.join(cfg.out, "sobol_indices.csv"), index=False)
        analyses["sobol_quantiles"].to_csv(os.path.join(cfg.out, "sobol_quantiles.csv"),
                                           index=False)
        figures.sobol(results["sobol"], analyses["sobol"], analyses["sobol_quantiles"],
                      sobol_problem(cfg), os.path.join(cfg.out, "fig_sobol.png"))
    if "envelope" in analyses:
        analyses["envelope"].to_csv(os.path.join(cfg.out, "envelope_limits.csv"), index=False)
        figures.envelope(results["envelope"], cfg, os.path.join(cfg.out, "fig_envelope.png"))
