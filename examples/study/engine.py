"""Running a design through a model in batches: serially, or on a Dask cluster.

    with make_engine(fmu_data, workers=None, scheduler=None) as engine:
        df = run_part(engine, store, model, design, batch_size, progress)

Serial: the batches run one after the other in this process. Dask: an embedded LocalCluster
with one single-threaded worker process per core, or an existing cluster at `scheduler`.
Nothing is assumed of the cluster's machines besides the Python packages (numpy, pandas,
fmpy, dask and distributed) and, for the native driver, the client's operating system and
processor; no file system is shared:

* the FMU's bytes travel in a worker plugin (distributed's UploadFile), which the scheduler
  hands to every worker that joins, replacements of dead workers included: each worker keeps
  the file in its own local directory, and the first task in that worker process extracts
  it into a folder there, where every later task of the process finds it;
* the native driver's compiled module (native.py) travels the same way, the bytes of the
  client's installed copy: each worker process loads it from its local directory;
* on an existing cluster, the study's own code travels too (client.upload_file of a zip of
  this package); a LocalCluster's worker processes import it from this process's path.

Tasks are whole batches of at most `batch_size` simulations, fewer (down to MIN_BATCH) where
a part would otherwise have fewer than 2 batches per worker thread (batch_for), so that a
small part still spreads over the cluster. At most 2 batches per worker thread (of the cluster as it is
at the time) are in flight; each finished batch is written to the store (store.py) by this process at
once, so an interrupted run loses only the batches in flight. When a worker dies, the scheduler gives its batches to another worker;
the batch results reach this process once per batch, whichever worker computed them.
"""

from __future__ import annotations

import io
import math
import os
import tempfile
import time
import zipfile
from typing import Callable

import pandas as pd

from . import native, simulate
from .params import StudyInputError
from .store import PartStore


def evaluate_batch(model, design: pd.DataFrame) -> pd.DataFrame:
    """The task: one batch of design rows through the model."""
    return model(design)


class SerialEngine:
    kind = "serial"

    def __init__(self, fmu_data: bytes | None = None):
        if fmu_data is not None:
            simulate.install_fmu(fmu_data)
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


def cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def worker_extractions() -> dict:
    """For client.run: how often each FMU was extracted in that process, and where."""
    return {sha: (n, simulate._RUNNERS[sha].dir) for sha, n in simulate.EXTRACTIONS.items()}


def worker_drivers() -> dict:
    """For client.run: the native driver modules this process loaded, and from where."""
    return dict(native.LOADED_FROM)


def code_zip(folder: str) -> str:
    """A zip of this package (its .py files) in folder, for client.upload_file."""
    here = os.path.dirname(os.path.abspath(__file__))
    package = os.path.basename(here)
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for name in sorted(os.listdir(here)):
            if name.endswith(".py"):
                z.write(os.path.join(here, name), f"{package}/{name}")
    path = os.path.join(folder, f"ja_study_code_{simulate.sha256(buf.getvalue())[:12]}.zip")
    with open(path, "wb") as fh:
        fh.write(buf.getvalue())
    return path


class DaskEngine:
    kind = "dask"

    def __init__(self, fmu_data: bytes | None = None, workers: int | None = None,
                 scheduler: str | None = None, connect_timeout: float = 10.0):
        from distributed import Client, LocalCluster
        from distributed.diagnostics.plugin import UploadFile

        self.cluster = None
        if scheduler:
            try:
                self.client = Client(scheduler, timeout=connect_timeout)
            except (OSError, TimeoutError, ValueError) as e:
                raise StudyInputError(f"scheduler {scheduler}: not reachable within "
                                      f"{connect_timeout:g} s ({e})") from None
        else:
            import logging

            n = workers or cores()
            self.cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                        dashboard_address=":0", silence_logs=logging.ERROR)
            self.client = Client(self.cluster)
        try:
            with tempfile.TemporaryDirectory() as tmp:
                if scheduler:
                    self.client.upload_file(code_zip(tmp))
                if fmu_data is not None:
                    sha = simulate.sha256(fmu_data)
                    path = os.path.join(tmp, simulate.fmu_file_name(sha))
                    with open(path, "wb") as fh:
                        fh.write(fmu_data)
                    self.client.register_plugin(UploadFile(path, load=False),
                                                name=f"ja-study-fmu-{sha[:16]}")
                driver = native.installed_data()
                if driver is not None:  # the native driver, if this process has it
                    sha = native.sha256(driver)
                    path = os.path.join(tmp, native.shipped_name(sha, native.installed_file()))
                    with open(path, "wb") as fh:
                        fh.write(driver)
                    self.client.register_plugin(UploadFile(path, load=False),
                                                name=f"ja-study-driver-{sha[:16]}")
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
        ac = as_completed()

        size = dict(threads=self.threads, asked=time.monotonic())

        def window() -> int:  # the cluster may grow or shrink: asked again once a second
            now = time.monotonic()
            if now - size["asked"] > 1.0:
                size.update(threads=max(1, sum(self.client.nthreads().values())), asked=now)
            return 2 * size["threads"]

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

        def top_up() -> None:
            n = window()
            while len(futures) < n and submit_next():
                pass

        top_up()
        try:
            for fut in ac:
                result = fut.result()
                start, stop = spans.pop(fut.key)
                futures.pop(fut.key).release()
                on_result(start, stop, result)
                top_up()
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


#: the smallest batch batch_for makes of a larger one: with the native driver, about twice
#: the client's and the scheduler's cost per batch in a worker's time (bench.py)
MIN_BATCH = 32


def batch_for(todo: int, batch_size: int, threads: int) -> int:
    """The batch size for `todo` simulations: batch_size, or less where that gives fewer than
    2 batches per worker thread, but not less than MIN_BATCH (or batch_size if smaller)."""
    per_thread = math.ceil(todo / (2 * max(1, threads)))
    return max(1, min(batch_size, max(per_thread, MIN_BATCH)))


def run_part(engine, store: PartStore, model, design: pd.DataFrame, batch_size: int,
             progress=None, on_batch: Callable | None = None) -> pd.DataFrame:
    """Computes what the store lacks, writing each batch as it arrives; returns all results.

    progress: a tqdm-like bar (update(n)) or None. on_batch(start, stop): called after each
    batch is written (tests use it to interrupt or to kill a worker).
    """
    todo = sum(b - a for a, b in store.pending(batch_size))
    pending = store.pending(batch_for(todo, batch_size, engine.threads))
    batches = ((a, b, design.iloc[a:b]) for a, b in pending)

    def done(start, stop, result):
        store.write(start, stop, result)
        if progress is not None:
            progress.update(stop - start)
        if on_batch is not None:
            on_batch(start, stop)

    engine.map(model, batches, done)
    return store.load()
