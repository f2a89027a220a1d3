"""A sweep's result store: one row per finished trial, keyed by its configuration hash.

Two formats, chosen by the path (docs/experiments.md, "Parameter sweeps"):

- ``*.jsonl``: JSON lines, one row appended (flushed, fsynced) per trial. A sweep killed in the
  middle of a write leaves at most a torn last line, which reading skips (with a log line):
  that trial is simply run again.
- ``*.parquet`` (a folder): one Parquet file per trial (pyarrow), ``<key>.parquet``, written to
  a temporary name and renamed, so a file that exists is whole. ``rows()`` reads them all.

A row holds the trial's identity (key, point, subject, seed, condition, ``param.<key>``
columns), its scalar figures, ``report_json`` (the whole report) and ``worker``. A second row
for a key already stored is not written (``append`` returns False).
"""

from __future__ import annotations

import json
import logging
import math
import os
from pathlib import Path
from typing import Any

log = logging.getLogger("adaptive_guide.experiments.sweep")


class JsonlStore:
    """JSON-lines store (``path`` ends in .jsonl)."""

    format = "jsonl"

    def __init__(self, path: str | Path):
        self.path = Path(path).resolve()
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._keys = {r["key"] for r in self.rows()}

    def rows(self) -> list[dict]:
        """Every whole row, in the order written; a torn or foreign line is skipped."""
        if not self.path.exists():
            return []
        out = []
        for i, line in enumerate(self.path.read_text(encoding="utf-8").splitlines()):
            if not line.strip():
                continue
            try:
                row = json.loads(line)
            except json.JSONDecodeError:
                log.warning("%s line %d: not a whole JSON row (a killed write?): skipped",
                            self.path, i + 1)  # fmt: skip
                continue
            if isinstance(row, dict) and "key" in row:
                out.append(row)
        return out

    def done(self) -> set[str]:
        """The keys of the stored trials."""
        return set(self._keys)

    def append(self, row: dict) -> bool:
        """Store ``row`` (at once, on disk); False if its key is stored already."""
        if row["key"] in self._keys:
            return False
        text = json.dumps(_json_safe(row), sort_keys=True)
        with open(self.path, "a+b") as f:
            # a torn line left by a killed sweep: start ours on a line of its own
            f.seek(0, os.SEEK_END)
            if f.tell() > 0:
                f.seek(-1, os.SEEK_END)
                if f.read(1) != b"\n":
                    f.write(b"\n")
            f.write(text.encode("utf-8") + b"\n")
            f.flush()
            os.fsync(f.fileno())
        self._keys.add(row["key"])
        return True


class ParquetStore:
    """Parquet store: the folder ``path`` (ends in .parquet), one file per trial."""

    format = "parquet"

    def __init__(self, path: str | Path):
        self.path = Path(path).resolve()
        self.path.mkdir(parents=True, exist_ok=True)
        self._keys = {p.stem for p in self.path.glob("*.parquet")}

    def rows(self) -> list[dict]:
        import pyarrow.parquet as pq

        out = []
        for p in sorted(self.path.glob("*.parquet")):
            out.extend(_from_parquet(r) for r in pq.read_table(p).to_pylist())
        return sorted(out, key=lambda r: r.get("stored_seq", 0))

    def done(self) -> set[str]:
        return set(self._keys)

    def append(self, row: dict) -> bool:
        import pyarrow as pa
        import pyarrow.parquet as pq

        key = row["key"]
        if key in self._keys:
            return False
        flat = {k: _parquet_value(v) for k, v in _json_safe(row).items()}
        flat["stored_seq"] = len(self._keys)
        tmp = self.path / f".{key}.parquet.tmp"
        pq.write_table(pa.Table.from_pylist([flat]), tmp)
        os.replace(tmp, self.path / f"{key}.parquet")
        self._keys.add(key)
        return True


def open_store(path: str | Path) -> JsonlStore | ParquetStore:
    """The store at ``path``: .jsonl -> JSON lines, .parquet -> Parquet folder."""
    p = Path(path)
    if p.suffix == ".jsonl":
        return JsonlStore(p)
    if p.suffix == ".parquet":
        return ParquetStore(p)
    raise ValueError(f"{path}: a result store ends in .jsonl or .parquet")


def _json_safe(x: Any) -> Any:
    """NaN and inf as None (JSON has neither), nested containers too."""
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_json_safe(v) for v in x]
    return x


def _parquet_value(v: Any) -> Any:
    """Scalars as they are; lists and mappings as JSON text (one schema per file, so a
    column's type may differ between trials without breaking the store)."""
    if v is None or isinstance(v, bool | int | float | str):
        return v
    return "json:" + json.dumps(v, sort_keys=True)


def _from_parquet(row: dict) -> dict:
    out = {}
    for k, v in row.items():
        out[k] = json.loads(v[5:]) if isinstance(v, str) and v.startswith("json:") else v
    return out
