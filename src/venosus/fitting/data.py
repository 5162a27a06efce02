"""Inflation(-extension) test data: a strict CSV reader with units in the column names.

Columns (one of each group, units after the underscore):

* pressure ``p_Pa`` | ``p_kPa`` | ``p_mmHg`` (transmural, >= 0, monotone: increasing or
  decreasing steps, as in the thesis' stepwise decrease, Secs. 6.2.1, 7.2.2);
* radius ``ri_m`` | ``ri_mm`` | ``ri_um`` or diameter ``di_m`` | ``di_mm`` (inner);
* optional reduced axial force ``Fz_N`` | ``Fz_mN`` (Eq. 7.14).

Metadata lines before the header, ``# key = value`` with units in the key as for columns:
``lambda_z``, ``Ri_mm``/``Ri_m``, ``Ro_mm``/``Ro_m``, ``H_mm``/``H_m``, ``A0_mm2``/``A0_m2``,
``ri_over_h``; other ``#`` lines are comments. Everything is converted to SI. Every error names the
file, the line and column, the value and what was expected.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from venosus.errors import InputError
from venosus.io.text import read_text
from venosus.io.schema import suggest

from venosus.units import MMHG

UNITS = {
    "p": {"Pa": 1.0, "kPa": 1e3, "mmHg": MMHG},
    "ri": {"m": 1.0, "mm": 1e-3, "um": 1e-6},
    "di": {"m": 0.5, "mm": 0.5e-3},
    "Fz": {"N": 1.0, "mN": 1e-3},
    "ro": {"m": 1.0, "mm": 1e-3},  # written by 'wall inflate'; read and ignored
}
META_UNITS = {
    "Ri": {"m": 1.0, "mm": 1e-3}, "Ro": {"m": 1.0, "mm": 1e-3}, "H": {"m": 1.0, "mm": 1e-3},
    "A0": {"m2": 1.0, "mm2": 1e-6},
}
META_PLAIN = ("lambda_z", "ri_over_h")
_META = re.compile(r"^#\s*([A-Za-z_][A-Za-z0-9_]*)\s*=\s*(\S.*?)\s*$")


@dataclass(frozen=True)
class InflationData:
    """Pressure (Pa), inner radius (m), optional reduced axial force (N), in file order.

    ``lines`` are the file line numbers of the rows (for messages); ``meta`` holds SI metadata
    (``lambda_z``, ``Ri``, ``Ro``, ``H``, ``A0``, ``ri_over_h``) found in the file.
    """

    p: np.ndarray
    ri: np.ndarray
    Fz: np.ndarray | None = None
    source: str = "data"
    lines: tuple = ()
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        p = np.asarray(self.p, dtype=float)
        ri = np.asarray(self.ri, dtype=float)
        Fz = None if self.Fz is None else np.asarray(self.Fz, dtype=float)
        lines = tuple(self.lines) or tuple(range(1, p.size + 1))
        for name, v in (("p", p), ("ri", ri), ("Fz", Fz)):
            object.__setattr__(self, name, v)
        object.__setattr__(self, "lines", lines)
        validate(self)

    @property
    def n(self) -> int:
        return int(self.p.size)

    def order(self) -> np.ndarray:
        """Indices that sort the points by increasing pressure."""
        return np.argsort(self.p, kind="stable")

    def subset(self, idx) -> InflationData:
        """The points ``idx`` (e.g. a bootstrap resample), validation of monotonicity skipped."""
        idx = np.asarray(idx)
        new = object.__new__(InflationData)
        for name, v in (("p", self.p[idx]), ("ri", self.ri[idx]),
                        ("Fz", None if self.Fz is None else self.Fz[idx]), ("source", self.source),
                        ("lines", tuple(np.asarray(self.lines)[idx])), ("meta", dict(self.meta))):
            object.__setattr__(new, name, v)
        return new


def _where(data, i, col=None):
    c = f", column '{col}'" if col else ""
    return f"{data.source}: line {data.lines[i]}{c}"


def validate(data: InflationData, radius_noise: float = 0.01) -> None:
    """Check lengths, finiteness, p >= 0, monotone pressure steps and radii growing with pressure.

    A radius may drop by up to ``radius_noise`` times the largest radius between consecutive
    points of increasing pressure (measurement noise); more is an error.
    """
    if not (isinstance(radius_noise, (int, float)) and math.isfinite(radius_noise) and 0 <= radius_noise <= 0.5):
        raise InputError(f"--radius-noise {radius_noise!r}: expected a finite fraction 0 ... 0.5 of the largest radius")
    p, ri, Fz = data.p, data.ri, data.Fz
    if p.ndim != 1 or ri.shape != p.shape or (Fz is not None and Fz.shape != p.shape):
        raise InputError(f"{data.source}: pressure, radius and force columns must have equal lengths")
    if p.size < 2:
        raise InputError(f"{data.source}: {p.size} data point(s), expected at least 2")
    for name, v in (("p", p), ("ri", ri), ("Fz", Fz)):
        if v is not None and not np.all(np.isfinite(v)):
            i = int(np.argmax(~np.isfinite(v)))
            raise InputError(f"{_where(data, i, name)}: value {v[i]} is not finite")
    if np.any(p < 0):
        i = int(np.argmax(p < 0))
        raise InputError(f"{_where(data, i, 'p')}: negative transmural pressure {p[i]:g} Pa "
                         "(expected >= 0; subtract the offset of the unloaded state, Sec. 6.2.1)")
    if np.any(ri <= 0):
        i = int(np.argmax(ri <= 0))
        raise InputError(f"{_where(data, i, 'ri')}: radius {ri[i]:g} m, expected > 0")
    d = np.diff(p)
    up = np.sum(d > 0) >= np.sum(d < 0)
    bad = (d <= 0) if up else (d >= 0)
    if np.any(bad):
        i = int(np.argmax(bad)) + 1
        trend = "increasing" if up else "decreasing"
        raise InputError(f"{_where(data, i, 'p')}: pressure {p[i]:g} Pa after {p[i - 1]:g} Pa is out "
                         f"of order (expected strictly {trend} steps)")
    o = np.argsort(p)
    drop = -np.diff(ri[o])
    tol = radius_noise * float(np.max(ri))
    if np.any(drop > tol):
        k = int(np.argmax(drop > tol)) + 1
        i = int(o[k])
        raise InputError(f"{_where(data, i, 'ri')}: inner radius {ri[i]:g} m shrinks by {drop[k - 1]:g} m "
                         f"while the pressure rises to {p[i]:g} Pa (more than the noise allowance "
                         f"{tol:g} m)")
    rise = float(ri[o[-1]] - ri[o[0]])
    if not rise > tol:
        raise InputError(f"{data.source}: the inner radius rises by {rise:.3g} m from {p[o[0]]:g} to {p[o[-1]]:g} Pa, "
                         f"not more than the noise allowance {tol:.3g} m (--radius-noise): no wall law can be "
                         f"fitted to data that do not rise with pressure")


def _unit(col: str, table: dict, source: str, line: int) -> tuple[str, float]:
    q, _, unit = col.partition("_")
    if q not in table or not unit:
        raise InputError(f"{source}: line {line}, column '{col}': unknown column (expected "
                         f"{', '.join(f'{k}_<unit>' for k in table)}){suggest(col, _all_names(table))}")
    if unit not in table[q]:
        raise InputError(f"{source}: line {line}, column '{col}': unknown unit '{unit}' for {q} "
                         f"(expected one of {', '.join(table[q])})")
    return q, table[q][unit]


def _all_names(table):
    return [f"{q}_{u}" for q in table for u in table[q]]


def _parse_meta(key: str, value: str, source: str, line: int) -> tuple[str, float]:
    where = f"{source}: line {line}, metadata '{key}'"
    try:
        v = float(value)
    except ValueError:
        raise InputError(f"{where}: '{value}' is not a number") from None
    if key in META_PLAIN:
        name, f = key, 1.0
    else:
        name, _, unit = key.partition("_")
        if name not in META_UNITS:
            raise InputError(f"{where}: unknown key (expected {', '.join(META_PLAIN)} or "
                             f"{', '.join(_all_names(META_UNITS))})"
                             f"{suggest(key, list(META_PLAIN) + _all_names(META_UNITS))}")
        if unit not in META_UNITS[name]:
            raise InputError(f"{where}: unknown unit '{unit}' (expected {', '.join(META_UNITS[name])})")
        f = META_UNITS[name][unit]
    if not (np.isfinite(v) and v > 0):
        raise InputError(f"{where}: {value} must be a positive number")
    return name, v * f


def read_inflation_csv(path: str | Path, radius_noise: float = 0.01) -> InflationData:
    """Read an inflation(-extension) CSV file (see the module docstring) into SI arrays."""
    path = Path(path)
    source = str(path)
    text = read_text(path, "data file").splitlines()
    meta: dict = {}
    body: list[tuple[int, str]] = []
    for k, line in enumerate(text, start=1):
        s = line.strip()
        if not s:
            continue
        if s.startswith("#"):
            m = _META.match(s)
            if m and not body:
                name, v = _parse_meta(m.group(1), m.group(2), source, k)
                meta[name] = v
            continue
        body.append((k, line))
    if not body:
        raise InputError(f"{source}: no header line and no data (expected columns such as p_mmHg,ri_mm)")
    head_line, head = body[0]
    cols = [c.strip() for c in next(csv.reader([head]))]
    qty: dict[str, tuple[int, float, str]] = {}
    for j, col in enumerate(cols):
        q, f = _unit(col, UNITS, source, head_line)
        key = "ri" if q in ("ri", "di") else q
        if key in qty:
            raise InputError(f"{source}: line {head_line}, column '{col}': {key} given twice "
                             f"(also as '{qty[key][2]}')")
        qty[key] = (j, f, col)
    qty.pop("ro", None)
    for need in ("p", "ri"):
        if need not in qty:
            what = "pressure (p_Pa, p_kPa or p_mmHg)" if need == "p" else "radius (ri_mm, ri_m or di_mm)"
            raise InputError(f"{source}: line {head_line}: missing {what} column; found {', '.join(cols)}")
    values = {k: [] for k in qty}
    lines = []
    for k, line in body[1:]:
        cells = [c.strip() for c in next(csv.reader([line]))]
        if len(cells) != len(cols):
            raise InputError(f"{source}: line {k}: {len(cells)} values, expected {len(cols)} ({', '.join(cols)})")
        for key, (j, f, col) in qty.items():
            try:
                values[key].append(float(cells[j]) * f)
            except ValueError:
                raise InputError(f"{source}: line {k}, column '{col}': '{cells[j]}' is not a number") from None
        lines.append(k)
    data = object.__new__(InflationData)
    for name, v in (("p", np.array(values["p"])), ("ri", np.array(values["ri"])),
                    ("Fz", np.array(values["Fz"]) if "Fz" in values else None), ("source", source),
                    ("lines", tuple(lines)), ("meta", meta)):
        object.__setattr__(data, name, v)
    validate(data, radius_noise)
    return data


def write_inflation_csv(path: str | Path, data: InflationData, comment: str = "") -> None:
    """Write data as p_mmHg, ri_mm[, Fz_mN] with SI metadata converted to mm (readable by the reader)."""
    out = [f"# {line}" for line in comment.splitlines() if line.strip()]
    for k, v in data.meta.items():
        if k in META_PLAIN:
            out.append(f"# {k} = {v:.10g}")
        else:
            unit = "mm2" if k == "A0" else "mm"
            out.append(f"# {k}_{unit} = {v / META_UNITS[k][unit]:.10g}")
    cols = ["p_mmHg", "ri_mm"] + (["Fz_mN"] if data.Fz is not None else [])
    out.append(",".join(cols))
    for i in range(data.n):
        row = [f"{data.p[i] / MMHG:.8g}", f"{data.ri[i] * 1e3:.8g}"]
        if data.Fz is not None:
            row.append(f"{data.Fz[i] * 1e3:.8g}")
        out.append(",".join(row))
    Path(path).write_text("\n".join(out) + "\n", encoding="utf-8")
