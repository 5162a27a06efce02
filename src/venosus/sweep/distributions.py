"""Monte Carlo distributions of a sweep file and their random streams (a leaf: no case, no sweep).

Every Monte Carlo parameter has its own random stream, seeded by ``(seed, name)``
(:func:`stream`), and each value is the inverse CDF of one uniform draw (truncation is exact, not by
rejection). So adding a parameter does not change the values of the others, and raising ``samples``
keeps the first samples unchanged (a resumed sweep with more samples reuses them).
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass

import numpy as np

from venosus.errors import InputError
from venosus.io.schema import Section

_DISTRIBUTIONS = ("normal", "uniform", "lognormal", "relative_sd", "relative_range")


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
