"""Results on disk, one Parquet file per finished batch, keyed by sample index.

A part of the study (mismatch, sobol, envelope, ...) is a design (one row per sample) and a
model that maps design rows to outputs. Its results live in

    <out>/runs/<part>-<key>/batch-<start>-<stop>.parquet     samples start .. stop-1

where key is the SHA-256 of the model's description (including the FMU's hash) and of the
design columns the model reads: exactly what determines the numbers, so different arguments never
share a folder and the same arguments always find their earlier batches. Which batches exist
is read from the file names; a batch is written to a temporary name and renamed when complete,
so a run that is killed leaves finished batches or nothing. A re-run computes only the sample
indices no batch file covers, in new batches of any size.
"""

from __future__ import annotations

import hashlib
import json
import os
import re

import numpy as np
import pandas as pd

BATCH_RE = re.compile(r"^batch-(\d{9})-(\d{9})\.parquet$")


def design_key(description: dict, design: pd.DataFrame) -> str:
    h = hashlib.sha256()
    h.update(json.dumps(description, sort_keys=True, default=str).encode())
    for name in design.columns:
        col = design[name].to_numpy()
        h.update(f"\0{name}\0{col.dtype.str}\0{len(col)}\0".encode())
        if col.dtype.kind in "biuf":  # numbers: their bytes
            h.update(np.ascontiguousarray(col).tobytes())
        else:  # labels: their text
            h.update("\x1f".join(map(str, col)).encode())
    return h.hexdigest()


class PartStore:
    def __init__(self, out: str, part: str, description: dict, design: pd.DataFrame,
                 inputs=None):
        """inputs: the design columns the model reads (default: all); only they and the
        model's description enter the key, so that labels may change."""
        self.part = part
        self.n = len(design)
        self.key = design_key(description, design if inputs is None else design[list(inputs)])
        self.dir = os.path.join(out, "runs", f"{part}-{self.key[:16]}")
        os.makedirs(self.dir, exist_ok=True)
        meta = os.path.join(self.dir, "meta.json")
        if not os.path.exists(meta):
            _atomic_write(meta, json.dumps(dict(part=part, key=self.key, samples=self.n,
                                                description=description),
                                           indent=1, sort_keys=True, default=str).encode())
        for name in os.listdir(self.dir):  # leftovers of a run killed while writing
            if name.startswith(".tmp-"):
                os.remove(os.path.join(self.dir, name))

    # ------------------------------------------------------------------ what is there
    def done(self) -> list[tuple[int, int]]:
        """Sorted (start, stop) of the batch files; they never overlap."""
        ranges = []
        for name in os.listdir(self.dir):
            m = BATCH_RE.match(name)
            if m:
                ranges.append((int(m.group(1)), int(m.group(2))))
        ranges.sort()
        for (a0, a1), (b0, b1) in zip(ranges, ranges[1:]):
            if b0 < a1:
                raise RuntimeError(f"{self.dir}: batches {a0}-{a1} and {b0}-{b1} overlap")
        if ranges and (ranges[0][0] < 0 or ranges[-1][1] > self.n):
            raise RuntimeError(f"{self.dir}: batch outside 0..{self.n}")
        return ranges

    def n_done(self) -> int:
        return sum(b - a for a, b in self.done())

    def pending(self, batch_size: int) -> list[tuple[int, int]]:
        """The missing sample indices as contiguous batches of at most batch_size."""
        gaps, pos = [], 0
        for a, b in self.done() + [(self.n, self.n)]:
            if a > pos:
                gaps.append((pos, a))
            pos = max(pos, b)
        out = []
        for a, b in gaps:
            out += [(s, min(s + batch_size, b)) for s in range(a, b, batch_size)]
        return out

    # ------------------------------------------------------------------ writing, reading
    def path(self, start: int, stop: int) -> str:
        return os.path.join(self.dir, f"batch-{start:09d}-{stop:09d}.parquet")

    def write(self, start: int, stop: int, result: pd.DataFrame) -> None:
        idx = result.index.to_numpy()
        if len(result) != stop - start or not np.array_equal(idx, np.arange(start, stop)):
            raise RuntimeError(f"batch {start}-{stop} returned samples {idx[:3]}...")
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.table({"sample": idx, **{c: result[c].to_numpy() for c in result.columns}})
        tmp = os.path.join(self.dir, f".tmp-{start}-{stop}-{os.getpid()}.parquet")
        pq.write_table(table, tmp)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, self.path(start, stop))

    def load(self) -> pd.DataFrame:
        """All results, indexed by sample; every sample exactly once or an error."""
        frames = [pd.read_parquet(self.path(a, b)) for a, b in self.done()]
        if not frames:
            raise RuntimeError(f"{self.dir}: no results")
        df = pd.concat(frames, ignore_index=True)
        s = df["sample"].to_numpy()
        if len(s) != self.n or not np.array_equal(s, np.arange(self.n)):
            raise RuntimeError(f"{self.dir}: results cover {len(np.unique(s))} distinct of "
                               f"{self.n} samples in {len(s)} rows")
        return df.set_index("sample")


def _atomic_write(path: str, data: bytes) -> None:
    tmp = f"{path}.tmp-{os.getpid()}"
    with open(tmp, "wb") as fh:
        fh.write(data)
    os.replace(tmp, path)
