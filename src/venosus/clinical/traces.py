"""Strict readers for measured time histories (CSV): maximum-velocity and diameter traces.

File format: a header row naming the columns with their units, then one sample per row::

    t_s,vmax_cm_s            t_s,d_mm
    0.000,52.1               0.000,1.61
    0.005,55.3               0.005,1.62

Blank lines and lines starting with ``#`` are skipped. Values are converted to SI on reading. Every
error names the file, the line of the file (counted from 1, the header included), the column, the value
found and what was expected: a missing or misspelt header, a row with the wrong number of fields, a
value that is not a finite number, time that does not strictly increase, a gap in the sampling (an
interval more than ``gap_factor`` times the median interval), a non-positive diameter, or fewer than
``MIN_SAMPLES`` samples.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from venosus.errors import InputError
from venosus.io.text import read_text
from venosus.io.schema import suggest

MIN_SAMPLES = 4
#: an interval longer than this many median intervals is reported as a gap
GAP_FACTOR = 3.0


@dataclass(frozen=True)
class Trace:
    """A sampled history in SI: times ``t`` (s), values ``y`` (SI unit ``unit``), source file."""

    t: np.ndarray
    y: np.ndarray
    unit: str
    source: str


def read_trace(path, value_column: str, scale: float, unit: str, *, positive: bool = False,
               gap_factor: float = GAP_FACTOR, what: str = "value") -> Trace:
    """Read a two-column CSV ``t_s,<value_column>``; values are multiplied by ``scale`` into SI."""
    path = Path(path)
    src = str(path)
    text = read_text(path, f"trace (a CSV with columns t_s,{value_column})")
    expected = ["t_s", value_column]
    header, rows = None, []
    for lineno, fields in _records(text):
        if header is None:
            header = [f.strip() for f in fields]
            if header != expected:
                hint = "".join(suggest(h, expected) for h in header if h not in expected)
                raise InputError(f"{src}: line {lineno}: header {','.join(header)!r} does not match the "
                                 f"expected columns {','.join(expected)!r}{hint}")
            continue
        if len(fields) != 2:
            raise InputError(f"{src}: line {lineno}: {len(fields)} fields {','.join(fields)!r}; "
                             f"expected 2 (t_s,{value_column})")
        t = _number(src, lineno, "t_s", fields[0], "a time in seconds")
        v = _number(src, lineno, value_column, fields[1], f"a {what} in {value_column.split('_', 1)[1]}")
        if positive and v <= 0.0:
            raise InputError(f"{src}: line {lineno}, column '{value_column}': {fields[1].strip()!r} is not a "
                             f"valid {what} (expected > 0)")
        if rows and t <= rows[-1][1]:
            raise InputError(f"{src}: line {lineno}, column 't_s': {fields[0].strip()!r} s is not after the "
                             f"previous time {rows[-1][1]!r} s at row {rows[-1][0]} (expected strictly "
                             f"increasing times)")
        rows.append((lineno, t, v))
    if header is None:
        raise InputError(f"{src}: empty file (expected a header t_s,{value_column} and samples)")
    if len(rows) < MIN_SAMPLES:
        raise InputError(f"{src}: {len(rows)} samples; expected at least {MIN_SAMPLES}")
    lines = [r[0] for r in rows]
    t = np.array([r[1] for r in rows])
    y = np.array([r[2] for r in rows]) * scale
    dt = np.diff(t)
    med = float(np.median(dt))
    big = np.flatnonzero(dt > gap_factor * med)
    if big.size:
        i = int(big[0])
        raise InputError(f"{src}: lines {lines[i]}-{lines[i + 1]}, column 't_s': gap of {dt[i]:.6g} s between "
                         f"{t[i]!r} s and {t[i + 1]!r} s (expected samples without gaps: at most "
                         f"{gap_factor:g} x the median interval {med:.6g} s)")
    return Trace(t=t, y=y, unit=unit, source=src)


def read_vmax_trace(path, **kw) -> Trace:
    """Maximum-velocity trace ``t_s,vmax_cm_s`` -> m/s (negative values, i.e. reversed flow, allowed)."""
    return read_trace(path, "vmax_cm_s", 0.01, "m/s", what="velocity", **kw)


def read_diameter_trace(path, **kw) -> Trace:
    """Diameter trace ``t_s,d_mm`` -> m (every diameter must be > 0)."""
    return read_trace(path, "d_mm", 1e-3, "m", positive=True, what="diameter", **kw)


def _records(text: str):
    for lineno, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        yield lineno, next(csv.reader([line]))


def _number(src: str, lineno: int, column: str, field: str, expected: str) -> float:
    try:
        v = float(field)
    except ValueError:
        v = None
    if v is None or not math.isfinite(v):
        what = "is not a number" if v is None else "is not finite"
        raise InputError(f"{src}: line {lineno}, column '{column}': {field.strip()!r} {what} (expected {expected})")
    return v
