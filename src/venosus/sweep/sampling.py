"""The samples of a sweep: grid expansion, Monte Carlo distributions and their random streams.

:func:`expand` turns a :class:`~venosus.sweep.spec.SweepSpec` into one validated
:class:`~venosus.fetal.case.FetalCase` per sample (no case runs here).

Every Monte Carlo parameter has its own random stream, seeded by ``(seed, name)``, and each
value is the inverse CDF of one uniform draw (truncation is exact, not by rejection). So adding a
parameter does not change the values of the others, and raising ``samples`` keeps the first samples
unchanged (a resumed sweep with more samples reuses them).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from venosus.errors import InputError
from venosus.fetal.case import FIELD_NAMES, FetalCase, check_case
from venosus.sweep.wall_spread import map_wall, wall_fields, wall_statistics
from venosus.io.schema import Section

if TYPE_CHECKING:
    from venosus.sweep.spec import SweepSpec

_DISTRIBUTIONS = ("normal", "uniform", "lognormal", "relative_sd", "relative_range")


# -- distributions -----------------------------------------------------------------------------------
@dataclass(frozen=True)
class Distribution:
    """A (possibly truncated) normal, uniform or lognormal distribution, sampled by inverse CDF."""

    kind: str             # normal | uniform | lognormal
    a: float              # normal: mean; uniform: low; lognormal: median
    b: float              # normal: sd; uniform: high; lognormal: sigma (std of ln x)
    low: float | None = None
    high: float | None = None

    def describe(self) -> str:
        names = {"normal": ("mean", "sd"), "uniform": ("low", "high"), "lognormal": ("median", "sigma")}[self.kind]
        text = f"{self.kind}({names[0]}={self.a:g}, {names[1]}={self.b:g})"
        if self.low is not None or self.high is not None:
            text += f" truncated to [{'-inf' if self.low is None else f'{self.low:g}'}, " \
                    f"{'inf' if self.high is None else f'{self.high:g}'}]"
        return text

    def _cdf_bounds(self) -> tuple[float, float]:
        from scipy.special import ndtr

        lo, hi = self.low, self.high
        if self.kind == "uniform":
            return 0.0, 1.0
        if self.kind == "lognormal":
            z = lambda x: (math.log(x) - math.log(self.a)) / self.b if x > 0 else -math.inf  # noqa: E731
        else:
            z = lambda x: (x - self.a) / self.b  # noqa: E731
        return (0.0 if lo is None else float(ndtr(z(lo))), 1.0 if hi is None else float(ndtr(z(hi))))

    def ppf(self, u) -> np.ndarray:
        """Values at the uniform variates ``u`` in [0, 1) (the truncated range's inverse CDF)."""
        from scipy.special import ndtri

        u = np.asarray(u, dtype=float)
        if self.kind == "uniform":
            lo = self.a if self.low is None else max(self.a, self.low)
            hi = self.b if self.high is None else min(self.b, self.high)
            return lo + u * (hi - lo)
        pa, pb = self._cdf_bounds()
        p = pa + u * (pb - pa)
        p = np.clip(p, np.nextafter(pa, 1.0) if pa > 0 else np.nextafter(0.0, 1.0),
                    np.nextafter(pb, 0.0))
        z = ndtri(p)
        x = self.a + self.b * z if self.kind == "normal" else self.a * np.exp(self.b * z)
        if self.low is not None:
            x = np.maximum(x, self.low)
        if self.high is not None:
            x = np.minimum(x, self.high)
        return x

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return self.ppf(rng.random(n))


def stream(seed: int, name: str) -> np.random.Generator:
    """The random stream of one named parameter: independent of the other parameters and prefix-stable
    in the number of samples."""
    tag = int.from_bytes(hashlib.sha256(name.encode()).digest()[:8], "little")
    return np.random.default_rng([int(seed), tag])


def parse_distribution(data, source: str, path: str, name: str, base_value: float) -> Distribution:
    """A :class:`Distribution` from its sweep-file entry (``monte_carlo.parameters.NAME``); the relative
    spreads are about ``base_value``, the base case's value of the parameter."""
    s = Section(data, source, path)
    s.only(*_DISTRIBUTIONS, "low", "high")
    kind = s.one_of(_DISTRIBUTIONS)
    low = s.number("low") if s.has("low") else None
    high = s.number("high") if s.has("high") else None
    if kind in ("relative_sd", "relative_range") and base_value == 0:
        raise s.error(kind, f"a relative spread needs a non-zero base value; {name} is 0 in the base case "
                            f"(give normal or uniform)")
    if kind == "relative_sd":
        r = s.positive(kind)
        d = Distribution("normal", base_value, r * abs(base_value), low, high)
    elif kind == "relative_range":
        r = s.number(kind, lo=0.0, hi=1.0, lo_open=True, hi_open=True)
        d = Distribution("uniform", base_value * (1 - r), base_value * (1 + r), low, high)
    else:
        p = s.section(kind)
        if kind == "normal":
            p.only("mean", "sd")
            d = Distribution("normal", p.number("mean"), p.positive("sd"), low, high)
        elif kind == "uniform":
            p.only("low", "high")
            lo, hi = p.number("low"), p.number("high")
            if not hi > lo:
                raise p.error("high", f"{hi:g} must be above low = {lo:g}")
            d = Distribution("uniform", lo, hi, low, high)
        else:
            p.only("median", "sigma")
            d = Distribution("lognormal", p.positive("median"), p.positive("sigma"), low, high)
        p.done()
    s.done()
    where = f"{source}: {path}"
    if low is not None and high is not None and not high > low:
        raise InputError(f"{where}.high: {high:g} must be above low = {low:g}")
    if d.kind == "uniform":
        lo = d.a if low is None else max(d.a, low)
        hi = d.b if high is None else min(d.b, high)
        if not hi > lo:
            raise InputError(f"{where}: the truncation [{low}, {high}] leaves nothing of {d.describe()}")
    else:
        pa, pb = d._cdf_bounds()
        if not pb - pa > 1e-12:
            raise InputError(f"{where}: the truncation leaves (almost) no probability of {d.describe()}")
    return d


# -- samples -----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Sample:
    index: int
    parameters: dict                 # the fields this sample sets, {name: value}
    case: FetalCase
    key: str                         # hash of every input of the case (resume check)


def case_key(case: FetalCase) -> str:
    """A hash of every input of a case except its name: equal keys run the same model."""
    d = {f: getattr(case, f) for f in FIELD_NAMES if f != "name"}
    return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]


