"""The speed of a pressure pulse between two probes of a flexible tube, the measurement of the coupling
benchmarks (``venosus fsi tube1d``, ``venosus fsi tube``) against Moens-Korteweg.

Two arrival times, each from the probe's pressure history alone:

* :func:`peak_time`: the time of the pulse's peak, the vertex of the parabola through the largest
  sample and its neighbours (the 1D tube, whose pulse keeps its shape);
* :func:`front_time`: the time the front passes half of the probe's maximum, linear between samples
  (the 3D tube, whose peak is flattened by the inlet's step).

:func:`peak_speed` and :func:`front_speed` turn two arrivals ``distance`` apart into ``{"c", "t1", "t2"}``
(m/s and s; ``None`` where an arrival is not measurable). Only numpy.
"""

from __future__ import annotations

import numpy as np


def peak_time(t: np.ndarray, p: np.ndarray, floor: float) -> float | None:
    """The time of the largest sample of ``p``, refined by the vertex of the parabola through it and its
    neighbours; None unless the peak has passed: the largest sample is neither the first nor the last, is
    at least ``floor`` (not the round-off ahead of the pulse), and ``p`` has fallen below half of it since."""
    t, p = np.asarray(t, float), np.asarray(p, float)
    if p.size < 3:
        return None
    i = int(np.argmax(p))
    if i == 0 or i == p.size - 1 or not p[i] >= floor or not np.min(p[i:]) <= 0.5 * p[i]:
        return None
    a, b, c = p[i - 1], p[i], p[i + 1]
    den = a - 2.0 * b + c
    shift = 0.0 if den == 0.0 else 0.5 * (a - c) / den
    return float(t[i] + shift * 0.5 * (t[i + 1] - t[i - 1]))


def peak_speed(t: np.ndarray, p1: np.ndarray, p2: np.ndarray, distance: float, dt: float, floor: float) -> dict:
    """The speed of the pulse's peak from ``p1`` to ``p2`` (``distance`` m apart; a peak counts from
    ``floor`` up, see :func:`peak_time`; the two peaks at least half a step ``dt`` apart)."""
    t1, t2 = peak_time(t, p1, floor), peak_time(t, p2, floor)
    c = None
    if t1 is not None and t2 is not None and t2 - t1 > 0.5 * dt:
        c = distance / (t2 - t1)
    return {"c": c, "t1": t1, "t2": t2}


def front_time(t: np.ndarray, p: np.ndarray) -> float | None:
    """The first time ``p`` reaches half of its maximum (s), interpolated linearly between samples;
    None when the maximum is not positive or is reached at the first sample."""
    t, p = np.asarray(t, float), np.asarray(p, float)
    if p.size < 2 or not p.max() > 0:
        return None
    half = 0.5 * p.max()
    i = int(np.argmax(p >= half))
    if i == 0:
        return None
    return float(t[i - 1] + (half - p[i - 1]) * (t[i] - t[i - 1]) / (p[i] - p[i - 1]))


def front_speed(t, p_first, p_last, distance: float) -> dict:
    """``distance / (t2 - t1)`` of the front passages (:func:`front_time`) at the first and the last
    probe."""
    t1, t2 = front_time(t, p_first), front_time(t, p_last)
    c = distance / (t2 - t1) if t1 is not None and t2 is not None and t2 > t1 else None
    return {"c": c, "t1": t1, "t2": t2}
