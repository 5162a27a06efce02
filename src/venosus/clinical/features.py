"""The S peak, D peak and A nadir of a ductus-venosus velocity trace (thesis Fig. 2.3a).

Each feature is searched in a window of phase ``s = (t - t0)/T`` (circular, +/- ``half_window``)
around the phase of the pressure feature that drives it, on a periodic cubic spline through the
samples of one cycle (Sec. 8.3.4): S (a maximum) near the x descent of the IVC pressure, D (a
maximum) near the y descent, A (a minimum) near the a wave. The phases come from the caller (the
forcing of the model, :data:`venosus.lumped.forcing.FEATURE_PHASES`, or a measured ECG).
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline

from venosus.errors import InputError

#: feature -> whether it is a maximum (S, D) or a minimum (A) of the velocity
KINDS = {"S": "max", "D": "max", "A": "min"}
#: points of the spline per cycle searched for the extrema
RESOLUTION = 4000


def waveform_features(t, y, period: float, phases: dict[str, float], half_window: float = 0.15) -> dict:
    """``{"S": (value, time), "D": ..., "A": ...}`` of one cycle of ``y(t)`` (units of ``y``, s)."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    if t.size < 4 or t.shape != y.shape:
        raise InputError(f"waveform features: need at least 4 samples of t and y of one shape, got {t.size}")
    s = ((t - t[0]) / period) % 1.0
    order = np.argsort(s)
    ss, yy = s[order], y[order]
    keep = np.concatenate([[True], np.diff(ss) > 1e-9])
    spline = CubicSpline(np.append(ss[keep], ss[keep][0] + 1), np.append(yy[keep], yy[keep][0]),
                         bc_type="periodic")
    fine = np.linspace(0, 1, RESOLUTION, endpoint=False)
    yf = spline(fine)
    out = {}
    for key, kind in KINDS.items():
        idx = np.nonzero(np.abs((fine - phases[key] + 0.5) % 1.0 - 0.5) <= half_window)[0]
        i = idx[np.argmax(yf[idx]) if kind == "max" else np.argmin(yf[idx])]
        out[key] = (float(yf[i]), float(t[0] + fine[i] * period))
    return out
