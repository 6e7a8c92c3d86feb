"""Running a design through a model in batches: serially, or on a Dask cluster.

    with make_engine(fmu_data, workers=None, scheduler=None) as engine:
        df = run_part(engine, store, model, design, batch_size, progress)

Serial: the batches run one after the other in this process. Dask: an embedded LocalCluster
with one single-threaded worker process per core, or an existing cluster at `scheduler`.
Nothing on the workers is assumed besides the Python packages (numpy, pandas, fmpy, dask):

* the study's code travels with the tasks (cloudpickle by value), so the workers need not
  have this repository;
* the FMU's bytes travel in a WorkerPlugin: the scheduler hands it to every worker that
  joins, replacements of dead workers included, and its setup extracts the FMU once into
  that worker process's own temporary folder, where every task of that process finds it.

Tasks are whole batches. At most `2 x threads` batches are in flight; each finished batch is
written to the store (store.py) by this process at once, so an interrupted run loses only the
batches in flight. When a worker dies, the scheduler gives its batches to another worker;
the batch results reach this process once per batch, whichever worker computed them.
"""

from __future__ import annotations

import os
import time
from typing import Callable

import pandas as pd

from .simulate import FmuRunner, install_fmu
from .params import StudyInputError
from .store import PartStore

PLUGIN_NAME = "ja-study-fmu"


def evaluate_batch(model, design: pd.DataFrame) -> pd.DataFrame:
    """The task: one batch of design rows through the model."""
    return model(design)


class SerialEngine:
    kind = "serial"

    def __init__(self, fmu_data: bytes | None = None):
        if fmu_data is not None:
            install_fmu(fmu_data)
        self.threads = 1

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def describe(self) -> str:
        return "serial, in this process"

    def map(self, model, batches, on_result: Callable) -> None:
        for start, stop, design in batches:
            on_result(start, stop, evaluate_batch(model, design))


def _plugin_class():
    """The plugin class, defined here so that distributed is imported for Dask runs only."""
    from distributed import WorkerPlugin

    class FmuWorkerPlugin(WorkerPlugin):
        """Carries the FMU's bytes to each worker; extracts them once per worker process."""

        name = PLUGIN_NAME

        def __init__(self, data: bytes):
            self.data = data

        def setup(self, worker):
            runner = FmuRunner(self.data)
            fmus = worker.__dict__.setdefault("ja_study_fmus", {})
            fmus[runner.sha] = runner
            counts = worker.__dict__.setdefault("ja_study_extractions", {})
            counts[runner.sha] = counts.get(runner.sha, 0) + 1

        def teardown(self, worker):
            for runner in worker.__dict__.get("ja_study_fmus", {}).values():
                runner.cleanup()

    return FmuWorkerPlugin


def worker_extractions(dask_worker) -> dict:
    """For client.run: how often each FMU was extracted in that worker process, and where."""
    return {sha: (n, dask_worker.ja_study_fmus[sha].dir)
            for sha, n in getattr(dask_worker, "ja_study_extractions", {}).items()}


class DaskEngine:
    kind = "dask"

    def __init__(self, fmu_data: bytes | None = None, workers: int | None = None,
                 scheduler: str | None = None, connect_timeout: float = 10.0):
        import cloudpickle
        import dask
        from distributed import Client, LocalCluster

        from . import __name__ as package

        cloudpickle.register_pickle_by_value(__import__(package))
        self.cluster = None
        dask.config.set({"distributed.scheduler.work-stealing": True,
                         "distributed.worker.daemon": False})
        if scheduler:
            try:
                self.client = Client(scheduler, timeout=connect_timeout)
            except (OSError, TimeoutError, ValueError) as e:
                raise StudyInputError(f"scheduler {scheduler}: not reachable within "
                                      f"{connect_timeout:g} s ({e})") from None
        else:
            import logging

            n = workers or os.cpu_count() or 1
            self.cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                        dashboard_address=None, silence_logs=logging.ERROR)
            self.client = Client(self.cluster)
        try:
            if fmu_data is not None:
                self.client.register_plugin(_plugin_class()(fmu_data), name=PLUGIN_NAME)
            self.threads = max(1, sum(self.client.nthreads().values()))
        except BaseException:
            self.close()
            raise

    def describe(self) -> str:
        where = "LocalCluster" if self.cluster is not None else self.client.scheduler.address
        return f"Dask, {where}, {len(self.client.nthreads())} workers, {self.threads} threads"

    def close(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def map(self, model, batches, on_result: Callable) -> None:
        from distributed import as_completed

        todo = iter(batches)
        spans, futures = {}, {}
        window = 2 * self.threads
        ac = as_completed()

        def submit_next() -> bool:
            try:
                start, stop, design = next(todo)
            except StopIteration:
                return False
            fut = self.client.submit(evaluate_batch, model, design, pure=False,
                                     key=f"batch-{start}-{stop}-{time.monotonic_ns()}")
            spans[fut.key], futures[fut.key] = (start, stop), fut
            ac.add(fut)
            return True

        for _ in range(window):
            if not submit_next():
                break
        try:
            for fut in ac:
                result = fut.result()
                start, stop = spans.pop(fut.key)
                futures.pop(fut.key).release()
                on_result(start, stop, result)
                submit_next()
        finally:  # interrupted or failed: drop what is still in flight
            ac.clear()
            if futures:
                self.client.cancel(list(futures.values()))


def make_engine(fmu_data: bytes | None, serial: bool = False, workers: int | None = None,
                scheduler: str | None = None, connect_timeout: float = 10.0):
    if serial:
        return SerialEngine(fmu_data)
    return DaskEngine(fmu_data, workers=workers, scheduler=scheduler,
                      connect_timeout=connect_timeout)


def run_part(engine, store: PartStore, model, design: pd.DataFrame, batch_size: int,
             progress=None, on_batch: Callable | None = None) -> pd.DataFrame:
    """Computes what the store lacks, writing each batch as it arrives; returns all results.

    progress: a tqdm-like bar (update(n)) or None. on_batch(start, stop): called after each
    batch is written (tests use it to interrupt or to kill a worker).
    """
    pending = store.pending(batch_size)
    batches = ((a, b, design.iloc[a:b]) for a, b in pending)

    def done(start, stop, result):
        store.write(start, stop, result)
        if progress is not None:
            progress.update(stop - start)
        if on_batch is not None:
            on_batch(start, stop)

    engine.map(model, batches, done)
    return store.load()
