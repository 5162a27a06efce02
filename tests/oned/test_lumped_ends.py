"""Resistance and Windkessel ends: closed-form steady states and the input impedance of Eq. 9.64.

The slowest mode of a vessel closed by a resistance is its compliance times the resistance (1-1.5 s
here), so the steady cases run for 30 s from rest.
"""

import numpy as np
import pytest

from tests.oned.helpers import build, vessel
from venosus.lumped import Windkessel3

Q = 5e-6          # m^3/s
P0 = 500.0        # Pa


def _run(end, t_end=30.0):
    doc = {"vessels": [vessel("v", length=0.1, nodes=51)],
           "boundaries": {"v.inlet": {"inflow": {"constant": Q}, "reflection": 1.0}, "v.outlet": end},
           "probes": {"in": "v@0.0", "out": "v@1.0"}}
    return build(doc).run(t_end=t_end)


def test_resistance_steady_pressure():
    R = 4e7
    r = _run({"resistance": {"R": R, "p0": P0}})
    assert r.probes["out"]["q"][-1] == pytest.approx(Q, rel=1e-9)
    assert r.probes["out"]["p"][-1] == pytest.approx(P0 + Q * R, rel=1e-9)


def test_windkessel_steady_pressure():
    R1, R2, C = 2e7, 1.5e8, 2e-10  # tau = 0.03 s
    r = _run({"windkessel": {"R1": R1, "R2": R2, "C": C, "p0": P0}})
    assert r.probes["out"]["p"][-1] == pytest.approx(P0 + Q * (R1 + R2), rel=1e-7)
    assert r.probes["in"]["q"][-1] == pytest.approx(Q, rel=1e-12)


def test_windkessel_input_impedance_matches_eq_9_64():
    """Harmonic inflow; at periodic state p/q at the end node at 2, 5 and 10 Hz is Z_WK(w)."""
    R1, R2, C = 2e7, 1.5e8, 2e-10
    T = 1.0
    freqs = (2, 5, 10)
    amp = 1e-6
    sig = {"fourier": {"period": T, "mean": Q, "sin": [amp if k + 1 in freqs else 0.0 for k in range(10)]}}
    doc = {"vessels": [vessel("v", length=0.1, nodes=51)],
           "boundaries": {"v.inlet": {"inflow": sig, "reflection": 1.0},
                          "v.outlet": {"windkessel": {"R1": R1, "R2": R2, "C": C}}},
           "probes": {"out": "v@1.0"}}
    sim = build(doc, output_interval=2.5e-4, period=T, initial_pressure=Q * (R1 + R2))
    r = sim.run(cycles=4)
    n = round(T / 2.5e-4)
    p = r.probes["out"]["p"][-n - 1:-1]
    q = r.probes["out"]["q"][-n - 1:-1]
    P, Qf = np.fft.rfft(p), np.fft.rfft(q)
    wk = Windkessel3(R1, R2, C)
    for f in freqs:
        z = P[f] / Qf[f]
        z_exact = wk.input_impedance(2 * np.pi * f / T)
        assert abs(z - z_exact) / abs(z_exact) < 2e-3, (f, z, z_exact)
    assert (P[0] / Qf[0]).real == pytest.approx(R1 + R2, rel=1e-4)
