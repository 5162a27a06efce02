"""The IVC forcing of Eq. 8.22 for the 3D model, and the initialisation ramp of Sec. 8.2.2.

The normalised waveform PW(t) is the one the 1D fetal model uses (:mod:`venosus.fetal.waveform`,
Fig. 8.7 constructed per NOTES.md item 6 from the S, ES, D and A features): PW runs from 0 at the
x descent to 1 at the A wave, so in P0W(t) = P0 + PA PW(t) P0 is the minimum and PA the peak-to-peak
amplitude. One waveform serves both models, so their IVC forcing is the same.
"""

from __future__ import annotations

import numpy as np

from venosus.fetal import waveform

PERIOD = 0.43  # s (Fig. 8.7)

#: feature: (phase s = t/T in [0, 1), height, width) as in venosus.fetal.waveform.FEATURES
FEATURES = {name.split()[0]: (s0, h, w) for name, s0, h, w in waveform.FEATURES}

_S, _PW = waveform.load()


def pw(t, period: float = PERIOD):
    """PW(t) in [0, 1], period ``period`` (s): linear interpolation of the shared table."""
    phase = (np.asarray(t, float) / period) % 1.0
    return np.interp(phase, np.append(_S, 1.0), np.append(_PW, _PW[0]))


def ramp(t, t_ramp: float):
    """Smooth ramp 0 -> 1 over [0, t_ramp] ((1 - cos)/2), 1 afterwards (initialisation, Sec. 8.2.2)."""
    if t_ramp <= 0:
        return 1.0
    x = min(max(t / t_ramp, 0.0), 1.0)
    return 0.5 * (1.0 - np.cos(np.pi * x))
