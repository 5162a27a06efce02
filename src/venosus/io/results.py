"""Result writers: probe tables written row by row (so an interrupted run keeps its rows) and JSON
summaries (numbers converted to plain floats, non-finite values as null)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np


class CsvRowWriter:
    """A CSV file written as rows arrive; flushed every ``every`` rows and on :meth:`flush`."""

    def __init__(self, path: Path, columns: list[str], every: int = 200):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._fh = self.path.open("w")
        self._fh.write(",".join(columns) + "\n")
        self._n = 0
        self._every = every
        self.last_t: float | None = None  #: time of the last row written (None: header only)

    @property
    def rows(self) -> int:
        """Data rows written so far."""
        return self._n

    def row(self, t: float, values) -> None:
        self._fh.write(f"{t:.9g}," + ",".join(f"{v:.9g}" for v in values) + "\n")
        self._n += 1
        self.last_t = float(t)
        if self._n % self._every == 0:
            self._fh.flush()

    def flush(self) -> None:
        self._fh.flush()

    def close(self) -> None:
        self._fh.close()


def plain(x):
    """``x`` with numpy numbers as plain Python numbers and non-finite floats as None (strict JSON)."""
    if isinstance(x, dict):
        return {str(k): plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, np.ndarray)):
        return [plain(v) for v in x]
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    return x


def write_json(path: Path, data: dict) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(plain(data), indent=2) + "\n")
    return path
