"""Clinical flow indices of chapter 8 as pure functions of SI arrays.

=====================================  ==========  ==================================================
quantity                               equation    function
=====================================  ==========  ==================================================
h(t) = Vmean(t) / Vmax(t)              Eq. 8.4     :func:`velocity_coefficient`
h_bar = Q_bar / (Vmax_bar A_bar)       Eq. 8.5     :func:`averaged_velocity_coefficient`
time average over a cycle              Eq. 8.6     :func:`time_average`
Q_bar = h_bar Vmax_bar A_bar           Eq. 8.7     :func:`volumetric_flow`, :func:`flow_sd`
PIV = (max Vmax - min Vmax)/Vmax_bar   Eq. 8.8     :func:`piv`
DPI = max D / min D - 1                Eq. 8.9     :func:`dpi`
extrema by cubic-spline interpolation  Sec. 8.3.4  :func:`spline_extrema`
=====================================  ==========  ==================================================

Sampled histories and the cycle. ``period=None`` treats the samples as one record from ``t[0]`` to
``t[-1]`` (not-a-knot cubic spline; extrema may lie at the ends). ``period=T`` treats them as one cycle
of a periodic signal: a periodic cubic spline through the samples on ``[t[0], t[0] + T]`` (the first
sample is repeated at ``t[0] + T`` unless the last sample already lies there). Time averages
(Eq. 8.6) are the exact integral of the same spline divided by the span; extrema (Sec. 8.3.4: "after
spline interpolation in the time history data for increased accuracy") are taken among the
spline's critical points and the samples.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from venosus.errors import InputError

MIN_SAMPLES = 4


@dataclass(frozen=True)
class Extrema:
    """Maximum and minimum of an interpolated history and the times at which they occur."""

    t_max: float
    y_max: float
    t_min: float
    y_min: float


def _history(t, y, name: str, period: float | None):
    t = np.asarray(t, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if t.shape != y.shape:
        raise InputError(f"{name}: {t.size} times but {y.size} values")
    if t.size < MIN_SAMPLES:
        raise InputError(f"{name}: {t.size} samples; expected at least {MIN_SAMPLES} for a cubic spline")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
        raise InputError(f"{name}: times and values must be finite")
    bad = np.flatnonzero(np.diff(t) <= 0.0)
    if bad.size:
        i = int(bad[0]) + 1
        raise InputError(f"{name}: time at sample {i} ({t[i]!r} s) is not after sample {i - 1} "
                         f"({t[i - 1]!r} s); expected strictly increasing times")
    if period is None:
        return CubicSpline(t, y, bc_type="not-a-knot"), t[0], t[-1], t, y
    period = float(period)
    span = t[-1] - t[0]
    if not math.isfinite(period) or period <= 0.0:
        raise InputError(f"{name}: period {period!r} s: expected a finite value > 0")
    tol = 1e-9 * period
    if span > period + tol:
        raise InputError(f"{name}: samples span {span:.6g} s, longer than the period {period:.6g} s")
    if span >= period - tol:  # closed cycle: the last sample is the first one again
        if not np.isclose(y[-1], y[0], rtol=1e-6, atol=1e-12 * max(1.0, float(np.max(np.abs(y))))):
            raise InputError(f"{name}: the last sample (t = {t[-1]!r} s) closes the period but its value "
                             f"{y[-1]!r} differs from the first {y[0]!r}")
        tt, yy = t.copy(), y.copy()
        tt[-1], yy[-1] = t[0] + period, y[0]
    else:
        tt, yy = np.append(t, t[0] + period), np.append(y, y[0])
    return CubicSpline(tt, yy, bc_type="periodic"), tt[0], tt[-1], t, y


def time_average(t, y, period: float | None = None) -> float:
    """Time average (Eq. 8.6) of a sampled history: spline integral over the record or the period."""
    s, a, b, _, _ = _history(t, y, "time_average", period)
    return float(s.integrate(a, b) / (b - a))


def spline_extrema(t, y, period: float | None = None) -> Extrema:
    """Maximum and minimum of the cubic-spline interpolant of ``y(t)`` (Sec. 8.3.4)."""
    s, a, b, ts, ys = _history(t, y, "spline_extrema", period)
    roots = s.derivative().roots(extrapolate=False)
    roots = roots[np.isfinite(roots) & (roots >= a) & (roots <= b)]
    cand_t = np.concatenate([ts, roots, [a, b]])
    cand_y = s(cand_t)
    i_max, i_min = int(np.argmax(cand_y)), int(np.argmin(cand_y))
    return Extrema(t_max=float(cand_t[i_max]), y_max=float(cand_y[i_max]),
                   t_min=float(cand_t[i_min]), y_min=float(cand_y[i_min]))


def velocity_coefficient(v_mean, v_max):
    """Instantaneous velocity-profile coefficient ``h = Vmean / Vmax`` (Eq. 8.4); 0.5 parabolic, 1 flat."""
    v_mean, v_max = np.asarray(v_mean, dtype=float), np.asarray(v_max, dtype=float)
    if np.any(v_max == 0.0):
        raise InputError("velocity_coefficient: Vmax = 0, h is undefined")
    h = v_mean / v_max
    return float(h) if h.ndim == 0 else h


def averaged_velocity_coefficient(q_mean: float, vmax_mean: float, area_mean: float) -> float:
    """Cycle-averaged coefficient ``h_bar = Q_bar / (Vmax_bar A_bar)`` (Eq. 8.5); SI inputs."""
    den = float(vmax_mean) * float(area_mean)
    if den == 0.0 or not math.isfinite(den):
        raise InputError(f"averaged_velocity_coefficient: Vmax_bar A_bar = {den!r}; expected finite, non-zero")
    return float(q_mean) / den


def area_from_diameter(d):
    """``A = pi D^2 / 4`` (inverse of ``D = 2 sqrt(A / pi)``, Sec. 8.2.1)."""
    d = np.asarray(d, dtype=float)
    a = np.pi * d * d / 4.0
    return float(a) if a.ndim == 0 else a


def diameter_from_area(a):
    """``D = 2 sqrt(A / pi)`` (below Eq. 8.9)."""
    a = np.asarray(a, dtype=float)
    if np.any(a < 0):
        raise InputError("diameter_from_area: negative area")
    d = 2.0 * np.sqrt(a / np.pi)
    return float(d) if d.ndim == 0 else d


def volumetric_flow(vmax, diameter, h):
    """``Q = h Vmax pi D^2 / 4`` (Eq. 8.7 with ``A = pi D^2/4``); m/s and m in, m^3/s out, broadcast.

    With time averages (``Vmax_bar``, and ``D`` such that ``pi D^2/4 = A_bar``) and ``h = h_bar`` this
    is Eq. 8.7 exactly, by the definition Eq. 8.5.
    """
    d = np.asarray(diameter, dtype=float)
    if np.any(d <= 0) or not np.all(np.isfinite(d)):
        raise InputError(f"volumetric_flow: diameter {diameter!r} m: expected finite values > 0")
    q = np.asarray(h, dtype=float) * np.asarray(vmax, dtype=float) * np.pi * d * d / 4.0
    return float(q) if q.ndim == 0 else q


@dataclass(frozen=True)
class FlowUncertainty:
    """First-order standard deviation of ``Q = h Vmax A`` and its parts (m^3/s)."""

    sd: float
    from_h: float
    from_vmax: float
    from_diameter: float


def flow_sd(h: float, vmax_mean: float, area_mean: float, diameter_mean: float, *, h_sd: float = 0.0,
            vmax_sd: float = 0.0, diameter_sd: float = 0.0) -> FlowUncertainty:
    """First-order (linear) propagation of independent errors of h, Vmax and D into Eq. 8.7.

    The diameter error is a systematic offset of every diameter, so ``dA_bar/dD = pi D_mean / 2``
    (equal to ``pi D / 2`` for a single diameter):
    ``sd_Q^2 = (Vmax A sd_h)^2 + (h A sd_V)^2 + (h Vmax pi D_mean / 2 sd_D)^2``.
    """
    for name, v in (("h_sd", h_sd), ("vmax_sd", vmax_sd), ("diameter_sd", diameter_sd)):
        if not math.isfinite(v) or v < 0:
            raise InputError(f"flow_sd: {name} = {v!r}: expected a finite value >= 0")
    fh = abs(vmax_mean * area_mean) * h_sd
    fv = abs(h * area_mean) * vmax_sd
    fd = abs(h * vmax_mean * np.pi * diameter_mean / 2.0) * diameter_sd
    return FlowUncertainty(sd=float(math.sqrt(fh * fh + fv * fv + fd * fd)), from_h=float(fh),
                           from_vmax=float(fv), from_diameter=float(fd))


def piv_value(vmax_max: float, vmax_min: float, vmax_mean: float) -> float:
    """Eq. 8.8 from its three numbers: ``(max Vmax - min Vmax) / Vmax_bar``; NaN when Vmax_bar <= 0."""
    return (vmax_max - vmax_min) / vmax_mean if vmax_mean > 0.0 else float("nan")


def dpi_value(d_max: float, d_min: float) -> float:
    """Eq. 8.9 from its two numbers: ``max D / min D - 1``; NaN when min D <= 0."""
    return d_max / d_min - 1.0 if d_min > 0.0 else float("nan")


def piv(t, vmax, period: float | None = None) -> float:
    """Pulsatility index for veins (Eq. 8.8): ``(max Vmax - min Vmax) / Vmax_bar`` over the cycle."""
    e = spline_extrema(t, vmax, period)
    mean = time_average(t, vmax, period)
    if not mean > 0.0:
        raise InputError(f"PIV: time-averaged Vmax is {mean!r} m/s; expected > 0 (PIV is undefined)")
    return piv_value(e.y_max, e.y_min, mean)


def dpi(t, diameter, period: float | None = None) -> float:
    """Diameter pulse index (Eq. 8.9): ``max D / min D - 1`` over the cycle."""
    e = spline_extrema(t, diameter, period)
    if not e.y_min > 0.0:
        raise InputError(f"DPI: interpolated minimum diameter is {e.y_min!r} m; expected > 0")
    return dpi_value(e.y_max, e.y_min)
