"""Time signals for boundary conditions: constant, Gaussian pulse (Eq. 9.69), periodic table, Fourier.

A signal is a frozen object with ``__call__(t)`` (numpy) and ``encode()`` giving ``(kind, data)``,
a flat float array that :func:`venosus.oned.kernels.signal_value` evaluates inside the compiled time
loop with the same formula. Periodic tables interpolate linearly between their points (as openBF does)
and wrap around with the period.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from venosus.errors import InputError
from venosus.io.schema import Section

CONSTANT, GAUSSIAN, TABLE, FOURIER = 0, 1, 2, 3


@dataclass(frozen=True)
class Constant:
    value: float

    def __call__(self, t):
        return np.full_like(np.asarray(t, dtype=float), self.value)

    def encode(self):
        return CONSTANT, np.array([self.value])

    period = None


@dataclass(frozen=True)
class Gaussian:
    """g(t) = peak exp(-(t - t0)^2 / (2 sigma^2)) (Eq. 9.69)."""

    peak: float
    t0: float
    sigma: float

    def __call__(self, t):
        return self.peak * np.exp(-0.5 * ((np.asarray(t) - self.t0) / self.sigma) ** 2)

    def encode(self):
        return GAUSSIAN, np.array([self.peak, self.t0, self.sigma])

    period = None


@dataclass(frozen=True)
class PeriodicTable:
    """Periodic linear interpolation of (t, value) samples over one period."""

    t: tuple
    values: tuple
    period: float

    def _arrays(self):
        t = np.asarray(self.t, float)
        v = np.asarray(self.values, float)
        if t[-1] < t[0] + self.period:  # close the period with the first value
            t = np.append(t, self.period + t[0])
            v = np.append(v, v[0])
        return t, v

    def __call__(self, t):
        tt, vv = self._arrays()
        tau = tt[0] + np.mod(np.asarray(t, float) - tt[0], self.period)
        return np.interp(tau, tt, vv)

    def encode(self):
        tt, vv = self._arrays()
        return TABLE, np.concatenate([[self.period, len(tt)], tt, vv])


@dataclass(frozen=True)
class Fourier:
    """g(t) = mean + sum_k a_k cos(2 pi k t / T) + b_k sin(2 pi k t / T)."""

    period: float
    mean: float
    cos: tuple = ()
    sin: tuple = ()

    def __call__(self, t):
        t = np.asarray(t, float)
        out = np.full_like(t, self.mean)
        w = 2.0 * np.pi / self.period
        for k, a in enumerate(self.cos, 1):
            out = out + a * np.cos(k * w * t)
        for k, b in enumerate(self.sin, 1):
            out = out + b * np.sin(k * w * t)
        return out

    def encode(self):
        n = max(len(self.cos), len(self.sin))
        a = np.zeros(n)
        b = np.zeros(n)
        a[:len(self.cos)] = self.cos
        b[:len(self.sin)] = self.sin
        return FOURIER, np.concatenate([[self.period, self.mean, n], a, b])


Signal = Constant | Gaussian | PeriodicTable | Fourier
SIGNAL_KINDS = ("constant", "gaussian", "table", "fourier")


def read_table(path: Path, source: str, period: float | None = None) -> PeriodicTable:
    """Read a periodic signal: two columns (time s, value), one period; header lines are allowed.

    Without ``period`` the table must be one closed period (last value = first value) and its time
    span is the period.
    """
    t, v, lines = read_columns(path, source, ("t", "value"))
    if period is None:
        # one closed period (the last row repeats the first, as openBF's inlet files do)
        if not np.isclose(v[-1], v[0], rtol=1e-9, atol=1e-12 * max(1.0, float(np.max(np.abs(v))))):
            raise InputError(f"{source}: {path}: the table's last value {v[-1]:g} (line {lines[-1]}) "
                             f"differs from its first {v[0]:g}, so its period is not the span of its "
                             f"times: give 'period' (s) next to 'table'")
        period = float(t[-1] - t[0]) if t[-1] > t[0] else None
    if period is None or period < t[-1] - t[0]:
        raise InputError(f"{source}: period {period} s is shorter than the table's span "
                         f"{t[-1] - t[0]:g} s in '{path}'")
    return PeriodicTable(tuple(t), tuple(v), float(period))


def read_columns(path: Path, source: str, columns: tuple[str, str]):
    """Two numeric columns of a text/CSV file, the first strictly increasing: (x, y, line numbers).

    ``columns`` names them in messages (a signal is (t, value), a wall-law table (area, pressure)).
    """
    first, second = columns
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputError(f"{source}: cannot read signal file '{path}': {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"{source}: signal file '{path}' is not a text file "
                         f"(byte {exc.start} is not UTF-8)") from None
    except ValueError as exc:  # e.g. an embedded NUL in the file name
        raise InputError(f"{source}: cannot read signal file {str(path)!r}: {exc}") from None
    rows, lines = [], []
    for lineno, line in enumerate(text.splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        parts = line.replace(",", " ").replace(";", " ").split()
        try:
            vals = [float(x) for x in parts]
        except ValueError:
            if not rows:
                continue  # a header line
            raise InputError(f"{source}: {path}: line {lineno}: expected two numbers ({first}, {second}), "
                             f"got '{line}'") from None
        if len(vals) < 2:
            raise InputError(f"{source}: {path}: line {lineno}: expected two columns ({first}, {second}), "
                             f"got '{line}'")
        if not all(np.isfinite(vals[:2])):
            raise InputError(f"{source}: {path}: line {lineno}: non-finite value in '{line}'")
        rows.append(vals[:2])
        lines.append(lineno)
    if len(rows) < 2:
        raise InputError(f"{source}: {path}: a table needs at least two rows, found {len(rows)}")
    t = np.array([r[0] for r in rows])
    v = np.array([r[1] for r in rows])
    bad = np.nonzero(np.diff(t) <= 0)[0]
    if bad.size:
        name = "time" if first == "t" else first
        raise InputError(f"{source}: {path}: line {lines[bad[0] + 1]}: {name} must increase; "
                         f"{first}={t[bad[0] + 1]:g} follows {first}={t[bad[0]]:g} (line {lines[bad[0]]})")
    return t, v, lines


def parse_signal(value, source: str, path: str, base_dir: Path) -> Signal:
    """Parse a signal: a number, or a mapping with one of constant/gaussian/table/fourier."""
    if isinstance(value, str):
        try:
            value = float(value)  # PyYAML reads 1e-6 as a string
        except ValueError:
            pass
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return Constant(float(Section({path.rsplit(".", 1)[-1]: value}, source,
                                      path.rpartition(".")[0]).number(path.rsplit(".", 1)[-1])))
    if not isinstance(value, dict):
        raise InputError(f"{source}: {path}: expected a number or a mapping with one of "
                         f"{', '.join(SIGNAL_KINDS)}, got {type(value).__name__} {value!r:.60}")
    s = Section(value, source, path)
    kind = s.one_of(SIGNAL_KINDS)
    if kind == "constant":
        sig = Constant(s.number("constant"))
    elif kind == "gaussian":
        g = s.section("gaussian").only("peak", "t0", "sigma")
        sig = Gaussian(g.number("peak"), g.number("t0"), g.positive("sigma", unit="s"))
        g.done()
    elif kind == "table":
        file = s.string("table")
        period = s.positive("period", unit="s") if s.has("period") else None
        sig = read_table(base_dir / file, f"{source}: {path}.table", period)
    else:
        f = s.section("fourier").only("period", "mean", "cos", "sin")
        period = f.positive("period", unit="s")
        mean = f.number("mean", 0.0)
        cos = tuple(_numbers(f, "cos"))
        sin = tuple(_numbers(f, "sin"))
        f.done()
        sig = Fourier(period, mean, cos, sin)
    s.done()
    return sig


def _numbers(s: Section, key: str) -> list[float]:
    from venosus.io.schema import check_number

    return [check_number(v, f"{s.source}: {s.path}.{key}[{i}]") for i, v in enumerate(s.sequence(key, []))]