def draw(spec: SweepSpec, n: int | None = None) -> dict[str, np.ndarray]:
    """The Monte Carlo values ``{field: array (n,)}`` (default n = ``spec.samples``); no cases built."""
    if spec.kind != "monte_carlo":
        raise InputError(f"{spec.source}: draw() is for a monte_carlo sweep")
    n = spec.samples if n is None else n
    out = {name: d.draw(stream(spec.seed, name), n) for name, d in spec.distributions}
    if spec.wall is not None:
        for vessel in spec.wall.vessels:
            st = wall_statistics(vessel)
            a = {k: Distribution("normal", m, sd, low=0.0).draw(stream(spec.seed, f"{spec.wall.table}:{vessel}:{k}"), n)
                 for k, (m, sd) in st.items()}
            for f, v in zip(wall_fields(vessel), map_wall(a["a1"], a["a2"], a["a3"], spec.wall.mapping)):
                out[f] = np.asarray(v, dtype=float)
    return out


def grid_points(spec: SweepSpec) -> list[dict]:
    """The grid's points in order (full factorial, the last parameter varying fastest)."""
    names = [n for n, _ in spec.grid]
    return [dict(zip(names, combo)) for combo in itertools.product(*(v for _, v in spec.grid))]


def expand(spec: SweepSpec) -> list[Sample]:
    """Every sample as a validated case; a value making an invalid case is an :class:`InputError`
    naming the sample index and the parameter."""
    if spec.kind == "grid":
        points = grid_points(spec)
    else:
        values = draw(spec)
        points = [{k: float(v[i]) for k, v in values.items()} for i in range(spec.samples)]
    samples = []
    for i, params in enumerate(points):
        where = f"{spec.source}: sample {i} ({_show(params)})"
        case = spec.base.replace(name=f"{spec.name} #{i}", **params)
        try:
            check_case(case, where)
        except InputError as exc:
            raise InputError(f"{exc} [sample {i} of the {spec.kind.replace('_', ' ')}; change the sweep "
                             f"so that every sample is a valid case]") from None
        samples.append(Sample(i, params, case, case_key(case)))
    return samples


def _show(params: dict) -> str:
    return ", ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}" for k, v in params.items())
