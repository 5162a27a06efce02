"""Normalised IVC pressure waveform P_W,IVC(t) of Fig. 8.7 and the forcing of Eq. 8.22.

Fig. 8.7 (after Schröder et al., anaesthetised sheep fetuses) is lost; only its caption survives:
period 0.43 s, with the features of ventricular systole (S), end-systole (ES), ventricular diastole
(D) and atrial contraction (A). Following NOTES.md item 6 the waveform is built so that the DV
velocity, which is high when the IVC pressure is low, shows the S peak, the D peak and the A nadir of
Fig. 2.3(a): a pressure nadir at S (x descent), a small peak at ES (v wave), a second, shallower
nadir at D (y descent) and the highest peak at A. It is a sum of smooth periodic (von Mises) bumps

    g(t) = sum_k a_k exp(kappa_k (cos(2 pi (t/T - s_k)) - 1))

with the (phase s, amplitude a, sharpness kappa) of :data:`FEATURES`, and normalised to
**zero cycle mean and unit peak-to-peak range**: ``PW = (g - mean g) / (max g - min g)``. So in
Eq. 8.22, ``P0W(t) = P0 + PA PW(t)``, ``P0`` is the cycle-mean IVC pressure and ``PA`` the
peak-to-peak amplitude of the pulsation. The phases are a documented choice (cycle starting at the
onset of ventricular systole), not data.
"""

from __future__ import annotations

import numpy as np

PERIOD = 0.43  # s (Fig. 8.7)

#: feature: (phase s in [0, 1), amplitude a, sharpness kappa)
FEATURES = {
    "S": (0.28, -1.00, 18.0),   # ventricular systole: x descent, deepest nadir
    "ES": (0.47, 0.35, 40.0),   # end-systole: v wave, small peak
    "D": (0.62, -0.55, 30.0),   # ventricular diastole: y descent
    "A": (0.90, 1.30, 30.0),    # atrial contraction: the highest peak
}


def _raw(phase):
    phase = np.asarray(phase, float)
    g = np.zeros_like(phase)
    for s, a, kappa in FEATURES.values():
        g += a * np.exp(kappa * (np.cos(2 * np.pi * (phase - s)) - 1.0))
    return g


_GRID = _raw(np.linspace(0.0, 1.0, 4000, endpoint=False))
_MEAN, _RANGE = float(_GRID.mean()), float(_GRID.max() - _GRID.min())


def pw(t, period: float = PERIOD):
    """P_W,IVC(t): zero cycle mean, peak-to-peak 1, period ``period`` (s)."""
    return (_raw(np.asarray(t, float) / period) - _MEAN) / _RANGE


def ramp(t, t_ramp: float):
    """Smooth ramp 0 -> 1 over [0, t_ramp] ((1 - cos)/2), 1 afterwards (initialisation, Sec. 8.2.2)."""
    if t_ramp <= 0:
        return 1.0
    x = min(max(t / t_ramp, 0.0), 1.0)
    return 0.5 * (1.0 - np.cos(np.pi * x))
